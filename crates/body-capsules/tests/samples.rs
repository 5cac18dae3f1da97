//! Avatars from the third-party glTF samples: every humanoid gets the 13 lower-body capsules
//! (and those of the feet, trunk and arms it has skin for); a quadruped, a two-bone cylinder
//! and a single bone give errors naming what is missing.

use body_capsules::{
    Avatar, AvatarError, CAPSULE_NAMES, CapsuleSet, FitParams, FitReport, LOWER_BODY_CAPSULES,
    SkinnedPose,
};

use shared_samples::gltf_samples as shared;

#[test]
fn every_humanoid_sample_gets_capsules_that_fit_its_body() {
    let Some(dir) = shared() else { return };
    for file in [
        "RiggedFigure/RiggedFigure.glb",
        "CesiumMan/CesiumMan.glb",
        "RobotExpressive/RobotExpressive.glb",
    ] {
        let avatar = Avatar::load(dir.join(file)).unwrap();
        let set = CapsuleSet::fit(&avatar, &FitParams::default()).unwrap();
        assert!(set.capsules.len() >= LOWER_BODY_CAPSULES, "{file}");
        for (c, name) in set
            .capsules
            .iter()
            .zip(&CAPSULE_NAMES[..LOWER_BODY_CAPSULES])
        {
            assert_eq!(&c.name, name, "{file}");
        }
        let (report, _) = FitReport::new(&avatar, &FitParams::default()).unwrap();
        if file.starts_with("RobotExpressive") {
            // Its rigid armour stands far from any limb: the fit must say plainly that these
            // capsules cannot stand for the skin (and its capsules stay finite and bounded).
            assert_eq!(report.fit.verdict.as_str(), "unusable", "{file}");
        }
        let lb = body_capsules::LowerBody::new(&avatar).unwrap();
        let usable = report.fit.verdict.as_str() != "unusable";
        for (i, c) in set.capsules.iter().enumerate() {
            // The trunk and arm capsules reach up to the shoulders.
            let top = if i < LOWER_BODY_CAPSULES { 1.5 } else { 2.5 };
            // A foot's capsule reaches from the ankle down to the sole, below the ankle joint.
            let bottom = if c.name.ends_with("_foot") { 0.2 } else { 0.1 };
            assert!(c.radius.is_finite() && c.radius > 0.0, "{file}: {c:?}");
            assert!(
                c.a_rest.is_finite() && c.b_rest.is_finite(),
                "{file}: {c:?}"
            );
            // Capsules sit between the ankles and a little above the waist, and the radius is
            // smaller than the leg length.
            let leg = (lb.hips - lb.legs[0][2]).length();
            let max_radius = if usable { 0.6 } else { 1.0 };
            assert!(
                c.radius < max_radius * leg,
                "{file}: {} radius {} vs leg {leg}",
                c.name,
                c.radius
            );
            // Where the fit is unusable the capsules need only stay on the body's scale.
            let (bottom, top) = if usable { (bottom, top) } else { (1.0, 3.0) };
            for p in [c.a_rest, c.b_rest] {
                let h = (p - lb.legs[0][2]).dot(lb.up);
                assert!(
                    h > -bottom * leg && h < top * leg,
                    "{file}: {} end at height {h}",
                    c.name
                );
            }
        }
        println!(
            "{file}: {} vertices, {} skipped primitives, {} capsules, mean gap {:.1} mm, skin \
             outside up to {:.1} mm, verdict {}",
            avatar.mesh.len(),
            avatar.skipped_primitives,
            set.capsules.len(),
            report.fit.mean_m * 1e3,
            report.fit.max_poke_out_m * 1e3,
            report.fit.verdict.as_str()
        );
    }
}

#[test]
fn robot_rigid_parts_are_attached_to_their_joints() {
    let Some(dir) = shared() else { return };
    let avatar = Avatar::load(dir.join("RobotExpressive/RobotExpressive.glb")).unwrap();
    // Far more vertices than the 1,108 skinned ones: the rigid legs, torso and feet came along.
    assert!(avatar.mesh.len() > 5000, "{}", avatar.mesh.len());
    let leg = avatar.skeleton.find("UpperLegL").unwrap();
    let rigid = (0..avatar.mesh.len())
        .filter(|&v| avatar.mesh.weights[v][0] == 1.0 && avatar.mesh.joints[v][0] as usize == leg)
        .count();
    assert!(rigid > 50, "{rigid} vertices rigidly on UpperLegL");
}

#[test]
fn weights_are_normalised_and_rest_skinning_is_stable() {
    let Some(dir) = shared() else { return };
    for file in [
        "CesiumMan/CesiumMan.glb",
        "SimpleSkin/SimpleSkin.gltf",
        "RiggedFigure/RiggedFigure.glb",
    ] {
        let a = Avatar::load(dir.join(file)).unwrap();
        for w in &a.mesh.weights {
            assert!((w.iter().sum::<f32>() - 1.0).abs() < 1e-4, "{file}");
        }
        let mut out = SkinnedPose::default();
        a.skin(&anim::Pose::rest(&a.skeleton), &mut out);
        for (p, q) in out.positions.iter().zip(&a.rest_positions) {
            assert!((*p - *q).length() < 1e-5);
        }
        assert!(a.mesh.normals.iter().all(|n| n.is_finite()), "{file}");
    }
    // CesiumMan's texture reference comes through.
    let cm = Avatar::load(dir.join("CesiumMan/CesiumMan.glb")).unwrap();
    assert!(cm.mesh.parts.iter().any(|p| p.material.texture.is_some()));
    // After the Z-up root matrix CesiumMan stands along +Y.
    let (lo, hi) = cm
        .rest_positions
        .iter()
        .fold((f32::MAX, f32::MIN), |(l, h), p| (l.min(p.y), h.max(p.y)));
    assert!(hi - lo > 1.0, "height along y {}", hi - lo);
}

#[test]
fn non_humanoids_are_rejected_with_what_is_missing() {
    let Some(dir) = shared() else { return };
    let fox = Avatar::load(dir.join("Fox/Fox.glb")).unwrap();
    let err = CapsuleSet::fit(&fox, &FitParams::default()).unwrap_err();
    assert!(matches!(err, AvatarError::NotHumanoid(_)));
    assert!(err.to_string().contains("quadruped"), "{err}");
    for file in [
        "RiggedSimple/RiggedSimple.glb",
        "SimpleSkin/SimpleSkin.gltf",
    ] {
        let a = Avatar::load(dir.join(file)).unwrap();
        let err = CapsuleSet::fit(&a, &FitParams::default())
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("hips") && err.contains("left_upper_leg"),
            "{file}: {err}"
        );
    }
}

/// Standard base64 (for a `data:` URI).
fn base64(bytes: &[u8]) -> String {
    const T: &[u8] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut s = String::new();
    for c in bytes.chunks(3) {
        let n = (c[0] as u32) << 16
            | (*c.get(1).unwrap_or(&0) as u32) << 8
            | *c.get(2).unwrap_or(&0) as u32;
        for k in 0..4 {
            if k <= c.len() {
                s.push(T[(n >> (18 - 6 * k) & 63) as usize] as char);
            } else {
                s.push('=');
            }
        }
    }
    s
}

#[test]
fn a_single_bone_is_not_a_humanoid() {
    // One triangle skinned to one joint, written here as a glTF with a data: buffer.
    let mut buf = Vec::new();
    for v in [[0f32, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]] {
        for c in v {
            buf.extend_from_slice(&c.to_le_bytes());
        }
    }
    for _ in 0..3 {
        buf.extend_from_slice(&[0u8, 0, 0, 0]);
    }
    for _ in 0..3 {
        for c in [1f32, 0.0, 0.0, 0.0] {
            buf.extend_from_slice(&c.to_le_bytes());
        }
    }
    for c in glam::Mat4::IDENTITY.to_cols_array() {
        buf.extend_from_slice(&c.to_le_bytes());
    }
    let json = format!(
        r#"{{"asset":{{"version":"2.0"}},"scene":0,"scenes":[{{"nodes":[0,1]}}],
        "nodes":[{{"name":"bone"}},{{"mesh":0,"skin":0}}],
        "skins":[{{"joints":[0],"inverseBindMatrices":3}}],
        "meshes":[{{"primitives":[{{"attributes":{{"POSITION":0,"JOINTS_0":1,"WEIGHTS_0":2}}}}]}}],
        "buffers":[{{"byteLength":{},"uri":"data:application/octet-stream;base64,{}"}}],
        "bufferViews":[{{"buffer":0,"byteOffset":0,"byteLength":36}},{{"buffer":0,"byteOffset":36,"byteLength":12}},
                       {{"buffer":0,"byteOffset":48,"byteLength":48}},{{"buffer":0,"byteOffset":96,"byteLength":64}}],
        "accessors":[{{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3","min":[0,0,0],"max":[1,1,0]}},
                     {{"bufferView":1,"componentType":5121,"count":3,"type":"VEC4"}},
                     {{"bufferView":2,"componentType":5126,"count":3,"type":"VEC4"}},
                     {{"bufferView":3,"componentType":5126,"count":1,"type":"MAT4"}}]}}"#,
        buf.len(),
        base64(&buf)
    );
    let a = Avatar::from_slice(json.as_bytes(), None, "single bone").unwrap();
    assert_eq!(a.skeleton.len(), 1);
    assert_eq!(a.mesh.len(), 3);
    let err = CapsuleSet::fit(&a, &FitParams::default()).unwrap_err();
    assert!(matches!(err, AvatarError::NotHumanoid(_)), "{err}");
    assert!(err.to_string().contains("left_upper_leg"), "{err}");
}
