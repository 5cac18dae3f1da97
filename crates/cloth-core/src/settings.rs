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
}

fn default_max_substep() -> f64 {
    1.0 / 600.0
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
        }
    }
}

/// A setting out of its range, found by [`SimSettings::validate`].
#[derive(Clone, Debug, PartialEq)]
pub struct InvalidSettings {
    /// The setting, as a field path (`dt`, `contact.stiffness`, ...).
    pub field: &'static str,
    /// Its value.
    pub value: f64,
    /// What it must be.
    pub expected: &'static str,
}

impl fmt::Display for InvalidSettings {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "invalid simulation setting {} = {}: must be {}",
            self.field, self.value, self.expected
        )
    }
}

impl std::error::Error for InvalidSettings {}

impl SimSettings {
    /// Checks every number is in range: `dt` finite and > 0; gravity finite; air damping, wind
    /// amplitude, contact stiffness, damping, friction and margin finite and >= 0 (wind may be
    /// negative: it only flips the direction); CG tolerance finite and > 0.
    pub fn validate(&self) -> Result<(), InvalidSettings> {
        let bad = |field, value, expected| {
            Err(InvalidSettings {
                field,
                value,
                expected,
            })
        };
        if !(self.dt.is_finite() && self.dt > 0.0) {
            return bad("dt", self.dt, "finite and > 0 s");
        }
        for (field, v) in [
            ("gravity.x", self.gravity.x),
            ("gravity.y", self.gravity.y),
            ("gravity.z", self.gravity.z),
        ] {
            if !v.is_finite() {
                return bad(field, v, "finite");
            }
        }
        if !self.wind.amplitude.is_finite() {
            return bad("wind.amplitude", self.wind.amplitude, "finite");
        }
        for (field, v) in [
            ("air_damping", self.air_damping),
            ("contact.stiffness", self.contact.stiffness),
            ("contact.damping", self.contact.damping),
            ("contact.friction", self.contact.friction),
            ("contact.margin", self.contact.margin),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return bad(field, v, "finite and >= 0");
            }
        }
        if !(self.implicit.cg_tolerance.is_finite() && self.implicit.cg_tolerance > 0.0) {
            return bad(
                "implicit.cg_tolerance",
                self.implicit.cg_tolerance,
                "finite and > 0",
            );
        }
        if !(self.xpbd.max_substep.is_finite() && self.xpbd.max_substep > 0.0) {
            return bad("xpbd.max_substep", self.xpbd.max_substep, "finite and > 0");
        }
        Ok(())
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
        assert!(e.to_string().contains("dt = 0"));
        let mut s = SimSettings::default();
        s.contact.friction = -0.1;
        assert_eq!(s.validate().unwrap_err().field, "contact.friction");
        let s = SimSettings {
            air_damping: f64::NAN,
            ..SimSettings::default()
        };
        assert_eq!(s.validate().unwrap_err().field, "air_damping");
    }
}
