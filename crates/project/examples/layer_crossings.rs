//! The default project with N layers (`costume.pau.layers`), cloth-cloth contact on or off:
//! frame by frame, the crossing triangle pairs within each layer and between layers, the
//! deepest point in the capsules, the free skirt's largest strain and the untangling's state
//! (docs/self-contact.md, "Layers and crossing-free frames").
//!
//! `cargo run -p project --example layer_crossings -- [LAYERS] [SECONDS] [on|off] [SPACING_M]`
//! (defaults: 3 layers, 0.5 s, on, the project's spacing).

use cloth_core::SelfIntersections;
use project::{Project, Scene};
use std::path::Path;

fn main() {
    let mut args = std::env::args().skip(1);
    let layers: u32 = args.next().map_or(3, |s| s.parse().expect("LAYERS"));
    let seconds: f64 = args.next().map_or(0.5, |s| s.parse().expect("SECONDS"));
    let on = args.next().is_none_or(|s| s == "on");
    let spacing: Option<f64> = args.next().map(|s| s.parse().expect("SPACING_M"));
    let mut project = Project::default();
    project.costume.pau.layers = layers;
    project.simulation.solver.self_contact.enabled = on;
    if let Some(s) = spacing {
        project.simulation.mesh.spacing_m = s;
    }
    let t0 = std::time::Instant::now();
    let mut scene = Scene::build(&project, Path::new(".")).expect("the scene builds");
    println!(
        "{} layers, {} points, contact {}; built and draped in {:.1} s; load {}",
        layers,
        scene.cloth().len(),
        if on { "on" } else { "off" },
        t0.elapsed().as_secs_f64(),
        std::fs::read_to_string("/proc/loadavg")
            .unwrap_or_default()
            .trim()
    );
    scene.set_threads(1);
    let mut counter = SelfIntersections::new();
    let report = |scene: &Scene, counter: &mut SelfIntersections, label: &str| {
        let skirt = scene.skirt();
        let pos = scene.cloth().positions();
        let all = counter.count(pos, &skirt.triangles);
        let within: Vec<usize> = skirt
            .layers
            .iter()
            .map(|l| counter.count(pos, &skirt.triangles[l.triangles.clone()]))
            .collect();
        let between = all - within.iter().sum::<usize>();
        let m = scene.metrics();
        let tangled = scene
            .solver()
            .self_contact_timing()
            .map_or(0, |t| t.tangled_pairs);
        println!(
            "{label}: crossings {all} (within layers {within:?}, between {between}); \
             capsules {:.2} mm ({} points); strain max {:.3}; energy {:.3} J; tangled pairs at \
             the last check {tangled}",
            m.max_penetration_m * 1e3,
            m.points_inside,
            m.strain.max,
            m.energy_j,
        );
        all
    };
    report(&scene, &mut counter, "drape end");
    let frames = (seconds * project.simulation.frame_rate_hz).round() as usize;
    let (mut worst, mut crossed, mut deepest) = (0, 0, 0.0f64);
    for f in 0..frames {
        let m = scene.step_frame();
        let n = report(&scene, &mut counter, &format!("frame {:3}", f + 1));
        worst = worst.max(n);
        crossed += usize::from(n > 0);
        deepest = deepest.max(m.max_penetration_m);
        if !m.finite {
            println!("not finite");
            break;
        }
    }
    println!(
        "{frames} frames: crossings max {worst}, {crossed} frames with any; deepest in the \
         capsules {:.2} mm; {:.1} s",
        deepest * 1e3,
        t0.elapsed().as_secs_f64()
    );
}
