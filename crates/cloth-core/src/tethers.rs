//! Long-range attachments (Kim, Chentanez & Müller 2012, "Long Range Attachments — A Method to
//! Simulate Inextensible Clothing in Computer Games"): every free point may be no farther from
//! its nearest held point (pinned or attached) than its rest distance to it along the fabric.
//!
//! A hanging cloth stretches under one constraint iteration because the Gauss-Seidel sweep
//! carries a correction only a few springs a sweep, while gravity pulls every point every
//! substep: the error adds up down a column. A tether is one unilateral constraint per free
//! point straight to the point that holds the column, so the accumulated stretch is taken out in
//! one pass, whatever the column's length. It never acts on fabric that is not stretched (the
//! straight distance of unstretched fabric is at most its geodesic distance), so folds, pleats
//! and swings are untouched.
//!
//! The rest distance along the fabric is the shortest path over the cloth's springs with their
//! rest lengths (Dijkstra from all held points at once): exact down a column, and at most a few
//! per cent long in between (structural, shear and bending edges), which only makes a tether
//! slacker, never tighter than the fabric. The held point is kinematic (inverse mass 0), so the
//! projection moves the free point alone, onto the sphere of that radius around it.

use crate::cloth::{Cloth, PointState};
use glam::DVec3;
use std::cmp::Ordering;
use std::collections::BinaryHeap;

/// One tether per free point that some held point reaches through the springs.
#[derive(Clone, Debug, Default, PartialEq)]
pub(crate) struct Tethers {
    /// The tethered free point.
    point: Vec<u32>,
    /// Its nearest held point along the fabric.
    anchor: Vec<u32>,
    /// Rest distance along the fabric from `anchor` to `point`, m.
    reach: Vec<f64>,
    /// Number of held points the tethers were built for (a change of point states rebuilds).
    held: usize,
}

/// A point on Dijkstra's frontier: its distance (m), itself, the held point it was reached from.
#[derive(Clone, Copy, PartialEq)]
struct Frontier(f64, u32, u32);

impl Eq for Frontier {}

impl Ord for Frontier {
    fn cmp(&self, other: &Self) -> Ordering {
        // a min-heap on the distance; ties broken by the point for a deterministic order
        other
            .0
            .total_cmp(&self.0)
            .then_with(|| other.1.cmp(&self.1))
    }
}

impl PartialOrd for Frontier {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

/// Every point's rest distance along the fabric to its nearest held point (pinned or
/// attached): the shortest path over the cloth's springs with their rest lengths, Dijkstra from
/// all held points at once. The tethers' reach, and the strain limit's chains (each point hangs
/// from the neighbour one spring nearer the held points).
pub(crate) struct FabricDistance {
    /// Distance of each point, m (0 for a held point, infinite where no held point reaches).
    pub(crate) dist: Vec<f64>,
    /// The held point each point is nearest to (`u32::MAX` where none reaches).
    pub(crate) from: Vec<u32>,
    /// Number of held points.
    pub(crate) held: usize,
}

impl FabricDistance {
    /// The distances of `cloth`'s points (see the type).
    pub(crate) fn new(cloth: &Cloth) -> Self {
        let n = cloth.len();
        let states = cloth.states();
        let mut adjacency: Vec<Vec<(u32, f64)>> = vec![Vec::new(); n];
        for s in cloth.springs() {
            if s.rest_length > 0.0 && s.rest_length.is_finite() {
                adjacency[s.a as usize].push((s.b, s.rest_length));
                adjacency[s.b as usize].push((s.a, s.rest_length));
            }
        }
        let mut dist = vec![f64::INFINITY; n];
        let mut from = vec![u32::MAX; n];
        let mut heap = BinaryHeap::new();
        let mut held = 0;
        for (i, st) in states.iter().enumerate() {
            if *st != PointState::Free {
                held += 1;
                dist[i] = 0.0;
                from[i] = i as u32;
                heap.push(Frontier(0.0, i as u32, i as u32));
            }
        }
        while let Some(Frontier(d, p, a)) = heap.pop() {
            if d > dist[p as usize] {
                continue;
            }
            for &(q, len) in &adjacency[p as usize] {
                let nd = d + len;
                if nd < dist[q as usize] {
                    dist[q as usize] = nd;
                    from[q as usize] = a;
                    heap.push(Frontier(nd, q, a));
                }
            }
        }
        Self { dist, from, held }
    }
}

impl Tethers {
    /// The tethers of `cloth`: for each free point the held point nearest along the springs
    /// (rest lengths) and that distance. Free points no held point reaches get none.
    pub(crate) fn new(cloth: &Cloth) -> Self {
        let n = cloth.len();
        let states = cloth.states();
        let FabricDistance { dist, from, held } = FabricDistance::new(cloth);
        let mut out = Tethers {
            held,
            ..Tethers::default()
        };
        for i in 0..n {
            if states[i] == PointState::Free && dist[i].is_finite() {
                out.point.push(i as u32);
                out.anchor.push(from[i]);
                out.reach.push(dist[i]);
            }
        }
        out
    }

    /// Whether these tethers were built for a cloth with `held` held points.
    pub(crate) fn built_for(&self, held: usize) -> bool {
        self.held == held
    }

    /// Number of tethers.
    #[cfg(test)]
    pub(crate) fn len(&self) -> usize {
        self.point.len()
    }

    /// Projects every tether: a free point (inverse mass `w > 0`) farther from its anchor than
    /// its reach is moved onto the sphere of that radius around the anchor. No allocation.
    pub(crate) fn project(&self, w: &[f64], pos: &mut [DVec3]) {
        for k in 0..self.point.len() {
            let (p, a) = (self.point[k] as usize, self.anchor[k] as usize);
            if w[p] == 0.0 {
                continue;
            }
            let d = pos[p] - pos[a];
            let len2 = d.length_squared();
            let reach = self.reach[k];
            if len2 > reach * reach {
                pos[p] = pos[a] + d * (reach / len2.sqrt());
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_column_is_tethered_to_its_top_by_its_rest_length() {
        // a 3 x 5 grid of 0.1 m cells, top row pinned
        let c = Cloth::hanging_grid(3, 5);
        let t = Tethers::new(&c);
        assert_eq!(t.len(), 12);
        // the bottom middle point hangs from the top middle one, 0.4 m along the fabric
        let k = t.point.iter().position(|&q| q == 13).unwrap();
        assert_eq!(t.anchor[k], 1);
        assert!((t.reach[k] - 0.4).abs() < 1e-12);
        // a point stretched away is pulled back onto its reach; one within it stays
        let w = vec![1.0; c.len()];
        let mut pos = c.positions().to_vec();
        pos[13] = pos[1] + DVec3::new(0.0, -0.5, 0.0);
        pos[4] += DVec3::new(0.0, 0.05, 0.0);
        let before4 = pos[4];
        t.project(&w, &mut pos);
        assert!(((pos[13] - pos[1]).length() - 0.4).abs() < 1e-12);
        assert_eq!(pos[4], before4);
        assert!(t.built_for(3) && !t.built_for(4));
    }
}
