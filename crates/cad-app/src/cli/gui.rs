//! Opens the CAD window (no subcommand).

use super::{CliError, CliResult};

/// Opens the GUI on the built-in default project.
#[cfg(feature = "gui")]
pub fn run() -> CliResult {
    crate::app::run().map_err(|e| CliError::failure(format!("the window could not open: {e}")))
}

/// Explains that this build has no GUI.
#[cfg(not(feature = "gui"))]
pub fn run() -> CliResult {
    Err(CliError::failure(
        "this hula-cad was built without the `gui` feature: rebuild with default features to open \
         the window, or use a subcommand (see --help)",
    ))
}
