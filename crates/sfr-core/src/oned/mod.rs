//! One-dimensional reductions of the spot equation (theory §4) for the shear presets
//! (paper §IV.B–D, V): annular Couette, plate dragging, heap, inclined plane, planar shear,
//! and the Bagnold part and composite model (theory §7).
//!
//! ## Coordinate and discretisation
//! Every preset is solved in the distance `s` from the *moving* boundary (inner wall,
//! plate, free surface), `0 <= s <= gap`, on `n` uniform cells of size `h`. The spot flux
//! normal to the shear planes `J_s = d_s rho - (L_s/2) rho'` is discretised by finite
//! volumes with the metric `A(s) = r_w + s` (polar, Couette) or `1` (planar) and
//! Scharfetter–Gummel (default, exact for uniform drift) or central face fluxes, zero flux
//! through both ends: `A J` telescopes, so `J_s = 0` on every face and the tridiagonal
//! system (row 0 replaced by `rho_0 = 1`, the equation being homogeneous) is solved by the
//! Thomas algorithm. The flux residual is reported. The drift is evaluated exactly at
//! faces from the exact stress state (module [`crate::stress::exact`]): near a rough wall the
//! direction of `F_net` is its limit (the gradient of `p` is singular there, its
//! direction is not). The unconvolved tangential velocity is `u*_t = -L_s d_t rho`
//! (the `(L_s²/2) d_t rho` term vanishes by symmetry).
//! Values at the two ends are log-linear extrapolations of `rho` from the first two cells.
//!
//! ## Frame indifference and amplitude (theory §4–5)
//! `u = A u* + U_rigid`, with `U_rigid = Omega r` (polar) or `U` (planar). The two
//! unknowns are fixed by the two walls ([`Frame::TwoWalls`]): `u(0) = v_moving`,
//! `u(gap) = v_far`. A free surface has no rigid motion ([`Frame::FreeSurface`]:
//! `u(0) = 1`), an inclined layer on a rough base at rest takes the translation that puts
//! the base at rest ([`Frame::BaseAtRest`]).
//!
//! ## Convolution (theory §5)
//! Done on the 2D Cartesian vector field, reduced exactly to a 1D integral by symmetry:
//! the tangential component at distance `s0` is `∫ K(s; s0) u~(s) ds` with
//! `K = r ∫ w(|x - x0|) cos(theta) dtheta` (polar: the `cos theta` is the projection of the
//! Cartesian component, the disk's angular integral is closed-form, the Gaussian's by
//! Gauss–Legendre) or `K = ∫ w dxi` (planar). `u~ = u` in the material; beyond each wall,
//! the wall's rigid-body velocity (inner cylinder `v_moving r/r_w`, plate `v_moving`, a
//! fixed far wall `v_far` scaled likewise). The integral is split at both walls and uses
//! the substitution `s = s0 - R cos t` (smooth at the disk's edge).
//! [`Normalisation::UStar`] (default, the paper's figures) fixes `A` and the rigid motion
//! on `u*`, convolves, and normalises the profile by the convolved value at the moving
//! wall; [`Normalisation::Convolved`] instead fixes `A` and the rigid motion so that the
//! *convolved* field matches both walls. The slip ratio `u_conv(0)/v_moving` is reported.

use crate::drift::drift_at;
use crate::error::{friction_angle, positive, Result, SfrError};
use crate::flux::{face_coefficients, FluxScheme};
use crate::stress::exact::{CouetteState, HeapState, PlateDragState};
use crate::stress::tensor::{Tensor2, Vec2};
use crate::stress::MohrCoulomb;
use crate::velocity::{Kernel, GAUSSIAN_CUTOFF};
use rayon::prelude::*;

/// Largest number of cells of a 1D problem.
pub const MAX_CELLS_1D: usize = 1 << 22;

/// Largest estimated number of kernel evaluations of one 1D convolution.
pub const MAX_CONVOLUTION_WORK: f64 = 4e9;

/// Geometry of the shear planes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Geometry {
    /// Parallel planes (plate, heap, inclined plane, planar shear).
    Planar,
    /// Concentric circles, the moving wall at radius `r_w` (d), `s = r - r_w`.
    Polar {
        /// Inner wall radius (d).
        r_w: f64,
    },
}

impl Geometry {
    fn metric(&self, s: f64) -> f64 {
        match self {
            Geometry::Planar => 1.0,
            Geometry::Polar { r_w } => r_w + s,
        }
    }
}

/// How the rigid motion and the amplitude are fixed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Frame {
    /// Two walls with tangential speeds `v_moving` at `s = 0` and `v_far` at `s = gap`.
    TwoWalls {
        /// Speed of the moving wall (its wall-speed unit; 1 by default).
        v_moving: f64,
        /// Speed of the far wall (0: at rest).
        v_far: f64,
    },
    /// Free surface at `s = 0`, nothing at `s = gap`: no rigid motion, `u(0) = 1`.
    FreeSurface,
    /// One wall with speed `v_moving` at `s = 0` over a semi-infinite medium truncated at
    /// `s = gap` (zero spot flux there): no rigid motion (`u -> 0` at infinity), the
    /// amplitude from the wall; in the convolution the medium beyond `gap` is at rest
    /// (the truncation must be deep enough that `u*(gap)` is negligible: it is reported).
    OneWall {
        /// Speed of the wall.
        v_moving: f64,
    },
    /// Free surface at `s = 0`, rough base at rest at `s = gap`: the translation that puts
    /// the base at rest, `u(0) = 1`.
    BaseAtRest,
}

/// Which field the amplitude and the rigid motion are matched on (theory §5).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Normalisation {
    /// On `u*` (the paper's figures): then convolve; profiles divided by `u_conv(0)`.
    #[default]
    UStar,
    /// On the convolved field: `u_conv(0) = v_moving`, `u_conv(gap) = v_far`.
    Convolved,
}

/// A 1D spot problem.
#[derive(Debug, Clone, Copy)]
pub struct Problem1d {
    /// Geometry.
    pub geometry: Geometry,
    /// Domain length (d).
    pub gap: f64,
    /// Number of cells.
    pub cells: usize,
    /// Spot size `L_s` (d).
    pub spot_size: f64,
    /// Face fluxes.
    pub scheme: FluxScheme,
    /// Frame rule.
    pub frame: Frame,
    /// Convolution (`None`: `u = u*`, as the heap).
    pub convolution: Option<(Kernel, Normalisation)>,
}

/// The solved 1D profile. Nodes: `s[0] = 0`, the cell centres, `s[n+1] = gap`.
#[derive(Debug, Clone, PartialEq)]
pub struct Profile1d {
    /// Node positions (distance from the moving boundary, d).
    pub s: Vec<f64>,
    /// Spot density, `rho = 1` in the first cell.
    pub rho: Vec<f64>,
    /// Drift component along `s` (away from the moving boundary).
    pub drift_s: Vec<f64>,
    /// Tangential drift component (sign: along the moving wall's motion).
    pub drift_t: Vec<f64>,
    /// Raw unconvolved velocity `-L_s d_t rho`.
    pub u_star_raw: Vec<f64>,
    /// `A u*_raw + rigid` (the unconvolved velocity in the frame found).
    pub u_star: Vec<f64>,
    /// Convolved velocity (equals `u_star` without convolution).
    pub u: Vec<f64>,
    /// Amplitude `A`.
    pub amplitude: f64,
    /// Rigid motion: angular velocity `Omega` (polar, per wall-speed unit per d) or
    /// translation `U` (planar).
    pub rigid: f64,
    /// `u(0) / v_moving` (1 without convolution).
    pub slip_ratio: f64,
    /// Largest `|J_s|` over the faces relative to `max|d_s| max rho` (round-off).
    pub flux_residual: f64,
    /// `true` when the drift vanishes everywhere (`F_net = 0`): then `u = 0`.
    pub zero_drift: bool,
}

/// Half-width: the first distance from the moving boundary where `u/u[0]` falls to 1/2
/// (linear interpolation between nodes); `None` if it never does.
pub fn half_width(s: &[f64], u: &[f64]) -> Option<f64> {
    let u0 = *u.first()?;
    if u0 == 0.0 {
        return None;
    }
    for k in 1..s.len().min(u.len()) {
        let (a, b) = (u[k - 1] / u0, u[k] / u0);
        if a >= 0.5 && b < 0.5 {
            return Some(s[k - 1] + (a - 0.5) / (a - b) * (s[k] - s[k - 1]));
        }
    }
    None
}

/// Gauss–Legendre nodes and weights on `[-1, 1]`.
pub fn gauss_legendre(n: usize) -> (Vec<f64>, Vec<f64>) {
    let mut x = vec![0.0; n];
    let mut w = vec![0.0; n];
    for i in 0..n {
        let mut z = (std::f64::consts::PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
        let mut dp = 1.0;
        for _ in 0..100 {
            let (mut p0, mut p1) = (1.0, z);
            for k in 2..=n {
                let p2 = ((2 * k - 1) as f64 * z * p1 - (k - 1) as f64 * p0) / k as f64;
                p0 = p1;
                p1 = p2;
            }
            if n == 1 {
                p0 = 1.0;
                p1 = z;
            }
            dp = n as f64 * (z * p1 - p0) / (z * z - 1.0);
            let dz = p1 / dp;
            z -= dz;
            if dz.abs() < 1e-16 {
                break;
            }
        }
        x[i] = z;
        w[i] = 2.0 / ((1.0 - z * z) * dp * dp);
    }
    (x, w)
}

const GL_POINTS: usize = 4;
const GL_ANGLE: usize = 24;

/// Drift `(d_s, d_t)` at distance `s`.
pub type DriftFn<'a> = &'a (dyn Fn(f64) -> Result<(f64, f64)> + Sync);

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

    /// Bath value beyond the walls: `s < 0` moving wall, `s > gap` far wall.
    fn bath(&self, s: f64, vm: f64, vf: f64) -> f64 {
        match self.geometry {
            Geometry::Planar => {
                if s < 0.0 {
                    vm
                } else {
                    vf
                }
            }
            Geometry::Polar { r_w } => {
                if s < 0.0 {
                    vm * (r_w + s) / r_w
                } else {
                    vf * (r_w + s) / (r_w + self.gap)
                }
            }
        }
    }

    /// `∫ K(s; s0) u~(s) ds` at every node `s0`, `u~` = `f` (linear between nodes) in the
    /// material and the bath with wall speeds `vm`, `vf` beyond.
    fn convolve(&self, kernel: Kernel, s: &[f64], f: &[f64], vm: f64, vf: f64) -> Result<Vec<f64>> {
        let reach = kernel_reach(kernel, self.spot_size);
        let (gx, gw) = gauss_legendre(GL_POINTS);
        let (ax, aw) = gauss_legendre(GL_ANGLE);
        let h = self.gap / self.cells as f64;
        let n = self.cells;
        let interp = |x: f64| -> f64 {
            if x < 0.0 || x > self.gap {
                return self.bath(x, vm, vf);
            }
            // node index: nodes 0, (i+.5)h, gap
            let t = x / h - 0.5;
            let k = if t < 0.0 { 0 } else { ((t.floor() as usize) + 1).min(n) };
            let (x0, x1) = (s[k], s[k + 1]);
            let w = if x1 > x0 { (x - x0) / (x1 - x0) } else { 0.0 };
            f[k] * (1.0 - w) + f[k + 1] * w
        };
        let ls = self.spot_size;
        let norm = match kernel {
            Kernel::Disk => 4.0 / (std::f64::consts::PI * ls * ls),
            Kernel::Gaussian => {
                2.0 / (std::f64::consts::PI * ls * ls) / (1.0 - (-2.0 * GAUSSIAN_CUTOFF * GAUSSIAN_CUTOFF).exp())
            }
        };
        let kern = |x: f64, x0: f64| -> f64 {
            let eta = x - x0;
            match (self.geometry, kernel) {
                (Geometry::Planar, Kernel::Disk) => norm * 2.0 * (reach * reach - eta * eta).max(0.0).sqrt(),
                (Geometry::Planar, Kernel::Gaussian) => {
                    let half = (reach * reach - eta * eta).max(0.0).sqrt();
                    let mut acc = 0.0;
                    for (z, w) in ax.iter().zip(&aw) {
                        let xi = half * z;
                        acc += w * half * (-2.0 * (xi * xi + eta * eta) / (ls * ls)).exp();
                    }
                    norm * acc
                }
                (Geometry::Polar { r_w }, _) => {
                    let (r, r0) = (r_w + x, r_w + x0);
                    let c = ((r * r + r0 * r0 - reach * reach) / (2.0 * r * r0)).clamp(-1.0, 1.0);
                    match kernel {
                        Kernel::Disk => norm * r * 2.0 * (1.0 - c * c).sqrt(),
                        Kernel::Gaussian => {
                            let tc = c.acos();
                            let mut acc = 0.0;
                            for (z, w) in ax.iter().zip(&aw) {
                                let th = tc * z;
                                let d2 = r * r + r0 * r0 - 2.0 * r * r0 * th.cos();
                                acc += w * tc * (-2.0 * d2 / (ls * ls)).exp() * th.cos();
                            }
                            norm * r * acc
                        }
                    }
                }
            }
        };
        let one = |s0: f64| -> f64 {
            // pieces in t, s = s0 - reach cos t, t in [0, pi], split at both walls, at every
            // node (the interpolant's kinks) and at a uniform partition of step <= h, so
            // that the low-order Gauss rule on each piece integrates the piecewise-linear
            // profile against the smooth kernel to O(h^4).
            let mut bps = vec![0.0, std::f64::consts::PI];
            let mut add = |x: f64| {
                let c = (s0 - x) / reach;
                if c > -1.0 && c < 1.0 {
                    bps.push(c.acos());
                }
            };
            add(0.0);
            add(self.gap);
            let m = (2.0 * reach / h).ceil().max(1.0) as usize;
            for k in 1..m {
                let x = s0 - reach + 2.0 * reach * k as f64 / m as f64;
                if x < 0.0 || x > self.gap {
                    add(x); // inside the material the nodes already split at step h
                }
            }
            let lo = s.partition_point(|&x| x <= s0 - reach);
            for &x in s.iter().skip(lo).take_while(|&&x| x < s0 + reach) {
                add(x);
            }
            bps.sort_by(|a, b| a.total_cmp(b));
            let mut acc = 0.0;
            for pair in bps.windows(2) {
                let (t0, t1) = (pair[0], pair[1]);
                if t1 - t0 <= 0.0 {
                    continue;
                }
                let (mid, half) = (0.5 * (t0 + t1), 0.5 * (t1 - t0));
                for (z, w) in gx.iter().zip(&gw) {
                    let t = mid + half * z;
                    let x = s0 - reach * t.cos();
                    acc += w * half * reach * t.sin() * kern(x, s0) * interp(x);
                }
            }
            acc
        };
        Ok(s.par_iter().map(|&s0| one(s0)).collect())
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

/// Support radius of the kernel (d).
pub fn kernel_reach(kernel: Kernel, spot_size: f64) -> f64 {
    match kernel {
        Kernel::Disk => 0.5 * spot_size,
        Kernel::Gaussian => GAUSSIAN_CUTOFF * spot_size,
    }
}

fn cells_for(name: &'static str, gap: f64, cell: f64) -> Result<usize> {
    positive("cell", cell)?;
    positive(name, gap)?;
    let n = (gap / cell).round();
    if !(n >= 4.0 && n <= MAX_CELLS_1D as f64) {
        return Err(SfrError::invalid("cell", cell, format!("such that {name}/cell is in [4, {MAX_CELLS_1D}]")));
    }
    Ok(n as usize)
}

/// Couette drift `(d_r, d_theta)` from `psi*` (anticlockwise inner wall): `F_net` points
/// exactly along `+r` because `p` falls outward; only its direction enters.
pub fn couette_drift(mat: &MohrCoulomb, psi_star: f64) -> Result<(f64, f64)> {
    drift_at(mat, psi_star, -1.0, 0.0, (0.0, 0.0)).ok_or_else(|| SfrError::Solver("undefined Couette drift".into()))
}

/// Parameters of the annular Couette preset (paper §IV.B). Inner wall (fully rough,
/// radius `r_w`) turning anticlockwise at unit speed, outer wall at `r_outer` at rest.
#[derive(Debug, Clone, Copy)]
pub struct CouetteParams {
    /// Friction angle (degrees).
    pub phi_deg: f64,
    /// `L_s` (d).
    pub spot_size: f64,
    /// Inner radius (d).
    pub r_w: f64,
    /// Outer radius (d).
    pub r_outer: f64,
    /// Cell size (d).
    pub cell: f64,
    /// Kernel (`None`: no convolution).
    pub kernel: Option<Kernel>,
    /// Normalisation.
    pub normalisation: Normalisation,
    /// Face fluxes.
    pub scheme: FluxScheme,
}

/// Couette profile plus the stress on the nodes.
#[derive(Debug, Clone)]
pub struct CouetteSolution {
    /// The profile (`s = r - r_w`; velocities in units of the inner wall speed).
    pub profile: Profile1d,
    /// `p` (units of `p_w`) on the nodes.
    pub p: Vec<f64>,
    /// `psi*` (rad) on the nodes.
    pub psi_star: Vec<f64>,
}

/// Solves the Couette preset.
pub fn couette(c: &CouetteParams) -> Result<CouetteSolution> {
    let st = CouetteState::new(c.phi_deg, c.r_w, 1.0)?;
    positive("r_outer", c.r_outer)?;
    if c.r_outer <= c.r_w {
        return Err(SfrError::invalid("r_outer", c.r_outer, format!("> r_w = {}", c.r_w)));
    }
    let gap = c.r_outer - c.r_w;
    let cells = cells_for("r_outer - r_w", gap, c.cell)?;
    positive("spot_size", c.spot_size)?;
    let pr = Problem1d {
        geometry: Geometry::Polar { r_w: c.r_w },
        gap,
        cells,
        spot_size: c.spot_size,
        scheme: c.scheme,
        frame: Frame::TwoWalls { v_moving: 1.0, v_far: 0.0 },
        convolution: c.kernel.map(|k| (k, c.normalisation)),
    };
    let mat = st.mat;
    let drift = move |s: f64| -> Result<(f64, f64)> {
        let (_, ps) = st.at_radius(c.r_w + s.max(0.0))?;
        couette_drift(&mat, ps)
    };
    let profile = pr.solve(&drift)?;
    let mut p = Vec::with_capacity(profile.s.len());
    let mut psi = Vec::with_capacity(profile.s.len());
    for &s in &profile.s {
        let (a, b) = st.at_radius(c.r_w + s)?;
        p.push(a);
        psi.push(b);
    }
    Ok(CouetteSolution { profile, p, psi_star: psi })
}

/// Parameters of the plate-drag preset (paper §IV.C): rough plate at unit speed toward
/// `+x` on a bed of depth `depth` whose floor is at rest (a deep floor stands for the
/// semi-infinite bed).
#[derive(Debug, Clone, Copy)]
pub struct PlateParams {
    /// Friction angle (degrees).
    pub phi_deg: f64,
    /// `L_s` (d).
    pub spot_size: f64,
    /// `q0 = p0/f_g` at the plate (d).
    pub q0: f64,
    /// Bed depth (d): the floor at rest, or the truncation of a semi-infinite bed.
    pub depth: f64,
    /// `true`: semi-infinite bed (no rigid translation, [`Frame::OneWall`]); `false`: a
    /// floor at rest at `depth` (translation found from plate and floor).
    pub semi_infinite: bool,
    /// Cell (d).
    pub cell: f64,
    /// Kernel (`None`: no convolution).
    pub kernel: Option<Kernel>,
    /// Normalisation.
    pub normalisation: Normalisation,
    /// Face fluxes.
    pub scheme: FluxScheme,
}

/// Plate-drag profile with the stress on the nodes.
#[derive(Debug, Clone)]
pub struct PlateSolution {
    /// Profile (`s` = depth below the plate).
    pub profile: Profile1d,
    /// `q` on the nodes (d).
    pub q: Vec<f64>,
    /// `psi` on the nodes (rad, lab frame).
    pub psi: Vec<f64>,
}

/// Plate drift `(d_depth, d_x)`: `F_net` points straight down (its magnitude, singular
/// at the plate, does not enter).
pub fn plate_drift(mat: &MohrCoulomb, psi: f64) -> Result<(f64, f64)> {
    let (dx, dy) =
        drift_at(mat, psi, 0.0, 0.0, (0.0, -1.0)).ok_or_else(|| SfrError::Solver("undefined plate drift".into()))?;
    Ok((-dy, dx))
}

/// Solves the plate-drag preset.
pub fn plate_drag(c: &PlateParams) -> Result<PlateSolution> {
    let st = PlateDragState::new(c.phi_deg, c.q0, 1.0)?;
    let cells = cells_for("depth", c.depth, c.cell)?;
    let pr = Problem1d {
        geometry: Geometry::Planar,
        gap: c.depth,
        cells,
        spot_size: c.spot_size,
        scheme: c.scheme,
        frame: if c.semi_infinite {
            Frame::OneWall { v_moving: 1.0 }
        } else {
            Frame::TwoWalls { v_moving: 1.0, v_far: 0.0 }
        },
        convolution: c.kernel.map(|k| (k, c.normalisation)),
    };
    let mat = st.mat;
    let drift = move |s: f64| -> Result<(f64, f64)> {
        let (_, psi) = st.at_depth(s.max(0.0))?;
        plate_drift(&mat, psi)
    };
    let profile = pr.solve(&drift)?;
    let mut q = Vec::new();
    let mut psi = Vec::new();
    for &s in &profile.s {
        let (a, b) = st.at_depth(s)?;
        q.push(a);
        psi.push(b);
    }
    Ok(PlateSolution { profile, q, psi })
}

/// SFR part of the inclined plane (theory §7): the heap drift on a layer of thickness `h`
/// over a rough base at rest, `u = u*` (no convolution, as the heap), the translation that
/// puts the base at rest, `u(0) = 1` at the free surface.
pub fn inclined_sfr(phi_deg: f64, spot_size: f64, h: f64, cell: f64, scheme: FluxScheme) -> Result<Profile1d> {
    let st = HeapState::new(phi_deg)?;
    let cells = cells_for("height", h, cell)?;
    let d = heap_drift(&st)?;
    let pr = Problem1d {
        geometry: Geometry::Planar,
        gap: h,
        cells,
        spot_size,
        scheme,
        frame: Frame::BaseAtRest,
        convolution: None,
    };
    pr.solve(&move |_s| Ok(d))
}

/// SFR part of planar shear without gravity: `F_net = 0`, the drift is undefined
/// everywhere (`d = 0`, pure diffusion), and the SFR velocity is zero
/// (`zero_drift = true`).
pub fn planar_shear_sfr(phi_deg: f64, spot_size: f64, gap: f64, cell: f64) -> Result<Profile1d> {
    let mat = MohrCoulomb::from_degrees(phi_deg)?;
    let cells = cells_for("gap", gap, cell)?;
    let pr = Problem1d {
        geometry: Geometry::Planar,
        gap,
        cells,
        spot_size,
        scheme: FluxScheme::ScharfetterGummel,
        frame: Frame::TwoWalls { v_moving: 1.0, v_far: 0.0 },
        convolution: None,
    };
    let eps = mat.eps();
    pr.solve(&move |_s| Ok(drift_at(&mat, -eps, 0.0, 0.0, (0.0, 0.0)).map_or((0.0, 0.0), |(a, b)| (-b, a))))
}

/// The heap decay length of theory §8: `L_s / (sin 2phi sqrt(2/(5 - 3 cos 2phi)))` (d).
pub fn heap_decay_length(phi_deg: f64, spot_size: f64) -> Result<f64> {
    let phi = friction_angle("phi", phi_deg)?;
    positive("spot_size", spot_size)?;
    Ok(spot_size / ((2.0 * phi).sin() * (2.0 / (5.0 - 3.0 * (2.0 * phi).cos())).sqrt()))
}

/// Heap drift `(d_depth, d_x)` in the heap frame, from the exact state and the general
/// drift formula (`grad p = (0, -1/cos phi)`).
pub fn heap_drift(st: &HeapState) -> Result<(f64, f64)> {
    let (dx, dy) = drift_at(&st.mat, -st.mat.eps(), 0.0, -1.0 / st.mat.phi.cos(), st.body()).ok_or_else(|| {
        SfrError::invalid(
            "phi",
            crate::error::fmt_f64(st.mat.phi.to_degrees()),
            "degrees in (0, 90) large enough for the fluidisation force of the heap state not to vanish",
        )
    })?;
    Ok((-dy, dx))
}

/// Heap / slow surface flow (paper §IV.D): `u = u*` (no convolution at the free
/// surface), normalised `u(0) = 1`, on a layer of depth `depth` with zero spot flux at
/// the bottom. Returns the profile and the decay length fitted by least squares on
/// `ln u` over the cells.
pub fn heap(phi_deg: f64, spot_size: f64, depth: f64, cell: f64, scheme: FluxScheme) -> Result<(Profile1d, f64)> {
    let st = HeapState::new(phi_deg)?;
    let cells = cells_for("depth", depth, cell)?;
    let d = heap_drift(&st)?;
    let pr = Problem1d {
        geometry: Geometry::Planar,
        gap: depth,
        cells,
        spot_size,
        scheme,
        frame: Frame::FreeSurface,
        convolution: None,
    };
    let prof = pr.solve(&move |_s| Ok(d))?;
    let lam = fit_decay(&prof.s, &prof.u)?;
    Ok((prof, lam))
}

/// Least-squares decay length of `u` (`ln u` linear in `s`) over the positive values.
pub fn fit_decay(s: &[f64], u: &[f64]) -> Result<f64> {
    let pts: Vec<(f64, f64)> = s.iter().zip(u).filter(|(_, &v)| v > 0.0).map(|(&a, &v)| (a, v.ln())).collect();
    if pts.len() < 2 {
        return Err(SfrError::Solver("fewer than two positive values to fit a decay".into()));
    }
    let n = pts.len() as f64;
    let (sx, sy) = pts.iter().fold((0.0, 0.0), |(a, b), p| (a + p.0, b + p.1));
    let (mx, my) = (sx / n, sy / n);
    let (mut sxy, mut sxx) = (0.0, 0.0);
    for p in &pts {
        sxy += (p.0 - mx) * (p.1 - my);
        sxx += (p.0 - mx) * (p.0 - mx);
    }
    let slope = sxy / sxx;
    if slope.is_nan() || slope >= 0.0 {
        return Err(SfrError::Solver("profile does not decay".into()));
    }
    Ok(-1.0 / slope)
}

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

#[cfg(test)]
mod tests {
    use super::*;

    fn cp(cell: f64, kernel: Option<Kernel>) -> CouetteParams {
        CouetteParams {
            phi_deg: 30.0,
            spot_size: 3.0,
            r_w: 80.0,
            r_outer: 110.0,
            cell,
            kernel,
            normalisation: Normalisation::UStar,
            scheme: FluxScheme::ScharfetterGummel,
        }
    }

    #[test]
    fn gl_integrates_polynomials() {
        let (x, w) = gauss_legendre(12);
        let i: f64 = x.iter().zip(&w).map(|(a, b)| b * a.powi(10)).sum();
        assert!((i - 2.0 / 11.0).abs() < 1e-14);
    }

    #[test]
    fn heap_matches_formula_exactly_with_sg() {
        let lam = heap_decay_length(30.0, 3.0).unwrap();
        assert!((lam - 4.58).abs() < 0.005, "{lam}");
        for cell in [0.5, 0.1] {
            let (p, fit) = heap(30.0, 3.0, 30.0, cell, FluxScheme::ScharfetterGummel).unwrap();
            assert!((fit - lam).abs() < 1e-9 * lam, "{fit}");
            assert!(p.flux_residual < 1e-12);
        }
        // central scheme converges at second order
        let e = |c: f64| (heap(30.0, 3.0, 30.0, c, FluxScheme::Central).unwrap().1 - lam).abs();
        let o = (e(0.2) / e(0.1)).log2();
        assert!((o - 2.0).abs() < 0.1, "{o}");
    }

    #[test]
    fn couette_walls_and_convergence() {
        let sol = couette(&cp(0.1, Some(Kernel::Disk))).unwrap();
        let p = &sol.profile;
        assert!((p.u_star[0] - 1.0).abs() < 1e-12 && p.u_star.last().unwrap().abs() < 1e-12);
        assert!(p.slip_ratio > 0.3 && p.slip_ratio < 1.0);
        assert!(p.flux_residual < 1e-10);
        let hw = |c: f64| {
            let s = couette(&cp(c, Some(Kernel::Disk))).unwrap();
            half_width(&s.profile.s, &s.profile.u).unwrap()
        };
        let (a, b, c) = (hw(0.2), hw(0.1), hw(0.05));
        let o = ((a - b) / (b - c)).abs().log2();
        assert!(o > 1.7 && o < 2.5, "order {o} ({a} {b} {c})");
    }

    #[test]
    fn convolution_of_rigid_rotation_is_rigid() {
        // Whole field a rigid rotation (material and both baths): convolution returns it.
        let pr = Problem1d {
            geometry: Geometry::Polar { r_w: 20.0 },
            gap: 10.0,
            cells: 100,
            spot_size: 3.0,
            scheme: FluxScheme::ScharfetterGummel,
            frame: Frame::TwoWalls { v_moving: 1.0, v_far: 1.5 },
            convolution: None,
        };
        let s: Vec<f64> = std::iter::once(0.0).chain((0..100).map(|i| (i as f64 + 0.5) * 0.1)).chain([10.0]).collect();
        let f: Vec<f64> = s.iter().map(|x| (20.0 + x) / 20.0).collect();
        for k in [Kernel::Disk, Kernel::Gaussian] {
            let c = pr.convolve(k, &s, &f, 1.0, 1.5).unwrap();
            for (a, b) in c.iter().zip(&f) {
                assert!((a - b).abs() < 1e-6, "{k:?} {a} {b}");
            }
        }
    }

    #[test]
    fn two_moving_walls_fix_rigid_rotation() {
        // outer wall turning too: the frame step finds A and Omega matching both walls
        let st = CouetteState::new(30.0, 20.0, 1.0).unwrap();
        let mat = st.mat;
        let drift = move |s: f64| couette_drift(&mat, st.at_radius(20.0 + s).unwrap().1);
        for conv in [None, Some((Kernel::Disk, Normalisation::Convolved))] {
            let pr = Problem1d {
                geometry: Geometry::Polar { r_w: 20.0 },
                gap: 10.0,
                cells: 200,
                spot_size: 3.0,
                scheme: FluxScheme::ScharfetterGummel,
                frame: Frame::TwoWalls { v_moving: 1.0, v_far: 0.6 },
                convolution: conv,
            };
            let p = pr.solve(&drift).unwrap();
            let last = p.s.len() - 1;
            let u = if conv.is_some() { &p.u } else { &p.u_star };
            assert!((u[0] - 1.0).abs() < 1e-12 && (u[last] - 0.6).abs() < 1e-12, "{} {}", u[0], u[last]);
            assert!(p.rigid > 0.01, "{}", p.rigid);
        }
    }

    #[test]
    fn invalid_problems_are_errors() {
        let d = |_s: f64| Ok((-0.5, -0.5));
        let base = Problem1d {
            geometry: Geometry::Polar { r_w: 1.0 },
            gap: 10.0,
            cells: 100,
            spot_size: 3.0,
            scheme: FluxScheme::ScharfetterGummel,
            frame: Frame::TwoWalls { v_moving: 1.0, v_far: 0.0 },
            convolution: Some((Kernel::Disk, Normalisation::UStar)),
        };
        assert!(base.solve(&d).is_err()); // r_w inside the kernel reach
        assert!(Problem1d { cells: 2, ..base }.solve(&d).is_err());
        assert!(Problem1d { geometry: Geometry::Planar, gap: f64::NAN, ..base }.solve(&d).is_err());
        let huge = Problem1d {
            geometry: Geometry::Planar,
            cells: MAX_CELLS_1D,
            convolution: Some((Kernel::Gaussian, Normalisation::UStar)),
            ..base
        };
        assert!(matches!(huge.solve(&d), Err(SfrError::InvalidParameter { name: "cell", .. })));
        let zero =
            Problem1d { geometry: Geometry::Planar, frame: Frame::TwoWalls { v_moving: 0.0, v_far: 0.0 }, ..base };
        assert!(zero.solve(&d).is_err());
        assert!(composite(&[1.0, 0.5], &[2.0, 0.0], 1.0).is_err());
        assert!(bagnold(Geometry::Planar, &[0.0, 1.0], &[1.0], 1.0).is_err());
        assert!(heap(30.0, -3.0, 10.0, 0.1, FluxScheme::ScharfetterGummel).is_err());
    }

    #[test]
    fn plate_walls_and_planar_shear_zero() {
        let c = PlateParams {
            phi_deg: 30.0,
            spot_size: 5.0,
            q0: 10.0,
            depth: 40.0,
            cell: 0.1,
            kernel: Some(Kernel::Disk),
            normalisation: Normalisation::UStar,
            scheme: FluxScheme::ScharfetterGummel,
            semi_infinite: false,
        };
        let p = plate_drag(&c).unwrap().profile;
        assert!((p.u_star[0] - 1.0).abs() < 1e-12 && p.u_star.last().unwrap().abs() < 1e-12);
        let q = plate_drag(&PlateParams { semi_infinite: true, ..c }).unwrap().profile;
        assert!(q.rigid == 0.0 && (q.u_star[0] - 1.0).abs() < 1e-12);
        assert!(q.u_star.last().unwrap().abs() < 1e-6); // the truncation is deep enough
                                                        // floor at rest vs semi-infinite: the same profile where the floor is far
        for k in 0..q.s.len() / 2 {
            assert!((q.u[k] - p.u[k]).abs() < 1e-6);
        }
        assert!(p.u.iter().all(|v| v.is_finite()));
        let z = planar_shear_sfr(30.0, 3.0, 20.0, 0.1).unwrap();
        assert!(z.zero_drift && z.u.iter().all(|&v| v == 0.0));
        assert!(z.rho.iter().all(|&r| (r - 1.0).abs() < 1e-12)); // pure diffusion, zero flux: uniform
    }

    #[test]
    fn bagnold_exact_for_linear_excess() {
        let s: Vec<f64> = (0..=20).map(|i| i as f64 * 0.5).collect();
        let e: Vec<f64> = s.iter().map(|&x| 0.3 * x).collect();
        let u = bagnold(Geometry::Planar, &s, &e, 1.0).unwrap();
        for (x, v) in s.iter().zip(&u) {
            let ex = (2.0 / 3.0) * 0.3f64.sqrt() * (10f64.powf(1.5) - x.powf(1.5));
            assert!((v - ex).abs() < 1e-12);
        }
    }

    #[test]
    fn couette_excess_width() {
        let s = [0.0, 1.0];
        let (_, w) = couette_excess(30.0, 40.0, 0.1, BoostLaw::TorqueBalance, &s).unwrap();
        assert!((w - 1.71).abs() < 0.01, "{w}");
        let (_, w1) = couette_excess(30.0, 40.0, 0.1, BoostLaw::Linear, &s).unwrap();
        assert!((w1 - 1.79).abs() < 0.01, "{w1}");
    }
}
