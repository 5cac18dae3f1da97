//! The default project's cloth time on 1 and 2 threads, measured in one sitting: the skirt
//! danced for SECONDS (self-contact off, as the lead's `simulate --self-contact off` runs), the
//! cloth's own wall time per simulated second (the sum of the frames' `sim_ms`, as the report's
//! `cloth_wall_s`), the real-time factor and the process's CPU time over the run (on a loaded
//! machine the CPU time of one thread is the steadier figure), in the order the thread counts
//! are given. Docs/integrators.md ("Why the default project was slower on 2 threads") has the
//! figures.
//!
//! `cargo run --release -p project --example xpbd_threads -- [SECONDS] [SPACING_M] [THREADS...]`
//! (defaults: 5 s, the project's spacing 0.025 m, threads 1 2).

use project::{Project, Scene};
use std::path::Path;

fn main() {
    let mut args = std::env::args().skip(1);
    let seconds: f64 = args.next().map_or(5.0, |s| s.parse().expect("SECONDS"));
    let spacing: Option<f64> = args.next().map(|s| s.parse().expect("SPACING_M"));
    let mut threads: Vec<usize> = args.map(|s| s.parse().expect("THREADS")).collect();
    if threads.is_empty() {
        threads = vec![1, 2];
    }
    let mut project = Project::default();
    project.simulation.solver.self_contact.enabled = false;
    if let Some(s) = spacing {
        project.simulation.mesh.spacing_m = s;
    }
    for &t in &threads {
        let mut scene = Scene::build(&project, Path::new(".")).expect("the default scene");
        println!(
            "{} points, {} s danced, load: {}",
            scene.cloth().len(),
            seconds,
            std::fs::read_to_string("/proc/loadavg")
                .unwrap_or_default()
                .trim()
        );
        scene.set_threads(t);
        // the figures (skin, crossings) measured once at the end only: the cloth is timed
        scene.set_figure_period(u32::MAX);
        let frames = (seconds * project.simulation.frame_rate_hz).round() as usize;
        let mut cloth_ms = 0.0;
        let cpu0 = process_cpu_s();
        for _ in 0..frames {
            cloth_ms += scene.step_frame().sim_ms;
        }
        let cpu = process_cpu_s() - cpu0;
        let cloth_s = cloth_ms / 1000.0;
        println!(
            "threads {t}: cloth {cloth_s:.3} s for {seconds} s, {:.2}x real time, process CPU {cpu:.2} s, checksum {:.12}",
            seconds / cloth_s,
            scene
                .cloth()
                .positions()
                .iter()
                .map(|p| p.x + p.y + p.z)
                .sum::<f64>()
        );
    }
}

/// The process's CPU time so far (user + system, all threads), s, from /proc (0 elsewhere).
fn process_cpu_s() -> f64 {
    let stat = std::fs::read_to_string("/proc/self/stat").unwrap_or_default();
    let after = stat.rsplit_once(')').map_or("", |(_, r)| r);
    let f: Vec<f64> = after
        .split_whitespace()
        .map(|x| x.parse().unwrap_or(0.0))
        .collect();
    // fields 14 and 15 (utime, stime) are the 12th and 13th after the command name
    f.get(11)
        .zip(f.get(12))
        .map_or(0.0, |(u, s)| (u + s) / 100.0)
}
