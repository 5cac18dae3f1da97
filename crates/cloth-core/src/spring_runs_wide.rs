//! The spring force loop of [`crate::spring_runs`] compiled for the widest vector unit the
//! processor has, chosen once at run time: AVX-512 (eight f64 lanes), AVX2 (four), or the
//! SSE2 baseline (two) that every x86-64 processor has. Other architectures take the baseline.
//!
//! The environment variable `HULA_CAD_VECTOR_WIDTH` (`baseline`, `avx2`, `avx512`) caps the
//! choice, so that one width can be measured against another with one build.
//!
//! The wide versions are the same Rust code (the block sweep is written so that the compiler
//! vectorises it), compiled with the wider instruction set enabled: the same IEEE operations
//! (add, multiply, divide, square root, all correctly rounded; Rust contracts nothing into
//! fused multiply-adds), so the forces are bit for bit those of the baseline (tested).

use crate::spring_runs::SpringRuns;
use glam::DVec3;

/// The vector unit the force loop runs on.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, PartialOrd, Ord)]
pub(crate) enum Width {
    /// SSE2 (or the architecture's baseline).
    #[default]
    Baseline,
    /// AVX2.
    Avx2,
    /// AVX-512 (foundation).
    Avx512,
}

/// The environment variable that caps the width (`baseline`, `avx2` or `avx512`; for
/// measuring one against another, or to step around a processor's fault).
pub(crate) const WIDTH_VAR: &str = "HULA_CAD_VECTOR_WIDTH";

impl Width {
    /// The widest this processor runs, at most the one [`WIDTH_VAR`] names.
    pub(crate) fn detect() -> Self {
        let widest = Self::widest();
        let cap = match std::env::var(WIDTH_VAR).as_deref() {
            Ok("baseline") | Ok("sse2") => Self::Baseline,
            Ok("avx2") => Self::Avx2,
            _ => Self::Avx512,
        };
        widest.min(cap)
    }

    /// The widest this processor runs.
    fn widest() -> Self {
        #[cfg(target_arch = "x86_64")]
        {
            if std::arch::is_x86_feature_detected!("avx512f") {
                return Self::Avx512;
            }
            if std::arch::is_x86_feature_detected!("avx2") {
                return Self::Avx2;
            }
        }
        Self::Baseline
    }

    /// Whether this processor runs it.
    #[cfg(test)]
    pub(crate) fn available(self) -> bool {
        match self {
            Self::Baseline => true,
            #[cfg(target_arch = "x86_64")]
            Self::Avx2 => std::arch::is_x86_feature_detected!("avx2"),
            #[cfg(target_arch = "x86_64")]
            Self::Avx512 => std::arch::is_x86_feature_detected!("avx512f"),
            #[cfg(not(target_arch = "x86_64"))]
            _ => false,
        }
    }
}

/// Adds the forces of `runs` into `out` on the vector unit `width` (which the caller has
/// checked this processor runs: [`Width::detect`]); `DAMPED` as in [`SpringRuns::add_scalar`].
#[inline]
pub(crate) fn add<const DAMPED: bool>(
    width: Width,
    runs: &SpringRuns,
    pos: &[DVec3],
    vel: &[DVec3],
    out: &mut [DVec3],
) {
    match width {
        #[cfg(target_arch = "x86_64")]
        // SAFETY: `width` came from `Width::detect`, so the processor runs AVX-512F.
        Width::Avx512 => unsafe { add_avx512::<DAMPED>(runs, pos, vel, out) },
        #[cfg(target_arch = "x86_64")]
        // SAFETY: `width` came from `Width::detect`, so the processor runs AVX2.
        Width::Avx2 => unsafe { add_avx2::<DAMPED>(runs, pos, vel, out) },
        _ => runs.add_scalar::<DAMPED>(pos, vel, out),
    }
}

/// The loop with AVX2 enabled (the baseline's code, inlined and vectorised four lanes wide).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn add_avx2<const DAMPED: bool>(
    runs: &SpringRuns,
    pos: &[DVec3],
    vel: &[DVec3],
    out: &mut [DVec3],
) {
    runs.add_scalar::<DAMPED>(pos, vel, out);
}

/// The loop with AVX-512F enabled (eight lanes).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
unsafe fn add_avx512<const DAMPED: bool>(
    runs: &SpringRuns,
    pos: &[DVec3],
    vel: &[DVec3],
    out: &mut [DVec3],
) {
    runs.add_scalar::<DAMPED>(pos, vel, out);
}
