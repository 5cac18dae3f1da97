//! `hula-cad simulate`: the `skirt-dance` scene without a window. Loading, the scene, the run
//! and the report all live in the `project` crate; this only reads arguments and writes files.

use super::{CliError, CliResult};
use cloth_core::Integrator;
use project::{GlbOptions, Project, RunReport, Scene, SkirtRecorder, paths};
use std::path::PathBuf;
use std::time::Instant;

/// Arguments of `hula-cad simulate`.
#[derive(clap::Args, Debug)]
#[command(
    after_help = "Exit codes: 0 ok; 1 the run became NaN/infinite or blew up (energy growth or \
spring stretch; report still written) or a file could not be written; 2 bad arguments or an \
unusable project (a value out of its range names the field and the range)."
)]
pub struct SimulateArgs {
    /// Project file (.ron); the built-in default project when omitted.
    pub project: Option<PathBuf>,
    /// Seconds of dance to simulate (after the drape). The project's `motion.speed` is the
    /// window's playback rate (wall clock → dance clock, the cloth slowed with the dance) and
    /// so does not change what is simulated here.
    #[arg(long, default_value_t = 10.0)]
    pub seconds: f64,
    /// Integrator: euler, fb-euler, rk4, implicit-euler or xpbd (with its recommended substep
    /// unless --substep is given).
    #[arg(long)]
    pub integrator: Option<Integrator>,
    /// Solver substep, s (overrides the project's / the integrator's).
    #[arg(long)]
    pub substep: Option<f64>,
    /// Write the report as JSON to this file.
    #[arg(long, value_name = "FILE.json")]
    pub report: Option<PathBuf>,
    /// Write the danced scene as one animated glTF binary to this file: the skinned avatar
    /// with its skeleton and dance, every skirt layer as a morph-target mesh, the print as a
    /// texture.
    #[arg(long, value_name = "FILE.glb")]
    pub glb: Option<PathBuf>,
    /// Frames per second sampled into the .glb.
    #[arg(long, default_value_t = 30.0)]
    pub glb_fps: f64,
    /// Leave the avatar out of the .glb (the skirt alone).
    #[arg(long)]
    pub glb_no_avatar: bool,
    /// Cloth-cloth contact of the skirt: on or off (overrides the project's setting; default
    /// on).
    #[arg(long, value_name = "on|off")]
    pub self_contact: Option<OnOff>,
    /// Threads the cloth step runs on (the results are the same bits for any count).
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u16).range(1..=256))]
    pub threads: u16,
}

/// A switch given as `on` or `off` on the command line.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum OnOff {
    On,
    Off,
}

impl OnOff {
    /// Whether the switch is `on`.
    pub fn is_on(self) -> bool {
        self == Self::On
    }
}

/// Runs `hula-cad simulate`.
pub fn run(args: SimulateArgs) -> CliResult {
    if !(args.seconds.is_finite() && args.seconds > 0.0 && args.seconds <= 3600.0) {
        return Err(CliError::usage(format!(
            "--seconds must be in (0, 3600], got {}",
            args.seconds
        )));
    }
    if !(args.glb_fps.is_finite() && args.glb_fps > 0.0 && args.glb_fps <= 240.0) {
        return Err(CliError::usage(format!(
            "--glb-fps must be in (0, 240], got {}",
            args.glb_fps
        )));
    }
    let (mut project, base, label) = match &args.project {
        Some(path) => {
            let (p, unknown) =
                Project::load_checked(path).map_err(|e| CliError::usage(e.to_string()))?;
            for u in unknown {
                eprintln!("hula-cad: warning: {u}");
            }
            (p, paths::base_dir_of(path), path.display().to_string())
        }
        None => (
            Project::default(),
            PathBuf::from("."),
            "built-in default".to_string(),
        ),
    };
    if let Some(i) = args.integrator {
        project.simulation.use_integrator(i);
    }
    if let Some(dt) = args.substep {
        project.simulation.solver.dt = dt;
    }
    if let Some(sc) = args.self_contact {
        project.simulation.solver.self_contact.enabled = sc.is_on();
    }
    project
        .validate()
        .map_err(|e| CliError::usage(format!("{label}: {e}")))?;

    let t0 = Instant::now();
    let mut scene =
        Scene::build(&project, &base).map_err(|e| CliError::usage(format!("{label}: {e}")))?;
    let build_s = t0.elapsed().as_secs_f64();
    scene.set_threads(args.threads.into());
    if scene.solver().threads() != usize::from(args.threads) {
        eprintln!(
            "hula-cad: warning: could not start {} threads; stepping on {}",
            args.threads,
            scene.solver().threads()
        );
    }
    let options = GlbOptions::new(args.glb_fps).with_avatar(!args.glb_no_avatar);
    let mut rec = match &args.glb {
        Some(_) => Some(
            SkirtRecorder::with_options(&scene, options)
                .map_err(|e| CliError::failure(e.to_string()))?,
        ),
        None => None,
    };
    let stats = project::simulate(&mut scene, args.seconds, rec.as_mut());
    let rep = stats.finish(&scene, &label, build_s);
    print_summary(&rep);
    if let Some(t) = scene.solver().self_contact_timing() {
        if scene.solver().settings.self_contact.enabled {
            println!(
                "self-contact: broad phase {:.3} s, narrow phase {:.3} s, response {:.3} s \
                 (drape included); last frame {} point-triangle and {} edge-edge candidates; \
                 collected in full {} times and renewed {} times ({} points) in {} \
                 substeps, {:.0} point-triangle and {:.0} edge-edge candidates a substep on \
                 average",
                t.broad_phase_s,
                t.narrow_phase_s,
                t.response_s,
                t.vertex_face,
                t.edge_edge,
                t.collections,
                t.renewals,
                t.renewed_points,
                t.checks,
                t.vertex_face_sum as f64 / t.checks.max(1) as f64,
                t.edge_edge_sum as f64 / t.checks.max(1) as f64,
            );
        }
    }

    if let Some(path) = &args.report {
        let json =
            serde_json::to_string_pretty(&rep).map_err(|e| CliError::failure(e.to_string()))?;
        project::write_atomic(path, json.as_bytes())
            .map_err(|e| CliError::failure(format!("cannot write {}: {e}", path.display())))?;
    }
    if let (Some(path), Some(rec)) = (&args.glb, &rec) {
        let clip = rec.clip();
        clip.write_glb(path)
            .map_err(|e| CliError::failure(e.to_string()))?;
        println!(
            "scene animation: {} ({} frames, {:.2} s; {} skirt layer(s){})",
            path.display(),
            clip.frame_count(),
            clip.duration_s(),
            clip.layers().len(),
            if clip.has_avatar() { ", avatar" } else { "" }
        );
    }
    if rep.non_finite {
        return Err(CliError::failure(format!(
            "the simulation became NaN or infinite at t = {:.3} s",
            rep.first_non_finite_s.unwrap_or(0.0)
        )));
    }
    if rep.blow_up.blew_up() {
        return Err(CliError::failure(format!(
            "the simulation blew up: the energy grew by {:.3e} J and a spring stretched to {:.2} \
             times its rest length (limits {} J per kg of cloth, {}x); try a smaller substep or \
             a stable integrator (xpbd, implicit-euler)",
            rep.blow_up.energy_growth,
            rep.blow_up.max_stretch_ratio,
            project::BLOW_UP_ENERGY_J_PER_KG,
            project::BLOW_UP_STRETCH_RATIO
        )));
    }
    Ok(())
}

fn print_summary(r: &RunReport) {
    println!(
        "scene {} ({}), integrator {}, substep {:.3e} s",
        r.scene, r.project, r.integrator, r.substep_s
    );
    println!(
        "particles {}, springs {}, frames {} ({:.2} s simulated)",
        r.particles, r.springs, r.frames, r.simulated_s
    );
    println!(
        "wall {:.2} s: {:.3} wall s per simulated s, real-time factor {:.3} (build + drape {:.2} s)",
        r.wall_s, r.wall_s_per_sim_s, r.real_time_factor, r.build_s
    );
    println!(
        "deepest penetration {:.2} mm at t = {:.2} s; point-frames inside a capsule {:.4} %",
        r.max_penetration_mm,
        r.max_penetration_time_s,
        100.0 * r.inside_share
    );
    println!(
        "against the skin: deepest {:.2} mm at t = {:.2} s; point-frames inside the skin {}",
        r.skin_penetration_max_mm, r.skin_penetration_max_time_s, r.skin_inside_point_frames
    );
    println!(
        "CAPSULE FIT: {} ({} capsules; the avatar's skin stands up to {:.1} mm outside them, \
         mean gap {:.1} mm)",
        r.fit_verdict.to_uppercase(),
        r.capsules,
        r.fit_max_poke_out_mm,
        r.fit_mean_gap_mm
    );
    let (e0, e1) = (
        r.energy.total_j.first().copied().unwrap_or(0.0),
        r.energy.total_j.last().copied().unwrap_or(0.0),
    );
    println!(
        "energy {e0:.4} J -> {e1:.4} J; non-finite: {}",
        if r.non_finite { "YES" } else { "no" }
    );
    println!(
        "blow-up check: {} (energy growth {:.3e} J, largest spring stretch {:.3}x)",
        r.blow_up.verdict, r.blow_up.energy_growth, r.blow_up.max_stretch_ratio
    );
    let pc = |s: &cloth_core::StrainStats| {
        format!(
            "mean {:.3} %, p99 {:.3} %, max {:.3} %",
            100.0 * s.mean,
            100.0 * s.p99,
            100.0 * s.max
        )
    };
    println!(
        "free skirt strain, worst frame: {}; vertical {}; horizontal {}",
        pc(&r.strain),
        pc(&r.strain_vertical),
        pc(&r.strain_horizontal)
    );
    if r.fabric_softened_by > 1.0 {
        println!(
            "the fabric was simulated {:.0}x softer in stretch than it is (the explicit \
             integrator's stiffness cap): the strain above is not the fabric's",
            r.fabric_softened_by
        );
    }
    println!(
        "crossing triangle pairs: at most {} in a frame (t = {:.2} s), {} of {} frames with any",
        r.self_intersections_max,
        r.self_intersections_max_time_s,
        r.self_intersections_frames,
        r.frames
    );
}
