//! What the CLI tests share: the built `hula-cad` binary run as a user runs it, scratch folders
//! and the coarse default project the quick runs use. Each test file takes it with
//! `pub mod common;` (public, so a file that uses only some of it is not told the rest is
//! unused).

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The `hula-cad` binary of this build, as a command to add arguments to.
pub fn hula_cad() -> Command {
    Command::new(env!("CARGO_BIN_EXE_hula-cad"))
}

/// Runs `hula-cad args` and gives its exit code (-1 when killed by a signal), stdout and
/// stderr.
pub fn run(args: &[&str]) -> (i32, String, String) {
    let out = hula_cad()
        .args(args)
        .output()
        .expect("the hula-cad binary runs");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// Runs `hula-cad args` in the folder `dir`.
pub fn run_in(args: &[&str], dir: &Path) -> Output {
    hula_cad()
        .args(args)
        .current_dir(dir)
        .output()
        .expect("the hula-cad binary runs")
}

/// Its stderr as text.
pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Runs `command`, asserts that it succeeded (its stderr in the message) and gives its stdout.
pub fn stdout_of(command: &mut Command) -> Vec<u8> {
    let out = command.output().expect("the hula-cad binary runs");
    assert!(
        out.status.success(),
        "{command:?}: {}, stderr: {}",
        out.status,
        stderr(&out)
    );
    out.stdout
}

/// Runs `command`, asserts that it succeeded and gives the one JSON value it printed.
pub fn json_of(command: &mut Command) -> serde_json::Value {
    serde_json::from_slice(&stdout_of(command)).expect("one JSON value on stdout")
}

/// Runs `command`, asserts that it failed with exit code `code` (`None`: any failure) and gives
/// its stderr.
pub fn stderr_of_failure(command: &mut Command, code: Option<i32>) -> String {
    let out = command.output().expect("the hula-cad binary runs");
    let err = stderr(&out);
    match code {
        Some(c) => assert_eq!(out.status.code(), Some(c), "{command:?}: stderr {err}"),
        None => assert!(!out.status.success(), "{command:?} succeeded: stderr {err}"),
    }
    err
}

/// An empty folder `name` under the build's scratch folder (emptied if it was there).
pub fn scratch(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The default project on a coarse mesh (5 cm, no render subdivision): quick to build and run.
pub fn coarse_project() -> project::Project {
    let mut p = project::Project::default();
    p.simulation.mesh.spacing_m = 0.05;
    p.simulation.mesh.render_subdivisions = 1;
    p
}
