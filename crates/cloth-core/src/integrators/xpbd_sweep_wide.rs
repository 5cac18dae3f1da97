//! XPBD's one-iteration block sweep ([`BlockSweep::project_once`]) compiled for the widest
//! vector unit the processor has, chosen once at run time as the force loop's is
//! ([`crate::spring_runs_wide`]: AVX-512, AVX2 or the SSE2 baseline, capped by its environment
//! variable `HULA_CAD_VECTOR_WIDTH`).
//!
//! The tiled sweep takes at most AVX2 (`xpbd_tiles::sweep_width`: AVX-512 measured slower).
//! The same Rust code compiled with the wider instruction set enabled: the same IEEE
//! operations (no fused multiply-adds), so the positions are bit for bit the baseline's
//! (tested).

use super::xpbd::BlockSweep;
use crate::spring_runs_wide::Width;
use glam::DVec3;

/// [`BlockSweep::project_once`] on the vector unit `width` (which the caller has from
/// [`Width::detect`], so the processor runs it).
#[inline]
pub(super) fn project_once(
    width: Width,
    sweep: &BlockSweep,
    w: &[f64],
    prev: &[DVec3],
    pos: &mut [DVec3],
    h: f64,
) {
    match width {
        #[cfg(target_arch = "x86_64")]
        // SAFETY: `width` came from `Width::detect`, so the processor runs AVX-512F.
        Width::Avx512 => unsafe { project_avx512(sweep, w, prev, pos, h) },
        #[cfg(target_arch = "x86_64")]
        // SAFETY: `width` came from `Width::detect`, so the processor runs AVX2.
        Width::Avx2 => unsafe { project_avx2(sweep, w, prev, pos, h) },
        _ => sweep.project_once(w, prev, pos, h),
    }
}

/// The sweep with AVX2 enabled (the baseline's code, inlined and vectorised four lanes wide).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn project_avx2(sweep: &BlockSweep, w: &[f64], prev: &[DVec3], pos: &mut [DVec3], h: f64) {
    sweep.project_once(w, prev, pos, h);
}

/// The sweep with AVX-512F enabled (eight lanes).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
unsafe fn project_avx512(sweep: &BlockSweep, w: &[f64], prev: &[DVec3], pos: &mut [DVec3], h: f64) {
    sweep.project_once(w, prev, pos, h);
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::forces::SpringSet;
    use crate::scenes;

    #[test]
    fn every_vector_width_gives_the_baseline_positions_bit_for_bit() {
        // a tube stretched and jittered, so that every spring projects (damped ones too)
        let (mut cloth, _, _) = scenes::pau_tube(48, 12, 0.03);
        for (i, p) in cloth.positions_mut().iter_mut().enumerate() {
            let k = i as f64;
            *p = *p * 1.01 + DVec3::new((k * 0.7).sin(), (k * 1.3).cos(), (k * 0.1).sin()) * 1e-3;
        }
        let set = SpringSet::new(&cloth);
        let sweep = BlockSweep::from_classes(set.classes(), cloth.len());
        let w: Vec<f64> = cloth.masses().iter().map(|m| 1.0 / m).collect();
        let prev: Vec<DVec3> = cloth.positions().iter().map(|p| *p * 0.999).collect();
        let run = |width: Width| {
            let mut pos = cloth.positions().to_vec();
            for _ in 0..3 {
                project_once(width, &sweep, &w, &prev, &mut pos, 1.0 / 600.0);
            }
            pos
        };
        let baseline = run(Width::Baseline);
        assert_ne!(baseline, cloth.positions());
        for width in [Width::Avx2, Width::Avx512] {
            if width.available() {
                assert!(run(width) == baseline, "{width:?}");
            } else {
                println!("{width:?}: not on this processor, not compared");
            }
        }
    }
}
