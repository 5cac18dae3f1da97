//! Hashes of the positions of the contact scenes (`fold-drop`, `twist-tube`) after some frames
//! with the cloth-cloth contact on, XPBD at 1/60 s and FB Euler at 1/1920 s, to check that a
//! change of the contact keeps the same bits; prints the solver's CPU time too.
//!
//! `cargo run -p cloth-core --example self_contact_hash -- [FRAMES_XPBD] [FRAMES_FB_EULER]`

use cloth_core::scenes::{BenchScene, Scene};
use cloth_core::{Integrator, Solver};
use std::time::Instant;

fn hash(scene: &Scene) -> u64 {
    let mut hash = 0xcbf2_9ce4_8422_2325u64;
    for p in scene.cloth.positions() {
        for x in [p.x, p.y, p.z] {
            hash = (hash ^ x.to_bits()).wrapping_mul(0x100_0000_01b3);
        }
    }
    hash
}

fn main() {
    let mut args = std::env::args()
        .skip(1)
        .map(|a| a.parse::<usize>().expect("FRAMES"));
    let (xpbd_frames, fb_frames) = (args.next().unwrap_or(60), args.next().unwrap_or(40));
    for which in [BenchScene::FoldDrop, BenchScene::TwistTube] {
        for (integrator, dt, frames) in [
            (Integrator::Xpbd, 1.0 / 60.0, xpbd_frames),
            (Integrator::FbEuler, 1.0 / 1920.0, fb_frames),
        ] {
            let mut scene = which.build(None);
            let mut settings = scene.settings;
            settings.integrator = integrator;
            settings.dt = dt;
            settings.self_contact.enabled = true;
            let mut solver = Solver::new(settings, &scene.cloth);
            solver.set_contact_mesh(&scene.triangles).unwrap();
            let t0 = Instant::now();
            for f in 0..frames {
                if let Some(m) = &scene.motion {
                    m.pose(f as f64 / 60.0, &mut scene.cloth, &mut scene.capsules);
                }
                solver.advance(&mut scene.cloth, &scene.capsules, 1.0 / 60.0);
            }
            let t = solver.self_contact_timing().unwrap_or_default();
            println!(
                "{} {:?} {frames} frames: hash {:016x}, {:.3} s, response {:.3} s, projections {}",
                which.name(),
                integrator,
                hash(&scene),
                t0.elapsed().as_secs_f64(),
                t.response_s,
                t.projections,
            );
        }
    }
}
