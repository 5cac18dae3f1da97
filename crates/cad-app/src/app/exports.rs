//! The window's file exports: the danced scene (.glb: avatar, skirt layers, print), simulated
//! on a background thread with the same recorder as `hula-cad simulate` ([`project::SkirtRecorder`]), so that the same
//! project and seconds give the same file from either; and the cut plan or cut list.

use project::{ExportError, Project, Scene, SceneError, SkirtRecorder};
use std::path::{Path, PathBuf};
use std::sync::mpsc::{self, Receiver, TryRecvError};

/// Frames per second sampled into the window's .glb (`simulate --glb-fps` defaults to the same).
pub const GLB_FPS: f64 = 30.0;

/// Why the scene animation could not be exported.
#[derive(Debug, thiserror::Error)]
pub enum GlbExportError {
    /// Another export is still running.
    #[error("an export is already running")]
    Busy,
    /// The export thread could not be started.
    #[error("cannot start the export: {0}")]
    Thread(std::io::Error),
    /// The scene of the design could not be built.
    #[error("{0}")]
    Scene(#[from] SceneError),
    /// The clip could not be written.
    #[error("{0}")]
    Write(#[from] ExportError),
    /// The export thread ended without an answer.
    #[error("the export stopped")]
    Stopped,
}

/// Why the cut plan or cut list could not be written.
#[derive(Debug, thiserror::Error)]
pub enum CutPlanError {
    /// The design cannot be cut for this body.
    #[error("{0}")]
    Design(#[from] pattern::DesignError),
    /// The file could not be written.
    #[error("{0}")]
    Write(#[from] std::io::Error),
}

/// Seconds of dance the window exports: one pass of the dance (at least half a second).
pub fn clip_seconds(project: &Project) -> f64 {
    (project.motion.dance.duration_s() as f64).max(0.5)
}

/// Builds `project`, simulates `seconds` of its dance from the drape and writes the scene
/// (avatar and skirt) as .glb at [`GLB_FPS`]; returns a line for the status bar.
pub fn export_glb_now(
    project: &Project,
    base_dir: &Path,
    out: &Path,
    seconds: f64,
) -> Result<String, GlbExportError> {
    let mut scene = Scene::build(project, base_dir)?;
    let mut rec = SkirtRecorder::new(&scene, GLB_FPS)?;
    project::simulate(&mut scene, seconds, Some(&mut rec));
    let clip = rec.into_clip();
    clip.write_glb(out)?;
    Ok(format!(
        "wrote {} ({} frames, {seconds:.1} s)",
        out.display(),
        clip.frame_count()
    ))
}

/// A .glb export running on its own thread.
#[derive(Default)]
pub struct ExportJob {
    running: Option<Receiver<Result<String, GlbExportError>>>,
}

impl ExportJob {
    /// Starts exporting one pass of `project`'s dance ([`clip_seconds`]) to `out` on a
    /// background thread, on a copy of the design; [`ExportJob::poll`] gives the outcome.
    pub fn start(
        &mut self,
        project: &Project,
        base_dir: &Path,
        out: &Path,
    ) -> Result<String, GlbExportError> {
        if self.running.is_some() {
            return Err(GlbExportError::Busy);
        }
        let (tx, rx) = mpsc::channel();
        let (project, base_dir, out): (Project, PathBuf, PathBuf) =
            (project.clone(), base_dir.to_path_buf(), out.to_path_buf());
        std::thread::Builder::new()
            .name("hula-cad glb export".into())
            .spawn(move || {
                let seconds = clip_seconds(&project);
                let _ = tx.send(export_glb_now(&project, &base_dir, &out, seconds));
            })
            .map_err(GlbExportError::Thread)?;
        self.running = Some(rx);
        Ok("exporting the scene animation…".into())
    }

    /// The outcome of a finished export (once).
    pub fn poll(&mut self) -> Option<Result<String, GlbExportError>> {
        let rx = self.running.as_ref()?;
        let outcome = match rx.try_recv() {
            Ok(r) => r,
            Err(TryRecvError::Empty) => return None,
            Err(TryRecvError::Disconnected) => Err(GlbExportError::Stopped),
        };
        self.running = None;
        Some(outcome)
    }

    /// True while an export runs.
    pub fn is_running(&self) -> bool {
        self.running.is_some()
    }
}

/// Writes the cut plan (SVG) or the cut list (text) of the project's paʻu cut for `body`, its
/// lengths in `units`.
pub fn write_cut_plan(
    project: &Project,
    body: &pattern::BodyMeasurements,
    out: &Path,
    svg: bool,
    units: pattern::UnitSystem,
) -> Result<(), CutPlanError> {
    let design = &project.costume.pau;
    let layout = design.layout(body)?;
    let text = if svg {
        pattern::cut_plan_svg(design, &layout, units)
    } else {
        layout.cut_list_text(&design.name, &design.fabric.name, units)
    };
    Ok(std::fs::write(out, text)?)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cli::simulate::{SimulateArgs, run};

    /// The window's export and `hula-cad simulate --glb` record the same skirt the same way:
    /// the same project and seconds give the same bytes.
    #[test]
    fn the_window_and_simulate_write_the_same_glb() {
        let scratch = tempfile::tempdir().unwrap();
        let dir = scratch.path();
        let mut p = Project::default();
        p.simulation.mesh.spacing_m = 0.05;
        p.simulation.mesh.render_subdivisions = 1;
        let file = dir.join("small.ron");
        p.save(&file).unwrap();
        let seconds = 0.5;
        let window = dir.join("window.glb");
        export_glb_now(&p, dir, &window, seconds).unwrap();
        let cli = dir.join("simulate.glb");
        run(SimulateArgs {
            project: Some(file),
            seconds,
            integrator: None,
            substep: None,
            report: None,
            glb: Some(cli.clone()),
            glb_fps: GLB_FPS,
            glb_no_avatar: false,
            self_contact: None,
            threads: 1,
        })
        .unwrap();
        let (a, b) = (
            std::fs::read(&window).unwrap(),
            std::fs::read(&cli).unwrap(),
        );
        assert!(a.len() > 1000);
        assert!(a == b, "{} vs {} bytes", a.len(), b.len());
    }
}
