//! The running simulation behind the window: the project's [`Scene`], the dance clock with a
//! per-frame work budget, background rebuilds, and the draw data for the viewport.

use super::stats::Sample;
use crate::viewport::{CapsuleView, FrameView, MeshView, Overlays, TextureView};
use project::scene::{BuildStage, SceneBuilder};
use project::{Applied, Project, Scene};
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Instant;

/// Most wall time spent simulating per UI frame, s: beyond it the dance clock slows down
/// rather than freezing the window.
pub const FRAME_BUDGET_S: f64 = 0.030;

/// Longest UI frame gap the clock follows, s (after a stall the dance does not jump).
const MAX_WALL_DT_S: f64 = 0.1;

/// Progress of a background rebuild.
#[derive(Clone, Debug, PartialEq)]
pub struct BuildProgress {
    /// 0..=1.
    pub fraction: f32,
    /// What is being built.
    pub stage: String,
}

/// The pipeline and its clock.
pub struct Runtime {
    scene: Option<Scene>,
    builder: Option<SceneBuilder>,
    /// What the scene must show once built (edits made while building are applied on arrival).
    wanted: Project,
    base_dir: PathBuf,
    playing: bool,
    /// Simulated time owed to the clock, s (less than one frame).
    debt_s: f64,
    slowed: bool,
    frame: Arc<FrameView>,
    frame_stale: bool,
    topology: u64,
    texture: Option<Arc<TextureView>>,
    texture_stale: bool,
    revision: u64,
    /// Last problem (a failed build, settings the scene refused), for the status line.
    pub problem: Option<String>,
    /// A viewport PNG asked for by the Project panel, taken by the window.
    pub png_request: Option<PathBuf>,
    export: Option<std::sync::mpsc::Receiver<Result<String, String>>>,
    /// Dance time a seek is working towards, s.
    seek_target: Option<f64>,
}

fn linear_to_srgb_u8(c: f32) -> u8 {
    let c = c.clamp(0.0, 1.0);
    let s = if c <= 0.0031308 {
        12.92 * c
    } else {
        1.055 * c.powf(1.0 / 2.4) - 0.055
    };
    (s * 255.0).round() as u8
}

impl Runtime {
    /// Starts building the scene of `project` (paths relative to `base_dir`) in the background.
    pub fn new(project: &Project, base_dir: PathBuf) -> Self {
        let builder = Some(SceneBuilder::spawn(project.clone(), base_dir.clone()));
        Self {
            scene: None,
            builder,
            wanted: project.clone(),
            base_dir,
            playing: true,
            debt_s: 0.0,
            slowed: false,
            frame: Arc::new(FrameView::default()),
            frame_stale: true,
            topology: 0,
            texture: None,
            texture_stale: true,
            revision: 0,
            problem: None,
            png_request: None,
            export: None,
            seek_target: None,
        }
    }

    /// The design changed from `before` to `after`: cheap settings go live at once, heavy
    /// changes (avatar, mesh shape) rebuild in the background while the old scene keeps playing.
    pub fn project_changed(&mut self, before: &Project, after: &Project, base_dir: PathBuf) {
        let _ = before;
        self.wanted = after.clone();
        self.base_dir = base_dir;
        let Some(scene) = &mut self.scene else {
            // Still building the first scene: build the new design instead.
            self.rebuild();
            return;
        };
        match scene.apply_settings(after) {
            Ok(Applied::Live { print, cloth, .. }) => {
                self.problem = None;
                if print {
                    self.texture_stale = true;
                }
                if cloth {
                    self.frame_stale = true;
                }
                if self.builder.is_some() {
                    // A rebuild of an older design is running: it must pick up this edit too.
                    self.rebuild();
                }
            }
            Ok(Applied::NeedsRebuild(_why)) => self.rebuild(),
            Err(e) => self.problem = Some(format!("not applied: {e}")),
        }
    }

    fn rebuild(&mut self) {
        // Dropping a running builder cancels it.
        self.builder = Some(SceneBuilder::spawn(
            self.wanted.clone(),
            self.base_dir.clone(),
        ));
    }

    fn poll_builder(&mut self) {
        let Some(b) = &mut self.builder else { return };
        let Some(result) = b.try_take() else { return };
        self.builder = None;
        match result {
            Ok(mut scene) => {
                let t = self.scene.as_ref().map(|s| s.time()).unwrap_or(0.0);
                if scene.project() != &self.wanted {
                    if let Ok(Applied::NeedsRebuild(_)) = scene.apply_settings(&self.wanted) {
                        self.scene = Some(scene);
                        self.rebuild();
                        return;
                    }
                }
                // Keep the dance where it was only for short times: a seek re-simulates.
                if t > 0.0 && t < 2.0 {
                    scene.seek(t);
                }
                self.scene = Some(scene);
                self.topology += 1;
                self.frame_stale = true;
                self.texture_stale = true;
                self.problem = None;
            }
            Err(e) => self.problem = Some(format!("could not build the scene: {e}")),
        }
    }

    /// Blocks until a pending build is finished (tests and batch use).
    pub fn wait_for_build(&mut self) {
        while self.builder.is_some() {
            self.poll_builder();
            if self.builder.is_some() {
                std::thread::sleep(std::time::Duration::from_millis(5));
            }
        }
    }

    /// Advances the dance by `wall_dt` s of wall time × the speed factor (when playing), within
    /// the frame budget; returns this frame's figures when the simulation ran.
    pub fn tick(&mut self, wall_dt: f64) -> Option<Sample> {
        self.poll_builder();
        if self.continue_seek() {
            return None;
        }
        let scene = self.scene.as_mut()?;
        if !self.playing {
            return None;
        }
        let speed = scene.project().motion.speed.max(0.0);
        let frame_dt = scene.frame_dt();
        let mut want = wall_dt.clamp(0.0, MAX_WALL_DT_S) * speed + self.debt_s;
        let start = Instant::now();
        let mut advanced = 0.0;
        let mut metrics = scene.metrics();
        let mut over_budget = false;
        while want >= frame_dt {
            if start.elapsed().as_secs_f64() > FRAME_BUDGET_S {
                over_budget = true;
                break;
            }
            metrics = scene.advance(frame_dt);
            want -= frame_dt;
            advanced += frame_dt;
        }
        // Over budget: drop the rest, so the dance clock runs slower than the wall clock.
        self.debt_s = if over_budget { 0.0 } else { want };
        self.slowed = over_budget;
        let duration = scene.project().motion.dance.duration_s() as f64;
        if !scene.project().motion.looping && scene.time() >= duration {
            self.playing = false;
        }
        if advanced > 0.0 {
            self.frame_stale = true;
        }
        Some(Sample {
            dance_time_s: scene.time(),
            sim_ms: start.elapsed().as_secs_f64() * 1e3,
            sim_advanced_s: advanced,
            wall_dt_s: wall_dt,
            particles: metrics.particles,
            max_penetration_m: metrics.max_penetration_m,
            energy_j: metrics.energy_j,
            finite: metrics.finite,
        })
    }

    /// What to draw now (rebuilt only when the scene moved or changed).
    pub fn frame_view(&mut self, overlays: Overlays) -> Arc<FrameView> {
        if let Some(scene) = &mut self.scene {
            if self.texture_stale {
                let p = scene.print_texture();
                self.revision += 1;
                self.texture = Some(Arc::new(TextureView {
                    width: p.image.width(),
                    height: p.image.height(),
                    rgba: p.image.as_raw().clone(),
                    repeat_v: p.vertical == pattern::VerticalRepeat::Tile,
                    revision: self.revision,
                }));
                self.texture_stale = false;
                self.frame_stale = true;
            }
            if self.frame_stale {
                scene.prepare_draw();
                let c = scene.avatar_colour();
                let skirt_indices = scene.skirt_indices();
                // The skirt's topology also changes when a live edit re-derived its uvs.
                let skirt_topology = self.topology * 1_000_003 + self.revision;
                self.frame = Arc::new(FrameView {
                    avatar: Some(MeshView {
                        positions: scene.avatar_positions().to_vec(),
                        normals: scene.avatar_normals().to_vec(),
                        uvs: Vec::new(),
                        indices: scene.avatar_indices().to_vec(),
                        topology: self.topology,
                    }),
                    avatar_color: [
                        linear_to_srgb_u8(c[0]),
                        linear_to_srgb_u8(c[1]),
                        linear_to_srgb_u8(c[2]),
                    ],
                    skirt: Some(MeshView {
                        positions: scene.skirt_positions().to_vec(),
                        normals: scene.skirt_normals().to_vec(),
                        uvs: scene.skirt_uvs().to_vec(),
                        indices: skirt_indices.to_vec(),
                        topology: skirt_topology,
                    }),
                    skirt_texture: self.texture.clone(),
                    skirt_tint: [255, 255, 255],
                    capsules: scene
                        .capsules()
                        .iter()
                        .map(|c| CapsuleView {
                            a: c.a.as_vec3().to_array(),
                            b: c.b.as_vec3().to_array(),
                            radius: c.radius as f32,
                        })
                        .collect(),
                    overlays,
                });
                self.frame_stale = false;
            }
        }
        if self.frame.overlays != overlays {
            let mut f = (*self.frame).clone();
            f.overlays = overlays;
            self.frame = Arc::new(f);
        }
        self.frame.clone()
    }

    /// Current dance time, s.
    pub fn dance_time(&self) -> f64 {
        self.scene.as_ref().map(|s| s.time()).unwrap_or(0.0)
    }

    /// True while the simulation cannot keep up and the dance clock runs slow.
    pub fn is_slowed(&self) -> bool {
        self.slowed && self.playing
    }

    /// Progress of a background rebuild, if one runs.
    pub fn build_progress(&self) -> Option<BuildProgress> {
        let b = self.builder.as_ref()?;
        let p = b.progress();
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
        self.scene.is_some()
    }

    /// The running scene.
    #[cfg(test)]
    pub fn scene(&self) -> Option<&Scene> {
        self.scene.as_ref()
    }

    /// The fabric the running simulation uses (the scene's own copy of the design).
    #[cfg(test)]
    pub fn fabric_in_use(&self) -> Option<pattern::Fabric> {
        self.scene
            .as_ref()
            .map(|s| s.project().costume.pau.fabric.clone())
    }

    /// Starts the cloth again from rest.
    pub fn reset_drape(&mut self) {
        if let Some(s) = &mut self.scene {
            s.reset_drape();
            self.seek_target = None;
            self.frame_stale = true;
            self.debt_s = 0.0;
        }
    }

    /// Jumps to dance time `t` (s). Cloth motion depends on its history, so the scene is
    /// re-simulated up to `t` (from the drape when going back), a budget's worth per UI frame,
    /// so a long jump never freezes the window ([`Runtime::seeking`] tells how far).
    pub fn seek(&mut self, t: f64) {
        let t = t.max(0.0);
        if let Some(s) = &mut self.scene {
            if t < s.time() {
                s.reset_drape();
            }
            self.seek_target = Some(t);
            self.frame_stale = true;
            self.debt_s = 0.0;
        }
    }

    /// Jumps to dance time `t` (s) at once, however long it takes (batch rendering).
    pub fn seek_now(&mut self, t: f64) {
        if let Some(s) = &mut self.scene {
            s.seek(t.max(0.0));
            self.seek_target = None;
            self.frame_stale = true;
            self.debt_s = 0.0;
        }
    }

    /// While a seek runs: (time reached, target time), s.
    pub fn seeking(&self) -> Option<(f64, f64)> {
        Some((self.dance_time(), self.seek_target?))
    }

    /// Works towards a pending seek within the frame budget; true while one is pending.
    fn continue_seek(&mut self) -> bool {
        let (Some(target), Some(scene)) = (self.seek_target, self.scene.as_mut()) else {
            return false;
        };
        let dt = scene.frame_dt();
        let start = Instant::now();
        while scene.time() + 0.5 * dt < target {
            if start.elapsed().as_secs_f64() > FRAME_BUDGET_S {
                self.frame_stale = true;
                return true;
            }
            scene.advance(dt);
        }
        self.seek_target = None;
        self.frame_stale = true;
        false
    }

    /// True while the dance plays.
    pub fn is_playing(&self) -> bool {
        self.playing
    }

    /// Plays or pauses the dance.
    pub fn toggle_play(&mut self) {
        self.set_playing(!self.playing);
    }

    /// Plays (true) or pauses.
    pub fn set_playing(&mut self, on: bool) {
        self.playing = on;
        self.debt_s = 0.0;
    }

    /// True while frames must keep coming (playing, building, a screenshot pending).
    pub fn wants_repaint(&self) -> bool {
        (self.playing && self.scene.is_some())
            || self.builder.is_some()
            || self.png_request.is_some()
            || self.export.is_some()
            || self.seek_target.is_some()
    }

    /// Starts exporting the animated skirt on a background thread: one pass of the dance
    /// simulated from the drape on a copy of the design, sampled at 30 frames per second,
    /// written as .glb. [`Runtime::poll_export`] gives the outcome.
    pub fn export_glb(
        &mut self,
        project: &Project,
        base_dir: &Path,
        out: &Path,
    ) -> Result<String, String> {
        if self.export.is_some() {
            return Err("an export is already running".into());
        }
        let (tx, rx) = std::sync::mpsc::channel();
        let (project, base_dir, out) = (project.clone(), base_dir.to_path_buf(), out.to_path_buf());
        std::thread::Builder::new()
            .name("hula-cad glb export".into())
            .spawn(move || {
                let _ = tx.send(export_glb_now(&project, &base_dir, &out));
            })
            .map_err(|e| e.to_string())?;
        self.export = Some(rx);
        Ok("exporting the skirt animation…".into())
    }

    /// The outcome of a finished background export (once).
    pub fn poll_export(&mut self) -> Option<Result<String, String>> {
        let rx = self.export.as_ref()?;
        match rx.try_recv() {
            Ok(r) => {
                self.export = None;
                Some(r)
            }
            Err(std::sync::mpsc::TryRecvError::Empty) => None,
            Err(std::sync::mpsc::TryRecvError::Disconnected) => {
                self.export = None;
                Some(Err("the export stopped".into()))
            }
        }
    }

    /// The body the skirt is cut for (the running scene's avatar, measured at waist and hips).
    pub fn body(&self) -> Option<pattern::BodyMeasurements> {
        self.scene
            .as_ref()
            .map(|s| s.waist_fit().body.measurements.clone())
    }
}

/// Builds `project`, simulates one pass of its dance and writes the skirt as .glb.
pub fn export_glb_now(project: &Project, base_dir: &Path, out: &Path) -> Result<String, String> {
    let mut scene = Scene::build(project, base_dir).map_err(|e| e.to_string())?;
    let seconds = (project.motion.dance.duration_s() as f64).max(0.5);
    let clip = record_clip(&mut scene, seconds);
    let frames = clip.frame_count();
    clip.write_glb(out).map_err(|e| e.to_string())?;
    Ok(format!(
        "wrote {} ({frames} frames, {seconds:.1} s)",
        out.display()
    ))
}

/// Simulates `seconds` of `scene` and records the skirt at 30 frames per second.
pub fn record_clip(scene: &mut Scene, seconds: f64) -> project::export::SkirtClip {
    scene.prepare_draw();
    let g = scene.project().costume.pau.print.ground;
    let srgb = |v: u8| ((v as f32 / 255.0).powf(2.2)).clamp(0.0, 1.0);
    let mut clip = project::export::SkirtClip::new(
        scene.skirt_indices().to_vec(),
        scene.skirt_uvs().to_vec(),
        30.0,
    )
    .with_base_color([srgb(g[0]), srgb(g[1]), srgb(g[2]), 1.0]);
    let dt = scene.frame_dt();
    let t0 = scene.time();
    loop {
        let t = scene.time() - t0;
        if clip.wants(t, dt) {
            scene.prepare_skirt();
            clip.push(t, scene.skirt_positions(), scene.skirt_normals());
        }
        if t + 0.5 * dt >= seconds {
            break;
        }
        scene.advance(dt);
    }
    clip
}

/// Writes the cut plan (SVG) or the cut list (text) of the project's pa'u cut for `body`.
pub fn write_cut_plan(
    project: &Project,
    body: &pattern::BodyMeasurements,
    out: &Path,
    svg: bool,
) -> Result<(), String> {
    let design = &project.costume.pau;
    let layout = design.layout(body).map_err(|e| e.to_string())?;
    let units = pattern::UnitSystem::Imperial;
    let text = if svg {
        pattern::cut_plan_svg(design, &layout, units)
    } else {
        layout.cut_list_text(&design.name, &design.fabric.name, units)
    };
    std::fs::write(out, text).map_err(|e| e.to_string())
}
