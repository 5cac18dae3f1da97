//! A flat rectangular sheet of a fabric, meshed like the skirt (masses from the areal density,
//! springs from [`Fabric::cell_springs`] with the boundary rows carrying half a cell): for drape
//! tests and fabric swatches in the GUI.

use crate::fabric::{Fabric, half_params};
use cloth_core::{Cloth, SpringKind, SpringParams};
use glam::DVec3;

/// A sheet of `size_u` × `size_v` m from `origin` along the unit directions `u_dir`, `v_dir`,
/// with points at most `spacing` m apart. Point (i, j) has index `j * nu + i`. Returns the cloth
/// and `(nu, nv)`.
pub fn fabric_sheet(
    fabric: &Fabric,
    origin: DVec3,
    u_dir: DVec3,
    v_dir: DVec3,
    size_u: f64,
    size_v: f64,
    spacing: f64,
) -> (Cloth, usize, usize) {
    let nu = ((size_u / spacing - 1e-9).ceil() as usize).max(1) + 1;
    let nv = ((size_v / spacing - 1e-9).ceil() as usize).max(1) + 1;
    let (du, dv) = (size_u / (nu - 1) as f64, size_v / (nv - 1) as f64);
    let c = fabric.cell_springs(du, dv, 1.0);
    let mut cloth = Cloth::new();
    let w = |i: usize, n: usize| if i == 0 || i + 1 == n { 0.5 } else { 1.0 };
    for j in 0..nv {
        for i in 0..nu {
            let m = fabric.areal_density_kg_m2 * du * dv * w(i, nu) * w(j, nv);
            cloth.add_point(
                origin + u_dir * (i as f64 * du) + v_dir * (j as f64 * dv),
                m,
            );
        }
    }
    let id = |i: usize, j: usize| (j * nu + i) as u32;
    // Springs `step` points along u and along v from each point (structural 1, bending 2); a
    // spring along the boundary carries half a cell.
    let along = |cloth: &mut Cloth, step: usize, kind: SpringKind, cu, cv| {
        let edge = |j: usize, n: usize, p: SpringParams| {
            if j == 0 || j + 1 == n {
                half_params(p)
            } else {
                p
            }
        };
        let (ru, rv) = (step as f64 * du, step as f64 * dv);
        for j in 0..nv {
            for i in 0..nu {
                if i + step < nu {
                    cloth.add_spring_with_rest(
                        id(i, j),
                        id(i + step, j),
                        kind,
                        edge(j, nv, cu),
                        ru,
                    );
                }
                if j + step < nv {
                    cloth.add_spring_with_rest(
                        id(i, j),
                        id(i, j + step),
                        kind,
                        edge(i, nu, cv),
                        rv,
                    );
                }
            }
        }
    };
    along(
        &mut cloth,
        1,
        SpringKind::Structural,
        c.structural_u,
        c.structural_v,
    );
    let d = (du * du + dv * dv).sqrt();
    for j in 0..nv - 1 {
        for i in 0..nu - 1 {
            cloth.add_spring_with_rest(id(i, j), id(i + 1, j + 1), SpringKind::Shear, c.shear, d);
            cloth.add_spring_with_rest(id(i + 1, j), id(i, j + 1), SpringKind::Shear, c.shear, d);
        }
    }
    along(&mut cloth, 2, SpringKind::Bending, c.bending_u, c.bending_v);
    (cloth, nu, nv)
}
