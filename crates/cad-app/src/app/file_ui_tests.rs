//! Headless tests of the file dialogs drawn inside the window and of "recover unsaved work?":
//! the real window driven through egui_kittest.

use super::HulaApp;
use super::dialogs::{BuiltInDialogs, Dialogs, FileKind, Pick};
use super::recovery::{self, RecoveryStore};
use super::ui_tests::{Scripted, harness, harness_of, tmp_dir};
use egui_kittest::kittest::Queryable;
use std::path::PathBuf;
use std::sync::{Arc, Mutex};

/// A dialog that opens "inside the window" and is answered on a later frame with `answer`.
#[derive(Clone, Default)]
struct Deferred {
    answer: Arc<Mutex<Option<PathBuf>>>,
    open: Arc<Mutex<bool>>,
}

impl Dialogs for Deferred {
    fn pick_open(&mut self, _kind: FileKind) -> Pick {
        *self.open.lock().unwrap() = true;
        Pick::InWindow
    }
    fn pick_save(&mut self, _kind: FileKind, _suggested: &str) -> Pick {
        *self.open.lock().unwrap() = true;
        Pick::InWindow
    }
    fn show(&mut self, _ctx: &egui::Context) -> Option<Pick> {
        if !*self.open.lock().unwrap() {
            return None;
        }
        let p = self.answer.lock().unwrap().take()?;
        *self.open.lock().unwrap() = false;
        Some(Pick::Chosen(p))
    }
}

/// The window with the built-in dialogs starting in `dir` (its icons, 💾 📂, come from the
/// window's fallback fonts: a missing glyph would fail the test).
fn builtin_harness(dir: &std::path::Path) -> egui_kittest::Harness<'static, HulaApp> {
    harness_of(HulaApp::new(Box::new(BuiltInDialogs::starting_in(dir))))
}

fn rename(h: &mut egui_kittest::Harness<'static, HulaApp>, name: &str) {
    let mut p = h.state().doc.project.clone();
    p.name = name.into();
    h.state_mut().commit_draft(p, false);
}

#[test]
fn save_as_shows_the_built_in_dialog_in_the_window_and_cancel_says_so() {
    let folder = tmp_dir("builtin-dialog");
    let dir = folder.path();
    let mut h = builtin_harness(dir);
    h.get_by_label("Save as…").click();
    h.run_steps(3);
    assert!(h.state().awaiting_file.is_some(), "waits for the dialog");
    // The dialog is a window of the app, with its title and buttons.
    h.get_by_label_contains("Save hula-cad project");
    h.get_by_label("Cancel").click();
    h.run_steps(3);
    let app = h.state();
    assert!(app.awaiting_file.is_none());
    assert_eq!(app.status, "no file chosen");
    assert!(
        h.query_by_label_contains("Save hula-cad project").is_none(),
        "closed"
    );
}

#[test]
fn ctrl_s_on_an_untitled_project_opens_the_built_in_dialog() {
    let folder = tmp_dir("builtin-ctrl-s");
    let dir = folder.path();
    let mut h = builtin_harness(dir);
    h.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::S);
    h.run_steps(3);
    h.get_by_label_contains("Save hula-cad project");
    h.key_press_modifiers(
        egui::Modifiers::COMMAND | egui::Modifiers::SHIFT,
        egui::Key::S,
    );
    h.run_steps(3);
    h.get_by_label_contains("Save hula-cad project");
}

#[test]
fn the_built_in_dialog_for_avatars_and_images_opens_from_the_panels() {
    let folder = tmp_dir("builtin-open");
    let dir = folder.path();
    let mut h = builtin_harness(dir);
    h.state_mut().run_action(super::Action::LoadAvatar);
    h.run_steps(3);
    h.get_by_label_contains("Open glTF avatar");
    h.state_mut().run_action(super::Action::ImportImage);
    h.run_steps(3);
    h.get_by_label_contains("Open Image");
}

#[test]
fn an_answer_on_a_later_frame_saves_and_the_waiting_new_follows() {
    let folder = tmp_dir("deferred");
    let dir = folder.path();
    let file = dir.join("later.ron");
    let _ = std::fs::remove_file(&file);
    let dialogs = Deferred::default();
    let mut h = harness_of(HulaApp::new(Box::new(dialogs.clone())));
    rename(&mut h, "Kahiko");
    h.run_steps(2);
    // New on an untitled, edited project: "Save" opens the dialog; New waits for it.
    h.get_by_label("New").click();
    h.run_steps(2);
    assert!(h.state().pending.is_some(), "asks first");
    // The question's "Save" (the panel has Save buttons of the same name).
    h.state_mut().resolve_pending(super::UnsavedChoice::Save);
    h.run_steps(2);
    assert!(h.state().awaiting_file.is_some());
    assert_eq!(h.state().doc.project.name, "Kahiko", "nothing replaced yet");
    *dialogs.answer.lock().unwrap() = Some(file.clone());
    h.run_steps(3);
    let saved = project::Project::load(&file).expect("saved once answered");
    assert_eq!(saved.name, "Kahiko");
    let app = h.state();
    assert!(app.awaiting_file.is_none());
    assert_ne!(app.doc.project.name, "Kahiko", "then New ran");
    assert!(!app.doc.is_dirty());
}

#[test]
fn a_missing_avatar_file_is_reported_in_the_window() {
    let folder = tmp_dir("missing-avatar");
    let dir = folder.path();
    let dialogs = Scripted::default();
    dialogs
        .answers
        .lock()
        .unwrap()
        .push_back(dir.join("nobody.glb"));
    let mut h = harness(dialogs);
    let before = h.state().doc.project.clone();
    h.state_mut().run_action(super::Action::LoadAvatar);
    h.run_steps(2);
    let err = h.state().error.clone().expect("an error dialog");
    assert!(err.contains("nobody.glb"), "{err}");
    assert_eq!(h.state().doc.project, before);
}

#[test]
fn the_next_start_offers_the_autosave_and_recover_brings_it_back() {
    let (_scratch, store) = recovery::scratch_store("ui-recover");
    // A session that edited and was autosaved, then died.
    let mut doc = super::Document::new();
    let mut p = doc.project.clone();
    p.name = "ʻAuana unsaved".into();
    doc.apply_edit(p, false);
    store.write(&doc).unwrap();

    let mut app = HulaApp::new(Box::new(Scripted::default()));
    app.use_recovery(Some(store.clone()));
    let mut h = harness_of(app);
    h.get_by_label("Recover unsaved work?");
    assert!(
        h.query_by_label_contains("Autosaved changes to an untitled project")
            .is_some()
    );
    h.get_by_label("Recover").click();
    h.run_steps(3);
    let app = h.state();
    assert_eq!(app.doc.project.name, "ʻAuana unsaved");
    assert!(app.doc.is_dirty(), "recovered work is not saved yet");
    assert!(app.recovery_offer.is_empty());
    assert!(store.autosave().is_some(), "kept until it is saved");
    assert!(h.query_by_label("Recover unsaved work?").is_none());
}

#[test]
fn discard_drops_the_autosave_and_keeps_the_fresh_project() {
    let folder = tmp_dir("ui-discard");
    let store = RecoveryStore::at(folder.path().join("store"));
    let mut doc = super::Document::new();
    let mut p = doc.project.clone();
    p.name = "dropped".into();
    doc.apply_edit(p, false);
    store.write(&doc).unwrap();

    let mut app = HulaApp::new(Box::new(Scripted::default()));
    app.use_recovery(Some(store.clone()));
    let mut h = harness_of(app);
    h.get_by_label("Discard").click();
    h.run_steps(3);
    assert!(store.autosave().is_none());
    assert_ne!(h.state().doc.project.name, "dropped");
    assert!(!h.state().doc.is_dirty());
}
