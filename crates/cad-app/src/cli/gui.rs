//! Opens the CAD window (no subcommand).

use super::CliResult;

/// Opens the window on the built-in default project.
#[cfg(feature = "gui")]
pub fn run() -> CliResult {
    Ok(crate::app::run()?)
}

/// Explains that this build has no window.
#[cfg(not(feature = "gui"))]
pub fn run() -> CliResult {
    Err(super::CliError::NoWindow)
}
