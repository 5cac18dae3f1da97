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

/// Which joint plays each role (joint indices of one skeleton).
#[derive(Clone, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct RoleMap {
    joints: [Option<usize>; 19],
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
        m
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
    let left = side == Side::Left;
    Some(match (core, side) {
        (CoreRole::Hips, Side::Centre) => H::Hips,
        (CoreRole::Spine, Side::Centre) => H::Spine,
        (CoreRole::Chest, Side::Centre) => H::Chest,
        (CoreRole::Neck, Side::Centre) => H::Neck,
        (CoreRole::Head, Side::Centre) => H::Head,
        (_, Side::Centre) => return None,
        (CoreRole::UpperLeg, _) => {
            if left {
                H::LeftUpperLeg
            } else {
                H::RightUpperLeg
            }
        }
        (CoreRole::LowerLeg, _) => {
            if left {
                H::LeftLowerLeg
            } else {
                H::RightLowerLeg
            }
        }
        (CoreRole::Foot, _) => {
            if left {
                H::LeftFoot
            } else {
                H::RightFoot
            }
        }
        (CoreRole::Toes, _) => {
            if left {
                H::LeftToes
            } else {
                H::RightToes
            }
        }
        (CoreRole::UpperArm, _) => {
            if left {
                H::LeftUpperArm
            } else {
                H::RightUpperArm
            }
        }
        (CoreRole::LowerArm, _) => {
            if left {
                H::LeftLowerArm
            } else {
                H::RightLowerArm
            }
        }
        (CoreRole::Hand, _) => {
            if left {
                H::LeftHand
            } else {
                H::RightHand
            }
        }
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
        if m.get(role).is_none() {
            if let Some(&j) = path.get(first + k) {
                // Keep the chain consistent: a shape guess must not reuse a named joint.
                if !m.joints.contains(&Some(j)) {
                    m.set(role, Some(j));
                }
            }
        }
    }
}

fn horizontal(v: Vec3) -> Vec3 {
    Vec3::new(v.x, 0.0, v.z)
}

fn by_shape(s: &Skeleton, m: &mut RoleMap) {
    use HumanoidRole as H;
    if s.is_empty() {
        return;
    }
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

    // Legs: the two lowest leaves that branch apart (at least two joints each below the branch),
    // searched under the named hips when there is one.
    let mut low: Vec<usize> = match m.get(H::Hips) {
        Some(h) => leaves_under(s, h),
        None => leaves.clone(),
    };
    low.sort_by(|&a, &b| pos[a].y.total_cmp(&pos[b].y));
    let mut pair = None;
    'outer: for (i, &a) in low.iter().enumerate() {
        for &b in &low[i + 1..] {
            if horizontal(pos[a] - pos[b]).length() < 0.02 * height {
                continue;
            }
            if let Some(c) = lca(s, a, b) {
                if c != a
                    && c != b
                    && path_down(s, c, a).len() >= 2
                    && path_down(s, c, b).len() >= 2
                {
                    pair = Some((a, b, c));
                    break 'outer;
                }
            }
        }
    }
    let hips = match (m.get(H::Hips), pair) {
        (Some(h), _) => h,
        (None, Some((_, _, c))) => c,
        (None, None) => return,
    };
    m.set(H::Hips, Some(hips));
    let hp = pos[hips];

    // Facing: toes point forward from the ankles (foot -> toe leaf, horizontal); else +z.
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
    let forward = if forward.length() > 0.01 * height {
        forward.normalize()
    } else {
        Vec3::Z
    };
    let left_axis = Vec3::Y.cross(forward).normalize();
    let is_left = |p: Vec3| (p - hp).dot(left_axis) > 0.0;

    // Leg chains, preferring a chain through named joints.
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
        let named = roles.iter().rev().find_map(|&r| m.get(r));
        let leaf = match named {
            Some(j) => {
                let l = leaves_under(s, j);
                if l.is_empty() {
                    Some(j)
                } else {
                    l.into_iter().min_by(|&a, &b| pos[a].y.total_cmp(&pos[b].y))
                }
            }
            None => {
                pair.and_then(|(a, b, _)| [a, b].into_iter().find(|&l| is_left(pos[l]) == left))
            }
        };
        if let Some(leaf) = leaf {
            if s.is_ancestor(hips, leaf) {
                let path = path_down(s, hips, leaf);
                assign_limb(m, &pos, hp, &path, &roles);
            }
        }
    }

    // Spine: the highest leaf above the hips not under a leg, roughly above the hips.
    let leg_tops: Vec<usize> = [H::LeftUpperLeg, H::RightUpperLeg]
        .iter()
        .filter_map(|&r| m.get(r))
        .collect();
    let not_leg = |l: usize| !leg_tops.iter().any(|&t| s.is_ancestor(t, l));
    let top_leaf = leaves
        .iter()
        .copied()
        .filter(|&l| {
            not_leg(l)
                && pos[l].y > hp.y
                && horizontal(pos[l] - hp).length() < 0.5 * (pos[l].y - hp.y)
        })
        .max_by(|&a, &b| pos[a].y.total_cmp(&pos[b].y));
    let Some(top_leaf) = top_leaf else { return };
    let spine_path: Vec<usize> = if s.is_ancestor(hips, top_leaf) {
        path_down(s, hips, top_leaf)
    } else {
        Vec::new()
    };
    // Arms: the leaves farthest to each side above the hips.
    let mut branch_idx = None;
    for (left, roles) in [
        (true, [H::LeftUpperArm, H::LeftLowerArm, H::LeftHand]),
        (false, [H::RightUpperArm, H::RightLowerArm, H::RightHand]),
    ] {
        let named = roles.iter().find_map(|&r| m.get(r));
        let side_dist = |l: usize| (pos[l] - hp).dot(left_axis).abs();
        let leaf = leaves
            .iter()
            .copied()
            .filter(|&l| not_leg(l) && l != top_leaf && pos[l].y > hp.y && is_left(pos[l]) == left)
            .filter(|&l| named.is_none_or(|n| s.is_ancestor(n, l)))
            .max_by(|&a, &b| side_dist(a).total_cmp(&side_dist(b)));
        if let Some(leaf) = leaf {
            if let Some(c) = lca(s, leaf, top_leaf) {
                if let Some(i) = spine_path.iter().position(|&j| j == c) {
                    branch_idx = Some(branch_idx.map_or(i, |b: usize| b.max(i)));
                }
                let path = path_down(s, c, leaf);
                assign_limb(m, &pos, pos[c], &path, &roles);
            }
        }
    }
    if spine_path.is_empty() {
        return;
    }
    // The spine path: [spine, ..., chest (arm branch), neck, head, (head end)].
    let used = |m: &RoleMap, j: usize| m.joints.contains(&Some(j));
    if m.get(H::Spine).is_none() && !used(m, spine_path[0]) {
        m.set(H::Spine, Some(spine_path[0]));
    }
    let bi = branch_idx.unwrap_or(spine_path.len().saturating_sub(3));
    if m.get(H::Chest).is_none() && bi > 0 {
        if let Some(&j) = spine_path.get(bi) {
            if !used(m, j) {
                m.set(H::Chest, Some(j));
            }
        }
    }
    if m.get(H::Neck).is_none() {
        if let Some(&j) = spine_path.get(bi + 1) {
            if !used(m, j) {
                m.set(H::Neck, Some(j));
            }
        }
    }
    if m.get(H::Head).is_none() {
        if let Some(&j) = spine_path.get(bi + 2).or(spine_path.last()) {
            if !used(m, j) {
                m.set(H::Head, Some(j));
            }
        }
    }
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
