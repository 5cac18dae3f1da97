//! The substep's first test of the candidates, four at once in AVX2 (chosen at run time as
//! the force loop's width is, [`crate::spring_runs_wide::Width`]): which of four consecutive
//! candidates may be active, i.e. within the thickness on their side, or through the other
//! within their reach, with the point's foot inside the triangle (the edges' closest points
//! interior). Nothing else is decided here: a candidate it keeps is tested again exactly
//! ([`super::ClothContact::active`]), and one it rejects is one that exact test would reject.
//!
//! The arithmetic is the exact test's own IEEE operations in its order (no fused
//! multiply-adds), the point-plane height compared squared (no square root, no division),
//! and every rejection holds by a relative margin ([`MARGIN`]) far above the rounding of the
//! few operations where the forms differ, so the results are bit for bit those of testing
//! every candidate exactly (tested against the exact test on random and near-threshold pairs).

/// Relative margin of the rejections, against the rounding where the wide form of a test is
/// not the exact test's operation for operation (a square against a square root, a product
/// against a quotient): a few units in the last place are about 1e-15.
pub(super) const MARGIN: f64 = 1e-9;

#[cfg(target_arch = "x86_64")]
pub(super) mod avx2 {
    use super::super::candidates::{EeList, VfList};
    use super::MARGIN;
    use glam::DVec3;
    use std::arch::x86_64::*;

    /// Four 3-vectors by coordinate.
    #[derive(Clone, Copy)]
    struct V3 {
        x: __m256d,
        y: __m256d,
        z: __m256d,
    }

    impl V3 {
        #[inline]
        #[target_feature(enable = "avx2")]
        fn sub(self, o: Self) -> Self {
            Self {
                x: _mm256_sub_pd(self.x, o.x),
                y: _mm256_sub_pd(self.y, o.y),
                z: _mm256_sub_pd(self.z, o.z),
            }
        }

        #[inline]
        #[target_feature(enable = "avx2")]
        fn add(self, o: Self) -> Self {
            Self {
                x: _mm256_add_pd(self.x, o.x),
                y: _mm256_add_pd(self.y, o.y),
                z: _mm256_add_pd(self.z, o.z),
            }
        }

        #[inline]
        #[target_feature(enable = "avx2")]
        fn scale(self, s: __m256d) -> Self {
            Self {
                x: _mm256_mul_pd(self.x, s),
                y: _mm256_mul_pd(self.y, s),
                z: _mm256_mul_pd(self.z, s),
            }
        }

        /// As `DVec3::dot`: `(x x' + y y') + z z'`.
        #[inline]
        #[target_feature(enable = "avx2")]
        fn dot(self, o: Self) -> __m256d {
            _mm256_add_pd(
                _mm256_add_pd(_mm256_mul_pd(self.x, o.x), _mm256_mul_pd(self.y, o.y)),
                _mm256_mul_pd(self.z, o.z),
            )
        }

        /// As `DVec3::cross`.
        #[inline]
        #[target_feature(enable = "avx2")]
        fn cross(self, o: Self) -> Self {
            Self {
                x: _mm256_sub_pd(_mm256_mul_pd(self.y, o.z), _mm256_mul_pd(o.y, self.z)),
                y: _mm256_sub_pd(_mm256_mul_pd(self.z, o.x), _mm256_mul_pd(o.z, self.x)),
                z: _mm256_sub_pd(_mm256_mul_pd(self.x, o.y), _mm256_mul_pd(o.x, self.y)),
            }
        }
    }

    /// The points `idx` of `pos`.
    ///
    /// # Safety
    /// Every index is below `pos.len()`, and `3 pos.len()` fits in an `i32`.
    #[inline]
    #[target_feature(enable = "avx2")]
    unsafe fn gather(pos: &[DVec3], idx: __m128i) -> V3 {
        const _: () = assert!(std::mem::size_of::<DVec3>() == 24);
        let base = pos.as_ptr().cast::<f64>();
        let i3 = _mm_add_epi32(_mm_add_epi32(idx, idx), idx);
        // SAFETY: point i's coordinates are f64 3i, 3i + 1, 3i + 2 of `pos`, in bounds.
        unsafe {
            V3 {
                x: _mm256_i32gather_pd::<8>(base, i3),
                y: _mm256_i32gather_pd::<8>(base.add(1), i3),
                z: _mm256_i32gather_pd::<8>(base.add(2), i3),
            }
        }
    }

    /// Four u32 from `v[k..k + 4]`.
    ///
    /// # Safety
    /// `k + 4 <= v.len()`.
    #[inline]
    #[target_feature(enable = "avx2")]
    unsafe fn load4(v: &[u32], k: usize) -> __m128i {
        // SAFETY: in bounds by the caller.
        unsafe { _mm_loadu_si128(v.as_ptr().add(k).cast()) }
    }

    /// Four f64 from `v[k..k + 4]`.
    ///
    /// # Safety
    /// `k + 4 <= v.len()`.
    #[inline]
    #[target_feature(enable = "avx2")]
    unsafe fn load4d(v: &[f64], k: usize) -> __m256d {
        // SAFETY: in bounds by the caller.
        unsafe { _mm256_loadu_pd(v.as_ptr().add(k)) }
    }

    /// The lanes of a comparison mask as four bits.
    #[inline]
    #[target_feature(enable = "avx2")]
    fn bits(m: __m256d) -> u32 {
        _mm256_movemask_pd(m) as u32
    }

    /// Bit `j` set when point-triangle candidate `k + j` of `vf` may be active at positions
    /// `pos` (m) for thickness `h` (m): not farther than `h` on its side, not deeper than its
    /// reach on the other, its foot not outside the triangle, the triangle not degenerate.
    ///
    /// # Safety
    /// `k + 4 <= vf.len()`; the candidates' points index `pos`, their triangles `triangles`,
    /// whose corners index `pos`; `3 pos.len()` and `3 triangles.len()` fit in an `i32`.
    #[inline]
    #[target_feature(enable = "avx2")]
    pub(in super::super) unsafe fn vf_may_act(
        pos: &[DVec3],
        triangles: &[[u32; 3]],
        vf: &VfList,
        k: usize,
        h: f64,
    ) -> u32 {
        // SAFETY: the bounds are the caller's.
        let (ip, it, side, reach) = unsafe {
            (
                load4(&vf.point, k),
                load4(&vf.triangle, k),
                load4d(&vf.side, k),
                load4d(&vf.reach, k),
            )
        };
        let t3 = _mm_add_epi32(_mm_add_epi32(it, it), it);
        let tb = triangles.as_ptr().cast::<i32>();
        // SAFETY: corner c of triangle t is u32 3t + c of `triangles`; the points index `pos`.
        let (p, a, b, c) = unsafe {
            let ia = _mm_i32gather_epi32::<4>(tb, t3);
            let ib = _mm_i32gather_epi32::<4>(tb.add(1), t3);
            let ic = _mm_i32gather_epi32::<4>(tb.add(2), t3);
            (
                gather(pos, ip),
                gather(pos, ia),
                gather(pos, ib),
                gather(pos, ic),
            )
        };
        // point_plane's e1, e2, n, area2, ap; the height is ap · n / √area2
        let (e1, e2) = (b.sub(a), c.sub(a));
        let n = e1.cross(e2);
        let area2 = n.dot(n);
        let ap = p.sub(a);
        let sv = _mm256_mul_pd(side, ap.dot(n));
        let sv2 = _mm256_mul_pd(sv, sv);
        let grow = _mm256_set1_pd(1.0 + MARGIN);
        let zero = _mm256_setzero_pd();
        // on its side, the height at least h (squared: sv² ≥ h² area2)
        let hh = _mm256_mul_pd(_mm256_set1_pd(h * h), grow);
        let far = _mm256_and_pd(
            _mm256_cmp_pd::<_CMP_GT_OQ>(sv, zero),
            _mm256_cmp_pd::<_CMP_GE_OQ>(sv2, _mm256_mul_pd(hh, area2)),
        );
        // on the other side, deeper than the reach
        let rr = _mm256_mul_pd(_mm256_mul_pd(reach, reach), grow);
        let deep = _mm256_and_pd(
            _mm256_cmp_pd::<_CMP_LT_OQ>(sv, zero),
            _mm256_cmp_pd::<_CMP_GT_OQ>(sv2, _mm256_mul_pd(rr, area2)),
        );
        // the foot's barycentric weights times area2 (PointPlane::foot's numerators)
        let wb = ap.cross(e2).dot(n);
        let wc = e1.cross(ap).dot(n);
        let tol = _mm256_mul_pd(_mm256_set1_pd(MARGIN), area2);
        let neg_tol = _mm256_sub_pd(zero, tol);
        let outside = _mm256_or_pd(
            _mm256_or_pd(
                _mm256_cmp_pd::<_CMP_LT_OQ>(wb, neg_tol),
                _mm256_cmp_pd::<_CMP_LT_OQ>(wc, neg_tol),
            ),
            _mm256_cmp_pd::<_CMP_GT_OQ>(_mm256_add_pd(wb, wc), _mm256_add_pd(area2, tol)),
        );
        let flat = _mm256_cmp_pd::<_CMP_LE_OQ>(area2, zero);
        let reject = _mm256_or_pd(_mm256_or_pd(far, deep), _mm256_or_pd(outside, flat));
        !bits(reject) & 0xf
    }

    /// Bit `j` set when edge-edge candidate `k + j` of `ee` may be active at positions `pos`
    /// (m) for thickness `h` (m): the edges not near parallel, their closest points interior,
    /// not farther apart than `h` on their side nor deeper than the reach on the other.
    ///
    /// # Safety
    /// `k + 4 <= ee.len()`; the candidates' edges index `edges`, whose ends index `pos`;
    /// `3 pos.len()` and `2 edges.len()` fit in an `i32`.
    #[inline]
    #[target_feature(enable = "avx2")]
    pub(in super::super) unsafe fn ee_may_act(
        pos: &[DVec3],
        edges: &[[u32; 2]],
        ee: &EeList,
        k: usize,
        h: f64,
    ) -> u32 {
        // SAFETY: the bounds are the caller's.
        let (ia, ib, reach, dir) = unsafe {
            (
                load4(&ee.a, k),
                load4(&ee.b, k),
                load4d(&ee.reach, k),
                V3 {
                    x: load4d(&ee.dir[0], k),
                    y: load4d(&ee.dir[1], k),
                    z: load4d(&ee.dir[2], k),
                },
            )
        };
        let (a2, b2) = (_mm_add_epi32(ia, ia), _mm_add_epi32(ib, ib));
        let eb = edges.as_ptr().cast::<i32>();
        // SAFETY: end e of edge i is u32 2i + e of `edges`; the ends index `pos`.
        let (p0, p1, q0, q1) = unsafe {
            (
                gather(pos, _mm_i32gather_epi32::<4>(eb, a2)),
                gather(pos, _mm_i32gather_epi32::<4>(eb.add(1), a2)),
                gather(pos, _mm_i32gather_epi32::<4>(eb, b2)),
                gather(pos, _mm_i32gather_epi32::<4>(eb.add(1), b2)),
            )
        };
        // proximity::edge_edge, operation for operation
        let (d1, d2, r) = (p1.sub(p0), q1.sub(q0), p0.sub(q0));
        let (a, e) = (d1.dot(d1), d2.dot(d2));
        let b = d1.dot(d2);
        let denom = _mm256_sub_pd(_mm256_mul_pd(a, e), _mm256_mul_pd(b, b));
        let zero = _mm256_setzero_pd();
        let one = _mm256_set1_pd(1.0);
        let parallel = _mm256_or_pd(
            _mm256_or_pd(
                _mm256_cmp_pd::<_CMP_LE_OQ>(a, zero),
                _mm256_cmp_pd::<_CMP_LE_OQ>(e, zero),
            ),
            _mm256_cmp_pd::<_CMP_LE_OQ>(
                denom,
                _mm256_mul_pd(_mm256_mul_pd(_mm256_set1_pd(1e-6), a), e),
            ),
        );
        let (c, f) = (d1.dot(r), d2.dot(r));
        let s = _mm256_div_pd(
            _mm256_sub_pd(_mm256_mul_pd(b, f), _mm256_mul_pd(c, e)),
            denom,
        );
        let t = _mm256_div_pd(_mm256_add_pd(_mm256_mul_pd(b, s), f), e);
        // interior: both strictly inside (0, 1), by a margin (the exact test decides there)
        let (lo, hi) = (_mm256_set1_pd(-MARGIN), _mm256_set1_pd(1.0 + MARGIN));
        let end = _mm256_or_pd(
            _mm256_or_pd(
                _mm256_cmp_pd::<_CMP_LT_OQ>(s, lo),
                _mm256_cmp_pd::<_CMP_GT_OQ>(s, hi),
            ),
            _mm256_or_pd(
                _mm256_cmp_pd::<_CMP_LT_OQ>(t, lo),
                _mm256_cmp_pd::<_CMP_GT_OQ>(t, hi),
            ),
        );
        // d = p0.lerp(p1, s) - q0.lerp(q1, t), lerp as glam's: x (1 - s) + y s
        let pa = p0.scale(_mm256_sub_pd(one, s)).add(p1.scale(s));
        let qb = q0.scale(_mm256_sub_pd(one, t)).add(q1.scale(t));
        let d = pa.sub(qb);
        let len2 = d.dot(d);
        let side = d.dot(dir);
        let grow = _mm256_set1_pd(1.0 + MARGIN);
        // on its side and at least h apart
        let far = _mm256_and_pd(
            _mm256_cmp_pd::<_CMP_GT_OQ>(side, zero),
            _mm256_cmp_pd::<_CMP_GE_OQ>(len2, _mm256_mul_pd(_mm256_set1_pd(h * h), grow)),
        );
        // farther apart than the reach and than h, on either side
        let reach = _mm256_max_pd(reach, _mm256_set1_pd(h));
        let beyond =
            _mm256_cmp_pd::<_CMP_GT_OQ>(len2, _mm256_mul_pd(_mm256_mul_pd(reach, reach), grow));
        let reject = _mm256_or_pd(_mm256_or_pd(parallel, end), _mm256_or_pd(far, beyond));
        !bits(reject) & 0xf
    }
}

use super::ClothContact;
use crate::spring_runs_wide::Width;
use glam::DVec3;

impl ClothContact {
    /// Calls `test(k, pos)` on the candidates `k` (point-triangle first, then edge-edge, in
    /// order) that may be active at positions `pos` (m) for thickness `h` (m); `test` returns
    /// whether it moved points, after which the rest of the block of four already tested wide
    /// is tested again exactly (the wide test saw the positions before the move). Returns how
    /// many calls moved points: the same calls and moves as calling `test` on every candidate.
    pub(super) fn sweep_may_act(
        &self,
        pos: &mut [DVec3],
        h: f64,
        mut test: impl FnMut(usize, &mut [DVec3]) -> bool,
    ) -> u64 {
        #[cfg(target_arch = "x86_64")]
        if self.width >= Width::Avx2 && self.wide_fits(pos) {
            // SAFETY: the processor runs AVX2 (`Width::detect`); the indices fit (checked).
            return unsafe { self.sweep_avx2(pos, h, &mut test) };
        }
        let _ = h;
        let mut moved = 0;
        for k in 0..self.vf.len() + self.ee.len() {
            moved += u64::from(test(k, pos));
        }
        moved
    }

    /// Calls `f(k)` on the candidates `k` (as [`ClothContact::sweep_may_act`]) that may be
    /// active at positions `pos` (m) for thickness `h` (m), in order.
    pub(super) fn each_may_act(&self, pos: &[DVec3], h: f64, mut f: impl FnMut(usize)) {
        #[cfg(target_arch = "x86_64")]
        if self.width >= Width::Avx2 && self.wide_fits(pos) {
            // SAFETY: as in `sweep_may_act`.
            return unsafe { self.each_avx2(pos, h, &mut f) };
        }
        let _ = h;
        (0..self.vf.len() + self.ee.len()).for_each(f);
    }

    /// Whether the wide test may read `pos` for these candidates: every candidate's points
    /// are points of `pos` (the candidates were collected for a cloth of this many points, and
    /// the triangles checked against it), and the gathers' offsets fit in an `i32`.
    fn wide_fits(&self, pos: &[DVec3]) -> bool {
        let limit = i32::MAX as usize / 3;
        pos.len() >= self.window_lo.len()
            && pos.len() >= self.inv_mass.len()
            && pos.len() <= limit
            && self.triangles.len() <= limit
            && self.edges.len() <= limit
    }

    /// [`ClothContact::sweep_may_act`] with the wide test in AVX2.
    ///
    /// # Safety
    /// The processor runs AVX2 and [`ClothContact::wide_fits`] holds for `pos`.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn sweep_avx2<F: FnMut(usize, &mut [DVec3]) -> bool>(
        &self,
        pos: &mut [DVec3],
        h: f64,
        test: &mut F,
    ) -> u64 {
        let (nvf, nee) = (self.vf.len(), self.ee.len());
        let mut moved = 0;
        let mut k = 0;
        while k + 4 <= nvf {
            // SAFETY: k + 4 <= the candidates; the indices are of `pos` (the caller's).
            let may = unsafe { avx2::vf_may_act(pos, &self.triangles, &self.vf, k, h) };
            if may != 0 {
                moved += block(test, k, may, pos);
            }
            k += 4;
        }
        // the last few exactly
        for k in k..nvf {
            moved += u64::from(test(k, pos));
        }
        let mut k = 0;
        while k + 4 <= nee {
            // SAFETY: as above.
            let may = unsafe { avx2::ee_may_act(pos, &self.edges, &self.ee, k, h) };
            if may != 0 {
                moved += block(test, nvf + k, may, pos);
            }
            k += 4;
        }
        for k in k..nee {
            moved += u64::from(test(nvf + k, pos));
        }
        moved
    }

    /// [`ClothContact::each_may_act`] with the wide test in AVX2.
    ///
    /// # Safety
    /// As [`ClothContact::sweep_avx2`].
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn each_avx2<F: FnMut(usize)>(&self, pos: &[DVec3], h: f64, f: &mut F) {
        let (nvf, nee) = (self.vf.len(), self.ee.len());
        let each = |f: &mut F, k0: usize, mut may: u32| {
            while may != 0 {
                f(k0 + may.trailing_zeros() as usize);
                may &= may - 1;
            }
        };
        let mut k = 0;
        while k + 4 <= nvf {
            // SAFETY: k + 4 <= the candidates; the indices are of `pos` (the caller's).
            each(f, k, unsafe {
                avx2::vf_may_act(pos, &self.triangles, &self.vf, k, h)
            });
            k += 4;
        }
        (k..nvf).for_each(&mut *f);
        let mut k = 0;
        while k + 4 <= nee {
            // SAFETY: as above.
            each(f, nvf + k, unsafe {
                avx2::ee_may_act(pos, &self.edges, &self.ee, k, h)
            });
            k += 4;
        }
        (nvf + k..nvf + nee).for_each(f);
    }
}

/// The candidates `k0..k0 + 4` of one block after the wide test: `test` on those of `may`,
/// and on every one after a call that moved points. Returns the calls that moved points.
#[inline]
fn block<F: FnMut(usize, &mut [DVec3]) -> bool>(
    test: &mut F,
    k0: usize,
    may: u32,
    pos: &mut [DVec3],
) -> u64 {
    let mut moved = 0;
    for j in 0..4 {
        if moved > 0 || may & (1 << j) != 0 {
            moved += u64::from(test(k0 + j, pos));
        }
    }
    moved
}

#[cfg(test)]
mod tests {
    use super::super::{EdgeEdge, VertexFace, unique_edges};
    use super::*;
    use crate::settings::SelfContactSettings;

    /// A small deterministic generator (xorshift64*), uniform in [0, 1).
    struct Rng(u64);

    impl Rng {
        fn next(&mut self) -> f64 {
            self.0 ^= self.0 >> 12;
            self.0 ^= self.0 << 25;
            self.0 ^= self.0 >> 27;
            (self.0.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11) as f64 / (1u64 << 53) as f64
        }

        fn below(&mut self, n: usize) -> usize {
            (self.next() * n as f64) as usize % n
        }
    }

    /// A crumpled sheet of `side`² points in a box a few thicknesses deep, its triangles, and
    /// candidates paired at random (point-triangle and edge-edge, random sides and reaches):
    /// many pairs near the thickness, on either side, with feet inside and out.
    fn crumpled(seed: u64, side: usize, pairs: usize) -> (ClothContact, Vec<DVec3>, f64) {
        let mut rng = Rng(seed);
        let h = SelfContactSettings::default().thickness;
        let mut pos = Vec::new();
        for j in 0..side {
            for i in 0..side {
                let jitter = DVec3::new(rng.next(), rng.next(), rng.next()) - 0.5;
                pos.push(DVec3::new(i as f64 * 0.004, j as f64 * 0.004, 0.0) + jitter * 0.006);
            }
        }
        let mut triangles = Vec::new();
        for j in 0..side - 1 {
            for i in 0..side - 1 {
                let p = (j * side + i) as u32;
                let s = side as u32;
                triangles.push([p, p + 1, p + s + 1]);
                triangles.push([p, p + s + 1, p + s]);
            }
        }
        let mut contact = ClothContact::new(pos.len(), &triangles).unwrap();
        contact.window_lo = vec![DVec3::ZERO; pos.len()];
        contact.window_hi = vec![DVec3::ZERO; pos.len()];
        contact.inv_mass = vec![1.0; pos.len()];
        let edges = unique_edges(&triangles);
        for _ in 0..pairs {
            let reach = h * (1.0 + 3.0 * rng.next());
            let side = if rng.next() < 0.5 { 1.0 } else { -1.0 };
            contact.vf.push(VertexFace {
                point: rng.below(pos.len()) as u32,
                triangle: rng.below(triangles.len()) as u32,
                side,
                reach,
            });
            let dir = (DVec3::new(rng.next(), rng.next(), rng.next()) - 0.5).normalize();
            let (a, b) = (rng.below(edges.len()), rng.below(edges.len()));
            contact.ee.push(EdgeEdge {
                a: a.min(b) as u32,
                b: a.max(b) as u32,
                dir,
                reach,
            });
        }
        (contact, pos, h)
    }

    #[cfg(target_arch = "x86_64")]
    #[test]
    fn the_wide_test_rejects_only_what_the_exact_test_rejects() {
        if !std::arch::is_x86_feature_detected!("avx2") {
            println!("no AVX2 on this processor: not compared");
            return;
        }
        let (mut kept, mut rejected, mut active) = (0, 0, 0);
        for seed in 1..40 {
            let (mut contact, mut pos, h) = crumpled(seed, 12, 400);
            // some points put exactly at (and a hair off) the thickness over a triangle, so
            // that the margins are tried
            for k in 0..40 {
                let c = contact.vf.get(k);
                let t = contact.triangles[c.triangle as usize];
                if t.contains(&c.point) {
                    continue;
                }
                let [a, b, cc] = t.map(|i| pos[i as usize]);
                let n = (b - a).cross(cc - a).normalize();
                let off = [0.0, 1e-13, -1e-13, 1e-9][k % 4];
                let height = [h, -c.reach, h, -c.reach][(k / 4) % 4] + off;
                pos[c.point as usize] = (a + b + cc) / 3.0 + n * (c.side * height);
            }
            for test_h in [h, 2.0 * h] {
                let mut may = vec![false; contact.vf.len() + contact.ee.len()];
                contact.each_may_act(&pos, test_h, |k| may[k] = true);
                for (k, &m) in may.iter().enumerate() {
                    let exact = contact.active(k, &pos, test_h).is_some();
                    assert!(
                        m || !exact,
                        "seed {seed}, candidate {k} rejected but active"
                    );
                    kept += usize::from(m);
                    rejected += usize::from(!m);
                    active += usize::from(exact);
                }
            }
            contact.vf.retain(|c| c.point % 2 == 0);
        }
        println!("kept {kept}, rejected {rejected}, of which active {active}");
        assert!(
            rejected > kept,
            "the wide test rejects most: {rejected} against {kept}"
        );
        assert!(active > 100, "enough active pairs to compare: {active}");
    }

    #[test]
    fn every_width_projects_the_same_positions_bit_for_bit() {
        for seed in 1..20 {
            let (mut contact, pos, h) = crumpled(seed, 12, 600);
            let prev: Vec<DVec3> = pos
                .iter()
                .map(|x| *x + DVec3::new(0.0, 0.0, 1e-3))
                .collect();
            let w = contact.inv_mass.clone();
            let settings = SelfContactSettings {
                thickness: h,
                ..SelfContactSettings::default()
            };
            let mut projected = Vec::new();
            for width in [Width::Baseline, Width::detect()] {
                contact.width = width;
                let mut p = pos.clone();
                let moved = contact.project(&mut p, &prev, &w, &settings);
                assert!(moved > 0, "seed {seed}: some pairs are projected");
                projected.push((p, moved));
            }
            assert_eq!(projected[0], projected[1], "seed {seed}");
        }
    }
}
