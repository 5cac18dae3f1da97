//! Accuracy and stability of the explicit integrators against analytic solutions and the
//! `sheet-swing` benchmark scene.

use cloth_core::{
    Capsule, Cloth, Integrator, PointState, SimSettings, Solver, SpringKind, SpringParams,
    all_finite, energy, max_stretch_ratio, scenes, total_forces,
};
use glam::DVec3;

/// One free mass `m` (kg) on one spring of constant `k` (N/m), rest length 1 m, to a pinned
/// anchor at the origin, no gravity or damping, released at rest stretched by `amp` (m).
fn oscillator(m: f64, k: f64, amp: f64, integrator: Integrator, dt: f64) -> (Cloth, Solver) {
    let mut c = Cloth::new();
    c.add_point(DVec3::ZERO, 1.0);
    c.add_point(DVec3::new(1.0 + amp, 0.0, 0.0), m);
    c.add_spring_with_rest(0, 1, SpringKind::Structural, SpringParams::new(k), 1.0);
    c.pin(0);
    let settings = SimSettings {
        integrator,
        dt,
        gravity: DVec3::ZERO,
        air_damping: 0.0,
        ..SimSettings::default()
    };
    let s = Solver::new(settings, &c);
    (c, s)
}

/// Error of the oscillator at time `t_end` against `x = 1 + A cos ωt`, in the state norm
/// `sqrt(Δx² + (Δv/ω)²)`, m.
fn oscillator_error(integrator: Integrator, dt: f64, t_end: f64) -> f64 {
    let (m, k, amp) = (1.0, 4.0 * std::f64::consts::PI.powi(2), 0.1);
    let w = (k / m).sqrt();
    let (mut c, mut s) = oscillator(m, k, amp, integrator, dt);
    let n = (t_end / dt).round() as usize;
    for _ in 0..n {
        s.step(&mut c, &[]);
    }
    let t = n as f64 * dt;
    let x = 1.0 + amp * (w * t).cos();
    let v = -amp * w * (w * t).sin();
    let dx = c.positions()[1] - DVec3::new(x, 0.0, 0.0);
    let dv = c.velocities()[1] - DVec3::new(v, 0.0, 0.0);
    (dx.length_squared() + (dv.length() / w).powi(2)).sqrt()
}

/// Least-squares slope of log(error) against log(dt).
fn fitted_order(integrator: Integrator, dts: &[f64], t_end: f64) -> f64 {
    let pts: Vec<(f64, f64)> = dts
        .iter()
        .map(|&dt| (dt.ln(), oscillator_error(integrator, dt, t_end).ln()))
        .collect();
    let n = pts.len() as f64;
    let mx = pts.iter().map(|p| p.0).sum::<f64>() / n;
    let my = pts.iter().map(|p| p.1).sum::<f64>() / n;
    let sxy: f64 = pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    let sxx: f64 = pts.iter().map(|p| (p.0 - mx).powi(2)).sum();
    sxy / sxx
}

#[test]
fn convergence_orders_match_theory() {
    // ω = 2π rad/s (period 1 s); horizon 1.3 s, off the turning points.
    let small = [4e-4, 2e-4, 1e-4, 5e-5];
    let euler = fitted_order(Integrator::Euler, &small, 1.3);
    let fb = fitted_order(Integrator::FbEuler, &small, 1.3);
    let rk4 = fitted_order(Integrator::Rk4, &[0.04, 0.02, 0.01, 0.005], 1.3);
    println!("fitted orders: euler {euler:.3}, fb-euler {fb:.3}, rk4 {rk4:.3}");
    assert!((euler - 1.0).abs() <= 0.3, "euler order {euler}");
    assert!((fb - 1.0).abs() <= 0.3, "fb-euler order {fb}");
    assert!((rk4 - 4.0).abs() <= 0.3, "rk4 order {rk4}");
}

/// Total energy of the oscillator after `periods` periods at `steps_per_period`, relative to
/// the start: (largest |E - E0| / E0 seen, final E / E0).
fn energy_history(integrator: Integrator, steps_per_period: usize, periods: usize) -> (f64, f64) {
    let (mut c, mut s) = oscillator(
        1.0,
        4.0 * std::f64::consts::PI.powi(2),
        0.1,
        integrator,
        1.0 / steps_per_period as f64,
    );
    let e0 = energy(&c, &s.settings).total_j;
    let mut worst = 0.0f64;
    for _ in 0..steps_per_period * periods {
        s.step(&mut c, &[]);
        worst = worst.max((energy(&c, &s.settings).total_j - e0).abs() / e0);
    }
    (worst, energy(&c, &s.settings).total_j / e0)
}

#[test]
fn undamped_oscillator_energy_behaviour() {
    // 100 periods at 100 steps per period (ω Δt = 0.063).
    let (_, euler_final) = energy_history(Integrator::Euler, 100, 100);
    let (fb_worst, fb_final) = energy_history(Integrator::FbEuler, 100, 100);
    let (rk4_worst, _) = energy_history(Integrator::Rk4, 100, 100);
    println!("euler E/E0 {euler_final:.3}, fb worst {fb_worst:.3e}, rk4 worst {rk4_worst:.3e}");
    // Explicit Euler multiplies the energy by 1 + (ωΔt)² every step: e^(1e4 · 0.0039) ≈ 5e16.
    assert!(
        euler_final > 1e10,
        "explicit Euler should gain energy, E/E0 = {euler_final}"
    );
    // Symplectic Euler: bounded oscillation of relative size about ωΔt/2.
    assert!(fb_worst < 0.05, "fb-euler energy error {fb_worst}");
    assert!((fb_final - 1.0).abs() < 0.05);
    // RK4 scales the amplitude by 1 - (ωΔt)^6/144 per step, the energy by 1 - (ωΔt)^6/72:
    // 8.5e-6 over 1e4 steps.
    assert!(rk4_worst < 1e-5, "rk4 energy drift {rk4_worst}");
}

#[test]
fn damped_pinned_sheet_settles_to_zero_net_force() {
    let (mut cloth, mut settings) = scenes::sheet_swing();
    for s in cloth.springs_mut() {
        s.damping = 0.02;
    }
    settings.integrator = Integrator::FbEuler;
    settings.dt = 1e-3;
    settings.air_damping = 0.01;
    let mut solver = Solver::new(settings, &cloth);
    solver.advance(&mut cloth, &[], 20.0);
    let forces = total_forces(&cloth, &settings, &[], solver.time());
    let weight = cloth.masses()[1] * 9.81;
    let worst = forces
        .iter()
        .zip(cloth.states())
        .filter(|(_, s)| **s == PointState::Free)
        .fold(0.0f64, |w, (f, _)| w.max(f.length()));
    println!("largest residual force {worst:.3e} N (point weight {weight:.3e} N)");
    assert!(worst < 1e-6 * weight, "residual force {worst} N");
    // it really hangs (the free corners dropped well below the pins)
    assert!(cloth.positions()[16 * 17].y < -0.5);
}

fn run_sheet(integrator: Integrator, dt: f64, seconds: f64) -> Cloth {
    let (mut cloth, mut settings) = scenes::sheet_swing();
    settings.integrator = integrator;
    settings.dt = dt;
    let mut solver = Solver::new(settings, &cloth);
    solver.advance(&mut cloth, &[], seconds);
    cloth
}

fn rms_distance(a: &Cloth, b: &Cloth) -> f64 {
    let sum: f64 = a
        .positions()
        .iter()
        .zip(b.positions())
        .map(|(p, q)| p.distance_squared(*q))
        .sum();
    (sum / a.len() as f64).sqrt()
}

#[test]
fn sheet_swing_rk4_converged_at_1e_4() {
    let a = run_sheet(Integrator::Rk4, 1e-4, 1.0);
    let b = run_sheet(Integrator::Rk4, 5e-5, 1.0);
    let rms = rms_distance(&a, &b);
    println!("sheet-swing rk4 1e-4 vs 5e-5: RMS {rms:.3e} m");
    assert!(rms < 1e-8, "RMS {rms} m");
    // and the sheet actually moved a lot
    assert!(a.positions()[16 * 17 + 8].y < -0.3);
}

#[test]
fn sheet_swing_euler_diverges_fb_euler_bounded() {
    let euler = run_sheet(Integrator::Euler, 1.0 / 600.0, 1.0);
    let euler_stretch = max_stretch_ratio(&euler);
    println!(
        "euler 1/600: finite {}, max stretch {euler_stretch:e}",
        all_finite(&euler)
    );
    assert!(
        !all_finite(&euler) || euler_stretch.is_nan() || euler_stretch > 10.0,
        "explicit Euler at 1/600 s stayed bounded"
    );

    let (c0, settings) = scenes::sheet_swing();
    let e0 = energy(&c0, &settings).total_j;
    let fb = run_sheet(Integrator::FbEuler, 1e-3, 1.0);
    let stretch = max_stretch_ratio(&fb);
    let e = energy(&fb, &settings).total_j;
    println!("fb-euler 1e-3: max stretch {stretch}, energy {e} J (start {e0} J)");
    assert!(all_finite(&fb));
    assert!(stretch < 1.5, "stretch {stretch}");
    assert!(e <= e0 + 1e-3, "energy grew: {e} > {e0}");
    // FB Euler at 1e-3 stays close to the converged answer
    let reference = run_sheet(Integrator::Rk4, 1e-4, 1.0);
    assert!(rms_distance(&fb, &reference) < 0.05);
}

#[test]
fn sheet_wind_pushes_the_sheet_along_x_and_z() {
    let (mut calm, s0) = scenes::sheet_swing();
    let (mut windy, s1) = scenes::sheet_wind();
    let mut a = Solver::new(s0, &calm);
    let mut b = Solver::new(s1, &windy);
    a.advance(&mut calm, &[], 0.3);
    b.advance(&mut windy, &[], 0.3);
    let d = windy.positions()[16 * 17 + 8] - calm.positions()[16 * 17 + 8];
    // the wind's impulse ∫ w dt over 0.3 s is positive: pushes toward +x and +z equally at first
    assert!(d.x > 1e-4 && d.z > 1e-4, "wind displacement {d}");
}

#[test]
fn pinned_points_never_move_and_attached_points_follow_their_targets() {
    let (mut cloth, settings, capsules) = scenes::drape_capsules(12, 6);
    cloth.attach(5);
    let target = cloth.positions()[5];
    let tv = DVec3::new(0.3, 0.1, -0.2);
    cloth.set_target(5, target, tv);
    let pinned: Vec<(usize, DVec3)> = (0..cloth.len())
        .filter(|&i| cloth.states()[i] == PointState::Pinned)
        .map(|i| (i, cloth.positions()[i]))
        .collect();
    for integrator in [Integrator::Euler, Integrator::FbEuler, Integrator::Rk4] {
        let mut c = cloth.clone();
        let mut s = Solver::new(
            SimSettings {
                integrator,
                ..settings
            },
            &c,
        );
        let frame = 1.0 / 60.0;
        let r = s.advance(&mut c, &capsules, frame);
        assert_eq!(r.substeps, 32);
        let tau = r.substeps as f64 * settings.dt;
        assert!(
            (c.positions()[5] - (target + tv * tau)).length() < 1e-12,
            "{integrator}"
        );
        assert_eq!(c.velocities()[5], tv);
        // next frame: the caller sets the new target; the point follows from there
        c.set_target(5, target + tv * frame, tv);
        s.advance(&mut c, &capsules, frame);
        assert!(
            (c.positions()[5] - (target + tv * 2.0 * frame)).length() < 1e-12,
            "{integrator}"
        );
        for &(i, p) in &pinned {
            assert_eq!(c.positions()[i], p);
            assert_eq!(c.velocities()[i], DVec3::ZERO);
        }
        assert!(c.positions()[12 * 5].y < 4.0, "free points fall");
    }
}

#[test]
fn same_inputs_give_bit_identical_outputs() {
    let (cloth, mut settings, mut capsules) = scenes::drape_capsules(16, 8);
    settings.wind.amplitude = 0.5;
    settings.air_damping = 0.01;
    settings.contact.friction = 0.4;
    settings.contact.margin = 0.01;
    for c in &mut capsules {
        c.vel_a = DVec3::new(0.2, 0.0, -0.1);
        c.vel_b = DVec3::new(0.25, 0.0, -0.1);
    }
    for integrator in [Integrator::Euler, Integrator::FbEuler, Integrator::Rk4] {
        let run = || {
            let mut c = cloth.clone();
            let mut s = Solver::new(
                SimSettings {
                    integrator,
                    ..settings
                },
                &c,
            );
            for _ in 0..20 {
                s.advance(&mut c, &capsules, 1.0 / 60.0);
            }
            c
        };
        let (a, b) = (run(), run());
        let bits = |c: &Cloth| -> Vec<u64> {
            c.positions()
                .iter()
                .chain(c.velocities())
                .flat_map(|v| v.to_array())
                .map(f64::to_bits)
                .collect()
        };
        assert_eq!(bits(&a), bits(&b), "{integrator} is not deterministic");
        assert!(all_finite(&a));
    }
}

#[test]
fn advance_moves_the_capsules_within_the_frame() {
    // A point at rest at x = 1 m; a capsule sweeping +x at 1 m/s from x = 0 (radius 0.5) reaches
    // it after 0.5 s: within one advance of 0.8 s, the point must have been pushed.
    let mut c = Cloth::new();
    c.add_point(DVec3::new(1.0, 0.5, 0.0), 0.01);
    let mut cap = Capsule::new(DVec3::ZERO, DVec3::Y, 0.5);
    cap.vel_a = DVec3::X;
    cap.vel_b = DVec3::X;
    let settings = SimSettings {
        gravity: DVec3::ZERO,
        dt: 1e-3,
        ..SimSettings::default()
    };
    let mut s = Solver::new(settings, &c);
    let r = s.advance(&mut c, &[cap], 0.8);
    assert_eq!(r.substeps, 800);
    assert!(
        c.positions()[0].x > 1.25,
        "point was not pushed: {}",
        c.positions()[0]
    );
    assert!((s.time() - 0.8).abs() < 1e-12);
}

#[test]
fn solver_force_views_agree_with_total_forces() {
    let (cloth, settings, capsules) = scenes::drape_capsules(10, 6);
    let mut s = Solver::new(settings, &cloth);
    let expect = total_forces(&cloth, &settings, &capsules, 0.0);
    let got = s.forces(&cloth, &capsules).to_vec();
    for i in 0..cloth.len() {
        if cloth.states()[i] == PointState::Free {
            assert_eq!(got[i], expect[i]);
        }
    }
    // at rest in the initial state the springs are at their rest lengths: no spring force
    let mut out = vec![DVec3::ZERO; cloth.len()];
    s.add_spring_forces(cloth.positions(), cloth.velocities(), &mut out);
    assert!(out.iter().all(|f| f.length() < 1e-9));
    assert_eq!(s.active_springs(), cloth.springs().len());
}

/// Error at `t_end` of a mass on a spring with air damping `-ρ v` against the analytic
/// underdamped solution, state norm as in [`oscillator_error`].
fn damped_oscillator_error(integrator: Integrator, dt: f64, t_end: f64) -> f64 {
    let (m, k, amp, rho) = (1.0, 4.0 * std::f64::consts::PI.powi(2), 0.1, 0.8);
    let (mut c, mut s) = oscillator(m, k, amp, integrator, dt);
    s.settings.air_damping = rho;
    let w0 = (k / m).sqrt();
    let gamma = rho / (2.0 * m);
    let wd = (w0 * w0 - gamma * gamma).sqrt();
    let n = (t_end / dt).round() as usize;
    for _ in 0..n {
        s.step(&mut c, &[]);
    }
    let t = n as f64 * dt;
    let e = (-gamma * t).exp();
    let x = amp * e * ((wd * t).cos() + gamma / wd * (wd * t).sin());
    let v = -amp * e * (w0 * w0 / wd) * (wd * t).sin();
    let dx = c.positions()[1].x - 1.0 - x;
    let dv = c.velocities()[1].x - v;
    (dx * dx + (dv / w0).powi(2)).sqrt()
}

#[test]
fn rk4_stays_fourth_order_with_damping() {
    // The paper's listing evaluates the damping of every stage with v(t), which would make it
    // first order here; ours stages the velocity.
    let dts = [0.04f64, 0.02, 0.01, 0.005];
    let pts: Vec<(f64, f64)> = dts
        .iter()
        .map(|&dt| {
            (
                dt.ln(),
                damped_oscillator_error(Integrator::Rk4, dt, 1.3).ln(),
            )
        })
        .collect();
    let n = pts.len() as f64;
    let mx = pts.iter().map(|p| p.0).sum::<f64>() / n;
    let my = pts.iter().map(|p| p.1).sum::<f64>() / n;
    let slope = pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum::<f64>()
        / pts.iter().map(|p| (p.0 - mx).powi(2)).sum::<f64>();
    println!("damped rk4 order {slope:.3}");
    assert!((slope - 4.0).abs() <= 0.3, "order {slope}");
}

#[test]
fn sheet_wind_rk4_converged_at_1e_4() {
    // The wind is evaluated at each stage's time: with it at the step's start time only, the
    // two runs would differ by ~1e-5 m.
    let run = |dt: f64| {
        let (mut cloth, mut settings) = scenes::sheet_wind();
        settings.dt = dt;
        let mut s = Solver::new(settings, &cloth);
        s.advance(&mut cloth, &[], 1.0);
        cloth
    };
    let rms = rms_distance(&run(1e-4), &run(5e-5));
    println!("sheet-wind rk4 1e-4 vs 5e-5: RMS {rms:.3e} m");
    assert!(rms < 1e-8, "RMS {rms} m");
}

#[test]
fn try_new_rejects_bad_cloths_and_settings() {
    let (mut cloth, settings) = scenes::sheet_swing();
    assert!(Solver::try_new(settings, &cloth).is_ok());
    let e = Solver::try_new(
        SimSettings {
            dt: -1.0,
            ..settings
        },
        &cloth,
    )
    .unwrap_err();
    assert!(e.to_string().contains("dt"), "{e}");
    cloth.springs_mut()[3].a = 10_000;
    let e = Solver::try_new(settings, &cloth).unwrap_err();
    assert!(e.to_string().contains("spring 3"), "{e}");
    // an invalid step size takes no step instead of looping
    let (mut cloth, settings) = scenes::sheet_swing();
    let mut s = Solver::new(
        SimSettings {
            dt: 0.0,
            ..settings
        },
        &cloth,
    );
    assert_eq!(s.advance(&mut cloth, &[], 1.0).substeps, 0);
}
