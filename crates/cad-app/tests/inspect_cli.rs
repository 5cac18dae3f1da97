//! `hula-cad inspect`: the JSON contract on the shared samples, the human-readable default, and
//! bad files → message on stderr and a non-zero exit, never a panic.

pub mod common;

use common::run;
use std::path::PathBuf;

const ROLES: [&str; 19] = [
    "hips",
    "spine",
    "chest",
    "neck",
    "head",
    "left_upper_leg",
    "left_lower_leg",
    "left_foot",
    "left_toes",
    "left_upper_arm",
    "left_lower_arm",
    "left_hand",
    "right_upper_leg",
    "right_lower_leg",
    "right_foot",
    "right_toes",
    "right_upper_arm",
    "right_lower_arm",
    "right_hand",
];

use shared_samples::gltf_samples as samples;

#[test]
fn json_report_follows_the_contract() {
    let Some(dir) = samples() else {
        return;
    };
    for (file, skins, joints, clips) in [
        ("CesiumMan/CesiumMan.glb", 1, 19, 1),
        ("RiggedFigure/RiggedFigure.glb", 1, 19, 1),
        ("RobotExpressive/RobotExpressive.glb", 4, 43, 14),
        ("Fox/Fox.glb", 1, 24, 3),
        ("SimpleSkin/SimpleSkin.gltf", 1, 2, 1),
        ("RiggedSimple/RiggedSimple.glb", 1, 2, 1),
    ] {
        let path = dir.join(file);
        let (code, out, err) = run(&["inspect", path.to_str().unwrap(), "--json"]);
        assert_eq!(code, 0, "{file}: {err}");
        let v: serde_json::Value =
            serde_json::from_str(out.trim()).unwrap_or_else(|e| panic!("{file}: {e}: {out}"));
        let obj = v.as_object().unwrap();
        let mut keys: Vec<&str> = obj.keys().map(String::as_str).collect();
        keys.sort();
        assert_eq!(keys, ["clips", "missing_roles", "roles", "skins"], "{file}");
        let sk = v["skins"].as_array().unwrap();
        assert_eq!(sk.len(), skins, "{file}");
        assert_eq!(sk[0]["joints"].as_u64().unwrap() as usize, joints, "{file}");
        assert!(sk[0]["name"].is_null() || sk[0]["name"].is_string());
        let cl = v["clips"].as_array().unwrap();
        assert_eq!(cl.len(), clips, "{file}");
        for c in cl {
            assert!(c["name"].is_null() || c["name"].is_string());
            assert!(c["start_s"].as_f64().unwrap() <= c["end_s"].as_f64().unwrap());
        }
        // Roles found + missing = every role, each once.
        let roles = v["roles"].as_object().unwrap();
        let missing: Vec<&str> = v["missing_roles"]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_str().unwrap())
            .collect();
        for r in ROLES {
            assert!(
                roles.contains_key(r) != missing.contains(&r),
                "{file}: role {r}"
            );
        }
        assert_eq!(roles.len() + missing.len(), ROLES.len(), "{file}");
        for (_, name) in roles {
            assert!(!name.as_str().unwrap().is_empty());
        }
        if file.starts_with("CesiumMan") {
            assert!(missing.is_empty());
            assert_eq!(roles["hips"], "#0", "unnamed joints are reported as #index");
            assert!((cl[0]["end_s"].as_f64().unwrap() - 2.0).abs() < 1e-3);
        }
        if file.starts_with("RobotExpressive") {
            assert_eq!(roles["left_upper_leg"], "UpperLegL");
            let dance = cl.iter().find(|c| c["name"] == "Dance").unwrap();
            assert!((dance["end_s"].as_f64().unwrap() - 3.333).abs() < 1e-2);
        }
        if file.starts_with("RiggedSimple") {
            assert!((cl[0]["start_s"].as_f64().unwrap() - 0.0417).abs() < 1e-3);
        }
    }
}

#[test]
fn text_report_by_default() {
    let Some(dir) = samples() else {
        return;
    };
    let (code, out, _) = run(&["inspect", dir.join("Fox/Fox.glb").to_str().unwrap()]);
    assert_eq!(code, 0);
    assert!(
        out.contains("24 joints") && out.contains("\"Survey\"") && out.contains("cannot be danced"),
        "{out}"
    );
    let (_, out, _) = run(&[
        "inspect",
        dir.join("CesiumMan/CesiumMan.glb").to_str().unwrap(),
    ]);
    assert!(
        out.contains("missing roles: none") && out.contains("can be danced"),
        "{out}"
    );
}

#[test]
fn bad_files_fail_cleanly() {
    let folder = tempfile::tempdir().unwrap();
    let tmp = folder.path();
    let mut files: Vec<PathBuf> = Vec::new();
    let mut put = |name: &str, bytes: &[u8]| {
        let p = tmp.join(name);
        std::fs::write(&p, bytes).unwrap();
        files.push(p);
    };
    put("empty.glb", b"");
    put("text.gltf", b"this is not json");
    put("other.gltf", br#"{"type": "FeatureCollection"}"#);
    put("header.glb", b"glTF\x02\x00\x00\x00\xff\xff\x00\x00JSON");
    if let Some(dir) = samples() {
        for f in [
            "CesiumMan/CesiumMan.glb",
            "RobotExpressive/RobotExpressive.glb",
        ] {
            let b = std::fs::read(dir.join(f)).unwrap();
            for frac in [0.01, 0.3, 0.9] {
                put(
                    &format!("cut-{frac}-{}", f.replace('/', "_")),
                    &b[..(b.len() as f64 * frac) as usize],
                );
            }
        }
    }
    files.push(tmp.join("does-not-exist.glb"));
    for f in &files {
        for json in [false, true] {
            let mut args = vec!["inspect", f.to_str().unwrap()];
            if json {
                args.push("--json");
            }
            let (code, out, err) = run(&args);
            assert_ne!(code, 0, "{}", f.display());
            assert!(!err.trim().is_empty(), "{}: no message", f.display());
            assert!(!err.contains("panicked"), "{}: {err}", f.display());
            assert!(out.trim().is_empty(), "{}: printed {out}", f.display());
        }
    }
}
