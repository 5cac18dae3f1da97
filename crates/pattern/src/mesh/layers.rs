//! Real layers: a design of N layers becomes N sheets of cloth in one [`Cloth`], innermost
//! first, each its own connected component (no point, spring or triangle shared), so the
//! solver's contact, its parallel stepping, a frame cache and an export see one cloth while
//! each layer keeps its own length and fabric.
//!
//! Each sheet is built as a one-layer design ([`PauDesign::layer_designs`]) a stack offset
//! outside the innermost (k × [`layer_gap_m`] for layer k): its pleats nest in
//! those beneath with their walls that far apart. The layers are sewn together at the stitched
//! rows: every layer's row points are attached to targets on the same rows, held the stack
//! offset further out ([`RowRing::stack_offset_m`](super::RowRing::stack_offset_m)).

use super::{MeshResolution, SkirtMesh, build_sheet};
use crate::body::WaistBody;
use crate::design::PauDesign;
use crate::error::DesignError;
use crate::fabric::Fabric;
use cloth_core::{Cloth, PointState, SelfContactSettings};
use glam::DVec3;
use serde::{Deserialize, Serialize};
use std::ops::Range;

/// One layer of a [`SkirtMesh`]: where its parts lie in the mesh's arrays.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MeshLayer {
    /// Its first cloth point; its points follow on, ring after ring, `columns` a ring.
    pub first_point: u32,
    /// Its triangles, a range of [`SkirtMesh::triangles`].
    pub triangles: Range<usize>,
    /// Its render vertices, a range of the render mesh's vertices.
    pub render_vertices: Range<usize>,
    /// Its render triangles, a range of the render mesh's triangles.
    pub render_triangles: Range<usize>,
    /// Its stitched rows, a range of [`SkirtMesh::rows`].
    pub rows: Range<usize>,
    /// Distance of each of its rings below the fold on the flat fabric, m.
    pub ring_below_fold_m: Vec<f64>,
    /// Its rings on the flat fabric (masses and spring constants from a fabric).
    pub rings: super::RingLayout,
    /// Its finished length, waistline to hem, m.
    pub finished_length_m: f64,
    /// The fabric of its own, as simulated (`None`: the design's; a respring to a new design
    /// fabric leaves a layer's own fabric as it is).
    pub own_fabric: Option<Fabric>,
    /// How far its pleat walls stand outside the innermost layer's, m (0 for the innermost).
    pub stack_offset_m: f64,
    /// How far each of its rings was built outside the innermost layer's, m: the stack offset
    /// times the ring's gathering (0 for the innermost). The seat before the drape keeps its
    /// free points that much further out from the capsules ([`SkirtMesh::stack_offsets`]).
    #[serde(default)]
    pub ring_stack_offset_m: Vec<f64>,
}

impl MeshLayer {
    /// Its cloth points, as indices.
    pub fn points(&self) -> Range<usize> {
        let first = self.first_point as usize;
        first..first + self.rings.point_count()
    }

    /// Whether cloth point `i` is one of its points.
    pub fn contains(&self, i: u32) -> bool {
        self.points().contains(&(i as usize))
    }
}

/// The distance kept between the pleat walls of one layer and the next, m: the cloth-cloth
/// contact's default thickness ([`SelfContactSettings`], which is a fabric's thickness and a
/// margin) and 1 mm more, so the layers start just outside each other's contact. It does not
/// depend on the fabric, so neither does the mesh's geometry ([`SkirtMesh::respring`] keeps it).
pub fn layer_gap_m() -> f64 {
    SelfContactSettings::default().thickness + 0.001
}

/// Builds the cloth of `design` in `fabric` on `body` at `resolution`: one sheet for each of
/// its layers, innermost first (see the module doc). `fabric` is the fabric as simulated of
/// every layer without one of its own (a layer's own fabric is taken from the design as it
/// is: pass a design whose layer fabrics are the simulated ones).
pub fn build_cloth(
    design: &PauDesign,
    fabric: &Fabric,
    body: &WaistBody,
    resolution: MeshResolution,
) -> Result<SkirtMesh, DesignError> {
    design.validate(&body.measurements)?;
    let mut sheets = Vec::new();
    let mut stack = 0.0;
    for (k, sheet) in design.layer_designs().iter().enumerate() {
        let own = design.layer_styles.get(k).and_then(|s| s.fabric.clone());
        let layer_fabric = own.clone().unwrap_or_else(|| fabric.clone());
        if k > 0 {
            stack += layer_gap_m();
        }
        let (mut mesh, ring_stack) = build_sheet(sheet, &layer_fabric, body, resolution, stack)?;
        let finished_length_m = sheet.length.resolve(&body.measurements);
        let mut layer = whole_layer(&mesh, finished_length_m, own, stack);
        layer.ring_stack_offset_m = ring_stack;
        mesh.layers = vec![layer];
        sheets.push(mesh);
    }
    Ok(stacked(sheets))
}

/// The one layer of a sheet: all of it.
fn whole_layer(
    mesh: &SkirtMesh,
    finished_length_m: f64,
    own_fabric: Option<Fabric>,
    stack_offset_m: f64,
) -> MeshLayer {
    MeshLayer {
        first_point: 0,
        triangles: 0..mesh.triangles.len(),
        render_vertices: 0..mesh.render.sources.len(),
        render_triangles: 0..mesh.render.triangles.len(),
        rows: 0..mesh.rows.len(),
        ring_below_fold_m: mesh.ring_below_fold_m.clone(),
        rings: mesh.rings.clone(),
        finished_length_m,
        own_fabric,
        stack_offset_m,
        ring_stack_offset_m: vec![0.0; mesh.ring_below_fold_m.len()],
    }
}

impl SkirtMesh {
    /// How far each cloth point's ring was built outside the innermost layer's, m
    /// ([`MeshLayer::ring_stack_offset_m`]; 0 on the innermost layer): what a seat of the
    /// points outside the capsules adds to its clearance so that the layers stay stacked, as
    /// the rows do with [`RowRing::stack_offset_m`](super::RowRing::stack_offset_m).
    pub fn stack_offsets(&self) -> Vec<f64> {
        let mut out = vec![0.0; self.cloth.len()];
        let n = self.columns.max(1);
        for layer in &self.layers {
            let first = layer.first_point as usize;
            for i in layer.points() {
                let ring = (i - first) / n;
                out[i] = layer.ring_stack_offset_m.get(ring).copied().unwrap_or(0.0);
            }
        }
        out
    }
}

/// Scratch of [`bridge_dips`], kept between frames so that it allocates nothing once its
/// buffers have grown.
#[derive(Clone, Debug, Default)]
pub(super) struct HullScratch {
    /// The inner points (by their index among the odd columns) in the hull's sweep order.
    order: Vec<usize>,
    /// The hull's chain of inner points as it is built.
    chain: Vec<usize>,
    /// Per inner point, whether it is a corner of the hull.
    corner: Vec<bool>,
    /// Per column, its move out to the hull (horizontal, m).
    shift: Vec<DVec3>,
}

/// Moves a seated row of the innermost layer of a skirt of several layers (`ring`, world
/// positions in column order, inner points at the odd columns; `up` the hips' up) out to the
/// convex hull of its inner points in the horizontal plane, as an elastic in tension bridges a
/// dip between the capsules (between the thighs) instead of following it: each inner point
/// inside the hull straight out to the hull's edge across the dip, each outer point by the
/// mean of its two inner neighbours' moves (the caller pleats the row again). The outer layers
/// are stacked on this row along its normals (`stack_ring` in `seat.rs`); over a dip they
/// closed in: on the default with three layers the outermost's pleat tips stand its offset
/// (31 mm) and a pleat's depth (24 mm) out, as far as the dip's curvature radius (55–60 mm),
/// and its seated rows folded (10 crossing triangle pairs within it). A row that is convex
/// does not move.
pub(super) fn bridge_dips(ring: &mut [DVec3], up: DVec3, scratch: &mut HullScratch) {
    hull_shifts(ring, up, scratch);
    for (p, d) in ring.iter_mut().zip(&scratch.shift) {
        *p += *d;
    }
}

/// Fills `scratch.shift` with each column's horizontal move (`up` the vertical) from `ring`
/// (an even number of points, inner points at the odd columns) out to the convex hull of its
/// inner points: an inner point inside the hull straight out to the hull's edge between the two
/// corners either side of it in column order, an outer point by the mean of its two inner
/// neighbours' moves; a corner does not move (every point, when the inner points are convex).
fn hull_shifts(ring: &[DVec3], up: DVec3, scratch: &mut HullScratch) {
    let n = ring.len();
    let m = n / 2;
    let HullScratch {
        order,
        chain,
        corner,
        shift,
    } = scratch;
    shift.clear();
    shift.resize(n, DVec3::ZERO);
    if m < 3 {
        return;
    }
    let flat = |v: DVec3| v - up * up.dot(v);
    let inner = |j: usize| ring[2 * j + 1];
    let e1 = flat(inner(0) - inner(m / 2)).normalize_or_zero();
    let e2 = up.cross(e1);
    let uv = |j: usize| (e1.dot(inner(j)), e2.dot(inner(j)));
    // Andrew's monotone chain: the lower hull left to right, then the upper back, collinear
    // points left out
    order.clear();
    order.extend(0..m);
    order.sort_unstable_by(|&a, &b| {
        let (pa, pb) = (uv(a), uv(b));
        pa.0.total_cmp(&pb.0).then(pa.1.total_cmp(&pb.1))
    });
    let turn = |o: usize, a: usize, b: usize| {
        let (po, pa, pb) = (uv(o), uv(a), uv(b));
        (pa.0 - po.0) * (pb.1 - po.1) - (pa.1 - po.1) * (pb.0 - po.0)
    };
    chain.clear();
    for pass in 0..2 {
        let base = chain.len();
        for k in 0..m {
            let j = if pass == 0 {
                order[k]
            } else {
                order[m - 1 - k]
            };
            while chain.len() >= base + 2
                && turn(chain[chain.len() - 2], chain[chain.len() - 1], j) <= 0.0
            {
                chain.pop();
            }
            chain.push(j);
        }
        // the last point of a half is the first of the other
        chain.pop();
    }
    corner.clear();
    corner.resize(m, false);
    for &j in chain.iter() {
        corner[j] = true;
    }
    let Some(first) = corner.iter().position(|&c| c) else {
        return;
    };
    // walk the inner points in column order from a corner, moving each run between two
    // corners out to the edge that joins them
    let mut a = first;
    for step in 1..=m {
        let b = (first + step) % m;
        if !corner[b] {
            continue;
        }
        let (pa, pb) = (inner(a), inner(b));
        let d = flat(pb - pa).normalize_or_zero();
        let mut j = (a + 1) % m;
        while j != b {
            let w = flat(pa - inner(j));
            shift[2 * j + 1] = w - d * w.dot(d);
            j = (j + 1) % m;
        }
        a = b;
    }
    for i in (0..n).step_by(2) {
        shift[i] = (shift[(i + n - 1) % n] + shift[i + 1]) * 0.5;
    }
}

/// The sheets (one layer each, innermost first) as one mesh: their points, springs,
/// triangles, render meshes and rows one after the other, indices moved on; the grid fields
/// are the innermost sheet's. One sheet is returned as it is.
fn stacked(mut sheets: Vec<SkirtMesh>) -> SkirtMesh {
    if sheets.len() == 1 {
        return sheets.pop().expect("one sheet");
    }
    let first = &sheets[0];
    let mut out = SkirtMesh {
        cloth: Cloth::new(),
        columns: first.columns,
        ring_below_fold_m: first.ring_below_fold_m.clone(),
        uvs_cm: Vec::new(),
        triangles: Vec::new(),
        render: super::RenderMesh {
            uvs_cm: Vec::new(),
            triangles: Vec::new(),
            sources: Vec::new(),
        },
        rows: Vec::new(),
        hips_origin: first.hips_origin,
        rings: first.rings.clone(),
        layers: Vec::new(),
    };
    for sheet in sheets {
        let p0 = out.cloth.len() as u32;
        let (t0, rv0, rt0, r0) = (
            out.triangles.len(),
            out.render.sources.len() as u32,
            out.render.triangles.len(),
            out.rows.len(),
        );
        let c = &sheet.cloth;
        for (&x, &m) in c.positions().iter().zip(c.masses()) {
            out.cloth.add_point(x, m);
        }
        for (i, state) in c.states().iter().enumerate() {
            match state {
                PointState::Free => {}
                PointState::Pinned => out.cloth.pin(p0 + i as u32),
                PointState::Attached => out.cloth.attach(p0 + i as u32),
            }
        }
        for (s, &kind) in c.springs().iter().zip(c.spring_kinds()) {
            let params = cloth_core::SpringParams {
                stiffness: s.stiffness,
                damping: s.damping,
            };
            out.cloth
                .add_spring_with_rest(s.a + p0, s.b + p0, kind, params, s.rest_length);
        }
        out.uvs_cm.extend_from_slice(&sheet.uvs_cm);
        out.triangles
            .extend(sheet.triangles.iter().map(|t| t.map(|i| i + p0)));
        out.render.uvs_cm.extend_from_slice(&sheet.render.uvs_cm);
        out.render
            .triangles
            .extend(sheet.render.triangles.iter().map(|t| t.map(|i| i + rv0)));
        out.render.sources.extend(
            sheet
                .render
                .sources
                .iter()
                .map(|s| s.map(|(i, w)| (i + p0, w))),
        );
        out.rows.extend(sheet.rows.into_iter().map(|mut r| {
            r.points.iter_mut().for_each(|i| *i += p0);
            r
        }));
        let mut layer = sheet
            .layers
            .into_iter()
            .next()
            .expect("a sheet has its layer");
        layer.first_point = p0;
        layer.triangles = t0..out.triangles.len();
        layer.render_vertices = rv0 as usize..out.render.sources.len();
        layer.render_triangles = rt0..out.render.triangles.len();
        layer.rows = r0..out.rows.len();
        out.layers.push(layer);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::FinishedLength;
    use crate::design::LayerStyle;

    fn res() -> MeshResolution {
        MeshResolution {
            spacing_m: 0.04,
            render_subdivisions: 1,
        }
    }

    /// The connected components of the triangles' points (union-find), as a label a point.
    fn components(n: usize, triangles: &[[u32; 3]]) -> Vec<usize> {
        let mut parent: Vec<usize> = (0..n).collect();
        fn root(p: &mut [usize], mut i: usize) -> usize {
            while p[i] != i {
                p[i] = p[p[i]];
                i = p[i];
            }
            i
        }
        for t in triangles {
            for e in [(t[0], t[1]), (t[1], t[2])] {
                let (a, b) = (
                    root(&mut parent, e.0 as usize),
                    root(&mut parent, e.1 as usize),
                );
                parent[a] = b;
            }
        }
        (0..n).map(|i| root(&mut parent, i)).collect()
    }

    #[test]
    fn three_layers_are_three_components_of_their_own_lengths_stacked_outward() {
        let body = WaistBody::default();
        let d = PauDesign {
            layers: 3,
            layer_styles: vec![
                LayerStyle::default(),
                LayerStyle {
                    length: Some(FinishedLength::Custom(0.55)),
                    fabric: Some(Fabric::chiffon()),
                    print: None,
                },
                LayerStyle {
                    length: Some(FinishedLength::Custom(0.40)),
                    ..LayerStyle::default()
                },
            ],
            ..PauDesign::default()
        };
        let m = build_cloth(&d, &d.fabric, &body, res()).unwrap();
        assert_eq!(m.layers.len(), 3);
        let labels = components(m.cloth.len(), &m.triangles);
        let mut seen = Vec::new();
        for (k, layer) in m.layers.iter().enumerate() {
            // one component a layer, none shared
            let label = labels[layer.first_point as usize];
            assert!(layer.points().all(|i| labels[i] == label), "layer {k}");
            assert!(!seen.contains(&label), "layer {k} shares a component");
            seen.push(label);
            for t in &m.triangles[layer.triangles.clone()] {
                assert!(t.iter().all(|&i| layer.contains(i)), "layer {k}: {t:?}");
            }
            for r in &m.rows[layer.rows.clone()] {
                assert!(r.points.iter().all(|&i| layer.contains(i)));
                // a gathered row stands out its gathers × the layer's stack offset
                if k == 0 {
                    assert_eq!(r.stack_offset_m, 0.0);
                } else {
                    assert!(r.stack_offset_m > 2.0 * layer.stack_offset_m, "{r:?}");
                }
            }
            for s in &m.render.sources[layer.render_vertices.clone()] {
                assert!(s.iter().all(|&(i, _)| layer.contains(i)));
            }
        }
        assert_eq!(m.layers.last().unwrap().points().end, m.cloth.len());
        assert_eq!(m.layers[2].triangles.end, m.triangles.len());
        for s in m.cloth.springs() {
            let k = m.layers.iter().position(|l| l.contains(s.a)).unwrap();
            assert!(m.layers[k].contains(s.b), "a spring joins two layers");
        }
        // lengths: the design's, then 0.55 and 0.40 m; each hem is its layer's lowest ring
        let inner = d.length.resolve(&body.measurements);
        let want = [inner, 0.55, 0.40];
        for (layer, w) in m.layers.iter().zip(want) {
            assert!((layer.finished_length_m - w).abs() < 1e-12);
            let hem = layer.points().end - m.columns;
            let fold = layer.points().start;
            let (hem_y, fold_y) = (m.cloth.positions()[hem].y, m.cloth.positions()[fold].y);
            assert!(fold_y - hem_y > w, "{fold_y} - {hem_y} vs {w}");
        }
        assert!(m.layers[0].own_fabric.is_none());
        assert_eq!(m.layers[1].own_fabric, Some(Fabric::chiffon()));
        // stacked outward: each layer's first row further out than the one beneath
        let radius = |layer: &MeshLayer| {
            let r = &m.rows[layer.rows.start];
            r.points
                .iter()
                .map(|&i| {
                    let p = m.cloth.positions()[i as usize] - m.hips_origin;
                    (p.x * p.x + p.z * p.z).sqrt()
                })
                .sum::<f64>()
                / r.points.len() as f64
        };
        let gap = layer_gap_m();
        assert!(radius(&m.layers[1]) > radius(&m.layers[0]) + gap);
        assert!(radius(&m.layers[2]) > radius(&m.layers[1]) + gap);
        assert!(m.layers[1].stack_offset_m > 0.0);
        assert!(m.layers[2].stack_offset_m > m.layers[1].stack_offset_m);
        // every point of an outer layer is seated at least its layer's offset further out
        let offsets = m.stack_offsets();
        for layer in &m.layers {
            assert_eq!(
                layer.ring_stack_offset_m.len(),
                layer.ring_below_fold_m.len()
            );
            for i in layer.points() {
                assert!(offsets[i] >= layer.stack_offset_m - 1e-12, "point {i}");
                assert!(layer.stack_offset_m > 0.0 || offsets[i] == 0.0, "point {i}");
            }
        }
        // a respring gives every layer the constants build_cloth gives it
        let mut again = m.clone();
        again.respring(&Fabric::satin()).unwrap();
        let satin = build_cloth(&d, &Fabric::satin(), &body, res()).unwrap();
        assert_eq!(again.cloth.masses(), satin.cloth.masses());
        assert_eq!(again.cloth.springs(), satin.cloth.springs());
        // free structural springs: every layer's hanging fabric
        let sel = m.free_structural_springs();
        let hanging: usize = m
            .layers
            .iter()
            .map(|l| {
                let below = m.rows[l.rows.clone()]
                    .iter()
                    .map(|r| r.mesh_ring)
                    .max()
                    .unwrap()
                    + 1;
                l.ring_below_fold_m.len() - below
            })
            .sum();
        assert_eq!(sel.horizontal.len(), m.columns * hanging);
    }

    #[test]
    fn three_layers_of_the_default_are_built_without_crossing_each_other() {
        // the layers' points stand out along the innermost's ring normals, column by column:
        // on the default pa'u's oval rings, built on ellipses of their own grown circumference
        // (scaled out from the centre), they crossed in 1,530 triangle pairs
        let body = WaistBody::default();
        let d = PauDesign {
            layers: 3,
            ..PauDesign::default()
        };
        let m = build_cloth(&d, &d.fabric, &body, MeshResolution::default()).unwrap();
        let n = cloth_core::SelfIntersections::new().count(m.cloth.positions(), &m.triangles);
        assert_eq!(n, 0, "crossing triangle pairs as built");
    }

    /// Two thighs side by side below the hips at `o`, fatter than the rows' rings there: a row
    /// seated on them dips in between, front and back, as on the default avatar.
    fn thighs(o: DVec3) -> [cloth_core::Capsule; 2] {
        [-1.0, 1.0].map(|s: f64| {
            let top = o + DVec3::new(s * 0.11, 0.1, 0.0);
            cloth_core::Capsule::new(top, top - DVec3::Y * 0.5, 0.15)
        })
    }

    /// How far the row's inner points (odd columns) dip in, m: the largest distance of an inner
    /// point inside the chord of its two inner neighbours in the horizontal plane (0 or less
    /// on a convex row).
    fn deepest_dip(m: &SkirtMesh, row: &super::super::RowRing) -> f64 {
        let flat = |i: u32| {
            let p = m.cloth.positions()[i as usize];
            DVec3::new(p.x, 0.0, p.z)
        };
        let inner: Vec<DVec3> = row
            .points
            .iter()
            .skip(1)
            .step_by(2)
            .map(|&i| flat(i))
            .collect();
        let k = inner.len();
        let centre = inner.iter().copied().sum::<DVec3>() / k as f64;
        (0..k)
            .map(|j| {
                let (a, p, b) = (inner[(j + k - 1) % k], inner[j], inner[(j + 1) % k]);
                let mut out = (b - a).cross(DVec3::Y).normalize();
                if out.dot(a - centre) < 0.0 {
                    out = -out;
                }
                -(p - a).dot(out)
            })
            .fold(f64::NEG_INFINITY, f64::max)
    }

    #[test]
    fn over_a_dip_between_the_thighs_three_layers_are_seated_on_the_hull_without_crossing() {
        let body = WaistBody::default();
        let o = body.hips_origin;
        let hips = glam::DMat4::from_translation(o);
        let seat = |layers: u32| {
            let d = PauDesign {
                layers,
                ..PauDesign::default()
            };
            let mut m = build_cloth(&d, &d.fabric, &body, MeshResolution::default()).unwrap();
            m.seat_rows(&thighs(o), hips, 0.006);
            m
        };
        // one layer follows the thighs: its lowest row dips in between them
        let one = seat(1);
        let dips: Vec<f64> = one.rows.iter().map(|r| deepest_dip(&one, r)).collect();
        println!("one layer, the rows' deepest dips: {dips:?} m");
        assert!(dips.iter().any(|&d| d > 5e-4), "{dips:?}");
        // three layers: the innermost's rows bridge the dip (convex), and no triangle pair of
        // the three crosses
        let three = seat(3);
        for r in &three.rows[three.layers[0].rows.clone()] {
            let dip = deepest_dip(&three, r);
            assert!(dip < 1e-9, "row {} dips {dip} m", r.row);
        }
        let n =
            cloth_core::SelfIntersections::new().count(three.cloth.positions(), &three.triangles);
        assert_eq!(n, 0, "crossing triangle pairs after the seat");
    }

    #[test]
    fn one_layer_is_the_sheet_as_built() {
        let body = WaistBody::default();
        let d = PauDesign::default();
        let m = build_cloth(&d, &d.fabric, &body, res()).unwrap();
        let (sheet, stack) = build_sheet(&d, &d.fabric, &body, res(), 0.0).unwrap();
        assert!(stack.iter().all(|&s| s == 0.0));
        assert_eq!(m.cloth, sheet.cloth);
        assert_eq!(m.triangles, sheet.triangles);
        assert_eq!(m.layers.len(), 1);
        assert_eq!(m.layers[0].points(), 0..m.cloth.len());
        assert!(m.rows.iter().all(|r| r.stack_offset_m == 0.0));
    }

    #[test]
    fn an_outer_layer_longer_than_the_one_beneath_is_refused() {
        let d = PauDesign {
            layers: 2,
            layer_styles: vec![
                LayerStyle {
                    length: Some(FinishedLength::Custom(0.5)),
                    ..LayerStyle::default()
                },
                LayerStyle {
                    length: Some(FinishedLength::Custom(0.6)),
                    ..LayerStyle::default()
                },
            ],
            ..PauDesign::default()
        };
        let e = build_cloth(&d, &d.fabric, &WaistBody::default(), res()).unwrap_err();
        assert_eq!(e.field, "layer_styles[1].length", "{e}");
        let six = PauDesign {
            layers: 6,
            ..PauDesign::default()
        };
        let e = build_cloth(&six, &six.fabric, &WaistBody::default(), res()).unwrap_err();
        assert_eq!(e.field, "layers", "{e}");
    }
}
