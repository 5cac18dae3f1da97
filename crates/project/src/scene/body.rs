//! The dancer: the avatar, its fitted capsules (the paper's 13 on the lower body, then feet,
//! trunk, arms and hands) with their fit quality, and the dance player, and where the skirt's
//! waist sits on this body (the measurements pattern needs, taken from the avatar itself).

use super::SceneError;
use anim::Player;
use anim::{HumanoidRole, PoseMotion, Transform};
use body_capsules::{Avatar, CapsuleSet, FitParams, FitQuality, FitVerdict, SkinnedPose};
use cloth_core::Capsule;
use glam::{DMat4, DVec3, Mat4, Vec3};
use pattern::{BodyMeasurements, WaistBody};

/// Avatar + capsules + dance, posed at any time.
#[derive(Clone, Debug)]
pub struct Dancer {
    /// The avatar (skeleton, roles, skinned mesh).
    pub avatar: Avatar,
    /// The capsules bound to its joints.
    pub capsules: CapsuleSet,
    /// How well they stand for the skin, in the rest pose.
    pub fit: FitQuality,
    /// The dance.
    pub player: Player,
    /// Pose at the last [`Dancer::pose_at`], world matrices and their derivatives.
    pub motion: PoseMotion,
    /// Rest-pose locals, turned to the dance's heading ([`Dancer::rest_turn`]), for the
    /// blend-in from rest during the drape.
    rest_local: Vec<Transform>,
    /// The turn of that rest pose from the avatar's own (a rotation about the vertical through
    /// the stance centre; identity for a dance facing the front).
    rest_turn: DMat4,
    /// The hips joint.
    hips_joint: usize,
    /// Inverse of the hips joint's rest world matrix (f64).
    hips_rest_inv: DMat4,
    /// Hips joint position at rest, world, m.
    hips_rest_pos: DVec3,
}

/// Where the skirt sits: the body in pattern's terms and the map from pattern's body frame to
/// the avatar's world.
#[derive(Clone, Copy, Debug)]
pub struct WaistFit {
    /// Waist and hip ellipses, heights above the floor, hips origin (body frame).
    pub body: WaistBody,
    /// Body frame → world offset, m (the body axis at x, z of the hips; the floor's height).
    pub offset: DVec3,
}

impl Dancer {
    /// Fits capsules to `avatar` and prepares `player`; the pose is the dance at time 0.
    /// `heading` (rad, positive to the left) is the direction the dance faces
    /// ([`anim::DanceSpec::heading_deg`]): the rest pose the drape starts from is turned with
    /// it, so the skirt is built and draped on a body that already faces that way.
    pub fn new(avatar: Avatar, player: Player, heading: f32) -> Result<Dancer, SceneError> {
        let roles = avatar.humanoid_roles().map_err(SceneError::Avatar)?;
        let hips_joint = roles.get(HumanoidRole::Hips).ok_or_else(|| {
            SceneError::Avatar(body_capsules::AvatarError::NotHumanoid(
                "no hips joint".into(),
            ))
        })?;
        let capsules =
            CapsuleSet::fit(&avatar, &FitParams::default()).map_err(SceneError::Avatar)?;
        let fit = body_capsules::fit_quality(&avatar, &capsules).map_err(SceneError::Avatar)?;
        let motion = PoseMotion::rest(&avatar.skeleton);
        let hips_rest = motion.world[hips_joint].as_dmat4();
        let (rest_local, rest_turn) = if heading == 0.0 {
            (avatar.skeleton.rest_locals(), DMat4::IDENTITY)
        } else {
            let rig = anim::HulaRig::new(&avatar.skeleton, roles)?;
            let mut pose = anim::Pose::rest(&avatar.skeleton);
            rig.rest_facing(&avatar.skeleton, heading, &mut pose);
            (pose.local, rig.heading_turn(heading).as_dmat4())
        };
        let mut d = Dancer {
            hips_rest_inv: hips_rest.inverse(),
            hips_rest_pos: hips_rest.w_axis.truncate(),
            avatar,
            capsules,
            fit,
            player,
            motion,
            rest_local,
            rest_turn,
            hips_joint,
        };
        d.pose_at(0.0, 1.0);
        Ok(d)
    }

    /// The verdict on the capsules' fit to this avatar's skin ([`FitVerdict::of_fit`]).
    pub fn fit_verdict(&self) -> FitVerdict {
        FitVerdict::of_fit(self.fit.max_poke_out_m, self.fit.mean_m)
    }

    /// The turn (scene space) of the rest pose the skirt is built on, from the avatar's own
    /// rest pose: the dance's heading about the stance centre.
    pub fn rest_turn(&self) -> DMat4 {
        self.rest_turn
    }

    /// Poses the dancer at dance time `t` (s). `weight` < 1 blends from the rest pose towards
    /// the dance (used while draping): 0 is the rest pose.
    pub fn pose_at(&mut self, t: f64, weight: f32) {
        self.player.seek(t as f32);
        self.player.sample(&self.avatar.skeleton, &mut self.motion);
        if weight < 1.0 {
            for (l, r) in self.motion.local.iter_mut().zip(&self.rest_local) {
                *l = r.blend(l, weight.max(0.0));
            }
            self.motion.update_world(&self.avatar.skeleton);
        }
    }

    /// The posed capsules of the current pose into `out` (velocities from the pose motion).
    pub fn capsules_into(&self, out: &mut Vec<Capsule>) {
        self.capsules.posed_into(&self.motion, out);
    }

    /// The hips transform for the skirt's ring targets: maps hips-local ring points (relative
    /// to the rest hips, body axes) to world: `J(t) · J_rest⁻¹ · T(hips_rest)`.
    pub fn hips_matrix(&self) -> DMat4 {
        let j: Mat4 = self.motion.world[self.hips_joint];
        j.as_dmat4() * self.hips_rest_inv * DMat4::from_translation(self.hips_rest_pos)
    }

    /// Skins the avatar mesh for the current pose into `out` (no allocation after the first).
    pub fn skin_into(&self, out: &mut SkinnedPose) {
        self.avatar.skin_world(&self.motion.world, out);
    }

    /// The body in pattern's terms, measured on the avatar at rest: heights of knee and ankle
    /// from its joints, of hips and waist from the widest and narrowest girths of the trunk
    /// (convex hull of a thin slice: what a tape measure follows). `girths` (waist, hip; m)
    /// replace the measured girths when the avatar was built from measurements.
    pub fn waist_fit(&self, girths: Option<(f64, f64)>) -> Result<WaistFit, SceneError> {
        fit_waist(&self.avatar, girths)
    }
}

/// Turns `a` about the vertical through the middle of its feet so that it faces the Front
/// view (`+Z`), whichever way it was modelled ([`anim::RoleMap::facing`]: the hips' lateral
/// axis and the toes): its skeleton's roots and its rest skin. Returns the turn (rad, positive
/// to the left); an avatar already facing the front (within 1e-4 rad), or one without the
/// humanoid roles, is left as it is (0).
pub fn face_front(a: &mut Avatar) -> f32 {
    let Ok(roles) = a.humanoid_roles() else {
        return 0.0;
    };
    let facing = roles.facing_angle(&a.skeleton);
    if facing.abs() < 1e-4 {
        return 0.0;
    }
    let rest = a.skeleton.rest_world();
    let feet: Vec<Vec3> = [HumanoidRole::LeftFoot, HumanoidRole::RightFoot]
        .iter()
        .filter_map(|&r| roles.get(r))
        .map(|j| rest[j].w_axis.truncate())
        .collect();
    let mut c = feet.iter().copied().sum::<Vec3>() / feet.len().max(1) as f32;
    c.y = 0.0;
    let m = Mat4::from_translation(c) * Mat4::from_rotation_y(-facing) * Mat4::from_translation(-c);
    a.skeleton.transform_roots(m);
    for p in &mut a.rest_positions {
        *p = m.transform_point3(*p);
    }
    for n in &mut a.rest_normals {
        *n = m.transform_vector3(*n);
    }
    -facing
}

/// [`Dancer::waist_fit`] on a bare avatar (no capsules, no dance): the waist and hip girths and
/// heights measured on the avatar's rest mesh; `girths` (waist, hip circumference, m), when
/// given, replace the measured girths (a parametric avatar's own measurements).
pub fn fit_waist(a: &Avatar, girths: Option<(f64, f64)>) -> Result<WaistFit, SceneError> {
    {
        let sk = &a.skeleton;
        let roles = &a.roles;
        let rest = PoseMotion::rest(sk);
        let joint_pos = |r: HumanoidRole| -> Result<DVec3, SceneError> {
            let j = roles.get(r).ok_or_else(|| {
                SceneError::Avatar(body_capsules::AvatarError::NotHumanoid(format!(
                    "no {} joint",
                    r.as_str()
                )))
            })?;
            Ok(rest.world[j].w_axis.truncate().as_dvec3())
        };
        let hips = joint_pos(HumanoidRole::Hips)?;
        let knee = 0.5
            * (joint_pos(HumanoidRole::LeftLowerLeg)? + joint_pos(HumanoidRole::RightLowerLeg)?);
        let ankle =
            0.5 * (joint_pos(HumanoidRole::LeftFoot)? + joint_pos(HumanoidRole::RightFoot)?);
        let upper_leg = 0.5
            * (joint_pos(HumanoidRole::LeftUpperLeg)? + joint_pos(HumanoidRole::RightUpperLeg)?);
        let floor = a
            .rest_positions
            .iter()
            .map(|p| p.y as f64)
            .fold(f64::INFINITY, f64::min);
        if !floor.is_finite() || hips.y <= knee.y || knee.y <= ankle.y {
            return Err(SceneError::Avatar(body_capsules::AvatarError::NotHumanoid(
                "the avatar is not standing upright (Y up, hips above knees above ankles)".into(),
            )));
        }
        // Trunk vertices: not on an arm (arms hang beside the hips in an A pose).
        let arm_roots: Vec<usize> = [HumanoidRole::LeftUpperArm, HumanoidRole::RightUpperArm]
            .iter()
            .filter_map(|r| roles.get(*r))
            .collect();
        let on_arm: Vec<bool> = (0..sk.len())
            .map(|j| arm_roots.iter().any(|&r| r == j || sk.is_ancestor(r, j)))
            .collect();
        let trunk: Vec<[f64; 3]> = (0..a.rest_positions.len())
            .filter(|&v| !on_arm[a.mesh.dominant_joint(v)])
            .map(|v| a.rest_positions[v].as_dvec3().to_array())
            .collect();
        let girth = |y: f64| hull_girth(&trunk, y, 0.01);
        // Hip: the fullest girth between the hip joints and a little above the hips joint.
        let hip_lo = upper_leg.y - 0.05;
        let hip_hi = hips.y + 0.08;
        let (hip_y, hip_c) = scan(hip_lo, hip_hi, 24, &girth, |a, b| a > b);
        // Waist: the narrowest girth above the hips, up to a third of the way to the neck or
        // 0.35 m, whichever comes first.
        let top = roles
            .get(HumanoidRole::Neck)
            .map(|j| rest.world[j].w_axis.y as f64)
            .unwrap_or(hips.y + 0.6);
        let waist_hi = (hips.y + (top - hips.y) / 3.0).min(hips.y + 0.35);
        let (waist_y, waist_c) = scan(hips.y + 0.02, waist_hi, 24, &girth, |a, b| a < b && a > 0.0);
        let (waist_c, hip_c) = girths.unwrap_or((waist_c, hip_c));
        if !(waist_c > 0.1 && hip_c > 0.1 && waist_y > hip_y) {
            return Err(SceneError::Avatar(body_capsules::AvatarError::NoMesh(
                format!(
                    "could not measure waist and hips on the avatar (waist {waist_c:.3} m at {waist_y:.3} m, hip {hip_c:.3} m at {hip_y:.3} m)"
                ),
            )));
        }
        let m = BodyMeasurements {
            waist_circumference_m: waist_c,
            hip_circumference_m: hip_c.max(waist_c),
            waist_height_m: waist_y - floor,
            hip_height_m: hip_y - floor,
            knee_height_m: knee.y - floor,
            ankle_height_m: (ankle.y - floor).max(0.01),
        };
        let mut body = WaistBody::from_measurements(m);
        body.hips_origin = DVec3::new(0.0, hips.y - floor, 0.0);
        Ok(WaistFit {
            body,
            offset: DVec3::new(hips.x, floor, hips.z),
        })
    }
}

/// The extreme of `f` over `n + 1` samples of [lo, hi]: (where, value); `better(a, b)` says
/// whether a beats b.
fn scan(
    lo: f64,
    hi: f64,
    n: usize,
    f: &dyn Fn(f64) -> f64,
    better: impl Fn(f64, f64) -> bool,
) -> (f64, f64) {
    let mut best = (lo, f(lo));
    for k in 1..=n {
        let y = lo + (hi - lo) * k as f64 / n as f64;
        let v = f(y);
        if better(v, best.1) || best.1 <= 0.0 {
            best = (y, v);
        }
    }
    best
}

/// Perimeter of the convex hull (in x-z) of the points within `half` of height `y`, m; 0 when
/// fewer than three points.
pub fn hull_girth(points: &[[f64; 3]], y: f64, half: f64) -> f64 {
    let pts: Vec<(f64, f64)> = points
        .iter()
        .filter(|p| (p[1] - y).abs() <= half)
        .map(|p| (p[0], p[2]))
        .collect();
    body_capsules::hull_perimeter(pts)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hull_girth_of_a_circle_is_its_circumference() {
        let pts: Vec<[f64; 3]> = (0..400)
            .map(|k| {
                let a = k as f64 / 400.0 * std::f64::consts::TAU;
                // a ring of radius 0.15 with interior points that must not count
                let r = if k % 3 == 0 { 0.07 } else { 0.15 };
                [r * a.cos(), 1.0 + 0.001 * (k % 5) as f64, r * a.sin()]
            })
            .collect();
        let g = hull_girth(&pts, 1.0, 0.01);
        assert!((g - std::f64::consts::TAU * 0.15).abs() < 1e-3, "{g}");
        assert_eq!(hull_girth(&pts, 2.0, 0.01), 0.0);
    }
}
