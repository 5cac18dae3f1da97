//! BVH (Biovision Hierarchy) motion capture: the joint hierarchy with its offsets and channels,
//! and the motion as one frame of channel values a line, read into a [`Skeleton`] and a
//! [`Clip`] (one LINEAR key a frame) in metres.
//!
//! Written here rather than taken from a crate: the one BVH parser on the registry (`bvh_anim`
//! 0.4, last released in 2019) depends on a number parser with a soundness advisory, and a
//! BVH file is a few keywords.
//!
//! Conventions read: the rotation channels of a joint are Euler angles in degrees, composed in
//! the order listed (`Zrotation Xrotation Yrotation` gives `Rz * Rx * Ry`); a joint's position
//! channels replace its OFFSET (the root's OFFSET is zero in practice); `End Site` blocks are
//! not joints (they only give the figure its height for unit detection). Scene space is Y up,
//! as BVH files are written.

use std::path::Path;

use glam::{Mat4, Quat, Vec3};
use serde::{Deserialize, Serialize};
use thiserror::Error;

use crate::clip::{Channel, ChannelValues, Clip, Interpolation};
use crate::error::AnimError;
use crate::skeleton::{Joint, Skeleton};
use crate::transform::Transform;

/// The length unit of a BVH file's offsets and positions.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum BvhUnits {
    /// Chosen from the figure's rest height: the unit among metres, inches and centimetres that
    /// makes it closest to 1.7 m.
    #[default]
    Auto,
    /// Centimetres.
    Centimetres,
    /// Metres.
    Metres,
    /// Inches.
    Inches,
}

impl BvhUnits {
    /// Metres per file unit; `None` for [`BvhUnits::Auto`].
    pub fn metres_per_unit(self) -> Option<f32> {
        match self {
            BvhUnits::Auto => None,
            BvhUnits::Centimetres => Some(0.01),
            BvhUnits::Metres => Some(1.0),
            BvhUnits::Inches => Some(0.0254),
        }
    }

    /// The name used in reports and the project file (`auto`, `centimetres`, `metres`, `inches`).
    pub fn as_str(self) -> &'static str {
        match self {
            BvhUnits::Auto => "auto",
            BvhUnits::Centimetres => "centimetres",
            BvhUnits::Metres => "metres",
            BvhUnits::Inches => "inches",
        }
    }

    /// The unit that makes a figure of `height` file units closest to 1.7 m (metres for a
    /// figure of no height).
    pub fn detect(height: f32) -> BvhUnits {
        if !(height > 0.0 && height.is_finite()) {
            return BvhUnits::Metres;
        }
        [BvhUnits::Metres, BvhUnits::Inches, BvhUnits::Centimetres]
            .into_iter()
            .min_by(|a, b| {
                let e = |u: &BvhUnits| {
                    (height * u.metres_per_unit().unwrap_or(1.0) / 1.7)
                        .ln()
                        .abs()
                };
                e(a).total_cmp(&e(b))
            })
            .unwrap_or(BvhUnits::Metres)
    }
}

/// Why a BVH file was refused; every variant names the (1-based) line.
#[derive(Clone, Debug, PartialEq, Error)]
pub enum BvhError {
    /// The file ends before the hierarchy or the motion is complete.
    #[error("line {line}: the file ends here, {expected} expected (truncated?)")]
    Truncated {
        /// The last line of the file.
        line: usize,
        /// What was still to come.
        expected: String,
    },
    /// A keyword or brace other than the one the grammar allows here.
    #[error("line {line}: found \"{found}\", expected {expected}")]
    Unexpected {
        /// The line of the token.
        line: usize,
        /// The token found.
        found: String,
        /// What the grammar allows here.
        expected: String,
    },
    /// A number that does not parse (or is not finite).
    #[error("line {line}: \"{text}\" is not a number")]
    Number {
        /// The line of the token.
        line: usize,
        /// The token.
        text: String,
    },
    /// A channel name other than X/Y/Z position and X/Y/Z rotation.
    #[error(
        "line {line}: unknown channel \"{name}\" (Xposition, Yposition, Zposition, Xrotation, \
         Yrotation, Zrotation are known)"
    )]
    UnknownChannel {
        /// The line of the CHANNELS statement.
        line: usize,
        /// The channel name.
        name: String,
    },
    /// `CHANNELS n` followed by fewer than n channel names.
    #[error("line {line}: CHANNELS declares {declared} channels but lists {listed}")]
    ChannelCount {
        /// The line of the CHANNELS statement.
        line: usize,
        /// The declared count.
        declared: usize,
        /// The names listed.
        listed: usize,
    },
    /// A frame line with another number of values than the hierarchy's channels.
    #[error("line {line}: frame {frame} has {found} values, the hierarchy has {expected} channels")]
    FrameValues {
        /// The frame's line.
        line: usize,
        /// The frame (0-based).
        frame: usize,
        /// Values on the line.
        found: usize,
        /// Channels declared by the hierarchy.
        expected: usize,
    },
    /// More frame lines than `Frames:` declares.
    #[error("line {line}: more frame lines than the {declared} declared by \"Frames:\"")]
    ExtraFrames {
        /// The first extra line.
        line: usize,
        /// The declared count.
        declared: usize,
    },
    /// A non-positive or absurd frame time, or no frames.
    #[error("line {line}: {what}")]
    Motion {
        /// The line of the statement.
        line: usize,
        /// What is wrong.
        what: String,
    },
}

/// A loaded BVH file: its skeleton (in metres), the motion as one clip, and its timing.
#[derive(Clone, Debug, PartialEq)]
pub struct BvhAsset {
    /// The joints (BVH order: parents first); rest = OFFSET, no rotation.
    pub skeleton: Skeleton,
    /// The motion: one LINEAR key a frame, frame `i` at `i * frame_time_s`.
    pub clip: Clip,
    /// Number of frames.
    pub frames: usize,
    /// Seconds per frame.
    pub frame_time_s: f32,
    /// The unit used (never `Auto`: the detected one when asked to detect).
    pub units: BvhUnits,
}

impl BvhAsset {
    /// Frames per second.
    pub fn rate_hz(&self) -> f32 {
        1.0 / self.frame_time_s
    }

    /// Reads a .bvh file; the clip is named after the file stem.
    pub fn load(path: impl AsRef<Path>, units: BvhUnits) -> Result<BvhAsset, AnimError> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|source| AnimError::Io {
            path: path.display().to_string(),
            source,
        })?;
        let name = path.file_stem().map(|s| s.to_string_lossy().into_owned());
        BvhAsset::parse(&text, name, units)
    }

    /// Parses BVH text; `name` becomes the clip's name.
    pub fn parse(text: &str, name: Option<String>, units: BvhUnits) -> Result<BvhAsset, AnimError> {
        let raw = parse_raw(text)?;
        let height = raw.rest_height();
        let units = match units {
            BvhUnits::Auto => BvhUnits::detect(height),
            u => u,
        };
        let scale = units.metres_per_unit().unwrap_or(1.0);
        let joints: Vec<Joint> = raw
            .joints
            .iter()
            .map(|j| Joint {
                name: j.name.clone(),
                parent: j.parent,
                rest: Transform::new(j.offset * scale, Quat::IDENTITY, Vec3::ONE),
                inverse_bind: Mat4::IDENTITY,
            })
            .collect();
        let mut skeleton = Skeleton::new(joints)?;
        for (j, w) in skeleton.rest_world().into_iter().enumerate() {
            skeleton.joints[j].inverse_bind = w.inverse();
        }
        let times: Vec<f32> = (0..raw.frames.len())
            .map(|i| i as f32 * raw.frame_time_s)
            .collect();
        let mut channels = Vec::new();
        for (ji, j) in raw.joints.iter().enumerate() {
            let has_pos = j.channels.iter().any(|c| c.is_position());
            let has_rot = j.channels.iter().any(|c| !c.is_position());
            let mut positions = Vec::with_capacity(raw.frames.len());
            let mut rotations: Vec<Quat> = Vec::with_capacity(raw.frames.len());
            for f in &raw.frames {
                let values = &f[j.first_value..j.first_value + j.channels.len()];
                let mut p = j.offset;
                let mut q = Quat::IDENTITY;
                for (c, &v) in j.channels.iter().zip(values) {
                    match c {
                        ChannelKind::Xposition => p.x = v,
                        ChannelKind::Yposition => p.y = v,
                        ChannelKind::Zposition => p.z = v,
                        ChannelKind::Xrotation => q *= Quat::from_rotation_x(v.to_radians()),
                        ChannelKind::Yrotation => q *= Quat::from_rotation_y(v.to_radians()),
                        ChannelKind::Zrotation => q *= Quat::from_rotation_z(v.to_radians()),
                    }
                }
                let mut q = q.normalize();
                if let Some(prev) = rotations.last() {
                    if prev.dot(q) < 0.0 {
                        q = -q;
                    }
                }
                positions.push(p * scale);
                rotations.push(q);
            }
            if has_pos {
                channels.push(Channel {
                    target: ji,
                    interpolation: Interpolation::Linear,
                    times: times.clone(),
                    values: ChannelValues::Translation(positions),
                });
            }
            if has_rot {
                channels.push(Channel {
                    target: ji,
                    interpolation: Interpolation::Linear,
                    times: times.clone(),
                    values: ChannelValues::Rotation(rotations),
                });
            }
        }
        Ok(BvhAsset {
            skeleton,
            clip: Clip::new(name, channels),
            frames: raw.frames.len(),
            frame_time_s: raw.frame_time_s,
            units,
        })
    }
}

/// A BVH channel.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum ChannelKind {
    Xposition,
    Yposition,
    Zposition,
    Xrotation,
    Yrotation,
    Zrotation,
}

impl ChannelKind {
    fn parse(s: &str) -> Option<ChannelKind> {
        Some(match s.to_ascii_lowercase().as_str() {
            "xposition" => ChannelKind::Xposition,
            "yposition" => ChannelKind::Yposition,
            "zposition" => ChannelKind::Zposition,
            "xrotation" => ChannelKind::Xrotation,
            "yrotation" => ChannelKind::Yrotation,
            "zrotation" => ChannelKind::Zrotation,
            _ => return None,
        })
    }

    fn is_position(self) -> bool {
        matches!(
            self,
            ChannelKind::Xposition | ChannelKind::Yposition | ChannelKind::Zposition
        )
    }
}

/// A joint as written in the file (file units).
struct RawJoint {
    name: String,
    parent: Option<usize>,
    offset: Vec3,
    channels: Vec<ChannelKind>,
    /// Index of this joint's first value in a frame line.
    first_value: usize,
}

/// The file as written, before units and clip building.
struct RawBvh {
    joints: Vec<RawJoint>,
    /// End sites: (parent joint, offset).
    end_sites: Vec<(usize, Vec3)>,
    frame_time_s: f32,
    frames: Vec<Vec<f32>>,
}

impl RawBvh {
    /// Vertical extent of the rest figure (joints and end sites), file units.
    fn rest_height(&self) -> f32 {
        let mut pos: Vec<Vec3> = Vec::with_capacity(self.joints.len());
        for j in &self.joints {
            let base = j.parent.map(|p| pos[p]).unwrap_or(Vec3::ZERO);
            pos.push(base + j.offset);
        }
        let ends = self.end_sites.iter().map(|(p, o)| pos[*p] + *o);
        let ys: Vec<f32> = pos.iter().copied().chain(ends).map(|p| p.y).collect();
        let lo = ys.iter().copied().fold(f32::INFINITY, f32::min);
        let hi = ys.iter().copied().fold(f32::NEG_INFINITY, f32::max);
        if lo.is_finite() { hi - lo } else { 0.0 }
    }
}

/// Whitespace-separated tokens with their 1-based line numbers.
struct Tokens<'a> {
    items: Vec<(usize, &'a str)>,
    at: usize,
    last_line: usize,
}

impl<'a> Tokens<'a> {
    fn next(&mut self, expected: &str) -> Result<(usize, &'a str), BvhError> {
        let t = self
            .items
            .get(self.at)
            .copied()
            .ok_or_else(|| BvhError::Truncated {
                line: self.last_line,
                expected: expected.to_string(),
            })?;
        self.at += 1;
        Ok(t)
    }

    fn keyword(&mut self, word: &str) -> Result<usize, BvhError> {
        let (line, t) = self.next(&format!("\"{word}\""))?;
        if t.eq_ignore_ascii_case(word) {
            Ok(line)
        } else {
            Err(BvhError::Unexpected {
                line,
                found: t.to_string(),
                expected: format!("\"{word}\""),
            })
        }
    }

    fn number(&mut self, what: &str) -> Result<f32, BvhError> {
        let (line, t) = self.next(what)?;
        parse_number(line, t)
    }

    /// A whole number of things (frames, channels), the next token.
    fn count(&mut self, what: &str) -> Result<usize, BvhError> {
        let (line, t) = self.next(what)?;
        t.parse().map_err(|_| BvhError::Number {
            line,
            text: t.to_string(),
        })
    }

    /// The three numbers after an `OFFSET`.
    fn offset(&mut self) -> Result<Vec3, BvhError> {
        Ok(Vec3::new(
            self.number("the OFFSET x")?,
            self.number("the OFFSET y")?,
            self.number("the OFFSET z")?,
        ))
    }
}

fn parse_number(line: usize, t: &str) -> Result<f32, BvhError> {
    t.parse::<f32>()
        .ok()
        .filter(|v| v.is_finite())
        .ok_or_else(|| BvhError::Number {
            line,
            text: t.to_string(),
        })
}

/// Parses the hierarchy and the motion header with tokens, then the frames a line each.
fn parse_raw(text: &str) -> Result<RawBvh, BvhError> {
    let lines: Vec<&str> = text.lines().collect();
    let last_line = lines.len().max(1);
    // The motion header ends at the "Frame Time:" line; everything after it is frame lines.
    let mut items = Vec::new();
    for (i, l) in lines.iter().enumerate() {
        for t in l.split_whitespace() {
            items.push((i + 1, t));
        }
    }
    let mut tok = Tokens {
        items,
        at: 0,
        last_line,
    };
    tok.keyword("HIERARCHY")?;
    let mut joints: Vec<RawJoint> = Vec::new();
    let mut end_sites = Vec::new();
    let mut values = 0usize;
    tok.keyword("ROOT")?;
    parse_joint(&mut tok, None, &mut joints, &mut end_sites, &mut values)?;
    let (line, t) = tok.next("\"MOTION\"")?;
    if !t.eq_ignore_ascii_case("MOTION") {
        return Err(BvhError::Unexpected {
            line,
            found: t.to_string(),
            expected: "\"MOTION\" (a BVH file has one ROOT)".into(),
        });
    }
    let frames_line = tok.keyword("Frames:")?;
    let declared = tok.count("the frame count")?;
    tok.keyword("Frame")?;
    let time_line = tok.keyword("Time:")?;
    let frame_time_s = tok.number("the frame time")?;
    if !(frame_time_s > 1e-5 && frame_time_s < 10.0) {
        return Err(BvhError::Motion {
            line: time_line,
            what: format!("frame time {frame_time_s} s is not between 0.00001 and 10 s"),
        });
    }
    if declared == 0 {
        return Err(BvhError::Motion {
            line: frames_line,
            what: "\"Frames: 0\": the file has no motion".into(),
        });
    }
    let mut frames = Vec::with_capacity(declared);
    for (i, l) in lines.iter().enumerate().skip(time_line) {
        let line = i + 1;
        if l.trim().is_empty() {
            continue;
        }
        if frames.len() == declared {
            return Err(BvhError::ExtraFrames { line, declared });
        }
        let row = l
            .split_whitespace()
            .map(|t| parse_number(line, t))
            .collect::<Result<Vec<f32>, _>>()?;
        if row.len() != values {
            return Err(BvhError::FrameValues {
                line,
                frame: frames.len(),
                found: row.len(),
                expected: values,
            });
        }
        frames.push(row);
    }
    if frames.len() < declared {
        return Err(BvhError::Truncated {
            line: last_line,
            expected: format!(
                "{} more frame line(s) (\"Frames: {declared}\" on line {frames_line}, {} found)",
                declared - frames.len(),
                frames.len()
            ),
        });
    }
    Ok(RawBvh {
        joints,
        end_sites,
        frame_time_s,
        frames,
    })
}

/// Parses `NAME { OFFSET x y z CHANNELS n ... (JOINT ... | End Site {...})* }` after ROOT/JOINT.
fn parse_joint(
    tok: &mut Tokens,
    parent: Option<usize>,
    joints: &mut Vec<RawJoint>,
    end_sites: &mut Vec<(usize, Vec3)>,
    values: &mut usize,
) -> Result<(), BvhError> {
    let (line, name) = tok.next("a joint name")?;
    if name == "{" {
        return Err(BvhError::Unexpected {
            line,
            found: name.into(),
            expected: "a joint name".into(),
        });
    }
    tok.keyword("{")?;
    tok.keyword("OFFSET")?;
    let offset = tok.offset()?;
    let ch_line = tok.keyword("CHANNELS")?;
    let n = tok.count("the channel count")?;
    let mut channels = Vec::with_capacity(n);
    for _ in 0..n {
        let (line, t) = tok.next("a channel name")?;
        match ChannelKind::parse(t) {
            Some(c) => channels.push(c),
            None if t == "}"
                || t.eq_ignore_ascii_case("JOINT")
                || t.eq_ignore_ascii_case("End") =>
            {
                return Err(BvhError::ChannelCount {
                    line: ch_line,
                    declared: n,
                    listed: channels.len(),
                });
            }
            None => {
                return Err(BvhError::UnknownChannel {
                    line,
                    name: t.to_string(),
                });
            }
        }
    }
    let me = joints.len();
    joints.push(RawJoint {
        name: name.to_string(),
        parent,
        offset,
        channels,
        first_value: *values,
    });
    *values += n;
    loop {
        let (line, t) = tok.next("\"JOINT\", \"End Site\" or \"}\"")?;
        if t == "}" {
            return Ok(());
        } else if t.eq_ignore_ascii_case("JOINT") {
            parse_joint(tok, Some(me), joints, end_sites, values)?;
        } else if t.eq_ignore_ascii_case("End") {
            tok.keyword("Site")?;
            tok.keyword("{")?;
            tok.keyword("OFFSET")?;
            let o = tok.offset()?;
            tok.keyword("}")?;
            end_sites.push((me, o));
        } else {
            return Err(BvhError::Unexpected {
                line,
                found: t.to_string(),
                expected: if ChannelKind::parse(t).is_some() {
                    format!(
                        "\"JOINT\", \"End Site\" or \"}}\" (more channels than CHANNELS {n} declares?)"
                    )
                } else {
                    "\"JOINT\", \"End Site\" or \"}\"".into()
                },
            });
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::pose::Pose;
    use crate::roles::{HumanoidRole, map_roles};

    const STEP_CM: &str = include_str!("../tests/fixtures/step_cm.bvh");
    const STEP_M: &str = include_str!("../tests/fixtures/step_m.bvh");

    fn world_positions(a: &BvhAsset, t: f32) -> Vec<Vec3> {
        let mut pose = Pose::rest(&a.skeleton);
        a.clip.sample(t, &mut pose.local);
        pose.update_world(&a.skeleton);
        (0..a.skeleton.len())
            .map(|j| pose.joint_position(j))
            .collect()
    }

    #[test]
    fn reads_the_hierarchy_timing_and_roles() {
        let a = BvhAsset::parse(STEP_CM, Some("step".into()), BvhUnits::Auto).unwrap();
        assert_eq!(a.skeleton.len(), 21);
        assert_eq!(a.frames, 45);
        assert!((a.rate_hz() - 30.0).abs() < 1e-3);
        assert_eq!(a.units, BvhUnits::Centimetres);
        assert_eq!(a.clip.name.as_deref(), Some("step"));
        assert!((a.clip.end_s - 44.0 * a.frame_time_s).abs() < 1e-6);
        let roles = map_roles(&a.skeleton).unwrap();
        let name = |r| a.skeleton.joints[roles.get(r).unwrap()].name.clone();
        assert_eq!(name(HumanoidRole::LeftUpperLeg), "LeftUpLeg");
        assert_eq!(name(HumanoidRole::RightLowerLeg), "RightLeg");
        assert_eq!(name(HumanoidRole::LeftLowerArm), "LeftForeArm");
        assert_eq!(name(HumanoidRole::Head), "Head");
        // Rest hips 0.95 m up, ankles 8 cm above the floor.
        let rest = a.skeleton.rest_world();
        let hips = rest[roles.get(HumanoidRole::Hips).unwrap()].w_axis;
        let ankle = rest[roles.get(HumanoidRole::LeftFoot).unwrap()].w_axis;
        assert!((hips.y - 0.95).abs() < 1e-6 && (ankle.y - 0.08).abs() < 1e-6);
    }

    #[test]
    fn centimetre_and_metre_files_give_the_same_motion() {
        let cm = BvhAsset::parse(STEP_CM, None, BvhUnits::Auto).unwrap();
        let m = BvhAsset::parse(STEP_M, None, BvhUnits::Auto).unwrap();
        assert_eq!(m.units, BvhUnits::Metres);
        let mut worst = 0.0f32;
        for k in 0..=88 {
            let t = k as f32 * 0.5 * cm.frame_time_s;
            for (a, b) in world_positions(&cm, t).iter().zip(world_positions(&m, t)) {
                worst = worst.max(a.distance(b));
            }
        }
        assert!(worst < 1e-5, "cm and m files differ by {worst} m");
        // the motion is really there: the right ankle lifts 10 cm mid-clip
        let roles = map_roles(&cm.skeleton).unwrap();
        let r = roles.get(HumanoidRole::RightFoot).unwrap();
        let lift = world_positions(&cm, 22.0 * cm.frame_time_s)[r].y - 0.08;
        assert!((lift - 0.10).abs() < 0.005, "lift {lift}");
    }

    #[test]
    fn units_are_detected_or_chosen() {
        assert_eq!(BvhUnits::detect(170.0), BvhUnits::Centimetres);
        assert_eq!(BvhUnits::detect(66.0), BvhUnits::Inches);
        assert_eq!(BvhUnits::detect(1.8), BvhUnits::Metres);
        assert_eq!(BvhUnits::detect(0.0), BvhUnits::Metres);
        let inches = BvhAsset::parse(STEP_CM, None, BvhUnits::Inches).unwrap();
        let rest = inches.skeleton.rest_world();
        assert!((rest[0].w_axis.y - 0.95 * 2.54).abs() < 1e-5);
    }

    /// The 1-based line of the sample's first three-channel joint.
    fn first_channels_line() -> usize {
        STEP_CM
            .lines()
            .position(|l| l.contains("CHANNELS 3"))
            .unwrap()
            + 1
    }

    fn err(text: &str) -> BvhError {
        match BvhAsset::parse(text, None, BvhUnits::Auto) {
            Err(AnimError::Bvh(e)) => e,
            other => panic!("expected a BVH error, got {other:?}"),
        }
    }

    #[test]
    fn a_truncated_file_is_refused_naming_the_line() {
        // cut inside the hierarchy
        let cut: String = STEP_CM.lines().take(40).collect::<Vec<_>>().join("\n");
        let e = err(&cut);
        assert!(matches!(e, BvhError::Truncated { line: 40, .. }), "{e}");
        assert!(e.to_string().starts_with("line 40:"), "{e}");
        // missing frame lines
        let lines: Vec<&str> = STEP_CM.lines().collect();
        let short = lines[..lines.len() - 3].join("\n");
        let e = err(&short);
        assert!(matches!(e, BvhError::Truncated { .. }), "{e}");
        assert!(e.to_string().contains("3 more frame line(s)"), "{e}");
    }

    #[test]
    fn unknown_channels_are_refused_naming_the_line() {
        let bad = STEP_CM.replacen(
            "CHANNELS 3 Zrotation Xrotation Yrotation",
            "CHANNELS 3 Zrotation Wrotation Yrotation",
            1,
        );
        assert_eq!(
            err(&bad),
            BvhError::UnknownChannel {
                line: first_channels_line(),
                name: "Wrotation".into()
            }
        );
    }

    #[test]
    fn mismatched_counts_are_refused_naming_the_line() {
        let lines: Vec<&str> = STEP_CM.lines().collect();
        let first_frame = lines
            .iter()
            .position(|l| l.starts_with("Frame Time"))
            .unwrap()
            + 1;
        // a frame with a value missing
        let mut v: Vec<String> = lines.iter().map(|s| s.to_string()).collect();
        let cut = v[first_frame + 2].rsplit_once(' ').unwrap().0.to_string();
        v[first_frame + 2] = cut;
        let e = err(&v.join("\n"));
        assert_eq!(
            e,
            BvhError::FrameValues {
                line: first_frame + 3,
                frame: 2,
                found: 65,
                expected: 66
            }
        );
        // more frames than declared
        let extra = format!("{STEP_CM}{}\n", lines[first_frame]);
        let e = err(&extra);
        assert_eq!(
            e,
            BvhError::ExtraFrames {
                line: lines.len() + 1,
                declared: 45
            }
        );
        // CHANNELS 6 with 3 names listed
        let bad = STEP_CM.replacen(
            "CHANNELS 3 Zrotation Xrotation Yrotation",
            "CHANNELS 6 Zrotation Xrotation Yrotation",
            1,
        );
        assert_eq!(
            err(&bad),
            BvhError::ChannelCount {
                line: first_channels_line(),
                declared: 6,
                listed: 3
            }
        );
        // and a bad number
        let bad = STEP_CM.replacen("OFFSET 0 95 0", "OFFSET 0 9x5 0", 1);
        assert_eq!(
            err(&bad),
            BvhError::Number {
                line: 4,
                text: "9x5".into()
            }
        );
    }
}
