//! Humanoid roles: which joint is the hips, the left knee, the right hand... found first from
//! common naming schemes (Mixamo `mixamorig:LeftUpLeg`, VRM `leftUpperLeg`, Rigify `thigh.L`,
//! `LeftThigh`, `UpperLeg_L`, RobotExpressive `UpperLegL`, VRoid `J_Bip_L_UpperLeg`...), then
//! from the skeleton's shape in its rest pose (legs are the two longest chains down from the
//! hips, left/right from the sign of x; works on unnamed joints).
//!
//! Conventions: scene space is Y up; the avatar's left is +x (a glTF character faces +z).

use glam::Vec3;
use serde::{Deserialize, Serialize};

use crate::error::AnimError;
use crate::skeleton::Skeleton;

/// A humanoid role a joint can play.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
#[allow(missing_docs)]
pub enum HumanoidRole {
    Hips,
    Spine,
    Chest,
    Neck,
    Head,
    LeftUpperLeg,
    LeftLowerLeg,
    LeftFoot,
    LeftToes,
    LeftUpperArm,
    LeftLowerArm,
    LeftHand,
    RightUpperLeg,
    RightLowerLeg,
    RightFoot,
    RightToes,
    RightUpperArm,
    RightLowerArm,
    RightHand,
}

impl HumanoidRole {
    /// Every role, in report order.
    pub const ALL: [HumanoidRole; 19] = [
        HumanoidRole::Hips,
        HumanoidRole::Spine,
        HumanoidRole::Chest,
        HumanoidRole::Neck,
        HumanoidRole::Head,
        HumanoidRole::LeftUpperLeg,
        HumanoidRole::LeftLowerLeg,
        HumanoidRole::LeftFoot,
        HumanoidRole::LeftToes,
        HumanoidRole::LeftUpperArm,
        HumanoidRole::LeftLowerArm,
        HumanoidRole::LeftHand,
        HumanoidRole::RightUpperLeg,
        HumanoidRole::RightLowerLeg,
        HumanoidRole::RightFoot,
        HumanoidRole::RightToes,
        HumanoidRole::RightUpperArm,
        HumanoidRole::RightLowerArm,
        HumanoidRole::RightHand,
    ];

    /// Roles a skeleton must have to be danced (the lower body that carries the pa'u).
    pub const REQUIRED: [HumanoidRole; 7] = [
        HumanoidRole::Hips,
        HumanoidRole::LeftUpperLeg,
        HumanoidRole::LeftLowerLeg,
        HumanoidRole::LeftFoot,
        HumanoidRole::RightUpperLeg,
        HumanoidRole::RightLowerLeg,
        HumanoidRole::RightFoot,
    ];

    /// The snake_case name used in reports and JSON (`hips`, `left_upper_leg`...).
    pub fn as_str(self) -> &'static str {
        match self {
            HumanoidRole::Hips => "hips",
            HumanoidRole::Spine => "spine",
            HumanoidRole::Chest => "chest",
            HumanoidRole::Neck => "neck",
            HumanoidRole::Head => "head",
            HumanoidRole::LeftUpperLeg => "left_upper_leg",
            HumanoidRole::LeftLowerLeg => "left_lower_leg",
            HumanoidRole::LeftFoot => "left_foot",
            HumanoidRole::LeftToes => "left_toes",
            HumanoidRole::LeftUpperArm => "left_upper_arm",
            HumanoidRole::LeftLowerArm => "left_lower_arm",
            HumanoidRole::LeftHand => "left_hand",
            HumanoidRole::RightUpperLeg => "right_upper_leg",
            HumanoidRole::RightLowerLeg => "right_lower_leg",
            HumanoidRole::RightFoot => "right_foot",
            HumanoidRole::RightToes => "right_toes",
            HumanoidRole::RightUpperArm => "right_upper_arm",
            HumanoidRole::RightLowerArm => "right_lower_arm",
            HumanoidRole::RightHand => "right_hand",
        }
    }

    /// Parses [`HumanoidRole::as_str`] names.
    pub fn parse(s: &str) -> Option<HumanoidRole> {
        Self::ALL.iter().copied().find(|r| r.as_str() == s)
    }

    fn index(self) -> usize {
        Self::ALL.iter().position(|&r| r == self).unwrap_or(0)
    }

    /// The same role on the other side (itself for centre roles).
    pub fn mirrored(self) -> HumanoidRole {
        use HumanoidRole::*;
        match self {
            LeftUpperLeg => RightUpperLeg,
            LeftLowerLeg => RightLowerLeg,
            LeftFoot => RightFoot,
            LeftToes => RightToes,
            LeftUpperArm => RightUpperArm,
            LeftLowerArm => RightLowerArm,
            LeftHand => RightHand,
            RightUpperLeg => LeftUpperLeg,
            RightLowerLeg => LeftLowerLeg,
            RightFoot => LeftFoot,
            RightToes => LeftToes,
            RightUpperArm => LeftUpperArm,
            RightLowerArm => LeftLowerArm,
            RightHand => LeftHand,
            other => other,
        }
    }
}

/// A finger of a hand.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
#[allow(missing_docs)]
pub enum Finger {
    Thumb,
    Index,
    Middle,
    Ring,
    Little,
}

impl Finger {
    /// The five fingers, thumb first.
    pub const ALL: [Finger; 5] = [
        Finger::Thumb,
        Finger::Index,
        Finger::Middle,
        Finger::Ring,
        Finger::Little,
    ];

    /// The snake_case name used in reports (`thumb`, `index`...).
    pub fn as_str(self) -> &'static str {
        match self {
            Finger::Thumb => "thumb",
            Finger::Index => "index",
            Finger::Middle => "middle",
            Finger::Ring => "ring",
            Finger::Little => "little",
        }
    }

    /// The finger a joint-name token names (Mixamo `LeftHandIndex1`, Rigify `f_index.01.L`,
    /// VRM `leftIndexProximal`, VRoid `J_Bip_L_Index1`, Unreal `index_01_l`, CMU BVH `LThumb`).
    fn from_token(t: &str) -> Option<Finger> {
        Some(match t {
            "thumb" => Finger::Thumb,
            "index" | "pointer" => Finger::Index,
            "middle" => Finger::Middle,
            "ring" => Finger::Ring,
            "pinky" | "pinkie" | "little" => Finger::Little,
            _ => return None,
        })
    }

    fn index(self) -> usize {
        self as usize
    }
}

/// The finger joints of both hands, found by name under each hand joint: for each hand and
/// finger, up to three joints from the hand out (the thumb from its base), each hanging from
/// the one before. Empty for a skeleton without fingers (the parametric avatar's).
#[derive(Clone, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct FingerJoints {
    /// [left, right][finger][segment].
    joints: [[[Option<usize>; 3]; 5]; 2],
}

impl FingerJoints {
    /// The joints of `finger` of the left (`left`) or right hand, from the hand out; fewer than
    /// three (or none) where the skeleton has fewer.
    pub fn chain(&self, left: bool, finger: Finger) -> Vec<usize> {
        self.joints[usize::from(!left)][finger.index()]
            .iter()
            .flatten()
            .copied()
            .collect()
    }

    /// Finger joints found on both hands.
    pub fn count(&self) -> usize {
        self.joints.iter().flatten().flatten().flatten().count()
    }

    /// Finds the fingers under the hands of `m` by their names.
    fn detect(s: &Skeleton, m: &RoleMap) -> FingerJoints {
        let mut out = FingerJoints::default();
        let named: Vec<(usize, Finger)> = (0..s.len())
            .filter_map(|j| {
                let name = &s.joints[j].name;
                let base = name.rsplit([':', '|']).next().unwrap_or(name);
                let f = tokens(base).iter().find_map(|t| Finger::from_token(t))?;
                Some((j, f))
            })
            .collect();
        for (side, hand) in [HumanoidRole::LeftHand, HumanoidRole::RightHand]
            .iter()
            .enumerate()
        {
            let Some(hand) = m.get(*hand) else { continue };
            for finger in Finger::ALL {
                let mut at = hand;
                for seg in 0..3 {
                    // The shallowest joint of this finger below the last one found.
                    let next = named
                        .iter()
                        .filter(|&&(j, f)| f == finger && j != at && s.is_ancestor(at, j))
                        .map(|&(j, _)| j)
                        .min_by_key(|&j| s.depth(j));
                    let Some(j) = next else { break };
                    out.joints[side][finger.index()][seg] = Some(j);
                    at = j;
                }
            }
        }
        out
    }
}

/// Which joint plays each role (joint indices of one skeleton), and the fingers' joints.
#[derive(Clone, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct RoleMap {
    joints: [Option<usize>; 19],
    /// The finger joints under the hands (absent: none).
    #[serde(default)]
    fingers: FingerJoints,
}

impl RoleMap {
    /// An empty map.
    pub fn new() -> RoleMap {
        RoleMap::default()
    }

    /// The joint playing `role`.
    pub fn get(&self, role: HumanoidRole) -> Option<usize> {
        self.joints[role.index()]
    }

    /// Assigns a joint to a role.
    pub fn set(&mut self, role: HumanoidRole, joint: Option<usize>) {
        self.joints[role.index()] = joint;
    }

    /// Gives `role` the joint `joint` unless the role has a joint already or the joint plays
    /// another role (a shape guess must not reuse a named joint: the chains stay consistent).
    fn set_if_free(&mut self, role: HumanoidRole, joint: Option<usize>) {
        if let Some(j) = joint {
            if self.get(role).is_none() && !self.joints.contains(&Some(j)) {
                self.set(role, Some(j));
            }
        }
    }

    /// Roles with no joint, in [`HumanoidRole::ALL`] order.
    pub fn missing(&self) -> Vec<HumanoidRole> {
        HumanoidRole::ALL
            .iter()
            .copied()
            .filter(|&r| self.get(r).is_none())
            .collect()
    }

    /// (role, joint) pairs found, in [`HumanoidRole::ALL`] order.
    pub fn found(&self) -> Vec<(HumanoidRole, usize)> {
        HumanoidRole::ALL
            .iter()
            .filter_map(|&r| self.get(r).map(|j| (r, j)))
            .collect()
    }

    /// Finds roles by names, then by shape; never fails (see [`map_roles`] for the checked form).
    pub fn detect(skeleton: &Skeleton) -> RoleMap {
        let mut m = by_names(skeleton);
        by_shape(skeleton, &mut m);
        m.fingers = FingerJoints::detect(skeleton, &m);
        m
    }

    /// The finger joints found under the hands (by name, [`RoleMap::detect`]).
    pub fn fingers(&self) -> &FingerJoints {
        &self.fingers
    }

    /// Checks that the map can drive a dance on `skeleton`: every [`HumanoidRole::REQUIRED`] role
    /// present, and the skeleton upright (head or spine above the hips, feet below).
    pub fn check_humanoid(&self, skeleton: &Skeleton) -> Result<(), AnimError> {
        let missing: Vec<&str> = HumanoidRole::REQUIRED
            .iter()
            .filter(|&&r| self.get(r).is_none())
            .map(|r| r.as_str())
            .collect();
        if !missing.is_empty() {
            let all: Vec<&str> = self.missing().iter().map(|r| r.as_str()).collect();
            return Err(AnimError::NotHumanoid {
                missing: missing.join(", "),
                detail: format!("; all roles not found: {}", all.join(", ")),
            });
        }
        let w = skeleton.rest_world();
        let pos = |r: HumanoidRole| self.get(r).map(|j| w[j].w_axis.truncate());
        let hips = pos(HumanoidRole::Hips).unwrap_or(Vec3::ZERO);
        let feet = [pos(HumanoidRole::LeftFoot), pos(HumanoidRole::RightFoot)];
        let leg_len = feet
            .iter()
            .flatten()
            .map(|f| hips.y - f.y)
            .fold(f32::INFINITY, f32::min);
        let top = pos(HumanoidRole::Head)
            .or(pos(HumanoidRole::Neck))
            .or(pos(HumanoidRole::Chest))
            .or(pos(HumanoidRole::Spine));
        let upright = match top {
            Some(t) => {
                let d = t - hips;
                d.y > 0.0 && d.y > d.length() * 0.7
            }
            None => true,
        };
        let legs_down = leg_len > 0.0 && {
            let h = hips;
            feet.iter().flatten().all(|f| {
                let d = *f - h;
                -d.y > d.length() * 0.7
            })
        };
        if !upright || !legs_down {
            return Err(AnimError::NotBiped(
                "the skeleton is not an upright biped in its rest pose (the spine must rise and \
                 both legs hang down from the hips, Y up): a quadruped?"
                    .into(),
            ));
        }
        Ok(())
    }
}

impl RoleMap {
    /// The direction the character faces in its rest pose (unit, horizontal, scene space, Y
    /// up): from the hips' lateral axis, `left × up` where left runs from the right upper leg to
    /// the left one; the toes' direction from the ankles when the feet have toe joints that
    /// agree with it within 60° (a foot's own line, exact for a rig whose feet point straight
    /// ahead); `+Z` (glTF's forward) when neither is known. A glTF character facing the Front
    /// view faces `+Z`; CesiumMan faces `+X`.
    pub fn facing(&self, skeleton: &Skeleton) -> Vec3 {
        use HumanoidRole as H;
        let w = skeleton.rest_world();
        let p = |r: HumanoidRole| self.get(r).map(|j| w[j].w_axis.truncate());
        let lateral = match (p(H::LeftUpperLeg), p(H::RightUpperLeg)) {
            (Some(l), Some(r)) => horizontal(l - r),
            _ => Vec3::ZERO,
        };
        let from_hips = lateral.cross(Vec3::Y).normalize_or_zero();
        let mut toes = Vec3::ZERO;
        for (f, t) in [(H::LeftFoot, H::LeftToes), (H::RightFoot, H::RightToes)] {
            if let (Some(f), Some(t)) = (p(f), p(t)) {
                toes += horizontal(t - f);
            }
        }
        let from_toes = if toes.length() > 1e-4 {
            toes.normalize()
        } else {
            Vec3::ZERO
        };
        match (from_hips == Vec3::ZERO, from_toes == Vec3::ZERO) {
            (_, false) if from_hips == Vec3::ZERO || from_toes.dot(from_hips) > 0.5 => from_toes,
            (false, _) => from_hips,
            _ => Vec3::Z,
        }
    }

    /// The turn about the vertical (rad, positive to the left, i.e. counter-clockwise seen
    /// from above) from `+Z` to [`RoleMap::facing`]: turning the character by minus this angle
    /// makes it face `+Z`, the Front view.
    pub fn facing_angle(&self, skeleton: &Skeleton) -> f32 {
        let f = self.facing(skeleton);
        f.x.atan2(f.z)
    }
}

/// Finds the humanoid roles of a skeleton (names first, then shape) and checks it is a usable
/// upright biped; the error names the missing roles.
pub fn map_roles(skeleton: &Skeleton) -> Result<RoleMap, AnimError> {
    let m = RoleMap::detect(skeleton);
    m.check_humanoid(skeleton)?;
    Ok(m)
}

#[derive(Clone, Copy, PartialEq, Eq, Debug)]
enum Side {
    Left,
    Right,
    Centre,
}

/// Splits a joint name into lowercase tokens at separators, case changes and digit runs.
fn tokens(name: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut cur = String::new();
    let mut prev: Option<char> = None;
    for c in name.chars() {
        let sep = !c.is_alphanumeric();
        let boundary = match prev {
            None => false,
            Some(p) => {
                sep || (c.is_uppercase() && p.is_lowercase())
                    || (c.is_ascii_digit() != p.is_ascii_digit())
            }
        };
        if boundary && !cur.is_empty() {
            out.push(std::mem::take(&mut cur));
        }
        if !sep {
            cur.extend(c.to_lowercase());
        }
        prev = Some(c);
    }
    if !cur.is_empty() {
        out.push(cur);
    }
    out
}

/// Side and the role "core" of a name (tokens without side markers, rig prefixes and numbers).
fn classify(name: &str) -> (Side, String, Option<u32>) {
    // Drop namespaces such as "mixamorig:" or "Armature|".
    let base = name.rsplit([':', '|']).next().unwrap_or(name);
    let toks = tokens(base);
    let mut side = Side::Centre;
    let mut core = Vec::new();
    let mut number = None;
    let n = toks.len();
    for (i, t) in toks.iter().enumerate() {
        match t.as_str() {
            "left" => side = Side::Left,
            "right" => side = Side::Right,
            "l" if n > 1 => side = Side::Left,
            "r" if n > 1 => side = Side::Right,
            "mixamorig" | "b" | "def" | "org" | "mch" | "j" | "bip" | "c" | "jnt" | "joint"
            | "bone" | "bn" | "sk" | "ik" | "fk" | "armature" | "skeleton" => {}
            t if t.chars().all(|c| c.is_ascii_digit()) => {
                if i > 0 && number.is_none() {
                    number = t.parse().ok();
                }
            }
            t => {
                // "bip01" split already; glued single-letter side suffix like "legl" is handled by
                // the camel split when written "LegL"; handle lowercase "upperlegl" weakly.
                core.push(t.to_string());
            }
        }
    }
    (side, core.concat(), number)
}

fn core_role(core: &str) -> Option<CoreRole> {
    use CoreRole::*;
    Some(match core {
        "hips" | "hip" | "pelvis" => Hips,
        "spine" | "abdomen" | "waist" | "belly" | "lowerspine" => Spine,
        "chest" | "upperchest" | "torso" | "thorax" | "spineupper" | "upperspine" => Chest,
        "neck" => Neck,
        "head" => Head,
        "upleg" | "upperleg" | "thigh" | "femur" | "legupper" | "hipjoint" => UpperLeg,
        "leg" | "lowerleg" | "lowleg" | "calf" | "shin" | "knee" | "leglower" | "crus" => LowerLeg,
        "foot" | "ankle" => Foot,
        "toebase" | "toe" | "toes" | "ball" | "toesbase" => Toes,
        "arm" | "upperarm" | "uparm" | "armupper" | "humerus" => UpperArm,
        "forearm" | "lowerarm" | "elbow" | "armlower" | "lowarm" => LowerArm,
        "hand" | "wrist" => Hand,
        _ => return None,
    })
}

#[derive(Clone, Copy, PartialEq, Eq, Debug)]
enum CoreRole {
    Hips,
    Spine,
    Chest,
    Neck,
    Head,
    UpperLeg,
    LowerLeg,
    Foot,
    Toes,
    UpperArm,
    LowerArm,
    Hand,
}

fn sided(core: CoreRole, side: Side) -> Option<HumanoidRole> {
    use HumanoidRole as H;
    let pick = |left: HumanoidRole, right: HumanoidRole| {
        if side == Side::Left { left } else { right }
    };
    Some(match (core, side) {
        (CoreRole::Hips, Side::Centre) => H::Hips,
        (CoreRole::Spine, Side::Centre) => H::Spine,
        (CoreRole::Chest, Side::Centre) => H::Chest,
        (CoreRole::Neck, Side::Centre) => H::Neck,
        (CoreRole::Head, Side::Centre) => H::Head,
        (_, Side::Centre) => return None,
        (CoreRole::UpperLeg, _) => pick(H::LeftUpperLeg, H::RightUpperLeg),
        (CoreRole::LowerLeg, _) => pick(H::LeftLowerLeg, H::RightLowerLeg),
        (CoreRole::Foot, _) => pick(H::LeftFoot, H::RightFoot),
        (CoreRole::Toes, _) => pick(H::LeftToes, H::RightToes),
        (CoreRole::UpperArm, _) => pick(H::LeftUpperArm, H::RightUpperArm),
        (CoreRole::LowerArm, _) => pick(H::LeftLowerArm, H::RightLowerArm),
        (CoreRole::Hand, _) => pick(H::LeftHand, H::RightHand),
        _ => return None,
    })
}

fn by_names(s: &Skeleton) -> RoleMap {
    let mut m = RoleMap::new();
    let mut spines: Vec<(usize, Option<u32>)> = Vec::new();
    // Shallowest joint wins each role.
    let mut order: Vec<usize> = (0..s.len()).collect();
    order.sort_by_key(|&j| s.depth(j));
    for &j in &order {
        let name = &s.joints[j].name;
        if name.is_empty() {
            continue;
        }
        let (side, core, number) = classify(name);
        let Some(cr) = core_role(&core) else { continue };
        if cr == CoreRole::Spine {
            spines.push((j, number));
            continue;
        }
        // "Leg1"/"Leg01" style (Fox-like rigs): the first numbered leg/arm bone is the upper one.
        let cr = match (cr, number) {
            (CoreRole::LowerLeg, Some(1)) if core == "leg" => CoreRole::UpperLeg,
            (CoreRole::LowerLeg, Some(2)) if core == "leg" => CoreRole::LowerLeg,
            (c, _) => c,
        };
        if let Some(role) = sided(cr, side) {
            if m.get(role).is_none() {
                m.set(role, Some(j));
            }
        }
    }
    // Spine chain (Spine, Spine1, Spine2...): nearest the hips is the spine, the farthest the
    // chest when no joint is named chest.
    if !spines.is_empty() {
        spines.sort_by_key(|&(j, _)| s.depth(j));
        m.set(HumanoidRole::Spine, Some(spines[0].0));
        if m.get(HumanoidRole::Chest).is_none() && spines.len() > 1 {
            m.set(HumanoidRole::Chest, Some(spines[spines.len() - 1].0));
        }
    }
    // Hips named "Hips" but legs hanging from a "Pelvis" (or vice versa) are both fine.
    m
}

/// Joints on the path from `from` (exclusive) down to `to` (inclusive), top first.
fn path_down(s: &Skeleton, from: usize, to: usize) -> Vec<usize> {
    let mut p = Vec::new();
    let mut k = Some(to);
    while let Some(c) = k {
        if c == from {
            break;
        }
        p.push(c);
        k = s.joints[c].parent;
    }
    p.reverse();
    p
}

fn leaves_under(s: &Skeleton, j: usize) -> Vec<usize> {
    (0..s.len())
        .filter(|&l| s.children(l).is_empty() && s.is_ancestor(j, l) && l != j)
        .collect()
}

fn lca(s: &Skeleton, a: usize, b: usize) -> Option<usize> {
    let mut k = Some(a);
    while let Some(c) = k {
        if s.is_ancestor(c, b) {
            return Some(c);
        }
        k = s.joints[c].parent;
    }
    None
}

/// Assigns up to `roles.len()` roles along a limb path (top first): the chain starts at the
/// first joint whose bone is long (≥ 20 % of the path length), skipping clavicle / pelvis stubs.
fn assign_limb(m: &mut RoleMap, pos: &[Vec3], start: Vec3, path: &[usize], roles: &[HumanoidRole]) {
    if path.is_empty() {
        return;
    }
    let pts: Vec<Vec3> = path.iter().map(|&j| pos[j]).collect();
    let seg = |i: usize| {
        if i + 1 < pts.len() {
            (pts[i + 1] - pts[i]).length()
        } else {
            0.0
        }
    };
    let total: f32 = (0..pts.len()).map(seg).sum::<f32>() + (pts[0] - start).length();
    let first = (0..pts.len()).find(|&i| seg(i) >= 0.2 * total).unwrap_or(0);
    for (k, &role) in roles.iter().enumerate() {
        m.set_if_free(role, path.get(first + k).copied());
    }
}

fn horizontal(v: Vec3) -> Vec3 {
    Vec3::new(v.x, 0.0, v.z)
}

/// The rest pose as the shape search reads it: joint positions, the leaf joints and the height
/// of the skeleton (m, at least 1e-6).
struct RestShape {
    pos: Vec<Vec3>,
    leaves: Vec<usize>,
    height: f32,
}

impl RestShape {
    fn new(s: &Skeleton) -> Self {
        let world = s.rest_world();
        let pos: Vec<Vec3> = world.iter().map(|w| w.w_axis.truncate()).collect();
        let leaves: Vec<usize> = (0..s.len()).filter(|&j| s.children(j).is_empty()).collect();
        let height = {
            let (lo, hi) = pos
                .iter()
                .fold((f32::INFINITY, f32::NEG_INFINITY), |(l, h), p| {
                    (l.min(p.y), h.max(p.y))
                });
            (hi - lo).max(1e-6)
        };
        Self {
            pos,
            leaves,
            height,
        }
    }

    /// The lowest of `joints` (by rest height).
    fn lowest(&self, joints: impl IntoIterator<Item = usize>) -> Option<usize> {
        joints
            .into_iter()
            .min_by(|&a, &b| self.pos[a].y.total_cmp(&self.pos[b].y))
    }
}

/// The body's frame at the hips: where they are and which way is the body's left.
struct HipFrame {
    hips: usize,
    hp: Vec3,
    left_axis: Vec3,
}

impl HipFrame {
    fn is_left(&self, p: Vec3) -> bool {
        (p - self.hp).dot(self.left_axis) > 0.0
    }
}

/// Legs: the two lowest leaves that branch apart (at least two joints each below the branch),
/// searched under `hips` when they are named; (leaf, leaf, branch joint).
fn leg_pair(s: &Skeleton, r: &RestShape, hips: Option<usize>) -> Option<(usize, usize, usize)> {
    let pos = &r.pos;
    let mut low: Vec<usize> = match hips {
        Some(h) => leaves_under(s, h),
        None => r.leaves.clone(),
    };
    low.sort_by(|&a, &b| pos[a].y.total_cmp(&pos[b].y));
    for (i, &a) in low.iter().enumerate() {
        for &b in &low[i + 1..] {
            if horizontal(pos[a] - pos[b]).length() < 0.02 * r.height {
                continue;
            }
            if let Some(c) = lca(s, a, b) {
                if c != a
                    && c != b
                    && path_down(s, c, a).len() >= 2
                    && path_down(s, c, b).len() >= 2
                {
                    return Some((a, b, c));
                }
            }
        }
    }
    None
}

/// Facing: toes point forward from the ankles (foot -> toe leaf, horizontal); else +z.
fn facing(s: &Skeleton, r: &RestShape, hips: usize, pair: Option<(usize, usize, usize)>) -> Vec3 {
    let pos = &r.pos;
    let mut forward = Vec3::ZERO;
    if let Some((a, b, _)) = pair {
        for leaf in [a, b] {
            if let Some(p) = s.joints[leaf].parent {
                if s.joints[p].parent.is_some_and(|g| g != hips) {
                    forward += horizontal(pos[leaf] - pos[p]);
                }
            }
        }
    }
    if forward.length() > 0.01 * r.height {
        forward.normalize()
    } else {
        Vec3::Z
    }
}

/// Leg chains from the hips, preferring a chain through named joints.
fn assign_legs(
    s: &Skeleton,
    m: &mut RoleMap,
    r: &RestShape,
    f: &HipFrame,
    pair: Option<(usize, usize, usize)>,
) {
    use HumanoidRole as H;
    for (left, roles) in [
        (
            true,
            [H::LeftUpperLeg, H::LeftLowerLeg, H::LeftFoot, H::LeftToes],
        ),
        (
            false,
            [
                H::RightUpperLeg,
                H::RightLowerLeg,
                H::RightFoot,
                H::RightToes,
            ],
        ),
    ] {
        let named = roles.iter().rev().find_map(|&role| m.get(role));
        let leaf = match named {
            Some(j) => {
                let l = leaves_under(s, j);
                if l.is_empty() { Some(j) } else { r.lowest(l) }
            }
            None => {
                pair.and_then(|(a, b, _)| [a, b].into_iter().find(|&l| f.is_left(r.pos[l]) == left))
            }
        };
        if let Some(leaf) = leaf {
            if s.is_ancestor(f.hips, leaf) {
                let path = path_down(s, f.hips, leaf);
                assign_limb(m, &r.pos, f.hp, &path, &roles);
            }
        }
    }
}

/// Spine: the highest leaf above the hips not under a leg, roughly above the hips; with the
/// joints from the hips (exclusive) down to it (empty when it does not hang from the hips).
fn spine_leaf(
    s: &Skeleton,
    leg_tops: &[usize],
    r: &RestShape,
    f: &HipFrame,
) -> Option<(usize, Vec<usize>)> {
    let (pos, hp) = (&r.pos, f.hp);
    let top_leaf = r
        .leaves
        .iter()
        .copied()
        .filter(|&l| {
            !under_any(s, leg_tops, l)
                && pos[l].y > hp.y
                && horizontal(pos[l] - hp).length() < 0.5 * (pos[l].y - hp.y)
        })
        .max_by(|&a, &b| pos[a].y.total_cmp(&pos[b].y))?;
    let spine_path = if s.is_ancestor(f.hips, top_leaf) {
        path_down(s, f.hips, top_leaf)
    } else {
        Vec::new()
    };
    Some((top_leaf, spine_path))
}

/// True when joint `l` hangs from one of `tops`.
fn under_any(s: &Skeleton, tops: &[usize], l: usize) -> bool {
    tops.iter().any(|&t| s.is_ancestor(t, l))
}

/// Arms: the leaves farthest to each side above the hips (not the spine's `top_leaf`), each
/// chain from where it branches off the spine. Returns the index in `spine_path` of the highest
/// branch (the chest).
fn assign_arms(
    s: &Skeleton,
    m: &mut RoleMap,
    r: &RestShape,
    f: &HipFrame,
    leg_tops: &[usize],
    (top_leaf, spine_path): (usize, &[usize]),
) -> Option<usize> {
    use HumanoidRole as H;
    let (pos, hp) = (&r.pos, f.hp);
    let mut branch_idx = None;
    for (left, roles) in [
        (true, [H::LeftUpperArm, H::LeftLowerArm, H::LeftHand]),
        (false, [H::RightUpperArm, H::RightLowerArm, H::RightHand]),
    ] {
        let named = roles.iter().find_map(|&role| m.get(role));
        let side_dist = |l: usize| (pos[l] - hp).dot(f.left_axis).abs();
        let leaf = r
            .leaves
            .iter()
            .copied()
            .filter(|&l| {
                !under_any(s, leg_tops, l)
                    && l != top_leaf
                    && pos[l].y > hp.y
                    && f.is_left(pos[l]) == left
            })
            .filter(|&l| named.is_none_or(|n| s.is_ancestor(n, l)))
            .max_by(|&a, &b| side_dist(a).total_cmp(&side_dist(b)));
        if let Some(leaf) = leaf {
            if let Some(c) = lca(s, leaf, top_leaf) {
                if let Some(i) = spine_path.iter().position(|&j| j == c) {
                    branch_idx = Some(branch_idx.map_or(i, |b: usize| b.max(i)));
                }
                let path = path_down(s, c, leaf);
                assign_limb(m, pos, pos[c], &path, &roles);
            }
        }
    }
    branch_idx
}

/// The spine path read as [spine, ..., chest (arm branch at `branch_idx`), neck, head, (head
/// end)]; without an arm branch the chest is three joints from the end.
fn assign_spine(m: &mut RoleMap, spine_path: &[usize], branch_idx: Option<usize>) {
    use HumanoidRole as H;
    m.set_if_free(H::Spine, spine_path.first().copied());
    let bi = branch_idx.unwrap_or(spine_path.len().saturating_sub(3));
    if bi > 0 {
        m.set_if_free(H::Chest, spine_path.get(bi).copied());
    }
    m.set_if_free(H::Neck, spine_path.get(bi + 1).copied());
    m.set_if_free(
        H::Head,
        spine_path.get(bi + 2).or(spine_path.last()).copied(),
    );
}

/// Finds the roles names did not: the hips where the legs branch, the legs, then the spine to
/// the highest leaf, the arms where they branch off it, and chest, neck and head along it.
fn by_shape(s: &Skeleton, m: &mut RoleMap) {
    use HumanoidRole as H;
    if s.is_empty() {
        return;
    }
    let r = RestShape::new(s);
    let pair = leg_pair(s, &r, m.get(H::Hips));
    let hips = match (m.get(H::Hips), pair) {
        (Some(h), _) => h,
        (None, Some((_, _, c))) => c,
        (None, None) => return,
    };
    m.set(H::Hips, Some(hips));
    let forward = facing(s, &r, hips, pair);
    let f = HipFrame {
        hips,
        hp: r.pos[hips],
        left_axis: Vec3::Y.cross(forward).normalize(),
    };
    assign_legs(s, m, &r, &f, pair);
    let leg_tops: Vec<usize> = [H::LeftUpperLeg, H::RightUpperLeg]
        .iter()
        .filter_map(|&role| m.get(role))
        .collect();
    let Some((top_leaf, spine_path)) = spine_leaf(s, &leg_tops, &r, &f) else {
        return;
    };
    let branch_idx = assign_arms(s, m, &r, &f, &leg_tops, (top_leaf, &spine_path));
    if spine_path.is_empty() {
        return;
    }
    assign_spine(m, &spine_path, branch_idx);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn classify_common_schemes() {
        let cases = [
            ("mixamorig:LeftUpLeg", Side::Left, "upleg"),
            ("mixamorig:RightLeg", Side::Right, "leg"),
            ("leftUpperLeg", Side::Left, "upperleg"),
            ("thigh.L", Side::Left, "thigh"),
            ("LeftThigh", Side::Left, "thigh"),
            ("UpperLeg_L", Side::Left, "upperleg"),
            ("UpperLegR", Side::Right, "upperleg"),
            ("J_Bip_L_UpperLeg", Side::Left, "upperleg"),
            ("DEF-shin.R", Side::Right, "shin"),
            ("mixamorig:Hips", Side::Centre, "hips"),
            ("b_LeftLeg01_015", Side::Left, "leg"),
        ];
        for (n, side, core) in cases {
            let (s, c, _) = classify(n);
            assert_eq!((s, c.as_str()), (side, core), "{n}");
        }
        assert_eq!(
            HumanoidRole::parse("left_toes"),
            Some(HumanoidRole::LeftToes)
        );
        assert_eq!(HumanoidRole::ALL.len(), 19);
    }
}
