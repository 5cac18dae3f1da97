//! Times the `drape-capsules` scene (64 x 24 by default, FB Euler at 1/1920 s, no cloth-cloth
//! contact) the way `hula-cad bench run` does, frame by frame, and prints the wall time per
//! simulated second with a hash of the final positions' bits (to check that a change keeps them).
//!
//! ```text
//! cargo run --release -p cloth-core --example drape_capsules -- [SECONDS] [THREADS] [NX NY]
//! ```

use cloth_core::Solver;
use cloth_core::scenes::BenchScene;
use std::time::Instant;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let arg = |i: usize, default: f64| args.get(i).map_or(default, |a| a.parse().expect("a number"));
    let seconds = arg(0, 4.0);
    let threads = arg(1, 1.0) as usize;
    let grid = (arg(2, 64.0) as usize, arg(3, 24.0) as usize);
    let mut scene = BenchScene::DrapeCapsules.build(Some(grid));
    scene.settings.self_contact.enabled = false;
    // the step `bench run --dt 0.000520833333` takes
    let dt = 0.000520833333;
    scene.settings.dt = dt;
    let mut solver = Solver::new(scene.settings, &scene.cloth);
    solver.set_threads(threads);
    let total = (seconds / dt).round() as usize;
    let per_frame = (1.0 / 60.0 / dt).round() as usize;
    let start = Instant::now();
    let mut done = 0;
    while done < total {
        let n = per_frame.min(total - done);
        done += solver
            .advance(&mut scene.cloth, &scene.capsules, n as f64 * dt)
            .substeps;
    }
    let wall = start.elapsed().as_secs_f64();
    let mut hash = 0xcbf2_9ce4_8422_2325u64;
    for p in scene.cloth.positions() {
        for x in [p.x, p.y, p.z] {
            hash = (hash ^ x.to_bits()).wrapping_mul(0x100_0000_01b3);
        }
    }
    println!(
        "wall_s_per_sim_s {:.4} points {} hash {hash:016x}",
        wall / (done as f64 * dt),
        scene.cloth.len()
    );
}
