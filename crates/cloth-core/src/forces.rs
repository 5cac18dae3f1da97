//! Force evaluation: springs (eq. 1) with dashpots, gravity (eq. 2), air damping (eq. 3) and the
//! paper's wind (eq. 4-5). Contact forces live in [`crate::contact`].
//!
//! Every function here writes into caller-owned buffers (no allocation) and skips a term that is
//! zero instead of adding zeros: no wind loop when the amplitude is 0, no `-ρ v` loop when ρ is 0,
//! and springs with `k = 0` and no dashpot are not in the force loop at all.
//!
//! ## How we read the wind (eq. 4-5)
//! The paper writes `f_wind = α (cos β sin γ + sin β sin γ)` with `β = 100 t / 10`,
//! `γ = 100 t / 15` (t in seconds, angles in radians) "applied along x and along z". We read it as
//! one scalar `w(t) = α (cos β + sin β) sin γ` (N) added to both the x and the z component of the
//! force on every point: `f_wind = w(t) (1, 0, 1)`. It is the same on every point and does not
//! depend on the point's velocity.

use crate::cloth::{Cloth, Spring};
use crate::settings::SimSettings;
use crate::spring_runs::{self, SpringRuns};
use glam::DVec3;

/// The active springs of a cloth, laid out for the force loop: springs with neither stiffness
/// nor dashpot are dropped, and the undamped ones come first, so that the loop over them reads
/// no velocities. Each class is sorted by `(b - a, a)` (ends swapped
/// so that `a < b`) and gathered into runs of consecutive index pairs ([`crate::spring_runs`]).
#[derive(Clone, Debug, Default)]
pub(crate) struct SpringSet {
    /// Active springs: first those with `damping == 0`, then those with a dashpot.
    pub(crate) springs: Vec<Spring>,
    /// The undamped springs laid out for the force loop.
    pub(crate) undamped_runs: SpringRuns,
    /// The springs with a dashpot laid out for the force loop.
    pub(crate) damped_runs: SpringRuns,
}

impl SpringSet {
    /// The active springs of `cloth`, sorted for the force loop (the order depends only on the
    /// cloth, so results are deterministic).
    pub(crate) fn new(cloth: &Cloth) -> Self {
        let mut springs = spring_runs::sorted(
            cloth
                .springs
                .iter()
                .copied()
                .filter(|s| s.damping == 0.0 && s.stiffness != 0.0),
        );
        let undamped = springs.len();
        springs.extend(spring_runs::sorted(
            cloth.springs.iter().copied().filter(|s| s.damping != 0.0),
        ));
        let undamped_runs = SpringRuns::new(&springs[..undamped], false);
        let damped_runs = SpringRuns::new(&springs[undamped..], true);
        Self {
            springs,
            undamped_runs,
            damped_runs,
        }
    }

    /// Number of undamped springs (at the front of `springs`).
    pub(crate) fn undamped_len(&self) -> usize {
        self.undamped_runs.in_runs() + self.undamped_runs.loose()
    }

    /// The two classes of `springs`, each sorted for runs: the undamped ones (no velocity
    /// needed), then those with a dashpot.
    pub(crate) fn classes(&self) -> [&[Spring]; 2] {
        let (undamped, damped) = self.springs.split_at(self.undamped_len());
        [undamped, damped]
    }
}

/// Adds the spring forces (eq. 1, plus the dashpot along each spring) into `out` (N).
///
/// For a spring from `a` to `b` with `P = x_b - x_a`, `u = P / |P|`, the force on `a` is
/// `k (|P| - L) u + c ((v_b - v_a)·u) u`, and its opposite acts on `b`. A spring of zero length
/// has no direction and exerts no force.
///
/// The springs go through the run layout of [`crate::spring_runs`]: four at a time with
/// contiguous loads and stores where the mesh is regular, one at a time elsewhere.
pub(crate) fn add_spring_forces(set: &SpringSet, pos: &[DVec3], vel: &[DVec3], out: &mut [DVec3]) {
    set.undamped_runs.add_undamped(pos, out);
    set.damped_runs.add_damped(pos, vel, out);
}

/// [`add_spring_forces`] for the points `lo..lo + out.len()` alone (`out[k]` is point
/// `lo + k`): bit for bit the forces it adds to them, in its order, reading `pos` and `vel` of
/// any point; so chunks of points can be summed on different threads.
pub(crate) fn add_spring_forces_in(
    set: &SpringSet,
    pos: &[DVec3],
    vel: &[DVec3],
    lo: usize,
    out: &mut [DVec3],
) {
    set.undamped_runs.add_in::<false>(pos, &[], lo, out);
    set.damped_runs.add_in::<true>(pos, vel, lo, out);
}

/// [`add_spring_forces`] for the points `lo..hi`, into `out` as long as the cloth (a buffer of
/// the caller's own): bit for bit the forces it adds to those points, in its order, through the
/// whole loop's blocks of the springs that may reach them; `out`'s other entries get partial
/// sums, not to be read. The one-thread loop's cost per spring, unlike
/// [`add_spring_forces_in`]'s test of every end.
pub(crate) fn add_spring_forces_around(
    set: &SpringSet,
    pos: &[DVec3],
    vel: &[DVec3],
    lo: usize,
    hi: usize,
    out: &mut [DVec3],
) {
    set.undamped_runs.add_around::<false>(pos, &[], lo, hi, out);
    set.damped_runs.add_around::<true>(pos, vel, lo, hi, out);
}

/// The paper's wind scalar `w(t) = α (cos β + sin β) sin γ`, N, with `β = 10 t`, `γ = 100 t / 15`.
pub fn wind_scalar(amplitude: f64, t: f64) -> f64 {
    let beta = 100.0 * t / 10.0;
    let gamma = 100.0 * t / 15.0;
    amplitude * (beta.cos() * gamma.sin() + beta.sin() * gamma.sin())
}

/// The wind force on every point at time `t` (s): `w(t) (1, 0, 1)`, N.
pub fn wind_force(amplitude: f64, t: f64) -> DVec3 {
    let w = wind_scalar(amplitude, t);
    DVec3::new(w, 0.0, w)
}

/// Sets `out[i]` to the external force on point `i` at time `t` (s): gravity `m g`, air damping
/// `-ρ v` and wind, N. Overwrites `out` (it is the first term of a force evaluation).
pub(crate) fn set_external_forces(
    settings: &SimSettings,
    mass: &[f64],
    vel: &[DVec3],
    t: f64,
    out: &mut [DVec3],
) {
    let g = settings.gravity;
    let rho = settings.air_damping;
    let wind = settings.wind.amplitude;
    // one pass for the terms present, each point's in the same order as three passes (those
    // were 60.8 M instructions in 128 steps of the 16k bench tube, 15 % of its step)
    match (rho != 0.0, wind != 0.0) {
        (false, false) => {
            for (o, &m) in out.iter_mut().zip(mass) {
                *o = g * m;
            }
        }
        (true, false) => {
            for ((o, &m), v) in out.iter_mut().zip(mass).zip(vel) {
                *o = g * m - *v * rho;
            }
        }
        (false, true) => {
            let w = wind_force(wind, t);
            for (o, &m) in out.iter_mut().zip(mass) {
                *o = g * m + w;
            }
        }
        (true, true) => {
            let w = wind_force(wind, t);
            for ((o, &m), v) in out.iter_mut().zip(mass).zip(vel) {
                *o = g * m - *v * rho + w;
            }
        }
    }
}

/// The total force on every point of `cloth` (N) at time `t` (s) and its current state, with
/// `capsules` where they are: everything [`crate::Solver`] integrates (external, springs,
/// contact). Allocates its result; for diagnostics and tests, not for the stepping loop.
/// Entries of pinned and attached points hold the force the model would apply to them.
pub fn total_forces(
    cloth: &Cloth,
    settings: &SimSettings,
    capsules: &[crate::capsule::Capsule],
    t: f64,
) -> Vec<DVec3> {
    let mut out = vec![DVec3::ZERO; cloth.len()];
    let springs = SpringSet::new(cloth);
    set_external_forces(settings, &cloth.mass, &cloth.vel, t, &mut out);
    add_spring_forces(&springs, &cloth.pos, &cloth.vel, &mut out);
    // Contact on every point regardless of state: pretend all are free for the report.
    let free = vec![crate::cloth::PointState::Free; cloth.len()];
    let ctx = crate::step::StepContext::new(settings, &springs, capsules, t, 0.0);
    let inputs = ctx.contact_inputs(&cloth.pos, &cloth.vel, &cloth.mass, &free);
    crate::contact::add_contact_forces(&inputs, &mut out);
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cloth::{SpringKind, SpringParams};

    #[test]
    fn spring_pulls_stretched_ends_together_and_dashpot_resists_separation() {
        let mut c = Cloth::new();
        c.add_point(DVec3::ZERO, 1.0);
        c.add_point(DVec3::X, 1.0);
        c.add_spring_with_rest(0, 1, SpringKind::Structural, SpringParams::new(10.0), 0.5);
        let set = SpringSet::new(&c);
        let mut out = vec![DVec3::ZERO; 2];
        add_spring_forces(&set, &c.pos, &c.vel, &mut out);
        assert_eq!(out[0], DVec3::new(5.0, 0.0, 0.0));
        assert_eq!(out[1], DVec3::new(-5.0, 0.0, 0.0));

        c.springs[0].stiffness = 0.0;
        c.springs[0].damping = 2.0;
        c.vel[1] = DVec3::new(3.0, 7.0, 0.0); // only the along-spring part (3) counts
        let set = SpringSet::new(&c);
        assert_eq!(set.undamped_len(), 0);
        let mut out = vec![DVec3::ZERO; 2];
        add_spring_forces(&set, &c.pos, &c.vel, &mut out);
        assert_eq!(out[0], DVec3::new(6.0, 0.0, 0.0));
        assert_eq!(out[1], DVec3::new(-6.0, 0.0, 0.0));
    }

    #[test]
    fn inactive_springs_are_dropped() {
        let mut c = Cloth::new();
        c.add_point(DVec3::ZERO, 1.0);
        c.add_point(DVec3::X, 1.0);
        c.add_point(DVec3::Y, 1.0);
        c.add_spring(0, 1, SpringKind::Structural, SpringParams::new(0.0));
        c.add_spring(
            1,
            2,
            SpringKind::Shear,
            SpringParams {
                stiffness: 1.0,
                damping: 0.5,
            },
        );
        c.add_spring(0, 2, SpringKind::Bending, SpringParams::new(3.0));
        let set = SpringSet::new(&c);
        assert_eq!(set.springs.len(), 2);
        assert_eq!(set.undamped_len(), 1);
        assert_eq!(set.classes()[0][0].stiffness, 3.0);
        assert_eq!(set.classes()[1][0].damping, 0.5);
    }

    #[test]
    fn wind_follows_the_formula_on_x_and_z() {
        let t = 0.37;
        let (b, g) = (10.0 * t, 100.0 * t / 15.0);
        let expect = 0.002 * (f64::cos(b) * f64::sin(g) + f64::sin(b) * f64::sin(g));
        let f = wind_force(0.002, t);
        assert!((f.x - expect).abs() < 1e-18 && (f.z - expect).abs() < 1e-18 && f.y == 0.0);
        assert_eq!(wind_force(0.002, 0.0), DVec3::ZERO);
    }

    #[test]
    fn external_forces_add_gravity_damping_and_wind() {
        let mut s = SimSettings {
            air_damping: 0.5,
            ..SimSettings::default()
        };
        s.wind.amplitude = 1.0;
        let mass = [2.0];
        let vel = [DVec3::new(1.0, 0.0, 0.0)];
        let mut out = [DVec3::splat(99.0)];
        set_external_forces(&s, &mass, &vel, 0.2, &mut out);
        let w = wind_force(1.0, 0.2);
        let expect = s.gravity * 2.0 - vel[0] * 0.5 + w;
        assert!((out[0] - expect).length() < 1e-15);
    }
}
