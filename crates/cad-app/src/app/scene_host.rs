//! The scene behind the window and its background rebuilds: the running [`Scene`], the design
//! it must show, and a [`SceneBuilder`] when an edit needs a new scene. Edits arrive as the
//! document's before and after; the change between them is computed once and handed to the
//! scene, which applies it live or says why it needs a rebuild.

use project::{
    Applied, BuildProgress, Project, ProjectChange, RebuildReason, Scene, SceneBuilder, SceneError,
};
use std::path::PathBuf;

/// The window measures the costly figures (skin penetration, crossing triangle pairs) every
/// tenth frame ([`Scene::set_figure_period`]): six times a second at 60 frames, a tenth of
/// their cost, while the dance keeps its frame budget for the cloth.
pub const WINDOW_FIGURE_PERIOD: u32 = 10;

/// What an edit did to the running scene.
#[derive(Debug)]
pub enum Edited {
    /// Applied in place; `print` and `cloth` say what the drawing must refresh, `change` what
    /// differed (what the frame cache drops).
    Live {
        /// The parts of the project that changed.
        change: ProjectChange,
        /// The print texture (and the skirt's uvs) changed.
        print: bool,
        /// The cloth's constants changed (or its shape, for a same-topology cut edit).
        cloth: bool,
    },
    /// A new scene is being built; the old one keeps playing meanwhile.
    Rebuilding(Rebuild),
    /// The scene refused the edit (a value out of range...): it keeps the design it had.
    Refused(SceneError),
}

/// Why a rebuild was started.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Rebuild {
    /// The scene asked for it.
    Needed(RebuildReason),
    /// A build is running (the first scene, or a rebuild of an older design): it is
    /// restarted on the new design.
    Restarted,
}

impl std::fmt::Display for Rebuild {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Rebuild::Needed(why) => write!(f, "{why}"),
            Rebuild::Restarted => f.write_str("the design changed while building"),
        }
    }
}

/// What a finished background build gave.
#[derive(Debug)]
pub enum Arrived {
    /// A new scene replaced the old one (at the old one's dance time when that was short).
    Scene {
        /// The design changed again during the build in a way it could not take live: a
        /// further rebuild has started.
        rebuilding: Option<RebuildReason>,
        /// Edits made during the build that it refused.
        refused: Option<SceneError>,
    },
    /// The build failed; the old scene (if any) stays.
    Failed(SceneError),
}

/// The running scene, the design it must show, and the build of its replacement.
pub struct SceneHost {
    scene: Option<Scene>,
    builder: Option<SceneBuilder>,
    /// What the scene must show once built (edits made while building are applied on arrival).
    wanted: Project,
    base_dir: PathBuf,
    /// The scene shows `wanted` (no edit refused since), so the document's before and after
    /// describe the scene's next change exactly.
    in_sync: bool,
    /// Threads the cloth steps on ([`cloth_threads`]), given to every scene that arrives.
    threads: usize,
}

/// Threads for the window's cloth: every core but the one the UI draws on (at least one).
pub fn cloth_threads() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get().saturating_sub(1).max(1))
}

impl SceneHost {
    /// Starts building the scene of `project` (paths relative to `base_dir`) in the background.
    pub fn new(project: &Project, base_dir: PathBuf) -> Self {
        Self {
            scene: None,
            builder: Some(SceneBuilder::spawn(project.clone(), base_dir.clone())),
            wanted: project.clone(),
            base_dir,
            in_sync: false,
            threads: cloth_threads(),
        }
    }

    /// The design changed from `before` to `after`: cheap settings go live at once, heavy
    /// changes (avatar, mesh shape) rebuild in the background while the old scene keeps playing.
    pub fn project_changed(
        &mut self,
        before: &Project,
        after: &Project,
        base_dir: PathBuf,
    ) -> Edited {
        self.wanted = after.clone();
        self.base_dir = base_dir;
        let Some(scene) = &mut self.scene else {
            // Still building the first scene: build the new design instead.
            self.rebuild();
            return Edited::Rebuilding(Rebuild::Restarted);
        };
        let change = if self.in_sync {
            ProjectChange::between(before, after)
        } else {
            ProjectChange::between(scene.project(), after)
        };
        match scene.apply_change(after, &change) {
            Ok(Applied::Live { print, cloth, .. }) => {
                self.in_sync = true;
                if self.builder.is_some() {
                    // A rebuild of an older design is running: it must pick up this edit too.
                    self.rebuild();
                }
                Edited::Live {
                    change,
                    print,
                    cloth,
                }
            }
            Ok(Applied::NeedsRebuild(why)) => {
                self.rebuild();
                Edited::Rebuilding(Rebuild::Needed(why))
            }
            Err(e) => {
                self.in_sync = false;
                Edited::Refused(e)
            }
        }
    }

    fn rebuild(&mut self) {
        // Dropping a running builder cancels it.
        self.builder = Some(SceneBuilder::spawn(
            self.wanted.clone(),
            self.base_dir.clone(),
        ));
    }

    /// Steps the cloth on `threads` threads (at least one) from now on: the running scene at
    /// once (same bits, another pool) and every scene built later.
    pub fn set_threads(&mut self, threads: usize) {
        self.threads = threads.max(1);
        if let Some(scene) = &mut self.scene {
            scene.set_threads(self.threads);
        }
    }

    /// Takes a finished background build, if one is ready.
    pub fn poll(&mut self) -> Option<Arrived> {
        let result = self.builder.as_mut()?.try_take()?;
        self.builder = None;
        let mut scene = match result {
            Ok(scene) => scene,
            Err(e) => return Some(Arrived::Failed(e)),
        };
        scene.set_figure_period(WINDOW_FIGURE_PERIOD);
        scene.set_threads(self.threads);
        let time = self.dance_time();
        let (mut rebuilding, mut refused) = (None, None);
        self.in_sync = true;
        if scene.project() != &self.wanted {
            match scene.apply_settings(&self.wanted) {
                Ok(Applied::Live { .. }) => {}
                Ok(Applied::NeedsRebuild(why)) => rebuilding = Some(why),
                Err(e) => {
                    self.in_sync = false;
                    refused = Some(e);
                }
            }
        }
        // Keep the dance where it was only for short times: a seek re-simulates.
        if rebuilding.is_none() && time > 0.0 && time < 2.0 {
            scene.seek(time);
        }
        self.scene = Some(scene);
        if rebuilding.is_some() {
            self.rebuild();
        }
        Some(Arrived::Scene {
            rebuilding,
            refused,
        })
    }

    /// True while a background build runs.
    pub fn is_building(&self) -> bool {
        self.builder.is_some()
    }

    /// Progress of the background build, if one runs.
    pub fn build_progress(&self) -> Option<BuildProgress> {
        self.builder.as_ref().map(|b| b.progress())
    }

    /// The running scene (none before the first build is done).
    pub fn scene(&self) -> Option<&Scene> {
        self.scene.as_ref()
    }

    /// The running scene, to advance it.
    pub fn scene_mut(&mut self) -> Option<&mut Scene> {
        self.scene.as_mut()
    }

    /// Dance time of the running scene, s (0 without one).
    pub fn dance_time(&self) -> f64 {
        self.scene.as_ref().map(|s| s.time()).unwrap_or(0.0)
    }
}
