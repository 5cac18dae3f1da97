//! Time stepping: the [`Solver`] holds the chosen integrator's state and advances a [`Cloth`]
//! by fixed substeps with the integrator chosen in its [`SimSettings`].
//!
//! The integrators themselves (explicit Euler, eq. 8; forward-backward Euler, eq. 9; classical
//! RK4, eq. 10; backward Euler; XPBD) live in the crate's `integrators` module, one file each,
//! and share the force evaluation and kinematic driving of its `step` module.
//!
//! ## Time, capsules and attached points within a frame
//! [`Solver::advance`] takes the capsules and the attached points' targets as they are at the
//! start of the frame and moves them linearly over it: capsule end points by their velocities
//! ([`Capsule::advanced`]), attached points to `target_pos + target_vel τ`, τ measured from the
//! start of the advance (the *frame start*). [`Solver::step`] alone measures τ from the last frame
//! start (the start of the last `advance`, the last [`Solver::set_time`] or
//! [`Solver::begin_frame`]): a caller that steps by hand and passes fresh capsules every substep
//! calls `begin_frame` before each step, so they are not moved twice.
//!
//! No step allocates: the integrator's buffers are sized in [`Solver::new`] (and when
//! `settings.integrator` names another method, in the first step after the change).

use crate::capsule::Capsule;
use crate::cloth::{Cloth, ClothError};
use crate::cloth_contact::{ClothContact, SelfContactTiming};
use crate::diagnostics;
use crate::forces::{SpringSet, add_spring_forces};
use crate::integrators::{IntegratorState, steps_on_pool};
use crate::parallel::{self, Pool};
use crate::settings::{Integrator, InvalidSettings, SimSettings};
use crate::step::StepContext;
use glam::DVec3;

/// What an [`Solver::advance`] did.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct StepReport {
    /// Substeps taken.
    pub substeps: usize,
    /// Deepest penetration of any point into any capsule (grown by the contact margin) at the
    /// end of the advance, m.
    pub max_penetration_m: f64,
    /// False when a position or velocity became NaN or infinite.
    pub finite: bool,
}

/// The time stepper of one cloth: settings, simulated time, the cloth's active springs and
/// the chosen integrator's buffers.
///
/// The solver snapshots the cloth's active springs (those with a stiffness or a dashpot, laid
/// out for the force loop) when built: after changing the cloth's size or springs, build a new
/// one with [`Solver::new`] (or call [`Solver::refresh`]); after changing only masses and spring
/// constants, call [`Solver::adopt_constants`]. Settings, the integrator included, may change
/// freely between steps.
#[derive(Clone, Debug)]
pub struct Solver {
    /// Integrator, Δt and force constants; the caller may change them between steps.
    pub settings: SimSettings,
    /// Simulated time, s.
    pub(crate) time: f64,
    /// Time at which the capsules and targets passed to `step` are given (start of the frame), s.
    pub(crate) frame_start: f64,
    /// Points of the cloth the solver was built for.
    pub(crate) points: usize,
    /// Active springs of the cloth, laid out for the force loop.
    pub(crate) springs: SpringSet,
    /// The buffers of the integrator last stepped with (rebuilt when `settings.integrator`
    /// names another).
    pub(crate) state: IntegratorState,
    /// The output of [`Solver::forces`], N (empty until its first call).
    forces: Vec<DVec3>,
    /// Cloth-cloth contact over the triangles of [`Solver::set_contact_mesh`] (none until
    /// then).
    pub(crate) cloth_contact: Option<ClothContact>,
    /// The worker threads of [`Solver::set_threads`] (none: the caller's thread steps).
    pool: Option<Pool>,
}

/// Why [`Solver::try_new`] refused a cloth or settings.
#[derive(Clone, Debug, PartialEq)]
pub enum SolverError {
    /// The cloth is inconsistent.
    Cloth(ClothError),
    /// A setting is out of range.
    Settings(InvalidSettings),
}

impl std::fmt::Display for SolverError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Cloth(e) => write!(f, "invalid cloth: {e}"),
            Self::Settings(e) => e.fmt(f),
        }
    }
}

impl std::error::Error for SolverError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            Self::Cloth(e) => Some(e),
            Self::Settings(e) => Some(e),
        }
    }
}

impl Solver {
    /// Like [`Solver::new`], after checking the cloth ([`Cloth::validate`]) and the settings
    /// ([`SimSettings::validate`]): for cloths and settings from outside (files, user input).
    pub fn try_new(settings: SimSettings, cloth: &Cloth) -> Result<Solver, SolverError> {
        cloth.validate().map_err(SolverError::Cloth)?;
        settings.validate().map_err(SolverError::Settings)?;
        Ok(Solver::new(settings, cloth))
    }

    /// A solver for `cloth` with `settings`, at time 0, the integrator's buffers allocated.
    /// The cloth is trusted: a spring index out of range panics in the first step
    /// ([`Solver::try_new`] checks first).
    pub fn new(settings: SimSettings, cloth: &Cloth) -> Solver {
        let points = cloth.len();
        let springs = SpringSet::new(cloth);
        let state = IntegratorState::new(settings.integrator, points, &springs);
        Solver {
            settings,
            time: 0.0,
            frame_start: 0.0,
            points,
            springs,
            state,
            forces: Vec::new(),
            cloth_contact: None,
            pool: None,
        }
    }

    /// Steps on `threads` threads from now on (1, the default: on the caller's thread). The
    /// pool is built here, once, and kept for every step; the results are bit-identical for
    /// any thread count. Forward, explicit and RK4 Euler split their force evaluations and
    /// one-iteration XPBD its substeps (from 2,048 points), each frame of [`Solver::advance`]
    /// in one visit to the pool; backward Euler steps on one thread whatever the count. If the
    /// system refuses to start the threads the solver steps on one ([`Solver::threads`] says
    /// so).
    pub fn set_threads(&mut self, threads: usize) {
        if threads.max(1) != self.threads() {
            self.pool = Pool::new(threads);
        }
    }

    /// Threads the solver steps on.
    pub fn threads(&self) -> usize {
        self.pool.as_ref().map_or(1, Pool::threads)
    }

    /// Gives the solver the cloth's triangles for cloth-cloth contact
    /// ([`SimSettings::self_contact`]): those of every sheet of the cloth, so that the sheets
    /// keep apart from themselves and from each other. An empty list turns the contact off. A
    /// triangle naming a point outside the cloth, or one point twice, is refused and nothing
    /// changes.
    pub fn set_contact_mesh(&mut self, triangles: &[[u32; 3]]) -> Result<(), ClothError> {
        self.cloth_contact = if triangles.is_empty() {
            None
        } else {
            Some(ClothContact::new(self.points, triangles)?)
        };
        Ok(())
    }

    /// Time spent in cloth-cloth contact and the last frame's candidate counts (`None` without
    /// a contact mesh).
    pub fn self_contact_timing(&self) -> Option<SelfContactTiming> {
        self.cloth_contact.as_ref().map(ClothContact::timing)
    }

    /// Rebuilds the spring snapshot and the integrator's buffers for a changed cloth (another
    /// size or other springs), keeping time and settings.
    pub fn refresh(&mut self, cloth: &Cloth) {
        let (settings, time, frame_start) = (self.settings, self.time, self.frame_start);
        let contact = self.cloth_contact.take();
        let pool = self.pool.take();
        *self = Solver::new(settings, cloth);
        self.pool = pool;
        self.time = time;
        self.frame_start = frame_start;
        self.cloth_contact = contact.filter(|_| cloth.len() == self.points);
    }

    /// Gives `cloth` the masses and spring constants of `from` (same topology, see
    /// [`Cloth::adopt_constants`]) and updates what depends on them: the spring snapshot and
    /// the integrator's spring and mass data. Positions, velocities, time, settings and the
    /// point buffers stay: the live edit of a fabric. Stepping on gives the same result, bit
    /// for bit, as a fresh solver for the edited cloth at the same time. A cloth of another
    /// topology is refused and nothing changes.
    pub fn adopt_constants(&mut self, cloth: &mut Cloth, from: &Cloth) -> Result<(), ClothError> {
        cloth.adopt_constants(from)?;
        self.springs = SpringSet::new(cloth);
        self.state.respring(&self.springs);
        Ok(())
    }

    /// Simulated time, s.
    pub fn time(&self) -> f64 {
        self.time
    }

    /// Sets the simulated time (s); it also becomes the frame start for [`Solver::step`].
    pub fn set_time(&mut self, t: f64) {
        self.time = t;
        self.frame_start = t;
        self.forget_frame_end_crossings();
    }

    /// Makes the current time the frame start: the capsules and attached targets passed to the
    /// following [`Solver::step`] calls are taken as given now.
    pub fn begin_frame(&mut self) {
        self.frame_start = self.time;
    }

    /// One substep of `settings.dt` with the chosen integrator. `capsules` and the attached
    /// points' targets are those of the frame start (see the module doc).
    pub fn step(&mut self, cloth: &mut Cloth, capsules: &[Capsule]) {
        self.step_in_run(cloth, capsules, false, false);
    }

    /// [`Solver::step`] as one of a run of steps with the same cloth, capsules, states and
    /// settings ([`Solver::advance`]'s): `continues` when it follows the run's previous step,
    /// `continued` when another follows (what the integrator may keep between them).
    fn step_in_run(
        &mut self,
        cloth: &mut Cloth,
        capsules: &[Capsule],
        continues: bool,
        continued: bool,
    ) {
        debug_assert_eq!(
            self.points,
            cloth.len(),
            "cloth changed size: build a new Solver"
        );
        if self.state.integrator() != self.settings.integrator {
            self.state = IntegratorState::new(self.settings.integrator, self.points, &self.springs);
        }
        let contact_on = self.settings.self_contact.enabled;
        let force_based = self.settings.integrator != Integrator::Xpbd;
        if contact_on
            && force_based
            && let Some(c) = &mut self.cloth_contact
        {
            c.before_step(cloth);
        }
        let (mut ctx, state, _, mut contact) = self.split(capsules);
        (ctx.continues, ctx.continued) = (continues, continued);
        if force_based {
            // their part of the contact in the step: the repulsion force
            ctx.cloth_contact = contact.take().map(|c| &*c);
        }
        state.step(&ctx, cloth, contact);
        if contact_on
            && force_based
            && let Some(c) = &mut self.cloth_contact
        {
            c.after_step(cloth, &self.settings.self_contact);
        }
        self.time += self.settings.dt;
    }

    /// Advances by `duration` seconds in `n = max(1, round(duration / dt))` substeps of
    /// `settings.dt`, with `capsules` and the attached targets given at the start and moved
    /// linearly within (see the module doc).
    ///
    /// Settings that [`SimSettings::validate`] rejects (e.g. `dt <= 0`) or a non-finite
    /// `duration` take no step and report `substeps: 0`.
    pub fn advance(
        &mut self,
        cloth: &mut Cloth,
        capsules: &[Capsule],
        duration: f64,
    ) -> StepReport {
        let dt = self.settings.dt;
        if self.settings.validate().is_err() || !duration.is_finite() {
            return StepReport {
                substeps: 0,
                max_penetration_m: diagnostics::max_penetration(
                    cloth,
                    capsules,
                    self.settings.contact.margin,
                ),
                finite: diagnostics::all_finite(cloth),
            };
        }
        let n = ((duration / dt).round() as usize).max(1);
        // a frame whose steps use the pool is one visit to it: the caller's thread sleeps and
        // is woken once a frame, not once a step (FB Euler: 32 a frame at 1/1920 s), and the
        // frame-end figures are split over the pool too
        let pool = self
            .pool
            .clone()
            .filter(|_| steps_on_pool(self.settings.integrator, self.points));
        let frame = |solver: &mut Self, cloth: &mut Cloth| {
            solver.frame_start = solver.time;
            solver.check_tangles(cloth, true);
            for i in 0..n {
                solver.step_in_run(cloth, capsules, i > 0, i + 1 < n);
            }
            solver.check_tangles(cloth, false);
            let tau = solver.time - solver.frame_start;
            let margin = solver.settings.contact.margin;
            let (deepest, finite) =
                parallel::frame_end(pool.as_ref(), capsules, margin, tau, cloth);
            StepReport {
                substeps: n,
                max_penetration_m: deepest,
                finite,
            }
        };
        match &pool {
            Some(p) => p.install(|| frame(self, cloth)),
            None => frame(self, cloth),
        }
    }

    /// The cloth-cloth contact's check for crossings to untangle (once a frame, at its end;
    /// with `first_only` at the start of the first frame), when the contact is on.
    fn check_tangles(&mut self, cloth: &Cloth, first_only: bool) {
        let s = &self.settings;
        let substep = match s.integrator {
            Integrator::Xpbd => s.dt / f64::from(s.xpbd.substeps(s.dt)),
            _ => s.dt,
        };
        if s.self_contact.enabled
            && let Some(c) = &mut self.cloth_contact
        {
            let frame_end = (!first_only).then_some(self.time);
            c.check_tangles(&cloth.pos, substep, first_only, frame_end);
        }
    }

    /// The crossing triangle pairs of the contact mesh at the end of the last
    /// [`Solver::advance`], counted by the contact's untangling check (the count of
    /// [`crate::SelfIntersections`] over those triangles, without counting again); `None` when
    /// the contact is off, the solver has no contact mesh, or its time was set since.
    pub fn frame_end_crossings(&self) -> Option<usize> {
        let c = self.cloth_contact.as_ref()?;
        if !self.settings.self_contact.enabled {
            return None;
        }
        c.frame_end_crossings(self.time)
    }

    /// After the cloth was put elsewhere: the frame end's crossing count no longer holds.
    pub(crate) fn forget_frame_end_crossings(&mut self) {
        if let Some(c) = &mut self.cloth_contact {
            c.forget_frame_end();
        }
    }

    /// The total force on every point (N) at the cloth's current state and the solver's time,
    /// with `capsules` as given at the frame start: exactly what the integrators evaluate.
    /// Returns the solver's force buffer (allocated by the first call, reused after).
    pub fn forces(&mut self, cloth: &Cloth, capsules: &[Capsule]) -> &[DVec3] {
        let (mut ctx, _, out, _) = self.split(capsules);
        ctx.pool = None; // one evaluation: not worth waking the pool
        out.resize(cloth.len(), DVec3::ZERO);
        ctx.eval_forces(cloth, &cloth.pos, &cloth.vel, out);
        out
    }

    /// Adds the spring forces alone (N, eq. 1 and the dashpots) of the solver's active springs
    /// at positions `pos` (m) and velocities `vel` (m/s) into `out`: the hot loop, public so
    /// that benchmarks can time it. All three slices must have one entry per point.
    pub fn add_spring_forces(&self, pos: &[DVec3], vel: &[DVec3], out: &mut [DVec3]) {
        add_spring_forces(&self.springs, pos, vel, out);
    }

    /// Number of springs in the force loop (springs with `k = 0` and no dashpot are dropped).
    pub fn active_springs(&self) -> usize {
        self.springs.springs.len()
    }

    /// The context of a substep from now with `capsules`, beside the integrator's state, the
    /// force buffer of [`Solver::forces`] and the cloth-cloth contact when it is on (one
    /// borrow of the solver, split).
    fn split<'s: 'c, 'c>(
        &'s mut self,
        capsules: &'c [Capsule],
    ) -> (
        StepContext<'c>,
        &'s mut IntegratorState,
        &'s mut Vec<DVec3>,
        Option<&'s mut ClothContact>,
    ) {
        let tau = self.time - self.frame_start;
        let mut ctx = StepContext::new(&self.settings, &self.springs, capsules, self.time, tau);
        let contact = if self.settings.self_contact.enabled {
            self.cloth_contact.as_mut()
        } else {
            None
        };
        ctx.pool = self.pool.as_ref();
        (ctx, &mut self.state, &mut self.forces, contact)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenes;
    use crate::settings::Integrator;

    /// The tube of [`scenes::pau_tube`] with another fabric: heavier points, stiffer springs,
    /// stronger dashpots, one spring without stiffness or dashpot (it leaves the force loop).
    fn other_fabric() -> Cloth {
        let (mut from, _, _) = scenes::pau_tube(48, 12, 0.03);
        from.scale_stiffness(3.0);
        for m in &mut from.mass {
            *m *= 1.5;
        }
        for s in &mut from.springs {
            s.damping *= 2.0;
        }
        from.springs[5].stiffness = 0.0;
        from.springs[5].damping = 0.0;
        from
    }

    #[test]
    fn a_fabric_edit_changes_only_the_constants_and_steps_like_a_fresh_solver() {
        for integrator in Integrator::ALL {
            let (mut cloth, mut settings, capsules) = scenes::pau_tube(48, 12, 0.03);
            settings.integrator = integrator;
            if matches!(integrator, Integrator::ImplicitEuler | Integrator::Xpbd) {
                settings.dt = 1.0 / 240.0;
            }
            let mut solver = Solver::new(settings, &cloth);
            for _ in 0..6 {
                assert!(solver.advance(&mut cloth, &capsules, 1.0 / 60.0).finite);
            }
            let before = cloth.clone();
            let time = solver.time();
            let from = other_fabric();
            solver.adopt_constants(&mut cloth, &from).unwrap();

            // motion, time and topology kept; masses and constants are the new fabric's
            assert_eq!(cloth.positions(), before.positions(), "{integrator}");
            assert_eq!(cloth.velocities(), before.velocities(), "{integrator}");
            assert_eq!(cloth.states(), before.states());
            assert_eq!(cloth.target_positions(), before.target_positions());
            assert_eq!(cloth.target_velocities(), before.target_velocities());
            assert!(cloth.same_topology(&before));
            assert_eq!(solver.time(), time);
            assert_eq!(cloth.masses(), from.masses());
            assert_eq!(cloth.springs(), from.springs());
            assert_ne!(cloth.masses(), before.masses());
            assert_eq!(solver.active_springs(), cloth.springs().len() - 1);

            // stepping on equals a fresh solver for the edited cloth, bit for bit
            let mut fresh_cloth = cloth.clone();
            let mut fresh = Solver::new(settings, &fresh_cloth);
            fresh.set_time(time);
            for _ in 0..6 {
                solver.advance(&mut cloth, &capsules, 1.0 / 60.0);
                fresh.advance(&mut fresh_cloth, &capsules, 1.0 / 60.0);
            }
            assert_eq!(cloth.positions(), fresh_cloth.positions(), "{integrator}");
            assert_eq!(cloth.velocities(), fresh_cloth.velocities(), "{integrator}");
            assert_eq!(solver.time(), fresh.time());
            assert_ne!(cloth.positions(), before.positions(), "the cloth moved on");
        }
    }

    #[test]
    fn a_cloth_of_another_topology_is_refused_and_nothing_changes() {
        let (mut cloth, settings, capsules) = scenes::pau_tube(48, 12, 0.03);
        let mut solver = Solver::new(settings, &cloth);
        solver.advance(&mut cloth, &capsules, 1.0 / 60.0);
        let before = cloth.clone();
        let (other, _, _) = scenes::pau_tube(48, 13, 0.03);
        assert_eq!(
            solver.adopt_constants(&mut cloth, &other),
            Err(ClothError::TopologyMismatch)
        );
        assert_eq!(cloth.masses(), before.masses());
        assert_eq!(cloth.springs(), before.springs());
    }

    #[test]
    fn every_integrator_gives_the_same_bits_on_one_two_and_three_threads() {
        // the tubes: attached waist, dashpots, capsules (the large one in XPBD's tiles); the
        // drape: pinned corners and contact with friction
        let scenes: [(Cloth, SimSettings, Vec<Capsule>); 3] = [
            scenes::pau_tube(48, 12, 0.03),
            scenes::drape_capsules(24, 12),
            scenes::pau_tube(160, 34, 0.02),
        ];
        for (cloth0, mut settings, capsules) in scenes {
            for integrator in Integrator::ALL {
                settings.integrator = integrator;
                if matches!(integrator, Integrator::ImplicitEuler | Integrator::Xpbd) {
                    settings.dt = 1.0 / 240.0;
                }
                let mut runs = Vec::new();
                for threads in [1, 2, 3] {
                    let mut cloth = cloth0.clone();
                    let mut solver = Solver::new(settings, &cloth);
                    solver.set_threads(threads);
                    assert_eq!(solver.threads(), threads);
                    for _ in 0..5 {
                        assert!(solver.advance(&mut cloth, &capsules, 1.0 / 60.0).finite);
                    }
                    runs.push(cloth);
                }
                assert_ne!(
                    runs[0].positions(),
                    cloth0.positions(),
                    "{integrator} moved"
                );
                for (threads, cloth) in [2, 3].iter().zip(&runs[1..]) {
                    assert_eq!(
                        cloth.positions(),
                        runs[0].positions(),
                        "{integrator} on {threads} threads"
                    );
                    assert_eq!(cloth.velocities(), runs[0].velocities(), "{integrator}");
                }
            }
        }
    }

    #[test]
    fn the_thread_count_survives_a_refresh_and_one_thread_drops_the_pool() {
        let (cloth, settings, _) = scenes::drape_capsules(12, 6);
        let mut solver = Solver::new(settings, &cloth);
        assert_eq!(solver.threads(), 1);
        solver.set_threads(2);
        solver.refresh(&cloth);
        assert_eq!(solver.threads(), 2);
        solver.set_threads(0);
        assert_eq!(solver.threads(), 1);
    }

    #[test]
    fn switching_the_integrator_between_steps_rebuilds_its_state() {
        let (mut cloth, settings, capsules) = scenes::drape_capsules(12, 6);
        let mut solver = Solver::new(settings, &cloth);
        for integrator in Integrator::ALL {
            solver.settings.integrator = integrator;
            solver.advance(&mut cloth, &capsules, 1.0 / 60.0);
            assert_eq!(solver.state.integrator(), integrator);
        }
        assert!(crate::diagnostics::all_finite(&cloth));
    }
}
