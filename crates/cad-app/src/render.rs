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
    /// The cloth became NaN or infinite before the time to draw: there is nothing to show.
    #[error(
        "the simulation became NaN or infinite before t = {time_s} s: nothing to draw (try a \
         smaller substep or a stable integrator: xpbd, implicit-euler)"
    )]
    NonFinite {
        /// The dance time asked for, s.
        time_s: f64,
    },
    /// The PNG could not be written.
    #[error(transparent)]
    Png(#[from] PngError),
}

impl RenderError {
    /// True when the request's input is at fault, not the machine: a project file that cannot
    /// be read or understood, or one whose scene cannot be built (a missing avatar or print
    /// image, a dance the avatar cannot dance).
    pub fn is_input(&self) -> bool {
        matches!(self, Self::Project(_) | Self::Scene { .. })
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
        Some(p) => {
            let (project, unknown) = project::Project::load_checked(p)?;
            for u in unknown {
                eprintln!("hula-cad: warning: {u}");
            }
            (project, project::paths::base_dir_of(p))
        }
        None => (
            project::Project::default(),
            std::env::current_dir().unwrap_or_else(|_| ".".into()),
        ),
    };
    let mut runtime = Runtime::new(&project, base);
    runtime.set_synchronous(true);
    runtime.wait_for_build();
    if !runtime.has_scene() {
        let reason = runtime.problem.take().unwrap_or_else(|| "no scene".into());
        return Err(RenderError::Scene { reason });
    }
    runtime.seek_now(time);
    let frame = runtime.frame_view(Overlays {
        capsules,
        ..Overlays::default()
    });
    let finite = |m: &Option<crate::viewport::MeshView>| {
        m.as_ref()
            .is_none_or(|m| m.positions.iter().flatten().all(|c| c.is_finite()))
    };
    if !(finite(&frame.skirt) && finite(&frame.avatar)) {
        return Err(RenderError::NonFinite { time_s: time });
    }
    Ok(frame)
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
        let unbuildable = RenderError::Scene {
            reason: "avatar: cannot load avatar x.glb".into(),
        };
        assert!(unbuildable.is_input());
        assert!(!RenderError::NonFinite { time_s: 1.0 }.is_input());
    }

    #[test]
    fn a_project_that_goes_non_finite_is_an_error_not_an_empty_picture() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("explodes.ron");
        exploding_project().save(&path).unwrap();
        let e = frame_at(Some(&path), 0.5, false).unwrap_err();
        assert!(matches!(e, RenderError::NonFinite { .. }), "{e}");
        assert!(e.to_string().contains("NaN or infinite"), "{e}");
    }

    /// A coarse project whose explicit Euler step is far beyond its stability limit.
    fn exploding_project() -> project::Project {
        let mut p = project::Project::default();
        p.simulation.mesh.spacing_m = 0.05;
        p.simulation.mesh.render_subdivisions = 1;
        p.simulation.use_integrator(cloth_core::Integrator::Euler);
        p.simulation.stiffness_cap_n_per_m = None;
        p.simulation.solver.dt = 0.1;
        p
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
