//! Real layers through the frame pipeline: a three-layer pa'u becomes one cloth of three
//! sheets that the scene steps, and the .glb holds one morph-target mesh per layer.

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
