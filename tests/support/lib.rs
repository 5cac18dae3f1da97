//! Helpers shared by the end-to-end tests in `tests/`.

/// The read-only `../shared` folder beside the checkout, when present (tests that need it skip
/// with a printed reason when it is absent: a user's fresh clone has none).
pub use shared_samples::shared_dir;
