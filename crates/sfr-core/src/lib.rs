//! # sfr-core
//!
//! The Stochastic Flow Rule of Kamrin & Bazant (Phys. Rev. E 75, 041301, 2007) for
//! slow, dense granular flows, one module per stage of the pipeline:
//!
//! 1. [`stress`] — Mohr–Coulomb limit-state stresses `(p, psi)`;
//! 2. [`drift`] — spot drift from the fluidisation force projected on the slip lines;
//! 3. [`spot`] — the spot drift-diffusion equation, conservative finite volumes, sparse LU;
//! 4. [`velocity`] — the unconvolved velocity `u* = -L_s J` on the faces;
//! 5. [`convolution`] — the spot influence function, FFT convolution with wall baths;
//!
//! and the presets that chain them ([`silo`]). Conventions are those of the project's
//! theory page (`docs/theory.md`, cited as "theory §N"): lengths in grain diameters, `y` up, gravity `(0, -1)` in units of
//! the weight density, compression positive. No function panics on bad input: every
//! fallible call returns [`error::Result`].

// `!(x > 0.0)` is how this crate rejects NaN together with the out-of-range values: the
// negated comparisons are deliberate.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod boundary;
pub mod cancel;
pub mod domain;
pub mod drift;
pub mod error;
pub mod flux;
pub mod grid;
pub mod memory;
pub mod montecarlo;
pub mod multigrid;
pub mod oned;
mod par;
pub mod polar;
pub mod presets;
pub mod spot;
pub mod stress;
pub mod transient;
pub mod velocity;

pub use error::{Result, SfrError};
