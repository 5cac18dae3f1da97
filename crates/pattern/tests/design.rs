//! Worked examples from the domain notes (section 1.2) and rejection of absurd designs.

use pattern::{BodyMeasurements, FinishedLength, HemTier, PauDesign, Waistband};
use pattern::{YARD, inches, yards};

fn body_76() -> BodyMeasurements {
    BodyMeasurements {
        waist_circumference_m: 0.76,
        ..BodyMeasurements::default()
    }
}

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol
}

#[test]
fn four_yards_of_45_inch_on_a_76_cm_waist() {
    // casabouquet / noodlecraft: 4 yd of 45", one 5/8" seam.
    let d = PauDesign::default();
    let l = d.layout(&body_76()).unwrap();
    assert!(close(l.fabric_length_m, 3.6576, 1e-12));
    assert!(close(l.fabric_width_m, 1.143, 1e-12));
    assert!(close(l.gather_ratio, 3.6576 / 0.76, 1e-12));
    assert!(close(l.gather_ratio, 4.81, 0.005));
    // yardage: the panel plus two 5/8" seam allowances
    assert!(close(l.yardage_m, 3.6576 + 2.0 * 0.015875, 1e-12));
    assert!(close(l.yardage_yd(), 4.0 + 1.25 / 36.0, 1e-9));
    assert_eq!(l.yardage_to_buy_yd(), 4.125);
    // three elastic loops of waist + 2"
    let el: Vec<f64> = l.rows.iter().filter_map(|r| r.elastic_length_m).collect();
    assert_eq!(el.len(), 3);
    assert!(el.iter().all(|&e| close(e, 0.76 + 0.0508, 1e-12)));
    // casabouquet buys 3–6 yd of 3/8" elastic for this skirt
    let elastic_yd = l.elastic_total_m / YARD;
    assert!(
        (3.0 * 0.8108 / YARD..6.0).contains(&elastic_yd),
        "{elastic_yd}"
    );
    // rows: the top row at the waistline, the others 1" and 3/4" apart below it
    assert!(close(l.rows[0].height_m, 1.02, 1e-12));
    assert!(close(
        l.rows[0].height_m - l.rows[1].height_m,
        inches(1.0),
        1e-12
    ));
    assert!(close(
        l.rows[1].height_m - l.rows[2].height_m,
        inches(0.75),
        1e-12
    ));
    // mid-calf on this body: halfway between knee (0.47) and ankle (0.08)
    assert!(close(l.hem_height_m, 0.275, 1e-12));
    // panel cut height: 8" fold + 1" heading + finished length + 1" hem
    assert!(close(
        l.panel_cut_height_m,
        inches(8.0) + inches(1.0) + (1.02 - 0.275) + inches(1.0),
        1e-12
    ));
    assert!(close(l.trim_m, 1.143 - l.panel_cut_height_m, 1e-12));
    let s = l.summary();
    assert_eq!(s.rows.len(), 6);
    assert!(close(s.yardage_yd, l.yardage_m / YARD, 1e-12));
}

#[test]
fn fullness_ratios_of_the_domain_notes() {
    // "4 yd over 28" ≈ 5:1, 5 yd over 30" = 6:1, 3 yd over 28" ≈ 3.9:1"
    for (yd, waist_in, ratio, tol) in [
        (4.0, 28.0, 5.14, 0.01),
        (5.0, 30.0, 6.0, 1e-9),
        (3.0, 28.0, 3.86, 0.01),
    ] {
        let body = BodyMeasurements {
            waist_circumference_m: inches(waist_in),
            hip_circumference_m: 0.9,
            ..Default::default()
        };
        let d = PauDesign {
            fabric_length_m: yards(yd),
            ..PauDesign::default()
        };
        let l = d.layout(&body).unwrap();
        assert!(
            close(l.gather_ratio, ratio, tol),
            "{yd} yd on {waist_in}\": {}",
            l.gather_ratio
        );
    }
}

#[test]
fn littlebirdthreads_five_times_the_waist_six_channels() {
    // 5 × waist, 6 channels 3/4" apart, 1/2" elastic in every other one starting with the 2nd,
    // elastic = waist + 2".
    let body = body_76();
    let d = PauDesign {
        fabric_length_m: 5.0 * 0.76,
        waistband: Waistband {
            row_spacing_m: vec![inches(0.75)],
            elastic_rows: vec![1, 3, 5],
            elastic_width_m: inches(0.5),
            ..Waistband::default()
        },
        top_ruffle_m: None,
        ..PauDesign::default()
    };
    let l = d.layout(&body).unwrap();
    assert!(close(l.gather_ratio, 5.0, 1e-12));
    let elastic: Vec<bool> = l.rows.iter().map(|r| r.elastic).collect();
    assert_eq!(elastic, [false, true, false, true, false, true]);
    for w in l.rows.windows(2) {
        assert!(close(w[0].height_m - w[1].height_m, inches(0.75), 1e-12));
    }
    assert!(close(l.rows[0].below_fold_m, inches(0.75), 1e-12));
    assert!(
        l.rows
            .iter()
            .filter_map(|r| r.elastic_length_m)
            .all(|e| close(e, 0.76 + inches(2.0), 1e-12))
    );
    assert!(close(
        l.elastic_total_m,
        3.0 * (0.76 + inches(2.0) + inches(1.0)),
        1e-12
    ));
}

#[test]
fn child_skirt_cut_25_inches_high() {
    // thedomesticspecialist: child, 3 yd, 18" finished / 25" cut, 4" fold-down, 3" hem,
    // rows 1" then 3/8" apart, 1/4" elastic in 3 rows.
    let child = BodyMeasurements {
        waist_circumference_m: 0.56,
        hip_circumference_m: 0.64,
        waist_height_m: 0.70,
        hip_height_m: 0.60,
        knee_height_m: 0.33,
        ankle_height_m: 0.05,
    };
    let d = PauDesign {
        fabric_length_m: yards(3.0),
        length: FinishedLength::Custom(inches(17.0)),
        top_ruffle_m: Some(inches(1.0)),
        waistband: Waistband {
            fold_depth_m: inches(4.0),
            row_count: 4,
            row_spacing_m: vec![inches(0.375), inches(1.0)],
            elastic_rows: vec![0, 1, 2],
            elastic_width_m: inches(0.25),
            ..Waistband::default()
        },
        hem_allowance_m: inches(3.0),
        ..PauDesign::default()
    };
    let l = d.layout(&child).unwrap();
    // heading 1" + 17" below the top row = 18" finished from the fold
    assert!(close(l.main_visible_m, inches(18.0), 1e-12));
    assert!(close(l.panel_cut_height_m, inches(25.0), 1e-12));
    assert!(close(l.gather_ratio, yards(3.0) / 0.56, 1e-12));
}

#[test]
fn hem_tier_adds_cross_grain_strips() {
    let body = body_76();
    let d = PauDesign {
        hem_tiers: vec![HemTier {
            depth_m: 0.15,
            fullness: 1.5,
        }],
        ..PauDesign::default()
    };
    let l = d.layout(&body).unwrap();
    let t = l.tiers[0];
    assert!(close(t.circumference_m, 1.5 * yards(4.0), 1e-12));
    // 5.486 m over strips of 45" less two 5/8" seams (1.1113 m each) = 5 strips
    assert_eq!(t.strips, 5);
    assert!(close(
        t.strip_height_m,
        0.15 + inches(0.625) + inches(1.0),
        1e-12
    ));
    assert!(close(
        l.yardage_m,
        yards(4.0) + 2.0 * inches(0.625) + 5.0 * t.strip_height_m,
        1e-12
    ));
    // the main panel gets shorter by the tier
    let plain = PauDesign::default().layout(&body).unwrap();
    assert!(close(plain.main_visible_m - l.main_visible_m, 0.15, 1e-12));
    assert!(close(plain.finished_length_m, l.finished_length_m, 1e-12));
}

#[test]
fn layers_multiply_the_fabric_not_the_elastic() {
    let body = body_76();
    let one = PauDesign::default().layout(&body).unwrap();
    let two = PauDesign {
        layers: 2,
        ..PauDesign::default()
    }
    .layout(&body)
    .unwrap();
    assert!(close(two.yardage_m, 2.0 * one.yardage_m, 1e-12));
    assert_eq!(two.elastic_total_m, one.elastic_total_m);
}

fn rejected(d: PauDesign, field: &str) {
    let e = d.layout(&body_76()).unwrap_err();
    assert_eq!(e.field, field, "{e}");
    assert!(e.to_string().starts_with(field), "{e}");
}

#[test]
fn absurd_designs_are_rejected_naming_the_field() {
    rejected(
        PauDesign {
            fabric_length_m: -3.0,
            ..PauDesign::default()
        },
        "fabric_length_m",
    );
    rejected(
        PauDesign {
            fabric_length_m: f64::NAN,
            ..PauDesign::default()
        },
        "fabric_length_m",
    );
    rejected(
        PauDesign {
            fabric_width_m: 0.0,
            ..PauDesign::default()
        },
        "fabric_width_m",
    );
    // elastic longer than the fabric
    let mut d = PauDesign {
        fabric_length_m: 1.2,
        ..PauDesign::default()
    };
    d.waistband.elastic_ease_m = 0.6;
    rejected(d, "waistband.elastic_ease_m");
    // zero rows
    let mut d = PauDesign::default();
    d.waistband.row_count = 0;
    d.waistband.elastic_rows.clear();
    rejected(d, "waistband.row_count");
    // a row that does not exist carries elastic
    let mut d = PauDesign::default();
    d.waistband.elastic_rows = vec![1, 9];
    rejected(d, "waistband.elastic_rows");
    // rows deeper than the fold-down
    let mut d = PauDesign::default();
    d.waistband.fold_depth_m = inches(3.0);
    rejected(d, "waistband.fold_depth_m");
    // too narrow for the length
    rejected(
        PauDesign {
            length: FinishedLength::Ankle,
            fabric_width_m: inches(36.0),
            ..PauDesign::default()
        },
        "fabric_width_m",
    );
    // too short to pull over the hips
    rejected(
        PauDesign {
            fabric_length_m: 0.9,
            ..PauDesign::default()
        },
        "fabric_length_m",
    );
    rejected(
        PauDesign {
            length: FinishedLength::Custom(-0.2),
            ..PauDesign::default()
        },
        "length",
    );
    rejected(
        PauDesign {
            layers: 0,
            ..PauDesign::default()
        },
        "layers",
    );
    rejected(
        PauDesign {
            hem_tiers: vec![HemTier {
                depth_m: 0.2,
                fullness: 0.5,
            }],
            ..PauDesign::default()
        },
        "hem_tiers[0].fullness",
    );
    let mut d = PauDesign::default();
    d.fabric.areal_density_kg_m2 = -0.1;
    rejected(d, "fabric.areal_density_kg_m2");
    let mut d = PauDesign::default();
    d.print.repeat_cm = [0.0, 10.0];
    rejected(d, "print.repeat_cm[0]");
}
