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
//!    force-based step): each point has a window, the box (in world coordinates) of its motion
//!    over the substep at the last collection. While every point stays within [`SKIN`] of its
//!    window the candidates are complete and are kept; when one leaves, every
//!    point is paired with every triangle not holding it, and every edge with every edge
//!    sharing no point, whose boxes (the windows grown by half the thickness and the skin)
//!    overlap, kept when the distance at the substep's start is within the thickness plus how
//!    far each side may still get: from where it is to the farthest corner of its window
//!    grown by the skin (a partner of a renewal that kept its window may be out of it
//!    already). A substep so costs the pairs within reach of its own motion, not of a
//!    frame's. Each candidate has **a side**: a point above or below the triangle's plane,
//!    the direction from one edge to the other; a pair already a candidate keeps the side it
//!    had while its foot stays inside (its closest points interior).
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
//!    Inside their force evaluation the candidates also repel ([`repulsion`]): a pair closer
//!    than twice the thickness is slowed before the projection is needed.
//! 4. **Untangle** ([`untangle`]): once a frame the exact crossing test; the regions a
//!    crossing cuts off are pushed back through the cloth, the contact not enforced on them
//!    until they are free.
//!
//! No step allocates once the buffers have grown to the mesh and the candidates.

mod broad_phase;
mod candidates;
mod proximity;
mod remembered;
mod repulsion;
mod saved;
mod untangle;
mod wide;

use crate::cloth::{Cloth, ClothError, PointState};
use crate::settings::SelfContactSettings;
use crate::spring_runs_wide::Width;
use broad_phase::{BroadPhase, Kind};
use candidates::{EeList, VfList};
use glam::DVec3;
pub use proximity::{PointTriangle, point_triangle};
use proximity::{edge_edge, point_plane};
use remembered::Remembered;
pub(crate) use repulsion::RepulsionBlocks;
pub(crate) use saved::SavedContact;
use std::time::Instant;

/// A point near a triangle.
#[derive(Clone, Copy, Debug, PartialEq)]
struct VertexFace {
    point: u32,
    triangle: u32,
    /// +1 when the point is kept on the side of the triangle's normal, −1 when not.
    side: f64,
    /// Deepest wrong-side distance still taken for a pass-through, m.
    reach: f64,
}

/// Two edges near each other.
#[derive(Clone, Copy, Debug, PartialEq)]
struct EdgeEdge {
    a: u32,
    b: u32,
    /// Unit direction from edge `b`'s closest point to edge `a`'s (the side `a` stays on).
    dir: DVec3,
    /// Deepest wrong-side distance still taken for a pass-through, m.
    reach: f64,
}

/// Wall time of the contact's parts over the solver's life, s: broad phase (windows, boxes and
/// grid), narrow phase (the grid queries and distance tests that keep a candidate), response
/// (the projections).
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SelfContactTiming {
    /// Checking the windows, building or refitting the boxes and the grid, s.
    pub broad_phase_s: f64,
    /// Querying the grid for the renewed boxes and measuring the box pairs, s.
    pub narrow_phase_s: f64,
    /// Projecting the candidates (and, for the force-based integrators, the velocity filter),
    /// s.
    pub response_s: f64,
    /// Candidate point-triangle pairs now.
    pub vertex_face: usize,
    /// Candidate edge-edge pairs now.
    pub edge_edge: usize,
    /// Full collections so far (the first, a new thickness, a jump, or more than a quarter of
    /// the points out of their windows at once).
    #[serde(default)]
    pub collections: u64,
    /// Time of the full collections alone (their broad and narrow phases), s: divided by
    /// `collections`, what one costs.
    #[serde(default)]
    pub collection_s: f64,
    /// Windows checked so far (one a substep), so `collections / checks` is how often the
    /// candidates were collected in full.
    #[serde(default)]
    pub checks: u64,
    /// Point-triangle candidates summed over the checks (divide by `checks` for the mean
    /// number projected a substep).
    #[serde(default)]
    pub vertex_face_sum: u64,
    /// Edge-edge candidates summed over the checks.
    #[serde(default)]
    pub edge_edge_sum: u64,
    /// Partial renewals so far: substeps where some points left their windows and only their
    /// candidates were collected again.
    #[serde(default)]
    pub renewals: u64,
    /// Points given new windows by the partial renewals, summed.
    #[serde(default)]
    pub renewed_points: u64,
    /// Crossing triangle pairs found by the untangling's last check (module `untangle`).
    #[serde(default)]
    pub tangled_pairs: usize,
    /// The untangling's checks so far (one a frame).
    #[serde(default)]
    pub untangle_checks: u64,
    /// Time of the untangling's checks (the exact crossing test and, when crossed, the
    /// regions), s.
    #[serde(default)]
    pub untangle_s: f64,
    /// Pairs the projection moved so far (a pair counted once each substep it was within the
    /// thickness): with the repulsion force of the force-based integrators, how often it was
    /// not enough.
    #[serde(default)]
    pub projections: u64,
}

/// The contact mesh of one solver (triangles and their edges), the candidates, each point's
/// window, and the buffers of all.
#[derive(Clone, Debug, Default)]
pub(crate) struct ClothContact {
    triangles: Vec<[u32; 3]>,
    /// Every edge of the triangles once, the lower index first.
    edges: Vec<[u32; 2]>,
    broad: BroadPhase,
    /// Candidates, by field ([`candidates`]).
    vf: VfList,
    ee: EeList,
    /// The candidates given up by a collection or renewal (there), whose sides the new ones
    /// inherit, grouped by point and by lower edge (`old_vf`, `old_ee`).
    gone_vf: Vec<VertexFace>,
    gone_ee: Vec<EdgeEdge>,
    old_vf: Remembered<VertexFace>,
    old_ee: Remembered<EdgeEdge>,
    /// Each point's window, m: the box of its motion over the substep it was set in (start to
    /// end, stretched [`LOOKAHEAD`] times further along it). The candidates hold while every
    /// point stays within [`SKIN`] of its window.
    window_lo: Vec<DVec3>,
    window_hi: Vec<DVec3>,
    /// How far each point may travel from where the narrow phase measures it while it keeps
    /// its window, m: to the farthest corner of its window grown by [`SKIN`] (at most
    /// [`MAX_TRAVEL`] and `√3` skins). Scratch of the narrow phase, taken from the windows at
    /// its start (once a point, not once for each of the hundreds of box pairs it is in).
    travel: Vec<f64>,
    /// The points out of their windows at this check.
    moved: Vec<u32>,
    /// Whether the candidates and windows are of this cloth's state (false before the first
    /// collection and after a change of the settings).
    collected: bool,
    /// Thickness the candidates were collected for, m.
    collected_thickness: f64,
    /// Inverse masses, 1/kg (0 for pinned and attached points).
    inv_mass: Vec<f64>,
    /// Positions before a force-based step, m.
    before: Vec<DVec3>,
    /// The regions found crossing and pushed back through the cloth.
    untangle: untangle::Untangle,
    timing: SelfContactTiming,
    /// The vector unit of the substep's first test of the candidates ([`wide`]).
    width: Width,
}

/// How far (m, along each axis) a point may move out of its window before its candidates are
/// collected again. Two points within the thickness now had boxes (windows grown by half the
/// thickness and the skin) that overlap, so the candidates are complete: a wider skin means
/// fewer renewals and more candidates to project at every substep.
const SKIN: f64 = 0.002;

/// How far a point's window is grown into its box in the grid (m) for contact thickness `h`
/// (m): half the thickness and [`SKIN`]. The full collection and the renewal's refit must pad
/// alike, or a refitted box would not match a rebuilt one.
fn box_pad(h: f64) -> f64 {
    0.5 * h + SKIN
}

/// How many substeps ahead a point's window reaches along its motion: a point moving steadily
/// keeps its window (and its candidates) for that many substeps. (One substep gives 41 % fewer
/// candidates on the default but 60 % more departures and more full collections: no cheaper,
/// measured in session 13, docs/self-contact.md; five crossed the default skirt.)
const LOOKAHEAD: f64 = 3.0;

/// Longest stretch of a window ahead of its point, m: a fast point's window stays small.
const MAX_AHEAD: f64 = 0.006;

/// Most points (a fraction of all) renewed one by one; more out of their windows at once and
/// the candidates are collected in full, which is then cheaper.
const RENEW_FRACTION: f64 = 0.25;

/// How deep (in thicknesses, beyond its own motion along the normal in the substep) a pair
/// found through the other is put back in one substep: a pass-through of this substep goes
/// back at once, and a tangle older than the candidates comes apart over a few substeps
/// instead of being flung (unbounded, the tangled gathered waist of the default skirt blew
/// the cloth up within 0.1 s).
const WRONG_SIDE_STEP: f64 = 3.0;

/// Longest travel of a point within its window the reach allows for, m: a point moving
/// farther is flying off, and its reach stays bounded.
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
            width: Width::detect(),
            ..Self::default()
        })
    }

    /// Timings and candidate counts so far.
    pub(crate) fn timing(&self) -> SelfContactTiming {
        self.timing
    }

    /// Makes the candidates hold for positions `now` (m) that were `prev` (m) at the start of
    /// the substep, with inverse masses `w` (1/kg): the points out of their windows get new
    /// windows and only their candidates are collected again ([`ClothContact::renew`]); on the
    /// first call, for a new thickness, after a jump or when many points left at once, all are
    /// ([`ClothContact::collect`]).
    fn refresh(
        &mut self,
        prev: &[DVec3],
        now: &[DVec3],
        w: &[f64],
        settings: &SelfContactSettings,
    ) {
        self.timing.checks += 1;
        if !self.collected || self.collected_thickness != settings.thickness {
            self.collect(prev, now, w, false, settings);
        } else {
            let t0 = Instant::now();
            self.moved.clear();
            let mut jumped = false;
            for (i, ((x, lo), hi)) in now
                .iter()
                .zip(&self.window_lo)
                .zip(&self.window_hi)
                .enumerate()
            {
                let out = (*lo - *x).max(*x - *hi).max_element();
                // (a NaN position is never inside: it is renewed, its boxes left out)
                if out > SKIN || out.is_nan() {
                    self.moved.push(i as u32);
                    jumped |= out > JUMP && out.is_finite();
                }
            }
            self.timing.broad_phase_s += t0.elapsed().as_secs_f64();
            let many = self.moved.len() as f64 > RENEW_FRACTION * now.len() as f64;
            if jumped || many {
                self.collect(prev, now, w, !jumped, settings);
            } else if !self.moved.is_empty() {
                self.renew(prev, now, w, settings);
            }
        }
        self.timing.vertex_face = self.vf.len();
        self.timing.edge_edge = self.ee.len();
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
        let t0 = Instant::now();
        self.timing.projections += self.project(pos, prev, w, settings);
        self.untangle.push(pos, w, &self.triangles);
        self.timing.response_s += t0.elapsed().as_secs_f64();
    }

    /// The projection of [`ClothContact::substep`] once more, on the candidates as they are
    /// (positions `pos`, m, that were `prev`, m, at the substep's start; inverse masses `w`,
    /// 1/kg): XPBD's substep calls it after the capsules' contact, which pushes an inner layer
    /// out through the layers over it, and after the strain limit's round that follows, then
    /// the capsules' again. (On the default with `layers: 3`, the capsules' stage added 70 to
    /// 200 crossing pairs at every substep of the drape.)
    pub(crate) fn project_again(
        &mut self,
        pos: &mut [DVec3],
        prev: &[DVec3],
        w: &[f64],
        settings: &SelfContactSettings,
    ) {
        let t0 = Instant::now();
        self.timing.projections += self.project(pos, prev, w, settings);
        self.timing.response_s += t0.elapsed().as_secs_f64();
    }

    /// Point `i`'s window for its motion from `prev` to `now` (m).
    #[inline]
    fn set_window(&mut self, i: usize, prev: DVec3, now: DVec3) {
        let step = now - prev;
        let ahead = step * LOOKAHEAD;
        let len = ahead.length();
        let ahead = if len > MAX_AHEAD {
            ahead * (MAX_AHEAD / len)
        } else {
            ahead
        };
        let far = now + ahead;
        self.window_lo[i] = prev.min(now).min(far);
        self.window_hi[i] = prev.max(now).max(far);
    }

    /// Collects every candidate pair of a substep from `prev` (m) to `now` (m), with inverse
    /// masses `w` (1/kg): each point gets a new window, the grid is built over all boxes
    /// (windows grown by half the thickness and [`SKIN`]) and every point is paired with every
    /// triangle not holding it, every edge with every edge sharing no point, whose boxes
    /// overlap ([`Narrow`] keeps those within reach). With `keep_sides` a pair that was a
    /// candidate keeps the side it had.
    fn collect(
        &mut self,
        prev: &[DVec3],
        now: &[DVec3],
        inv_mass: &[f64],
        keep_sides: bool,
        settings: &SelfContactSettings,
    ) {
        let t0 = Instant::now();
        self.timing.collections += 1;
        let h = settings.thickness;
        if keep_sides {
            self.gone_vf.clear();
            self.gone_vf.extend(self.vf.iter());
            self.gone_ee.clear();
            self.gone_ee.extend(self.ee.iter());
            self.old_vf.group(now.len(), &self.gone_vf, |c| c.point);
            self.old_ee.group(self.edges.len(), &self.gone_ee, |c| c.a);
        } else {
            self.old_vf.clear();
            self.old_ee.clear();
        }
        self.window_lo.resize(now.len(), DVec3::ZERO);
        self.window_hi.resize(now.len(), DVec3::ZERO);
        for i in 0..now.len() {
            self.set_window(i, prev[i], now[i]);
        }
        self.fit_boxes(h, Reported::All);
        let t1 = Instant::now();
        self.vf.clear();
        self.ee.clear();
        self.narrow_phase(prev, inv_mass, h, Reported::All);
        self.timing.broad_phase_s += (t1 - t0).as_secs_f64();
        self.timing.narrow_phase_s += t1.elapsed().as_secs_f64();
        self.timing.collection_s += t0.elapsed().as_secs_f64();
        self.collected = true;
        self.collected_thickness = h;
    }

    /// Renews the candidates of the points [`ClothContact::refresh`] found out of their
    /// windows (`self.moved`), for a substep from `prev` (m) to `now` (m) with inverse masses
    /// `w` (1/kg): they get new windows, their boxes and those of their edges and triangles
    /// are refitted in the grid, every candidate of a renewed box is given up and the renewed
    /// boxes paired again. A pair found again keeps the side it had.
    fn renew(
        &mut self,
        prev: &[DVec3],
        now: &[DVec3],
        inv_mass: &[f64],
        settings: &SelfContactSettings,
    ) {
        let t0 = Instant::now();
        self.timing.renewals += 1;
        self.timing.renewed_points += self.moved.len() as u64;
        let h = settings.thickness;
        for k in 0..self.moved.len() {
            let i = self.moved[k] as usize;
            self.set_window(i, prev[i], now[i]);
        }
        self.fit_boxes(h, Reported::Renewed);
        let t1 = Instant::now();
        let edge_count = self.edges.len();
        let Self {
            gone_vf,
            gone_ee,
            broad,
            vf,
            ee,
            old_vf,
            old_ee,
            ..
        } = self;
        let (edge0, tri0) = (broad.edge_base(), broad.triangle_base());
        // the candidates of renewed boxes are given up, their sides kept for the look-ups
        gone_vf.clear();
        gone_ee.clear();
        vf.retain(|c| {
            let gone =
                broad.is_renewed(c.point as usize) || broad.is_renewed(tri0 + c.triangle as usize);
            if gone {
                gone_vf.push(*c);
            }
            !gone
        });
        ee.retain(|c| {
            let gone =
                broad.is_renewed(edge0 + c.a as usize) || broad.is_renewed(edge0 + c.b as usize);
            if gone {
                gone_ee.push(*c);
            }
            !gone
        });
        old_vf.group(now.len(), gone_vf, |c| c.point);
        old_ee.group(edge_count, gone_ee, |c| c.a);
        self.narrow_phase(prev, inv_mass, h, Reported::Renewed);
        self.broad.end_refit();
        self.timing.broad_phase_s += (t1 - t0).as_secs_f64();
        self.timing.narrow_phase_s += t1.elapsed().as_secs_f64();
    }

    /// Gives the grid the boxes of the windows grown by [`box_pad`] for thickness `h` (m):
    /// every box sorted again ([`Reported::All`]), or those of the points `self.moved` and of
    /// their edges and triangles refitted ([`Reported::Renewed`]).
    fn fit_boxes(&mut self, h: f64, which: Reported) {
        let (lo, hi, pad) = (&self.window_lo, &self.window_hi, box_pad(h));
        let (edges, triangles) = (&self.edges, &self.triangles);
        match which {
            Reported::All => self.broad.rebuild(lo, hi, pad, edges, triangles),
            Reported::Renewed => self.broad.refit(&self.moved, lo, hi, pad, edges, triangles),
        }
    }

    /// The narrow phase of a collection ([`Reported::All`]: every box pair of the sweeps) or
    /// of a renewal ([`Reported::Renewed`]: the pairs of the renewed boxes' queries), on
    /// positions `prev` (m) with inverse masses `inv_mass` (1/kg) and thickness `h` (m): the
    /// pairs [`Narrow`] keeps are pushed to the candidates.
    fn narrow_phase(&mut self, prev: &[DVec3], inv_mass: &[f64], h: f64, reported: Reported) {
        let Self {
            triangles,
            edges,
            broad,
            vf,
            ee,
            old_vf,
            old_ee,
            window_lo,
            window_hi,
            travel,
            ..
        } = self;
        // how far each point may get from where it is measured: to the farthest corner of
        // its window grown by the skin (a partner of a renewal that kept its window may
        // already be out of it)
        let skin = DVec3::splat(SKIN);
        travel.clear();
        travel.extend(
            window_lo
                .iter()
                .zip(window_hi.iter())
                .zip(prev)
                .map(|((lo, hi), x)| {
                    ((*x - *lo).max(*hi - *x) + skin)
                        .length()
                        .min(MAX_TRAVEL + 3f64.sqrt() * SKIN)
                }),
        );
        let narrow = Narrow {
            triangles,
            edges,
            prev,
            inv_mass,
            travel,
            old_vf,
            old_ee,
            h,
            edge0: broad.edge_base(),
            tri0: broad.triangle_base(),
        };
        // the new candidates are sorted by pair, so the projection's order does not hang on
        // the order the broad phase finds them in
        let (vf_kept, ee_kept) = (vf.len(), ee.len());
        if reported == Reported::All {
            broad.point_triangle_pairs(|p, t| narrow.vertex_face(p, t, vf));
            broad.edge_pairs(|a, b| narrow.edge_edge(a, b, ee));
        } else {
            // (a pair of two renewed boxes comes once)
            broad.renewed_pairs(|id, other| match broad.kind(id) {
                Kind::Point => narrow.vertex_face(id, other, vf),
                Kind::Triangle => narrow.vertex_face(other, id, vf),
                Kind::Edge => narrow.edge_edge(id.min(other), id.max(other), ee),
            });
        }
        vf.sort_from(vf_kept);
        ee.sort_from(ee_kept);
    }

    /// Projects every candidate once (Gauss-Seidel, in collection order) on positions `pos`
    /// (m) that were `prev` (m) at the start of the substep, with inverse masses `w` (1/kg);
    /// returns the number of pairs moved.
    pub(crate) fn project(
        &self,
        pos: &mut [DVec3],
        prev: &[DVec3],
        w: &[f64],
        settings: &SelfContactSettings,
    ) -> u64 {
        let (h, mu) = (settings.thickness, settings.friction);
        // each pair is measured after the corrections of the pairs before it (Gauss-Seidel);
        // the wide test passes over those it shows inactive
        self.sweep_may_act(pos, h, |k, pos| {
            let Some((pair, depth)) = self.active(k, pos, h) else {
                return false;
            };
            // through the other: back by its motion in this substep and a few thicknesses
            let through = WRONG_SIDE_STEP * h + pair.normal_motion(pos, prev).abs();
            let depth = if depth > h { depth.min(through) } else { depth };
            pair.solve(pos, prev, w, depth, mu);
            true
        })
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
        self.timing.projections += self.project(pos, &before, &inv_mass, settings);
        self.untangle.push(pos, &inv_mass, &self.triangles);
        self.each_may_act(pos, settings.thickness, |k| {
            if let Some((pair, _)) = self.active(k, pos, settings.thickness) {
                pair.stop_approach(vel, &inv_mass, settings.friction);
            }
        });
        self.before = before;
        self.inv_mass = inv_mass;
        // (the collection times itself as the broad and narrow phases)
        self.timing.response_s += t1.elapsed().as_secs_f64();
    }

    /// Candidate `k` (the point-triangle pairs first, then the edge-edge pairs) as a pair to
    /// solve with its depth below `h` (m), when it is now closer than `h` on its side.
    fn active(&self, k: usize, pos: &[DVec3], h: f64) -> Option<(Pair, f64)> {
        if k < self.vf.len() {
            let c = self.vf.get(k);
            let p = c.point as usize;
            let t = self.triangles[c.triangle as usize].map(|i| i as usize);
            let [ta, tb, tc] = t.map(|i| pos[i]);
            // most candidates are farther than the thickness: the height alone says so
            let height = point_plane(pos[p], ta, tb, tc)?;
            let signed = c.side * height.distance;
            if signed >= h || signed < -c.reach {
                return None;
            }
            let pt = height.foot();
            if !pt.inside(0.0) {
                return None;
            }
            let ids = [p, t[0], t[1], t[2]];
            if self.untangle.exempt(&ids) {
                return None;
            }
            let [b0, b1, b2] = pt.bary;
            let pair = Pair {
                ids,
                g: [1.0, -b0, -b1, -b2],
                n: pt.normal * c.side,
            };
            return Some((pair, h - signed));
        }
        let c = self.ee.get(k - self.vf.len());
        let (ea, eb) = (self.edges[c.a as usize], self.edges[c.b as usize]);
        let ids = [ea[0], ea[1], eb[0], eb[1]].map(|i| i as usize);
        if self.untangle.exempt(&ids) {
            return None;
        }
        let [p0, p1, q0, q1] = ids.map(|i| pos[i]);
        let (s, t) = edge_edge(p0, p1, q0, q1)?;
        let d = p0.lerp(p1, s) - q0.lerp(q1, t);
        let len = d.length();
        if s <= 0.0 || s >= 1.0 || t <= 0.0 || t >= 1.0 {
            return None;
        }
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

/// Which box pairs a narrow phase takes: all of a full collection's sweeps, or those of the
/// renewed boxes' queries.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Reported {
    All,
    Renewed,
}

/// The narrow phase of one collection or renewal: which box pairs the grid reports are kept
/// as candidates, with their sides.
struct Narrow<'a> {
    triangles: &'a [[u32; 3]],
    edges: &'a [[u32; 2]],
    /// Positions at the substep's start, m, where distances and sides are measured.
    prev: &'a [DVec3],
    /// Inverse masses, 1/kg.
    inv_mass: &'a [f64],
    /// Each point's travel within its window, m ([`ClothContact::travel`]).
    travel: &'a [f64],
    /// Candidates given up, whose sides a pair found again keeps.
    old_vf: &'a Remembered<VertexFace>,
    old_ee: &'a Remembered<EdgeEdge>,
    /// Thickness, m.
    h: f64,
    /// First box ids of the edges and the triangles.
    edge0: usize,
    tri0: usize,
}

impl Narrow<'_> {
    /// How far point `i` may travel while it keeps its window, m ([`ClothContact::travel`]).
    #[inline]
    fn travel(&self, i: u32) -> f64 {
        self.travel[i as usize]
    }

    /// The reach of a pair without its two sides' travels, m: the thickness. With them, two
    /// primitives within the thickness at some time the windows hold were within the reach of
    /// each other at the substep's start.
    #[inline]
    fn base(&self) -> f64 {
        self.h
    }

    /// Whether one of `ids` can move.
    #[inline]
    fn moving(&self, ids: &[u32]) -> bool {
        ids.iter().any(|&i| self.inv_mass[i as usize] > 0.0)
    }

    /// Keeps point `p` against the triangle of box `t_box` as a candidate when the point is
    /// not one of its corners, something of them moves, and the point is within reach of the
    /// triangle's plane and not a neighbour in it.
    #[inline]
    fn vertex_face(&self, p: usize, t_box: usize, out: &mut VfList) {
        let triangle = (t_box - self.tri0) as u32;
        let t = self.triangles[triangle as usize];
        let point = p as u32;
        if t.contains(&point) || !(self.moving(&t) || self.inv_mass[p] > 0.0) {
            return;
        }
        let prev = self.prev;
        let [ta, tb, tc] = t.map(|i| prev[i as usize]);
        let corners = t.map(|i| self.travel(i)).into_iter().fold(0.0, f64::max);
        let reach = self.base() + self.travel(point) + corners;
        // farther than the reach from the triangle's box: it cannot come within the
        // thickness while the windows hold (a few comparisons)
        let r = DVec3::splat(reach);
        let (lo, hi) = (ta.min(tb).min(tc) - r, ta.max(tb).max(tc) + r);
        if !(prev[p].cmpge(lo).all() && prev[p].cmple(hi).all()) {
            return;
        }
        let Some(height) = point_plane(prev[p], ta, tb, tc) else {
            return;
        };
        if height.distance.abs() >= reach {
            return;
        }
        let pt = height.foot();
        // A point beside the triangle and in its plane is a neighbour on the same surface (a
        // flat or gently curved sheet), not a layer: it has no side.
        let same_surface = pt.distance.abs() < 0.5 * self.h && !pt.inside(0.0);
        if pt.distance.abs() >= reach || same_surface {
            return;
        }
        let side = match self.old_vf.find(point, |c| c.triangle == triangle) {
            Some(old) if pt.inside(0.0) => old.side,
            _ if pt.distance >= 0.0 => 1.0,
            _ => -1.0,
        };
        out.push(VertexFace {
            point,
            triangle,
            side,
            reach,
        });
    }

    /// Keeps the edges of boxes `a_box < b_box` as a candidate when they share no point,
    /// something of them moves and their closest points are within reach.
    #[inline]
    fn edge_edge(&self, a_box: usize, b_box: usize, out: &mut EeList) {
        let (a, b) = ((a_box - self.edge0) as u32, (b_box - self.edge0) as u32);
        let (ea, eb) = (self.edges[a as usize], self.edges[b as usize]);
        let ends = [ea[0], ea[1], eb[0], eb[1]];
        if ea.iter().any(|p| eb.contains(p)) || !self.moving(&ends) {
            return;
        }
        let [p0, p1, q0, q1] = ends.map(|i| self.prev[i as usize]);
        let reach =
            self.base() + 2.0 * ends.map(|i| self.travel(i)).into_iter().fold(0.0, f64::max);
        // the edges' boxes farther apart than the reach: out, in a few comparisons
        let r = DVec3::splat(reach);
        if !(p0.min(p1).cmple(q0.max(q1) + r).all() && p0.max(p1).cmpge(q0.min(q1) - r).all()) {
            return;
        }
        let Some((s, t)) = edge_edge(p0, p1, q0, q1) else {
            return;
        };
        let d = p0.lerp(p1, s) - q0.lerp(q1, t);
        let len = d.length();
        if len <= 0.0 || len >= reach {
            return;
        }
        let mut dir = d / len;
        let interior = s > 0.0 && s < 1.0 && t > 0.0 && t < 1.0;
        if let Some(old) = self.old_ee.find(a, |c| c.b == b)
            && interior
        {
            // the side it was on, in today's direction
            if dir.dot(old.dir) < 0.0 {
                dir = -dir;
            }
        }
        out.push(EdgeEdge { a, b, dir, reach });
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
    /// by inverse mass `w` (1/kg), no point by more than `depth` (the pair then opens less),
    /// then reduces their relative tangential motion since `prev`
    /// by friction `mu · depth`: removed when smaller (sticking), shortened by it when larger.
    #[inline]
    fn solve(&self, pos: &mut [DVec3], prev: &[DVec3], w: &[f64], depth: f64, mu: f64) {
        let (ids, g, n) = (self.ids, self.g, self.n);
        let denom: f64 = (0..4).map(|k| w[ids[k]] * g[k] * g[k]).sum();
        if denom <= 0.0 {
            return;
        }
        // no point moves farther than the depth: a pair whose only free corners carry a small
        // weight (a point held by its target near the held edge of a triangle) would fling
        // them by the depth over that weight (the default with three layers: pairs pushed
        // through each other up to 31.7 mm in the first pass)
        let lambda = depth / denom;
        let most = (0..4).map(|k| w[ids[k]] * g[k].abs()).fold(0.0, f64::max) * lambda;
        let lambda = if most > depth {
            lambda * (depth / most)
        } else {
            lambda
        };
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::spring_runs::test_noise;
    use glam::DQuat;

    /// Two flat 10 × 10 sheets of 1 cm cells jittered across by up to 1 mm, one `gap` (m)
    /// over the other and turned by 0.4 rad about the vertical (no edge of one near parallel
    /// to the other's), as one contact: its positions and the contact of their triangles.
    fn two_sheets(gap: f64) -> (Vec<DVec3>, ClothContact) {
        let n = 10;
        let mut seed = 11u64;
        let mut pos = Vec::new();
        for (turn, z) in [(0.0, 0.0), (0.4, gap)] {
            let q = DQuat::from_rotation_z(turn);
            for j in 0..n {
                for i in 0..n {
                    let jitter = DVec3::new(test_noise(&mut seed), test_noise(&mut seed), 0.0);
                    let at = DVec3::new(i as f64 * 0.01, j as f64 * 0.01, 0.0) + jitter * 0.001;
                    pos.push(q * at + DVec3::new(0.0, 0.0, z));
                }
            }
        }
        let mut triangles = crate::grid_triangles(n, n);
        let upper: Vec<[u32; 3]> = triangles
            .iter()
            .map(|t| t.map(|i| i + (n * n) as u32))
            .collect();
        triangles.extend(upper);
        let contact = ClothContact::new(pos.len(), &triangles).unwrap();
        (pos, contact)
    }

    /// The brute force of the candidates' completeness (module doc, 1.): after every check of
    /// the windows, every point over a triangle of the other sheet and every two edges of the
    /// two sheets whose closest points are interior, within the thickness, are candidates.
    /// The sheets stay flat and more than half the thickness apart, their edges far from
    /// parallel: the narrow phase leaves out a point beside a triangle in its plane (a
    /// neighbour on its surface) and edges parallel when collected (no closest points).
    #[test]
    fn renewals_keep_every_pair_within_the_thickness() {
        let settings = SelfContactSettings::default();
        let h = settings.thickness;
        let (base, mut contact) = two_sheets(2.0 * h);
        let w = vec![1.0; base.len()];
        let half = base.len() / 2;
        let edges = contact.edges.clone();
        let mut seed = 3u64;
        let (mut drift, mut prev) = (base.clone(), base.clone());
        let mut found = 0;
        // each point drifts by up to 0.25 mm a substep across, the upper sheet sinks by
        // 0.0175 thicknesses a substep to 0.6 thicknesses over the lower, and the whole turns
        // (by 0.015 rad a substep, about 1 mm at the sheets' corners) and moves (by 0.75 mm a
        // substep: faster, with windows one substep ahead, every point left at once, and the
        // test renewed nothing)
        let axis = DVec3::new(0.3, 1.0, 0.2).normalize();
        let centre = DVec3::new(0.05, 0.05, 0.0);
        for k in 1..=80 {
            for (i, x) in drift.iter_mut().enumerate() {
                *x += DVec3::new(test_noise(&mut seed), test_noise(&mut seed), 0.0) * 0.00025;
                if i >= half {
                    x.z -= 0.0175 * h;
                }
            }
            let q = DQuat::from_axis_angle(axis, 0.015 * k as f64);
            let shift = DVec3::new(0.0006, 0.0002, -0.0004) * k as f64;
            let now: Vec<DVec3> = drift
                .iter()
                .map(|x| q * (*x - centre) + centre + shift)
                .collect();
            contact.refresh(&prev, &now, &w, &settings);
            let vf: Vec<(u32, u32)> = contact.vf.iter().map(|c| (c.point, c.triangle)).collect();
            let ee: Vec<(u32, u32)> = contact.ee.iter().map(|c| (c.a, c.b)).collect();
            for p in 0..base.len() {
                for (t, tri) in contact.triangles.iter().enumerate() {
                    if (p < half) == ((tri[0] as usize) < half) {
                        continue;
                    }
                    let [a, b, c] = tri.map(|i| now[i as usize]);
                    let Some(pt) = point_triangle(now[p], a, b, c) else {
                        continue;
                    };
                    if pt.inside(0.0) && pt.distance.abs() < h {
                        found += 1;
                        let pair = (p as u32, t as u32);
                        assert!(vf.contains(&pair), "substep {k}: {pair:?}");
                    }
                }
            }
            for (a, ea) in edges.iter().enumerate() {
                for (b, eb) in edges.iter().enumerate().skip(a + 1) {
                    if ((ea[0] as usize) < half) == ((eb[0] as usize) < half) {
                        continue;
                    }
                    let [p0, p1, q0, q1] = [ea[0], ea[1], eb[0], eb[1]].map(|i| now[i as usize]);
                    let Some((s, t)) = edge_edge(p0, p1, q0, q1) else {
                        continue;
                    };
                    let interior = s > 0.0 && s < 1.0 && t > 0.0 && t < 1.0;
                    if interior && (p0.lerp(p1, s) - q0.lerp(q1, t)).length() < h {
                        found += 1;
                        let pair = (a as u32, b as u32);
                        assert!(ee.contains(&pair), "substep {k}: {pair:?}");
                    }
                }
            }
            prev = now;
        }
        let t = contact.timing();
        assert!(t.renewals > 10, "the test renews: {t:?}");
        assert!(found > 1000, "pairs within the thickness: {found}");
    }

    /// The reach of a renewal allows for a partner that kept its window while a skin out of
    /// it: a triangle (normal along (1, 1, 1)) moves `0.99` skins along every axis out of its
    /// window, away from a point over it; the point then leaves its window towards the
    /// triangle (renewed, measured against the triangle where it is now), and at the next
    /// check both have moved within their windows' skins to within the thickness of each
    /// other. With the travels as the windows' diagonals and `2 √3` skins (as until session
    /// 13) the pair was not a candidate (this test failed).
    #[test]
    fn a_renewal_reaches_partners_a_skin_out_of_their_windows() {
        let settings = SelfContactSettings::default();
        let h = settings.thickness;
        let a = 0.1;
        let corners = [DVec3::X * a, DVec3::Y * a, DVec3::Z * a];
        let n = DVec3::ONE.normalize();
        let away = DVec3::ONE * (0.99 * SKIN);
        // the point's step at the renewal and its window ahead, as `set_window` makes them
        let step = DVec3::ONE * -0.0021;
        let ahead = step * LOOKAHEAD;
        let ahead = ahead * (MAX_AHEAD / ahead.length()).min(1.0);
        let diagonal = step.length() + ahead.length();
        // over the triangle's centre; measured at the renewal `2.5 √3` skins and its window's
        // diagonal beyond the thickness: out of the old reach (`2 √3`), within the sound one
        let measured = h + 2.5 * 3f64.sqrt() * SKIN + diagonal;
        let point = DVec3::splat(a / 3.0) + n * (measured - 0.99 * 3f64.sqrt() * SKIN);
        let start = [corners[0], corners[1], corners[2], point];
        let mut contact = ClothContact::new(4, &[[0, 1, 2]]).unwrap();
        let w = [1.0; 4];
        // 1. at rest: a full collection, every window a point; 2. the triangle a skin out
        let mut checks = vec![start, start.map(|x| x - away)];
        checks[1][3] = point;
        // 3. the point out of its window (renewed alone)
        let mut third = checks[1];
        third[3] = point + step;
        checks.push(third);
        // 4. each within the skin of its window: the triangle back the other way, the point
        // at its window's far corner and a skin beyond
        let far = point + step + ahead - away;
        checks.push([corners[0] + away, corners[1] + away, corners[2] + away, far]);
        for k in 0..checks.len() {
            let prev = checks[k.saturating_sub(1)];
            contact.refresh(&prev, &checks[k], &w, &settings);
        }
        let t = contact.timing();
        assert_eq!((t.collections, t.renewals), (1, 1), "{t:?}");
        let [ta, tb, tc, x] = checks[3];
        let pt = point_triangle(x, ta, tb, tc).unwrap();
        assert!(pt.inside(0.0) && pt.distance.abs() < h, "{pt:?}");
        assert!(contact.vf.iter().any(|c| (c.point, c.triangle) == (3, 0)));
    }

    /// A free corner of weight `b` of a triangle whose other corners are held, under a held
    /// point `depth` too close: (the points' positions, inverse masses, the pair).
    fn held_pair(b: f64) -> ([DVec3; 4], [f64; 4], Pair) {
        let pos = [DVec3::ZERO; 4];
        let w = [0.0, 0.0, 0.0, 100.0];
        let pair = Pair {
            ids: [0, 1, 2, 3],
            g: [1.0, -(1.0 - b) / 2.0, -(1.0 - b) / 2.0, -b],
            n: DVec3::Y,
        };
        (pos, w, pair)
    }

    #[test]
    fn a_pair_moves_no_point_farther_than_its_depth() {
        let depth = 0.002;
        // the free corner carries 5 % of the foot: solved in full it would go 20 depths
        let (mut pos, w, pair) = held_pair(0.05);
        let prev = pos;
        pair.solve(&mut pos, &prev, &w, depth, 0.0);
        assert!((pos[3].y + depth).abs() < 1e-15, "{}", pos[3]);
        assert_eq!(&pos[..3], &prev[..3], "held points stay");
        // a pair that needs no more than its depth of any point is solved in full
        let mut pos = [DVec3::ZERO; 4];
        let w = [100.0; 4];
        let pair = Pair {
            ids: [0, 1, 2, 3],
            g: [1.0, -0.2, -0.3, -0.5],
            n: DVec3::Y,
        };
        pair.solve(&mut pos, &prev, &w, depth, 0.0);
        let opened: f64 = (0..4).map(|k| pos[k].y * pair.g[k]).sum();
        assert!((opened - depth).abs() < 1e-15, "{opened}");
    }
}
