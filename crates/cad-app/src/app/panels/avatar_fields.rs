//! Avatar measurements editor (body-capsules' `Measurements`, kept in m, shown in the app's units).

use super::{Span, grid_row, length};
use body_capsules::{Measurements, Preset};
use pattern::UnitSystem;

/// Label of a body preset.
pub fn preset_label(p: Preset) -> &'static str {
    match p {
        Preset::Child => "Child (about 8 years)",
        Preset::Slim => "Slim adult",
        Preset::Average => "Average adult",
        Preset::FullFigured => "Full-figured adult",
    }
}

/// Preset chooser: returns the preset picked this frame, if any.
pub fn preset_ui(ui: &mut egui::Ui, current: Option<Preset>) -> Option<Preset> {
    let mut chosen = current;
    egui::ComboBox::from_id_salt("body-preset")
        .selected_text(current.map(preset_label).unwrap_or("Custom"))
        .show_ui(ui, |ui| {
            for p in Preset::ALL {
                ui.selectable_value(&mut chosen, Some(p), preset_label(p));
            }
        });
    if chosen != current { chosen } else { None }
}

/// Edits the measurements in place, shown in `units`.
pub fn measurements_ui(ui: &mut egui::Ui, m: &mut Measurements, units: UnitSystem) {
    egui::Grid::new("measure-grid")
        .num_columns(2)
        .show(ui, |ui| {
            let row = |ui: &mut egui::Ui, label: &str, v: &mut f64, lo: f64, hi: f64| {
                grid_row(ui, label, length(v, lo..=hi, units, Span::Short));
            };
            row(ui, "Height", &mut m.height, 0.9, 2.2);
            row(ui, "Waist", &mut m.waist, 0.4, 1.6);
            row(ui, "Hip", &mut m.hip, 0.5, 1.8);
            row(ui, "Bust", &mut m.bust, 0.5, 1.8);
            row(ui, "Thigh", &mut m.thigh, 0.3, 1.0);
            row(ui, "Knee", &mut m.knee, 0.2, 0.7);
            row(ui, "Calf", &mut m.calf, 0.2, 0.7);
            row(ui, "Ankle", &mut m.ankle, 0.12, 0.4);
            row(ui, "Inseam", &mut m.inseam, 0.4, 1.1);
        });
}
