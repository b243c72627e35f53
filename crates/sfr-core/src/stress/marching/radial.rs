//! Radial (Jenike) stress field of a wedge hopper: `p = f_g r q(theta)`,
//! `psi = psi(theta)`, apex at the origin, material above it.
//!
//! ## Derivation (spec frame)
//! Position `(x, y) = r (cos w, sin w)` with `w = pi/2 + theta`, `theta` the polar angle
//! from the upward vertical, anticlockwise (the paper's convention; `theta > 0` is the
//! left half, `x < 0`). For `f = r g(w)`: `df/dx = g cos w - g' sin w`,
//! `df/dy = g sin w + g' cos w`. With `sigma = r q (I + s R(2 psi))`, writing
//! `S = sin(2psi - w)`, `C = cos(2psi - w)`, the Cartesian equilibrium
//! (`d sxx/dx + d sxy/dy = 0`, `d sxy/dx + d syy/dy = -1`) becomes the linear system in
//! `(q', psi')` (derivatives in `w`, = in `theta`):
//!
//! `(-sin w + s S) q' + 2 q s C psi' = -q (cos w + s C)`
//! `( cos w - s C) q' + 2 q s S psi' = -1 - q (sin w + s S)`
//!
//! with determinant `2 q s (s - cos 2(psi - w))`: singular where a slip line is radial.
//! Symmetry on the centreline: `psi(0) = pi/2` (active: major stress vertical) or `0`
//! (passive: Jenike's converging-flow field), `q(0) = q0` unknown; wall condition at
//! `theta_w`: `psi = boundary_psi(alpha = theta_w, +phi_w, branch)` (left wall, inward
//! normal at `theta_w` from `+x`, wall dragging the material up toward the top). RK4 in
//! `theta` and bisection on `q0`. The right half is the mirror: `q(-theta) = q(theta)`,
//! `psi(-theta) = pi - psi(theta)`.

use crate::error::{finite, friction_angle, Result, SfrError};
use crate::stress::characteristics::{boundary_psi, unwrap_pi, Branch};
use crate::stress::tensor::{solve2, Tensor2, Vec2};
use crate::stress::MohrCoulomb;
use std::f64::consts::FRAC_PI_2;

/// RK4 steps across the half-wedge.
const STEPS: usize = 4096;

/// Radial stress field of a wedge hopper (see the module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct RadialField {
    /// Material.
    pub mat: MohrCoulomb,
    /// Wall friction angle (rad).
    pub phi_w: f64,
    /// Wall half-angle from the vertical (rad).
    pub theta_w: f64,
    /// Branch (centreline `psi = pi/2` active, `0` passive).
    pub branch: Branch,
    /// Polar angles from the vertical (rad), `0 ..= theta_w`, uniform.
    pub theta: Vec<f64>,
    /// `q = p / (f_g r)` (dimensionless) at `theta`.
    pub q: Vec<f64>,
    /// `psi` (rad from `+x`) at `theta`.
    pub psi: Vec<f64>,
}

/// `(q', psi')` of the radial ODE at `w = pi/2 + theta`.
fn rhs(s: f64, w: f64, q: f64, psi: f64) -> Option<(f64, f64)> {
    let (sn, cs) = (2.0 * psi - w).sin_cos();
    let (sw, cw) = w.sin_cos();
    let (a11, a12, b1) = (-sw + s * sn, 2.0 * q * s * cs, -q * (cw + s * cs));
    let (a21, a22, b2) = (cw - s * cs, 2.0 * q * s * sn, -1.0 - q * (sw + s * sn));
    // det = 2 q s (s - cos 2(psi - w)): refuse the neighbourhood of a radial slip line.
    let x = solve2(&Tensor2::new(a11, a12, a21, a22), &Vec2::new(b1, b2), 1e-3 * 2.0 * q.abs() * s)?;
    Some((x.x, x.y))
}

/// Integrates from the centreline with `q(0) = q0`; `None` if the ODE turns singular.
fn shoot(s: f64, theta_w: f64, psi_c: f64, q0: f64) -> Option<(Vec<f64>, Vec<f64>)> {
    let dt = theta_w / STEPS as f64;
    let (mut q, mut psi) = (q0, psi_c);
    let (mut qs, mut ps) = (vec![q], vec![psi]);
    let side = |w: f64, psi: f64| (s - (2.0 * (psi - w)).cos()).signum();
    let start = side(FRAC_PI_2, psi);
    for k in 0..STEPS {
        let w = FRAC_PI_2 + k as f64 * dt;
        let k1 = rhs(s, w, q, psi)?;
        let k2 = rhs(s, w + 0.5 * dt, q + 0.5 * dt * k1.0, psi + 0.5 * dt * k1.1)?;
        let k3 = rhs(s, w + 0.5 * dt, q + 0.5 * dt * k2.0, psi + 0.5 * dt * k2.1)?;
        let k4 = rhs(s, w + dt, q + dt * k3.0, psi + dt * k3.1)?;
        q += dt / 6.0 * (k1.0 + 2.0 * k2.0 + 2.0 * k3.0 + k4.0);
        psi += dt / 6.0 * (k1.1 + 2.0 * k2.1 + 2.0 * k3.1 + k4.1);
        if !(q.is_finite() && q > 0.0 && psi.is_finite()) || side(w + dt, psi) != start {
            return None;
        }
        qs.push(q);
        ps.push(psi);
    }
    Some((qs, ps))
}

/// Radial stress field of a wedge hopper of half-angle `theta_w_deg` (from the
/// vertical, (0, 90)), internal friction `phi_deg`, wall friction `phi_w_deg`
/// (`[0, phi]`), on `branch` ([`Branch::Active`]: major stress vertical on the centreline,
/// the field the active depth march approaches; [`Branch::Passive`]: Jenike's field of
/// converging flow). Shooting on `q0` over `[1e-6, 1e6]`; [`SfrError::Solver`] if no
/// `q0` meets the wall condition (the ODE turns singular or the wall `psi` is out of
/// reach).
pub fn radial_hopper_field(phi_deg: f64, phi_w_deg: f64, theta_w_deg: f64, branch: Branch) -> Result<RadialField> {
    let mat = MohrCoulomb::from_degrees(phi_deg)?;
    let phi_w = super::wall_angle(phi_w_deg, mat.phi)?;
    let theta_w = friction_angle("theta_w", theta_w_deg)?;
    let s = mat.s();
    let psi_c = match branch {
        Branch::Active => FRAC_PI_2,
        Branch::Passive => 0.0,
    };
    let (pw, _) = boundary_psi(&mat, theta_w, phi_w, branch)?;
    let psi_wall = unwrap_pi(pw, psi_c);
    let miss = |q0: f64| shoot(s, theta_w, psi_c, q0).map(|(_, p)| p[STEPS] - psi_wall);
    // Scan q0 on a log grid for a sign change of the wall mismatch.
    let grid: Vec<f64> = (0..=240).map(|k| 10f64.powf(-6.0 + k as f64 * 0.05)).collect();
    let vals: Vec<Option<f64>> = grid.iter().map(|&q| miss(q)).collect();
    let mut bracket = None;
    for k in 0..grid.len() - 1 {
        if let (Some(a), Some(b)) = (vals[k], vals[k + 1]) {
            if a == 0.0 || a * b < 0.0 {
                bracket = Some((grid[k], grid[k + 1], a));
                break;
            }
        }
    }
    let (mut lo, mut hi, mut flo) = bracket.ok_or_else(|| {
        SfrError::Solver(format!(
            "radial hopper field: no centreline q0 in [1e-6, 1e6] meets the wall psi = {:.4} deg \
             (phi = {phi_deg}, phi_w = {phi_w_deg}, theta_w = {theta_w_deg} deg, {branch:?})",
            psi_wall.to_degrees()
        ))
    })?;
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        match miss(mid) {
            Some(f) if f * flo > 0.0 => {
                lo = mid;
                flo = f;
            }
            Some(_) => hi = mid,
            None => break,
        }
    }
    let q0 = 0.5 * (lo + hi);
    let (q, psi) = shoot(s, theta_w, psi_c, q0)
        .ok_or_else(|| SfrError::Solver("radial hopper field: final shot failed".into()))?;
    let theta = (0..=STEPS).map(|k| theta_w * k as f64 / STEPS as f64).collect();
    Ok(RadialField { mat, phi_w, theta_w, branch, theta, q, psi })
}

impl RadialField {
    /// `(q, psi)` at polar angle `theta` (rad from the upward vertical, anticlockwise,
    /// `|theta| <= theta_w`), linear interpolation, mirrored for `theta < 0`.
    pub fn at_angle(&self, theta: f64) -> Result<(f64, f64)> {
        finite("theta", theta)?;
        let a = theta.abs();
        if a > self.theta_w * (1.0 + 1e-12) {
            return Err(SfrError::invalid(
                "theta",
                theta.to_degrees(),
                format!("degrees within the wedge, |theta| <= {}", self.theta_w.to_degrees()),
            ));
        }
        let f = (a / self.theta_w * STEPS as f64).min(STEPS as f64);
        let k = (f.floor() as usize).min(STEPS - 1);
        let t = f - k as f64;
        let q = (1.0 - t) * self.q[k] + t * self.q[k + 1];
        let psi = (1.0 - t) * self.psi[k] + t * self.psi[k + 1];
        Ok((q, if theta < 0.0 { std::f64::consts::PI - psi } else { psi }))
    }

    /// `(p, psi)` at `(x, y)` (d, apex at the origin, `y > 0`): `p = r q(theta)` in units
    /// of `f_g d`, `theta = atan2(-x, y)`.
    pub fn at(&self, x: f64, y: f64) -> Result<(f64, f64)> {
        finite("x", x)?;
        finite("y", y)?;
        let (q, psi) = self.at_angle((-x).atan2(y))?;
        Ok((x.hypot(y) * q, psi))
    }

    /// Centreline `q0 = p / (f_g r)` at `theta = 0`.
    pub fn q0(&self) -> f64 {
        self.q[0]
    }
}
