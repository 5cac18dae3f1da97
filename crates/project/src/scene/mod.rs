//! The frame pipeline: a [`Project`] brought to life.
//!
//! [`Scene::build`] makes the avatar (parametric or glTF), fits its capsules, builds the
//! skirt cloth around the avatar's own waist and hips, bakes the dance, drapes the skirt, and
//! holds the solver. Each [`Scene::advance`] of `frame_dt` seconds then runs one frame:
//!
//! 1. dance clock: time `t → t + frame_dt`;
//! 2. pose (anim): the dance sampled at `t + frame_dt` (joint world matrices);
//! 3. capsules (body-capsules): posed at `t + frame_dt`; the capsules handed to the solver are
//!    those at `t` with end-point velocities `(end(t + dt) − end(t)) / dt`, so that moving
//!    linearly through the frame they arrive exactly where the next pose has them;
//! 4. waist rings (pattern): the attached rows' targets from the hips transform at `t` and at
//!    `t + dt`, each seated just outside the capsules at that time (contact margin + 1 mm, so
//!    a row goes round a thigh swinging out under it); target velocity = their difference / dt;
//! 5. cloth (cloth-core): `Solver::advance` in fixed substeps, contact at every substep;
//! 6. figures: deepest penetration into the capsules at `t + dt` (the bare capsules, without
//!    the contact margin), points inside, energy, finiteness, wall time.
//!
//! Draping: the cloth is built on the avatar's rest pose, but the dance starts in a bent-knee
//! stance. Before time 0 the scene simulates `drape` seconds in which the pose blends from rest
//! to the dance's first pose (smootherstep over the first 60 %, then held), so the skirt starts
//! settled. [`Scene::reset_drape`] returns to that state; [`Scene::seek`] re-simulates from it.
//!
//! Nothing allocates per frame except the first use of a buffer.

mod body;
mod builder;
mod checkpoint;
mod motion;
mod prints;
mod seating;

pub use body::{Dancer, WaistFit, face_front, fit_waist, hull_girth};
pub use builder::{BuildProgress, BuildStage, SceneBuilder};
pub use checkpoint::SceneCheckpoint;

use crate::change::ProjectChange;
use crate::document::{AvatarChoice, InvalidProject, Project};
use crate::paths;
use body_capsules::{Avatar, AvatarError, SkinVolume, SkinnedPose};
use cloth_core::{
    Capsule, Cloth, PointState, SelfIntersections, Solver, SolverSnapshot, StrainScratch,
    StrainStats, energy,
};
use glam::{DMat4, DVec3};
use pattern::{BodyMeasurements, PrintTexture, SkirtMesh};
use prints::LayerPrints;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

/// Seconds of draping before time 0.
pub const DRAPE_S: f64 = 1.0;

/// Texture resolution of the print, pixels per cm of fabric.
pub const PRINT_PX_PER_CM: f64 = 6.0;

/// Why a scene could not be built or changed.
#[derive(Debug, thiserror::Error)]
pub enum SceneError {
    /// The avatar could not be made, loaded or fitted.
    #[error("avatar: {0}")]
    Avatar(#[from] AvatarError),
    /// The dance could not be baked on this avatar.
    #[error("dance: {0}")]
    Dance(#[from] anim::AnimError),
    /// The project's motion clip (`motion.source`) could not be loaded or retargeted.
    #[error("motion.source: {file}: {source}")]
    MotionClip {
        /// The file the clip was to come from.
        file: String,
        /// Why not.
        #[source]
        source: anim::AnimError,
    },
    /// The pa'u design cannot be built.
    #[error("costume: {0}")]
    Design(#[from] pattern::DesignError),
    /// The print could not be rendered (e.g. a missing image).
    #[error("print: {0}")]
    Print(#[from] pattern::PrintError),
    /// A solver setting is out of range (the solver's own check names it).
    #[error("simulation: {0}")]
    Solver(#[from] cloth_core::InvalidSettings),
    /// A value of the project is out of range (each named by its field).
    #[error("simulation: {0}")]
    Invalid(#[from] InvalidProject),
    /// The skirt's triangles do not fit its cloth (cloth-cloth contact needs them).
    #[error("skirt contact mesh: {0}")]
    ContactMesh(#[from] cloth_core::ClothError),
    /// The build was cancelled.
    #[error("the build was cancelled")]
    Cancelled,
}

/// Figures of the last frame, for the panels, the plot and the reports.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct FrameMetrics {
    /// Wall time of the cloth substeps of the frame, ms.
    pub sim_ms: f64,
    /// Wall time of the whole frame (pose, capsules, targets, cloth, figures), ms.
    pub frame_ms: f64,
    /// Substeps taken.
    pub substeps: usize,
    /// Cloth points.
    pub particles: usize,
    /// Deepest penetration of any free cloth point into any capsule (without the contact
    /// margin) at the end of the frame, m. The stitched rows, held on the waistband, are not
    /// counted.
    pub max_penetration_m: f64,
    /// Free cloth points inside a capsule at the end of the frame.
    pub points_inside: usize,
    /// Deepest free cloth point inside the posed skinned mesh of the avatar at the end of the
    /// frame (its distance to the nearest skin triangle), m; 0 when none is inside. What a
    /// user sees, where the capsules are only the collision body. Measured every
    /// [`Scene::set_figure_period`] frames (by default every frame), carried in between, and
    /// not for a cloth that blew up (non-finite, or strain past [`BLOWN_UP_STRAIN`]).
    pub skin_penetration_m: f64,
    /// Free cloth points inside the posed skin at the end of the frame.
    pub skin_points_inside: usize,
    /// Total mechanical energy (kinetic + gravitational + elastic), J.
    pub energy_j: f64,
    /// Kinetic energy, J.
    pub kinetic_j: f64,
    /// False when a position or velocity became NaN or infinite.
    pub finite: bool,
    /// Strain (length ÷ rest length − 1) of the free skirt's structural springs at the end of
    /// the frame: those between free points below the lowest stitched row
    /// ([`pattern::SkirtMesh::free_structural_springs`]), both directions.
    pub strain: StrainStats,
    /// The same, of the springs down the columns only.
    pub strain_vertical: StrainStats,
    /// The same, of the springs along the rings only.
    pub strain_horizontal: StrainStats,
    /// Pairs of skirt triangles that share no vertex and cross each other at the end of the
    /// frame (exact test, [`cloth_core::SelfIntersections`]), over the triangles of the
    /// simulation points (`SkirtMesh::triangles`): the drawn skirt is interpolated from those
    /// points, so its folds cross where these do. Measured like `skin_penetration_m`.
    pub self_intersections: usize,
    /// Wall time of that count, ms (part of `frame_ms`; 0 in a frame that did not measure, and
    /// with cloth-cloth contact on, whose untangling counts them in `sim_ms`).
    pub self_intersection_ms: f64,
    /// Collision capsules the cloth met this frame.
    pub capsules: usize,
    /// How far the avatar's skin from the waist down stands outside its capsules at most, in
    /// the rest pose, m (the scene's constant fit figure, carried for the panels).
    pub fit_max_poke_out_m: f64,
    /// Mean gap between that skin and the capsules' surface, m.
    pub fit_mean_gap_m: f64,
}

/// Why an edit needs a new scene instead of a live change.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RebuildReason {
    /// Another avatar: the capsules, the waist and the dance's skeleton all change.
    Avatar,
    /// Another mesh resolution: other points and springs.
    MeshResolution,
    /// The new cut gives the skirt's mesh other points or springs.
    SkirtShape,
    /// The new fabric gives the skirt's mesh other points or springs (e.g. another bolt width
    /// changes the panels).
    FabricChangesMesh,
    /// The dance faces another way: the skirt is draped again on the turned dancer (turning
    /// the body at once would leave the cloth behind).
    Heading,
    /// Another number of layers, or a layer's own length: other sheets of cloth.
    Layers,
}

impl std::fmt::Display for RebuildReason {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            RebuildReason::Avatar => "the avatar changed",
            RebuildReason::MeshResolution => "the mesh resolution changed",
            RebuildReason::SkirtShape => "the skirt's mesh changes shape",
            RebuildReason::FabricChangesMesh => "the new fabric changes the skirt's mesh",
            RebuildReason::Heading => "the dance faces another way",
            RebuildReason::Layers => "the skirt's layers changed",
        })
    }
}

/// What [`Scene::apply_change`] did.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Applied {
    /// Applied in place; the flags say what was refreshed.
    Live {
        /// Solver settings (integrator, Δt, wind, contact...) changed.
        solver: bool,
        /// Fabric constants or other same-topology design edits were copied into the cloth.
        cloth: bool,
        /// A print texture (the design's or a layer's own) was re-rendered.
        print: bool,
        /// The dance was re-baked.
        motion: bool,
    },
    /// The edit needs a new scene (build it with [`SceneBuilder::spawn`]); nothing was changed.
    NeedsRebuild(RebuildReason),
}

/// The running scene: dancer, skirt, solver, time, draw buffers and figures. Cloning gives an
/// independent copy (e.g. to try an edit on the side).
#[derive(Clone)]
pub struct Scene {
    project: Project,
    base_dir: PathBuf,
    dancer: Dancer,
    fit: WaistFit,
    skirt: SkirtMesh,
    cloth: Cloth,
    /// The cloth's and solver's moving state at the end of the drape (time 0), the cloth-cloth
    /// contact's candidates, sides and untangling included: what [`Scene::reset_drape`] puts
    /// back whole, so that a run from it is the first run again, bit for bit.
    draped: SolverSnapshot,
    solver: Solver,
    time: f64,
    caps_now: Vec<Capsule>,
    caps_next: Vec<Capsule>,
    hips_now: DMat4,
    /// The capsules and hips transform of the avatar's rest pose, on which the skirt is built.
    rest: RestBody,
    /// Scratch for seating the rows each frame.
    row_scratch: pattern::RowScratch,
    /// The free skirt's structural springs whose strain the figures give, both directions
    /// (vertical first), and the buffer their 99th percentile is selected in.
    strain_springs: FreeStrain,
    /// The layers' prints (each distinct one rendered once).
    prints: LayerPrints,
    metrics: FrameMetrics,
    /// The counter of crossing skirt triangles, its buffers kept from frame to frame.
    crossings: SelfIntersections,
    /// Frames between two measurements of the costly figures (skin penetration, crossing
    /// triangle pairs): 1 measures every frame ([`Scene::set_figure_period`]).
    figure_period: u32,
    /// Frames advanced since those figures were last measured.
    frames_since_figures: u32,
    draw: DrawBuffers,
    /// The avatar's skin as a volume, placed at each frame end's skinned pose.
    skin: SkinVolume,
}

/// The springs of the strain figures and the scratch they are measured with.
#[derive(Clone, Debug)]
struct FreeStrain {
    /// Vertical then horizontal springs.
    all: Vec<u32>,
    /// Where the horizontal ones start in `all`.
    split: usize,
    scratch: StrainScratch,
}

impl FreeStrain {
    fn new(springs: pattern::FreeStructuralSprings) -> Self {
        let all = springs.all();
        Self {
            split: springs.vertical.len(),
            scratch: StrainScratch::with_capacity(all.len()),
            all,
        }
    }

    /// Writes the three strain figures of `cloth` into `m` (no allocation).
    fn measure(&mut self, cloth: &Cloth, m: &mut FrameMetrics) {
        let (v, h) = self.all.split_at(self.split);
        m.strain = self.scratch.measure(cloth, &self.all);
        m.strain_vertical = self.scratch.measure(cloth, v);
        m.strain_horizontal = self.scratch.measure(cloth, h);
    }
}

/// Buffers for drawing, refreshed by [`Scene::prepare_draw`].
#[derive(Clone, Debug, Default)]
struct DrawBuffers {
    skirt_positions: Vec<[f32; 3]>,
    skirt_normals: Vec<[f32; 3]>,
    skirt_uvs: Vec<[f32; 2]>,
    skirt_indices: Vec<u32>,
    skinned: SkinnedPose,
    /// `skinned` is the avatar at the current pose.
    skinned_fresh: bool,
    avatar_positions: Vec<[f32; 3]>,
    avatar_normals: Vec<[f32; 3]>,
    avatar_indices: Vec<u32>,
    skirt_fresh: bool,
    avatar_fresh: bool,
    /// The buffers hold a kept frame ([`Scene::show_frame`]), not the live state.
    showing_kept: bool,
    /// The capsules of that kept frame.
    shown_capsules: Vec<Capsule>,
}

/// Checks every range of a project, the solver settings' among them ([`Project::validate`]).
fn check_settings(p: &Project) -> Result<(), SceneError> {
    Ok(p.validate()?)
}

/// The avatar a project asks for, turned to face the Front view ([`face_front`]).
pub fn make_avatar(p: &Project, base_dir: &Path) -> Result<Avatar, SceneError> {
    let mut a = match &p.avatar {
        AvatarChoice::Parametric { measurements, .. } => Avatar::from_measurements(measurements)?,
        AvatarChoice::Gltf { path } => Avatar::load(paths::resolve(base_dir, path))?,
    };
    face_front(&mut a);
    Ok(a)
}

/// The direction a project's dance faces (rad, positive to the left): the steps' heading; a
/// clip plays as it was recorded (0).
fn dance_heading(p: &Project) -> f32 {
    match p.motion.source {
        crate::document::MotionSource::Steps => p.motion.dance.heading_deg.to_radians(),
        _ => 0.0,
    }
}

/// The girths a project states for its avatar (waist, hip circumference, m): a parametric
/// avatar's measurements; `None` for a glTF avatar, whose girths are measured on its mesh.
fn avatar_girths(p: &Project) -> Option<(f64, f64)> {
    match &p.avatar {
        AvatarChoice::Parametric { measurements, .. } => {
            Some((measurements.waist, measurements.hip))
        }
        AvatarChoice::Gltf { .. } => None,
    }
}

/// Where a project's skirt sits on its avatar ([`Dancer::waist_fit`]) without building the scene:
/// the avatar is made (a glTF one loaded from `base_dir`) and measured, but no capsules are
/// fitted, no cloth is built and nothing is simulated.
pub fn waist_fit(p: &Project, base_dir: &Path) -> Result<WaistFit, SceneError> {
    let avatar = make_avatar(p, base_dir)?;
    body::fit_waist(&avatar, avatar_girths(p))
}

/// The body measurements the pattern crate needs for a project's avatar (girths and heights
/// measured on the avatar exactly as the scene does; see [`waist_fit`]).
pub fn body_measurements(p: &Project, base_dir: &Path) -> Result<BodyMeasurements, SceneError> {
    Ok(waist_fit(p, base_dir)?.body.measurements)
}

impl Scene {
    /// Builds the scene of `project`; relative paths in it resolve against `base_dir` (the
    /// project file's folder).
    pub fn build(project: &Project, base_dir: &Path) -> Result<Scene, SceneError> {
        Self::build_with(project, base_dir, &|_, _| {}, &AtomicBool::new(false))
    }

    /// [`Scene::build`] reporting each stage with its completed fraction (0..1) to `progress`,
    /// stopping with [`SceneError::Cancelled`] when `cancel` is set.
    pub fn build_with(
        project: &Project,
        base_dir: &Path,
        progress: &dyn Fn(BuildStage, f32),
        cancel: &AtomicBool,
    ) -> Result<Scene, SceneError> {
        let check_cancel = || {
            if cancel.load(Ordering::Relaxed) {
                Err(SceneError::Cancelled)
            } else {
                Ok(())
            }
        };
        let Seated {
            dancer,
            fit,
            rest,
            mut skirt,
        } = Seated::build(project, base_dir, progress, &check_cancel)?;
        check_cancel()?;
        let prints = LayerPrints::render(&project.costume.pau, PRINT_PX_PER_CM, base_dir)?;
        check_cancel()?;
        let strain_springs = FreeStrain::new(skirt.free_structural_springs());
        let cloth = std::mem::take(&mut skirt.cloth);
        let mut solver = Solver::new(project.simulation.solver, &cloth);
        // cloth-cloth contact over the skirt's triangles (it acts when the setting is on)
        solver.set_contact_mesh(&skirt.triangles)?;
        // the dancer is still at rest: the frames start from the rest body
        let hips_now = rest.hips;
        let caps_now = rest.capsules.clone();
        let mut scene = Scene {
            project: project.clone(),
            base_dir: base_dir.to_path_buf(),
            dancer,
            fit,
            skirt,
            draped: solver.snapshot(&cloth),
            cloth,
            solver,
            time: 0.0,
            caps_now,
            caps_next: Vec::with_capacity(body_capsules::CAPSULE_NAMES.len()),
            hips_now,
            rest,
            row_scratch: pattern::RowScratch::default(),
            strain_springs,
            prints,
            metrics: FrameMetrics::default(),
            crossings: SelfIntersections::new(),
            figure_period: 1,
            frames_since_figures: 0,
            draw: DrawBuffers::default(),
            skin: SkinVolume::default(),
        };
        scene.init_draw_static();
        progress(BuildStage::Drape, 0.5);
        scene.drape(&|f| progress(BuildStage::Drape, 0.5 + 0.5 * f), cancel)?;
        progress(BuildStage::Done, 1.0);
        Ok(scene)
    }

    /// Simulates the drape (rest pose → first dance pose) and makes it the time-0 state.
    fn drape(&mut self, progress: &dyn Fn(f32), cancel: &AtomicBool) -> Result<(), SceneError> {
        let dt = self.frame_dt();
        let frames = (DRAPE_S / dt).round().max(1.0) as usize;
        self.solver.set_time(-(frames as f64) * dt);
        self.dancer.pose_at(0.0, 0.0);
        self.hips_now = self.dancer.hips_matrix();
        self.dancer.capsules_into(&mut self.caps_now);
        for k in 1..=frames {
            if cancel.load(Ordering::Relaxed) {
                return Err(SceneError::Cancelled);
            }
            let x = (k as f64 / (0.6 * frames as f64)).min(1.0) as f32;
            let w = anim::smootherstep(x);
            self.dancer.pose_at(0.0, w);
            self.frame(dt);
            if k % 8 == 0 {
                progress(k as f32 / frames as f32);
            }
        }
        self.time = 0.0;
        self.solver.set_time(0.0);
        self.draped = self.solver.snapshot(&self.cloth);
        Ok(())
    }

    /// Frame period of the pipeline, s (1 / `simulation.frame_rate_hz`).
    pub fn frame_dt(&self) -> f64 {
        1.0 / self.project.simulation.frame_rate_hz
    }

    /// Runs one pipeline frame of `frame_dt` seconds (see the module doc). The dance runs at
    /// the project's speed factor only through the caller: pass `wall_dt × motion.speed` for
    /// slow motion, or call [`Scene::step_frame`] at the frame rate.
    pub fn advance(&mut self, frame_dt: f64) -> FrameMetrics {
        if !(frame_dt.is_finite() && frame_dt > 0.0) {
            return self.metrics;
        }
        let t_next = self.time + frame_dt;
        self.dancer.pose_at(t_next, 1.0);
        self.frame(frame_dt);
        self.frames_since_figures += 1;
        if self.frames_since_figures >= self.figure_period && !self.blew_up() {
            self.frames_since_figures = 0;
            self.measure_skin();
            self.measure_crossings();
        }
        self.time = t_next;
        self.metrics
    }

    /// The cloth of the last frame blew up: a position or velocity is not finite, or a free
    /// thread is stretched past twice its rest length ([`BLOWN_UP_STRAIN`]). Its skin and
    /// crossing figures are not measured (they would say nothing, and the crossing count of a
    /// cloth strewn over kilometres costs minutes); the run's report flags the blow-up.
    fn blew_up(&self) -> bool {
        let max = self.metrics.strain.max;
        !self.metrics.finite || max.is_nan() || max > BLOWN_UP_STRAIN
    }

    /// Measures the costly figures of a frame end, the cloth's penetration into the posed skin
    /// and its crossing triangle pairs, only every `frames` frames (at least 1, the default:
    /// every frame, as `hula-cad simulate` reports them); in between, [`FrameMetrics`] carries
    /// the last measured values. The window measures every tenth frame, so that the figures
    /// cost it a tenth of what they cost a run that reports them.
    pub fn set_figure_period(&mut self, frames: u32) {
        self.figure_period = frames.max(1);
    }

    /// One frame of the project's frame period.
    pub fn step_frame(&mut self) -> FrameMetrics {
        self.advance(self.frame_dt())
    }

    /// The body of a frame: the dancer is already posed at the frame's end.
    fn frame(&mut self, dt: f64) {
        let start = Instant::now();
        self.dancer.capsules_into(&mut self.caps_next);
        for (now, next) in self.caps_now.iter_mut().zip(&self.caps_next) {
            now.vel_a = (next.a - now.a) / dt;
            now.vel_b = (next.b - now.b) / dt;
        }
        let hips_next = self.dancer.hips_matrix();
        self.skirt.set_targets(
            &mut self.cloth,
            [
                (self.hips_now, &self.caps_now),
                (hips_next, &self.caps_next),
            ],
            self.solver.settings.contact.margin + ROW_SEAT_GAP_M,
            dt,
            &mut self.row_scratch,
        );
        let t_sim = Instant::now();
        let report = self.solver.advance(&mut self.cloth, &self.caps_now, dt);
        let sim_ms = t_sim.elapsed().as_secs_f64() * 1e3;
        std::mem::swap(&mut self.caps_now, &mut self.caps_next);
        self.hips_now = hips_next;
        let (deepest, inside) = penetration(&self.cloth, &self.caps_now);
        let e = energy(&self.cloth, &self.solver.settings);
        // the costly figures are measured by `advance` (drape frames are not measured); until
        // then the frame carries the last measured values
        let last = self.metrics;
        self.metrics = FrameMetrics {
            sim_ms,
            frame_ms: start.elapsed().as_secs_f64() * 1e3,
            substeps: report.substeps,
            particles: self.cloth.len(),
            max_penetration_m: deepest,
            points_inside: inside,
            skin_penetration_m: last.skin_penetration_m,
            skin_points_inside: last.skin_points_inside,
            energy_j: e.total_j,
            kinetic_j: e.kinetic_j,
            finite: report.finite,
            self_intersections: last.self_intersections,
            self_intersection_ms: 0.0,
            capsules: self.caps_now.len(),
            fit_max_poke_out_m: self.dancer.fit.max_poke_out_m,
            fit_mean_gap_m: self.dancer.fit.mean_m,
            ..FrameMetrics::default()
        };
        self.strain_springs.measure(&self.cloth, &mut self.metrics);
        self.draw_live();
    }

    /// Skins the avatar at the frame's end pose (the skinning [`Scene::prepare_draw`] then
    /// draws) and measures the free cloth points inside that skin into the frame's figures.
    fn measure_skin(&mut self) {
        let start = Instant::now();
        self.skin_current_pose();
        self.skin.update(&self.draw.skinned.positions);
        let (deepest, inside) = skin_penetration(&self.cloth, &self.skin);
        self.metrics.skin_penetration_m = deepest;
        self.metrics.skin_points_inside = inside;
        self.metrics.frame_ms += start.elapsed().as_secs_f64() * 1e3;
    }

    /// Skins the avatar for the current pose into the draw buffers, unless already done.
    fn skin_current_pose(&mut self) {
        if !self.draw.skinned_fresh {
            self.dancer.skin_into(&mut self.draw.skinned);
            self.draw.skinned_fresh = true;
        }
    }

    /// Counts the crossing skirt triangle pairs of the frame end into the frame's figures (with
    /// cloth-cloth contact on, the contact has counted them already, over the same triangles).
    fn measure_crossings(&mut self) {
        if let Some(n) = self.solver.frame_end_crossings() {
            self.metrics.self_intersections = n;
            self.metrics.self_intersection_ms = 0.0;
            return;
        }
        let (n, ms) = self.count_crossings();
        self.metrics.self_intersections = n;
        self.metrics.self_intersection_ms = ms;
        self.metrics.frame_ms += ms;
    }

    /// The crossing skirt triangle pairs of the cloth as it is, and the wall time of the
    /// count, ms.
    fn count_crossings(&mut self) -> (usize, f64) {
        let start = Instant::now();
        let n = self
            .crossings
            .count(self.cloth.positions(), &self.skirt.triangles);
        (n, start.elapsed().as_secs_f64() * 1e3)
    }

    /// Back to the draped state at time 0: the cloth and the solver's moving state as the drape
    /// left them ([`Solver::restore`], the cloth-cloth contact's candidates and sides included;
    /// the fabric's constants stay those of now), so the frames that follow are those that
    /// followed the drape, bit for bit, while the physics is unchanged.
    pub fn reset_drape(&mut self) {
        self.solver
            .restore(&mut self.cloth, &self.draped)
            .expect("the scene's own cloth");
        self.time = 0.0;
        self.frames_since_figures = 0;
        self.dancer.pose_at(0.0, 1.0);
        self.hips_now = self.dancer.hips_matrix();
        self.dancer.capsules_into(&mut self.caps_now);
        let (crossings, crossing_ms) = self.count_crossings();
        self.metrics = FrameMetrics {
            particles: self.cloth.len(),
            finite: true,
            self_intersections: crossings,
            self_intersection_ms: crossing_ms,
            ..FrameMetrics::default()
        };
        self.draw_live();
    }

    /// Goes to time `t` (s): cloth motion depends on its history, so this resets the drape and
    /// simulates frame by frame up to `t` (about `t × wall_s_per_sim_s` of work; the GUI seeks
    /// on release of the timeline, or builds on a thread for long jumps). `t` ≤ 0 is the drape.
    pub fn seek(&mut self, t: f64) {
        self.reset_drape();
        let dt = self.frame_dt();
        while self.time + 0.5 * dt < t {
            self.advance(dt);
        }
    }

    /// Scene time, s (0 = end of the drape, the start of the dance).
    pub fn time(&self) -> f64 {
        self.time
    }

    /// The project this scene was built from (with live edits applied).
    pub fn project(&self) -> &Project {
        &self.project
    }

    /// Folder that relative paths resolve against.
    pub fn base_dir(&self) -> &Path {
        &self.base_dir
    }

    /// Figures of the last frame.
    pub fn metrics(&self) -> FrameMetrics {
        self.metrics
    }

    /// The simulated cloth.
    pub fn cloth(&self) -> &Cloth {
        &self.cloth
    }

    /// The skirt's mesh description (rows, rings, render mesh).
    pub fn skirt(&self) -> &SkirtMesh {
        &self.skirt
    }

    /// The dancer (avatar, capsules, player, current pose).
    pub fn dancer(&self) -> &Dancer {
        &self.dancer
    }

    /// The avatar's body measured for the skirt, and its body → world offset.
    pub fn waist_fit(&self) -> &WaistFit {
        &self.fit
    }

    /// The capsules at the current time, m.
    pub fn capsules(&self) -> &[Capsule] {
        &self.caps_now
    }

    /// The solver (settings, simulated time).
    pub fn solver(&self) -> &Solver {
        &self.solver
    }

    /// Steps the cloth on `threads` threads from now on (1 when built; the results are the
    /// same bits for any count, see [`Solver::set_threads`]). A rebuilt scene starts on one
    /// again: its owner sets the count it wants.
    pub fn set_threads(&mut self, threads: usize) {
        self.solver.set_threads(threads);
    }

    /// The print tile (RGBA) and the fabric it covers (`repeat_cm`) of the innermost layer
    /// (the one of a one-layer skirt).
    pub fn print_texture(&self) -> &PrintTexture {
        self.prints.of(0)
    }

    /// The distinct prints the skirt's layers wear, the innermost layer's first: layers
    /// without a print of their own share the design's ([`Scene::layer_print`]).
    pub fn print_textures(&self) -> &[PrintTexture] {
        self.prints.textures()
    }

    /// Which of [`Scene::print_textures`] skirt layer `layer` wears (0 innermost,
    /// [`SkirtMesh::layers`]).
    pub fn layer_print(&self, layer: usize) -> usize {
        self.prints.index_of(layer)
    }

    /// The print tile skirt layer `layer` wears (its own, or the design's).
    pub fn layer_print_texture(&self, layer: usize) -> &PrintTexture {
        self.prints.of(layer)
    }

    /// Refreshes the draw buffers (skirt render positions and normals, skinned avatar) for the
    /// current state; cheap when nothing moved since the last call.
    pub fn prepare_draw(&mut self) {
        self.prepare_skirt();
        if !self.draw.avatar_fresh {
            self.skin_current_pose();
            let d = &mut self.draw;
            d.avatar_positions.clear();
            d.avatar_positions
                .extend(d.skinned.positions.iter().map(|p| p.to_array()));
            d.avatar_normals.clear();
            d.avatar_normals
                .extend(d.skinned.normals.iter().map(|p| p.to_array()));
            d.avatar_fresh = true;
        }
    }

    /// Refreshes only the skirt's draw buffers (what the .glb export needs).
    pub fn prepare_skirt(&mut self) {
        if self.draw.skirt_fresh {
            return;
        }
        let d = &mut self.draw;
        let r = &self.skirt.render;
        d.skirt_positions.clear();
        d.skirt_positions.extend(r.sources.iter().map(|s| {
            let mut p = DVec3::ZERO;
            for &(i, w) in s {
                p += self.cloth.positions()[i as usize] * w as f64;
            }
            p.as_vec3().to_array()
        }));
        vertex_normals(&d.skirt_positions, &d.skirt_indices, &mut d.skirt_normals);
        d.skirt_fresh = true;
    }

    /// Skirt render vertex positions (m, f32), as of the last [`Scene::prepare_draw`].
    pub fn skirt_positions(&self) -> &[[f32; 3]] {
        &self.draw.skirt_positions
    }

    /// Skirt render vertex unit normals (outward), as of the last [`Scene::prepare_draw`].
    pub fn skirt_normals(&self) -> &[[f32; 3]] {
        &self.draw.skirt_normals
    }

    /// Skirt texture coordinates, each render vertex into its own layer's print
    /// ([`Scene::layer_print_texture`]; 1 = one tile; repeat in s).
    pub fn skirt_uvs(&self) -> &[[f32; 2]] {
        &self.draw.skirt_uvs
    }

    /// Skirt triangles (counter-clockwise seen from outside), indices into the render vertices.
    pub fn skirt_indices(&self) -> &[u32] {
        &self.draw.skirt_indices
    }

    /// Skinned avatar positions (m, f32), as of the last [`Scene::prepare_draw`].
    pub fn avatar_positions(&self) -> &[[f32; 3]] {
        &self.draw.avatar_positions
    }

    /// Skinned avatar unit normals, as of the last [`Scene::prepare_draw`].
    pub fn avatar_normals(&self) -> &[[f32; 3]] {
        &self.draw.avatar_normals
    }

    /// Avatar triangles.
    pub fn avatar_indices(&self) -> &[u32] {
        &self.draw.avatar_indices
    }

    /// Base colour of the avatar's skin (linear RGBA, from its first material).
    pub fn avatar_colour(&self) -> [f32; 4] {
        self.dancer
            .avatar
            .mesh
            .parts
            .first()
            .map(|p| p.material.base_colour)
            .unwrap_or([0.6, 0.45, 0.35, 1.0])
    }

    fn init_draw_static(&mut self) {
        let d = &mut self.draw;
        d.skirt_indices = self
            .skirt
            .render
            .triangles
            .iter()
            .flatten()
            .copied()
            .collect();
        d.skirt_uvs = self.prints.tex_coords(&self.skirt);
        d.avatar_indices = self.dancer.avatar.mesh.indices.clone();
        self.skin = SkinVolume::new(&self.dancer.avatar.mesh.indices);
        d.skirt_fresh = false;
        d.avatar_fresh = false;
        d.skinned_fresh = false;
    }

    /// [`Scene::apply_change`] for a `project` compared with the scene's own
    /// ([`ProjectChange::between`]), for a caller that does not know what changed.
    pub fn apply_settings(&mut self, project: &Project) -> Result<Applied, SceneError> {
        let change = ProjectChange::between(&self.project, project);
        self.apply_change(project, &change)
    }

    /// Applies the edit `change` that made `project` from the scene's project, where it needs
    /// no new scene: solver settings (integrator, Δt, wind, contact, gravity), frame rate, a
    /// fabric's constants (masses, stiffness, damping: positions, motion and topology kept),
    /// same-topology cut edits, print, and the dance (tempo, amplitude, steps, arms). Avatar and
    /// mesh resolution changes, a new dance heading, and cut or fabric edits that give the mesh
    /// other points or springs return [`Applied::NeedsRebuild`] with the reason and change
    /// nothing; so does an error.
    pub fn apply_change(
        &mut self,
        project: &Project,
        change: &ProjectChange,
    ) -> Result<Applied, SceneError> {
        check_settings(project)?;
        if change.avatar {
            return Ok(Applied::NeedsRebuild(RebuildReason::Avatar));
        }
        if change.mesh_resolution {
            return Ok(Applied::NeedsRebuild(RebuildReason::MeshResolution));
        }
        if change.heading || dance_heading(project) != dance_heading(&self.project) {
            return Ok(Applied::NeedsRebuild(RebuildReason::Heading));
        }
        // A new cut brings its own rows and render mesh (and constants); a new fabric alone
        // only new constants for the same mesh.
        let new_skirt = if change.skirt_shape {
            let s = build_skirt(project, &self.fit, &self.rest)?;
            if !s.cloth.same_topology(&self.cloth) {
                return Ok(Applied::NeedsRebuild(if change.layers {
                    RebuildReason::Layers
                } else {
                    RebuildReason::SkirtShape
                }));
            }
            Some(s)
        } else {
            None
        };
        let new_constants = match &new_skirt {
            None if change.fabric => match self.fabric_constants(project)? {
                Some(c) if c.same_topology(&self.cloth) => Some(c),
                _ => return Ok(Applied::NeedsRebuild(RebuildReason::FabricChangesMesh)),
            },
            _ => None,
        };
        // the design's or a layer's own print (`change.print` covers both; the check keeps a
        // caller's hand-made change honest)
        let prints_changed = change.print || self.prints.differ_from(&project.costume.pau);
        let new_print = if prints_changed {
            Some(LayerPrints::render(
                &project.costume.pau,
                PRINT_PX_PER_CM,
                &self.base_dir,
            )?)
        } else {
            None
        };
        let new_player = if change.dance {
            Some(motion::make_player(
                project,
                &self.dancer.avatar,
                &self.base_dir,
            )?)
        } else {
            None
        };
        // Everything that can fail has been done: apply.
        if change.solver {
            self.solver.settings = project.simulation.solver;
        }
        let constants = new_skirt
            .as_ref()
            .map(|s| &s.cloth)
            .or(new_constants.as_ref());
        if let Some(from) = constants {
            self.solver
                .adopt_constants(&mut self.cloth, from)
                .expect("same topology, checked above");
        }
        if let Some(mut s) = new_skirt {
            s.cloth = Cloth::new();
            self.skirt = s;
        }
        if let Some(p) = new_print {
            self.prints = p;
            self.draw.skirt_uvs = self.prints.tex_coords(&self.skirt);
        }
        if let Some(p) = new_player {
            self.dancer.player = p;
        } else if change.looping {
            self.dancer.player.set_looping(project.motion.looping);
        }
        self.project = project.clone();
        Ok(Applied::Live {
            solver: change.solver,
            cloth: constants_changed(change),
            print: prints_changed,
            motion: change.dance,
        })
    }

    /// The cloth of `project`'s fabric on this scene's mesh: the live cloth with the masses
    /// and spring constants that [`pattern::SkirtMesh::respring`] gives the mesh for the fabric
    /// as simulated, which a fabric edit hands to the live cloth. `None` when the mesh refuses
    /// (its cloth is not the one it was built with): the caller rebuilds. The scene is left as
    /// it was.
    fn fabric_constants(&mut self, project: &Project) -> Result<Option<Cloth>, SceneError> {
        let fabric = project
            .simulation
            .simulated_fabric(&project.costume.pau.fabric);
        // a layer of its own fabric keeps it, as simulated now
        let styles = &project.costume.pau.layer_styles;
        for (layer, style) in self.skirt.layers.iter_mut().zip(styles) {
            if let Some(own) = &style.fabric {
                layer.own_fabric = Some(project.simulation.simulated_fabric(own));
            }
        }
        self.skirt.cloth = self.cloth.clone();
        let resprung = self.skirt.respring(&fabric);
        let cloth = std::mem::take(&mut self.skirt.cloth);
        match resprung {
            Ok(()) => Ok(Some(cloth)),
            Err(pattern::RespringError::Fabric(e)) => Err(e.into()),
            Err(pattern::RespringError::PointCount { .. } | pattern::RespringError::Springs) => {
                Ok(None)
            }
        }
    }
}

/// What a scene is built from before its cloth moves: the dancer at rest, where the skirt sits
/// on it, the rest body and the skirt as built and seated on it.
struct Seated {
    dancer: Dancer,
    fit: WaistFit,
    rest: RestBody,
    skirt: SkirtMesh,
}

impl Seated {
    /// The avatar, its dance and the seated skirt of `project` ([`Scene::build_with`]'s first
    /// stages, reported to `progress`; `check_cancel` between them).
    fn build(
        project: &Project,
        base_dir: &Path,
        progress: &dyn Fn(BuildStage, f32),
        check_cancel: &dyn Fn() -> Result<(), SceneError>,
    ) -> Result<Seated, SceneError> {
        check_settings(project)?;
        progress(BuildStage::Avatar, 0.0);
        let avatar = make_avatar(project, base_dir)?;
        check_cancel()?;
        progress(BuildStage::Capsules, 0.15);
        let player = motion::make_player(project, &avatar, base_dir)?;
        let mut dancer = Dancer::new(avatar, player, dance_heading(project))?;
        check_cancel()?;
        progress(BuildStage::Skirt, 0.35);
        let fit = dancer.waist_fit(avatar_girths(project))?;
        dancer.pose_at(0.0, 0.0);
        let rest = RestBody::of(&dancer);
        let skirt = build_skirt(project, &fit, &rest)?;
        Ok(Seated {
            dancer,
            fit,
            rest,
            skirt,
        })
    }
}

/// The skirt of `project` as [`Scene::build`] builds it and seats it on the avatar's rest
/// capsules before the drape (its rows seated, its free points pushed out and relaxed), with
/// those capsules: the stage to check a seat at without simulating anything.
pub fn seated_skirt(
    project: &Project,
    base_dir: &Path,
) -> Result<(SkirtMesh, Vec<Capsule>), SceneError> {
    let s = Seated::build(project, base_dir, &|_, _| {}, &|| Ok(()))?;
    Ok((s.skirt, s.rest.capsules))
}

/// Whether an applied change gave the cloth new constants.
fn constants_changed(change: &ProjectChange) -> bool {
    change.skirt_shape || change.fabric
}

/// The skirt cloth of a project around a measured waist, moved into the avatar's world, its
/// stitched rows seated on the rest pose's capsules ([`SkirtMesh::seat_rows`]).
fn build_skirt(p: &Project, fit: &WaistFit, rest: &RestBody) -> Result<SkirtMesh, SceneError> {
    let fabric = p.simulation.simulated_fabric(&p.costume.pau.fabric);
    // the layers' own fabrics as simulated too
    let mut design = p.costume.pau.clone();
    for style in &mut design.layer_styles {
        if let Some(own) = &mut style.fabric {
            *own = p.simulation.simulated_fabric(own);
        }
    }
    let mut skirt = pattern::build_cloth(&design, &fabric, &fit.body, p.simulation.mesh)?;
    skirt.cloth.translate(fit.offset);
    // Built in the body's frame: turned with the dancer when the dance faces another way (the
    // stitched rows are seated on the turned body below).
    if rest.turn != DMat4::IDENTITY {
        for x in skirt.cloth.positions_mut() {
            *x = rest.turn.transform_point3(*x);
        }
    }
    let clearance = p.simulation.solver.contact.margin + ROW_SEAT_GAP_M;
    skirt.seat_rows(&rest.capsules, rest.hips, clearance);
    let waistband = skirt.waistband_points();
    let stack = skirt.stack_offsets();
    seating::seat_free_points(
        &mut skirt.cloth,
        &rest.capsules,
        clearance,
        &waistband,
        &stack,
    );
    Ok(skirt)
}

/// Strain of a free structural thread (length / rest length − 1) past which the cloth has blown
/// up rather than stretched: a fabric that doubles its length is no fabric.
pub const BLOWN_UP_STRAIN: f64 = 1.0;

/// How far outside the contact surface (capsule radius + contact margin) a stitched row is
/// seated, m: a millimetre, so the free ring next to it is not pressed against the surface.
pub const ROW_SEAT_GAP_M: f64 = 0.001;

/// The avatar's rest pose as the skirt is built on it: its capsules and the hips transform
/// that maps the rows' hips-local targets to the world.
#[derive(Clone, Debug)]
struct RestBody {
    capsules: Vec<Capsule>,
    hips: DMat4,
    /// The turn of this rest body from the avatar's own rest pose ([`Dancer::rest_turn`]).
    turn: DMat4,
}

impl RestBody {
    /// The rest body of a dancer posed at rest (`pose_at(0.0, 0.0)`).
    fn of(dancer: &Dancer) -> RestBody {
        let mut capsules = Vec::with_capacity(body_capsules::CAPSULE_NAMES.len());
        dancer.capsules_into(&mut capsules);
        RestBody {
            capsules,
            hips: dancer.hips_matrix(),
            turn: dancer.rest_turn(),
        }
    }
}

/// Deepest penetration (m) into the posed skin and the number of points inside it, over the
/// free points.
fn skin_penetration(cloth: &Cloth, skin: &SkinVolume) -> (f64, usize) {
    deepest_free_point(cloth, |x| skin.depth(x))
}

/// Deepest penetration (m) into the bare capsules and the number of points inside any, over the
/// free points (the stitched rows are held on the waistband, not simulated).
fn penetration(cloth: &Cloth, capsules: &[Capsule]) -> (f64, usize) {
    let mut boxes = [(DVec3::ZERO, DVec3::ZERO); 16];
    for (b, c) in boxes.iter_mut().zip(capsules) {
        *b = c.aabb(0.0);
    }
    deepest_free_point(cloth, |x| {
        let mut deepest: Option<f64> = None;
        for (k, c) in capsules.iter().enumerate() {
            let (lo, hi) = if k < boxes.len() {
                boxes[k]
            } else {
                c.aabb(0.0)
            };
            if x.cmplt(lo).any() || x.cmpgt(hi).any() {
                continue;
            }
            if let Some(h) = c.contact(x) {
                deepest = Some(deepest.unwrap_or(0.0).max(h.depth));
            }
        }
        deepest
    })
}

/// The largest `depth` (m) over the cloth's free points and the number of free points that
/// have one (`depth` is `None` for a point outside).
fn deepest_free_point(cloth: &Cloth, mut depth: impl FnMut(DVec3) -> Option<f64>) -> (f64, usize) {
    let mut deepest = 0.0f64;
    let mut inside = 0usize;
    for (&x, _) in cloth
        .positions()
        .iter()
        .zip(cloth.states())
        .filter(|(_, s)| **s == PointState::Free)
    {
        if let Some(d) = depth(x) {
            inside += 1;
            deepest = deepest.max(d);
        }
    }
    (deepest, inside)
}

/// Area-weighted vertex normals of a triangle list into `out`.
pub(crate) fn vertex_normals(pos: &[[f32; 3]], idx: &[u32], out: &mut Vec<[f32; 3]>) {
    out.clear();
    out.resize(pos.len(), [0.0; 3]);
    for t in idx.chunks_exact(3) {
        let (a, b, c) = (t[0] as usize, t[1] as usize, t[2] as usize);
        let pa = glam::Vec3::from(pos[a]);
        let n = (glam::Vec3::from(pos[b]) - pa).cross(glam::Vec3::from(pos[c]) - pa);
        for &v in &[a, b, c] {
            let o = &mut out[v];
            o[0] += n.x;
            o[1] += n.y;
            o[2] += n.z;
        }
    }
    for o in out.iter_mut() {
        *o = glam::Vec3::from(*o).normalize_or(glam::Vec3::Y).to_array();
    }
}
