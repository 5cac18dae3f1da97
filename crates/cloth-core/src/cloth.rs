//! The cloth as data: mass points in structure-of-arrays form and springs as index pairs.
//!
//! Geometry and topology only; forces and time stepping live in their own modules.

use glam::DVec3;
use serde::{Deserialize, Serialize};

/// How a mass point is driven.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum PointState {
    /// Moves under the forces.
    Free,
    /// Never moves (velocity zero).
    Pinned,
    /// Follows a target the caller sets each frame ([`Cloth::set_target`]); within a frame the
    /// target is extrapolated linearly with its velocity.
    Attached,
}

/// The three spring families of the paper's mass-spring grid.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum SpringKind {
    /// Neighbours along the grid: resists stretch.
    Structural,
    /// Diagonal neighbours: resists shear.
    Shear,
    /// Two steps along the grid: resists bending.
    Bending,
}

/// One spring between points `a` and `b` (Hooke's law, eq. 1, plus an optional dashpot).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Spring {
    /// First point index.
    pub a: u32,
    /// Second point index.
    pub b: u32,
    /// Rest length, m.
    pub rest_length: f64,
    /// Spring constant k, N/m.
    pub stiffness: f64,
    /// Dashpot along the spring (relative velocity projected on its direction), N s/m.
    pub damping: f64,
}

/// Stiffness and dashpot of one spring family, used by the builders.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct SpringParams {
    /// Spring constant, N/m.
    pub stiffness: f64,
    /// Dashpot along the spring, N s/m.
    pub damping: f64,
}

impl SpringParams {
    /// A spring of constant `stiffness` (N/m) without dashpot.
    pub const fn new(stiffness: f64) -> Self {
        Self {
            stiffness,
            damping: 0.0,
        }
    }
}

/// Spring constants of the three families for a grid or tube builder.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct GridSprings {
    /// Along-grid neighbours.
    pub structural: SpringParams,
    /// Diagonals.
    pub shear: SpringParams,
    /// Two steps along the grid.
    pub bending: SpringParams,
}

/// What [`Cloth::validate`] found wrong.
#[derive(Clone, Debug, PartialEq)]
pub enum ClothError {
    /// A per-point (or per-spring) array has the wrong length.
    ArrayLength {
        /// Field name.
        array: &'static str,
        /// Its length.
        len: usize,
        /// The length it should have.
        points: usize,
    },
    /// A mass that is not finite and positive, kg.
    BadMass {
        /// Point index.
        point: usize,
        /// Its mass, kg.
        mass: f64,
    },
    /// A position or velocity that is NaN or infinite.
    NotFinite {
        /// Point index.
        point: usize,
    },
    /// A spring with an out-of-range index, equal ends, or a negative or non-finite constant.
    BadSpring {
        /// Spring index.
        spring: usize,
    },
    /// Constants offered by a cloth with other points, point states or springs.
    TopologyMismatch,
    /// A contact triangle naming a point outside the cloth or one point twice.
    BadTriangle {
        /// Triangle index.
        triangle: usize,
    },
}

impl std::fmt::Display for ClothError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::ArrayLength { array, len, points } => {
                write!(
                    f,
                    "cloth array {array} has {len} entries, expected {points}"
                )
            }
            Self::BadMass { point, mass } => {
                write!(f, "point {point} has mass {mass} kg (must be > 0)")
            }
            Self::NotFinite { point } => {
                write!(f, "point {point} has a non-finite position or velocity")
            }
            Self::BadSpring { spring } => write!(
                f,
                "spring {spring} joins missing or equal points, or has a negative or non-finite constant"
            ),
            Self::TopologyMismatch => write!(
                f,
                "the new constants belong to a cloth with other points or springs"
            ),
            Self::BadTriangle { triangle } => write!(
                f,
                "contact triangle {triangle} names a missing point or one point twice"
            ),
        }
    }
}

impl std::error::Error for ClothError {}

/// A cloth's per-point arrays as a step splits them ([`Cloth::points_mut`]): the motion it
/// updates, and what it reads beside it.
pub(crate) struct PointsMut<'a> {
    /// Positions, m.
    pub(crate) pos: &'a mut [DVec3],
    /// Velocities, m/s.
    pub(crate) vel: &'a mut [DVec3],
    /// Masses, kg.
    pub(crate) mass: &'a [f64],
    /// How each point is driven.
    pub(crate) state: &'a [PointState],
    /// The attached points' target positions (m) and velocities (m/s) at the frame start.
    pub(crate) targets: (&'a [DVec3], &'a [DVec3]),
}

/// A cloth: mass points (structure of arrays) and springs.
///
/// All arrays indexed by point have the same length, [`Cloth::len`].
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Cloth {
    /// Positions, m.
    pub(crate) pos: Vec<DVec3>,
    /// Velocities, m/s.
    pub(crate) vel: Vec<DVec3>,
    /// Masses, kg (> 0).
    pub(crate) mass: Vec<f64>,
    /// How each point is driven.
    pub(crate) state: Vec<PointState>,
    /// Target position of attached points at the start of the frame, m (ignored for others).
    pub(crate) target_pos: Vec<DVec3>,
    /// Target velocity of attached points, m/s (ignored for others).
    pub(crate) target_vel: Vec<DVec3>,
    /// Springs, each an index pair with its rest length and constants.
    pub(crate) springs: Vec<Spring>,
    /// Family of each spring (parallel to `springs`).
    pub(crate) spring_kinds: Vec<SpringKind>,
}

impl Cloth {
    /// An empty cloth.
    pub fn new() -> Self {
        Self::default()
    }

    /// Number of mass points.
    pub fn len(&self) -> usize {
        self.pos.len()
    }

    /// True when the cloth has no points.
    pub fn is_empty(&self) -> bool {
        self.pos.is_empty()
    }

    /// Adds a free point at `pos` (m) of `mass` (kg), at rest; returns its index.
    pub fn add_point(&mut self, pos: DVec3, mass: f64) -> u32 {
        let i = self.pos.len() as u32;
        self.pos.push(pos);
        self.vel.push(DVec3::ZERO);
        self.mass.push(mass);
        self.state.push(PointState::Free);
        self.target_pos.push(pos);
        self.target_vel.push(DVec3::ZERO);
        i
    }

    /// Adds a spring between `a` and `b` whose rest length is their current distance.
    pub fn add_spring(&mut self, a: u32, b: u32, kind: SpringKind, params: SpringParams) {
        let rest = self.pos[a as usize].distance(self.pos[b as usize]);
        self.add_spring_with_rest(a, b, kind, params, rest);
    }

    /// Adds a spring with an explicit rest length (m).
    pub fn add_spring_with_rest(
        &mut self,
        a: u32,
        b: u32,
        kind: SpringKind,
        params: SpringParams,
        rest_length: f64,
    ) {
        debug_assert!(a != b);
        self.springs.push(Spring {
            a,
            b,
            rest_length,
            stiffness: params.stiffness,
            damping: params.damping,
        });
        self.spring_kinds.push(kind);
    }

    /// Pins point `i` where it is.
    pub fn pin(&mut self, i: u32) {
        self.state[i as usize] = PointState::Pinned;
        self.vel[i as usize] = DVec3::ZERO;
    }

    /// Marks point `i` as attached to a moving target, starting where it is.
    pub fn attach(&mut self, i: u32) {
        let i = i as usize;
        self.state[i] = PointState::Attached;
        self.target_pos[i] = self.pos[i];
        self.target_vel[i] = DVec3::ZERO;
    }

    /// Sets the target of an attached point for the coming frame: position (m) and velocity (m/s).
    pub fn set_target(&mut self, i: u32, pos: DVec3, vel: DVec3) {
        let i = i as usize;
        self.target_pos[i] = pos;
        self.target_vel[i] = vel;
    }

    /// Checks the cloth is consistent: every per-point array has [`Cloth::len`] entries, every
    /// mass is finite and > 0, positions and velocities are finite, and every spring joins two
    /// distinct existing points with finite, non-negative rest length and constants.
    pub fn validate(&self) -> Result<(), ClothError> {
        let n = self.len();
        for (name, len) in [
            ("vel", self.vel.len()),
            ("mass", self.mass.len()),
            ("state", self.state.len()),
            ("target_pos", self.target_pos.len()),
            ("target_vel", self.target_vel.len()),
        ] {
            if len != n {
                return Err(ClothError::ArrayLength {
                    array: name,
                    len,
                    points: n,
                });
            }
        }
        if self.spring_kinds.len() != self.springs.len() {
            return Err(ClothError::ArrayLength {
                array: "spring_kinds",
                len: self.spring_kinds.len(),
                points: self.springs.len(),
            });
        }
        for i in 0..n {
            if !(self.mass[i].is_finite() && self.mass[i] > 0.0) {
                return Err(ClothError::BadMass {
                    point: i,
                    mass: self.mass[i],
                });
            }
            if !(self.pos[i].is_finite() && self.vel[i].is_finite()) {
                return Err(ClothError::NotFinite { point: i });
            }
        }
        for (k, s) in self.springs.iter().enumerate() {
            let ok_index = (s.a as usize) < n && (s.b as usize) < n && s.a != s.b;
            let ok_values = [s.rest_length, s.stiffness, s.damping]
                .iter()
                .all(|v| v.is_finite() && *v >= 0.0);
            if !(ok_index && ok_values) {
                return Err(ClothError::BadSpring { spring: k });
            }
        }
        Ok(())
    }

    /// Positions, m.
    pub fn positions(&self) -> &[DVec3] {
        &self.pos
    }

    /// Positions to move by hand (m); the point count cannot change.
    pub fn positions_mut(&mut self) -> &mut [DVec3] {
        &mut self.pos
    }

    /// Velocities, m/s.
    pub fn velocities(&self) -> &[DVec3] {
        &self.vel
    }

    /// Velocities to set by hand (m/s); the point count cannot change.
    pub fn velocities_mut(&mut self) -> &mut [DVec3] {
        &mut self.vel
    }

    /// Masses, kg.
    pub fn masses(&self) -> &[f64] {
        &self.mass
    }

    /// How each point is driven.
    pub fn states(&self) -> &[PointState] {
        &self.state
    }

    /// Target positions of attached points at the frame start, m (ignored for other points).
    pub fn target_positions(&self) -> &[DVec3] {
        &self.target_pos
    }

    /// Target velocities of attached points, m/s (ignored for other points).
    pub fn target_velocities(&self) -> &[DVec3] {
        &self.target_vel
    }

    /// Springs, each an index pair with its rest length and constants.
    pub fn springs(&self) -> &[Spring] {
        &self.springs
    }

    /// Springs to edit by hand (constants, rest lengths or ends); the spring count cannot
    /// change. A [`crate::Solver`] built before keeps its snapshot of the old springs until
    /// [`crate::Solver::refresh`].
    pub fn springs_mut(&mut self) -> &mut [Spring] {
        &mut self.springs
    }

    /// The motion to update beside what an integrator reads with it, one borrow split four
    /// ways: `(positions, velocities, masses, states)`.
    pub(crate) fn motion_mut(&mut self) -> (&mut [DVec3], &mut [DVec3], &[f64], &[PointState]) {
        (&mut self.pos, &mut self.vel, &self.mass, &self.state)
    }

    /// [`Cloth::motion_mut`] with the targets that drive the attached points.
    pub(crate) fn points_mut(&mut self) -> PointsMut<'_> {
        PointsMut {
            pos: &mut self.pos,
            vel: &mut self.vel,
            mass: &self.mass,
            state: &self.state,
            targets: (&self.target_pos, &self.target_vel),
        }
    }

    /// Family of each spring (parallel to [`Cloth::springs`]).
    pub fn spring_kinds(&self) -> &[SpringKind] {
        &self.spring_kinds
    }

    /// Moves every point and every target by `offset` (m): the cloth placed elsewhere.
    pub fn translate(&mut self, offset: DVec3) {
        for x in self.pos.iter_mut().chain(self.target_pos.iter_mut()) {
            *x += offset;
        }
    }

    /// Puts point `i` at `pos` (m) and, for an attached point, its target there too (the
    /// target velocity is kept).
    pub fn place(&mut self, i: u32, pos: DVec3) {
        let i = i as usize;
        self.pos[i] = pos;
        self.target_pos[i] = pos;
    }

    /// Multiplies every spring constant (not the dashpots) by `factor`: a stiffer or softer
    /// fabric on the same mesh.
    pub fn scale_stiffness(&mut self, factor: f64) {
        for s in &mut self.springs {
            s.stiffness *= factor;
        }
    }

    /// Same points, same point states and the same springs between the same points (rest
    /// lengths and constants may differ).
    pub fn same_topology(&self, other: &Cloth) -> bool {
        self.len() == other.len()
            && self.springs.len() == other.springs.len()
            && self
                .springs
                .iter()
                .zip(&other.springs)
                .all(|(x, y)| x.a == y.a && x.b == y.b)
            && self.state == other.state
    }

    /// Takes the masses, spring rest lengths, constants and families of `from`, a cloth of the
    /// same topology ([`Cloth::same_topology`]), keeping this cloth's positions, velocities and
    /// targets: a fabric edit changes constants, not geometry or motion.
    pub fn adopt_constants(&mut self, from: &Cloth) -> Result<(), ClothError> {
        if !self.same_topology(from) {
            return Err(ClothError::TopologyMismatch);
        }
        self.mass.copy_from_slice(&from.mass);
        self.springs.copy_from_slice(&from.springs);
        self.spring_kinds.copy_from_slice(&from.spring_kinds);
        Ok(())
    }

    /// Total mass, kg.
    pub fn total_mass(&self) -> f64 {
        self.mass.iter().sum()
    }

    /// Number of springs of one family.
    pub fn spring_count(&self, kind: SpringKind) -> usize {
        self.spring_kinds.iter().filter(|k| **k == kind).count()
    }

    /// A rectangular grid of `nx` x `ny` points; point (i, j) is at `origin + i*du + j*dv`, index
    /// `j * nx + i`, each of mass `point_mass` (kg). Springs: structural (i,j)-(i+1,j),
    /// (i,j)-(i,j+1); shear (i,j)-(i+1,j+1), (i+1,j)-(i,j+1); bending (i,j)-(i+2,j), (i,j)-(i,j+2);
    /// rest length = initial distance.
    pub fn grid(
        nx: usize,
        ny: usize,
        origin: DVec3,
        du: DVec3,
        dv: DVec3,
        point_mass: f64,
        springs: GridSprings,
    ) -> Self {
        let mut cloth = Cloth::new();
        for j in 0..ny {
            for i in 0..nx {
                cloth.add_point(origin + du * i as f64 + dv * j as f64, point_mass);
            }
        }
        let id = |i: usize, j: usize| (j * nx + i) as u32;
        add_grid_springs(&mut cloth, nx, ny, false, id, springs);
        cloth
    }

    /// A tube: `columns` points around a circle (the columns wrap, as a skirt does) and `rows`
    /// rings down. `ring(j, i)` gives the position of column `i` of row `j`; index `j * columns + i`.
    /// Same spring families as [`Cloth::grid`], with neighbours across the seam joined.
    pub fn tube(
        columns: usize,
        rows: usize,
        ring: impl Fn(usize, usize) -> DVec3,
        point_mass: f64,
        springs: GridSprings,
    ) -> Self {
        let mut cloth = Cloth::new();
        for j in 0..rows {
            for i in 0..columns {
                cloth.add_point(ring(j, i), point_mass);
            }
        }
        let id = move |i: usize, j: usize| (j * columns + (i % columns)) as u32;
        add_grid_springs(&mut cloth, columns, rows, true, id, springs);
        cloth
    }
}

fn add_grid_springs(
    cloth: &mut Cloth,
    nx: usize,
    ny: usize,
    wrap: bool,
    id: impl Fn(usize, usize) -> u32,
    p: GridSprings,
) {
    // Along i, a neighbour at i+step exists if it is inside the grid, or always when wrapping
    // (provided the tube has more than 2*step columns, so that no pair is counted twice).
    let has_i = |i: usize, step: usize| if wrap { nx > 2 * step } else { i + step < nx };
    // the pairs `step` apart along i and along j, point by point
    let add_axis_pairs = |cloth: &mut Cloth, step: usize, kind: SpringKind, params| {
        for j in 0..ny {
            for i in 0..nx {
                if has_i(i, step) {
                    cloth.add_spring(id(i, j), id(i + step, j), kind, params);
                }
                if j + step < ny {
                    cloth.add_spring(id(i, j), id(i, j + step), kind, params);
                }
            }
        }
    };
    add_axis_pairs(cloth, 1, SpringKind::Structural, p.structural);
    for j in 0..ny.saturating_sub(1) {
        for i in 0..nx {
            if has_i(i, 1) {
                cloth.add_spring(id(i, j), id(i + 1, j + 1), SpringKind::Shear, p.shear);
                cloth.add_spring(id(i + 1, j), id(i, j + 1), SpringKind::Shear, p.shear);
            }
        }
    }
    add_axis_pairs(cloth, 2, SpringKind::Bending, p.bending);
}

#[cfg(test)]
impl Cloth {
    /// The tests' hanging sheet: a grid of `columns` x `rows` points in 0.1 m cells down from
    /// the origin (10 g each, every spring 10 N/m), its top row pinned.
    pub(crate) fn hanging_grid(columns: usize, rows: usize) -> Self {
        let p = SpringParams::new(10.0);
        let springs = GridSprings {
            structural: p,
            shear: p,
            bending: p,
        };
        let (du, dv) = (DVec3::X * 0.1, DVec3::NEG_Y * 0.1);
        let mut c = Cloth::grid(columns, rows, DVec3::ZERO, du, dv, 0.01, springs);
        (0..columns as u32).for_each(|i| c.pin(i));
        c
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn springs() -> GridSprings {
        GridSprings {
            structural: SpringParams::new(50.0),
            shear: SpringParams::new(20.0),
            bending: SpringParams::new(2.0),
        }
    }

    #[test]
    fn grid_has_the_expected_springs() {
        let c = Cloth::grid(
            17,
            17,
            DVec3::ZERO,
            DVec3::X / 16.0,
            DVec3::Z / 16.0,
            1.0,
            springs(),
        );
        assert_eq!(c.len(), 289);
        assert_eq!(c.spring_count(SpringKind::Structural), 2 * 16 * 17);
        assert_eq!(c.spring_count(SpringKind::Shear), 2 * 16 * 16);
        assert_eq!(c.spring_count(SpringKind::Bending), 2 * 15 * 17);
        assert!((c.springs[0].rest_length - 1.0 / 16.0).abs() < 1e-15);
    }

    #[test]
    fn validate_finds_inconsistencies() {
        let mut c = Cloth::grid(3, 3, DVec3::ZERO, DVec3::X, DVec3::Z, 1.0, springs());
        assert_eq!(c.validate(), Ok(()));
        c.mass[4] = 0.0;
        assert_eq!(
            c.validate(),
            Err(ClothError::BadMass {
                point: 4,
                mass: 0.0
            })
        );
        c.mass[4] = 1.0;
        c.springs[2].b = 99;
        assert_eq!(c.validate(), Err(ClothError::BadSpring { spring: 2 }));
        c.springs[2].b = 1;
        c.vel.pop();
        assert!(c.validate().unwrap_err().to_string().contains("vel"));
    }

    #[test]
    fn tube_wraps_around() {
        let cols = 12;
        let rows = 5;
        let c = Cloth::tube(
            cols,
            rows,
            |j, i| {
                let a = i as f64 / cols as f64 * std::f64::consts::TAU;
                DVec3::new(a.cos(), -(j as f64) * 0.1, a.sin())
            },
            0.01,
            springs(),
        );
        assert_eq!(c.len(), cols * rows);
        assert_eq!(
            c.spring_count(SpringKind::Structural),
            cols * rows + cols * (rows - 1)
        );
        assert_eq!(c.spring_count(SpringKind::Shear), 2 * cols * (rows - 1));
        assert_eq!(
            c.spring_count(SpringKind::Bending),
            cols * rows + cols * (rows - 2)
        );
        // the seam spring joins the last column to the first
        assert!(
            c.springs
                .iter()
                .any(|s| s.a == (cols - 1) as u32 && s.b == 0)
        );
    }
}
