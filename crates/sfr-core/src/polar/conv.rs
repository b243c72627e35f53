//! Convolution with the spot influence function on a tensor grid (theory §5).
//!
//! The Cartesian components of `u~` are convolved (not the polar ones) with the kernel
//! `w` of unit integral ([`Kernel::Disk`] `4/(pi L_s²)` on the disk of radius `L_s/2`,
//! or [`Kernel::Gaussian`] `(2/(pi L_s²)) exp(-2 r²/L_s²)` cut at
//! [`GAUSSIAN_CUTOFF`]` L_s` and renormalised, as in [`crate::oned`]).
//!
//! ## Representation of the field
//! On each column `j` the material field is the piecewise-linear interpolant in `s`
//! through the *nodes* `s_lo`, the `ns` cell centres and `s_hi` (the wall values come from
//! [`super::WallVelocity`]), constant in `t` over the column's width — the 2D analogue of
//! the 1D reduction of [`crate::oned`]. It is zero beyond the `s`-walls and beyond `t`-walls
//! (a sector's radial walls / side walls: their bath is at rest); the `s`-walls' baths are
//! rigid motions handled separately ([`ConvPlan::bath`]).
//!
//! ## Weights, invariance
//! The result is evaluated at the *targets* (the same `ns + 2` normal positions, at every
//! column's centre `t`). The weight between target `(ti, j)` and node `(k, j + dj)` is
//! `∫ phi_k(s) g(s) ∫_{column j+dj} w(|x - x0|) dt ds` (`phi_k` the hat function of node
//! `k`), which by the exact rotational (polar) or translational (planar) invariance of the
//! grid depends only on `(ti, k, dj)`: it is computed once per triple. The `s`-integral is
//! split at every node, at the disk's edges `s0 ± R` and where the kernel's chord meets the
//! column edges (closed form), and every piece uses Gauss–Legendre after the substitution
//! `s = a + (b - a)(3u² - 2u³)`, which removes the square-root endpoint behaviour of the
//! chord; the `t`-integral is closed form (disk) or Gauss–Legendre (Gaussian). Relative
//! accuracy of the weights ~1e-10 (checked: they sum to 1 with the mass beyond the walls).
//! Application is parallel over targets (rayon) and deterministic.

use super::{Metric, TensorGrid};
use crate::error::{positive, Result, SfrError};
use crate::oned::{gauss_legendre, kernel_reach};
use crate::velocity::{Kernel, GAUSSIAN_CUTOFF};
use rayon::prelude::*;
use std::f64::consts::PI;

/// Gauss points per `s`-piece.
const NQ: usize = 10;
/// Gauss points of the Gaussian's `t`-integral.
const NG: usize = 8;
/// Largest number of stored weights.
pub const MAX_WEIGHTS: usize = 1 << 27;

/// Weights of one target row.
#[derive(Debug, Clone)]
struct TargetRow {
    /// First node.
    k0: usize,
    /// Number of nodes.
    nk: usize,
    /// Half-width in columns.
    m: usize,
    /// `nk * (2m + 1)` weights, flat `kk * (2m + 1) + dj + m`.
    w: Vec<f64>,
    /// Tangential response to a unit rigid motion (`Omega = 1` polar, `U = 1` planar)
    /// beyond `s_lo` and beyond `s_hi`.
    bath: (f64, f64),
    /// Kernel mass beyond `s_lo` and beyond `s_hi`.
    beyond: (f64, f64),
}

/// Targets of one row convolved at once (their accumulators stay in registers).
const LANES: usize = 8;

impl TargetRow {
    /// The row's targets `(rx, ry)` from the padded node fields `px`, `py` (rows of `wp`
    /// values, `pad` images on each side). Each target sums over the nodes then the
    /// columns, in that order whatever the blocking (deterministic).
    fn apply(&self, px: &[f64], py: &[f64], wp: usize, pad: usize, rx: &mut [f64], ry: &mut [f64]) {
        #[cfg(target_arch = "x86_64")]
        {
            if std::arch::is_x86_feature_detected!("avx2") {
                // SAFETY: the CPU has AVX2 (checked just above)
                unsafe { self.apply_avx2(px, py, wp, pad, rx, ry) };
                return;
            }
        }
        self.apply_generic(px, py, wp, pad, rx, ry);
    }

    /// [`Self::apply_generic`] compiled for AVX2 (same operations, same order: the same
    /// result bit for bit; no fused multiply-add).
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn apply_avx2(&self, px: &[f64], py: &[f64], wp: usize, pad: usize, rx: &mut [f64], ry: &mut [f64]) {
        self.apply_generic(px, py, wp, pad, rx, ry);
    }

    #[inline(always)]
    fn apply_generic(&self, px: &[f64], py: &[f64], wp: usize, pad: usize, rx: &mut [f64], ry: &mut [f64]) {
        let nt = rx.len();
        let nw = 2 * self.m + 1;
        let off = pad - self.m;
        let mut j0 = 0;
        while j0 + LANES <= nt {
            let (mut ax, mut ay) = ([0.0f64; LANES], [0.0f64; LANES]);
            for kk in 0..self.nk {
                let base = (self.k0 + kk) * wp + off + j0;
                let wr = &self.w[kk * nw..(kk + 1) * nw];
                for (c, &wv) in wr.iter().enumerate() {
                    let sx: &[f64; LANES] = px[base + c..base + c + LANES].try_into().expect("LANES values");
                    let sy: &[f64; LANES] = py[base + c..base + c + LANES].try_into().expect("LANES values");
                    for q in 0..LANES {
                        ax[q] += wv * sx[q];
                        ay[q] += wv * sy[q];
                    }
                }
            }
            rx[j0..j0 + LANES].copy_from_slice(&ax);
            ry[j0..j0 + LANES].copy_from_slice(&ay);
            j0 += LANES;
        }
        for j in j0..nt {
            let (mut ax, mut ay) = (0.0, 0.0);
            for kk in 0..self.nk {
                let base = (self.k0 + kk) * wp + off + j;
                let wr = &self.w[kk * nw..(kk + 1) * nw];
                for (c, &wv) in wr.iter().enumerate() {
                    ax += wv * px[base + c];
                    ay += wv * py[base + c];
                }
            }
            rx[j] = ax;
            ry[j] = ay;
        }
    }
}

/// A precomputed convolution on a tensor grid.
#[derive(Debug, Clone)]
pub struct ConvPlan {
    grid: TensorGrid,
    kernel: Kernel,
    spot_size: f64,
    reach: f64,
    norm: f64,
    nodes: Vec<f64>,
    rows: Vec<TargetRow>,
}

/// The node positions of a grid: `s_lo`, the cell centres, `s_hi` (`ns + 2`).
pub fn nodes(g: &TensorGrid) -> Vec<f64> {
    std::iter::once(g.s_lo).chain((0..g.ns).map(|i| g.sc(i))).chain(std::iter::once(g.s_hi)).collect()
}

impl ConvPlan {
    /// Precomputes the weights. Errors: polar `r_in` not beyond the kernel reach (the
    /// kernel must not contain the centre), a periodic `t` period shorter than the
    /// kernel, too many weights.
    pub fn new(grid: &TensorGrid, kernel: Kernel, spot_size: f64) -> Result<Self> {
        positive("spot_size", spot_size)?;
        let reach = kernel_reach(kernel, spot_size);
        if grid.metric == Metric::Polar && grid.s_lo <= reach {
            return Err(SfrError::invalid("r_in", grid.s_lo, format!("> the kernel reach {reach} (d)")));
        }
        let norm = match kernel {
            Kernel::Disk => 4.0 / (PI * spot_size * spot_size),
            Kernel::Gaussian => {
                2.0 / (PI * spot_size * spot_size) / (1.0 - (-2.0 * GAUSSIAN_CUTOFF * GAUSSIAN_CUTOFF).exp())
            }
        };
        let nodes = nodes(grid);
        let mut plan = ConvPlan { grid: *grid, kernel, spot_size, reach, norm, nodes, rows: Vec::new() };
        let m_max = plan.half_columns(grid.s_lo).max(plan.half_columns(grid.s_hi));
        if grid.periodic && 2 * m_max + 1 > grid.nt {
            return Err(SfrError::invalid(
                "nt",
                grid.nt,
                format!("a period wider than the kernel: needs >= {} columns", 2 * m_max + 1),
            ));
        }
        let per_row = (2 * m_max + 1) * (2.0 * reach / grid.hs() + 3.0) as usize;
        if per_row.saturating_mul(grid.ns + 2) > MAX_WEIGHTS {
            return Err(SfrError::invalid(
                "spot_size",
                spot_size,
                format!("a kernel with at most {MAX_WEIGHTS} weights on this grid"),
            ));
        }
        let tok = crate::cancel::current(); // checked per row, on rayon's threads
        let rows: Vec<TargetRow> = plan
            .nodes
            .par_iter()
            .map(|&s0| {
                tok.check()?;
                Ok(plan.target_row(s0))
            })
            .collect::<Result<_>>()?;
        plan.rows = rows;
        Ok(plan)
    }

    /// Target positions along `s` (the nodes).
    pub fn targets(&self) -> &[f64] {
        &self.nodes
    }

    /// Tangential velocity at target `ti` due to a unit rigid motion of the material
    /// beyond `s_lo` and beyond `s_hi` (a rotation `Omega = 1` about the origin for polar
    /// grids, a translation `U = 1` along `+x` for planar ones); the normal response
    /// vanishes by symmetry.
    pub fn bath(&self, ti: usize) -> (f64, f64) {
        self.rows.get(ti).map_or((0.0, 0.0), |r| r.bath)
    }

    /// Total weight seen by target `ti` (material nodes plus the kernel mass beyond both
    /// `s`-walls; beyond `t`-walls not counted): 1 up to quadrature error on periodic grids.
    pub fn mass(&self, ti: usize) -> f64 {
        self.rows.get(ti).map_or(0.0, |r| r.w.iter().sum::<f64>() + r.beyond.0 + r.beyond.1)
    }

    /// Half-width in columns of the kernel at `s0`.
    fn half_columns(&self, s0: f64) -> usize {
        let ht = self.grid.ht();
        let half = match self.grid.metric {
            Metric::Polar => (self.reach / s0).min(1.0).asin(),
            Metric::Planar => self.reach,
        };
        (half / ht + 0.5).ceil() as usize
    }

    /// Half-chord `alpha(s)` of the kernel disk around `(s0, t = 0)` on the line `s`
    /// (rad or d), `None` outside.
    #[inline]
    fn chord(&self, s: f64, s0: f64) -> Option<f64> {
        let r = self.reach;
        match self.grid.metric {
            Metric::Polar => {
                let c = (s * s + s0 * s0 - r * r) / (2.0 * s * s0);
                if c >= 1.0 {
                    None
                } else {
                    Some(c.max(-1.0).acos())
                }
            }
            Metric::Planar => {
                let d = s - s0;
                if d.abs() >= r {
                    None
                } else {
                    Some((r * r - d * d).sqrt())
                }
            }
        }
    }

    /// Where the chord equals `|te|` (`s` values).
    fn chord_roots(&self, s0: f64, te: f64) -> [f64; 2] {
        let r = self.reach;
        match self.grid.metric {
            Metric::Polar => {
                let disc = r * r - (s0 * te.sin()).powi(2);
                if disc <= 0.0 || te.abs() >= PI / 2.0 {
                    return [f64::NAN; 2];
                }
                let c = s0 * te.cos();
                [c - disc.sqrt(), c + disc.sqrt()]
            }
            Metric::Planar => {
                let disc = r * r - te * te;
                if disc <= 0.0 {
                    return [f64::NAN; 2];
                }
                [s0 - disc.sqrt(), s0 + disc.sqrt()]
            }
        }
    }

    /// `∫_{[ta, tb] ∩ chord} w(x - x0) c(t) dt` on the line `s`, with `c = cos t` if `cosine`
    /// (polar bath) else 1.
    fn line_integral(&self, s: f64, s0: f64, ta: f64, tb: f64, cosine: bool, gl: &(Vec<f64>, Vec<f64>)) -> f64 {
        let Some(a) = self.chord(s, s0) else { return 0.0 };
        let (lo, hi) = (ta.max(-a), tb.min(a));
        if hi <= lo {
            return 0.0;
        }
        let polar = self.grid.metric == Metric::Polar;
        match self.kernel {
            Kernel::Disk => self.norm * if cosine && polar { hi.sin() - lo.sin() } else { hi - lo },
            Kernel::Gaussian => {
                let l2 = self.spot_size * self.spot_size;
                // sub-intervals no longer than L_s/4 (the Gaussian's scale is L_s/2)
                let width = (hi - lo) * if polar { s } else { 1.0 };
                let nsub = (width / (0.25 * self.spot_size)).ceil().max(1.0);
                let step = (hi - lo) / nsub;
                let mut acc = 0.0;
                for q in 0..nsub as usize {
                    let mid = lo + (q as f64 + 0.5) * step;
                    for (z, w) in gl.0.iter().zip(&gl.1) {
                        let t = mid + 0.5 * step * z;
                        let d2 =
                            if polar { s * s + s0 * s0 - 2.0 * s * s0 * t.cos() } else { (s - s0).powi(2) + t * t };
                        let c = if cosine && polar { t.cos() } else { 1.0 };
                        acc += w * (-2.0 * d2 / l2).exp() * c;
                    }
                }
                self.norm * 0.5 * step * acc
            }
        }
    }

    /// `∫_a^b f(s) ds` with the smoothstep substitution and Gauss–Legendre.
    fn piece(a: f64, b: f64, q: &(Vec<f64>, Vec<f64>), mut f: impl FnMut(f64, f64)) {
        let len = b - a;
        if !(len > 0.0) {
            return;
        }
        for (z, w) in q.0.iter().zip(&q.1) {
            let u = 0.5 * (z + 1.0);
            let s = a + len * u * u * (3.0 - 2.0 * u);
            let jac = 0.5 * w * len * 6.0 * u * (1.0 - u);
            f(s, jac);
        }
    }

    /// Every quadrature point of `[lo, hi]` (`span = (lo, hi, k0, k1)`, nodes `k0..=k1`)
    /// split at the `inner` nodes and where the chord around `s0` equals `|te|` for each
    /// `te` of `edges`: `f(kk, lam, s, jac)` with `kk` the node below the piece and `lam`
    /// the hat weight of node `kk + 1` at `s`.
    fn each_point(
        &self,
        s0: f64,
        span: (f64, f64, usize, usize),
        inner: &[f64],
        edges: &[f64],
        q: &(Vec<f64>, Vec<f64>),
        mut f: impl FnMut(usize, f64, f64, f64),
    ) {
        let (lo, hi, k0, k1) = span;
        let mut bps = vec![lo, hi];
        bps.extend_from_slice(inner);
        for &te in edges {
            bps.extend(self.chord_roots(s0, te).into_iter().filter(|&x| x > lo && x < hi));
        }
        bps.sort_by(|a, b| a.total_cmp(b));
        for p in bps.windows(2) {
            let (a, b) = (p[0], p[1]);
            let mid = 0.5 * (a + b);
            let kk = (self.nodes.partition_point(|&x| x <= mid).saturating_sub(1)).clamp(k0, k1 - 1);
            let (na, nb) = (self.nodes[kk], self.nodes[kk + 1]);
            Self::piece(a, b, q, |s, jac| f(kk, (s - na) / (nb - na), s, jac));
        }
    }

    fn target_row(&self, s0: f64) -> TargetRow {
        let g = &self.grid;
        let q = gauss_legendre(NQ);
        let gl = gauss_legendre(NG);
        let r = self.reach;
        let (lo, hi) = ((s0 - r).max(g.s_lo), (s0 + r).min(g.s_hi));
        let nn = self.nodes.len();
        let k0 = self.nodes.partition_point(|&x| x <= lo).saturating_sub(1).min(nn - 2);
        let k1 = self.nodes.partition_point(|&x| x < hi).clamp(k0 + 1, nn - 1);
        let nk = k1 - k0 + 1;
        let m = self.half_columns(s0);
        let nw = 2 * m + 1;
        let mut w = vec![0.0; nk * nw];
        let ht = g.ht();
        let inner: Vec<f64> = self.nodes[k0..=k1].iter().copied().filter(|&x| x > lo && x < hi).collect();
        // the kernel is symmetric about the target's column: the columns `dj >= 0` are
        // integrated, the columns `-dj` copied from them
        let span = (lo, hi, k0, k1);
        if self.kernel == Kernel::Disk {
            // the disk's line integral is the chord's overlap with the column: one chord
            // per quadrature point serves every column, on pieces split at the nodes and
            // at every column edge's chord roots (each column's own breakpoints and more)
            let edges: Vec<f64> = (0..=m).map(|e| (e as f64 + 0.5) * ht).collect();
            self.each_point(s0, span, &inner, &edges, &q, |kk, lam, s, jac| {
                let Some(half) = self.chord(s, s0) else { return };
                let v = g.g(s) * self.norm * jac;
                for dj in 0..=m {
                    let (ta, tb) = ((dj as f64 - 0.5) * ht, (dj as f64 + 0.5) * ht);
                    let len = tb.min(half) - ta.max(-half);
                    if len <= 0.0 {
                        break; // the columns beyond lie outside the chord
                    }
                    w[(kk - k0) * nw + m + dj] += v * len * (1.0 - lam);
                    w[(kk + 1 - k0) * nw + m + dj] += v * len * lam;
                }
            });
        } else {
            for dj in 0..=m {
                let c = dj + m;
                let (ta, tb) = ((dj as f64 - 0.5) * ht, (dj as f64 + 0.5) * ht);
                self.each_point(s0, span, &inner, &[ta, tb], &q, |kk, lam, s, jac| {
                    let v = g.g(s) * self.line_integral(s, s0, ta, tb, false, &gl) * jac;
                    w[(kk - k0) * nw + c] += v * (1.0 - lam);
                    w[(kk + 1 - k0) * nw + c] += v * lam;
                });
            }
        }
        for kk in 0..nk {
            for dj in 1..=m {
                w[kk * nw + m - dj] = w[kk * nw + m + dj];
            }
        }
        // beyond the walls: full chord, rigid motion g_rig(s) e_t
        let mut bath = (0.0, 0.0);
        let mut beyond = (0.0, 0.0);
        let big = f64::INFINITY;
        for (side, a, b) in [(0, s0 - r, g.s_lo), (1, g.s_hi, s0 + r)] {
            let mut acc = (0.0, 0.0);
            // pieces no longer than a cell (the Gaussian's tails span many cells)
            let nsub = if b > a { ((b - a) / g.hs()).ceil().max(1.0) } else { 1.0 };
            for p in 0..nsub as usize {
                let (pa, pb) = (a + (b - a) * p as f64 / nsub, a + (b - a) * (p + 1) as f64 / nsub);
                Self::piece(pa, pb, &q, |s, jac| {
                    let rig = g.g(s); // Omega r (polar) or U (planar)
                    acc.0 += g.g(s) * rig * self.line_integral(s, s0, -big, big, true, &gl) * jac;
                    acc.1 += g.g(s) * self.line_integral(s, s0, -big, big, false, &gl) * jac;
                });
            }
            if side == 0 {
                bath.0 = acc.0;
                beyond.0 = acc.1;
            } else {
                bath.1 = acc.0;
                beyond.1 = acc.1;
            }
        }
        TargetRow { k0, nk, m, w, bath, beyond }
    }

    /// Convolves a node field (Cartesian components `ux, uy`, `(ns + 2) * nt` values,
    /// flat `k * nt + j`, node `k` = 0 the lower wall, `1..=ns` the cells, `ns + 1` the
    /// upper wall), zero beyond the walls. Returns `(ux, uy)` at the targets, same layout.
    pub fn apply(&self, ux: &[f64], uy: &[f64]) -> Result<(Vec<f64>, Vec<f64>)> {
        let g = &self.grid;
        let nt = g.nt;
        let n = self.nodes.len() * nt;
        if ux.len() != n || uy.len() != n {
            return Err(SfrError::Shape(format!(
                "node fields have {} and {} values, expected {n}",
                ux.len(),
                uy.len()
            )));
        }
        crate::error::all_finite("ux", ux)?;
        crate::error::all_finite("uy", uy)?;
        // every node row once with `pad` columns on each side (the periodic images, or
        // zeros beyond t-walls), so that each weight column is one contiguous
        // multiply-add along the row (vectorised), with no index wrap per weight
        let pad = self.rows.iter().map(|r| r.m).max().unwrap_or(0);
        let wp = nt + 2 * pad;
        let padded = |u: &[f64]| -> Vec<f64> {
            let mut v = vec![0.0; self.nodes.len() * wp];
            v.par_chunks_mut(wp).zip(u.par_chunks(nt)).for_each(|(dst, src)| {
                for (q, d) in dst.iter_mut().enumerate() {
                    let jj = q as isize - pad as isize;
                    if g.periodic {
                        *d = src[jj.rem_euclid(nt as isize) as usize];
                    } else if jj >= 0 && jj < nt as isize {
                        *d = src[jj as usize];
                    }
                }
            });
            v
        };
        let (px, py) = (padded(ux), padded(uy));
        let mut ox = vec![0.0; n];
        let mut oy = vec![0.0; n];
        let tok = crate::cancel::current(); // checked per row, on rayon's threads
        ox.par_chunks_mut(nt).zip(oy.par_chunks_mut(nt)).zip(&self.rows).for_each(|((rx, ry), row)| {
            if tok.is_cancelled() {
                return; // reported after the loop
            }
            row.apply(&px, &py, wp, pad, rx, ry);
        });
        tok.check()?;
        Ok((ox, oy))
    }
}
