//! Inputs that used to hang or fail silently: each now ends at once with a message and its exit
//! code (2 for bad input, 1 for a failure).

pub mod common;

use common::{coarse_project, run_in as hula_cad, stderr};
use std::fs;
use std::path::{Path, PathBuf};
use std::process::Command;

fn scratch(name: &str) -> PathBuf {
    common::scratch(&format!("absurd-cli-{name}"))
}

/// A coarse default project with `edit` applied, saved to `dir/name`.
fn project_file(dir: &Path, name: &str, edit: impl FnOnce(&mut project::Project)) -> String {
    let mut p = coarse_project();
    edit(&mut p);
    let text = ron::Options::default()
        .to_string_pretty(&p, project::pretty_config())
        .unwrap();
    fs::write(dir.join(name), text).unwrap();
    name.to_string()
}

#[test]
fn each_former_hang_of_simulate_is_refused_naming_the_field() {
    let dir = scratch("hangs");
    let cases: Vec<(String, &str)> = vec![
        (
            project_file(&dir, "dt-huge.ron", |p| p.simulation.solver.dt = 1e300),
            "simulation.solver.dt",
        ),
        (
            project_file(&dir, "dt-tiny.ron", |p| p.simulation.solver.dt = 1e-300),
            "simulation.solver.dt",
        ),
        (
            project_file(&dir, "rate-huge.ron", |p| {
                p.simulation.frame_rate_hz = 1e300
            }),
            "simulation.frame_rate_hz",
        ),
        (
            project_file(&dir, "rate-1e9.ron", |p| p.simulation.frame_rate_hz = 1e9),
            "simulation.frame_rate_hz",
        ),
        (
            project_file(&dir, "rate-tiny.ron", |p| p.simulation.frame_rate_hz = 1e-6),
            "simulation.frame_rate_hz",
        ),
        (
            project_file(&dir, "iterations.ron", |p| {
                p.simulation.solver.xpbd.iterations = u32::MAX
            }),
            "simulation.solver.xpbd.iterations",
        ),
    ];
    for (file, field) in cases {
        let o = hula_cad(&["simulate", &file, "--seconds", "0.1"], &dir);
        assert_eq!(o.status.code(), Some(2), "{file}: {}", stderr(&o));
        let e = stderr(&o);
        assert!(e.contains(field) && e.contains("must be"), "{file}: {e}");
    }
    for substep in ["1e-300", "1e300"] {
        let o = hula_cad(
            &["simulate", "--seconds", "0.1", "--substep", substep],
            &dir,
        );
        assert_eq!(
            o.status.code(),
            Some(2),
            "--substep {substep}: {}",
            stderr(&o)
        );
        assert!(
            stderr(&o).contains("simulation.solver.dt"),
            "{}",
            stderr(&o)
        );
    }
}

#[test]
fn too_many_substeps_per_frame_is_a_clear_error() {
    let dir = scratch("work");
    let file = project_file(&dir, "slow.ron", |p| {
        p.simulation.use_integrator(cloth_core::Integrator::FbEuler);
        p.simulation.frame_rate_hz = 1.0;
        p.simulation.solver.dt = 1e-5;
    });
    let o = hula_cad(&["simulate", &file, "--seconds", "0.1"], &dir);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("substeps per frame"), "{}", stderr(&o));
}

#[cfg(unix)]
#[test]
fn a_fifo_or_a_device_as_the_project_is_refused_before_reading() {
    let dir = scratch("fifo");
    let made = Command::new("mkfifo").arg(dir.join("pipe.ron")).status();
    let mut inputs = vec!["/dev/zero"];
    if made.is_ok_and(|s| s.success()) {
        inputs.push("pipe.ron");
    } else {
        eprintln!("skipped the FIFO: mkfifo is not available");
    }
    for input in inputs {
        let o = hula_cad(&["simulate", input, "--seconds", "0.1"], &dir);
        assert_eq!(o.status.code(), Some(2), "{input}: {}", stderr(&o));
        assert!(
            stderr(&o).contains("not a regular file"),
            "{input}: {}",
            stderr(&o)
        );
    }
    let avatar = project_file(&dir, "zero-avatar.ron", |p| {
        p.avatar = project::AvatarChoice::Gltf {
            path: "/dev/zero".into(),
        }
    });
    let print = project_file(&dir, "zero-print.ron", |p| {
        p.costume.pau.print = pattern::PrintSpec::image("/dev/zero", [30.0, 30.0]);
    });
    for file in [avatar, print] {
        let o = hula_cad(&["simulate", &file, "--seconds", "0.1"], &dir);
        assert_eq!(o.status.code(), Some(2), "{file}: {}", stderr(&o));
        assert!(
            stderr(&o).contains("not a regular file"),
            "{file}: {}",
            stderr(&o)
        );
    }
}

#[test]
fn absurd_forces_are_refused_and_a_blow_up_within_range_exits_1() {
    let dir = scratch("forces");
    for (file, field) in [
        (
            project_file(&dir, "stiff.ron", |p| {
                p.simulation.solver.contact.stiffness = 1e12
            }),
            "contact.stiffness",
        ),
        (
            project_file(&dir, "wind.ron", |p| {
                p.simulation.solver.wind.amplitude = 1e6
            }),
            "wind.amplitude",
        ),
        (
            project_file(&dir, "nan-gravity.ron", |p| {
                p.simulation.solver.gravity.y = f64::NAN
            }),
            "gravity.y",
        ),
    ] {
        let o = hula_cad(&["simulate", &file, "--seconds", "0.1"], &dir);
        assert_eq!(o.status.code(), Some(2), "{file}: {}", stderr(&o));
        assert!(stderr(&o).contains(field), "{file}: {}", stderr(&o));
    }
    // explicit Euler far past its stability limit: the report says so and the run fails
    let file = project_file(&dir, "explodes.ron", |p| {
        p.simulation.use_integrator(cloth_core::Integrator::Euler);
        p.simulation.stiffness_cap_n_per_m = None;
        p.simulation.solver.dt = 0.01;
    });
    let o = hula_cad(
        &["simulate", &file, "--seconds", "0.2", "--report", "r.json"],
        &dir,
    );
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let r: serde_json::Value =
        serde_json::from_str(&fs::read_to_string(dir.join("r.json")).unwrap()).unwrap();
    assert_ne!(r["blow_up"]["verdict"], "stable", "{}", r["blow_up"]);
}

#[test]
fn a_sound_run_reports_a_stable_verdict() {
    let dir = scratch("stable");
    let file = project_file(&dir, "ok.ron", |_| {});
    let o = hula_cad(
        &["simulate", &file, "--seconds", "0.2", "--report", "r.json"],
        &dir,
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let r: serde_json::Value =
        serde_json::from_str(&fs::read_to_string(dir.join("r.json")).unwrap()).unwrap();
    let b = &r["blow_up"];
    assert_eq!(b["verdict"], "stable", "{b}");
    let stretch = b["max_stretch_ratio"].as_f64().unwrap();
    assert!(stretch > 1.0 && stretch < 2.0, "{b}");
    assert!(b["energy_growth"].as_f64().unwrap() >= 0.0, "{b}");
}

#[test]
fn an_unknown_field_is_warned_about_with_its_line() {
    let dir = scratch("unknown");
    let text = project::Project::default()
        .to_ron_string()
        .unwrap()
        .replacen(
            "looping: true,",
            "looping: true,\n        lopping: false,",
            1,
        );
    let line = text.lines().position(|l| l.contains("lopping")).unwrap() + 1;
    fs::write(dir.join("typo.ron"), text).unwrap();
    // the substep is refused after loading: the warning comes without a run
    let o = hula_cad(
        &[
            "simulate",
            "typo.ron",
            "--seconds",
            "0.05",
            "--substep",
            "1e-300",
        ],
        &dir,
    );
    let e = stderr(&o);
    assert!(
        e.contains(&format!("typo.ron:{line}: unknown field `motion.lopping`")),
        "{e}"
    );
}

#[cfg(feature = "gui")]
#[test]
fn render_of_an_unbuildable_project_exits_2_and_of_a_non_finite_one_1() {
    let dir = scratch("render");
    let missing = project_file(&dir, "missing-avatar.ron", |p| {
        p.avatar = project::AvatarChoice::Gltf {
            path: "no-such-avatar.glb".into(),
        }
    });
    let o = hula_cad(&["render", &missing, "--out", "x.png"], &dir);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("no-such-avatar.glb"), "{}", stderr(&o));

    let nan = project_file(&dir, "explodes.ron", |p| {
        p.simulation.use_integrator(cloth_core::Integrator::Euler);
        p.simulation.stiffness_cap_n_per_m = None;
        p.simulation.solver.dt = 0.1;
    });
    let o = hula_cad(&["render", &nan, "--time", "0.5", "--out", "nan.png"], &dir);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(stderr(&o).contains("NaN or infinite"), "{}", stderr(&o));
    assert!(!dir.join("nan.png").exists());
}

#[cfg(all(feature = "gui", target_os = "linux"))]
#[test]
fn render_to_a_full_disk_exits_1() {
    if std::env::var_os("DISPLAY").is_none() && std::env::var_os("WAYLAND_DISPLAY").is_none() {
        eprintln!("skipping: no DISPLAY (run under xvfb-run to check the renderer)");
        return;
    }
    let dir = scratch("full");
    let o = hula_cad(
        &[
            "render",
            "--time",
            "0",
            "--size",
            "64x64",
            "--out",
            "/dev/full",
        ],
        &dir,
    );
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(stderr(&o).contains("/dev/full"), "{}", stderr(&o));
}
