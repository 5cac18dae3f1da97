//! Writes the docs figure of the capsules over a default avatar (front and side):
//! `cargo run -p body-capsules --example capsule_figure [-- preset [out.svg]]`.

use body_capsules::{Avatar, CapsuleSet, FitParams, Preset};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let preset = args
        .get(1)
        .and_then(|n| Preset::from_name(n))
        .unwrap_or(Preset::Average);
    let out = args
        .get(2)
        .map(std::path::PathBuf::from)
        .unwrap_or_else(|| {
            std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
                .join(format!("../../docs/figures/capsules_{}.svg", preset.name()))
        });
    let avatar = Avatar::from_preset_asset(preset).expect("preset avatar");
    let set = CapsuleSet::fit(&avatar, &FitParams::default()).expect("fit");
    let svg = body_capsules::figure::capsules_svg(&avatar, &set, 260);
    if let Some(dir) = out.parent() {
        std::fs::create_dir_all(dir).expect("create figure dir");
    }
    std::fs::write(&out, svg).expect("write svg");
    println!("wrote {}", out.display());
    // A PNG preview for checking the picture: front view with the capsule outlines.
    use body_capsules::figure::{Raster, View};
    let h = avatar
        .rest_positions
        .iter()
        .map(|p| p.y)
        .fold(0.0f32, f32::max);
    let mut r = Raster::new(400, -0.55 * h, 0.55 * h, -0.02, h * 1.02, [255, 255, 255]);
    let c = avatar.mesh.parts[0].material.base_colour;
    r.draw_mesh(
        &View::FRONT,
        &avatar.rest_positions,
        &avatar.rest_normals,
        &avatar.mesh.indices,
        [c[0], c[1], c[2]],
    );
    let mut img =
        image::RgbImage::from_raw(r.width as u32, r.height as u32, r.rgb.clone()).expect("image");
    let px_per_m = r.width as f64 / (1.1 * h as f64);
    for cap in set.rest() {
        let (ax, ay) = r.to_pixel(cap.a.x as f32, cap.a.y as f32);
        let (bx, by) = r.to_pixel(cap.b.x as f32, cap.b.y as f32);
        let (a, b) = (
            glam::DVec2::new(ax as f64, ay as f64),
            glam::DVec2::new(bx as f64, by as f64),
        );
        let rad = cap.radius * px_per_m;
        for y in 0..r.height {
            for x in 0..r.width {
                let p = glam::DVec2::new(x as f64 + 0.5, y as f64 + 0.5);
                let ab = b - a;
                let t = if ab.length_squared() > 0.0 {
                    ((p - a).dot(ab) / ab.length_squared()).clamp(0.0, 1.0)
                } else {
                    0.0
                };
                if ((p - (a + ab * t)).length() - rad).abs() < 0.7 {
                    img.put_pixel(x as u32, y as u32, image::Rgb([20, 60, 200]));
                }
            }
        }
    }
    let png = std::env::temp_dir().join(format!("capsules_{}.png", preset.name()));
    img.save(&png).expect("write png");
    println!("wrote {}", png.display());
}

/// Also writes a PNG preview (same projection, capsule outlines drawn per pixel) next to /tmp.
#[allow(dead_code)]
fn _doc() {}
