//! The subcommands of `hula-cad`, one module each.

pub mod bench;
pub mod fit;
pub mod gui;
pub mod inspect;
pub mod pattern;
pub mod render;
pub mod simulate;

/// A failed command: the message goes to stderr, the code is the process exit code
/// (2 for bad arguments or input, 1 for other failures).
#[derive(Debug)]
pub struct CliError {
    /// What went wrong, for a person.
    pub message: String,
    /// Process exit code.
    pub code: u8,
}

impl CliError {
    /// Bad arguments or unusable input: exit code 2.
    pub fn usage(message: impl Into<String>) -> Self {
        Self {
            message: message.into(),
            code: 2,
        }
    }
    /// Any other failure: exit code 1.
    pub fn failure(message: impl Into<String>) -> Self {
        Self {
            message: message.into(),
            code: 1,
        }
    }
}

/// What every subcommand returns.
pub type CliResult = Result<(), CliError>;
