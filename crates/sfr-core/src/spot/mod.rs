//! The steady spot drift-diffusion equation `div(d rho) = (L_s/2) lap(rho)`
//! (the paper's eq. `rhofield`, theory §4) by conservative finite volumes.
//!
//! Unknowns: `rho` at cell centres. Equation of cell `k`: the sum over its four faces
//! of the outward spot flux `J·n` (flux per unit length, times the face length `h`; on an
//! axisymmetric grid per unit area, times the face area `r_f h` or `r_c h` per radian,
//! theory §9.1) equals the spot flux injected through its boundary faces. The face flux is
//! Scharfetter–Gummel (exponentially fitted; the matrix is an M-matrix for every cell
//! Péclet number, so `rho >= 0`) or central (second order, an M-matrix only while
//! the cell Péclet number `|d| h / D` is below 2). `D = L_s/2`.
//!
//! Because `u* = -L_s J` is evaluated from the very same face fluxes, the discrete
//! divergence of `u*` is the equation's residual: zero to round-off.
//!
//! Every steady solve goes through [`solve_spot`], which enforces three rules:
//!
//! - **A sink must be reached.** Before solving, some grid-edge face of the material
//!   must let spots leave: an absorbing face (`Dirichlet(0)`) or an `Outflow` face the
//!   drift points out of (`d·n > 0`). Without one the steady problem is singular (flux
//!   sources only: no solution) or carries no net flux (density sources only: they are
//!   then source and sink at once), and normalising by its round-off outflow would
//!   return noise scaled by 1e9–1e12: [`SfrError::Singular`].
//! - **Internal scaling (rate independence).** The equation is linear in the source
//!   values, so it is solved with every source value divided by the largest one
//!   ([`solve_spot_normalised`]); the fields a preset normalises by its outflow are then
//!   the same for every finite positive strength, subnormal or near overflow.
//! - **The spot balance is checked after every solve** ([`SpotBalance`]): the spot flux
//!   injected through the sources must equal the flux out through the sinks within
//!   `delta = ||A rho - b||_1 + 16 eps G`, where `G = || |A| |rho| + |b| ||_1` is the sum
//!   of the magnitudes of every term of the cell balances (the scale of their
//!   round-off; `sum_k (A rho - b)_k` is exactly the imbalance, interior faces
//!   cancelling), and the outflow must be resolved: `delta <= BALANCE_TOL * outflow`
//!   ([`BALANCE_TOL`] = 1e-6), i.e. the flux the fields are normalised by is known to
//!   six digits. Legitimate flows have `delta / outflow` of 1e-13 (direct) to 1e-9
//!   (multigrid); a flow whose only sink is not reached has `delta / outflow >= 1`.

mod balance;
pub mod flux;
mod lu;
pub mod multigrid;
mod problem;
mod solve;
mod stencil;
#[cfg(test)]
mod tests;
pub mod transient;

pub use balance::*;
pub use lu::*;
pub use problem::*;
pub use solve::*;
pub use stencil::*;

use crate::error::{positive, Result, SfrError};
use crate::mesh::Grid;
use rayon::prelude::*;
