//! A sheet of one fabric hung between two bars (a hammock) sags the same at two mesh
//! resolutions: the fabric-to-spring mapping follows the spacing.

use cloth_core::{Integrator, SimSettings, Solver};
use glam::DVec3;
use pattern::{fabric_sheet, Fabric};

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
    assert!((cloth.pos[mid].x - span / 2.0).abs() < 1e-9, "odd point counts put a point mid-span");
    let v = cloth.vel.iter().map(|v| v.length()).fold(0.0, f64::max);
    assert!(v < 2e-3, "not settled: {v} m/s");
    -cloth.pos[mid].y
}

#[test]
fn hammock_sag_agrees_at_two_resolutions() {
    for fabric in [Fabric::poly_cotton_broadcloth(), Fabric::chiffon()] {
        let coarse = hammock_sag(&fabric, 0.4, 0.2, 0.025);
        let fine = hammock_sag(&fabric, 0.4, 0.2, 0.0125);
        // membrane theory: δ = (3 w S⁴ / (64 E))^(1/3) for a weight w per area
        let w = fabric.areal_density_kg_m2 * 9.81;
        let theory = (3.0 * w * 0.4f64.powi(4) / (64.0 * fabric.stretch_n_per_m)).cbrt();
        eprintln!("{}: sag {coarse:.5} m at 2.5 cm, {fine:.5} m at 1.25 cm, theory {theory:.5} m", fabric.name);
        assert!((coarse / fine - 1.0).abs() < 0.05, "{coarse} vs {fine}");
        assert!((fine / theory - 1.0).abs() < 0.15, "{fine} vs membrane theory {theory}");
    }
}
