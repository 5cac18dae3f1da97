//! What follows from a design on a body: row heights, elastic lengths, gather ratio, the pieces
//! to cut and the fabric and elastic to buy (the shopping list).

use crate::body::BodyMeasurements;
use crate::design::PauDesign;
use crate::error::DesignError;
use crate::print::{PrintPattern, PrintSpec};
use crate::units::{UnitSystem, YARD, eighths, show, to_yards};
use serde::{Deserialize, Serialize};
use std::fmt::Write as _;

/// One stitched row of the waistband.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct RowLayout {
    /// 0 for the top row.
    pub index: u32,
    /// Distance below the fold, m.
    pub below_fold_m: f64,
    /// Height above the floor when worn (top row at the waistline), m.
    pub height_m: f64,
    /// Whether the row's casing carries elastic.
    pub elastic: bool,
    /// Finished elastic loop length (waist + ease), m, for elastic rows.
    pub elastic_length_m: Option<f64>,
    /// Circumference the row is gathered to when worn, m: the elastic length, or the body's
    /// circumference at that height if that is larger (the elastic then stretches over it).
    pub worn_circumference_m: f64,
}

/// A piece to cut from the bolt.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CutPiece {
    /// What it is ("Main panel, layer 1", "Tier 1 strip").
    pub name: String,
    /// How many identical pieces.
    pub count: u32,
    /// Length along the bolt (selvage direction), m.
    pub length_m: f64,
    /// Height across the bolt, m.
    pub height_m: f64,
}

/// A gathered hem tier as cut.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct TierLayout {
    /// Visible height, m.
    pub depth_m: f64,
    /// Circumference before gathering, m.
    pub circumference_m: f64,
    /// Cross-grain strips (selvage to selvage) joined end to end per layer.
    pub strips: u32,
    /// Height of each strip as cut, m.
    pub strip_height_m: f64,
}

/// Everything derived from a valid design on a body.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PauLayout {
    /// Waist circumference, m.
    pub waist_m: f64,
    /// Fabric length ÷ waist.
    pub gather_ratio: f64,
    /// Panel circumference before gathering (the design's fabric length), m.
    pub fabric_length_m: f64,
    /// Bolt width, m.
    pub fabric_width_m: f64,
    /// Waistline (top row) to hem, m.
    pub finished_length_m: f64,
    /// Fold to the bottom of the main panel (heading + main part of the finished length), m.
    pub main_visible_m: f64,
    /// Fold-down depth, m.
    pub fold_depth_m: f64,
    /// Height of the fold above the floor when worn, m.
    pub fold_height_m: f64,
    /// Hem height above the floor, m.
    pub hem_height_m: f64,
    /// The stitched rows, top first.
    pub rows: Vec<RowLayout>,
    /// Main panel as cut: length along the bolt (fabric length + 2 seam allowances), m.
    pub panel_cut_length_m: f64,
    /// Main panel as cut: height across the bolt, m.
    pub panel_cut_height_m: f64,
    /// Bolt width trimmed off the main panel along one selvage, m.
    pub trim_m: f64,
    /// Hem tiers, top first.
    pub tiers: Vec<TierLayout>,
    /// All pieces.
    pub pieces: Vec<CutPiece>,
    /// Fabric to buy (all pieces, allowances included), m.
    pub yardage_m: f64,
    /// Elastic to buy (all loops with their overlap), m.
    pub elastic_total_m: f64,
    /// Number of elastic loops.
    pub elastic_loops: u32,
    /// Layers.
    pub layers: u32,
    /// Each layer as cut, innermost first (`layers` of them).
    pub layer_layouts: Vec<LayerLayout>,
}

/// One layer of a [`PauLayout`] as cut (also a layer of `hula-cad pattern --json`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct LayerLayout {
    /// 0 for the innermost layer.
    pub index: u32,
    /// Waistline (top row) to hem, m.
    pub finished_length_m: f64,
    /// Hem height above the floor, m.
    pub hem_height_m: f64,
    /// Its fabric's name.
    pub fabric: String,
    /// Its print's name.
    pub print: String,
    /// Its main panel as cut: height across the bolt, m (the length is the design's).
    pub panel_cut_height_m: f64,
    /// Fabric to buy for it (its panel and tier strips), m.
    pub yardage_m: f64,
}

/// The `hula-cad pattern --json` record (field names are a contract).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PatternSummary {
    /// Panel circumference before gathering, m.
    pub fabric_length_m: f64,
    /// Bolt width, m.
    pub fabric_width_m: f64,
    /// Waist circumference, m.
    pub waist_m: f64,
    /// Fabric length ÷ waist.
    pub gather_ratio: f64,
    /// The rows, top first.
    pub rows: Vec<RowSummary>,
    /// Fabric to buy including allowances, m.
    pub yardage_m: f64,
    /// The same in yards.
    pub yardage_yd: f64,
    /// The layers, innermost first (as cut: [`PauLayout::layer_layouts`]).
    pub layers: Vec<LayerLayout>,
}

/// One row of [`PatternSummary`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RowSummary {
    /// Height above the floor when worn, m.
    pub height_m: f64,
    /// Carries elastic.
    pub elastic: bool,
    /// Elastic loop length, m, or null.
    pub elastic_length_m: Option<f64>,
}

impl PauDesign {
    /// Validates the design and derives its layout on `body`.
    pub fn layout(&self, body: &BodyMeasurements) -> Result<PauLayout, DesignError> {
        self.validate(body)?;
        let wb = &self.waistband;
        let offsets = self.row_offsets();
        let waist_h = body.waist_height_m;
        let elastic = self.elastic_length(body);
        let rows: Vec<RowLayout> = offsets
            .iter()
            .enumerate()
            .map(|(k, &o)| {
                let height = waist_h - (o - offsets[0]);
                let is_elastic = wb.elastic_rows.contains(&(k as u32));
                RowLayout {
                    index: k as u32,
                    below_fold_m: o,
                    height_m: height,
                    elastic: is_elastic,
                    elastic_length_m: is_elastic.then_some(elastic),
                    worn_circumference_m: elastic.max(body.circumference_at(height)),
                }
            })
            .collect();
        let finished = self.length.resolve(body);
        let tiers_depth: f64 = self.hem_tiers.iter().map(|t| t.depth_m).sum();
        let main_visible = offsets[0] + finished - tiers_depth;
        let layers = self.layers;
        let cut_len = self.fabric_length_m + 2.0 * self.seam_allowance_m;
        let cut_h = self.panel_cut_height(body);
        let sheets = self.layer_designs();
        let mut layer_layouts: Vec<LayerLayout> = sheets
            .iter()
            .enumerate()
            .map(|(k, d)| {
                let finished = d.length.resolve(body);
                LayerLayout {
                    index: k as u32,
                    finished_length_m: finished,
                    hem_height_m: waist_h - finished,
                    fabric: d.fabric.name.clone(),
                    print: print_name(&d.print),
                    panel_cut_height_m: d.panel_cut_height(body),
                    yardage_m: cut_len,
                }
            })
            .collect();
        // one line of identical main panels, or one a layer when they differ
        let alike = layer_layouts
            .iter()
            .all(|l| l.panel_cut_height_m == cut_h && l.fabric == layer_layouts[0].fabric);
        let mut pieces = if alike {
            vec![CutPiece {
                name: "Main panel".into(),
                count: layers,
                length_m: cut_len,
                height_m: cut_h,
            }]
        } else {
            layer_layouts
                .iter()
                .map(|l| CutPiece {
                    name: format!("Main panel, layer {} ({})", l.index + 1, l.fabric),
                    count: 1,
                    length_m: cut_len,
                    height_m: l.panel_cut_height_m,
                })
                .collect()
        };
        let mut yardage = layers as f64 * cut_len;
        let mut tiers = Vec::new();
        let mut parent = self.fabric_length_m;
        let usable = self.fabric_width_m - 2.0 * self.seam_allowance_m;
        for (i, t) in self.hem_tiers.iter().enumerate() {
            let circ = parent * t.fullness;
            let strips = (circ / usable - 1e-9).ceil().max(1.0) as u32;
            let last = i + 1 == self.hem_tiers.len();
            let strip_h = t.depth_m
                + self.seam_allowance_m
                + if last {
                    self.hem_allowance_m
                } else {
                    self.seam_allowance_m
                };
            tiers.push(TierLayout {
                depth_m: t.depth_m,
                circumference_m: circ,
                strips,
                strip_height_m: strip_h,
            });
            pieces.push(CutPiece {
                name: format!("Tier {} strip (cross-grain)", i + 1),
                count: strips * layers,
                length_m: self.fabric_width_m,
                height_m: strip_h,
            });
            yardage += (strips * layers) as f64 * strip_h;
            for l in &mut layer_layouts {
                l.yardage_m += strips as f64 * strip_h;
            }
            parent = circ;
        }
        let loops = wb.elastic_rows.len() as u32;
        Ok(PauLayout {
            waist_m: body.waist_circumference_m,
            gather_ratio: self.fabric_length_m / body.waist_circumference_m,
            fabric_length_m: self.fabric_length_m,
            fabric_width_m: self.fabric_width_m,
            finished_length_m: finished,
            main_visible_m: main_visible,
            fold_depth_m: wb.fold_depth_m,
            fold_height_m: waist_h + offsets[0],
            hem_height_m: waist_h - finished,
            rows,
            panel_cut_length_m: cut_len,
            panel_cut_height_m: cut_h,
            trim_m: self.fabric_width_m - cut_h,
            tiers,
            pieces,
            yardage_m: yardage,
            elastic_total_m: loops as f64 * (elastic + wb.elastic_overlap_m),
            elastic_loops: loops,
            layers,
            layer_layouts,
        })
    }
}

impl PauLayout {
    /// Fabric to buy, yd.
    pub fn yardage_yd(&self) -> f64 {
        to_yards(self.yardage_m)
    }

    /// Fabric to buy rounded up to the 1/8 yd a shop cuts, yd.
    pub fn yardage_to_buy_yd(&self) -> f64 {
        (self.yardage_yd() * 8.0 - 1e-9).ceil() / 8.0
    }

    /// The `--json` record.
    pub fn summary(&self) -> PatternSummary {
        PatternSummary {
            fabric_length_m: self.fabric_length_m,
            fabric_width_m: self.fabric_width_m,
            waist_m: self.waist_m,
            gather_ratio: self.gather_ratio,
            rows: self
                .rows
                .iter()
                .map(|r| RowSummary {
                    height_m: r.height_m,
                    elastic: r.elastic,
                    elastic_length_m: r.elastic_length_m,
                })
                .collect(),
            yardage_m: self.yardage_m,
            yardage_yd: self.yardage_yd(),
            layers: self.layer_layouts.clone(),
        }
    }

    /// The cut list and shopping list as text for people, lengths in `units`.
    pub fn cut_list_text(&self, name: &str, fabric: &str, units: UnitSystem) -> String {
        let s = |m: f64| show(m, units).to_string();
        let mut out = String::new();
        let _ = writeln!(out, "{name} — cut list");
        let _ = writeln!(
            out,
            "  fabric: {fabric}, {} wide; panel circumference {} on a {} waist = {:.2}:1 gathers",
            s(self.fabric_width_m),
            s(self.fabric_length_m),
            s(self.waist_m),
            self.gather_ratio
        );
        let _ = writeln!(
            out,
            "  finished length {} (waist to hem, hem {} off the floor), fold-down {}",
            s(self.finished_length_m),
            s(self.hem_height_m),
            s(self.fold_depth_m)
        );
        let _ = writeln!(out, "Cut:");
        for p in &self.pieces {
            let _ = writeln!(
                out,
                "  {} × {}: {} long × {} high",
                p.count,
                p.name,
                s(p.length_m),
                s(p.height_m)
            );
        }
        if self.trim_m > 1e-4 {
            let _ = writeln!(
                out,
                "  (trim {} off one selvage of each main panel)",
                s(self.trim_m)
            );
        }
        if self.layer_layouts.len() > 1 {
            let _ = writeln!(
                out,
                "Layers (inside to outside, sewn together at the rows):"
            );
            for l in &self.layer_layouts {
                let _ = writeln!(
                    out,
                    "  layer {}: {}, {} print, finished length {} (hem {} off the floor), {:.2} m of fabric",
                    l.index + 1,
                    l.fabric,
                    l.print,
                    s(l.finished_length_m),
                    s(l.hem_height_m),
                    l.yardage_m
                );
            }
        }
        let _ = writeln!(out, "Rows (from the fold down):");
        for r in &self.rows {
            let el = match r.elastic_length_m {
                Some(l) => format!("elastic {}", s(l)),
                None => "no elastic".into(),
            };
            let _ = writeln!(
                out,
                "  row {}: {} below the fold, worn at {} — {el}",
                r.index + 1,
                s(r.below_fold_m),
                s(r.height_m)
            );
        }
        let _ = writeln!(out, "Buy:");
        let _ = writeln!(
            out,
            "  fabric: {:.2} m = {:.2} yd (ask for {} yd)",
            self.yardage_m,
            self.yardage_yd(),
            fmt_eighths(self.yardage_to_buy_yd())
        );
        let _ = writeln!(
            out,
            "  elastic: {} loop(s), {:.2} m = {:.2} yd in all (overlap included)",
            self.elastic_loops,
            self.elastic_total_m,
            self.elastic_total_m / YARD
        );
        out
    }
}

/// A print as the cut list names it: its pattern, or an image's file.
fn print_name(print: &PrintSpec) -> String {
    match &print.pattern {
        PrintPattern::Solid => "solid".into(),
        PrintPattern::Hibiscus => "hibiscus".into(),
        PrintPattern::Palaka => "palaka".into(),
        PrintPattern::Tapa => "tapa".into(),
        PrintPattern::Stripes { .. } => "stripes".into(),
        PrintPattern::HemBorder => "hem border".into(),
        PrintPattern::Image { path } => path.display().to_string(),
    }
}

fn fmt_eighths(yd: f64) -> String {
    let (whole, frac) = eighths(yd);
    format!("{whole}{frac}")
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::design::LayerStyle;
    use crate::{Fabric, FinishedLength};

    #[test]
    fn each_layer_is_cut_and_counted_with_its_own_length_and_fabric() {
        let body = BodyMeasurements::default();
        let alike = PauDesign {
            layers: 3,
            ..PauDesign::default()
        };
        let l = alike.layout(&body).unwrap();
        assert_eq!(l.pieces[0].count, 3, "three alike panels on one line");
        assert_eq!(l.layer_layouts.len(), 3);
        let sum: f64 = l.layer_layouts.iter().map(|l| l.yardage_m).sum();
        assert!((sum - l.yardage_m).abs() < 1e-12);

        let short = PauDesign {
            layers: 2,
            layer_styles: vec![
                LayerStyle::default(),
                LayerStyle {
                    length: Some(FinishedLength::Custom(0.45)),
                    fabric: Some(Fabric::chiffon()),
                    print: Some(PrintSpec {
                        pattern: PrintPattern::Solid,
                        ..PrintSpec::default()
                    }),
                },
            ],
            ..PauDesign::default()
        };
        let l = short.layout(&body).unwrap();
        assert_eq!(l.pieces.len(), 2, "{:?}", l.pieces);
        assert!(l.pieces.iter().all(|p| p.count == 1));
        assert!(l.pieces[1].name.contains("layer 2"), "{}", l.pieces[1].name);
        assert!(l.pieces[1].height_m < l.pieces[0].height_m - 0.1);
        let s = l.summary();
        assert_eq!(s.layers.len(), 2);
        assert!((s.layers[1].finished_length_m - 0.45).abs() < 1e-12);
        assert_eq!(s.layers[1].fabric, Fabric::chiffon().name);
        assert_eq!(s.layers[1].print, "solid");
        assert_eq!(s.layers[0].print, "hibiscus");
        let ron = ron::to_string(&s).unwrap();
        assert!(ron.contains("layers:["), "{ron}");
        let text = l.cut_list_text("two", "poly-cotton", UnitSystem::Metric);
        assert!(text.contains("layer 2: "), "{text}");
    }
}
