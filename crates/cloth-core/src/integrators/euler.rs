//! Explicit (forward) Euler, eq. 8: position and velocity both advanced from the old state,
//! and the step skeleton it shares with forward-backward Euler ([`super::fb_euler`]).

use crate::cloth::{Cloth, PointState};
use crate::forces::SpringSet;
use crate::step::{StepContext, drive_kinematic};
use glam::DVec3;
use rayon::prelude::*;

/// Scratch of explicit Euler: one force evaluation's output.
#[derive(Clone, Debug)]
pub(crate) struct Euler {
    /// Force per point, N.
    force: Vec<DVec3>,
    /// Force per active spring, N (the scratch of the force evaluation on several threads).
    spring_force: Vec<DVec3>,
}

impl Euler {
    /// Scratch for a cloth of `points` points and the solver's active `springs`.
    pub(crate) fn new(points: usize, springs: &SpringSet) -> Self {
        Self {
            force: vec![DVec3::ZERO; points],
            spring_force: vec![DVec3::ZERO; springs.springs.len()],
        }
    }

    /// New spring constants on the same points: the per-spring scratch fits `springs`.
    pub(crate) fn respring(&mut self, springs: &SpringSet) {
        self.spring_force.resize(springs.springs.len(), DVec3::ZERO);
    }

    /// `x += v Δt`, then `v += a Δt`.
    pub(crate) fn step(&mut self, ctx: &StepContext, cloth: &mut Cloth) {
        one_evaluation_step(
            &mut self.force,
            &mut self.spring_force,
            ctx,
            cloth,
            |x, v, a, dt| {
                *x += *v * dt;
                *v += a * dt;
            },
        );
    }
}

/// A step with one force evaluation at the start state: drives the kinematic points to the
/// step start, evaluates the forces into `force` (`spring_force` is the evaluation's
/// per-spring scratch), applies `update(x, v, a, Δt)` to every free
/// point, and drives the kinematic points to the step end.
#[inline(always)]
pub(super) fn one_evaluation_step(
    force: &mut [DVec3],
    spring_force: &mut [DVec3],
    ctx: &StepContext,
    cloth: &mut Cloth,
    update: impl Fn(&mut DVec3, &mut DVec3, DVec3, f64) + Sync,
) {
    let dt = ctx.settings.dt;
    drive_kinematic(cloth, ctx.tau);
    ctx.eval_forces(cloth, &cloth.pos, &cloth.vel, force, spring_force);
    let (pos, vel, mass, state) = cloth.motion_mut();
    let force = &*force;
    let update_range = |first: usize, pos: &mut [DVec3], vel: &mut [DVec3]| {
        for k in 0..pos.len() {
            let i = first + k;
            if state[i] != PointState::Free {
                continue;
            }
            let a = force[i] / mass[i];
            update(&mut pos[k], &mut vel[k], a, dt);
        }
    };
    match ctx.pool {
        Some(pool) => pool.install(|| {
            let c = pool.chunk(pos.len(), 512);
            pos.par_chunks_mut(c)
                .zip(vel.par_chunks_mut(c))
                .enumerate()
                .for_each(|(k, (x, v))| update_range(k * c, x, v));
        }),
        None => update_range(0, pos, vel),
    }
    drive_kinematic(cloth, ctx.tau + dt);
}
