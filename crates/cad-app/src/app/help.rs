//! The Help window: controls and what each panel does.

/// Shows the help window while `open` is true.
pub fn window(ctx: &egui::Context, open: &mut bool) {
    egui::Window::new("Help").open(open).default_width(460.0).show(ctx, |ui| {
        egui::ScrollArea::vertical().max_height(520.0).show(ui, |ui| {
            ui.heading("The 3D view");
            ui.label(
                "Drag with the left button to orbit around the dancer, drag with the right (or middle) \
                 button to pan, scroll or pinch to zoom. Home or R resets the view; the Front, Side and \
                 Back buttons look from those directions. Space plays or pauses the dance.",
            );
            ui.heading("Editing");
            ui.label(
                "Every change shows at once. Changes that need a new cloth mesh (length, fullness, \
                 particle spacing, avatar) are rebuilt in the background with a progress bar while the \
                 old skirt keeps playing. Ctrl+Z undoes, Ctrl+Shift+Z (or Ctrl+Y) redoes, Ctrl+S saves, \
                 Ctrl+Shift+S saves as. The title shows the file name and * when there are unsaved \
                 changes.",
            );
            ui.heading("Files and unsaved work");
            ui.label(
                "File dialogs are the desktop's when it offers one (the file-chooser portal or \
                 zenity), otherwise a dialog inside this window; set HULA_CAD_FILE_DIALOG=builtin or \
                 =system to choose. Unsaved changes are autosaved every 2 minutes; after a crash the \
                 next start offers to recover them (or a save that was interrupted).",
            );
            ui.heading("Panels");
            for (name, text) in [
                ("Project", "New, open, save, save as, recent files; exports of the viewport (PNG), the animated skirt (.glb), the cut plan (SVG) and the cut list. A path field opens or saves without a dialog."),
                ("Avatar", "Body preset and measurements (m), or a skinned glTF avatar; show the 13 collision capsules."),
                ("Costume", "The pa'u: length, fullness, waistband and elastic rows, tiers; the fabric preset or custom physical values; the print, its colours or an imported image."),
                ("Motion", "The hula step or sequence, tempo (beats per minute), amplitude, play/pause, the timeline to scrub, loop and playback speed."),
                ("Simulation", "Integrator, substep size, wind, capsule contact stiffness, damping and friction, and reset drape (start the cloth again from rest)."),
                ("Figures", "Frames per second, simulation time per frame, real-time factor, particle count, deepest penetration into the body, and cloth energy, with a plot. When a frame's simulation would overrun its budget (30 ms) the dance clock slows down so the skirt stays right; the viewport then says how fast the clock runs against the chosen speed."),
            ] {
                ui.label(egui::RichText::new(name).strong());
                ui.label(text);
            }
        });
    });
}
