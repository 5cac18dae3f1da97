//! The render mesh: finer than (or equal to) the simulation mesh, each vertex a bilinear blend
//! of its cell's points, with the seam column doubled so that a texture wraps.

use super::RenderMesh;
use super::layout::RingLayout;
use crate::units::CM;

/// The render mesh over `rings` with `s` render vertices per cell edge; its triangles face the
/// way the simulation triangles do (`outward`: the cells' natural order faces outward).
pub(super) fn render_mesh(rings: &RingLayout, s: usize, outward: bool) -> RenderMesh {
    let n = rings.columns;
    let ring_circ = &rings.ring_circumference_m;
    let hem_v = rings.hem_m();
    let rings_v = &rings.below_fold_m;
    let nr = rings_v.len();
    let cols = n * s + 1;
    let rows = (nr - 1) * s + 1;
    let mut uvs = Vec::with_capacity(cols * rows);
    let mut sources = Vec::with_capacity(cols * rows);
    for rj in 0..rows {
        let j0 = (rj / s).min(nr - 2);
        let fv = (rj - j0 * s) as f64 / s as f64;
        let j1 = j0 + 1;
        let v = rings_v[j0] + fv * (rings_v[j1] - rings_v[j0]);
        let circ = ring_circ[j0] + fv * (ring_circ[j1] - ring_circ[j0]);
        for ci in 0..cols {
            let i0 = (ci / s).min(n - 1);
            let fu = (ci - i0 * s) as f64 / s as f64;
            let i1 = i0 + 1;
            let p = |i: usize, j: usize| rings.index(i, j);
            let (fu32, fv32) = (fu as f32, fv as f32);
            sources.push([
                (p(i0, j0), (1.0 - fu32) * (1.0 - fv32)),
                (p(i1, j0), fu32 * (1.0 - fv32)),
                (p(i0, j1), (1.0 - fu32) * fv32),
                (p(i1, j1), fu32 * fv32),
            ]);
            uvs.push([
                ci as f64 / s as f64 * circ / n as f64 / CM,
                (hem_v - v) / CM,
            ]);
        }
    }
    let mut triangles = Vec::with_capacity(2 * (cols - 1) * (rows - 1));
    for rj in 0..rows - 1 {
        for ci in 0..cols - 1 {
            let a = (rj * cols + ci) as u32;
            let quad = [a, a + 1, a + 1 + cols as u32, a + cols as u32];
            push_quad(&mut triangles, quad, outward);
        }
    }
    RenderMesh {
        uvs_cm: uvs,
        triangles,
        sources,
    }
}

/// Two triangles of the quad `[a, b, c, d]` (in the cells' natural order: along the ring, then
/// down), wound counter-clockwise seen from outside: as given when `outward`, else reversed.
pub(super) fn push_quad(triangles: &mut Vec<[u32; 3]>, [a, b, c, d]: [u32; 4], outward: bool) {
    if outward {
        triangles.push([a, b, d]);
        triangles.push([b, c, d]);
    } else {
        triangles.push([a, d, b]);
        triangles.push([b, d, c]);
    }
}
