//! Test skeletons built in code.
#![allow(dead_code)]

use anim::{Joint, Skeleton, Transform};
use glam::{EulerRot, Mat4, Quat, Vec3};

/// (name, parent, world rest position (m, Y up, facing +Z)).
pub const MIXAMO: &[(&str, Option<usize>, [f32; 3])] = &[
    ("mixamorig:Hips", None, [0.0, 0.95, 0.0]),
    ("mixamorig:Spine", Some(0), [0.0, 1.05, 0.0]),
    ("mixamorig:Spine1", Some(1), [0.0, 1.17, 0.0]),
    ("mixamorig:Spine2", Some(2), [0.0, 1.30, 0.0]),
    ("mixamorig:Neck", Some(3), [0.0, 1.45, 0.0]),
    ("mixamorig:Head", Some(4), [0.0, 1.55, 0.02]),
    ("mixamorig:LeftShoulder", Some(3), [0.06, 1.40, 0.0]),
    ("mixamorig:LeftArm", Some(6), [0.17, 1.40, 0.0]),
    ("mixamorig:LeftForeArm", Some(7), [0.45, 1.40, 0.0]),
    ("mixamorig:LeftHand", Some(8), [0.70, 1.40, 0.0]),
    ("mixamorig:RightShoulder", Some(3), [-0.06, 1.40, 0.0]),
    ("mixamorig:RightArm", Some(10), [-0.17, 1.40, 0.0]),
    ("mixamorig:RightForeArm", Some(11), [-0.45, 1.40, 0.0]),
    ("mixamorig:RightHand", Some(12), [-0.70, 1.40, 0.0]),
    ("mixamorig:LeftUpLeg", Some(0), [0.09, 0.90, 0.0]),
    ("mixamorig:LeftLeg", Some(14), [0.09, 0.48, 0.01]),
    ("mixamorig:LeftFoot", Some(15), [0.09, 0.08, -0.01]),
    ("mixamorig:LeftToeBase", Some(16), [0.09, 0.01, 0.12]),
    ("mixamorig:RightUpLeg", Some(0), [-0.09, 0.90, 0.0]),
    ("mixamorig:RightLeg", Some(18), [-0.09, 0.48, 0.01]),
    ("mixamorig:RightFoot", Some(19), [-0.09, 0.08, -0.01]),
    ("mixamorig:RightToeBase", Some(20), [-0.09, 0.01, 0.12]),
];

/// A Mixamo-named skeleton. With `twisted`, every joint gets an arbitrary rest orientation and
/// the whole rig sits under a Z-up → Y-up, centimetre (scale 0.01) root transform, as exported
/// by many tools; the scene-space rest positions are the same either way.
pub fn mixamo(twisted: bool) -> Skeleton {
    let list: Vec<(String, Option<usize>, [f32; 3])> = MIXAMO
        .iter()
        .map(|&(n, p, x)| (n.to_string(), p, x))
        .collect();
    build(&list, twisted)
}

/// A skeleton of (name, parent, world rest position (m, Y up, facing +Z)) joints, the root
/// first; `twisted` as in [`mixamo`].
pub fn build(list: &[(String, Option<usize>, [f32; 3])], twisted: bool) -> Skeleton {
    let pre_root = if twisted {
        Mat4::from_rotation_x(-std::f32::consts::FRAC_PI_2) * Mat4::from_scale(Vec3::splat(0.01))
    } else {
        Mat4::IDENTITY
    };
    // World rotation of each joint (scene space).
    let rot = |i: usize| {
        if twisted {
            let a = i as f32;
            Quat::from_euler(
                EulerRot::YXZ,
                0.7 * a.sin() + 0.3,
                1.1 * (0.5 * a).cos(),
                0.4 * a - 1.0,
            )
        } else {
            Quat::IDENTITY
        }
    };
    let mut world: Vec<Mat4> = Vec::new();
    let mut joints = Vec::new();
    for (i, (name, parent, p)) in list.iter().enumerate() {
        let (parent, p) = (*parent, *p);
        let w = Mat4::from_rotation_translation(rot(i), Vec3::from(p));
        let parent_frame = match parent {
            Some(pi) => world[pi],
            None => pre_root,
        };
        // Local = parent_frame^-1 * world, rescaled so it is a clean TRS (uniform scale folds
        // into translation for children; the root keeps scale 100 to undo the 0.01).
        let local = parent_frame.inverse() * w;
        let t = Transform::from_mat4(local);
        let scale_fixed = if parent.is_none() {
            t
        } else {
            Transform {
                scale: Vec3::ONE,
                ..t
            }
        };
        world.push(w);
        joints.push(Joint {
            name: name.clone(),
            parent,
            rest: scale_fixed,
            inverse_bind: w.inverse(),
        });
    }
    let mut pre = vec![Mat4::IDENTITY; joints.len()];
    pre[0] = pre_root;
    Skeleton::with_pre_transforms(joints, pre).unwrap()
}
