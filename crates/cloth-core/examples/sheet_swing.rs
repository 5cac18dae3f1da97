//! Runs the `sheet-swing` benchmark scene and prints the final positions as CSV.
//!
//! ```text
//! cargo run --release -p cloth-core --example sheet_swing -- --integrator rk4 --dt 0.0001 --seconds 1 > pos.csv
//! ```
//! Output: header `index,x,y,z`, then one row per point (index = `j*17+i`), positions in m with
//! full f64 precision (shortest round-trip form). Flags: `--integrator`
//! (`euler`, `fb-euler`, `rk4`, also `implicit-euler`, `xpbd`; default `rk4`), `--dt` (s,
//! default 1e-4), `--seconds` (s, default 1), `--wind` (use the `sheet-wind` variant). A bad
//! flag or value prints an error and exits with code 2.

use cloth_core::{Integrator, Solver, scenes};
use std::io::{BufWriter, Write};
use std::process::ExitCode;

struct Args {
    integrator: Integrator,
    dt: f64,
    seconds: f64,
    wind: bool,
}

const USAGE: &str = "usage: sheet_swing [--integrator euler|fb-euler|rk4|implicit-euler|xpbd] [--dt SECONDS] [--seconds SECONDS] [--wind]";

fn parse_positive(flag: &str, value: Option<String>, allow_zero: bool) -> Result<f64, String> {
    let value = value.ok_or_else(|| format!("{flag} needs a value"))?;
    let x: f64 = value
        .parse()
        .map_err(|_| format!("{flag}: '{value}' is not a number"))?;
    if !x.is_finite() || x < 0.0 || (!allow_zero && x == 0.0) {
        let what = if allow_zero {
            "a finite number >= 0"
        } else {
            "a finite number > 0"
        };
        return Err(format!("{flag}: '{value}' must be {what}"));
    }
    Ok(x)
}

/// What the command line asks for: run with these arguments, or print the usage.
enum Command {
    Run(Args),
    Help,
}

fn parse_args(cli: impl IntoIterator<Item = String>) -> Result<Command, String> {
    let mut args = Args {
        integrator: Integrator::Rk4,
        dt: 1e-4,
        seconds: 1.0,
        wind: false,
    };
    let mut it = cli.into_iter();
    while let Some(flag) = it.next() {
        match flag.as_str() {
            "--integrator" => {
                let v = it.next().ok_or("--integrator needs a value")?;
                args.integrator = v.parse().map_err(|e| format!("--integrator: {e}"))?;
            }
            "--dt" => args.dt = parse_positive("--dt", it.next(), false)?,
            "--seconds" => args.seconds = parse_positive("--seconds", it.next(), true)?,
            "--wind" => args.wind = true,
            "-h" | "--help" => return Ok(Command::Help),
            other => return Err(format!("unknown flag '{other}'")),
        }
    }
    Ok(Command::Run(args))
}

/// Writes `index,x,y,z` rows to stdout; f64 `Display` is the shortest form that round-trips.
fn write_csv(pos: &[glam::DVec3]) -> std::io::Result<()> {
    let mut out = BufWriter::new(std::io::stdout().lock());
    writeln!(out, "index,x,y,z")?;
    for (i, p) in pos.iter().enumerate() {
        writeln!(out, "{i},{},{},{}", p.x, p.y, p.z)?;
    }
    out.flush()
}

fn main() -> ExitCode {
    let args = match parse_args(std::env::args().skip(1)) {
        Ok(Command::Run(a)) => a,
        Ok(Command::Help) => {
            println!("{USAGE}");
            return ExitCode::SUCCESS;
        }
        Err(e) => {
            eprintln!("error: {e}\n{USAGE}");
            return ExitCode::from(2);
        }
    };
    let (mut cloth, mut settings) = if args.wind {
        scenes::sheet_wind()
    } else {
        scenes::sheet_swing()
    };
    settings.integrator = args.integrator;
    settings.dt = args.dt;
    let mut solver = Solver::new(settings, &cloth);
    let steps = (args.seconds / args.dt).round() as u64;
    for _ in 0..steps {
        solver.step(&mut cloth, &[]);
    }
    let stretch = cloth_core::max_stretch_ratio(&cloth);
    if !cloth_core::all_finite(&cloth) {
        eprintln!("warning: the simulation became unstable (non-finite positions)");
    } else if stretch > 10.0 {
        eprintln!(
            "warning: the simulation diverged (a spring is {stretch:e} times its rest length)"
        );
    }
    match write_csv(cloth.positions()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: writing the output: {e}");
            ExitCode::FAILURE
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(args: &[&str]) -> Result<Command, String> {
        parse_args(args.iter().map(|s| s.to_string()))
    }

    #[test]
    fn flags_are_parsed() {
        let Ok(Command::Run(a)) = parse(&[
            "--integrator",
            "fb-euler",
            "--dt",
            "0.001",
            "--seconds",
            "2",
        ]) else {
            panic!("should parse");
        };
        assert_eq!(
            (a.integrator, a.dt, a.seconds, a.wind),
            (Integrator::FbEuler, 0.001, 2.0, false)
        );
        let Ok(Command::Run(a)) = parse(&[]) else {
            panic!("defaults")
        };
        assert_eq!(
            (a.integrator, a.dt, a.seconds),
            (Integrator::Rk4, 1e-4, 1.0)
        );
        assert!(matches!(parse(&["--help"]), Ok(Command::Help)));
    }

    #[test]
    fn bad_values_are_clear_errors() {
        let e = parse(&["--integrator", "verlet"]).err().unwrap();
        assert!(e.contains("verlet") && e.contains("rk4"), "{e}");
        assert!(parse(&["--dt", "0"]).err().unwrap().contains("> 0"));
        assert!(
            parse(&["--dt", "abc"])
                .err()
                .unwrap()
                .contains("not a number")
        );
        assert!(parse(&["--seconds", "-1"]).is_err());
        assert!(parse(&["--dt"]).err().unwrap().contains("needs a value"));
        assert!(
            parse(&["--frobnicate"])
                .err()
                .unwrap()
                .contains("unknown flag")
        );
    }
}
