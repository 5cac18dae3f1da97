//! Prints a glTF file's skeletons (rest world positions) and detected humanoid roles.
fn main() {
    let Some(path) = std::env::args().nth(1) else {
        eprintln!("usage: dump_skeleton FILE.gltf|FILE.glb");
        std::process::exit(2);
    };
    let a = match anim::GltfAnimAsset::load(&path) {
        Ok(a) => a,
        Err(e) => {
            eprintln!("{e}");
            std::process::exit(2);
        }
    };
    for (si, s) in a.skins.iter().enumerate() {
        println!("skin {si} {:?}: {} joints", s.name, s.skeleton.len());
        let w = s.skeleton.rest_world();
        for (j, joint) in s.skeleton.joints.iter().enumerate() {
            let p = w[j].w_axis.truncate();
            println!(
                "  {j:3} {:24} parent {:?} pos ({:.3}, {:.3}, {:.3})",
                s.skeleton.label(j),
                joint.parent,
                p.x,
                p.y,
                p.z
            );
        }
        let m = anim::RoleMap::detect(&s.skeleton);
        for (r, j) in m.found() {
            println!("  {} = {}", r.as_str(), s.skeleton.label(j));
        }
        println!(
            "  check: {:?}",
            m.check_humanoid(&s.skeleton).err().map(|e| e.to_string())
        );
    }
}
