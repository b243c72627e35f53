//! The meshes the finite-volume core runs on, and the one boundary vocabulary: uniform
//! Cartesian grids with masks and labels ([`Grid`]), orthogonal tensor grids with a metric
//! ([`TensorGrid`]: polar annulus or sector, planar periodic or walled), and the boundary
//! kinds every stage reads ([`BoundaryKind`], with its per-face view [`FaceBc`]).

mod boundary;
mod grid;
mod tensor;

pub(crate) use boundary::WalkerRule;
pub use boundary::{BoundaryKind, FaceBc, WallMotion};
pub use grid::*;
pub use tensor::*;
