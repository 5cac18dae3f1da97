//! The time integrators, one file each, each owning the buffers it steps with:
//! explicit Euler (eq. 8, [`euler`]), forward-backward Euler (eq. 9, [`fb_euler`]), classical
//! RK4 (eq. 10, [`rk4`]), backward Euler ([`implicit`]) and XPBD ([`xpbd`]).
//!
//! [`IntegratorState`] is the one a [`crate::Solver`] holds: only the chosen method's buffers
//! are allocated. A new method is a new file here, a variant of [`IntegratorState`] and of
//! [`crate::Integrator`]; what the methods share (the force evaluation, the driving of pinned and
//! attached points) is in the crate's `step` module, below this one.

mod euler;
mod fb_euler;
mod implicit;
mod rk4;
mod xpbd;
mod xpbd_sweep_wide;
mod xpbd_team;
mod xpbd_tiles;

use crate::cloth::Cloth;
use crate::cloth_contact::ClothContact;
use crate::forces::SpringSet;
use crate::settings::Integrator;
use crate::step::StepContext;

/// Whether a step of `integrator` on a cloth of `points` points uses the solver's pool (when
/// it has one): FB and explicit Euler from [`euler::POOL_MIN_POINTS`] points, RK4 always (its
/// force evaluations), XPBD on a cloth of two tiles or more, backward Euler never.
pub(crate) fn steps_on_pool(integrator: Integrator, points: usize) -> bool {
    match integrator {
        Integrator::Euler | Integrator::FbEuler => points >= euler::POOL_MIN_POINTS,
        Integrator::Rk4 => true,
        Integrator::ImplicitEuler => false,
        Integrator::Xpbd => points >= xpbd_tiles::MIN_TILED_POINTS,
    }
}

/// The state of the chosen integrator: its scratch buffers, sized for one cloth.
#[derive(Clone, Debug)]
pub(crate) enum IntegratorState {
    Euler(euler::Euler),
    FbEuler(fb_euler::FbEuler),
    Rk4(rk4::Rk4),
    ImplicitEuler(implicit::ImplicitState),
    Xpbd(xpbd::XpbdState),
}

impl IntegratorState {
    /// The buffers of `integrator` for a cloth of `points` points and active `springs`.
    pub(crate) fn new(integrator: Integrator, points: usize, springs: &SpringSet) -> Self {
        match integrator {
            Integrator::Euler => Self::Euler(euler::Euler::new(points)),
            Integrator::FbEuler => Self::FbEuler(fb_euler::FbEuler::new(points)),
            Integrator::Rk4 => Self::Rk4(rk4::Rk4::new(points)),
            Integrator::ImplicitEuler => {
                Self::ImplicitEuler(implicit::ImplicitState::new(points, springs.springs.len()))
            }
            Integrator::Xpbd => Self::Xpbd(xpbd::XpbdState::new(points, springs)),
        }
    }

    /// The method these buffers belong to.
    pub(crate) fn integrator(&self) -> Integrator {
        match self {
            Self::Euler(_) => Integrator::Euler,
            Self::FbEuler(_) => Integrator::FbEuler,
            Self::Rk4(_) => Integrator::Rk4,
            Self::ImplicitEuler(_) => Integrator::ImplicitEuler,
            Self::Xpbd(_) => Integrator::Xpbd,
        }
    }

    /// One step of `ctx.settings.dt` from `ctx.time`; XPBD projects the cloth-cloth `contact`
    /// in its substeps (the force-based integrators' is taken around their step by the solver).
    pub(crate) fn step(
        &mut self,
        ctx: &StepContext,
        cloth: &mut Cloth,
        contact: Option<&mut ClothContact>,
    ) {
        match self {
            Self::Euler(s) => s.step(ctx, cloth),
            Self::FbEuler(s) => s.step(ctx, cloth),
            Self::Rk4(s) => s.step(ctx, cloth),
            Self::ImplicitEuler(s) => s.step(ctx, cloth),
            Self::Xpbd(s) => s.step(ctx, cloth, contact),
        }
    }

    /// Updates what depends on the springs or masses (not on the points' motion) after a
    /// change of constants on the same topology: `springs` is the new snapshot of the cloth's
    /// active springs. The point buffers are kept.
    pub(crate) fn respring(&mut self, springs: &SpringSet) {
        match self {
            // their scratch is per point
            Self::Euler(_) | Self::FbEuler(_) | Self::Rk4(_) => {}
            Self::ImplicitEuler(s) => s.respring(springs),
            Self::Xpbd(s) => s.respring(springs),
        }
    }
}
