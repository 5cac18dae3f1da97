//! The Simulation panel's thread setting: how many threads the cloth steps on (an app setting,
//! see [`ClothThreads`]), applied to the running scene at once.

use crate::app::threads::ClothThreads;

/// The chooser; true when the user picked another setting.
pub fn ui(ui: &mut egui::Ui, setting: &mut ClothThreads) -> bool {
    let before = *setting;
    egui::Grid::new("sim-threads-grid")
        .num_columns(2)
        .show(ui, |ui| {
            let l = ui.label("Cloth threads");
            egui::ComboBox::from_id_salt("cloth-threads")
                .selected_text(setting.label())
                .show_ui(ui, |ui| {
                    for choice in ClothThreads::choices() {
                        ui.selectable_value(setting, choice, choice.label());
                    }
                })
                .response
                .labelled_by(l.id)
                .on_hover_text(
                    "Threads the cloth steps on, applied at once without a rebuild; the \
                     result is the same on any count, only its speed changes. A setting of this \
                     computer, kept between sessions (not saved in the project)",
                );
            ui.end_row();
        });
    *setting != before
}
