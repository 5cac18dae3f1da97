//! The project's motion source: the steps (v2 files unchanged), a clip retargeted from a BVH
//! motion capture or another humanoid's glTF onto the avatar, and the errors that leave a
//! scene as it was.

use std::path::{Path, PathBuf};

use anim::{BvhUnits, ChannelValues, HumanoidRole, MotionFile, Pose};
use body_capsules::{Avatar, Preset};
use project::{Applied, MotionSource, Project, Scene, SceneError};

fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../anim/tests/fixtures")
        .join(name)
}

fn coarse() -> Project {
    let mut p = Project::default();
    p.simulation.mesh.spacing_m = 0.05;
    p.simulation.mesh.render_subdivisions = 1;
    p
}

fn bvh_source() -> MotionSource {
    MotionSource::Retargeted {
        path: fixture("step_cm.bvh"),
        clip: String::new(),
        units: BvhUnits::Auto,
    }
}

#[test]
fn a_project_dancing_the_steps_saves_and_loads_as_before() {
    let p = Project::default();
    assert_eq!(p.motion.source, MotionSource::Steps);
    let text = p.to_ron_string().unwrap();
    assert!(!text.contains("source"), "a steps project writes no source");
    assert_eq!(Project::from_ron_str(&text, "test").unwrap(), p);
    // a retargeted clip is written and read back
    let mut q = p.clone();
    q.motion.source = MotionSource::Retargeted {
        path: "motion/step.bvh".into(),
        clip: "step".into(),
        units: BvhUnits::Centimetres,
    };
    let text = q.to_ron_string().unwrap();
    assert!(
        text.contains("Retargeted") && text.contains("motion/step.bvh"),
        "{text}"
    );
    assert_eq!(Project::from_ron_str(&text, "test").unwrap(), q);
}

/// Joint positions of `avatar` posed by `clip` at time `t`.
fn posed(avatar: &Avatar, clip: &anim::Clip, t: f32) -> Vec<glam::Vec3> {
    let mut pose = Pose::rest(&avatar.skeleton);
    clip.sample(t, &mut pose.local);
    pose.update_world(&avatar.skeleton);
    (0..avatar.skeleton.len())
        .map(|j| pose.joint_position(j))
        .collect()
}

/// Planted feet of `clip` on `avatar`: the worst height off the rest ankle height over the
/// frames where `planted(foot, frame)` says so; and the largest turn of a joint between keys.
fn feet_and_turns(
    avatar: &Avatar,
    clip: &anim::Clip,
    planted: &dyn Fn(HumanoidRole, usize) -> bool,
) -> (f32, f32) {
    let roles = avatar.humanoid_roles().unwrap();
    let rest = avatar.skeleton.rest_world();
    let times = clip.channels[0].times.clone();
    let mut worst = 0.0f32;
    for (k, &t) in times.iter().enumerate() {
        let p = posed(avatar, clip, t);
        for foot in [HumanoidRole::LeftFoot, HumanoidRole::RightFoot] {
            if planted(foot, k) {
                let j = roles.get(foot).unwrap();
                let floor = rest[roles.get(HumanoidRole::LeftFoot).unwrap()]
                    .w_axis
                    .y
                    .min(rest[roles.get(HumanoidRole::RightFoot).unwrap()].w_axis.y);
                worst = worst.max((p[j].y - floor).abs());
            }
        }
    }
    let mut turn = 0.0f32;
    for c in &clip.channels {
        if let ChannelValues::Rotation(q) = &c.values {
            for w in q.windows(2) {
                turn = turn.max(w[0].angle_between(w[1]).to_degrees());
            }
        }
    }
    (worst, turn)
}

#[test]
fn a_bvh_clip_on_parametric_avatars_of_other_heights_keeps_the_planted_foot_on_the_floor() {
    let motion = MotionFile::load(fixture("step_m.bvh"), BvhUnits::Auto).unwrap();
    for preset in [Preset::Child, Preset::Average, Preset::FullFigured] {
        let avatar = Avatar::from_measurements(&preset.measurements()).unwrap();
        let roles = avatar.humanoid_roles().unwrap().clone();
        let clip = motion.retargeted("", &avatar.skeleton, &roles).unwrap();
        // the fixture's left foot is planted throughout
        let (worst, turn) = feet_and_turns(&avatar, &clip, &|f, _| f == HumanoidRole::LeftFoot);
        println!("{preset:?}: planted foot within {worst} m of the floor, largest turn {turn}°");
        assert!(
            worst < 0.01,
            "{preset:?}: planted foot {worst} m off the floor"
        );
        assert!(
            turn < 30.0,
            "{preset:?}: a joint turns {turn}° between keys"
        );
    }
}

#[test]
fn shared_sample_clips_retarget_onto_the_parametric_avatar_with_planted_feet() {
    // (its Walking is danced in place, the feet sliding back: no foot is planted in the world)
    for clip_name in ["Idle", "Dance", "Wave"] {
        let Some(file) = shared_samples::gltf_sample("RobotExpressive/RobotExpressive.glb") else {
            return;
        };
        let motion = MotionFile::load(&file, BvhUnits::Auto).unwrap();
        let avatar = Avatar::from_measurements(&Preset::Average.measurements()).unwrap();
        let roles = avatar.humanoid_roles().unwrap().clone();
        let clip = motion
            .retargeted(clip_name, &avatar.skeleton, &roles)
            .unwrap();
        // which source feet are planted, measured on the source itself as the retarget does:
        // within 1 cm of the lowest ankle and slower than 0.2 m/s, on the avatar's scale
        let leg = |s: &anim::Skeleton, r: &anim::RoleMap| {
            let w = s.rest_world();
            let p = |role| w[r.get(role).unwrap()].w_axis.truncate();
            p(HumanoidRole::LeftUpperLeg).distance(p(HumanoidRole::LeftLowerLeg))
                + p(HumanoidRole::LeftLowerLeg).distance(p(HumanoidRole::LeftFoot))
        };
        let scale = leg(&avatar.skeleton, &roles) / leg(&motion.skeleton, &motion.roles);
        let src = motion.clip(clip_name).unwrap();
        let mut pose = Pose::rest(&motion.skeleton);
        let times = clip.channels[0].times.clone();
        let feet: Vec<[glam::Vec3; 2]> = times
            .iter()
            .map(|&t| {
                pose.reset_to_rest(&motion.skeleton);
                src.sample(t, &mut pose.local);
                pose.update_world(&motion.skeleton);
                [HumanoidRole::LeftFoot, HumanoidRole::RightFoot]
                    .map(|r| pose.joint_position(motion.roles.get(r).unwrap()) * scale)
            })
            .collect();
        let floor = feet
            .iter()
            .flatten()
            .map(|p| p.y)
            .fold(f32::INFINITY, f32::min);
        let dt = times[1] - times[0];
        let planted = |f: HumanoidRole, k: usize| {
            let i = usize::from(f == HumanoidRole::RightFoot);
            let next = if k + 1 < feet.len() { k + 1 } else { k - 1 };
            let speed = (feet[next][i] - feet[k][i]).with_y(0.0).length() / dt;
            feet[k][i].y - floor < 0.01 && speed < 0.2
        };
        let n_planted = (0..times.len())
            .filter(|&k| planted(HumanoidRole::LeftFoot, k) || planted(HumanoidRole::RightFoot, k))
            .count();
        assert!(n_planted > 0, "{clip_name}: no key with a planted foot");
        let (worst, turn) = feet_and_turns(&avatar, &clip, &planted);
        println!(
            "RobotExpressive {clip_name} on the average avatar: {n_planted} of {} keys with a planted \
         foot, within {worst} m of the floor; largest turn between keys {turn}°",
            times.len()
        );
        assert!(
            worst < 0.01,
            "{clip_name}: planted foot {worst} m off the floor"
        );
        assert!(
            turn < 180.0,
            "{clip_name}: a joint turns {turn}° between keys"
        );
    }
}

#[test]
fn a_project_with_a_retargeted_bvh_clip_simulates_cleanly_and_moves_the_capsules() {
    let mut p = coarse();
    p.motion.source = bvh_source();
    let mut s = Scene::build(&p, Path::new(".")).unwrap();
    let caps0: Vec<_> = s.capsules().to_vec();
    let mut moved = 0.0f64;
    for _ in 0..30 {
        let m = s.step_frame();
        assert!(m.finite);
        assert!(
            m.max_penetration_m < 0.01,
            "penetration {}",
            m.max_penetration_m
        );
    }
    for (a, b) in caps0.iter().zip(s.capsules()) {
        moved = moved.max((a.a - b.a).length()).max((a.b - b.b).length());
    }
    // half a second in, the right leg is lifting: its capsules have moved by centimetres
    assert!(moved > 0.02, "capsules moved only {moved} m");
    assert!((s.time() - 0.5).abs() < 1e-9);
}

#[test]
fn a_missing_or_broken_motion_file_is_an_error_and_the_scene_stays() {
    let mut p = coarse();
    p.motion.source = MotionSource::Retargeted {
        path: "motion/absent.bvh".into(),
        clip: String::new(),
        units: BvhUnits::Auto,
    };
    match Scene::build(&p, Path::new("/nonexistent-hula")) {
        Err(e @ SceneError::MotionClip { .. }) => {
            let msg = e.to_string();
            assert!(
                msg.contains("absent.bvh") && msg.starts_with("motion.source"),
                "{msg}"
            );
        }
        Err(e) => panic!("unexpected error {e}"),
        Ok(_) => panic!("built without its motion"),
    }
    // a live change to a broken file fails and leaves the scene dancing the steps
    let dir = std::env::temp_dir().join(format!("hula-motion-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let broken = dir.join("broken.bvh");
    let text = std::fs::read_to_string(fixture("step_cm.bvh")).unwrap();
    std::fs::write(&broken, text.replacen("Zrotation", "Qrotation", 1)).unwrap();
    let before = coarse();
    let mut s = Scene::build(&before, &dir).unwrap();
    let mut after = before.clone();
    after.motion.source = MotionSource::Retargeted {
        path: "broken.bvh".into(),
        clip: String::new(),
        units: BvhUnits::Auto,
    };
    let change = project::ProjectChange::between(&before, &after);
    assert!(change.dance);
    let e = s.apply_change(&after, &change).unwrap_err().to_string();
    assert!(
        e.contains("broken.bvh") && e.contains("unknown channel \"Qrotation\""),
        "{e}"
    );
    assert_eq!(s.project(), &before);
    // and a good one applies live
    after.motion.source = bvh_source();
    let change = project::ProjectChange::between(&before, &after);
    assert!(matches!(
        s.apply_change(&after, &change),
        Ok(Applied::Live { motion: true, .. })
    ));
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn the_parametric_avatar_has_no_clip_of_its_own() {
    let mut p = coarse();
    p.motion.source = MotionSource::AvatarClip {
        clip: "Walk".into(),
    };
    let e = Scene::build(&p, Path::new("."))
        .err()
        .expect("refused")
        .to_string();
    assert!(
        e.contains("parametric avatar") && e.contains("no clips"),
        "{e}"
    );
}

#[test]
fn a_clip_plays_as_a_sequence_of_its_length_and_loops() {
    let mut p = coarse();
    p.motion.source = bvh_source();
    let s = Scene::build(&p, Path::new(".")).unwrap();
    let d = s.dancer().player.duration_s().expect("a sequence");
    assert!((d - 44.0 * 0.033333).abs() < 1e-4, "one pass {d} s");
    assert!(s.dancer().player.looping());
}

#[test]
fn a_shared_avatar_plays_its_own_clip() {
    let Some(file) = shared_samples::gltf_sample("CesiumMan/CesiumMan.glb") else {
        return;
    };
    let mut p = coarse();
    p.avatar = project::AvatarChoice::Gltf { path: file.clone() };
    p.motion.source = MotionSource::AvatarClip {
        clip: String::new(),
    };
    let mut s = Scene::build(&p, Path::new(".")).unwrap();
    let own = MotionFile::load(&file, BvhUnits::Auto).unwrap();
    let length = own.clip("").unwrap().duration();
    let d = s.dancer().player.duration_s().unwrap();
    assert!(
        (d - length).abs() < 1e-6,
        "plays {d} s of a {length} s clip"
    );
    for _ in 0..15 {
        assert!(s.step_frame().finite);
    }
    // an unknown clip name is refused, naming the clips there are
    p.motion.source = MotionSource::AvatarClip {
        clip: "Hula".into(),
    };
    let e = Scene::build(&p, Path::new("."))
        .err()
        .expect("refused")
        .to_string();
    assert!(e.contains("no clip \"Hula\""), "{e}");
}
