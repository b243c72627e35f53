//! Implicit-Euler steps of the spot equation on any mesh level ([`MgLevel`]: the
//! Cartesian grids and the tensor grids): `(A + c V) rho^{n+1} = b + c V rho^n`,
//! `c = 1/(L_s Δt)`, `V` the cell volumes (theory §4). The matrix is fixed: it is
//! factorised (direct) or its shifted multigrid hierarchy is built (multigrid) once and
//! reused by every step; multigrid steps start from the linear extrapolation of the two
//! previous densities (its error is `O(Δt²)` instead of `O(Δt)`).
//!
//! Balance: summing the step over the cells, `sum V (rho^{n+1} - rho^n) = L_s Δt (sum b -
//! sum A rho^{n+1})` exactly in exact arithmetic (the interior face fluxes cancel in the
//! column sums of the conservative operator), so the change of the spot number is the
//! boundary data's inflow minus the boundary outflux at the new density.

use crate::error::{Result, SfrError};
use crate::spot::multigrid::{norm, Hierarchy, MgLevel};
use crate::spot::{factor_lu, lu_solve_in_place, Stencil5, ITERATIVE_TOL};

#[allow(clippy::large_enum_variant)]
enum Solver {
    Direct(faer::sparse::linalg::solvers::Lu<usize, f64>),
    Multigrid(Box<Hierarchy>),
}

/// The implicit-Euler stepper of one mesh level and one time step.
pub struct EulerSteps {
    /// The unshifted operator `A` with its right-hand side `b` (balance, exit flux).
    pub a: Stencil5,
    /// `c V` per cell.
    mass: Vec<f64>,
    solver: Solver,
    /// Density one step back (multigrid predictor).
    previous: Option<Vec<f64>>,
}

impl EulerSteps {
    /// The stepper of `level` with `c = 1/(L_s Δt)`; `multigrid: Some(coarsest_max)`
    /// chooses the shifted hierarchy (coarsest level at most that many cells, e.g.
    /// [`crate::spot::multigrid::COARSEST_MAX`]) instead of the sparse LU of `A + c V`.
    pub fn new<L: MgLevel>(level: &L, c: f64, multigrid: Option<usize>) -> Result<Self> {
        let a = level.mg_stencil(0.0)?;
        Self::with_operator(level, a, c, multigrid)
    }

    /// As [`EulerSteps::new`] with the level's unshifted operator already assembled.
    pub fn with_operator<L: MgLevel>(level: &L, a: Stencil5, c: f64, multigrid: Option<usize>) -> Result<Self> {
        let mass = level.mg_mass(c);
        let solver = if let Some(coarsest_max) = multigrid {
            Solver::Multigrid(Box::new(Hierarchy::for_mesh_shifted(level, coarsest_max, c)?))
        } else {
            let mut m = a.clone();
            m.diag.iter_mut().zip(&mass).for_each(|(d, v)| *d += v);
            Solver::Direct(factor_lu(&m.to_csc())?)
        };
        Ok(EulerSteps { a, mass, solver, previous: None })
    }

    /// `"direct"` or `"multigrid"`.
    pub fn method(&self) -> &'static str {
        match self.solver {
            Solver::Direct(_) => "direct",
            Solver::Multigrid(_) => "multigrid",
        }
    }

    /// Advances `rho` by one step; `(multigrid iterations, relative residual)`. `step`
    /// and `time` (the new time) name a failure.
    pub fn step(&mut self, rho: &mut Vec<f64>, step: usize, time: f64) -> Result<(usize, f64)> {
        let non_finite = || SfrError::Solver(format!("non-finite density at time step {step} (t = {time})"));
        let n = rho.len();
        let rhs: Vec<f64> = self.a.rhs.iter().zip(rho.iter()).zip(&self.mass).map(|((b, r), m)| b + m * r).collect();
        let (iterations, residual) = match &mut self.solver {
            Solver::Direct(lu) => {
                let mut x = rhs.clone();
                lu_solve_in_place(lu, &mut x);
                if x.iter().any(|v| !v.is_finite()) {
                    return Err(non_finite());
                }
                *rho = x;
                let mut r = vec![0.0; n];
                let mut m = vec![0.0; n];
                self.a.apply(rho, &mut m);
                r.iter_mut()
                    .zip(m.iter().zip(rho.iter()))
                    .zip(rhs.iter().zip(&self.mass))
                    .for_each(|((ri, (mi, x)), (b, c))| *ri = b - mi - c * x);
                (0, norm(&r) / norm(&rhs).max(f64::MIN_POSITIVE))
            }
            Solver::Multigrid(h) => {
                let current = rho.clone();
                if let Some(prev) = &self.previous {
                    rho.iter_mut().zip(prev).for_each(|(r, p)| *r = 2.0 * *r - p);
                }
                let st = h.solve(&rhs, rho, ITERATIVE_TOL, 200)?;
                self.previous = Some(current);
                (st.iterations, st.residual)
            }
        };
        if !residual.is_finite() {
            return Err(non_finite());
        }
        Ok((iterations, residual))
    }

    /// `(sum b, sum A rho)`: the boundary data's inflow and the boundary outflux at
    /// `rho`, per unit `L_s Δt` (see the module docs).
    pub fn boundary_rates(&self, rho: &[f64]) -> (f64, f64) {
        let mut arho = vec![0.0; rho.len()];
        self.a.apply(rho, &mut arho);
        (self.a.rhs.iter().sum(), arho.iter().sum())
    }
}
