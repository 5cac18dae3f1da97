//! Document parts whose owning crate has not published its type yet. Each is replaced by the
//! owner's type (same role, same field meaning) as soon as it lands.

use serde::{Deserialize, Serialize};

/// Body measurements, m (stands in for `body_capsules::Measurements`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Measurements {
    /// Standing height, m.
    pub height_m: f64,
    /// Waist circumference, m.
    pub waist_m: f64,
    /// Hip circumference, m.
    pub hip_m: f64,
}

/// A named set of measurements.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum MeasurementPreset {
    /// An adult dancer of average build.
    #[default]
    AdultMedium,
}

impl MeasurementPreset {
    /// Name shown and stored.
    pub fn name(self) -> &'static str {
        "adult-medium"
    }
    /// The preset's measurements.
    pub fn measurements(self) -> Measurements {
        Measurements { height_m: 1.65, waist_m: 0.74, hip_m: 0.98 }
    }
}

/// The dance (stands in for `anim::DanceSpec`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct DanceSpec {
    /// Step name.
    pub step: String,
    /// Beats per minute.
    pub tempo_bpm: f64,
}

impl Default for DanceSpec {
    fn default() -> Self {
        Self { step: "kaholo".into(), tempo_bpm: 90.0 }
    }
}
