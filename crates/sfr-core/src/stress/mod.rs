//! Stage 1 of the pipeline: Mohr–Coulomb limit-state stresses `(p, psi)` (theory §2).
//!
//! The limit state itself ([`MohrCoulomb`], [`StressField`], the active silo state and the
//! equilibrium residual) is re-exported here; the ways of computing a field are submodules:
//!
//! - [`tensor`] — named 2×2 tensor algebra (`sigma = p (I + sin(phi) R(2 psi))`, tractions,
//!   rotations, 2×2 solves) on nalgebra's fixed-size types;
//! - [`exact`] — closed-form states (heap, Couette, plate drag, the smooth silo);
//! - [`characteristics`] — the method of characteristics (slip-line meshes);
//! - [`marching`] — the shock-capturing march in depth (rough walls, hoppers, shocks).

mod limit_state;

pub mod characteristics;
pub mod exact;
pub mod marching;
pub mod tensor;

pub use limit_state::{active_silo, equilibrium_residual, HoopClosure, MohrCoulomb, StressField};
