//! glTF 2.0 import (.gltf with external or `data:` buffers, and .glb): every skin as a
//! [`Skeleton`], every animation as node-targeted channels, bindable to any skin as a [`Clip`].
//!
//! Robustness: every accessor is bounds-checked against its buffer view and buffer before it is
//! read, and the number of items read is compared with the declared count, so truncated or
//! inconsistent files give an [`AnimError`], never a panic.

use std::path::Path;

use glam::{Mat4, Quat, Vec3};
use gltf::animation::util::ReadOutputs;

use crate::clip::{Channel, ChannelValues, Clip, Interpolation};
use crate::error::AnimError;
use crate::skeleton::{Joint, Skeleton};
use crate::transform::Transform;

/// One node of the glTF scene graph (kept so callers can place rigid meshes parented to joints).
#[derive(Clone, Debug, PartialEq)]
pub struct GltfNode {
    /// Node name, if any.
    pub name: Option<String>,
    /// Parent node index.
    pub parent: Option<usize>,
    /// Local (rest) transform matrix (m).
    pub local: Mat4,
}

/// One skin of the file.
#[derive(Clone, Debug, PartialEq)]
pub struct GltfSkin {
    /// Skin name, if any.
    pub name: Option<String>,
    /// The skeleton; joint `i` is the skin's `joints[i]`, so `JOINTS_0` values index it directly.
    pub skeleton: Skeleton,
    /// glTF node index of each joint.
    pub joint_nodes: Vec<usize>,
}

/// One animation of the file, its channels targeting glTF NODE indices.
#[derive(Clone, Debug, PartialEq)]
pub struct GltfAnimation {
    /// Animation name, if any.
    pub name: Option<String>,
    /// Translation / rotation / scale channels; `Channel::target` is a glTF node index.
    pub channels: Vec<Channel>,
    /// Number of morph-target `weights` channels (not played here, counted for reports).
    pub weight_channels: usize,
    /// First key time over all channels, weights included (s).
    pub start_s: f32,
    /// Last key time over all channels, weights included (s).
    pub end_s: f32,
}

/// Everything animation-related in one glTF file.
#[derive(Clone, Debug, PartialEq)]
pub struct GltfAnimAsset {
    /// All nodes, indexed like the file.
    pub nodes: Vec<GltfNode>,
    /// All skins, in file order.
    pub skins: Vec<GltfSkin>,
    /// All animations, in file order.
    pub animations: Vec<GltfAnimation>,
}

impl GltfAnimation {
    /// `end_s - start_s` (s).
    pub fn duration(&self) -> f32 {
        self.end_s - self.start_s
    }
}

impl GltfAnimAsset {
    /// Animation `anim` bound to skin `skin` as a clip on that skin's joints: channels on nodes
    /// that are not joints of the skin are dropped. The span is the animation's full span.
    pub fn clip(&self, anim: usize, skin: usize) -> Option<Clip> {
        let a = self.animations.get(anim)?;
        let s = self.skins.get(skin)?;
        let channels = a
            .channels
            .iter()
            .filter_map(|c| {
                s.joint_nodes
                    .iter()
                    .position(|&n| n == c.target)
                    .map(|j| Channel {
                        target: j,
                        ..c.clone()
                    })
            })
            .collect();
        Some(Clip {
            name: a.name.clone(),
            channels,
            start_s: a.start_s,
            end_s: a.end_s,
        })
    }

    /// Index of the first animation with this name.
    pub fn animation_index(&self, name: &str) -> Option<usize> {
        self.animations
            .iter()
            .position(|a| a.name.as_deref() == Some(name))
    }

    /// Index of the skin with the most joints (the usual "main" skin; first on ties).
    pub fn main_skin(&self) -> Option<usize> {
        let mut best: Option<usize> = None;
        for (i, s) in self.skins.iter().enumerate() {
            if best.is_none_or(|b| s.skeleton.len() > self.skins[b].skeleton.len()) {
                best = Some(i);
            }
        }
        best
    }

    /// Scene-space rest world matrix of node `n` (product of local matrices up the parents).
    pub fn node_world(&self, n: usize) -> Mat4 {
        let mut m = Mat4::IDENTITY;
        let mut k = Some(n);
        let mut guard = 0;
        while let Some(i) = k {
            m = self.nodes[i].local * m;
            k = self.nodes[i].parent;
            guard += 1;
            if guard > self.nodes.len() {
                break;
            }
        }
        m
    }
}

impl GltfAnimAsset {
    /// Loads a .gltf or .glb file (external buffers resolved next to it).
    pub fn load(path: impl AsRef<Path>) -> Result<GltfAnimAsset, AnimError> {
        let path = path.as_ref();
        let bytes = std::fs::read(path).map_err(|e| AnimError::Io {
            path: path.display().to_string(),
            source: e,
        })?;
        Self::from_slice(&bytes, path.parent())
    }

    /// Loads glTF JSON or GLB bytes; `base` is the directory for external buffer URIs (None:
    /// only `data:` URIs and the GLB binary chunk can be used).
    pub fn from_slice(bytes: &[u8], base: Option<&Path>) -> Result<GltfAnimAsset, AnimError> {
        let (document, buffers) = parse_gltf(bytes, base)?;
        Self::from_document(&document, &buffers)
    }

    /// Builds the asset from an already-parsed document and its buffers (for callers that also
    /// read meshes with the `gltf` crate, after [`parse_gltf`]).
    pub fn from_document(
        doc: &gltf::Document,
        buffers: &[gltf::buffer::Data],
    ) -> Result<GltfAnimAsset, AnimError> {
        // A last line of defence: the checks below are meant to catch every bad input, but a
        // malformed file must never bring the program down.
        match std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| read_document(doc, buffers)))
        {
            Ok(r) => r,
            Err(_) => Err(AnimError::Invalid(
                "the glTF data could not be decoded".into(),
            )),
        }
    }
}

/// Parses and validates glTF JSON or GLB bytes and loads their buffers, without panicking on
/// malformed input (the `gltf` crate's own validation indexes a mesh's POSITION accessor before
/// range-checking it; that index is checked here first). Images are not decoded. Useful to any
/// caller that reads meshes from untrusted files.
pub fn parse_gltf(
    bytes: &[u8],
    base: Option<&Path>,
) -> Result<(gltf::Document, Vec<gltf::buffer::Data>), AnimError> {
    let parsed = std::panic::catch_unwind(|| {
        let gltf::Gltf { document, blob } = gltf::Gltf::from_slice_without_validation(bytes)
            .map_err(|e| AnimError::Gltf(e.to_string()))?;
        let root = document.into_json();
        let n_acc = root.accessors.len();
        for (mi, m) in root.meshes.iter().enumerate() {
            for (pi, p) in m.primitives.iter().enumerate() {
                for (_, a) in p.attributes.iter() {
                    if a.value() >= n_acc {
                        return Err(AnimError::Gltf(format!(
                            "meshes[{mi}].primitives[{pi}]: attribute accessor {} out of range",
                            a.value()
                        )));
                    }
                }
            }
        }
        let document =
            gltf::Document::from_json(root).map_err(|e| AnimError::Gltf(e.to_string()))?;
        Ok((document, blob))
    });
    let (document, blob) = match parsed {
        Ok(r) => r?,
        Err(_) => return Err(AnimError::Gltf("the glTF JSON could not be decoded".into())),
    };
    let buffers =
        gltf::import_buffers(&document, base, blob).map_err(|e| AnimError::Gltf(e.to_string()))?;
    Ok((document, buffers))
}

fn read_document(
    doc: &gltf::Document,
    buffers: &[gltf::buffer::Data],
) -> Result<GltfAnimAsset, AnimError> {
    let nodes = read_nodes(doc)?;
    let mut skins = Vec::new();
    for skin in doc.skins() {
        skins.push(read_skin(&skin, &nodes, buffers)?);
    }
    let mut animations = Vec::new();
    for anim in doc.animations() {
        animations.push(read_animation(&anim, buffers, nodes.len())?);
    }
    Ok(GltfAnimAsset {
        nodes,
        skins,
        animations,
    })
}

fn read_nodes(doc: &gltf::Document) -> Result<Vec<GltfNode>, AnimError> {
    let mut nodes: Vec<GltfNode> = doc
        .nodes()
        .map(|n| GltfNode {
            name: n.name().map(str::to_owned),
            parent: None,
            local: Mat4::from_cols_array_2d(&n.transform().matrix()),
        })
        .collect();
    for n in doc.nodes() {
        for c in n.children() {
            let ci = c.index();
            if ci >= nodes.len() {
                return Err(AnimError::Invalid(format!(
                    "node {} has child {ci} out of range",
                    n.index()
                )));
            }
            if nodes[ci].parent.is_some() || ci == n.index() {
                return Err(AnimError::Invalid(format!(
                    "node {ci} has more than one parent"
                )));
            }
            nodes[ci].parent = Some(n.index());
        }
    }
    // Cycle check.
    for i in 0..nodes.len() {
        let mut k = nodes[i].parent;
        let mut steps = 0;
        while let Some(p) = k {
            steps += 1;
            if steps > nodes.len() {
                return Err(AnimError::Invalid(format!(
                    "node hierarchy has a cycle through node {i}"
                )));
            }
            k = nodes[p].parent;
        }
    }
    for (i, n) in nodes.iter().enumerate() {
        if !n.local.is_finite() {
            return Err(AnimError::Invalid(format!(
                "node {i} has a non-finite transform"
            )));
        }
    }
    Ok(nodes)
}

/// Checks that an accessor's bytes lie inside its view and buffer.
fn check_accessor(acc: &gltf::Accessor, buffers: &[gltf::buffer::Data]) -> Result<(), AnimError> {
    let what = || format!("accessor {}", acc.index());
    if acc.count() == 0 {
        return Err(AnimError::Invalid(format!("{} has no elements", what())));
    }
    if acc.sparse().is_some() {
        // Sparse accessors: the gltf reader bounds-checks slices itself; the read count is
        // compared afterwards.
        return Ok(());
    }
    let view = acc
        .view()
        .ok_or_else(|| AnimError::Invalid(format!("{} has no buffer view", what())))?;
    let buf = buffers
        .get(view.buffer().index())
        .ok_or_else(|| AnimError::Invalid(format!("{} refers to a missing buffer", what())))?;
    let elem = acc.size();
    let stride = view.stride().unwrap_or(elem);
    let view_end = view.offset().checked_add(view.length());
    let need = acc
        .offset()
        .checked_add(stride.saturating_mul(acc.count() - 1))
        .and_then(|x| x.checked_add(elem));
    match (view_end, need) {
        (Some(ve), Some(nd)) if ve <= buf.len() && nd <= view.length() => Ok(()),
        _ => Err(AnimError::Invalid(format!(
            "{} runs past the end of its buffer view or buffer (file truncated?)",
            what()
        ))),
    }
}

/// Checks an accessor's element type before the gltf reader (which asserts on it) sees it.
fn check_kind(
    acc: &gltf::Accessor,
    dims: gltf::accessor::Dimensions,
    types: &[gltf::accessor::DataType],
    what: &str,
) -> Result<(), AnimError> {
    if acc.dimensions() != dims || !types.contains(&acc.data_type()) {
        return Err(AnimError::Invalid(format!(
            "accessor {} ({what}) is {:?} of {:?}, expected {:?} of {:?}",
            acc.index(),
            acc.dimensions(),
            acc.data_type(),
            dims,
            types
        )));
    }
    Ok(())
}

fn buffer_getter<'s>(
    buffers: &'s [gltf::buffer::Data],
) -> impl Clone + for<'a> Fn(gltf::Buffer<'a>) -> Option<&'s [u8]> {
    move |b: gltf::Buffer<'_>| buffers.get(b.index()).map(|d| &d.0[..])
}

fn read_skin(
    skin: &gltf::Skin,
    nodes: &[GltfNode],
    buffers: &[gltf::buffer::Data],
) -> Result<GltfSkin, AnimError> {
    let joint_nodes: Vec<usize> = skin.joints().map(|n| n.index()).collect();
    if joint_nodes.is_empty() {
        return Err(AnimError::Invalid(format!(
            "skin {} has no joints",
            skin.index()
        )));
    }
    for (k, &n) in joint_nodes.iter().enumerate() {
        if n >= nodes.len() {
            return Err(AnimError::Invalid(format!(
                "skin {} joint {k} is not a node",
                skin.index()
            )));
        }
        if joint_nodes[..k].contains(&n) {
            return Err(AnimError::Invalid(format!(
                "skin {} lists node {n} twice",
                skin.index()
            )));
        }
    }
    let ibm: Vec<Mat4> = match skin.inverse_bind_matrices() {
        Some(acc) => {
            check_accessor(&acc, buffers)?;
            check_kind(
                &acc,
                gltf::accessor::Dimensions::Mat4,
                &[gltf::accessor::DataType::F32],
                "inverse bind matrices",
            )?;
            let reader = skin.reader(buffer_getter(buffers));
            let v: Vec<Mat4> = reader
                .read_inverse_bind_matrices()
                .ok_or_else(|| AnimError::Invalid("inverse bind matrices unreadable".into()))?
                .map(|m| Mat4::from_cols_array_2d(&m))
                .collect();
            if v.len() < joint_nodes.len() {
                return Err(AnimError::Invalid(format!(
                    "skin {}: {} inverse bind matrices for {} joints",
                    skin.index(),
                    v.len(),
                    joint_nodes.len()
                )));
            }
            v
        }
        None => vec![Mat4::IDENTITY; joint_nodes.len()],
    };
    let mut joints = Vec::with_capacity(joint_nodes.len());
    let mut pre = Vec::with_capacity(joint_nodes.len());
    for (k, &n) in joint_nodes.iter().enumerate() {
        // Walk up through non-joint ancestors, folding their transforms into `pre`.
        let mut p = Mat4::IDENTITY;
        let mut a = nodes[n].parent;
        let mut parent = None;
        while let Some(ai) = a {
            if let Some(j) = joint_nodes.iter().position(|&x| x == ai) {
                parent = Some(j);
                break;
            }
            p = nodes[ai].local * p;
            a = nodes[ai].parent;
        }
        joints.push(Joint {
            name: nodes[n].name.clone().unwrap_or_default(),
            parent,
            rest: Transform::from_mat4(nodes[n].local),
            inverse_bind: ibm[k],
        });
        pre.push(p);
    }
    let skeleton = Skeleton::with_pre_transforms(joints, pre)?;
    Ok(GltfSkin {
        name: skin.name().map(str::to_owned),
        skeleton,
        joint_nodes,
    })
}

fn read_animation(
    anim: &gltf::Animation,
    buffers: &[gltf::buffer::Data],
    node_count: usize,
) -> Result<GltfAnimation, AnimError> {
    let aname = || {
        format!(
            "animation {} ({})",
            anim.index(),
            anim.name().unwrap_or("unnamed")
        )
    };
    let mut channels = Vec::new();
    let mut weight_channels = 0;
    let mut start = f32::INFINITY;
    let mut end = f32::NEG_INFINITY;
    for ch in anim.channels() {
        let sampler = ch.sampler();
        let input = sampler.input();
        let output = sampler.output();
        check_accessor(&input, buffers)?;
        check_accessor(&output, buffers)?;
        {
            use gltf::accessor::{DataType as T, Dimensions as D};
            use gltf::animation::Property as P;
            check_kind(&input, D::Scalar, &[T::F32], "key times")?;
            match ch.target().property() {
                P::Translation | P::Scale => check_kind(&output, D::Vec3, &[T::F32], "key values")?,
                P::Rotation => check_kind(
                    &output,
                    D::Vec4,
                    &[T::F32, T::I8, T::U8, T::I16, T::U16],
                    "key values",
                )?,
                P::MorphTargetWeights => check_kind(
                    &output,
                    D::Scalar,
                    &[T::F32, T::I8, T::U8, T::I16, T::U16],
                    "key values",
                )?,
            }
        }
        let node = ch.target().node().index();
        if node >= node_count {
            return Err(AnimError::Invalid(format!(
                "{}: channel targets a missing node",
                aname()
            )));
        }
        let reader = ch.reader(buffer_getter(buffers));
        let times: Vec<f32> = reader
            .read_inputs()
            .ok_or_else(|| AnimError::Invalid(format!("{}: key times unreadable", aname())))?
            .collect();
        if times.len() != input.count() {
            return Err(AnimError::Invalid(format!(
                "{}: key times truncated",
                aname()
            )));
        }
        if let (Some(a), Some(b)) = (times.first(), times.last()) {
            start = start.min(*a);
            end = end.max(*b);
        }
        let interpolation = match sampler.interpolation() {
            gltf::animation::Interpolation::Linear => Interpolation::Linear,
            gltf::animation::Interpolation::Step => Interpolation::Step,
            gltf::animation::Interpolation::CubicSpline => Interpolation::CubicSpline,
        };
        let outputs = reader
            .read_outputs()
            .ok_or_else(|| AnimError::Invalid(format!("{}: key values unreadable", aname())))?;
        let values = match outputs {
            ReadOutputs::Translations(it) => {
                ChannelValues::Translation(it.map(Vec3::from).collect())
            }
            ReadOutputs::Scales(it) => ChannelValues::Scale(it.map(Vec3::from).collect()),
            ReadOutputs::Rotations(r) => {
                ChannelValues::Rotation(r.into_f32().map(Quat::from_array).collect())
            }
            ReadOutputs::MorphTargetWeights(_) => {
                weight_channels += 1;
                continue;
            }
        };
        let c = Channel {
            target: node,
            interpolation,
            times,
            values,
        };
        c.validate()
            .map_err(|e| AnimError::Invalid(format!("{}: {e}", aname())))?;
        channels.push(c);
    }
    if !start.is_finite() {
        start = 0.0;
        end = 0.0;
    }
    Ok(GltfAnimation {
        name: anim.name().map(str::to_owned),
        channels,
        weight_channels,
        start_s: start,
        end_s: end,
    })
}
