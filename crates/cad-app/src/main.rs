//! `hula-cad`: with no subcommand it opens the CAD window; the subcommands do headless work.
//! Everything is in the `cad_app` library: this only parses the command line and runs it.

use clap::Parser;
use std::process::ExitCode;

fn main() -> ExitCode {
    match cad_app::Cli::parse().run() {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("hula-cad: {e}");
            ExitCode::from(e.code())
        }
    }
}
