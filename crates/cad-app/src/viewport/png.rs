//! Writing the viewport's pixels as a PNG file (the window's screenshot and `hula-cad render`).

use std::path::{Path, PathBuf};

/// Why a PNG could not be written.
#[derive(Debug, thiserror::Error)]
pub enum PngError {
    /// The pixels are not `width * height` RGBA8 values.
    #[error("cannot write {}: pixel buffer has the wrong size", path.display())]
    WrongSize {
        /// The file asked for.
        path: PathBuf,
        /// Width, pixels.
        width: u32,
        /// Height, pixels.
        height: u32,
        /// Bytes given (`width * height * 4` expected).
        bytes: usize,
    },
    /// Encoding or writing the file failed.
    #[error("cannot write {}: {source}", path.display())]
    Write {
        /// The file asked for.
        path: PathBuf,
        /// What the image encoder or the file system said.
        source: image::ImageError,
    },
}

/// Writes an RGBA8 image, `width` x `height` pixels, top row first, as a PNG file.
pub fn write_png(path: &Path, width: u32, height: u32, rgba: Vec<u8>) -> Result<(), PngError> {
    let bytes = rgba.len();
    let img =
        image::RgbaImage::from_raw(width, height, rgba).ok_or_else(|| PngError::WrongSize {
            path: path.to_path_buf(),
            width,
            height,
            bytes,
        })?;
    // encoded in memory and written with one checked write: a buffered file writer would drop
    // the error of its last flush (a full disk, /dev/full) and report success
    let mut encoded = std::io::Cursor::new(Vec::new());
    let write_err = |source| PngError::Write {
        path: path.to_path_buf(),
        source,
    };
    img.write_to(&mut encoded, image::ImageFormat::Png)
        .map_err(write_err)?;
    std::fs::write(path, encoded.into_inner()).map_err(|e| write_err(image::ImageError::IoError(e)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_short_buffer_is_refused_and_a_full_one_written() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("two.png");
        let e = write_png(&path, 2, 1, vec![0; 7]).unwrap_err();
        assert!(matches!(e, PngError::WrongSize { bytes: 7, .. }), "{e}");
        assert!(e.to_string().ends_with("pixel buffer has the wrong size"));
        write_png(&path, 2, 1, vec![10, 20, 30, 255, 40, 50, 60, 255]).unwrap();
        let back = image::open(&path).unwrap().to_rgba8();
        assert_eq!(back.get_pixel(1, 0).0, [40, 50, 60, 255]);
    }
}
