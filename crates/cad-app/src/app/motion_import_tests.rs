//! Headless tests of "Import motion…" in the Motion panel: a BVH motion capture becomes the
//! project's motion, a broken one is refused naming its line and the project stays.

use super::dialogs::FileKind;
use super::ui_tests::{Scripted, harness, tmp_dir};
use egui_kittest::kittest::{NodeT, Queryable};

const STEP_CM: &str = include_str!("../../../anim/tests/fixtures/step_cm.bvh");

#[test]
fn import_motion_plays_a_bvh_clip_and_a_broken_file_is_refused() {
    let folder = tmp_dir("import-motion");
    let dir = folder.path();
    let broken = dir.join("broken.bvh");
    std::fs::write(&broken, STEP_CM.replacen("Xrotation", "Wrotation", 1)).unwrap();
    let good = dir.join("step_cm.bvh");
    std::fs::write(&good, STEP_CM).unwrap();
    let dialogs = Scripted::default();
    dialogs.answers.lock().unwrap().push_back(broken.clone());
    dialogs.answers.lock().unwrap().push_back(good.clone());
    let mut h = harness(dialogs.clone());
    let before = h.state().doc.project.clone();
    // the broken file: an error naming the line, nothing changed
    h.get_by_label("Import motion…").click();
    h.run_steps(2);
    assert_eq!(
        dialogs.asked.lock().unwrap().as_slice(),
        &[FileKind::Motion]
    );
    let err = h.state_mut().error.take().expect("an error dialog");
    assert!(
        err.contains("broken.bvh") && err.contains("line 5") && err.contains("Wrotation"),
        "{err}"
    );
    assert_eq!(h.state().doc.project, before);
    h.run_steps(2);
    // the good file: the first clip plays, retargeted, and the panel says so
    h.get_by_label("Import motion…").click();
    h.run_steps(2);
    assert!(h.state().error.is_none(), "{:?}", h.state().error);
    match &h.state().doc.project.motion.source {
        project::MotionSource::Retargeted { path, clip, .. } => {
            assert_eq!(clip, "step_cm");
            assert!(path.ends_with("step_cm.bvh"));
        }
        other => panic!("motion source {other:?}"),
    }
    h.state_mut().runtime.wait_for_build();
    h.run_steps(3);
    let d = h.state().runtime.motion_duration_s().expect("a scene");
    assert!((d - 1.4667).abs() < 1e-3, "the clip plays: one pass {d} s");
    h.get_by_label_contains("A clip plays");
    // the clip chooser lists the file's clip; the file's name is shown
    let chooser = h.get_by_label("Clip");
    let shown = format!("{:?}", chooser.accesskit_node());
    assert!(shown.contains("step_cm"), "the clip chooser shows {shown}");
    h.get_by_label_contains("File: ");
    // back to the steps from the panel's choice
    let mut p = h.state().doc.project.clone();
    p.motion.source = project::MotionSource::Steps;
    h.state_mut().commit_draft(p, false);
    h.run_steps(3);
    assert!(h.query_by_label_contains("A clip plays").is_none());
    std::fs::remove_dir_all(dir).ok();
}
