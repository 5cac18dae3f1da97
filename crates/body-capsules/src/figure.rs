//! Pictures for checking and for the docs: SVG pictures of the capsules over the avatar (front
//! and side orthographic projections, for docs/capsules.md) and the small software rasteriser
//! they are drawn with ([`Raster`], [`View`]). A public module, not root items, because these
//! are tools for looking at the body, not part of its model. The avatar is rasterised and
//! written as runs of shaded rectangles; each capsule is drawn as its exact projected outline
//! (a stadium).

use std::fmt::Write;

use glam::{DVec2, DVec3, Vec3};

use crate::avatar::Avatar;
use crate::fit::CapsuleSet;
pub use crate::raster::{Raster, View};

/// Colour of a capsule outline by name: waist/buttocks, thighs, knees, lower legs.
fn capsule_colour(name: &str) -> &'static str {
    if name.contains("waist") || name.contains("buttock") {
        "#1f5fbf"
    } else if name.contains("thigh") {
        "#0f8a5f"
    } else if name.contains("knee") {
        "#b8860b"
    } else {
        "#b03060"
    }
}

/// The SVG outline path of a capsule projected on screen: points given in pixels.
fn stadium_path(a: DVec2, b: DVec2, r: f64) -> String {
    let d = b - a;
    let len = d.length();
    if len < 1e-6 {
        return format!(
            "M {:.1} {:.1} m {:.1} 0 a {r:.1} {r:.1} 0 1 0 {:.1} 0 a {r:.1} {r:.1} 0 1 0 {:.1} 0 Z",
            a.x,
            a.y,
            -r,
            2.0 * r,
            -2.0 * r
        );
    }
    let n = DVec2::new(-d.y, d.x) / len * r;
    let (p1, p2, p3, p4) = (a + n, b + n, b - n, a - n);
    format!(
        "M {:.1} {:.1} L {:.1} {:.1} A {r:.1} {r:.1} 0 0 0 {:.1} {:.1} L {:.1} {:.1} A {r:.1} {r:.1} 0 0 0 {:.1} {:.1} Z",
        p1.x, p1.y, p2.x, p2.y, p3.x, p3.y, p4.x, p4.y, p1.x, p1.y
    )
}

/// An SVG with the front view (left) and the side view (right) of the avatar in its rest pose
/// with the capsules outlined, `px` pixels wide per view.
pub fn capsules_svg(avatar: &Avatar, set: &CapsuleSet, px: usize) -> String {
    let (lo, hi) = avatar.rest_positions.iter().fold(
        (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY)),
        |(l, h), p| (l.min(*p), h.max(*p)),
    );
    let height = hi.y - lo.y;
    let half = 0.5 * (hi.x - lo.x).max(hi.z - lo.z).max(0.55 * height) * 1.05;
    let views = [
        (View::FRONT, 0.5 * (lo.x + hi.x), "front"),
        (View::SIDE, 0.5 * (lo.z + hi.z), "side"),
    ];
    let mut rasters = Vec::new();
    for (view, cx, _) in &views {
        let mut r = Raster::new(
            px,
            cx - half,
            cx + half,
            lo.y - 0.02 * height,
            hi.y + 0.02 * height,
            [255, 255, 255],
        );
        let colour = avatar
            .mesh
            .parts
            .first()
            .map(|p| p.material.base_colour)
            .unwrap_or([0.7, 0.7, 0.7, 1.0]);
        r.draw_mesh(
            view,
            &avatar.rest_positions,
            &avatar.rest_normals,
            &avatar.mesh.indices,
            [colour[0], colour[1], colour[2]],
        );
        rasters.push(r);
    }
    let (w, h) = (rasters[0].width, rasters[0].height);
    let mut svg = String::new();
    let _ = writeln!(
        svg,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{}" height="{}" viewBox="0 0 {} {}" shape-rendering="crispEdges">"#,
        2 * w,
        h + 24,
        2 * w,
        h + 24
    );
    let _ = writeln!(svg, r#"<rect width="100%" height="100%" fill="white"/>"#);
    for (k, r) in rasters.iter().enumerate() {
        let x0 = k * w;
        let _ = writeln!(svg, r#"<g transform="translate({x0},0)">"#);
        // Runs of equal (quantised) colour per row.
        for y in 0..h {
            let mut x = 0;
            while x < w {
                let q = |x: usize| {
                    let i = (y * w + x) * 3;
                    [
                        r.rgb[i] / 40 * 40,
                        r.rgb[i + 1] / 40 * 40,
                        r.rgb[i + 2] / 40 * 40,
                    ]
                };
                let c = q(x);
                let mut e = x + 1;
                while e < w && q(e) == c {
                    e += 1;
                }
                if c != [240, 240, 240] {
                    let _ = writeln!(
                        svg,
                        r##"<rect x="{x}" y="{y}" width="{}" height="1" fill="#{:02x}{:02x}{:02x}"/>"##,
                        e - x,
                        c[0],
                        c[1],
                        c[2]
                    );
                }
                x = e;
            }
        }
        let (view, _, label) = &views[k];
        for (c, cap) in set.capsules.iter().zip(set.rest()) {
            let proj = |p: DVec3| {
                let (sx, sy, _) = view.project(p.as_vec3());
                let (px, py) = r.to_pixel(sx, sy);
                DVec2::new(px as f64, py as f64)
            };
            let rad = cap.radius / (2.0 * half as f64) * w as f64;
            let _ = writeln!(
                svg,
                r#"<path d="{}" fill="{}" fill-opacity="0.12" stroke="{}" stroke-width="1.5" shape-rendering="geometricPrecision"/>"#,
                stadium_path(proj(cap.a), proj(cap.b), rad),
                capsule_colour(&c.name),
                capsule_colour(&c.name)
            );
        }
        let _ = writeln!(
            svg,
            r#"<text x="{}" y="{}" font-family="sans-serif" font-size="14" text-anchor="middle">{label}</text>"#,
            w / 2,
            h + 18
        );
        let _ = writeln!(svg, "</g>");
    }
    svg.push_str("</svg>\n");
    svg
}
