//! Keyframed clips: channels of translation / rotation / scale keys on joints, sampled with
//! LINEAR, STEP or CUBICSPLINE interpolation (glTF 2.0 semantics), with analytic time derivatives.

use glam::{Quat, Vec3};
use serde::{Deserialize, Serialize};

use crate::transform::{Transform, TransformRate, angular_velocity, slerp_shortest};

/// How values between keys are computed (glTF `sampler.interpolation`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Interpolation {
    /// Linear for vectors, shortest-path slerp for rotations.
    Linear,
    /// Hold the previous key's value until the next key.
    Step,
    /// Cubic Hermite spline with per-key in/out tangents (values stored as
    /// `[in_tangent, value, out_tangent]` per key); quaternions normalised after evaluation.
    CubicSpline,
}

/// The keyed values of one channel. For [`Interpolation::CubicSpline`] there are three values per
/// key (in-tangent, value, out-tangent); otherwise one.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum ChannelValues {
    /// Translation keys (m; tangents in m/s).
    Translation(Vec<Vec3>),
    /// Rotation keys (quaternions; tangents in 1/s).
    Rotation(Vec<Quat>),
    /// Scale keys (dimensionless; tangents in 1/s).
    Scale(Vec<Vec3>),
}

/// One animated property of one target.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Channel {
    /// The animated joint (index into the skeleton the clip is bound to). In
    /// [`crate::GltfAnimation`] this is a glTF NODE index instead.
    pub target: usize,
    /// Interpolation between keys.
    pub interpolation: Interpolation,
    /// Key times (s), strictly increasing.
    pub times: Vec<f32>,
    /// Key values.
    pub values: ChannelValues,
}

/// A clip: channels on the joints of one skeleton, with their time span.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Clip {
    /// Name (glTF animation name), if any.
    pub name: Option<String>,
    /// The channels.
    pub channels: Vec<Channel>,
    /// First key time over all channels (s).
    pub start_s: f32,
    /// Last key time over all channels (s).
    pub end_s: f32,
}

/// Locates `t` in the key times: returns (i, u, dt) with key i ≤ t < key i+1, u ∈ \[0, 1\] and
/// dt the interval length; clamps before the first and after the last key (dt = 0 there).
fn locate(times: &[f32], t: f32) -> (usize, f32, f32) {
    let n = times.len();
    if n == 1 || t < times[0] {
        return (0, 0.0, 0.0);
    }
    if t > times[n - 1] {
        return (n - 1, 0.0, 0.0);
    }
    if t == times[n - 1] {
        // Exactly on the last key: end of the last interval, so rates are its left limit.
        let dt = times[n - 1] - times[n - 2];
        return if dt > 0.0 {
            (n - 2, 1.0, dt)
        } else {
            (n - 1, 0.0, 0.0)
        };
    }
    // partition_point: first index with times[i] > t.
    let k = times.partition_point(|&x| x <= t);
    let i = k - 1;
    let dt = times[k] - times[i];
    let u = if dt > 0.0 { (t - times[i]) / dt } else { 0.0 };
    (i, u, dt)
}

/// Hermite basis values and derivatives (d/du) at u.
fn hermite(u: f32) -> ([f32; 4], [f32; 4]) {
    let u2 = u * u;
    let u3 = u2 * u;
    (
        [
            2.0 * u3 - 3.0 * u2 + 1.0,
            u3 - 2.0 * u2 + u,
            -2.0 * u3 + 3.0 * u2,
            u3 - u2,
        ],
        [
            6.0 * u2 - 6.0 * u,
            3.0 * u2 - 4.0 * u + 1.0,
            -6.0 * u2 + 6.0 * u,
            3.0 * u2 - 2.0 * u,
        ],
    )
}

/// Samples a vector channel: (value, d value/dt).
fn sample_vec3(interp: Interpolation, times: &[f32], v: &[Vec3], t: f32) -> (Vec3, Vec3) {
    let n = times.len();
    let (i, u, dt) = locate(times, t);
    match interp {
        Interpolation::Step => (if u >= 1.0 { v[i + 1] } else { v[i] }, Vec3::ZERO),
        Interpolation::Linear => {
            if dt == 0.0 {
                (v[i], Vec3::ZERO)
            } else {
                (v[i].lerp(v[i + 1], u), (v[i + 1] - v[i]) / dt)
            }
        }
        Interpolation::CubicSpline => {
            if dt == 0.0 || i + 1 >= n {
                return (v[3 * i + 1], Vec3::ZERO);
            }
            let p0 = v[3 * i + 1];
            let m0 = v[3 * i + 2] * dt;
            let p1 = v[3 * (i + 1) + 1];
            let m1 = v[3 * (i + 1)] * dt;
            let (h, hd) = hermite(u);
            let val = p0 * h[0] + m0 * h[1] + p1 * h[2] + m1 * h[3];
            let der = (p0 * hd[0] + m0 * hd[1] + p1 * hd[2] + m1 * hd[3]) / dt;
            (val, der)
        }
    }
}

/// Samples a rotation channel: (unit quaternion, angular velocity in the parent frame, rad/s).
fn sample_quat(interp: Interpolation, times: &[f32], v: &[Quat], t: f32) -> (Quat, Vec3) {
    let n = times.len();
    let (i, u, dt) = locate(times, t);
    match interp {
        Interpolation::Step => (
            (if u >= 1.0 { v[i + 1] } else { v[i] }).normalize(),
            Vec3::ZERO,
        ),
        Interpolation::Linear => {
            let a = v[i].normalize();
            if dt == 0.0 {
                return (a, Vec3::ZERO);
            }
            let mut b = v[i + 1].normalize();
            if a.dot(b) < 0.0 {
                b = -b;
            }
            let q = slerp_shortest(a, b, u);
            // slerp has constant angular velocity: the relative rotation's axis * angle / dt.
            let rel = (b * a.conjugate()).normalize();
            let (axis, angle) = rel.to_axis_angle();
            let w = if angle.is_finite() && angle.abs() > 1e-9 {
                axis * (angle / dt)
            } else {
                Vec3::ZERO
            };
            (q, w)
        }
        Interpolation::CubicSpline => {
            if dt == 0.0 || i + 1 >= n {
                return (v[3 * i + 1].normalize(), Vec3::ZERO);
            }
            let p0 = v[3 * i + 1];
            let m0 = v[3 * i + 2] * dt;
            let p1 = v[3 * (i + 1) + 1];
            let m1 = v[3 * (i + 1)] * dt;
            let (h, hd) = hermite(u);
            let raw = p0 * h[0] + m0 * h[1] + p1 * h[2] + m1 * h[3];
            let raw_d = (p0 * hd[0] + m0 * hd[1] + p1 * hd[2] + m1 * hd[3]) * (1.0 / dt);
            let len = raw.length();
            if len < 1e-12 {
                return (Quat::IDENTITY, Vec3::ZERO);
            }
            let q = raw * (1.0 / len);
            // d(raw/|raw|)/dt = (raw_d - q (q . raw_d)) / |raw|
            let qd = (raw_d - q * q.dot(raw_d)) * (1.0 / len);
            (q, angular_velocity(q, qd))
        }
    }
}

impl Channel {
    /// Number of keys.
    pub fn key_count(&self) -> usize {
        self.times.len()
    }

    /// The keyed value of key `k` (the middle value for CUBICSPLINE), as a partial transform
    /// written into `t`.
    pub fn key_value_into(&self, k: usize, t: &mut Transform) {
        let idx = if self.interpolation == Interpolation::CubicSpline {
            3 * k + 1
        } else {
            k
        };
        match &self.values {
            ChannelValues::Translation(v) => t.translation = v[idx],
            ChannelValues::Rotation(v) => t.rotation = v[idx].normalize(),
            ChannelValues::Scale(v) => t.scale = v[idx],
        }
    }

    /// Writes this channel's value (and rate, when given) at time `t` (s) into `local` / `rate`.
    pub fn sample_into(&self, t: f32, local: &mut Transform, rate: Option<&mut TransformRate>) {
        if self.times.is_empty() {
            return;
        }
        match &self.values {
            ChannelValues::Translation(v) => {
                let (x, xd) = sample_vec3(self.interpolation, &self.times, v, t);
                local.translation = x;
                if let Some(r) = rate {
                    r.translation = xd;
                }
            }
            ChannelValues::Scale(v) => {
                let (x, xd) = sample_vec3(self.interpolation, &self.times, v, t);
                local.scale = x;
                if let Some(r) = rate {
                    r.scale = xd;
                }
            }
            ChannelValues::Rotation(v) => {
                let (q, w) = sample_quat(self.interpolation, &self.times, v, t);
                local.rotation = q;
                if let Some(r) = rate {
                    r.angular = w;
                }
            }
        }
    }

    /// Checks key counts against the interpolation; returns a description of the problem.
    pub fn validate(&self) -> Result<(), String> {
        let n = self.times.len();
        if n == 0 {
            return Err("channel has no keys".into());
        }
        if self.times.iter().any(|t| !t.is_finite()) || self.times.windows(2).any(|w| w[1] < w[0]) {
            return Err("key times are not finite and non-decreasing".into());
        }
        let per = if self.interpolation == Interpolation::CubicSpline {
            3
        } else {
            1
        };
        let m = match &self.values {
            ChannelValues::Translation(v) | ChannelValues::Scale(v) => {
                if v.iter().any(|x| !x.is_finite()) {
                    return Err("non-finite key value".into());
                }
                v.len()
            }
            ChannelValues::Rotation(v) => {
                if v.iter().any(|x| !x.is_finite()) {
                    return Err("non-finite key value".into());
                }
                v.len()
            }
        };
        if m != per * n {
            return Err(format!("{m} values for {n} keys ({per} per key expected)"));
        }
        Ok(())
    }
}

impl Clip {
    /// A clip from channels; the span is computed from their key times (0..0 when empty).
    pub fn new(name: Option<String>, channels: Vec<Channel>) -> Clip {
        let mut start = f32::INFINITY;
        let mut end = f32::NEG_INFINITY;
        for c in &channels {
            if let (Some(a), Some(b)) = (c.times.first(), c.times.last()) {
                start = start.min(*a);
                end = end.max(*b);
            }
        }
        if !start.is_finite() {
            start = 0.0;
            end = 0.0;
        }
        Clip {
            name,
            channels,
            start_s: start,
            end_s: end,
        }
    }

    /// `end_s - start_s` (s).
    pub fn duration(&self) -> f32 {
        self.end_s - self.start_s
    }

    /// Writes the animated properties at clip time `t` (s, same time base as the keys) into
    /// `local`; properties without a channel keep their current value.
    pub fn sample(&self, t: f32, local: &mut [Transform]) {
        for c in &self.channels {
            if let Some(l) = local.get_mut(c.target) {
                c.sample_into(t, l, None);
            }
        }
    }

    /// Like [`Clip::sample`], also writing the rates of the animated properties into `rates`
    /// (un-animated properties get rate zero: call with zeroed `rates`).
    pub fn sample_with_rates(&self, t: f32, local: &mut [Transform], rates: &mut [TransformRate]) {
        for c in &self.channels {
            if c.target < local.len() && c.target < rates.len() {
                c.sample_into(t, &mut local[c.target], Some(&mut rates[c.target]));
            }
        }
    }

    /// The joints this clip animates (sorted, unique).
    pub fn targets(&self) -> Vec<usize> {
        let mut v: Vec<usize> = self.channels.iter().map(|c| c.target).collect();
        v.sort_unstable();
        v.dedup();
        v
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn chan(interp: Interpolation, times: Vec<f32>, values: ChannelValues) -> Channel {
        let c = Channel {
            target: 0,
            interpolation: interp,
            times,
            values,
        };
        c.validate().unwrap();
        c
    }

    #[test]
    fn linear_is_linear_between_keys() {
        let c = chan(
            Interpolation::Linear,
            vec![1.0, 3.0],
            ChannelValues::Translation(vec![Vec3::new(0.0, 0.0, 0.0), Vec3::new(2.0, -4.0, 1.0)]),
        );
        let mut r = TransformRate::ZERO;
        for k in 0..=10 {
            let t = 1.0 + 0.2 * k as f32;
            let mut l = Transform::IDENTITY;
            c.sample_into(t, &mut l, Some(&mut r));
            let u = (t - 1.0) / 2.0;
            assert!(
                l.translation
                    .abs_diff_eq(Vec3::new(2.0, -4.0, 1.0) * u, 1e-6)
            );
            if k < 10 {
                assert!(r.translation.abs_diff_eq(Vec3::new(1.0, -2.0, 0.5), 1e-6));
            }
        }
        // Clamped outside the range.
        let mut l = Transform::IDENTITY;
        c.sample_into(0.0, &mut l, None);
        assert_eq!(l.translation, Vec3::ZERO);
        c.sample_into(9.0, &mut l, None);
        assert_eq!(l.translation, Vec3::new(2.0, -4.0, 1.0));
    }

    #[test]
    fn linear_rotation_is_shortest_path_slerp() {
        let a = Quat::from_rotation_z(0.2);
        let b = -Quat::from_rotation_z(1.0); // same rotation, opposite hemisphere
        let c = chan(
            Interpolation::Linear,
            vec![0.0, 2.0],
            ChannelValues::Rotation(vec![a, b]),
        );
        let mut l = Transform::IDENTITY;
        let mut r = TransformRate::ZERO;
        c.sample_into(1.0, &mut l, Some(&mut r));
        let want = Quat::from_rotation_z(0.6);
        assert!(l.rotation.dot(want).abs() > 1.0 - 1e-6, "{:?}", l.rotation);
        assert!((l.rotation.length() - 1.0).abs() < 1e-6);
        assert!(
            r.angular.abs_diff_eq(Vec3::new(0.0, 0.0, 0.4), 1e-5),
            "{:?}",
            r.angular
        );
    }

    #[test]
    fn step_holds_previous_key() {
        let c = chan(
            Interpolation::Step,
            vec![0.0, 1.0, 2.0],
            ChannelValues::Scale(vec![Vec3::splat(1.0), Vec3::splat(2.0), Vec3::splat(3.0)]),
        );
        let mut l = Transform::IDENTITY;
        for (t, want) in [
            (0.0, 1.0),
            (0.5, 1.0),
            (0.999, 1.0),
            (1.0, 2.0),
            (1.7, 2.0),
            (2.0, 3.0),
            (5.0, 3.0),
        ] {
            c.sample_into(t, &mut l, None);
            assert_eq!(l.scale, Vec3::splat(want), "t = {t}");
        }
    }

    #[test]
    fn cubic_spline_matches_gltf_hermite_at_midpoints() {
        // glTF spec: p(t) = (2t³-3t²+1) v_k + td (t³-2t²+t) b_k + (-2t³+3t²) v_k+1 + td (t³-t²) a_k+1
        let times = vec![0.0, 0.5, 2.0];
        let v = [
            Vec3::new(0.0, 1.0, 2.0),
            Vec3::new(1.0, -1.0, 0.5),
            Vec3::new(3.0, 0.0, -1.0),
        ];
        let a = [
            Vec3::new(0.3, 0.0, 1.0),
            Vec3::new(-2.0, 1.0, 0.0),
            Vec3::new(1.0, 1.0, 1.0),
        ];
        let b = [
            Vec3::new(1.0, 2.0, -1.0),
            Vec3::new(0.5, -0.5, 4.0),
            Vec3::new(0.0, 0.0, 0.0),
        ];
        let mut vals = Vec::new();
        for k in 0..3 {
            vals.extend([a[k], v[k], b[k]]);
        }
        let c = chan(
            Interpolation::CubicSpline,
            times.clone(),
            ChannelValues::Translation(vals),
        );
        for k in 0..2 {
            let td = times[k + 1] - times[k];
            let s = 0.5f32;
            let want = v[k] * (2.0 * s.powi(3) - 3.0 * s * s + 1.0)
                + b[k] * td * (s.powi(3) - 2.0 * s * s + s)
                + v[k + 1] * (-2.0 * s.powi(3) + 3.0 * s * s)
                + a[k + 1] * td * (s.powi(3) - s * s);
            let mut l = Transform::IDENTITY;
            c.sample_into(times[k] + 0.5 * td, &mut l, None);
            assert!(
                l.translation.abs_diff_eq(want, 1e-5),
                "{:?} vs {want:?}",
                l.translation
            );
            // Keys are hit exactly.
            c.sample_into(times[k], &mut l, None);
            assert!(l.translation.abs_diff_eq(v[k], 1e-6));
        }
        // Derivative matches a central difference.
        let mut r = TransformRate::ZERO;
        let mut l = Transform::IDENTITY;
        c.sample_into(1.1, &mut l, Some(&mut r));
        let (mut lp, mut lm) = (Transform::IDENTITY, Transform::IDENTITY);
        c.sample_into(1.1 + 1e-3, &mut lp, None);
        c.sample_into(1.1 - 1e-3, &mut lm, None);
        let fd = (lp.translation - lm.translation) / 2e-3;
        assert!(
            fd.abs_diff_eq(r.translation, 2e-3),
            "{fd:?} vs {:?}",
            r.translation
        );
    }

    #[test]
    fn cubic_spline_rotation_is_normalised_hermite() {
        let q0 = Quat::from_rotation_x(0.1);
        let q1 = Quat::from_rotation_x(0.9);
        let tan0 = Quat::from_xyzw(0.2, 0.0, 0.0, -0.01);
        let tan1 = Quat::from_xyzw(0.1, 0.05, 0.0, 0.0);
        let vals = vec![
            Quat::from_xyzw(0.0, 0.0, 0.0, 0.0),
            q0,
            tan0,
            tan1,
            q1,
            Quat::from_xyzw(0.0, 0.0, 0.0, 0.0),
        ];
        let c = chan(
            Interpolation::CubicSpline,
            vec![0.0, 1.5],
            ChannelValues::Rotation(vals),
        );
        let td = 1.5f32;
        let s = 0.5f32;
        let raw = q0 * (2.0 * s.powi(3) - 3.0 * s * s + 1.0)
            + tan0 * (td * (s.powi(3) - 2.0 * s * s + s))
            + q1 * (-2.0 * s.powi(3) + 3.0 * s * s)
            + tan1 * (td * (s.powi(3) - s * s));
        let want = raw.normalize();
        let mut l = Transform::IDENTITY;
        let mut r = TransformRate::ZERO;
        c.sample_into(0.75, &mut l, Some(&mut r));
        assert!(l.rotation.abs_diff_eq(want, 1e-6));
        // angular velocity vs finite difference of the rotation
        let (mut a, mut b) = (Transform::IDENTITY, Transform::IDENTITY);
        let h = 1e-3;
        c.sample_into(0.75 + h, &mut a, None);
        c.sample_into(0.75 - h, &mut b, None);
        let rel = a.rotation * b.rotation.conjugate();
        let fd = rel.to_scaled_axis() / (2.0 * h);
        assert!(fd.abs_diff_eq(r.angular, 5e-3), "{fd:?} vs {:?}", r.angular);
    }

    #[test]
    fn validate_rejects_bad_counts() {
        let c = Channel {
            target: 0,
            interpolation: Interpolation::CubicSpline,
            times: vec![0.0, 1.0],
            values: ChannelValues::Translation(vec![Vec3::ZERO; 2]),
        };
        assert!(c.validate().is_err());
        let c = Channel {
            target: 0,
            interpolation: Interpolation::Linear,
            times: vec![1.0, 0.0],
            values: ChannelValues::Translation(vec![Vec3::ZERO; 2]),
        };
        assert!(c.validate().is_err());
    }
}
