//! The skirt stays out of the skin: the default project, danced for ten seconds with XPBD and
//! with FB Euler (each at its recommended step), measured against the posed skinned mesh after
//! every frame (`skin_penetration_max_mm`, `skin_inside_point_frames` of the report).
//! docs/capsules.md has the figures of every integrator.

use cloth_core::Integrator;
use project::{Project, Scene, simulate};
use std::path::Path;

/// Seconds danced after the drape.
const SECONDS: f64 = 10.0;

fn run(integrator: Integrator) -> project::RunReport {
    let mut p = Project::default();
    p.simulation.use_integrator(integrator);
    let mut scene = Scene::build(&p, Path::new(".")).unwrap();
    let stats = simulate(&mut scene, SECONDS, None);
    let r = stats.finish(&scene, "built-in default", 0.0);
    println!(
        "{}: skin {:.2} mm deepest (t = {:.2} s), {} point-frames inside of {}; capsules {:.2} mm; \
         {} capsules, fit {} (skin {:.1} mm out, gap {:.1} mm)",
        r.integrator,
        r.skin_penetration_max_mm,
        r.skin_penetration_max_time_s,
        r.skin_inside_point_frames,
        r.point_frames,
        r.max_penetration_mm,
        r.capsules,
        r.fit_verdict,
        r.fit_max_poke_out_mm,
        r.fit_mean_gap_mm
    );
    r
}

/// Deepest a free skirt point may lie inside the skin at a frame end, mm (the goal:
/// no point inside, to within a millimetre). Before the enclosing capsules the default project
/// had about 3,100 point-frames inside the skin a second, 24 mm deep; with them and the fused
/// thighs, 258 (xpbd) and 101 (fb-euler) in two seconds, 19 mm deep (the web of skin
/// between the thighs). With two legs, hands and toes and the relaxed seat: none
/// (docs/capsules.md).
const MAX_SKIN_MM: f64 = 1.0;

#[test]
fn the_default_project_keeps_the_skirt_out_of_the_skin() {
    for integrator in [Integrator::Xpbd, Integrator::FbEuler] {
        let r = run(integrator);
        assert!(!r.non_finite, "{}", r.integrator);
        assert_eq!(r.capsules, body_capsules::CAPSULE_NAMES.len());
        assert_eq!(r.fit_verdict, "good");
        assert!(r.fit_max_poke_out_mm <= 2.0 + 1e-6);
        assert!(
            r.max_penetration_mm <= 1.0,
            "{}: {} mm into the capsules",
            r.integrator,
            r.max_penetration_mm
        );
        assert!(
            r.skin_penetration_max_mm <= MAX_SKIN_MM,
            "{}: {} mm into the skin",
            r.integrator,
            r.skin_penetration_max_mm
        );
        assert_eq!(
            r.skin_inside_point_frames, 0,
            "{}: {} point-frames inside the skin",
            r.integrator, r.skin_inside_point_frames
        );
    }
}
