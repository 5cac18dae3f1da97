//! Unsaved work that survives a crash: the autosave of a document with unsaved changes (every
//! [`AUTOSAVE_INTERVAL`], to the app's data folder) and the temporary files an interrupted save
//! left beside a project. On the next start the window offers each one: recover or discard.
//!
//! One autosave slot is kept (`autosave.ron`, with the file it belongs to in
//! `autosave.origin`): a second window's autosave replaces the first's.

use super::document::Document;
use project::{Project, ProjectError};
use std::fs;
use std::path::PathBuf;
use std::time::{Duration, SystemTime};

/// How often a document with unsaved changes is written to the recovery file.
pub const AUTOSAVE_INTERVAL: Duration = Duration::from_secs(120);

/// The folder that holds the autosave.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct RecoveryStore {
    dir: PathBuf,
}

impl RecoveryStore {
    /// The store in `dir` (created on the first autosave).
    pub fn at(dir: impl Into<PathBuf>) -> Self {
        Self { dir: dir.into() }
    }

    /// The store in the platform's data folder (`~/.local/share/hula-cad/recovery` on Linux);
    /// `None` when the platform names no home folder.
    pub fn in_data_dir() -> Option<Self> {
        directories::ProjectDirs::from("", "", "hula-cad")
            .map(|d| Self::at(d.data_dir().join("recovery")))
    }

    fn project_file(&self) -> PathBuf {
        self.dir.join("autosave.ron")
    }

    fn origin_file(&self) -> PathBuf {
        self.dir.join("autosave.origin")
    }

    /// Writes `doc`'s design (atomically) with the path of the file it belongs to.
    pub fn write(&self, doc: &Document) -> Result<(), ProjectError> {
        fs::create_dir_all(&self.dir).map_err(|source| ProjectError::Write {
            path: self.dir.clone(),
            source,
        })?;
        let origin = doc
            .path
            .as_ref()
            .map(|p| p.to_string_lossy().into_owned())
            .unwrap_or_default();
        project::write_atomic(&self.origin_file(), origin.as_bytes()).map_err(|source| {
            ProjectError::Write {
                path: self.origin_file(),
                source,
            }
        })?;
        doc.project.save(&self.project_file())
    }

    /// Removes the autosave (the work was saved or deliberately dropped).
    pub fn clear(&self) {
        for f in [self.project_file(), self.origin_file()] {
            let _ = fs::remove_file(f);
        }
    }

    /// The autosave, when there is one.
    pub fn autosave(&self) -> Option<Candidate> {
        let file = self.project_file();
        let modified = fs::metadata(&file).ok()?.modified().ok()?;
        let belongs_to = fs::read_to_string(self.origin_file())
            .ok()
            .filter(|s| !s.trim().is_empty())
            .map(PathBuf::from);
        Some(Candidate {
            source: Source::Autosave(self.clone()),
            file,
            belongs_to,
            modified,
        })
    }
}

/// Where a piece of unsaved work was found.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Source {
    /// The autosave in this store.
    Autosave(RecoveryStore),
    /// A temporary file an interrupted save left beside its project.
    LeftOverTemp,
}

/// Unsaved work that can be recovered.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Candidate {
    /// Where it was found.
    pub source: Source,
    /// The file holding the design.
    pub file: PathBuf,
    /// The project file it belongs to (`None`: an untitled project).
    pub belongs_to: Option<PathBuf>,
    /// When it was written.
    pub modified: SystemTime,
}

impl Candidate {
    /// One line for the question: what, for which file, how long ago.
    pub fn describe(&self) -> String {
        let what = match self.source {
            Source::Autosave(_) => "Autosaved changes",
            Source::LeftOverTemp => "An interrupted save",
        };
        let of = self
            .belongs_to
            .as_ref()
            .map(|p| p.display().to_string())
            .unwrap_or_else(|| "an untitled project".into());
        let ago = SystemTime::now()
            .duration_since(self.modified)
            .map(|d| format_ago(d.as_secs()))
            .unwrap_or_else(|_| "just now".into());
        format!("{what} to {of}, written {ago}")
    }

    /// The document with the recovered design, belonging to its file and marked unsaved (its
    /// relative paths resolve against that file's folder, as before).
    pub fn recover(&self) -> Result<Document, ProjectError> {
        let project = Project::load(&self.file)?;
        Ok(Document::recovered(project, self.belongs_to.clone()))
    }

    /// Deletes the work (the user chose to discard it).
    pub fn discard(&self) {
        match &self.source {
            Source::Autosave(store) => store.clear(),
            Source::LeftOverTemp => {
                let _ = fs::remove_file(&self.file);
            }
        }
    }
}

fn format_ago(secs: u64) -> String {
    match secs {
        0..60 => "less than a minute ago".into(),
        60..7200 => format!("{} min ago", secs / 60),
        7200..172_800 => format!("{} hours ago", secs / 3600),
        _ => format!("{} days ago", secs / 86_400),
    }
}

/// Temporary files that interrupted saves left beside `projects` (each found once).
pub fn left_over_temps(projects: &[PathBuf]) -> Vec<Candidate> {
    let mut found: Vec<Candidate> = Vec::new();
    for p in projects {
        for file in project::left_over_temps(p) {
            if found.iter().any(|c| c.file == file) {
                continue;
            }
            let Ok(modified) = fs::metadata(&file).and_then(|m| m.modified()) else {
                continue;
            };
            found.push(Candidate {
                source: Source::LeftOverTemp,
                file,
                belongs_to: Some(p.clone()),
                modified,
            });
        }
    }
    found
}

/// Everything to offer at start: the autosave, then left-over temporary files of `recent`.
pub fn candidates(store: Option<&RecoveryStore>, recent: &[PathBuf]) -> Vec<Candidate> {
    store
        .and_then(RecoveryStore::autosave)
        .into_iter()
        .chain(left_over_temps(recent))
        .collect()
}

/// Keeps the autosave up to date: writes when the document has unsaved changes that differ
/// from the last autosave and the interval has passed; clears it once the document is clean.
#[derive(Debug, Default)]
pub struct Autosaver {
    /// Where to write (`None`: no autosave, as in tests that do not ask for it).
    pub store: Option<RecoveryStore>,
    written: Option<Project>,
    since: Option<std::time::Instant>,
}

impl Autosaver {
    /// An autosaver writing to `store`.
    pub fn new(store: Option<RecoveryStore>) -> Self {
        Self {
            store,
            written: None,
            since: None,
        }
    }

    /// Called every frame: writes or clears as needed. `Err` when a write failed (shown).
    pub fn tick(&mut self, doc: &Document, now: std::time::Instant) -> Result<(), ProjectError> {
        let Some(store) = &self.store else {
            return Ok(());
        };
        if !doc.is_dirty() {
            if self.written.take().is_some() {
                store.clear();
            }
            self.since = None;
            return Ok(());
        }
        let since = *self.since.get_or_insert(now);
        if now.duration_since(since) >= AUTOSAVE_INTERVAL
            && self.written.as_ref() != Some(&doc.project)
        {
            self.write_now(doc)?;
            self.since = Some(now);
        }
        Ok(())
    }

    /// Writes the autosave now (at once after a recovery, so the work is never only in memory).
    pub fn write_now(&mut self, doc: &Document) -> Result<(), ProjectError> {
        if let Some(store) = &self.store {
            store.write(doc)?;
            self.written = Some(doc.project.clone());
        }
        Ok(())
    }

    /// Time until the next write is due (to wake an idle window), if one is pending.
    pub fn due_in(&self, now: std::time::Instant) -> Option<Duration> {
        self.since
            .map(|s| AUTOSAVE_INTERVAL.saturating_sub(now.duration_since(s)))
    }

    /// Drops the autosave (the user discarded the changes).
    pub fn discard(&mut self) {
        if let Some(store) = &self.store {
            store.clear();
        }
        self.written = None;
        self.since = None;
    }
}

/// A fresh store in a new temp folder, for tests; the folder is removed when the returned
/// guard drops (the store's own folder inside it does not exist until the first write).
#[cfg(test)]
pub(crate) fn scratch_store(name: &str) -> (tempfile::TempDir, RecoveryStore) {
    let dir = tempfile::Builder::new()
        .prefix(&format!("hula-cad-recovery-{name}-"))
        .tempdir()
        .unwrap();
    let store = RecoveryStore::at(dir.path().join("store"));
    (dir, store)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::time::Instant;

    fn edited(doc: &mut Document, name: &str) {
        let mut p = doc.project.clone();
        p.name = name.into();
        doc.apply_edit(p, false);
    }

    #[test]
    fn autosave_waits_for_the_interval_writes_once_and_clears_when_saved() {
        let (scratch, store) = scratch_store("cycle");
        let mut saver = Autosaver::new(Some(store.clone()));
        let mut doc = Document::new();
        let t0 = Instant::now();
        saver.tick(&doc, t0).unwrap();
        assert!(
            store.autosave().is_none(),
            "a clean document is not autosaved"
        );
        edited(&mut doc, "Kahiko");
        saver.tick(&doc, t0).unwrap();
        assert!(store.autosave().is_none(), "not before the interval");
        saver.tick(&doc, t0 + AUTOSAVE_INTERVAL).unwrap();
        let c = store.autosave().expect("autosaved");
        assert_eq!(c.belongs_to, None);
        assert_eq!(c.recover().unwrap().project.name, "Kahiko");

        let file = scratch.path().join("p.ron");
        doc.save_as(&file).unwrap();
        saver.tick(&doc, t0 + AUTOSAVE_INTERVAL * 2).unwrap();
        assert!(store.autosave().is_none(), "saved: nothing to recover");
    }

    #[test]
    fn a_recovered_autosave_belongs_to_its_file_and_is_unsaved() {
        let (scratch, store) = scratch_store("origin");
        let file = scratch.path().join("p.ron");
        let mut doc = Document::new();
        doc.save_as(&file).unwrap();
        edited(&mut doc, "ʻAuana");
        store.write(&doc).unwrap();
        let c = store.autosave().unwrap();
        assert_eq!(c.belongs_to.as_deref(), Some(file.as_path()));
        assert!(
            c.describe().contains("Autosaved changes to"),
            "{}",
            c.describe()
        );
        let back = c.recover().unwrap();
        assert_eq!(back.project.name, "ʻAuana");
        assert_eq!(back.path.as_deref(), Some(file.as_path()));
        assert!(back.is_dirty(), "differs from the file on disk");
        c.discard();
        assert!(store.autosave().is_none());
    }

    #[test]
    fn a_left_over_temp_is_offered_for_its_project_and_discard_removes_it() {
        let scratch = tempfile::Builder::new()
            .prefix("hula-cad-rec-t-")
            .tempdir()
            .unwrap();
        let dir = scratch.path();
        let file = dir.join("p.ron");
        Project::default().save(&file).unwrap();
        let p = Project {
            name: "cut short".into(),
            ..Project::default()
        };
        let temp = dir.join(".p.ron.a1b2c3.tmp");
        fs::write(&temp, p.to_ron_string().unwrap()).unwrap();
        let found = candidates(None, &[file.clone(), file.clone()]);
        assert_eq!(found.len(), 1, "{found:?}");
        assert_eq!(found[0].source, Source::LeftOverTemp);
        assert_eq!(found[0].belongs_to.as_deref(), Some(file.as_path()));
        assert_eq!(found[0].recover().unwrap().project.name, "cut short");
        found[0].discard();
        assert!(!temp.exists());
    }
}
