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
//! Broad phase: per evaluation, the cloth's bounding box is tested against each capsule's box;
//! only when they overlap are the points tested one by one (a cheap box test before the exact
//! eq. 11-13 test), so capsules far from the cloth cost almost nothing.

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

fn boxes_overlap(a: (DVec3, DVec3), b: (DVec3, DVec3)) -> bool {
    a.0.cmple(b.1).all() && b.0.cmple(a.1).all()
}

fn in_box(p: DVec3, b: (DVec3, DVec3)) -> bool {
    p.cmpge(b.0).all() && p.cmple(b.1).all()
}

/// Adds the contact forces (N) of `capsules`, each moved by its end-point velocities over
/// `tau` seconds, on the free points into `out`; returns the deepest penetration found, m
/// (depth below the capsule surface grown by the margin; 0 when nothing touches).
///
/// `dt` (s) is the substep, used only by the friction regularisation.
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
    if capsules.is_empty() || pos.is_empty() {
        return 0.0;
    }
    let cloth_box = points_aabb(pos);
    let mut deepest = 0.0f64;
    for cap in capsules {
        let mut c = if tau != 0.0 { cap.advanced(tau) } else { *cap };
        c.radius += contact.margin;
        let cap_box = c.aabb(0.0);
        if !boxes_overlap(cloth_box, cap_box) {
            continue;
        }
        for i in 0..pos.len() {
            let x = pos[i];
            if !in_box(x, cap_box) || state[i] != PointState::Free {
                continue;
            }
            let Some(hit) = c.contact(x) else { continue };
            deepest = deepest.max(hit.depth);
            let n = hit.normal;
            let v_rel = vel[i] - hit.surface_velocity;
            let vn = v_rel.dot(n);
            let fn_mag = contact.stiffness * hit.depth + contact.damping * (-vn).max(0.0);
            let mut f = n * fn_mag;
            if contact.friction > 0.0 {
                let vt = v_rel - n * vn;
                let vt_len = vt.length();
                if vt_len > 0.0 {
                    let cap_force = contact.friction * fn_mag;
                    let stop_force = mass[i] * vt_len / dt;
                    f -= vt * (cap_force.min(stop_force) / vt_len);
                }
            }
            out[i] += f;
        }
    }
    deepest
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
