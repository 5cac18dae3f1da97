//! The default project with N layers (`costume.pau.layers`), cloth-cloth contact on or off:
//! frame by frame, the crossing triangle pairs within each layer and between layers, the
//! deepest point in the capsules, the free skirt's largest strain and the untangling's state
//! (docs/self-contact.md, "Layers and crossing-free frames").
//!
//! `cargo run -p project --example layer_crossings -- [LAYERS] [SECONDS] [on|off] [SPACING_M]`
//! (defaults: 3 layers, 0.5 s, on, the project's spacing). First the skirt as seated before the
//! drape: its crossings and how close adjacent layers come in the waistband; SECONDS below 0
//! stops there.

use cloth_core::SelfIntersections;
use glam::DVec3;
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
    let (seated, _) = project::seated_skirt(&project, Path::new(".")).expect("the skirt seats");
    let (within, between) = crossings(
        &mut SelfIntersections::new(),
        &seated,
        seated.cloth.positions(),
    );
    let (close, closest) = closeness(&seated, CLOSE_M);
    println!(
        "as seated: crossings within layers {within:?}, between {between}; adjacent layers' \
         point-triangle pairs closer than {:.0} mm in the waistband {close}, closest {:.2} mm",
        CLOSE_M * 1e3,
        closest * 1e3
    );
    if seconds < 0.0 {
        return;
    }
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
        let (within, between) = crossings(counter, scene.skirt(), scene.cloth().positions());
        let all = between + within.iter().sum::<usize>();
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

/// The contact's thickness: adjacent layers closer than this as seated start inside it.
const CLOSE_M: f64 = 0.003;

/// The crossing triangle pairs of `skirt` at `pos`: within each layer, and between layers.
fn crossings(
    counter: &mut SelfIntersections,
    skirt: &pattern::SkirtMesh,
    pos: &[DVec3],
) -> (Vec<usize>, usize) {
    let all = counter.count(pos, &skirt.triangles);
    let within: Vec<usize> = skirt
        .layers
        .iter()
        .map(|l| counter.count(pos, &skirt.triangles[l.triangles.clone()]))
        .collect();
    let between = all - within.iter().sum::<usize>();
    (within, between)
}

/// Over the waistband and the rings just below it (rings up to ten past a layer's last row):
/// the point-triangle pairs between adjacent layers (a point of one, a triangle of the other,
/// both ways) whose foot lies inside the triangle closer than `close` (m), and the smallest
/// such distance (m).
fn closeness(skirt: &pattern::SkirtMesh, close: f64) -> (usize, f64) {
    let pos = skirt.cloth.positions();
    let n = skirt.columns;
    let near_top = |layer: &pattern::MeshLayer| {
        let last = skirt.rows[layer.rows.clone()]
            .iter()
            .map(|r| r.mesh_ring)
            .max()
            .unwrap_or(0);
        let first = layer.first_point as usize;
        move |i: u32| (i as usize - first) / n <= last + 10
    };
    let (mut count, mut closest) = (0, f64::INFINITY);
    for pair in skirt.layers.windows(2) {
        for (a, b) in [(&pair[0], &pair[1]), (&pair[1], &pair[0])] {
            let (top_a, top_b) = (near_top(a), near_top(b));
            let tris: Vec<&[u32; 3]> = skirt.triangles[b.triangles.clone()]
                .iter()
                .filter(|t| t.iter().all(|&i| top_b(i)))
                .collect();
            for i in a.points().filter(|&i| top_a(i as u32)) {
                let p = pos[i];
                for t in &tris {
                    let [x, y, z] = t.map(|k| pos[k as usize]);
                    if (p - x).length_squared() > 0.0025 {
                        continue;
                    }
                    let Some(f) = cloth_core::point_triangle(p, x, y, z) else {
                        continue;
                    };
                    if f.inside(0.0) {
                        let d = f.distance.abs();
                        closest = closest.min(d);
                        count += usize::from(d < close);
                    }
                }
            }
        }
    }
    (count, closest)
}
