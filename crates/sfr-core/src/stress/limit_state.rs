//! Mohr–Coulomb limit-state stresses in the Sokolovskii variables `(p, psi)`.
//!
//! Conventions (theory §1–2): compression positive, `y` up, stresses in units of
//! `f_g d` (so `p` is a length), `psi` the angle of the major principal stress from
//! `+x`, anticlockwise, and `sigma = p (I + sin(phi) R(2 psi))` with
//! `R(a) = [[cos a, sin a], [sin a, -cos a]]`.

use crate::error::{finite, friction_angle, positive, Result};
use crate::mesh::Grid;
use crate::stress::tensor::{self, Tensor2};

/// Material at incipient yield: internal friction angle `phi` (radians).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MohrCoulomb {
    /// Internal friction angle (rad), in (0, pi/2).
    pub phi: f64,
}

impl MohrCoulomb {
    /// From a friction angle in degrees, validated to lie in (0°, 90°).
    pub fn from_degrees(phi_deg: f64) -> Result<Self> {
        Ok(MohrCoulomb { phi: friction_angle("phi", phi_deg)? })
    }
    /// `sin(phi)`.
    pub fn s(&self) -> f64 {
        self.phi.sin()
    }
    /// `mu = tan(phi)`.
    pub fn mu(&self) -> f64 {
        self.phi.tan()
    }
    /// `eps = pi/4 - phi/2`, half the angle between the slip lines and the minor stress.
    pub fn eps(&self) -> f64 {
        std::f64::consts::FRAC_PI_4 - 0.5 * self.phi
    }
    /// The limit-state stress tensor `p (I + sin(phi) R(2 psi))` of `(p, psi)`.
    #[inline]
    pub fn tensor(&self, p: f64, psi: f64) -> Tensor2 {
        tensor::limit_stress(p, self.s(), psi)
    }
    /// `(sigma_xx, sigma_yy, sigma_xy)` of the limit state `(p, psi)`.
    #[inline]
    pub fn sigma(&self, p: f64, psi: f64) -> (f64, f64, f64) {
        tensor::components(&self.tensor(p, psi))
    }
}

/// The Haar–von Kármán closure of an axisymmetric limit state (theory §9): the hoop stress
/// `sigma_theta` is principal and equal to one of the meridional principal stresses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Hash)]
pub enum HoopClosure {
    /// `sigma_theta = sigma_3 = p (1 - sin phi)`, the minor stress: the active (filling)
    /// state of a silo.
    #[default]
    Active,
    /// `sigma_theta = sigma_1 = p (1 + sin phi)`, the major stress: converging flow in a
    /// hopper (Jenike's radial field).
    Converging,
}

impl HoopClosure {
    /// The hoop stress `sigma_theta` of the limit state with mean stress `p`.
    #[inline]
    pub fn hoop_stress(self, mat: &MohrCoulomb, p: f64) -> f64 {
        match self {
            HoopClosure::Active => p * (1.0 - mat.s()),
            HoopClosure::Converging => p * (1.0 + mat.s()),
        }
    }
}

/// A stress field on a grid: `p` and `psi` per cell, flat row-major.
#[derive(Debug, Clone, PartialEq)]
pub struct StressField {
    /// Mean stress `p` (units of `f_g d`).
    pub p: Vec<f64>,
    /// Major principal stress angle `psi` (rad, from `+x`).
    pub psi: Vec<f64>,
}

/// The active state of a wide silo with smooth walls and a level free surface at
/// height `top` (theory §2): `psi = pi/2`, `p = (top - y)/(1 + sin phi)`.
pub fn active_silo(grid: &Grid, mat: &MohrCoulomb, top: f64) -> Result<StressField> {
    finite("height", top)?;
    let s = mat.s();
    let n = grid.len();
    let mut p = Vec::with_capacity(n);
    for j in 0..grid.ny {
        let pj = (top - grid.yc(j)) / (1.0 + s);
        p.extend(std::iter::repeat_n(pj, grid.nx));
    }
    Ok(StressField { p, psi: vec![std::f64::consts::FRAC_PI_2; n] })
}

/// Finite-difference force-balance residual of a gridded stress field:
/// `(d sxx/dx + d sxy/dy - F_x, d sxy/dx + d syy/dy - F_y)` at interior cells
/// (central differences, zero on the outermost ring). Units of `f_g`.
pub fn equilibrium_residual(
    grid: &Grid,
    mat: &MohrCoulomb,
    field: &StressField,
    body: (f64, f64),
) -> Result<(Vec<f64>, Vec<f64>)> {
    grid.check_field("p", &field.p)?;
    grid.check_field("psi", &field.psi)?;
    positive("cell", grid.h)?;
    let n = grid.len();
    let mut sxx = vec![0.0; n];
    let mut syy = vec![0.0; n];
    let mut sxy = vec![0.0; n];
    for k in 0..n {
        let (a, b, c) = mat.sigma(field.p[k], field.psi[k]);
        sxx[k] = a;
        syy[k] = b;
        sxy[k] = c;
    }
    let mut rx = vec![0.0; n];
    let mut ry = vec![0.0; n];
    let h2 = 2.0 * grid.h;
    for j in 1..grid.ny - 1 {
        for i in 1..grid.nx - 1 {
            let k = grid.idx(i, j);
            let (e, w, nn, s) = (k + 1, k - 1, k + grid.nx, k - grid.nx);
            rx[k] = (sxx[e] - sxx[w]) / h2 + (sxy[nn] - sxy[s]) / h2 - body.0;
            ry[k] = (sxy[e] - sxy[w]) / h2 + (syy[nn] - syy[s]) / h2 - body.1;
        }
    }
    Ok((rx, ry))
}
