//! Error values of body-capsules.

use thiserror::Error;

/// What can go wrong while building, loading or fitting an avatar.
#[derive(Debug, Error)]
pub enum AvatarError {
    /// The measurements cannot make a body.
    #[error("invalid measurements: {0}")]
    Measurements(String),
    /// The file could not be read or is not valid glTF.
    #[error("cannot load avatar {path}: {reason}")]
    Load {
        /// The file (or `"<bytes>"`).
        path: String,
        /// Why.
        reason: String,
    },
    /// The glTF file has no skinned or joint-attached mesh.
    #[error("no skinned mesh: {0}")]
    NoMesh(String),
    /// The skeleton is not a humanoid: names what is missing.
    #[error("not a humanoid: {0}")]
    NotHumanoid(String),
    /// The avatar could not be written.
    #[error("cannot write avatar: {0}")]
    Write(String),
    /// A fitting parameter is out of range.
    #[error("invalid fit parameter: {0}")]
    Parameter(String),
}
