//! The cloth built from a design: counts, springs, mass, UVs, rings, and that it hangs.

use cloth_core::{Integrator, PointState, SimSettings, Solver, SpringKind};
use glam::{DMat4, DVec3};
use pattern::inches;
use pattern::{
    Fabric, HemTier, MeshResolution, PauDesign, PrintSpec, RowScratch, WaistBody, build_cloth,
    render_print,
};

fn res(h: f64, sub: u32) -> MeshResolution {
    MeshResolution {
        spacing_m: h,
        render_subdivisions: sub,
    }
}

#[test]
fn counts_and_springs() {
    let d = PauDesign::default();
    let body = WaistBody::default();
    let m = build_cloth(&d, &d.fabric, &body, res(0.025, 1)).unwrap();
    let n = m.columns;
    assert_eq!(n, 146, "3.6576 m / 2.5 cm rounded to even");
    let nr = m.ring_count();
    assert_eq!(m.cloth.len(), n * nr);
    // rings at most 2.5 cm apart, every stitched row is a ring
    for w in m.ring_below_fold_m.windows(2) {
        assert!(w[1] - w[0] <= 0.025 + 1e-12 && w[1] > w[0]);
    }
    let layout = d.layout(&body.measurements).unwrap();
    for r in &layout.rows {
        assert!(
            m.ring_below_fold_m
                .iter()
                .any(|v| (v - r.below_fold_m).abs() < 1e-12)
        );
    }
    assert!((m.ring_below_fold_m[nr - 1] - (layout.main_visible_m)).abs() < 1e-12);
    assert_eq!(
        m.cloth.spring_count(SpringKind::Structural),
        n * nr + n * (nr - 1)
    );
    assert_eq!(m.cloth.spring_count(SpringKind::Shear), 2 * n * (nr - 1));
    assert_eq!(
        m.cloth.spring_count(SpringKind::Bending),
        n * nr + n * (nr - 2)
    );
    assert_eq!(m.triangles.len(), 2 * n * (nr - 1));
    m.cloth.validate().unwrap();
    // the seam is closed: a structural spring joins the last column to the first
    assert!(
        m.cloth
            .springs()
            .iter()
            .any(|s| s.a == (n - 1) as u32 && s.b == 0)
    );
    // rest lengths come from the flat fabric (circumference / columns), not the gathered ring
    let s0 = m.cloth.springs()[0];
    assert!((s0.rest_length - d.fabric_length_m / n as f64).abs() < 1e-12);
    // six rows attached, everything else free
    let attached = m
        .cloth
        .states()
        .iter()
        .filter(|s| **s == PointState::Attached)
        .count();
    assert_eq!(attached, 6 * n);
    assert_eq!(m.rows.len(), 6);
    // render mesh: 2× finer, seam column duplicated
    let r2 = build_cloth(&d, &d.fabric, &body, res(0.025, 2)).unwrap();
    assert_eq!(r2.render.uvs_cm.len(), (2 * n + 1) * (2 * (nr - 1) + 1));
    assert_eq!(r2.render.triangles.len(), 2 * 2 * n * 2 * (nr - 1));
    for s in &r2.render.sources {
        let w: f32 = s.iter().map(|x| x.1).sum();
        assert!((w - 1.0).abs() < 1e-6);
    }
    // at the sim points the render vertices coincide with them
    let pos = r2.render.positions(&r2.cloth);
    assert!(
        (pos[2 * (2 * n + 1) + 4].as_dvec3() - r2.cloth.positions()[r2.index(2, 1) as usize])
            .length()
            < 1e-6
    );
}

#[test]
fn total_mass_is_area_times_density() {
    let body = WaistBody::default();
    for (layers, tiers) in [
        (1, vec![]),
        (
            2,
            vec![HemTier {
                depth_m: 0.15,
                fullness: 1.5,
            }],
        ),
    ] {
        let d = PauDesign {
            layers,
            hem_tiers: tiers,
            fabric: Fabric::quilting_cotton(),
            ..PauDesign::default()
        };
        let l = d.layout(&body.measurements).unwrap();
        let m = build_cloth(&d, &d.fabric, &body, res(0.03, 1)).unwrap();
        // single layer from fold to hem, plus the fold-down, plus the hem allowance folded up
        let mut area = d.fabric_length_m * (l.main_visible_m + l.fold_depth_m);
        let mut last_circ = d.fabric_length_m;
        for t in &l.tiers {
            area += t.circumference_m * t.depth_m;
            last_circ = t.circumference_m;
        }
        area += last_circ * d.hem_allowance_m;
        let expect = area * layers as f64 * d.fabric.areal_density_kg_m2;
        let got = m.cloth.total_mass();
        assert!((got / expect - 1.0).abs() < 1e-9, "{got} vs {expect}");
        assert!(
            got > 0.1 && got < 2.0,
            "a pa'u weighs a few hundred grams: {got} kg"
        );
    }
}

#[test]
fn uvs_are_fabric_centimetres() {
    let d = PauDesign::default();
    let body = WaistBody::default();
    let m = build_cloth(&d, &d.fabric, &body, res(0.02, 3)).unwrap();
    // every structural spring (except across the seam) spans its rest length in UV cm
    for (s, k) in m.cloth.springs().iter().zip(m.cloth.spring_kinds()) {
        if *k != SpringKind::Structural
            || (s.b as usize % m.columns == 0 && s.a as usize % m.columns != 0)
        {
            continue;
        }
        let (a, b) = (m.uvs_cm[s.a as usize], m.uvs_cm[s.b as usize]);
        let d_cm = ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt();
        assert!((d_cm - s.rest_length * 100.0).abs() < 1e-9);
    }
    // render mesh spans the whole panel: u to the fabric length at the duplicated seam column
    let umax = m.render.uvs_cm.iter().map(|uv| uv[0]).fold(0.0, f64::max);
    assert!((umax - d.fabric_length_m * 100.0).abs() < 1e-9);
    let vmax = m.render.uvs_cm.iter().map(|uv| uv[1]).fold(0.0, f64::max);
    let l = d.layout(&body.measurements).unwrap();
    assert!((vmax - l.main_visible_m * 100.0).abs() < 1e-9);
    // a 20 cm hibiscus repeat: 365.76 cm of fabric is 18.288 repeats around the skirt
    let tex = render_print(&PrintSpec::default(), 4.0).unwrap();
    let s = tex.tex_coord([umax, 0.0])[0];
    assert!((s - 18.288).abs() < 1e-4);
    // the same fabric point maps to the same texture coordinate at another mesh resolution
    let coarse = build_cloth(&d, &d.fabric, &body, res(0.04, 1)).unwrap();
    let a = m.uvs_cm[m.index(m.columns / 2, m.ring_count() - 1) as usize];
    let b = coarse.uvs_cm[coarse.index(coarse.columns / 2, coarse.ring_count() - 1) as usize];
    assert!((a[0] - b[0]).abs() < 1e-9 && (a[1] - b[1]).abs() < 1e-9);
}

#[test]
fn row_points_sit_on_the_waist_ring_at_rest_pleated_to_the_flat_length() {
    let d = PauDesign::default();
    let body = WaistBody::default();
    let l = d.layout(&body.measurements).unwrap();
    let m = build_cloth(&d, &d.fabric, &body, res(0.02, 1)).unwrap();
    for (ring, row) in m.rows.iter().zip(&l.rows) {
        assert_eq!(ring.row, row.index);
        assert_eq!(ring.elastic, row.elastic);
        let pts: Vec<DVec3> = ring
            .points
            .iter()
            .map(|&i| m.cloth.positions()[i as usize])
            .collect();
        let ts = ring.ellipse.equal_arc_parameters(pts.len());
        let (du, chord) = (
            d.fabric_length_m / pts.len() as f64,
            row.worn_circumference_m / pts.len() as f64,
        );
        let depth = (du * du - chord * chord).sqrt();
        for (i, p) in pts.iter().enumerate() {
            assert!((p.y - row.height_m).abs() < 1e-12);
            // odd columns on the worn ring, even ones a pleat's depth out along its normal
            let base = ring.ellipse.point(ts[i]);
            let out = if i % 2 == 0 { depth } else { 0.0 };
            let expect = base + ring.ellipse.normal(ts[i]) * out;
            assert!((*p - expect).length() < 1e-9, "column {i}");
        }
        // the pleats hold the flat fabric's length (to half a percent: on the curved ring a
        // normal is not quite square to the chord); their inner points the worn circumference
        let perimeter: f64 = (0..pts.len())
            .map(|i| pts[i].distance(pts[(i + 1) % pts.len()]))
            .sum();
        assert!(
            (perimeter / d.fabric_length_m - 1.0).abs() < 5e-3,
            "{perimeter} against {}",
            d.fabric_length_m
        );
        let inner: f64 = (0..pts.len())
            .step_by(2)
            .map(|i| pts[i + 1].distance(pts[(i + 3) % pts.len()]))
            .sum();
        assert!(
            (inner / row.worn_circumference_m - 1.0).abs() < 1e-3,
            "{inner}"
        );
        if let Some(e) = row.elastic_length_m {
            // rows at the waist are gathered to the elastic length
            if row.height_m >= body.measurements.waist_height_m - 1e-9
                || e >= body.measurements.circumference_at(row.height_m)
            {
                assert!((row.worn_circumference_m - e).abs() < 1e-12);
            }
        }
        for &i in &ring.points {
            assert_eq!(m.cloth.states()[i as usize], PointState::Attached);
        }
    }
    // targets: at rest they are the points; moved with the hips they move rigidly
    let rest = body.rest_hips();
    for (i, t) in m.targets(rest) {
        assert!((t - m.cloth.positions()[i as usize]).length() < 1e-12);
    }
    let moved = DMat4::from_translation(body.hips_origin + DVec3::new(0.05, 0.0, 0.0))
        * DMat4::from_rotation_y(0.3);
    let mut cloth = m.cloth.clone();
    // no capsules: the targets just follow the hips
    m.set_targets(
        &mut cloth,
        [(rest, &[]), (moved, &[])],
        0.0,
        0.1,
        &mut RowScratch::default(),
    );
    let (i, _) = m.targets(rest).next().unwrap();
    let expect = moved.transform_point3(m.rows[0].local_targets[0]);
    assert!(
        ((cloth.target_positions()[i as usize] + cloth.target_velocities()[i as usize] * 0.1)
            - expect)
            .length()
            < 1e-12
    );
}

#[test]
fn the_skirt_hangs_from_its_rows() {
    // Softened broadcloth so that a plain explicit step runs quickly; 0.3 s of hanging.
    let d = PauDesign {
        fabric: Fabric::poly_cotton_broadcloth().softened(1500.0),
        ..PauDesign::default()
    };
    let body = WaistBody::default();
    let l = d.layout(&body.measurements).unwrap();
    let mut m = build_cloth(&d, &d.fabric, &body, res(0.045, 1)).unwrap();
    let settings = SimSettings {
        integrator: Integrator::FbEuler,
        dt: 2.0e-5,
        air_damping: 2.0e-3,
        ..SimSettings::default()
    };
    let mut solver = Solver::new(settings, &m.cloth);
    for _ in 0..18 {
        let r = solver.advance(&mut m.cloth, &[], 1.0 / 60.0);
        assert!(r.finite);
    }
    // the hem stays within a few cm of its finished height, and the rows where they were held
    let last = m.ring_count() - 1;
    let hem_y: f64 = (0..m.columns)
        .map(|i| m.cloth.positions()[m.index(i, last) as usize].y)
        .sum::<f64>()
        / m.columns as f64;
    assert!(
        (hem_y - l.hem_height_m).abs() < 0.05,
        "hem at {hem_y}, designed {}",
        l.hem_height_m
    );
    for ring in &m.rows {
        for (&i, &t) in ring.points.iter().zip(&ring.local_targets) {
            assert!((m.cloth.positions()[i as usize] - (t + body.hips_origin)).length() < 1e-9);
        }
    }
    // gathered: below the waistband the skirt is much narrower than the flat fabric
    let j = m.rows.last().unwrap().mesh_ring + 2;
    let ring: Vec<DVec3> = (0..m.columns)
        .map(|i| m.cloth.positions()[m.index(i, j) as usize])
        .collect();
    let radius = ring
        .iter()
        .map(|p| (p.x * p.x + p.z * p.z).sqrt())
        .sum::<f64>()
        / ring.len() as f64;
    assert!(
        2.0 * std::f64::consts::PI * radius < 0.6 * d.fabric_length_m,
        "radius {radius}"
    );
    let _ = inches(1.0);
}

#[test]
fn the_gathered_waistband_starts_unstrained() {
    // Rows and the rings between them are pleated alike, so the waistband's structural springs
    // start within 5 % of their rest length and its shear springs within 20 % (15 % measured; rows of
    // different worn girths have pleats of different depths, which tilts the cells a little).
    // The old flat rows held their own springs at a fifth of their rest length, and once the
    // dance began the springs to the next ring stretched 2.5x. Bending springs across a pleat
    // are compressed: that is the fold's resistance.
    let d = PauDesign::default();
    let body = WaistBody::default();
    let m = build_cloth(&d, &d.fabric, &body, res(0.02, 1)).unwrap();
    let last_row = m.rows.last().unwrap().mesh_ring;
    let ring_of = |p: u32| p as usize / m.columns;
    let (mut structural, mut shear) = (0usize, 0usize);
    for (s, kind) in m.cloth.springs().iter().zip(m.cloth.spring_kinds()) {
        if ring_of(s.a).max(ring_of(s.b)) > last_row {
            continue;
        }
        let strain = m.cloth.positions()[s.a as usize].distance(m.cloth.positions()[s.b as usize])
            / s.rest_length
            - 1.0;
        let limit = match kind {
            SpringKind::Structural => {
                structural += 1;
                0.05
            }
            SpringKind::Shear => {
                shear += 1;
                0.20
            }
            SpringKind::Bending => continue,
        };
        assert!(
            strain.abs() < limit,
            "{kind:?} spring {}-{} (rings {}-{}) strained {strain:.3}",
            s.a,
            s.b,
            ring_of(s.a),
            ring_of(s.b),
        );
    }
    assert!(structural > 10 * m.columns && shear > 10 * m.columns);
}
