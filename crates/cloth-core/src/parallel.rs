//! Stepping on several threads: the solver's persistent thread pool ([`Pool`]) and the force
//! evaluation split so that no two threads write one point and every point's forces are summed
//! in the same order whatever the number of threads.
//!
//! The force evaluation on the pool gives each thread chunks of points to sum: a chunk's
//! external forces, then the forces of every spring with an end in the chunk, swept in the
//! one-thread loop's blocks and order with the updates of points outside the chunk dropped
//! (the springs across a chunk's border are computed by both chunks, each keeping its end's
//! update), then its capsule contact (a point's contact depends on that point alone).
//!
//! Each point goes through exactly the floating-point operations of the one-thread evaluation
//! in the same order, so positions are bit-identical for any thread count (tested on every
//! integrator in `solver.rs`). The chunk sizes only split the work; they do not change a bit.

use crate::cloth::Cloth;
use crate::contact::add_contact_forces;
use crate::forces::{add_spring_forces_in, set_external_forces};
use crate::step::StepContext;
use glam::DVec3;
use rayon::prelude::*;
use std::sync::Arc;

/// A pool of worker threads built once for a solver (shared by its clones) and reused by every
/// step.
#[derive(Clone, Debug)]
pub(crate) struct Pool {
    pool: Arc<rayon::ThreadPool>,
    threads: usize,
}

impl Pool {
    /// A pool of `threads` workers; `None` for one thread (the solver then steps on the caller's
    /// thread), or when the system refuses to start the threads (the solver then also steps on
    /// one).
    pub(crate) fn new(threads: usize) -> Option<Self> {
        if threads <= 1 {
            return None;
        }
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .thread_name(|i| format!("cloth-step-{i}"))
            .build()
            .ok()?;
        Some(Self {
            pool: Arc::new(pool),
            threads,
        })
    }

    /// Worker threads.
    pub(crate) fn threads(&self) -> usize {
        self.threads
    }

    /// Runs `f` on the pool (its parallel iterators use the pool's workers).
    pub(crate) fn install<R: Send>(&self, f: impl FnOnce() -> R + Send) -> R {
        self.pool.install(f)
    }

    /// A chunk length that splits `len` items into about four chunks per thread, at least
    /// `min` long (chunk lengths never change a result).
    pub(crate) fn chunk(&self, len: usize, min: usize) -> usize {
        len.div_ceil(4 * self.threads).max(min)
    }
}

/// Points from which [`frame_end`] splits its sums over the pool.
const FRAME_END_POOL_MIN_POINTS: usize = 8192;

/// The figures of a frame's end: the deepest penetration (m) of any point of `cloth` into the
/// `capsules` grown by `margin` (m) and moved by `tau` (s), and whether every position and
/// velocity is finite; by chunks of points on `pool` for a large cloth (a serial pass over
/// 16k points is a few per cent of a frame on two threads). The same figures either way (a
/// largest value and an "all" do not depend on the order).
pub(crate) fn frame_end(
    pool: Option<&Pool>,
    capsules: &[crate::capsule::Capsule],
    margin: f64,
    tau: f64,
    cloth: &Cloth,
) -> (f64, bool) {
    let one = |pos: &[DVec3], vel: &[DVec3]| {
        let finite = pos.iter().all(|p| p.is_finite()) && vel.iter().all(|v| v.is_finite());
        (
            crate::contact::max_depth(capsules, tau, margin, pos),
            finite,
        )
    };
    match pool.filter(|_| cloth.len() >= FRAME_END_POOL_MIN_POINTS) {
        Some(pool) => pool.install(|| {
            let c = force_chunk(pool, cloth.len());
            cloth
                .pos
                .par_chunks(c)
                .zip(cloth.vel.par_chunks(c))
                .map(|(p, v)| one(p, v))
                .reduce(|| (0.0, true), |a, b| (a.0.max(b.0), a.1 && b.1))
        }),
        None => one(&cloth.pos, &cloth.vel),
    }
}

/// Points per chunk of the force evaluation on the pool: two chunks a thread (each chunk
/// recomputes the springs across its two borders, so fewer, larger chunks waste less), a
/// multiple of eight (the vector update's points).
pub(crate) fn force_chunk(pool: &Pool, points: usize) -> usize {
    points
        .div_ceil(2 * pool.threads())
        .next_multiple_of(8)
        .max(64)
}

/// [`StepContext::eval_forces`] on the pool: the same forces, bit for bit. Each chunk of
/// points ([`force_chunk`]) is summed by one thread: its external forces, its spring forces
/// ([`crate::forces::add_spring_forces_in`]: every spring with an end in the chunk, in the
/// one-thread loop's order) and its capsule contact.
pub(crate) fn eval_forces(
    pool: &Pool,
    ctx: &StepContext,
    cloth: &Cloth,
    pos: &[DVec3],
    vel: &[DVec3],
    out: &mut [DVec3],
) {
    let (settings, springs) = (ctx.settings, ctx.springs);
    let (mass, state) = (&cloth.mass[..], &cloth.state[..]);
    pool.install(|| {
        let chunk = force_chunk(pool, out.len());
        out.par_chunks_mut(chunk).enumerate().for_each(|(c, o)| {
            let r = c * chunk..c * chunk + o.len();
            set_external_forces(settings, &mass[r.clone()], &vel[r.clone()], ctx.time, o);
            add_spring_forces_in(springs, pos, vel, r.start, o);
            let inputs = ctx.contact_inputs(
                &pos[r.clone()],
                &vel[r.clone()],
                &mass[r.clone()],
                &state[r],
            );
            add_contact_forces(&inputs, o);
        });
    });
}
