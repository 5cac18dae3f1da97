//! The report behind `hula-cad inspect FILE.gltf|FILE.glb|FILE.bvh`: skins, humanoid roles found
//! and missing (on the main skin: the one with most joints), and animation clips.
//!
//! JSON form (one object): `{"skins": [{"name": str|null, "joints": int}], "roles": {ROLE:
//! joint name or "#index"}, "missing_roles": [ROLE...], "clips": [{"name": str|null, "start_s":
//! float, "end_s": float}]}`, ROLE as in [`HumanoidRole::as_str`]. A BVH file has one skin (its
//! hierarchy, named after the root joint) and one clip (named after the file), and adds
//! `"frames": int, "rate": float` (frames per second) and `"units": "centimetres"|"metres"|
//! "inches"` (detected from the figure's height).

use std::fmt::Write as _;
use std::path::Path;

use serde::Serialize;
use serde::ser::{SerializeMap, Serializer};

use crate::bvh::{BvhAsset, BvhUnits};
use crate::error::AnimError;
use crate::gltf_io::GltfAnimAsset;
use crate::roles::{HumanoidRole, RoleMap};

/// One skin in the report.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SkinReport {
    /// Skin name, if any.
    pub name: Option<String>,
    /// Number of joints.
    pub joints: usize,
}

/// One clip in the report.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ClipReport {
    /// Animation name, if any.
    pub name: Option<String>,
    /// First key time (s).
    pub start_s: f32,
    /// Last key time (s).
    pub end_s: f32,
}

/// Roles found, as (role, joint label) in [`HumanoidRole::ALL`] order; serialises as a map.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct RoleEntries(pub Vec<(HumanoidRole, String)>);

impl Serialize for RoleEntries {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut m = s.serialize_map(Some(self.0.len()))?;
        for (r, name) in &self.0 {
            m.serialize_entry(r.as_str(), name)?;
        }
        m.end()
    }
}

/// What `hula-cad inspect` reports.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct InspectReport {
    /// Every skin, in file order.
    pub skins: Vec<SkinReport>,
    /// Roles found on the main skin: role → joint name, or `#index` for an unnamed joint.
    pub roles: RoleEntries,
    /// Roles not found, in [`HumanoidRole::ALL`] order.
    pub missing_roles: Vec<&'static str>,
    /// Every animation, in file order.
    pub clips: Vec<ClipReport>,
    /// Finger joints found under the main skin's hands ([`crate::FingerJoints`]; the arm
    /// motions curl them). In the text report, not in the JSON (whose fields are fixed).
    #[serde(skip)]
    pub finger_joints: usize,
    /// A BVH file's frame count (absent for glTF).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub frames: Option<usize>,
    /// A BVH file's frame rate, frames per second (absent for glTF).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rate: Option<f32>,
    /// A BVH file's length unit as read (absent for glTF).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub units: Option<&'static str>,
    /// Index of the skin the roles are for (not in the JSON).
    #[serde(skip)]
    pub main_skin: Option<usize>,
    /// Why the main skin cannot dance the hula steps, if it cannot (not in the JSON).
    #[serde(skip)]
    pub humanoid_problem: Option<String>,
}

impl InspectReport {
    /// Builds the report of a loaded file.
    pub fn from_asset(asset: &GltfAnimAsset) -> InspectReport {
        let skins = asset
            .skins
            .iter()
            .map(|s| SkinReport {
                name: s.name.clone(),
                joints: s.skeleton.len(),
            })
            .collect();
        let clips = asset
            .animations
            .iter()
            .map(|a| ClipReport {
                name: a.name.clone(),
                start_s: a.start_s,
                end_s: a.end_s,
            })
            .collect();
        let main_skin = asset.main_skin();
        let (roles, missing_roles, humanoid_problem, finger_joints) = match main_skin {
            Some(i) => {
                let sk = &asset.skins[i].skeleton;
                let m = RoleMap::detect(sk);
                let found = m
                    .found()
                    .into_iter()
                    .map(|(r, j)| (r, sk.label(j)))
                    .collect();
                let missing = m.missing().into_iter().map(HumanoidRole::as_str).collect();
                (
                    RoleEntries(found),
                    missing,
                    m.check_humanoid(sk).err().map(|e| e.to_string()),
                    m.fingers().count(),
                )
            }
            None => (
                RoleEntries::default(),
                HumanoidRole::ALL.iter().map(|r| r.as_str()).collect(),
                Some("the file has no skin".to_string()),
                0,
            ),
        };
        InspectReport {
            skins,
            roles,
            missing_roles,
            clips,
            finger_joints,
            frames: None,
            rate: None,
            units: None,
            main_skin,
            humanoid_problem,
        }
    }

    /// Builds the report of a loaded BVH file.
    pub fn from_bvh(asset: &BvhAsset) -> InspectReport {
        let sk = &asset.skeleton;
        let m = RoleMap::detect(sk);
        InspectReport {
            skins: vec![SkinReport {
                name: sk.joints.first().map(|j| j.name.clone()),
                joints: sk.len(),
            }],
            roles: RoleEntries(
                m.found()
                    .into_iter()
                    .map(|(r, j)| (r, sk.label(j)))
                    .collect(),
            ),
            missing_roles: m.missing().into_iter().map(HumanoidRole::as_str).collect(),
            finger_joints: m.fingers().count(),
            clips: vec![ClipReport {
                name: asset.clip.name.clone(),
                start_s: asset.clip.start_s,
                end_s: asset.clip.end_s,
            }],
            frames: Some(asset.frames),
            rate: Some(asset.rate_hz()),
            units: Some(asset.units.as_str()),
            main_skin: Some(0),
            humanoid_problem: m.check_humanoid(sk).err().map(|e| e.to_string()),
        }
    }

    /// Loads `path` (.gltf or .glb; .bvh by its extension, units detected) and reports on it.
    pub fn from_file(path: impl AsRef<Path>) -> Result<InspectReport, AnimError> {
        let path = path.as_ref();
        if is_bvh_path(path) {
            return Ok(InspectReport::from_bvh(&BvhAsset::load(
                path,
                BvhUnits::Auto,
            )?));
        }
        Ok(InspectReport::from_asset(&GltfAnimAsset::load(path)?))
    }

    /// The human-readable form.
    pub fn to_text(&self, file: &str) -> String {
        let mut o = String::new();
        let _ = writeln!(
            o,
            "{file}: {} skin(s), {} animation clip(s)",
            self.skins.len(),
            self.clips.len()
        );
        for (i, s) in self.skins.iter().enumerate() {
            let name = s
                .name
                .as_deref()
                .map(|n| format!("\"{n}\""))
                .unwrap_or_else(|| "(unnamed)".into());
            let main = if Some(i) == self.main_skin {
                "  <- roles below"
            } else {
                ""
            };
            let _ = writeln!(o, "  skin {i} {name}: {} joints{main}", s.joints);
        }
        if self.main_skin.is_some() {
            let _ = writeln!(
                o,
                "humanoid roles found ({} of {}):",
                self.roles.0.len(),
                HumanoidRole::ALL.len()
            );
            for (r, n) in &self.roles.0 {
                let _ = writeln!(o, "  {:<16} {n}", r.as_str());
            }
        }
        if self.main_skin.is_some() && self.finger_joints > 0 {
            let _ = writeln!(
                o,
                "fingers: {} joints (curled by the arm motions)",
                self.finger_joints
            );
        }
        if self.missing_roles.is_empty() {
            let _ = writeln!(o, "missing roles: none");
        } else {
            let _ = writeln!(o, "missing roles: {}", self.missing_roles.join(", "));
        }
        match (&self.humanoid_problem, self.frames.is_some()) {
            (None, false) => {
                let _ = writeln!(o, "hula steps: can be danced by this avatar");
            }
            (Some(p), false) => {
                let _ = writeln!(o, "hula steps: cannot be danced ({p})");
            }
            (None, true) => {
                let _ = writeln!(
                    o,
                    "retargeting: a humanoid, its motion can play on an avatar"
                );
            }
            (Some(p), true) => {
                let _ = writeln!(o, "retargeting: cannot play on an avatar ({p})");
            }
        }
        if let (Some(n), Some(rate)) = (self.frames, self.rate) {
            let _ = writeln!(
                o,
                "motion: {n} frames at {rate:.2} frames/s, lengths in {}",
                self.units.unwrap_or("metres")
            );
        }
        if self.clips.is_empty() {
            let _ = writeln!(o, "clips: none");
        } else {
            let _ = writeln!(o, "clips:");
            for c in &self.clips {
                let name = c
                    .name
                    .as_deref()
                    .map(|n| format!("\"{n}\""))
                    .unwrap_or_else(|| "(unnamed)".into());
                let _ = writeln!(
                    o,
                    "  {name}: {:.4} s to {:.4} s ({:.4} s)",
                    c.start_s,
                    c.end_s,
                    c.end_s - c.start_s
                );
            }
        }
        o
    }
}

/// True when `path` names a BVH file (extension `.bvh`, any case).
pub fn is_bvh_path(path: &Path) -> bool {
    path.extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("bvh"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_bvh_report_has_the_gltf_fields_plus_frames_and_rate() {
        let a = BvhAsset::parse(
            include_str!("../tests/fixtures/step_cm.bvh"),
            Some("step_cm".into()),
            BvhUnits::Auto,
        )
        .unwrap();
        let r = InspectReport::from_bvh(&a);
        let v: serde_json::Value = serde_json::to_value(&r).unwrap();
        assert_eq!(v["skins"][0]["joints"], 21);
        assert_eq!(v["skins"][0]["name"], "Hips");
        assert_eq!(v["roles"]["left_upper_leg"], "LeftUpLeg");
        assert_eq!(v["roles"]["right_hand"], "RightHand");
        assert_eq!(v["missing_roles"], serde_json::json!([]));
        assert_eq!(v["clips"][0]["name"], "step_cm");
        assert_eq!(v["clips"][0]["start_s"], 0.0);
        assert!((v["clips"][0]["end_s"].as_f64().unwrap() - 44.0 * 0.033333).abs() < 1e-5);
        assert_eq!(v["frames"], 45);
        assert!((v["rate"].as_f64().unwrap() - 30.0).abs() < 1e-3);
        assert_eq!(v["units"], "centimetres");
        assert!(r.humanoid_problem.is_none());
        let text = r.to_text("step_cm.bvh");
        assert!(text.contains("45 frames at 30.00 frames/s"), "{text}");
        assert!(text.contains("retargeting: a humanoid"), "{text}");
    }
}
