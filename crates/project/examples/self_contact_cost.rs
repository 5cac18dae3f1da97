//! What cloth-cloth contact costs on the default project, on one thread: the cloth's wall
//! time with the contact off and on, the contact's split (broad phase, narrow phase,
//! response) and the crossing triangle pairs at the frame ends (docs/integrators.md,
//! "Cloth-cloth contact").
//!
//! `cargo run -p project --example self_contact_cost -- [SECONDS]` (the sim crates are
//! optimised in the dev profile; `--release` for the figures of the docs).

use project::{Project, Scene};
use std::path::Path;

fn main() {
    let seconds: f64 = std::env::args()
        .nth(1)
        .map(|s| s.parse().expect("SECONDS is a number"))
        .unwrap_or(2.0);
    let mut cloth_off = f64::NAN;
    for on in [false, true] {
        let mut project = Project::default();
        project.simulation.solver.self_contact.enabled = on;
        let mut scene = Scene::build(&project, Path::new(".")).expect("the default scene");
        scene.set_threads(1);
        let drape = scene.solver().self_contact_timing().unwrap_or_default();
        let stats = project::simulate(&mut scene, seconds, None);
        let rep = stats.finish(&scene, "default", 0.0);
        let label = if on { "on" } else { "off" };
        // the positions' bits, to check that a change keeps them
        let mut hash = 0xcbf2_9ce4_8422_2325u64;
        for p in scene.cloth().positions() {
            for x in [p.x, p.y, p.z] {
                hash = (hash ^ x.to_bits()).wrapping_mul(0x100_0000_01b3);
            }
        }
        println!(
            "contact {label}: cloth {:.3} s for {seconds} s ({:.3} cloth s per simulated s), \
             crossings max {} in a frame, {} frames with any; crossing count {:.3} s; \
             positions hash {hash:016x}",
            rep.cloth_wall_s,
            rep.cloth_wall_s / seconds,
            rep.self_intersections_max,
            rep.self_intersections_frames,
            rep.self_intersection_wall_s,
        );
        if on {
            println!(
                "  cloth time on / off: {:.2} (the issue asks at most 2)",
                rep.cloth_wall_s / cloth_off
            );
            if let Some(t) = scene.solver().self_contact_timing() {
                let checks = (t.checks - drape.checks).max(1) as f64;
                println!(
                    "  over the dance: broad phase {:.3} s, narrow phase {:.3} s, response {:.3} \
                     s; {} full collections and {} renewals ({:.0} points each) in {checks} \
                     substeps; {:.0} point-triangle and {:.0} edge-edge candidates a substep",
                    t.broad_phase_s - drape.broad_phase_s,
                    t.narrow_phase_s - drape.narrow_phase_s,
                    t.response_s - drape.response_s,
                    t.collections - drape.collections,
                    t.renewals - drape.renewals,
                    (t.renewed_points - drape.renewed_points) as f64
                        / (t.renewals - drape.renewals).max(1) as f64,
                    (t.vertex_face_sum - drape.vertex_face_sum) as f64 / checks,
                    (t.edge_edge_sum - drape.edge_edge_sum) as f64 / checks,
                );
                println!(
                    "  a full collection: {:.1} ms (mean of the dance's)",
                    1e3 * (t.collection_s - drape.collection_s)
                        / (t.collections - drape.collections).max(1) as f64
                );
            }
        } else {
            cloth_off = rep.cloth_wall_s;
        }
    }
}
