//! Avatar panel: a body preset and its measurements, or a skinned glTF avatar; capsule overlay.

use super::avatar_fields::{measurements_ui, preset_ui};
use crate::viewport::Overlays;
use pattern::UnitSystem;
use project::AvatarChoice;

/// What the panel asked for besides edits.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct AvatarRequests {
    /// Ask for a glTF file.
    pub load_gltf: bool,
}

/// Edits the avatar choice in place, measurements shown in `units`.
pub fn ui(
    ui: &mut egui::Ui,
    avatar: &mut AvatarChoice,
    overlays: &mut Overlays,
    units: UnitSystem,
) -> AvatarRequests {
    let mut req = AvatarRequests::default();
    match avatar {
        AvatarChoice::Parametric {
            preset,
            measurements,
        } => {
            ui.horizontal(|ui| {
                ui.label("Body");
                if let Some(p) = preset_ui(ui, Some(*preset)) {
                    *preset = p;
                    *measurements = p.measurements();
                }
            });
            egui::CollapsingHeader::new("Measurements")
                .id_salt("measurements")
                .show(ui, |ui| {
                    measurements_ui(ui, measurements, units);
                });
        }
        AvatarChoice::Gltf { path } => {
            ui.label(format!("glTF avatar: {}", path.display()));
            if ui.button("Use the parametric body").clicked() {
                *avatar = AvatarChoice::default();
            }
        }
    }
    ui.horizontal(|ui| {
        if ui.button("Load glTF avatar…").clicked() {
            req.load_gltf = true;
        }
        ui.checkbox(&mut overlays.capsules, "Show capsules");
    });
    req
}
