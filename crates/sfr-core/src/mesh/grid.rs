//! Uniform Cartesian cell-centred grids.
//!
//! Lengths are in grain diameters `d`. Cell `(i, j)` (column `i` along `x`, row `j`
//! along `y`, `y` up) has its centre at `(x0 + (i + 1/2) h, y0 + (j + 1/2) h)`, and
//! fields are stored row-major with `y` slow: flat index `j * nx + i`, i.e. a numpy
//! array of shape `(ny, nx)`.

use crate::error::{positive, Result, SfrError};

/// Largest number of cells accepted (guards against absurd memory requests).
pub const MAX_CELLS: usize = 1 << 27;

/// A uniform grid of `nx * ny` square cells of side `h`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Grid {
    /// Cells along `x`.
    pub nx: usize,
    /// Cells along `y`.
    pub ny: usize,
    /// Cell size (d).
    pub h: f64,
    /// `x` of the left edge (d).
    pub x0: f64,
    /// `y` of the bottom edge (d).
    pub y0: f64,
}

impl Grid {
    /// A grid, validated: at least 2 cells each way, `h > 0`, finite origin.
    pub fn new(nx: usize, ny: usize, h: f64, x0: f64, y0: f64) -> Result<Self> {
        positive("cell", h)?;
        if nx < 2 {
            return Err(SfrError::invalid("nx", nx, "at least 2 cells"));
        }
        if ny < 2 {
            return Err(SfrError::invalid("ny", ny, "at least 2 cells"));
        }
        if nx.saturating_mul(ny) > MAX_CELLS {
            return Err(SfrError::invalid("cells", nx.saturating_mul(ny), format!("at most {MAX_CELLS} cells")));
        }
        if !x0.is_finite() || !y0.is_finite() {
            return Err(SfrError::invalid("origin", format!("({x0}, {y0})"), "finite"));
        }
        Ok(Grid { nx, ny, h, x0, y0 })
    }

    /// Number of cells.
    pub fn len(&self) -> usize {
        self.nx * self.ny
    }

    /// Always false for a validated grid.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Flat index of cell `(i, j)`.
    #[inline]
    pub fn idx(&self, i: usize, j: usize) -> usize {
        j * self.nx + i
    }

    /// `x` of the centre of column `i`.
    #[inline]
    pub fn xc(&self, i: usize) -> f64 {
        self.x0 + (i as f64 + 0.5) * self.h
    }

    /// `y` of the centre of row `j`.
    #[inline]
    pub fn yc(&self, j: usize) -> f64 {
        self.y0 + (j as f64 + 0.5) * self.h
    }

    /// Checks that a field has one value per cell.
    pub fn check_field(&self, name: &str, a: &[f64]) -> Result<()> {
        if a.len() != self.len() {
            return Err(SfrError::Shape(format!(
                "{name} has {} values, the grid has {} x {} = {} cells",
                a.len(),
                self.ny,
                self.nx,
                self.len()
            )));
        }
        Ok(())
    }
}
