//! Stages 4 and 5 of the pipeline: the velocity.
//!
//! - the unconvolved velocity `u* = -L_s J` on the faces (theory §4.2, [`FaceVelocity`]);
//! - its convolution with the spot influence function, FFT or direct, with the wall baths
//!   of theory §5 ([`Convolver`], [`convolve_masked_window`], [`Kernel`]);
//! - on an axisymmetric `(r, z)` grid, the 3D kernel reduced exactly over the azimuth
//!   (theory §9.4, [`convolve_axisymmetric_window`], [`RingKernel`]).

mod axisymmetric;
mod convolution;
mod unconvolved;

pub use axisymmetric::{bessel_i0e, bessel_i1e, convolve_axisymmetric_window, AxiKernel, RingKernel, MAX_AXI_WEIGHTS};
pub use convolution::{
    convolve_direct, convolve_masked, convolve_masked_window, fast_len, kernel_half_width, ConvMethod, Convolver,
    DiscreteKernel, Kernel, Window, DIRECT_MAX_TAPS, GAUSSIAN_CUTOFF,
};
pub use unconvolved::FaceVelocity;
