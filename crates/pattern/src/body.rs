//! The few body measurements a pa'u needs, and the waist/hip ellipses the stitched rows ride on.
//!
//! The avatar (crate `body-capsules`) owns the real body; callers pass its numbers in here.
//! Body frame: metres, Y up from the floor, X to the dancer's left, Z forward, the body's
//! vertical axis through x = z = 0.

use glam::{DMat4, DVec3};
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// Body measurements used by a pa'u design (all m, heights above the floor).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct BodyMeasurements {
    /// Waist circumference at the belly button, m.
    pub waist_circumference_m: f64,
    /// Hip circumference at the fullest part, m.
    pub hip_circumference_m: f64,
    /// Height of the waistline above the floor, m.
    pub waist_height_m: f64,
    /// Height of the fullest part of the hips, m.
    pub hip_height_m: f64,
    /// Height of the knee (middle of the kneecap), m.
    pub knee_height_m: f64,
    /// Height of the ankle bone, m.
    pub ankle_height_m: f64,
}

impl Default for BodyMeasurements {
    /// An adult of about 1.65 m with a 76 cm waist and 100 cm hip.
    fn default() -> Self {
        Self {
            waist_circumference_m: 0.76,
            hip_circumference_m: 1.00,
            waist_height_m: 1.02,
            hip_height_m: 0.86,
            knee_height_m: 0.47,
            ankle_height_m: 0.08,
        }
    }
}

impl BodyMeasurements {
    /// Body circumference at `height` (m): the waist above the waistline, the hip below the
    /// hip line, linear in between.
    pub fn circumference_at(&self, height: f64) -> f64 {
        let (wh, hh) = (self.waist_height_m, self.hip_height_m);
        if height >= wh || wh <= hh {
            self.waist_circumference_m
        } else if height <= hh {
            self.hip_circumference_m
        } else {
            let t = (wh - height) / (wh - hh);
            self.waist_circumference_m + t * (self.hip_circumference_m - self.waist_circumference_m)
        }
    }
}

/// Circumference of an ellipse of semi-axes `a`, `b` (Ramanujan's second approximation,
/// relative error below 1e-9 for the aspect ratios of a body).
fn ellipse_circumference(a: f64, b: f64) -> f64 {
    let h = ((a - b) / (a + b)).powi(2);
    PI * (a + b) * (1.0 + 3.0 * h / (10.0 + (4.0 - 3.0 * h).sqrt()))
}

/// A horizontal ellipse around the body axis: centre height, semi-axes along X and Z.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Ellipse {
    /// Centre, m (body frame).
    pub centre: DVec3,
    /// Half width along X (side to side), m.
    pub a: f64,
    /// Half depth along Z (front to back), m.
    pub b: f64,
}

impl Ellipse {
    /// The ellipse at `centre` of circumference `c` (m) whose depth is `depth_ratio` × width.
    pub fn with_circumference(centre: DVec3, c: f64, depth_ratio: f64) -> Self {
        let unit = ellipse_circumference(1.0, depth_ratio);
        let a = c / unit;
        Self {
            centre,
            a,
            b: a * depth_ratio,
        }
    }

    /// Circumference, m.
    pub fn circumference(&self) -> f64 {
        ellipse_circumference(self.a, self.b)
    }

    /// Point at parameter angle `t` (rad): `centre + (a sin t, 0, b cos t)`, so t = 0 is the
    /// front (+Z) and t grows towards the dancer's left (+X).
    pub fn point(&self, t: f64) -> DVec3 {
        self.centre + DVec3::new(self.a * t.sin(), 0.0, self.b * t.cos())
    }

    /// Outward unit normal at parameter `t`.
    pub fn normal(&self, t: f64) -> DVec3 {
        DVec3::new(self.b * t.sin(), 0.0, self.a * t.cos()).normalize()
    }

    /// `(x/a)² + (z/b)² - 1` of a point relative to the centre: zero on the ellipse.
    pub fn implicit(&self, p: DVec3) -> f64 {
        let d = p - self.centre;
        (d.x / self.a).powi(2) + (d.z / self.b).powi(2) - 1.0
    }

    /// `n` parameter angles equally spaced in arc length, starting at the front (t = 0).
    pub fn equal_arc_parameters(&self, n: usize) -> Vec<f64> {
        const SAMPLES: usize = 4096;
        let mut cum = Vec::with_capacity(SAMPLES + 1);
        cum.push(0.0);
        let mut prev = self.point(0.0);
        for k in 1..=SAMPLES {
            let p = self.point(k as f64 / SAMPLES as f64 * 2.0 * PI);
            cum.push(cum[k - 1] + p.distance(prev));
            prev = p;
        }
        let total = cum[SAMPLES];
        let mut out = Vec::with_capacity(n);
        let mut k = 0;
        for i in 0..n {
            let s = total * i as f64 / n as f64;
            while k + 1 < SAMPLES && cum[k + 1] < s {
                k += 1;
            }
            let f = if cum[k + 1] > cum[k] {
                (s - cum[k]) / (cum[k + 1] - cum[k])
            } else {
                0.0
            };
            out.push((k as f64 + f) / SAMPLES as f64 * 2.0 * PI);
        }
        out
    }
}

/// The waist and hip of the avatar as ellipses at their heights, plus where the hips joint is,
/// so that ring points can be given in hips-local coordinates.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct WaistBody {
    /// The measurements the ellipses come from.
    pub measurements: BodyMeasurements,
    /// Depth ÷ width of the waist cross-section (about 0.75 for an adult).
    pub waist_depth_ratio: f64,
    /// Depth ÷ width of the hip cross-section (about 0.72 for an adult).
    pub hip_depth_ratio: f64,
    /// Position of the hips (pelvis) joint at rest in the body frame, m. Ring points in
    /// hips-local coordinates are relative to it (with the body frame's axes).
    pub hips_origin: DVec3,
}

impl WaistBody {
    /// Typical cross-section shapes around `m`, hips joint midway between hip and waist lines.
    pub fn from_measurements(m: BodyMeasurements) -> Self {
        Self {
            measurements: m,
            waist_depth_ratio: 0.75,
            hip_depth_ratio: 0.72,
            hips_origin: DVec3::new(0.0, 0.5 * (m.waist_height_m + m.hip_height_m), 0.0),
        }
    }

    /// Depth ratio at `height`, interpolated like the circumference.
    pub fn depth_ratio_at(&self, height: f64) -> f64 {
        let m = &self.measurements;
        let c = m.circumference_at(height);
        let span = m.hip_circumference_m - m.waist_circumference_m;
        let t = if span.abs() > 1e-12 {
            ((c - m.waist_circumference_m) / span).clamp(0.0, 1.0)
        } else {
            0.0
        };
        self.waist_depth_ratio + t * (self.hip_depth_ratio - self.waist_depth_ratio)
    }

    /// The body's own cross-section at `height`.
    pub fn body_ellipse(&self, height: f64) -> Ellipse {
        self.ring(height, self.measurements.circumference_at(height))
    }

    /// A ring of circumference `c` at `height`, shaped like the body there.
    pub fn ring(&self, height: f64, c: f64) -> Ellipse {
        Ellipse::with_circumference(DVec3::new(0.0, height, 0.0), c, self.depth_ratio_at(height))
    }

    /// The rest pose of the hips: a translation to `hips_origin`. Transforming hips-local ring
    /// points by it gives their rest positions in the body frame.
    pub fn rest_hips(&self) -> DMat4 {
        DMat4::from_translation(self.hips_origin)
    }
}

impl Default for WaistBody {
    fn default() -> Self {
        Self::from_measurements(BodyMeasurements::default())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ellipse_has_the_asked_circumference_and_equal_arcs() {
        let e = Ellipse::with_circumference(DVec3::Y, 0.8, 0.7);
        assert!((e.circumference() - 0.8).abs() < 1e-12);
        // a circle's circumference is exact
        assert!((ellipse_circumference(1.0, 1.0) - 2.0 * PI).abs() < 1e-12);
        let ts = e.equal_arc_parameters(100);
        let pts: Vec<DVec3> = ts.iter().map(|&t| e.point(t)).collect();
        let d: Vec<f64> = (0..100)
            .map(|i| pts[i].distance(pts[(i + 1) % 100]))
            .collect();
        let (lo, hi) = d
            .iter()
            .fold((f64::MAX, 0.0f64), |(l, h), &x| (l.min(x), h.max(x)));
        assert!((hi - lo) / hi < 0.01, "chords {lo}..{hi}");
        assert!(pts.iter().all(|p| e.implicit(*p).abs() < 1e-12));
    }

    #[test]
    fn circumference_interpolates_between_waist_and_hip() {
        let m = BodyMeasurements::default();
        assert_eq!(m.circumference_at(1.5), 0.76);
        assert_eq!(m.circumference_at(0.5), 1.0);
        assert!((m.circumference_at(0.94) - 0.88).abs() < 1e-12);
    }
}
