//! Procedural hula steps: loop continuity, hip amplitudes, bent knees, on skeletons with any
//! rest orientation.

mod common;

use anim::HulaRig;
use anim::{GltfAnimAsset, HumanoidRole, Pose, PoseMotion, Skeleton, map_roles};
use anim::{MIN_KNEE_FLEXION_DEG, StepKind, StepSpec};
use glam::{Mat4, Vec3};

/// Stated knee flexion range over every step (deg).
const KNEE_RANGE_DEG: (f32, f32) = (MIN_KNEE_FLEXION_DEG - 0.5, 70.0);

fn skeletons() -> Vec<(String, Skeleton)> {
    let mut v = vec![
        ("mixamo".to_string(), common::mixamo(false)),
        ("mixamo-twisted".to_string(), common::mixamo(true)),
    ];
    match shared_samples::gltf_samples() {
        Some(d) => {
            for f in [
                "RiggedFigure/RiggedFigure.glb",
                "CesiumMan/CesiumMan.glb",
                "RobotExpressive/RobotExpressive.glb",
            ] {
                let a = GltfAnimAsset::load(d.join(f)).unwrap();
                v.push((f.to_string(), a.skins[0].skeleton.clone()));
            }
        }
        None => println!("(the mixamo skeletons only)"),
    }
    v
}

fn close(a: &Mat4, b: &Mat4, tol: f32) -> bool {
    let s = a.to_cols_array().iter().fold(1.0f32, |m, x| m.max(x.abs()));
    a.abs_diff_eq(*b, tol * s)
}

#[test]
fn the_twisted_rig_has_the_same_rest_positions() {
    let a = common::mixamo(false).rest_world();
    let b = common::mixamo(true).rest_world();
    for (x, y) in a.iter().zip(&b) {
        assert!(x.w_axis.truncate().abs_diff_eq(y.w_axis.truncate(), 1e-5));
    }
}

#[test]
fn every_step_loops_without_a_jump() {
    for (name, s) in skeletons() {
        let rig = HulaRig::from_skeleton(&s).unwrap_or_else(|e| panic!("{name}: {e}"));
        for kind in StepKind::ALL {
            let spec = StepSpec::new(kind);
            let clip = rig.bake(&s, &spec).unwrap();
            assert!((clip.end_s - spec.period_s()).abs() < 1e-6);
            let mut a = PoseMotion::rest(&s);
            let mut b = PoseMotion::rest(&s);
            a.sample_clip(&s, &clip, 0.0);
            b.sample_clip(&s, &clip, spec.period_s());
            let vmax = a
                .world_dot
                .iter()
                .map(|m| m.w_axis.truncate().length())
                .fold(0.0f32, f32::max);
            assert!(vmax.is_finite());
            for j in 0..s.len() {
                assert!(
                    close(&a.world[j], &b.world[j], 1e-4),
                    "{name} {kind:?} joint {j} pose"
                );
                assert!(
                    a.world_dot[j].abs_diff_eq(b.world_dot[j], 1e-3 * (1.0 + vmax)),
                    "{name} {kind:?} joint {j} velocity {:?} vs {:?}",
                    a.world_dot[j],
                    b.world_dot[j]
                );
            }
            // And nothing jumps inside the cycle: no joint moves 5 % of the body height in 1/100
            // cycle (1/400 for the turning steps, whose half turns in 2 counts carry the hands
            // 7 cm in 1/100 cycle; a jump would not shrink with the finer sampling).
            let turns = matches!(kind, StepKind::Kaapuni | StepKind::Huli);
            let n = if turns { 400 } else { 100 };
            let mut prev = a.world.clone();
            for i in 1..=n {
                a.sample_clip(&s, &clip, spec.period_s() * i as f32 / n as f32);
                for (j, (now, before)) in a.world.iter().zip(&prev).enumerate() {
                    let d = (now.w_axis - before.w_axis).truncate().length();
                    assert!(
                        d < 0.05 * height(&s),
                        "{name} {kind:?} joint {j} jumps {d} at {i}"
                    );
                }
                prev.clone_from(&a.world);
            }
        }
    }
}

fn height(s: &Skeleton) -> f32 {
    let w = s.rest_world();
    let (lo, hi) = w.iter().fold((f32::MAX, f32::MIN), |(l, h), m| {
        (l.min(m.w_axis.y), h.max(m.w_axis.y))
    });
    hi - lo
}

/// Velocities from the clip agree with finite differences of positions (the capsules use them).
#[test]
fn step_velocities_match_finite_differences() {
    let s = common::mixamo(true);
    let rig = HulaRig::from_skeleton(&s).unwrap();
    let spec = StepSpec::new(StepKind::Kaholo);
    let clip = rig.bake(&s, &spec).unwrap();
    let (mut m, mut p, mut q) = (
        PoseMotion::rest(&s),
        PoseMotion::rest(&s),
        PoseMotion::rest(&s),
    );
    let h = 1e-3;
    for t in [0.1f32, 0.77, 2.3, 4.1] {
        m.sample_clip(&s, &clip, t);
        p.sample_clip(&s, &clip, t + h);
        q.sample_clip(&s, &clip, t - h);
        for j in 0..s.len() {
            let x = Vec3::new(5.0, -3.0, 2.0); // a point in the joint's (cm-scaled) space
            let fd = (p.point_position(j, x) - q.point_position(j, x)) / (2.0 * h);
            let v = m.point_velocity(j, x);
            assert!(
                fd.abs_diff_eq(v, 0.01 + 0.01 * fd.length()),
                "t {t} joint {j}: {fd:?} vs {v:?}"
            );
        }
    }
}

/// The hips' scene-space track: kāholo and ka'o sway by the stated amplitude.
#[test]
fn hips_sway_by_the_stated_amplitude() {
    for (name, s) in skeletons() {
        let roles = map_roles(&s).unwrap();
        let rig = HulaRig::new(&s, &roles).unwrap();
        let hips = rig.pelvis_joint();
        let rest = s.rest_world()[hips].w_axis.truncate();
        let (left, _, _) = rig.body_axes();
        for (kind, amp) in [
            (StepKind::Kao, 0.04),
            (StepKind::Kaholo, 0.05),
            (StepKind::Kao, 0.06),
        ] {
            let spec = StepSpec {
                amplitude: amp,
                ..StepSpec::new(kind)
            };
            let clip = rig.bake(&s, &spec).unwrap();
            let mut pose = Pose::rest(&s);
            let (mut lo, mut hi) = (f32::MAX, f32::MIN);
            let n = 800;
            for i in 0..n {
                let t = spec.period_s() * i as f32 / n as f32;
                pose.reset_to_rest(&s);
                clip.sample(t, &mut pose.local);
                pose.update_world(&s);
                let hp = pose.world[hips].w_axis.truncate() - rest;
                let pat = spec.sample(t);
                // The joint follows the pattern (travel + sway, stance sink) in scene space.
                let want = rig.body_to_world(pat.pelvis_offset) - Vec3::Y * rig.stance_drop_m();
                assert!(
                    hp.abs_diff_eq(want, 2e-3),
                    "{name} {kind:?} t {t}: {hp:?} vs {want:?}"
                );
                // Lateral sway about the travel centre.
                let travel = pat.pelvis_offset.x - pat.sway;
                let sway = hp.dot(left) - travel;
                lo = lo.min(sway);
                hi = hi.max(sway);
            }
            match kind {
                StepKind::Kao => {
                    assert!(
                        (hi - amp).abs() < 0.03 * amp && (lo + amp).abs() < 0.03 * amp,
                        "{name} ka'o {lo} {hi}"
                    );
                }
                _ => {
                    // Toward the stepping side on each count, both directions in a cycle.
                    assert!(
                        (hi - amp).abs() < 0.03 * amp && (lo + amp).abs() < 0.03 * amp,
                        "{name} kāholo {lo} {hi}"
                    );
                }
            }
        }
    }
}

#[test]
fn knees_stay_bent_and_hips_carry_the_motion() {
    for (name, s) in skeletons() {
        let rig = HulaRig::from_skeleton(&s).unwrap();
        let roles = rig.roles().clone();
        let head = roles.get(HumanoidRole::Head);
        for kind in StepKind::ALL {
            let spec = StepSpec::new(kind);
            let clip = rig.bake(&s, &spec).unwrap();
            let mut pose = Pose::rest(&s);
            let (mut kmin, mut kmax) = (f32::MAX, f32::MIN);
            let mut hips_path = 0.0;
            let mut head_rot = 0.0f32;
            let mut pelvis_rot = 0.0f32;
            let mut prev: Option<(Vec3, Mat4)> = None;
            let rest = s.rest_world();
            for i in 0..=400 {
                let t = spec.period_s() * i as f32 / 400.0;
                pose.reset_to_rest(&s);
                clip.sample(t, &mut pose.local);
                pose.update_world(&s);
                for f in rig.knee_flexion_deg(&pose.world) {
                    kmin = kmin.min(f);
                    kmax = kmax.max(f);
                }
                let hp = pose.world[rig.pelvis_joint()].w_axis.truncate();
                if let Some((p, _)) = prev {
                    hips_path += (hp - p).length();
                }
                prev = Some((hp, pose.world[rig.pelvis_joint()]));
                let rot_angle = |j: usize| {
                    let (_, a, _) = pose.world[j].to_scale_rotation_translation();
                    let (_, b, _) = rest[j].to_scale_rotation_translation();
                    (a * b.inverse())
                        .to_axis_angle()
                        .1
                        .min(std::f32::consts::TAU - (a * b.inverse()).to_axis_angle().1)
                };
                pelvis_rot = pelvis_rot.max(rot_angle(rig.pelvis_joint()));
                if let Some(h) = head {
                    head_rot = head_rot.max(rot_angle(h));
                }
            }
            println!(
                "{name} {kind:?}: knee flexion {kmin:.1}..{kmax:.1} deg, hips path {hips_path:.3} m"
            );
            assert!(
                kmin >= KNEE_RANGE_DEG.0 && kmax <= KNEE_RANGE_DEG.1,
                "{name} {kind:?}: knees {kmin}..{kmax}"
            );
            assert!(
                hips_path > 0.05 * height(&s) / 1.7,
                "{name} {kind:?}: hips barely move"
            );
            if head.is_some() {
                assert!(
                    head_rot <= pelvis_rot + 1e-3,
                    "{name} {kind:?}: the head turns more than the pelvis"
                );
            }
        }
    }
}

#[test]
fn the_fox_and_two_bone_models_cannot_dance() {
    let Some(d) = shared_samples::gltf_samples() else {
        return;
    };
    for f in [
        "Fox/Fox.glb",
        "SimpleSkin/SimpleSkin.gltf",
        "RiggedSimple/RiggedSimple.glb",
    ] {
        let a = GltfAnimAsset::load(d.join(f)).unwrap();
        let e = HulaRig::from_skeleton(&a.skins[0].skeleton).unwrap_err();
        println!("{f}: {e}");
        assert!(e.to_string().contains("humanoid"), "{f}: {e}");
    }
}
