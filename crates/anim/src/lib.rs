//! anim: skeletons, poses, glTF animation and BVH motion capture import, humanoid role mapping,
//! retargeting, procedural hula steps and their playback, for hula-cad's dancing avatar. It owns
//! motion only: no mesh (the avatar's mesh and skinning are body-capsules'), no cloth.
//!
//! Every item is used from the crate root (`anim::Clip`, `anim::GltfAnimAsset::load`); the
//! modules are private.
//!
//! - [`Transform`], [`Skeleton`], [`Pose`]: joints (indices = the glTF skin's `joints` order) and
//!   their scene-space world transforms, computed parents-first in one pass without allocating;
//!   transforms of non-joint ancestor nodes (a Z-up → Y-up root...) are folded in.
//! - [`PoseMotion`]: world matrices AND their time derivatives (analytic), so the velocity of any
//!   point carried by a joint is known (the capsule contact in body-capsules needs it).
//! - [`Clip`]: keyframed clips, LINEAR / STEP / CUBICSPLINE as in glTF 2.0 (quaternions
//!   normalised, shortest path; the spec's Hermite formula), with analytic rates.
//! - [`GltfAnimAsset`]: every skin and animation of a .gltf / .glb (never panics on a broken
//!   file); [`parse_gltf`] for callers that also read the meshes.
//! - [`HumanoidRole`], [`RoleMap`]: humanoid roles (hips, spine, chest, neck, head, legs, feet,
//!   toes, arms) found by joint names (Mixamo, VRM, Rigify, plain, RobotExpressive, VRoid), then
//!   by shape; the finger joints under the hands by name ([`Finger`], [`FingerJoints`]).
//! - [`ArmMotion`]: hula arm and hand motions as body-frame key poses ([`ArmPose`]).
//! - [`StepSpec`], [`DanceSpec`]: the hula steps as serde specs (what the project file stores)
//!   and their body-frame patterns ([`PatternSample`]); [`HulaRig`] retargets them onto any
//!   humanoid skeleton with leg IK and bakes looping CUBICSPLINE clips ([`step_clip`]).
//! - [`Player`]: play, pause, seek, speed, loop, cross-fades, step sequences.
//! - [`BvhAsset`]: a BVH motion capture file as a skeleton and a clip (units detected or
//!   chosen, [`BvhUnits`]); errors name the line ([`BvhError`]).
//! - [`retarget_clip`]: a clip of one humanoid onto another through the role maps (rest-pose
//!   alignment, scaled root motion, planted feet kept); [`MotionFile`] loads the clips of a
//!   glTF/GLB or BVH file for it.
//! - [`InspectReport`]: the report of `hula-cad inspect` (glTF or BVH).
//!
//! # The hula steps
//!
//! Parameters of every step: `tempo_bpm` (one count = one beat = 60 / tempo s; valid 20–300,
//! default 90), `amplitude` (m, valid 0–0.2, default 0.05: the peak lateral hip sway, or the
//! 'ami circle radius; every other magnitude scales with amplitude / 0.05 m) and `counts` (how
//! long the step is danced in a sequence). Knees: the stance sinks the pelvis so the knees flex
//! 25°, and the leg IK never straightens them past 10° (measured 10–57° over all steps on the
//! test rigs). The lewa hip roll is 7° per 5 cm of sway (the hip away from the weight lifts).
//!
//! | step ([`StepKind`]) | cycle | motion |
//! |---|---|---|
//! | kāholo (`kaholo`) | 8 counts | R steps 20 cm right, L closes, R steps, L closes with a tap (4 counts), then the same to the left; hips lead the travel by ¼ count and sway `amplitude` toward the stepping side on each count |
//! | ka'o (`kao`) | 2 counts | feet fixed; hips sway ±`amplitude` side to side (sinusoid) |
//! | hela (`hela`) | 4 counts | R foot slides 25 cm out at 45° front-right on its ball, held, returned (2 counts), then L; hips shift `amplitude` over the supporting foot and sink 2 cm |
//! | 'uwehe (`uwehe`) | 8 counts | R foot lifts 5 cm and steps in place while the hips go `amplitude` left, both heels pop 4 cm (knees forward) and drop (4 counts); then mirrored |
//! | 'ami (`ami`) | 2 counts | feet fixed; pelvis circles front → left → back → right, radius `amplitude`, with tilt |
//! | 'ami kūkū (`ami_kuku`) | 8 counts | 2 large slow circles (radius `amplitude`, 2 counts each), then 3 small fast ones (radius `amplitude`/2, 4/3 count each) |
//! | lele 'uwehe (`lele`) | 8 counts | rise, R steps right (1), L points front (2), L closes while bending (3), heels lift and drop (4); then mirrored to the left |
//! | kāwelu (`kawelu`) | 8 counts | R heel taps each count (toes fixed) while L steps 15 cm forward and back twice (4 counts); then the feet swap |
//! | ʻami kāhela (`ami_kahela`) | 4 counts | a hip circle with the weight on the right hip and the left heel lifting (2 counts), then reversed over the left foot |
//! | kaʻapuni (`kaapuni`) | 8 counts | ʻami while turning a full circle to the left, pivoting on the left foot; the right foot steps around once a count |
//! | huli (`huli`) | 8 counts | kaʻo sway with a half turn to the right over the last 2 of each 4 counts (−360° a cycle) |
//!
//! Every step is danced with an arm motion ([`ArmMotion`], per step: ready, hands on hips,
//! kāholo arms, kai, ua, pua, lani, mauna, aloha; key poses of shoulder, elbow and wrist in the
//! body frame, timed to the counts), and a dance can face any direction
//! ([`DanceSpec::heading_deg`]).
//!
//! Every step's pattern is periodic and C¹, so pose and velocity at t = 0 and t = period agree
//! (tested on every step and several skeletons).

mod arms;
mod bvh;
mod clip;
mod error;
mod gltf_io;
mod inspect;
mod motion_file;
mod player;
mod pose;
mod procedural;
mod retarget;
mod roles;
mod skeleton;
mod steps;
mod transform;

pub use arms::{ArmMotion, ArmPose};
pub use bvh::{BvhAsset, BvhError, BvhUnits};
pub use clip::{Channel, ChannelValues, Clip, Interpolation};
pub use error::AnimError;
pub use gltf_io::{GltfAnimAsset, GltfAnimation, GltfNode, GltfSkin, parse_gltf};
pub use inspect::{ClipReport, InspectReport, RoleEntries, SkinReport, is_bvh_path};
pub use motion_file::MotionFile;
pub use player::{ARM_CHANGE_COUNTS, Player, Segment};
pub use pose::{Pose, PoseMotion};
pub use procedural::{HulaRig, KEYS_PER_COUNT, step_clip};
pub use retarget::{RetargetOptions, retarget_clip};
pub use roles::{Finger, FingerJoints, HumanoidRole, RoleMap, map_roles};
pub use skeleton::{Joint, Skeleton};
pub use steps::{
    BASE_KNEE_FLEXION_DEG, DanceSpec, FootTarget, MIN_KNEE_FLEXION_DEG, NOMINAL_AMPLITUDE_M,
    PatternSample, StepEnding, StepKind, StepSpec, smootherstep,
};
pub use transform::{Transform, TransformRate};
