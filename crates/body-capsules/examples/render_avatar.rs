//! Renders a generated avatar (front and side) to a PNG for checking its looks:
//! `cargo run -p body-capsules --example render_avatar -- [preset] [out.png]`.

use body_capsules::figure::{Raster, View};
use body_capsules::{Preset, SKIN_COLOUR, generate};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let preset = args
        .get(1)
        .and_then(|n| Preset::from_name(n))
        .unwrap_or(Preset::Average);
    let out = args
        .get(2)
        .cloned()
        .unwrap_or_else(|| format!("/tmp/avatar_{}.png", preset.name()));
    let t = std::time::Instant::now();
    let av = generate(&preset.measurements());
    eprintln!(
        "{} vertices, {} triangles in {:?}",
        av.positions.len(),
        av.indices.len() / 3,
        t.elapsed()
    );
    let h = av.measurements.height as f32;
    let px = 500;
    let colour = [SKIN_COLOUR[0], SKIN_COLOUR[1], SKIN_COLOUR[2]];
    let mut front = Raster::new(px, -0.5 * h, 0.5 * h, -0.02, h + 0.02, [235, 235, 240]);
    front.draw_mesh(
        &View::FRONT,
        &av.positions,
        &av.normals,
        &av.indices,
        colour,
    );
    let mut side = Raster::new(px, -0.5 * h, 0.5 * h, -0.02, h + 0.02, [235, 235, 240]);
    side.draw_mesh(&View::SIDE, &av.positions, &av.normals, &av.indices, colour);
    let (w, hh) = (front.width * 2, front.height);
    let mut img = image::RgbImage::new(w as u32, hh as u32);
    for y in 0..hh {
        for x in 0..front.width {
            let k = (y * front.width + x) * 3;
            img.put_pixel(
                x as u32,
                y as u32,
                image::Rgb([front.rgb[k], front.rgb[k + 1], front.rgb[k + 2]]),
            );
            img.put_pixel(
                (x + front.width) as u32,
                y as u32,
                image::Rgb([side.rgb[k], side.rgb[k + 1], side.rgb[k + 2]]),
            );
        }
    }
    img.save(&out).expect("write png");
    eprintln!("wrote {out}");
}
