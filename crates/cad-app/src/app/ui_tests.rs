//! Headless tests of the window's logic: the real panels and actions driven through egui_kittest
//! (accessibility tree and simulated input, no GPU), with scripted file dialogs.

use super::HulaApp;
use super::dialogs::{Dialogs, FileKind, Pick};
use egui_kittest::Harness;
use egui_kittest::kittest::Queryable;
use std::collections::VecDeque;
use std::path::PathBuf;
use std::sync::{Arc, Mutex};

/// Dialog answers given in order; records what was asked.
#[derive(Clone, Default)]
pub(super) struct Scripted {
    pub(super) answers: Arc<Mutex<VecDeque<PathBuf>>>,
    pub(super) asked: Arc<Mutex<Vec<FileKind>>>,
}

impl Dialogs for Scripted {
    fn pick_open(&mut self, kind: FileKind) -> Pick {
        self.asked.lock().unwrap().push(kind);
        self.answers
            .lock()
            .unwrap()
            .pop_front()
            .map_or(Pick::Cancelled, Pick::Chosen)
    }
    fn pick_save(&mut self, kind: FileKind, _suggested: &str) -> Pick {
        self.asked.lock().unwrap().push(kind);
        self.answers
            .lock()
            .unwrap()
            .pop_front()
            .map_or(Pick::Cancelled, Pick::Chosen)
    }
}

pub(super) fn harness(dialogs: Scripted) -> Harness<'static, HulaApp> {
    harness_of(HulaApp::new(Box::new(dialogs)))
}

/// The window on `app` (paused, its first scene built), a few frames in.
pub(super) fn harness_of(mut app: HulaApp) -> Harness<'static, HulaApp> {
    app.runtime.set_playing(false);
    app.runtime.wait_for_build();
    let mut h = Harness::builder()
        .with_size(egui::vec2(1400.0, 2400.0))
        .build_ui_state(|ui, app: &mut HulaApp| app.frame_ui(ui), app);
    h.run_steps(3);
    h
}

/// Clicks the Costume panel's fabric chooser open.
fn open_fabric_menu(h: &mut Harness<'static, HulaApp>) {
    h.get_by_role_and_label(egui::accesskit::Role::ComboBox, "Fabric")
        .click();
}

pub(super) fn tmp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("hula-cad-ui-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn fabric_choice_in_the_costume_panel_reaches_the_simulation_and_undo_restores_it() {
    let mut h = harness(Scripted::default());
    let before = h.state().runtime.fabric_in_use().expect("a scene");
    let mass_before = h.state().runtime.scene().unwrap().cloth().total_mass();
    assert_eq!(before.preset, pattern::FabricPreset::PolyCottonBroadcloth);

    open_fabric_menu(&mut h);
    h.run_steps(2);
    h.get_by_label("Chiffon").click();
    h.run_steps(3);

    let app = h.state();
    assert_eq!(
        app.doc.project.costume.pau.fabric.preset,
        pattern::FabricPreset::Chiffon
    );
    let now = app.runtime.fabric_in_use().unwrap();
    assert_eq!(
        now.preset,
        pattern::FabricPreset::Chiffon,
        "the simulation runs the new fabric"
    );
    assert!(
        now.areal_density_kg_m2 < before.areal_density_kg_m2,
        "chiffon is lighter"
    );
    let mass_now = app.runtime.scene().unwrap().cloth().total_mass();
    assert!(
        mass_now < 0.9 * mass_before,
        "the cloth's masses follow: {mass_now} vs {mass_before} kg"
    );
    assert!(app.doc.is_dirty() && app.title().contains('*'));

    h.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::Z);
    h.run_steps(2);
    let app = h.state();
    assert_eq!(
        app.doc.project.costume.pau.fabric.preset,
        pattern::FabricPreset::PolyCottonBroadcloth
    );
    assert_eq!(
        app.runtime.fabric_in_use(),
        Some(before),
        "undo restores the simulation's fabric"
    );
    let mass_undone = app.runtime.scene().unwrap().cloth().total_mass();
    assert!((mass_undone - mass_before).abs() < 1e-12 * mass_before.max(1.0));
    assert!(!app.doc.is_dirty());

    h.key_press_modifiers(
        egui::Modifiers::COMMAND | egui::Modifiers::SHIFT,
        egui::Key::Z,
    );
    h.run_steps(2);
    assert_eq!(
        h.state().runtime.fabric_in_use().unwrap().preset,
        pattern::FabricPreset::Chiffon
    );
}

#[test]
fn save_as_and_open_go_through_the_buttons_and_ask_before_dropping_changes() {
    let dir = tmp_dir("save-open");
    let file = dir.join("my pau.ron");
    let dialogs = Scripted::default();
    let mut h = harness(dialogs.clone());

    // Edit, then Save as… (the dialog answers `file`).
    open_fabric_menu(&mut h);
    h.run_steps(2);
    h.get_by_label("Satin").click();
    h.run_steps(2);
    dialogs.answers.lock().unwrap().push_back(file.clone());
    h.get_by_label("Save as…").click();
    h.run_steps(2);
    assert!(file.exists(), "saved through the button");
    assert_eq!(h.state().title(), "my pau.ron — hula-cad");
    let saved = project::Project::load(&file).unwrap();
    assert_eq!(saved, h.state().doc.project);

    // Another edit, then Open…: the unsaved-changes question comes first.
    open_fabric_menu(&mut h);
    h.run_steps(2);
    h.get_by_label("Chiffon").click();
    h.run_steps(2);
    assert!(h.state().doc.is_dirty());
    dialogs.answers.lock().unwrap().push_back(file.clone());
    h.get_by_label("Open…").click();
    h.run_steps(2);
    assert!(h.state().pending.is_some(), "asks before dropping the edit");
    h.get_by_label("Don't save").click();
    h.run_steps(3);
    let app = h.state();
    assert!(app.pending.is_none());
    assert_eq!(app.doc.project, saved, "the file's design is open again");
    assert!(!app.doc.is_dirty());
    assert_eq!(app.recent.first(), Some(&file));
    assert_eq!(
        *dialogs.asked.lock().unwrap(),
        vec![FileKind::Project, FileKind::Project],
        "one dialog for save as, one for open"
    );
}

#[test]
fn a_broken_file_leaves_the_open_project_untouched() {
    let dir = tmp_dir("broken");
    let bad = dir.join("bad.ron");
    std::fs::write(&bad, "(format_version: 999, name: \"x\")").unwrap();
    let dialogs = Scripted::default();
    let mut h = harness(dialogs.clone());
    let before = h.state().doc.project.clone();
    dialogs.answers.lock().unwrap().push_back(bad);
    h.get_by_label("Open…").click();
    h.run_steps(3);
    let app = h.state();
    assert_eq!(app.doc.project, before);
    let err = app.error.clone().expect("an error dialog");
    assert!(err.contains("bad.ron"), "{err}");
    // The error modal is shown and closes with OK.
    h.get_by_label("OK").click();
    h.run_steps(2);
    assert!(h.state().error.is_none());
}

#[test]
fn cut_plan_and_cut_list_export_through_the_buttons() {
    let dir = tmp_dir("exports");
    let svg = dir.join("plan.svg");
    let txt = dir.join("cut list.txt");
    let dialogs = Scripted::default();
    let mut h = harness(dialogs.clone());
    dialogs
        .answers
        .lock()
        .unwrap()
        .extend([svg.clone(), txt.clone()]);
    h.get_by_label("Cut plan SVG").click();
    h.run_steps(2);
    h.get_by_label("Cut list").click();
    h.run_steps(2);
    assert!(h.state().error.is_none(), "{:?}", h.state().error);
    let plan = std::fs::read_to_string(&svg).unwrap();
    assert!(plan.contains("<svg"), "an SVG drawing");
    let list = std::fs::read_to_string(&txt).unwrap();
    assert!(!list.trim().is_empty());
    assert_eq!(
        *dialogs.asked.lock().unwrap(),
        vec![FileKind::Svg, FileKind::CutList]
    );
}

#[test]
fn a_seek_runs_across_frames_and_pausing_stops_the_repaint_loop() {
    let mut app = HulaApp::new(Box::new(Scripted::default()));
    app.runtime.wait_for_build();
    app.runtime.set_playing(false);
    assert!(
        !app.runtime.wants_repaint(),
        "paused and idle: no repaint loop"
    );
    app.runtime.seek(0.5);
    assert!(app.runtime.wants_repaint());
    let mut frames = 0;
    while app.runtime.seeking().is_some() {
        app.tick(1.0 / 60.0);
        frames += 1;
        assert!(frames < 10_000);
    }
    assert!((app.runtime.dance_time() - 0.5).abs() < 1.0 / 60.0);
    assert!(!app.runtime.wants_repaint());
    // Playing advances the clock and keeps frames coming.
    app.runtime.set_playing(true);
    assert!(app.runtime.wants_repaint());
    let t0 = app.runtime.dance_time();
    app.tick(1.0 / 30.0);
    assert!(app.runtime.dance_time() > t0);
    assert!(
        app.stats
            .last()
            .is_some_and(|s| s.particles > 0 && s.finite)
    );
}

#[test]
fn help_opens_from_the_toolbar() {
    let mut h = harness(Scripted::default());
    assert!(!h.state().help_open);
    h.get_by_label("Help").click();
    h.run_steps(2);
    assert!(h.state().help_open);
    h.get_by_label("The 3D view");
}

#[test]
fn a_new_body_rebuilds_in_the_background_while_the_old_scene_stays() {
    let mut app = HulaApp::new(Box::new(Scripted::default()));
    app.runtime.wait_for_build();
    app.runtime.set_playing(false);
    let mut draft = app.doc.project.clone();
    let slim = body_capsules::Preset::Slim;
    draft.avatar = project::AvatarChoice::Parametric {
        preset: slim,
        measurements: slim.measurements(),
    };
    app.commit_draft(draft.clone(), false);
    // The edit is in the document at once; the scene is rebuilt on a thread, with progress.
    assert_eq!(app.doc.project.avatar, draft.avatar);
    assert!(app.runtime.build_progress().is_some());
    assert!(
        app.runtime.has_scene(),
        "the old scene keeps drawing meanwhile"
    );
    app.runtime.wait_for_build();
    assert!(app.runtime.build_progress().is_none());
    assert_eq!(app.runtime.scene().unwrap().project().avatar, draft.avatar);
    // Undo goes back to the first body (another rebuild).
    assert!(app.doc.can_undo());
    app.run_action(super::Action::Undo);
    app.runtime.wait_for_build();
    assert_eq!(
        app.runtime.scene().unwrap().project().avatar,
        project::Project::default().avatar
    );
}
