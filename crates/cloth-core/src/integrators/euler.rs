//! Explicit (forward) Euler, eq. 8: position and velocity both advanced from the old state,
//! and the step skeleton it shares with forward-backward Euler ([`super::fb_euler`]).

use crate::cloth::{Cloth, PointState};
use crate::step::{StepContext, drive_kinematic};
use glam::DVec3;

/// Scratch of explicit Euler: one force evaluation's output.
#[derive(Clone, Debug)]
pub(crate) struct Euler {
    /// Force per point, N.
    force: Vec<DVec3>,
}

impl Euler {
    /// Scratch for a cloth of `points` points.
    pub(crate) fn new(points: usize) -> Self {
        Self {
            force: vec![DVec3::ZERO; points],
        }
    }

    /// `x += v Δt`, then `v += a Δt`.
    pub(crate) fn step(&mut self, ctx: &StepContext, cloth: &mut Cloth) {
        one_evaluation_step(&mut self.force, ctx, cloth, |x, v, a, dt| {
            *x += *v * dt;
            *v += a * dt;
        });
    }
}

/// A step with one force evaluation at the start state: drives the kinematic points to the
/// step start, evaluates the forces into `force`, applies `update(x, v, a, Δt)` to every free
/// point, and drives the kinematic points to the step end.
#[inline(always)]
pub(super) fn one_evaluation_step(
    force: &mut [DVec3],
    ctx: &StepContext,
    cloth: &mut Cloth,
    update: impl Fn(&mut DVec3, &mut DVec3, DVec3, f64),
) {
    let dt = ctx.settings.dt;
    drive_kinematic(cloth, ctx.tau);
    ctx.eval_forces(cloth, &cloth.pos, &cloth.vel, force);
    let (pos, vel, mass, state) = cloth.motion_mut();
    for i in 0..pos.len() {
        if state[i] != PointState::Free {
            continue;
        }
        let a = force[i] / mass[i];
        update(&mut pos[i], &mut vel[i], a, dt);
    }
    drive_kinematic(cloth, ctx.tau + dt);
}
