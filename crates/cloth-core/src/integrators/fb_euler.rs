//! Forward-backward (semi-implicit, symplectic) Euler, eq. 9: the velocity first, then the
//! position with the new velocity.

use super::euler::one_evaluation_step;
use crate::cloth::Cloth;
use crate::step::StepContext;
use glam::DVec3;

/// Scratch of forward-backward Euler: one force evaluation's output.
#[derive(Clone, Debug)]
pub(crate) struct FbEuler {
    /// Force per point, N.
    force: Vec<DVec3>,
}

impl FbEuler {
    /// Scratch for a cloth of `points` points.
    pub(crate) fn new(points: usize) -> Self {
        Self {
            force: vec![DVec3::ZERO; points],
        }
    }

    /// `v += a Δt`, then `x += v Δt`.
    pub(crate) fn step(&mut self, ctx: &StepContext, cloth: &mut Cloth) {
        one_evaluation_step(&mut self.force, ctx, cloth, |x, v, a, dt| {
            *v += a * dt;
            *x += *v * dt;
        });
    }
}
