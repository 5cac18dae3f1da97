//! The candidate pairs of cloth-cloth contact as structures of arrays: each field of the
//! point-triangle and the edge-edge candidates in its own array (indices in `u32`, the
//! remembered side beside them), so that the substep's test ([`super::wide`]) reads four
//! candidates' fields with one vector load each. The collection pushes and filters whole
//! candidates ([`VertexFace`], [`EdgeEdge`]); each collection's or renewal's new candidates are
//! then put in pair order (`sort_from`), so the projection's order is not the broad phase's.

use super::{EdgeEdge, VertexFace};
use glam::DVec3;

/// Point-triangle candidates, one array a field of [`VertexFace`].
#[derive(Clone, Debug, Default)]
pub(super) struct VfList {
    pub(super) point: Vec<u32>,
    pub(super) triangle: Vec<u32>,
    /// +1 when the point is kept on the side of the triangle's normal, −1 when not.
    pub(super) side: Vec<f64>,
    /// Deepest wrong-side distance still taken for a pass-through, m.
    pub(super) reach: Vec<f64>,
    /// Scratch of [`VfList::sort_from`].
    sorting: PairSort,
}

impl VfList {
    #[inline]
    pub(super) fn len(&self) -> usize {
        self.point.len()
    }

    /// Bytes its candidates take (what a snapshot of the contact holds).
    pub(super) fn heap_bytes(&self) -> usize {
        self.len() * (2 * std::mem::size_of::<u32>() + 2 * std::mem::size_of::<f64>())
    }

    pub(super) fn clear(&mut self) {
        self.point.clear();
        self.triangle.clear();
        self.side.clear();
        self.reach.clear();
    }

    #[inline]
    pub(super) fn push(&mut self, c: VertexFace) {
        self.point.push(c.point);
        self.triangle.push(c.triangle);
        self.side.push(c.side);
        self.reach.push(c.reach);
    }

    /// Candidate `k`.
    #[inline]
    pub(super) fn get(&self, k: usize) -> VertexFace {
        VertexFace {
            point: self.point[k],
            triangle: self.triangle[k],
            side: self.side[k],
            reach: self.reach[k],
        }
    }

    /// Every candidate in order.
    pub(super) fn iter(&self) -> impl Iterator<Item = VertexFace> + '_ {
        (0..self.len()).map(|k| self.get(k))
    }

    /// Keeps the candidates `keep` says to, in their order.
    pub(super) fn retain(&mut self, mut keep: impl FnMut(&VertexFace) -> bool) {
        let mut n = 0;
        for k in 0..self.len() {
            if keep(&self.get(k)) {
                self.point[n] = self.point[k];
                self.triangle[n] = self.triangle[k];
                self.side[n] = self.side[k];
                self.reach[n] = self.reach[k];
                n += 1;
            }
        }
        self.truncate(n);
    }

    /// Keeps the first `n` candidates.
    fn truncate(&mut self, n: usize) {
        self.point.truncate(n);
        self.triangle.truncate(n);
        self.side.truncate(n);
        self.reach.truncate(n);
    }

    /// Sorts candidates `from..` by their pair (point, then triangle): the order the
    /// projection takes them in is then that of the pairs, whatever order the broad phase
    /// found them in.
    pub(super) fn sort_from(&mut self, from: usize) {
        let sort = &mut self.sorting;
        sort.order(&self.point[from..], &self.triangle[from..]);
        sort.permute_ids(&mut self.point[from..]);
        sort.permute_ids(&mut self.triangle[from..]);
        sort.permute_values(&mut self.side[from..]);
        sort.permute_values(&mut self.reach[from..]);
    }
}

/// Scratch of a sort of candidates by their pair of ids: a counting sort of their indices by
/// the first id, each group (a few pairs) then by the second, and every field permuted once;
/// cheaper than a comparison sort of whole candidates (a full collection gives tens of
/// thousands). Once grown, a sort allocates nothing.
#[derive(Clone, Debug, Default)]
struct PairSort {
    /// Where each first id's group starts (then ends) in `order`.
    at: Vec<u32>,
    /// The candidates' indices in pair order.
    order: Vec<u32>,
    ids: Vec<u32>,
    values: Vec<f64>,
}

impl PairSort {
    /// Sets `order` to the indices of the pairs `(first[k], second[k])` in pair order (each
    /// pair once, so the order is fully set).
    fn order(&mut self, first: &[u32], second: &[u32]) {
        self.order.clear();
        let (Some(&lo), Some(&hi)) = (first.iter().min(), first.iter().max()) else {
            return;
        };
        let at = &mut self.at;
        at.clear();
        at.resize((hi - lo) as usize + 2, 0);
        for &f in first {
            at[(f - lo) as usize + 1] += 1;
        }
        for k in 1..at.len() {
            at[k] += at[k - 1];
        }
        self.order.resize(first.len(), 0);
        for (k, &f) in first.iter().enumerate() {
            let slot = &mut at[(f - lo) as usize];
            self.order[*slot as usize] = k as u32;
            *slot += 1;
        }
        // at[g] is now where group g ends
        let mut start = 0;
        for &end in &at[..at.len() - 1] {
            self.order[start..end as usize].sort_unstable_by_key(|&k| second[k as usize]);
            start = end as usize;
        }
    }

    /// Puts `v`'s entries in the last [`PairSort::order`].
    fn permute_ids(&mut self, v: &mut [u32]) {
        permute(&self.order, &mut self.ids, v);
    }

    /// Puts `v`'s entries in the last [`PairSort::order`].
    fn permute_values(&mut self, v: &mut [f64]) {
        permute(&self.order, &mut self.values, v);
    }
}

/// `v` as `v[order[0]], v[order[1]], ...`, through `scratch`.
fn permute<T: Copy>(order: &[u32], scratch: &mut Vec<T>, v: &mut [T]) {
    scratch.clear();
    scratch.extend(order.iter().map(|&k| v[k as usize]));
    v.copy_from_slice(scratch);
}

/// Edge-edge candidates, one array a field of [`EdgeEdge`] (the direction by coordinates).
#[derive(Clone, Debug, Default)]
pub(super) struct EeList {
    pub(super) a: Vec<u32>,
    pub(super) b: Vec<u32>,
    /// Unit direction from edge `b`'s closest point to edge `a`'s, by coordinate.
    pub(super) dir: [Vec<f64>; 3],
    /// Deepest wrong-side distance still taken for a pass-through, m.
    pub(super) reach: Vec<f64>,
    /// Scratch of [`EeList::sort_from`].
    sorting: PairSort,
}

impl EeList {
    #[inline]
    pub(super) fn len(&self) -> usize {
        self.a.len()
    }

    /// Bytes its candidates take (what a snapshot of the contact holds).
    pub(super) fn heap_bytes(&self) -> usize {
        self.len() * (2 * std::mem::size_of::<u32>() + 4 * std::mem::size_of::<f64>())
    }

    pub(super) fn clear(&mut self) {
        self.a.clear();
        self.b.clear();
        self.dir.iter_mut().for_each(Vec::clear);
        self.reach.clear();
    }

    #[inline]
    pub(super) fn push(&mut self, c: EdgeEdge) {
        self.a.push(c.a);
        self.b.push(c.b);
        self.dir[0].push(c.dir.x);
        self.dir[1].push(c.dir.y);
        self.dir[2].push(c.dir.z);
        self.reach.push(c.reach);
    }

    /// Candidate `k`.
    #[inline]
    pub(super) fn get(&self, k: usize) -> EdgeEdge {
        EdgeEdge {
            a: self.a[k],
            b: self.b[k],
            dir: DVec3::new(self.dir[0][k], self.dir[1][k], self.dir[2][k]),
            reach: self.reach[k],
        }
    }

    /// Every candidate in order.
    pub(super) fn iter(&self) -> impl Iterator<Item = EdgeEdge> + '_ {
        (0..self.len()).map(|k| self.get(k))
    }

    /// Keeps the candidates `keep` says to, in their order.
    pub(super) fn retain(&mut self, mut keep: impl FnMut(&EdgeEdge) -> bool) {
        let mut n = 0;
        for k in 0..self.len() {
            if keep(&self.get(k)) {
                self.a[n] = self.a[k];
                self.b[n] = self.b[k];
                for d in &mut self.dir {
                    d[n] = d[k];
                }
                self.reach[n] = self.reach[k];
                n += 1;
            }
        }
        self.truncate(n);
    }

    /// Keeps the first `n` candidates.
    fn truncate(&mut self, n: usize) {
        self.a.truncate(n);
        self.b.truncate(n);
        self.dir.iter_mut().for_each(|d| d.truncate(n));
        self.reach.truncate(n);
    }

    /// Sorts candidates `from..` by their pair (edge `a`, then `b`), as [`VfList::sort_from`].
    pub(super) fn sort_from(&mut self, from: usize) {
        let sort = &mut self.sorting;
        sort.order(&self.a[from..], &self.b[from..]);
        sort.permute_ids(&mut self.a[from..]);
        sort.permute_ids(&mut self.b[from..]);
        for d in &mut self.dir {
            sort.permute_values(&mut d[from..]);
        }
        sort.permute_values(&mut self.reach[from..]);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pushed_candidates_come_back_in_order_and_retain_keeps_the_chosen() {
        let mut vf = VfList::default();
        let mut ee = EeList::default();
        for i in 0..7u32 {
            vf.push(VertexFace {
                point: i,
                triangle: 10 + i,
                side: if i % 2 == 0 { 1.0 } else { -1.0 },
                reach: 0.01 * f64::from(i),
            });
            ee.push(EdgeEdge {
                a: i,
                b: 20 + i,
                dir: DVec3::new(f64::from(i), -1.0, 0.5),
                reach: 0.02 * f64::from(i),
            });
        }
        assert_eq!(vf.len(), 7);
        assert_eq!(vf.get(3).triangle, 13);
        assert_eq!(ee.get(4).dir, DVec3::new(4.0, -1.0, 0.5));
        vf.retain(|c| c.point % 3 != 0);
        ee.retain(|c| c.a % 3 == 0);
        assert_eq!(vf.iter().map(|c| c.point).collect::<Vec<_>>(), [1, 2, 4, 5]);
        assert_eq!(vf.get(2).side, 1.0);
        assert_eq!(vf.get(3).reach, 0.05);
        let kept: Vec<EdgeEdge> = ee.iter().collect();
        assert_eq!(kept.iter().map(|c| c.b).collect::<Vec<_>>(), [20, 23, 26]);
        assert_eq!(kept[2].dir, DVec3::new(6.0, -1.0, 0.5));
        assert_eq!(kept[1].reach, 0.02 * 3.0);
        // sorted by pair from the second on: the first stays
        vf.push(vf.get(0));
        vf.triangle[4] = 1;
        vf.sort_from(1);
        let pairs: Vec<(u32, u32)> = vf.iter().map(|c| (c.point, c.triangle)).collect();
        assert_eq!(pairs, [(1, 11), (1, 1), (2, 12), (4, 14), (5, 15)]);
        assert_eq!(vf.get(1).reach, 0.01);
        ee.push(EdgeEdge {
            a: 0,
            b: 2,
            dir: DVec3::X,
            reach: 0.5,
        });
        ee.sort_from(0);
        let pairs: Vec<(u32, u32)> = ee.iter().map(|c| (c.a, c.b)).collect();
        assert_eq!(pairs, [(0, 2), (0, 20), (3, 23), (6, 26)]);
        assert_eq!(ee.get(0).dir, DVec3::X);
        vf.clear();
        ee.clear();
        assert_eq!((vf.len(), ee.len()), (0, 0));
    }
}
