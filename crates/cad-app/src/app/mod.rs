//! The CAD window: an eframe app with the design panels around the three-d viewport.
//!
//! Immediate mode throughout: every frame the panels read the document and edit a draft of it;
//! a changed draft becomes an undoable edit and is handed to the runtime (cheap live settings or
//! a background rebuild). File and export commands are [`Action`]s so the same code runs for a
//! button, a shortcut and a test.

mod actions;
mod clock;
mod dialogs;
mod document;
mod draw_cache;
pub(crate) mod exports;
mod figure;
#[cfg(test)]
mod file_ui_tests;
mod fonts;
mod help;
mod history;
#[cfg(test)]
mod motion_import_tests;
mod panels;
mod recovery;
pub(crate) mod runtime;
mod scene_host;
mod sim_worker;
mod stats;
mod threads;
#[cfg(test)]
mod ui_tests;

use crate::viewport::{OrbitCamera, Overlays, ViewPreset, widget};
pub use actions::{Action, UnsavedChoice};
pub use dialogs::{BuiltInDialogs, DialogSetting, Dialogs, FileKind, Pick, SystemDialogs};
pub use document::Document;
pub use recovery::RecoveryStore;
use runtime::Runtime;
use stats::Stats;
use std::path::PathBuf;
use std::sync::{Arc, Mutex};
use std::time::Instant;
pub use threads::ClothThreads;

/// Most recent files kept.
const RECENT_LIMIT: usize = 8;

/// Longest the window waits for the simulation thread's wake while frames are due.
const WAKE_FALLBACK: std::time::Duration = std::time::Duration::from_millis(250);

/// Least share of the window's width the 3D view keeps beside the design panel.
pub const MIN_VIEWPORT_SHARE: f32 = 0.5;

/// A question waiting for the user before an action that would lose unsaved changes.
#[derive(Clone, Debug, PartialEq)]
pub struct Pending {
    /// The action to run once the user has chosen.
    pub action: Action,
}

/// The running application.
pub struct HulaApp {
    /// The design being edited.
    pub doc: Document,
    /// File dialogs (the desktop's or the built-in one in the window, scripted in tests).
    pub dialogs: Box<dyn Dialogs>,
    /// A file action waiting for the dialog drawn inside the window.
    pub awaiting_file: Option<actions::AwaitingFile>,
    /// Writes unsaved changes to the recovery file now and then (no store: no autosave).
    pub autosaver: recovery::Autosaver,
    /// Unsaved work found at start (or beside a project just opened), offered one by one.
    pub recovery_offer: Vec<recovery::Candidate>,
    /// Recently opened or saved projects, newest first.
    pub recent: Vec<PathBuf>,
    /// The simulation and dance clock.
    pub runtime: Runtime,
    /// The view.
    pub camera: OrbitCamera,
    /// The view that Reset returns to: framing the dancer once the first scene is there.
    pub home_camera: Option<OrbitCamera>,
    /// Optional layers of the view.
    pub overlays: Overlays,
    /// Units lengths are shown in (panels, cut plan, cut list); a setting of the app kept
    /// between sessions, not part of the project, which stays in metres.
    pub units: pattern::UnitSystem,
    /// Threads the cloth steps on; a setting of the app kept between sessions (see
    /// [`ClothThreads`] for why not in the project). Change it with
    /// [`HulaApp::set_cloth_threads`].
    pub cloth_threads: ClothThreads,
    /// Live figures.
    pub stats: Stats,
    /// Help window shown.
    pub help_open: bool,
    /// An action waiting on the unsaved-changes question.
    pub pending: Option<Pending>,
    /// Last error for the error dialog (e.g. a project that failed to load).
    pub error: Option<String>,
    /// Status line (last thing done).
    pub status: String,
    /// Why the last design edit was refused and taken back (shown until an edit goes through).
    pub refused: Option<String>,
    /// Path typed in the Project panel (opening and saving without a dialog).
    pub path_field: String,
    /// The window may close (set once unsaved changes were dealt with).
    allow_close: bool,
    /// A continuous edit (slider drag) is in progress: fold it into one undo step.
    edit_in_progress: bool,
    last_frame: Option<Instant>,
    /// eframe's time of the frame before up to its buffer swap, s (none in tests).
    frame_cpu_s: Option<f64>,
    /// The simulation thread has the window's repaint request ([`Runtime::set_waker`]).
    waker_set: bool,
    last_title: String,
    viewport_rect: egui::Rect,
    screenshot_result: Arc<Mutex<Option<String>>>,
}

impl HulaApp {
    /// The app on the built-in default project with the given dialogs.
    pub fn new(dialogs: Box<dyn Dialogs>) -> Self {
        let doc = Document::new();
        let runtime = Runtime::new(&doc.project, doc.base_dir());
        Self {
            doc,
            dialogs,
            awaiting_file: None,
            autosaver: recovery::Autosaver::default(),
            recovery_offer: Vec::new(),
            recent: Vec::new(),
            runtime,
            camera: OrbitCamera::default(),
            home_camera: None,
            overlays: Overlays::default(),
            units: pattern::UnitSystem::default(),
            cloth_threads: ClothThreads::default(),
            stats: Stats::default(),
            help_open: false,
            pending: None,
            error: None,
            status: String::new(),
            refused: None,
            path_field: String::new(),
            allow_close: false,
            edit_in_progress: false,
            last_frame: None,
            frame_cpu_s: None,
            waker_set: false,
            last_title: String::new(),
            viewport_rect: egui::Rect::NOTHING,
            screenshot_result: Arc::new(Mutex::new(None)),
        }
    }

    /// Window title: file name and unsaved mark.
    pub fn title(&self) -> String {
        self.doc.title()
    }

    fn remember(&mut self, path: &std::path::Path) {
        self.recent.retain(|p| p != path);
        self.recent.insert(0, path.to_path_buf());
        self.recent.truncate(RECENT_LIMIT);
    }

    /// Replaces the document (after new/open) and restarts the pipeline on it.
    fn replace_document(&mut self, doc: Document) {
        self.doc = doc;
        self.runtime = Runtime::new(&self.doc.project, self.doc.base_dir());
        self.runtime.set_cloth_threads(self.cloth_threads.count());
        self.waker_set = false;
        self.stats.clear();
        self.refused = None;
        self.edit_in_progress = false;
    }

    /// Steps the cloth on the threads `setting` gives from now on, at once (the running scene
    /// takes a new pool; no rebuild, the same results).
    pub fn set_cloth_threads(&mut self, setting: ClothThreads) {
        self.cloth_threads = setting;
        self.runtime.set_cloth_threads(setting.count());
    }

    /// Takes the settings kept between sessions (recent files, units, cloth threads) from the
    /// app's storage; what is missing keeps its default.
    pub fn restore_settings(&mut self, storage: &dyn eframe::Storage) {
        let recent: Vec<PathBuf> = eframe::get_value(storage, RECENT_KEY).unwrap_or_default();
        self.recent = recent
            .into_iter()
            .filter(|p| p.exists())
            .take(RECENT_LIMIT)
            .collect();
        self.units = eframe::get_value(storage, UNITS_KEY).unwrap_or_default();
        self.set_cloth_threads(eframe::get_value(storage, THREADS_KEY).unwrap_or_default());
    }

    /// Hands an edited draft to the document (undoable) and the runtime.
    pub fn commit_draft(&mut self, draft: project::Project, continuous: bool) {
        let merge = continuous && self.edit_in_progress;
        let before = self.doc.project.clone();
        if self.doc.apply_edit(draft, merge) {
            let base = self.doc.base_dir();
            match self
                .runtime
                .project_changed(&before, &self.doc.project, base)
            {
                Ok(()) => self.refused = None,
                Err(why) => {
                    // The widgets show the accepted design again, the scene keeps it, and
                    // the reason stays in the status line until an edit goes through.
                    let refused = self.doc.project.clone();
                    self.doc.withdraw_edit(before);
                    let base = self.doc.base_dir();
                    let resync = self
                        .runtime
                        .project_changed(&refused, &self.doc.project, base);
                    debug_assert!(resync.is_ok(), "the accepted design applies again");
                    self.refused = Some(why);
                }
            }
            self.edit_in_progress = continuous;
        } else if !continuous {
            self.edit_in_progress = false;
        }
    }

    /// The simulation refused an edit after the fact (it reached the scene while the window
    /// went on): while the document still shows that design, it is taken back as
    /// [`HulaApp::commit_draft`] does for an edit refused at once.
    fn edit_refused(&mut self, r: sim_worker::Refusal) {
        if self.doc.project == r.after {
            self.doc.withdraw_edit(r.before.clone());
            let base = self.doc.base_dir();
            let _ = self
                .runtime
                .project_changed(&r.after, &self.doc.project, base);
            self.edit_in_progress = false;
            self.refused = Some(r.why);
        } else {
            self.status = r.why;
        }
    }

    /// Runs an action (from a button, a shortcut or a test). Actions that would drop unsaved
    /// changes ask first.
    pub fn run_action(&mut self, action: Action) {
        if action.discards_document() && self.doc.is_dirty() && self.pending.is_none() {
            self.pending = Some(Pending { action });
            return;
        }
        self.perform(action);
    }

    /// The user answered the unsaved-changes question.
    pub fn resolve_pending(&mut self, choice: actions::UnsavedChoice) {
        let Some(p) = self.pending.take() else { return };
        match choice {
            actions::UnsavedChoice::Cancel => {}
            actions::UnsavedChoice::Discard => self.perform(p.action),
            actions::UnsavedChoice::Save => {
                self.perform(Action::Save);
                if !self.doc.is_dirty() {
                    self.perform(p.action);
                } else if let Some(waiting) = &mut self.awaiting_file {
                    // Saving goes on in the window's dialog: the action follows once it is saved.
                    waiting.after = Some(p.action);
                }
            }
        }
    }

    fn perform(&mut self, action: Action) {
        actions::perform(self, action);
    }

    /// Per-frame work shared by the window and tests: advance the runtime, read its figures.
    pub fn tick(&mut self, wall_dt: f64) {
        self.stats.ui_frame(wall_dt);
        for sample in self.runtime.tick(wall_dt) {
            self.stats.push(sample);
        }
        for r in self.runtime.take_refusals() {
            self.edit_refused(r);
        }
        match self.runtime.poll_export() {
            Some(Ok(msg)) => self.status = msg,
            Some(Err(e)) => self.error = Some(format!("Could not export the skirt: {e}")),
            None => {}
        }
        if let Some(p) = self.runtime.problem.take() {
            self.status = p;
        }
    }

    fn shortcuts(&mut self, ctx: &egui::Context) {
        use egui::{Key, KeyboardShortcut, Modifiers};
        let redo_a = KeyboardShortcut::new(Modifiers::COMMAND | Modifiers::SHIFT, Key::Z);
        let redo_b = KeyboardShortcut::new(Modifiers::COMMAND, Key::Y);
        let undo = KeyboardShortcut::new(Modifiers::COMMAND, Key::Z);
        let save_as = KeyboardShortcut::new(Modifiers::COMMAND | Modifiers::SHIFT, Key::S);
        let save = KeyboardShortcut::new(Modifiers::COMMAND, Key::S);
        let open = KeyboardShortcut::new(Modifiers::COMMAND, Key::O);
        let new = KeyboardShortcut::new(Modifiers::COMMAND, Key::N);
        // Longest modifier set first, so Ctrl+Shift+Z is not taken for Ctrl+Z.
        let (r1, r2, u, sa, s, o, n) = ctx.input_mut(|i| {
            (
                i.consume_shortcut(&redo_a),
                i.consume_shortcut(&redo_b),
                i.consume_shortcut(&undo),
                i.consume_shortcut(&save_as),
                i.consume_shortcut(&save),
                i.consume_shortcut(&open),
                i.consume_shortcut(&new),
            )
        });
        if r1 || r2 {
            self.run_action(Action::Redo);
        }
        if u {
            self.run_action(Action::Undo);
        }
        if sa {
            self.run_action(Action::SaveAs);
        }
        if s {
            self.run_action(Action::Save);
        }
        if o {
            self.run_action(Action::Open);
        }
        if n {
            self.run_action(Action::New);
        }
        // Plain keys only when no text field has the keyboard.
        if !ctx.egui_wants_keyboard_input() {
            let (home, r, space, f1) = ctx.input(|i| {
                (
                    i.key_pressed(Key::Home),
                    i.key_pressed(Key::R) && i.modifiers.is_none(),
                    i.key_pressed(Key::Space),
                    i.key_pressed(Key::F1),
                )
            });
            if home || r {
                self.reset_view();
            }
            if space {
                self.runtime.toggle_play();
            }
            if f1 {
                self.help_open = !self.help_open;
            }
        }
    }

    fn unsaved_modal(&mut self, ctx: &egui::Context) {
        if self.pending.is_none() {
            return;
        }
        let name = self.doc.file_name();
        let mut choice = None;
        egui::Modal::new(egui::Id::unique("unsaved-changes")).show(ctx, |ui| {
            ui.heading("Unsaved changes");
            ui.label(format!("Save the changes to {name} first?"));
            ui.horizontal(|ui| {
                if ui.button("Save").clicked() {
                    choice = Some(actions::UnsavedChoice::Save);
                }
                if ui.button("Don't save").clicked() {
                    choice = Some(actions::UnsavedChoice::Discard);
                }
                if ui.button("Cancel").clicked() {
                    choice = Some(actions::UnsavedChoice::Cancel);
                }
            });
        });
        if let Some(c) = choice {
            self.resolve_pending(c);
        }
    }

    /// Uses the autosave store and offers the unsaved work found in it and beside `recent`.
    pub fn use_recovery(&mut self, store: Option<RecoveryStore>) {
        self.recovery_offer = recovery::candidates(store.as_ref(), &self.recent);
        self.autosaver = recovery::Autosaver::new(store);
    }

    /// The user answered "recover unsaved work?" for the first piece offered.
    pub fn resolve_recovery(&mut self, recover: bool) {
        if self.recovery_offer.is_empty() {
            return;
        }
        let c = self.recovery_offer.remove(0);
        if !recover {
            c.discard();
            self.status = "discarded the unsaved work".into();
            return;
        }
        match c.recover() {
            Ok(doc) => {
                self.replace_document(doc);
                // Kept in the autosave at once, so the work is never only in memory.
                if let Err(e) = self.autosaver.write_now(&self.doc) {
                    self.error = Some(format!("Could not write the recovery file: {e}"));
                }
                if c.source == recovery::Source::LeftOverTemp {
                    c.discard();
                }
                self.status = format!("recovered {} (not saved yet)", c.file.display());
            }
            Err(e) => self.error = Some(format!("Could not recover {}:\n{e}", c.file.display())),
        }
    }

    fn recovery_modal(&mut self, ctx: &egui::Context) {
        let Some(c) = self.recovery_offer.first() else {
            return;
        };
        let text = c.describe();
        let mut choice = None;
        egui::Modal::new(egui::Id::unique("recover-unsaved-work")).show(ctx, |ui| {
            ui.heading("Recover unsaved work?");
            ui.label(text);
            ui.horizontal(|ui| {
                if ui.button("Recover").clicked() {
                    choice = Some(true);
                }
                if ui.button("Discard").clicked() {
                    choice = Some(false);
                }
            });
        });
        if let Some(recover) = choice {
            self.resolve_recovery(recover);
        }
    }

    fn error_modal(&mut self, ctx: &egui::Context) {
        let Some(msg) = self.error.clone() else {
            return;
        };
        let mut close = false;
        egui::Modal::new(egui::Id::unique("error-dialog")).show(ctx, |ui| {
            ui.heading("Problem");
            ui.label(msg);
            if ui.button("OK").clicked() {
                close = true;
            }
        });
        if close {
            self.error = None;
        }
    }

    fn viewport_ui(&mut self, ui: &mut egui::Ui) {
        ui.horizontal(|ui| {
            if ui.button("Reset view").on_hover_text("Home or R").clicked() {
                self.reset_view();
            }
            for (label, p) in [
                ("Front", ViewPreset::Front),
                ("Side", ViewPreset::Side),
                ("Back", ViewPreset::Back),
            ] {
                if ui.button(label).clicked() {
                    self.camera.set_preset(p);
                }
            }
            ui.separator();
            ui.checkbox(&mut self.overlays.avatar, "Avatar");
            ui.checkbox(&mut self.overlays.capsules, "Capsules");
            ui.checkbox(&mut self.overlays.normals, "Normals");
            ui.checkbox(&mut self.overlays.grid, "Floor");
            ui.separator();
            units_ui(ui, &mut self.units);
            if ui.button("Help").clicked() {
                self.help_open = !self.help_open;
            }
        });
        let size = ui.available_size();
        let (rect, response) = ui.allocate_exact_size(size, egui::Sense::click_and_drag());
        self.viewport_rect = rect;
        widget::handle_input(ui, &response, &mut self.camera);
        let frame = self.runtime.frame_view(self.overlays);
        if self.home_camera.is_none() {
            if let Some((lo, hi)) = frame.bounds() {
                let home = OrbitCamera::framing(lo, hi, rect.width() / rect.height().max(1.0));
                self.home_camera = Some(home);
                self.camera = home;
            }
        }
        widget::paint(ui, rect, frame, self.camera);
        // Overlay text: clock and build progress.
        let painter = ui.painter_at(rect);
        let lines = self.overlay_lines();
        painter.text(
            rect.left_top() + egui::vec2(8.0, 6.0),
            egui::Align2::LEFT_TOP,
            lines.join("\n"),
            egui::FontId::monospace(13.0),
            egui::Color32::from_gray(220),
        );
        self.non_finite_banner(ui, rect);
        if let Some(p) = self.runtime.build_progress() {
            let w = 260.0;
            let r = egui::Rect::from_min_size(
                rect.center_bottom() + egui::vec2(-w / 2.0, -40.0),
                egui::vec2(w, 20.0),
            );
            ui.put(
                r,
                egui::ProgressBar::new(p.fraction)
                    .text(p.stage.clone())
                    .animate(true),
            );
        }
    }

    /// The text over the view: the dance clock (as the timeline shows it), a running seek, the
    /// first build, a slowed clock.
    pub fn overlay_lines(&self) -> Vec<String> {
        // The clock shows what the timeline shows: the time into the pass of the dance.
        // (a kept frame drawn while the scene re-simulates up to it: that frame's time)
        let (t, pass) = panels::motion_source_panel::motion_position(
            self.runtime
                .kept_frame_shown()
                .unwrap_or_else(|| self.runtime.dance_time()),
            &self.doc.project.motion,
            self.runtime.motion_duration_s(),
        );
        let mut clock_line = format!("t = {}", figure::figure(t, 2, "s"));
        if pass > 1 {
            clock_line.push_str(&format!("  (pass {pass})"));
        }
        let mut lines = vec![clock_line];
        if let Some((now, target)) = self.runtime.seeking() {
            match self.runtime.resimulating() {
                Some((from, shown)) => lines.push(format!(
                    "re-simulating from the checkpoint at {} up to {} ({} done){}",
                    figure::figure(from, 2, "s"),
                    figure::figure(target, 2, "s"),
                    figure::figure(now, 2, "s"),
                    if shown {
                        "; the kept frame is shown"
                    } else {
                        ""
                    }
                )),
                None => lines.push(format!(
                    "seeking: simulating up to {} ({} done)",
                    figure::figure(target, 2, "s"),
                    figure::figure(now, 2, "s")
                )),
            }
        }
        if !self.runtime.has_scene() {
            lines.push("building the scene…".into());
        }
        if self.runtime.is_slowed() {
            // the dance clock against the speed the user chose (1 = as chosen)
            let speed = self.doc.project.motion.speed.max(1e-6);
            lines.push(format!(
                "frame budget exceeded: dance clock at {} of the chosen speed",
                figure::figure(
                    (self.stats.dance_clock_rate() / speed).min(1.0) * 100.0,
                    0,
                    "%"
                )
            ));
        }
        lines
    }

    /// Gives the project's integrator its recommended stable substep
    /// ([`project::Simulation::use_integrator`], an undoable edit), starts the cloth again from
    /// the drape and plays: the way out of a cloth that became NaN or ∞.
    pub fn reset_drape_with_stable_step(&mut self) {
        let mut draft = self.doc.project.clone();
        draft
            .simulation
            .use_integrator(draft.simulation.solver.integrator);
        self.commit_draft(draft, false);
        self.runtime.reset_drape();
        self.stats.clear();
        self.runtime.set_playing(true);
    }

    /// The banner over the view once the cloth became NaN or ∞: what happened, why, and the
    /// one-click way out.
    fn non_finite_banner(&mut self, ui: &mut egui::Ui, rect: egui::Rect) {
        let Some(at) = self.runtime.non_finite_at() else {
            return;
        };
        let sim = &self.doc.project.simulation;
        let integrator = sim.solver.integrator;
        let stable = project::Simulation::recommended_dt(integrator);
        let cause = if sim.solver.dt > stable * (1.0 + 1e-9) {
            format!(
                "{} is unstable at a substep of 1/{:.0} s; its stable substep is 1/{:.0} s.",
                integrator.name(),
                1.0 / sim.solver.dt,
                1.0 / stable
            )
        } else {
            format!(
                "{} already runs its stable substep (1/{:.0} s): lower the contact stiffness, \
                 the wind or the time step further.",
                integrator.name(),
                1.0 / stable
            )
        };
        let width = (rect.width() - 40.0).clamp(120.0, 520.0);
        let area = egui::Rect::from_min_size(
            rect.center_top() + egui::vec2(-width / 2.0, 40.0),
            egui::vec2(width, 120.0),
        );
        let mut clicked = false;
        ui.scope_builder(egui::UiBuilder::new().max_rect(area), |ui| {
            egui::Frame::popup(ui.style())
                .fill(egui::Color32::from_rgb(90, 20, 20))
                .show(ui, |ui| {
                    ui.set_max_width(width - 20.0);
                    ui.colored_label(
                        egui::Color32::WHITE,
                        egui::RichText::new(format!(
                            "The cloth became NaN/∞ at t = {}: the simulation is stopped.",
                            figure::figure(at, 2, "s")
                        ))
                        .strong(),
                    );
                    ui.colored_label(egui::Color32::from_gray(230), cause);
                    clicked = ui.button("Reset drape with a stable step").clicked();
                });
        });
        if clicked {
            self.reset_drape_with_stable_step();
        }
    }

    /// Back to the view framing the dancer.
    pub fn reset_view(&mut self) {
        self.camera = self.home_camera.unwrap_or_default();
    }

    /// Requests a PNG of the viewport, written to `path` when the pixels arrive.
    pub fn request_viewport_png(&mut self, ctx: &egui::Context, path: PathBuf) {
        let rect = self.viewport_rect;
        let ppp = ctx.pixels_per_point();
        let result = self.screenshot_result.clone();
        ctx.request_screenshot(move |image| {
            let region = image.region(&rect, Some(ppp));
            let msg = match crate::viewport::write_png(
                &path,
                region.size[0] as u32,
                region.size[1] as u32,
                region.as_raw().to_vec(),
            ) {
                Ok(()) => format!("viewport saved to {}", path.display()),
                Err(e) => e.to_string(),
            };
            if let Ok(mut r) = result.lock() {
                *r = Some(msg);
            }
        });
    }

    /// The whole UI for one frame.
    pub fn frame_ui(&mut self, ui: &mut egui::Ui) {
        let ctx = ui.ctx().clone();
        let now = Instant::now();
        let wall_dt = self
            .last_frame
            .map(|t| (now - t).as_secs_f64())
            .unwrap_or(1.0 / 60.0);
        self.last_frame = Some(now);
        self.tick(wall_dt);

        self.shortcuts(&ctx);
        if ctx.input(|i| i.viewport().close_requested()) && !self.allow_close && self.doc.is_dirty()
        {
            ctx.send_viewport_cmd(egui::ViewportCommand::CancelClose);
            self.run_action(Action::Quit);
        }
        if let Some(msg) = self
            .screenshot_result
            .lock()
            .ok()
            .and_then(|mut r| r.take())
        {
            self.status = msg;
        }

        // The view keeps its share of the window, whatever the panel holds or the saved UI
        // state (egui's persisted panel width) says: egui clamps a stored width to this range.
        let panel_max = (ui.available_width() * (1.0 - MIN_VIEWPORT_SHARE)).max(160.0);
        egui::Panel::left("design")
            .resizable(true)
            .default_size(330.0)
            .max_size(panel_max)
            .show(ui, |ui| {
                egui::ScrollArea::vertical().show(ui, |ui| {
                    panels::design_panels(self, ui);
                });
            });
        egui::Panel::bottom("status").show(ui, |ui| {
            ui.horizontal(|ui| match &self.refused {
                Some(why) => {
                    ui.colored_label(egui::Color32::LIGHT_RED, why);
                }
                None => {
                    ui.label(&self.status);
                }
            });
        });
        egui::CentralPanel::default().show(ui, |ui| self.viewport_ui(ui));
        help::window(&ctx, &mut self.help_open);
        if let Some(pick) = self.dialogs.show(&ctx) {
            actions::answer(self, pick);
        }
        if let Err(e) = self.autosaver.tick(&self.doc, now) {
            self.autosaver.discard();
            self.error = Some(format!(
                "Autosave failed (it stays off until the next change): {e}"
            ));
        }
        if let Some(wait) = self.autosaver.due_in(now) {
            ctx.request_repaint_after(wait);
        }
        self.recovery_modal(&ctx);
        self.unsaved_modal(&ctx);
        self.error_modal(&ctx);

        if let Some(path) = actions::take_png_request(self) {
            self.request_viewport_png(&ctx, path);
        }
        if self.allow_close {
            ctx.send_viewport_cmd(egui::ViewportCommand::Close);
        }
        // Only on change: a viewport command also requests a repaint.
        let title = self.title();
        if title != self.last_title {
            ctx.send_viewport_cmd(egui::ViewportCommand::Title(title.clone()));
            self.last_title = title;
        }
        // Work only while something moves. The simulation thread wakes the window for each new
        // frame, figure or build step (set once, on the first frame); the window polls only
        // what it alone watches (a pending screenshot, an export), and while frames are due it
        // looks again within WAKE_FALLBACK in case a wake was missed.
        if !self.waker_set {
            let waking = ctx.clone();
            self.runtime.set_waker(move || waking.request_repaint());
            self.waker_set = true;
        }
        if self.runtime.polls() {
            ctx.request_repaint();
        } else if self.runtime.wants_repaint() {
            ctx.request_repaint_after(WAKE_FALLBACK);
        }
        self.stats.ui_work(stats::UiWork {
            panels_s: now.elapsed().as_secs_f64(),
            draw_s: widget::last_draw_s(),
            cpu_s: self.frame_cpu_s,
        });
    }

    /// Lets the window close on the next frame (after the unsaved-changes question).
    pub(crate) fn close_now(&mut self) {
        self.allow_close = true;
    }
}

/// Storage key of the recent-files list.
const RECENT_KEY: &str = "hula-cad.recent-files";
/// Storage key of the units setting.
const UNITS_KEY: &str = "hula-cad.units";
/// Storage key of the cloth thread setting.
const THREADS_KEY: &str = "hula-cad.cloth-threads";

/// The units chooser of the toolbar.
fn units_ui(ui: &mut egui::Ui, units: &mut pattern::UnitSystem) {
    let name = |u: pattern::UnitSystem| match u {
        pattern::UnitSystem::Metric => "cm, m",
        pattern::UnitSystem::Imperial => "in, yd",
    };
    let l = ui.label("Units");
    egui::ComboBox::from_id_salt("units")
        .selected_text(name(*units))
        .width(60.0)
        .show_ui(ui, |ui| {
            for u in [pattern::UnitSystem::Metric, pattern::UnitSystem::Imperial] {
                ui.selectable_value(units, u, name(u));
            }
        })
        .response
        .labelled_by(l.id)
        .on_hover_text("Lengths in the panels, the cut plan and the cut list");
}

impl eframe::App for HulaApp {
    fn ui(&mut self, ui: &mut egui::Ui, frame: &mut eframe::Frame) {
        self.frame_cpu_s = frame.info().cpu_usage.map(f64::from);
        self.frame_ui(ui);
    }

    /// Keeps the recent files, the units and the cloth threads between sessions (eframe's app
    /// storage).
    fn save(&mut self, storage: &mut dyn eframe::Storage) {
        eframe::set_value(storage, RECENT_KEY, &self.recent);
        eframe::set_value(storage, UNITS_KEY, &self.units);
        eframe::set_value(storage, THREADS_KEY, &self.cloth_threads);
    }
}

/// Opens the window and runs until it is closed.
pub fn run() -> Result<(), eframe::Error> {
    let options = eframe::NativeOptions {
        renderer: eframe::Renderer::Glow,
        depth_buffer: 24,
        multisampling: 4,
        viewport: egui::ViewportBuilder::default()
            .with_inner_size([1360.0, 860.0])
            .with_title("hula-cad"),
        ..Default::default()
    };
    eframe::run_native(
        "hula-cad",
        options,
        Box::new(|cc| {
            fonts::install(&cc.egui_ctx);
            let mut app = HulaApp::new(Box::new(SystemDialogs::new()));
            if let Some(storage) = cc.storage {
                app.restore_settings(storage);
            }
            app.use_recovery(RecoveryStore::in_data_dir());
            Ok(Box::new(app))
        }),
    )
}
