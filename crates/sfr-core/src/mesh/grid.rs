//! Uniform cell-centred grids of square cells, planar or axisymmetric.
//!
//! Lengths are in grain diameters `d`. Cell `(i, j)` (column `i` along `x`, row `j`
//! along `y`, `y` up) has its centre at `(x0 + (i + 1/2) h, y0 + (j + 1/2) h)`, and
//! fields are stored row-major with `y` slow: flat index `j * nx + i`, i.e. a numpy
//! array of shape `(ny, nx)`.
//!
//! The [`Frame`] says what a cell is. Planar: a square of side `h` (per unit depth).
//! Axisymmetric: `x = r >= 0` is the distance from the axis and `y = z`, and a cell is
//! the ring swept by the square about the axis, per radian of azimuth (theory §9): volume
//! `r_c h²`, a vertical (radial) face at `r_f` has area `r_f h`, a horizontal (axial) face
//! `r_c h`. The face at `r = 0` has zero area. Distances between centres are `h` in both
//! frames; only areas and volumes carry the weight `w(r) = r`.

use crate::error::{positive, Result, SfrError};

/// Largest number of cells accepted (guards against absurd memory requests).
pub const MAX_CELLS: usize = 1 << 27;

/// What a cell of a [`Grid`] is: a planar square, or the ring it sweeps about the axis
/// `x = 0` (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Hash)]
pub enum Frame {
    /// Plane strain: cells are squares per unit depth (weight 1).
    #[default]
    Planar,
    /// Axisymmetric `(r, z) = (x, y)`, `x0 >= 0`: cells are rings per radian (weight `r`).
    Axisymmetric,
}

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
    /// Planar or axisymmetric.
    pub frame: Frame,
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
        Ok(Grid { nx, ny, h, x0, y0, frame: Frame::Planar })
    }

    /// An axisymmetric grid: `x = r` from `r0 >= 0` (0: the axis is the left edge),
    /// `y = z` from `z0`, validated as [`Grid::new`].
    pub fn axisymmetric(nr: usize, nz: usize, h: f64, r0: f64, z0: f64) -> Result<Self> {
        let g = Grid::new(nr, nz, h, r0, z0)?;
        if r0 < 0.0 {
            return Err(SfrError::invalid("r0", r0, ">= 0 (the axis is r = 0)"));
        }
        Ok(Grid { frame: Frame::Axisymmetric, ..g })
    }

    /// Whether cells are rings about the axis.
    #[inline]
    pub fn is_axisymmetric(&self) -> bool {
        self.frame == Frame::Axisymmetric
    }

    /// Weight `w(x)` of areas and volumes: 1 (planar) or `x = r` (axisymmetric).
    #[inline]
    pub fn weight(&self, x: f64) -> f64 {
        match self.frame {
            Frame::Planar => 1.0,
            Frame::Axisymmetric => x,
        }
    }

    /// `x` of the vertical face `i` (`0..=nx`, face `i` left of column `i`).
    #[inline]
    pub fn xf(&self, i: usize) -> f64 {
        self.x0 + i as f64 * self.h
    }

    /// Area of the vertical face `i` (`0..=nx`): `h w(x_f)` (0 on the axis).
    #[inline]
    pub fn x_face_area(&self, i: usize) -> f64 {
        self.h * self.weight(self.xf(i))
    }

    /// Area of a horizontal face above or below column `i`: `h w(x_c)`.
    #[inline]
    pub fn y_face_area(&self, i: usize) -> f64 {
        self.h * self.weight(self.xc(i))
    }

    /// Volume of a cell of column `i`: `h² w(x_c)`.
    #[inline]
    pub fn cell_volume(&self, i: usize) -> f64 {
        self.h * self.h * self.weight(self.xc(i))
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
