//! Prints knee flexion over a step's cycle, direct (IK) and from the baked clip.
use anim::procedural::HulaRig;
use anim::steps::{StepKind, StepSpec};
use anim::{Pose, gltf_io};
fn main() {
    let path = std::env::args().nth(1).unwrap();
    let a = gltf_io::load(&path).unwrap();
    let s = &a.skins[0].skeleton;
    let rig = HulaRig::from_skeleton(s).unwrap();
    println!("drop {}", rig.stance_drop_m());
    let spec = StepSpec::new(StepKind::Kaholo);
    let clip = rig.bake(s, &spec).unwrap();
    let mut p = Pose::rest(s);
    let mut q = Pose::rest(s);
    for i in 0..=64 {
        let t = spec.period_s() * i as f32 / 64.0;
        rig.pose_at(s, &spec, t, &mut p);
        q.reset_to_rest(s);
        clip.sample(t, &mut q.local);
        q.update_world(s);
        println!("{t:.3} ik {:?} clip {:?}", rig.knee_flexion_deg(&p.world), rig.knee_flexion_deg(&q.world));
    }
}
