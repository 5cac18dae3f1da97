//! Broad phase of cloth-cloth contact: which points come near which triangles, and which edges
//! near which edges, while the points keep within their windows.
//!
//! Every primitive has an axis-aligned box: a point's box holds its motion over the substep
//! (start and end), grown by half the contact radius and the skin; an edge's and a triangle's
//! box is the union of their corners' boxes. The boxes go into the uniform grid the crossing
//! count uses too ([`crate::box_grid`]), its cells as wide as the mean triangle box.

use crate::box_grid::BoxGrid;
use glam::DVec3;

/// The kind of a box, from its index: points first, then edges, then triangles.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Kind {
    Point,
    Edge,
    Triangle,
}

/// The boxes of one pass and the grid over them, with the buffers kept from pass to pass.
#[derive(Clone, Debug, Default)]
pub(crate) struct BroadPhase {
    /// Points' boxes, then edges', then triangles'.
    grid: BoxGrid,
    /// Number of points and of edges (the index ranges of the kinds).
    points: usize,
    edges: usize,
    /// Number of boxes.
    boxes: usize,
}

impl BroadPhase {
    /// The kind of box `id`.
    #[inline]
    pub(crate) fn kind(&self, id: usize) -> Kind {
        kind(id, self.points, self.edges)
    }

    /// First index of the edges' boxes.
    #[inline]
    pub(crate) fn edge_base(&self) -> usize {
        self.points
    }

    /// First index of the triangles' boxes.
    #[inline]
    pub(crate) fn triangle_base(&self) -> usize {
        self.points + self.edges
    }

    /// Builds the boxes of a pass: point `i`'s box is `point_lo[i] ..= point_hi[i]` (m), grown
    /// by `pad` (m) on every side; edges and triangles take the union of their corners' boxes.
    pub(crate) fn build(
        &mut self,
        point_lo: &[DVec3],
        point_hi: &[DVec3],
        pad: f64,
        edges: &[[u32; 2]],
        triangles: &[[u32; 3]],
    ) {
        let grid = &mut self.grid;
        grid.clear();
        self.points = point_lo.len();
        self.edges = edges.len();
        self.boxes = self.points + self.edges + triangles.len();
        for (lo, hi) in point_lo.iter().zip(point_hi) {
            let (lo, hi) = (*lo - DVec3::splat(pad), *hi + DVec3::splat(pad));
            grid.push(lo, hi, lo.is_finite() && hi.is_finite());
        }
        for e in edges {
            let (a, b) = (e[0] as usize, e[1] as usize);
            let (lo, hi) = (grid.lo(a).min(grid.lo(b)), grid.hi(a).max(grid.hi(b)));
            grid.push(lo, hi, lo.is_finite() && hi.is_finite());
        }
        for t in triangles {
            let [a, b, c] = t.map(|i| i as usize);
            let lo = grid.lo(a).min(grid.lo(b)).min(grid.lo(c));
            let hi = grid.hi(a).max(grid.hi(b)).max(grid.hi(c));
            grid.push(lo, hi, lo.is_finite() && hi.is_finite());
        }
    }

    /// Calls `f(a, b)` once for every pair of overlapping boxes `a < b` that is a point and a
    /// triangle or two edges.
    pub(crate) fn for_each_pair(&mut self, f: impl FnMut(usize, usize)) {
        let (points, edges, tri0) = (self.points, self.edges, self.triangle_base());
        let pairs = |a: usize, b: usize| pairs_with(kind(a, points, edges), kind(b, points, edges));
        self.grid.for_each_pair(tri0..self.boxes, tri0, pairs, f);
    }
}

/// The kind of box `id` with `points` points' and `edges` edges' boxes first.
#[inline]
fn kind(id: usize, points: usize, edges: usize) -> Kind {
    if id < points {
        Kind::Point
    } else if id < points + edges {
        Kind::Edge
    } else {
        Kind::Triangle
    }
}

/// Whether boxes of kinds `a` and `b` make a candidate pair.
#[inline]
fn pairs_with(a: Kind, b: Kind) -> bool {
    matches!(
        (a, b),
        (Kind::Point, Kind::Triangle) | (Kind::Triangle, Kind::Point) | (Kind::Edge, Kind::Edge)
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every overlapping pair of the right kinds, by testing all pairs.
    fn brute(bp: &BroadPhase) -> Vec<(usize, usize)> {
        let n = bp.boxes;
        let mut out = Vec::new();
        for a in 0..n {
            for b in a + 1..n {
                if bp.grid.finite(a)
                    && bp.grid.finite(b)
                    && pairs_with(bp.kind(a), bp.kind(b))
                    && bp.grid.overlap(a, b)
                {
                    out.push((a, b));
                }
            }
        }
        out
    }

    #[test]
    fn the_grid_reports_every_overlapping_pair_once() {
        // a crumpled 9 x 9 sheet, one point flung far (an oversized box) and one NaN point
        let (nx, ny) = (9usize, 9usize);
        let mut seed = 5u64;
        let mut pos = Vec::new();
        for j in 0..ny {
            for i in 0..nx {
                let r = crate::spring_runs::test_noise(&mut seed);
                pos.push(DVec3::new(
                    i as f64 * 0.05,
                    (r * 7.0).sin() * 0.03,
                    j as f64 * 0.05,
                ));
            }
        }
        let mut vel = vec![DVec3::ZERO; pos.len()];
        vel[40] = DVec3::splat(300.0);
        pos[7] = DVec3::NAN;
        let triangles = crate::grid_triangles(nx, ny);
        let edges = crate::cloth_contact::unique_edges(&triangles);
        let mut bp = BroadPhase::default();
        let end: Vec<DVec3> = pos.iter().zip(&vel).map(|(x, v)| *x + *v / 60.0).collect();
        let lo: Vec<DVec3> = pos.iter().zip(&end).map(|(a, b)| a.min(*b)).collect();
        let hi: Vec<DVec3> = pos.iter().zip(&end).map(|(a, b)| a.max(*b)).collect();
        bp.build(&lo, &hi, 0.01, &edges, &triangles);
        let mut got = Vec::new();
        bp.for_each_pair(|a, b| got.push((a, b)));
        assert!(bp.grid.had_oversized(), "the flung point is tested apart");
        got.sort_unstable();
        let want = brute(&bp);
        assert!(want.len() > 100, "{} pairs", want.len());
        assert_eq!(got, want);
    }
}
