//! Built-in scenes: the fixed benchmark scenes of `docs/benchmark-scenes.md` (their numbers are
//! part of the contract), a simple pa'u-like tube over 13 capsules for benchmarks with a
//! skirt topology, and the scenes of `hula-cad bench` by name ([`BenchScene`]), among them the
//! pa'u-sized tube over a lower body that sways and swings its legs ([`BodyMotion`]).

use crate::capsule::Capsule;
use crate::cloth::{Cloth, GridSprings, PointState, SpringParams};
use crate::self_intersection::{grid_triangles, tube_triangles};
use crate::settings::{ContactSettings, Integrator, SimSettings, WindSettings};
use glam::DVec3;
use serde::{Deserialize, Serialize};
use std::f64::consts::TAU;
use std::fmt;
use std::str::FromStr;

/// Number of points along each side of `sheet-swing`.
pub const SHEET_SWING_N: usize = 17;

/// `sheet-swing`: 17 x 17 points, side 1 m, horizontal in the x-z plane at y = 0, point (i, j)
/// at (i/16, 0, j/16) m with index `j * 17 + i`; (0, 0) and (16, 0) pinned; 0.2 kg in all;
/// structural 50 N/m, shear 20 N/m, bending 2 N/m, rest length = initial distance; gravity
/// (0, -9.81, 0) m/s², `-ρ v` with ρ = 0.001 N s/m; no spring damping, wind or collision.
/// The settings choose classical RK4 at Δt = 1e-4 s (the caller may change them).
pub fn sheet_swing() -> (Cloth, SimSettings) {
    let n = SHEET_SWING_N;
    let spacing = 1.0 / 16.0;
    let mut cloth = Cloth::grid(
        n,
        n,
        DVec3::ZERO,
        DVec3::new(spacing, 0.0, 0.0),
        DVec3::new(0.0, 0.0, spacing),
        0.2 / (n * n) as f64,
        GridSprings {
            structural: SpringParams::new(50.0),
            shear: SpringParams::new(20.0),
            bending: SpringParams::new(2.0),
        },
    );
    cloth.pin(0);
    cloth.pin(16);
    let settings = SimSettings {
        integrator: Integrator::Rk4,
        dt: 1e-4,
        gravity: DVec3::new(0.0, -9.81, 0.0),
        air_damping: 0.001,
        wind: WindSettings { amplitude: 0.0 },
        ..SimSettings::default()
    };
    (cloth, settings)
}

/// `sheet-wind`: [`sheet_swing`] with the paper's wind on every point, α = 0.002 N.
pub fn sheet_wind() -> (Cloth, SimSettings) {
    let (cloth, mut settings) = sheet_swing();
    settings.wind.amplitude = 0.002;
    (cloth, settings)
}

/// The fabric `sheet-stiff` is made of: the default poly-cotton broadcloth of the `pattern`
/// crate's presets, as documented numbers (cloth-core does not depend on `pattern`; a test there
/// checks that [`sheet_stiff_springs`] gives exactly what its skirt mesh gives a cell).
pub mod poly_cotton {
    /// Areal density ρ, kg/m² (110 g/m²).
    pub const AREAL_DENSITY_KG_M2: f64 = 0.110;
    /// Tensile (stretch) stiffness E, N/m.
    pub const STRETCH_N_PER_M: f64 = 12_000.0;
    /// Shear stiffness G, N/m per radian: 1.2 gf/(cm·degree).
    pub const SHEAR_N_PER_M: f64 = 1.2 * (9.80665e-3 / 0.01 * (180.0 / std::f64::consts::PI));
    /// Bending rigidity B, N·m: 0.07 gf·cm²/cm.
    pub const BENDING_N_M: f64 = 0.07 * 9.80665e-5;
    /// Internal damping time τ, s: each spring's dashpot is `k τ`.
    pub const DAMPING_S: f64 = 2.0e-5;
    /// Gravity of the bending length `c = (B / (ρ g))^(1/3)`, m/s².
    pub const BENDING_LENGTH_G: f64 = 9.81;
}

/// Point spacing of `sheet-stiff` (= `sheet-swing`'s, 1/16 m), m.
pub const SHEET_STIFF_SPACING: f64 = 1.0 / 16.0;

/// The per-spring constants of [`poly_cotton`] on a square grid of spacing `h` (m), as the
/// skirt mesh derives them from a fabric (pattern's `Fabric::cell_springs` with `du = dv = h`,
/// one layer): shear `k_s = G`; bending `k_b = 9 B c² / h⁴` with the bending length
/// `c = (B / (ρ g))^(1/3)`; structural `k = max(E − G − 4 k_b, 0.1 E)`, so that the grid's
/// tensile stiffness is the fabric's E; every spring a dashpot `k τ`.
pub fn sheet_stiff_springs(h: f64) -> GridSprings {
    use poly_cotton::*;
    let c = (BENDING_N_M / (AREAL_DENSITY_KG_M2 * BENDING_LENGTH_G)).cbrt();
    let shear = SHEAR_N_PER_M;
    let bending = 9.0 * BENDING_N_M * c * c / h.powi(4);
    let structural = (STRETCH_N_PER_M - shear - 4.0 * bending).max(0.1 * STRETCH_N_PER_M);
    let p = |k: f64| SpringParams {
        stiffness: k,
        damping: k * DAMPING_S,
    };
    GridSprings {
        structural: p(structural),
        shear: p(shear),
        bending: p(bending),
    }
}

/// `sheet-stiff`: [`sheet_swing`]'s grid (17 x 17 points, side 1 m, [`SHEET_STIFF_SPACING`],
/// (0, 0) and (16, 0) pinned, gravity, `-ρ v` with ρ = 0.001 N s/m, no wind or collision) in
/// the default poly-cotton broadcloth: 0.110 kg in all (ρ × 1 m², spread evenly like
/// sheet-swing's 0.2 kg) and the fabric's per-spring constants with their dashpots
/// ([`sheet_stiff_springs`]: structural 11,932.6 N/m, shear 67.43 N/m, bending 1.39e-3 N/m).
/// Stiff: the fastest mode is about 1.6e4 rad/s, so the explicit methods need Δt ≲ 1e-4 s.
/// The settings choose classical RK4 at Δt = 1e-5 s (the caller may change them).
pub fn sheet_stiff() -> (Cloth, SimSettings) {
    let n = SHEET_SWING_N;
    let h = SHEET_STIFF_SPACING;
    let mut cloth = Cloth::grid(
        n,
        n,
        DVec3::ZERO,
        DVec3::new(h, 0.0, 0.0),
        DVec3::new(0.0, 0.0, h),
        poly_cotton::AREAL_DENSITY_KG_M2 / (n * n) as f64,
        sheet_stiff_springs(h),
    );
    cloth.pin(0);
    cloth.pin(16);
    let settings = SimSettings {
        dt: 1e-5,
        ..sheet_swing().1
    };
    (cloth, settings)
}

/// `drape-capsules` with `nx` x `ny` points (default 64 x 24; also 128 x 48, 256 x 96): spacing
/// 0.1 m, 0.1 kg each, at rest, horizontal at y = 4 m, point (i, j) at (0.1 i, 4, 0.1 j), row
/// j = 0 pinned; structural, shear and bending springs all 1000 N/m with a 1.0 N s/m dashpot;
/// no `-ρ v`, no wind; gravity (0, -9.81, 0). 13 vertical capsules of radius 0.15 Lx / 6.3
/// (Lx = 0.1 (nx - 1)), axis half-height 0.5 m, capsule k centred at
/// ((k + 0.5) / 13 Lx, 4 - 0.55 Ly, 0.35 Ly / 2.3) with Ly = 0.1 (ny - 1). Contact 1e4 N/m and
/// 10 N s/m on the inward normal speed, no friction. FB Euler at Δt = 1/1920 s (32 substeps of a
/// 60 Hz frame).
pub fn drape_capsules(nx: usize, ny: usize) -> (Cloth, SimSettings, Vec<Capsule>) {
    let sp = SpringParams {
        stiffness: 1000.0,
        damping: 1.0,
    };
    let mut cloth = Cloth::grid(
        nx,
        ny,
        DVec3::new(0.0, 4.0, 0.0),
        DVec3::new(0.1, 0.0, 0.0),
        DVec3::new(0.0, 0.0, 0.1),
        0.1,
        GridSprings {
            structural: sp,
            shear: sp,
            bending: sp,
        },
    );
    for i in 0..nx {
        cloth.pin(i as u32);
    }
    let lx = 0.1 * (nx as f64 - 1.0);
    let ly = 0.1 * (ny as f64 - 1.0);
    let radius = 0.15 * lx / 6.3;
    let capsules = (0..13)
        .map(|k| {
            let c = DVec3::new(
                (k as f64 + 0.5) / 13.0 * lx,
                4.0 - 0.55 * ly,
                0.35 * ly / 2.3,
            );
            Capsule::new(
                c - DVec3::new(0.0, 0.5, 0.0),
                c + DVec3::new(0.0, 0.5, 0.0),
                radius,
            )
        })
        .collect();
    let settings = SimSettings {
        integrator: Integrator::FbEuler,
        dt: 1.0 / 1920.0,
        gravity: DVec3::new(0.0, -9.81, 0.0),
        air_damping: 0.0,
        wind: WindSettings { amplitude: 0.0 },
        contact: ContactSettings {
            stiffness: 1.0e4,
            damping: 10.0,
            friction: 0.0,
            margin: 0.0,
        },
        ..SimSettings::default()
    };
    (cloth, settings, capsules)
}

/// Amplitude α of the paper's wind in [`pau_tube`] as a fraction of a point's weight (so the
/// scene behaves the same at every resolution): enough to blow the skirt against the legs so
/// that contact is exercised.
pub const PAU_WIND_WEIGHT_FRACTION: f64 = 1.0 / 3.0;

/// Waist height of [`pau_tube`], m.
pub const PAU_WAIST_Y: f64 = 1.0;

/// A simple pa'u-like skirt: a tube of `columns` points around and `rows` rings down, rest
/// spacing `spacing` (m) both ways, hanging from a waist ring at y = 1.0 m of radius
/// `columns * spacing / (2π)` centred on the y axis (z forward, x to the dancer's left), over a
/// static lower body of 13 capsules (waist, belly, pelvis, and per leg upper thigh, lower
/// thigh, knee, shin, foot) whose widest part fits within 0.19 m of the axis.
///
/// Top ring attached (the waistband; its targets start where it is, at rest). Fabric 0.15
/// kg/m² (each point `0.15 spacing²` kg); structural 20 N/m, shear 5 N/m, bending 0.5 N/m, each
/// spring with a 0.002 N s/m dashpot; `-ρ v` with ρ = 1e-5 N s/m; the paper's wind with α =
/// [`PAU_WIND_WEIGHT_FRACTION`] of a point's weight (blows the skirt onto the legs); contact
/// 200 N/m, 0.05 N s/m, friction 0.3, margin 5 mm. FB Euler at Δt = 1/1920 s (32 substeps of a
/// 60 Hz frame) for `spacing` ≥ 0.02 m; finer meshes have lighter points and stiffer modes, so
/// Δt shrinks with the spacing: `1 / (1920 ceil(0.02 / spacing))`. Use `columns * spacing`
/// ≥ 1.3 m (e.g. 64 x 24 at 0.02 m) so the skirt starts outside the hips.
pub fn pau_tube(columns: usize, rows: usize, spacing: f64) -> (Cloth, SimSettings, Vec<Capsule>) {
    let point_mass = FABRIC_AREAL_DENSITY * spacing * spacing;
    let mut cloth = fabric_tube(columns, rows, spacing, PAU_WAIST_Y);
    for i in 0..columns {
        cloth.attach(i as u32);
    }
    let refine = if spacing < 0.02 {
        (0.02 / spacing).ceil()
    } else {
        1.0
    };
    let settings = fabric_settings(
        1.0 / (1920.0 * refine),
        PAU_WIND_WEIGHT_FRACTION * point_mass * 9.81,
    );
    (cloth, settings, lower_body_capsules())
}

/// The 13 static capsules of [`pau_tube`]'s lower body (y up, z forward), m.
pub fn lower_body_capsules() -> Vec<Capsule> {
    let v = DVec3::new;
    let mut caps = vec![
        // waist and belly: horizontal across the body, pelvis below them
        Capsule::new(v(-0.06, 1.05, 0.0), v(0.06, 1.05, 0.0), 0.11),
        Capsule::new(v(-0.05, 0.98, 0.01), v(0.05, 0.98, 0.01), 0.12),
        Capsule::new(v(-0.07, 0.90, 0.0), v(0.07, 0.90, 0.0), 0.12),
    ];
    for side in [-1.0, 1.0] {
        let x = 0.09 * side;
        caps.extend([
            Capsule::new(v(x, 0.86, 0.0), v(x * 0.95, 0.70, 0.01), 0.085),
            Capsule::new(v(x * 0.95, 0.70, 0.01), v(x * 0.9, 0.54, 0.01), 0.07),
            Capsule::new(v(x * 0.9, 0.54, 0.01), v(x * 0.9, 0.48, 0.01), 0.055),
            Capsule::new(v(x * 0.9, 0.48, 0.0), v(x * 0.85, 0.10, -0.01), 0.05),
            Capsule::new(v(x * 0.85, 0.05, -0.02), v(x * 0.85, 0.04, 0.14), 0.04),
        ]);
    }
    caps
}

/// A scene of `hula-cad bench` by its command-line name.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum BenchScene {
    /// `sheet-swing` ([`sheet_swing`]).
    SheetSwing,
    /// `sheet-wind`: `sheet-swing` with the paper's wind ([`sheet_wind`]).
    SheetWind,
    /// `drape-capsules`: the sheet other simulators were timed on ([`drape_capsules`]).
    DrapeCapsules,
    /// `sheet-stiff`: `sheet-swing`'s grid in the default poly-cotton ([`sheet_stiff`]).
    SheetStiff,
    /// `pau-tube`: the pa'u tube at [`PAU_COLUMNS`] x [`PAU_ROWS`] points, [`PAU_SPACING`]
    /// apart, waist row attached and gathered onto a waistband, 13 capsules moving like hips
    /// and legs ([`moving_pau_tube`]).
    PauTube,
    /// `fold-drop`: a 1 m sheet of 41 x 41 points dropped flat onto a horizontal capsule,
    /// folding over it onto itself and the floor ([`fold_drop`]).
    FoldDrop,
    /// `twist-tube`: a tube whose end rings turn 360° against each other over 2 s
    /// ([`twist_tube`]).
    TwistTube,
}

impl BenchScene {
    /// Every scene `bench run` takes.
    pub const ALL: [BenchScene; 7] = [
        Self::SheetSwing,
        Self::SheetWind,
        Self::SheetStiff,
        Self::DrapeCapsules,
        Self::PauTube,
        Self::FoldDrop,
        Self::TwistTube,
    ];

    /// The command-line name: `sheet-swing`, `sheet-wind`, `sheet-stiff`, `drape-capsules`,
    /// `pau-tube`, `fold-drop`, `twist-tube`.
    pub fn name(self) -> &'static str {
        match self {
            Self::SheetSwing => "sheet-swing",
            Self::SheetWind => "sheet-wind",
            Self::SheetStiff => "sheet-stiff",
            Self::DrapeCapsules => "drape-capsules",
            Self::PauTube => "pau-tube",
            Self::FoldDrop => "fold-drop",
            Self::TwistTube => "twist-tube",
        }
    }

    /// Builds the scene; `grid` (points along x and along z) applies to `drape-capsules`
    /// (default 64 x 24) and is ignored by the others.
    pub fn build(self, grid: Option<(usize, usize)>) -> Scene {
        let still = |(cloth, settings, capsules), triangles| Scene {
            cloth,
            settings,
            capsules,
            motion: None,
            triangles,
        };
        let sheet = || grid_triangles(SHEET_SWING_N, SHEET_SWING_N);
        match self {
            Self::SheetSwing => {
                let (cloth, settings) = sheet_swing();
                still((cloth, settings, Vec::new()), sheet())
            }
            Self::SheetWind => {
                let (cloth, settings) = sheet_wind();
                still((cloth, settings, Vec::new()), sheet())
            }
            Self::SheetStiff => {
                let (cloth, settings) = sheet_stiff();
                still((cloth, settings, Vec::new()), sheet())
            }
            Self::DrapeCapsules => {
                let (nx, ny) = grid.unwrap_or((64, 24));
                still(drape_capsules(nx, ny), grid_triangles(nx, ny))
            }
            Self::PauTube => moving_pau_tube(),
            Self::FoldDrop => fold_drop(),
            Self::TwistTube => twist_tube(),
        }
    }
}

impl fmt::Display for BenchScene {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// A scene name that is not one of [`BenchScene::ALL`].
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct UnknownScene(pub String);

impl fmt::Display for UnknownScene {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let names: Vec<&str> = BenchScene::ALL.iter().map(|n| n.name()).collect();
        write!(
            f,
            "unknown scene '{}' (expected one of: {})",
            self.0,
            names.join(", ")
        )
    }
}

impl std::error::Error for UnknownScene {}

impl FromStr for BenchScene {
    type Err = UnknownScene;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Self::ALL
            .into_iter()
            .find(|n| n.name() == s)
            .ok_or_else(|| UnknownScene(s.to_string()))
    }
}

/// Columns around the pa'u-sized tube of [`moving_pau_tube`] (3.66 m of fabric at 2 cm).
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
/// Hip joint height of [`lower_body_capsules`], m.
const HIP_Y: f64 = 0.88;

/// A scene ready to run: cloth, settings, capsules at t = 0 and, for the moving body, the rest
/// pose the motion is applied to.
#[derive(Clone, Debug)]
pub struct Scene {
    /// The cloth at t = 0.
    pub cloth: Cloth,
    /// The scene's settings (a benchmark overrides integrator and Δt).
    pub settings: SimSettings,
    /// Capsules at t = 0.
    pub capsules: Vec<Capsule>,
    /// The cloth's triangles, two a grid cell (for the self-intersection count,
    /// [`crate::SelfIntersections`]).
    pub triangles: Vec<[u32; 3]>,
    /// For `pau-tube`: rest capsules and attached points' rest positions, moved each frame.
    pub motion: Option<BodyMotion>,
}

/// What moves in a scene, posed once a frame: for `pau-tube` a lower body that sways its hips
/// sideways and swings its legs, with the waist row of the skirt attached to the hips: drawn in
/// (smoothstep over 0.5 s) from the tube's radius onto a waistband of radius 0.2 m centred on
/// the hips; for `twist-tube` the two attached end rings turning against each other
/// ([`twist_tube`]).
#[derive(Clone, Debug)]
pub struct BodyMotion {
    rest_capsules: Vec<Capsule>,
    /// Attached point indices and their rest positions, m.
    waist: Vec<(u32, DVec3)>,
    /// Hip joint height, m.
    hip_y: f64,
    /// For `twist-tube`: the attached rings turn instead (no capsules, no sway).
    twist: Option<RingTwist>,
}

/// Two attached rings of a vertical tube turning about its axis (the y axis) against each
/// other: the points above `split_y` by `+rate t`, those below by `−rate t`, for `duration`
/// seconds, then still.
#[derive(Clone, Copy, Debug)]
struct RingTwist {
    split_y: f64,
    /// Angular speed of each ring, rad/s.
    rate: f64,
    /// How long the rings turn, s.
    duration: f64,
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

    /// Sets `capsules` and the waist targets of `cloth` (the ring targets of `twist-tube`) to
    /// the pose at time `t` (s).
    pub fn pose(&self, t: f64, cloth: &mut Cloth, capsules: &mut [Capsule]) {
        if let Some(tw) = self.twist {
            let turning = t < tw.duration;
            let tc = t.min(tw.duration);
            for &(i, p) in &self.waist {
                let sign = if p.y > tw.split_y { 1.0 } else { -1.0 };
                let (sn, cs) = (sign * tw.rate * tc).sin_cos();
                let x = DVec3::new(cs * p.x + sn * p.z, p.y, -sn * p.x + cs * p.z);
                let w = if turning { sign * tw.rate } else { 0.0 };
                // d/dt of the rotation about y: (z, 0, -x) times the angular speed
                cloth.set_target(i, x, DVec3::new(x.z, 0.0, -x.x) * w);
            }
            return;
        }
        for (k, (cap, rest)) in capsules.iter_mut().zip(&self.rest_capsules).enumerate() {
            // the lower body of `lower_body_capsules`: 0..3 torso, then 5 per leg (left x < 0
            // first)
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

/// The pa'u-sized tube ([`pau_tube`] at [`PAU_COLUMNS`] x [`PAU_ROWS`], [`PAU_SPACING`]) over
/// the moving lower body ([`BodyMotion`]), posed at t = 0.
pub fn moving_pau_tube() -> Scene {
    let (mut cloth, settings, capsules) = pau_tube(PAU_COLUMNS, PAU_ROWS, PAU_SPACING);
    let waist = (0..cloth.len())
        .filter(|&i| cloth.states()[i] == PointState::Attached)
        .map(|i| (i as u32, cloth.positions()[i]))
        .collect();
    let motion = BodyMotion {
        rest_capsules: capsules.clone(),
        waist,
        hip_y: HIP_Y,
        twist: None,
    };
    let mut capsules = capsules;
    motion.pose(0.0, &mut cloth, &mut capsules);
    Scene {
        cloth,
        settings,
        capsules,
        motion: Some(motion),
        triangles: tube_triangles(PAU_COLUMNS, PAU_ROWS),
    }
}

/// Points along each side of [`fold_drop`]'s sheet.
pub const FOLD_DROP_N: usize = 41;

/// `fold-drop`: a 1 m square sheet of 41 x 41 points (0.025 m apart), flat in the x-z plane at
/// y = 0.6 m, its centre 0.25 m along x beyond a horizontal capsule (axis along z at x = 0,
/// y = 0.4 m, radius 0.05 m, 1.2 m long), above a floor at y = 0 (a capsule of radius 50 m whose
/// top is at y = 0: 1 cm lower at the sheet's corners). It falls onto the bar, the long side
/// swings down past it and folds onto itself on the floor. Fabric 0.15 kg/m², structural
/// 20 N/m, shear 5 N/m, bending 0.5 N/m, each with a 0.002 N s/m dashpot; `-ρ v` with ρ =
/// 1e-5 N s/m; contact 200 N/m, 0.05 N s/m, friction 0.3, margin 5 mm; cloth-cloth contact on.
/// FB Euler at Δt = 1/1920 s.
pub fn fold_drop() -> Scene {
    let n = FOLD_DROP_N;
    let spacing = 1.0 / (n - 1) as f64;
    let cloth = Cloth::grid(
        n,
        n,
        DVec3::new(-0.25, 0.6, -0.5),
        DVec3::new(spacing, 0.0, 0.0),
        DVec3::new(0.0, 0.0, spacing),
        FABRIC_AREAL_DENSITY / (n * n) as f64,
        fabric_springs(),
    );
    let floor_r = 50.0;
    let capsules = vec![
        Capsule::new(DVec3::new(0.0, 0.4, -0.6), DVec3::new(0.0, 0.4, 0.6), 0.05),
        Capsule::new(
            DVec3::new(0.0, -floor_r, -1.0),
            DVec3::new(0.0, -floor_r, 1.0),
            floor_r,
        ),
    ];
    Scene {
        cloth,
        settings: contact_scene_settings(),
        capsules,
        triangles: grid_triangles(n, n),
        motion: None,
    }
}

/// Points around and rings along [`twist_tube`].
pub const TWIST_TUBE_COLUMNS: usize = 32;
/// Rings of [`twist_tube`].
pub const TWIST_TUBE_ROWS: usize = 26;

/// `twist-tube`: a vertical tube of 32 points around and 26 rings, 0.02 m apart both ways
/// (radius 0.102 m, from y = 1.0 m down to y = 0.5 m), its top and bottom rings attached; over
/// the first 2 s the top ring turns by +180° and the bottom ring by −180° about the axis (360°
/// against each other, at constant speed), then both stay. The tube wrings itself into a rope.
/// The fabric, damping and contact constants and the integrator are [`fold_drop`]'s.
pub fn twist_tube() -> Scene {
    let (cols, rows, spacing) = (TWIST_TUBE_COLUMNS, TWIST_TUBE_ROWS, 0.02);
    let mut cloth = fabric_tube(cols, rows, spacing, 1.0);
    let mut waist = Vec::new();
    for i in (0..cols).chain((rows - 1) * cols..rows * cols) {
        cloth.attach(i as u32);
        waist.push((i as u32, cloth.positions()[i]));
    }
    let motion = BodyMotion {
        rest_capsules: Vec::new(),
        waist,
        hip_y: 0.0,
        twist: Some(RingTwist {
            split_y: 0.75,
            rate: std::f64::consts::PI / 2.0,
            duration: 2.0,
        }),
    };
    let mut capsules = Vec::new();
    motion.pose(0.0, &mut cloth, &mut capsules);
    Scene {
        cloth,
        settings: contact_scene_settings(),
        capsules,
        triangles: tube_triangles(cols, rows),
        motion: Some(motion),
    }
}

/// The settings of the cloth-cloth contact scenes ([`fold_drop`], [`twist_tube`]).
fn contact_scene_settings() -> SimSettings {
    fabric_settings(1.0 / 1920.0, 0.0)
}

/// Areal density of the fabric of [`pau_tube`], [`fold_drop`] and [`twist_tube`], kg/m².
const FABRIC_AREAL_DENSITY: f64 = 0.15;

/// The springs of [`pau_tube`], [`fold_drop`] and [`twist_tube`] (and of the untangling
/// tests' sheets): structural 20 N/m, shear 5 N/m, bending 0.5 N/m, each with a 0.002 N s/m
/// dashpot.
pub fn fabric_springs() -> GridSprings {
    let sp = |k: f64| SpringParams {
        stiffness: k,
        damping: 0.002,
    };
    GridSprings {
        structural: sp(20.0),
        shear: sp(5.0),
        bending: sp(0.5),
    }
}

/// A vertical tube of that fabric centred on the y axis: `cols` points around (radius
/// `cols * spacing / (2π)`, point `i` at angle `2π i / cols` from +z towards +x), `rows` rings
/// `spacing` (m) apart from `top_y` (m) down, each point `0.15 spacing²` kg.
fn fabric_tube(cols: usize, rows: usize, spacing: f64, top_y: f64) -> Cloth {
    let radius = cols as f64 * spacing / TAU;
    Cloth::tube(
        cols,
        rows,
        |j, i| {
            let a = i as f64 / cols as f64 * TAU;
            DVec3::new(
                radius * a.sin(),
                top_y - j as f64 * spacing,
                radius * a.cos(),
            )
        },
        FABRIC_AREAL_DENSITY * spacing * spacing,
        fabric_springs(),
    )
}

/// The settings of the fabric scenes: FB Euler at `dt` (s), gravity, `-ρ v` with ρ = 1e-5 N s/m,
/// the paper's wind of amplitude `wind` (N a point), contact 200 N/m, 0.05 N s/m, friction 0.3,
/// margin 5 mm.
fn fabric_settings(dt: f64, wind: f64) -> SimSettings {
    SimSettings {
        integrator: Integrator::FbEuler,
        dt,
        gravity: DVec3::new(0.0, -9.81, 0.0),
        air_damping: 1e-5,
        wind: WindSettings { amplitude: wind },
        contact: ContactSettings {
            stiffness: 200.0,
            damping: 0.05,
            friction: 0.3,
            margin: 0.005,
        },
        ..SimSettings::default()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cloth::PointState;

    #[test]
    fn sheet_swing_matches_the_spec() {
        let (c, s) = sheet_swing();
        assert_eq!(c.len(), 289);
        assert_eq!(c.pos[5 * 17 + 3], DVec3::new(3.0 / 16.0, 0.0, 5.0 / 16.0));
        assert_eq!(c.state[0], PointState::Pinned);
        assert_eq!(c.state[16], PointState::Pinned);
        assert_eq!(
            c.state.iter().filter(|s| **s == PointState::Pinned).count(),
            2
        );
        assert!((c.total_mass() - 0.2).abs() < 1e-14);
        assert_eq!(s.air_damping, 0.001);
        assert_eq!(s.wind.amplitude, 0.0);
        assert!(c.springs.iter().all(|s| s.damping == 0.0));
        assert_eq!(sheet_wind().1.wind.amplitude, 0.002);
    }

    #[test]
    fn sheet_stiff_is_sheet_swing_in_poly_cotton() {
        let (c, s) = sheet_stiff();
        let (swing, swing_settings) = sheet_swing();
        assert_eq!(c.positions(), swing.positions());
        assert_eq!(c.states(), swing.states());
        assert_eq!(c.spring_kinds(), swing.spring_kinds());
        assert!((c.total_mass() - 0.110).abs() < 1e-14);
        assert_eq!(s.dt, 1e-5);
        assert_eq!(s.integrator, Integrator::Rk4);
        assert_eq!(s.air_damping, swing_settings.air_damping);
        assert_eq!(s.gravity, swing_settings.gravity);
        // the documented constants: G = 1.2 gf/(cm deg) = 67.43 N/m, c = 18.5 mm,
        // k_b = 9 B c^2 / h^4, structural E - G - 4 k_b
        let g = sheet_stiff_springs(SHEET_STIFF_SPACING);
        assert!((g.shear.stiffness - 67.4256).abs() < 1e-3, "{g:?}");
        let b: f64 = 0.07 * 9.80665e-5;
        let cb = (b / (0.110 * 9.81)).cbrt();
        assert!((cb - 0.018526).abs() < 1e-5, "{cb}");
        let kb = 9.0 * b * cb * cb / SHEET_STIFF_SPACING.powi(4);
        assert!((g.bending.stiffness - kb).abs() < 1e-15 && (kb - 1.390e-3).abs() < 1e-6);
        assert!((g.structural.stiffness - (12_000.0 - 67.4256 - 4.0 * kb)).abs() < 1e-3);
        assert_eq!(g.structural.damping, g.structural.stiffness * 2.0e-5);
        let kinds = c.spring_kinds();
        for (sp, kind) in c.springs().iter().zip(kinds) {
            let want = match kind {
                crate::cloth::SpringKind::Structural => g.structural,
                crate::cloth::SpringKind::Shear => g.shear,
                _ => g.bending,
            };
            assert_eq!((sp.stiffness, sp.damping), (want.stiffness, want.damping));
        }
        assert_eq!(BenchScene::SheetStiff.build(None).cloth, c);
    }

    #[test]
    fn drape_capsules_matches_the_spec() {
        let (c, s, caps) = drape_capsules(64, 24);
        assert_eq!(c.len(), 64 * 24);
        assert_eq!(caps.len(), 13);
        assert_eq!(
            c.state.iter().filter(|s| **s == PointState::Pinned).count(),
            64
        );
        let lx = 6.3;
        assert!((caps[0].radius - 0.15).abs() < 1e-12);
        let centre = (caps[12].a + caps[12].b) * 0.5;
        let ly = 2.3;
        assert!((centre - DVec3::new(12.5 / 13.0 * lx, 4.0 - 0.55 * ly, 0.35)).length() < 1e-12);
        assert!(((caps[3].b - caps[3].a).length() - 1.0).abs() < 1e-12);
        assert!(
            c.springs
                .iter()
                .all(|s| s.stiffness == 1000.0 && s.damping == 1.0)
        );
        assert_eq!((s.contact.stiffness, s.contact.damping), (1.0e4, 10.0));
        assert_eq!(s.dt, 1.0 / 1920.0);
    }

    #[test]
    fn every_bench_scene_has_triangles_over_its_points_and_starts_uncrossed() {
        let mut counter = crate::SelfIntersections::new();
        for scene in BenchScene::ALL {
            let s = scene.build(Some((12, 6)));
            let cells = match scene {
                BenchScene::SheetSwing | BenchScene::SheetWind | BenchScene::SheetStiff => 16 * 16,
                BenchScene::DrapeCapsules => 11 * 5,
                BenchScene::PauTube => PAU_COLUMNS * (PAU_ROWS - 1),
                BenchScene::FoldDrop => (FOLD_DROP_N - 1) * (FOLD_DROP_N - 1),
                BenchScene::TwistTube => TWIST_TUBE_COLUMNS * (TWIST_TUBE_ROWS - 1),
            };
            assert_eq!(s.triangles.len(), 2 * cells, "{scene}");
            let n = s.cloth.len() as u32;
            assert!(s.triangles.iter().flatten().all(|&i| i < n), "{scene}");
            assert_eq!(
                counter.count(s.cloth.positions(), &s.triangles),
                0,
                "{scene}"
            );
        }
    }

    #[test]
    fn pau_tube_starts_outside_the_body() {
        let (c, s, caps) = pau_tube(64, 24, 0.02);
        assert_eq!(caps.len(), 13);
        assert_eq!(c.len(), 64 * 24);
        assert_eq!(
            crate::diagnostics::max_penetration(&c, &caps, s.contact.margin),
            0.0
        );
        assert_eq!(
            c.state
                .iter()
                .filter(|s| **s == PointState::Attached)
                .count(),
            64
        );
    }
}

#[cfg(test)]
mod pau_tests {
    use super::*;
    use crate::{Solver, diagnostics};

    #[test]
    fn fine_pau_tube_is_stable_at_its_own_step() {
        let (mut cloth, settings, caps) = pau_tube(128, 40, 0.01);
        assert_eq!(settings.dt, 1.0 / 3840.0);
        let mut s = Solver::new(settings, &cloth);
        for _ in 0..15 {
            assert!(s.advance(&mut cloth, &caps, 1.0 / 60.0).finite);
        }
        assert!(diagnostics::max_stretch_ratio(&cloth) < 1.3);
    }

    #[test]
    fn pau_tube_hangs_on_the_body_without_passing_through() {
        let (mut cloth, settings, caps) = pau_tube(64, 24, 0.02);
        let mut s = Solver::new(settings, &cloth);
        let mut deepest = 0.0f64;
        let mut touched = 0usize;
        for _ in 0..90 {
            let r = s.advance(&mut cloth, &caps, 1.0 / 60.0);
            assert!(r.finite);
            deepest = deepest.max(r.max_penetration_m);
            let margin = settings.contact.margin + 0.002;
            touched = touched.max(
                cloth
                    .pos
                    .iter()
                    .filter(|p| caps.iter().any(|c| c.signed_distance(**p).0 < margin))
                    .count(),
            );
        }
        let stretch = diagnostics::max_stretch_ratio(&cloth);
        let hem_y = cloth.pos[23 * 64].y;
        println!(
            "pau: deepest {deepest:e} m, {touched} points touching, stretch {stretch}, hem at y = {hem_y}"
        );
        assert!(touched > 20, "the wind should blow the skirt onto the legs");
        assert!(deepest < 0.005, "deepest {deepest} m");
        assert!(stretch < 1.3, "stretch {stretch}");
    }
}

#[cfg(test)]
mod bench_scene_tests {
    use super::*;

    #[test]
    fn names_parse_and_unknown_is_refused_with_the_names() {
        for n in BenchScene::ALL {
            assert_eq!(n.name().parse::<BenchScene>().unwrap(), n);
        }
        let e = "skirt".parse::<BenchScene>().unwrap_err();
        assert_eq!(e, UnknownScene("skirt".to_string()));
        assert!(e.to_string().contains("unknown scene 'skirt'"));
        assert!(e.to_string().contains("drape-capsules"));
    }

    #[test]
    fn body_motion_velocity_is_the_derivative_of_the_pose() {
        let mut s = moving_pau_tube();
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
        let fd = (c2.target_positions()[5] - s.cloth.target_positions()[5]) / h;
        assert!(
            (fd - s.cloth.target_velocities()[5]).length() < 1e-4,
            "{fd} vs {}",
            s.cloth.target_velocities()[5]
        );
        m.pose(2.0, &mut s.cloth, &mut c0);
        let p = s.cloth.target_positions()[7];
        let sway = SWAY_AMPLITUDE * (TAU * SWAY_HZ * 2.0).sin();
        assert!((((p.x - sway).powi(2) + p.z * p.z).sqrt() - WAISTBAND_RADIUS).abs() < 1e-12);
    }
}
