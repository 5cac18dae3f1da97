//! `hula-cad bench stability`: the largest stable Δt of every integrator on `sheet-swing` with
//! its springs ×1, ×10 and ×100 stiffer.
//!
//! Stable over 10 s means: every position and velocity finite, no spring past 3x its rest
//! length, and energy not growing: the total energy (kinetic + gravity + elastic) never more
//! than 10 % of the sheet's energy scale `m g L` above its start, and over the last second not
//! above its value at 5 s by more than 1 % of that scale (the criterion of the cloth-core test
//! `stable_integrators`). The search is a bisection in log Δt on [1e-5 s, 0.1 s]: 0.1 s when
//! stable there (reported as the cap), `null` when unstable even at 1e-5 s.

use super::plot::{self, Axes, Line};
use super::{CliError, CliResult};
use cloth_core::{Cloth, Integrator, SimSettings, Solver, all_finite, energy, max_stretch_ratio, scenes};
use serde::Serialize;
use std::path::Path;

/// Stiffness multipliers of the fabric.
pub const SCALES: [f64; 3] = [1.0, 10.0, 100.0];
/// Simulated time of each trial, s.
pub const HORIZON_S: f64 = 10.0;
/// Bisection bounds, s.
pub const DT_MIN: f64 = 1e-5;
pub const DT_MAX: f64 = 0.1;
/// Bisection steps in log Δt (each halves the bracket's log width: 8 give ~4 % in Δt).
pub const BISECTIONS: usize = 8;

/// One row of `stability.json` (field names are the command's contract).
#[derive(Serialize, Debug, Clone)]
pub struct StabilityRow {
    pub integrator: String,
    pub stiffness_scale: f64,
    /// Largest stable Δt found, s (the upper bound 0.1 s when stable there; null when unstable
    /// at the lower bound 1e-5 s).
    pub max_stable_dt: Option<f64>,
}

/// `sheet-swing` with the springs `scale` times stiffer.
fn scene(scale: f64, integrator: Integrator, dt: f64) -> (Cloth, SimSettings) {
    let (mut cloth, mut settings) = scenes::sheet_swing();
    for s in &mut cloth.springs {
        s.stiffness *= scale;
    }
    settings.integrator = integrator;
    settings.dt = dt;
    (cloth, settings)
}

/// True when the run of 10 s at `dt` meets the stability criterion (stops at the first
/// violation).
pub fn is_stable(integrator: Integrator, scale: f64, dt: f64) -> bool {
    let (mut cloth, settings) = scene(scale, integrator, dt);
    let mut solver = Solver::new(settings, &cloth);
    let e0 = energy(&cloth, &settings).total_j;
    let tol = 0.01 * cloth.total_mass() * settings.gravity.length() * 1.0;
    let n = (HORIZON_S / dt).round().max(1.0) as usize;
    let every = ((1.0 / 120.0 / dt).round() as usize).max(1);
    let half = n / 2;
    let last_second = n.saturating_sub((1.0 / dt).round() as usize);
    let mut e_half = f64::NAN;
    for k in 1..=n {
        solver.step(&mut cloth, &[]);
        if k % every != 0 && k != n && k != half {
            continue;
        }
        if !all_finite(&cloth) || max_stretch_ratio(&cloth) > 3.0 {
            return false;
        }
        let e = energy(&cloth, &settings).total_j;
        if e > e0 + 10.0 * tol {
            return false;
        }
        if k == half {
            e_half = e;
        }
        if k > last_second && k > half && e > e_half + tol {
            return false;
        }
    }
    true
}

/// Largest stable Δt by bisection in log Δt (see the module doc).
pub fn max_stable_dt(integrator: Integrator, scale: f64) -> Option<f64> {
    if is_stable(integrator, scale, DT_MAX) {
        return Some(DT_MAX);
    }
    if !is_stable(integrator, scale, DT_MIN) {
        return None;
    }
    let (mut lo, mut hi) = (DT_MIN.ln(), DT_MAX.ln());
    for _ in 0..BISECTIONS {
        let mid = 0.5 * (lo + hi);
        if is_stable(integrator, scale, mid.exp()) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Some(lo.exp())
}

/// Runs `hula-cad bench stability`.
pub fn run(out: &Path, integrators: &[Integrator]) -> CliResult {
    std::fs::create_dir_all(out)
        .map_err(|e| CliError::failure(format!("cannot create {}: {e}", out.display())))?;
    let mut rows = Vec::new();
    println!("{:<15} {:>10} {:>18}", "integrator", "stiffness", "max stable dt (s)");
    for &integrator in integrators {
        for scale in SCALES {
            let dt = max_stable_dt(integrator, scale);
            let shown = match dt {
                Some(d) if d >= DT_MAX => format!(">= {d:.4e}"),
                Some(d) => format!("{d:.4e}"),
                None => format!("< {DT_MIN:e}"),
            };
            println!("{:<15} {:>9}x {:>18}", integrator.name(), scale, shown);
            rows.push(StabilityRow { integrator: integrator.name().to_string(), stiffness_scale: scale, max_stable_dt: dt });
        }
    }
    let json = serde_json::to_string_pretty(&rows).map_err(|e| CliError::failure(e.to_string()))?;
    let json_path = out.join("stability.json");
    std::fs::write(&json_path, json)
        .map_err(|e| CliError::failure(format!("cannot write {}: {e}", json_path.display())))?;
    let lines: Vec<Line> = integrators
        .iter()
        .map(|i| Line {
            label: i.name().to_string(),
            points: rows
                .iter()
                .filter(|r| r.integrator == i.name())
                .filter_map(|r| r.max_stable_dt.map(|d| (r.stiffness_scale, d)))
                .collect(),
        })
        .collect();
    let svg_path = out.join("stability.svg");
    plot::log_log(
        &svg_path,
        &Axes {
            title: "Largest stable step on sheet-swing over 10 s (capped at 0.1 s)",
            x_desc: "fabric stiffness (x sheet-swing's springs)",
            y_desc: "largest stable dt (s)",
        },
        &lines,
    )?;
    println!("wrote {} and {}", json_path.display(), svg_path.display());
    Ok(())
}
