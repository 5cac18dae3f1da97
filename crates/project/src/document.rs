//! The project document: everything a costume maker designs, as one serde value.
//!
//! The parts come from the crates that own their meaning (avatar measurements from
//! `body-capsules`, the pa'u design, fabric and print from `pattern`, the dance from `anim`, the
//! solver settings from `cloth-core`); this module only gathers them with a format version and
//! the few settings that belong to the pipeline itself (frame rate, mesh resolution).

use cloth_core::SimSettings;
use serde::{Deserialize, Serialize};
use std::path::PathBuf;

/// The format version this build writes. Older versions are migrated on load; newer ones are
/// refused.
pub const FORMAT_VERSION: u32 = 2;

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
        /// The preset the measurements started from (for the UI).
        preset: body_capsules::Preset,
        /// The body measurements, m.
        measurements: body_capsules::Measurements,
    },
    /// A skinned glTF/GLB avatar; `path` is relative to the project file's folder.
    Gltf {
        /// Path of the .gltf/.glb file, relative to the project folder (or absolute).
        path: PathBuf,
    },
}

impl Default for AvatarChoice {
    fn default() -> Self {
        let preset = body_capsules::Preset::Average;
        AvatarChoice::Parametric {
            preset,
            measurements: preset.measurements(),
        }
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
    /// Which steps, at what tempo and amplitude, and the cross-fades between them.
    pub dance: anim::DanceSpec,
    /// Playback speed factor (1 = as danced).
    pub speed: f64,
    /// Start over at the end of the dance.
    pub looping: bool,
}

impl Default for Motion {
    fn default() -> Self {
        Self {
            dance: anim::DanceSpec::default_dance(),
            speed: 1.0,
            looping: true,
        }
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
    /// Upper bound on the fabric's stretch and shear stiffness when an EXPLICIT integrator
    /// (Euler, FB Euler, RK4) runs, N/m (`None`: the fabric's own values). Woven fabric is
    /// nearly inextensible (10⁴ N/m), which an explicit integrator pays for with substeps of
    /// ~10 µs; capping at a few tens of N/m lets FB Euler run at 32 substeps per 60 Hz frame
    /// with a few per cent of stretch. XPBD (compliance 1/k) and backward Euler are stable at any
    /// stiffness, so they always get the real fabric and the cap is ignored for them. The
    /// design's fabric is unchanged (cut plan and yardage use it).
    pub stiffness_cap_n_per_m: Option<f64>,
}

/// Default contact of the project: soft enough for explicit substeps of 1/1920 s on points of
/// ~0.07 g (a penalty spring of 1e4 N/m would need ~0.1 ms steps), damped, with cotton-on-skin
/// friction and a 5 mm cloth-thickness margin (cloth-core's `pau_tube` scene uses the same).
/// The default integrator, XPBD, treats contact as a hard constraint and uses only the margin
/// and friction; the penalty constants matter when the project is switched to a force-based
/// integrator.
pub const DEFAULT_CONTACT: cloth_core::ContactSettings = cloth_core::ContactSettings {
    stiffness: 200.0,
    damping: 0.05,
    friction: 0.3,
    margin: 0.005,
};

/// Default stiffness cap, N/m (see [`Simulation::stiffness_cap_n_per_m`]).
pub const DEFAULT_STIFFNESS_CAP_N_PER_M: f64 = 30.0;

/// Default integrator of the project: XPBD, one solver step per 60 Hz frame split into
/// [`DEFAULT_XPBD_SUBSTEP_S`] substeps with one iteration each. It is stable at any stiffness
/// (so the real fabric is simulated), contact is a hard constraint (no point ends a substep
/// inside a capsule), and it was the fastest of the five on the default skirt.
pub const DEFAULT_INTEGRATOR: cloth_core::Integrator = cloth_core::Integrator::Xpbd;

/// Longest XPBD substep of the default project, s.
pub const DEFAULT_XPBD_SUBSTEP_S: f64 = 1.0 / 600.0;

impl Default for Simulation {
    fn default() -> Self {
        Self {
            solver: SimSettings {
                integrator: DEFAULT_INTEGRATOR,
                dt: Self::recommended_dt(DEFAULT_INTEGRATOR),
                contact: DEFAULT_CONTACT,
                air_damping: 1e-5,
                xpbd: cloth_core::XpbdSettings {
                    iterations: 1,
                    max_substep: DEFAULT_XPBD_SUBSTEP_S,
                },
                ..SimSettings::default()
            },
            frame_rate_hz: 60.0,
            mesh: pattern::MeshResolution::default(),
            stiffness_cap_n_per_m: Some(DEFAULT_STIFFNESS_CAP_N_PER_M),
        }
    }
}

impl Simulation {
    /// The substep this project uses for `integrator` at 60 Hz: 1/1920 s (32 per frame) for
    /// Euler, FB Euler and RK4; 1/240 s (4 per frame) for backward Euler, whose stability does
    /// not depend on the step; 1/60 s for XPBD, which splits each step into its own
    /// `max_substep` (1/600 s: 10 per frame).
    pub fn recommended_dt(integrator: cloth_core::Integrator) -> f64 {
        use cloth_core::Integrator::*;
        match integrator {
            Euler | FbEuler | Rk4 => 1.0 / 1920.0,
            ImplicitEuler => 1.0 / 240.0,
            Xpbd => 1.0 / 60.0,
        }
    }

    /// Switches to `integrator` with its [`Simulation::recommended_dt`].
    pub fn use_integrator(&mut self, integrator: cloth_core::Integrator) {
        self.solver.integrator = integrator;
        self.solver.dt = Self::recommended_dt(integrator);
    }

    /// Whether the project's integrator needs [`Simulation::stiffness_cap_n_per_m`]: only the
    /// explicit ones (Euler, FB Euler, RK4), whose stable step shrinks with the stiffness.
    pub fn caps_stiffness(&self) -> bool {
        use cloth_core::Integrator::*;
        matches!(self.solver.integrator, Euler | FbEuler | Rk4)
    }

    /// The fabric as simulated: for an explicit integrator `fabric` with stretch and shear
    /// capped at [`Simulation::stiffness_cap_n_per_m`]; for XPBD and backward Euler the fabric
    /// itself (see [`Simulation::caps_stiffness`]).
    pub fn simulated_fabric(&self, fabric: &pattern::Fabric) -> pattern::Fabric {
        match self.stiffness_cap_n_per_m.filter(|_| self.caps_stiffness()) {
            Some(cap) => {
                let mut f = fabric.softened(cap);
                f.shear_n_per_m = f.shear_n_per_m.min(cap);
                f
            }
            None => fabric.clone(),
        }
    }

    /// Substeps the solver takes per frame (at least 1): frame time over the substep, and for
    /// XPBD each of those steps split into its own `xpbd.max_substep` pieces (the default
    /// project: 1 step × 10 = 10 per 60 Hz frame).
    pub fn substeps_per_frame(&self) -> u32 {
        let steps = ((1.0 / self.frame_rate_hz) / self.solver.dt)
            .round()
            .max(1.0) as u32;
        match self.solver.integrator {
            cloth_core::Integrator::Xpbd => {
                steps.saturating_mul(self.solver.xpbd.substeps(self.solver.dt))
            }
            _ => steps,
        }
    }
}

/// One value of a project out of the range serde cannot check, named by its field path (the
/// message is what a person reads; the variant is what a caller matches on).
#[derive(Debug, thiserror::Error)]
pub enum InvalidValue {
    /// `simulation.solver.dt` is not a finite positive substep.
    #[error("simulation.solver.dt must be > 0 s")]
    SubstepDt,
    /// `simulation.frame_rate_hz` is not a finite positive rate.
    #[error("simulation.frame_rate_hz must be > 0 Hz")]
    FrameRate,
    /// `simulation.mesh.spacing_m` is outside 2 mm to 20 cm.
    #[error("simulation.mesh.spacing_m must be 0.002 to 0.2 m")]
    MeshSpacing,
    /// `simulation.stiffness_cap_n_per_m` is given but not a finite positive stiffness.
    #[error("simulation.stiffness_cap_n_per_m must be > 0 N/m")]
    StiffnessCap,
    /// A value of `simulation.solver.contact` is negative.
    #[error("simulation.solver.contact values must be >= 0")]
    Contact,
    /// `motion.speed` is negative or not finite.
    #[error("motion.speed must be >= 0")]
    MotionSpeed,
    /// The parametric avatar's measurements cannot make a body.
    #[error("avatar.measurements: {0}")]
    Measurements(body_capsules::AvatarError),
    /// The dance cannot be baked.
    #[error("motion.dance: {0}")]
    Dance(anim::AnimError),
    /// The fabric has a value out of range (the inner error names the fabric field).
    #[error("costume.pau.{0}")]
    Fabric(pattern::DesignError),
    /// The print has a value out of range (the inner error names the print field).
    #[error("costume.pau.{0}")]
    Print(pattern::DesignError),
}

impl InvalidValue {
    /// The project field (or group of fields) at fault, as a path in the document.
    pub fn field(&self) -> &'static str {
        match self {
            InvalidValue::SubstepDt => "simulation.solver.dt",
            InvalidValue::FrameRate => "simulation.frame_rate_hz",
            InvalidValue::MeshSpacing => "simulation.mesh.spacing_m",
            InvalidValue::StiffnessCap => "simulation.stiffness_cap_n_per_m",
            InvalidValue::Contact => "simulation.solver.contact",
            InvalidValue::MotionSpeed => "motion.speed",
            InvalidValue::Measurements(_) => "avatar.measurements",
            InvalidValue::Dance(_) => "motion.dance",
            InvalidValue::Fabric(_) => "costume.pau.fabric",
            InvalidValue::Print(_) => "costume.pau.print",
        }
    }
}

/// Every out-of-range value of a project, found by [`Project::validate`] (never empty).
#[derive(Debug, thiserror::Error)]
#[error("{}", join(.values))]
pub struct InvalidProject {
    /// The bad values, in the order of the document.
    pub values: Vec<InvalidValue>,
}

fn join(values: &[InvalidValue]) -> String {
    values
        .iter()
        .map(|v| v.to_string())
        .collect::<Vec<_>>()
        .join("; ")
}

impl Project {
    /// Checks ranges that serde cannot: positive finite step sizes, spacing and speeds, and the
    /// avatar, dance, fabric and print checks of their own crates. The error names every bad
    /// value.
    pub fn validate(&self) -> Result<(), InvalidProject> {
        let mut bad = Vec::new();
        let mut check = |ok: bool, what: InvalidValue| {
            if !ok {
                bad.push(what);
            }
        };
        let s = &self.simulation;
        check(
            s.solver.dt.is_finite() && s.solver.dt > 0.0,
            InvalidValue::SubstepDt,
        );
        check(
            s.frame_rate_hz.is_finite() && s.frame_rate_hz > 0.0,
            InvalidValue::FrameRate,
        );
        check(
            s.mesh.spacing_m.is_finite() && (0.002..=0.2).contains(&s.mesh.spacing_m),
            InvalidValue::MeshSpacing,
        );
        check(
            s.stiffness_cap_n_per_m
                .is_none_or(|c| c.is_finite() && c > 0.0),
            InvalidValue::StiffnessCap,
        );
        let c = &s.solver.contact;
        check(
            c.stiffness >= 0.0 && c.damping >= 0.0 && c.friction >= 0.0 && c.margin >= 0.0,
            InvalidValue::Contact,
        );
        check(
            self.motion.speed.is_finite() && self.motion.speed >= 0.0,
            InvalidValue::MotionSpeed,
        );
        if let AvatarChoice::Parametric { measurements, .. } = &self.avatar
            && let Err(e) = measurements.validate()
        {
            bad.push(InvalidValue::Measurements(e));
        }
        if let Err(e) = self.motion.dance.validate() {
            bad.push(InvalidValue::Dance(e));
        }
        if let Err(e) = self.costume.pau.fabric.validate() {
            bad.push(InvalidValue::Fabric(e));
        }
        if let Err(e) = self.costume.pau.print.validate() {
            bad.push(InvalidValue::Print(e));
        }
        if bad.is_empty() {
            Ok(())
        } else {
            Err(InvalidProject { values: bad })
        }
    }
}
