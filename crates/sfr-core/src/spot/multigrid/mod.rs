//! Geometric multigrid for the spot equation on every structured mesh: uniform
//! Cartesian grids ([`SpotProblem`]) and the tensor grids of [`crate::polar`] (annulus,
//! sector, planar periodic or with side walls), through [`MgLevel`].
//!
//! The fine operator is the five-point finite-volume stencil [`Stencil5`] (row form, `x`
//! fast, optionally periodic in `x`: the seam is coupled in every sweep, residual and
//! prolongation). Coarse levels are *rediscretised* by the mesh ([`MgLevel::mg_coarsen`]):
//! 2×2 cells are merged, the drift is the mean of the fine drifts, boundary faces are
//! Dirichlet (homogeneous) where any fine face below them is, outflow where any is, else
//! walls, and the same Scharfetter–Gummel fluxes are used on the coarse cells — so every
//! level is an M-matrix whatever its cell Péclet number. A pinned cell (singular
//! walls-only problem, [`Hierarchy::for_mesh`]) is an identity row on the fine level and a
//! zero-correction cell on the coarse ones.
//! Restriction sums the four fine residuals (the coarse finite-volume balance; it is
//! fused with the residual computation, and after a red–black sweep evaluates only the
//! colour relaxed first, the other's residual being zero); prolongation is bilinear. Smoothing is
//! red–black Gauss–Seidel in one pass over memory, parallel over blocks of rows and
//! bit-identical for any thread count. The coarsest level (at most [`COARSEST_MAX`]
//! cells, reached by halving while both sizes are even) is solved by faer's sparse LU.
//!
//! The V-cycle (the preconditioner) stores its coefficients in `f32`: it only has to
//! approximate `A⁻¹`, and halving the bytes it streams is the largest single saving on
//! grids that do not fit in cache. The outer iteration uses the `f64` operator for
//! every residual, so the answer is accurate to the requested tolerance: V-cycles are
//! applied as a stationary iteration while each reduces the residual by at least
//! [`STALL_FACTOR`], and BiCGStab (preconditioned by the same V-cycle) takes over from
//! the current iterate otherwise. Every reduction is summed in fixed-size chunks in a
//! fixed order, so the result does not depend on the number of threads.

mod fmg;
mod hierarchy;
mod levels;
mod ops;
#[cfg(test)]
mod tests;

pub use fmg::*;
pub use hierarchy::*;
pub use levels::*;
pub use ops::*;

use crate::error::{Result, SfrError};
use crate::mesh::Grid;
use crate::par::SyncPtr;
use crate::spot::{Boundaries, FaceBc, SpotProblem, Stencil5};
use rayon::prelude::*;

/// Largest coarsest level (cells) factorised directly.
pub const COARSEST_MAX: usize = 4096;
/// Largest coarsest level for which multigrid is still used at all.
pub const COARSEST_LIMIT: usize = 1 << 17;
/// Reduction chunk (deterministic summation).
const CHUNK: usize = 1 << 14;
/// Row block of the fused red–black sweep.
const BLOCK: usize = 32;
/// A V-cycle iteration that reduces the residual by less than this hands over to BiCGStab.
pub const STALL_FACTOR: f64 = 0.5;
