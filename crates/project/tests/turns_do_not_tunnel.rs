//! A turn and a fast arm sweep do not carry the skirt through the body: the dance turns the
//! dancer a full circle (kaʻapuni) and then swings the arms from side to side (kāholo arms on
//! huli's half turns) at a brisk tempo, and at the end of every frame no free skirt point lies
//! inside a capsule deeper than a millimetre, for the default XPBD and for FB Euler at its own
//! recommended step. (The capsules move with velocities that bring them exactly to the frame's
//! end, and XPBD projects contact in every substep; a tunnelled point would end a frame inside.)
//! Measured: the dancer turns 360°, the hands move at up to 4.8 m/s (huli's half turn with the
//! kāholo arms out at 150 beats per minute; 9.0 m/s before the arm changes took two counts, in
//! the 0.3 s fade from kāholo arms to lani), and no point ends a frame inside, 0.000 mm for both
//! integrators.

use anim::{ArmMotion, StepKind, StepSpec};
use project::{Project, Scene, Simulation};
use std::path::Path;

/// Four seconds of dance at 60 Hz: the whole kaʻapuni turn (8 counts at 150 beats per minute,
/// 3.2 s) and the start of huli.
const FRAMES: usize = 240;

/// Deepest a skirt point may end a frame inside a capsule, m.
const DEEPEST_M: f64 = 1e-3;

fn turning_dance(integrator: cloth_core::Integrator) -> Project {
    let mut p = Project::default();
    p.simulation.mesh.spacing_m = 0.05;
    p.simulation.mesh.render_subdivisions = 1;
    p.simulation.use_integrator(integrator);
    let mut turn = StepSpec::new(StepKind::Kaapuni);
    turn.tempo_bpm = 150.0;
    turn.arms = ArmMotion::Lani;
    let mut huli = StepSpec::new(StepKind::Huli);
    huli.tempo_bpm = 150.0;
    huli.arms = ArmMotion::Kaholo;
    p.motion.dance.steps = vec![turn, huli];
    p
}

/// What the run measured: the deepest a free skirt point ended a frame inside a capsule (m),
/// how far the dancer turned (the buttocks' line, accumulated, degrees) and the fastest a hand
/// capsule moved (m/s), so the test shows the motion really was a turn and a sweep.
struct Run {
    deepest_m: f64,
    turned_deg: f64,
    fastest_hand_m_s: f64,
}

fn deepest_over_the_dance(integrator: cloth_core::Integrator) -> Run {
    let p = turning_dance(integrator);
    assert_eq!(
        p.simulation.solver.dt,
        Simulation::recommended_dt(integrator),
        "{integrator:?} runs at its recommended step"
    );
    let mut scene = Scene::build(&p, Path::new(".")).expect("the turning dance builds");
    scene.set_figure_period(1000);
    let index = |name: &str| {
        body_capsules::CAPSULE_NAMES
            .iter()
            .position(|n| *n == name)
            .unwrap()
    };
    let (left, right) = (index("left_buttock"), index("right_buttock"));
    let hands = [index("left_hand"), index("right_hand")];
    let heading = |s: &Scene| {
        let c = s.capsules();
        let d = c[left].a - c[right].a;
        d.z.atan2(d.x)
    };
    let mut run = Run {
        deepest_m: 0.0,
        turned_deg: 0.0,
        fastest_hand_m_s: 0.0,
    };
    let mut last = heading(&scene);
    for f in 0..FRAMES {
        let m = scene.step_frame();
        assert!(m.finite, "{integrator:?}: frame {f} is not finite");
        run.deepest_m = run.deepest_m.max(m.max_penetration_m);
        let now = heading(&scene);
        let step = (now - last + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU)
            - std::f64::consts::PI;
        run.turned_deg += step.to_degrees();
        last = now;
        for &h in &hands {
            let c = &scene.capsules()[h];
            run.fastest_hand_m_s = run
                .fastest_hand_m_s
                .max(c.vel_a.length())
                .max(c.vel_b.length());
        }
    }
    println!(
        "{integrator:?}: deepest into a capsule at a frame end {:.3} mm, turned {:.0} deg, \
         fastest hand {:.2} m/s",
        run.deepest_m * 1e3,
        run.turned_deg,
        run.fastest_hand_m_s
    );
    assert!(
        run.turned_deg.abs() > 330.0,
        "{integrator:?}: the dancer turned only {:.0} deg",
        run.turned_deg
    );
    assert!(
        run.fastest_hand_m_s > 2.0,
        "{integrator:?}: the hands moved at most {:.2} m/s",
        run.fastest_hand_m_s
    );
    run
}

#[test]
fn a_full_turn_and_swinging_arms_leave_no_skirt_point_inside_the_body_with_xpbd() {
    let d = deepest_over_the_dance(cloth_core::Integrator::Xpbd).deepest_m;
    assert!(d <= DEEPEST_M, "xpbd: {:.3} mm inside a capsule", d * 1e3);
}

#[test]
fn a_full_turn_and_swinging_arms_leave_no_skirt_point_inside_the_body_with_fb_euler() {
    let d = deepest_over_the_dance(cloth_core::Integrator::FbEuler).deepest_m;
    assert!(
        d <= DEEPEST_M,
        "fb-euler: {:.3} mm inside a capsule",
        d * 1e3
    );
}
