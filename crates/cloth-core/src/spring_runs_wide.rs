//! The spring force loop of [`crate::spring_runs`] on the widest vector unit the processor
//! has, chosen once at run time: AVX-512 (eight f64 lanes), AVX2 (four), or the SSE2 baseline
//! (two) that every x86-64 processor has. Other architectures take the baseline.
//!
//! The environment variable `HULA_CAD_VECTOR_WIDTH` (`baseline`, `avx2`, `avx512`) caps the
//! choice, so that one width can be measured against another with one build.
//!
//! AVX2 and AVX-512 have their own blocks written with intrinsics ([`avx2`], [`avx512`]): the
//! compiled AVX-512 loop was the slowest of the three on the Xeon of earlier sessions (201 M
//! springs/s against 254 for SSE2; the intrinsics: 387-405), and the compiled AVX2 loop took
//! the square roots and divisions two lanes at a time, half the divider's throughput on Zen 3
//! (166 M springs/s on `drape-capsules`; the intrinsics: 297-323). The pooled chunks
//! (`add_in`) take the compiled AVX2 loop.
//! Every width does the same IEEE operations in the same order (add, multiply, divide, square
//! root, all correctly rounded; nothing is contracted into fused multiply-adds), so the forces
//! are bit for bit those of the baseline (tested).

use crate::spring_runs::SpringRuns;
use glam::DVec3;

/// The vector unit the force loop runs on.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, PartialOrd, Ord)]
pub(crate) enum Width {
    /// SSE2 (or the architecture's baseline).
    #[default]
    Baseline,
    /// AVX2.
    Avx2,
    /// AVX-512 (foundation).
    Avx512,
}

/// The environment variable that caps the width (`baseline`, `avx2` or `avx512`; for
/// measuring one against another, or to step around a processor's fault).
pub(crate) const WIDTH_VAR: &str = "HULA_CAD_VECTOR_WIDTH";

impl Width {
    /// The widest this processor runs, at most the one [`WIDTH_VAR`] names.
    pub(crate) fn detect() -> Self {
        let widest = Self::widest();
        let cap = match std::env::var(WIDTH_VAR).as_deref() {
            Ok("baseline") | Ok("sse2") => Self::Baseline,
            Ok("avx2") => Self::Avx2,
            _ => Self::Avx512,
        };
        widest.min(cap)
    }

    /// The widest this processor runs.
    fn widest() -> Self {
        #[cfg(target_arch = "x86_64")]
        {
            if std::arch::is_x86_feature_detected!("avx512f") {
                return Self::Avx512;
            }
            if std::arch::is_x86_feature_detected!("avx2") {
                return Self::Avx2;
            }
        }
        Self::Baseline
    }

    /// Whether this processor runs it.
    #[cfg(test)]
    pub(crate) fn available(self) -> bool {
        match self {
            Self::Baseline => true,
            #[cfg(target_arch = "x86_64")]
            Self::Avx2 => std::arch::is_x86_feature_detected!("avx2"),
            #[cfg(target_arch = "x86_64")]
            Self::Avx512 => std::arch::is_x86_feature_detected!("avx512f"),
            #[cfg(not(target_arch = "x86_64"))]
            _ => false,
        }
    }
}

/// Adds the forces of `runs` into `out` on the vector unit `width` (which the caller has
/// checked this processor runs: [`Width::detect`]); `DAMPED` as in [`SpringRuns::add_scalar`].
#[inline]
pub(crate) fn add<const DAMPED: bool>(
    width: Width,
    runs: &SpringRuns,
    pos: &[DVec3],
    vel: &[DVec3],
    out: &mut [DVec3],
) {
    // the sweep around every point is the whole sweep: each run whole, every loose spring
    add_around::<DAMPED>(width, runs, pos, vel, 0, pos.len(), out);
}

/// [`add`] for the points `lo..lo + out.len()` alone (`out[k]` is point `lo + k`,
/// [`SpringRuns::add_scalar_in`]): bit for bit the forces [`add`] gives them.
#[inline]
pub(crate) fn add_in<const DAMPED: bool>(
    width: Width,
    runs: &SpringRuns,
    pos: &[DVec3],
    vel: &[DVec3],
    lo: usize,
    out: &mut [DVec3],
) {
    match width {
        #[cfg(target_arch = "x86_64")]
        // SAFETY: `width` came from `Width::detect`, so the processor runs AVX-512F.
        Width::Avx512 => unsafe { add_in_avx512::<DAMPED>(runs, pos, vel, lo, out) },
        #[cfg(target_arch = "x86_64")]
        // SAFETY: `width` came from `Width::detect`, so the processor runs AVX2.
        Width::Avx2 => unsafe { add_in_avx2::<DAMPED>(runs, pos, vel, lo, out) },
        _ => runs.add_scalar_in::<DAMPED>(pos, vel, lo, out),
    }
}

/// [`add`] of the springs that may reach the points `lo..hi`, into a buffer of the caller's own
/// as long as the cloth ([`SpringRuns::add_around`]): those points get bit for bit what [`add`]
/// gives them, through the same passes' runs.
#[inline]
pub(crate) fn add_around<const DAMPED: bool>(
    width: Width,
    runs: &SpringRuns,
    pos: &[DVec3],
    vel: &[DVec3],
    lo: usize,
    hi: usize,
    out: &mut [DVec3],
) {
    match width {
        #[cfg(target_arch = "x86_64")]
        // SAFETY: `width` came from `Width::detect`, so the processor runs AVX-512F.
        Width::Avx512 => unsafe { add_avx512::<DAMPED>(runs, pos, vel, (lo, hi), out) },
        #[cfg(target_arch = "x86_64")]
        // SAFETY: `width` came from `Width::detect`, so the processor runs AVX2.
        Width::Avx2 => unsafe { add_avx2::<DAMPED>(runs, pos, vel, (lo, hi), out) },
        _ => runs.add_scalar::<DAMPED>(pos, vel, (lo, hi), out),
    }
}

/// [`add_in`] with AVX2 enabled.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn add_in_avx2<const DAMPED: bool>(
    runs: &SpringRuns,
    pos: &[DVec3],
    vel: &[DVec3],
    lo: usize,
    out: &mut [DVec3],
) {
    runs.add_scalar_in::<DAMPED>(pos, vel, lo, out);
}

/// [`add_in`] with AVX-512F enabled: the blocks of [`avx512::AddForcesIn`].
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
unsafe fn add_in_avx512<const DAMPED: bool>(
    runs: &SpringRuns,
    pos: &[DVec3],
    vel: &[DVec3],
    lo: usize,
    out: &mut [DVec3],
) {
    let hi = lo + out.len();
    runs.sweep_touching(
        lo,
        hi,
        &mut avx512::AddForcesIn::<DAMPED> { pos, vel, lo, out },
    );
}

/// The spring force pass of the vector width `W` ([`AVX2`] or [`AVX512`], whose blocks are in
/// the module of that name): adds the forces at `pos` (and, `DAMPED`, the dashpots' at `vel`)
/// into `out`. Built only inside a function that enables the width.
#[cfg(target_arch = "x86_64")]
struct AddForces<'a, const DAMPED: bool, const W: u8> {
    pos: &'a [DVec3],
    vel: &'a [DVec3],
    out: &'a mut [DVec3],
}

/// [`AddForces`] with the blocks of [`avx2`].
#[cfg(target_arch = "x86_64")]
const AVX2: u8 = 2;

/// [`AddForces`] with the blocks of [`avx512`].
#[cfg(target_arch = "x86_64")]
const AVX512: u8 = 5;

/// The loop with AVX2 enabled: each full block of eight springs through [`avx2`] (explicit
/// four-lane code on the points' interleaved coordinates), the row runs of offsets 1 and 2 with
/// each block's forces carried to the next, the rest as in the baseline; of the springs that
/// may reach the points `lo..hi` ([`SpringRuns::sweep_around`]; `0..n`: every spring). Out of
/// line: one copy for the whole loop and the chunks (inlined into both callers, the compiler
/// kept `run_wide` apart and the one-thread pass took 2.8 % more instructions).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
#[inline(never)]
unsafe fn add_avx2<const DAMPED: bool>(
    runs: &SpringRuns,
    pos: &[DVec3],
    vel: &[DVec3],
    (lo, hi): (usize, usize),
    out: &mut [DVec3],
) {
    runs.sweep_around(lo, hi, &mut AddForces::<DAMPED, AVX2> { pos, vel, out });
}

/// The force loop's blocks of eight springs written for AVX2, two groups of four lanes.
///
/// Four consecutive points are 12 consecutive f64 (x, y, z interleaved): three 256-bit
/// registers. The differences are taken in that form, split into x, y, z by two blends, a
/// `vperm2f128` and three in-lane shuffles, the four square roots and divisions done in one
/// 256-bit instruction each (the compiled loop did them two lanes at a time, at half the
/// divider's throughput on Zen 3), and the coefficients spread back over the interleaved form
/// by one `vpermpd` a register. Along a run the coefficients run ahead of the forces (the
/// lengths two blocks ahead, the square roots and divisions one block ahead: `run_wide`): a
/// block done whole, from loads to stores, is one chain of about 75 cycles (square root,
/// division) that the processor could not overlap with the next, so the divider waited for
/// the stores and the stores for the divider. Damped, `1/|d|` is `sqrt(l2) (1 / l2)` (the
/// square root and the division side by side, not one after the other), as in the scalar loop.
///
/// The row runs (offsets 1 and 2) do not store a block's `a` ends and load them back shifted
/// as its `b` ends: on Zen 3 a load that overlaps part of a just-stored register cannot take
/// its data from the store and waits for it to reach the cache (12 ns a block of eight,
/// measured). Each block instead loads and stores its eight `a` ends once, taking the previous
/// block's forces on them (carried in registers, shifted by one or two points) in the scalar
/// sweep's order. Tails are blocks whose lanes past the tail add -0.0 and subtract +0.0 (no
/// masked stores: microcoded on AMD, 2.3 ns each, measured). Every lane does the scalar loop's
/// IEEE operations in its order (no fused multiply-add), so the forces are the baseline's bit
/// for bit.
#[cfg(target_arch = "x86_64")]
pub(crate) mod avx2 {
    use super::{AVX2, AddForces};
    use crate::cloth::Spring;
    use crate::spring_runs::{BLOCK, Run, RunLayout, SpringPass, spring_one};
    use glam::DVec3;
    use std::arch::x86_64::*;

    // a group reads four points as 12 packed f64, a block two groups
    const _: () = assert!(BLOCK == 8 && std::mem::size_of::<DVec3>() == 24);

    /// Four interleaved points (x y z x, y z x y, z x y z).
    pub(crate) type Four = [__m256d; 3];

    /// Eight interleaved points (a block's ends): six registers.
    type Eight = [__m256d; 6];

    impl<const DAMPED: bool> SpringPass for AddForces<'_, DAMPED, AVX2> {
        #[inline(always)]
        fn block(&mut self, a: usize, b: usize, consts: [&[f64; BLOCK]; 3]) {
            let consts = [consts[0].as_slice(), consts[1], consts[2]];
            // SAFETY: this pass is only built in `add_avx2`, which runs where the processor
            // has AVX2.
            unsafe { padded_block(self, a, b, consts, BLOCK) }
        }

        #[inline(always)]
        fn one(&mut self, spring: &Spring) {
            spring_one::<DAMPED>(spring, self.pos, self.vel, self.out);
        }

        #[inline(always)]
        fn tail(&mut self, layout: &RunLayout, a: usize, b: usize, c: usize, n: usize) {
            match layout.apart_tail(a, b, c, n) {
                Some((rest, k, damping))
                    if a.max(b) + BLOCK <= self.pos.len().min(self.out.len()) =>
                {
                    let consts = [rest, k, damping.unwrap_or(&[])];
                    // SAFETY: as in `block`.
                    unsafe { padded_block(self, a, b, consts, n) }
                }
                // ends that overlap, or a block of eight from `a` or `b` past the last point
                _ => layout.one_by_one(self, a, b, c, n),
            }
        }

        #[inline(always)]
        fn run(&mut self, layout: &RunLayout, run: Run) {
            // SAFETY: as in `block`.
            match run.offset {
                1 => unsafe { run_wide::<DAMPED, 1>(self, layout, run) },
                2 => unsafe { run_wide::<DAMPED, 2>(self, layout, run) },
                _ => unsafe { run_wide::<DAMPED, 0>(self, layout, run) },
            }
        }
    }

    /// Four interleaved points from `p`.
    ///
    /// # Safety
    /// `p` points at four readable `DVec3`.
    #[inline]
    #[target_feature(enable = "avx2")]
    pub(crate) unsafe fn load(p: *const DVec3) -> Four {
        let p = p.cast::<f64>();
        // SAFETY: the 12 f64 are the caller's four points (size asserted above).
        unsafe {
            [
                _mm256_loadu_pd(p),
                _mm256_loadu_pd(p.wrapping_add(4)),
                _mm256_loadu_pd(p.wrapping_add(8)),
            ]
        }
    }

    /// `a - b`, register by register.
    #[inline]
    #[target_feature(enable = "avx2")]
    pub(crate) fn sub3(a: Four, b: Four) -> Four {
        [
            _mm256_sub_pd(a[0], b[0]),
            _mm256_sub_pd(a[1], b[1]),
            _mm256_sub_pd(a[2], b[2]),
        ]
    }

    /// Interleaved x y z of four points into the x, y and z of each: the halves
    /// (x0 y0 | x2 y2), (z0 x1 | z2 x3), (y1 z1 | y3 z3) by two blends and a `vperm2f128`, then
    /// one in-lane shuffle a coordinate.
    #[inline]
    #[target_feature(enable = "avx2")]
    pub(crate) fn split(v: Four) -> Four {
        let xy = _mm256_blend_pd::<0b1100>(v[0], v[1]);
        let zx = _mm256_permute2f128_pd::<0x21>(v[0], v[2]);
        let yz = _mm256_blend_pd::<0b1100>(v[1], v[2]);
        [
            _mm256_shuffle_pd::<0b1010>(xy, zx),
            _mm256_shuffle_pd::<0b0101>(xy, yz),
            _mm256_shuffle_pd::<0b1010>(zx, yz),
        ]
    }

    /// `(a.x b.x + a.y b.y) + a.z b.z` lane by lane (glam's `dot` order).
    #[inline]
    #[target_feature(enable = "avx2")]
    pub(crate) fn dot(a: Four, b: Four) -> __m256d {
        _mm256_add_pd(
            _mm256_add_pd(_mm256_mul_pd(a[0], b[0]), _mm256_mul_pd(a[1], b[1])),
            _mm256_mul_pd(a[2], b[2]),
        )
    }

    /// The force coefficients `c` (`f_a = c d`) of the eight springs `(a + j, b + j)`, four
    /// lanes a register, as [`crate::spring_runs`]'s `coefficient`; `consts` = rest lengths,
    /// stiffnesses, dashpots (the dashpots and `vel` read only when `DAMPED`) of the first
    /// `valid` of them (the lanes past `valid` read no constants and hold no use).
    ///
    /// `#[inline(always)]` without `target_feature` (the two cannot go together), so that it
    /// inlines into each AVX2 caller, its intrinsics with it: as a `target_feature` function
    /// the padded tails called it out of line (7.5 % of a `drape-capsules` step, session 9).
    ///
    /// # Safety
    /// The processor runs AVX2; points `a..a + 8` and `b..b + 8` are inside `pos` and, when
    /// damped, `vel`.
    #[inline(always)]
    unsafe fn coefficients<const DAMPED: bool>(
        pos: &[DVec3],
        vel: &[DVec3],
        a: usize,
        b: usize,
        consts: [&[f64]; 3],
        valid: usize,
    ) -> [__m256d; 2] {
        // SAFETY: the caller's.
        unsafe {
            let lengths = lengths::<DAMPED>(pos, vel, a, b);
            let roots = roots::<DAMPED>(&lengths, consts, valid);
            finish::<DAMPED>(&lengths, &roots, consts, valid)
        }
    }

    /// The squared lengths `l2` and (damped) `Δv·d` of the eight springs `(a + j, b + j)`,
    /// four lanes a register: the first stage of [`coefficients`].
    ///
    /// # Safety
    /// As [`coefficients`].
    #[inline(always)]
    unsafe fn lengths<const DAMPED: bool>(
        pos: &[DVec3],
        vel: &[DVec3],
        a: usize,
        b: usize,
    ) -> Lengths {
        debug_assert!(a.max(b) + BLOCK <= pos.len() && (!DAMPED || vel.len() >= pos.len()));
        let mut out = Lengths::ZERO;
        for g in 0..2 {
            let (pa, pb) = (a + 4 * g, b + 4 * g);
            // SAFETY: points `pa..pa + 4` and `pb..pb + 4` are inside `pos` and, when damped,
            // `vel` (the caller's); the processor runs AVX2.
            unsafe {
                let d = split(sub3(load(pos.as_ptr().add(pb)), load(pos.as_ptr().add(pa))));
                out.l2[g] = dot(d, d);
                if DAMPED {
                    let dv = sub3(load(vel.as_ptr().add(pb)), load(vel.as_ptr().add(pa)));
                    out.r[g] = dot(split(dv), d);
                }
            }
        }
        out
    }

    /// The first `valid` of a block's constants from `c` (lanes past `valid` zero, not read).
    ///
    /// # Safety
    /// The processor runs AVX2; `v` holds `valid.min(c + 4)` f64.
    #[inline(always)]
    unsafe fn get(v: &[f64], c: usize, valid: usize) -> __m256d {
        // SAFETY: the caller's (masked lanes are not read).
        unsafe {
            if valid >= c + 4 {
                _mm256_loadu_pd(v.as_ptr().add(c))
            } else {
                let m = _mm256_cmpgt_epi64(
                    _mm256_set1_epi64x((valid.max(c) - c) as i64),
                    _mm256_setr_epi64x(0, 1, 2, 3),
                );
                _mm256_maskload_pd(v.as_ptr().wrapping_add(c), m)
            }
        }
    }

    /// The divider's stage of [`coefficients`], as `inverse_length` in
    /// [`crate::spring_runs`]: damped, the square root and the division `1 / l2` side by side
    /// (`inv` = `sqrt(l2) (1 / l2)`, `rq` = `r (1 / l2)`); undamped, `inv` = `rest / sqrt(l2)`.
    ///
    /// # Safety
    /// The processor runs AVX2; each constant slice holds the first `valid` springs' (asserted).
    #[inline(always)]
    unsafe fn roots<const DAMPED: bool>(
        lengths: &Lengths,
        consts: [&[f64]; 3],
        valid: usize,
    ) -> Roots {
        let valid = valid.min(BLOCK);
        assert!(consts[0].len() >= valid, "constants out of range");
        // SAFETY: the caller's; `c..valid` is inside `rest` (asserted).
        unsafe {
            let mut out = Roots {
                inv: [_mm256_setzero_pd(); 2],
                rq: [_mm256_setzero_pd(); 2],
            };
            for g in 0..2 {
                let l2 = lengths.l2[g];
                if DAMPED {
                    let q = _mm256_div_pd(_mm256_set1_pd(1.0), l2);
                    out.inv[g] = _mm256_mul_pd(_mm256_sqrt_pd(l2), q);
                    out.rq[g] = _mm256_mul_pd(lengths.r[g], q);
                } else {
                    out.inv[g] = _mm256_div_pd(get(consts[0], 4 * g, valid), _mm256_sqrt_pd(l2));
                }
            }
            out
        }
    }

    /// A block's results of [`roots`], four lanes a register.
    struct Roots {
        /// `1 / |d|` damped, `rest / |d|` undamped.
        inv: [__m256d; 2],
        /// `Δv·d / |d|²` (damped).
        rq: [__m256d; 2],
    }

    /// The last stage of [`coefficients`]: the coefficients from the lengths and the roots
    /// ([`roots`]).
    ///
    /// # Safety
    /// As [`roots`].
    #[inline(always)]
    unsafe fn finish<const DAMPED: bool>(
        lengths: &Lengths,
        roots: &Roots,
        consts: [&[f64]; 3],
        valid: usize,
    ) -> [__m256d; 2] {
        let [rest, k, damping] = consts;
        let valid = valid.min(BLOCK);
        assert!(
            rest.len() >= valid && k.len() >= valid && (!DAMPED || damping.len() >= valid),
            "constants out of range"
        );
        // SAFETY (every intrinsic and load below): the processor runs AVX2 (the caller's),
        // and `c..valid` is inside each constant slice (asserted; masked lanes are not read).
        unsafe {
            let one = _mm256_set1_pd(1.0);
            let mut coefs = [_mm256_setzero_pd(); 2];
            for (g, coef) in coefs.iter_mut().enumerate() {
                let (c, l2, inv) = (4 * g, lengths.l2[g], roots.inv[g]);
                let k = get(k, c, valid);
                let c = if DAMPED {
                    _mm256_add_pd(
                        _mm256_mul_pd(
                            k,
                            _mm256_sub_pd(one, _mm256_mul_pd(get(rest, c, valid), inv)),
                        ),
                        _mm256_mul_pd(get(damping, c, valid), roots.rq[g]),
                    )
                } else {
                    _mm256_mul_pd(k, _mm256_sub_pd(one, inv))
                };
                // a spring of zero length (or a NaN one) exerts none, as `l2 > 0.0` in the
                // scalar loop (the mask's zero lanes are +0.0)
                *coef = _mm256_and_pd(_mm256_cmp_pd::<_CMP_GT_OQ>(l2, _mm256_setzero_pd()), c);
            }
            coefs
        }
    }

    /// A block's squared lengths and (damped) `Δv·d`, four lanes a register.
    #[derive(Clone, Copy)]
    struct Lengths {
        l2: [__m256d; 2],
        r: [__m256d; 2],
    }

    impl Lengths {
        /// Zero lanes.
        // SAFETY: all-zero bits are a valid `__m256d` (+0.0 lanes).
        const ZERO: Self = unsafe { std::mem::zeroed() };
    }

    /// Four values, one a point, spread over the interleaved form of four points (c0 c0 c0 c1,
    /// c1 c1 c2 c2, c2 c3 c3 c3): one `vpermpd` a register.
    #[inline]
    #[target_feature(enable = "avx2")]
    pub(crate) fn spread(c: __m256d) -> Four {
        [
            _mm256_permute4x64_pd::<0b01_00_00_00>(c),
            _mm256_permute4x64_pd::<0b10_10_01_01>(c),
            _mm256_permute4x64_pd::<0b11_11_11_10>(c),
        ]
    }

    /// The forces `c d` on the `a` ends of the eight springs `(a + j, b + j)` with the
    /// coefficients `coefs` ([`coefficients`]), interleaved like the points.
    ///
    /// # Safety
    /// Points `a..a + 8` and `b..b + 8` are inside `pos`.
    #[inline]
    #[target_feature(enable = "avx2")]
    unsafe fn forces(pos: &[DVec3], a: usize, b: usize, coefs: [__m256d; 2]) -> Eight {
        let mut f = [_mm256_setzero_pd(); 6];
        for (g, c) in coefs.into_iter().enumerate() {
            // SAFETY: the caller's.
            let d = unsafe {
                sub3(
                    load(pos.as_ptr().add(b + 4 * g)),
                    load(pos.as_ptr().add(a + 4 * g)),
                )
            };
            let c = spread(c);
            f[3 * g] = _mm256_mul_pd(d[0], c[0]);
            f[3 * g + 1] = _mm256_mul_pd(d[1], c[1]);
            f[3 * g + 2] = _mm256_mul_pd(d[2], c[2]);
        }
        f
    }

    /// Adds `fa` at the eight points from `a`, then subtracts `fb` at the eight from `b`
    /// (loaded after the `a` ends' stores: where they overlap, the `a` updates come first).
    ///
    /// # Safety
    /// Points `a..a + 8` and `b..b + 8` are inside `out`.
    #[inline]
    #[target_feature(enable = "avx2")]
    unsafe fn add_sub(out: &mut [DVec3], a: usize, b: usize, fa: &Eight, fb: &Eight) {
        let o = out.as_mut_ptr().cast::<f64>();
        // SAFETY: the caller's (a point is three f64).
        unsafe {
            for (r, f) in fa.iter().enumerate() {
                let p = o.add(3 * a + 4 * r);
                _mm256_storeu_pd(p, _mm256_add_pd(_mm256_loadu_pd(p), *f));
            }
            for (r, f) in fb.iter().enumerate() {
                let p = o.add(3 * b + 4 * r);
                _mm256_storeu_pd(p, _mm256_sub_pd(_mm256_loadu_pd(p), *f));
            }
        }
    }

    /// The block's forces `f` on the lanes of its first `n` springs (the first `3 n` f64) and
    /// `zero` on the others.
    #[inline]
    #[target_feature(enable = "avx2")]
    fn first_springs(f: Eight, n: usize, zero: f64) -> Eight {
        let below = _mm256_set1_epi64x(3 * n as i64);
        let mut kept = [_mm256_setzero_pd(); 6];
        for (r, (kept, f)) in kept.iter_mut().zip(f).enumerate() {
            let r = 4 * r as i64;
            let lane = _mm256_setr_epi64x(r, r + 1, r + 2, r + 3);
            let keep = _mm256_castsi256_pd(_mm256_cmpgt_epi64(below, lane));
            *kept = _mm256_blendv_pd(_mm256_set1_pd(zero), f, keep);
        }
        kept
    }

    /// The first `n <= 8` springs `(a + j, b + j)` as a block of eight: a full block, or a
    /// tail whose `a` and `b` ends are apart (each point takes one update from it) with the
    /// lanes past `n` adding -0.0 at their `a` ends and subtracting +0.0 at their `b` ends,
    /// which leaves every value as it is (-0.0 and NaN too): the points past the tail are
    /// stored back unchanged.
    #[inline]
    #[target_feature(enable = "avx2")]
    fn padded_block<const DAMPED: bool>(
        pass: &mut AddForces<'_, DAMPED, AVX2>,
        a: usize,
        b: usize,
        consts: [&[f64]; 3],
        n: usize,
    ) {
        let (pos, vel) = (pass.pos, pass.vel);
        assert!(
            a.max(b) + BLOCK <= pos.len().min(pass.out.len())
                && (!DAMPED || vel.len() >= pos.len()),
            "block out of range"
        );
        // SAFETY: points `a..a + 8` and `b..b + 8` are inside `pos`, `vel` and `out` (asserted).
        unsafe {
            let f = forces(pos, a, b, coefficients::<DAMPED>(pos, vel, a, b, consts, n));
            if n >= BLOCK {
                add_sub(pass.out, a, b, &f, &f);
            } else {
                let (fa, fb) = (first_springs(f, n, -0.0), first_springs(f, n, 0.0));
                add_sub(pass.out, a, b, &fa, &fb);
            }
        }
    }

    /// Subtracts the forces of the springs `from..from + count` of a block `f` at the points
    /// `at..at + count` of `out` (the `b` ends past a block), one point at a time.
    #[inline]
    #[target_feature(enable = "avx2")]
    fn past_block(out: &mut [DVec3], at: usize, f: &Eight, from: usize, count: usize) {
        let mut each = [0.0; 3 * BLOCK];
        for (r, f) in f.iter().enumerate() {
            // SAFETY: `each` holds the six registers' 24 f64.
            unsafe { _mm256_storeu_pd(each.as_mut_ptr().add(4 * r), *f) };
        }
        for i in 0..count {
            out[at + i] -= DVec3::from_slice(&each[3 * (from + i)..]);
        }
    }

    /// The forces `OFFSET` points behind those of the block `f`, the first `OFFSET` from the
    /// previous block's `prev`: for `OFFSET` 1 each register is the last three lanes of one
    /// and the first of the next (a `vperm2f128` and a shuffle), for 2 the upper half of one
    /// and the lower of the next (a `vperm2f128`).
    #[inline]
    #[target_feature(enable = "avx2")]
    fn behind<const OFFSET: usize>(prev: &Eight, f: &Eight) -> Eight {
        let r = [prev[4], prev[5], f[0], f[1], f[2], f[3], f[4], f[5]];
        let mut g = [_mm256_setzero_pd(); 6];
        for (k, g) in g.iter_mut().enumerate() {
            *g = if OFFSET == 1 {
                let (lo, hi) = (r[1 + k], r[2 + k]);
                _mm256_shuffle_pd::<0b0101>(lo, _mm256_permute2f128_pd::<0x21>(lo, hi))
            } else {
                _mm256_permute2f128_pd::<0x21>(r[k], r[1 + k])
            };
        }
        g
    }

    /// A full block at `p` of a run of offset `OFFSET` (1 or 2) as the scalar sweep takes it:
    /// point `i` of the block is an `a` end of spring `i` and a `b` end of spring
    /// `i - OFFSET`, of this block (`i >= OFFSET`: `(x + f_i) - f_{i - OFFSET}`) or of the
    /// previous one `prev` (`i < OFFSET`: `(x - f) + f_i`, the previous block's update
    /// first). The eight `a` ends are loaded and stored once; `prev` becomes `f`.
    ///
    /// # Safety
    /// Points `p..p + 8` are inside `out`.
    #[inline]
    #[target_feature(enable = "avx2")]
    unsafe fn carried<const OFFSET: usize>(
        out: &mut [DVec3],
        p: usize,
        prev: &mut Eight,
        f: Eight,
    ) {
        let g = behind::<OFFSET>(prev, &f);
        let o = out.as_mut_ptr().cast::<f64>();
        for (r, (f, g)) in f.iter().zip(&g).enumerate() {
            // SAFETY: the caller's.
            let x = unsafe { _mm256_loadu_pd(o.add(3 * p + 4 * r)) };
            let plus_first = _mm256_sub_pd(_mm256_add_pd(x, *f), *g);
            // lanes of the first `OFFSET` points (the first 3 OFFSET f64) take the previous
            // block's update first
            let x = match (OFFSET, r) {
                (1, 0) | (2, 0) | (2, 1) => {
                    let minus_first = _mm256_add_pd(_mm256_sub_pd(x, *g), *f);
                    if OFFSET == 1 {
                        _mm256_blend_pd::<0b1000>(minus_first, plus_first)
                    } else if r == 0 {
                        minus_first
                    } else {
                        _mm256_blend_pd::<0b1100>(minus_first, plus_first)
                    }
                }
                _ => plus_first,
            };
            // SAFETY: as for the load.
            unsafe { _mm256_storeu_pd(o.add(3 * p + 4 * r), x) };
        }
        *prev = f;
    }

    /// One run, block by block, then its tail. The coefficients ([`coefficients`]' three
    /// stages) run ahead of the forces: each step starts the next block's square roots and
    /// divisions on lengths taken a step before (ready, so the divider starts at once), takes
    /// the lengths of the block after it while they run, finishes the next block's
    /// coefficients and adds this block's forces (session 12: a block's coefficients begun
    /// from its loads had the divider wait on them, and the forces on the divider). `CARRY`
    /// 0: any offset, each block's `a` ends then its `b` ends ([`add_sub`]); 1 or 2: the run's
    /// offset, each block through [`carried`], the last block's updates of its last `CARRY`
    /// `b` ends made after it and the tail as a block of eight in the one-by-one order.
    #[inline]
    #[target_feature(enable = "avx2")]
    fn run_wide<const DAMPED: bool, const CARRY: usize>(
        pass: &mut AddForces<'_, DAMPED, AVX2>,
        layout: &RunLayout,
        run: Run,
    ) {
        let (first, offset, start, len) = run.unpack();
        debug_assert!(CARRY == 0 || offset == CARRY);
        let (pos, vel) = (pass.pos, pass.vel);
        let n = pos.len().min(pass.out.len());
        assert!(
            first + offset + len <= n && (!DAMPED || vel.len() >= pos.len()),
            "run out of range"
        );
        let full = len / BLOCK * BLOCK;
        let mut prev = [_mm256_setzero_pd(); 6];
        let blocks = full / BLOCK;
        let consts_of = |i: usize| {
            let [rest, k, damping] = layout.consts(start + BLOCK * i);
            [rest.as_slice(), k, damping]
        };
        // SAFETY: the run's points `first..first + offset + len` are inside `pos`, `vel` and
        // `out` (asserted), and so those of its full blocks.
        let lengths_of = |i: usize| unsafe {
            let p = first + BLOCK * i;
            lengths::<DAMPED>(pos, vel, p, p + offset)
        };
        let mut coef = [_mm256_setzero_pd(); 2];
        let mut ahead = Lengths::ZERO;
        if blocks > 0 {
            // SAFETY: as above.
            coef = unsafe {
                coefficients::<DAMPED>(pos, vel, first, first + offset, consts_of(0), BLOCK)
            };
            if blocks > 1 {
                ahead = lengths_of(1);
            }
        }
        for i in 0..blocks {
            let p = first + BLOCK * i;
            // SAFETY: as above.
            unsafe {
                let next = if i + 1 < blocks {
                    // the roots of the next block first (their lengths are ready), then the
                    // lengths of the one after, while the divider works
                    let roots = roots::<DAMPED>(&ahead, consts_of(i + 1), BLOCK);
                    let now = ahead;
                    if i + 2 < blocks {
                        ahead = lengths_of(i + 2);
                    }
                    finish::<DAMPED>(&now, &roots, consts_of(i + 1), BLOCK)
                } else {
                    coef
                };
                let f = forces(pos, p, p + offset, coef);
                if CARRY == 0 {
                    add_sub(pass.out, p, p + offset, &f, &f);
                } else {
                    carried::<CARRY>(pass.out, p, &mut prev, f);
                }
                coef = next;
            }
        }
        let (a, m) = (first + full, len - full);
        if CARRY == 0 {
            if m > 0 {
                pass.tail(layout, a, a + offset, start + full, m);
            }
            return;
        }
        if m == 0 || a + BLOCK + CARRY > n {
            // the last block's springs `8 - CARRY..8` on their `b` ends past it, then the
            // tail one spring at a time
            past_block(pass.out, a, &prev, BLOCK - CARRY, CARRY.min(full));
            return layout.one_by_one(pass, a, a + CARRY, start + full, m);
        }
        // The tail as a block of eight whose lanes past `m` add -0.0 and subtract +0.0 (no
        // change, as in `padded_block`). One spring at a time, each point's `b` update (of the
        // spring `CARRY` before) comes before its `a` update: `(x - g) + f` on every lane.
        let (rest, k, damping) = layout.consts_n(start + full, m);
        let consts = [rest, k, damping.unwrap_or(&[])];
        // SAFETY: points `a..a + 8 + CARRY` are inside `pos`, `vel` and `out` (checked above).
        let f = unsafe {
            forces(
                pos,
                a,
                a + CARRY,
                coefficients::<DAMPED>(pos, vel, a, a + CARRY, consts, m),
            )
        };
        let (fa, fb) = (first_springs(f, m, -0.0), first_springs(f, m, 0.0));
        let g = behind::<CARRY>(&prev, &fb);
        let o = pass.out.as_mut_ptr().cast::<f64>();
        for (r, (f, g)) in fa.iter().zip(&g).enumerate() {
            // SAFETY: as above.
            unsafe {
                let p = o.add(3 * a + 4 * r);
                _mm256_storeu_pd(p, _mm256_add_pd(_mm256_sub_pd(_mm256_loadu_pd(p), *g), *f));
            }
        }
        // the `b` ends past the block, of the springs `8 - CARRY..m`
        past_block(
            pass.out,
            a + BLOCK,
            &fb,
            BLOCK - CARRY,
            (m + CARRY).saturating_sub(BLOCK),
        );
    }
}

/// The loop with AVX-512F enabled: each full block of eight springs through
/// [`avx512::block`] (explicit eight-lane code on the points' interleaved coordinates), the
/// rest as in the baseline; of the springs that may reach `lo..hi`, out of line (as
/// [`add_avx2`]).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
#[inline(never)]
unsafe fn add_avx512<const DAMPED: bool>(
    runs: &SpringRuns,
    pos: &[DVec3],
    vel: &[DVec3],
    (lo, hi): (usize, usize),
    out: &mut [DVec3],
) {
    runs.sweep_around(lo, hi, &mut AddForces::<DAMPED, AVX512> { pos, vel, out });
}

/// The force loop's block of eight springs written for AVX-512F.
///
/// Eight consecutive points are 24 consecutive f64 (x, y, z interleaved): three 512-bit
/// registers. The differences `x_b - x_a` (and `v_b - v_a`) are taken in that interleaved form,
/// split into x, y, z registers by two permutes a coordinate, the squared lengths, square
/// roots, divisions and coefficients computed eight lanes at once, the coefficients spread back
/// over the interleaved form by one permute a register, and the forces added at the `a` ends and
/// subtracted at the `b` ends with three loads and stores each. Every lane does the scalar
/// loop's IEEE operations in its order (no fused multiply-add), so the forces are the
/// baseline's bit for bit.
#[cfg(target_arch = "x86_64")]
mod avx512 {
    use super::{AVX512, AddForces};
    use crate::cloth::Spring;
    use crate::spring_runs::{BLOCK, RunLayout, SpringPass, spring_one, spring_one_in};
    use glam::DVec3;
    use std::arch::x86_64::*;

    // the block reads eight points as 24 packed f64
    const _: () = assert!(BLOCK == 8 && std::mem::size_of::<DVec3>() == 24);

    impl<const DAMPED: bool> SpringPass for AddForces<'_, DAMPED, AVX512> {
        #[inline(always)]
        fn block(&mut self, a: usize, b: usize, consts: [&[f64; BLOCK]; 3]) {
            // SAFETY: this pass is only built in `add_avx512`, which runs where the processor
            // has AVX-512F.
            unsafe { block::<DAMPED>(self.pos, self.vel, self.out, a, b, Consts::Full(consts)) }
        }

        #[inline(always)]
        fn one(&mut self, spring: &Spring) {
            spring_one::<DAMPED>(spring, self.pos, self.vel, self.out);
        }

        #[inline(always)]
        fn tail(&mut self, layout: &RunLayout, a: usize, b: usize, c: usize, n: usize) {
            let Some((rest, k, damping)) = layout.apart_tail(a, b, c, n) else {
                return layout.one_by_one(self, a, b, c, n);
            };
            // SAFETY: as in `block`.
            unsafe {
                block::<DAMPED>(
                    self.pos,
                    self.vel,
                    self.out,
                    a,
                    b,
                    Consts::Tail { rest, k, damping },
                )
            }
        }
    }

    /// [`AddForces`] for the points `lo..lo + out.len()` alone (`out[k]` is point `lo + k`):
    /// the same blocks, their stores masked to the points in range.
    pub(super) struct AddForcesIn<'a, const DAMPED: bool> {
        pub(super) pos: &'a [DVec3],
        pub(super) vel: &'a [DVec3],
        pub(super) lo: usize,
        pub(super) out: &'a mut [DVec3],
    }

    impl<const DAMPED: bool> SpringPass for AddForcesIn<'_, DAMPED> {
        #[inline(always)]
        fn block(&mut self, a: usize, b: usize, consts: [&[f64; BLOCK]; 3]) {
            // SAFETY: built only in `add_in_avx512` (AVX-512F).
            unsafe {
                block_in::<DAMPED>(
                    self.pos,
                    self.vel,
                    self.lo,
                    self.out,
                    a,
                    b,
                    Consts::Full(consts),
                )
            }
        }

        #[inline(always)]
        fn one(&mut self, spring: &Spring) {
            spring_one_in::<DAMPED>(spring, self.pos, self.vel, self.lo, self.out);
        }

        #[inline(always)]
        fn tail(&mut self, layout: &RunLayout, a: usize, b: usize, c: usize, n: usize) {
            let Some((rest, k, damping)) = layout.apart_tail(a, b, c, n) else {
                return layout.one_by_one(self, a, b, c, n);
            };
            let consts = Consts::Tail { rest, k, damping };
            // SAFETY: as in `block`.
            unsafe { block_in::<DAMPED>(self.pos, self.vel, self.lo, self.out, a, b, consts) }
        }
    }

    /// The lanes of the three registers of eight interleaved points `p` with `lo <= p < hi`
    /// of the points `first..first + 8`.
    #[inline(always)]
    fn lanes_in(first: usize, lo: usize, hi: usize) -> [__mmask8; 3] {
        let from = lo.saturating_sub(first).min(8);
        let to = hi.saturating_sub(first).min(8);
        if from == 0 && to == 8 {
            return [0xff; 3];
        }
        let bits = ((1u32 << (3 * to)) - 1) & !((1u32 << (3 * from)) - 1);
        [
            bits as __mmask8,
            (bits >> 8) as __mmask8,
            (bits >> 16) as __mmask8,
        ]
    }

    /// The constants of a block.
    #[derive(Clone, Copy)]
    enum Consts<'a> {
        /// A full block of [`BLOCK`] springs: rest lengths, stiffnesses, dashpots.
        Full([&'a [f64; BLOCK]; 3]),
        /// The first `rest.len() < BLOCK` springs of a block (no dashpots undamped).
        Tail {
            rest: &'a [f64],
            k: &'a [f64],
            damping: Option<&'a [f64]>,
        },
    }

    /// The lanes of the three registers of `n <= 8` interleaved points.
    #[inline(always)]
    fn lanes(n: usize) -> [__mmask8; 3] {
        let bits = |from: usize| ((1u32 << (3 * n).saturating_sub(from).min(8)) - 1) as __mmask8;
        [bits(0), bits(8), bits(16)]
    }

    /// `n <= 8` interleaved points (24 f64, the lanes past `3 n` zero) from `p`.
    ///
    /// # Safety
    /// `p` points at `n` readable `DVec3` (masked lanes are not read).
    #[inline]
    #[target_feature(enable = "avx512f")]
    unsafe fn load(p: *const DVec3, m: [__mmask8; 3]) -> [__m512d; 3] {
        let p = p.cast::<f64>();
        // SAFETY: the lanes read are inside the `n` DVec3 (size asserted above); masked
        // lanes do not fault.
        unsafe {
            [
                _mm512_maskz_loadu_pd(m[0], p),
                _mm512_maskz_loadu_pd(m[1], p.add(8)),
                _mm512_maskz_loadu_pd(m[2], p.add(16)),
            ]
        }
    }

    /// Stores `n <= 8` interleaved points at `p` (the lanes of `m`).
    ///
    /// # Safety
    /// `p` points at `n` writable `DVec3`.
    #[inline]
    #[target_feature(enable = "avx512f")]
    unsafe fn store(p: *mut DVec3, m: [__mmask8; 3], v: [__m512d; 3]) {
        let p = p.cast::<f64>();
        // SAFETY: as in `load`, for writing.
        unsafe {
            _mm512_mask_storeu_pd(p, m[0], v[0]);
            _mm512_mask_storeu_pd(p.add(8), m[1], v[1]);
            _mm512_mask_storeu_pd(p.add(16), m[2], v[2]);
        }
    }

    /// `a - b`, register by register.
    #[inline]
    #[target_feature(enable = "avx512f")]
    fn sub3(a: [__m512d; 3], b: [__m512d; 3]) -> [__m512d; 3] {
        [
            _mm512_sub_pd(a[0], b[0]),
            _mm512_sub_pd(a[1], b[1]),
            _mm512_sub_pd(a[2], b[2]),
        ]
    }

    /// Interleaved x y z of eight points into the x, y and z of each.
    #[inline]
    #[target_feature(enable = "avx512f")]
    fn split(v: [__m512d; 3]) -> [__m512d; 3] {
        let pick = |i1: __m512i, i2: __m512i| {
            _mm512_permutex2var_pd(_mm512_permutex2var_pd(v[0], i1, v[1]), i2, v[2])
        };
        [
            pick(
                _mm512_setr_epi64(0, 3, 6, 9, 12, 15, 0, 0),
                _mm512_setr_epi64(0, 1, 2, 3, 4, 5, 10, 13),
            ),
            pick(
                _mm512_setr_epi64(1, 4, 7, 10, 13, 0, 0, 0),
                _mm512_setr_epi64(0, 1, 2, 3, 4, 8, 11, 14),
            ),
            pick(
                _mm512_setr_epi64(2, 5, 8, 11, 14, 0, 0, 0),
                _mm512_setr_epi64(0, 1, 2, 3, 4, 9, 12, 15),
            ),
        ]
    }

    /// `(a.x b.x + a.y b.y) + a.z b.z` lane by lane (glam's `dot` order).
    #[inline]
    #[target_feature(enable = "avx512f")]
    fn dot(a: [__m512d; 3], b: [__m512d; 3]) -> __m512d {
        _mm512_add_pd(
            _mm512_add_pd(_mm512_mul_pd(a[0], b[0]), _mm512_mul_pd(a[1], b[1])),
            _mm512_mul_pd(a[2], b[2]),
        )
    }

    /// The force loop's block ([`crate::spring_runs`]'s `spring_block`) in AVX-512F: the
    /// springs `(a + j, b + j)` for `j` below the block's length (8, or a tail's).
    #[inline]
    #[target_feature(enable = "avx512f")]
    fn block<const DAMPED: bool>(
        pos: &[DVec3],
        vel: &[DVec3],
        out: &mut [DVec3],
        a: usize,
        b: usize,
        consts: Consts,
    ) {
        let (len, m, f) = forces::<DAMPED>(pos, vel, a, b, consts);
        assert!(a.max(b) + len <= out.len(), "block out of range");
        let o = out.as_mut_ptr();
        // SAFETY: `a..a + len` and `b..b + len` are inside `out` (asserted); `m` covers `len`
        // points.
        unsafe { add_sub(o.add(a), o.add(b), [m; 2], f) }
    }

    /// [`block`] for the points `lo..lo + out.len()` alone (`out[k]` is point `lo + k`): the
    /// same forces, stored only for the ends in range.
    #[inline]
    #[target_feature(enable = "avx512f")]
    fn block_in<const DAMPED: bool>(
        pos: &[DVec3],
        vel: &[DVec3],
        lo: usize,
        out: &mut [DVec3],
        a: usize,
        b: usize,
        consts: Consts,
    ) {
        let hi = lo + out.len();
        let (_, m, f) = forces::<DAMPED>(pos, vel, a, b, consts);
        let and = |x: [__mmask8; 3], y: [__mmask8; 3]| [x[0] & y[0], x[1] & y[1], x[2] & y[2]];
        let ma = and(m, lanes_in(a, lo, hi));
        let mb = and(m, lanes_in(b, lo, hi));
        // `o` + p is point p's entry: outside `lo..hi` it lies outside `out` (but inside the
        // buffer `out` is a chunk of, which has an entry for every point), and only the lanes
        // of points inside `lo..hi` are read and written
        let o = out.as_mut_ptr().wrapping_sub(lo);
        // SAFETY: the lanes of `ma` and `mb` are points in `lo..hi`, inside `out`.
        unsafe { add_sub(o.wrapping_add(a), o.wrapping_add(b), [ma, mb], f) }
    }

    /// Adds `f` at `oa` (lanes `m[0]`), then subtracts it at `ob` (lanes `m[1]`).
    ///
    /// # Safety
    /// The lanes of `m` at `oa` and `ob` are writable.
    #[inline]
    #[target_feature(enable = "avx512f")]
    unsafe fn add_sub(oa: *mut DVec3, ob: *mut DVec3, m: [[__mmask8; 3]; 2], f: [__m512d; 3]) {
        // SAFETY: the caller's.
        unsafe {
            let sum = load(oa, m[0]);
            store(
                oa,
                m[0],
                [
                    _mm512_add_pd(sum[0], f[0]),
                    _mm512_add_pd(sum[1], f[1]),
                    _mm512_add_pd(sum[2], f[2]),
                ],
            );
            // loaded after the store: where the ends' ranges overlap, the `a` updates come first
            let sum = load(ob, m[1]);
            store(ob, m[1], sub3(sum, f));
        }
    }

    /// The forces on the `a` ends of the block's springs (interleaved like the points), with
    /// the block's length and the lanes of its points.
    #[inline]
    #[target_feature(enable = "avx512f")]
    fn forces<const DAMPED: bool>(
        pos: &[DVec3],
        vel: &[DVec3],
        a: usize,
        b: usize,
        consts: Consts,
    ) -> (usize, [__mmask8; 3], [__m512d; 3]) {
        let (len, m, [rest, k, damping]) = match consts {
            Consts::Full(c) => (
                BLOCK,
                [0xff; 3],
                // SAFETY: a block of constants is BLOCK = 8 f64.
                c.map(|c| unsafe { _mm512_loadu_pd(c.as_ptr()) }),
            ),
            Consts::Tail { rest, k, damping } => {
                let len = rest.len();
                assert!(len < BLOCK && k.len() == len && damping.is_none_or(|d| d.len() == len));
                let mask = ((1u32 << len) - 1) as __mmask8;
                // SAFETY: `len` f64 are read from each slice of `len` (masked lanes are not).
                let get = |c: &[f64]| unsafe { _mm512_maskz_loadu_pd(mask, c.as_ptr()) };
                let d = damping.map_or(_mm512_setzero_pd(), get);
                (len, lanes(len), [get(rest), get(k), d])
            }
        };
        let n = pos.len();
        assert!(
            a.max(b) + len <= n && (!DAMPED || vel.len() >= n),
            "block out of range"
        );
        // SAFETY (every load below): `a..a + len` and `b..b + len` are inside `pos` and, when
        // damped, `vel` (asserted), and the masks `m` cover `len` points.
        let d_aos = unsafe { sub3(load(pos.as_ptr().add(b), m), load(pos.as_ptr().add(a), m)) };
        let d = split(d_aos);
        let l2 = dot(d, d);
        let one = _mm512_set1_pd(1.0);
        let c = if DAMPED {
            let dv = unsafe { sub3(load(vel.as_ptr().add(b), m), load(vel.as_ptr().add(a), m)) };
            let dv = split(dv);
            let r = dot(dv, d);
            // the square root and the division side by side (`inverse_length`)
            let q = _mm512_div_pd(one, l2);
            let inv = _mm512_mul_pd(_mm512_sqrt_pd(l2), q);
            _mm512_add_pd(
                _mm512_mul_pd(k, _mm512_sub_pd(one, _mm512_mul_pd(rest, inv))),
                _mm512_mul_pd(damping, _mm512_mul_pd(r, q)),
            )
        } else {
            _mm512_mul_pd(
                k,
                _mm512_sub_pd(one, _mm512_div_pd(rest, _mm512_sqrt_pd(l2))),
            )
        };
        // a spring of zero length (or a NaN one) exerts none, as `l2 > 0.0` in the scalar loop
        let c = _mm512_maskz_mov_pd(_mm512_cmp_pd_mask::<_CMP_GT_OQ>(l2, _mm512_setzero_pd()), c);
        let f = [
            _mm512_mul_pd(
                d_aos[0],
                _mm512_permutexvar_pd(_mm512_setr_epi64(0, 0, 0, 1, 1, 1, 2, 2), c),
            ),
            _mm512_mul_pd(
                d_aos[1],
                _mm512_permutexvar_pd(_mm512_setr_epi64(2, 3, 3, 3, 4, 4, 4, 5), c),
            ),
            _mm512_mul_pd(
                d_aos[2],
                _mm512_permutexvar_pd(_mm512_setr_epi64(5, 5, 6, 6, 6, 7, 7, 7), c),
            ),
        ];
        (len, m, f)
    }
}
