//! Cloth-cloth contact on the default project (issue 12, item 2): with it on, no two skirt
//! triangles that share no vertex cross at any frame end of ten seconds of dance (drape
//! included before), and no point enters the capsules or the skin, where with it off every frame has thousands of crossing pairs
//! (docs/self-contact.md). A scene put back to a checkpoint taken with the contact on (its
//! candidates, their sides and the untangling's state in the solver's snapshot) re-simulates
//! the frames after it bit for bit, as the frame cache needs; so does a scene put back to the
//! drape ([`Scene::reset_drape`], [`Scene::seek`]), whose snapshot holds the contact too.

use project::{Project, Scene};
use std::path::Path;

/// The cloth's positions and velocities, as bits.
fn bits(scene: &Scene) -> Vec<u64> {
    let c = scene.cloth();
    c.positions()
        .iter()
        .chain(c.velocities())
        .flat_map(|p| p.to_array())
        .map(f64::to_bits)
        .collect()
}

#[test]
fn the_default_skirt_dances_ten_seconds_without_crossing_itself_or_entering_the_body() {
    let mut project = Project::default();
    project.simulation.solver.self_contact.enabled = true;
    let mut scene = Scene::build(&project, Path::new(".")).expect("the default scene");
    // the first frames after the drape, on an independent copy of the scene
    let head = 4;
    let mut first = scene.clone();
    let head_frames: Vec<Vec<u64>> = (0..head)
        .map(|_| {
            first.step_frame();
            bits(&first)
        })
        .collect();
    drop(first);
    let stats = project::simulate(&mut scene, 9.75, None);
    let checkpoint = scene.checkpoint();
    let tail = 15;
    let mut tail_frames = Vec::with_capacity(tail);
    for _ in 0..tail {
        let m = scene.step_frame();
        tail_frames.push((m.self_intersections, bits(&scene)));
    }
    let rep = stats.finish(&scene, "default, contact on", 0.0);
    let tail_max = tail_frames.iter().map(|s| s.0).max().unwrap_or(0);
    println!(
        "crossings max {} (t = {:.2} s), {} frames with any, of {}; the last {tail} frames at \
         most {tail_max}; cloth {:.1} s",
        rep.self_intersections_max,
        rep.self_intersections_max_time_s,
        rep.self_intersections_frames,
        rep.frames,
        rep.cloth_wall_s
    );
    assert_eq!(rep.frames, 585);
    assert_eq!(
        rep.self_intersections_max, 0,
        "{} frames crossed",
        rep.self_intersections_frames
    );
    assert_eq!(tail_max, 0, "the last {tail} frames");
    assert_eq!(rep.max_penetration_mm, 0.0, "into the capsules");
    assert_eq!(rep.skin_penetration_max_mm, 0.0, "into the skin");
    // back to 9.75 s: the same frames again, bit for bit
    scene.restore(&checkpoint).expect("the same scene");
    for (k, (_, want)) in tail_frames.iter().enumerate() {
        scene.step_frame();
        assert!(
            &bits(&scene) == want,
            "frame {} after the checkpoint",
            k + 1
        );
    }
    // back to the drape ten seconds later (the contact's candidates are then those of 10 s):
    // the first frames again, bit for bit, after a reset and after a seek
    scene.reset_drape();
    for (k, want) in head_frames.iter().enumerate() {
        scene.step_frame();
        assert!(&bits(&scene) == want, "frame {} after the reset", k + 1);
    }
    let dt = scene.frame_dt();
    scene.seek(2.0 * dt);
    assert!(bits(&scene) == head_frames[1], "the seek to frame 2");
    scene.step_frame();
    assert!(bits(&scene) == head_frames[2], "frame 3 after the seek");
}
