//! `hula-cad pattern [PROJECT.ron] [--json] [--svg FILE.svg]`: the cut list of a paʻu design
//! (the project's costume, or the built-in default paʻu), as text or JSON, and its SVG cut plan.
//! All logic lives in the `pattern` crate (layout) and the `project` crate (the avatar's body
//! measurements, [`project::body_measurements`]); this module only reads arguments and files.

use super::{CliError, CliResult};
use pattern::UnitSystem;
use std::path::PathBuf;

/// Arguments of `hula-cad pattern`.
#[derive(clap::Args, Debug)]
pub struct PatternArgs {
    /// Project file (.ron); without one, the built-in default paʻu on the default body.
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
    // a project's body is measured on its avatar exactly as the scene fits the skirt (glTF
    // avatars too)
    let (design, body) = match &args.project {
        // pattern's default body (the cut list's documented default)
        None => (
            pattern::PauDesign::default(),
            pattern::BodyMeasurements::default(),
        ),
        Some(path) => {
            let p = project::Project::load(path)?;
            let body = project::body_measurements(&p, &project::paths::base_dir_of(path)).map_err(
                |source| CliError::Body {
                    path: path.clone(),
                    source,
                },
            )?;
            (p.costume.pau, body)
        }
    };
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
