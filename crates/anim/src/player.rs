//! Playback: play, pause, seek, speed, loop, cross-fades between clips, and sequences of clips
//! (a dance: 8 counts kāholo, then 8 counts 'uwehe...). The state at any time is a pure
//! function of the playback time, so seeking is exact and cheap.

use crate::clip::Clip;
use crate::error::AnimError;
use crate::pose::PoseMotion;
use crate::procedural::HulaRig;
use crate::skeleton::Skeleton;
use crate::steps::{DanceSpec, smootherstep};
use crate::transform::{Transform, TransformRate};

/// Counts a cross-fade into a step lasts when its arm motion differs from the step before's
/// (see [`Player::from_dance`]).
pub const ARM_CHANGE_COUNTS: f32 = 2.0;

/// One clip on the playback timeline: it starts at `start_s` and fades in over `fade_in_s` from
/// the segment before it.
#[derive(Clone, Debug, PartialEq)]
pub struct Segment {
    /// Index into [`Player::clips`].
    pub clip: usize,
    /// Timeline time where it starts (s).
    pub start_s: f32,
    /// Cross-fade from the previous segment (s).
    pub fade_in_s: f32,
}

/// Plays clips on one skeleton.
///
/// Two uses: *free* play ([`Player::play`], [`Player::cross_fade_to`]): the last segment plays
/// for ever, looping its clip when [`Player::looping`] is on, else holding its last frame; and
/// *sequences* ([`Player::play_sequence`]): every segment loops its clip for its duration and
/// [`Player::looping`] wraps the whole sequence (with a cross-fade from the last segment back to
/// the first).
#[derive(Clone, Debug)]
pub struct Player {
    clips: Vec<Clip>,
    segments: Vec<Segment>,
    /// End of the sequence (s); None in free play.
    end_s: Option<f32>,
    time_s: f32,
    speed: f32,
    playing: bool,
    looping: bool,
    scratch_local: Vec<Transform>,
    scratch_rate: Vec<TransformRate>,
}

impl Default for Player {
    fn default() -> Self {
        Player::new()
    }
}

/// Wraps `e` into \[0, d) (d > 0), or 0 when d = 0.
fn wrap(e: f32, d: f32) -> f32 {
    if d > 0.0 { e.rem_euclid(d) } else { 0.0 }
}

impl Player {
    /// A player with no clips (samples give the rest pose).
    pub fn new() -> Player {
        Player {
            clips: Vec::new(),
            segments: Vec::new(),
            end_s: None,
            time_s: 0.0,
            speed: 1.0,
            playing: false,
            looping: true,
            scratch_local: Vec::new(),
            scratch_rate: Vec::new(),
        }
    }

    /// Adds a clip (bound to the skeleton this player is sampled on); returns its index.
    pub fn add_clip(&mut self, clip: Clip) -> usize {
        self.clips.push(clip);
        self.clips.len() - 1
    }

    /// The clips.
    pub fn clips(&self) -> &[Clip] {
        &self.clips
    }

    /// The timeline segments.
    pub fn segments(&self) -> &[Segment] {
        &self.segments
    }

    fn check(&self, clip: usize) -> Result<(), AnimError> {
        if clip < self.clips.len() {
            Ok(())
        } else {
            Err(AnimError::Parameter(format!(
                "no clip {clip} (the player has {})",
                self.clips.len()
            )))
        }
    }

    /// Plays `clip` from its start, now, without a fade (free play).
    pub fn play(&mut self, clip: usize) -> Result<(), AnimError> {
        self.check(clip)?;
        self.segments = vec![Segment {
            clip,
            start_s: 0.0,
            fade_in_s: 0.0,
        }];
        self.end_s = None;
        self.time_s = 0.0;
        self.playing = true;
        Ok(())
    }

    /// Starts `clip` from its beginning now, cross-fading from what plays over `fade_s` (s).
    /// The previous clip keeps running during the fade. Leaves a sequence for free play.
    pub fn cross_fade_to(&mut self, clip: usize, fade_s: f32) -> Result<(), AnimError> {
        self.check(clip)?;
        if fade_s.is_nan() || fade_s < 0.0 {
            return Err(AnimError::Parameter("fade time must be ≥ 0".into()));
        }
        if self.segments.is_empty() {
            return self.play(clip);
        }
        // Keep only the segment now playing as the one faded from.
        // In a sequence this leaves it for free play.
        let i = self.segment_index(self.time_s);
        let cur = self.segments[i].clone();
        self.end_s = None;
        self.segments = vec![
            Segment {
                fade_in_s: 0.0,
                ..cur
            },
            Segment {
                clip,
                start_s: self.time_s,
                fade_in_s: fade_s,
            },
        ];
        self.playing = true;
        Ok(())
    }

    /// Plays a sequence of (clip, duration in s), each clip looping for its duration, with a
    /// cross-fade of `crossfade_s` into each segment (also from the last back to the first when
    /// looping).
    pub fn play_sequence(
        &mut self,
        items: &[(usize, f32)],
        crossfade_s: f32,
    ) -> Result<(), AnimError> {
        if items.is_empty() {
            return Err(AnimError::Parameter("an empty sequence".into()));
        }
        let mut t = 0.0;
        let mut segs = Vec::new();
        for &(clip, d) in items {
            self.check(clip)?;
            if !d.is_finite()
                || d <= 0.0
                || crossfade_s.is_nan()
                || crossfade_s < 0.0
                || crossfade_s >= d
            {
                return Err(AnimError::Parameter(format!(
                    "segment duration {d} s must be > 0 and longer than the cross-fade {crossfade_s} s"
                )));
            }
            segs.push(Segment {
                clip,
                start_s: t,
                fade_in_s: crossfade_s,
            });
            t += d;
        }
        self.segments = segs;
        self.end_s = Some(t);
        self.time_s = 0.0;
        self.playing = true;
        Ok(())
    }

    /// Pauses (time stops; velocities are zero).
    pub fn pause(&mut self) {
        self.playing = false;
    }

    /// Resumes after a pause.
    pub fn resume(&mut self) {
        self.playing = true;
    }

    /// True while time runs.
    pub fn is_playing(&self) -> bool {
        self.playing
    }

    /// Playback speed factor (1 = real time; negative plays backwards).
    pub fn speed(&self) -> f32 {
        self.speed
    }

    /// Sets the speed factor.
    pub fn set_speed(&mut self, speed: f32) {
        if speed.is_finite() {
            self.speed = speed;
        }
    }

    /// Whether clips (free play) or the sequence wrap around.
    pub fn looping(&self) -> bool {
        self.looping
    }

    /// Sets looping.
    pub fn set_looping(&mut self, on: bool) {
        self.looping = on;
        self.time_s = self.normalise(self.time_s);
    }

    /// Timeline time (s).
    pub fn time_s(&self) -> f32 {
        self.time_s
    }

    /// Length of the sequence (s), None in free play.
    pub fn duration_s(&self) -> Option<f32> {
        self.end_s
    }

    fn normalise(&self, t: f32) -> f32 {
        match self.end_s {
            Some(end) if self.looping => wrap(t, end),
            Some(end) => t.clamp(0.0, end),
            None => t.max(0.0),
        }
    }

    /// Jumps to timeline time `t` (s).
    pub fn seek(&mut self, t: f32) {
        if t.is_finite() {
            self.time_s = self.normalise(t);
        }
    }

    /// Advances time by `dt` wall seconds (times the speed) when playing.
    pub fn advance(&mut self, dt: f32) {
        if self.playing && dt.is_finite() {
            self.time_s = self.normalise(self.time_s + dt * self.speed);
        }
    }

    fn segment_index(&self, t: f32) -> usize {
        self.segments
            .iter()
            .rposition(|s| s.start_s <= t)
            .unwrap_or(0)
    }

    /// Clip time (s) of segment `i` after `e` seconds in it.
    fn clip_time(&self, i: usize, e: f32) -> f32 {
        let seg = &self.segments[i];
        let c = &self.clips[seg.clip];
        let d = c.duration();
        let in_sequence = self.end_s.is_some();
        let local = if in_sequence || self.looping {
            wrap(e, d)
        } else {
            e.clamp(0.0, d)
        };
        c.start_s + local
    }

    /// Samples the playback at the current time into `motion` (local transforms and rates, world
    /// matrices and their derivatives), on top of the rest pose. Rates are d/dt of WALL time:
    /// scaled by the speed, zero when paused. Cross-fades blend transforms with a smootherstep
    /// weight and include the weight's own rate in the velocities.
    pub fn sample(&mut self, skeleton: &Skeleton, motion: &mut PoseMotion) {
        motion.reset_to_rest(skeleton);
        if self.segments.is_empty() || self.clips.is_empty() {
            motion.update_world(skeleton);
            return;
        }
        let t = self.time_s;
        let i = self.segment_index(t);
        let seg = self.segments[i].clone();
        let e = t - seg.start_s;
        let ct = self.clip_time(i, e);
        self.clips[seg.clip].sample_with_rates(ct, &mut motion.local, &mut motion.local_rate);

        // The segment faded from: the previous one, or the last one when a sequence wrapped.
        let prev = if seg.fade_in_s > 0.0 && e < seg.fade_in_s {
            if i > 0 {
                Some((i - 1, t - self.segments[i - 1].start_s))
            } else if let (Some(end), true) = (self.end_s, self.looping) {
                let last = self.segments.len() - 1;
                Some((last, t + end - self.segments[last].start_s))
            } else {
                None
            }
        } else {
            None
        };
        if let Some((pi, pe)) = prev {
            let n = skeleton.len();
            self.scratch_local.clear();
            self.scratch_local
                .extend(skeleton.joints.iter().map(|j| j.rest));
            self.scratch_rate.clear();
            self.scratch_rate.resize(n, TransformRate::ZERO);
            let pct = self.clip_time(pi, pe);
            let pclip = self.segments[pi].clip;
            self.clips[pclip].sample_with_rates(
                pct,
                &mut self.scratch_local,
                &mut self.scratch_rate,
            );
            let x = e / seg.fade_in_s;
            let w = smootherstep(x);
            // d/dT of smootherstep(e / fade) = 30 x²(1-x)² / fade
            let wd = 30.0 * x * x * (1.0 - x) * (1.0 - x) / seg.fade_in_s;
            for j in 0..n {
                let (a, ra) = (self.scratch_local[j], self.scratch_rate[j]);
                let (b, rb) = (motion.local[j], motion.local_rate[j]);
                let rel = {
                    let bq = if a.rotation.dot(b.rotation) < 0.0 {
                        -b.rotation
                    } else {
                        b.rotation
                    };
                    (bq * a.rotation.inverse()).to_scaled_axis()
                };
                motion.local[j] = a.blend(&b, w);
                motion.local_rate[j] = TransformRate {
                    translation: ra.translation.lerp(rb.translation, w)
                        + (b.translation - a.translation) * wd,
                    angular: ra.angular.lerp(rb.angular, w) + rel * wd,
                    scale: ra.scale.lerp(rb.scale, w) + (b.scale - a.scale) * wd,
                };
            }
        }
        let k = if self.playing { self.speed } else { 0.0 };
        if k != 1.0 {
            for r in &mut motion.local_rate {
                r.translation *= k;
                r.angular *= k;
                r.scale *= k;
            }
        }
        motion.update_world(skeleton);
    }

    /// A player for a dance on `skeleton`: each step baked once on a [`HulaRig`] (identical
    /// steps facing the same way share a clip), played as a looping sequence with the dance's
    /// cross-fades. A step that ends with a huli turns the steps after it; when the turns of
    /// one pass add up to a half turn (an odd number of huli), the sequence holds two passes,
    /// the second danced facing the other way, so that it loops where it started.
    ///
    /// Where a step's arm motion differs from the one before it (the last step's, for the
    /// first), the cross-fade into it lasts [`ARM_CHANGE_COUNTS`] of its counts (at least the
    /// dance's cross-fade, at most half the step): the arms go from one motion's pose to the
    /// other's at a dancer's speed (a 0.3 s fade from kāholo arms to lani moved the hands at
    /// 9 m/s at 150 BPM).
    pub fn from_dance(skeleton: &Skeleton, dance: &DanceSpec) -> Result<Player, AnimError> {
        dance.validate()?;
        let rig = HulaRig::from_skeleton(skeleton)?;
        let n = dance.steps.len();
        let fades: Vec<f32> = (0..n)
            .map(|i| {
                let (s, before) = (&dance.steps[i], &dance.steps[(i + n - 1) % n]);
                if s.arms == before.arms {
                    dance.crossfade_s
                } else {
                    (ARM_CHANGE_COUNTS * s.beat_s())
                        .min(0.5 * s.duration_s())
                        .max(dance.crossfade_s)
                }
            })
            .collect();
        let tail_s = fades.iter().copied().fold(dance.crossfade_s, f32::max);
        let halves: i32 = dance
            .steps
            .iter()
            .map(|s| (s.ending.turn_rad() / std::f32::consts::PI).round() as i32)
            .sum();
        let passes = if halves % 2 == 0 { 1 } else { 2 };
        let mut p = Player::new();
        let mut baked: Vec<(crate::steps::StepSpec, i32, usize)> = Vec::new();
        let mut items = Vec::new();
        // The heading in half turns from the dance's own, kept modulo a full turn.
        let mut turned = 0i32;
        for _ in 0..passes {
            for s in &dance.steps {
                // A cycle baked once serves any length; a step with an ending is baked whole.
                let key = match s.ending {
                    crate::steps::StepEnding::None => crate::steps::StepSpec { counts: 0, ..*s },
                    _ => *s,
                };
                let idx = match baked.iter().find(|(k, h, _)| *k == key && *h == turned) {
                    Some((_, _, i)) => *i,
                    None => {
                        let heading =
                            dance.heading_deg.to_radians() + turned as f32 * std::f32::consts::PI;
                        let clip = rig.bake_danced(skeleton, s, heading, tail_s)?;
                        let i = p.add_clip(clip);
                        baked.push((key, turned, i));
                        i
                    }
                };
                items.push((idx, s.duration_s()));
                turned = (turned + (s.ending.turn_rad() / std::f32::consts::PI).round() as i32)
                    .rem_euclid(2);
            }
        }
        p.play_sequence(&items, dance.crossfade_s)?;
        for (seg, fade) in p.segments.iter_mut().zip(fades.iter().cycle()) {
            seg.fade_in_s = *fade;
        }
        Ok(p)
    }
}
