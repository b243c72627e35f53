//! The finite-volume solve of the 1D spot equation (Thomas algorithm) and the frame fix
//! (amplitude and rigid motion).

use super::convolution::{kernel_reach, GL_ANGLE, GL_POINTS};
use super::problem::{DriftFn, Frame, Geometry, Normalisation, Problem1d, Profile1d};
use super::{MAX_CELLS_1D, MAX_CONVOLUTION_WORK};
use crate::error::{positive, Result, SfrError};
use crate::spot::flux::{face_coefficients, FluxScheme};
use crate::stress::tensor::{Tensor2, Vec2};
use crate::velocity::Kernel;

/// `(a, b)` with `J = a rho_left + b rho_right` across a face (the shared
/// [`face_coefficients`], written in this module's sign convention).
fn face_flux(scheme: FluxScheme, d: f64, h: f64, diff: f64) -> (f64, f64) {
    let (a_up, a_down) = face_coefficients(d, diff, h, scheme);
    (a_up, -a_down)
}

impl Problem1d {
    fn validate(&self) -> Result<f64> {
        positive("gap", self.gap)?;
        positive("spot_size", self.spot_size)?;
        if self.cells < 4 || self.cells > MAX_CELLS_1D {
            return Err(SfrError::invalid("cells", self.cells, format!("an integer in [4, {MAX_CELLS_1D}]")));
        }
        if let Geometry::Polar { r_w } = self.geometry {
            positive("r_w", r_w)?;
            if let Some((k, _)) = self.convolution {
                let reach = kernel_reach(k, self.spot_size);
                if r_w <= reach {
                    return Err(SfrError::invalid("r_w", r_w, format!("> the kernel reach {reach} (d)")));
                }
            }
        }
        if let Some((k, _)) = self.convolution {
            // estimated kernel evaluations: nodes x pieces per node (x the angular rule of
            // the polar Gaussian); refuse what would run for minutes
            let h = self.gap / self.cells as f64;
            let reach = kernel_reach(k, self.spot_size);
            let pieces = 2.0 * (2.0 * reach / h + 2.0);
            let ang = match (self.geometry, k) {
                (Geometry::Polar { .. }, Kernel::Gaussian) | (Geometry::Planar, Kernel::Gaussian) => GL_ANGLE as f64,
                _ => 1.0,
            };
            let work = (self.cells as f64 + 2.0) * pieces * GL_POINTS as f64 * ang;
            if work > MAX_CONVOLUTION_WORK {
                return Err(SfrError::invalid(
                    "cell",
                    h,
                    format!("a cell such that the convolution stays below {MAX_CONVOLUTION_WORK:e} kernel evaluations (estimated {work:.3e})"),
                ));
            }
        }
        if let Frame::OneWall { v_moving } = self.frame {
            if !(v_moving.is_finite() && v_moving != 0.0) {
                return Err(SfrError::invalid("v_moving", v_moving, "a finite nonzero speed"));
            }
        }
        if let Frame::TwoWalls { v_moving, v_far } = self.frame {
            crate::error::finite("v_far", v_far)?;
            if !(v_moving.is_finite() && v_moving != 0.0) {
                return Err(SfrError::invalid("v_moving", v_moving, "a finite nonzero speed"));
            }
        }
        Ok(self.gap / self.cells as f64)
    }

    /// Solves the spot equation, fixes the frame, convolves.
    pub fn solve(&self, drift: DriftFn<'_>) -> Result<Profile1d> {
        let h = self.validate()?;
        let n = self.cells;
        let diff = 0.5 * self.spot_size;
        // faces 1..n-1 interior
        let mut fa = vec![(0.0, 0.0); n + 1];
        let mut dmax: f64 = 0.0;
        for (f, slot) in fa.iter_mut().enumerate().take(n).skip(1) {
            let sf = f as f64 * h;
            let (ds, _) = drift(sf)?;
            dmax = dmax.max(ds.abs());
            let (a, b) = face_flux(self.scheme, ds, h, diff);
            let m = self.geometry.metric(sf);
            *slot = (m * a, m * b);
        }
        // rows: cell i: A J_{i+1} - A J_i = 0
        let mut lo = vec![0.0; n];
        let mut di = vec![0.0; n];
        let mut up = vec![0.0; n];
        let mut rhs = vec![0.0; n];
        di[0] = 1.0;
        rhs[0] = 1.0;
        for i in 1..n {
            let (a_r, b_r) = fa[i + 1]; // face i+1: left cell i, right i+1
            let (a_l, b_l) = fa[i]; // face i: left i-1, right i
            lo[i] = -a_l;
            di[i] = a_r - b_l;
            up[i] = b_r;
        }
        // Thomas
        let mut cp = vec![0.0; n];
        let mut dp = vec![0.0; n];
        cp[0] = up[0] / di[0];
        dp[0] = rhs[0] / di[0];
        for i in 1..n {
            let m = di[i] - lo[i] * cp[i - 1];
            if m == 0.0 || !m.is_finite() {
                return Err(SfrError::Singular(format!("zero pivot at cell {i} of the 1D spot equation")));
            }
            cp[i] = up[i] / m;
            dp[i] = (rhs[i] - lo[i] * dp[i - 1]) / m;
        }
        let mut rho_c = vec![0.0; n];
        rho_c[n - 1] = dp[n - 1];
        for i in (0..n - 1).rev() {
            rho_c[i] = dp[i] - cp[i] * rho_c[i + 1];
        }
        if rho_c.iter().any(|v| !v.is_finite()) {
            return Err(SfrError::Solver("non-finite spot density in the 1D solve".into()));
        }
        let rmax = rho_c.iter().fold(0.0f64, |a, &b| a.max(b.abs()));
        let mut jres: f64 = 0.0;
        for (f, &(a, b)) in fa.iter().enumerate().take(n).skip(1) {
            let j = (a * rho_c[f - 1] + b * rho_c[f]) / self.geometry.metric(f as f64 * h);
            jres = jres.max(j.abs());
        }
        let flux_residual = jres / (diff / h * rmax).max(dmax * rmax).max(f64::MIN_POSITIVE);
        // nodes
        let mut s = Vec::with_capacity(n + 2);
        let mut rho = Vec::with_capacity(n + 2);
        let extrap = |r0: f64, r1: f64| if r0 > 0.0 && r1 > 0.0 { r0 * (r0 / r1).sqrt() } else { 1.5 * r0 - 0.5 * r1 };
        s.push(0.0);
        rho.push(extrap(rho_c[0], rho_c[1]));
        for (i, &r) in rho_c.iter().enumerate() {
            s.push((i as f64 + 0.5) * h);
            rho.push(r);
        }
        s.push(self.gap);
        rho.push(extrap(rho_c[n - 1], rho_c[n - 2]));
        let mut drift_s = Vec::with_capacity(n + 2);
        let mut drift_t = Vec::with_capacity(n + 2);
        let mut u_raw = Vec::with_capacity(n + 2);
        for (k, &sk) in s.iter().enumerate() {
            let (a, b) = drift(sk)?;
            drift_s.push(a);
            drift_t.push(b);
            u_raw.push(-self.spot_size * b * rho[k]);
        }
        let last = n + 1;
        if u_raw.iter().all(|&v| v == 0.0) {
            // F_net = 0 everywhere (planar shear without gravity): the SFR velocity is zero,
            // the amplitude and rigid motion are undetermined and reported as 0.
            let z = vec![0.0; s.len()];
            return Ok(Profile1d {
                s,
                rho,
                drift_s,
                drift_t,
                u_star_raw: z.clone(),
                u_star: z.clone(),
                u: z,
                amplitude: 0.0,
                rigid: 0.0,
                slip_ratio: 0.0,
                flux_residual,
                zero_drift: true,
            });
        }
        let rig: Vec<f64> = s.iter().map(|&x| self.rigid_basis(x)).collect();
        let (mut amp, mut omega) = self.frame_fix(u_raw[0], u_raw[last], rig[0], rig[last])?;
        let u_star_of = |a: f64, o: f64| -> Vec<f64> { u_raw.iter().zip(&rig).map(|(u, g)| a * u + o * g).collect() };
        let mut u_star = u_star_of(amp, omega);
        let (u, slip) = match self.convolution {
            None => (u_star.clone(), 1.0),
            Some((kernel, norm)) => {
                let (vm, vf) = match self.frame {
                    Frame::TwoWalls { v_moving, v_far } => (v_moving, v_far),
                    Frame::OneWall { v_moving } => (v_moving, 0.0),
                    _ => (0.0, 0.0),
                };
                let c1 = self.convolve(kernel, &s, &u_raw, 0.0, 0.0)?;
                let c2 = self.convolve(kernel, &s, &rig, 0.0, 0.0)?;
                let c3 = self.convolve(kernel, &s, &vec![0.0; s.len()], vm, vf)?;
                if norm == Normalisation::Convolved {
                    let (a, o) = match self.frame {
                        Frame::TwoWalls { .. } => solve2(c1[0], c2[0], c1[last], c2[last], vm - c3[0], vf - c3[last])?,
                        Frame::OneWall { .. } => ((vm - c3[0]) / c1[0], 0.0),
                        _ => (1.0 / c1[0], 0.0),
                    };
                    amp = a;
                    omega = o;
                    u_star = u_star_of(amp, omega);
                }
                let u: Vec<f64> = (0..s.len()).map(|k| amp * c1[k] + omega * c2[k] + c3[k]).collect();
                let slip = if vm != 0.0 { u[0] / vm } else { 1.0 };
                (u, slip)
            }
        };
        if u.iter().chain(&u_star).any(|v| !v.is_finite()) {
            return Err(SfrError::Solver("non-finite velocity in the 1D profile".into()));
        }
        Ok(Profile1d {
            s,
            rho,
            drift_s,
            drift_t,
            u_star_raw: u_raw,
            u_star,
            u,
            amplitude: amp,
            rigid: omega,
            slip_ratio: slip,
            flux_residual,
            zero_drift: false,
        })
    }

    fn rigid_basis(&self, s: f64) -> f64 {
        match self.frame {
            Frame::FreeSurface | Frame::OneWall { .. } => 0.0,
            _ => self.geometry.metric(s),
        }
    }

    fn frame_fix(&self, u0: f64, ug: f64, g0: f64, gg: f64) -> Result<(f64, f64)> {
        match self.frame {
            Frame::TwoWalls { v_moving, v_far } => solve2(u0, g0, ug, gg, v_moving, v_far),
            Frame::FreeSurface => {
                if u0 == 0.0 {
                    return Err(SfrError::Singular("u* vanishes at the surface".into()));
                }
                Ok((1.0 / u0, 0.0))
            }
            Frame::BaseAtRest => solve2(u0, g0, ug, gg, 1.0, 0.0),
            Frame::OneWall { v_moving } => {
                if u0 == 0.0 {
                    return Err(SfrError::Singular("u* vanishes at the wall".into()));
                }
                Ok((v_moving / u0, 0.0))
            }
        }
    }
}

/// Solves `[[a, b], [c, d]] (x, y) = (e, f)`: the frame system (amplitude, rigid motion)
/// of the 1D and tensor-grid presets.
pub(crate) fn solve2(a: f64, b: f64, c: f64, d: f64, e: f64, f: f64) -> Result<(f64, f64)> {
    let x = crate::stress::tensor::solve2(&Tensor2::new(a, b, c, d), &Vec2::new(e, f), 1e-300).ok_or_else(|| {
        SfrError::Singular("the frame-indifference system (amplitude, rigid motion) is singular".into())
    })?;
    Ok((x.x, x.y))
}
