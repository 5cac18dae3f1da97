//! Fingers where the skeleton has them: the finger joints under each hand are found by their
//! names in the common schemes (Mixamo, Blender/Rigify, VRM, Unreal/BVH) and the arm motions
//! curl them toward the palm (a soft curl, the open hand of lani, the closed bud of pua), on a
//! rig with any joint orientations; a rig without fingers is danced as before.

mod common;

use anim::{ArmMotion, Finger, HulaRig, HumanoidRole as H, Pose, RoleMap, Skeleton};
use anim::{StepKind, StepSpec};
use glam::Vec3;

/// How a scheme names segment `seg` (0..3) of `finger` on the left (`left`) or right hand.
type Namer = fn(Finger, usize, bool) -> String;

fn mixamo_name(f: Finger, seg: usize, left: bool) -> String {
    let f = match f {
        Finger::Thumb => "Thumb",
        Finger::Index => "Index",
        Finger::Middle => "Middle",
        Finger::Ring => "Ring",
        Finger::Little => "Pinky",
    };
    let side = if left { "Left" } else { "Right" };
    format!("mixamorig:{side}Hand{f}{}", seg + 1)
}

fn rigify_name(f: Finger, seg: usize, left: bool) -> String {
    let f = match f {
        Finger::Thumb => "thumb",
        Finger::Index => "f_index",
        Finger::Middle => "f_middle",
        Finger::Ring => "f_ring",
        Finger::Little => "f_pinky",
    };
    format!("DEF-{f}.0{}.{}", seg + 1, if left { "L" } else { "R" })
}

fn vrm_name(f: Finger, seg: usize, left: bool) -> String {
    let segs = if f == Finger::Thumb {
        ["Metacarpal", "Proximal", "Distal"]
    } else {
        ["Proximal", "Intermediate", "Distal"]
    };
    let f = match f {
        Finger::Thumb => "Thumb",
        Finger::Index => "Index",
        Finger::Middle => "Middle",
        Finger::Ring => "Ring",
        Finger::Little => "Little",
    };
    format!("{}{f}{}", if left { "left" } else { "right" }, segs[seg])
}

fn unreal_name(f: Finger, seg: usize, left: bool) -> String {
    format!(
        "{}_0{}_{}",
        f.as_str().replace("little", "pinky"),
        seg + 1,
        if left { "l" } else { "r" }
    )
}

const SCHEMES: [(&str, Namer); 4] = [
    ("Mixamo", mixamo_name),
    ("Rigify", rigify_name),
    ("VRM", vrm_name),
    ("Unreal", unreal_name),
];

/// `common::MIXAMO` with three joints on each finger of both hands (T-pose, palms down; the
/// fingers along the arm, the thumb forward and out), named by `name`.
fn with_fingers(name: Namer, twisted: bool) -> Skeleton {
    let mut list: Vec<(String, Option<usize>, [f32; 3])> = common::MIXAMO
        .iter()
        .map(|&(n, p, x)| (n.to_string(), p, x))
        .collect();
    for (left, hand) in [(true, 9usize), (false, 13)] {
        let sx = if left { 1.0 } else { -1.0 };
        let h = Vec3::from(common::MIXAMO[hand].2);
        for f in Finger::ALL {
            let (base, step) = match f {
                Finger::Thumb => (Vec3::new(0.02, -0.01, 0.035), Vec3::new(0.02, 0.0, 0.018)),
                Finger::Index => (Vec3::new(0.09, 0.0, 0.03), Vec3::new(0.03, 0.0, 0.0)),
                Finger::Middle => (Vec3::new(0.095, 0.0, 0.01), Vec3::new(0.032, 0.0, 0.0)),
                Finger::Ring => (Vec3::new(0.09, 0.0, -0.01), Vec3::new(0.03, 0.0, 0.0)),
                Finger::Little => (Vec3::new(0.08, 0.0, -0.03), Vec3::new(0.025, 0.0, 0.0)),
            };
            let mut parent = hand;
            for seg in 0..3 {
                let p = h + base + step * seg as f32;
                list.push((name(f, seg, left), Some(parent), [sx * p.x, p.y, p.z]));
                parent = list.len() - 1;
            }
        }
    }
    common::build(&list, twisted)
}

fn pos(p: &Pose, j: usize) -> Vec3 {
    p.world[j].w_axis.truncate()
}

#[test]
fn finger_joints_are_found_by_their_names_in_every_scheme() {
    for (scheme, name) in SCHEMES {
        let s = with_fingers(name, false);
        let m = RoleMap::detect(&s);
        assert_eq!(m.fingers().count(), 30, "{scheme}");
        for left in [true, false] {
            for f in Finger::ALL {
                let chain = m.fingers().chain(left, f);
                let names: Vec<String> = (0..3).map(|k| name(f, k, left)).collect();
                let found: Vec<&str> = chain.iter().map(|&j| s.joints[j].name.as_str()).collect();
                assert_eq!(found, names, "{scheme} {f:?}");
            }
        }
        // The finger names take no body role.
        let hand = m.get(H::LeftHand).unwrap();
        assert_eq!(s.joints[hand].name, "mixamorig:LeftHand", "{scheme}");
    }
    assert_eq!(RoleMap::detect(&common::mixamo(false)).fingers().count(), 0);
}

/// The angle between a finger's first and second bones (rad): the curl of its middle joint.
fn middle_curl(s: &Skeleton, p: &Pose, chain: &[usize]) -> f32 {
    let _ = s;
    let a = pos(p, chain[1]) - pos(p, chain[0]);
    let b = pos(p, chain[2]) - pos(p, chain[1]);
    a.angle_between(b)
}

#[test]
fn the_arm_motions_curl_the_fingers_toward_the_palm() {
    for twisted in [false, true] {
        let s = with_fingers(mixamo_name, twisted);
        let rig = HulaRig::from_skeleton(&s).unwrap();
        let m = rig.roles().clone();
        let mut pose = Pose::rest(&s);
        let spec = |arms| StepSpec {
            arms,
            ..StepSpec::new(StepKind::Kao)
        };
        let beat = spec(ArmMotion::Pua).beat_s();
        // (motion, count, curl wanted at each joint (rad))
        for (arms, count, want) in [
            (ArmMotion::Pua, 0.5, 0.5),
            (ArmMotion::Lani, 2.0, 0.05),
            (ArmMotion::Hips, 0.5, 0.3),
            (ArmMotion::Mauna, 2.5, 0.05),
        ] {
            rig.pose_at(&s, &spec(arms), count * beat, &mut pose);
            for left in [true, false] {
                // The palm's normal: the knuckle line (index to little) across the finger.
                let line = pos(&pose, m.fingers().chain(left, Finger::Little)[0])
                    - pos(&pose, m.fingers().chain(left, Finger::Index)[0]);
                for f in [Finger::Index, Finger::Middle, Finger::Ring, Finger::Little] {
                    let chain = m.fingers().chain(left, f);
                    let curl = middle_curl(&s, &pose, &chain);
                    assert!(
                        (curl - want).abs() < 0.01,
                        "twisted {twisted} {arms:?} {f:?} left {left}: {curl} rad, want {want}"
                    );
                    let first = pos(&pose, chain[1]) - pos(&pose, chain[0]);
                    let palm = line.cross(first) * if left { 1.0 } else { -1.0 };
                    let second = pos(&pose, chain[2]) - pos(&pose, chain[1]);
                    assert!(
                        second.dot(palm) > 0.0,
                        "{arms:?} {f:?}: curls toward the back"
                    );
                }
                let thumb = middle_curl(&s, &pose, &m.fingers().chain(left, Finger::Thumb));
                assert!((thumb - 0.5 * want).abs() < 0.01, "{arms:?} thumb {thumb}");
            }
        }
        // The ready arms leave the fingers as they are at rest (the steps' old pose).
        rig.pose_at(&s, &spec(ArmMotion::Ready), 0.3, &mut pose);
        let rest = s.rest_locals();
        for f in Finger::ALL {
            for j in m.fingers().chain(true, f) {
                assert_eq!(pose.local[j], rest[j]);
            }
        }
    }
}

#[test]
fn fingers_move_the_same_on_any_joint_orientation_and_loop() {
    let plain = with_fingers(rigify_name, false);
    let twisted = with_fingers(rigify_name, true);
    let (rp, rt) = (
        HulaRig::from_skeleton(&plain).unwrap(),
        HulaRig::from_skeleton(&twisted).unwrap(),
    );
    let m = rp.roles().clone();
    let (mut pp, mut pt) = (Pose::rest(&plain), Pose::rest(&twisted));
    let mut worst = 0.0f32;
    for arms in ArmMotion::ALL {
        let spec = StepSpec {
            arms,
            ..StepSpec::new(StepKind::Hela)
        };
        for i in 0..=16 {
            let t = spec.period_s() * i as f32 / 16.0;
            rp.pose_at(&plain, &spec, t, &mut pp);
            rt.pose_at(&twisted, &spec, t, &mut pt);
            for left in [true, false] {
                for f in Finger::ALL {
                    let c = m.fingers().chain(left, f);
                    for w in c.windows(2) {
                        let a = (pos(&pp, w[1]) - pos(&pp, w[0]))
                            .angle_between(pos(&pt, w[1]) - pos(&pt, w[0]))
                            .to_degrees();
                        worst = worst.max(a);
                        assert!(a < 5.0, "{arms:?} t {t} {f:?}: {a}°");
                    }
                }
            }
        }
        // The loop closes: the fingers at the period are where they were at 0.
        let mut end = Pose::rest(&plain);
        rp.pose_at(&plain, &spec, 0.0, &mut pp);
        rp.pose_at(&plain, &spec, spec.period_s(), &mut end);
        for j in 0..plain.len() {
            assert!(
                pos(&pp, j).abs_diff_eq(pos(&end, j), 1e-4),
                "{arms:?} joint {}",
                plain.joints[j].name
            );
        }
    }
    println!("largest finger bone direction difference, twisted vs plain: {worst:.3}°");
}
