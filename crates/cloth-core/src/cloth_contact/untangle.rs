//! Untangling: a cloth that is found crossing itself (a tangled start, an edit, a pair the
//! contact missed) is pulled back through itself instead of having the crossing locked in by
//! the contact's remembered sides.
//!
//! The method is the global intersection analysis of Baraff, Witkin & Kass 2003 (*Untangling
//! cloth*, §3), with the push of Volino & Magnenat-Thalmann 2006 reduced to a translation:
//! 1. **Check** ([`ClothContact::check_tangles`], once a frame and only then): the crossing
//!    triangle pairs, exactly (the box grid and the segment-through-triangle test of the
//!    crossing count). No crossing, nothing more is done; for an untangled cloth this check is
//!    the whole cost.
//! 2. **Regions.** Each edge that passes through a triangle of a crossing pair is *cut*. The
//!    points joined by uncut edges form regions; a sheet crossed by a contour that ends at its
//!    border (a sheet passed part way through another) or closes on itself (a fold poked
//!    through) falls into several. In each sheet the largest region stays; every other region
//!    is the part that passed through and is pushed back.
//! 3. **Direction.** A pushed region goes along the sum, over its cut edges, of the crossed
//!    triangle's unit normal pointed at the side of the edge's end outside the region: back
//!    through the surfaces it passed, the way its own border went.
//! 4. **Push** (every XPBD substep and after every force-based step, while a crossing pair of
//!    the last check still crosses one of its points): each free point of the region moves by
//!    [`SPEED`] × the substep along the direction, after the contact's projection. Contact is
//!    not enforced on any candidate with a point in a pushed region (their remembered sides
//!    are what locks the crossing in); when a region is free at a check its points are
//!    released and every candidate is collected again with the sides the pairs are on now.
//!
//! Limits: a region is moved whole, so a pushed part pulls its springs; two surfaces whose
//! contour splits neither (each larger than the other's crossing region, a contour ending on
//! both borders) are left as they are; the check runs at frame ends, so a region freed early in
//! a frame is held still (not pushed) until the next one.

use super::ClothContact;
use crate::box_grid::BoxGrid;
use crate::self_intersection::{orientation, triangles_cross};
use glam::DVec3;
use std::time::Instant;

/// How fast a pushed region moves back through the cloth, m/s: a 5 cm tangle comes apart in
/// 0.1 s, slowly enough for the springs to follow within a substep.
const SPEED: f64 = 0.5;

/// No region (an index of [`Untangle::slot`]).
const NONE: u32 = u32::MAX;

/// A region being pushed back through the cloth.
#[derive(Clone, Copy, Debug)]
struct Region {
    /// Unit direction of the push.
    dir: DVec3,
    /// Whether a crossing pair touching it still crosses (at this substep).
    active: bool,
}

/// The state of the untangling: the crossing pairs of the last check, the regions pushed and
/// the buffers of both (grown to the mesh, then kept).
#[derive(Clone, Debug, Default)]
pub(super) struct Untangle {
    grid: BoxGrid,
    /// Crossing triangle pairs of the last check.
    pairs: Vec<[u32; 2]>,
    /// Cut edges of the last check: the edge's ends and the triangle it passes through.
    cuts: Vec<[u32; 3]>,
    /// Union-find parents over the points (regions).
    parent: Vec<u32>,
    /// Union-find parents over the points joined by every edge (sheets), built once.
    sheet: Vec<u32>,
    /// Points in each region (indexed by its root).
    size: Vec<u32>,
    /// The largest region of each sheet (indexed by the sheet's root).
    largest: Vec<u32>,
    /// Each region root's index in `regions`, or [`NONE`].
    slot: Vec<u32>,
    regions: Vec<Region>,
    /// Each point's region index in `regions`, or [`NONE`] (its candidates are not enforced).
    region_of: Vec<u32>,
    /// Whether any point has a region.
    any: bool,
    /// Whether a check has run.
    checked: bool,
    /// The solver time of the last check when it was at a frame's end (s), while the cloth is
    /// known to be as checked: its count is then the frame end's crossing count.
    frame_end: Option<f64>,
    /// How far a region moves in one substep, m.
    step: f64,
}

impl Untangle {
    /// Whether contact is not enforced on a pair of points `ids`: one of them is being pushed.
    #[inline]
    pub(super) fn exempt(&self, ids: &[usize; 4]) -> bool {
        self.any && ids.iter().any(|&i| self.region_of[i] != NONE)
    }

    /// Moves the pushed regions of `pos` (m) one substep back through the cloth: the free
    /// points (inverse mass `w > 0`, 1/kg) of each region a crossing pair of which still
    /// crosses.
    pub(super) fn push(&mut self, pos: &mut [DVec3], w: &[f64], triangles: &[[u32; 3]]) {
        if !self.any {
            return;
        }
        for r in &mut self.regions {
            r.active = false;
        }
        for &[a, b] in &self.pairs {
            let (ta, tb) = (triangles[a as usize], triangles[b as usize]);
            let corners = |t: [u32; 3]| t.map(|i| pos[i as usize]);
            if !triangles_cross(corners(ta), corners(tb)) {
                continue;
            }
            for i in ta.into_iter().chain(tb) {
                let r = self.region_of[i as usize];
                if r != NONE {
                    self.regions[r as usize].active = true;
                }
            }
        }
        for (i, x) in pos.iter_mut().enumerate() {
            let r = self.region_of[i];
            if r != NONE && w[i] > 0.0 && self.regions[r as usize].active {
                *x += self.regions[r as usize].dir * self.step;
            }
        }
    }

    /// Finds the crossing pairs of `triangles` at `pos` (m) and the regions to push (see the
    /// module doc); returns whether points were released (pushed before, not now).
    fn check(&mut self, pos: &[DVec3], triangles: &[[u32; 3]], edges: &[[u32; 2]]) -> bool {
        self.checked = true;
        self.pairs.clear();
        self.grid.clear();
        for t in triangles {
            let [a, b, c] = t.map(|i| pos[i as usize]);
            let ok = a.is_finite() && b.is_finite() && c.is_finite();
            self.grid.push(a.min(b).min(c), a.max(b).max(c), ok);
        }
        let n = triangles.len();
        let pairs = &mut self.pairs;
        self.grid.for_each_pair(
            0..n,
            n,
            |a, b| !triangles[a].iter().any(|i| triangles[b].contains(i)),
            |a, b| {
                let corners = |t: [u32; 3]| t.map(|i| pos[i as usize]);
                if triangles_cross(corners(triangles[a]), corners(triangles[b])) {
                    pairs.push([a as u32, b as u32]);
                }
            },
        );
        let was = self.any;
        if self.pairs.is_empty() {
            self.clear_regions();
            return was;
        }
        self.find_regions(pos, triangles, edges)
    }

    /// No region pushed.
    fn clear_regions(&mut self) {
        if self.any {
            self.region_of.fill(NONE);
        }
        self.regions.clear();
        self.any = false;
    }

    /// The cut edges, the regions and their pushes of the crossing pairs found; returns
    /// whether a point pushed before is not now.
    fn find_regions(&mut self, pos: &[DVec3], triangles: &[[u32; 3]], edges: &[[u32; 2]]) -> bool {
        let points = pos.len();
        if self.sheet.len() != points {
            self.sheet = (0..points as u32).collect();
            for &[a, b] in edges {
                union(&mut self.sheet, a, b);
            }
            for i in 0..points as u32 {
                let root = find(&mut self.sheet, i);
                self.sheet[i as usize] = root;
            }
            self.region_of = vec![NONE; points];
        }
        self.cuts.clear();
        for &[a, b] in &self.pairs {
            let (ta, tb) = (triangles[a as usize], triangles[b as usize]);
            for (x, y) in [(ta, b), (tb, a)] {
                let through = triangles[y as usize].map(|i| pos[i as usize]);
                for k in 0..3 {
                    let (p, q) = (x[k], x[(k + 1) % 3]);
                    if edge_through(pos[p as usize], pos[q as usize], &through) {
                        self.cuts.push([p.min(q), p.max(q), y]);
                    }
                }
            }
        }
        self.cuts.sort_unstable();
        self.cuts.dedup();
        // regions: the points joined by uncut edges
        self.parent.clear();
        self.parent.extend(0..points as u32);
        for &[a, b] in edges {
            let cut = self.cuts.binary_search_by(|c| [c[0], c[1]].cmp(&[a, b]));
            if cut.is_err() {
                union(&mut self.parent, a, b);
            }
        }
        self.size.clear();
        self.size.resize(points, 0);
        for i in 0..points as u32 {
            let root = find(&mut self.parent, i);
            self.parent[i as usize] = root;
            self.size[root as usize] += 1;
        }
        // the largest region of each sheet (the lowest root among equals) stays
        self.largest.clear();
        self.largest.resize(points, NONE);
        for i in 0..points {
            if self.parent[i] as usize != i {
                continue;
            }
            let s = self.sheet[i] as usize;
            let best = self.largest[s];
            if best == NONE || self.size[i] > self.size[best as usize] {
                self.largest[s] = i as u32;
            }
        }
        // every other region touching a cut is pushed along its cut edges' normals
        self.slot.clear();
        self.slot.resize(points, NONE);
        self.regions.clear();
        for &[p, q, y] in &self.cuts {
            let [ya, yb, yc] = triangles[y as usize].map(|i| pos[i as usize]);
            let normal = (yb - ya).cross(yc - ya).normalize_or_zero();
            for (inner, outer) in [(p, q), (q, p)] {
                let root = self.parent[inner as usize];
                if root == self.parent[outer as usize]
                    || self.largest[self.sheet[root as usize] as usize] == root
                {
                    continue;
                }
                let side = normal.dot(pos[outer as usize] - ya).signum();
                let slot = &mut self.slot[root as usize];
                if *slot == NONE {
                    *slot = self.regions.len() as u32;
                    self.regions.push(Region {
                        dir: DVec3::ZERO,
                        active: false,
                    });
                }
                self.regions[*slot as usize].dir += normal * side;
            }
        }
        for r in &mut self.regions {
            r.dir = r.dir.normalize_or_zero();
        }

        self.any = false;
        let mut released = false;
        for i in 0..points {
            let slot = self.slot[self.parent[i] as usize];
            released |= self.region_of[i] != NONE && slot == NONE;
            self.region_of[i] = slot;
            self.any |= slot != NONE;
        }
        released
    }
}

impl Untangle {
    /// A copy of its state, without the scratch of the check (allocates it).
    pub(super) fn save(&self) -> Untangle {
        let mut out = Untangle::default();
        out.restore(self);
        out
    }

    /// Puts the state of `saved` back, into its own buffers (the scratch of the check stays).
    pub(super) fn restore(&mut self, saved: &Untangle) {
        // every field named: a field added later must be sorted into state or scratch here
        let Untangle {
            grid: _,
            pairs,
            cuts: _,
            parent: _,
            sheet,
            size: _,
            largest: _,
            slot: _,
            regions,
            region_of,
            any,
            checked,
            frame_end,
            step,
        } = saved;
        self.pairs.clone_from(pairs);
        self.sheet.clone_from(sheet);
        self.regions.clone_from(regions);
        self.region_of.clone_from(region_of);
        self.any = *any;
        self.checked = *checked;
        self.frame_end = *frame_end;
        self.step = *step;
    }

    /// Heap bytes of its state.
    pub(super) fn heap_bytes(&self) -> usize {
        std::mem::size_of_val(self.pairs.as_slice())
            + std::mem::size_of_val(self.sheet.as_slice())
            + std::mem::size_of_val(self.regions.as_slice())
            + std::mem::size_of_val(self.region_of.as_slice())
    }
}

impl ClothContact {
    /// The check of the untangling at positions `pos` (m), for substeps of `substep_s` (s):
    /// the crossing pairs and the regions to push back (module doc). With `first_only` it
    /// runs only when no check has run yet (a solver's first frame). Points released from a
    /// push make every candidate be collected again with its present side. `frame_end` is the
    /// solver's time when the check is at the end of a frame ([`Self::frame_end_crossings`]).
    pub(crate) fn check_tangles(
        &mut self,
        pos: &[DVec3],
        substep_s: f64,
        first_only: bool,
        frame_end: Option<f64>,
    ) {
        if first_only && self.untangle.checked {
            return;
        }
        self.untangle.frame_end = frame_end;
        let t0 = Instant::now();
        self.untangle.step = SPEED * substep_s;
        let released = self.untangle.check(pos, &self.triangles, &self.edges);
        if released {
            self.collected = false;
        }
        self.timing.tangled_pairs = self.untangle.pairs.len();
        self.timing.untangle_checks += 1;
        self.timing.untangle_s += t0.elapsed().as_secs_f64();
    }

    /// The crossing triangle pairs of the check at the end of the frame that ended at `time`
    /// (s), if that is the last check: the count of `SelfIntersections` over the contact's
    /// triangles, already made.
    pub(crate) fn frame_end_crossings(&self, time: f64) -> Option<usize> {
        (self.untangle.frame_end == Some(time)).then_some(self.untangle.pairs.len())
    }

    /// The cloth may have changed since the last check (a new time, a restored snapshot).
    pub(crate) fn forget_frame_end(&mut self) {
        self.untangle.frame_end = None;
    }
}

/// Whether the segment `p q` has its ends strictly on either side of the plane of triangle
/// `t` and meets the closed triangle (exact). Unlike the crossing count's test an edge through
/// a triangle's edge or corner counts: a region must not stay joined through an edge that
/// only grazes the other surface (two sheets of one grid folded onto each other meet along
/// their grid lines).
fn edge_through(p: DVec3, q: DVec3, [a, b, c]: &[DVec3; 3]) -> bool {
    let (sp, sq) = (orientation(*a, *b, *c, p), orientation(*a, *b, *c, q));
    if sp * sq >= 0 {
        return false;
    }
    let s = [
        orientation(p, q, *a, *b),
        orientation(p, q, *b, *c),
        orientation(p, q, *c, *a),
    ];
    s.iter().all(|&k| k >= 0) || s.iter().all(|&k| k <= 0)
}

/// The root of `i` in the union-find `parent` (halving the paths on the way).
fn find(parent: &mut [u32], mut i: u32) -> u32 {
    while parent[i as usize] != i {
        let up = parent[parent[i as usize] as usize];
        parent[i as usize] = up;
        i = up;
    }
    i
}

/// Joins the sets of `a` and `b` (the lower root becomes the root).
fn union(parent: &mut [u32], a: u32, b: u32) {
    let (ra, rb) = (find(parent, a), find(parent, b));
    if ra != rb {
        parent[ra.max(rb) as usize] = ra.min(rb);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cloth_contact::unique_edges;
    use crate::self_intersection::grid_triangles;

    /// A 4 x 4 sheet in the plane y = 0 (0.1 m apart, points 0-15) and a 3 x 4 sheet standing
    /// in the plane x = 0.15 through it (points 16-27, rows at y = −0.05, 0.05, 0.15, 0.25): the
    /// standing sheet's lowest row is below the first. Off both grids' lines.
    fn standing_through_flat() -> (Vec<DVec3>, Vec<[u32; 3]>) {
        let mut pos = Vec::new();
        for j in 0..4 {
            for i in 0..4 {
                pos.push(DVec3::new(0.1 * i as f64, 0.0, 0.1 * j as f64));
            }
        }
        for j in 0..4 {
            for i in 0..3 {
                pos.push(DVec3::new(
                    0.15,
                    -0.05 + 0.1 * j as f64,
                    0.08 + 0.07 * i as f64,
                ));
            }
        }
        let mut triangles = grid_triangles(4, 4);
        triangles.extend(grid_triangles(3, 4).iter().map(|t| t.map(|i| i + 16)));
        (pos, triangles)
    }

    #[test]
    fn the_part_through_the_other_sheet_is_its_own_region_pushed_back() {
        let (mut pos, triangles) = standing_through_flat();
        let edges = unique_edges(&triangles);
        let mut u = Untangle::default();
        assert!(
            !u.check(&pos, &triangles, &edges),
            "nothing was pushed before"
        );
        assert!(!u.pairs.is_empty());
        assert_eq!(u.regions.len(), 1, "{:?}", u.regions);
        for i in 0..pos.len() {
            let below = (16..19).contains(&i);
            assert_eq!(u.region_of[i] != NONE, below, "point {i}");
        }
        assert!(
            u.regions[0].dir.y > 0.99,
            "up, where it came from: {}",
            u.regions[0].dir
        );
        assert!(u.exempt(&[16, 0, 1, 2]) && !u.exempt(&[19, 0, 1, 2]));
        // pushed (no springs here) until its pairs are free, then it stops
        u.step = 0.01;
        let w = vec![1.0; pos.len()];
        for _ in 0..20 {
            u.push(&mut pos, &w, &triangles);
        }
        let y = pos[16].y;
        assert!(y > 0.0 && y < 0.02, "just above the flat sheet: {y}");
        assert!(pos[..16].iter().all(|p| p.y == 0.0), "the flat sheet stays");
        // a check now finds nothing and releases the region
        assert!(u.check(&pos, &triangles, &edges));
        assert!(u.pairs.is_empty() && !u.exempt(&[16, 0, 1, 2]));
    }

    #[test]
    fn a_cloth_without_crossings_has_no_region() {
        let (mut pos, triangles) = standing_through_flat();
        for p in &mut pos[16..] {
            p.y += 0.1;
        }
        let mut u = Untangle::default();
        assert!(!u.check(&pos, &triangles, &unique_edges(&triangles)));
        assert!(u.pairs.is_empty() && u.regions.is_empty() && !u.any);
    }
}
