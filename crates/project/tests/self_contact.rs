//! Cloth-cloth contact on the default project (issue 12, item 2): with it on, no two skirt
//! triangles that share no vertex cross at any frame end of two seconds of dance (drape
//! included before), where with it off every frame has thousands of crossing pairs
//! (docs/self-contact.md).

use project::{Project, Scene};
use std::path::Path;

#[test]
fn the_default_skirt_dances_two_seconds_without_crossing_itself() {
    let mut project = Project::default();
    project.simulation.solver.self_contact.enabled = true;
    let mut scene = Scene::build(&project, Path::new(".")).expect("the default scene");
    let stats = project::simulate(&mut scene, 2.0, None);
    let rep = stats.finish(&scene, "default, contact on", 0.0);
    println!(
        "crossings max {} (t = {:.2} s), {} frames with any, of {}; cloth {:.1} s",
        rep.self_intersections_max,
        rep.self_intersections_max_time_s,
        rep.self_intersections_frames,
        rep.frames,
        rep.cloth_wall_s
    );
    assert_eq!(rep.frames, 120);
    assert_eq!(
        rep.self_intersections_max, 0,
        "{} frames crossed",
        rep.self_intersections_frames
    );
}
