//! The unconditionally stable integrators (backward Euler and XPBD): stability at a frame-sized
//! step for stiff fabrics, convergence, XPBD's compliance and hard contact.

use cloth_core::{
    Capsule, Cloth, Integrator, SimSettings, Solver, SpringKind, SpringParams, all_finite, energy,
    max_penetration, max_stretch_ratio, scenes,
};
use glam::DVec3;

/// `sheet-swing` with every spring constant multiplied by `scale`.
fn stiff_sheet(scale: f64, integrator: Integrator, dt: f64) -> (Cloth, Solver) {
    let (mut cloth, mut settings) = scenes::sheet_swing();
    cloth.scale_stiffness(scale);
    settings.integrator = integrator;
    settings.dt = dt;
    let solver = Solver::new(settings, &cloth);
    (cloth, solver)
}

/// Runs 10 s at Δt = 1/60 s and checks the stability criterion: finite, no spring past
/// 3x its rest length, and energy not growing: the energy over the last second is not above
/// the energy at 5 s (to 1 % of the sheet's energy scale `m g L` = 1.96 J) and never more than
/// 10 % of that scale above the start. (Energy is measured with the springs' `k`: while the
/// ×100 sheet first falls, XPBD's single colour-ordered sweep per substep leaves its springs
/// behind their force balance, which reads as up to ~0.14 J of transient elastic energy; it
/// is gone by the time the sheet hangs.)
fn assert_stable_at_frame_step(integrator: Integrator, scale: f64) {
    let dt = 1.0 / 60.0;
    let (mut cloth, mut solver) = stiff_sheet(scale, integrator, dt);
    let e0 = energy(&cloth, &solver.settings).total_j;
    let tol = 0.01 * cloth.total_mass() * 9.81 * 1.0;
    let mut e_max_late = f64::NEG_INFINITY;
    let mut e_half = f64::NAN;
    let mut worst_stretch = 0.0f64;
    let steps = 600;
    for k in 1..=steps {
        solver.step(&mut cloth, &[]);
        assert!(
            all_finite(&cloth),
            "{integrator} x{scale}: not finite at step {k}"
        );
        worst_stretch = worst_stretch.max(max_stretch_ratio(&cloth));
        let e = energy(&cloth, &solver.settings).total_j;
        assert!(
            e <= e0 + 10.0 * tol,
            "{integrator} x{scale}: energy {e} J above the start {e0} J at step {k}"
        );
        if k == steps / 2 {
            e_half = e;
        }
        if k > steps - 60 {
            assert!(
                e <= e_half + tol,
                "{integrator} x{scale}: energy grew from {e_half} to {e} J"
            );
            e_max_late = e_max_late.max(e);
        }
    }
    println!(
        "{integrator} x{scale}: start {e0:.4} J, at 5 s {e_half:.4} J, max over the last second {e_max_late:.4} J, stretch {worst_stretch:.3}"
    );
    assert!(
        worst_stretch < 3.0,
        "{integrator} x{scale}: a spring reached {worst_stretch} x rest"
    );
    // It really swung down: the sheet is not frozen at the start.
    assert!(
        cloth.positions()[17 * 16 + 8].y < -0.5,
        "{integrator} x{scale}: far edge did not fall"
    );
}

#[test]
fn implicit_euler_is_stable_on_sheet_swing_at_a_frame_step() {
    for scale in [1.0, 10.0, 100.0] {
        assert_stable_at_frame_step(Integrator::ImplicitEuler, scale);
    }
}

#[test]
fn xpbd_is_stable_on_sheet_swing_at_a_frame_step() {
    for scale in [1.0, 10.0, 100.0] {
        assert_stable_at_frame_step(Integrator::Xpbd, scale);
    }
}

/// RMS distance between two point sets, m.
fn rms(a: &[DVec3], b: &[DVec3]) -> f64 {
    (a.iter()
        .zip(b)
        .map(|(p, q)| p.distance_squared(*q))
        .sum::<f64>()
        / a.len() as f64)
        .sqrt()
}

fn sheet_at_one_second(
    integrator: Integrator,
    dt: f64,
    tune: impl Fn(&mut SimSettings),
) -> Vec<DVec3> {
    let (mut cloth, mut settings) = scenes::sheet_swing();
    settings.integrator = integrator;
    settings.dt = dt;
    tune(&mut settings);
    let mut solver = Solver::new(settings, &cloth);
    solver.advance(&mut cloth, &[], 1.0);
    cloth.positions().to_vec()
}

/// Least-squares slope of log(err) against log(dt).
fn slope(dts: &[f64], errs: &[f64]) -> f64 {
    let xs: Vec<f64> = dts.iter().map(|d| d.ln()).collect();
    let ys: Vec<f64> = errs.iter().map(|e| e.ln()).collect();
    let n = xs.len() as f64;
    let (mx, my) = (xs.iter().sum::<f64>() / n, ys.iter().sum::<f64>() / n);
    let num: f64 = xs.iter().zip(&ys).map(|(x, y)| (x - mx) * (y - my)).sum();
    let den: f64 = xs.iter().map(|x| (x - mx) * (x - mx)).sum();
    num / den
}

#[test]
fn implicit_euler_converges_to_the_reference_with_order_one() {
    let reference = sheet_at_one_second(Integrator::Rk4, 1e-4, |_| {});
    let dts = [1.0 / 500.0, 1.0 / 1000.0, 1.0 / 2000.0, 1.0 / 4000.0];
    let errs: Vec<f64> = dts
        .iter()
        .map(|&dt| {
            let p = sheet_at_one_second(Integrator::ImplicitEuler, dt, |s| {
                s.implicit.cg_tolerance = 1e-10;
                s.implicit.cg_max_iterations = 1000;
            });
            rms(&p, &reference)
        })
        .collect();
    for w in errs.windows(2) {
        assert!(w[1] < w[0], "error does not shrink with Δt: {errs:?}");
    }
    let order = slope(&dts, &errs);
    assert!(
        (order - 1.0).abs() < 0.3,
        "implicit Euler order {order}, errors {errs:?}"
    );
}

#[test]
fn xpbd_converges_with_order_one_too() {
    let reference = sheet_at_one_second(Integrator::Rk4, 1e-4, |_| {});
    let dts = [1.0 / 1000.0, 1.0 / 2000.0, 1.0 / 4000.0, 1.0 / 8000.0];
    let errs: Vec<f64> = dts
        .iter()
        .map(|&dt| {
            rms(
                &sheet_at_one_second(Integrator::Xpbd, dt, |_| {}),
                &reference,
            )
        })
        .collect();
    let order = slope(&dts, &errs);
    assert!(
        (order - 1.0).abs() < 0.35,
        "xpbd order {order}, errors {errs:?}"
    );
}

/// A mass `m` hanging on one spring `k` from a pinned anchor settles at the static extension
/// `m g / k` under XPBD, whatever Δt: compliance 1/k means the fabric's stiffness.
#[test]
fn xpbd_compliance_gives_the_static_extension_of_the_spring() {
    for (k, dt) in [
        (50.0, 1e-3),
        (50.0, 1.0 / 60.0),
        (5000.0, 1.0 / 600.0),
        (5.0, 1.0 / 120.0),
    ] {
        let m = 0.1;
        let mut c = Cloth::new();
        c.add_point(DVec3::ZERO, 1.0);
        c.add_point(DVec3::new(0.0, -0.5, 0.0), m);
        c.add_spring_with_rest(0, 1, SpringKind::Structural, SpringParams::new(k), 0.5);
        c.pin(0);
        let settings = SimSettings {
            integrator: Integrator::Xpbd,
            dt,
            air_damping: 0.5, // settle
            ..SimSettings::default()
        };
        let mut solver = Solver::new(settings, &c);
        solver.advance(&mut c, &[], 30.0);
        let ext = -c.positions()[1].y - 0.5;
        let expect = m * 9.81 / k;
        assert!(
            ((ext - expect) / expect).abs() < 0.02,
            "k {k} dt {dt}: extension {ext} m, expected {expect} m"
        );
    }
}

#[test]
fn xpbd_drop_on_capsules_leaves_no_point_inside_after_any_substep() {
    let (mut cloth, mut settings, capsules) = scenes::drape_capsules(32, 12);
    settings.integrator = Integrator::Xpbd;
    settings.dt = 1.0 / 600.0;
    let mut solver = Solver::new(settings, &cloth);
    let mut touched = false;
    for k in 0..1200 {
        solver.step(&mut cloth, &capsules);
        let p = max_penetration(&cloth, &capsules, settings.contact.margin);
        assert_eq!(
            p, 0.0,
            "a point is {p} m inside a capsule after substep {k}"
        );
        if !touched {
            touched = capsules.iter().any(|c| {
                cloth
                    .positions()
                    .iter()
                    .any(|x| c.signed_distance(*x).0 < 1e-6)
            });
        }
    }
    assert!(touched, "the sheet never reached the capsules");
    assert!(all_finite(&cloth));
}

#[test]
fn xpbd_keeps_points_out_of_a_moving_capsule_with_friction() {
    // A horizontal bar sweeps up through a hanging sheet: every substep ends with no point inside.
    let (mut cloth, mut settings) = scenes::sheet_swing();
    settings.integrator = Integrator::Xpbd;
    settings.dt = 1.0 / 480.0;
    settings.contact.friction = 0.4;
    settings.contact.margin = 0.01;
    let v = DVec3::new(0.0, 0.8, 0.0);
    let mut bar = Capsule::new(
        DVec3::new(-0.5, -1.2, 0.5),
        DVec3::new(1.5, -1.2, 0.5),
        0.08,
    );
    bar.vel_a = v;
    bar.vel_b = v;
    let mut solver = Solver::new(settings, &cloth);
    for frame in 0..120 {
        let caps = [bar.advanced(frame as f64 / 60.0)];
        let report = solver.advance(&mut cloth, &caps, 1.0 / 60.0);
        assert!(report.finite);
        assert_eq!(report.max_penetration_m, 0.0, "frame {frame}");
    }
}

#[test]
fn implicit_euler_holds_attached_points_on_their_moving_targets() {
    let (mut cloth, mut settings, capsules) = scenes::pau_tube(48, 16, 0.03);
    settings.integrator = Integrator::ImplicitEuler;
    settings.dt = 1.0 / 120.0;
    let mut solver = Solver::new(settings, &cloth);
    let cols = 48;
    let vel = DVec3::new(0.2, 0.0, 0.0);
    let fresh = scenes::pau_tube(48, 16, 0.03).0;
    for frame in 0..30 {
        let t = frame as f64 / 60.0;
        for i in 0..cols {
            cloth.set_target(i as u32, fresh.positions()[i] + vel * t, vel);
        }
        let r = solver.advance(&mut cloth, &capsules, 1.0 / 60.0);
        assert!(r.finite);
    }
    for i in 0..cols {
        let expect = fresh.positions()[i] + vel * 0.5;
        assert!(
            cloth.positions()[i].distance(expect) < 1e-12,
            "waist point {i} off its target"
        );
    }
    // the free rows were dragged along
    let mean_x: f64 = cloth.positions()[cols * 8..cols * 9]
        .iter()
        .map(|p| p.x)
        .sum::<f64>()
        / cols as f64;
    assert!(
        mean_x > 0.02,
        "mid rows did not follow the waist: mean x {mean_x}"
    );
}
