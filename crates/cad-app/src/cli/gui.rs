//! Opens the CAD window (owned by the cad-app issue; being written).

use super::{CliError, CliResult};

/// Opens the GUI on the built-in default project.
pub fn run() -> CliResult {
    Err(CliError::failure("the GUI is not built yet"))
}
