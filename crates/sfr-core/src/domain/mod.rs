//! General 2D Cartesian geometries: a material mask with named boundaries, and the
//! SFR pipeline (drift → spot equation → `u*` → convolution) on any stress field.
//!
//! A [`Domain`] is a [`Grid`](crate::mesh::Grid) whose cells are labelled: `region[k] = 0` is material,
//! `region[k] = b + 1` is outside the material, beyond boundary `b` (a wall's solid, or
//! the void beyond a free surface). Every grid-edge face carries the index of the
//! boundary it belongs to (`left`, `right`, `bottom`, `top`). Each [`Boundary`] has a
//! name and a kind:
//!
//! | kind | spot equation | convolution (`u~` beyond it) |
//! |---|---|---|
//! | [`BoundaryKind::Wall`] | zero spot flux | the wall's rigid velocity (the "bath", theory §5) |
//! | [`BoundaryKind::SourceFlux`] | injected spot flux per unit length | void |
//! | [`BoundaryKind::SourceDensity`] | prescribed spot density | void |
//! | [`BoundaryKind::Absorbing`] | `rho = 0` (free surface, opening) | void |
//! | [`BoundaryKind::Outflow`] | spots leave by drift only | void |
//!
//! "Void" means the kernel is renormalised over the material and the wall baths (the
//! silo's rule for the orifice and the free surface). Walls may be anywhere: between
//! material and non-material cells (a staircase for inclined or curved walls) or on the
//! grid edge. Sources, free surfaces and outflows must lie on the grid edge (the grid is
//! chosen so); a non-wall region bordering the material inside the grid is refused.
//! Cells beyond the grid edge take the label of the edge face next to them (beyond a
//! corner: void if either side is void, else the wall of the side overshot more).
//!
//! Velocities are normalised so that the mean speed of `u*` out through the source
//! boundaries is 1 (for a silo or hopper: the mean exit speed at the orifice), which is
//! the free amplitude of the homogeneous spot equation (rate independence; the spot
//! equation is solved with the source values divided by the largest, so any finite
//! strength gives the same normalised fields). A flow needs a sink the spots reach, and
//! its spot balance is checked after the solve ([`crate::spot`]'s rules: otherwise
//! [`SfrError::Singular`](crate::error::SfrError::Singular)). Transients ([`run_transient`]) are solved normalised too and
//! reported raw; a raw value beyond the float range is refused naming the step. Wall-driven
//! flows without sources (Couette, plate dragging) use the tensor grids of [`crate::polar`]
//! where the frame rule of theory §4 applies.
//!
//! Where `sigma F_net` vanishes the drift is undefined: `d = 0` there and the spot
//! equation is pure diffusion; the count is reported ([`DriftField::undefined`](crate::drift::DriftField::undefined)).
//! Lengths are in grain diameters `d`, stresses in `f_g d`, body force in `f_g`.

#[cfg(test)]
mod axi_tests;
mod flow;
mod labels;
#[cfg(test)]
mod tests;
mod transient_run;

pub use crate::mesh::{BoundaryKind, WallMotion};
pub use flow::{domain_drift, solve_flow, FlowParams, FlowSolution, Timings};
pub use labels::{Boundary, ConvolutionField, CutFace, Domain, Side};
pub use transient_run::{run_transient, TransientRun};
