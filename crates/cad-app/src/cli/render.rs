//! `hula-cad render` (owned by its issue; being written).

use super::{CliError, CliResult};

/// Arguments of `hula-cad render`.
#[derive(clap::Args, Debug)]
pub struct RenderArgs {}

/// Runs `hula-cad render`.
pub fn run(_args: RenderArgs) -> CliResult {
    Err(CliError::failure("'render' is not built yet"))
}
