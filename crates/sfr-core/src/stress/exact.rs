//! Exact and ODE limit-state stresses of the presets (theory §2, "Stress states used by the
//! presets"), evaluated at given points.
//!
//! Every function returns the Sokolovskii variables `(p, psi)`: `p` the mean stress in
//! units of `f_g d` (Couette: in units of the wall value `p_w`, there is no gravity),
//! `psi` the angle (rad) of the major principal stress from `+x`, anticlockwise, in the
//! lab frame of the state (stated per state). All states are at yield everywhere
//! (`R = p sin phi`) by construction, since `sigma = p (I + sin(phi) R(2 psi))`.
//!
//! - [`silo_at`]: wide silo, smooth walls, active state.
//! - [`HeapState`]: heap / inclined layer at the repose angle.
//! - [`CouetteState`]: annular Couette, fully rough inner wall; the implicit exact solution
//!   `r² sin(2psi*) tan(psi*)^s = const`, `p ∝ tan(psi*)^s`, solved for `psi*` by bisection
//!   on the branch where `|psi*|` decreases outward (p falls outward). The wall is
//!   singular (`dpsi*/dr` infinite), which the implicit form avoids.
//! - [`PlateDragState`]: rough plate on a deep bed, exact solution
//!   `q sin 2|psi| = q0 cos phi`, `y' = q0 [cos phi (1 - s cos 2psi)/sin 2|psi| - cos² phi]`,
//!   solved for `|psi|` in `[eps, pi/2)` by bisection (monotone in `|psi|`).
//!
//! [`fd_residual`] is the finite-difference force-balance residual of any of them.

use crate::error::{finite, friction_angle, positive, Result, SfrError};
use crate::stress::tensor::{rotate, Tensor2, Vec2};
use crate::stress::MohrCoulomb;
use std::f64::consts::{FRAC_PI_2, FRAC_PI_4};

/// Bisection iterations: enough to reach adjacent floating-point numbers on `[0, pi/2]`.
const BISECT: usize = 200;

/// Root of an increasing function `f` on `[a, b]` by bisection (`f(a) <= 0 <= f(b)`).
fn bisect(f: impl Fn(f64) -> f64, mut a: f64, mut b: f64) -> f64 {
    for _ in 0..BISECT {
        let m = 0.5 * (a + b);
        if m <= a || m >= b {
            break;
        }
        if f(m) > 0.0 {
            b = m;
        } else {
            a = m;
        }
    }
    0.5 * (a + b)
}

/// Wide silo with smooth walls and a level free surface at height `top` (d): the active
/// state `psi = pi/2`, `p = (top - y)/(1 + sin phi)` (units of `f_g d`), at height `y`.
pub fn silo_at(mat: &MohrCoulomb, top: f64, y: f64) -> Result<(f64, f64)> {
    finite("top", top)?;
    finite("y", y)?;
    Ok(((top - y) / (1.0 + mat.s()), FRAC_PI_2))
}

/// Heap / inclined layer at the repose angle `phi` (theory §2). Heap frame: `x` along the
/// surface downhill, `y` the outward normal, surface at `y = 0`, depth `zeta = -y`;
/// gravity there is `(sin phi, -cos phi)` (units of `f_g`). The lab frame is the heap
/// frame turned by `+phi`... i.e. heap axes `x^ = (cos phi, -sin phi)`,
/// `y^ = (sin phi, cos phi)` in lab coordinates.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HeapState {
    /// Material (its friction angle is the repose angle).
    pub mat: MohrCoulomb,
}

impl HeapState {
    /// From the friction angle in degrees.
    pub fn new(phi_deg: f64) -> Result<Self> {
        Ok(HeapState { mat: MohrCoulomb { phi: friction_angle("phi", phi_deg)? } })
    }
    /// Gravity in the heap frame (units of `f_g`).
    pub fn body(&self) -> (f64, f64) {
        let g = rotate(&Vec2::new(0.0, -1.0), self.mat.phi);
        (g.x, g.y)
    }
    /// `(p, psi)` in the heap frame at heap coordinates `(x, y)`, `y <= 0`:
    /// `p = -y / cos phi`, `psi = -eps`.
    pub fn at(&self, x: f64, y: f64) -> Result<(f64, f64)> {
        finite("x", x)?;
        finite("y", y)?;
        if y > 0.0 {
            return Err(SfrError::invalid("y", y, "heap-frame height <= 0 (inside the material)"));
        }
        Ok((-y / self.mat.phi.cos(), -self.mat.eps()))
    }
    /// `(p, psi)` at lab coordinates `(x, y)` (surface through the origin, descending
    /// toward `+x` at the angle `phi`); `psi` measured from the lab `+x`: `-eps - phi`.
    pub fn at_lab(&self, x: f64, y: f64) -> Result<(f64, f64)> {
        let h = rotate(&Vec2::new(x, y), self.mat.phi);
        let (p, psi) = self.at(h.x, h.y)?;
        Ok((p, psi - self.mat.phi))
    }
}

/// Annular Couette cell without gravity, fully rough inner wall of radius `r_w` (d),
/// centred at the origin. `sense = +1`: inner wall turning anticlockwise (the paper's
/// case, `sigma_r_theta > 0`, `psi*(r_w) = pi/4 + phi/2`); `-1`: clockwise, every angle
/// mirrored. `psi* = psi - theta` is the angle of the major stress from the radial
/// direction; `p` is in units of its wall value (`p(r_w) = 1`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CouetteState {
    /// Material.
    pub mat: MohrCoulomb,
    /// Inner wall radius (d).
    pub r_w: f64,
    /// `+1.0` anticlockwise, `-1.0` clockwise.
    pub sense: f64,
}

impl CouetteState {
    /// Validated constructor (`phi` in degrees, `r_w > 0` in d, `sense` = ±1).
    pub fn new(phi_deg: f64, r_w: f64, sense: f64) -> Result<Self> {
        let phi = friction_angle("phi", phi_deg)?;
        positive("r_w", r_w)?;
        if sense != 1.0 && sense != -1.0 {
            return Err(SfrError::invalid("sense", sense, "+1 (anticlockwise) or -1 (clockwise)"));
        }
        Ok(CouetteState { mat: MohrCoulomb { phi }, r_w, sense })
    }
    /// `|psi*|` at the wall: `pi/4 + phi/2`.
    pub fn psi_wall(&self) -> f64 {
        FRAC_PI_4 + 0.5 * self.mat.phi
    }
    fn g(&self, psi: f64) -> f64 {
        (2.0 * psi).sin() * psi.tan().powf(self.mat.s())
    }
    /// `(p, psi*)` at radius `r >= r_w`: `psi*` from the implicit exact solution.
    pub fn at_radius(&self, r: f64) -> Result<(f64, f64)> {
        finite("r", r)?;
        if r < self.r_w {
            return Err(SfrError::invalid("r", r, format!("a radius >= r_w = {} (in the material)", self.r_w)));
        }
        let pw = self.psi_wall();
        let target = self.g(pw) * (self.r_w / r).powi(2);
        let psi = if r == self.r_w { pw } else { bisect(|t| self.g(t) - target, 0.0, pw) };
        let p = (psi.tan() / pw.tan()).powf(self.mat.s());
        Ok((p, self.sense * psi))
    }
    /// `(p, psi)` at Cartesian `(x, y)` (lab frame, `psi` from `+x`): `psi = psi* + theta`.
    pub fn at(&self, x: f64, y: f64) -> Result<(f64, f64)> {
        finite("x", x)?;
        finite("y", y)?;
        let (p, ps) = self.at_radius(x.hypot(y))?;
        Ok((p, ps + y.atan2(x)))
    }
    /// `(sigma_rr, sigma_tt, sigma_rt)` at radius `r` (units of `p_w`).
    pub fn polar_stress(&self, r: f64) -> Result<(f64, f64, f64)> {
        let (p, ps) = self.at_radius(r)?;
        Ok(self.mat.sigma(p, ps))
    }
    /// The ODE of theory §2 integrated in `|psi*|` (regular at the wall, where `dr/dpsi* = 0`)
    /// by classical RK4 from the wall down to `psi_end` in `steps` steps:
    /// `dr/dpsi = -r (cos 2psi + s)/sin 2psi`, `d ln p/dpsi = 2 s/sin 2psi`.
    /// Returns `(r, p, |psi*|)` at every step (an independent check of the implicit form).
    pub fn integrate_ode(&self, psi_end: f64, steps: usize) -> Result<Vec<(f64, f64, f64)>> {
        let pw = self.psi_wall();
        if !(psi_end > 0.0 && psi_end < pw) {
            return Err(SfrError::invalid("psi_end", psi_end, format!("in (0, {pw}) rad")));
        }
        if steps == 0 || steps > 1 << 24 {
            return Err(SfrError::invalid("steps", steps, "an integer in [1, 2^24]"));
        }
        let s = self.mat.s();
        let f = |ps: f64, r: f64| -> (f64, f64) {
            let sn = (2.0 * ps).sin();
            (-r * ((2.0 * ps).cos() + s) / sn, 2.0 * s / sn)
        };
        let dpsi = (psi_end - pw) / steps as f64;
        let (mut ps, mut r, mut lp) = (pw, self.r_w, 0.0);
        let mut out = Vec::with_capacity(steps + 1);
        out.push((r, 1.0, ps));
        for _ in 0..steps {
            let k1 = f(ps, r);
            let k2 = f(ps + 0.5 * dpsi, r + 0.5 * dpsi * k1.0);
            let k3 = f(ps + 0.5 * dpsi, r + 0.5 * dpsi * k2.0);
            let k4 = f(ps + dpsi, r + dpsi * k3.0);
            r += dpsi / 6.0 * (k1.0 + 2.0 * k2.0 + 2.0 * k3.0 + k4.0);
            lp += dpsi / 6.0 * (k1.1 + 2.0 * k2.1 + 2.0 * k3.1 + k4.1);
            ps += dpsi;
            out.push((r, lp.exp(), ps));
        }
        Ok(out)
    }
    /// The derivative `dpsi*/dr` of the ODE (theory §2), infinite at the wall.
    pub fn dpsi_dr(&self, r: f64) -> Result<f64> {
        let (_, ps) = self.at_radius(r)?;
        let a = ps.abs();
        Ok(-self.sense * (2.0 * a).sin() / (r * ((2.0 * a).cos() + self.mat.s())))
    }
}

/// Rough plate dragged over a deep bed (theory §2). Lab frame `y` up, plate at `y = 0`,
/// depth `y' = -y`, `q = p/f_g` (d). `direction = +1`: the plate moves toward `+x`
/// (`psi(0) = -eps`); `-1`: toward `-x` (`psi(0) = +eps`). `q0` is `q` at the plate; the
/// plate's normal pressure is `q0 cos² phi`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlateDragState {
    /// Material.
    pub mat: MohrCoulomb,
    /// `q` at the plate (d), > 0.
    pub q0: f64,
    /// `+1.0` plate toward `+x`, `-1.0` toward `-x`.
    pub direction: f64,
}

impl PlateDragState {
    /// Validated constructor (`phi` degrees, `q0 > 0` in d, `direction` = ±1).
    pub fn new(phi_deg: f64, q0: f64, direction: f64) -> Result<Self> {
        let phi = friction_angle("phi", phi_deg)?;
        positive("q0", q0)?;
        if direction != 1.0 && direction != -1.0 {
            return Err(SfrError::invalid("direction", direction, "+1 (plate toward +x) or -1"));
        }
        Ok(PlateDragState { mat: MohrCoulomb { phi }, q0, direction })
    }
    /// Depth of the state with `|psi| = a` (the exact solution).
    pub fn depth_of(&self, a: f64) -> f64 {
        let (s, c) = self.mat.phi.sin_cos();
        self.q0 * (c * (1.0 - s * (2.0 * a).cos()) / (2.0 * a).sin() - c * c)
    }
    /// `(q, psi)` at depth `y' >= 0` below the plate.
    pub fn at_depth(&self, depth: f64) -> Result<(f64, f64)> {
        finite("depth", depth)?;
        if depth < 0.0 {
            return Err(SfrError::invalid("depth", depth, "a depth >= 0 below the plate (d)"));
        }
        let eps = self.mat.eps();
        let a = if depth == 0.0 { eps } else { bisect(|t| self.depth_of(t) - depth, eps, FRAC_PI_2) };
        let q = self.q0 * self.mat.phi.cos() / (2.0 * a).sin();
        Ok((q, -self.direction * a))
    }
    /// `(p, psi)` at lab `(x, y)`, `y <= 0` (units of `f_g d`).
    pub fn at(&self, x: f64, y: f64) -> Result<(f64, f64)> {
        finite("x", x)?;
        self.at_depth(-y)
    }
    /// `dq/dy'` from the ODE (theory §2), `-inf` at the plate.
    pub fn dq_ddepth(&self, depth: f64) -> Result<f64> {
        let (_, psi) = self.at_depth(depth)?;
        let c2 = (2.0 * psi).cos();
        Ok(c2 / (c2 - self.mat.s()))
    }
}

/// Central finite-difference force-balance residual of a stress state `f(x, y) -> (p, psi)`
/// at `(x, y)` with step `h` (d): `(d sxx/dx + d sxy/dy - F_x, d sxy/dx + d syy/dy - F_y)`
/// (units of `f_g`; `body` is the body force, gravity `(0, -1)`). `O(h²)`.
pub fn fd_residual(
    mat: &MohrCoulomb,
    f: &dyn Fn(f64, f64) -> Result<(f64, f64)>,
    x: f64,
    y: f64,
    h: f64,
    body: (f64, f64),
) -> Result<(f64, f64)> {
    positive("h", h)?;
    let s = |xx: f64, yy: f64| -> Result<Tensor2> {
        let (p, psi) = f(xx, yy)?;
        Ok(mat.tensor(p, psi))
    };
    let (e, w, n, so) = (s(x + h, y)?, s(x - h, y)?, s(x, y + h)?, s(x, y - h)?);
    // div sigma - F: the x-derivative of the first column plus the y-derivative of the second
    let r = (e - w).column(0) / (2.0 * h) + (n - so).column(1) / (2.0 * h) - Vec2::new(body.0, body.1);
    Ok((r.x, r.y))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn order(e1: f64, e2: f64) -> f64 {
        (e1 / e2).log2()
    }

    #[test]
    fn couette_torque_and_equilibrium() {
        for phi in [20.0, 30.0, 45.0] {
            for sense in [1.0, -1.0] {
                let st = CouetteState::new(phi, 15.0, sense).unwrap();
                let (_, _, t0) = st.polar_stress(15.0).unwrap();
                for k in 0..200 {
                    let r = 15.0 + 0.001 * (k as f64).powi(2);
                    let (_, _, t) = st.polar_stress(r).unwrap();
                    assert!(((t * r * r) / (t0 * 225.0) - 1.0).abs() < 1e-12, "phi {phi} r {r}");
                    assert!(t * sense > 0.0);
                }
                // ODE: psi* from the implicit solution satisfies dpsi*/dr (away from the wall).
                let r = 18.0;
                let dh = 1e-4;
                let num = (st.at_radius(r + dh).unwrap().1 - st.at_radius(r - dh).unwrap().1) / (2.0 * dh);
                assert!((num / st.dpsi_dr(r).unwrap() - 1.0).abs() < 1e-6);
                // p falls outward
                assert!(st.at_radius(20.0).unwrap().0 < st.at_radius(16.0).unwrap().0);
                // residual -> 0 as O(h²)
                let f = |x: f64, y: f64| st.at(x, y);
                let res = |h: f64| {
                    let (a, b) = fd_residual(&st.mat, &f, 12.0, 11.0, h, (0.0, 0.0)).unwrap();
                    a.hypot(b)
                };
                let o = order(res(0.1), res(0.05));
                assert!((o - 2.0).abs() < 0.1, "order {o}");
            }
        }
    }

    #[test]
    fn couette_ode_in_psi_matches_implicit_fourth_order() {
        let st = CouetteState::new(30.0, 20.0, 1.0).unwrap();
        let err = |n: usize| {
            let path = st.integrate_ode(0.3, n).unwrap();
            path.iter()
                .map(|&(r, p, ps)| {
                    let (pe, pse) = st.at_radius(r).unwrap();
                    (pse - ps).abs().max((pe - p).abs())
                })
                .fold(0.0f64, f64::max)
        };
        let (e1, e2) = (err(50), err(100));
        assert!(e2 < 1e-7, "{e2}");
        let o = order(e1, e2);
        assert!((o - 4.0).abs() < 0.3, "order {o}");
        assert!(st.integrate_ode(2.0, 10).is_err());
    }

    #[test]
    fn plate_drag_exact() {
        let st = PlateDragState::new(30.0, 10.0, 1.0).unwrap();
        let (s, c) = st.mat.phi.sin_cos();
        let mu = st.mat.mu();
        for k in 0..100 {
            let y = 0.37 * k as f64;
            let (q, psi) = st.at_depth(y).unwrap();
            let (_, syy, sxy) = st.mat.sigma(q, psi);
            // constant shear stress, vertical balance, limit state on horizontal planes
            assert!((sxy.abs() - 10.0 * s * c).abs() < 1e-10);
            assert!((syy - (10.0 * c * c + y)).abs() < 1e-9 * (1.0 + y));
            assert!((sxy.abs() - mu * syy + mu * y).abs() < 1e-9 * (1.0 + y));
        }
        let f = |x: f64, y: f64| st.at(x, y);
        let res = |h: f64| {
            let (a, b) = fd_residual(&st.mat, &f, 0.0, -2.0, h, (0.0, -1.0)).unwrap();
            a.hypot(b)
        };
        // sigma_xy is constant and sigma_yy linear in depth: central differences are exact,
        // the residual is round-off at every step (sigma_xx varies but has no x-derivative).
        for h in [0.2, 0.1, 0.05] {
            assert!(res(h) < 1e-9, "h {h}: {}", res(h));
        }
        // ODE dq/dy' matches the exact q
        let dh = 1e-5;
        let num = (st.at_depth(3.0 + dh).unwrap().0 - st.at_depth(3.0 - dh).unwrap().0) / (2.0 * dh);
        assert!((num / st.dq_ddepth(3.0).unwrap() - 1.0).abs() < 1e-6);
    }

    #[test]
    fn heap_equilibrium_exact() {
        let st = HeapState::new(30.0).unwrap();
        let f = |x: f64, y: f64| st.at(x, y);
        let (a, b) = fd_residual(&st.mat, &f, 1.0, -3.0, 0.1, st.body()).unwrap();
        assert!(a.abs() < 1e-12 && b.abs() < 1e-12);
        let fl = |x: f64, y: f64| st.at_lab(x, y);
        let (a, b) = fd_residual(&st.mat, &fl, 1.0, -5.0, 0.1, (0.0, -1.0)).unwrap();
        assert!(a.abs() < 1e-12 && b.abs() < 1e-12);
    }

    #[test]
    fn bad_input_is_error() {
        assert!(CouetteState::new(30.0, 10.0, 1.0).unwrap().at_radius(5.0).is_err());
        assert!(CouetteState::new(95.0, 10.0, 1.0).is_err());
        assert!(PlateDragState::new(30.0, -1.0, 1.0).is_err());
        assert!(PlateDragState::new(30.0, 1.0, 1.0).unwrap().at_depth(f64::NAN).is_err());
    }
}
