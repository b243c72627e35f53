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
//! Scharfetter–Gummel face fluxes ([`crate::spot::flux::face_coefficients`]); the drift on a face is the
//! mean of the two cells' normal components (or, on `s`-faces, an exact face value given
//! by the caller, see [`Drift2d`]). Boundary faces take a [`FaceBc`] each. The operator is
//! one five-point [`Stencil5`] in row form (`t` fast, periodic in `t` on a periodic
//! grid, [`Spot2d::stencil`]), solved by the direct sparse LU of its CSC form
//! ([`crate::spot::solve_lu`], at most [`crate::spot::DIRECT_MAX_CELLS`] cells) or by
//! the geometric multigrid of [`crate::spot::multigrid`] (levels of `ns/2 x nt/2` cells over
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
//! rotational / translational invariance), [`sfr`] (frames, the pipeline, presets).
//!
//! ## One pipeline
//! A flow is a labelled domain plus a stress source, run by [`solve_flow`]:
//! - [`TensorDomain`]: the grid with named [`Boundary`]s (the one boundary vocabulary,
//!   [`crate::mesh::BoundaryKind`], as on the Cartesian [`crate::domain::Domain`]) on every
//!   boundary face; the spot conditions are the kinds' [`crate::mesh::BoundaryKind::face_bc`],
//!   the frame's wall speeds the walls' motions ([`tangential_speed`]: polar, a rotation
//!   about the origin, `omega r`; planar, a translation along `x`, `vx`).
//! - [`TensorStress`]: an exact state depending on `s` only ([`ExactState`], exact drift
//!   on cells and faces) or a gridded `(p, psi)` field, whose drift is the Cartesian
//!   formula of theory §3 with `grad p = (dp/ds) e_s + (1/g)(dp/dt) e_t`
//!   ([`tensor_gradient`], theory §3.2).
//! - [`TensorFlowParams`]: spot size, convolution, amplitude rule ([`AmplitudeRule`]),
//!   reference wall, solver, face-drift rule ([`FaceDrift`]).
//!
//! The presets [`sfr::couette_2d`] (`"inner wall"` rotating, `"outer wall"`) and
//! [`sfr::plate_drag_2d`] (`"bed"`, `"plate"` translating) are such declarations.
//!
//! ## Transients
//! [`Transient2d`]: implicit-Euler steps of the same operator (the stepper every mesh
//! shares, [`crate::spot::transient::EulerSteps`]), LU or shifted multigrid.

mod bcs;
pub mod conv;
mod domain;
mod drift;
#[cfg(test)]
mod flow_tests;
pub mod mg;
#[cfg(test)]
mod mg_tests;
pub mod sfr;
mod spot;
mod stress;
#[cfg(test)]
mod tests;
mod transient;
#[cfg(test)]
mod transient_tests;
mod velocity;

pub use crate::mesh::{Metric, TensorGrid};
pub use bcs::*;
pub use domain::{tangential_speed, Boundary, TensorDomain};
pub use drift::*;
pub use sfr::{solve_flow, AmplitudeRule, FaceDrift, TensorFlowParams};
pub use spot::*;
pub use stress::{tensor_gradient, ExactState, TensorStress};
pub use transient::Transient2d;
pub use velocity::*;

use crate::error::{all_finite, positive, Result, SfrError};
use crate::spot::flux::{face_coefficients, sg_coefficients, FluxScheme};
use crate::spot::{solve_lu, FaceBc, SolverChoice, SparseSystem, Stencil5};
