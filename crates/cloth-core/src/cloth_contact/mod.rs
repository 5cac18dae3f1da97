//! Cloth-cloth contact: the cloth's triangles keep a thickness apart from each other, within
//! one sheet and between the sheets of one cloth (several layers are several sheets of one
//! [`crate::Cloth`], their triangles given together), with friction.
//!
//! Geometry is kept apart from dynamics: [`broad_phase`] finds the boxes that may meet over a
//! frame, [`proximity`] measures a point against a triangle and an edge against an edge, and
//! this module collects the candidate pairs (the narrow phase) and projects them (the
//! response). The method (docs/self-contact.md says why):
//! 1. **Collect once per frame** ([`ClothContact::collect`], from [`crate::Solver::advance`]):
//!    every point against every triangle not holding it, and every edge against every edge
//!    sharing no point, whose swept boxes (position now and after the frame at the current
//!    velocity, grown by the thickness and a slack for the acceleration) overlap; kept when the
//!    distance now is within the thickness plus the pair's relative motion over the frame. Each
//!    candidate remembers **on which side** its pair is now: a point above or below the
//!    triangle's plane, the direction from one edge to the other.
//! 2. **Project at every substep** ([`ClothContact::project`]), as a zero-compliance inequality
//!    constraint (XPBD: Macklin et al. 2016, 2019): `C = side · distance − thickness ≥ 0`, the
//!    distance from the point to the triangle's plane (its foot inside the triangle), or
//!    between the two edges' closest interior points, the correction shared by inverse mass
//!    and barycentric weight (Bridson, Fedkiw & Anderson 2002, §7.1's weighting), then
//!    position-level Coulomb friction on the pair's relative tangential motion over the
//!    substep (Macklin et al. 2014, §6.1). The remembered side is what stops a pass-through:
//!    a point that crossed the plane within the frame is still pushed back to where it came
//!    from.
//! 3. The force-based integrators take the same projection of the positions after each of
//!    their steps, then a velocity filter: every pair still within the thickness loses its
//!    approaching normal velocity (an inelastic impulse, shared as the projection is) and part
//!    of its tangential velocity by Coulomb friction (Bridson et al. 2002, §7.1-7.2).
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

/// A point near a triangle at the frame start.
#[derive(Clone, Copy, Debug, PartialEq)]
struct VertexFace {
    point: u32,
    triangle: u32,
    /// +1 when the point was on the side of the triangle's normal, −1 when not.
    side: f64,
    /// Deepest wrong-side distance still taken for a pass-through this frame, m.
    reach: f64,
}

/// Two edges near each other at the frame start.
#[derive(Clone, Copy, Debug, PartialEq)]
struct EdgeEdge {
    a: u32,
    b: u32,
    /// Unit direction from edge `b`'s closest point to edge `a`'s at the frame start.
    dir: DVec3,
    /// Deepest wrong-side distance still taken for a pass-through this frame, m.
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
    /// Candidate point-triangle pairs of the last frame.
    pub vertex_face: usize,
    /// Candidate edge-edge pairs of the last frame.
    pub edge_edge: usize,
}

/// The contact mesh of one solver (triangles and their edges), the candidates of the current
/// frame and the buffers of both.
#[derive(Clone, Debug, Default)]
pub(crate) struct ClothContact {
    triangles: Vec<[u32; 3]>,
    /// Every edge of the triangles once, the lower index first.
    edges: Vec<[u32; 2]>,
    broad: BroadPhase,
    /// Box pairs of the broad phase (indices of [`BroadPhase`]).
    pairs: Vec<[u32; 2]>,
    vf: Vec<VertexFace>,
    ee: Vec<EdgeEdge>,
    /// Inverse masses, 1/kg (0 for pinned and attached points).
    inv_mass: Vec<f64>,
    /// Positions before a force-based step, m.
    before: Vec<DVec3>,
    timing: SelfContactTiming,
}

/// Acceleration the collection allows for beyond the velocity (about 1.5 g), m/s².
const SLACK_ACCELERATION: f64 = 15.0;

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
        let mut edges: Vec<[u32; 2]> = triangles
            .iter()
            .flat_map(|t| [[t[0], t[1]], [t[1], t[2]], [t[2], t[0]]])
            .map(|[a, b]| [a.min(b), a.max(b)])
            .collect();
        edges.sort_unstable();
        edges.dedup();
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

    /// Collects the candidate pairs for a frame of `span` seconds from the cloth's state now.
    pub(crate) fn collect(&mut self, cloth: &Cloth, span: f64, settings: &SelfContactSettings) {
        let t0 = Instant::now();
        for ((w, state), m) in self.inv_mass.iter_mut().zip(&cloth.state).zip(&cloth.mass) {
            *w = if *state == PointState::Free {
                1.0 / m
            } else {
                0.0
            };
        }
        let (pos, vel) = (&cloth.pos, &cloth.vel);
        let h = settings.thickness;
        let slack = 0.5 * SLACK_ACCELERATION * span * span;
        let Self {
            triangles,
            edges,
            broad,
            pairs,
            vf,
            ee,
            inv_mass,
            timing,
            ..
        } = self;
        broad.build(pos, vel, span, 0.5 * (h + slack), edges, triangles);
        pairs.clear();
        broad.for_each_pair(|a, b| pairs.push([a as u32, b as u32]));
        let t1 = Instant::now();

        vf.clear();
        ee.clear();
        let (edge0, tri0) = (broad.edge_base(), broad.triangle_base());
        let travel = |i: u32| vel[i as usize].length() * span;
        let moving = |ids: &[u32]| ids.iter().any(|&i| inv_mass[i as usize] > 0.0);
        for &[a, b] in pairs.iter() {
            let (a, b) = (a as usize, b as usize);
            if broad.kind(a) == Kind::Point {
                let p = a as u32;
                let t = triangles[b - tri0];
                if t.contains(&p) || !(moving(&t) || inv_mass[a] > 0.0) {
                    continue;
                }
                let [ta, tb, tc] = t.map(|i| pos[i as usize]);
                let Some(pt) = point_triangle(pos[a], ta, tb, tc) else {
                    continue;
                };
                let reach = h + slack + travel(p) + t.map(travel).into_iter().fold(0.0, f64::max);
                // A point beside the triangle and in its plane is a neighbour on the same
                // surface (a flat or gently curved sheet), not a layer: it has no side.
                let same_surface = pt.distance.abs() < 0.5 * h && !pt.inside(0.0);
                if pt.distance.abs() < reach && !same_surface {
                    vf.push(VertexFace {
                        point: p,
                        triangle: (b - tri0) as u32,
                        side: if pt.distance >= 0.0 { 1.0 } else { -1.0 },
                        reach,
                    });
                }
            } else {
                let (ea, eb) = (edges[a - edge0], edges[b - edge0]);
                let ends = [ea[0], ea[1], eb[0], eb[1]];
                if ea.iter().any(|p| eb.contains(p)) || !moving(&ends) {
                    continue;
                }
                let [p0, p1, q0, q1] = ends.map(|i| pos[i as usize]);
                let Some((s, t)) = edge_edge(p0, p1, q0, q1) else {
                    continue;
                };
                let d = p0.lerp(p1, s) - q0.lerp(q1, t);
                let len = d.length();
                let reach = h + slack + 2.0 * ends.map(travel).into_iter().fold(0.0, f64::max);
                if len > 0.0 && len < reach {
                    ee.push(EdgeEdge {
                        a: (a - edge0) as u32,
                        b: (b - edge0) as u32,
                        dir: d / len,
                        reach,
                    });
                }
            }
        }
        timing.broad_phase_s += (t1 - t0).as_secs_f64();
        timing.narrow_phase_s += t1.elapsed().as_secs_f64();
        timing.vertex_face = vf.len();
        timing.edge_edge = ee.len();
    }

    /// Projects every candidate once (Gauss-Seidel, in collection order) on positions `pos`
    /// (m) that were `prev` (m) at the start of the substep of `dt` seconds, with inverse masses
    /// `w` (1/kg): the response of one XPBD substep.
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
                pair.solve(pos, prev, w, depth, mu);
            }
        }
    }

    /// Keeps a note of the positions before a force-based integrator's step.
    pub(crate) fn before_step(&mut self, cloth: &Cloth) {
        self.before.clear();
        self.before.extend_from_slice(&cloth.pos);
    }

    /// The response after a force-based integrator's step: the projection of
    /// [`ClothContact::project`] over the step (positions only), then the velocity filter:
    /// every pair within the thickness loses its approaching normal velocity (an inelastic
    /// impulse shared as the projection is) and its tangential velocity is reduced by `μ`
    /// times that change (Bridson, Fedkiw & Anderson 2002, §7.1-7.2).
    pub(crate) fn after_step(&mut self, cloth: &mut Cloth, settings: &SelfContactSettings) {
        let t0 = Instant::now();
        let Cloth { pos, vel, .. } = cloth;
        self.project(pos, &self.before, &self.inv_mass, settings);
        for k in 0..self.vf.len() + self.ee.len() {
            if let Some((pair, _)) = self.active(k, pos, settings.thickness) {
                pair.stop_approach(vel, &self.inv_mass, settings.friction);
            }
        }
        self.timing.response_s += t0.elapsed().as_secs_f64();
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
