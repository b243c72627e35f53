//! Stages 4 and 5 of the pipeline: the velocity.
//!
//! - the unconvolved velocity `u* = -L_s J` on the faces (theory §4.2, [`FaceVelocity`]);
//! - its convolution with the spot influence function, FFT or direct, with the wall baths
//!   of theory §5 ([`Convolver`], [`convolve_masked_window`], [`Kernel`]).

mod convolution;
mod unconvolved;

pub use convolution::{
    convolve_direct, convolve_masked, convolve_masked_window, fast_len, ConvMethod, Convolver, DiscreteKernel, Kernel,
    Window, DIRECT_MAX_TAPS, GAUSSIAN_CUTOFF,
};
pub use unconvolved::FaceVelocity;
