//! Writes the figures of docs/pattern.md: the default pa'u's cut plan (SVG, 1:1 mm) and print
//! swatches (PNG), all made by this crate.
//!
//! `cargo run -p pattern --example pattern_figures -- docs/figures`

use image::{Rgba, RgbaImage};
use pattern::UnitSystem;
use pattern::{BodyMeasurements, PauDesign, PrintPattern, PrintSpec, cut_plan_svg, render_print};
use std::path::PathBuf;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let dir = PathBuf::from(
        std::env::args()
            .nth(1)
            .unwrap_or_else(|| "docs/figures".into()),
    );
    std::fs::create_dir_all(&dir)?;
    let design = PauDesign::default();
    let layout = design.layout(&BodyMeasurements::default())?;
    std::fs::write(
        dir.join("pattern-cutplan.svg"),
        cut_plan_svg(&design, &layout, UnitSystem::Imperial),
    )?;

    // Five swatches, each 30 × 30 cm of fabric at 8 px/cm, side by side with a 10 px gap.
    let mut border = PrintSpec::tapa(15.0);
    border.pattern = PrintPattern::HemBorder;
    border.repeat_cm = [15.0, 12.0];
    border.ground = [245, 236, 215];
    border.primary = [150, 30, 40];
    border.secondary = [30, 30, 30];
    let stripes = PrintSpec {
        pattern: PrintPattern::Stripes {
            horizontal: true,
            count: 2,
        },
        ground: [250, 245, 230],
        primary: [200, 60, 40],
        secondary: [250, 200, 60],
        repeat_cm: [8.0, 8.0],
    };
    let prints = [
        PrintSpec::default(),
        PrintSpec::palaka(6.0),
        PrintSpec::tapa(16.0),
        border,
        stripes,
    ];
    let (side, gap, ppc) = (30.0, 10u32, 8.0);
    let px = (side * ppc) as u32;
    let mut sheet = RgbaImage::from_pixel(
        prints.len() as u32 * (px + gap) - gap,
        px,
        Rgba([255, 255, 255, 255]),
    );
    for (k, p) in prints.iter().enumerate() {
        let sw = render_print(p, ppc)?.swatch(side, side);
        image::imageops::overlay(&mut sheet, &sw, (k as u32 * (px + gap)) as i64, 0);
    }
    sheet.save(dir.join("pattern-swatches.png"))?;
    println!("wrote {}", dir.display());
    Ok(())
}
