//! Broad phase of cloth-cloth contact: which points come near which triangles, and which edges
//! near which edges, while the points keep within their windows.
//!
//! Every primitive has an axis-aligned box: a point's box is its window (its motion over the
//! substep, stretched along it), grown by half the contact radius and the skin; an edge's and
//! a triangle's box is the union of their corners' boxes. Each kind's boxes are sorted into
//! **columns**: a uniform grid over the two shorter axes of the world (cells [`COLUMN_WIDTH`]
//! mean triangle boxes wide for points and triangles, mean edge boxes for edges), the columns
//! hashed into slots, each slot's boxes in one run of a flat array (a counting sort by slot)
//! sorted along the longest axis, as `f32` boxes rounded outwards beside their ids. Pairs are
//! found by a sweep along that axis within each slot (sweep and prune: a box meets only the
//! boxes that start before it ends), then the exact `f64` test. A pair is reported from the
//! one column holding the lowest corner of the two boxes' overlap, so once however many
//! columns they share.
//!
//! A full collection sorts every box ([`BroadPhase::rebuild`]) and sweeps every slot
//! ([`BroadPhase::point_triangle_pairs`], [`BroadPhase::edge_pairs`]). When some points get new
//! windows ([`BroadPhase::refit`]), the boxes of those points and of the edges and triangles
//! holding them change: they are marked stale in the sorted columns, sorted and merged into a
//! small second set of columns of every box changed since the sort, and only they are paired
//! again ([`BroadPhase::renewed_pairs`]: slot by slot, the renewed boxes walked along both
//! sets' runs); once more than [`RESORT_FRACTION`] of the boxes
//! are stale, the second set is merged into the first. Either merge gives the columns a sort
//! of all would, entry for entry, so the pairs come in the same order. A box covering more than [`MAX_CELLS`] columns
//! (stretched, blown up, a point flying off) stays out of the columns and is tested against
//! every box instead. The buffers keep their capacity: once grown, nothing is allocated.

use crate::box_grid::MAX_CELLS;
use glam::DVec3;

/// The kind of a box, from its index: points first, then edges, then triangles.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Kind {
    Point,
    Edge,
    Triangle,
}

impl Kind {
    /// Index of the kind's columns.
    #[inline]
    fn index(self) -> usize {
        match self {
            Kind::Point => 0,
            Kind::Edge => 1,
            Kind::Triangle => 2,
        }
    }
}

/// How a box takes part.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Slot {
    /// Non-finite: left out.
    Skipped,
    /// In the columns.
    Grid,
    /// Too large for the columns: tested against every box.
    Oversized,
}

/// Above this fraction of the boxes changed since the last sort, the changed boxes are merged
/// into the sorted columns (the second set of columns, scanned by every query, would cost
/// more).
const RESORT_FRACTION: f64 = 0.2;

/// How wide a column is, in mean boxes of its kind (the boxes' longest sides). Measured on the
/// default skirt (docs/self-contact.md, "Cheaper renewals and collections (session 9)"): at
/// 1 a renewal's queries spend most of their time in the binary searches into the slots of
/// the columns a box covers; 2 takes about an eighth off the contact's CPU time, 0.5 and 0.33
/// cost 1.4 and 1.9 times as much as 1, and 3 or 4 save no more than 2.
const COLUMN_WIDTH: f64 = 2.0;

/// Bits of a column index along one axis (a column is packed into one `u32`).
const COLUMN_BITS: u32 = 15;

/// A box in a column: its `f32` corners rounded outwards, the sweep axis first, its id and
/// the packed column of its lower corner.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
struct Entry {
    lo: [f32; 3],
    hi: [f32; 3],
    id: u32,
    column: u32,
}

impl Entry {
    /// Whether the two boxes overlap across the columns' two axes (touching counts).
    #[inline]
    fn overlap_across(&self, o: &Entry) -> bool {
        self.lo[1] <= o.hi[1]
            && o.lo[1] <= self.hi[1]
            && self.lo[2] <= o.hi[2]
            && o.lo[2] <= self.hi[2]
    }

    /// The column of the lowest corner of this box's and `o`'s overlap (its two indices
    /// across): the one column where the pair is judged, so it is reported once.
    #[inline]
    fn overlap_column(&self, o: &Entry) -> (u32, u32) {
        let low = (1 << COLUMN_BITS) - 1;
        (
            (self.column >> COLUMN_BITS).max(o.column >> COLUMN_BITS),
            (self.column & low).max(o.column & low),
        )
    }
}

/// The columns of one pairing (points with triangles, edges with edges): the columns per
/// metre, the number of slots (less one), the sweep axis and the two axes across, the origin.
#[derive(Clone, Copy, Debug, Default)]
struct Grid {
    inv_cell: f64,
    mask: u32,
    axes: [usize; 3],
    origin: [f64; 2],
}

impl Grid {
    /// The column of coordinate `x` (m) along the `k`-th axis across.
    #[inline]
    fn column(&self, x: f32, k: usize) -> u32 {
        let c = ((f64::from(x) - self.origin[k]) * self.inv_cell).floor();
        c.clamp(0.0, f64::from((1u32 << COLUMN_BITS) - 1)) as u32
    }

    /// The `f32` entry of box `lo ..= hi` (m) with id `id`, and its columns `lo ..= hi`.
    #[inline]
    fn entry(&self, lo: DVec3, hi: DVec3, id: u32) -> (Entry, [u32; 2], [u32; 2]) {
        let lo = self.axes.map(|a| down(lo[a]));
        let hi = self.axes.map(|a| up(hi[a]));
        let c_lo = [self.column(lo[1], 0), self.column(lo[2], 1)];
        let c_hi = [self.column(hi[1], 0), self.column(hi[2], 1)];
        let column = (c_lo[0] << COLUMN_BITS) | c_lo[1];
        (Entry { lo, hi, id, column }, c_lo, c_hi)
    }

    /// The slot of column `(a, b)`.
    #[inline]
    fn slot(&self, a: u32, b: u32) -> usize {
        let h = a.wrapping_mul(0x9E37_79B1) ^ b.wrapping_mul(0x85EB_CA77);
        ((h ^ (h >> 15)) & self.mask) as usize
    }
}

/// The nearest `f32` at or below `x`.
#[inline]
fn down(x: f64) -> f32 {
    let f = x as f32;
    if f64::from(f) > x { f.next_down() } else { f }
}

/// The nearest `f32` at or above `x`.
#[inline]
fn up(x: f64) -> f32 {
    let f = x as f32;
    if f64::from(f) < x { f.next_up() } else { f }
}

/// Number of columns `lo ..= hi`.
#[inline]
fn column_count(lo: [u32; 2], hi: [u32; 2]) -> i64 {
    i64::from(hi[0] - lo[0] + 1) * i64::from(hi[1] - lo[1] + 1)
}

/// One kind's boxes sorted into the slots of its columns: slot `s` is
/// `entries[start[s]..start[s + 1]]`, sorted by the lower corner along the sweep axis, each
/// box once in each slot of its columns; `reach[s]` is the longest extent of a slot's boxes
/// along the sweep axis (a query starts that far before its own box).
#[derive(Clone, Debug, Default)]
struct Columns {
    start: Vec<u32>,
    entries: Vec<Entry>,
    /// Each entry's lower corner along the sweep axis, m, packed apart from the entries: a
    /// query's binary search into a slot touches a few cache lines of these instead of one
    /// 32-byte entry a probe.
    keys: Vec<f32>,
    reach: Vec<f32>,
    /// The entries and their slots before the counting sort.
    staged: Vec<Entry>,
    staged_slot: Vec<u32>,
    /// The slots holding boxes.
    touched: Vec<u32>,
}

impl Columns {
    /// Sorts the boxes `ids` (m, corners `lo`, `hi`; each must be finite and cover at most
    /// [`MAX_CELLS`] columns of `grid`) into `grid`'s columns.
    fn sort(&mut self, grid: &Grid, ids: impl Iterator<Item = u32>, lo: &[DVec3], hi: &[DVec3]) {
        self.staged.clear();
        self.staged_slot.clear();
        let mut seen = [0u32; MAX_CELLS as usize];
        for id in ids {
            let (e, c_lo, c_hi) = grid.entry(lo[id as usize], hi[id as usize], id);
            let mut n = 0;
            for a in c_lo[0]..=c_hi[0] {
                for b in c_lo[1]..=c_hi[1] {
                    let s = grid.slot(a, b) as u32;
                    // two columns of one box may share a slot: once is enough
                    if !seen[..n].contains(&s) {
                        seen[n] = s;
                        n += 1;
                        self.staged.push(e);
                        self.staged_slot.push(s);
                    }
                }
            }
        }
        let slots = grid.mask as usize + 1;
        self.start.clear();
        self.start.resize(slots + 2, 0);
        self.touched.clear();
        for &s in &self.staged_slot {
            let count = &mut self.start[s as usize + 2];
            if *count == 0 {
                self.touched.push(s);
            }
            *count += 1;
        }
        for k in 2..self.start.len() {
            self.start[k] += self.start[k - 1];
        }
        // start[s + 1] is where slot s starts; it walks to where it ends
        self.entries.clear();
        self.entries.resize(self.staged.len(), Entry::default());
        for (e, &s) in self.staged.iter().zip(&self.staged_slot) {
            let at = &mut self.start[s as usize + 1];
            self.entries[*at as usize] = *e;
            *at += 1;
        }
        self.start.pop();
        self.reach.clear();
        self.reach.resize(slots, 0.0);
        // (only the slots holding boxes: a refit sorts a few thousand boxes into many slots)
        for &s in &self.touched {
            let s = s as usize;
            let run = &mut self.entries[self.start[s] as usize..self.start[s + 1] as usize];
            run.sort_unstable_by(|a, b| a.lo[0].total_cmp(&b.lo[0]).then(a.id.cmp(&b.id)));
            self.reach[s] = run.iter().map(|e| e.hi[0] - e.lo[0]).fold(0.0, f32::max);
        }
        self.keys.clear();
        self.keys.extend(self.entries.iter().map(|e| e.lo[0]));
    }

    /// Empties the columns (`slots` of them).
    fn clear(&mut self, slots: usize) {
        self.entries.clear();
        self.keys.clear();
        self.start.clear();
        self.start.resize(slots + 1, 0);
        self.reach.clear();
        self.reach.resize(slots, 0.0);
    }

    /// Takes the boxes `changed` holds into these columns (the same grid), leaving out the
    /// entries of boxes `stale` marks: each slot's run merged with its run in `changed`. The
    /// runs come out as [`Columns::sort`] of the boxes now would give them, entry for entry (the
    /// same order by corner and id), in one pass over the slots instead of a sort of all.
    fn merge(&mut self, changed: &Columns, stale: &[bool]) {
        let slots = self.start.len() - 1;
        let by_corner = |a: &Entry, b: &Entry| a.lo[0].total_cmp(&b.lo[0]).then(a.id.cmp(&b.id));
        let (mut out, mut out_start) = (
            std::mem::take(&mut self.staged),
            std::mem::take(&mut self.staged_slot),
        );
        out.clear();
        out_start.clear();
        for s in 0..slots {
            out_start.push(out.len() as u32);
            let (old, new) = (self.run(s), changed.run(s));
            if old.is_empty() && new.is_empty() {
                // (most slots: the skirt fills a few hundred of tens of thousands)
                self.reach[s] = 0.0;
                continue;
            }
            let from = out.len();
            let (mut i, mut j) = (0, 0);
            while i < old.len() && j < new.len() {
                if stale[old[i].id as usize] {
                    i += 1;
                } else if by_corner(&old[i], &new[j]).is_lt() {
                    out.push(old[i]);
                    i += 1;
                } else {
                    out.push(new[j]);
                    j += 1;
                }
            }
            out.extend(old[i..].iter().filter(|e| !stale[e.id as usize]));
            out.extend_from_slice(&new[j..]);
            self.reach[s] = out[from..]
                .iter()
                .map(|e| e.hi[0] - e.lo[0])
                .fold(0.0, f32::max);
        }
        out_start.push(out.len() as u32);
        self.staged = std::mem::replace(&mut self.entries, out);
        self.staged_slot = std::mem::replace(&mut self.start, out_start);
        self.keys.clear();
        self.keys.extend(self.entries.iter().map(|e| e.lo[0]));
    }

    /// The entries of slot `s`.
    #[inline]
    fn run(&self, s: usize) -> &[Entry] {
        &self.entries[self.start[s] as usize..self.start[s + 1] as usize]
    }

    /// Calls `f(other)` for every entry of slot `s` that overlaps `e` (in `f32`) and may start
    /// where `e` does or before it ends.
    #[inline]
    fn scan(&self, s: usize, e: &Entry, f: impl FnMut(&Entry)) {
        let (a, b) = (self.start[s] as usize, self.start[s + 1] as usize);
        let from = e.lo[0] - self.reach[s];
        let first = self.keys[a..b].partition_point(|&k| k < from);
        self.scan_from(s, first, e, f);
    }

    /// [`Columns::scan`] from entry `first` of slot `s` on (the first that may reach `e`).
    #[inline]
    fn scan_from(&self, s: usize, first: usize, e: &Entry, mut f: impl FnMut(&Entry)) {
        let run = &self.entries[self.start[s] as usize..self.start[s + 1] as usize];
        for o in &run[first..] {
            if o.lo[0] > e.hi[0] {
                break;
            }
            if o.hi[0] >= e.lo[0] && e.overlap_across(o) {
                f(o);
            }
        }
    }

    /// [`Columns::scan`] for each of `boxes` in turn (sorted by lower corner along the sweep
    /// axis, as a slot's run is), `f(box, other)`: where the scans start only moves on, so it
    /// is found by galloping from the last start instead of a binary search of the whole slot.
    fn walk(&self, s: usize, boxes: &[Entry], mut f: impl FnMut(&Entry, &Entry)) {
        let (a, b) = (self.start[s] as usize, self.start[s + 1] as usize);
        let (keys, reach) = (&self.keys[a..b], self.reach[s]);
        let mut first = 0;
        for e in boxes {
            let from = e.lo[0] - reach;
            // the first key at or after `from` is past `first` by less than `step`
            let mut step = 1;
            while first + step <= keys.len() && keys[first + step - 1] < from {
                step *= 2;
            }
            let end = (first + step).min(keys.len());
            first += keys[first..end].partition_point(|&k| k < from);
            self.scan_from(s, first, e, |o| f(e, o));
        }
    }
}

/// The boxes of the contact mesh and the columns over them.
#[derive(Clone, Debug, Default)]
pub(crate) struct BroadPhase {
    /// Number of points and of edges (the index ranges of the kinds).
    points: usize,
    edges: usize,
    /// Lower and upper corners of every box (points, edges, triangles), m.
    lo: Vec<DVec3>,
    hi: Vec<DVec3>,
    slots: Vec<Slot>,
    /// Boxes out of the columns, tested against every box.
    oversized: Vec<u32>,
    /// The columns of points and triangles, and of edges.
    grid_pt: Grid,
    grid_ee: Grid,
    /// Each kind's boxes as of the last sort, and the boxes changed since.
    sorted: [Columns; 3],
    changed: [Columns; 3],
    /// The boxes the last refit renewed, each kind sorted into its columns (merged into
    /// `changed`, and walked by [`BroadPhase::renewed_pairs`]).
    fresh: [Columns; 3],
    /// Whether a box changed since the last sort (its entry in `sorted` is out of date), and
    /// the list of those.
    stale: Vec<bool>,
    stale_list: Vec<u32>,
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

    /// The columns of boxes of kind `k`.
    #[inline]
    fn grid(&self, k: Kind) -> &Grid {
        match k {
            Kind::Edge => &self.grid_ee,
            _ => &self.grid_pt,
        }
    }

    /// The index range of the boxes of kind `k`.
    #[inline]
    fn range(&self, k: Kind) -> std::ops::Range<usize> {
        match k {
            Kind::Point => 0..self.points,
            Kind::Edge => self.points..self.triangle_base(),
            Kind::Triangle => self.triangle_base()..self.len(),
        }
    }

    /// Sets up the boxes of the mesh and sorts them into their columns: point `i`'s box is
    /// `point_lo[i] ..= point_hi[i]` (m) grown by `pad` (m) on every side; edges and triangles
    /// take the union of their corners' boxes. The columns are [`COLUMN_WIDTH`] mean triangle
    /// boxes wide (points and triangles), mean edge boxes (edges).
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
        self.renewed.resize(n, false);
        self.stale.resize(n, false);
        for (id, (lo, hi)) in point_lo.iter().zip(point_hi).enumerate() {
            self.lo[id] = *lo - DVec3::splat(pad);
            self.hi[id] = *hi + DVec3::splat(pad);
        }
        for id in points..n {
            self.fit(id, edges, triangles);
        }
        // the columns: the mean triangle (edge) box, no narrower than the world / 2^15
        let (mut world_lo, mut world_hi) = (DVec3::splat(f64::INFINITY), DVec3::INFINITY * -1.0);
        let mut extent = [0.0; 3];
        let mut counted = [0usize; 3];
        for id in 0..n {
            if finite(self.lo[id], self.hi[id]) {
                world_lo = world_lo.min(self.lo[id]);
                world_hi = world_hi.max(self.hi[id]);
                let k = self.kind(id).index();
                extent[k] += (self.hi[id] - self.lo[id]).max_element();
                counted[k] += 1;
            }
        }
        let world = world_hi - world_lo;
        let sweep = if world.is_finite() {
            if world.x >= world.y && world.x >= world.z {
                0
            } else if world.y >= world.z {
                1
            } else {
                2
            }
        } else {
            0
        };
        let axes = [sweep, (sweep + 1) % 3, (sweep + 2) % 3];
        let origin = if world_lo.is_finite() {
            [world_lo[axes[1]], world_lo[axes[2]]]
        } else {
            [0.0; 2]
        };
        let span = if world.is_finite() {
            world[axes[1]].max(world[axes[2]])
        } else {
            0.0
        };
        let make = |k: usize, boxes: usize| {
            let mean = if counted[k] > 0 {
                extent[k] / counted[k] as f64
            } else {
                0.0
            };
            let side = (COLUMN_WIDTH * mean).max(span / f64::from(1u32 << COLUMN_BITS));
            Grid {
                axes,
                origin,
                inv_cell: if side > 0.0 && side.is_finite() {
                    1.0 / side
                } else {
                    0.0
                },
                mask: (2 * boxes).next_power_of_two().max(16) as u32 - 1,
            }
        };
        self.grid_pt = make(Kind::Triangle.index(), points + triangles.len());
        self.grid_ee = make(Kind::Edge.index(), edges.len());
        self.oversized.clear();
        self.end_refit();
        for id in 0..n {
            self.classify(id);
        }
        self.sort_all();
    }

    /// Sorts every box into the columns again; none is stale after.
    fn sort_all(&mut self) {
        for &id in &self.stale_list {
            self.stale[id as usize] = false;
        }
        self.stale_list.clear();
        for k in [Kind::Point, Kind::Edge, Kind::Triangle] {
            let grid = *self.grid(k);
            let range = self.range(k);
            let slots = &self.slots;
            let ids = range
                .filter(|&id| slots[id] == Slot::Grid)
                .map(|id| id as u32);
            self.sorted[k.index()].sort(&grid, ids, &self.lo, &self.hi);
            self.changed[k.index()].clear(grid.mask as usize + 1);
        }
    }

    /// Takes the boxes changed since the last sort (sorted into their columns) into the sorted
    /// columns: the same columns as [`BroadPhase::sort_all`], by a merge; none is stale after.
    fn merge_changed(&mut self) {
        for k in [Kind::Point, Kind::Edge, Kind::Triangle] {
            let i = k.index();
            self.sorted[i].merge(&self.changed[i], &self.stale);
            self.changed[i].clear(self.grid(k).mask as usize + 1);
        }
        for &id in &self.stale_list {
            self.stale[id as usize] = false;
        }
        self.stale_list.clear();
    }

    /// Sorts the boxes changed since the last sort into their columns.
    /// Only the boxes of the last refit are sorted (into `fresh`), then merged with those
    /// changed before, whose old entries they replace: the columns a sort of every changed box
    /// gives, for a sort of a few.
    fn sort_changed(&mut self) {
        for k in [Kind::Point, Kind::Edge, Kind::Triangle] {
            let grid = *self.grid(k);
            let range = self.range(k);
            let slots = &self.slots;
            let ids =
                self.renewed_list.iter().copied().filter(|&id| {
                    range.contains(&(id as usize)) && slots[id as usize] == Slot::Grid
                });
            let fresh = &mut self.fresh[k.index()];
            fresh.sort(&grid, ids, &self.lo, &self.hi);
            self.changed[k.index()].merge(fresh, &self.renewed);
        }
    }

    /// Whether box `id` goes into the columns, among the oversized, or nowhere.
    fn classify(&mut self, id: usize) {
        let (lo, hi) = (self.lo[id], self.hi[id]);
        if !finite(lo, hi) {
            self.slots[id] = Slot::Skipped;
            return;
        }
        let (_, c_lo, c_hi) = self.grid(self.kind(id)).entry(lo, hi, id as u32);
        if column_count(c_lo, c_hi) > MAX_CELLS {
            self.slots[id] = Slot::Oversized;
            self.oversized.push(id as u32);
        } else {
            self.slots[id] = Slot::Grid;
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
            if self.slots[id] == Slot::Oversized
                && let Some(k) = self.oversized.iter().position(|&o| o as usize == id)
            {
                self.oversized.swap_remove(k);
            }
            self.classify(id);
            if !self.stale[id] {
                self.stale[id] = true;
                self.stale_list.push(id as u32);
            }
        }
        self.renewed_list = renewed;
        if self.stale_list.len() as f64 > RESORT_FRACTION * self.len() as f64 {
            self.sort_changed();
            self.merge_changed();
        } else {
            self.sort_changed();
        }
    }

    /// The boxes the last [`BroadPhase::refit`] renewed, each once.
    #[cfg(test)]
    fn renewed(&self) -> &[u32] {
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
        let columns = |c: &Columns| {
            of(&c.start)
                + of(&c.entries)
                + of(&c.keys)
                + of(&c.reach)
                + of(&c.staged)
                + of(&c.staged_slot)
                + of(&c.touched)
        };
        of(&self.lo)
            + of(&self.hi)
            + of(&self.slots)
            + of(&self.oversized)
            + self
                .sorted
                .iter()
                .chain(&self.changed)
                .chain(&self.fresh)
                .map(columns)
                .sum::<usize>()
            + of(&self.stale)
            + of(&self.stale_list)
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

    /// Calls `f(point, triangle)` (box ids) once for every point box overlapping a triangle
    /// box, as of the last [`BroadPhase::rebuild`] (a sweep of every slot).
    pub(crate) fn point_triangle_pairs(&self, mut f: impl FnMut(usize, usize)) {
        let grid = &self.grid_pt;
        let (points, triangles) = (&self.sorted[0], &self.sorted[2]);
        for s in 0..=grid.mask as usize {
            let (p, t) = (points.run(s), triangles.run(s));
            let (mut i, mut j) = (0, 0);
            // the box that starts first meets the boxes of the other kind that start before
            // it ends
            while i < p.len() && j < t.len() {
                if p[i].lo[0] <= t[j].lo[0] {
                    for o in &t[j..] {
                        if o.lo[0] > p[i].hi[0] {
                            break;
                        }
                        self.report(grid, s, &p[i], o, &mut f);
                    }
                    i += 1;
                } else {
                    for o in &p[i..] {
                        if o.lo[0] > t[j].hi[0] {
                            break;
                        }
                        self.report(grid, s, o, &t[j], &mut f);
                    }
                    j += 1;
                }
            }
        }
        self.oversized_pairs(Kind::Point, &mut f);
    }

    /// Calls `f(a, b)` (box ids, `a < b`) once for every two overlapping edge boxes, as of the
    /// last [`BroadPhase::rebuild`] (a sweep of every slot).
    pub(crate) fn edge_pairs(&self, mut f: impl FnMut(usize, usize)) {
        let grid = &self.grid_ee;
        let edges = &self.sorted[1];
        for s in 0..=grid.mask as usize {
            let run = edges.run(s);
            for (i, a) in run.iter().enumerate() {
                for b in &run[i + 1..] {
                    if b.lo[0] > a.hi[0] {
                        break;
                    }
                    let (x, y) = if a.id < b.id { (a, b) } else { (b, a) };
                    self.report(grid, s, x, y, &mut f);
                }
            }
        }
        self.oversized_pairs(Kind::Edge, &mut f);
    }

    /// Reports `a`, `b` of slot `s` (overlapping along the sweep axis) when they overlap
    /// across too, in `f64`, and `s` is the slot of the column holding the lowest corner of
    /// their overlap.
    #[inline]
    fn report(
        &self,
        grid: &Grid,
        s: usize,
        a: &Entry,
        b: &Entry,
        f: &mut impl FnMut(usize, usize),
    ) {
        if !a.overlap_across(b) {
            return;
        }
        let (ca, cb) = a.overlap_column(b);
        if grid.slot(ca, cb) != s {
            return;
        }
        let (x, y) = (a.id as usize, b.id as usize);
        if self.overlap(x, y) {
            f(x, y);
        }
    }

    /// The pairs of an oversized box (of kind `k`, or of its partner kind when `k` is a point)
    /// with every box of the partner kind, each once, in the order `f(k's box, partner's box)`
    /// (edges: the lower id first).
    fn oversized_pairs(&self, k: Kind, f: &mut impl FnMut(usize, usize)) {
        for &o in &self.oversized {
            let o = o as usize;
            let ko = self.kind(o);
            let (first, other) = match (k, ko) {
                (Kind::Edge, Kind::Edge) | (Kind::Point, Kind::Point) => (true, partner(ko)),
                (Kind::Point, Kind::Triangle) => (false, Kind::Point),
                _ => continue,
            };
            for b in self.range(other) {
                let skip = match self.slots[b] {
                    Slot::Skipped => true,
                    // two oversized: reported from the lower edge, or from the point
                    Slot::Oversized => (ko == Kind::Edge && b < o) || ko == Kind::Triangle,
                    Slot::Grid => false,
                };
                if skip || b == o || !self.overlap(o, b) {
                    continue;
                }
                match (first, ko) {
                    (true, Kind::Edge) => f(o.min(b), o.max(b)),
                    (true, _) => f(o, b),
                    (false, _) => f(b, o),
                }
            }
        }
    }

    /// Calls `f(other)` once for every box overlapping box `id` that makes a candidate pair
    /// with it (a point and a triangle, or two edges).
    pub(crate) fn query(&self, id: usize, mut f: impl FnMut(usize)) {
        let want = partner(self.kind(id));
        match self.slots[id] {
            Slot::Skipped => return,
            Slot::Oversized => {
                for other in self.range(want) {
                    if other != id && self.slots[other] != Slot::Skipped && self.overlap(id, other)
                    {
                        f(other);
                    }
                }
                return;
            }
            Slot::Grid => {}
        }
        let grid = self.grid(want);
        let (e, c_lo, c_hi) = grid.entry(self.lo[id], self.hi[id], id as u32);
        let (sorted, changed) = (&self.sorted[want.index()], &self.changed[want.index()]);
        for a in c_lo[0]..=c_hi[0] {
            for b in c_lo[1]..=c_hi[1] {
                let s = grid.slot(a, b);
                let mut hit = |o: &Entry| {
                    let other = o.id as usize;
                    // judged in one column only: the one holding the lowest corner of the
                    // overlap
                    if other == id || e.overlap_column(o) != (a, b) || !self.overlap(id, other) {
                        return;
                    }
                    f(other);
                };
                sorted.scan(s, &e, |o| {
                    if !self.stale[o.id as usize] {
                        hit(o);
                    }
                });
                changed.scan(s, &e, &mut hit);
            }
        }
        self.oversized_partners(id, want, &mut f);
    }

    /// Calls `f(other)` for every oversized box of kind `want` overlapping box `id`.
    #[inline]
    fn oversized_partners(&self, id: usize, want: Kind, f: &mut impl FnMut(usize)) {
        for &o in &self.oversized {
            let o = o as usize;
            if self.kind(o) == want && self.overlap(id, o) {
                f(o);
            }
        }
    }

    /// Calls `f(renewed, other)` for every box the last [`BroadPhase::refit`] renewed and every
    /// box [`BroadPhase::query`] of it reports, the same pairs, in another order: slot by slot,
    /// each slot's renewed boxes (sorted by lower corner) walked along the partner kind's runs
    /// ([`Columns::walk`]), a pair taken in the slot of the column holding the lowest corner of
    /// its overlap; then the pairs with oversized boxes. A pair of two renewed boxes is
    /// reported once: from its point (point-triangle) or its lower edge (edge-edge), before
    /// any test of the pair.
    pub(crate) fn renewed_pairs(&self, mut f: impl FnMut(usize, usize)) {
        let mut f = |id: usize, other: usize| {
            if !self.reported_by_other(self.kind(id), id, other) {
                f(id, other);
            }
        };
        for k in [Kind::Point, Kind::Edge, Kind::Triangle] {
            let want = partner(k);
            let grid = self.grid(want);
            let mine = &self.fresh[k.index()];
            let (sorted, changed) = (&self.sorted[want.index()], &self.changed[want.index()]);
            for &s in &mine.touched {
                let s = s as usize;
                let boxes = mine.run(s);
                let mut hit = |e: &Entry, o: &Entry| {
                    let (id, other) = (e.id as usize, o.id as usize);
                    if other == id || self.reported_by_other(k, id, other) {
                        return;
                    }
                    let (ca, cb) = e.overlap_column(o);
                    if grid.slot(ca, cb) == s && self.overlap(id, other) {
                        f(id, other);
                    }
                };
                sorted.walk(s, boxes, |e, o| {
                    if !self.stale[o.id as usize] {
                        hit(e, o);
                    }
                });
                changed.walk(s, boxes, &mut hit);
            }
        }
        for &id in &self.renewed_list {
            let id = id as usize;
            match self.slots[id] {
                Slot::Skipped => {}
                Slot::Oversized => self.query(id, |o| f(id, o)),
                Slot::Grid => {
                    self.oversized_partners(id, partner(self.kind(id)), &mut |o| f(id, o))
                }
            }
        }
    }

    /// Whether the pair of renewed box `id` (of kind `k`) and box `other` is reported from
    /// `other`: both renewed, and `other` the point of a point-triangle pair or the lower of
    /// two edges.
    #[inline]
    fn reported_by_other(&self, k: Kind, id: usize, other: usize) -> bool {
        self.renewed[other]
            && match k {
                Kind::Point => false,
                Kind::Edge => other < id,
                Kind::Triangle => true,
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

    /// Every (renewed, other) pair the queries of the renewed boxes report, a pair of two
    /// renewed boxes once (as the walk takes it), sorted.
    fn renewed_queried(bp: &BroadPhase) -> Vec<(usize, usize)> {
        let mut got = Vec::new();
        for &a in bp.renewed() {
            let a = a as usize;
            bp.query(a, |b| {
                if !bp.reported_by_other(bp.kind(a), a, b) {
                    got.push((a, b));
                }
            });
        }
        got.sort_unstable();
        assert!(got.len() > 20, "{} pairs", got.len());
        got
    }

    /// `got` sorted, checked to hold each pair once.
    fn once_each(mut got: Vec<(usize, usize)>) -> Vec<(usize, usize)> {
        let n = got.len();
        got.sort_unstable();
        got.dedup();
        assert_eq!(got.len(), n, "a pair reported twice");
        got
    }

    /// Every pair the walk of the renewed boxes reports, sorted; each pair once.
    fn walked(bp: &BroadPhase) -> Vec<(usize, usize)> {
        let mut got = Vec::new();
        bp.renewed_pairs(|a, b| {
            assert!(bp.is_renewed(a));
            got.push((a, b));
        });
        once_each(got)
    }

    /// Every pair the sweeps of a full collection report, each as (smaller, larger), sorted;
    /// each pair is reported once and in its kinds' order.
    fn swept(bp: &BroadPhase) -> Vec<(usize, usize)> {
        let mut got = Vec::new();
        bp.point_triangle_pairs(|p, t| {
            assert_eq!((bp.kind(p), bp.kind(t)), (Kind::Point, Kind::Triangle));
            got.push((p, t));
        });
        bp.edge_pairs(|a, b| {
            assert!(a < b && bp.kind(a) == Kind::Edge && bp.kind(b) == Kind::Edge);
            got.push((a, b));
        });
        once_each(got)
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
        assert_eq!(swept(&bp), want);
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
        assert_eq!(walked(&bp), renewed_queried(&bp));
        bp.end_refit();
        assert!(!bp.is_renewed(40));
        let got = queried(&bp);
        let mut fresh = BroadPhase::default();
        fresh.rebuild(&lo, &hi, 0.01, &edges, &triangles);
        // the same boxes, so the same pairs (the cells may differ: the pairs may not)
        assert_eq!(got, brute(&fresh));
        assert_eq!(got, queried(&fresh));
        assert_eq!(got, swept(&fresh));
        assert!(
            !bp.stale_list.is_empty(),
            "the changed boxes were queried from their own columns"
        );
        // a second refit, of the same points and a few more, before any sort
        let moved = [40u32, 41, 12, 70];
        for p in moved {
            lo[p as usize] += DVec3::new(-0.01, 0.015, 0.02);
            hi[p as usize] += DVec3::new(-0.01, 0.015, 0.02);
        }
        bp.refit(&moved, &lo, &hi, 0.01, &edges, &triangles);
        assert_eq!(walked(&bp), renewed_queried(&bp));
        // the changed columns, kept by merging each refit's boxes in: those of a sort of
        // every box changed since the rebuild, entry for entry
        for k in [Kind::Point, Kind::Edge, Kind::Triangle] {
            let mut all = Columns::default();
            let ids = bp.stale_list.iter().copied().filter(|&id| {
                bp.range(k).contains(&(id as usize)) && bp.slots[id as usize] == Slot::Grid
            });
            all.sort(bp.grid(k), ids, &bp.lo, &bp.hi);
            let kept = &bp.changed[k.index()];
            assert_eq!(kept.entries, all.entries);
            assert_eq!(kept.start, all.start);
            assert_eq!(kept.keys, all.keys);
            assert_eq!(kept.reach, all.reach);
        }
        let got = queried(&bp);
        fresh.rebuild(&lo, &hi, 0.01, &edges, &triangles);
        assert_eq!(got, brute(&fresh));
        // so many moved that every box is sorted again
        let moved: Vec<u32> = (0..81).filter(|p| p % 3 == 0).collect();
        for &p in &moved {
            lo[p as usize] += DVec3::new(0.005, -0.01, 0.0);
            hi[p as usize] += DVec3::new(0.005, -0.01, 0.0);
        }
        bp.refit(&moved, &lo, &hi, 0.01, &edges, &triangles);
        assert!(bp.stale_list.is_empty(), "all sorted again");
        assert_eq!(walked(&bp), renewed_queried(&bp));
        // by a merge of the changed boxes: the columns a sort of every box gives, entry for
        // entry (so the queries report in the same order: the same bits)
        let mut resorted = bp.clone();
        resorted.sort_all();
        for (merged, sorted) in bp.sorted.iter().zip(&resorted.sorted) {
            assert_eq!(merged.entries, sorted.entries);
            assert_eq!(merged.start, sorted.start);
            assert_eq!(merged.keys, sorted.keys);
            assert_eq!(merged.reach, sorted.reach);
        }
        let got = queried(&bp);
        fresh.rebuild(&lo, &hi, 0.01, &edges, &triangles);
        assert_eq!(got, brute(&fresh));
    }
}
