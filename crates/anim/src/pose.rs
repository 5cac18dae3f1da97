//! Poses (local → world transforms) and pose motion (world transforms with time derivatives).

use glam::{Mat4, Vec3};

use crate::skeleton::Skeleton;
use crate::transform::{Transform, TransformRate};

/// A skeleton pose: local transforms (relative to each joint's parent frame) and the scene-space
/// world matrices computed from them by [`Pose::update_world`].
#[derive(Clone, Debug, PartialEq)]
pub struct Pose {
    /// Local transform of each joint (m), indexed like [`Skeleton::joints`].
    pub local: Vec<Transform>,
    /// Scene-space world matrix of each joint (m).
    pub world: Vec<Mat4>,
}

impl Pose {
    /// The rest pose, world matrices already computed.
    pub fn rest(skeleton: &Skeleton) -> Pose {
        let mut p = Pose {
            local: skeleton.rest_locals(),
            world: vec![Mat4::IDENTITY; skeleton.len()],
        };
        p.update_world(skeleton);
        p
    }

    /// Resets the local transforms to the rest pose (does not update `world`).
    pub fn reset_to_rest(&mut self, skeleton: &Skeleton) {
        for (l, j) in self.local.iter_mut().zip(&skeleton.joints) {
            *l = j.rest;
        }
    }

    /// Recomputes `world` from `local` in one parents-first pass, without allocating.
    pub fn update_world(&mut self, skeleton: &Skeleton) {
        for &j in skeleton.order() {
            self.world[j] = skeleton.parent_frame(&self.world, j) * self.local[j].to_mat4();
        }
    }

    /// Skinning matrix of joint `j`: `world[j] * inverse_bind[j]` (bind scene space → posed scene space).
    pub fn skinning_matrix(&self, skeleton: &Skeleton, j: usize) -> Mat4 {
        self.world[j] * skeleton.joints[j].inverse_bind
    }

    /// Writes all skinning matrices into `out` (length = joint count), without allocating.
    pub fn write_skinning_matrices(&self, skeleton: &Skeleton, out: &mut [Mat4]) {
        for (j, o) in out.iter_mut().enumerate().take(self.world.len()) {
            *o = self.world[j] * skeleton.joints[j].inverse_bind;
        }
    }

    /// Scene-space position of joint `j`'s origin (m).
    pub fn joint_position(&self, j: usize) -> Vec3 {
        self.world[j].w_axis.truncate()
    }
}

/// A pose with motion: local transforms and their rates, world matrices and their time
/// derivatives at one instant. The velocity (m/s) of a point `p` fixed in joint `j`'s space is
/// `world_dot[j] * p` (as a point, w = 1; see [`PoseMotion::point_velocity`]); its position is
/// `world[j] * p`. Derivatives are analytic: the chain rule through the hierarchy applied to the
/// clips' analytic key-interpolation derivatives.
#[derive(Clone, Debug, PartialEq)]
pub struct PoseMotion {
    /// Local transform of each joint (m).
    pub local: Vec<Transform>,
    /// Time rate of each local transform.
    pub local_rate: Vec<TransformRate>,
    /// Scene-space world matrix of each joint (m).
    pub world: Vec<Mat4>,
    /// Time derivative of each world matrix (m/s in the translation column, 1/s in the linear part).
    pub world_dot: Vec<Mat4>,
}

impl PoseMotion {
    /// The skeleton at rest and not moving.
    pub fn rest(skeleton: &Skeleton) -> PoseMotion {
        let n = skeleton.len();
        let mut m = PoseMotion {
            local: skeleton.rest_locals(),
            local_rate: vec![TransformRate::ZERO; n],
            world: vec![Mat4::IDENTITY; n],
            world_dot: vec![Mat4::ZERO; n],
        };
        m.update_world(skeleton);
        m
    }

    /// Resets locals to rest and rates to zero (world matrices are not updated).
    pub fn reset_to_rest(&mut self, skeleton: &Skeleton) {
        for (j, joint) in skeleton.joints.iter().enumerate() {
            self.local[j] = joint.rest;
            self.local_rate[j] = TransformRate::ZERO;
        }
    }

    /// Samples `clip` at time `t` (s) on top of the rest pose and updates world matrices and
    /// velocities; no allocation.
    pub fn sample_clip(&mut self, skeleton: &Skeleton, clip: &crate::clip::Clip, t: f32) {
        self.reset_to_rest(skeleton);
        clip.sample_with_rates(t, &mut self.local, &mut self.local_rate);
        self.update_world(skeleton);
    }

    /// Recomputes world matrices and their derivatives from `local` and `local_rate`, one
    /// parents-first pass, no allocation: `W = F L`, `dW/dt = dF/dt L + F dL/dt` with
    /// `F = world[parent] * pre`.
    pub fn update_world(&mut self, skeleton: &Skeleton) {
        for &j in skeleton.order() {
            let l = self.local[j].to_mat4();
            let ld = self.local_rate[j].mat4_derivative(&self.local[j]);
            let pre = skeleton.pre_transform(j);
            match skeleton.joints[j].parent {
                Some(p) => {
                    let f = self.world[p] * pre;
                    let fd = self.world_dot[p] * pre;
                    self.world[j] = f * l;
                    self.world_dot[j] = fd * l + f * ld;
                }
                None => {
                    self.world[j] = pre * l;
                    self.world_dot[j] = pre * ld;
                }
            }
        }
    }

    /// Velocity (m/s) of the point `p` given in joint `j`'s local space.
    pub fn point_velocity(&self, j: usize, p: Vec3) -> Vec3 {
        (self.world_dot[j] * p.extend(1.0)).truncate()
    }

    /// Scene-space position (m) of the point `p` given in joint `j`'s local space.
    pub fn point_position(&self, j: usize, p: Vec3) -> Vec3 {
        self.world[j].transform_point3(p)
    }

    /// Velocity (m/s) of the joint origin.
    pub fn joint_velocity(&self, j: usize) -> Vec3 {
        self.world_dot[j].w_axis.truncate()
    }

    /// Velocity (m/s) of the point at scene-space position `x` in the BIND pose carried rigidly by
    /// joint `j` (a skinned vertex with weight 1 on `j`): `world_dot[j] * inverse_bind[j] * x`.
    pub fn bind_point_velocity(&self, skeleton: &Skeleton, j: usize, x: Vec3) -> Vec3 {
        (self.world_dot[j] * skeleton.joints[j].inverse_bind * x.extend(1.0)).truncate()
    }

    /// Copies local transforms and world matrices into a plain [`Pose`] (no allocation when
    /// `pose` already has the right size).
    pub fn write_pose(&self, pose: &mut Pose) {
        pose.local.clone_from(&self.local);
        pose.world.clone_from(&self.world);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::clip::{Channel, ChannelValues, Clip, Interpolation};
    use crate::skeleton::Joint;
    use glam::Quat;

    /// Two-joint arm under a Z-up → Y-up pre-transform; velocity vs finite difference.
    #[test]
    fn world_velocity_matches_finite_difference() {
        let j0 = Joint {
            name: "a".into(),
            parent: None,
            rest: Transform::IDENTITY,
            inverse_bind: Mat4::IDENTITY,
        };
        let j1 = Joint {
            name: "b".into(),
            parent: Some(0),
            rest: Transform {
                translation: Vec3::new(0.0, 0.0, 1.0),
                ..Transform::IDENTITY
            },
            inverse_bind: Mat4::IDENTITY,
        };
        let pre = vec![
            Mat4::from_rotation_x(-std::f32::consts::FRAC_PI_2),
            Mat4::IDENTITY,
        ];
        let s = Skeleton::with_pre_transforms(vec![j0, j1], pre).unwrap();
        let clip = Clip::new(
            None,
            vec![
                Channel {
                    target: 0,
                    interpolation: Interpolation::Linear,
                    times: vec![0.0, 1.0],
                    values: ChannelValues::Rotation(vec![
                        Quat::IDENTITY,
                        Quat::from_rotation_y(1.0),
                    ]),
                },
                Channel {
                    target: 1,
                    interpolation: Interpolation::Linear,
                    times: vec![0.0, 1.0],
                    values: ChannelValues::Translation(vec![
                        Vec3::new(0.0, 0.0, 1.0),
                        Vec3::new(0.5, 0.0, 1.0),
                    ]),
                },
            ],
        );
        let mut m = PoseMotion::rest(&s);
        let (mut a, mut b) = (PoseMotion::rest(&s), PoseMotion::rest(&s));
        let t = 0.4;
        let h = 1e-3;
        m.sample_clip(&s, &clip, t);
        a.sample_clip(&s, &clip, t + h);
        b.sample_clip(&s, &clip, t - h);
        let p = Vec3::new(0.1, 0.2, 0.3);
        let fd = (a.point_position(1, p) - b.point_position(1, p)) / (2.0 * h);
        assert!(
            fd.abs_diff_eq(m.point_velocity(1, p), 1e-3),
            "{fd:?} vs {:?}",
            m.point_velocity(1, p)
        );
        // Pose and PoseMotion agree.
        let mut pose = Pose::rest(&s);
        clip.sample(t, &mut pose.local);
        pose.update_world(&s);
        for j in 0..2 {
            assert!(pose.world[j].abs_diff_eq(m.world[j], 1e-6));
        }
    }
}
