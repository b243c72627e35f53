//! The steady spot equation on a tensor grid ([`Spot2d`]): the five-point operator with
//! the metric, solved by LU or multigrid.

use super::*;
use rayon::prelude::*;

/// A boundary face: the cell inside, the face length, the outward normal drift, the
/// distance from the centre to the face, and the condition.
#[derive(Debug, Clone, Copy)]
pub(super) struct EdgeFace {
    cell: usize,
    len: f64,
    dn_out: f64,
    half: f64,
    bc: FaceBc,
}

/// The steady spot equation on a tensor grid.
#[derive(Debug, Clone, Copy)]
pub struct Spot2d<'a> {
    /// Grid.
    pub grid: &'a TensorGrid,
    /// Drift.
    pub drift: &'a Drift2d,
    /// `L_s` (d); the diffusivity is `L_s/2`.
    pub spot_size: f64,
    /// Boundary conditions.
    pub bcs: &'a Bcs2d,
}

/// Spot fluxes per unit length on every face of a tensor grid.
#[derive(Debug, Clone, PartialEq)]
pub struct Fluxes2d {
    /// `J_s` (along `+s`) on `s`-faces, `(ns + 1) * nt`, flat `i * nt + j`.
    pub js: Vec<f64>,
    /// `J_t` (along `+t`) on `t`-faces, `ns * nt_faces`, flat `i * nt_faces + j` (face
    /// `j` left of column `j`; see [`TensorGrid::nt_faces`]).
    pub jt: Vec<f64>,
}

/// A solved spot equation on a tensor grid.
#[derive(Debug, Clone)]
pub struct Spot2dSolution {
    /// Spot density per cell (`rho = 1` in the pinned cell, if any).
    pub rho: Vec<f64>,
    /// Face fluxes of `rho`.
    pub fluxes: Fluxes2d,
    /// Relative residual `||b - A rho|| / ||b||` of the (pinned) system solved.
    pub residual: f64,
    /// The pinned cell (homogeneous problem without a sink), if any.
    pub pinned: Option<usize>,
    /// Residual of the dropped row (the pinned cell's conservation equation) relative to
    /// the sum of the magnitudes of its terms (0 when nothing was pinned).
    pub dropped_row_residual: f64,
    /// `"direct"` or `"multigrid"`.
    pub method: &'static str,
    /// Multigrid iterations (0 for the direct solver).
    pub iterations: usize,
    /// Wall-clock seconds of the operator's assembly (LU: stencil and CSC; multigrid: the
    /// hierarchy's setup, assembly of every level included).
    pub setup_seconds: f64,
    /// Wall-clock seconds of the factorisation and triangular solves, or of the
    /// multigrid iterations.
    pub solve_seconds: f64,
}

impl<'a> Spot2d<'a> {
    pub(super) fn diffusivity(&self) -> f64 {
        0.5 * self.spot_size
    }

    /// `(a, b)`: flux along `+` across a face at distance `delta` with drift `dn` along
    /// `+`, `J = a rho_minus - b rho_plus` (Scharfetter–Gummel,
    /// [`crate::spot::flux::face_coefficients`]).
    #[inline]
    pub(super) fn coeffs(&self, dn: f64, delta: f64) -> (f64, f64) {
        face_coefficients(dn, self.diffusivity(), delta, FluxScheme::ScharfetterGummel)
    }

    /// `(a, b)` of [`Self::coeffs`] for the s-face `f` (between rows `f - 1` and `f`,
    /// `0 < f < ns`) of every column, `drift` a scratch row (a row at once, vectorised:
    /// [`sg_coefficients`]).
    fn s_face_row(&self, f: usize, drift: &mut [f64], a: &mut [f64], b: &mut [f64]) {
        let g = self.grid;
        drift.iter_mut().enumerate().for_each(|(j, v)| *v = self.drift.on_s_face(g, f, j));
        sg_coefficients(drift, self.diffusivity(), g.hs(), a, b);
    }

    /// `(a, b)` of [`Self::coeffs`] for the t-faces of row `i`: `a[j], b[j]` for the
    /// face between columns `j` and `j + 1` (wrapping; face `nt - 1` is the seam of a
    /// periodic grid, and unused on a closed one), `drift` a scratch row.
    fn t_face_row(&self, i: usize, drift: &mut [f64], a: &mut [f64], b: &mut [f64]) {
        let g = self.grid;
        let nt = g.nt;
        let dt = &self.drift.dt[g.idx(i, 0)..g.idx(i, 0) + nt];
        for (j, v) in drift.iter_mut().enumerate() {
            *v = 0.5 * (dt[j] + dt[(j + 1) % nt]);
        }
        sg_coefficients(drift, self.diffusivity(), g.g(g.sc(i)) * g.ht(), a, b);
    }

    /// Validates shapes, finiteness, `L_s > 0` and the resolution rule: `h_s <= L_s/2`
    /// and `g(s_hi) h_t <= L_s/2` (the cell resolves the spot in both directions at the
    /// largest radius).
    pub fn validate(&self) -> Result<()> {
        let g = self.grid;
        positive("spot_size", self.spot_size)?;
        self.drift.check(g)?;
        self.bcs.check(g)?;
        let half = 0.5 * self.spot_size;
        if g.hs() > half {
            return Err(SfrError::invalid("ns", g.ns, format!("enough cells for h_s = {} <= L_s/2 = {half}", g.hs())));
        }
        let wt = g.g(g.s_hi) * g.ht();
        if wt > half {
            return Err(SfrError::invalid(
                "nt",
                g.nt,
                format!("enough cells for the tangential cell {wt} <= L_s/2 = {half} at s = {}", g.s_hi),
            ));
        }
        Ok(())
    }

    /// Boundary faces with their conditions.
    pub(super) fn edge_faces(&self) -> Vec<EdgeFace> {
        let g = self.grid;
        let (hs, ht, ns) = (g.hs(), g.ht(), g.ns);
        let mut v = Vec::new();
        for j in 0..g.nt {
            let (lo, hi) = (g.idx(0, j), g.idx(ns - 1, j));
            v.push(EdgeFace {
                cell: lo,
                len: g.g(g.s_lo) * ht,
                dn_out: -self.drift.on_s_face(g, 0, j),
                half: 0.5 * hs,
                bc: self.bcs.s_lo[j],
            });
            v.push(EdgeFace {
                cell: hi,
                len: g.g(g.s_hi) * ht,
                dn_out: self.drift.on_s_face(g, ns, j),
                half: 0.5 * hs,
                bc: self.bcs.s_hi[j],
            });
        }
        if !g.periodic {
            for i in 0..ns {
                let half = 0.5 * g.g(g.sc(i)) * ht;
                let (lo, hi) = (g.idx(i, 0), g.idx(i, g.nt - 1));
                v.push(EdgeFace { cell: lo, len: hs, dn_out: -self.drift.dt[lo], half, bc: self.bcs.t_lo[i] });
                v.push(EdgeFace { cell: hi, len: hs, dn_out: self.drift.dt[hi], half, bc: self.bcs.t_hi[i] });
            }
        }
        v
    }

    /// The operator as a five-point stencil in row form ([`Stencil5`] with `nx = nt`,
    /// `ny = ns`: cells `i * nt + j`, `t` fast; periodic in `x` when `t` is): row `k` is
    /// the net outward spot flux of cell `k` times the face lengths, the right-hand side
    /// the injected flux and the Dirichlet data. The metric enters through the face
    /// lengths (`g(s_face) h_t`, `h_s`) and the centre distances (`h_s`, `g(s_i) h_t`);
    /// the fluxes are Scharfetter–Gummel ([`crate::spot::flux::face_coefficients`]). This is
    /// the one operator of these grids: the LU takes its [`Stencil5::to_csc`], the
    /// multigrid ([`crate::spot::multigrid`]) its rows. Unpinned.
    pub fn stencil(&self) -> Result<Stencil5> {
        self.validate()?;
        self.build_stencil()
    }

    /// [`Self::stencil`] without the resolution rule (coarse multigrid levels have cells
    /// larger than `L_s/2`; their shapes were checked on the fine level).
    pub(crate) fn build_stencil(&self) -> Result<Stencil5> {
        let g = self.grid;
        let (ns, nt) = (g.ns, g.nt);
        let mut st = if g.periodic { Stencil5::zeros_periodic(nt, ns) } else { Stencil5::zeros(nt, ns) };
        let (hs, ht) = (g.hs(), g.ht());
        let tok = crate::cancel::current();
        // rows in parallel (every coefficient on its own: the same values in any order)
        let rows = st.diag.par_chunks_mut(nt).zip(st.s.par_chunks_mut(nt)).zip(st.n.par_chunks_mut(nt));
        let rows = rows.zip(st.w.par_chunks_mut(nt)).zip(st.e.par_chunks_mut(nt));
        // per row: its two s-faces (each s-face is evaluated by both of its rows, with
        // the same bits: cheaper than a pass over all faces into two more fields) and
        // its t-faces (face j between columns j and j + 1, wrapping), once
        let scratch = || [(); 7].map(|_| vec![0.0; nt]);
        rows.enumerate().for_each_init(scratch, |buf, (i, ((((sd, ss), sn), sw), se))| {
            if tok.is_cancelled() {
                return; // reported after the loop
            }
            let [drift, lo_a, lo_b, hi_a, hi_b, t_a, t_b] = buf;
            let (len_lo, len_hi) = (g.g(g.sf(i)) * ht, g.g(g.sf(i + 1)) * ht);
            // face i: minus cell (i - 1, j), plus cell k; face i + 1: minus k
            if i > 0 {
                self.s_face_row(i, drift, lo_a, lo_b);
            }
            if i + 1 < ns {
                self.s_face_row(i + 1, drift, hi_a, hi_b);
            }
            self.t_face_row(i, drift, t_a, t_b);
            for j in 0..nt {
                let mut dg = 0.0;
                if i > 0 {
                    dg += lo_b[j] * len_lo;
                    ss[j] = -lo_a[j] * len_lo;
                }
                if i + 1 < ns {
                    dg += hi_a[j] * len_hi;
                    sn[j] = -hi_b[j] * len_hi;
                }
                if j > 0 || g.periodic {
                    let f = if j == 0 { nt - 1 } else { j - 1 };
                    dg += t_b[f] * hs;
                    sw[j] = -t_a[f] * hs;
                }
                if j + 1 < nt || g.periodic {
                    dg += t_a[j] * hs;
                    se[j] = -t_b[j] * hs;
                }
                sd[j] = dg;
            }
        });
        tok.check()?;
        for e in self.edge_faces() {
            match e.bc {
                FaceBc::Wall => {}
                FaceBc::Flux(q) => st.rhs[e.cell] += q * e.len,
                FaceBc::Dirichlet(rb) => {
                    let (own, other) = self.coeffs(e.dn_out, e.half);
                    st.diag[e.cell] += own * e.len;
                    st.rhs[e.cell] += other * e.len * rb;
                }
                FaceBc::Outflow => st.diag[e.cell] += e.dn_out.max(0.0) * e.len,
            }
        }
        Ok(st)
    }

    /// Assembles `A rho = b` in compressed-column form: [`Self::stencil`] through
    /// [`Stencil5::to_csc`]. Unpinned.
    pub fn assemble(&self) -> Result<SparseSystem> {
        Ok(self.stencil()?.to_csc())
    }

    /// Solves the spot equation (solver [`SolverChoice::Auto`]). Without any Dirichlet
    /// or outflow face the problem is homogeneous-singular: it is accepted when the
    /// injected fluxes sum to zero (relative 1e-12), cell 0 is pinned to `rho = 1` (see
    /// [`Self::solve_pinned`]).
    pub fn solve(&self) -> Result<Spot2dSolution> {
        self.solve_pinned(0)
    }

    /// As [`Self::solve`], pinning cell `pin` (flat index) if the problem is singular.
    /// Pin a cell where `rho` is large (e.g. at the moving wall): `rho` may fall by many
    /// orders of magnitude away from it, and pinning a cell where it is tiny makes the
    /// solution overflow the solver's accuracy.
    pub fn solve_pinned(&self, pin: usize) -> Result<Spot2dSolution> {
        self.solve_with(pin, SolverChoice::Auto)
    }

    /// As [`Self::solve_pinned`] with the linear solver `choice`: the direct LU, the
    /// multigrid of [`crate::spot::multigrid`] (errors naming `solver` where the grid does not
    /// halve, see [`crate::spot::multigrid::plan_levels`]), or `Auto`: multigrid where it
    /// applies and the grid has more than [`crate::spot::AUTO_MULTIGRID_CELLS`] cells (the rule of
    /// the Cartesian grids). A pinned problem's multigrid keeps the pinned row as the
    /// identity and the coarse cell containing it as a zero-correction cell.
    pub fn solve_with(&self, pin: usize, choice: SolverChoice) -> Result<Spot2dSolution> {
        let g = self.grid;
        if pin >= g.len() {
            return Err(SfrError::invalid("pin", pin, format!("a cell index < {}", g.len())));
        }
        self.validate()?;
        let use_mg = mg::use_multigrid(g, choice)?;
        let edges = self.edge_faces();
        let sink = edges.iter().any(|e| matches!(e.bc, FaceBc::Dirichlet(_) | FaceBc::Outflow));
        let mut pinned = None;
        if sink {
            let source = edges.iter().any(|e| matches!(e.bc, FaceBc::Flux(q) | FaceBc::Dirichlet(q) if q != 0.0));
            if !source {
                return Err(SfrError::Singular("no spot source: the only steady solution is rho = 0".into()));
            }
        } else {
            let (net, mag) = edges.iter().fold((0.0, 0.0), |(a, b), e| match e.bc {
                FaceBc::Flux(q) => (a + q * e.len, b + (q * e.len).abs()),
                _ => (a, b),
            });
            if net.abs() > 1e-12 * mag {
                return Err(SfrError::Singular(format!(
                    "no face lets spots leave and the injected spot fluxes sum to {net:e}, not 0: no steady solution"
                )));
            }
            pinned = Some(pin);
        }
        let t0 = std::time::Instant::now();
        let (rho, residual, method, iterations, dropped, setup_seconds) = if use_mg {
            let (rho, st, dropped) = mg::solve(self, pinned)?;
            (rho, st.residual, "multigrid", st.iterations, dropped, st.setup_seconds)
        } else {
            let st = self.stencil()?;
            // the conversion to CSC is serial: on its own copy it runs where abandoning
            // it is safe (the LU itself is abandonable, see crate::spot::solve_lu)
            let sys = if g.len() > crate::spot::ABANDONABLE_LU_CELLS {
                let st2 = st.clone();
                crate::cancel::abandonable(move || Ok(st2.to_csc()))?
            } else {
                st.to_csc()
            };
            crate::cancel::check()?;
            let setup = t0.elapsed().as_secs_f64();
            let mut solve_sys = sys.clone();
            if let Some(k) = pinned {
                pin_row(&mut solve_sys, k);
            }
            let solved = solve_lu(&solve_sys)?;
            let dropped = pinned.map_or(0.0, |k| row_residual(&sys, &solved.x, k));
            (solved.x, solved.residual, "direct", 0, dropped, setup)
        };
        let solve_seconds = t0.elapsed().as_secs_f64() - setup_seconds;
        let fluxes = self.fluxes(&rho)?;
        Ok(Spot2dSolution {
            rho,
            fluxes,
            residual,
            pinned,
            dropped_row_residual: dropped,
            method,
            iterations,
            setup_seconds,
            solve_seconds,
        })
    }

    /// Spot flux per unit length on every face for a density `rho`.
    pub fn fluxes(&self, rho: &[f64]) -> Result<Fluxes2d> {
        let g = self.grid;
        g.check_field("rho", rho)?;
        let (ns, nt, ntf) = (g.ns, g.nt, g.nt_faces());
        let mut js = vec![0.0; (ns + 1) * nt];
        let mut jt = vec![0.0; ns * ntf];
        // rows in parallel (each face's flux on its own: the same values in any order)
        let scratch = || [(); 3].map(|_| vec![0.0; nt]);
        js.par_chunks_mut(nt).enumerate().skip(1).take(ns.saturating_sub(1)).for_each_init(scratch, |buf, (i, row)| {
            let [drift, a, b] = buf;
            self.s_face_row(i, drift, a, b);
            for (j, v) in row.iter_mut().enumerate() {
                *v = a[j] * rho[g.idx(i - 1, j)] - b[j] * rho[g.idx(i, j)];
            }
        });
        let scratch = || [(); 3].map(|_| vec![0.0; nt]);
        jt.par_chunks_mut(ntf).enumerate().for_each_init(scratch, |buf, (i, row)| {
            let [drift, a, b] = buf;
            self.t_face_row(i, drift, a, b);
            for (f, v) in row.iter_mut().enumerate() {
                let interior = g.periodic || (f > 0 && f < nt);
                if interior {
                    // t-face f of the row is `t_face_row`'s face f - 1 (wrapping)
                    let (jm, jp) = (if f == 0 { nt - 1 } else { f - 1 }, f % nt);
                    let (m, p) = (g.idx(i, jm), g.idx(i, jp));
                    *v = a[jm] * rho[m] - b[jm] * rho[p];
                }
            }
        });
        let out = |e: &EdgeFace| -> f64 {
            match e.bc {
                FaceBc::Wall => 0.0,
                FaceBc::Flux(q) => -q,
                FaceBc::Dirichlet(rb) => {
                    let (own, other) = self.coeffs(e.dn_out, e.half);
                    own * rho[e.cell] - other * rb
                }
                FaceBc::Outflow => e.dn_out.max(0.0) * rho[e.cell],
            }
        };
        for (k, e) in self.edge_faces().iter().enumerate() {
            // edge_faces order: per column (s_lo, s_hi), then per row (t_lo, t_hi)
            if k < 2 * nt {
                let j = k / 2;
                if k % 2 == 0 {
                    js[j] = -out(e);
                } else {
                    js[ns * nt + j] = out(e);
                }
            } else {
                let i = (k - 2 * nt) / 2;
                if k % 2 == 0 {
                    jt[i * ntf] = -out(e);
                } else {
                    jt[i * ntf + nt] = out(e);
                }
            }
        }
        Ok(Fluxes2d { js, jt })
    }
}

/// Replaces row `k` by `x_k = 1`.
pub(super) fn pin_row(sys: &mut SparseSystem, k: usize) {
    for c in 0..sys.n {
        for p in sys.col_ptr[c]..sys.col_ptr[c + 1] {
            if sys.row_idx[p] == k {
                sys.values[p] = if c == k { 1.0 } else { 0.0 };
            }
        }
    }
    sys.rhs[k] = 1.0;
}

/// `|(A x - b)_k| / (sum_j |a_kj x_j| + |b_k|)`.
pub(super) fn row_residual(sys: &SparseSystem, x: &[f64], k: usize) -> f64 {
    let (mut r, mut m) = (-sys.rhs[k], sys.rhs[k].abs());
    for (c, xc) in x.iter().enumerate().take(sys.n) {
        for p in sys.col_ptr[c]..sys.col_ptr[c + 1] {
            if sys.row_idx[p] == k {
                r += sys.values[p] * xc;
                m += (sys.values[p] * xc).abs();
            }
        }
    }
    if m > 0.0 {
        r.abs() / m
    } else {
        r.abs()
    }
}
