//! Motion panel: the step sequence (anim) with each step's arm motion, tempo and amplitude,
//! the direction the dance faces, playback and the timeline.

use super::motion_source_panel::motion_position;
use super::{Span, length, quantity, slider};
use anim::{ArmMotion, DanceSpec, StepEnding, StepKind, StepSpec};
use pattern::UnitSystem;
use project::Motion;

/// Playback commands from the panel (not design edits: not undone, not saved).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct MotionRequests {
    /// Toggle play/pause.
    pub toggle_play: bool,
    /// Jump to this dance time, s.
    pub seek_s: Option<f64>,
    /// A new budget for the frame cache, bytes.
    pub cache_budget_bytes: Option<usize>,
}

/// Playback state shown by the panel.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Playback<'a> {
    /// Playing.
    pub playing: bool,
    /// Scene time, s (the timeline shows its place in the pass, [`motion_position`]).
    pub time_s: f64,
    /// Length of the clip playing when the motion is a clip (not the steps), s; `None` while
    /// the scene is being built.
    pub clip_duration_s: Option<f64>,
    /// The runs of kept frames, `(first, last)` scene times, s: shaded under the timeline (a
    /// seek there shows the frame at once).
    pub kept: &'a [(f64, f64)],
    /// Bytes the frame cache holds, and its budget.
    pub kept_bytes: (usize, usize),
}

/// Edits the dance in place (amplitudes shown in `units`); returns playback requests.
pub fn ui(
    ui: &mut egui::Ui,
    motion: &mut Motion,
    playback: Playback<'_>,
    units: UnitSystem,
) -> MotionRequests {
    let mut req = MotionRequests::default();
    ui.horizontal(|ui| {
        let label = if playback.playing { "Pause" } else { "Play" };
        if ui.button(label).on_hover_text("Space").clicked() {
            req.toggle_play = true;
        }
        if ui
            .button("Restart")
            .on_hover_text("Back to the start of the dance")
            .clicked()
        {
            req.seek_s = Some(0.0);
        }
        ui.checkbox(&mut motion.looping, "Loop");
    });
    let duration = match playback.clip_duration_s {
        Some(d) if !motion.source.is_steps() => d.max(0.01),
        _ => motion.dance.duration_s().max(0.01) as f64,
    };
    let (mut t, _) = motion_position(playback.time_s, motion, playback.clip_duration_s);
    let resp = ui.add(slider(&mut t, 0.0..=duration).suffix(" s").text("time"));
    // Seeks run in the background of the frame loop, so following the drag is cheap.
    if resp.changed() {
        req.seek_s = Some(t);
    }
    kept_bar(ui, duration, &playback);
    req.cache_budget_bytes = cache_budget_ui(ui, playback.kept_bytes);
    ui.add(
        slider(&mut motion.speed, 0.1..=2.0)
            .suffix("×")
            .text("speed"),
    );
    ui.separator();
    if motion.source.is_steps() {
        steps_ui(ui, &mut motion.dance, units);
    } else {
        ui.weak("A clip plays: choose Hula steps above to edit the steps.");
    }
    req
}

/// A thin bar under the timeline, shaded where the frames of the first pass are kept (the
/// timeline seeks into the first pass).
fn kept_bar(ui: &mut egui::Ui, duration: f64, playback: &Playback<'_>) {
    let width = ui.spacing().slider_width;
    let (rect, resp) = ui.allocate_exact_size(egui::vec2(width, 4.0), egui::Sense::hover());
    let painter = ui.painter();
    let visuals = ui.visuals();
    painter.rect_filled(rect, 1.0, visuals.extreme_bg_color);
    let x = |t: f64| rect.left() + (t / duration).clamp(0.0, 1.0) as f32 * rect.width();
    for &(a, b) in playback.kept {
        if a > duration {
            break;
        }
        let span = egui::Rect::from_x_y_ranges(x(a)..=x(b).max(x(a) + 1.0), rect.y_range());
        painter.rect_filled(span, 1.0, visuals.selection.bg_fill);
    }
    let (bytes, budget) = playback.kept_bytes;
    resp.on_hover_text(format!(
        "Kept frames (shaded): scrubbing there shows them at once. Elsewhere the cloth is \
         re-simulated from the nearest checkpoint before. Cache: {:.0} of {:.0} MB.",
        bytes as f64 / 1e6,
        budget as f64 / 1e6
    ));
}

/// The frame cache's budget in MB (a window setting, not saved in the project); a new budget.
fn cache_budget_ui(ui: &mut egui::Ui, (bytes, budget): (usize, usize)) -> Option<usize> {
    let mut mb = (budget as f64 / 1e6).round();
    let before = mb;
    let changed = ui
        .horizontal(|ui| {
            let l = ui.label("Kept frames");
            let r = ui
                .add(
                    egui::DragValue::new(&mut mb)
                        .range(0.0..=64_000.0)
                        .speed(10.0)
                        .suffix(" MB"),
                )
                .labelled_by(l.id)
                .on_hover_text(
                    "Most memory the kept frames and checkpoints may take (default 1000 MB); \
                     over it the frames farthest from the play head go first",
                );
            ui.weak(format!("{:.0} MB used", bytes as f64 / 1e6));
            r.changed()
        })
        .inner;
    (changed && mb != before).then_some((mb * 1e6) as usize)
}

fn steps_ui(ui: &mut egui::Ui, dance: &mut DanceSpec, units: UnitSystem) {
    let mut remove = None;
    let mut swap = None;
    let n = dance.steps.len();
    for (i, s) in dance.steps.iter_mut().enumerate() {
        ui.push_id(i, |ui| step_ui(ui, i, n, s, units, &mut remove, &mut swap));
    }
    if let Some(i) = remove {
        dance.steps.remove(i);
    }
    if let Some(i) = swap {
        dance.steps.swap(i, i + 1);
    }
    ui.horizontal(|ui| {
        if ui.button("+ Step").clicked() {
            let kind = dance
                .steps
                .last()
                .map(|s| s.kind)
                .unwrap_or(StepKind::Kaholo);
            let tempo = dance.steps.last().map(|s| s.tempo_bpm).unwrap_or(90.0);
            let arms = dance.steps.last().map(|s| s.arms).unwrap_or_default();
            dance.steps.push(StepSpec {
                tempo_bpm: tempo,
                arms,
                ..StepSpec::new(kind)
            });
        }
        ui.label("Cross-fade");
        ui.add(quantity(&mut dance.crossfade_s, 0.0..=1.0, 0.01, " s"));
    });
    ui.horizontal(|ui| {
        let l = ui.label("Facing");
        ui.add(quantity(&mut dance.heading_deg, -180.0..=180.0, 1.0, "°"))
            .labelled_by(l.id)
            .on_hover_text(
                "Turns the whole dance about the vertical (90° faces the dancer's left); \
                 the skirt is draped again",
            );
    });
    ui.label(format!("One pass: {:.1} s", dance.duration_s()));
    let half_turns = dance
        .steps
        .iter()
        .filter(|s| s.ending != StepEnding::None)
        .count();
    if half_turns % 2 == 1 {
        ui.weak("One huli in a pass: the loop is two passes, the second facing the other way");
    }
}

fn step_ui(
    ui: &mut egui::Ui,
    i: usize,
    n: usize,
    s: &mut StepSpec,
    units: UnitSystem,
    remove: &mut Option<usize>,
    swap: &mut Option<usize>,
) {
    ui.horizontal(|ui| {
        let l = ui.label(format!("Step {}", i + 1));
        egui::ComboBox::from_id_salt("kind")
            .selected_text(s.kind.display_name())
            .width(110.0)
            .show_ui(ui, |ui| {
                for k in StepKind::ALL {
                    ui.selectable_value(&mut s.kind, k, k.display_name());
                }
            })
            .response
            .labelled_by(l.id);
        if ui
            .add_enabled(i + 1 < n, egui::Button::new("Down"))
            .on_hover_text("Move this step one place later")
            .clicked()
        {
            *swap = Some(i);
        }
        if ui.add_enabled(n > 1, egui::Button::new("Remove")).clicked() {
            *remove = Some(i);
        }
    });
    ui.horizontal(|ui| {
        ui.add(quantity(&mut s.tempo_bpm, 20.0..=300.0, 1.0, " BPM"));
        let mut amplitude_m = f64::from(s.amplitude);
        let amplitude = length(&mut amplitude_m, 0.0..=0.2, units, Span::Short);
        if ui
            .add(amplitude)
            .on_hover_text("Hip sway (or ʻami circle radius)")
            .changed()
        {
            s.amplitude = amplitude_m as f32;
        }
        // Another kind keeps the counts the maker chose; a count that ends mid-cycle is said.
        ui.add(quantity(&mut s.counts, 1..=64, 1.0, " counts"));
    });
    ui.horizontal(|ui| {
        let l = ui.label("Arms");
        egui::ComboBox::from_id_salt("arms")
            .selected_text(s.arms.display_name())
            .width(130.0)
            .show_ui(ui, |ui| {
                for m in ArmMotion::ALL {
                    ui.selectable_value(&mut s.arms, m, m.display_name());
                }
            })
            .response
            .labelled_by(l.id)
            .on_hover_text("Arm and hand motion danced with this step, timed to its counts");
        let l = ui.label("Ends");
        egui::ComboBox::from_id_salt("ending")
            .selected_text(s.ending.display_name())
            .width(150.0)
            .show_ui(ui, |ui| {
                for e in StepEnding::ALL {
                    ui.selectable_value(&mut s.ending, e, e.display_name());
                }
            })
            .response
            .labelled_by(l.id)
            .on_hover_text(
                "A half turn over this step's last 2 counts; the steps after it face the new way",
            );
    });
    let cycle = s.cycle_counts();
    if s.counts % cycle != 0 {
        // The arms lengthen the cycle when theirs is longer than the step's.
        let with_arms = if cycle > s.kind.cycle_counts() {
            format!(" with {}", s.arms.display_name())
        } else {
            String::new()
        };
        ui.weak(format!(
            "{} counts end mid-cycle: a cycle of {}{with_arms} is {cycle} counts",
            s.counts,
            s.kind.display_name()
        ));
    }
}
