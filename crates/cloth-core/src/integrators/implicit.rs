//! Backward Euler linearised once per substep (Baraff & Witkin 1998), solved matrix-free by
//! preconditioned conjugate gradient.
//!
//! ## The step
//! With `h = Δt`, `f0 = f(x0, v0, t)`, `K = ∂f/∂x` and `D = ∂f/∂v` at the start of the step,
//! one Newton step of backward Euler is the linear system
//!
//! `(M − h D − h² K) Δv = h (f0 + h K v0)`,  then `v1 = v0 + Δv`, `x1 = x0 + h v1`.
//!
//! `A = M − h D − h² K` is symmetric positive definite with the terms below, so conjugate
//! gradient applies. It is never assembled: a product `A y` is one pass over the points (mass,
//! `-ρ v`, contact blocks) and one pass over the springs.
//!
//! - **Springs.** For a spring from `a` to `b`, `u = (x_b − x_a)/l`, the stiffness block is
//!   `K_s = k [u uᵀ + max(0, 1 − L/l) (I − u uᵀ)]` (`∂f_a/∂x_a = −K_s`, `∂f_a/∂x_b = K_s`). The
//!   exact transverse term `(1 − L/l)` is negative for a compressed spring, which makes `A`
//!   indefinite and CG break down; clamping it at 0 (Choi & Ko 2002) is the standard
//!   positive-definite fix. It only drops a destabilising part of the Jacobian: the force itself
//!   stays exact. The dashpot `c ((v_b − v_a)·u) u` adds `c u uᵀ` to `−D` (its small `∂/∂x` part
//!   is dropped, as usual). Each spring stores `u` and two scalars, so `J_s y = p y + q u (u·y)`
//!   costs ~15 flops.
//! - **Air damping** `−ρ v` adds `ρ I` to `−D`.
//! - **Contact** (penalty `k_c d + b_c max(−v_n, 0)` along the normal `n`, see [`crate::contact`]):
//!   for a point in contact, `−K ≈ k_c n nᵀ` (the depth grows as the point moves against `n`; the
//!   turning of `n` is dropped) and `−D = b_c n nᵀ` while it moves inward. The moving capsule
//!   enters the right side through `h² K (v0 − v_surface)`. Friction stays explicit (in `f0`).
//! - **Wind** is explicit (in `f0`, at time `t`): it does not depend on the state.
//!
//! ## Pinned and attached points: filtering
//! No stiff fake springs: pinned and attached points are constrained in all three directions
//! (the `S` projection of Baraff & Witkin with `S = 0`). They are first put on their kinematic
//! state at the step start (pinned at rest, attached on their target with the target's
//! velocity), so their prescribed `Δv` is 0 (an attached target moves linearly within a frame).
//! CG then runs on the filtered system: residual, preconditioned residual and search direction
//! are zeroed on constrained points. Their motion still drives their free neighbours through the
//! `h² K v0` term, and they end the step on their target.
//!
//! ## Solver
//! CG with a block-Jacobi preconditioner (the inverse 3x3 diagonal block of each free point,
//! springs and contact included), warm-started from the previous substep's `Δv` (kept only when
//! its residual beats the cold start `Δv = 0`), stopped when
//! `rᵀ P⁻¹ r ≤ tol² · bᵀ P⁻¹ b` ([`crate::ImplicitSettings::cg_tolerance`]) or after
//! [`crate::ImplicitSettings::cg_max_iterations`].
//!
//! ## Cost, stability, damping
//! Per substep: one force-and-Jacobian pass over the springs (like one explicit force
//! evaluation plus storing `u` and two scalars per spring), the contact pass, then per CG
//! iteration one matrix-free product (a spring pass reading `u`, `p`, `q`) and a few point-wise
//! vector operations. The iteration count grows with `h² k / m` (roughly its square root times
//! the grid size); the block-Jacobi preconditioner removes the contact stiffness from it.
//!
//! Backward Euler is A-stable: for linear springs it is stable at any Δt (unconditionally), for
//! any stiffness. Its price is numerical damping: a mode of frequency ω loses amplitude by the
//! factor `1/√(1 + (ωh)²)` per step, so large steps make a skirt swing less. The physical
//! damping (`−ρ v`, dashpots, contact damping) enters implicitly through `D` above.
//!
//! No allocation in a step: every buffer is in [`ImplicitState`], sized when the solver is built.

use crate::cloth::{Cloth, PointState};
use crate::cloth_contact::RepulsionBlocks;
use crate::contact::{add_contact_forces, points_aabb};
use crate::forces::{SpringSet, set_external_forces};
use crate::settings::SimSettings;
use crate::step::{StepContext, drive_kinematic};
use glam::{DMat3, DVec3};

/// Scratch of the backward-Euler solver, sized for one cloth.
#[derive(Clone, Debug, Default)]
pub(crate) struct ImplicitState {
    /// `f0`, the force per point at the step start, N.
    force: Vec<DVec3>,
    /// Right-hand side `h (f0 + h K v0)`, N s.
    rhs: Vec<DVec3>,
    /// Unknown velocity change, m/s.
    dv: Vec<DVec3>,
    /// CG residual.
    r: Vec<DVec3>,
    /// Preconditioned residual.
    z: Vec<DVec3>,
    /// CG search direction.
    d: Vec<DVec3>,
    /// `A d`.
    q: Vec<DVec3>,
    /// Point diagonal of `A` without the springs: `m + h ρ`, kg.
    mdiag: Vec<f64>,
    /// Inverse block-Jacobi preconditioner per point (zero for constrained points).
    precond: Vec<DMat3>,
    /// Spring unit directions `u` (zero for a spring of zero length).
    sp_u: Vec<DVec3>,
    /// Spring block transverse coefficient `p` (`J_s = p I + q u uᵀ`), kg.
    sp_p: Vec<f64>,
    /// Spring block along-spring extra coefficient `q`, kg.
    sp_q: Vec<f64>,
    /// Contact blocks: (point, normal, coefficient `h² k_c + h b_c`), kg.
    contacts: Vec<(u32, DVec3, f64)>,
    /// The cloth-cloth repulsion's blocks (empty with the contact off).
    repulsion: RepulsionBlocks,
}

impl ImplicitState {
    /// Scratch for a cloth of `points` points and `springs` active springs.
    pub(crate) fn new(points: usize, springs: usize) -> Self {
        Self {
            force: vec![DVec3::ZERO; points],
            rhs: vec![DVec3::ZERO; points],
            dv: vec![DVec3::ZERO; points],
            r: vec![DVec3::ZERO; points],
            z: vec![DVec3::ZERO; points],
            d: vec![DVec3::ZERO; points],
            q: vec![DVec3::ZERO; points],
            mdiag: vec![0.0; points],
            precond: vec![DMat3::ZERO; points],
            sp_u: vec![DVec3::ZERO; springs],
            sp_p: vec![0.0; springs],
            sp_q: vec![0.0; springs],
            contacts: Vec::with_capacity(2 * points),
            repulsion: RepulsionBlocks::default(),
        }
    }

    /// New spring constants on the same points: the spring blocks are resized for `springs`
    /// and the warm start is dropped (it solved the old system), as in a fresh state.
    pub(crate) fn respring(&mut self, springs: &SpringSet) {
        let m = springs.springs.len();
        self.sp_u.resize(m, DVec3::ZERO);
        self.sp_p.resize(m, 0.0);
        self.sp_q.resize(m, 0.0);
        self.dv.fill(DVec3::ZERO);
    }

    /// The velocity change of the last step, m/s: the warm start of the next solve.
    pub(crate) fn warm_start(&self) -> &[DVec3] {
        &self.dv
    }

    /// Sets the warm start (`None`: zero, as in a fresh state); one of another length is
    /// taken as none.
    pub(crate) fn set_warm_start(&mut self, dv: Option<&[DVec3]>) {
        match dv {
            Some(dv) if dv.len() == self.dv.len() => self.dv.copy_from_slice(dv),
            _ => self.dv.fill(DVec3::ZERO),
        }
    }

    /// One backward-Euler step of `ctx.settings.dt`.
    pub(crate) fn step(&mut self, ctx: &StepContext, cloth: &mut Cloth) {
        let tau = ctx.tau;
        drive_kinematic(cloth, tau);
        assemble(self, ctx, cloth);
        solve(self, ctx.settings, ctx.springs, &cloth.state);
        let h = ctx.settings.dt;
        let Cloth {
            pos, vel, state, ..
        } = cloth;
        for i in 0..pos.len() {
            if state[i] == PointState::Free {
                vel[i] += self.dv[i];
                pos[i] += vel[i] * h;
            }
        }
        drive_kinematic(cloth, tau + h);
    }
}

/// Evaluates `f0` into `st.force`, the right-hand side, the spring and contact blocks and the
/// preconditioner.
fn assemble(st: &mut ImplicitState, ctx: &StepContext, cloth: &Cloth) {
    let (settings, springs, capsules) = (ctx.settings, ctx.springs, ctx.capsules);
    let (t, tau) = (ctx.time, ctx.tau);
    let h = settings.dt;
    let h2 = h * h;
    let (pos, vel) = (&cloth.pos, &cloth.vel);
    let n = pos.len();

    set_external_forces(settings, &cloth.mass, vel, t, &mut st.force);
    for i in 0..n {
        st.mdiag[i] = cloth.mass[i] + h * settings.air_damping;
        st.precond[i] = DMat3::from_diagonal(DVec3::splat(st.mdiag[i]));
        st.rhs[i] = DVec3::ZERO; // the h² K v0 part, accumulated below
    }

    // Springs: force, stiffness block, h² K v0, preconditioner blocks, in one pass.
    for (k, s) in springs.springs.iter().enumerate() {
        let (a, b) = (s.a as usize, s.b as usize);
        let d = pos[b] - pos[a];
        let len2 = d.length_squared();
        if len2 == 0.0 {
            st.sp_u[k] = DVec3::ZERO;
            st.sp_p[k] = 0.0;
            st.sp_q[k] = 0.0;
            continue;
        }
        let len = len2.sqrt();
        let u = d / len;
        let dvel = vel[b] - vel[a];
        let fs = s.stiffness * (len - s.rest_length) + s.damping * dvel.dot(u);
        st.force[a] += u * fs;
        st.force[b] -= u * fs;
        // K_s = k_perp I + (k - k_perp) u uᵀ with the compressed-spring clamp.
        let k_perp = s.stiffness * (1.0 - s.rest_length / len).max(0.0);
        let kp = h2 * k_perp;
        let kq = h2 * (s.stiffness - k_perp);
        // h² K v0: f_a gains h² K_s (v_b − v_a).
        let kv = dvel * kp + u * (kq * u.dot(dvel));
        st.rhs[a] += kv;
        st.rhs[b] -= kv;
        // A block: h² K_s + h c u uᵀ.
        let p = kp;
        let q = kq + h * s.damping;
        st.sp_u[k] = u;
        st.sp_p[k] = p;
        st.sp_q[k] = q;
        let block = DMat3::from_diagonal(DVec3::splat(p)) + outer(u, u * q);
        st.precond[a] += block;
        st.precond[b] += block;
    }

    // Contact: forces (the shared penalty model) and normal blocks for the points in contact.
    let inputs = ctx.contact_inputs(pos, vel, &cloth.mass, &cloth.state);
    add_contact_forces(&inputs, &mut st.force);
    st.contacts.clear();
    if !capsules.is_empty() && n > 0 {
        let cloth_box = points_aabb(pos);
        let kc = settings.contact.stiffness;
        let bc = settings.contact.damping;
        for cap in capsules {
            let mut c = if tau != 0.0 { cap.advanced(tau) } else { *cap };
            c.radius += settings.contact.margin;
            let (lo, hi) = c.aabb(0.0);
            if !(cloth_box.0.cmple(hi).all() && lo.cmple(cloth_box.1).all()) {
                continue;
            }
            for i in 0..n {
                let x = pos[i];
                if cloth.state[i] != PointState::Free || !(x.cmpge(lo).all() && x.cmple(hi).all()) {
                    continue;
                }
                let Some(hit) = c.contact(x) else { continue };
                let nrm = hit.normal;
                let v_rel = vel[i] - hit.surface_velocity;
                let vn = v_rel.dot(nrm);
                let coef = h2 * kc + if vn < 0.0 { h * bc } else { 0.0 };
                // h² K (v0 − v_surface) with K = −k_c n nᵀ
                st.rhs[i] -= nrm * (h2 * kc * vn);
                st.precond[i] += outer(nrm, nrm * coef);
                st.contacts.push((i as u32, nrm, coef));
            }
        }
    }

    match ctx.cloth_contact {
        Some(contact) => {
            let (force, rhs, precond) = (&mut st.force, &mut st.rhs, &mut st.precond);
            st.repulsion
                .assemble(contact, settings, (pos, vel), force, rhs, precond);
        }
        None => st.repulsion.clear(),
    }

    // b = h f0 + h² K v0; constrained points are filtered out.
    for i in 0..n {
        if cloth.state[i] == PointState::Free {
            st.rhs[i] += st.force[i] * h;
            st.precond[i] = st.precond[i].inverse();
        } else {
            st.rhs[i] = DVec3::ZERO;
            st.precond[i] = DMat3::ZERO;
        }
    }
}

/// `a bᵀ`.
#[inline]
fn outer(a: DVec3, b: DVec3) -> DMat3 {
    DMat3::from_cols(a * b.x, a * b.y, a * b.z)
}

/// `out = A y` (filtered: zero on constrained points).
fn apply(
    st: &ImplicitState,
    springs: &SpringSet,
    state: &[PointState],
    y: &[DVec3],
    out: &mut [DVec3],
) {
    for i in 0..y.len() {
        out[i] = y[i] * st.mdiag[i];
    }
    for (k, s) in springs.springs.iter().enumerate() {
        let (a, b) = (s.a as usize, s.b as usize);
        let w = y[a] - y[b];
        let u = st.sp_u[k];
        let jw = w * st.sp_p[k] + u * (st.sp_q[k] * u.dot(w));
        out[a] += jw;
        out[b] -= jw;
    }
    for &(i, nrm, coef) in &st.contacts {
        let i = i as usize;
        out[i] += nrm * (coef * nrm.dot(y[i]));
    }
    st.repulsion.apply(y, out);
    for i in 0..y.len() {
        if state[i] != PointState::Free {
            out[i] = DVec3::ZERO;
        }
    }
}

/// Preconditioned CG on the filtered system; returns the iterations taken.
fn solve(
    st: &mut ImplicitState,
    settings: &SimSettings,
    springs: &SpringSet,
    state: &[PointState],
) -> u32 {
    let n = st.rhs.len();
    let tol = settings.implicit.cg_tolerance;
    let max_it = settings.implicit.cg_max_iterations;
    // Warm start from the last step's Δv (the accelerations change little from one substep
    // to the next): r = b − A Δv_prev, kept only when it beats the cold start r = b.
    let mut delta0 = 0.0;
    for (i, point) in state.iter().enumerate() {
        delta0 += st.rhs[i].dot(st.precond[i] * st.rhs[i]);
        if *point != PointState::Free {
            st.dv[i] = DVec3::ZERO;
        }
    }
    if delta0 == 0.0 || !delta0.is_finite() {
        st.dv.fill(DVec3::ZERO);
        return 0;
    }
    let mut q = std::mem::take(&mut st.q);
    apply(st, springs, state, &st.dv, &mut q);
    st.q = q;
    let mut delta = 0.0;
    for i in 0..n {
        st.r[i] = st.rhs[i] - st.q[i];
        st.z[i] = st.precond[i] * st.r[i];
        delta += st.r[i].dot(st.z[i]);
    }
    // (a NaN residual is no improvement either)
    if delta.partial_cmp(&delta0) != Some(std::cmp::Ordering::Less) {
        delta = 0.0;
        for i in 0..n {
            st.dv[i] = DVec3::ZERO;
            st.r[i] = st.rhs[i];
            st.z[i] = st.precond[i] * st.r[i];
            delta += st.r[i].dot(st.z[i]);
        }
    }
    st.d.copy_from_slice(&st.z);
    let stop = tol * tol * delta0;
    let mut it = 0;
    while it < max_it && delta > stop {
        let mut q = std::mem::take(&mut st.q);
        apply(st, springs, state, &st.d, &mut q);
        st.q = q;
        let mut dq = 0.0;
        for i in 0..n {
            dq += st.d[i].dot(st.q[i]);
        }
        if dq <= 0.0 || !dq.is_finite() {
            break;
        }
        let alpha = delta / dq;
        let mut new_delta = 0.0;
        for i in 0..n {
            st.dv[i] += st.d[i] * alpha;
            st.r[i] -= st.q[i] * alpha;
            st.z[i] = st.precond[i] * st.r[i];
            new_delta += st.r[i].dot(st.z[i]);
        }
        let beta = new_delta / delta;
        delta = new_delta;
        for i in 0..n {
            st.d[i] = st.z[i] + st.d[i] * beta;
        }
        it += 1;
    }
    it
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cloth::{SpringKind, SpringParams};
    use crate::settings::Integrator;

    /// A·y computed matrix-free equals the dense assembly of the same blocks.
    #[test]
    fn matrix_free_product_is_symmetric_positive() {
        let mut c = Cloth::new();
        c.add_point(DVec3::ZERO, 0.1);
        c.add_point(DVec3::new(0.12, 0.01, 0.0), 0.2);
        c.add_point(DVec3::new(0.0, 0.07, 0.03), 0.3);
        c.add_spring_with_rest(
            0,
            1,
            SpringKind::Structural,
            SpringParams {
                stiffness: 100.0,
                damping: 0.5,
            },
            0.1,
        );
        c.add_spring_with_rest(1, 2, SpringKind::Shear, SpringParams::new(30.0), 0.2); // compressed
        c.add_spring_with_rest(0, 2, SpringKind::Bending, SpringParams::new(5.0), 0.05);
        let settings = SimSettings {
            integrator: Integrator::ImplicitEuler,
            dt: 0.01,
            air_damping: 0.01,
            ..SimSettings::default()
        };
        let set = SpringSet::new(&c);
        let mut st = ImplicitState::new(3, set.springs.len());
        let ctx = StepContext::new(&settings, &set, &[], 0.0, 0.0);
        assemble(&mut st, &ctx, &c);
        let basis = |k: usize| {
            let mut y = vec![DVec3::ZERO; 3];
            y[k / 3][k % 3] = 1.0;
            y
        };
        let mut a = [[0.0; 9]; 9];
        let mut out = vec![DVec3::ZERO; 3];
        for col in 0..9 {
            apply(&st, &set, &c.state, &basis(col), &mut out);
            for (row, a_row) in a.iter_mut().enumerate() {
                a_row[col] = out[row / 3][row % 3];
            }
        }
        for (r, a_row) in a.iter().enumerate() {
            for (col, x) in a_row.iter().enumerate() {
                assert!((x - a[col][r]).abs() < 1e-12, "not symmetric at {r},{col}");
            }
        }
        // positive definite: yᵀ A y > 0 for a few vectors
        for seed in 1..20u64 {
            let y: Vec<DVec3> = (0..3)
                .map(|i| {
                    let s = (seed * 31 + i as u64 * 7) as f64;
                    DVec3::new(s.sin(), (1.3 * s).cos(), (0.7 * s).sin())
                })
                .collect();
            apply(&st, &set, &c.state, &y, &mut out);
            let yay: f64 = y.iter().zip(&out).map(|(a, b)| a.dot(*b)).sum();
            assert!(yay > 0.0);
        }
    }
}
