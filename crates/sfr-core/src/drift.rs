//! Spot drift from the fluidisation force projected on the slip lines
//! (the paper's eqs. `fnet` and `bias`, theory §3).
//!
//! `F_net ∝ F_body - cos²(phi) grad p`; the drift is minus `F_net` projected on both
//! slip-line directions `n(psi ± eps)` and summed with equal weight, then normalised.
//! The sum equals `-(sigma/p) F_net = -(I + sin(phi) R(2 psi)) F_net`, which is the
//! form used here: it does not divide by `p`, so it stays defined where `p = 0`.

use crate::error::{all_finite, Result};
use crate::mesh::Grid;
use crate::stress::tensor::{limit_stress, Vec2};
use crate::stress::{HoopClosure, MohrCoulomb, StressField};
use rayon::prelude::*;

/// A unit drift field per cell, with the cells where it is undefined.
#[derive(Debug, Clone, PartialEq)]
pub struct DriftField {
    /// `x` component of the drift direction (dimensionless, |d| = 1 or 0).
    pub dx: Vec<f64>,
    /// `y` component.
    pub dy: Vec<f64>,
    /// Number of cells where `|sigma F_net|` vanished: there `d = 0` and the spot
    /// equation is pure diffusion.
    pub undefined: usize,
}

/// Relative size below which `|(sigma/p) F_net|` counts as zero (times the scale of
/// `|F_body| + cos² phi |grad p|`).
pub const UNDEFINED_TOL: f64 = 1e-12;

/// Gradient of a cell field: central differences inside, second-order one-sided
/// differences on the outermost cells (first order when a direction has 2 cells).
pub fn gradient(grid: &Grid, f: &[f64]) -> Result<(Vec<f64>, Vec<f64>)> {
    grid.check_field("field", f)?;
    let (nx, ny, h) = (grid.nx, grid.ny, grid.h);
    let mut gx = vec![0.0; grid.len()];
    let mut gy = vec![0.0; grid.len()];
    // derivative of samples a(0..n) at k (n >= 2)
    #[inline]
    fn d1(a0: f64, a1: f64, a2: f64, n: usize, k: usize, h: f64) -> f64 {
        // (a0, a1, a2) are the three samples the stencil at k needs, in order
        if n == 2 {
            (a1 - a0) / h
        } else if k == 0 {
            (-3.0 * a0 + 4.0 * a1 - a2) / (2.0 * h)
        } else if k == n - 1 {
            (a0 - 4.0 * a1 + 3.0 * a2) / (2.0 * h)
        } else {
            (a2 - a0) / (2.0 * h)
        }
    }
    // indices of the three samples used at k
    #[inline]
    fn taps(n: usize, k: usize) -> (usize, usize, usize) {
        if n == 2 {
            (0, 1, 1)
        } else if k == 0 {
            (0, 1, 2)
        } else if k == n - 1 {
            (n - 3, n - 2, n - 1)
        } else {
            (k - 1, k, k + 1)
        }
    }
    gx.par_chunks_mut(nx).zip(gy.par_chunks_mut(nx)).enumerate().for_each(|(j, (rx, ry))| {
        let row = &f[j * nx..(j + 1) * nx];
        let (ja, jb, jc) = taps(ny, j);
        for i in 0..nx {
            let (ia, ib, ic) = taps(nx, i);
            rx[i] = d1(row[ia], row[ib], row[ic], nx, i, h);
            ry[i] = d1(f[ja * nx + i], f[jb * nx + i], f[jc * nx + i], ny, j, h);
        }
    });
    Ok((gx, gy))
}

/// How `grad p` is differenced for the drift.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum GradientRule {
    /// Central differences (second order; a stress jump of size `Δp` gives a gradient
    /// `Δp / 2h` that grows without bound under refinement).
    #[default]
    Central,
    /// Monotonised-central limited slopes `minmod(2 a, 2 b, (a + b)/2)` of the two
    /// one-sided differences `a`, `b`: second order where `p` is smooth and monotone,
    /// and across a stress discontinuity at most twice the smaller one-sided slope, so
    /// the gradient (hence the drift jump) stays bounded as the grid is refined.
    Limited,
}

/// Gradient of a cell field on a masked grid: only material cells (`mask[k]`) are
/// used. Where both neighbours along a direction are material the rule combines the
/// two one-sided differences; where one is, the one-sided difference is used; where
/// none is, the component is 0. Non-material cells get 0.
pub fn gradient_masked(
    grid: &Grid,
    f: &[f64],
    mask: Option<&[bool]>,
    rule: GradientRule,
) -> Result<(Vec<f64>, Vec<f64>)> {
    grid.check_field("field", f)?;
    if let Some(m) = mask {
        if m.len() != grid.len() {
            return Err(crate::error::SfrError::Shape(format!(
                "mask has {} values, the grid has {} cells",
                m.len(),
                grid.len()
            )));
        }
    }
    if mask.is_none() && rule == GradientRule::Central {
        return gradient(grid, f);
    }
    let (nx, ny, h) = (grid.nx, grid.ny, grid.h);
    let on = |k: usize| mask.is_none_or(|m| m[k]);
    let combine = |a: Option<f64>, b: Option<f64>| -> f64 {
        match (a, b) {
            (Some(a), Some(b)) => match rule {
                GradientRule::Central => 0.5 * (a + b),
                GradientRule::Limited => {
                    if a * b <= 0.0 {
                        0.0
                    } else {
                        let m = (2.0 * a.abs()).min(2.0 * b.abs()).min(0.5 * (a + b).abs());
                        m * a.signum()
                    }
                }
            },
            (Some(a), None) | (None, Some(a)) => a,
            (None, None) => 0.0,
        }
    };
    let mut gx = vec![0.0; grid.len()];
    let mut gy = vec![0.0; grid.len()];
    gx.par_chunks_mut(nx).zip(gy.par_chunks_mut(nx)).enumerate().for_each(|(j, (rx, ry))| {
        for i in 0..nx {
            let k = j * nx + i;
            if !on(k) {
                continue;
            }
            let w = (i > 0 && on(k - 1)).then(|| (f[k] - f[k - 1]) / h);
            let e = (i + 1 < nx && on(k + 1)).then(|| (f[k + 1] - f[k]) / h);
            let s = (j > 0 && on(k - nx)).then(|| (f[k] - f[k - nx]) / h);
            let n = (j + 1 < ny && on(k + nx)).then(|| (f[k + nx] - f[k]) / h);
            rx[i] = combine(w, e);
            ry[i] = combine(s, n);
        }
    });
    Ok((gx, gy))
}

/// Gradient of a cell field that does not difference across stress discontinuities:
/// cells flagged in `shocks` (the jump cells of a shock-capturing stress solver), and
/// their neighbours (the captured jump's tails), are left out of every stencil, so the cells beside a shock band use one-sided
/// differences from their own side; each shock cell takes the mean gradient of the
/// material, non-shock cells within `SHOCK_REACH` cells along its row and column
/// (the limited gradient if there are none). The drift then jumps across a shock by the
/// difference of the two sides' drifts, bounded whatever the cell size, instead of
/// following the `jump / (band width)` gradient inside the band.
pub fn gradient_excluding_shocks(
    grid: &Grid,
    f: &[f64],
    mask: Option<&[bool]>,
    rule: GradientRule,
    shocks: &[bool],
) -> Result<(Vec<f64>, Vec<f64>)> {
    if shocks.len() != grid.len() {
        return Err(crate::error::SfrError::Shape(format!(
            "shock flags have {} values, the grid has {} cells",
            shocks.len(),
            grid.len()
        )));
    }
    let on = |k: usize| mask.is_none_or(|m| m[k]);
    let (nx, ny) = (grid.nx, grid.ny);
    // the captured jump has tails one cell beyond the flagged core: dilate by one cell
    let mut band = shocks.to_vec();
    for j in 0..ny {
        for i in 0..nx {
            let k = j * nx + i;
            if shocks[k] {
                if i > 0 {
                    band[k - 1] = true;
                }
                if i + 1 < nx {
                    band[k + 1] = true;
                }
                if j > 0 {
                    band[k - nx] = true;
                }
                if j + 1 < ny {
                    band[k + nx] = true;
                }
            }
        }
    }
    let shocks = &band;
    let smooth: Vec<bool> = (0..grid.len()).map(|k| on(k) && !shocks[k]).collect();
    let (mut gx, mut gy) = gradient_masked(grid, f, Some(&smooth), rule)?;
    let (fx, fy) = gradient_masked(grid, f, mask, rule)?;
    for j in 0..ny {
        for i in 0..nx {
            let k = j * nx + i;
            if !(on(k) && shocks[k]) {
                continue;
            }
            let (mut sx, mut sy, mut n) = (0.0, 0.0, 0usize);
            let mut take = |q: usize| {
                if smooth[q] {
                    sx += gx[q];
                    sy += gy[q];
                    n += 1;
                }
            };
            for d in 1..=SHOCK_REACH {
                if i >= d {
                    take(k - d);
                }
                if i + d < nx {
                    take(k + d);
                }
                if j >= d {
                    take(k - d * nx);
                }
                if j + d < ny {
                    take(k + d * nx);
                }
            }
            (gx[k], gy[k]) = if n > 0 { (sx / n as f64, sy / n as f64) } else { (fx[k], fy[k]) };
        }
    }
    Ok((gx, gy))
}

/// Cells searched on each side of a shock cell for smooth gradients.
pub const SHOCK_REACH: usize = 4;

/// Whether the net force on a fluidised cell of an axisymmetric grid carries the hoop
/// term (theory §9.3): the force of the cell's two azimuthal faces, which adds
/// `(sigma_theta - p cos² phi) / r` to the radial component of `F_body - cos² phi grad p`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Hash)]
pub enum HoopForce {
    /// The meridional force only, `F_body - cos² phi grad p`, exactly as in the plane
    /// (the default: the hoop term is singular on the axis, theory §9.3).
    #[default]
    Meridional,
    /// The meridional force plus the hoop term, with `sigma_theta` from the closure.
    Included(HoopClosure),
}

/// The hoop term of the net force (theory §9.3): `(sigma_theta - p cos² phi) / r`, radial,
/// at radius `r > 0` with mean stress `p`.
#[inline]
pub fn hoop_force(mat: &MohrCoulomb, closure: HoopClosure, p: f64, r: f64) -> f64 {
    (closure.hoop_stress(mat, p) - p * mat.phi.cos().powi(2)) / r
}

/// The drift direction at one point from `psi`, `grad p` and the body force
/// (units of `f_g`). Returns `None` where the drift is undefined.
#[inline]
pub fn drift_at(mat: &MohrCoulomb, psi: f64, gpx: f64, gpy: f64, body: (f64, f64)) -> Option<(f64, f64)> {
    DriftConsts::new(mat, body).at(psi, gpx, gpy)
}

/// The constants of [`drift_at`] and [`drift_at_hoop`] for one material and body
/// force, computed once per field instead of once per cell (the same values, so the
/// same drift bit for bit).
#[derive(Debug, Clone, Copy)]
struct DriftConsts {
    c2: f64,
    s: f64,
    body: (f64, f64),
    body_norm: f64,
}

impl DriftConsts {
    fn new(mat: &MohrCoulomb, body: (f64, f64)) -> Self {
        DriftConsts { c2: mat.phi.cos().powi(2), s: mat.s(), body, body_norm: body.0.hypot(body.1) }
    }

    /// [`drift_at`].
    #[inline]
    fn at(&self, psi: f64, gpx: f64, gpy: f64) -> Option<(f64, f64)> {
        let fx = self.body.0 - self.c2 * gpx;
        let fy = self.body.1 - self.c2 * gpy;
        let scale = self.body_norm + self.c2 * (gpx * gpx + gpy * gpy).sqrt();
        unit_drift(self.s, psi, fx, fy, scale)
    }

    /// [`drift_at_hoop`].
    #[inline]
    fn at_hoop(&self, psi: f64, gpx: f64, gpy: f64, fr: f64) -> Option<(f64, f64)> {
        let fx = self.body.0 - self.c2 * gpx + fr;
        let fy = self.body.1 - self.c2 * gpy;
        let scale = self.body_norm + self.c2 * (gpx * gpx + gpy * gpy).sqrt() + fr.abs();
        unit_drift(self.s, psi, fx, fy, scale)
    }
}

/// [`drift_at`] with an extra force `fr` along `x` (the hoop term [`hoop_force`] of an
/// axisymmetric cell, `x = r`) added to `F_body - cos² phi grad p`.
#[inline]
pub fn drift_at_hoop(mat: &MohrCoulomb, psi: f64, gpx: f64, gpy: f64, body: (f64, f64), fr: f64) -> Option<(f64, f64)> {
    DriftConsts::new(mat, body).at_hoop(psi, gpx, gpy, fr)
}

/// `-(sigma/p) F` normalised, `None` where it is below [`UNDEFINED_TOL`] times `scale`.
#[inline]
fn unit_drift(s: f64, psi: f64, fx: f64, fy: f64, scale: f64) -> Option<(f64, f64)> {
    // -(I + s R(2 psi)) F = -(sigma / p) F (s = sin phi)
    let v = -(limit_stress(1.0, s, psi) * Vec2::new(fx, fy));
    let (vx, vy) = (v.x, v.y);
    // not `hypot`: it guards against an overflow these components cannot reach, at
    // several times the cost
    let norm = (vx * vx + vy * vy).sqrt();
    if !(norm > UNDEFINED_TOL * scale) || scale == 0.0 {
        None
    } else {
        Some((vx / norm, vy / norm))
    }
}

/// Drift field from a gridded stress field and a uniform body force `body`
/// (units of `f_g`; gravity is `(0, -1)`).
pub fn drift_field(grid: &Grid, mat: &MohrCoulomb, stress: &StressField, body: (f64, f64)) -> Result<DriftField> {
    drift_field_masked(grid, mat, stress, body, None, GradientRule::Central, None, HoopForce::Meridional)
}

/// Drift field on a masked grid with a chosen gradient rule: cells outside the
/// material (`mask[k] == false`) get `d = 0` and are not counted as undefined; their
/// `(p, psi)` values are ignored (they may be anything finite). `shocks` flags the jump
/// cells of the stress field, kept out of the `grad p` stencils
/// ([`gradient_excluding_shocks`]); `None` differences across everything. `hoop` adds
/// the hoop term of the net force ([`HoopForce::Included`], axisymmetric grids only:
/// refused naming `hoop_force` on a planar one).
#[allow(clippy::too_many_arguments)]
pub fn drift_field_masked(
    grid: &Grid,
    mat: &MohrCoulomb,
    stress: &StressField,
    body: (f64, f64),
    mask: Option<&[bool]>,
    rule: GradientRule,
    shocks: Option<&[bool]>,
    hoop: HoopForce,
) -> Result<DriftField> {
    if hoop != HoopForce::Meridional && !grid.is_axisymmetric() {
        return Err(crate::error::SfrError::invalid(
            "hoop_force",
            "'included'",
            "'meridional' on a planar grid (the hoop force exists on axisymmetric grids only)",
        ));
    }
    grid.check_field("p", &stress.p)?;
    grid.check_field("psi", &stress.psi)?;
    all_finite("p", &stress.p)?;
    all_finite("psi", &stress.psi)?;
    all_finite("body", &[body.0, body.1])?;
    let (mut dx, mut dy) = match shocks {
        Some(sh) => gradient_excluding_shocks(grid, &stress.p, mask, rule, sh)?,
        None => gradient_masked(grid, &stress.p, mask, rule)?,
    };
    let on = |k: usize| mask.is_none_or(|m| m[k]);
    // overwrite the gradient in place with the drift (one monomorphised loop per hoop
    // option: the planar path is the loop it always was)
    let dc = DriftConsts::new(mat, body);
    let undefined = match hoop {
        HoopForce::Meridional => {
            overwrite_with_drift(grid, &mut dx, &mut dy, on, |k, _, gx, gy| dc.at(stress.psi[k], gx, gy))
        }
        HoopForce::Included(c) => overwrite_with_drift(grid, &mut dx, &mut dy, on, |k, i, gx, gy| {
            let fr = hoop_force(mat, c, stress.p[k], grid.xc(i));
            dc.at_hoop(stress.psi[k], gx, gy, fr)
        }),
    };
    Ok(DriftField { dx, dy, undefined })
}

/// Replaces the gradient `(gx, gy)` of every material cell (`on`) by `drift(k, i, gx, gy)`
/// (0 where undefined, counted; 0 off the material).
fn overwrite_with_drift(
    grid: &Grid,
    dx: &mut [f64],
    dy: &mut [f64],
    on: impl Fn(usize) -> bool + Sync,
    drift: impl Fn(usize, usize, f64, f64) -> Option<(f64, f64)> + Sync,
) -> usize {
    dx.par_chunks_mut(grid.nx)
        .zip(dy.par_chunks_mut(grid.nx))
        .enumerate()
        .map(|(j, (rx, ry))| {
            let mut u = 0;
            for i in 0..grid.nx {
                let k = j * grid.nx + i;
                if !on(k) {
                    rx[i] = 0.0;
                    ry[i] = 0.0;
                    continue;
                }
                match drift(k, i, rx[i], ry[i]) {
                    Some((a, b)) => {
                        rx[i] = a;
                        ry[i] = b;
                    }
                    None => {
                        rx[i] = 0.0;
                        ry[i] = 0.0;
                        u += 1;
                    }
                }
            }
            u
        })
        .sum()
}

/// The slip-line directions `(psi - eps, psi + eps)` at one point (radians from `+x`).
pub fn slip_angles(mat: &MohrCoulomb, psi: f64) -> (f64, f64) {
    (psi - mat.eps(), psi + mat.eps())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::stress::active_silo;

    #[test]
    fn silo_drift_is_upward() {
        let g = Grid::new(8, 10, 0.5, -2.0, 0.0).unwrap();
        for phi in [10.0, 30.0, 50.0, 80.0] {
            let m = MohrCoulomb::from_degrees(phi).unwrap();
            let st = active_silo(&g, &m, 5.0).unwrap();
            let d = drift_field(&g, &m, &st, (0.0, -1.0)).unwrap();
            assert_eq!(d.undefined, 0);
            for k in 0..g.len() {
                assert!(d.dx[k].abs() < 1e-13 && (d.dy[k] - 1.0).abs() < 1e-13);
            }
        }
    }

    #[test]
    fn projection_identity() {
        // Sum of the projections of -F on both slip lines equals -(sigma/p) F.
        let m = MohrCoulomb::from_degrees(27.0).unwrap();
        for &(psi, fx, fy) in &[(0.3, 0.2, -1.0), (1.2, -0.7, 0.4), (-0.9, 1.0, 1.0)] {
            let (a, b) = slip_angles(&m, psi);
            let mut sx = 0.0;
            let mut sy = 0.0;
            for t in [a, b] {
                let (nx, ny) = (t.cos(), t.sin());
                let proj = -(fx * nx + fy * ny);
                sx += proj * nx;
                sy += proj * ny;
            }
            let d = drift_at(&m, psi, 0.0, 0.0, (fx, fy)).unwrap();
            let nrm = sx.hypot(sy);
            assert!((sx / nrm - d.0).abs() < 1e-12 && (sy / nrm - d.1).abs() < 1e-12);
        }
    }

    #[test]
    fn heap_drift_matches_spec() {
        // Heap frame: gravity f_g (sin phi, -cos phi), psi = -eps, p = zeta/cos(phi), zeta = -y.
        let m = MohrCoulomb::from_degrees(30.0).unwrap();
        let (s, c) = m.phi.sin_cos();
        let body = (s, -c);
        let gpy = -1.0 / c; // dp/dy with zeta = -y
        let d = drift_at(&m, -m.eps(), 0.0, gpy, body).unwrap();
        let (ex, ey) = (-(1.0 + s * s), s * c);
        let n = ex.hypot(ey);
        assert!((d.0 - ex / n).abs() < 1e-12 && (d.1 - ey / n).abs() < 1e-12, "{d:?}");
    }

    #[test]
    fn limited_gradient_keeps_a_jump_bounded() {
        // p = y + jump * H(x - x_s): central differences give a gradient ~ jump / 2h in
        // the two cells next to the jump (unbounded under refinement), the limited rule
        // at most 2x the smooth slope (here 0 in x), so the drift stays that of gravity.
        let m = MohrCoulomb::from_degrees(30.0).unwrap();
        for n in [16usize, 64] {
            let h = 8.0 / n as f64;
            let g = Grid::new(n, n, h, 0.0, 0.0).unwrap();
            let mut p = vec![0.0; g.len()];
            for j in 0..n {
                for i in 0..n {
                    p[g.idx(i, j)] = 10.0 - g.yc(j) + if g.xc(i) > 4.0 { 3.0 } else { 0.0 };
                }
            }
            let (cx, _) = gradient_masked(&g, &p, None, GradientRule::Central).unwrap();
            let (lx, ly) = gradient_masked(&g, &p, None, GradientRule::Limited).unwrap();
            let cmax = cx.iter().fold(0.0f64, |a, b| a.max(b.abs()));
            let lmax = lx.iter().fold(0.0f64, |a, b| a.max(b.abs()));
            assert!((cmax - 3.0 / (2.0 * h)).abs() < 1e-9, "{cmax}");
            assert!(lmax == 0.0, "{lmax}");
            assert!(ly.iter().all(|v| (v + 1.0).abs() < 1e-12));
            let st = StressField { p, psi: vec![std::f64::consts::FRAC_PI_2; g.len()] };
            let d =
                drift_field_masked(&g, &m, &st, (0.0, -1.0), None, GradientRule::Limited, None, HoopForce::Meridional)
                    .unwrap();
            assert!(d.dx.iter().all(|v| v.abs() < 1e-12));
        }
    }

    #[test]
    fn masked_gradient_is_one_sided_at_the_mask() {
        let g = Grid::new(6, 5, 0.5, 0.0, 0.0).unwrap();
        let f: Vec<f64> = (0..g.len()).map(|k| 2.0 * g.xc(k % 6) - 3.0 * g.yc(k / 6)).collect();
        let mut mask = vec![true; g.len()];
        mask[g.idx(3, 2)] = false;
        let (gx, gy) = gradient_masked(&g, &f, Some(&mask), GradientRule::Limited).unwrap();
        for k in 0..g.len() {
            if mask[k] {
                assert!((gx[k] - 2.0).abs() < 1e-12 && (gy[k] + 3.0).abs() < 1e-12);
            } else {
                assert!(gx[k] == 0.0 && gy[k] == 0.0);
            }
        }
    }

    /// The hoop term by an independent route: the normal force on a ring-sector cell
    /// `[r1, r2] x [z1, z2] x [-a/2, a/2]` integrated over its six faces in 3D Cartesian
    /// components (normal stress `p cos² phi` on the four meridional faces, `sigma_theta`
    /// on the two azimuthal ones), over the cell volume, tends to
    /// `-cos² phi grad p + (sigma_theta - p cos² phi)/r e_r` as the cell shrinks
    /// (second order about its centre).
    #[test]
    fn hoop_term_is_the_force_of_the_azimuthal_faces() {
        let m = MohrCoulomb::from_degrees(30.0).unwrap();
        let c2 = m.phi.cos().powi(2);
        // a smooth, non-trivial mean stress
        let p = |r: f64, z: f64| 4.0 + 0.7 * r - 0.3 * z + 0.2 * r * z + 0.1 * r * r;
        let gp = |r: f64, z: f64| (0.7 + 0.2 * z + 0.2 * r, -0.3 + 0.2 * r);
        for closure in [HoopClosure::Active, HoopClosure::Converging] {
            let (rc, zc) = (1.3, 2.1);
            let mut errs = Vec::new();
            for size in [0.2, 0.1, 0.05] {
                let (r1, r2, z1, z2, a) = (rc - size / 2.0, rc + size / 2.0, zc - size / 2.0, zc + size / 2.0, size);
                // Gauss-Legendre, 3 points per direction (exact to degree 5)
                let gl =
                    [(-0.774_596_669_241_483_4, 5.0 / 9.0), (0.0, 8.0 / 9.0), (0.774_596_669_241_483_4, 5.0 / 9.0)];
                let q = |lo: f64, hi: f64, f: &dyn Fn(f64) -> f64| -> f64 {
                    gl.iter().map(|(x, w)| w * f(0.5 * (lo + hi) + 0.5 * (hi - lo) * x)).sum::<f64>() * 0.5 * (hi - lo)
                };
                let (mut fx, mut fz) = (0.0, 0.0);
                // radial faces r = r1, r2: outward normal ±(cos t, sin t, 0), area r dt dz
                for (r, sgn) in [(r1, -1.0), (r2, 1.0)] {
                    fx -= sgn * q(-a / 2.0, a / 2.0, &|t| t.cos() * q(z1, z2, &|z| c2 * p(r, z)) * r);
                }
                // axial faces z = z1, z2: normal ±e_z, area r dr dt
                for (z, sgn) in [(z1, -1.0), (z2, 1.0)] {
                    fz -= sgn * a * q(r1, r2, &|r| c2 * p(r, z) * r);
                }
                // azimuthal faces t = ±a/2: outward normals ±e_t(±a/2), x components
                // -sin(a/2) each: the pair's traction -sigma_t n sums to +2 sin(a/2) ∫ sigma_t
                let st = q(r1, r2, &|r| q(z1, z2, &|z| closure.hoop_stress(&m, p(r, z))));
                fx += 2.0 * (a / 2.0).sin() * st;
                let vol = a * q(r1, r2, &|r| r) * (z2 - z1);
                let (gr, gz) = gp(rc, zc);
                let want_x = -c2 * gr + hoop_force(&m, closure, p(rc, zc), rc);
                let want_z = -c2 * gz;
                errs.push((fx / vol - want_x).abs().max((fz / vol - want_z).abs()));
            }
            let orders: Vec<f64> = errs.windows(2).map(|w| (w[0] / w[1]).log2()).collect();
            eprintln!("hoop term ({closure:?}): cell force vs formula {errs:?}, orders {orders:.2?}");
            assert!(orders.iter().all(|o| *o > 1.8) && errs[2] < 1e-3, "{errs:?}");
        }
    }

    #[test]
    fn hoop_force_in_the_active_cylinder_and_on_the_axis() {
        // active state p = (H - z)/(1 + s), psi = pi/2: F_net = (-p s (1 - s)/r, -s), so
        // the drift is along ((1 - s)² p / r, 1 + s): outward, and radial on the axis
        let g = Grid::axisymmetric(8, 10, 0.5, 0.0, 0.0).unwrap();
        let m = MohrCoulomb::from_degrees(30.0).unwrap();
        let s = m.s();
        let st = active_silo(&g, &m, 20.0).unwrap();
        let mer =
            drift_field_masked(&g, &m, &st, (0.0, -1.0), None, GradientRule::Central, None, HoopForce::Meridional)
                .unwrap();
        assert!(mer.dx.iter().all(|v| v.abs() < 1e-13) && mer.dy.iter().all(|v| (v - 1.0).abs() < 1e-13));
        let inc = HoopForce::Included(HoopClosure::Active);
        let d = drift_field_masked(&g, &m, &st, (0.0, -1.0), None, GradientRule::Central, None, inc).unwrap();
        for j in 0..g.ny {
            for i in 0..g.nx {
                let k = g.idx(i, j);
                let (ex, ey) = ((1.0 - s).powi(2) * st.p[k] / g.xc(i), 1.0 + s);
                let n = ex.hypot(ey);
                assert!((d.dx[k] - ex / n).abs() < 1e-12 && (d.dy[k] - ey / n).abs() < 1e-12, "{i} {j}");
            }
        }
        // toward the axis the included drift turns radial (|d_r| -> 1 as r -> 0): the term
        // is singular there (sigma_theta - p cos² phi = -p s (1 - s) != 0 on the axis)
        let fine = Grid::axisymmetric(64, 4, 1.0 / 64.0, 0.0, 0.0).unwrap();
        let st = active_silo(&fine, &m, 20.0).unwrap();
        let d = drift_field_masked(&fine, &m, &st, (0.0, -1.0), None, GradientRule::Central, None, inc).unwrap();
        assert!(d.dx[0] > 0.9999 && d.dx[0] > d.dx[63], "{} {}", d.dx[0], d.dx[63]);
        // a planar grid has no hoop force
        let planar = Grid::new(8, 10, 0.5, 0.0, 0.0).unwrap();
        let st = active_silo(&planar, &m, 20.0).unwrap();
        let e =
            drift_field_masked(&planar, &m, &st, (0.0, -1.0), None, GradientRule::Central, None, inc).err().unwrap();
        assert!(matches!(e, crate::error::SfrError::InvalidParameter { name: "hoop_force", .. }), "{e}");
    }

    #[test]
    fn zero_force_is_undefined() {
        let m = MohrCoulomb::from_degrees(30.0).unwrap();
        assert!(drift_at(&m, 0.4, 0.0, 0.0, (0.0, 0.0)).is_none());
    }
}
