//! The `skirt-dance` run: a scene advanced for a number of seconds without a window, with the
//! figures of ../shared/docs/benchmark-scenes.md gathered into a [`RunReport`] (written as JSON
//! by `hula-cad simulate`; fields documented in docs/project-format.md) and, optionally, the
//! skirt recorded by a [`SkirtRecorder`] (the same recorder the window's export uses).

use crate::export::SkirtRecorder;
use crate::scene::{FrameMetrics, Scene};
use serde::Serialize;
use std::time::Instant;

/// Energy of the cloth over time, one sample per frame.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct EnergySeries {
    /// Scene time of each sample (end of the frame), s.
    pub time_s: Vec<f64>,
    /// Total mechanical energy (kinetic + gravitational + elastic), J.
    pub total_j: Vec<f64>,
    /// Kinetic energy, J.
    pub kinetic_j: Vec<f64>,
}

/// The figures of one run (the `skirt-dance` scene for the default project).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RunReport {
    /// Benchmark scene name: `skirt-dance`.
    pub scene: String,
    /// The project file, or `built-in default`.
    pub project: String,
    /// Integrator name (`fb-euler`, ...).
    pub integrator: String,
    /// Waist the skirt is cut for, m: the avatar's, measured as `hula-cad pattern` measures it.
    pub waist_m: f64,
    /// Finished length of the cut the scene sewed (waistline to hem), m; the same figure as
    /// `hula-cad pattern`'s cut list for the project.
    pub finished_length_m: f64,
    /// Solver substep Δt, s.
    pub substep_s: f64,
    /// Pipeline frames per second, Hz.
    pub frame_rate_hz: f64,
    /// Simulated time after the drape, s.
    pub simulated_s: f64,
    /// Frames run.
    pub frames: usize,
    /// Substeps run in all.
    pub substeps: usize,
    /// Wall time of the frames (pose, capsules, targets, cloth, figures), s; the scene build
    /// and drape are not included.
    pub wall_s: f64,
    /// Wall time of the cloth substeps alone, s.
    pub cloth_wall_s: f64,
    /// Wall seconds per simulated second (`wall_s / simulated_s`).
    pub wall_s_per_sim_s: f64,
    /// Real-time factor: simulated seconds per wall second (`simulated_s / wall_s`); ≥ 1 is
    /// real time.
    pub real_time_factor: f64,
    /// Wall time of building the scene including the drape, s.
    pub build_s: f64,
    /// Cloth points.
    pub particles: usize,
    /// Cloth springs.
    pub springs: usize,
    /// Deepest penetration of any cloth point into any capsule at the end of any frame, m.
    pub max_penetration_m: f64,
    /// The same in mm.
    pub max_penetration_mm: f64,
    /// Scene time of that deepest penetration, s.
    pub max_penetration_time_s: f64,
    /// Point-frames with the point inside a capsule ÷ all point-frames.
    pub inside_share: f64,
    /// Point-frames with the point inside a capsule.
    pub inside_point_frames: u64,
    /// All point-frames (`particles × frames`).
    pub point_frames: u64,
    /// True when a position or velocity became NaN or infinite in any frame.
    pub non_finite: bool,
    /// Scene time of the first frame that was not finite, s.
    pub first_non_finite_s: Option<f64>,
    /// Energy per frame.
    pub energy: EnergySeries,
}

/// Accumulates per-frame figures into a [`RunReport`].
#[derive(Clone, Debug, Default)]
pub struct RunStats {
    frames: usize,
    substeps: usize,
    wall_s: f64,
    cloth_wall_s: f64,
    max_pen: f64,
    max_pen_t: f64,
    inside: u64,
    point_frames: u64,
    first_non_finite: Option<f64>,
    energy: EnergySeries,
}

impl RunStats {
    /// Adds one frame that ended at scene time `t` (s) and took `wall_s` seconds.
    pub fn push(&mut self, t: f64, m: &FrameMetrics, wall_s: f64) {
        self.frames += 1;
        self.substeps += m.substeps;
        self.wall_s += wall_s;
        self.cloth_wall_s += m.sim_ms * 1e-3;
        if m.max_penetration_m > self.max_pen
            || (m.max_penetration_m.is_nan() && !self.max_pen.is_nan())
        {
            self.max_pen = m.max_penetration_m;
            self.max_pen_t = t;
        }
        self.inside += m.points_inside as u64;
        self.point_frames += m.particles as u64;
        if !m.finite && self.first_non_finite.is_none() {
            self.first_non_finite = Some(t);
        }
        self.energy.time_s.push(t);
        self.energy.total_j.push(m.energy_j);
        self.energy.kinetic_j.push(m.kinetic_j);
    }

    /// The report of a run of `scene` (for its settings and sizes) described by `project`.
    pub fn finish(self, scene: &Scene, project: &str, build_s: f64) -> RunReport {
        let sim = &scene.project().simulation;
        let simulated = scene.time();
        let rtf = if self.wall_s > 0.0 {
            simulated / self.wall_s
        } else {
            f64::INFINITY
        };
        // the scene was built from this cut, so the layout exists; NaN only if an edit broke it
        let cut = scene
            .project()
            .costume
            .pau
            .layout(&scene.waist_fit().body.measurements)
            .ok();
        RunReport {
            scene: "skirt-dance".into(),
            project: project.into(),
            integrator: sim.solver.integrator.name().into(),
            waist_m: cut.as_ref().map_or(f64::NAN, |c| c.waist_m),
            finished_length_m: cut.as_ref().map_or(f64::NAN, |c| c.finished_length_m),
            substep_s: sim.solver.dt,
            frame_rate_hz: sim.frame_rate_hz,
            simulated_s: simulated,
            frames: self.frames,
            substeps: self.substeps,
            wall_s: self.wall_s,
            cloth_wall_s: self.cloth_wall_s,
            wall_s_per_sim_s: if simulated > 0.0 {
                self.wall_s / simulated
            } else {
                0.0
            },
            real_time_factor: rtf,
            build_s,
            particles: scene.cloth().len(),
            springs: scene.cloth().springs().len(),
            max_penetration_m: self.max_pen,
            max_penetration_mm: self.max_pen * 1e3,
            max_penetration_time_s: self.max_pen_t,
            inside_share: if self.point_frames > 0 {
                self.inside as f64 / self.point_frames as f64
            } else {
                0.0
            },
            inside_point_frames: self.inside,
            point_frames: self.point_frames,
            non_finite: self.first_non_finite.is_some(),
            first_non_finite_s: self.first_non_finite,
            energy: self.energy,
        }
    }
}

/// Runs `scene` for `seconds` of dance at its frame rate, recording the skirt into `clip` when
/// given (at the recorder's own sampling rate, starting with the scene as it is). Stops early
/// after the first non-finite frame (the rest would only be NaN).
pub fn simulate(scene: &mut Scene, seconds: f64, mut clip: Option<&mut SkirtRecorder>) -> RunStats {
    let dt = scene.frame_dt();
    let frames = (seconds / dt).round().max(0.0) as usize;
    let mut stats = RunStats::default();
    if let Some(c) = clip.as_deref_mut() {
        c.sample(scene);
    }
    for _ in 0..frames {
        let start = Instant::now();
        let m = scene.advance(dt);
        let wall = start.elapsed().as_secs_f64();
        stats.push(scene.time(), &m, wall);
        if let Some(c) = clip.as_deref_mut()
            && c.wants(scene.time(), dt)
        {
            c.sample(scene);
        }
        if !m.finite {
            break;
        }
    }
    stats
}
