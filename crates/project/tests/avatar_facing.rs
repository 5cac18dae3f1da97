//! Any avatar faces the Front view (+Z) in the scene, whichever way it was modelled: the
//! facing comes from its hips and feet (`anim::RoleMap::facing`) and the scene turns it
//! (`project::face_front`). CesiumMan (of the shared samples) is modelled facing +X.

use body_capsules::Avatar;
use glam::{Mat4, Vec3};
use std::path::Path;

fn faces_front(a: &Avatar) -> Vec3 {
    a.humanoid_roles().unwrap().facing(&a.skeleton)
}

#[test]
fn an_avatar_modelled_facing_sideways_is_turned_to_the_front() {
    let front = Avatar::default_avatar().unwrap();
    assert!(faces_front(&front).abs_diff_eq(Vec3::Z, 1e-6));
    let mut same = front.clone();
    assert_eq!(
        project::face_front(&mut same),
        0.0,
        "already facing the front"
    );
    assert_eq!(same.rest_positions, front.rest_positions);
    for angle in [std::f32::consts::FRAC_PI_2, std::f32::consts::PI, -0.5] {
        // The same avatar modelled facing another way: its skeleton and its rest skin turned.
        let m = Mat4::from_rotation_y(angle);
        let mut a = front.clone();
        a.skeleton.transform_roots(m);
        for p in &mut a.rest_positions {
            *p = m.transform_point3(*p);
        }
        for n in &mut a.rest_normals {
            *n = m.transform_vector3(*n);
        }
        let f = faces_front(&a);
        assert!(
            f.abs_diff_eq(m.transform_vector3(Vec3::Z), 1e-5),
            "{angle}: {f}"
        );
        let turn = project::face_front(&mut a);
        assert!(
            (turn + angle)
                .rem_euclid(std::f32::consts::TAU)
                .min(std::f32::consts::TAU - (turn + angle).rem_euclid(std::f32::consts::TAU))
                < 1e-5,
            "turned {turn} for {angle}"
        );
        assert!(faces_front(&a).abs_diff_eq(Vec3::Z, 1e-5));
        // Turned about the feet: the same skin where it was, up to rounding.
        let worst = a
            .rest_positions
            .iter()
            .zip(&front.rest_positions)
            .map(|(p, q)| (*p - *q).length())
            .fold(0.0f32, f32::max);
        assert!(worst < 1e-4, "{angle}: skin moved {worst} m");
    }
}

#[test]
fn cesium_man_faces_the_front_view() {
    let Some(file) = shared_samples::gltf_sample("CesiumMan/CesiumMan.glb") else {
        return;
    };
    let modelled = Avatar::load(&file).unwrap();
    let mut a = modelled.clone();
    let before = faces_front(&a);
    println!("CesiumMan modelled facing {before}");
    assert!(
        before.abs_diff_eq(Vec3::X, 0.05),
        "modelled facing {before}"
    );
    let turn = project::face_front(&mut a);
    assert!((turn + std::f32::consts::FRAC_PI_2).abs() < 0.05, "{turn}");
    assert!(faces_front(&a).abs_diff_eq(Vec3::Z, 1e-5));
    // The skin went round with the skeleton: the footprint (the mesh's lowest 3 cm) that was
    // long along x is now long along z.
    let footprint = |a: &Avatar| {
        let floor = a
            .rest_positions
            .iter()
            .map(|p| p.y)
            .fold(f32::INFINITY, f32::min);
        let low = a.rest_positions.iter().filter(|p| p.y < floor + 0.03);
        let (lo, hi) = low.fold((Vec3::INFINITY, Vec3::NEG_INFINITY), |(l, h), p| {
            (l.min(*p), h.max(*p))
        });
        hi - lo
    };
    let (was, now) = (footprint(&modelled), footprint(&a));
    println!(
        "footprint (x, z) modelled {:.3} {:.3} m, turned {:.3} {:.3} m",
        was.x, was.z, now.x, now.z
    );
    assert!((was.x - now.z).abs() < 2e-3 && (was.z - now.x).abs() < 2e-3);
    // The scene dances it facing the front.
    let mut p = project::Project::default();
    p.simulation.mesh.spacing_m = 0.05;
    p.simulation.mesh.render_subdivisions = 1;
    p.avatar = project::AvatarChoice::Gltf { path: file };
    let s = project::Scene::build(&p, Path::new(".")).unwrap();
    assert!(faces_front(&s.dancer().avatar).abs_diff_eq(Vec3::Z, 1e-5));
}
