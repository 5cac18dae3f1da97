//! `hula-cad inspect FILE.gltf|FILE.glb [--json]`: skins, humanoid roles found and missing,
//! animation clips of an avatar file. The report itself is `anim::InspectReport`.

use std::path::PathBuf;

use super::{CliError, CliResult};

/// Arguments of `hula-cad inspect`.
#[derive(clap::Args, Debug)]
pub struct InspectArgs {
    /// The glTF 2.0 file (.gltf or .glb).
    pub file: PathBuf,
    /// Print one JSON object instead of the human-readable report.
    #[arg(long)]
    pub json: bool,
}

/// Runs `hula-cad inspect`.
pub fn run(args: InspectArgs) -> CliResult {
    let report = anim::InspectReport::from_file(&args.file)
        .map_err(|e| CliError::usage(format!("cannot inspect {}: {e}", args.file.display())))?;
    if args.json {
        let s = serde_json::to_string(&report)
            .map_err(|e| CliError::failure(format!("cannot write the report: {e}")))?;
        println!("{s}");
    } else {
        print!("{}", report.to_text(&args.file.display().to_string()));
    }
    Ok(())
}
