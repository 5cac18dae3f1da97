//! Where a multi-threaded step's time goes, on a machine too busy for wall-clock speed-ups:
//! runs the tube of `hula-cad bench scaling` (the pa'u tube at 2 cm over the hips' capsules,
//! frames of 1/60 s) with one integrator on `THREADS` threads and prints, per thread of the
//! process, the CPU time it ran, the time it waited runnable for a core (the load's share),
//! its voluntary context switches (each one a sleep: a hand-off that an idle machine pays in
//! wake-up latency) and its involuntary ones, then per simulated second the process's CPU
//! time and sleeps, and a hash of the final positions' bits (the same for every count).
//!
//! ```text
//! cargo run -p cloth-core --example threads_work -- INTEGRATOR POINTS THREADS [SECONDS]
//! ```
//! `INTEGRATOR` is `fb-euler` (1/1920 s) or `xpbd` (1/60 s, ten substeps); `SECONDS` 0.5 by
//! default. Run it under `perf stat --per-thread -e instructions` to split the work by thread.

use cloth_core::scenes::{self, PAU_COLUMNS, PAU_ROWS, PAU_SPACING};
use cloth_core::{Integrator, Solver};
use std::hash::{Hash, Hasher};
use std::time::Instant;

/// Frame of the bench, s (one `advance` per frame).
const FRAME_S: f64 = 1.0 / 60.0;

/// One thread's figures from /proc (Linux).
#[derive(Debug, Default, Clone)]
struct ThreadStat {
    name: String,
    /// CPU time run, ns.
    run_ns: u64,
    /// Time runnable but waiting for a core, ns.
    wait_ns: u64,
    voluntary: u64,
    involuntary: u64,
}

/// Every thread of this process.
fn thread_stats() -> Vec<(u64, ThreadStat)> {
    let mut out = Vec::new();
    let Ok(dir) = std::fs::read_dir("/proc/self/task") else {
        return out;
    };
    for e in dir.flatten() {
        let tid: u64 = e.file_name().to_string_lossy().parse().unwrap_or(0);
        let p = e.path();
        let read = |f: &str| std::fs::read_to_string(p.join(f)).unwrap_or_default();
        let sched: Vec<u64> = read("schedstat")
            .split_whitespace()
            .filter_map(|s| s.parse().ok())
            .collect();
        let status = read("status");
        let field = |key: &str| {
            status
                .lines()
                .find_map(|l| l.strip_prefix(key))
                .and_then(|v| v.trim().parse().ok())
                .unwrap_or(0)
        };
        out.push((
            tid,
            ThreadStat {
                name: read("comm").trim().to_string(),
                run_ns: sched.first().copied().unwrap_or(0),
                wait_ns: sched.get(1).copied().unwrap_or(0),
                voluntary: field("voluntary_ctxt_switches:"),
                involuntary: field("nonvoluntary_ctxt_switches:"),
            },
        ));
    }
    out.sort_by_key(|t| t.0);
    out
}

fn main() {
    let mut args = std::env::args().skip(1);
    let integrator = match args.next().as_deref() {
        Some("fb-euler") => Integrator::FbEuler,
        Some("xpbd") => Integrator::Xpbd,
        other => panic!("INTEGRATOR: fb-euler or xpbd, not {other:?}"),
    };
    let points: usize = args.next().map_or(16_384, |s| s.parse().expect("POINTS"));
    let threads: usize = args.next().map_or(2, |s| s.parse().expect("THREADS"));
    let seconds: f64 = args.next().map_or(0.5, |s| s.parse().expect("SECONDS"));
    // the bench's tube shape (bench scaling's `tube_shape`)
    let aspect = PAU_COLUMNS as f64 / PAU_ROWS as f64;
    let rows = ((points as f64 / aspect).sqrt().round() as usize).max(2);
    let columns = ((points as f64 / rows as f64).round() as usize).max(8);
    let spacing = PAU_SPACING.max(1.3 / columns as f64);
    let (mut cloth, mut settings, capsules) = scenes::pau_tube(columns, rows, spacing);
    settings.integrator = integrator;
    settings.dt = match integrator {
        Integrator::Xpbd => FRAME_S,
        _ => 1.0 / 1920.0,
    };
    let mut solver = Solver::new(settings, &cloth);
    solver.set_threads(threads);
    // one frame first, so that the pool's threads exist and the buffers are warm
    solver.advance(&mut cloth, &capsules, FRAME_S);
    let before = thread_stats();
    let frames = (seconds / FRAME_S).round() as usize;
    let start = Instant::now();
    for _ in 0..frames {
        solver.advance(&mut cloth, &capsules, FRAME_S);
    }
    let wall = start.elapsed().as_secs_f64();
    let after = thread_stats();
    let load = std::fs::read_to_string("/proc/loadavg").unwrap_or_default();
    println!(
        "{} {} points ({columns}x{rows}), {threads} threads, {frames} frames; load {}",
        integrator.name(),
        cloth.len(),
        load.split_whitespace()
            .take(3)
            .collect::<Vec<_>>()
            .join(" ")
    );
    println!(
        "{:<16} {:>10} {:>12} {:>10} {:>10}",
        "thread", "cpu ms", "runq wait ms", "sleeps", "preempted"
    );
    let (mut cpu, mut sleeps) = (0u64, 0u64);
    for (tid, a) in &after {
        let b = before
            .iter()
            .find(|(t, _)| t == tid)
            .map(|(_, s)| s.clone())
            .unwrap_or_default();
        let d = ThreadStat {
            name: a.name.clone(),
            run_ns: a.run_ns - b.run_ns,
            wait_ns: a.wait_ns - b.wait_ns,
            voluntary: a.voluntary - b.voluntary,
            involuntary: a.involuntary - b.involuntary,
        };
        if d.run_ns == 0 {
            continue;
        }
        cpu += d.run_ns;
        sleeps += d.voluntary;
        println!(
            "{:<16} {:>10.1} {:>12.1} {:>10} {:>10}",
            d.name,
            d.run_ns as f64 * 1e-6,
            d.wait_ns as f64 * 1e-6,
            d.voluntary,
            d.involuntary
        );
    }
    let sim = frames as f64 * FRAME_S;
    let mut h = std::collections::hash_map::DefaultHasher::new();
    for p in cloth.positions() {
        p.x.to_bits().hash(&mut h);
        p.y.to_bits().hash(&mut h);
        p.z.to_bits().hash(&mut h);
    }
    println!(
        "per simulated s: wall {:.4} s, process cpu {:.4} s, sleeps {:.0} ({:.2} a frame); positions hash {:016x}",
        wall / sim,
        cpu as f64 * 1e-9 / sim,
        sleeps as f64 / sim,
        sleeps as f64 / frames as f64,
        h.finish()
    );
}
