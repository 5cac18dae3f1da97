//! The project document: everything a costume maker designs, as one serde value.
//!
//! The parts come from the crates that own their meaning (avatar measurements from
//! `body-capsules`, the pa'u design, fabric and print from `pattern`, the dance from `anim`, the
//! solver settings from `cloth-core`); this module only gathers them with a format version and
//! the few settings that belong to the pipeline itself (frame rate, mesh resolution).

use crate::file::FORMAT_VERSION;
use crate::interim;
use cloth_core::SimSettings;
use serde::{Deserialize, Serialize};
use std::path::PathBuf;

/// A hula-cad project: avatar, costume, motion and simulation settings.
///
/// `Default` is the built-in default project (default avatar preset, default pa'u, kāholo).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Project {
    /// Format version of the file; always [`FORMAT_VERSION`] in memory.
    pub format_version: u32,
    /// A name for people (window title, reports).
    pub name: String,
    /// Who dances.
    pub avatar: AvatarChoice,
    /// What is worn.
    pub costume: Costume,
    /// How the avatar dances.
    pub motion: Motion,
    /// How the cloth is simulated.
    pub simulation: Simulation,
}

impl Default for Project {
    fn default() -> Self {
        Self {
            format_version: FORMAT_VERSION,
            name: "Default pa'u".to_string(),
            avatar: AvatarChoice::default(),
            costume: Costume::default(),
            motion: Motion::default(),
            simulation: Simulation::default(),
        }
    }
}

/// The avatar: the parametric body from measurements, or a glTF file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum AvatarChoice {
    /// The built-in parametric avatar from measurements (a preset, possibly edited).
    Parametric {
        /// Name of the preset the measurements started from (for the UI).
        preset: String,
        /// The body measurements, m.
        measurements: interim::Measurements,
    },
    /// A skinned glTF/GLB avatar; `path` is relative to the project file's folder.
    Gltf {
        /// Path of the .gltf/.glb file, relative to the project folder (or absolute).
        path: PathBuf,
    },
}

impl Default for AvatarChoice {
    fn default() -> Self {
        let preset = interim::MeasurementPreset::default();
        AvatarChoice::Parametric { preset: preset.name().to_string(), measurements: preset.measurements() }
    }
}

/// The costume: the pa'u design with its fabric and print (pattern's [`pattern::PauDesign`]
/// holds all three; an imported print image's path is relative to the project folder).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Costume {
    /// Cut, construction, fabric and print of the skirt.
    pub pau: pattern::PauDesign,
}

/// The dance and its playback.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Motion {
    /// Which steps, at what tempo and amplitude.
    pub dance: interim::DanceSpec,
    /// Playback speed factor (1 = as danced).
    pub speed: f64,
    /// Start over at the end of the dance.
    pub looping: bool,
}

impl Default for Motion {
    fn default() -> Self {
        Self { dance: interim::DanceSpec::default(), speed: 1.0, looping: true }
    }
}

/// Settings of the simulation pipeline.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Simulation {
    /// The solver: integrator, substep Δt (s), gravity, air damping, wind, contact k/b/μ.
    pub solver: SimSettings,
    /// Frames per second of the pipeline: capsules and waist targets are updated once per frame,
    /// Hz.
    pub frame_rate_hz: f64,
    /// Skirt mesh resolution: point spacing on the flat fabric (m; smaller is finer and
    /// slower) and render subdivisions.
    pub mesh: pattern::MeshResolution,
}

impl Default for Simulation {
    fn default() -> Self {
        Self { solver: SimSettings::default(), frame_rate_hz: 60.0, mesh: pattern::MeshResolution::default() }
    }
}

impl Simulation {
    /// Substeps per frame implied by the frame rate and the substep (at least 1).
    pub fn substeps_per_frame(&self) -> u32 {
        ((1.0 / self.frame_rate_hz) / self.solver.dt).round().max(1.0) as u32
    }
}

fn check(ok: bool, what: &str, problem: &mut Vec<String>) {
    if !ok {
        problem.push(what.to_string());
    }
}

impl Project {
    /// Checks ranges that serde cannot: positive finite step sizes, spacing and speeds.
    /// Returns a message naming every bad value.
    pub fn validate(&self) -> Result<(), String> {
        let mut bad = Vec::new();
        let s = &self.simulation;
        check(s.solver.dt.is_finite() && s.solver.dt > 0.0, "simulation.solver.dt must be > 0 s", &mut bad);
        check(
            s.frame_rate_hz.is_finite() && s.frame_rate_hz > 0.0,
            "simulation.frame_rate_hz must be > 0 Hz",
            &mut bad,
        );
        check(
            s.mesh.spacing_m.is_finite() && (0.002..=0.2).contains(&s.mesh.spacing_m),
            "simulation.mesh.spacing_m must be 0.002 to 0.2 m",
            &mut bad,
        );
        let c = &s.solver.contact;
        check(
            c.stiffness >= 0.0 && c.damping >= 0.0 && c.friction >= 0.0 && c.margin >= 0.0,
            "simulation.solver.contact values must be >= 0",
            &mut bad,
        );
        check(
            self.motion.speed.is_finite() && self.motion.speed >= 0.0,
            "motion.speed must be >= 0",
            &mut bad,
        );
        if let Err(e) = self.costume.pau.fabric.validate() {
            bad.push(format!("costume.pau.{e}"));
        }
        if let Err(e) = self.costume.pau.print.validate() {
            bad.push(format!("costume.pau.{e}"));
        }
        if bad.is_empty() { Ok(()) } else { Err(bad.join("; ")) }
    }
}
