//! What loading refuses before it could hang or run out of memory, the absurd values it
//! names, and the unknown fields it warns about.

use project::{MAX_PROJECT_BYTES, Project, ProjectError};
use std::fs;
use std::path::{Path, PathBuf};

fn scratch(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("loading-limits-{name}"));
    let _ = fs::remove_dir_all(&dir);
    fs::create_dir_all(&dir).unwrap();
    dir
}

/// The default project's text with `from` replaced by `to` (which must occur).
fn default_text_with(from: &str, to: &str) -> String {
    let text = Project::default().to_ron_string().unwrap();
    assert!(text.contains(from), "{from} not in the default project");
    text.replacen(from, to, 1)
}

#[cfg(unix)]
#[test]
fn a_fifo_is_refused_without_reading() {
    let dir = scratch("fifo");
    let fifo = dir.join("pau.ron");
    let made = std::process::Command::new("mkfifo").arg(&fifo).status();
    if !made.is_ok_and(|s| s.success()) {
        eprintln!("skipped: mkfifo is not available");
        return;
    }
    // opening a FIFO for reading blocks until a writer comes: refused before opening
    let e = Project::load(&fifo).unwrap_err();
    assert!(matches!(e, ProjectError::NotAFile { .. }), "{e}");
    assert!(e.to_string().contains("not a regular file"), "{e}");
}

#[cfg(unix)]
#[test]
fn a_device_is_refused_without_reading() {
    let e = Project::load(Path::new("/dev/zero")).unwrap_err();
    assert!(matches!(e, ProjectError::NotAFile { .. }), "{e}");
    let e = Project::load(Path::new("/tmp")).unwrap_err();
    assert!(matches!(e, ProjectError::NotAFile { .. }), "{e}");
}

#[test]
fn a_file_larger_than_a_project_is_refused_before_reading() {
    let dir = scratch("large");
    let path = dir.join("huge.ron");
    // sparse: no disk is used
    fs::File::create(&path)
        .unwrap()
        .set_len(MAX_PROJECT_BYTES + 1)
        .unwrap();
    let e = Project::load(&path).unwrap_err();
    assert!(matches!(e, ProjectError::TooLarge { .. }), "{e}");
    assert!(e.to_string().contains("huge.ron"), "{e}");
}

#[test]
fn each_absurd_value_that_hung_a_run_is_refused_with_its_field_and_range() {
    let cases = [
        (
            "dt: 0.016666666666666666,",
            "dt: 1e300,",
            "simulation.solver.dt",
        ),
        (
            "dt: 0.016666666666666666,",
            "dt: 1e-300,",
            "simulation.solver.dt",
        ),
        (
            "frame_rate_hz: 60.0,",
            "frame_rate_hz: 1e300,",
            "simulation.frame_rate_hz",
        ),
        (
            "frame_rate_hz: 60.0,",
            "frame_rate_hz: 1e9,",
            "simulation.frame_rate_hz",
        ),
        (
            "frame_rate_hz: 60.0,",
            "frame_rate_hz: 1e-6,",
            "simulation.frame_rate_hz",
        ),
        (
            "iterations: 1,",
            "iterations: 4294967295,",
            "simulation.solver.xpbd.iterations",
        ),
        (
            "gravity: (0.0, -9.81, 0.0)",
            "gravity: (0.0, NaN, 0.0)",
            "simulation.solver.gravity.y",
        ),
        (
            "stiffness: 200.0,",
            "stiffness: 1e12,",
            "simulation.solver.contact.stiffness",
        ),
        (
            "amplitude: 0.0,",
            "amplitude: 1e6,",
            "simulation.solver.wind.amplitude",
        ),
    ];
    for (from, to, field) in cases {
        let text = default_text_with(from, to);
        let e = Project::from_ron_str(&text, "absurd.ron").unwrap_err();
        let ProjectError::Invalid { problem, .. } = &e else {
            panic!("{to}: expected an invalid value, got {e}");
        };
        let fields: Vec<String> = problem.values.iter().map(|v| v.field()).collect();
        assert_eq!(fields, [field], "{to}");
        let message = e.to_string();
        assert!(
            message.contains(field) && message.contains("must be") && message.contains(" to "),
            "{message}"
        );
    }
}

#[test]
fn unknown_fields_are_named_with_their_line() {
    let text = default_text_with(
        "frame_rate_hz: 60.0,",
        "frame_rate_hz: 60.0,\n        frame_rat_hz: 30.0,",
    );
    let line = text
        .lines()
        .position(|l| l.contains("frame_rat_hz"))
        .unwrap()
        + 1;
    let (p, unknown) = Project::from_ron_str_checked(&text, "typo.ron").unwrap();
    assert_eq!(p, Project::default());
    assert_eq!(unknown.len(), 1, "{unknown:?}");
    assert_eq!(unknown[0].path, "simulation.frame_rat_hz");
    assert_eq!(unknown[0].line, line);
    let w = unknown[0].to_string();
    assert!(
        w.starts_with(&format!("typo.ron:{line}:")) && w.contains("frame_rat_hz"),
        "{w}"
    );
    let (_, none) =
        Project::from_ron_str_checked(&Project::default().to_ron_string().unwrap(), "ok.ron")
            .unwrap();
    assert!(none.is_empty(), "{none:?}");
}

#[test]
fn load_checked_reads_a_file_and_names_its_unknown_fields() {
    let dir = scratch("checked");
    let path = dir.join("typo.ron");
    fs::write(
        &path,
        default_text_with("looping: true,", "looping: true,\n        lopping: false,"),
    )
    .unwrap();
    let (_, unknown) = Project::load_checked(&path).unwrap();
    assert_eq!(
        unknown.iter().map(|u| u.path.as_str()).collect::<Vec<_>>(),
        ["motion.lopping"]
    );
}
