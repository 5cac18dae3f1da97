//! Rigid-plus-scale transforms (translation, rotation, scale) and their time rates.

use glam::{Mat3, Mat4, Quat, Vec3};
use serde::{Deserialize, Serialize};

/// A local transform: `T * R * S` applied to a point (scale first, then rotation, then translation),
/// as in glTF's node TRS.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Transform {
    /// Translation (m).
    pub translation: Vec3,
    /// Rotation (unit quaternion).
    pub rotation: Quat,
    /// Scale factors along the local axes (dimensionless).
    pub scale: Vec3,
}

impl Default for Transform {
    fn default() -> Self {
        Self::IDENTITY
    }
}

impl Transform {
    /// The identity transform.
    pub const IDENTITY: Transform = Transform {
        translation: Vec3::ZERO,
        rotation: Quat::IDENTITY,
        scale: Vec3::ONE,
    };

    /// A transform from its parts.
    pub fn new(translation: Vec3, rotation: Quat, scale: Vec3) -> Self {
        Self {
            translation,
            rotation,
            scale,
        }
    }

    /// The 4x4 matrix `T * R * S`.
    pub fn to_mat4(&self) -> Mat4 {
        Mat4::from_scale_rotation_translation(self.scale, self.rotation, self.translation)
    }

    /// Decomposes an affine matrix without shear into translation, rotation and scale.
    pub fn from_mat4(m: Mat4) -> Self {
        let (scale, rotation, translation) = m.to_scale_rotation_translation();
        Self {
            translation,
            rotation: rotation.normalize(),
            scale,
        }
    }

    /// Blend towards `other` by weight `w` in \[0, 1\]: translation and scale linearly, rotation by
    /// shortest-path spherical interpolation.
    pub fn blend(&self, other: &Transform, w: f32) -> Transform {
        Transform {
            translation: self.translation.lerp(other.translation, w),
            rotation: slerp_shortest(self.rotation, other.rotation, w),
            scale: self.scale.lerp(other.scale, w),
        }
    }
}

/// Shortest-path spherical interpolation of unit quaternions, result normalised.
pub fn slerp_shortest(a: Quat, b: Quat, u: f32) -> Quat {
    let b = if a.dot(b) < 0.0 { -b } else { b };
    a.slerp(b, u).normalize()
}

/// The time derivative of a [`Transform`].
#[derive(Clone, Copy, Debug, PartialEq, Default, Serialize, Deserialize)]
pub struct TransformRate {
    /// d(translation)/dt (m/s), in the parent frame.
    pub translation: Vec3,
    /// Angular velocity ω (rad/s) expressed in the parent frame: d(R)/dt = \[ω\]x R.
    pub angular: Vec3,
    /// d(scale)/dt (1/s).
    pub scale: Vec3,
}

impl TransformRate {
    /// No motion.
    pub const ZERO: TransformRate = TransformRate {
        translation: Vec3::ZERO,
        angular: Vec3::ZERO,
        scale: Vec3::ZERO,
    };

    /// The time derivative of `t.to_mat4()` when `t` changes at this rate:
    /// linear part `[ω]x R S + R diag(dS/dt)`, translation column dT/dt, bottom row zero.
    pub fn mat4_derivative(&self, t: &Transform) -> Mat4 {
        let r = Mat3::from_quat(t.rotation);
        let s = Mat3::from_diagonal(t.scale);
        let lin = skew(self.angular) * r * s + r * Mat3::from_diagonal(self.scale);
        Mat4::from_cols(
            lin.x_axis.extend(0.0),
            lin.y_axis.extend(0.0),
            lin.z_axis.extend(0.0),
            self.translation.extend(0.0),
        )
    }

    /// Weighted blend of two rates (linear in each part).
    pub fn blend(&self, other: &TransformRate, w: f32) -> TransformRate {
        TransformRate {
            translation: self.translation.lerp(other.translation, w),
            angular: self.angular.lerp(other.angular, w),
            scale: self.scale.lerp(other.scale, w),
        }
    }
}

/// The cross-product matrix `[v]x` (so `[v]x * p = v x p`).
pub fn skew(v: Vec3) -> Mat3 {
    Mat3::from_cols(
        Vec3::new(0.0, v.z, -v.y),
        Vec3::new(-v.z, 0.0, v.x),
        Vec3::new(v.y, -v.x, 0.0),
    )
}

/// Angular velocity (rad/s, same frame as `q`) of a unit-quaternion path with value `q` and
/// derivative `q_dot`: ω = vector part of `2 q_dot q*`.
pub fn angular_velocity(q: Quat, q_dot: Quat) -> Vec3 {
    let w = q_dot * q.conjugate();
    Vec3::new(w.x, w.y, w.z) * 2.0
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn identity_and_roundtrip() {
        assert_eq!(Transform::IDENTITY.to_mat4(), Mat4::IDENTITY);
        let t = Transform::new(
            Vec3::new(1.0, 2.0, 3.0),
            Quat::from_rotation_y(0.7),
            Vec3::new(2.0, 2.0, 2.0),
        );
        let back = Transform::from_mat4(t.to_mat4());
        assert!(back.translation.abs_diff_eq(t.translation, 1e-5));
        assert!(back.rotation.abs_diff_eq(t.rotation, 1e-5));
        assert!(back.scale.abs_diff_eq(t.scale, 1e-5));
    }

    #[test]
    fn mat4_derivative_matches_difference() {
        let t0 = Transform::new(
            Vec3::new(0.1, 0.2, 0.3),
            Quat::from_euler(glam::EulerRot::XYZ, 0.3, -0.2, 0.5),
            Vec3::new(1.0, 1.5, 0.8),
        );
        let rate = TransformRate {
            translation: Vec3::new(0.5, -1.0, 0.2),
            angular: Vec3::new(0.3, 1.2, -0.7),
            scale: Vec3::new(0.1, 0.0, -0.2),
        };
        let h = 1e-3;
        let step = |s: f32| Transform {
            translation: t0.translation + rate.translation * s,
            rotation: (Quat::from_scaled_axis(rate.angular * s) * t0.rotation).normalize(),
            scale: t0.scale + rate.scale * s,
        };
        let fd = (step(h).to_mat4() - step(-h).to_mat4()) * (0.5 / h);
        let an = rate.mat4_derivative(&t0);
        assert!(fd.abs_diff_eq(an, 1e-3), "{fd:?} vs {an:?}");
    }

    #[test]
    fn skew_is_cross() {
        let a = Vec3::new(1.0, -2.0, 0.5);
        let b = Vec3::new(0.3, 0.4, -2.0);
        assert!((skew(a) * b).abs_diff_eq(a.cross(b), 1e-6));
    }
}
