//! Surface nets: a watertight triangle mesh of the zero set of a field sampled on a grid.
//!
//! One vertex per grid cell that the surface crosses (at the mean of the edge crossings, then
//! projected onto the surface along the gradient), one quad per crossed grid edge. Vertices are
//! shared, so the mesh is smooth and welded.

use glam::DVec3;

/// A triangle mesh: positions (m), unit normals and counter-clockwise (seen from outside)
/// triangles.
#[derive(Clone, Debug, Default)]
pub struct TriMesh {
    /// Vertex positions (m).
    pub positions: Vec<DVec3>,
    /// Unit outward normals.
    pub normals: Vec<DVec3>,
    /// Triangles, indices into `positions`.
    pub triangles: Vec<[u32; 3]>,
}

/// Meshes the zero set of `field` (negative inside) inside the box `lo..hi` with cells of
/// `cell` metres. `field` must be positive on the box boundary.
pub fn surface_nets(
    field: &(dyn Fn(DVec3) -> f64 + Sync),
    lo: DVec3,
    hi: DVec3,
    cell: f64,
) -> TriMesh {
    let dims = ((hi - lo) / cell).ceil();
    let (nx, ny, nz) = (
        dims.x as usize + 1,
        dims.y as usize + 1,
        dims.z as usize + 1,
    );
    let idx = |i: usize, j: usize, k: usize| (k * ny + j) * nx + i;
    let at = |i: usize, j: usize, k: usize| lo + DVec3::new(i as f64, j as f64, k as f64) * cell;
    // Sample the field on every grid point (split over two threads by z slabs).
    let mut values = vec![0f64; nx * ny * nz];
    let slab = nx * ny;
    std::thread::scope(|sc| {
        let threads = 2usize;
        let per = nz.div_ceil(threads);
        for (c, chunk) in values.chunks_mut(per * slab).enumerate() {
            sc.spawn(move || {
                for (o, v) in chunk.iter_mut().enumerate() {
                    let g = c * per * slab + o;
                    let k = g / slab;
                    let j = (g % slab) / nx;
                    let i = g % nx;
                    *v = field(at(i, j, k));
                }
            });
        }
    });
    let corner = [
        (0, 0, 0),
        (1, 0, 0),
        (0, 1, 0),
        (1, 1, 0),
        (0, 0, 1),
        (1, 0, 1),
        (0, 1, 1),
        (1, 1, 1),
    ];
    let edges = [
        (0, 1),
        (2, 3),
        (4, 5),
        (6, 7), // along x
        (0, 2),
        (1, 3),
        (4, 6),
        (5, 7), // along y
        (0, 4),
        (1, 5),
        (2, 6),
        (3, 7), // along z
    ];
    let mut cell_vertex = vec![u32::MAX; (nx - 1) * (ny - 1) * (nz - 1)];
    let cidx = |i: usize, j: usize, k: usize| (k * (ny - 1) + j) * (nx - 1) + i;
    let mut positions = Vec::new();
    for k in 0..nz - 1 {
        for j in 0..ny - 1 {
            for i in 0..nx - 1 {
                let vals: [f64; 8] = corner.map(|(a, b, c)| values[idx(i + a, j + b, k + c)]);
                let inside = vals.iter().filter(|v| **v < 0.0).count();
                if inside == 0 || inside == 8 {
                    continue;
                }
                let mut sum = DVec3::ZERO;
                let mut cnt = 0.0;
                for &(e0, e1) in &edges {
                    let (v0, v1) = (vals[e0], vals[e1]);
                    if (v0 < 0.0) != (v1 < 0.0) {
                        let s = v0 / (v0 - v1);
                        let (a0, b0, c0) = corner[e0];
                        let (a1, b1, c1) = corner[e1];
                        let p0 = DVec3::new(a0 as f64, b0 as f64, c0 as f64);
                        let p1 = DVec3::new(a1 as f64, b1 as f64, c1 as f64);
                        sum += p0 + (p1 - p0) * s;
                        cnt += 1.0;
                    }
                }
                cell_vertex[cidx(i, j, k)] = positions.len() as u32;
                positions.push(at(i, j, k) + sum / cnt * cell);
            }
        }
    }
    // One quad per crossed edge, made of the four cells around it.
    let mut triangles = Vec::new();
    let quad = |q: [u32; 4], flip: bool, tris: &mut Vec<[u32; 3]>| {
        if q.contains(&u32::MAX) {
            return;
        }
        let [a, b, c, d] = if flip { [q[0], q[3], q[2], q[1]] } else { q };
        tris.push([a, b, c]);
        tris.push([a, c, d]);
    };
    for k in 1..nz - 1 {
        for j in 1..ny - 1 {
            for i in 1..nx - 1 {
                let v0 = values[idx(i, j, k)];
                let in0 = v0 < 0.0;
                // Edge along +x from (i,j,k): cells sharing it differ in j and k.
                if i + 1 < nx && (values[idx(i + 1, j, k)] < 0.0) != in0 {
                    let q = [
                        cell_vertex[cidx(i, j - 1, k - 1)],
                        cell_vertex[cidx(i, j, k - 1)],
                        cell_vertex[cidx(i, j, k)],
                        cell_vertex[cidx(i, j - 1, k)],
                    ];
                    quad(q, !in0, &mut triangles);
                }
                if j + 1 < ny && (values[idx(i, j + 1, k)] < 0.0) != in0 {
                    let q = [
                        cell_vertex[cidx(i - 1, j, k - 1)],
                        cell_vertex[cidx(i - 1, j, k)],
                        cell_vertex[cidx(i, j, k)],
                        cell_vertex[cidx(i, j, k - 1)],
                    ];
                    quad(q, !in0, &mut triangles);
                }
                if k + 1 < nz && (values[idx(i, j, k + 1)] < 0.0) != in0 {
                    let q = [
                        cell_vertex[cidx(i - 1, j - 1, k)],
                        cell_vertex[cidx(i, j - 1, k)],
                        cell_vertex[cidx(i, j, k)],
                        cell_vertex[cidx(i - 1, j, k)],
                    ];
                    quad(q, !in0, &mut triangles);
                }
            }
        }
    }
    let n = positions.len();
    TriMesh {
        positions,
        normals: vec![DVec3::Y; n],
        triangles,
    }
}

/// Moves every vertex onto the zero set of `field` (two Newton steps along the gradient, each
/// limited to half a cell) and sets its normal to the normalised gradient.
pub fn project_to_surface(mesh: &mut TriMesh, field: &(dyn Fn(DVec3) -> f64 + Sync), cell: f64) {
    let h = cell * 0.25;
    let grad = |p: DVec3| {
        let dx = DVec3::new(h, 0.0, 0.0);
        let dy = DVec3::new(0.0, h, 0.0);
        let dz = DVec3::new(0.0, 0.0, h);
        DVec3::new(
            field(p + dx) - field(p - dx),
            field(p + dy) - field(p - dy),
            field(p + dz) - field(p - dz),
        ) / (2.0 * h)
    };
    for (p, nrm) in mesh.positions.iter_mut().zip(mesh.normals.iter_mut()) {
        for _ in 0..2 {
            let g = grad(*p);
            let g2 = g.length_squared();
            if g2 < 1e-12 {
                break;
            }
            let step = g * (field(*p) / g2);
            let len = step.length();
            let max = 0.5 * cell;
            *p -= if len > max { step * (max / len) } else { step };
        }
        let g = grad(*p);
        *nrm = if g.length_squared() > 1e-12 {
            g.normalize()
        } else {
            DVec3::Y
        };
    }
}

/// Area-weighted vertex normals of a triangle mesh (for meshes without a field).
pub fn vertex_normals(positions: &[DVec3], triangles: &[[u32; 3]]) -> Vec<DVec3> {
    let mut n = vec![DVec3::ZERO; positions.len()];
    for t in triangles {
        let [a, b, c] = t.map(|i| positions[i as usize]);
        let f = (b - a).cross(c - a);
        for &i in t {
            n[i as usize] += f;
        }
    }
    n.into_iter()
        .map(|v| {
            if v.length_squared() > 0.0 {
                v.normalize()
            } else {
                DVec3::Y
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sphere_is_closed_and_outward() {
        let f = |p: DVec3| p.length() - 0.1;
        let mut m = surface_nets(&f, DVec3::splat(-0.15), DVec3::splat(0.15), 0.01);
        project_to_surface(&mut m, &f, 0.01);
        assert!(m.positions.len() > 300);
        for p in &m.positions {
            assert!((p.length() - 0.1).abs() < 1e-4);
        }
        // Every edge used exactly twice (closed), triangles face outwards.
        let mut edges = std::collections::HashMap::new();
        let mut vol = 0.0;
        for t in &m.triangles {
            for e in 0..3 {
                let (a, b) = (t[e], t[(e + 1) % 3]);
                *edges.entry((a.min(b), a.max(b))).or_insert(0) += 1;
            }
            let [a, b, c] = t.map(|i| m.positions[i as usize]);
            vol += a.dot(b.cross(c)) / 6.0;
        }
        assert!(edges.values().all(|&c| c == 2));
        let exact = 4.0 / 3.0 * std::f64::consts::PI * 0.001;
        assert!(
            (vol - exact).abs() / exact < 0.03,
            "volume {vol} vs {exact}"
        );
    }
}
