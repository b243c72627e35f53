//! Convolution with the 3D spot influence function on an axisymmetric `(r, z)` grid
//! (theory §9.4).
//!
//! The field is meridional and independent of the azimuth: `u = u_r(r, z) e_r + u_z(r, z) e_z`.
//! Its Cartesian components `(u_r cos θ, u_r sin θ, u_z)` are convolved with the 3D kernel
//! ([`Kernel::Disk`]: the ball `6/(π L_s³) H(L_s/2 − |x|)`; [`Kernel::Gaussian`]:
//! `(2/(π L_s²))^{3/2} exp(−2|x|²/L_s²)`), and the azimuthal integral is done exactly. At a
//! target `(r, 0, z)` (azimuth 0, no loss of generality) the result is
//!
//! `u_z(r, z) = ∫∫ K0(r, r', z' − z) u_z(r', z') r' dr' dz'`,
//! `u_r(r, z) = ∫∫ K1(r, r', z' − z) u_r(r', z') r' dr' dz'`,
//!
//! with `K0 = ∫ w dθ'` and `K1 = ∫ w cos θ' dθ'` over the source ring (`r' >= 0` covers the
//! material across the axis, at azimuth `θ + π`; the axis is not a boundary). The `y`
//! component vanishes by symmetry. In closed form ([`RingKernel::at`]):
//! - ball: the ring lies in the ball for `|θ'| < θ_m`, `cos θ_m = (r² + r'² + Δz² − R²)/(2 r r')`
//!   (`R = L_s/2`, clamped to `[−1, 1]`): `K0 = w₀ 2θ_m`, `K1 = w₀ 2 sin θ_m`;
//! - Gaussian: `K0 = w₀ 2π e^{−2((r − r')² + Δz²)/L_s²} I0e(4 r r'/L_s²)` and the same with
//!   `I1e` for `K1` (exponentially scaled Bessel functions, no overflow at large `r`). The
//!   kernel is cut where the ring's nearest point is more than [`GAUSSIAN_CUTOFF`]` L_s` away
//!   (meridional distance; the 2D code's disk cut, in the meridional plane).
//!
//! `K1 = 0` at `r = 0` (odd symmetry: `u_r` of the convolved field vanishes on the axis).
//!
//! ## Discretisation
//! `u~` is constant on each cell (a ring of rectangular section). The weight of source cell
//! `[r_a, r_b] × [z_a, z_b]` for the target at a cell centre is the exact integral of
//! `K r'` over the cell ([`RingKernel::integrate`]): nested Gauss–Legendre, split in `r'`
//! where the kernel's support edge (and, for the ball, the edge of the region where whole
//! rings lie in the ball) crosses the line, and in `z'` where those edges cross the cell's
//! sides, each piece after the substitution `s = a + (b − a)(3u² − 2u³)` that removes the
//! square-root behaviour at the edges. The weights of a target sum to the continuous
//! integral (1 for the ball, checked to 1e-13); the result is then normalised per output
//! cell by the `K0` weights it sees, as in the planar code: `u = W*(χ u~)/W0*χ` with `χ` the
//! material-and-bath indicator, so a uniform vertical translation is reproduced to
//! round-off. The kernel is invariant in `z`: per output column the weights are stored once
//! per `(input column, |Δj|)` and applied directly, tap by tap, in parallel over rows.

use crate::error::{positive, Result, SfrError};
use crate::oned::gauss_legendre;
use crate::velocity::{kernel_half_width, Kernel, Window, GAUSSIAN_CUTOFF};
use rayon::prelude::*;
use std::f64::consts::PI;
use std::sync::OnceLock;

/// Gauss–Legendre points per piece of each nested integral.
const NQ: usize = 20;

/// Largest number of stored weights (both components), 256 MiB.
pub const MAX_AXI_WEIGHTS: usize = 1 << 25;

fn nodes() -> &'static (Vec<f64>, Vec<f64>) {
    static GL: OnceLock<(Vec<f64>, Vec<f64>)> = OnceLock::new();
    GL.get_or_init(|| {
        // on [0, 1], composed with the smoothing substitution x = 3u² − 2u³
        let (x, w) = gauss_legendre(NQ);
        let mut pts = Vec::with_capacity(NQ);
        let mut wts = Vec::with_capacity(NQ);
        for (xi, wi) in x.iter().zip(&w) {
            let u = 0.5 * (xi + 1.0);
            pts.push(u * u * (3.0 - 2.0 * u));
            wts.push(0.5 * wi * 6.0 * u * (1.0 - u));
        }
        (pts, wts)
    })
}

/// `e^{−x} I0(x)` for `x >= 0` (power series below 25, the asymptotic series above, both
/// to a few ulps).
pub fn bessel_i0e(x: f64) -> f64 {
    bessel_ie(0, x)
}

/// `e^{−x} I1(x)` for `x >= 0` (as [`bessel_i0e`]).
pub fn bessel_i1e(x: f64) -> f64 {
    bessel_ie(1, x)
}

fn bessel_ie(n: u32, x: f64) -> f64 {
    let x = x.abs();
    if x < 25.0 {
        let q = 0.25 * x * x;
        let mut t = if n == 0 { 1.0 } else { 0.5 * x };
        let mut s = t;
        let mut k = 0.0;
        loop {
            k += 1.0;
            t *= q / (k * (k + f64::from(n)));
            s += t;
            if t <= 1e-17 * s {
                break;
            }
        }
        s * (-x).exp()
    } else {
        // I_n(x) e^{-x} = (2 pi x)^{-1/2} sum_k (-1)^k a_k(n) / x^k; at x >= 25 the smallest
        // term (k ~ 2x) is ~ e^{-2x}: stop at 1e-17 relative
        let mu = 4.0 * f64::from(n * n);
        let mut t = 1.0;
        let mut s = 1.0;
        for k in 1..200 {
            let j = f64::from(2 * k - 1);
            t *= -(mu - j * j) / (f64::from(k) * 8.0 * x);
            s += t;
            if t.abs() <= 1e-17 * s.abs() {
                break;
            }
        }
        s / (2.0 * PI * x).sqrt()
    }
}

/// The azimuthally reduced 3D kernel of one shape and spot size (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RingKernel {
    kind: Kernel,
    spot_size: f64,
    /// Support radius in the meridional plane.
    reach: f64,
    /// `w₀`: the kernel's value at its centre.
    norm: f64,
}

impl RingKernel {
    /// The ball (`Disk`) or the Gaussian (cut at [`GAUSSIAN_CUTOFF`]` L_s`) of spot size `L_s`.
    pub fn new(kind: Kernel, spot_size: f64) -> Result<Self> {
        positive("spot_size", spot_size)?;
        let cut = match kind {
            Kernel::Disk => 0.5,
            Kernel::Gaussian => GAUSSIAN_CUTOFF,
        };
        Self::with_cutoff(kind, spot_size, cut)
    }

    /// As [`RingKernel::new`] with the Gaussian cut at `cutoff L_s` (meridional distance);
    /// the ball's support is always `L_s / 2`.
    pub(crate) fn with_cutoff(kind: Kernel, spot_size: f64, cutoff: f64) -> Result<Self> {
        positive("spot_size", spot_size)?;
        let (reach, norm) = match kind {
            Kernel::Disk => (0.5 * spot_size, 6.0 / (PI * spot_size.powi(3))),
            Kernel::Gaussian => (cutoff * spot_size, (2.0 / (PI * spot_size * spot_size)).powf(1.5)),
        };
        if !(reach.is_finite() && norm.is_finite() && norm > 0.0) {
            return Err(SfrError::invalid("spot_size", spot_size, "a finite spot size whose kernel is representable"));
        }
        Ok(RingKernel { kind, spot_size, reach, norm })
    }

    /// Support radius in the meridional plane (d): `L_s/2` (ball) or the Gaussian's cut.
    pub fn reach(&self) -> f64 {
        self.reach
    }

    /// `(K0, K1)` for the target radius `r >= 0`, source ring `r' >= 0` and axial offset
    /// `dz = z' − z` (per unit `r' dr' dz'`).
    #[inline]
    pub fn at(&self, r: f64, rp: f64, dz: f64) -> (f64, f64) {
        let d2 = (r - rp) * (r - rp) + dz * dz;
        let r2 = self.reach * self.reach;
        if d2 >= r2 {
            return (0.0, 0.0);
        }
        match self.kind {
            Kernel::Disk => {
                // inside: R² − (r − r')² − Δz² > 0; beyond the whole-ring region:
                // (r + r')² + Δz² − R² > 0; their sum is 4 r r'
                let inner = r2 - d2;
                let outer = (r + rp) * (r + rp) + dz * dz - r2;
                if outer <= 0.0 {
                    return (self.norm * 2.0 * PI, 0.0);
                }
                let s = inner + outer;
                let theta = 2.0 * (inner / s).sqrt().min(1.0).asin();
                let sin = 2.0 * (inner * outer).sqrt() / s;
                (self.norm * 2.0 * theta, self.norm * 2.0 * sin)
            }
            Kernel::Gaussian => {
                let l2 = self.spot_size * self.spot_size;
                let e = self.norm * 2.0 * PI * (-2.0 * d2 / l2).exp();
                let x = 4.0 * r * rp / l2;
                (e * bessel_i0e(x), e * bessel_i1e(x))
            }
        }
    }

    /// Points of `r'` in `(lo, hi)` where the kernel at `(r, dz)` is not smooth (the
    /// ball's whole-ring edge; the support's edge is the range itself).
    fn r_breaks(&self, r: f64, a: f64, lo: f64, hi: f64, out: &mut Vec<f64>) {
        if self.kind == Kernel::Disk {
            let mirror = a - r;
            if mirror > lo && mirror < hi {
                out.push(mirror);
            }
        }
    }

    /// `(∫∫ K1 g_r r' dr' dz', ∫∫ K0 g_z r' dr' dz')` (radial, axial) over the source
    /// rectangle `r' ∈ [ra, rb]` (clipped at `r' >= 0`), `z' − z ∈ [za, zb]`, for the target
    /// radius `r`, with `g(r', dz) = (g_r, g_z)`. `g = 1` gives the cell's weights `(W1, W0)`.
    pub fn integrate<G: Fn(f64, f64) -> (f64, f64)>(
        &self,
        r: f64,
        (ra, rb): (f64, f64),
        (za, zb): (f64, f64),
        g: G,
    ) -> (f64, f64) {
        let big = self.reach;
        let ra = ra.max(0.0);
        let (za, zb) = (za.max(-big), zb.min(big));
        if rb <= ra || zb <= za || ra >= r + big || rb <= r - big {
            return (0.0, 0.0);
        }
        // z' breaks: where the support edge r' = r ± a(dz) or (ball) the whole-ring edge
        // r' = a(dz) − r crosses a side of the cell, a(dz) = sqrt(R² − dz²)
        let mut zs = vec![za, zb];
        let reach_z = za.abs().max(zb.abs());
        let mut cross = |q: f64| {
            let d = (big * big - q * q).abs().sqrt();
            if q < big {
                for v in [-d, d] {
                    if v > za && v < zb {
                        zs.push(v);
                    }
                }
            } else if d == 0.0 {
                zs.push(0.0); // tangent: a power |dz|³ at dz = 0, an end of two pieces
            } else if d < reach_z {
                // the edge passes the side at distance q − R: tangent (d = 0) or nearly, a
                // feature of width ~d about dz = 0, resolved by pieces graded from it
                let mut v = d;
                zs.push(0.0);
                while v < reach_z {
                    zs.extend([-v, v]);
                    v *= 2.0;
                }
            }
        };
        for edge in [ra, rb] {
            cross((edge - r).abs());
            if self.kind == Kernel::Disk {
                cross(edge + r);
            }
        }
        zs.retain(|v| *v >= za && *v <= zb);
        zs.sort_by(f64::total_cmp);
        zs.dedup();
        let (u, wu) = nodes();
        let mut rs = Vec::with_capacity(4);
        let (mut s0, mut s1) = (0.0, 0.0);
        for p in zs.windows(2) {
            let (z0, z1) = (p[0], p[1]);
            if z1 - z0 <= 0.0 {
                continue;
            }
            for (uq, wq) in u.iter().zip(wu) {
                let dz = z0 + (z1 - z0) * uq;
                let a2 = big * big - dz * dz;
                if a2 <= 0.0 {
                    continue;
                }
                let a = a2.sqrt();
                let lo = ra.max(r - a);
                let hi = rb.min(r + a);
                if hi <= lo {
                    continue;
                }
                rs.clear();
                rs.push(lo);
                self.r_breaks(r, a, lo, hi, &mut rs);
                rs.push(hi);
                let (mut i0, mut i1) = (0.0, 0.0);
                for q in rs.windows(2) {
                    let (x0, x1) = (q[0], q[1]);
                    for (ur, wr) in u.iter().zip(wu) {
                        let rp = x0 + (x1 - x0) * ur;
                        let (k0, k1) = self.at(r, rp, dz);
                        let (gr, gz) = g(rp, dz);
                        let wt = wr * (x1 - x0) * rp;
                        i0 += wt * k0 * gz;
                        i1 += wt * k1 * gr;
                    }
                }
                let wz = wq * (z1 - z0);
                s0 += wz * i0;
                s1 += wz * i1;
            }
        }
        (s1, s0)
    }
}

/// The cell weights of the axisymmetric convolution for the output columns of a window of
/// an extended (padded) grid (see the module docs).
#[derive(Debug, Clone)]
pub struct AxiKernel {
    /// Half-width in cells (the padding the caller needs).
    pub m: usize,
    /// Output columns.
    nr: usize,
    /// `K0` weights, flat `(dj * (2m + 1) + b) * nr + i` for `dj = |Δj|` in `0..=m`, input
    /// column `i + b − m` (relative to the output column `i`), `b` in `0..2m+1`.
    w0: Vec<f64>,
    /// `K1` weights, same layout.
    w1: Vec<f64>,
}

impl AxiKernel {
    /// Weights for output columns whose left faces are at `x_left + i h`, `i in 0..nr`
    /// (cells of size `h`; `x = r`, cells left of the axis carry no weight).
    pub fn new(kind: Kernel, spot_size: f64, h: f64, x_left: f64, nr: usize) -> Result<Self> {
        let ring = RingKernel::new(kind, spot_size)?;
        let m = kernel_half_width(kind, spot_size, h)?;
        crate::error::finite("r0", x_left)?;
        let nb = 2 * m + 1;
        let per = nb * (m + 1);
        if per.saturating_mul(nr).saturating_mul(2) > MAX_AXI_WEIGHTS {
            return Err(SfrError::invalid(
                "spot_size",
                spot_size,
                format!("a kernel with at most {MAX_AXI_WEIGHTS} weights on this grid ({nr} columns, cell {h})"),
            ));
        }
        let tok = crate::cancel::current(); // checked per column, on rayon's threads
        let cols: Vec<Vec<(f64, f64)>> = (0..nr)
            .into_par_iter()
            .map(|i| {
                tok.check()?;
                let r = x_left + (i as f64 + 0.5) * h;
                let mut col = Vec::with_capacity(per);
                for dj in 0..=m {
                    let za = (dj as f64 - 0.5) * h;
                    for b in 0..nb {
                        let ra = x_left + (i as f64 + b as f64 - m as f64) * h;
                        col.push(ring.integrate(r, (ra, ra + h), (za, za + h), |_, _| (1.0, 1.0)));
                    }
                }
                Ok(col)
            })
            .collect::<Result<_>>()?;
        let mut w0 = vec![0.0; per * nr];
        let mut w1 = vec![0.0; per * nr];
        for (i, col) in cols.iter().enumerate() {
            for (q, (a1, a0)) in col.iter().enumerate() {
                w0[q * nr + i] = *a0;
                w1[q * nr + i] = *a1;
            }
        }
        Ok(AxiKernel { m, nr, w0, w1 })
    }

    /// `(W0, W1)` of output column `i` for the input column `i + b − m` and `|Δj| = dj`.
    pub fn weight(&self, i: usize, b: usize, dj: usize) -> (f64, f64) {
        let q = (dj * (2 * self.m + 1) + b) * self.nr + i;
        (self.w0[q], self.w1[q])
    }

    /// Sum of the `K0` weights seen by output column `i` on an unbounded material (1 for
    /// the ball up to quadrature error; slightly less for the cut Gaussian).
    pub fn mass(&self, i: usize) -> f64 {
        let nb = 2 * self.m + 1;
        (0..=self.m)
            .map(|dj| {
                let s: f64 = (0..nb).map(|b| self.weight(i, b, dj).0).sum();
                if dj == 0 {
                    s
                } else {
                    2.0 * s
                }
            })
            .sum()
    }
}

/// Masked axisymmetric convolution on an extended grid of `nx × ny` cells of size `h`
/// whose left face is at `x = r = x_left` (row-major, `x = r` fast): returns
/// `(W1*(χ u_r), W0*(χ u_z)) / W0*χ` in the cells of `win` (0 where `W0*χ` vanishes).
/// `fields = (u_r, u_z)`; `chi` is 1 for material and wall baths, 0 for voids.
#[allow(clippy::too_many_arguments)]
pub fn convolve_axisymmetric_window(
    (nx, ny): (usize, usize),
    h: f64,
    x_left: f64,
    fields: (&[f64], &[f64]),
    chi: &[f64],
    kernel: Kernel,
    spot_size: f64,
    win: Window,
) -> Result<(Vec<f64>, Vec<f64>)> {
    positive("cell", h)?;
    if x_left + nx as f64 * h <= 0.0 {
        return Err(SfrError::invalid("r0", x_left, "a grid reaching r > 0"));
    }
    for (name, a) in [("chi", chi), ("u_r", fields.0), ("u_z", fields.1)] {
        if a.len() != nx * ny {
            return Err(SfrError::Shape(format!("{name} has {} values, expected {}", a.len(), nx * ny)));
        }
        crate::error::all_finite(name, a)?;
    }
    if win.nx == 0 || win.ny == 0 || win.i0 + win.nx > nx || win.j0 + win.ny > ny {
        return Err(SfrError::Shape(format!("window {win:?} is not inside the {nx} x {ny} array")));
    }
    let k = AxiKernel::new(kernel, spot_size, h, x_left + win.i0 as f64 * h, win.nx)?;
    let (m, nb) = (k.m, 2 * k.m + 1);
    let mut ur = vec![0.0; win.nx * win.ny];
    let mut uz = vec![0.0; win.nx * win.ny];
    let tok = crate::cancel::current(); // checked per row, on rayon's threads
    ur.par_chunks_mut(win.nx).zip(uz.par_chunks_mut(win.nx)).enumerate().try_for_each(|(jw, (orow_r, orow_z))| {
        tok.check()?;
        let j = win.j0 + jw;
        let mut den = vec![0.0; win.nx];
        let (ar, az) = (orow_r, orow_z);
        for dj in -(m as isize)..=(m as isize) {
            let jj = j as isize + dj;
            if jj < 0 || jj >= ny as isize {
                continue;
            }
            let row = jj as usize * nx;
            let d = dj.unsigned_abs();
            for b in 0..nb {
                // output column i reads input column win.i0 + i + b − m, inside 0..nx
                let lo = (m as isize - b as isize - win.i0 as isize).max(0) as usize;
                let hi = ((nx as isize + m as isize - b as isize - win.i0 as isize).max(0) as usize).min(win.nx);
                if lo >= hi {
                    continue;
                }
                let s0 = row + (win.i0 + lo + b) - m;
                let q = (d * nb + b) * k.nr;
                let (w0, w1) = (&k.w0[q + lo..q + hi], &k.w1[q + lo..q + hi]);
                let c = &chi[s0..s0 + hi - lo];
                let (fr, fz) = (&fields.0[s0..s0 + hi - lo], &fields.1[s0..s0 + hi - lo]);
                for t in 0..hi - lo {
                    let (a0, a1, cv) = (w0[t], w1[t], c[t]);
                    den[lo + t] += a0 * cv;
                    az[lo + t] += a0 * (cv * fz[t]);
                    ar[lo + t] += a1 * (cv * fr[t]);
                }
            }
        }
        for i in 0..win.nx {
            if den[i] > 1e-9 {
                ar[i] /= den[i];
                az[i] /= den[i];
            } else {
                ar[i] = 0.0;
                az[i] = 0.0;
            }
        }
        Ok::<(), SfrError>(())
    })?;
    Ok((ur, uz))
}

#[cfg(test)]
#[path = "axisymmetric_tests.rs"]
mod tests;
