//! Simulation panel: integrator, step size and substeps, air and wind, capsule contact, reset.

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
        egui::ComboBox::from_id_salt("integrator")
            .selected_text(sim.solver.integrator.name())
            .show_ui(ui, |ui| {
                for i in Integrator::ALL {
                    ui.selectable_value(&mut sim.solver.integrator, i, i.name());
                }
            })
            .response
            .labelled_by(l.id);
        ui.end_row();

        ui.label("Substep Δt");
        let mut inv = (1.0 / sim.solver.dt).round();
        if ui
            .add(
                egui::DragValue::new(&mut inv)
                    .range(60.0..=20000.0)
                    .speed(10.0)
                    .prefix("1/")
                    .suffix(" s"),
            )
            .changed()
        {
            sim.solver.dt = 1.0 / inv.max(1.0);
        }
        ui.end_row();

        let l = ui.label("Frame rate");
        ui.add(
            egui::DragValue::new(&mut sim.frame_rate_hz)
                .range(15.0..=240.0)
                .suffix(" Hz"),
        )
        .labelled_by(l.id);
        ui.end_row();

        ui.label("Substeps / frame");
        ui.monospace(format!("{}", sim.substeps_per_frame()));
        ui.end_row();

        ui.label("Point spacing");
        ui.add(
            egui::DragValue::new(&mut sim.mesh.spacing_m)
                .range(0.01..=0.12)
                .speed(0.001)
                .fixed_decimals(3)
                .suffix(" m"),
        )
        .on_hover_text(
            "Distance between cloth points: smaller is finer and slower (rebuilds the mesh)",
        );
        ui.end_row();

        let l = ui.label("Air damping");
        ui.add(
            egui::DragValue::new(&mut sim.solver.air_damping)
                .range(0.0..=1.0)
                .speed(0.001)
                .suffix(" N·s/m"),
        )
        .labelled_by(l.id);
        ui.end_row();

        let l = ui.label("Wind");
        ui.add(egui::Slider::new(&mut sim.solver.wind.amplitude, 0.0..=0.05).suffix(" N/point"))
            .labelled_by(l.id);
        ui.end_row();

        let l = ui.label("Contact stiffness");
        ui.add(
            egui::Slider::new(&mut sim.solver.contact.stiffness, 100.0..=1.0e5)
                .logarithmic(true)
                .suffix(" N/m"),
        )
        .labelled_by(l.id);
        ui.end_row();

        let l = ui.label("Contact damping");
        ui.add(egui::Slider::new(&mut sim.solver.contact.damping, 0.0..=100.0).suffix(" N·s/m"))
            .labelled_by(l.id);
        ui.end_row();

        let l = ui.label("Friction μ");
        ui.add(egui::Slider::new(
            &mut sim.solver.contact.friction,
            0.0..=1.5,
        ))
        .labelled_by(l.id);
        ui.end_row();

        let l = ui.label("Cloth margin");
        ui.add(egui::Slider::new(&mut sim.solver.contact.margin, 0.0..=0.02).suffix(" m"))
            .labelled_by(l.id);
        ui.end_row();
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
