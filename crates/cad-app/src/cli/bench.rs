//! `hula-cad bench` (owned by its issue; being written).

use super::{CliError, CliResult};

/// Arguments of `hula-cad bench`.
#[derive(clap::Args, Debug)]
pub struct BenchArgs {}

/// Runs `hula-cad bench`.
pub fn run(_args: BenchArgs) -> CliResult {
    Err(CliError::failure("'bench' is not built yet"))
}
