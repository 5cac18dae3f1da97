//! # cloth-core
//!
//! The mass-spring cloth simulation every other hula-cad crate stands on (being written: see
//! the crate modules). It owns the cloth data (structure-of-arrays mass points, springs as index
//! pairs), the forces, the integrators, and the capsule contact. SI units throughout.

pub mod capsule;
pub mod cloth;
pub mod settings;

pub use capsule::{Capsule, CapsuleContact, CapsulePart};
pub use cloth::{Cloth, GridSprings, PointState, Spring, SpringKind, SpringParams};
pub use settings::{
    ContactSettings, ImplicitSettings, Integrator, SimSettings, UnknownIntegrator, WindSettings,
    XpbdSettings,
};
