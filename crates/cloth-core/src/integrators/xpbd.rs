//! Extended position-based dynamics with small steps (Macklin, Müller & Chentanez 2016; Macklin
//! et al. 2019, "Small Steps in Physics Simulation"): many substeps, one constraint iteration
//! each ([`crate::XpbdSettings::iterations`], default 1).
//!
//! A solver step of `Δt` ([`crate::SimSettings::dt`]) is split into
//! `n = ceil(Δt / max_substep)` substeps of `h = Δt / n` ([`crate::XpbdSettings::max_substep`],
//! default 1/600 s), as the small-steps paper splits a frame: with `Δt` = 1/60 s one step is 10
//! substeps. For `Δt <= max_substep` one step is one substep, the raw method.
//!
//! ## One substep of `h = Δt`
//! 1. **Predict.** Pinned points stay, attached points go to their target at the end of the
//!    substep. A free point's velocity first decays by the air damping `−ρ v` exactly,
//!    `v *= exp(−h ρ / m)` (stable for any ρ and h), then gets `v += h (g + f_wind / m)` (wind at
//!    the substep start; in this order a point at rest feels the full gravity, so static
//!    equilibria are exact), and `x* = x + h v`; the start position is kept as `x_prev`.
//! 2. **Springs** (Gauss-Seidel: with one iteration the column, shear and column-bending runs
//!    first, eight independent springs side by side ([`BlockSweep`]), then the others ordered by
//!    colour so that consecutive ones share no point, see [`colour_order`]; with more
//!    iterations all in colour order). Each spring is the distance
//!    constraint `C = |x_a − x_b| − L` with compliance `α = 1/k` (m/N), so that the same fabric
//!    constants mean the same stiffness as for the force-based integrators, at any Δt or
//!    iteration count; `α̃ = α / h²`. The XPBD update with damping (Macklin 2016, eq. 26) is
//!    `Δλ = (−C − α̃ λ − γ ∇C·(x − x_prev)) / ((1 + γ)(w_a + w_b) + α̃)`, `Δx_a = w_a ∇C_a Δλ`,
//!    `Δx_b = w_b ∇C_b Δλ`, with `w = 1/m` (0 for pinned and attached points). The spring's
//!    dashpot `c` (N s/m) enters as the constraint damping `β = c`, `γ = α̃ h² β / h = c/(k h)`:
//!    in the small-step limit it is the force `c (u·Δv) u` of the other integrators. Multiplied
//!    through by `k h²` (no division by k, so a pure dashpot `k = 0` works too):
//!    `Δλ' = (−k h² C − λ' − c h ∇C·(x − x_prev)) / ((k h² + c h)(w_a + w_b) + 1)`.
//!    With one iteration `λ = 0` and nothing is stored per spring.
//!    Then the length limits the settings ask for: **tethers** ([`crate::XpbdSettings::tethers`],
//!    module `tethers`: each free point within its rest distance along the fabric of its
//!    nearest held point) and the **strain limit** ([`crate::XpbdSettings::strain_limit`],
//!    module `strain_limit`: no structural spring longer than `(1 + limit) L`, its stretched
//!    runs down each column solved at once with [`crate::XpbdSettings::strain_limit_chains`],
//!    then [`crate::XpbdSettings::strain_limit_passes`] Gauss-Seidel pairs). With more than
//!    one iteration the multiplier updates are scaled by
//!    [`crate::XpbdSettings::over_relaxation`].
//! 3. **Capsule contact**, an inequality constraint `C = |x − axis point| − (r + margin) ≥ 0` of
//!    zero compliance against the capsules at the end of the substep: a point inside is moved
//!    along the outward normal onto the surface (plus a 1 nm skin, so that the exact test of
//!    eq. 11-13 sees it outside). A point moved out of one capsule into an overlapping one is
//!    projected again (up to [`CONTACT_PASSES`] passes), so **no free point ends a substep
//!    inside a capsule**. The penalty constants of [`crate::ContactSettings`] do not apply
//!    (the contact is hard); its margin and friction do. With
//!    [`crate::XpbdSettings::strain_limit_contact`] the strain limit and this contact are
//!    projected once more: a point pushed out of a capsule stretches its springs, and the
//!    second round shortens them and again leaves no point inside (that second capsule
//!    projection without friction, which would undo the round's shortening of springs pressed
//!    on a capsule: [`contact_friction`]); that projection re-stretches the springs at the
//!    points it pushes, so a touch-up follows it: the springs far over the limit at those
//!    points shortened, and those points and the ones it moved tested against the capsules
//!    again ([`touch_up`]). With cloth-cloth contact on
//!    (`cloth_contact::ClothContact`) it is projected after the length limits and again
//!    after the capsule contact (before and after the strain limit's round there), then the
//!    capsules once more: the capsules push an inner layer outward, through the layer over it, unless the
//!    contact follows them (docs/self-contact.md, "session 10" and "session 12"). Off, nothing
//!    of it runs.
//! 4. **Friction**, position-level static/dynamic Coulomb friction (Macklin et al. 2014,
//!    "Unified particle physics", §6.1) with `μ_s = μ_k = μ` ([`crate::ContactSettings::friction`]):
//!    with `d` the depth just corrected and `Δx_t` the tangential part of the point's
//!    displacement relative to the capsule surface over the substep, the point keeps
//!    `Δx_t` removed entirely when `|Δx_t| < μ d` (sticking), else reduced by `μ d`; in the
//!    substep's first capsule projection only.
//! 5. **Velocity** `v = (x − x_prev) / h`; attached points take their target's velocity.
//!
//! ## Cost, stability, damping
//! Per substep: one pass over the points (predict, which also drives the held points and takes
//! the velocities of the substep before), one over the springs (one square
//! root and one division each), and the contact pass (a box test of the cloth against each
//! capsule, then of each block of 32 points against each capsule left, a box test per point of
//! the blocks that overlap it and the exact test only inside the box; outside `xpbd_team`'s
//! step a point whose kept clearance to each group of capsules, less that group's travel since,
//! exceeds its own move is not tested at all, both measured in a frame that moves with the held
//! points, [`Clearances`]). No force evaluation, no linear solve.
//!
//! Stability: positions are projected, never integrated from stiff forces, so no stiffness or
//! step size makes it blow up (the constraint solve is a Gauss-Seidel sweep on a well-posed
//! problem; at large steps a stiff spring simply behaves stiffer than `k` rather than
//! exploding). Accuracy is first order in `h`; the fabric becomes softer than `k` when one
//! iteration per substep cannot converge a stiff chain (`k h² / m` large), which is why the small
//! steps are the quality setting. Damping: `−ρ v` exactly, the dashpots through `γ` above, and
//! contact is inelastic (the normal velocity relative to the surface is removed).
//!
//! No allocation in a step: the buffers are in [`XpbdState`].

use super::xpbd_team;
use super::xpbd_tiles::TiledSweep;
use crate::capsule::Capsule;
use crate::capsule_clearance::{
    ClearanceRange, Clearances, GROUPS, PerGroup, Travel, surface_move,
};
use crate::cloth::{Cloth, PointState, Spring};
use crate::cloth_contact::ClothContact;
use crate::forces::{SpringSet, wind_force};
use crate::parallel::Pool;
use crate::settings::{SimSettings, XpbdSettings};
use crate::spring_runs::{BLOCK, RunLayout, SpringPass, maximal_runs};
use crate::step::StepContext;
use crate::strain_limit::StrainLimit;
use crate::tethers::Tethers;
use glam::DVec3;
use rayon::prelude::*;

/// Most contact projection passes per substep (for points pushed from one capsule into an
/// overlapping one).
const CONTACT_PASSES: usize = 3;

/// Fewest points for which predict and the velocity update (a few operations a point) run on
/// the pool's threads; below, on the calling thread (the same bits either way).
const LIGHT_LOOP_MIN_POINTS: usize = 16_384;

/// Distance outside the surface a projected point is put at, m (1 nm).
const SKIN: f64 = 1e-9;

/// Scratch of the XPBD solver, sized for one cloth.
#[derive(Clone, Debug, Default)]
pub(crate) struct XpbdState {
    /// Positions at the start of the substep, m.
    pub(super) prev: Vec<DVec3>,
    /// Inverse masses, 1/kg (0 for pinned and attached points).
    pub(super) inv_mass: Vec<f64>,
    /// Accumulated Lagrange multipliers `λ k h²` per spring (used with more than one iteration).
    lambda: Vec<f64>,
    /// How often the first contact pass pushed each point out (the later passes re-test it as
    /// often).
    pub(super) touches: Vec<u16>,
    /// The capsules of the current contact pass (kept to reuse the allocation).
    pub(super) capsules: Box<ContactCapsules>,
    /// What the contact passes know of each point's distance to the capsules, so that a point
    /// surely outside every capsule is not tested ([`Clearances`]).
    pub(super) clearance: Box<Clearances>,
    /// The solver's springs reordered by colour ([`colour_order`]) for the Gauss-Seidel sweep
    /// with accumulated multipliers (more than one iteration).
    springs: Vec<Spring>,
    /// The same springs laid out for the one-iteration sweep ([`BlockSweep`]), tile by tile
    /// ([`TiledSweep`]: tiles side by side on the solver's threads).
    pub(super) sweep: TiledSweep,
    /// Per-point air-damping factors `exp(−h ρ / m)` for the (h, ρ) in `damp_key`.
    pub(super) damp: Vec<f64>,
    /// The substep (s) and ρ (N s/m) `damp` was computed for.
    damp_key: (f64, f64),
    /// Long-range attachments and strain limit, when the settings ask for them.
    pub(super) limits: LengthLimits,
}

/// The length limits XPBD applies after the springs ([`crate::XpbdSettings::tethers`],
/// [`crate::XpbdSettings::strain_limit`]), built from the cloth on the first substep that asks
/// for them (the tethers again when the number of held points changes), dropped by a respring.
#[derive(Clone, Debug, Default)]
pub(super) struct LengthLimits {
    tethers: Option<Tethers>,
    strain: Option<StrainLimit>,
}

impl LengthLimits {
    /// Builds what `settings` asks for and `cloth` does not have yet.
    pub(super) fn prepare(&mut self, settings: &XpbdSettings, cloth: &Cloth) {
        if !settings.tethers && settings.strain_limit.is_none() {
            return;
        }
        let held = cloth
            .states()
            .iter()
            .filter(|s| **s != PointState::Free)
            .count();
        if settings.tethers && !self.tethers.as_ref().is_some_and(|t| t.built_for(held)) {
            self.tethers = Some(Tethers::new(cloth));
        }
        if settings.strain_limit.is_some()
            && !self
                .strain
                .as_ref()
                .is_some_and(|s| s.built_for(held, cloth.states()))
        {
            self.strain = Some(StrainLimit::new(cloth));
        }
    }

    /// Projects the tethers, then the strain limit, each only when `settings` asks for it.
    pub(super) fn project(&mut self, settings: &XpbdSettings, w: &[f64], pos: &mut [DVec3]) {
        if let (true, Some(t)) = (settings.tethers, &self.tethers) {
            t.project(w, pos);
        }
        self.project_strain(settings, w, pos);
    }

    /// Projects the strain limit (when `settings` asks for it).
    fn project_strain(&mut self, settings: &XpbdSettings, w: &[f64], pos: &mut [DVec3]) {
        self.project_strain_pairs(settings, settings.strain_limit_passes, w, pos);
    }

    /// Projects the strain limit's round after the capsule contact (when `settings` asks for
    /// the limit), with [`crate::XpbdSettings::strain_limit_contact_passes`] pairs.
    pub(super) fn project_strain_after_contact(
        &mut self,
        settings: &XpbdSettings,
        w: &[f64],
        pos: &mut [DVec3],
    ) {
        let passes = settings
            .strain_limit_contact_passes
            .unwrap_or(settings.strain_limit_passes);
        self.project_strain_pairs(settings, passes, w, pos);
    }

    /// The strain limit's touch-up after the last capsule projection
    /// ([`StrainLimit::touch_up`]; when `settings` asks for the limit).
    pub(super) fn touch_up(
        &mut self,
        settings: &XpbdSettings,
        w: &[f64],
        pos: &mut [DVec3],
        moved: &mut [u16],
    ) {
        if let (Some(limit), Some(sl)) = (settings.strain_limit, &mut self.strain) {
            sl.touch_up(limit, w, pos, moved);
        }
    }

    /// The strain limit with up to `passes` pairs of Gauss-Seidel passes.
    fn project_strain_pairs(
        &mut self,
        settings: &XpbdSettings,
        passes: u32,
        w: &[f64],
        pos: &mut [DVec3],
    ) {
        if let (Some(limit), Some(sl)) = (settings.strain_limit, &mut self.strain) {
            sl.project(limit, passes, settings.strain_limit_chains, w, pos);
        }
    }
}

impl XpbdState {
    /// Scratch for a cloth of `points` points and the solver's active `springs`.
    pub(crate) fn new(points: usize, springs: &SpringSet) -> Self {
        Self {
            prev: vec![DVec3::ZERO; points],
            inv_mass: vec![0.0; points],
            lambda: vec![0.0; springs.springs.len()],
            touches: vec![0; points],
            capsules: Box::default(),
            clearance: Box::new(Clearances::new(points)),
            springs: colour_order(&springs.springs, points),
            sweep: TiledSweep::new(springs, points),
            damp: vec![1.0; points],
            damp_key: (f64::NAN, f64::NAN),
            limits: LengthLimits::default(),
        }
    }

    /// New spring constants and masses on the same points: the spring orders and multipliers
    /// are rebuilt for `springs`, and the air-damping factors (they depend on the masses) are
    /// recomputed at the next substep. The point buffers are kept.
    pub(crate) fn respring(&mut self, springs: &SpringSet) {
        let points = self.prev.len();
        self.lambda = vec![0.0; springs.springs.len()];
        self.springs = colour_order(&springs.springs, points);
        self.sweep = TiledSweep::new(springs, points);
        self.damp_key = (f64::NAN, f64::NAN);
        self.limits = LengthLimits::default();
    }

    /// One solver step of `ctx.settings.dt`: `n` XPBD substeps of `dt / n`, `n` from
    /// [`crate::XpbdSettings::substeps`].
    pub(crate) fn step(
        &mut self,
        ctx: &StepContext,
        cloth: &mut Cloth,
        mut contact: Option<&mut ClothContact>,
    ) {
        let settings = ctx.settings;
        let n = settings.xpbd.substeps(settings.dt);
        let h = settings.dt / n as f64;
        if let Some(pool) = ctx.pool
            && settings.xpbd.iterations <= 1
            && self.sweep.tile_count() > 1
        {
            // the substeps on every thread at once, each its own tiles (module `xpbd_team`)
            self.limits.prepare(&settings.xpbd, cloth);
            return xpbd_team::step(self, ctx, cloth, contact, pool, n, h);
        }
        // one tile (a cloth under 2,048 points): the sweep is serial and the pool's loops are
        // too short to pay for their hand-offs (`bench scaling`: 0.8-0.96x of one thread at
        // 1k-2k points on 2), so the whole step runs on the calling thread (the same bits)
        let serial = StepContext { pool: None, ..*ctx };
        let ctx = if self.sweep.tile_count() > 1 {
            ctx
        } else {
            &serial
        };
        let mut substeps = || {
            for k in 0..n {
                let off = k as f64 * h;
                // the velocities of the substep before are taken in this one's predict
                self.substep(&ctx.later(off), cloth, h, contact.as_deref_mut(), k > 0);
            }
            self.finish_velocities(ctx, cloth, h);
        };
        match ctx.pool {
            // the whole step on the pool: its parallel loops start from a worker (no hand-off
            // to the pool and back for each loop; the serial parts run on that worker)
            Some(pool) => pool.install(substeps),
            None => substeps(),
        }
    }

    /// One XPBD substep of `h` seconds starting at `ctx.time`, with the cloth-cloth `contact`
    /// projected after the springs and again after the capsules (then the capsules again).
    /// With `pending` the velocities of the substep before are still to be taken (in this
    /// one's predict); this substep leaves its own to the next one or to
    /// [`XpbdState::finish_velocities`].
    fn substep(
        &mut self,
        ctx: &StepContext,
        cloth: &mut Cloth,
        h: f64,
        mut contact: Option<&mut ClothContact>,
        pending: bool,
    ) {
        let (settings, tau) = (ctx.settings, ctx.tau);
        // predict and velocity do a few operations a point: on a smaller cloth waking a second
        // thread for them costs more than it saves
        let light_pool = ctx.pool.filter(|_| cloth.len() >= LIGHT_LOOP_MIN_POINTS);
        // kinematic driving at the substep's start and end, in predict's pass over the points
        let driven = Driven {
            tau,
            inv_h: pending.then(|| 1.0 / h),
        };
        predict(self, settings, cloth, (ctx.time, h), driven, light_pool);

        let iterations = settings.xpbd.iterations.max(1);
        if iterations > 1 {
            self.lambda.fill(0.0);
        }
        self.limits.prepare(&settings.xpbd, cloth);
        for _ in 0..iterations {
            if iterations == 1 {
                self.sweep
                    .project_once(ctx.pool, &self.inv_mass, &self.prev, &mut cloth.pos, h);
            } else {
                project_springs(
                    &self.springs,
                    &self.inv_mass,
                    &self.prev,
                    &mut self.lambda,
                    &mut cloth.pos,
                    h,
                    settings.xpbd.over_relaxation,
                );
            }
            self.limits
                .project(&settings.xpbd, &self.inv_mass, &mut cloth.pos);
            if let Some(contact) = contact.as_deref_mut() {
                contact.substep(
                    &mut cloth.pos,
                    &self.prev,
                    &self.inv_mass,
                    &settings.self_contact,
                );
            }
            let first = (tau + h, h, contact_friction(settings, false));
            project_contacts(self, settings, ctx.capsules, first, cloth, ctx.pool);
            let strain_again = super::xpbd_team::strain_again(settings);
            if strain_again || contact.is_some() {
                // what the capsules pushed through the cloth taken back, what they and the
                // contact stretched limited again, what that round pulled through taken back
                // too (projected only before the round, the round's motion went through a
                // layer at 7 substeps a frame; only after it, the contact's moves stretched
                // one layer's max to 2.95 %), and the capsules once more
                let (prev, w) = (&self.prev, &self.inv_mass);
                let mut contact_again = |pos: &mut [DVec3]| {
                    if let Some(contact) = contact.as_deref_mut() {
                        contact.project_again(pos, prev, w, &settings.self_contact);
                    }
                };
                if strain_again {
                    contact_again(&mut cloth.pos);
                    self.limits
                        .project_strain_after_contact(&settings.xpbd, w, &mut cloth.pos);
                }
                contact_again(&mut cloth.pos);
                let again = (tau + h, h, contact_friction(settings, true));
                project_contacts(self, settings, ctx.capsules, again, cloth, ctx.pool);
                if strain_again && !ctx.capsules.is_empty() {
                    let caps = self.capsules.pass();
                    let given = (&cloth.state[..], &self.prev[..]);
                    let limits = &mut self.limits;
                    let (w, touches) = (&self.inv_mass[..], &mut self.touches[..]);
                    touch_up(
                        limits,
                        &settings.xpbd,
                        caps,
                        h,
                        w,
                        given,
                        touches,
                        &mut cloth.pos,
                    );
                }
            }
        }
    }

    /// Step 5 of the last substep of a step: the velocities of the free points.
    fn finish_velocities(&self, ctx: &StepContext, cloth: &mut Cloth, h: f64) {
        let light_pool = ctx.pool.filter(|_| cloth.len() >= LIGHT_LOOP_MIN_POINTS);
        let inv_h = 1.0 / h;
        let Cloth {
            pos, vel, state, ..
        } = cloth;
        let velocity = |first: usize, vel: &mut [DVec3]| {
            let r = first..first + vel.len();
            velocities(
                vel,
                &pos[r.clone()],
                &self.prev[r.clone()],
                &state[r],
                inv_h,
            );
        };
        match light_pool {
            Some(pool) => pool.install(|| {
                let c = pool.chunk(vel.len(), 512);
                vel.par_chunks_mut(c)
                    .enumerate()
                    .for_each(|(k, v)| velocity(k * c, v));
            }),
            None => velocity(0, vel),
        }
    }
}

/// Step 5 on a range of points: the velocities `vel` of the free ones from their positions
/// `pos` and substep start positions `prev` (`inv_h` = 1/h, 1/s).
#[inline]
pub(super) fn velocities(
    vel: &mut [DVec3],
    pos: &[DVec3],
    prev: &[DVec3],
    state: &[PointState],
    inv_h: f64,
) {
    for i in 0..vel.len() {
        if state[i] == PointState::Free {
            vel[i] = (pos[i] - prev[i]) * inv_h;
        }
    }
}

/// The springs of `set` ordered by colour: a greedy edge colouring gives every spring the
/// lowest colour not yet used at either end, and the springs are then sorted (stably) by
/// colour. Within a colour no two springs share a point, so the Gauss-Seidel sweep has no
/// dependency from one spring to the next and the processor overlaps their square roots and
/// divisions (in grid order each spring waits for the previous one's write to a shared point).
/// The sweep is still Gauss-Seidel, in another order.
fn colour_order(springs: &[Spring], points: usize) -> Vec<Spring> {
    let mut used = vec![0u64; points];
    let mut keyed: Vec<(u32, Spring)> = Vec::with_capacity(springs.len());
    for s in springs {
        let (a, b) = (s.a as usize, s.b as usize);
        let free = !(used[a] | used[b]);
        // beyond 63 colours (a point with more than 63 springs) the rest share the last one
        let c = free.trailing_zeros().min(63);
        used[a] |= 1 << c;
        used[b] |= 1 << c;
        keyed.push((c, *s));
    }
    keyed.sort_by_key(|(c, _)| *c);
    keyed.into_iter().map(|(_, s)| s).collect()
}

/// The springs laid out for the one-iteration Gauss-Seidel sweep: runs of consecutive index
/// pairs `(first + j, first + offset + j)` ([`crate::spring_runs`]) whose offset is at least
/// [`BLOCK`] are swept [`BLOCK`] springs at a time — such a block has no point twice, so
/// projecting its springs side by side (vector loads, square roots and divisions) is exactly
/// the sequential Gauss-Seidel sweep in run order — and the other springs (along a row, seams,
/// hand-added ones) follow one at a time in colour order ([`colour_order`]). On a grid or tube
/// the column, shear and column-bending families are runs: two thirds of the springs.
///
/// Runs with a short offset `o` of 1, 2 or 4 (along a row, row bending) share points from one
/// spring to the next, but their springs fall into *chunks* of `o` consecutive springs, and the
/// even chunks share no point with each other, nor the odd ones: a run is swept as its even
/// chunks, then its odd chunks, [`BLOCK`] springs at a time from `2 BLOCK` consecutive points
/// ([`project_short_block`]). That too is exactly a sequential Gauss-Seidel sweep, in that order.
#[derive(Clone, Debug, Default)]
pub(super) struct BlockSweep {
    /// The runs swept in blocks, and the constants of the short-offset blocks after theirs.
    layout: RunLayout,
    /// `(first point, offset, start of constants)` of each block of a short-offset run; the
    /// block's springs, in [`short_pairs`] order, have their constants at `start..start + BLOCK`
    /// of `layout`.
    short_blocks: Vec<[u32; 3]>,
    /// The springs in no run, in colour order.
    single: Vec<Spring>,
}

/// The springs of a short-offset block as `(a, b)` offsets from its first point: `BLOCK`
/// springs from the even chunks of `O` springs each, within `2 BLOCK` points.
pub(super) const fn short_pairs<const O: usize>() -> [(usize, usize); BLOCK] {
    let mut out = [(0, 0); BLOCK];
    let mut e = 0;
    while e < BLOCK {
        let a = 2 * O * (e / O) + e % O;
        out[e] = (a, a + O);
        e += 1;
    }
    out
}

impl BlockSweep {
    #[cfg(test)]
    fn new(set: &SpringSet, points: usize) -> Self {
        Self::from_classes(set.classes(), points)
    }

    /// The sweep of the springs of `classes` (undamped, damped; each sorted as in
    /// [`SpringSet`]) over `points` points.
    pub(super) fn from_classes(classes: [&[Spring]; 2], points: usize) -> Self {
        let mut out = BlockSweep {
            layout: RunLayout::new(true),
            ..BlockSweep::default()
        };
        let mut single = Vec::new();
        for class in classes {
            for (i, len) in maximal_runs(class) {
                let group = &class[i..i + len];
                let offset = group[0].b - group[0].a;
                if len >= BLOCK && offset as usize >= BLOCK {
                    out.layout.push_run(group);
                } else if len >= 2 * BLOCK && matches!(offset, 1 | 2 | 4) {
                    out.add_short_run(group, &mut single);
                } else {
                    single.extend_from_slice(group);
                }
            }
        }
        out.single = colour_order(&single, points);
        out
    }

    /// Lays out a run of a short offset (1, 2 or 4) as blocks of its even chunks, then of its
    /// odd chunks; the springs that fill no block go to `single`.
    fn add_short_run(&mut self, run: &[Spring], single: &mut Vec<Spring>) {
        let o = (run[0].b - run[0].a) as usize;
        let pairs = match o {
            1 => short_pairs::<1>(),
            2 => short_pairs::<2>(),
            _ => short_pairs::<4>(),
        };
        for parity in [0, o] {
            // blocks start at spring `parity + 2 BLOCK t` of the run
            let mut t0 = parity;
            while t0 + 2 * BLOCK <= run.len() {
                let cstart = self
                    .layout
                    .push_constants(pairs.iter().map(|&(pa, _)| &run[t0 + pa]));
                self.short_blocks.push([run[t0].a, o as u32, cstart]);
                t0 += 2 * BLOCK;
            }
            // the rest of this parity's chunks, one at a time
            for (j, s) in run.iter().enumerate().skip(t0) {
                if (j / o) % 2 == parity / o {
                    single.push(*s);
                }
            }
        }
    }

    /// Springs swept in blocks.
    #[cfg(test)]
    fn in_blocks(&self) -> usize {
        self.layout.len()
    }

    /// Springs swept.
    pub(super) fn springs(&self) -> usize {
        self.layout.len() + self.single.len()
    }

    /// Step 2 with one iteration (`λ = 0`, nothing stored per spring): the runs block by block,
    /// then the single springs (inlined into the wide twins of `xpbd_sweep_wide`).
    #[inline(always)]
    pub(super) fn project_once(&self, w: &[f64], prev: &[DVec3], pos: &mut [DVec3], h: f64) {
        self.project_once_on::<BASELINE>(w, prev, pos, h);
    }

    /// [`BlockSweep::project_once`] with the blocks of the vector unit `W`: those of
    /// `ProjectOnce<W>`'s [`SpringPass`] and [`ShortBlocks`] (the compiled
    /// [`project_block`] and [`project_short_block`] for [`BASELINE`], `xpbd_sweep_wide`'s
    /// own for AVX2); the same bits.
    #[inline(always)]
    pub(super) fn project_once_on<const W: u8>(
        &self,
        w: &[f64],
        prev: &[DVec3],
        pos: &mut [DVec3],
        h: f64,
    ) where
        for<'a> ProjectOnce<'a, W>: SpringPass + ShortBlocks,
    {
        let mut pass = ProjectOnce::<W> { w, prev, pos, h };
        self.layout.sweep(&mut pass);
        for &[first, offset, start] in &self.short_blocks {
            let (p0, c) = (first as usize, start as usize);
            let consts = self.layout.consts(c);
            match offset {
                1 => pass.short_block::<1>(p0, consts),
                2 => pass.short_block::<2>(p0, consts),
                _ => pass.short_block::<4>(p0, consts),
            }
        }
        project_springs_once(&self.single, w, prev, pass.pos, h);
    }
}

/// The one-iteration projection as a pass over a [`RunLayout`]: inverse masses `w`, substep
/// start positions `prev`, the positions `pos` being projected, substep `h` (s); its blocks
/// those of the vector unit `W` ([`BASELINE`] here, AVX2 in `xpbd_sweep_wide`).
pub(super) struct ProjectOnce<'a, const W: u8> {
    pub(super) w: &'a [f64],
    pub(super) prev: &'a [DVec3],
    pub(super) pos: &'a mut [DVec3],
    pub(super) h: f64,
}

/// [`ProjectOnce`] with the compiled block [`project_block`] (vectorised for the width its
/// caller enables).
pub(super) const BASELINE: u8 = 0;

impl<const W: u8> ProjectOnce<'_, W> {
    /// One spring, as [`project_springs_once`].
    #[inline(always)]
    pub(super) fn one_spring(&mut self, spring: &Spring) {
        project_springs_once(
            std::slice::from_ref(spring),
            self.w,
            self.prev,
            self.pos,
            self.h,
        );
    }
}

/// The blocks of a short-offset run ([`BlockSweep::add_short_run`]) on a vector unit.
pub(super) trait ShortBlocks {
    /// The [`BLOCK`] springs of offset `O` (1, 2 or 4) of the block at point `p0` ([`short_pairs`]),
    /// with their constants (rest lengths, stiffnesses, dashpots).
    fn short_block<const O: usize>(&mut self, p0: usize, consts: [&[f64; BLOCK]; 3]);
}

impl ShortBlocks for ProjectOnce<'_, BASELINE> {
    #[inline(always)]
    fn short_block<const O: usize>(&mut self, p0: usize, consts: [&[f64; BLOCK]; 3]) {
        project_short_block::<O>(self.pos, self.prev, self.w, p0, consts, self.h);
    }
}

impl SpringPass for ProjectOnce<'_, BASELINE> {
    #[inline(always)]
    fn block(&mut self, a: usize, b: usize, consts: [&[f64; BLOCK]; 3]) {
        project_block(self.pos, self.prev, self.w, a, b, consts, self.h);
    }

    #[inline(always)]
    fn one(&mut self, spring: &Spring) {
        self.one_spring(spring);
    }
}

/// Projects the `BLOCK` springs of a short-offset block starting at point `p0` (pairs from
/// [`short_pairs`], no point twice) side by side, with the update of [`project_springs_once`].
#[inline(always)]
fn project_short_block<const O: usize>(
    pos: &mut [DVec3],
    prev: &[DVec3],
    w: &[f64],
    p0: usize,
    consts: [&[f64; BLOCK]; 3],
    h: f64,
) {
    let pairs = const { short_pairs::<O>() };
    let x: &mut [DVec3; 2 * BLOCK] = (&mut pos[p0..p0 + 2 * BLOCK]).try_into().expect("block");
    let q: &[DVec3; 2 * BLOCK] = prev[p0..p0 + 2 * BLOCK].try_into().expect("block");
    let wr: &[f64; 2 * BLOCK] = w[p0..p0 + 2 * BLOCK].try_into().expect("block");
    let mut pa = [DVec3::ZERO; BLOCK];
    let mut pb = [DVec3::ZERO; BLOCK];
    let (mut qa, mut qb) = ([DVec3::ZERO; BLOCK], [DVec3::ZERO; BLOCK]);
    let (mut wa, mut wb) = ([0.0; BLOCK], [0.0; BLOCK]);
    for (e, &(a, b)) in pairs.iter().enumerate() {
        (pa[e], pb[e], qa[e], qb[e], wa[e], wb[e]) = (x[a], x[b], q[a], q[b], wr[a], wr[b]);
    }
    let [da, db] = block_corrections(&pa, &pb, &qa, &qb, &wa, &wb, consts, h);
    for (e, &(a, b)) in pairs.iter().enumerate() {
        x[a] += da[e];
        x[b] -= db[e];
    }
}

/// Projects the `BLOCK` springs `(a + j, b + j)` (`b ≥ a + BLOCK`, so no point is in the block
/// twice) with the one-iteration update of [`project_springs_once`], side by side; `consts` =
/// rest lengths, stiffnesses, dashpots.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn project_block(
    pos: &mut [DVec3],
    prev: &[DVec3],
    w: &[f64],
    a: usize,
    b: usize,
    consts: [&[f64; BLOCK]; 3],
    h: f64,
) {
    let (lo, hi) = pos.split_at_mut(b);
    let pa: &mut [DVec3; BLOCK] = (&mut lo[a..a + BLOCK]).try_into().expect("block");
    let pb: &mut [DVec3; BLOCK] = (&mut hi[..BLOCK]).try_into().expect("block");
    let qa: &[DVec3; BLOCK] = prev[a..a + BLOCK].try_into().expect("block");
    let qb: &[DVec3; BLOCK] = prev[b..b + BLOCK].try_into().expect("block");
    let wa: &[f64; BLOCK] = w[a..a + BLOCK].try_into().expect("block");
    let wb: &[f64; BLOCK] = w[b..b + BLOCK].try_into().expect("block");
    let [da, db] = block_corrections(pa, pb, qa, qb, wa, wb, consts, h);
    for j in 0..BLOCK {
        pa[j] += da[j];
        pb[j] -= db[j];
    }
}

/// The one-iteration XPBD update of `BLOCK` independent springs, side by side: for each, with
/// `d = x_a − x_b` and the factor `s` (0 when both ends are fixed or the spring has no
/// length), the corrections `[w_a s d, w_b s d]` to add to `x_a` and subtract from `x_b`; the
/// same floating-point operations as [`project_springs_once`].
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn block_corrections(
    pa: &[DVec3; BLOCK],
    pb: &[DVec3; BLOCK],
    qa: &[DVec3; BLOCK],
    qb: &[DVec3; BLOCK],
    wa: &[f64; BLOCK],
    wb: &[f64; BLOCK],
    consts: [&[f64; BLOCK]; 3],
    h: f64,
) -> [[DVec3; BLOCK]; 2] {
    let [rest, k, damping] = consts;
    let h2 = h * h;
    let mut d = [DVec3::ZERO; BLOCK];
    let mut len2 = [0.0; BLOCK];
    let mut rel = [0.0; BLOCK];
    for j in 0..BLOCK {
        d[j] = pa[j] - pb[j];
        len2[j] = d[j].length_squared();
        rel[j] = d[j].dot((pa[j] - qa[j]) - (pb[j] - qb[j]));
    }
    let mut scale = [0.0; BLOCK];
    for j in 0..BLOCK {
        let wsum = wa[j] + wb[j];
        let len = len2[j].sqrt();
        let kh2 = k[j] * h2;
        let ch = damping[j] * h;
        let grad_dx = rel[j] / len;
        let sc = (-kh2 * (len - rest[j]) - ch * grad_dx) / (((kh2 + ch) * wsum + 1.0) * len);
        scale[j] = if wsum == 0.0 || len2[j] == 0.0 {
            0.0
        } else {
            sc
        };
    }
    let mut da = [DVec3::ZERO; BLOCK];
    let mut db = [DVec3::ZERO; BLOCK];
    for j in 0..BLOCK {
        da[j] = d[j] * (wa[j] * scale[j]);
        db[j] = d[j] * (wb[j] * scale[j]);
    }
    [da, db]
}

/// Step 1: explicit external velocity update, exact air damping, predicted positions, with
/// the kinematic driving of `driven` (per point, on the pool's threads when there is one: the
/// same bits). `(t, h)`: the substep's start time and length, s.
fn predict(
    st: &mut XpbdState,
    settings: &SimSettings,
    cloth: &mut Cloth,
    (t, h): (f64, f64),
    driven: Driven,
    pool: Option<&Pool>,
) {
    st.update_damping(settings, &cloth.mass, h);
    let step = Predict::new(settings, t, h);
    let cl = cloth.points_mut();
    let damp = &st.damp[..];
    let Some(pool) = pool else {
        let out = (cl.pos, cl.vel, &mut st.prev[..], &mut st.inv_mass[..]);
        return step.points_driven(out, (cl.mass, cl.state, damp), cl.targets, driven);
    };
    pool.install(|| {
        let c = pool.chunk(cl.pos.len(), 512);
        cl.pos
            .par_chunks_mut(c)
            .zip(cl.vel.par_chunks_mut(c))
            .zip(st.prev.par_chunks_mut(c))
            .zip(st.inv_mass.par_chunks_mut(c))
            .enumerate()
            .for_each(|(k, (((x, v), p), w))| {
                let r = k * c..k * c + x.len();
                let own = (&cl.mass[r.clone()], &cl.state[r.clone()], &damp[r.clone()]);
                let targets = (&cl.targets.0[r.clone()], &cl.targets.1[r]);
                step.points_driven((x, v, p, w), own, targets, driven);
            });
    });
}

/// What [`Predict::points_driven`] does besides step 1: the kinematic driving of the substep
/// that starts `tau` s after the frame start (held points on their state at the start, then
/// at the end), and with `inv_h` (1/s) the velocities of the substep before, first.
#[derive(Clone, Copy, Debug)]
struct Driven {
    tau: f64,
    inv_h: Option<f64>,
}

impl XpbdState {
    /// The air-damping factors for substeps of `h` (s) and the points' masses `mass` (kg),
    /// recomputed only when `h` or ρ changed.
    pub(super) fn update_damping(&mut self, settings: &SimSettings, mass: &[f64], h: f64) {
        let rho = settings.air_damping;
        if rho != 0.0 && self.damp_key != (h, rho) {
            // the exponential is costly: computed once per (h, ρ), not per substep
            for (d, &m) in self.damp.iter_mut().zip(mass.iter()) {
                *d = (-h * rho / m).exp();
            }
            self.damp_key = (h, rho);
        }
    }
}

/// What step 1 writes for a range of points: positions, velocities, start positions, inverse
/// masses.
pub(super) type PredictOut<'a> = (
    &'a mut [DVec3],
    &'a mut [DVec3],
    &'a mut [DVec3],
    &'a mut [f64],
);

/// The constants of step 1 in one substep.
pub(super) struct Predict {
    /// Gravity, m/s².
    g: DVec3,
    /// The wind force at the substep start, N (none when there is no wind).
    wind: Option<DVec3>,
    /// Whether the air-damping factors apply.
    damped: bool,
    /// Substep, s.
    h: f64,
}

impl Predict {
    /// The constants of the substep of `h` (s) that starts at time `t` (s).
    pub(super) fn new(settings: &SimSettings, t: f64, h: f64) -> Self {
        let has_wind = settings.wind.amplitude != 0.0;
        let wind = if has_wind {
            wind_force(settings.wind.amplitude, t)
        } else {
            DVec3::ZERO
        };
        Self {
            g: settings.gravity,
            wind: has_wind.then_some(wind),
            damped: settings.air_damping != 0.0,
            h,
        }
    }

    /// Step 1 on a range of points: `out` = positions, velocities, start positions, inverse
    /// masses; `given` = masses, states, air-damping factors.
    #[inline]
    pub(super) fn points(&self, out: PredictOut, given: (&[f64], &[PointState], &[f64])) {
        let (pos, vel, prev, inv_mass) = out;
        let (mass, state, damp) = given;
        for i in 0..pos.len() {
            prev[i] = pos[i];
            if state[i] != PointState::Free {
                inv_mass[i] = 0.0;
                continue;
            }
            inv_mass[i] = self.free_point(i, vel[i], (mass, damp), &mut pos[i], &mut vel[i]);
        }
    }

    /// Step 1 of free point `i` from its velocity `v` (m/s) at the substep's start, its start
    /// position already kept: its velocity after air damping (factors `damp`), gravity and
    /// wind, its predicted position, and its inverse mass (1/kg, from `mass`, kg), returned.
    #[inline(always)]
    fn free_point(
        &self,
        i: usize,
        mut v: DVec3,
        (mass, damp): (&[f64], &[f64]),
        pos: &mut DVec3,
        vel: &mut DVec3,
    ) -> f64 {
        let (g, h) = (self.g, self.h);
        let w = 1.0 / mass[i];
        if self.damped {
            v *= damp[i];
        }
        v += g * h;
        if let Some(wind) = self.wind {
            v += wind * (w * h);
        }
        *vel = v;
        *pos += v * h;
        w
    }

    /// [`Predict::points`] with [`crate::step::drive_kinematic`] at the substep's start before it and at
    /// its end after it, and with `driven.inv_h` the velocities of the substep before (step 5,
    /// [`velocities`]) first, in one pass over the points: the same operations on each point
    /// as those four passes. `targets`: the points' target positions and velocities.
    #[inline]
    fn points_driven(
        &self,
        out: PredictOut,
        given: (&[f64], &[PointState], &[f64]),
        (target_pos, target_vel): (&[DVec3], &[DVec3]),
        driven: Driven,
    ) {
        let (pos, vel, prev, inv_mass) = out;
        let (mass, state, damp) = given;
        let (h, tau) = (self.h, driven.tau);
        for i in 0..pos.len() {
            match state[i] {
                PointState::Free => {}
                PointState::Pinned => {
                    vel[i] = DVec3::ZERO;
                    prev[i] = pos[i];
                    inv_mass[i] = 0.0;
                    continue;
                }
                PointState::Attached => {
                    let start = target_pos[i] + target_vel[i] * tau;
                    prev[i] = start;
                    pos[i] = target_pos[i] + target_vel[i] * (tau + h);
                    vel[i] = target_vel[i];
                    inv_mass[i] = 0.0;
                    continue;
                }
            }
            let v = match driven.inv_h {
                Some(inv_h) => (pos[i] - prev[i]) * inv_h,
                None => vel[i],
            };
            prev[i] = pos[i];
            inv_mass[i] = self.free_point(i, v, (mass, damp), &mut pos[i], &mut vel[i]);
        }
    }
}

/// The ends `(a, b)` of spring `s`, their summed inverse mass, `d = x_a − x_b` and `|d|`; None
/// when both ends are fixed or the spring has no length (a projection skips it).
#[inline(always)]
fn spring_span(s: &Spring, w: &[f64], pos: &[DVec3]) -> Option<(usize, usize, f64, DVec3, f64)> {
    let (a, b) = (s.a as usize, s.b as usize);
    let wsum = w[a] + w[b];
    let d = pos[a] - pos[b];
    let len2 = d.length_squared();
    if wsum == 0.0 || len2 == 0.0 {
        return None;
    }
    Some((a, b, wsum, d, len2.sqrt()))
}

/// Moves the ends of a projected spring: `Δx_a = w_a s d`, `Δx_b = −w_b s d` with `s = scale`.
#[inline(always)]
fn move_ends(pos: &mut [DVec3], w: &[f64], a: usize, b: usize, d: DVec3, scale: f64) {
    pos[a] += d * (w[a] * scale);
    pos[b] -= d * (w[b] * scale);
}

/// Step 2 with one iteration (`λ = 0`, nothing stored per spring).
fn project_springs_once(springs: &[Spring], w: &[f64], prev: &[DVec3], pos: &mut [DVec3], h: f64) {
    let h2 = h * h;
    for s in springs {
        let Some((a, b, wsum, d, len)) = spring_span(s, w, pos) else {
            continue;
        };
        let kh2 = s.stiffness * h2;
        // Δλ / len, so that Δx_a = w_a d (Δλ / len)
        let scale = if s.damping == 0.0 {
            -kh2 * (len - s.rest_length) / ((kh2 * wsum + 1.0) * len)
        } else {
            let ch = s.damping * h;
            let grad_dx = d.dot((pos[a] - prev[a]) - (pos[b] - prev[b])) / len;
            (-kh2 * (len - s.rest_length) - ch * grad_dx) / (((kh2 + ch) * wsum + 1.0) * len)
        };
        move_ends(pos, w, a, b, d, scale);
    }
}

/// Step 2 with accumulated multipliers (more than one iteration per substep).
fn project_springs(
    springs: &[Spring],
    w: &[f64],
    prev: &[DVec3],
    lambda: &mut [f64],
    pos: &mut [DVec3],
    h: f64,
    omega: f64,
) {
    let h2 = h * h;
    for (k, s) in springs.iter().enumerate() {
        let Some((a, b, wsum, d, len)) = spring_span(s, w, pos) else {
            continue;
        };
        let kh2 = s.stiffness * h2;
        let ch = s.damping * h;
        let grad_dx = if ch != 0.0 {
            d.dot((pos[a] - prev[a]) - (pos[b] - prev[b])) / len
        } else {
            0.0
        };
        let dl = omega * (-kh2 * (len - s.rest_length) - lambda[k] - ch * grad_dx)
            / ((kh2 + ch) * wsum + 1.0);
        lambda[k] += dl;
        let scale = dl / len;
        move_ends(pos, w, a, b, d, scale);
    }
}

/// Projects one free point out of one capsule (with friction): `Ok(the depth corrected)` (> 0)
/// when it was inside, else `Err(its distance to the surface)` (m, as computed: within
/// rounding of the exact distance).
#[inline(always)]
fn project_point(c: &Capsule, x: &mut DVec3, prev: DVec3, h: f64, mu: f64) -> Result<f64, f64> {
    let hit = c.contact_or_distance(*x)?;
    let n = hit.normal;
    let depth = hit.depth;
    *x += n * (depth + SKIN);
    if mu > 0.0 {
        let rel = (*x - prev) - hit.surface_velocity * h;
        let dt = rel - n * rel.dot(n);
        let len = dt.length();
        if len > 0.0 {
            let limit = mu * depth;
            if len < limit {
                *x -= dt;
            } else {
                *x -= dt * (limit / len);
            }
        }
    }
    Ok(depth)
}

/// Points per block of the contact pass's culling: each block's bounding box is tested
/// against a capsule's before its points are.
const CONTACT_BLOCK: usize = 32;

/// How much the capsule boxes of the later contact passes are widened, m (1 µm): a point
/// outside the widened box is farther than the radius from the axis (whatever the rounding of
/// the box), so skipping it leaves the projection exact.
const LATER_PASS_BOX_SLACK: f64 = 1e-6;

/// Relative slack of [`MovedCapsule::may_touch`]'s distance test: far above its rounding (a
/// few 1e-16), far below any depth that matters.
const AXIS_TEST_SLACK: f64 = 1e-9;

/// A capsule moved to the end of the substep, its radius grown by the contact margin, with its
/// bounding box and the constants of [`MovedCapsule::may_touch`].
#[derive(Clone, Copy, Debug)]
pub(super) struct MovedCapsule {
    capsule: Capsule,
    lo: DVec3,
    hi: DVec3,
    /// Axis `b − a`, m, and its squared length, m².
    axis: DVec3,
    axis2: f64,
    /// `1 / axis2` (0 for a sphere), 1/m².
    inv_axis2: f64,
    /// Squared radius, m².
    radius2: f64,
    /// The group whose travel it counts in ([`ContactCapsules::regroup`]).
    group: usize,
}

impl MovedCapsule {
    fn new(capsule: Capsule, group: usize) -> Self {
        let (lo, hi) = capsule.aabb(0.0);
        let axis = capsule.b - capsule.a;
        Self {
            capsule,
            lo,
            hi,
            axis,
            axis2: axis.length_squared(),
            inv_axis2: if axis == DVec3::ZERO {
                0.0
            } else {
                1.0 / axis.length_squared()
            },
            radius2: capsule.radius * capsule.radius,
            group,
        }
    }

    /// False only when `p` is surely outside the capsule: its distance to the axis line (no
    /// nearer than to the axis segment) is over the radius by more than the test's rounding
    /// can make up ([`AXIS_TEST_SLACK`]). No division (the capsule's exact test has one), so
    /// the points of the box that the capsule misses cost less.
    #[inline(always)]
    fn may_touch(&self, p: DVec3) -> bool {
        let e = p - self.capsule.a;
        let ee = e.length_squared();
        if self.axis2 == 0.0 {
            return ee < self.radius2 * (1.0 + AXIS_TEST_SLACK);
        }
        let t = e.dot(self.axis);
        // |e|² |ab|² − (e·ab)² = (distance to the line)² |ab|²
        ee * self.axis2 - t * t < (self.radius2 + AXIS_TEST_SLACK * ee) * self.axis2
    }

    /// A lower bound of the distance from `p` to the capsule, m, from its distance to the axis
    /// line (no nearer than to the axis segment); may be negative.
    #[inline(always)]
    fn axis_clearance(&self, p: DVec3) -> f64 {
        let e = p - self.capsule.a;
        let ee = e.length_squared();
        let line2 = if self.axis2 == 0.0 {
            ee
        } else {
            let t = e.dot(self.axis);
            (ee - t * t * self.inv_axis2).max(0.0)
        };
        line2.sqrt() - self.capsule.radius
    }
}

/// Contact passes between two regroupings of the capsules ([`ContactCapsules::regroup`]): 30
/// substeps of the default project (0.05 s). Counted on the default project (docs/integrators.md,
/// session 10): the first pass tested 1,396 points at 240, 1,301 at 120, 1,274 at 60, 1,272 at
/// 30; a regrouping costs a pass over the points' budgets.
const REGROUP_PASSES: u32 = 60;

/// The capsules of one contact pass: every capsule moved to the substep end with the margin,
/// and those whose box meets the cloth's; with how far the capsules of each group have
/// travelled over all passes so far ([`ContactCapsules::travel`], against which
/// [`Clearances`] are kept).
#[derive(Clone, Debug, Default)]
pub(super) struct ContactCapsules {
    moved: Vec<MovedCapsule>,
    near: Vec<MovedCapsule>,
    /// Per group, an upper bound of how far any point of any of its capsules' surfaces has
    /// moved, summed over the passes so far (for each pass the largest [`surface_move`] of
    /// its capsules since the pass before), m.
    travel: Travel,
    /// Per group, a lower bound of the distance from the cloth's box to every capsule of the
    /// group not in `near`, m (infinite when all of them are near).
    far: PerGroup,
    /// Counts the passes whose capsules were not those of the pass before one for one (their
    /// number changed): a clearance found before such a pass does not hold.
    generation: u64,
    /// Each capsule's group (capsule order).
    group_of: Vec<usize>,
    /// Each capsule's own moves summed since the last regrouping, m.
    window: Vec<f64>,
    /// Scratch: the capsules ordered by `window`.
    order: Vec<usize>,
    /// Contact passes with clearances since the last regrouping.
    passes: u32,
    /// The points' frame's shift summed over the passes ([`Clearances`]): each pass, how far
    /// the cloth's held points moved on average, m.
    shift: DVec3,
    /// The held points' mean position at the last pass that gave one, m.
    anchor: Option<DVec3>,
}

impl ContactCapsules {
    /// The `capsules` moved to `tau_end` (s after the frame start) with the contact `margin`
    /// (m), and those whose box meets the cloth's box `cloth_box` (m): once per contact pass
    /// (not once per point and pass); the first pass takes those near, the later ones every
    /// capsule. With `clear` (the points' clearances, kept against this travel) the capsules
    /// are regrouped every [`REGROUP_PASSES`] passes, and with `held` (the cloth's held points'
    /// mean position, m) the points' frame is shifted by its move since the last pass.
    pub(super) fn prepare(
        &mut self,
        capsules: &[Capsule],
        tau_end: f64,
        margin: f64,
        cloth_box: (DVec3, DVec3),
        clear: Option<&mut Clearances>,
        held: Option<DVec3>,
    ) {
        let mut step = [0.0f64; GROUPS];
        // any shift keeps the bounds (a distance is the same in a shifted frame); the held
        // points' is the one a skirt carried by the hips moves least in
        let shift = match (held, self.anchor) {
            (Some(now), Some(last)) => now - last,
            _ => DVec3::ZERO,
        };
        if held.is_some() {
            self.anchor = held;
        }
        self.shift += shift;
        let renewed = self.moved.len() != capsules.len();
        if renewed {
            // other capsules: every one in group 0 until the first regrouping
            self.generation += 1;
            self.group_of.clear();
            self.group_of.resize(capsules.len(), 0);
            self.window.clear();
            self.window.resize(capsules.len(), 0.0);
            self.passes = 0;
        }
        for (k, cap) in capsules.iter().enumerate() {
            let mut c = if tau_end != 0.0 {
                cap.advanced(tau_end)
            } else {
                *cap
            };
            c.radius += margin;
            let g = self.group_of[k];
            let c = MovedCapsule::new(c, g);
            if let Some(last) = self.moved.get(k).filter(|_| !renewed) {
                let m = surface_move(&last.capsule, &c.capsule, shift);
                step[g] = step[g].max(m);
                self.window[k] += m;
            }
            if k < self.moved.len() {
                self.moved[k] = c;
            } else {
                self.moved.push(c);
            }
        }
        self.moved.truncate(capsules.len());
        for (g, &s) in step.iter().enumerate() {
            self.travel.add(g, s);
        }
        if let Some(clear) = clear {
            self.passes += 1;
            if self.passes >= REGROUP_PASSES {
                self.regroup(clear);
            }
        }
        self.near.clear();
        self.far = [f64::INFINITY; GROUPS];
        for c in &self.moved {
            if cloth_box.0.cmple(c.hi).all() && c.lo.cmple(cloth_box.1).all() {
                self.near.push(*c);
            } else {
                let gap = (c.lo - cloth_box.1)
                    .max(cloth_box.0 - c.hi)
                    .max(DVec3::ZERO);
                self.far[c.group] = self.far[c.group].min(gap.length());
            }
        }
    }

    /// Sorts the capsules into [`GROUPS`] groups of about equal count by how far each moved
    /// since the last regrouping, the slowest first, so that a point near the slow ones (a
    /// skirt hanging by the legs) is charged the fast ones' travel (the arms') only against
    /// its clearance to those; `clear` keeps what it knows ([`Clearances::regroup`]).
    fn regroup(&mut self, clear: &mut Clearances) {
        self.passes = 0;
        let n = self.group_of.len();
        self.order.clear();
        self.order.extend(0..n);
        let window = &self.window;
        self.order
            .sort_unstable_by(|&a, &b| window[a].total_cmp(&window[b]).then(a.cmp(&b)));
        let mut sources = [0u8; GROUPS];
        let mut changed = false;
        for (rank, &k) in self.order.iter().enumerate() {
            let g = rank * GROUPS / n;
            sources[g] |= 1 << self.group_of[k];
            if g != self.group_of[k] {
                changed = true;
                self.group_of[k] = g;
                self.moved[k].group = g;
            }
        }
        self.window.fill(0.0);
        if changed {
            clear.regroup(&mut self.travel, sources);
        }
    }

    /// The capsules of the pass as [`contacts_in_range`] takes them.
    pub(super) fn pass(&self) -> PassCapsules<'_> {
        PassCapsules {
            near: &self.near,
            all: &self.moved,
            far: self.far,
        }
    }
}

/// The capsules of one contact pass ([`ContactCapsules::pass`]).
#[derive(Clone, Copy, Debug)]
pub(super) struct PassCapsules<'a> {
    /// Those whose box meets the cloth's (the first pass tests these).
    near: &'a [MovedCapsule],
    /// Every capsule (the later passes test these).
    all: &'a [MovedCapsule],
    /// Per group, a lower bound of the distance from the cloth's box to every capsule of the
    /// group not in `near`, m.
    far: PerGroup,
}

/// The friction coefficient of a substep's capsule contact: the settings' in the first
/// projection, none in the one after the round that follows it (`after_contact`). The first
/// sees the substep's whole motion and takes its friction; the round after it (the strain
/// limit after contact, the cloth-cloth contact again) moves points along the capsules'
/// surfaces by a little inward, so the second projection's friction (against the motion since
/// the substep's start, within μ × that depth) put them back where the round took them from:
/// the strain limit's shortening of a spring pressed on a hip or knee, about 0.15 of it into
/// the capsule, is inside μ = 0.3's cone and was undone whole, every substep (the default's
/// max strain at 7 substeps a frame 1.89 % with it, 1.12 % without; docs/integrators.md,
/// "Fewer substeps a frame"). The second projection moves the points along the normal only.
pub(super) fn contact_friction(settings: &SimSettings, after_contact: bool) -> f64 {
    if after_contact {
        0.0
    } else {
        settings.contact.friction
    }
}

/// Steps 3-4: projects the free points out of the capsules moved to `tau_end` (s after the
/// frame start) in a substep of `h` s with friction `mu` ([`contact_friction`]), in up to
/// [`CONTACT_PASSES`] passes, block by block of points on the pool's threads when there is
/// one (the same bits: each point sees the same capsules in the same order,
/// [`contacts_in_range`]).
fn project_contacts(
    st: &mut XpbdState,
    settings: &SimSettings,
    capsules: &[Capsule],
    (tau_end, h, mu): (f64, f64, f64),
    cloth: &mut Cloth,
    pool: Option<&Pool>,
) {
    if capsules.is_empty() || cloth.is_empty() {
        return;
    }
    let (cloth_box, held) = box_and_held_mean(&cloth.pos, &cloth.state);
    let margin = settings.contact.margin;
    let clear = Some(&mut *st.clearance);
    st.capsules
        .prepare(capsules, tau_end, margin, cloth_box, clear, held);
    st.clearance.renew(st.capsules.generation);
    let (caps, travel, shift) = (st.capsules.pass(), st.capsules.travel, st.capsules.shift);
    let Cloth { pos, state, .. } = cloth;
    let (prev, state) = (&st.prev[..], &state[..]);
    match pool {
        Some(pool) => pool.install(|| {
            let c = pool.chunk(pos.len(), 512);
            pos.par_chunks_mut(c)
                .zip(st.touches.par_chunks_mut(c))
                .zip(st.clearance.par_ranges(c, travel, shift))
                .enumerate()
                .for_each(|(k, ((x, touches), clear))| {
                    let r = k * c..k * c + x.len();
                    let given = (&state[r.clone()], &prev[r]);
                    contacts_in_range(caps, (h, mu), x, given, touches, Some(clear));
                });
        }),
        None => {
            let clear = st.clearance.all(travel, shift);
            let given = (state, prev);
            contacts_in_range(caps, (h, mu), pos, given, &mut st.touches, Some(clear));
        }
    }
}

/// The later contact passes on one point `x` (substep start `prev`) that a pass pushed
/// `times` times: up to [`CONTACT_PASSES`] − 1 passes, each `times` over every capsule whose
/// widened box holds it; whether a pass moved it no more (outside them all).
#[inline(always)]
fn contacts_again(
    all: &[MovedCapsule],
    (h, mu): (f64, f64),
    x: &mut DVec3,
    prev: DVec3,
    times: u16,
) -> bool {
    let slack = DVec3::splat(LATER_PASS_BOX_SLACK);
    for _ in 1..CONTACT_PASSES {
        let mut any = false;
        for _ in 0..times {
            for c in all {
                let p = *x;
                let in_box = (p + slack).cmpge(c.lo).all() && (p - slack).cmple(c.hi).all();
                if !(in_box && c.may_touch(p)) {
                    continue;
                }
                if project_point(&c.capsule, x, prev, h, mu).is_ok() {
                    any = true;
                }
            }
        }
        if !any {
            // a pass over every capsule moved it no more: outside them all
            return true;
        }
    }
    false
}

/// After the last capsule projection of a substep (its `touches` in `moved`), the strain
/// limit's touch-up ([`crate::strain_limit::StrainLimit::touch_up`]) and the capsule test
/// again of the free points it moved and of those the projection pushed (the touch-up moves a
/// pushed point only when both ends of a spring were pushed), along the normal only as that projection
/// ([`contact_friction`]), so none ends inside a capsule. `given` = the points' states and
/// substep start positions, `w` their inverse masses.
#[allow(clippy::too_many_arguments)]
pub(super) fn touch_up(
    limits: &mut LengthLimits,
    settings: &XpbdSettings,
    caps: PassCapsules,
    h: f64,
    w: &[f64],
    (state, prev): (&[PointState], &[DVec3]),
    moved: &mut [u16],
    pos: &mut [DVec3],
) {
    limits.touch_up(settings, w, pos, moved);
    for (i, x) in pos.iter_mut().enumerate() {
        if moved[i] != 0 && state[i] == PointState::Free {
            contacts_again(caps.all, (h, 0.0), x, prev[i], 1);
        }
    }
}

/// The points' box `pos` (m) and the mean position of the points of `state` that are not free
/// (m; none without such points), in one pass.
fn box_and_held_mean(pos: &[DVec3], state: &[PointState]) -> ((DVec3, DVec3), Option<DVec3>) {
    let (mut lo, mut hi) = (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY));
    let (mut sum, mut held) = (DVec3::ZERO, 0usize);
    for (p, s) in pos.iter().zip(state) {
        (lo, hi) = (lo.min(*p), hi.max(*p));
        if *s != PointState::Free {
            sum += *p;
            held += 1;
        }
    }
    ((lo, hi), (held > 0).then(|| sum / held as f64))
}

/// [`project_contacts`] on the points of one range (`x`, with `given` = their states and
/// substep start positions; substep `h`, s, and friction `mu`; `caps` = the pass's capsules,
/// [`PassCapsules`]), each point projected out of the same capsules in the same
/// order whatever the range.
///
/// With `clear` (the range's [`Clearances`]) a point surely outside every capsule is left out
/// (projecting it would not move it), and each point tested gets its clearance anew.
///
/// Pass 1 goes block by block of [`CONTACT_BLOCK`] points: a capsule whose box misses the
/// box of the block's points left to test is skipped for the whole block (the block's box
/// grows with every point a capsule moves, so it always holds them and the skip is exact), the
/// others test each point's box, then the capsule itself, in capsule order; `touches` counts
/// how often a point is pushed out. The later passes go point by point over the touched points
/// (a point is re-tested once per push; a point that no capsule moved in a pass stays where it
/// is in every later pass, so it stops there), each against every capsule whose widened box
/// holds it.
pub(super) fn contacts_in_range(
    caps: PassCapsules,
    (h, mu): (f64, f64),
    x: &mut [DVec3],
    given: (&[PointState], &[DVec3]),
    touches: &mut [u16],
    mut clear: Option<ClearanceRange>,
) {
    let (state, prev) = given;
    let PassCapsules { near, all, far } = caps;
    touches.fill(0);
    // per test point and group, lower bounds of its distances to the group's capsules passed
    // so far (only with `clear`): squared from the point's box, m², and from the axes or the
    // exact test, m (each reset when the point is taken for a test)
    let mut gap2 = [[f64::INFINITY; GROUPS]; CONTACT_BLOCK];
    let mut lower = [[f64::INFINITY; GROUPS]; CONTACT_BLOCK];
    for (b, xs) in x.chunks_mut(CONTACT_BLOCK).enumerate() {
        let first = b * CONTACT_BLOCK;
        // the block's free points not surely outside every capsule
        let mut test = 0u32;
        let (mut lo, mut hi) = (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY));
        for (j, p) in xs.iter().enumerate() {
            let i = first + j;
            if state[i] != PointState::Free
                || clear.as_ref().is_some_and(|c| c.surely_outside(i, *p))
            {
                continue;
            }
            test |= 1 << j;
            (lo, hi) = (lo.min(*p), hi.max(*p));
            if clear.is_some() {
                gap2[j] = [f64::INFINITY; GROUPS];
                lower[j] = [f64::INFINITY; GROUPS];
            }
        }
        if test == 0 {
            continue;
        }
        // per group, a lower bound of the squared distance from the block's box to the
        // capsules whose boxes it misses, m²
        let mut block_gap2 = [f64::INFINITY; GROUPS];
        for c in near {
            let g = c.group;
            if !(lo.cmple(c.hi).all() && c.lo.cmple(hi).all()) {
                if clear.is_some() {
                    // the block's box misses the capsule's: so do its points, by the gap
                    let gap = (c.lo - hi).max(lo - c.hi).max(DVec3::ZERO);
                    block_gap2[g] = block_gap2[g].min(gap.length_squared());
                }
                continue;
            }
            let mut m = test;
            while m != 0 {
                let j = m.trailing_zeros() as usize;
                m &= m - 1;
                let (i, p) = (first + j, &mut xs[j]);
                if !(p.cmpge(c.lo).all() && p.cmple(c.hi).all()) {
                    if clear.is_some() {
                        let gap = (c.lo - *p).max(*p - c.hi).max(DVec3::ZERO);
                        gap2[j][g] = gap2[j][g].min(gap.length_squared());
                    }
                    continue;
                }
                if !c.may_touch(*p) {
                    if clear.is_some() {
                        lower[j][g] = lower[j][g].min(c.axis_clearance(*p));
                    }
                    continue;
                }
                match project_point(&c.capsule, p, prev[i], h, mu) {
                    Ok(_) => {
                        touches[i] += 1;
                        (lo, hi) = (lo.min(*p), hi.max(*p));
                    }
                    Err(d) => lower[j][g] = lower[j][g].min(d),
                }
            }
        }
        if let Some(clear) = clear.as_mut() {
            let mut m = test;
            while m != 0 {
                let j = m.trailing_zeros() as usize;
                m &= m - 1;
                let i = first + j;
                if touches[i] == 0 {
                    // outside every capsule near the cloth, and the others are `far`
                    let bound = std::array::from_fn(|g| {
                        let boxes = gap2[j][g].min(block_gap2[g]).sqrt();
                        lower[j][g].min(boxes).min(far[g])
                    });
                    clear.found(i, xs[j], bound);
                }
            }
        }
    }
    for i in 0..x.len() {
        if touches[i] == 0 {
            continue;
        }
        let outside = contacts_again(all, (h, mu), &mut x[i], prev[i], touches[i]);
        if let Some(clear) = clear.as_mut() {
            if outside {
                clear.found(i, x[i], [0.0; GROUPS]);
            } else {
                clear.unknown(i);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cloth::{SpringKind, SpringParams};
    use crate::settings::Integrator;

    /// One solver step of `settings.dt` at time 0, as a fresh solver takes it.
    fn step_fresh(settings: &SimSettings, cloth: &mut Cloth, capsules: &[Capsule]) {
        let springs = SpringSet::new(cloth);
        let mut state = XpbdState::new(cloth.len(), &springs);
        let ctx = StepContext::new(settings, &springs, capsules, 0.0, 0.0);
        state.step(&ctx, cloth, None);
    }

    #[test]
    fn a_single_projection_matches_the_compliant_formula() {
        // Two free unit masses 1.5 m apart, rest 1 m, k = 100 N/m, h = 0.1 s, no gravity.
        let mut c = Cloth::new();
        c.add_point(DVec3::ZERO, 1.0);
        c.add_point(DVec3::new(1.5, 0.0, 0.0), 1.0);
        c.add_spring_with_rest(0, 1, SpringKind::Structural, SpringParams::new(100.0), 1.0);
        let settings = SimSettings {
            integrator: Integrator::Xpbd,
            dt: 0.1,
            gravity: DVec3::ZERO,
            xpbd: crate::settings::XpbdSettings {
                iterations: 1,
                max_substep: 1.0,
                ..crate::settings::XpbdSettings::default()
            },
            ..SimSettings::default()
        };
        step_fresh(&settings, &mut c, &[]);
        // Δλ = -C / (w + α̃) with C = 0.5, w = 2, α̃ = 1 / (100 * 0.01) = 1: each end moves 1/6.
        let gap = c.pos[1].x - c.pos[0].x;
        assert!((gap - (1.5 - 2.0 / 6.0)).abs() < 1e-12, "gap {gap}");
        assert!((c.vel[0].x - (1.0 / 6.0) / 0.1).abs() < 1e-12);
    }

    #[test]
    fn colour_order_keeps_every_spring_and_colours_share_no_point() {
        let (cloth, _) = crate::scenes::sheet_swing();
        let set = SpringSet::new(&cloth);
        let order = colour_order(&set.springs, cloth.len());
        assert_eq!(order.len(), set.springs.len());
        let key = |s: &Spring| (s.a, s.b, s.rest_length.to_bits());
        let mut a: Vec<_> = set.springs.iter().map(key).collect();
        let mut b: Vec<_> = order.iter().map(key).collect();
        a.sort();
        b.sort();
        assert_eq!(a, b);
        // replay the colouring: runs of springs with pairwise distinct points
        let mut seen = vec![usize::MAX; cloth.len()];
        let mut colour = 0usize;
        let mut runs = 1;
        for s in &order {
            let (p, q) = (s.a as usize, s.b as usize);
            if seen[p] == colour || seen[q] == colour {
                colour += 1;
                runs += 1;
            }
            seen[p] = colour;
            seen[q] = colour;
        }
        assert!(
            runs <= 24,
            "{runs} colours for a grid whose points have at most 12 springs"
        );
    }

    #[test]
    fn the_block_sweep_is_the_sequential_sweep_in_run_order() {
        let (mut cloth, _, _) = crate::scenes::pau_tube(40, 12, 0.02);
        // jitter, a hand-added spring and a pinned point, so that every path is taken
        cloth.add_spring(
            3,
            300,
            crate::SpringKind::Structural,
            crate::SpringParams::new(9.0),
        );
        cloth.pin(77);
        let mut seed = 11u64;
        let mut noise = || crate::spring_runs::test_noise(&mut seed);
        let prev: Vec<DVec3> = cloth.pos.clone();
        for p in cloth.pos.iter_mut() {
            *p += DVec3::new(noise(), noise(), noise()) * 0.003;
        }
        let w: Vec<f64> = (0..cloth.len())
            .map(|i| {
                if cloth.state[i] == PointState::Free {
                    1.0 / cloth.mass[i]
                } else {
                    0.0
                }
            })
            .collect();
        let set = SpringSet::new(&cloth);
        let sweep = BlockSweep::new(&set, cloth.len());
        assert!(
            sweep.in_blocks() * 10 >= set.springs.len() * 9,
            "{} of {} springs in blocks",
            sweep.in_blocks(),
            set.springs.len()
        );
        // the same springs one at a time, runs first, in the sweep's order
        let mut sequence = Vec::new();
        for run in sweep.layout.runs() {
            for j in 0..run.len {
                let c = (run.start + j) as usize;
                let a = (run.first + j) as usize;
                sequence.push(sweep.layout.spring(a, a + run.offset as usize, c));
            }
        }
        for &[first, offset, start] in &sweep.short_blocks {
            let pairs = match offset {
                1 => short_pairs::<1>(),
                2 => short_pairs::<2>(),
                _ => short_pairs::<4>(),
            };
            for (e, (a, b)) in pairs.into_iter().enumerate() {
                let c = start as usize + e;
                let first = first as usize;
                sequence.push(sweep.layout.spring(first + a, first + b, c));
            }
        }
        assert!(
            !sweep.short_blocks.is_empty(),
            "the rows are swept in blocks too"
        );
        sequence.extend_from_slice(&sweep.single);
        assert_eq!(sequence.len(), set.springs.len());
        // every spring once
        let key = |s: &Spring| (s.a, s.b, s.rest_length.to_bits(), s.stiffness.to_bits());
        let mut x: Vec<_> = sequence.iter().map(key).collect();
        let mut y: Vec<_> = set.springs.iter().map(key).collect();
        x.sort();
        y.sort();
        assert_eq!(x, y);
        let h = 1.0 / 600.0;
        let mut blocked = cloth.pos.clone();
        sweep.project_once(&w, &prev, &mut blocked, h);
        let mut one_by_one = cloth.pos.clone();
        project_springs_once(&sequence, &w, &prev, &mut one_by_one, h);
        assert_eq!(blocked, one_by_one, "bit for bit");
        assert_ne!(blocked, cloth.pos, "the sweep moved the points");
    }

    #[test]
    fn a_frame_step_is_split_into_substeps() {
        let x = crate::settings::XpbdSettings::default();
        assert_eq!(x.substeps(1.0 / 60.0), 10);
        assert_eq!(x.substeps(1.0 / 600.0), 1);
        assert_eq!(x.substeps(1e-4), 1);
        assert_eq!(x.substeps(1.0 / 100.0), 6);
        assert_eq!(x.substeps(0.0105), 7);
    }

    #[test]
    fn contact_projection_puts_points_on_the_surface() {
        let cap = Capsule::new(DVec3::new(0.0, 0.0, -1.0), DVec3::new(0.0, 0.0, 1.0), 0.5);
        let mut c = Cloth::new();
        c.add_point(DVec3::new(0.0, 0.45, 0.0), 0.01);
        let settings = SimSettings {
            integrator: Integrator::Xpbd,
            dt: 1e-3,
            ..SimSettings::default()
        };
        step_fresh(&settings, &mut c, &[cap]);
        let (sd, n, _, _) = cap.signed_distance(c.pos[0]);
        assert!((0.0..1e-8).contains(&sd), "sd {sd}");
        assert!((n - DVec3::Y).length() < 1e-9);
    }

    /// The contact pass projected point by point against every capsule in order, with no
    /// culling: what [`contacts_in_range`] must give.
    fn contacts_plain(caps: &[MovedCapsule], (h, mu): (f64, f64), x: &mut [DVec3], prev: &[DVec3]) {
        let mut touches = vec![0u16; x.len()];
        for c in caps {
            for (i, p) in x.iter_mut().enumerate() {
                if project_point(&c.capsule, p, prev[i], h, mu).is_ok() {
                    touches[i] += 1;
                }
            }
        }
        for (i, p) in x.iter_mut().enumerate() {
            for _ in 1..CONTACT_PASSES {
                let mut any = false;
                for _ in 0..touches[i] {
                    for c in caps {
                        any |= project_point(&c.capsule, p, prev[i], h, mu).is_ok();
                    }
                }
                if !any {
                    break;
                }
            }
        }
    }

    #[test]
    fn the_culled_contact_pass_moves_every_point_as_the_plain_pass_does() {
        // a cloud of points around three overlapping capsules, many inside one or two
        let caps: Vec<MovedCapsule> = [
            Capsule::new(DVec3::new(-0.2, 0.0, 0.0), DVec3::new(0.2, 0.1, 0.0), 0.15),
            Capsule::new(DVec3::new(0.1, -0.3, 0.05), DVec3::new(0.15, 0.2, 0.0), 0.1),
            Capsule::new(DVec3::new(0.0, 0.0, 0.3), DVec3::new(0.0, 0.0, 0.3), 0.12),
        ]
        .into_iter()
        .map(|c| MovedCapsule::new(c, 0))
        .collect();
        let mut seed = 7u64;
        // in [-0.5, 0.5)
        let mut unit = || 0.5 * crate::spring_runs::test_noise(&mut seed);
        let x0: Vec<DVec3> = (0..1000)
            .map(|_| DVec3::new(unit(), unit(), unit()) * 0.9)
            .collect();
        let prev: Vec<DVec3> = x0.iter().map(|p| *p + DVec3::splat(0.01)).collect();
        let state = vec![PointState::Free; x0.len()];
        let (h, mu) = (1.0 / 600.0, 0.3);
        let mut want = x0.clone();
        contacts_plain(&caps, (h, mu), &mut want, &prev);
        let moved = want.iter().zip(&x0).filter(|(a, b)| a != b).count();
        assert!(moved > 50, "{moved} points moved");
        // the whole range at once and in ranges of 100 (the pool's chunks), the cloth's box
        // meeting every capsule
        let mut got = x0.clone();
        let mut touches = vec![0; x0.len()];
        let every = PassCapsules {
            near: &caps,
            all: &caps,
            far: [f64::INFINITY; GROUPS],
        };
        contacts_in_range(
            every,
            (h, mu),
            &mut got,
            (&state, &prev),
            &mut touches,
            None,
        );
        assert!(got == want, "the whole range");
        let mut got = x0.clone();
        for (k, x) in got.chunks_mut(100).enumerate() {
            let r = k * 100..k * 100 + x.len();
            let given = (&state[r.clone()], &prev[r.clone()]);
            contacts_in_range(every, (h, mu), x, given, &mut touches[r], None);
        }
        assert!(got == want, "in ranges");
    }

    #[test]
    fn passes_that_skip_the_points_surely_outside_move_every_point_as_the_plain_pass_does() {
        // six capsules (some overlapping) that move, each at its own speed (so they are
        // regrouped, [`REGROUP_PASSES`]), and points that drift through them: each round the
        // pass with the kept clearances must give the plain pass's bits
        let base = [
            Capsule::new(DVec3::new(-0.2, 0.0, 0.0), DVec3::new(0.2, 0.1, 0.0), 0.15),
            Capsule::new(DVec3::new(0.1, -0.3, 0.05), DVec3::new(0.15, 0.2, 0.0), 0.1),
            Capsule::new(DVec3::new(0.6, 0.0, 0.3), DVec3::new(0.6, 0.0, 0.3), 0.12),
            Capsule::new(
                DVec3::new(-0.6, 0.3, 0.0),
                DVec3::new(-0.5, -0.2, 0.1),
                0.08,
            ),
            Capsule::new(DVec3::new(0.3, 0.4, -0.3), DVec3::new(0.5, 0.4, -0.2), 0.1),
            Capsule::new(
                DVec3::new(-0.1, -0.4, 0.3),
                DVec3::new(0.1, -0.4, 0.3),
                0.07,
            ),
        ];
        let mut seed = 5u64;
        // in [-0.5, 0.5)
        let mut unit = || 0.5 * crate::spring_runs::test_noise(&mut seed);
        let n = 700;
        let mut x: Vec<DVec3> = (0..n)
            .map(|_| DVec3::new(unit() * 1.6, unit(), unit()))
            .collect();
        let mut state = vec![PointState::Free; n];
        state[3] = PointState::Pinned;
        let (h, mu) = (1.0 / 600.0, 0.3);
        let mut st = XpbdState::new(n, &SpringSet::new(&Cloth::new()));
        let rounds = 2 * REGROUP_PASSES as usize + 60;
        let mut skipped = 0;
        for round in 0..rounds {
            // the capsules swing, the points drift (some not at all)
            let s = round as f64 * 0.01;
            let caps: Vec<Capsule> = base
                .iter()
                .enumerate()
                .map(|(k, c)| {
                    let d = DVec3::new(s.sin() * 0.1, (1.3 * s).cos() * 0.05, 0.0);
                    let d = d * (k % 3 + 1) as f64;
                    Capsule::new(c.a + d, c.b - d * 0.5, c.radius)
                })
                .collect();
            let prev = x.clone();
            for (i, p) in x.iter_mut().enumerate() {
                if i % 3 != 0 {
                    *p += DVec3::new(unit(), unit(), unit()) * 0.002;
                }
            }
            let mut want = x.clone();
            let moved: Vec<MovedCapsule> = caps.iter().map(|c| MovedCapsule::new(*c, 0)).collect();
            contacts_plain(&moved, (h, mu), &mut want, &prev);
            for i in 0..n {
                if state[i] != PointState::Free {
                    want[i] = x[i];
                }
            }
            let clear = Some(&mut *st.clearance);
            let (cloth_box, held) = box_and_held_mean(&x, &state);
            st.capsules.prepare(&caps, 0.0, 0.0, cloth_box, clear, held);
            st.clearance.renew(st.capsules.generation);
            let (pass, travel) = (st.capsules.pass(), st.capsules.travel);
            let clear = st.clearance.all(travel, st.capsules.shift);
            skipped += (0..n).filter(|&i| clear.surely_outside(i, x[i])).count();
            let given = (&state[..], &prev[..]);
            contacts_in_range(pass, (h, mu), &mut x, given, &mut st.touches, Some(clear));
            assert!(x == want, "round {round}");
        }
        let groups = &st.capsules.group_of;
        assert!(
            (0..GROUPS).all(|g| groups.contains(&g)),
            "every group used: {groups:?}"
        );
        assert!(
            skipped > rounds * n / 4,
            "{skipped} points skipped in {rounds} rounds of {n}"
        );
    }

    #[test]
    fn a_cloth_past_the_light_loop_threshold_gives_the_same_bits_on_one_and_two_threads() {
        // predict and velocity on the pool too, with the default project's length limits
        let (cloth0, mut settings, capsules) = crate::scenes::pau_tube(256, 66, 0.02);
        assert!(cloth0.len() >= LIGHT_LOOP_MIN_POINTS);
        settings.integrator = Integrator::Xpbd;
        settings.dt = 1.0 / 240.0;
        settings.xpbd.tethers = true;
        settings.xpbd.strain_limit = Some(0.001);
        settings.xpbd.strain_limit_chains = true;
        settings.xpbd.strain_limit_contact = true;
        let runs: Vec<Cloth> = [1, 2]
            .into_iter()
            .map(|threads| {
                let mut cloth = cloth0.clone();
                let mut solver = crate::Solver::new(settings, &cloth);
                solver.set_threads(threads);
                for _ in 0..3 {
                    assert!(solver.advance(&mut cloth, &capsules, 1.0 / 60.0).finite);
                }
                cloth
            })
            .collect();
        assert_ne!(runs[0].positions(), cloth0.positions());
        assert_eq!(runs[1].positions(), runs[0].positions());
        assert_eq!(runs[1].velocities(), runs[0].velocities());
    }
}
