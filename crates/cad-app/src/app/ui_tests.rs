//! Headless tests of the window's logic: the real panels and actions driven through egui_kittest
//! (accessibility tree and simulated input, no GPU), with scripted file dialogs.

use super::HulaApp;
use super::dialogs::{Dialogs, FileKind, Pick};
use egui_kittest::Harness;
use egui_kittest::kittest::{NodeT, Queryable};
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
        .with_context_setup(super::fonts::install)
        .build_ui_state(|ui, app: &mut HulaApp| app.frame_ui(ui), app);
    h.run_steps(3);
    h
}

/// Clicks the Costume panel's fabric chooser open.
fn open_fabric_menu(h: &mut Harness<'static, HulaApp>) {
    h.get_by_role_and_label(egui::accesskit::Role::ComboBox, "Fabric")
        .click();
}

/// A fresh folder for a test's files, removed when the returned guard drops.
pub(super) fn tmp_dir(name: &str) -> tempfile::TempDir {
    tempfile::Builder::new()
        .prefix(&format!("hula-cad-ui-{name}-"))
        .tempdir()
        .unwrap()
}

#[test]
fn the_window_steps_the_cloth_on_every_core_but_the_uis() {
    let mut h = harness(Scripted::default());
    let threads = h
        .state_mut()
        .runtime
        .with_scene(|s| s.unwrap().solver().threads());
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    assert_eq!(threads, (cores - 1).max(1));
    assert_eq!(threads, super::scene_host::cloth_threads());
}

/// The app's storage between sessions, in memory.
#[derive(Default)]
struct MemoryStorage(std::collections::HashMap<String, String>);

impl eframe::Storage for MemoryStorage {
    fn get_string(&self, key: &str) -> Option<String> {
        self.0.get(key).cloned()
    }
    fn set_string(&mut self, key: &str, value: String) {
        self.0.insert(key.to_owned(), value);
    }
    fn remove_string(&mut self, key: &str) {
        self.0.remove(key);
    }
    fn flush(&mut self) {}
}

fn scene_threads(app: &mut HulaApp) -> usize {
    app.runtime.with_scene(|s| s.unwrap().solver().threads())
}

#[test]
fn the_cloth_threads_chooser_applies_at_once_and_is_kept_between_sessions() {
    use super::ClothThreads;
    let cores = super::threads::cores();
    let mut h = harness(Scripted::default());
    assert_eq!(h.state().cloth_threads, ClothThreads::Automatic);
    open_panel(&mut h, "Simulation");
    let chooser = h.get_by_role_and_label(egui::accesskit::Role::ComboBox, "Cloth threads");
    assert_eq!(
        chooser.value().as_deref(),
        Some(ClothThreads::Automatic.label().as_str())
    );
    chooser.click();
    h.run_steps(2);
    h.get_by_label(&ClothThreads::Fixed(cores).label()).click();
    h.run_steps(3);

    let app = h.state_mut();
    assert_eq!(app.cloth_threads, ClothThreads::Fixed(cores));
    assert_eq!(
        scene_threads(app),
        cores,
        "the running scene steps on the new count"
    );
    assert!(
        app.runtime.build_progress().is_none(),
        "no rebuild for a thread count"
    );
    // The project is untouched: the count is the app's.
    assert!(!app.doc.is_dirty());

    let mut storage = MemoryStorage::default();
    eframe::App::save(app, &mut storage);
    let mut next = HulaApp::new(Box::new(Scripted::default()));
    next.restore_settings(&storage);
    next.runtime.wait_for_build();
    assert_eq!(next.cloth_threads, ClothThreads::Fixed(cores));
    assert_eq!(
        scene_threads(&mut next),
        cores,
        "the next session steps on it too"
    );

    // A project opened afterwards keeps the setting.
    next.set_cloth_threads(ClothThreads::Fixed(1));
    next.run_action(super::Action::New);
    next.runtime.wait_for_build();
    assert_eq!(scene_threads(&mut next), 1);
    next.set_cloth_threads(ClothThreads::Automatic);
    assert_eq!(scene_threads(&mut next), super::scene_host::cloth_threads());
}

#[test]
fn fabric_choice_in_the_costume_panel_reaches_the_simulation_and_undo_restores_it() {
    let mut h = harness(Scripted::default());
    let before = h.state_mut().runtime.fabric_in_use().expect("a scene");
    let mass_before = h
        .state_mut()
        .runtime
        .with_scene(|s| s.unwrap().cloth().total_mass());
    assert_eq!(before.preset, pattern::FabricPreset::PolyCottonBroadcloth);

    open_fabric_menu(&mut h);
    h.run_steps(2);
    h.get_by_label("Chiffon").click();
    h.run_steps(3);

    let app = h.state_mut();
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
    let mass_now = app.runtime.with_scene(|s| s.unwrap().cloth().total_mass());
    assert!(
        mass_now < 0.9 * mass_before,
        "the cloth's masses follow: {mass_now} vs {mass_before} kg"
    );
    assert!(app.doc.is_dirty() && app.title().contains('*'));

    h.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::Z);
    h.run_steps(2);
    let app = h.state_mut();
    assert_eq!(
        app.doc.project.costume.pau.fabric.preset,
        pattern::FabricPreset::PolyCottonBroadcloth
    );
    assert_eq!(
        app.runtime.fabric_in_use(),
        Some(before),
        "undo restores the simulation's fabric"
    );
    let mass_undone = app.runtime.with_scene(|s| s.unwrap().cloth().total_mass());
    assert!((mass_undone - mass_before).abs() < 1e-12 * mass_before.max(1.0));
    assert!(!app.doc.is_dirty());

    h.key_press_modifiers(
        egui::Modifiers::COMMAND | egui::Modifiers::SHIFT,
        egui::Key::Z,
    );
    h.run_steps(2);
    assert_eq!(
        h.state_mut().runtime.fabric_in_use().unwrap().preset,
        pattern::FabricPreset::Chiffon
    );
}

#[test]
fn save_as_and_open_go_through_the_buttons_and_ask_before_dropping_changes() {
    let scratch = tmp_dir("save-open");
    let dir = scratch.path();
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
    let scratch = tmp_dir("broken");
    let dir = scratch.path();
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
    let scratch = tmp_dir("exports");
    let dir = scratch.path();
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
    let avatar = app
        .runtime
        .with_scene(|s| s.unwrap().project().avatar.clone());
    assert_eq!(avatar, draft.avatar);
    // Undo goes back to the first body (another rebuild).
    assert!(app.doc.can_undo());
    app.run_action(super::Action::Undo);
    app.runtime.wait_for_build();
    assert_eq!(
        app.runtime
            .with_scene(|s| s.unwrap().project().avatar.clone()),
        project::Project::default().avatar
    );
}

/// Opens a collapsed panel of the design column by its header.
fn open_panel(h: &mut Harness<'static, HulaApp>, name: &str) {
    h.get_by_label(name).click();
    h.run_steps(2);
}

/// Width of the harness window, points.
const WINDOW_W: f32 = 1400.0;

fn view_keeps_its_share(app: &HulaApp) {
    // less the central panel's margins
    let w = app.viewport_rect.width();
    assert!(
        w >= super::MIN_VIEWPORT_SHARE * WINDOW_W - 30.0,
        "the 3D view is {w} points of {WINDOW_W}"
    );
}

#[test]
fn switching_integrator_takes_its_stable_step_and_the_view_survives_with_a_finite_cloth() {
    let mut h = harness(Scripted::default());
    open_panel(&mut h, "Simulation");
    assert!(
        // a label: another "6" is a check box's
        h.query_by_role_and_label(egui::accesskit::Role::Label, "6")
            .is_some(),
        "Substeps / frame shows XPBD's 6 substeps"
    );
    h.get_by_role_and_label(egui::accesskit::Role::ComboBox, "Integrator")
        .click();
    h.run_steps(2);
    h.get_by_label(cloth_core::Integrator::Euler.name()).click();
    h.run_steps(2);
    let sim = &h.state().doc.project.simulation;
    assert_eq!(sim.solver.integrator, cloth_core::Integrator::Euler);
    assert_eq!(
        sim.solver.dt,
        project::Simulation::recommended_dt(cloth_core::Integrator::Euler),
        "the panel switches through Simulation::use_integrator"
    );
    assert!(h.query_by_label("32").is_some(), "32 substeps a frame");
    h.state_mut().runtime.set_playing(true);
    for _ in 0..6 {
        h.state_mut().tick(1.0 / 60.0);
    }
    h.run_steps(2);
    let app = h.state();
    let last = app.stats.last().expect("the cloth ran");
    assert!(last.finite && last.energy_j.is_finite(), "{last:?}");
    assert!(last.dance_time_s > 0.05, "{last:?}");
    assert!(app.runtime.non_finite_at().is_none());
    view_keeps_its_share(app);
}

#[test]
fn the_figures_show_the_crossing_triangle_pairs() {
    let mut h = harness(Scripted::default());
    h.state_mut().stats.push(super::stats::Sample {
        self_intersections: 2417,
        dance_time_s: 0.1,
        finite: true,
        ..Default::default()
    });
    h.run_steps(3);
    assert!(h.query_by_label("Crossing triangle pairs").is_some());
    assert!(h.query_by_label("2417").is_some(), "the current count");
}

#[test]
fn the_figures_say_when_the_fabric_is_simulated_softer_than_it_is() {
    let mut h = harness(Scripted::default());
    h.state_mut().stats.push(super::stats::Sample {
        fabric_softened_by: 400.0,
        dance_time_s: 0.1,
        finite: true,
        ..Default::default()
    });
    h.run_steps(3);
    assert!(
        h.query_by_label("400× softer than the fabric (explicit integrator's stiffness cap)")
            .is_some()
    );
    h.state_mut().stats.push(super::stats::Sample {
        fabric_softened_by: 1.0,
        dance_time_s: 0.2,
        finite: true,
        ..Default::default()
    });
    h.run_steps(3);
    assert!(
        h.query_by_label("Simulated fabric").is_none(),
        "the real fabric"
    );
}

#[test]
fn a_300_digit_figure_cannot_widen_the_panel_nor_can_dragging_its_edge() {
    let mut h = harness(Scripted::default());
    let view_before = h.state().viewport_rect;
    h.state_mut().stats.push(super::stats::Sample {
        energy_j: 1e300,
        max_penetration_m: f64::MAX,
        skin_penetration_m: 0.0123,
        skin_points_inside: 4,
        strain: [0.0064, 0.056, f64::INFINITY],
        dance_time_s: 0.1,
        ..Default::default()
    });
    h.run_steps(3);
    assert!(
        h.query_by_label("0.64 % mean, 5.60 % p99, ∞ % max")
            .is_some(),
        "the fabric's strain, bounded too"
    );
    assert!(h.query_by_label("1.0e300 J").is_some(), "bounded figure");
    assert!(
        h.query_by_label("12.3 mm (4 points)").is_some(),
        "the skin figure beside the capsules'"
    );
    let view = h.state().viewport_rect;
    assert_eq!(
        view, view_before,
        "the figure changed nothing of the layout"
    );
    view_keeps_its_share(h.state());

    // Dragging the panel's edge to the far right stops at the view's share.
    let edge = egui::pos2(view.left() - 8.0, view.center().y);
    h.hover_at(edge);
    h.run_steps(2);
    h.event(egui::Event::PointerButton {
        pos: edge,
        button: egui::PointerButton::Primary,
        pressed: true,
        modifiers: egui::Modifiers::NONE,
    });
    h.run_steps(1);
    for x in [600.0, 900.0, 1200.0, 1390.0] {
        h.hover_at(egui::pos2(x, edge.y));
        h.run_steps(1);
    }
    h.event(egui::Event::PointerButton {
        pos: egui::pos2(1390.0, edge.y),
        button: egui::PointerButton::Primary,
        pressed: false,
        modifiers: egui::Modifiers::NONE,
    });
    h.run_steps(3);
    let dragged = h.state().viewport_rect;
    assert!(
        dragged.left() > view.left() + 50.0,
        "the drag widened the panel: {dragged:?}"
    );
    view_keeps_its_share(h.state());
}

#[test]
fn a_non_finite_cloth_stops_with_a_banner_and_resets_with_a_stable_step() {
    let mut h = harness(Scripted::default());
    // What a project saved with an unstable step gives: explicit Euler at XPBD's 1/60 s.
    let mut draft = h.state().doc.project.clone();
    draft.simulation.solver.integrator = cloth_core::Integrator::Euler;
    h.state_mut().commit_draft(draft, false);
    h.state_mut().runtime.set_playing(true);
    let mut frames = 0;
    while h.state().runtime.non_finite_at().is_none() {
        h.state_mut().tick(1.0 / 60.0);
        frames += 1;
        assert!(frames < 200, "euler at 1/60 s blows up");
    }
    let app = h.state();
    assert!(!app.runtime.is_playing(), "stopped");
    assert!(!app.stats.last().unwrap().finite);
    let t = app.runtime.dance_time();
    h.state_mut().tick(1.0 / 60.0);
    assert_eq!(h.state().runtime.dance_time(), t, "the clock stays stopped");
    h.run_steps(2);
    view_keeps_its_share(h.state());
    h.get_by_label("Reset drape with a stable step").click();
    h.run_steps(2);
    let app = h.state();
    assert_eq!(
        app.doc.project.simulation.solver.dt,
        project::Simulation::recommended_dt(cloth_core::Integrator::Euler)
    );
    assert!(app.runtime.non_finite_at().is_none() && app.runtime.is_playing());
    for _ in 0..3 {
        h.state_mut().tick(1.0 / 60.0);
    }
    assert!(h.state().stats.last().unwrap().finite);
    assert!(h.query_by_label("Reset drape with a stable step").is_none());
}

#[test]
fn the_view_clock_and_the_timeline_show_the_same_time() {
    let mut h = harness(Scripted::default());
    let d = f64::from(h.state().doc.project.motion.dance.duration_s());
    assert!(h.state().doc.project.motion.looping);
    h.state_mut().runtime.seek_now(d + 0.5);
    h.run_steps(2);
    let app = h.state();
    let (t, pass) = super::clock::dance_position(app.runtime.dance_time(), &app.doc.project.motion);
    assert_eq!(pass, 2);
    let clock = app.overlay_lines()[0].clone();
    assert_eq!(clock, format!("t = {t:.2} s  (pass 2)"));
    let timeline = h.get_by_role_and_label(egui::accesskit::Role::Slider, "time");
    let shown = timeline.accesskit_node().numeric_value().expect("a value");
    assert!(
        (shown - t).abs() < 1e-9,
        "timeline {shown} s, clock {clock}"
    );
}

#[test]
fn another_step_kind_keeps_the_counts() {
    let mut h = harness(Scripted::default());
    let before = h.state().doc.project.motion.dance.steps[0];
    assert_eq!(before.counts, 8);
    h.get_by_role_and_label(egui::accesskit::Role::ComboBox, "Step 1")
        .click();
    h.run_steps(2);
    h.get_by_label(anim::StepKind::Ami.display_name()).click();
    h.run_steps(2);
    let step = &h.state().doc.project.motion.dance.steps[0];
    assert_eq!(step.kind, anim::StepKind::Ami);
    assert_eq!(step.counts, 8, "the maker's counts stay");
}

#[test]
fn the_motion_panel_chooses_each_steps_arms_and_the_facing() {
    let mut h = harness(Scripted::default());
    h.get_all_by_role_and_label(egui::accesskit::Role::ComboBox, "Arms")
        .next()
        .expect("an arms choice per step")
        .click();
    h.run_steps(2);
    h.get_by_label(anim::ArmMotion::Kai.display_name()).click();
    h.run_steps(2);
    let dance = &h.state().doc.project.motion.dance;
    assert_eq!(dance.steps[0].arms, anim::ArmMotion::Kai);
    assert_eq!(
        dance.steps[1].arms,
        anim::ArmMotion::Ready,
        "the other step keeps its arms"
    );
    let facing = h.get_by_label("Facing");
    assert_eq!(facing.accesskit_node().numeric_value(), Some(0.0));
    // A huli at the end of the first step.
    h.get_all_by_role_and_label(egui::accesskit::Role::ComboBox, "Ends")
        .next()
        .expect("an ending choice per step")
        .click();
    h.run_steps(2);
    h.get_by_label(anim::StepEnding::Huli.display_name())
        .click();
    h.run_steps(2);
    let dance = &h.state().doc.project.motion.dance;
    assert_eq!(dance.steps[0].ending, anim::StepEnding::Huli);
    assert_eq!(dance.steps[1].ending, anim::StepEnding::None);
}

#[test]
fn a_refused_edit_is_taken_back_and_its_message_goes_after_an_edit_that_works() {
    let mut h = harness(Scripted::default());
    let accepted = h.state().doc.project.clone();
    let mut narrow = accepted.clone();
    narrow.costume.pau.fabric_width_m = 0.6;
    h.state_mut().commit_draft(narrow, false);
    h.run_steps(2);
    let app = h.state();
    assert_eq!(
        app.doc.project, accepted,
        "the document keeps the accepted design"
    );
    assert!(!app.doc.can_undo() && !app.doc.is_dirty());
    let why = app.refused.clone().expect("a refusal");
    assert!(why.contains("panel needs"), "{why}");
    assert!(h.query_by_label(&why).is_some(), "shown in the status line");
    // the field shows the accepted width, in cm (the default units)
    let bolt = h.get_by_label("Bolt width");
    let shown = bolt.accesskit_node().numeric_value().unwrap();
    assert!(
        (shown - accepted.costume.pau.fabric_width_m * 100.0).abs() < 1e-6,
        "{shown}"
    );

    open_fabric_menu(&mut h);
    h.run_steps(2);
    h.get_by_label("Chiffon").click();
    h.run_steps(2);
    assert!(h.state().refused.is_none());
    assert!(h.query_by_label(&why).is_none(), "the message is gone");
}

#[test]
fn a_file_with_an_out_of_range_speed_opens_clean_and_keeps_it() {
    let scratch = tmp_dir("fast");
    let dir = scratch.path();
    let file = dir.join("fast.ron");
    let mut p = project::Project::default();
    p.motion.speed = 5.0;
    p.save(&file).unwrap();
    let dialogs = Scripted::default();
    let mut h = harness(dialogs.clone());
    dialogs.answers.lock().unwrap().push_back(file);
    h.get_by_label("Open…").click();
    h.run_steps(4);
    let app = h.state();
    assert_eq!(
        app.doc.project.motion.speed, 5.0,
        "the file's value is kept"
    );
    assert!(!app.doc.is_dirty(), "opening marks nothing unsaved");
}

/// The value a drag value shows (its accessibility node's number).
fn shown_number(h: &Harness<'static, HulaApp>, label: &str) -> f64 {
    h.get_by_label(label)
        .accesskit_node()
        .numeric_value()
        .unwrap_or_else(|| panic!("{label} shows a number"))
}

#[test]
fn the_units_setting_shows_lengths_in_inches_and_yards_and_reaches_the_cut_list() {
    let scratch = tmp_dir("units");
    let dir = scratch.path();
    let (metric_txt, imperial_txt) = (dir.join("metric.txt"), dir.join("imperial.txt"));
    let dialogs = Scripted::default();
    let mut h = harness(dialogs.clone());
    let design = h.state().doc.project.costume.pau.clone();
    assert_eq!(h.state().units, pattern::UnitSystem::Metric);
    let close = |a: f64, b: f64| (a - b).abs() < 1e-6 * b.abs().max(1.0);
    let bolt_cm = shown_number(&h, "Bolt width");
    assert!(
        close(bolt_cm, design.fabric_width_m * 100.0),
        "{bolt_cm} cm"
    );
    let fold_cm = shown_number(&h, "Waistband fold");
    assert!(close(fold_cm, design.waistband.fold_depth_m * 100.0));
    dialogs
        .answers
        .lock()
        .unwrap()
        .push_back(metric_txt.clone());
    h.get_by_label("Cut list").click();
    h.run_steps(2);

    h.get_by_role_and_label(egui::accesskit::Role::ComboBox, "Units")
        .click();
    h.run_steps(2);
    h.get_by_label("in, yd").click();
    h.run_steps(3);
    assert_eq!(h.state().units, pattern::UnitSystem::Imperial);
    let bolt_in = shown_number(&h, "Bolt width");
    assert!(
        close(bolt_in, design.fabric_width_m / 0.0254),
        "{bolt_in} in"
    );
    let fabric_yd = shown_number(&h, "Fabric length");
    assert!(
        close(fabric_yd, design.fabric_length_m / 0.9144),
        "{fabric_yd} yd"
    );
    // Showing other units is no edit: the design keeps its metres and nothing is unsaved.
    assert_eq!(h.state().doc.project.costume.pau, design);
    assert!(!h.state().doc.is_dirty());
    // A width typed in inches is stored in metres: 60" = 1.524 m.
    h.get_by_label("Bolt width").click();
    h.run_steps(2);
    h.get_by_label("Bolt width").type_text("60");
    h.key_press(egui::Key::Enter);
    h.run_steps(2);
    let typed = h.state().doc.project.costume.pau.fabric_width_m;
    assert!((typed - 1.524).abs() < 1e-9, "{typed} m");
    h.state_mut().doc.project.costume.pau.fabric_width_m = design.fabric_width_m;
    dialogs
        .answers
        .lock()
        .unwrap()
        .push_back(imperial_txt.clone());
    h.get_by_label("Cut list").click();
    h.run_steps(2);
    assert!(h.state().error.is_none(), "{:?}", h.state().error);

    let metric = std::fs::read_to_string(&metric_txt).unwrap();
    let imperial = std::fs::read_to_string(&imperial_txt).unwrap();
    assert!(metric.contains(" cm") && !metric.contains('"'), "{metric}");
    assert!(
        imperial.contains('"') && !imperial.contains(" cm"),
        "{imperial}"
    );
    // Yardage reads the same in both.
    assert!(imperial.contains(" yd") && metric.contains(" yd"));
}

#[test]
fn the_project_buttons_keep_their_labels_on_one_line() {
    let h = harness(Scripted::default());
    let height = |label: &str| h.get_by_label(label).rect().height();
    let one_line = height("New");
    for label in ["Undo", "Redo"] {
        assert!(
            height(label) <= one_line + 0.5,
            "{label} is {} points high, New {one_line}",
            height(label)
        );
    }
}

#[test]
fn opening_a_file_with_an_unknown_field_opens_it_and_names_the_field_and_line() {
    let scratch = tmp_dir("typo");
    let dir = scratch.path();
    let file = dir.join("typo.ron");
    let text = project::Project::default().to_ron_string().unwrap();
    let (at, _) = text
        .lines()
        .enumerate()
        .find(|(_, l)| l.trim_start().starts_with("speed:"))
        .expect("the motion speed line");
    let mut lines: Vec<&str> = text.lines().collect();
    lines.insert(at + 1, "        speeed: 2.0,");
    std::fs::write(&file, lines.join("\n")).unwrap();
    let dialogs = Scripted::default();
    let mut h = harness(dialogs.clone());
    dialogs.answers.lock().unwrap().push_back(file);
    h.get_by_label("Open…").click();
    h.run_steps(4);
    let app = h.state();
    assert_eq!(app.doc.file_name(), "typo.ron", "the file is open");
    let shown = app.error.clone().expect("the unknown field is shown");
    assert!(shown.contains("speeed"), "{shown}");
    assert!(
        shown.contains(&format!(":{}:", at + 2)),
        "names the line: {shown}"
    );
    assert!(h.query_by_label("Problem").is_some(), "in a window");
}

#[test]
fn the_figures_say_the_capsule_fit_verdict_plainly() {
    let mut h = harness(Scripted::default());
    h.state_mut().stats.push(super::stats::Sample {
        capsules: 23,
        fit_poke_out_m: 0.002,
        fit_mean_gap_m: 0.45,
        dance_time_s: 0.1,
        ..Default::default()
    });
    h.run_steps(3);
    assert!(h.query_by_label("Capsule fit").is_some());
    assert!(
        h.query_by_label("UNUSABLE (23 capsules, skin 2.0 mm out, gap 450.0 mm)")
            .is_some(),
        "a loose glTF fit is named"
    );
}

#[test]
fn the_cloth_contact_checkbox_reaches_the_simulation_without_a_rebuild() {
    let mut h = harness(Scripted::default());
    let running = |h: &mut Harness<'static, HulaApp>| {
        h.state_mut()
            .runtime
            .with_scene(|s| s.unwrap().solver().settings.self_contact.enabled)
    };
    let before = h.state().doc.project.simulation.solver.self_contact.enabled;
    assert_eq!(running(&mut h), before);
    open_panel(&mut h, "Simulation");
    h.get_by_role_and_label(egui::accesskit::Role::CheckBox, "Cloth-cloth contact")
        .click();
    h.run_steps(3);
    let app = h.state();
    assert_eq!(
        app.doc.project.simulation.solver.self_contact.enabled,
        !before
    );
    assert!(app.doc.is_dirty());
    assert_eq!(
        running(&mut h),
        !before,
        "the running scene's solver follows"
    );

    h.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::Z);
    h.run_steps(2);
    assert_eq!(
        h.state().doc.project.simulation.solver.self_contact.enabled,
        before
    );
    assert_eq!(
        running(&mut h),
        before,
        "undo takes it back in the simulation"
    );
}

#[test]
fn the_timeline_keeps_the_frames_played_and_a_seek_back_lands_on_them() {
    let mut h = harness(Scripted::default());
    h.state_mut().runtime.seek_now(0.5);
    h.run_steps(2);
    let kept = h.state().runtime.kept_spans();
    assert_eq!(kept.len(), 1, "{kept:?}");
    assert!(
        kept[0].0 == 0.0 && (kept[0].1 - 0.5).abs() < 0.01,
        "{kept:?}"
    );
    let budget = h.get_by_role_and_label(egui::accesskit::Role::SpinButton, "Kept frames");
    assert_eq!(budget.accesskit_node().numeric_value(), Some(1000.0), "MB");
    h.state_mut().runtime.seek(0.2);
    for _ in 0..600 {
        if h.state().runtime.seeking().is_none() {
            break;
        }
        h.run_steps(1);
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    let app = h.state();
    assert!(app.runtime.seeking().is_none(), "the seek ended");
    assert!((app.runtime.dance_time() - 0.2).abs() < 0.01);
    assert_eq!(
        app.runtime.kept_spans(),
        kept,
        "nothing new to keep, nothing dropped"
    );
}
