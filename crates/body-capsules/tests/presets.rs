//! The default avatar at every preset: looks up to the measurements, the committed files match
//! the generator, and the 13 capsules fit the lower body within the bounds.

use body_capsules::{
    Avatar, CapsuleSet, FitParams, Measurements, Preset, fit_quality, generate, hull_perimeter,
};
use glam::Vec3;

#[test]
fn every_preset_fits_within_one_cm_mean_three_cm_max_and_does_not_poke_out() {
    let params = FitParams::default();
    for p in Preset::ALL {
        let avatar = Avatar::from_preset_asset(p).unwrap();
        let set = CapsuleSet::fit(&avatar, &params).unwrap();
        assert_eq!(set.capsules.len(), 13);
        let q = fit_quality(&avatar, &set).unwrap();
        println!(
            "{}: mean {:.1} mm, max {:.1} mm, protrusion {:.1} mm over {} vertices",
            p.name(),
            q.mean_m * 1e3,
            q.max_m * 1e3,
            q.max_protrusion_m * 1e3,
            q.vertices
        );
        assert!(q.vertices > 5000, "{} lower-body vertices", q.vertices);
        assert!(q.mean_m <= 0.01, "{}: mean {}", p.name(), q.mean_m);
        assert!(q.max_m <= 0.03, "{}: max {}", p.name(), q.max_m);
        for c in &q.per_capsule {
            assert!(
                c.protrusion_m <= params.margin + 0.01,
                "{}: {} pokes out {:.1} mm",
                p.name(),
                c.name,
                c.protrusion_m * 1e3
            );
            assert!(c.vertices > 0, "{}: {} covers no vertex", p.name(), c.name);
        }
    }
}

#[test]
fn wider_hips_grow_the_hip_capsules() {
    let base = Preset::Average.measurements();
    let wide = Measurements {
        hip: base.hip + 0.10,
        ..base
    };
    let params = FitParams::default();
    let a = CapsuleSet::fit(&Avatar::from_measurements(&base).unwrap(), &params).unwrap();
    let b = CapsuleSet::fit(&Avatar::from_measurements(&wide).unwrap(), &params).unwrap();
    // +10 cm of girth is +1.6 cm of mean radius of the hip section.
    let expected = 0.10 / std::f64::consts::TAU;
    for name in ["left_buttock", "right_buttock"] {
        let (ra, rb) = (a.get(name).unwrap().radius, b.get(name).unwrap().radius);
        let grow = rb - ra;
        println!(
            "{name}: {:.1} -> {:.1} mm (+{:.1}, girth/2pi = {:.1})",
            ra * 1e3,
            rb * 1e3,
            grow * 1e3,
            expected * 1e3
        );
        assert!(
            grow > 0.4 * expected && grow < 2.0 * expected,
            "{name} grew {grow}"
        );
    }
    // The hip capsules' union also reaches further out sideways.
    let extent = |s: &CapsuleSet| {
        let c = s.get("left_buttock").unwrap();
        c.a_rest.x.max(c.b_rest.x) + c.radius
    };
    // Half the hip width grows by about 10 cm / (perimeter of the unit hip section) = 1.9 cm.
    let side_growth = extent(&b) - extent(&a);
    println!(
        "lateral reach of the hip capsules: +{:.1} mm",
        side_growth * 1e3
    );
    assert!(
        side_growth > 0.008 && side_growth < 0.04,
        "lateral reach grew {side_growth}"
    );
    // The calves did not change much (only the hip was changed).
    let (ca, cb) = (
        a.get("left_calf").unwrap().radius,
        b.get("left_calf").unwrap().radius,
    );
    assert!((ca - cb).abs() < 0.004, "calf {ca} vs {cb}");
}

/// Girth (m) of the mesh at height y: hull perimeter of the slice, torso only (|x| < x_max).
fn girth_at(positions: &[Vec3], indices: &[u32], y: f32, x_max: f32, x_side: Option<f32>) -> f64 {
    let mut pts = Vec::new();
    for t in indices.chunks_exact(3) {
        for e in 0..3 {
            let (p, q) = (positions[t[e] as usize], positions[t[(e + 1) % 3] as usize]);
            if (p.y - y) * (q.y - y) < 0.0 {
                let s = (y - p.y) / (q.y - p.y);
                let x = p + (q - p) * s;
                let keep = match x_side {
                    Some(side) => x.x * side > 0.0 && x.x.abs() < x_max,
                    None => x.x.abs() < x_max,
                };
                if keep {
                    pts.push((x.x as f64, x.z as f64));
                }
            }
        }
    }
    hull_perimeter(pts)
}

#[test]
fn girths_of_the_mesh_match_the_measurements() {
    for p in [Preset::Slim, Preset::FullFigured] {
        let m = p.measurements();
        let g = generate(&m);
        let hip_y = (m.inseam + 0.05 * m.height) as f32;
        let waist_y = (m.inseam + 0.295 * (m.height - m.inseam)) as f32;
        let hip = girth_at(&g.positions, &g.indices, hip_y, 0.35, None);
        let waist = girth_at(&g.positions, &g.indices, waist_y, 0.3, None);
        let knee = girth_at(
            &g.positions,
            &g.indices,
            (0.042 * m.height + (m.inseam - 0.042 * m.height) * 0.56) as f32,
            0.3,
            Some(1.0),
        );
        println!(
            "{}: hip {:.3}/{:.3} waist {:.3}/{:.3} knee {:.3}/{:.3}",
            p.name(),
            hip,
            m.hip,
            waist,
            m.waist,
            knee,
            m.knee
        );
        assert!((hip / m.hip - 1.0).abs() < 0.05, "hip {hip} vs {}", m.hip);
        assert!(
            (waist / m.waist - 1.0).abs() < 0.05,
            "waist {waist} vs {}",
            m.waist
        );
        assert!(
            (knee / m.knee - 1.0).abs() < 0.06,
            "knee {knee} vs {}",
            m.knee
        );
        // Feet on the floor, height as measured.
        let (lo, hi) = g
            .positions
            .iter()
            .fold((f32::MAX, f32::MIN), |(l, h), p| (l.min(p.y), h.max(p.y)));
        assert!(
            lo.abs() < 0.004 && (hi as f64 - m.height).abs() < 0.01,
            "y range {lo}..{hi}"
        );
    }
}

#[test]
fn committed_assets_match_the_generator_and_skin_weights_are_sound() {
    let p = Preset::Average;
    let committed = Avatar::from_preset_asset(p).unwrap();
    let fresh = Avatar::from_measurements(&p.measurements()).unwrap();
    assert_eq!(
        committed.mesh.len(),
        fresh.mesh.len(),
        "regenerate with `cargo run -p body-capsules --example generate_avatars`"
    );
    for (a, b) in committed.mesh.positions.iter().zip(&fresh.mesh.positions) {
        assert!((*a - *b).length() < 1e-5);
    }
    assert_eq!(committed.skeleton.len(), 22);
    assert!(committed.humanoid_roles().is_ok());
    for name in [
        "mixamorig:Hips",
        "mixamorig:LeftUpLeg",
        "mixamorig:RightToeBase",
        "mixamorig:LeftHand",
    ] {
        assert!(committed.skeleton.find(name).is_some(), "{name}");
    }
    let m = &committed.mesh;
    for v in 0..m.len() {
        let s: f32 = m.weights[v].iter().sum();
        assert!((s - 1.0).abs() < 1e-4);
        assert!((m.normals[v].length() - 1.0).abs() < 1e-3);
    }
    // Smooth across the knee: some vertices share UpLeg and Leg about equally.
    let up = committed.skeleton.find("mixamorig:LeftUpLeg").unwrap();
    let leg = committed.skeleton.find("mixamorig:LeftLeg").unwrap();
    let shared = (0..m.len())
        .filter(|&v| m.weight_of(v, up) > 0.3 && m.weight_of(v, leg) > 0.3)
        .count();
    assert!(shared > 20, "{shared} vertices blend thigh and shin");
    assert_eq!(
        committed.mesh.parts[0].material.base_colour,
        body_capsules::SKIN_COLOUR
    );
}
