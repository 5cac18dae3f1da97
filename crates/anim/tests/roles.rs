//! Role mapping on one rig under several naming schemes, and with no names at all.

mod common;

use anim::{HumanoidRole, RoleMap, Skeleton, map_roles};

/// Role expected for each joint of common::MIXAMO (None for the shoulders/clavicles).
const EXPECTED: [Option<HumanoidRole>; 22] = {
    use HumanoidRole::*;
    [
        Some(Hips),
        Some(Spine),
        None,
        Some(Chest),
        Some(Neck),
        Some(Head),
        None,
        Some(LeftUpperArm),
        Some(LeftLowerArm),
        Some(LeftHand),
        None,
        Some(RightUpperArm),
        Some(RightLowerArm),
        Some(RightHand),
        Some(LeftUpperLeg),
        Some(LeftLowerLeg),
        Some(LeftFoot),
        Some(LeftToes),
        Some(RightUpperLeg),
        Some(RightLowerLeg),
        Some(RightFoot),
        Some(RightToes),
    ]
};

fn renamed(names: [&str; 22]) -> Skeleton {
    let mut s = common::mixamo(true);
    for (j, n) in s.joints.iter_mut().zip(names) {
        j.name = n.to_string();
    }
    s
}

fn check(label: &str, s: &Skeleton, m: &RoleMap, strict_spine: bool) {
    for (j, want) in EXPECTED.iter().enumerate() {
        if let Some(r) = want {
            if !strict_spine && matches!(r, HumanoidRole::Spine | HumanoidRole::Chest) {
                continue;
            }
            assert_eq!(
                m.get(*r),
                Some(j),
                "{label}: {} should be {}",
                r.as_str(),
                s.label(j)
            );
        }
    }
    assert!(m.missing().is_empty(), "{label}: missing {:?}", m.missing());
    map_roles(s).unwrap();
}

#[test]
fn naming_schemes() {
    let mixamo = common::mixamo(true);
    check("mixamo", &mixamo, &RoleMap::detect(&mixamo), true);
    let vrm = renamed([
        "hips",
        "spine",
        "spine_mid",
        "chest",
        "neck",
        "head",
        "leftShoulder",
        "leftUpperArm",
        "leftLowerArm",
        "leftHand",
        "rightShoulder",
        "rightUpperArm",
        "rightLowerArm",
        "rightHand",
        "leftUpperLeg",
        "leftLowerLeg",
        "leftFoot",
        "leftToes",
        "rightUpperLeg",
        "rightLowerLeg",
        "rightFoot",
        "rightToes",
    ]);
    check("vrm", &vrm, &RoleMap::detect(&vrm), true);
    let rigify = renamed([
        "pelvis",
        "spine",
        "spine.001",
        "chest",
        "neck",
        "head",
        "shoulder.L",
        "upper_arm.L",
        "forearm.L",
        "hand.L",
        "shoulder.R",
        "upper_arm.R",
        "forearm.R",
        "hand.R",
        "thigh.L",
        "shin.L",
        "foot.L",
        "toe.L",
        "thigh.R",
        "shin.R",
        "foot.R",
        "toe.R",
    ]);
    check("rigify", &rigify, &RoleMap::detect(&rigify), true);
    let plain = renamed([
        "Pelvis",
        "Spine",
        "Spine1",
        "Chest",
        "Neck",
        "Head",
        "LeftClavicle",
        "LeftUpperArm",
        "LeftForearm",
        "LeftHand",
        "RightClavicle",
        "RightUpperArm",
        "RightForearm",
        "RightHand",
        "LeftThigh",
        "LeftCalf",
        "LeftFoot",
        "LeftToe",
        "RightThigh",
        "RightCalf",
        "RightFoot",
        "RightToe",
    ]);
    check("plain", &plain, &RoleMap::detect(&plain), true);
    let suffixed = renamed([
        "Hips",
        "Spine",
        "Spine_1",
        "Chest",
        "Neck",
        "Head",
        "Shoulder_L",
        "UpperArm_L",
        "LowerArm_L",
        "Hand_L",
        "Shoulder_R",
        "UpperArm_R",
        "LowerArm_R",
        "Hand_R",
        "UpperLeg_L",
        "LowerLeg_L",
        "Foot_L",
        "Toes_L",
        "UpperLeg_R",
        "LowerLeg_R",
        "Foot_R",
        "Toes_R",
    ]);
    check("suffixed", &suffixed, &RoleMap::detect(&suffixed), true);
}

#[test]
fn unnamed_joints_by_shape() {
    let s = renamed([""; 22]);
    let m = RoleMap::detect(&s);
    // The shape cannot tell a two-bone spine's chest from a three-bone one, nor a clavicle
    // from the chest branch; legs, feet, toes, arms, hips, neck and head are exact.
    check("unnamed", &s, &m, false);
    assert!(m.get(HumanoidRole::Spine).is_some() && m.get(HumanoidRole::Chest).is_some());
    assert_eq!(s.label(0), "#0");
}

#[test]
fn a_legless_skeleton_names_the_missing_roles() {
    let mut s = common::mixamo(false);
    s.joints.truncate(14); // no legs
    let s = Skeleton::new(s.joints).unwrap();
    let e = map_roles(&s).unwrap_err().to_string();
    assert!(
        e.contains("left_upper_leg") && e.contains("right_foot"),
        "{e}"
    );
}
