//! The flat pattern as an SVG cut plan at 1:1: one user unit is one millimetre and the root's
//! `width`/`height` are in mm, so printing at 100 % (or sending to a plotter) gives real sizes.
//!
//! Drawn: each piece's cut outline (`class="cut"`, the main panel has `id="panel"`), the bolt it
//! comes from (`id="bolt"`, dashed), seam allowances, the waistband fold and hem fold lines, the
//! stitch rows with their elastic lengths, elastic pieces at length, and labels.

use crate::cutlist::PauLayout;
use crate::design::PauDesign;
use crate::units::{UnitSystem, show, to_mm};
use std::fmt::Write as _;

const MARGIN: f64 = 60.0;
const GAP: f64 = 120.0;
const TEXT: f64 = 28.0;

fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// The SVG cut plan of `design` with its `layout`; lengths in labels use `units`.
pub fn cut_plan_svg(design: &PauDesign, layout: &PauLayout, units: UnitSystem) -> String {
    let s = |m: f64| show(m, units).to_string();
    let mm = to_mm;
    let sa = mm(design.seam_allowance_m);
    let bolt_w = mm(design.fabric_width_m);
    let len = mm(layout.panel_cut_length_m);
    let cut_h = mm(layout.panel_cut_height_m);
    let fold = mm(layout.fold_depth_m);

    let mut body = String::new();
    let mut y = MARGIN + 2.0 * TEXT;
    let x0 = MARGIN;
    let _ = writeln!(
        body,
        r#"<text x="{x0}" y="{:.1}" class="title">{} — cut plan (1:1, mm). Fabric {} wide × {:.2} m = {:.2} yd ({}), {} layer(s)</text>"#,
        MARGIN + TEXT,
        esc(&design.name),
        s(design.fabric_width_m),
        layout.yardage_m,
        layout.yardage_yd(),
        esc(&design.fabric.name),
        layout.layers
    );

    // Main panel on its bolt.
    let _ = writeln!(
        body,
        r#"<rect id="bolt" class="bolt" x="{x0:.1}" y="{y:.1}" width="{len:.1}" height="{bolt_w:.1}"/>"#
    );
    let _ = writeln!(
        body,
        r#"<rect id="panel" class="cut" x="{x0:.1}" y="{y:.1}" width="{len:.1}" height="{cut_h:.1}"/>"#
    );
    for sx in [x0 + sa, x0 + len - sa] {
        let _ = writeln!(
            body,
            r#"<line class="seam" x1="{sx:.1}" y1="{y:.1}" x2="{sx:.1}" y2="{:.1}"/>"#,
            y + cut_h
        );
    }
    let _ = writeln!(
        body,
        r#"<text x="{:.1}" y="{:.1}" class="label">seam allowance {} (sew the ends into a tube)</text>"#,
        x0 + sa + 10.0,
        y + cut_h - 10.0,
        s(design.seam_allowance_m)
    );
    let yf = y + fold;
    let _ = writeln!(
        body,
        r#"<line id="fold" class="fold" x1="{x0:.1}" y1="{yf:.1}" x2="{:.1}" y2="{yf:.1}"/>"#,
        x0 + len
    );
    let _ = writeln!(
        body,
        r#"<text x="{:.1}" y="{:.1}" class="label">FOLD: turn the top {} down to the wrong side (casing band)</text>"#,
        x0 + 2.0 * sa,
        yf - 8.0,
        s(layout.fold_depth_m)
    );
    for r in &layout.rows {
        let ys = yf + mm(r.below_fold_m);
        let what = match r.elastic_length_m {
            Some(l) => format!(
                "row {}: stitch; casing for {} elastic, loop {}",
                r.index + 1,
                s(design.waistband.elastic_width_m),
                s(l)
            ),
            None => format!("row {}: stitch", r.index + 1),
        };
        let _ = writeln!(
            body,
            r#"<line class="stitch{}" data-row="{}" x1="{x0:.1}" y1="{ys:.1}" x2="{:.1}" y2="{ys:.1}"/>"#,
            if r.elastic { " elastic" } else { "" },
            r.index,
            x0 + len
        );
        let _ = writeln!(
            body,
            r#"<text x="{:.1}" y="{:.1}" class="small">{}</text>"#,
            x0 + len * 0.5,
            ys - 3.0,
            esc(&what)
        );
    }
    let bottom_allow = if design.hem_tiers.is_empty() {
        design.hem_allowance_m
    } else {
        design.seam_allowance_m
    };
    let yh = y + cut_h - mm(bottom_allow);
    let _ = writeln!(
        body,
        r#"<line id="hem" class="fold" x1="{x0:.1}" y1="{yh:.1}" x2="{:.1}" y2="{yh:.1}"/>"#,
        x0 + len
    );
    let hem_label = if design.hem_tiers.is_empty() {
        format!("HEM: fold up {} (double fold)", s(design.hem_allowance_m))
    } else {
        format!(
            "seam line: sew tier 1 here ({} allowance)",
            s(design.seam_allowance_m)
        )
    };
    let _ = writeln!(
        body,
        r#"<text x="{:.1}" y="{:.1}" class="label">{}</text>"#,
        x0 + 2.0 * sa,
        yh - 8.0,
        esc(&hem_label)
    );
    let _ = writeln!(
        body,
        r#"<text x="{:.1}" y="{:.1}" class="big">MAIN PANEL — cut {}: {} × {}; grain (selvage) runs along the length →</text>"#,
        x0 + 2.0 * sa,
        y + fold + mm(layout.rows.last().map(|r| r.below_fold_m).unwrap_or(0.0)) + 4.0 * TEXT,
        layout.layers,
        s(layout.panel_cut_length_m),
        s(layout.panel_cut_height_m)
    );
    // Layers cut shorter than the innermost: their own cut line across the same panel.
    for l in layout.layer_layouts.iter().skip(1) {
        if (l.panel_cut_height_m - layout.panel_cut_height_m).abs() < 1e-9 {
            continue;
        }
        let yl = y + mm(l.panel_cut_height_m);
        let _ = writeln!(
            body,
            r#"<line class="cut layer" data-layer="{}" x1="{x0:.1}" y1="{yl:.1}" x2="{:.1}" y2="{yl:.1}"/>"#,
            l.index,
            x0 + len
        );
        let _ = writeln!(
            body,
            r#"<text x="{:.1}" y="{:.1}" class="label">LAYER {} ({}): cut here, {} high (finished length {}, hem fold {} above)</text>"#,
            x0 + len * 0.5,
            yl - 8.0,
            l.index + 1,
            esc(&l.fabric),
            s(l.panel_cut_height_m),
            s(l.finished_length_m),
            s(bottom_allow)
        );
    }
    if layout.trim_m > 1e-4 {
        let _ = writeln!(
            body,
            r#"<text x="{:.1}" y="{:.1}" class="label">trim off {} along this selvage</text>"#,
            x0 + 2.0 * sa,
            y + cut_h + 0.5 * mm(layout.trim_m) + 0.4 * TEXT,
            s(layout.trim_m)
        );
    }
    let mut width = len;
    y += bolt_w.max(cut_h) + GAP;

    // Tier strips.
    for (i, t) in layout.tiers.iter().enumerate() {
        let sh = mm(t.strip_height_m);
        let _ = writeln!(
            body,
            r#"<rect id="tier-{}" class="cut" x="{x0:.1}" y="{y:.1}" width="{bolt_w:.1}" height="{sh:.1}"/>"#,
            i + 1
        );
        let ys = y + mm(design.seam_allowance_m);
        let _ = writeln!(
            body,
            r#"<line class="seam" x1="{x0:.1}" y1="{ys:.1}" x2="{:.1}" y2="{ys:.1}"/>"#,
            x0 + bolt_w
        );
        let _ = writeln!(
            body,
            r#"<text x="{:.1}" y="{:.1}" class="label">TIER {} — cut {} strips selvage to selvage, {} high; join end to end to {} and gather onto the piece above</text>"#,
            x0 + 10.0,
            y + sh + TEXT,
            i + 1,
            t.strips * layout.layers,
            s(t.strip_height_m),
            s(t.circumference_m)
        );
        y += sh + GAP;
        width = width.max(bolt_w);
    }

    // Elastic at length.
    let ew = mm(design.waistband.elastic_width_m).max(3.0);
    for r in layout.rows.iter().filter(|r| r.elastic) {
        let l = mm(r.elastic_length_m.unwrap_or(0.0) + design.waistband.elastic_overlap_m);
        let _ = writeln!(
            body,
            r#"<rect class="elastic-piece" data-row="{}" x="{x0:.1}" y="{y:.1}" width="{l:.1}" height="{ew:.1}"/>"#,
            r.index
        );
        let _ = writeln!(
            body,
            r#"<text x="{:.1}" y="{:.1}" class="small">elastic for row {}: {} + {} overlap</text>"#,
            x0 + l + 10.0,
            y + ew,
            r.index + 1,
            s(r.elastic_length_m.unwrap_or(0.0)),
            s(design.waistband.elastic_overlap_m)
        );
        y += ew + 0.8 * TEXT + 10.0;
        width = width.max(l + 900.0);
    }

    let (w, h) = (width + 2.0 * MARGIN, y + MARGIN);
    format!(
        r##"<?xml version="1.0" encoding="UTF-8"?>
<svg xmlns="http://www.w3.org/2000/svg" width="{w:.1}mm" height="{h:.1}mm" viewBox="0 0 {w:.1} {h:.1}">
<style>
.cut {{ fill: #fffdf5; stroke: #000; stroke-width: 1.2 }}
.bolt {{ fill: #eeeeee; stroke: #888; stroke-width: 0.8; stroke-dasharray: 12 6 }}
.seam {{ stroke: #c00; stroke-width: 0.8; stroke-dasharray: 6 4 }}
.fold {{ stroke: #06c; stroke-width: 1.0; stroke-dasharray: 20 5 3 5 }}
.stitch {{ stroke: #444; stroke-width: 0.6; stroke-dasharray: 3 3 }}
.stitch.elastic {{ stroke: #d60; stroke-width: 1.0 }}
.cut.layer {{ fill: none; stroke-dasharray: 10 4 }}
.elastic-piece {{ fill: #fbe3c8; stroke: #d60; stroke-width: 0.6 }}
text {{ font-family: sans-serif; fill: #222 }}
.title {{ font-size: {t1:.0}px; font-weight: bold }}
.big {{ font-size: {t1:.0}px }}
.label {{ font-size: {t2:.0}px }}
.small {{ font-size: {t3:.0}px }}
</style>
{body}</svg>
"##,
        t1 = TEXT,
        t2 = 0.8 * TEXT,
        t3 = 0.6 * TEXT,
    )
}
