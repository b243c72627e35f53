//! The exact 1D reduction of the 2D convolution (theory §5): Gauss–Legendre quadrature,
//! wall baths and the kernel reach.

use super::problem::{Geometry, Problem1d};
use crate::error::Result;
use crate::velocity::{Kernel, GAUSSIAN_CUTOFF};
use rayon::prelude::*;

/// Gauss–Legendre nodes and weights on `[-1, 1]`.
pub fn gauss_legendre(n: usize) -> (Vec<f64>, Vec<f64>) {
    let mut x = vec![0.0; n];
    let mut w = vec![0.0; n];
    for i in 0..n {
        let mut z = (std::f64::consts::PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
        let mut dp = 1.0;
        for _ in 0..100 {
            let (mut p0, mut p1) = (1.0, z);
            for k in 2..=n {
                let p2 = ((2 * k - 1) as f64 * z * p1 - (k - 1) as f64 * p0) / k as f64;
                p0 = p1;
                p1 = p2;
            }
            if n == 1 {
                p0 = 1.0;
                p1 = z;
            }
            dp = n as f64 * (z * p1 - p0) / (z * z - 1.0);
            let dz = p1 / dp;
            z -= dz;
            if dz.abs() < 1e-16 {
                break;
            }
        }
        x[i] = z;
        w[i] = 2.0 / ((1.0 - z * z) * dp * dp);
    }
    (x, w)
}

pub(super) const GL_POINTS: usize = 4;
pub(super) const GL_ANGLE: usize = 24;

impl Problem1d {
    /// Bath value beyond the walls: `s < 0` moving wall, `s > gap` far wall.
    fn bath(&self, s: f64, vm: f64, vf: f64) -> f64 {
        match self.geometry {
            Geometry::Planar => {
                if s < 0.0 {
                    vm
                } else {
                    vf
                }
            }
            Geometry::Polar { r_w } => {
                if s < 0.0 {
                    vm * (r_w + s) / r_w
                } else {
                    vf * (r_w + s) / (r_w + self.gap)
                }
            }
        }
    }

    /// `∫ K(s; s0) u~(s) ds` at every node `s0`, `u~` = `f` (linear between nodes) in the
    /// material and the bath with wall speeds `vm`, `vf` beyond.
    pub(super) fn convolve(&self, kernel: Kernel, s: &[f64], f: &[f64], vm: f64, vf: f64) -> Result<Vec<f64>> {
        let reach = kernel_reach(kernel, self.spot_size);
        let (gx, gw) = gauss_legendre(GL_POINTS);
        let (ax, aw) = gauss_legendre(GL_ANGLE);
        let h = self.gap / self.cells as f64;
        let n = self.cells;
        let interp = |x: f64| -> f64 {
            if x < 0.0 || x > self.gap {
                return self.bath(x, vm, vf);
            }
            // node index: nodes 0, (i+.5)h, gap
            let t = x / h - 0.5;
            let k = if t < 0.0 { 0 } else { ((t.floor() as usize) + 1).min(n) };
            let (x0, x1) = (s[k], s[k + 1]);
            let w = if x1 > x0 { (x - x0) / (x1 - x0) } else { 0.0 };
            f[k] * (1.0 - w) + f[k + 1] * w
        };
        let ls = self.spot_size;
        let norm = match kernel {
            Kernel::Disk => 4.0 / (std::f64::consts::PI * ls * ls),
            Kernel::Gaussian => {
                2.0 / (std::f64::consts::PI * ls * ls) / (1.0 - (-2.0 * GAUSSIAN_CUTOFF * GAUSSIAN_CUTOFF).exp())
            }
        };
        let kern = |x: f64, x0: f64| -> f64 {
            let eta = x - x0;
            match (self.geometry, kernel) {
                (Geometry::Planar, Kernel::Disk) => norm * 2.0 * (reach * reach - eta * eta).max(0.0).sqrt(),
                (Geometry::Planar, Kernel::Gaussian) => {
                    let half = (reach * reach - eta * eta).max(0.0).sqrt();
                    let mut acc = 0.0;
                    for (z, w) in ax.iter().zip(&aw) {
                        let xi = half * z;
                        acc += w * half * (-2.0 * (xi * xi + eta * eta) / (ls * ls)).exp();
                    }
                    norm * acc
                }
                (Geometry::Polar { r_w }, _) => {
                    let (r, r0) = (r_w + x, r_w + x0);
                    let c = ((r * r + r0 * r0 - reach * reach) / (2.0 * r * r0)).clamp(-1.0, 1.0);
                    match kernel {
                        Kernel::Disk => norm * r * 2.0 * (1.0 - c * c).sqrt(),
                        Kernel::Gaussian => {
                            let tc = c.acos();
                            let mut acc = 0.0;
                            for (z, w) in ax.iter().zip(&aw) {
                                let th = tc * z;
                                let d2 = r * r + r0 * r0 - 2.0 * r * r0 * th.cos();
                                acc += w * tc * (-2.0 * d2 / (ls * ls)).exp() * th.cos();
                            }
                            norm * r * acc
                        }
                    }
                }
            }
        };
        let one = |s0: f64| -> f64 {
            // pieces in t, s = s0 - reach cos t, t in [0, pi], split at both walls, at every
            // node (the interpolant's kinks) and at a uniform partition of step <= h, so
            // that the low-order Gauss rule on each piece integrates the piecewise-linear
            // profile against the smooth kernel to O(h^4).
            let mut bps = vec![0.0, std::f64::consts::PI];
            let mut add = |x: f64| {
                let c = (s0 - x) / reach;
                if c > -1.0 && c < 1.0 {
                    bps.push(c.acos());
                }
            };
            add(0.0);
            add(self.gap);
            let m = (2.0 * reach / h).ceil().max(1.0) as usize;
            for k in 1..m {
                let x = s0 - reach + 2.0 * reach * k as f64 / m as f64;
                if x < 0.0 || x > self.gap {
                    add(x); // inside the material the nodes already split at step h
                }
            }
            let lo = s.partition_point(|&x| x <= s0 - reach);
            for &x in s.iter().skip(lo).take_while(|&&x| x < s0 + reach) {
                add(x);
            }
            bps.sort_by(|a, b| a.total_cmp(b));
            let mut acc = 0.0;
            for pair in bps.windows(2) {
                let (t0, t1) = (pair[0], pair[1]);
                if t1 - t0 <= 0.0 {
                    continue;
                }
                let (mid, half) = (0.5 * (t0 + t1), 0.5 * (t1 - t0));
                for (z, w) in gx.iter().zip(&gw) {
                    let t = mid + half * z;
                    let x = s0 - reach * t.cos();
                    acc += w * half * reach * t.sin() * kern(x, s0) * interp(x);
                }
            }
            acc
        };
        Ok(s.par_iter().map(|&s0| one(s0)).collect())
    }
}

/// Support radius of the kernel (d).
pub fn kernel_reach(kernel: Kernel, spot_size: f64) -> f64 {
    match kernel {
        Kernel::Disk => 0.5 * spot_size,
        Kernel::Gaussian => GAUSSIAN_CUTOFF * spot_size,
    }
}
