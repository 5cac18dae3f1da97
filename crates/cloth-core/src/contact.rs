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
use crate::cloth::PointState;
use crate::settings::ContactSettings;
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
struct CapsuleBins {
    capsules: [Capsule; GROUP],
    boxes: [(DVec3, DVec3); GROUP],
    /// The union of the boxes.
    union: (DVec3, DVec3),
    axis: usize,
    /// Bins per metre along `axis`.
    scale: f64,
    bins: [u64; BINS],
}

impl CapsuleBins {
    /// `capsules` (at most [`GROUP`]) moved by `tau` (s) and grown by `margin` (m).
    fn new(capsules: &[Capsule], tau: f64, margin: f64) -> Self {
        debug_assert!(capsules.len() <= GROUP);
        let rest = Capsule::new(DVec3::ZERO, DVec3::ZERO, 0.0);
        let mut bins = CapsuleBins {
            capsules: [rest; GROUP],
            boxes: [(DVec3::ZERO, DVec3::ZERO); GROUP],
            union: (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY)),
            axis: 0,
            scale: 0.0,
            bins: [0; BINS],
        };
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
        for k in 0..capsules.len() {
            let (lo, hi) = bins.boxes[k];
            let first = bins.bin(lo[bins.axis]).saturating_sub(1);
            let last = (bins.bin(hi[bins.axis]) + 1).min(BINS - 1);
            for bin in &mut bins.bins[first..=last] {
                *bin |= 1 << k;
            }
        }
        bins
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
}

/// Adds the contact forces (N) of `capsules`, each moved by its end-point velocities over
/// `tau` seconds, on the free points into `out`; returns the deepest penetration found, m
/// (depth below the capsule surface grown by the margin; 0 when nothing touches).
///
/// `dt` (s) is the substep, used only by the friction regularisation.
///
/// A point meets only the capsules of its bin ([`CapsuleBins`]), each in the order of
/// `capsules`, so a point's forces are summed in the same order as by testing every capsule.
#[allow(clippy::too_many_arguments)]
pub(crate) fn add_contact_forces(
    contact: &ContactSettings,
    dt: f64,
    capsules: &[Capsule],
    tau: f64,
    pos: &[DVec3],
    vel: &[DVec3],
    mass: &[f64],
    state: &[PointState],
    out: &mut [DVec3],
) -> f64 {
    let mut deepest = 0.0f64;
    if pos.is_empty() {
        return deepest;
    }
    for group in capsules.chunks(GROUP) {
        let bins = CapsuleBins::new(group, tau, contact.margin);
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
                out[i] += contact_force(contact, dt, &hit, vel[i], mass[i]);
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

/// The force of one contact `hit` on a point of velocity `vel` (m/s) and `mass` (kg), N:
/// penalty, inward damping and the regularised friction of the module doc.
#[inline(always)]
fn contact_force(
    contact: &ContactSettings,
    dt: f64,
    hit: &crate::capsule::CapsuleContact,
    vel: DVec3,
    mass: f64,
) -> DVec3 {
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

    fn one(contact: &ContactSettings, cap: Capsule, x: DVec3, v: DVec3, m: f64) -> (DVec3, f64) {
        let mut out = [DVec3::ZERO];
        let d = add_contact_forces(
            contact,
            0.01,
            &[cap],
            0.0,
            &[x],
            &[v],
            &[m],
            &[PointState::Free],
            &mut out,
        );
        (out[0], d)
    }

    #[test]
    fn penalty_pushes_out_and_damps_only_inward_motion() {
        let cap = Capsule::new(DVec3::ZERO, DVec3::Y, 0.5);
        let c = ContactSettings {
            stiffness: 100.0,
            damping: 2.0,
            friction: 0.0,
            margin: 0.0,
        };
        let x = DVec3::new(0.4, 0.5, 0.0);
        let (f, d) = one(&c, cap, x, DVec3::ZERO, 1.0);
        assert!((d - 0.1).abs() < 1e-12);
        assert!((f - DVec3::new(10.0, 0.0, 0.0)).length() < 1e-9);
        // moving inward at 1 m/s: + b * 1
        let (f, _) = one(&c, cap, x, DVec3::new(-1.0, 0.0, 0.0), 1.0);
        assert!((f.x - 12.0).abs() < 1e-9);
        // moving outward: no damping pull
        let (f, _) = one(&c, cap, x, DVec3::new(1.0, 0.0, 0.0), 1.0);
        assert!((f.x - 10.0).abs() < 1e-9);
        // outside: nothing
        let (f, d) = one(&c, cap, DVec3::new(0.6, 0.5, 0.0), DVec3::ZERO, 1.0);
        assert_eq!((f, d), (DVec3::ZERO, 0.0));
    }

    #[test]
    fn margin_grows_the_capsule_and_moving_capsule_is_moved() {
        let mut cap = Capsule::new(DVec3::ZERO, DVec3::Y, 0.5);
        let c = ContactSettings {
            stiffness: 100.0,
            damping: 0.0,
            friction: 0.0,
            margin: 0.2,
        };
        let (f, d) = one(&c, cap, DVec3::new(0.6, 0.5, 0.0), DVec3::ZERO, 1.0);
        assert!((d - 0.1).abs() < 1e-12 && f.x > 0.0);
        // a capsule moving +x at 1 m/s reaches a point at x = 1.0 after 0.6 s (surface at 0.5 + 0.6)
        cap.vel_a = DVec3::X;
        cap.vel_b = DVec3::X;
        let c0 = ContactSettings { margin: 0.0, ..c };
        let mut out = [DVec3::ZERO];
        let d = add_contact_forces(
            &c0,
            0.01,
            &[cap],
            0.6,
            &[DVec3::new(1.0, 0.5, 0.0)],
            &[DVec3::ZERO],
            &[1.0],
            &[PointState::Free],
            &mut out,
        );
        assert!((d - 0.1).abs() < 1e-12);
        // relative normal velocity -1 m/s (the surface comes at the point): damping applies
        let cd = ContactSettings { damping: 3.0, ..c0 };
        let mut out = [DVec3::ZERO];
        add_contact_forces(
            &cd,
            0.01,
            &[cap],
            0.6,
            &[DVec3::new(1.0, 0.5, 0.0)],
            &[DVec3::ZERO],
            &[1.0],
            &[PointState::Free],
            &mut out,
        );
        assert!((out[0].x - 13.0).abs() < 1e-9);
    }

    #[test]
    fn friction_opposes_sliding_and_is_capped() {
        let cap = Capsule::new(DVec3::ZERO, DVec3::Y, 0.5);
        let c = ContactSettings {
            stiffness: 100.0,
            damping: 0.0,
            friction: 0.5,
            margin: 0.0,
        };
        let x = DVec3::new(0.4, 0.5, 0.0);
        // fast sliding along +y: Coulomb cap μ f_n = 0.5 * 10 = 5
        let (f, _) = one(&c, cap, x, DVec3::new(0.0, 100.0, 0.0), 1.0);
        assert!((f - DVec3::new(10.0, -5.0, 0.0)).length() < 1e-9);
        // slow sliding: the force only stops it within the step, m |v_t| / dt = 1 * 0.01 / 0.01
        let (f, _) = one(&c, cap, x, DVec3::new(0.0, 0.01, 0.0), 1.0);
        assert!((f - DVec3::new(10.0, -1.0, 0.0)).length() < 1e-9);
    }

    #[test]
    fn non_free_points_get_no_contact_force() {
        let cap = Capsule::new(DVec3::ZERO, DVec3::Y, 0.5);
        let c = ContactSettings::default();
        let mut out = [DVec3::ZERO];
        add_contact_forces(
            &c,
            0.01,
            &[cap],
            0.0,
            &[DVec3::new(0.1, 0.5, 0.0)],
            &[DVec3::ZERO],
            &[1.0],
            &[PointState::Pinned],
            &mut out,
        );
        assert_eq!(out[0], DVec3::ZERO);
    }
}
