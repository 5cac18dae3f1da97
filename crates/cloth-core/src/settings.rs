//! Simulation settings: which integrator, the step size, and the force and contact constants.

use glam::DVec3;
use serde::{Deserialize, Serialize};
use std::fmt;
use std::str::FromStr;

/// Time integrator, selectable at run time.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Integrator {
    /// Explicit (forward) Euler, eq. 8: position and velocity both from the old state.
    Euler,
    /// Forward-backward (semi-implicit, symplectic) Euler, eq. 9.
    FbEuler,
    /// Classical fourth-order Runge-Kutta, eq. 10, every force re-evaluated at every stage.
    Rk4,
    /// Backward Euler linearised once per step, solved by conjugate gradient (Baraff & Witkin).
    ImplicitEuler,
    /// Extended position-based dynamics with small substeps (Macklin et al.).
    Xpbd,
}

impl Integrator {
    /// Every integrator, in the order the tools list them.
    pub const ALL: [Integrator; 5] = [
        Self::Euler,
        Self::FbEuler,
        Self::Rk4,
        Self::ImplicitEuler,
        Self::Xpbd,
    ];

    /// The command-line and file name: `euler`, `fb-euler`, `rk4`, `implicit-euler`, `xpbd`.
    pub fn name(self) -> &'static str {
        match self {
            Self::Euler => "euler",
            Self::FbEuler => "fb-euler",
            Self::Rk4 => "rk4",
            Self::ImplicitEuler => "implicit-euler",
            Self::Xpbd => "xpbd",
        }
    }
}

impl fmt::Display for Integrator {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// An integrator name that is not one of [`Integrator::ALL`].
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct UnknownIntegrator(pub String);

impl fmt::Display for UnknownIntegrator {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let names: Vec<&str> = Integrator::ALL.iter().map(|i| i.name()).collect();
        write!(
            f,
            "unknown integrator '{}' (expected one of: {})",
            self.0,
            names.join(", ")
        )
    }
}

impl std::error::Error for UnknownIntegrator {}

impl FromStr for Integrator {
    type Err = UnknownIntegrator;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Integrator::ALL
            .into_iter()
            .find(|i| i.name() == s)
            .ok_or_else(|| UnknownIntegrator(s.to_string()))
    }
}

/// Penalty contact with the capsules (eq. 14) and friction.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ContactSettings {
    /// Penalty spring constant k, N/m: force `k d` along the normal for depth `d`.
    pub stiffness: f64,
    /// Penalty damping b, N s/m: force `b ḋ` from the relative normal velocity.
    pub damping: f64,
    /// Coulomb friction coefficient μ (dimensionless, 0 = frictionless).
    pub friction: f64,
    /// Extra thickness added to every capsule radius, m (cloth thickness).
    pub margin: f64,
}

impl Default for ContactSettings {
    fn default() -> Self {
        Self {
            stiffness: 1.0e4,
            damping: 10.0,
            friction: 0.0,
            margin: 0.0,
        }
    }
}

/// Cloth-cloth contact: every pair of the solver's contact triangles (within one sheet, between
/// sheets of one cloth) is kept `thickness` apart, with friction (see the crate's
/// `cloth_contact` module). It acts only on a solver given triangles
/// ([`crate::Solver::set_contact_mesh`]); with `enabled` false nothing of it is computed.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct SelfContactSettings {
    /// Whether cloth-cloth contact is on.
    pub enabled: bool,
    /// Distance kept between a point and a triangle, or between two edges, of the cloth, m:
    /// the fabric's thickness plus a margin (the default, 3 mm, is a 0.2 mm cotton and a
    /// margin against the finite substep).
    pub thickness: f64,
    /// Coulomb friction coefficient μ between cloth and cloth (dimensionless).
    pub friction: f64,
}

/// Off by default: on the default project (5,402 points in deep folds) it still costs far more
/// than the cloth step (docs/integrators.md, "Cloth-cloth contact"), which would take the
/// window far below real time; it is turned on in the window's Simulation panel, in a project
/// file (`simulation.solver.self_contact.enabled`), with `hula-cad simulate --self-contact on`,
/// or in `hula-cad bench run` (docs/self-contact.md).
impl Default for SelfContactSettings {
    fn default() -> Self {
        Self {
            enabled: false,
            thickness: 0.003,
            friction: 0.3,
        }
    }
}

/// The paper's wind (eq. 4-5).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct WindSettings {
    /// Amplitude α, N per point. Zero turns the wind term off entirely.
    pub amplitude: f64,
}

/// Settings of the backward-Euler solver.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ImplicitSettings {
    /// Most conjugate-gradient iterations per step.
    pub cg_max_iterations: u32,
    /// Relative residual at which conjugate gradient stops.
    pub cg_tolerance: f64,
}

impl Default for ImplicitSettings {
    fn default() -> Self {
        Self {
            cg_max_iterations: 100,
            cg_tolerance: 1e-6,
        }
    }
}

/// Settings of the XPBD solver (small steps: many substeps, few iterations each).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct XpbdSettings {
    /// Constraint iterations per substep (small-steps XPBD uses one).
    pub iterations: u32,
    /// Longest XPBD substep, s: a solver step of `SimSettings::dt` is split into
    /// `ceil(dt / max_substep)` equal substeps (Macklin et al. 2019 split each frame the same
    /// way). With `dt <= max_substep` every step is one substep. The default, 1/600 s (10
    /// substeps per 60 Hz frame), keeps a 1 m sheet within a few per cent of its exact stretch.
    #[serde(default = "default_max_substep")]
    pub max_substep: f64,
    /// Long-range attachments (Kim, Chentanez & Müller 2012): each free point is kept within
    /// its rest distance along the fabric of its nearest held (pinned or attached) point, one
    /// unilateral constraint per point and iteration. Takes out the stretch one iteration
    /// leaves down a hanging column. Off in files that do not name it.
    #[serde(default)]
    pub tethers: bool,
    /// Strain limit of the structural springs (Provot 1995), as a strain (0.005 = 0.5 %): after
    /// the springs, every structural spring longer than `(1 + limit)` × its rest length is
    /// shortened to that, once per iteration. `None` (the default of files that do not name
    /// it): no limit.
    #[serde(default)]
    pub strain_limit: Option<f64>,
    /// Most pairs of strain-limit passes (down the cloth's order and back) per iteration, 1 to
    /// 16; the limit stops when no spring is left that a pass could shorten. One pair (the
    /// default of files that do not name it) leaves a hanging column over the limit, since
    /// shortening one spring stretches its neighbours; the later pairs take out what is left
    /// over three times the limit (only the springs whose ends moved are looked at again).
    /// Ignored without a strain limit.
    #[serde(default = "default_strain_limit_passes")]
    pub strain_limit_passes: u32,
    /// Before the strain limit's passes, project every stretched run of each column of
    /// structural springs (a chain hanging from the held points) onto the limit at once, by an
    /// exact solve along the chain (fast projection restricted to chains): a hanging column
    /// comes to the limit in one pass instead of one spring per pass. Off in files that do not
    /// name it. Ignored without a strain limit.
    #[serde(default)]
    pub strain_limit_chains: bool,
    /// After the capsule contact of each iteration, the strain limit once more and the capsule
    /// contact once more: a point pushed out of a capsule stretches its springs (most under the
    /// waistband, where a row holds the fabric over the hips), and the second round takes that
    /// out while still leaving no point inside a capsule. Off in files that do not name it.
    /// Ignored without a strain limit.
    #[serde(default)]
    pub strain_limit_contact: bool,
    /// Most pairs of strain-limit passes in the round after the capsule contact
    /// ([`XpbdSettings::strain_limit_contact`]), 1 to 16, as `strain_limit_passes` counts them;
    /// `None` (the default of files that do not name it): `strain_limit_passes`. Where a row
    /// holds the fabric against a capsule the contact leaves a few springs far over the limit,
    /// and the later pairs of this round take them out (docs/integrators.md).
    #[serde(default)]
    pub strain_limit_contact_passes: Option<u32>,
    /// Over-relaxation factor ω of the spring sweep with more than one iteration (successive
    /// over-relaxation of the multipliers, `Δλ ← ω Δλ`; 1 = plain Gauss-Seidel). Ignored with
    /// one iteration.
    #[serde(default = "default_over_relaxation")]
    pub over_relaxation: f64,
}

fn default_max_substep() -> f64 {
    1.0 / 600.0
}

fn default_strain_limit_passes() -> u32 {
    1
}

fn default_over_relaxation() -> f64 {
    1.0
}

impl XpbdSettings {
    /// Number of XPBD substeps in one solver step of `dt` seconds (at least 1).
    pub fn substeps(&self, dt: f64) -> u32 {
        if self.max_substep > 0.0 && dt > self.max_substep {
            // a tiny relative slack so that dt = n * max_substep gives exactly n
            ((dt / self.max_substep) * (1.0 - 1e-12)).ceil().max(1.0) as u32
        } else {
            1
        }
    }
}

impl Default for XpbdSettings {
    fn default() -> Self {
        Self {
            iterations: 1,
            max_substep: default_max_substep(),
            tethers: false,
            strain_limit: None,
            strain_limit_passes: default_strain_limit_passes(),
            strain_limit_chains: false,
            strain_limit_contact: false,
            strain_limit_contact_passes: None,
            over_relaxation: default_over_relaxation(),
        }
    }
}

/// Everything the solver needs besides the cloth and the capsules.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct SimSettings {
    /// Time integrator.
    pub integrator: Integrator,
    /// Substep Δt, s.
    pub dt: f64,
    /// Gravity acceleration, m/s² (eq. 2).
    pub gravity: DVec3,
    /// Air resistance ρ, N s/m: force `-ρ v` on every point (eq. 3). Zero is not computed.
    pub air_damping: f64,
    /// Wind (eq. 4-5).
    pub wind: WindSettings,
    /// Capsule contact.
    pub contact: ContactSettings,
    /// Backward-Euler solver settings.
    pub implicit: ImplicitSettings,
    /// XPBD solver settings.
    pub xpbd: XpbdSettings,
    /// Cloth-cloth contact (a file without it has it on, with the default constants).
    #[serde(default)]
    pub self_contact: SelfContactSettings,
}

impl Default for SimSettings {
    fn default() -> Self {
        Self {
            integrator: Integrator::FbEuler,
            dt: 1.0 / 1920.0,
            gravity: DVec3::new(0.0, -9.81, 0.0),
            air_damping: 0.0,
            wind: WindSettings { amplitude: 0.0 },
            contact: ContactSettings::default(),
            implicit: ImplicitSettings::default(),
            xpbd: XpbdSettings::default(),
            self_contact: SelfContactSettings::default(),
        }
    }
}

/// The range a number of the settings (or of a document holding them) must lie in, with its
/// unit: the physical range the tools accept from files and people. Ranges are closed
/// (`min..=max`); a non-finite value is never in range.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FieldRange {
    /// Field path (`dt`, `contact.stiffness`, ...).
    pub field: &'static str,
    /// Smallest value allowed.
    pub min: f64,
    /// Largest value allowed.
    pub max: f64,
    /// Unit of the value (`s`, `N/m`, or empty for a pure number).
    pub unit: &'static str,
}

impl FieldRange {
    /// Whether `v` is finite and within `min..=max`.
    pub fn contains(&self, v: f64) -> bool {
        v.is_finite() && (self.min..=self.max).contains(&v)
    }

    /// `Err` naming the field, the value and this range when `v` is outside it.
    pub fn check(&self, v: f64) -> Result<(), InvalidSettings> {
        if self.contains(v) {
            Ok(())
        } else {
            Err(InvalidSettings {
                field: self.field,
                value: v,
                range: *self,
            })
        }
    }
}

impl FieldRange {
    /// `v` as people read it in a message: plain between 0.001 and a million (`0.05`, `60`),
    /// in exponent form beyond (`1e-6`, `1e300`), so that no value prints 300 digits.
    pub fn show(v: f64) -> String {
        let a = v.abs();
        if v == 0.0 || !v.is_finite() || (1e-3..1e6).contains(&a) {
            format!("{v}")
        } else {
            format!("{v:e}")
        }
    }
}

impl fmt::Display for FieldRange {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let sep = if self.unit.is_empty() { "" } else { " " };
        let unit = self.unit;
        let (min, max) = (Self::show(self.min), Self::show(self.max));
        match (self.min, self.max) {
            (f64::MIN, f64::MAX) => f.write_str("finite"),
            (f64::MIN_POSITIVE, f64::MAX) => write!(f, "finite and > 0{sep}{unit}"),
            (_, f64::MAX) => write!(f, "finite and >= {min}{sep}{unit}"),
            _ => write!(f, "{min} to {max}{sep}{unit}"),
        }
    }
}

/// A setting out of its range, found by [`SimSettings::validate`] or
/// [`SimSettings::check_ranges`].
#[derive(Clone, Debug, PartialEq)]
pub struct InvalidSettings {
    /// The setting, as a field path (`dt`, `contact.stiffness`, ...).
    pub field: &'static str,
    /// Its value.
    pub value: f64,
    /// The range it must lie in.
    pub range: FieldRange,
}

impl fmt::Display for InvalidSettings {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "invalid simulation setting {} = {}: must be {}",
            self.field,
            FieldRange::show(self.value),
            self.range
        )
    }
}

impl std::error::Error for InvalidSettings {}

/// A range for one of the solver's own finiteness checks ([`SimSettings::validate`]).
const fn any(field: &'static str, min: f64, unit: &'static str) -> FieldRange {
    FieldRange {
        field,
        min,
        max: f64::MAX,
        unit,
    }
}

impl SimSettings {
    /// The physical range of every number of the settings, in the order of the struct (the
    /// table of docs/project-format.md). Wider values are absurd for cloth on a dancer and some
    /// make a frame's work unbounded (a Δt of 1e-300 s, 4294967295 XPBD iterations), so files
    /// and people are held to these by [`SimSettings::check_ranges`].
    pub const RANGES: [FieldRange; 20] = [
        FieldRange {
            field: "dt",
            min: 1e-6,
            max: 0.1,
            unit: "s",
        },
        FieldRange {
            field: "gravity.x",
            min: -100.0,
            max: 100.0,
            unit: "m/s²",
        },
        FieldRange {
            field: "gravity.y",
            min: -100.0,
            max: 100.0,
            unit: "m/s²",
        },
        FieldRange {
            field: "gravity.z",
            min: -100.0,
            max: 100.0,
            unit: "m/s²",
        },
        FieldRange {
            field: "air_damping",
            min: 0.0,
            max: 1.0,
            unit: "N s/m",
        },
        FieldRange {
            field: "wind.amplitude",
            min: -1.0,
            max: 1.0,
            unit: "N per point",
        },
        FieldRange {
            field: "contact.stiffness",
            min: 0.0,
            max: 1e6,
            unit: "N/m",
        },
        FieldRange {
            field: "contact.damping",
            min: 0.0,
            max: 1e3,
            unit: "N s/m",
        },
        FieldRange {
            field: "contact.friction",
            min: 0.0,
            max: 5.0,
            unit: "",
        },
        FieldRange {
            field: "contact.margin",
            min: 0.0,
            max: 0.05,
            unit: "m",
        },
        FieldRange {
            field: "implicit.cg_max_iterations",
            min: 1.0,
            max: 10_000.0,
            unit: "",
        },
        FieldRange {
            field: "implicit.cg_tolerance",
            min: 1e-12,
            max: 1.0,
            unit: "",
        },
        FieldRange {
            field: "xpbd.iterations",
            min: 1.0,
            max: 100.0,
            unit: "",
        },
        FieldRange {
            field: "xpbd.max_substep",
            min: 1e-6,
            max: 0.1,
            unit: "s",
        },
        FieldRange {
            field: "xpbd.strain_limit",
            min: 0.0,
            max: 1.0,
            unit: "",
        },
        FieldRange {
            field: "xpbd.strain_limit_passes",
            min: 1.0,
            max: 16.0,
            unit: "",
        },
        FieldRange {
            field: "xpbd.strain_limit_contact_passes",
            min: 1.0,
            max: 16.0,
            unit: "",
        },
        FieldRange {
            field: "xpbd.over_relaxation",
            min: 1.0,
            max: 1.95,
            unit: "",
        },
        FieldRange {
            field: "self_contact.thickness",
            min: 1e-5,
            max: 0.05,
            unit: "m",
        },
        FieldRange {
            field: "self_contact.friction",
            min: 0.0,
            max: 5.0,
            unit: "",
        },
    ];

    /// The values of the settings in the order of [`SimSettings::RANGES`].
    fn range_values(&self) -> [f64; 20] {
        [
            self.dt,
            self.gravity.x,
            self.gravity.y,
            self.gravity.z,
            self.air_damping,
            self.wind.amplitude,
            self.contact.stiffness,
            self.contact.damping,
            self.contact.friction,
            self.contact.margin,
            self.implicit.cg_max_iterations as f64,
            self.implicit.cg_tolerance,
            self.xpbd.iterations as f64,
            self.xpbd.max_substep,
            // no limit is in range
            self.xpbd.strain_limit.unwrap_or(0.0),
            self.xpbd.strain_limit_passes as f64,
            // none is the other passes' count
            self.xpbd
                .strain_limit_contact_passes
                .unwrap_or(self.xpbd.strain_limit_passes) as f64,
            self.xpbd.over_relaxation,
            self.self_contact.thickness,
            self.self_contact.friction,
        ]
    }

    /// Checks every number against its physical range ([`SimSettings::RANGES`]); the first
    /// one outside is named with its value and range. For settings from files and people; the
    /// solver itself only needs [`SimSettings::validate`].
    pub fn check_ranges(&self) -> Result<(), InvalidSettings> {
        Self::RANGES
            .iter()
            .zip(self.range_values())
            .try_for_each(|(r, v)| r.check(v))
    }

    /// Every setting outside its range ([`SimSettings::check_ranges`], all of them).
    pub fn out_of_range(&self) -> Vec<InvalidSettings> {
        Self::RANGES
            .iter()
            .zip(self.range_values())
            .filter_map(|(r, v)| r.check(v).err())
            .collect()
    }

    /// Checks what the solver needs to step at all: `dt` finite and > 0; gravity finite; air
    /// damping, wind amplitude, contact stiffness, damping, friction and margin finite and >= 0
    /// (wind may be negative: it only flips the direction); CG tolerance and the XPBD substep
    /// finite and > 0. Ranges of physical sense are [`SimSettings::check_ranges`]'s.
    pub fn validate(&self) -> Result<(), InvalidSettings> {
        let check = |field, value: f64, min: f64, open: bool, unit| {
            let ok = value.is_finite() && if open { value > min } else { value >= min };
            if ok {
                Ok(())
            } else {
                // an open bound at 0 is shown as "> 0"
                let min = if open { f64::MIN_POSITIVE } else { min };
                Err(InvalidSettings {
                    field,
                    value,
                    range: any(field, min, unit),
                })
            }
        };
        check("dt", self.dt, 0.0, true, "s")?;
        for (field, v) in [
            ("gravity.x", self.gravity.x),
            ("gravity.y", self.gravity.y),
            ("gravity.z", self.gravity.z),
            ("wind.amplitude", self.wind.amplitude),
        ] {
            check(field, v, f64::MIN, false, "")?;
        }
        for (field, v) in [
            ("air_damping", self.air_damping),
            ("contact.stiffness", self.contact.stiffness),
            ("contact.damping", self.contact.damping),
            ("contact.friction", self.contact.friction),
            ("contact.margin", self.contact.margin),
            ("self_contact.friction", self.self_contact.friction),
        ] {
            check(field, v, 0.0, false, "")?;
        }
        check(
            "implicit.cg_tolerance",
            self.implicit.cg_tolerance,
            0.0,
            true,
            "",
        )?;
        check("xpbd.max_substep", self.xpbd.max_substep, 0.0, true, "s")?;
        if let Some(limit) = self.xpbd.strain_limit {
            check("xpbd.strain_limit", limit, 0.0, false, "")?;
        }
        check(
            "xpbd.over_relaxation",
            self.xpbd.over_relaxation,
            0.0,
            true,
            "",
        )?;
        check(
            "self_contact.thickness",
            self.self_contact.thickness,
            0.0,
            true,
            "m",
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn integrator_names_round_trip() {
        for i in Integrator::ALL {
            assert_eq!(i.name().parse::<Integrator>().unwrap(), i);
        }
        let e = "verlet".parse::<Integrator>().unwrap_err();
        assert!(e.to_string().contains("verlet") && e.to_string().contains("fb-euler"));
    }

    #[test]
    fn validate_rejects_out_of_range_numbers() {
        assert_eq!(SimSettings::default().validate(), Ok(()));
        let e = SimSettings {
            dt: 0.0,
            ..SimSettings::default()
        }
        .validate()
        .unwrap_err();
        assert_eq!(e.field, "dt");
        assert_eq!(
            e.to_string(),
            "invalid simulation setting dt = 0: must be finite and > 0 s"
        );
        let mut s = SimSettings::default();
        s.contact.friction = -0.1;
        assert_eq!(s.validate().unwrap_err().field, "contact.friction");
        let s = SimSettings {
            air_damping: f64::NAN,
            ..SimSettings::default()
        };
        let e = s.validate().unwrap_err();
        assert_eq!(e.field, "air_damping");
        assert!(e.to_string().ends_with("must be finite and >= 0"), "{e}");
    }

    #[test]
    fn every_range_names_its_field_and_the_defaults_are_inside() {
        assert_eq!(SimSettings::default().check_ranges(), Ok(()));
        let fields: Vec<&str> = SimSettings::RANGES.iter().map(|r| r.field).collect();
        for absurd in [
            SimSettings {
                dt: 1e300,
                ..SimSettings::default()
            },
            SimSettings {
                dt: 1e-300,
                ..SimSettings::default()
            },
        ] {
            let e = absurd.check_ranges().unwrap_err();
            assert_eq!(e.field, "dt");
            assert!(
                e.to_string().contains("1e-6 to 0.1 s")
                    || e.to_string().contains("0.000001 to 0.1 s"),
                "{e}"
            );
        }
        let mut s = SimSettings::default();
        s.xpbd.iterations = u32::MAX;
        s.gravity.y = f64::NAN;
        s.contact.stiffness = 1e12;
        s.wind.amplitude = 1e6;
        let bad: Vec<&str> = s.out_of_range().iter().map(|e| e.field).collect();
        assert_eq!(
            bad,
            [
                "gravity.y",
                "wind.amplitude",
                "contact.stiffness",
                "xpbd.iterations"
            ]
        );
        assert!(bad.iter().all(|f| fields.contains(f)));
        let e = s.check_ranges().unwrap_err();
        assert_eq!(e.field, "gravity.y");
        assert!(e.to_string().contains("-100 to 100 m/s²"), "{e}");
        assert_eq!(FieldRange::show(1e300), "1e300");
        assert_eq!(FieldRange::show(1e-300), "1e-300");
        assert_eq!(FieldRange::show(0.05), "0.05");
        assert_eq!(FieldRange::show(f64::NAN), "NaN");
    }
}
