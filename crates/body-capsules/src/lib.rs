//! # body-capsules
//!
//! The dancer's body for hula-cad: the parametric default avatar built from measurements
//! ([`Measurements`], [`Preset`], [`parametric`]), written as glTF (`glb`), avatar loading from
//! any glTF file with CPU skinning ([`Avatar`]), and the 13 lower-body collision capsules
//! fitted to an avatar ([`CapsuleSet`]) that follow the dance and report their fit quality.
//! Units: metres, seconds; Y up.

pub mod avatar;
pub mod error;
pub mod figure;
pub mod fit;
pub mod glb;
pub mod measurements;
pub mod mesher;
pub mod optimize;
pub mod parametric;
pub mod quality;
pub mod raster;
pub mod report;
pub mod shape;
pub mod spatial;

pub use avatar::{Avatar, MaterialInfo, MeshPart, SkinnedMesh, SkinnedPose, TextureRef};
pub use error::AvatarError;
pub use fit::{CAPSULE_NAMES, CapsuleSet, FitParams, FittedCapsule, LowerBody};
pub use measurements::{Measurements, Preset};
pub use quality::{CapsuleQuality, FitQuality, fit_quality};
pub use report::{FitReport, ReportCapsule, ReportFit};
