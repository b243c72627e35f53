//! The steady solve: the solver choice, the internal scaling of the sources and the
//! checks listed in the module docs of [`super`].

use super::*;

/// Which linear solver the spot equation uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum SolverChoice {
    /// Multigrid where it applies and the grid is larger than [`AUTO_MULTIGRID_CELLS`],
    /// else the direct sparse LU.
    #[default]
    Auto,
    /// faer's sparse LU.
    Direct,
    /// Geometric multigrid-preconditioned BiCGStab (errors where it does not apply).
    Multigrid,
}

/// Grids with more cells than this use multigrid under [`SolverChoice::Auto`].
pub const AUTO_MULTIGRID_CELLS: usize = 16_384;

/// Relative residual the iterative solver is run to.
pub const ITERATIVE_TOL: f64 = 1e-10;

/// When the iterative (multigrid) solve of the spot equation stops; the direct solver
/// reaches round-off, which meets either.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Tolerance {
    /// Relative residual `||b - A rho|| / ||b||` at most this, in `(0, 1)` (default
    /// [`ITERATIVE_TOL`]): V-cycles, then BiCGStab.
    Residual(f64),
    /// Full multigrid stopped once the estimated algebraic error is a fraction of the
    /// estimated discretisation error (theory §4.7,
    /// [`crate::spot::multigrid::Hierarchy::fmg`]); the residual is then larger (1e-5
    /// to 1e-3 on the silo) and reported.
    Discretisation,
}

impl Default for Tolerance {
    fn default() -> Self {
        Tolerance::Residual(ITERATIVE_TOL)
    }
}

impl Tolerance {
    /// The allowed values, as error messages name them.
    pub const ALLOWED: &'static str = "a float in the open interval (0, 1) (relative residual) or 'discretisation'";

    /// Checks a residual tolerance is in `(0, 1)`.
    pub fn validate(&self) -> Result<()> {
        match *self {
            Tolerance::Residual(t) if !(t > 0.0 && t < 1.0) => {
                Err(SfrError::invalid("tol", crate::error::fmt_f64(t), Self::ALLOWED))
            }
            _ => Ok(()),
        }
    }
}

/// A solved spot equation.
#[derive(Debug, Clone)]
pub struct SpotSolve {
    /// Spot density per cell.
    pub rho: Vec<f64>,
    /// True relative residual `||b - A rho|| / ||b||`.
    pub residual: f64,
    /// `"direct"` or `"multigrid"`.
    pub method: &'static str,
    /// Multigrid iterations (0 for the direct solver; fine-level cycles for full
    /// multigrid).
    pub iterations: usize,
    /// Work units of the multigrid solve (one: a fine-level residual evaluation,
    /// [`crate::spot::multigrid::Hierarchy::work_units`]); NaN for the direct solver.
    pub work_units: f64,
    /// Seconds: assembly of the fine operator.
    pub assembly_seconds: f64,
    /// Seconds: factorisation (direct) or hierarchy setup (multigrid).
    pub setup_seconds: f64,
    /// Seconds: triangular solves or iterations.
    pub solve_seconds: f64,
    /// Spot balance of the solve (of the normalised problem for
    /// [`solve_spot_normalised`]), checked.
    pub balance: SpotBalance,
}

/// Solves a validated spot problem with the chosen solver; `rho` is the raw density
/// (for the problem's own source values). Goes through [`solve_spot_normalised`] (sink
/// check, internal scaling, balance check) and scales back: a raw density beyond the
/// float range is an [`SfrError::InvalidParameter`] naming the source strength.
pub fn solve_spot(problem: &SpotProblem<'_>, choice: SolverChoice) -> Result<SpotSolve> {
    solve_spot_tol(problem, choice, Tolerance::default())
}

/// [`solve_spot`] with the multigrid solve stopped by `tol`.
pub fn solve_spot_tol(problem: &SpotProblem<'_>, choice: SolverChoice, tol: Tolerance) -> Result<SpotSolve> {
    let (mut s, strength) = solve_spot_normalised_tol(problem, choice, tol)?;
    if strength != 1.0 {
        s.rho.par_iter_mut().for_each(|r| *r *= strength);
        if let Err(e) = crate::error::all_finite("rho", &s.rho) {
            let m = s.rho.iter().fold(0.0f64, |a, v| if v.is_finite() { a.max(*v / strength) } else { a });
            return Err(SfrError::invalid(
                "source strength",
                crate::error::fmt_f64(strength),
                format!(
                    "a strength below {:e}: the raw spot density (strength x {m:e}) overflows the float range ({e})",
                    f64::MAX / m.max(1.0)
                ),
            ));
        }
    }
    Ok(s)
}

/// Solves the spot problem with every source value divided by its largest
/// ([`SpotProblem::source_strength`], returned with the solve): the density is that of
/// the normalised problem (the raw one is `strength * rho`), the same for every finite
/// positive strength. Refuses a problem whose sink is not reached
/// ([`SpotProblem::check_sink_reached`]) and checks the spot balance of the solution
/// ([`SpotBalance::check`], returned in [`SpotSolve::balance`]).
pub fn solve_spot_normalised(problem: &SpotProblem<'_>, choice: SolverChoice) -> Result<(SpotSolve, f64)> {
    solve_spot_normalised_tol(problem, choice, Tolerance::default())
}

/// [`solve_spot_normalised`] with the multigrid solve stopped by `tol` (validated: a
/// residual tolerance must be in `(0, 1)`).
pub fn solve_spot_normalised_tol(
    problem: &SpotProblem<'_>,
    choice: SolverChoice,
    tol: Tolerance,
) -> Result<(SpotSolve, f64)> {
    tol.validate()?;
    problem.validate()?;
    problem.check_sink_reached()?;
    let strength = problem.source_strength();
    if !(strength > 0.0) {
        return Err(SfrError::Singular("no spot source: the only steady solution is rho = 0".into()));
    }
    let scaled;
    let normalised = if strength == 1.0 {
        problem.clone()
    } else {
        scaled = problem.scaled_boundaries(strength);
        SpotProblem { bcs: &scaled, ..problem.clone() }
    };
    let s = solve_spot_raw(&normalised, choice, tol).map_err(|e| match e {
        SfrError::Solver(m) => SfrError::Solver(format!(
            "{m} (if no sink is effectively reached, e.g. an outflow the drift barely points out of, add a sink the \
             spots reach: a free surface, an absorbing opening or an outflow the drift points out of)"
        )),
        e => e,
    })?;
    Ok((s, strength))
}

/// The solve of [`solve_spot_normalised`] on the problem as given, with its balance check.
fn solve_spot_raw(problem: &SpotProblem<'_>, choice: SolverChoice, tol: Tolerance) -> Result<SpotSolve> {
    let g = problem.grid;
    let coarsest = match tol {
        Tolerance::Residual(_) => crate::spot::multigrid::COARSEST_MAX,
        Tolerance::Discretisation => crate::spot::multigrid::fmg_coarsest_max(g.len()),
    };
    let mg_ok = crate::spot::multigrid::plan_levels(g.nx, g.ny, coarsest).is_some();
    let use_mg = match choice {
        SolverChoice::Direct => false,
        SolverChoice::Multigrid => {
            if !mg_ok {
                return Err(SfrError::invalid(
                    "solver",
                    "'multigrid'",
                    format!(
                        "'direct' or 'auto' for this grid: multigrid needs both sizes to halve (stay even) down to at most {} cells, and {} x {} does not",
                        crate::spot::multigrid::COARSEST_LIMIT, g.nx, g.ny
                    ),
                ));
            }
            true
        }
        // the discretisation tolerance is a multigrid stopping rule: wherever multigrid
        // applies it is used, on small grids too
        SolverChoice::Auto => mg_ok && (g.len() > AUTO_MULTIGRID_CELLS || tol == Tolerance::Discretisation),
    };
    if use_mg {
        use crate::spot::multigrid::{Hierarchy, FMG_MAX_CYCLES};
        let t0 = std::time::Instant::now();
        let mut h = match tol {
            Tolerance::Residual(_) => Hierarchy::new(problem)?,
            Tolerance::Discretisation => Hierarchy::with_coarsest(problem, coarsest)?,
        };
        let assembly = t0.elapsed().as_secs_f64();
        // the hierarchy's setup so far (the solve may add the fine f32 copy to it)
        let built = h.setup_seconds();
        let b = h.operator().rhs.clone();
        let mut x = vec![0.0; g.len()];
        let st = match tol {
            Tolerance::Residual(t) => h.solve(&b, &mut x, t, 500)?,
            Tolerance::Discretisation => h.fmg(&b, &mut x, FMG_MAX_CYCLES, ITERATIVE_TOL)?,
        };
        let balance = problem.balance(h.operator(), &x)?;
        // a solve stopped above round-off leaves a residual of its own size in the
        // balance: the outflow that normalises the fields is known to about the relative
        // residual, so the check's tolerance scales with it (never below BALANCE_TOL)
        balance.check_with(BALANCE_TOL.max(BALANCE_RESIDUAL_FACTOR * st.residual))?;
        Ok(SpotSolve {
            balance,
            rho: x,
            residual: st.residual,
            method: "multigrid",
            iterations: st.iterations,
            work_units: st.work_units,
            assembly_seconds: assembly - built.min(assembly),
            setup_seconds: st.setup_seconds,
            solve_seconds: st.solve_seconds,
        })
    } else {
        let t0 = std::time::Instant::now();
        let st = problem.stencil()?;
        let sys = st.to_csc();
        let assembly = t0.elapsed().as_secs_f64();
        let s = solve_lu(&sys)?;
        let balance = problem.balance(&st, &s.x)?;
        balance.check()?;
        Ok(SpotSolve {
            balance,
            rho: s.x,
            residual: s.residual,
            method: "direct",
            iterations: 0,
            work_units: f64::NAN,
            assembly_seconds: assembly,
            setup_seconds: s.factor_seconds,
            solve_seconds: s.solve_seconds,
        })
    }
}
