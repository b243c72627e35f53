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
use crate::stress::{MohrCoulomb, StressField};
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

/// The drift direction at one point from `psi`, `grad p` and the body force
/// (units of `f_g`). Returns `None` where the drift is undefined.
#[inline]
pub fn drift_at(mat: &MohrCoulomb, psi: f64, gpx: f64, gpy: f64, body: (f64, f64)) -> Option<(f64, f64)> {
    let c2 = mat.phi.cos().powi(2);
    let fx = body.0 - c2 * gpx;
    let fy = body.1 - c2 * gpy;
    // -(I + s R(2 psi)) F = -(sigma / p) F
    let v = -(limit_stress(1.0, mat.s(), psi) * Vec2::new(fx, fy));
    let (vx, vy) = (v.x, v.y);
    let norm = vx.hypot(vy);
    let scale = body.0.hypot(body.1) + c2 * gpx.hypot(gpy);
    if !(norm > UNDEFINED_TOL * scale) || scale == 0.0 {
        None
    } else {
        Some((vx / norm, vy / norm))
    }
}

/// Drift field from a gridded stress field and a uniform body force `body`
/// (units of `f_g`; gravity is `(0, -1)`).
pub fn drift_field(grid: &Grid, mat: &MohrCoulomb, stress: &StressField, body: (f64, f64)) -> Result<DriftField> {
    drift_field_masked(grid, mat, stress, body, None, GradientRule::Central, None)
}

/// Drift field on a masked grid with a chosen gradient rule: cells outside the
/// material (`mask[k] == false`) get `d = 0` and are not counted as undefined; their
/// `(p, psi)` values are ignored (they may be anything finite). `shocks` flags the jump
/// cells of the stress field, kept out of the `grad p` stencils
/// ([`gradient_excluding_shocks`]); `None` differences across everything.
pub fn drift_field_masked(
    grid: &Grid,
    mat: &MohrCoulomb,
    stress: &StressField,
    body: (f64, f64),
    mask: Option<&[bool]>,
    rule: GradientRule,
    shocks: Option<&[bool]>,
) -> Result<DriftField> {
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
    // overwrite the gradient in place with the drift
    let undefined: usize = dx
        .par_chunks_mut(grid.nx)
        .zip(dy.par_chunks_mut(grid.nx))
        .enumerate()
        .map(|(j, (rx, ry))| {
            let mut u = 0;
            for i in 0..grid.nx {
                if !on(j * grid.nx + i) {
                    rx[i] = 0.0;
                    ry[i] = 0.0;
                    continue;
                }
                match drift_at(mat, stress.psi[j * grid.nx + i], rx[i], ry[i], body) {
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
        .sum();
    Ok(DriftField { dx, dy, undefined })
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
            let d = drift_field_masked(&g, &m, &st, (0.0, -1.0), None, GradientRule::Limited, None).unwrap();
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

    #[test]
    fn zero_force_is_undefined() {
        let m = MohrCoulomb::from_degrees(30.0).unwrap();
        assert!(drift_at(&m, 0.4, 0.0, 0.0, (0.0, 0.0)).is_none());
    }
}
