//! Writing a generated avatar as a binary glTF (`.glb`) with gltf-json: one skinned mesh
//! primitive (positions, normals, JOINTS_0, WEIGHTS_0), one skin with inverse bind matrices, the
//! joint node hierarchy and a skin-colour material.

use gltf_json as json;
use json::validation::{Checked::Valid, USize64};

use crate::error::AvatarError;
use crate::parametric::{GeneratedAvatar, JOINT_NAMES, JOINT_PARENTS, SKIN_COLOUR};

fn pad4(buf: &mut Vec<u8>, byte: u8) {
    while buf.len() % 4 != 0 {
        buf.push(byte);
    }
}

/// Little-endian bytes of `values` (glTF's byte order).
fn f32_bytes(values: impl Iterator<Item = f32>) -> Vec<u8> {
    values.flat_map(f32::to_le_bytes).collect()
}

/// Encodes `avatar` as GLB bytes.
pub fn to_glb(avatar: &GeneratedAvatar, name: &str) -> Result<Vec<u8>, AvatarError> {
    let mut root = json::Root {
        asset: json::Asset {
            generator: Some("hula-cad body-capsules parametric avatar".into()),
            ..Default::default()
        },
        ..Default::default()
    };
    let mut bin: Vec<u8> = Vec::new();
    let buffer = root.push(json::Buffer {
        byte_length: USize64(0),
        name: None,
        uri: None,
        extensions: None,
        extras: Default::default(),
    });
    // Appends raw bytes as a buffer view and an accessor over it.
    let mut add = |root: &mut json::Root,
                   bytes: &[u8],
                   count: usize,
                   ty: json::accessor::Type,
                   ct: json::accessor::ComponentType,
                   target: Option<json::buffer::Target>,
                   min_max: Option<(serde_json::Value, serde_json::Value)>| {
        pad4(&mut bin, 0);
        let offset = bin.len();
        bin.extend_from_slice(bytes);
        let view = root.push(json::buffer::View {
            buffer,
            byte_length: USize64(bytes.len() as u64),
            byte_offset: Some(USize64(offset as u64)),
            byte_stride: None,
            name: None,
            target: target.map(Valid),
            extensions: None,
            extras: Default::default(),
        });
        let (min, max) = match min_max {
            Some((a, b)) => (Some(a), Some(b)),
            None => (None, None),
        };
        root.push(json::Accessor {
            buffer_view: Some(view),
            byte_offset: Some(USize64(0)),
            count: USize64(count as u64),
            component_type: Valid(json::accessor::GenericComponentType(ct)),
            extensions: None,
            extras: Default::default(),
            type_: Valid(ty),
            min,
            max,
            name: None,
            normalized: false,
            sparse: None,
        })
    };
    use json::accessor::{ComponentType as C, Type as T};
    use json::buffer::Target;
    let n = avatar.positions.len();
    let mut pos = Vec::with_capacity(n * 12);
    let mut lo = [f32::INFINITY; 3];
    let mut hi = [f32::NEG_INFINITY; 3];
    for p in &avatar.positions {
        for (k, c) in p.to_array().into_iter().enumerate() {
            pos.extend_from_slice(&c.to_le_bytes());
            lo[k] = lo[k].min(c);
            hi[k] = hi[k].max(c);
        }
    }
    let pos_acc = add(
        &mut root,
        &pos,
        n,
        T::Vec3,
        C::F32,
        Some(Target::ArrayBuffer),
        Some((serde_json::json!(lo), serde_json::json!(hi))),
    );
    let nrm = f32_bytes(avatar.normals.iter().flat_map(|v| v.to_array()));
    let nrm_acc = add(
        &mut root,
        &nrm,
        n,
        T::Vec3,
        C::F32,
        Some(Target::ArrayBuffer),
        None,
    );
    // Joint indices fit in a byte (22 joints).
    let mut jts = Vec::with_capacity(n * 4);
    for j in &avatar.joints {
        for c in j {
            jts.push(
                u8::try_from(*c)
                    .map_err(|_| AvatarError::Write(format!("joint index {c} > 255")))?,
            );
        }
    }
    let jts_acc = add(
        &mut root,
        &jts,
        n,
        T::Vec4,
        C::U8,
        Some(Target::ArrayBuffer),
        None,
    );
    let wts = f32_bytes(avatar.weights.iter().flatten().copied());
    let wts_acc = add(
        &mut root,
        &wts,
        n,
        T::Vec4,
        C::F32,
        Some(Target::ArrayBuffer),
        None,
    );
    // 16-bit indices when the vertex count allows (smaller files).
    let small = n <= u16::MAX as usize;
    let mut idx = Vec::with_capacity(avatar.indices.len() * if small { 2 } else { 4 });
    for i in &avatar.indices {
        if small {
            idx.extend_from_slice(&(*i as u16).to_le_bytes());
        } else {
            idx.extend_from_slice(&i.to_le_bytes());
        }
    }
    let ct = if small { C::U16 } else { C::U32 };
    let idx_acc = add(
        &mut root,
        &idx,
        avatar.indices.len(),
        T::Scalar,
        ct,
        Some(Target::ElementArrayBuffer),
        None,
    );
    // Inverse bind matrices: joints are translations only at bind, so IBM = translate(-p).
    let ibm = f32_bytes(
        avatar
            .joint_positions
            .iter()
            .flat_map(|p| glam::Mat4::from_translation(-*p).to_cols_array()),
    );
    let ibm_acc = add(
        &mut root,
        &ibm,
        JOINT_NAMES.len(),
        T::Mat4,
        C::F32,
        None,
        None,
    );

    let material = root.push(json::Material {
        name: Some("skin".into()),
        pbr_metallic_roughness: json::material::PbrMetallicRoughness {
            base_color_factor: json::material::PbrBaseColorFactor(SKIN_COLOUR),
            metallic_factor: json::material::StrengthFactor(0.0),
            roughness_factor: json::material::StrengthFactor(0.7),
            ..Default::default()
        },
        ..Default::default()
    });
    let mut attributes = std::collections::BTreeMap::new();
    attributes.insert(Valid(json::mesh::Semantic::Positions), pos_acc);
    attributes.insert(Valid(json::mesh::Semantic::Normals), nrm_acc);
    attributes.insert(Valid(json::mesh::Semantic::Joints(0)), jts_acc);
    attributes.insert(Valid(json::mesh::Semantic::Weights(0)), wts_acc);
    let mesh = root.push(json::Mesh {
        extensions: None,
        extras: Default::default(),
        name: Some(format!("{name} body")),
        primitives: vec![json::mesh::Primitive {
            attributes,
            extensions: None,
            extras: Default::default(),
            indices: Some(idx_acc),
            material: Some(material),
            mode: Valid(json::mesh::Mode::Triangles),
            targets: None,
        }],
        weights: None,
    });
    // Joint nodes: pushed in skin order so node index = joint index.
    let mut nodes = Vec::new();
    for (j, jname) in JOINT_NAMES.iter().enumerate() {
        let local = match JOINT_PARENTS[j] {
            Some(p) => avatar.joint_positions[j] - avatar.joint_positions[p],
            None => avatar.joint_positions[j],
        };
        nodes.push(root.push(json::Node {
            name: Some((*jname).to_string()),
            translation: Some(local.to_array()),
            ..Default::default()
        }));
    }
    for (j, node) in nodes.iter().enumerate() {
        let children: Vec<_> = (0..JOINT_NAMES.len())
            .filter(|&c| JOINT_PARENTS[c] == Some(j))
            .map(|c| nodes[c])
            .collect();
        if !children.is_empty() {
            root.nodes[node.value()].children = Some(children);
        }
    }
    let skin = root.push(json::Skin {
        extensions: None,
        extras: Default::default(),
        inverse_bind_matrices: Some(ibm_acc),
        joints: nodes.clone(),
        name: Some("mixamorig".into()),
        skeleton: Some(nodes[0]),
    });
    let mesh_node = root.push(json::Node {
        name: Some(name.to_string()),
        mesh: Some(mesh),
        skin: Some(skin),
        ..Default::default()
    });
    let scene = root.push(json::Scene {
        extensions: None,
        extras: Default::default(),
        name: Some(name.to_string()),
        nodes: vec![nodes[0], mesh_node],
    });
    root.scene = Some(scene);
    pad4(&mut bin, 0);
    root.buffers[0].byte_length = USize64(bin.len() as u64);

    let mut js = root
        .to_vec()
        .map_err(|e| AvatarError::Write(e.to_string()))?;
    pad4(&mut js, b' ');
    let total = 12 + 8 + js.len() + 8 + bin.len();
    let mut out = Vec::with_capacity(total);
    out.extend_from_slice(b"glTF");
    out.extend_from_slice(&2u32.to_le_bytes());
    out.extend_from_slice(&(total as u32).to_le_bytes());
    out.extend_from_slice(&(js.len() as u32).to_le_bytes());
    out.extend_from_slice(b"JSON");
    out.extend_from_slice(&js);
    out.extend_from_slice(&(bin.len() as u32).to_le_bytes());
    out.extend_from_slice(b"BIN\0");
    out.extend_from_slice(&bin);
    Ok(out)
}

/// Generates the avatar of every preset and writes `<dir>/<preset>.glb`; returns the paths.
pub fn write_preset_avatars(dir: &std::path::Path) -> Result<Vec<std::path::PathBuf>, AvatarError> {
    std::fs::create_dir_all(dir)
        .map_err(|e| AvatarError::Write(format!("{}: {e}", dir.display())))?;
    let mut out = Vec::new();
    for p in crate::measurements::Preset::ALL {
        let generated = crate::parametric::generate(&p.measurements());
        let bytes = to_glb(&generated, p.name())?;
        let path = dir.join(format!("{}.glb", p.name()));
        std::fs::write(&path, bytes)
            .map_err(|e| AvatarError::Write(format!("{}: {e}", path.display())))?;
        out.push(path);
    }
    Ok(out)
}
