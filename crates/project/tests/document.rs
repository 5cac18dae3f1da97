//! The project file: round trip, migration of every fixture, refusal of broken and newer files,
//! atomic saving.

use project::{FORMAT_VERSION, Project, ProjectError, left_over_temps};
use std::fs;
use std::path::{Path, PathBuf};

fn fixtures_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/fixtures")
}

/// A fresh empty folder under the target dir for one test.
fn scratch(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("project-doc-{name}"));
    let _ = fs::remove_dir_all(&dir);
    fs::create_dir_all(&dir).unwrap();
    dir
}

fn edited_project() -> Project {
    let mut p = Project {
        name: "Edited \"quotes\" and ʻokina".to_string(),
        ..Project::default()
    };
    p.simulation.solver.dt = 1.0 / 3000.0;
    p.simulation.solver.wind.amplitude = 0.003;
    p.simulation.solver.contact.friction = 0.4;
    p.simulation.mesh.spacing_m = 0.03;
    p.costume.pau.fabric = pattern::Fabric::preset(pattern::FabricPreset::Satin);
    p.costume.pau.print = pattern::PrintSpec::image("prints/tapa.png", [25.0, 12.5]);
    p.motion.speed = 0.5;
    p.motion.looping = false;
    p
}

#[test]
fn default_round_trips_through_a_file() {
    let dir = scratch("roundtrip");
    for p in [Project::default(), edited_project()] {
        let path = dir.join("p.ron");
        p.save(&path).unwrap();
        let back = Project::load(&path).unwrap();
        assert_eq!(back, p);
        // saving again gives the same bytes (stable, diff-friendly output)
        let text1 = fs::read_to_string(&path).unwrap();
        back.save(&path).unwrap();
        assert_eq!(fs::read_to_string(&path).unwrap(), text1);
        assert!(
            left_over_temps(&path).is_empty(),
            "the temporary file is gone after saving"
        );
    }
}

#[test]
fn saved_text_is_human_readable_one_field_per_line() {
    let text = Project::default().to_ron_string().unwrap();
    assert!(
        text.contains(&format!("format_version: {FORMAT_VERSION},")),
        "{text}"
    );
    assert!(
        text.lines().count() > 20,
        "pretty printed over many lines:\n{text}"
    );
    assert!(
        text.lines()
            .any(|l| l.trim_start().starts_with("integrator: ")),
        "{text}"
    );
    assert!(
        text.lines()
            .any(|l| l.trim_start().starts_with("spacing_m: ")),
        "{text}"
    );
}

#[test]
fn every_fixture_loads_and_migrates_to_the_current_version() {
    let mut n = 0;
    for entry in fs::read_dir(fixtures_dir()).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "ron") {
            let p = Project::load(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
            assert_eq!(p.format_version, FORMAT_VERSION);
            p.validate().unwrap();
            // a migrated project saves as the current version and loads back equal
            let text = p.to_ron_string().unwrap();
            assert_eq!(Project::from_ron_str(&text, "resaved").unwrap(), p);
            n += 1;
        }
    }
    assert!(n >= 2, "expected at least two fixtures, found {n}");
}

#[test]
fn v1_lengths_are_converted_from_centimetres() {
    let p = Project::load(&fixtures_dir().join("v1-with-image.ron")).unwrap();
    assert_eq!(p.name, "Tapa border");
    assert!((p.simulation.mesh.spacing_m - 0.03).abs() < 1e-12);
    assert!((p.costume.pau.fabric_length_m - 5.0 * 0.80).abs() < 1e-12);
    assert_eq!(p.costume.pau.length, pattern::FinishedLength::Custom(0.825));
    assert_eq!(
        p.costume.pau.fabric.preset,
        pattern::FabricPreset::QuiltingCotton
    );
    assert_eq!(
        p.costume.pau.print.pattern,
        pattern::PrintPattern::Image {
            path: "prints/tapa.png".into()
        }
    );
    assert_eq!(p.simulation.solver.integrator, cloth_core::Integrator::Rk4);
    assert!((p.simulation.solver.dt - 1.0 / 1200.0).abs() < 1e-15);
    assert_eq!(p.simulation.substeps_per_frame(), 20);
    let v1 = Project::load(&fixtures_dir().join("v1-default.ron")).unwrap();
    assert_eq!(
        v1.simulation.solver.wind,
        Project::default().simulation.solver.wind
    );
}

#[test]
fn v2_layers_become_real_layers_and_v3_layers_keep_their_own_styles() {
    // a v2 `layers: 3` (one sheet of three times the fabric) is three real layers of the
    // design's length, fabric and print
    let v2 = Project::load(&fixtures_dir().join("v2-three-layers.ron")).unwrap();
    let one = Project::load(&fixtures_dir().join("v2-fb-euler.ron")).unwrap();
    assert_eq!(v2.format_version, 3);
    assert_eq!(v2.costume.pau.layers, 3);
    assert!(v2.costume.pau.layer_styles.is_empty());
    let sheets = v2.costume.pau.layer_designs();
    assert_eq!(sheets.len(), 3);
    for d in &sheets {
        assert_eq!(d.length, one.costume.pau.length);
        assert_eq!(d.fabric, one.costume.pau.fabric);
        assert_eq!(d.print, one.costume.pau.print);
    }
    // a v3 file: short over long, a chiffon middle layer, a solid outer one
    let v3 = Project::load(&fixtures_dir().join("v3-short-over-long.ron")).unwrap();
    let sheets = v3.costume.pau.layer_designs();
    assert_eq!(sheets.len(), 3);
    assert_eq!(sheets[0].length, pattern::FinishedLength::MidCalf);
    assert_eq!(sheets[1].length, pattern::FinishedLength::Custom(0.55));
    assert_eq!(sheets[2].length, pattern::FinishedLength::Custom(0.4));
    assert_eq!(sheets[1].fabric.preset, pattern::FabricPreset::Chiffon);
    assert_eq!(sheets[2].fabric, v3.costume.pau.fabric);
    assert_eq!(sheets[2].print.pattern, pattern::PrintPattern::Solid);
    let text = v3.to_ron_string().unwrap();
    assert!(text.contains("layer_styles: ["), "{text}");
    assert_eq!(Project::from_ron_str(&text, "resaved").unwrap(), v3);
    // a one-layer project writes no layer_styles (a v3 file of one layer reads like v2's)
    assert!(
        !Project::default()
            .to_ron_string()
            .unwrap()
            .contains("layer_styles")
    );
    // v2 allowed 8 layers of one sheet; more than 5 real ones are refused naming the field
    let text = fs::read_to_string(fixtures_dir().join("v2-three-layers.ron"))
        .unwrap()
        .replace("layers: 3,", "layers: 8,");
    let e = Project::from_ron_str(&text, "eight.ron").unwrap_err();
    assert!(
        matches!(e, ProjectError::Migration { version: 2, .. }),
        "{e}"
    );
    assert!(e.to_string().contains("costume.pau.layers: 8"), "{e}");
    // and a v3 file of 6 is an invalid design naming the field
    let six = Project::default()
        .to_ron_string()
        .unwrap()
        .replace("layers: 1,", "layers: 6,");
    let e = Project::from_ron_str(&six, "six.ron").unwrap_err();
    assert!(e.to_string().contains("layers"), "{e}");
}

#[test]
fn broken_files_name_line_and_column() {
    let good = Project::default().to_ron_string().unwrap();
    // cut the file in the middle
    let cut = &good[..good.len() / 2];
    match Project::from_ron_str(cut, "cut.ron") {
        Err(ProjectError::Parse { origin, line, .. }) => {
            assert_eq!(origin, "cut.ron");
            assert!(line > 1);
        }
        other => panic!("expected a parse error, got {other:?}"),
    }
    // a mistyped value on a known line
    let bad = good.replace("frame_rate_hz: 60.0", "frame_rate_hz: \"sixty\"");
    assert_ne!(bad, good);
    let line_of = bad.lines().position(|l| l.contains("\"sixty\"")).unwrap() + 1;
    match Project::from_ron_str(&bad, "typo.ron") {
        Err(e @ ProjectError::Parse { .. }) => {
            let ProjectError::Parse { line, .. } = e else {
                unreachable!()
            };
            assert_eq!(line, line_of, "{e}");
            assert!(
                e.to_string().starts_with(&format!("typo.ron:{line_of}:")),
                "{e}"
            );
        }
        other => panic!("expected a parse error, got {other:?}"),
    }
    // no version at all
    assert!(matches!(
        Project::from_ron_str("(name: \"x\")", "nov.ron"),
        Err(ProjectError::Parse { .. })
    ));
    // an out-of-range value
    let neg = good.replace("frame_rate_hz: 60.0", "frame_rate_hz: -1.0");
    let e = Project::from_ron_str(&neg, "neg.ron").unwrap_err();
    assert!(
        matches!(e, ProjectError::Invalid { .. }) && e.to_string().contains("frame_rate_hz"),
        "{e}"
    );
}

#[test]
fn newer_versions_are_refused() {
    let text = Project::default().to_ron_string().unwrap().replace(
        &format!("format_version: {FORMAT_VERSION}"),
        "format_version: 99",
    );
    let e = Project::from_ron_str(&text, "future.ron").unwrap_err();
    assert!(matches!(
        e,
        ProjectError::NewerVersion {
            found: 99,
            supported: FORMAT_VERSION,
            ..
        }
    ));
    assert!(e.to_string().contains("newer"), "{e}");
}

#[test]
fn a_failed_load_leaves_the_open_project_and_the_file_untouched() {
    let dir = scratch("untouched");
    let open = edited_project();
    let before = open.clone();
    let path = dir.join("broken.ron");
    fs::write(&path, "(format_version: 2, name: ").unwrap();
    let mut current = open;
    match Project::load(&path) {
        Ok(p) => current = p,
        Err(e) => assert!(matches!(e, ProjectError::Parse { .. })),
    }
    assert_eq!(current, before);
    assert_eq!(
        fs::read_to_string(&path).unwrap(),
        "(format_version: 2, name: "
    );
    assert!(matches!(
        Project::load(&dir.join("missing.ron")),
        Err(ProjectError::Read { .. })
    ));
}

#[test]
fn a_failed_save_leaves_what_was_there_and_no_temporary_file() {
    let dir = scratch("atomic");
    // a folder with a file in it where the project should go: the final rename fails
    let path = dir.join("p.ron");
    fs::create_dir(&path).unwrap();
    fs::write(path.join("keep.txt"), "kept").unwrap();
    let e = edited_project().save(&path).unwrap_err();
    assert!(matches!(e, ProjectError::Write { .. }), "{e}");
    assert_eq!(fs::read_to_string(path.join("keep.txt")).unwrap(), "kept");
    assert!(left_over_temps(&path).is_empty());
    assert_eq!(
        fs::read_dir(&dir).unwrap().count(),
        1,
        "no temporary file left"
    );
}

#[cfg(unix)]
#[test]
fn saving_a_symlinked_project_updates_its_target() {
    let dir = scratch("symlink");
    let real = dir.join("real.ron");
    Project::default().save(&real).unwrap();
    let link = dir.join("link.ron");
    std::os::unix::fs::symlink("real.ron", &link).unwrap();
    edited_project().save(&link).unwrap();
    assert!(
        fs::symlink_metadata(&link)
            .unwrap()
            .file_type()
            .is_symlink()
    );
    assert_eq!(Project::load(&real).unwrap(), edited_project());
}

#[test]
fn struct_names_in_a_hand_written_file_are_accepted() {
    let text = Project::default().to_ron_string().unwrap();
    let named = format!("Project{}", text.trim_start());
    assert_eq!(
        Project::from_ron_str(&named, "named.ron").unwrap(),
        Project::default()
    );
}

#[test]
fn substeps_per_frame_counts_what_the_solver_really_takes() {
    let mut sim = Project::default().simulation;
    // XPBD: one 1/60 s step a frame, split into 1/360 s substeps (10 of 1/600 s before
    // session 11, whose friction change let 7 keep the strain goal; 6 since session 13's
    // touch-up after the last capsule projection).
    assert_eq!(sim.solver.integrator, cloth_core::Integrator::Xpbd);
    assert_eq!(sim.substeps_per_frame(), 6);
    sim.use_integrator(cloth_core::Integrator::Euler);
    assert_eq!(sim.substeps_per_frame(), 32);
    sim.use_integrator(cloth_core::Integrator::ImplicitEuler);
    assert_eq!(sim.substeps_per_frame(), 4);
}

#[test]
fn a_file_without_the_self_contact_setting_loads_with_it_off_and_keeps_an_on() {
    for name in ["v1-default.ron", "v2-fb-euler.ron"] {
        let p = Project::load(&fixtures_dir().join(name)).unwrap();
        let sc = p.simulation.solver.self_contact;
        assert!(!sc.enabled, "{name}");
        assert_eq!(sc, cloth_core::SelfContactSettings::default(), "{name}");
    }
    let mut p = Project::default();
    p.simulation.solver.self_contact.enabled = true;
    p.simulation.solver.self_contact.thickness = 0.005;
    let text = p.to_ron_string().unwrap();
    assert!(text.contains("self_contact"), "{text}");
    let back = Project::from_ron_str(&text, "saved").unwrap();
    assert!(back.simulation.solver.self_contact.enabled);
    assert_eq!(back, p);
}
