//! The direct solver: faer's sparse LU (abandonable when large), its size limit and
//! residual check.

use super::*;

/// Solution of a sparse system with its relative residual.
#[derive(Debug, Clone)]
pub struct Solved {
    /// The solution vector.
    pub x: Vec<f64>,
    /// `||A x - b|| / ||b||`.
    pub residual: f64,
    /// Seconds spent in the symbolic + numeric factorisation.
    pub factor_seconds: f64,
    /// Seconds spent in the triangular solves.
    pub solve_seconds: f64,
}

/// Systems up to this many unknowns are factorised on the calling thread (a few tens of
/// ms at most); larger ones run through [`crate::cancel::abandonable`], on a copy, so that
/// a cancellation returns at once instead of after the uninterruptible factorisation.
pub const ABANDONABLE_LU_CELLS: usize = 16_384;

/// Whether an LU of `n` unknowns runs abandonably (large, and a token to abandon it).
fn lu_abandonable(n: usize) -> bool {
    n > ABANDONABLE_LU_CELLS && crate::cancel::current_token().is_some()
}

/// Sparse LU factorisation (faer, partial pivoting) of a compressed-column system
/// (abandoned on cancellation when large, see [`ABANDONABLE_LU_CELLS`]).
pub fn factor_lu(sys: &SparseSystem) -> Result<faer::sparse::linalg::solvers::Lu<usize, f64>> {
    if lu_abandonable(sys.n) {
        let owned = sys.clone();
        return crate::cancel::abandonable(move || factor_lu_here(&owned));
    }
    factor_lu_here(sys)
}

fn factor_lu_here(sys: &SparseSystem) -> Result<faer::sparse::linalg::solvers::Lu<usize, f64>> {
    use faer::sparse::{SparseColMatRef, SymbolicSparseColMatRef};
    let n = sys.n;
    if sys.col_ptr.len() != n + 1 || sys.row_idx.len() != sys.values.len() {
        return Err(SfrError::Shape("sparse system arrays".into()));
    }
    crate::error::all_finite("matrix", &sys.values)?;
    let symbolic = SymbolicSparseColMatRef::new_checked(n, n, &sys.col_ptr, None, &sys.row_idx);
    let a = SparseColMatRef::new(symbolic, &sys.values);
    a.sp_lu().map_err(|e| SfrError::Singular(format!("sparse LU failed: {e:?}")))
}

/// Solves in place with a factorisation from [`factor_lu`].
pub fn lu_solve_in_place(lu: &faer::sparse::linalg::solvers::Lu<usize, f64>, x: &mut [f64]) {
    use faer::linalg::solvers::Solve;
    let n = x.len();
    let mut m = faer::MatMut::from_column_major_slice_mut(x, n, 1);
    lu.solve_in_place(m.as_mut());
}

/// Largest number of unknowns sent to the direct solver: the fill of a sparse LU of a
/// 2D five-point operator grows like `N log N` (about 2 GB at 1024² in SciPy's SuperLU),
/// so larger grids are refused up front rather than exhausting memory.
pub const DIRECT_MAX_CELLS: usize = 1 << 22;

/// Rough memory estimate (bytes) of a sparse LU of a 2D grid operator with `n` unknowns,
/// from the nested-dissection fill bound `~ 31/4 n log2 n` (values + indices).
pub fn direct_memory_estimate(n: usize) -> f64 {
    let nf = n.max(2) as f64;
    7.75 * nf * nf.log2() * 16.0
}

/// Largest relative residual accepted from a direct solve.
pub const DIRECT_RESIDUAL_TOL: f64 = 1e-8;

/// Solves `A x = b` by faer's sparse LU with partial pivoting, then checks that the
/// result is finite and its residual is below [`DIRECT_RESIDUAL_TOL`]. A large system
/// runs abandonably ([`ABANDONABLE_LU_CELLS`]): cancelled, it returns at once.
pub fn solve_lu(sys: &SparseSystem) -> Result<Solved> {
    if lu_abandonable(sys.n) && sys.n <= DIRECT_MAX_CELLS {
        let owned = sys.clone();
        return crate::cancel::abandonable(move || solve_lu_here(&owned));
    }
    solve_lu_here(sys)
}

fn solve_lu_here(sys: &SparseSystem) -> Result<Solved> {
    use faer::linalg::solvers::Solve;
    use faer::sparse::{SparseColMatRef, SymbolicSparseColMatRef};
    let n = sys.n;
    if sys.col_ptr.len() != n + 1 || sys.row_idx.len() != sys.values.len() || sys.rhs.len() != n {
        return Err(SfrError::Shape("sparse system arrays".into()));
    }
    if n > DIRECT_MAX_CELLS {
        return Err(SfrError::invalid(
            "cells",
            n,
            format!(
                "at most {DIRECT_MAX_CELLS} unknowns for the direct solver (this grid would need about {:.1} GB); use a coarser cell",
                direct_memory_estimate(n) / 1e9
            ),
        ));
    }
    crate::error::all_finite("matrix", &sys.values)?;
    crate::error::all_finite("rhs", &sys.rhs)?;
    let t0 = std::time::Instant::now();
    let symbolic = SymbolicSparseColMatRef::new_checked(n, n, &sys.col_ptr, None, &sys.row_idx);
    let a = SparseColMatRef::new(symbolic, &sys.values);
    let lu = a.sp_lu().map_err(|e| SfrError::Singular(format!("sparse LU failed: {e:?}")))?;
    let t1 = std::time::Instant::now();
    let mut x = faer::Mat::<f64>::from_fn(n, 1, |i, _| sys.rhs[i]);
    lu.solve_in_place(x.as_mut());
    let t2 = std::time::Instant::now();
    let x: Vec<f64> = (0..n).map(|i| x[(i, 0)]).collect();
    if x.iter().any(|v| !v.is_finite()) {
        return Err(SfrError::Singular("the LU solve produced non-finite values (numerically singular matrix)".into()));
    }
    let residual = sys.relative_residual(&x);
    if !(residual < DIRECT_RESIDUAL_TOL) {
        return Err(SfrError::Solver(format!(
            "relative residual {residual:e} after the LU solve exceeds {DIRECT_RESIDUAL_TOL:e}"
        )));
    }
    Ok(Solved { x, residual, factor_seconds: (t1 - t0).as_secs_f64(), solve_seconds: (t2 - t1).as_secs_f64() })
}
