//! What the viewport draws in one frame, as plain arrays (f32, m): no GPU types, so the
//! frame pipeline and tests can build it without a context.

use std::sync::Arc;

/// A triangle mesh in world space, m.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct MeshView {
    /// Vertex positions, m.
    pub positions: Vec<[f32; 3]>,
    /// Unit vertex normals (same length as `positions`).
    pub normals: Vec<[f32; 3]>,
    /// Texture coordinates (empty when the mesh has no texture).
    pub uvs: Vec<[f32; 2]>,
    /// Triangles, three vertex indices each.
    pub indices: Vec<u32>,
    /// Changes whenever the vertex count, indices or uvs change, so the renderer knows when a
    /// cheap position/normal update is not enough.
    pub topology: u64,
}

/// An RGBA8 image used as the skirt's print.
#[derive(Clone, Debug, PartialEq)]
pub struct TextureView {
    /// Width, pixels.
    pub width: u32,
    /// Height, pixels.
    pub height: u32,
    /// Row-major RGBA8, top row first (`width * height * 4` bytes).
    pub rgba: Vec<u8>,
    /// Tiles up the skirt (true) or is clamped (a hem border: plain above it).
    pub repeat_v: bool,
    /// Changes whenever the pixels change.
    pub revision: u64,
}

/// A capsule of the collision model, for the overlay.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CapsuleView {
    /// Axis end, m.
    pub a: [f32; 3],
    /// Other axis end, m.
    pub b: [f32; 3],
    /// Radius, m.
    pub radius: f32,
}

/// Which optional layers to draw.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Overlays {
    /// The floor grid.
    pub grid: bool,
    /// The collision capsules, translucent.
    pub capsules: bool,
    /// The skirt's vertex normals as short spikes.
    pub normals: bool,
    /// The avatar's skin.
    pub avatar: bool,
}

impl Default for Overlays {
    fn default() -> Self {
        Self { grid: true, capsules: false, normals: false, avatar: true }
    }
}

/// Everything drawn in one frame.
#[derive(Clone, Debug, Default)]
pub struct FrameView {
    /// The posed avatar skin (no uvs needed).
    pub avatar: Option<MeshView>,
    /// Skin colour, linear-ish sRGB bytes.
    pub avatar_color: [u8; 3],
    /// The simulated skirt.
    pub skirt: Option<MeshView>,
    /// The skirt's print (shared: it rarely changes).
    pub skirt_texture: Option<Arc<TextureView>>,
    /// Colour the print is multiplied by (white = the print as is).
    pub skirt_tint: [u8; 3],
    /// The posed capsules.
    pub capsules: Vec<CapsuleView>,
    /// Layers to draw.
    pub overlays: Overlays,
}

/// Vertex normals of a triangle mesh: area-weighted face normals, normalised (zero-area
/// neighbourhoods get +Y).
pub fn vertex_normals(positions: &[[f32; 3]], indices: &[u32]) -> Vec<[f32; 3]> {
    let mut acc = vec![glam::Vec3::ZERO; positions.len()];
    for t in indices.chunks_exact(3) {
        let [a, b, c] = [t[0] as usize, t[1] as usize, t[2] as usize];
        let pa = glam::Vec3::from(positions[a]);
        let n = (glam::Vec3::from(positions[b]) - pa).cross(glam::Vec3::from(positions[c]) - pa);
        acc[a] += n;
        acc[b] += n;
        acc[c] += n;
    }
    acc.into_iter().map(|n| n.try_normalize().unwrap_or(glam::Vec3::Y).to_array()).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn normals_of_a_flat_square_point_up() {
        let p = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 0.0, -1.0], [0.0, 0.0, -1.0]];
        let n = vertex_normals(&p, &[0, 1, 2, 0, 2, 3]);
        for v in n {
            assert!((v[1] - 1.0).abs() < 1e-6, "{v:?}");
        }
    }
}
