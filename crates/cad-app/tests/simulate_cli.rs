//! `hula-cad simulate` as a user runs it: exit codes, the JSON report's fields, the .glb.

pub mod common;

use common::run_in as hula_cad;
use std::fs;
use std::path::{Path, PathBuf};

fn scratch(name: &str) -> PathBuf {
    common::scratch(&format!("simulate-cli-{name}"))
}

/// A small version of the default project (coarse mesh) saved to `dir`.
fn small_project(dir: &Path) -> PathBuf {
    let path = dir.join("small.ron");
    common::coarse_project().save(&path).unwrap();
    path
}

#[test]
fn a_run_writes_a_report_with_every_field_and_a_playable_glb() {
    let dir = scratch("run");
    let proj = small_project(&dir);
    let out = hula_cad(
        &[
            "simulate",
            proj.to_str().unwrap(),
            "--seconds",
            "0.5",
            "--report",
            "r.json",
            "--glb",
            "s.glb",
        ],
        &dir,
    );
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "stdout {stdout}\nstderr {}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(stdout.contains("real-time factor"), "{stdout}");

    let r: serde_json::Value =
        serde_json::from_str(&fs::read_to_string(dir.join("r.json")).unwrap()).unwrap();
    assert_eq!(r["scene"], "skirt-dance");
    assert_eq!(r["integrator"], "xpbd", "the default integrator");
    assert_eq!(r["frames"], 30);
    for f in [
        "real_time_factor",
        "wall_s_per_sim_s",
        "wall_s",
        "simulated_s",
        "max_penetration_m",
        "max_penetration_mm",
        "inside_share",
        "substep_s",
        "skin_penetration_max_mm",
    ] {
        assert!(
            r[f].as_f64().is_some_and(|v| v.is_finite() && v >= 0.0),
            "{f}: {}",
            r[f]
        );
    }
    assert!(r["particles"].as_u64().unwrap() > 100);
    for f in ["strain", "strain_vertical", "strain_horizontal"] {
        let (mean, p99, max) = (
            r[f]["mean"].as_f64().unwrap(),
            r[f]["p99"].as_f64().unwrap(),
            r[f]["max"].as_f64().unwrap(),
        );
        // the hanging skirt is stretched, not torn, and the figures are ordered
        assert!(max > 0.0 && max < 1.0, "{f}: {}", r[f]);
        assert!(mean <= p99 && p99 <= max, "{f}: {}", r[f]);
    }
    assert_eq!(r["non_finite"], false);
    let mm = r["max_penetration_mm"].as_f64().unwrap();
    let m = r["max_penetration_m"].as_f64().unwrap();
    assert!((mm - 1e3 * m).abs() < 1e-9);
    // measured against the posed skin: point-frames inside it, and a depth only with some
    let skin_inside = r["skin_inside_point_frames"].as_u64().unwrap();
    let skin_mm = r["skin_penetration_max_mm"].as_f64().unwrap();
    assert!(skin_inside <= r["point_frames"].as_u64().unwrap());
    assert_eq!(skin_inside == 0, skin_mm == 0.0, "{skin_inside} {skin_mm}");
    assert!(stdout.contains("against the skin"), "{stdout}");
    // the capsules' fit to the avatar, with its verdict, in the report and the text
    assert_eq!(r["fit_verdict"], "good");
    assert_eq!(r["capsules"], 23);
    assert!(r["fit_max_poke_out_mm"].as_f64().unwrap() <= 2.0 + 1e-6);
    assert!(r["fit_mean_gap_mm"].as_f64().unwrap() <= 10.0);
    assert!(
        stdout.contains("CAPSULE FIT: GOOD (23 capsules"),
        "{stdout}"
    );
    assert!(
        (r["real_time_factor"].as_f64().unwrap() * r["wall_s_per_sim_s"].as_f64().unwrap() - 1.0)
            .abs()
            < 1e-6
    );
    // the self-intersection figures: a count of pairs, at most every frame with any
    let crossings_max = r["self_intersections_max"]
        .as_u64()
        .expect("self_intersections_max");
    let crossing_frames = r["self_intersections_frames"]
        .as_u64()
        .expect("self_intersections_frames");
    assert!(crossing_frames <= r["frames"].as_u64().unwrap());
    assert_eq!(crossings_max == 0, crossing_frames == 0);
    let count_s = r["self_intersection_wall_s"].as_f64().unwrap();
    assert!(count_s >= 0.0 && count_s <= r["wall_s"].as_f64().unwrap());
    let e = r["energy"]["total_j"].as_array().unwrap();
    assert_eq!(e.len(), 30);
    assert_eq!(r["energy"]["time_s"].as_array().unwrap().len(), 30);

    // the .glb is a glTF binary whose JSON has one weights animation
    let glb = fs::read(dir.join("s.glb")).unwrap();
    assert_eq!(&glb[0..4], b"glTF");
    let json_len = u32::from_le_bytes(glb[12..16].try_into().unwrap()) as usize;
    let doc: serde_json::Value = serde_json::from_slice(&glb[20..20 + json_len]).unwrap();
    assert_eq!(
        doc["animations"][0]["channels"][0]["target"]["path"],
        "weights"
    );
    assert!(
        doc["meshes"][0]["primitives"][0]["targets"]
            .as_array()
            .unwrap()
            .len()
            >= 14
    );
}

#[test]
fn the_integrator_option_is_used_and_checked() {
    let dir = scratch("integrator");
    let proj = small_project(&dir);
    let out = hula_cad(
        &[
            "simulate",
            proj.to_str().unwrap(),
            "--seconds",
            "0.1",
            "--integrator",
            "xpbd",
            "--report",
            "x.json",
        ],
        &dir,
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let r: serde_json::Value =
        serde_json::from_str(&fs::read_to_string(dir.join("x.json")).unwrap()).unwrap();
    assert_eq!(r["integrator"], "xpbd");

    let out = hula_cad(
        &["simulate", "--seconds", "1", "--integrator", "verlet"],
        &dir,
    );
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("verlet"));
}

#[test]
fn bad_arguments_and_unusable_projects_exit_with_code_2() {
    let dir = scratch("bad");
    for args in [
        vec!["simulate", "--seconds", "-1"],
        vec!["simulate", "--seconds", "abc"],
        vec!["simulate", "--seconds", "1", "--no-such-flag"],
        vec!["simulate", "missing.ron", "--seconds", "1"],
    ] {
        let out = hula_cad(&args, &dir);
        assert_eq!(
            out.status.code(),
            Some(2),
            "{args:?}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        assert!(!out.stderr.is_empty(), "{args:?} explains itself");
    }
    // a broken file names line and column
    fs::write(dir.join("broken.ron"), "(format_version: 2,\n  name: ").unwrap();
    let out = hula_cad(&["simulate", "broken.ron", "--seconds", "1"], &dir);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("broken.ron:"), "{err}");
    // a newer file is refused
    let text = project::Project::default()
        .to_ron_string()
        .unwrap()
        .replace(
            &format!("format_version: {}", project::FORMAT_VERSION),
            "format_version: 7",
        );
    fs::write(dir.join("newer.ron"), text).unwrap();
    let out = hula_cad(&["simulate", "newer.ron", "--seconds", "1"], &dir);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("newer"));
    // --help works and documents the options
    let out = hula_cad(&["simulate", "--help"], &dir);
    assert!(out.status.success());
    let help = String::from_utf8_lossy(&out.stdout);
    for opt in ["--seconds", "--integrator", "--report", "--glb"] {
        assert!(help.contains(opt), "{help}");
    }
}
