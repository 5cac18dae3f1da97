//! Avatars loaded from any glTF file: the skinned mesh, its skeleton (through `anim`) and CPU
//! linear-blend skinning.
//!
//! All mesh vertices are kept in the main skin's bind space, so one formula skins everything:
//! `x = Σ w_k (world[j_k] · inverse_bind[j_k]) x_bind`. Vertices of other skins on the same
//! joints are moved into the main skin's bind space; rigid meshes parented to a joint (as in
//! RobotExpressive) get weight 1.0 on that joint. The skinned mesh node's own transform is
//! ignored, as the glTF spec says.

use std::collections::HashMap;
use std::path::Path;

use anim::{Pose, RoleMap, Skeleton};
use glam::{Mat3, Mat4, Vec2, Vec3};

use crate::error::AvatarError;
use crate::measurements::{Measurements, Preset};
use crate::mesher::vertex_normals;

/// A reference to a base-colour texture of a material.
#[derive(Clone, Debug, PartialEq)]
pub struct TextureRef {
    /// Index of the image in the glTF file.
    pub image: usize,
    /// The image's URI when external or a `data:` URI (None when in a buffer view).
    pub uri: Option<String>,
    /// The image's MIME type when given.
    pub mime_type: Option<String>,
    /// Which TEXCOORD set the texture uses.
    pub tex_coord: u32,
}

/// The part of a material the avatar renderer needs.
#[derive(Clone, Debug, PartialEq)]
pub struct MaterialInfo {
    /// Material name, if any.
    pub name: Option<String>,
    /// Base colour factor (linear RGBA).
    pub base_colour: [f32; 4],
    /// Base colour texture, if any.
    pub texture: Option<TextureRef>,
}

impl Default for MaterialInfo {
    fn default() -> Self {
        Self {
            name: None,
            base_colour: [0.8, 0.8, 0.8, 1.0],
            texture: None,
        }
    }
}

/// A contiguous run of triangles with one material.
#[derive(Clone, Debug, PartialEq)]
pub struct MeshPart {
    /// Name of the glTF mesh it came from.
    pub name: Option<String>,
    /// First index (into [`SkinnedMesh::indices`]).
    pub first_index: usize,
    /// Number of indices (3 per triangle).
    pub index_count: usize,
    /// Its material.
    pub material: MaterialInfo,
}

/// A skinned triangle mesh in bind space.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SkinnedMesh {
    /// Bind-space positions (m).
    pub positions: Vec<Vec3>,
    /// Bind-space unit normals.
    pub normals: Vec<Vec3>,
    /// First texture coordinate set (zero when the file has none).
    pub uvs: Vec<Vec2>,
    /// Up to four skeleton joint indices per vertex.
    pub joints: Vec<[u16; 4]>,
    /// Their weights, normalised to sum 1.
    pub weights: Vec<[f32; 4]>,
    /// Triangle list into the vertex arrays.
    pub indices: Vec<u32>,
    /// Material runs of `indices`.
    pub parts: Vec<MeshPart>,
}

impl SkinnedMesh {
    /// Number of vertices.
    pub fn len(&self) -> usize {
        self.positions.len()
    }
    /// True when there are no vertices.
    pub fn is_empty(&self) -> bool {
        self.positions.is_empty()
    }
    /// The joint with the largest weight on vertex `v`.
    pub fn dominant_joint(&self, v: usize) -> usize {
        let (j, w) = (self.joints[v], self.weights[v]);
        let mut best = 0;
        for k in 1..4 {
            if w[k] > w[best] {
                best = k;
            }
        }
        j[best] as usize
    }
    /// The weight of joint `joint` on vertex `v`.
    pub fn weight_of(&self, v: usize, joint: usize) -> f32 {
        (0..4)
            .filter(|&k| self.joints[v][k] as usize == joint)
            .map(|k| self.weights[v][k])
            .sum()
    }
}

/// Output buffers of [`Avatar::skin`]: sized on first use, reused after (no allocation per call).
#[derive(Clone, Debug, Default)]
pub struct SkinnedPose {
    /// Posed positions (m).
    pub positions: Vec<Vec3>,
    /// Posed unit normals.
    pub normals: Vec<Vec3>,
    /// Skinning matrix of each joint (`world · inverse_bind`).
    pub matrices: Vec<Mat4>,
}

/// An avatar: skeleton, humanoid roles and skinned mesh.
#[derive(Clone, Debug)]
pub struct Avatar {
    /// Where it came from (a path, or "preset:<name>").
    pub source: String,
    /// The skeleton (joint order = the main glTF skin's joint order).
    pub skeleton: Skeleton,
    /// Humanoid roles found (may be incomplete for non-humanoids; see [`Avatar::humanoid_roles`]).
    pub roles: RoleMap,
    /// The mesh in bind space.
    pub mesh: SkinnedMesh,
    /// Mesh positions skinned in the rest pose (m): the pose capsules are fitted in.
    pub rest_positions: Vec<Vec3>,
    /// Mesh normals skinned in the rest pose.
    pub rest_normals: Vec<Vec3>,
    /// Primitives that were skipped (not triangles, or static meshes attached to no joint).
    pub skipped_primitives: usize,
}

/// The GLB bytes of a preset's committed avatar file.
pub fn preset_glb(p: Preset) -> &'static [u8] {
    match p {
        Preset::Child => include_bytes!("../../../assets/avatars/child.glb"),
        Preset::Slim => include_bytes!("../../../assets/avatars/slim.glb"),
        Preset::Average => include_bytes!("../../../assets/avatars/average.glb"),
        Preset::FullFigured => include_bytes!("../../../assets/avatars/full_figured.glb"),
    }
}

fn load_err(path: &str, reason: impl std::fmt::Display) -> AvatarError {
    AvatarError::Load {
        path: path.to_string(),
        reason: reason.to_string(),
    }
}

impl Avatar {
    /// Loads a .gltf or .glb avatar file.
    pub fn load(path: impl AsRef<Path>) -> Result<Avatar, AvatarError> {
        let path = path.as_ref();
        let label = path.display().to_string();
        let bytes = std::fs::read(path).map_err(|e| load_err(&label, e))?;
        Self::from_slice(&bytes, path.parent(), &label)
    }

    /// The default avatar built from measurements, encoded as GLB and loaded back through the
    /// same glTF path as any file.
    pub fn from_measurements(m: &Measurements) -> Result<Avatar, AvatarError> {
        m.validate()?;
        let generated = crate::parametric::generate(m);
        let bytes = crate::glb::to_glb(&generated, "dancer")?;
        Self::from_slice(&bytes, None, "generated avatar")
    }

    /// The default avatar of a preset (see [`Avatar::from_measurements`]).
    pub fn from_preset(p: Preset) -> Result<Avatar, AvatarError> {
        let mut a = Self::from_measurements(&p.measurements())?;
        a.source = format!("preset:{}", p.name());
        Ok(a)
    }

    /// The committed default avatar of a preset (`assets/avatars/<preset>.glb`, built into the
    /// binary), loaded through the glTF path. Regenerate the files with
    /// `cargo run -p body-capsules --example generate_avatars`.
    pub fn from_preset_asset(p: Preset) -> Result<Avatar, AvatarError> {
        let mut a = Self::from_slice(
            preset_glb(p),
            None,
            &format!("assets/avatars/{}.glb", p.name()),
        )?;
        a.source = format!("assets/avatars/{}.glb", p.name());
        Ok(a)
    }

    /// The default avatar: the committed average preset.
    pub fn default_avatar() -> Result<Avatar, AvatarError> {
        Self::from_preset_asset(Preset::Average)
    }

    /// Loads glTF JSON or GLB bytes; `base` resolves external URIs; `label` names it in errors.
    pub fn from_slice(
        bytes: &[u8],
        base: Option<&Path>,
        label: &str,
    ) -> Result<Avatar, AvatarError> {
        let asset = anim::gltf_io::load_slice(bytes, base).map_err(|e| load_err(label, e))?;
        let gltf = gltf::Gltf::from_slice(bytes).map_err(|e| load_err(label, e))?;
        let gltf::Gltf { document, blob } = gltf;
        let buffers =
            gltf::import_buffers(&document, base, blob).map_err(|e| load_err(label, e))?;
        let main = asset
            .main_skin()
            .ok_or_else(|| AvatarError::NoMesh(format!("{label} has no skin (no skeleton)")))?;
        let skin_main = &asset.skins[main];
        let skeleton = skin_main.skeleton.clone();
        let node_to_joint: HashMap<usize, usize> = skin_main
            .joint_nodes
            .iter()
            .enumerate()
            .map(|(j, &n)| (n, j))
            .collect();
        let bind_inv: Vec<Mat4> = skeleton
            .joints
            .iter()
            .map(|j| j.inverse_bind.inverse())
            .collect();

        let mut mesh = SkinnedMesh::default();
        let mut skipped = 0;
        let mut had_normals = true;
        for node in document.nodes() {
            let Some(gmesh) = node.mesh() else { continue };
            // How vertices of this node reach the main skin's bind space.
            enum Binding {
                Skinned {
                    map: Vec<Option<usize>>,
                    ibm: Vec<Mat4>,
                },
                Rigid {
                    joint: usize,
                    to_bind: Mat4,
                },
            }
            let binding = if let Some(s) = node.skin() {
                let gs = &asset.skins[s.index()];
                let map = gs
                    .joint_nodes
                    .iter()
                    .map(|n| node_to_joint.get(n).copied())
                    .collect();
                let ibm = gs.skeleton.joints.iter().map(|j| j.inverse_bind).collect();
                Binding::Skinned { map, ibm }
            } else {
                // Nearest ancestor that is a joint of the main skin.
                let mut k = asset.nodes[node.index()].parent;
                let mut found = None;
                let mut guard = 0;
                while let Some(p) = k {
                    if let Some(&j) = node_to_joint.get(&p) {
                        found = Some((p, j));
                        break;
                    }
                    k = asset.nodes[p].parent;
                    guard += 1;
                    if guard > asset.nodes.len() {
                        break;
                    }
                }
                match found {
                    Some((pnode, j)) => {
                        let rel =
                            asset.node_world(pnode).inverse() * asset.node_world(node.index());
                        Binding::Rigid {
                            joint: j,
                            to_bind: bind_inv[j] * rel,
                        }
                    }
                    None => {
                        skipped += gmesh.primitives().len();
                        continue;
                    }
                }
            };
            for prim in gmesh.primitives() {
                if prim.mode() != gltf::mesh::Mode::Triangles {
                    skipped += 1;
                    continue;
                }
                let reader = prim.reader(|b| buffers.get(b.index()).map(|d| &d.0[..]));
                let Some(pos) = reader.read_positions() else {
                    skipped += 1;
                    continue;
                };
                let pos: Vec<Vec3> = pos.map(Vec3::from).collect();
                let n = pos.len();
                let nrm: Option<Vec<Vec3>> =
                    reader.read_normals().map(|it| it.map(Vec3::from).collect());
                let uv: Vec<Vec2> = reader
                    .read_tex_coords(0)
                    .map(|t| t.into_f32().map(Vec2::from).collect())
                    .unwrap_or_else(|| vec![Vec2::ZERO; n]);
                let first = mesh.positions.len() as u32;
                let idx: Vec<u32> = match reader.read_indices() {
                    Some(i) => i.into_u32().collect(),
                    None => (0..n as u32).collect(),
                };
                if idx.iter().any(|&i| i as usize >= n)
                    || nrm.as_ref().is_some_and(|v| v.len() != n)
                    || uv.len() != n
                {
                    return Err(load_err(
                        label,
                        "a mesh primitive has out-of-range indices or short attributes",
                    ));
                }
                had_normals &= nrm.is_some();
                match &binding {
                    Binding::Skinned { map, ibm } => {
                        let jr: Vec<[u16; 4]> = reader
                            .read_joints(0)
                            .map(|j| j.into_u16().collect())
                            .unwrap_or_else(|| vec![[0; 4]; n]);
                        let wr: Vec<[f32; 4]> = reader
                            .read_weights(0)
                            .map(|w| w.into_f32().collect())
                            .unwrap_or_else(|| vec![[1.0, 0.0, 0.0, 0.0]; n]);
                        if jr.len() != n || wr.len() != n {
                            return Err(load_err(
                                label,
                                "JOINTS_0 / WEIGHTS_0 shorter than POSITION",
                            ));
                        }
                        for v in 0..n {
                            let mut js = [0u16; 4];
                            let mut ws = [0f32; 4];
                            let mut best = (0usize, -1f32);
                            for k in 0..4 {
                                let local = jr[v][k] as usize;
                                let w = wr[v][k].max(0.0);
                                if let Some(Some(j)) = map.get(local) {
                                    js[k] = *j as u16;
                                    ws[k] = w;
                                    if w > best.1 {
                                        best = (k, w);
                                    }
                                }
                            }
                            let sum: f32 = ws.iter().sum();
                            if sum <= 0.0 {
                                return Err(load_err(
                                    label,
                                    "a vertex has no weight on any joint of the main skin",
                                ));
                            }
                            for w in &mut ws {
                                *w /= sum;
                            }
                            // Move into the main skin's bind space through the dominant joint.
                            let local = jr[v][best.0] as usize;
                            let j = js[best.0] as usize;
                            let corr = bind_inv[j] * ibm[local];
                            mesh.positions.push(corr.transform_point3(pos[v]));
                            let nm = Mat3::from_mat4(corr).inverse().transpose();
                            mesh.normals.push(
                                nrm.as_ref()
                                    .map_or(Vec3::Y, |nr| (nm * nr[v]).normalize_or_zero()),
                            );
                            mesh.joints.push(js);
                            mesh.weights.push(ws);
                        }
                    }
                    Binding::Rigid { joint, to_bind } => {
                        let nm = Mat3::from_mat4(*to_bind).inverse().transpose();
                        for v in 0..n {
                            mesh.positions.push(to_bind.transform_point3(pos[v]));
                            mesh.normals.push(
                                nrm.as_ref()
                                    .map_or(Vec3::Y, |nr| (nm * nr[v]).normalize_or_zero()),
                            );
                            mesh.joints.push([*joint as u16, 0, 0, 0]);
                            mesh.weights.push([1.0, 0.0, 0.0, 0.0]);
                        }
                    }
                }
                mesh.uvs.extend_from_slice(&uv);
                let first_index = mesh.indices.len();
                mesh.indices.extend(idx.iter().map(|i| i + first));
                let mat = prim.material();
                let pbr = mat.pbr_metallic_roughness();
                let texture = pbr.base_color_texture().map(|info| {
                    let img = info.texture().source();
                    let (uri, mime) = match img.source() {
                        gltf::image::Source::Uri { uri, mime_type } => {
                            (Some(uri.to_string()), mime_type.map(|m| m.to_string()))
                        }
                        gltf::image::Source::View { mime_type, .. } => {
                            (None, Some(mime_type.to_string()))
                        }
                    };
                    TextureRef {
                        image: img.index(),
                        uri,
                        mime_type: mime,
                        tex_coord: info.tex_coord(),
                    }
                });
                mesh.parts.push(MeshPart {
                    name: gmesh.name().map(str::to_string),
                    first_index,
                    index_count: idx.len(),
                    material: MaterialInfo {
                        name: mat.name().map(str::to_string),
                        base_colour: pbr.base_color_factor(),
                        texture,
                    },
                });
            }
        }
        if mesh.is_empty() {
            return Err(AvatarError::NoMesh(format!(
                "{label} has no mesh skinned or attached to its skeleton"
            )));
        }
        if !had_normals {
            // Recompute every normal from the triangles (cheap, and consistent across parts).
            let p64: Vec<glam::DVec3> = mesh.positions.iter().map(|p| p.as_dvec3()).collect();
            let tris: Vec<[u32; 3]> = mesh
                .indices
                .chunks_exact(3)
                .map(|t| [t[0], t[1], t[2]])
                .collect();
            mesh.normals = vertex_normals(&p64, &tris)
                .iter()
                .map(|n| n.as_vec3())
                .collect();
        }
        let roles = RoleMap::detect(&skeleton);
        let mut avatar = Avatar {
            source: label.to_string(),
            skeleton,
            roles,
            mesh,
            rest_positions: Vec::new(),
            rest_normals: Vec::new(),
            skipped_primitives: skipped,
        };
        let mut out = SkinnedPose::default();
        avatar.skin(&Pose::rest(&avatar.skeleton), &mut out);
        avatar.rest_positions = out.positions;
        avatar.rest_normals = out.normals;
        Ok(avatar)
    }

    /// The humanoid roles, or an error naming the missing ones (e.g. for a quadruped).
    pub fn humanoid_roles(&self) -> Result<&RoleMap, AvatarError> {
        self.roles
            .check_humanoid(&self.skeleton)
            .map_err(|e| AvatarError::NotHumanoid(e.to_string()))?;
        Ok(&self.roles)
    }

    /// Linear-blend skinning of the mesh for `pose` into `out` (allocates only the first time).
    pub fn skin(&self, pose: &Pose, out: &mut SkinnedPose) {
        self.skin_world(&pose.world, out);
    }

    /// Linear-blend skinning from joint world matrices (e.g. `PoseMotion::world`).
    pub fn skin_world(&self, world: &[Mat4], out: &mut SkinnedPose) {
        let nj = self.skeleton.len();
        out.matrices.resize(nj, Mat4::IDENTITY);
        for (j, m) in out.matrices.iter_mut().enumerate() {
            *m = world[j] * self.skeleton.joints[j].inverse_bind;
        }
        let n = self.mesh.len();
        out.positions.resize(n, Vec3::ZERO);
        out.normals.resize(n, Vec3::ZERO);
        let m = &self.mesh;
        for v in 0..n {
            let (js, ws) = (m.joints[v], m.weights[v]);
            let mut blend = out.matrices[js[0] as usize] * ws[0];
            for k in 1..4 {
                if ws[k] > 0.0 {
                    blend += out.matrices[js[k] as usize] * ws[k];
                }
            }
            out.positions[v] = blend.transform_point3(m.positions[v]);
            out.normals[v] = blend.transform_vector3(m.normals[v]).normalize_or_zero();
        }
    }
}
