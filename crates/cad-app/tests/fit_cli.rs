//! `hula-cad fit`: the JSON contract, the default avatar, and clear errors for non-humanoids.

pub mod common;

use common::{hula_cad as hula, json_of, stderr_of_failure, stdout_of};

use shared_samples::gltf_samples as shared;

#[test]
fn default_avatar_json_has_23_capsules_and_fit_numbers() {
    let v = json_of(hula().args(["fit", "--json"]));
    let caps = v["capsules"].as_array().unwrap();
    // The paper's 13 lower-body capsules, then feet, trunk, arms and hands.
    assert_eq!(caps.len(), 23);
    for (i, c) in caps.iter().enumerate() {
        assert!(c["name"].is_string() && c["joint"].is_string());
        let a: Vec<f64> = c["a"]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect();
        let b: Vec<f64> = c["b"]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect();
        assert_eq!((a.len(), b.len()), (3, 3));
        // Y up, metres: the lower body is between the ankles and the waist of a 1.63 m dancer,
        // the feet, trunk and arms between the soles and the shoulders.
        let (lo, hi) = if i < 13 { (0.03, 1.1) } else { (0.0, 1.45) };
        assert!(a[1] > lo && a[1] < hi && b[1] > lo && b[1] < hi, "{c}");
        let r = c["radius_m"].as_f64().unwrap();
        assert!(r > 0.02 && r < 0.2, "{c}");
    }
    assert!(caps.iter().any(|c| c["name"] == "waist"));
    let mean = v["fit"]["mean_m"].as_f64().unwrap();
    let max = v["fit"]["max_m"].as_f64().unwrap();
    // the largest |distance| is inside the enclosing buttock capsules, at the crease between the
    // two legs: 31.3 mm on the two-legged average avatar (26 mm on the fused thighs)
    assert!(
        mean > 0.0 && mean <= 0.01 && max >= mean && max <= 0.035,
        "mean {mean} max {max}"
    );
    // the skin outside the capsules, waist down with the feet: overall is the largest capsule's
    let poke = v["fit"]["max_poke_out_m"].as_f64().unwrap();
    let per: Vec<f64> = v["fit"]["per_capsule"]
        .as_array()
        .unwrap()
        .iter()
        .map(|q| q["poke_out_m"].as_f64().unwrap())
        .collect();
    assert_eq!(per.len(), 23);
    assert!(per.iter().all(|p| *p >= 0.0 && *p <= poke));
    assert_eq!(per.iter().fold(0.0f64, |a, &b| a.max(b)), poke);
    let verdict = v["fit"]["verdict"].as_str().unwrap();
    // the capsules enclose the skin: it stands out at most 2 mm, and the fit is good
    assert!(poke <= 0.002 + 1e-9, "poke-out {poke} m");
    let expected = if poke <= 0.01 && mean <= 0.015 {
        "good"
    } else if poke <= 0.05 && mean <= 0.04 {
        "loose"
    } else {
        "unusable"
    };
    assert_eq!(verdict, expected, "poke-out {poke} m, mean gap {mean} m");
    assert_eq!(verdict, "good");
}

#[test]
fn text_report_names_every_capsule() {
    let out = stdout_of(hula().args(["fit", "--preset", "child"]));
    let text = String::from_utf8_lossy(&out);
    for name in [
        "waist",
        "left_buttock",
        "right_shin",
        "lower body: mean",
        "skin outside the capsules",
        "FIT VERDICT: GOOD",
    ] {
        assert!(text.contains(name), "{text}");
    }
}

#[test]
fn quadruped_and_two_bone_files_fail_with_a_reason() {
    let Some(s) = shared() else { return };
    let err = stderr_of_failure(
        hula().args(["fit", "--json"]).arg(s.join("Fox/Fox.glb")),
        None,
    );
    assert!(
        err.contains("not a humanoid") && err.contains("quadruped"),
        "{err}"
    );
    let err = stderr_of_failure(
        hula()
            .arg("fit")
            .arg(s.join("RiggedSimple/RiggedSimple.glb")),
        None,
    );
    assert!(
        err.contains("missing roles") && err.contains("left_upper_leg"),
        "{err}"
    );
}

#[test]
fn humanoid_sample_fits() {
    let Some(s) = shared() else { return };
    let v = json_of(
        hula()
            .args(["fit", "--json"])
            .arg(s.join("CesiumMan/CesiumMan.glb")),
    );
    assert!(v["capsules"].as_array().unwrap().len() >= 13);
}

#[test]
fn missing_file_is_an_error() {
    let err = stderr_of_failure(hula().args(["fit", "/nonexistent/avatar.glb"]), Some(2));
    assert!(err.contains("cannot load avatar"), "{err}");
}
