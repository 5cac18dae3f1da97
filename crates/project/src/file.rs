//! Reading and writing project files: RON text, the format version, migration of older
//! versions, and atomic saving.
//!
//! Loading returns a *new* [`Project`]; on any error nothing is changed, so a caller that holds
//! an open project simply keeps it (the GUI shows the error and goes on with the old one).

use crate::document::{FORMAT_VERSION, InvalidProject, Project};
use crate::migrate::{self, MigrationError};
use ron::extensions::Extensions;
use serde::Deserialize;
use std::fs;
use std::io::{self, Write};
use std::path::{Path, PathBuf};

/// Oldest format version that can still be migrated.
pub const OLDEST_FORMAT_VERSION: u32 = 1;

/// Why a project could not be read or written. `origin` names the file (or `<text>` for a
/// string), so a message can be shown as it is.
#[derive(Debug, thiserror::Error)]
pub enum ProjectError {
    /// The file could not be read.
    #[error("cannot read {}: {source}", path.display())]
    Read {
        /// The file.
        path: PathBuf,
        /// The operating system's reason.
        source: io::Error,
    },
    /// The file (or its temporary sibling) could not be written; an existing file is unchanged.
    #[error("cannot save {}: {source}", path.display())]
    Write {
        /// The file that was to be written.
        path: PathBuf,
        /// The operating system's reason.
        source: io::Error,
    },
    /// The text is not a valid project of its version (syntax, a missing or mistyped field).
    #[error("{origin}:{line}:{column}: {message}")]
    Parse {
        /// File or `<text>`.
        origin: String,
        /// 1-based line of the problem.
        line: usize,
        /// 1-based column of the problem.
        column: usize,
        /// What is wrong, from the RON parser.
        message: String,
    },
    /// Written by a newer hula-cad than this one.
    #[error(
        "{origin}: format version {found} is newer than this hula-cad understands \
         (up to {supported}); update hula-cad to open it"
    )]
    NewerVersion {
        /// File or `<text>`.
        origin: String,
        /// Version in the file.
        found: u32,
        /// Newest version this build reads.
        supported: u32,
    },
    /// A version number that never existed (0).
    #[error("{origin}: unknown format version {found}")]
    UnknownVersion {
        /// File or `<text>`.
        origin: String,
        /// Version in the file.
        found: u32,
    },
    /// Well-formed, but a value is out of range (a negative length, NaN, ...).
    #[error("{origin}: {problem}")]
    Invalid {
        /// File or `<text>`.
        origin: String,
        /// Which values and why.
        problem: InvalidProject,
    },
    /// An older file holds a name or value its version never allowed, so it cannot be migrated.
    #[error("{origin} (format version {version}): {problem}")]
    Migration {
        /// File or `<text>`.
        origin: String,
        /// Version in the file.
        version: u32,
        /// What could not be migrated.
        problem: MigrationError,
    },
    /// Serialising to RON failed (should not happen for a valid project).
    #[error("cannot write the project as RON: {0}")]
    Serialize(String),
}

/// Only the version field, read first to choose the schema (named like the document so that a
/// file written with struct names parses too).
#[derive(Deserialize)]
#[serde(rename = "Project")]
struct VersionProbe {
    format_version: Option<u32>,
}

fn ron_options() -> ron::Options {
    ron::Options::default().with_default_extension(Extensions::IMPLICIT_SOME)
}

fn parse_error(origin: &str, e: ron::error::SpannedError) -> ProjectError {
    ProjectError::Parse {
        origin: origin.to_string(),
        line: e.span.start.line,
        column: e.span.start.col,
        message: e.code.to_string(),
    }
}

/// The pretty printer settings of project files: one field per line, four-space indent, so
/// that files diff well line by line.
pub fn pretty_config() -> ron::ser::PrettyConfig {
    ron::ser::PrettyConfig::new()
        .depth_limit(8)
        .indentor("    ".to_string())
        .struct_names(false)
        .separate_tuple_members(false)
        .enumerate_arrays(false)
}

impl Project {
    /// Parses project text of any supported version; `origin` names it in error messages.
    pub fn from_ron_str(text: &str, origin: &str) -> Result<Project, ProjectError> {
        let opts = ron_options();
        let probe: VersionProbe = opts.from_str(text).map_err(|e| parse_error(origin, e))?;
        let version = probe.format_version.ok_or_else(|| ProjectError::Parse {
            origin: origin.to_string(),
            line: 1,
            column: 1,
            message: "missing field `format_version`".to_string(),
        })?;
        let project = match version {
            FORMAT_VERSION => {
                let p: Project = opts.from_str(text).map_err(|e| parse_error(origin, e))?;
                p
            }
            v if v > FORMAT_VERSION => {
                return Err(ProjectError::NewerVersion {
                    origin: origin.to_string(),
                    found: v,
                    supported: FORMAT_VERSION,
                });
            }
            1 => {
                let old: migrate::ProjectV1 =
                    opts.from_str(text).map_err(|e| parse_error(origin, e))?;
                migrate::v1_to_v2(old).map_err(|problem| ProjectError::Migration {
                    origin: origin.to_string(),
                    version: 1,
                    problem,
                })?
            }
            v => {
                return Err(ProjectError::UnknownVersion {
                    origin: origin.to_string(),
                    found: v,
                });
            }
        };
        project
            .validate()
            .map_err(|problem| ProjectError::Invalid {
                origin: origin.to_string(),
                problem,
            })?;
        Ok(project)
    }

    /// Reads and, when older, migrates the project at `path`. On error nothing else changes: the
    /// caller keeps whatever project it had. Relative paths inside stay relative; resolve them
    /// against [`crate::paths::base_dir_of`]`(path)`.
    pub fn load(path: &Path) -> Result<Project, ProjectError> {
        let text = fs::read_to_string(path).map_err(|source| ProjectError::Read {
            path: path.to_path_buf(),
            source,
        })?;
        Project::from_ron_str(&text, &path.display().to_string())
    }

    /// The project as RON text of the current format version.
    pub fn to_ron_string(&self) -> Result<String, ProjectError> {
        let mut p = self.clone();
        p.format_version = FORMAT_VERSION;
        let mut s = ron::Options::default()
            .to_string_pretty(&p, pretty_config())
            .map_err(|e| ProjectError::Serialize(e.to_string()))?;
        s.push('\n');
        Ok(s)
    }

    /// Saves atomically: the text goes to `.<name>.tmp` in the same folder, is flushed to disk,
    /// then renamed over `path`. If anything fails, an existing file at `path` is untouched.
    pub fn save(&self, path: &Path) -> Result<(), ProjectError> {
        let text = self.to_ron_string()?;
        write_atomic(path, text.as_bytes()).map_err(|source| ProjectError::Write {
            path: path.to_path_buf(),
            source,
        })
    }
}

/// The temporary sibling that [`Project::save`] writes before renaming: `.<name>.tmp`.
pub fn temp_path_for(path: &Path) -> PathBuf {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    path.with_file_name(format!(".{name}.tmp"))
}

/// Writes `bytes` to `path` through a temporary file in the same folder and a rename, so that
/// readers see either the old or the new content, never a half-written file.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> io::Result<()> {
    if path.file_name().is_none() {
        return Err(io::Error::new(
            io::ErrorKind::InvalidInput,
            "the path names no file",
        ));
    }
    let tmp = temp_path_for(path);
    let result = (|| {
        let mut f = fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        drop(f);
        fs::rename(&tmp, path)
    })();
    if result.is_err() && tmp.is_file() {
        let _ = fs::remove_file(&tmp);
    }
    result
}
