//! One-dimensional reductions of the spot equation (theory §4) for the shear presets
//! (paper §IV.B–D, V): annular Couette, plate dragging, heap, inclined plane, planar shear,
//! and the Bagnold part and composite model (theory §7).
//!
//! ## Coordinate and discretisation
//! Every preset is solved in the distance `s` from the *moving* boundary (inner wall,
//! plate, free surface), `0 <= s <= gap`, on `n` uniform cells of size `h`. The spot flux
//! normal to the shear planes `J_s = d_s rho - (L_s/2) rho'` is discretised by finite
//! volumes with the metric `A(s) = r_w + s` (polar, Couette) or `1` (planar) and
//! Scharfetter–Gummel (default, exact for uniform drift) or central face fluxes, zero flux
//! through both ends: `A J` telescopes, so `J_s = 0` on every face and the tridiagonal
//! system (row 0 replaced by `rho_0 = 1`, the equation being homogeneous) is solved by the
//! Thomas algorithm. The flux residual is reported. The drift is evaluated exactly at
//! faces from the exact stress state (module [`crate::stress::exact`]): near a rough wall the
//! direction of `F_net` is its limit (the gradient of `p` is singular there, its
//! direction is not). The unconvolved tangential velocity is `u*_t = -L_s d_t rho`
//! (the `(L_s²/2) d_t rho` term vanishes by symmetry).
//! Values at the two ends are log-linear extrapolations of `rho` from the first two cells.
//!
//! ## Frame indifference and amplitude (theory §4–5)
//! `u = A u* + U_rigid`, with `U_rigid = Omega r` (polar) or `U` (planar). The two
//! unknowns are fixed by the two walls ([`Frame::TwoWalls`]): `u(0) = v_moving`,
//! `u(gap) = v_far`. A free surface has no rigid motion ([`Frame::FreeSurface`]:
//! `u(0) = 1`), an inclined layer on a rough base at rest takes the translation that puts
//! the base at rest ([`Frame::BaseAtRest`]).
//!
//! ## Convolution (theory §5)
//! Done on the 2D Cartesian vector field, reduced exactly to a 1D integral by symmetry:
//! the tangential component at distance `s0` is `∫ K(s; s0) u~(s) ds` with
//! `K = r ∫ w(|x - x0|) cos(theta) dtheta` (polar: the `cos theta` is the projection of the
//! Cartesian component, the disk's angular integral is closed-form, the Gaussian's by
//! Gauss–Legendre) or `K = ∫ w dxi` (planar). `u~ = u` in the material; beyond each wall,
//! the wall's rigid-body velocity (inner cylinder `v_moving r/r_w`, plate `v_moving`, a
//! fixed far wall `v_far` scaled likewise). The integral is split at both walls and uses
//! the substitution `s = s0 - R cos t` (smooth at the disk's edge).
//! [`Normalisation::UStar`] (default, the paper's figures) fixes `A` and the rigid motion
//! on `u*`, convolves, and normalises the profile by the convolved value at the moving
//! wall; [`Normalisation::Convolved`] instead fixes `A` and the rigid motion so that the
//! *convolved* field matches both walls. The slip ratio `u_conv(0)/v_moving` is reported.

mod bagnold;
mod convolution;
mod presets;
mod problem;
mod solver;
#[cfg(test)]
mod tests;

pub use bagnold::{bagnold, composite, couette_excess, plate_excess, BoostLaw};
pub use convolution::{gauss_legendre, kernel_reach};
pub use presets::{
    couette, couette_drift, fit_decay, heap, heap_decay_length, heap_drift, inclined_sfr, planar_shear_sfr, plate_drag,
    plate_drift, CouetteParams, CouetteSolution, PlateParams, PlateSolution,
};
pub use problem::{half_width, DriftFn, Frame, Geometry, Normalisation, Problem1d, Profile1d};
pub(crate) use solver::solve2;

/// Largest number of cells of a 1D problem.
pub const MAX_CELLS_1D: usize = 1 << 22;

/// Largest estimated number of kernel evaluations of one 1D convolution.
pub const MAX_CONVOLUTION_WORK: f64 = 4e9;
