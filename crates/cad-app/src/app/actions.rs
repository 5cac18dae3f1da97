//! File and export commands, the same for buttons, shortcuts and tests.

use super::HulaApp;
use super::dialogs::FileKind;
use super::document::Document;
use std::path::PathBuf;

/// A command of the Project panel, the menu or a shortcut.
#[derive(Clone, Debug, PartialEq)]
pub enum Action {
    /// Start over on the built-in default project.
    New,
    /// Ask for a project file and open it.
    Open,
    /// Open this project file.
    OpenPath(PathBuf),
    /// Save to the current file (asks for one the first time).
    Save,
    /// Ask for a file and save to it.
    SaveAs,
    /// Save to this file.
    SaveAsPath(PathBuf),
    /// Undo the last design edit.
    Undo,
    /// Redo an undone edit.
    Redo,
    /// Close the window.
    Quit,
    /// Ask for a file and save a PNG of the viewport.
    ExportPng,
    /// Ask for a file and export the animated skirt as .glb.
    ExportGlb,
    /// Ask for a file and write the SVG cut plan.
    ExportSvg,
    /// Ask for a file and write the cut list as text.
    ExportCutList,
}

/// The answer to "save changes first?".
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum UnsavedChoice {
    /// Save, then go on.
    Save,
    /// Go on without saving.
    Discard,
    /// Do nothing.
    Cancel,
}

impl Action {
    /// True for actions that replace or close the document (they ask about unsaved changes).
    pub fn discards_document(&self) -> bool {
        matches!(
            self,
            Action::New | Action::Open | Action::OpenPath(_) | Action::Quit
        )
    }
}

/// Key in egui-free app state for a pending viewport PNG (the screenshot needs the context).
pub(crate) fn take_png_request(app: &mut HulaApp) -> Option<PathBuf> {
    app.runtime.png_request.take()
}

fn suggested(app: &HulaApp, ext: &str) -> String {
    let stem = app
        .doc
        .path
        .as_ref()
        .and_then(|p| p.file_stem())
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "pau".into());
    format!("{stem}.{ext}")
}

/// Runs `action` now (the unsaved-changes question has been dealt with).
pub(crate) fn perform(app: &mut HulaApp, action: Action) {
    match action {
        Action::New => {
            app.replace_document(Document::new());
            app.status = "new project".into();
        }
        Action::Open => {
            if let Some(p) = app.dialogs.pick_open(FileKind::Project) {
                perform(app, Action::OpenPath(p));
            }
        }
        Action::OpenPath(path) => match Document::open(&path) {
            Ok(doc) => {
                app.replace_document(doc);
                app.remember(&path);
                app.status = format!("opened {}", path.display());
            }
            // The open project stays as it was.
            Err(e) => app.error = Some(format!("Could not open {}:\n{e}", path.display())),
        },
        Action::Save => match app.doc.save() {
            Ok(true) => {
                let p = app.doc.path.clone().unwrap_or_default();
                app.remember(&p);
                app.status = format!("saved {}", p.display());
            }
            Ok(false) => perform(app, Action::SaveAs),
            Err(e) => app.error = Some(format!("Could not save: {e}")),
        },
        Action::SaveAs => {
            let name = suggested(app, "ron");
            if let Some(p) = app.dialogs.pick_save(FileKind::Project, &name) {
                perform(app, Action::SaveAsPath(p));
            }
        }
        Action::SaveAsPath(path) => match app.doc.save_as(&path) {
            Ok(()) => {
                app.remember(&path);
                app.status = format!("saved {}", path.display());
            }
            Err(e) => app.error = Some(format!("Could not save {}: {e}", path.display())),
        },
        Action::Undo => {
            let before = app.doc.project.clone();
            if app.doc.undo() {
                app.refused = app
                    .runtime
                    .project_changed(&before, &app.doc.project, app.doc.base_dir())
                    .err();
                app.status = "undo".into();
            }
        }
        Action::Redo => {
            let before = app.doc.project.clone();
            if app.doc.redo() {
                app.refused = app
                    .runtime
                    .project_changed(&before, &app.doc.project, app.doc.base_dir())
                    .err();
                app.status = "redo".into();
            }
        }
        Action::Quit => app.close_now(),
        Action::ExportPng => {
            let name = suggested(app, "png");
            if let Some(p) = app.dialogs.pick_save(FileKind::Png, &name) {
                app.runtime.png_request = Some(p);
            }
        }
        Action::ExportGlb => {
            let name = suggested(app, "glb");
            if let Some(p) = app.dialogs.pick_save(FileKind::Glb, &name) {
                app.status = match app
                    .runtime
                    .export_glb(&app.doc.project, &app.doc.base_dir(), &p)
                {
                    Ok(msg) => msg,
                    Err(e) => {
                        app.error = Some(format!("Could not export {}: {e}", p.display()));
                        String::new()
                    }
                };
            }
        }
        Action::ExportSvg | Action::ExportCutList => {
            let svg = action == Action::ExportSvg;
            let (kind, ext) = if svg {
                (FileKind::Svg, "svg")
            } else {
                (FileKind::CutList, "txt")
            };
            let name = suggested(app, ext);
            if let Some(p) = app.dialogs.pick_save(kind, &name) {
                let Some(body) = app.runtime.body() else {
                    app.error =
                        Some("The avatar is still being built: try again in a moment.".into());
                    return;
                };
                match super::exports::write_cut_plan(&app.doc.project, &body, &p, svg, app.units) {
                    Ok(()) => app.status = format!("wrote {}", p.display()),
                    Err(e) => app.error = Some(format!("Could not write {}: {e}", p.display())),
                }
            }
        }
    }
}
