//! `hula-cad simulate` (owned by its issue; being written).

use super::{CliError, CliResult};

/// Arguments of `hula-cad simulate`.
#[derive(clap::Args, Debug)]
pub struct SimulateArgs {}

/// Runs `hula-cad simulate`.
pub fn run(_args: SimulateArgs) -> CliResult {
    Err(CliError::failure("'simulate' is not built yet"))
}
