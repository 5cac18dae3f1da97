//! The offscreen render of a project at a dance time: what `hula-cad render` draws, and what a
//! test can call for the pixels. It runs the window's own pipeline ([`Runtime`]) with no window
//! and draws its frame with the viewport's renderer on a surfaceless context.

use crate::app::runtime::Runtime;
use crate::viewport::{
    FrameView, HeadlessError, Offscreen, OrbitCamera, Overlays, PngError, ViewPreset, write_png,
};
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// What to draw: a project at a dance time, from a named direction, at a size.
#[derive(Clone, Debug, PartialEq)]
pub struct RenderRequest {
    /// Project file (.ron); the built-in default project when `None`.
    pub project: Option<PathBuf>,
    /// Dance time to draw, s (the simulation runs from the drape up to it).
    pub time_s: f64,
    /// Image width, pixels.
    pub width: u32,
    /// Image height, pixels.
    pub height: u32,
    /// Direction the dancer is seen from, the whole body framed.
    pub view: ViewPreset,
    /// Also draw the collision capsules.
    pub capsules: bool,
}

/// Why rendering failed.
#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    /// The project file cannot be read or understood.
    #[error(transparent)]
    Project(#[from] project::ProjectError),
    /// No offscreen OpenGL.
    #[error(transparent)]
    Gpu(#[from] HeadlessError),
    /// The scene could not be built; the pipeline's reason.
    #[error("simulation: {reason}")]
    Scene {
        /// What the pipeline reported.
        reason: String,
    },
    /// The PNG could not be written.
    #[error(transparent)]
    Png(#[from] PngError),
}

impl RenderError {
    /// True when the request's input (the project file) is at fault, not the machine.
    pub fn is_input(&self) -> bool {
        matches!(self, Self::Project(_))
    }
}

/// The image of `request`: RGBA8, `width` x `height`, top row first.
pub fn render_image(request: &RenderRequest) -> Result<image::RgbaImage, RenderError> {
    let frame = frame_at(request.project.as_deref(), request.time_s, request.capsules)?;
    let (w, h) = (request.width, request.height);
    let mut camera = match frame.bounds() {
        Some((lo, hi)) => OrbitCamera::framing(lo, hi, w as f32 / h as f32),
        None => OrbitCamera::default(),
    };
    camera.set_preset(request.view);
    let mut offscreen = Offscreen::new()?;
    Ok(offscreen.render(&frame, &camera, w, h))
}

/// Draws `request` and writes it to `out` as PNG.
pub fn render_to_png(request: &RenderRequest, out: &Path) -> Result<(), RenderError> {
    let image = render_image(request)?;
    let (w, h) = image.dimensions();
    Ok(write_png(out, w, h, image.into_raw())?)
}

/// The viewport's draw data for the project at `path` (the default project when `None`) at
/// dance time `time` (s): the same pipeline the window runs, simulated from the drape.
pub fn frame_at(
    path: Option<&Path>,
    time: f64,
    capsules: bool,
) -> Result<Arc<FrameView>, RenderError> {
    let (project, base) = match path {
        Some(p) => (project::Project::load(p)?, project::paths::base_dir_of(p)),
        None => (
            project::Project::default(),
            std::env::current_dir().unwrap_or_else(|_| ".".into()),
        ),
    };
    let mut runtime = Runtime::new(&project, base);
    runtime.wait_for_build();
    if !runtime.has_scene() {
        let reason = runtime.problem.take().unwrap_or_else(|| "no scene".into());
        return Err(RenderError::Scene { reason });
    }
    runtime.seek_now(time);
    Ok(runtime.frame_view(Overlays {
        capsules,
        ..Overlays::default()
    }))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_missing_project_is_the_input_s_fault() {
        let e = frame_at(Some(Path::new("/nonexistent/pau.ron")), 1.0, false).unwrap_err();
        assert!(e.is_input(), "{e}");
        assert!(e.to_string().contains("pau.ron"), "{e}");
        let gpu = RenderError::Gpu(HeadlessError::NoDevice);
        assert!(!gpu.is_input());
    }

    #[test]
    fn the_default_project_gives_a_standing_dancer_in_a_skirt() {
        let frame = frame_at(None, 0.25, true).unwrap();
        assert!(frame.avatar.is_some() && frame.skirt.is_some());
        assert!(!frame.capsules.is_empty());
        let (lo, hi) = frame.bounds().unwrap();
        assert!(hi.y - lo.y > 1.0, "a standing dancer: {lo} .. {hi}");
    }
}
