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

/// Largest project file read, bytes (4 MiB; the default project is about 3 KB). A bigger file
/// is refused before reading, so that no file can make loading run out of memory.
pub const MAX_PROJECT_BYTES: u64 = 4 << 20;

/// A field in a project file that this version does not know (a typo, or a field of a newer
/// build): loading ignores it and says so.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct UnknownField {
    /// File or `<text>`.
    pub origin: String,
    /// The field's path in the document (`simulation.solver.dtt`).
    pub path: String,
    /// 1-based line where the field is written (0 when it cannot be found).
    pub line: usize,
}

impl std::fmt::Display for UnknownField {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{}:{}: unknown field `{}` ignored (misspelt, or written by another version?)",
            self.origin, self.line, self.path
        )
    }
}

/// Why a project could not be read or written. `origin` names the file (or `<text>` for a
/// string), so a message can be shown as it is.
#[derive(Debug, thiserror::Error)]
pub enum ProjectError {
    /// The path is not a regular file (a folder, a FIFO, a device): refused before reading.
    #[error("cannot read {}: not a regular file", path.display())]
    NotAFile {
        /// The path.
        path: PathBuf,
    },
    /// The file is larger than [`MAX_PROJECT_BYTES`]: refused before reading.
    #[error(
        "cannot read {}: {size} bytes is more than a project file can be ({max} bytes)",
        path.display()
    )]
    TooLarge {
        /// The file.
        path: PathBuf,
        /// Its size, bytes.
        size: u64,
        /// The limit, bytes.
        max: u64,
    },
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

/// The paths of the fields `text` holds that a `T` does not know, with the line of each. Used
/// after a successful parse, so errors here are only those of the text already reported.
fn unknown_fields<T: serde::de::DeserializeOwned>(text: &str, origin: &str) -> Vec<UnknownField> {
    let mut paths = Vec::new();
    if let Ok(mut de) = ron::Deserializer::from_str_with_options(text, &ron_options()) {
        let _: Result<T, _> = serde_ignored::deserialize(&mut de, |path| {
            let mut keys = Vec::new();
            map_keys(&path, &mut keys);
            paths.push((path.to_string(), keys));
        });
    }
    paths
        .into_iter()
        .map(|(path, keys)| UnknownField {
            origin: origin.to_string(),
            line: line_of(text, &keys),
            path,
        })
        .collect()
}

/// The struct field names along `path`, outermost first.
fn map_keys(path: &serde_ignored::Path<'_>, out: &mut Vec<String>) {
    use serde_ignored::Path;
    match path {
        Path::Root => {}
        Path::Seq { parent, .. }
        | Path::Some { parent }
        | Path::NewtypeStruct { parent }
        | Path::NewtypeVariant { parent } => map_keys(parent, out),
        Path::Map { parent, key } => {
            map_keys(parent, out);
            out.push(key.clone());
        }
    }
}

/// 1-based line of the last of `keys`, each looked for as `key:` after the one before it
/// (0 when one is not found).
fn line_of(text: &str, keys: &[String]) -> usize {
    let mut at = 0;
    for key in keys {
        let found = text[at..].match_indices(key.as_str()).find(|&(i, _)| {
            let start = at + i;
            let before_ok = text[..start]
                .chars()
                .next_back()
                .is_none_or(|c| !(c.is_alphanumeric() || c == '_'));
            let after = text[start + key.len()..].trim_start();
            before_ok && after.starts_with(':')
        });
        match found {
            Some((i, _)) => at += i,
            None => return 0,
        }
    }
    text[..at].matches('\n').count() + 1
}

/// Reads the regular file at `path` as text, refusing before any read what is not a regular
/// file (a FIFO would block, `/dev/zero` never ends) or is larger than `max` bytes.
fn read_capped(path: &Path, max: u64) -> Result<String, ProjectError> {
    use std::io::Read;
    let read_err = |source| ProjectError::Read {
        path: path.to_path_buf(),
        source,
    };
    let meta = fs::metadata(path).map_err(read_err)?;
    if !meta.is_file() {
        return Err(ProjectError::NotAFile {
            path: path.to_path_buf(),
        });
    }
    if meta.len() > max {
        return Err(ProjectError::TooLarge {
            path: path.to_path_buf(),
            size: meta.len(),
            max,
        });
    }
    let file = fs::File::open(path).map_err(read_err)?;
    let mut text = String::new();
    // the file may have grown since: read no more than the limit and one byte
    let n = file
        .take(max + 1)
        .read_to_string(&mut text)
        .map_err(read_err)?;
    if n as u64 > max {
        return Err(ProjectError::TooLarge {
            path: path.to_path_buf(),
            size: n as u64,
            max,
        });
    }
    Ok(text)
}

impl Project {
    /// Parses project text of any supported version; `origin` names it in error messages.
    /// Unknown fields are ignored ([`Project::from_ron_str_checked`] names them).
    pub fn from_ron_str(text: &str, origin: &str) -> Result<Project, ProjectError> {
        Ok(Self::from_ron_str_checked(text, origin)?.0)
    }

    /// [`Project::from_ron_str`] with the fields the text holds that its version does not know
    /// (each with its path and line), for the caller to warn about.
    pub fn from_ron_str_checked(
        text: &str,
        origin: &str,
    ) -> Result<(Project, Vec<UnknownField>), ProjectError> {
        let opts = ron_options();
        let probe: VersionProbe = opts.from_str(text).map_err(|e| parse_error(origin, e))?;
        let version = probe.format_version.ok_or_else(|| ProjectError::Parse {
            origin: origin.to_string(),
            line: 1,
            column: 1,
            message: "missing field `format_version`".to_string(),
        })?;
        let unknown;
        let project = match version {
            FORMAT_VERSION => {
                let p: Project = opts.from_str(text).map_err(|e| parse_error(origin, e))?;
                unknown = unknown_fields::<Project>(text, origin);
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
                unknown = unknown_fields::<migrate::ProjectV1>(text, origin);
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
        Ok((project, unknown))
    }

    /// Reads and, when older, migrates the project at `path`. On error nothing else changes: the
    /// caller keeps whatever project it had. Relative paths inside stay relative; resolve them
    /// against [`crate::paths::base_dir_of`]`(path)`.
    /// Only a regular file of at most [`MAX_PROJECT_BYTES`] is read. Unknown fields are
    /// ignored ([`Project::load_checked`] names them).
    pub fn load(path: &Path) -> Result<Project, ProjectError> {
        Ok(Self::load_checked(path)?.0)
    }

    /// [`Project::load`] with the unknown fields of the file, each with its path and line.
    pub fn load_checked(path: &Path) -> Result<(Project, Vec<UnknownField>), ProjectError> {
        let text = read_capped(path, MAX_PROJECT_BYTES)?;
        Project::from_ron_str_checked(&text, &path.display().to_string())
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
