//! # pattern
//!
//! The pa'u as the costume maker designs it, and everything made from the design:
//! - [`design`]: [`PauDesign`] (panel, waistband rows, elastic, layers, ruffle, tiers) and its
//!   validation, which names the offending field;
//! - [`body`]: the body measurements a design needs and the waist/hip ellipses;
//! - [`cutlist`]: derived row heights, elastic lengths, gather ratio, pieces and yardage;
//! - [`fabric`]: fabric presets with physical parameters and their spacing-aware mapping to
//!   spring constants;
//! - [`print`]: procedural and imported prints with a physical repeat size;
//! - [`mesh`]: the cloth-core tube built from a design ([`build_cloth`]);
//! - [`tiered`]: a second design, the gathered tiered skirt, expressed through the pa'u's parts;
//! - [`sheet`]: a flat sheet of a fabric (drape tests, swatches);
//! - [`cutplan`]: the 1:1 SVG cut plan;
//! - [`units`]: cm / inch / yard for people (everything inside is metres).

pub mod body;
pub mod cutlist;
pub mod cutplan;
pub mod design;
pub mod fabric;
pub mod mesh;
pub mod print;
pub mod sheet;
pub mod tiered;
pub mod units;

pub use body::{BodyMeasurements, Ellipse, WaistBody};
pub use cutlist::{CutPiece, PatternSummary, PauLayout, RowLayout, RowSummary, TierLayout};
pub use cutplan::cut_plan_svg;
pub use design::{DesignError, FinishedLength, HemTier, PauDesign, Waistband};
pub use fabric::{CellSprings, Fabric, FabricPreset};
pub use mesh::{MeshResolution, RenderMesh, RowRing, RowScratch, SkirtMesh, build_cloth};
pub use print::{
    PrintError, PrintPattern, PrintSpec, PrintTexture, Rgb, VerticalRepeat, render_print,
    render_print_in,
};
pub use sheet::fabric_sheet;
pub use tiered::TieredSkirt;
pub use units::UnitSystem;
