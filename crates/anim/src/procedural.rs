//! Procedural hula steps on any humanoid skeleton: a [`HulaRig`] retargets a step's body-frame
//! pattern ([`crate::steps`]) through the role map, then bakes it into a looping CUBICSPLINE
//! [`Clip`] whose tangents are the pattern's time derivatives.
//!
//! Rotations are applied about WORLD axes converted into each joint's parent frame, so the
//! result does not depend on the joints' rest orientations or on scale in the hierarchy:
//! - the pelvis driver (the hips joint, or the lowest joint above both thighs and the hips when
//!   the legs do not hang from the hips) is translated by the step's offset plus the stance sink
//!   and rolled / pitched / yawed about the body axes;
//! - the spine takes back ¾ of the pelvis rotation and the head the rest (a quiet upper body);
//! - each leg is a two-bone IK chain: the thigh is aimed so the knee lies in the plane of hip,
//!   ankle and the forward direction (knees forward), then the shin at the ankle target; the
//!   feet keep their rest world orientation, pitched for heel lifts; toes stay flat;
//! - the arms take the step's arm motion ([`crate::ArmMotion`]): the upper arm and the forearm
//!   aimed at their body-frame directions, the hand flexed at the wrist, and the fingers, where
//!   the skeleton has them ([`crate::FingerJoints`]), curled toward the palm at each joint; the
//!   default is the soft ready position (upper arms down and out, forearms forward, the
//!   fingers as they are at rest);
//! - a turn (the step's heading, and the dance's facing) turns the body frame about the
//!   vertical: the pelvis goes round the step's pivot (between the feet), each foot's stance
//!   point and orientation turn with the foot's own heading, the head and the arms follow.
//!
//! The body frame comes from the rest pose: up is +Y, forward is [`RoleMap::facing`] (the toes'
//! direction, or the hips' lateral axis × up), left = up x forward.

use glam::{Mat4, Quat, Vec3};

use crate::arms::{ArmMotion, ArmPose};
use crate::clip::{Channel, ChannelValues, Clip, Interpolation};
use crate::error::AnimError;
use crate::pose::Pose;
use crate::roles::{HumanoidRole as H, RoleMap, map_roles};
use crate::skeleton::Skeleton;
use crate::steps::{BASE_KNEE_FLEXION_DEG, MIN_KNEE_FLEXION_DEG, StepSpec};

/// Keys per count in baked step clips.
pub const KEYS_PER_COUNT: u32 = 12;

#[derive(Clone, Debug)]
struct LegRig {
    upper: usize,
    lower: usize,
    foot: usize,
    toes: Option<usize>,
    /// Knee (lower-leg joint origin) in the upper leg's local space at rest.
    knee_in_upper: Vec3,
    /// Ankle (foot joint origin) in the lower leg's local space at rest.
    ankle_in_lower: Vec3,
    /// Thigh and shin lengths (m).
    l1: f32,
    l2: f32,
    /// Stance ankle position (m, scene space) = rest position.
    stance_ankle: Vec3,
    /// Ankle to ball of the foot, horizontal (m).
    foot_len: f32,
    /// The foot hangs from the lower leg (else it is an IK-style separate joint).
    foot_is_child: bool,
}

#[derive(Clone, Debug)]
struct ArmRig {
    upper: usize,
    lower: usize,
    /// The hand (wrist) joint, when it hangs from the lower arm.
    hand: Option<usize>,
    elbow_in_upper: Vec3,
    wrist_in_lower: Option<Vec3>,
    /// The fingers under the hand, where the skeleton has them.
    fingers: Vec<FingerRig>,
}

/// One finger's joints and the axis it curls about.
#[derive(Clone, Debug)]
struct FingerRig {
    /// From the hand out.
    joints: Vec<usize>,
    /// The curl axis in the hand joint's frame (unit; a positive turn about it takes the
    /// finger toward the palm).
    axis_in_hand: Vec3,
    /// How much of the pose's curl this finger takes (the thumb half).
    share: f32,
}

/// The fingers of one hand ready to curl: each finger's curl axis is across the finger and
/// in the palm's plane, the palm's normal from the knuckle line (the first finger's base to
/// the last's, index to little) crossed with the finger, its sign from the side (mirror
/// images); none when fewer than two fingers beside the thumb are there to give the palm.
fn finger_rigs(roles: &RoleMap, rest: &[Mat4], hand: usize, left: bool) -> Vec<FingerRig> {
    use crate::roles::Finger;
    let p = |j: usize| pos(&rest[j]);
    let chains: Vec<(Finger, Vec<usize>)> = Finger::ALL
        .iter()
        .map(|&f| (f, roles.fingers().chain(left, f)))
        .filter(|(_, c)| !c.is_empty())
        .collect();
    let knuckles: Vec<usize> = chains
        .iter()
        .filter(|(f, _)| *f != Finger::Thumb)
        .map(|(_, c)| c[0])
        .collect();
    if knuckles.len() < 2 {
        return Vec::new();
    }
    let line = p(knuckles[knuckles.len() - 1]) - p(knuckles[0]);
    let side = if left { 1.0 } else { -1.0 };
    let hand_rot = world_rot(&rest[hand]).inverse();
    chains
        .into_iter()
        .filter_map(|(f, joints)| {
            let dir = match joints.as_slice() {
                [a, b, ..] => p(*b) - p(*a),
                [a] => p(*a) - p(hand),
                [] => return None,
            };
            let palm = (line.cross(dir) * side).normalize_or_zero();
            let axis = dir.cross(palm).normalize_or_zero();
            (axis != Vec3::ZERO).then(|| FingerRig {
                joints,
                axis_in_hand: hand_rot * axis,
                share: if f == Finger::Thumb { 0.5 } else { 1.0 },
            })
        })
        .collect()
}

/// The body frame at one instant: the rig's axes turned about the vertical by the heading.
struct BodyFrame {
    left: Vec3,
    up: Vec3,
    forward: Vec3,
    /// The turn from the rest frame (`None`: not turned, the rest axes exactly).
    turn: Option<Quat>,
}

impl BodyFrame {
    fn to_world(&self, v: Vec3) -> Vec3 {
        self.left * v.x + self.up * v.y + self.forward * v.z
    }

    /// A rest world orientation turned with the body.
    fn turned(&self, q: Quat) -> Quat {
        match self.turn {
            Some(t) => t * q,
            None => q,
        }
    }
}

/// A skeleton prepared for procedural hula steps.
#[derive(Clone, Debug)]
pub struct HulaRig {
    roles: RoleMap,
    pelvis: usize,
    spine: Option<usize>,
    head: Option<usize>,
    legs: [LegRig; 2],
    arms: [Option<ArmRig>; 2],
    up: Vec3,
    forward: Vec3,
    left: Vec3,
    /// Pelvis sink that bends the knees to the base flexion (m, positive = down).
    stance_drop: f32,
    rest_rot: Vec<Quat>,
    /// Joints that get rotation channels, and those that also get translation channels.
    rotated: Vec<usize>,
    translated: Vec<usize>,
}

fn pos(m: &Mat4) -> Vec3 {
    m.w_axis.truncate()
}

fn world_rot(m: &Mat4) -> Quat {
    let (_, r, _) = m.to_scale_rotation_translation();
    r.normalize()
}

/// Rotates joint `j` by `delta` about world axes through its own origin.
fn rotate_world(pose: &mut Pose, s: &Skeleton, j: usize, delta: Quat) {
    let f = s.parent_frame(&pose.world, j);
    let rf = world_rot(&f);
    let l = &mut pose.local[j];
    l.rotation = (rf.inverse() * delta * rf * l.rotation).normalize();
}

/// Moves joint `j` by `d` (m, scene space).
fn translate_world(pose: &mut Pose, s: &Skeleton, j: usize, d: Vec3) {
    let f = s.parent_frame(&pose.world, j);
    pose.local[j].translation += f.inverse().transform_vector3(d);
}

/// Places joint `j`'s origin at `p` (m, scene space).
fn place_world(pose: &mut Pose, s: &Skeleton, j: usize, p: Vec3) {
    let f = s.parent_frame(&pose.world, j);
    pose.local[j].translation = f.inverse().transform_point3(p);
}

fn arc(from: Vec3, to: Vec3) -> Quat {
    let (a, b) = (from.normalize_or_zero(), to.normalize_or_zero());
    if a == Vec3::ZERO || b == Vec3::ZERO {
        Quat::IDENTITY
    } else {
        Quat::from_rotation_arc(a, b)
    }
}

impl HulaRig {
    /// Prepares `skeleton` using roles found by [`map_roles`].
    pub fn from_skeleton(skeleton: &Skeleton) -> Result<HulaRig, AnimError> {
        let roles = map_roles(skeleton)?;
        HulaRig::new(skeleton, &roles)
    }

    /// Prepares `skeleton` with a given role map (hips and both legs down to the feet needed).
    pub fn new(skeleton: &Skeleton, roles: &RoleMap) -> Result<HulaRig, AnimError> {
        roles.check_humanoid(skeleton)?;
        let need = |r: H| {
            roles.get(r).ok_or_else(|| AnimError::NotHumanoid {
                missing: r.as_str().into(),
                detail: String::new(),
            })
        };
        let hips = need(H::Hips)?;
        let rest = skeleton.rest_world();
        let p = |j: usize| pos(&rest[j]);
        let up = Vec3::Y;
        let forward = roles.facing(skeleton);
        let left = up.cross(forward).normalize();

        let mut legs = Vec::new();
        for (u, l, f, t) in [
            (H::LeftUpperLeg, H::LeftLowerLeg, H::LeftFoot, H::LeftToes),
            (
                H::RightUpperLeg,
                H::RightLowerLeg,
                H::RightFoot,
                H::RightToes,
            ),
        ] {
            let (upper, lower, foot) = (need(u)?, need(l)?, need(f)?);
            let toes = roles.get(t);
            let l1 = (p(lower) - p(upper)).length();
            let l2 = (p(foot) - p(lower)).length();
            if l1 < 1e-5 || l2 < 1e-5 {
                return Err(AnimError::NotBiped(format!(
                    "the {} has a zero-length bone",
                    u.as_str()
                )));
            }
            let foot_len = toes
                .map(|t| {
                    let d = p(t) - p(foot);
                    Vec3::new(d.x, 0.0, d.z).length()
                })
                .filter(|&x| x > 1e-4)
                .unwrap_or(0.4 * l2);
            legs.push(LegRig {
                upper,
                lower,
                foot,
                toes,
                knee_in_upper: rest[upper].inverse().transform_point3(p(lower)),
                ankle_in_lower: rest[lower].inverse().transform_point3(p(foot)),
                l1,
                l2,
                stance_ankle: p(foot),
                foot_len,
                foot_is_child: skeleton.is_ancestor(lower, foot),
            });
        }
        let legs: [LegRig; 2] = [legs[0].clone(), legs[1].clone()];

        // Pelvis driver: the hips, or the lowest common ancestor of the hips and both thighs.
        let mut pelvis = hips;
        while !(skeleton.is_ancestor(pelvis, legs[0].upper)
            && skeleton.is_ancestor(pelvis, legs[1].upper))
        {
            match skeleton.joints[pelvis].parent {
                Some(pp) => pelvis = pp,
                None => {
                    return Err(AnimError::NotBiped(
                        "the legs do not share an ancestor with the hips".into(),
                    ));
                }
            }
        }

        // Sink so the knees flex to the base angle: hip height over the ankle shrinks from the
        // rest value to the one of a bent leg.
        let phi = BASE_KNEE_FLEXION_DEG.to_radians();
        let mut drop = 0.0;
        for leg in &legs {
            let hd = p(leg.upper) - leg.stance_ankle;
            let horiz = Vec3::new(hd.x, 0.0, hd.z).length();
            let d_bent =
                (leg.l1 * leg.l1 + leg.l2 * leg.l2 + 2.0 * leg.l1 * leg.l2 * phi.cos()).sqrt();
            let v_rest = hd.y;
            let v_bent = (d_bent * d_bent - horiz * horiz).max(0.0).sqrt();
            drop += (v_rest - v_bent).max(0.0) * 0.5;
        }

        let spine = roles
            .get(H::Spine)
            .or(roles.get(H::Chest))
            .filter(|&j| skeleton.is_ancestor(pelvis, j));
        let head = roles
            .get(H::Head)
            .or(roles.get(H::Neck))
            .filter(|&j| Some(j) != spine);

        let mut arms = [None, None];
        for (k, (u, l, h)) in [
            (H::LeftUpperArm, H::LeftLowerArm, H::LeftHand),
            (H::RightUpperArm, H::RightLowerArm, H::RightHand),
        ]
        .into_iter()
        .enumerate()
        {
            if let (Some(upper), Some(lower)) = (roles.get(u), roles.get(l)) {
                if skeleton.is_ancestor(upper, lower) && (p(lower) - p(upper)).length() > 1e-5 {
                    let wrist_in_lower = roles
                        .get(h)
                        .filter(|&hj| (p(hj) - p(lower)).length() > 1e-5)
                        .map(|hj| rest[lower].inverse().transform_point3(p(hj)));
                    let hand = roles.get(h).filter(|&hj| skeleton.is_ancestor(lower, hj));
                    arms[k] = Some(ArmRig {
                        upper,
                        lower,
                        hand,
                        elbow_in_upper: rest[upper].inverse().transform_point3(p(lower)),
                        wrist_in_lower,
                        fingers: hand
                            .map(|hj| finger_rigs(roles, &rest, hj, k == 0))
                            .unwrap_or_default(),
                    });
                }
            }
        }

        let mut rotated = vec![pelvis];
        rotated.extend(spine);
        rotated.extend(head);
        let mut translated = vec![pelvis];
        for leg in &legs {
            rotated.extend([leg.upper, leg.lower, leg.foot]);
            rotated.extend(leg.toes);
            if !leg.foot_is_child {
                translated.push(leg.foot);
            }
        }
        for a in arms.iter().flatten() {
            rotated.extend([a.upper, a.lower]);
        }
        rotated.sort_unstable();
        rotated.dedup();
        translated.sort_unstable();
        translated.dedup();

        Ok(HulaRig {
            roles: roles.clone(),
            pelvis,
            spine,
            head,
            legs,
            arms,
            up,
            forward,
            left,
            stance_drop: drop,
            rest_rot: rest.iter().map(world_rot).collect(),
            rotated,
            translated,
        })
    }

    /// The role map used.
    pub fn roles(&self) -> &RoleMap {
        &self.roles
    }

    /// The joint that carries the pelvis motion (usually the hips).
    pub fn pelvis_joint(&self) -> usize {
        self.pelvis
    }

    /// Pelvis sink of the stance (m).
    pub fn stance_drop_m(&self) -> f32 {
        self.stance_drop
    }

    /// Body axes in scene space: (left, up, forward).
    pub fn body_axes(&self) -> (Vec3, Vec3, Vec3) {
        (self.left, self.up, self.forward)
    }

    /// A body-frame vector (x left, y up, z forward) in scene space.
    pub fn body_to_world(&self, v: Vec3) -> Vec3 {
        self.left * v.x + self.up * v.y + self.forward * v.z
    }

    /// The body frame turned by `heading` (rad, positive to the left) about the vertical.
    fn frame(&self, heading: f32) -> BodyFrame {
        if heading == 0.0 {
            return BodyFrame {
                left: self.left,
                up: self.up,
                forward: self.forward,
                turn: None,
            };
        }
        let t = Quat::from_axis_angle(self.up, heading);
        BodyFrame {
            left: t * self.left,
            up: self.up,
            forward: t * self.forward,
            turn: Some(t),
        }
    }

    /// Point `x` (m, scene space) carried by the step's turn `h` (rad) about its pivot `pivot`
    /// (−1 right foot … +1 left foot) and then by the dance heading `h0` (rad) about the
    /// stance centre.
    fn place(&self, x: Vec3, h: f32, pivot: f32, h0: f32) -> Vec3 {
        let about = |x: Vec3, angle: f32, c: Vec3| {
            if angle == 0.0 {
                x
            } else {
                c + Quat::from_axis_angle(self.up, angle) * (x - c)
            }
        };
        let (l, r) = (self.legs[0].stance_ankle, self.legs[1].stance_ankle);
        let centre = 0.5 * (l + r);
        let p = centre + 0.5 * pivot * (l - r);
        about(about(x, h, p), h0, centre)
    }

    /// The stance centre (m, scene space): midway between the rest ankles, the point a dance
    /// heading turns the body about.
    pub fn stance_centre(&self) -> Vec3 {
        0.5 * (self.legs[0].stance_ankle + self.legs[1].stance_ankle)
    }

    /// The scene-space turn of a dance facing `heading` (rad, positive to the left): a
    /// rotation about the vertical through [`HulaRig::stance_centre`]. The whole body of
    /// [`HulaRig::pose_facing`] is the heading-0 body moved by it.
    pub fn heading_turn(&self, heading: f32) -> Mat4 {
        let c = self.stance_centre();
        Mat4::from_translation(c)
            * Mat4::from_axis_angle(self.up, heading)
            * Mat4::from_translation(-c)
    }

    /// Sets `pose` to the rest pose turned to face `heading` (rad) as
    /// [`HulaRig::pose_facing`] turns the dance: the pelvis driver turned about the vertical
    /// through the stance centre, the rest of the body with it. What a skirt is built and
    /// draped on for a dance facing that way.
    pub fn rest_facing(&self, s: &Skeleton, heading: f32, pose: &mut Pose) {
        pose.reset_to_rest(s);
        pose.update_world(s);
        if heading == 0.0 {
            return;
        }
        let turn = Quat::from_axis_angle(self.up, heading);
        rotate_world(pose, s, self.pelvis, turn);
        let p0 = pos(&pose.world[self.pelvis]);
        translate_world(pose, s, self.pelvis, self.place(p0, 0.0, 0.0, heading) - p0);
        pose.update_world(s);
    }

    /// Knee flexion of the left and right legs in `world` (deg): 0 = straight.
    pub fn knee_flexion_deg(&self, world: &[Mat4]) -> [f32; 2] {
        let f = |leg: &LegRig| {
            let h = pos(&world[leg.upper]);
            let k = world[leg.upper].transform_point3(leg.knee_in_upper);
            let a = world[leg.lower].transform_point3(leg.ankle_in_lower);
            (k - h).angle_between(a - k).to_degrees()
        };
        [f(&self.legs[0]), f(&self.legs[1])]
    }

    /// Sets `pose` (local and world) to the step `spec` at time `t` (s).
    pub fn pose_at(&self, s: &Skeleton, spec: &StepSpec, t: f32, pose: &mut Pose) {
        self.pose_facing(s, spec, t, 0.0, pose);
    }

    /// Sets `pose` to the step `spec` at time `t` (s) danced facing `heading` (rad, turned
    /// from the avatar's front to its left about the vertical through the stance centre).
    pub fn pose_facing(
        &self,
        s: &Skeleton,
        spec: &StepSpec,
        t: f32,
        heading: f32,
        pose: &mut Pose,
    ) {
        pose.reset_to_rest(s);
        pose.update_world(s);
        let ps = spec.sample_danced(t);
        let body = self.frame(heading + ps.heading);

        // Pelvis.
        let dp = Quat::from_axis_angle(body.up, ps.yaw)
            * Quat::from_axis_angle(body.left, ps.pitch)
            * Quat::from_axis_angle(body.forward, ps.roll);
        // dp is about the turned axes: the turn first, then dp.
        let delta = match body.turn {
            Some(turn) => dp * turn,
            None => dp,
        };
        rotate_world(pose, s, self.pelvis, delta);
        let shift = body.to_world(ps.pelvis_offset) - self.up * self.stance_drop;
        // Turned when either angle is (they may cancel in direction, not in where the pelvis
        // goes round the pivot).
        let shift = if heading != 0.0 || ps.heading != 0.0 {
            let p0 = pos(&pose.world[self.pelvis]);
            self.place(p0, ps.heading, ps.pivot, heading) - p0 + shift
        } else {
            shift
        };
        translate_world(pose, s, self.pelvis, shift);
        pose.update_world(s);
        // Quiet upper body: the spine takes back 3/4 of the pelvis rotation, the head the rest.
        if let Some(sp) = self.spine {
            rotate_world(pose, s, sp, Quat::IDENTITY.slerp(dp.inverse(), 0.75));
            pose.update_world(s);
        }
        if let Some(hd) = self.head {
            let cur = world_rot(&pose.world[hd]);
            rotate_world(pose, s, hd, body.turned(self.rest_rot[hd]) * cur.inverse());
            pose.update_world(s);
        }

        // Legs.
        let phi_min = MIN_KNEE_FLEXION_DEG.to_radians();
        for (k, leg) in self.legs.iter().enumerate() {
            let ft = ps.feet[k];
            // The foot's own frame: it turns with its own heading (a stepping foot catches up).
            let foot = self.frame(heading + ps.foot_heading[k]);
            let theta = (ft.heel_lift / leg.foot_len).clamp(-0.9, 0.9).asin();
            let heel = self.up * ft.heel_lift + foot.forward * (leg.foot_len * (1.0 - theta.cos()));
            let stance = self.place(leg.stance_ankle, ps.foot_heading[k], ps.pivot, heading);
            let target = stance + body.to_world(ft.offset) + heel;
            let hip = pos(&pose.world[leg.upper]);
            let to = target - hip;
            let d_max =
                (leg.l1 * leg.l1 + leg.l2 * leg.l2 + 2.0 * leg.l1 * leg.l2 * phi_min.cos()).sqrt();
            let d_min = (leg.l1 - leg.l2).abs() + 1e-3 * (leg.l1 + leg.l2);
            // Soft limit (C¹, so the baked motion stays smooth): straight reach is approached
            // exponentially within `soft` of the 10° limit and never passed.
            let soft = 0.02 * (leg.l1 + leg.l2);
            let raw = to.length();
            let d = if raw > d_max - soft {
                d_max - soft * (-(raw - (d_max - soft)) / soft).exp()
            } else {
                raw
            };
            let d = d.max(d_min);
            let u = to.normalize_or(-self.up);
            let ankle = hip + u * d;
            let a = (leg.l1 * leg.l1 - leg.l2 * leg.l2 + d * d) / (2.0 * d);
            let r = (leg.l1 * leg.l1 - a * a).max(0.0).sqrt();
            let perp = (foot.forward - u * u.dot(foot.forward)).normalize_or(foot.forward);
            let knee = hip + u * a + perp * r;
            // Thigh.
            let cur_knee = pose.world[leg.upper].transform_point3(leg.knee_in_upper);
            rotate_world(pose, s, leg.upper, arc(cur_knee - hip, knee - hip));
            pose.update_world(s);
            // Shin.
            let knee_now = pos(&pose.world[leg.lower]);
            let cur_ankle = pose.world[leg.lower].transform_point3(leg.ankle_in_lower);
            rotate_world(
                pose,
                s,
                leg.lower,
                arc(cur_ankle - knee_now, ankle - knee_now),
            );
            pose.update_world(s);
            // Foot: rest world orientation pitched by the heel lift; placed when not a child.
            if !leg.foot_is_child {
                place_world(pose, s, leg.foot, ankle);
                pose.update_world(s);
            }
            let want =
                Quat::from_axis_angle(foot.left, theta) * foot.turned(self.rest_rot[leg.foot]);
            let cur = world_rot(&pose.world[leg.foot]);
            rotate_world(pose, s, leg.foot, want * cur.inverse());
            pose.update_world(s);
            if let Some(toe) = leg.toes {
                let cur = world_rot(&pose.world[toe]);
                rotate_world(
                    pose,
                    s,
                    toe,
                    foot.turned(self.rest_rot[toe]) * cur.inverse(),
                );
                pose.update_world(s);
            }
        }

        if spec.arms != ArmMotion::Ready {
            self.pose_arms(s, &body, spec.arms_at(t), pose);
            return;
        }
        // Arms: soft ready position.
        for (k, arm) in self.arms.iter().enumerate() {
            let Some(arm) = arm else { continue };
            let side = if k == 0 { 1.0 } else { -1.0 };
            let up_dir = body.to_world(Vec3::new(0.45 * side, -0.85, 0.25));
            let fore_dir = body.to_world(Vec3::new(0.1 * side, -0.3, 1.0));
            let sh = pos(&pose.world[arm.upper]);
            let el = pose.world[arm.upper].transform_point3(arm.elbow_in_upper);
            rotate_world(pose, s, arm.upper, arc(el - sh, up_dir));
            pose.update_world(s);
            if let Some(w) = arm.wrist_in_lower {
                let el = pos(&pose.world[arm.lower]);
                let wr = pose.world[arm.lower].transform_point3(w);
                rotate_world(pose, s, arm.lower, arc(wr - el, fore_dir));
                pose.update_world(s);
            }
        }
    }

    /// Aims each arm at its pose of an arm motion: the upper arm, the forearm, then the hand
    /// flexed about the horizontal axis across the forearm (positive lifts the fingertips).
    fn pose_arms(&self, s: &Skeleton, body: &BodyFrame, arms: [ArmPose; 2], pose: &mut Pose) {
        for (arm, want) in self.arms.iter().zip(arms) {
            let Some(arm) = arm else { continue };
            let sh = pos(&pose.world[arm.upper]);
            let el = pose.world[arm.upper].transform_point3(arm.elbow_in_upper);
            rotate_world(pose, s, arm.upper, arc(el - sh, body.to_world(want.upper)));
            pose.update_world(s);
            let Some(w) = arm.wrist_in_lower else {
                continue;
            };
            let el = pos(&pose.world[arm.lower]);
            let wr = pose.world[arm.lower].transform_point3(w);
            let fore = body.to_world(want.fore);
            rotate_world(pose, s, arm.lower, arc(wr - el, fore));
            pose.update_world(s);
            if let Some(hand) = arm.hand {
                let axis = fore
                    .cross(body.up)
                    .normalize_or(fore.cross(body.forward).normalize());
                rotate_world(pose, s, hand, Quat::from_axis_angle(axis, want.wrist));
                pose.update_world(s);
                // Fingers: each joint curled about the finger's axis, carried by the hand
                // (the axis is fixed under the curl, so one axis serves the whole finger).
                if !arm.fingers.is_empty() {
                    let hand_rot = world_rot(&pose.world[hand]);
                    for finger in &arm.fingers {
                        let curl = Quat::from_axis_angle(
                            hand_rot * finger.axis_in_hand,
                            want.fingers * finger.share,
                        );
                        for &j in &finger.joints {
                            rotate_world(pose, s, j, curl);
                            pose.update_world(s);
                        }
                    }
                }
            }
        }
    }

    /// Bakes one cycle of `spec` into a CUBICSPLINE clip from 0 to [`StepSpec::period_s`], with
    /// [`KEYS_PER_COUNT`] keys per count. Tangents are central differences of the pattern over
    /// ±1/1000 count, so the clip's velocities are the motion's own; the pattern is periodic, so
    /// pose and velocity at 0 and at the period agree.
    pub fn bake(&self, s: &Skeleton, spec: &StepSpec) -> Result<Clip, AnimError> {
        self.bake_facing(s, spec, 0.0)
    }

    /// [`HulaRig::bake`] danced facing `heading` (rad, see [`HulaRig::pose_facing`]).
    pub fn bake_facing(
        &self,
        s: &Skeleton,
        spec: &StepSpec,
        heading: f32,
    ) -> Result<Clip, AnimError> {
        self.bake_danced(s, spec, heading, 0.0)
    }

    /// [`HulaRig::bake_facing`] of a step as danced in a sequence. A step without an ending
    /// gives its looping cycle. A step that ends with a turn ([`StepSpec::ending`]) gives one
    /// clip of its whole [`StepSpec::duration_s`] and `tail_s` (s) more, danced on with the
    /// turn held, so that a cross-fade of that length out of it never wraps to its unturned
    /// start; its ends differ by the turn.
    pub fn bake_danced(
        &self,
        s: &Skeleton,
        spec: &StepSpec,
        heading: f32,
        tail_s: f32,
    ) -> Result<Clip, AnimError> {
        spec.validate()?;
        if !heading.is_finite() {
            return Err(AnimError::Parameter(
                "heading must be a finite angle".into(),
            ));
        }
        let looped = spec.ending == crate::steps::StepEnding::None;
        let (period, n) = if looped {
            (spec.period_s(), spec.cycle_counts() * KEYS_PER_COUNT)
        } else {
            let length = spec.duration_s() + tail_s.max(0.0);
            let keys = (length / spec.beat_s() * KEYS_PER_COUNT as f32).ceil();
            (length, keys.max(1.0) as u32)
        };
        // Arm motions flex the wrists: the hands get channels of their own.
        let mut rotated = self.rotated.clone();
        if spec.arms != ArmMotion::Ready {
            rotated.extend(self.arms.iter().flatten().filter_map(|a| a.hand));
            for a in self.arms.iter().flatten() {
                rotated.extend(a.fingers.iter().flat_map(|f| f.joints.iter().copied()));
            }
            rotated.sort_unstable();
            rotated.dedup();
        }
        let h = spec.beat_s() * 1e-3;
        let times: Vec<f32> = (0..=n).map(|k| period * k as f32 / n as f32).collect();
        let mut pose = Pose::rest(s);
        let mut plus = Pose::rest(s);
        let mut minus = Pose::rest(s);
        let nr = rotated.len();
        let nt = self.translated.len();
        let mut rot: Vec<Vec<Quat>> = vec![Vec::with_capacity(3 * times.len()); nr];
        let mut tra: Vec<Vec<Vec3>> = vec![Vec::with_capacity(3 * times.len()); nt];
        for (k, &t) in times.iter().enumerate() {
            // The last key of a cycle is the first one again (exact loop).
            let tt = if looped && k == times.len() - 1 {
                0.0
            } else {
                t
            };
            self.pose_facing(s, spec, tt, heading, &mut pose);
            self.pose_facing(s, spec, tt + h, heading, &mut plus);
            self.pose_facing(s, spec, tt - h, heading, &mut minus);
            for (ci, &j) in rotated.iter().enumerate() {
                let mut q = pose.local[j].rotation;
                if let Some(prev) = rot[ci].get(rot[ci].len().wrapping_sub(2)) {
                    if prev.dot(q) < 0.0 {
                        q = -q;
                    }
                }
                let align = |x: Quat| if x.dot(q) < 0.0 { -x } else { x };
                let qd =
                    (align(plus.local[j].rotation) - align(minus.local[j].rotation)) * (0.5 / h);
                rot[ci].extend([qd, q, qd]);
            }
            for (ci, &j) in self.translated.iter().enumerate() {
                let v = pose.local[j].translation;
                let vd = (plus.local[j].translation - minus.local[j].translation) * (0.5 / h);
                tra[ci].extend([vd, v, vd]);
            }
        }
        let mut channels = Vec::with_capacity(nr + nt);
        for (ci, &j) in self.translated.iter().enumerate() {
            channels.push(Channel {
                target: j,
                interpolation: Interpolation::CubicSpline,
                times: times.clone(),
                values: ChannelValues::Translation(std::mem::take(&mut tra[ci])),
            });
        }
        for (ci, &j) in rotated.iter().enumerate() {
            channels.push(Channel {
                target: j,
                interpolation: Interpolation::CubicSpline,
                times: times.clone(),
                values: ChannelValues::Rotation(std::mem::take(&mut rot[ci])),
            });
        }
        for c in &channels {
            c.validate().map_err(AnimError::Invalid)?;
        }
        Ok(Clip {
            name: Some(spec.kind.display_name().to_string()),
            channels,
            start_s: 0.0,
            end_s: period,
        })
    }
}

/// Convenience: the clip of `spec` on `skeleton` (roles found automatically).
pub fn step_clip(skeleton: &Skeleton, spec: &StepSpec) -> Result<Clip, AnimError> {
    HulaRig::from_skeleton(skeleton)?.bake(skeleton, spec)
}
