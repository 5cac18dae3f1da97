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
                migrate::v1_to_v2(old)
                    .and_then(migrate::v2_to_v3)
                    .map_err(|problem| ProjectError::Migration {
                        origin: origin.to_string(),
                        version: 1,
                        problem,
                    })?
            }
            2 => {
                // version 2 is version 3's schema without the layers' own styles
                let old: Project = opts.from_str(text).map_err(|e| parse_error(origin, e))?;
                unknown = unknown_fields::<Project>(text, origin);
                migrate::v2_to_v3(old).map_err(|problem| ProjectError::Migration {
                    origin: origin.to_string(),
                    version: 2,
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

    /// Saves atomically: the text goes to a temporary file with a unique name beside the real
    /// file (a symlink is followed to its target, so the link stays and the target is
    /// updated), is flushed to disk, renamed over it, and the folder is synced. If anything
    /// fails, an existing file is untouched. See [`write_atomic`].
    pub fn save(&self, path: &Path) -> Result<(), ProjectError> {
        let text = self.to_ron_string()?;
        write_atomic(path, text.as_bytes()).map_err(|source| ProjectError::Write {
            path: path.to_path_buf(),
            source,
        })
    }
}

/// Most symbolic links followed from a saved path to its target (as Linux's `ELOOP` limit).
const MAX_SYMLINK_HOPS: usize = 40;

/// The file a save to `path` really writes: `path` itself, or, when it is a symbolic link (or
/// a chain of them), the file it points to, which need not exist yet.
pub fn save_target(path: &Path) -> io::Result<PathBuf> {
    let mut target = path.to_path_buf();
    for _ in 0..MAX_SYMLINK_HOPS {
        match fs::symlink_metadata(&target) {
            Ok(meta) if meta.file_type().is_symlink() => {
                let link = fs::read_link(&target)?;
                target = match target.parent() {
                    Some(dir) if link.is_relative() => dir.join(link),
                    _ => link,
                };
            }
            Ok(_) => return Ok(target),
            Err(e) if e.kind() == io::ErrorKind::NotFound => return Ok(target),
            Err(e) => return Err(e),
        }
    }
    Err(io::Error::other(format!(
        "more than {MAX_SYMLINK_HOPS} symbolic links from {}",
        path.display()
    )))
}

/// Folder of `path` as a path that can be opened ("." for a bare file name).
fn folder_of(path: &Path) -> &Path {
    match path.parent() {
        Some(dir) if !dir.as_os_str().is_empty() => dir,
        _ => Path::new("."),
    }
}

/// Name of `path`'s file, or an error when it names none (`/`, `..`).
fn file_name_of(path: &Path) -> io::Result<String> {
    path.file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .ok_or_else(|| io::Error::new(io::ErrorKind::InvalidInput, "the path names no file"))
}

/// Temporary files that a save to `path` (after following symlinks) left behind when it was
/// interrupted: `.<name>.<random>.tmp` (and the older fixed `.<name>.tmp`) beside the target,
/// newest first. A save in progress in another process shows here too for a moment.
pub fn left_over_temps(path: &Path) -> Vec<PathBuf> {
    let Ok(target) = save_target(path) else {
        return Vec::new();
    };
    let Ok(name) = file_name_of(&target) else {
        return Vec::new();
    };
    let (prefix, suffix) = (format!(".{name}."), ".tmp");
    let Ok(entries) = fs::read_dir(folder_of(&target)) else {
        return Vec::new();
    };
    let mut found: Vec<(std::time::SystemTime, PathBuf)> = entries
        .flatten()
        .filter(|e| {
            let n = e.file_name().to_string_lossy().into_owned();
            n == format!(".{name}.tmp")
                || (n.len() > prefix.len() + suffix.len()
                    && n.starts_with(&prefix)
                    && n.ends_with(suffix))
        })
        .filter_map(|e| {
            let meta = e.metadata().ok()?;
            meta.is_file()
                .then(|| (meta.modified().unwrap_or(std::time::UNIX_EPOCH), e.path()))
        })
        .collect();
    found.sort_by_key(|(modified, _)| std::cmp::Reverse(*modified));
    found.into_iter().map(|(_, p)| p).collect()
}

/// Writes `bytes` to `path` atomically: readers see the old or the new content, never a
/// half-written file. See [`write_atomic_with`].
pub fn write_atomic(path: &Path, bytes: &[u8]) -> io::Result<()> {
    write_atomic_with(path, |f| f.write_all(bytes))
}

/// Writes a file atomically with `write`: a symbolic link at `path` is followed to its target
/// (the link stays a link); a temporary file with a unique name (`.<name>.<random>.tmp`) is
/// created beside the target with the target's permissions, filled by `write`, synced, renamed
/// over the target, and then the folder is synced so the rename itself survives a power cut.
/// On any error before the rename the temporary file is removed and the target is unchanged.
pub fn write_atomic_with(
    path: &Path,
    write: impl FnOnce(&mut fs::File) -> io::Result<()>,
) -> io::Result<()> {
    let target = save_target(path)?;
    let name = file_name_of(&target)?;
    let folder = folder_of(&target);
    let mut tmp = tempfile::Builder::new()
        .prefix(&format!(".{name}."))
        .suffix(".tmp")
        .tempfile_in(folder)?;
    if let Ok(meta) = fs::metadata(&target) {
        tmp.as_file().set_permissions(meta.permissions())?;
    }
    write(tmp.as_file_mut())?;
    tmp.as_file().sync_all()?;
    // On error the temporary file is dropped, which removes it.
    tmp.persist(&target).map_err(|e| e.error)?;
    sync_folder(folder)
}

/// Flushes a folder's entries (a rename in it) to disk. Filesystems that cannot sync a folder
/// (some network mounts) answer "unsupported", which is not an error of the save.
fn sync_folder(folder: &Path) -> io::Result<()> {
    #[cfg(unix)]
    {
        match fs::File::open(folder).and_then(|d| d.sync_all()) {
            Err(e)
                if matches!(
                    e.kind(),
                    io::ErrorKind::InvalidInput | io::ErrorKind::Unsupported
                ) => {}
            other => other?,
        }
    }
    #[cfg(not(unix))]
    let _ = folder;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A fresh folder for a test's files, removed when the returned guard drops.
    fn scratch(name: &str) -> tempfile::TempDir {
        tempfile::Builder::new()
            .prefix(&format!("project-file-{name}-"))
            .tempdir()
            .unwrap()
    }

    #[test]
    fn a_writer_that_fails_leaves_the_old_file_and_no_temp() {
        let scratch = scratch("fail");
        let dir = scratch.path();
        let path = dir.join("p.ron");
        fs::write(&path, "old").unwrap();
        let e = write_atomic_with(&path, |f| {
            f.write_all(b"half")?;
            Err(io::Error::other("disk full"))
        })
        .unwrap_err();
        assert_eq!(e.to_string(), "disk full");
        assert_eq!(fs::read_to_string(&path).unwrap(), "old");
        assert!(left_over_temps(&path).is_empty());
        assert_eq!(fs::read_dir(dir).unwrap().count(), 1, "only p.ron");
    }

    #[test]
    fn two_saves_use_different_temp_names() {
        let scratch = scratch("unique");
        let dir = scratch.path();
        let path = dir.join("p.ron");
        let mut names = Vec::new();
        for _ in 0..2 {
            write_atomic_with(&path, |f| {
                names.push(
                    fs::read_dir(dir)
                        .unwrap()
                        .flatten()
                        .map(|e| e.path())
                        .collect::<Vec<_>>(),
                );
                f.write_all(b"x")
            })
            .unwrap();
        }
        let temp = |seen: &Vec<PathBuf>| {
            seen.iter()
                .find(|p| p.extension().is_some_and(|e| e == "tmp"))
                .cloned()
                .expect("a temp file while writing")
        };
        let (a, b) = (temp(&names[0]), temp(&names[1]));
        assert_ne!(a, b);
        for t in [&a, &b] {
            let n = t.file_name().unwrap().to_string_lossy().into_owned();
            assert!(n.starts_with(".p.ron.") && n.ends_with(".tmp"), "{n}");
            assert!(!t.exists(), "renamed away");
        }
    }

    #[cfg(unix)]
    #[test]
    fn saving_through_a_symlink_updates_the_target_and_keeps_the_link() {
        use std::os::unix::fs::{PermissionsExt, symlink};
        let scratch = scratch("symlink");
        let dir = scratch.path();
        fs::create_dir_all(dir.join("real")).unwrap();
        let target = dir.join("real/p.ron");
        fs::write(&target, "old").unwrap();
        fs::set_permissions(&target, fs::Permissions::from_mode(0o640)).unwrap();
        // a relative link, through a second link
        let link = dir.join("link.ron");
        symlink("real/p.ron", &link).unwrap();
        let link2 = dir.join("link2.ron");
        symlink(&link, &link2).unwrap();
        assert_eq!(save_target(&link2).unwrap(), dir.join("real/p.ron"));

        write_atomic(&link2, b"new").unwrap();
        assert!(
            fs::symlink_metadata(&link)
                .unwrap()
                .file_type()
                .is_symlink()
        );
        assert!(
            fs::symlink_metadata(&link2)
                .unwrap()
                .file_type()
                .is_symlink()
        );
        assert_eq!(fs::read_to_string(&target).unwrap(), "new");
        let mode = fs::metadata(&target).unwrap().permissions().mode() & 0o777;
        assert_eq!(mode, 0o640, "the target keeps its permissions");
        assert_eq!(
            fs::read_dir(dir).unwrap().count(),
            3,
            "no temp left beside the links"
        );
        assert_eq!(fs::read_dir(dir.join("real")).unwrap().count(), 1);
    }

    #[cfg(unix)]
    #[test]
    fn a_dangling_symlink_creates_its_target_and_a_loop_is_refused() {
        use std::os::unix::fs::symlink;
        let scratch = scratch("dangling");
        let dir = scratch.path();
        let link = dir.join("p.ron");
        symlink(dir.join("new.ron"), &link).unwrap();
        write_atomic(&link, b"made").unwrap();
        assert_eq!(fs::read_to_string(dir.join("new.ron")).unwrap(), "made");
        assert!(
            fs::symlink_metadata(&link)
                .unwrap()
                .file_type()
                .is_symlink()
        );

        let (a, b) = (dir.join("a.ron"), dir.join("b.ron"));
        symlink(&b, &a).unwrap();
        symlink(&a, &b).unwrap();
        assert!(write_atomic(&a, b"x").is_err());
    }

    #[test]
    fn left_over_temps_are_found_newest_first() {
        let scratch = scratch("leftover");
        let dir = scratch.path();
        let path = dir.join("p.ron");
        fs::write(&path, "saved").unwrap();
        let old = dir.join(".p.ron.tmp");
        fs::write(&old, "older").unwrap();
        std::thread::sleep(std::time::Duration::from_millis(20));
        let new = dir.join(".p.ron.Ab12Cd.tmp");
        fs::write(&new, "newer").unwrap();
        fs::write(dir.join(".q.ron.Zz.tmp"), "another file's").unwrap();
        assert_eq!(left_over_temps(&path), vec![new, old]);
    }
}
