//! Full multigrid (FMG) stopped at the discretisation error (theory §4.7), and the
//! work-unit count of every multigrid solve.

use super::*;

/// Default fraction `eta` of the stopping rule of [`Hierarchy::fmg`]: cycling on the
/// fine level stops once the estimated algebraic error is at most `eta` times the
/// estimated discretisation error (theory §4.7).
pub const FMG_ETA: f64 = 0.05;
/// Default pre- and post-smoothing sweeps of the full-multigrid cycles: V(2,1) (V(1,1)
/// cycles contract by only 0.4–0.6 on the drift-dominated coarse levels of a 4096²
/// silo, and fall back to the residual solve there).
pub const FMG_SWEEPS: (usize, usize) = (2, 1);
/// Default half-width (cells, on every level) of the boxes of local relaxation around
/// the singular points of the right-hand side in the full-multigrid cycles.
pub const FMG_LOCAL_RADIUS: usize = 16;
/// Default extra Gauss–Seidel sweeps over each box of local relaxation, on each side
/// of every level's coarse-grid correction.
pub const FMG_LOCAL_SWEEPS: usize = 4;
/// Coarsest level (cells) of a hierarchy built for full multigrid: deeper than
/// [`COARSEST_MAX`], so that the direct solve the FMG starts from and every cycle ends
/// in costs a small share of a fine residual even on small grids.
pub const FMG_COARSEST_MAX: usize = 512;
/// Coarsest level (cells) of the full-multigrid hierarchy of a grid of `cells` cells:
/// [`FMG_COARSEST_MAX`], or a 4096th of the fine cells on grids above 2²¹ cells. The
/// direct solve of a level of `n_c` cells then costs about `0.4 n_c^{3/2} / N` work
/// units (0.0125 at 8192²), and a huge grid does not descend to levels whose cells
/// are a hundred spot sizes wide, where the drift dominates and a V-cycle contracts
/// poorly.
pub fn fmg_coarsest_max(cells: usize) -> usize {
    FMG_COARSEST_MAX.max(cells / 4096)
}
/// Fine-level cycles after which full multigrid hands over to the residual-tolerance
/// solve if the stopping rule is not met.
pub const FMG_MAX_CYCLES: usize = 12;

/// Work units of a rediscretised transfer of a vector (the sum of 2×2 blocks), per
/// cell of the finer level: one addition per cell against the ten flops of a residual.
const RESTRICT_WU: f64 = 0.25;
/// Work units of the bicubic prolongation of a solution, per fine cell (four
/// multiply-adds along `x` on half the rows, four along `y` on every cell: 12 flops).
const CUBIC_WU: f64 = 1.5;

impl Hierarchy {
    /// Cells of level `l` over the cells of the fine level.
    fn frac(&self, l: usize) -> f64 {
        self.levels[l].len() as f64 / self.levels[0].len() as f64
    }

    /// Work units of one direct solve on the coarsest level: `2 n_c m_c / (5 N)`, the
    /// entries of a banded LU of the coarsest `n_c` cells (bandwidth `m_c` = its smaller
    /// size; an upper bound on the fill of the ordered sparse LU of such a small grid)
    /// over the five entries per row of the fine operator (`N` cells).
    pub fn coarsest_work(&self) -> f64 {
        let c = &self.levels[self.levels.len() - 1];
        2.0 * c.len() as f64 * c.nx.min(c.ny) as f64 / (5.0 * self.levels[0].len() as f64)
    }

    /// Work units of one V-cycle from level `l` (see [`Hierarchy::work_units`]).
    pub fn vcycle_work(&self, l: usize) -> f64 {
        // sweeps, the prolongation, and the residual: half of one after a sweep (one
        // colour, see `Op::restrict_residual`)
        let residual = if self.sweeps > 0 { 0.5 } else { 1.0 };
        let per_cell = (self.sweeps + self.post_sweeps.unwrap_or(self.sweeps)) as f64 + 1.0 + residual;
        (l..self.levels.len() - 1).map(|m| per_cell * self.frac(m)).sum::<f64>()
            + self.coarsest_work()
            + self.local_work(l)
    }

    /// Work units spent by the last solve ([`Hierarchy::solve`] or [`Hierarchy::fmg`]).
    ///
    /// One work unit is one residual evaluation `b - A x` on the fine level (about ten
    /// flops per cell). A level of `n_l` cells costs `n_l / N` of that per pass: a
    /// red–black Gauss–Seidel sweep counts 1, a residual (with its fused restriction)
    /// 1, or 0.5 right after a sweep (only the colour not relaxed last is evaluated:
    /// the other's residual is zero; plus the full residual on the cells around the
    /// boxes of local relaxation, counted by [`Hierarchy::local_work`]), a bilinear
    /// prolongation 1, a bicubic one 1.5, a restriction of a right-hand side 0.25 (per
    /// cell of the finer level); the coarsest direct solve counts
    /// [`Hierarchy::coarsest_work`]; an operator application of BiCGStab counts 1.
    /// Vector updates, copies and norms are not counted; neither is the setup
    /// (rediscretisation and factorisation, [`MgStats::setup_seconds`]).
    pub fn work_units(&self) -> f64 {
        self.wu
    }

    /// Full multigrid for `A x = b` (theory §4.7), overwriting `x`, stopped at the
    /// discretisation error: the right-hand side is summed down the levels, the coarsest
    /// level solved directly, and each level starts from the bicubic interpolation of
    /// the next coarser one's solution, improved by in-place V-cycles of
    /// [`Hierarchy::fmg_sweeps`] sweeps and local relaxation around the singular points
    /// of `b` ([`Hierarchy::fmg_local_radius`], [`Hierarchy::fmg_local_sweeps`]; see
    /// [`Hierarchy::local_boxes`]) ([`Hierarchy::fmg_cycles`] on each coarse level,
    /// at least two on the second coarse level, whose last measures the contraction `q`
    /// of a cycle). On the fine level
    /// cycles go on until the algebraic error estimate `delta q / (1 - q)` (`delta` the
    /// change of the last cycle, `q` the ratio of the last two changes, or the coarse
    /// level's for the first) is at most [`Hierarchy::fmg_eta`] times the discretisation
    /// error estimate `||x_h - P x_2h|| / 3` (the difference from the interpolated
    /// coarse solution; second order: `u_h - u_2h ≈ -3 C h²`), both in the
    /// root-mean-square norm relative to `||x||` (a maximum norm would be dominated by
    /// the few cells at a singularity, such as an orifice edge, where the difference
    /// between levels decays at first order only). If that
    /// does not happen within `max_cycles` fine cycles, or a cycle contracts by less
    /// than [`STALL_FACTOR`], the solve hands over to [`Hierarchy::solve`] to the
    /// relative residual `fallback_tol` from the current iterate. Errors on a pinned
    /// hierarchy (its coarse levels carry corrections only).
    pub fn fmg(&mut self, b: &[f64], x: &mut [f64], max_cycles: usize, fallback_tol: f64) -> Result<MgStats> {
        let n = self.fine.len();
        if b.len() != n || x.len() != n {
            return Err(SfrError::Shape(format!("rhs/solution of length {}/{} for {n} unknowns", b.len(), x.len())));
        }
        crate::error::all_finite("rhs", b)?;
        if self.pins.iter().any(Option::is_some) {
            return Err(SfrError::Solver(
                "full multigrid needs an unpinned problem (a pinned hierarchy's coarse levels carry corrections only)"
                    .into(),
            ));
        }
        let t0 = std::time::Instant::now();
        self.vcycles = 0;
        self.wu = 0.0;
        let mut stats = self.fresh_stats();
        let bn = norm(b);
        if bn == 0.0 {
            x.iter_mut().for_each(|v| *v = 0.0);
            return Ok(stats);
        }
        let saved = self.sweeps;
        (self.sweeps, self.post_sweeps) = (self.fmg_sweeps.0, Some(self.fmg_sweeps.1));
        self.local = self.local_boxes(self.fmg_local_radius);
        self.local_sweeps = self.fmg_local_sweeps;
        let mut work = std::mem::take(&mut self.work);
        let done = self.fmg_cycles_all(b, x, max_cycles, &mut work, &mut stats);
        self.work = work;
        (self.sweeps, self.post_sweeps, self.local_sweeps) = (saved, None, 0);
        if !done? {
            let (wu, vc, it) = (self.wu, self.vcycles, stats.iterations);
            let st = self.solve(b, x, fallback_tol, 500)?;
            stats = MgStats {
                iterations: it + st.iterations,
                vcycles: vc + st.vcycles,
                work_units: wu + st.work_units,
                solve_seconds: t0.elapsed().as_secs_f64(),
                ..st
            };
            return Ok(stats);
        }
        // the last fine cycle ended with a red–black sweep (colour 1, then 0) unless it
        // had no post-smoothing: then only colour 1 can have a residual
        let live = (self.fmg_sweeps.1 > 0).then_some(1);
        stats.residual = self.fine.op().residual_norm(b, x, live) / bn;
        self.wu += if live.is_some() { 0.5 } else { 1.0 };
        if !stats.residual.is_finite() {
            return Err(SfrError::Solver("full multigrid produced non-finite values".into()));
        }
        stats.vcycles = self.vcycles;
        stats.work_units = self.wu;
        stats.solve_seconds = t0.elapsed().as_secs_f64();
        Ok(stats)
    }

    /// The cycles of [`Hierarchy::fmg`]; `Ok(false)` when the stopping rule was not met.
    fn fmg_cycles_all(
        &mut self,
        b: &[f64],
        x: &mut [f64],
        max_cycles: usize,
        work: &mut [(Vec<f64>, Vec<f64>)],
        stats: &mut MgStats,
    ) -> Result<bool> {
        let nlev = self.levels.len();
        // right-hand sides of the coarse levels (rhs[l - 1] for level l): the fine one
        // summed over 2x2 blocks, the coarse cells' balances
        let mut rhs: Vec<Vec<f64>> = Vec::with_capacity(nlev - 1);
        for l in 1..nlev {
            let prev: &[f64] = if l == 1 { b } else { &rhs[l - 2] };
            let (nx, ny) = (self.levels[l - 1].nx, self.levels[l - 1].ny);
            rhs.push(sum_blocks(prev, nx, ny));
            self.wu += RESTRICT_WU * self.frac(l - 1);
        }
        let mut xc = rhs[nlev - 2].clone();
        crate::spot::lu_solve_in_place(&self.coarse_lu, &mut xc);
        self.wu += self.coarsest_work();
        // contraction of a cycle, measured on the coarse levels
        let mut q: Option<f64> = None;
        // the level that gets (at least) two cycles to measure it: the second coarse
        // one (a sixteenth of the fine cells), or the only intermediate one
        let q_level = 2.min(nlev.saturating_sub(2));
        for l in (1..nlev - 1).rev() {
            crate::cancel::check()?;
            let mut xl = vec![0.0; self.levels[l].len()];
            self.prolong_solution(l, &xc, &mut xl);
            let mut prev = xl.clone();
            let mut last: Option<f64> = None;
            let cycles = if l == q_level { self.fmg_cycles.max(2) } else { self.fmg_cycles.max(1) };
            for _ in 0..cycles {
                self.vcycle(l, &rhs[l - 1], &mut xl, &mut work[l..], false);
                self.wu += self.vcycle_work(l);
                self.vcycles += 1;
                let (change, _, _) = changes(&xl, &prev, None);
                if let Some(c0) = last {
                    q = Some(if c0 > 0.0 { change / c0 } else { 0.0 });
                }
                last = Some(change);
                prev.copy_from_slice(&xl);
            }
            xc = xl;
        }
        // the fine level
        self.prolong_solution(0, &xc, x);
        let start = x.to_vec();
        let mut prev = x.to_vec();
        let mut last: Option<f64> = None;
        loop {
            crate::cancel::check()?;
            self.vcycle(0, b, x, work, false);
            self.wu += self.vcycle_work(0);
            self.vcycles += 1;
            stats.iterations += 1;
            let (change, diff, xnorm) = changes(x, &prev, Some(&start));
            if !(change.is_finite() && xnorm.is_finite()) {
                return Err(SfrError::Solver("full multigrid produced non-finite values".into()));
            }
            if let Some(c0) = last {
                q = Some(if c0 > 0.0 { change / c0 } else { 0.0 });
            }
            last = Some(change);
            prev.copy_from_slice(x);
            let scale = if xnorm > 0.0 { xnorm } else { 1.0 };
            let disc = diff / 3.0 / scale;
            let alg = match q {
                Some(q) if q < 1.0 => change * q / (1.0 - q) / scale,
                _ => f64::INFINITY,
            };
            stats.discretisation_estimate = disc;
            stats.algebraic_estimate = alg;
            if alg <= self.fmg_eta * disc {
                return Ok(true);
            }
            if stats.iterations >= max_cycles || q.is_some_and(|q| q > STALL_FACTOR) {
                return Ok(false);
            }
        }
    }

    /// `x = P xc`: the bicubic (tensor Lagrange) interpolation of the solution of level
    /// `l + 1` onto level `l` (one-sided four-point stencils at closed edges, wrapping
    /// along a periodic `x`; linear where a coarse size is below 4).
    fn prolong_solution(&mut self, l: usize, xc: &[f64], x: &mut [f64]) {
        let (nx, ny, per) = (self.levels[l].nx, self.levels[l].ny, self.levels[l].periodic);
        cubic_prolong(xc, x, nx, ny, per);
        self.wu += CUBIC_WU * self.frac(l);
    }
}

/// Sum of `v` (`nx x ny`, both even) over each 2×2 block.
fn sum_blocks(v: &[f64], nx: usize, ny: usize) -> Vec<f64> {
    let (cnx, cny) = (nx / 2, ny / 2);
    let mut c = vec![0.0; cnx * cny];
    c.par_chunks_mut(cnx).enumerate().for_each(|(jc, row)| {
        let k0 = 2 * jc * nx;
        for (ic, out) in row.iter_mut().enumerate() {
            let k = k0 + 2 * ic;
            *out = v[k] + v[k + 1] + v[k + nx] + v[k + nx + 1];
        }
    });
    c
}

/// `(||x - prev||, ||x - start||, ||x||)` in the root-mean-square norm, summed in
/// fixed chunks in a fixed order (the same for any number of threads); the second is 0
/// without `start`.
fn changes(x: &[f64], prev: &[f64], start: Option<&[f64]>) -> (f64, f64, f64) {
    let partial: Vec<(f64, f64, f64)> = x
        .par_chunks(CHUNK)
        .enumerate()
        .map(|(c, xs)| {
            let o = c * CHUNK;
            xs.iter().enumerate().fold((0.0, 0.0, 0.0), |acc, (i, &v)| {
                let d = start.map_or(0.0, |s| v - s[o + i]);
                let p = v - prev[o + i];
                (acc.0 + p * p, acc.1 + d * d, acc.2 + v * v)
            })
        })
        .collect();
    let (a, b, c) = partial.iter().fold((0.0, 0.0, 0.0), |s, p| (s.0 + p.0, s.1 + p.1, s.2 + p.2));
    let n = x.len().max(1) as f64;
    ((a / n).sqrt(), (b / n).sqrt(), (c / n).sqrt())
}

/// Four-point Lagrange stencils of the cell-centred 2:1 interpolation along one
/// direction: for each of the `2 nc` fine cells, the coarse indices and weights.
fn stencils(nc: usize, periodic: bool) -> Vec<([usize; 4], [f64; 4])> {
    let m = nc.min(4);
    (0..2 * nc)
        .map(|i| {
            // position of fine cell i in coarse-index units
            let s = 0.5 * i as f64 - 0.25;
            let first = s.floor() as isize - (m as isize / 2 - 1);
            let base = if periodic && m == 4 { first } else { first.clamp(0, (nc - m) as isize) };
            let mut idx = [0usize; 4];
            let mut w = [0.0f64; 4];
            for a in 0..m {
                let ta = (base + a as isize) as f64;
                let mut wa = 1.0;
                for bb in 0..m {
                    if bb != a {
                        let tb = (base + bb as isize) as f64;
                        wa *= (s - tb) / (ta - tb);
                    }
                }
                idx[a] = (base + a as isize).rem_euclid(nc as isize) as usize;
                w[a] = wa;
            }
            (idx, w)
        })
        .collect()
}

/// `x = P xc` on an `nx x ny` fine grid from the `nx/2 x ny/2` coarse one: separable
/// bicubic interpolation of cell-centred values (exact for cubics in each direction).
pub(super) fn cubic_prolong(xc: &[f64], x: &mut [f64], nx: usize, ny: usize, periodic: bool) {
    let (cnx, cny) = (nx / 2, ny / 2);
    let sx = stencils(cnx, periodic);
    let sy = stencils(cny, false);
    // along x on every coarse row
    let mut t = vec![0.0; cny * nx];
    t.par_chunks_mut(nx).enumerate().for_each(|(jc, row)| {
        let c = &xc[jc * cnx..(jc + 1) * cnx];
        for (v, (idx, w)) in row.iter_mut().zip(&sx) {
            *v = w[0] * c[idx[0]] + w[1] * c[idx[1]] + w[2] * c[idx[2]] + w[3] * c[idx[3]];
        }
    });
    // along y
    x.par_chunks_mut(nx).zip(sy.par_iter()).for_each(|(row, (idx, w))| {
        let r = |a: usize| &t[idx[a] * nx..(idx[a] + 1) * nx];
        let (r0, r1, r2, r3) = (r(0), r(1), r(2), r(3));
        for i in 0..nx {
            row[i] = w[0] * r0[i] + w[1] * r1[i] + w[2] * r2[i] + w[3] * r3[i];
        }
    });
}
