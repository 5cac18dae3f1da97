//! Explicit (forward) Euler, eq. 8: position and velocity both advanced from the old state,
//! and the step skeleton it shares with forward-backward Euler ([`super::fb_euler`]).

use crate::cloth::{Cloth, PointState};
use crate::parallel::force_chunk;
use crate::step::{StepContext, drive_kinematic, drive_points};
use glam::DVec3;
use rayon::prelude::*;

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
        one_evaluation_step(&mut self.force, ctx, cloth, |x, v, f, m, state, dt| {
            update_free(x, v, f, m, state, dt, |x, v, a, dt| {
                *x += *v * dt;
                *v += a * dt;
            })
        });
    }
}

/// Points from which a force-based step with one evaluation runs on the solver's pool; below,
/// on the calling thread (the same bits either way): a step of 2,048 points is about 45 µs,
/// too short to share. Chosen, not yet measured idle (docs/integrators.md, session 7).
pub(crate) const POOL_MIN_POINTS: usize = 4096;

/// The update of the free points of one chunk: `(pos, vel, force, mass, state, Δt)`, the
/// chunk's slices of each (the first point of a chunk is a multiple of eight).
pub(super) type ChunkUpdate = fn(&mut [DVec3], &mut [DVec3], &[DVec3], &[f64], &[PointState], f64);

/// A step with one force evaluation at the start state: drives the kinematic points to the
/// step start, evaluates the forces into `force`, applies `update` to the free points chunk
/// by chunk, and drives the kinematic points to the step end. On the solver's pool (from
/// [`POOL_MIN_POINTS`] points) the whole step is one visit to the pool: the drives, the
/// force evaluation and the update all split by chunks of points, the same bits.
#[inline(always)]
pub(super) fn one_evaluation_step(
    force: &mut [DVec3],
    ctx: &StepContext,
    cloth: &mut Cloth,
    update: ChunkUpdate,
) {
    let dt = ctx.settings.dt;
    let Some(pool) = ctx.pool.filter(|_| cloth.len() >= POOL_MIN_POINTS) else {
        let ctx = StepContext { pool: None, ..*ctx };
        drive_kinematic(cloth, ctx.tau);
        ctx.eval_forces(cloth, &cloth.pos, &cloth.vel, force);
        let (pos, vel, mass, state) = cloth.motion_mut();
        update(pos, vel, force, mass, state, dt);
        drive_kinematic(cloth, ctx.tau + dt);
        return;
    };
    let c = force_chunk(pool, cloth.len());
    pool.install(|| {
        update_and_drive(cloth, c, ctx.tau, None);
        ctx.eval_forces(cloth, &cloth.pos, &cloth.vel, force);
        // the update and the drive to the step end touch disjoint points (free, kinematic)
        update_and_drive(cloth, c, ctx.tau + dt, Some((update, force, dt)));
    });
}

/// On the pool, each chunk of `c` points of `cloth` (`k * c..`): the update of its free points
/// (when given: `(update, force, Δt)`), then its kinematic points driven to `tau`.
pub(super) fn update_and_drive(
    cloth: &mut Cloth,
    c: usize,
    tau: f64,
    update: Option<(ChunkUpdate, &[DVec3], f64)>,
) {
    let p = cloth.points_mut();
    p.pos
        .par_chunks_mut(c)
        .zip(p.vel.par_chunks_mut(c))
        .enumerate()
        .for_each(|(k, (x, v))| {
            let r = k * c..k * c + x.len();
            let state = &p.state[r.clone()];
            if let Some((update, force, dt)) = update {
                update(x, v, &force[r.clone()], &p.mass[r.clone()], state, dt);
            }
            let (target_pos, target_vel) = (&p.targets.0[r.clone()], &p.targets.1[r]);
            drive_points(x, v, state, target_pos, target_vel, tau);
        });
}

/// The scalar update of the free points of a chunk with `update(x, v, a, Δt)`.
#[inline(always)]
pub(super) fn update_free(
    pos: &mut [DVec3],
    vel: &mut [DVec3],
    force: &[DVec3],
    mass: &[f64],
    state: &[PointState],
    dt: f64,
    update: impl Fn(&mut DVec3, &mut DVec3, DVec3, f64),
) {
    for i in 0..pos.len() {
        if state[i] != PointState::Free {
            continue;
        }
        let a = force[i] / mass[i];
        update(&mut pos[i], &mut vel[i], a, dt);
    }
}
