//! The default project's free skirt stretches as little as the default solver makes it: its
//! structural strain (`simulate --report`'s `strain`, the worst frame of 10 s of dance) held to
//! the figures the default reaches.
//!
//! The goal of issue 14 is mean ≤ 0.1 %, 99th percentile ≤ 0.5 %, max ≤ 1.5 % (the mean of the
//! stretch, max(0, strain), so compressed springs in the folds do not cancel it). With the
//! strain limit's chain solve and its second round after the capsule contact, the default
//! reaches the mean and the 99th percentile: measured on the two-legged avatar mean 0.084 %,
//! p99 0.384 %, max 2.66 % (before them 0.297 %, 2.55 % and 11.9 %: a Gauss-Seidel pass
//! carries a correction one spring down a column, and the contact re-stretched what the limit
//! had shortened). Hanging the stitched rows at the fabric's length was tried and taken out:
//! with the two-legged avatar it made FB Euler's drape blow up at 1.8 s. The max, in the first rings below the last stitched row where the row holds
//! the fabric against the hips' capsules, is not at the goal yet. They are asserted here at what is reached
//! (docs/integrators.md, "Stiff fabric in real time"): the mean and p99 at the goal, the max as a
//! regression bound.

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
    // the goal for the mean and the 99th percentile; the max at what the default reaches
    // (goal 1.5 %)
    assert!(worst.mean <= MEAN_REACHED, "mean {:.3} %", pc(worst.mean));
    assert!(worst.p99 <= P99_REACHED, "p99 {:.3} %", pc(worst.p99));
    assert!(worst.max <= MAX_REACHED, "max {:.3} %", pc(worst.max));
}

/// The mean stretch the default reaches over 10 s (measured 0.084 %): the goal, 0.1 %.
const MEAN_REACHED: f64 = 0.001;

/// The 99th percentile the default reaches over 10 s (measured 0.384 %): the goal, 0.5 %.
const P99_REACHED: f64 = 0.005;

/// The max the default reaches over 10 s (measured 2.66 %), with a margin (goal 1.5 %).
const MAX_REACHED: f64 = 0.03;
