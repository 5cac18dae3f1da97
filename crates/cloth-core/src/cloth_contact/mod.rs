//! Cloth-cloth contact: the cloth's triangles keep a thickness apart from each other, within
//! one sheet and between the sheets of one cloth (several layers are several sheets of one
//! [`crate::Cloth`], their triangles given together), with friction.
//!
//! Geometry is kept apart from dynamics: [`broad_phase`] finds the boxes that may meet (on the
//! grid of [`crate::box_grid`], shared with the crossing count), [`proximity`] measures a
//! point against a triangle and an edge against an edge, and this module collects the
//! candidate pairs (the narrow phase) and projects them (the response). The method
//! (docs/self-contact.md says why):
//! 1. **Collect when needed** ([`ClothContact::refresh`], at every XPBD substep and after every
//!    force-based step): each point has a window, the box of its motion over the substep at the
//!    last collection. While every point, less the cloth's mean motion since, stays within
//!    [`SKIN`] of its window the candidates are complete and are kept; when one leaves, every
//!    point is paired with every triangle not holding it, and every edge with every edge
//!    sharing no point, whose boxes (the windows grown by half the thickness and the skin)
//!    overlap, kept when the distance at the substep's start is within the thickness plus
//!    `2 √3` skins plus the pair's travel over the substep. A substep so costs the pairs within
//!    reach of its own motion, not of a frame's. Each candidate has **a side**: a point above
//!    or below the triangle's plane, the direction from one edge to the other; a pair already
//!    a candidate keeps the side it had while its foot stays inside (its closest points
//!    interior).
//! 2. **Project** ([`ClothContact::project`]), as a zero-compliance inequality constraint (XPBD:
//!    Macklin et al. 2016, 2019): `C = side · distance − thickness ≥ 0`, the distance from the
//!    point to the triangle's plane (its foot inside the triangle), or between the two edges'
//!    closest interior points, the correction shared by inverse mass and barycentric weight
//!    (Bridson, Fedkiw & Anderson 2002, §7.1's weighting), then position-level Coulomb friction
//!    on the pair's relative tangential motion over the substep (Macklin et al. 2014, §6.1).
//!    The remembered side is what stops a pass-through: a point that crossed the plane is
//!    still pushed back to where it came from, by at most its own motion in the substep and
//!    [`WRONG_SIDE_STEP`] thicknesses.
//! 3. The force-based integrators take the same check and projection of the positions after
//!    each of their steps, then a velocity filter: every pair still within the thickness loses
//!    its approaching normal velocity (an inelastic impulse, shared as the projection is) and
//!    part of its tangential velocity by Coulomb friction (Bridson et al. 2002, §7.1-7.2).
//!
//! No step allocates once the buffers have grown to the mesh and the candidates.

mod broad_phase;
mod proximity;

use crate::cloth::{Cloth, ClothError, PointState};
use crate::settings::SelfContactSettings;
use broad_phase::{BroadPhase, Kind};
use glam::DVec3;
use proximity::edge_edge;
pub use proximity::{PointTriangle, point_triangle};
use std::time::Instant;

/// A point near a triangle at the last collection.
#[derive(Clone, Copy, Debug, PartialEq)]
struct VertexFace {
    point: u32,
    triangle: u32,
    /// +1 when the point was on the side of the triangle's normal, −1 when not.
    side: f64,
    /// Deepest wrong-side distance still taken for a pass-through, m.
    reach: f64,
}

/// Two edges near each other at the last collection.
#[derive(Clone, Copy, Debug, PartialEq)]
struct EdgeEdge {
    a: u32,
    b: u32,
    /// Unit direction from edge `b`'s closest point to edge `a`'s (the side `a` stays on).
    dir: DVec3,
    /// Deepest wrong-side distance still taken for a pass-through, m.
    reach: f64,
}

/// Wall time of the contact's parts over the solver's life, s: broad phase (boxes and grid),
/// narrow phase (the distance tests that keep a candidate), response (the projections).
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SelfContactTiming {
    /// Building the swept boxes and the grid, and pairing the boxes, s.
    pub broad_phase_s: f64,
    /// Measuring the box pairs and keeping the candidates, s.
    pub narrow_phase_s: f64,
    /// Projecting the candidates in the substeps, s (force-based integrators; for XPBD it is
    /// inside the integrator's step and not timed apart).
    pub response_s: f64,
    /// Candidate point-triangle pairs of the last collection.
    pub vertex_face: usize,
    /// Candidate edge-edge pairs of the last collection.
    pub edge_edge: usize,
    /// Collections so far (a collection is taken when a point leaves its window).
    #[serde(default)]
    pub collections: u64,
    /// Windows checked so far (one a substep), so `collections / checks` is how often the
    /// candidates were renewed.
    #[serde(default)]
    pub checks: u64,
    /// Point-triangle candidates summed over the checks (divide by `checks` for the mean
    /// number projected a substep).
    #[serde(default)]
    pub vertex_face_sum: u64,
    /// Edge-edge candidates summed over the checks.
    #[serde(default)]
    pub edge_edge_sum: u64,
}

/// The contact mesh of one solver (triangles and their edges), the candidates of the last
/// collection, each point's window, and the buffers of all.
#[derive(Clone, Debug, Default)]
pub(crate) struct ClothContact {
    triangles: Vec<[u32; 3]>,
    /// Every edge of the triangles once, the lower index first.
    edges: Vec<[u32; 2]>,
    broad: BroadPhase,
    /// Box pairs of the broad phase (indices of [`BroadPhase`]).
    pairs: Vec<[u32; 2]>,
    /// Candidates, in the order the grid reports them.
    vf: Vec<VertexFace>,
    ee: Vec<EdgeEdge>,
    /// The candidates of the collection before, whose sides a new collection inherits.
    old_vf: Vec<VertexFace>,
    old_ee: Vec<EdgeEdge>,
    /// Each point's window: the box of its substep motion at the collection (start to
    /// predicted end), m, in the collection's frame. The candidates hold while every point,
    /// less the cloth's mean motion since, stays within [`SKIN`] of its window.
    window_lo: Vec<DVec3>,
    window_hi: Vec<DVec3>,
    /// Mean predicted position at the collection, m.
    window_mean: DVec3,
    /// Whether the candidates and windows are of this cloth's state (false before the first
    /// collection and after a change of the settings).
    collected: bool,
    /// Thickness the candidates were collected for, m.
    collected_thickness: f64,
    /// Inverse masses, 1/kg (0 for pinned and attached points).
    inv_mass: Vec<f64>,
    /// Positions before a force-based step, m.
    before: Vec<DVec3>,
    timing: SelfContactTiming,
}

/// How far (m, along each axis) a point may move from its window, beyond the cloth's mean
/// motion, before the candidates are collected again. Two points within the thickness now
/// were within `thickness + 2 √3 SKIN` plus their substep's travel at the collection, so the
/// candidates are every pair within that: a wider skin means fewer collections and more
/// candidates to project at every substep.
const SKIN: f64 = 0.002;

/// How deep (in thicknesses, beyond its own motion along the normal in the substep) a pair
/// found through the other is put back in one substep: a pass-through of this substep goes
/// back at once, and a tangle older than the candidates comes apart over a few substeps
/// instead of being flung (unbounded, the tangled gathered waist of the default skirt blew
/// the cloth up within 0.1 s).
const WRONG_SIDE_STEP: f64 = 3.0;

/// Longest travel of a point over one substep the reach allows for, m (12 m/s at 1/600 s): a
/// point moving farther is flying off, and its reach stays bounded.
const MAX_TRAVEL: f64 = 0.02;

/// A point this far (m) beyond its window has jumped (a reset, a seek), not moved: the sides
/// remembered from before are dropped.
const JUMP: f64 = 0.1;

impl ClothContact {
    /// The contact of `triangles` (indices into a cloth of `points` points).
    pub(crate) fn new(points: usize, triangles: &[[u32; 3]]) -> Result<Self, ClothError> {
        for (i, t) in triangles.iter().enumerate() {
            let bad = t.iter().any(|&p| p as usize >= points)
                || t[0] == t[1]
                || t[1] == t[2]
                || t[0] == t[2];
            if bad {
                return Err(ClothError::BadTriangle { triangle: i });
            }
        }
        let edges = unique_edges(triangles);
        Ok(Self {
            triangles: triangles.to_vec(),
            edges,
            inv_mass: vec![0.0; points],
            ..Self::default()
        })
    }

    /// Timings and candidate counts so far.
    pub(crate) fn timing(&self) -> SelfContactTiming {
        self.timing
    }

    /// Makes the candidates hold for positions `now` (m) that were `prev` (m) at the start of
    /// the substep, with inverse masses `w` (1/kg): collects them again when a point has left
    /// its window (or on the first call), else keeps them. A substep then costs what the
    /// pairs within reach of its motion cost, not those of a frame's.
    fn refresh(
        &mut self,
        prev: &[DVec3],
        now: &[DVec3],
        w: &[f64],
        settings: &SelfContactSettings,
    ) {
        self.timing.checks += 1;
        let excursion = if self.collected && self.collected_thickness == settings.thickness {
            self.excursion(now)
        } else {
            f64::INFINITY
        };
        if excursion > SKIN || excursion.is_nan() {
            self.collect(prev, now, w, excursion <= JUMP, settings);
        }
        self.timing.vertex_face_sum += self.vf.len() as u64;
        self.timing.edge_edge_sum += self.ee.len() as u64;
    }

    /// The response of one XPBD substep: the candidates made to hold for positions `pos` (m)
    /// that were `prev` (m) at the substep's start ([`ClothContact::refresh`]), then each
    /// projected once ([`ClothContact::project`]), with inverse masses `w` (1/kg).
    pub(crate) fn substep(
        &mut self,
        pos: &mut [DVec3],
        prev: &[DVec3],
        w: &[f64],
        settings: &SelfContactSettings,
    ) {
        self.refresh(prev, pos, w, settings);
        self.project(pos, prev, w, settings);
    }

    /// The farthest any point of `pred` (m), less the mean motion since the collection, lies
    /// outside its window along an axis, m (0 when all are inside; NaN for a NaN position).
    fn excursion(&self, pred: &[DVec3]) -> f64 {
        if pred.is_empty() {
            return 0.0;
        }
        let mean = pred.iter().copied().sum::<DVec3>() / pred.len() as f64;
        let shift = mean - self.window_mean;
        let mut worst = 0.0f64;
        for ((x, lo), hi) in pred.iter().zip(&self.window_lo).zip(&self.window_hi) {
            let y = *x - shift;
            let out = (*lo - y).max(y - *hi).max_element();
            if out.is_nan() {
                // a NaN position ends the search: no window holds it
                return f64::NAN;
            }
            worst = worst.max(out);
        }
        worst
    }

    /// Collects the candidate pairs of a substep from `prev` (m) to `now` (m), with inverse
    /// masses `w` (1/kg): every point against every triangle not holding it, and every edge against every
    /// edge sharing no point, whose boxes (each point's box from `prev` to `now`,
    /// grown by half the thickness and [`SKIN`]) overlap, kept when the distance at `prev` is
    /// within the reach `thickness + 2 √3 SKIN` plus the pair's travel. A pair also in the
    /// collection before (`keep_sides`) keeps the side it had while its foot is inside the
    /// triangle (edges: their closest points inside both), so a pair that passed through
    /// between two collections is still pushed back.
    fn collect(
        &mut self,
        prev: &[DVec3],
        pred: &[DVec3],
        inv_mass: &[f64],
        keep_sides: bool,
        settings: &SelfContactSettings,
    ) {
        let t0 = Instant::now();
        self.timing.collections += 1;
        let h = settings.thickness;
        std::mem::swap(&mut self.vf, &mut self.old_vf);
        std::mem::swap(&mut self.ee, &mut self.old_ee);
        if keep_sides {
            // sorted for the look-ups; the new candidates stay in the grid's order
            self.old_vf.sort_unstable_by_key(|c| (c.point, c.triangle));
            self.old_ee.sort_unstable_by_key(|c| (c.a, c.b));
        } else {
            self.old_vf.clear();
            self.old_ee.clear();
        }
        let Self {
            triangles,
            edges,
            broad,
            pairs,
            vf,
            ee,
            old_vf,
            old_ee,
            window_lo,
            window_hi,
            window_mean,
            timing,
            ..
        } = self;
        window_lo.clear();
        window_hi.clear();
        window_lo.extend(prev.iter().zip(pred).map(|(a, b)| a.min(*b)));
        window_hi.extend(prev.iter().zip(pred).map(|(a, b)| a.max(*b)));
        *window_mean = if pred.is_empty() {
            DVec3::ZERO
        } else {
            pred.iter().copied().sum::<DVec3>() / pred.len() as f64
        };
        broad.build(window_lo, window_hi, 0.5 * h + SKIN, edges, triangles);
        pairs.clear();
        broad.for_each_pair(|a, b| pairs.push([a as u32, b as u32]));
        let t1 = Instant::now();

        vf.clear();
        ee.clear();
        let (edge0, tri0) = (broad.edge_base(), broad.triangle_base());
        let base = h + 2.0 * 3f64.sqrt() * SKIN;
        let travel = |i: u32| {
            (pred[i as usize] - prev[i as usize])
                .length()
                .min(MAX_TRAVEL)
        };
        let moving = |ids: &[u32]| ids.iter().any(|&i| inv_mass[i as usize] > 0.0);
        for &[a, b] in pairs.iter() {
            let (a, b) = (a as usize, b as usize);
            if broad.kind(a) == Kind::Point {
                let p = a as u32;
                let t = triangles[b - tri0];
                if t.contains(&p) || !(moving(&t) || inv_mass[a] > 0.0) {
                    continue;
                }
                let [ta, tb, tc] = t.map(|i| prev[i as usize]);
                let Some(pt) = point_triangle(prev[a], ta, tb, tc) else {
                    continue;
                };
                let reach = base + travel(p) + t.map(travel).into_iter().fold(0.0, f64::max);
                // A point beside the triangle and in its plane is a neighbour on the same
                // surface (a flat or gently curved sheet), not a layer: it has no side.
                let same_surface = pt.distance.abs() < 0.5 * h && !pt.inside(0.0);
                if pt.distance.abs() < reach && !same_surface {
                    let triangle = (b - tri0) as u32;
                    let mut side = if pt.distance >= 0.0 { 1.0 } else { -1.0 };
                    if pt.inside(0.0) {
                        let key = (p, triangle);
                        if let Ok(k) = old_vf.binary_search_by_key(&key, |c| (c.point, c.triangle))
                        {
                            side = old_vf[k].side;
                        }
                    }
                    vf.push(VertexFace {
                        point: p,
                        triangle,
                        side,
                        reach,
                    });
                }
            } else {
                let (ea, eb) = (edges[a - edge0], edges[b - edge0]);
                let ends = [ea[0], ea[1], eb[0], eb[1]];
                if ea.iter().any(|p| eb.contains(p)) || !moving(&ends) {
                    continue;
                }
                let [p0, p1, q0, q1] = ends.map(|i| prev[i as usize]);
                let Some((s, t)) = edge_edge(p0, p1, q0, q1) else {
                    continue;
                };
                let d = p0.lerp(p1, s) - q0.lerp(q1, t);
                let len = d.length();
                let reach = base + 2.0 * ends.map(travel).into_iter().fold(0.0, f64::max);
                if len > 0.0 && len < reach {
                    let (a, b) = ((a - edge0) as u32, (b - edge0) as u32);
                    let mut dir = d / len;
                    // the side it was on, in today's direction
                    if s > 0.0
                        && s < 1.0
                        && t > 0.0
                        && t < 1.0
                        && let Ok(k) = old_ee.binary_search_by_key(&(a, b), |c| (c.a, c.b))
                        && dir.dot(old_ee[k].dir) < 0.0
                    {
                        dir = -dir;
                    }
                    ee.push(EdgeEdge { a, b, dir, reach });
                }
            }
        }
        timing.broad_phase_s += (t1 - t0).as_secs_f64();
        timing.narrow_phase_s += t1.elapsed().as_secs_f64();
        timing.vertex_face = vf.len();
        timing.edge_edge = ee.len();
        self.collected = true;
        self.collected_thickness = h;
    }

    /// Projects every candidate once (Gauss-Seidel, in collection order) on positions `pos`
    /// (m) that were `prev` (m) at the start of the substep, with inverse masses `w` (1/kg).
    pub(crate) fn project(
        &self,
        pos: &mut [DVec3],
        prev: &[DVec3],
        w: &[f64],
        settings: &SelfContactSettings,
    ) {
        let (h, mu) = (settings.thickness, settings.friction);
        // each pair is measured after the corrections of the pairs before it (Gauss-Seidel)
        for k in 0..self.vf.len() + self.ee.len() {
            if let Some((pair, depth)) = self.active(k, pos, h) {
                // through the other: back by its motion in this substep and a few thicknesses
                let through = WRONG_SIDE_STEP * h + pair.normal_motion(pos, prev).abs();
                let depth = if depth > h { depth.min(through) } else { depth };
                pair.solve(pos, prev, w, depth, mu);
            }
        }
    }

    /// The inverse masses of `cloth`'s points, 1/kg (0 for pinned and attached points).
    fn set_inverse_masses(&mut self, cloth: &Cloth) {
        for ((w, state), m) in self.inv_mass.iter_mut().zip(&cloth.state).zip(&cloth.mass) {
            *w = if *state == PointState::Free {
                1.0 / m
            } else {
                0.0
            };
        }
    }

    /// Keeps a note of the positions before a force-based integrator's step.
    pub(crate) fn before_step(&mut self, cloth: &Cloth) {
        self.before.clear();
        self.before.extend_from_slice(&cloth.pos);
    }

    /// The response after a force-based integrator's step: the candidates made to hold for
    /// the step's motion ([`ClothContact::refresh`]), the projection of
    /// [`ClothContact::project`] over the step (positions only), then the velocity filter:
    /// every pair within the thickness loses its approaching normal velocity (an inelastic
    /// impulse shared as the projection is) and its tangential velocity is reduced by `μ`
    /// times that change (Bridson, Fedkiw & Anderson 2002, §7.1-7.2).
    pub(crate) fn after_step(&mut self, cloth: &mut Cloth, settings: &SelfContactSettings) {
        self.set_inverse_masses(cloth);
        let (before, inv_mass) = (
            std::mem::take(&mut self.before),
            std::mem::take(&mut self.inv_mass),
        );
        self.refresh(&before, &cloth.pos, &inv_mass, settings);
        let t1 = Instant::now();
        let Cloth { pos, vel, .. } = cloth;
        self.project(pos, &before, &inv_mass, settings);
        for k in 0..self.vf.len() + self.ee.len() {
            if let Some((pair, _)) = self.active(k, pos, settings.thickness) {
                pair.stop_approach(vel, &inv_mass, settings.friction);
            }
        }
        self.before = before;
        self.inv_mass = inv_mass;
        // (the collection times itself as the broad and narrow phases)
        self.timing.response_s += t1.elapsed().as_secs_f64();
    }

    /// Candidate `k` (the point-triangle pairs first, then the edge-edge pairs) as a pair to
    /// solve with its depth below `h` (m), when it is now closer than `h` on its side.
    fn active(&self, k: usize, pos: &[DVec3], h: f64) -> Option<(Pair, f64)> {
        if let Some(c) = self.vf.get(k) {
            let p = c.point as usize;
            let t = self.triangles[c.triangle as usize].map(|i| i as usize);
            let pt = point_triangle(pos[p], pos[t[0]], pos[t[1]], pos[t[2]])?;
            let signed = c.side * pt.distance;
            if signed >= h || signed < -c.reach || !pt.inside(0.0) {
                return None;
            }
            let [b0, b1, b2] = pt.bary;
            let pair = Pair {
                ids: [p, t[0], t[1], t[2]],
                g: [1.0, -b0, -b1, -b2],
                n: pt.normal * c.side,
            };
            return Some((pair, h - signed));
        }
        let c = &self.ee[k - self.vf.len()];
        let (ea, eb) = (self.edges[c.a as usize], self.edges[c.b as usize]);
        let ids = [ea[0], ea[1], eb[0], eb[1]].map(|i| i as usize);
        let [p0, p1, q0, q1] = ids.map(|i| pos[i]);
        let (s, t) = edge_edge(p0, p1, q0, q1)?;
        if s <= 0.0 || s >= 1.0 || t <= 0.0 || t >= 1.0 {
            return None;
        }
        let d = p0.lerp(p1, s) - q0.lerp(q1, t);
        let len = d.length();
        let crossed = d.dot(c.dir) < 0.0;
        let signed = if crossed { -len } else { len };
        if signed >= h || signed < -c.reach {
            return None;
        }
        let n = if len > 1e-12 {
            if crossed { -d / len } else { d / len }
        } else {
            c.dir
        };
        let pair = Pair {
            ids,
            g: [1.0 - s, s, -(1.0 - t), -t],
            n,
        };
        Some((pair, h - signed))
    }
}

/// One contact being solved: points `ids` whose constraint gradients are `g[k] n` (the
/// barycentric weights, signed: the point or first edge positive).
struct Pair {
    ids: [usize; 4],
    g: [f64; 4],
    /// Unit normal of the contact, pointing to the side the first of the pair must stay on.
    n: DVec3,
}

impl Pair {
    /// The pair's relative motion along its normal since `prev` (m).
    #[inline]
    fn normal_motion(&self, pos: &[DVec3], prev: &[DVec3]) -> f64 {
        let rel: DVec3 = (0..4)
            .map(|k| (pos[self.ids[k]] - prev[self.ids[k]]) * self.g[k])
            .sum();
        rel.dot(self.n)
    }

    /// Removes the pair's approaching relative normal velocity from `vel` (m/s), shared by
    /// inverse mass `w` (1/kg), and reduces the relative tangential velocity by `mu` times the
    /// normal change (removed entirely when smaller).
    #[inline]
    fn stop_approach(&self, vel: &mut [DVec3], w: &[f64], mu: f64) {
        let (ids, g, n) = (self.ids, self.g, self.n);
        let denom: f64 = (0..4).map(|k| w[ids[k]] * g[k] * g[k]).sum();
        let rel: DVec3 = (0..4).map(|k| vel[ids[k]] * g[k]).sum();
        let vn = rel.dot(n);
        if denom <= 0.0 || vn >= 0.0 {
            return;
        }
        let tangential = rel - n * vn;
        let slip = tangential.length();
        let removed = if slip <= -mu * vn {
            1.0
        } else {
            -mu * vn / slip
        };
        let change = (n * -vn - tangential * removed) / denom;
        for k in 0..4 {
            vel[ids[k]] += change * (w[ids[k]] * g[k]);
        }
    }

    /// Moves the points so that the pair's separation along `n` grows by `depth` (m), shared
    /// by inverse mass `w` (1/kg), then reduces their relative tangential motion since `prev`
    /// by friction `mu · depth`: removed when smaller (sticking), shortened by it when larger.
    #[inline]
    fn solve(&self, pos: &mut [DVec3], prev: &[DVec3], w: &[f64], depth: f64, mu: f64) {
        let (ids, g, n) = (self.ids, self.g, self.n);
        let denom: f64 = (0..4).map(|k| w[ids[k]] * g[k] * g[k]).sum();
        if denom <= 0.0 {
            return;
        }
        let lambda = depth / denom;
        for k in 0..4 {
            pos[ids[k]] += n * (w[ids[k]] * g[k] * lambda);
        }
        if mu <= 0.0 {
            return;
        }
        let rel: DVec3 = (0..4).map(|k| (pos[ids[k]] - prev[ids[k]]) * g[k]).sum();
        let tangential = rel - n * n.dot(rel);
        let slip = tangential.length();
        if slip <= 0.0 {
            return;
        }
        let removed = if slip < mu * depth {
            1.0
        } else {
            mu * depth / slip
        };
        let correction = -tangential * (removed / denom);
        for k in 0..4 {
            pos[ids[k]] += correction * (w[ids[k]] * g[k]);
        }
    }
}

/// The triangles' edges, each once, as (smaller, larger) point indices in sorted order.
pub(crate) fn unique_edges(triangles: &[[u32; 3]]) -> Vec<[u32; 2]> {
    let mut edges: Vec<[u32; 2]> = triangles
        .iter()
        .flat_map(|t| [[t[0], t[1]], [t[1], t[2]], [t[2], t[0]]])
        .map(|[a, b]| [a.min(b), a.max(b)])
        .collect();
    edges.sort_unstable();
    edges.dedup();
    edges
}
