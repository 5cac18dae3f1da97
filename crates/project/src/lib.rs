//! # project
//!
//! The hula-cad project document and the frame pipeline that brings it to life.
//!
//! * [`Project`] is the whole design as one serde value, saved as human-readable, diff-friendly
//!   RON with a format version; [`Project::load`] migrates older versions and refuses newer or
//!   broken files with an error naming the problem, [`Project::save`] is atomic.
//! * The scene (being wired to its neighbours) turns a project into avatar, capsules, skirt
//!   cloth and dance and advances it frame by frame.
//!
//! Why a crate apart from `cad-app`: the document and the pipeline are headless. Both the
//! window and the `hula-cad simulate` command need them, and keeping them here lets them be
//! built and tested without eframe and three-d.

pub mod document;
pub mod export;
pub mod file;
pub mod migrate;
pub mod paths;
pub mod report;
pub mod scene;

pub use document::{AvatarChoice, Costume, Motion, Project, Simulation};
pub use file::{FORMAT_VERSION, ProjectError};
pub use scene::{
    Applied, FrameMetrics, Scene, SceneBuilder, SceneError, body_measurements, waist_fit,
};
