//! The state a [`Solver`] and its [`Cloth`] carry from one step to the next, saved and put
//! back: [`Solver::snapshot`] and [`Solver::restore`]. Stepping on from a restored snapshot
//! gives, bit for bit, what stepping on from the moment it was taken gave (a frame cache
//! re-simulates from such checkpoints).
//!
//! What is saved: the points' positions and velocities, the attached points' targets and how
//! each point is driven, the simulated time and frame start, the warm start of backward
//! Euler's velocity solve, and the cloth-cloth contact's moving state (its candidates with the
//! sides they keep, the points' windows, its grid and the untangling's regions: the contact's
//! history, which the positions alone do not give back). What is not: what depends only on the springs and masses (they do
//! not change while the cloth moves; a fabric edit renews them through
//! [`Solver::adopt_constants`]) and the scratch every step overwrites before reading.

use crate::cloth::{Cloth, PointState};
use crate::cloth_contact::SavedContact;
use crate::integrators::IntegratorState;
use crate::settings::Integrator;
use crate::solver::Solver;
use glam::DVec3;

/// The moving state of a cloth and its solver at one instant (see the module doc).
#[derive(Clone, Debug)]
pub struct SolverSnapshot {
    /// Simulated time, s.
    time: f64,
    /// Frame start of the next [`Solver::step`], s.
    frame_start: f64,
    pos: Vec<DVec3>,
    vel: Vec<DVec3>,
    state: Vec<PointState>,
    target_pos: Vec<DVec3>,
    target_vel: Vec<DVec3>,
    /// The integrator stepped with when taken, and its carried buffer (backward Euler's last
    /// velocity change, m/s; empty for the others, which carry nothing between steps).
    integrator: Integrator,
    carried: Vec<DVec3>,
    /// The cloth-cloth contact's moving state (`None`: the solver had no contact mesh).
    contact: Option<SavedContact>,
}

/// Why [`Solver::restore`] refused a snapshot.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SnapshotMismatch {
    /// Points in the snapshot.
    pub snapshot: usize,
    /// Points in the cloth (and the solver).
    pub cloth: usize,
}

impl std::fmt::Display for SnapshotMismatch {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "the snapshot holds {} points, the cloth {}",
            self.snapshot, self.cloth
        )
    }
}

impl std::error::Error for SnapshotMismatch {}

impl SolverSnapshot {
    /// Simulated time at which it was taken, s.
    pub fn time(&self) -> f64 {
        self.time
    }

    /// Points it holds.
    pub fn points(&self) -> usize {
        self.pos.len()
    }

    /// Heap bytes it holds (what a cache counts against its budget).
    pub fn bytes(&self) -> usize {
        let v = std::mem::size_of::<DVec3>();
        (self.pos.len() + self.vel.len() + self.target_pos.len() + self.target_vel.len()) * v
            + self.carried.len() * v
            + self.state.len() * std::mem::size_of::<PointState>()
            + self.contact.as_ref().map_or(0, SavedContact::bytes)
    }
}

impl Solver {
    /// The moving state of `cloth` and of this solver now, the cloth-cloth contact's included
    /// (allocates the copy).
    pub fn snapshot(&self, cloth: &Cloth) -> SolverSnapshot {
        SolverSnapshot {
            time: self.time,
            frame_start: self.frame_start,
            pos: cloth.pos.clone(),
            vel: cloth.vel.clone(),
            state: cloth.state.clone(),
            target_pos: cloth.target_pos.clone(),
            target_vel: cloth.target_vel.clone(),
            integrator: self.state.integrator(),
            carried: self.state.carried().to_vec(),
            contact: self.cloth_contact.as_ref().map(|c| c.save()),
        }
    }

    /// Puts `cloth` and this solver back to `snap` (copied into the buffers they have; only
    /// the contact's candidates and grid may need room they have not). Settings, springs and
    /// masses stay as they are now. A snapshot taken with another integrator than the one now
    /// set leaves that integrator's carried buffer at its fresh value (as a switch of
    /// integrator does); one taken without a contact mesh, or with another, leaves the
    /// contact to start afresh (every candidate collected with the sides it is on). A
    /// snapshot of another number of points is refused and nothing changes.
    pub fn restore(
        &mut self,
        cloth: &mut Cloth,
        snap: &SolverSnapshot,
    ) -> Result<(), SnapshotMismatch> {
        let n = cloth.len();
        if snap.points() != n || self.points != n {
            return Err(SnapshotMismatch {
                snapshot: snap.points(),
                cloth: n,
            });
        }
        cloth.pos.copy_from_slice(&snap.pos);
        cloth.vel.copy_from_slice(&snap.vel);
        cloth.state.copy_from_slice(&snap.state);
        cloth.target_pos.copy_from_slice(&snap.target_pos);
        cloth.target_vel.copy_from_slice(&snap.target_vel);
        self.time = snap.time;
        self.frame_start = snap.frame_start;
        if let Some(c) = &mut self.cloth_contact {
            match &snap.contact {
                Some(saved) => c.restore(saved),
                None => c.forget(),
            }
        }
        self.forget_frame_end_crossings();
        if self.state.integrator() != self.settings.integrator {
            self.state = IntegratorState::new(self.settings.integrator, self.points, &self.springs);
        }
        let same = snap.integrator == self.settings.integrator;
        self.state
            .set_carried(same.then_some(snap.carried.as_slice()));
        Ok(())
    }
}

impl IntegratorState {
    /// What this method carries from one step to the next besides the cloth.
    pub(crate) fn carried(&self) -> &[DVec3] {
        match self {
            Self::ImplicitEuler(s) => s.warm_start(),
            Self::Euler(_) | Self::FbEuler(_) | Self::Rk4(_) | Self::Xpbd(_) => &[],
        }
    }

    /// Sets what [`IntegratorState::carried`] gives (`None`: its fresh value).
    pub(crate) fn set_carried(&mut self, carried: Option<&[DVec3]>) {
        if let Self::ImplicitEuler(s) = self {
            s.set_warm_start(carried);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Capsule, scenes};

    /// Steps `n` frames of 1/60 s onto `capsules`.
    fn frames(solver: &mut Solver, cloth: &mut Cloth, capsules: &[Capsule], n: usize) {
        for _ in 0..n {
            solver.advance(cloth, capsules, 1.0 / 60.0);
        }
    }

    #[test]
    fn stepping_on_from_a_restored_snapshot_is_bit_identical_for_every_integrator() {
        for integrator in [
            Integrator::Euler,
            Integrator::FbEuler,
            Integrator::Rk4,
            Integrator::ImplicitEuler,
            Integrator::Xpbd,
        ] {
            let (mut cloth, mut settings, caps) = scenes::drape_capsules(12, 12);
            settings.integrator = integrator;
            settings.dt = match integrator {
                Integrator::ImplicitEuler | Integrator::Xpbd => 1.0 / 240.0,
                _ => 2e-4,
            };
            let mut solver = Solver::new(settings, &cloth);
            frames(&mut solver, &mut cloth, &caps, 20);
            let snap = solver.snapshot(&cloth);
            frames(&mut solver, &mut cloth, &caps, 20);
            let first = (cloth.clone(), solver.time());
            assert!(first.0.positions().iter().all(|p| p.is_finite()));
            assert_ne!(first.0.positions(), snap.pos.as_slice(), "the cloth moved");
            solver.restore(&mut cloth, &snap).expect("same cloth");
            assert_eq!(solver.time(), snap.time());
            frames(&mut solver, &mut cloth, &caps, 20);
            assert_eq!(
                cloth, first.0,
                "{integrator:?}: same bits after the restore"
            );
            assert_eq!(solver.time().to_bits(), first.1.to_bits());
        }
    }

    #[test]
    fn a_snapshot_of_another_cloth_is_refused_and_nothing_changes() {
        let (small, settings, _) = scenes::drape_capsules(4, 4);
        let (mut cloth, _, _) = scenes::drape_capsules(6, 6);
        let mut solver = Solver::new(settings, &cloth);
        let snap = Solver::new(settings, &small).snapshot(&small);
        let before = cloth.clone();
        let err = solver.restore(&mut cloth, &snap).unwrap_err();
        assert_eq!(
            err,
            SnapshotMismatch {
                snapshot: 16,
                cloth: 36
            }
        );
        assert_eq!(cloth, before);
        assert!(snap.bytes() >= 16 * 4 * 24, "{} bytes", snap.bytes());
    }
}
