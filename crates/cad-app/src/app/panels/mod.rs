//! The design panels on the left of the window.
//!
//! Each panel edits a draft copy of the project; after all panels ran, a changed draft becomes
//! one undoable edit (slider drags fold into a single step).

mod avatar_fields;
mod avatar_panel;
mod costume_panel;
mod motion_panel;
pub(crate) mod motion_source_panel;
mod project_panel;
mod simulation_panel;
mod simulation_threads;

use super::HulaApp;
use pattern::UnitSystem;
use std::ops::RangeInclusive;

/// A number with its unit: a drag value whose edits stay in `range`, changing by `speed` a
/// pixel dragged, with `suffix` after it (e.g. `" m"`). A value outside the range (from a file)
/// is shown as it is, not rewritten: only the user's edits change the document.
fn quantity<'a, N: egui::emath::Numeric>(
    value: &'a mut N,
    range: RangeInclusive<N>,
    speed: f64,
    suffix: &str,
) -> egui::DragValue<'a> {
    egui::DragValue::new(value)
        .range(range)
        .clamp_existing_to_range(false)
        .speed(speed)
        .suffix(suffix)
}

/// A slider over `range` whose edits stay in it; like [`quantity`], a value outside the range
/// (from a file) is kept as it is until the user moves the slider.
fn slider<'a, N: egui::emath::Numeric>(
    value: &'a mut N,
    range: RangeInclusive<N>,
) -> egui::Slider<'a> {
    egui::Slider::new(value, range).clamping(egui::SliderClamping::Edits)
}

/// How long a length in a panel usually is, which picks the unit it is shown in.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Span {
    /// Body and cut measurements: centimetres or inches.
    Short,
    /// Fabric bought off the bolt: metres or yards.
    Bolt,
}

/// The unit a length is shown and typed in.
#[derive(Clone, Copy, Debug, PartialEq)]
struct DisplayUnit {
    /// One display unit, m.
    metres: f64,
    /// Written after the number.
    suffix: &'static str,
    /// Change per pixel dragged, display units.
    speed: f64,
    /// Decimals shown at most.
    decimals: usize,
}

impl DisplayUnit {
    fn of(units: UnitSystem, span: Span) -> Self {
        match (units, span) {
            (UnitSystem::Metric, Span::Short) => Self {
                metres: pattern::CM,
                suffix: " cm",
                speed: 0.1,
                decimals: 1,
            },
            (UnitSystem::Metric, Span::Bolt) => Self {
                metres: 1.0,
                suffix: " m",
                speed: 0.01,
                decimals: 2,
            },
            // Eighths of an inch are exact in three decimals (29.875).
            (UnitSystem::Imperial, Span::Short) => Self {
                metres: pattern::INCH,
                suffix: " in",
                speed: 0.05,
                decimals: 3,
            },
            (UnitSystem::Imperial, Span::Bolt) => Self {
                metres: pattern::YARD,
                suffix: " yd",
                speed: 0.01,
                decimals: 3,
            },
        }
    }
}

/// A length kept in metres, shown and typed in `units` (cm or in; m or yd for a `Bolt` span),
/// kept in `range_m` (m).
fn length<'a>(
    value_m: &'a mut f64,
    range_m: RangeInclusive<f64>,
    units: UnitSystem,
    span: Span,
) -> egui::DragValue<'a> {
    let unit = DisplayUnit::of(units, span);
    let per = unit.metres;
    egui::DragValue::from_get_set(move |typed| {
        if let Some(v) = typed {
            *value_m = v * per;
        }
        *value_m / per
    })
    .range(*range_m.start() / per..=*range_m.end() / per)
    .speed(unit.speed)
    .suffix(unit.suffix)
    .min_decimals(0)
    .max_decimals(unit.decimals)
}

/// One row of a two-column grid: `label` and the widget it names (for screen readers and the
/// UI tests).
fn grid_row(ui: &mut egui::Ui, label: &str, widget: impl egui::Widget) -> egui::Response {
    let l = ui.label(label);
    let response = ui.add(widget).labelled_by(l.id);
    ui.end_row();
    response
}

/// Shows every panel and commits the edits made in them.
pub fn design_panels(app: &mut HulaApp, ui: &mut egui::Ui) {
    egui::CollapsingHeader::new("Project")
        .default_open(true)
        .show(ui, |ui| project_panel::ui(app, ui));
    let mut draft = app.doc.project.clone();
    let mut avatar_req = avatar_panel::AvatarRequests::default();
    let mut costume_req = costume_panel::CostumeRequests::default();
    let mut motion_req = motion_panel::MotionRequests::default();
    let mut sim_req = simulation_panel::SimulationRequests::default();
    let mut import_motion = false;
    egui::CollapsingHeader::new("Avatar")
        .default_open(false)
        .show(ui, |ui| {
            avatar_req = avatar_panel::ui(ui, &mut draft.avatar, &mut app.overlays, app.units);
        });
    egui::CollapsingHeader::new("Costume")
        .default_open(true)
        .show(ui, |ui| {
            costume_req = costume_panel::ui(ui, &mut draft.costume.pau, app.units);
        });
    egui::CollapsingHeader::new("Motion")
        .default_open(true)
        .show(ui, |ui| {
            // While a seek runs, the timeline shows where it is going.
            let time_s = app
                .runtime
                .seeking()
                .map(|(_, target)| target)
                .unwrap_or_else(|| app.runtime.dance_time());
            let kept = app.runtime.kept_spans();
            let playback = motion_panel::Playback {
                playing: app.runtime.is_playing(),
                time_s,
                clip_duration_s: app.runtime.motion_duration_s(),
                kept: &kept,
                kept_bytes: app.runtime.cache_bytes(),
            };
            let base_dir = app.doc.base_dir();
            import_motion =
                motion_source_panel::ui(ui, &mut draft.motion.source, &draft.avatar, &base_dir);
            motion_req = motion_panel::ui(ui, &mut draft.motion, playback, app.units);
        });
    egui::CollapsingHeader::new("Simulation")
        .default_open(false)
        .show(ui, |ui| {
            sim_req = simulation_panel::ui(ui, &mut draft);
            let mut threads = app.cloth_threads;
            if simulation_threads::ui(ui, &mut threads) {
                app.set_cloth_threads(threads);
            }
        });
    // A drag in progress folds into the previous undo step.
    let continuous = ui.ctx().input(|i| i.pointer.any_down());
    app.commit_draft(draft, continuous);
    // Files asked for by the panels (after the draft, which they then edit).
    if avatar_req.load_gltf {
        app.run_action(crate::app::Action::LoadAvatar);
    }
    if import_motion {
        app.run_action(crate::app::Action::ImportMotion);
    }
    if costume_req.import_image {
        app.run_action(crate::app::Action::ImportImage);
    }
    if sim_req.reset_drape {
        app.runtime.reset_drape();
    }
    if motion_req.toggle_play {
        app.runtime.toggle_play();
    }
    if let Some(t) = motion_req.seek_s {
        app.runtime.seek(t);
    }
    if let Some(b) = motion_req.cache_budget_bytes {
        app.runtime.set_cache_budget(b);
    }
    egui::CollapsingHeader::new("Figures")
        .default_open(true)
        .show(ui, |ui| app.stats.ui(ui));
}
