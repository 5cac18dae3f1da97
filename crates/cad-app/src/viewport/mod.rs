//! The 3D viewport: camera, per-frame draw data, the three-d renderer, and its two hosts (the egui
//! window and an offscreen context for `hula-cad render`).

pub mod camera;
pub mod frame;
pub mod headless;
pub mod renderer;
pub mod widget;

pub use camera::{OrbitCamera, ViewPreset};
pub use frame::{CapsuleView, FrameView, MeshView, Overlays, TextureView};
