//! `hula-cad bench run`: the JSON fields, the positions CSV, and exit code 2 for bad input.

pub mod common;

use common::{hula_cad, json_of, stderr_of_failure};

#[test]
fn bench_run_prints_the_json_fields_and_writes_positions() {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("pos.csv");
    let v = json_of(
        hula_cad()
            .args([
                "bench",
                "run",
                "--scene",
                "sheet-swing",
                "--integrator",
                "xpbd",
                "--dt",
                "0.005",
            ])
            .args(["--seconds", "0.1", "--json", "--positions-csv"])
            .arg(&csv),
    );
    let obj = v.as_object().unwrap();
    let mut keys: Vec<&str> = obj.keys().map(|k| k.as_str()).collect();
    keys.sort();
    assert_eq!(
        keys,
        [
            "best_cpu_s_per_sim_s",
            "best_wall_s_per_sim_s",
            "cpu_s_per_sim_s",
            "dt",
            "finite",
            "integrator",
            "max_penetration_m",
            "point_substeps_per_s",
            "points",
            "repeats",
            "scene",
            "self_intersections",
            "strain_max",
            "threads",
            "wall_s_per_sim_s"
        ]
    );
    // one run: its own times are the median and the best
    assert_eq!(v["repeats"], 1);
    assert_eq!(v["best_wall_s_per_sim_s"], v["wall_s_per_sim_s"]);
    assert_eq!(v["best_cpu_s_per_sim_s"], v["cpu_s_per_sim_s"]);
    assert_eq!(v["threads"], 1);
    assert_eq!(v["scene"], "sheet-swing");
    assert_eq!(v["integrator"], "xpbd");
    assert_eq!(v["dt"], 0.005);
    assert_eq!(v["points"], 289);
    assert_eq!(v["finite"], true);
    assert!(v["wall_s_per_sim_s"].as_f64().unwrap() > 0.0);
    assert!(v["point_substeps_per_s"].as_f64().unwrap() > 0.0);
    assert_eq!(v["max_penetration_m"], 0.0);
    // the soft sheet (50 N/m) hangs stretched by its own weight, not torn
    let strain = v["strain_max"].as_f64().unwrap();
    assert!(strain > 1e-3 && strain < 1.0, "strain_max {strain}");
    // a sheet swinging down for 0.1 s does not fold through itself
    assert_eq!(v["self_intersections"], 0);

    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("index,x,y,z"));
    let rows: Vec<&str> = lines.collect();
    assert_eq!(rows.len(), 289);
    let last: Vec<f64> = rows[288].split(',').map(|f| f.parse().unwrap()).collect();
    assert_eq!(last[0], 288.0);
    assert!(last[2] < 0.0, "the sheet fell: y = {}", last[2]);
}

#[test]
fn repeated_runs_report_their_median_and_best_times_and_the_same_positions() {
    let dir = tempfile::tempdir().unwrap();
    let run = |repeat: &str| {
        let args = "--scene sheet-swing --integrator rk4 --dt 0.005 --seconds 0.1 --repeat";
        let args: Vec<&str> = args.split(' ').chain([repeat]).collect();
        run_with_positions(dir.path(), &format!("pos-{repeat}"), &args)
    };
    let (one, one_csv) = run("1");
    let (three, three_csv) = run("3");
    assert_eq!(three["repeats"], 3);
    let f = |key: &str| three[key].as_f64().unwrap();
    assert!(f("best_wall_s_per_sim_s") > 0.0);
    assert!(f("best_wall_s_per_sim_s") <= f("wall_s_per_sim_s"));
    if cfg!(target_os = "linux") {
        // the CPU time of the loop, from the system's per-thread counters
        assert!(f("best_cpu_s_per_sim_s") > 0.0);
        assert!(f("best_cpu_s_per_sim_s") <= f("cpu_s_per_sim_s"));
    }
    // every run starts from a fresh scene: the same results, the same bits
    assert_eq!(one_csv, three_csv);
    for key in ["finite", "strain_max", "max_penetration_m", "points"] {
        assert_eq!(one[key], three[key], "{key}");
    }
    assert_zero_is_a_usage_error("--repeat");
}

#[test]
fn two_threads_write_the_same_positions_as_one() {
    let dir = tempfile::tempdir().unwrap();
    let run = |threads: &str| {
        let args = "--scene drape-capsules --grid 16x8 --integrator fb-euler --dt 0.0005";
        let args: Vec<&str> = args
            .split(' ')
            .chain(["--seconds", "0.05", "--threads", threads])
            .collect();
        let (v, csv) = run_with_positions(dir.path(), &format!("pos-{threads}"), &args);
        assert_eq!(v["threads"].to_string(), threads);
        csv
    };
    let (one, two) = (run("1"), run("2"));
    assert_eq!(one.lines().count(), 16 * 8 + 1);
    assert_eq!(one, two, "the same bits on two threads");
    assert_zero_is_a_usage_error("--threads");
}

#[test]
fn sheet_stiff_runs_and_stretches_far_less_than_sheet_swing() {
    let run = |scene: &str| {
        let v = json_of(
            hula_cad()
                .args(["bench", "run", "--scene", scene, "--integrator", "rk4"])
                .args(["--dt", "2e-5", "--seconds", "0.2", "--json"]),
        );
        assert_eq!(v["scene"], scene);
        assert_eq!(v["finite"], true);
        v["strain_max"].as_f64().unwrap()
    };
    let stiff = run("sheet-stiff");
    let soft = run("sheet-swing");
    // 12,000 N/m against 50 N/m: two orders of magnitude less stretch after 0.2 s of fall
    // (measured 0.09 % against 15 %)
    assert!(
        stiff > 0.0 && stiff < 0.01 * soft,
        "stiff {stiff}, soft {soft}"
    );
}

#[test]
fn drape_capsules_takes_a_grid() {
    let v = json_of(
        hula_cad()
            .args([
                "bench",
                "run",
                "--scene",
                "drape-capsules",
                "--grid",
                "8x5",
                "--integrator",
                "fb-euler",
            ])
            .args(["--dt", "0.001", "--seconds", "0.05", "--json"]),
    );
    assert_eq!(v["points"], 40);
}

/// `hula-cad bench run ARGS --json --positions-csv DIR/NAME.csv`: its JSON and the CSV's text.
fn run_with_positions(
    dir: &std::path::Path,
    name: &str,
    args: &[&str],
) -> (serde_json::Value, String) {
    let csv = dir.join(format!("{name}.csv"));
    let v = json_of(
        hula_cad()
            .args(["bench", "run"])
            .args(args)
            .args(["--json", "--positions-csv"])
            .arg(&csv),
    );
    (v, std::fs::read_to_string(&csv).unwrap())
}

/// A `bench run` with `flag 0` exits with code 2 naming the flag.
fn assert_zero_is_a_usage_error(flag: &str) {
    let args = [
        "--scene",
        "sheet-swing",
        "--integrator",
        "rk4",
        "--dt",
        "0.001",
    ];
    assert_usage_error(&[&["bench", "run"][..], &args, &[flag, "0"]].concat(), flag);
}

fn assert_usage_error(args: &[&str], needle: &str) {
    let err = stderr_of_failure(hula_cad().args(args), Some(2));
    assert!(
        err.contains(needle),
        "{args:?}: stderr {err:?} lacks {needle:?}"
    );
}

#[test]
fn bad_scene_integrator_or_dt_exit_with_code_2() {
    let base = ["bench", "run", "--seconds", "0.01"];
    let with = |extra: &[&'static str]| -> Vec<&'static str> {
        base.iter().chain(extra).copied().collect()
    };
    assert_usage_error(
        &with(&["--scene", "skirt", "--integrator", "rk4", "--dt", "0.001"]),
        "unknown scene 'skirt'",
    );
    assert_usage_error(
        &with(&[
            "--scene",
            "sheet-swing",
            "--integrator",
            "verlet",
            "--dt",
            "0.001",
        ]),
        "verlet",
    );
    // sheet-swing with RK4 at a bad --dt
    let rk4_at =
        |dt: &'static str| with(&["--scene", "sheet-swing", "--integrator", "rk4", "--dt", dt]);
    assert_usage_error(&rk4_at("0"), "--dt");
    assert_usage_error(&rk4_at("-0.01"), "--dt");
    assert_usage_error(&rk4_at("abc"), "abc");
    assert_usage_error(
        &["bench", "precision", "--scene", "drape-capsules"],
        "sheet-swing",
    );
}
