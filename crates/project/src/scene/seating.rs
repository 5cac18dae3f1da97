//! Seating the skirt as built on the avatar's rest capsules before the drape.
//!
//! The skirt is cut for the waist and hip ellipses of the skin; the capsules that enclose the
//! skin stand up to a few centimetres outside it. The stitched rows are seated just outside the
//! capsules ([`pattern::SkirtMesh::seat_rows`]) and the free points pushed out along the
//! capsule normals, each on its own: a row pushed 3 cm out while the free points next to it
//! are pushed less (or the other way) leaves short springs stretched to twice their rest length
//! and more. XPBD takes that in its stride; a force integrator (FB Euler) turns it into
//! hundreds of metres a second in the first frame, and those points pass through the capsules
//! (on the two-legged default avatar, 76 free points up to 11 cm inside after the drape).
//! [`seat_free_points`] therefore relaxes the stretched springs after the push, keeping every
//! free point outside the capsules: the cloth starts seated and unstretched.
//!
//! The waistband's free rings (the fold's edge above the first row, the rings between rows)
//! are placed from the seated rows before this, by `seat_rows` itself: pushed out one by one
//! here against rows pleated to the fabric's length and hung at its distance, the fold's edge
//! was crushed (its 1.3 cm threads of 75 N/m under the explicit integrators' cap at 30–45 % of
//! their rest length), and FB Euler's 1/1920 s step could not hold its light points (0.035 g):
//! 52 m/s in the first drape frame, 1,000 m/s after four, 100 mm into the capsules.
//! Below the waistband the relaxation also lengthens the structural and shear springs the push
//! left shorter than 90 % of their rest length (the default skirt's worst strain over 10 s
//! 1.24 % with it, 1.56 % without); in the waistband it does not (lengthened there, the fold's
//! edge was pushed through itself: 104 crossing triangle pairs after the drape).

use cloth_core::{Capsule, Cloth, PointState, SpringKind};
use glam::DVec3;

/// Passes of the push out of the capsules over every free point.
const PUSH_PASSES: usize = 4;

/// Relaxation passes over the stretched springs (each followed by a push out of the capsules).
/// A pass moves a correction about one spring along the cloth; 200 passes carry the rows' seat
/// across a ruffle. On the default project the seat left 166 springs stretched past twice their
/// rest length, and FB Euler's first drape frame threw 76 free points up to 11 cm into the
/// capsules; relaxed, none ends the drape or a frame of the dance inside the capsules or the skin
/// (`crates/project/tests/skin_contact.rs`).
const RELAX_PASSES: usize = 200;

/// Stretch (length / rest length − 1) the relaxation leaves a spring with at most, and the
/// shortening it leaves a structural or shear spring with at most: the seat's tearing (twice
/// the rest length and more) and crushing (a third of it) are taken out, what the drape itself
/// settles is left as it was, so the skirt hangs as it would from the seated rows.
const RELAXED_STRETCH: f64 = 0.1;

/// Moves every free point `i` of `cloth` that lies inside a capsule (or within `clearance` +
/// `stack[i]` of it, m; `stack` the point's layer offset, `SkirtMesh::stack_offsets`, missing
/// entries 0) out along that capsule's normal, then relaxes the springs the push (and the rows' seat)
/// left stretched past [`RELAXED_STRETCH`], and the structural and shear springs left shorter
/// by more than it, moving only free points, passing over the capsules after every pass so
/// that no free point ends inside one. Short bending springs are left alone (the pleats fold
/// them), and so are short springs with an end in `placed` (per point; the waistband, whose
/// free rings `SkirtMesh::seat_rows` placed in its pleats: lengthening pushed the fold's edge
/// through itself).
pub(super) fn seat_free_points(
    cloth: &mut Cloth,
    capsules: &[Capsule],
    clearance: f64,
    placed: &[bool],
    stack: &[f64],
) {
    let free: Vec<bool> = cloth
        .states()
        .iter()
        .map(|s| *s == PointState::Free)
        .collect();
    // (a, b, rest length, whether a shortened spring is lengthened too)
    let springs: Vec<(usize, usize, f64, bool)> = cloth
        .springs()
        .iter()
        .zip(cloth.spring_kinds())
        .map(|(s, k)| {
            let placed_end = |i: u32| placed.get(i as usize) == Some(&true);
            let lengthen = *k != SpringKind::Bending && !(placed_end(s.a) || placed_end(s.b));
            (s.a as usize, s.b as usize, s.rest_length, lengthen)
        })
        .collect();
    let x = cloth.positions_mut();
    push_out(x, &free, capsules, clearance, stack);
    for _ in 0..RELAX_PASSES {
        for &(a, b, rest, lengthen) in &springs {
            let (fa, fb) = (free[a], free[b]);
            if !(fa || fb) {
                continue;
            }
            let d = x[b] - x[a];
            let len = d.length();
            let most = rest * (1.0 + RELAXED_STRETCH);
            let least = rest * (1.0 - RELAXED_STRETCH);
            let goal = if len > most {
                most
            } else if lengthen && len < least && len > 1e-9 {
                least
            } else {
                continue;
            };
            let corr: DVec3 = d * ((len - goal) / len);
            match (fa, fb) {
                (true, true) => {
                    x[a] += 0.5 * corr;
                    x[b] -= 0.5 * corr;
                }
                (true, false) => x[a] += corr,
                _ => x[b] -= corr,
            }
        }
        push_out(x, &free, capsules, clearance, stack);
    }
}

/// [`PUSH_PASSES`] passes of pushing each free point `i` out of every capsule it is within
/// `clearance` + `stack[i]` of (m), along that capsule's normal: an outer layer's points stay
/// their layer's offset outside the inner layer's, as built (pushed to one clearance, three
/// layers lay on each other where the capsules bulge past the cut: 6,948 crossing triangle
/// pairs in the first drape frame of the default with `layers: 3`).
fn push_out(x: &mut [DVec3], free: &[bool], capsules: &[Capsule], clearance: f64, stack: &[f64]) {
    for (i, (x, &free)) in x.iter_mut().zip(free).enumerate() {
        if !free {
            continue;
        }
        let clearance = clearance + stack.get(i).copied().unwrap_or(0.0);
        for _ in 0..PUSH_PASSES {
            let mut moved = false;
            for c in capsules {
                let (sd, normal, _, _) = c.signed_distance(*x);
                if sd < clearance {
                    *x += normal * (clearance - sd);
                    moved = true;
                }
            }
            if !moved {
                break;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use cloth_core::{GridSprings, SpringParams};

    const CLEARANCE: f64 = 0.005;

    /// A skirt-like tube cut at the radius of a vertical capsule (0.10 m), its top row held
    /// 3 cm further out, as `seat_rows` leaves a row where the capsules bulge past its ring.
    fn seated_tube() -> (Cloth, Capsule) {
        let capsule = Capsule::new(DVec3::new(0.0, 0.0, 0.0), DVec3::new(0.0, 1.0, 0.0), 0.10);
        let (columns, rows) = (48, 12);
        let ring = |j: usize, i: usize| {
            let a = std::f64::consts::TAU * i as f64 / columns as f64;
            DVec3::new(0.10 * a.cos(), 0.9 - 0.013 * j as f64, 0.10 * a.sin())
        };
        let s = SpringParams::new(100.0);
        let springs = GridSprings {
            structural: s,
            shear: s,
            bending: s,
        };
        let mut cloth = Cloth::tube(columns, rows, ring, 0.001, springs);
        for i in 0..columns {
            cloth.attach(i as u32);
            let p = cloth.positions()[i];
            cloth.place(i as u32, DVec3::new(1.3 * p.x, p.y, 1.3 * p.z));
        }
        (cloth, capsule)
    }

    /// Largest stretch (length / rest length − 1) of the springs with a free end.
    fn max_free_stretch(cloth: &Cloth) -> f64 {
        let x = cloth.positions();
        let free = |i: u32| cloth.states()[i as usize] == PointState::Free;
        cloth
            .springs()
            .iter()
            .filter(|s| free(s.a) || free(s.b))
            .map(|s| (x[s.a as usize] - x[s.b as usize]).length() / s.rest_length - 1.0)
            .fold(0.0, f64::max)
    }

    #[test]
    fn seated_points_are_outside_the_capsules_and_the_seat_leaves_no_spring_torn() {
        let (mut pushed, capsule) = seated_tube();
        let (mut seated, _) = seated_tube();
        let free: Vec<bool> = pushed
            .states()
            .iter()
            .map(|s| *s == PointState::Free)
            .collect();
        push_out(pushed.positions_mut(), &free, &[capsule], CLEARANCE, &[]);
        seat_free_points(&mut seated, &[capsule], CLEARANCE, &[], &[]);
        let (torn, relaxed) = (max_free_stretch(&pushed), max_free_stretch(&seated));
        println!("pushed only: {torn:.3}; seated: {relaxed:.3}");
        // Pushed one by one, the ring under the held row hangs on springs stretched to twice
        // their rest length and more; seated, the stretch is shared with the rings below (whose
        // hoops must grow with the row: no seat leaves every spring at rest).
        assert!(torn > 1.0, "{torn}");
        assert!(relaxed < 0.5 * torn, "{relaxed}");
        for (x, s) in seated.positions().iter().zip(seated.states()) {
            if *s == PointState::Free {
                let sd = capsule.signed_distance(*x).0;
                assert!(
                    sd >= CLEARANCE - 1e-9,
                    "a free point {sd} m from the capsule"
                );
            }
        }
        // The held row did not move.
        let (before, _) = seated_tube();
        assert_eq!(&seated.positions()[..48], &before.positions()[..48]);
    }

    #[test]
    fn the_seat_lengthens_crushed_threads() {
        let (mut cloth, _) = seated_tube();
        // the held row back on its ring, the free ring below it pressed up against it (its
        // threads down from the row at a fifth of their rest length)
        let columns = 48;
        for i in 0..columns {
            let (p, q) = (cloth.positions()[i], cloth.positions()[columns + i]);
            cloth.place(i as u32, DVec3::new(p.x / 1.3, p.y, p.z / 1.3));
            cloth.positions_mut()[columns + i] = DVec3::new(q.x, p.y - 0.2 * 0.013, q.z);
        }
        let shortest = |cloth: &Cloth, pick: fn(SpringKind) -> bool| {
            let x = cloth.positions();
            cloth
                .springs()
                .iter()
                .zip(cloth.spring_kinds())
                .filter(|(_, k)| pick(**k))
                .map(|(s, _)| (x[s.a as usize] - x[s.b as usize]).length() / s.rest_length - 1.0)
                .fold(f64::INFINITY, f64::min)
        };
        let threads = |k: SpringKind| k != SpringKind::Bending;
        let crushed = shortest(&cloth, threads);
        assert!(crushed < -0.7, "{crushed}");
        seat_free_points(&mut cloth, &[], CLEARANCE, &[], &[]);
        let relaxed = shortest(&cloth, threads);
        println!("shortest thread: {crushed:.3} -> {relaxed:.3}");
        assert!(relaxed >= -RELAXED_STRETCH - 1e-3, "{relaxed}");
        // no spring left stretched past the bound either
        assert!(max_free_stretch(&cloth) <= RELAXED_STRETCH + 1e-3);
    }
}
