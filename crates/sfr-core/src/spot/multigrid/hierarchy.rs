//! The hierarchy and the solver: V-cycles as a stationary iteration, BiCGStab when they stall.

use super::*;

/// How the solve went.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MgStats {
    /// Number of levels including the fine one.
    pub levels: usize,
    /// Cells of the coarsest (directly factorised) level.
    pub coarsest_cells: usize,
    /// Outer iterations (V-cycle iterations, then BiCGStab iterations if it took over).
    pub iterations: usize,
    /// V-cycles applied in all.
    pub vcycles: usize,
    /// Whether BiCGStab took over from the stationary V-cycle iteration.
    pub krylov: bool,
    /// Final true relative residual `||b - A x|| / ||b||` (after full multigrid's last
    /// sweep, over the colour not relaxed last: the other's is zero up to rounding).
    pub residual: f64,
    /// Seconds to build the hierarchy (coarse operators + coarsest LU, and the fine
    /// level's `f32` copy when a residual-tolerance solve made it).
    pub setup_seconds: f64,
    /// Seconds in the iterations.
    pub solve_seconds: f64,
    /// Work of the solve in work units (one unit: one fine-level residual evaluation;
    /// the costs are listed at [`Hierarchy::work_units`], theory §4.7).
    pub work_units: f64,
    /// Full multigrid ([`Hierarchy::fmg`]): the estimated discretisation error, RMS norm
    /// relative to the RMS of `x` (NaN for a residual-tolerance solve).
    pub discretisation_estimate: f64,
    /// Full multigrid: the estimated algebraic error after the last cycle, same norm (NaN
    /// for a residual-tolerance solve).
    pub algebraic_estimate: f64,
}

/// A multigrid hierarchy for one spot problem.
pub struct Hierarchy {
    /// The fine operator in `f64` (outer residuals).
    pub(super) fine: Stencil5,
    /// Preconditioner levels, fine first (the fine one's coefficients made on first use,
    /// [`Hierarchy::fine_f32`]).
    pub(super) levels: Vec<Stencil32>,
    /// Per level: the pinned (fine) or zero-correction (coarse) cell, if any.
    pub(super) pins: Vec<Option<usize>>,
    /// The pinned cell and its row before pinning (`diag, w, e, s, n, rhs`).
    pinned_row: Option<(usize, [f64; 6])>,
    pub(super) coarse_lu: faer::sparse::linalg::solvers::Lu<usize, f64>,
    /// Pre- and post-smoothing sweeps.
    pub sweeps: usize,
    /// A V-cycle iteration reducing the residual by less than this hands over to
    /// BiCGStab (default [`STALL_FACTOR`]; 0 forces BiCGStab after the first cycle).
    pub stall_factor: f64,
    /// Pre- and post-smoothing sweeps of the cycles of [`Hierarchy::fmg`] (default
    /// [`FMG_SWEEPS`]).
    pub fmg_sweeps: (usize, usize),
    /// V-cycles per coarse level in [`Hierarchy::fmg`] (default 1; the contraction is
    /// measured where a level gets two).
    pub fmg_cycles: usize,
    /// The fraction `eta` of the stopping rule of [`Hierarchy::fmg`] (default [`FMG_ETA`]).
    pub fmg_eta: f64,
    /// Half-width (cells, on every level) of the boxes of local relaxation of
    /// [`Hierarchy::fmg`] (default [`FMG_LOCAL_RADIUS`]).
    pub fmg_local_radius: usize,
    /// Lexicographic Gauss–Seidel sweeps over each box of local relaxation after the
    /// pre- and before the post-smoothing of every level of [`Hierarchy::fmg`]'s cycles
    /// (default [`FMG_LOCAL_SWEEPS`]; 0: none).
    pub fmg_local_sweeps: usize,
    /// Per level: the boxes of local relaxation of the cycles running now.
    pub(super) local: Vec<Vec<(usize, usize, usize, usize)>>,
    /// Sweeps over each of them (0 outside full multigrid).
    pub(super) local_sweeps: usize,
    /// Post-smoothing sweeps of the cycles running now, if not [`Hierarchy::sweeps`].
    pub(super) post_sweeps: Option<usize>,
    pub(super) setup_seconds: f64,
    pub(super) vcycles: usize,
    /// Work units spent since the solve began (see [`Hierarchy::work_units`]).
    pub(super) wu: f64,
    /// Per coarse level: right-hand side and correction buffers of the V-cycle.
    pub(super) work: Vec<(Vec<f64>, Vec<f64>)>,
}

impl Hierarchy {
    /// Builds the hierarchy (errors if the grid cannot be coarsened, see [`plan_levels`]).
    pub fn new(problem: &SpotProblem<'_>) -> Result<Self> {
        Self::with_coarsest(problem, COARSEST_MAX)
    }

    /// As [`Hierarchy::new`], halving until the coarsest level has at most
    /// `coarsest_max` cells.
    pub fn with_coarsest(problem: &SpotProblem<'_>, coarsest_max: usize) -> Result<Self> {
        Self::build(problem, coarsest_max, 0.0, None)
    }

    /// A hierarchy for the shifted operator `A + c |cell| I` (`|cell|` = cell area on each
    /// level), the matrix of an implicit time step of the spot equation.
    pub fn with_shift(problem: &SpotProblem<'_>, shift_per_area: f64) -> Result<Self> {
        Self::for_mesh_shifted(problem, COARSEST_MAX, shift_per_area)
    }

    /// The hierarchy of any mesh level for the shifted operator `A + c V` (`V` = cell
    /// volume on each level, [`MgLevel::mg_mass`]): the matrix of an implicit time step;
    /// coarsest level at most `coarsest_max` cells.
    pub fn for_mesh_shifted<L: MgLevel>(fine: &L, coarsest_max: usize, shift: f64) -> Result<Self> {
        if !(shift.is_finite() && shift >= 0.0) {
            return Err(SfrError::invalid("shift", shift, "finite and >= 0"));
        }
        Self::build(fine, coarsest_max, shift, None)
    }

    /// The hierarchy of any mesh level ([`MgLevel`]), coarsest level at most
    /// `coarsest_max` cells. `pin`: the flat index of a cell whose row is replaced by
    /// `rho_pin = 1` (the pinned cell of a singular walls-only problem); on every coarse
    /// level the cell containing it is a zero-correction (Dirichlet) cell, so that no
    /// level keeps the null space of the unpinned operator.
    pub fn for_mesh<L: MgLevel>(fine: &L, coarsest_max: usize, pin: Option<usize>) -> Result<Self> {
        Self::build(fine, coarsest_max, 0.0, pin)
    }

    fn build<L: MgLevel>(problem: &L, coarsest_max: usize, shift: f64, pin: Option<usize>) -> Result<Self> {
        let t0 = std::time::Instant::now();
        let (nx0, ny0) = problem.mg_shape();
        let nlev = plan_levels(nx0, ny0, coarsest_max.max(4)).ok_or_else(|| {
            SfrError::Solver(format!(
                "multigrid needs a grid that halves (both sizes even) down to at most {COARSEST_LIMIT} cells; {nx0} x {ny0} does not"
            ))
        })?;
        if let Some(k) = pin {
            if k >= nx0 * ny0 {
                return Err(SfrError::invalid("pin", k, format!("a cell index < {}", nx0 * ny0)));
            }
        }
        let mut fine = problem.mg_stencil(shift)?;
        // the pinned cell (i, j) of each level, fast index i
        let mut pin_ij = pin.map(|k| (k % nx0, k / nx0));
        let pinned_row = pin.map(|k| {
            let row = [fine.diag[k], fine.w[k], fine.e[k], fine.s[k], fine.n[k], fine.rhs[k]];
            pin_stencil_row(&mut fine, k, 1.0);
            (k, row)
        });
        let mut pins = vec![pin];
        // the fine level's f32 copy only serves the V-cycle as a preconditioner of the
        // residual-tolerance path: it is made when that path first runs (full
        // multigrid smooths the fine level with the f64 operator)
        let mut levels = vec![Stencil32::shape_of(&fine)];
        let mut coarse = None;
        let mut level: Option<L::Coarse> = None;
        for l in 1..nlev {
            crate::cancel::check()?;
            let next = match &level {
                None => problem.mg_coarsen()?,
                Some(c) => c.mg_coarsen()?,
            };
            let mut a = next.mg_stencil(shift)?;
            let (cnx, _) = next.mg_shape();
            pin_ij = pin_ij.map(|(i, j)| (i / 2, j / 2));
            let cpin = pin_ij.map(|(i, j)| j * cnx + i);
            if let Some(k) = cpin {
                pin_stencil_row(&mut a, k, 0.0);
            }
            pins.push(cpin);
            if l + 1 == nlev {
                coarse = Some(a.to_csc());
            }
            levels.push(Stencil32::new(&a));
            level = Some(next);
        }
        let coarse = coarse.ok_or_else(|| SfrError::Solver("multigrid with a single level".into()))?;
        let coarse_lu = crate::spot::factor_lu(&coarse)?;
        let work = levels[1..].iter().map(|lv| (vec![0.0; lv.len()], vec![0.0; lv.len()])).collect();
        Ok(Hierarchy {
            fine,
            levels,
            pins,
            pinned_row,
            coarse_lu,
            sweeps: 2,
            stall_factor: STALL_FACTOR,
            fmg_sweeps: FMG_SWEEPS,
            fmg_cycles: 1,
            fmg_eta: FMG_ETA,
            fmg_local_radius: FMG_LOCAL_RADIUS,
            fmg_local_sweeps: FMG_LOCAL_SWEEPS,
            local: Vec::new(),
            local_sweeps: 0,
            post_sweeps: None,
            setup_seconds: t0.elapsed().as_secs_f64(),
            vcycles: 0,
            wu: 0.0,
            work,
        })
    }

    /// The statistics of a solve that has not iterated yet (the estimates of full
    /// multigrid NaN).
    pub(super) fn fresh_stats(&self) -> MgStats {
        MgStats {
            levels: self.levels.len(),
            coarsest_cells: self.levels.last().map_or(0, |l| l.len()),
            iterations: 0,
            vcycles: 0,
            krylov: false,
            residual: 0.0,
            setup_seconds: self.setup_seconds,
            solve_seconds: 0.0,
            work_units: 0.0,
            discretisation_estimate: f64::NAN,
            algebraic_estimate: f64::NAN,
        }
    }

    /// Seconds spent building the hierarchy so far ([`MgStats::setup_seconds`]).
    pub fn setup_seconds(&self) -> f64 {
        self.setup_seconds
    }

    /// Number of levels.
    pub fn n_levels(&self) -> usize {
        self.levels.len()
    }

    /// The fine-level operator (`f64`, with its right-hand side; the pinned row, if
    /// any, is the identity).
    pub fn operator(&self) -> &Stencil5 {
        &self.fine
    }

    /// Residual of the row dropped by the pin (the pinned cell's own balance) for `x`,
    /// relative to the sum of the magnitudes of its terms: `|(A x - b)_k| / (sum_j
    /// |a_kj x_j| + |b_k|)`; 0 without a pin.
    pub fn dropped_row_residual(&self, x: &[f64]) -> f64 {
        let Some((k, [d, w, e, s, n, b])) = self.pinned_row else { return 0.0 };
        let (nx, ny, per) = (self.fine.nx, self.fine.ny, self.fine.periodic_x);
        let (i, j) = (k % nx, k / nx);
        let mut terms = vec![d * x[k]];
        if i > 0 {
            terms.push(w * x[k - 1]);
        } else if per {
            terms.push(w * x[k + nx - 1]);
        }
        if i + 1 < nx {
            terms.push(e * x[k + 1]);
        } else if per {
            terms.push(e * x[k + 1 - nx]);
        }
        if j > 0 {
            terms.push(s * x[k - nx]);
        }
        if j + 1 < ny {
            terms.push(n * x[k + nx]);
        }
        let (r, m) = terms.iter().fold((-b, b.abs()), |(r, m), t| (r + t, m + t.abs()));
        if m > 0.0 {
            r.abs() / m
        } else {
            r.abs()
        }
    }

    /// One V-cycle for `A z = b` at level `l`, from `z = 0` when `zero` (the
    /// preconditioner) or from the given `z` (full multigrid's cycles on an iterate; the
    /// coarse levels always start from 0); `work[0]` holds the coarse right-hand side and
    /// correction of level `l + 1` (reused by every cycle: no allocation, no page faults
    /// in the cycle). Its cost is [`Hierarchy::vcycle_work`]`(l)`.
    pub(super) fn vcycle(&self, l: usize, b: &[f64], z: &mut [f64], work: &mut [(Vec<f64>, Vec<f64>)], zero: bool) {
        if l + 1 == self.levels.len() {
            z.copy_from_slice(b);
            crate::spot::lu_solve_in_place(&self.coarse_lu, z);
            return;
        }
        if zero {
            z.par_chunks_mut(CHUNK).for_each(|c| c.fill(0.0));
            self.vcycle_with(self.levels[l].op(), l, b, z, work);
        } else if l == 0 {
            // cycles on the fine iterate itself (full multigrid) smooth and take residuals
            // with the f64 operator: the f32 one's own solution differs from it by its
            // rounding times the conditioning (1e-4 relative at 960 x 480)
            self.vcycle_with(self.fine.op(), l, b, z, work);
        } else {
            self.vcycle_with(self.levels[l].op(), l, b, z, work);
        }
    }

    /// The V-cycle of [`Hierarchy::vcycle`] below the coarsest level, with the level's
    /// operator `a` (its `f32` copy, or the fine `f64` one).
    fn vcycle_with<T: Coef>(
        &self,
        a: Op<'_, T>,
        l: usize,
        b: &[f64],
        z: &mut [f64],
        work: &mut [(Vec<f64>, Vec<f64>)],
    ) {
        for _ in 0..self.sweeps {
            a.rbgs(b, z, false);
        }
        self.relax_locally(a, l, b, z, false);
        let (nx, ny) = (self.levels[l].nx, self.levels[l].ny);
        let (cnx, cny) = (nx / 2, ny / 2);
        let Some(((rc, zc), rest)) = work.split_first_mut() else { return };
        // after a red–black sweep (colours 0 then 1) only colour 0 has a residual,
        // except in the boxes relaxed since and the ring of cells around them
        if self.sweeps > 0 {
            a.restrict_residual(b, z, rc, Some(0));
            for &bx in self.relaxed_boxes(l) {
                a.restrict_residual_box(b, z, rc, bx);
            }
        } else {
            a.restrict_residual(b, z, rc, None);
        }
        if let Some(k) = self.pins[l + 1] {
            rc[k] = 0.0; // the coarse cell of the pin carries no correction
        }
        self.vcycle(l + 1, rc, zc, rest, true);
        // bilinear prolongation, replicated at the boundary (wrapping along a periodic x)
        if self.levels[l].periodic {
            prolong_add::<true>(zc, z, nx, cnx, cny);
        } else {
            prolong_add::<false>(zc, z, nx, cnx, cny);
        }
        self.relax_locally(a, l, b, z, true);
        for _ in 0..self.post_sweeps.unwrap_or(self.sweeps) {
            a.rbgs(b, z, true);
        }
    }

    /// The boxes of local relaxation of level `l` in the cycles running now (none
    /// outside full multigrid).
    fn relaxed_boxes(&self, l: usize) -> &[(usize, usize, usize, usize)] {
        if self.local_sweeps == 0 {
            return &[];
        }
        self.local.get(l).map_or(&[][..], |v| &v[..])
    }

    /// The local relaxation of level `l` (none outside full multigrid).
    fn relax_locally<T: Coef>(&self, a: Op<'_, T>, l: usize, b: &[f64], z: &mut [f64], reverse: bool) {
        for &bx in self.relaxed_boxes(l) {
            for _ in 0..self.local_sweeps {
                a.gs_box(b, z, bx, reverse);
            }
        }
    }

    /// The boxes of local relaxation on every level (theory §4.7): `radius` cells
    /// around each singular point of the fine right-hand side — a boundary cell with a
    /// source whose neighbour along the same boundary has none (an orifice's edges,
    /// where the injected flux jumps and the solution's gradient is singular). The box
    /// has the same number of cells on every level, so it covers four times the area
    /// (twice the width) on the next coarser one. Overlapping boxes are relaxed and
    /// counted once per singular point.
    pub fn local_boxes(&self, radius: usize) -> Vec<Vec<(usize, usize, usize, usize)>> {
        let (nx, ny) = (self.fine.nx, self.fine.ny);
        let b = &self.fine.rhs;
        let src = |i: usize, j: usize| b[j * nx + i] != 0.0;
        let mut points = Vec::new();
        for j in 0..ny {
            for i in 0..nx {
                if !src(i, j) {
                    continue;
                }
                let on_row_edge = j == 0 || j + 1 == ny;
                let on_col_edge = i == 0 || i + 1 == nx;
                let end = (on_row_edge && ((i > 0 && !src(i - 1, j)) || (i + 1 < nx && !src(i + 1, j))))
                    || (on_col_edge && ((j > 0 && !src(i, j - 1)) || (j + 1 < ny && !src(i, j + 1))));
                if end {
                    points.push((i, j));
                }
            }
        }
        self.levels
            .iter()
            .enumerate()
            .map(|(l, lv)| {
                let mut boxes: Vec<_> = points
                    .iter()
                    .map(|&(i, j)| {
                        let (i, j) = (i >> l, j >> l);
                        let i_range = (i.saturating_sub(radius), (i + radius + 1).min(lv.nx));
                        let j_range = (j.saturating_sub(radius), (j + radius + 1).min(lv.ny));
                        (i_range.0, i_range.1, j_range.0, j_range.1)
                    })
                    .collect();
                boxes.dedup();
                boxes
            })
            .collect()
    }

    /// Work units of the local relaxation of one V-cycle from level `l`: its sweeps,
    /// and the full residual on the blocks around its boxes ([`box_blocks`]) that the
    /// one-colour restriction after the pre-smoothing leaves out.
    pub(super) fn local_work(&self, l: usize) -> f64 {
        if self.local_sweeps == 0 || self.local.len() != self.levels.len() {
            return 0.0;
        }
        let n0 = self.levels[0].len() as f64;
        let last = self.levels.len() - 1;
        // every level the cycle relaxes (not the coarsest, solved directly), both sides
        let cells: usize = self.local[l..last].iter().flatten().map(|&(i0, i1, j0, j1)| (i1 - i0) * (j1 - j0)).sum();
        // and the full residual on the blocks around the boxes after the pre-smoothing
        let fixed: usize = if self.sweeps > 0 {
            (l..last)
                .flat_map(|m| {
                    let lv = &self.levels[m];
                    self.local[m].iter().map(move |&bx| {
                        let (ics, jcs) = box_blocks(bx, lv.nx, lv.ny, lv.periodic);
                        4 * ics.len() * jcs.len()
                    })
                })
                .sum()
        } else {
            0
        };
        (2.0 * self.local_sweeps as f64 * cells as f64 + fixed as f64) / n0
    }

    /// Makes the fine level's `f32` copy if it is not there yet, its time counted in
    /// the setup.
    fn fine_f32(&mut self) {
        if !self.levels[0].has_coefficients() {
            let t0 = std::time::Instant::now();
            self.levels[0] = Stencil32::new(&self.fine);
            self.setup_seconds += t0.elapsed().as_secs_f64();
        }
    }

    /// Applies one V-cycle as a preconditioner: `z ≈ A⁻¹ r`.
    pub fn precondition(&mut self, r: &[f64], z: &mut [f64]) {
        self.fine_f32();
        self.vcycles += 1;
        self.wu += self.vcycle_work(0);
        let mut work = std::mem::take(&mut self.work);
        self.vcycle(0, r, z, &mut work, true);
        self.work = work;
    }

    /// Solves `A x = b` to a relative residual `tol`, starting from `x` (pass zeros for
    /// a cold start): stationary V-cycle iteration while it converges fast, BiCGStab
    /// preconditioned by the V-cycle otherwise (see the module docs). `max_iter` bounds
    /// the outer iterations of both phases together.
    pub fn solve(&mut self, b: &[f64], x: &mut [f64], tol: f64, max_iter: usize) -> Result<MgStats> {
        let n = self.fine.len();
        if b.len() != n || x.len() != n {
            return Err(SfrError::Shape(format!("rhs/solution of length {}/{} for {n} unknowns", b.len(), x.len())));
        }
        crate::error::all_finite("rhs", b)?;
        crate::error::all_finite("initial guess", x)?;
        self.fine_f32();
        let t0 = std::time::Instant::now();
        self.vcycles = 0;
        self.wu = 0.0;
        let bn = norm(b);
        let mut stats = self.fresh_stats();
        if bn == 0.0 {
            x.iter_mut().for_each(|v| *v = 0.0);
            return Ok(stats);
        }
        let mut r = vec![0.0; n];
        let mut z = vec![0.0; n];
        self.fine.residual(b, x, &mut r);
        self.wu += 1.0;
        let mut res = norm(&r) / bn;
        // phase 1: x += V(r)
        while res > tol && stats.iterations < max_iter {
            crate::cancel::check()?;
            self.precondition(&r, &mut z);
            x.par_iter_mut().zip(z.par_iter()).for_each(|(xi, zi)| *xi += zi);
            self.fine.residual(b, x, &mut r);
            self.wu += 1.0;
            let new = norm(&r) / bn;
            stats.iterations += 1;
            if !new.is_finite() {
                return Err(SfrError::Solver("multigrid produced non-finite values".into()));
            }
            let factor = new / res;
            res = new;
            if factor > self.stall_factor {
                stats.krylov = true;
                break;
            }
        }
        if stats.krylov && res > tol {
            res = self.bicgstab(b, x, &mut r, bn, tol, max_iter, &mut stats)?;
        }
        let _ = res;
        self.fine.residual(b, x, &mut r);
        self.wu += 1.0;
        stats.residual = norm(&r) / bn;
        stats.vcycles = self.vcycles;
        stats.work_units = self.wu;
        stats.solve_seconds = t0.elapsed().as_secs_f64();
        if !(stats.residual <= 10.0 * tol) {
            return Err(SfrError::Solver(format!(
                "multigrid reached relative residual {:e} after {} iterations (tolerance {tol:e})",
                stats.residual, stats.iterations
            )));
        }
        Ok(stats)
    }

    /// V-cycle-preconditioned BiCGStab from the current `x` with residual `r`.
    #[allow(clippy::too_many_arguments)]
    fn bicgstab(
        &mut self,
        b: &[f64],
        x: &mut [f64],
        r: &mut [f64],
        bn: f64,
        tol: f64,
        max_iter: usize,
        stats: &mut MgStats,
    ) -> Result<f64> {
        let _ = b;
        let n = x.len();
        let r0 = r.to_vec();
        let mut p = vec![0.0; n];
        let mut v = vec![0.0; n];
        let mut ph = vec![0.0; n];
        let mut sh = vec![0.0; n];
        let mut t = vec![0.0; n];
        let (mut rho, mut alpha, mut omega) = (1.0f64, 1.0f64, 1.0f64);
        let mut res = norm(r) / bn;
        while res > tol && stats.iterations < max_iter {
            crate::cancel::check()?;
            stats.iterations += 1;
            let rho_new = dot(&r0, r);
            if rho_new == 0.0 || !rho_new.is_finite() {
                return Err(SfrError::Solver("BiCGStab breakdown (rho = 0)".into()));
            }
            let beta = (rho_new / rho) * (alpha / omega);
            rho = rho_new;
            p.par_iter_mut()
                .zip(r.par_iter())
                .zip(v.par_iter())
                .for_each(|((pi, ri), vi)| *pi = ri + beta * (*pi - omega * vi));
            self.precondition(&p, &mut ph);
            self.fine.apply(&ph, &mut v);
            self.wu += 1.0;
            let r0v = dot(&r0, &v);
            if r0v == 0.0 || !r0v.is_finite() {
                return Err(SfrError::Solver("BiCGStab breakdown (r0·v = 0)".into()));
            }
            alpha = rho / r0v;
            r.par_iter_mut().zip(v.par_iter()).for_each(|(ri, vi)| *ri -= alpha * vi);
            x.par_iter_mut().zip(ph.par_iter()).for_each(|(xi, pi)| *xi += alpha * pi);
            res = norm(r) / bn;
            if res <= tol {
                break;
            }
            self.precondition(r, &mut sh);
            self.fine.apply(&sh, &mut t);
            self.wu += 1.0;
            let tt = dot(&t, &t);
            omega = if tt > 0.0 { dot(&t, r) / tt } else { 0.0 };
            x.par_iter_mut().zip(sh.par_iter()).for_each(|(xi, si)| *xi += omega * si);
            r.par_iter_mut().zip(t.par_iter()).for_each(|(ri, ti)| *ri -= omega * ti);
            res = norm(r) / bn;
            if omega == 0.0 || !res.is_finite() {
                return Err(SfrError::Solver(format!("BiCGStab stagnated at relative residual {res:e}")));
            }
        }
        Ok(res)
    }
}

/// `z += P zc`: bilinear prolongation of the coarse correction (weights 9/16, 3/16,
/// 3/16, 1/16), replicated at the boundary, wrapping along `x` when `P` (periodic); a
/// const parameter so that the closed grids' loop is free of the seam's branches.
pub(super) fn prolong_add<const P: bool>(zc: &[f64], z: &mut [f64], nx: usize, cnx: usize, cny: usize) {
    z.par_chunks_mut(nx).enumerate().for_each(|(j, row)| {
        let jc = j / 2;
        let jn = if j % 2 == 0 { jc.saturating_sub(1) } else { (jc + 1).min(cny - 1) };
        for (i, v) in row.iter_mut().enumerate() {
            let ic = i / 2;
            let inb = match (i % 2 == 0, P) {
                (true, false) => ic.saturating_sub(1),
                (false, false) => (ic + 1).min(cnx - 1),
                (true, true) => (ic + cnx - 1) % cnx,
                (false, true) => (ic + 1) % cnx,
            };
            let c = zc[jc * cnx + ic];
            let cx = zc[jc * cnx + inb];
            let cy = zc[jn * cnx + ic];
            let cxy = zc[jn * cnx + inb];
            *v += (9.0 * c + 3.0 * cx + 3.0 * cy + cxy) / 16.0;
        }
    });
}
