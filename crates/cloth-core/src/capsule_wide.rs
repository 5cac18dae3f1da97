//! The capsules' bounding boxes four at a time: which capsules' boxes (widened by a slack) hold
//! a point, as a bit mask, in AVX2 registers or one by one (the same answer: comparisons only).
//! XPBD's later contact passes test a pushed point against every capsule, and most boxes miss
//! it; the mask leaves only those that hold it to the exact test.

use glam::DVec3;

/// Capsules a mask covers.
pub(crate) const MASK_CAPSULES: usize = 64;

/// The boxes `(lo, hi)` of capsules as structure of arrays, padded to a multiple of four with
/// boxes that hold nothing (lo = +∞, hi = −∞), m.
#[derive(Clone, Debug, Default)]
pub(crate) struct CapsuleBoxes {
    /// Per coordinate (x, y, z), the boxes' lower corners, m.
    lo: [Vec<f64>; 3],
    /// Per coordinate, the upper corners, m.
    hi: [Vec<f64>; 3],
    /// The number of capsules (not counting the padding).
    len: usize,
}

impl CapsuleBoxes {
    /// The boxes `boxes` (lower, upper corner), in place of the ones before (no allocation
    /// once the count has been reached).
    pub(crate) fn fill(&mut self, boxes: impl ExactSizeIterator<Item = (DVec3, DVec3)>) {
        self.len = boxes.len();
        for v in self.lo.iter_mut().chain(&mut self.hi) {
            v.clear();
        }
        for (lo, hi) in boxes {
            for d in 0..3 {
                self.lo[d].push(lo[d]);
                self.hi[d].push(hi[d]);
            }
        }
        while !self.lo[0].len().is_multiple_of(4) {
            for d in 0..3 {
                self.lo[d].push(f64::INFINITY);
                self.hi[d].push(f64::NEG_INFINITY);
            }
        }
    }

    /// The number of capsules.
    pub(crate) fn len(&self) -> usize {
        self.len
    }

    /// Bit `k − from` set for each capsule `k` of `from..end` (at most [`MASK_CAPSULES`])
    /// whose box widened by `slack` (m) holds `p`: `p + slack >= lo` and `p − slack <= hi` in
    /// every coordinate, one box at a time.
    #[inline(always)]
    pub(crate) fn holding(&self, p: DVec3, slack: f64, from: usize, end: usize) -> u64 {
        debug_assert!(end - from <= MASK_CAPSULES && end <= self.len);
        let (up, down) = (p + DVec3::splat(slack), p - DVec3::splat(slack));
        let mut mask = 0;
        for k in from..end {
            let inside = (0..3).all(|d| up[d] >= self.lo[d][k] && down[d] <= self.hi[d][k]);
            mask |= u64::from(inside) << (k - from);
        }
        mask
    }

    /// [`CapsuleBoxes::holding`], four boxes at a time in AVX2 registers (the same mask).
    ///
    /// `#[inline(always)]` without `target_feature`, to inline into its AVX2 caller.
    ///
    /// # Safety
    /// The processor runs AVX2.
    #[cfg(target_arch = "x86_64")]
    #[inline(always)]
    pub(crate) unsafe fn holding_avx2(&self, p: DVec3, slack: f64, from: usize, end: usize) -> u64 {
        use std::arch::x86_64::*;
        assert!(end - from <= MASK_CAPSULES && end <= self.len);
        let (up, down) = (p + DVec3::splat(slack), p - DVec3::splat(slack));
        let mut mask = 0u64;
        let mut k = from & !3;
        // SAFETY (every intrinsic and load below): the processor runs AVX2 (the caller's);
        // each load reads boxes k..k + 4 with k a multiple of 4 below `end` <= `len`, inside
        // the arrays padded to a multiple of four.
        unsafe {
            let u = [
                _mm256_set1_pd(up.x),
                _mm256_set1_pd(up.y),
                _mm256_set1_pd(up.z),
            ];
            let w = [
                _mm256_set1_pd(down.x),
                _mm256_set1_pd(down.y),
                _mm256_set1_pd(down.z),
            ];
            while k < end {
                let mut all = _mm256_castsi256_pd(_mm256_set1_epi64x(-1));
                for d in 0..3 {
                    let lo = _mm256_loadu_pd(self.lo[d].as_ptr().add(k));
                    let hi = _mm256_loadu_pd(self.hi[d].as_ptr().add(k));
                    all = _mm256_and_pd(all, _mm256_cmp_pd::<_CMP_GE_OQ>(u[d], lo));
                    all = _mm256_and_pd(all, _mm256_cmp_pd::<_CMP_LE_OQ>(w[d], hi));
                }
                let four = _mm256_movemask_pd(all) as u64;
                // lanes k..k + 4 as bits k − from (those below `from` dropped)
                mask |= if k >= from {
                    four << (k - from)
                } else {
                    four >> (from - k)
                };
                k += 4;
            }
        }
        // lanes at `end` and past it dropped
        let n = end - from;
        if n < MASK_CAPSULES {
            mask & ((1u64 << n) - 1)
        } else {
            mask
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::spring_runs::test_noise;

    /// Boxes of every kind (ordinary, flat, empty, infinite, NaN corners) and points inside,
    /// on the faces, a hair outside, far and NaN: the four-at-a-time mask is the one-by-one
    /// mask for every range `from..end` of up to 64 of 70 boxes, with and without slack.
    #[cfg(target_arch = "x86_64")]
    #[test]
    fn four_boxes_at_a_time_answer_as_one_at_a_time() {
        if !crate::spring_runs_wide::Width::Avx2.available() {
            return;
        }
        let mut seed = 11;
        let n = 70;
        let corners: Vec<(DVec3, DVec3)> = (0..n)
            .map(|k| {
                let c = DVec3::new(
                    test_noise(&mut seed),
                    test_noise(&mut seed),
                    test_noise(&mut seed),
                ) * 0.5;
                let r = DVec3::new(
                    test_noise(&mut seed),
                    test_noise(&mut seed),
                    test_noise(&mut seed),
                )
                .abs()
                    * 0.4;
                match k % 7 {
                    0 => (c, c),
                    1 => (c + r, c - r),
                    2 => (DVec3::splat(f64::NEG_INFINITY), c + r),
                    3 => (DVec3::new(f64::NAN, c.y, c.z), c + r),
                    _ => (c - r, c + r),
                }
            })
            .collect();
        let mut boxes = CapsuleBoxes::default();
        boxes.fill(corners.iter().copied());
        assert_eq!(boxes.len(), n);
        let (mut held, mut all) = (0, 0);
        for t in 0..400 {
            let (lo, hi) = corners[t % n];
            let p = match t % 5 {
                0 => lo,
                1 => hi + DVec3::splat(1e-7),
                2 => DVec3::new(f64::NAN, 0.0, 0.0),
                _ => DVec3::new(
                    test_noise(&mut seed),
                    test_noise(&mut seed),
                    test_noise(&mut seed),
                ),
            };
            for slack in [0.0, 1e-6] {
                for (from, end) in [(0, n.min(64)), (3, 67), (6, n), (9, 10), (0, 0), (5, 5)] {
                    let one = boxes.holding(p, slack, from, end);
                    // SAFETY: the processor runs AVX2 (checked above).
                    let four = unsafe { boxes.holding_avx2(p, slack, from, end) };
                    assert_eq!(four, one, "point {t}, slack {slack}, boxes {from}..{end}");
                    held += one.count_ones();
                    all += end - from;
                }
            }
        }
        // both answers are common
        assert!(
            held as usize > all / 100 && (held as usize) < all / 2,
            "{held} of {all} held"
        );
    }
}
