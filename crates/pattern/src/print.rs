//! Prints: procedural textures for the prints hula costumes use (Polynesian floral / hibiscus,
//! palaka plaid, tapa geometrics, stripes, a border along the hem, solid) in the maker's colours,
//! and imported PNG/JPEG images, each with a physical repeat size in centimetres.
//!
//! A texture tile covers `repeat_cm` of fabric. Mesh UVs are in fabric centimetres (u along the
//! circumference from the seam, v up from the finished hem), so [`PrintTexture::tex_coord`] maps a
//! UV to texture coordinates and a 10 cm flower is 10 cm on the skirt whatever the mesh.

use crate::error::DesignError;
use image::{Rgba, RgbaImage};
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;
use std::path::{Path, PathBuf};

/// An sRGB colour, 8 bits per channel.
pub type Rgb = [u8; 3];

/// Which print.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum PrintPattern {
    /// One colour (the ground).
    Solid,
    /// Polynesian floral: hibiscus flowers (primary) with leaves (secondary) on the ground.
    Hibiscus,
    /// Palaka: the indigo-and-white woven plaid (primary lines on the ground).
    Palaka,
    /// Tapa geometrics: bands of triangles, diamonds and dots in earth tones.
    Tapa,
    /// Stripes: `count` primary stripes per repeat, each with a thin secondary line.
    Stripes {
        /// Stripes run around the skirt (true) or down it (false).
        horizontal: bool,
        /// Primary stripes per repeat (≥ 1).
        count: u32,
    },
    /// A border print anchored at the hem: the tile is the border band; above it, plain ground.
    HemBorder,
    /// An imported PNG or JPEG; `repeat_cm` is its printed size. Relative paths resolve against
    /// the directory given to [`render_print_in`] (the project's folder).
    Image {
        /// The image file.
        path: PathBuf,
    },
}

/// A print: pattern, colours and the size of one repeat on the fabric.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PrintSpec {
    /// The pattern.
    pub pattern: PrintPattern,
    /// Background colour.
    pub ground: Rgb,
    /// Main motif colour.
    pub primary: Rgb,
    /// Accent colour.
    pub secondary: Rgb,
    /// Size of one repeat on the fabric, cm: [along the circumference, up the skirt]. For a
    /// hem border the second value is the height of the border band.
    pub repeat_cm: [f64; 2],
}

impl Default for PrintSpec {
    /// White hibiscus on green, 20 cm repeat (domain notes 1.5: "white hibiscus on greens").
    fn default() -> Self {
        Self::hibiscus([24, 110, 60], [250, 250, 245], [120, 190, 90], 20.0)
    }
}

/// How the texture repeats up the skirt.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum VerticalRepeat {
    /// Tiles in both directions.
    Tile,
    /// Tiles around the skirt only; above the band the top row of the texture (plain ground)
    /// continues (clamp the sampler in t).
    ClampAboveHem,
}

/// A rendered print tile with its physical size.
#[derive(Clone, Debug)]
pub struct PrintTexture {
    /// The tile, seamless in u (and in v when `vertical` is `Tile`).
    pub image: RgbaImage,
    /// Fabric covered by the tile, cm: [u, v].
    pub repeat_cm: [f64; 2],
    /// How it repeats up the skirt.
    pub vertical: VerticalRepeat,
}

impl PrintTexture {
    /// Texture coordinates (s, t) (origin at the image's top left, 1 = one tile) of a fabric
    /// point `uv_cm` = [cm along the circumference, cm up from the hem]. s is unbounded
    /// (repeat the sampler); t is unbounded for `Tile` and within [0, 1] for `ClampAboveHem`.
    pub fn tex_coord(&self, uv_cm: [f64; 2]) -> [f32; 2] {
        let s = uv_cm[0] / self.repeat_cm[0];
        let up = uv_cm[1] / self.repeat_cm[1];
        let t = match self.vertical {
            VerticalRepeat::Tile => -up,
            VerticalRepeat::ClampAboveHem => 1.0 - up.clamp(0.0, 1.0),
        };
        [s as f32, t as f32]
    }

    /// Pixels per cm of the tile, [u, v].
    pub fn px_per_cm(&self) -> [f64; 2] {
        [
            self.image.width() as f64 / self.repeat_cm[0],
            self.image.height() as f64 / self.repeat_cm[1],
        ]
    }

    /// The colour at fabric point `uv_cm` (nearest pixel; for swatches and tests).
    pub fn sample(&self, uv_cm: [f64; 2]) -> Rgba<u8> {
        let [s, t] = self.tex_coord(uv_cm);
        let (w, h) = (self.image.width(), self.image.height());
        let x = ((s as f64).rem_euclid(1.0) * w as f64) as u32 % w;
        let y = match self.vertical {
            VerticalRepeat::Tile => ((t as f64).rem_euclid(1.0) * h as f64) as u32 % h,
            VerticalRepeat::ClampAboveHem => ((t as f64 * h as f64) as u32).min(h - 1),
        };
        *self.image.get_pixel(x, y)
    }

    /// A swatch of `width_cm` × `height_cm` of fabric (hem at the bottom edge) at the tile's
    /// resolution, as it would look cut from the skirt.
    pub fn swatch(&self, width_cm: f64, height_cm: f64) -> RgbaImage {
        let [px, py] = self.px_per_cm();
        let (w, h) = (
            (width_cm * px).round().max(1.0) as u32,
            (height_cm * py).round().max(1.0) as u32,
        );
        RgbaImage::from_fn(w, h, |x, y| {
            let u = (x as f64 + 0.5) / px;
            let v = height_cm - (y as f64 + 0.5) / py;
            self.sample([u, v])
        })
    }
}

/// A print that cannot be rendered.
#[derive(Debug, thiserror::Error)]
pub enum PrintError {
    /// A parameter is out of range.
    #[error("print.{field}: {message}")]
    Invalid {
        /// Field name.
        field: &'static str,
        /// What is wrong.
        message: String,
    },
    /// The image file could not be read or decoded.
    #[error("print image {path}: {message}")]
    Image {
        /// The file.
        path: PathBuf,
        /// Why it failed.
        message: String,
    },
}

/// Largest tile side, px.
pub const MAX_TILE_PX: u32 = 8192;

impl PrintSpec {
    /// Hibiscus print with a `repeat_cm` square repeat (a flower is about 0.4 × repeat across).
    pub fn hibiscus(ground: Rgb, primary: Rgb, secondary: Rgb, repeat_cm: f64) -> Self {
        Self {
            pattern: PrintPattern::Hibiscus,
            ground,
            primary,
            secondary,
            repeat_cm: [repeat_cm; 2],
        }
    }

    /// Indigo-and-white palaka with a square `check_cm` repeat.
    pub fn palaka(check_cm: f64) -> Self {
        Self {
            pattern: PrintPattern::Palaka,
            ground: [28, 42, 110],
            primary: [245, 245, 245],
            secondary: [90, 110, 170],
            repeat_cm: [check_cm; 2],
        }
    }

    /// Tapa geometrics in ochre and earth tones.
    pub fn tapa(repeat_cm: f64) -> Self {
        Self {
            pattern: PrintPattern::Tapa,
            ground: [214, 190, 150],
            primary: [92, 52, 30],
            secondary: [160, 82, 40],
            repeat_cm: [repeat_cm; 2],
        }
    }

    /// One colour.
    pub fn solid(colour: Rgb) -> Self {
        Self {
            pattern: PrintPattern::Solid,
            ground: colour,
            primary: colour,
            secondary: colour,
            repeat_cm: [10.0; 2],
        }
    }

    /// An imported image printed `size_cm` large.
    pub fn image(path: impl Into<PathBuf>, size_cm: [f64; 2]) -> Self {
        Self {
            pattern: PrintPattern::Image { path: path.into() },
            ground: [255; 3],
            primary: [0; 3],
            secondary: [0; 3],
            repeat_cm: size_cm,
        }
    }

    /// How the pattern repeats up the skirt.
    pub fn vertical_repeat(&self) -> VerticalRepeat {
        match self.pattern {
            PrintPattern::HemBorder => VerticalRepeat::ClampAboveHem,
            _ => VerticalRepeat::Tile,
        }
    }

    /// Checks sizes and counts.
    pub fn validate(&self) -> Result<(), DesignError> {
        let err = |f: &str, m: String| DesignError::new(format!("print.{f}"), m);
        for (i, r) in self.repeat_cm.iter().enumerate() {
            if !r.is_finite() || *r <= 0.0 || *r > 1000.0 {
                return Err(err(
                    &format!("repeat_cm[{i}]"),
                    format!("must be in (0, 1000] cm, got {r}"),
                ));
            }
        }
        if let PrintPattern::Stripes { count: 0, .. } = self.pattern {
            return Err(err(
                "pattern.count",
                "at least one stripe per repeat".into(),
            ));
        }
        Ok(())
    }
}

/// Renders one tile of `spec` at `px_per_cm`; image paths resolve against the working directory.
pub fn render_print(spec: &PrintSpec, px_per_cm: f64) -> Result<PrintTexture, PrintError> {
    render_print_in(spec, px_per_cm, Path::new("."))
}

/// Renders one tile of `spec` at `px_per_cm`, resolving a relative image path against `base`.
pub fn render_print_in(
    spec: &PrintSpec,
    px_per_cm: f64,
    base: &Path,
) -> Result<PrintTexture, PrintError> {
    spec.validate().map_err(|e| PrintError::Invalid {
        field: "spec",
        message: e.to_string(),
    })?;
    if !px_per_cm.is_finite() || px_per_cm <= 0.0 {
        return Err(PrintError::Invalid {
            field: "px_per_cm",
            message: format!("must be positive, got {px_per_cm}"),
        });
    }
    let [rw, rh] = spec.repeat_cm;
    let (w, h) = (
        (rw * px_per_cm).round().max(1.0),
        (rh * px_per_cm).round().max(1.0),
    );
    if w > MAX_TILE_PX as f64 || h > MAX_TILE_PX as f64 {
        return Err(PrintError::Invalid {
            field: "px_per_cm",
            message: format!("a {w}×{h} px tile is larger than {MAX_TILE_PX} px"),
        });
    }
    let (w, h) = (w as u32, h as u32);
    let image = match &spec.pattern {
        PrintPattern::Image { path } => {
            let full = if path.is_absolute() {
                path.clone()
            } else {
                base.join(path)
            };
            check_image_file(&full)?;
            let img = image::ImageReader::open(&full)
                .map_err(|e| PrintError::Image {
                    path: full.clone(),
                    message: e.to_string(),
                })?
                .with_guessed_format()
                .map_err(|e| PrintError::Image {
                    path: full.clone(),
                    message: e.to_string(),
                })?
                .decode()
                .map_err(|e| PrintError::Image {
                    path: full.clone(),
                    message: e.to_string(),
                })?;
            image::imageops::resize(&img.to_rgba8(), w, h, image::imageops::FilterType::Triangle)
        }
        _ => procedural(spec, w, h),
    };
    Ok(PrintTexture {
        image,
        repeat_cm: spec.repeat_cm,
        vertical: spec.vertical_repeat(),
    })
}

/// Largest print image file read, bytes (256 MiB).
pub const MAX_IMAGE_BYTES: u64 = 256 << 20;

/// Refuses, before opening, what is not a regular file (a FIFO would block, a device never
/// ends) and a file over [`MAX_IMAGE_BYTES`].
fn check_image_file(path: &Path) -> Result<(), PrintError> {
    let err = |message: String| PrintError::Image {
        path: path.to_path_buf(),
        message,
    };
    let meta = std::fs::metadata(path).map_err(|e| err(e.to_string()))?;
    if !meta.is_file() {
        return Err(err("not a regular file".into()));
    }
    if meta.len() > MAX_IMAGE_BYTES {
        return Err(err(format!(
            "{} bytes is more than a print image can be ({MAX_IMAGE_BYTES} bytes)",
            meta.len()
        )));
    }
    Ok(())
}

fn mix(a: [f64; 3], b: [f64; 3], t: f64) -> [f64; 3] {
    [
        a[0] + (b[0] - a[0]) * t,
        a[1] + (b[1] - a[1]) * t,
        a[2] + (b[2] - a[2]) * t,
    ]
}

fn f(c: Rgb) -> [f64; 3] {
    [c[0] as f64, c[1] as f64, c[2] as f64]
}

/// Renders a procedural tile with 3×3 supersampling; the pattern functions take the position
/// in the tile in cm (x along u, y downwards from the tile's top) and the repeat size.
fn procedural(spec: &PrintSpec, w: u32, h: u32) -> RgbaImage {
    const SS: u32 = 3;
    let [rw, rh] = spec.repeat_cm;
    RgbaImage::from_fn(w, h, |px, py| {
        let mut acc = [0.0; 3];
        for sy in 0..SS {
            for sx in 0..SS {
                let x = (px as f64 + (sx as f64 + 0.5) / SS as f64) / w as f64 * rw;
                let y = (py as f64 + (sy as f64 + 0.5) / SS as f64) / h as f64 * rh;
                let c = colour_at(spec, x, y);
                for k in 0..3 {
                    acc[k] += c[k];
                }
            }
        }
        let n = (SS * SS) as f64;
        Rgba([
            (acc[0] / n).round() as u8,
            (acc[1] / n).round() as u8,
            (acc[2] / n).round() as u8,
            255,
        ])
    })
}

/// Offset from motif centre (cx, cy) (fractions of the tile) to (x, y), wrapped to the nearest
/// copy of the tile, in cm.
fn wrapped(x: f64, y: f64, cx: f64, cy: f64, rw: f64, rh: f64) -> (f64, f64) {
    let dx = (x / rw - cx + 0.5).rem_euclid(1.0) - 0.5;
    let dy = (y / rh - cy + 0.5).rem_euclid(1.0) - 0.5;
    (dx * rw, dy * rh)
}

/// A five-petal hibiscus of radius `r` cm at offset (dx, dy), rotated by `rot`: Some(colour).
fn hibiscus_flower(
    dx: f64,
    dy: f64,
    r: f64,
    rot: f64,
    petal: [f64; 3],
    accent: [f64; 3],
) -> Option<[f64; 3]> {
    let d = (dx * dx + dy * dy).sqrt();
    if d > r {
        return None;
    }
    let th = dy.atan2(dx) - rot;
    // stamen: a thin column from the centre along `rot`, with a knob at its end
    let (sx, sy) = (rot.cos(), rot.sin());
    let along = dx * sx + dy * sy;
    let across = (-dx * sy + dy * sx).abs();
    let knob = ((dx - 0.85 * r * sx).powi(2) + (dy - 0.85 * r * sy).powi(2)).sqrt();
    if knob < 0.07 * r || (along > 0.0 && along < 0.8 * r && across < 0.025 * r) {
        return Some(accent);
    }
    let lobes = (2.5 * th).cos().abs();
    let edge = r * (0.55 + 0.45 * lobes.powf(0.7));
    if d > edge {
        return None;
    }
    if d < 0.16 * r {
        return Some(mix(petal, [120.0, 0.0, 30.0], 0.7));
    }
    // petals darken towards the throat, with faint veins
    let vein = ((th * 5.0).sin() * 0.5 + 0.5) * 0.08;
    let throat = (1.0 - (d / edge)).powi(2) * 0.45;
    Some(mix(petal, [140.0, 10.0, 40.0], throat + vein))
}

/// A pointed leaf along direction `rot`, length `l`, at offset (dx, dy).
fn leaf(dx: f64, dy: f64, l: f64, rot: f64) -> Option<f64> {
    let (c, s) = (rot.cos(), rot.sin());
    let a = dx * c + dy * s;
    let b = -dx * s + dy * c;
    if !(0.0..=l).contains(&a) {
        return None;
    }
    let half = 0.22 * l * (PI * a / l).sin();
    if b.abs() <= half {
        Some(if b.abs() < 0.015 * l { 0.5 } else { 1.0 })
    } else {
        None
    }
}

fn hibiscus(spec: &PrintSpec, x: f64, y: f64) -> [f64; 3] {
    let [rw, rh] = spec.repeat_cm;
    let size = rw.min(rh);
    let (ground, petal, leafc) = (f(spec.ground), f(spec.primary), f(spec.secondary));
    let flowers = [(0.27, 0.30, 0.21, 0.4), (0.77, 0.78, 0.18, 2.3)];
    for &(cx, cy, r, rot) in &flowers {
        let (dx, dy) = wrapped(x, y, cx, cy, rw, rh);
        if let Some(c) = hibiscus_flower(dx, dy, r * size, rot, petal, leafc) {
            return c;
        }
    }
    let leaves = [
        (0.27, 0.30, 0.34, 2.6),
        (0.27, 0.30, 0.30, 4.4),
        (0.77, 0.78, 0.3, 5.3),
        (0.77, 0.78, 0.26, 0.6),
    ];
    for &(cx, cy, l, rot) in &leaves {
        let (dx, dy) = wrapped(x, y, cx, cy, rw, rh);
        if let Some(v) = leaf(dx, dy, l * size, rot) {
            return mix(ground, leafc, 0.75 * v);
        }
    }
    ground
}

fn palaka(spec: &PrintSpec, x: f64, y: f64) -> [f64; 3] {
    let [rw, rh] = spec.repeat_cm;
    let band = |t: f64| -> f64 {
        // a wide white band, a thin one, and a mid-tone line between
        if t < 0.10 || (0.50..0.53).contains(&t) {
            1.0
        } else if (0.30..0.32).contains(&t) || (0.72..0.74).contains(&t) {
            0.5
        } else {
            0.0
        }
    };
    let warp = band(x / rw);
    let weft = band(y / rh);
    let (g, p) = (f(spec.ground), f(spec.primary));
    // woven plaid: each crossing shows warp and weft threads half and half
    mix(g, p, 0.5 * (warp + weft))
}

fn tapa(spec: &PrintSpec, x: f64, y: f64) -> [f64; 3] {
    let [rw, rh] = spec.repeat_cm;
    let (u, v) = (x / rw, y / rh);
    let (g, p, s) = (f(spec.ground), f(spec.primary), f(spec.secondary));
    let lines = 0.012;
    // four horizontal bands separated by double lines
    for edge in [0.0, 0.25, 0.5, 0.75] {
        let d = (v - edge).abs().min((v - edge - 1.0).abs());
        if d < lines || (d > 2.0 * lines && d < 3.0 * lines) {
            return p;
        }
    }
    let band = (v * 4.0).floor() as i32;
    let bv = (v * 4.0).fract(); // 0..1 within band
    match band {
        0 => {
            // row of triangles pointing up, 4 per repeat
            let tu = (u * 4.0).fract();
            let half = 0.5 * (1.0 - (bv - 0.1) / 0.8).clamp(0.0, 1.0);
            if bv > 0.1 && bv < 0.9 && (tu - 0.5).abs() < half {
                p
            } else {
                g
            }
        }
        1 => {
            // diamond lattice
            let a = ((u * 8.0 + bv * 2.0) % 2.0 - 1.0).abs();
            let b = ((u * 8.0 - bv * 2.0).rem_euclid(2.0) - 1.0).abs();
            if a < 0.12 || b < 0.12 { s } else { g }
        }
        2 => {
            // chevrons
            let tu = (u * 6.0).fract();
            let z = (bv - (0.3 + 0.4 * (2.0 * (tu - 0.5)).abs())).abs();
            if z < 0.12 { p } else { g }
        }
        _ => {
            // dots
            let tu = (u * 8.0).fract() - 0.5;
            let dv = (bv - 0.5) * 0.5;
            if tu * tu + dv * dv < 0.04 { s } else { g }
        }
    }
}

fn stripes(spec: &PrintSpec, x: f64, y: f64, horizontal: bool, count: u32) -> [f64; 3] {
    let [rw, rh] = spec.repeat_cm;
    let t = if horizontal { y / rh } else { x / rw } * count as f64;
    let ft = t.fract();
    if ft < 0.5 {
        if (ft - 0.25).abs() < 0.03 {
            f(spec.secondary)
        } else {
            f(spec.primary)
        }
    } else {
        f(spec.ground)
    }
}

fn hem_border(spec: &PrintSpec, x: f64, y: f64) -> [f64; 3] {
    let [rw, rh] = spec.repeat_cm;
    let (g, p, s) = (f(spec.ground), f(spec.primary), f(spec.secondary));
    let up = 1.0 - y / rh; // 0 at the hem, 1 at the top of the band
    if up < 0.12 {
        return p;
    }
    if (0.15..0.18).contains(&up) {
        return s;
    }
    // teeth: triangles pointing up from the base band, two per repeat
    let tu = (x / rw * 2.0).fract();
    if up < 0.45 && (tu - 0.5).abs() < 0.5 * (1.0 - (up - 0.12) / 0.33) {
        return p;
    }
    // a flower above each gap between the teeth
    let (dx, dy) = wrapped(x, y, 0.0, 1.0 - 0.62, rw * 0.5, rh);
    if let Some(c) = hibiscus_flower(dx, dy, 0.22 * rh.min(rw), 0.9, p, s) {
        return c;
    }
    if (0.92..0.95).contains(&up) {
        return p;
    }
    g
}

fn colour_at(spec: &PrintSpec, x: f64, y: f64) -> [f64; 3] {
    match &spec.pattern {
        PrintPattern::Solid | PrintPattern::Image { .. } => f(spec.ground),
        PrintPattern::Hibiscus => hibiscus(spec, x, y),
        PrintPattern::Palaka => palaka(spec, x, y),
        PrintPattern::Tapa => tapa(spec, x, y),
        PrintPattern::Stripes { horizontal, count } => stripes(spec, x, y, *horizontal, *count),
        PrintPattern::HemBorder => hem_border(spec, x, y),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn all_procedural() -> Vec<PrintSpec> {
        let mut border = PrintSpec::tapa(24.0);
        border.pattern = PrintPattern::HemBorder;
        border.repeat_cm = [24.0, 12.0];
        vec![
            PrintSpec::default(),
            PrintSpec::palaka(6.0),
            PrintSpec::tapa(16.0),
            PrintSpec::solid([200, 30, 40]),
            PrintSpec {
                pattern: PrintPattern::Stripes {
                    horizontal: true,
                    count: 3,
                },
                ..PrintSpec::palaka(9.0)
            },
            border,
        ]
    }

    #[test]
    fn tile_size_follows_the_physical_repeat() {
        for spec in all_procedural() {
            let t = render_print(&spec, 10.0).unwrap();
            assert_eq!(t.image.width(), (spec.repeat_cm[0] * 10.0).round() as u32);
            assert_eq!(t.image.height(), (spec.repeat_cm[1] * 10.0).round() as u32);
            let [px, py] = t.px_per_cm();
            assert!((px - 10.0).abs() < 1e-9 && (py - 10.0).abs() < 1e-9);
        }
    }

    #[test]
    fn tiles_are_seamless_in_u() {
        // the leftmost and rightmost columns differ no more than neighbouring columns do
        for spec in all_procedural() {
            let t = render_print(&spec, 8.0).unwrap();
            let (w, h) = (t.image.width(), t.image.height());
            let diff = |a: u32, b: u32| -> u64 {
                (0..h)
                    .map(|y| {
                        let (p, q) = (t.image.get_pixel(a, y), t.image.get_pixel(b, y));
                        (0..3)
                            .map(|k| (p[k] as i64 - q[k] as i64).unsigned_abs())
                            .sum::<u64>()
                    })
                    .sum()
            };
            let seam = diff(w - 1, 0);
            let inner = (1..w).map(|x| diff(x - 1, x)).max().unwrap();
            assert!(
                seam <= inner,
                "{:?}: seam {seam} > max inner {inner}",
                spec.pattern
            );
        }
    }

    #[test]
    fn a_print_is_the_same_fabric_size_at_any_resolution() {
        // The fabric point 10 cm along, 7 cm up has the same colour at 5 and 20 px/cm.
        let spec = PrintSpec::palaka(6.0);
        let a = render_print(&spec, 5.0).unwrap();
        let b = render_print(&spec, 20.0).unwrap();
        let mut same = 0;
        let mut n = 0;
        for i in 0..40 {
            for j in 0..40 {
                let uv = [i as f64 * 0.37 + 0.05, j as f64 * 0.41 + 0.05];
                let (p, q) = (a.sample(uv), b.sample(uv));
                n += 1;
                if (0..3).all(|k| (p[k] as i32 - q[k] as i32).abs() < 60) {
                    same += 1;
                }
            }
        }
        assert!(same as f64 / n as f64 > 0.85, "{same}/{n}");
        // one repeat to the right is the same place in the tile
        assert_eq!(a.tex_coord([3.0, 0.0])[0] + 1.0, a.tex_coord([9.0, 0.0])[0]);
    }

    #[test]
    fn border_stays_at_the_hem() {
        let mut spec = PrintSpec::tapa(30.0);
        spec.pattern = PrintPattern::HemBorder;
        spec.repeat_cm = [30.0, 15.0];
        let t = render_print(&spec, 4.0).unwrap();
        assert_eq!(t.vertical, VerticalRepeat::ClampAboveHem);
        // at the hem: the base band (primary); far above: ground
        let g = spec.ground;
        assert_eq!(&t.sample([5.0, 0.5]).0[..3], &spec.primary[..]);
        assert_eq!(&t.sample([5.0, 80.0]).0[..3], &g[..]);
    }

    #[test]
    fn broken_image_is_a_clear_error() {
        let dir = std::env::temp_dir().join(format!("pattern-print-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let bad = dir.join("broken.png");
        std::fs::write(&bad, b"\x89PNG\r\n\x1a\nthis is not a png").unwrap();
        let e = render_print(&PrintSpec::image(&bad, [10.0, 10.0]), 4.0).unwrap_err();
        let msg = e.to_string();
        assert!(
            matches!(e, PrintError::Image { .. }) && msg.contains("broken.png"),
            "{msg}"
        );
        let e = render_print(
            &PrintSpec::image(dir.join("missing.jpg"), [10.0, 10.0]),
            4.0,
        )
        .unwrap_err();
        assert!(e.to_string().contains("missing.jpg"));
        // a real PNG loads and is resized to its printed size
        let good = dir.join("tile.png");
        RgbaImage::from_pixel(7, 5, Rgba([10, 200, 30, 255]))
            .save(&good)
            .unwrap();
        let t = render_print_in(&PrintSpec::image("tile.png", [10.0, 5.0]), 3.0, &dir).unwrap();
        assert_eq!((t.image.width(), t.image.height()), (30, 15));
        assert_eq!(t.image.get_pixel(12, 7).0, [10, 200, 30, 255]);
        std::fs::remove_dir_all(&dir).ok();
    }
}
