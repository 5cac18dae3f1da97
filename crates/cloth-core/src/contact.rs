//! Penalty contact between cloth points and capsules (eq. 14) with optional Coulomb friction.
//!
//! For a point inside a capsule grown by the contact margin, with depth `d`, outward normal `n`
//! and relative velocity `v_rel = v - v_surface` (the capsule surface velocity at the contact,
//! interpolated between its end velocities), the normal force is
//! `f_n = k d + b max(-v_rel·n, 0)` along `n`: `ḋ = -v_rel·n` is the rate at which the depth grows,
//! and the damping acts only while the point moves inward, so the contact never pulls a point
//! back in as it leaves (the `drape-capsules` benchmark's rule).
//!
//! Friction (when `μ > 0`) opposes the tangential relative velocity `v_t`, with magnitude
//! `min(μ f_n, m |v_t| / Δt)`: Coulomb's cap, regularised near `v_t = 0` so that it can at most
//! stop the tangential sliding within one step instead of reversing it (no chatter, no
//! stiffness that would break the explicit integrators).
//!
//! Broad phase: per evaluation, the capsules' boxes are binned along the axis where their union
//! is longest; a point outside the union costs one box test, a point inside is tested against
//! the boxes of its bin's capsules only, and the exact eq. 11-13 test follows a box hit. (On
//! `drape-capsules` this took contact from 36 % of an FB Euler step to a few per cent: every
//! point against every capsule's box was 13 box tests a point.)

use crate::capsule::Capsule;
use crate::capsule_clearance::{
    ClearanceRange, Clearances, GROUPS, Travel, in_group_0, surface_speed,
};
use crate::cloth::PointState;
use crate::settings::ContactSettings;
use crate::spring_runs_wide::Width;
use glam::DVec3;

/// Axis-aligned bounding box of points: (min, max). Empty input gives an inverted box.
pub(crate) fn points_aabb(pos: &[DVec3]) -> (DVec3, DVec3) {
    let mut lo = DVec3::splat(f64::INFINITY);
    let mut hi = DVec3::splat(f64::NEG_INFINITY);
    for p in pos {
        lo = lo.min(*p);
        hi = hi.max(*p);
    }
    (lo, hi)
}

fn in_box(p: DVec3, b: (DVec3, DVec3)) -> bool {
    p.cmpge(b.0).all() && p.cmple(b.1).all()
}

/// Capsules a force evaluation tests at once (a set of up to this many shares one bin mask).
const GROUP: usize = 64;

/// Bins of the coarse grid along the capsules' longest axis.
const BINS: usize = 64;

/// Up to [`GROUP`] capsules of one force evaluation, moved and grown by the margin, with their
/// boxes and a coarse grid of those boxes along the axis where their union is longest: each bin
/// has a bit per capsule whose box (widened by one bin each side, so that rounding never drops
/// one) reaches it. A point outside the union box meets no capsule; inside, it is tested only
/// against the capsules of its bin.
#[derive(Clone, Debug)]
struct CapsuleBins {
    capsules: [Capsule; GROUP],
    boxes: [(DVec3, DVec3); GROUP],
    /// The union of the boxes.
    union: (DVec3, DVec3),
    axis: usize,
    /// Bins per metre along `axis`.
    scale: f64,
    bins: [u64; BINS],
    /// How much the union was grown past the boxes (a hair, for rounding), m.
    pad: f64,
    /// A lower bound of the distance from a point in a bin to the box of any capsule not in
    /// the bin's set (each box is set in the bins it reaches and one more each side), m.
    beyond_bin: f64,
}

impl CapsuleBins {
    /// `capsules` (at most [`GROUP`]) moved by `tau` (s) and grown by `margin` (m).
    fn new(capsules: &[Capsule], tau: f64, margin: f64) -> Self {
        let rest = Capsule::new(DVec3::ZERO, DVec3::ZERO, 0.0);
        let mut bins = CapsuleBins {
            capsules: [rest; GROUP],
            boxes: [(DVec3::ZERO, DVec3::ZERO); GROUP],
            union: (DVec3::ZERO, DVec3::ZERO),
            axis: 0,
            scale: 0.0,
            bins: [0; BINS],
            pad: 0.0,
            beyond_bin: f64::INFINITY,
        };
        bins.fill(capsules, tau, margin);
        bins
    }

    /// These bins made again for `capsules` as [`CapsuleBins::new`], in place (the 10 kB of
    /// a new set written and moved every step were 6.6 % of a `drape-capsules` step's
    /// instructions): the entries past `capsules.len()` are left as they were and never read.
    fn fill(&mut self, capsules: &[Capsule], tau: f64, margin: f64) {
        debug_assert!(capsules.len() <= GROUP);
        let bins = self;
        bins.union = (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY));
        bins.scale = 0.0;
        bins.bins = [0; BINS];
        bins.beyond_bin = f64::INFINITY;
        for (k, cap) in capsules.iter().enumerate() {
            let mut c = if tau != 0.0 { cap.advanced(tau) } else { *cap };
            c.radius += margin;
            let b = c.aabb(0.0);
            bins.capsules[k] = c;
            bins.boxes[k] = b;
            bins.union = (bins.union.0.min(b.0), bins.union.1.max(b.1));
        }
        // grown by a hair, so that a point that rounding puts just outside a box (but that the
        // exact test finds inside the capsule) is still a candidate for `max_depth`
        let pad = 1e-9 * (1.0 + bins.union.0.abs().max(bins.union.1.abs()).max_element());
        bins.union = (
            bins.union.0 - DVec3::splat(pad),
            bins.union.1 + DVec3::splat(pad),
        );
        bins.pad = pad;
        let extent = bins.union.1 - bins.union.0;
        bins.axis = if extent.x >= extent.y && extent.x >= extent.z {
            0
        } else if extent.y >= extent.z {
            1
        } else {
            2
        };
        let length = extent[bins.axis];
        bins.scale = if length > 0.0 && length.is_finite() {
            BINS as f64 / length
        } else {
            0.0
        };
        // a box outside a point's bin set starts at least two bins from the point's bin, so
        // more than one bin's width away along the axis (less the rounding of `bin`, relative
        // to the 64 bins: far below 1e-12); with no scale every box is in every bin
        if bins.scale > 0.0 {
            bins.beyond_bin = (1.0 - 1e-12) / bins.scale;
        }
        for k in 0..capsules.len() {
            let (lo, hi) = bins.boxes[k];
            let first = bins.bin(lo[bins.axis]).saturating_sub(1);
            let last = (bins.bin(hi[bins.axis]) + 1).min(BINS - 1);
            for bin in &mut bins.bins[first..=last] {
                *bin |= 1 << k;
            }
        }
    }

    /// The bin of coordinate `x` along the axis (clamped to the grid).
    #[inline(always)]
    fn bin(&self, x: f64) -> usize {
        (((x - self.union.0[self.axis]) * self.scale) as usize).min(BINS - 1)
    }

    /// The capsules whose boxes may hold `x`, one bit each.
    #[inline(always)]
    fn candidates(&self, x: DVec3) -> u64 {
        if in_box(x, self.union) {
            self.bins[self.bin(x[self.axis])]
        } else {
            0
        }
    }

    /// [`add_contact_forces`]' work on free point `i` of `inputs` (its forces added to `out`, the
    /// same operations in the same order), and a lower bound of the point's distance to every
    /// capsule, m, to within the rounding of the bounds (0 when it touches one): outside the
    /// union its distance to the union; inside, the least of the bin's bound
    /// ([`CapsuleBins::beyond_bin`]), its distance to each of the bin's boxes it is outside of
    /// and to each of their capsules.
    #[inline(always)]
    fn point_and_clearance(&self, inputs: &ContactInputs, i: usize, out: &mut DVec3) -> f64 {
        let x = inputs.pos[i];
        if !in_box(x, self.union) {
            return box_distance(x, self.union);
        }
        let mut mask = self.bins[self.bin(x[self.axis])];
        let mut clear = self.beyond_bin;
        while mask != 0 {
            let k = mask.trailing_zeros() as usize;
            mask &= mask - 1;
            if !in_box(x, self.boxes[k]) {
                clear = clear.min(box_distance(x, self.boxes[k]));
                continue;
            }
            match self.capsules[k].contact_or_distance(x) {
                Ok(hit) => {
                    *out += contact_force(inputs, &hit, i);
                    clear = 0.0;
                }
                Err(distance) => clear = clear.min(distance),
            }
        }
        clear
    }
}

/// The distance from `p` to the box `b` (0 inside), m.
#[inline(always)]
fn box_distance(p: DVec3, b: (DVec3, DVec3)) -> f64 {
    (b.0 - p).max(p - b.1).max(DVec3::ZERO).length()
}

/// The inputs of one capsule contact force evaluation: the contact constants, the capsules and
/// when, and the points.
#[derive(Clone, Copy, Debug)]
pub(crate) struct ContactInputs<'a> {
    /// Penalty constants, friction and margin.
    pub(crate) contact: &'a ContactSettings,
    /// The step, s (only the friction's regularisation uses it).
    pub(crate) dt: f64,
    /// The capsules at the frame start, each moved by its end-point velocities over `tau`.
    pub(crate) capsules: &'a [Capsule],
    /// Time since the frame start, s.
    pub(crate) tau: f64,
    /// The points' positions, m.
    pub(crate) pos: &'a [DVec3],
    /// Their velocities, m/s.
    pub(crate) vel: &'a [DVec3],
    /// Their masses, kg.
    pub(crate) mass: &'a [f64],
    /// Their states (only free points get a force).
    pub(crate) state: &'a [PointState],
}

/// The capsule contact of a force-based step on one thread, remembering between the steps of
/// one [`crate::Solver::advance`] how far each point was from every capsule at its last test
/// and where it was then ([`Clearances`]): a point is tested again only once its own travel
/// since plus the fastest capsule end's could have brought it to a capsule. A point that is
/// skipped is outside every capsule's box or capsule, so it would have got no force: the
/// forces are bit for bit those of [`add_contact_forces`]. On `drape-capsules` most points are
/// many steps of their travel from every capsule (docs/integrators.md, session 8).
#[derive(Clone, Debug)]
pub(crate) struct ContactClearance {
    /// Per point, its clearance at its last test; +∞ for a point that is not free (never
    /// tested while the clearances hold).
    clear: Clearances,
    /// A bound of how far any capsule surface moved since the clearances were forgotten, m
    /// (every capsule in group 0).
    travel: Travel,
    /// The `tau` of the last evaluation, s.
    tau: f64,
    /// The capsules' bins of the last evaluation, made again in place by the next.
    bins: Box<CapsuleBins>,
    /// The vector unit of the points' remembered-clearance test (AVX2: four at a time).
    width: Width,
    /// Points tested by the last evaluation.
    #[cfg(test)]
    tested: usize,
}

impl ContactClearance {
    /// Clearances for `points` points, to be found by the first evaluation.
    pub(crate) fn new(points: usize) -> Self {
        Self::with_width(points, Width::detect())
    }

    /// [`ContactClearance::new`] testing the clearances on the vector unit `width` (which the
    /// processor runs: [`Width::detect`]).
    fn with_width(points: usize, width: Width) -> Self {
        Self {
            clear: Clearances::new(points),
            travel: Travel::default(),
            tau: 0.0,
            bins: Box::new(CapsuleBins::new(&[], 0.0, 0.0)),
            width,
            #[cfg(test)]
            tested: 0,
        }
    }

    /// The next evaluation tests every point (another advance: other capsules, states or
    /// contact settings may come).
    pub(crate) fn forget(&mut self) {
        self.clear.forget();
    }

    /// [`add_contact_forces`] (the same forces bit for bit, without the deepest penetration),
    /// testing only the points that may have come within reach of a capsule since their last
    /// test, unless [`ContactClearance::forget`] was called since the last evaluation. Between
    /// two evaluations the capsules must be the same (moved by `tau`), and the contact
    /// settings and the points' states too; the points may move anywhere.
    pub(crate) fn add_forces(&mut self, inputs: &ContactInputs, out: &mut [DVec3]) {
        let (capsules, tau, pos) = (inputs.capsules, inputs.tau, inputs.pos);
        if capsules.len() > GROUP || self.clear.len() != pos.len() {
            // more capsules than one bin mask holds: every point, every step
            self.clear.forget();
            add_contact_forces(inputs, out);
            return;
        }
        if capsules.is_empty() {
            return;
        }
        self.bins.fill(capsules, tau, inputs.contact.margin);
        // a capsule's surface moves no faster than its faster end
        // one group: every capsule's travel counts against every point
        self.travel
            .add(0, surface_speed(capsules) * (tau - self.tau).abs());
        self.tau = tau;
        // the points' frame is never shifted
        let mut sweep = Sweep {
            bins: &self.bins,
            inputs,
            clear: self.clear.all(self.travel, DVec3::ZERO),
            out,
        };
        let tested = match self.width {
            #[cfg(target_arch = "x86_64")]
            // SAFETY: `width` came from `Width::detect`: the processor runs AVX2 (AVX-512F
            // includes it).
            Width::Avx2 | Width::Avx512 => unsafe { sweep.all_avx2() },
            _ => sweep.range(0..pos.len()),
        };
        #[cfg(test)]
        {
            self.tested = tested;
        }
        #[cfg(not(test))]
        let _ = tested;
    }
}

/// One evaluation of [`ContactClearance::add_forces`] over its points.
struct Sweep<'a, 'b> {
    bins: &'a CapsuleBins,
    inputs: &'a ContactInputs<'b>,
    clear: ClearanceRange<'a>,
    out: &'a mut [DVec3],
}

impl Sweep<'_, '_> {
    /// The points of `range` not surely outside every capsule, tested; returns how many were.
    #[inline(always)]
    fn range(&mut self, range: std::ops::Range<usize>) -> usize {
        let pos = self.inputs.pos;
        range
            .filter(|&i| !self.clear.surely_outside(i, pos[i]) && self.test(i))
            .count()
    }

    /// [`Sweep::range`] of every point, four at a time ([`ClearanceRange::surely_outside_four`]):
    /// the same points tested in the same order.
    ///
    /// # Safety
    /// The processor runs AVX2.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn all_avx2(&mut self) -> usize {
        let pos = self.inputs.pos;
        let full = pos.len() / 4 * 4;
        let mut tested = 0;
        for i in (0..full).step_by(4) {
            // SAFETY: the processor runs AVX2 (the caller's).
            let sure = unsafe { self.clear.surely_outside_four(i, &pos[i..i + 4]) };
            if sure == 0b1111 {
                continue;
            }
            for j in 0..4 {
                if sure & (1 << j) == 0 && self.test(i + j) {
                    tested += 1;
                }
            }
        }
        tested + self.range(full..pos.len())
    }

    /// Point `i`, which may have reached a capsule: its forces (a free point) and its
    /// clearance found; whether it was tested (a free point).
    #[inline(always)]
    fn test(&mut self, i: usize) -> bool {
        let x = self.inputs.pos[i];
        if self.inputs.state[i] != PointState::Free {
            self.clear.found(i, x, [f64::INFINITY; GROUPS]);
            return false;
        }
        let c = self
            .bins
            .point_and_clearance(self.inputs, i, &mut self.out[i]);
        if c > 0.0 {
            // the bounds' rounding: the boxes, the union and the distances, each within a
            // few units in the last place of the coordinates, which the union's pad exceeds
            let hair = 4.0 * self.bins.pad;
            self.clear.found(i, x, in_group_0(c - hair));
        } else {
            // touching a capsule, or a NaN point: tested every step
            self.clear.unknown(i);
        }
        true
    }
}

/// Adds the contact forces (N) of `inputs.capsules`, each moved by its end-point velocities
/// over `inputs.tau`, on the free points into `out`; returns the deepest penetration found, m
/// (depth below the capsule surface grown by the margin; 0 when nothing touches).
///
/// A point meets only the capsules of its bin ([`CapsuleBins`]), each in the order of
/// `capsules`, so a point's forces are summed in the same order as by testing every capsule.
pub(crate) fn add_contact_forces(inputs: &ContactInputs, out: &mut [DVec3]) -> f64 {
    let (capsules, pos, state) = (inputs.capsules, inputs.pos, inputs.state);
    let mut deepest = 0.0f64;
    if pos.is_empty() {
        return deepest;
    }
    for group in capsules.chunks(GROUP) {
        let bins = CapsuleBins::new(group, inputs.tau, inputs.contact.margin);
        for i in 0..pos.len() {
            let x = pos[i];
            let mut mask = bins.candidates(x);
            if mask == 0 || state[i] != PointState::Free {
                continue;
            }
            while mask != 0 {
                let k = mask.trailing_zeros() as usize;
                mask &= mask - 1;
                if !in_box(x, bins.boxes[k]) {
                    continue;
                }
                let Some(hit) = bins.capsules[k].contact(x) else {
                    continue;
                };
                deepest = deepest.max(hit.depth);
                out[i] += contact_force(inputs, &hit, i);
            }
        }
    }
    deepest
}

/// The deepest penetration of any of `pos` into `capsules` moved by `tau` (s) and grown by
/// `margin` (m), m (0 when none is inside): every point a capsule's exact test finds inside,
/// found through the bins of [`add_contact_forces`].
pub(crate) fn max_depth(capsules: &[Capsule], tau: f64, margin: f64, pos: &[DVec3]) -> f64 {
    let mut deepest = 0.0f64;
    for group in capsules.chunks(GROUP) {
        let bins = CapsuleBins::new(group, tau, margin);
        for &x in pos {
            let mut mask = bins.candidates(x);
            while mask != 0 {
                let k = mask.trailing_zeros() as usize;
                mask &= mask - 1;
                if let Some(hit) = bins.capsules[k].contact(x) {
                    deepest = deepest.max(hit.depth);
                }
            }
        }
    }
    deepest
}

/// The force of one contact `hit` on point `i` of `inputs`, N: penalty, inward damping and the
/// regularised friction of the module doc.
#[inline(always)]
fn contact_force(inputs: &ContactInputs, hit: &crate::capsule::CapsuleContact, i: usize) -> DVec3 {
    let (contact, dt, vel, mass) = (inputs.contact, inputs.dt, inputs.vel[i], inputs.mass[i]);
    let n = hit.normal;
    let v_rel = vel - hit.surface_velocity;
    let vn = v_rel.dot(n);
    let fn_mag = contact.stiffness * hit.depth + contact.damping * (-vn).max(0.0);
    let mut f = n * fn_mag;
    if contact.friction > 0.0 {
        let vt = v_rel - n * vn;
        let vt_len = vt.length();
        if vt_len > 0.0 {
            let cap_force = contact.friction * fn_mag;
            let stop_force = mass * vt_len / dt;
            f -= vt * (cap_force.min(stop_force) / vt_len);
        }
    }
    f
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Penalty stiffness 100 N/m with the given damping (N s/m), friction and margin (m).
    fn penalty(damping: f64, friction: f64, margin: f64) -> ContactSettings {
        ContactSettings {
            stiffness: 100.0,
            damping,
            friction,
            margin,
        }
    }

    /// The force on one point at `x` (velocity `v`, mass `m`) in `state` and the deepest
    /// penetration from `cap` moved by `tau` (s), with a step of 0.01 s.
    fn force_on(
        contact: &ContactSettings,
        (cap, tau): (Capsule, f64),
        (x, v, m): (DVec3, DVec3, f64),
        state: PointState,
    ) -> (DVec3, f64) {
        let mut out = [DVec3::ZERO];
        let inputs = ContactInputs {
            contact,
            dt: 0.01,
            capsules: &[cap],
            tau,
            pos: &[x],
            vel: &[v],
            mass: &[m],
            state: &[state],
        };
        let d = add_contact_forces(&inputs, &mut out);
        (out[0], d)
    }

    /// [`force_on`] a free point.
    fn one(
        contact: &ContactSettings,
        cap: Capsule,
        tau: f64,
        x: DVec3,
        v: DVec3,
        m: f64,
    ) -> (DVec3, f64) {
        force_on(contact, (cap, tau), (x, v, m), PointState::Free)
    }

    #[test]
    fn penalty_pushes_out_and_damps_only_inward_motion() {
        let cap = Capsule::new(DVec3::ZERO, DVec3::Y, 0.5);
        let c = penalty(2.0, 0.0, 0.0);
        let x = DVec3::new(0.4, 0.5, 0.0);
        let (f, d) = one(&c, cap, 0.0, x, DVec3::ZERO, 1.0);
        assert!((d - 0.1).abs() < 1e-12);
        assert!((f - DVec3::new(10.0, 0.0, 0.0)).length() < 1e-9);
        // moving inward at 1 m/s: + b * 1
        let (f, _) = one(&c, cap, 0.0, x, DVec3::new(-1.0, 0.0, 0.0), 1.0);
        assert!((f.x - 12.0).abs() < 1e-9);
        // moving outward: no damping pull
        let (f, _) = one(&c, cap, 0.0, x, DVec3::new(1.0, 0.0, 0.0), 1.0);
        assert!((f.x - 10.0).abs() < 1e-9);
        // outside: nothing
        let (f, d) = one(&c, cap, 0.0, DVec3::new(0.6, 0.5, 0.0), DVec3::ZERO, 1.0);
        assert_eq!((f, d), (DVec3::ZERO, 0.0));
    }

    #[test]
    fn margin_grows_the_capsule_and_moving_capsule_is_moved() {
        let mut cap = Capsule::new(DVec3::ZERO, DVec3::Y, 0.5);
        let c = penalty(0.0, 0.0, 0.2);
        let (f, d) = one(&c, cap, 0.0, DVec3::new(0.6, 0.5, 0.0), DVec3::ZERO, 1.0);
        assert!((d - 0.1).abs() < 1e-12 && f.x > 0.0);
        // a capsule moving +x at 1 m/s reaches a point at x = 1.0 after 0.6 s (surface at 0.5 + 0.6)
        cap.vel_a = DVec3::X;
        cap.vel_b = DVec3::X;
        let x = DVec3::new(1.0, 0.5, 0.0);
        let (_, d) = one(&penalty(0.0, 0.0, 0.0), cap, 0.6, x, DVec3::ZERO, 1.0);
        assert!((d - 0.1).abs() < 1e-12);
        // relative normal velocity -1 m/s (the surface comes at the point): damping applies
        let (f, _) = one(&penalty(3.0, 0.0, 0.0), cap, 0.6, x, DVec3::ZERO, 1.0);
        assert!((f.x - 13.0).abs() < 1e-9);
    }

    #[test]
    fn friction_opposes_sliding_and_is_capped() {
        let cap = Capsule::new(DVec3::ZERO, DVec3::Y, 0.5);
        let c = penalty(0.0, 0.5, 0.0);
        let x = DVec3::new(0.4, 0.5, 0.0);
        // fast sliding along +y: Coulomb cap μ f_n = 0.5 * 10 = 5
        let (f, _) = one(&c, cap, 0.0, x, DVec3::new(0.0, 100.0, 0.0), 1.0);
        assert!((f - DVec3::new(10.0, -5.0, 0.0)).length() < 1e-9);
        // slow sliding: the force only stops it within the step, m |v_t| / dt = 1 * 0.01 / 0.01
        let (f, _) = one(&c, cap, 0.0, x, DVec3::new(0.0, 0.01, 0.0), 1.0);
        assert!((f - DVec3::new(10.0, -1.0, 0.0)).length() < 1e-9);
    }

    #[test]
    fn non_free_points_get_no_contact_force() {
        let cap = Capsule::new(DVec3::ZERO, DVec3::Y, 0.5);
        let c = ContactSettings::default();
        let x = DVec3::new(0.1, 0.5, 0.0);
        let (f, d) = force_on(&c, (cap, 0.0), (x, DVec3::ZERO, 1.0), PointState::Pinned);
        assert_eq!(f, DVec3::ZERO);
        assert_eq!(d, 0.0, "a held point is not tested");
    }
    #[test]
    fn remembered_clearances_give_the_same_forces_bit_for_bit_and_skip_far_points() {
        use crate::spring_runs::test_noise;
        let (_, settings, mut capsules) = crate::scenes::drape_capsules(64, 24);
        let contact = ContactSettings {
            friction: 0.4,
            margin: 0.01,
            ..settings.contact
        };
        let mut seed = 11;
        // the capsules sway, each at its own speed
        for c in &mut capsules {
            c.vel_a = DVec3::new(test_noise(&mut seed), 0.2 * test_noise(&mut seed), 0.0);
            c.vel_b = DVec3::new(test_noise(&mut seed), 0.0, 0.5 * test_noise(&mut seed));
        }
        // points about and inside the capsules' region (x 0..6.3, y 2.1..3.4, z 0.2..0.5)
        let n = 3000;
        let mut pos: Vec<DVec3> = (0..n)
            .map(|_| {
                DVec3::new(
                    3.2 + 3.4 * test_noise(&mut seed),
                    2.75 + 0.9 * test_noise(&mut seed),
                    0.35 + 0.6 * test_noise(&mut seed),
                )
            })
            .collect();
        let vel: Vec<DVec3> = (0..n)
            .map(|_| DVec3::new(test_noise(&mut seed), test_noise(&mut seed), 0.0))
            .collect();
        let mass = vec![0.1; n];
        let mut state = vec![PointState::Free; n];
        for i in (0..n).step_by(97) {
            state[i] = PointState::Pinned;
        }
        let dt = 1.0 / 1920.0;
        let mut remembered = ContactClearance::new(n);
        // the one-point clearance test, against the processor's (AVX2: four points at a time)
        let mut one_by_one = ContactClearance::with_width(n, Width::Baseline);
        let (mut tested, mut touched) = (0, 0);
        for step in 0..300 {
            let tau = step as f64 * dt;
            let start: Vec<DVec3> = (0..n).map(|i| DVec3::splat(i as f64 * 0.01)).collect();
            let inputs = ContactInputs {
                contact: &contact,
                dt,
                capsules: &capsules,
                tau,
                pos: &pos,
                vel: &vel,
                mass: &mass,
                state: &state,
            };
            let mut expect = start.clone();
            add_contact_forces(&inputs, &mut expect);
            let mut out = start.clone();
            if step == 150 {
                // forgotten: every point again
                remembered.forget();
            }
            if step == 150 {
                one_by_one.forget();
            }
            remembered.add_forces(&inputs, &mut out);
            assert_eq!(out, expect, "step {step}");
            let mut out_one = start.clone();
            one_by_one.add_forces(&inputs, &mut out_one);
            assert_eq!(out_one, expect, "step {step}, one point at a time");
            assert_eq!(one_by_one.tested, remembered.tested, "step {step}");
            touched += (0..n).filter(|&i| out[i] != start[i]).count();
            if step == 150 {
                assert_eq!(remembered.tested, n - n.div_ceil(97));
            } else if step > 0 {
                tested += remembered.tested;
            }
            // every free point drifts, a few fast (up to 2 cm a step), and one jumps
            for i in 0..n {
                if state[i] != PointState::Free {
                    continue;
                }
                let fast = if i % 50 == 0 { 2e-2 } else { 5e-4 };
                pos[i] += DVec3::new(test_noise(&mut seed), test_noise(&mut seed), 0.0) * fast;
            }
            pos[1 + step % 7] = capsules[step % 13].a + DVec3::new(0.01, 0.3, 0.0);
        }
        assert!(touched > 300, "points in contact: {touched}");
        let share = tested as f64 / (298 * n) as f64;
        assert!(
            share < 0.3,
            "tested {:.1} % of the points a step",
            share * 100.0
        );
    }
}
