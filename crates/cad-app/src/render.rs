//! Offscreen rendering of a project at a dance time: what `hula-cad render` does.

use crate::app::runtime::Runtime;
use crate::cli::render::RenderArgs;
use crate::viewport::headless::{HeadlessError, Offscreen};
use crate::viewport::{FrameView, OrbitCamera, Overlays, ViewPreset};
use std::path::Path;
use std::sync::Arc;

/// Why rendering failed.
#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    /// The project file or arguments cannot be used (exit code 2).
    #[error("{0}")]
    Input(String),
    /// No offscreen OpenGL.
    #[error(transparent)]
    Gpu(#[from] HeadlessError),
    /// The simulation could not be built or run.
    #[error("simulation: {0}")]
    Scene(String),
    /// The PNG could not be written.
    #[error("cannot write {path}: {message}")]
    Write {
        /// Output path.
        path: String,
        /// What went wrong.
        message: String,
    },
}

/// Runs the project to `args.time` and writes the viewport image to `args.out`.
pub fn render_to_png(args: &RenderArgs) -> Result<(), RenderError> {
    let frame = frame_at(args.project.as_deref(), args.time, args.capsules)?;
    let (w, h) = args.size;
    let mut camera = match frame.bounds() {
        Some((lo, hi)) => OrbitCamera::framing(lo, hi, w as f32 / h as f32),
        None => OrbitCamera::default(),
    };
    match args.view.as_str() {
        "front" => camera.set_preset(ViewPreset::Front),
        "side" => camera.set_preset(ViewPreset::Side),
        "back" => camera.set_preset(ViewPreset::Back),
        _ => {}
    }
    let mut offscreen = Offscreen::new()?;
    let rgba = offscreen.render(&frame, &camera, w, h);
    write_png(&args.out, w, h, rgba)
}

/// Writes an RGBA8 image as PNG.
pub fn write_png(path: &Path, w: u32, h: u32, rgba: Vec<u8>) -> Result<(), RenderError> {
    let img = image::RgbaImage::from_raw(w, h, rgba).ok_or_else(|| RenderError::Write {
        path: path.display().to_string(),
        message: "pixel buffer has the wrong size".into(),
    })?;
    img.save_with_format(path, image::ImageFormat::Png)
        .map_err(|e| RenderError::Write {
            path: path.display().to_string(),
            message: e.to_string(),
        })
}

/// The viewport's draw data for the project at `path` (the default project when `None`) at
/// dance time `time` (s): the same pipeline the window runs, simulated from the drape.
pub fn frame_at(
    path: Option<&Path>,
    time: f64,
    capsules: bool,
) -> Result<Arc<FrameView>, RenderError> {
    let (project, base) = match path {
        Some(p) => (
            project::Project::load(p).map_err(|e| RenderError::Input(e.to_string()))?,
            project::paths::base_dir_of(p),
        ),
        None => (
            project::Project::default(),
            std::env::current_dir().unwrap_or_else(|_| ".".into()),
        ),
    };
    let mut runtime = Runtime::new(&project, base);
    runtime.wait_for_build();
    if !runtime.has_scene() {
        let why = runtime.problem.take().unwrap_or_else(|| "no scene".into());
        return Err(RenderError::Scene(why));
    }
    runtime.seek_now(time);
    Ok(runtime.frame_view(Overlays {
        capsules,
        ..Overlays::default()
    }))
}
