//! The simulation on its own thread: the worker owns the scene host (the running [`Scene`] and
//! its background rebuilds), the dance clock and the draw cache; the window sends it
//! [`Command`]s (edits, play and pause, seeks, the wall time that passed) and reads the latest
//! finished frame and figures it published ([`Published`]). The lock around what is published
//! is held only to copy or swap plain data, never during a step, so the window draws at the
//! display's rate whatever the cloth costs.
//!
//! Every frame the worker simulates goes into its frame cache ([`FrameCache`]): a seek to a
//! kept frame draws it at once, while the worker puts the scene back to the checkpoint before it
//! and re-simulates up to it (bit-identical) in the background, so playing on continues from
//! there; a seek elsewhere re-simulates from the nearest checkpoint before it (from the drape
//! without one). Edits drop what [`project::Invalidation::of`] says; a new scene empties it.
//!
//! The worker works only when it has something to do: it blocks on its command queue while
//! paused with no seek and no build, so a paused window costs no CPU.
//!
//! Asynchronous (the window), the worker keeps the dance on its own wall clock: while playing it
//! advances the frames owed since its last round and sleeps until the next one is due, so the
//! dance keeps time however slowly the window draws. A *synchronous* handle
//! ([`SimulationWorker::set_synchronous`]) waits after each command until the worker has handled
//! it, and the dance advances only by the wall time the window reports ([`Command::Advance`]):
//! batch rendering and the window's tests, which check frame by frame what a step did, use it.

use super::clock::DanceClock;
use super::draw_cache::DrawCache;
use super::scene_host::{Arrived, Edited, SceneHost};
use super::stats::Sample;
use crate::viewport::{FrameView, Overlays};
#[cfg(test)]
use project::Scene;
use project::{BuildProgress, CachedFrame, FrameCache, Project};
use std::path::PathBuf;
use std::sync::mpsc::{Receiver, RecvTimeoutError, Sender, TryRecvError, channel};
use std::sync::{Arc, Condvar, Mutex, MutexGuard};
use std::time::{Duration, Instant};

/// How often the worker looks at a running background build, s.
const BUILD_POLL: Duration = Duration::from_millis(5);

/// A question to the scene, answered on the worker's thread (tests).
#[cfg(test)]
type Inspect = Box<dyn FnOnce(Option<&Scene>) + Send>;

/// Asks the window for a repaint (egui's `request_repaint`), from the simulation thread.
pub type Waker = Box<dyn Fn() + Send>;

/// What the window asks of the simulation.
pub enum Command {
    /// The design changed from `before` to `after` (paths relative to `base_dir`).
    Edit {
        before: Box<Project>,
        after: Box<Project>,
        base_dir: PathBuf,
    },
    /// `wall_dt` seconds of wall time passed in the window (the dance's clock when the worker
    /// does not keep its own).
    Advance { wall_dt: f64 },
    /// Keep the dance on the worker's own wall clock (true) or on the reported wall time.
    OwnClock(bool),
    /// Play (true) or pause.
    SetPlaying(bool),
    /// Play when paused, pause when playing.
    TogglePlay,
    /// Go to dance time `t` (s): a kept frame is drawn at once; the re-simulation from the
    /// checkpoint before `t` takes a frame budget's worth per round.
    Seek(f64),
    /// Go to dance time `t` (s) at once.
    SeekNow(f64),
    /// Start the cloth again from rest.
    ResetDrape,
    /// The frame cache's budget, bytes.
    CacheBudget(usize),
    /// Step the cloth on this many threads from now on (the running scene and every later one).
    Threads(usize),
    /// Call this after every round that changed what the window shows (a new frame, figures,
    /// a build's progress...), so that the window repaints when there is something new
    /// instead of drawing the same frame again and again.
    Waker(Waker),
    /// The layers the frame is drawn with.
    Overlays(Overlays),
    /// Run a closure on the scene.
    #[cfg(test)]
    Inspect(Inspect),
}

/// An edit the scene refused, reported after the fact: the window takes it back when the
/// design is still `after`.
#[derive(Clone, Debug)]
pub struct Refusal {
    /// The design before the edit (what the scene still shows).
    pub before: Project,
    /// The refused design.
    pub after: Project,
    /// Why, for the status line.
    pub why: String,
}

/// What the worker published after its last round.
#[derive(Clone)]
pub struct Published {
    /// Commands handled so far.
    pub handled: u64,
    /// The latest finished frame.
    pub frame: Arc<FrameView>,
    /// Scene time, s.
    pub dance_time_s: f64,
    /// The dance plays.
    pub playing: bool,
    /// The cloth could not keep up in the last round: the dance clock ran slow.
    pub slowed: bool,
    /// Scene time at which the cloth became NaN or ∞, s.
    pub non_finite_at: Option<f64>,
    /// The dance time a pending seek works towards, s.
    pub seek_target: Option<f64>,
    /// A background build runs.
    pub building: bool,
    /// How far it has come.
    pub build_progress: Option<BuildProgress>,
    /// A scene exists.
    pub has_scene: bool,
    /// Length of one pass of the motion playing (the dance or the clip), s; `None` before the
    /// first scene is built.
    pub motion_duration_s: Option<f64>,
    /// The body the skirt is cut for.
    pub body: Option<pattern::BodyMeasurements>,
    /// Simulation frames' figures since the window last took them.
    pub samples: Vec<Sample>,
    /// The last thing to tell the user, until the window takes it.
    pub problem: Option<String>,
    /// Edits refused since the window last looked.
    pub refusals: Vec<Refusal>,
    /// Simulation frames advanced since the worker started (a measure of its work).
    pub frames_advanced: u64,
    /// Rounds the worker went through (one per wake-up).
    pub rounds: u64,
    /// The runs of kept frames, `(first, last)` scene times, s (the timeline shades them).
    pub cache_spans: Arc<Vec<(f64, f64)>>,
    /// Bytes the frame cache holds, and its budget.
    pub cache_bytes: usize,
    /// The frame cache's budget, bytes.
    pub cache_budget_bytes: usize,
    /// A kept frame at this scene time (s) is drawn while the scene re-simulates up to it.
    pub kept_frame_shown_s: Option<f64>,
    /// The checkpoint (scene time, s) the pending seek re-simulates from, when it restored one.
    pub resimulating_from_s: Option<f64>,
}

impl Default for Published {
    fn default() -> Self {
        Self {
            handled: 0,
            frame: Arc::new(FrameView::default()),
            dance_time_s: 0.0,
            playing: true,
            slowed: false,
            non_finite_at: None,
            seek_target: None,
            building: true,
            build_progress: None,
            has_scene: false,
            motion_duration_s: None,
            body: None,
            samples: Vec::new(),
            problem: None,
            refusals: Vec::new(),
            frames_advanced: 0,
            rounds: 0,
            cache_spans: Arc::new(Vec::new()),
            cache_bytes: 0,
            cache_budget_bytes: 0,
            kept_frame_shown_s: None,
            resimulating_from_s: None,
        }
    }
}

/// The published state and the signal of a new round.
#[derive(Default)]
struct Shared {
    state: Mutex<Published>,
    round: Condvar,
}

impl Shared {
    fn lock(&self) -> MutexGuard<'_, Published> {
        self.state.lock().unwrap_or_else(|e| e.into_inner())
    }
}

/// The window's handle on the simulation thread.
pub struct SimulationWorker {
    tx: Sender<Command>,
    shared: Arc<Shared>,
    /// Commands sent so far.
    sent: u64,
    synchronous: bool,
}

impl SimulationWorker {
    /// Starts the thread, which starts building the scene of `project` (paths relative to
    /// `base_dir`), asynchronous, on its own clock. Dropping the handle ends the thread after
    /// its current round.
    pub fn spawn(project: &Project, base_dir: PathBuf) -> Self {
        let (tx, rx) = channel();
        let shared = Arc::new(Shared::default());
        let host = SceneHost::new(project, base_dir);
        let worker = Worker {
            host,
            clock: DanceClock::default(),
            draw: DrawCache::default(),
            overlays: Overlays::default(),
            owed_wall_s: 0.0,
            own_clock: None,
            frames_advanced: 0,
            out: Outbox::default(),
            cache: FrameCache::default(),
            shown: None,
            resimulating_from_s: None,
            spans: (u64::MAX, Arc::new(Vec::new())),
            waker: None,
        };
        let s = Arc::clone(&shared);
        std::thread::Builder::new()
            .name("hula-cad simulation".into())
            .spawn(move || worker.run(&rx, &s))
            .expect("spawn the simulation thread");
        Self {
            tx,
            shared,
            sent: 0,
            synchronous: false,
        }
        .on_own_clock()
    }

    fn on_own_clock(mut self) -> Self {
        self.send(Command::OwnClock(true));
        self
    }

    /// Synchronous: every command waits until the worker has handled it.
    pub fn set_synchronous(&mut self, on: bool) {
        self.send(Command::OwnClock(!on));
        self.synchronous = on;
        if on {
            self.settle();
        }
    }

    /// True when every command waits for the worker.
    pub fn is_synchronous(&self) -> bool {
        self.synchronous
    }

    /// Sends `command` (and waits for it when synchronous).
    pub fn send(&mut self, command: Command) {
        if self.tx.send(command).is_ok() {
            self.sent += 1;
        }
        if self.synchronous {
            self.settle();
        }
    }

    /// Waits until the worker has handled every command sent so far.
    pub fn settle(&self) {
        let mut st = self.shared.lock();
        while st.handled < self.sent {
            st = self
                .shared
                .round
                .wait(st)
                .unwrap_or_else(|e| e.into_inner());
        }
    }

    /// Waits until no build runs (after every command sent so far is handled).
    pub fn wait_for_build(&self) {
        self.settle();
        let mut st = self.shared.lock();
        while st.building {
            st = self
                .shared
                .round
                .wait(st)
                .unwrap_or_else(|e| e.into_inner());
        }
    }

    /// What the worker published last (the lock is held only while `f` reads it).
    pub fn read<R>(&self, f: impl FnOnce(&mut Published) -> R) -> R {
        f(&mut self.shared.lock())
    }

    /// Runs `f` on the scene on the worker's thread and waits for its answer.
    #[cfg(test)]
    pub fn inspect<R: Send + 'static>(
        &mut self,
        f: impl FnOnce(Option<&Scene>) -> R + Send + 'static,
    ) -> R {
        let (tx, rx) = channel();
        self.send(Command::Inspect(Box::new(move |s| {
            let _ = tx.send(f(s));
        })));
        rx.recv().expect("the simulation thread answers")
    }
}

/// What a round leaves for the window besides the state.
#[derive(Default)]
struct Outbox {
    samples: Vec<Sample>,
    /// `Some(None)`: clear the message; `Some(Some(m))`: say `m`.
    problem: Option<Option<String>>,
    refusals: Vec<Refusal>,
}

/// The simulation thread's state.
struct Worker {
    host: SceneHost,
    clock: DanceClock,
    draw: DrawCache,
    overlays: Overlays,
    /// Wall time the window reported and the clock has not yet been given, s.
    owed_wall_s: f64,
    /// On its own clock: the wall time of the last round that owed the dance time (none when
    /// on the reported wall time).
    own_clock: Option<Option<Instant>>,
    frames_advanced: u64,
    out: Outbox,
    /// The frames simulated so far, and checkpoints to re-simulate from.
    cache: FrameCache,
    /// The kept frame drawn while a seek re-simulates up to it.
    shown: Option<CachedFrame>,
    /// The checkpoint time (s) the pending seek started from.
    resimulating_from_s: Option<f64>,
    /// The cache revision the spans were taken at, and the spans.
    spans: (u64, Arc<Vec<(f64, f64)>>),
    /// Asks the window to repaint after a round that changed what it shows.
    waker: Option<Waker>,
}

/// What the window shows of the published state: a round that leaves it as it was (a command
/// that changed nothing the window draws) needs no repaint.
fn shown(p: &Published) -> impl PartialEq + use<> {
    (
        Arc::as_ptr(&p.frame),
        (p.playing, p.slowed, p.building, p.has_scene),
        (p.seek_target, p.non_finite_at, p.kept_frame_shown_s),
        p.build_progress,
        (Arc::as_ptr(&p.cache_spans), p.cache_bytes),
    )
}

impl Worker {
    fn run(mut self, rx: &Receiver<Command>, shared: &Shared) {
        loop {
            let mut handled = 0u64;
            // Wait for work: block when idle, look at a build now and then.
            let first = if let Some(wait) = self.until_next_frame() {
                match rx.recv_timeout(wait) {
                    Ok(c) => Some(c),
                    Err(RecvTimeoutError::Timeout) => None,
                    Err(RecvTimeoutError::Disconnected) => return,
                }
            } else if self.has_work() {
                None
            } else if self.host.is_building() {
                match rx.recv_timeout(BUILD_POLL) {
                    Ok(c) => Some(c),
                    Err(RecvTimeoutError::Timeout) => None,
                    Err(RecvTimeoutError::Disconnected) => return,
                }
            } else {
                match rx.recv() {
                    Ok(c) => Some(c),
                    Err(_) => return,
                }
            };
            if let Some(c) = first {
                self.handle(c);
                handled += 1;
            }
            loop {
                match rx.try_recv() {
                    Ok(c) => {
                        self.handle(c);
                        handled += 1;
                    }
                    Err(TryRecvError::Empty) => break,
                    Err(TryRecvError::Disconnected) => return,
                }
            }
            self.work();
            self.publish(shared, handled);
        }
    }

    /// Something to do without a new command: a seek, or wall time owed to a playing dance.
    fn has_work(&self) -> bool {
        let playing = self.clock.is_playing() && self.clock.non_finite_at().is_none();
        self.host.scene().is_some()
            && (self.clock.seek_target().is_some()
                || (playing && (self.owed_wall_s > 0.0 || self.own_clock.is_some())))
    }

    /// On its own clock, playing, with no frame owed yet: how long until one is.
    fn until_next_frame(&self) -> Option<Duration> {
        let last = (*self.own_clock.as_ref()?)?;
        let scene = self.host.scene()?;
        if !self.has_work() || self.clock.seek_target().is_some() {
            return None;
        }
        let speed = scene.project().motion.speed;
        if speed.is_nan() || speed <= 0.0 {
            // a dance at speed 0 never owes a frame: wait for a command
            return Some(Duration::from_secs(3600));
        }
        let due = scene.frame_dt() / speed;
        let waited = last.elapsed().as_secs_f64();
        (waited < due).then(|| Duration::from_secs_f64(due - waited))
    }

    fn handle(&mut self, command: Command) {
        match command {
            Command::Edit {
                before,
                after,
                base_dir,
            } => self.edit(*before, *after, base_dir),
            Command::Advance { wall_dt } => {
                if self.own_clock.is_none() && wall_dt.is_finite() && wall_dt > 0.0 {
                    self.owed_wall_s += wall_dt;
                }
            }
            Command::OwnClock(on) => {
                self.own_clock = on.then_some(None);
                self.owed_wall_s = 0.0;
            }
            Command::SetPlaying(on) => self.set_playing(on),
            Command::TogglePlay => self.set_playing(!self.clock.is_playing()),
            Command::Seek(t) => self.seek(t),
            Command::SeekNow(t) => {
                self.seek(t);
                if let Some(s) = self.host.scene_mut() {
                    while self.clock.continue_seek(s, &mut self.cache) {}
                }
                self.seek_done();
            }
            Command::ResetDrape => {
                if let Some(s) = self.host.scene_mut() {
                    self.clock.reset_drape(s);
                    // the drape as first simulated (the integrator's carried state too)
                    if let Some(c) = self.cache.checkpoint_before(0.0)
                        && c.time_s() == 0.0
                        && s.restore(c).is_ok()
                    {
                        self.cache.resume_from(0.0);
                    }
                    self.seek_done();
                    self.draw.moved();
                }
            }
            Command::Overlays(o) => self.overlays = o,
            Command::CacheBudget(bytes) => {
                let settings = self.cache.settings();
                self.cache.set_settings(project::FrameCacheSettings {
                    budget_bytes: bytes,
                    ..settings
                });
            }
            Command::Threads(n) => self.host.set_threads(n),
            Command::Waker(w) => self.waker = Some(w),
            #[cfg(test)]
            Command::Inspect(f) => f(self.host.scene()),
        }
    }

    /// Sets out for dance time `t` (s): draws the kept frame there at once, if any; puts the
    /// scene back to the checkpoint before `t` when that saves re-simulation (going back, or
    /// far ahead); the clock re-simulates the rest in the following rounds.
    fn seek(&mut self, t: f64) {
        let Some(scene) = self.host.scene_mut() else {
            return;
        };
        let t = t.max(0.0);
        let half = 0.5 * scene.frame_dt();
        self.shown = self.cache.frame_at(t).cloned();
        self.resimulating_from_s = None;
        if let Some(c) = self.cache.checkpoint_before(t) {
            let back = t + half < scene.time() || self.clock.non_finite_at().is_some();
            let ahead = c.time_s() > scene.time() + half;
            if (back || ahead) && scene.restore(c).is_ok() {
                let from = c.time_s();
                self.cache.resume_from(from);
                self.clock.restored();
                self.resimulating_from_s = Some(from);
            }
        }
        self.clock.seek(scene, t);
        if let Some(f) = &self.shown {
            scene.show_frame(f);
        }
        self.draw.moved();
    }

    /// No seek pending any more: the scene is drawn live again.
    fn seek_done(&mut self) {
        self.shown = None;
        self.resimulating_from_s = None;
    }

    fn set_playing(&mut self, on: bool) {
        self.clock.set_playing(on);
        self.owed_wall_s = 0.0;
        if let Some(last) = &mut self.own_clock {
            *last = None;
        }
    }

    fn edit(&mut self, before: Project, after: Project, base_dir: PathBuf) {
        let had_scene = self.host.scene().is_some();
        match self.host.project_changed(&before, &after, base_dir) {
            Edited::Live {
                change,
                print,
                cloth,
            } => {
                self.out.problem = Some(None);
                let now = self.host.dance_time();
                self.cache.invalidate(&change, now);
                if print {
                    self.draw.print_changed();
                }
                if cloth {
                    self.draw.moved();
                }
            }
            Edited::Rebuilding(why) if had_scene => {
                self.out.problem = Some(Some(format!("rebuilding the scene: {why}")));
            }
            Edited::Rebuilding(_) => {}
            Edited::Refused(e) => self.out.refusals.push(Refusal {
                before,
                after,
                why: format!("not applied: {e}"),
            }),
        }
    }

    /// One round: a finished build, a seek's budget, the owed wall time, the frame to draw.
    fn work(&mut self) {
        self.poll_builder();
        let mut owed = std::mem::take(&mut self.owed_wall_s);
        if let Some(last) = &mut self.own_clock {
            // the wall time since the last round (none owed on the first round after a pause)
            let now = Instant::now();
            owed = last.map_or(0.0, |t| (now - t).as_secs_f64());
            *last = (self.clock.is_playing() && self.host.scene().is_some()).then_some(now);
        }
        if let Some(scene) = self.host.scene_mut() {
            let t0 = scene.time();
            let seeking = self.clock.seek_target().is_some() && {
                self.draw.moved();
                self.clock.continue_seek(scene, &mut self.cache)
            };
            match (&self.shown, seeking) {
                // still on the way: the kept frame stays on screen
                (Some(f), true) => scene.show_frame(f),
                (_, true) => {}
                (_, false) => {
                    self.shown = None;
                    self.resimulating_from_s = None;
                }
            }
            if !seeking && let Some(sample) = self.clock.advance(scene, owed, &mut self.cache) {
                if sample.sim_advanced_s > 0.0 {
                    self.draw.moved();
                }
                self.out.samples.push(sample);
            }
            let frames = ((scene.time() - t0).abs() / scene.frame_dt()).round();
            self.frames_advanced += frames as u64;
        }
    }

    fn poll_builder(&mut self) {
        match self.host.poll() {
            None => {}
            Some(Arrived::Scene {
                rebuilding,
                refused,
            }) => {
                self.draw.scene_replaced();
                self.cache.clear();
                self.seek_done();
                if let Some(s) = self.host.scene() {
                    self.cache.record(s);
                }
                self.out.problem = Some(match (rebuilding, refused) {
                    (Some(why), _) => Some(format!("rebuilding the scene: {why}")),
                    (None, Some(e)) => Some(format!("not applied: {e}")),
                    (None, None) => None,
                });
            }
            Some(Arrived::Failed(e)) => {
                self.out.problem = Some(Some(format!("could not build the scene: {e}")));
            }
        }
    }

    fn publish(&mut self, shared: &Shared, handled: u64) {
        let frame = self.draw.view(self.host.scene_mut(), self.overlays);
        let body = self.host.scene().map(|s| s.waist_fit().body.measurements);
        let out = std::mem::take(&mut self.out);
        if self.spans.0 != self.cache.revision() {
            self.spans = (self.cache.revision(), Arc::new(self.cache.spans()));
        }
        let news = !out.samples.is_empty() || out.problem.is_some() || !out.refusals.is_empty();
        let changed;
        {
            let mut st = shared.lock();
            let before = shown(&st);
            st.handled += handled;
            st.frame = frame;
            st.dance_time_s = self.host.dance_time();
            st.playing = self.clock.is_playing();
            st.slowed = self.clock.is_slowed();
            st.non_finite_at = self.clock.non_finite_at();
            st.seek_target = self.clock.seek_target();
            st.building = self.host.is_building();
            st.build_progress = self.host.build_progress();
            st.has_scene = self.host.scene().is_some();
            st.motion_duration_s = self
                .host
                .scene()
                .and_then(|s| s.dancer().player.duration_s())
                .map(f64::from);
            st.body = body;
            st.samples.extend(out.samples);
            if let Some(p) = out.problem {
                st.problem = p;
            }
            st.refusals.extend(out.refusals);
            st.frames_advanced = self.frames_advanced;
            st.rounds += 1;
            st.cache_spans = Arc::clone(&self.spans.1);
            st.cache_bytes = self.cache.bytes();
            st.cache_budget_bytes = self.cache.settings().budget_bytes;
            st.kept_frame_shown_s = self.shown.as_ref().map(CachedFrame::time_s);
            st.resimulating_from_s = self.resimulating_from_s;
            changed = news || shown(&st) != before;
        }
        // the window's wake first, so that whoever waits for this round sees it counted
        if changed && let Some(wake) = &self.waker {
            wake();
        }
        shared.round.notify_all();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// An asynchronous worker on the default project, its scene built, paused.
    fn paused_worker() -> SimulationWorker {
        let mut w = SimulationWorker::spawn(&Project::default(), PathBuf::from("."));
        w.send(Command::SetPlaying(false));
        w.wait_for_build();
        assert!(w.read(|p| p.has_scene));
        w
    }

    fn edit(w: &mut SimulationWorker, before: &Project, after: &Project) {
        w.send(Command::Edit {
            before: Box::new(before.clone()),
            after: Box::new(after.clone()),
            base_dir: PathBuf::from("."),
        });
    }

    /// Waits (at most a minute) until `done` holds for what the worker published.
    fn wait_until(w: &SimulationWorker, done: impl Fn(&Published) -> bool) {
        let start = Instant::now();
        while !w.read(|p| done(p)) {
            assert!(start.elapsed() < Duration::from_secs(60), "timed out");
            std::thread::sleep(Duration::from_millis(2));
        }
    }

    #[test]
    fn an_edit_reaches_the_worker_and_the_next_frame_reflects_it() {
        let mut w = paused_worker();
        let before = Project::default();
        let texture = |w: &SimulationWorker| {
            w.read(|p| p.frame.skirt_texture.clone())
                .expect("the skirt's print")
        };
        let old = texture(&w);
        let mut after = before.clone();
        after.costume.pau.print.ground = [10, 200, 30];
        after.costume.pau.fabric = pattern::Fabric::preset(pattern::FabricPreset::Chiffon);
        edit(&mut w, &before, &after);
        w.settle();
        let new = texture(&w);
        assert!(new.revision > old.revision, "a new print texture");
        assert_ne!(new.rgba, old.rgba, "drawn in the new colour");
        let fabric = w.inspect(|s| s.unwrap().project().costume.pau.fabric.preset);
        assert_eq!(fabric, pattern::FabricPreset::Chiffon, "the scene runs it");

        // playing on its own clock: the frames come from the edited cloth
        let t0 = w.read(|p| p.dance_time_s);
        w.send(Command::SetPlaying(true));
        wait_until(&w, |p| p.dance_time_s > t0 + 0.05);
        let p = w.read(|p| p.clone());
        assert!(!p.samples.is_empty(), "the frames' figures arrive");
        assert!(p.refusals.is_empty());
    }

    #[test]
    fn the_window_never_waits_on_a_step() {
        let mut w = paused_worker();
        let before = Project::default();
        // a slow cloth: explicit Euler at 20 µs, 833 substeps a frame
        let mut slow = before.clone();
        slow.simulation
            .use_integrator(cloth_core::Integrator::Euler);
        slow.simulation.solver.dt = 2e-5;
        edit(&mut w, &before, &slow);
        w.settle();
        let frame_before = w.read(|p| p.frame.clone());
        let rounds_before = w.read(|p| p.rounds);
        w.send(Command::SetPlaying(true));
        // the window's side: it reads the latest frame as often as it likes while the worker
        // steps; the reads never wait for a step to end
        let mut reads = 0u64;
        while w.read(|p| p.frames_advanced) < 2 {
            let frame = w.read(|p| p.frame.clone());
            assert!(frame.skirt.is_some(), "always a frame to draw");
            reads += 1;
        }
        let rounds = w.read(|p| p.rounds) - rounds_before;
        assert!(
            reads > 100 * rounds,
            "{reads} reads of the published frame during {rounds} rounds of slow steps"
        );
        let (time, frame, slowed) = w.read(|p| (p.dance_time_s, p.frame.clone(), p.slowed));
        assert!(time > 0.0);
        assert!(!Arc::ptr_eq(&frame, &frame_before), "a new frame arrived");
        assert!(slowed, "the dance clock says it cannot keep up");
    }

    #[test]
    fn an_edit_the_scene_refuses_comes_back_and_the_scene_keeps_its_design() {
        let mut w = paused_worker();
        let before = Project::default();
        let mut narrow = before.clone();
        narrow.costume.pau.fabric_width_m = 0.6;
        edit(&mut w, &before, &narrow);
        w.settle();
        let refusals = w.read(|p| std::mem::take(&mut p.refusals));
        assert_eq!(refusals.len(), 1);
        assert!(
            refusals[0].why.contains("panel needs"),
            "{}",
            refusals[0].why
        );
        assert_eq!(refusals[0].after, narrow);
        assert_eq!(refusals[0].before, before);
        let width = w.inspect(|s| s.unwrap().project().costume.pau.fabric_width_m);
        assert_eq!(width, before.costume.pau.fabric_width_m);
    }

    #[test]
    fn the_worker_wakes_the_window_for_new_frames_only() {
        use std::sync::atomic::{AtomicUsize, Ordering};
        let mut w = paused_worker();
        let wakes = Arc::new(AtomicUsize::new(0));
        let counter = Arc::clone(&wakes);
        w.send(Command::Waker(Box::new(move || {
            counter.fetch_add(1, Ordering::Relaxed);
        })));
        w.settle();
        // paused: commands that change nothing drawn wake nothing
        let idle = wakes.load(Ordering::Relaxed);
        for _ in 0..5 {
            w.send(Command::Advance { wall_dt: 0.02 });
        }
        w.settle();
        std::thread::sleep(Duration::from_millis(100));
        assert_eq!(
            wakes.load(Ordering::Relaxed),
            idle,
            "nothing new, no repaint"
        );
        // playing: a wake for the new frames
        w.send(Command::SetPlaying(true));
        wait_until(&w, |p| p.frames_advanced >= 3);
        let frames = w.read(|p| p.frames_advanced) as usize;
        let woken = wakes.load(Ordering::Relaxed) - idle;
        assert!(woken >= 3, "{woken} wakes for {frames} frames");
        w.send(Command::SetPlaying(false));
        w.settle();
        let paused = wakes.load(Ordering::Relaxed);
        std::thread::sleep(Duration::from_millis(200));
        assert_eq!(wakes.load(Ordering::Relaxed), paused, "paused: no repaint");
    }

    #[test]
    fn pausing_stops_the_work() {
        let mut w = paused_worker();
        w.send(Command::SetPlaying(true));
        wait_until(&w, |p| p.frames_advanced > 0);
        w.send(Command::SetPlaying(false));
        w.settle();
        let (frames, time, rounds) = w.read(|p| (p.frames_advanced, p.dance_time_s, p.rounds));
        // wall time reported while paused is not simulated
        w.send(Command::Advance { wall_dt: 0.05 });
        w.settle();
        let rounds_after = w.read(|p| p.rounds);
        std::thread::sleep(Duration::from_millis(200));
        let p = w.read(|p| p.clone());
        assert_eq!(p.frames_advanced, frames, "no step while paused");
        assert_eq!(p.dance_time_s, time);
        assert_eq!(
            p.rounds, rounds_after,
            "the worker sleeps until a command comes (no polling while idle)"
        );
        assert_eq!(rounds_after, rounds + 1, "one round for the one command");
    }

    /// The cloth's positions as bits, on the worker's thread.
    fn cloth_bits(w: &mut SimulationWorker) -> (f64, Vec<[u64; 3]>) {
        w.inspect(|s| {
            let s = s.expect("a scene");
            let bits = s
                .cloth()
                .positions()
                .iter()
                .map(|p| [p.x.to_bits(), p.y.to_bits(), p.z.to_bits()])
                .collect();
            (s.time(), bits)
        })
    }

    #[test]
    fn a_seek_back_shows_the_kept_frame_at_once_and_re_simulates_it_bit_for_bit() {
        let mut w = paused_worker();
        w.send(Command::SeekNow(0.4));
        w.settle();
        let (t04, at_04) = cloth_bits(&mut w);
        w.send(Command::SeekNow(0.6));
        w.settle();
        let (t06, at_06) = cloth_bits(&mut w);
        assert!(
            (t04 - 0.4).abs() < 0.01 && (t06 - 0.6).abs() < 0.01,
            "{t04} {t06}"
        );
        let (spans, bytes) = w.read(|p| (p.cache_spans.clone(), p.cache_bytes));
        assert_eq!(spans.len(), 1, "{spans:?}");
        assert!(
            spans[0].0 == 0.0 && (spans[0].1 - t06).abs() < 1e-9,
            "{spans:?}"
        );
        assert!(bytes > 0);
        let frame_06 = w.read(|p| p.frame.clone());

        // back to 0.4: the kept frame is drawn in the round that takes the seek, while the
        // scene goes back to the checkpoint at 0 and re-simulates on the worker
        w.send(Command::Seek(0.4));
        w.settle();
        let (shown, from, frame) = w.read(|p| {
            (
                p.kept_frame_shown_s.or(p.seek_target.map(|_| -1.0)),
                p.resimulating_from_s,
                p.frame.clone(),
            )
        });
        assert!(!Arc::ptr_eq(&frame, &frame_06), "another frame at once");
        if w.read(|p| p.seek_target.is_some()) {
            assert_eq!(
                shown,
                Some(t04),
                "the kept frame is drawn while re-simulating"
            );
            assert_eq!(from, Some(0.0), "from the checkpoint at 0");
        }
        wait_until(&w, |p| p.seek_target.is_none());
        let (t, bits) = cloth_bits(&mut w);
        assert_eq!(t.to_bits(), t04.to_bits());
        assert!(
            bits == at_04,
            "re-simulated from the checkpoint, bit for bit"
        );
        // two seeks in a row (a drag over the timeline): the last one counts, bit for bit
        w.send(Command::SeekNow(0.6));
        w.send(Command::Seek(0.5));
        w.send(Command::Seek(0.4));
        w.settle();
        wait_until(&w, |p| p.seek_target.is_none());
        let (t, bits) = cloth_bits(&mut w);
        assert_eq!(t.to_bits(), t04.to_bits());
        assert!(
            bits == at_04,
            "the second seek re-simulated from the checkpoint at 0"
        );
        // ahead again: from the checkpoint at 0.5, bit for bit
        w.send(Command::SeekNow(0.6));
        w.settle();
        let (t, bits) = cloth_bits(&mut w);
        assert_eq!(t.to_bits(), t06.to_bits());
        assert!(
            bits == at_06,
            "re-simulated from the checkpoint at 0.5, bit for bit"
        );
        let p = w.read(|p| p.clone());
        assert_eq!(p.kept_frame_shown_s, None);
        assert_eq!(p.cache_spans, spans, "nothing new to keep");
    }

    #[test]
    fn edits_drop_the_kept_frames_their_rule_says() {
        let mut w = paused_worker();
        w.send(Command::SeekNow(0.5));
        w.settle();
        let spans = |w: &SimulationWorker| w.read(|p| p.cache_spans.clone());
        let kept = spans(&w);
        assert_eq!(kept.len(), 1);
        let end = kept[0].1;
        let before = Project::default();
        // a colour: nothing goes
        let mut colour = before.clone();
        colour.costume.pau.print.ground = [10, 200, 30];
        edit(&mut w, &before, &colour);
        w.settle();
        assert_eq!(spans(&w), kept);
        // a fabric at the end: what follows goes (nothing yet); going back to 0.3 resumes from
        // the checkpoint at 0, before the edit: the old fabric's frames after it go, the kept
        // frame at 0.3 is still drawn at once, and the new fabric's frames are kept again
        let mut fabric = colour.clone();
        fabric.costume.pau.fabric = pattern::Fabric::preset(pattern::FabricPreset::Chiffon);
        edit(&mut w, &colour, &fabric);
        w.settle();
        assert_eq!(spans(&w), kept);
        w.send(Command::Seek(0.3));
        w.settle();
        wait_until(&w, |p| p.seek_target.is_none());
        let after = spans(&w);
        assert_eq!(after.len(), 1);
        assert!(
            (after[0].1 - 0.3).abs() < 0.02 && after[0].1 < end,
            "{after:?}"
        );
        // a dance edit: everything goes
        let mut dance = fabric.clone();
        dance.motion.dance.steps[0].tempo_bpm += 10.0;
        edit(&mut w, &fabric, &dance);
        w.settle();
        assert!(spans(&w).is_empty(), "{:?}", spans(&w));
    }

    #[test]
    fn a_smaller_cache_budget_holds_at_once_and_while_simulating() {
        let mut w = paused_worker();
        w.send(Command::SeekNow(0.3));
        w.settle();
        let (bytes, budget) = w.read(|p| (p.cache_bytes, p.cache_budget_bytes));
        assert_eq!(budget, project::DEFAULT_CACHE_BUDGET_BYTES);
        assert!(bytes > 1_000_000, "{bytes} bytes for 0.3 s");
        w.send(Command::CacheBudget(1_000_000));
        w.settle();
        let (bytes, budget) = w.read(|p| (p.cache_bytes, p.cache_budget_bytes));
        assert_eq!(budget, 1_000_000);
        assert!(bytes <= budget, "{bytes} > {budget}");
        w.send(Command::SeekNow(0.6));
        w.settle();
        let (bytes, spans) = w.read(|p| (p.cache_bytes, p.cache_spans.clone()));
        assert!(bytes <= 1_000_000, "{bytes}");
        let last = spans.last().expect("the newest frames are kept");
        assert!((last.1 - 0.6).abs() < 0.01, "{spans:?}");
    }
}
