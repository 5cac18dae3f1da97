//! Regenerates the default avatars `assets/avatars/<preset>.glb` from the preset measurements:
//! `cargo run -p body-capsules --example generate_avatars [-- OUT_DIR]`.

fn main() {
    let dir = std::env::args()
        .nth(1)
        .map(std::path::PathBuf::from)
        .unwrap_or_else(|| {
            std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/avatars")
        });
    match body_capsules::write_preset_avatars(&dir) {
        Ok(paths) => {
            for p in paths {
                println!("wrote {}", p.display());
            }
        }
        Err(e) => {
            eprintln!("generate_avatars: {e}");
            std::process::exit(1);
        }
    }
}
