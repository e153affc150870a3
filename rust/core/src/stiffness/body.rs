//! The gear body under the stresses its teeth put on it at their roots:
//! the plane elastic body of a member (per unit face width) loaded through
//! the root segments of its teeth, and the rigid motion each root segment
//! then takes. Its self term is the fillet-foundation compliance of a tooth
//! (the quantity Sainsot, Velex & Duverger 2004 fitted for a ring); its
//! terms between teeth couple the teeth of a member through the body.
//!
//! # Bodies
//!
//! - `Body::ring`: an annulus of outer (root) radius b on a fixed bore of
//!   radius a (the pinion on its shaft);
//! - `Body::layer`: a flat layer of thickness h bonded to a rigid base,
//!   periodic along its surface with the period 2 pi R of the N teeth at
//!   radius R (the face gear's rim on its back plane, unrolled at R).
//!
//! Plane strain (a wide gear) or plane stress, isotropic (E, nu).
//!
//! # Root loads and root motions
//!
//! Tooth m's root is the segment |s| < S_f / 2 of the loaded surface centred
//! at theta_m = 2 pi m / N (arc length s; on the layer x = R theta). Its local
//! frame: x along the outward normal of the surface (e_r on the ring), y along
//! increasing theta (+x on the layer). A tooth passes its load to the body as
//! the root stresses of beam theory (Sainsot et al. 2004): for the resultant
//! (F_x, F_y, M) acting on the body (M about z through the segment centre),
//!
//! ```text
//! sigma_n(s) = F_x / S_f - 12 M s / S_f^3,   tau(s) = F_y / S_f.
//! ```
//!
//! The root segment of tooth m moves by its mean normal displacement w, its
//! mean tangential displacement u and its rotation
//! omega = -alpha + u / b (ring) or -alpha (layer), alpha the least-squares
//! slope of the normal displacement along s, (12 / S_f^3) int s u_n ds (a
//! rigid rotation of the ring moves its surface tangentially: u = omega b).
//! On the ring the radial tractions of M carry a tangential resultant
//! -M / b; M is applied with the uniform shear M / (b S_f) that cancels it,
//! so that it is a pure couple and omega its conjugate rotation.
//! `root_compliance` returns the 3 x 3 matrix G(m) mapping (F_x, F_y, M) on
//! tooth 0 to (w, u, omega) of tooth m, per unit width (mm^2/N, mm/N, 1/N).
//! By reciprocity G(m)^T = G(-m).
//!
//! # Solution: Fourier series around the body, exact in depth
//!
//! The root tractions are expanded in Fourier series in theta. Harmonic n
//! of each parity family (u_r = U(r) cos n theta, u_theta = V(r) sin n theta,
//! and the family turned by a quarter wave) is a plane-strain problem in the
//! radius alone (Michell's problem of the ring, solved here numerically):
//! the energy
//!
//! ```text
//! pi int [ (e_rr, e_tt) D (e_rr, e_tt) + mu g^2 ] r dr,
//! e_rr = U',  e_tt = (U + n V) / r,  g = V' - (n U + V) / r
//! ```
//!
//! (on the layer e_tt = k V, g = V' - k U with k = n / R and the weight R
//! for r) is minimised over U, V by quadratic finite elements in the
//! depth, graded towards the loaded surface on the harmonic's decay length
//! R / n and fixed at the bore (base) or, when deeper than 14 decay lengths,
//! at that depth (the field there is below e^-14 of the surface's). Beyond
//! harmonic `N_EXACT_RING` on the ring, and beyond the layer's table of
//! k h, each harmonic is the half-plane's, whose surface flexibility falls
//! as 1 / n; the series is summed to n theta_f = `SERIES_EXTENT` (theta_f =
//! S_f / 2 R; its terms fall as (n theta_f)^-3, the truncation below 1e-4).
//!
//! The segment means of each harmonic are closed forms (sinc of n theta_f
//! for the means, 2 (sin n theta_f / n^2 - theta_f cos n theta_f / n) for
//! the first moment), so G(m) is a sum over harmonics.
//!
//! Units: mm, N, MPa.

// Index loops over the band and the 3 x 3 blocks read as the formulas do.
#![allow(clippy::needless_range_loop)]

use super::tooth::{Material, SliceLoad};
use crate::error::{check_positive, Error, Result};
use std::f64::consts::PI;

/// Harmonics of the ring solved exactly (above: the half-plane's 1 / n law).
const N_EXACT_RING: usize = 400;
/// The series are summed up to n theta_f = this.
const SERIES_EXTENT: f64 = 150.0;
/// Layer table: k h from `KH_MIN` to `KH_MAX`, `KH_PER_DECADE` nodes a decade (log spaced).
const KH_MIN: f64 = 1e-4;
const KH_MAX: f64 = 40.0;
const KH_PER_DECADE: usize = 80;

/// Which plane body.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum BodyKind {
    /// Annulus on a fixed bore.
    Ring,
    /// Periodic layer on a rigid base.
    Layer,
}

/// Flexibility of one harmonic at the loaded surface: (U, V) = H (f_U, f_V),
/// f the generalised forces of the harmonic's (U, V) at the surface.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
struct Flex {
    uu: f64,
    uv: f64,
    vv: f64,
}

/// A member's plane body and its harmonic flexibilities.
#[derive(Debug, Clone)]
pub struct Body {
    pub kind: BodyKind,
    /// Ring: root (outer) radius b; layer: 0 (the radius is given per call), mm.
    pub radius_mm: f64,
    /// Ring: b - a; layer: h, mm.
    pub depth_mm: f64,
    pub n_teeth: u32,
    pub material: Material,
    /// n = 0: (U under f_U alone, V under f_V alone): the uniform harmonic.
    h0: (f64, f64),
    /// Ring: H_n for n = 1..=N_EXACT_RING (index n - 1). Layer: the
    /// dimensionless E k R H at the log-spaced k h of the table.
    table: Vec<Flex>,
}

/// Lame constants of the plane problem: (lambda, mu) with lambda replaced
/// by 2 lambda mu / (lambda + 2 mu) in plane stress.
pub(crate) fn lame(mat: &Material) -> (f64, f64) {
    let (e, nu) = (mat.youngs_modulus_mpa, mat.poissons_ratio);
    let mu = e / (2.0 * (1.0 + nu));
    let lam = e * nu / ((1.0 + nu) * (1.0 - 2.0 * nu));
    if mat.plane_strain {
        (lam, mu)
    } else {
        (2.0 * lam * mu / (lam + 2.0 * mu), mu)
    }
}

/// Symmetric banded matrix (lower band, `bw` sub-diagonals) and its
/// Cholesky solve.
pub(crate) struct Band {
    pub(crate) n: usize,
    pub(crate) bw: usize,
    pub(crate) a: Vec<f64>,
}

impl Band {
    pub(crate) fn new(n: usize, bw: usize) -> Band {
        Band { n, bw, a: vec![0.0; n * (bw + 1)] }
    }
    pub(crate) fn add(&mut self, i: usize, j: usize, v: f64) {
        let (i, j) = if i >= j { (i, j) } else { (j, i) };
        debug_assert!(i - j <= self.bw);
        self.a[i * (self.bw + 1) + (i - j)] += v;
    }
    pub(crate) fn at(&self, i: usize, j: usize) -> f64 {
        let (i, j) = if i >= j { (i, j) } else { (j, i) };
        if i - j > self.bw {
            0.0
        } else {
            self.a[i * (self.bw + 1) + (i - j)]
        }
    }
    /// Fix dof i: its row and column zero, its diagonal 1.
    pub(crate) fn pin(&mut self, i: usize) {
        let w = self.bw + 1;
        for j in i.saturating_sub(self.bw)..(i + self.bw + 1).min(self.n) {
            if j != i {
                let (a, b) = if i >= j { (i, j) } else { (j, i) };
                self.a[a * w + (a - b)] = 0.0;
            }
        }
        self.a[i * w] = 1.0;
    }
    /// In-place Cholesky factor L (lower band).
    pub(crate) fn factor(mut self) -> Result<Band> {
        let (n, bw) = (self.n, self.bw);
        let w = bw + 1;
        for i in 0..n {
            let j0 = i.saturating_sub(bw);
            for j in j0..=i {
                let mut s = self.at(i, j);
                let k0 = j0.max(j.saturating_sub(bw));
                for k in k0..j {
                    s -= self.a[i * w + (i - k)] * self.a[j * w + (j - k)];
                }
                if i == j {
                    if !(s > 0.0) {
                        return Err(Error::Numerical { what: "banded stiffness".into(), detail: "not positive definite".into() });
                    }
                    self.a[i * w] = s.sqrt();
                } else {
                    self.a[i * w + (i - j)] = s / self.a[j * w];
                }
            }
        }
        Ok(self)
    }
    /// Solve with a factor from `factor`, in place.
    pub(crate) fn solve_factored(&self, b: &mut [f64]) {
        let (n, bw) = (self.n, self.bw);
        let w = bw + 1;
        for i in 0..n {
            let mut s = b[i];
            for k in i.saturating_sub(bw)..i {
                s -= self.a[i * w + (i - k)] * b[k];
            }
            b[i] = s / self.a[i * w];
        }
        for i in (0..n).rev() {
            let mut s = b[i];
            for k in i + 1..(i + bw + 1).min(n) {
                s -= self.a[k * w + (k - i)] * b[k];
            }
            b[i] = s / self.a[i * w];
        }
    }
    /// Factor and solve each right-hand side.
    fn solve(self, rhs: &mut [Vec<f64>]) -> Result<()> {
        let f = self.factor()?;
        for b in rhs.iter_mut() {
            f.solve_factored(b);
        }
        Ok(())
    }
}

/// Surface flexibility of harmonic `n` (wavenumber `k` = n / radius on the
/// layer) of a body `depth` deep under a surface of radius `radius` (the
/// ring's b; the layer's R, which only scales the weight). `curved`: the
/// ring's strains; else the layer's. n = 0 returns (U under f_U, V under f_V)
/// in uu and vv (the two decoupled uniform problems).
fn harmonic(curved: bool, radius: f64, depth: f64, n: usize, k: f64, lam: f64, mu: f64) -> Result<Flex> {
    // Depths d from the surface (0) to the fixed end; radius rho = radius - d on the ring.
    let decay = if n == 0 { f64::INFINITY } else if curved { radius / n as f64 } else { 1.0 / k };
    let end = if 14.0 * decay < depth { 14.0 * decay } else { depth };
    let first = (decay.min(depth) / 12.0).min(end / 16.0);
    let cap = (decay / 3.0).min(depth / 12.0);
    let mut edges = vec![0.0];
    let mut h = first;
    while *edges.last().unwrap() < end * (1.0 - 1e-12) {
        let next = (edges.last().unwrap() + h).min(end);
        edges.push(next);
        h = (h * 1.2).min(cap.max(first));
    }
    // Merge a sliver at the end into the last element.
    if edges.len() > 2 {
        let m = edges.len();
        if edges[m - 1] - edges[m - 2] < 0.25 * (edges[m - 2] - edges[m - 3]) {
            edges.remove(m - 2);
        }
    }
    let ne = edges.len() - 1;
    let nodes = 2 * ne + 1;
    let ndof = 2 * nodes;
    let mut kmat = Band::new(ndof, 5);
    let nf = n as f64;
    let wn = if n == 0 { 2.0 * PI } else { PI };
    // 3-point Gauss on [-1, 1].
    let gp = [-(0.6f64).sqrt(), 0.0, (0.6f64).sqrt()];
    let gw = [5.0 / 9.0, 8.0 / 9.0, 5.0 / 9.0];
    for e in 0..ne {
        let (d0, d1) = (edges[e], edges[e + 1]);
        let len = d1 - d0;
        for q in 0..3 {
            let xi = gp[q];
            let d = d0 + 0.5 * (xi + 1.0) * len;
            let rho = if curved { radius - d } else { radius };
            let nshape = [0.5 * xi * (xi - 1.0), 1.0 - xi * xi, 0.5 * xi * (xi + 1.0)];
            // d/d(rho) = - d/d(d): dN/d(rho) = -(2 / len) dN/dxi
            let dshape = [-(xi - 0.5) * 2.0 / len, 2.0 * xi * 2.0 / len, -(xi + 0.5) * 2.0 / len];
            let wq = gw[q] * 0.5 * len * rho * wn;
            // Strain rows (e_rr, e_tt, g) per dof (U_a, V_a) of the element's nodes.
            let mut b = [[0.0f64; 6]; 3];
            for a in 0..3 {
                let (nu_, du) = (nshape[a], dshape[a]);
                if curved {
                    b[0][2 * a] = du;
                    b[1][2 * a] = nu_ / rho;
                    b[1][2 * a + 1] = nf * nu_ / rho;
                    b[2][2 * a] = -nf * nu_ / rho;
                    b[2][2 * a + 1] = du - nu_ / rho;
                } else {
                    b[0][2 * a] = du;
                    b[1][2 * a + 1] = k * nu_;
                    b[2][2 * a] = -k * nu_;
                    b[2][2 * a + 1] = du;
                }
            }
            let dm = [[lam + 2.0 * mu, lam, 0.0], [lam, lam + 2.0 * mu, 0.0], [0.0, 0.0, mu]];
            let base = 4 * e;
            for i in 0..6 {
                for j in 0..=i {
                    let mut s = 0.0;
                    for r in 0..3 {
                        for c in 0..3 {
                            s += b[r][i] * dm[r][c] * b[c][j];
                        }
                    }
                    if s != 0.0 {
                        kmat.add(base + i, base + j, wq * s);
                    }
                }
            }
        }
    }
    // The fixed end (last node) and, for n = 0, the dofs of no energy: pinned.
    kmat.pin(ndof - 2);
    kmat.pin(ndof - 1);
    if n == 0 {
        // Two decoupled problems: U (compression) and V (torsion / shear).
        let mut ku = Band::new(ndof, 5);
        ku.a.clone_from(&kmat.a);
        let mut kv = Band::new(ndof, 5);
        kv.a.clone_from(&kmat.a);
        for i in 0..nodes {
            ku.pin(2 * i + 1);
            kv.pin(2 * i);
        }
        let mut fu = vec![vec![0.0; ndof]];
        fu[0][0] = 1.0;
        ku.solve(&mut fu)?;
        let mut fv = vec![vec![0.0; ndof]];
        fv[0][1] = 1.0;
        kv.solve(&mut fv)?;
        return Ok(Flex { uu: fu[0][0], uv: 0.0, vv: fv[0][1] });
    }
    let mut f = vec![vec![0.0; ndof], vec![0.0; ndof]];
    f[0][0] = 1.0;
    f[1][1] = 1.0;
    kmat.solve(&mut f)?;
    Ok(Flex { uu: f[0][0], uv: 0.5 * (f[0][1] + f[1][0]), vv: f[1][1] })
}

impl Body {
    /// An annulus of root radius `root_radius_mm` on a fixed bore of
    /// `bore_radius_mm` (< root radius), `n_teeth` teeth.
    pub fn ring(root_radius_mm: f64, bore_radius_mm: f64, n_teeth: u32, material: Material) -> Result<Body> {
        check_positive("root_radius_mm", root_radius_mm)?;
        check_positive("bore_radius_mm", bore_radius_mm)?;
        if !(bore_radius_mm < root_radius_mm) {
            return Err(Error::invalid("bore_radius_mm", bore_radius_mm, "a radius below the root radius"));
        }
        check_material(&material, n_teeth)?;
        let (lam, mu) = lame(&material);
        let depth = root_radius_mm - bore_radius_mm;
        let h0 = harmonic(true, root_radius_mm, depth, 0, 0.0, lam, mu)?;
        let table = (1..=N_EXACT_RING)
            .map(|n| harmonic(true, root_radius_mm, depth, n, 0.0, lam, mu))
            .collect::<Result<Vec<_>>>()?;
        Ok(Body { kind: BodyKind::Ring, radius_mm: root_radius_mm, depth_mm: depth, n_teeth, material, h0: (h0.uu, h0.vv), table })
    }

    /// A layer `thickness_mm` thick on a rigid base carrying `n_teeth` teeth
    /// around the period 2 pi R (R given per call of `root_compliance`).
    pub fn layer(thickness_mm: f64, n_teeth: u32, material: Material) -> Result<Body> {
        check_positive("thickness_mm", thickness_mm)?;
        check_material(&material, n_teeth)?;
        let (lam, mu) = lame(&material);
        let h = thickness_mm;
        // Uniform harmonic per unit weight (R = 1); E k R H of the others at R = 1.
        let h0 = harmonic(false, 1.0, h, 0, 0.0, lam, mu)?;
        let decades = (KH_MAX / KH_MIN).log10();
        let count = (decades * KH_PER_DECADE as f64).round() as usize + 1;
        let e = material.youngs_modulus_mpa;
        let table = (0..count)
            .map(|i| {
                let kh = KH_MIN * 10f64.powf(decades * i as f64 / (count - 1) as f64);
                let k = kh / h;
                harmonic(false, 1.0, h, 1, k, lam, mu).map(|f| Flex { uu: f.uu * e * k, uv: f.uv * e * k, vv: f.vv * e * k })
            })
            .collect::<Result<Vec<_>>>()?;
        Ok(Body { kind: BodyKind::Layer, radius_mm: 0.0, depth_mm: h, n_teeth, material, h0: (h0.uu, h0.vv), table })
    }

    /// Flexibility of harmonic n >= 1 at surface radius `radius`.
    fn flex(&self, n: usize, radius: f64) -> Flex {
        match self.kind {
            BodyKind::Ring => {
                if n <= self.table.len() {
                    self.table[n - 1]
                } else {
                    let last = self.table[self.table.len() - 1];
                    let s = self.table.len() as f64 / n as f64;
                    Flex { uu: last.uu * s, uv: last.uv * s, vv: last.vv * s }
                }
            }
            BodyKind::Layer => {
                let k = n as f64 / radius;
                let kh = k * self.depth_mm;
                let m = self.table.len();
                let x = (kh / KH_MIN).log10() * (m - 1) as f64 / (KH_MAX / KH_MIN).log10();
                let t = if x <= 0.0 {
                    // thinner than the table: the first node's E k R H scaled as k h (the thin-layer limit)
                    let f = self.table[0];
                    let s = kh / KH_MIN;
                    Flex { uu: f.uu * s, uv: f.uv * s, vv: f.vv * s }
                } else if x >= (m - 1) as f64 {
                    self.table[m - 1]
                } else {
                    let i = x.floor() as usize;
                    let w = x - i as f64;
                    let (a, b) = (self.table[i], self.table[i + 1]);
                    Flex { uu: a.uu + w * (b.uu - a.uu), uv: a.uv + w * (b.uv - a.uv), vv: a.vv + w * (b.vv - a.vv) }
                };
                let s = 1.0 / (self.material.youngs_modulus_mpa * k * radius);
                Flex { uu: t.uu * s, uv: t.uv * s, vv: t.vv * s }
            }
        }
    }

    /// G(offset): (F_x, F_y, M) on tooth 0's root (root width `root_width_mm`)
    /// to (w, u, omega) of tooth `offset`'s root, per unit width (module
    /// doc). `radius_mm`: the surface radius (the ring's own root radius, or
    /// the layer's R).
    pub fn root_compliance(&self, radius_mm: f64, root_width_mm: f64, offset: i64) -> Result<[[f64; 3]; 3]> {
        Ok(self.root_compliances(radius_mm, root_width_mm, &[offset])?[0])
    }

    /// `root_compliance` for several offsets at once (one pass over the harmonics).
    pub fn root_compliances(&self, radius_mm: f64, root_width_mm: f64, offsets: &[i64]) -> Result<Vec<[[f64; 3]; 3]>> {
        check_positive("radius_mm", radius_mm)?;
        if self.kind == BodyKind::Ring && (radius_mm - self.radius_mm).abs() > 1e-9 * self.radius_mm {
            return Err(Error::invalid("radius_mm", radius_mm, &format!("the ring's root radius {} mm", self.radius_mm)));
        }
        let rs = radius_mm;
        let pitch = 2.0 * PI / self.n_teeth as f64;
        if !(root_width_mm > 0.0 && root_width_mm < pitch * rs) {
            return Err(Error::invalid("root_width_mm", root_width_mm, &format!("a width in (0, {:.4}) mm (the pitch)", pitch * rs)));
        }
        let sf = root_width_mm;
        let tf = 0.5 * sf / rs;
        let curved = self.kind == BodyKind::Ring;
        // Uniform harmonic: f_U = F_x, f_V = -F_y (u_theta = -V); the layer's h0 is per unit weight.
        let w0 = if curved { 1.0 } else { 1.0 / rs };
        let (hu0, hv0) = (self.h0.0 * w0, self.h0.1 * w0);
        let c12 = 12.0 * rs * rs / (sf * sf * sf);
        let n_max = ((SERIES_EXTENT / tf).ceil() as usize).max(4 * self.n_teeth as usize);
        // Per offset: columns F_x, F_y, M; rows w, u, alpha. Rotations (sin, cos) of n theta_m.
        let mut acc: Vec<[[f64; 3]; 3]> = offsets.iter().map(|_| [[hu0, 0.0, 0.0], [0.0, hv0, 0.0], [0.0; 3]]).collect();
        let steps: Vec<(f64, f64)> = offsets.iter().map(|&m| (m as f64 * pitch).sin_cos()).collect();
        let mut rot: Vec<(f64, f64)> = offsets.iter().map(|_| (0.0, 1.0)).collect();
        let (sf1, cf1) = tf.sin_cos();
        let (mut sfn, mut cfn) = (0.0f64, 1.0f64);
        for n in 1..=n_max {
            // sin/cos(n theta_f) and (n theta_m) by rotation, renormalised every 64 steps.
            (sfn, cfn) = (sfn * cf1 + cfn * sf1, cfn * cf1 - sfn * sf1);
            for (r, &(s1, c1)) in rot.iter_mut().zip(&steps) {
                *r = (r.0 * c1 + r.1 * s1, r.1 * c1 - r.0 * s1);
            }
            if n % 64 == 0 {
                let q = sfn.hypot(cfn);
                (sfn, cfn) = (sfn / q, cfn / q);
                for r in rot.iter_mut() {
                    let q = r.0.hypot(r.1);
                    *r = (r.0 / q, r.1 / q);
                }
            }
            let nf = n as f64;
            let sinc = sfn / (nf * tf);
            let jn = 2.0 * (sfn / (nf * nf) - tf * cfn / nf);
            let h = self.flex(n, rs);
            // cos family (u_r = U cos, u_theta = V sin), F_x: (U, V) = H (sinc, 0).
            // sin family (u_r = U sin, u_theta = -V cos), F_y: H (0, -sinc); M: H (-c12 J_n, 0).
            // Means at theta_m: w = sum (U^c cos + U^s sin) sinc, u = sum (V^c sin - V^s cos) sinc,
            // alpha = c12 sum (-U^c sin + U^s cos) J_n.
            let (uc_x, vc_x) = (h.uu * sinc, h.uv * sinc);
            let (us_y, vs_y) = (-h.uv * sinc, -h.vv * sinc);
            let (us_m, vs_m) = (-h.uu * c12 * jn, -h.uv * c12 * jn);
            for (g, &(smn, cmn)) in acc.iter_mut().zip(&rot) {
                g[0][0] += uc_x * cmn * sinc;
                g[1][0] += vc_x * smn * sinc;
                g[2][0] -= c12 * uc_x * smn * jn;
                g[0][1] += us_y * smn * sinc;
                g[1][1] -= vs_y * cmn * sinc;
                g[2][1] += c12 * us_y * cmn * jn;
                g[0][2] += us_m * smn * sinc;
                g[1][2] -= vs_m * cmn * sinc;
                g[2][2] += c12 * us_m * cmn * jn;
            }
        }
        // Rows (w, u, -alpha) are conjugate to the distributions of (F_x, F_y, M). On the ring
        // the normal tractions of M, radial, carry a tangential resultant -M / b: the moment is
        // applied with the uniform shear M / (b S_f) that cancels it (the F_y column's
        // distribution), and its conjugate rotation is omega = -alpha + u / b: G = P^T G' P
        // with P = [[1, 0, 0], [0, 1, 1 / b], [0, 0, 1]].
        let ib = if curved { 1.0 / rs } else { 0.0 };
        Ok(acc
            .iter()
            .map(|g| {
                let mut a = *g;
                for c in 0..3 {
                    a[2][c] = -g[2][c];
                }
                for row in a.iter_mut() {
                    row[2] += ib * row[1];
                }
                for c in 0..3 {
                    a[2][c] += ib * a[1][c];
                }
                a
            })
            .collect())
    }
}

/// The unit root load of a slice load: (F_x, F_y, M) per unit load in the
/// tooth's frame (x out of the root, y along the push: the bending component
/// F cos(a), the compression F sin(a) towards the root, the moment
/// F cos(a) u_f about the root centre, u_f = height - offset tan(a) where
/// the load line crosses the centre line, as in Sainsot et al.).
pub fn root_load(load: SliceLoad) -> [f64; 3] {
    let (sa, ca) = load.angle.sin_cos();
    let uf = load.height_mm - load.offset_mm * load.angle.tan();
    [-sa, ca, uf * ca]
}

/// a^T G b.
pub fn quad(a: &[f64; 3], g: &[[f64; 3]; 3], b: &[f64; 3]) -> f64 {
    (0..3).map(|i| (0..3).map(|j| a[i] * g[i][j] * b[j]).sum::<f64>()).sum()
}

impl Body {
    /// Fillet-foundation compliance of a tooth on this body (per unit
    /// width, along the load, mm^2/N): root_load^T G(0) root_load, the
    /// quantity Sainsot et al. fitted for a ring.
    pub fn foundation_compliance(&self, radius_mm: f64, root_width_mm: f64, load: SliceLoad) -> Result<f64> {
        let u = root_load(load);
        Ok(quad(&u, &self.root_compliance(radius_mm, root_width_mm, 0)?, &u))
    }
}

fn check_material(m: &Material, n_teeth: u32) -> Result<()> {
    check_positive("youngs_modulus_mpa", m.youngs_modulus_mpa)?;
    if !(m.poissons_ratio > -1.0 && m.poissons_ratio < 0.5) {
        return Err(Error::invalid("poissons_ratio", m.poissons_ratio, "a value in (-1, 0.5)"));
    }
    if n_teeth < 3 {
        return Err(Error::invalid("n_teeth", n_teeth, "an integer >= 3"));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn steel() -> Material {
        Material { youngs_modulus_mpa: 206_800.0, poissons_ratio: 0.29, plane_strain: true }
    }

    #[test]
    fn reciprocity_and_symmetry_of_the_ring_and_the_layer() {
        let ring = Body::ring(71.4375, 35.72, 25, steel()).unwrap();
        let layer = Body::layer(14.2875, 160, steel()).unwrap();
        for (body, r, sf) in [(&ring, 71.4375, 11.0), (&layer, 555.0, 10.0)] {
            let g0 = body.root_compliance(r, sf, 0).unwrap();
            let scale = g0[1][1];
            assert!(g0[0][1].abs() < 1e-9 * scale && g0[0][2].abs() < 1e-9 * scale * sf, "{g0:?}");
            for m in [1i64, 2] {
                let gp = body.root_compliance(r, sf, m).unwrap();
                let gm = body.root_compliance(r, sf, -m).unwrap();
                for i in 0..3 {
                    for j in 0..3 {
                        let (a, b) = (gp[i][j], gm[j][i]);
                        let unit = (g0[i][i] * g0[j][j]).sqrt();
                        assert!((a - b).abs() < 1e-6 * unit, "m {m} ({i},{j}): {a} vs {b}");
                    }
                }
            }
        }
    }

    #[test]
    fn a_thin_layer_under_uniform_traction_compresses_and_shears_as_one_dimension() {
        // All teeth loaded alike with a root as wide as the pitch is a uniform traction:
        // w = sigma h (1+nu)(1-2nu) / (E (1-nu)) (plane strain), u = tau h / mu.
        let (e, nu, h, n) = (206_800.0, 0.29, 5.0, 40u32);
        let layer = Body::layer(h, n, steel()).unwrap();
        let r = 300.0;
        let p = 2.0 * PI * r / n as f64;
        let sf = p * (1.0 - 1e-9);
        let mut w = 0.0;
        let mut u = 0.0;
        for m in -(n as i64) / 2..(n as i64) / 2 {
            let g = layer.root_compliance(r, sf, m).unwrap();
            w += g[0][0];
            u += g[1][1];
        }
        let (sigma, tau) = (1.0 / sf, 1.0 / sf);
        let w_exact = sigma * h * (1.0 + nu) * (1.0 - 2.0 * nu) / (e * (1.0 - nu));
        let u_exact = tau * h * 2.0 * (1.0 + nu) / e;
        assert!((w / w_exact - 1.0).abs() < 2e-3, "{w} vs {w_exact}");
        assert!((u / u_exact - 1.0).abs() < 2e-3, "{u} vs {u_exact}");
    }
}
