//! Simulation panel: integrator, step size and substeps, air and wind, capsule contact,
//! cloth-cloth contact, reset.

use super::{grid_row, quantity, slider};
use cloth_core::Integrator;
use project::Project;

/// What the panel asked for besides edits of the draft.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct SimulationRequests {
    /// Start the cloth again from rest.
    pub reset_drape: bool,
}

/// Edits the simulation settings of `draft`.
pub fn ui(ui: &mut egui::Ui, draft: &mut Project) -> SimulationRequests {
    let mut req = SimulationRequests::default();
    let sim = &mut draft.simulation;
    egui::Grid::new("sim-grid").num_columns(2).show(ui, |ui| {
        let l = ui.label("Integrator");
        let mut chosen = sim.solver.integrator;
        egui::ComboBox::from_id_salt("integrator")
            .selected_text(chosen.name())
            .show_ui(ui, |ui| {
                for i in Integrator::ALL {
                    ui.selectable_value(&mut chosen, i, i.name());
                }
            })
            .response
            .labelled_by(l.id)
            .on_hover_text("Switching also sets the method's stable substep");
        if chosen != sim.solver.integrator {
            // A method keeps to its own stable step: XPBD's 1/60 s blows up explicit Euler.
            sim.use_integrator(chosen);
        }
        ui.end_row();

        let mut inv = (1.0 / sim.solver.dt).round();
        let substep = quantity(&mut inv, 60.0..=20000.0, 10.0, " s").prefix("1/");
        if grid_row(ui, "Substep Δt", substep).changed() {
            sim.solver.dt = 1.0 / inv.max(1.0);
        }
        grid_row(
            ui,
            "Frame rate",
            quantity(&mut sim.frame_rate_hz, 15.0..=240.0, 1.0, " Hz"),
        );

        ui.label("Substeps / frame");
        ui.monospace(format!("{}", sim.substeps_per_frame()))
            .on_hover_text("Solver substeps per frame (for XPBD: its own split of each step)");
        ui.end_row();

        let spacing = quantity(&mut sim.mesh.spacing_m, 0.01..=0.12, 0.001, " m");
        grid_row(ui, "Point spacing", spacing.fixed_decimals(3)).on_hover_text(
            "Distance between cloth points: smaller is finer and slower (rebuilds the mesh)",
        );
        let solver = &mut sim.solver;
        let air = quantity(&mut solver.air_damping, 0.0..=1.0, 0.001, " N·s/m");
        grid_row(ui, "Air damping", air);
        let wind = slider(&mut solver.wind.amplitude, 0.0..=0.05).suffix(" N/point");
        grid_row(ui, "Wind", wind);
        let contact = &mut solver.contact;
        let stiffness = slider(&mut contact.stiffness, 100.0..=1.0e5)
            .logarithmic(true)
            .suffix(" N/m");
        grid_row(ui, "Contact stiffness", stiffness);
        let damping = slider(&mut contact.damping, 0.0..=100.0).suffix(" N·s/m");
        grid_row(ui, "Contact damping", damping);
        grid_row(ui, "Friction μ", slider(&mut contact.friction, 0.0..=1.5));
        let margin = slider(&mut contact.margin, 0.0..=0.02).suffix(" m");
        grid_row(ui, "Cloth margin", margin);
        let cloth_contact = egui::Checkbox::without_text(&mut solver.self_contact.enabled);
        grid_row(ui, "Cloth-cloth contact", cloth_contact).on_hover_text(
            "Keeps the skirt's folds from passing through each other (a thickness of \
             simulation.solver.self_contact.thickness, 3 mm by default); costs simulation time",
        );
    });
    if ui
        .button("Reset drape")
        .on_hover_text("Start the cloth again from rest on the body")
        .clicked()
    {
        req.reset_drape = true;
    }
    req
}
