//! # sfr-core
//!
//! The Stochastic Flow Rule of Kamrin & Bazant (Phys. Rev. E 75, 041301, 2007) for
//! slow, dense granular flows. The modules follow the pipeline, one directory or file per
//! stage:
//!
//! 1. [`stress`] — Mohr–Coulomb limit-state stresses `(p, psi)`: the limit state and the
//!    named 2×2 tensor algebra ([`stress::tensor`]), exact states ([`stress::exact`]), the
//!    method of characteristics ([`stress::characteristics`]) and the shock-capturing march
//!    ([`stress::marching`]);
//! 2. [`drift`] — spot drift from the fluidisation force projected on the slip lines;
//! 3. [`spot`] — the spot drift-diffusion equation, conservative finite volumes, sparse LU,
//!    with [`spot::multigrid`] and time stepping in [`spot::transient`];
//! 4. and 5. [`velocity`] — the unconvolved velocity `u* = -L_s J` on the faces and its
//!    convolution with the spot influence function (FFT, wall baths).
//!
//! Around them: [`domain`] (labelled 2D geometries and the general pipeline over them),
//! [`presets`] (the silo flow and the slip-line stress fields), [`polar`] (polar and
//! periodic tensor grids), [`oned`] (the 1D reductions of the shear flows and Bagnold),
//! [`montecarlo`] (the discrete Spot Model), [`mesh`] (the Cartesian and tensor
//! meshes and the one boundary vocabulary), and the shared pieces [`alloc`] (the binaries'
//! huge-page allocator), [`cancel`], [`memory`] and [`error`]. Conventions are those of the project's theory page
//! (`docs/theory.md`, cited as "theory §N"): lengths in grain diameters, `y` up, gravity
//! `(0, -1)` in units of the weight density, compression positive. No function panics on
//! bad input: every fallible call returns [`error::Result`].

// `!(x > 0.0)` is how this crate rejects NaN together with the out-of-range values: the
// negated comparisons are deliberate.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

// The pipeline, stage by stage.
pub mod stress;

pub mod drift;

pub mod spot;

pub mod velocity;

// Geometries and presets that chain the stages.
pub mod domain;
pub mod montecarlo;
pub mod oned;
pub mod polar;
pub mod presets;

// Shared pieces.
pub mod alloc;
pub mod cancel;
pub mod error;
pub mod memory;
pub mod mesh;
mod par;

pub use error::{Result, SfrError};
