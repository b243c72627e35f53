//! The SFR on 2D orthogonal tensor grids (theory §§4–5): polar grids (annulus, sector) and
//! planar grids (periodic in `x` or with side walls).
//!
//! ## Grid and index order
//! A [`TensorGrid`] has a *normal* coordinate `s` (polar: the radius `r`; planar: the
//! height `y`) in `[s_lo, s_hi]` and a *tangential* coordinate `t` (polar: the angle
//! `theta`, anticlockwise; planar: `x`) in `[t_lo, t_hi]`, periodic (annulus over `2 pi`,
//! planar period `t_hi - t_lo`) or closed by two `t`-walls (sector / side walls).
//! `ns x nt` cells of size `h_s x h_t`; cell `(i, j)` (`i` along `s`, `j` along `t`) has
//! its centre at `s_lo + (i + 1/2) h_s`, `t_lo + (j + 1/2) h_t`, and every cell field is
//! stored with **`t` fast**: flat index `i * nt + j` (a numpy array of shape `(ns, nt)`;
//! one row per radius / height). The metric is `g(s) = r` (polar) or `1` (planar): cell
//! volume `g(s_i) h_s h_t` (exact for the annular sector), `s`-face length
//! `g(s_face) h_t`, `t`-face length `h_s`, distance between `t`-neighbours `g(s_i) h_t`.
//! The physical components `(e_s, e_t)` are `(e_r, e_theta)` (polar) or `(e_y, e_x)`
//! (planar); Cartesian components are in the lab frame of theory §1.
//!
//! ## Spot equation
//! Conservative finite volumes for `div J = 0`, `J = d rho - (L_s/2) grad rho`, with
//! Scharfetter–Gummel face fluxes ([`crate::flux::face_coefficients`]); the drift on a face is the
//! mean of the two cells' normal components (or, on `s`-faces, an exact face value given
//! by the caller, see [`Drift2d`]). Boundary faces take a [`FaceBc`] each. The operator is
//! one five-point [`Stencil5`] in row form (`t` fast, periodic in `t` on a periodic
//! grid, [`Spot2d::stencil`]), solved by the direct sparse LU of its CSC form
//! ([`crate::spot::solve_lu`], at most [`crate::spot::DIRECT_MAX_CELLS`] cells) or by
//! the geometric multigrid of [`crate::multigrid`] (levels of `ns/2 x nt/2` cells over
//! the same extents, [`mg`]), chosen as on Cartesian grids ([`Spot2d::solve_with`]).
//! With no face letting spots leave (walls and
//! prescribed fluxes only: Couette, plate drag) the matrix is singular with a
//! one-dimensional null space (the rows sum to zero, the free amplitude of the
//! homogeneous equation); if the injected fluxes sum to zero the system is consistent,
//! one row (cell 0) is replaced by `rho_0 = 1` and the residual of the dropped row is
//! reported ([`Spot2dSolution::dropped_row_residual`]).
//!
//! ## Velocity
//! `u* = -L_s J` on the faces (exactly divergence-free with the metric: the discrete
//! divergence is the row residual); cell-centred components are the means of opposite
//! faces ([`FaceVelocity2d`]). Submodules: [`conv`] (the convolution of theory §5 with exact
//! rotational / translational invariance), [`sfr`] (frames, presets).

pub mod conv;
pub mod mg;
#[cfg(test)]
mod mg_tests;
pub mod sfr;
#[cfg(test)]
mod tests;

use crate::error::{all_finite, positive, Result, SfrError};
use crate::flux::{face_coefficients, FluxScheme};
use crate::spot::{solve_lu, FaceBc, SolverChoice, SparseSystem, Stencil5};
use std::f64::consts::TAU;

/// Metric of a tensor grid.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Metric {
    /// `s = r`, `t = theta` (rad), `g(s) = r`.
    Polar,
    /// `s = y`, `t = x`, `g = 1`.
    Planar,
}

/// A 2D orthogonal tensor grid (see the module docs for coordinates and index order).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TensorGrid {
    /// Polar or planar.
    pub metric: Metric,
    /// Cells along `s`.
    pub ns: usize,
    /// Cells along `t`.
    pub nt: usize,
    /// Lower `s` edge (polar: inner radius, d).
    pub s_lo: f64,
    /// Upper `s` edge (d).
    pub s_hi: f64,
    /// Lower `t` edge (rad or d).
    pub t_lo: f64,
    /// Upper `t` edge (rad or d).
    pub t_hi: f64,
    /// `true`: `t` periodic with period `t_hi - t_lo`; `false`: `t`-walls at both ends.
    pub periodic: bool,
}

impl TensorGrid {
    fn new(metric: Metric, ns: usize, nt: usize, s: (f64, f64), t: (f64, f64), periodic: bool) -> Result<Self> {
        for (name, v) in [("s_lo", s.0), ("s_hi", s.1), ("t_lo", t.0), ("t_hi", t.1)] {
            crate::error::finite(name, v)?;
        }
        if s.1 <= s.0 {
            return Err(SfrError::invalid("s_hi", s.1, format!("> s_lo = {}", s.0)));
        }
        if t.1 <= t.0 {
            return Err(SfrError::invalid("t_hi", t.1, format!("> t_lo = {}", t.0)));
        }
        if ns < 2 {
            return Err(SfrError::invalid("ns", ns, "at least 2 cells"));
        }
        let nt_min = if periodic { 3 } else { 2 };
        if nt < nt_min {
            return Err(SfrError::invalid("nt", nt, format!("at least {nt_min} cells")));
        }
        if ns.saturating_mul(nt) > crate::grid::MAX_CELLS {
            return Err(SfrError::invalid(
                "cells",
                ns.saturating_mul(nt),
                format!("at most {} cells", crate::grid::MAX_CELLS),
            ));
        }
        Ok(TensorGrid { metric, ns, nt, s_lo: s.0, s_hi: s.1, t_lo: t.0, t_hi: t.1, periodic })
    }

    /// Full annulus `r_in <= r <= r_out` (d), `theta` periodic over `[0, 2 pi)`.
    pub fn annulus(r_in: f64, r_out: f64, nr: usize, ntheta: usize) -> Result<Self> {
        positive("r_in", r_in)?;
        Self::new(Metric::Polar, nr, ntheta, (r_in, r_out), (0.0, TAU), true)
    }

    /// Annular sector `r_in <= r <= r_out`, `theta0 <= theta <= theta1` (rad) with radial
    /// walls at both angles; `0 < theta1 - theta0 < 2 pi`.
    pub fn sector(r_in: f64, r_out: f64, theta0: f64, theta1: f64, nr: usize, ntheta: usize) -> Result<Self> {
        positive("r_in", r_in)?;
        if !(theta1 - theta0 < TAU) {
            return Err(SfrError::invalid("theta1", theta1, format!("< theta0 + 2 pi = {}", theta0 + TAU)));
        }
        Self::new(Metric::Polar, nr, ntheta, (r_in, r_out), (theta0, theta1), false)
    }

    /// Planar `y_lo <= y <= y_hi`, `x_lo <= x <= x_hi` (d), periodic in `x` or with
    /// side walls.
    pub fn planar(y_lo: f64, y_hi: f64, x_lo: f64, x_hi: f64, ny: usize, nx: usize, periodic: bool) -> Result<Self> {
        Self::new(Metric::Planar, ny, nx, (y_lo, y_hi), (x_lo, x_hi), periodic)
    }

    /// Number of cells.
    pub fn len(&self) -> usize {
        self.ns * self.nt
    }

    /// Always false for a validated grid.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Flat index of cell `(i, j)`: `i * nt + j`.
    #[inline]
    pub fn idx(&self, i: usize, j: usize) -> usize {
        i * self.nt + j
    }

    /// Cell size along `s` (d).
    pub fn hs(&self) -> f64 {
        (self.s_hi - self.s_lo) / self.ns as f64
    }

    /// Cell size along `t` (rad or d).
    pub fn ht(&self) -> f64 {
        (self.t_hi - self.t_lo) / self.nt as f64
    }

    /// Centre `s` of row `i`.
    pub fn sc(&self, i: usize) -> f64 {
        self.s_lo + (i as f64 + 0.5) * self.hs()
    }

    /// `s` of face `i` (`0..=ns`, face `i` below row `i`).
    pub fn sf(&self, i: usize) -> f64 {
        self.s_lo + i as f64 * self.hs()
    }

    /// Centre `t` of column `j`.
    pub fn tc(&self, j: usize) -> f64 {
        self.t_lo + (j as f64 + 0.5) * self.ht()
    }

    /// Metric `g(s)`: `r` (polar) or 1 (planar).
    #[inline]
    pub fn g(&self, s: f64) -> f64 {
        match self.metric {
            Metric::Polar => s,
            Metric::Planar => 1.0,
        }
    }

    /// Cell volume (area, d²) of row `i`.
    pub fn volume(&self, i: usize) -> f64 {
        self.g(self.sc(i)) * self.hs() * self.ht()
    }

    /// Cartesian unit vectors `(e_s, e_t)` at column `j` (polar: at the cell's angle).
    pub fn basis(&self, j: usize) -> ((f64, f64), (f64, f64)) {
        match self.metric {
            Metric::Polar => {
                let (sn, cs) = self.tc(j).sin_cos();
                ((cs, sn), (-sn, cs))
            }
            Metric::Planar => ((0.0, 1.0), (1.0, 0.0)),
        }
    }

    /// Cartesian centre `(x, y)` of cell `(i, j)` (d).
    pub fn centre(&self, i: usize, j: usize) -> (f64, f64) {
        let (s, t) = (self.sc(i), self.tc(j));
        match self.metric {
            Metric::Polar => (s * t.cos(), s * t.sin()),
            Metric::Planar => (t, s),
        }
    }

    /// Number of `t`-faces per row: `nt` (periodic, face `j` left of column `j`, face 0
    /// between columns `nt - 1` and 0) or `nt + 1`.
    pub fn nt_faces(&self) -> usize {
        if self.periodic {
            self.nt
        } else {
            self.nt + 1
        }
    }

    /// Checks a cell field's length.
    pub fn check_field(&self, name: &str, a: &[f64]) -> Result<()> {
        if a.len() != self.len() {
            return Err(SfrError::Shape(format!(
                "{name} has {} values, the grid has {} x {} cells",
                a.len(),
                self.ns,
                self.nt
            )));
        }
        Ok(())
    }
}

/// Drift field on a tensor grid, physical components `(e_s, e_t)` (unit or zero vectors).
#[derive(Debug, Clone, PartialEq)]
pub struct Drift2d {
    /// Normal component per cell.
    pub ds: Vec<f64>,
    /// Tangential component per cell.
    pub dt: Vec<f64>,
    /// Optional exact normal component on every `s`-face, `(ns + 1) * nt`, flat
    /// `i * nt + j` (face `i` below row `i`): used instead of the mean of the two cells
    /// (interior faces) or the cell value (boundary faces). Lets the solver reproduce
    /// the 1D reductions of [`crate::oned`] exactly, whose face drift is exact.
    pub face_ds: Option<Vec<f64>>,
    /// Optional exact tangential component at the two `s`-walls (`nt` each, lower and
    /// upper), for the wall velocity; default: linear extrapolation from two cells.
    pub wall_dt: Option<(Vec<f64>, Vec<f64>)>,
}

impl Drift2d {
    /// Cell drifts only.
    pub fn cells(ds: Vec<f64>, dt: Vec<f64>) -> Self {
        Drift2d { ds, dt, face_ds: None, wall_dt: None }
    }

    fn check(&self, g: &TensorGrid) -> Result<()> {
        g.check_field("drift s", &self.ds)?;
        g.check_field("drift t", &self.dt)?;
        all_finite("drift s", &self.ds)?;
        all_finite("drift t", &self.dt)?;
        if let Some(f) = &self.face_ds {
            if f.len() != (g.ns + 1) * g.nt {
                return Err(SfrError::Shape(format!("face_ds has {} values, expected {}", f.len(), (g.ns + 1) * g.nt)));
            }
            all_finite("face_ds", f)?;
        }
        if let Some((a, b)) = &self.wall_dt {
            if a.len() != g.nt || b.len() != g.nt {
                return Err(SfrError::Shape(format!(
                    "wall_dt has {} and {} values, expected {}",
                    a.len(),
                    b.len(),
                    g.nt
                )));
            }
            all_finite("wall_dt", a)?;
            all_finite("wall_dt", b)?;
        }
        Ok(())
    }

    /// Normal drift on `s`-face `i` of column `j` (direction `+s`).
    fn on_s_face(&self, g: &TensorGrid, i: usize, j: usize) -> f64 {
        if let Some(f) = &self.face_ds {
            return f[i * g.nt + j];
        }
        if i == 0 {
            self.ds[g.idx(0, j)]
        } else if i == g.ns {
            self.ds[g.idx(g.ns - 1, j)]
        } else {
            0.5 * (self.ds[g.idx(i - 1, j)] + self.ds[g.idx(i, j)])
        }
    }
}

/// Boundary conditions of a tensor grid: one [`FaceBc`] per boundary face.
#[derive(Debug, Clone, PartialEq)]
pub struct Bcs2d {
    /// Faces at `s = s_lo` (inner wall / bottom), one per column (`nt`).
    pub s_lo: Vec<FaceBc>,
    /// Faces at `s = s_hi`, one per column.
    pub s_hi: Vec<FaceBc>,
    /// Faces at `t = t_lo`, one per row (`ns`); empty when periodic.
    pub t_lo: Vec<FaceBc>,
    /// Faces at `t = t_hi`, one per row; empty when periodic.
    pub t_hi: Vec<FaceBc>,
}

impl Bcs2d {
    /// Zero spot flux on every boundary face.
    pub fn walls(g: &TensorGrid) -> Self {
        let nt_ends = if g.periodic { 0 } else { g.ns };
        Bcs2d {
            s_lo: vec![FaceBc::Wall; g.nt],
            s_hi: vec![FaceBc::Wall; g.nt],
            t_lo: vec![FaceBc::Wall; nt_ends],
            t_hi: vec![FaceBc::Wall; nt_ends],
        }
    }

    fn check(&self, g: &TensorGrid) -> Result<()> {
        let nt_ends = if g.periodic { 0 } else { g.ns };
        for (name, v, n) in [
            ("s_lo", &self.s_lo, g.nt),
            ("s_hi", &self.s_hi, g.nt),
            ("t_lo", &self.t_lo, nt_ends),
            ("t_hi", &self.t_hi, nt_ends),
        ] {
            if v.len() != n {
                return Err(SfrError::Shape(format!("{name} boundary has {} faces, expected {n}", v.len())));
            }
            for bc in v {
                match *bc {
                    FaceBc::Flux(q) | FaceBc::Dirichlet(q) if !q.is_finite() => {
                        return Err(SfrError::invalid("boundary value", q, "finite"))
                    }
                    FaceBc::Dirichlet(q) if q < 0.0 => {
                        return Err(SfrError::invalid("boundary spot density", q, ">= 0"))
                    }
                    _ => {}
                }
            }
        }
        Ok(())
    }
}

/// A boundary face: the cell inside, the face length, the outward normal drift, the
/// distance from the centre to the face, and the condition.
#[derive(Debug, Clone, Copy)]
struct EdgeFace {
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
}

impl<'a> Spot2d<'a> {
    fn diffusivity(&self) -> f64 {
        0.5 * self.spot_size
    }

    /// `(a, b)`: flux along `+` across a face at distance `delta` with drift `dn` along
    /// `+`, `J = a rho_minus - b rho_plus` (Scharfetter–Gummel,
    /// [`crate::flux::face_coefficients`]).
    #[inline]
    fn coeffs(&self, dn: f64, delta: f64) -> (f64, f64) {
        face_coefficients(dn, self.diffusivity(), delta, FluxScheme::ScharfetterGummel)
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
    fn edge_faces(&self) -> Vec<EdgeFace> {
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
    /// the fluxes are Scharfetter–Gummel ([`crate::flux::face_coefficients`]). This is
    /// the one operator of these grids: the LU takes its [`Stencil5::to_csc`], the
    /// multigrid ([`crate::multigrid`]) its rows. Unpinned.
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
        for i in 0..ns {
            if tok.is_cancelled() {
                break; // reported after the loop
            }
            let (len_lo, len_hi) = (g.g(g.sf(i)) * ht, g.g(g.sf(i + 1)) * ht);
            let dist_t = g.g(g.sc(i)) * ht;
            for j in 0..nt {
                let k = g.idx(i, j);
                let mut dg = 0.0;
                if i > 0 {
                    // face i: minus cell (i - 1, j), plus cell k
                    let (a, b) = self.coeffs(self.drift.on_s_face(g, i, j), hs);
                    dg += b * len_lo;
                    st.s[k] = -a * len_lo;
                }
                if i + 1 < ns {
                    let (a, b) = self.coeffs(self.drift.on_s_face(g, i + 1, j), hs);
                    dg += a * len_hi;
                    st.n[k] = -b * len_hi;
                }
                if j > 0 || g.periodic {
                    let m = g.idx(i, if j == 0 { nt - 1 } else { j - 1 });
                    let (a, b) = self.coeffs(0.5 * (self.drift.dt[m] + self.drift.dt[k]), dist_t);
                    dg += b * hs;
                    st.w[k] = -a * hs;
                }
                if j + 1 < nt || g.periodic {
                    let p = g.idx(i, (j + 1) % nt);
                    let (a, b) = self.coeffs(0.5 * (self.drift.dt[k] + self.drift.dt[p]), dist_t);
                    dg += a * hs;
                    st.e[k] = -b * hs;
                }
                st.diag[k] = dg;
            }
        }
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
    /// multigrid of [`crate::multigrid`] (errors naming `solver` where the grid does not
    /// halve, see [`crate::multigrid::plan_levels`]), or `Auto`: multigrid where it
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
        let (rho, residual, method, iterations, dropped) = if use_mg {
            let (rho, st, dropped) = mg::solve(self, pinned)?;
            (rho, st.residual, "multigrid", st.iterations, dropped)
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
            let mut solve_sys = sys.clone();
            if let Some(k) = pinned {
                pin_row(&mut solve_sys, k);
            }
            let solved = solve_lu(&solve_sys)?;
            let dropped = pinned.map_or(0.0, |k| row_residual(&sys, &solved.x, k));
            (solved.x, solved.residual, "direct", 0, dropped)
        };
        let fluxes = self.fluxes(&rho)?;
        Ok(Spot2dSolution { rho, fluxes, residual, pinned, dropped_row_residual: dropped, method, iterations })
    }

    /// Spot flux per unit length on every face for a density `rho`.
    pub fn fluxes(&self, rho: &[f64]) -> Result<Fluxes2d> {
        let g = self.grid;
        g.check_field("rho", rho)?;
        let (ns, nt, ntf) = (g.ns, g.nt, g.nt_faces());
        let mut js = vec![0.0; (ns + 1) * nt];
        let mut jt = vec![0.0; ns * ntf];
        let (hs, ht) = (g.hs(), g.ht());
        for i in 1..ns {
            for j in 0..nt {
                let (a, b) = self.coeffs(self.drift.on_s_face(g, i, j), hs);
                js[i * nt + j] = a * rho[g.idx(i - 1, j)] - b * rho[g.idx(i, j)];
            }
        }
        for i in 0..ns {
            let dist = g.g(g.sc(i)) * ht;
            for f in 0..ntf {
                let interior = g.periodic || (f > 0 && f < nt);
                if interior {
                    let (jm, jp) = (if f == 0 { nt - 1 } else { f - 1 }, f % nt);
                    let (m, p) = (g.idx(i, jm), g.idx(i, jp));
                    let (a, b) = self.coeffs(0.5 * (self.drift.dt[m] + self.drift.dt[p]), dist);
                    jt[i * ntf + f] = a * rho[m] - b * rho[p];
                }
            }
        }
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
fn pin_row(sys: &mut SparseSystem, k: usize) {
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
fn row_residual(sys: &SparseSystem, x: &[f64], k: usize) -> f64 {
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

/// `u* = -L_s J` on the faces of a tensor grid (same layout as [`Fluxes2d`]); velocities
/// in the units of the flux times `L_s` (normalised by the caller).
#[derive(Debug, Clone, PartialEq)]
pub struct FaceVelocity2d {
    /// `u*_s` on `s`-faces.
    pub us: Vec<f64>,
    /// `u*_t` on `t`-faces.
    pub ut: Vec<f64>,
}

/// Cell-centred velocity components.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct CellVelocity {
    /// Normal component `u_s` (polar `u_r`, planar `u_y`).
    pub us: Vec<f64>,
    /// Tangential component `u_t` (polar `u_theta`, planar `u_x`).
    pub ut: Vec<f64>,
    /// Cartesian `u_x`.
    pub ux: Vec<f64>,
    /// Cartesian `u_y`.
    pub uy: Vec<f64>,
}

impl FaceVelocity2d {
    /// `u* = -L_s J`.
    pub fn from_fluxes(f: &Fluxes2d, spot_size: f64) -> Self {
        FaceVelocity2d {
            us: f.js.iter().map(|j| -spot_size * j).collect(),
            ut: f.jt.iter().map(|j| -spot_size * j).collect(),
        }
    }

    /// Cell-centred components: means of opposite faces, and their Cartesian form.
    pub fn cell_centred(&self, g: &TensorGrid) -> CellVelocity {
        let (nt, ntf) = (g.nt, g.nt_faces());
        let mut v = CellVelocity {
            us: vec![0.0; g.len()],
            ut: vec![0.0; g.len()],
            ux: vec![0.0; g.len()],
            uy: vec![0.0; g.len()],
        };
        for i in 0..g.ns {
            for j in 0..nt {
                let k = g.idx(i, j);
                v.us[k] = 0.5 * (self.us[i * nt + j] + self.us[(i + 1) * nt + j]);
                let jp = if g.periodic { (j + 1) % nt } else { j + 1 };
                v.ut[k] = 0.5 * (self.ut[i * ntf + j] + self.ut[i * ntf + jp]);
            }
        }
        v.fill_cartesian(g);
        v
    }

    /// Discrete divergence per cell with the metric: the net outward flux of `u*`
    /// through the cell's faces (times their lengths) over the cell volume (1/time).
    pub fn divergence(&self, g: &TensorGrid) -> Vec<f64> {
        let (nt, ntf, hs, ht) = (g.nt, g.nt_faces(), g.hs(), g.ht());
        let mut d = vec![0.0; g.len()];
        for i in 0..g.ns {
            let (llo, lhi) = (g.g(g.sf(i)) * ht, g.g(g.sf(i + 1)) * ht);
            for j in 0..nt {
                let jp = if g.periodic { (j + 1) % nt } else { j + 1 };
                let net = self.us[(i + 1) * nt + j] * lhi - self.us[i * nt + j] * llo
                    + (self.ut[i * ntf + jp] - self.ut[i * ntf + j]) * hs;
                d[g.idx(i, j)] = net / g.volume(i);
            }
        }
        d
    }
}

impl CellVelocity {
    /// Fills `ux, uy` from `us, ut`.
    pub fn fill_cartesian(&mut self, g: &TensorGrid) {
        self.ux.resize(g.len(), 0.0);
        self.uy.resize(g.len(), 0.0);
        for i in 0..g.ns {
            for j in 0..g.nt {
                let k = g.idx(i, j);
                let (es, et) = g.basis(j);
                self.ux[k] = self.us[k] * es.0 + self.ut[k] * et.0;
                self.uy[k] = self.us[k] * es.1 + self.ut[k] * et.1;
            }
        }
    }

    /// Largest `|u|` over the cells.
    pub fn max_abs(&self) -> f64 {
        self.ux.iter().zip(&self.uy).fold(0.0, |a, (x, y)| a.max(x.hypot(*y)))
    }
}

/// Unconvolved velocity at the two `s`-walls, per column: `(u_s, u_t)` at `s_lo` and at
/// `s_hi`. `u_s = -L_s J_s` of the boundary face; `u_t = -L_s (d_t rho_w - (L_s/2)
/// d rho_w/(g dt))` with `rho_w` the log-linear extrapolation of the first two cells (as
/// [`crate::oned`]) and `d_t` the exact wall drift if given, else extrapolated linearly.
#[derive(Debug, Clone, PartialEq)]
pub struct WallVelocity {
    /// `(u_s, u_t)` per column at `s_lo`.
    pub lo: Vec<(f64, f64)>,
    /// `(u_s, u_t)` per column at `s_hi`.
    pub hi: Vec<(f64, f64)>,
}

/// Log-linear extrapolation to the face from the first (`r0`) and second (`r1`) cells.
pub(crate) fn extrapolate(r0: f64, r1: f64) -> f64 {
    if r0 > 0.0 && r1 > 0.0 {
        r0 * (r0 / r1).sqrt()
    } else {
        1.5 * r0 - 0.5 * r1
    }
}

impl WallVelocity {
    /// From a solution of `spot`.
    pub fn new(spot: &Spot2d<'_>, sol: &Spot2dSolution) -> Self {
        let g = spot.grid;
        let (ns, nt) = (g.ns, g.nt);
        let (ls, diff) = (spot.spot_size, 0.5 * spot.spot_size);
        let side = |hi: bool| -> Vec<(f64, f64)> {
            let (c0, c1) = if hi { (ns - 1, ns - 2) } else { (0, 1) };
            let sw = if hi { g.s_hi } else { g.s_lo };
            let rho_w: Vec<f64> = (0..nt).map(|j| extrapolate(sol.rho[g.idx(c0, j)], sol.rho[g.idx(c1, j)])).collect();
            (0..nt)
                .map(|j| {
                    let dt = match &spot.drift.wall_dt {
                        Some((a, b)) => {
                            if hi {
                                b[j]
                            } else {
                                a[j]
                            }
                        }
                        None => 1.5 * spot.drift.dt[g.idx(c0, j)] - 0.5 * spot.drift.dt[g.idx(c1, j)],
                    };
                    let drho = if g.periodic {
                        (rho_w[(j + 1) % nt] - rho_w[(j + nt - 1) % nt]) / (2.0 * g.ht())
                    } else if j == 0 {
                        (rho_w[1] - rho_w[0]) / g.ht()
                    } else if j == nt - 1 {
                        (rho_w[nt - 1] - rho_w[nt - 2]) / g.ht()
                    } else {
                        (rho_w[j + 1] - rho_w[j - 1]) / (2.0 * g.ht())
                    };
                    let us = -ls * sol.fluxes.js[if hi { ns * nt + j } else { j }];
                    (us, -ls * (dt * rho_w[j] - diff * drho / g.g(sw)))
                })
                .collect()
        };
        WallVelocity { lo: side(false), hi: side(true) }
    }

    /// Mean tangential velocity over the columns at `s_lo` and at `s_hi`.
    pub fn mean_t(&self) -> (f64, f64) {
        let m = |v: &[(f64, f64)]| v.iter().map(|p| p.1).sum::<f64>() / v.len().max(1) as f64;
        (m(&self.lo), m(&self.hi))
    }
}
