//! Fabrics: physical parameters of the cloth, presets, and their mapping to spring constants
//! that depends on the mesh spacing so that a finer mesh drapes the same.
//!
//! Units follow the garment CAD tools (domain notes 3.2–3.3): areal density in kg/m² (g/m² shown
//! to people), tensile ("stretch") stiffness in N/m — Browzwear's unit, the force per unit width
//! that would double an ideally linear fabric's length — shear stiffness in N/m (per radian),
//! bending rigidity in N·m (1 dyn·cm = 1e-7 N·m; 1 gf·cm²/cm = 9.807e-5 N·m).
//!
//! ## From the continuum to springs (square or rectangular grid, spacing `du` × `dv`)
//! Each point owns a cell `du·dv`. Equating the energy of the springs with the continuum energy
//! density under a uniform strain gives, for one layer:
//! - shear: two diagonals per cell, length `d = √(du²+dv²)`: `k_shear = G d² / (2 du dv)`
//!   (= G on a square grid);
//! - bending: a spring spanning two steps shortens by `δ = du³κ²/3` when the sheet bends to
//!   curvature κ, so its energy is quartic in κ. We match `½ B κ²` per cell at the fabric's own
//!   curvature scale `κ_ref = 1/c`, where `c = (B / (ρ g))^(1/3)` is Peirce's bending length:
//!   `k_bend,u = 9 B c² dv / du⁵`. The energy per area is then `½ B κ⁴ c²` whatever the spacing;
//! - stretch: structural, diagonal and bending springs all resist stretching. Along u they
//!   contribute `E_diag = 2 k_shear du³ / (d² dv)` and `E_bend = 4 k_bend,u du / dv`, so the
//!   structural spring gets the rest: `k_struct,u = (E − E_diag − E_bend) dv / du`
//!   (= E − G − 4 k_bend on a square grid, independent of the spacing);
//! - damping (Kelvin–Voigt): every spring gets a dashpot `c = k τ` with the fabric's internal
//!   damping time τ, which is again spacing-independent in the continuum;
//! - mass: each point carries `ρ × its cell area × layers`.

use crate::error::DesignError;
use cloth_core::{GridSprings, SpringParams};
use serde::{Deserialize, Serialize};

/// Standard gravity used for the bending length, m/s².
pub(crate) const G0: f64 = 9.81;
/// 1 gf·cm²/cm (KES-F bending rigidity unit) in N·m.
pub const GF_CM2_PER_CM: f64 = 9.80665e-5;
/// 1 gf/(cm·degree) (KES-F shear rigidity unit) in N/m per radian.
pub const GF_PER_CM_DEG: f64 = 9.80665e-3 / 0.01 * (180.0 / std::f64::consts::PI);
/// 1 oz/yd² in kg/m².
pub const OZ_PER_YD2: f64 = 0.028349523125 / (0.9144 * 0.9144);

/// Which preset a fabric started from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum FabricPreset {
    /// Quilting cotton (cotton sheeting base).
    QuiltingCotton,
    /// 65/35 poly-cotton broadcloth, the traditional modern pa'u fabric.
    PolyCottonBroadcloth,
    /// Polyester satin (charmeuse).
    Satin,
    /// Polyester chiffon.
    Chiffon,
    /// The maker's own numbers.
    Custom,
}

impl FabricPreset {
    /// Every preset except `Custom`, in the order a menu lists them.
    pub const ALL: [FabricPreset; 4] = [
        Self::PolyCottonBroadcloth,
        Self::QuiltingCotton,
        Self::Satin,
        Self::Chiffon,
    ];
}

/// Physical parameters of one layer of fabric.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Fabric {
    /// Display name.
    pub name: String,
    /// Preset it came from (`Custom` once edited).
    pub preset: FabricPreset,
    /// Areal density, kg/m² (0.110 = 110 g/m²).
    pub areal_density_kg_m2: f64,
    /// Tensile (stretch) stiffness E, N/m: force per unit width per unit strain.
    pub stretch_n_per_m: f64,
    /// In-plane shear stiffness G, N/m per radian of shear angle.
    pub shear_n_per_m: f64,
    /// Bending rigidity B, N·m (moment per unit width per unit curvature).
    pub bending_n_m: f64,
    /// Internal damping time τ, s: each spring's dashpot is `k τ`.
    pub damping_s: f64,
    /// Coulomb friction coefficient against skin (dimensionless).
    pub friction: f64,
    /// Thickness, m (a contact margin for the capsules).
    pub thickness_m: f64,
}

/// Spring constants for one grid cell of spacing `du` × `dv`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct CellSprings {
    /// Structural spring along u (length du).
    pub structural_u: SpringParams,
    /// Structural spring along v (length dv).
    pub structural_v: SpringParams,
    /// Each of the two diagonals.
    pub shear: SpringParams,
    /// Bending spring along u (span 2 du).
    pub bending_u: SpringParams,
    /// Bending spring along v (span 2 dv).
    pub bending_v: SpringParams,
}

impl CellSprings {
    /// The cloth-core grid spring set (square cells: u and v agree; the u values are used).
    pub fn grid(&self) -> GridSprings {
        GridSprings {
            structural: self.structural_u,
            shear: self.shear,
            bending: self.bending_u,
        }
    }
}

impl Fabric {
    /// Quilting cotton. Density 130 g/m²: cotton sheeting is 120–135 g/m² (orimonoimports),
    /// quilting cotton 4–6 oz/yd² (5mv). Stiffnesses **\[estimate\]** within KES-F ranges for
    /// plain-woven cotton: E from about 3 % strain at 500 gf/cm, G ≈ 0.8 gf/cm·deg,
    /// B ≈ 0.09 gf·cm²/cm.
    pub fn quilting_cotton() -> Self {
        Self {
            name: "Quilting cotton".into(),
            preset: FabricPreset::QuiltingCotton,
            areal_density_kg_m2: 0.130,
            stretch_n_per_m: 15_000.0,
            shear_n_per_m: 0.8 * GF_PER_CM_DEG,
            bending_n_m: 0.09 * GF_CM2_PER_CM,
            damping_s: 2.0e-5,
            friction: 0.45,
            thickness_m: 0.25e-3,
        }
    }

    /// 65/35 poly-cotton broadcloth, 44/45": about 4 oz per linear yard, i.e. ~110 g/m²
    /// (domain notes 1.4). Polyester/cotton has high shear stiffness (Matsudaira et al., J. Text.
    /// Inst. 84(2), 1993). Stiffnesses **\[estimate\]**: E at ~4 % strain at 500 gf/cm,
    /// G ≈ 1.2 gf/cm·deg, B ≈ 0.07 gf·cm²/cm.
    pub fn poly_cotton_broadcloth() -> Self {
        Self {
            name: "Poly-cotton broadcloth".into(),
            preset: FabricPreset::PolyCottonBroadcloth,
            areal_density_kg_m2: 0.110,
            stretch_n_per_m: 12_000.0,
            shear_n_per_m: 1.2 * GF_PER_CM_DEG,
            bending_n_m: 0.07 * GF_CM2_PER_CM,
            damping_s: 2.0e-5,
            friction: 0.4,
            thickness_m: 0.2e-3,
        }
    }

    /// Polyester satin (charmeuse). Density **\[estimate\]** 80–120 g/m² (domain notes 1.4): 100.
    /// Slippery (friction 0.25), soft in shear and bending **\[estimate\]**.
    pub fn satin() -> Self {
        Self {
            name: "Satin".into(),
            preset: FabricPreset::Satin,
            areal_density_kg_m2: 0.100,
            stretch_n_per_m: 8_000.0,
            shear_n_per_m: 0.4 * GF_PER_CM_DEG,
            bending_n_m: 0.04 * GF_CM2_PER_CM,
            damping_s: 1.5e-5,
            friction: 0.25,
            thickness_m: 0.18e-3,
        }
    }

    /// Polyester chiffon. Density **\[estimate\]** 40–60 g/m² (domain notes 1.4): 50. Very low
    /// bending rigidity, the light swing silk and chiffon are valued for **\[estimate\]**.
    pub fn chiffon() -> Self {
        Self {
            name: "Chiffon".into(),
            preset: FabricPreset::Chiffon,
            areal_density_kg_m2: 0.050,
            stretch_n_per_m: 4_000.0,
            shear_n_per_m: 0.2 * GF_PER_CM_DEG,
            bending_n_m: 0.01 * GF_CM2_PER_CM,
            damping_s: 1.5e-5,
            friction: 0.3,
            thickness_m: 0.1e-3,
        }
    }

    /// The preset of that name (`Custom` gives broadcloth numbers under the name "Custom").
    pub fn preset(p: FabricPreset) -> Self {
        match p {
            FabricPreset::QuiltingCotton => Self::quilting_cotton(),
            FabricPreset::PolyCottonBroadcloth => Self::poly_cotton_broadcloth(),
            FabricPreset::Satin => Self::satin(),
            FabricPreset::Chiffon => Self::chiffon(),
            FabricPreset::Custom => Self {
                name: "Custom".into(),
                preset: FabricPreset::Custom,
                ..Self::poly_cotton_broadcloth()
            },
        }
    }

    /// A copy whose stretch stiffness is at most `max_n_per_m`: real woven fabric is nearly
    /// inextensible, which an explicit integrator pays for with tiny steps. Marked custom.
    pub fn softened(&self, max_n_per_m: f64) -> Self {
        let mut f = self.clone();
        if f.stretch_n_per_m > max_n_per_m {
            f.stretch_n_per_m = max_n_per_m;
            f.name = format!("{} (stretch ≤ {max_n_per_m} N/m)", self.name);
            f.preset = FabricPreset::Custom;
        }
        f
    }

    /// Areal density in g/m², for people.
    pub fn grams_per_m2(&self) -> f64 {
        self.areal_density_kg_m2 * 1000.0
    }

    /// Peirce's bending length `c = (B / (ρ g))^(1/3)`, m: how far a strip overhangs before it
    /// bends under its own weight.
    pub fn bending_length_m(&self) -> f64 {
        (self.bending_n_m / (self.areal_density_kg_m2 * G0)).cbrt()
    }

    /// Checks every parameter is a finite positive number (friction and damping may be zero).
    pub fn validate(&self) -> Result<(), DesignError> {
        let pos = [
            ("fabric.areal_density_kg_m2", self.areal_density_kg_m2, 2.0),
            ("fabric.stretch_n_per_m", self.stretch_n_per_m, 1.0e7),
            ("fabric.shear_n_per_m", self.shear_n_per_m, 1.0e6),
            ("fabric.bending_n_m", self.bending_n_m, 1.0),
            ("fabric.thickness_m", self.thickness_m, 0.02),
        ];
        for (f, v, max) in pos {
            if !v.is_finite() || v <= 0.0 || v > max {
                return Err(DesignError::new(
                    f,
                    format!("must be in (0, {max}], got {v}"),
                ));
            }
        }
        for (f, v, max) in [
            ("fabric.damping_s", self.damping_s, 1.0),
            ("fabric.friction", self.friction, 5.0),
        ] {
            if !v.is_finite() || v < 0.0 || v > max {
                return Err(DesignError::new(
                    f,
                    format!("must be in [0, {max}], got {v}"),
                ));
            }
        }
        Ok(())
    }

    /// Spring constants for a cell of `du` × `dv` (m) made of `layers` layers (see the module
    /// doc for the derivation).
    pub fn cell_springs(&self, du: f64, dv: f64, layers: f64) -> CellSprings {
        let (e, g, b) = (
            self.stretch_n_per_m * layers,
            self.shear_n_per_m * layers,
            self.bending_n_m * layers,
        );
        // The bending length of the layered sheet (weight and rigidity both scale with layers).
        let c = self.bending_length_m();
        let d2 = du * du + dv * dv;
        let k_shear = g * d2 / (2.0 * du * dv);
        let k_bu = 9.0 * b * c * c * dv / du.powi(5);
        let k_bv = 9.0 * b * c * c * du / dv.powi(5);
        let e_u = e - 2.0 * k_shear * du.powi(3) / (d2 * dv) - 4.0 * k_bu * du / dv;
        let e_v = e - 2.0 * k_shear * dv.powi(3) / (d2 * du) - 4.0 * k_bv * dv / du;
        let k_su = e_u.max(0.1 * e) * dv / du;
        let k_sv = e_v.max(0.1 * e) * du / dv;
        let p = |k: f64| SpringParams {
            stiffness: k,
            damping: k * self.damping_s,
        };
        CellSprings {
            structural_u: p(k_su),
            structural_v: p(k_sv),
            shear: p(k_shear),
            bending_u: p(k_bu),
            bending_v: p(k_bv),
        }
    }
}

/// Half of a spring's constants: the share of a cell edge on the mesh's boundary, or of one of
/// the two cells a ring's springs border.
pub(crate) fn half_params(p: SpringParams) -> SpringParams {
    SpringParams {
        stiffness: 0.5 * p.stiffness,
        damping: 0.5 * p.damping,
    }
}

/// The mean of two springs' constants: a ring's springs between two cells.
pub(crate) fn mean_params(a: SpringParams, b: SpringParams) -> SpringParams {
    SpringParams {
        stiffness: 0.5 * (a.stiffness + b.stiffness),
        damping: 0.5 * (a.damping + b.damping),
    }
}

impl Default for Fabric {
    fn default() -> Self {
        Self::poly_cotton_broadcloth()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// cloth-core's `sheet-stiff` writes poly-cotton's numbers and the cell derivation down
    /// again (it cannot depend on this crate): they must stay what this preset gives.
    #[test]
    fn sheet_stiff_has_the_default_fabrics_cell_springs() {
        use cloth_core::scenes::{SHEET_STIFF_SPACING, poly_cotton, sheet_stiff_springs};
        let f = Fabric::poly_cotton_broadcloth();
        assert_eq!(f.areal_density_kg_m2, poly_cotton::AREAL_DENSITY_KG_M2);
        assert_eq!(f.stretch_n_per_m, poly_cotton::STRETCH_N_PER_M);
        assert_eq!(f.shear_n_per_m, poly_cotton::SHEAR_N_PER_M);
        assert_eq!(f.bending_n_m, poly_cotton::BENDING_N_M);
        assert_eq!(f.damping_s, poly_cotton::DAMPING_S);
        assert_eq!(G0, poly_cotton::BENDING_LENGTH_G);
        let h = SHEET_STIFF_SPACING;
        let mine = f.cell_springs(h, h, 1.0).grid();
        let theirs = sheet_stiff_springs(h);
        let close = |a: SpringParams, b: SpringParams| {
            (a.stiffness - b.stiffness).abs() <= 1e-12 * a.stiffness
                && (a.damping - b.damping).abs() <= 1e-12 * a.damping
        };
        assert!(
            close(mine.structural, theirs.structural),
            "{mine:?} {theirs:?}"
        );
        assert!(close(mine.shear, theirs.shear), "{mine:?} {theirs:?}");
        assert!(close(mine.bending, theirs.bending), "{mine:?} {theirs:?}");
    }

    #[test]
    fn presets_are_valid_and_ordered_by_weight() {
        for p in FabricPreset::ALL {
            Fabric::preset(p).validate().unwrap();
        }
        assert!(Fabric::chiffon().areal_density_kg_m2 < Fabric::satin().areal_density_kg_m2);
        assert!(Fabric::poly_cotton_broadcloth().grams_per_m2() - 110.0 < 1e-9);
        // 4 oz/yd² is about 136 g/m² (domain notes: 1 oz/yd² ≈ 33.9 g/m²)
        assert!((OZ_PER_YD2 * 1000.0 - 33.9).abs() < 0.1);
    }

    #[test]
    fn square_cell_springs_are_spacing_independent_except_bending() {
        let f = Fabric::quilting_cotton();
        let a = f.cell_springs(0.02, 0.02, 1.0);
        let b = f.cell_springs(0.01, 0.01, 1.0);
        assert!((a.shear.stiffness - f.shear_n_per_m).abs() < 1e-9);
        assert!((a.shear.stiffness - b.shear.stiffness).abs() < 1e-9);
        // E = k_struct + k_shear + 4 k_bend on a square grid
        let e = a.structural_u.stiffness + a.shear.stiffness + 4.0 * a.bending_u.stiffness;
        assert!((e - f.stretch_n_per_m).abs() < 1e-6);
        // bending springs scale as h^-4
        assert!((b.bending_u.stiffness / a.bending_u.stiffness - 16.0).abs() < 1e-9);
        assert!((a.structural_u.damping - a.structural_u.stiffness * f.damping_s).abs() < 1e-12);
    }

    #[test]
    fn bending_spring_energy_matches_continuum_at_the_bending_length() {
        let f = Fabric::satin();
        // the derivation is for small cells against the bending length (κh ≪ 1)
        let h = 0.002;
        let s = f.cell_springs(h, h, 1.0);
        let kappa = 1.0 / f.bending_length_m();
        // chord of an arc of length 2h at curvature kappa
        let chord = 2.0 / kappa * (kappa * h).sin();
        let delta = 2.0 * h - chord;
        let spring = 0.5 * s.bending_u.stiffness * delta * delta;
        let continuum = 0.5 * f.bending_n_m * kappa * kappa * h * h;
        assert!(
            (spring / continuum - 1.0).abs() < 0.01,
            "{spring} vs {continuum}"
        );
    }
}
