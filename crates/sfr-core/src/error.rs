//! Errors returned by every fallible entry point of the core.
//!
//! Nothing in this crate panics on bad input: each public function validates its
//! arguments first and returns an [`SfrError`] that names the offending parameter and
//! the allowed range, so that the bindings can raise a clear Python exception.

use rayon::prelude::*;
use std::fmt;

/// Everything that can go wrong in the core.
#[derive(Debug, Clone, PartialEq)]
pub enum SfrError {
    /// A parameter is out of its allowed range (or not finite).
    InvalidParameter {
        /// Parameter name as the user spells it (e.g. `phi`, `spot_size`).
        name: &'static str,
        /// The value received, formatted.
        value: String,
        /// The allowed range, in words.
        allowed: String,
    },
    /// Array arguments with inconsistent shapes.
    Shape(String),
    /// The spot equation has no unique solution (no sink, disconnected domain, ...).
    Singular(String),
    /// A solver failed to reach its tolerance, or produced non-finite numbers.
    Solver(String),
    /// The computation was cancelled (see [`crate::cancel`]).
    Interrupted,
}

impl SfrError {
    /// Shorthand for [`SfrError::InvalidParameter`].
    pub fn invalid(name: &'static str, value: impl fmt::Display, allowed: impl Into<String>) -> Self {
        SfrError::InvalidParameter { name, value: value.to_string(), allowed: allowed.into() }
    }
}

impl fmt::Display for SfrError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SfrError::InvalidParameter { name, value, allowed } => {
                write!(f, "invalid {name} = {value}: allowed {allowed}")
            }
            SfrError::Shape(s) => write!(f, "inconsistent shapes: {s}"),
            SfrError::Singular(s) => write!(f, "singular spot equation: {s}"),
            SfrError::Solver(s) => write!(f, "solver failure: {s}"),
            SfrError::Interrupted => write!(f, "interrupted"),
        }
    }
}

impl std::error::Error for SfrError {}

/// Result alias used throughout the crate.
pub type Result<T> = std::result::Result<T, SfrError>;

/// A number as a user would write it: shortest round-trip form, exponent for tiny
/// and huge magnitudes (`1e-300`, not three hundred zeros).
pub fn fmt_f64(x: f64) -> String {
    format!("{x:?}")
}

/// `Ok(x)` if `x` is finite, else an [`SfrError::InvalidParameter`].
pub fn finite(name: &'static str, x: f64) -> Result<f64> {
    if x.is_finite() {
        Ok(x)
    } else {
        Err(SfrError::invalid(name, fmt_f64(x), "a finite number"))
    }
}

/// `Ok(x)` if `x` is finite and `> 0`.
pub fn positive(name: &'static str, x: f64) -> Result<f64> {
    if x.is_finite() && x > 0.0 {
        Ok(x)
    } else {
        Err(SfrError::invalid(name, fmt_f64(x), "a finite number > 0"))
    }
}

/// Validates a friction angle in degrees, returns it in radians.
pub fn friction_angle(name: &'static str, deg: f64) -> Result<f64> {
    if deg.is_finite() && deg > 0.0 && deg < 90.0 {
        Ok(deg.to_radians())
    } else {
        Err(SfrError::invalid(name, fmt_f64(deg), "degrees in the open interval (0, 90)"))
    }
}

/// Every value of `a` finite, else an error naming the array.
pub fn all_finite(name: &'static str, a: &[f64]) -> Result<()> {
    // in parallel (the arrays are whole grids); the first offending index is reported
    match a.par_iter().position_first(|v| !v.is_finite()) {
        None => Ok(()),
        Some(k) => Err(SfrError::invalid(name, format!("{} at flat index {k}", a[k]), "finite values everywhere")),
    }
}
