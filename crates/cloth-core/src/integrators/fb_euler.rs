//! Forward-backward (semi-implicit, symplectic) Euler, eq. 9: the velocity first, then the
//! position with the new velocity.

use super::euler::one_evaluation_step;
use crate::cloth::Cloth;
use crate::forces::SpringSet;
use crate::step::StepContext;
use glam::DVec3;

/// Scratch of forward-backward Euler: one force evaluation's output.
#[derive(Clone, Debug)]
pub(crate) struct FbEuler {
    /// Force per point, N.
    force: Vec<DVec3>,
    /// Force per active spring, N (the scratch of the force evaluation on several threads).
    spring_force: Vec<DVec3>,
}

impl FbEuler {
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

    /// `v += a Δt`, then `x += v Δt`.
    pub(crate) fn step(&mut self, ctx: &StepContext, cloth: &mut Cloth) {
        one_evaluation_step(
            &mut self.force,
            &mut self.spring_force,
            ctx,
            cloth,
            |x, v, a, dt| {
                *v += a * dt;
                *x += *v * dt;
            },
        );
    }
}
