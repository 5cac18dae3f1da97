//! Building a scene on a background thread, for heavy edits (a new avatar, a finer mesh): the
//! GUI keeps drawing the old scene, shows the progress, and swaps when the new one is ready.

use super::{Scene, SceneError};
use crate::document::Project;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, AtomicU32, Ordering};
use std::sync::mpsc::{self, Receiver, TryRecvError};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;

/// The stage a build is in.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BuildStage {
    /// Not started yet.
    Queued,
    /// Making or loading the avatar.
    Avatar,
    /// Fitting capsules and baking the dance.
    Capsules,
    /// Building the skirt cloth and the print.
    Skirt,
    /// Simulating the drape.
    Drape,
    /// Finished (successfully or not).
    Done,
}

impl BuildStage {
    /// A short label for people.
    pub fn label(self) -> &'static str {
        match self {
            BuildStage::Queued => "waiting",
            BuildStage::Avatar => "making the avatar",
            BuildStage::Capsules => "fitting capsules, baking the dance",
            BuildStage::Skirt => "building the skirt",
            BuildStage::Drape => "draping the skirt",
            BuildStage::Done => "done",
        }
    }
}

/// How far a build has come.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BuildProgress {
    /// Current stage.
    pub stage: BuildStage,
    /// Completed fraction, 0..1.
    pub fraction: f32,
}

struct Shared {
    stage: Mutex<BuildStage>,
    fraction_bits: AtomicU32,
    cancel: AtomicBool,
}

/// A scene being built on its own thread. Dropping it cancels the build.
pub struct SceneBuilder {
    shared: Arc<Shared>,
    rx: Receiver<Result<Scene, SceneError>>,
    thread: Option<JoinHandle<()>>,
}

impl SceneBuilder {
    /// Starts building `project` (paths relative to `base_dir`) on a new thread.
    pub fn spawn(project: Project, base_dir: PathBuf) -> SceneBuilder {
        let shared = Arc::new(Shared {
            stage: Mutex::new(BuildStage::Queued),
            fraction_bits: AtomicU32::new(0f32.to_bits()),
            cancel: AtomicBool::new(false),
        });
        let (tx, rx) = mpsc::channel();
        let sh = Arc::clone(&shared);
        let thread = std::thread::Builder::new()
            .name("hula-cad scene build".into())
            .spawn(move || {
                let report = |stage: BuildStage, f: f32| {
                    if let Ok(mut s) = sh.stage.lock() {
                        *s = stage;
                    }
                    sh.fraction_bits
                        .store(f.clamp(0.0, 1.0).to_bits(), Ordering::Relaxed);
                };
                let result = Scene::build_with(&project, &base_dir, &report, &sh.cancel);
                report(BuildStage::Done, 1.0);
                let _ = tx.send(result);
            })
            .expect("the OS can start a thread");
        SceneBuilder {
            shared,
            rx,
            thread: Some(thread),
        }
    }

    /// Stage and fraction done.
    pub fn progress(&self) -> BuildProgress {
        let stage = self
            .shared
            .stage
            .lock()
            .map(|s| *s)
            .unwrap_or(BuildStage::Done);
        BuildProgress {
            stage,
            fraction: f32::from_bits(self.shared.fraction_bits.load(Ordering::Relaxed)),
        }
    }

    /// The finished scene (or its error) once ready; `None` while building. After it returned
    /// `Some`, later calls return `None`.
    pub fn try_take(&mut self) -> Option<Result<Scene, SceneError>> {
        match self.rx.try_recv() {
            Ok(r) => {
                if let Some(t) = self.thread.take() {
                    let _ = t.join();
                }
                Some(r)
            }
            Err(TryRecvError::Empty) => None,
            Err(TryRecvError::Disconnected) => {
                self.thread.take().map(|_| Err(SceneError::Cancelled))
            }
        }
    }

    /// Blocks until the build is finished.
    pub fn wait(mut self) -> Result<Scene, SceneError> {
        let r = self.rx.recv().unwrap_or(Err(SceneError::Cancelled));
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
        r
    }

    /// Asks the build to stop at its next check (within a frame of the drape).
    pub fn cancel(&self) {
        self.shared.cancel.store(true, Ordering::Relaxed);
    }
}

impl Drop for SceneBuilder {
    fn drop(&mut self) {
        self.cancel();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn coarse() -> Project {
        let mut p = Project::default();
        p.simulation.mesh.spacing_m = 0.05;
        p.simulation.mesh.render_subdivisions = 1;
        p
    }

    #[test]
    fn a_cancelled_build_stops_and_says_so() {
        let builder = SceneBuilder::spawn(coarse(), PathBuf::from("."));
        builder.cancel();
        // the avatar alone takes longer than the cancel: the first check stops the build
        assert!(matches!(builder.wait(), Err(SceneError::Cancelled)));
    }

    #[test]
    fn a_cancel_during_the_drape_stops_it_within_a_frame() {
        let cancel = AtomicBool::new(false);
        let frames = std::cell::Cell::new(0);
        let progress = |stage: BuildStage, _f: f32| {
            if stage == BuildStage::Drape {
                frames.set(frames.get() + 1);
                if frames.get() == 2 {
                    cancel.store(true, Ordering::Relaxed);
                }
            }
        };
        let r = Scene::build_with(&coarse(), std::path::Path::new("."), &progress, &cancel);
        assert!(matches!(r, Err(SceneError::Cancelled)));
        // the drape reports every 8th of its 60 frames: it stopped at the next frame after the
        // second report, not at the end
        assert_eq!(frames.get(), 2);
    }

    #[test]
    fn a_build_runs_to_the_end_when_not_cancelled() {
        let builder = SceneBuilder::spawn(coarse(), PathBuf::from("."));
        let scene = builder.wait().unwrap();
        assert_eq!(scene.time(), 0.0);
        assert!(scene.cloth().len() > 100);
    }
}
