//! Loads every skinned glTF in ../shared/gltf-samples and checks it against the file itself.

use std::path::Path;

use anim::{ChannelValues, GltfAnimAsset, HumanoidRole, Pose, RoleMap, Transform, map_roles};
use glam::Mat4;

const FILES: [&str; 6] = [
    "SimpleSkin/SimpleSkin.gltf",
    "RiggedSimple/RiggedSimple.glb",
    "RiggedFigure/RiggedFigure.glb",
    "CesiumMan/CesiumMan.glb",
    "Fox/Fox.glb",
    "RobotExpressive/RobotExpressive.glb",
];

/// The JSON part of a .gltf or .glb, parsed independently of the gltf crate.
fn raw_json(path: &Path) -> serde_json::Value {
    let bytes = std::fs::read(path).unwrap();
    let json = if bytes.starts_with(b"glTF") {
        let len = u32::from_le_bytes(bytes[12..16].try_into().unwrap()) as usize;
        &bytes[20..20 + len]
    } else {
        &bytes[..]
    };
    serde_json::from_slice(json).unwrap()
}

fn load_all() -> Option<Vec<(String, GltfAnimAsset, serde_json::Value)>> {
    let dir = shared_samples::gltf_samples()?;
    Some(
        FILES
            .iter()
            .map(|f| {
                let p = dir.join(f);
                let a = GltfAnimAsset::load(&p).unwrap_or_else(|e| panic!("{f}: {e}"));
                (f.to_string(), a, raw_json(&p))
            })
            .collect(),
    )
}

#[test]
fn skins_and_animations_match_the_files() {
    let Some(all) = load_all() else { return };
    for (f, a, j) in &all {
        let skins = j["skins"].as_array().unwrap();
        assert_eq!(a.skins.len(), skins.len(), "{f}");
        for (s, js) in a.skins.iter().zip(skins) {
            assert_eq!(
                s.skeleton.len(),
                js["joints"].as_array().unwrap().len(),
                "{f}"
            );
            assert_eq!(s.name.as_deref(), js["name"].as_str(), "{f}");
        }
        let anims = j["animations"]
            .as_array()
            .map(|v| v.as_slice())
            .unwrap_or(&[]);
        assert_eq!(a.animations.len(), anims.len(), "{f}");
        for (an, ja) in a.animations.iter().zip(anims) {
            assert_eq!(an.name.as_deref(), ja["name"].as_str(), "{f}");
            // Declared span: min/max of the input accessors (required by the spec).
            let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
            for s in ja["samplers"].as_array().unwrap() {
                let acc = &j["accessors"][s["input"].as_u64().unwrap() as usize];
                lo = lo.min(acc["min"][0].as_f64().unwrap());
                hi = hi.max(acc["max"][0].as_f64().unwrap());
            }
            assert!(
                (an.start_s as f64 - lo).abs() < 1e-6,
                "{f}: start {} vs {lo}",
                an.start_s
            );
            assert!(
                (an.end_s as f64 - hi).abs() < 1e-6,
                "{f}: end {} vs {hi}",
                an.end_s
            );
        }
    }
    // Facts stated in the samples' READMEs.
    let by = |name: &str| &all.iter().find(|(f, _, _)| f.contains(name)).unwrap().1;
    assert_eq!(by("RiggedFigure").skins[0].skeleton.len(), 19);
    assert_eq!(by("CesiumMan").skins[0].skeleton.len(), 19);
    assert_eq!(by("Fox").skins[0].skeleton.len(), 24);
    let fox: Vec<_> = by("Fox")
        .animations
        .iter()
        .map(|a| a.name.clone().unwrap())
        .collect();
    assert_eq!(fox, ["Survey", "Walk", "Run"]);
    let robot = by("RobotExpressive");
    assert_eq!(robot.skins.len(), 4);
    assert_eq!(robot.skins[0].skeleton.len(), 43);
    assert_eq!(robot.animations.len(), 14);
    let dance = &robot.animations[robot.animation_index("Dance").unwrap()];
    assert!((dance.duration() - 3.33).abs() < 0.01);
    assert!((by("RiggedSimple").animations[0].start_s - 0.0417).abs() < 1e-3);
}

/// Node local matrix at key index `k` of every channel on it (None when some channel on the node
/// has no key at exactly time `t`).
fn keyed_local(a: &GltfAnimAsset, anim: usize, node: usize, t: f32) -> Option<Mat4> {
    let chans: Vec<_> = a.animations[anim]
        .channels
        .iter()
        .filter(|c| c.target == node)
        .collect();
    if chans.is_empty() {
        return Some(a.nodes[node].local);
    }
    let mut tr = Transform::from_mat4(a.nodes[node].local);
    for c in chans {
        let k = c.times.iter().position(|&x| (x - t).abs() < 1e-7)?;
        let cubic = c.interpolation == anim::Interpolation::CubicSpline;
        let i = if cubic { 3 * k + 1 } else { k };
        match &c.values {
            ChannelValues::Translation(v) => tr.translation = v[i],
            ChannelValues::Rotation(v) => tr.rotation = v[i].normalize(),
            ChannelValues::Scale(v) => tr.scale = v[i],
        }
    }
    Some(tr.to_mat4())
}

fn keyed_world(a: &GltfAnimAsset, anim: usize, node: usize, t: f32) -> Option<Mat4> {
    let mut m = Mat4::IDENTITY;
    let mut k = Some(node);
    while let Some(n) = k {
        m = keyed_local(a, anim, n, t)? * m;
        k = a.nodes[n].parent;
    }
    Some(m)
}

#[test]
fn sampled_world_transforms_equal_keyed_values() {
    let Some(all) = load_all() else { return };
    for (f, a, _) in &all {
        for ai in 0..a.animations.len() {
            for si in 0..a.skins.len() {
                let skin = &a.skins[si];
                let clip = a.clip(ai, si).unwrap();
                let mut pose = Pose::rest(&skin.skeleton);
                let times = &a.animations[ai].channels[0].times;
                let step = (times.len() / 6).max(1);
                let mut checked = 0;
                for &t in times.iter().step_by(step) {
                    pose.reset_to_rest(&skin.skeleton);
                    clip.sample(t, &mut pose.local);
                    pose.update_world(&skin.skeleton);
                    for (j, &node) in skin.joint_nodes.iter().enumerate() {
                        let Some(want) = keyed_world(a, ai, node, t) else {
                            continue;
                        };
                        let got = pose.world[j];
                        let scale = want
                            .to_cols_array()
                            .iter()
                            .fold(1.0f32, |m, x| m.max(x.abs()));
                        assert!(
                            got.abs_diff_eq(want, 1e-5 * scale),
                            "{f} anim {ai} skin {si} joint {j} t {t}: {got:?} vs {want:?}"
                        );
                        checked += 1;
                    }
                }
                assert!(checked > 0, "{f}: nothing checked");
            }
        }
    }
}

fn role_name(a: &GltfAnimAsset, m: &RoleMap, r: HumanoidRole) -> String {
    m.get(r)
        .map(|j| a.skins[0].skeleton.label(j))
        .unwrap_or_else(|| "-".into())
}

#[test]
fn humanoid_roles_on_the_samples() {
    let Some(all) = load_all() else { return };
    for (f, a, _) in &all {
        let s = &a.skins[0].skeleton;
        let m = RoleMap::detect(s);
        let desc: Vec<String> = HumanoidRole::ALL
            .iter()
            .map(|&r| format!("{}={}", r.as_str(), role_name(a, &m, r)))
            .collect();
        println!("{f}: {}", desc.join(" "));
        let ok = map_roles(s);
        match f.as_str() {
            f if f.contains("RiggedFigure")
                || f.contains("CesiumMan")
                || f.contains("RobotExpressive") =>
            {
                let m = ok.unwrap_or_else(|e| panic!("{f}: {e}"));
                let w = s.rest_world();
                let p = |r| w[m.get(r).unwrap()].w_axis.truncate();
                use HumanoidRole::*;
                // Left is +x for a figure facing +z (CesiumMan faces +x: left is -z); knees
                // between hips and feet, head above hips.
                if f.contains("CesiumMan") {
                    assert!(p(LeftFoot).z < p(RightFoot).z, "{f}");
                } else {
                    assert!(p(LeftFoot).x > p(RightFoot).x, "{f}");
                }
                assert!(
                    (p(LeftUpperArm) - p(RightUpperArm)).dot(p(LeftFoot) - p(RightFoot)) > 0.0,
                    "{f}"
                );
                for (u, l, ft) in [
                    (LeftUpperLeg, LeftLowerLeg, LeftFoot),
                    (RightUpperLeg, RightLowerLeg, RightFoot),
                ] {
                    assert!(p(u).y > p(l).y && p(l).y > p(ft).y, "{f}");
                }
                if m.get(Head).is_some() {
                    assert!(p(Head).y > p(Hips).y, "{f}");
                }
            }
            f if f.contains("Fox") => {
                let e = ok.expect_err("the fox is a quadruped");
                println!("fox rejected: {e}");
            }
            _ => assert!(ok.is_err(), "{f}: two-joint models are not humanoid"),
        }
    }
}
