//! glTF files built in code: LINEAR / STEP / CUBICSPLINE channels through the importer, joints
//! listed children-first under a non-joint Z-up root, and broken or truncated inputs that must
//! give errors, never panics.

mod common;

use anim::{AnimError, GltfAnimAsset, Pose, PoseMotion};
use glam::{Mat4, Quat, Vec3};
use serde_json::json;

fn b64(data: &[u8]) -> String {
    const T: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut s = String::new();
    for c in data.chunks(3) {
        let n = (c[0] as u32) << 16
            | (*c.get(1).unwrap_or(&0) as u32) << 8
            | *c.get(2).unwrap_or(&0) as u32;
        for i in 0..4 {
            if i <= c.len() {
                s.push(T[(n >> (18 - 6 * i) & 63) as usize] as char);
            } else {
                s.push('=');
            }
        }
    }
    s
}

fn f32s(v: &[f32]) -> Vec<u8> {
    v.iter().flat_map(|x| x.to_le_bytes()).collect()
}

struct Builder {
    bin: Vec<u8>,
    views: Vec<serde_json::Value>,
    accessors: Vec<serde_json::Value>,
}

impl Builder {
    fn new() -> Self {
        Builder {
            bin: Vec::new(),
            views: Vec::new(),
            accessors: Vec::new(),
        }
    }
    /// Adds float data as an accessor; returns its index.
    fn add(&mut self, data: &[f32], ty: &str, with_min_max: bool) -> usize {
        while self.bin.len() % 4 != 0 {
            self.bin.push(0);
        }
        let comps = match ty {
            "SCALAR" => 1,
            "VEC3" => 3,
            "VEC4" => 4,
            "MAT4" => 16,
            _ => unreachable!(),
        };
        let off = self.bin.len();
        self.bin.extend(f32s(data));
        self.views
            .push(json!({"buffer": 0, "byteOffset": off, "byteLength": data.len() * 4}));
        let mut a = json!({"bufferView": self.views.len() - 1, "componentType": 5126, "count": data.len() / comps, "type": ty});
        if with_min_max {
            let lo = data.iter().cloned().fold(f32::MAX, f32::min);
            let hi = data.iter().cloned().fold(f32::MIN, f32::max);
            a["min"] = json!([lo]);
            a["max"] = json!([hi]);
        }
        self.accessors.push(a);
        self.accessors.len() - 1
    }
}

/// A 3-joint chain listed children-first (joint order [c, b, a]) under a non-joint root node
/// with a Z-up → Y-up matrix, and one animation with a LINEAR translation on a, a STEP scale on b
/// and a CUBICSPLINE rotation on c.
fn chain_gltf() -> (serde_json::Value, Vec<u8>) {
    let mut b = Builder::new();
    let ibm: Vec<f32> = (0..3)
        .flat_map(|_| Mat4::IDENTITY.to_cols_array())
        .collect();
    let ibm_acc = b.add(&ibm, "MAT4", false);
    let t_lin = b.add(&[0.0, 1.0, 2.0], "SCALAR", true);
    let v_lin = b.add(
        &[0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 1.0, 2.0, 0.0],
        "VEC3",
        false,
    );
    let t_step = b.add(&[0.5, 1.5], "SCALAR", true);
    let v_step = b.add(&[1.0, 1.0, 1.0, 2.0, 2.0, 2.0], "VEC3", false);
    let t_cub = b.add(&[0.0, 2.0], "SCALAR", true);
    let q1 = Quat::from_rotation_z(1.2);
    let v_cub = b.add(
        &[
            0.0, 0.0, 0.0, 0.0, /* in */ 0.0, 0.0, 0.0, 1.0, /* value */ 0.0, 0.0, 0.3,
            0.0, /* out */
            0.0, 0.0, 0.1, 0.0, /* in */ q1.x, q1.y, q1.z, q1.w, 0.0, 0.0, 0.0, 0.0,
        ],
        "VEC4",
        false,
    );
    let zup = Mat4::from_rotation_x(-std::f32::consts::FRAC_PI_2).to_cols_array();
    let doc = json!({
        "asset": {"version": "2.0"},
        "scenes": [{"nodes": [0]}],
        "scene": 0,
        "nodes": [
            {"name": "root", "matrix": zup, "children": [1]},
            {"name": "a", "children": [2], "translation": [0.0, 0.0, 0.0]},
            {"name": "b", "children": [3], "translation": [0.0, 0.0, 1.0]},
            {"name": "c", "translation": [0.0, 0.0, 1.0]}
        ],
        "skins": [{"name": "chain", "joints": [3, 2, 1], "inverseBindMatrices": ibm_acc}],
        "animations": [{
            "name": "mixed",
            "samplers": [
                {"input": t_lin, "output": v_lin, "interpolation": "LINEAR"},
                {"input": t_step, "output": v_step, "interpolation": "STEP"},
                {"input": t_cub, "output": v_cub, "interpolation": "CUBICSPLINE"}
            ],
            "channels": [
                {"sampler": 0, "target": {"node": 1, "path": "translation"}},
                {"sampler": 1, "target": {"node": 2, "path": "scale"}},
                {"sampler": 2, "target": {"node": 3, "path": "rotation"}}
            ]
        }],
        "accessors": b.accessors,
        "bufferViews": b.views,
        "buffers": [{"byteLength": b.bin.len(), "uri": format!("data:application/octet-stream;base64,{}", b64(&b.bin))}]
    });
    (doc, b.bin)
}

fn load_json(doc: &serde_json::Value) -> Result<anim::GltfAnimAsset, AnimError> {
    GltfAnimAsset::from_slice(&serde_json::to_vec(doc).unwrap(), None)
}

#[test]
fn imported_channels_interpolate_as_specified() {
    let (doc, _) = chain_gltf();
    let a = load_json(&doc).unwrap();
    let skin = &a.skins[0];
    assert_eq!(skin.joint_nodes, vec![3, 2, 1]);
    let s = &skin.skeleton;
    assert_eq!(s.order(), &[2, 1, 0], "parents first");
    assert_eq!(s.joints[0].parent, Some(1));
    assert_eq!(s.find("a"), Some(2));
    let anim = &a.animations[0];
    assert_eq!((anim.start_s, anim.end_s), (0.0, 2.0));
    let clip = a.clip(0, 0).unwrap();
    let mut pose = Pose::rest(s);
    // The Z-up root is folded in: joint c at rest is at z=2 in the file's frame → y = 2 (Y up).
    assert!(
        pose.world[0]
            .w_axis
            .truncate()
            .abs_diff_eq(Vec3::new(0.0, 2.0, 0.0), 1e-6)
    );
    // LINEAR translation on a at t = 0.5: (0.5, 0, 0) in the Z-up frame → x stays x.
    clip.sample(0.5, &mut pose.local);
    pose.update_world(s);
    assert!(
        pose.local[2]
            .translation
            .abs_diff_eq(Vec3::new(0.5, 0.0, 0.0), 1e-6)
    );
    // STEP scale on b: 1 before t = 1.5 (and before the first key), 2 from 1.5.
    for (t, want) in [(0.0, 1.0), (1.49, 1.0), (1.5, 2.0), (2.0, 2.0)] {
        pose.reset_to_rest(s);
        clip.sample(t, &mut pose.local);
        assert_eq!(pose.local[1].scale, Vec3::splat(want), "t = {t}");
    }
    // CUBICSPLINE rotation on c at the mid-point: the spec's Hermite formula, normalised.
    let q0 = Quat::IDENTITY;
    let q1 = Quat::from_rotation_z(1.2);
    let out0 = Quat::from_xyzw(0.0, 0.0, 0.3, 0.0);
    let in1 = Quat::from_xyzw(0.0, 0.0, 0.1, 0.0);
    let (td, u) = (2.0f32, 0.5f32);
    let raw = q0 * (2.0 * u.powi(3) - 3.0 * u * u + 1.0)
        + out0 * (td * (u.powi(3) - 2.0 * u * u + u))
        + q1 * (-2.0 * u.powi(3) + 3.0 * u * u)
        + in1 * (td * (u.powi(3) - u * u));
    pose.reset_to_rest(s);
    clip.sample(1.0, &mut pose.local);
    assert!(pose.local[0].rotation.abs_diff_eq(raw.normalize(), 1e-6));
    // World velocity of c's origin from a's LINEAR translation: (1, 0, 0) per second in the
    // file's frame, which the Z-up → Y-up root leaves along x.
    let mut m = PoseMotion::rest(s);
    m.sample_clip(s, &clip, 0.5);
    assert!(
        m.joint_velocity(0)
            .abs_diff_eq(Vec3::new(1.0, 0.0, 0.0), 1e-5),
        "{:?}",
        m.joint_velocity(0)
    );
}

fn expect_err(what: &str, r: Result<anim::GltfAnimAsset, AnimError>) {
    match r {
        Ok(_) => panic!("{what}: loaded a broken file"),
        Err(e) => println!("{what}: {e}"),
    }
}

#[test]
fn broken_inputs_are_errors_not_panics() {
    expect_err("empty", GltfAnimAsset::from_slice(b"", None));
    expect_err(
        "garbage",
        GltfAnimAsset::from_slice(&[0x13u8, 0x37, 0xff, 0x00, 0x42].repeat(50), None),
    );
    expect_err(
        "json, not glTF",
        GltfAnimAsset::from_slice(br#"{"hello": "world"}"#, None),
    );
    expect_err(
        "truncated json",
        GltfAnimAsset::from_slice(br#"{"asset": {"version": "2.0"}, "nodes": [{"#, None),
    );
    expect_err(
        "glb magic only",
        GltfAnimAsset::from_slice(b"glTF\x02\x00\x00\x00", None),
    );
    expect_err(
        "missing file",
        GltfAnimAsset::load("/nonexistent/avatar.glb"),
    );

    let (doc, bin) = chain_gltf();
    // Buffer shorter than declared.
    let mut d = doc.clone();
    d["buffers"][0]["uri"] = json!(format!(
        "data:application/octet-stream;base64,{}",
        b64(&bin[..bin.len() / 2])
    ));
    expect_err("short buffer", load_json(&d));
    // Accessor running past its view.
    let mut d = doc.clone();
    d["accessors"][2]["count"] = json!(40);
    expect_err("accessor past view", load_json(&d));
    // View past the buffer.
    let mut d = doc.clone();
    d["bufferViews"][1]["byteLength"] = json!(100000);
    expect_err("view past buffer", load_json(&d));
    // Skin joint that is not a node.
    let mut d = doc.clone();
    d["skins"][0]["joints"] = json!([3, 2, 99]);
    expect_err("joint out of range", load_json(&d));
    // Same node twice in a skin.
    let mut d = doc.clone();
    d["skins"][0]["joints"] = json!([3, 3, 1]);
    expect_err("duplicate joint", load_json(&d));
    // A node with two parents / a cycle.
    let mut d = doc.clone();
    d["nodes"][3]["children"] = json!([1]);
    expect_err("cycle", load_json(&d));
    // Cubic spline with the wrong number of values.
    let mut d = doc.clone();
    d["accessors"][6]["count"] = json!(4);
    expect_err("cubic spline value count", load_json(&d));
    // Rotation output read as a VEC3 translation.
    let mut d = doc.clone();
    d["animations"][0]["channels"][2]["target"]["path"] = json!("translation");
    expect_err("wrong output type", load_json(&d));
    // Sampler index out of range.
    let mut d = doc.clone();
    d["animations"][0]["channels"][0]["sampler"] = json!(9);
    expect_err("missing sampler", load_json(&d));
    // Inverse bind matrices too few.
    let mut d = doc.clone();
    d["accessors"][0]["count"] = json!(2);
    expect_err("too few inverse bind matrices", load_json(&d));
    // External buffer that does not exist.
    let mut d = doc;
    d["buffers"][0]["uri"] = json!("missing.bin");
    expect_err(
        "missing external buffer",
        GltfAnimAsset::from_slice(
            &serde_json::to_vec(&d).unwrap(),
            Some(std::path::Path::new("/nonexistent")),
        ),
    );

    // Every truncation of real GLB files.
    if let Some(dir) = shared_samples::gltf_samples() {
        for f in [
            "RiggedSimple/RiggedSimple.glb",
            "Fox/Fox.glb",
            "SimpleSkin/SimpleSkin.gltf",
        ] {
            let bytes = std::fs::read(dir.join(f)).unwrap();
            let n = bytes.len();
            let mut cuts: Vec<usize> = (0..40).map(|k| k * n / 40).collect();
            cuts.extend([1, 11, 12, 19, 20, 21, n - 1]);
            for cut in cuts {
                if let Ok(a) = GltfAnimAsset::from_slice(&bytes[..cut], None) {
                    panic!("{f} cut at {cut}/{n} loaded {} skins", a.skins.len());
                }
            }
            // Flipped bytes: must not panic (may or may not load).
            for k in 0..60 {
                let mut b = bytes.clone();
                let i = (k * 7919) % n;
                b[i] ^= 0x5a;
                let _ = GltfAnimAsset::from_slice(&b, None);
            }
        }
    } else {
        println!("(the truncated samples are skipped)");
    }
}
