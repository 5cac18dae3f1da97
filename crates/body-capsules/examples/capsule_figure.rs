//! Writes the docs figure of the capsules over a default avatar (front and side):
//! `cargo run -p body-capsules --example capsule_figure [-- preset [out.svg]]`.

use body_capsules::{Avatar, CapsuleSet, FitParams, Preset};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let preset = args.get(1).and_then(|n| Preset::from_name(n)).unwrap_or(Preset::Average);
    let out = args.get(2).map(std::path::PathBuf::from).unwrap_or_else(|| {
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("../../docs/figures/capsules_{}.svg", preset.name()))
    });
    let avatar = Avatar::from_preset_asset(preset).expect("preset avatar");
    let set = CapsuleSet::fit(&avatar, &FitParams::default()).expect("fit");
    let svg = body_capsules::figure::capsules_svg(&avatar, &set, 260);
    if let Some(dir) = out.parent() {
        std::fs::create_dir_all(dir).expect("create figure dir");
    }
    std::fs::write(&out, svg).expect("write svg");
    println!("wrote {}", out.display());
}
