//! File dialogs behind a trait, so the window uses rfd and tests script the answers.

use std::path::PathBuf;

/// What a dialog is for (decides its title and filters).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FileKind {
    /// A hula-cad project (.ron).
    Project,
    /// A print image (.png, .jpg).
    Image,
    /// A skinned glTF avatar (.glb, .gltf).
    Avatar,
    /// A PNG screenshot of the viewport.
    Png,
    /// The animated skirt (.glb).
    Glb,
    /// The SVG cut plan.
    Svg,
    /// The cut list (.txt).
    CutList,
}

impl FileKind {
    /// Filter name and extensions.
    pub fn filter(self) -> (&'static str, &'static [&'static str]) {
        match self {
            FileKind::Project => ("hula-cad project", &["ron"]),
            FileKind::Image => ("Image", &["png", "jpg", "jpeg"]),
            FileKind::Avatar => ("glTF avatar", &["glb", "gltf"]),
            FileKind::Png => ("PNG image", &["png"]),
            FileKind::Glb => ("glTF binary", &["glb"]),
            FileKind::Svg => ("SVG drawing", &["svg"]),
            FileKind::CutList => ("Text", &["txt"]),
        }
    }
}

/// Asks the user for files. `None` means cancelled (or no dialog available).
pub trait Dialogs {
    /// A file to read.
    fn pick_open(&mut self, kind: FileKind) -> Option<PathBuf>;
    /// A file to write, starting from `suggested_name`.
    fn pick_save(&mut self, kind: FileKind, suggested_name: &str) -> Option<PathBuf>;
}

/// Native dialogs through rfd (the XDG desktop portal on Linux). With no portal running rfd
/// answers `None` at once, like Cancel; that is logged so the user learns why nothing opened.
#[derive(Debug, Default)]
pub struct RfdDialogs;

impl Dialogs for RfdDialogs {
    fn pick_open(&mut self, kind: FileKind) -> Option<PathBuf> {
        let (name, ext) = kind.filter();
        let r = rfd::FileDialog::new().add_filter(name, ext).pick_file();
        if r.is_none() {
            eprintln!(
                "hula-cad: no file chosen (cancelled, or no desktop file-dialog portal is running)"
            );
        }
        r
    }

    fn pick_save(&mut self, kind: FileKind, suggested_name: &str) -> Option<PathBuf> {
        let (name, ext) = kind.filter();
        let r = rfd::FileDialog::new()
            .add_filter(name, ext)
            .set_file_name(suggested_name)
            .save_file();
        if r.is_none() {
            eprintln!(
                "hula-cad: no file chosen (cancelled, or no desktop file-dialog portal is running)"
            );
        }
        r
    }
}
