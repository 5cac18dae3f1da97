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

use anim::{GltfAnimAsset, Pose, RoleMap, Skeleton};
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
    /// Where it came from (a path, or `"preset:<name>"`).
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

/// Largest avatar file read, bytes (256 MiB; the default avatars are under 1 MB). A bigger
/// file, or a GLB declaring a bigger length, is refused before reading.
pub const MAX_AVATAR_BYTES: u64 = 256 << 20;

/// The bytes of the regular file at `path`, refusing before any read what is not a regular
/// file (a FIFO would block, `/dev/zero` never ends), a file over [`MAX_AVATAR_BYTES`], and a
/// GLB whose header declares a length other than the file's.
fn read_avatar_file(path: &Path, label: &str) -> Result<Vec<u8>, AvatarError> {
    use std::io::Read;
    let meta = std::fs::metadata(path).map_err(|e| load_err(label, e))?;
    if !meta.is_file() {
        return Err(load_err(label, "not a regular file"));
    }
    let too_large = |size: u64| {
        load_err(
            label,
            format!("{size} bytes is more than an avatar file can be ({MAX_AVATAR_BYTES} bytes)"),
        )
    };
    if meta.len() > MAX_AVATAR_BYTES {
        return Err(too_large(meta.len()));
    }
    let mut bytes = Vec::with_capacity(meta.len() as usize);
    std::fs::File::open(path)
        .and_then(|f| f.take(MAX_AVATAR_BYTES + 1).read_to_end(&mut bytes))
        .map_err(|e| load_err(label, e))?;
    if bytes.len() as u64 > MAX_AVATAR_BYTES {
        return Err(too_large(bytes.len() as u64));
    }
    if bytes.len() >= 12 && &bytes[..4] == b"glTF" {
        let declared = u32::from_le_bytes([bytes[8], bytes[9], bytes[10], bytes[11]]) as u64;
        if declared != bytes.len() as u64 {
            return Err(load_err(
                label,
                format!(
                    "the GLB header declares {declared} bytes, the file has {}",
                    bytes.len()
                ),
            ));
        }
    }
    Ok(bytes)
}

impl Avatar {
    /// Loads a .gltf or .glb avatar file: only a regular file of at most
    /// [`MAX_AVATAR_BYTES`] is read.
    pub fn load(path: impl AsRef<Path>) -> Result<Avatar, AvatarError> {
        let path = path.as_ref();
        let label = path.display().to_string();
        let bytes = read_avatar_file(path, &label)?;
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
        let (document, buffers) = anim::parse_gltf(bytes, base).map_err(|e| load_err(label, e))?;
        let asset =
            GltfAnimAsset::from_document(&document, &buffers).map_err(|e| load_err(label, e))?;
        let main = asset
            .main_skin()
            .ok_or_else(|| AvatarError::NoMesh(format!("{label} has no skin (no skeleton)")))?;
        let main_skin = MainSkin::new(&asset, main);
        let mut mesh = SkinnedMesh::default();
        let mut skipped = 0;
        let mut had_normals = true;
        for node in document.nodes() {
            let Some(gmesh) = node.mesh() else { continue };
            let Some(binding) = main_skin.binding(&node) else {
                skipped += gmesh.primitives().len();
                continue;
            };
            for prim in gmesh.primitives() {
                let skinned = matches!(binding, Binding::Skinned { .. });
                let Some(data) = read_primitive(&prim, &buffers, skinned, label)? else {
                    skipped += 1;
                    continue;
                };
                had_normals &= data.normals.is_some();
                let first = mesh.positions.len() as u32;
                match &binding {
                    Binding::Skinned { map, ibm } => {
                        mesh.push_skinned(&data, map, ibm, &main_skin.bind_inv, label)?
                    }
                    Binding::Rigid { joint, to_bind } => mesh.push_rigid(&data, *joint, to_bind),
                }
                mesh.uvs.extend_from_slice(&data.uvs);
                let first_index = mesh.indices.len();
                mesh.indices.extend(data.indices.iter().map(|i| i + first));
                mesh.parts.push(MeshPart {
                    name: gmesh.name().map(str::to_string),
                    first_index,
                    index_count: data.indices.len(),
                    material: material_info(&prim.material()),
                });
            }
        }
        if mesh.is_empty() {
            return Err(AvatarError::NoMesh(format!(
                "{label} has no mesh skinned or attached to its skeleton"
            )));
        }
        if !had_normals {
            mesh.recompute_normals();
        }
        let skeleton = main_skin.skeleton.clone();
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

/// The main skin of a glTF asset as the mesh reader needs it: its skeleton, which node is which
/// of its joints, and each joint's bind matrix.
struct MainSkin<'a> {
    asset: &'a GltfAnimAsset,
    skeleton: &'a Skeleton,
    node_to_joint: HashMap<usize, usize>,
    /// Bind (joint-to-model) matrix of each joint: the inverse of its inverse bind matrix.
    bind_inv: Vec<Mat4>,
}

/// How the vertices of a mesh node reach the main skin's bind space.
enum Binding {
    /// Skinned by a skin: `map` takes its joints to the main skin's, `ibm` are its inverse bind
    /// matrices.
    Skinned {
        map: Vec<Option<usize>>,
        ibm: Vec<Mat4>,
    },
    /// A rigid mesh carried by `joint`; `to_bind` takes its vertices to bind space.
    Rigid { joint: usize, to_bind: Mat4 },
}

impl<'a> MainSkin<'a> {
    fn new(asset: &'a GltfAnimAsset, main: usize) -> Self {
        let skin = &asset.skins[main];
        let node_to_joint = skin
            .joint_nodes
            .iter()
            .enumerate()
            .map(|(j, &n)| (n, j))
            .collect();
        let bind_inv = skin
            .skeleton
            .joints
            .iter()
            .map(|j| j.inverse_bind.inverse())
            .collect();
        Self {
            asset,
            skeleton: &skin.skeleton,
            node_to_joint,
            bind_inv,
        }
    }

    /// How `node`'s mesh is bound: through its own skin, or rigidly to its nearest ancestor that
    /// is a joint of the main skin; None when it hangs from no such joint.
    fn binding(&self, node: &gltf::Node) -> Option<Binding> {
        let asset = self.asset;
        if let Some(s) = node.skin() {
            let gs = &asset.skins[s.index()];
            let map = gs
                .joint_nodes
                .iter()
                .map(|n| self.node_to_joint.get(n).copied())
                .collect();
            let ibm = gs.skeleton.joints.iter().map(|j| j.inverse_bind).collect();
            return Some(Binding::Skinned { map, ibm });
        }
        let mut k = asset.nodes[node.index()].parent;
        let mut guard = 0;
        while let Some(p) = k {
            if let Some(&j) = self.node_to_joint.get(&p) {
                let rel = asset.node_world(p).inverse() * asset.node_world(node.index());
                return Some(Binding::Rigid {
                    joint: j,
                    to_bind: self.bind_inv[j] * rel,
                });
            }
            k = asset.nodes[p].parent;
            guard += 1;
            if guard > asset.nodes.len() {
                break;
            }
        }
        None
    }
}

/// The vertex attributes of one triangle primitive, checked against each other.
struct Primitive {
    positions: Vec<Vec3>,
    normals: Option<Vec<Vec3>>,
    /// TEXCOORD_0, zero when absent.
    uvs: Vec<Vec2>,
    /// Triangle list into the primitive's vertices.
    indices: Vec<u32>,
    /// JOINTS_0 and WEIGHTS_0 (read for skinned primitives only; defaults when absent).
    joints: Vec<[u16; 4]>,
    weights: Vec<[f32; 4]>,
}

/// Reads a primitive's attributes; None when it is to be skipped (not triangles, or without
/// positions); an error when its indices or attributes do not fit its positions.
fn read_primitive(
    prim: &gltf::Primitive,
    buffers: &[gltf::buffer::Data],
    skinned: bool,
    label: &str,
) -> Result<Option<Primitive>, AvatarError> {
    if prim.mode() != gltf::mesh::Mode::Triangles {
        return Ok(None);
    }
    let reader = prim.reader(|b| buffers.get(b.index()).map(|d| &d.0[..]));
    let Some(pos) = reader.read_positions() else {
        return Ok(None);
    };
    let positions: Vec<Vec3> = pos.map(Vec3::from).collect();
    let n = positions.len();
    let normals: Option<Vec<Vec3>> = reader.read_normals().map(|it| it.map(Vec3::from).collect());
    let uvs: Vec<Vec2> = reader
        .read_tex_coords(0)
        .map(|t| t.into_f32().map(Vec2::from).collect())
        .unwrap_or_else(|| vec![Vec2::ZERO; n]);
    let indices: Vec<u32> = match reader.read_indices() {
        Some(i) => i.into_u32().collect(),
        None => (0..n as u32).collect(),
    };
    if indices.iter().any(|&i| i as usize >= n)
        || normals.as_ref().is_some_and(|v| v.len() != n)
        || uvs.len() != n
    {
        return Err(load_err(
            label,
            "a mesh primitive has out-of-range indices or short attributes",
        ));
    }
    let (joints, weights) = if skinned {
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
        (jr, wr)
    } else {
        (Vec::new(), Vec::new())
    };
    Ok(Some(Primitive {
        positions,
        normals,
        uvs,
        indices,
        joints,
        weights,
    }))
}

/// The material of a primitive: name, base colour and base-colour texture.
fn material_info(mat: &gltf::Material) -> MaterialInfo {
    let pbr = mat.pbr_metallic_roughness();
    let texture = pbr.base_color_texture().map(|info| {
        let img = info.texture().source();
        let (uri, mime) = match img.source() {
            gltf::image::Source::Uri { uri, mime_type } => {
                (Some(uri.to_string()), mime_type.map(|m| m.to_string()))
            }
            gltf::image::Source::View { mime_type, .. } => (None, Some(mime_type.to_string())),
        };
        TextureRef {
            image: img.index(),
            uri,
            mime_type: mime,
            tex_coord: info.tex_coord(),
        }
    });
    MaterialInfo {
        name: mat.name().map(str::to_string),
        base_colour: pbr.base_color_factor(),
        texture,
    }
}

impl SkinnedMesh {
    /// Appends the vertices of a skinned primitive: its joints mapped to the main skin's
    /// (`map`), weights normalised, and moved into the main skin's bind space through each
    /// vertex's dominant joint (`bind_inv[j] · ibm[local]`).
    fn push_skinned(
        &mut self,
        data: &Primitive,
        map: &[Option<usize>],
        ibm: &[Mat4],
        bind_inv: &[Mat4],
        label: &str,
    ) -> Result<(), AvatarError> {
        let (jr, wr) = (&data.joints, &data.weights);
        for v in 0..data.positions.len() {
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
            let local = jr[v][best.0] as usize;
            let j = js[best.0] as usize;
            let corr = bind_inv[j] * ibm[local];
            let nm = Mat3::from_mat4(corr).inverse().transpose();
            self.push_vertex(data, v, corr, nm, js, ws);
        }
        Ok(())
    }

    /// Appends the vertices of a rigid primitive carried by `joint` with weight 1.
    fn push_rigid(&mut self, data: &Primitive, joint: usize, to_bind: &Mat4) {
        let nm = Mat3::from_mat4(*to_bind).inverse().transpose();
        for v in 0..data.positions.len() {
            self.push_vertex(
                data,
                v,
                *to_bind,
                nm,
                [joint as u16, 0, 0, 0],
                [1.0, 0.0, 0.0, 0.0],
            );
        }
    }

    /// Appends vertex `v` of `data` moved by `to_bind` (normal by `nm`), with its joints and
    /// weights. A missing normal is +Y until [`SkinnedMesh::recompute_normals`].
    fn push_vertex(
        &mut self,
        data: &Primitive,
        v: usize,
        to_bind: Mat4,
        nm: Mat3,
        joints: [u16; 4],
        weights: [f32; 4],
    ) {
        self.positions
            .push(to_bind.transform_point3(data.positions[v]));
        self.normals.push(
            data.normals
                .as_ref()
                .map_or(Vec3::Y, |nr| (nm * nr[v]).normalize_or_zero()),
        );
        self.joints.push(joints);
        self.weights.push(weights);
    }

    /// Recomputes every normal from the triangles (cheap, and consistent across parts).
    fn recompute_normals(&mut self) {
        let p64: Vec<glam::DVec3> = self.positions.iter().map(|p| p.as_dvec3()).collect();
        let tris: Vec<[u32; 3]> = self
            .indices
            .chunks_exact(3)
            .map(|t| [t[0], t[1], t[2]])
            .collect();
        self.normals = vertex_normals(&p64, &tris)
            .iter()
            .map(|n| n.as_vec3())
            .collect();
    }
}
