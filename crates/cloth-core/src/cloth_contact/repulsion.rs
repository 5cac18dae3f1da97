//! The repulsion force of cloth-cloth contact for the force-based integrators (`euler`,
//! `fb-euler`, `rk4`, `implicit-euler`), after Bridson, Fedkiw & Anderson 2002 (§7.2): a
//! spring on each candidate pair (point-triangle, edge-edge) closer than [`RANGE`]
//! thicknesses on its side, pushing the pair apart along its normal, weighted by the
//! barycentric weights of the projection, with a damper while the pair approaches. It acts
//! inside every force evaluation, so that a pair is slowed down before it is within the
//! thickness; the projection and the velocity filter after the step stay as the fail-safe.
//!
//! **Stiffness limited by the step.** For a pair with effective inverse mass
//! `W = Σ wₖ gₖ²` (its constraint's `∇C M⁻¹ ∇Cᵀ`) the spring is `k = α / (W Δt²)` with
//! `α =` [`STEP_FRACTION`]: from rest one step takes the pair a fraction `α` of its overlap
//! apart, whatever the masses and Δt, and `ω Δt = √α` keeps FB Euler and RK4 stable for a
//! point in many pairs at once (explicit Euler gains `α / 2` of energy a step in contact). The damper is critical for that spring (`c = 2 √(k / W)`).
//!
//! **Jacobian** (for backward Euler): with the normal and the weights held (the Gauss-Newton
//! part, symmetric and negative semi-definite), `∂fᵢ/∂xⱼ = −k gᵢ gⱼ n nᵀ` and, while the pair
//! approaches, `∂fᵢ/∂vⱼ = −c gᵢ gⱼ n nᵀ`; [`RepulsionBlocks`] keeps them for the matrix-free
//! product of `integrators/implicit.rs`. The turning of the normal is dropped, as it is for the
//! capsule contact.

use super::{ClothContact, Pair};
use crate::settings::SimSettings;
use glam::{DMat3, DVec3};

/// How far the repulsion reaches, in contact thicknesses: from twice the thickness down, so
/// that an approaching pair is stopped before the projection at one thickness is needed.
pub(crate) const RANGE: f64 = 2.0;

/// The fraction of its overlap one step takes a pair from rest (`α`, see the module doc). At
/// 0.1 the wrung `twist-tube` crossed itself under FB Euler (21 pairs at worst, in 34 of 150
/// frames: the many pairs of a point together too stiff for the step); at 0.02 it stays
/// free of crossings, and a point falling at 0.5 m/s still stops 4 mm above a sheet.
const STEP_FRACTION: f64 = 0.02;

/// A pair's repulsion at positions and velocities: the pair, the force's magnitude along its
/// normal (N per unit weight), the spring `k` (N/m) and the damper `c` (N s/m, 0 when the
/// pair separates).
struct Push {
    pair: Pair,
    force: f64,
    k: f64,
    c: f64,
}

impl ClothContact {
    /// The repulsion of candidate `k` at positions `pos` (m) and velocities `vel` (m/s) for
    /// thickness `h` (m) and step `dt` (s), when it is within [`RANGE`] `h` on its side.
    fn push_of(&self, k: usize, pos: &[DVec3], vel: &[DVec3], h: f64, dt: f64) -> Option<Push> {
        let range = RANGE * h;
        let (pair, depth) = self.active(k, pos, range)?;
        let w = &self.inv_mass;
        let denom: f64 = (0..4).map(|j| w[pair.ids[j]] * pair.g[j] * pair.g[j]).sum();
        if denom <= 0.0 {
            return None;
        }
        let k = STEP_FRACTION / (denom * dt * dt);
        let vn = (0..4)
            .map(|j| vel[pair.ids[j]] * pair.g[j])
            .sum::<DVec3>()
            .dot(pair.n);
        let c = if vn < 0.0 {
            2.0 * (k / denom).sqrt()
        } else {
            0.0
        };
        // a pair through the other is pushed back as hard as one at zero distance
        let force = k * depth.min(range) - c * vn;
        Some(Push { pair, force, k, c })
    }

    /// Adds the repulsion forces (N) of every candidate at positions `pos` (m) and velocities
    /// `vel` (m/s) into `out`: the force evaluation's part of the cloth-cloth contact.
    pub(crate) fn add_repulsion_forces(
        &self,
        settings: &SimSettings,
        pos: &[DVec3],
        vel: &[DVec3],
        out: &mut [DVec3],
    ) {
        let (h, dt) = (settings.self_contact.thickness, settings.dt);
        self.each_may_act(pos, RANGE * h, |k| {
            if let Some(p) = self.push_of(k, pos, vel, h, dt) {
                for j in 0..4 {
                    out[p.pair.ids[j]] += p.pair.n * (p.force * p.pair.g[j]);
                }
            }
        });
    }
}

/// One pair's block of the backward-Euler matrix `h² K + h D` (negated): points `ids`,
/// weights `g`, normal `n`, coefficient `h² k + h c` (kg).
#[derive(Clone, Copy, Debug)]
struct Block {
    ids: [u32; 4],
    g: [f64; 4],
    n: DVec3,
    coef: f64,
}

/// The repulsion's part of backward Euler's system, kept from the assembly for the
/// conjugate-gradient products (grown to the candidates, then reused).
#[derive(Clone, Debug, Default)]
pub(crate) struct RepulsionBlocks {
    blocks: Vec<Block>,
}

impl RepulsionBlocks {
    /// The repulsion at the step's start (`(pos, vel)`: positions, m, velocities, m/s): its
    /// forces into `force` (N), `h² K v0` into `rhs` (N s), its diagonal blocks into `precond`
    /// (kg) and its blocks kept for [`RepulsionBlocks::apply`], with `h` = Δt.
    pub(crate) fn assemble(
        &mut self,
        contact: &ClothContact,
        settings: &SimSettings,
        (pos, vel): (&[DVec3], &[DVec3]),
        force: &mut [DVec3],
        rhs: &mut [DVec3],
        precond: &mut [DMat3],
    ) {
        self.blocks.clear();
        let (thickness, h) = (settings.self_contact.thickness, settings.dt);
        let blocks = &mut self.blocks;
        contact.each_may_act(pos, RANGE * thickness, |k| {
            let Some(p) = contact.push_of(k, pos, vel, thickness, h) else {
                return;
            };
            let (ids, g, n) = (p.pair.ids, p.pair.g, p.pair.n);
            let vn: f64 = (0..4).map(|j| vel[ids[j]].dot(n) * g[j]).sum();
            let coef = h * h * p.k + h * p.c;
            for j in 0..4 {
                force[ids[j]] += n * (p.force * g[j]);
                // h² K v0, K = −k g gᵀ ⊗ n nᵀ
                rhs[ids[j]] -= n * (h * h * p.k * g[j] * vn);
                precond[ids[j]] +=
                    DMat3::from_cols(n * n.x, n * n.y, n * n.z) * (coef * g[j] * g[j]);
            }
            blocks.push(Block {
                ids: ids.map(|i| i as u32),
                g,
                n,
                coef,
            });
        });
    }

    /// No blocks (the contact off).
    pub(crate) fn clear(&mut self) {
        self.blocks.clear();
    }

    /// Adds the blocks' product with `y` into `out`: `(h² K + h D) y` negated, the repulsion's
    /// part of `A y`.
    pub(crate) fn apply(&self, y: &[DVec3], out: &mut [DVec3]) {
        for b in &self.blocks {
            let s: f64 = (0..4).map(|j| b.g[j] * b.n.dot(y[b.ids[j] as usize])).sum();
            for j in 0..4 {
                out[b.ids[j] as usize] += b.n * (b.coef * b.g[j] * s);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A point `height` (m) over the middle of a triangle of 2.5 cm sides tilted a little, all
    /// four free (0.1 g each), with its candidates collected; settings with contact on.
    fn point_over_triangle(height: f64) -> (ClothContact, SimSettings, Vec<DVec3>) {
        let mut settings = SimSettings::default();
        settings.self_contact.enabled = true;
        let tri = [
            DVec3::new(0.0, 0.0, 0.0),
            DVec3::new(0.025, 0.002, 0.0),
            DVec3::new(0.0, -0.001, 0.025),
        ];
        let n = (tri[1] - tri[0]).cross(tri[2] - tri[0]).normalize();
        let centre = (tri[0] + tri[1] + tri[2]) / 3.0;
        let pos = vec![centre + n * height, tri[0], tri[1], tri[2]];
        let mut contact = ClothContact::new(4, &[[1, 2, 3]]).unwrap();
        contact.inv_mass = vec![1e4; 4];
        let w = contact.inv_mass.clone();
        contact.refresh(&pos, &pos, &w, &settings.self_contact);
        assert_eq!(
            contact.vf.len(),
            1,
            "the point and the triangle are a candidate"
        );
        (contact, settings, pos)
    }

    fn forces(contact: &ClothContact, settings: &SimSettings, pos: &[DVec3]) -> Vec<DVec3> {
        let mut out = vec![DVec3::ZERO; pos.len()];
        contact.add_repulsion_forces(settings, pos, &vec![DVec3::ZERO; pos.len()], &mut out);
        out
    }

    /// `∂f/∂x y` from the blocks (at rest, so without the damper): `−A_rep y / h²`.
    fn jacobian_times(
        contact: &ClothContact,
        settings: &SimSettings,
        pos: &[DVec3],
        y: &[DVec3],
    ) -> Vec<DVec3> {
        let n = pos.len();
        let mut blocks = RepulsionBlocks::default();
        let (mut f, mut rhs, mut pre) = (
            vec![DVec3::ZERO; n],
            vec![DVec3::ZERO; n],
            vec![DMat3::ZERO; n],
        );
        let vel = vec![DVec3::ZERO; n];
        blocks.assemble(contact, settings, (pos, &vel), &mut f, &mut rhs, &mut pre);
        assert_eq!(f, forces(contact, settings, pos), "the same forces");
        let mut out = vec![DVec3::ZERO; n];
        blocks.apply(y, &mut out);
        let h2 = settings.dt * settings.dt;
        out.iter().map(|v| -*v / h2).collect()
    }

    /// Central differences of the forces along `y`.
    fn finite_difference(
        contact: &ClothContact,
        settings: &SimSettings,
        pos: &[DVec3],
        y: &[DVec3],
    ) -> Vec<DVec3> {
        let eps = 1e-7;
        let moved =
            |s: f64| -> Vec<DVec3> { pos.iter().zip(y).map(|(x, d)| *x + *d * s).collect() };
        let (a, b) = (
            forces(contact, settings, &moved(eps)),
            forces(contact, settings, &moved(-eps)),
        );
        a.iter()
            .zip(&b)
            .map(|(a, b)| (*a - *b) / (2.0 * eps))
            .collect()
    }

    fn norm(v: &[DVec3]) -> f64 {
        v.iter().map(|x| x.length_squared()).sum::<f64>().sqrt()
    }

    #[test]
    fn a_pair_within_range_is_pushed_apart_and_one_beyond_is_not() {
        let h = SimSettings::default().self_contact.thickness;
        let (contact, settings, pos) = point_over_triangle(1.5 * h);
        let f = forces(&contact, &settings, &pos);
        let n = (pos[2] - pos[1]).cross(pos[3] - pos[1]).normalize();
        assert!(f[0].dot(n) > 0.0, "the point is pushed off the triangle");
        let total: DVec3 = f.iter().sum();
        assert!(
            total.length() < 1e-12 * f[0].length(),
            "no net force: {total}"
        );
        // spring k = α m / Δt² (with the point's and the corners' weights) over half the range
        assert!(f[0].length() > 0.0);
        let (far, settings, pos) = point_over_triangle(RANGE * h * 1.01);
        assert!(
            forces(&far, &settings, &pos)
                .iter()
                .all(|f| *f == DVec3::ZERO)
        );
    }

    #[test]
    fn the_jacobian_matches_finite_differences() {
        let h = SimSettings::default().self_contact.thickness;
        // 0.3 mm inside the range: the dropped terms (the normal's turning and the weights'
        // motion, times the small overlap) are about 1 % of the force's derivative
        let (contact, settings, pos) = point_over_triangle(RANGE * h - 3e-4);
        // the point's own row against a motion of the point alone: exact
        let y_point = [
            DVec3::new(0.3, -0.8, 0.5),
            DVec3::ZERO,
            DVec3::ZERO,
            DVec3::ZERO,
        ];
        let (j, fd) = (
            jacobian_times(&contact, &settings, &pos, &y_point),
            finite_difference(&contact, &settings, &pos, &y_point),
        );
        assert!(
            (j[0] - fd[0]).length() < 1e-6 * fd[0].length(),
            "{} vs {}",
            j[0],
            fd[0]
        );
        // every row against a motion of all four
        let y = [
            DVec3::new(0.3, -0.8, 0.5),
            DVec3::new(-0.2, 0.4, 0.1),
            DVec3::new(0.7, 0.1, -0.3),
            DVec3::new(-0.1, -0.5, 0.6),
        ];
        let (j, fd) = (
            jacobian_times(&contact, &settings, &pos, &y),
            finite_difference(&contact, &settings, &pos, &y),
        );
        let diff: Vec<DVec3> = j.iter().zip(&fd).map(|(a, b)| *a - *b).collect();
        assert!(
            norm(&diff) < 0.03 * norm(&fd),
            "{j:?} vs {fd:?}: {}",
            norm(&diff) / norm(&fd)
        );
        // symmetric and negative semi-definite
        let jy = jacobian_times(&contact, &settings, &pos, &y);
        let jz = jacobian_times(&contact, &settings, &pos, &y_point);
        let dot = |a: &[DVec3], b: &[DVec3]| a.iter().zip(b).map(|(a, b)| a.dot(*b)).sum::<f64>();
        let (yjz, zjy) = (dot(&y, &jz), dot(&y_point, &jy));
        assert!((yjz - zjy).abs() < 1e-12 * yjz.abs().max(zjy.abs()));
        assert!(dot(&y, &jy) <= 0.0);
    }
}
