//! Capsule point test (eq. 11-13) and penalty contact in motion (eq. 14), for every explicit
//! integrator including RK4.

use cloth_core::{
    Capsule, CapsulePart, Cloth, Integrator, SimSettings, Solver, max_penetration, scenes,
};
use glam::DVec3;

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() < 1e-12
}

fn vclose(a: DVec3, b: DVec3) -> bool {
    (a - b).length() < 1e-12
}

/// A capsule along +x from (0,0,0) to (2,0,0), radius 0.5.
fn cap() -> Capsule {
    Capsule::new(DVec3::ZERO, DVec3::new(2.0, 0.0, 0.0), 0.5)
}

#[test]
fn inside_the_cylinder_part() {
    let c = cap().contact(DVec3::new(1.2, 0.3, 0.0)).expect("inside");
    assert_eq!(c.part, CapsulePart::Cylinder);
    assert!(close(c.depth, 0.2));
    assert!(vclose(c.normal, DVec3::Y));
    assert!(close(c.s, 0.6));
    // off-plane direction
    let c = cap().contact(DVec3::new(0.5, -0.24, 0.32)).expect("inside");
    assert_eq!(c.part, CapsulePart::Cylinder);
    assert!(close(c.depth, 0.1));
    assert!(vclose(c.normal, DVec3::new(0.0, -0.6, 0.8)));
}

#[test]
fn inside_each_hemisphere() {
    let a = cap()
        .contact(DVec3::new(-0.3, 0.1, 0.0))
        .expect("inside hemisphere a");
    assert_eq!(a.part, CapsulePart::HemisphereA);
    let dist = (0.09f64 + 0.01).sqrt();
    assert!(close(a.depth, 0.5 - dist));
    assert!(vclose(a.normal, DVec3::new(-0.3, 0.1, 0.0) / dist));
    assert!(a.s < 0.0);

    let b = cap()
        .contact(DVec3::new(2.2, 0.0, -0.1))
        .expect("inside hemisphere b");
    assert_eq!(b.part, CapsulePart::HemisphereB);
    let dist = (0.04f64 + 0.01).sqrt();
    assert!(close(b.depth, 0.5 - dist));
    assert!(vclose(b.normal, DVec3::new(0.2, 0.0, -0.1) / dist));
    assert!(b.s > 1.0);
}

#[test]
fn on_the_surface_and_outside() {
    for x in [
        DVec3::new(1.0, 0.5, 0.0),
        DVec3::new(2.5, 0.0, 0.0),
        DVec3::new(-0.5, 0.0, 0.0),
    ] {
        let (sd, _, _, _) = cap().signed_distance(x);
        assert!(sd.abs() < 1e-15, "{x}: {sd}");
        assert!(
            cap().contact(x).is_none(),
            "a point exactly on the surface is not inside"
        );
    }
    for x in [
        DVec3::new(1.0, 0.6, 0.0),
        DVec3::new(2.6, 0.0, 0.0),
        DVec3::new(-0.4, 0.4, 0.0),
        DVec3::new(1.0, 0.0, 3.0),
    ] {
        assert!(cap().contact(x).is_none(), "{x} is outside");
        assert!(cap().signed_distance(x).0 > 0.0);
    }
    // the outward distance of an outside point
    let (sd, n, _, part) = cap().signed_distance(DVec3::new(3.0, 0.0, 0.0));
    assert!(close(sd, 0.5) && vclose(n, DVec3::X) && part == CapsulePart::HemisphereB);
}

#[test]
fn on_the_axis_gets_a_unit_normal() {
    let c = cap().contact(DVec3::new(1.0, 0.0, 0.0)).expect("inside");
    assert!(close(c.depth, 0.5));
    assert!(close(c.normal.length(), 1.0) && close(c.normal.dot(DVec3::X), 0.0));
}

#[test]
fn degenerate_capsule_is_a_sphere() {
    let centre = DVec3::new(1.0, 2.0, 3.0);
    let s = Capsule::new(centre, centre, 0.4);
    for dir in [
        DVec3::X,
        -DVec3::Y,
        DVec3::new(1.0, 1.0, 1.0).normalize(),
        DVec3::new(-0.6, 0.0, 0.8),
    ] {
        let c = s.contact(centre + dir * 0.1).expect("inside the sphere");
        assert!(close(c.depth, 0.3), "{dir}: {}", c.depth);
        assert!(vclose(c.normal, dir));
        assert!(s.contact(centre + dir * 0.41).is_none());
        assert!(close(s.signed_distance(centre + dir * 1.0).0, 0.6));
    }
    // the centre itself is inside with a unit normal
    let c = s.contact(centre).expect("centre");
    assert!(close(c.depth, 0.4) && close(c.normal.length(), 1.0));
}

#[test]
fn contact_agrees_with_the_signed_distance_everywhere() {
    // contact() skips the square root for points outside; it must still say exactly what the
    // signed distance says, on a lattice through both hemispheres, the cylinder and outside
    let c = cap();
    let mut inside = 0;
    for i in -12..=42 {
        for j in -12..=12 {
            for k in -12..=12 {
                let x = DVec3::new(i as f64, j as f64, k as f64) * 0.07 + DVec3::splat(0.013);
                let (sd, n, s, part) = c.signed_distance(x);
                match c.contact(x) {
                    Some(hit) => {
                        inside += 1;
                        assert!(sd < 0.0, "{x}");
                        assert_eq!((hit.depth, hit.normal, hit.s, hit.part), (-sd, n, s, part));
                    }
                    None => assert!(sd >= 0.0, "{x} at {sd}"),
                }
            }
        }
    }
    assert!(inside > 100, "{inside} lattice points inside");
}

#[test]
fn surface_velocity_interpolates_the_end_velocities() {
    let mut c = cap();
    c.vel_a = DVec3::new(0.0, 1.0, 0.0);
    c.vel_b = DVec3::new(0.0, 3.0, 0.0);
    let hit = c.contact(DVec3::new(1.5, 0.2, 0.0)).unwrap();
    assert!(vclose(hit.surface_velocity, DVec3::new(0.0, 2.5, 0.0)));
    let hit = c.contact(DVec3::new(2.2, 0.0, 0.0)).unwrap();
    assert!(vclose(hit.surface_velocity, c.vel_b));
}

/// Drops one point of mass `m` from 5 cm above the top of a horizontal capsule and lets it come
/// to rest: returns (final depth, deepest depth at any substep end, m g / k).
fn drop_on_capsule(integrator: Integrator, dt: f64) -> (f64, f64, f64) {
    let (m, k) = (0.01, 100.0);
    let capsule = Capsule::new(DVec3::new(-0.5, 0.0, 0.0), DVec3::new(0.5, 0.0, 0.0), 0.2);
    let mut c = Cloth::new();
    c.add_point(DVec3::new(0.1, 0.25, 0.0), m);
    let mut settings = SimSettings {
        integrator,
        dt,
        air_damping: 0.05,
        ..SimSettings::default()
    };
    settings.contact.stiffness = k;
    settings.contact.damping = 1.0;
    let mut s = Solver::new(settings, &c);
    let mut deepest = 0.0f64;
    for _ in 0..300 {
        let r = s.advance(&mut c, &[capsule], 0.01);
        assert!(r.finite);
        deepest = deepest.max(r.max_penetration_m);
    }
    let depth = max_penetration(&c, &[capsule], 0.0);
    (depth, deepest, m * 9.81 / k)
}

#[test]
fn dropped_point_rests_on_the_capsule_with_every_integrator() {
    for integrator in [Integrator::Euler, Integrator::FbEuler, Integrator::Rk4] {
        let (depth, deepest, mg_k) = drop_on_capsule(integrator, 2e-4);
        println!(
            "{integrator}: final depth {depth:.4e} m, deepest {deepest:.4e} m, m g / k {mg_k:.4e} m"
        );
        // at rest the penalty carries the weight: depth = m g / k
        assert!(
            depth <= mg_k * 1.01 + 1e-6,
            "{integrator}: rests {depth} m deep"
        );
        assert!(
            depth >= mg_k * 0.99,
            "{integrator}: not resting on the capsule ({depth} m)"
        );
        // and it never went through: the impact overshoot stays far below the radius
        assert!(deepest < 0.05, "{integrator}: went {deepest} m deep");
    }
}

/// Runs `drape-capsules` 32 x 12 for 2 s with `integrator` at `dt`: (deepest penetration at
/// any frame end, points within 1 cm of a capsule surface at the end).
fn drape(integrator: Integrator, dt: f64) -> (f64, usize) {
    let (mut cloth, mut settings, capsules) = scenes::drape_capsules(32, 12);
    settings.integrator = integrator;
    settings.dt = dt;
    let mut s = Solver::new(settings, &cloth);
    let mut deepest = 0.0f64;
    for _ in 0..120 {
        let r = s.advance(&mut cloth, &capsules, 1.0 / 60.0);
        assert!(r.finite, "{integrator}");
        deepest = deepest.max(r.max_penetration_m);
    }
    let touching = cloth
        .positions()
        .iter()
        .filter(|p| capsules.iter().any(|c| c.signed_distance(**p).0 < 0.01))
        .count();
    (deepest, touching)
}

#[test]
fn rk4_cloth_does_not_pass_through_the_capsules() {
    // The paper's RK4 skirt passed through the legs; ours re-evaluates contact at every stage
    // and behaves as FB Euler does. With the scene's penalty (1e4 N/m on 0.1 kg points hitting
    // at ~3 m/s) an impact goes v sqrt(m/k) ≈ 1-2 cm deep and is pushed back out.
    let radius = scenes::drape_capsules(32, 12).2[0].radius;
    let (rk4_deepest, rk4_touching) = drape(Integrator::Rk4, 1.0 / 960.0);
    let (fb_deepest, fb_touching) = drape(Integrator::FbEuler, 1.0 / 1920.0);
    println!(
        "drape 32x12, radius {radius:.4} m: rk4 deepest {rk4_deepest:.4e} m ({rk4_touching} touching), \
         fb-euler deepest {fb_deepest:.4e} m ({fb_touching} touching)"
    );
    assert!(
        rk4_touching > 0 && fb_touching > 0,
        "the cloth never reached the capsules"
    );
    assert!(rk4_deepest < 0.35 * radius, "rk4 went {rk4_deepest} m deep");
    assert!(
        rk4_deepest < 1.5 * fb_deepest + 1e-3,
        "rk4 {rk4_deepest} m vs fb-euler {fb_deepest} m"
    );
}

#[test]
fn friction_holds_a_point_on_a_tilted_capsule() {
    // A point resting on a capsule tilted by 10° slides off without friction and stays with μ = 0.5
    // (tan 10° = 0.18 < μ).
    let tilt = 10f64.to_radians();
    let axis = DVec3::new(tilt.cos(), tilt.sin(), 0.0);
    let capsule = Capsule::new(-axis, axis, 0.2);
    let start = axis.cross(DVec3::Z).normalize() * -0.199 + DVec3::ZERO;
    assert!(start.y > 0.0);
    let run = |mu: f64| {
        let mut c = Cloth::new();
        c.add_point(start, 0.01);
        let mut settings = SimSettings {
            integrator: Integrator::FbEuler,
            dt: 2e-4,
            air_damping: 0.01,
            ..SimSettings::default()
        };
        settings.contact.stiffness = 100.0;
        settings.contact.damping = 1.0;
        settings.contact.friction = mu;
        let mut s = Solver::new(settings, &c);
        s.advance(&mut c, &[capsule], 0.5);
        c.positions()[0]
    };
    let slid = run(0.0);
    let held = run(0.5);
    println!("start {start}, without friction {slid}, with {held}");
    assert!(
        (slid - start).length() > 0.05,
        "frictionless point did not slide"
    );
    assert!(
        (held - start).length() < 0.005,
        "point with friction slid to {held}"
    );
}
