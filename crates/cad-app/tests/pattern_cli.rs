//! `hula-cad pattern`: cut list as text and JSON (field names are a contract), the SVG cut plan
//! in mm, project files, and clear errors for bad designs.

pub mod common;

use common::{hula_cad as hula, stderr_of_failure, stdout_of};
use std::path::PathBuf;

/// A path named `name` in a fresh folder, removed when the returned guard drops.
fn tmp(name: &str) -> (tempfile::TempDir, PathBuf) {
    let dir = tempfile::Builder::new()
        .prefix("hula-pattern-cli-")
        .tempdir()
        .unwrap();
    let path = dir.path().join(name);
    (dir, path)
}

fn json_of(args: &[&str]) -> serde_json::Value {
    common::json_of(hula().arg("pattern").args(args).arg("--json"))
}

/// The default project's avatar, measured as the scene measures it.
fn default_body() -> pattern::BodyMeasurements {
    project::body_measurements(&project::Project::default(), std::path::Path::new("."))
        .expect("the default avatar measures")
}

#[test]
fn default_pau_json_has_exactly_the_contract_fields() {
    let v = json_of(&[]);
    let body = default_body();
    let waist = body.waist_circumference_m;
    let mut keys: Vec<&str> = v.as_object().unwrap().keys().map(|k| k.as_str()).collect();
    keys.sort();
    assert_eq!(
        keys,
        [
            "fabric_length_m",
            "fabric_width_m",
            "gather_ratio",
            "layers",
            "rows",
            "waist_m",
            "yardage_m",
            "yardage_yd"
        ]
    );
    let f = |k: &str| v[k].as_f64().unwrap();
    assert!((f("fabric_length_m") - 3.6576).abs() < 1e-9, "4 yd");
    assert!((f("fabric_width_m") - 1.143).abs() < 1e-9, "45 in");
    // the default project's avatar (not pattern's own default body of 76 cm)
    assert!((f("waist_m") - waist).abs() < 1e-9);
    assert!((f("waist_m") - 0.80).abs() < 0.005, "{}", f("waist_m"));
    assert!((f("gather_ratio") - 3.6576 / waist).abs() < 1e-9);
    assert!(
        (f("yardage_m") - (3.6576 + 2.0 * 0.015875)).abs() < 1e-9,
        "allowances included"
    );
    assert!((f("yardage_yd") - f("yardage_m") / 0.9144).abs() < 1e-9);
    let rows = v["rows"].as_array().unwrap();
    assert_eq!(rows.len(), 6);
    for (i, r) in rows.iter().enumerate() {
        let mut k: Vec<&str> = r.as_object().unwrap().keys().map(|k| k.as_str()).collect();
        k.sort();
        assert_eq!(k, ["elastic", "elastic_length_m", "height_m"]);
        let elastic = r["elastic"].as_bool().unwrap();
        assert_eq!(elastic, i % 2 == 1, "every other row from the second");
        if elastic {
            assert!((r["elastic_length_m"].as_f64().unwrap() - (waist + 0.0508)).abs() < 1e-9);
        } else {
            assert!(r["elastic_length_m"].is_null());
        }
        // on the avatar's waistband: from its waist down, above its hips
        let h = r["height_m"].as_f64().unwrap();
        assert!(
            h <= body.waist_height_m + 1e-9 && h > body.hip_height_m,
            "{h}"
        );
    }
    // rows go down the body
    assert!(rows[0]["height_m"].as_f64().unwrap() > rows[5]["height_m"].as_f64().unwrap());
    // one real layer: the design's own length, fabric and print, and all the fabric to buy
    let layers = v["layers"].as_array().unwrap();
    assert_eq!(layers.len(), 1);
    let l = &layers[0];
    let mut k: Vec<&str> = l.as_object().unwrap().keys().map(|k| k.as_str()).collect();
    k.sort();
    assert_eq!(
        k,
        [
            "fabric",
            "finished_length_m",
            "hem_height_m",
            "index",
            "panel_cut_height_m",
            "print",
            "yardage_m"
        ]
    );
    assert_eq!(l["index"].as_u64(), Some(0));
    assert!((l["yardage_m"].as_f64().unwrap() - f("yardage_m")).abs() < 1e-9);
    let length = l["finished_length_m"].as_f64().unwrap();
    assert!((0.3..1.2).contains(&length), "{length}");
    assert!(l["hem_height_m"].as_f64().unwrap() > 0.0);
    assert!(!l["fabric"].as_str().unwrap().is_empty());
    assert!(!l["print"].as_str().unwrap().is_empty());
}

#[test]
fn text_cut_list_and_svg_in_mm() {
    let (_dir, svg) = tmp("default.svg");
    let text = String::from_utf8(stdout_of(hula().args(["pattern", "--svg"]).arg(&svg))).unwrap();
    assert!(
        text.contains("Main panel") && text.contains("elastic") && text.contains("yd"),
        "{text}"
    );
    let s = std::fs::read_to_string(&svg).unwrap();
    let root = &s[s.find("<svg").unwrap()..];
    let root = &root[..root.find('>').unwrap()];
    // 4 yd + two 5/8" seam allowances = 3689.35 mm of panel, plus margins
    let w: f64 = root
        .split("width=\"")
        .nth(1)
        .unwrap()
        .split("mm\"")
        .next()
        .unwrap()
        .parse()
        .unwrap();
    assert!((3689.0..4000.0).contains(&w), "{root}");
    assert!(root.contains("height=\"") && root.contains("mm\" viewBox"));
    let panel = &s[s.find(r#"id="panel""#).expect("panel outline")..];
    let panel = &panel[..panel.find('>').unwrap()];
    assert!(
        panel.contains("width=\"3689.3\"") || panel.contains("width=\"3689.4\""),
        "4 yd + 2 × 5/8\" in mm"
    );
}

#[test]
fn project_file_costume_is_used() {
    let mut p = project::Project::default();
    p.costume.pau.fabric_length_m = 5.0 * 0.9144;
    let (_dir, path) = tmp("five-yards.ron");
    p.save(&path).unwrap();
    let v = json_of(&[path.to_str().unwrap()]);
    assert!((v["fabric_length_m"].as_f64().unwrap() - 4.572).abs() < 1e-9);
    let waist = v["waist_m"].as_f64().unwrap();
    assert!((v["gather_ratio"].as_f64().unwrap() - 4.572 / waist).abs() < 1e-9);
}

#[test]
fn bad_designs_and_files_fail_clearly() {
    let mut p = project::Project::default();
    p.costume.pau.waistband.row_count = 0;
    p.costume.pau.waistband.elastic_rows.clear();
    let (_dir, path) = tmp("no-rows.ron");
    p.save(&path).unwrap();
    let err = stderr_of_failure(hula().arg("pattern").arg(&path), Some(2));
    assert!(err.contains("waistband.row_count"), "{err}");

    let err = stderr_of_failure(hula().args(["pattern", "/nonexistent/dir/x.ron"]), Some(2));
    assert!(err.contains("x.ron"), "{err}");
}

/// One body everywhere: without a project, `pattern` cuts for the default project's avatar,
/// so its cut list and `simulate`'s report give the same waist and finished length.
#[test]
fn pattern_and_simulate_agree_on_the_default_projects_finished_length() {
    let text = String::from_utf8(stdout_of(hula().arg("pattern"))).unwrap();
    let line = text
        .lines()
        .find(|l| l.contains("finished length"))
        .expect("the cut list names the finished length");
    let cm: f64 = line
        .split("finished length ")
        .nth(1)
        .and_then(|rest| rest.split(" cm").next())
        .and_then(|n| n.trim().parse().ok())
        .unwrap_or_else(|| panic!("no length in cm in {line:?}"));
    let waist = json_of(&[])["waist_m"].as_f64().unwrap();

    let (_dir, report) = tmp("default-report.json");
    stdout_of(
        hula()
            .args(["simulate", "--seconds", "0.05", "--report"])
            .arg(&report),
    );
    let rep: serde_json::Value = serde_json::from_slice(&std::fs::read(&report).unwrap()).unwrap();
    let sim_length = rep["finished_length_m"].as_f64().unwrap();
    assert!(
        (sim_length * 100.0 - cm).abs() < 0.051,
        "pattern {cm} cm, simulate {sim_length} m"
    );
    assert!((rep["waist_m"].as_f64().unwrap() - waist).abs() < 1e-9);
}
