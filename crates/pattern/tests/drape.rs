//! A sheet of one fabric hung between two bars (a hammock) sags the same at two mesh
//! resolutions: the fabric-to-spring mapping follows the spacing.

use cloth_core::{Integrator, SimSettings, Solver};
use glam::DVec3;
use pattern::{Fabric, fabric_sheet};

/// Sag (m) of the middle of a `span` × `width` sheet pinned along its two short edges, after
/// settling under gravity, at point spacing `h`.
fn hammock_sag(fabric: &Fabric, span: f64, width: f64, h: f64) -> f64 {
    let (mut cloth, nu, nv) = fabric_sheet(fabric, DVec3::ZERO, DVec3::X, DVec3::Z, span, width, h);
    for j in 0..nv {
        cloth.pin((j * nu) as u32);
        cloth.pin((j * nu + nu - 1) as u32);
    }
    let du = span / (nu - 1) as f64;
    let point_mass = fabric.areal_density_kg_m2 * du * du;
    // explicit step well inside the stability limit 2/ω, ω ≈ 2 √(2 E / (ρ h²))
    let dt = 0.4 * du * (fabric.areal_density_kg_m2 / (2.0 * fabric.stretch_n_per_m)).sqrt();
    let settings = SimSettings {
        integrator: Integrator::FbEuler,
        dt,
        // air damping proportional to the point mass: the same decay rate (40 /s) at any spacing
        air_damping: 40.0 * point_mass,
        ..SimSettings::default()
    };
    let mut solver = Solver::new(settings, &cloth);
    let report = solver.advance(&mut cloth, &[], 0.6);
    assert!(report.finite);
    let mid = (nv / 2) * nu + nu / 2;
    assert!(
        (cloth.positions()[mid].x - span / 2.0).abs() < 1e-9,
        "odd point counts put a point mid-span"
    );
    let v = cloth
        .velocities()
        .iter()
        .map(|v| v.length())
        .fold(0.0, f64::max);
    assert!(v < 2e-3, "not settled: {v} m/s");
    -cloth.positions()[mid].y
}

#[test]
fn hammock_sag_agrees_at_two_resolutions() {
    for fabric in [Fabric::poly_cotton_broadcloth(), Fabric::chiffon()] {
        let coarse = hammock_sag(&fabric, 0.4, 0.2, 0.025);
        let fine = hammock_sag(&fabric, 0.4, 0.2, 0.0125);
        // membrane theory: δ = (3 w S⁴ / (64 E))^(1/3) for a weight w per area
        let w = fabric.areal_density_kg_m2 * 9.81;
        let theory = (3.0 * w * 0.4f64.powi(4) / (64.0 * fabric.stretch_n_per_m)).cbrt();
        eprintln!(
            "{}: sag {coarse:.5} m at 2.5 cm, {fine:.5} m at 1.25 cm, theory {theory:.5} m",
            fabric.name
        );
        assert!((coarse / fine - 1.0).abs() < 0.05, "{coarse} vs {fine}");
        assert!(
            (fine / theory - 1.0).abs() < 0.15,
            "{fine} vs membrane theory {theory}"
        );
    }
}

/// Tip droop (m) of a strip clamped along its first 5 mm and overhanging `overhang` m
/// horizontally, at point spacing `h`: bending-dominated (the overhang is about 2.4 bending
/// lengths). Measured: 36.8 mm at 5 mm spacing, 38.4 mm at 2.5 mm (4.2 %); a shorter, stiffer
/// 3 cm overhang differs by 12 % (19.1 vs 21.7 mm), see docs/pattern.md.
fn cantilever_droop(fabric: &Fabric, overhang: f64, h: f64) -> f64 {
    let clamp = 0.005;
    let (mut cloth, nu, nv) = fabric_sheet(
        fabric,
        DVec3::ZERO,
        DVec3::X,
        DVec3::Z,
        clamp + overhang,
        0.02,
        h,
    );
    for j in 0..nv {
        for i in 0..nu {
            if cloth.positions()[j * nu + i].x <= clamp + 1e-9 {
                cloth.pin((j * nu + i) as u32);
            }
        }
    }
    let du = (clamp + overhang) / (nu - 1) as f64;
    let point_mass = fabric.areal_density_kg_m2 * du * du;
    let dt = 0.4 * du * (fabric.areal_density_kg_m2 / (2.0 * fabric.stretch_n_per_m)).sqrt();
    let settings = SimSettings {
        integrator: Integrator::FbEuler,
        dt,
        air_damping: 30.0 * point_mass,
        ..SimSettings::default()
    };
    let mut solver = Solver::new(settings, &cloth);
    assert!(solver.advance(&mut cloth, &[], 0.5).finite);
    let tips: Vec<f64> = (0..nv)
        .map(|j| -cloth.positions()[j * nu + nu - 1].y)
        .collect();
    tips.iter().sum::<f64>() / nv as f64
}

#[test]
fn cantilever_droop_agrees_at_two_resolutions() {
    let fabric = Fabric::poly_cotton_broadcloth().softened(3000.0);
    let c = fabric.bending_length_m();
    let coarse = cantilever_droop(&fabric, 0.045, 0.005);
    let fine = cantilever_droop(&fabric, 0.045, 0.0025);
    eprintln!("bending length {c:.4} m; droop {coarse:.5} m at 5 mm, {fine:.5} m at 2.5 mm");
    assert!(
        coarse > 0.2 * 0.045 && coarse < 0.95 * 0.045,
        "droops but does not hang straight down: {coarse}"
    );
    assert!((coarse / fine - 1.0).abs() < 0.05, "{coarse} vs {fine}");
}
