//! Body measurements of a dancer and the presets of the default avatar.
//!
//! Girths are circumferences (m) taken the way a dressmaker takes them: waist at the natural
//! waist, hip at the fullest part of the buttocks, thigh at its fullest just below the crotch,
//! calf at its fullest, ankle at the narrowest point above the ankle bones.

use serde::{Deserialize, Serialize};

use crate::error::AvatarError;

/// The measurements the parametric avatar is built from. All values are metres.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Measurements {
    /// Standing height, floor to the top of the head (m).
    pub height: f64,
    /// Bust girth at the fullest part of the chest (m).
    pub bust: f64,
    /// Natural waist girth (m).
    pub waist: f64,
    /// Hip girth at the fullest part of the buttocks (m).
    pub hip: f64,
    /// Thigh girth at its fullest, just below the crotch (m).
    pub thigh: f64,
    /// Knee girth around the middle of the knee cap (m).
    pub knee: f64,
    /// Calf girth at its fullest (m).
    pub calf: f64,
    /// Ankle girth at the narrowest point above the ankle bones (m).
    pub ankle: f64,
    /// Inseam: crotch height above the floor, the leg length (m).
    pub inseam: f64,
    /// Shoulder width, shoulder point to shoulder point across the back (m).
    pub shoulder_width: f64,
    /// Neck girth at its base (m).
    pub neck: f64,
    /// Upper-arm girth at its fullest (m).
    pub upper_arm: f64,
    /// Wrist girth (m).
    pub wrist: f64,
    /// Arm length, shoulder point to wrist (m).
    pub arm_length: f64,
    /// Head girth above the eyebrows (m).
    pub head: f64,
}

/// The named body sizes of the default avatar.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Preset {
    /// A child of about 8 years.
    Child,
    /// A slim adult woman.
    Slim,
    /// An average adult woman (the default avatar).
    Average,
    /// A full-figured adult woman.
    FullFigured,
}

impl Preset {
    /// Every preset, in size order.
    pub const ALL: [Preset; 4] = [
        Preset::Child,
        Preset::Slim,
        Preset::Average,
        Preset::FullFigured,
    ];

    /// The file stem used for `assets/avatars/<name>.glb`.
    pub fn name(self) -> &'static str {
        match self {
            Preset::Child => "child",
            Preset::Slim => "slim",
            Preset::Average => "average",
            Preset::FullFigured => "full_figured",
        }
    }

    /// Parses a preset name as written by [`Preset::name`] ("full-figured" is accepted too).
    pub fn from_name(name: &str) -> Option<Preset> {
        let n = name.trim().to_ascii_lowercase().replace('-', "_");
        Preset::ALL.into_iter().find(|p| p.name() == n)
    }

    /// The measurements of this preset. The numbers are typical of women's size charts
    /// (ISO 8559 style body dimensions) and of children's charts for an 8-year-old; they are
    /// estimates to be checked against a real dancer, documented in docs/capsules.md.
    pub fn measurements(self) -> Measurements {
        match self {
            Preset::Child => Measurements {
                height: 1.28,
                bust: 0.64,
                waist: 0.57,
                hip: 0.68,
                thigh: 0.40,
                knee: 0.29,
                calf: 0.27,
                ankle: 0.18,
                inseam: 0.57,
                shoulder_width: 0.29,
                neck: 0.28,
                upper_arm: 0.20,
                wrist: 0.13,
                arm_length: 0.41,
                head: 0.52,
            },
            Preset::Slim => Measurements {
                height: 1.68,
                bust: 0.84,
                waist: 0.64,
                hip: 0.90,
                thigh: 0.50,
                knee: 0.34,
                calf: 0.33,
                ankle: 0.21,
                inseam: 0.79,
                shoulder_width: 0.36,
                neck: 0.32,
                upper_arm: 0.25,
                wrist: 0.145,
                arm_length: 0.57,
                head: 0.55,
            },
            Preset::Average => Measurements {
                height: 1.63,
                bust: 0.96,
                waist: 0.80,
                hip: 1.02,
                thigh: 0.58,
                knee: 0.38,
                calf: 0.36,
                ankle: 0.22,
                inseam: 0.75,
                shoulder_width: 0.37,
                neck: 0.34,
                upper_arm: 0.29,
                wrist: 0.155,
                arm_length: 0.55,
                head: 0.555,
            },
            Preset::FullFigured => Measurements {
                height: 1.65,
                bust: 1.18,
                waist: 1.04,
                hip: 1.26,
                thigh: 0.72,
                knee: 0.45,
                calf: 0.43,
                ankle: 0.25,
                inseam: 0.74,
                shoulder_width: 0.40,
                neck: 0.38,
                upper_arm: 0.37,
                wrist: 0.175,
                arm_length: 0.56,
                head: 0.56,
            },
        }
    }
}

impl Default for Measurements {
    /// The average preset.
    fn default() -> Self {
        Preset::Average.measurements()
    }
}

impl Measurements {
    /// Checks that every value is finite and positive and that the proportions can make a body:
    /// the inseam between 35 % and 60 % of the height, the waist below the hip plus the bust,
    /// the limb girths ordered thigh > knee and calf > ankle.
    pub fn validate(&self) -> Result<(), AvatarError> {
        let fields = [
            ("height", self.height),
            ("bust", self.bust),
            ("waist", self.waist),
            ("hip", self.hip),
            ("thigh", self.thigh),
            ("knee", self.knee),
            ("calf", self.calf),
            ("ankle", self.ankle),
            ("inseam", self.inseam),
            ("shoulder_width", self.shoulder_width),
            ("neck", self.neck),
            ("upper_arm", self.upper_arm),
            ("wrist", self.wrist),
            ("arm_length", self.arm_length),
            ("head", self.head),
        ];
        for (name, v) in fields {
            if !v.is_finite() || v <= 0.0 {
                return Err(AvatarError::Measurements(format!(
                    "{name} must be a positive length in metres, got {v}"
                )));
            }
        }
        let h = self.height;
        if !(0.5..=2.5).contains(&h) {
            return Err(AvatarError::Measurements(format!(
                "height {h} m is outside 0.5..2.5 m"
            )));
        }
        // no girth or length of a body exceeds 1.6 × its height (a larger one made the mesher
        // panic)
        for (name, v) in &fields[1..] {
            if *v > 1.6 * h {
                return Err(AvatarError::Measurements(format!(
                    "{name} {v} m is more than 1.6 times the height {h} m"
                )));
            }
        }
        if self.inseam < 0.35 * h || self.inseam > 0.6 * h {
            return Err(AvatarError::Measurements(format!(
                "inseam {} m must be between 35 % and 60 % of the height {h} m",
                self.inseam
            )));
        }
        let check = |cond: bool, what: &str| {
            if cond {
                Ok(())
            } else {
                Err(AvatarError::Measurements(what.to_string()))
            }
        };
        check(
            self.thigh > self.knee,
            "thigh girth must be larger than knee girth",
        )?;
        check(
            self.calf > self.ankle,
            "calf girth must be larger than ankle girth",
        )?;
        check(
            self.hip > self.thigh,
            "hip girth must be larger than thigh girth",
        )?;
        check(
            self.upper_arm > self.wrist,
            "upper-arm girth must be larger than wrist girth",
        )?;
        check(
            self.waist < self.hip + self.bust,
            "waist girth is implausibly large",
        )?;
        for (name, g) in [
            ("bust", self.bust),
            ("waist", self.waist),
            ("hip", self.hip),
        ] {
            if g > 1.6 * h || g < 0.3 * h {
                return Err(AvatarError::Measurements(format!(
                    "{name} girth {g} m is implausible for height {h} m"
                )));
            }
        }
        check(
            self.shoulder_width < 0.4 * h && self.shoulder_width > 0.12 * h,
            "shoulder width implausible for the height",
        )?;
        check(
            self.arm_length < 0.5 * h && self.arm_length > 0.25 * h,
            "arm length implausible for the height",
        )?;
        Ok(())
    }
}

/// Perimeter (m) of the convex hull of points in a horizontal plane (x, z): the girth a tape
/// measure follows around a slice of the body. 0 when fewer than three distinct points.
pub fn hull_perimeter(mut pts: Vec<(f64, f64)>) -> f64 {
    pts.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
    pts.dedup();
    if pts.len() < 3 {
        return 0.0;
    }
    let cross = |o: (f64, f64), a: (f64, f64), b: (f64, f64)| {
        (a.0 - o.0) * (b.1 - o.1) - (a.1 - o.1) * (b.0 - o.0)
    };
    // Andrew's monotone chain.
    let mut hull: Vec<(f64, f64)> = Vec::with_capacity(2 * pts.len());
    for pass in 0..2 {
        let start = hull.len();
        let iter: Box<dyn Iterator<Item = &(f64, f64)>> = if pass == 0 {
            Box::new(pts.iter())
        } else {
            Box::new(pts.iter().rev())
        };
        for &p in iter {
            while hull.len() >= start + 2
                && cross(hull[hull.len() - 2], hull[hull.len() - 1], p) <= 0.0
            {
                hull.pop();
            }
            hull.push(p);
        }
        hull.pop();
    }
    if hull.len() < 3 {
        return 0.0;
    }
    (0..hull.len())
        .map(|i| {
            let (a, b) = (hull[i], hull[(i + 1) % hull.len()]);
            ((a.0 - b.0).powi(2) + (a.1 - b.1).powi(2)).sqrt()
        })
        .sum()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn presets_are_valid_and_named() {
        for p in Preset::ALL {
            p.measurements().validate().unwrap();
            assert_eq!(Preset::from_name(p.name()), Some(p));
        }
        assert_eq!(Preset::from_name("Full-Figured"), Some(Preset::FullFigured));
        assert_eq!(Preset::from_name("giant"), None);
    }

    #[test]
    fn an_absurd_girth_is_an_error_not_a_panic() {
        for field in ["calf", "neck", "upper_arm", "head"] {
            let mut m = Measurements::default();
            match field {
                "calf" => m.calf = 1e300,
                "neck" => m.neck = 1e300,
                "upper_arm" => m.upper_arm = 1e300,
                _ => m.head = 1e300,
            }
            let e = m.validate().unwrap_err().to_string();
            assert!(
                e.contains(field) && e.contains("1.6 times the height"),
                "{e}"
            );
        }
    }

    #[test]
    fn bad_measurements_are_errors() {
        let m = Measurements {
            hip: -1.0,
            ..Measurements::default()
        };
        assert!(m.validate().unwrap_err().to_string().contains("hip"));
        let m = Measurements {
            inseam: 1.2,
            ..Measurements::default()
        };
        assert!(m.validate().is_err());
        let m = Measurements {
            knee: 0.9,
            ..Measurements::default()
        };
        assert!(m.validate().is_err());
    }
}
