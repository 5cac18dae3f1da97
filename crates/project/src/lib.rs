//! # project
//!
//! The hula-cad project document, the frame pipeline that brings it to life, and what a run
//! gives back. It owns:
//!
//! * the document: [`Project`] is the whole design as one serde value (avatar, costume,
//!   motion, simulation), saved as human-readable, diff-friendly RON with a
//!   [`FORMAT_VERSION`]; [`Project::load`] reads only a regular file of at most
//!   [`MAX_PROJECT_BYTES`], migrates older versions and refuses newer or broken files with a
//!   [`ProjectError`] naming the problem ([`Project::load_checked`] also names unknown
//!   fields), [`Project::save`] is atomic (through symlinks, with unique temporary names and a
//!   synced folder; [`left_over_temps`] finds what an interrupted save left), and
//!   [`Project::validate`] holds every number to its range ([`Project::RANGES`]) and names
//!   every value outside ([`InvalidProject`]). Stored paths are relative to the project file
//!   ([`paths`]);
//! * the change between two versions: [`ProjectChange::between`] says, part by part, what an
//!   edit changed;
//! * the scene: [`Scene`] turns a project into avatar, capsules, skirt cloth and dance and
//!   advances it frame by frame; [`Scene::apply_change`] applies an edit live (a fabric's new
//!   constants, a print, a dance, solver settings) or says why it needs a rebuild
//!   ([`RebuildReason`]); [`SceneBuilder`] builds one on a thread;
//! * the export: [`SkirtRecorder`] samples the running scene (the skinned avatar and its
//!   dance, every skirt layer, the print) into a [`SceneClip`], written as one animated glTF
//!   binary;
//! * the frame cache: [`FrameCache`] keeps the simulated frames (bounded by bytes) and
//!   checkpoints of the scene's moving state ([`SceneCheckpoint`]) to re-simulate from, so
//!   scrubbing back shows kept frames at once; [`Invalidation::of`] says what an edit drops;
//! * the report: [`simulate`] runs a scene for some seconds, gathering the figures of a
//!   [`RunReport`] and recording the skirt when asked.
//!
//! Why a crate apart from `cad-app`: the document and the pipeline are headless. Both the
//! window and the `hula-cad simulate` command need them (and record the skirt through the same
//! recorder), and keeping them here lets them be built and tested without eframe and three-d.

mod change;
mod document;
mod export;
mod file;
mod frame_cache;
mod migrate;
pub mod paths;
mod report;
mod scene;

pub use change::ProjectChange;
pub use document::{
    AvatarChoice, Costume, DEFAULT_CONTACT, DEFAULT_INTEGRATOR, DEFAULT_STIFFNESS_CAP_N_PER_M,
    DEFAULT_XPBD_CONTACT_PASSES, DEFAULT_XPBD_STRAIN_LIMIT, DEFAULT_XPBD_SUBSTEP_S, FORMAT_VERSION,
    InvalidProject, InvalidValue, MAX_SUBSTEPS_PER_FRAME, Motion, MotionSource, Project,
    Simulation,
};
pub use export::{
    AvatarTrack, ExportError, ExportMesh, GlbOptions, LayerTrack, SceneClip, SkirtLayer,
    SkirtRecorder, skirt_layers,
};
pub use file::{
    MAX_PROJECT_BYTES, OLDEST_FORMAT_VERSION, ProjectError, UnknownField, left_over_temps,
    pretty_config, save_target, write_atomic, write_atomic_with,
};
pub use frame_cache::{
    CachedFrame, DEFAULT_CACHE_BUDGET_BYTES, FrameCache, FrameCacheSettings, Invalidation,
};
pub use migrate::MigrationError;
pub use report::{
    BLOW_UP_ENERGY_J_PER_KG, BLOW_UP_STRETCH_RATIO, BlowUp, EnergySeries, RunReport, RunStats,
    simulate,
};
pub use scene::{
    Applied, BLOWN_UP_STRAIN, BuildProgress, BuildStage, DRAPE_S, Dancer, FrameMetrics,
    PRINT_PX_PER_CM, ROW_SEAT_GAP_M, RebuildReason, Scene, SceneBuilder, SceneCheckpoint,
    SceneError, WaistFit, body_measurements, face_front, fit_waist, hull_girth, make_avatar,
    seated_skirt, waist_fit,
};
