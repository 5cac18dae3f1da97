//! The default avatar at every preset: looks up to the measurements, the committed files match
//! the generator, and the 13 capsules fit the lower body within the bounds.

use body_capsules::{
    Avatar, CAPSULE_NAMES, CapsuleSet, FitParams, LOWER_BODY_CAPSULES, LowerBody, Measurements,
    Preset, SKIN_OUTSIDE_M, fit_quality, generate, hull_perimeter,
};
use glam::Vec3;

/// Mean gap (m) the enclosing capsules leave over the lower body of each preset: 1 cm is the
/// goal; the full-figured body's waist band (a deep, nearly vertical wall that a lateral capsule
/// can only enclose with its round side) leaves 10.0 mm.
fn mean_gap_bound(p: Preset) -> f64 {
    match p {
        Preset::FullFigured => 0.011,
        _ => 0.010,
    }
}

#[test]
fn every_preset_is_enclosed_by_its_capsules_with_a_small_mean_gap() {
    let params = FitParams::default();
    for p in Preset::ALL {
        let avatar = Avatar::from_preset_asset(p).unwrap();
        let set = CapsuleSet::fit(&avatar, &params).unwrap();
        assert_eq!(set.capsules.len(), CAPSULE_NAMES.len());
        for (c, name) in set.capsules.iter().zip(CAPSULE_NAMES) {
            assert_eq!(c.name, name);
        }
        let q = fit_quality(&avatar, &set).unwrap();
        println!(
            "{}: mean gap {:.1} mm, max {:.1} mm, skin outside {:.2} mm, protrusion {:.1} mm \
             over {} vertices",
            p.name(),
            q.mean_m * 1e3,
            q.max_m * 1e3,
            q.max_poke_out_m * 1e3,
            q.max_protrusion_m * 1e3,
            q.vertices
        );
        assert!(q.vertices > 5000, "{} lower-body vertices", q.vertices);
        assert!(
            q.mean_m <= mean_gap_bound(p),
            "{}: mean {}",
            p.name(),
            q.mean_m
        );
        // Every skin vertex from the waist down, feet included, inside the capsules (to within
        // 2 mm, well inside the cloth's 5 mm contact margin).
        assert!(
            q.max_poke_out_m <= SKIN_OUTSIDE_M + 1e-9,
            "{}: skin {:.2} mm outside",
            p.name(),
            q.max_poke_out_m * 1e3
        );
        // Between the vertices too: the centroid of every lower-body skin triangle.
        let caps = set.rest();
        let lb = LowerBody::new(&avatar).unwrap();
        let mut lower = vec![false; avatar.mesh.len()];
        for &v in &lb.vertices_with_feet {
            lower[v] = true;
        }
        let mut worst = 0.0f64;
        for t in avatar.mesh.indices.chunks_exact(3) {
            if t.iter().all(|&v| lower[v as usize]) {
                let x = t
                    .iter()
                    .map(|&v| avatar.rest_positions[v as usize].as_dvec3())
                    .sum::<glam::DVec3>()
                    / 3.0;
                let sd = caps
                    .iter()
                    .map(|c| c.signed_distance(x).0)
                    .fold(f64::INFINITY, f64::min);
                worst = worst.max(sd);
            }
        }
        assert!(
            worst <= SKIN_OUTSIDE_M + 1e-9,
            "{}: a skin triangle {:.2} mm outside",
            p.name(),
            worst * 1e3
        );
        for c in &q.per_capsule[..LOWER_BODY_CAPSULES] {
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
    // +10 cm of girth is +1.6 cm of mean radius of the hip section. The capsules that enclose
    // the hips (waist and buttocks) share it: their mean radius grows, though one alone may
    // give some of its part to the others.
    let expected = 0.10 / std::f64::consts::TAU;
    let hip_radius = |s: &CapsuleSet| {
        ["waist", "left_buttock", "right_buttock"]
            .iter()
            .map(|n| s.get(n).unwrap().radius)
            .sum::<f64>()
            / 3.0
    };
    let grow = hip_radius(&b) - hip_radius(&a);
    println!(
        "hip capsules' mean radius: {:.1} -> {:.1} mm (+{:.1}, girth/2pi = {:.1})",
        hip_radius(&a) * 1e3,
        hip_radius(&b) * 1e3,
        grow * 1e3,
        expected * 1e3
    );
    assert!(
        grow > 0.2 * expected && grow < 2.0 * expected,
        "the hip capsules grew {grow}"
    );
    // The hip capsules' union also reaches further out sideways.
    let extent = |s: &CapsuleSet| {
        ["waist", "left_buttock"]
            .iter()
            .map(|n| {
                let c = s.get(n).unwrap();
                c.a_rest.x.max(c.b_rest.x) + c.radius
            })
            .fold(f64::NEG_INFINITY, f64::max)
    };
    // Half the hip width grows by up to 10 cm / (perimeter of the unit hip section) = 1.9 cm;
    // the enclosing capsules follow the outermost skin, 7 mm further out.
    let side_growth = extent(&b) - extent(&a);
    println!(
        "lateral reach of the hip capsules: +{:.1} mm",
        side_growth * 1e3
    );
    assert!(
        side_growth > 0.005 && side_growth < 0.04,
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

#[test]
fn the_legs_are_two_legs_skinned_each_to_its_own() {
    for p in Preset::ALL {
        let avatar = Avatar::from_preset_asset(p).unwrap();
        let sk = &avatar.skeleton;
        let chain = |side: &str| -> Vec<usize> {
            ["UpLeg", "Leg", "Foot", "ToeBase"]
                .iter()
                .map(|j| sk.find(&format!("mixamorig:{side}{j}")).unwrap())
                .collect()
        };
        let (left, right) = (chain("Left"), chain("Right"));
        let m = &avatar.mesh;
        let on =
            |v: usize, joints: &[usize]| joints.iter().map(|&j| m.weight_of(v, j)).sum::<f32>();
        let crotch = p.measurements().inseam as f32;
        let (mut leg_vertices, mut crossing, mut midline) = (0, 0, 0);
        for v in 0..m.len() {
            let (l, r) = (on(v, &left), on(v, &right));
            if l > 0.0 || r > 0.0 {
                leg_vertices += 1;
            }
            // No vertex carries weight of both legs (weights blend along a leg, never across).
            if l > 0.0 && r > 0.0 {
                crossing += 1;
            }
            // Below the crotch (and its 3 cm rounding into the thighs) no skin spans the gap
            // between the legs.
            let x = m.positions[v];
            if x.y < crotch - 0.04 && x.x.abs() < 0.004 {
                midline += 1;
            }
        }
        println!(
            "{}: {leg_vertices} leg vertices, {crossing} weighted to both legs, {midline} on the \
             mid-plane below the crotch",
            p.name()
        );
        assert!(leg_vertices > 3000, "{}", p.name());
        assert_eq!(crossing, 0, "{}", p.name());
        assert_eq!(midline, 0, "{}", p.name());
    }
}

/// Stretches of `inside` along `steps` samples (how many separate runs of `true`).
fn runs(steps: usize, inside: impl Fn(usize) -> bool) -> usize {
    (0..steps)
        .filter(|&i| inside(i) && (i == 0 || !inside(i - 1)))
        .count()
}

#[test]
fn hands_have_four_fingers_apart_and_a_thumb_and_feet_five_toes() {
    use body_capsules::SkinVolume;
    use glam::DVec3;
    for p in Preset::ALL {
        let avatar = Avatar::from_preset_asset(p).unwrap();
        let mut skin = SkinVolume::new(&avatar.mesh.indices);
        skin.update(&avatar.rest_positions);
        let pos: Vec<DVec3> = avatar.rest_positions.iter().map(|v| v.as_dvec3()).collect();
        let h = p.measurements().height;
        // The left hand hangs along d (the A pose, 45° below horizontal), palm towards the body.
        let d = DVec3::new(1.0, -1.0, 0.0).normalize();
        let hand: Vec<&DVec3> = pos.iter().filter(|x| x.x > 0.2 && x.y > 0.3 * h).collect();
        let tip = hand
            .iter()
            .map(|x| x.dot(d))
            .fold(f64::NEG_INFINITY, f64::max);
        // across the fingers a fifth of the hand length (0.105 h) short of the longest's tip
        let along = tip - 0.2 * 0.105 * h;
        let slab: Vec<&DVec3> = hand
            .iter()
            .copied()
            .filter(|x| (x.dot(d) - along).abs() < 0.003)
            .collect();
        let mid = slab.iter().map(|x| **x).sum::<DVec3>() / slab.len() as f64;
        let at = mid + d * (along - mid.dot(d));
        let line = |i: usize| at + DVec3::new(0.0, 0.0, -0.1 + 0.0005 * i as f64);
        let fingers = runs(400, |i| skin.contains(line(i)));
        // the thumb: a hand point well forward of the palm, nearer the wrist than the fingers
        let thumb = hand
            .iter()
            .filter(|x| (tip - x.dot(d)) > 0.45 * 0.105 * h)
            .map(|x| x.z)
            .fold(f64::NEG_INFINITY, f64::max);
        let fingers_front = slab.iter().map(|x| x.z).fold(f64::NEG_INFINITY, f64::max);
        // The left foot's toes: across them past the ball's end (84.5 % of heel to big toe's
        // tip), 6 mm up.
        let foot: Vec<&DVec3> = pos.iter().filter(|x| x.y < 0.02 && x.x > 0.0).collect();
        let heel = foot.iter().map(|x| x.z).fold(f64::INFINITY, f64::min);
        let toe_tip = foot.iter().map(|x| x.z).fold(f64::NEG_INFINITY, f64::max);
        let z = heel + 0.845 * (toe_tip - heel);
        let toes = runs(400, |i| {
            skin.contains(DVec3::new(0.0005 * i as f64, 0.006, z))
        });
        println!(
            "{}: {fingers} fingers across the hand, thumb {:.0} mm ahead of the fingers, {toes} \
             toes",
            p.name(),
            (thumb - fingers_front) * 1e3
        );
        assert_eq!(fingers, 4, "{}", p.name());
        assert!(thumb - fingers_front > 0.01, "{}", p.name());
        assert_eq!(toes, 5, "{}", p.name());
    }
}
