//! Plane finite-element model of a tooth section clamped at its root: the
//! tooth's own deflection (bending, shear, compression in plane elasticity)
//! in place of the thin-slice cantilever of `tooth::beam_compliance`.
//!
//! The section (`tooth::ToothSection`: heights x from the root along the
//! centre line, half-thicknesses y(x)) is meshed by biquadratic (9-node)
//! Lagrange quadrilaterals mapped on the strip |y| <= y(x), `nx` elements up
//! the tooth and `ny` across, clamped on the root line x = 0 (the body's
//! deformation is the foundation term, `body::Body`, loaded by the root
//! stresses). Plane strain or plane stress (`tooth::Material`). A load acts on
//! the flank y = -y(x) at the load's height, along (-sin a, cos a) (x, y): the
//! push of `body::root_load`. What the slice model needs of the tooth is the
//! displacement along the load of the centre-line point where the load line
//! crosses the centre line (Weber's reference of the contact term, Sainsot's
//! u_f): `SectionFe::compliance`, per unit width (mm^2/N). The responses of
//! that centre line to unit forces at every flank node are computed once
//! (one banded Cholesky factor, one solve per node and direction), so a load
//! anywhere is their exact FE combination by the flank's shape functions.
//!
//! Why: against an independent exact 2D FE of the same sections
//! (benchmarks/tooth_2d_fe.py), the cantilever's bending, shear (coefficient
//! 1.2) and compression over-predict the stubby teeth of face-gear drives
//! 1.2-2 times (pinion) and 1.4-3.9 times (face gear) at the centre line.
//!
//! Units: mm, N, MPa.

#![allow(clippy::needless_range_loop)]

use super::body::{lame, Band};
use super::tooth::{Material, SliceLoad, ToothSection};
use crate::error::{Error, Result};

/// Elements up the tooth and across it of the slice model's sections.
pub const DEFAULT_NX: usize = 16;
pub const DEFAULT_NY: usize = 4;

/// The clamped section and its centre-line responses to unit flank forces.
#[derive(Debug, Clone)]
pub struct SectionFe {
    height: f64,
    /// Node heights up the tooth (2 nx + 1, uniform).
    xs: Vec<f64>,
    /// resp[a][c][k]: displacement component k (0: x, 1: y) of centre-line
    /// node a' (index into xs) under a unit force along c at flank node a,
    /// stored as resp[(a * 2 + c) * 2 * nxn + a' * 2 + k].
    resp: Vec<f64>,
}

fn shape(xi: f64) -> ([f64; 3], [f64; 3]) {
    ([0.5 * xi * (xi - 1.0), 1.0 - xi * xi, 0.5 * xi * (xi + 1.0)], [xi - 0.5, -2.0 * xi, xi + 0.5])
}

impl SectionFe {
    pub fn new(section: &ToothSection, mat: Material, nx: usize, ny: usize) -> Result<SectionFe> {
        if !(1..=200).contains(&nx) || !(1..=50).contains(&ny) {
            return Err(Error::invalid("section mesh", (nx, ny), "nx in [1, 200] and ny in [1, 50] elements"));
        }
        let h = section.height();
        let (lam, mu) = lame(&mat);
        let nxn = 2 * nx + 1;
        let nyn = 2 * ny + 1;
        let xs: Vec<f64> = (0..nxn).map(|i| h * i as f64 / (nxn - 1) as f64).collect();
        let node = |i: usize, j: usize| i * nyn + j;
        let pos = |i: usize, j: usize| {
            let x = xs[i];
            [x, section.half_thickness_at(x) * (j as f64 / ny as f64 - 1.0)]
        };
        let ndof = 2 * nxn * nyn;
        let bw = 2 * (2 * nyn + 2) + 1;
        let mut k = Band::new(ndof, bw);
        let dm = [[lam + 2.0 * mu, lam, 0.0], [lam, lam + 2.0 * mu, 0.0], [0.0, 0.0, mu]];
        let gp = [-(0.6f64).sqrt(), 0.0, (0.6f64).sqrt()];
        let gw = [5.0 / 9.0, 8.0 / 9.0, 5.0 / 9.0];
        for ei in 0..nx {
            for ej in 0..ny {
                let ids: Vec<(usize, usize)> = (0..3).flat_map(|a| (0..3).map(move |b| (2 * ei + a, 2 * ej + b))).collect();
                let xy: Vec<[f64; 2]> = ids.iter().map(|&(i, j)| pos(i, j)).collect();
                let mut ke = [[0.0f64; 18]; 18];
                for (qa, &xa) in gp.iter().enumerate() {
                    for (qb, &xb) in gp.iter().enumerate() {
                        let (na, da) = shape(xa);
                        let (nb, db) = shape(xb);
                        // dN/dxi, dN/deta of the 9 nodes (a along x, b across)
                        let mut dxi = [0.0; 9];
                        let mut deta = [0.0; 9];
                        for a in 0..3 {
                            for b in 0..3 {
                                dxi[3 * a + b] = da[a] * nb[b];
                                deta[3 * a + b] = na[a] * db[b];
                            }
                        }
                        let mut jm = [[0.0; 2]; 2];
                        for n in 0..9 {
                            for c in 0..2 {
                                jm[0][c] += dxi[n] * xy[n][c];
                                jm[1][c] += deta[n] * xy[n][c];
                            }
                        }
                        let det = jm[0][0] * jm[1][1] - jm[0][1] * jm[1][0];
                        if !(det > 0.0) {
                            return Err(Error::Numerical { what: "section mesh".into(), detail: format!("element ({ei}, {ej}) not positive (det {det})") });
                        }
                        let inv = [[jm[1][1] / det, -jm[0][1] / det], [-jm[1][0] / det, jm[0][0] / det]];
                        let mut b = [[0.0f64; 18]; 3];
                        for n in 0..9 {
                            let gx = inv[0][0] * dxi[n] + inv[0][1] * deta[n];
                            let gy = inv[1][0] * dxi[n] + inv[1][1] * deta[n];
                            b[0][2 * n] = gx;
                            b[1][2 * n + 1] = gy;
                            b[2][2 * n] = gy;
                            b[2][2 * n + 1] = gx;
                        }
                        let wq = gw[qa] * gw[qb] * det;
                        for p in 0..18 {
                            for q in 0..=p {
                                let mut s = 0.0;
                                for r in 0..3 {
                                    for c in 0..3 {
                                        s += b[r][p] * dm[r][c] * b[c][q];
                                    }
                                }
                                ke[p][q] += wq * s;
                            }
                        }
                    }
                }
                for p in 0..18 {
                    let gp_ = 2 * node(ids[p / 2].0, ids[p / 2].1) + p % 2;
                    for q in 0..=p {
                        let gq = 2 * node(ids[q / 2].0, ids[q / 2].1) + q % 2;
                        if ke[p][q] != 0.0 {
                            k.add(gp_, gq, ke[p][q]);
                        }
                    }
                }
            }
        }
        for j in 0..nyn {
            k.pin(2 * node(0, j));
            k.pin(2 * node(0, j) + 1);
        }
        let f = k.factor()?;
        let jc = ny; // the centre line y = 0
        let mut resp = vec![0.0; nxn * 2 * 2 * nxn];
        let mut b = vec![0.0; ndof];
        for a in 1..nxn {
            for c in 0..2 {
                b.iter_mut().for_each(|v| *v = 0.0);
                b[2 * node(a, 0) + c] = 1.0;
                f.solve_factored(&mut b);
                let base = (a * 2 + c) * 2 * nxn;
                for i in 0..nxn {
                    resp[base + 2 * i] = b[2 * node(i, jc)];
                    resp[base + 2 * i + 1] = b[2 * node(i, jc) + 1];
                }
            }
        }
        Ok(SectionFe { height: h, xs, resp })
    }

    /// (element column, local coordinate in [-1, 1]) of height x on the node grid.
    fn locate(&self, x: f64) -> (usize, f64) {
        let ne = (self.xs.len() - 1) / 2;
        let t = (x / self.height).clamp(0.0, 1.0) * ne as f64;
        let e = (t.floor() as usize).min(ne - 1);
        (e, 2.0 * (t - e as f64) - 1.0)
    }

    /// Displacement along the load, per unit width (mm^2/N), of the
    /// centre-line point where the load line crosses the centre line (at
    /// u_f = height - offset tan(a), clamped to the tooth), the load on the
    /// flank y = -y(x) at its height, along (-sin a, cos a).
    pub fn compliance(&self, load: SliceLoad) -> f64 {
        let nxn = self.xs.len();
        let (sa, ca) = load.angle.sin_cos();
        let dir = [-sa, ca];
        let (el, xl) = self.locate(load.height_mm);
        let (nl, _) = shape(xl);
        let uf = load.height_mm - load.offset_mm * load.angle.tan();
        let (ec, xc) = self.locate(uf);
        let (nc, _) = shape(xc);
        let mut u = [0.0; 2];
        for a in 0..3 {
            let fa = 2 * el + a;
            for c in 0..2 {
                let w = nl[a] * dir[c];
                if w == 0.0 {
                    continue;
                }
                let base = (fa * 2 + c) * 2 * nxn;
                for b in 0..3 {
                    let i = 2 * ec + b;
                    for k in 0..2 {
                        u[k] += w * nc[b] * self.resp[base + 2 * i + k];
                    }
                }
            }
        }
        u[0] * dir[0] + u[1] * dir[1]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::stiffness::tooth::beam_compliance;

    #[test]
    fn a_slender_cantilever_is_timoshenkos_beam() {
        // Rectangular cantilever l = 80, 2c = 4 (l / t = 20), load square to the axis
        // on the face at the tip: the centre-line deflection is F l^3 / (3 E I) + F l / (k G A)
        // within the beam's error O((t / l)^2); the section FE and beam_compliance agree.
        let mat = Material { youngs_modulus_mpa: 206_800.0, poissons_ratio: 0.29, plane_strain: false };
        let (l, c) = (80.0, 2.0);
        let s = ToothSection::new(vec![0.0, l], vec![c, c]).unwrap();
        let load = SliceLoad { height_mm: l, offset_mm: c, angle: 0.0 };
        let fe = SectionFe::new(&s, mat, 40, 4).unwrap().compliance(load);
        let beam = beam_compliance(&s, load, mat).unwrap().total();
        assert!((fe / beam - 1.0).abs() < 0.01, "fe {fe} beam {beam}");
    }

    #[test]
    fn the_section_fe_converges() {
        let mat = Material { youngs_modulus_mpa: 206_800.0, poissons_ratio: 0.29, plane_strain: true };
        let s = ToothSection::new(vec![0.0, 6.0, 14.0], vec![5.5, 4.5, 2.0]).unwrap();
        let load = SliceLoad { height_mm: 9.0, offset_mm: 3.6, angle: 0.3 };
        let c1 = SectionFe::new(&s, mat, DEFAULT_NX, DEFAULT_NY).unwrap().compliance(load);
        let c2 = SectionFe::new(&s, mat, 2 * DEFAULT_NX, 2 * DEFAULT_NY).unwrap().compliance(load);
        let c4 = SectionFe::new(&s, mat, 4 * DEFAULT_NX, 4 * DEFAULT_NY).unwrap().compliance(load);
        assert!((c1 / c4 - 1.0).abs() < 0.01 && (c2 / c4 - 1.0).abs() < 0.003, "{c1} {c2} {c4}");
    }
}

