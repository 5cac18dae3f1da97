//! The running simulation behind the window, composed of its parts: the scene host (the
//! project's [`Scene`] and its background rebuilds), the dance clock (play, pause, seek, the
//! per-frame work budget), the draw cache (what the viewport draws) and the .glb export job.

use super::exports::{ExportJob, GlbExportError};
use super::sim_worker::{Command, Refusal, SimulationWorker};
use super::stats::Sample;
use crate::viewport::{FrameView, Overlays};
#[cfg(test)]
use project::Scene;
use project::{BuildStage, Project};
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// Progress of a background rebuild.
#[derive(Clone, Debug, PartialEq)]
pub struct BuildProgress {
    /// 0..=1.
    pub fraction: f32,
    /// What is being built.
    pub stage: String,
}

/// The pipeline and its clock: the simulation runs on its own thread
/// ([`SimulationWorker`]); the window sends it commands and shows the latest finished frame.
pub struct Runtime {
    worker: SimulationWorker,
    export: ExportJob,
    /// The overlays last sent to the worker.
    overlays: Overlays,
    /// The last thing to tell the user (a rebuild and why, a failed build, an edit the scene
    /// refused), for the status line.
    pub problem: Option<String>,
    /// A viewport PNG asked for by the Project panel, taken by the window.
    pub png_request: Option<PathBuf>,
}

impl Runtime {
    /// Starts the simulation thread, which builds the scene of `project` (paths relative to
    /// `base_dir`) in the background. The window's tests run it synchronously (each command
    /// waits for the worker, see [`Runtime::set_synchronous`]), so that they check frame by
    /// frame what a step did; the window itself never waits.
    pub fn new(project: &Project, base_dir: PathBuf) -> Self {
        let mut worker = SimulationWorker::spawn(project, base_dir);
        worker.set_synchronous(cfg!(test));
        Self {
            worker,
            export: ExportJob::default(),
            overlays: Overlays::default(),
            problem: None,
            png_request: None,
        }
    }

    /// Synchronous: every command waits until the simulation thread has handled it (and taken
    /// the steps it asked for). For batch rendering and tests; the window runs asynchronous.
    pub fn set_synchronous(&mut self, on: bool) {
        self.worker.set_synchronous(on);
    }

    /// The design changed from `before` to `after`: the edit goes to the simulation thread
    /// as a message and reaches the scene before its next frame. Cheap settings go live there,
    /// heavy changes (avatar, mesh shape) rebuild in the background while the old scene keeps
    /// playing; a rebuild's reason reaches the status line. A design out of range is refused
    /// here at once (the returned error); an edit the scene refuses for another reason comes
    /// back later through [`Runtime::take_refusals`] (synchronous: here, at once).
    pub fn project_changed(
        &mut self,
        before: &Project,
        after: &Project,
        base_dir: PathBuf,
    ) -> Result<(), String> {
        if let Err(e) = after.validate() {
            return Err(format!("not applied: {}", project::SceneError::from(e)));
        }
        self.worker.send(Command::Edit {
            before: Box::new(before.clone()),
            after: Box::new(after.clone()),
            base_dir,
        });
        if self.worker.is_synchronous() {
            let mut refused = self.take_refusals();
            if let Some(r) = refused.pop() {
                return Err(r.why);
            }
        }
        Ok(())
    }

    /// Edits the scene refused since the last call, oldest first.
    pub fn take_refusals(&mut self) -> Vec<Refusal> {
        self.worker.read(|p| std::mem::take(&mut p.refusals))
    }

    /// Blocks until a pending build is finished (tests and batch use).
    pub fn wait_for_build(&mut self) {
        self.worker.wait_for_build();
        self.take_problem();
    }

    fn take_problem(&mut self) {
        if let Some(p) = self.worker.read(|p| p.problem.take()) {
            self.problem = Some(p);
        }
    }

    /// Tells the simulation thread that `wall_dt` s of wall time passed (when playing, the
    /// dance advances by that × the speed factor, within the frame budget, on its thread);
    /// returns the figures of the simulation frames finished since the last call.
    pub fn tick(&mut self, wall_dt: f64) -> Vec<Sample> {
        let playing = self.worker.read(|p| p.playing || p.seek_target.is_some());
        if playing {
            self.worker.send(Command::Advance { wall_dt });
        }
        self.take_problem();
        self.worker.read(|p| std::mem::take(&mut p.samples))
    }

    /// What to draw now: the latest frame the simulation finished.
    pub fn frame_view(&mut self, overlays: Overlays) -> Arc<FrameView> {
        if overlays != self.overlays {
            self.overlays = overlays;
            self.worker.send(Command::Overlays(overlays));
        }
        let frame = self.worker.read(|p| p.frame.clone());
        if frame.overlays == overlays {
            frame
        } else {
            // the worker has not drawn with the new overlays yet
            let mut f = (*frame).clone();
            f.overlays = overlays;
            Arc::new(f)
        }
    }

    /// Current dance time, s.
    pub fn dance_time(&self) -> f64 {
        self.worker.read(|p| p.dance_time_s)
    }

    /// Scene time at which the cloth became NaN or ∞, s: the simulation is stopped there until
    /// the drape is reset.
    pub fn non_finite_at(&self) -> Option<f64> {
        self.worker.read(|p| p.non_finite_at)
    }

    /// True while the simulation cannot keep up and the dance clock runs slow.
    pub fn is_slowed(&self) -> bool {
        self.worker.read(|p| p.slowed && p.playing)
    }

    /// Progress of a background rebuild, if one runs.
    pub fn build_progress(&self) -> Option<BuildProgress> {
        let p = self.worker.read(|p| p.build_progress)?;
        let stage = if p.stage == BuildStage::Done {
            "finishing"
        } else {
            p.stage.label()
        };
        Some(BuildProgress {
            fraction: p.fraction,
            stage: stage.to_string(),
        })
    }

    /// True once a scene exists.
    pub fn has_scene(&self) -> bool {
        self.worker.read(|p| p.has_scene)
    }

    /// Length of one pass of the motion playing (the dance or the clip), s; `None` before
    /// the first scene is built.
    pub fn motion_duration_s(&self) -> Option<f64> {
        self.worker.read(|p| p.motion_duration_s)
    }

    /// Runs `f` on the running scene on the simulation thread and waits for its answer.
    #[cfg(test)]
    pub fn with_scene<R: Send + 'static>(
        &mut self,
        f: impl FnOnce(Option<&Scene>) -> R + Send + 'static,
    ) -> R {
        self.worker.inspect(f)
    }

    /// Simulation frames advanced since the runtime started.
    #[cfg(test)]
    pub fn frames_advanced(&self) -> u64 {
        self.worker.read(|p| p.frames_advanced)
    }

    /// Waits until the simulation thread has handled every command sent.
    #[cfg(test)]
    pub fn settle(&self) {
        self.worker.settle();
    }

    /// The fabric the running simulation uses (the scene's own copy of the design).
    #[cfg(test)]
    pub fn fabric_in_use(&mut self) -> Option<pattern::Fabric> {
        self.with_scene(|s| s.map(|s| s.project().costume.pau.fabric.clone()))
    }

    /// Starts the cloth again from rest.
    pub fn reset_drape(&mut self) {
        self.worker.send(Command::ResetDrape);
    }

    /// Jumps to dance time `t` (s). Cloth motion depends on its history, so the scene is
    /// re-simulated up to `t` (from the drape when going back), a budget's worth per round of
    /// the simulation thread ([`Runtime::seeking`] tells how far).
    pub fn seek(&mut self, t: f64) {
        self.worker.send(Command::Seek(t));
        // what the window shows at once; the thread confirms it after its round
        if !self.worker.is_synchronous() {
            self.worker.read(|p| {
                p.seek_target = Some(t.max(0.0));
                // what the worker said of the previous seek no longer holds
                p.kept_frame_shown_s = None;
                p.resimulating_from_s = None;
            });
        }
    }

    /// Jumps to dance time `t` (s) at once, however long it takes (batch rendering).
    pub fn seek_now(&mut self, t: f64) {
        self.worker.send(Command::SeekNow(t));
        self.worker.settle();
    }

    /// While a seek runs: (time reached, target time), s.
    pub fn seeking(&self) -> Option<(f64, f64)> {
        self.worker.read(|p| Some((p.dance_time_s, p.seek_target?)))
    }

    /// The runs of kept frames, `(first, last)` scene times, s.
    pub fn kept_spans(&self) -> Arc<Vec<(f64, f64)>> {
        self.worker.read(|p| Arc::clone(&p.cache_spans))
    }

    /// Bytes the frame cache holds, and its budget.
    pub fn cache_bytes(&self) -> (usize, usize) {
        self.worker.read(|p| (p.cache_bytes, p.cache_budget_bytes))
    }

    /// While a seek re-simulates: the checkpoint it started from (s) and whether a kept frame
    /// is drawn meanwhile.
    pub fn resimulating(&self) -> Option<(f64, bool)> {
        self.worker.read(|p| {
            p.seek_target?;
            Some((p.resimulating_from_s?, p.kept_frame_shown_s.is_some()))
        })
    }

    /// Sets the frame cache's budget, bytes (frames go at once when it is smaller).
    pub fn set_cache_budget(&mut self, bytes: usize) {
        self.worker.send(Command::CacheBudget(bytes));
        if !self.worker.is_synchronous() {
            self.worker.read(|p| p.cache_budget_bytes = bytes);
        }
    }

    /// Steps the cloth on `threads` threads from now on, without a rebuild (the results are the
    /// same bits on any count; only the wall time changes).
    pub fn set_cloth_threads(&mut self, threads: usize) {
        self.worker.send(Command::Threads(threads));
    }

    /// The scene time (s) of the kept frame drawn while a seek re-simulates up to it.
    pub fn kept_frame_shown(&self) -> Option<f64> {
        self.worker.read(|p| p.kept_frame_shown_s)
    }

    /// True while the dance plays.
    pub fn is_playing(&self) -> bool {
        self.worker.read(|p| p.playing)
    }

    /// Plays or pauses the dance.
    pub fn toggle_play(&mut self) {
        let on = !self.is_playing();
        self.worker.send(Command::TogglePlay);
        if !self.worker.is_synchronous() {
            self.worker
                .read(|p| p.playing = on && p.non_finite_at.is_none());
        }
    }

    /// Plays (true) or pauses.
    pub fn set_playing(&mut self, on: bool) {
        self.worker.send(Command::SetPlaying(on));
        // what the window shows at once; the thread confirms it (a stopped cloth stays
        // paused) after its round
        if !self.worker.is_synchronous() {
            self.worker
                .read(|p| p.playing = on && p.non_finite_at.is_none());
        }
    }

    /// Calls `wake` on the simulation thread after each round that changed what the window
    /// shows (the window's repaint request): playing, the window then draws each new frame
    /// once instead of the same frame in a loop.
    pub fn set_waker(&mut self, wake: impl Fn() + Send + 'static) {
        self.worker.send(Command::Waker(Box::new(wake)));
    }

    /// True while only the window can see what changes: a viewport PNG or a .glb export
    /// pending (the simulation thread wakes the window for everything else).
    pub fn polls(&self) -> bool {
        self.png_request.is_some() || self.export.is_running()
    }

    /// True while frames must keep coming (playing, building, a screenshot pending).
    pub fn wants_repaint(&self) -> bool {
        self.worker
            .read(|p| (p.playing && p.has_scene) || p.building || p.seek_target.is_some())
            || self.png_request.is_some()
            || self.export.is_running()
    }

    /// Starts exporting the animated skirt on a background thread: one pass of the dance
    /// simulated from the drape on a copy of the design, sampled at 30 frames per second,
    /// written as .glb. [`Runtime::poll_export`] gives the outcome.
    pub fn export_glb(
        &mut self,
        project: &Project,
        base_dir: &Path,
        out: &Path,
    ) -> Result<String, GlbExportError> {
        self.export.start(project, base_dir, out)
    }

    /// The outcome of a finished background export (once).
    pub fn poll_export(&mut self) -> Option<Result<String, GlbExportError>> {
        self.export.poll()
    }

    /// The body the skirt is cut for (the running scene's avatar, measured at waist and hips).
    pub fn body(&self) -> Option<pattern::BodyMeasurements> {
        self.worker.read(|p| p.body)
    }
}
