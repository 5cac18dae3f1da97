//! `hula-cad`: with no subcommand it opens the CAD window; the subcommands do headless work.

use clap::{Parser, Subcommand};
use std::process::ExitCode;

#[cfg(feature = "gui")]
mod app;
mod cli;
#[cfg(feature = "gui")]
mod render;
#[cfg(feature = "gui")]
mod viewport;

/// hula-cad: design a pa'u skirt and watch it move on a dancing avatar.
#[derive(Parser, Debug)]
#[command(name = "hula-cad", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Benchmarks: work-precision, stability limits, and single timed runs.
    Bench(cli::bench::BenchArgs),
    /// Simulate a project without a window and report speed, penetration and energy.
    Simulate(cli::simulate::SimulateArgs),
    /// Draw the viewport at a chosen dance time to a PNG, without showing a window.
    Render(cli::render::RenderArgs),
    /// Inspect a glTF avatar: skins, humanoid roles found and missing, animation clips.
    Inspect(cli::inspect::InspectArgs),
    /// Fit the 13 lower-body capsules to an avatar and report the fit quality.
    Fit(cli::fit::FitArgs),
    /// Print a pa'u design's cut list, optionally writing the SVG cut plan.
    Pattern(cli::pattern::PatternArgs),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        None => cli::gui::run(),
        Some(Command::Bench(a)) => cli::bench::run(a),
        Some(Command::Simulate(a)) => cli::simulate::run(a),
        Some(Command::Render(a)) => cli::render::run(a),
        Some(Command::Inspect(a)) => cli::inspect::run(a),
        Some(Command::Fit(a)) => cli::fit::run(a),
        Some(Command::Pattern(a)) => cli::pattern::run(a),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("hula-cad: {}", e.message);
            ExitCode::from(e.code)
        }
    }
}
