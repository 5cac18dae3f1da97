//! Simulated frames kept for scrubbing ([`FrameCache`]): each frame's cloth points, so that
//! going back shows a frame at once, and every [`FrameCacheSettings::checkpoint_every_s`] the
//! scene's whole moving state ([`SceneCheckpoint`]), to re-simulate from when the scene itself
//! must be at a time (to play on from there, or to reach a frame no longer kept). A
//! re-simulated frame is bit-identical to the first run as long as the physics is the same.
//!
//! **Bounded.** The frames and checkpoints together never hold more than
//! [`FrameCacheSettings::budget_bytes`] (1 GB by default). Over budget, the frames farthest in
//! time from the one just recorded go first (the cache keeps what is around the play head);
//! the checkpoints only once no other frame is left, farthest first too.
//!
//! **Invalidation** ([`Invalidation::of`] a [`ProjectChange`]): an edit of the physics
//! (fabric, solver settings) drops what follows the current time; one that changes what every
//! frame is drawn from or the drape (avatar, mesh, cut, dance, heading, looping, frame rate)
//! drops everything; an edit of name, print, colour or playback speed drops nothing (the
//! frames hold points, the print is drawn over them). The frames before a physics edit stay as
//! the history that led to it: re-simulating from a checkpoint before the edit gives the new
//! physics' frames, so the cache drops what follows that checkpoint when the scene resumes from
//! it ([`FrameCache::resume_from`]).

use crate::change::ProjectChange;
use crate::scene::{FrameMetrics, Scene, SceneCheckpoint};
use std::collections::BTreeMap;

/// The bounds of a [`FrameCache`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FrameCacheSettings {
    /// Most bytes the kept frames and checkpoints hold together.
    pub budget_bytes: usize,
    /// Scene time between two checkpoints, s: the most a seek re-simulates.
    pub checkpoint_every_s: f64,
}

/// 1 GB: the default [`FrameCacheSettings::budget_bytes`].
pub const DEFAULT_CACHE_BUDGET_BYTES: usize = 1_000_000_000;

impl Default for FrameCacheSettings {
    /// 1 GB, a checkpoint every half second.
    fn default() -> Self {
        Self {
            budget_bytes: DEFAULT_CACHE_BUDGET_BYTES,
            checkpoint_every_s: 0.5,
        }
    }
}

/// One kept frame: the scene time, the cloth's points (f32, m) and the frame's figures.
#[derive(Clone, Debug, PartialEq)]
pub struct CachedFrame {
    time_s: f64,
    points: Vec<[f32; 3]>,
    metrics: FrameMetrics,
}

impl CachedFrame {
    pub(crate) fn new(time_s: f64, points: Vec<[f32; 3]>, metrics: FrameMetrics) -> Self {
        Self {
            time_s,
            points,
            metrics,
        }
    }

    /// Scene time at the frame's end, s.
    pub fn time_s(&self) -> f64 {
        self.time_s
    }

    /// The cloth's points, m.
    pub fn points(&self) -> &[[f32; 3]] {
        &self.points
    }

    /// The frame's figures.
    pub fn metrics(&self) -> &FrameMetrics {
        &self.metrics
    }

    /// Bytes it holds, its own size included.
    pub fn bytes(&self) -> usize {
        std::mem::size_of::<Self>() + self.points.len() * std::mem::size_of::<[f32; 3]>()
    }
}

/// What an edit does to the kept frames ([`Invalidation::of`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Invalidation {
    /// Nothing kept changes (name, print, colour, playback speed).
    Nothing,
    /// The physics changed: what follows the current time goes.
    AfterNow,
    /// What every frame is drawn from, or the drape, changed: everything goes.
    All,
}

impl Invalidation {
    /// What `change` does to the kept frames (see the module doc).
    pub fn of(change: &ProjectChange) -> Invalidation {
        let ProjectChange {
            name: _,
            avatar,
            mesh_resolution,
            skirt_shape,
            layers,
            fabric,
            design_fabric: _,
            print: _,
            dance,
            heading,
            looping,
            speed: _,
            solver,
            frame_rate,
            stiffness_cap: _,
        } = *change;
        if avatar
            || mesh_resolution
            || skirt_shape
            || layers
            || dance
            || heading
            || looping
            || frame_rate
        {
            Invalidation::All
        } else if fabric || solver {
            Invalidation::AfterNow
        } else {
            Invalidation::Nothing
        }
    }
}

/// Kept frames and checkpoints of one scene, by frame number (scene time ÷ frame period).
#[derive(Clone, Debug)]
pub struct FrameCache {
    settings: FrameCacheSettings,
    /// Frame period of the frames kept, s (0 while empty).
    frame_dt: f64,
    frames: BTreeMap<i64, CachedFrame>,
    checkpoints: BTreeMap<i64, SceneCheckpoint>,
    bytes: usize,
    /// The latest frame at which the physics of the kept history changed (an edit there):
    /// re-simulating from a checkpoint before it gives other frames.
    physics_changed_at: Option<i64>,
    /// Changes whenever the kept frames do.
    revision: u64,
}

impl Default for FrameCache {
    fn default() -> Self {
        Self::new(FrameCacheSettings::default())
    }
}

impl FrameCache {
    /// An empty cache with `settings`.
    pub fn new(settings: FrameCacheSettings) -> Self {
        Self {
            settings,
            frame_dt: 0.0,
            frames: BTreeMap::new(),
            checkpoints: BTreeMap::new(),
            bytes: 0,
            physics_changed_at: None,
            revision: 0,
        }
    }

    /// Its bounds.
    pub fn settings(&self) -> FrameCacheSettings {
        self.settings
    }

    /// New bounds (frames go at once when the new budget is smaller).
    pub fn set_settings(&mut self, settings: FrameCacheSettings) {
        self.settings = settings;
        let keep = self.frames.keys().next_back().copied().unwrap_or(0);
        self.evict(keep);
    }

    fn index(&self, t: f64) -> i64 {
        (t / self.frame_dt).round() as i64
    }

    fn checkpoint_period(&self) -> i64 {
        ((self.settings.checkpoint_every_s / self.frame_dt).round() as i64).max(1)
    }

    /// Keeps the frame `scene` is at, when not kept yet, and a checkpoint when the frame falls
    /// on the checkpoint period (or no checkpoint before it is kept). Returns true when it stored
    /// something (a budget too small for it drops it again at once). A scene of another frame period empties the cache first.
    pub fn record(&mut self, scene: &Scene) -> bool {
        let dt = scene.frame_dt();
        if dt != self.frame_dt {
            self.clear();
            self.frame_dt = dt;
        }
        let i = self.index(scene.time());
        if i < 0 {
            return false;
        }
        let mut kept = false;
        if !self.frames.contains_key(&i) {
            let f = scene.cached_frame();
            self.bytes += f.bytes();
            self.frames.insert(i, f);
            kept = true;
        }
        let on_period = i % self.checkpoint_period() == 0;
        let none_before = self.checkpoints.range(..=i).next_back().is_none();
        if (on_period || none_before) && !self.checkpoints.contains_key(&i) {
            let c = scene.checkpoint();
            self.bytes += c.bytes();
            self.checkpoints.insert(i, c);
            kept = true;
        }
        if kept {
            self.revision += 1;
            self.evict(i);
        }
        kept
    }

    /// Drops frames (then checkpoints) farthest in time from frame `keep` until within budget.
    fn evict(&mut self, keep: i64) {
        while self.bytes > self.settings.budget_bytes {
            if let Some(k) = farthest(&self.frames, keep).filter(|&k| k != keep) {
                let f = self.frames.remove(&k).expect("a kept frame");
                self.bytes -= f.bytes();
            } else if let Some(k) = farthest(&self.checkpoints, keep) {
                let c = self.checkpoints.remove(&k).expect("a kept checkpoint");
                self.bytes -= c.bytes();
            } else if let Some(f) = self.frames.remove(&keep) {
                self.bytes -= f.bytes();
            } else {
                break;
            }
            self.revision += 1;
        }
    }

    /// The kept frame at scene time `t` (s), if any.
    pub fn frame_at(&self, t: f64) -> Option<&CachedFrame> {
        if self.frame_dt == 0.0 {
            return None;
        }
        self.frames.get(&self.index(t))
    }

    /// The latest checkpoint at or before scene time `t` (s), if any.
    pub fn checkpoint_before(&self, t: f64) -> Option<&SceneCheckpoint> {
        if self.frame_dt == 0.0 {
            return None;
        }
        let i = self.index(t);
        self.checkpoints.range(..=i).next_back().map(|(_, c)| c)
    }

    /// The scene resumes from the checkpoint at time `t` (s): when the kept history after it
    /// was simulated with other physics than now, what follows it goes (it will be simulated
    /// again with today's physics).
    pub fn resume_from(&mut self, t: f64) {
        if self.frame_dt == 0.0 {
            return;
        }
        let i = self.index(t);
        if self.physics_changed_at.is_some_and(|p| p > i) {
            self.drop_after(i);
            self.physics_changed_at = Some(i);
        }
    }

    /// Applies an edit `change` made at scene time `now_s` (s) (see [`Invalidation::of`]);
    /// returns what it did.
    pub fn invalidate(&mut self, change: &ProjectChange, now_s: f64) -> Invalidation {
        let what = Invalidation::of(change);
        match what {
            Invalidation::Nothing => {}
            Invalidation::All => self.clear(),
            Invalidation::AfterNow if self.frame_dt > 0.0 => {
                let i = self.index(now_s);
                self.drop_after(i);
                self.physics_changed_at = Some(i);
            }
            Invalidation::AfterNow => {}
        }
        what
    }

    fn drop_after(&mut self, i: i64) {
        let frames = self.frames.split_off(&(i + 1));
        let checkpoints = self.checkpoints.split_off(&(i + 1));
        if frames.is_empty() && checkpoints.is_empty() {
            return;
        }
        self.bytes -= frames.values().map(CachedFrame::bytes).sum::<usize>();
        self.bytes -= checkpoints
            .values()
            .map(SceneCheckpoint::bytes)
            .sum::<usize>();
        self.revision += 1;
    }

    /// Drops everything.
    pub fn clear(&mut self) {
        if !self.frames.is_empty() || !self.checkpoints.is_empty() {
            self.revision += 1;
        }
        self.frames.clear();
        self.checkpoints.clear();
        self.bytes = 0;
        self.physics_changed_at = None;
    }

    /// Bytes held by the frames and checkpoints.
    pub fn bytes(&self) -> usize {
        self.bytes
    }

    /// Frames kept.
    pub fn frames(&self) -> usize {
        self.frames.len()
    }

    /// Checkpoints kept.
    pub fn checkpoints(&self) -> usize {
        self.checkpoints.len()
    }

    /// Changes whenever the kept frames or checkpoints do.
    pub fn revision(&self) -> u64 {
        self.revision
    }

    /// The runs of consecutive kept frames as `(first, last)` scene times, s, in order: what
    /// the timeline shades.
    pub fn spans(&self) -> Vec<(f64, f64)> {
        let mut out: Vec<(i64, i64)> = Vec::new();
        for &i in self.frames.keys() {
            match out.last_mut() {
                Some((_, last)) if *last + 1 == i => *last = i,
                _ => out.push((i, i)),
            }
        }
        out.into_iter()
            .map(|(a, b)| (a as f64 * self.frame_dt, b as f64 * self.frame_dt))
            .collect()
    }
}

/// The key of `m` farthest from `keep` (the first or the last; `keep` itself only when it is
/// the one key).
fn farthest<V>(m: &BTreeMap<i64, V>, keep: i64) -> Option<i64> {
    let (lo, hi) = (*m.keys().next()?, *m.keys().next_back()?);
    Some(if (keep - lo).abs() >= (hi - keep).abs() {
        lo
    } else {
        hi
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::document::Project;
    use std::sync::OnceLock;

    /// A coarse skirt on the default project, draped, at time 0 (built once for these tests).
    fn scene() -> Scene {
        static SCENE: OnceLock<Scene> = OnceLock::new();
        SCENE
            .get_or_init(|| {
                let mut p = Project::default();
                p.simulation.mesh.spacing_m = 0.05;
                p.simulation.mesh.render_subdivisions = 1;
                Scene::build(&p, std::path::Path::new(".")).expect("the default project builds")
            })
            .clone()
    }

    fn bits(scene: &Scene) -> Vec<[u64; 3]> {
        scene
            .cloth()
            .positions()
            .iter()
            .map(|p| [p.x.to_bits(), p.y.to_bits(), p.z.to_bits()])
            .collect()
    }

    /// The coarse scene, its frame step (s) and a cache of the default budget that keeps a
    /// checkpoint every `frames` frames, with the scene's first frame recorded.
    fn recording(frames: u32) -> (Scene, f64, FrameCache) {
        let s = scene();
        let dt = s.frame_dt();
        let mut cache = FrameCache::new(FrameCacheSettings {
            checkpoint_every_s: f64::from(frames) * dt,
            ..FrameCacheSettings::default()
        });
        cache.record(&s);
        (s, dt, cache)
    }

    fn advance_recording(scene: &mut Scene, cache: &mut FrameCache, frames: usize) {
        for _ in 0..frames {
            scene.step_frame();
            cache.record(scene);
        }
    }

    #[test]
    fn a_frame_re_simulated_from_a_checkpoint_is_bit_identical_to_the_first_run() {
        let (mut s, dt, mut cache) = recording(4);
        let mut first = Vec::new();
        for _ in 0..14 {
            s.step_frame();
            cache.record(&s);
            first.push(bits(&s));
        }
        assert_eq!(cache.frames(), 15);
        assert_eq!(cache.checkpoints(), 4, "frames 0, 4, 8 and 12");
        // back to frame 6: the checkpoint of frame 4, then two frames, with a kept frame shown
        // in between (drawing it does not touch the simulation)
        let t6 = 6.0 * dt;
        let c = cache
            .checkpoint_before(t6)
            .expect("a checkpoint before")
            .clone();
        assert!((c.time_s() - 4.0 * dt).abs() < 1e-9);
        s.restore(&c).expect("same scene");
        assert_eq!(bits(&s), first[3], "the checkpoint is the state of frame 4");
        let kept = cache.frame_at(t6).expect("frame 6 is kept").clone();
        for k in 5..=14 {
            s.show_frame(&kept);
            assert!(s.shows_kept_frame());
            s.step_frame();
            assert!(!s.shows_kept_frame());
            assert_eq!(bits(&s), first[k - 1], "frame {k} again, bit for bit");
            assert!(!cache.record(&s), "already kept: nothing new");
        }
        let again = s.cached_frame();
        let kept = cache.frame_at(14.0 * dt).expect("frame 14 is kept");
        assert!(
            again.points() == kept.points(),
            "the kept points are the re-simulated ones"
        );
        assert_eq!(again.metrics().energy_j, kept.metrics().energy_j);
    }

    #[test]
    fn the_bytes_never_exceed_the_budget_and_checkpoints_outlive_frames() {
        let mut s = scene();
        let dt = s.frame_dt();
        let frame = s.cached_frame().bytes();
        let checkpoint = s.checkpoint().bytes();
        // room for four checkpoints and eight frames
        let budget = 4 * checkpoint + 8 * frame;
        let settings = |budget_bytes| FrameCacheSettings {
            budget_bytes,
            checkpoint_every_s: 10.0 * dt,
        };
        let mut cache = FrameCache::new(settings(budget));
        cache.record(&s);
        for _ in 0..30 {
            s.step_frame();
            cache.record(&s);
            assert!(cache.bytes() <= budget, "{} > {budget}", cache.bytes());
            assert!(
                cache.frame_at(s.time()).is_some(),
                "the newest frame is kept"
            );
        }
        // the oldest frames went; the checkpoints of frames 0, 10, 20 and 30 stayed
        assert_eq!(cache.checkpoints(), 4);
        assert_eq!(cache.frames(), 8);
        assert!((23..=30).all(|k| cache.frame_at(k as f64 * dt).is_some()));
        assert!(cache.frame_at(22.0 * dt).is_none());
        assert_eq!(cache.spans().len(), 1, "one run up to the play head");
        assert!((cache.spans()[0].0 - 23.0 * dt).abs() < 1e-9);
        assert!((cache.checkpoint_before(9.0 * dt).unwrap().time_s()).abs() < 1e-9);
        // a smaller budget: the frames but the newest go, then the farthest checkpoints
        cache.set_settings(settings(2 * checkpoint + frame));
        assert_eq!((cache.frames(), cache.checkpoints()), (1, 2));
        assert!(cache.checkpoint_before(9.0 * dt).is_none());
        assert!((cache.checkpoint_before(29.0 * dt).unwrap().time_s() - 20.0 * dt).abs() < 1e-9);
        // a budget below one frame keeps nothing
        cache.set_settings(settings(frame - 1));
        assert_eq!(
            (cache.frames(), cache.checkpoints(), cache.bytes()),
            (0, 0, 0)
        );
        s.step_frame();
        assert!(!cache.record(&s) || cache.bytes() == 0);
        assert_eq!(
            (cache.frames(), cache.checkpoints(), cache.bytes()),
            (0, 0, 0)
        );
    }

    #[test]
    fn each_kind_of_edit_invalidates_what_its_rule_says() {
        let flag = |set: fn(&mut ProjectChange)| {
            let mut c = ProjectChange::default();
            set(&mut c);
            Invalidation::of(&c)
        };
        use Invalidation::*;
        assert_eq!(flag(|c| c.name = true), Nothing);
        assert_eq!(flag(|c| c.print = true), Nothing);
        assert_eq!(flag(|c| c.design_fabric = true), Nothing);
        assert_eq!(flag(|c| c.speed = true), Nothing);
        assert_eq!(flag(|c| c.stiffness_cap = true), Nothing);
        assert_eq!(flag(|c| c.fabric = true), AfterNow);
        assert_eq!(flag(|c| c.solver = true), AfterNow);
        assert_eq!(flag(|c| c.avatar = true), All);
        assert_eq!(flag(|c| c.mesh_resolution = true), All);
        assert_eq!(flag(|c| c.skirt_shape = true), All);
        assert_eq!(flag(|c| c.dance = true), All);
        assert_eq!(flag(|c| c.heading = true), All);
        assert_eq!(flag(|c| c.looping = true), All);
        assert_eq!(flag(|c| c.frame_rate = true), All);
        // the real diff of a colour edit and of a fabric edit
        let p = Project::default();
        let mut colour = p.clone();
        colour.costume.pau.print.ground = [10, 200, 30];
        assert_eq!(
            Invalidation::of(&ProjectChange::between(&p, &colour)),
            Nothing
        );
        let mut fabric = p.clone();
        fabric.costume.pau.fabric = pattern::Fabric::preset(pattern::FabricPreset::Chiffon);
        assert_eq!(
            Invalidation::of(&ProjectChange::between(&p, &fabric)),
            AfterNow
        );

        let (mut s, dt, mut cache) = recording(4);
        advance_recording(&mut s, &mut cache, 12);
        let (frames, bytes, rev) = (cache.frames(), cache.bytes(), cache.revision());
        let print = ProjectChange::between(&p, &colour);
        assert_eq!(cache.invalidate(&print, 6.0 * dt), Nothing);
        assert_eq!(
            (cache.frames(), cache.bytes(), cache.revision()),
            (frames, bytes, rev)
        );
        // a fabric edit at frame 6: frames 7.. and the checkpoint of frame 8 go
        let physics = ProjectChange::between(&p, &fabric);
        assert_eq!(cache.invalidate(&physics, 6.0 * dt), AfterNow);
        assert_eq!(cache.frames(), 7);
        assert!(cache.frame_at(6.0 * dt).is_some() && cache.frame_at(7.0 * dt).is_none());
        assert_eq!(cache.checkpoints(), 2);
        assert!(cache.bytes() < bytes && cache.revision() > rev);
        // resuming from the checkpoint of frame 4 (before the edit): frames 5 and 6, of the
        // old physics, go too; resuming from it again drops nothing more
        cache.resume_from(4.0 * dt);
        assert_eq!(cache.frames(), 5);
        assert!(cache.frame_at(4.0 * dt).is_some() && cache.frame_at(5.0 * dt).is_none());
        cache.resume_from(4.0 * dt);
        assert_eq!(cache.frames(), 5);
        let dance = ProjectChange {
            dance: true,
            ..ProjectChange::default()
        };
        assert_eq!(cache.invalidate(&dance, 4.0 * dt), All);
        assert_eq!(
            (cache.frames(), cache.checkpoints(), cache.bytes()),
            (0, 0, 0)
        );
        assert!(cache.spans().is_empty());
    }
}
