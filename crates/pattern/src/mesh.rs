//! Cloth from a design: the pa'u as a cloth-core mass-spring tube whose stitched rows are
//! attached to rings around the body, so that the gathers form from the physics.
//!
//! Mesh coordinates: columns go around the skirt (they wrap across the seam), rings go down from
//! the fold. Every stitched row, ruffle edge, tier seam and the hem is a ring of the mesh; rings
//! in between are spaced at most `spacing_m` apart. Rest lengths come from the flat fabric, not
//! from the (gathered) start positions; spring constants and masses come from the fabric via
//! [`Fabric::cell_springs`](crate::Fabric::cell_springs), so they follow the actual cell sizes.
//!
//! Several layers are simulated as one tube of their combined mass and stiffness (they are
//! sewn together at the waistband; no self-collision between them).
//!
//! At rest every ring is pleated: a zigzag whose odd columns sit on the ring (an ellipse of the
//! worn circumference at a stitched row's height, of the body's girth plus clearance lower down)
//! and whose even columns stand out along its normal, so deep that each segment has the flat
//! fabric's length. The stitched rows are pleated like the rings between them, as gathered
//! fabric is on its elastic, so the structural and shear springs start at rest length (only the
//! bending springs across a pleat are compressed, resisting the fold) and the first frame
//! already shows the gathers.

use crate::body::{Ellipse, WaistBody};
use crate::design::{DesignError, PauDesign};
use crate::fabric::Fabric;
use crate::units::CM;
use cloth_core::{Capsule, Cloth, SpringKind, SpringParams};
use glam::{DMat4, DVec3, Vec3};
use serde::{Deserialize, Serialize};

/// Mesh resolution.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct MeshResolution {
    /// Largest distance between simulation points on the flat fabric, m (Marvelous Designer's
    /// "particle distance": 0.02 for drafting, 0.01 for fine work).
    pub spacing_m: f64,
    /// Render vertices per simulation cell edge (1 = render the simulation mesh).
    pub render_subdivisions: u32,
}

impl Default for MeshResolution {
    fn default() -> Self {
        Self {
            spacing_m: 0.025,
            render_subdivisions: 2,
        }
    }
}

/// A stitched row of the mesh and the ring it is held on.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RowRing {
    /// Which stitched row (0 = top).
    pub row: u32,
    /// Which ring of the mesh it is.
    pub mesh_ring: usize,
    /// Carries elastic.
    pub elastic: bool,
    /// The ring at rest, body frame (circumference = the row's worn circumference).
    pub ellipse: Ellipse,
    /// The cloth points of the row, one per column.
    pub points: Vec<u32>,
    /// Their targets in hips-local coordinates (relative to `WaistBody::hips_origin`, body
    /// axes): transform by the hips' world matrix to get world targets.
    pub local_targets: Vec<DVec3>,
}

/// A render mesh finer than (or equal to) the simulation mesh; each vertex is a weighted sum of
/// simulation points.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RenderMesh {
    /// Fabric coordinates, cm: [along the circumference from the seam, up from the hem].
    pub uvs_cm: Vec<[f64; 2]>,
    /// Triangles (counter-clockwise seen from outside the skirt).
    pub triangles: Vec<[u32; 3]>,
    /// Each vertex's simulation points and weights (bilinear, weights sum to 1).
    pub sources: Vec<[(u32, f32); 4]>,
}

impl RenderMesh {
    /// Vertex positions from the current cloth, m.
    pub fn positions(&self, cloth: &Cloth) -> Vec<Vec3> {
        self.sources
            .iter()
            .map(|s| {
                let mut p = DVec3::ZERO;
                for &(i, w) in s {
                    p += cloth.pos[i as usize] * w as f64;
                }
                p.as_vec3()
            })
            .collect()
    }
}

/// The pa'u as cloth.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SkirtMesh {
    /// The simulation cloth (stitched-row points attached).
    pub cloth: Cloth,
    /// Points per ring (around the skirt).
    pub columns: usize,
    /// Distance of each ring below the fold, measured on the flat fabric, m.
    pub ring_below_fold_m: Vec<f64>,
    /// Fabric coordinates of each simulation point, cm: [along the circumference from the seam,
    /// up from the hem].
    pub uvs_cm: Vec<[f64; 2]>,
    /// Triangles over the simulation points (the seam shares points; use `render` for
    /// textures, which duplicates the seam column).
    pub triangles: Vec<[u32; 3]>,
    /// The render mesh.
    pub render: RenderMesh,
    /// The stitched rows and their rings.
    pub rows: Vec<RowRing>,
    /// Hips joint at rest, body frame, m.
    pub hips_origin: DVec3,
}

impl SkirtMesh {
    /// World targets of every attached point when the hips' world transform is `hips`.
    pub fn targets(&self, hips: DMat4) -> impl Iterator<Item = (u32, DVec3)> + '_ {
        self.rows.iter().flat_map(move |r| {
            r.points
                .iter()
                .zip(&r.local_targets)
                .map(move |(&i, &l)| (i, hips.transform_point3(l)))
        })
    }

    /// Sets the targets of the attached points for one frame: each row follows the hips and is
    /// seated ([`seat_ring`]) outside the capsules, at the frame's start and at its end
    /// (`ends = [(hips, capsules) at the start, at the end]`, `frame_dt` seconds apart); a
    /// target's velocity is the finite difference. With no capsules the targets simply follow
    /// the hips. The rows are elastic bands on the body: when a thigh swings out under a row
    /// held by the hips, the row goes round it instead of through it, as the free fabric next
    /// to it does. `clearance` (m) is the distance kept from a capsule's surface (the contact
    /// margin and a little more).
    ///
    /// The hips matrices map hips-local points (body axes, origin at `hips_origin`) to the
    /// world: at rest `DMat4::from_translation(hips_origin)`. For an avatar whose hips bone has
    /// a rest rotation, pass `hips_world * hips_rest_world.inverse() *
    /// DMat4::from_translation(hips_origin)`.
    pub fn set_targets(
        &self,
        cloth: &mut Cloth,
        ends: [(DMat4, &[Capsule]); 2],
        clearance: f64,
        frame_dt: f64,
        scratch: &mut RowScratch,
    ) {
        let [(hips_a, caps_a), (hips_b, caps_b)] = ends;
        // A frame starts where the last one ended: reuse its seated positions when they were
        // seated for exactly this hips transform, these capsules, this clearance and these rows.
        let reuse = scratch
            .seated_for
            .matches(hips_a, caps_a, clearance, &self.rows);
        let RowScratch {
            start,
            end,
            push,
            seated_for,
        } = scratch;
        if !reuse {
            self.seated_rows(hips_a, caps_a, clearance, end, push);
        }
        std::mem::swap(start, end);
        self.seated_rows(hips_b, caps_b, clearance, end, push);
        seated_for.set(hips_b, caps_b, clearance, &self.rows);
        let points = self.rows.iter().flat_map(|r| &r.points);
        for ((&i, a), b) in points.zip(start.iter()).zip(end.iter()) {
            let v = if frame_dt > 0.0 {
                (*b - *a) / frame_dt
            } else {
                DVec3::ZERO
            };
            cloth.set_target(i, *a, v);
        }
    }

    /// Every row's points, row after row, following `hips` and seated ([`seat_ring`]) on
    /// `capsules`, into `out`; `push` is scratch.
    fn seated_rows(
        &self,
        hips: DMat4,
        capsules: &[Capsule],
        clearance: f64,
        out: &mut Vec<DVec3>,
        push: &mut Vec<DVec3>,
    ) {
        out.clear();
        for row in &self.rows {
            let from = out.len();
            out.extend(row.local_targets.iter().map(|l| hips.transform_point3(*l)));
            push.resize(row.points.len(), DVec3::ZERO);
            seat_ring(&mut out[from..], push, capsules, clearance);
        }
    }

    /// Seats the stitched rows on the capsules of the pose the skirt is built on (`hips`, as in
    /// [`SkirtMesh::set_targets`]): [`seat_ring`] in the cloth (position and target) and in the
    /// rows' hips-local targets.
    ///
    /// The rows' rings come from measured girths, an avatar's capsules from its bones and mesh;
    /// where a capsule bulges past a ring (on the default avatar by up to 2 cm at the hips), a
    /// row held inside it left the free ring next to it pressed out onto the capsule, pulling
    /// the short springs between them.
    pub fn seat_rows(&mut self, capsules: &[Capsule], hips: DMat4, clearance: f64) {
        let to_local = hips.inverse();
        for row in &mut self.rows {
            let mut ring: Vec<DVec3> = row
                .local_targets
                .iter()
                .map(|l| hips.transform_point3(*l))
                .collect();
            let mut push = vec![DVec3::ZERO; ring.len()];
            seat_ring(&mut ring, &mut push, capsules, clearance);
            for ((&i, local), w) in row
                .points
                .iter()
                .zip(row.local_targets.iter_mut())
                .zip(&ring)
            {
                *local = to_local.transform_point3(*w);
                self.cloth.pos[i as usize] = *w;
                self.cloth.target_pos[i as usize] = *w;
            }
        }
    }

    /// Number of rings.
    pub fn ring_count(&self) -> usize {
        self.ring_below_fold_m.len()
    }

    /// Index of the point at `column`, `ring`.
    pub fn index(&self, column: usize, ring: usize) -> u32 {
        (ring * self.columns + column % self.columns) as u32
    }
}

/// Scratch of [`SkirtMesh::set_targets`]: the rows' seated positions at the frame's start and
/// end (every row's points, row after row), the pushes of [`seat_ring`], and what the end
/// positions were seated for, so that the next frame can start from them.
#[derive(Clone, Debug, Default)]
pub struct RowScratch {
    start: Vec<DVec3>,
    end: Vec<DVec3>,
    push: Vec<DVec3>,
    seated_for: SeatedFor,
}

/// The inputs the last seated positions came from: hips transform, capsule geometry (end
/// points and radius, m), clearance (m) and the rows' hips-local targets. `None` until set.
#[derive(Clone, Debug, Default)]
struct SeatedFor {
    hips: Option<DMat4>,
    capsules: Vec<(DVec3, DVec3, f64)>,
    clearance: f64,
    local_targets: Vec<DVec3>,
}

impl SeatedFor {
    fn matches(&self, hips: DMat4, capsules: &[Capsule], clearance: f64, rows: &[RowRing]) -> bool {
        self.hips == Some(hips)
            && self.clearance == clearance
            && self.capsules.len() == capsules.len()
            && self
                .capsules
                .iter()
                .zip(capsules)
                .all(|(k, c)| *k == (c.a, c.b, c.radius))
            && self
                .local_targets
                .iter()
                .copied()
                .eq(rows.iter().flat_map(|r| r.local_targets.iter().copied()))
    }

    fn set(&mut self, hips: DMat4, capsules: &[Capsule], clearance: f64, rows: &[RowRing]) {
        self.hips = Some(hips);
        self.clearance = clearance;
        self.capsules.clear();
        self.capsules
            .extend(capsules.iter().map(|c| (c.a, c.b, c.radius)));
        self.local_targets.clear();
        self.local_targets
            .extend(rows.iter().flat_map(|r| r.local_targets.iter().copied()));
    }
}

/// `w` moved out along the normals of the capsules it is closer than `clearance` (m) to (or
/// inside), to `clearance` from their surfaces; repeated (up to four passes) for overlapping
/// capsules.
fn seated(mut w: DVec3, capsules: &[Capsule], clearance: f64) -> DVec3 {
    for _ in 0..4 {
        let mut pushed = false;
        for c in capsules {
            let (d, normal, ..) = c.signed_distance(w);
            if d < clearance {
                w += normal * (clearance - d);
                pushed = true;
            }
        }
        if !pushed {
            break;
        }
    }
    w
}

/// Seats one stitched row's points (`ring`, world positions in column order, m) outside the
/// capsules, keeping its pleats: each inner point (odd column, on the ring) moves out by its
/// own push ([`seated`]), each outer point (even column, a pleat's depth out) by the larger of
/// its own push and the mean of its two inner neighbours' pushes, so a pleat is carried out
/// whole instead of being flattened against the capsule (a flattened pleat is shorter than the
/// fabric, and the free ring next to it, pleated to the fabric's length, would fight it).
/// `push` is scratch of the ring's length.
fn seat_ring(ring: &mut [DVec3], push: &mut [DVec3], capsules: &[Capsule], clearance: f64) {
    let n = ring.len();
    for (d, p) in push.iter_mut().zip(ring.iter()) {
        *d = seated(*p, capsules, clearance) - *p;
    }
    for i in (0..n).step_by(2) {
        let carried = (push[(i + n - 1) % n] + push[(i + 1) % n]) * 0.5;
        if carried.length_squared() > push[i].length_squared() {
            push[i] = carried;
        }
    }
    for (p, d) in ring.iter_mut().zip(push.iter()) {
        *p = seated(*p + *d, capsules, clearance);
    }
}

/// Builds the cloth of `design` in `fabric` on `body` at `resolution`.
pub fn build_cloth(
    design: &PauDesign,
    fabric: &Fabric,
    body: &WaistBody,
    resolution: MeshResolution,
) -> Result<SkirtMesh, DesignError> {
    let layout = design.layout(&body.measurements)?;
    fabric.validate()?;
    let h = resolution.spacing_m;
    if !(0.002..=0.2).contains(&h) {
        return Err(DesignError::new(
            "resolution.spacing_m",
            format!("must be 2 mm to 20 cm, got {h} m"),
        ));
    }
    if resolution.render_subdivisions == 0 || resolution.render_subdivisions > 8 {
        return Err(DesignError::new(
            "resolution.render_subdivisions",
            "must be 1 to 8",
        ));
    }
    let circ0 = design.fabric_length_m;
    let mut n = (circ0 / h).round() as usize;
    n = n.max(16);
    n += n % 2;
    if n > 4000 {
        return Err(DesignError::new(
            "resolution.spacing_m",
            format!("{n} columns is too fine"),
        ));
    }

    // Pieces down the fabric: (v_top, v_bottom, circumference before gathering).
    let hem_v = layout.main_visible_m + layout.tiers.iter().map(|t| t.depth_m).sum::<f64>();
    let mut pieces = vec![(0.0, layout.main_visible_m, circ0)];
    let mut v = layout.main_visible_m;
    for t in &layout.tiers {
        pieces.push((v, v + t.depth_m, t.circumference_m));
        v += t.depth_m;
    }

    // Ring positions: every row, piece boundary and the hem, filled to at most h apart.
    let mut breaks: Vec<f64> = vec![0.0, hem_v];
    breaks.extend(layout.rows.iter().map(|r| r.below_fold_m));
    breaks.extend(pieces.iter().map(|p| p.1));
    breaks.sort_by(|a, b| a.partial_cmp(b).unwrap());
    breaks.dedup_by(|a, b| (*a - *b).abs() < 1e-9);
    let mut rings = vec![breaks[0]];
    for w in breaks.windows(2) {
        let k = ((w[1] - w[0]) / h - 1e-9).ceil().max(1.0) as usize;
        for s in 1..=k {
            rings.push(w[0] + (w[1] - w[0]) * s as f64 / k as f64);
        }
    }
    let nr = rings.len();
    let piece_of = |v: f64| -> usize {
        // the piece whose interval contains v (a boundary belongs to the piece above)
        pieces
            .iter()
            .position(|p| v <= p.1 + 1e-9)
            .unwrap_or(pieces.len() - 1)
    };
    let interval_piece = |j: usize| piece_of(0.5 * (rings[j] + rings[j + 1]));
    let ring_circ: Vec<f64> = rings.iter().map(|&v| pieces[piece_of(v)].2).collect();
    let interval_circ: Vec<f64> = (0..nr - 1).map(|j| pieces[interval_piece(j)].2).collect();

    // Layers of fabric at v (fold-down doubles the band; the double-fold hem adds two layers
    // over half its allowance): the integral of it over [a, b].
    let base = design.layers as f64;
    let fold = layout.fold_depth_m;
    let hem_a = design.hem_allowance_m;
    let overlap = |a: f64, b: f64, lo: f64, hi: f64| (b.min(hi) - a.max(lo)).max(0.0);
    let layer_integral = |a: f64, b: f64| {
        base * ((b - a)
            + overlap(a, b, 0.0, fold)
            + 2.0 * overlap(a, b, hem_v - 0.5 * hem_a, hem_v))
    };
    let rho = fabric.areal_density_kg_m2;

    // Rest geometry of each ring on the body.
    let fold_height = layout.fold_height_m;
    let row_ring: Vec<Option<usize>> = rings
        .iter()
        .map(|&v| {
            layout
                .rows
                .iter()
                .position(|r| (r.below_fold_m - v).abs() < 1e-9)
        })
        .collect();
    let last_row_v = layout.rows.last().unwrap().below_fold_m;
    let clearance = 2.0 * std::f64::consts::PI * 0.015;
    let mean_circ: Vec<f64> = rings
        .iter()
        .enumerate()
        .map(|(j, &v)| {
            if let Some(r) = row_ring[j] {
                return layout.rows[r].worn_circumference_m;
            }
            let y = fold_height - v;
            let c = if v < layout.rows[0].below_fold_m {
                layout.rows[0].worn_circumference_m
            } else if v < last_row_v {
                // between two rows: interpolate their worn circumferences
                let k = layout.rows.iter().position(|r| r.below_fold_m > v).unwrap();
                let (a, b) = (&layout.rows[k - 1], &layout.rows[k]);
                let t = (v - a.below_fold_m) / (b.below_fold_m - a.below_fold_m);
                a.worn_circumference_m + t * (b.worn_circumference_m - a.worn_circumference_m)
            } else {
                let last = layout.rows.last().unwrap().worn_circumference_m;
                last.max(body.measurements.circumference_at(y) + clearance)
            };
            c.min(ring_circ[j])
        })
        .collect();

    let mut cloth = Cloth::new();
    let mut uvs = Vec::with_capacity(n * nr);
    for j in 0..nr {
        let v = rings[j];
        let y = fold_height - v;
        let ellipse = body.ring(y, mean_circ[j]);
        let ts = ellipse.equal_arc_parameters(n);
        let du = ring_circ[j] / n as f64;
        let chord = mean_circ[j] / n as f64;
        // Pleat depth: a zigzag whose inner points lie on the ring and whose outer points stand
        // `2 amp` out along its normal has segments of the flat fabric's length `du` when
        // `(2 amp)² = du² − chord²`. Stitched rows are pleated too (the fabric is gathered onto the
        // elastic, not shrunk), so rows and the rings between them start at rest length.
        let amp = 0.5 * (du * du - chord * chord).max(0.0).sqrt();
        // mass: half of each neighbouring interval, with that interval's fabric circumference
        let mut lin = 0.0;
        if j > 0 {
            lin += interval_circ[j - 1] * layer_integral(0.5 * (rings[j - 1] + v), v);
        }
        if j + 1 < nr {
            lin += interval_circ[j] * layer_integral(v, 0.5 * (v + rings[j + 1]));
        }
        let m = rho * lin / n as f64;
        for (i, &t) in ts.iter().enumerate() {
            let out = if i % 2 == 0 { 2.0 * amp } else { 0.0 };
            let p = ellipse.point(t) + ellipse.normal(t) * out;
            cloth.add_point(p, m);
            uvs.push([i as f64 * du / CM, (hem_v - v) / CM]);
        }
    }
    let id = |i: usize, j: usize| (j * n + i % n) as u32;

    // Springs, from the flat fabric.
    let cell = |j: usize| {
        let dv = rings[j + 1] - rings[j];
        let du = interval_circ[j] / n as f64;
        let layers = layer_integral(rings[j], rings[j + 1]) / (rings[j + 1] - rings[j]);
        (du, dv, fabric.cell_springs(du, dv, layers))
    };
    let half = |a: SpringParams, b: Option<SpringParams>| match b {
        Some(b) => SpringParams {
            stiffness: 0.5 * (a.stiffness + b.stiffness),
            damping: 0.5 * (a.damping + b.damping),
        },
        None => SpringParams {
            stiffness: 0.5 * a.stiffness,
            damping: 0.5 * a.damping,
        },
    };
    let cells: Vec<_> = (0..nr - 1).map(cell).collect();
    let around = |j: usize, pick: &dyn Fn(&crate::fabric::CellSprings) -> SpringParams| {
        let above = (j > 0).then(|| pick(&cells[j - 1].2));
        let below = (j + 1 < nr).then(|| pick(&cells[j].2));
        match (above, below) {
            (Some(a), b) => half(a, b),
            (None, Some(b)) => half(b, None),
            (None, None) => unreachable!(),
        }
    };
    for j in 0..nr {
        let du = ring_circ[j] / n as f64;
        let p = around(j, &|c| c.structural_u);
        for i in 0..n {
            cloth.add_spring_with_rest(id(i, j), id(i + 1, j), SpringKind::Structural, p, du);
        }
        if j + 1 < nr {
            let (_, dv, c) = cells[j];
            for i in 0..n {
                cloth.add_spring_with_rest(
                    id(i, j),
                    id(i, j + 1),
                    SpringKind::Structural,
                    c.structural_v,
                    dv,
                );
            }
        }
    }
    for (j, &(du, dv, c)) in cells.iter().enumerate() {
        let d = (du * du + dv * dv).sqrt();
        for i in 0..n {
            cloth.add_spring_with_rest(id(i, j), id(i + 1, j + 1), SpringKind::Shear, c.shear, d);
            cloth.add_spring_with_rest(id(i + 1, j), id(i, j + 1), SpringKind::Shear, c.shear, d);
        }
    }
    for j in 0..nr {
        let du = ring_circ[j] / n as f64;
        let p = around(j, &|c| c.bending_u);
        for i in 0..n {
            cloth.add_spring_with_rest(id(i, j), id(i + 2, j), SpringKind::Bending, p, 2.0 * du);
        }
        if j + 2 < nr {
            let dv = rings[j + 2] - rings[j];
            let du_c = 0.5 * (cells[j].0 + cells[j + 1].0);
            let layers = layer_integral(rings[j], rings[j + 2]) / dv;
            let c = fabric.cell_springs(du_c, 0.5 * dv, layers);
            for i in 0..n {
                cloth.add_spring_with_rest(
                    id(i, j),
                    id(i, j + 2),
                    SpringKind::Bending,
                    c.bending_v,
                    dv,
                );
            }
        }
    }

    // Attach the stitched rows.
    let mut rows = Vec::new();
    for (j, r) in row_ring.iter().enumerate() {
        if let Some(r) = *r {
            let rl = &layout.rows[r];
            let points: Vec<u32> = (0..n).map(|i| id(i, j)).collect();
            for &p in &points {
                cloth.attach(p);
            }
            let local_targets = points
                .iter()
                .map(|&p| cloth.pos[p as usize] - body.hips_origin)
                .collect();
            rows.push(RowRing {
                row: rl.index,
                mesh_ring: j,
                elastic: rl.elastic,
                ellipse: body.ring(fold_height - rings[j], rl.worn_circumference_m),
                points,
                local_targets,
            });
        }
    }

    // Triangles, oriented outward.
    let mut triangles = Vec::with_capacity(2 * n * (nr - 1));
    let outward = {
        let (a, b, c) = (
            cloth.pos[id(0, 0) as usize],
            cloth.pos[id(1, 0) as usize],
            cloth.pos[id(0, 1) as usize],
        );
        let nrm = (b - a).cross(c - a);
        let radial = DVec3::new(a.x, 0.0, a.z);
        nrm.dot(radial) > 0.0
    };
    for j in 0..nr - 1 {
        for i in 0..n {
            let (a, b, c, d) = (id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1));
            if outward {
                triangles.push([a, b, d]);
                triangles.push([b, c, d]);
            } else {
                triangles.push([a, d, b]);
                triangles.push([b, d, c]);
            }
        }
    }

    let render = render_mesh(
        n,
        &rings,
        &ring_circ,
        hem_v,
        resolution.render_subdivisions as usize,
        outward,
    );
    Ok(SkirtMesh {
        cloth,
        columns: n,
        ring_below_fold_m: rings,
        uvs_cm: uvs,
        triangles,
        render,
        rows,
        hips_origin: body.hips_origin,
    })
}

fn render_mesh(
    n: usize,
    rings: &[f64],
    ring_circ: &[f64],
    hem_v: f64,
    s: usize,
    outward: bool,
) -> RenderMesh {
    let nr = rings.len();
    let cols = n * s + 1;
    let rows = (nr - 1) * s + 1;
    let mut uvs = Vec::with_capacity(cols * rows);
    let mut sources = Vec::with_capacity(cols * rows);
    for rj in 0..rows {
        let j0 = (rj / s).min(nr - 2);
        let fv = (rj - j0 * s) as f64 / s as f64;
        let j1 = j0 + 1;
        let v = rings[j0] + fv * (rings[j1] - rings[j0]);
        let circ = ring_circ[j0] + fv * (ring_circ[j1] - ring_circ[j0]);
        for ci in 0..cols {
            let i0 = (ci / s).min(n - 1);
            let fu = (ci - i0 * s) as f64 / s as f64;
            let i1 = i0 + 1;
            let p = |i: usize, j: usize| (j * n + i % n) as u32;
            let (fu32, fv32) = (fu as f32, fv as f32);
            sources.push([
                (p(i0, j0), (1.0 - fu32) * (1.0 - fv32)),
                (p(i1, j0), fu32 * (1.0 - fv32)),
                (p(i0, j1), (1.0 - fu32) * fv32),
                (p(i1, j1), fu32 * fv32),
            ]);
            uvs.push([
                ci as f64 / s as f64 * circ / n as f64 / CM,
                (hem_v - v) / CM,
            ]);
        }
    }
    let mut triangles = Vec::with_capacity(2 * (cols - 1) * (rows - 1));
    for rj in 0..rows - 1 {
        for ci in 0..cols - 1 {
            let a = (rj * cols + ci) as u32;
            let (b, c, d) = (a + 1, a + 1 + cols as u32, a + cols as u32);
            if outward {
                triangles.push([a, b, d]);
                triangles.push([b, c, d]);
            } else {
                triangles.push([a, d, b]);
                triangles.push([b, d, c]);
            }
        }
    }
    RenderMesh {
        uvs_cm: uvs,
        triangles,
        sources,
    }
}
#[cfg(test)]
mod tests {
    use super::*;

    /// A pleated ring of `n` points about the y axis: odd columns at radius `r`, even ones
    /// `depth` further out.
    fn pleated_ring(n: usize, r: f64, depth: f64) -> Vec<DVec3> {
        (0..n)
            .map(|i| {
                let a = i as f64 / n as f64 * std::f64::consts::TAU;
                let rr = if i % 2 == 0 { r + depth } else { r };
                DVec3::new(rr * a.sin(), 1.0, rr * a.cos())
            })
            .collect()
    }

    #[test]
    fn a_row_inside_a_capsule_is_carried_out_with_its_pleats() {
        let (n, r, depth, clearance) = (24, 0.10, 0.02, 0.006);
        // an upright capsule fatter than the whole pleated ring
        let body = [Capsule::new(
            DVec3::new(0.0, 0.5, 0.0),
            DVec3::new(0.0, 1.5, 0.0),
            0.13,
        )];
        let mut ring = pleated_ring(n, r, depth);
        let mut push = vec![DVec3::ZERO; n];
        seat_ring(&mut ring, &mut push, &body, clearance);
        let surface = 0.13 + clearance;
        for (i, p) in ring.iter().enumerate() {
            let radius = (p.x * p.x + p.z * p.z).sqrt();
            if i % 2 == 1 {
                assert!(
                    (radius - surface).abs() < 1e-12,
                    "inner column {i} at {radius} m"
                );
            } else {
                // carried out by its neighbours' mean push, whose directions differ by
                // 2 x 15 degrees on this coarse ring: the pleat keeps cos 15° of its depth
                let kept = (radius - surface) / depth;
                assert!((0.9..=1.0).contains(&kept), "outer column {i} keeps {kept}");
            }
            assert_eq!(p.y, 1.0, "seating moves along the capsule's normal");
        }
    }

    #[test]
    fn a_row_clear_of_the_capsules_stays_where_it_is() {
        let body = [Capsule::new(
            DVec3::new(0.0, 0.5, 0.0),
            DVec3::new(0.0, 1.5, 0.0),
            0.05,
        )];
        let before = pleated_ring(16, 0.10, 0.02);
        let mut ring = before.clone();
        let mut push = vec![DVec3::ZERO; ring.len()];
        seat_ring(&mut ring, &mut push, &body, 0.006);
        assert_eq!(ring, before);
    }

    #[test]
    fn a_frame_that_starts_where_the_last_ended_reuses_its_seating_bit_for_bit() {
        let d = PauDesign::default();
        let body = WaistBody::default();
        let m = build_cloth(&d, &d.fabric, &body, MeshResolution::default()).unwrap();
        let hips = |x: f64| DMat4::from_translation(body.hips_origin + DVec3::new(x, 0.0, 0.0));
        // a pelvis-like capsule fat enough to push the rows out, moving with the hips
        let body_at = |x: f64| {
            let c = body.hips_origin + DVec3::new(x, 0.0, 0.0);
            [Capsule::new(c - DVec3::X * 0.08, c + DVec3::X * 0.08, 0.15)]
        };
        let (c0, c1, c2) = (body_at(0.0), body_at(0.01), body_at(0.02));
        let ends = |a: f64, ca, b: f64, cb| [(hips(a), ca), (hips(b), cb)];
        let (clearance, dt) = (0.006, 1.0 / 60.0);
        // two frames in a row with one scratch: the second starts from the first's end
        let mut chained = m.cloth.clone();
        let mut scratch = RowScratch::default();
        m.set_targets(
            &mut chained,
            ends(0.0, &c0[..], 0.01, &c1[..]),
            clearance,
            dt,
            &mut scratch,
        );
        m.set_targets(
            &mut chained,
            ends(0.01, &c1[..], 0.02, &c2[..]),
            clearance,
            dt,
            &mut scratch,
        );
        // the second frame alone, seated from scratch
        let mut fresh = m.cloth.clone();
        let mut new_scratch = RowScratch::default();
        m.set_targets(
            &mut fresh,
            ends(0.01, &c1[..], 0.02, &c2[..]),
            clearance,
            dt,
            &mut new_scratch,
        );
        assert_eq!(chained.target_pos, fresh.target_pos);
        assert_eq!(chained.target_vel, fresh.target_vel);
        assert_ne!(fresh.target_vel, m.cloth.target_vel, "the rows moved");
        let pushed = m
            .targets(hips(0.01))
            .filter(|&(i, t)| (fresh.target_pos[i as usize] - t).length() > 1e-3)
            .count();
        assert!(
            pushed > 100,
            "the capsule seats the rows ({pushed} points moved)"
        );
        // a frame that does not start where the last ended is seated again
        m.set_targets(
            &mut chained,
            ends(0.0, &c0[..], 0.01, &c1[..]),
            clearance,
            dt,
            &mut scratch,
        );
        let mut again = m.cloth.clone();
        m.set_targets(
            &mut again,
            ends(0.0, &c0[..], 0.01, &c1[..]),
            clearance,
            dt,
            &mut RowScratch::default(),
        );
        assert_eq!(chained.target_pos, again.target_pos);
        assert_eq!(chained.target_vel, again.target_vel);
    }

    #[test]
    fn seated_points_leave_overlapping_capsules() {
        // two overlapping spheres: a point pushed out of one lands in the other at first
        let caps = [
            Capsule::new(DVec3::ZERO, DVec3::ZERO, 0.1),
            Capsule::new(DVec3::new(0.12, 0.0, 0.0), DVec3::new(0.12, 0.0, 0.0), 0.1),
        ];
        let p = seated(DVec3::new(0.06, 0.01, 0.0), &caps, 0.005);
        for c in &caps {
            assert!(c.signed_distance(p).0 > 0.005 - 1e-9, "{p}");
        }
    }
}
