//! # cloth-core
//!
//! The mass-spring cloth simulation every other hula-cad crate stands on, after Kamasaka et al.
//! (IJRTE 2021). It owns:
//! - the cloth data ([`Cloth`]): mass points in structure-of-arrays form (position, velocity,
//!   mass, [`PointState`] free / pinned / attached to a moving target) and [`Spring`]s
//!   (structural, shear, bending, or added by hand: [`SpringKind`]) with their rest lengths,
//!   constants and dashpots ([`SpringParams`]); grid and tube builders ([`GridSprings`]);
//! - capsule geometry ([`Capsule`]): the paper's point test (eq. 11-13, [`CapsuleContact`]);
//! - the forces: springs (eq. 1) with dashpots along each spring, gravity (eq. 2), air damping
//!   `-ρ v` (eq. 3) and the paper's wind (eq. 4-5, read as in [`wind_scalar`]); the spring loop
//!   runs over a layout of its own (private module `spring_runs`: springs sorted into runs of
//!   consecutive index pairs, eight a block); [`total_forces`] reports them;
//! - penalty contact with friction (eq. 14, constants in [`ContactSettings`]);
//! - cloth-cloth contact (private module `cloth_contact`, settings in
//!   [`SelfContactSettings`]): the triangles given to [`Solver::set_contact_mesh`] (every sheet
//!   of the cloth) kept a thickness apart, point against triangle and edge against edge, with
//!   friction; timings in [`SelfContactTiming`]; its point-against-plane geometry
//!   ([`point_triangle`], [`PointTriangle`]) is also the nearest-triangle distance of
//!   body-capsules' skin volume;
//! - the time stepping ([`Solver`], settings in [`SimSettings`], method in [`Integrator`]):
//!   explicit Euler (eq. 8), forward-backward Euler (eq. 9), classical RK4 (eq. 10), backward
//!   Euler ([`ImplicitSettings`]) and XPBD ([`XpbdSettings`]), one private module each under
//!   `integrators`, sharing the force evaluation of the private module `step`; fixed substeps
//!   without heap allocation, bit-for-bit deterministic ([`StepReport`]), on one thread or on a
//!   persistent pool of several ([`Solver::set_threads`], private module `parallel`: the same
//!   bits for any count); the spring force loop on the widest vector unit of the processor
//!   (private module `spring_runs_wide`);
//! - the exact count of a cloth's crossing triangle pairs ([`SelfIntersections`], with
//!   [`triangles_cross`] and the triangles of grid and tube cloths, [`grid_triangles`],
//!   [`tube_triangles`]): geometry only, the measure of self-contact;
//! - diagnostics ([`energy`], [`max_penetration`], [`all_finite`], [`max_stretch_ratio`], the
//!   strain of a chosen set of springs: [`StrainScratch`], [`StrainStats`]) and
//!   the built-in benchmark scenes ([`scenes`], the one public module: a namespace of scene
//!   builders, including the moving lower body of `hula-cad bench`).
//!
//! ## Units (SI, f64 everywhere)
//! | quantity | unit |
//! |---|---|
//! | position, rest length, capsule radius and margin, penetration | m |
//! | velocity (points, targets, capsule ends) | m/s |
//! | mass | kg |
//! | time, Δt | s |
//! | force, wind amplitude α | N |
//! | spring stiffness k, contact stiffness | N/m |
//! | spring dashpot, air damping ρ, contact damping b | N s/m |
//! | gravity | m/s² |
//! | friction coefficient μ | 1 |
//! | energy | J |
//!
//! ## The paper's RK4 and ours
//! The paper's listing (eq. 10) stages the positions with `kx_n = (v + kv_{n-1}/2) Δt` but
//! evaluates the damping of every stage with the velocity `v(t)` at the start of the step, and
//! the wind at the start time. We run the classical method: every force, damping, wind (at the
//! staged time) and capsule contact (capsules moved to the staged time, with the staged
//! velocities) is re-evaluated at each of the four stages, weights 1/6, 2/6, 2/6, 1/6. Contact
//! evaluated only at the start of the step is one way the paper's skirt could pass through the
//! legs; ours is tested to stay on the capsule.
//!
//! ## Typical use
//! ```
//! use cloth_core::{scenes, Solver};
//! let (mut cloth, settings, capsules) = scenes::drape_capsules(16, 8);
//! let mut solver = Solver::new(settings, &cloth);
//! let report = solver.advance(&mut cloth, &capsules, 1.0 / 60.0);
//! assert_eq!(report.substeps, 32);
//! assert!(report.finite);
//! ```

mod box_grid;
mod capsule;
mod capsule_clearance;
mod cloth;
mod cloth_contact;
mod contact;
mod diagnostics;
mod forces;
mod integrators;
mod parallel;
pub mod scenes;
mod self_intersection;
mod settings;
mod snapshot;
mod solver;
mod spring_runs;
mod spring_runs_wide;
mod step;
mod strain_limit;
mod tethers;

pub use capsule::{Capsule, CapsuleContact, CapsulePart};
pub use cloth::{Cloth, ClothError, GridSprings, PointState, Spring, SpringKind, SpringParams};
pub use cloth_contact::{PointTriangle, SelfContactTiming, point_triangle};
pub use diagnostics::{
    Energy, StrainScratch, StrainStats, all_finite, energy, max_penetration, max_stretch_ratio,
};
pub use forces::{total_forces, wind_force, wind_scalar};
pub use self_intersection::{
    MAX_CELLS_PER_TRIANGLE, SelfIntersections, grid_triangles, triangles_cross, tube_triangles,
};
pub use settings::{
    ContactSettings, FieldRange, ImplicitSettings, Integrator, InvalidSettings,
    SelfContactSettings, SimSettings, UnknownIntegrator, WindSettings, XpbdSettings,
};
pub use snapshot::{SnapshotMismatch, SolverSnapshot};
pub use solver::{Solver, SolverError, StepReport};
