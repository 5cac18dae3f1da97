//! What the viewport draws, kept from frame to frame: the [`FrameView`] is rebuilt only when
//! the scene moved or changed, the print texture only when the print did. Mesh and texture
//! generations tell the renderer when a cheap position update is not enough.

use crate::viewport::{CapsuleView, FrameView, MeshView, Overlays, TextureView};
use project::Scene;
use std::sync::Arc;

/// The last frame drawn and what has gone stale since.
pub struct DrawCache {
    frame: Arc<FrameView>,
    frame_stale: bool,
    texture: Option<Arc<TextureView>>,
    texture_stale: bool,
    /// Changes with every new texture ([`TextureView::revision`]).
    texture_revision: u64,
    /// Changes with every new avatar mesh (a new scene).
    avatar_generation: u64,
    /// Changes with every new skirt mesh or new skirt uvs (a new scene, a new print).
    skirt_generation: u64,
}

impl Default for DrawCache {
    /// Nothing drawn yet; everything stale.
    fn default() -> Self {
        Self {
            frame: Arc::new(FrameView::default()),
            frame_stale: true,
            texture: None,
            texture_stale: true,
            texture_revision: 0,
            avatar_generation: 0,
            skirt_generation: 0,
        }
    }
}

fn linear_to_srgb_u8(c: f32) -> u8 {
    let c = c.clamp(0.0, 1.0);
    let s = if c <= 0.0031308 {
        12.92 * c
    } else {
        1.055 * c.powf(1.0 / 2.4) - 0.055
    };
    (s * 255.0).round() as u8
}

impl DrawCache {
    /// The scene moved (or its cloth changed): redraw from it.
    pub fn moved(&mut self) {
        self.frame_stale = true;
    }

    /// The print was re-rendered (and the skirt's uvs with it).
    pub fn print_changed(&mut self) {
        self.texture_stale = true;
        self.skirt_generation += 1;
    }

    /// A new scene: new avatar and skirt meshes, a new texture.
    pub fn scene_replaced(&mut self) {
        self.avatar_generation += 1;
        self.skirt_generation += 1;
        self.texture_stale = true;
        self.frame_stale = true;
    }

    /// What to draw now for `scene` (none: the last frame, or an empty one), with `overlays`.
    pub fn view(&mut self, scene: Option<&mut Scene>, overlays: Overlays) -> Arc<FrameView> {
        if let Some(scene) = scene {
            if self.texture_stale {
                let p = scene.print_texture();
                self.texture_revision += 1;
                self.texture = Some(Arc::new(TextureView {
                    width: p.image.width(),
                    height: p.image.height(),
                    rgba: p.image.as_raw().clone(),
                    repeat_v: p.vertical == pattern::VerticalRepeat::Tile,
                    revision: self.texture_revision,
                }));
                self.texture_stale = false;
                self.frame_stale = true;
            }
            if self.frame_stale {
                self.frame = Arc::new(self.frame_of(scene, overlays));
                self.frame_stale = false;
            }
        }
        if self.frame.overlays != overlays {
            let mut f = (*self.frame).clone();
            f.overlays = overlays;
            self.frame = Arc::new(f);
        }
        self.frame.clone()
    }

    fn frame_of(&self, scene: &mut Scene, overlays: Overlays) -> FrameView {
        scene.prepare_draw();
        let c = scene.avatar_colour();
        FrameView {
            avatar: Some(MeshView {
                positions: scene.avatar_positions().to_vec(),
                normals: scene.avatar_normals().to_vec(),
                uvs: Vec::new(),
                indices: scene.avatar_indices().to_vec(),
                topology: self.avatar_generation,
            }),
            avatar_color: [
                linear_to_srgb_u8(c[0]),
                linear_to_srgb_u8(c[1]),
                linear_to_srgb_u8(c[2]),
            ],
            skirt: Some(MeshView {
                positions: scene.skirt_positions().to_vec(),
                normals: scene.skirt_normals().to_vec(),
                uvs: scene.skirt_uvs().to_vec(),
                indices: scene.skirt_indices().to_vec(),
                topology: self.skirt_generation,
            }),
            skirt_texture: self.texture.clone(),
            skirt_tint: [255, 255, 255],
            capsules: scene
                .drawn_capsules()
                .iter()
                .map(|c| CapsuleView {
                    a: c.a.as_vec3().to_array(),
                    b: c.b.as_vec3().to_array(),
                    radius: c.radius as f32,
                })
                .collect(),
            overlays,
        }
    }
}
