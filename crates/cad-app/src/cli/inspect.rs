//! `hula-cad inspect` (owned by its issue; being written).

use super::{CliError, CliResult};

/// Arguments of `hula-cad inspect`.
#[derive(clap::Args, Debug)]
pub struct InspectArgs {}

/// Runs `hula-cad inspect`.
pub fn run(_args: InspectArgs) -> CliResult {
    Err(CliError::failure("'inspect' is not built yet"))
}
