//! Older project formats, frozen as they were written, and their migration to the current one.
//!
//! Version 1 (the first release) was a flat record with lengths in centimetres, the step as a
//! name, a fixed 60 Hz frame with a substep count, and no wind or contact settings. Version 2
//! nests the parts under their owning crates' types, stores every length in metres and the
//! substep in seconds, and adds wind and contact. Version 3 makes the pa'u's `layers` real:
//! N sheets of cloth sewn together at the rows instead of one sheet of N times the mass and
//! stiffness, at most [`pattern::MAX_LAYERS`], each with an optional length, fabric and print
//! of its own (`layer_styles`); a version-2 `layers: N` becomes N real layers of the design's
//! length, fabric and print.

use crate::document::{AvatarChoice, Project};
use anim::{DanceSpec, StepKind, StepSpec};
use body_capsules::Preset;
use cloth_core::Integrator;
use pattern::{Fabric, FabricPreset, FinishedLength, PrintSpec};
use serde::Deserialize;

/// Why a version-1 file cannot become a current project: a name or value v1 never allowed.
#[derive(Debug, thiserror::Error)]
pub enum MigrationError {
    /// `integrator` is not an integrator's name.
    #[error("integrator: {0}")]
    Integrator(#[from] cloth_core::UnknownIntegrator),
    /// `substeps_per_frame` is 0.
    #[error("substeps_per_frame must be at least 1")]
    NoSubsteps,
    /// `avatar_preset` names no preset.
    #[error("unknown avatar preset '{0}'")]
    AvatarPreset(String),
    /// `fullness` (panel length ÷ waist) is below 1 or not finite.
    #[error("fullness must be at least 1, got {0}")]
    Fullness(f64),
    /// `fabric` names no v1 fabric.
    #[error("unknown fabric '{0}' in a version-1 file")]
    Fabric(String),
    /// `step` names no hula step.
    #[error("unknown step '{0}' in a version-1 file")]
    Step(String),
    /// `costume.pau.layers` of a version-2 file is more than real layers can be: version 2
    /// allowed 8 (one sheet of 8 times the mass), version 3 simulates each layer, at most
    /// [`pattern::MAX_LAYERS`].
    #[error(
        "costume.pau.layers: {0} layers were one sheet of {0} times the fabric in version 2; \
         real layers are 1 to {max}: set layers to {max} or fewer",
        max = pattern::MAX_LAYERS
    )]
    Layers(u32),
}

/// A version-1 project file, exactly as it was written (frozen: never change this struct).
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(rename = "Project")]
pub(crate) struct ProjectV1 {
    /// Always 1.
    pub format_version: u32,
    /// Name for people.
    pub name: String,
    /// Name of the avatar preset the measurements started from (`child`, `slim`, `average`,
    /// `full-figured`).
    pub avatar_preset: String,
    /// Standing height, cm.
    pub height_cm: f64,
    /// Waist circumference, cm.
    pub waist_cm: f64,
    /// Hip circumference, cm.
    pub hip_cm: f64,
    /// Finished skirt length from the waist, cm.
    pub skirt_length_cm: f64,
    /// Hem width ÷ waist.
    pub fullness: f64,
    /// Fabric preset name.
    pub fabric: String,
    /// Hula step name (`kaholo`, `kao`, `hela`, `uwehe`, `ami`), danced in a loop.
    pub step: String,
    /// Tempo, beats per minute.
    pub tempo_bpm: f64,
    /// Integrator name (`euler`, `fb-euler`, `rk4`).
    pub integrator: String,
    /// Substeps per 60 Hz frame.
    pub substeps_per_frame: u32,
    /// Cloth point spacing, cm.
    pub mesh_spacing_cm: f64,
    /// Imported print image, relative to the project file (optional).
    #[serde(default)]
    pub print_image: Option<String>,
}

/// Centimetres to metres.
fn cm(v: f64) -> f64 {
    v / 100.0
}

/// Migrates a version-1 project: lengths cm → m, the substep count of a 60 Hz frame → a substep
/// in seconds, default wind and contact (v1 had none). Fails on names v1 never allowed.
pub(crate) fn v1_to_v2(old: ProjectV1) -> Result<Project, MigrationError> {
    let mut p = Project {
        name: old.name.clone(),
        ..Project::default()
    };

    let integrator: Integrator = old.integrator.parse()?;
    if old.substeps_per_frame == 0 {
        return Err(MigrationError::NoSubsteps);
    }
    p.simulation.frame_rate_hz = 60.0;
    p.simulation.solver.integrator = integrator;
    p.simulation.solver.dt = 1.0 / (60.0 * old.substeps_per_frame as f64);
    p.simulation.mesh.spacing_m = cm(old.mesh_spacing_cm);

    set_avatar(&mut p.avatar, &old)?;
    set_costume(&mut p, &old)?;
    set_motion(&mut p, &old)?;
    Ok(p)
}

fn set_avatar(avatar: &mut AvatarChoice, old: &ProjectV1) -> Result<(), MigrationError> {
    let preset = Preset::from_name(&old.avatar_preset)
        .ok_or_else(|| MigrationError::AvatarPreset(old.avatar_preset.clone()))?;
    // v1 stored three measurements; the others come from the preset.
    let mut m = preset.measurements();
    m.height = cm(old.height_cm);
    m.waist = cm(old.waist_cm);
    m.hip = cm(old.hip_cm);
    *avatar = AvatarChoice::Parametric {
        preset,
        measurements: m,
    };
    Ok(())
}

/// v1 fabric names and the presets they became.
fn fabric_preset(name: &str) -> Option<FabricPreset> {
    Some(match name {
        "poly-cotton" | "poly-cotton-broadcloth" => FabricPreset::PolyCottonBroadcloth,
        "quilting-cotton" => FabricPreset::QuiltingCotton,
        "satin" => FabricPreset::Satin,
        "chiffon" => FabricPreset::Chiffon,
        _ => return None,
    })
}

/// Size a v1 imported image was printed at (v1 had no size field: it always used 30 cm).
const V1_IMAGE_SIZE_CM: [f64; 2] = [30.0, 30.0];

fn set_costume(p: &mut Project, old: &ProjectV1) -> Result<(), MigrationError> {
    let pau = &mut p.costume.pau;
    // v1 gave the fullness (panel length ÷ waist) rather than the panel length.
    if !(old.fullness.is_finite() && old.fullness >= 1.0) {
        return Err(MigrationError::Fullness(old.fullness));
    }
    pau.fabric_length_m = old.fullness * cm(old.waist_cm);
    pau.length = FinishedLength::Custom(cm(old.skirt_length_cm));
    let preset =
        fabric_preset(&old.fabric).ok_or_else(|| MigrationError::Fabric(old.fabric.clone()))?;
    pau.fabric = Fabric::preset(preset);
    if let Some(img) = &old.print_image {
        pau.print = PrintSpec::image(img, V1_IMAGE_SIZE_CM);
    }
    Ok(())
}

/// v1 stored one step danced in a loop, named like anim's `StepKind` in snake case.
fn set_motion(p: &mut Project, old: &ProjectV1) -> Result<(), MigrationError> {
    let kind: StepKind =
        ron::from_str(&old.step).map_err(|_| MigrationError::Step(old.step.clone()))?;
    let step = StepSpec {
        tempo_bpm: old.tempo_bpm as f32,
        ..StepSpec::new(kind)
    };
    p.motion.dance = DanceSpec {
        steps: vec![step],
        crossfade_s: 0.3,
        heading_deg: 0.0,
    };
    p.motion.looping = true;
    Ok(())
}

/// Migrates a version-2 project (version 3's schema without `layer_styles`): its `layers: N`
/// become N real layers of the design's length, fabric and print. A count above
/// [`pattern::MAX_LAYERS`] is refused naming the field rather than clamped, so no file loads
/// as a lighter costume than it was saved as.
pub(crate) fn v2_to_v3(mut p: Project) -> Result<Project, MigrationError> {
    let pau = &mut p.costume.pau;
    if pau.layers > pattern::MAX_LAYERS {
        return Err(MigrationError::Layers(pau.layers));
    }
    // version 2 had no per-layer styles: a field of that name was never read
    pau.layer_styles.clear();
    p.format_version = crate::document::FORMAT_VERSION;
    Ok(p)
}
