//! Which cloth points are surely outside every capsule without testing them again: per point,
//! where it was when a contact pass last found it outside and a lower bound of its distance
//! then to every capsule (each grown by the contact margin), against a bound of how far any
//! capsule surface has moved since (the capsules' travel, [`Travel`]). A point that has moved
//! less than what is left of its clearance after that travel is still outside every capsule,
//! so a contact pass may leave it out: projecting it (XPBD) or testing it for a force (the
//! penalty contact) would do nothing, and the results are bit for bit those of testing it.
//!
//! Book-keeping and geometry only; the contact passes that find the clearances and use them
//! live in `contact` (the force-based integrators' penalty contact) and `integrators::xpbd`
//! (XPBD's projection).

use crate::capsule::Capsule;
use glam::DVec3;
use rayon::prelude::*;

/// Taken off every clearance kept, m (1 µm): far above the rounding of the distances and of
/// the travel sum (a few units in the last place of coordinates of metres), far below any
/// clearance that saves a test.
const CLEARANCE_SLACK: f64 = 1e-6;

/// An upper bound of how far any point of any capsule's surface has moved, summed over the
/// moves reported so far, m. Never decreases; each move is rounded up, so the sum stays a
/// bound whatever its rounding.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct Travel(f64);

impl Travel {
    /// The sum so far, m.
    #[inline(always)]
    pub(crate) fn get(self) -> f64 {
        self.0
    }

    /// Adds a move of at most `step` (m) of every capsule surface.
    pub(crate) fn add(&mut self, step: f64) {
        if step > 0.0 {
            // rounded up: the sum is a bound (at least one unit in the last place more)
            let t = self.0 + step * (1.0 + 1e-12);
            self.0 = if t > self.0 {
                t
            } else {
                f64::from_bits(self.0.to_bits() + 1)
            };
        }
    }
}

/// A bound of how far any point's distance to a capsule changes from `before` to `after`
/// (the same capsule moved), m: the larger move of the axis' ends (every axis point moves by a
/// mix of the two) plus the radius' change.
#[inline]
pub(crate) fn surface_move(before: &Capsule, after: &Capsule) -> f64 {
    let ends = (after.a - before.a)
        .length()
        .max((after.b - before.b).length());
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
/// point was and a lower bound of its clearance then, as a budget against the capsules'
/// [`Travel`] (see the module doc). Most of a skirt hangs centimetres away from the legs, so
/// most of its points are tested once in many contact passes.
#[derive(Clone, Debug, Default)]
pub(crate) struct Clearances {
    /// The point's position when its clearance was found, m.
    at: Vec<DVec3>,
    /// The clearance then (less [`CLEARANCE_SLACK`], at least 0) plus the capsules' travel
    /// then, m; −∞ when nothing is known (a point never tested, or left inside a capsule).
    budget: Vec<f64>,
    /// What the clearances were found for ([`Clearances::renew`]).
    generation: u64,
}

impl Clearances {
    /// Nothing known of `points` points.
    pub(crate) fn new(points: usize) -> Self {
        Self {
            at: vec![DVec3::ZERO; points],
            budget: vec![f64::NEG_INFINITY; points],
            generation: 0,
        }
    }

    /// The number of points.
    pub(crate) fn len(&self) -> usize {
        self.budget.len()
    }

    /// Forgets every point's clearance (other capsules or points may come).
    pub(crate) fn forget(&mut self) {
        self.budget.fill(f64::NEG_INFINITY);
    }

    /// Forgets every point's clearance unless it was found for `generation` (a count the
    /// caller renews whenever its capsules stop being the same ones).
    pub(crate) fn renew(&mut self, generation: u64) {
        if self.generation != generation {
            self.forget();
            self.generation = generation;
        }
    }

    /// Every point, against the capsules' travel `travel` so far.
    pub(crate) fn all(&mut self, travel: Travel) -> ClearanceRange<'_> {
        ClearanceRange {
            at: &mut self.at,
            budget: &mut self.budget,
            travel: travel.get(),
        }
    }

    /// The points in ranges of `chunk`, side by side (as `par_chunks_mut(chunk)` of the
    /// points), against the capsules' travel `travel` so far.
    pub(crate) fn par_ranges(
        &mut self,
        chunk: usize,
        travel: Travel,
    ) -> impl IndexedParallelIterator<Item = ClearanceRange<'_>> {
        let travel = travel.get();
        self.at
            .par_chunks_mut(chunk)
            .zip(self.budget.par_chunks_mut(chunk))
            .map(move |(at, budget)| ClearanceRange { at, budget, travel })
    }
}

/// The clearances of one range of points as one contact pass uses them (index 0 is the
/// range's first point).
pub(crate) struct ClearanceRange<'a> {
    at: &'a mut [DVec3],
    budget: &'a mut [f64],
    /// The capsules' travel so far, m.
    travel: f64,
}

impl ClearanceRange<'_> {
    /// Whether point `i` of the range, now at `p`, is surely outside every capsule: it moved
    /// less than what is left of its clearance after the capsules' travel, or (nothing left)
    /// neither it nor any capsule moved since it was found outside.
    #[inline(always)]
    pub(crate) fn surely_outside(&self, i: usize, p: DVec3) -> bool {
        let left = self.budget[i] - self.travel;
        let d2 = (p - self.at[i]).length_squared();
        left >= 0.0 && (d2 == 0.0 || d2 < left * left)
    }

    /// Point `i`, at `p`, was found outside every capsule with clearance at least `lower`
    /// (m; 0 when only its being outside is known, +∞ for a point no contact pass tests).
    #[inline(always)]
    pub(crate) fn found(&mut self, i: usize, p: DVec3, lower: f64) {
        self.at[i] = p;
        self.budget[i] = self.travel + (lower - CLEARANCE_SLACK).max(0.0);
    }

    /// Point `i` may be inside a capsule: nothing is known.
    #[inline(always)]
    pub(crate) fn unknown(&mut self, i: usize) {
        self.budget[i] = f64::NEG_INFINITY;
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
    /// points not reported clear are tested and their clearance (exact, or half of it) kept.
    /// `by_speed`: the capsules move by their end velocities and the travel is their speed ×
    /// the time; else they are moved by hand and the travel is each one's [`surface_move`].
    fn reported_clear_points_are_outside_every_grown_capsule(by_speed: bool) {
        let margin = 0.01;
        let mut seed = 3;
        let mut capsules: Vec<Capsule> = (0..6)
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
        let (mut skipped, mut inside) = (0, 0);
        let dt = 1.0 / 600.0;
        for round in 0..200 {
            let grown: Vec<Capsule> = capsules
                .iter()
                .map(|c| Capsule {
                    radius: c.radius + margin,
                    ..*c
                })
                .collect();
            let mut range = clear.all(travel);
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
                let d = distance(&grown, p);
                if d > 0.0 {
                    // a lower bound, sometimes the exact distance, sometimes less
                    range.found(i, p, if i % 2 == 0 { d } else { 0.5 * d });
                } else {
                    inside += 1;
                    range.unknown(i);
                }
            }
            // the capsules move (and breathe), the points drift; some stay, a few jump
            if by_speed {
                let moved: Vec<Capsule> = capsules.iter().map(|c| c.advanced(dt)).collect();
                travel.add(surface_speed(&capsules) * dt);
                capsules = moved;
            } else {
                let mut step = 0.0f64;
                for c in &mut capsules {
                    let before = *c;
                    c.a += DVec3::new(test_noise(&mut seed), 0.0, test_noise(&mut seed)) * 2e-3;
                    c.b += DVec3::new(0.0, test_noise(&mut seed), 0.0) * 2e-3;
                    c.radius += 1e-4 * test_noise(&mut seed);
                    step = step.max(surface_move(&before, c));
                }
                travel.add(step);
            }
            for (i, p) in pos.iter_mut().enumerate() {
                match i % 10 {
                    0 => {}
                    1 => *p = capsules[i % 6].a + DVec3::splat(0.05 * test_noise(&mut seed)),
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
        reported_clear_points_are_outside_every_grown_capsule(false);
    }

    #[test]
    fn a_point_reported_clear_is_outside_every_capsule_moved_by_its_velocities() {
        reported_clear_points_are_outside_every_grown_capsule(true);
    }

    #[test]
    fn a_point_found_only_outside_is_clear_until_it_or_a_capsule_moves() {
        let mut clear = Clearances::new(2);
        let mut travel = Travel::default();
        let p = DVec3::new(0.3, 0.0, 0.0);
        assert!(!clear.all(travel).surely_outside(0, p), "nothing known");
        clear.all(travel).found(0, p, 0.0);
        clear.all(travel).unknown(1);
        let range = clear.all(travel);
        assert!(range.surely_outside(0, p));
        assert!(!range.surely_outside(0, p + DVec3::X * 1e-9));
        assert!(!range.surely_outside(1, p));
        // the smallest move of a capsule uses up a budget of nothing
        travel.add(1e-300);
        assert!(travel.get() > 0.0);
        assert!(!clear.all(travel).surely_outside(0, p));
        // a new generation forgets what was found
        clear.all(travel).found(0, p, 1.0);
        assert!(clear.all(travel).surely_outside(0, p));
        clear.renew(0);
        assert!(
            clear.all(travel).surely_outside(0, p),
            "the same generation"
        );
        clear.renew(1);
        assert!(!clear.all(travel).surely_outside(0, p));
    }

    #[test]
    fn ranges_side_by_side_keep_each_points_clearance() {
        let n = 10;
        let mut clear = Clearances::new(n);
        let travel = Travel::default();
        let pos: Vec<DVec3> = (0..n).map(|i| DVec3::splat(i as f64)).collect();
        clear
            .par_ranges(3, travel)
            .enumerate()
            .for_each(|(k, mut r)| {
                for j in 0..3.min(n - 3 * k) {
                    r.found(j, pos[3 * k + j], 0.5);
                }
            });
        let all = clear.all(travel);
        assert!((0..n).all(|i| all.surely_outside(i, pos[i] + DVec3::X * 0.4)));
        assert!((0..n).all(|i| !all.surely_outside(i, pos[i] + DVec3::X * 0.6)));
    }
}
