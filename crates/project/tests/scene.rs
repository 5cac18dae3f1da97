//! The frame pipeline on the real crates: the default project stays finite and on the body,
//! live edits, rebuild detection, reset/seek determinism, draw buffers, the background builder.

use project::{
    Applied, AvatarChoice, BuildStage, Project, Scene, SceneBuilder, SceneError, SkirtRecorder,
};
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

/// Deepest penetration allowed for FB Euler on the old default settings (free points, bare capsules), m: the
/// contact margin is 5 mm and the soft penalty lets points sink a few mm more at the waist
/// where the stitched rows hold the cloth against the body.
const MAX_PENETRATION_M: f64 = 0.02;

/// Largest median spring length ÷ rest length (springs between free points) allowed in the
/// default project: the real fabric (~10⁴ N/m) under XPBD hangs nearly inextensible. (Springs
/// next to the gathered waist are stretched more: the waist row is gathered by the elastic
/// while the row below keeps the fabric's width.)
const MAX_MEDIAN_STRETCH: f64 = 1.02;

/// Median length ÷ rest length of the springs between two free points.
fn median_free_stretch(c: &cloth_core::Cloth) -> f64 {
    use cloth_core::PointState::Free;
    let (pos, state) = (c.positions(), c.states());
    let mut r: Vec<f64> = c
        .springs()
        .iter()
        .filter(|x| {
            x.rest_length > 0.0 && state[x.a as usize] == Free && state[x.b as usize] == Free
        })
        .map(|x| pos[x.a as usize].distance(pos[x.b as usize]) / x.rest_length)
        .collect();
    assert!(!r.is_empty() && r.iter().all(|v| v.is_finite()));
    r.sort_by(f64::total_cmp);
    r[r.len() / 2]
}

/// The default project on a coarser mesh, so that the tests stay quick.
fn coarse() -> Project {
    let mut p = Project::default();
    p.simulation.mesh.spacing_m = 0.05;
    p.simulation.mesh.render_subdivisions = 1;
    p
}

fn coarse_scene() -> Scene {
    static SCENE: OnceLock<Scene> = OnceLock::new();
    SCENE
        .get_or_init(|| Scene::build(&coarse(), Path::new(".")).expect("coarse default builds"))
        .clone()
}

#[test]
fn the_default_project_dances_one_second_finite_and_on_the_body() {
    let mut s = Scene::build(&Project::default(), Path::new(".")).unwrap();
    assert!(
        s.cloth().len() > 2000,
        "default mesh has {} points",
        s.cloth().len()
    );
    let hips = s.waist_fit().body.hips_origin + s.waist_fit().offset;
    assert_eq!(
        s.project().simulation.solver.integrator,
        cloth_core::Integrator::Xpbd
    );
    // the real fabric, not the explicit integrators' cap
    let fabric_k = s.project().costume.pau.fabric.clone();
    assert_eq!(s.project().simulation.simulated_fabric(&fabric_k), fabric_k);
    let mut deepest = 0.0f64;
    let margin = s.project().simulation.solver.contact.margin;
    for _ in 0..60 {
        let m = s.step_frame();
        assert!(m.finite);
        // the stitched rows ride on the body: seated outside the capsules grown by the contact
        // margin, never inside them, however the thighs swing under the hips
        for (i, p) in s.cloth().positions().iter().enumerate() {
            if s.cloth().states()[i] == cloth_core::PointState::Attached {
                for c in s.capsules() {
                    let (d, ..) = c.signed_distance(*p);
                    assert!(d > margin - 1e-9, "row point {i} at {d} m from a capsule");
                }
            }
        }
        assert_eq!(
            m.substeps, 1,
            "one XPBD step per 60 Hz frame (split into 6 substeps inside)"
        );
        deepest = deepest.max(m.max_penetration_m);
    }
    assert!((s.time() - 1.0).abs() < 1e-9);
    // XPBD's contact is a hard constraint: no free point ends a frame inside a capsule
    assert!(deepest < 1e-6, "deepest penetration {deepest} m");
    let stretch = median_free_stretch(s.cloth());
    assert!(
        stretch < MAX_MEDIAN_STRETCH,
        "median spring stretch ratio {stretch}"
    );
    // on the body: every point within 0.8 m of the hips axis, below the waist + 0.2 m, above
    // the floor
    for p in s.cloth().positions() {
        let r = ((p.x - hips.x).powi(2) + (p.z - hips.z).powi(2)).sqrt();
        assert!(
            r < 0.8 && p.y > 0.0 && p.y < hips.y + 0.4,
            "point {p} strayed"
        );
    }
}

#[test]
fn the_frame_counts_the_skirts_crossing_triangles_exactly() {
    let mut s = coarse_scene();
    let mut counter = cloth_core::SelfIntersections::new();
    for _ in 0..10 {
        let m = s.step_frame();
        // the figure is the exact count over the simulation triangles at the frame's end
        let expected = counter.count(s.cloth().positions(), &s.skirt().triangles);
        assert_eq!(m.self_intersections, expected);
        assert!(m.self_intersection_ms >= 0.0 && m.self_intersection_ms <= m.frame_ms);
    }
    // the simulation triangles close the tube: two per cell, every point used
    let columns = s.skirt().columns;
    let rings = s.cloth().len() / columns;
    assert_eq!(s.skirt().triangles.len(), 2 * columns * (rings - 1));
    // a reset counts the draped state again
    s.reset_drape();
    let draped = counter.count(s.cloth().positions(), &s.skirt().triangles);
    assert_eq!(s.metrics().self_intersections, draped);
}

#[test]
fn reset_and_seek_replay_the_same_motion() {
    let mut s = coarse_scene();
    for _ in 0..12 {
        s.step_frame();
    }
    let after12 = s.cloth().positions().to_vec();
    let t12 = s.time();
    s.reset_drape();
    assert_eq!(s.time(), 0.0);
    s.seek(t12);
    assert!((s.time() - t12).abs() < 1e-9);
    assert_eq!(
        s.cloth().positions(),
        after12,
        "seek re-simulates deterministically"
    );
}

#[test]
fn draw_buffers_match_the_meshes() {
    let mut s = coarse_scene();
    s.step_frame();
    s.prepare_draw();
    let n = s.skirt_positions().len();
    assert!(n > 0);
    assert_eq!(s.skirt_normals().len(), n);
    assert_eq!(s.skirt_uvs().len(), n);
    assert_eq!(s.skirt_indices().len() % 3, 0);
    assert!(s.skirt_indices().iter().all(|&i| (i as usize) < n));
    for nrm in s.skirt_normals() {
        let l = (nrm[0] * nrm[0] + nrm[1] * nrm[1] + nrm[2] * nrm[2]).sqrt();
        assert!((l - 1.0).abs() < 1e-4);
    }
    let a = s.avatar_positions().len();
    assert!(a > 100);
    assert_eq!(s.avatar_normals().len(), a);
    assert!(s.avatar_indices().iter().all(|&i| (i as usize) < a));
    assert_eq!(s.capsules().len(), body_capsules::CAPSULE_NAMES.len());
    let tex = s.print_texture();
    assert!(tex.image.width() > 0 && tex.repeat_cm[0] > 0.0);
}

#[test]
fn cheap_edits_apply_live_and_heavy_ones_ask_for_a_rebuild() {
    let mut s = coarse_scene();
    s.step_frame();
    let mut p = s.project().clone();

    p.simulation.solver.wind.amplitude = 1e-4;
    p.simulation.solver.contact.friction = 0.1;
    let r = s.apply_settings(&p).unwrap();
    assert!(
        matches!(
            r,
            Applied::Live {
                solver: true,
                cloth: false,
                ..
            }
        ),
        "{r:?}"
    );
    assert_eq!(s.solver().settings.wind.amplitude, 1e-4);

    let k_before: f64 = s.cloth().springs().iter().map(|x| x.stiffness).sum();
    let pos_before = s.cloth().positions().to_vec();
    p.costume.pau.fabric = pattern::Fabric::preset(pattern::FabricPreset::Chiffon);
    p.simulation.stiffness_cap_n_per_m = Some(10.0);
    let r = s.apply_settings(&p).unwrap();
    assert!(matches!(r, Applied::Live { cloth: true, .. }), "{r:?}");
    let k_after: f64 = s.cloth().springs().iter().map(|x| x.stiffness).sum();
    assert!(k_after < k_before, "softer fabric: {k_after} < {k_before}");
    assert_eq!(s.cloth().positions(), pos_before, "the drape is kept");

    p.motion.dance.steps[0].tempo_bpm = 120.0;
    assert!(matches!(
        s.apply_settings(&p).unwrap(),
        Applied::Live { motion: true, .. }
    ));
    assert_eq!(s.project(), &p);
    assert!(s.step_frame().finite);

    let mut heavy = p.clone();
    heavy.simulation.mesh.spacing_m = 0.04;
    let before = s.project().clone();
    assert!(matches!(
        s.apply_settings(&heavy).unwrap(),
        Applied::NeedsRebuild(_)
    ));
    assert_eq!(s.project(), &before, "nothing changed");
    let mut other_avatar = p.clone();
    other_avatar.avatar = AvatarChoice::Parametric {
        preset: body_capsules::Preset::Slim,
        measurements: body_capsules::Preset::Slim.measurements(),
    };
    assert!(matches!(
        s.apply_settings(&other_avatar).unwrap(),
        Applied::NeedsRebuild(_)
    ));

    let mut bad = p.clone();
    bad.simulation.solver.dt = -1.0;
    assert!(s.apply_settings(&bad).is_err());
    assert_eq!(s.project(), &p);
}

#[test]
fn a_scene_builds_on_a_thread_with_progress() {
    let mut b = SceneBuilder::spawn(coarse(), PathBuf::from("."));
    let scene = loop {
        if let Some(r) = b.try_take() {
            break r.unwrap();
        }
        let pr = b.progress();
        assert!((0.0..=1.0).contains(&pr.fraction));
        std::thread::sleep(std::time::Duration::from_millis(20));
    };
    assert_eq!(b.progress().stage, BuildStage::Done);
    assert!(scene.cloth().len() > 100);
    assert!(b.try_take().is_none());
}

#[test]
fn a_missing_avatar_file_is_an_error_naming_it() {
    let mut p = coarse();
    p.avatar = AvatarChoice::Gltf {
        path: "avatars/nobody.glb".into(),
    };
    let dir = Path::new("/nonexistent-hula");
    match Scene::build(&p, dir) {
        Err(e @ SceneError::Avatar(_)) => assert!(e.to_string().contains("nobody.glb"), "{e}"),
        Err(e) => panic!("unexpected error {e}"),
        Ok(_) => panic!("built without an avatar"),
    }
}

#[test]
fn a_glb_of_a_short_run_plays_for_its_duration() {
    let mut s = coarse_scene();
    let mut rec = SkirtRecorder::new(&s, 30.0).unwrap();
    assert_eq!(
        rec.meshes()[0].source.len(),
        s.cloth().len() + s.skirt().ring_count(),
        "one seam copy per ring"
    );
    let stats = project::simulate(&mut s, 0.5, Some(&mut rec));
    let clip = rec.into_clip();
    let rep = stats.finish(&s, "test", 0.0);
    assert_eq!(rep.frames, 30);
    assert!(!rep.non_finite);
    assert_eq!(rep.energy.total_j.len(), 30);
    assert!(rep.point_frames > 0 && rep.inside_share <= 1.0);
    let bytes = clip.to_glb().unwrap();
    let (doc, buffers, _) = gltf::import_slice(&bytes).unwrap();
    let anim = doc.animations().next().unwrap();
    let ch = anim.channels().next().unwrap();
    let times: Vec<f32> = ch
        .reader(|b| Some(&buffers[b.index()]))
        .read_inputs()
        .unwrap()
        .collect();
    assert!(
        (times.last().unwrap() - 0.5).abs() < 0.02,
        "{:?}",
        times.last()
    );
    assert_eq!(times.len(), 16);
}

#[test]
fn a_version_2_fb_euler_file_keeps_its_integrator_and_the_stiffness_cap() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/fixtures/v2-fb-euler.ron");
    let mut p = Project::load(&path).unwrap();
    assert_eq!(
        p.simulation.solver.integrator,
        cloth_core::Integrator::FbEuler
    );
    assert_eq!(p.simulation.substeps_per_frame(), 32);
    let cap = p
        .simulation
        .stiffness_cap_n_per_m
        .expect("the file has a cap");
    let simulated = p.simulation.simulated_fabric(&p.costume.pau.fabric);
    assert!(simulated.stretch_n_per_m <= cap && simulated.shear_n_per_m <= cap);
    assert!(
        p.costume.pau.fabric.stretch_n_per_m > cap,
        "the design keeps the real fabric"
    );
    p.simulation.mesh.spacing_m = 0.05;
    p.simulation.mesh.render_subdivisions = 1;
    let mut s = Scene::build(&p, Path::new(".")).unwrap();
    let k_sum = |s: &Scene| s.cloth().springs().iter().map(|x| x.stiffness).sum::<f64>();
    let mut real = p.clone();
    real.simulation.use_integrator(cloth_core::Integrator::Xpbd);
    let uncapped = Scene::build(&real, Path::new(".")).unwrap();
    assert!(
        k_sum(&s) * 10.0 < k_sum(&uncapped),
        "FB Euler simulates the capped fabric, XPBD the real one"
    );
    let mut deepest = 0.0f64;
    for _ in 0..30 {
        let m = s.step_frame();
        assert!(m.finite);
        assert_eq!(m.substeps, 32);
        deepest = deepest.max(m.max_penetration_m);
    }
    assert!(
        deepest < MAX_PENETRATION_M,
        "deepest penetration {deepest} m"
    );
}

#[test]
fn body_measurements_match_the_scene_without_building_it() {
    let s = coarse_scene();
    let m = project::body_measurements(&coarse(), Path::new(".")).unwrap();
    assert_eq!(m, s.waist_fit().body.measurements);
    let AvatarChoice::Parametric { measurements, .. } = &coarse().avatar else {
        unreachable!()
    };
    assert_eq!(m.waist_circumference_m, measurements.waist);
    assert!(m.waist_height_m > m.hip_height_m && m.hip_height_m > m.knee_height_m);
    assert!(m.knee_height_m > m.ankle_height_m && m.ankle_height_m > 0.0);
    let missing = Project {
        avatar: AvatarChoice::Gltf {
            path: "no-such-avatar.glb".into(),
        },
        ..coarse()
    };
    assert!(project::body_measurements(&missing, Path::new(".")).is_err());
}

#[test]
fn a_fabric_edit_keeps_positions_and_topology_and_changes_only_the_constants() {
    let mut s = coarse_scene();
    for _ in 0..3 {
        s.step_frame();
    }
    let before = s.cloth().clone();
    let t = s.solver().time();
    let mut p = s.project().clone();
    p.costume.pau.fabric = pattern::Fabric::preset(pattern::FabricPreset::Chiffon);
    let change = project::ProjectChange::between(s.project(), &p);
    assert!(
        change.fabric && !change.skirt_shape && !change.mesh_resolution && !change.avatar,
        "{change:?}"
    );
    let r = s.apply_change(&p, &change).unwrap();
    assert_eq!(
        r,
        Applied::Live {
            solver: false,
            cloth: true,
            print: false,
            motion: false,
        }
    );
    let after = s.cloth();
    // geometry and motion kept
    assert!(after.same_topology(&before));
    assert_eq!(after.positions(), before.positions());
    assert_eq!(after.velocities(), before.velocities());
    assert_eq!(after.target_positions(), before.target_positions());
    assert_eq!(after.target_velocities(), before.target_velocities());
    assert_eq!(after.spring_kinds(), before.spring_kinds());
    assert!(
        after
            .springs()
            .iter()
            .zip(before.springs())
            .all(|(x, y)| x.rest_length == y.rest_length),
        "rest lengths are the flat fabric's, not the fabric's"
    );
    assert_eq!(s.solver().time(), t, "the clock goes on");
    // constants changed: chiffon is lighter and softer
    assert!(
        after
            .masses()
            .iter()
            .zip(before.masses())
            .all(|(a, b)| a < b),
        "every point lighter"
    );
    let sum = |c: &cloth_core::Cloth, f: fn(&cloth_core::Spring) -> f64| {
        c.springs().iter().map(f).sum::<f64>()
    };
    assert!(sum(after, |x| x.stiffness) < sum(&before, |x| x.stiffness));
    assert_ne!(sum(after, |x| x.damping), sum(&before, |x| x.damping));
    // and they are the constants a scene built in chiffon has
    let fresh = Scene::build(&p, Path::new(".")).unwrap();
    assert_eq!(fresh.cloth().masses(), after.masses());
    assert!(
        fresh
            .cloth()
            .springs()
            .iter()
            .zip(after.springs())
            .all(|(x, y)| x.stiffness == y.stiffness && x.damping == y.damping)
    );
    assert!(s.step_frame().finite);
}

#[test]
fn an_edit_that_needs_a_rebuild_names_why() {
    let mut s = coarse_scene();
    let mut p = s.project().clone();
    p.simulation.mesh.spacing_m = 0.04;
    assert_eq!(
        s.apply_settings(&p).unwrap(),
        Applied::NeedsRebuild(project::RebuildReason::MeshResolution)
    );
    let mut bad = s.project().clone();
    bad.simulation.frame_rate_hz = -1.0;
    bad.motion.speed = f64::NAN;
    match s.apply_settings(&bad) {
        Err(SceneError::Invalid(e)) => {
            let fields: Vec<_> = e.values.iter().map(|v| v.field()).collect();
            assert_eq!(fields, ["simulation.frame_rate_hz", "motion.speed"]);
        }
        other => panic!("expected the two bad values, got {other:?}"),
    }
}

#[test]
fn skin_figures_count_the_free_points_inside_the_drawn_skin() {
    let mut s = coarse_scene();
    let mut stats = project::RunStats::default();
    let (mut frames_inside, mut deepest) = (0u64, 0.0f64);
    let mut skin = body_capsules::SkinVolume::new(s.avatar_indices());
    for _ in 0..15 {
        let m = s.step_frame();
        stats.push(s.time(), &m, 0.0);
        // the skin the figures were measured on is the one drawn
        s.prepare_draw();
        let drawn: Vec<glam::Vec3> = s
            .avatar_positions()
            .iter()
            .map(|p| glam::Vec3::from_array(*p))
            .collect();
        skin.update(&drawn);
        let (mut n, mut d) = (0usize, 0.0f64);
        for (&x, st) in s.cloth().positions().iter().zip(s.cloth().states()) {
            if *st == cloth_core::PointState::Free
                && let Some(depth) = skin.depth(x)
            {
                n += 1;
                d = d.max(depth);
            }
        }
        assert_eq!(m.skin_points_inside, n);
        assert_eq!(m.skin_penetration_m, d);
        assert_eq!(n == 0, d == 0.0);
        frames_inside += n as u64;
        deepest = deepest.max(d);
    }
    let r = stats.finish(&s, "coarse", 0.0);
    assert_eq!(r.skin_inside_point_frames, frames_inside);
    assert_eq!(r.skin_penetration_max_mm, deepest * 1e3);
    println!(
        "coarse default, 0.5 s: {frames_inside} point-frames inside the skin, deepest {:.2} mm",
        deepest * 1e3
    );
    // a reset is the drape's state: no frame measured yet
    s.reset_drape();
    assert_eq!(s.metrics().skin_points_inside, 0);
}

#[test]
fn a_figure_period_measures_the_costly_figures_every_nth_frame_and_carries_them_between() {
    let mut every = coarse_scene();
    let mut third = coarse_scene();
    third.set_figure_period(3);
    for frame in 1..=6 {
        let a = every.step_frame();
        let b = third.step_frame();
        assert!(
            a.self_intersection_ms > 0.0,
            "frame {frame}: measured every frame"
        );
        if frame % 3 == 0 {
            assert!(b.self_intersection_ms > 0.0, "frame {frame}: measured");
            assert_eq!(b.self_intersections, a.self_intersections, "frame {frame}");
            assert_eq!(b.skin_points_inside, a.skin_points_inside, "frame {frame}");
            assert_eq!(b.skin_penetration_m, a.skin_penetration_m, "frame {frame}");
        } else {
            assert_eq!(b.self_intersection_ms, 0.0, "frame {frame}: not measured");
        }
        // the figures never change the simulation
        assert_eq!(every.cloth().positions(), third.cloth().positions());
    }
}

#[test]
fn a_cloth_that_blew_up_is_not_measured_for_skin_and_crossings() {
    let mut p = coarse();
    // explicit Euler far past its stable step: the cloth explodes within a few frames
    p.simulation.solver.integrator = cloth_core::Integrator::Euler;
    p.simulation.solver.dt = 1.0 / 60.0;
    let mut s = Scene::build(&p, Path::new(".")).unwrap();
    let mut blown = None;
    for frame in 0..120 {
        let m = s.step_frame();
        if !m.finite || m.strain.max > project::BLOWN_UP_STRAIN {
            blown = Some(frame);
            break;
        }
    }
    let frame = blown.expect("Euler at 1/60 s blows up");
    for _ in 0..3 {
        let m = s.step_frame();
        assert_eq!(
            m.self_intersection_ms, 0.0,
            "blown up at frame {frame}: not counted"
        );
    }
}
