//! Untangling a tangled start (issue 12): two sheets started one part way through the other,
//! and a sheet folded with its flap poked through itself, come free of crossings within one
//! second of simulation with cloth-cloth contact on (XPBD at 1/60 s, FB Euler at 1/1920 s);
//! with the contact off they stay crossed, and the run is bit for bit that of a solver
//! without a contact mesh. Gravity is off, so nothing but the untangling separates them.

use cloth_core::scenes::{self, BenchScene};
use cloth_core::{
    Cloth, Integrator, SelfIntersections, SimSettings, Solver, SpringKind, SpringParams,
    grid_triangles,
};
use glam::DVec3;

const FRAME_S: f64 = 1.0 / 60.0;
/// Grid spacing of the test sheets, m.
const SPACING: f64 = 0.025;

const METHODS: [(Integrator, f64); 2] = [
    (Integrator::Xpbd, 1.0 / 60.0),
    (Integrator::FbEuler, 1.0 / 1920.0),
];

/// A grid sheet of `nx` x `ny` points of that fabric from `origin` along `du` and `dv`.
fn sheet(nx: usize, ny: usize, origin: DVec3, du: DVec3, dv: DVec3) -> Cloth {
    Cloth::grid(
        nx,
        ny,
        origin,
        du,
        dv,
        0.15 * SPACING * SPACING,
        scenes::fabric_springs(),
    )
}

/// `b`'s points and springs added after `a`'s (two sheets of one cloth).
fn join(mut a: Cloth, b: &Cloth) -> Cloth {
    let base = a.len() as u32;
    for (&x, &m) in b.positions().iter().zip(b.masses()) {
        a.add_point(x, m);
    }
    for (s, &kind) in b.springs().iter().zip(b.spring_kinds()) {
        let params = SpringParams {
            stiffness: s.stiffness,
            damping: s.damping,
        };
        a.add_spring_with_rest(base + s.a, base + s.b, kind, params, s.rest_length);
    }
    a
}

/// A tangled start: its cloth and triangles.
struct Tangle {
    cloth: Cloth,
    triangles: Vec<[u32; 3]>,
}

/// A 9 x 9 horizontal sheet (0.2 m square, y = 0) and a 9 x 7 sheet tilted 60° through it,
/// its lowest 2.6 rows (of 8) below the first: a contour across the second sheet that ends
/// at its borders, inside the first (off the first's grid lines, so that no edge merely
/// touches one of its edges).
fn sheets_through_each_other() -> Tangle {
    let (c, s) = (60f64.to_radians().cos(), 60f64.to_radians().sin());
    let du = DVec3::new(c, s, 0.0) * SPACING;
    let tilted = sheet(
        9,
        7,
        DVec3::new(-0.04, 0.0, -0.07) - du * 2.6,
        du,
        DVec3::Z * SPACING,
    );
    let flat = sheet(
        9,
        9,
        DVec3::new(-0.1, 0.0, -0.1),
        DVec3::X * SPACING,
        DVec3::Z * SPACING,
    );
    let mut triangles = grid_triangles(9, 7);
    let base = tilted.len() as u32;
    triangles.extend(grid_triangles(9, 9).iter().map(|t| t.map(|i| i + base)));
    Tangle {
        cloth: join(tilted, &flat),
        triangles,
    }
}

/// A strip of 13 x 5 points (0.025 m apart): columns 0-6 flat at y = 0, columns 7-8 round a
/// fold of radius 16 mm, columns 9-12 a flap coming back over the flat part, sloping 31° down
/// and dipping most in the middle row, so that its tip pokes through the flat part. Without
/// bending springs.
fn sheet_folded_through_itself() -> Tangle {
    let (nx, ny) = (13, 5);
    // no bending springs: nothing unfolds the flap but the untangling
    let mut springs = scenes::fabric_springs();
    springs.bending.stiffness = 0.0;
    let mut cloth = Cloth::grid(
        nx,
        ny,
        DVec3::ZERO,
        DVec3::X * SPACING,
        DVec3::Z * SPACING,
        0.15 * SPACING * SPACING,
        springs,
    );
    let r = 0.016;
    let slope = 31f64.to_radians();
    for j in 0..ny {
        for i in 7..nx {
            let (x, y) = match i {
                7 => (6.0 * SPACING + r, r),
                8 => (6.0 * SPACING, 2.0 * r),
                _ => {
                    let along = (i - 8) as f64 * SPACING;
                    let dip = 0.012 * (1.0 - (j as f64 - 2.0).abs() / 2.0) * (i - 8) as f64 / 4.0;
                    (
                        6.0 * SPACING - along * slope.cos(),
                        2.0 * r - along * slope.sin() - dip,
                    )
                }
            };
            let k = (j * nx + i) as u32;
            cloth.place(k, DVec3::new(x, y, j as f64 * SPACING));
        }
    }
    Tangle {
        cloth,
        triangles: grid_triangles(nx, ny),
    }
}

/// The settings of the contact scenes without gravity, for `(integrator, dt)`.
fn settings((integrator, dt): (Integrator, f64), contact: bool) -> SimSettings {
    let mut s = BenchScene::FoldDrop.build(None).settings;
    s.integrator = integrator;
    s.dt = dt;
    s.gravity = DVec3::ZERO;
    s.self_contact.enabled = contact;
    s
}

/// Runs `frames` frames; returns the crossing pairs at each frame end and the cloth.
fn run(
    tangle: &Tangle,
    method: (Integrator, f64),
    frames: usize,
    contact: bool,
    mesh: bool,
) -> (Vec<usize>, Cloth) {
    let mut cloth = tangle.cloth.clone();
    let mut solver = Solver::new(settings(method, contact), &cloth);
    if mesh {
        solver.set_contact_mesh(&tangle.triangles).unwrap();
    }
    let mut counter = SelfIntersections::new();
    let mut counts = Vec::with_capacity(frames);
    for f in 0..frames {
        let r = solver.advance(&mut cloth, &[], FRAME_S);
        assert!(r.finite, "frame {f}");
        let n = counter.count(cloth.positions(), &tangle.triangles);
        let expected = (contact && mesh).then_some(n);
        assert_eq!(
            solver.frame_end_crossings(),
            expected,
            "the contact's own count"
        );
        counts.push(n);
    }
    if let Some(t) = solver.self_contact_timing() {
        println!("  {t:?}");
    }
    (counts, cloth)
}

/// The tangle comes apart within 1 s with the contact on, and stays apart to 1.5 s; off, it
/// stays crossed.
fn untangles(name: &str, tangle: &Tangle) {
    let start = SelfIntersections::new().count(tangle.cloth.positions(), &tangle.triangles);
    assert!(start > 0, "{name} must start crossed");
    for method in METHODS {
        let (off, _) = run(tangle, method, 60, false, true);
        let (on, _) = run(tangle, method, 90, true, true);
        let free_at = on.iter().position(|&n| n == 0);
        println!(
            "{name} {}: start {start}, off at 1 s {}, on: first free frame {free_at:?}, max after \
             it {:?}",
            method.0,
            off[59],
            free_at.map(|f| on[f..].iter().max())
        );
        assert!(off[59] > 0, "{name} {}: off, it stays crossed", method.0);
        let free_at = free_at.unwrap_or(usize::MAX);
        assert!(
            free_at < 60,
            "{name} {}: still crossed at 1 s: {on:?}",
            method.0
        );
        assert!(
            on[free_at..].iter().all(|&n| n == 0),
            "{name} {}: crossed again: {on:?}",
            method.0
        );
    }
}

#[test]
fn two_sheets_one_part_way_through_the_other_come_apart_within_a_second() {
    untangles("sheets", &sheets_through_each_other());
}

#[test]
fn a_sheet_folded_through_itself_comes_apart_within_a_second() {
    untangles("fold", &sheet_folded_through_itself());
}

#[test]
fn with_contact_off_a_tangled_run_is_that_of_a_solver_without_contact() {
    let tangle = sheets_through_each_other();
    for method in METHODS {
        let (_, with_mesh) = run(&tangle, method, 20, false, true);
        let (_, without) = run(&tangle, method, 20, true, false);
        assert_eq!(with_mesh.positions(), without.positions());
        assert_eq!(with_mesh.velocities(), without.velocities());
    }
}

#[test]
fn the_tangled_starts_have_their_springs_near_rest() {
    // the fold is built from the flat grid's springs: no spring stretched by more than 15 %
    for tangle in [sheets_through_each_other(), sheet_folded_through_itself()] {
        let x = tangle.cloth.positions();
        for (s, kind) in tangle
            .cloth
            .springs()
            .iter()
            .zip(tangle.cloth.spring_kinds())
        {
            if *kind == SpringKind::Bending {
                continue;
            }
            let len = x[s.a as usize].distance(x[s.b as usize]);
            assert!(
                (len / s.rest_length - 1.0).abs() < 0.15,
                "{kind:?} {} {}: {len} for {}",
                s.a,
                s.b,
                s.rest_length
            );
        }
    }
}

/// A solver restored to a snapshot taken while a tangle is being pushed apart (the regions
/// found, the contact exempt on them, the candidates and their sides of that moment) steps on
/// bit for bit as the original did: the same solver after running on, and a new one.
#[test]
fn a_solver_restored_mid_untangle_steps_on_bit_for_bit() {
    let tangle = sheets_through_each_other();
    for method in METHODS {
        let mut cloth = tangle.cloth.clone();
        let mut solver = Solver::new(settings(method, true), &cloth);
        solver.set_contact_mesh(&tangle.triangles).unwrap();
        // one frame in: still crossed, regions being pushed (fb-euler frees it at frame 10,
        // xpbd at frame 2: a frame in, both are mid-untangle)
        solver.advance(&mut cloth, &[], FRAME_S);
        let tangled = solver.self_contact_timing().unwrap().tangled_pairs;
        assert!(tangled > 0, "{}: mid-untangle at the snapshot", method.0);
        let snap = solver.snapshot(&cloth);
        let at_snapshot = cloth.clone();
        let frames = 12;
        let mut original = Vec::new();
        for _ in 0..frames {
            solver.advance(&mut cloth, &[], FRAME_S);
            original.push(cloth.clone());
        }
        let free = SelfIntersections::new().count(cloth.positions(), &tangle.triangles);
        assert_eq!(free, 0, "{}: untangled by the end", method.0);
        let mut fresh = Solver::new(settings(method, true), &cloth);
        fresh.set_contact_mesh(&tangle.triangles).unwrap();
        for (who, s) in [
            ("the same solver", &mut solver),
            ("a new solver", &mut fresh),
        ] {
            let mut c = cloth.clone();
            s.restore(&mut c, &snap).unwrap();
            assert_eq!(c, at_snapshot);
            assert_eq!(s.self_contact_timing().unwrap().tangled_pairs, tangled);
            for (f, want) in original.iter().enumerate() {
                s.advance(&mut c, &[], FRAME_S);
                assert!(
                    c.positions() == want.positions() && c.velocities() == want.velocities(),
                    "{} {who}: frame {} after the restore differs",
                    method.0,
                    f + 1
                );
            }
        }
    }
}
