//! The unconvolved velocity `u* = -L_s J` (theory §4) from the face spot fluxes.
//!
//! `u*` lives on the faces (a staggered, MAC layout), where it is exactly
//! divergence-free; cell-centred values are the mean of the two opposite faces.

use crate::mesh::Grid;
use crate::spot::FaceFluxes;
use rayon::prelude::*;

/// `u*` on the faces: `ux` on vertical faces (`ny * (nx + 1)`), `uy` on horizontal
/// faces (`(ny + 1) * nx`), same layout as [`FaceFluxes`]. Velocities are in the
/// units of the flux times `L_s` (the caller normalises: the SFR is rate independent).
#[derive(Debug, Clone, PartialEq)]
pub struct FaceVelocity {
    /// `u*_x` on vertical faces.
    pub ux: Vec<f64>,
    /// `u*_y` on horizontal faces.
    pub uy: Vec<f64>,
}

impl FaceVelocity {
    /// `u* = -L_s J`.
    pub fn from_fluxes(f: &FaceFluxes, spot_size: f64) -> Self {
        FaceVelocity {
            ux: f.jx.par_iter().map(|j| -spot_size * j).collect(),
            uy: f.jy.par_iter().map(|j| -spot_size * j).collect(),
        }
    }

    /// Multiplies every component by `a`.
    pub fn scale(&mut self, a: f64) {
        self.ux.par_iter_mut().chain(self.uy.par_iter_mut()).for_each(|v| *v *= a);
    }

    /// Cell-centred components (mean of opposite faces), each `ny * nx`.
    pub fn cell_centred(&self, g: &Grid) -> (Vec<f64>, Vec<f64>) {
        let nx = g.nx;
        let mut cx = vec![0.0; g.len()];
        let mut cy = vec![0.0; g.len()];
        // rows in parallel (the grid's cells are row-major)
        cx.par_chunks_mut(nx).zip(cy.par_chunks_mut(nx)).enumerate().for_each(|(j, (rx, ry))| {
            for i in 0..nx {
                rx[i] = 0.5 * (self.ux[j * (nx + 1) + i] + self.ux[j * (nx + 1) + i + 1]);
                ry[i] = 0.5 * (self.uy[j * nx + i] + self.uy[(j + 1) * nx + i]);
            }
        });
        (cx, cy)
    }

    /// Discrete divergence per cell: the outward volume flux (face velocities times face
    /// areas) over the cell volume, `(sum of outward face velocities) / h` in the plane,
    /// `(r_e u_e - r_w u_w + r_c (u_n - u_s)) / (r_c h)` on an axisymmetric grid
    /// (theory §9.1).
    pub fn divergence(&self, g: &Grid) -> Vec<f64> {
        let (nx, ny, h) = (g.nx, g.ny, g.h);
        let mut d = vec![0.0; g.len()];
        if g.is_axisymmetric() {
            let (ax, ay) = crate::spot::face_areas(g);
            for j in 0..ny {
                for i in 0..nx {
                    let out = ax[i + 1] * self.ux[j * (nx + 1) + i + 1] - ax[i] * self.ux[j * (nx + 1) + i]
                        + ay[i] * (self.uy[(j + 1) * nx + i] - self.uy[j * nx + i]);
                    d[g.idx(i, j)] = out / g.cell_volume(i);
                }
            }
            return d;
        }
        for j in 0..ny {
            for i in 0..nx {
                d[g.idx(i, j)] = (self.ux[j * (nx + 1) + i + 1] - self.ux[j * (nx + 1) + i]
                    + self.uy[(j + 1) * nx + i]
                    - self.uy[j * nx + i])
                    / h;
            }
        }
        d
    }

    /// Volume flux `∫ u_y dx` (planar) or `∫ u_z r dr` per radian (axisymmetric)
    /// through each horizontal face line `j = 0..=ny` (positive upward).
    pub fn section_fluxes(&self, g: &Grid) -> Vec<f64> {
        let nx = g.nx;
        if g.is_axisymmetric() {
            let (_, ay) = crate::spot::face_areas(g);
            return (0..=g.ny)
                .map(|j| self.uy[j * nx..(j + 1) * nx].iter().zip(&ay).map(|(u, a)| u * a).sum())
                .collect();
        }
        (0..=g.ny).map(|j| self.uy[j * nx..(j + 1) * nx].iter().sum::<f64>() * g.h).collect()
    }
}
