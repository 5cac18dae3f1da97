//! Forward-backward (semi-implicit, symplectic) Euler, eq. 9: the velocity first, then the
//! position with the new velocity.

use super::euler::{
    ChunkUpdate, POOL_MIN_POINTS, one_evaluation_step, update_and_drive, update_free,
};
use crate::cloth::{Cloth, PointState};
use crate::contact::ContactClearance;
use crate::forces::{add_spring_forces, add_spring_forces_around, set_external_forces};
use crate::parallel::Pool;
use crate::spring_runs_wide::Width;
use crate::step::{LinePoints, StepContext, drive_kinematic, drive_points};
use glam::DVec3;
use rayon::prelude::*;

/// Chunks of points of the step on the pool ([`FbEuler::step_on_pool`]): a count fixed by the
/// cloth, so that their scratch is made with the solver (two a thread on two threads, as the
/// force chunks of `parallel::force_chunk`; a pool of more than four threads leaves the rest
/// idle in this step). The count never changes a bit.
const CHUNKS: usize = 4;

/// Scratch of forward-backward Euler: one force evaluation's output.
#[derive(Clone, Debug)]
pub(crate) struct FbEuler {
    /// Force per point, N.
    force: LinePoints,
    /// The next step's force per point, N, when the AVX2 update writes its external forces
    /// (gravity alone) as it reads this step's ([`FbEuler::step_in_run`]); swapped with `force`.
    next: LinePoints,
    /// `force` holds this step's external forces already (the previous step's update wrote
    /// them).
    external_ready: bool,
    /// The vector unit of the one-thread point update.
    width: Width,
    /// The one-thread step's capsule contact tests, kept over the steps of an advance.
    clearance: ContactClearance,
    /// Points per chunk of the step on the pool (a multiple of eight).
    chunk: usize,
    /// Per chunk of points, the step on the pool's scratch (none for a cloth under
    /// [`POOL_MIN_POINTS`], which never steps on the pool).
    chunks: Vec<Chunk>,
}

/// One chunk of points' scratch of [`FbEuler::step_on_pool`], what [`FbEuler`] keeps for the
/// one-thread step but for the chunk alone, kept on the thread that takes the chunk.
#[derive(Clone, Debug)]
struct Chunk {
    /// Force per point of the cloth, N: exact on the chunk's points, partial sums of the springs
    /// that reach the chunk on the others (never read; a buffer of the chunk's own, so that
    /// the spring loop's blocks write both their ends unmasked).
    force: LinePoints,
    /// The next step's `force` on the chunk's points when the AVX2 update writes their
    /// gravity (as [`FbEuler::next`]); swapped with `force`.
    next: LinePoints,
    /// `force` holds this step's external forces on the chunk already.
    external_ready: bool,
    /// The chunk's capsule contact tests, kept over the steps of an advance.
    clearance: ContactClearance,
}

impl FbEuler {
    /// Scratch for a cloth of `points` points.
    pub(crate) fn new(points: usize) -> Self {
        let chunk = points.div_ceil(CHUNKS).next_multiple_of(8);
        let chunks = if points < POOL_MIN_POINTS {
            Vec::new()
        } else {
            (0..points.div_ceil(chunk))
                .map(|k| Chunk {
                    force: LinePoints::new(points),
                    next: LinePoints::new(points),
                    external_ready: false,
                    clearance: ContactClearance::new(chunk.min(points - k * chunk)),
                })
                .collect()
        };
        Self {
            force: LinePoints::new(points),
            next: LinePoints::new(points),
            external_ready: false,
            width: Width::detect(),
            clearance: ContactClearance::new(points),
            chunk,
            chunks,
        }
    }

    /// `v += a Δt`, then `x += v Δt`.
    pub(crate) fn step(&mut self, ctx: &StepContext, cloth: &mut Cloth) {
        let one_thread = ctx.pool.is_none() || cloth.len() < POOL_MIN_POINTS;
        if !(one_thread && ctx.continues) {
            self.clearance.forget();
        }
        if one_thread && (ctx.continues || ctx.continued) {
            self.step_in_run(ctx, cloth);
            return;
        }
        self.external_ready = false;
        if let Some(pool) = ctx
            .pool
            .filter(|_| !one_thread && ctx.cloth_contact.is_none())
        {
            self.step_on_pool(pool, ctx, cloth);
            return;
        }
        one_evaluation_step(
            self.force.as_mut_slice(),
            ctx,
            cloth,
            Self::update(self.width),
        );
    }

    /// The update of the free points on the vector unit `width` (the same bits on each).
    fn update(width: Width) -> ChunkUpdate {
        match width {
            #[cfg(target_arch = "x86_64")]
            // SAFETY: `width` came from `Width::detect`: the processor runs AVX-512F.
            Width::Avx512 => |x, v, f, m, state, dt| unsafe {
                update_avx512(UpdateArrays::new(x, v, f, m, state), dt)
            },
            #[cfg(target_arch = "x86_64")]
            // SAFETY: `width` came from `Width::detect`: the processor runs AVX2.
            Width::Avx2 => |x, v, f, m, state, dt| unsafe {
                update_avx2(UpdateArrays::new(x, v, f, m, state), dt, None)
            },
            _ => |x, v, f, m, state, dt| update_free(x, v, f, m, state, dt, advance_point),
        }
    }

    /// A step on the calling thread in a run of steps ([`StepContext::continues`]): the
    /// single-thread branch of `one_evaluation_step` (the forces of `StepContext::eval_forces`
    /// term by term in its order, then the update), its capsule contact testing only the points
    /// that may have reached a capsule since their last test ([`ContactClearance`]; the same
    /// forces). When the external force is gravity alone (no air damping, no wind) and the
    /// next step continues this one, the AVX2 update writes the next step's `g m` as it reads
    /// this step's forces (its divisions leave the stores time; the separate pass was 2 % of a
    /// `drape-capsules` step).
    fn step_in_run(&mut self, ctx: &StepContext, cloth: &mut Cloth) {
        let settings = ctx.settings;
        let dt = settings.dt;
        drive_kinematic(cloth, ctx.tau);
        let force = self.force.as_mut_slice();
        if !(ctx.continues && self.external_ready) {
            set_external_forces(settings, &cloth.mass, &cloth.vel, ctx.time, force);
        }
        add_spring_forces(ctx.springs, &cloth.pos, &cloth.vel, force);
        let inputs = ctx.contact_inputs(&cloth.pos, &cloth.vel, &cloth.mass, &cloth.state);
        self.clearance.add_forces(&inputs, force);
        if let Some(c) = ctx.cloth_contact {
            c.add_repulsion_forces(settings, &cloth.pos, &cloth.vel, force);
        }
        let (pos, vel, mass, state) = cloth.motion_mut();
        self.external_ready = gravity_by_update(ctx, self.width);
        if self.external_ready {
            #[cfg(target_arch = "x86_64")]
            {
                let next = Some((self.next.as_mut_slice(), settings.gravity));
                // SAFETY: `width` came from `Width::detect`: the processor runs AVX2.
                unsafe { update_avx2(UpdateArrays::new(pos, vel, force, mass, state), dt, next) };
                std::mem::swap(&mut self.force, &mut self.next);
            }
        } else {
            Self::update(self.width)(pos, vel, force, mass, state, dt);
        }
        drive_kinematic(cloth, ctx.tau + dt);
    }
}

impl FbEuler {
    /// A step on the pool by chunks of points (without cloth-cloth contact, whose repulsion
    /// sums over the whole cloth): what [`FbEuler::step_in_run`] does, each chunk on one
    /// thread with its own force buffer, in three passes over the chunks (the kinematic points
    /// driven to the step start; the forces; the update and the drive to the step end), each
    /// waiting for the one before (a chunk's springs read its neighbours' points). A chunk's
    /// forces are its external forces (or the gravity its last update wrote), the whole spring
    /// loop's blocks of the springs that reach it ([`add_spring_forces_around`]) and its capsule
    /// contact testing only its points that may have reached a capsule ([`ContactClearance`],
    /// kept over the steps of an advance): every point gets the one-thread step's operations in
    /// its order, so the same bits on any count of threads.
    fn step_on_pool(&mut self, pool: &Pool, ctx: &StepContext, cloth: &mut Cloth) {
        let settings = ctx.settings;
        let (dt, c, width) = (settings.dt, self.chunk, self.width);
        if !ctx.continues {
            for k in &mut self.chunks {
                k.clearance.forget();
                k.external_ready = false;
            }
        }
        // the AVX2 update writes the next step's gravity (see `step_in_run`)
        let gravity_next = gravity_by_update(ctx, width);
        let chunks = &mut self.chunks;
        pool.install(|| {
            update_and_drive(cloth, c, ctx.tau, None);
            let cl = &*cloth;
            chunks.par_iter_mut().enumerate().for_each(|(k, chunk)| {
                let r = k * c..(k * c + c).min(cl.len());
                let force = chunk.force.as_mut_slice();
                if !(ctx.continues && chunk.external_ready) {
                    let (m, v) = (&cl.mass[r.clone()], &cl.vel[r.clone()]);
                    set_external_forces(settings, m, v, ctx.time, &mut force[r.clone()]);
                }
                add_spring_forces_around(ctx.springs, &cl.pos, &cl.vel, r.start, r.end, force);
                let (x, v) = (&cl.pos[r.clone()], &cl.vel[r.clone()]);
                let inputs = ctx.contact_inputs(x, v, &cl.mass[r.clone()], &cl.state[r.clone()]);
                chunk.clearance.add_forces(&inputs, &mut force[r]);
            });
            let p = cloth.points_mut();
            let (mass, state, targets) = (p.mass, p.state, &p.targets);
            p.pos
                .par_chunks_mut(c)
                .zip(p.vel.par_chunks_mut(c))
                .zip(chunks.par_iter_mut())
                .enumerate()
                .for_each(|(k, ((x, v), chunk))| {
                    let r = k * c..k * c + x.len();
                    let (m, s) = (&mass[r.clone()], &state[r.clone()]);
                    let f = &chunk.force.as_mut_slice()[r.clone()];
                    chunk.external_ready = gravity_next;
                    if gravity_next {
                        #[cfg(target_arch = "x86_64")]
                        {
                            let next = &mut chunk.next.as_mut_slice()[r.clone()];
                            // SAFETY: `width` came from `Width::detect`: the processor runs
                            // AVX2.
                            let arrays = UpdateArrays::new(x, v, f, m, s);
                            unsafe { update_avx2(arrays, dt, Some((next, settings.gravity))) };
                            std::mem::swap(&mut chunk.force, &mut chunk.next);
                        }
                    } else {
                        Self::update(width)(x, v, f, m, s, dt);
                    }
                    let (tp, tv) = (&targets.0[r.clone()], &targets.1[r]);
                    drive_points(x, v, s, tp, tv, ctx.tau + dt);
                });
        });
    }
}

/// Whether this step's AVX2 update (on `width`) writes the next step's external forces: it
/// continues a run of steps and gravity is the only external force (no air damping, no wind).
fn gravity_by_update(ctx: &StepContext, width: Width) -> bool {
    let settings = ctx.settings;
    cfg!(target_arch = "x86_64")
        && ctx.continued
        && width == Width::Avx2
        && settings.air_damping == 0.0
        && settings.wind.amplitude == 0.0
}

/// One free point's step: `v += a Δt`, then `x += v Δt` with the new velocity.
#[inline(always)]
fn advance_point(x: &mut DVec3, v: &mut DVec3, a: DVec3, dt: f64) {
    *v += a * dt;
    *x += *v * dt;
}

/// The arrays of a chunk's point update (a [`ChunkUpdate`]'s), for the wide updates: every
/// point `0..n` is in each (checked), so a group of points can be read with vector loads.
#[cfg(target_arch = "x86_64")]
struct UpdateArrays<'a> {
    pos: &'a mut [DVec3],
    vel: &'a mut [DVec3],
    force: &'a [DVec3],
    mass: &'a [f64],
    state: &'a [PointState],
    /// Points, `pos.len()`.
    n: usize,
}

#[cfg(target_arch = "x86_64")]
impl<'a> UpdateArrays<'a> {
    /// The arrays, with `vel` as long as `pos` and `force`, `mass` and `state` at least as long.
    fn new(
        pos: &'a mut [DVec3],
        vel: &'a mut [DVec3],
        force: &'a [DVec3],
        mass: &'a [f64],
        state: &'a [PointState],
    ) -> Self {
        const _: () = assert!(std::mem::size_of::<DVec3>() == 24);
        let n = pos.len();
        assert!(vel.len() == n && force.len() >= n && mass.len() >= n && state.len() >= n);
        Self {
            pos,
            vel,
            force,
            mass,
            state,
            n,
        }
    }
}

/// The update of the free points, `a = f / m`, `v += a Δt`, `x += v Δt`, four points (three
/// registers of interleaved x y z) at a time where all four are free, one at a time in a group
/// with a driven point (no masked stores: microcoded on AMD): the scalar update's IEEE
/// operations lane by lane, so the same bits (its three divisions a point, two lanes at a
/// time in the compiled loop, were 7-8 % of a `drape-capsules` step on Zen 3). With `next`
/// = `(out, g)` it also sets `out` (as long as the points) to `g m` on every point, as
/// `set_external_forces` without air damping or wind (the same bits).
///
/// # Safety
/// The processor runs AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn update_avx2(p: UpdateArrays<'_>, dt: f64, next: Option<(&mut [DVec3], DVec3)>) {
    use std::arch::x86_64::*;
    let h = _mm256_set1_pd(dt);
    let full = p.n / 4 * 4;
    let g = next.as_ref().map_or(DVec3::ZERO, |(out, g)| {
        assert!(out.len() == p.n, "next forces out of range");
        *g
    });
    let mut next = next.map(|(out, _)| out);
    // gravity over the interleaved x y z of four points
    let g4 = [
        _mm256_setr_pd(g.x, g.y, g.z, g.x),
        _mm256_setr_pd(g.y, g.z, g.x, g.y),
        _mm256_setr_pd(g.z, g.x, g.y, g.z),
    ];
    let gravity = |out: &mut [DVec3], from: usize, mass: &[f64]| {
        for (o, &m) in out[from..from + mass.len()].iter_mut().zip(mass) {
            *o = g * m;
        }
    };
    for i in (0..full).step_by(4) {
        let group = i..i + 4;
        if p.state[group.clone()]
            .iter()
            .any(|s| *s != PointState::Free)
        {
            let (x, v) = (&mut p.pos[group.clone()], &mut p.vel[group.clone()]);
            let (f, m) = (&p.force[group.clone()], &p.mass[group.clone()]);
            update_free(x, v, f, m, &p.state[group], dt, advance_point);
            if let Some(out) = next.as_deref_mut() {
                gravity(out, i, m);
            }
            continue;
        }
        // SAFETY: points `i..i + 4` are inside all five slices (`UpdateArrays::new`): 12 f64
        // of each vector slice, 4 masses.
        unsafe {
            let m = _mm256_loadu_pd(p.mass.as_ptr().add(i));
            // each register's lanes hold x y z of points: their masses spread the same way
            let spread = [
                _mm256_permute4x64_pd::<0b01_00_00_00>(m),
                _mm256_permute4x64_pd::<0b10_10_01_01>(m),
                _mm256_permute4x64_pd::<0b11_11_11_10>(m),
            ];
            let f = p.force.as_ptr().add(i).cast::<f64>();
            let v = p.vel.as_mut_ptr().add(i).cast::<f64>();
            let x = p.pos.as_mut_ptr().add(i).cast::<f64>();
            for (r, m) in spread.iter().enumerate() {
                let a = _mm256_div_pd(_mm256_loadu_pd(f.add(4 * r)), *m);
                let v1 = _mm256_add_pd(_mm256_loadu_pd(v.add(4 * r)), _mm256_mul_pd(a, h));
                _mm256_storeu_pd(v.add(4 * r), v1);
                let x1 = _mm256_add_pd(_mm256_loadu_pd(x.add(4 * r)), _mm256_mul_pd(v1, h));
                _mm256_storeu_pd(x.add(4 * r), x1);
            }
            if let Some(out) = next.as_deref_mut() {
                // points `i..i + 4` are inside `out` (asserted: as long as the points)
                let o = out.as_mut_ptr().add(i).cast::<f64>();
                for (r, (g, m)) in g4.iter().zip(&spread).enumerate() {
                    _mm256_storeu_pd(o.add(4 * r), _mm256_mul_pd(*g, *m));
                }
            }
        }
    }
    let (x, v) = (&mut p.pos[full..], &mut p.vel[full..]);
    let (f, m) = (&p.force[full..p.n], &p.mass[full..p.n]);
    update_free(x, v, f, m, &p.state[full..p.n], dt, advance_point);
    if let Some(out) = next {
        gravity(out, full, m);
    }
}

/// The update of the free points, `a = f / m`, `v += a Δt`, `x += v Δt`, eight points (three
/// registers of interleaved x y z) at a time with masked stores for the free ones: the scalar
/// update's IEEE operations lane by lane, so the same bits (its three divisions a point were
/// a tenth of a `drape-capsules` step).
///
/// # Safety
/// The processor runs AVX-512F.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
unsafe fn update_avx512(arrays: UpdateArrays<'_>, dt: f64) {
    use std::arch::x86_64::*;
    let UpdateArrays {
        pos,
        vel,
        force,
        mass,
        state,
        n,
    } = arrays;
    let h = _mm512_set1_pd(dt);
    // each register's lanes hold x y z of points: their masses spread the same way
    let spread = [
        _mm512_setr_epi64(0, 0, 0, 1, 1, 1, 2, 2),
        _mm512_setr_epi64(2, 3, 3, 3, 4, 4, 4, 5),
        _mm512_setr_epi64(5, 5, 6, 6, 6, 7, 7, 7),
    ];
    let full = n / 8 * 8;
    for i in (0..full).step_by(8) {
        let mut free = 0u32;
        for j in 0..8 {
            free |= ((state[i + j] == PointState::Free) as u32 * 0b111) << (3 * j);
        }
        if free == 0 {
            continue;
        }
        // SAFETY: points `i..i + 8` are inside all five slices (asserted): 24 f64 of each
        // vector slice, 8 masses.
        unsafe {
            let m = _mm512_loadu_pd(mass.as_ptr().add(i));
            let (f, v, x) = (
                force.as_ptr().add(i).cast::<f64>(),
                vel.as_mut_ptr().add(i).cast::<f64>(),
                pos.as_mut_ptr().add(i).cast::<f64>(),
            );
            for (r, spread) in spread.iter().enumerate() {
                let keep = (free >> (8 * r)) as __mmask8;
                let a = _mm512_div_pd(
                    _mm512_loadu_pd(f.add(8 * r)),
                    _mm512_permutexvar_pd(*spread, m),
                );
                let v1 = _mm512_add_pd(_mm512_loadu_pd(v.add(8 * r)), _mm512_mul_pd(a, h));
                let x1 = _mm512_add_pd(_mm512_loadu_pd(x.add(8 * r)), _mm512_mul_pd(v1, h));
                _mm512_mask_storeu_pd(v.add(8 * r), keep, v1);
                _mm512_mask_storeu_pd(x.add(8 * r), keep, x1);
            }
        }
    }
    for i in full..n {
        if state[i] == PointState::Free {
            vel[i] += force[i] / mass[i] * dt;
            pos[i] += vel[i] * dt;
        }
    }
}

#[cfg(test)]
mod tests {
    use crate::{Solver, scenes};
    use glam::DVec3;

    #[test]
    fn the_wide_point_updates_give_the_scalar_bits() {
        use super::{FbEuler, advance_point, update_free};
        use crate::cloth::PointState;
        use crate::spring_runs::test_noise;
        use crate::spring_runs_wide::Width;
        // 23 points (groups of four and a remainder), some pinned or attached
        let n = 23;
        let mut seed = 11;
        let mut noise = |s: f64| {
            DVec3::new(
                test_noise(&mut seed),
                test_noise(&mut seed),
                test_noise(&mut seed),
            ) * s
        };
        let pos: Vec<DVec3> = (0..n).map(|_| noise(0.5)).collect();
        let vel: Vec<DVec3> = (0..n).map(|_| noise(2.0)).collect();
        let force: Vec<DVec3> = (0..n).map(|_| noise(0.01)).collect();
        let mass: Vec<f64> = (0..n).map(|i| 1e-3 * (1.0 + i as f64 * 0.37)).collect();
        let state: Vec<PointState> = (0..n)
            .map(|i| match i {
                5 => PointState::Pinned,
                14 => PointState::Attached,
                _ => PointState::Free,
            })
            .collect();
        let dt = 1.0 / 1920.0;
        let (mut x0, mut v0) = (pos.clone(), vel.clone());
        update_free(&mut x0, &mut v0, &force, &mass, &state, dt, advance_point);
        assert_ne!(x0, pos);
        assert_eq!(
            (x0[5], v0[14]),
            (pos[5], vel[14]),
            "driven points untouched"
        );
        for width in [Width::Avx2, Width::Avx512] {
            if !width.available() {
                continue;
            }
            let (mut x, mut v) = (pos.clone(), vel.clone());
            FbEuler::update(width)(&mut x, &mut v, &force, &mass, &state, dt);
            assert_eq!((x, v), (x0.clone(), v0.clone()), "{width:?}");
        }
        // the AVX2 update that also writes the next step's gravity: the same update, and
        // `set_external_forces`' `g m` on every point (driven ones and the remainder too)
        #[cfg(target_arch = "x86_64")]
        if Width::Avx2.available() {
            let settings = crate::SimSettings {
                air_damping: 0.0,
                wind: crate::WindSettings { amplitude: 0.0 },
                ..Default::default()
            };
            let mut expect = vec![DVec3::NAN; n];
            crate::forces::set_external_forces(&settings, &mass, &vel, 0.0, &mut expect);
            let (mut x, mut v, mut next) = (pos.clone(), vel.clone(), vec![DVec3::NAN; n]);
            let arrays = super::UpdateArrays::new(&mut x, &mut v, &force, &mass, &state);
            // SAFETY: the processor runs AVX2 (checked).
            unsafe { super::update_avx2(arrays, dt, Some((&mut next, settings.gravity))) };
            assert_eq!((x, v), (x0, v0), "with the next gravity");
            assert_eq!(next, expect);
        }
    }

    #[test]
    fn a_16k_point_tube_gives_the_same_bits_on_one_and_two_threads() {
        // the bench's 16k tube (the step on the pool by chunks of points), a capsule through
        // its wall across a chunk's border and moving, with the scene's damping and wind and
        // with gravity alone (the update then writes the next step's gravity)
        let (cloth0, scene, _) = scenes::pau_tube(248, 66, 0.02);
        let mut capsule = crate::Capsule::new(
            DVec3::new(0.79, 0.5, 0.0),
            DVec3::new(0.79, 0.85, 0.0),
            0.06,
        );
        (capsule.vel_a, capsule.vel_b) = (DVec3::new(0.6, 0.0, 0.3), DVec3::new(0.3, 0.2, 0.6));
        let capsules = [capsule];
        let still = crate::SimSettings {
            air_damping: 0.0,
            wind: crate::WindSettings { amplitude: 0.0 },
            ..scene
        };
        for settings in [scene, still] {
            let runs = [1, 2].map(|threads| {
                let mut cloth = cloth0.clone();
                let mut solver = Solver::new(settings, &cloth);
                solver.set_threads(threads);
                let mut deepest = 0.0f64;
                for _ in 0..3 {
                    let report = solver.advance(&mut cloth, &capsules, 1.0 / 60.0);
                    deepest = deepest.max(report.max_penetration_m);
                }
                (cloth, deepest)
            });
            assert!(runs[0].1 > 0.0, "in contact");
            assert_ne!(runs[0].0.positions(), cloth0.positions());
            assert_eq!(runs[1].0.positions(), runs[0].0.positions());
            assert_eq!(runs[1].0.velocities(), runs[0].0.velocities());
        }
    }

    #[test]
    fn an_advance_gives_the_bits_of_its_steps_taken_one_by_one() {
        // an advance keeps its capsule tests from step to step; steps by hand test every point
        let (mut cloth, settings, mut capsules) = scenes::drape_capsules(32, 12);
        for (k, c) in capsules.iter_mut().enumerate() {
            c.vel_a = DVec3::new(0.3 * (k as f64 - 6.0) / 6.0, 0.1, 0.2);
            c.vel_b = DVec3::new(0.0, 0.1, -0.3);
        }
        cloth.attach(200);
        cloth.set_target(200, cloth.positions()[200], DVec3::new(0.0, 0.5, 0.0));
        let mut by_hand = cloth.clone();
        let (mut advancing, mut stepping) =
            (Solver::new(settings, &cloth), Solver::new(settings, &cloth));
        for _ in 0..45 {
            let report = advancing.advance(&mut cloth, &capsules, 1.0 / 60.0);
            assert_eq!(report.substeps, 32);
            stepping.begin_frame();
            for _ in 0..32 {
                stepping.step(&mut by_hand, &capsules);
            }
            assert_eq!(cloth.positions(), by_hand.positions());
            assert_eq!(cloth.velocities(), by_hand.velocities());
        }
        let start = scenes::drape_capsules(32, 12).0;
        assert_ne!(cloth.positions(), start.positions());
        assert!(
            crate::diagnostics::max_penetration(&cloth, &capsules, 0.0) > 0.0,
            "in contact"
        );
    }
}
