//! Fit quality: how far the lower-body skin is from the surface of the capsules' union, and how
//! far any capsule pokes out of the skin.

use glam::DVec3;
use serde::{Deserialize, Serialize};

use crate::avatar::Avatar;
use crate::error::AvatarError;
use crate::fit::{CapsuleSet, LowerBody};
use crate::spatial::PointGrid;

/// Distances of one capsule's skin vertices (or all lower-body vertices) to the union surface.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CapsuleQuality {
    /// Capsule name ("overall" for the whole lower body).
    pub name: String,
    /// Mean |distance| from the vertices to the union's surface (m).
    pub mean_m: f64,
    /// Largest |distance| (m).
    pub max_m: f64,
    /// How far the capsule's surface reaches outside the skin at most (m, 0 when it stays inside).
    pub protrusion_m: f64,
    /// Number of skin vertices measured.
    pub vertices: usize,
    /// How far the skin stands outside the capsules' union at most, over the vertices of the
    /// closed skin from the waist down, feet included, whose nearest capsule this is (m, 0
    /// when all lie inside).
    pub poke_out_m: f64,
}

/// The fit quality of a capsule set on an avatar, in the rest pose.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FitQuality {
    /// Mean |distance| over all lower-body skin vertices (m).
    pub mean_m: f64,
    /// Largest |distance| over them (m).
    pub max_m: f64,
    /// Largest protrusion of any capsule out of the skin (m).
    pub max_protrusion_m: f64,
    /// Number of lower-body vertices.
    pub vertices: usize,
    /// How far the skin stands outside the capsules' union at most, over every vertex of the
    /// closed skin from the waist down, feet included (m, 0 when all lie inside).
    pub max_poke_out_m: f64,
    /// Per capsule, over the vertices nearest to it.
    pub per_capsule: Vec<CapsuleQuality>,
}

/// Signed distance from `p` to the union of the rest capsules, and the nearest capsule.
fn union_sd(caps: &[cloth_core::Capsule], p: DVec3) -> (f64, usize) {
    let mut best = (f64::INFINITY, 0);
    for (i, c) in caps.iter().enumerate() {
        let d = c.signed_distance(p).0;
        if d < best.0 {
            best = (d, i);
        }
    }
    best
}

/// Measures `set` against the lower-body skin of `avatar`.
pub fn fit_quality(avatar: &Avatar, set: &CapsuleSet) -> Result<FitQuality, AvatarError> {
    let lb = LowerBody::new(avatar)?;
    let caps = set.rest();
    let pos: Vec<DVec3> = avatar.rest_positions.iter().map(|p| p.as_dvec3()).collect();
    let n = caps.len();
    let mut sum = vec![0.0; n];
    let mut max = vec![0.0f64; n];
    let mut cnt = vec![0usize; n];
    let (mut tsum, mut tmax) = (0.0, 0.0f64);
    for &v in &lb.vertices {
        let (d, i) = union_sd(&caps, pos[v]);
        let d = d.abs();
        sum[i] += d;
        max[i] = max[i].max(d);
        cnt[i] += 1;
        tsum += d;
        tmax = tmax.max(d);
    }
    // Protrusion: sample each capsule's surface; the signed distance of a sample to the skin is
    // taken from the nearest skin vertex along that vertex's normal (positive = outside).
    let grid = PointGrid::new(pos.clone(), 0.02);
    let normals: Vec<DVec3> = avatar.rest_normals.iter().map(|p| p.as_dvec3()).collect();
    let mut per = Vec::with_capacity(n);
    let mut max_prot = 0.0f64;
    for (i, c) in caps.iter().enumerate() {
        let mut prot = 0.0f64;
        for x in capsule_samples(c) {
            if let Some((v, _)) = grid.nearest(x, 6) {
                let sd = (x - pos[v]).dot(normals[v]);
                prot = prot.max(sd);
            }
        }
        max_prot = max_prot.max(prot);
        per.push(CapsuleQuality {
            name: set.capsules[i].name.clone(),
            mean_m: if cnt[i] > 0 {
                sum[i] / cnt[i] as f64
            } else {
                0.0
            },
            max_m: max[i],
            protrusion_m: prot,
            vertices: cnt[i],
            poke_out_m: 0.0,
        });
    }
    // Poke-out: the skin outside the capsules, from the waist down with the feet.
    let mut poke = vec![0.0f64; n];
    for &v in &lb.vertices_with_feet {
        let (d, i) = union_sd(&caps, pos[v]);
        poke[i] = poke[i].max(d);
    }
    for (q, p) in per.iter_mut().zip(&poke) {
        q.poke_out_m = *p;
    }
    let max_poke_out_m = poke.iter().fold(0.0f64, |a, &b| a.max(b));
    let nv = lb.vertices.len();
    Ok(FitQuality {
        mean_m: if nv > 0 { tsum / nv as f64 } else { 0.0 },
        max_m: tmax,
        max_protrusion_m: max_prot,
        vertices: nv,
        max_poke_out_m,
        per_capsule: per,
    })
}

/// Points on a capsule's surface: rings along the cylinder and on both hemispheres.
pub fn capsule_samples(c: &cloth_core::Capsule) -> Vec<DVec3> {
    let ab = c.b - c.a;
    let len = ab.length();
    let d = if len > 1e-9 { ab / len } else { DVec3::Y };
    let (e1, e2) = d.any_orthonormal_pair();
    let mut out = Vec::new();
    let around = 24;
    let ring = |centre: DVec3, rad: f64, out: &mut Vec<DVec3>| {
        for k in 0..around {
            let th = k as f64 / around as f64 * std::f64::consts::TAU;
            out.push(centre + (e1 * th.cos() + e2 * th.sin()) * rad);
        }
    };
    let along = 10;
    for i in 0..=along {
        ring(c.a + ab * (i as f64 / along as f64), c.radius, &mut out);
    }
    for j in 1..=5 {
        let phi = j as f64 / 6.0 * std::f64::consts::FRAC_PI_2;
        let (s, co) = phi.sin_cos();
        ring(c.b + d * (c.radius * s), c.radius * co, &mut out);
        ring(c.a - d * (c.radius * s), c.radius * co, &mut out);
    }
    out.push(c.b + d * c.radius);
    out.push(c.a - d * c.radius);
    out
}
