//! The default project's free skirt stretches as little as the default solver makes it: its
//! structural strain (`simulate --report`'s `strain`, the worst frame of 10 s of dance) held to
//! the figures measured when the tethers and the strain limit became the default.
//!
//! The goal of issue 14 is mean ≤ 0.1 %, 99th percentile ≤ 0.5 %, max ≤ 1.5 % (the mean of the
//! stretch, max(0, strain), so compressed springs in the folds do not cancel it). The default
//! reaches none of them yet: measured mean 0.297 %, p99 2.55 %, max 11.9 % with the 23 enclosing
//! capsules; the p99 and the max sit in the waistband (the first rings below the last stitched
//! row, pulled by rows whose targets disagree with the fabric's rest lengths) and where the
//! capsule contact pushes points. They are asserted here at what is reached (docs/integrators.md,
//! "Stiff fabric in real time"), as a regression bound: a change that stretches the skirt again
//! fails.

use project::{Project, Scene};
use std::path::Path;

#[test]
fn the_default_skirt_strain_over_ten_seconds_stays_within_its_bounds() {
    let project = Project::default();
    let mut scene = Scene::build(&project, Path::new(".")).expect("the default scene");
    // the crossing and skin figures are not what this test measures
    scene.set_figure_period(1000);
    let frames = (10.0 / scene.frame_dt()).round() as usize;
    let mut worst = cloth_core::StrainStats::default();
    for _ in 0..frames {
        let m = scene.step_frame();
        worst = worst.worst(m.strain);
    }
    let pc = |x: f64| x * 100.0;
    eprintln!(
        "default skirt strain over 10 s: mean {:.3} %, p99 {:.3} %, max {:.3} %",
        pc(worst.mean),
        pc(worst.p99),
        pc(worst.max)
    );
    // regression bounds at what the default reaches (goal: 0.1 %, 0.5 % and 1.5 %)
    assert!(worst.mean <= MEAN_REACHED, "mean {:.3} %", pc(worst.mean));
    assert!(worst.p99 <= P99_REACHED, "p99 {:.3} %", pc(worst.p99));
    assert!(worst.max <= MAX_REACHED, "max {:.3} %", pc(worst.max));
}

/// The mean stretch the default reaches over 10 s (measured 0.297 %), with a margin.
const MEAN_REACHED: f64 = 0.0035;

/// The 99th percentile the default reaches over 10 s (measured 2.55 %; 3.26 % on the two-legged
/// avatar with hands and toes and its seat relaxed, issue 13: 3.06 % with the avatar alone),
/// with a margin.
const P99_REACHED: f64 = 0.034;

/// The max the default reaches over 10 s (measured 11.9 %), with a margin.
const MAX_REACHED: f64 = 0.13;
