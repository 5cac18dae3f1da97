//! No heap allocation inside a step: a counting global allocator watches `Solver::step` and
//! `Solver::advance` with every force term on (capsules, moving capsules, wind, air damping,
//! spring dashpots, friction, an attached point), for the explicit integrators and for the
//! stable ones (backward Euler, XPBD with one and with several iterations).

use cloth_core::{Integrator, SimSettings, Solver, scenes};
use glam::DVec3;
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

struct Counting;

thread_local! {
    /// Only this thread's allocations count, and only while this is set (the harness and the
    /// other tests allocate on their own threads).
    static WATCHING: Cell<bool> = const { Cell::new(false) };
    /// Allocations seen on this thread while watching.
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

fn note() {
    if WATCHING.try_with(|w| w.get()).unwrap_or(false) {
        let _ = ALLOCATIONS.try_with(|a| a.set(a.get() + 1));
    }
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        note();
        unsafe { System.alloc(layout) }
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        note();
        unsafe { System.alloc_zeroed(layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        note();
        unsafe { System.realloc(ptr, layout, new_size) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// Allocations made by `f` on this thread.
fn count(f: impl FnOnce()) -> usize {
    let before = ALLOCATIONS.with(|a| a.get());
    WATCHING.with(|w| w.set(true));
    f();
    WATCHING.with(|w| w.set(false));
    ALLOCATIONS.with(|a| a.get()) - before
}

#[test]
fn the_counter_sees_allocations() {
    let n = count(|| {
        let v: Vec<u64> = std::hint::black_box(vec![1, 2, 3]);
        drop(v);
    });
    assert_eq!(n, 1);
}

#[test]
fn stepping_does_not_allocate() {
    let (mut cloth, mut settings, mut capsules) = scenes::drape_capsules(24, 10);
    settings.wind.amplitude = 0.3;
    settings.air_damping = 0.02;
    settings.contact.friction = 0.5;
    settings.contact.margin = 0.005;
    for c in &mut capsules {
        c.vel_a = DVec3::new(0.1, 0.05, 0.0);
        c.vel_b = DVec3::new(0.1, -0.05, 0.0);
    }
    cloth.attach(3);
    cloth.set_target(3, cloth.positions()[3], DVec3::new(0.0, 0.2, 0.0));
    for integrator in [Integrator::Euler, Integrator::FbEuler, Integrator::Rk4] {
        let mut c = cloth.clone();
        let mut s = Solver::new(
            SimSettings {
                integrator,
                ..settings
            },
            &c,
        );
        // a few frames first, so the cloth reaches the capsules
        let mut touched = 0.0f64;
        let n = count(|| {
            for _ in 0..40 {
                let r = s.advance(&mut c, &capsules, 1.0 / 60.0);
                touched = touched.max(r.max_penetration_m);
            }
            for _ in 0..10 {
                s.step(&mut c, &capsules);
            }
        });
        assert_eq!(n, 0, "{integrator}: {n} allocations while stepping");
        assert!(
            touched > 0.0,
            "{integrator}: the cloth never touched a capsule"
        );
        assert!(cloth_core::all_finite(&c));
    }
}

#[test]
fn stable_integrators_do_not_allocate_in_a_step() {
    let (mut cloth, mut settings, mut capsules) = scenes::drape_capsules(24, 10);
    settings.wind.amplitude = 0.3;
    settings.air_damping = 0.02;
    settings.contact.friction = 0.5;
    settings.contact.margin = 0.005;
    for c in &mut capsules {
        c.vel_a = DVec3::new(0.1, 0.05, 0.0);
        c.vel_b = DVec3::new(0.1, -0.05, 0.0);
    }
    cloth.attach(3);
    cloth.set_target(3, cloth.positions()[3], DVec3::new(0.0, 0.2, 0.0));
    for (integrator, iterations) in [
        (Integrator::ImplicitEuler, 1),
        (Integrator::Xpbd, 1),
        (Integrator::Xpbd, 3),
    ] {
        let mut s = settings;
        s.integrator = integrator;
        s.dt = 1.0 / 240.0;
        s.xpbd.iterations = iterations;
        let mut c = cloth.clone();
        let mut solver = Solver::new(s, &c);
        // warm up until the cloth lies on the capsules (contacts present)
        for _ in 0..240 {
            solver.step(&mut c, &capsules);
        }
        let touching = c.positions().iter().any(|x| {
            capsules.iter().any(|cap| {
                let mut m = cap.advanced(solver.time());
                m.radius += s.contact.margin + 1e-3;
                m.contact(*x).is_some()
            })
        });
        assert!(
            touching,
            "{integrator}: no point in contact after the warm-up"
        );
        let n = count(|| {
            for _ in 0..20 {
                solver.step(&mut c, &capsules);
            }
            let r = solver.advance(&mut c, &capsules, 1.0 / 60.0);
            std::hint::black_box(r);
        });
        assert_eq!(
            n, 0,
            "{integrator} ({iterations} iterations) allocated {n} times"
        );
    }
}
