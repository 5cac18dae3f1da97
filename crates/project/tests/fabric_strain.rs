//! The default project's free skirt stretches as little as the default solver makes it: its
//! structural strain (`simulate --report`'s `strain`, the worst frame of 10 s of dance) held to
//! the goal of issue 14: mean ≤ 0.1 %, 99th percentile ≤ 0.5 %, max ≤ 1.5 % (the mean of the
//! stretch, max(0, strain), so compressed springs in the folds do not cancel it).
//!
//! With the strain limit's chain solve and its second round after the capsule contact, the
//! default reached the mean and the 99th percentile (mean 0.084 %, p99 0.384 %, max 2.66 % on
//! the two-legged avatar; before them 0.297 %, 2.55 % and 11.9 %). The max was in the first
//! ring below the last stitched row, on the hips' capsules, where one pair of Gauss-Seidel
//! passes after the contact did not take out what the contact left; with four pairs in that
//! round (the later three only for springs over three times the limit) the default reaches
//! mean 0.085 %, p99 0.314 %, max 1.42 % (docs/integrators.md, "The strain limit after
//! contact"; the max moves by a few tenths with the last bits of the step). With the stitched
//! rows pleated again to the fabric's length and hung at the fabric's distance below the row
//! above, at rest and every frame, and the waistband's free rings placed from them
//! (`SkirtMesh::seat_rows`, issue 14 item 2): mean 0.084 %, p99 0.325 %, max 1.24 %. Session 11
//! took the friction out of the capsule projection after the round after the contact (it undid
//! the round's shortening of springs pressed on the hips and knees) and the default to 7
//! substeps a frame with 8 pairs after the contact: mean 0.093 %, p99 0.338 %, max 1.120 %
//! (docs/integrators.md, "Fewer substeps a frame"). Session 12 left the points between two
//! stitched rows to the first pair of that round (they cannot bring both their springs to the
//! limit) and the default to 6 pairs: mean 0.093 %, p99 0.361 %, max 1.042 %
//! (docs/integrators.md, "The strain limit's round after contact without the waistband's
//! ping-pong"). Session 13 added the strain limit's touch-up after the last capsule projection
//! and took the default to 6 substeps a frame with 4 pairs: mean 0.0999 %, p99 0.420 %, max
//! 1.343 % (docs/integrators.md, "Six substeps a frame: the strain limit's touch-up after the
//! last capsule projection"); merged with the same session's change to the waistband's
//! springs (the rings between the rows in the first pass of a round only): mean 0.099 %, p99
//! 0.425 %, max 1.451 %. These are all the free structural springs together; counted by
//! direction the vertical springs miss the mean and the p99 (0.143 % and 0.517 %, the
//! horizontal 0.069 % and 0.270 %; `simulate --report` prints both).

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
    // the goal of issue 14
    assert!(worst.mean <= MEAN_REACHED, "mean {:.3} %", pc(worst.mean));
    assert!(worst.p99 <= P99_REACHED, "p99 {:.3} %", pc(worst.p99));
    assert!(worst.max <= MAX_REACHED, "max {:.3} %", pc(worst.max));
}

/// The mean stretch the default reaches over 10 s (measured 0.0999 %): the goal, 0.1 %.
const MEAN_REACHED: f64 = 0.001;

/// The 99th percentile the default reaches over 10 s (measured 0.420 %): the goal, 0.5 %.
const P99_REACHED: f64 = 0.005;

/// The max the default reaches over 10 s (measured 1.343 %): the goal, 1.5 %.
const MAX_REACHED: f64 = 0.015;
