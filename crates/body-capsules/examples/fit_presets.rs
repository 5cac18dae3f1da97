//! Prints the capsule fit of every preset (or of the glTF files given as arguments):
//! `cargo run -p body-capsules --example fit_presets -- [FILE.glb...]`.

use body_capsules::{Avatar, FitParams, FitReport, Preset};

fn main() {
    let files: Vec<String> = std::env::args().skip(1).collect();
    let avatars: Vec<Result<Avatar, body_capsules::AvatarError>> = if files.is_empty() {
        Preset::ALL
            .iter()
            .map(|p| Avatar::from_preset(*p))
            .collect()
    } else {
        files.iter().map(Avatar::load).collect()
    };
    for a in avatars {
        match a.and_then(|a| FitReport::new(&a, &FitParams::default())) {
            Ok((r, _)) => println!("{}", r.to_text()),
            Err(e) => println!("error: {e}\n"),
        }
    }
}
