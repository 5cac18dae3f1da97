//! The project document: everything a costume maker designs, as one serde value.
//!
//! The parts come from the crates that own their meaning (avatar measurements from
//! `body-capsules`, the pa'u design, fabric and print from `pattern`, the dance from `anim`, the
//! solver settings from `cloth-core`); this module only gathers them with a format version and
//! the few settings that belong to the pipeline itself (frame rate, mesh resolution).

use cloth_core::{FieldRange, SimSettings};
use serde::{Deserialize, Serialize};
use std::path::PathBuf;

/// The format version this build writes. Older versions are migrated on load; newer ones are
/// refused.
pub const FORMAT_VERSION: u32 = 3;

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
    /// What moves the avatar: the procedural steps of `dance` (the default, and what files
    /// without this field mean), a clip of the avatar's own file, or a clip retargeted from
    /// another file.
    #[serde(default, skip_serializing_if = "MotionSource::is_steps")]
    pub source: MotionSource,
}

/// Where the avatar's motion comes from. Not written when it is [`MotionSource::Steps`], so a
/// project dancing the steps saves as before.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub enum MotionSource {
    /// The procedural hula steps of [`Motion::dance`].
    #[default]
    Steps,
    /// An animation clip of the avatar's own glTF/GLB file, by name (`#index` for an unnamed
    /// one, empty for the first); the parametric avatar has none.
    AvatarClip {
        /// The clip's name.
        clip: String,
    },
    /// A clip of another humanoid's file (glTF/GLB, or BVH motion capture) retargeted onto the
    /// avatar through the humanoid roles.
    Retargeted {
        /// The .gltf/.glb/.bvh file, relative to the project folder (or absolute).
        path: PathBuf,
        /// The clip's name (empty: the first; a BVH file has one).
        clip: String,
        /// A BVH file's length unit (`Auto`: detected from the figure's height); unused for
        /// glTF, which is in metres.
        #[serde(default)]
        units: anim::BvhUnits,
    },
}

impl MotionSource {
    /// True for [`MotionSource::Steps`].
    pub fn is_steps(&self) -> bool {
        *self == MotionSource::Steps
    }
}

impl Default for Motion {
    fn default() -> Self {
        Self {
            dance: anim::DanceSpec::default_dance(),
            speed: 1.0,
            looping: true,
            source: MotionSource::Steps,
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
/// [`DEFAULT_XPBD_SUBSTEP_S`] substeps with one iteration each, with tethers and the strain
/// limit [`DEFAULT_XPBD_STRAIN_LIMIT`] (its stretched runs down each column solved exactly,
/// `strain_limit_chains`, and limited again after the capsule contact, `strain_limit_contact`).
/// It is stable at any stiffness
/// (so the real fabric is simulated), contact is a hard constraint (no point ends a substep
/// inside a capsule), and it was the fastest of the five on the default skirt.
pub const DEFAULT_INTEGRATOR: cloth_core::Integrator = cloth_core::Integrator::Xpbd;

/// Longest XPBD substep of the default project, s: 1/360 s, 6 substeps a 60 Hz frame (10 of
/// 1/600 s before session 11, 7 of 1/420 s before session 13). The last capsule projection of
/// a substep re-stretched the springs pressed on a knee or hip by up to a point and a half of
/// strain; with the strain limit's touch-up after it (cloth-core's `touch_up`) 6 substeps keep
/// the default skirt's strain goal over 10 s (with [`DEFAULT_XPBD_CONTACT_PASSES`]: mean
/// 0.0999 %, p99 0.420 %, max 1.343 %; without the touch-up 0.100 %, 0.447 %, 1.918 %)
/// (docs/integrators.md, "Six substeps a frame: the strain limit's touch-up after the last
/// capsule projection").
pub const DEFAULT_XPBD_SUBSTEP_S: f64 = 1.0 / 360.0;

/// Strain limit of the default project's structural springs (XPBD), 0.1 %: ten times the
/// strain of the lightest preset under its own weight (chiffon, ρ g L / E ≈ 0.01 % over a
/// 0.75 m skirt), so it never holds woven fabric shorter than it hangs. (The capsule contact,
/// projected after it in each substep, can still stretch a spring past it: the default limits
/// again after the contact, see the report's `strain`.) With the tethers (each free point within its rest distance
/// along the fabric of the nearest stitched point) it was the best of the candidates measured
/// at the same cost as plain one-iteration XPBD (docs/integrators.md, "Stiff fabric in real
/// time").
pub const DEFAULT_XPBD_STRAIN_LIMIT: f64 = 0.001;

/// Pairs of strain-limit passes in the default's round after the capsule contact: the later
/// ones (only for springs far over the limit) take out what the contact leaves far over it
/// where the fabric lies on the hips' and knees' capsules (at 10 substeps a frame the default
/// skirt's max strain over 10 s 2.66 % with one pair, 1.42 % with four; docs/integrators.md,
/// "The strain limit after contact"). At 7 substeps, since the later pairs
/// leave the points between two stitched rows to the first (session 12): 1.49 % with four,
/// 1.04 % with six, 1.96 % with eight, 1.40 % with sixteen (the max is one spring's worst
/// frame, moved by any change of rounding); four and sixteen part `dance_heading`'s turned
/// skirt from the front one by 22 and 17 mm across (bound 10 mm), six by 1.8 mm
/// (docs/integrators.md, "The strain limit's round after contact without the waistband's
/// ping-pong"). At 6 substeps with the touch-up after the last capsule projection (session
/// 13): four pairs, max 1.343 % (six: 1.585 %), `dance_heading`'s spread 7.6 mm forward and
/// across.
pub const DEFAULT_XPBD_CONTACT_PASSES: u32 = 4;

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
                    tethers: true,
                    strain_limit: Some(DEFAULT_XPBD_STRAIN_LIMIT),
                    strain_limit_chains: true,
                    strain_limit_contact: true,
                    strain_limit_contact_passes: Some(DEFAULT_XPBD_CONTACT_PASSES),
                    ..cloth_core::XpbdSettings::default()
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
    /// `max_substep` (the default's 1/420 s: 7 per frame).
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

    /// How many times softer in stretch than `fabric` the simulated fabric is: the fabric's
    /// stretch stiffness over the simulated one ([`Simulation::simulated_fabric`]); 1 when the
    /// real fabric is simulated (XPBD, backward Euler, or no cap), e.g. 400 for the default
    /// poly-cotton (12,000 N/m) under an explicit integrator's 30 N/m cap.
    pub fn stretch_softening(&self, fabric: &pattern::Fabric) -> f64 {
        let simulated = self.simulated_fabric(fabric).stretch_n_per_m;
        if simulated > 0.0 && fabric.stretch_n_per_m > simulated {
            fabric.stretch_n_per_m / simulated
        } else {
            1.0
        }
    }

    /// Substeps the solver takes per frame (at least 1): frame time over the substep, and for
    /// XPBD each of those steps split into its own `xpbd.max_substep` pieces (the default
    /// project: 1 step × 7 = 7 per 60 Hz frame).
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

/// Most solver substeps one pipeline frame may take (XPBD's own substeps counted): the bound
/// on the work of a frame. The default project takes 7; an explicit integrator at its
/// recommended step 32.
pub const MAX_SUBSTEPS_PER_FRAME: f64 = 10_000.0;

/// One value of a project out of the range serde cannot check, named by its field path (the
/// message is what a person reads; the variant is what a caller matches on).
#[derive(Debug, thiserror::Error)]
pub enum InvalidValue {
    /// A number of the document outside its range in [`Project::RANGES`].
    #[error("{} = {}: must be {range}", range.field, FieldRange::show(*value))]
    OutOfRange {
        /// The value found.
        value: f64,
        /// Its range (with the field path).
        range: FieldRange,
    },
    /// A solver setting outside its range in [`cloth_core::SimSettings::RANGES`].
    #[error(
        "simulation.solver.{} = {}: must be {}",
        .0.field,
        FieldRange::show(.0.value),
        .0.range
    )]
    Solver(cloth_core::InvalidSettings),
    /// The frame rate and the substep ask for more than [`MAX_SUBSTEPS_PER_FRAME`] substeps
    /// in one frame.
    #[error(
        "simulation: {substeps:.0} solver substeps per frame (frame_rate_hz, solver.dt and \
         solver.xpbd.max_substep) exceed the limit of {MAX_SUBSTEPS_PER_FRAME}: use a longer \
         substep or a higher frame rate"
    )]
    WorkPerFrame {
        /// Substeps one frame would take.
        substeps: f64,
    },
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
    /// The layers: their count, or a layer's own fabric or print (the inner error names the
    /// field: `layers`, `layer_styles[k].fabric...`).
    #[error("costume.pau.{0}")]
    Layers(pattern::DesignError),
}

impl InvalidValue {
    /// The project field (or group of fields) at fault, as a path in the document.
    pub fn field(&self) -> String {
        match self {
            InvalidValue::OutOfRange { range, .. } => range.field.to_string(),
            InvalidValue::Solver(e) => format!("simulation.solver.{}", e.field),
            InvalidValue::WorkPerFrame { .. } => "simulation.solver.dt".to_string(),
            InvalidValue::Measurements(_) => "avatar.measurements".to_string(),
            InvalidValue::Dance(_) => "motion.dance".to_string(),
            InvalidValue::Fabric(_) => "costume.pau.fabric".to_string(),
            InvalidValue::Print(_) => "costume.pau.print".to_string(),
            InvalidValue::Layers(e) => format!("costume.pau.{}", e.field),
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

impl Simulation {
    /// Solver substeps one frame takes: `max(1, round(frame / dt))` solver steps, each split
    /// into XPBD's own substeps for XPBD (computed in f64, so an absurd ratio is not clipped).
    pub fn solver_substeps_per_frame(&self) -> f64 {
        let steps = ((1.0 / self.frame_rate_hz) / self.solver.dt)
            .round()
            .max(1.0);
        let xpbd = &self.solver.xpbd;
        if self.solver.integrator == cloth_core::Integrator::Xpbd
            && self.solver.dt > xpbd.max_substep
        {
            steps * (self.solver.dt / xpbd.max_substep).ceil()
        } else {
            steps
        }
    }
}

impl Project {
    /// The physical range of every number of the document outside the solver settings (those
    /// are [`cloth_core::SimSettings::RANGES`]); docs/project-format.md lists both.
    pub const RANGES: [FieldRange; 5] = [
        FieldRange {
            field: "simulation.frame_rate_hz",
            min: 1.0,
            max: 1000.0,
            unit: "Hz",
        },
        FieldRange {
            field: "simulation.mesh.spacing_m",
            min: 0.002,
            max: 0.2,
            unit: "m",
        },
        FieldRange {
            field: "simulation.mesh.render_subdivisions",
            min: 1.0,
            max: 8.0,
            unit: "",
        },
        FieldRange {
            field: "simulation.stiffness_cap_n_per_m",
            min: 0.001,
            max: 1e6,
            unit: "N/m",
        },
        FieldRange {
            field: "motion.speed",
            min: 0.0,
            max: 10.0,
            unit: "",
        },
    ];

    /// Checks ranges that serde cannot: every number against its range ([`Project::RANGES`],
    /// [`cloth_core::SimSettings::RANGES`]), the work of a frame
    /// ([`MAX_SUBSTEPS_PER_FRAME`]), and the avatar, dance, fabric and print checks of their
    /// own crates. The error names every bad value.
    pub fn validate(&self) -> Result<(), InvalidProject> {
        let s = &self.simulation;
        let values = [
            Some(s.frame_rate_hz),
            Some(s.mesh.spacing_m),
            Some(s.mesh.render_subdivisions as f64),
            s.stiffness_cap_n_per_m,
            Some(self.motion.speed),
        ];
        let mut bad: Vec<InvalidValue> = Self::RANGES
            .iter()
            .zip(values)
            .filter_map(|(range, v)| {
                let v = v?;
                (!range.contains(v)).then_some(InvalidValue::OutOfRange {
                    value: v,
                    range: *range,
                })
            })
            .collect();
        let solver_bad = s.solver.out_of_range();
        let solver_ok = solver_bad.is_empty();
        bad.extend(solver_bad.into_iter().map(InvalidValue::Solver));
        if solver_ok && Self::RANGES[0].contains(s.frame_rate_hz) {
            let substeps = s.solver_substeps_per_frame();
            if substeps > MAX_SUBSTEPS_PER_FRAME {
                bad.push(InvalidValue::WorkPerFrame { substeps });
            }
        }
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
        if let Err(e) = self.costume.pau.validate_layer_styles() {
            bad.push(InvalidValue::Layers(e));
        }
        if bad.is_empty() {
            Ok(())
        } else {
            Err(InvalidProject { values: bad })
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fields(p: &Project) -> Vec<String> {
        p.validate()
            .map(|()| Vec::new())
            .unwrap_or_else(|e| e.values.iter().map(|v| v.field()).collect())
    }

    #[test]
    fn an_explicit_integrator_says_how_much_softer_it_simulates_the_fabric() {
        let mut p = Project::default();
        let fabric = p.costume.pau.fabric.clone();
        assert_eq!(p.simulation.stretch_softening(&fabric), 1.0);
        p.simulation.use_integrator(cloth_core::Integrator::FbEuler);
        let softer = p.simulation.stretch_softening(&fabric);
        assert_eq!(
            softer,
            fabric.stretch_n_per_m / DEFAULT_STIFFNESS_CAP_N_PER_M
        );
        assert!((softer - 400.0).abs() < 1e-9, "{softer}");
        p.simulation.stiffness_cap_n_per_m = None;
        assert_eq!(p.simulation.stretch_softening(&fabric), 1.0);
    }

    #[test]
    fn the_default_project_is_in_range() {
        assert!(Project::default().validate().is_ok());
        for i in cloth_core::Integrator::ALL {
            let mut p = Project::default();
            p.simulation.use_integrator(i);
            assert!(p.validate().is_ok(), "{i}");
        }
    }

    #[test]
    fn absurd_values_are_named_with_their_range() {
        for rate in [1e300, 1e9, 1e-6, f64::NAN] {
            let mut p = Project::default();
            p.simulation.frame_rate_hz = rate;
            assert_eq!(fields(&p), ["simulation.frame_rate_hz"], "{rate}");
            let e = p.validate().unwrap_err().to_string();
            assert!(e.contains("must be 1 to 1000 Hz"), "{e}");
        }
        for dt in [1e300, 1e-300] {
            let mut p = Project::default();
            p.simulation.solver.dt = dt;
            assert_eq!(fields(&p), ["simulation.solver.dt"], "{dt}");
            let e = p.validate().unwrap_err().to_string();
            assert!(
                e.contains("simulation.solver.dt") && e.contains("0.1 s"),
                "{e}"
            );
        }
        let mut p = Project::default();
        p.simulation.solver.xpbd.iterations = u32::MAX;
        p.simulation.solver.gravity.y = f64::NAN;
        assert_eq!(
            fields(&p),
            [
                "simulation.solver.gravity.y",
                "simulation.solver.xpbd.iterations"
            ]
        );
        let mut p = Project::default();
        p.simulation.mesh.render_subdivisions = u32::MAX;
        p.motion.speed = -1.0;
        assert_eq!(
            fields(&p),
            ["simulation.mesh.render_subdivisions", "motion.speed"]
        );
    }

    #[test]
    fn a_frame_s_work_is_bounded() {
        let mut p = Project::default();
        p.simulation.use_integrator(cloth_core::Integrator::FbEuler);
        p.simulation.frame_rate_hz = 1.0;
        p.simulation.solver.dt = 1e-5;
        assert_eq!(p.simulation.solver_substeps_per_frame(), 100_000.0);
        let e = p.validate().unwrap_err();
        assert!(
            matches!(e.values[..], [InvalidValue::WorkPerFrame { .. }]),
            "{e}"
        );
        assert!(e.to_string().contains("limit of 10000"), "{e}");
        let mut p = Project::default();
        p.simulation.solver.xpbd.max_substep = 1e-6;
        assert_eq!(p.simulation.solver_substeps_per_frame(), 16_667.0);
        assert!(p.validate().is_err());
    }
}
