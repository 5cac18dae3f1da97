//! Helpers shared by the end-to-end tests in `tests/`.

use std::path::PathBuf;

/// The read-only `../shared` folder beside the checkout, when present. Tests that need it skip
/// with a printed reason when it is absent (a user's fresh clone has none).
pub fn shared_dir() -> Option<PathBuf> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../shared");
    if dir.is_dir() {
        Some(dir)
    } else {
        eprintln!("skipping: ../shared is absent (only the development machine has it)");
        None
    }
}
