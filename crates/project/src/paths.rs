//! Paths inside a project: imported images and avatars are stored relative to the project file's
//! folder, so a project folder can be moved or shared as a whole.

use std::path::{Component, Path, PathBuf};

/// Resolves a path stored in a project against the project's folder `base_dir`.
/// Absolute paths are returned unchanged.
pub fn resolve(base_dir: &Path, stored: &Path) -> PathBuf {
    if stored.is_absolute() {
        stored.to_path_buf()
    } else {
        base_dir.join(stored)
    }
}

/// The folder a project file's relative paths are resolved against: the file's parent, or `.`
/// for a bare file name.
pub fn base_dir_of(project_file: &Path) -> PathBuf {
    match project_file.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    }
}

/// The path to store for `target` in a project whose folder is `base_dir`: relative (with `..`
/// where needed) when both are absolute or both relative and share a root, otherwise `target`
/// unchanged. The GUI uses this when the user imports an image or avatar.
pub fn relative_to(target: &Path, base_dir: &Path) -> PathBuf {
    if target.is_absolute() != base_dir.is_absolute() {
        return target.to_path_buf();
    }
    let t: Vec<Component> = normalise(target);
    let b: Vec<Component> = normalise(base_dir);
    // A different prefix (Windows drive) or root cannot be expressed relatively.
    if let (Some(Component::Prefix(x)), Some(Component::Prefix(y))) = (t.first(), b.first())
        && x != y
    {
        return target.to_path_buf();
    }
    let common = t.iter().zip(&b).take_while(|(x, y)| x == y).count();
    if b[common..]
        .iter()
        .any(|c| matches!(c, Component::ParentDir))
    {
        // The base climbs out of the common part; no relative path can be formed without
        // knowing the real folders.
        return target.to_path_buf();
    }
    let mut out = PathBuf::new();
    for _ in common..b.len() {
        out.push("..");
    }
    for c in &t[common..] {
        out.push(c.as_os_str());
    }
    if out.as_os_str().is_empty() {
        out.push(".");
    }
    out
}

/// Components without `.` and with `a/..` pairs folded where possible.
fn normalise(p: &Path) -> Vec<Component<'_>> {
    let mut out: Vec<Component> = Vec::new();
    for c in p.components() {
        match c {
            Component::CurDir => {}
            Component::ParentDir => match out.last() {
                Some(Component::Normal(_)) => {
                    out.pop();
                }
                _ => out.push(c),
            },
            _ => out.push(c),
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn resolves_relative_and_keeps_absolute() {
        let base = Path::new("/home/u/skirts");
        assert_eq!(
            resolve(base, Path::new("img/tapa.png")),
            Path::new("/home/u/skirts/img/tapa.png")
        );
        assert_eq!(
            resolve(base, Path::new("/tmp/a.glb")),
            Path::new("/tmp/a.glb")
        );
    }

    #[test]
    fn relative_paths_climb_with_dotdot() {
        let base = Path::new("/home/u/skirts/red");
        assert_eq!(
            relative_to(Path::new("/home/u/skirts/red/p.png"), base),
            Path::new("p.png")
        );
        assert_eq!(
            relative_to(Path::new("/home/u/avatars/a.glb"), base),
            Path::new("../../avatars/a.glb")
        );
        // and resolving gives back the same file
        let rel = relative_to(Path::new("/home/u/avatars/a.glb"), base);
        let back = resolve(base, &rel);
        assert_eq!(
            normalise(&back),
            normalise(Path::new("/home/u/avatars/a.glb"))
        );
    }

    #[test]
    fn base_dir_of_bare_name_is_dot() {
        assert_eq!(base_dir_of(Path::new("p.ron")), Path::new("."));
        assert_eq!(base_dir_of(Path::new("a/p.ron")), Path::new("a"));
    }
}
