//! The error shared by the design, its layout, the fabric and the mesh: which field, and why.
//! (Its own module so that `design` and `fabric`, which both report it, do not import each
//! other.)

/// A design that cannot be sewn: which field, and why.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{field}: {message}")]
pub struct DesignError {
    /// The offending field, as named in the design (e.g. `waistband.row_count`).
    pub field: String,
    /// What is wrong with it, for a person.
    pub message: String,
}

impl DesignError {
    pub(crate) fn new(field: impl Into<String>, message: impl Into<String>) -> Self {
        Self {
            field: field.into(),
            message: message.into(),
        }
    }
}
