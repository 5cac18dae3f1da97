//! The uniform-grid broad phase shared by the crossing count ([`crate::SelfIntersections`])
//! and cloth-cloth contact: which axis-aligned boxes of a set overlap.
//!
//! The boxes go into a uniform grid of cells as wide as the mean box of a chosen range (the
//! triangles), stored as a sorted list of (cell, box) entries: no hash collisions, and no
//! allocation once the buffers have grown to the mesh. A pair of boxes that overlap is
//! reported once, from the cell holding the lowest corner of their overlap, however many
//! cells they share. A box covering more than [`MAX_CELLS`] cells (stretched, blown up, a
//! point flying off) is tested against every box instead of flooding the grid. A box marked
//! not finite is left out.

use glam::DVec3;
use std::ops::Range;

/// Most grid cells one box may cover before it is tested against every box instead.
pub(crate) const MAX_CELLS: i64 = 64;

/// Bits of a cell index along one axis in a packed cell key.
const CELL_BITS: u32 = 21;

/// How a box takes part in one pass.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Slot {
    /// Non-finite: left out.
    Skipped,
    /// In the grid.
    Grid,
    /// Too large for the grid: tested against every box.
    Oversized,
}

/// A box entered in one grid cell (the cell's three indices packed into `cell`); sorting
/// groups a cell's boxes together, by index within a cell.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
struct CellEntry {
    cell: u64,
    id: u32,
}

/// The boxes of one pass and the grid over them, with the buffers kept from pass to pass.
#[derive(Clone, Debug, Default)]
pub(crate) struct BoxGrid {
    /// Lower corners, m.
    lo: Vec<DVec3>,
    /// Upper corners, m.
    hi: Vec<DVec3>,
    slots: Vec<Slot>,
    /// The cell of each box's lower corner in the last pass.
    cell_lo: Vec<[i64; 3]>,
    entries: Vec<CellEntry>,
    oversized: Vec<u32>,
}

impl BoxGrid {
    /// Removes every box (the buffers are kept).
    pub(crate) fn clear(&mut self) {
        self.lo.clear();
        self.hi.clear();
        self.slots.clear();
    }

    /// Adds the box `lo ..= hi` (m) as the next index; `finite: false` leaves it out of every
    /// pair.
    #[inline]
    pub(crate) fn push(&mut self, lo: DVec3, hi: DVec3, finite: bool) {
        self.lo.push(lo);
        self.hi.push(hi);
        self.slots
            .push(if finite { Slot::Grid } else { Slot::Skipped });
    }

    /// Calls `f(a, b)` once for every pair of overlapping boxes `a < b` for which
    /// `pairs(a, b)` holds. The cells are as wide as the mean box of `sizing` (none there: no
    /// pairs). Boxes from `inert` on pair with no box after them (a range of one kind that
    /// meets only earlier kinds), which ends a cell's scan early.
    pub(crate) fn for_each_pair(
        &mut self,
        sizing: Range<usize>,
        inert: usize,
        pairs: impl Fn(usize, usize) -> bool,
        mut f: impl FnMut(usize, usize),
    ) {
        self.entries.clear();
        self.oversized.clear();
        let n = self.lo.len();
        let mut world_lo = DVec3::splat(f64::INFINITY);
        let mut world_hi = DVec3::splat(f64::NEG_INFINITY);
        let (mut extent_sum, mut counted) = (0.0, 0usize);
        for id in 0..n {
            if self.slots[id] != Slot::Grid {
                continue;
            }
            world_lo = world_lo.min(self.lo[id]);
            world_hi = world_hi.max(self.hi[id]);
            if sizing.contains(&id) {
                extent_sum += (self.hi[id] - self.lo[id]).max_element();
                counted += 1;
            }
        }
        if counted == 0 {
            return;
        }
        let mean_extent = extent_sum / counted as f64;
        // every box a point: points overlap nothing of a width
        if mean_extent.is_nan() || mean_extent <= 0.0 {
            return;
        }
        // cells no smaller than the world's extent / 2^20, so every cell index fits its 21 bits
        let world_extent = (world_hi - world_lo).max_element();
        let cell_side = mean_extent.max(world_extent / f64::from(1u32 << (CELL_BITS - 1)));
        let grid = Grid {
            origin: world_lo,
            inv_cell: 1.0 / cell_side,
        };
        self.cell_lo.resize(n, [0; 3]);
        for id in 0..n {
            if self.slots[id] != Slot::Grid {
                continue;
            }
            let (lo, hi) = (grid.cell(self.lo[id]), grid.cell(self.hi[id]));
            self.cell_lo[id] = lo;
            let cells = (0..3).fold(1i64, |acc, k| {
                acc.saturating_mul(hi[k].saturating_sub(lo[k]).saturating_add(1))
            });
            if cells > MAX_CELLS {
                self.slots[id] = Slot::Oversized;
                self.oversized.push(id as u32);
                continue;
            }
            for x in lo[0]..=hi[0] {
                for y in lo[1]..=hi[1] {
                    for z in lo[2]..=hi[2] {
                        self.entries.push(CellEntry {
                            cell: pack([x, y, z]),
                            id: id as u32,
                        });
                    }
                }
            }
        }
        self.entries.sort_unstable();

        let mut start = 0;
        while start < self.entries.len() {
            let cell = self.entries[start].cell;
            let mut end = start + 1;
            while end < self.entries.len() && self.entries[end].cell == cell {
                end += 1;
            }
            for i in start..end {
                let a = self.entries[i].id as usize;
                if a >= inert {
                    // a run is sorted by index: only inert boxes follow
                    break;
                }
                for j in i + 1..end {
                    let b = self.entries[j].id as usize;
                    if !pairs(a, b) || !self.overlap(a, b) {
                        continue;
                    }
                    // judged in one cell only: the one holding the lowest corner of the overlap
                    // (the cell of the larger coordinate is the larger cell)
                    let (ca, cb) = (self.cell_lo[a], self.cell_lo[b]);
                    if pack([ca[0].max(cb[0]), ca[1].max(cb[1]), ca[2].max(cb[2])]) != cell {
                        continue;
                    }
                    f(a, b);
                }
            }
            start = end;
        }

        for &o in &self.oversized {
            let o = o as usize;
            for k in 0..n {
                let other_oversized = self.slots[k] == Slot::Oversized;
                if k == o || self.slots[k] == Slot::Skipped || (other_oversized && k < o) {
                    continue;
                }
                let (a, b) = (o.min(k), o.max(k));
                if pairs(a, b) && self.overlap(a, b) {
                    f(a, b);
                }
            }
        }
    }

    /// Whether boxes `a` and `b` overlap (touching counts).
    #[inline]
    pub(crate) fn overlap(&self, a: usize, b: usize) -> bool {
        self.lo[a].cmple(self.hi[b]).all() && self.lo[b].cmple(self.hi[a]).all()
    }

    /// Whether box `id` takes part (it was pushed finite).
    #[cfg(test)]
    pub(crate) fn finite(&self, id: usize) -> bool {
        self.slots[id] != Slot::Skipped
    }

    /// Whether the last pass tested some box against every box.
    #[cfg(test)]
    pub(crate) fn had_oversized(&self) -> bool {
        !self.oversized.is_empty()
    }

    /// Number of boxes.
    #[cfg(test)]
    pub(crate) fn len(&self) -> usize {
        self.lo.len()
    }
}

/// The uniform grid of one pass: cells of side `1 / inv_cell` from `origin`.
#[derive(Clone, Copy, Debug)]
struct Grid {
    origin: DVec3,
    inv_cell: f64,
}

impl Grid {
    /// The cell holding `p` (a float cell index beyond the i64 range saturates).
    #[inline]
    fn cell(&self, p: DVec3) -> [i64; 3] {
        let c = ((p - self.origin) * self.inv_cell).floor();
        [c.x as i64, c.y as i64, c.z as i64]
    }
}

/// One key for a cell's three indices (each in 0..2^21 by the choice of the cell side).
#[inline]
fn pack([x, y, z]: [i64; 3]) -> u64 {
    let mask = (1u64 << CELL_BITS) - 1;
    ((x as u64 & mask) << (2 * CELL_BITS)) | ((y as u64 & mask) << CELL_BITS) | (z as u64 & mask)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_overlapping_pair_is_reported_once_and_the_filter_and_skips_hold() {
        // boxes of a noisy field, one huge (oversized), one left out, odd ones only pairing
        // with even ones
        let mut seed = 11u64;
        let mut grid = BoxGrid::default();
        for k in 0..400 {
            let r = |s: &mut u64| crate::spring_runs::test_noise(s);
            let c = DVec3::new(r(&mut seed), r(&mut seed), r(&mut seed));
            let half = DVec3::splat(0.02 + 0.03 * r(&mut seed).abs());
            let half = if k == 17 { DVec3::splat(5.0) } else { half };
            grid.push(c - half, c + half, k != 33);
        }
        let pairs = |a: usize, b: usize| (a + b) % 2 == 1;
        let mut got = Vec::new();
        grid.for_each_pair(0..400, 400, pairs, |a, b| got.push((a, b)));
        assert!(grid.had_oversized());
        let mut want = Vec::new();
        for a in 0..grid.len() {
            for b in a + 1..grid.len() {
                if grid.finite(a) && grid.finite(b) && pairs(a, b) && grid.overlap(a, b) {
                    want.push((a, b));
                }
            }
        }
        got.sort_unstable();
        assert!(want.len() > 200, "{} pairs", want.len());
        assert!(want.iter().any(|&(a, b)| a == 17 || b == 17));
        assert!(!want.iter().any(|&(a, b)| a == 33 || b == 33));
        assert_eq!(got, want);
    }
}
