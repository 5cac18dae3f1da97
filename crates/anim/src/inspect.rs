//! The report behind `hula-cad inspect FILE.gltf|FILE.glb`: skins, humanoid roles found and
//! missing (on the main skin: the one with most joints), and animation clips.
//!
//! JSON form (one object): `{"skins": [{"name": str|null, "joints": int}], "roles": {ROLE:
//! joint name or "#index"}, "missing_roles": [ROLE...], "clips": [{"name": str|null, "start_s":
//! float, "end_s": float}]}`, ROLE as in [`HumanoidRole::as_str`].

use std::fmt::Write as _;
use std::path::Path;

use serde::Serialize;
use serde::ser::{SerializeMap, Serializer};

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
        let (roles, missing_roles, humanoid_problem) = match main_skin {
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
                )
            }
            None => (
                RoleEntries::default(),
                HumanoidRole::ALL.iter().map(|r| r.as_str()).collect(),
                Some("the file has no skin".to_string()),
            ),
        };
        InspectReport {
            skins,
            roles,
            missing_roles,
            clips,
            main_skin,
            humanoid_problem,
        }
    }

    /// Loads `path` (.gltf or .glb) and reports on it.
    pub fn from_file(path: impl AsRef<Path>) -> Result<InspectReport, AnimError> {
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
        if self.missing_roles.is_empty() {
            let _ = writeln!(o, "missing roles: none");
        } else {
            let _ = writeln!(o, "missing roles: {}", self.missing_roles.join(", "));
        }
        match &self.humanoid_problem {
            None => {
                let _ = writeln!(o, "hula steps: can be danced by this avatar");
            }
            Some(p) => {
                let _ = writeln!(o, "hula steps: cannot be danced ({p})");
            }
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
