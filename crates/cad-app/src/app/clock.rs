//! The dance clock of the window: wall time × the project's speed factor, advanced in whole
//! pipeline frames within a per-frame work budget (beyond it the dance slows down rather than
//! freezing the window), play and pause, and seeks spread over several UI frames. Every frame
//! it simulates goes into the frame cache ([`FrameCache::record`]).

use super::stats::Sample;
use project::{FrameCache, Scene};
use std::time::Instant;

/// Most wall time spent simulating per UI frame, s: beyond it the dance clock slows down
/// rather than freezing the window.
pub const FRAME_BUDGET_S: f64 = 0.030;

/// Longest UI frame gap the clock follows, s (after a stall the dance does not jump).
const MAX_WALL_DT_S: f64 = 0.1;

/// Where the dance is at scene time `time_s` (s): the time into the current pass of the dance,
/// s, and the pass (1 = the first). A looping dance starts a new pass every
/// `motion.dance.duration_s()`; one that does not loop stays at its end. The timeline and the
/// view's clock both show this, so they agree.
pub fn dance_position(time_s: f64, motion: &project::Motion) -> (f64, u64) {
    let duration = f64::from(motion.dance.duration_s()).max(0.01);
    let time_s = time_s.max(0.0);
    if motion.looping {
        let pass = (time_s / duration).floor();
        (time_s - pass * duration, pass as u64 + 1)
    } else {
        (time_s.min(duration), 1)
    }
}

/// Play state, the time owed to the scene, and a pending seek.
pub struct DanceClock {
    playing: bool,
    /// Simulated time owed to the clock, s (less than one frame).
    debt_s: f64,
    slowed: bool,
    /// Dance time a seek is working towards, s.
    seek_target: Option<f64>,
    /// Scene time at which the cloth became non-finite (NaN or ∞), s: the clock stopped there
    /// and stays stopped until the drape is reset.
    non_finite_at: Option<f64>,
}

impl Default for DanceClock {
    /// Playing, nothing owed, no seek.
    fn default() -> Self {
        Self {
            playing: true,
            debt_s: 0.0,
            slowed: false,
            seek_target: None,
            non_finite_at: None,
        }
    }
}

impl DanceClock {
    /// Advances `scene` by `wall_dt` s of wall time × the speed factor (when playing), within
    /// the frame budget, keeping each frame in `cache`; returns this frame's figures when
    /// playing. A cloth that becomes non-finite stops the clock ([`DanceClock::non_finite_at`]).
    pub fn advance(
        &mut self,
        scene: &mut Scene,
        wall_dt: f64,
        cache: &mut FrameCache,
    ) -> Option<Sample> {
        if !self.playing || self.non_finite_at.is_some() {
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
            if metrics.finite {
                cache.record(scene);
            }
            want -= frame_dt;
            advanced += frame_dt;
            if !metrics.finite {
                self.stop_non_finite(scene.time());
                want = 0.0;
                break;
            }
        }
        // Over budget: drop the rest, so the dance clock runs slower than the wall clock.
        self.debt_s = if over_budget { 0.0 } else { want };
        self.slowed = over_budget;
        let duration = scene.project().motion.dance.duration_s() as f64;
        if !scene.project().motion.looping && scene.time() >= duration {
            self.playing = false;
        }
        Some(Sample {
            dance_time_s: scene.time(),
            sim_ms: start.elapsed().as_secs_f64() * 1e3,
            sim_advanced_s: advanced,
            wall_dt_s: wall_dt,
            particles: metrics.particles,
            max_penetration_m: metrics.max_penetration_m,
            skin_penetration_m: metrics.skin_penetration_m,
            skin_points_inside: metrics.skin_points_inside,
            strain: [metrics.strain.mean, metrics.strain.p99, metrics.strain.max],
            fabric_softened_by: scene
                .project()
                .simulation
                .stretch_softening(&scene.project().costume.pau.fabric),
            energy_j: metrics.energy_j,
            self_intersections: metrics.self_intersections,
            finite: metrics.finite,
            capsules: metrics.capsules,
            fit_poke_out_m: metrics.fit_max_poke_out_m,
            fit_mean_gap_m: metrics.fit_mean_gap_m,
        })
    }

    /// Starts `scene` again from the drape.
    pub fn reset_drape(&mut self, scene: &mut Scene) {
        scene.reset_drape();
        self.seek_target = None;
        self.debt_s = 0.0;
        self.non_finite_at = None;
    }

    fn stop_non_finite(&mut self, time_s: f64) {
        self.non_finite_at = Some(time_s);
        self.playing = false;
        self.seek_target = None;
        self.debt_s = 0.0;
    }

    /// Scene time at which the cloth became NaN or ∞, s, once it has: the clock is stopped
    /// until [`DanceClock::reset_drape`] (a seek from the drape also starts clean).
    pub fn non_finite_at(&self) -> Option<f64> {
        self.non_finite_at
    }

    /// Sets out for dance time `t` (s): cloth motion depends on its history, so the scene is
    /// re-simulated up to `t` (from the drape when going back: the caller restores a checkpoint
    /// before `t` first when it has one), a budget's worth per UI frame
    /// ([`DanceClock::continue_seek`]).
    pub fn seek(&mut self, scene: &mut Scene, t: f64) {
        let t = t.max(0.0);
        if t < scene.time() || self.non_finite_at.is_some() {
            scene.reset_drape();
            self.non_finite_at = None;
        }
        self.seek_target = Some(t);
        self.debt_s = 0.0;
    }

    /// The scene was put back to a checkpoint (finite, before any blow-up): the clock is no
    /// longer stopped by one.
    pub fn restored(&mut self) {
        self.non_finite_at = None;
        self.debt_s = 0.0;
    }

    /// The dance time a pending seek works towards, s.
    pub fn seek_target(&self) -> Option<f64> {
        self.seek_target
    }

    /// Works towards a pending seek within the frame budget, keeping each frame in `cache`;
    /// true while one is still pending.
    pub fn continue_seek(&mut self, scene: &mut Scene, cache: &mut FrameCache) -> bool {
        let Some(target) = self.seek_target else {
            return false;
        };
        let dt = scene.frame_dt();
        let start = Instant::now();
        while scene.time() + 0.5 * dt < target {
            if start.elapsed().as_secs_f64() > FRAME_BUDGET_S {
                return true;
            }
            if !scene.advance(dt).finite {
                self.stop_non_finite(scene.time());
                return false;
            }
            cache.record(scene);
        }
        self.seek_target = None;
        false
    }

    /// True while the dance plays.
    pub fn is_playing(&self) -> bool {
        self.playing
    }

    /// Plays (true) or pauses.
    pub fn set_playing(&mut self, on: bool) {
        self.playing = on && self.non_finite_at.is_none();
        self.debt_s = 0.0;
    }

    /// True while the simulation cannot keep up and the dance clock runs slow.
    pub fn is_slowed(&self) -> bool {
        self.slowed && self.playing
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_dance_position_wraps_a_looping_dance_and_stops_one_that_does_not() {
        let mut motion = project::Project::default().motion;
        let d = f64::from(motion.dance.duration_s());
        motion.looping = true;
        let (t, pass) = dance_position(2.0 * d + 1.42, &motion);
        assert!((t - 1.42).abs() < 1e-9 && pass == 3, "{t} {pass}");
        assert_eq!(dance_position(0.5, &motion), (0.5, 1));
        motion.looping = false;
        assert_eq!(dance_position(2.0 * d + 1.42, &motion), (d, 1));
    }
}
