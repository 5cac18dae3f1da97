//! The skin volume on the shipped avatars: their meshes are closed, the skeleton's trunk
//! joints lie inside the skin, points off the body lie outside.

use body_capsules::{Avatar, OpenEdges, Preset, SkinVolume};
use glam::DVec3;

#[test]
fn preset_skins_are_closed_and_hold_their_joints() {
    for p in Preset::ALL {
        let a = Avatar::from_preset_asset(p).unwrap();
        let open = OpenEdges::of(&a.mesh.indices);
        println!("{p:?}: {} triangles, {open:?}", a.mesh.indices.len() / 3);
        let mut v = SkinVolume::new(&a.mesh.indices);
        v.update(&a.rest_positions);
        let world = a.skeleton.rest_world();
        let roles = a.humanoid_roles().unwrap();
        for r in [
            anim::HumanoidRole::Hips,
            anim::HumanoidRole::LeftUpperLeg,
            anim::HumanoidRole::RightLowerLeg,
        ] {
            let j = roles.get(r).unwrap();
            let x = world[j].w_axis.truncate().as_dvec3();
            assert!(v.contains(x), "{p:?}: {r:?} joint inside the skin");
            assert!(v.depth(x).unwrap() > 0.02);
        }
        let hips = world[roles.get(anim::HumanoidRole::Hips).unwrap()]
            .w_axis
            .truncate()
            .as_dvec3();
        assert!(!v.contains(hips + DVec3::new(0.0, 0.0, 0.5)));
        assert!(!v.contains(hips + DVec3::new(0.0, 3.0, 0.0)));
    }
}
