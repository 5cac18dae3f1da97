//! Which cloth points are surely outside every capsule without testing them again: per point,
//! where it was when a contact pass last found it outside and, for each group of capsules, a
//! lower bound of its distance then to every capsule of the group (each grown by the contact
//! margin), against a bound of how far any capsule surface of that group has moved since (the
//! group's travel, [`Travel`]). A point that has moved less than what is left of its
//! clearance to every group after that group's travel is still outside every capsule, so a
//! contact pass may leave it out: projecting it (XPBD) or testing it for a force (the penalty
//! contact) would do nothing, and the results are bit for bit those of testing it. The groups
//! keep a skirt point hanging by the legs from being charged for the arms' swing: the arms'
//! travel is charged only against its (larger) clearance to the arms.
//!
//! Book-keeping and geometry only; the contact passes that find the clearances and use them
//! live in `contact` (the force-based integrators' penalty contact, one group) and
//! `integrators::xpbd` (XPBD's projection, the capsules grouped by how fast they move).

use crate::capsule::Capsule;
use glam::DVec3;
use rayon::prelude::*;

/// Taken off every clearance kept, m (1 µm): far above the rounding of the distances and of
/// the travel sum (a few units in the last place of coordinates of metres), far below any
/// clearance that saves a test.
const CLEARANCE_SLACK: f64 = 1e-6;

/// Groups of capsules whose travel is kept apart (four: one AVX2 register of budgets a point).
pub(crate) const GROUPS: usize = 4;

/// One figure per group of capsules, m.
pub(crate) type PerGroup = [f64; GROUPS];

/// A clearance to group 0 only (the other groups empty, so infinitely far), m.
pub(crate) fn in_group_0(lower: f64) -> PerGroup {
    let mut l = [f64::INFINITY; GROUPS];
    l[0] = lower;
    l
}

/// Per group of capsules, an upper bound of how far any point of any of its capsules'
/// surfaces has moved, summed over the moves reported so far, m. Each move is rounded up, so
/// each sum stays a bound whatever its rounding.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct Travel(PerGroup);

impl Travel {
    /// The sums so far, m.
    #[inline(always)]
    pub(crate) fn get(self) -> PerGroup {
        self.0
    }

    /// Adds a move of at most `step` (m) of every capsule surface of `group`.
    pub(crate) fn add(&mut self, group: usize, step: f64) {
        let sum = &mut self.0[group];
        if step > 0.0 {
            // rounded up: the sum is a bound (at least one unit in the last place more)
            let t = *sum + step * (1.0 + 1e-12);
            *sum = if t > *sum {
                t
            } else {
                f64::from_bits(sum.to_bits() + 1)
            };
        }
    }
}

/// A bound of how far any point's distance to a capsule changes from `before` to `after`
/// (the same capsule moved), beyond a common `shift` of the points' frame (m; see
/// [`Clearances`]), m: the larger move of the axis' ends less the shift (every axis point
/// moves by a mix of the two) plus the radius' change.
#[inline]
pub(crate) fn surface_move(before: &Capsule, after: &Capsule, shift: DVec3) -> f64 {
    let ends = (after.a - before.a - shift)
        .length()
        .max((after.b - before.b - shift).length());
    ends + (after.radius - before.radius).abs()
}

/// The speed of the fastest capsule end, m/s: no capsule surface of `capsules` moved by their
/// end-point velocities ([`Capsule::advanced`]) moves faster.
pub(crate) fn surface_speed(capsules: &[Capsule]) -> f64 {
    capsules
        .iter()
        .map(|c| c.vel_a.length_squared().max(c.vel_b.length_squared()))
        .fold(0.0, f64::max)
        .sqrt()
}

/// Per point, what the contact passes last found of its distance to the capsules: where the
/// point was and, per group of capsules, a lower bound of its clearance then, as a budget
/// against the group's [`Travel`] (see the module doc). Most of a skirt hangs centimetres away
/// from the legs, so most of its points are tested once in many contact passes.
///
/// Where a point was is kept in a frame that the caller shifts with the cloth (XPBD: with its
/// held points, the waist that the dancer's hips carry): a distance is the same in a shifted
/// frame, so a point's own move is measured from where it was plus the frame's shift since,
/// and the capsules' travel is their moves less the shift ([`surface_move`]). A skirt swaying
/// with the hips then moves little in its frame, and so do the capsules carried with them.
#[derive(Clone, Debug, Default)]
pub(crate) struct Clearances {
    /// The point's position when its clearance was found, less the frame's shift then, m.
    at: Vec<DVec3>,
    /// Per group, the clearance then (less [`CLEARANCE_SLACK`], at least 0) plus the group's
    /// travel then, m; −∞ when nothing is known (a point never tested, or left inside a
    /// capsule).
    budget: Vec<PerGroup>,
    /// What the clearances were found for ([`Clearances::renew`]).
    generation: u64,
}

impl Clearances {
    /// Nothing known of `points` points.
    pub(crate) fn new(points: usize) -> Self {
        Self {
            at: vec![DVec3::ZERO; points],
            budget: vec![[f64::NEG_INFINITY; GROUPS]; points],
            generation: 0,
        }
    }

    /// The number of points.
    pub(crate) fn len(&self) -> usize {
        self.budget.len()
    }

    /// Forgets every point's clearance (other capsules or points may come).
    pub(crate) fn forget(&mut self) {
        self.budget.fill([f64::NEG_INFINITY; GROUPS]);
    }

    /// Forgets every point's clearance unless it was found for `generation` (a count the
    /// caller renews whenever its capsules stop being the same ones).
    pub(crate) fn renew(&mut self, generation: u64) {
        if self.generation != generation {
            self.forget();
            self.generation = generation;
        }
    }

    /// The capsules were regrouped: new group `g` holds capsules of the old groups with a bit
    /// in `sources[g]`. Each point's budget for `g` becomes the least that was left of its
    /// clearances to those old groups after their travel (a lower bound of its clearance now,
    /// from where it was found, to every capsule of `g`), and every group's travel restarts.
    pub(crate) fn regroup(&mut self, travel: &mut Travel, sources: [u8; GROUPS]) {
        let t = travel.get();
        for b in &mut self.budget {
            let left: PerGroup = std::array::from_fn(|h| b[h] - t[h]);
            *b = std::array::from_fn(|g| {
                (0..GROUPS)
                    .filter(|h| sources[g] & (1 << h) != 0)
                    .map(|h| left[h])
                    .fold(f64::INFINITY, f64::min)
            });
        }
        *travel = Travel::default();
    }

    /// Every point, against the capsules' travel `travel` so far and the frame's shift
    /// `shift` (m) so far.
    pub(crate) fn all(&mut self, travel: Travel, shift: DVec3) -> ClearanceRange<'_> {
        ClearanceRange {
            at: &mut self.at,
            budget: &mut self.budget,
            travel: travel.get(),
            shift,
        }
    }

    /// The points in ranges of `chunk`, side by side (as `par_chunks_mut(chunk)` of the
    /// points), against the capsules' travel `travel` so far and the frame's shift `shift`.
    pub(crate) fn par_ranges(
        &mut self,
        chunk: usize,
        travel: Travel,
        shift: DVec3,
    ) -> impl IndexedParallelIterator<Item = ClearanceRange<'_>> {
        let travel = travel.get();
        self.at
            .par_chunks_mut(chunk)
            .zip(self.budget.par_chunks_mut(chunk))
            .map(move |(at, budget)| ClearanceRange {
                at,
                budget,
                travel,
                shift,
            })
    }
}

/// The clearances of one range of points as one contact pass uses them (index 0 is the
/// range's first point).
pub(crate) struct ClearanceRange<'a> {
    at: &'a mut [DVec3],
    budget: &'a mut [PerGroup],
    /// Each group's travel so far, m.
    travel: PerGroup,
    /// The frame's shift so far, m.
    shift: DVec3,
}

impl ClearanceRange<'_> {
    /// Whether point `i` of the range, now at `p`, is surely outside every capsule: it moved
    /// less than what is left of its clearance to every group after the group's travel, or
    /// (nothing left) neither it nor any capsule moved since it was found outside.
    #[inline(always)]
    pub(crate) fn surely_outside(&self, i: usize, p: DVec3) -> bool {
        let (b, t) = (&self.budget[i], &self.travel);
        let left = (0..GROUPS).fold(f64::INFINITY, |l, g| l.min(b[g] - t[g]));
        let d2 = (p - self.shift - self.at[i]).length_squared();
        left >= 0.0 && (d2 == 0.0 || d2 < left * left)
    }

    /// [`ClearanceRange::surely_outside`] of the four points `i..i + 4` of the range, now at
    /// `p[..4]`, one bit each (bit `j` for point `i + j`): the same comparisons of the same
    /// values (the groups' minimum as the fold's `f64::min`, NaN kept out), four points at a
    /// time in AVX2 registers. The one-point test, a branch a point, was about half of
    /// `drape-capsules`' capsule contact (docs/integrators.md, session 11).
    ///
    /// `#[inline(always)]` without `target_feature`, to inline into its AVX2 caller.
    ///
    /// # Safety
    /// The processor runs AVX2.
    #[cfg(target_arch = "x86_64")]
    #[inline(always)]
    pub(crate) unsafe fn surely_outside_four(&self, i: usize, p: &[DVec3]) -> u32 {
        use crate::spring_runs_wide::avx2::{dot, load, split, sub3};
        use std::arch::x86_64::*;
        const _: () = assert!(GROUPS == 4);
        assert!(i + 4 <= self.at.len().min(self.budget.len()) && p.len() >= 4);
        let s = self.shift;
        // SAFETY (every intrinsic and load below): the processor runs AVX2 (the caller's);
        // the four budgets (16 f64), the four `at` and the four `p` (12 f64 each) are inside
        // their slices (asserted).
        unsafe {
            let t = _mm256_loadu_pd(self.travel.as_ptr());
            let b = self.budget.as_ptr().wrapping_add(i).cast::<f64>();
            let r: [__m256d; 4] =
                std::array::from_fn(|j| _mm256_sub_pd(_mm256_loadu_pd(b.wrapping_add(4 * j)), t));
            // transposed: group g's `b - t` of the four points in register g
            let (lo01, hi01) = (
                _mm256_unpacklo_pd(r[0], r[1]),
                _mm256_unpackhi_pd(r[0], r[1]),
            );
            let (lo23, hi23) = (
                _mm256_unpacklo_pd(r[2], r[3]),
                _mm256_unpackhi_pd(r[2], r[3]),
            );
            let groups = [
                _mm256_permute2f128_pd::<0x20>(lo01, lo23),
                _mm256_permute2f128_pd::<0x20>(hi01, hi23),
                _mm256_permute2f128_pd::<0x31>(lo01, lo23),
                _mm256_permute2f128_pd::<0x31>(hi01, hi23),
            ];
            // `vminpd` gives its second operand when either is NaN: `l.min(x)` keeps `l`
            let left = groups
                .into_iter()
                .fold(_mm256_set1_pd(f64::INFINITY), |l, x| _mm256_min_pd(x, l));
            let shift = [
                _mm256_setr_pd(s.x, s.y, s.z, s.x),
                _mm256_setr_pd(s.y, s.z, s.x, s.y),
                _mm256_setr_pd(s.z, s.x, s.y, s.z),
            ];
            let d = split(sub3(
                sub3(load(p.as_ptr()), shift),
                load(self.at.as_ptr().wrapping_add(i)),
            ));
            let d2 = dot(d, d);
            let zero = _mm256_setzero_pd();
            let near = _mm256_or_pd(
                _mm256_cmp_pd::<_CMP_EQ_OQ>(d2, zero),
                _mm256_cmp_pd::<_CMP_LT_OQ>(d2, _mm256_mul_pd(left, left)),
            );
            let sure = _mm256_and_pd(_mm256_cmp_pd::<_CMP_GE_OQ>(left, zero), near);
            _mm256_movemask_pd(sure) as u32
        }
    }

    /// Point `i`, at `p`, was found outside every capsule with clearance at least `lower[g]`
    /// to the capsules of group `g` (m; 0 when only its being outside is known, +∞ for a
    /// point no contact pass tests or a group with no capsule).
    #[inline(always)]
    pub(crate) fn found(&mut self, i: usize, p: DVec3, lower: PerGroup) {
        self.at[i] = p - self.shift;
        let t = &self.travel;
        self.budget[i] = std::array::from_fn(|g| t[g] + (lower[g] - CLEARANCE_SLACK).max(0.0));
    }

    /// Point `i` may be inside a capsule: nothing is known.
    #[inline(always)]
    pub(crate) fn unknown(&mut self, i: usize) {
        self.budget[i] = [f64::NEG_INFINITY; GROUPS];
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::spring_runs::test_noise;

    /// The least distance from `p` to the surfaces of `capsules`, m (negative inside one).
    fn distance(capsules: &[Capsule], p: DVec3) -> f64 {
        capsules
            .iter()
            .map(|c| c.signed_distance(p).0)
            .fold(f64::INFINITY, f64::min)
    }

    /// Capsules that move and grow or shrink, points that drift, jump or stay; each round the
    /// points not reported clear are tested and their clearance to each group (exact, or half
    /// of it) kept. `by_speed`: the capsules move by their end velocities and a group's travel
    /// is its capsules' speed × the time; else they are moved by hand and a group's travel is
    /// the largest [`surface_move`] of its capsules. `grouped`: the eight capsules are in four
    /// groups, regrouped every 40 rounds (each capsule to the next group), and moved by hand
    /// they and the points are also carried by a common shift of the points' frame; else all
    /// are in group 0 and the frame stays.
    fn reported_clear_points_are_outside_every_grown_capsule(by_speed: bool, grouped: bool) {
        let margin = 0.01;
        let mut seed = 3;
        let mut capsules: Vec<Capsule> = (0..8)
            .map(|_| {
                let a = DVec3::new(
                    test_noise(&mut seed),
                    test_noise(&mut seed),
                    test_noise(&mut seed),
                );
                let b = a + DVec3::new(0.3 * test_noise(&mut seed), 0.4, 0.0);
                let mut c = Capsule::new(a, b, 0.1 + 0.05 * test_noise(&mut seed));
                c.vel_a = DVec3::new(test_noise(&mut seed), 0.0, 0.5 * test_noise(&mut seed));
                c.vel_b = DVec3::new(0.0, test_noise(&mut seed), test_noise(&mut seed));
                c
            })
            .collect();
        let mut group_of: Vec<usize> = (0..capsules.len())
            .map(|k| if grouped { k % GROUPS } else { 0 })
            .collect();
        let n = 2000;
        let mut pos: Vec<DVec3> = (0..n)
            .map(|_| {
                DVec3::new(
                    1.5 * test_noise(&mut seed),
                    1.5 * test_noise(&mut seed),
                    1.5 * test_noise(&mut seed),
                )
            })
            .collect();
        let mut clear = Clearances::new(n);
        let mut travel = Travel::default();
        let mut shift = DVec3::ZERO;
        let (mut skipped, mut inside) = (0, 0);
        let dt = 1.0 / 600.0;
        for round in 0..200 {
            if grouped && round % 40 == 39 {
                let mut sources = [0u8; GROUPS];
                for g in &mut group_of {
                    let new = (*g + 1) % GROUPS;
                    sources[new] |= 1 << *g;
                    *g = new;
                }
                clear.regroup(&mut travel, sources);
            }
            let grown: Vec<Capsule> = capsules
                .iter()
                .map(|c| Capsule {
                    radius: c.radius + margin,
                    ..*c
                })
                .collect();
            let mut range = clear.all(travel, shift);
            for (i, &p) in pos.iter().enumerate() {
                if range.surely_outside(i, p) {
                    skipped += 1;
                    let d = distance(&capsules, p);
                    assert!(
                        d >= margin,
                        "round {round}, point {i}: {d} m from a capsule"
                    );
                    continue;
                }
                let mut d = [f64::INFINITY; GROUPS];
                for (c, &g) in grown.iter().zip(&group_of) {
                    d[g] = d[g].min(c.signed_distance(p).0);
                }
                if d.iter().all(|&d| d > 0.0) {
                    // a lower bound, sometimes the exact distance, sometimes less
                    let scale = if i % 2 == 0 { 1.0 } else { 0.5 };
                    range.found(i, p, d.map(|d| d * scale));
                } else {
                    inside += 1;
                    range.unknown(i);
                }
            }
            // the capsules move (and breathe), the points drift; some stay, a few jump
            if by_speed {
                for g in 0..GROUPS {
                    let mine: Vec<Capsule> = (0..capsules.len())
                        .filter(|&k| group_of[k] == g)
                        .map(|k| capsules[k])
                        .collect();
                    travel.add(g, surface_speed(&mine) * dt);
                }
                capsules = capsules.iter().map(|c| c.advanced(dt)).collect();
            } else {
                let carry = if grouped {
                    DVec3::new(test_noise(&mut seed), 0.5, test_noise(&mut seed)) * 6e-3
                } else {
                    DVec3::ZERO
                };
                let mut step = [0.0f64; GROUPS];
                for (c, &g) in capsules.iter_mut().zip(&group_of) {
                    let before = *c;
                    c.a += DVec3::new(test_noise(&mut seed), 0.0, test_noise(&mut seed)) * 2e-3;
                    c.b += DVec3::new(0.0, test_noise(&mut seed), 0.0) * 2e-3;
                    (c.a, c.b) = (c.a + carry, c.b + carry);
                    c.radius += 1e-4 * test_noise(&mut seed);
                    step[g] = step[g].max(surface_move(&before, c, carry));
                }
                for (g, &s) in step.iter().enumerate() {
                    travel.add(g, s);
                }
                shift += carry;
                for p in &mut pos {
                    *p += carry;
                }
            }
            for (i, p) in pos.iter_mut().enumerate() {
                match i % 10 {
                    0 => {}
                    1 => *p = capsules[i % 8].a + DVec3::splat(0.05 * test_noise(&mut seed)),
                    _ => *p += DVec3::splat(test_noise(&mut seed)) * 1e-3,
                }
            }
        }
        let share = skipped as f64 / (200 * n) as f64;
        assert!(share > 0.5, "{:.1} % of the points skipped", share * 100.0);
        assert!(inside > 1000, "{inside} points inside a capsule");
    }

    #[test]
    fn a_point_reported_clear_is_outside_every_capsule_moved_by_hand() {
        reported_clear_points_are_outside_every_grown_capsule(false, false);
    }

    #[test]
    fn a_point_reported_clear_is_outside_every_capsule_moved_by_its_velocities() {
        reported_clear_points_are_outside_every_grown_capsule(true, false);
    }

    #[test]
    fn a_point_reported_clear_is_outside_every_capsule_of_every_group_moved_by_hand() {
        reported_clear_points_are_outside_every_grown_capsule(false, true);
    }

    #[test]
    fn a_point_reported_clear_is_outside_every_capsule_of_every_group_moved_by_its_velocities() {
        reported_clear_points_are_outside_every_grown_capsule(true, true);
    }

    #[test]
    fn a_point_is_charged_only_for_the_travel_of_each_group_against_its_clearance_to_it() {
        // 5 cm from a resting capsule of group 0, 1 m from one of group 1 that moves 1 cm a
        // round: kept clear by the groups, not by one group (all the travel against 5 cm)
        let p = DVec3::ZERO;
        let mut grouped = Clearances::new(1);
        let mut one = Clearances::new(1);
        let mut travel = Travel::default();
        let mut travel_one = Travel::default();
        grouped
            .all(travel, DVec3::ZERO)
            .found(0, p, [0.05, 1.0, f64::INFINITY, f64::INFINITY]);
        one.all(travel_one, DVec3::ZERO)
            .found(0, p, in_group_0(0.05));
        for _ in 0..10 {
            travel.add(1, 0.01);
            travel_one.add(0, 0.01);
        }
        assert!(
            grouped
                .all(travel, DVec3::ZERO)
                .surely_outside(0, p + DVec3::X * 0.04)
        );
        assert!(!one.all(travel_one, DVec3::ZERO).surely_outside(0, p));
        // both capsules in group 0 from now on: the budget is the least left, 5 cm
        grouped.regroup(&mut travel, [0b11, 0, 0, 0]);
        assert_eq!(travel, Travel::default());
        assert!(
            grouped
                .all(travel, DVec3::ZERO)
                .surely_outside(0, p + DVec3::X * 0.049)
        );
        assert!(
            !grouped
                .all(travel, DVec3::ZERO)
                .surely_outside(0, p + DVec3::X * 0.0499995)
        );
        for _ in 0..5 {
            travel.add(0, 0.01);
        }
        assert!(!grouped.all(travel, DVec3::ZERO).surely_outside(0, p));
    }

    #[test]
    fn a_point_found_only_outside_is_clear_until_it_or_a_capsule_moves() {
        let mut clear = Clearances::new(2);
        let mut travel = Travel::default();
        let p = DVec3::new(0.3, 0.0, 0.0);
        assert!(
            !clear.all(travel, DVec3::ZERO).surely_outside(0, p),
            "nothing known"
        );
        clear.all(travel, DVec3::ZERO).found(0, p, [0.0; GROUPS]);
        clear.all(travel, DVec3::ZERO).unknown(1);
        let range = clear.all(travel, DVec3::ZERO);
        assert!(range.surely_outside(0, p));
        assert!(!range.surely_outside(0, p + DVec3::X * 1e-9));
        assert!(!range.surely_outside(1, p));
        // the smallest move of a capsule uses up a budget of nothing
        travel.add(GROUPS - 1, 1e-300);
        assert!(travel.get()[GROUPS - 1] > 0.0);
        assert!(!clear.all(travel, DVec3::ZERO).surely_outside(0, p));
        // a new generation forgets what was found
        clear.all(travel, DVec3::ZERO).found(0, p, [1.0; GROUPS]);
        assert!(clear.all(travel, DVec3::ZERO).surely_outside(0, p));
        clear.renew(0);
        assert!(
            clear.all(travel, DVec3::ZERO).surely_outside(0, p),
            "the same generation"
        );
        clear.renew(1);
        assert!(!clear.all(travel, DVec3::ZERO).surely_outside(0, p));
    }

    #[test]
    fn ranges_side_by_side_keep_each_points_clearance() {
        let n = 10;
        let mut clear = Clearances::new(n);
        let travel = Travel::default();
        let pos: Vec<DVec3> = (0..n).map(|i| DVec3::splat(i as f64)).collect();
        clear
            .par_ranges(3, travel, DVec3::ZERO)
            .enumerate()
            .for_each(|(k, mut r)| {
                for j in 0..3.min(n - 3 * k) {
                    r.found(j, pos[3 * k + j], [0.5, 0.7, 0.5, 0.6]);
                }
            });
        let all = clear.all(travel, DVec3::ZERO);
        assert!((0..n).all(|i| all.surely_outside(i, pos[i] + DVec3::X * 0.4)));
        assert!((0..n).all(|i| !all.surely_outside(i, pos[i] + DVec3::X * 0.6)));
    }

    /// The four-point test gives the one-point test's answer for each point: budgets of
    /// every kind (unknown, infinite, NaN, zero, either sign, small and large), travels with
    /// an infinite or NaN group, points that did not move, moved a hair or far, in a shifted
    /// frame and not.
    #[cfg(target_arch = "x86_64")]
    #[test]
    fn four_points_at_a_time_answer_as_one_at_a_time() {
        if !crate::spring_runs_wide::Width::Avx2.available() {
            return;
        }
        let mut seed = 5;
        let special = [
            f64::NEG_INFINITY,
            f64::INFINITY,
            f64::NAN,
            0.0,
            -0.0,
            1e-3,
            -1e-3,
            0.3,
        ];
        let n = 4096;
        let mut clear = Clearances::new(n);
        let mut pos = vec![DVec3::ZERO; n];
        let pick = |seed: &mut u64, k: usize| {
            let r = test_noise(seed);
            if k.is_multiple_of(3) {
                special[((r + 1.0) * 4.0) as usize % special.len()]
            } else {
                0.05 * (r + 1.0)
            }
        };
        for i in 0..n {
            clear.at[i] = DVec3::new(
                test_noise(&mut seed),
                test_noise(&mut seed),
                test_noise(&mut seed),
            );
            clear.budget[i] = std::array::from_fn(|g| pick(&mut seed, i + g));
        }
        let travels = [
            [0.0; GROUPS],
            [0.01, 0.0, 0.02, 0.0],
            [0.0, f64::INFINITY, 0.0, 0.01],
            [f64::NAN, 0.0, 0.0, 0.0],
        ];
        let (mut sure, mut all) = (0, 0);
        for (t, travel) in travels.into_iter().enumerate() {
            let shift = if t % 2 == 0 {
                DVec3::ZERO
            } else {
                DVec3::new(0.1, -0.2, 0.05)
            };
            for (i, p) in pos.iter_mut().enumerate() {
                let step = match i % 4 {
                    0 => DVec3::ZERO,
                    1 => DVec3::splat(1e-9),
                    _ => DVec3::new(test_noise(&mut seed), 0.0, test_noise(&mut seed)) * 0.04,
                };
                *p = clear.at[i] + shift + step;
            }
            let range = clear.all(Travel(travel), shift);
            for i in (0..n).step_by(4) {
                // SAFETY: the processor runs AVX2 (checked above).
                let four = unsafe { range.surely_outside_four(i, &pos[i..i + 4]) };
                for j in 0..4 {
                    let one = range.surely_outside(i + j, pos[i + j]);
                    assert_eq!(four & (1 << j) != 0, one, "travel {t}, point {}", i + j);
                    sure += usize::from(one);
                    all += 1;
                }
            }
        }
        // both answers are common
        assert!(
            sure > all / 10 && sure < all * 9 / 10,
            "{sure} of {all} sure"
        );
    }
}
