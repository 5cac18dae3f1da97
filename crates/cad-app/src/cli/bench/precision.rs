//! `hula-cad bench precision`: work-precision of every integrator on `sheet-swing`,
//! `sheet-wind` or `sheet-stiff`.
//!
//! For each integrator and each Δt = 1/N s, N in {60, 120, ..., 61440} and 1e-5 s, the scene is
//! run to t = 1 s; the error is the RMS over all points of the distance to a reference run
//! (classical RK4 in f64 at Δt = 1e-5 s, computed once and cached as
//! `DIR/reference-<scene>.json`); the cost is the median wall time per simulated second of
//! several runs. The reference is verified when it is computed: RK4 at half its step must agree
//! with it within [`REFERENCE_AGREEMENT_M`] RMS (else the command fails), and the difference is
//! kept in the cache and printed.
//!
//! Besides the five integrators, XPBD runs with the length limits of the default project
//! ([`XPBD_VARIANTS`]: tethers and the 0.1 % strain limit, with and without the chain solve),
//! rows with a `variant`, so the plot shows what they cost and how far they move the motion
//! from the converged one.

use super::plot::{self, Axes, Line};
use super::{CliError, CliResult};
use cloth_core::scenes::BenchScene;
use cloth_core::{Integrator, Solver, XpbdSettings, all_finite, max_stretch_ratio};
use glam::DVec3;
use serde::{Deserialize, Serialize};
use std::path::Path;
use std::time::Instant;

/// Reference step, s.
pub const REFERENCE_DT: f64 = 1e-5;
/// Horizon, s.
pub const HORIZON_S: f64 = 1.0;
/// Largest RMS distance (m) between the reference and RK4 at half its step for the reference
/// to count as converged: ten times below the smallest error the summary compares at (1e-5 m).
pub const REFERENCE_AGREEMENT_M: f64 = 1e-6;

/// One row of `precision.json` (field names are the command's contract).
#[derive(Serialize, Deserialize, Debug, Clone)]
pub struct PrecisionRow {
    /// Serialised by its command-line name.
    pub integrator: Integrator,
    /// Δt, s.
    pub dt: f64,
    /// RMS position error at t = 1 s, m (null when the run was not finite).
    pub error_m: Option<f64>,
    /// Median wall seconds per simulated second.
    pub wall_s_per_sim_s: f64,
    /// Finite and no spring past 3x its rest length at t = 1 s.
    pub stable: bool,
    /// The XPBD length limits of the run ([`XPBD_VARIANTS`]); absent for the plain integrators.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub variant: Option<String>,
}

/// A method on the plot: an integrator, and for XPBD variants their name and settings.
#[derive(Clone, Copy)]
struct Method {
    integrator: Integrator,
    variant: Option<&'static str>,
    xpbd: fn(&mut XpbdSettings),
}

impl Method {
    /// The name on the plot and in the summary.
    fn label(&self) -> String {
        match self.variant {
            Some(v) => format!("{} {v}", self.integrator.name()),
            None => self.integrator.name().to_string(),
        }
    }

    /// Whether `row` is a run of this method.
    fn owns(&self, row: &PrecisionRow) -> bool {
        row.integrator == self.integrator && row.variant.as_deref() == self.variant
    }
}

/// Leaves the scene's XPBD settings as they are.
fn plain(_: &mut XpbdSettings) {}

/// An XPBD variant: its name on the plot and how it changes the scene's XPBD settings.
pub type XpbdVariant = (&'static str, fn(&mut XpbdSettings));

/// The XPBD variants measured besides plain XPBD: the default project's length limits.
pub const XPBD_VARIANTS: [XpbdVariant; 2] = [
    ("tethers+limit-0.1%", |x| {
        x.tethers = true;
        x.strain_limit = Some(0.001);
    }),
    ("tethers+limit-0.1%+chains", |x| {
        x.tethers = true;
        x.strain_limit = Some(0.001);
        x.strain_limit_chains = true;
        x.strain_limit_contact = true;
    }),
];

/// Every method: the five integrators, then the XPBD variants.
fn methods() -> Vec<Method> {
    let mut m: Vec<Method> = Integrator::ALL
        .iter()
        .map(|&integrator| Method {
            integrator,
            variant: None,
            xpbd: plain,
        })
        .collect();
    m.extend(XPBD_VARIANTS.iter().map(|&(name, xpbd)| Method {
        integrator: Integrator::Xpbd,
        variant: Some(name),
        xpbd,
    }));
    m
}

#[derive(Serialize, Deserialize)]
struct Reference {
    scene: BenchScene,
    integrator: Integrator,
    dt: f64,
    seconds: f64,
    positions: Vec<[f64; 3]>,
    /// RMS distance to RK4 at `dt / 2`, m (absent in caches written before the check).
    #[serde(default)]
    half_step_rms_m: Option<f64>,
}

/// The Δt values measured, s (each divides 1 s exactly).
pub fn dts() -> Vec<f64> {
    let mut v: Vec<f64> = (0..11)
        .map(|k| 1.0 / (60.0 * f64::from(1u32 << k)))
        .collect();
    v.push(REFERENCE_DT);
    v
}

/// Runs `scene` with `integrator` at `dt` to t = [`HORIZON_S`]; returns (positions, wall s,
/// stable).
fn run_once(scene: BenchScene, method: Method, dt: f64) -> (Vec<DVec3>, f64, bool) {
    run_to(scene, method.integrator, method.xpbd, dt, HORIZON_S)
}

/// RMS over the points of the distance between two position sets, m.
fn rms_distance(a: &[DVec3], b: &[DVec3]) -> f64 {
    let sum: f64 = a.iter().zip(b).map(|(p, q)| p.distance_squared(*q)).sum();
    (sum / a.len().max(1) as f64).sqrt()
}

/// RK4 on `scene` at `dt` to t = `horizon` s, checked against RK4 at `dt / 2`.
struct CheckedRk4 {
    positions: Vec<DVec3>,
    /// Wall time of the run at `dt`, s.
    wall_s: f64,
    /// Both runs stable.
    stable: bool,
    /// RMS distance between the two runs' positions at the horizon, m: how far the run at `dt`
    /// is from converged (RK4's error falls 16-fold a halving, so this is about its own
    /// error). NaN when either run is not stable.
    half_step_rms_m: f64,
}

fn checked_rk4(scene: BenchScene, dt: f64, horizon: f64) -> CheckedRk4 {
    let (positions, wall_s, sa) = run_to(scene, Integrator::Rk4, plain, dt, horizon);
    let (half, _, sb) = run_to(scene, Integrator::Rk4, plain, 0.5 * dt, horizon);
    let stable = sa && sb;
    CheckedRk4 {
        half_step_rms_m: if stable {
            rms_distance(&positions, &half)
        } else {
            f64::NAN
        },
        positions,
        wall_s,
        stable,
    }
}

/// Runs `scene` with `integrator` (its XPBD settings changed by `xpbd`) at `dt` to t =
/// `horizon` s; returns (positions, wall s, stable). Stops early once the state is not finite.
fn run_to(
    scene: BenchScene,
    integrator: Integrator,
    xpbd: fn(&mut XpbdSettings),
    dt: f64,
    horizon: f64,
) -> (Vec<DVec3>, f64, bool) {
    let s = scene.build(None);
    let mut cloth = s.cloth;
    let mut settings = s.settings;
    settings.integrator = integrator;
    settings.dt = dt;
    xpbd(&mut settings.xpbd);
    let mut solver = Solver::new(settings, &cloth);
    let n = (horizon / dt).round() as usize;
    let check = ((0.05 / dt) as usize).max(1);
    let start = Instant::now();
    let mut finite = true;
    for k in 0..n {
        solver.step(&mut cloth, &[]);
        if (k + 1) % check == 0 && !all_finite(&cloth) {
            finite = false;
            break;
        }
    }
    let wall = start.elapsed().as_secs_f64();
    let finite = finite && all_finite(&cloth);
    let stable = finite && max_stretch_ratio(&cloth) <= 3.0;
    (cloth.positions().to_vec(), wall, stable)
}

/// Loads the cached reference of `scene` from `dir`, or computes and caches it.
fn reference(scene: BenchScene, dir: &Path) -> Result<Vec<DVec3>, CliError> {
    let path = dir.join(format!("reference-{}.json", scene.name()));
    if let Ok(text) = std::fs::read_to_string(&path) {
        if let Ok(r) = serde_json::from_str::<Reference>(&text) {
            if r.scene == scene
                && r.integrator == Integrator::Rk4
                && r.dt == REFERENCE_DT
                && r.seconds == HORIZON_S
            {
                eprintln!("reference: cached {}", path.display());
                return Ok(r.positions.iter().map(|p| DVec3::from_array(*p)).collect());
            }
        }
    }
    eprintln!("reference: classical RK4 at dt = {REFERENCE_DT:e} s to t = {HORIZON_S} s ...");
    let CheckedRk4 {
        positions: pos,
        wall_s: wall,
        stable,
        half_step_rms_m: agreement,
    } = checked_rk4(scene, REFERENCE_DT, HORIZON_S);
    if !stable {
        return Err(CliError::failure("the RK4 reference run is not stable"));
    }
    eprintln!("reference: done in {wall:.1} s (and RK4 at dt / 2 to check it)");
    // NaN fails too
    if agreement.is_nan() || agreement > REFERENCE_AGREEMENT_M {
        return Err(CliError::failure(format!(
            "the RK4 reference is not converged: RK4 at dt / 2 differs by {agreement:e} m RMS \
             (at most {REFERENCE_AGREEMENT_M:e} m)"
        )));
    }
    eprintln!(
        "reference: RK4 at dt / 2 agrees within {agreement:.3e} m RMS; cached in {}",
        path.display()
    );
    let r = Reference {
        scene,
        integrator: Integrator::Rk4,
        dt: REFERENCE_DT,
        seconds: HORIZON_S,
        positions: pos.iter().map(|p| p.to_array()).collect(),
        half_step_rms_m: Some(agreement),
    };
    let text = serde_json::to_string(&r).map_err(|e| CliError::failure(e.to_string()))?;
    std::fs::write(&path, text)
        .map_err(|e| CliError::failure(format!("cannot write {}: {e}", path.display())))?;
    Ok(pos)
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(|a, b| a.total_cmp(b));
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

/// Measures one (integrator, Δt): median wall time of 3 runs (a single run when it takes more
/// than 2 s, fewer once 6 s were spent).
fn measure(scene: BenchScene, method: Method, dt: f64, reference: &[DVec3]) -> PrecisionRow {
    let (pos, wall0, stable) = run_once(scene, method, dt);
    let mut walls = vec![wall0];
    let mut spent = wall0;
    while walls.len() < 3 && wall0 <= 2.0 && spent < 6.0 {
        let (_, w, _) = run_once(scene, method, dt);
        walls.push(w);
        spent += w;
    }
    let finite = pos.iter().all(|p| p.is_finite());
    let error = if finite {
        Some(rms_distance(&pos, reference))
    } else {
        None
    };
    PrecisionRow {
        integrator: method.integrator,
        dt,
        error_m: error,
        wall_s_per_sim_s: median(walls) / HORIZON_S,
        stable,
        variant: method.variant.map(str::to_string),
    }
}

/// Least wall time per simulated second at which `rows` (one integrator, stable runs) reach an
/// error of at most `target` (m): log-log interpolation between neighbouring runs ordered by
/// cost, or the cheapest run already below it. None when no run reaches it.
pub fn wall_at_error(rows: &[&PrecisionRow], target: f64) -> Option<f64> {
    let mut pts: Vec<(f64, f64)> = rows
        .iter()
        .filter(|r| r.stable)
        .filter_map(|r| {
            r.error_m
                .filter(|e| *e > 0.0)
                .map(|e| (r.wall_s_per_sim_s, e))
        })
        .collect();
    pts.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut best: Option<f64> = None;
    let mut keep = |w: f64| best = Some(best.map_or(w, |b: f64| b.min(w)));
    for (k, &(w, e)) in pts.iter().enumerate() {
        if e <= target {
            keep(w);
        }
        if k > 0 {
            let (w0, e0) = pts[k - 1];
            if e0 > target && e <= target {
                let f = (target.ln() - e0.ln()) / (e.ln() - e0.ln());
                keep((w0.ln() + f * (w.ln() - w0.ln())).exp());
            }
        }
    }
    best
}

/// The error levels the summary compares integrators at, m.
pub const SUMMARY_ERRORS: [f64; 4] = [1e-2, 1e-3, 1e-4, 1e-5];

/// Runs `hula-cad bench precision`.
pub fn run(scene: BenchScene, out: &Path) -> CliResult {
    std::fs::create_dir_all(out)
        .map_err(|e| CliError::failure(format!("cannot create {}: {e}", out.display())))?;
    let reference = reference(scene, out)?;
    let mut rows = Vec::new();
    println!(
        "{:<30} {:>12} {:>12} {:>16} {:>7}",
        "integrator", "dt (s)", "error (m)", "wall s / sim s", "stable"
    );
    let methods = methods();
    for &method in &methods {
        for dt in dts() {
            let row = measure(scene, method, dt, &reference);
            println!(
                "{:<30} {:>12.4e} {:>12} {:>16.4e} {:>7}",
                method.label(),
                row.dt,
                row.error_m
                    .map_or("nan".to_string(), |e| format!("{e:.4e}")),
                row.wall_s_per_sim_s,
                row.stable
            );
            rows.push(row);
        }
    }
    let json = serde_json::to_string_pretty(&rows).map_err(|e| CliError::failure(e.to_string()))?;
    let json_path = out.join("precision.json");
    std::fs::write(&json_path, json)
        .map_err(|e| CliError::failure(format!("cannot write {}: {e}", json_path.display())))?;

    let lines: Vec<Line> = methods
        .iter()
        .map(|m| Line {
            label: m.label(),
            points: rows
                .iter()
                .filter(|r| m.owns(r) && r.stable)
                .filter_map(|r| r.error_m.map(|e| (r.wall_s_per_sim_s, e)))
                .collect(),
        })
        .collect();
    let title = format!(
        "Work-precision on {} (RMS error at t = 1 s vs RK4 at 1e-5 s)",
        scene.name()
    );
    let svg_path = out.join("precision.svg");
    plot::log_log(
        &svg_path,
        &Axes {
            title: &title,
            x_desc: "wall time per simulated second (s)",
            y_desc: "RMS position error (m)",
        },
        &lines,
    )?;

    println!();
    println!(
        "At equal error: wall s per simulated s, and FB Euler's cost over the fastest integrator's"
    );
    for target in SUMMARY_ERRORS {
        let per: Vec<(Method, Option<f64>)> = methods
            .iter()
            .map(|m| {
                let r: Vec<&PrecisionRow> = rows.iter().filter(|r| m.owns(r)).collect();
                (*m, wall_at_error(&r, target))
            })
            .collect();
        let fb = per
            .iter()
            .find(|(m, _)| m.integrator == Integrator::FbEuler)
            .and_then(|p| p.1);
        let fastest = per
            .iter()
            .filter_map(|(i, w)| w.map(|w| (*i, w)))
            .min_by(|a, b| a.1.total_cmp(&b.1));
        let cells: Vec<String> = per
            .iter()
            .map(|(m, w)| {
                format!(
                    "{}={}",
                    m.label(),
                    w.map_or("-".to_string(), |w| format!("{w:.3e}"))
                )
            })
            .collect();
        let ratio = match (fb, fastest) {
            (Some(fb), Some((m, w))) => format!(
                "fastest {} is {:.1}x faster than fb-euler",
                m.label(),
                fb / w
            ),
            _ => "not reached by fb-euler or no integrator".to_string(),
        };
        println!("  error {target:.0e} m: {}; {ratio}", cells.join(" "));
    }
    println!("wrote {} and {}", json_path.display(), svg_path.display());
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(w: f64, e: f64) -> PrecisionRow {
        PrecisionRow {
            integrator: Integrator::Euler,
            dt: 0.0,
            error_m: Some(e),
            wall_s_per_sim_s: w,
            stable: true,
            variant: None,
        }
    }

    #[test]
    fn wall_at_error_interpolates_in_log_log() {
        let rows = [row(1.0, 1e-2), row(10.0, 1e-4), row(100.0, 1e-6)];
        let r: Vec<&PrecisionRow> = rows.iter().collect();
        let w = wall_at_error(&r, 1e-3).unwrap();
        assert!((w - 10f64.sqrt()).abs() < 1e-9, "{w}");
        assert_eq!(wall_at_error(&r, 1e-2).unwrap(), 1.0);
        assert!(wall_at_error(&r, 1e-7).is_none());
    }

    /// The sheet-stiff reference is converged: over a short horizon (0.05 s, so the test stays
    /// quick; the fabric's stiff modes ring down within a few ms under its dashpots, so the
    /// start is the hardest part), two refinements of RK4 from 2e-5 s agree, and halving the
    /// reference step changes the state by far less than REFERENCE_AGREEMENT_M. The command
    /// checks the full 1 s horizon itself when it computes the reference.
    #[test]
    fn the_sheet_stiff_reference_is_converged() {
        let horizon = 0.05;
        let coarse = checked_rk4(BenchScene::SheetStiff, 2.0 * REFERENCE_DT, horizon);
        let fine = checked_rk4(BenchScene::SheetStiff, REFERENCE_DT, horizon);
        assert!(coarse.stable && fine.stable);
        let (coarse, fine) = (coarse.half_step_rms_m, fine.half_step_rms_m);
        eprintln!("2e-5 vs 1e-5: {coarse:e} m; 1e-5 vs 5e-6: {fine:e} m");
        assert!(fine <= REFERENCE_AGREEMENT_M, "{fine}");
        assert!(coarse <= REFERENCE_AGREEMENT_M, "{coarse}");
        // refining converges: the difference shrinks with the step (or both are at round-off)
        assert!(fine <= coarse || fine < 1e-12, "{coarse} {fine}");
    }

    #[test]
    fn the_xpbd_variants_are_methods_of_their_own_and_change_the_motion() {
        let m = methods();
        assert_eq!(m.len(), Integrator::ALL.len() + XPBD_VARIANTS.len());
        let mut labels: Vec<String> = m.iter().map(Method::label).collect();
        labels.sort();
        labels.dedup();
        assert_eq!(labels.len(), m.len(), "one label a method");
        // at a frame step plain XPBD leaves the stiff sheet stretched; the limits take it out
        let dt = 1.0 / 60.0;
        let (plain_pos, _, _) = run_to(BenchScene::SheetStiff, Integrator::Xpbd, plain, dt, 0.2);
        let (limited, _, stable) = run_to(
            BenchScene::SheetStiff,
            Integrator::Xpbd,
            XPBD_VARIANTS[1].1,
            dt,
            0.2,
        );
        assert!(stable);
        assert!(rms_distance(&plain_pos, &limited) > 1e-3);
        // a variant's row names it, a plain one has none
        let variant_row = PrecisionRow {
            variant: Some(XPBD_VARIANTS[0].0.to_string()),
            integrator: Integrator::Xpbd,
            ..row(1.0, 1e-3)
        };
        assert!(m[Integrator::ALL.len()].owns(&variant_row) && !m[4].owns(&variant_row));
        let json = serde_json::to_string(&row(1.0, 1e-3)).unwrap();
        assert!(
            !json.contains("variant"),
            "plain rows keep their fields: {json}"
        );
    }

    #[test]
    fn the_dt_range_spans_1e5_to_a_frame() {
        let d = dts();
        assert_eq!(d[0], 1.0 / 60.0);
        assert_eq!(*d.last().unwrap(), 1e-5);
        for dt in d {
            let n = 1.0 / dt;
            assert!((n - n.round()).abs() < 1e-6);
        }
    }
}
