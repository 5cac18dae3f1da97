//! `hula-cad pattern` (owned by its issue; being written).

use super::{CliError, CliResult};

/// Arguments of `hula-cad pattern`.
#[derive(clap::Args, Debug)]
pub struct PatternArgs {}

/// Runs `hula-cad pattern`.
pub fn run(_args: PatternArgs) -> CliResult {
    Err(CliError::failure("'pattern' is not built yet"))
}
