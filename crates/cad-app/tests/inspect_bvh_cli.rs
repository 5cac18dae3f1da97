//! `hula-cad inspect FILE.bvh`: the same JSON fields as for glTF plus `frames`, `rate` and
//! `units`; a broken BVH file fails with exit code 2 and a message naming the line.

pub mod common;

use common::run;
use std::path::{Path, PathBuf};

fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../anim/tests/fixtures")
        .join(name)
}

#[test]
fn a_bvh_file_reports_the_gltf_fields_plus_frames_rate_and_units() {
    for (file, units) in [("step_cm.bvh", "centimetres"), ("step_m.bvh", "metres")] {
        let path = fixture(file);
        let (code, out, err) = run(&["inspect", path.to_str().unwrap(), "--json"]);
        assert_eq!(code, 0, "{err}");
        let v: serde_json::Value = serde_json::from_str(&out).unwrap();
        assert_eq!(v["skins"][0]["joints"], 21);
        assert_eq!(v["roles"]["left_foot"], "LeftFoot");
        assert_eq!(v["missing_roles"], serde_json::json!([]));
        assert_eq!(v["clips"][0]["start_s"], 0.0);
        assert!(v["clips"][0]["end_s"].as_f64().unwrap() > 1.46);
        assert_eq!(v["frames"], 45);
        assert!((v["rate"].as_f64().unwrap() - 30.0).abs() < 1e-3);
        assert_eq!(v["units"], units);
    }
}

#[test]
fn a_broken_bvh_file_fails_naming_the_line() {
    let folder = tempfile::tempdir().unwrap();
    let dir = folder.path();
    let text = std::fs::read_to_string(fixture("step_cm.bvh")).unwrap();
    let cut = dir.join("cut.bvh");
    let lines: Vec<&str> = text.lines().collect();
    std::fs::write(&cut, lines[..lines.len() - 2].join("\n")).unwrap();
    let (code, out, err) = run(&["inspect", cut.to_str().unwrap(), "--json"]);
    assert_eq!(code, 2);
    assert!(out.is_empty());
    assert!(
        err.contains("cut.bvh") && err.contains("line") && err.contains("2 more frame line"),
        "{err}"
    );
}
