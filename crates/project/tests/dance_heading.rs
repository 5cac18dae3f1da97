//! Arm motions and the dance heading through the frame pipeline: a project that dances facing
//! another way turns the capsules and the skirt with the dancer; a heading edit asks for a new
//! drape; arms and heading survive the project file.

use glam::DVec3;
use project::{Applied, Project, RebuildReason, Scene};
use std::path::Path;

fn coarse() -> Project {
    let mut p = Project::default();
    p.simulation.mesh.spacing_m = 0.05;
    p.simulation.mesh.render_subdivisions = 1;
    p.motion.dance.steps[0].arms = anim::ArmMotion::Kaholo;
    p.motion.dance.steps[1].arms = anim::ArmMotion::Hips;
    p
}

/// The point turned 90° to the left about the vertical through `c`.
fn turn90(x: DVec3, c: DVec3) -> DVec3 {
    let d = x - c;
    c + DVec3::new(d.z, d.y, -d.x)
}

#[test]
fn a_dance_facing_sideways_turns_capsules_and_skirt() {
    let front = coarse();
    let mut side = coarse();
    side.motion.dance.heading_deg = 90.0;
    let mut a = Scene::build(&front, Path::new(".")).unwrap();
    let mut b = Scene::build(&side, Path::new(".")).unwrap();
    for _ in 0..15 {
        assert!(a.step_frame().finite && b.step_frame().finite);
    }
    // The axis of the turn from the first capsule end: x' − c = R(x − c) gives c in x and z.
    let (x, y) = (a.capsules()[0].a, b.capsules()[0].a);
    // R = [[0,0,1],[0,1,0],[-1,0,0]] on (x, z): (I − R) c = y − R x.
    let rx = DVec3::new(x.z, x.y, -x.x);
    let r = y - rx;
    // (I − R) maps (cx, cz) to (cx − cz, cz + cx): solve the 2×2 system.
    let c = DVec3::new(0.5 * (r.x + r.z), 0.0, 0.5 * (r.z - r.x));
    assert!(
        c.x.abs() < 0.1 && c.z.abs() < 0.1,
        "the turn is about the stance: {c:?}"
    );
    for (p, q) in a.capsules().iter().zip(b.capsules()) {
        for (u, v) in [(p.a, q.a), (p.b, q.b)] {
            let want = turn90(u, c);
            assert!((v - want).length() < 2e-3, "capsule end {v:?} vs {want:?}");
        }
    }
    // The skirt went round with the dancer: its centroid and its spread are turned too.
    let centroid = |s: &Scene| {
        let p = s.cloth().positions();
        p.iter().copied().sum::<DVec3>() / p.len() as f64
    };
    let (ca, cb) = (centroid(&a), centroid(&b));
    let want = turn90(ca, c);
    println!("skirt centroid facing front {ca:?}, sideways {cb:?}, expected {want:?}");
    // Measured 1.2 cm apart with the default's chain solve of the strain limit (0.7 mm
    // without it): the limit's passes stop once nothing is over, so rounding decides which
    // pass is the last, and contact amplifies it over the drape and 15 frames.
    assert!((cb - want).length() < 0.02, "{cb:?} vs {want:?}");
    // The skirt's spread along the dancer's forward axis (+z facing the front, +x facing
    // sideways) and across it: the shape went round with her. (A single fold's extreme is too
    // sensitive to rounding, which contact amplifies, to compare.) The skirt is built and
    // draped on the body already turned to the heading, so only rounding (amplified by contact
    // and the strain limit's chain solve over the drape and 15 frames) parts the two: measured
    // 0.2 mm forward, 5.0 mm across (0.9 mm and 0.1 mm without the chain solve; when the skirt
    // was built facing the front and the drape turned the body under it: 1.0 cm and 0.9 cm);
    // with session 11's default (7 substeps a frame, 8 pairs after the contact) 2.7 mm and
    // 3.6 mm (7 substeps with 4 pairs: 22.4 mm across; docs/integrators.md, "Fewer substeps a
    // frame"); with session 12's (7 substeps, 6 pairs) 6.4 mm and 1.8 mm (16 pairs: 17.4 mm
    // across; "The strain limit's round after contact without the waistband's ping-pong");
    // with session 13's (6 substeps, 4 pairs, the touch-up after the last capsule projection)
    // 7.7 mm and 7.6 mm (6 substeps, 4 pairs, limit 0.095 %: 11.6 mm across; "Six substeps a
    // frame").
    let spread = |s: &Scene, c: DVec3, axis: DVec3| {
        let p = s.cloth().positions();
        (p.iter().map(|q| (q - c).dot(axis).powi(2)).sum::<f64>() / p.len() as f64).sqrt()
    };
    let (front_fwd, side_fwd) = (spread(&a, ca, DVec3::Z), spread(&b, cb, DVec3::X));
    let (front_across, side_across) = (spread(&a, ca, DVec3::X), spread(&b, cb, DVec3::Z));
    println!(
        "spread forward {front_fwd:.4} / {side_fwd:.4} m, across {front_across:.4} / {side_across:.4} m"
    );
    assert!(
        (front_fwd - side_fwd).abs() < 0.01 && (front_across - side_across).abs() < 0.01,
        "forward spread {front_fwd} vs {side_fwd}, across {front_across} vs {side_across}"
    );
}

#[test]
fn a_heading_edit_drapes_again_and_an_arm_edit_is_live() {
    let p = coarse();
    let mut s = Scene::build(&p, Path::new(".")).unwrap();
    let mut arms = p.clone();
    arms.motion.dance.steps[0].arms = anim::ArmMotion::Lani;
    assert!(matches!(
        s.apply_settings(&arms).unwrap(),
        Applied::Live { motion: true, .. }
    ));
    assert!(s.step_frame().finite);
    let mut turned = arms.clone();
    turned.motion.dance.heading_deg = -45.0;
    assert_eq!(
        s.apply_settings(&turned).unwrap(),
        Applied::NeedsRebuild(RebuildReason::Heading)
    );
    assert_eq!(s.project(), &arms, "nothing changed");
}

#[test]
fn arms_and_heading_survive_the_file_and_older_files_load() {
    let mut p = coarse();
    p.motion.dance.heading_deg = 30.0;
    p.motion.dance.steps.push(anim::StepSpec {
        arms: anim::ArmMotion::Aloha,
        ..anim::StepSpec::new(anim::StepKind::Kaapuni)
    });
    let text = p.to_ron_string().unwrap();
    assert!(
        text.contains("arms: aloha") && text.contains("kind: kaapuni"),
        "{text}"
    );
    assert!(text.contains("heading_deg: 30.0"), "{text}");
    assert_eq!(Project::from_ron_str(&text, "test").unwrap(), p);
    // The same file as the previous build wrote it: no arms, no heading.
    let old: String = text
        .lines()
        .filter(|l| !l.contains("arms:") && !l.contains("heading_deg:"))
        .collect::<Vec<_>>()
        .join("\n");
    let back = Project::from_ron_str(&old, "old").unwrap();
    assert_eq!(back.motion.dance.heading_deg, 0.0);
    assert!(
        back.motion
            .dance
            .steps
            .iter()
            .all(|s| s.arms == anim::ArmMotion::Ready)
    );
}

#[test]
fn a_huli_ending_survives_the_file_and_steps_without_one_save_as_before() {
    let p = coarse();
    let plain = p.to_ron_string().unwrap();
    assert!(!plain.contains("ending: "), "{plain}");
    let mut q = p.clone();
    q.motion.dance.steps[0].ending = anim::StepEnding::Huli;
    let text = q.to_ron_string().unwrap();
    assert!(text.contains("ending: huli"), "{text}");
    assert_eq!(Project::from_ron_str(&text, "test").unwrap(), q);
    // An ending is a dance edit the scene takes live (the steps are baked again).
    let mut s = Scene::build(&p, Path::new(".")).unwrap();
    assert!(matches!(
        s.apply_settings(&q).unwrap(),
        Applied::Live { motion: true, .. }
    ));
    let one_pass = p.motion.dance.duration_s();
    let d = s.dancer().player.duration_s().unwrap();
    assert!(
        (d - 2.0 * one_pass).abs() < 1e-4,
        "one huli: two passes, {d} s"
    );
    for _ in 0..5 {
        assert!(s.step_frame().finite);
    }
}
