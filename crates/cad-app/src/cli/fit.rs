//! `hula-cad fit` (owned by its issue; being written).

use super::{CliError, CliResult};

/// Arguments of `hula-cad fit`.
#[derive(clap::Args, Debug)]
pub struct FitArgs {}

/// Runs `hula-cad fit`.
pub fn run(_args: FitArgs) -> CliResult {
    Err(CliError::failure("'fit' is not built yet"))
}
