//! Diagnostics of a cloth state: energy, penetration, finiteness, stretch.

use crate::capsule::Capsule;
use crate::cloth::Cloth;
use crate::contact::points_aabb;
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
    if cloth.is_empty() {
        return 0.0;
    }
    let (lo, hi) = points_aabb(&cloth.pos);
    let mut deepest = 0.0f64;
    for cap in capsules {
        let moved = if tau != 0.0 { cap.advanced(tau) } else { *cap };
        let c = Capsule {
            radius: cap.radius + margin,
            ..moved
        };
        let (clo, chi) = c.aabb(0.0);
        if !(lo.cmple(chi).all() && clo.cmple(hi).all()) {
            continue;
        }
        for &x in &cloth.pos {
            if let Some(hit) = c.contact(x) {
                deepest = deepest.max(hit.depth);
            }
        }
    }
    deepest
}

/// True when every position and velocity is finite.
pub fn all_finite(cloth: &Cloth) -> bool {
    cloth.pos.iter().all(|p| p.is_finite()) && cloth.vel.iter().all(|v| v.is_finite())
}

/// Largest ratio of current length to rest length over the springs with a positive rest length
/// (1 = unstretched); 0 for a cloth without such springs, infinite or NaN if the state is.
pub fn max_stretch_ratio(cloth: &Cloth) -> f64 {
    let mut worst = 0.0f64;
    for s in &cloth.springs {
        if s.rest_length > 0.0 {
            let r = cloth.pos[s.a as usize].distance(cloth.pos[s.b as usize]) / s.rest_length;
            if r.is_nan() {
                return f64::NAN;
            }
            worst = worst.max(r);
        }
    }
    worst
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
