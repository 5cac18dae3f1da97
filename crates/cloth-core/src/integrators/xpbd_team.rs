//! XPBD's substeps on every thread of the pool at once (issue 15: two threads ≥ 1.8× one on
//! large cloths), the same bits as on one thread.
//!
//! The fork-join version (a parallel loop per phase: predict, tiles, shifted tiles, contact,
//! velocity) handed work to the second thread five times a substep; between loops the idle
//! worker went to sleep and woke late, so the thread that started a loop did most of it
//! (measured on the 32k-point tube, two threads: 74 % of the sweep on one of them). Here the
//! whole step is one sequence of work items ([`Items`]) that the threads take phase by phase,
//! the even ones from a phase's first item up and the odd ones from its last down (so that on
//! two threads each keeps its end of the cloth from phase to phase), each item waiting only for
//! what it reads:
//! 1. per tile of [`TiledSweep`]: the velocities of the previous substep, kinematic driving,
//!    predict and phase 1 of the tile, on the tile's points (after every item of the previous
//!    substep);
//! 2. per shifted tile: phase 2 (after phase 1 of its two tiles, a flag per tile);
//! 3. one item: the rest of the springs, the length limits, the cloth-cloth contact and the
//!    capsules moved for the cloth's box (after all the items before it);
//! 4. per stripe of points (at most [`MAX_STRIPES`] a substep on large cloths): capsule
//!    contact (the strain limit after contact and contact again as one more item and stripes,
//!    when that setting is on, then one item for the strain limit's touch-up after them);
//! 5. after the last substep, per tile: the velocities.
//!
//! "After" is a count of finished items: an item waits until as many items as precede its
//! phase have finished (the items of a phase only finish after that phase's own wait, so the
//! count cannot run ahead). A thread that the system does not run meanwhile holds up no one
//! unless it holds an item; the others take the rest, from their end (a fixed share of the
//! tiles per thread, with barriers, lost to the fork-join version on a machine busy with other
//! work).
//!
//! Every point and every spring goes through the operations of the one-thread substep in an
//! order that gives the same bits (the tiles of one phase share no point; a shifted tile
//! follows the phase 1 of both its tiles; driving, predict, contact and velocity are per
//! point), so the positions are bit-identical for any thread count (tested in `solver.rs` and
//! below).
//!
//! The waits run the pool's pending work (so that a parallel loop in step 3 is shared), spin,
//! then yield the core; [`rayon::broadcast`] starts the loop once on each worker.

use super::xpbd::{
    ContactCapsules, Predict, XpbdState, contact_friction, contacts_in_range, touch_up, velocities,
};
use super::xpbd_tiles::{MAX_TILES, TiledSweep};
use crate::cloth::{Cloth, PointState};
use crate::cloth_contact::ClothContact;
use crate::contact::points_aabb;
use crate::parallel::Pool;
use crate::step::StepContext;
use glam::DVec3;
use std::marker::PhantomData;
use std::ops::Range;
use std::sync::atomic::{AtomicBool, AtomicU64, AtomicUsize, Ordering};

/// Spins of a wait before it yields its core at every further check.
const SPINS_BEFORE_YIELD: u32 = 2000;

/// A wait looks for the pool's pending work once in this many spins (a look costs a few
/// hundred nanoseconds).
const POOL_CHECK_SPINS: u32 = 32;

/// Fewest points of a stripe of the capsule contact (the points in contact are bunched, at
/// the waist and over the thighs: many short stripes share them out). A multiple of the
/// contact's blocks of 32 points.
const CONTACT_STRIPE: usize = 256;

/// Most stripes of the capsule contact a substep: every item costs a few transfers of the
/// shared counters' cache lines between the cores (some tenths of a microsecond each), about
/// what a stripe of 256 points out of contact takes, and on large cloths most are out of
/// contact (a tube of 16k points: capsule contact is about 4 % of the step on one thread).
const MAX_STRIPES: usize = 32;

/// Points of a contact stripe on a cloth of `points` points: [`CONTACT_STRIPE`], longer on
/// cloths of more than [`MAX_STRIPES`] such stripes (16k points: 512, 64k: 2,048).
fn stripe_len(points: usize) -> usize {
    points
        .div_ceil(MAX_STRIPES)
        .next_multiple_of(CONTACT_STRIPE)
        .max(CONTACT_STRIPE)
}

/// Whether the strain limit takes a round after the capsules' contact.
pub(super) fn strain_again(settings: &crate::SimSettings) -> bool {
    settings.xpbd.strain_limit_contact && settings.xpbd.strain_limit.is_some()
}

/// One solver step (`n` substeps of `h` s) on every thread of `pool` (see the module doc).
/// `st.limits` are prepared for `cloth` by the caller.
pub(super) fn step(
    st: &mut XpbdState,
    ctx: &StepContext,
    cloth: &mut Cloth,
    contact: Option<&mut ClothContact>,
    pool: &Pool,
    n: u32,
    h: f64,
) {
    let settings = ctx.settings;
    st.update_damping(settings, &cloth.mass, h);
    let points = cloth.len();
    let has_capsules = !ctx.capsules.is_empty() && points > 0;
    let items = Items {
        substeps: n as usize,
        tiles: st.sweep.tile_count(),
        shifted: st.sweep.shifted_count(),
        stripes: if has_capsules {
            points.div_ceil(stripe_len(points))
        } else {
            0
        },
        stripe: stripe_len(points),
        second_round: strain_again(settings) || contact.is_some(),
        touch_up: strain_again(settings) && has_capsules,
    };
    let cl = cloth.points_mut();
    let XpbdState {
        prev,
        inv_mass,
        touches,
        capsules,
        sweep,
        damp,
        limits,
        ..
    } = st;
    // whether step 3 moves points (if not, the cloth's box is that of the boxes of the
    // shifted tiles and of the first half tile, the items that swept those points last)
    let serial_moves = sweep.has_rest()
        || settings.xpbd.tethers
        || settings.xpbd.strain_limit.is_some()
        || contact.is_some();
    let mut boxes = [(DVec3::ZERO, DVec3::ZERO); MAX_TILES + 1];
    let mut serial = Serial {
        capsules,
        limits,
        contact,
    };
    let shared = Shared {
        pos: Slice::new(cl.pos),
        vel: Slice::new(cl.vel),
        prev: Slice::new(prev),
        inv_mass: Slice::new(inv_mass),
        touches: Slice::new(touches),
        boxes: Slice::new(&mut boxes),
        serial: One::new(&mut serial),
    };
    let given = Given {
        ctx,
        sweep,
        mass: cl.mass,
        state: cl.state,
        targets: cl.targets,
        damp,
        h,
        serial_moves,
        has_capsules,
    };
    assert!(
        items.phases() < 1 << PHASE_BITS && items.tiles.max(items.stripes) < 1 << END_BITS,
        "{items:?}"
    );
    let progress = Progress {
        taking: Line(AtomicU64::new(pack(0, 0, items.phase(0).len()))),
        done: Line(AtomicUsize::new(0)),
        tile_swept: std::array::from_fn(|_| AtomicUsize::new(0)),
        abandoned: AtomicBool::new(false),
    };
    pool.install(|| {
        rayon::broadcast(|b| {
            // SAFETY: every item waits for the items whose points it uses (module doc).
            unsafe { progress.work(&items, &given, &shared, b.index() % 2 == 0) }
        })
    });
}

/// What the threads share and only read.
struct Given<'a> {
    ctx: &'a StepContext<'a>,
    sweep: &'a TiledSweep,
    mass: &'a [f64],
    state: &'a [PointState],
    /// The attached points' target positions and velocities.
    targets: (&'a [DVec3], &'a [DVec3]),
    damp: &'a [f64],
    /// Substep, s.
    h: f64,
    /// Whether step 3 moves points.
    serial_moves: bool,
    /// Whether there are capsules and points for contact.
    has_capsules: bool,
}

/// What the items write, each its own points.
struct Shared<'a, 'b> {
    pos: Slice<'a, DVec3>,
    vel: Slice<'a, DVec3>,
    prev: Slice<'a, DVec3>,
    inv_mass: Slice<'a, f64>,
    touches: Slice<'a, u16>,
    /// Per shifted tile, then for the first half of tile 0: the box of the points it swept
    /// last, m.
    boxes: Slice<'a, (DVec3, DVec3)>,
    /// What only the items of step 3 write.
    serial: One<'a, Serial<'a, 'b>>,
}

/// The state of step 3; the capsule lists are read by the contact items.
struct Serial<'a, 'b> {
    capsules: &'a mut ContactCapsules,
    limits: &'a mut super::xpbd::LengthLimits,
    contact: Option<&'b mut ClothContact>,
}

/// The work items of one step, numbered in the order of the module doc: per substep the
/// tiles, the shifted tiles, the serial item, the contact stripes (then a second serial item
/// and the stripes again with the strain limit after contact); after the substeps the final
/// velocities, one item per tile.
#[derive(Clone, Copy, Debug)]
struct Items {
    substeps: usize,
    tiles: usize,
    shifted: usize,
    stripes: usize,
    /// Points per contact stripe.
    stripe: usize,
    second_round: bool,
    /// Whether the strain limit's touch-up follows the second stripes (with the strain limit
    /// after contact and capsules: [`super::xpbd::touch_up`]).
    touch_up: bool,
}

/// One work item.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Item {
    /// Velocities of the previous substep (none in the first), predict and phase 1 of a tile.
    Tile { substep: usize, tile: usize },
    /// Phase 2 of a shifted tile.
    Shifted { substep: usize, tile: usize },
    /// Step 3 (`after_contact`: the round after the capsules' contact instead: the cloth-cloth
    /// contact again, the strain limit after contact).
    Serial { substep: usize, after_contact: bool },
    /// Capsule contact on a stripe of points (`after_contact`: the projection after the round
    /// after the first, without friction: [`contact_friction`]).
    Contact {
        substep: usize,
        stripe: usize,
        after_contact: bool,
    },
    /// The strain limit's touch-up after the second capsule projection and the capsule test
    /// again of the points it moved ([`super::xpbd::touch_up`]).
    TouchUp { substep: usize },
    /// The velocities of the last substep on a tile's points.
    Velocity { tile: usize },
}

impl Items {
    /// Phases of one substep: tiles, shifted tiles, the serial item, the contact stripes (and
    /// the second serial item and stripes with the cloth-cloth contact or the strain limit
    /// after contact, and the touch-up after them).
    fn phases_per_substep(&self) -> usize {
        match (self.second_round, self.touch_up) {
            (false, _) => 4,
            (true, false) => 6,
            (true, true) => 7,
        }
    }

    /// Phases of the step: every substep's, then the final velocities.
    fn phases(&self) -> usize {
        self.substeps * self.phases_per_substep() + 1
    }

    /// The items of phase `q` (< [`Items::phases`]), numbered as in [`Items::get`]: a phase's
    /// items all wait for the same items (or, shifted tiles, for the tiles' flags), so they
    /// may be taken in any order.
    fn phase(&self, q: usize) -> Range<usize> {
        let per_phase = self.phases_per_substep();
        let (substep, k) = (q / per_phase, q % per_phase);
        let base = substep * self.per_substep();
        if substep == self.substeps {
            return base..base + self.tiles;
        }
        let lens = [
            self.tiles,
            self.shifted,
            1,
            self.stripes,
            1,
            self.stripes,
            1,
        ];
        let start = base + lens[..k].iter().sum::<usize>();
        start..start + lens[k]
    }

    /// Items of one substep.
    fn per_substep(&self) -> usize {
        let contact = 1 + self.stripes;
        self.tiles
            + self.shifted
            + if self.second_round {
                2 * contact + self.touch_up as usize
            } else {
                contact
            }
    }

    /// Items of the step.
    #[cfg(test)]
    fn total(&self) -> usize {
        self.substeps * self.per_substep() + self.tiles
    }

    /// Item `i` (< [`Items::total`]) and how many items must have finished before it starts
    /// (for a shifted tile: the flags of its two tiles instead, 0 here).
    fn get(&self, i: usize) -> (Item, usize) {
        let per = self.per_substep();
        let substep = i / per;
        let base = substep * per;
        if substep == self.substeps {
            return (Item::Velocity { tile: i - base }, base);
        }
        let mut j = i - base;
        if j < self.tiles {
            return (Item::Tile { substep, tile: j }, base);
        }
        j -= self.tiles;
        if j < self.shifted {
            return (Item::Shifted { substep, tile: j }, 0);
        }
        let mut start = base + self.tiles + self.shifted;
        j -= self.shifted;
        for after_contact in [false, true] {
            if j == 0 {
                return (
                    Item::Serial {
                        substep,
                        after_contact,
                    },
                    start,
                );
            }
            if j <= self.stripes {
                let stripe = j - 1;
                let item = Item::Contact {
                    substep,
                    stripe,
                    after_contact,
                };
                return (item, start + 1);
            }
            j -= 1 + self.stripes;
            start += 1 + self.stripes;
        }
        if self.touch_up && j == 0 {
            return (Item::TouchUp { substep }, start);
        }
        unreachable!("item {i} of {self:?}")
    }
}

/// Bits of the phase number in [`Progress::taking`].
const PHASE_BITS: u32 = 22;

/// Bits of each end of the untaken items of a phase in [`Progress::taking`].
const END_BITS: u32 = 21;

/// `(phase, lo, hi)` packed into one word: the phase being taken and its items `lo..hi` (from
/// the phase's first item) not taken yet.
fn pack(phase: usize, lo: usize, hi: usize) -> u64 {
    ((phase as u64) << (2 * END_BITS)) | ((lo as u64) << END_BITS) | hi as u64
}

/// [`pack`] undone.
fn unpack(word: u64) -> (usize, usize, usize) {
    let end = (1u64 << END_BITS) - 1;
    (
        (word >> (2 * END_BITS)) as usize,
        ((word >> END_BITS) & end) as usize,
        (word & end) as usize,
    )
}

/// The threads' progress through one step's items.
struct Progress {
    /// The phase being taken and its items not taken yet ([`pack`]): the even threads take a
    /// phase's items from its first up, the odd ones from its last down, so that on two
    /// threads each keeps the same end of the cloth, tile after tile, phase after phase and
    /// substep after substep (its points stay in its core's cache; taken from one counter,
    /// every phase handed about half the points to the other core).
    taking: Line<AtomicU64>,
    /// Items finished (on its own cache line: the waiting threads read it over and over).
    done: Line<AtomicUsize>,
    /// Per tile: the last substep (counted from 1) whose phase 1 it finished.
    tile_swept: [AtomicUsize; MAX_TILES],
    /// Set when an item panicked.
    abandoned: AtomicBool,
}

/// A value on cache lines of its own (two: the processors fetch lines in pairs), so that
/// writing it does not take the lines of its neighbours from the other cores.
#[repr(align(128))]
struct Line<T>(T);

impl<T> std::ops::Deref for Line<T> {
    type Target = T;
    fn deref(&self) -> &T {
        &self.0
    }
}

/// Sets its flag when dropped by a panic.
struct AbandonOnPanic<'a>(&'a AtomicBool);

impl Drop for AbandonOnPanic<'_> {
    fn drop(&mut self) {
        if std::thread::panicking() {
            self.0.store(true, Ordering::Relaxed);
        }
    }
}

impl Progress {
    /// Takes and runs items until none is left.
    ///
    /// # Safety
    /// `given` and `shared` are the cloth's and the state's for `given.sweep` and `items`,
    /// and every thread that runs this at once has the same.
    unsafe fn work(&self, items: &Items, given: &Given, shared: &Shared, from_first: bool) {
        // a panicking item lets the other threads stop (they would wait for it for ever)
        let _guard = AbandonOnPanic(&self.abandoned);
        let abandoned = || self.abandoned.load(Ordering::Relaxed);
        let mut phase = 0;
        while let Some(i) = self.take(items, &mut phase, from_first) {
            let (item, after) = items.get(i);
            spin_until(|| abandoned() || self.done.load(Ordering::Acquire) >= after);
            if let Item::Shifted { substep, tile } = item {
                let seq = substep + 1;
                let swept = |k: usize| {
                    k >= items.tiles || self.tile_swept[k].load(Ordering::Acquire) >= seq
                };
                spin_until(|| abandoned() || (swept(tile) && swept(tile + 1)));
            }
            if abandoned() {
                return;
            }
            // SAFETY: the waits above order this item after every item whose points it uses,
            // and no item that uses its points starts before it is counted done.
            unsafe { self.run(item, items, given, shared) };
            self.done.fetch_add(1, Ordering::AcqRel);
        }
    }

    /// The next item for this thread, from phase `phase` on (advanced past the phases found
    /// fully taken), from the phase's first item up or (`from_first` false) its last down;
    /// `None` when every item of the step is taken. A phase is opened only once the one before
    /// it is fully taken, so the items are taken phase by phase whatever the threads do.
    fn take(&self, items: &Items, phase: &mut usize, from_first: bool) -> Option<usize> {
        let mut word = self.taking.load(Ordering::Acquire);
        loop {
            if *phase >= items.phases() {
                return None;
            }
            let (p, lo, hi) = unpack(word);
            if p > *phase {
                // the others took every item up to phase `p`
                *phase = p;
                continue;
            }
            let next = if p < *phase {
                // this thread found phase `p` = `phase - 1` fully taken: open `phase`
                pack(*phase, 0, items.phase(*phase).len())
            } else if lo >= hi {
                *phase += 1;
                continue;
            } else if from_first {
                pack(p, lo + 1, hi)
            } else {
                pack(p, lo, hi - 1)
            };
            match self
                .taking
                .compare_exchange_weak(word, next, Ordering::AcqRel, Ordering::Acquire)
            {
                Ok(_) if p == *phase => {
                    let first = items.phase(p).start;
                    return Some(if from_first {
                        first + lo
                    } else {
                        first + hi - 1
                    });
                }
                Ok(_) => word = next,
                Err(now) => word = now,
            }
        }
    }

    /// Runs `item`.
    ///
    /// # Safety
    /// No item that uses the same points runs meanwhile.
    unsafe fn run(&self, item: Item, items: &Items, given: &Given, shared: &Shared) {
        let (ctx, sweep, state, h) = (given.ctx, given.sweep, given.state, given.h);
        let settings = ctx.settings;
        let points = shared.pos.len;
        let inv_h = 1.0 / h;
        // SAFETY (every `get` and `read` below): the caller's; each item uses the points of
        // its tile, shifted tile or stripe, the serial item all of them.
        unsafe {
            match item {
                Item::Tile { substep, tile } => {
                    let c = ctx.later(substep as f64 * h);
                    let r = sweep.tile_range(tile, points);
                    let (x, v) = (shared.pos.get(r.clone()), shared.vel.get(r.clone()));
                    let (p, w) = (shared.prev.get(r.clone()), shared.inv_mass.get(r.clone()));
                    let st = &state[r.clone()];
                    if substep > 0 {
                        velocities(v, x, p, st, inv_h);
                    }
                    let targets = (&given.targets.0[r.clone()], &given.targets.1[r.clone()]);
                    drive_range(x, v, st, targets, c.tau);
                    let own = (&given.mass[r.clone()], st, &given.damp[r.clone()]);
                    Predict::new(settings, c.time, h)
                        .points((&mut *x, &mut *v, &mut *p, &mut *w), own);
                    drive_range(x, v, st, targets, c.tau + h);
                    sweep.sweep_tile(tile, w, p, x, h);
                    if tile == 0 && !given.serial_moves {
                        // the first half of tile 0 is in no shifted tile
                        let half = (sweep.shifted_range(0, points).start).min(x.len());
                        shared.boxes.get(MAX_TILES..MAX_TILES + 1)[0] = points_aabb(&x[..half]);
                    }
                    self.tile_swept[tile].store(substep + 1, Ordering::Release);
                }
                Item::Shifted { tile, .. } => {
                    let r = sweep.shifted_range(tile, points);
                    let (w, p) = (shared.inv_mass.read(r.clone()), shared.prev.read(r.clone()));
                    let x = shared.pos.get(r);
                    sweep.sweep_shifted(tile, w, p, x, h);
                    if !given.serial_moves {
                        shared.boxes.get(tile..tile + 1)[0] = points_aabb(x);
                    }
                }
                Item::Serial {
                    substep,
                    after_contact,
                } => {
                    let tau_end = ctx.later(substep as f64 * h).tau + h;
                    self.serial_part(given, shared, tau_end, after_contact);
                }
                Item::Contact {
                    stripe,
                    after_contact,
                    ..
                } => {
                    let mu = contact_friction(settings, after_contact);
                    let first = stripe * items.stripe;
                    let r = first..(first + items.stripe).min(points);
                    let caps = shared.serial.read().capsules.pass();
                    let x = shared.pos.get(r.clone());
                    let own = (&state[r.clone()], shared.prev.read(r.clone()));
                    contacts_in_range(caps, (h, mu), x, own, shared.touches.get(r), None);
                }
                Item::TouchUp { .. } => self.touch_up_part(given, shared),
                Item::Velocity { tile } => {
                    let r = sweep.tile_range(tile, points);
                    let x = shared.pos.read(r.clone());
                    let p = shared.prev.read(r.clone());
                    velocities(shared.vel.get(r.clone()), x, p, &state[r], inv_h);
                }
            }
        }
    }

    /// Step 3: the rest of the springs, the length limits and the cloth-cloth contact
    /// (`after_contact`: the round after the capsules' contact instead: the cloth-cloth
    /// contact projected again, the strain limit after contact when set), then the
    /// capsules moved to `tau_end` (s) for the cloth's box.
    ///
    /// # Safety
    /// No other item runs meanwhile.
    unsafe fn serial_part(
        &self,
        given: &Given,
        shared: &Shared,
        tau_end: f64,
        after_contact: bool,
    ) {
        let (settings, h) = (given.ctx.settings, given.h);
        // SAFETY: the caller's (no other item runs).
        let (pos, serial) = unsafe { (shared.pos.all(), shared.serial.get()) };
        let (w, prev) = unsafe {
            (
                shared.inv_mass.read(0..pos.len()),
                shared.prev.read(0..pos.len()),
            )
        };
        if after_contact {
            // as the serial substep: contact, strain limit, contact (each when on)
            let mut contact_again = |pos: &mut [DVec3]| {
                if let Some(contact) = serial.contact.as_deref_mut() {
                    contact.project_again(pos, prev, w, &settings.self_contact);
                }
            };
            if strain_again(settings) {
                contact_again(pos);
                serial
                    .limits
                    .project_strain_after_contact(&settings.xpbd, w, pos);
            }
            contact_again(pos);
        } else {
            given.sweep.sweep_rest(w, prev, pos, h);
            serial.limits.project(&settings.xpbd, w, pos);
            if let Some(contact) = serial.contact.as_deref_mut() {
                contact.substep(pos, prev, w, &settings.self_contact);
            }
        }
        if given.has_capsules {
            let margin = settings.contact.margin;
            let cloth_box = if given.serial_moves || after_contact {
                points_aabb(pos)
            } else {
                // SAFETY: written by the items of phases 1 and 2, all finished.
                let boxes = unsafe { shared.boxes.read(0..MAX_TILES + 1) };
                let shifted = given.sweep.shifted_count();
                boxes[..shifted].iter().chain(&boxes[MAX_TILES..]).fold(
                    (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY)),
                    |(lo, hi), b| (lo.min(b.0), hi.max(b.1)),
                )
            };
            serial
                .capsules
                .prepare(given.ctx.capsules, tau_end, margin, cloth_box, None, None);
        }
    }
}

impl Progress {
    /// The strain limit's touch-up after the second capsule projection, as the serial
    /// substep makes it ([`touch_up`]).
    ///
    /// # Safety
    /// No other item runs meanwhile.
    unsafe fn touch_up_part(&self, given: &Given, shared: &Shared) {
        // SAFETY: the caller's (no other item runs).
        let (pos, serial, moved) =
            unsafe { (shared.pos.all(), shared.serial.get(), shared.touches.all()) };
        let n = pos.len();
        let (w, prev) = unsafe { (shared.inv_mass.read(0..n), shared.prev.read(0..n)) };
        let (settings, caps) = (&given.ctx.settings.xpbd, serial.capsules.pass());
        let given_points = (given.state, prev);
        touch_up(
            serial.limits,
            settings,
            caps,
            given.h,
            w,
            given_points,
            moved,
            pos,
        );
    }
}

/// [`crate::step::drive_kinematic`] on a range of points: `x`, `v` positions and velocities,
/// `state`, `targets` = target positions and velocities, `tau` s after the frame start.
#[inline]
fn drive_range(
    x: &mut [DVec3],
    v: &mut [DVec3],
    state: &[PointState],
    (target_pos, target_vel): (&[DVec3], &[DVec3]),
    tau: f64,
) {
    for i in 0..x.len() {
        match state[i] {
            PointState::Free => {}
            PointState::Pinned => v[i] = DVec3::ZERO,
            PointState::Attached => {
                x[i] = target_pos[i] + target_vel[i] * tau;
                v[i] = target_vel[i];
            }
        }
    }
}

/// Waits for `done`: runs pending work of the pool meanwhile (a parallel loop that the first
/// thread starts in step 3 gets the waiting threads' help), spins, then yields the core at
/// every further check.
#[inline]
fn spin_until(done: impl Fn() -> bool) {
    let mut spins = 0u32;
    while !done() {
        if spins.is_multiple_of(POOL_CHECK_SPINS)
            && let Some(rayon::Yield::Executed) = rayon::yield_now()
        {
            spins = 1;
        } else if spins < SPINS_BEFORE_YIELD {
            spins += 1;
            std::hint::spin_loop();
        } else {
            std::thread::yield_now();
        }
    }
}

/// A slice shared by the threads of a step, each item using its own part of it.
struct Slice<'a, T> {
    ptr: *mut T,
    len: usize,
    _slice: PhantomData<&'a mut [T]>,
}

impl<T> Clone for Slice<'_, T> {
    fn clone(&self) -> Self {
        *self
    }
}

impl<T> Copy for Slice<'_, T> {}

// SAFETY: the items use disjoint parts at any time (the module doc's order).
unsafe impl<T: Send> Sync for Slice<'_, T> {}

impl<'a, T> Slice<'a, T> {
    fn new(s: &'a mut [T]) -> Self {
        Self {
            ptr: s.as_mut_ptr(),
            len: s.len(),
            _slice: PhantomData,
        }
    }

    /// The elements `r` (checked against the length).
    ///
    /// # Safety
    /// Nothing else uses any of them while the returned slice lives.
    unsafe fn get(self, r: Range<usize>) -> &'a mut [T] {
        assert!(
            r.start <= r.end && r.end <= self.len,
            "{r:?} of {}",
            self.len
        );
        // SAFETY: in bounds (checked), and the caller keeps other items off them.
        unsafe { std::slice::from_raw_parts_mut(self.ptr.add(r.start), r.len()) }
    }

    /// All the elements (one item alone).
    ///
    /// # Safety
    /// As for [`Slice::get`].
    unsafe fn all(self) -> &'a mut [T] {
        // SAFETY: the caller's.
        unsafe { self.get(0..self.len) }
    }

    /// The elements `r` to read (checked against the length).
    ///
    /// # Safety
    /// Nothing writes any of them while the returned slice lives.
    unsafe fn read(self, r: Range<usize>) -> &'a [T] {
        assert!(
            r.start <= r.end && r.end <= self.len,
            "{r:?} of {}",
            self.len
        );
        // SAFETY: in bounds (checked), and the caller keeps writers off them.
        unsafe { std::slice::from_raw_parts(self.ptr.add(r.start), r.len()) }
    }
}

/// One value shared by the threads of a step, written by one item at a time.
struct One<'a, T> {
    ptr: *mut T,
    _value: PhantomData<&'a mut T>,
}

impl<T> Clone for One<'_, T> {
    fn clone(&self) -> Self {
        *self
    }
}

impl<T> Copy for One<'_, T> {}

// SAFETY: written by the serial item alone, while no other item runs.
unsafe impl<T: Send> Sync for One<'_, T> {}

impl<'a, T> One<'a, T> {
    fn new(v: &'a mut T) -> Self {
        Self {
            ptr: v,
            _value: PhantomData,
        }
    }

    /// The value, to write (one item alone).
    ///
    /// # Safety
    /// Nothing else uses it meanwhile.
    unsafe fn get(self) -> &'a mut T {
        // SAFETY: the caller's.
        unsafe { &mut *self.ptr }
    }

    /// The value, to read.
    ///
    /// # Safety
    /// Nothing writes it meanwhile.
    unsafe fn read(self) -> &'a T {
        // SAFETY: the caller's.
        unsafe { &*self.ptr }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::settings::Integrator;
    use crate::{Solver, scenes, tube_triangles};

    #[test]
    fn the_items_hold_each_phase_once_a_substep_and_wait_only_for_earlier_ones() {
        for (tiles, shifted, stripes, second_round, touch_up) in [
            (4, 4, 22, false, false),
            (4, 3, 22, true, false),
            (4, 3, 22, true, true),
            (16, 16, 0, false, false),
            (2, 2, 1, true, true),
        ] {
            let items = Items {
                substeps: 3,
                tiles,
                shifted,
                stripes,
                stripe: CONTACT_STRIPE,
                second_round,
                touch_up,
            };
            let mut seen = Vec::new();
            for i in 0..items.total() {
                let (item, after) = items.get(i);
                assert!(after <= i, "{item:?} at {i} waits for {after}");
                seen.push(item);
            }
            let rounds = if second_round { 2 } else { 1 };
            for substep in 0..3 {
                let count = |f: &dyn Fn(&Item) -> bool| seen.iter().filter(|it| f(it)).count();
                let tiles_of =
                    count(&|it| matches!(it, Item::Tile { substep: s, .. } if *s == substep));
                let shifted_of =
                    count(&|it| matches!(it, Item::Shifted { substep: s, .. } if *s == substep));
                let serial_of =
                    count(&|it| matches!(it, Item::Serial { substep: s, .. } if *s == substep));
                let contact_of =
                    count(&|it| matches!(it, Item::Contact { substep: s, .. } if *s == substep));
                let touch_up_of =
                    count(&|it| matches!(it, Item::TouchUp { substep: s } if *s == substep));
                assert_eq!(
                    (tiles_of, shifted_of, serial_of, contact_of, touch_up_of),
                    (tiles, shifted, rounds, rounds * stripes, touch_up as usize)
                );
            }
            // the phases cut the items in order, each phase's items waiting for the same count
            let mut next = 0;
            for q in 0..items.phases() {
                let r = items.phase(q);
                assert_eq!(r.start, next, "phase {q} of {items:?}");
                next = r.end;
                let waits: Vec<usize> = r.map(|i| items.get(i).1).collect();
                assert!(
                    waits.windows(2).all(|w| w[0] == w[1]),
                    "phase {q}: {waits:?}"
                );
            }
            assert_eq!(next, items.total());
            let last: Vec<Item> = (0..tiles).map(|tile| Item::Velocity { tile }).collect();
            assert_eq!(seen[seen.len() - tiles..], last[..]);
            // a contact stripe waits for its serial item, a serial item for all before it
            for i in 0..items.total() {
                match items.get(i) {
                    (Item::Serial { .. } | Item::TouchUp { .. }, after) => assert_eq!(after, i),
                    (Item::Contact { stripe, .. }, after) => assert_eq!(after, i - stripe),
                    _ => {}
                }
            }
        }
    }

    #[test]
    fn large_cloths_have_at_most_32_contact_stripes_of_whole_blocks() {
        for (points, stripe) in [
            (100, 256),
            (5402, 256),
            (8192, 256),
            (16368, 512),
            (65500, 2048),
        ] {
            assert_eq!(stripe_len(points), stripe, "{points} points");
            assert!(points.div_ceil(stripe) <= MAX_STRIPES.max(points.div_ceil(256)));
            assert_eq!(stripe % 32, 0);
        }
    }

    #[test]
    fn threads_taking_from_both_ends_take_every_item_once_phase_by_phase() {
        let items = Items {
            substeps: 3,
            tiles: 6,
            shifted: 5,
            stripes: 7,
            stripe: CONTACT_STRIPE,
            second_round: true,
            touch_up: true,
        };
        let progress = Progress {
            taking: Line(AtomicU64::new(pack(0, 0, items.phase(0).len()))),
            done: Line(AtomicUsize::new(0)),
            tile_swept: std::array::from_fn(|_| AtomicUsize::new(0)),
            abandoned: AtomicBool::new(false),
        };
        // three takers in turn: two from the first item up, one from the last down; one of
        // them falls behind by a few phases and must skip what the others took
        let mut phases = [0usize; 3];
        let mut taken = Vec::new();
        for turn in 0.. {
            let who = if turn % 7 == 6 { 2 } else { turn % 2 };
            match progress.take(&items, &mut phases[who], who != 1) {
                Some(i) => taken.push((i, who)),
                None if phases.iter().all(|q| *q >= items.phases()) => break,
                None => {}
            }
        }
        let order: Vec<usize> = taken.iter().map(|t| t.0).collect();
        let mut sorted = order.clone();
        sorted.sort_unstable();
        assert_eq!(sorted, (0..items.total()).collect::<Vec<_>>());
        // phase by phase: an item of a later phase is never taken before one of an earlier
        let phase_of = |i: usize| (0..items.phases()).find(|q| items.phase(*q).contains(&i));
        let phases_taken: Vec<_> = order.iter().map(|i| phase_of(*i)).collect();
        assert!(phases_taken.windows(2).all(|w| w[0] <= w[1]));
        // the first taker starts each tile phase at its first tile, the second at its last
        let first_tiles = taken.iter().find(|t| t.1 == 0).map(|t| t.0);
        let last_tiles = taken.iter().find(|t| t.1 == 1).map(|t| t.0);
        assert_eq!((first_tiles, last_tiles), (Some(0), Some(items.tiles - 1)));
    }

    #[test]
    fn self_contact_the_strain_limit_after_contact_and_idle_threads_keep_the_bits() {
        // the default project's size (4 tiles) with cloth-cloth contact and every length limit;
        // 5 threads leave one without a tile, 3 give shares of one and two tiles
        let (cloth0, mut settings, capsules) = scenes::pau_tube(160, 34, 0.02);
        settings.integrator = Integrator::Xpbd;
        settings.dt = 1.0 / 120.0;
        settings.self_contact.enabled = true;
        settings.xpbd.tethers = true;
        settings.xpbd.strain_limit = Some(0.01);
        settings.xpbd.strain_limit_contact = true;
        let triangles = tube_triangles(160, 34);
        let runs: Vec<Cloth> = [1, 2, 3, 5]
            .into_iter()
            .map(|threads| {
                let mut cloth = cloth0.clone();
                let mut solver = Solver::new(settings, &cloth);
                solver.set_contact_mesh(&triangles).expect("the tube's");
                solver.set_threads(threads);
                for _ in 0..4 {
                    assert!(solver.advance(&mut cloth, &capsules, 1.0 / 60.0).finite);
                }
                cloth
            })
            .collect();
        assert_ne!(runs[0].positions(), cloth0.positions());
        for (cloth, threads) in runs[1..].iter().zip([2, 3, 5]) {
            assert!(
                cloth.positions() == runs[0].positions(),
                "{threads} threads"
            );
            assert!(
                cloth.velocities() == runs[0].velocities(),
                "{threads} threads"
            );
        }
    }
}
