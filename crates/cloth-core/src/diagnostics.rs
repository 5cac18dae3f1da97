//! Diagnostics of a cloth state: energy, penetration, finiteness, stretch.

use crate::capsule::Capsule;
use crate::cloth::Cloth;
use crate::settings::SimSettings;
use serde::{Deserialize, Serialize};

/// Mechanical energy of a cloth, J.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Energy {
    /// Σ ½ m |v|², J.
    pub kinetic_j: f64,
    /// Σ -m g·x, J: potential in the gravity field, zero at the plane through the origin normal
    /// to g (y = 0 for g along -y).
    pub gravitational_j: f64,
    /// Σ ½ k (|d| - L)² over the springs, J.
    pub elastic_j: f64,
    /// Sum of the three, J.
    pub total_j: f64,
}

/// Kinetic, gravitational and elastic energy of `cloth` under `settings.gravity`.
pub fn energy(cloth: &Cloth, settings: &SimSettings) -> Energy {
    let mut kinetic = 0.0;
    let mut grav = 0.0;
    for i in 0..cloth.len() {
        let m = cloth.mass[i];
        kinetic += 0.5 * m * cloth.vel[i].length_squared();
        grav -= m * settings.gravity.dot(cloth.pos[i]);
    }
    let mut elastic = 0.0;
    for s in &cloth.springs {
        let stretch = cloth.pos[s.a as usize].distance(cloth.pos[s.b as usize]) - s.rest_length;
        elastic += 0.5 * s.stiffness * stretch * stretch;
    }
    Energy {
        kinetic_j: kinetic,
        gravitational_j: grav,
        elastic_j: elastic,
        total_j: kinetic + grav + elastic,
    }
}

/// Deepest penetration of any point of `cloth` into any capsule grown by `margin` (m), m;
/// 0 when no point is inside.
pub fn max_penetration(cloth: &Cloth, capsules: &[Capsule], margin: f64) -> f64 {
    max_penetration_at(cloth, capsules, margin, 0.0)
}

/// [`max_penetration`] with every capsule first moved by its end velocities over `tau` s.
pub(crate) fn max_penetration_at(
    cloth: &Cloth,
    capsules: &[Capsule],
    margin: f64,
    tau: f64,
) -> f64 {
    crate::contact::max_depth(capsules, tau, margin, &cloth.pos)
}

/// True when every position and velocity is finite.
pub fn all_finite(cloth: &Cloth) -> bool {
    cloth.pos.iter().all(|p| p.is_finite()) && cloth.vel.iter().all(|v| v.is_finite())
}

/// Current length ÷ rest length of `s` in `cloth`; None when its rest length is not positive.
fn length_ratio(cloth: &Cloth, s: &crate::cloth::Spring) -> Option<f64> {
    (s.rest_length > 0.0)
        .then(|| cloth.pos[s.a as usize].distance(cloth.pos[s.b as usize]) / s.rest_length)
}

/// Largest ratio of current length to rest length over the springs with a positive rest length
/// (1 = unstretched); 0 for a cloth without such springs, infinite or NaN if the state is.
pub fn max_stretch_ratio(cloth: &Cloth) -> f64 {
    let mut worst = 0.0f64;
    for r in cloth.springs.iter().filter_map(|s| length_ratio(cloth, s)) {
        if r.is_nan() {
            return f64::NAN;
        }
        worst = worst.max(r);
    }
    worst
}

/// Strain figures of a set of springs, strain = length ÷ rest length − 1 (signed: a compressed
/// spring has a negative strain; 0.01 = 1 % stretched). The mean is of the stretch alone
/// (max(0, strain)): in a gathered skirt most springs lie a little compressed in the folds, and
/// a signed mean would let that compression cancel the stretch a user sees elsewhere.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct StrainStats {
    /// Mean stretch over the springs, max(0, strain) (a compressed spring counts as 0).
    pub mean: f64,
    /// 99th percentile (nearest rank: the `ceil(0.99 n)`-th smallest strain).
    pub p99: f64,
    /// Largest strain.
    pub max: f64,
}

impl StrainStats {
    /// Each figure the larger of the two (NaN when either is NaN): the worst over frames.
    pub fn worst(self, other: StrainStats) -> StrainStats {
        let w = |a: f64, b: f64| {
            if a.is_nan() || b.is_nan() {
                f64::NAN
            } else {
                a.max(b)
            }
        };
        StrainStats {
            mean: w(self.mean, other.mean),
            p99: w(self.p99, other.p99),
            max: w(self.max, other.max),
        }
    }
}

/// Measures [`StrainStats`] of a selection of springs, keeping the buffer the 99th percentile
/// is selected in: after the first call with the largest selection, no allocation.
#[derive(Clone, Debug, Default)]
pub struct StrainScratch {
    strains: Vec<f64>,
}

impl StrainScratch {
    /// A scratch with room for `springs` strains.
    pub fn with_capacity(springs: usize) -> Self {
        Self {
            strains: Vec::with_capacity(springs),
        }
    }

    /// Strain figures of the springs of `cloth` whose indices (into [`Cloth::springs`]) are
    /// `selection`; springs without a positive rest length are skipped. All zero for an empty
    /// selection; all NaN when a selected spring's length is NaN.
    ///
    /// # Panics
    /// When an index is not a spring of `cloth`.
    pub fn measure(&mut self, cloth: &Cloth, selection: &[u32]) -> StrainStats {
        self.strains.clear();
        let mut sum = 0.0;
        for &k in selection {
            if let Some(r) = length_ratio(cloth, &cloth.springs[k as usize]) {
                if r.is_nan() {
                    let nan = f64::NAN;
                    return StrainStats {
                        mean: nan,
                        p99: nan,
                        max: nan,
                    };
                }
                sum += (r - 1.0).max(0.0);
                self.strains.push(r - 1.0);
            }
        }
        let n = self.strains.len();
        if n == 0 {
            return StrainStats::default();
        }
        let max = self
            .strains
            .iter()
            .fold(f64::NEG_INFINITY, |m, &x| m.max(x));
        let rank = ((0.99 * n as f64).ceil() as usize).clamp(1, n) - 1;
        let (_, p99, _) = self.strains.select_nth_unstable_by(rank, f64::total_cmp);
        StrainStats {
            mean: sum / n as f64,
            p99: *p99,
            max,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cloth::{SpringKind, SpringParams};
    use glam::DVec3;

    #[test]
    fn energy_terms() {
        let mut c = Cloth::new();
        c.add_point(DVec3::new(0.0, 2.0, 0.0), 3.0);
        c.add_point(DVec3::new(1.0, 2.0, 0.0), 1.0);
        c.add_spring_with_rest(0, 1, SpringKind::Structural, SpringParams::new(10.0), 0.5);
        c.vel[0] = DVec3::new(0.0, 0.0, 2.0);
        let e = energy(&c, &SimSettings::default());
        assert!((e.kinetic_j - 6.0).abs() < 1e-12);
        assert!((e.gravitational_j - 4.0 * 9.81 * 2.0).abs() < 1e-12);
        assert!((e.elastic_j - 1.25).abs() < 1e-12);
        assert!((e.total_j - (6.0 + 78.48 + 1.25)).abs() < 1e-9);
        assert_eq!(max_stretch_ratio(&c), 2.0);
        assert!(all_finite(&c));
        c.vel[1].x = f64::NAN;
        assert!(!all_finite(&c));
    }

    /// A chain of three points along x with rest lengths 1 m and 2 m, stretched to 1.1 m and
    /// 2.6 m: strains 0.1 and 0.3.
    fn stretched_chain() -> Cloth {
        let mut c = Cloth::new();
        c.add_point(DVec3::ZERO, 1.0);
        c.add_point(DVec3::new(1.1, 0.0, 0.0), 1.0);
        c.add_point(DVec3::new(3.7, 0.0, 0.0), 1.0);
        let p = SpringParams::new(10.0);
        c.add_spring_with_rest(0, 1, SpringKind::Structural, p, 1.0);
        c.add_spring_with_rest(1, 2, SpringKind::Structural, p, 2.0);
        c.add_spring_with_rest(0, 2, SpringKind::Bending, p, 3.7);
        c
    }

    #[test]
    fn strain_of_a_stretched_two_spring_chain() {
        let c = stretched_chain();
        let mut scratch = StrainScratch::default();
        let s = scratch.measure(&c, &[0, 1]);
        assert!((s.mean - 0.2).abs() < 1e-12, "{s:?}");
        // nearest rank: ceil(0.99 * 2) = 2nd smallest of two
        assert!((s.p99 - 0.3).abs() < 1e-12, "{s:?}");
        assert!((s.max - 0.3).abs() < 1e-12, "{s:?}");
        let one = scratch.measure(&c, &[0]);
        assert!((one.mean - 0.1).abs() < 1e-12 && (one.p99 - 0.1).abs() < 1e-12);
        assert!((one.max - 0.1).abs() < 1e-12);
        // the bending spring is at rest: the unselected springs do not count
        let bend = scratch.measure(&c, &[2]);
        assert!(bend.max.abs() < 1e-12);
        assert_eq!(scratch.measure(&c, &[]), StrainStats::default());
        // max_stretch_ratio over all springs agrees with the largest strain
        assert!((max_stretch_ratio(&c) - 1.3).abs() < 1e-12);
    }

    #[test]
    fn strain_percentile_is_the_nearest_rank_and_compression_does_not_hide_stretch() {
        // 200 springs: 198 at rest, one at +5 %, one compressed by 2 %
        let mut c = Cloth::new();
        c.add_point(DVec3::ZERO, 1.0);
        for k in 0..200 {
            let len = match k {
                7 => 1.05,
                8 => 0.98,
                _ => 1.0,
            };
            c.add_point(DVec3::new(len, k as f64, 0.0), 1.0);
            let i = c.len() as u32 - 1;
            let l = c.pos[0].distance(c.pos[i as usize]) / len;
            c.add_spring_with_rest(0, i, SpringKind::Structural, SpringParams::new(1.0), l);
        }
        let all: Vec<u32> = (0..200).collect();
        let mut scratch = StrainScratch::with_capacity(200);
        let s = scratch.measure(&c, &all);
        // rank ceil(198) = 198th smallest of 200: at rest
        assert!(s.p99.abs() < 1e-12, "{s:?}");
        assert!((s.max - 0.05).abs() < 1e-12);
        // the mean is of the stretch: the spring compressed by 2 % does not cancel the 5 %
        assert!((s.mean - 0.05 / 200.0).abs() < 1e-12, "{s:?}");
        let worse = s.worst(StrainStats {
            mean: 0.0,
            p99: 0.01,
            max: 0.0,
        });
        assert_eq!((worse.mean, worse.p99, worse.max), (s.mean, 0.01, s.max));
        assert!(
            s.worst(StrainStats {
                mean: f64::NAN,
                ..s
            })
            .mean
            .is_nan()
        );
        c.pos[3].x = f64::NAN;
        assert!(scratch.measure(&c, &all).max.is_nan());
    }

    #[test]
    fn penetration_measures_the_deepest_point() {
        let mut c = Cloth::new();
        c.add_point(DVec3::new(0.9, 0.5, 0.0), 1.0);
        c.add_point(DVec3::new(0.7, 0.5, 0.0), 1.0);
        c.add_point(DVec3::new(5.0, 0.5, 0.0), 1.0);
        let caps = [Capsule::new(DVec3::ZERO, DVec3::Y, 1.0)];
        assert!((max_penetration(&c, &caps, 0.0) - 0.3).abs() < 1e-12);
        assert!((max_penetration(&c, &caps, 0.1) - 0.4).abs() < 1e-12);
        assert_eq!(max_penetration(&c, &[], 0.0), 0.0);
    }
}
