//! hula-cad's application: the CAD window, its 3D viewport, the offscreen renderer and the
//! headless commands, as a library that the `hula-cad` binary (`src/main.rs`) only parses the
//! command line for and dispatches into, and that tests call directly.
//!
//! What it owns:
//! - the command line ([`Cli`], [`Command`], one module per subcommand) and its exit codes
//!   ([`CliError`]);
//! - the viewport's camera and per-frame draw data ([`OrbitCamera`], [`ViewPreset`],
//!   [`FrameView`]), plain values that need no GPU;
//! - with the `gui` feature: the window ([`HulaApp`], [`run_window`]) with its panels, document
//!   and undo history, the three-d renderer behind the viewport, and the offscreen render of a
//!   project at a dance time ([`RenderRequest`], [`render_image`], [`render_to_png`]).
//!
//! The model lives in the other crates: the simulation in `cloth-core`, the dancer in `anim`, the
//! collision body in `body-capsules`, the paʻu in `pattern`, the document and its frame pipeline
//! in `project`. This crate shows, edits and drives them.

#[cfg(feature = "gui")]
mod app;
mod cli;
#[cfg(feature = "gui")]
mod render;
mod viewport;

pub use cli::{
    BenchArgs, Cli, CliError, CliResult, Command, FitArgs, InspectArgs, PatternArgs, RenderArgs,
    SimulateArgs,
};
pub use viewport::{
    CapsuleView, FrameView, MeshView, OrbitCamera, Overlays, TextureView, ViewPreset,
};

#[cfg(feature = "gui")]
pub use app::{
    Action, BuiltInDialogs, DialogSetting, Dialogs, Document, FileKind, HulaApp, Pending, Pick,
    RecoveryStore, SystemDialogs, UnsavedChoice, run as run_window,
};
#[cfg(feature = "gui")]
pub use render::{RenderError, RenderRequest, frame_at, render_image, render_to_png};
#[cfg(feature = "gui")]
pub use viewport::{HeadlessError, Offscreen, PngError, write_png};
