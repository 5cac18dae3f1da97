//! `hula-cad bench scaling`: wall time per simulated second against the number of points, for
//! FB Euler and XPBD on tubes of the pa'u tube's make and proportions ([`scenes::pau_tube`] at
//! 2 cm, its top ring attached, at rest over the hips' capsules; 1k points to 64k by default), with the log-log slope of each line.
//!
//! Each size is measured on every thread count asked for (1 and 2 by default) back to back, so
//! that the ratios come from one sitting; the JSON gives the speed-up over one thread per size.

use super::plot::{self, Axes, Line};
use super::run::simulate;
use super::{CliError, CliResult};
use cloth_core::Integrator;
use cloth_core::scenes::{self, BenchScene, PAU_COLUMNS, PAU_ROWS, PAU_SPACING, Scene};
use serde::Serialize;
use std::path::Path;

/// The integrators measured and their substep Δt, s: FB Euler at the tube's 1/1920 s, XPBD at
/// the default project's 1/60 s step (split by cloth-core's default `max_substep` into ten
/// substeps of 1/600 s; the default project's own is 1/420 s since session 11).
pub const INTEGRATORS: [(Integrator, f64); 2] = [
    (Integrator::FbEuler, 1.0 / 1920.0),
    (Integrator::Xpbd, 1.0 / 60.0),
];

/// One measured size.
#[derive(Serialize, Debug, Clone)]
pub struct ScalingRow {
    /// Serialised by its command-line name.
    pub integrator: Integrator,
    /// Threads the step ran on.
    pub threads: usize,
    /// Mass points.
    pub points: usize,
    /// Tube columns × rows.
    pub columns: usize,
    pub rows: usize,
    /// Substep Δt, s.
    pub dt: f64,
    /// Wall seconds per simulated second.
    pub wall_s_per_sim_s: f64,
    /// Points times substeps per wall second.
    pub point_substeps_per_s: f64,
    /// False when the run became NaN or infinite.
    pub finite: bool,
}

/// The slope of one line (log wall time against log points, least squares).
#[derive(Serialize, Debug, Clone)]
pub struct Slope {
    pub integrator: Integrator,
    pub threads: usize,
    /// From `points_min` to `points_max`.
    pub points_min: usize,
    pub points_max: usize,
    /// d log(wall s per sim s) / d log(points); 1 is linear.
    pub slope: f64,
}

/// `scaling.json`.
#[derive(Serialize, Debug, Clone)]
pub struct ScalingReport {
    /// Simulated seconds per size.
    pub seconds: f64,
    /// Thread counts measured.
    pub threads_measured: Vec<usize>,
    /// Whether two threads were measured (`measured`), or why not.
    pub two_threads: String,
    pub rows: Vec<ScalingRow>,
    pub slopes: Vec<Slope>,
    /// Speed-up of each thread count over one thread, per integrator and size (when one thread
    /// was measured).
    pub speedups: Vec<Speedup>,
}

/// Wall time on one thread over wall time on `threads`, for one integrator and size.
#[derive(Serialize, Debug, Clone)]
pub struct Speedup {
    pub integrator: Integrator,
    pub points: usize,
    pub threads: usize,
    /// One thread's wall time over this count's; 2 would be perfect on two threads.
    pub speedup: f64,
}

/// The point counts from `min` to `max`, doubling (1024, 2048, ... 65536 by default).
pub fn sizes(min: usize, max: usize) -> Vec<usize> {
    let mut out = Vec::new();
    let mut n = min.max(16);
    while n <= max {
        out.push(n);
        n *= 2;
    }
    out
}

/// Columns × rows of a tube of about `points` points with the pa'u tube's proportions.
pub fn tube_shape(points: usize) -> (usize, usize) {
    let aspect = PAU_COLUMNS as f64 / PAU_ROWS as f64;
    let rows = ((points as f64 / aspect).sqrt().round() as usize).max(2);
    let columns = (points as f64 / rows as f64).round() as usize;
    (columns.max(8), rows)
}

/// Shortest circumference of a tube, m: a narrower one would start inside the hips.
const MIN_CIRCUMFERENCE_M: f64 = 1.3;

/// The tube of about `points` points, at rest: 2 cm spacing, wider for tubes of fewer than
/// 65 columns (so that it starts outside the hips).
fn tube(points: usize) -> (Scene, usize, usize) {
    let (columns, rows) = tube_shape(points);
    let spacing = PAU_SPACING.max(MIN_CIRCUMFERENCE_M / columns as f64);
    let (cloth, settings, capsules) = scenes::pau_tube(columns, rows, spacing);
    let scene = Scene {
        cloth,
        settings,
        capsules,
        triangles: Vec::new(),
        motion: None,
    };
    (scene, columns, rows)
}

/// Least-squares slope of `ln y` against `ln x`; NaN with fewer than two points.
pub fn log_log_slope(points: &[(f64, f64)]) -> f64 {
    let pts: Vec<(f64, f64)> = points
        .iter()
        .filter(|(x, y)| *x > 0.0 && *y > 0.0 && x.is_finite() && y.is_finite())
        .map(|(x, y)| (x.ln(), y.ln()))
        .collect();
    if pts.len() < 2 {
        return f64::NAN;
    }
    let n = pts.len() as f64;
    let (mx, my) = (
        pts.iter().map(|p| p.0).sum::<f64>() / n,
        pts.iter().map(|p| p.1).sum::<f64>() / n,
    );
    let sxy: f64 = pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    let sxx: f64 = pts.iter().map(|p| (p.0 - mx).powi(2)).sum();
    sxy / sxx
}

/// Measures every size with both integrators on each of `threads`; writes `scaling.json` and
/// `scaling.svg` into `out`.
pub fn run(
    out: &Path,
    min_points: usize,
    max_points: usize,
    seconds: f64,
    threads: &[usize],
) -> CliResult {
    std::fs::create_dir_all(out)
        .map_err(|e| CliError::failure(format!("cannot create {}: {e}", out.display())))?;
    let sizes = sizes(min_points, max_points);
    if sizes.is_empty() {
        return Err(CliError::usage(format!(
            "--min-points {min_points} is above --max-points {max_points}"
        )));
    }
    let mut counts = threads.to_vec();
    counts.sort_unstable();
    counts.dedup();
    if counts.is_empty() || counts[0] == 0 {
        return Err(CliError::usage("--threads takes counts of at least 1"));
    }
    println!(
        "{:<10} {:>7} {:>8} {:>10} {:>16} {:>18}",
        "integrator", "threads", "points", "tube", "wall s / sim s", "point-substeps/s"
    );
    let mut rows = Vec::new();
    for (integrator, dt) in INTEGRATORS {
        for &n in &sizes {
            for &t in &counts {
                let (scene, columns, tube_rows) = tube(n);
                let (r, _) = simulate(scene, integrator, dt, seconds, BenchScene::PauTube, t);
                let row = ScalingRow {
                    integrator,
                    threads: r.threads,
                    points: r.points,
                    columns,
                    rows: tube_rows,
                    dt,
                    wall_s_per_sim_s: r.wall_s_per_sim_s,
                    point_substeps_per_s: r.point_substeps_per_s,
                    finite: r.finite,
                };
                println!(
                    "{:<10} {:>7} {:>8} {:>10} {:>16.4e} {:>18.4e}",
                    row.integrator.name(),
                    row.threads,
                    row.points,
                    format!("{columns}x{tube_rows}"),
                    row.wall_s_per_sim_s,
                    row.point_substeps_per_s
                );
                rows.push(row);
            }
        }
    }
    let line = |rows: &[ScalingRow], i: Integrator, t: usize| -> Vec<(f64, f64)> {
        rows.iter()
            .filter(|r| r.integrator == i && r.threads == t && r.finite)
            .map(|r| (r.points as f64, r.wall_s_per_sim_s))
            .collect()
    };
    let mut slopes = Vec::new();
    for &(i, _) in &INTEGRATORS {
        for &t in &counts {
            let pts = line(&rows, i, t);
            let (lo, hi) = pts.iter().fold((usize::MAX, 0), |(lo, hi), p| {
                (lo.min(p.0 as usize), hi.max(p.0 as usize))
            });
            slopes.push(Slope {
                integrator: i,
                threads: t,
                points_min: lo,
                points_max: hi,
                slope: log_log_slope(&pts),
            });
        }
    }
    let speedups: Vec<Speedup> = rows
        .iter()
        .filter(|r| r.threads > 1)
        .filter_map(|r| {
            let one = rows
                .iter()
                .find(|o| o.threads == 1 && o.integrator == r.integrator && o.points == r.points)?;
            Some(Speedup {
                integrator: r.integrator,
                points: r.points,
                threads: r.threads,
                speedup: one.wall_s_per_sim_s / r.wall_s_per_sim_s,
            })
        })
        .collect();
    println!();
    for s in &slopes {
        println!(
            "log-log slope, {} on {} thread(s), {} to {} points: {:.3}",
            s.integrator.name(),
            s.threads,
            s.points_min,
            s.points_max,
            s.slope
        );
    }
    for s in &speedups {
        println!(
            "speed-up of {} threads over one, {} at {} points: {:.2}x",
            s.threads,
            s.integrator.name(),
            s.points,
            s.speedup
        );
    }

    let mut lines: Vec<Line> = Vec::new();
    for &(i, dt) in &INTEGRATORS {
        for &t in &counts {
            lines.push(Line {
                label: format!("{} (dt {:.3e} s), {t} thread(s)", i.name(), dt),
                points: line(&rows, i, t),
            });
        }
    }
    let two_threads = if counts.contains(&2) {
        "measured".to_string()
    } else {
        "not measured: --threads did not ask for 2".to_string()
    };
    let report = ScalingReport {
        seconds,
        threads_measured: counts,
        two_threads,
        rows,
        slopes,
        speedups,
    };
    let json =
        serde_json::to_string_pretty(&report).map_err(|e| CliError::failure(e.to_string()))?;
    let json_path = out.join("scaling.json");
    std::fs::write(&json_path, json)
        .map_err(|e| CliError::failure(format!("cannot write {}: {e}", json_path.display())))?;
    plot::log_log(
        &out.join("scaling.svg"),
        &Axes {
            title: "Scaling: wall time per simulated second against points (tubes at 2 cm)",
            x_desc: "points",
            y_desc: "wall time per simulated second (s)",
        },
        &lines,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_double_and_tubes_have_about_that_many_points() {
        assert_eq!(sizes(1024, 65536).len(), 7);
        assert_eq!(sizes(1024, 65536)[6], 65536);
        assert!(sizes(4096, 1024).is_empty());
        for n in sizes(1024, 65536) {
            let (c, r) = tube_shape(n);
            let got = c * r;
            assert!(got.abs_diff(n) * 50 < n, "{n}: {c}x{r} = {got}");
        }
    }

    #[test]
    fn the_slope_of_a_power_law_is_its_exponent() {
        let pts: Vec<(f64, f64)> = [1e3, 2e3, 4e3, 8e3]
            .iter()
            .map(|&x: &f64| (x, 3e-6 * x.powf(1.25)))
            .collect();
        assert!((log_log_slope(&pts) - 1.25).abs() < 1e-12);
        assert!(log_log_slope(&pts[..1]).is_nan());
    }

    #[test]
    fn a_tiny_range_writes_the_json_and_the_plot() {
        let out = std::env::temp_dir().join(format!("hula-scaling-{}", std::process::id()));
        run(&out, 256, 512, 1.0 / 60.0, &[2, 1]).unwrap();
        let json: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(out.join("scaling.json")).unwrap())
                .unwrap();
        let rows = json["rows"].as_array().unwrap();
        assert_eq!(
            rows.len(),
            8,
            "two sizes, two integrators, two thread counts"
        );
        assert_eq!(json["threads_measured"], serde_json::json!([1, 2]));
        assert_eq!(rows[1]["threads"], 2);
        assert!(
            rows.iter()
                .all(|r| r["wall_s_per_sim_s"].as_f64().unwrap() > 0.0)
        );
        assert!(rows.iter().all(|r| r["finite"].as_bool().unwrap()));
        assert_eq!(json["slopes"].as_array().unwrap().len(), 4);
        assert!(json["slopes"][0]["slope"].as_f64().unwrap().is_finite());
        assert_eq!(json["two_threads"], "measured");
        let speedups = json["speedups"].as_array().unwrap();
        assert_eq!(speedups.len(), 4, "two sizes, two integrators");
        assert!(
            speedups
                .iter()
                .all(|s| s["speedup"].as_f64().unwrap() > 0.0)
        );
        let svg = std::fs::read_to_string(out.join("scaling.svg")).unwrap();
        assert!(svg.contains("<svg") && svg.contains("xpbd"));
        std::fs::remove_dir_all(&out).ok();
    }
}
