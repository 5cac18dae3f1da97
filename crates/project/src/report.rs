//! The `skirt-dance` run: a scene advanced for a number of seconds without a window, with the
//! figures of ../shared/docs/benchmark-scenes.md gathered into a [`RunReport`] (written as JSON
//! by `hula-cad simulate`; fields documented in docs/project-format.md) and, optionally, the
//! skirt recorded as an animated glTF clip.

use crate::export::SkirtClip;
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
        RunReport {
            scene: "skirt-dance".into(),
            project: project.into(),
            integrator: sim.solver.integrator.name().into(),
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
            springs: scene.cloth().springs.len(),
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
/// given (at the clip's own sampling rate). Stops early after the first non-finite frame (the
/// rest would only be NaN).
pub fn run(scene: &mut Scene, seconds: f64, mut clip: Option<&mut SkirtRecording>) -> RunStats {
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
            && c.clip.wants(scene.time(), dt)
        {
            c.sample(scene);
        }
        if !m.finite {
            break;
        }
    }
    stats
}

/// The skirt at simulation resolution for export: one vertex per cloth point plus a copy of
/// the seam column (so the print's texture coordinates do not wrap backwards across the seam).
/// Four times smaller than the render mesh at two subdivisions, which keeps a 10 s clip at 30 fps
/// in tens of MB.
#[derive(Clone, Debug)]
pub struct ExportMesh {
    /// Cloth point of each vertex.
    pub source: Vec<u32>,
    /// Triangles (counter-clockwise from outside).
    pub indices: Vec<u32>,
    /// Texture coordinates into the print tile.
    pub uvs: Vec<[f32; 2]>,
    positions: Vec<[f32; 3]>,
    normals: Vec<[f32; 3]>,
}

impl ExportMesh {
    /// The export mesh of `scene`'s skirt.
    pub fn new(scene: &Scene) -> ExportMesh {
        let skirt = scene.skirt();
        let cols = skirt.columns.max(1);
        let n = skirt.uvs_cm.len();
        let mut source: Vec<u32> = (0..n as u32).collect();
        let mut uvs_cm: Vec<[f64; 2]> = skirt.uvs_cm.clone();
        // duplicate of the column-0 point of each ring, placed one column past the last
        let mut dup = vec![u32::MAX; n];
        let mut indices = Vec::with_capacity(skirt.triangles.len() * 3);
        for t in &skirt.triangles {
            let has_last = t.iter().any(|&i| i as usize % cols == cols - 1);
            let has_first = t.iter().any(|&i| i as usize % cols == 0);
            for &i in t {
                let iu = i as usize;
                if cols > 2 && has_last && has_first && iu % cols == 0 {
                    if dup[iu] == u32::MAX {
                        let last = iu + cols - 1;
                        let step = skirt.uvs_cm[last][0] - skirt.uvs_cm[last - 1][0];
                        dup[iu] = source.len() as u32;
                        source.push(i);
                        uvs_cm.push([skirt.uvs_cm[last][0] + step, skirt.uvs_cm[iu][1]]);
                    }
                    indices.push(dup[iu]);
                } else {
                    indices.push(i);
                }
            }
        }
        let tex = scene.print_texture();
        let uvs = uvs_cm.iter().map(|uv| tex.tex_coord(*uv)).collect();
        let mut m = ExportMesh {
            source,
            indices,
            uvs,
            positions: Vec::new(),
            normals: Vec::new(),
        };
        m.update(scene);
        m
    }

    /// Positions and normals from the scene's current cloth.
    pub fn update(&mut self, scene: &Scene) {
        let pos = &scene.cloth().pos;
        self.positions.clear();
        self.positions.extend(
            self.source
                .iter()
                .map(|&i| pos[i as usize].as_vec3().to_array()),
        );
        crate::scene::vertex_normals(&self.positions, &self.indices, &mut self.normals);
    }

    /// Vertex positions, m.
    pub fn positions(&self) -> &[[f32; 3]] {
        &self.positions
    }

    /// Unit vertex normals.
    pub fn normals(&self) -> &[[f32; 3]] {
        &self.normals
    }

    /// An empty clip of this mesh at `fps`, coloured like the print's ground.
    pub fn clip(&self, scene: &Scene, fps: f64) -> SkirtClip {
        let g = scene.project().costume.pau.print.ground;
        let lin = |c: u8| ((c as f32 / 255.0).powf(2.2)).clamp(0.0, 1.0);
        SkirtClip::new(self.indices.clone(), self.uvs.clone(), fps).with_base_color([
            lin(g[0]),
            lin(g[1]),
            lin(g[2]),
            1.0,
        ])
    }
}

/// A recording of the skirt during [`run`]: the export mesh and its clip.
#[derive(Clone, Debug)]
pub struct SkirtRecording {
    /// The mesh sampled.
    pub mesh: ExportMesh,
    /// The frames.
    pub clip: SkirtClip,
}

impl SkirtRecording {
    /// An empty recording of `scene`'s skirt at `fps` frames per second.
    pub fn new(scene: &Scene, fps: f64) -> SkirtRecording {
        let mesh = ExportMesh::new(scene);
        let clip = mesh.clip(scene, fps);
        SkirtRecording { mesh, clip }
    }

    fn sample(&mut self, scene: &Scene) {
        self.mesh.update(scene);
        self.clip
            .push(scene.time(), self.mesh.positions(), self.mesh.normals());
    }
}
