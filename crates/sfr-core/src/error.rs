//! Errors returned by every fallible entry point of the core.
//!
//! Nothing in this crate panics on bad input: each public function validates its
//! arguments first and returns an [`SfrError`] that names the offending parameter and
//! the allowed range, so that the bindings can raise a clear Python exception.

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
        let text = match self {
            SfrError::InvalidParameter { name, value, allowed } => {
                format!("invalid {name} = {value}: allowed {allowed}")
            }
            SfrError::Shape(s) => format!("inconsistent shapes: {s}"),
            SfrError::Singular(s) => format!("singular spot equation: {s}"),
            SfrError::Solver(s) => format!("solver failure: {s}"),
            SfrError::Interrupted => "interrupted".to_string(),
        };
        f.write_str(&short_numbers(&text))
    }
}

/// Rewrites the numbers of a message that `{}` of an `f64` spelled out in full (`1e300`
/// as 301 digits, `1e-300` as 300 zeros) in the shortest round-trip form of
/// [`fmt_f64`]. A run of more than 21 characters of digits (and one point) cannot be
/// an integer of the core (`u64::MAX` has 20 digits), nor a shortest `f64` (at most 17
/// significant digits and, without an exponent, 21 characters: `{}` switches to none),
/// so it is an `f64` written out by `Display`; the rewrite is exact (it parses back to
/// the same `f64`). One place for every message, however it was formatted.
pub fn short_numbers(text: &str) -> String {
    let b = text.as_bytes();
    let mut out = String::with_capacity(text.len());
    let (mut i, mut copied) = (0, 0);
    while i < b.len() {
        if !b[i].is_ascii_digit() || (i > 0 && (b[i - 1].is_ascii_digit() || b[i - 1] == b'.')) {
            i += 1;
            continue;
        }
        let start = i;
        let mut point = false;
        while i < b.len()
            && (b[i].is_ascii_digit() || (b[i] == b'.' && !point && b.get(i + 1).is_some_and(u8::is_ascii_digit)))
        {
            point |= b[i] == b'.';
            i += 1;
        }
        if i - start > 21 {
            if let Ok(x) = text[start..i].parse::<f64>() {
                out.push_str(&text[copied..start]);
                out.push_str(&fmt_f64(x));
                copied = i;
            }
        }
    }
    out.push_str(&text[copied..]);
    out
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
    match crate::par::first_index(a, |v| !v.is_finite()) {
        None => Ok(()),
        Some(k) => Err(SfrError::invalid(name, format!("{} at flat index {k}", a[k]), "finite values everywhere")),
    }
}

#[cfg(test)]
mod short_number_tests {
    use super::*;

    #[test]
    fn huge_and_tiny_values_are_short() {
        let e = SfrError::invalid("width", 1e300, format!("at most {} d", 1e200));
        assert_eq!(e.to_string(), "invalid width = 1e300: allowed at most 1e200 d");
        let e = SfrError::invalid("cell", -5e-324, "> 0");
        assert_eq!(e.to_string(), "invalid cell = -5e-324: allowed > 0");
        let e = SfrError::Solver(format!("residual {} at ({}, 2.5)", f64::MAX, 1.0e-7));
        assert_eq!(e.to_string(), "solver failure: residual 1.7976931348623157e308 at (0.0000001, 2.5)");
        // integers of the core and ordinary numbers are kept as they are
        let e = SfrError::invalid("cells", usize::MAX, format!("at most {} or {}", 0.1 + 0.2, 1e20));
        assert_eq!(
            e.to_string(),
            "invalid cells = 18446744073709551615: allowed at most 0.30000000000000004 or 100000000000000000000"
        );
    }
}
