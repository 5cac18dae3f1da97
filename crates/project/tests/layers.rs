//! Real layers through the frame pipeline: a three-layer pa'u becomes one cloth of three
//! sheets that the scene steps, and the .glb holds one morph-target mesh per layer.

use cloth_core::SelfIntersections;
use project::{GlbOptions, Project, Scene, SkirtRecorder, skirt_layers};
use std::path::Path;

/// The default project with three layers, the outer two shorter, on a coarse mesh.
fn three_layers() -> Project {
    let mut p = Project::default();
    p.simulation.mesh.spacing_m = 0.05;
    p.simulation.mesh.render_subdivisions = 1;
    let pau = &mut p.costume.pau;
    pau.layers = 3;
    pau.layer_styles = vec![
        pattern::LayerStyle::default(),
        pattern::LayerStyle {
            length: Some(pattern::FinishedLength::Custom(0.55)),
            fabric: Some(pattern::Fabric::chiffon()),
            ..pattern::LayerStyle::default()
        },
        pattern::LayerStyle {
            length: Some(pattern::FinishedLength::Custom(0.45)),
            ..pattern::LayerStyle::default()
        },
    ];
    p
}

#[test]
fn three_layers_step_as_one_cloth_and_export_as_three_meshes() {
    let p = three_layers();
    let mut scene = Scene::build(&p, Path::new(".")).expect("three layers build");
    let skirt = scene.skirt();
    assert_eq!(skirt.layers.len(), 3);
    assert_eq!(scene.cloth().len(), skirt.layers[2].points().end);
    let points: Vec<usize> = skirt.layers.iter().map(|l| l.points().len()).collect();
    assert!(points[0] > points[1] && points[1] > points[2], "{points:?}");
    let mut rec = SkirtRecorder::with_options(&scene, GlbOptions::new(30.0)).unwrap();
    rec.sample(&scene);
    let dt = scene.frame_dt();
    for frame in 0..12 {
        let m = scene.advance(dt);
        assert!(m.finite, "frame {frame}");
        if rec.wants(scene.time(), dt) {
            rec.sample(&scene);
        }
    }
    assert!(scene.cloth().positions().iter().all(|x| x.is_finite()));
    let names: Vec<&str> = skirt_layers(&scene).iter().map(|l| l.name).collect();
    assert_eq!(names, ["skirt", "skirt layer 2", "skirt layer 3"]);
    assert_eq!(rec.meshes().len(), 3);
    let vertices: Vec<usize> = rec.meshes().iter().map(|m| m.positions().len()).collect();
    let bytes = rec.into_clip().to_glb().unwrap();
    let (doc, _, _) = gltf::import_slice(&bytes).expect("the glb parses");
    for (k, name) in names.iter().enumerate() {
        let mesh = doc
            .meshes()
            .find(|m| m.name() == Some(name))
            .unwrap_or_else(|| panic!("no mesh {name}"));
        let prim = mesh.primitives().next().unwrap();
        assert!(prim.morph_targets().count() >= 5, "{name}");
        let count = prim.get(&gltf::Semantic::Positions).unwrap().count();
        assert_eq!(count, vertices[k], "{name}");
        // a layer's mesh holds its own points (and the seam copies), no other layer's
        assert!(
            count >= points[k] && count < points[k] + points[k] / 4,
            "{name}"
        );
    }
    assert_eq!(
        doc.meshes().count(),
        1 + 3,
        "the avatar and three skirt layers"
    );
}

/// Issue 12: the default pa'u with `layers: 3` and the cloth-cloth contact on keeps each layer
/// outside the one beneath: no crossing triangle pair as seated on the avatar, at the drape's
/// end or at the end of the first dance frames, and no free point in the capsules. On a 4 cm
/// mesh instead of the default 2.5 cm (6,624 points instead of 16,206; its drape a sixth of
/// the time), with the same seat of the rows (the innermost's rows on their hull, the outer
/// ones stacked on them), the same seat of the free points and the same contact and
/// untangling: at 2.5 cm the same run keeps 0 crossings through the drape and 12 dance frames
/// (`cargo run -p project --example layer_crossings -- 3 0.2 on`, docs/self-contact.md).
/// At the project's default substeps (7 a frame): the contact is projected again after the
/// strain limit's round after the capsules (before it, that round's motion was left to the
/// capsules' last projection and the 4 cm drape ended with 4 crossing pairs).
#[test]
fn three_layers_with_the_contact_on_drape_and_dance_without_crossing_or_entering_the_capsules() {
    let mut p = Project::default();
    p.costume.pau.layers = 3;
    p.simulation.solver.self_contact.enabled = true;
    p.simulation.mesh.spacing_m = 0.04;
    p.simulation.mesh.render_subdivisions = 1;
    let mut counter = SelfIntersections::new();
    let (seated, _) = project::seated_skirt(&p, Path::new(".")).unwrap();
    let n = counter.count(seated.cloth.positions(), &seated.triangles);
    assert_eq!(n, 0, "crossing triangle pairs as seated");
    let mut scene = Scene::build(&p, Path::new(".")).unwrap();
    assert_eq!(scene.skirt().layers.len(), 3);
    let n = counter.count(scene.cloth().positions(), &scene.skirt().triangles);
    assert_eq!(n, 0, "crossing triangle pairs at the drape's end");
    let cloth = scene.cloth();
    let inside = (cloth.positions().iter().zip(cloth.states()))
        .filter(|(_, s)| **s == cloth_core::PointState::Free)
        .filter(|(x, _)| {
            scene
                .capsules()
                .iter()
                .any(|c| c.signed_distance(**x).0 < 0.0)
        })
        .count();
    assert_eq!(inside, 0, "free points in the capsules at the drape's end");
    let dt = scene.frame_dt();
    for frame in 1..=8 {
        let m = scene.advance(dt);
        assert!(m.finite, "frame {frame}");
        assert_eq!(m.self_intersections, 0, "crossing pairs at frame {frame}");
        assert_eq!(
            m.points_inside, 0,
            "points in the capsules at frame {frame}"
        );
        assert!(
            m.max_penetration_m <= 0.0,
            "frame {frame}: {}",
            m.max_penetration_m
        );
    }
}

#[test]
fn a_layer_count_edit_asks_for_a_rebuild_naming_the_layers() {
    let mut p = Project::default();
    p.simulation.mesh.spacing_m = 0.05;
    p.simulation.mesh.render_subdivisions = 1;
    let mut scene = Scene::build(&p, Path::new(".")).unwrap();
    let mut q = p.clone();
    q.costume.pau.layers = 2;
    let change = project::ProjectChange::between(&p, &q);
    assert!(change.layers);
    match scene.apply_change(&q, &change).unwrap() {
        project::Applied::NeedsRebuild(r) => assert_eq!(r, project::RebuildReason::Layers),
        other => panic!("{other:?}"),
    }
}

/// A solid print of one colour, `repeat` cm square.
fn solid(rgb: [u8; 3], repeat: f64) -> pattern::PrintSpec {
    pattern::PrintSpec {
        pattern: pattern::PrintPattern::Solid,
        ground: rgb,
        primary: rgb,
        secondary: rgb,
        repeat_cm: [repeat, repeat],
    }
}

/// Two layers on a coarse mesh: a long dark inner one in the design's print and a short
/// bright outer one in a print of its own.
fn bright_over_dark() -> Project {
    let mut p = Project::default();
    p.simulation.mesh.spacing_m = 0.05;
    p.simulation.mesh.render_subdivisions = 1;
    let pau = &mut p.costume.pau;
    pau.print = solid([20, 30, 110], 20.0);
    pau.layers = 2;
    pau.layer_styles = vec![
        pattern::LayerStyle::default(),
        pattern::LayerStyle {
            length: Some(pattern::FinishedLength::Custom(0.4)),
            print: Some(solid([250, 220, 40], 10.0)),
            ..pattern::LayerStyle::default()
        },
    ];
    p
}

#[test]
fn each_layer_wears_its_own_print_in_the_scene_and_the_glb() {
    let p = bright_over_dark();
    let mut scene = Scene::build(&p, Path::new(".")).unwrap();
    assert_eq!(scene.print_textures().len(), 2);
    assert_eq!([scene.layer_print(0), scene.layer_print(1)], [0, 1]);
    assert_eq!(
        scene.print_texture().image.get_pixel(0, 0).0,
        [20, 30, 110, 255]
    );
    // each layer's texture coordinates count its own print's tiles: the outer one's repeat is
    // half as long, so a render vertex of it is twice as many tiles along
    let skirt = scene.skirt().clone();
    let uvs = scene.skirt_uvs();
    for (k, layer) in skirt.layers.iter().enumerate() {
        let tex = scene.layer_print_texture(k);
        for v in layer.render_vertices.clone().step_by(97) {
            assert_eq!(uvs[v], tex.tex_coord(skirt.render.uvs_cm[v]), "layer {k}");
        }
    }

    let mut rec = SkirtRecorder::with_options(&scene, GlbOptions::new(30.0)).unwrap();
    rec.sample(&scene);
    let bytes = rec.into_clip().to_glb().unwrap();
    let (doc, _, images) = gltf::import_slice(&bytes).expect("the glb parses");
    let pixel_of = |name: &str| {
        let mesh = doc.meshes().find(|m| m.name() == Some(name)).unwrap();
        let material = mesh.primitives().next().unwrap().material();
        let info = material
            .pbr_metallic_roughness()
            .base_color_texture()
            .unwrap();
        let image = &images[info.texture().source().index()];
        assert_eq!(image.format, gltf::image::Format::R8G8B8A8);
        (material.index().unwrap(), image.pixels[..3].to_vec())
    };
    let (inner_material, inner) = pixel_of("skirt");
    let (outer_material, outer) = pixel_of("skirt layer 2");
    assert_ne!(inner_material, outer_material);
    assert_eq!(inner, [20, 30, 110]);
    assert_eq!(outer, [250, 220, 40]);
    assert_eq!(doc.images().count(), 2);

    // a one-layer skirt keeps one print and one skirt material
    let mut one = Project::default();
    one.simulation.mesh.spacing_m = 0.05;
    one.simulation.mesh.render_subdivisions = 1;
    let single = Scene::build(&one, Path::new(".")).unwrap();
    assert_eq!(single.print_textures().len(), 1);

    // an edit of the outer layer's print alone re-renders the prints in place
    let mut q = p.clone();
    q.costume.pau.layer_styles[1].print = Some(solid([240, 40, 40], 10.0));
    let change = project::ProjectChange::between(&p, &q);
    match scene.apply_change(&q, &change).unwrap() {
        project::Applied::Live { print, .. } => assert!(print, "the print was re-rendered"),
        other => panic!("{other:?}"),
    }
    assert_eq!(
        scene.layer_print_texture(1).image.get_pixel(0, 0).0,
        [240, 40, 40, 255]
    );
    assert_eq!(
        scene.layer_print_texture(0).image.get_pixel(0, 0).0,
        [20, 30, 110, 255]
    );
}
