//! XPBD's one-iteration block sweep ([`BlockSweep::project_once`]) for the widest vector unit
//! the processor has, chosen once at run time as the force loop's is
//! ([`crate::spring_runs_wide`]: AVX-512, AVX2 or the SSE2 baseline, capped by its environment
//! variable `HULA_CAD_VECTOR_WIDTH`).
//!
//! The tiled sweep takes at most AVX2 (`xpbd_tiles::sweep_width`: AVX-512 measured slower).
//! AVX2 has its own block of the runs written with intrinsics ([`avx2`]); the short-offset
//! blocks, the runs' tails and the single springs are the baseline's Rust code compiled with
//! the wider instruction set, as is all of AVX-512's sweep. Every lane does the scalar code's
//! IEEE operations in its order (no fused multiply-adds), so the positions are bit for bit the
//! baseline's (tested).

use super::xpbd::BlockSweep;
use crate::spring_runs_wide::Width;
use glam::DVec3;

/// [`BlockSweep::project_once`] on the vector unit `width` (which the caller has from
/// [`Width::detect`], so the processor runs it).
#[inline]
pub(super) fn project_once(
    width: Width,
    sweep: &BlockSweep,
    w: &[f64],
    prev: &[DVec3],
    pos: &mut [DVec3],
    h: f64,
) {
    match width {
        #[cfg(target_arch = "x86_64")]
        // SAFETY: `width` came from `Width::detect`, so the processor runs AVX-512F.
        Width::Avx512 => unsafe { project_avx512(sweep, w, prev, pos, h) },
        #[cfg(target_arch = "x86_64")]
        // SAFETY: `width` came from `Width::detect`, so the processor runs AVX2.
        Width::Avx2 => unsafe { project_avx2(sweep, w, prev, pos, h) },
        _ => sweep.project_once(w, prev, pos, h),
    }
}

/// The sweep with AVX2 enabled: the runs' blocks of [`avx2`], the rest the baseline's code
/// vectorised four lanes wide.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn project_avx2(sweep: &BlockSweep, w: &[f64], prev: &[DVec3], pos: &mut [DVec3], h: f64) {
    sweep.project_once_on::<AVX2>(w, prev, pos, h);
}

/// [`ProjectOnce`](super::xpbd::ProjectOnce) with the blocks of [`avx2`].
#[cfg(target_arch = "x86_64")]
const AVX2: u8 = 2;

/// The one-iteration projection's blocks of eight springs written for AVX2: the runs' blocks
/// `(a + j, b + j)` (`b >= a + 8`) and the short-offset blocks (offsets 1, 2 and 4 within
/// 16 points), each as two groups of four springs.
///
/// The compiled blocks (`xpbd::project_block`, `project_short_block`) left much of their work
/// in scalar `vmulsd` (the interleaved `DVec3` coordinates). Here four consecutive points are
/// three 256-bit registers of interleaved x y z, split into x, y, z registers
/// (`spring_runs_wide`'s split): a run block takes the differences `x_a - x_b` and
/// `(x_a - q_a) - (x_b - q_b)` in the interleaved form, splits them, and spreads the factors
/// `w_a s`, `w_b s` back over the interleaved form (one `vpermpd` a register); a short block
/// splits its 16 points and their moves `x - q`, picks the `a` and `b` ends with one
/// in-lane unpack or `vperm2f128` a register, updates them split, and merges them back. The
/// squared lengths, the square root, the two divisions and the factor are computed four
/// lanes at a time. Each point is loaded and stored once (the two groups of a block share no
/// point, so one after the other is the compiled blocks' all loads before all stores); no
/// masked stores. Every lane does
/// `xpbd::block_corrections`' IEEE operations in its order (no FMA), so the positions are
/// the baseline's bit for bit. Addresses are `wrapping_add` (inside the arrays, asserted): the
/// same code as `add` in a release build, without `add`'s precondition checks in the dev
/// profile's debug assertions (a quarter of the dev build's instructions here otherwise).
#[cfg(target_arch = "x86_64")]
mod avx2 {
    use super::AVX2;
    use crate::cloth::Spring;
    use crate::integrators::xpbd::{ProjectOnce, ShortBlocks, short_pairs};
    use crate::spring_runs::{BLOCK, SpringPass};
    use crate::spring_runs_wide::avx2::{Four, dot, load, split, spread, sub3};
    use glam::DVec3;
    use std::arch::x86_64::*;

    // a group reads four points as 12 packed f64, a block two groups
    const _: () = assert!(BLOCK == 8 && std::mem::size_of::<DVec3>() == 24);
    // the pairs the short blocks' lane picks assume: offset 1 (0, 1), (2, 3), ...; offset 2
    // (0, 2), (1, 3), (4, 6), ...; offset 4 (0, 4) .. (3, 7), (8, 12) ..
    const _: () = {
        let (p1, p2, p4) = (short_pairs::<1>(), short_pairs::<2>(), short_pairs::<4>());
        let mut e = 0;
        while e < BLOCK {
            assert!(p1[e].0 == 2 * e && p1[e].1 == 2 * e + 1);
            assert!(p2[e].0 == 4 * (e / 2) + e % 2 && p2[e].1 == p2[e].0 + 2);
            assert!(p4[e].0 == 8 * (e / 4) + e % 4 && p4[e].1 == p4[e].0 + 4);
            e += 1;
        }
    };

    impl SpringPass for ProjectOnce<'_, AVX2> {
        #[inline(always)]
        fn block(&mut self, a: usize, b: usize, consts: [&[f64; BLOCK]; 3]) {
            // SAFETY: this pass is only built in `project_avx2`, which runs where the
            // processor has AVX2.
            unsafe { run_block(self, a, b, consts) }
        }

        #[inline(always)]
        fn one(&mut self, spring: &Spring) {
            self.one_spring(spring);
        }
    }

    impl ShortBlocks for ProjectOnce<'_, AVX2> {
        #[inline(always)]
        fn short_block<const O: usize>(&mut self, p0: usize, consts: [&[f64; BLOCK]; 3]) {
            // SAFETY: as in `block`.
            unsafe { short_block::<O>(self, p0, consts) }
        }
    }

    /// Stores `v` (four interleaved points) at `p`.
    ///
    /// # Safety
    /// `p` points at four writable `DVec3`.
    #[inline]
    #[target_feature(enable = "avx2")]
    unsafe fn store(p: *mut DVec3, v: Four) {
        let p = p.cast::<f64>();
        for (r, v) in v.into_iter().enumerate() {
            // SAFETY: the caller's (a point is three f64).
            unsafe { _mm256_storeu_pd(p.wrapping_add(4 * r), v) };
        }
    }

    /// `a + b` register by register.
    #[inline]
    #[target_feature(enable = "avx2")]
    fn add3(a: Four, b: Four) -> Four {
        [
            _mm256_add_pd(a[0], b[0]),
            _mm256_add_pd(a[1], b[1]),
            _mm256_add_pd(a[2], b[2]),
        ]
    }

    /// `x v` register by register.
    #[inline]
    #[target_feature(enable = "avx2")]
    fn mul3(x: Four, v: Four) -> Four {
        [
            _mm256_mul_pd(x[0], v[0]),
            _mm256_mul_pd(x[1], v[1]),
            _mm256_mul_pd(x[2], v[2]),
        ]
    }

    /// The inverse of [`split`]: the x, y and z of four points back into their interleaved
    /// form.
    #[inline]
    #[target_feature(enable = "avx2")]
    fn merge(v: Four) -> Four {
        let xy = _mm256_shuffle_pd::<0b0000>(v[0], v[1]);
        let zx = _mm256_shuffle_pd::<0b1010>(v[2], v[0]);
        let yz = _mm256_shuffle_pd::<0b1111>(v[1], v[2]);
        [
            _mm256_permute2f128_pd::<0x20>(xy, zx),
            _mm256_blend_pd::<0b1100>(yz, xy),
            _mm256_permute2f128_pd::<0x31>(zx, yz),
        ]
    }

    /// The factors `(w_a s, w_b s)` of four springs from the x, y, z of their `d = x_a - x_b`
    /// and `Δ = (x_a - q_a) - (x_b - q_b)`, their ends' inverse masses and their constants
    /// (rest lengths, stiffnesses, dashpots), for the substep `h` (and `h2 = h h`) broadcast:
    /// `s = (-k h² (len - L) - c h (d · Δ) / len) / (((k h² + c h) (w_a + w_b) + 1) len)`,
    /// `len = |d|`, and `s = 0` when both ends are fixed or the spring has no length
    /// (`xpbd::block_corrections`' operations in its order).
    #[inline]
    #[target_feature(enable = "avx2")]
    fn factors(
        d: Four,
        delta: Four,
        (wa, wb): (__m256d, __m256d),
        [rest, k, damping]: [__m256d; 3],
        (h, h2): (__m256d, __m256d),
    ) -> (__m256d, __m256d) {
        let zero = _mm256_setzero_pd();
        let len2 = dot(d, d);
        let rel = dot(d, delta);
        let wsum = _mm256_add_pd(wa, wb);
        let len = _mm256_sqrt_pd(len2);
        let kh2 = _mm256_mul_pd(k, h2);
        let ch = _mm256_mul_pd(damping, h);
        let grad_dx = _mm256_div_pd(rel, len);
        let neg_kh2 = _mm256_xor_pd(kh2, _mm256_set1_pd(-0.0));
        let num = _mm256_sub_pd(
            _mm256_mul_pd(neg_kh2, _mm256_sub_pd(len, rest)),
            _mm256_mul_pd(ch, grad_dx),
        );
        let den = _mm256_mul_pd(
            _mm256_add_pd(
                _mm256_mul_pd(_mm256_add_pd(kh2, ch), wsum),
                _mm256_set1_pd(1.0),
            ),
            len,
        );
        // 0 (+0.0) where both ends are fixed or the spring has no length, as the scalar
        // `wsum == 0.0 || len2 == 0.0` (a NaN is neither)
        let keep = _mm256_and_pd(
            _mm256_cmp_pd::<_CMP_NEQ_UQ>(wsum, zero),
            _mm256_cmp_pd::<_CMP_NEQ_UQ>(len2, zero),
        );
        let scale = _mm256_and_pd(keep, _mm256_div_pd(num, den));
        (_mm256_mul_pd(wa, scale), _mm256_mul_pd(wb, scale))
    }

    /// `(h, h h)` broadcast.
    #[inline]
    #[target_feature(enable = "avx2")]
    fn substep(h: f64) -> (__m256d, __m256d) {
        (_mm256_set1_pd(h), _mm256_set1_pd(h * h))
    }

    /// A run's block: the springs `(a + j, b + j)`, `j < 8`, `b >= a + 8`.
    #[inline]
    #[target_feature(enable = "avx2")]
    fn run_block(pass: &mut ProjectOnce<'_, AVX2>, a: usize, b: usize, consts: [&[f64; BLOCK]; 3]) {
        let (w, prev) = (pass.w, pass.prev);
        let n = pass.pos.len();
        assert!(
            a + BLOCK <= b && b + BLOCK <= n && prev.len() >= n && w.len() >= n,
            "block out of range"
        );
        let h = substep(pass.h);
        let x = pass.pos.as_mut_ptr();
        for g in 0..2 {
            let (pa, pb) = (a + 4 * g, b + 4 * g);
            // SAFETY (every load below): points `pa..pa + 4` and `pb..pb + 4` are inside `pos`,
            // `prev` and `w` (asserted), constants `4 g..4 g + 4` inside a block of eight.
            let (xa, xb, qa, qb, wa, wb, consts) = unsafe {
                (
                    load(x.wrapping_add(pa)),
                    load(x.wrapping_add(pb)),
                    load(prev.as_ptr().wrapping_add(pa)),
                    load(prev.as_ptr().wrapping_add(pb)),
                    _mm256_loadu_pd(w.as_ptr().wrapping_add(pa)),
                    _mm256_loadu_pd(w.as_ptr().wrapping_add(pb)),
                    consts.map(|c| _mm256_loadu_pd(c.as_ptr().wrapping_add(4 * g))),
                )
            };
            let d_aos = sub3(xa, xb);
            let d = split(d_aos);
            let delta = split(sub3(sub3(xa, qa), sub3(xb, qb)));
            let (sa, sb) = factors(d, delta, (wa, wb), consts, h);
            // SAFETY: as for the loads (the group's own points: `pa..pa + 4` and `pb..pb + 4`
            // are apart from each other and from the other group's, so the two groups in turn
            // give what all loads before all stores give)
            unsafe {
                store(x.wrapping_add(pa), add3(xa, mul3(d_aos, spread(sa))));
                store(x.wrapping_add(pb), sub3(xb, mul3(d_aos, spread(sb))));
            }
        }
    }

    /// The `a` and `b` ends of four springs of offset `O` among eight consecutive points
    /// `(lo, hi)` (four each, split or one value a point): offset 1 the even and the odd
    /// points by an in-lane unpack (lanes of springs 0, 2, 1, 3), offset 2 the first and the
    /// last two of each four by a `vperm2f128`, offset 4 the two fours. Each is its own
    /// inverse: `ends` of the `a` and `b` ends gives the eight points back.
    #[inline]
    #[target_feature(enable = "avx2")]
    fn ends<const O: usize>(lo: __m256d, hi: __m256d) -> (__m256d, __m256d) {
        match O {
            1 => (_mm256_unpacklo_pd(lo, hi), _mm256_unpackhi_pd(lo, hi)),
            2 => (
                _mm256_permute2f128_pd::<0x20>(lo, hi),
                _mm256_permute2f128_pd::<0x31>(lo, hi),
            ),
            _ => (lo, hi),
        }
    }

    /// [`ends`] of each coordinate.
    #[inline]
    #[target_feature(enable = "avx2")]
    fn ends3<const O: usize>(lo: Four, hi: Four) -> (Four, Four) {
        let [x, y, z] = [0, 1, 2].map(|c| ends::<O>(lo[c], hi[c]));
        ([x.0, y.0, z.0], [x.1, y.1, z.1])
    }

    /// Four constants of springs in order, in the lanes of [`ends`] (0, 2, 1, 3 for offset 1).
    #[inline]
    #[target_feature(enable = "avx2")]
    fn in_lanes<const O: usize>(c: __m256d) -> __m256d {
        if O == 1 {
            _mm256_permute4x64_pd::<0b11_01_10_00>(c)
        } else {
            c
        }
    }

    /// A short-offset block: the eight springs of offset `O` of [`short_pairs`] among the 16
    /// points from `p0`, each point an end of one spring.
    #[inline]
    #[target_feature(enable = "avx2")]
    fn short_block<const O: usize>(
        pass: &mut ProjectOnce<'_, AVX2>,
        p0: usize,
        consts: [&[f64; BLOCK]; 3],
    ) {
        let (w, prev) = (pass.w, pass.prev);
        let n = pass.pos.len();
        assert!(
            p0 + 2 * BLOCK <= n && prev.len() >= n && w.len() >= n,
            "block out of range"
        );
        let h = substep(pass.h);
        let x = pass.pos.as_mut_ptr();
        // springs `4 g..4 g + 4` have their ends among the points `p0 + 8 g..p0 + 8 g + 8`
        for g in 0..2 {
            let p = p0 + 8 * g;
            // SAFETY (every load below): points `p..p + 8` are inside `pos`, `prev` and `w`
            // (asserted), constants `4 g..4 g + 4` inside a block of eight.
            let (x_lo, x_hi, q_lo, q_hi, w_lo, w_hi, consts) = unsafe {
                (
                    load(x.wrapping_add(p)),
                    load(x.wrapping_add(p + 4)),
                    load(prev.as_ptr().wrapping_add(p)),
                    load(prev.as_ptr().wrapping_add(p + 4)),
                    _mm256_loadu_pd(w.as_ptr().wrapping_add(p)),
                    _mm256_loadu_pd(w.as_ptr().wrapping_add(p + 4)),
                    consts.map(|c| in_lanes::<O>(_mm256_loadu_pd(c.as_ptr().wrapping_add(4 * g)))),
                )
            };
            let (xa, xb) = ends3::<O>(split(x_lo), split(x_hi));
            let (ua, ub) = ends3::<O>(split(sub3(x_lo, q_lo)), split(sub3(x_hi, q_hi)));
            let d = sub3(xa, xb);
            let (sa, sb) = factors(d, sub3(ua, ub), ends::<O>(w_lo, w_hi), consts, h);
            let (xa, xb) = (add3(xa, mul3(d, [sa; 3])), sub3(xb, mul3(d, [sb; 3])));
            let [cx, cy, cz] = [0, 1, 2].map(|c| ends::<O>(xa[c], xb[c]));
            // SAFETY: as for the loads (the group's own points, loaded above).
            unsafe {
                store(x.wrapping_add(p), merge([cx.0, cy.0, cz.0]));
                store(x.wrapping_add(p + 4), merge([cx.1, cy.1, cz.1]));
            }
        }
    }
}

/// The sweep with AVX-512F enabled (eight lanes).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
unsafe fn project_avx512(sweep: &BlockSweep, w: &[f64], prev: &[DVec3], pos: &mut [DVec3], h: f64) {
    sweep.project_once(w, prev, pos, h);
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::forces::SpringSet;
    use crate::scenes;

    #[test]
    fn every_vector_width_gives_the_baseline_positions_bit_for_bit() {
        // a tube stretched and jittered, so that every spring projects (damped ones too)
        let (mut cloth, _, _) = scenes::pau_tube(48, 12, 0.03);
        for (i, p) in cloth.positions_mut().iter_mut().enumerate() {
            let k = i as f64;
            *p = *p * 1.01 + DVec3::new((k * 0.7).sin(), (k * 1.3).cos(), (k * 0.1).sin()) * 1e-3;
        }
        let set = SpringSet::new(&cloth);
        let sweep = BlockSweep::from_classes(set.classes(), cloth.len());
        let w: Vec<f64> = cloth.masses().iter().map(|m| 1.0 / m).collect();
        let prev: Vec<DVec3> = cloth.positions().iter().map(|p| *p * 0.999).collect();
        let run = |width: Width| {
            let mut pos = cloth.positions().to_vec();
            for _ in 0..3 {
                project_once(width, &sweep, &w, &prev, &mut pos, 1.0 / 600.0);
            }
            pos
        };
        let baseline = run(Width::Baseline);
        assert_ne!(baseline, cloth.positions());
        for width in [Width::Avx2, Width::Avx512] {
            if width.available() {
                assert!(run(width) == baseline, "{width:?}");
            } else {
                println!("{width:?}: not on this processor, not compared");
            }
        }
    }

    #[test]
    fn every_width_gives_the_baseline_positions_for_every_tail_length() {
        use crate::cloth::{Cloth, GridSprings, SpringParams};
        use crate::spring_runs::test_noise;
        // grids of 9..=17 columns: runs of offset `columns + 1` (shear) of 8..=16 springs a
        // row, so tails of every length 0..8 after a block; the top row fixed (w = 0, the
        // springs of two fixed ends move nothing), a spring of zero length, bending undamped
        for columns in 9..=17 {
            let p = SpringParams {
                stiffness: 30.0,
                damping: 0.01,
            };
            let springs = GridSprings {
                structural: p,
                shear: p,
                bending: SpringParams::new(10.0),
            };
            let (dx, dz) = (DVec3::X * 0.02, DVec3::Z * 0.02);
            let mut c = Cloth::grid(columns, 6, DVec3::ZERO, dx, dz, 0.001, springs);
            let mut seed = columns as u64;
            let mut jitter = || {
                DVec3::new(
                    test_noise(&mut seed),
                    test_noise(&mut seed),
                    test_noise(&mut seed),
                )
            };
            let mut pos: Vec<DVec3> = c
                .positions()
                .iter()
                .map(|&x| x + jitter() * 0.004)
                .collect();
            let prev: Vec<DVec3> = pos.iter().map(|&x| x + jitter() * 0.002).collect();
            pos[2 * columns + 3] = pos[3 * columns + 3];
            c.positions_mut().copy_from_slice(&pos);
            let w: Vec<f64> = (0..c.len())
                .map(|i| if i < columns { 0.0 } else { 1.0 / 0.001 })
                .collect();
            let set = SpringSet::new(&c);
            let sweep = BlockSweep::from_classes(set.classes(), c.len());
            let bits = |width: Width| {
                let mut x = pos.clone();
                for _ in 0..2 {
                    project_once(width, &sweep, &w, &prev, &mut x, 1.0 / 600.0);
                }
                bits_of(&x)
            };
            let baseline = bits(Width::Baseline);
            assert_ne!(baseline, bits_of(&pos), "{columns} columns: nothing moved");
            for width in [Width::Avx2, Width::Avx512] {
                if width.available() {
                    assert_eq!(bits(width), baseline, "{width:?}, {columns} columns");
                }
            }
        }
    }

    /// The bits of the points' coordinates.
    fn bits_of(pos: &[DVec3]) -> Vec<u64> {
        pos.iter()
            .flat_map(|p| p.to_array().map(f64::to_bits))
            .collect()
    }
}
