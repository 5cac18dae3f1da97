//! The scenes `hula-cad bench` runs: cloth-core's fixed benchmark scenes, and a pa'u-sized tube
//! over 13 capsules that move like hips and legs.

use super::CliError;
use cloth_core::{Capsule, Cloth, SimSettings, scenes};
use glam::DVec3;
use std::f64::consts::TAU;

/// A scene by its command-line name.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SceneName {
    /// `sheet-swing` (benchmark-scenes.md).
    SheetSwing,
    /// `sheet-wind`: `sheet-swing` with the paper's wind.
    SheetWind,
    /// `drape-capsules`: the sheet other simulators were timed on.
    DrapeCapsules,
    /// `pau-tube`: cloth-core's pa'u tube at 183 x 48 points, 2 cm spacing, waist row attached
    /// and gathered onto a waistband, 13 capsules moving like hips and legs ([`BodyMotion`]).
    PauTube,
}

impl SceneName {
    /// Every scene `bench run` takes.
    pub const ALL: [SceneName; 4] = [
        Self::SheetSwing,
        Self::SheetWind,
        Self::DrapeCapsules,
        Self::PauTube,
    ];

    /// The command-line name.
    pub fn name(self) -> &'static str {
        match self {
            Self::SheetSwing => "sheet-swing",
            Self::SheetWind => "sheet-wind",
            Self::DrapeCapsules => "drape-capsules",
            Self::PauTube => "pau-tube",
        }
    }

    /// The scene called `s`, or a usage error (exit 2) listing the names.
    pub fn parse(s: &str) -> Result<Self, CliError> {
        Self::ALL
            .into_iter()
            .find(|n| n.name() == s)
            .ok_or_else(|| {
                let names: Vec<&str> = Self::ALL.iter().map(|n| n.name()).collect();
                CliError::usage(format!(
                    "unknown scene '{s}' (expected one of: {})",
                    names.join(", ")
                ))
            })
    }
}

/// Columns around the pa'u-sized tube (3.66 m of fabric at 2 cm).
pub const PAU_COLUMNS: usize = 183;
/// Rows down the pa'u-sized tube (0.96 m at 2 cm).
pub const PAU_ROWS: usize = 48;
/// Point spacing of the pa'u-sized tube, m.
pub const PAU_SPACING: f64 = 0.02;

/// Hip sway of the moving lower body: amplitude (m) along x and frequency (Hz), like a slow
/// kāholo (sideways step, about one sway per second).
const SWAY_AMPLITUDE: f64 = 0.05;
const SWAY_HZ: f64 = 1.0;
/// Leg swing about the hip joint, rad amplitude (legs in opposite phase).
const LEG_SWING: f64 = 0.15;
/// Radius of the waistband the waist row is gathered onto, m (the elastic casing of a pa'u;
/// 3.66 m of fabric on a 1.26 m waist is a 2.9:1 gather).
const WAISTBAND_RADIUS: f64 = 0.2;
/// Time over which the waist row is drawn in from the flat tube onto the waistband, s.
const GATHER_TIME: f64 = 0.5;

/// A scene ready to run: cloth, settings, capsules at t = 0 and, for the moving body, the rest
/// pose the motion is applied to.
pub struct Scene {
    /// The cloth at t = 0.
    pub cloth: Cloth,
    /// The scene's settings (integrator and Δt get overridden by the caller).
    pub settings: SimSettings,
    /// Capsules at t = 0.
    pub capsules: Vec<Capsule>,
    /// For `pau-tube`: rest capsules and attached points' rest positions, moved each frame.
    pub motion: Option<BodyMotion>,
}

/// A lower body that sways its hips sideways and swings its legs, with the waist row of the
/// skirt attached to the hips: drawn in (smoothstep over [`GATHER_TIME`]) from the tube's
/// radius onto a waistband of radius [`WAISTBAND_RADIUS`] centred on the hips.
pub struct BodyMotion {
    rest_capsules: Vec<Capsule>,
    /// Attached point indices and their rest positions, m.
    waist: Vec<(u32, DVec3)>,
    /// Hip joint height, m.
    hip_y: f64,
}

impl BodyMotion {
    /// Point `p` of the body at time `t` (s) and its velocity: the whole body shifted by the hip
    /// sway; leg points (`leg` = -1 left, +1 right, 0 torso) also rotated about the hip joint
    /// in the y-z plane.
    fn move_point(&self, p: DVec3, leg: f64, t: f64) -> (DVec3, DVec3) {
        let w = TAU * SWAY_HZ;
        let sway = DVec3::new(SWAY_AMPLITUDE * (w * t).sin(), 0.0, 0.0);
        let sway_v = DVec3::new(SWAY_AMPLITUDE * w * (w * t).cos(), 0.0, 0.0);
        if leg == 0.0 {
            return (p + sway, sway_v);
        }
        let ang = leg * LEG_SWING * (w * t).sin();
        let ang_v = leg * LEG_SWING * w * (w * t).cos();
        let r = DVec3::new(0.0, p.y - self.hip_y, p.z);
        let (s, c) = ang.sin_cos();
        let rot = DVec3::new(0.0, c * r.y - s * r.z, s * r.y + c * r.z);
        let rot_v = DVec3::new(0.0, -s * r.y - c * r.z, c * r.y - s * r.z) * ang_v;
        (
            DVec3::new(p.x, self.hip_y, 0.0) + rot + sway,
            rot_v + sway_v,
        )
    }

    /// Sets `capsules` and the waist targets of `cloth` to the pose at time `t` (s).
    pub fn pose(&self, t: f64, cloth: &mut Cloth, capsules: &mut [Capsule]) {
        for (k, (cap, rest)) in capsules.iter_mut().zip(&self.rest_capsules).enumerate() {
            // cloth-core's lower body: 0..3 torso, then 5 per leg (left x < 0 first)
            let leg = if k < 3 {
                0.0
            } else if k < 8 {
                -1.0
            } else {
                1.0
            };
            let (a, va) = self.move_point(rest.a, leg, t);
            let (b, vb) = self.move_point(rest.b, leg, t);
            *cap = Capsule {
                a,
                b,
                radius: rest.radius,
                vel_a: va,
                vel_b: vb,
            };
        }
        // gather: the waist ring's radius goes from its rest value to the waistband's
        let u = (t / GATHER_TIME).clamp(0.0, 1.0);
        let (g, g_dot) = if t < GATHER_TIME {
            (u * u * (3.0 - 2.0 * u), 6.0 * u * (1.0 - u) / GATHER_TIME)
        } else {
            (1.0, 0.0)
        };
        for &(i, p) in &self.waist {
            let r0 = (p.x * p.x + p.z * p.z).sqrt();
            let dir = DVec3::new(p.x / r0, 0.0, p.z / r0);
            let r = r0 + (WAISTBAND_RADIUS - r0) * g;
            let on_ring = DVec3::new(0.0, p.y, 0.0) + dir * r;
            let (x, v) = self.move_point(on_ring, 0.0, t);
            cloth.set_target(i, x, v + dir * ((WAISTBAND_RADIUS - r0) * g_dot));
        }
    }
}

/// Builds `name`; `grid` applies to `drape-capsules` (default 64 x 24).
pub fn build(name: SceneName, grid: Option<(usize, usize)>) -> Scene {
    match name {
        SceneName::SheetSwing => {
            let (cloth, settings) = scenes::sheet_swing();
            Scene {
                cloth,
                settings,
                capsules: Vec::new(),
                motion: None,
            }
        }
        SceneName::SheetWind => {
            let (cloth, settings) = scenes::sheet_wind();
            Scene {
                cloth,
                settings,
                capsules: Vec::new(),
                motion: None,
            }
        }
        SceneName::DrapeCapsules => {
            let (nx, ny) = grid.unwrap_or((64, 24));
            let (cloth, settings, capsules) = scenes::drape_capsules(nx, ny);
            Scene {
                cloth,
                settings,
                capsules,
                motion: None,
            }
        }
        SceneName::PauTube => pau_tube(),
    }
}

/// The pa'u-sized tube over the moving lower body.
pub fn pau_tube() -> Scene {
    let (mut cloth, settings, capsules) = scenes::pau_tube(PAU_COLUMNS, PAU_ROWS, PAU_SPACING);
    let waist = (0..cloth.len())
        .filter(|&i| cloth.state[i] == cloth_core::PointState::Attached)
        .map(|i| (i as u32, cloth.pos[i]))
        .collect();
    let motion = BodyMotion {
        rest_capsules: capsules.clone(),
        waist,
        hip_y: 0.88,
    };
    let mut capsules = capsules;
    motion.pose(0.0, &mut cloth, &mut capsules);
    Scene {
        cloth,
        settings,
        capsules,
        motion: Some(motion),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_parse_and_unknown_is_a_usage_error() {
        for n in SceneName::ALL {
            assert_eq!(SceneName::parse(n.name()).unwrap(), n);
        }
        let e = SceneName::parse("skirt").unwrap_err();
        assert_eq!(e.code(), 2);
        assert!(e.to_string().contains("drape-capsules"));
    }

    #[test]
    fn body_motion_velocity_is_the_derivative_of_the_pose() {
        let mut s = pau_tube();
        let m = s.motion.take().unwrap();
        let mut c0 = s.capsules.clone();
        let mut c1 = s.capsules.clone();
        let h = 1e-6;
        m.pose(0.3, &mut s.cloth, &mut c0);
        m.pose(0.3 + h, &mut s.cloth, &mut c1);
        for (a, b) in c0.iter().zip(&c1) {
            let fd = (b.a - a.a) / h;
            assert!((fd - a.vel_a).length() < 1e-4, "{fd} vs {}", a.vel_a);
            assert!(((b.b - a.b) / h - a.vel_b).length() < 1e-4);
        }
        assert_eq!(s.cloth.len(), PAU_COLUMNS * PAU_ROWS);
        // the waist target's velocity is the derivative of its position, during the gather too
        let mut c2 = s.cloth.clone();
        m.pose(0.2, &mut s.cloth, &mut c0);
        m.pose(0.2 + h, &mut c2, &mut c1);
        let fd = (c2.target_pos[5] - s.cloth.target_pos[5]) / h;
        assert!(
            (fd - s.cloth.target_vel[5]).length() < 1e-4,
            "{fd} vs {}",
            s.cloth.target_vel[5]
        );
        m.pose(2.0, &mut s.cloth, &mut c0);
        let p = s.cloth.target_pos[7];
        let sway = SWAY_AMPLITUDE * (TAU * SWAY_HZ * 2.0).sin();
        assert!((((p.x - sway).powi(2) + p.z * p.z).sqrt() - WAISTBAND_RADIUS).abs() < 1e-12);
    }
}
