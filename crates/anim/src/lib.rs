//! anim: skeletons, poses, glTF animation import, humanoid role mapping, procedural hula steps
//! and their playback, for hula-cad's dancing avatar.
//!
//! - [`Transform`], [`Skeleton`], [`Pose`], [`PoseMotion`]: joints and their world transforms
//!   (and world velocities, for the capsule contact in body-capsules).
//! - [`clip`]: keyframed clips with LINEAR / STEP / CUBICSPLINE interpolation.
//! - [`gltf_io`]: every skin and animation of a .gltf / .glb file.
//! - [`roles`]: humanoid roles (hips, legs, arms...) found by joint names, then by shape.

pub mod clip;
pub mod error;
pub mod gltf_io;
pub mod inspect;
pub mod player;
pub mod pose;
pub mod procedural;
pub mod roles;
pub mod skeleton;
pub mod steps;
pub mod transform;

pub use clip::{Channel, ChannelValues, Clip, Interpolation};
pub use error::AnimError;
pub use gltf_io::{GltfAnimAsset, GltfAnimation, GltfNode, GltfSkin};
pub use pose::{Pose, PoseMotion};
pub use roles::{HumanoidRole, RoleMap, map_roles};
pub use skeleton::{Joint, Skeleton};
pub use transform::{Transform, TransformRate};
