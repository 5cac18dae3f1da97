//! The SVG cut plan parses as XML, is drawn 1:1 in mm, and its panel matches the design.

use pattern::UnitSystem;
use pattern::{BodyMeasurements, HemTier, PauDesign, cut_plan_svg};

fn mm_attr(n: roxmltree::Node, name: &str) -> f64 {
    n.attribute(name)
        .unwrap_or_else(|| panic!("no {name}"))
        .trim_end_matches("mm")
        .parse()
        .unwrap()
}

#[test]
fn svg_panel_is_as_long_and_wide_as_the_design() {
    let body = BodyMeasurements::default();
    for mut d in [
        PauDesign::default(),
        PauDesign {
            hem_tiers: vec![HemTier {
                depth_m: 0.12,
                fullness: 2.0,
            }],
            layers: 2,
            ..PauDesign::default()
        },
    ] {
        let mut full = d.clone();
        full.fold_to_use_full_width(&body);
        for d in [&mut d, &mut full] {
            let l = d.layout(&body).unwrap();
            let svg = cut_plan_svg(d, &l, UnitSystem::Imperial);
            let doc = roxmltree::Document::parse(&svg).expect("well-formed XML");
            let root = doc.root_element();
            assert_eq!(root.tag_name().name(), "svg");
            assert!(root.attribute("width").unwrap().ends_with("mm"));
            assert!(root.attribute("height").unwrap().ends_with("mm"));
            // 1 user unit = 1 mm: the viewBox matches width and height
            let vb: Vec<f64> = root
                .attribute("viewBox")
                .unwrap()
                .split(' ')
                .map(|x| x.parse().unwrap())
                .collect();
            assert!(
                (vb[2] - mm_attr(root, "width")).abs() < 0.05
                    && (vb[3] - mm_attr(root, "height")).abs() < 0.05
            );
            let by_id = |id: &str| {
                doc.descendants()
                    .find(|n| n.attribute("id") == Some(id))
                    .unwrap()
            };
            let panel = by_id("panel");
            let want_len = (d.fabric_length_m + 2.0 * d.seam_allowance_m) * 1000.0;
            assert!(
                (mm_attr(panel, "width") - want_len).abs() < 0.05,
                "panel length"
            );
            assert!((mm_attr(panel, "height") - l.panel_cut_height_m * 1000.0).abs() < 0.05);
            let bolt = by_id("bolt");
            assert!(
                (mm_attr(bolt, "height") - d.fabric_width_m * 1000.0).abs() < 0.05,
                "bolt width"
            );
            assert!((mm_attr(bolt, "width") - want_len).abs() < 0.05);
            assert!(vb[2] >= want_len);
            // fold line at the fold depth below the panel's top edge
            let fold = by_id("fold");
            assert!(
                (mm_attr(fold, "y1") - mm_attr(panel, "y") - d.waistband.fold_depth_m * 1000.0)
                    .abs()
                    < 0.11
            );
            // one stitch line per row, the elastic ones marked; elastic pieces at length
            let stitches: Vec<_> = doc
                .descendants()
                .filter(|n| {
                    n.attribute("class")
                        .is_some_and(|c| c.starts_with("stitch"))
                })
                .collect();
            assert_eq!(stitches.len(), l.rows.len());
            let elastic = stitches
                .iter()
                .filter(|n| n.attribute("class") == Some("stitch elastic"))
                .count();
            assert_eq!(elastic, d.waistband.elastic_rows.len());
            for (s, r) in stitches.iter().zip(&l.rows) {
                let y = mm_attr(*s, "y1") - mm_attr(fold, "y1");
                assert!(
                    (y - r.below_fold_m * 1000.0).abs() < 0.11,
                    "both ends rounded to 0.1 mm"
                );
            }
            let pieces: Vec<_> = doc
                .descendants()
                .filter(|n| n.attribute("class") == Some("elastic-piece"))
                .collect();
            assert_eq!(pieces.len(), d.waistband.elastic_rows.len());
            let want = (d.elastic_length(&body) + d.waistband.elastic_overlap_m) * 1000.0;
            assert!(
                pieces
                    .iter()
                    .all(|p| (mm_attr(*p, "width") - want).abs() < 0.05)
            );
            assert_eq!(
                doc.descendants()
                    .filter(|n| n.attribute("id").is_some_and(|i| i.starts_with("tier-")))
                    .count(),
                d.hem_tiers.len()
            );
            assert!(svg.contains("FOLD") && svg.contains("HEM") || !d.hem_tiers.is_empty());
        }
    }
}

#[test]
fn a_shorter_layer_has_its_own_cut_line_across_the_panel() {
    let body = BodyMeasurements::default();
    let d = PauDesign {
        layers: 2,
        layer_styles: vec![
            pattern::LayerStyle::default(),
            pattern::LayerStyle {
                length: Some(pattern::FinishedLength::Custom(0.45)),
                ..pattern::LayerStyle::default()
            },
        ],
        ..PauDesign::default()
    };
    let l = d.layout(&body).unwrap();
    let svg = cut_plan_svg(&d, &l, UnitSystem::Metric);
    let doc = roxmltree::Document::parse(&svg).expect("well-formed XML");
    let line = doc
        .descendants()
        .find(|n| n.attribute("data-layer") == Some("1"))
        .expect("the outer layer's cut line");
    let panel = doc
        .descendants()
        .find(|n| n.attribute("id") == Some("panel"))
        .unwrap();
    let y = |n: roxmltree::Node, a: &str| n.attribute(a).unwrap().parse::<f64>().unwrap();
    let cut = y(line, "y1") - y(panel, "y");
    assert!(
        (cut - l.layer_layouts[1].panel_cut_height_m * 1000.0).abs() < 0.1,
        "{cut}"
    );
    assert!(svg.contains("LAYER 2"), "{svg}");
}
