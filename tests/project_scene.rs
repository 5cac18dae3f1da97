//! End to end across the crates: a project file through the document (project), the avatar and
//! its capsules (body-capsules), the dance (anim), the skirt (pattern) and the solver
//! (cloth-core), for a second of dance.

use project::{AvatarChoice, Project, Scene, SceneError};
use std::fs;
use std::path::{Path, PathBuf};

fn scratch(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("e2e-{name}"));
    let _ = fs::remove_dir_all(&dir);
    fs::create_dir_all(&dir).unwrap();
    dir
}

fn fixtures() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures")
}

#[test]
fn saved_default_project_dances_a_second_with_the_skirt_on_the_hips() {
    let dir = scratch("default");
    let path = dir.join("pau.ron");
    Project::default().save(&path).unwrap();
    let p = Project::load(&path).unwrap();
    assert_eq!(p, Project::default());
    let mut scene = Scene::build(&p, &project::paths::base_dir_of(&path)).unwrap();

    let top_row = scene.skirt().rows[0].clone();
    let hips_joint = scene
        .dancer()
        .avatar
        .roles
        .get(anim::HumanoidRole::Hips)
        .unwrap();
    let mut deepest = 0.0f64;
    let mut inside = 0usize;
    for frame in 0..60 {
        let m = scene.step_frame();
        assert!(m.finite, "frame {frame} not finite");
        deepest = deepest.max(m.max_penetration_m);
        inside += m.points_inside;
        // the waistband follows the dancing hips: the top row's centre stays within 5 cm
        // (horizontally) of the hips joint
        let hips = scene.dancer().motion.world[hips_joint]
            .w_axis
            .truncate()
            .as_dvec3();
        let c = top_row
            .points
            .iter()
            .map(|&i| scene.cloth().positions()[i as usize])
            .sum::<glam::DVec3>()
            / top_row.points.len() as f64;
        let dx = ((c.x - hips.x).powi(2) + (c.z - hips.z).powi(2)).sqrt();
        assert!(dx < 0.05, "frame {frame}: waistband {dx} m off the hips");
    }
    assert!(deepest < 0.02, "deepest penetration {deepest} m");
    let share = inside as f64 / (60.0 * scene.cloth().len() as f64);
    assert!(
        share < 0.01,
        "share of point-frames inside a capsule {share}"
    );
    // the skirt hangs: the hem is below the knees, nothing below the floor
    let knee = scene.waist_fit().body.measurements.knee_height_m + scene.waist_fit().offset.y;
    let lowest = scene
        .cloth()
        .positions()
        .iter()
        .map(|p| p.y)
        .fold(f64::INFINITY, f64::min);
    assert!(
        lowest < knee && lowest > 0.0,
        "lowest point {lowest} m, knee {knee} m"
    );
    // energy stays bounded (no blow-up): kinetic energy of a 0.4 kg skirt below 5 J
    assert!(scene.metrics().kinetic_j < 5.0, "{:?}", scene.metrics());
}

#[test]
fn a_version_1_file_drives_the_whole_pipeline() {
    let mut p = Project::load(&fixtures().join("v1-default.ron")).unwrap();
    p.simulation.mesh.spacing_m = 0.05;
    p.simulation.mesh.render_subdivisions = 1;
    let mut s = Scene::build(&p, &fixtures()).unwrap();
    for _ in 0..15 {
        assert!(s.step_frame().finite);
    }
    // the migrated 165/74/98 cm body is what the skirt was built around
    let AvatarChoice::Parametric { measurements, .. } = &p.avatar else {
        panic!("parametric")
    };
    assert!((measurements.waist - 0.74).abs() < 1e-12);
    assert!((s.waist_fit().body.measurements.waist_circumference_m - 0.74).abs() < 1e-12);
}

#[test]
fn a_missing_imported_print_is_named() {
    // the fixture refers to prints/tapa.png next to it, which is not shipped
    let p = Project::load(&fixtures().join("v1-with-image.ron")).unwrap();
    match Scene::build(&p, &fixtures()) {
        Err(e @ SceneError::Print(_)) => assert!(e.to_string().contains("tapa.png"), "{e}"),
        Err(e) => panic!("unexpected error: {e}"),
        Ok(_) => panic!("built without the print image"),
    }
}

#[test]
fn a_gltf_avatar_from_the_samples_wears_the_skirt() {
    let Some(shared) = hula_cad_e2e::shared_dir() else {
        return;
    };
    let glb = shared.join("gltf-samples/CesiumMan/CesiumMan.glb");
    if !glb.is_file() {
        eprintln!("skipping: {} is absent", glb.display());
        return;
    }
    let mut p = Project {
        avatar: AvatarChoice::Gltf { path: glb },
        ..Project::default()
    };
    p.simulation.mesh.spacing_m = 0.05;
    p.simulation.mesh.render_subdivisions = 1;
    let mut s = match Scene::build(&p, Path::new(".")) {
        Ok(s) => s,
        Err(e) => panic!("CesiumMan: {e}"),
    };
    for _ in 0..10 {
        assert!(s.step_frame().finite);
    }
    let b = s.waist_fit().body.measurements;
    assert!(
        b.waist_height_m > b.hip_height_m && b.hip_height_m > b.knee_height_m,
        "{b:?}"
    );
}
