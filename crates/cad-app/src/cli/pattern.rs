//! `hula-cad pattern [PROJECT.ron] [--json] [--svg FILE.svg]`: the cut list of a paʻu design
//! (the project's costume on its avatar, or the default project's), as text or JSON, and its SVG cut plan.
//! All logic lives in the `pattern` crate (layout) and the `project` crate (the avatar's body
//! measurements, [`project::body_measurements`]); this module only reads arguments and files.

use super::{CliError, CliResult};
use pattern::UnitSystem;
use std::path::PathBuf;

/// Arguments of `hula-cad pattern`.
#[derive(clap::Args, Debug)]
pub struct PatternArgs {
    /// Project file (.ron); without one, the default project's paʻu on its avatar.
    pub project: Option<PathBuf>,
    /// Print the cut list as JSON instead of text.
    #[arg(long)]
    pub json: bool,
    /// Also write the 1:1 SVG cut plan (sizes in mm) to this file.
    #[arg(long, value_name = "FILE.svg")]
    pub svg: Option<PathBuf>,
    /// Show lengths in the text cut list in inches and yards.
    #[arg(long)]
    pub imperial: bool,
}

/// Runs `hula-cad pattern`.
pub fn run(args: PatternArgs) -> CliResult {
    // the body is measured on the project's avatar exactly as the scene fits the skirt (glTF
    // avatars too); without a project, on the default project's avatar, so that the cut list,
    // the window and `simulate` agree
    let (p, base, label) = match &args.project {
        None => (
            project::Project::default(),
            PathBuf::from("."),
            PathBuf::from("built-in default project"),
        ),
        Some(path) => (
            project::Project::load(path)?,
            project::paths::base_dir_of(path),
            path.clone(),
        ),
    };
    let body = project::body_measurements(&p, &base).map_err(|source| CliError::Body {
        path: label,
        source,
    })?;
    let design = p.costume.pau;
    let layout = design.layout(&body)?;
    let units = if args.imperial {
        UnitSystem::Imperial
    } else {
        UnitSystem::Metric
    };
    if let Some(svg_path) = &args.svg {
        let svg = pattern::cut_plan_svg(&design, &layout, units);
        std::fs::write(svg_path, svg).map_err(|source| CliError::Write {
            path: svg_path.clone(),
            source,
        })?;
    }
    if args.json {
        println!("{}", serde_json::to_string_pretty(&layout.summary())?);
    } else {
        print!(
            "{}",
            layout.cut_list_text(&design.name, &design.fabric.name, units)
        );
        if let Some(svg_path) = &args.svg {
            println!("Cut plan written to {}", svg_path.display());
        }
    }
    Ok(())
}
