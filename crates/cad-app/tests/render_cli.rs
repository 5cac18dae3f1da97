//! `hula-cad render` writes a PNG in which the skirt and the avatar are visible.
//!
//! Needs an OpenGL driver (Mesa is enough): runs when a display is configured (CI runs under
//! xvfb-run), otherwise it skips with a reason. Built only with the `gui` feature (without it
//! `render` reports that the viewport is left out).
#![cfg(feature = "gui")]

pub mod common;

use common::hula_cad;

/// A fresh folder for a test's files, removed when the returned guard drops.
fn out_dir(name: &str) -> tempfile::TempDir {
    tempfile::Builder::new()
        .prefix(&format!("hula-cad-render-{name}-"))
        .tempdir()
        .unwrap()
}

fn have_display() -> bool {
    if std::env::var_os("DISPLAY").is_none() && std::env::var_os("WAYLAND_DISPLAY").is_none() {
        eprintln!("skipping: no DISPLAY (run under xvfb-run to check the renderer)");
        return false;
    }
    true
}

/// Skirt: the default print is white hibiscus on green, so skirt pixels are green-dominant.
fn is_skirt(p: [u8; 3]) -> bool {
    let [r, g, b] = p.map(i32::from);
    (g > r + 25 && g > b + 10) || (r > 200 && g > 200 && b > 190)
}

/// Skin: warm, red over green over blue.
fn is_skin(p: [u8; 3]) -> bool {
    let [r, g, b] = p.map(i32::from);
    r > 110 && r > g + 15 && g > b + 5
}

#[test]
fn render_shows_skirt_and_avatar() {
    if !have_display() {
        return;
    }
    let folder = out_dir("ok");
    let out = folder.path().join("view.png");
    let o = hula_cad()
        .args([
            "render", "--time", "1.0", "--view", "front", "--size", "320x400", "--out",
        ])
        .arg(&out)
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "render failed: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    let img = image::open(&out).unwrap().to_rgb8();
    assert_eq!(img.dimensions(), (320, 400));
    let (w, h) = img.dimensions();
    // Regions of the front view: the skirt hangs around the middle third of the height, the
    // torso and arms above it.
    let count = |x0: f32, x1: f32, y0: f32, y1: f32, f: fn([u8; 3]) -> bool| {
        let mut n = 0;
        for y in (y0 * h as f32) as u32..(y1 * h as f32) as u32 {
            for x in (x0 * w as f32) as u32..(x1 * w as f32) as u32 {
                if f(img.get_pixel(x, y).0) {
                    n += 1;
                }
            }
        }
        n
    };
    let skirt = count(0.25, 0.75, 0.35, 0.8, is_skirt);
    let skin = count(0.3, 0.7, 0.05, 0.45, is_skin);
    let area = (w * h) as f32;
    // The classifiers do not fire on the empty background (top corners).
    assert_eq!(
        count(0.0, 0.12, 0.0, 0.1, is_skirt) + count(0.88, 1.0, 0.0, 0.1, is_skin),
        0
    );
    assert!(skirt as f32 > 0.04 * area, "too few skirt pixels: {skirt}");
    assert!(skin as f32 > 0.01 * area, "too few avatar pixels: {skin}");
}

#[test]
fn bad_arguments_exit_2() {
    for args in [
        vec!["render", "--out", "x.png", "--size", "12"],
        vec!["render", "--out", "x.png", "--time", "-3"],
        vec!["render", "--time", "1"],
    ] {
        let o = hula_cad().args(&args).output().unwrap();
        assert_eq!(
            o.status.code(),
            Some(2),
            "{args:?}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        assert!(!o.stderr.is_empty());
    }
    let folder = out_dir("missing");
    let missing = folder.path().join("none.ron");
    let o = hula_cad()
        .arg("render")
        .arg(&missing)
        .args(["--out", "x.png"])
        .output()
        .unwrap();
    assert_eq!(
        o.status.code(),
        Some(2),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
}

/// A solid print of one colour.
fn solid(rgb: [u8; 3]) -> pattern::PrintSpec {
    pattern::PrintSpec {
        pattern: pattern::PrintPattern::Solid,
        ground: rgb,
        primary: rgb,
        secondary: rgb,
        repeat_cm: [20.0, 20.0],
    }
}

/// The outer layer's print: a bright yellow, lit (blue well under green).
fn is_bright(p: [u8; 3]) -> bool {
    let [r, g, b] = p.map(i32::from);
    r > 120 && g > 100 && 2 * b < g
}

/// The inner layer's print: a dark blue, lit.
fn is_dark_blue(p: [u8; 3]) -> bool {
    let [r, g, b] = p.map(i32::from);
    b > r + 30 && b > g + 25
}

#[test]
fn render_draws_each_layer_in_its_own_print() {
    if !have_display() {
        return;
    }
    // a short bright layer over a long dark one
    let mut p = common::coarse_project();
    let pau = &mut p.costume.pau;
    pau.print = solid([25, 35, 140]);
    pau.layers = 2;
    pau.layer_styles = vec![
        pattern::LayerStyle::default(),
        pattern::LayerStyle {
            length: Some(pattern::FinishedLength::Custom(0.35)),
            print: Some(solid([250, 215, 30])),
            ..Default::default()
        },
    ];
    let folder = out_dir("layers");
    let dir = folder.path();
    let ron = dir.join("bright-over-dark.ron");
    p.save(&ron).unwrap();
    let out = dir.join("view.png");
    let o = hula_cad()
        .arg("render")
        .arg(&ron)
        .args([
            "--time", "0.2", "--view", "front", "--size", "240x300", "--out",
        ])
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let img = image::open(&out).unwrap().to_rgb8();
    // rows of each print's pixels, top row first
    let rows = |f: fn([u8; 3]) -> bool| -> Vec<u32> {
        img.enumerate_pixels()
            .filter(|(_, _, px)| f(px.0))
            .map(|(_, y, _)| y)
            .collect()
    };
    let (bright, dark) = (rows(is_bright), rows(is_dark_blue));
    let area = (img.width() * img.height()) as usize;
    assert!(
        bright.len() > area / 100,
        "too few bright pixels: {}",
        bright.len()
    );
    assert!(
        dark.len() > area / 100,
        "too few dark pixels: {}",
        dark.len()
    );
    let mean = |v: &[u32]| v.iter().map(|&y| y as f64).sum::<f64>() / v.len() as f64;
    let lowest = |v: &[u32]| *v.iter().max().unwrap();
    // the short outer layer covers the top of the skirt, the long inner one hangs below it
    assert!(
        mean(&bright) < mean(&dark),
        "bright rows {} not above dark rows {}",
        mean(&bright),
        mean(&dark)
    );
    assert!(
        lowest(&dark) > lowest(&bright) + img.height() / 20,
        "the long layer's hem ({}) is not below the short one's ({})",
        lowest(&dark),
        lowest(&bright)
    );
}
