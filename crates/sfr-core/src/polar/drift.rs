//! The drift on a tensor grid ([`Drift2d`]).

use super::*;

/// Drift field on a tensor grid, physical components `(e_s, e_t)` (unit or zero vectors).
#[derive(Debug, Clone, PartialEq)]
pub struct Drift2d {
    /// Normal component per cell.
    pub ds: Vec<f64>,
    /// Tangential component per cell.
    pub dt: Vec<f64>,
    /// Optional exact normal component on every `s`-face, `(ns + 1) * nt`, flat
    /// `i * nt + j` (face `i` below row `i`): used instead of the mean of the two cells
    /// (interior faces) or the cell value (boundary faces). Lets the solver reproduce
    /// the 1D reductions of [`crate::oned`] exactly, whose face drift is exact.
    pub face_ds: Option<Vec<f64>>,
    /// Optional exact tangential component at the two `s`-walls (`nt` each, lower and
    /// upper), for the wall velocity; default: linear extrapolation from two cells.
    pub wall_dt: Option<(Vec<f64>, Vec<f64>)>,
}

impl Drift2d {
    /// Cell drifts only.
    pub fn cells(ds: Vec<f64>, dt: Vec<f64>) -> Self {
        Drift2d { ds, dt, face_ds: None, wall_dt: None }
    }

    pub(super) fn check(&self, g: &TensorGrid) -> Result<()> {
        g.check_field("drift s", &self.ds)?;
        g.check_field("drift t", &self.dt)?;
        all_finite("drift s", &self.ds)?;
        all_finite("drift t", &self.dt)?;
        if let Some(f) = &self.face_ds {
            if f.len() != (g.ns + 1) * g.nt {
                return Err(SfrError::Shape(format!("face_ds has {} values, expected {}", f.len(), (g.ns + 1) * g.nt)));
            }
            all_finite("face_ds", f)?;
        }
        if let Some((a, b)) = &self.wall_dt {
            if a.len() != g.nt || b.len() != g.nt {
                return Err(SfrError::Shape(format!(
                    "wall_dt has {} and {} values, expected {}",
                    a.len(),
                    b.len(),
                    g.nt
                )));
            }
            all_finite("wall_dt", a)?;
            all_finite("wall_dt", b)?;
        }
        Ok(())
    }

    /// Normal drift on `s`-face `i` of column `j` (direction `+s`).
    pub(super) fn on_s_face(&self, g: &TensorGrid, i: usize, j: usize) -> f64 {
        if let Some(f) = &self.face_ds {
            return f[i * g.nt + j];
        }
        if i == 0 {
            self.ds[g.idx(0, j)]
        } else if i == g.ns {
            self.ds[g.idx(g.ns - 1, j)]
        } else {
            0.5 * (self.ds[g.idx(i - 1, j)] + self.ds[g.idx(i, j)])
        }
    }
}
