//! The stitched rows on the body: each frame their targets follow the hips and are seated
//! outside the capsules, keeping their pleats.

use super::layers::{HullScratch, bridge_dips};
use super::{RowRing, SkirtMesh};
use cloth_core::{Capsule, Cloth};
use glam::{DMat4, DVec3};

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
    /// seated outside the capsules with its pleats carried out whole, at the frame's start and
    /// at its end (`ends = [(hips, capsules) at the start, at the end]`, `frame_dt` seconds
    /// apart); a target's velocity is the finite difference. With no capsules the targets
    /// simply follow the hips. The rows are elastic bands on the body: when a thigh swings out
    /// under a row held by the hips, the row goes round it instead of through it, as the free
    /// fabric next to it does. `clearance` (m) is the distance kept from a capsule's surface
    /// (the contact margin and a little more).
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
            seat,
            seated_for,
        } = scratch;
        if !reuse {
            self.seated_rows(hips_a, caps_a, clearance, end, seat, !caps_a.is_empty());
        }
        std::mem::swap(start, end);
        self.seated_rows(hips_b, caps_b, clearance, end, seat, !caps_b.is_empty());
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

    /// Every row's points, row after row, following `hips` and seated on `capsules` into
    /// `out` (`scratch` holds the pushes and the hull): each row outside the capsules with its pleats carried out
    /// whole ([`seat_ring`]), then (when `repleat`; [`SkirtMesh::set_targets`] asks it only
    /// with capsules, so that without them the targets simply follow the hips) pleated again to its layer's fabric length
    /// ([`repleat_ring`]), hung at the fabric's distance below the row above it on its layer
    /// ([`hang_ring`]) and seated once more (twice over: the second seating moves a few points
    /// again, the second round takes most of that out). With several layers the innermost's
    /// rows are moved out to their convex hull before each re-pleat ([`bridge_dips`]), so
    /// that the outer layers stacked on them do not fold over a dip; one layer's rows follow
    /// the capsules as before.
    ///
    /// Seating alone moves the rows out by different amounts (a row over the hips' bulge more
    /// than the one above it) and widens them: the fabric between two rows would be held longer
    /// than it is (on the default pa'u the springs between a pair of rows 17 % on average,
    /// from a free ring to the next row 35 %) and the springs along a row up to 8 %. Pleated
    /// and hung, the fabric in the casing lies in pleats at its own length and only the
    /// elastic is stretched (to the row's worn circumference on the body).
    fn seated_rows(
        &self,
        hips: DMat4,
        capsules: &[Capsule],
        clearance: f64,
        out: &mut Vec<DVec3>,
        scratch: &mut SeatScratch,
        repleat: bool,
    ) {
        let SeatScratch { push, hull } = scratch;
        out.clear();
        let columns = self.columns;
        // the row above on the same layer: (its first point in `out`, its ring's distance
        // below the fold, m)
        let mut above: Option<(usize, f64)> = None;
        for (r, row) in self.rows.iter().enumerate() {
            let from = out.len();
            if let Some(inner) = self.innermost_row(r) {
                // an outer layer's row: the innermost's as seated, moved out along its normals
                let at = self.rows[..inner].iter().map(|r| r.points.len()).sum();
                let up = hips.transform_vector3(DVec3::Y);
                stack_ring(out, at, columns, up, row.stack_offset_m);
                continue;
            }
            out.extend(row.local_targets.iter().map(|l| hips.transform_point3(*l)));
            push.resize(row.points.len(), DVec3::ZERO);
            let clear = clearance + row.stack_offset_m;
            seat_ring(&mut out[from..], push, capsules, clear);
            let layer = self.layers.iter().find(|l| l.rows.contains(&r));
            let Some(rings) = layer.map(|l| &l.rings) else {
                continue;
            };
            if layer.is_some_and(|l| l.rows.start == r) {
                above = None;
            }
            let v = rings.below_fold_m[row.mesh_ring];
            let du = rings.ring_circumference_m[row.mesh_ring] / columns as f64;
            if repleat && row.points.len() == columns && columns % 2 == 0 {
                let (done, ring) = out.split_at_mut(from);
                let bridge = self.layers.len() > 1;
                for _ in 0..2 {
                    if bridge {
                        bridge_dips(ring, hips.transform_vector3(DVec3::Y), hull);
                    }
                    repleat_ring(ring, du);
                    if let Some((prev, prev_v)) = above {
                        hang_ring(ring, &done[prev..prev + columns], v - prev_v);
                    }
                    seat_ring(ring, push, capsules, clear);
                }
            }
            above = Some((from, v));
        }
    }

    /// For row `r` of an outer layer, the index in [`SkirtMesh::rows`] of the same stitched
    /// row of the innermost layer, when both have a point in every column (else `None`: the
    /// row is seated on its own).
    fn innermost_row(&self, r: usize) -> Option<usize> {
        let inner = self.layers.first()?;
        if inner.rows.contains(&r) || !self.layers.iter().any(|l| l.rows.contains(&r)) {
            return None;
        }
        let row = &self.rows[r];
        let columns = self.columns;
        if row.points.len() != columns || columns % 2 != 0 || columns < 4 {
            return None;
        }
        inner
            .rows
            .clone()
            .find(|&k| self.rows[k].row == row.row && self.rows[k].points.len() == columns)
    }

    /// Seats the stitched rows on the capsules of the pose the skirt is built on (`hips`, as in
    /// [`SkirtMesh::set_targets`]), as `set_targets` seats them, in the cloth (position and
    /// target) and in the rows' hips-local targets.
    ///
    /// The rows' rings come from measured girths, an avatar's capsules from its bones and mesh;
    /// where a capsule bulges past a ring (on the default avatar by up to 2 cm at the hips), a
    /// row held inside it left the free ring next to it pressed out onto the capsule, pulling
    /// the short springs between them.
    pub fn seat_rows(&mut self, capsules: &[Capsule], hips: DMat4, clearance: f64) {
        let to_local = hips.inverse();
        let (mut seated, mut scratch) = (Vec::new(), SeatScratch::default());
        self.seated_rows(hips, capsules, clearance, &mut seated, &mut scratch, true);
        for (row, w) in self.rows.iter_mut().zip(seated.chunks(self.columns.max(1))) {
            for ((&i, local), w) in row.points.iter().zip(row.local_targets.iter_mut()).zip(w) {
                *local = to_local.transform_point3(*w);
                self.cloth.place(i, *w);
            }
        }
        self.seat_free_waistband(&seated, &mut scratch.push, capsules, clearance);
    }

    /// Whether each cloth point is in a waistband, on or above its layer's last stitched row
    /// (the points [`SkirtMesh::seat_rows`] places: the rows and the free rings among them).
    pub fn waistband_points(&self) -> Vec<bool> {
        let mut out = vec![false; self.cloth.len()];
        let n = self.columns.max(1);
        for layer in &self.layers {
            let Some(last) = self.rows[layer.rows.clone()]
                .iter()
                .map(|r| r.mesh_ring)
                .max()
            else {
                continue;
            };
            let first = layer.first_point as usize;
            for i in layer.points() {
                out[i] = (i - first) / n <= last;
            }
        }
        out
    }

    /// Places the free rings of each layer's waistband from its seated rows (`seated`, world
    /// positions, row after row as [`SkirtMesh::seated_rows`] gives them): a ring above the
    /// first row (the fold's edge) that row moved straight up by the fabric between them, a
    /// ring between two rows the blend of the two by its place on the fabric, pleated again to
    /// its fabric length; each then seated outside the capsules as the rows are. Pushed out one
    /// by one instead, the fold's edge above a row seated 2 cm out crumpled into itself (the
    /// default skirt crossed itself there in every frame with cloth-cloth contact on).
    fn seat_free_waistband(
        &mut self,
        seated: &[DVec3],
        push: &mut Vec<DVec3>,
        capsules: &[Capsule],
        clearance: f64,
    ) {
        let n = self.columns;
        if n == 0 || n % 2 != 0 || seated.len() != n * self.rows.len() {
            return;
        }
        let mut ring = vec![DVec3::ZERO; n];
        push.resize(n, DVec3::ZERO);
        for layer in &self.layers {
            let rows = &self.rows[layer.rows.clone()];
            let Some(first) = rows.first() else {
                continue;
            };
            let rings = &layer.rings;
            let v = |j: usize| rings.below_fold_m[j];
            let at = |k: usize| &seated[(layer.rows.start + k) * n..(layer.rows.start + k + 1) * n];
            let clear = clearance + first.stack_offset_m;
            let last = rows.last().map_or(0, |r| r.mesh_ring);
            for j in 0..last {
                if rows.iter().any(|r| r.mesh_ring == j) {
                    continue;
                }
                match rows.iter().position(|r| r.mesh_ring > j) {
                    Some(0) => {
                        let up = DVec3::Y * (v(first.mesh_ring) - v(j));
                        for (p, q) in ring.iter_mut().zip(at(0)) {
                            *p = *q + up;
                        }
                    }
                    Some(b) => {
                        let (ja, jb) = (rows[b - 1].mesh_ring, rows[b].mesh_ring);
                        let t = (v(j) - v(ja)) / (v(jb) - v(ja));
                        for ((p, a), c) in ring.iter_mut().zip(at(b - 1)).zip(at(b)) {
                            *p = a.lerp(*c, t);
                        }
                        repleat_ring(&mut ring, rings.ring_circumference_m[j] / n as f64);
                    }
                    None => continue,
                }
                seat_ring(&mut ring, push, capsules, clear);
                let x = self.cloth.positions_mut();
                for (i, p) in ring.iter().enumerate() {
                    x[layer.first_point as usize + j * n + i] = *p;
                }
            }
        }
    }
}

/// Appends to `out` the ring of `columns` points at `out[at..at + columns]` (a seated row of
/// the innermost layer, world positions in column order) moved out by `offset` (m) along its
/// horizontal normals (`up` the hips' up): each point along the normal of the curve through its
/// neighbours, so the outer layer's pleats stand nested in the innermost's with their walls the
/// layer gap apart, as the layers are built. (Seated, re-pleated and hung on their own, an
/// outer layer's rows crossed the innermost's where the capsules bulge past the cut: 92
/// triangle pairs on the default pa'u with three layers before the drape.)
fn stack_ring(out: &mut Vec<DVec3>, at: usize, columns: usize, up: DVec3, offset: f64) {
    let n = columns;
    let centre = out[at..at + n].iter().copied().sum::<DVec3>() / n.max(1) as f64;
    for i in 0..n {
        let p = |k: usize| out[at + k % n];
        // the neighbours on the curve of the inner points (odd columns) through this column
        let (a, b) = if i % 2 == 0 {
            (p(i + n - 1), p(i + 1))
        } else {
            (p(i + n - 2), p(i + 2))
        };
        let mut normal = (b - a).cross(up).normalize_or_zero();
        if normal.dot(p(i) - centre) < 0.0 {
            normal = -normal;
        }
        let q = p(i) + normal * offset;
        out.push(q);
    }
}

/// Pleats a seated row (`ring`, world positions in column order, an even number) again to the
/// fabric's length `du` (m) between columns: each outer point (even column) is put a depth out
/// from the middle of its two inner neighbours, along the direction it stood out in, so that its
/// two segments are `du` long (or as long as they can be when the inner points are more than
/// `2 du` apart). The inner points stay where they are.
fn repleat_ring(ring: &mut [DVec3], du: f64) {
    let n = ring.len();
    for i in (0..n).step_by(2) {
        let (a, b) = (ring[(i + n - 1) % n], ring[(i + 1) % n]);
        let mid = (a + b) * 0.5;
        let half = (b - a).length() * 0.5;
        let chord = (b - a).normalize_or_zero();
        // out: the point's offset from the middle, without its part along the chord
        let off = ring[i] - mid;
        let out = (off - chord * off.dot(chord)).normalize_or_zero();
        if out == DVec3::ZERO {
            continue;
        }
        let depth = (du * du - half * half).max(0.0).sqrt();
        ring[i] = mid + out * depth;
    }
}

/// Hangs a row (`ring`, world positions, y up) below the row above it (`above`, the same
/// columns) at the fabric's distance `spacing` (m) between them: each point keeps its
/// horizontal place and is moved up or down to be `spacing` from the point of its column above
/// (level with it when the two are more than `spacing` apart horizontally).
fn hang_ring(ring: &mut [DVec3], above: &[DVec3], spacing: f64) {
    for (p, q) in ring.iter_mut().zip(above) {
        let dx = p.x - q.x;
        let dz = p.z - q.z;
        let flat = (dx * dx + dz * dz).sqrt();
        p.y = q.y - (spacing * spacing - flat * flat).max(0.0).sqrt();
    }
}

/// Scratch of [`SkirtMesh::set_targets`]: the rows' seated positions at the frame's start and
/// end (every row's points, row after row), the seat's scratch, and what the end positions
/// were seated for, so that the next frame can start from them.
#[derive(Clone, Debug, Default)]
pub struct RowScratch {
    start: Vec<DVec3>,
    end: Vec<DVec3>,
    seat: SeatScratch,
    seated_for: SeatedFor,
}

/// Scratch of [`SkirtMesh::seated_rows`]: the pushes that seat a row, and the hull a row of a
/// skirt of several layers is seated on ([`bridge_dips`]).
#[derive(Clone, Debug, Default)]
struct SeatScratch {
    push: Vec<DVec3>,
    hull: HullScratch,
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
#[cfg(test)]
mod tests {
    use super::*;
    use crate::{MeshResolution, PauDesign, WaistBody, build_cloth};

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
        let (clearance, dt) = (0.006, 1.0 / 60.0);
        // one frame, the hips moving from `a` to `b` (m along x), seated with `scratch`
        let frame = |cloth: &mut Cloth, a: f64, b: f64, scratch: &mut RowScratch| {
            let (ca, cb) = (body_at(a), body_at(b));
            let ends = [(hips(a), &ca[..]), (hips(b), &cb[..])];
            m.set_targets(cloth, ends, clearance, dt, scratch);
        };
        // two frames in a row with one scratch: the second starts from the first's end
        let mut chained = m.cloth.clone();
        let mut scratch = RowScratch::default();
        frame(&mut chained, 0.0, 0.01, &mut scratch);
        frame(&mut chained, 0.01, 0.02, &mut scratch);
        // the second frame alone, seated from scratch
        let mut fresh = m.cloth.clone();
        frame(&mut fresh, 0.01, 0.02, &mut RowScratch::default());
        assert_eq!(chained.target_positions(), fresh.target_positions());
        assert_eq!(chained.target_velocities(), fresh.target_velocities());
        assert_ne!(
            fresh.target_velocities(),
            m.cloth.target_velocities(),
            "the rows moved"
        );
        let pushed = m
            .targets(hips(0.01))
            .filter(|&(i, t)| (fresh.target_positions()[i as usize] - t).length() > 1e-3)
            .count();
        assert!(
            pushed > 100,
            "the capsule seats the rows ({pushed} points moved)"
        );
        // a frame that does not start where the last ended is seated again
        frame(&mut chained, 0.0, 0.01, &mut scratch);
        let mut again = m.cloth.clone();
        frame(&mut again, 0.0, 0.01, &mut RowScratch::default());
        assert_eq!(chained.target_positions(), again.target_positions());
        assert_eq!(chained.target_velocities(), again.target_velocities());
    }

    /// The longest strain of the springs between two held points of `m` (along a row, between
    /// two rows), and of the distances between the points of a column in consecutive rows
    /// against the fabric between them.
    fn held_strains(m: &crate::SkirtMesh) -> (f64, f64) {
        let pos = m.cloth.positions();
        let held = |i: u32| m.cloth.states()[i as usize] != cloth_core::PointState::Free;
        let kinds = m.cloth.spring_kinds();
        let along = m
            .cloth
            .springs()
            .iter()
            .zip(kinds)
            .filter(|(s, k)| **k == cloth_core::SpringKind::Structural && held(s.a) && held(s.b))
            .map(|(s, _)| s)
            .map(|s| (pos[s.a as usize] - pos[s.b as usize]).length() / s.rest_length - 1.0)
            .fold(f64::NEG_INFINITY, f64::max);
        let mut down = f64::NEG_INFINITY;
        for pair in m.rows.windows(2) {
            let fabric =
                m.ring_below_fold_m[pair[1].mesh_ring] - m.ring_below_fold_m[pair[0].mesh_ring];
            for (&a, &b) in pair[0].points.iter().zip(&pair[1].points) {
                let d = (pos[a as usize] - pos[b as usize]).length();
                down = down.max(d / fabric - 1.0);
            }
        }
        (along, down)
    }

    #[test]
    fn seated_rows_hold_the_fabric_at_its_length() {
        let d = PauDesign::default();
        let body = WaistBody::default();
        let mut m = build_cloth(&d, &d.fabric, &body, MeshResolution::default()).unwrap();
        // as built, each row on its own girth's ring: rows over the widening hips stand out
        // further than the one above, so a column between two rows is longer than the fabric;
        // seating with no capsules hangs them at the fabric's length
        let (_, built_down) = held_strains(&m);
        assert!(built_down > 0.02, "{built_down}");
        let mut free = m.clone();
        free.seat_rows(&[], DMat4::from_translation(body.hips_origin), 0.006);
        let (free_along, free_down) = held_strains(&free);
        assert!(
            free_along < 1e-3 && free_down < 1e-6,
            "{free_along} {free_down}"
        );
        // hips capsules that bulge past the rows' rings: seating pushes the lower rows out
        // further
        let o = body.hips_origin;
        let caps = bulging_hips(o);
        let mut bare = m.clone();
        let hips = DMat4::from_translation(o);
        m.seat_rows(&caps, hips, 0.006);
        // the same seating without the re-pleating and hanging, for comparison
        let to_local = hips.inverse();
        for row in &mut bare.rows {
            let mut ring: Vec<DVec3> = row
                .local_targets
                .iter()
                .map(|l| hips.transform_point3(*l))
                .collect();
            let mut push = vec![DVec3::ZERO; ring.len()];
            seat_ring(&mut ring, &mut push, &caps, 0.006);
            for ((&i, local), w) in row
                .points
                .iter()
                .zip(row.local_targets.iter_mut())
                .zip(&ring)
            {
                *local = to_local.transform_point3(*w);
                bare.cloth.place(i, *w);
            }
        }
        let (along, down) = held_strains(&m);
        let (bare_along, bare_down) = held_strains(&bare);
        assert!(
            bare_along > 0.02 && bare_down > 0.05,
            "the capsules push: {bare_along} {bare_down}"
        );
        assert!(along < 0.005, "along a row: {along}");
        assert!(down < 0.005, "between rows: {down}");
        // and still clear of the capsules
        for (_, t) in m.targets(hips) {
            for c in &caps {
                assert!(c.signed_distance(t).0 > 0.006 - 1e-9);
            }
        }
    }

    #[test]
    fn seated_on_bulging_hips_three_layers_stay_stacked_without_crossing() {
        let d = PauDesign {
            layers: 3,
            ..PauDesign::default()
        };
        let body = WaistBody::default();
        let mut m = build_cloth(&d, &d.fabric, &body, MeshResolution::default()).unwrap();
        let o = body.hips_origin;
        m.seat_rows(&bulging_hips(o), DMat4::from_translation(o), 0.006);
        let n = cloth_core::SelfIntersections::new().count(m.cloth.positions(), &m.triangles);
        assert_eq!(n, 0, "crossing triangle pairs after the seat");
        // each outer row stands its stack offset out from the innermost's, column by column
        let inner = &m.rows[m.layers[0].rows.clone()];
        for layer in &m.layers[1..] {
            for row in &m.rows[layer.rows.clone()] {
                let under = inner.iter().find(|r| r.row == row.row).unwrap();
                for (&a, &b) in row.points.iter().zip(&under.points) {
                    let gap = m.cloth.positions()[a as usize] - m.cloth.positions()[b as usize];
                    let gap = (gap - DVec3::Y * gap.y).length();
                    assert!((gap - row.stack_offset_m).abs() < 1e-9, "{gap} {row:?}");
                }
            }
        }
    }

    /// Hips capsules that bulge past the default pa'u's rows, fatter lower down (as the
    /// default avatar's are by up to 2 cm), about the hips at `o`.
    fn bulging_hips(o: DVec3) -> [Capsule; 2] {
        [
            Capsule::new(
                o + DVec3::new(-0.06, 0.02, 0.0),
                o + DVec3::new(0.06, 0.02, 0.0),
                0.13,
            ),
            Capsule::new(
                o + DVec3::new(-0.09, -0.1, 0.0),
                o + DVec3::new(0.09, -0.1, 0.0),
                0.155,
            ),
        ]
    }

    /// The waistband's structural and shear springs of the innermost layer (both ends on its
    /// rings down to the last row) as (strain, whether along an elastic row, whether a
    /// structural thread).
    fn waistband_strains(m: &crate::SkirtMesh) -> Vec<(f64, bool, bool)> {
        let n = m.columns as u32;
        let last = m.rows.iter().map(|r| r.mesh_ring).max().unwrap() as u32;
        let elastic_ring = |j: u32| m.rows.iter().any(|r| r.elastic && r.mesh_ring as u32 == j);
        let pos = m.cloth.positions();
        let layer = &m.layers[0];
        m.cloth
            .springs()
            .iter()
            .zip(m.cloth.spring_kinds())
            .filter(|(s, k)| {
                **k != cloth_core::SpringKind::Bending
                    && layer.contains(s.a)
                    && s.a / n <= last
                    && s.b / n <= last
            })
            .map(|(s, k)| {
                let e = (pos[s.a as usize] - pos[s.b as usize]).length() / s.rest_length - 1.0;
                let along = s.a / n == s.b / n && elastic_ring(s.a / n);
                (e, along, *k == cloth_core::SpringKind::Structural)
            })
            .collect()
    }

    /// The stretch of each elastic row's elastic on the body: the perimeter of its inner
    /// points (odd columns, where the elastic runs) over the elastic's length, less 1.
    fn elastic_stretches(m: &crate::SkirtMesh, elastic_length_m: f64) -> Vec<f64> {
        let pos = m.cloth.positions();
        m.rows
            .iter()
            .filter(|r| r.elastic)
            .map(|r| {
                let inner: Vec<DVec3> = r
                    .points
                    .iter()
                    .skip(1)
                    .step_by(2)
                    .map(|&i| pos[i as usize])
                    .collect();
                let per: f64 = (0..inner.len())
                    .map(|k| (inner[(k + 1) % inner.len()] - inner[k]).length())
                    .sum();
                per / elastic_length_m - 1.0
            })
            .collect()
    }

    /// The largest strain (absolute) along the elastic rows, of the fabric's threads between
    /// them and of its shear diagonals.
    fn waistband_extremes(m: &crate::SkirtMesh) -> (f64, f64, f64) {
        let strains = waistband_strains(m);
        let most = |pick: &dyn Fn(&(f64, bool, bool)) -> bool| {
            strains
                .iter()
                .filter(|s| pick(s))
                .map(|s| s.0.abs())
                .fold(0.0, f64::max)
        };
        (most(&|s| s.1), most(&|s| !s.1 && s.2), most(&|s| !s.2))
    }

    #[test]
    fn at_rest_the_waistband_is_within_its_elastics_stretch_and_the_fabric_lies_in_pleats() {
        let d = PauDesign::default();
        let body = WaistBody::default();
        let elastic = d.elastic_length(&body.measurements);
        let built = build_cloth(&d, &d.fabric, &body, MeshResolution::default()).unwrap();
        let o = body.hips_origin;
        let hips = DMat4::from_translation(o);
        // on the rings it is cut for, the threads of the waistband at their rest length (the
        // diagonals sheared where the gather changes from row to row: measured 14.6 %)
        let mut free = built.clone();
        free.seat_rows(&[], hips, 0.006);
        let (rows, threads, shear) = waistband_extremes(&free);
        println!("as built: along the rows {rows:.6}, threads {threads:.6}, shear {shear:.4}");
        assert!(rows < 1e-3 && threads < 1e-3, "{rows} {threads}");
        // seated on hips that bulge past the rows
        let mut m = built;
        m.seat_rows(&bulging_hips(o), hips, 0.006);
        let stretch = elastic_stretches(&m, elastic);
        let (rows, threads, shear) = waistband_extremes(&m);
        println!(
            "seated: elastic stretched {stretch:?}; along its rows {rows:.5}, the fabric's \
             threads {threads:.5}, its shear diagonals {shear:.4}"
        );
        // the capsules stretch the elastic (the lower rows over the hips more)
        assert!(stretch.iter().all(|&e| e > 0.0), "{stretch:?}");
        let most = stretch.iter().copied().fold(0.0, f64::max);
        // no waistband spring is stretched beyond what the elastic's own stretch gives
        for (e, ..) in waistband_strains(&m) {
            assert!(e < most, "a waistband spring {e} vs the elastic's {most}");
        }
        // along the rows the fabric is gathered onto the elastic at its own length, and
        // between them it lies in pleats: its threads (structural springs, across and down)
        // at rest length (measured 0.24 % on these capsules, which stretch the elastic 28 to
        // 52 %); the cells' diagonals are sheared where the gather changes from one row to
        // the next (a pleat fans out), less than the elastic stretches
        assert!(rows < 1e-3, "along the elastic rows: {rows}");
        assert!(
            threads < 5e-3,
            "the fabric's threads between rows: {threads}"
        );
        assert!(shear < most, "{shear} vs {most}");
    }

    #[test]
    fn the_two_braided_presets_give_the_elastic_rows_different_stiffness() {
        let body = WaistBody::default();
        let build = |elastic: crate::Elastic| {
            let mut d = PauDesign::default();
            d.waistband.elastic = elastic;
            build_cloth(&d, &d.fabric, &body, MeshResolution::default()).unwrap()
        };
        let half = build(crate::Elastic::HalfInchBraided);
        let three = build(crate::Elastic::ThreeQuarterInchBraided);
        let n = half.columns as u32;
        let elastic_ring = |j: u32| {
            half.rows
                .iter()
                .any(|r| r.elastic && r.mesh_ring as u32 == j)
        };
        let length = PauDesign::default().elastic_length(&body.measurements);
        let mut along = 0;
        for ((a, b), k) in half
            .cloth
            .springs()
            .iter()
            .zip(three.cloth.springs())
            .zip(half.cloth.spring_kinds())
        {
            assert_eq!((a.a, a.b, a.rest_length), (b.a, b.b, b.rest_length));
            let on_row = *k == cloth_core::SpringKind::Structural
                && a.a / n == a.b / n
                && elastic_ring(a.a / n);
            if on_row {
                along += 1;
                // the elastic's tension per unit strain over a column's share of its loop
                let want = |k_e: f64| k_e * n as f64 / length;
                assert!((a.stiffness - want(8.0)).abs() < 1e-9 * a.stiffness);
                assert!((b.stiffness - want(12.0)).abs() < 1e-9 * b.stiffness);
                assert!((b.stiffness / a.stiffness - 1.5).abs() < 1e-12);
            } else {
                assert_eq!(a, b, "only the elastic rows differ");
            }
        }
        assert_eq!(along, 3 * half.columns, "three elastic rows");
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
