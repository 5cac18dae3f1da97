//! Where the tests find the development machine's read-only `../shared` folder (beside the
//! checkout): real third-party glTF models in `gltf-samples/`, the peers, the docs.
//!
//! A user's fresh clone has no `../shared`, so every look-up here prints why the calling test
//! skips and gives `None`; nothing from `../shared` is copied into the project. One place for
//! the path, so every crate's tests skip the same way.

use std::path::{Path, PathBuf};

/// The `../shared` folder beside the checkout, when present; otherwise prints that the test
/// skips and why.
pub fn shared_dir() -> Option<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared");
    if dir.is_dir() {
        Some(dir)
    } else {
        println!("skipping: ../shared is absent (only the development machine has it)");
        None
    }
}

/// The folder of third-party skinned glTF models, `../shared/gltf-samples`, when present.
pub fn gltf_samples() -> Option<PathBuf> {
    let dir = shared_dir()?.join("gltf-samples");
    if dir.is_dir() {
        Some(dir)
    } else {
        println!("skipping: ../shared has no gltf-samples folder");
        None
    }
}

/// One sample file, `relative` to `gltf-samples` (e.g. `CesiumMan/CesiumMan.glb`), when present.
pub fn gltf_sample(relative: &str) -> Option<PathBuf> {
    let file = gltf_samples()?.join(relative);
    if file.is_file() {
        Some(file)
    } else {
        println!("skipping: {} is absent", file.display());
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_sample_is_found_inside_the_samples_folder_or_not_at_all() {
        match (gltf_samples(), gltf_sample("CesiumMan/CesiumMan.glb")) {
            (Some(dir), Some(file)) => assert!(file.starts_with(&dir) && file.is_file()),
            (Some(dir), None) => assert!(!dir.join("CesiumMan/CesiumMan.glb").exists()),
            (None, file) => assert!(file.is_none(), "no folder, no file"),
        }
        assert!(gltf_sample("no/such/model.glb").is_none());
    }
}
