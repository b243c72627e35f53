//! Peaceman–Rachford alternating-direction implicit (ADI) steps of the transient spot
//! equation `d(rho)/dt = -kappa (A rho - b)`, `kappa = L_s/h²` (time in units of `dt_s`).
//!
//! The five-point operator is split face by face, `A = A_x + A_y`: `A_x` holds the
//! vertical faces (west/east neighbours and the left/right grid-edge faces), `A_y` the
//! horizontal ones. The diagonal of each part is rebuilt from its off-diagonals (a cell's
//! outgoing coefficient through a face is minus its neighbour's coefficient towards it),
//! so each part conserves spots exactly across interior faces. With `tau = dt/2`, a step is
//!
//! ```text
//! (I + tau kappa A_x) rho*     = (I - tau kappa A_y) rho^n + tau kappa b
//! (I + tau kappa A_y) rho^n+1  = (I - tau kappa A_x) rho*  + tau kappa b
//! ```
//!
//! second order in time; its fixed point is exactly `A rho = b` (subtract the two
//! half-steps: `rho* = rho`, then `(A_x + A_y) rho = b`). Each implicit half is a set of
//! independent tridiagonal systems (rows, then columns) whose LU factors are computed once
//! (the first step) and reused. A step after the first is three streaming passes: the row
//! sweep (per block of rows, the explicit `A_y` part into cache-resident scratch rows, then
//! four rows' recurrences interleaved: reads `rho`, `s`, `n` and three factor arrays,
//! writes `rho*`), the column sweep's forward pass (reads `rho*`, `w`,
//! `e` and two factor arrays, writes) and its backward pass (reads the third factor array
//! and the partial result, writes it): 16 arrays read or written, the two first writes by
//! streaming stores (no read for ownership), against 8 (+1 read for ownership) for one
//! residual evaluation `b - A x` of the five-point operator.
//! Rows and columns are independent, so the result is bitwise the same for any number of
//! threads.
//!
//! Each factor `I + tau kappa A_x` is a column-diagonally-dominant M-matrix (its column
//! sums are `1 + tau kappa (edge outflow)`), so the factorisation needs no pivoting and its
//! pivots are at least 1 in sum. When the drift is a gradient both parts are symmetric in
//! one weighted inner product and each factor of the step is a Cayley transform: the
//! scheme is unconditionally stable. Like Crank–Nicolson it damps the stiffest modes
//! slowly at large `dt`; [`Adi::lie_step`] (first-order split implicit Euler with the same
//! factors, strongly damping) starts a run from rough data (Rannacher's start).

use crate::error::Result;
use crate::par::SyncPtr;
use crate::spot::{FaceBc, SpotProblem, Stencil5};
use rayon::prelude::*;

/// Rows per task of the row sweep.
const ROWS: usize = 8;

/// Factors of one set of tridiagonal systems `sub x[-1] + diag x + sup x[+1] = r`
/// (Crout form): `x = r * il - m * x[-1]` forward, `x -= u * x[+1]` backward.
struct Tridiag {
    /// Inverse pivots.
    il: Vec<f64>,
    /// Sub-diagonal times the inverse pivot.
    m: Vec<f64>,
    /// Super-diagonal over the pivot.
    u: Vec<f64>,
}

/// `dst = src`, with non-temporal (streaming) stores on x86_64: the destination's cache
/// lines are written without being read first, which saves a pass over memory for data
/// not needed again soon. Call [`stream_fence`] before other threads read `dst`.
#[inline]
fn stream_copy(dst: &mut [f64], src: &[f64]) {
    let n = dst.len().min(src.len());
    #[cfg(target_arch = "x86_64")]
    {
        use std::arch::x86_64::{_mm_loadu_pd, _mm_stream_pd};
        let mut i = 0;
        if n > 0 && (dst.as_ptr() as usize) % 16 != 0 {
            dst[0] = src[0];
            i = 1;
        }
        while i + 2 <= n {
            // SAFETY: i + 1 < n for both slices; dst + i is 16-byte aligned (dst + i0
            // was made so above and i advances by 2 f64 = 16 bytes); SSE2 is part of x86_64.
            unsafe { _mm_stream_pd(dst.as_mut_ptr().add(i), _mm_loadu_pd(src.as_ptr().add(i))) };
            i += 2;
        }
        if i < n {
            dst[i] = src[i];
        }
    }
    #[cfg(not(target_arch = "x86_64"))]
    dst[..n].copy_from_slice(&src[..n]);
}

/// Orders the streaming stores of [`stream_copy`] before what follows.
#[inline]
fn stream_fence() {
    #[cfg(target_arch = "x86_64")]
    // SAFETY: SSE is part of x86_64.
    unsafe {
        std::arch::x86_64::_mm_sfence()
    };
}

/// Forward recurrence of the column sweep on one row of interior columns (`row`,
/// `prev`, `il`, `m`, `b` have `n` values; `cur`, `w`, `e` have `n + 2`, one column more on
/// each side): `row = rhs * il - m * prev`, `rhs = cur - tk A_x cur (+ tk b)`. Separate
/// slices (no aliasing) so the loop vectorises across the columns.
#[inline(never)]
#[allow(clippy::too_many_arguments)]
fn column_forward(
    tk: f64,
    explicit: bool,
    row: &mut [f64],
    prev: &[f64],
    cur: &[f64],
    w: &[f64],
    e: &[f64],
    il: &[f64],
    m: &[f64],
    b: Option<&[f64]>,
) {
    let n = row.len();
    let (prev, il, m) = (&prev[..n], &il[..n], &m[..n]);
    let (c_l, c, c_r) = (&cur[..n], &cur[1..n + 1], &cur[2..n + 2]);
    let (e_l, e_c, w_c, w_r) = (&e[..n], &e[1..n + 1], &w[1..n + 1], &w[2..n + 2]);
    if explicit {
        for i in 0..n {
            let v = c[i] - tk * (-(e_l[i] + w_r[i]) * c[i] + w_c[i] * c_l[i] + e_c[i] * c_r[i]);
            row[i] = v * il[i] - m[i] * prev[i];
        }
    } else {
        for i in 0..n {
            row[i] = c[i] * il[i] - m[i] * prev[i];
        }
    }
    if let Some(b) = b {
        // edge rows: the sources enter this row only (prev is final), so add them after
        for i in 0..n.min(b.len()) {
            row[i] += tk * b[i] * il[i];
        }
    }
}

/// `out = cur - tk A_y cur` on one row without its edge-face terms (all slices of one
/// length; zeros for the missing neighbours of the bottom and top rows).
#[inline(never)]
#[allow(clippy::too_many_arguments)]
fn row_explicit(
    tk: f64,
    out: &mut [f64],
    cur: &[f64],
    prev: &[f64],
    next: &[f64],
    s: &[f64],
    n: &[f64],
    n_prev: &[f64],
    s_next: &[f64],
) {
    let len = out.len();
    let (cur, prev, next, s, n, n_prev, s_next) =
        (&cur[..len], &prev[..len], &next[..len], &s[..len], &n[..len], &n_prev[..len], &s_next[..len]);
    for i in 0..len {
        let c = cur[i];
        out[i] = c - tk * (-(n_prev[i] + s_next[i]) * c + s[i] * prev[i] + n[i] * next[i]);
    }
}

/// Rows interleaved in the row sweep's recurrences (independent chains hide the
/// multiply-add latency).
const INTERLEAVE: usize = 4;

/// `R` consecutive rows' tridiagonal solves in place (Crout factors `il`, `m`, `u`, rows
/// of `nx` one after another), the `R` recurrences interleaved.
#[inline(never)]
#[allow(clippy::needless_range_loop)]
fn rows_solve<const R: usize>(y: &mut [f64], nx: usize, il: &[f64], m: &[f64], u: &[f64]) {
    let (y, il, m, u) = (&mut y[..R * nx], &il[..R * nx], &m[..R * nx], &u[..R * nx]);
    let mut p = [0.0; R];
    for i in 0..nx {
        for r in 0..R {
            let k = r * nx + i;
            p[r] = y[k] * il[k] - m[k] * p[r];
            y[k] = p[r];
        }
    }
    let mut x = [0.0; R];
    for i in (0..nx).rev() {
        for r in 0..R {
            let k = r * nx + i;
            x[r] = y[k] - u[k] * x[r];
            y[k] = x[r];
        }
    }
}

/// Backward recurrence of the column sweep on one row of a strip, `row -= u * next`, and
/// the per-column running sums.
#[inline(never)]
fn column_backward(row: &mut [f64], next: &[f64], u: &[f64], acc: &mut [f64]) {
    let n = row.len();
    let (next, u, acc) = (&next[..n], &u[..n], &mut acc[..n]);
    for i in 0..n {
        row[i] -= u[i] * next[i];
        acc[i] += row[i];
    }
}

/// The split operator and its reusable factors for one time step `dt`.
pub struct Adi {
    nx: usize,
    ny: usize,
    /// `tau kappa` with `tau = dt / 2`.
    tk: f64,
    w: Vec<f64>,
    e: Vec<f64>,
    s: Vec<f64>,
    n: Vec<f64>,
    /// Right-hand side (non-zero on grid-edge cells only).
    b: Vec<f64>,
    /// Edge-face diagonal contributions: left/right per row, bottom/top per column.
    left: Vec<f64>,
    right: Vec<f64>,
    bottom: Vec<f64>,
    top: Vec<f64>,
    /// Density-source edge faces (`Dirichlet` with a positive density): `(cell, on a
    /// left/right edge, diagonal contribution)`, for the inflow bookkeeping.
    density_faces: Vec<(usize, bool, f64)>,
    /// Right-hand-side contributions of the density-source faces.
    density_b: f64,
    fx: Tridiag,
    fy: Tridiag,
    zeros: Vec<f64>,
    /// Intermediate density `rho*` of the last step.
    mid: Vec<f64>,
}

/// Spot-number bookkeeping of one step, in units of `h²` times a density (multiply by
/// `h²` for spots): the net outflow through the edge faces, integrated over the step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AdiBalance {
    /// `dt kappa sum(b)`: injected through the edges (flux and Dirichlet data).
    pub inflow: f64,
    /// Outflow through the edge faces during the step.
    pub outflow: f64,
    /// `sum rho` after the step (summed in a fixed order: the same for any thread count).
    pub sum: f64,
    /// Net inflow through the density-source faces during the step (part of
    /// `inflow - outflow`; 0 without density sources).
    pub density_inflow: f64,
}

impl Adi {
    /// Splits the assembled operator `a` of `problem` (its [`SpotProblem::stencil`]) and
    /// factorises both directions for time step `dt` (units of `dt_s`, > 0).
    pub fn new(problem: &SpotProblem<'_>, a: Stencil5, dt: f64) -> Result<Self> {
        crate::error::positive("dt", dt)?;
        let g = problem.grid;
        if g.is_axisymmetric() {
            return Err(crate::error::SfrError::invalid(
                "time_scheme",
                "'peaceman-rachford'",
                "'implicit-euler' or 'auto' on an axisymmetric grid (the ADI split uses the planar metric)",
            ));
        }
        g.check_field("drift x", problem.dx)?;
        g.check_field("drift y", problem.dy)?;
        problem.bcs.check(g)?;
        if problem.mask.is_some_and(|m| m.len() != g.len()) {
            return Err(crate::error::SfrError::Shape(format!("mask of the wrong length for {} cells", g.len())));
        }
        let (nx, ny) = (g.nx, g.ny);
        if (a.nx, a.ny) != (nx, ny) || [&a.w, &a.e, &a.s, &a.n, &a.rhs].iter().any(|v| v.len() != g.len()) {
            return Err(crate::error::SfrError::Shape(format!(
                "stencil of {} x {} cells for a {nx} x {ny} grid",
                a.nx, a.ny
            )));
        }
        let tk = 0.5 * dt * problem.spot_size / (g.h * g.h);
        let mut left = vec![0.0; ny];
        let mut right = vec![0.0; ny];
        let mut bottom = vec![0.0; nx];
        let mut top = vec![0.0; nx];
        for j in 0..ny {
            let (kl, kr) = (g.idx(0, j), g.idx(nx - 1, j));
            if problem.active(kl) {
                left[j] = problem.boundary_coeffs(problem.bcs.left[j], -problem.dx[kl], g.h).0;
            }
            if problem.active(kr) {
                right[j] = problem.boundary_coeffs(problem.bcs.right[j], problem.dx[kr], g.h).0;
            }
        }
        for i in 0..nx {
            let (kb, kt) = (g.idx(i, 0), g.idx(i, ny - 1));
            if problem.active(kb) {
                bottom[i] = problem.boundary_coeffs(problem.bcs.bottom[i], -problem.dy[kb], g.h).0;
            }
            if problem.active(kt) {
                top[i] = problem.boundary_coeffs(problem.bcs.top[i], problem.dy[kt], g.h).0;
            }
        }
        let mut density_faces = Vec::new();
        let mut density_b = 0.0;
        for (k, bc, dn, along_x, area) in problem.edge_faces_drift_sides() {
            if let FaceBc::Dirichlet(rb) = bc {
                if rb > 0.0 {
                    let (d, r) = problem.boundary_coeffs(bc, dn, area);
                    density_faces.push((k, along_x, d));
                    density_b += r;
                }
            }
        }
        let Stencil5 { w, e, s, n, rhs, .. } = a;
        let mut adi = Adi {
            nx,
            ny,
            tk,
            w,
            e,
            s,
            n,
            b: rhs,
            left,
            right,
            bottom,
            top,
            density_faces,
            density_b,
            fx: Tridiag { il: Vec::new(), m: Vec::new(), u: Vec::new() },
            fy: Tridiag { il: Vec::new(), m: Vec::new(), u: Vec::new() },
            zeros: vec![0.0; nx],
            mid: vec![0.0; nx * ny],
        };
        adi.fx = adi.factor_rows();
        adi.fy = adi.factor_columns();
        Ok(adi)
    }

    /// Diagonal of `A_x` at cell `(i, j)`.
    #[inline(always)]
    fn diag_x(&self, i: usize, j: usize) -> f64 {
        let k = j * self.nx + i;
        let mut d = 0.0;
        if i > 0 {
            d -= self.e[k - 1];
        } else {
            d += self.left[j];
        }
        if i + 1 < self.nx {
            d -= self.w[k + 1];
        } else {
            d += self.right[j];
        }
        d
    }

    /// Diagonal of `A_y` at cell `(i, j)`.
    #[inline(always)]
    fn diag_y(&self, i: usize, j: usize) -> f64 {
        let (nx, k) = (self.nx, j * self.nx + i);
        let mut d = 0.0;
        if j > 0 {
            d -= self.n[k - nx];
        } else {
            d += self.bottom[i];
        }
        if j + 1 < self.ny {
            d -= self.s[k + nx];
        } else {
            d += self.top[i];
        }
        d
    }

    fn factor_rows(&self) -> Tridiag {
        let (nx, ny, tk) = (self.nx, self.ny, self.tk);
        let mut il = vec![0.0; nx * ny];
        let mut m = vec![0.0; nx * ny];
        let mut u = vec![0.0; nx * ny];
        il.par_chunks_mut(nx).zip(m.par_chunks_mut(nx)).zip(u.par_chunks_mut(nx)).enumerate().for_each(
            |(j, ((il, m), u))| {
                let o = j * nx;
                let mut u_prev = 0.0;
                for i in 0..nx {
                    let sub = if i > 0 { tk * self.w[o + i] } else { 0.0 };
                    let piv = 1.0 + tk * self.diag_x(i, j) - sub * u_prev;
                    il[i] = 1.0 / piv;
                    m[i] = sub * il[i];
                    u[i] = if i + 1 < nx { tk * self.e[o + i] * il[i] } else { 0.0 };
                    u_prev = u[i];
                }
            },
        );
        Tridiag { il, m, u }
    }

    fn factor_columns(&self) -> Tridiag {
        let (nx, ny, tk) = (self.nx, self.ny, self.tk);
        let mut il = vec![0.0; nx * ny];
        let mut m = vec![0.0; nx * ny];
        let mut u = vec![0.0; nx * ny];
        for j in 0..ny {
            let o = j * nx;
            for i in 0..nx {
                let k = o + i;
                let sub = if j > 0 { tk * self.s[k] } else { 0.0 };
                let u_prev = if j > 0 { u[k - nx] } else { 0.0 };
                let piv = 1.0 + tk * self.diag_y(i, j) - sub * u_prev;
                il[k] = 1.0 / piv;
                m[k] = sub * il[k];
                u[k] = if j + 1 < ny { tk * self.n[k] * il[k] } else { 0.0 };
            }
        }
        Tridiag { il, m, u }
    }

    /// `tau kappa`.
    pub fn tau_kappa(&self) -> f64 {
        self.tk
    }

    /// Largest `|r|` of the half-step amplification `r = (1 - a)/(1 + a)`, `a = tk lambda`,
    /// over the eigenvalues `lambda` of `A_x` and `A_y`, bounded by Gershgorin's column
    /// bound `lambda <= 2 max diag` (each column sums to its edge outflow). Near 1, the
    /// stiffest modes (sharp features, in one direction) ring instead of decaying: a step
    /// damps them by only this factor, where they should vanish at once.
    pub fn stiff_amplification(&self) -> f64 {
        let (nx, ny) = (self.nx, self.ny);
        let lam = (0..ny)
            .into_par_iter()
            .map(|j| (0..nx).fold(0.0f64, |a, i| a.max(self.diag_x(i, j)).max(self.diag_y(i, j))))
            .reduce(|| 0.0, f64::max);
        let a = 2.0 * self.tk * lam;
        ((a - 1.0) / (a + 1.0)).abs()
    }

    /// Outflow through the left/right edge faces, `sum A_x v` (interior faces cancel).
    fn out_x(&self, v: &[f64]) -> f64 {
        let nx = self.nx;
        (0..self.ny).map(|j| self.left[j] * v[j * nx] + self.right[j] * v[j * nx + nx - 1]).sum()
    }

    /// Outflow through the bottom/top edge faces, `sum A_y v`.
    fn out_y(&self, v: &[f64]) -> f64 {
        let top = (self.ny - 1) * self.nx;
        (0..self.nx).map(|i| self.bottom[i] * v[i] + self.top[i] * v[top + i]).sum()
    }

    /// Outflow through the density-source faces on the left/right (`x`) or bottom/top
    /// edges, at density `v`.
    fn density_out(&self, v: &[f64], x: bool) -> f64 {
        self.density_faces.iter().filter(|f| f.1 == x).map(|(k, _, d)| d * v[*k]).sum()
    }

    fn b_sum(&self) -> f64 {
        let (nx, ny) = (self.nx, self.ny);
        let mut t: f64 = self.b[..nx].iter().sum();
        if ny > 1 {
            t += self.b[(ny - 1) * nx..].iter().sum::<f64>();
        }
        for j in 1..ny.saturating_sub(1) {
            t += self.b[j * nx];
            if nx > 1 {
                t += self.b[j * nx + nx - 1];
            }
        }
        t
    }

    /// Right-hand side of the row sweep for row `j`: `rho - tk A_y rho` (if `explicit`)
    /// `+ tk b` (if `with_b`), written to `out`.
    #[inline(always)]
    fn rhs_row(&self, rho: &[f64], j: usize, explicit: bool, with_b: bool, out: &mut [f64]) {
        let (nx, ny, tk) = (self.nx, self.ny, self.tk);
        let o = j * nx;
        let cur = &rho[o..o + nx];
        if explicit {
            let z = &self.zeros[..];
            let (prev, n_prev) = if j > 0 { (&rho[o - nx..o], &self.n[o - nx..o]) } else { (z, z) };
            let (next, s_next) =
                if j + 1 < ny { (&rho[o + nx..o + 2 * nx], &self.s[o + nx..o + 2 * nx]) } else { (z, z) };
            row_explicit(tk, out, cur, prev, next, &self.s[o..o + nx], &self.n[o..o + nx], n_prev, s_next);
            if j == 0 {
                out.iter_mut().zip(cur).zip(&self.bottom).for_each(|((v, c), bb)| *v -= tk * bb * c);
            }
            if j + 1 == ny {
                out.iter_mut().zip(cur).zip(&self.top).for_each(|((v, c), bt)| *v -= tk * bt * c);
            }
        } else {
            out.copy_from_slice(cur);
        }
        if with_b {
            if j == 0 || j + 1 == ny {
                out.iter_mut().zip(&self.b[o..o + nx]).for_each(|(v, b)| *v += tk * b);
            } else {
                out[0] += tk * self.b[o];
                if nx > 1 {
                    out[nx - 1] += tk * self.b[o + nx - 1];
                }
            }
        }
    }

    /// Row sweep: `(I + tk A_x) out = rhs_row(rho)` for every row. Per group of [`INTERLEAVE`]
    /// rows: the right-hand sides (vectorised) into cache-resident scratch rows, the
    /// recurrences interleaved, the results streamed out: one pass over memory.
    fn sweep_rows(&self, rho: &[f64], out: &mut [f64], explicit: bool, with_b: bool) {
        let nx = self.nx;
        let f = &self.fx;
        out.par_chunks_mut(ROWS * nx).enumerate().for_each(|(blk, rows)| {
            let j0 = blk * ROWS;
            let nr = rows.len() / nx;
            let mut work = vec![0.0; INTERLEAVE * nx];
            let mut r = 0;
            while r < nr {
                let k = INTERLEAVE.min(nr - r);
                for q in 0..k {
                    self.rhs_row(rho, j0 + r + q, explicit, with_b, &mut work[q * nx..(q + 1) * nx]);
                }
                let o = (j0 + r) * nx;
                if k == INTERLEAVE {
                    let span = o..o + k * nx;
                    rows_solve::<INTERLEAVE>(&mut work, nx, &f.il[span.clone()], &f.m[span.clone()], &f.u[span]);
                } else {
                    for q in 0..k {
                        let oq = o + q * nx;
                        rows_solve::<1>(
                            &mut work[q * nx..(q + 1) * nx],
                            nx,
                            &f.il[oq..oq + nx],
                            &f.m[oq..oq + nx],
                            &f.u[oq..oq + nx],
                        );
                    }
                }
                stream_copy(&mut rows[r * nx..(r + k) * nx], &work[..k * nx]);
                r += k;
            }
            stream_fence();
        });
    }

    /// `rho - tk A_x rho` at cell `(i, j)` (any `i`).
    #[inline(always)]
    fn explicit_x_at(&self, rho: &[f64], i: usize, j: usize) -> f64 {
        let k = j * self.nx + i;
        let mut a = self.diag_x(i, j) * rho[k];
        if i > 0 {
            a += self.w[k] * rho[k - 1];
        }
        if i + 1 < self.nx {
            a += self.e[k] * rho[k + 1];
        }
        rho[k] - self.tk * a
    }

    /// Column sweep: `(I + tk A_y) out = rho - tk A_x rho` (if `explicit`) `+ tk b` (if
    /// `with_b`): the forward recurrence runs up the rows over a strip of whole columns
    /// (streaming, vectorised across the columns), the backward one down again.
    /// Returns `sum out`, accumulated during the backward recurrence.
    fn sweep_columns(&self, rho: &[f64], out: &mut [f64], explicit: bool, with_b: bool) -> f64 {
        let (nx, ny, tk) = (self.nx, self.ny, self.tk);
        let f = &self.fy;
        // one strip of whole columns per thread: every column is independent and the
        // column sums are added in column order, so nothing depends on the strips
        let strip = nx.div_ceil(rayon::current_num_threads().max(1));
        let ptr = SyncPtr(out.as_mut_ptr());
        let mut colsum = vec![0.0; nx];
        colsum.par_chunks_mut(strip).enumerate().for_each(|(st, acc)| {
            let p = ptr;
            let (i0, i1) = (st * strip, ((st + 1) * strip).min(nx));
            // interior columns (no edge face, both x neighbours present)
            let (a0, a1) = (i0.max(1), i1.min(nx.saturating_sub(1)));
            let edge = |j: usize| -> bool { j == 0 || j + 1 == ny };
            let wd = i1 - i0;
            // the forward recurrence runs in two cache-resident scratch rows (this row and
            // the one below); each finished row is streamed out to `out`
            let mut row = vec![0.0; wd];
            let mut prev = vec![0.0; wd];
            for j in 0..ny {
                let o = j * nx;
                let rhs_at = |i: usize| -> f64 {
                    let mut v = if explicit { self.explicit_x_at(rho, i, j) } else { rho[o + i] };
                    if with_b && (edge(j) || i == 0 || i + 1 == nx) {
                        v += tk * self.b[o + i];
                    }
                    v
                };
                for i in (i0..a0).chain(a1.max(a0)..i1) {
                    let k = o + i;
                    row[i - i0] = rhs_at(i) * f.il[k] - f.m[k] * prev[i - i0];
                }
                if a1 > a0 {
                    let r = a0 - 1..a1 + 1;
                    let b = if edge(j) && with_b { Some(&self.b[o + a0..o + a1]) } else { None };
                    column_forward(
                        tk,
                        explicit,
                        &mut row[a0 - i0..a1 - i0],
                        &prev[a0 - i0..a1 - i0],
                        &rho[o..o + nx][r.clone()],
                        &self.w[o..o + nx][r.clone()],
                        &self.e[o..o + nx][r],
                        &f.il[o + a0..o + a1],
                        &f.m[o + a0..o + a1],
                        b,
                    );
                }
                // SAFETY: this task alone writes columns i0..i1 of `out`.
                stream_copy(unsafe { std::slice::from_raw_parts_mut(p.0.add(o + i0), wd) }, &row);
                std::mem::swap(&mut row, &mut prev);
            }
            stream_fence();
            // per-column sums, starting with the top row (final after the forward pass)
            let top = (ny - 1) * nx;
            // SAFETY: as above.
            acc.copy_from_slice(unsafe { std::slice::from_raw_parts(p.0.add(top + i0), wd) });
            for j in (0..ny.saturating_sub(1)).rev() {
                let o = j * nx;
                // SAFETY: as above (row j + 1 of this strip is final).
                let (row, next) = unsafe {
                    (
                        std::slice::from_raw_parts_mut(p.0.add(o + i0), wd),
                        std::slice::from_raw_parts(p.0.add(o + nx + i0), wd),
                    )
                };
                column_backward(row, next, &f.u[o + i0..o + i1], acc);
            }
        });
        colsum.iter().sum()
    }

    /// One Peaceman–Rachford step of `dt` from `rho` (in place); returns the step's
    /// in/outflow (density units times `h²`-free face sums: multiply by `h²` for spots).
    pub fn step(&mut self, rho: &mut [f64]) -> AdiBalance {
        let out0 = self.out_y(rho);
        let mut dens = if self.density_faces.is_empty() { 0.0 } else { self.density_out(rho, false) };
        let mut mid = std::mem::take(&mut self.mid);
        self.sweep_rows(rho, &mut mid, true, true);
        let out_mid = self.out_x(&mid);
        let sum = self.sweep_columns(&mid, rho, true, true);
        let out1 = self.out_y(rho);
        if !self.density_faces.is_empty() {
            dens += 2.0 * self.density_out(&mid, true) + self.density_out(rho, false);
        }
        self.mid = mid;
        let tk = self.tk;
        AdiBalance {
            inflow: 2.0 * tk * self.b_sum(),
            outflow: tk * (out0 + 2.0 * out_mid + out1),
            sum,
            density_inflow: 2.0 * tk * self.density_b - tk * dens,
        }
    }

    /// One first-order step of `dt` by two split implicit-Euler substeps of `dt/2`
    /// (`(I + tk A_x) v = rho + tk b`, `(I + tk A_y) rho' = v`, twice), with the factors of
    /// [`Adi::step`]: positivity-preserving and strongly damping (a start from rough data).
    pub fn lie_step(&mut self, rho: &mut [f64]) -> AdiBalance {
        let mut mid = std::mem::take(&mut self.mid);
        let tk = self.tk;
        let (mut outflow, mut sum, mut dens) = (0.0, 0.0, 0.0);
        for _ in 0..2 {
            self.sweep_rows(rho, &mut mid, false, true);
            outflow += tk * self.out_x(&mid);
            sum = self.sweep_columns(&mid, rho, false, false);
            outflow += tk * self.out_y(rho);
            if !self.density_faces.is_empty() {
                dens += tk * (self.density_out(&mid, true) + self.density_out(rho, false));
            }
        }
        self.mid = mid;
        AdiBalance { inflow: 2.0 * tk * self.b_sum(), outflow, sum, density_inflow: 2.0 * tk * self.density_b - dens }
    }

    /// `(A_x v, A_y v)` (tests: the split must add up to the assembled operator).
    pub fn split_apply(&self, v: &[f64]) -> (Vec<f64>, Vec<f64>) {
        let (nx, ny) = (self.nx, self.ny);
        let mut ax = vec![0.0; nx * ny];
        let mut ay = vec![0.0; nx * ny];
        for j in 0..ny {
            for i in 0..nx {
                let k = j * nx + i;
                ax[k] = (v[k] - self.explicit_x_at(v, i, j)) / self.tk;
                let mut a = self.diag_y(i, j) * v[k];
                if j > 0 {
                    a += self.s[k] * v[k - nx];
                }
                if j + 1 < ny {
                    a += self.n[k] * v[k + nx];
                }
                ay[k] = a;
            }
        }
        (ax, ay)
    }

    /// The intermediate density `rho*` of the last step.
    pub fn intermediate(&self) -> &[f64] {
        &self.mid
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::Grid;
    use crate::presets::{silo_problem, SiloParams};
    use crate::spot::{solve_spot, Boundaries, FaceBc, FluxScheme, SolverChoice};

    fn max_abs(v: &[f64]) -> f64 {
        v.iter().fold(0.0f64, |a, x| a.max(x.abs()))
    }

    /// A silo-like box with every kind of edge face, corners included, a varying drift and
    /// an internal obstacle (mask), so each piece of the split is exercised.
    fn mixed(nx: usize, ny: usize) -> (Grid, Vec<f64>, Vec<f64>, Boundaries, Vec<bool>) {
        let g = Grid::new(nx, ny, 0.5, 0.0, 0.0).unwrap();
        let mut dx = vec![0.0; g.len()];
        let mut dy = vec![0.0; g.len()];
        for j in 0..ny {
            for i in 0..nx {
                let (x, y) = (g.xc(i), g.yc(j));
                dx[g.idx(i, j)] = 0.3 * (0.4 * y).sin();
                dy[g.idx(i, j)] = -0.8 + 0.2 * (0.3 * x).cos();
            }
        }
        let mut bcs = Boundaries::uniform(&g, FaceBc::Wall);
        bcs.top = vec![FaceBc::Flux(1.0); nx];
        bcs.top[0] = FaceBc::Dirichlet(0.7);
        for i in nx / 3..nx / 2 {
            bcs.bottom[i] = FaceBc::Dirichlet(0.0);
        }
        bcs.bottom[0] = FaceBc::Outflow;
        bcs.left[0] = FaceBc::Outflow;
        bcs.right[ny - 1] = FaceBc::Dirichlet(0.2);
        bcs.right[ny / 2] = FaceBc::Outflow;
        let mut mask = vec![true; g.len()];
        for j in ny / 2..ny / 2 + 3 {
            for i in nx / 2..nx / 2 + 4 {
                mask[g.idx(i, j)] = false;
            }
        }
        (g, dx, dy, bcs, mask)
    }

    #[test]
    fn split_adds_up_to_the_assembled_operator() {
        let (g, dx, dy, bcs, mask) = mixed(23, 17);
        for scheme in [FluxScheme::ScharfetterGummel, FluxScheme::Central] {
            let prob = SpotProblem { grid: &g, dx: &dx, dy: &dy, spot_size: 3.0, bcs: &bcs, scheme, mask: Some(&mask) };
            let a = prob.stencil().unwrap();
            let adi = Adi::new(&prob, a.clone(), 0.7).unwrap();
            let v: Vec<f64> = (0..g.len()).map(|k| if mask[k] { 1.0 + (k as f64 * 0.37).sin() } else { 0.0 }).collect();
            let (ax, ay) = adi.split_apply(&v);
            let mut av = vec![0.0; g.len()];
            a.apply(&v, &mut av);
            let scale = max_abs(&av).max(1.0);
            for k in 0..g.len() {
                if mask[k] {
                    assert!(
                        (ax[k] + ay[k] - av[k]).abs() < 1e-13 * scale,
                        "{scheme:?} cell {k}: {} vs {}",
                        ax[k] + ay[k],
                        av[k]
                    );
                } else {
                    assert_eq!((ax[k], ay[k]), (0.0, 0.0));
                }
            }
            // interior faces cancel: the column sums are the edge outflow
            let ones: Vec<f64> = mask.iter().map(|m| if *m { 1.0 } else { 0.0 }).collect();
            let (sx, sy) = adi.split_apply(&ones);
            let tot_x: f64 = sx.iter().sum();
            let tot_y: f64 = sy.iter().sum();
            assert!((tot_x - adi.out_x(&ones)).abs() < 1e-12 && (tot_y - adi.out_y(&ones)).abs() < 1e-12);
        }
    }

    #[test]
    fn each_half_step_solves_its_equation_and_spots_balance() {
        let (g, dx, dy, bcs, mask) = mixed(40, 31);
        let prob = SpotProblem {
            grid: &g,
            dx: &dx,
            dy: &dy,
            spot_size: 3.0,
            bcs: &bcs,
            scheme: FluxScheme::ScharfetterGummel,
            mask: Some(&mask),
        };
        let a = prob.stencil().unwrap();
        let b = a.rhs.clone();
        let mut adi = Adi::new(&prob, a, 0.8).unwrap();
        let tk = adi.tau_kappa();
        let mut rho: Vec<f64> =
            (0..g.len()).map(|k| if mask[k] { 0.5 + 0.5 * (k as f64 * 0.11).cos() } else { 0.0 }).collect();
        let h2 = g.h * g.h;
        for step in 0..6 {
            let before = rho.clone();
            let n0: f64 = rho.iter().sum::<f64>() * h2;
            let bal = if step < 2 { adi.lie_step(&mut rho) } else { adi.step(&mut rho) };
            let n1: f64 = rho.iter().sum::<f64>() * h2;
            let change = h2 * (bal.inflow - bal.outflow);
            assert!((bal.sum * h2 - n1).abs() < 1e-13 * n1, "fused sum {} vs {n1}", bal.sum * h2);
            assert!(((n1 - n0) - change).abs() < 1e-13 * n1, "step {step}: {} vs {change}", n1 - n0);
            assert!(rho.iter().zip(&mask).all(|(r, m)| m | (*r == 0.0)), "a masked cell changed");
            if step >= 2 {
                // (I + tk Ax) mid = (I - tk Ay) before + tk b and (I + tk Ay) rho = (I - tk Ax) mid + tk b
                let mid = adi.intermediate().to_vec();
                let (ax_m, _) = adi.split_apply(&mid);
                let (_, ay_0) = adi.split_apply(&before);
                let (_, ay_1) = adi.split_apply(&rho);
                let mut r1 = 0.0f64;
                let mut r2 = 0.0f64;
                for k in 0..g.len() {
                    r1 = r1.max((mid[k] + tk * ax_m[k] - before[k] + tk * ay_0[k] - tk * b[k]).abs());
                    r2 = r2.max((rho[k] + tk * ay_1[k] - mid[k] + tk * ax_m[k] - tk * b[k]).abs());
                }
                assert!(r1 < 1e-13 * max_abs(&mid) && r2 < 1e-13 * max_abs(&rho), "half-step residuals {r1:e} {r2:e}");
            } else {
                assert!(rho.iter().all(|r| *r >= 0.0), "split implicit Euler keeps rho >= 0");
            }
        }
    }

    #[test]
    fn refuses_a_stencil_of_another_grid() {
        let (g, dx, dy, bcs, mask) = mixed(23, 17);
        let prob = SpotProblem {
            grid: &g,
            dx: &dx,
            dy: &dy,
            spot_size: 3.0,
            bcs: &bcs,
            scheme: FluxScheme::ScharfetterGummel,
            mask: Some(&mask),
        };
        let other = Stencil5::zeros(23, 16);
        assert!(matches!(Adi::new(&prob, other, 0.5), Err(crate::error::SfrError::Shape(_))));
        assert!(Adi::new(&prob, prob.stencil().unwrap(), -1.0).is_err());
    }

    #[test]
    fn fixed_point_is_the_steady_solution() {
        let (g, dx, dy, bcs, mask) = mixed(40, 31);
        let prob = SpotProblem {
            grid: &g,
            dx: &dx,
            dy: &dy,
            spot_size: 3.0,
            bcs: &bcs,
            scheme: FluxScheme::ScharfetterGummel,
            mask: Some(&mask),
        };
        let steady = solve_spot(&prob, SolverChoice::Direct).unwrap().rho;
        let mut adi = Adi::new(&prob, prob.stencil().unwrap(), 2.0).unwrap();
        let a = prob.stencil().unwrap();
        let mut rho = vec![0.0; g.len()];
        let mut last = f64::INFINITY;
        for round in 0..5 {
            for _ in 0..400 {
                adi.step(&mut rho);
            }
            let err = rho.iter().zip(&steady).fold(0.0f64, |a, (x, y)| a.max((x - y).abs())) / max_abs(&steady);
            let mut r = vec![0.0; g.len()];
            a.residual(&a.rhs, &rho, &mut r);
            let res = crate::spot::multigrid::norm(&r) / crate::spot::multigrid::norm(&a.rhs);
            eprintln!(
                "ADI after {} steps: distance to the LU steady solution {err:e}, residual {res:e}",
                400 * (round + 1)
            );
            if round == 4 {
                // stationary: the last 400 steps changed nothing beyond round-off
                assert!(err < 1e-12 && res < 1e-12 && (err - last).abs() < 1e-12, "{err:e} {res:e}");
            }
            last = err;
        }
    }

    #[test]
    fn bitwise_equal_for_any_thread_count() {
        let p = SiloParams { width: 37.0, height: 29.0, ..Default::default() };
        let (g, _, d, bcs) = silo_problem(&p).unwrap();
        let prob = SpotProblem {
            grid: &g,
            dx: &d.dx,
            dy: &d.dy,
            spot_size: p.spot_size,
            bcs: &bcs,
            scheme: p.scheme,
            mask: None,
        };
        let run = |threads: usize| {
            let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
            pool.install(|| {
                let mut adi = Adi::new(&prob, prob.stencil().unwrap(), 0.5).unwrap();
                let mut rho = vec![0.0; g.len()];
                adi.lie_step(&mut rho);
                for _ in 0..10 {
                    adi.step(&mut rho);
                }
                rho
            })
        };
        let one = run(1);
        assert!(one.iter().any(|v| *v > 0.0));
        assert_eq!(one, run(2));
        assert_eq!(one, run(3));
    }

    /// Zero drift in a closed box: `cos(pi x/Lx) cos(pi y/Ly)` decays as
    /// `exp(-D pi² (1/Lx² + 1/Ly²) t)`, `D = L_s²/2` (time in `dt_s`, lengths in d). Refining
    /// `h` and `dt` together by 2 must cut the error by 4 (second order in both).
    #[test]
    fn decaying_mode_converges_at_second_order_in_space_and_time() {
        let (lx, ly, ls, t_end) = (12.0, 9.0, 3.0, 1.0);
        let dcoef = 0.5 * ls * ls;
        let exact = (-dcoef * std::f64::consts::PI.powi(2) * (1.0 / (lx * lx) + 1.0 / (ly * ly)) * t_end).exp();
        let mut errs = Vec::new();
        for r in [1usize, 2, 4] {
            let h = 0.5 / r as f64;
            let (nx, ny) = ((lx / h).round() as usize, (ly / h).round() as usize);
            let g = Grid::new(nx, ny, h, 0.0, 0.0).unwrap();
            let z = vec![0.0; g.len()];
            let bcs = Boundaries::uniform(&g, FaceBc::Wall);
            let prob = SpotProblem {
                grid: &g,
                dx: &z,
                dy: &z,
                spot_size: ls,
                bcs: &bcs,
                scheme: FluxScheme::ScharfetterGummel,
                mask: None,
            };
            let dt = 0.5 / r as f64;
            let mut adi = Adi::new(&prob, prob.stencil().unwrap(), dt).unwrap();
            let mode = |i: usize, j: usize| {
                let (x, y) = (g.xc(i), g.yc(j));
                (std::f64::consts::PI * x / lx).cos() * (std::f64::consts::PI * y / ly).cos()
            };
            let mut rho: Vec<f64> = (0..g.len()).map(|k| mode(k % nx, k / nx)).collect();
            let steps = (t_end / dt).round() as usize;
            for _ in 0..steps {
                adi.step(&mut rho);
            }
            let err = (0..g.len()).fold(0.0f64, |a, k| a.max((rho[k] - exact * mode(k % nx, k / nx)).abs())) / exact;
            errs.push(err);
        }
        let orders: Vec<f64> = errs.windows(2).map(|w| (w[0] / w[1]).log2()).collect();
        eprintln!("ADI decaying mode: errors {errs:?}, orders {orders:?}");
        assert!(errs[0] < 2e-2, "{errs:?}");
        assert!(orders.iter().all(|o| (1.9..2.2).contains(o)), "orders {orders:?}");
    }
}
