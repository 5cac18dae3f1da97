//! A scene's moving state saved and put back ([`SceneCheckpoint`]), and a kept frame drawn in
//! place of the live one ([`Scene::show_frame`]): what the frame cache
//! ([`crate::FrameCache`]) needs of the scene.

use super::{Scene, vertex_normals};
use crate::frame_cache::CachedFrame;
use cloth_core::{Capsule, SnapshotMismatch, SolverSnapshot};
use glam::{DMat4, DVec3};

/// Everything a [`Scene`] carries from one frame to the next that the project does not fix:
/// the cloth's and solver's moving state ([`SolverSnapshot`]), the scene time, the capsules and
/// hips transform of the frame start, the last figures (the costly ones are carried between
/// measurements) and where the figure period stands. [`Scene::restore`] puts it back; the
/// frames that follow are bit-identical to those that followed when it was taken, as long as
/// the project's physics did not change in between.
#[derive(Clone, Debug)]
pub struct SceneCheckpoint {
    solver: SolverSnapshot,
    time: f64,
    caps_now: Vec<Capsule>,
    hips_now: DMat4,
    metrics: super::FrameMetrics,
    frames_since_figures: u32,
}

impl SceneCheckpoint {
    /// Scene time at which it was taken, s.
    pub fn time_s(&self) -> f64 {
        self.time
    }

    /// Heap bytes it holds (what the frame cache counts against its budget), plus its own
    /// size.
    pub fn bytes(&self) -> usize {
        std::mem::size_of::<Self>()
            + self.solver.bytes()
            + self.caps_now.len() * std::mem::size_of::<Capsule>()
    }
}

impl Scene {
    /// The scene's moving state now (see [`SceneCheckpoint`]).
    pub fn checkpoint(&self) -> SceneCheckpoint {
        SceneCheckpoint {
            solver: self.solver.snapshot(&self.cloth),
            time: self.time,
            caps_now: self.caps_now.clone(),
            hips_now: self.hips_now,
            metrics: self.metrics,
            frames_since_figures: self.frames_since_figures,
        }
    }

    /// Puts the scene back to `checkpoint` (the dancer posed at its time, the drawing made
    /// stale). A checkpoint of another scene's cloth (another number of points) is refused and
    /// nothing changes.
    pub fn restore(&mut self, checkpoint: &SceneCheckpoint) -> Result<(), SnapshotMismatch> {
        self.solver.restore(&mut self.cloth, &checkpoint.solver)?;
        self.time = checkpoint.time;
        self.caps_now.clone_from(&checkpoint.caps_now);
        self.hips_now = checkpoint.hips_now;
        self.metrics = checkpoint.metrics;
        self.frames_since_figures = checkpoint.frames_since_figures;
        self.dancer.pose_at(self.time, 1.0);
        self.draw_live();
        Ok(())
    }

    /// The cloth's points now as a frame to keep (f32, m), with the scene time and figures.
    pub fn cached_frame(&self) -> CachedFrame {
        CachedFrame::new(
            self.time,
            self.cloth
                .positions()
                .iter()
                .map(|p| p.as_vec3().to_array())
                .collect(),
            self.metrics,
        )
    }

    /// Fills the draw buffers with a kept `frame` instead of the live state: the skirt from its
    /// points, the avatar and capsules posed at its time. [`Scene::prepare_draw`] then gives
    /// that frame until the scene advances or is restored; the simulation itself is untouched
    /// (each frame poses the dancer afresh). A frame of another cloth (another number of
    /// points) is not drawn.
    pub fn show_frame(&mut self, frame: &CachedFrame) {
        if frame.points().len() != self.cloth.len() {
            return;
        }
        self.dancer.pose_at(frame.time_s(), 1.0);
        self.dancer.capsules_into(&mut self.draw.shown_capsules);
        let d = &mut self.draw;
        d.skirt_positions.clear();
        d.skirt_positions
            .extend(self.skirt.render.sources.iter().map(|s| {
                let mut p = DVec3::ZERO;
                for &(i, w) in s {
                    p += glam::Vec3::from(frame.points()[i as usize]).as_dvec3() * w as f64;
                }
                p.as_vec3().to_array()
            }));
        vertex_normals(&d.skirt_positions, &d.skirt_indices, &mut d.skirt_normals);
        d.skirt_fresh = true;
        d.skinned_fresh = false;
        d.avatar_fresh = false;
        d.showing_kept = true;
        self.prepare_draw();
    }

    /// True while the draw buffers hold a kept frame ([`Scene::show_frame`]).
    pub fn shows_kept_frame(&self) -> bool {
        self.draw.showing_kept
    }

    /// The capsules as drawn: those of the kept frame shown, or of the current time.
    pub fn drawn_capsules(&self) -> &[Capsule] {
        if self.draw.showing_kept {
            &self.draw.shown_capsules
        } else {
            &self.caps_now
        }
    }

    /// The drawing follows the live state again (everything to redraw).
    pub(super) fn draw_live(&mut self) {
        let d = &mut self.draw;
        d.skirt_fresh = false;
        d.avatar_fresh = false;
        d.skinned_fresh = false;
        d.showing_kept = false;
    }
}
