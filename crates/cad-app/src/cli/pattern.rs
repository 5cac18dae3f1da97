//! `hula-cad pattern [PROJECT.ron] [--json] [--svg FILE.svg]`: the cut list of a pa'u design
//! (the project's costume, or the built-in default pa'u), as text or JSON, and its SVG cut plan.
//! All logic lives in the `pattern` crate; this module only reads arguments and files.

use super::{CliError, CliResult};
use pattern::{BodyMeasurements, PauDesign, UnitSystem};
use std::path::PathBuf;

/// Arguments of `hula-cad pattern`.
#[derive(clap::Args, Debug)]
pub struct PatternArgs {
    /// Project file (.ron); without one, the built-in default pa'u on the default body.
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

/// The body a pa'u is cut for, from a project's avatar. Circumferences are the avatar's waist
/// and hip girths; heights come from the parametric avatar's joints (spine ≈ waistline, hips
/// joint ≈ hip line, knee and ankle joints). A glTF avatar gives the default body until the
/// avatar crates expose its landmarks.
fn pau_body(project: &project::Project) -> (BodyMeasurements, Option<&'static str>) {
    match &project.avatar {
        project::AvatarChoice::Parametric { measurements: m, .. } => {
            let plan = body_capsules::parametric::BodyPlan::new(m);
            let y = |name: &str| {
                body_capsules::parametric::JOINT_NAMES
                    .iter()
                    .position(|n| n.ends_with(name))
                    .map(|i| plan.joints[i].y)
            };
            match (y(":Spine"), y(":Hips"), y(":LeftLeg"), y(":LeftFoot")) {
                (Some(w), Some(h), Some(k), Some(a)) => (
                    BodyMeasurements {
                        waist_circumference_m: m.waist,
                        hip_circumference_m: m.hip,
                        waist_height_m: w,
                        hip_height_m: h,
                        knee_height_m: k,
                        ankle_height_m: a,
                    },
                    None,
                ),
                _ => (
                    BodyMeasurements { waist_circumference_m: m.waist, hip_circumference_m: m.hip, ..Default::default() },
                    Some("avatar joints not found: default heights used"),
                ),
            }
        }
        project::AvatarChoice::Gltf { .. } => {
            (BodyMeasurements::default(), Some("glTF avatar: the default body measurements are used"))
        }
    }
}

/// Runs `hula-cad pattern`.
pub fn run(args: PatternArgs) -> CliResult {
    let (design, body, note): (PauDesign, BodyMeasurements, Option<&str>) = match &args.project {
        None => (PauDesign::default(), BodyMeasurements::default(), None),
        Some(path) => {
            let p = project::Project::load(path).map_err(|e| CliError::usage(e.to_string()))?;
            let (body, note) = pau_body(&p);
            (p.costume.pau, body, note)
        }
    };
    if let Some(n) = note {
        eprintln!("hula-cad pattern: note: {n}");
    }
    let layout = design.layout(&body).map_err(|e| CliError::usage(format!("invalid design: {e}")))?;
    let units = if args.imperial { UnitSystem::Imperial } else { UnitSystem::Metric };
    if let Some(svg_path) = &args.svg {
        let svg = pattern::cut_plan_svg(&design, &layout, units);
        std::fs::write(svg_path, svg)
            .map_err(|e| CliError::failure(format!("cannot write {}: {e}", svg_path.display())))?;
    }
    if args.json {
        let s = serde_json::to_string_pretty(&layout.summary())
            .map_err(|e| CliError::failure(format!("cannot encode JSON: {e}")))?;
        println!("{s}");
    } else {
        print!("{}", layout.cut_list_text(&design.name, &design.fabric.name, units));
        if let Some(svg_path) = &args.svg {
            println!("Cut plan written to {}", svg_path.display());
        }
    }
    Ok(())
}
