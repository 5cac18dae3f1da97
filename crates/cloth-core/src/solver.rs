//! Time stepping: the [`Solver`] holds every scratch buffer and advances a [`Cloth`] by fixed
//! substeps with the integrator chosen in its [`SimSettings`].
//!
//! Explicit Euler (eq. 8), forward-backward Euler (eq. 9) and classical RK4 (eq. 10) are here;
//! backward Euler and XPBD live in the crate's `implicit` and `xpbd` modules and use the same
//! scratch and force helpers.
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
//! No step allocates: every buffer is sized in [`Solver::new`].

use crate::capsule::Capsule;
use crate::cloth::{Cloth, ClothError, PointState};
use crate::contact::add_contact_forces;
use crate::diagnostics;
use crate::forces::{SpringSet, add_spring_forces, set_external_forces};
use crate::settings::{Integrator, InvalidSettings, SimSettings};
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

/// The time stepper of one cloth: settings, simulated time and all scratch buffers.
///
/// The solver snapshots the cloth's active springs (those with a stiffness or a dashpot, laid
/// out for the force loop) when built: after changing
/// the cloth's size, springs or spring constants, build a new one with [`Solver::new`] (or call
/// [`Solver::refresh`]). Settings may change freely between steps.
#[derive(Clone, Debug)]
pub struct Solver {
    /// Integrator, Δt and force constants; the caller may change them between steps.
    pub settings: SimSettings,
    /// Simulated time, s.
    pub(crate) time: f64,
    /// Time at which the capsules and targets passed to `step` are given (start of the frame), s.
    pub(crate) frame_start: f64,
    /// Active springs of the cloth, laid out for the force loop.
    pub(crate) springs: SpringSet,
    /// Force (N) or acceleration (m/s²) per point, one force evaluation's output.
    pub(crate) force: Vec<DVec3>,
    /// Staged positions (RK4 stages; free for other integrators), m.
    pub(crate) xs: Vec<DVec3>,
    /// Staged velocities, m/s.
    pub(crate) vs: Vec<DVec3>,
    /// Weighted sum of the stages' velocities (RK4), m/s.
    pub(crate) acc_x: Vec<DVec3>,
    /// Weighted sum of the stages' accelerations (RK4), m/s².
    pub(crate) acc_v: Vec<DVec3>,
    /// Deepest penetration seen by the last force evaluation, m.
    pub(crate) last_penetration: f64,
    /// Scratch of the backward-Euler integrator ([`crate::implicit`]).
    pub(crate) implicit: crate::implicit::ImplicitState,
    /// Scratch of the XPBD integrator ([`crate::xpbd`]).
    pub(crate) xpbd: crate::xpbd::XpbdState,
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

    /// A solver for `cloth` with `settings`, at time 0, all scratch allocated. The cloth is
    /// trusted: a spring index out of range panics in the first step ([`Solver::try_new`]
    /// checks first).
    pub fn new(settings: SimSettings, cloth: &Cloth) -> Solver {
        let n = cloth.len();
        let springs = SpringSet::new(cloth);
        let implicit = crate::implicit::ImplicitState::new(n, springs.springs.len());
        let xpbd = crate::xpbd::XpbdState::new(n, &springs);
        Solver {
            settings,
            time: 0.0,
            frame_start: 0.0,
            springs,
            force: vec![DVec3::ZERO; n],
            xs: vec![DVec3::ZERO; n],
            vs: vec![DVec3::ZERO; n],
            acc_x: vec![DVec3::ZERO; n],
            acc_v: vec![DVec3::ZERO; n],
            last_penetration: 0.0,
            implicit,
            xpbd,
        }
    }

    /// Rebuilds the spring snapshot and scratch for a changed cloth, keeping time and settings.
    pub fn refresh(&mut self, cloth: &Cloth) {
        let (settings, time, frame_start) = (self.settings, self.time, self.frame_start);
        *self = Solver::new(settings, cloth);
        self.time = time;
        self.frame_start = frame_start;
    }

    /// Gives `cloth` the masses and spring constants of `from` (same topology, see
    /// [`Cloth::adopt_constants`]) and updates the solver's spring snapshot, keeping positions,
    /// velocities, time and settings: the live edit of a fabric. A cloth of another topology is
    /// refused and nothing changes.
    pub fn adopt_constants(&mut self, cloth: &mut Cloth, from: &Cloth) -> Result<(), ClothError> {
        cloth.adopt_constants(from)?;
        self.refresh(cloth);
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
    }

    /// Makes the current time the frame start: the capsules and attached targets passed to the
    /// following [`Solver::step`] calls are taken as given now.
    pub fn begin_frame(&mut self) {
        self.frame_start = self.time;
    }

    /// One substep of `settings.dt` with the chosen integrator. `capsules` and the attached
    /// points' targets are those of the frame start (see the module doc).
    pub fn step(&mut self, cloth: &mut Cloth, capsules: &[Capsule]) {
        debug_assert_eq!(
            self.force.len(),
            cloth.len(),
            "cloth changed size: build a new Solver"
        );
        match self.settings.integrator {
            Integrator::Euler => self.step_euler(cloth, capsules, false),
            Integrator::FbEuler => self.step_euler(cloth, capsules, true),
            Integrator::Rk4 => self.step_rk4(cloth, capsules),
            Integrator::ImplicitEuler => crate::implicit::step(self, cloth, capsules),
            Integrator::Xpbd => crate::xpbd::step(self, cloth, capsules),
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
        self.frame_start = self.time;
        for _ in 0..n {
            self.step(cloth, capsules);
        }
        let tau = self.time - self.frame_start;
        let margin = self.settings.contact.margin;
        let deepest = diagnostics::max_penetration_at(cloth, capsules, margin, tau);
        StepReport {
            substeps: n,
            max_penetration_m: deepest,
            finite: diagnostics::all_finite(cloth),
        }
    }

    /// The total force on every point (N) at the cloth's current state and the solver's time,
    /// with `capsules` as given at the frame start: exactly what the integrators evaluate.
    /// Returns the solver's force buffer (no allocation).
    pub fn forces(&mut self, cloth: &Cloth, capsules: &[Capsule]) -> &[DVec3] {
        let tau = self.tau();
        self.last_penetration = eval_forces(
            &self.settings,
            &self.springs,
            cloth,
            capsules,
            self.time,
            tau,
            &cloth.pos,
            &cloth.vel,
            &mut self.force,
        );
        &self.force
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

    /// Time since the frame start, s (the τ of the current substep's start).
    pub(crate) fn tau(&self) -> f64 {
        self.time - self.frame_start
    }

    /// Explicit Euler (eq. 8) or, with `fb`, forward-backward Euler (eq. 9).
    fn step_euler(&mut self, cloth: &mut Cloth, capsules: &[Capsule], fb: bool) {
        let dt = self.settings.dt;
        let tau = self.tau();
        drive_kinematic(cloth, tau);
        self.last_penetration = eval_forces(
            &self.settings,
            &self.springs,
            cloth,
            capsules,
            self.time,
            tau,
            &cloth.pos,
            &cloth.vel,
            &mut self.force,
        );
        let Cloth {
            pos,
            vel,
            mass,
            state,
            ..
        } = cloth;
        for i in 0..pos.len() {
            if state[i] != PointState::Free {
                continue;
            }
            let a = self.force[i] / mass[i];
            if fb {
                vel[i] += a * dt;
                pos[i] += vel[i] * dt;
            } else {
                pos[i] += vel[i] * dt;
                vel[i] += a * dt;
            }
        }
        drive_kinematic(cloth, tau + dt);
    }

    /// Classical RK4 (eq. 10): four force evaluations at the staged positions, velocities and
    /// times (contact and wind included), weights 1/6, 2/6, 2/6, 1/6.
    fn step_rk4(&mut self, cloth: &mut Cloth, capsules: &[Capsule]) {
        let dt = self.settings.dt;
        let h = 0.5 * dt;
        let (t, tau) = (self.time, self.tau());
        drive_kinematic(cloth, tau);
        let n = cloth.len();

        // stage 1 at (x0, v0, t)
        let p1 = eval_forces(
            &self.settings,
            &self.springs,
            cloth,
            capsules,
            t,
            tau,
            &cloth.pos,
            &cloth.vel,
            &mut self.force,
        );
        for i in 0..n {
            let a = self.force[i] / cloth.mass[i];
            self.acc_x[i] = cloth.vel[i];
            self.acc_v[i] = a;
            self.xs[i] = cloth.pos[i] + cloth.vel[i] * h;
            self.vs[i] = cloth.vel[i] + a * h;
        }
        drive_kinematic_into(cloth, tau + h, &mut self.xs, &mut self.vs);

        // stages 2 and 3 at t + Δt/2, then the stage-4 state at t + Δt
        let mut deepest = p1;
        for (stage_dt, weight) in [(h, 2.0), (dt, 2.0)] {
            let p = eval_forces(
                &self.settings,
                &self.springs,
                cloth,
                capsules,
                t + h,
                tau + h,
                &self.xs,
                &self.vs,
                &mut self.force,
            );
            deepest = deepest.max(p);
            for i in 0..n {
                let a = self.force[i] / cloth.mass[i];
                let v = self.vs[i];
                self.acc_x[i] += v * weight;
                self.acc_v[i] += a * weight;
                self.xs[i] = cloth.pos[i] + v * stage_dt;
                self.vs[i] = cloth.vel[i] + a * stage_dt;
            }
            drive_kinematic_into(cloth, tau + stage_dt, &mut self.xs, &mut self.vs);
        }

        // stage 4 at t + Δt, and the combination
        let p4 = eval_forces(
            &self.settings,
            &self.springs,
            cloth,
            capsules,
            t + dt,
            tau + dt,
            &self.xs,
            &self.vs,
            &mut self.force,
        );
        self.last_penetration = deepest.max(p4);
        let w = dt / 6.0;
        let Cloth {
            pos,
            vel,
            mass,
            state,
            ..
        } = cloth;
        for i in 0..n {
            if state[i] != PointState::Free {
                continue;
            }
            let a = self.force[i] / mass[i];
            pos[i] += (self.acc_x[i] + self.vs[i]) * w;
            vel[i] += (self.acc_v[i] + a) * w;
        }
        drive_kinematic(cloth, tau + dt);
    }
}

/// Evaluates every force on every point at time `t` (s) with positions `pos` (m) and velocities
/// `vel` (m/s) into `out` (N): external forces (gravity, `-ρ v`, wind), springs with their
/// dashpots, and capsule contact with the capsules moved by `tau` (s, time since the frame start).
/// Returns the deepest penetration found, m. Forces on pinned and attached points are computed
/// but meaningless (the integrators ignore them).
#[allow(clippy::too_many_arguments)]
pub(crate) fn eval_forces(
    settings: &SimSettings,
    springs: &SpringSet,
    cloth: &Cloth,
    capsules: &[Capsule],
    t: f64,
    tau: f64,
    pos: &[DVec3],
    vel: &[DVec3],
    out: &mut [DVec3],
) -> f64 {
    set_external_forces(settings, &cloth.mass, vel, t, out);
    add_spring_forces(springs, pos, vel, out);
    add_contact_forces(
        &settings.contact,
        settings.dt,
        capsules,
        tau,
        pos,
        vel,
        &cloth.mass,
        &cloth.state,
        out,
    )
}

/// Puts the cloth's pinned points at rest and its attached points on their targets at `tau`
/// seconds after the frame start.
pub(crate) fn drive_kinematic(cloth: &mut Cloth, tau: f64) {
    let Cloth {
        pos,
        vel,
        state,
        target_pos,
        target_vel,
        ..
    } = cloth;
    for i in 0..pos.len() {
        match state[i] {
            PointState::Free => {}
            PointState::Pinned => vel[i] = DVec3::ZERO,
            PointState::Attached => {
                pos[i] = target_pos[i] + target_vel[i] * tau;
                vel[i] = target_vel[i];
            }
        }
    }
}

/// Like [`drive_kinematic`] but writes into staged buffers `xs`, `vs` (pinned points keep the
/// cloth's position).
pub(crate) fn drive_kinematic_into(cloth: &Cloth, tau: f64, xs: &mut [DVec3], vs: &mut [DVec3]) {
    for i in 0..xs.len() {
        match cloth.state[i] {
            PointState::Free => {}
            PointState::Pinned => {
                xs[i] = cloth.pos[i];
                vs[i] = DVec3::ZERO;
            }
            PointState::Attached => {
                xs[i] = cloth.target_pos[i] + cloth.target_vel[i] * tau;
                vs[i] = cloth.target_vel[i];
            }
        }
    }
}
