//! Bagnold rheology and the composite model (theory §7).

use super::problem::Geometry;
use crate::error::{Result, SfrError};
use crate::stress::exact::{CouetteState, PlateDragState};

/// Bagnold velocity (theory §7): `gamma_dot = beta sqrt(max(excess, 0))` integrated over
/// the shear planes from the far (fixed) end `s = s[last]` where `u = 0`. Planar:
/// `u(s) = ∫_s^gap gamma_dot`, exact for the piecewise-linear interpolant of the excess.
/// Polar (`r = r_w + s`): angular velocity `omega(r) = ∫_r^R gamma_dot/r' dr'`
/// (`gamma_dot = -r domega/dr`), `u = r omega`, second order.
pub fn bagnold(geometry: Geometry, s: &[f64], excess: &[f64], beta: f64) -> Result<Vec<f64>> {
    if !(beta.is_finite() && beta >= 0.0) {
        return Err(SfrError::invalid("beta", beta, "a finite number >= 0"));
    }
    crate::error::all_finite("s", s)?;
    if s.len() != excess.len() || s.len() < 2 {
        return Err(SfrError::Shape(format!("s has {} values, excess {}", s.len(), excess.len())));
    }
    crate::error::all_finite("excess", excess)?;
    let n = s.len();
    let mut acc = vec![0.0; n];
    for k in (0..n - 1).rev() {
        let (e0, e1) = (excess[k], excess[k + 1]);
        let ds = s[k + 1] - s[k];
        // ∫_0^1 sqrt(max(e0 + (e1 - e0) t, 0)) dt
        let seg = if (e1 - e0).abs() < 1e-14 * (e0.abs() + e1.abs() + 1e-300) {
            e0.max(0.0).sqrt()
        } else {
            (2.0 / 3.0) * (e1.max(0.0).powf(1.5) - e0.max(0.0).powf(1.5)) / (e1 - e0)
        };
        let metric = match geometry {
            Geometry::Planar => 1.0,
            Geometry::Polar { r_w } => 1.0 / (r_w + 0.5 * (s[k] + s[k + 1])),
        };
        acc[k] = acc[k + 1] + beta * seg * ds * metric;
    }
    if let Geometry::Polar { r_w } = geometry {
        for k in 0..n {
            acc[k] *= r_w + s[k];
        }
    }
    if acc.iter().any(|v| !v.is_finite()) {
        return Err(SfrError::Solver("the Bagnold profile overflowed: excess stress or beta too large".into()));
    }
    Ok(acc)
}

/// How the wall shear boost spreads in the Couette cell (theory §7).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum BoostLaw {
    /// `Delta tau (r_w/r)²` (torque balance; default).
    #[default]
    TorqueBalance,
    /// `Delta tau r_w/r` (as the paper writes).
    Linear,
}

/// Excess shear stress `sigma_rt + boost - mu sigma_rr` on the circles `r = r_w + s`
/// (units of `p_w`), with `boost = fraction * tau_w (r_w/r)^k` and the width of the
/// region where it is positive (d).
pub fn couette_excess(phi_deg: f64, r_w: f64, fraction: f64, law: BoostLaw, s: &[f64]) -> Result<(Vec<f64>, f64)> {
    let st = CouetteState::new(phi_deg, r_w, 1.0)?;
    crate::error::finite("fraction", fraction)?;
    let mu = st.mat.mu();
    let tau_w = st.polar_stress(r_w)?.2;
    let ex = |x: f64| -> Result<f64> {
        let r = r_w + x;
        let (srr, _, srt) = st.polar_stress(r)?;
        let k = match law {
            BoostLaw::TorqueBalance => 2,
            BoostLaw::Linear => 1,
        };
        Ok(srt + fraction * tau_w * (r_w / r).powi(k) - mu * srr)
    };
    let mut e = Vec::with_capacity(s.len());
    for &x in s {
        e.push(ex(x)?);
    }
    // width: bracket the sign change then bisect
    let mut width = 0.0;
    if ex(0.0)? > 0.0 {
        let mut b = 1e-3;
        while ex(b)? > 0.0 {
            b *= 2.0;
            if b > 1e6 * r_w {
                return Err(SfrError::Solver("excess stays positive".into()));
            }
        }
        let (mut a, mut bb) = (0.0, b);
        for _ in 0..200 {
            let m = 0.5 * (a + bb);
            if ex(m)? > 0.0 {
                a = m;
            } else {
                bb = m;
            }
        }
        width = 0.5 * (a + bb);
    }
    Ok((e, width))
}

/// Plate-drag excess on the horizontal planes: `sigma_xy + Delta tau - mu sigma_yy`
/// computed on the exact stress (`= Delta tau - mu y'`, units of `f_g d`).
pub fn plate_excess(phi_deg: f64, q0: f64, delta_tau: f64, s: &[f64]) -> Result<Vec<f64>> {
    let st = PlateDragState::new(phi_deg, q0, 1.0)?;
    crate::error::finite("delta_tau", delta_tau)?;
    let mu = st.mat.mu();
    s.iter()
        .map(|&y| {
            let (q, psi) = st.at_depth(y)?;
            let (_, syy, sxy) = st.mat.sigma(q, psi);
            Ok(sxy.abs() + delta_tau - mu * syy)
        })
        .collect()
}

/// Composite `u = alpha u_sfr + beta_u_bag` (theory §7), `u_sfr` normalised to 1 at the
/// moving wall (index 0), `alpha` fixed so that `u(0) = v_wall`. Error if `alpha < 0`
/// (the Bagnold part alone overshoots the wall speed).
pub fn composite(u_sfr: &[f64], u_bag: &[f64], v_wall: f64) -> Result<(f64, Vec<f64>)> {
    if u_sfr.len() != u_bag.len() || u_sfr.is_empty() {
        return Err(SfrError::Shape("u_sfr and u_bag differ in length".into()));
    }
    let s0 = u_sfr[0];
    if s0 == 0.0 {
        return Err(SfrError::Singular("u_sfr vanishes at the wall: alpha undetermined".into()));
    }
    let alpha = (v_wall - u_bag[0]) / s0;
    if alpha < 0.0 {
        return Err(SfrError::invalid("beta", u_bag[0], format!("a Bagnold wall speed <= v_wall = {v_wall}")));
    }
    Ok((alpha, u_sfr.iter().zip(u_bag).map(|(a, b)| alpha * a + b).collect()))
}
