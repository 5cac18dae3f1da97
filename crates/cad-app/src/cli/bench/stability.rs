//! `hula-cad bench stability`: the largest stable Δt of every integrator on `sheet-swing` with
//! its springs ×1, ×10 and ×100 stiffer.
//!
//! Stable over 10 s means: every position and velocity finite, no spring past 3x its rest
//! length, and energy not growing: the total energy (kinetic + gravity + elastic) never more
//! than 10 % of the sheet's energy scale `m g L` above its start, and over the last second not
//! above its value at 5 s by more than 1 % of that scale (the criterion of the cloth-core test
//! `stable_integrators`). The search is a bisection in log Δt on [1e-5 s, 0.1 s]: 0.1 s when
//! stable there (reported as the cap), `null` when unstable even at 1e-5 s (tried only when
//! every bisection trial failed). A run filtered by `--integrator` keeps the other
//! integrators' rows of an existing `stability.json` and plots them all.

use super::plot::{self, Axes, Line};
use super::{CliError, CliResult};
use cloth_core::{
    Cloth, Integrator, SimSettings, Solver, all_finite, energy, max_stretch_ratio, scenes,
};
use serde::{Deserialize, Serialize};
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
#[derive(Serialize, Deserialize, Debug, Clone)]
pub struct StabilityRow {
    /// Serialised by its command-line name.
    pub integrator: Integrator,
    pub stiffness_scale: f64,
    /// Largest stable Δt found, s (the upper bound 0.1 s when stable there; null when unstable
    /// at the lower bound 1e-5 s).
    pub max_stable_dt: Option<f64>,
}

/// `sheet-swing` with the springs `scale` times stiffer.
fn scene(scale: f64, integrator: Integrator, dt: f64) -> (Cloth, SimSettings) {
    let (mut cloth, mut settings) = scenes::sheet_swing();
    cloth.scale_stiffness(scale);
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
    // The 10 s trial at DT_MIN is by far the costliest (1e6 steps), so it is run only when
    // every bisection trial failed: when one above DT_MIN is stable, DT_MIN is assumed stable
    // too (the bisection assumes stability monotone in Δt anyway).
    let (mut lo, mut hi) = (DT_MIN.ln(), DT_MAX.ln());
    let mut found = false;
    for _ in 0..BISECTIONS {
        let mid = 0.5 * (lo + hi);
        if is_stable(integrator, scale, mid.exp()) {
            lo = mid;
            found = true;
        } else {
            hi = mid;
        }
    }
    if !found && !is_stable(integrator, scale, DT_MIN) {
        return None;
    }
    Some(lo.exp())
}

/// Rows of an earlier `stability.json` in `path` for integrators not in `integrators`, so
/// that runs filtered by `--integrator` add up to one file and one plot (none when the file
/// is absent or unreadable).
fn earlier_rows(path: &Path, integrators: &[Integrator]) -> Vec<StabilityRow> {
    let Ok(text) = std::fs::read_to_string(path) else {
        return Vec::new();
    };
    let Ok(rows) = serde_json::from_str::<Vec<StabilityRow>>(&text) else {
        return Vec::new();
    };
    rows.into_iter()
        .filter(|r| !integrators.contains(&r.integrator))
        .collect()
}

/// Runs `hula-cad bench stability`.
pub fn run(out: &Path, integrators: &[Integrator]) -> CliResult {
    std::fs::create_dir_all(out)
        .map_err(|e| CliError::failure(format!("cannot create {}: {e}", out.display())))?;
    let mut fresh = Vec::new();
    println!(
        "{:<15} {:>10} {:>18}",
        "integrator", "stiffness", "max stable dt (s)"
    );
    for &integrator in integrators {
        for scale in SCALES {
            let dt = max_stable_dt(integrator, scale);
            let shown = match dt {
                Some(d) if d >= DT_MAX => format!(">= {d:.4e}"),
                Some(d) => format!("{d:.4e}"),
                None => format!("< {DT_MIN:e}"),
            };
            println!("{:<15} {:>9}x {:>18}", integrator.name(), scale, shown);
            fresh.push(StabilityRow {
                integrator,
                stiffness_scale: scale,
                max_stable_dt: dt,
            });
        }
    }
    // Read at write time, so that filtered runs in parallel each keep the rows the others wrote.
    let json_path = out.join("stability.json");
    let mut rows = earlier_rows(&json_path, integrators);
    rows.extend(fresh);
    // Table order: integrators as in `Integrator::ALL`, then stiffness.
    let rank = |i: Integrator| Integrator::ALL.iter().position(|j| *j == i);
    rows.sort_by(|a, b| {
        rank(a.integrator)
            .cmp(&rank(b.integrator))
            .then(a.stiffness_scale.total_cmp(&b.stiffness_scale))
    });
    let json = serde_json::to_string_pretty(&rows).map_err(|e| CliError::failure(e.to_string()))?;
    std::fs::write(&json_path, json)
        .map_err(|e| CliError::failure(format!("cannot write {}: {e}", json_path.display())))?;
    let mut shown: Vec<Integrator> = Vec::new();
    for r in &rows {
        if !shown.contains(&r.integrator) {
            shown.push(r.integrator);
        }
    }
    let lines: Vec<Line> = shown
        .iter()
        .map(|&i| Line {
            label: i.name().to_string(),
            points: rows
                .iter()
                .filter(|r| r.integrator == i)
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_filtered_run_keeps_the_other_integrators_rows() {
        let dir = std::env::temp_dir().join(format!("hula-stability-merge-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("stability.json");
        let old = [("rk4", Some(4e-3)), ("xpbd", Some(0.1)), ("euler", None)].map(|(i, d)| {
            StabilityRow {
                integrator: i.parse().unwrap(),
                stiffness_scale: 1.0,
                max_stable_dt: d,
            }
        });
        std::fs::write(&path, serde_json::to_string(&old).unwrap()).unwrap();
        let kept = earlier_rows(&path, &[Integrator::Xpbd]);
        let names: Vec<&str> = kept.iter().map(|r| r.integrator.name()).collect();
        assert_eq!(names, ["rk4", "euler"]);
        assert_eq!(kept[0].max_stable_dt, Some(4e-3));
        assert_eq!(kept[1].max_stable_dt, None);
        assert!(earlier_rows(&dir.join("absent.json"), &[Integrator::Xpbd]).is_empty());
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
