//! Presets that chain the stages for one geometry.
//!
//! - the SFR silo (theory §6.3): stress, drift, spot equation, `u*` and convolution on a
//!   rectangular grid ([`SiloParams`], [`solve_silo`]);
//! - the rough-walled silo and the wedge hopper's geometry ([`RoughSiloGeometry`],
//!   [`HopperGeometry`]; their domains and stress sources are declared in Python);
//! - [`stress_fields`] — slip-line stress fields built with the method of characteristics
//!   (half space, infinite slope, retaining wall, silo, hopper, strip footing and `N_gamma`).

mod silo;
pub mod stress_fields;
mod vessels;

pub use silo::{silo_problem, silo_system, solve_silo, SiloParams, SiloSolution};
pub use vessels::{wall_friction, ConeGeometry, CylinderGeometry, HopperGeometry, RoughSiloGeometry};
