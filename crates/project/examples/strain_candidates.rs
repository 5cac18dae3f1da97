//! The XPBD candidates of docs/integrators.md ("Stiff fabric in real time"), measured on the
//! default project in one sitting: for each, the free skirt's structural strain (worst frame
//! of the run: mean, 99th percentile, max) and the cloth's own wall time per simulated second.
//!
//! `cargo run --release -p project --example strain_candidates -- [SECONDS] [NAME...]`
//! (from the repository root; the names are those printed by `--list`, or `default/N/P`: the
//! default with N substeps a frame and P pairs of passes after the contact, or
//! `default/N/P/L`: that with the strain limit L per cent; all when none given).

use project::{Project, Scene};
use std::path::Path;

/// A candidate: its name and how it changes the default project's XPBD settings.
type Candidate = (&'static str, fn(&mut cloth_core::XpbdSettings));

const CANDIDATES: [Candidate; 20] = [
    ("default-before", |x| {
        x.iterations = 1;
        x.tethers = false;
        x.strain_limit = None;
    }),
    ("iterations-2", |x| {
        x.iterations = 2;
        x.tethers = false;
        x.strain_limit = None;
    }),
    ("iterations-4", |x| {
        x.iterations = 4;
        x.tethers = false;
        x.strain_limit = None;
    }),
    ("iterations-4-sor-1.5", |x| {
        x.iterations = 4;
        x.over_relaxation = 1.5;
        x.tethers = false;
        x.strain_limit = None;
    }),
    ("substeps-20", |x| {
        x.iterations = 1;
        x.max_substep = 1.0 / 1200.0;
        x.tethers = false;
        x.strain_limit = None;
    }),
    ("substeps-40", |x| {
        x.iterations = 1;
        x.max_substep = 1.0 / 2400.0;
        x.tethers = false;
        x.strain_limit = None;
    }),
    ("tethers", |x| {
        x.iterations = 1;
        x.tethers = true;
        x.strain_limit = None;
    }),
    ("strain-limit-0.5%", |x| {
        x.iterations = 1;
        x.tethers = false;
        x.strain_limit = Some(0.005);
    }),
    ("tethers+limit-0.5%", |x| {
        x.iterations = 1;
        x.tethers = true;
        x.strain_limit = Some(0.005);
    }),
    ("tethers+limit-0.1%", |x| {
        x.iterations = 1;
        x.tethers = true;
        x.strain_limit = Some(0.001);
    }),
    ("tethers+limit-0.1%+it2", |x| {
        x.iterations = 2;
        x.tethers = true;
        x.strain_limit = Some(0.001);
    }),
    ("tethers+limit-0.1%+sub20", |x| {
        x.iterations = 1;
        x.max_substep = 1.0 / 1200.0;
        x.tethers = true;
        x.strain_limit = Some(0.001);
    }),
    ("tethers+limit-0.1%+passes4", |x| {
        x.tethers = true;
        x.strain_limit = Some(0.001);
        x.strain_limit_passes = 4;
    }),
    ("tethers+limit-0.1%+passes8", |x| {
        x.tethers = true;
        x.strain_limit = Some(0.001);
        x.strain_limit_passes = 8;
    }),
    ("tethers+limit-0.1%+chains", |x| {
        x.tethers = true;
        x.strain_limit = Some(0.001);
        x.strain_limit_chains = true;
    }),
    ("tethers+limit-0.1%+contact", |x| {
        x.tethers = true;
        x.strain_limit = Some(0.001);
        x.strain_limit_contact = true;
    }),
    ("chains+contact, one pair after contact", |x| {
        x.tethers = true;
        x.strain_limit = Some(0.001);
        x.strain_limit_chains = true;
        x.strain_limit_contact = true;
    }),
    ("default (chains+contact)", |x| {
        x.tethers = true;
        x.strain_limit = Some(0.001);
        x.strain_limit_chains = true;
        x.strain_limit_contact = true;
        x.strain_limit_contact_passes = Some(project::DEFAULT_XPBD_CONTACT_PASSES);
    }),
    ("default, substep 1/300", |x| {
        x.tethers = true;
        x.strain_limit = Some(0.001);
        x.strain_limit_chains = true;
        x.strain_limit_contact = true;
        x.strain_limit_contact_passes = Some(project::DEFAULT_XPBD_CONTACT_PASSES);
        x.max_substep = 1.0 / 300.0;
    }),
    ("default, substep 1/400", |x| {
        x.tethers = true;
        x.strain_limit = Some(0.001);
        x.strain_limit_chains = true;
        x.strain_limit_contact = true;
        x.strain_limit_contact_passes = Some(project::DEFAULT_XPBD_CONTACT_PASSES);
        x.max_substep = 1.0 / 400.0;
    }),
];

/// A candidate named `default/SUBSTEPS/CONTACT_PASSES` (e.g. `default/8/6`): the default
/// project's settings with `SUBSTEPS` substeps a 60 Hz frame and that many pairs of strain-limit
/// passes after the contact; `default/SUBSTEPS/CONTACT_PASSES/LIMIT` (e.g. `default/6/4/0.08`)
/// also with the strain limit `LIMIT` per cent.
fn custom(name: &str) -> Option<(String, cloth_core::XpbdSettings)> {
    let mut parts = name.strip_prefix("default/")?.split('/');
    let substeps: f64 = parts.next()?.parse().ok()?;
    let contact_passes: u32 = parts.next()?.parse().ok()?;
    let mut x = Project::default().simulation.solver.xpbd;
    x.max_substep = 1.0 / (60.0 * substeps);
    x.strain_limit_contact_passes = Some(contact_passes);
    if let Some(limit) = parts.next() {
        let percent: f64 = limit.parse().ok()?;
        x.strain_limit = Some(percent / 100.0);
    }
    Some((name.to_string(), x))
}

/// The settings every candidate starts from: the default project's, without the strain limit's
/// chain solve, second round after contact and extra passes (each candidate names its own).
fn baseline(x: &mut cloth_core::XpbdSettings) {
    x.strain_limit_passes = 1;
    x.strain_limit_chains = false;
    x.strain_limit_contact = false;
    x.strain_limit_contact_passes = None;
}

fn main() {
    let mut args = std::env::args().skip(1).peekable();
    if args.peek().map(String::as_str) == Some("--list") {
        for (name, _) in CANDIDATES {
            println!("{name}");
        }
        return;
    }
    let seconds: f64 = args
        .next()
        .map(|s| s.parse().expect("SECONDS is a number"))
        .unwrap_or(10.0);
    let names: Vec<String> = args.collect();
    println!(
        "{:<28} {:>9} {:>8} {:>8} {:>8} {:>8} {:>8} {:>8}",
        "candidate", "cloth s/s", "mean %", "p99 %", "max %", "v mean", "v p99", "h p99"
    );
    let custom: Vec<(String, cloth_core::XpbdSettings)> =
        names.iter().filter_map(|n| custom(n)).collect();
    let listed = CANDIDATES
        .iter()
        .filter(|(name, _)| names.is_empty() || names.iter().any(|n| n == name))
        .map(|(name, change)| {
            let mut x = Project::default().simulation.solver.xpbd;
            baseline(&mut x);
            change(&mut x);
            (name.to_string(), x)
        });
    for (name, xpbd) in listed.chain(custom) {
        let name = name.as_str();
        let mut project = Project::default();
        project.simulation.solver.xpbd = xpbd;
        project.validate().expect("a valid candidate");
        let mut scene = Scene::build(&project, Path::new(".")).expect("the default scene");
        let stats = project::simulate(&mut scene, seconds, None);
        let rep = stats.finish(&scene, name, 0.0);
        let pc = 100.0;
        println!(
            "{:<28} {:>9.3} {:>8.4} {:>8.3} {:>8.3} {:>8.3} {:>8.3} {:>8.3}",
            name,
            rep.cloth_wall_s / seconds,
            rep.strain.mean * pc,
            rep.strain.p99 * pc,
            rep.strain.max * pc,
            rep.strain_vertical.mean * pc,
            rep.strain_vertical.p99 * pc,
            rep.strain_horizontal.p99 * pc,
        );
    }
}
