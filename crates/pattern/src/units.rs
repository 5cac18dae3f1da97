//! Length units for people: everything inside is metres; these convert for display and input.

use serde::{Deserialize, Serialize};
use std::fmt;

/// One centimetre, m.
pub const CM: f64 = 0.01;
/// One millimetre, m.
pub const MM: f64 = 0.001;
/// One inch, m (exact by definition).
pub const INCH: f64 = 0.0254;
/// One yard, m (exact by definition).
pub const YARD: f64 = 0.9144;

/// Metres to centimetres.
pub fn to_cm(m: f64) -> f64 {
    m / CM
}
/// Metres to millimetres.
pub fn to_mm(m: f64) -> f64 {
    m / MM
}
/// Metres to inches.
pub fn to_inches(m: f64) -> f64 {
    m / INCH
}
/// Metres to yards.
pub fn to_yards(m: f64) -> f64 {
    m / YARD
}
/// Inches to metres.
pub fn inches(v: f64) -> f64 {
    v * INCH
}
/// Yards to metres.
pub fn yards(v: f64) -> f64 {
    v * YARD
}
/// Centimetres to metres.
pub fn cm(v: f64) -> f64 {
    v * CM
}

/// Which units a person wants to read.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum UnitSystem {
    /// Centimetres and metres.
    #[default]
    Metric,
    /// Inches and yards, as fabric is sold in the US and Hawaiʻi.
    Imperial,
}

/// A length shown in the chosen unit system: `Display` gives e.g. `76.0 cm` or `29 7/8"`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Shown {
    /// The length, m.
    pub metres: f64,
    /// The units to show it in.
    pub units: UnitSystem,
}

impl fmt::Display for Shown {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.units {
            UnitSystem::Metric => {
                if self.metres.abs() >= 1.0 {
                    write!(f, "{:.2} m", self.metres)
                } else {
                    write!(f, "{:.1} cm", to_cm(self.metres))
                }
            }
            UnitSystem::Imperial => {
                let (whole, frac) = eighths(to_inches(self.metres));
                if whole == 0 && !frac.is_empty() {
                    write!(f, "{}\"", frac.trim_start())
                } else {
                    write!(f, "{whole}{frac}\"")
                }
            }
        }
    }
}

/// `x` rounded to the nearest eighth: the whole part and the fraction as it is written after it
/// (`""`, `" 1/4"`, `" 3/8"`, …), as fabric and elastic are measured.
pub(crate) fn eighths(x: f64) -> (i64, String) {
    let e = (x * 8.0).round() as i64;
    let (whole, frac) = (e.div_euclid(8), e.rem_euclid(8));
    let frac = match frac {
        0 => String::new(),
        2 => " 1/4".into(),
        4 => " 1/2".into(),
        6 => " 3/4".into(),
        n => format!(" {n}/8"),
    };
    (whole, frac)
}

/// Shows `metres` in `units`.
pub fn show(metres: f64, units: UnitSystem) -> Shown {
    Shown { metres, units }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn conversions_are_exact() {
        assert!((yards(4.0) - 3.6576).abs() < 1e-12);
        assert!((to_inches(inches(45.0)) - 45.0).abs() < 1e-12);
        assert_eq!(
            show(inches(29.875), UnitSystem::Imperial).to_string(),
            "29 7/8\""
        );
        assert_eq!(
            show(inches(0.625), UnitSystem::Imperial).to_string(),
            "5/8\""
        );
        assert_eq!(show(0.76, UnitSystem::Metric).to_string(), "76.0 cm");
        assert_eq!(show(3.6576, UnitSystem::Metric).to_string(), "3.66 m");
    }
}
