//! Broad phase of cloth-cloth contact: which points come near which triangles, and which edges
//! near which edges, while the points keep within their windows.
//!
//! Every primitive has an axis-aligned box: a point's box is its window (its motion over the
//! substep, stretched along it), grown by half the contact radius and the skin; an edge's and
//! a triangle's box is the union of their corners' boxes. The boxes live in a hashed uniform
//! grid (cells as wide as the mean triangle box at the last rebuild, each cell's boxes in a
//! bucket of a table of buckets, one table for each kind, so that a query scans only the kind
//! it pairs with) that is **refitted**, not rebuilt, when some points get new
//! windows: the boxes of those points and of the edges and triangles holding them leave their
//! old cells and enter their new ones ([`BroadPhase::refit`]), and only they are queried again
//! ([`BroadPhase::query`]). A pair is reported from the one cell holding the lowest corner of
//! the two boxes' overlap, so once however many cells they share. A box covering more than
//! [`MAX_CELLS`] cells (stretched, blown up, a point flying off) stays out of the buckets and is
//! tested against every box instead. The buckets keep their capacity: once grown, nothing is
//! allocated.

use crate::box_grid::MAX_CELLS;
use glam::DVec3;

/// The kind of a box, from its index: points first, then edges, then triangles.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Kind {
    Point,
    Edge,
    Triangle,
}

/// How a box takes part.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Slot {
    /// Non-finite: left out.
    Skipped,
    /// In the buckets of its cells.
    Grid,
    /// Too large for the grid: tested against every box.
    Oversized,
}

/// The boxes of the contact mesh and the hashed grid over them.
#[derive(Clone, Debug, Default)]
pub(crate) struct BroadPhase {
    /// Number of points and of edges (the index ranges of the kinds).
    points: usize,
    edges: usize,
    /// Lower and upper corners of every box (points, edges, triangles), m.
    lo: Vec<DVec3>,
    hi: Vec<DVec3>,
    slots: Vec<Slot>,
    /// The cell of each box's lower corner (set when it enters the grid).
    cell_lo: Vec<[i64; 3]>,
    /// Boxes out of the grid, tested against every box.
    oversized: Vec<u32>,
    /// Grid origin, m, and cells per metre.
    origin: DVec3,
    inv_cell: f64,
    /// Box ids by kind and hashed cell: `table` (a power of two) buckets for the points, then
    /// as many for the edges and for the triangles; a box is in each bucket of its cells once.
    buckets: Vec<Vec<u32>>,
    table: usize,
    /// Edges and triangles holding each point (compressed rows: `first[p]..first[p + 1]` into
    /// `held`, as box ids).
    first: Vec<u32>,
    held: Vec<u32>,
    /// Marks of the boxes renewed by the last refit, and their list.
    renewed: Vec<bool>,
    renewed_list: Vec<u32>,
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

    /// Number of boxes.
    #[inline]
    pub(crate) fn len(&self) -> usize {
        self.lo.len()
    }

    /// Sets up the boxes of the mesh and their grid: point `i`'s box is
    /// `point_lo[i] ..= point_hi[i]` (m) grown by `pad` (m) on every side; edges and triangles
    /// take the union of their corners' boxes. The cells are as wide as the mean triangle box.
    pub(crate) fn rebuild(
        &mut self,
        point_lo: &[DVec3],
        point_hi: &[DVec3],
        pad: f64,
        edges: &[[u32; 2]],
        triangles: &[[u32; 3]],
    ) {
        let points = point_lo.len();
        if self.points != points || self.edges != edges.len() || self.first.is_empty() {
            self.points = points;
            self.edges = edges.len();
            self.index_holders(edges, triangles);
        }
        let n = points + edges.len() + triangles.len();
        self.lo.resize(n, DVec3::ZERO);
        self.hi.resize(n, DVec3::ZERO);
        self.slots.resize(n, Slot::Skipped);
        self.cell_lo.resize(n, [0; 3]);
        self.renewed.resize(n, false);
        for (id, (lo, hi)) in point_lo.iter().zip(point_hi).enumerate() {
            self.lo[id] = *lo - DVec3::splat(pad);
            self.hi[id] = *hi + DVec3::splat(pad);
        }
        for id in points..n {
            self.fit(id, edges, triangles);
        }
        // the cell: the mean triangle box, no smaller than the world / 2^20
        let (mut world_lo, mut world_hi) = (DVec3::splat(f64::INFINITY), DVec3::INFINITY * -1.0);
        let (mut extent, mut counted) = (0.0, 0usize);
        for id in 0..n {
            if finite(self.lo[id], self.hi[id]) {
                world_lo = world_lo.min(self.lo[id]);
                world_hi = world_hi.max(self.hi[id]);
                if id >= self.triangle_base() {
                    extent += (self.hi[id] - self.lo[id]).max_element();
                    counted += 1;
                }
            }
        }
        let mean = if counted > 0 {
            extent / counted as f64
        } else {
            0.0
        };
        let world = (world_hi - world_lo).max_element();
        let side = mean.max(world / f64::from(1u32 << 20));
        self.origin = if world_lo.is_finite() {
            world_lo
        } else {
            DVec3::ZERO
        };
        self.inv_cell = if side > 0.0 && side.is_finite() {
            1.0 / side
        } else {
            0.0
        };
        self.table = (2 * n / 3).next_power_of_two().max(16);
        self.buckets.resize_with(3 * self.table, Vec::new);
        for b in &mut self.buckets {
            b.clear();
        }
        self.oversized.clear();
        self.end_refit();
        for id in 0..n {
            self.enter(id);
        }
    }

    /// The edges and triangles holding each point.
    fn index_holders(&mut self, edges: &[[u32; 2]], triangles: &[[u32; 3]]) {
        let points = self.points;
        let mut count = vec![0u32; points + 1];
        for e in edges {
            for &p in e {
                count[p as usize + 1] += 1;
            }
        }
        for t in triangles {
            for &p in t {
                count[p as usize + 1] += 1;
            }
        }
        for p in 0..points {
            count[p + 1] += count[p];
        }
        let mut next = count.clone();
        self.held = vec![0; count[points] as usize];
        let tri0 = (points + edges.len()) as u32;
        let ids = edges
            .iter()
            .enumerate()
            .flat_map(|(k, e)| e.iter().map(move |&p| (p, points as u32 + k as u32)))
            .chain(
                triangles
                    .iter()
                    .enumerate()
                    .flat_map(|(k, t)| t.iter().map(move |&p| (p, tri0 + k as u32))),
            );
        for (p, id) in ids {
            self.held[next[p as usize] as usize] = id;
            next[p as usize] += 1;
        }
        self.first = count;
    }

    /// Gives the points `moved` the boxes `point_lo[i] ..= point_hi[i]` grown by `pad` (m), and
    /// their edges and triangles the union of their corners'; [`BroadPhase::renewed`] then
    /// lists every box that changed (each once), for [`BroadPhase::query`].
    pub(crate) fn refit(
        &mut self,
        moved: &[u32],
        point_lo: &[DVec3],
        point_hi: &[DVec3],
        pad: f64,
        edges: &[[u32; 2]],
        triangles: &[[u32; 3]],
    ) {
        self.end_refit();
        let mut renewed = std::mem::take(&mut self.renewed_list);
        for &p in moved {
            let p = p as usize;
            if !self.renewed[p] {
                self.renewed[p] = true;
                renewed.push(p as u32);
            }
            for k in self.first[p]..self.first[p + 1] {
                let id = self.held[k as usize] as usize;
                if !self.renewed[id] {
                    self.renewed[id] = true;
                    renewed.push(id as u32);
                }
            }
        }
        for &id in &renewed {
            self.leave(id as usize);
        }
        for &p in moved {
            let p = p as usize;
            self.lo[p] = point_lo[p] - DVec3::splat(pad);
            self.hi[p] = point_hi[p] + DVec3::splat(pad);
        }
        for &id in &renewed {
            let id = id as usize;
            if id >= self.points {
                self.fit(id, edges, triangles);
            }
            self.enter(id);
        }
        self.renewed_list = renewed;
    }

    /// The boxes the last [`BroadPhase::refit`] renewed, each once.
    #[inline]
    pub(crate) fn renewed(&self) -> &[u32] {
        &self.renewed_list
    }

    /// Whether box `id` was renewed by the last [`BroadPhase::refit`].
    #[inline]
    pub(crate) fn is_renewed(&self, id: usize) -> bool {
        self.renewed[id]
    }

    /// Heap bytes of its boxes and grid (what a snapshot of the contact holds).
    pub(crate) fn heap_bytes(&self) -> usize {
        fn of<T>(v: &[T]) -> usize {
            std::mem::size_of_val(v)
        }
        of(&self.lo)
            + of(&self.hi)
            + of(&self.slots)
            + of(&self.cell_lo)
            + of(&self.oversized)
            + of(&self.buckets)
            + self.buckets.iter().map(|b| of(b)).sum::<usize>()
            + of(&self.first)
            + of(&self.held)
            + of(&self.renewed)
            + of(&self.renewed_list)
    }

    /// Clears the marks of the last refit.
    pub(crate) fn end_refit(&mut self) {
        for &id in &self.renewed_list {
            self.renewed[id as usize] = false;
        }
        self.renewed_list.clear();
    }

    /// Box `id` (an edge or triangle) as the union of its corners' boxes.
    fn fit(&mut self, id: usize, edges: &[[u32; 2]], triangles: &[[u32; 3]]) {
        let tri0 = self.triangle_base();
        let corners: &[u32] = if id < tri0 {
            &edges[id - self.points]
        } else {
            &triangles[id - tri0]
        };
        let (mut lo, mut hi) = (DVec3::splat(f64::INFINITY), DVec3::INFINITY * -1.0);
        let mut ok = true;
        for &c in corners {
            let (a, b) = (self.lo[c as usize], self.hi[c as usize]);
            ok &= finite(a, b);
            lo = lo.min(a);
            hi = hi.max(b);
        }
        if !ok {
            // (min and max pass over a NaN: a corner's NaN leaves the box out)
            lo = DVec3::NAN;
        }
        self.lo[id] = lo;
        self.hi[id] = hi;
    }

    /// The cells `lo ..= hi` of box `id` (inclusive), or `None` when it is not finite.
    #[inline]
    fn cells(&self, id: usize) -> Option<([i64; 3], [i64; 3])> {
        let (lo, hi) = (self.lo[id], self.hi[id]);
        if !finite(lo, hi) {
            return None;
        }
        Some((self.cell(lo), self.cell(hi)))
    }

    /// The cell holding `p`.
    #[inline]
    fn cell(&self, p: DVec3) -> [i64; 3] {
        let c = ((p - self.origin) * self.inv_cell).floor();
        [c.x as i64, c.y as i64, c.z as i64]
    }

    /// The bucket of cell `c` in the table of kind `k`.
    #[inline]
    fn bucket(&self, [x, y, z]: [i64; 3], k: Kind) -> usize {
        let h = (x as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15)
            ^ (y as u64).wrapping_mul(0xC2B2_AE3D_27D4_EB4F)
            ^ (z as u64).wrapping_mul(0x1656_67B1_9E37_79F9);
        let table = match k {
            Kind::Point => 0,
            Kind::Edge => self.table,
            Kind::Triangle => 2 * self.table,
        };
        table + (((h ^ (h >> 29)) as usize) & (self.table - 1))
    }

    /// Puts box `id` into the buckets of its cells (or among the oversized).
    fn enter(&mut self, id: usize) {
        let Some((lo, hi)) = self.cells(id) else {
            self.slots[id] = Slot::Skipped;
            return;
        };
        if cell_count(lo, hi) > MAX_CELLS {
            self.slots[id] = Slot::Oversized;
            self.oversized.push(id as u32);
            return;
        }
        self.slots[id] = Slot::Grid;
        self.cell_lo[id] = lo;
        let k = self.kind(id);
        for_cells(lo, hi, |c| {
            let b = self.bucket(c, k);
            let bucket = &mut self.buckets[b];
            // two cells of one box may share a bucket: once is enough (the box is in no
            // bucket before it enters, so one it is in already ends with it)
            if bucket.last() != Some(&(id as u32)) {
                bucket.push(id as u32);
            }
        });
    }

    /// Takes box `id` out of the buckets of its cells (or out of the oversized).
    fn leave(&mut self, id: usize) {
        match self.slots[id] {
            Slot::Skipped => {}
            Slot::Oversized => {
                if let Some(k) = self.oversized.iter().position(|&o| o as usize == id) {
                    self.oversized.swap_remove(k);
                }
            }
            Slot::Grid => {
                let Some((lo, hi)) = self.cells(id) else {
                    return;
                };
                let k = self.kind(id);
                for_cells(lo, hi, |c| {
                    let b = self.bucket(c, k);
                    let bucket = &mut self.buckets[b];
                    if let Some(k) = bucket.iter().position(|&o| o as usize == id) {
                        bucket.swap_remove(k);
                    }
                });
            }
        }
        self.slots[id] = Slot::Skipped;
    }

    /// Calls `f(other)` once for every box overlapping box `id` that makes a candidate pair
    /// with it (a point and a triangle, or two edges).
    pub(crate) fn query(&self, id: usize, mut f: impl FnMut(usize)) {
        let want = partner(self.kind(id));
        match self.slots[id] {
            Slot::Skipped => return,
            Slot::Oversized => {
                let range = match want {
                    Kind::Triangle => self.triangle_base()..self.len(),
                    Kind::Point => 0..self.points,
                    Kind::Edge => self.points..self.triangle_base(),
                };
                for other in range {
                    if other != id && self.slots[other] != Slot::Skipped && self.overlap(id, other)
                    {
                        f(other);
                    }
                }
                return;
            }
            Slot::Grid => {}
        }
        let Some((lo, hi)) = self.cells(id) else {
            return;
        };
        for_cells(lo, hi, |c| {
            for &other in &self.buckets[self.bucket(c, want)] {
                let other = other as usize;
                if other == id || !self.overlap(id, other) {
                    continue;
                }
                // judged in one cell only: the one holding the lowest corner of the overlap
                // (the cell of a larger coordinate is the larger cell)
                let (a, b) = (self.cell_lo[id], self.cell_lo[other]);
                if [a[0].max(b[0]), a[1].max(b[1]), a[2].max(b[2])] != c {
                    continue;
                }
                f(other);
            }
        });
        for &o in &self.oversized {
            let o = o as usize;
            if self.kind(o) == want && self.overlap(id, o) {
                f(o);
            }
        }
    }

    /// Whether boxes `a` and `b` overlap (touching counts).
    #[inline]
    fn overlap(&self, a: usize, b: usize) -> bool {
        self.lo[a].cmple(self.hi[b]).all() && self.lo[b].cmple(self.hi[a]).all()
    }
}

/// Whether a box's corners are finite.
#[inline]
fn finite(lo: DVec3, hi: DVec3) -> bool {
    lo.is_finite() && hi.is_finite()
}

/// Number of cells `lo ..= hi` (saturating).
#[inline]
fn cell_count(lo: [i64; 3], hi: [i64; 3]) -> i64 {
    (0..3).fold(1i64, |acc, k| {
        acc.saturating_mul(hi[k].saturating_sub(lo[k]).saturating_add(1))
    })
}

/// Calls `f` for every cell `lo ..= hi`.
#[inline]
fn for_cells(lo: [i64; 3], hi: [i64; 3], mut f: impl FnMut([i64; 3])) {
    for x in lo[0]..=hi[0] {
        for y in lo[1]..=hi[1] {
            for z in lo[2]..=hi[2] {
                f([x, y, z]);
            }
        }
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

/// The kind a box of kind `k` pairs with.
#[inline]
fn partner(k: Kind) -> Kind {
    match k {
        Kind::Point => Kind::Triangle,
        Kind::Triangle => Kind::Point,
        Kind::Edge => Kind::Edge,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every overlapping pair of the right kinds, by testing all pairs.
    fn brute(bp: &BroadPhase) -> Vec<(usize, usize)> {
        let n = bp.len();
        let mut out = Vec::new();
        for a in 0..n {
            for b in a + 1..n {
                if bp.slots[a] != Slot::Skipped
                    && bp.slots[b] != Slot::Skipped
                    && partner(bp.kind(a)) == bp.kind(b)
                    && bp.overlap(a, b)
                {
                    out.push((a, b));
                }
            }
        }
        out
    }

    /// Every pair the queries report, each as (smaller, larger), sorted.
    fn queried(bp: &BroadPhase) -> Vec<(usize, usize)> {
        let mut got = Vec::new();
        for a in 0..bp.len() {
            bp.query(a, |b| {
                if a < b {
                    got.push((a, b));
                }
            });
        }
        got.sort_unstable();
        got
    }

    /// Points' boxes (lower and upper corners) with the mesh's edges and triangles.
    struct Sheet {
        lo: Vec<DVec3>,
        hi: Vec<DVec3>,
        edges: Vec<[u32; 2]>,
        triangles: Vec<[u32; 3]>,
    }

    /// A crumpled 9 x 9 sheet, one point flung far (an oversized box) and one NaN point.
    fn sheet() -> Sheet {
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
        let end: Vec<DVec3> = pos.iter().zip(&vel).map(|(x, v)| *x + *v / 60.0).collect();
        let lo: Vec<DVec3> = pos.iter().zip(&end).map(|(a, b)| a.min(*b)).collect();
        let hi: Vec<DVec3> = pos.iter().zip(&end).map(|(a, b)| a.max(*b)).collect();
        Sheet {
            lo,
            hi,
            edges,
            triangles,
        }
    }

    #[test]
    fn the_grid_reports_every_overlapping_pair_once() {
        let Sheet {
            lo,
            hi,
            edges,
            triangles,
        } = sheet();
        let mut bp = BroadPhase::default();
        bp.rebuild(&lo, &hi, 0.01, &edges, &triangles);
        assert!(!bp.oversized.is_empty(), "the flung point is tested apart");
        let want = brute(&bp);
        assert!(want.len() > 100, "{} pairs", want.len());
        assert_eq!(queried(&bp), want);
    }

    #[test]
    fn a_refit_of_some_points_gives_the_pairs_of_a_rebuild() {
        let Sheet {
            mut lo,
            mut hi,
            edges,
            triangles,
        } = sheet();
        let mut bp = BroadPhase::default();
        bp.rebuild(&lo, &hi, 0.01, &edges, &triangles);
        // move a few points (one back from its flight, one far out, one a little)
        let moved = [40u32, 12, 60, 61];
        lo[40] = DVec3::new(0.2, 0.0, 0.2);
        hi[40] = lo[40] + 0.01;
        lo[12] = DVec3::splat(3.0);
        hi[12] = DVec3::splat(3.5);
        for p in [60, 61] {
            lo[p] += DVec3::new(0.03, 0.02, -0.01);
            hi[p] += DVec3::new(0.03, 0.02, -0.01);
        }
        bp.refit(&moved, &lo, &hi, 0.01, &edges, &triangles);
        assert!(
            bp.renewed().len() > moved.len(),
            "their edges and triangles too"
        );
        assert!(bp.renewed().iter().all(|&id| bp.is_renewed(id as usize)));
        bp.end_refit();
        assert!(!bp.is_renewed(40));
        let got = queried(&bp);
        let mut fresh = BroadPhase::default();
        fresh.rebuild(&lo, &hi, 0.01, &edges, &triangles);
        // the same boxes, so the same pairs (the cells may differ: the pairs may not)
        assert_eq!(got, brute(&fresh));
        assert_eq!(got, queried(&fresh));
    }
}
