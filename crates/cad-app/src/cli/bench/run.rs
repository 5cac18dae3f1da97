//! `hula-cad bench run`: one timed configuration.

use super::{CliError, CliResult};
use cloth_core::scenes::{BenchScene, Scene};
use cloth_core::{Cloth, Integrator, SelfIntersections, Solver, SpringKind, StrainScratch};
use serde::Serialize;
use std::io::Write;
use std::path::PathBuf;
use std::time::Instant;

/// One `bench run` configuration (already validated).
pub struct RunConfig {
    pub scene: BenchScene,
    pub integrator: Integrator,
    /// Substep Δt, s.
    pub dt: f64,
    /// Simulated time, s.
    pub seconds: f64,
    pub grid: Option<(usize, usize)>,
    pub positions_csv: Option<PathBuf>,
    pub json: bool,
    /// Cloth-cloth contact over the scene's triangles.
    pub self_contact: bool,
    /// Threads the cloth step runs on.
    pub threads: usize,
    /// Runs of the configuration (at least 1).
    pub repeat: usize,
}

/// What `bench run --json` prints (field names are the command's contract).
#[derive(Serialize, Debug, Clone)]
pub struct RunReport {
    /// Serialised by its command-line name.
    pub scene: BenchScene,
    /// Serialised by its command-line name.
    pub integrator: Integrator,
    /// Substep Δt, s.
    pub dt: f64,
    /// Mass points.
    pub points: usize,
    /// Wall seconds per simulated second (the median of the runs with `--repeat`).
    pub wall_s_per_sim_s: f64,
    /// Points times integrator substeps per wall second (XPBD counts its inner substeps).
    pub point_substeps_per_s: f64,
    /// Deepest penetration of any point into any capsule at the end of any frame, m.
    pub max_penetration_m: f64,
    /// False when a position or velocity became NaN or infinite.
    pub finite: bool,
    /// Pairs of the cloth's triangles (two a grid cell) that share no vertex and cross each
    /// other at the end of the run (exact test, [`cloth_core::SelfIntersections`]; not timed).
    pub self_intersections: usize,
    /// Largest strain (length ÷ rest length − 1) of the structural springs at the end of the
    /// run ([`structural_strain_max`]); NaN when the state is not finite.
    pub strain_max: f64,
    /// Threads the cloth step ran on.
    pub threads: usize,
    /// Runs of the configuration (`--repeat`; 1 by default), each from a fresh scene.
    pub repeats: usize,
    /// The fastest run's wall seconds per simulated second.
    pub best_wall_s_per_sim_s: f64,
    /// CPU seconds of the whole process (every thread) in the timed loop per simulated second,
    /// the median of the runs: on a shared machine the waits for a core do not count, which
    /// wall time counts (`null` where the system does not tell: not Linux).
    pub cpu_s_per_sim_s: Option<f64>,
    /// The least of the runs' CPU seconds per simulated second (`null` as above).
    pub best_cpu_s_per_sim_s: Option<f64>,
}

/// The CPU time all threads of this process have run, s: the sum of each thread's
/// `/proc/self/task/*/schedstat` (nanoseconds); `None` where it cannot be read (not Linux).
fn process_cpu_s() -> Option<f64> {
    let mut ns = 0u64;
    for task in std::fs::read_dir("/proc/self/task").ok()? {
        let stat = std::fs::read_to_string(task.ok()?.path().join("schedstat")).ok()?;
        ns += stat.split_whitespace().next()?.parse::<u64>().ok()?;
    }
    Some(ns as f64 * 1e-9)
}

/// The median of `v` (not empty): the middle value, or the mean of the two middle ones.
fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    0.5 * (v[(n - 1) / 2] + v[n / 2])
}

impl RunReport {
    /// The report of `runs` (not empty) of one configuration: the first's results (every run
    /// gives the same bits) with the runs' median and best times.
    fn of_runs(runs: &[RunReport]) -> RunReport {
        let walls = || runs.iter().map(|r| r.wall_s_per_sim_s);
        let cpus: Option<Vec<f64>> = runs.iter().map(|r| r.cpu_s_per_sim_s).collect();
        let wall = median(walls().collect());
        RunReport {
            wall_s_per_sim_s: wall,
            point_substeps_per_s: runs[0].point_substeps_per_s * runs[0].wall_s_per_sim_s / wall,
            repeats: runs.len(),
            best_wall_s_per_sim_s: walls().fold(f64::INFINITY, f64::min),
            cpu_s_per_sim_s: cpus.clone().map(median),
            best_cpu_s_per_sim_s: cpus.map(|c| c.into_iter().fold(f64::INFINITY, f64::min)),
            ..runs[0].clone()
        }
    }
}

/// Largest strain of the structural springs of `cloth` (every spring of
/// [`SpringKind::Structural`], pinned or attached ends included), 0 without any.
pub fn structural_strain_max(cloth: &Cloth) -> f64 {
    let structural: Vec<u32> = (0..cloth.springs().len() as u32)
        .filter(|&k| cloth.spring_kinds()[k as usize] == SpringKind::Structural)
        .collect();
    StrainScratch::with_capacity(structural.len())
        .measure(cloth, &structural)
        .max
}

/// Frames of 1/60 s (or one substep when Δt is longer): the capsules and waist targets are
/// updated once per frame, as the app does.
pub const FRAME_S: f64 = 1.0 / 60.0;

/// Runs `scene` (built from `name`) with `integrator` at `dt` for `seconds`, in frames, the step
/// on `threads` threads; returns the report and the final cloth. Non-finite states stop the run early (reported
/// `finite: false`).
pub fn simulate(
    mut scene: Scene,
    integrator: Integrator,
    dt: f64,
    seconds: f64,
    name: BenchScene,
    threads: usize,
) -> (RunReport, Cloth) {
    let mut settings = scene.settings;
    settings.integrator = integrator;
    settings.dt = dt;
    let mut solver = Solver::new(settings, &scene.cloth);
    solver.set_threads(threads);
    // cloth-cloth contact over the scene's triangles, on when its settings say so
    solver
        .set_contact_mesh(&scene.triangles)
        .expect("a built-in scene's triangles name its points");
    let total_steps = ((seconds / dt).round() as usize).max(1);
    let steps_per_frame = ((FRAME_S / dt).round() as usize).max(1);
    let inner = if integrator == Integrator::Xpbd {
        settings.xpbd.substeps(dt) as usize
    } else {
        1
    };
    let mut done = 0usize;
    let mut deepest = 0.0f64;
    let mut finite = true;
    let cpu_start = process_cpu_s();
    let start = Instant::now();
    while done < total_steps {
        let n = steps_per_frame.min(total_steps - done);
        if let Some(m) = &scene.motion {
            m.pose(done as f64 * dt, &mut scene.cloth, &mut scene.capsules);
        }
        let r = solver.advance(&mut scene.cloth, &scene.capsules, n as f64 * dt);
        done += r.substeps;
        deepest = deepest.max(r.max_penetration_m);
        if !r.finite {
            finite = false;
            break;
        }
    }
    let wall = start.elapsed().as_secs_f64();
    let cpu = process_cpu_s()
        .zip(cpu_start)
        .map(|(end, start)| end - start);
    let self_intersections =
        SelfIntersections::new().count(scene.cloth.positions(), &scene.triangles);
    let simulated = done as f64 * dt;
    let points = scene.cloth.len();
    let report = RunReport {
        scene: name,
        integrator,
        dt,
        points,
        wall_s_per_sim_s: wall / simulated,
        point_substeps_per_s: (points * done * inner) as f64 / wall,
        max_penetration_m: deepest,
        finite,
        strain_max: structural_strain_max(&scene.cloth),
        self_intersections,
        threads: solver.threads(),
        repeats: 1,
        best_wall_s_per_sim_s: wall / simulated,
        cpu_s_per_sim_s: cpu.map(|c| c / simulated),
        best_cpu_s_per_sim_s: cpu.map(|c| c / simulated),
    };
    (report, scene.cloth)
}

/// Writes `index,x,y,z` rows with full f64 precision (shortest round-trip form).
pub fn write_positions(path: &PathBuf, cloth: &Cloth) -> Result<(), CliError> {
    let fail =
        |e: std::io::Error| CliError::failure(format!("cannot write {}: {e}", path.display()));
    let file = std::fs::File::create(path).map_err(fail)?;
    let mut w = std::io::BufWriter::new(file);
    writeln!(w, "index,x,y,z").map_err(fail)?;
    for (i, p) in cloth.positions().iter().enumerate() {
        writeln!(w, "{i},{:?},{:?},{:?}", p.x, p.y, p.z).map_err(fail)?;
    }
    w.flush().map_err(fail)
}

/// Runs `hula-cad bench run`: the configuration `cfg.repeat` times, each from a fresh scene.
pub fn run(cfg: RunConfig) -> CliResult {
    let mut runs = Vec::with_capacity(cfg.repeat);
    let mut cloth = None;
    for _ in 0..cfg.repeat.max(1) {
        let mut scene = cfg.scene.build(cfg.grid);
        scene.settings.self_contact.enabled = cfg.self_contact;
        let (report, last) = simulate(
            scene,
            cfg.integrator,
            cfg.dt,
            cfg.seconds,
            cfg.scene,
            cfg.threads,
        );
        runs.push(report);
        cloth = Some(last);
    }
    let report = RunReport::of_runs(&runs);
    let cloth = cloth.expect("at least one run");
    if let Some(path) = &cfg.positions_csv {
        write_positions(path, &cloth)?;
    }
    if cfg.json {
        let s = serde_json::to_string(&report).map_err(|e| CliError::failure(e.to_string()))?;
        println!("{s}");
    } else {
        println!(
            "{} with {} at dt = {:e} s on {} thread(s): {} points, {:.4} wall s per simulated s ({:.3}x real time), \
             {} per simulated s{}, \
             {:.3e} point-substeps/s, deepest penetration {:.3} mm, finite: {}, \
             largest structural strain {:.3} %, crossing triangle pairs at the end: {}",
            report.scene,
            report.integrator,
            report.dt,
            report.threads,
            report.points,
            report.wall_s_per_sim_s,
            1.0 / report.wall_s_per_sim_s,
            report
                .cpu_s_per_sim_s
                .map_or("CPU s unknown".into(), |c| format!("{c:.4} CPU s")),
            if report.repeats > 1 {
                format!(
                    " (medians of {} runs; best {:.4} wall s, {} CPU s)",
                    report.repeats,
                    report.best_wall_s_per_sim_s,
                    report
                        .best_cpu_s_per_sim_s
                        .map_or("unknown".into(), |c| format!("{c:.4}"))
                )
            } else {
                String::new()
            },
            report.point_substeps_per_s,
            report.max_penetration_m * 1e3,
            report.finite,
            report.strain_max * 100.0,
            report.self_intersections
        );
    }
    Ok(())
}
