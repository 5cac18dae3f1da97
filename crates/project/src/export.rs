//! The simulated skirt as an animated glTF 2.0 binary (.glb) that any glTF viewer plays.
//!
//! The skirt is one mesh whose base shape is the first recorded frame; every later frame is a
//! morph target (position and normal offsets from the base), and one animation channel drives
//! the mesh weights so that exactly one target is fully on at its frame's time, with linear
//! blending between neighbouring frames. This is the standard glTF way of playing back
//! vertex-cached cloth. Sampling at about 30 frames per second keeps the file small.
//!
//! [`SkirtRecorder`] samples a running [`Scene`]'s skirt into a [`SkirtClip`] on the
//! [`ExportMesh`] (simulation resolution, the seam column doubled for the print).

use crate::scene::Scene;
use serde_json::{Value, json};
use std::path::Path;

/// Why a clip could not be written.
#[derive(Debug, thiserror::Error)]
pub enum ExportError {
    /// Nothing was recorded.
    #[error("the skirt clip has no frames")]
    Empty,
    /// A frame had another number of points than the mesh.
    #[error("frame {frame} has {got} points, the mesh has {expected}")]
    PointCount {
        /// Index of the frame.
        frame: usize,
        /// Points in that frame.
        got: usize,
        /// Points of the mesh.
        expected: usize,
    },
    /// The file could not be written.
    #[error("cannot write {path}: {source}")]
    Write {
        /// The .glb path.
        path: String,
        /// The operating system's reason.
        source: std::io::Error,
    },
}

/// A recording of the skirt over time, to be written as .glb.
#[derive(Clone, Debug)]
pub struct SkirtClip {
    sample_fps: f64,
    indices: Vec<u32>,
    uvs: Vec<[f32; 2]>,
    base_color: [f32; 4],
    times: Vec<f32>,
    positions: Vec<Vec<[f32; 3]>>,
    normals: Vec<Vec<[f32; 3]>>,
}

impl SkirtClip {
    /// An empty clip of a mesh with these triangle `indices` and texture coordinates `uvs` (one
    /// per point), sampled at `sample_fps` frames per second (e.g. 30).
    pub fn new(indices: Vec<u32>, uvs: Vec<[f32; 2]>, sample_fps: f64) -> Self {
        Self {
            sample_fps: sample_fps.max(1e-3),
            indices,
            uvs,
            base_color: [0.8, 0.2, 0.2, 1.0],
            times: Vec::new(),
            positions: Vec::new(),
            normals: Vec::new(),
        }
    }

    /// Sets the material colour (linear RGBA) shown by viewers.
    pub fn with_base_color(mut self, rgba: [f32; 4]) -> Self {
        self.base_color = rgba;
        self
    }

    /// True when a frame at time `t` (s) is due: the first one, or when `t` has reached the next
    /// sample time (less half a simulation frame `frame_dt`, so that rounding never skips one).
    pub fn wants(&self, t: f64, frame_dt: f64) -> bool {
        match self.times.last() {
            None => true,
            Some(_) => t + 0.5 * frame_dt >= self.times.len() as f64 / self.sample_fps,
        }
    }

    /// Records the skirt at time `t` (s): positions (m) and unit normals, one per point.
    pub fn push(&mut self, t: f64, positions: &[[f32; 3]], normals: &[[f32; 3]]) {
        self.times.push(t as f32);
        self.positions.push(positions.to_vec());
        self.normals.push(normals.to_vec());
    }

    /// Number of recorded frames.
    pub fn frame_count(&self) -> usize {
        self.times.len()
    }

    /// Time of the last frame minus the first, s (the animation's duration).
    pub fn duration_s(&self) -> f64 {
        match (self.times.first(), self.times.last()) {
            (Some(a), Some(b)) => (*b - *a) as f64,
            _ => 0.0,
        }
    }

    /// The clip as .glb bytes.
    pub fn to_glb(&self) -> Result<Vec<u8>, ExportError> {
        let n = self.uvs.len();
        if self.positions.is_empty() {
            return Err(ExportError::Empty);
        }
        for (frame, (p, q)) in self.positions.iter().zip(&self.normals).enumerate() {
            let got = if p.len() != n { p.len() } else { q.len() };
            if got != n {
                return Err(ExportError::PointCount {
                    frame,
                    got,
                    expected: n,
                });
            }
        }
        let mut bin = BinBuilder::default();
        let mut accessors: Vec<Value> = Vec::new();
        let mut views: Vec<Value> = Vec::new();

        // Indices, base attributes.
        let idx_view = bin.push_u32(&self.indices, &mut views, Some(34963));
        accessors.push(json!({"bufferView": idx_view, "componentType": 5125, "count": self.indices.len(), "type": "SCALAR"}));
        let base = &self.positions[0];
        let pos_acc = push_vec3(&mut bin, &mut views, &mut accessors, base);
        let nor_acc = push_vec3(&mut bin, &mut views, &mut accessors, &self.normals[0]);
        let uv_flat: Vec<f32> = self.uvs.iter().flat_map(|u| *u).collect();
        let uv_view = bin.push_f32(&uv_flat, &mut views, Some(34962));
        accessors.push(
            json!({"bufferView": uv_view, "componentType": 5126, "count": n, "type": "VEC2"}),
        );
        let uv_acc = accessors.len() - 1;

        // One morph target per later frame: offsets from the base.
        let mut targets = Vec::new();
        for k in 1..self.positions.len() {
            let dp: Vec<[f32; 3]> = self.positions[k]
                .iter()
                .zip(base)
                .map(|(a, b)| [a[0] - b[0], a[1] - b[1], a[2] - b[2]])
                .collect();
            let dn: Vec<[f32; 3]> = self.normals[k]
                .iter()
                .zip(&self.normals[0])
                .map(|(a, b)| [a[0] - b[0], a[1] - b[1], a[2] - b[2]])
                .collect();
            let p = push_vec3(&mut bin, &mut views, &mut accessors, &dp);
            let q = push_vec3(&mut bin, &mut views, &mut accessors, &dn);
            targets.push(json!({"POSITION": p, "NORMAL": q}));
        }
        let t_count = targets.len();

        let mut primitive = json!({
            "attributes": {"POSITION": pos_acc, "NORMAL": nor_acc, "TEXCOORD_0": uv_acc},
            "indices": 0,
            "material": 0,
            "mode": 4,
        });
        let mut mesh = json!({"name": "skirt", "primitives": []});
        let mut animations = Vec::new();
        if t_count > 0 {
            primitive["targets"] = Value::Array(targets);
            mesh["weights"] = Value::Array(vec![json!(0.0); t_count]);
            // Keyframe k has target k-1 fully on (frame 0 is the base: all off).
            let t0 = self.times[0];
            let times: Vec<f32> = self.times.iter().map(|t| t - t0).collect();
            let mut weights = vec![0.0f32; times.len() * t_count];
            for k in 1..times.len() {
                weights[k * t_count + (k - 1)] = 1.0;
            }
            let tv = bin.push_f32(&times, &mut views, None);
            let t_min = times[0];
            let t_max = *times.last().unwrap_or(&0.0);
            accessors.push(json!({"bufferView": tv, "componentType": 5126, "count": times.len(), "type": "SCALAR", "min": [t_min], "max": [t_max]}));
            let input = accessors.len() - 1;
            let wv = bin.push_f32(&weights, &mut views, None);
            accessors.push(json!({"bufferView": wv, "componentType": 5126, "count": weights.len(), "type": "SCALAR"}));
            let output = accessors.len() - 1;
            animations.push(json!({
                "name": "dance",
                "samplers": [{"input": input, "output": output, "interpolation": "LINEAR"}],
                "channels": [{"sampler": 0, "target": {"node": 0, "path": "weights"}}],
            }));
        }
        mesh["primitives"] = Value::Array(vec![primitive]);

        let mut doc = json!({
            "asset": {"version": "2.0", "generator": "hula-cad"},
            "scene": 0,
            "scenes": [{"nodes": [0]}],
            "nodes": [{"name": "skirt", "mesh": 0}],
            "meshes": [mesh],
            "materials": [{
                "name": "fabric",
                "doubleSided": true,
                "pbrMetallicRoughness": {"baseColorFactor": self.base_color, "metallicFactor": 0.0, "roughnessFactor": 0.9},
            }],
            "accessors": accessors,
            "bufferViews": views,
            "buffers": [{"byteLength": bin.data.len()}],
        });
        if !animations.is_empty() {
            doc["animations"] = Value::Array(animations);
        }
        Ok(assemble_glb(&doc, &bin.data))
    }

    /// Writes the clip to `path` (atomically: a temporary sibling, then a rename).
    pub fn write_glb(&self, path: &Path) -> Result<(), ExportError> {
        let bytes = self.to_glb()?;
        crate::file::write_atomic(path, &bytes).map_err(|source| ExportError::Write {
            path: path.display().to_string(),
            source,
        })
    }
}

/// Adds a VEC3 float accessor with its min/max (required for POSITION, harmless for others).
fn push_vec3(
    bin: &mut BinBuilder,
    views: &mut Vec<Value>,
    accessors: &mut Vec<Value>,
    data: &[[f32; 3]],
) -> usize {
    let mut min = [f32::INFINITY; 3];
    let mut max = [f32::NEG_INFINITY; 3];
    for p in data {
        for c in 0..3 {
            min[c] = min[c].min(p[c]);
            max[c] = max[c].max(p[c]);
        }
    }
    if data.is_empty() {
        min = [0.0; 3];
        max = [0.0; 3];
    }
    let flat: Vec<f32> = data.iter().flat_map(|p| *p).collect();
    let view = bin.push_f32(&flat, views, Some(34962));
    accessors.push(json!({"bufferView": view, "componentType": 5126, "count": data.len(), "type": "VEC3", "min": min, "max": max}));
    accessors.len() - 1
}

/// The binary chunk being assembled, with one buffer view per pushed array (4-byte aligned).
#[derive(Default)]
struct BinBuilder {
    data: Vec<u8>,
}

impl BinBuilder {
    fn push_f32(&mut self, v: &[f32], views: &mut Vec<Value>, target: Option<u32>) -> usize {
        let off = self.data.len();
        for x in v {
            self.data.extend_from_slice(&x.to_le_bytes());
        }
        push_view(views, off, v.len() * 4, target)
    }
    fn push_u32(&mut self, v: &[u32], views: &mut Vec<Value>, target: Option<u32>) -> usize {
        let off = self.data.len();
        for x in v {
            self.data.extend_from_slice(&x.to_le_bytes());
        }
        push_view(views, off, v.len() * 4, target)
    }
}

fn push_view(views: &mut Vec<Value>, offset: usize, len: usize, target: Option<u32>) -> usize {
    let mut v = json!({"buffer": 0, "byteOffset": offset, "byteLength": len});
    if let Some(t) = target {
        v["target"] = json!(t);
    }
    views.push(v);
    views.len() - 1
}

/// Header, JSON chunk (space padded) and BIN chunk (zero padded), as the GLB container wants.
fn assemble_glb(doc: &Value, bin: &[u8]) -> Vec<u8> {
    let mut json_bytes = serde_json::to_vec(doc).expect("a JSON value always serialises");
    while json_bytes.len() % 4 != 0 {
        json_bytes.push(b' ');
    }
    let mut bin_bytes = bin.to_vec();
    while bin_bytes.len() % 4 != 0 {
        bin_bytes.push(0);
    }
    let total = 12 + 8 + json_bytes.len() + 8 + bin_bytes.len();
    let mut out = Vec::with_capacity(total);
    out.extend_from_slice(b"glTF");
    out.extend_from_slice(&2u32.to_le_bytes());
    out.extend_from_slice(&(total as u32).to_le_bytes());
    out.extend_from_slice(&(json_bytes.len() as u32).to_le_bytes());
    out.extend_from_slice(&0x4E4F_534Au32.to_le_bytes());
    out.extend_from_slice(&json_bytes);
    out.extend_from_slice(&(bin_bytes.len() as u32).to_le_bytes());
    out.extend_from_slice(&0x004E_4942u32.to_le_bytes());
    out.extend_from_slice(&bin_bytes);
    out
}

/// The skirt at simulation resolution for export: one vertex per cloth point plus a copy of
/// the seam column (so the print's texture coordinates do not wrap backwards across the seam).
/// Four times smaller than the render mesh at two subdivisions, which keeps a 10 s clip at 30 fps
/// in tens of MB.
#[derive(Clone, Debug)]
pub struct ExportMesh {
    /// Cloth point of each vertex.
    pub source: Vec<u32>,
    /// Triangles (counter-clockwise from outside).
    pub indices: Vec<u32>,
    /// Texture coordinates into the print tile.
    pub uvs: Vec<[f32; 2]>,
    positions: Vec<[f32; 3]>,
    normals: Vec<[f32; 3]>,
}

impl ExportMesh {
    /// The export mesh of `scene`'s skirt.
    pub fn new(scene: &Scene) -> ExportMesh {
        let skirt = scene.skirt();
        let cols = skirt.columns.max(1);
        let n = skirt.uvs_cm.len();
        let mut source: Vec<u32> = (0..n as u32).collect();
        let mut uvs_cm: Vec<[f64; 2]> = skirt.uvs_cm.clone();
        // duplicate of the column-0 point of each ring, placed one column past the last
        let mut dup = vec![u32::MAX; n];
        let mut indices = Vec::with_capacity(skirt.triangles.len() * 3);
        for t in &skirt.triangles {
            let has_last = t.iter().any(|&i| i as usize % cols == cols - 1);
            let has_first = t.iter().any(|&i| i as usize % cols == 0);
            for &i in t {
                let iu = i as usize;
                if cols > 2 && has_last && has_first && iu % cols == 0 {
                    if dup[iu] == u32::MAX {
                        let last = iu + cols - 1;
                        let step = skirt.uvs_cm[last][0] - skirt.uvs_cm[last - 1][0];
                        dup[iu] = source.len() as u32;
                        source.push(i);
                        uvs_cm.push([skirt.uvs_cm[last][0] + step, skirt.uvs_cm[iu][1]]);
                    }
                    indices.push(dup[iu]);
                } else {
                    indices.push(i);
                }
            }
        }
        let tex = scene.print_texture();
        let uvs = uvs_cm.iter().map(|uv| tex.tex_coord(*uv)).collect();
        let mut m = ExportMesh {
            source,
            indices,
            uvs,
            positions: Vec::new(),
            normals: Vec::new(),
        };
        m.update(scene);
        m
    }

    /// Positions and normals from the scene's current cloth.
    pub fn update(&mut self, scene: &Scene) {
        let pos = scene.cloth().positions();
        self.positions.clear();
        self.positions.extend(
            self.source
                .iter()
                .map(|&i| pos[i as usize].as_vec3().to_array()),
        );
        crate::scene::vertex_normals(&self.positions, &self.indices, &mut self.normals);
    }

    /// Vertex positions, m.
    pub fn positions(&self) -> &[[f32; 3]] {
        &self.positions
    }

    /// Unit vertex normals.
    pub fn normals(&self) -> &[[f32; 3]] {
        &self.normals
    }

    /// An empty clip of this mesh at `fps`, coloured like the print's ground.
    pub fn clip(&self, scene: &Scene, fps: f64) -> SkirtClip {
        let g = scene.project().costume.pau.print.ground;
        let lin = |c: u8| ((c as f32 / 255.0).powf(2.2)).clamp(0.0, 1.0);
        SkirtClip::new(self.indices.clone(), self.uvs.clone(), fps).with_base_color([
            lin(g[0]),
            lin(g[1]),
            lin(g[2]),
            1.0,
        ])
    }
}

/// The one recorder of the skirt's motion: the export mesh sampled into a clip. The window's
/// export and `hula-cad simulate` both record through it (driven by [`crate::simulate`]), so
/// the same project and seconds give the same .glb from either.
#[derive(Clone, Debug)]
pub struct SkirtRecorder {
    mesh: ExportMesh,
    clip: SkirtClip,
}

impl SkirtRecorder {
    /// An empty recording of `scene`'s skirt at `fps` frames per second.
    pub fn new(scene: &Scene, fps: f64) -> SkirtRecorder {
        let mesh = ExportMesh::new(scene);
        let clip = mesh.clip(scene, fps);
        SkirtRecorder { mesh, clip }
    }

    /// True when a frame at scene time `t` (s) is due ([`SkirtClip::wants`]).
    pub fn wants(&self, t: f64, frame_dt: f64) -> bool {
        self.clip.wants(t, frame_dt)
    }

    /// Records the skirt of `scene` as it is now, at its scene time.
    pub fn sample(&mut self, scene: &Scene) {
        self.mesh.update(scene);
        self.clip
            .push(scene.time(), self.mesh.positions(), self.mesh.normals());
    }

    /// The mesh sampled.
    pub fn mesh(&self) -> &ExportMesh {
        &self.mesh
    }

    /// The frames recorded so far.
    pub fn clip(&self) -> &SkirtClip {
        &self.clip
    }

    /// The recording as a clip.
    pub fn into_clip(self) -> SkirtClip {
        self.clip
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn square_clip(frames: usize, fps: f64) -> SkirtClip {
        let mut c = SkirtClip::new(
            vec![0, 1, 2, 0, 2, 3],
            vec![[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]],
            fps,
        );
        for k in 0..frames {
            let t = k as f64 / fps;
            let z = (t as f32).sin() * 0.1;
            let p = [
                [0.0, 0.0, z],
                [1.0, 0.0, z],
                [1.0, 1.0, 0.0],
                [0.0, 1.0, 0.0],
            ];
            let nrm = [[0.0, 0.0, 1.0]; 4];
            assert!(c.wants(t, 1.0 / 60.0));
            c.push(t, &p, &nrm);
        }
        c
    }

    #[test]
    fn glb_is_read_back_by_gltf_with_the_right_duration_and_targets() {
        let clip = square_clip(31, 30.0);
        let bytes = clip.to_glb().unwrap();
        let (doc, buffers, _) = gltf::import_slice(&bytes).expect("valid glb");
        let anim = doc.animations().next().expect("one animation");
        let ch = anim.channels().next().unwrap();
        assert_eq!(
            ch.target().property(),
            gltf::animation::Property::MorphTargetWeights
        );
        let reader = ch.reader(|b| Some(&buffers[b.index()]));
        let times: Vec<f32> = reader.read_inputs().unwrap().collect();
        assert_eq!(times.len(), 31);
        assert!((times.last().unwrap() - 1.0).abs() < 1e-5);
        let mesh = doc.meshes().next().unwrap();
        let prim = mesh.primitives().next().unwrap();
        assert_eq!(prim.morph_targets().count(), 30);
        // the last target moves point 0 by sin(1) * 0.1 in z
        let r = prim.reader(|b| Some(&buffers[b.index()]));
        let last = r.read_morph_targets().last().unwrap();
        let dz: Vec<[f32; 3]> = last.0.unwrap().collect();
        assert!((dz[0][2] - 1f32.sin() * 0.1).abs() < 1e-6);
    }

    #[test]
    fn sampling_skips_frames_between_samples() {
        let mut c = SkirtClip::new(vec![], vec![], 30.0);
        let mut taken = 0;
        for k in 0..=60 {
            let t = k as f64 / 60.0;
            if c.wants(t, 1.0 / 60.0) {
                c.push(t, &[], &[]);
                taken += 1;
            }
        }
        assert_eq!(taken, 31);
        assert!((c.duration_s() - 1.0).abs() < 1e-6);
    }

    #[test]
    fn empty_and_mismatched_clips_are_errors() {
        let c = SkirtClip::new(vec![0, 1, 2], vec![[0.0; 2]; 3], 30.0);
        assert!(matches!(c.to_glb(), Err(ExportError::Empty)));
        let mut c = c;
        c.push(0.0, &[[0.0; 3]; 2], &[[0.0; 3]; 2]);
        assert!(matches!(
            c.to_glb(),
            Err(ExportError::PointCount {
                got: 2,
                expected: 3,
                ..
            })
        ));
    }
}
