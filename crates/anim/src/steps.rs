//! The hula steps as body-frame motion patterns: serde specs ([`StepKind`], [`StepSpec`],
//! [`DanceSpec`]) and, for each step, smooth periodic curves of the pelvis and the feet against
//! the beat ([`StepSpec::sample`]). [`crate::procedural`] turns a pattern into a clip on any
//! humanoid skeleton.
//!
//! Body frame: x = the dancer's left, y = up, z = forward (m, rad). A count is one beat:
//! `60 / tempo_bpm` seconds. `amplitude` (m) is the peak lateral hip sway for the swaying steps
//! and the pelvis circle radius for the 'ami steps; every other magnitude of a step (roll, step
//! width, heel lift, foot lift...) scales with `amplitude / 0.05 m`, so the default steps use the
//! domain notes' suggested values (sway ±5 cm, roll ±7°, heel lift 4 cm, hela 25 cm at 45°).
//!
//! | step | cycle (counts) | what moves |
//! |---|---|---|
//! | kāholo | 8 | R steps right, L closes, R steps, L closes with a tap (4 counts), then to the left; hips lead the travel by ¼ count and sway toward the stepping side by `amplitude` on each count |
//! | ka'o | 2 | feet fixed; hips sway ±`amplitude` side to side (sinusoid), lewa roll |
//! | hela | 4 | R foot placed 45° front-right on its ball and returned (2 counts), then L; hips shift `amplitude` over the supporting foot and sink |
//! | 'uwehe | 8 | lift R foot and step in place while the hips go left, both heels pop up (knees forward) and drop (4 counts), then mirrored |
//! | 'ami | 2 | feet fixed; pelvis circles front → left → back → right, radius `amplitude`, one circle per 2 counts |
//! | 'ami kūkū | 8 | 2 large slow circles (radius `amplitude`, 2 counts each) then 3 small fast ones (radius `amplitude`/2, 4/3 count each), rate and radius blended over ½ count |
//! | lele ('uwehe) | 8 | rise, R steps right (1), L points front (2), L closes while bending (3), heels lift and drop (4); then mirrored to the left |
//! | kāwelu | 8 | R heel taps each count (toes fixed) while L steps forward and back twice (4 counts), then the feet swap; hips follow the stepping foot |
//! | ʻami kāhela | 4 | one hip circle with the weight on the right hip and the left heel lifting (2 counts), slowing to a stop at the front and circling back over the left foot |
//! | kaʻapuni | 8 | ʻami circles while the body turns a full circle to the left, pivoting on the left foot; the right foot steps around, 45° each count |
//! | huli | 8 | kaʻo sway; a half turn to the right about the stance centre over counts 2–4 and 6–8, the feet stepping round |
//!
//! Every step is periodic in its cycle with a C¹ (smootherstep-based or sinusoidal) pattern, so
//! pose and velocity agree at t = 0 and t = period. Knees are bent throughout: the pelvis sinks
//! so that the knees flex [`BASE_KNEE_FLEXION_DEG`] in the stance, and the leg IK never lets the
//! flexion drop below [`MIN_KNEE_FLEXION_DEG`].

use std::f32::consts::PI;

use glam::Vec3;
use serde::{Deserialize, Serialize};

use crate::arms::{ArmMotion, ArmPose};
use crate::error::AnimError;

/// Knee flexion in the stance, before the step's own motion (deg).
pub const BASE_KNEE_FLEXION_DEG: f32 = 25.0;
/// The leg IK keeps every knee at least this bent (deg).
pub const MIN_KNEE_FLEXION_DEG: f32 = 10.0;
/// Nominal amplitude the other magnitudes are scaled from (m).
pub const NOMINAL_AMPLITUDE_M: f32 = 0.05;

/// A basic hula step.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum StepKind {
    /// Kāholo (vamp): travelling step-close-step-tap, 4 counts each way.
    Kaholo,
    /// Ka'o: side-to-side sway in place.
    Kao,
    /// Hela: foot placed at 45° front/side and returned, alternating.
    Hela,
    /// 'Uwehe: lift a foot and step down, heels pop up and drop.
    Uwehe,
    /// 'Ami: pelvis circles, feet fixed.
    Ami,
    /// 'Ami kūkū: 2 large slow circles then 3 small fast ones.
    AmiKuku,
    /// Lele 'uwehe: step out, point, close, heel pop.
    Lele,
    /// Kāwelu: heel taps on one foot while the other steps forward and back.
    Kawelu,
    /// ʻAmi kāhela: hip circles with the weight on the right hip and the left heel lifting,
    /// then reversed.
    AmiKahela,
    /// Kaʻapuni ("around the island"): a full turn to the left over 8 counts with ʻami,
    /// pivoting on the left foot while the right foot steps around.
    Kaapuni,
    /// Huli: kaʻo sway, turning half round over the last 2 of each 4 counts (a full turn to
    /// the right in a cycle).
    Huli,
}

impl StepKind {
    /// Every step.
    pub const ALL: [StepKind; 11] = [
        StepKind::Kaholo,
        StepKind::Kao,
        StepKind::Hela,
        StepKind::Uwehe,
        StepKind::Ami,
        StepKind::AmiKuku,
        StepKind::Lele,
        StepKind::Kawelu,
        StepKind::AmiKahela,
        StepKind::Kaapuni,
        StepKind::Huli,
    ];

    /// Counts (beats) in one full cycle of the step (both sides where it alternates).
    pub fn cycle_counts(self) -> u32 {
        match self {
            StepKind::Kaholo => 8,
            StepKind::Kao => 2,
            StepKind::Hela => 4,
            StepKind::Uwehe => 8,
            StepKind::Ami => 2,
            StepKind::AmiKuku => 8,
            StepKind::Lele => 8,
            StepKind::Kawelu => 8,
            StepKind::AmiKahela => 4,
            StepKind::Kaapuni => 8,
            StepKind::Huli => 8,
        }
    }

    /// The Hawaiian name as people write it, with the ʻokina (U+02BB) and kahakō; the ASCII
    /// names of project files stay the enum's serde names (`kao`, `uwehe`, ...).
    pub fn display_name(self) -> &'static str {
        match self {
            StepKind::Kaholo => "kāholo",
            StepKind::Kao => "kaʻo",
            StepKind::Hela => "hela",
            StepKind::Uwehe => "ʻuwehe",
            StepKind::Ami => "ʻami",
            StepKind::AmiKuku => "ʻami kūkū",
            StepKind::Lele => "lele ʻuwehe",
            StepKind::Kawelu => "kāwelu",
            StepKind::AmiKahela => "ʻami kāhela",
            StepKind::Kaapuni => "kaʻapuni",
            StepKind::Huli => "huli",
        }
    }
}

/// How a step ends in a sequence: as it is, or with a huli, a half turn over its last
/// [`StepEnding::COUNTS`] counts (the feet stepping round, the leading foot first). The next
/// step is danced facing the new way; see [`DanceSpec`] for how a dance with turns loops.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum StepEnding {
    /// No turn.
    #[default]
    None,
    /// Huli: a half turn to the right.
    Huli,
    /// Huli to the left: a half turn to the left.
    HuliLeft,
}

impl StepEnding {
    /// Every ending.
    pub const ALL: [StepEnding; 3] = [StepEnding::None, StepEnding::Huli, StepEnding::HuliLeft];

    /// Counts the turn takes, at the end of the step.
    pub const COUNTS: u32 = 2;

    /// True for [`StepEnding::None`].
    pub fn is_none(&self) -> bool {
        *self == StepEnding::None
    }

    /// The turn (rad, positive to the left).
    pub fn turn_rad(self) -> f32 {
        match self {
            StepEnding::None => 0.0,
            StepEnding::Huli => -PI,
            StepEnding::HuliLeft => PI,
        }
    }

    /// The name the Motion panel shows.
    pub fn display_name(self) -> &'static str {
        match self {
            StepEnding::None => "no turn",
            StepEnding::Huli => "huli (half turn right)",
            StepEnding::HuliLeft => "huli (half turn left)",
        }
    }
}

/// One step as the project stores it: which step, how fast, how big, for how long, the arm
/// motion danced with it and how it ends.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct StepSpec {
    /// The step.
    pub kind: StepKind,
    /// Tempo (beats per minute); one count is one beat.
    pub tempo_bpm: f32,
    /// Peak hip sway (or 'ami circle radius) (m).
    pub amplitude: f32,
    /// How many counts the step is danced for in a sequence (looping its cycle).
    pub counts: u32,
    /// The arms and hands (absent in older files: the ready position).
    #[serde(default)]
    pub arms: ArmMotion,
    /// A turn over the step's last counts (absent in older files: none; not written when
    /// none, so a project without turns saves as before).
    #[serde(default, skip_serializing_if = "StepEnding::is_none")]
    pub ending: StepEnding,
}

impl StepSpec {
    /// A step at the default tempo (90 BPM) and amplitude (5 cm) for one cycle.
    pub fn new(kind: StepKind) -> StepSpec {
        StepSpec {
            kind,
            tempo_bpm: 90.0,
            amplitude: NOMINAL_AMPLITUDE_M,
            counts: kind.cycle_counts(),
            arms: ArmMotion::Ready,
            ending: StepEnding::None,
        }
    }

    /// Checks the parameters (tempo 20–300 BPM, amplitude 0–0.2 m, counts ≥ 1).
    pub fn validate(&self) -> Result<(), AnimError> {
        if !(20.0..=300.0).contains(&self.tempo_bpm) {
            return Err(AnimError::Parameter(format!(
                "tempo {} BPM is outside 20–300",
                self.tempo_bpm
            )));
        }
        if !(0.0..=0.2).contains(&self.amplitude) {
            return Err(AnimError::Parameter(format!(
                "amplitude {} m is outside 0–0.2",
                self.amplitude
            )));
        }
        if self.counts == 0 {
            return Err(AnimError::Parameter(
                "a step needs at least one count".into(),
            ));
        }
        if self.ending != StepEnding::None && self.counts < StepEnding::COUNTS {
            return Err(AnimError::Parameter(format!(
                "a huli ending takes {} counts: the {} step has {}",
                StepEnding::COUNTS,
                self.kind.display_name(),
                self.counts
            )));
        }
        Ok(())
    }

    /// One count (s).
    pub fn beat_s(&self) -> f32 {
        60.0 / self.tempo_bpm
    }

    /// Counts in one cycle of the step danced with its arms: the least common multiple of
    /// the two cycles (the larger one, as every cycle is 1, 2, 4 or 8 counts).
    pub fn cycle_counts(&self) -> u32 {
        let (a, b) = (self.kind.cycle_counts(), self.arms.cycle_counts());
        let gcd = |mut x: u32, mut y: u32| {
            while y != 0 {
                (x, y) = (y, x % y);
            }
            x
        };
        a / gcd(a, b) * b
    }

    /// One full cycle of the step and its arms (s): the clip's period.
    pub fn period_s(&self) -> f32 {
        self.cycle_counts() as f32 * self.beat_s()
    }

    /// How long the step is danced in a sequence (s).
    pub fn duration_s(&self) -> f32 {
        self.counts as f32 * self.beat_s()
    }

    /// The step's body-frame pattern at time `t` (s), periodic with [`StepSpec::period_s`].
    pub fn sample(&self, t: f32) -> PatternSample {
        let n = self.kind.cycle_counts() as f32;
        let c = (t / self.beat_s()).rem_euclid(n);
        pattern(self.kind, c, self.amplitude)
    }

    /// The step's pattern at time `t` (s) from its start as danced in a sequence: the
    /// periodic [`StepSpec::sample`] plus the ending's turn over the last
    /// [`StepEnding::COUNTS`] counts of [`StepSpec::duration_s`] (held after it). The turn is
    /// about the stance centre (the step's own turns, as kaʻapuni's, go first); the leading
    /// foot (the right one for a turn to the right) lifts and steps round over 1.4 counts from
    /// the turn's start, the other over the last 1.4.
    pub fn sample_danced(&self, t: f32) -> PatternSample {
        let mut p = self.sample(t);
        let turn = self.ending.turn_rad();
        if turn == 0.0 {
            return p;
        }
        let c = t / self.beat_s() - (self.counts - StepEnding::COUNTS) as f32;
        let w = StepEnding::COUNTS as f32;
        let lead = if turn < 0.0 { 1 } else { 0 };
        let lag_start = 0.3 * w;
        let span = 0.7 * w;
        p.heading += turn * smootherstep(c / w);
        p.foot_heading[lead] += turn * smootherstep(c / span);
        p.foot_heading[1 - lead] += turn * smootherstep((c - lag_start) / span);
        let lift = 0.03 * self.amplitude / NOMINAL_AMPLITUDE_M;
        p.feet[lead].offset.y += lift * bump(c, 0.0, span);
        p.feet[1 - lead].offset.y += lift * bump(c, lag_start, lag_start + span);
        p
    }

    /// The arms (left, right) at time `t` (s), periodic with the arm motion's cycle.
    pub fn arms_at(&self, t: f32) -> [ArmPose; 2] {
        let n = self.arms.cycle_counts() as f32;
        self.arms.sample((t / self.beat_s()).rem_euclid(n))
    }
}

/// A sequence of steps with a cross-fade between consecutive ones (and from the last back to
/// the first when the dance loops).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct DanceSpec {
    /// The steps in order.
    pub steps: Vec<StepSpec>,
    /// Cross-fade time between consecutive steps (s).
    pub crossfade_s: f32,
    /// The direction the dancer faces, turned from the avatar's own front about the vertical
    /// (deg, positive turns to the dancer's left; absent in older files: 0). The whole body
    /// turns, so the capsules and the skirt follow. Steps that end with a huli
    /// ([`StepSpec::ending`]) turn the dancer further for the steps after them; when a pass's
    /// turns add up to a half turn, the next pass is danced facing the other way (the dance
    /// loops over two passes, as a dancer who turned keeps facing where she turned to).
    #[serde(default)]
    pub heading_deg: f32,
}

impl DanceSpec {
    /// Total length of one pass through the steps (s).
    pub fn duration_s(&self) -> f32 {
        self.steps.iter().map(StepSpec::duration_s).sum()
    }

    /// The default dance: 8 counts kāholo then 8 counts 'uwehe at 90 BPM, 0.3 s cross-fades.
    pub fn default_dance() -> DanceSpec {
        DanceSpec {
            steps: vec![
                StepSpec {
                    counts: 8,
                    ..StepSpec::new(StepKind::Kaholo)
                },
                StepSpec {
                    counts: 8,
                    ..StepSpec::new(StepKind::Uwehe)
                },
            ],
            crossfade_s: 0.3,
            heading_deg: 0.0,
        }
    }

    /// Checks every step and the cross-fade (≥ 0 and shorter than every step).
    pub fn validate(&self) -> Result<(), AnimError> {
        if self.steps.is_empty() {
            return Err(AnimError::Parameter(
                "a dance needs at least one step".into(),
            ));
        }
        for s in &self.steps {
            s.validate()?;
            if self.crossfade_s >= s.duration_s() {
                return Err(AnimError::Parameter(format!(
                    "cross-fade {} s is not shorter than the {} step ({} s)",
                    self.crossfade_s,
                    s.kind.display_name(),
                    s.duration_s()
                )));
            }
        }
        if self.crossfade_s.is_nan() || self.crossfade_s < 0.0 {
            return Err(AnimError::Parameter("cross-fade must be ≥ 0".into()));
        }
        if !self.heading_deg.is_finite() {
            return Err(AnimError::Parameter(
                "heading must be a finite angle".into(),
            ));
        }
        Ok(())
    }
}

/// One foot's target relative to its stance position, body frame.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct FootTarget {
    /// Ankle displacement from its stance position (m): x left, y up, z forward.
    pub offset: Vec3,
    /// Heel lift with the ball of the foot kept down (m).
    pub heel_lift: f32,
}

/// The pattern of a step at one instant, in the body frame.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PatternSample {
    /// Pelvis displacement from the (sunk) stance (m): x left, y up, z forward. Includes the
    /// travel and the sway.
    pub pelvis_offset: Vec3,
    /// Lateral sway alone (m): the part of `pelvis_offset.x` that is not travel.
    pub sway: f32,
    /// Pelvis roll about the forward axis (rad, positive lifts the left hip).
    pub roll: f32,
    /// Pelvis pitch about the left axis (rad, positive tips the pelvis forward).
    pub pitch: f32,
    /// Pelvis yaw about the up axis (rad, positive turns to the left).
    pub yaw: f32,
    /// Left and right foot targets.
    pub feet: [FootTarget; 2],
    /// Turn of the whole body about the vertical (rad, positive to the left), about the
    /// pivot: the body frame of every other field turns with it.
    pub heading: f32,
    /// Where the turn pivots, from the right foot (−1) through the stance centre (0) to the
    /// left foot (+1).
    pub pivot: f32,
    /// Each foot's own turn (rad, left and right): a stepping foot catches up with the
    /// body's heading in steps; its stance point turns about the pivot by this angle.
    pub foot_heading: [f32; 2],
}

/// 0 → 1 with zero first and second derivatives at both ends (clamped outside \[0, 1\]).
pub fn smootherstep(x: f32) -> f32 {
    let x = x.clamp(0.0, 1.0);
    x * x * x * (x * (x * 6.0 - 15.0) + 10.0)
}

/// Integral of [`smootherstep`] from 0 to x (x in \[0, 1\]; linear continuation above 1).
fn smootherstep_integral(x: f32) -> f32 {
    if x <= 0.0 {
        0.0
    } else if x >= 1.0 {
        0.5 + (x - 1.0)
    } else {
        x.powi(6) - 3.0 * x.powi(5) + 2.5 * x.powi(4)
    }
}

/// Transition from 0 to 1 over counts \[a, a + 1\].
fn ramp(c: f32, a: f32) -> f32 {
    smootherstep(c - a)
}

/// A bump 0 → 1 → 0 over counts \[a, b\] (sin², C¹).
pub(crate) fn bump(c: f32, a: f32, b: f32) -> f32 {
    if c <= a || c >= b {
        0.0
    } else {
        let s = ((c - a) / (b - a) * PI).sin();
        s * s
    }
}

const LEWA_ROLL_RAD: f32 = 7.0 * PI / 180.0;

/// Lewa: the hip away from the weight lifts (weight right → left hip up → positive roll), rad,
/// for a sideways sway of the pelvis `sway` (m).
fn lewa(sway: f32) -> f32 {
    -sway / NOMINAL_AMPLITUDE_M * LEWA_ROLL_RAD
}

/// The ʻami's hip circle: the pelvis at phase `th` (rad) on a circle of `radius` (m) about a
/// sideways `centre` (m), its roll following the sway (damped to 0.7 of the lewa) and its pitch
/// the forward part of the circle, at most `pitch_rad` (rad).
fn hip_circle(p: &mut PatternSample, centre: f32, radius: f32, th: f32, pitch_rad: f32) {
    let (s, co) = th.sin_cos();
    p.sway = centre + radius * s;
    p.pelvis_offset = Vec3::new(p.sway, 0.0, radius * co);
    p.roll = lewa(p.sway) * 0.7;
    p.pitch = pitch_rad * co;
}

fn pattern(kind: StepKind, c: f32, amp: f32) -> PatternSample {
    let k = amp / NOMINAL_AMPLITUDE_M;
    let mut p = PatternSample::default();
    match kind {
        StepKind::Kaholo => {
            // Positions of each foot along x over 8 counts (units of the step width w):
            // right foot steps right on counts 0-1 and 2-3, back left on 5-6 and 7-8; left foot
            // closes right on 1-2 and 3-4, steps left on 4-5 and 6-7.
            let w = 0.20 * k;
            let lift = 0.03 * k;
            let foot_x = |c: f32| {
                let xr = -(ramp(c, 0.0) + ramp(c, 2.0)) + ramp(c, 5.0) + ramp(c, 7.0);
                let xl = -(ramp(c, 1.0) + ramp(c, 3.0)) + ramp(c, 4.0) + ramp(c, 6.0);
                (xl, xr)
            };
            let (xl, xr) = foot_x(c);
            let yr = lift
                * (bump(c, 0.0, 1.0) + bump(c, 2.0, 3.0) + bump(c, 5.0, 6.0) + bump(c, 7.0, 8.0));
            let yl = lift
                * (bump(c, 1.0, 2.0) + bump(c, 3.0, 4.0) + bump(c, 4.0, 5.0) + bump(c, 6.0, 7.0));
            p.feet[0].offset = Vec3::new(xl * w, yl, 0.0);
            p.feet[1].offset = Vec3::new(xr * w, yr, 0.0);
            // The tap on counts 3-4 (left) and 7-8 (right): heel stays up, ball taps.
            p.feet[0].heel_lift = 0.02 * k * bump(c, 3.0, 4.0);
            p.feet[1].heel_lift = 0.02 * k * bump(c, 7.0, 8.0);
            // Travel centre (mid-point of the feet), led by a quarter count.
            let (xl_l, xr_l) = foot_x((c + 0.25).rem_euclid(8.0));
            let travel = 0.5 * (xr_l + xl_l) * w;
            // Sway toward the stepping side on each count: right for counts 0-4, left for 4-8.
            let dir = if c < 4.0 { -1.0 } else { 1.0 };
            let sway = dir * amp * bump(c.rem_euclid(1.0), 0.0, 1.0);
            p.sway = sway;
            p.pelvis_offset = Vec3::new(travel + sway, 0.0, 0.0);
            p.roll = lewa(sway);
        }
        StepKind::Kao => {
            let sway = amp * (PI * c).sin();
            p.sway = sway;
            p.pelvis_offset = Vec3::new(sway, 0.0, 0.0);
            p.roll = lewa(sway);
        }
        StepKind::Hela => {
            // Right foot out on 0-0.5, hold, back 1-1.5; left foot the same on 2-4.
            let d = 0.25 * k;
            let dir45 = |left: bool| Vec3::new(if left { 1.0 } else { -1.0 }, 0.0, 1.0).normalize();
            let out_r = smootherstep(c / 0.5) - smootherstep((c - 1.0) / 0.5);
            let out_l = smootherstep((c - 2.0) / 0.5) - smootherstep((c - 3.0) / 0.5);
            p.feet[1].offset = dir45(false) * d * out_r;
            p.feet[0].offset = dir45(true) * d * out_l;
            p.feet[1].heel_lift = 0.03 * k * out_r;
            p.feet[0].heel_lift = 0.03 * k * out_l;
            // Weight on the supporting (opposite) hip, and a little squat.
            let sway = amp * (out_r - out_l);
            p.sway = sway;
            p.pelvis_offset = Vec3::new(sway, -0.02 * k * (out_r + out_l), 0.0);
            p.roll = lewa(sway);
        }
        StepKind::Uwehe => {
            // Side 1 (counts 0-4): right foot lifts and steps in place (0-1), hips go left (0-2),
            // both heels pop (2-3) and drop (3-4). Side 2 mirrored on 4-8.
            let half = if c < 4.0 { 0 } else { 1 };
            let cc = c - 4.0 * half as f32;
            let lifted = if half == 0 { 1 } else { 0 };
            p.feet[lifted].offset = Vec3::new(0.0, 0.05 * k * bump(cc, 0.0, 1.0), 0.0);
            let heel = 0.04 * k * bump(cc, 1.8, 3.6);
            p.feet[0].heel_lift = heel;
            p.feet[1].heel_lift = heel;
            let side = if half == 0 { 1.0 } else { -1.0 };
            let sway = side * amp * bump(cc, 0.0, 4.0);
            p.sway = sway;
            p.pelvis_offset = Vec3::new(sway, 0.0, 0.01 * k * bump(cc, 1.8, 3.6));
            p.roll = lewa(sway);
        }
        StepKind::Ami => hip_circle(&mut p, 0.0, amp, PI * c, 0.5 * LEWA_ROLL_RAD * k),
        StepKind::AmiKuku => {
            let (th, r) = ami_kuku_phase(c);
            hip_circle(&mut p, 0.0, amp * r, th, 0.5 * LEWA_ROLL_RAD * k * r);
        }
        StepKind::Lele => {
            // Side 1 travels right: R out (0-1), L points front (1-2), L closes (2-3), heel pop
            // (3-4). Side 2 mirrors to the left on 4-8 and comes back to the start.
            let w = 0.20 * k;
            let f = 0.18 * k;
            let xr = -ramp(c, 0.0) + ramp(c, 6.0);
            let xl = -ramp(c, 2.0) + ramp(c, 4.0);
            let zr = f * (ramp(c, 5.0) - ramp(c, 6.0));
            let zl = f * (ramp(c, 1.0) - ramp(c, 2.0));
            let lift = 0.03 * k;
            let yr = lift * (bump(c, 0.0, 1.0) + bump(c, 6.0, 7.0));
            let yl = lift * (bump(c, 2.0, 3.0) + bump(c, 4.0, 5.0));
            p.feet[0].offset = Vec3::new(xl * w, yl, zl);
            p.feet[1].offset = Vec3::new(xr * w, yr, zr);
            let rise = 0.015 * k * (bump(c, 0.0, 1.0) + bump(c, 4.0, 5.0));
            let pop = 0.04 * k * (bump(c, 3.0, 4.0) + bump(c, 7.0, 8.0));
            p.feet[0].heel_lift = rise + pop + 0.05 * k * (bump(c, 1.0, 2.0));
            p.feet[1].heel_lift = rise + pop + 0.05 * k * (bump(c, 5.0, 6.0));
            let travel = 0.5 * (xl + xr) * w;
            let dir = if c < 4.0 { -1.0 } else { 1.0 };
            let sway = dir * amp * bump(c.rem_euclid(4.0), 0.0, 2.0);
            p.sway = sway;
            let bend = -0.03 * k * (bump(c, 2.0, 3.5) + bump(c, 6.0, 7.5));
            p.pelvis_offset = Vec3::new(travel + sway, bend, 0.0);
            p.roll = lewa(sway);
        }
        StepKind::Kawelu => {
            // Counts 0-4: R heel taps each count, L steps forward (0-1), back (1-2), twice.
            // Counts 4-8: swapped.
            let half = if c < 4.0 { 0 } else { 1 };
            let cc = c - 4.0 * half as f32;
            let (tap, step) = if half == 0 { (1, 0) } else { (0, 1) };
            let fwd = 0.15 * k;
            let z = fwd * (bump(cc, 0.0, 2.0) + bump(cc, 2.0, 4.0));
            p.feet[step].offset = Vec3::new(
                0.0,
                0.025 * k * (bump(cc, 0.0, 1.0) + bump(cc, 2.0, 3.0)),
                z,
            );
            p.feet[tap].heel_lift = 0.03 * k * (2.0 * PI * cc).sin().powi(2);
            let side = if step == 0 { 1.0 } else { -1.0 };
            let sway = side * amp * 0.6 * bump(cc, 0.0, 4.0);
            p.sway = sway;
            p.pelvis_offset = Vec3::new(sway, 0.0, 0.4 * z);
            p.roll = lewa(sway);
        }
        StepKind::AmiKahela => {
            // One circle with the weight over the right foot (counts 0-2), slowing to a stop
            // at the front and circling back the other way over the left foot (2-4); the heel
            // of the unweighted foot lifts a little.
            let g = if c < 2.0 {
                smootherstep(c / 2.0)
            } else {
                smootherstep((4.0 - c) / 2.0)
            };
            let centre = -0.4 * amp * (0.5 * PI * (c - 1.0)).cos();
            hip_circle(&mut p, centre, amp, 2.0 * PI * g, 0.5 * LEWA_ROLL_RAD * k);
            p.feet[0].heel_lift = 0.015 * k * bump(c, 0.0, 2.0);
            p.feet[1].heel_lift = 0.015 * k * bump(c, 2.0, 4.0);
        }
        StepKind::Kaapuni => {
            // 'Ami circles (one per 2 counts) while the body turns a full circle to the left at
            // an even rate, pivoting on the ball of the left foot; the right foot steps around
            // it once a count (45° each, lifted, in the first 0.6 count).
            hip_circle(&mut p, 0.0, amp, PI * c, 0.5 * LEWA_ROLL_RAD * k);
            p.heading = 0.25 * PI * c;
            p.pivot = 1.0;
            let steps: f32 = (0..8).map(|i| smootherstep((c - i as f32) / 0.6)).sum();
            p.foot_heading = [p.heading, 0.25 * PI * steps];
            p.feet[1].offset = Vec3::new(0.0, 0.03 * k * bump(c - c.floor(), 0.0, 0.6), 0.0);
            p.feet[0].heel_lift = 0.01 * k;
        }
        StepKind::Huli => {
            // Ka'o sway throughout; over the last 2 counts of each half the dancer turns half
            // round to the right about the stance centre, the right foot stepping round first
            // (counts 2-3.4), the left following (2.6-4). Counts 4-8 face the back; the cycle
            // ends a full turn round.
            let sway = amp * (PI * c).sin();
            p.sway = sway;
            p.pelvis_offset = Vec3::new(sway, 0.0, 0.0);
            p.roll = lewa(sway);
            let turn = |a: f32, w: f32| {
                -PI * (smootherstep((c - a) / w) + smootherstep((c - a - 4.0) / w))
            };
            p.heading = turn(2.0, 2.0);
            p.foot_heading = [turn(2.6, 1.4), turn(2.0, 1.4)];
            let lift = |a: f32| 0.03 * k * (bump(c, a, a + 1.4) + bump(c, a + 4.0, a + 5.4));
            p.feet[1].offset = Vec3::new(0.0, lift(2.0), 0.0);
            p.feet[0].offset = Vec3::new(0.0, lift(2.6), 0.0);
        }
    }
    p
}

/// 'Ami kūkū phase: (angle θ of the circle (rad), radius factor) at count c ∈ \[0, 8).
/// Angular rate π/count (large circles, radius 1) on counts 0-4 and 1.5π/count (small, radius
/// ½) on 4-8, blended by a smootherstep over ½ count centred on counts 4 and 8 (= 0). The blend
/// is odd-symmetric about each switch, so θ(8) = 2·2π + 3·2π exactly.
fn ami_kuku_phase(c: f32) -> (f32, f32) {
    let (w1, w2) = (PI, 1.5 * PI);
    let h = 0.25; // half window (counts)
    let win = 2.0 * h;
    // s(c): 0 → 1 around c = 4, 1 → 0 around c = 8 (and wrapping at 0).
    let up = |x: f32| smootherstep((x - (4.0 - h)) / win);
    let down = |x: f32| smootherstep((x - (8.0 - h)) / win);
    let wrap = |x: f32| 1.0 - smootherstep((x + h) / win); // tail of the switch at 0 (from -h)
    let s = up(c) - down(c) + wrap(c);
    // ∫0^c s: each smootherstep term integrates in closed form.
    let int_up = win * smootherstep_integral((c - (4.0 - h)) / win);
    let int_down = win * smootherstep_integral((c - (8.0 - h)) / win);
    // ∫0^c (1 - S((x + h)/win)) dx = c - win*(I((c+h)/win) - I(h/win))
    let int_wrap =
        c - win * (smootherstep_integral((c + h) / win) - smootherstep_integral(h / win));
    let int_s = int_up - int_down + int_wrap;
    let theta = w1 * c + (w2 - w1) * int_s;
    let radius = 1.0 - 0.5 * s;
    (theta, radius)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn patterns_are_periodic_and_c1() {
        for kind in StepKind::ALL {
            let spec = StepSpec::new(kind);
            let per = spec.period_s();
            let h = 1e-3;
            let a = spec.sample(0.0);
            let b = spec.sample(per);
            assert!(
                a.pelvis_offset.abs_diff_eq(b.pelvis_offset, 1e-5),
                "{kind:?}"
            );
            // Derivative just after 0 and just before the period agree.
            let v0 = (spec.sample(h).pelvis_offset - spec.sample(0.0).pelvis_offset) / h;
            let v1 = (spec.sample(per).pelvis_offset - spec.sample(per - h).pelvis_offset) / h;
            assert!(v0.abs_diff_eq(v1, 0.02), "{kind:?}: {v0:?} vs {v1:?}");
            // No jumps anywhere: consecutive samples are close.
            let n = 2000;
            for i in 0..n {
                let t0 = per * i as f32 / n as f32;
                let t1 = per * (i + 1) as f32 / n as f32;
                let d = (spec.sample(t1).pelvis_offset - spec.sample(t0).pelvis_offset).length();
                assert!(d < 0.01, "{kind:?} jumps at {t0}: {d}");
                for f in 0..2 {
                    let d =
                        (spec.sample(t1).feet[f].offset - spec.sample(t0).feet[f].offset).length();
                    assert!(d < 0.01, "{kind:?} foot {f} jumps at {t0}");
                }
            }
        }
    }

    #[test]
    fn ami_kuku_makes_five_circles_per_cycle() {
        let (th8, r8) = ami_kuku_phase(8.0);
        let (th0, r0) = ami_kuku_phase(0.0);
        assert!(th0.abs() < 1e-5);
        assert!((th8 - 10.0 * PI).abs() < 1e-3, "{th8}");
        assert!((r0 - r8).abs() < 1e-5);
        // Large circles in the first half, small in the second.
        assert!((ami_kuku_phase(2.0).1 - 1.0).abs() < 1e-5);
        assert!((ami_kuku_phase(6.0).1 - 0.5).abs() < 1e-5);
    }

    #[test]
    fn kao_sway_is_the_amplitude() {
        let spec = StepSpec {
            amplitude: 0.04,
            ..StepSpec::new(StepKind::Kao)
        };
        let xs: Vec<f32> = (0..=400)
            .map(|i| {
                spec.sample(spec.period_s() * i as f32 / 400.0)
                    .pelvis_offset
                    .x
            })
            .collect();
        let max = xs.iter().cloned().fold(f32::MIN, f32::max);
        let min = xs.iter().cloned().fold(f32::MAX, f32::min);
        assert!((max - 0.04).abs() < 1e-4 && (min + 0.04).abs() < 1e-4);
    }

    #[test]
    fn specs_roundtrip_json_and_validate() {
        let d = DanceSpec::default_dance();
        d.validate().unwrap();
        let json = serde_json::to_string(&d).unwrap();
        assert!(
            json.contains("\"kaholo\"") && json.contains("\"uwehe\""),
            "{json}"
        );
        let back: DanceSpec = serde_json::from_str(&json).unwrap();
        assert_eq!(back, d);
        let bad = StepSpec {
            tempo_bpm: 0.0,
            ..StepSpec::new(StepKind::Ami)
        };
        assert!(bad.validate().is_err());
        assert!(
            DanceSpec {
                steps: vec![],
                crossfade_s: 0.1,
                heading_deg: 0.0,
            }
            .validate()
            .is_err()
        );
    }
}
