//! `hula-cad bench`: the integrators measured side by side.
//!
//! - `bench precision`: work-precision (RMS error at t = 1 s against a cached RK4 f64 reference,
//!   against wall time per simulated second), JSON + log-log SVG + a table.
//! - `bench stability`: the largest stable Δt per integrator and fabric stiffness scale (bisection),
//!   JSON + SVG + a table.
//! - `bench run`: one timed configuration, final positions as CSV, optionally one JSON object.
//! - `bench scaling`: wall time per simulated second against points (tubes of 1k to 64k points,
//!   FB Euler and XPBD), JSON + log-log SVG + the slopes.
//!
//! The scenes are cloth-core's ([`BenchScene`]), exactly as ../shared/docs/benchmark-scenes.md
//! specifies them. Scene and integrator names are parsed by clap through their `FromStr`: an
//! unknown one is a usage error (exit code 2) naming the accepted ones.

mod plot;
mod precision;
mod run;
mod scaling;
mod stability;

use super::{CliError, CliResult};
use clap::Subcommand;
use cloth_core::Integrator;
use cloth_core::scenes::BenchScene;
use std::path::PathBuf;

/// Arguments of `hula-cad bench`.
#[derive(clap::Args, Debug)]
pub struct BenchArgs {
    #[command(subcommand)]
    command: BenchCommand,
}

#[derive(Subcommand, Debug)]
enum BenchCommand {
    /// Work-precision: RMS error at t = 1 s against wall time, for each integrator and a range of Δt.
    Precision {
        /// Scene: sheet-swing, sheet-wind or sheet-stiff.
        #[arg(long, default_value = "sheet-swing")]
        scene: BenchScene,
        /// Output directory for precision.json, precision.svg and the cached reference.
        #[arg(long, default_value = "bench-out")]
        out: PathBuf,
    },
    /// Stability: the largest Δt stable over 10 s, per integrator and stiffness x1, x10, x100.
    Stability {
        /// Output directory for stability.json and stability.svg.
        #[arg(long, default_value = "bench-out")]
        out: PathBuf,
        /// Only these integrators (repeatable; default: all five).
        #[arg(long)]
        integrator: Vec<Integrator>,
    },
    /// Scaling: wall time per simulated second against points, FB Euler and XPBD, on 1 and 2
    /// threads, with the log-log slope of each line and the two-thread speed-up.
    Scaling {
        /// Output directory for scaling.json and scaling.svg.
        #[arg(long, default_value = "bench-out")]
        out: PathBuf,
        /// Smallest tube, points (sizes double from it).
        #[arg(long, default_value_t = 1024)]
        min_points: usize,
        /// Largest tube, points.
        #[arg(long, default_value_t = 65536)]
        max_points: usize,
        /// Simulated time per size, s (> 0).
        #[arg(long, default_value_t = 0.5, allow_negative_numbers = true)]
        seconds: f64,
        /// Thread counts measured, comma-separated.
        #[arg(long, value_delimiter = ',', default_value = "1,2",
              value_parser = clap::value_parser!(u16).range(1..=256))]
        threads: Vec<u16>,
    },
    /// One timed run of one configuration.
    Run {
        /// Scene: sheet-swing, sheet-wind, sheet-stiff, drape-capsules, pau-tube, fold-drop or
        /// twist-tube.
        #[arg(long)]
        scene: BenchScene,
        /// Integrator: euler, fb-euler, rk4, implicit-euler or xpbd.
        #[arg(long)]
        integrator: Integrator,
        /// Substep Δt, s (> 0).
        #[arg(long, allow_negative_numbers = true)]
        dt: f64,
        /// Simulated time, s (> 0).
        #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
        seconds: f64,
        /// Grid size NXxNY of drape-capsules (default 64x24).
        #[arg(long)]
        grid: Option<String>,
        /// Write the final positions as CSV `index,x,y,z` to this file.
        #[arg(long)]
        positions_csv: Option<PathBuf>,
        /// Print one JSON object with the measurements instead of a text summary.
        #[arg(long)]
        json: bool,
        /// Cloth-cloth contact over the scene's triangles: on or off.
        #[arg(long, value_name = "on|off", default_value = "on")]
        self_contact: super::simulate::OnOff,
        /// Threads the cloth step runs on (the results are the same bits for any count).
        #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u16).range(1..=256))]
        threads: u16,
        /// Runs of the configuration, each from a fresh scene (the same bits): the times
        /// reported are their median, with the best beside it (`best_*` in the JSON).
        #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u16).range(1..=1000))]
        repeat: u16,
    },
}

/// Runs `hula-cad bench`.
pub fn run(args: BenchArgs) -> CliResult {
    match args.command {
        BenchCommand::Precision { scene, out } => {
            if !matches!(
                scene,
                BenchScene::SheetSwing | BenchScene::SheetWind | BenchScene::SheetStiff
            ) {
                return Err(CliError::usage(format!(
                    "bench precision takes --scene sheet-swing, sheet-wind or sheet-stiff, not '{}'",
                    scene.name()
                )));
            }
            precision::run(scene, &out)
        }
        BenchCommand::Stability { out, integrator } => {
            let chosen = if integrator.is_empty() {
                Integrator::ALL.to_vec()
            } else {
                integrator
            };
            stability::run(&out, &chosen)
        }
        BenchCommand::Scaling {
            out,
            min_points,
            max_points,
            seconds,
            threads,
        } => scaling::run(
            &out,
            min_points,
            max_points,
            positive("--seconds", seconds)?,
            &threads.iter().map(|&t| usize::from(t)).collect::<Vec<_>>(),
        ),
        BenchCommand::Run {
            scene,
            integrator,
            dt,
            seconds,
            grid,
            positions_csv,
            json,
            self_contact,
            threads,
            repeat,
        } => {
            let dt = positive("--dt", dt)?;
            let seconds = positive("--seconds", seconds)?;
            let grid = match grid {
                Some(g) => Some(parse_grid(&g)?),
                None => None,
            };
            if grid.is_some() && scene != BenchScene::DrapeCapsules {
                return Err(CliError::usage(
                    "--grid applies to the drape-capsules scene only",
                ));
            }
            run::run(run::RunConfig {
                scene,
                integrator,
                dt,
                seconds,
                grid,
                positions_csv,
                json,
                self_contact: self_contact.is_on(),
                threads: threads.into(),
                repeat: repeat.into(),
            })
        }
    }
}

/// A finite value > 0, or a usage error naming the flag.
fn positive(flag: &str, v: f64) -> Result<f64, CliError> {
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(CliError::usage(format!(
            "{flag} must be a finite number > 0, got {v}"
        )))
    }
}

/// `NXxNY`, both at least 2.
fn parse_grid(s: &str) -> Result<(usize, usize), CliError> {
    let bad = || {
        CliError::usage(format!(
            "--grid takes NXxNY with NX, NY >= 2 (e.g. 64x24), got '{s}'"
        ))
    };
    let (a, b) = s.split_once(['x', 'X']).ok_or_else(bad)?;
    let nx: usize = a.trim().parse().map_err(|_| bad())?;
    let ny: usize = b.trim().parse().map_err(|_| bad())?;
    if nx < 2 || ny < 2 {
        return Err(bad());
    }
    Ok((nx, ny))
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::Parser;

    /// `hula-cad bench` alone, for parsing its arguments.
    #[derive(Parser, Debug)]
    struct Bench {
        #[command(flatten)]
        args: BenchArgs,
    }

    /// The exit code and message of parsing `bench run --scene <scene> --integrator
    /// <integrator> --dt 0.001`.
    fn parse_run(scene: &str, integrator: &str) -> Result<BenchCommand, (i32, String)> {
        let argv = [
            "bench",
            "run",
            "--scene",
            scene,
            "--integrator",
            integrator,
            "--dt",
            "0.001",
        ];
        Bench::try_parse_from(argv)
            .map(|b| b.args.command)
            .map_err(|e| (e.exit_code(), e.to_string()))
    }

    /// The integrator `bench run --integrator <name>` takes, or the exit code of refusing it.
    fn parse_integrator(name: &str) -> Result<Integrator, (i32, String)> {
        match parse_run("sheet-swing", name)? {
            BenchCommand::Run { integrator, .. } => Ok(integrator),
            other => panic!("parsed as {other:?}"),
        }
    }

    #[test]
    fn scene_names_parse_and_an_unknown_one_is_a_usage_error() {
        for n in BenchScene::ALL {
            match parse_run(n.name(), "rk4").unwrap() {
                BenchCommand::Run { scene, .. } => assert_eq!(scene, n),
                other => panic!("parsed as {other:?}"),
            }
        }
        let (code, message) = parse_run("skirt", "rk4").unwrap_err();
        assert_eq!(code, 2);
        assert!(message.contains("drape-capsules"));
    }

    #[test]
    fn grid_and_numbers_are_checked() {
        assert_eq!(parse_grid("64x24").unwrap(), (64, 24));
        assert_eq!(parse_grid("128X48").unwrap(), (128, 48));
        for bad in ["64", "1x5", "ax3", "64x"] {
            assert_eq!(parse_grid(bad).unwrap_err().code(), 2, "{bad}");
        }
        assert_eq!(positive("--dt", 0.0).unwrap_err().code(), 2);
        assert_eq!(positive("--dt", -1e-3).unwrap_err().code(), 2);
        assert_eq!(positive("--dt", f64::NAN).unwrap_err().code(), 2);
        assert_eq!(positive("--dt", 1e-3).unwrap(), 1e-3);
        assert_eq!(parse_integrator("verlet").unwrap_err().0, 2);
        assert_eq!(parse_integrator("xpbd").unwrap(), Integrator::Xpbd);
    }
}
