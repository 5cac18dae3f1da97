//! Cloth from a design: the pa'u as a cloth-core mass-spring tube whose stitched rows are
//! attached to rings around the body, so that the gathers form from the physics.
//!
//! Mesh coordinates: columns go around the skirt (they wrap across the seam), rings go down from
//! the fold. Every stitched row, ruffle edge, tier seam and the hem is a ring of the mesh; rings
//! in between are spaced at most `spacing_m` apart. Rest lengths come from the flat fabric, not
//! from the (gathered) start positions; spring constants and masses come from the fabric via
//! [`Fabric::cell_springs`](crate::Fabric::cell_springs), so they follow the actual cell sizes.
//!
//! Several layers are several tubes in the one cloth, from the inside out, each its own
//! connected component (no point, spring or triangle shared), built a few millimetres outside
//! the one beneath and held to it at the stitched rows by their targets (`layers`,
//! [`MeshLayer`]); cloth-cloth contact keeps them apart below.
//!
//! At rest every ring is pleated: a zigzag whose odd columns sit on the ring (an ellipse of the
//! worn circumference at a stitched row's height, of the body's girth plus clearance lower down)
//! and whose even columns stand out along its normal, so deep that each segment has the flat
//! fabric's length. The stitched rows are pleated like the rings between them, as gathered
//! fabric is on its elastic, so the structural and shear springs start at rest length (only the
//! bending springs across a pleat are compressed, resisting the fold) and the first frame
//! already shows the gathers.
//!
//! The parts: `layout` (where the rings lie on the flat fabric, [`RingLayout`]), `constants`
//! (masses and spring constants from a fabric, shared by [`build_cloth`] and
//! [`SkirtMesh::respring`]), `seat` (the rows' targets on the body each frame), `render` (the
//! finer render mesh); this file holds the types and the build: rest geometry on the body, rows
//! and triangles.

mod constants;
mod layers;
mod layout;
mod render;
mod seat;

pub use layers::{MeshLayer, build_cloth, layer_gap_m};
pub use layout::RingLayout;
pub use seat::RowScratch;

use crate::body::{Ellipse, WaistBody};
use crate::cutlist::PauLayout;
use crate::design::PauDesign;
use crate::error::DesignError;
use crate::fabric::Fabric;
use crate::units::CM;
use cloth_core::{Cloth, PointState};
use glam::{DVec3, Vec3};
use layout::grid_index;
use render::{push_quad, render_mesh};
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
    /// How far outside the innermost layer's row this row is held, m (0 on the innermost
    /// layer): added to the clearance it is seated at outside the capsules, so the layers stay
    /// stacked at the stitched rows.
    pub stack_offset_m: f64,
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
                    p += cloth.positions()[i as usize] * w as f64;
                }
                p.as_vec3()
            })
            .collect()
    }
}

/// The pa'u as cloth: every layer's points, triangles and rows in one cloth, the layers'
/// ranges in `layers`. Fields that describe one grid of rings (`columns`, `ring_below_fold_m`,
/// `rings`, [`SkirtMesh::index`]) are the innermost layer's; every layer has the same columns.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SkirtMesh {
    /// The simulation cloth (stitched-row points attached), every layer.
    pub cloth: Cloth,
    /// Points per ring (around the skirt), the same on every layer.
    pub columns: usize,
    /// Distance of each ring of the innermost layer below the fold, measured on the flat
    /// fabric, m.
    pub ring_below_fold_m: Vec<f64>,
    /// Fabric coordinates of each simulation point, cm: [along the circumference from the seam,
    /// up from its layer's hem].
    pub uvs_cm: Vec<[f64; 2]>,
    /// Triangles over the simulation points, every layer (the seam shares points; use `render`
    /// for textures, which duplicates the seam column).
    pub triangles: Vec<[u32; 3]>,
    /// The render mesh, every layer.
    pub render: RenderMesh,
    /// The stitched rows and their rings, every layer's (innermost layer's first).
    pub rows: Vec<RowRing>,
    /// Hips joint at rest, body frame, m.
    pub hips_origin: DVec3,
    /// The innermost layer's rings on the flat fabric, from which a fabric gives the masses
    /// and spring constants ([`SkirtMesh::respring`]; each layer's own in `layers`).
    pub rings: RingLayout,
    /// The layers, innermost first: each one's points, triangles, render mesh and rows as
    /// ranges of the fields above (one layer covers them all).
    pub layers: Vec<MeshLayer>,
}

/// The free skirt's structural springs, by index into the mesh's `Cloth::springs`, split by
/// direction (what [`SkirtMesh::free_structural_springs`] selects).
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct FreeStructuralSprings {
    /// Springs down a column, from one ring to the next.
    pub vertical: Vec<u32>,
    /// Springs along a ring, from one column to the next (across the seam too).
    pub horizontal: Vec<u32>,
}

impl FreeStructuralSprings {
    /// Both directions, vertical first.
    pub fn all(&self) -> Vec<u32> {
        self.vertical
            .iter()
            .chain(&self.horizontal)
            .copied()
            .collect()
    }
}

/// Why [`SkirtMesh::respring`] left the cloth as it was. Nothing of the mesh's geometry depends
/// on the fabric, so neither reason is a fabric that needs new geometry: an invalid fabric is
/// refused as [`build_cloth`] refuses it, and a cloth that is not the one built for the mesh's
/// rings has no springs to give new constants to.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum RespringError {
    /// A fabric parameter is out of range (the field is named).
    #[error(transparent)]
    Fabric(#[from] DesignError),
    /// The mesh's cloth has another number of points than its rings (it was taken out of the
    /// mesh or replaced).
    #[error(
        "the skirt's cloth has {points} points where its rings have {expected}: it is not the \
         cloth this mesh was built with"
    )]
    PointCount {
        /// Points of the mesh's cloth.
        points: usize,
        /// Points of the mesh's rings (columns × rings).
        expected: usize,
    },
    /// The mesh's cloth has other springs (or point states) than the mesh's rings give.
    #[error(
        "the skirt's cloth has other springs than its rings give: it is not the cloth this mesh \
         was built with"
    )]
    Springs,
}

impl SkirtMesh {
    /// Number of rings.
    pub fn ring_count(&self) -> usize {
        self.ring_below_fold_m.len()
    }

    /// Index of the point at `column`, `ring`.
    pub fn index(&self, column: usize, ring: usize) -> u32 {
        grid_index(self.columns, column, ring)
    }

    /// The structural springs of the fabric that hangs free: every
    /// [`SpringKind::Structural`](cloth_core::SpringKind::Structural) spring of the mesh's
    /// cloth whose two ends are free points on rings strictly below the lowest stitched row
    /// (below the waistband: the rings between and on the rows are held by their targets, so
    /// their strain is the waistband's, not the fabric's). Their strain (length ÷ rest length −
    /// 1) is the skirt's `strain` figure.
    pub fn free_structural_springs(&self) -> FreeStructuralSprings {
        let columns = self.columns.max(1);
        let states = self.cloth.states();
        // each point's ring on its layer, and whether it hangs free below its layer's rows
        let mut ring_of = vec![0usize; self.cloth.len()];
        let mut hanging = vec![false; self.cloth.len()];
        for layer in &self.layers {
            let below = self.rows[layer.rows.clone()]
                .iter()
                .map(|r| r.mesh_ring)
                .max()
                .map_or(0, |r| r + 1);
            for i in layer.points() {
                let ring = (i - layer.first_point as usize) / columns;
                ring_of[i] = ring;
                hanging[i] = ring >= below && states.get(i) == Some(&PointState::Free);
            }
        }
        let free_below = |i: u32| hanging.get(i as usize) == Some(&true);
        let mut out = FreeStructuralSprings::default();
        let kinds = self.cloth.spring_kinds();
        for (k, s) in self.cloth.springs().iter().enumerate() {
            if kinds[k] != cloth_core::SpringKind::Structural
                || !free_below(s.a)
                || !free_below(s.b)
            {
                continue;
            }
            if ring_of[s.a as usize] == ring_of[s.b as usize] {
                out.horizontal.push(k as u32);
            } else {
                out.vertical.push(k as u32);
            }
        }
        out
    }

    /// Gives the cloth the masses and spring constants (stiffness and dashpot) of `fabric`,
    /// bit for bit those [`build_cloth`] gives the same design in that fabric, keeping its
    /// positions, velocities, targets, point states, springs' end points and rest lengths, and
    /// the rest of the mesh: a fabric edit changes constants, not geometry. (Pass the result to
    /// a live cloth with `Solver::adopt_constants`.)
    ///
    /// No part of the geometry depends on the fabric: the ring layout, the pleat depths and the
    /// rest lengths come from the design, the body and the resolution; of the fabric the mesh
    /// uses only the areal density (masses) and the stretch, shear and bending stiffness and
    /// damping time (spring constants). Its thickness and friction are contact parameters of
    /// the solver, not of the mesh. So the only refusals are an invalid fabric and a cloth that
    /// is not this mesh's ([`RespringError`]); the cloth is then left as it was.
    /// A layer with a fabric of its own ([`MeshLayer::own_fabric`]) keeps it; `fabric` is
    /// every other layer's.
    pub fn respring(&mut self, fabric: &Fabric) -> Result<(), RespringError> {
        fabric.validate()?;
        let expected: usize = self.layers.iter().map(|l| l.rings.point_count()).sum();
        if self.cloth.len() != expected {
            return Err(RespringError::PointCount {
                points: self.cloth.len(),
                expected,
            });
        }
        let mut constants = Cloth::new();
        for layer in &self.layers {
            let fabric = layer.own_fabric.as_ref().unwrap_or(fabric);
            let masses = layer.rings.point_masses(fabric);
            let (first, columns) = (layer.first_point as usize, layer.rings.columns);
            for i in layer.points() {
                constants.add_point(self.cloth.positions()[i], masses[(i - first) / columns]);
            }
        }
        for (i, state) in self.cloth.states().iter().enumerate() {
            match state {
                PointState::Free => {}
                PointState::Pinned => constants.pin(i as u32),
                PointState::Attached => constants.attach(i as u32),
            }
        }
        for layer in &self.layers {
            let fabric = layer.own_fabric.as_ref().unwrap_or(fabric);
            let first = layer.first_point;
            layer.rings.springs(fabric, |a, b, kind, p, rest| {
                constants.add_spring_with_rest(a + first, b + first, kind, p, rest)
            });
        }
        self.cloth
            .adopt_constants(&constants)
            .map_err(|_| RespringError::Springs)
    }
}

/// Builds one sheet of cloth: `design` (one layer) in `fabric` on `body` at `resolution`,
/// `stack_m` (m) outside the innermost layer (0 for it): each ring's worn circumference grows
/// so that the walls of its pleats, nested in those of the sheet beneath, stand `stack_m`
/// apart (a ring gathered g : 1 moves out g × `stack_m`). Its one [`MeshLayer`] is filled in
/// by the caller; returned beside the sheet, each ring's stack offset, m (how far it was moved
/// out).
fn build_sheet(
    design: &PauDesign,
    fabric: &Fabric,
    body: &WaistBody,
    resolution: MeshResolution,
    stack_m: f64,
) -> Result<(SkirtMesh, Vec<f64>), DesignError> {
    let layout = design.layout(&body.measurements)?;
    fabric.validate()?;
    let n = column_count(design, resolution)?;
    let mut rings = RingLayout::new(design, &layout, resolution.spacing_m, n);
    if stack_m > 0.0 {
        rings = rings.without_elastic();
    }
    let row_ring = row_of_each_ring(&layout, &rings);
    let mut worn = worn_circumferences(&layout, body, &rings, &row_ring);
    let base_worn = worn.clone();
    let mut stack = vec![0.0; worn.len()];
    if stack_m > 0.0 {
        for ((w, d), &circ) in worn
            .iter_mut()
            .zip(&mut stack)
            .zip(&rings.ring_circumference_m)
        {
            *d = stack_m * (circ / *w).max(1.0);
            let grown = (*w + std::f64::consts::TAU * *d).min(circ);
            // (no more than the fabric has: the offset its circumference allows)
            *d = (grown - *w) / std::f64::consts::TAU;
            *w = grown;
        }
    }
    let mut cloth = Cloth::new();
    let uvs = place_points(
        &mut cloth,
        &rings,
        &rings.point_masses(fabric),
        (&base_worn, &stack),
        body,
        layout.fold_height_m,
    );
    rings.springs(fabric, |a, b, kind, p, rest| {
        cloth.add_spring_with_rest(a, b, kind, p, rest)
    });
    let rows = attach_rows(
        &mut cloth,
        &rings,
        &row_ring,
        &layout,
        body,
        (&worn, &stack),
    );
    let (triangles, outward) = outward_triangles(&cloth, &rings);
    let render = render_mesh(&rings, resolution.render_subdivisions as usize, outward);
    let sheet = SkirtMesh {
        cloth,
        columns: n,
        ring_below_fold_m: rings.below_fold_m.clone(),
        uvs_cm: uvs,
        triangles,
        render,
        rows,
        hips_origin: body.hips_origin,
        rings,
        layers: Vec::new(),
    };
    Ok((sheet, stack))
}

/// Points per ring for `design` at `resolution`: the panel's length over the spacing, at least
/// 16 and even (the pleats alternate), checking the resolution's fields.
fn column_count(design: &PauDesign, resolution: MeshResolution) -> Result<usize, DesignError> {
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
    let mut n = (design.fabric_length_m / h).round() as usize;
    n = n.max(16);
    n += n % 2;
    if n > 4000 {
        return Err(DesignError::new(
            "resolution.spacing_m",
            format!("{n} columns is too fine"),
        ));
    }
    Ok(n)
}

/// For each ring, the stitched row (index into `layout.rows`) that lies on it, if any.
fn row_of_each_ring(layout: &PauLayout, rings: &RingLayout) -> Vec<Option<usize>> {
    rings
        .below_fold_m
        .iter()
        .map(|&v| {
            layout
                .rows
                .iter()
                .position(|r| (r.below_fold_m - v).abs() < 1e-9)
        })
        .collect()
}

/// Rest geometry of each ring on the body: the circumference it is worn at, m. A stitched row's
/// own; above the first row the first row's; between two rows interpolated; below the last the
/// larger of the last row's and the body's girth plus clearance; never more than the fabric's.
fn worn_circumferences(
    layout: &PauLayout,
    body: &WaistBody,
    rings: &RingLayout,
    row_ring: &[Option<usize>],
) -> Vec<f64> {
    let fold_height = layout.fold_height_m;
    let last_row_v = layout.rows.last().unwrap().below_fold_m;
    let clearance = 2.0 * std::f64::consts::PI * 0.015;
    rings
        .below_fold_m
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
            c.min(rings.ring_circumference_m[j])
        })
        .collect()
}

/// Adds every ring's points to `cloth`, pleated on its ellipse of the `worn` circumference
/// moved out along its normals by the ring's `stack` offset (m; so the points of a layer stand
/// that far outside those of the innermost layer, column by column, and their pleats nest in
/// its pleats), each of its ring's mass (`masses`, kg); returns their fabric coordinates (cm).
/// (Built instead on an ellipse of the grown circumference, its points were the innermost's
/// scaled out from the centre: on the default pa'u's oval waist an outer layer's pleat walls
/// then stood as close as 3 mm to the inner one's and crossed them, 1,530 triangle pairs
/// between three layers before the drape.)
fn place_points(
    cloth: &mut Cloth,
    rings: &RingLayout,
    masses: &[f64],
    (worn, stack): (&[f64], &[f64]),
    body: &WaistBody,
    fold_height: f64,
) -> Vec<[f64; 2]> {
    let n = rings.columns;
    let hem_v = rings.hem_m();
    let mut uvs = Vec::with_capacity(rings.point_count());
    for (j, &v) in rings.below_fold_m.iter().enumerate() {
        let y = fold_height - v;
        let ellipse = body.ring(y, worn[j]);
        let ts = ellipse.equal_arc_parameters(n);
        let du = rings.ring_circumference_m[j] / n as f64;
        let chord = (worn[j] + std::f64::consts::TAU * stack[j]) / n as f64;
        // Pleat depth: a zigzag whose inner points lie on the ring and whose outer points stand
        // `2 amp` out along its normal has segments of the flat fabric's length `du` when
        // `(2 amp)² = du² − chord²`. Stitched rows are pleated too (the fabric is gathered onto the
        // elastic, not shrunk), so rows and the rings between them start at rest length.
        let amp = 0.5 * (du * du - chord * chord).max(0.0).sqrt();
        for (i, &t) in ts.iter().enumerate() {
            let out = stack[j] + if i % 2 == 0 { 2.0 * amp } else { 0.0 };
            let p = ellipse.point(t) + ellipse.normal(t) * out;
            cloth.add_point(p, masses[j]);
            uvs.push([i as f64 * du / CM, (hem_v - v) / CM]);
        }
    }
    uvs
}

/// Attaches the stitched rows' points in `cloth` and returns the rows, their targets where the
/// points are (hips-local); `(worn, stack)` are each ring's worn circumference and stack
/// offset (m).
fn attach_rows(
    cloth: &mut Cloth,
    rings: &RingLayout,
    row_ring: &[Option<usize>],
    layout: &PauLayout,
    body: &WaistBody,
    (worn, stack): (&[f64], &[f64]),
) -> Vec<RowRing> {
    let mut rows = Vec::new();
    for (j, r) in row_ring.iter().enumerate() {
        if let Some(r) = *r {
            let rl = &layout.rows[r];
            let points: Vec<u32> = (0..rings.columns).map(|i| rings.index(i, j)).collect();
            for &p in &points {
                cloth.attach(p);
            }
            let local_targets = points
                .iter()
                .map(|&p| cloth.positions()[p as usize] - body.hips_origin)
                .collect();
            rows.push(RowRing {
                row: rl.index,
                mesh_ring: j,
                elastic: rl.elastic,
                ellipse: body.ring(layout.fold_height_m - rings.below_fold_m[j], worn[j]),
                points,
                local_targets,
                stack_offset_m: stack[j],
            });
        }
    }
    rows
}

/// The triangles over the simulation points, two a cell, counter-clockwise seen from outside
/// the skirt; and whether the cells' natural order (column, then ring) already faces outward.
fn outward_triangles(cloth: &Cloth, rings: &RingLayout) -> (Vec<[u32; 3]>, bool) {
    let (n, nr) = (rings.columns, rings.ring_count());
    let id = |i: usize, j: usize| rings.index(i, j);
    let pos = cloth.positions();
    let outward = {
        let (a, b, c) = (
            pos[id(0, 0) as usize],
            pos[id(1, 0) as usize],
            pos[id(0, 1) as usize],
        );
        let nrm = (b - a).cross(c - a);
        let radial = DVec3::new(a.x, 0.0, a.z);
        nrm.dot(radial) > 0.0
    };
    let mut triangles = Vec::with_capacity(2 * n * (nr - 1));
    for j in 0..nr - 1 {
        for i in 0..n {
            let quad = [id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)];
            push_quad(&mut triangles, quad, outward);
        }
    }
    (triangles, outward)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{FabricPreset, HemTier};
    use cloth_core::Spring;
    use glam::DMat4;

    /// The default pa'u, and a three-layer one with a top ruffle and a hem tier (rings whose
    /// fabric circumference and layers vary down the skirt).
    fn designs() -> Vec<PauDesign> {
        let tiered = PauDesign {
            layers: 3,
            top_ruffle_m: Some(0.05),
            hem_tiers: vec![HemTier {
                depth_m: 0.12,
                fullness: 1.5,
            }],
            ..PauDesign::default()
        };
        vec![PauDesign::default(), tiered]
    }

    /// Every preset and a maker's own fabric unlike any of them.
    fn fabrics() -> Vec<Fabric> {
        let mut fabrics: Vec<Fabric> = FabricPreset::ALL.into_iter().map(Fabric::preset).collect();
        fabrics.push(Fabric {
            name: "heavy felt".into(),
            preset: FabricPreset::Custom,
            areal_density_kg_m2: 0.42,
            stretch_n_per_m: 3_300.0,
            shear_n_per_m: 95.0,
            bending_n_m: 4.0e-5,
            damping_s: 7.0e-5,
            friction: 0.9,
            thickness_m: 1.5e-3,
        });
        fabrics
    }

    fn bits(xs: &[f64]) -> Vec<u64> {
        xs.iter().map(|x| x.to_bits()).collect()
    }

    fn spring_bits(s: &[Spring]) -> Vec<(u32, u32, u64, u64, u64)> {
        s.iter()
            .map(|s| {
                let (r, k, c) = (s.rest_length, s.stiffness, s.damping);
                (s.a, s.b, r.to_bits(), k.to_bits(), c.to_bits())
            })
            .collect()
    }

    /// The mesh but its cloth: rings, rows, UVs, triangles and render mesh.
    fn without_cloth(m: &SkirtMesh) -> SkirtMesh {
        SkirtMesh {
            cloth: Cloth::new(),
            ..m.clone()
        }
    }

    fn build(d: &PauDesign, f: &Fabric) -> SkirtMesh {
        let res = MeshResolution {
            spacing_m: 0.04,
            render_subdivisions: 1,
        };
        build_cloth(d, f, &WaistBody::default(), res).unwrap()
    }

    #[test]
    fn free_structural_springs_are_the_hanging_fabrics_rings_and_columns() {
        for d in designs() {
            let m = build(&d, &Fabric::poly_cotton_broadcloth());
            let sel = m.free_structural_springs();
            // one layer's rings (every layer of these designs is alike, but that the elastic
            // lies in the innermost layer's casings only)
            let bare = |r: &RingLayout| r.clone().without_elastic();
            assert!(m.layers.iter().all(|l| bare(&l.rings) == bare(&m.rings)));
            let layers = m.layers.len();
            let below = m.rows.iter().map(|r| r.mesh_ring).max().unwrap() + 1;
            let hanging = m.ring_count() - below;
            assert!(hanging > 5, "{hanging} rings below the waistband");
            // tubes: every hanging ring closes on itself, every pair of them is joined
            assert_eq!(sel.horizontal.len(), layers * m.columns * hanging);
            assert_eq!(sel.vertical.len(), layers * m.columns * (hanging - 1));
            let ring = |i: u32| (i as usize % m.rings.point_count()) / m.columns;
            for &k in &sel.vertical {
                let s = m.cloth.springs()[k as usize];
                assert_eq!(s.a as usize % m.columns, s.b as usize % m.columns);
                assert_eq!(ring(s.a).abs_diff(ring(s.b)), 1);
                assert!(ring(s.a).min(ring(s.b)) >= below);
            }
            for &k in &sel.horizontal {
                let s = m.cloth.springs()[k as usize];
                assert_eq!(ring(s.a), ring(s.b));
                assert!(ring(s.a) >= below);
                assert_eq!(
                    m.cloth.spring_kinds()[k as usize],
                    cloth_core::SpringKind::Structural
                );
            }
            assert_eq!(sel.all().len(), sel.vertical.len() + sel.horizontal.len());
        }
    }

    #[test]
    fn respring_gives_the_constants_build_cloth_gives_and_keeps_the_motion() {
        for d in designs() {
            let mut m = build(&d, &Fabric::poly_cotton_broadcloth());
            // the skirt has moved since it was built
            for (k, p) in m.cloth.positions_mut().iter_mut().enumerate() {
                *p += DVec3::new(0.001 * k as f64, -0.02, 0.003);
            }
            for (k, v) in m.cloth.velocities_mut().iter_mut().enumerate() {
                *v = DVec3::new(0.1, -0.5 * k as f64, 0.2);
            }
            let hips = DMat4::from_translation(DVec3::new(0.0, 0.05, 0.01));
            let targets: Vec<_> = m.targets(hips).collect();
            for (i, t) in targets {
                m.cloth.set_target(i, t, DVec3::Y);
            }
            for f in fabrics() {
                let before = m.clone();
                m.respring(&f).unwrap();
                let built = build(&d, &f);
                assert_eq!(
                    bits(m.cloth.masses()),
                    bits(built.cloth.masses()),
                    "{}",
                    f.name
                );
                assert_eq!(
                    spring_bits(m.cloth.springs()),
                    spring_bits(built.cloth.springs()),
                    "{}",
                    f.name
                );
                assert_eq!(m.cloth.spring_kinds(), built.cloth.spring_kinds());
                // motion and topology kept
                let c = &before.cloth;
                assert_eq!(m.cloth.positions(), c.positions());
                assert_eq!(m.cloth.velocities(), c.velocities());
                assert_eq!(m.cloth.target_positions(), c.target_positions());
                assert_eq!(m.cloth.target_velocities(), c.target_velocities());
                assert_eq!(m.cloth.states(), c.states());
                assert!(m.cloth.same_topology(c));
                // the rest of the mesh untouched
                assert_eq!(without_cloth(&m), without_cloth(&before));
            }
        }
    }

    #[test]
    fn the_mesh_geometry_does_not_depend_on_the_fabric() {
        // what makes a respring enough: two fabrics unlike in every parameter (thickness and
        // friction too) give the same points, rest lengths, rows and render mesh
        let [a, b] = [Fabric::chiffon(), fabrics().pop().unwrap()];
        for d in designs() {
            let (ma, mb) = (build(&d, &a), build(&d, &b));
            assert_eq!(ma.cloth.positions(), mb.cloth.positions());
            assert!(ma.cloth.same_topology(&mb.cloth));
            let rest = |m: &SkirtMesh| -> Vec<u64> {
                m.cloth
                    .springs()
                    .iter()
                    .map(|s| s.rest_length.to_bits())
                    .collect()
            };
            assert_eq!(rest(&ma), rest(&mb));
            assert_ne!(ma.cloth.masses(), mb.cloth.masses());
            assert_eq!(without_cloth(&ma), without_cloth(&mb));
        }
    }

    #[test]
    fn respring_refuses_an_invalid_fabric_and_a_cloth_not_built_for_the_mesh() {
        let d = PauDesign::default();
        let mut m = build(&d, &d.fabric);
        let before = m.clone();
        let weightless = Fabric {
            areal_density_kg_m2: 0.0,
            ..Fabric::satin()
        };
        match m.respring(&weightless) {
            Err(RespringError::Fabric(e)) => assert_eq!(e.field, "fabric.areal_density_kg_m2"),
            other => panic!("{other:?}"),
        }
        assert_eq!(m, before, "a refused respring leaves the mesh as it was");
        // the cloth taken out of the mesh
        let taken = std::mem::take(&mut m.cloth);
        assert_eq!(
            m.respring(&Fabric::satin()),
            Err(RespringError::PointCount {
                points: 0,
                expected: before.cloth.len()
            })
        );
        // a cloth with the mesh's points but one more spring
        m.cloth = taken;
        let params = cloth_core::SpringParams::new(1.0);
        m.cloth
            .add_spring(0, 2, cloth_core::SpringKind::Bending, params);
        let grown = m.cloth.clone();
        assert_eq!(m.respring(&Fabric::satin()), Err(RespringError::Springs));
        assert_eq!(m.cloth, grown);
    }
}
