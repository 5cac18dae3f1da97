//! Project panel: new, open, save, save as, recent files, exports.

use crate::app::{Action, HulaApp};
use std::path::PathBuf;

/// Shows the panel and runs the commands clicked.
pub fn ui(app: &mut HulaApp, ui: &mut egui::Ui) {
    let mut action = None;
    ui.horizontal_wrapped(|ui| {
        if ui.button("New").clicked() {
            action = Some(Action::New);
        }
        if ui.button("Open…").clicked() {
            action = Some(Action::Open);
        }
        if ui.button("Save").on_hover_text("Ctrl+S").clicked() {
            action = Some(Action::Save);
        }
        if ui.button("Save as…").clicked() {
            action = Some(Action::SaveAs);
        }
        // Buttons straight in the wrapped row (a child UI per button would get only the width
        // left on the line and break its label into letters).
        let undo = ui.add_enabled(app.doc.can_undo(), egui::Button::new("Undo"));
        if undo.on_hover_text("Ctrl+Z").clicked() {
            action = Some(Action::Undo);
        }
        let redo = ui.add_enabled(app.doc.can_redo(), egui::Button::new("Redo"));
        if redo.on_hover_text("Ctrl+Shift+Z").clicked() {
            action = Some(Action::Redo);
        }
    });
    ui.horizontal(|ui| {
        ui.label("Path");
        ui.add(
            egui::TextEdit::singleline(&mut app.path_field)
                .hint_text("project.ron")
                .desired_width(150.0),
        );
        let path = PathBuf::from(app.path_field.trim());
        let has = !app.path_field.trim().is_empty();
        if ui.add_enabled(has, egui::Button::new("Open")).clicked() {
            action = Some(Action::OpenPath(path.clone()));
        }
        if ui.add_enabled(has, egui::Button::new("Save")).clicked() {
            action = Some(Action::SaveAsPath(path));
        }
    });
    if !app.recent.is_empty() {
        ui.menu_button("Recent files", |ui| {
            for p in app.recent.clone() {
                if ui.button(p.display().to_string()).clicked() {
                    action = Some(Action::OpenPath(p));
                    ui.close();
                }
            }
        });
    }
    ui.horizontal_wrapped(|ui| {
        ui.label("Export:");
        if ui
            .button("PNG")
            .on_hover_text("The viewport as an image")
            .clicked()
        {
            action = Some(Action::ExportPng);
        }
        if ui
            .button("Dance .glb")
            .on_hover_text("The dancer and the skirt, animated, with the print (glTF)")
            .clicked()
        {
            action = Some(Action::ExportGlb);
        }
        if ui.button("Cut plan SVG").clicked() {
            action = Some(Action::ExportSvg);
        }
        if ui.button("Cut list").clicked() {
            action = Some(Action::ExportCutList);
        }
    });
    if let Some(a) = action {
        app.run_action(a);
    }
}
