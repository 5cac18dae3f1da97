//! The procedural steps do not depend on a rig's bone-axis conventions: on a Blender-style rig
//! (names `thigh.l`, `calf.l`..., every bone along its local +Y with a roll about it, tiny
//! non-uniform joint scales) the same step gives the same scene-space bone directions as on a
//! rig whose joints all have the identity rest orientation, within 5°.

mod common;

use anim::Transform;
use anim::{ArmMotion, HulaRig, HumanoidRole as H, Joint, Pose, Skeleton, StepKind, StepSpec};
use glam::{Mat4, Quat, Vec3};

/// Blender-style names for the joints of `common::MIXAMO`, in the same order.
const NAMES: [&str; 22] = [
    "hips",
    "spine",
    "spine.001",
    "chest",
    "neck",
    "head",
    "shoulder.l",
    "upper_arm.l",
    "forearm.l",
    "hand.l",
    "shoulder.r",
    "upper_arm.r",
    "forearm.r",
    "hand.r",
    "thigh.l",
    "calf.l",
    "foot.l",
    "toe.l",
    "thigh.r",
    "calf.r",
    "foot.r",
    "toe.r",
];

/// The rig of `common::MIXAMO`'s rest positions with Blender's conventions: each joint's world
/// rest orientation takes local +Y along its bone (to its first child, else its parent's bone
/// direction), rolled by a different angle about it; each joint has a slightly non-uniform
/// scale of its own (up to 2 %), which its children's rest transforms undo in translation.
/// `root_scale` multiplies the root's scale (0.01: a centimetre rig exported with a 100× root).
fn blender_rig(root_scale: f32) -> Skeleton {
    let pos: Vec<Vec3> = common::MIXAMO.iter().map(|j| Vec3::from(j.2)).collect();
    let n = pos.len();
    let mut dir = vec![Vec3::Y; n];
    for i in (0..n).rev() {
        let child = (0..n).find(|&c| common::MIXAMO[c].1 == Some(i));
        dir[i] = match child {
            Some(c) => (pos[c] - pos[i]).normalize(),
            None => match common::MIXAMO[i].1 {
                Some(p) => (pos[i] - pos[p]).normalize(),
                None => Vec3::Y,
            },
        };
    }
    let mut world: Vec<Mat4> = Vec::with_capacity(n);
    let mut joints = Vec::with_capacity(n);
    for i in 0..n {
        let roll = Quat::from_axis_angle(dir[i], 0.9 * i as f32 - 2.0);
        let r = roll * Quat::from_rotation_arc(Vec3::Y, dir[i]);
        let a = i as f32;
        let scale = Vec3::new(
            1.0 + 0.02 * a.sin(),
            1.0 + 0.015 * a.cos(),
            1.0 - 0.01 * (2.0 * a).sin(),
        ) * if i == 0 { root_scale } else { 1.0 };
        let parent = common::MIXAMO[i].1;
        let pf = parent.map_or(Mat4::IDENTITY, |p| world[p]);
        let (_, pr, _) = pf.to_scale_rotation_translation();
        let rest = Transform {
            translation: pf.inverse().transform_point3(pos[i]),
            rotation: (pr.inverse() * r).normalize(),
            scale,
        };
        let w = pf * rest.to_mat4();
        world.push(w);
        joints.push(Joint {
            name: NAMES[i].into(),
            parent,
            rest,
            inverse_bind: w.inverse(),
        });
    }
    Skeleton::new(joints).unwrap()
}

/// Bones compared: (from, to) roles.
const BONES: [(H, H); 14] = [
    (H::Hips, H::Spine),
    (H::Spine, H::Head),
    (H::LeftUpperLeg, H::LeftLowerLeg),
    (H::LeftLowerLeg, H::LeftFoot),
    (H::LeftFoot, H::LeftToes),
    (H::RightUpperLeg, H::RightLowerLeg),
    (H::RightLowerLeg, H::RightFoot),
    (H::RightFoot, H::RightToes),
    (H::LeftUpperArm, H::LeftLowerArm),
    (H::LeftLowerArm, H::LeftHand),
    (H::RightUpperArm, H::RightLowerArm),
    (H::RightLowerArm, H::RightHand),
    (H::LeftUpperLeg, H::RightUpperLeg),
    (H::LeftUpperArm, H::RightUpperArm),
];

#[test]
fn the_blender_rig_keeps_the_rest_positions_and_its_roles() {
    let b = blender_rig(1.0);
    let plain = common::mixamo(false);
    for (x, y) in b.rest_world().iter().zip(plain.rest_world()) {
        assert!(x.w_axis.truncate().abs_diff_eq(y.w_axis.truncate(), 1e-5));
    }
    let rb = HulaRig::from_skeleton(&b).unwrap();
    let rp = HulaRig::from_skeleton(&plain).unwrap();
    for (from, to) in BONES {
        for r in [from, to] {
            assert_eq!(rb.roles().get(r), rp.roles().get(r), "{r:?}");
        }
    }
}

#[test]
fn steps_give_the_same_bone_directions_on_any_bone_convention() {
    for root_scale in [1.0, 0.01] {
        same_bone_directions(
            &blender_rig(root_scale),
            &format!("Blender-style, root scale {root_scale}"),
        );
    }
    same_bone_directions(
        &common::mixamo(true),
        "Z-up centimetre rig, arbitrary orientations",
    );
}

fn same_bone_directions(b: &Skeleton, label: &str) {
    let plain = common::mixamo(false);
    let (rb, rp) = (
        HulaRig::from_skeleton(b).unwrap(),
        HulaRig::from_skeleton(&plain).unwrap(),
    );
    let (mut pb, mut pp) = (Pose::rest(b), Pose::rest(&plain));
    let mut worst = (0.0f32, String::new());
    for kind in StepKind::ALL {
        for arms in [
            ArmMotion::Ready,
            ArmMotion::Kaholo,
            ArmMotion::Lani,
            ArmMotion::Hips,
        ] {
            let spec = StepSpec {
                arms,
                ..StepSpec::new(kind)
            };
            for i in 0..24 {
                let t = spec.period_s() * i as f32 / 24.0;
                rb.pose_at(b, &spec, t, &mut pb);
                rp.pose_at(&plain, &spec, t, &mut pp);
                for (from, to) in BONES {
                    let d = |r: &HulaRig, p: &Pose| {
                        let (f, t) = (r.roles().get(from).unwrap(), r.roles().get(to).unwrap());
                        (p.world[t].w_axis - p.world[f].w_axis)
                            .truncate()
                            .normalize()
                    };
                    let a = d(&rb, &pb).angle_between(d(&rp, &pp)).to_degrees();
                    if a > worst.0 {
                        worst = (a, format!("{kind:?} {arms:?} t {t:.2} {from:?}→{to:?}"));
                    }
                    assert!(
                        a < 5.0,
                        "{kind:?} {arms:?} t {t}: {from:?}→{to:?} differs {a}°"
                    );
                }
            }
        }
    }
    println!(
        "{label}: largest bone direction difference {:.3}° ({})",
        worst.0, worst.1
    );
}

/// `common::mixamo(false)` turned about the vertical by `angle` (rad, to the left), optionally
/// without its toe joints (the facing then comes from the hips alone).
fn turned_rig(angle: f32, toes: bool) -> Skeleton {
    let plain = common::mixamo(false);
    let keep: Vec<usize> = (0..plain.len())
        .filter(|&j| toes || !plain.joints[j].name.contains("Toe"))
        .collect();
    let joints: Vec<Joint> = keep
        .iter()
        .map(|&j| {
            let mut joint = plain.joints[j].clone();
            joint.parent = joint
                .parent
                .map(|p| keep.iter().position(|&k| k == p).unwrap());
            joint
        })
        .collect();
    let mut s = Skeleton::new(joints).unwrap();
    s.transform_roots(Mat4::from_rotation_y(angle));
    s
}

#[test]
fn the_facing_is_found_from_the_feet_or_the_hips_and_the_steps_follow_it() {
    use std::f32::consts::{FRAC_PI_2, PI};
    let plain = common::mixamo(false);
    let rp = HulaRig::from_skeleton(&plain).unwrap();
    assert!(rp.roles().facing(&plain).abs_diff_eq(Vec3::Z, 1e-6));
    for (angle, want, label) in [
        (FRAC_PI_2, Vec3::X, "facing +X"),
        (PI, Vec3::NEG_Z, "facing -Z"),
        (
            -0.6,
            Quat::from_rotation_y(-0.6) * Vec3::Z,
            "facing 34° right",
        ),
    ] {
        for toes in [true, false] {
            let s = turned_rig(angle, toes);
            let rig = HulaRig::from_skeleton(&s).unwrap();
            let f = rig.roles().facing(&s);
            assert!(f.abs_diff_eq(want, 1e-5), "{label}, toes {toes}: {f}");
            let a = rig.roles().facing_angle(&s);
            let d = (a - angle).rem_euclid(2.0 * PI);
            assert!(d < 1e-5 || 2.0 * PI - d < 1e-5, "{label}: {a} vs {angle}");
            // The same step on the turned rig is the plain rig's turned with it.
            let turn = Quat::from_rotation_y(angle);
            let spec = StepSpec {
                arms: ArmMotion::Kaholo,
                ..StepSpec::new(StepKind::Hela)
            };
            let (mut pt, mut pp) = (Pose::rest(&s), Pose::rest(&plain));
            for i in 0..8 {
                let t = spec.period_s() * i as f32 / 8.0;
                rig.pose_at(&s, &spec, t, &mut pt);
                rp.pose_at(&plain, &spec, t, &mut pp);
                let present = |r: H| rig.roles().get(r).is_some();
                for &(from, to) in BONES.iter().filter(|(f, t)| present(*f) && present(*t)) {
                    let d = |r: &HulaRig, p: &Pose| {
                        let (f, t) = (r.roles().get(from).unwrap(), r.roles().get(to).unwrap());
                        (p.world[t].w_axis - p.world[f].w_axis)
                            .truncate()
                            .normalize()
                    };
                    let a = d(&rig, &pt).angle_between(turn * d(&rp, &pp)).to_degrees();
                    assert!(a < 0.5, "{label}, toes {toes}, t {t}: {from:?}→{to:?} {a}°");
                }
            }
        }
    }
}
