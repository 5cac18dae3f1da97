//! Inside or outside the skin: the volume a closed triangle mesh (the posed avatar) encloses.
//!
//! A point is inside when the winding number of the mesh around it is non-zero. The winding
//! number is counted along three axis-aligned rays from the point (along x, y, z, each towards the
//! nearer side of the mesh's box): each crossed triangle adds +1 when the ray leaves through it
//! (outward normal along the ray) and −1 when it enters. On a closed, consistently oriented mesh the three counts agree; the point is taken
//! as inside when at least two of them say so, so a ray through a small hole or exactly through
//! an edge cannot flip the answer alone. Overlapping closed parts (a hand mesh through a sleeve)
//! still count as inside, which plain ray parity would get wrong.
//!
//! The depth of an inside point is its distance to the nearest skin triangle. Triangles are
//! bucketed in a uniform grid (compressed rows, rebuilt in place for every pose with no
//! allocation once the buffers have grown), so a ray visits only the cells along its line and a
//! nearest-triangle search only the rings of cells around the point.

use cloth_core::{Capsule, point_triangle};
use glam::{DVec3, Vec3};

/// Sideways shift of the inside-test rays (m): about a nanometre, along no round direction.
const RAY_SHIFT_M: [f64; 2] = [0.7548776662e-9, 0.5698402910e-9];

/// The skin's triangles in a uniform grid, for inside tests and distances (m).
#[derive(Clone, Debug, Default)]
pub struct SkinVolume {
    triangles: Vec<[u32; 3]>,
    positions: Vec<DVec3>,
    /// Grid origin (lower corner), cell edge (m) and cells along x, y, z.
    origin: DVec3,
    cell: f64,
    dims: [usize; 3],
    /// Triangles of cell `c` are `cell_triangles[cell_start[c]..cell_start[c + 1]]`.
    cell_start: Vec<u32>,
    cell_triangles: Vec<u32>,
    /// Fill position of each cell while the grid is rebuilt.
    cursor: Vec<u32>,
}

/// The edges of a triangle mesh that do not close it: used by one triangle only (a hole's
/// rim) or by more than two (a non-manifold fin).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct OpenEdges {
    /// Edges used by exactly one triangle.
    pub boundary: usize,
    /// Edges used by three triangles or more.
    pub non_manifold: usize,
}

impl OpenEdges {
    /// Counts the open edges of the triangle list `indices` (vertices shared by index).
    pub fn of(indices: &[u32]) -> OpenEdges {
        let mut edges: Vec<(u32, u32)> = indices
            .chunks_exact(3)
            .flat_map(|t| [(t[0], t[1]), (t[1], t[2]), (t[2], t[0])])
            .map(|(a, b)| (a.min(b), a.max(b)))
            .collect();
        edges.sort_unstable();
        let mut out = OpenEdges::default();
        let mut i = 0;
        while i < edges.len() {
            let mut j = i + 1;
            while j < edges.len() && edges[j] == edges[i] {
                j += 1;
            }
            match j - i {
                1 => out.boundary += 1,
                2 => {}
                _ => out.non_manifold += 1,
            }
            i = j;
        }
        out
    }

    /// True when every edge is shared by exactly two triangles.
    pub fn is_closed(&self) -> bool {
        self.boundary == 0 && self.non_manifold == 0
    }
}

impl SkinVolume {
    /// The volume of the triangle list `indices` (three vertex indices a triangle, counter-
    /// clockwise seen from outside, as glTF has them); place it with [`SkinVolume::update`].
    pub fn new(indices: &[u32]) -> SkinVolume {
        SkinVolume {
            triangles: indices
                .chunks_exact(3)
                .map(|t| [t[0], t[1], t[2]])
                .collect(),
            ..SkinVolume::default()
        }
    }

    /// Number of triangles.
    pub fn triangle_count(&self) -> usize {
        self.triangles.len()
    }

    /// Places the mesh at vertex `positions` (m; e.g. the skinned pose) and rebuilds the grid.
    /// Triangles naming a vertex beyond `positions` are left out.
    pub fn update(&mut self, positions: &[Vec3]) {
        self.positions.clear();
        self.positions
            .extend(positions.iter().map(|p| p.as_dvec3()));
        let n = self.positions.len() as u32;
        let (mut lo, mut hi) = (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY));
        for t in &self.triangles {
            if t.iter().all(|&v| v < n) {
                for &v in t {
                    let p = self.positions[v as usize];
                    lo = lo.min(p);
                    hi = hi.max(p);
                }
            }
        }
        self.cell_start.clear();
        self.cell_triangles.clear();
        if !(lo.cmple(hi).all() && lo.is_finite() && hi.is_finite()) {
            self.dims = [0; 3];
            return;
        }
        // about two cells per triangle over the box, at least 1 mm
        let pad = DVec3::splat(1e-4);
        let (lo, hi) = (lo - pad, hi + pad);
        let size = hi - lo;
        let target = (2 * self.triangles.len()).max(1) as f64;
        let volume = size.x * size.y * size.z;
        self.cell = (volume / target).cbrt().max(1e-3);
        self.origin = lo;
        let dim = |s: f64| ((s / self.cell).ceil() as usize).clamp(1, 512);
        self.dims = [dim(size.x), dim(size.y), dim(size.z)];
        let cells = self.dims[0] * self.dims[1] * self.dims[2];
        self.cell_start.resize(cells + 1, 0);
        // counting pass, prefix sums, then fill through a cursor per cell (compressed rows)
        self.cursor.clear();
        for pass in 0..2 {
            for (k, t) in self.triangles.iter().enumerate() {
                if !t.iter().all(|&v| v < n) {
                    continue;
                }
                let ps = t.map(|v| self.positions[v as usize]);
                let a = self.key(ps[0].min(ps[1]).min(ps[2]));
                let b = self.key(ps[0].max(ps[1]).max(ps[2]));
                for z in a[2]..=b[2] {
                    for y in a[1]..=b[1] {
                        for x in a[0]..=b[0] {
                            let c = self.index([x, y, z]);
                            if pass == 0 {
                                self.cell_start[c + 1] += 1;
                            } else {
                                self.cell_triangles[self.cursor[c] as usize] = k as u32;
                                self.cursor[c] += 1;
                            }
                        }
                    }
                }
            }
            if pass == 0 {
                for c in 0..cells {
                    self.cell_start[c + 1] += self.cell_start[c];
                }
                self.cell_triangles
                    .resize(self.cell_start[cells] as usize, 0);
                self.cursor.extend_from_slice(&self.cell_start[..cells]);
            }
        }
    }

    /// Cell coordinates of `p`, clamped into the grid. No `floor`: below 0 the clamp gives 0
    /// either way, and from 0 up the cast truncates, which is the floor (without SSE4.1 a
    /// `floor` is a call into libm: 3.6 % of the default project's run, measured by perf).
    fn key(&self, p: DVec3) -> [usize; 3] {
        let k = (p - self.origin) / self.cell;
        let c = |v: f64, d: usize| (v.max(0.0) as usize).min(d - 1);
        [
            c(k.x, self.dims[0]),
            c(k.y, self.dims[1]),
            c(k.z, self.dims[2]),
        ]
    }

    fn index(&self, k: [usize; 3]) -> usize {
        (k[2] * self.dims[1] + k[1]) * self.dims[0] + k[0]
    }

    fn cell_list(&self, c: usize) -> &[u32] {
        &self.cell_triangles[self.cell_start[c] as usize..self.cell_start[c + 1] as usize]
    }

    fn corners(&self, t: u32) -> [DVec3; 3] {
        self.triangles[t as usize].map(|v| self.positions[v as usize])
    }

    /// The grid's far corner (m): its origin plus its cells.
    fn grid_end(&self) -> DVec3 {
        self.origin
            + DVec3::new(
                self.dims[0] as f64,
                self.dims[1] as f64,
                self.dims[2] as f64,
            ) * self.cell
    }

    fn in_grid(&self, p: DVec3) -> bool {
        if self.dims[0] == 0 {
            return false;
        }
        let hi = self.grid_end();
        p.cmpge(self.origin).all() && p.cmplt(hi).all()
    }

    /// Winding number of the mesh around `p` counted along the ray from `p` along `axis`,
    /// towards the nearer end of the grid (fewer cells to visit).
    fn ray_winding(&self, p: DVec3, axis: usize) -> i32 {
        let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
        let mut k = self.key(p);
        // The ray is shifted sideways by a nanometre in an irrational direction, so that it
        // does not pass exactly through an edge or vertex shared by triangles (which the
        // strict test below would count in none or both of them) for meshes on round numbers.
        let (pu, pv) = (p[u] + RAY_SHIFT_M[0], p[v] + RAY_SHIFT_M[1]);
        let start = k[axis];
        let forward = 2 * start >= self.dims[axis];
        let cells = if forward {
            start..self.dims[axis]
        } else {
            0..start + 1
        };
        let mut w = 0;
        for along in cells {
            k[axis] = along;
            for &t in self.cell_list(self.index(k)) {
                let [a, b, c] = self.corners(t);
                // edge functions in the plane across the ray
                let e = |p0: DVec3, p1: DVec3| {
                    (p1[u] - p0[u]) * (pv - p0[v]) - (p1[v] - p0[v]) * (pu - p0[u])
                };
                let (wa, wb, wc) = (e(b, c), e(c, a), e(a, b));
                let sum = wa + wb + wc;
                let inside_2d =
                    (wa > 0.0 && wb > 0.0 && wc > 0.0) || (wa < 0.0 && wb < 0.0 && wc < 0.0);
                if !inside_2d {
                    continue;
                }
                let x = (wa * a[axis] + wb * b[axis] + wc * c[axis]) / sum;
                if (forward && x <= p[axis]) || (!forward && x >= p[axis]) {
                    continue;
                }
                // count each crossing once: in the cell along the ray that holds it
                let kx = (x - self.origin[axis]) / self.cell;
                let kx = (kx.max(0.0) as usize).min(self.dims[axis] - 1);
                if kx != along {
                    continue;
                }
                // the triangle's normal along the ray: + leaves the volume, − enters it
                w += if (sum > 0.0) == forward { 1 } else { -1 };
            }
        }
        w
    }

    /// True when `p` is inside the skin (non-zero winding number on at least two of three
    /// axis rays; the third is cast only when the first two disagree).
    pub fn contains(&self, p: DVec3) -> bool {
        if !self.in_grid(p) {
            return false;
        }
        let x = self.ray_winding(p, 0) != 0;
        if x == (self.ray_winding(p, 1) != 0) {
            return x;
        }
        self.ray_winding(p, 2) != 0
    }

    /// Distance from `p` to the nearest triangle (m); infinite for an empty mesh.
    pub fn distance(&self, p: DVec3) -> f64 {
        if self.dims[0] == 0 {
            return f64::INFINITY;
        }
        let centre = self.key(p);
        // how far p lies outside the grid, so rings start counting from the grid's edge
        let hi = self.grid_end();
        let outside = (self.origin - p).max(p - hi).max(DVec3::ZERO).length();
        let max_ring = self.dims[0].max(self.dims[1]).max(self.dims[2]) as i64;
        let mut best = f64::INFINITY;
        for ring in 0..=max_ring {
            for dz in -ring..=ring {
                for dy in -ring..=ring {
                    for dx in -ring..=ring {
                        if dx.abs().max(dy.abs()).max(dz.abs()) != ring {
                            continue;
                        }
                        let k = [
                            centre[0] as i64 + dx,
                            centre[1] as i64 + dy,
                            centre[2] as i64 + dz,
                        ];
                        if (0..3).any(|i| k[i] < 0 || k[i] >= self.dims[i] as i64) {
                            continue;
                        }
                        let c = self.index(k.map(|x| x as usize));
                        for &t in self.cell_list(c) {
                            let [a, b, cc] = self.corners(t);
                            best = best.min(triangle_distance(p, a, b, cc));
                        }
                    }
                }
            }
            // anything beyond `ring` cells is at least this far
            if best <= outside + ring as f64 * self.cell {
                break;
            }
        }
        best
    }

    /// How deep `p` is inside the skin (distance to the nearest triangle, m), None outside.
    pub fn depth(&self, p: DVec3) -> Option<f64> {
        self.contains(p).then(|| self.distance(p))
    }
}

/// Distance from `p` to triangle `abc` (m): along the normal when the point's foot on the
/// plane lies in the triangle ([`cloth_core::point_triangle`]), else to the nearest edge (a
/// zero-radius [`Capsule`]'s distance: the nearest point of a segment). A degenerate triangle
/// is its edges.
fn triangle_distance(p: DVec3, a: DVec3, b: DVec3, c: DVec3) -> f64 {
    if let Some(pt) = point_triangle(p, a, b, c)
        && pt.inside(0.0)
    {
        return pt.distance.abs();
    }
    [(a, b), (b, c), (c, a)]
        .iter()
        .map(|&(u, v)| Capsule::new(u, v, 0.0).signed_distance(p).0)
        .fold(f64::INFINITY, f64::min)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn triangle_distance_is_exact_in_every_region_of_the_triangle() {
        let (a, b, c) = (
            DVec3::ZERO,
            DVec3::new(2.0, 0.0, 0.0),
            DVec3::new(0.0, 2.0, 0.0),
        );
        let d = |p: DVec3| triangle_distance(p, a, b, c);
        let near = |x: f64, y: f64| (x - y).abs() < 1e-15;
        // over the face (either side): the height
        assert!(near(d(DVec3::new(0.5, 0.5, 0.3)), 0.3));
        assert!(near(d(DVec3::new(0.5, 0.5, -0.3)), 0.3));
        // beyond each corner: the distance to the corner
        assert!(near(d(DVec3::new(-3.0, -4.0, 0.0)), 5.0));
        assert!(near(d(DVec3::new(5.0, -4.0, 0.0)), 5.0));
        assert!(near(d(DVec3::new(0.0, 5.0, 4.0)), 5.0));
        // beyond each edge: the distance to the edge
        assert!(near(d(DVec3::new(1.0, -0.5, 0.0)), 0.5));
        assert!(near(d(DVec3::new(-0.5, 1.0, 1.2)), 1.3));
        let off = DVec3::new(1.0, 1.0, 0.0) + DVec3::new(1.0, 1.0, 0.0).normalize() * 0.6;
        assert!((d(off) - 0.6).abs() < 1e-15);
        // a degenerate triangle is its edges
        let flat = triangle_distance(DVec3::new(1.0, 1.0, 0.0), a, b, 2.0 * b);
        assert!(near(flat, 1.0));
    }

    /// The closed box [-h, h]³, triangles counter-clockwise seen from outside.
    fn cube(h: f32) -> (Vec<Vec3>, Vec<u32>) {
        let mut pos = Vec::new();
        for i in 0..8 {
            let s = |b: usize| if i & b != 0 { h } else { -h };
            pos.push(Vec3::new(s(1), s(2), s(4)));
        }
        // faces as quads (outward by the right-hand rule), split along a diagonal
        let quads = [
            [0, 4, 6, 2], // -x
            [1, 3, 7, 5], // +x
            [0, 1, 5, 4], // -y
            [2, 6, 7, 3], // +y
            [0, 2, 3, 1], // -z
            [4, 5, 7, 6], // +z
        ];
        let mut idx = Vec::new();
        for q in quads {
            idx.extend([q[0], q[1], q[2], q[0], q[2], q[3]]);
        }
        (pos, idx)
    }

    /// An icosphere of radius `r` subdivided `n` times (outward triangles, shared vertices).
    fn icosphere(r: f32, n: usize) -> (Vec<Vec3>, Vec<u32>) {
        let t = (1.0 + 5f32.sqrt()) / 2.0;
        let mut pos: Vec<Vec3> = [
            [-1.0, t, 0.0],
            [1.0, t, 0.0],
            [-1.0, -t, 0.0],
            [1.0, -t, 0.0],
            [0.0, -1.0, t],
            [0.0, 1.0, t],
            [0.0, -1.0, -t],
            [0.0, 1.0, -t],
            [t, 0.0, -1.0],
            [t, 0.0, 1.0],
            [-t, 0.0, -1.0],
            [-t, 0.0, 1.0],
        ]
        .iter()
        .map(|p| Vec3::from_array(*p).normalize())
        .collect();
        let mut tris: Vec<[u32; 3]> = vec![
            [0, 11, 5],
            [0, 5, 1],
            [0, 1, 7],
            [0, 7, 10],
            [0, 10, 11],
            [1, 5, 9],
            [5, 11, 4],
            [11, 10, 2],
            [10, 7, 6],
            [7, 1, 8],
            [3, 9, 4],
            [3, 4, 2],
            [3, 2, 6],
            [3, 6, 8],
            [3, 8, 9],
            [4, 9, 5],
            [2, 4, 11],
            [6, 2, 10],
            [8, 6, 7],
            [9, 8, 1],
        ];
        for _ in 0..n {
            let mut mid = std::collections::HashMap::new();
            let mut next = Vec::new();
            for [a, b, c] in tris {
                let mut m = |i: u32, j: u32| {
                    *mid.entry((i.min(j), i.max(j))).or_insert_with(|| {
                        pos.push(((pos[i as usize] + pos[j as usize]) * 0.5).normalize());
                        pos.len() as u32 - 1
                    })
                };
                let (ab, bc, ca) = (m(a, b), m(b, c), m(c, a));
                next.extend([[a, ab, ca], [b, bc, ab], [c, ca, bc], [ab, bc, ca]]);
            }
            tris = next;
        }
        let pos = pos.into_iter().map(|p| p * r).collect();
        (pos, tris.into_iter().flatten().collect())
    }

    fn volume(pos: &[Vec3], idx: &[u32]) -> SkinVolume {
        let mut v = SkinVolume::new(idx);
        v.update(pos);
        v
    }

    #[test]
    fn box_inside_outside_and_depth_are_exact() {
        let (pos, idx) = cube(1.0);
        assert!(OpenEdges::of(&idx).is_closed());
        let v = volume(&pos, &idx);
        assert_eq!(v.triangle_count(), 12);
        // the centre lies on every face diagonal's line of sight: the exact-edge case
        assert_eq!(v.depth(DVec3::ZERO), Some(1.0));
        let d = v.depth(DVec3::new(0.5, 0.2, -0.1)).unwrap();
        assert!((d - 0.5).abs() < 1e-12, "{d}");
        let d = v.depth(DVec3::new(-0.2, -0.97, 0.3)).unwrap();
        assert!((d - 0.03).abs() < 1e-9, "{d}");
        for p in [
            DVec3::new(1.01, 0.0, 0.0),
            DVec3::new(0.0, -1.5, 0.0),
            DVec3::new(0.3, 0.3, 2.0),
            DVec3::new(-3.0, 0.0, 0.0),
            DVec3::new(1.2, 1.2, 1.2),
        ] {
            assert!(!v.contains(p), "{p} is outside");
            assert_eq!(v.depth(p), None);
        }
        // distance outside: to the face, the edge, the corner
        assert!((v.distance(DVec3::new(1.5, 0.0, 0.0)) - 0.5).abs() < 1e-12);
        assert!((v.distance(DVec3::new(1.3, 1.4, 0.0)) - 0.5).abs() < 1e-9);
        let corner = v.distance(DVec3::new(2.0, 2.0, 2.0));
        assert!((corner - 3f64.sqrt()).abs() < 1e-9, "{corner}");
    }

    #[test]
    fn sphere_inside_matches_the_radius_and_depth_the_facets() {
        let (pos, idx) = icosphere(0.3, 3);
        assert!(OpenEdges::of(&idx).is_closed());
        let v = volume(&pos, &idx);
        // a 3-times subdivided icosphere's facets lie within 1.5 mm inside the sphere of 0.3 m
        let sag = 0.0015;
        let mut k = 0u32;
        for i in 0..400 {
            let f = i as f64;
            let dir = DVec3::new((f * 0.37).sin(), (f * 0.91).cos(), (f * 0.53).sin()).normalize();
            let r = 0.6 * (f * 0.271).fract();
            let p = dir * r;
            if (r - 0.3).abs() > sag {
                assert_eq!(v.contains(p), r < 0.3, "r = {r}");
                k += 1;
            }
            if let Some(d) = v.depth(p) {
                let to_sphere = 0.3 - r;
                assert!(
                    d <= to_sphere + 1e-9 && d >= to_sphere - sag,
                    "depth {d} at r {r}"
                );
            }
        }
        assert!(k > 350);
    }

    #[test]
    fn overlapping_parts_count_as_inside_and_a_small_hole_does_not_flip() {
        // two overlapping boxes: parity would call their overlap outside
        let (mut pos, mut idx) = cube(1.0);
        let (p2, i2) = cube(1.0);
        let off = pos.len() as u32;
        pos.extend(p2.iter().map(|p| *p + Vec3::new(1.0, 0.3, 0.2)));
        idx.extend(i2.iter().map(|i| i + off));
        let v = volume(&pos, &idx);
        assert!(v.contains(DVec3::new(0.5, 0.1, 0.1)));
        assert!(v.contains(DVec3::new(1.6, 0.1, 0.1)));
        assert!(!v.contains(DVec3::new(2.5, 0.1, 0.1)));
        // a box missing one triangle of its +x face: the +x ray escapes, the others do not
        let (pos, mut idx) = cube(1.0);
        idx.drain(3..6);
        assert_eq!(OpenEdges::of(&idx).boundary, 3);
        let v = volume(&pos, &idx);
        assert!(v.contains(DVec3::new(0.1, -0.2, 0.3)));
        assert!(!v.contains(DVec3::new(0.1, -0.2, 1.3)));
    }

    #[test]
    fn update_reuses_the_buffers_and_follows_the_pose() {
        let (pos, idx) = cube(0.5);
        let mut v = volume(&pos, &idx);
        let cap = (v.cell_triangles.capacity(), v.cell_start.capacity());
        let moved: Vec<Vec3> = pos.iter().map(|p| *p + Vec3::X * 2.0).collect();
        v.update(&moved);
        assert!(!v.contains(DVec3::ZERO));
        assert!(v.contains(DVec3::new(2.0, 0.0, 0.0)));
        v.update(&pos);
        assert!(v.contains(DVec3::ZERO));
        assert_eq!((v.cell_triangles.capacity(), v.cell_start.capacity()), cap);
        // an empty volume contains nothing
        let empty = volume(&[], &[]);
        assert!(!empty.contains(DVec3::ZERO));
        assert_eq!(empty.distance(DVec3::ZERO), f64::INFINITY);
    }
}
