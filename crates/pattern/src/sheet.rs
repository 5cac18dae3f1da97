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
    let edge =
        |j: usize, n: usize, p: SpringParams| if j == 0 || j + 1 == n { half_params(p) } else { p };
    for j in 0..nv {
        for i in 0..nu {
            if i + 1 < nu {
                cloth.add_spring_with_rest(
                    id(i, j),
                    id(i + 1, j),
                    SpringKind::Structural,
                    edge(j, nv, c.structural_u),
                    du,
                );
            }
            if j + 1 < nv {
                cloth.add_spring_with_rest(
                    id(i, j),
                    id(i, j + 1),
                    SpringKind::Structural,
                    edge(i, nu, c.structural_v),
                    dv,
                );
            }
        }
    }
    let d = (du * du + dv * dv).sqrt();
    for j in 0..nv - 1 {
        for i in 0..nu - 1 {
            cloth.add_spring_with_rest(id(i, j), id(i + 1, j + 1), SpringKind::Shear, c.shear, d);
            cloth.add_spring_with_rest(id(i + 1, j), id(i, j + 1), SpringKind::Shear, c.shear, d);
        }
    }
    for j in 0..nv {
        for i in 0..nu {
            if i + 2 < nu {
                cloth.add_spring_with_rest(
                    id(i, j),
                    id(i + 2, j),
                    SpringKind::Bending,
                    edge(j, nv, c.bending_u),
                    2.0 * du,
                );
            }
            if j + 2 < nv {
                cloth.add_spring_with_rest(
                    id(i, j),
                    id(i, j + 2),
                    SpringKind::Bending,
                    edge(i, nu, c.bending_v),
                    2.0 * dv,
                );
            }
        }
    }
    (cloth, nu, nv)
}
