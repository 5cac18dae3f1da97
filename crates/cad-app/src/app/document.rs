//! The open document: the project, where it lives, whether it has unsaved changes, and its
//! edit history. No UI and no dialogs here, so every button's code path is testable.

use super::history::History;
use project::{Project, ProjectError, UnknownField};
use std::path::{Path, PathBuf};

/// Undo steps kept.
const UNDO_LIMIT: usize = 200;

/// The project being edited.
#[derive(Clone, Debug)]
pub struct Document {
    /// The design as it is now.
    pub project: Project,
    /// The file it was loaded from or last saved to (`None`: never saved).
    pub path: Option<PathBuf>,
    /// The design as last saved or loaded, for the unsaved-changes mark.
    saved: Project,
    history: History<Project>,
    /// The last edit recorded an undo step of its own (not folded into a drag's).
    last_edit_recorded: bool,
}

impl Default for Document {
    fn default() -> Self {
        Self::new()
    }
}

impl Document {
    /// A new, unsaved document on the built-in default project.
    pub fn new() -> Self {
        let project = Project::default();
        Self {
            saved: project.clone(),
            project,
            path: None,
            history: History::new(UNDO_LIMIT),
            last_edit_recorded: false,
        }
    }

    /// Opens a project file. On error nothing is returned and the caller keeps its document.
    pub fn open(path: &Path) -> Result<Self, ProjectError> {
        Ok(Self::open_checked(path)?.0)
    }

    /// [`Document::open`] with the fields of the file this version does not know (a typo, or a
    /// newer version's field), each with its line, for the window to show.
    pub fn open_checked(path: &Path) -> Result<(Self, Vec<UnknownField>), ProjectError> {
        let (project, unknown) = Project::load_checked(path)?;
        let doc = Self {
            saved: project.clone(),
            project,
            path: Some(path.to_path_buf()),
            history: History::new(UNDO_LIMIT),
            last_edit_recorded: false,
        };
        Ok((doc, unknown))
    }

    /// A document holding recovered work for `path` (`None`: untitled): unsaved against what
    /// is in that file now (or against the default project when there is no readable file).
    pub fn recovered(project: Project, path: Option<PathBuf>) -> Self {
        let saved = path
            .as_deref()
            .and_then(|p| Project::load(p).ok())
            .unwrap_or_default();
        Self {
            saved,
            project,
            path,
            history: History::new(UNDO_LIMIT),
            last_edit_recorded: false,
        }
    }

    /// Saves to the current path; `Ok(false)` when there is none yet (ask for one: save as).
    pub fn save(&mut self) -> Result<bool, ProjectError> {
        let Some(path) = self.path.clone() else {
            return Ok(false);
        };
        self.project.save(&path)?;
        self.saved = self.project.clone();
        Ok(true)
    }

    /// Saves to `path` and makes it the document's file.
    pub fn save_as(&mut self, path: &Path) -> Result<(), ProjectError> {
        self.project.save(path)?;
        self.path = Some(path.to_path_buf());
        self.saved = self.project.clone();
        Ok(())
    }

    /// True when the design differs from the file (or was never saved and was edited).
    pub fn is_dirty(&self) -> bool {
        self.project != self.saved
    }

    /// File name shown in the title ("untitled" before the first save).
    pub fn file_name(&self) -> String {
        self.path
            .as_ref()
            .and_then(|p| p.file_name())
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_else(|| "untitled".to_string())
    }

    /// Window title: file name, an asterisk for unsaved changes, the program name.
    pub fn title(&self) -> String {
        format!(
            "{}{} — hula-cad",
            self.file_name(),
            if self.is_dirty() { " *" } else { "" }
        )
    }

    /// Replaces the design with an edited one, recording the old state for undo.
    /// `merge` folds the change into the previous undo step (a slider still being dragged).
    pub fn apply_edit(&mut self, edited: Project, merge: bool) -> bool {
        if edited == self.project {
            return false;
        }
        let before = std::mem::replace(&mut self.project, edited);
        self.last_edit_recorded =
            (!merge || !self.history.can_undo()) && self.history.record(before);
        true
    }

    /// Takes back the last edit, which was refused: the design is `accepted` again (the state
    /// before it, or the last accepted value of a drag) and the edit leaves no undo step.
    pub fn withdraw_edit(&mut self, accepted: Project) {
        if self.last_edit_recorded {
            self.history.forget_last();
            self.last_edit_recorded = false;
        }
        self.project = accepted;
    }

    /// Undoes the last edit; false when there is none.
    pub fn undo(&mut self) -> bool {
        self.step(History::undo)
    }

    /// Redoes an undone edit; false when there is none.
    pub fn redo(&mut self) -> bool {
        self.step(History::redo)
    }

    /// Moves through the history by `step` (undo or redo); false when there is nowhere to go.
    fn step(&mut self, step: fn(&mut History<Project>, Project) -> Option<Project>) -> bool {
        match step(&mut self.history, self.project.clone()) {
            Some(p) => {
                self.project = p;
                true
            }
            None => false,
        }
    }

    /// True when there is an edit to undo.
    pub fn can_undo(&self) -> bool {
        self.history.can_undo()
    }

    /// True when there is an undone edit to redo.
    pub fn can_redo(&self) -> bool {
        self.history.can_redo()
    }

    /// Folder against which relative paths in the project resolve.
    pub fn base_dir(&self) -> PathBuf {
        match &self.path {
            Some(p) => project::paths::base_dir_of(p),
            None => std::env::current_dir().unwrap_or_else(|_| PathBuf::from(".")),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A project path in a fresh folder that is removed with the returned guard.
    fn tmp(name: &str) -> (tempfile::TempDir, PathBuf) {
        let dir = tempfile::Builder::new()
            .prefix(&format!("hula-cad-doc-{name}-"))
            .tempdir()
            .unwrap();
        let path = dir.path().join("p.ron");
        (dir, path)
    }

    #[test]
    fn edit_marks_dirty_and_save_clears_it() {
        let mut d = Document::new();
        assert!(!d.is_dirty());
        assert_eq!(d.title(), "untitled — hula-cad");
        let mut p = d.project.clone();
        p.name = "Kahiko".into();
        assert!(d.apply_edit(p, false));
        assert!(d.is_dirty() && d.title().contains('*'));
        assert!(!d.save().unwrap(), "no path yet");
        let (_dir, path) = tmp("save");
        d.save_as(&path).unwrap();
        assert!(!d.is_dirty());
        assert_eq!(d.title(), "p.ron — hula-cad");
        let back = Document::open(&path).unwrap();
        assert_eq!(back.project, d.project);
    }

    #[test]
    fn undo_returns_to_clean_and_merge_folds_steps() {
        let mut d = Document::new();
        let orig = d.project.clone();
        for (i, merge) in [(1, false), (2, true), (3, true)] {
            let mut p = d.project.clone();
            p.name = format!("edit {i}");
            d.apply_edit(p, merge);
        }
        assert!(d.undo());
        assert_eq!(d.project, orig);
        assert!(!d.is_dirty());
        assert!(!d.undo());
        assert!(d.redo());
        assert_eq!(d.project.name, "edit 3");
    }

    #[test]
    fn a_withdrawn_edit_leaves_no_undo_step() {
        let mut d = Document::new();
        let orig = d.project.clone();
        let mut p = d.project.clone();
        p.name = "kept".into();
        d.apply_edit(p.clone(), false);
        let mut refused = p.clone();
        refused.name = "refused".into();
        d.apply_edit(refused, false);
        d.withdraw_edit(p.clone());
        assert_eq!(d.project, p);
        assert!(d.undo());
        assert_eq!(d.project, orig, "one undo step: the kept edit's");
        assert!(!d.undo());
    }

    #[test]
    fn a_broken_file_is_refused() {
        let (_dir, path) = tmp("broken");
        std::fs::write(&path, "this is not ron (").unwrap();
        assert!(Document::open(&path).is_err());
    }
}
