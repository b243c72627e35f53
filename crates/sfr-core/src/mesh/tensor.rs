//! Orthogonal tensor grids with a metric (polar annulus or sector, planar periodic or
//! walled): the mesh of [`crate::polar`], whose module docs give coordinates and index order.

use crate::error::{positive, Result, SfrError};
use std::f64::consts::TAU;

/// Metric of a tensor grid.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Metric {
    /// `s = r`, `t = theta` (rad), `g(s) = r`.
    Polar,
    /// `s = y`, `t = x`, `g = 1`.
    Planar,
}

/// A 2D orthogonal tensor grid (see the module docs for coordinates and index order).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TensorGrid {
    /// Polar or planar.
    pub metric: Metric,
    /// Cells along `s`.
    pub ns: usize,
    /// Cells along `t`.
    pub nt: usize,
    /// Lower `s` edge (polar: inner radius, d).
    pub s_lo: f64,
    /// Upper `s` edge (d).
    pub s_hi: f64,
    /// Lower `t` edge (rad or d).
    pub t_lo: f64,
    /// Upper `t` edge (rad or d).
    pub t_hi: f64,
    /// `true`: `t` periodic with period `t_hi - t_lo`; `false`: `t`-walls at both ends.
    pub periodic: bool,
}

impl TensorGrid {
    pub(crate) fn new(
        metric: Metric,
        ns: usize,
        nt: usize,
        s: (f64, f64),
        t: (f64, f64),
        periodic: bool,
    ) -> Result<Self> {
        for (name, v) in [("s_lo", s.0), ("s_hi", s.1), ("t_lo", t.0), ("t_hi", t.1)] {
            crate::error::finite(name, v)?;
        }
        if s.1 <= s.0 {
            return Err(SfrError::invalid("s_hi", s.1, format!("> s_lo = {}", s.0)));
        }
        if t.1 <= t.0 {
            return Err(SfrError::invalid("t_hi", t.1, format!("> t_lo = {}", t.0)));
        }
        if ns < 2 {
            return Err(SfrError::invalid("ns", ns, "at least 2 cells"));
        }
        let nt_min = if periodic { 3 } else { 2 };
        if nt < nt_min {
            return Err(SfrError::invalid("nt", nt, format!("at least {nt_min} cells")));
        }
        if ns.saturating_mul(nt) > crate::mesh::MAX_CELLS {
            return Err(SfrError::invalid(
                "cells",
                ns.saturating_mul(nt),
                format!("at most {} cells", crate::mesh::MAX_CELLS),
            ));
        }
        Ok(TensorGrid { metric, ns, nt, s_lo: s.0, s_hi: s.1, t_lo: t.0, t_hi: t.1, periodic })
    }

    /// Full annulus `r_in <= r <= r_out` (d), `theta` periodic over `[0, 2 pi)`.
    pub fn annulus(r_in: f64, r_out: f64, nr: usize, ntheta: usize) -> Result<Self> {
        positive("r_in", r_in)?;
        Self::new(Metric::Polar, nr, ntheta, (r_in, r_out), (0.0, TAU), true)
    }

    /// Annular sector `r_in <= r <= r_out`, `theta0 <= theta <= theta1` (rad) with radial
    /// walls at both angles; `0 < theta1 - theta0 < 2 pi`.
    pub fn sector(r_in: f64, r_out: f64, theta0: f64, theta1: f64, nr: usize, ntheta: usize) -> Result<Self> {
        positive("r_in", r_in)?;
        if !(theta1 - theta0 < TAU) {
            return Err(SfrError::invalid("theta1", theta1, format!("< theta0 + 2 pi = {}", theta0 + TAU)));
        }
        Self::new(Metric::Polar, nr, ntheta, (r_in, r_out), (theta0, theta1), false)
    }

    /// Planar `y_lo <= y <= y_hi`, `x_lo <= x <= x_hi` (d), periodic in `x` or with
    /// side walls.
    pub fn planar(y_lo: f64, y_hi: f64, x_lo: f64, x_hi: f64, ny: usize, nx: usize, periodic: bool) -> Result<Self> {
        Self::new(Metric::Planar, ny, nx, (y_lo, y_hi), (x_lo, x_hi), periodic)
    }

    /// Number of cells.
    pub fn len(&self) -> usize {
        self.ns * self.nt
    }

    /// Always false for a validated grid.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Flat index of cell `(i, j)`: `i * nt + j`.
    #[inline]
    pub fn idx(&self, i: usize, j: usize) -> usize {
        i * self.nt + j
    }

    /// Cell size along `s` (d).
    pub fn hs(&self) -> f64 {
        (self.s_hi - self.s_lo) / self.ns as f64
    }

    /// Cell size along `t` (rad or d).
    pub fn ht(&self) -> f64 {
        (self.t_hi - self.t_lo) / self.nt as f64
    }

    /// Centre `s` of row `i`.
    pub fn sc(&self, i: usize) -> f64 {
        self.s_lo + (i as f64 + 0.5) * self.hs()
    }

    /// `s` of face `i` (`0..=ns`, face `i` below row `i`).
    pub fn sf(&self, i: usize) -> f64 {
        self.s_lo + i as f64 * self.hs()
    }

    /// Centre `t` of column `j`.
    pub fn tc(&self, j: usize) -> f64 {
        self.t_lo + (j as f64 + 0.5) * self.ht()
    }

    /// Metric `g(s)`: `r` (polar) or 1 (planar).
    #[inline]
    pub fn g(&self, s: f64) -> f64 {
        match self.metric {
            Metric::Polar => s,
            Metric::Planar => 1.0,
        }
    }

    /// Cell volume (area, d²) of row `i`.
    pub fn volume(&self, i: usize) -> f64 {
        self.g(self.sc(i)) * self.hs() * self.ht()
    }

    /// Cartesian unit vectors `(e_s, e_t)` at column `j` (polar: at the cell's angle).
    pub fn basis(&self, j: usize) -> ((f64, f64), (f64, f64)) {
        match self.metric {
            Metric::Polar => {
                let (sn, cs) = self.tc(j).sin_cos();
                ((cs, sn), (-sn, cs))
            }
            Metric::Planar => ((0.0, 1.0), (1.0, 0.0)),
        }
    }

    /// Cartesian centre `(x, y)` of cell `(i, j)` (d).
    pub fn centre(&self, i: usize, j: usize) -> (f64, f64) {
        let (s, t) = (self.sc(i), self.tc(j));
        match self.metric {
            Metric::Polar => (s * t.cos(), s * t.sin()),
            Metric::Planar => (t, s),
        }
    }

    /// Number of `t`-faces per row: `nt` (periodic, face `j` left of column `j`, face 0
    /// between columns `nt - 1` and 0) or `nt + 1`.
    pub fn nt_faces(&self) -> usize {
        if self.periodic {
            self.nt
        } else {
            self.nt + 1
        }
    }

    /// Checks a cell field's length.
    pub fn check_field(&self, name: &str, a: &[f64]) -> Result<()> {
        if a.len() != self.len() {
            return Err(SfrError::Shape(format!(
                "{name} has {} values, the grid has {} x {} cells",
                a.len(),
                self.ns,
                self.nt
            )));
        }
        Ok(())
    }
}
