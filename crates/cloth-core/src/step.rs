//! What every integrator's substep shares: the [`StepContext`] (settings, active springs,
//! capsules, time), the force evaluation at a state ([`StepContext::eval_forces`]) and the
//! driving of pinned and attached points ([`drive_kinematic`], [`drive_kinematic_into`]).
//!
//! Below the integrators (`integrators`) and the driver ([`crate::Solver`]): it imports
//! neither.

use crate::capsule::Capsule;
use crate::cloth::{Cloth, PointState};
use crate::cloth_contact::ClothContact;
use crate::contact::{ContactInputs, add_contact_forces};
use crate::forces::{SpringSet, add_spring_forces, set_external_forces};
use crate::parallel::{self, Pool};
use crate::settings::SimSettings;
use glam::DVec3;

/// The inputs of one substep other than the cloth: settings, the solver's active springs, the
/// capsules as given at the frame start, and when the substep starts.
#[derive(Clone, Copy, Debug)]
pub(crate) struct StepContext<'a> {
    /// Integrator, Δt and force constants.
    pub(crate) settings: &'a SimSettings,
    /// The cloth's active springs, laid out for the force loop.
    pub(crate) springs: &'a SpringSet,
    /// Capsules at the frame start (moved by `tau` where they are used).
    pub(crate) capsules: &'a [Capsule],
    /// Simulated time, s.
    pub(crate) time: f64,
    /// Time since the frame start, s.
    pub(crate) tau: f64,
    /// The solver's worker threads (none: step on the caller's thread).
    pub(crate) pool: Option<&'a Pool>,
    /// Cloth-cloth contact whose repulsion the force-based integrators add to the forces
    /// (none: contact off, or XPBD, which projects it instead).
    pub(crate) cloth_contact: Option<&'a ClothContact>,
    /// This step follows the previous one of the same [`crate::Solver::advance`]: the same
    /// cloth, capsules, point states and settings (what a step keeps of its capsule contact
    /// tests, `contact::ContactClearance`, still holds).
    pub(crate) continues: bool,
    /// The next step will continue this one (see `continues`).
    pub(crate) continued: bool,
}

impl<'a> StepContext<'a> {
    /// The context at `time` (s), `tau` (s) after the frame start.
    pub(crate) fn new(
        settings: &'a SimSettings,
        springs: &'a SpringSet,
        capsules: &'a [Capsule],
        time: f64,
        tau: f64,
    ) -> Self {
        Self {
            settings,
            springs,
            capsules,
            time,
            tau,
            pool: None,
            cloth_contact: None,
            continues: false,
            continued: false,
        }
    }

    /// The same context `dt` seconds later (an integrator's stage or inner substep).
    #[inline]
    pub(crate) fn later(&self, dt: f64) -> Self {
        Self {
            time: self.time + dt,
            tau: self.tau + dt,
            ..*self
        }
    }

    /// Evaluates every force on every point at the context's time with positions `pos` (m) and
    /// velocities `vel` (m/s) into `out` (N): external forces (gravity, `-ρ v`, wind), springs
    /// with their dashpots, capsule contact with the capsules moved by `tau`, and cloth-cloth
    /// repulsion when the context has the contact (after the rest, on one thread). Forces on
    /// pinned and attached points are computed but meaningless (the integrators ignore them).
    ///
    /// With a pool the work is split over its threads (module `parallel`), bit for bit the same
    /// forces.
    pub(crate) fn eval_forces(
        &self,
        cloth: &Cloth,
        pos: &[DVec3],
        vel: &[DVec3],
        out: &mut [DVec3],
    ) {
        if let Some(pool) = self.pool {
            parallel::eval_forces(pool, self, cloth, pos, vel, out);
        } else {
            self.eval_forces_here(cloth, pos, vel, out);
        }
        if let Some(contact) = self.cloth_contact {
            contact.add_repulsion_forces(self.settings, pos, vel, out);
        }
    }

    /// [`StepContext::eval_forces`] without the repulsion, on the caller's thread.
    fn eval_forces_here(&self, cloth: &Cloth, pos: &[DVec3], vel: &[DVec3], out: &mut [DVec3]) {
        let settings = self.settings;
        set_external_forces(settings, &cloth.mass, vel, self.time, out);
        add_spring_forces(self.springs, pos, vel, out);
        add_contact_forces(
            &self.contact_inputs(pos, vel, &cloth.mass, &cloth.state),
            out,
        );
    }

    /// The capsule contact's inputs of this step for the points at `pos` (m) with velocities
    /// `vel` (m/s), masses `mass` (kg) and states `state`.
    pub(crate) fn contact_inputs(
        &self,
        pos: &'a [DVec3],
        vel: &'a [DVec3],
        mass: &'a [f64],
        state: &'a [PointState],
    ) -> ContactInputs<'a> {
        ContactInputs {
            contact: &self.settings.contact,
            dt: self.settings.dt,
            capsules: self.capsules,
            tau: self.tau,
            pos,
            vel,
            mass,
            state,
        }
    }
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
    drive_points(pos, vel, state, target_pos, target_vel, tau);
}

/// [`drive_kinematic`] on the points of the slices (one chunk of a cloth's points: their
/// positions, velocities, states and targets).
#[inline]
pub(crate) fn drive_points(
    pos: &mut [DVec3],
    vel: &mut [DVec3],
    state: &[PointState],
    target_pos: &[DVec3],
    target_vel: &[DVec3],
    tau: f64,
) {
    // 32 free points passed at once (a cloth's points are nearly all free), their states
    // compared side by side without an early exit (eight at a time with one, these two
    // passes a step were 3 % of a `drape-capsules` step)
    const CHUNK: usize = 32;
    for (c, states) in state[..pos.len()].chunks(CHUNK).enumerate() {
        if states
            .iter()
            .fold(true, |free, s| free & (*s == PointState::Free))
        {
            continue;
        }
        for (i, s) in (c * CHUNK..).zip(states) {
            match s {
                PointState::Free => {}
                PointState::Pinned => vel[i] = DVec3::ZERO,
                PointState::Attached => {
                    pos[i] = target_pos[i] + target_vel[i] * tau;
                    vel[i] = target_vel[i];
                }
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

/// A buffer of `len` points whose first point starts on a 64-byte line: the eight-point
/// blocks of the AVX-512 loops read and write it in whole cache lines (a buffer the allocator
/// put 48 bytes into a line made every 192-byte block of stores straddle four lines, and the
/// `drape-capsules` step 5 % slower).
#[derive(Debug)]
pub(crate) struct LinePoints {
    buf: Vec<DVec3>,
    start: usize,
    len: usize,
}

impl LinePoints {
    /// `len` zero points.
    pub(crate) fn new(len: usize) -> Self {
        // 24-byte points: one of eight starts at each multiple of 8 bytes into a line
        let buf = vec![DVec3::ZERO; len + 7];
        let start = (0..8)
            .find(|k| (buf.as_ptr() as usize + 24 * k).is_multiple_of(64))
            .unwrap_or(0);
        Self { buf, start, len }
    }

    /// The points.
    pub(crate) fn as_mut_slice(&mut self) -> &mut [DVec3] {
        &mut self.buf[self.start..self.start + self.len]
    }
}

impl Clone for LinePoints {
    /// A new buffer (aligned in its own allocation) with the same points.
    fn clone(&self) -> Self {
        let mut out = Self::new(self.len);
        out.as_mut_slice()
            .copy_from_slice(&self.buf[self.start..self.start + self.len]);
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn driving_moves_exactly_the_kinematic_points_wherever_they_are() {
        let n = 30;
        let mut state = vec![PointState::Free; n];
        state[3] = PointState::Pinned;
        state[8] = PointState::Attached;
        state[17] = PointState::Attached;
        state[29] = PointState::Pinned;
        let target_pos: Vec<DVec3> = (0..n).map(|i| DVec3::splat(i as f64)).collect();
        let target_vel: Vec<DVec3> = (0..n).map(|i| DVec3::new(1.0, 0.0, i as f64)).collect();
        let mut pos = vec![DVec3::splat(-1.0); n];
        let mut vel = vec![DVec3::splat(-2.0); n];
        drive_points(&mut pos, &mut vel, &state, &target_pos, &target_vel, 0.5);
        for i in 0..n {
            let (x, v) = match state[i] {
                PointState::Free => (DVec3::splat(-1.0), DVec3::splat(-2.0)),
                PointState::Pinned => (DVec3::splat(-1.0), DVec3::ZERO),
                PointState::Attached => (target_pos[i] + target_vel[i] * 0.5, target_vel[i]),
            };
            assert_eq!((pos[i], vel[i]), (x, v), "point {i}");
        }
    }

    #[test]
    fn line_points_start_on_a_line_and_clones_keep_the_points() {
        for len in [0, 1, 7, 8, 1536] {
            let mut p = LinePoints::new(len);
            assert_eq!(p.as_mut_slice().len(), len);
            assert_eq!(p.as_mut_slice().as_ptr() as usize % 64, 0, "{len} points");
            for (i, x) in p.as_mut_slice().iter_mut().enumerate() {
                *x = DVec3::splat(i as f64);
            }
            let mut q = p.clone();
            assert_eq!(q.as_mut_slice().as_ptr() as usize % 64, 0);
            assert_eq!(q.as_mut_slice(), p.as_mut_slice());
        }
    }
}
