//! Capsule geometry: the paper's point-versus-capsule test (eq. 11-13).
//!
//! Geometry only; the contact forces that use it live in the dynamics modules.

use glam::DVec3;
use serde::{Deserialize, Serialize};

/// A capsule: the segment `a`–`b` (a bone's axis) swept by a sphere of `radius`.
/// The end points move with the dancer; their velocities give the surface velocity at a contact.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Capsule {
    /// First end of the axis, m.
    pub a: DVec3,
    /// Second end of the axis, m.
    pub b: DVec3,
    /// Radius, m.
    pub radius: f64,
    /// Velocity of `a`, m/s.
    pub vel_a: DVec3,
    /// Velocity of `b`, m/s.
    pub vel_b: DVec3,
}

/// Which part of the capsule a point was tested against.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CapsulePart {
    /// The cylinder between the ends (0 <= s <= 1).
    Cylinder,
    /// The hemisphere around `a` (s < 0).
    HemisphereA,
    /// The hemisphere around `b` (s > 1).
    HemisphereB,
}

/// A point found inside a capsule.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CapsuleContact {
    /// Penetration depth, m (>= 0): radius minus the distance to the axis point.
    pub depth: f64,
    /// Outward unit normal of the surface at the contact.
    pub normal: DVec3,
    /// Velocity of the capsule surface at the contact, m/s (interpolated between `vel_a`, `vel_b`).
    pub surface_velocity: DVec3,
    /// Axis parameter of the foot of the perpendicular (before clamping to [0, 1]).
    pub s: f64,
    /// Which part was hit.
    pub part: CapsulePart,
}

impl Capsule {
    /// A capsule at rest.
    pub fn new(a: DVec3, b: DVec3, radius: f64) -> Self {
        Self {
            a,
            b,
            radius,
            vel_a: DVec3::ZERO,
            vel_b: DVec3::ZERO,
        }
    }

    /// The same capsule moved along its end-point velocities by `dt` seconds.
    pub fn advanced(&self, dt: f64) -> Self {
        Self {
            a: self.a + self.vel_a * dt,
            b: self.b + self.vel_b * dt,
            ..*self
        }
    }

    /// Signed distance from `x` to the capsule surface, m (negative inside), with the outward
    /// normal and axis parameter, following eq. 11-13: the foot of the perpendicular
    /// `y = a + s (b - a)`; for `0 <= s <= 1` the cylinder part, otherwise the hemisphere at the
    /// nearer end. A degenerate capsule (`a == b`) is a sphere about `a`.
    pub fn signed_distance(&self, x: DVec3) -> (f64, DVec3, f64, CapsulePart) {
        let (axis_point, s, part) = self.foot(x);
        let (dist, normal) = self.outward(x - axis_point);
        (dist - self.radius, normal, s, part)
    }

    /// The foot of the perpendicular from `x` (eq. 11-13): the nearest axis point, its axis
    /// parameter `s` (unclamped) and the part of the surface it belongs to.
    #[inline(always)]
    fn foot(&self, x: DVec3) -> (DVec3, f64, CapsulePart) {
        let ab = self.b - self.a;
        let len2 = ab.length_squared();
        let s = if len2 > 0.0 {
            (x - self.a).dot(ab) / len2
        } else {
            0.0
        };
        if len2 > 0.0 && (0.0..=1.0).contains(&s) {
            (self.a + ab * s, s, CapsulePart::Cylinder)
        } else if s > 1.0 {
            (self.b, s, CapsulePart::HemisphereB)
        } else {
            (self.a, s, CapsulePart::HemisphereA)
        }
    }

    /// Length of `d` (from the axis point to the point) and the outward unit normal along it.
    #[inline(always)]
    fn outward(&self, d: DVec3) -> (f64, DVec3) {
        let dist = d.length();
        let normal = if dist > 1e-300 {
            d / dist
        } else if self.a != self.b {
            // On the axis itself: any direction perpendicular to it is outward.
            (self.b - self.a).any_orthonormal_vector()
        } else {
            DVec3::Y
        };
        (dist, normal)
    }

    /// The contact of point `x` with this capsule, if it is strictly inside. A point outside
    /// costs no square root: the squared distance to the axis is compared with `r²` first.
    #[inline]
    pub fn contact(&self, x: DVec3) -> Option<CapsuleContact> {
        let (axis_point, s, part) = self.foot(x);
        let d = x - axis_point;
        if d.length_squared() >= self.radius * self.radius {
            return None;
        }
        let (dist, normal) = self.outward(d);
        let sd = dist - self.radius;
        if sd < 0.0 {
            let t = s.clamp(0.0, 1.0);
            Some(CapsuleContact {
                depth: -sd,
                normal,
                surface_velocity: self.vel_a.lerp(self.vel_b, t),
                s,
                part,
            })
        } else {
            None
        }
    }

    /// [`Capsule::contact`], or when the point is not inside, its distance to the surface, m
    /// (as computed, to within rounding; 0 for a point the squared test puts inside and the
    /// square root on the surface). The contact is the same as [`Capsule::contact`]'s, bit for
    /// bit: the distance costs a square root only for a point outside.
    #[inline]
    pub(crate) fn contact_or_distance(&self, x: DVec3) -> Result<CapsuleContact, f64> {
        let (axis_point, s, part) = self.foot(x);
        let d = x - axis_point;
        let l2 = d.length_squared();
        if l2 >= self.radius * self.radius {
            return Err(l2.sqrt() - self.radius);
        }
        let (dist, normal) = self.outward(d);
        let sd = dist - self.radius;
        if sd < 0.0 {
            let t = s.clamp(0.0, 1.0);
            Ok(CapsuleContact {
                depth: -sd,
                normal,
                surface_velocity: self.vel_a.lerp(self.vel_b, t),
                s,
                part,
            })
        } else {
            Err(0.0)
        }
    }

    /// Axis-aligned bounding box of the capsule grown by `margin` (m): (min, max).
    pub fn aabb(&self, margin: f64) -> (DVec3, DVec3) {
        let r = DVec3::splat(self.radius + margin);
        (self.a.min(self.b) - r, self.a.max(self.b) + r)
    }
}
