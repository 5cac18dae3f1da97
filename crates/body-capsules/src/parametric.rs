//! The parametric dancer: a skeleton with Mixamo joint names and a smooth skinned mesh built
//! from [`Measurements`].
//!
//! Y up, facing +Z, metres, feet on y = 0, the character's left on +X, arms in an A pose
//! (45° below horizontal). Every joint's rest rotation is the identity, so joint axes are the
//! world axes at rest. The body is an implicit surface (see [`crate::shape`]): lofted torso,
//! legs, feet, neck, head and arms whose cross-sections have the girths of the measurements,
//! blended by a smooth minimum at the hips, shoulders and neck, meshed by surface nets and
//! skinned with weights that blend smoothly across every joint along a limb. Below the crotch
//! the legs are two volumes, each skinned to its own leg only. The hands (palm, four fingers,
//! thumb) and the toes are shapes of their own, meshed on a finer grid so that fingers and toes
//! stand apart, and added to the body's mesh as closed surfaces reaching into the wrist and the
//! ball of the foot (no finger or toe joints: a hand moves with the hand joint, the toes with
//! the toe joint).

use glam::{DVec3, Vec3};

use crate::measurements::Measurements;
use crate::mesher::{TriMesh, project_to_surface, surface_nets};
use crate::shape::{BodyShape, Loft, Station, girth_station};

/// The joints of the generated skeleton, in skin order (index = position in this list).
pub const JOINT_NAMES: [&str; 22] = [
    "mixamorig:Hips",
    "mixamorig:Spine",
    "mixamorig:Spine1",
    "mixamorig:Spine2",
    "mixamorig:Neck",
    "mixamorig:Head",
    "mixamorig:LeftShoulder",
    "mixamorig:LeftArm",
    "mixamorig:LeftForeArm",
    "mixamorig:LeftHand",
    "mixamorig:RightShoulder",
    "mixamorig:RightArm",
    "mixamorig:RightForeArm",
    "mixamorig:RightHand",
    "mixamorig:LeftUpLeg",
    "mixamorig:LeftLeg",
    "mixamorig:LeftFoot",
    "mixamorig:LeftToeBase",
    "mixamorig:RightUpLeg",
    "mixamorig:RightLeg",
    "mixamorig:RightFoot",
    "mixamorig:RightToeBase",
];

const HIPS: usize = 0;
const SPINE: usize = 1;
const SPINE1: usize = 2;
const SPINE2: usize = 3;
const NECK: usize = 4;
const HEAD: usize = 5;
const L_SHOULDER: usize = 6;
const L_ARM: usize = 7;
const L_FOREARM: usize = 8;
const L_HAND: usize = 9;
const R_SHOULDER: usize = 10;
const L_UPLEG: usize = 14;
const L_FOOT: usize = 16;

/// Parent of each joint of [`JOINT_NAMES`].
pub const JOINT_PARENTS: [Option<usize>; 22] = [
    None,
    Some(HIPS),
    Some(SPINE),
    Some(SPINE1),
    Some(SPINE2),
    Some(NECK),
    Some(SPINE2),
    Some(6),
    Some(7),
    Some(8),
    Some(SPINE2),
    Some(10),
    Some(11),
    Some(12),
    Some(HIPS),
    Some(14),
    Some(15),
    Some(16),
    Some(HIPS),
    Some(18),
    Some(19),
    Some(20),
];

/// Offset from a left-side joint index to its right-side twin.
fn mirror_joint(j: usize) -> usize {
    match j {
        6..=9 => j + 4,
        14..=17 => j + 4,
        _ => j,
    }
}

/// Base colour of the default avatar's skin (linear RGBA, a medium warm tan).
pub const SKIN_COLOUR: [f32; 4] = [0.55, 0.30, 0.18, 1.0];

/// How a body part's vertices are shared among joints along the part's axis: joint `joints[k]`
/// from boundary `bounds[k-1]` to `bounds[k]` (axis parameters), blended over `blend[k]` on
/// either side of each boundary (axis parameter units).
#[derive(Clone, Debug)]
struct Chain {
    joints: Vec<usize>,
    bounds: Vec<f64>,
    blend: Vec<f64>,
}

impl Chain {
    fn single(j: usize) -> Self {
        Self {
            joints: vec![j],
            bounds: vec![],
            blend: vec![],
        }
    }
    fn weights(&self, t: f64, out: &mut Vec<(usize, f64)>) {
        let n = self.joints.len();
        let s = |k: usize| -> f64 {
            // Share already past boundary k-1 (k >= 1).
            let d = self.blend[k - 1].max(1e-9);
            smoothstep(-d, d, t - self.bounds[k - 1])
        };
        let mut total = 0.0;
        let start = out.len();
        for k in 0..n {
            let on = if k == 0 { 1.0 } else { s(k) };
            let off = if k + 1 < n { 1.0 - s(k + 1) } else { 1.0 };
            let w = on * off;
            if w > 1e-6 {
                out.push((self.joints[k], w));
                total += w;
            }
        }
        for o in &mut out[start..] {
            o.1 /= total;
        }
    }
}

fn smoothstep(e0: f64, e1: f64, x: f64) -> f64 {
    let t = ((x - e0) / (e1 - e0)).clamp(0.0, 1.0);
    t * t * (3.0 - 2.0 * t)
}

fn lerp(a: f64, b: f64, t: f64) -> f64 {
    a + (b - a) * t
}

/// The body plan: joint positions, the implicit shape and how each part is skinned.
#[derive(Clone, Debug)]
pub struct BodyPlan {
    /// Rest (= bind) position of every joint of [`JOINT_NAMES`] (m).
    pub joints: Vec<DVec3>,
    /// The implicit body.
    pub shape: BodyShape,
    chains: Vec<Chain>,
    /// Side of each part: +1 left, -1 right, 0 centre.
    sides: Vec<f64>,
    /// Which part index is the torso (for the shoulder weights).
    shoulder: ShoulderRule,
    /// The hands and the toes, meshed apart from the body on a finer grid.
    extremities: Vec<Extremity>,
    /// Length scale (height / 1.63 m).
    scale: f64,
}

#[derive(Clone, Copy, Debug)]
struct ShoulderRule {
    torso: usize,
    x0: f64,
    x1: f64,
    y0: f64,
    y1: f64,
}

/// Heights, lengths and radii of the body derived from the measurements (m, Y up, facing +Z):
/// what the joints and every part of the plan are laid out from.
struct Landmarks {
    /// Height.
    h: f64,
    /// Length scale (height / 1.63 m).
    s: f64,
    inseam: f64,
    /// Height above the crotch.
    upper: f64,
    ankle_y: f64,
    knee_y: f64,
    hip_joint_y: f64,
    hip_level: f64,
    hips_y: f64,
    waist_y: f64,
    bust_y: f64,
    spine_y: f64,
    spine1_y: f64,
    shoulder_y: f64,
    neck_y: f64,
    chin_y: f64,
    head_y: f64,
    /// Leg line: half-distance between the legs at the crotch (`x_c`) and at the ankle (`x_a`).
    x_c: f64,
    x_a: f64,
    foot_len: f64,
    foot_w: f64,
    heel_z: f64,
    toe_joint_z: f64,
    /// Arm angle below horizontal (rad, the A pose).
    arm_angle: f64,
    r_upper: f64,
    /// The left shoulder (arm) joint.
    shoulder_joint: DVec3,
    upper_len: f64,
    fore_len: f64,
    hand_len: f64,
    r_neck: f64,
    /// The cross-section at hip level (its `a` sizes the buttocks).
    hip_st: Station,
}

impl Landmarks {
    fn new(m: &Measurements) -> Self {
        let h = m.height;
        let s = h / 1.63;
        let inseam = m.inseam;
        let upper = h - inseam;
        let tau = std::f64::consts::TAU;
        // Heights (m).
        let ankle_y = 0.042 * h;
        let knee_y = ankle_y + (inseam - ankle_y) * 0.56;
        let hip_joint_y = inseam + 0.055 * h;
        let hip_level = inseam + 0.05 * h;
        let hips_y = inseam + 0.075 * h;
        let waist_y = inseam + 0.295 * upper;
        let bust_y = inseam + 0.48 * upper;
        let spine_y = waist_y - 0.02 * upper;
        let spine1_y = lerp(waist_y, bust_y, 0.5);
        let shoulder_y = inseam + 0.665 * upper;
        let neck_y = inseam + 0.705 * upper;
        let chin_y = inseam + 0.755 * upper;
        let head_y = chin_y + 0.01 * h;
        // Leg line through the crotch-level thigh centre and the ankle. The thighs' centres
        // stand a little more than a thigh radius off the mid-plane, so the legs are two
        // volumes below the crotch (a gap of about a fifth of the thigh radius each side).
        let r_thigh = m.thigh / tau;
        let r_ankle = m.ankle / tau;
        let x_c = 1.12 * r_thigh;
        let x_a = 1.45 * r_ankle;
        // Foot.
        let foot_len = 0.148 * h;
        let foot_w = 0.056 * h;
        let heel_z = -0.040 * h;
        let toe_joint_z = heel_z + 0.72 * foot_len;
        // Arms: A pose, 45° below horizontal.
        let arm_angle = 45f64.to_radians();
        let r_upper = m.upper_arm / tau;
        let shoulder_joint = DVec3::new(
            0.5 * m.shoulder_width - 0.017 * h,
            shoulder_y - 0.022 * h,
            -0.004 * h,
        );
        let upper_len = 0.54 * m.arm_length;
        let fore_len = 0.44 * m.arm_length;
        let hand_len = 0.105 * h;
        Landmarks {
            h,
            s,
            inseam,
            upper,
            ankle_y,
            knee_y,
            hip_joint_y,
            hip_level,
            hips_y,
            waist_y,
            bust_y,
            spine_y,
            spine1_y,
            shoulder_y,
            neck_y,
            chin_y,
            head_y,
            x_c,
            x_a,
            foot_len,
            foot_w,
            heel_z,
            toe_joint_z,
            arm_angle,
            r_upper,
            shoulder_joint,
            upper_len,
            fore_len,
            hand_len,
            r_neck: m.neck / tau,
            hip_st: girth_station(0.0, 0.97 * m.hip, 0.62, 0.68, 2.2),
        }
    }

    /// Distance of the left leg's axis from the centre at height `y` (m).
    fn leg_x(&self, y: f64) -> f64 {
        self.x_a + (self.x_c - self.x_a) * (y - self.ankle_y) / (self.inseam - self.ankle_y)
    }

    /// Unit direction of the arm on `side` (+1 left, -1 right), shoulder to hand.
    fn arm_dir(&self, side: f64) -> DVec3 {
        let th = self.arm_angle;
        DVec3::new(side * th.cos(), -th.sin(), 0.0)
    }

    /// Unit width direction of the arm on `side`: perpendicular to it, pointing up and out.
    fn arm_up_out(&self, side: f64) -> DVec3 {
        let th = self.arm_angle;
        DVec3::new(side * th.sin(), th.cos(), 0.0)
    }

    /// The shoulder joint on `side`.
    fn shoulder_on(&self, side: f64) -> DVec3 {
        let sj = self.shoulder_joint;
        DVec3::new(side * sj.x, sj.y, sj.z)
    }
}

/// `left` on the left side (`side` > 0), `right` on the right.
fn sided<T>(side: f64, left: T, right: T) -> T {
    if side > 0.0 { left } else { right }
}

/// Rest positions of the joints of [`JOINT_NAMES`]: the centre line, then the left limbs and
/// their mirror images.
fn joint_positions(l: &Landmarks) -> Vec<DVec3> {
    let h = l.h;
    let dir_l = l.arm_dir(1.0);
    let elbow = l.shoulder_joint + dir_l * l.upper_len;
    let wrist = elbow + dir_l * l.fore_len;
    let mut joints = vec![DVec3::ZERO; JOINT_NAMES.len()];
    joints[HIPS] = DVec3::new(0.0, l.hips_y, 0.0);
    joints[SPINE] = DVec3::new(0.0, l.spine_y, 0.0);
    joints[SPINE1] = DVec3::new(0.0, l.spine1_y, 0.0);
    joints[SPINE2] = DVec3::new(0.0, l.bust_y, 0.0);
    joints[NECK] = DVec3::new(0.0, l.neck_y, -0.008 * h);
    joints[HEAD] = DVec3::new(0.0, l.head_y, -0.002 * h);
    joints[L_SHOULDER] = DVec3::new(0.025 * h, l.shoulder_y - 0.025 * h, -0.004 * h);
    joints[L_ARM] = l.shoulder_joint;
    joints[L_FOREARM] = elbow;
    joints[L_HAND] = wrist;
    joints[L_UPLEG] = DVec3::new(l.leg_x(l.hip_joint_y), l.hip_joint_y, 0.0);
    joints[L_UPLEG + 1] = DVec3::new(l.leg_x(l.knee_y), l.knee_y, 0.0);
    joints[L_FOOT] = DVec3::new(l.x_a, l.ankle_y, 0.0);
    joints[L_FOOT + 1] = DVec3::new(l.x_a + 0.006 * h, 0.018 * h, l.toe_joint_z);
    for j in [
        L_SHOULDER,
        L_ARM,
        L_FOREARM,
        L_HAND,
        L_UPLEG,
        L_UPLEG + 1,
        L_FOOT,
        L_FOOT + 1,
    ] {
        let p = joints[j];
        joints[mirror_joint(j)] = DVec3::new(-p.x, p.y, p.z);
    }
    joints
}

/// The parts laid out so far, in blend order: each loft with how its vertices are skinned, its
/// blend radius with the parts before it (m) and its side (+1 left, -1 right, 0 centre).
#[derive(Default)]
struct PartList {
    parts: Vec<Loft>,
    blend: Vec<f64>,
    chains: Vec<Chain>,
    sides: Vec<f64>,
}

impl PartList {
    /// Adds a part; returns its index.
    fn push(&mut self, loft: Loft, chain: Chain, blend: f64, side: f64) -> usize {
        self.parts.push(loft);
        self.chains.push(chain);
        self.blend.push(blend);
        self.sides.push(side);
        self.parts.len() - 1
    }
}

/// Torso: vertical, crotch to neck base; skinned along the spine.
fn torso(l: &Landmarks, m: &Measurements) -> (Loft, Chain) {
    let (h, s, inseam, upper) = (l.h, l.s, l.inseam, l.upper);
    let hip_st = l.hip_st;
    let a_hip = hip_st.a;
    let y0 = inseam - 0.012 * h;
    let y1 = l.neck_y + 0.015 * upper;
    let ty = |y: f64| (y - y0) / (y1 - y0);
    let high_hip_y = lerp(l.hip_level, l.waist_y, 0.45);
    let underbust_y = lerp(l.waist_y, l.bust_y, 0.6);
    let armpit_y = l.shoulder_y - 0.075 * upper;
    let r_neck = l.r_neck;
    let a_sh = 0.42 * m.shoulder_width;
    let torso_st = vec![
        Station::ellipse(0.0, 0.30 * a_hip, 0.22 * a_hip, 0.30 * a_hip).offset(0.0, -0.05 * a_hip),
        Station {
            t: ty(inseam + 0.012 * h),
            ..girth_station(0.0, 0.86 * m.hip, 0.58, 0.80, 2.1)
        }
        .offset(0.0, -0.02 * a_hip),
        Station {
            t: ty(l.hip_level),
            ..hip_st
        }
        .offset(0.0, -0.02 * a_hip),
        Station {
            t: ty(high_hip_y),
            ..girth_station(0.0, lerp(m.hip, m.waist, 0.45), 0.64, 0.70, 2.2)
        },
        Station {
            t: ty(l.waist_y),
            ..girth_station(0.0, m.waist, 0.68, 0.60, 2.2)
        },
        Station {
            t: ty(underbust_y),
            ..girth_station(0.0, m.waist + 0.55 * (m.bust - m.waist), 0.68, 0.60, 2.3)
        },
        Station {
            t: ty(l.bust_y),
            ..girth_station(0.0, m.bust, 0.80, 0.58, 2.3)
        },
        Station {
            t: ty(armpit_y),
            ..girth_station(0.0, 0.95 * m.bust, 0.68, 0.60, 2.3)
        },
        Station::ellipse(
            ty(l.shoulder_y - 0.015 * upper),
            a_sh,
            0.5 * a_sh,
            0.55 * a_sh,
        )
        .with_n(2.3),
        Station::ellipse(
            ty(l.neck_y - 0.01 * upper),
            1.6 * r_neck,
            1.1 * r_neck,
            1.2 * r_neck,
        )
        .offset(0.0, -0.15 * r_neck),
        Station::ellipse(1.0, 1.05 * r_neck, 1.0 * r_neck, 1.0 * r_neck).offset(0.0, -0.2 * r_neck),
    ];
    let torso = Loft::new(
        DVec3::new(0.0, y0, 0.0),
        DVec3::new(0.0, y1, 0.0),
        DVec3::X,
        &torso_st,
    );
    let tb = |d: f64| d / (y1 - y0);
    let chain = Chain {
        joints: vec![HIPS, SPINE, SPINE1, SPINE2, NECK],
        bounds: vec![ty(l.spine_y), ty(l.spine1_y), ty(l.bust_y), ty(l.neck_y)],
        blend: vec![tb(0.05 * s), tb(0.05 * s), tb(0.05 * s), tb(0.02 * s)],
    };
    (torso, chain)
}

/// Buttock on `side`: a rounded bulge on the back of the pelvis (the two leave the cleft
/// between them); carried by the hips.
fn buttock(l: &Landmarks, side: f64) -> Loft {
    let (h, inseam, hip_level) = (l.h, l.inseam, l.hip_level);
    let a_hip = l.hip_st.a;
    let gy0 = inseam - 0.01 * h;
    let gy1 = hip_level + 0.07 * h;
    let tg = |y: f64| (y - gy0) / (gy1 - gy0);
    let (ga, gb) = (0.40 * a_hip, 0.34 * a_hip);
    let gz = -(0.80 * a_hip - gb);
    let gx = side * 0.42 * a_hip;
    let st = vec![
        Station::ellipse(0.0, 0.35 * ga, 0.35 * gb, 0.35 * gb),
        Station::ellipse(tg(inseam + 0.012 * h), 0.85 * ga, 0.85 * gb, 0.85 * gb),
        Station::ellipse(tg(hip_level - 0.005 * h), ga, gb, gb),
        Station::ellipse(tg(hip_level + 0.035 * h), 0.8 * ga, 0.7 * gb, 0.7 * gb),
        Station::ellipse(1.0, 0.3 * ga, 0.25 * gb, 0.25 * gb),
    ];
    Loft::new(
        DVec3::new(gx, gy0, gz),
        DVec3::new(gx, gy1, gz),
        DVec3::X,
        &st,
    )
}

/// Leg on `side`: one loft along the hip-ankle line, skinned to thigh, shin and foot.
fn leg(l: &Landmarks, m: &Measurements, side: f64) -> (Loft, Chain) {
    let (h, s, inseam, knee_y, ankle_y) = (l.h, l.s, l.inseam, l.knee_y, l.ankle_y);
    let ys = l.hip_joint_y + 0.02 * h;
    let ye = ankle_y - 0.02 * h;
    let start = DVec3::new(side * l.leg_x(ys), ys, 0.0);
    let end = DVec3::new(side * l.leg_x(ye), ye, 0.0);
    let tl = |y: f64| (ys - y) / (ys - ye);
    let calf_y = knee_y - 0.08 * h;
    let g = |y: f64, girth: f64, rf: f64, rb: f64| Station {
        t: tl(y),
        ..girth_station(0.0, girth, rf, rb, 2.0)
    };
    let calf = g(calf_y, m.calf, 0.85, 1.2);
    let st = vec![
        g(ys, 0.80 * m.thigh, 1.0, 1.0),
        g(inseam + 0.03 * h, 0.95 * m.thigh, 1.0, 1.05),
        g(inseam - 0.01 * h, m.thigh, 1.0, 1.05),
        g(
            0.5 * (inseam + knee_y),
            lerp(m.thigh, m.knee, 0.42),
            1.0,
            1.0,
        ),
        g(knee_y + 0.05 * h, 1.03 * m.knee, 0.95, 0.95),
        g(knee_y, m.knee, 0.93, 0.90),
        g(knee_y - 0.035 * h, 0.93 * m.calf, 0.9, 1.05),
        calf.offset(0.0, -0.08 * calf.a),
        g(
            ankle_y + 0.45 * (calf_y - ankle_y),
            lerp(m.ankle, m.calf, 0.55),
            0.9,
            1.1,
        ),
        g(ankle_y + 0.045 * h, m.ankle, 0.95, 1.0),
        g(ankle_y + 0.01 * h, 1.1 * m.ankle, 1.0, 1.0),
        g(ye, 1.0 * m.ankle, 1.0, 1.0),
    ];
    let leg = Loft::new(start, end, DVec3::X, &st);
    let len = leg.length();
    let j0 = sided(side, L_UPLEG, mirror_joint(L_UPLEG));
    let chain = Chain {
        joints: vec![j0, j0 + 1, j0 + 2],
        bounds: vec![tl(knee_y), tl(ankle_y)],
        blend: vec![0.045 * s / len, 0.015 * s / len],
    };
    (leg, chain)
}

/// Foot on `side`: heel to the ball of the foot along +z (the toes are a shape of their own,
/// [`toes`]), flat sole at y = 0, the instep rising to the ankle; skinned to foot and toes.
fn foot(l: &Landmarks, side: f64) -> (Loft, Chain) {
    let (h, s, foot_w) = (l.h, l.s, l.foot_w);
    // the loft ends under the toes' middle; stations are placed in fractions of the foot length
    let reach = 0.82;
    let xa = side * l.x_a;
    let start = DVec3::new(xa, 0.0, l.heel_z);
    let end = DVec3::new(
        xa + side * 0.008 * h * reach,
        0.0,
        l.heel_z + reach * l.foot_len,
    );
    let bottom = -0.006 * h;
    let st_at = |f: f64, half_w: f64, top: f64| {
        let c = 0.5 * (top + bottom);
        let b = 0.5 * (top - bottom);
        Station::ellipse(f / reach, half_w, b, b)
            .with_n(2.4)
            .offset(0.0, c)
    };
    let st = vec![
        st_at(0.0, 0.20 * foot_w, 0.030 * h),
        st_at(0.06, 0.34 * foot_w, 0.045 * h),
        st_at(0.20, 0.38 * foot_w, 0.056 * h),
        st_at(0.42, 0.42 * foot_w, 0.046 * h),
        st_at(0.70, 0.50 * foot_w, 0.030 * h),
        st_at(0.76, 0.46 * foot_w, 0.023 * h),
        st_at(0.80, 0.34 * foot_w, 0.015 * h),
        st_at(reach, 0.18 * foot_w, 0.008 * h),
    ];
    // u = -x makes v = u × w point up (+y).
    let foot = Loft::new(start, end, -DVec3::X, &st).with_cut_y(0.0);
    let j0 = sided(side, L_FOOT, mirror_joint(L_FOOT));
    let tj = (l.toe_joint_z - l.heel_z) / (reach * l.foot_len);
    let chain = Chain {
        joints: vec![j0, j0 + 1],
        bounds: vec![tj],
        blend: vec![0.02 * s / (reach * l.foot_len)],
    };
    (foot, chain)
}

/// Neck: shoulders to under the chin, skinned to neck and head.
fn neck(l: &Landmarks, m: &Measurements) -> (Loft, Chain) {
    let neck_start = DVec3::new(0.0, l.shoulder_y - 0.03 * l.upper, -0.1 * l.r_neck);
    let neck_end = DVec3::new(0.0, l.chin_y + 0.035 * l.h, -0.25 * l.r_neck);
    let neck = Loft::new(
        neck_start,
        neck_end,
        DVec3::X,
        &[
            Station {
                t: 0.0,
                ..girth_station(0.0, 1.1 * m.neck, 1.0, 1.0, 2.0)
            },
            Station {
                t: 0.5,
                ..girth_station(0.0, m.neck, 1.0, 1.0, 2.0)
            },
            Station {
                t: 1.0,
                ..girth_station(0.0, 0.97 * m.neck, 1.0, 1.0, 2.0)
            },
        ],
    );
    let nl = neck.length();
    let chain = Chain {
        joints: vec![NECK, HEAD],
        bounds: vec![(l.head_y - neck_start.y) / (neck_end.y - neck_start.y)],
        blend: vec![0.02 * l.s / nl],
    };
    (neck, chain)
}

/// The head's largest cross-section: half width `a`, half depth `bf` (m).
fn head_section(m: &Measurements) -> Station {
    girth_station(0.0, m.head, 1.22, 1.22, 2.0)
}

/// Depth of the head's axis in front of the body's centre line (m).
fn head_z(m: &Measurements) -> f64 {
    0.2 * head_section(m).bf
}

/// Head: chin to crown.
fn head(l: &Landmarks, m: &Measurements) -> Loft {
    let head_st = head_section(m);
    let (ha, hb) = (head_st.a, head_st.bf);
    let head_z = head_z(m);
    let hy0 = l.chin_y - 0.012 * l.h;
    let head_stations: Vec<Station> = [
        (0.0, 0.30, 0.40, 0.15, 0.50),
        (0.10, 0.60, 0.78, 0.50, 0.22),
        (0.30, 0.86, 0.95, 0.85, 0.06),
        (0.55, 1.0, 1.0, 1.0, 0.0),
        (0.68, 1.0, 1.0, 1.0, 0.0),
        (0.85, 0.86, 0.86, 0.90, -0.04),
        (0.95, 0.56, 0.55, 0.60, -0.04),
        (1.0, 0.18, 0.18, 0.22, -0.04),
    ]
    .iter()
    .map(|&(t, fa, ff, fb, fc)| Station::ellipse(t, fa * ha, ff * hb, fb * hb).offset(0.0, fc * hb))
    .collect();
    Loft::new(
        DVec3::new(0.0, hy0, head_z),
        DVec3::new(0.0, l.h, head_z),
        DVec3::X,
        &head_stations,
    )
}

/// Arm on `side`: from behind the shoulder joint to the wrist, skinned to upper arm, forearm
/// and hand.
fn arm(l: &Landmarks, m: &Measurements, side: f64) -> (Loft, Chain) {
    let (s, r_upper, upper_len, fore_len) = (l.s, l.r_upper, l.upper_len, l.fore_len);
    let dir = l.arm_dir(side);
    let sj = l.shoulder_on(side);
    let back = 0.9 * r_upper;
    let start = sj - dir * back;
    let total = back + upper_len + fore_len;
    let end = sj + dir * (upper_len + fore_len);
    let td = |d: f64| d / total;
    let g = |d: f64, girth: f64, r: f64| Station {
        t: td(d),
        ..girth_station(0.0, girth, r, r, 2.0)
    };
    let st = vec![
        Station::ellipse(0.0, 0.7 * r_upper, 0.7 * r_upper, 0.7 * r_upper),
        g(back, 1.12 * m.upper_arm, 1.0),
        g(back + 0.25 * upper_len, 1.08 * m.upper_arm, 1.0),
        g(back + 0.55 * upper_len, m.upper_arm, 1.0),
        g(back + upper_len, 0.82 * m.upper_arm, 1.0),
        g(back + upper_len + 0.25 * fore_len, 0.86 * m.upper_arm, 1.1),
        g(total - 0.02 * s, 1.05 * m.wrist, 1.35),
        g(total, m.wrist, 1.35),
    ];
    let arm = Loft::new(start, end, l.arm_up_out(side), &st);
    let j0 = sided(side, L_ARM, mirror_joint(L_ARM));
    let chain = Chain {
        joints: vec![j0, j0 + 1, j0 + 2],
        bounds: vec![td(back + upper_len), td(total)],
        blend: vec![0.04 * s / total, 0.015 * s / total],
    };
    (arm, chain)
}

/// The fingers of a hand from the thumb side (index, middle, ring, little): offset of the base
/// across the palm (fraction of the palm's half width, + towards the thumb), length (fraction
/// of the hand length) and spread from the hand's line (rad, + towards the thumb).
const FINGERS: [(f64, f64, f64); 4] = [
    (0.68, 0.40, 0.06),
    (0.22, 0.44, 0.0),
    (-0.23, 0.41, -0.05),
    (-0.66, 0.33, -0.11),
];

/// Hand on `side`: palm, four fingers and a thumb, from inside the wrist along the arm's line;
/// the palm faces the body (-u, the A pose), the thumb points forward (+z). A shape of its own,
/// meshed on a finer grid than the body (see [`FINE_CELL_FRACTION`]) so that the fingers stand
/// apart; its first station matches the arm's wrist so the two meet without a step.
fn hand(l: &Landmarks, m: &Measurements, side: f64) -> BodyShape {
    let (h, s) = (l.h, l.s);
    let d = l.arm_dir(side);
    let u = l.arm_up_out(side);
    let fwd = DVec3::Z;
    let wr = l.shoulder_on(side) + d * (l.upper_len + l.fore_len);
    let wrist = girth_station(0.0, m.wrist, 1.35, 1.35, 2.0);
    let palm_len = 0.53 * l.hand_len;
    let back = 0.02 * h;
    let (pa, pb) = (0.0095 * h, 0.026 * h);
    let tp = |x: f64| (x + back) / (back + palm_len);
    // Loft's v = u × w: across the palm, towards the thumb on the right hand, away on the left.
    let v_sign = u.cross(d).dot(fwd).signum();
    let palm_st = vec![
        Station::ellipse(0.0, wrist.a, wrist.bf, wrist.bb),
        Station::ellipse(tp(0.0), 1.02 * wrist.a, 1.03 * wrist.bf, 1.03 * wrist.bb),
        Station::ellipse(tp(0.35 * palm_len), 1.05 * pa, 0.92 * pb, 0.92 * pb)
            .with_n(2.4)
            .offset(0.0, v_sign * 0.1 * pb),
        Station::ellipse(tp(0.8 * palm_len), pa, pb, pb).with_n(2.6),
        Station::ellipse(tp(0.93 * palm_len), 0.85 * pa, 0.96 * pb, 0.96 * pb).with_n(2.6),
        Station::ellipse(1.0, 0.45 * pa, 0.8 * pb, 0.8 * pb).with_n(2.6),
    ];
    let mut parts = vec![Loft::new(wr - d * back, wr + d * palm_len, u, &palm_st)];
    let finger = |base: DVec3, dir: DVec3, len: f64, r: f64| {
        let st: Vec<Station> = [
            (0.0, 1.0),
            (0.45, 0.93),
            (0.8, 0.86),
            (0.92, 0.72),
            (1.0, 0.35),
        ]
        .iter()
        .map(|&(t, f)| Station::ellipse(t, 0.9 * f * r, f * r, f * r))
        .collect();
        Loft::new(base, base + dir * len, u, &st)
    };
    let r_finger = 0.0056 * h;
    for (across, len, spread) in FINGERS {
        let base = wr + d * (palm_len - 0.02 * h) + fwd * (across * pb);
        let dir = (d * spread.cos() + fwd * spread.sin() - u * 0.08).normalize();
        parts.push(finger(base, dir, len * l.hand_len + 0.02 * h, r_finger));
    }
    // Thumb: from the palm's thumb side near the wrist, forward, along and a little palmwards.
    let thumb_base = wr + d * (0.18 * palm_len) + fwd * (0.55 * pb) - u * (0.3 * pa);
    let thumb_dir = (d * 0.72 + fwd * 0.6 - u * 0.35).normalize();
    parts.push(finger(
        thumb_base,
        thumb_dir,
        0.44 * l.hand_len,
        1.2 * r_finger,
    ));
    let n = parts.len();
    let mut blend = vec![0.003 * s; n];
    blend[0] = 0.0;
    // the thumb's root blends wider into the ball of the thumb
    blend[n - 1] = 0.008 * s;
    BodyShape {
        parts,
        blend,
        side: vec![0.0; n],
    }
}

/// Grid cell of the hands' and toes' meshes as a fraction of the body's ([`CELL_PER_HEIGHT`]):
/// fine enough for a few cells across a finger and one in the gap between two.
pub const FINE_CELL_FRACTION: f64 = 1.0 / 3.0;

/// A hand or the toes of a foot: a shape meshed apart from the body on a finer grid, and the
/// body part (arm, foot) whose skinning chain carries it.
#[derive(Clone, Debug)]
struct Extremity {
    shape: BodyShape,
    part: usize,
}

/// The toes of a foot from the big toe out: offset across the foot from its axis (fraction of
/// the foot's width, + outwards), length beyond the ball (fraction of the foot length) and
/// radius (fraction of the height; a toe is 0.8 of it wide and 0.9 of it high). Neighbours
/// stand 0.05 foot widths apart, a few fine cells, so that the toes are meshed apart.
const TOES: [(f64, f64, f64); 5] = [
    (-0.32, 0.29, 0.0078),
    (-0.084, 0.27, 0.0052),
    (0.11, 0.245, 0.0049),
    (0.296, 0.215, 0.0046),
    (0.473, 0.18, 0.0043),
];

/// The toes on `side`: five rounded lofts along +z from inside the ball of the foot, their
/// soles flat on the ground; meshed like the hands.
fn toes(l: &Landmarks, side: f64) -> BodyShape {
    let (h, s) = (l.h, l.s);
    let ball_z = l.heel_z + 0.70 * l.foot_len;
    let x0 = side * (l.x_a + 0.006 * h);
    let mut parts = Vec::with_capacity(TOES.len());
    for (across, len, r) in TOES {
        let r = r * h;
        let x = x0 + side * across * l.foot_w;
        let start = DVec3::new(x, r, ball_z);
        let end = DVec3::new(
            x + side * 0.04 * len * l.foot_len,
            0.85 * r,
            ball_z + len * l.foot_len,
        );
        let st: Vec<Station> = [
            (0.0, 1.0),
            (0.5, 0.95),
            (0.8, 0.88),
            (0.93, 0.7),
            (1.0, 0.3),
        ]
        .iter()
        .map(|&(t, f)| Station::ellipse(t, 0.8 * f * r, 0.9 * f * r, 0.9 * f * r))
        .collect();
        // u = -x makes v = u × w point up (+y), as for the foot.
        parts.push(Loft::new(start, end, -DVec3::X, &st).with_cut_y(0.0));
    }
    let n = parts.len();
    let mut blend = vec![0.0015 * s; n];
    blend[0] = 0.0;
    BodyShape {
        parts,
        blend,
        side: vec![0.0; n],
    }
}

/// Nose (so the face reads as a face).
fn nose(l: &Landmarks, m: &Measurements) -> Loft {
    let (h, s) = (l.h, l.s);
    let nose_y = 0.928 * h;
    let face_z = head_z(m) + head_section(m).bf * 0.93;
    Loft::new(
        DVec3::new(0.0, nose_y + 0.012 * s, face_z - 0.01 * s),
        DVec3::new(0.0, nose_y - 0.004 * s, face_z + 0.018 * s),
        DVec3::X,
        &[
            Station::ellipse(0.0, 0.006 * s, 0.006 * s, 0.006 * s),
            Station::ellipse(0.7, 0.009 * s, 0.008 * s, 0.008 * s),
            Station::ellipse(1.0, 0.004 * s, 0.004 * s, 0.004 * s),
        ],
    )
}

impl BodyPlan {
    /// Lays out the skeleton and the shape for `m` (assumed validated): the joints, then the
    /// parts in blend order (torso, buttocks, legs, feet, neck, head, arms with hands, nose).
    pub fn new(m: &Measurements) -> Self {
        let l = Landmarks::new(m);
        let s = l.s;
        let mut parts = PartList::default();
        let (loft, chain) = torso(&l, m);
        let torso_idx = parts.push(loft, chain, 0.0, 0.0);
        for side in [1.0, -1.0] {
            parts.push(buttock(&l, side), Chain::single(HIPS), 0.03 * s, 0.0);
        }
        for side in [1.0, -1.0] {
            let (loft, chain) = leg(&l, m, side);
            parts.push(loft, chain, 0.035 * s, side);
        }
        let mut extremities = Vec::with_capacity(4);
        for side in [1.0, -1.0] {
            let (loft, chain) = foot(&l, side);
            let part = parts.push(loft, chain, 0.02 * s, side);
            extremities.push(Extremity {
                shape: toes(&l, side),
                part,
            });
        }
        let (loft, chain) = neck(&l, m);
        parts.push(loft, chain, 0.02 * s, 0.0);
        parts.push(head(&l, m), Chain::single(HEAD), 0.02 * s, 0.0);
        for side in [1.0, -1.0] {
            let (loft, chain) = arm(&l, m, side);
            let part = parts.push(loft, chain, 0.025 * s, side);
            extremities.push(Extremity {
                shape: hand(&l, m, side),
                part,
            });
        }
        parts.push(nose(&l, m), Chain::single(HEAD), 0.006 * s, 0.0);
        let shoulder = ShoulderRule {
            torso: torso_idx,
            x0: 0.18 * m.shoulder_width,
            x1: 0.42 * m.shoulder_width,
            y0: l.bust_y,
            y1: l.shoulder_y - 0.01 * l.h,
        };
        let PartList {
            parts,
            blend,
            chains,
            sides,
        } = parts;
        BodyPlan {
            joints: joint_positions(&l),
            shape: BodyShape {
                parts,
                blend,
                side: sides.clone(),
            },
            chains,
            sides,
            shoulder,
            extremities,
            scale: s,
        }
    }

    /// Skin weights of a vertex of extremity `k`: its part's chain at the vertex's place along
    /// the part (a hand: the hand joint beyond the wrist, blending into the forearm before it;
    /// toes: the toe joint).
    fn extremity_weights(
        &self,
        k: usize,
        p: DVec3,
        scratch: &mut Vec<(usize, f64)>,
    ) -> [(usize, f64); 4] {
        let part = self.extremities[k].part;
        scratch.clear();
        self.chains[part].weights(self.shape.parts[part].param(p), scratch);
        scratch.sort_by(|a, b| b.1.total_cmp(&a.1));
        let mut out = [(0usize, 0f64); 4];
        for (o, w) in out.iter_mut().zip(scratch.iter()) {
            *o = *w;
        }
        let total: f64 = out.iter().map(|o| o.1).sum();
        out.map(|(j, w)| (j, w / total))
    }

    /// Skin weights of the surface point `p`: up to four (joint, weight) pairs summing to 1.
    fn skin_weights(
        &self,
        p: DVec3,
        fields: &mut [f64],
        scratch: &mut Vec<(usize, f64)>,
    ) -> [(usize, f64); 4] {
        let s = self.scale;
        self.shape.part_fields(p, 0.1 * s, fields);
        let fmin = fields.iter().cloned().fold(f64::INFINITY, f64::min);
        let sigma = 0.012 * s;
        let mut acc = [0f64; JOINT_NAMES.len()];
        for (i, &f) in fields.iter().enumerate() {
            let d = f - fmin;
            if d > 5.0 * sigma {
                continue;
            }
            let side = self.sides[i];
            let mask = if side == 0.0 {
                1.0
            } else {
                smoothstep(-0.015 * s, 0.015 * s, side * p.x)
            };
            let m = (-d / sigma).exp() * mask;
            if m < 1e-4 {
                continue;
            }
            scratch.clear();
            let t = self.shape.parts[i].param(p);
            self.chains[i].weights(t, scratch);
            for &(j, w) in scratch.iter() {
                let mut w = w * m;
                if i == self.shoulder.torso && (j == SPINE2 || j == SPINE1) {
                    let r = &self.shoulder;
                    let f = smoothstep(r.x0, r.x1, p.x.abs()) * smoothstep(r.y0, r.y1, p.y);
                    let sh = if p.x >= 0.0 { L_SHOULDER } else { R_SHOULDER };
                    acc[sh] += w * f;
                    w *= 1.0 - f;
                }
                acc[j] += w;
            }
        }
        // Keep the four largest and normalise.
        let mut best = [(0usize, 0f64); 4];
        for (j, &w) in acc.iter().enumerate() {
            if w > best[3].1 {
                best[3] = (j, w);
                best.sort_by(|a, b| b.1.total_cmp(&a.1));
            }
        }
        let total: f64 = best.iter().map(|b| b.1).sum();
        if total <= 0.0 {
            return [(HIPS, 1.0), (0, 0.0), (0, 0.0), (0, 0.0)];
        }
        best.map(|(j, w)| (j, w / total))
    }
}

/// A generated avatar before it is written to glTF: joints, mesh and skin weights.
#[derive(Clone, Debug)]
pub struct GeneratedAvatar {
    /// The measurements it was built from.
    pub measurements: Measurements,
    /// Rest position of each joint of [`JOINT_NAMES`] (m).
    pub joint_positions: Vec<Vec3>,
    /// Vertex positions (m).
    pub positions: Vec<Vec3>,
    /// Unit vertex normals.
    pub normals: Vec<Vec3>,
    /// Up to four joint indices per vertex.
    pub joints: Vec<[u16; 4]>,
    /// Their weights (sum 1).
    pub weights: Vec<[f32; 4]>,
    /// Triangle list (counter-clockwise from outside).
    pub indices: Vec<u32>,
}

/// Grid cell of the mesher as a fraction of the height (about 1 cm for an adult).
pub const CELL_PER_HEIGHT: f64 = 1.0 / 170.0;

/// Builds the avatar for `m`: lays out the plan, meshes the shape and computes skin weights.
pub fn generate(m: &Measurements) -> GeneratedAvatar {
    let plan = BodyPlan::new(m);
    let cell = CELL_PER_HEIGHT * m.height;
    let (lo, hi) = plan.shape.bbox();
    let pad = DVec3::splat(2.0 * cell);
    let field = |p: DVec3| plan.shape.field(p);
    let mut mesh: TriMesh = surface_nets(&field, lo - pad, hi + pad, cell);
    project_to_surface(&mut mesh, &field, cell);
    let mut fields = vec![0.0; plan.shape.parts.len()];
    let mut scratch = Vec::new();
    let mut joints = Vec::with_capacity(mesh.positions.len());
    let mut weights = Vec::with_capacity(mesh.positions.len());
    for p in &mesh.positions {
        let w = plan.skin_weights(*p, &mut fields, &mut scratch);
        joints.push(w.map(|(j, _)| j as u16));
        weights.push(w.map(|(_, w)| w as f32));
    }
    // The hands and toes: closed meshes of their own, reaching into the forearm's end and the
    // ball of the foot.
    let fine = FINE_CELL_FRACTION * cell;
    for (k, ext) in plan.extremities.iter().enumerate() {
        let (lo, hi) = ext.shape.bbox();
        let pad = DVec3::splat(2.0 * fine);
        let field = |p: DVec3| ext.shape.field(p);
        let mut part = surface_nets(&field, lo - pad, hi + pad, fine);
        project_to_surface(&mut part, &field, fine);
        let first = mesh.positions.len() as u32;
        for p in &part.positions {
            let w = plan.extremity_weights(k, *p, &mut scratch);
            joints.push(w.map(|(j, _)| j as u16));
            weights.push(w.map(|(_, w)| w as f32));
        }
        mesh.positions.extend_from_slice(&part.positions);
        mesh.normals.extend_from_slice(&part.normals);
        mesh.triangles
            .extend(part.triangles.iter().map(|t| t.map(|i| i + first)));
    }
    GeneratedAvatar {
        measurements: *m,
        joint_positions: plan.joints.iter().map(|p| p.as_vec3()).collect(),
        positions: mesh.positions.iter().map(|p| p.as_vec3()).collect(),
        normals: mesh.normals.iter().map(|n| n.as_vec3()).collect(),
        joints,
        weights,
        indices: mesh.triangles.iter().flatten().copied().collect(),
    }
}
