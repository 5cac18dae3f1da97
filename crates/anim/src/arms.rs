//! Hula arm and hand motions as body-frame key poses of the two arms ([`ArmMotion`]), timed to
//! the counts of the step they are danced with. [`crate::procedural`] aims the upper arm, the
//! forearm and the hand of any humanoid skeleton at them.
//!
//! Each arm's pose is four things in the body frame (x = the dancer's left, y = up,
//! z = forward): the direction of the upper arm (shoulder → elbow), of the forearm (elbow →
//! wrist), the wrist flexion (rad, positive lifts the fingertips; the bend is about the
//! horizontal axis across the forearm) and the curl of the fingers (rad at each finger joint,
//! where the skeleton has fingers: a soft curl, 0.15–0.3, in most poses; open, 0.05, for lani,
//! ua's raised hands, mauna, the opened flower and aloha; a closed bud, 0.5, for pua). Between
//! keys the directions turn along great circles and the flexion and curl follow a
//! [`smootherstep`] (C², so a held pose is reached without a jolt); waves and flutters of the
//! wrist (and ua's fingers) are added on top with a whole number of periods per count. The
//! first and last key of every motion are the same pose, so a motion loops exactly.
//!
//! | motion | cycle | key poses (counts) |
//! |---|---|---|
//! | ready (`ready`) | — | the soft ready position: upper arms down and out, forearms forward (the steps' old pose) |
//! | hands on hips (`hips`) | — | both hands resting on the hips, elbows out and a little back (the ʻami's usual arms) |
//! | kāholo arms (`kaholo`) | 8 | counts 0–2¾: right arm out at shoulder height to the right, soft elbow, left hand at the chest with the fingers toward the right; over counts 2¾–4 the arms change to the mirrored pose for counts 4–6¾, and back over 6¾–8; the wrists wave once a count |
//! | kai, ocean (`kai`) | 4 | both arms low and forward toward the right (counts 0–1), sweeping to the left (1–2), held (2–3) and back (3–4); the wrists roll a wave each count, the forearms rise and fall with it |
//! | ua, rain (`ua`) | 4 | hands rise diagonally up and out (0–1), then come down in front (1–3½) with the fingers fluttering (two flutters a count) |
//! | pua, flower (`pua`) | 4 | hands together in front of the chest, palms up (0–1), offered forward and up as the flower opens (1–2½), held (2½–3), back (3–4) |
//! | lani, sky (`lani`) | 4 | arms out at the sides (0) rise overhead in a U, palms up (1½), held (2½), and come down to the sides (4) |
//! | mauna, mountain (`mauna`) | 4 | fingertips together in front of the chest (0) rise to a peak above the head (2), held (3), back (4) |
//! | aloha (`aloha`) | 4 | hands crossed over the heart (0–1), opened forward with the palms up (1–2½), held (2½–3), back to the heart (3–4) |

use std::f32::consts::PI;

use glam::Vec3;
use serde::{Deserialize, Serialize};

use crate::steps::{bump, smootherstep};

/// The pose of one arm in the body frame (x left, y up, z forward).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ArmPose {
    /// Shoulder → elbow direction (unit vector).
    pub upper: Vec3,
    /// Elbow → wrist direction (unit vector).
    pub fore: Vec3,
    /// Wrist flexion (rad, positive lifts the fingertips).
    pub wrist: f32,
    /// Finger curl toward the palm at each finger joint (rad; 0 = straight, the open hand of
    /// lani and ua), where the skeleton has fingers (the thumb curls half as much).
    pub fingers: f32,
}

/// A hula arm and hand motion, danced with any step (the project stores one per step).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ArmMotion {
    /// The soft ready position (the arms the steps had before arm motions existed).
    #[default]
    Ready,
    /// Hands resting on the hips.
    Hips,
    /// Kāholo arms: extended to the travel side, the other hand at the chest, then swapped.
    Kaholo,
    /// Kai, the ocean: waves rolling low in front, to one side and the other.
    Kai,
    /// Ua, the rain: hands rise, then fall with fluttering fingers.
    Ua,
    /// Pua, the flower: hands offered forward and up, opening.
    Pua,
    /// Lani, the sky or heaven: arms rise overhead.
    Lani,
    /// Mauna, the mountain: fingertips meet in a peak above the head.
    Mauna,
    /// Aloha: hands to the heart, then out.
    Aloha,
}

/// A key pose at a count: (count, left arm, right arm).
type Key = (f32, ArmPose, ArmPose);

const fn pose(upper: [f32; 3], fore: [f32; 3], wrist: f32, fingers: f32) -> ArmPose {
    ArmPose {
        upper: Vec3::from_array(upper),
        fore: Vec3::from_array(fore),
        wrist,
        fingers,
    }
}

/// The left arm's poses (the right arm is the mirror image, [`mirror`]).
const READY: ArmPose = pose([0.45, -0.85, 0.25], [0.1, -0.3, 1.0], 0.0, 0.25);
const HIP: ArmPose = pose([0.55, -0.75, -0.3], [-0.55, -0.55, 0.45], 0.0, 0.3);
const SIDE: ArmPose = pose([0.95, -0.15, 0.25], [0.92, -0.05, 0.38], 0.15, 0.1);
const CHEST: ArmPose = pose([0.7, -0.45, 0.55], [-0.9, 0.05, 0.4], 0.0, 0.15);
const FRONT_LOW: ArmPose = pose([0.3, -0.75, 0.6], [0.15, -0.1, 1.0], 0.1, 0.15);
const RAIN_HIGH: ArmPose = pose([0.6, 0.55, 0.58], [0.55, 0.6, 0.58], 0.3, 0.05);
const OVERHEAD: ArmPose = pose([0.35, 0.92, 0.15], [-0.35, 0.93, 0.1], 0.3, 0.05);
const CHEST_TIPS: ArmPose = pose([0.55, -0.6, 0.58], [-0.75, 0.3, 0.6], 0.0, 0.05);
const PEAK: ArmPose = pose([0.4, 0.75, 0.5], [-0.45, 0.8, 0.4], 0.0, 0.05);
const HEART: ArmPose = pose([0.15, -0.7, 0.7], [-0.95, 0.3, 0.1], 0.0, 0.15);
const OPEN: ArmPose = pose([0.45, -0.4, 0.8], [0.35, 0.05, 0.94], 0.2, 0.05);
const BUD: ArmPose = pose([0.3, -0.8, 0.5], [-0.35, 0.35, 0.87], 0.5, 0.5);
const BLOOM: ArmPose = pose([0.5, -0.1, 0.86], [0.4, 0.35, 0.85], 0.35, 0.05);
/// Kai: the left arm when both reach to the right (forward, across the body)...
const KAI_ACROSS: ArmPose = pose([0.05, -0.6, 0.8], [-0.6, -0.15, 0.78], 0.0, 0.15);
/// ...and the right arm then (out to its own side).
const KAI_OUT: ArmPose = pose([0.75, -0.5, 0.45], [0.85, -0.15, 0.5], 0.0, 0.15);

/// The mirror image of a left-arm pose: the right arm's.
pub fn mirror(p: ArmPose) -> ArmPose {
    let m = |v: Vec3| Vec3::new(-v.x, v.y, v.z);
    ArmPose {
        upper: m(p.upper),
        fore: m(p.fore),
        wrist: p.wrist,
        fingers: p.fingers,
    }
}

/// Both arms in the same (mirrored) pose.
fn both(c: f32, left: ArmPose) -> Key {
    (c, left, mirror(left))
}

impl ArmMotion {
    /// Every motion, in the order the Motion panel lists them.
    pub const ALL: [ArmMotion; 9] = [
        ArmMotion::Ready,
        ArmMotion::Hips,
        ArmMotion::Kaholo,
        ArmMotion::Kai,
        ArmMotion::Ua,
        ArmMotion::Pua,
        ArmMotion::Lani,
        ArmMotion::Mauna,
        ArmMotion::Aloha,
    ];

    /// Counts in one cycle of the motion (1 for the held positions).
    pub fn cycle_counts(self) -> u32 {
        match self {
            ArmMotion::Ready | ArmMotion::Hips => 1,
            ArmMotion::Kaholo => 8,
            _ => 4,
        }
    }

    /// The name the window shows: the Hawaiian word with kahakō and ʻokina (U+02BB) where the
    /// motion has one, with its meaning; the project file uses the ASCII serde names.
    pub fn display_name(self) -> &'static str {
        match self {
            ArmMotion::Ready => "ready",
            ArmMotion::Hips => "hands on hips",
            ArmMotion::Kaholo => "kāholo arms",
            ArmMotion::Kai => "kai (ocean)",
            ArmMotion::Ua => "ua (rain)",
            ArmMotion::Pua => "pua (flower)",
            ArmMotion::Lani => "lani (sky)",
            ArmMotion::Mauna => "mauna (mountain)",
            ArmMotion::Aloha => "aloha",
        }
    }

    /// The key poses of one cycle, first and last equal.
    fn keys(self) -> Vec<Key> {
        match self {
            ArmMotion::Ready => vec![both(0.0, READY), both(1.0, READY)],
            ArmMotion::Hips => vec![both(0.0, HIP), both(1.0, HIP)],
            ArmMotion::Kaholo => {
                let to_right = (CHEST, mirror(SIDE));
                let to_left = (SIDE, mirror(CHEST));
                vec![
                    (0.0, to_right.0, to_right.1),
                    (2.75, to_right.0, to_right.1),
                    (4.0, to_left.0, to_left.1),
                    (6.75, to_left.0, to_left.1),
                    (8.0, to_right.0, to_right.1),
                ]
            }
            ArmMotion::Kai => {
                let right = (KAI_ACROSS, mirror(KAI_OUT));
                let left = (KAI_OUT, mirror(KAI_ACROSS));
                vec![
                    (0.0, right.0, right.1),
                    (1.0, right.0, right.1),
                    (2.0, left.0, left.1),
                    (3.0, left.0, left.1),
                    (4.0, right.0, right.1),
                ]
            }
            ArmMotion::Ua => vec![
                both(0.0, FRONT_LOW),
                both(1.0, RAIN_HIGH),
                both(3.5, FRONT_LOW),
                both(4.0, FRONT_LOW),
            ],
            ArmMotion::Pua => vec![
                both(0.0, BUD),
                both(1.0, BUD),
                both(2.5, BLOOM),
                both(3.0, BLOOM),
                both(4.0, BUD),
            ],
            ArmMotion::Lani => vec![
                both(0.0, SIDE),
                both(1.5, OVERHEAD),
                both(2.5, OVERHEAD),
                both(4.0, SIDE),
            ],
            ArmMotion::Mauna => vec![
                both(0.0, CHEST_TIPS),
                both(2.0, PEAK),
                both(3.0, PEAK),
                both(4.0, CHEST_TIPS),
            ],
            ArmMotion::Aloha => vec![
                both(0.0, HEART),
                both(1.0, HEART),
                both(2.5, OPEN),
                both(3.0, OPEN),
                both(4.0, HEART),
            ],
        }
    }

    /// Wrist motion added to the keyed flexion at count `c` (rad): waves and flutters, a whole
    /// number of periods per count, zero where the motion holds still.
    fn wrist_wave(self, c: f32) -> f32 {
        // Phase within the count: exactly 0 on every whole count, so the loop closes exactly.
        let f = c - c.floor();
        match self {
            ArmMotion::Ready | ArmMotion::Hips => 0.0,
            ArmMotion::Kaholo => 0.2 * (2.0 * PI * f).sin(),
            ArmMotion::Kai => 0.35 * (2.0 * PI * f).sin(),
            ArmMotion::Ua => 0.25 * (4.0 * PI * f).sin() * bump(c, 1.0, 3.5),
            _ => 0.12 * (2.0 * PI * f).sin(),
        }
    }

    /// Both arms (left, right) at count `c` of the motion's cycle (wrapped into it).
    pub fn sample(self, c: f32) -> [ArmPose; 2] {
        let n = self.cycle_counts() as f32;
        let c = if c >= 0.0 && c <= n {
            c
        } else {
            c.rem_euclid(n)
        };
        let keys = self.keys();
        let i = keys
            .windows(2)
            .position(|w| c <= w[1].0)
            .unwrap_or(keys.len() - 2);
        let (a, b) = (&keys[i], &keys[i + 1]);
        let s = smootherstep((c - a.0) / (b.0 - a.0));
        // Directions turn along their great circle at the eased rate (a normalised straight
        // line would turn up to 2.4 times faster mid-way between keys 130° apart); the ends of
        // a segment are its keys exactly.
        let mix = |p: ArmPose, q: ArmPose| ArmPose {
            upper: arc_between(p.upper, q.upper, s),
            fore: arc_between(p.fore, q.fore, s),
            wrist: p.wrist * (1.0 - s) + q.wrist * s,
            fingers: p.fingers * (1.0 - s) + q.fingers * s,
        };
        let mut arms = [mix(a.1, b.1), mix(a.2, b.2)];
        let wave = self.wrist_wave(c);
        // Ua's rain: the fingers flutter with the wrists, from the open hand.
        let flutter = if self == ArmMotion::Ua {
            0.2 * bump((2.0 * (c - c.floor())).fract(), 0.0, 1.0) * bump(c, 1.0, 3.5)
        } else {
            0.0
        };
        for arm in &mut arms {
            arm.wrist += wave;
            arm.fingers += flutter;
        }
        if self == ArmMotion::Kai {
            // The forearms rise with the wave a quarter count ahead of the wrist.
            let lift = 0.15 * (2.0 * PI * (c - c.floor()) + 0.5 * PI).sin();
            for arm in &mut arms {
                arm.fore = (arm.fore + Vec3::Y * lift).normalize();
            }
        }
        arms
    }
}

/// The unit direction a fraction `s` of the way from `a` to `b` along their great circle
/// (spherical interpolation of the normalised directions): `a` at 0 and `b` at 1 exactly.
fn arc_between(a: Vec3, b: Vec3, s: f32) -> Vec3 {
    let (a, b) = (a.normalize(), b.normalize());
    let theta = a.dot(b).clamp(-1.0, 1.0).acos();
    if theta < 1e-4 {
        return (a * (1.0 - s) + b * s).normalize();
    }
    let sin = theta.sin();
    (a * (((1.0 - s) * theta).sin() / sin) + b * ((s * theta).sin() / sin)).normalize()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn angle(a: Vec3, b: Vec3) -> f32 {
        a.angle_between(b)
    }

    #[test]
    fn every_motion_loops_exactly() {
        for m in ArmMotion::ALL {
            let n = m.cycle_counts() as f32;
            let (a, b) = (m.sample(0.0), m.sample(n));
            for k in 0..2 {
                assert!((a[k].upper - b[k].upper).length() < 1e-9, "{m:?}");
                assert!((a[k].fore - b[k].fore).length() < 1e-9, "{m:?}");
                assert!((a[k].wrist - b[k].wrist).abs() < 1e-6, "{m:?}");
                assert!((a[k].fingers - b[k].fingers).abs() < 1e-6, "{m:?}");
            }
        }
    }

    #[test]
    fn motions_are_continuous_at_60_hz() {
        // At the fastest tempo (300 BPM) a 1/60 s sample is 1/12 count.
        for m in ArmMotion::ALL {
            let n = m.cycle_counts() as f32;
            let steps = (n * 12.0) as usize * 4;
            let mut prev = m.sample(0.0);
            let mut max = 0.0f32;
            for i in 1..=steps {
                let cur = m.sample(n * i as f32 / steps as f32);
                for k in 0..2 {
                    max = max
                        .max(angle(prev[k].upper, cur[k].upper))
                        .max(angle(prev[k].fore, cur[k].fore))
                        .max((prev[k].wrist - cur[k].wrist).abs())
                        .max((prev[k].fingers - cur[k].fingers).abs());
                }
                prev = cur;
            }
            // 1/48 count per sample: at 90 BPM that is 1/32 s.
            assert!(max < 0.2, "{m:?} turns {max} rad in 1/48 count");
        }
    }

    #[test]
    fn poses_match_their_descriptions() {
        // Lani: both hands above the head at count 2 (upper arm and forearm point up).
        let l = ArmMotion::Lani.sample(2.0);
        assert!(l[0].upper.y > 0.85 && l[1].fore.y > 0.85);
        // Kāholo arms: the right arm out to the right on counts 0-3, the left on 4-7.
        let k = ArmMotion::Kaholo.sample(1.5);
        assert!(k[1].upper.x < -0.9 && k[0].fore.x < -0.8);
        let k = ArmMotion::Kaholo.sample(5.5);
        assert!(k[0].upper.x > 0.9 && k[1].fore.x > 0.8);
        // Hands on hips: upper arms down, out and back; forearms in toward the body.
        let h = ArmMotion::Hips.sample(0.3);
        assert!(h[0].upper.z < 0.0 && h[0].fore.x < 0.0 && h[1].fore.x > 0.0);
        // Ua: the hands are up at count 1 and low in front at the end.
        assert!(ArmMotion::Ua.sample(1.0)[0].fore.y > 0.5);
        assert!(ArmMotion::Ua.sample(3.8)[0].fore.y < 0.0);
        // Ready is the steps' old arm pose, static.
        let r = ArmMotion::Ready.sample(0.7)[0];
        assert!(r.upper.angle_between(READY.upper) < 1e-6 && r.wrist == 0.0);
        assert_eq!(ArmMotion::default(), ArmMotion::Ready);
    }

    #[test]
    fn names_are_ascii_in_files() {
        for m in ArmMotion::ALL {
            let s = serde_json::to_string(&m).unwrap();
            assert!(s.is_ascii(), "{s}");
            let back: ArmMotion = serde_json::from_str(&s).unwrap();
            assert_eq!(back, m);
        }
        assert_eq!(
            serde_json::to_string(&ArmMotion::Kaholo).unwrap(),
            "\"kaholo\""
        );
    }
}
