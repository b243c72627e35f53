//! The finite-volume engine: one row of cells in the mapped coordinate `xi in [-1, 1]`,
//! marched in depth `zeta` (see the module docs of [`super`] for the equations).
//!
//! Conserved variable `V = b w U`, `U = (sigma_xy, sigma_yy)`, flux in `xi`
//! `G = w (F(U) - xi b' U)` with `F = (-sigma_xx, -sigma_xy)`, source `b w S + b H`. The
//! weight `w` is 1 in the plane; in the axisymmetric frame (`x = r = b xi`, `xi in [0, 1]`)
//! it is `r` and `H = (-sigma_theta, 0)` is the hoop source (theory §9.2), so `G = 0` on
//! the axis and every term is regular there. MUSCL reconstruction of `(p, psi)` (limited),
//! Rusanov flux at interior faces, wall-state flux at walls, SSP-RK2 (Heun) in `zeta`.

use super::Limiter;
use crate::error::{Result, SfrError};
use crate::mesh::Frame;
use crate::stress::characteristics::{unwrap_pi, Branch};
use crate::stress::tensor::{components, limit_stress, plane_tractions, unit};
use crate::stress::HoopClosure;
use crate::stress::MohrCoulomb;
use rayon::prelude::*;

/// Rows at least this long run their cells (faces, the Heun stages with the recovery,
/// the jump indicator) in parallel tasks of [`CHUNK`] cells (deterministic: every value is
/// written by exactly one task, errors reported in cell order).
const PAR_MIN: usize = 512;

/// `|sin|` of a slip-line angle below which the slip line counts as horizontal
/// (characteristic speed `|cot| > 1e6`): `zeta` is no longer time-like.
const HORIZONTAL_TOL: f64 = 1e-6;

/// Largest number of depth steps of one march.
pub const MAX_STEPS: usize = 20_000_000;

/// A wall at one end of the row.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct WallBc {
    /// Inward normal angle (rad).
    pub alpha: f64,
    /// `psi` on the wall (rad), from `boundary_psi`.
    pub psi: f64,
}

/// Boundary conditions at the two ends of the row.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Ends {
    /// Periodic in `x` (requires `b' = 0`).
    Periodic,
    /// Zero-gradient (transmissive) ends.
    Open,
    /// Walls at `xi = -1` (left) and `xi = +1` (right).
    Walls { left: WallBc, right: WallBc },
    /// Axisymmetric: the axis at `xi = 0` (zero flux: the face has zero area; symmetry
    /// `S_rz = 0` is the limit of the state next to it) and a wall at `xi = 1`.
    AxisWall { right: WallBc },
}

/// One marching problem, validated by the callers in `super`.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Problem {
    pub mat: MohrCoulomb,
    pub branch: Branch,
    /// Cells in the row.
    pub n: usize,
    /// Half-width `b(zeta) = b0 + db * (zeta - z0)` (d).
    pub b0: f64,
    pub db: f64,
    /// Depth of the first row (d): 0 from a free surface; the transition depth for the
    /// lower part of a composite vessel (a hopper under a bin), whose march starts there.
    pub z0: f64,
    pub ends: Ends,
    /// Source `S` of `dU/dzeta + dF/dx = S` (units of `f_g`): `S = -(g_x, g_y)`.
    pub src: (f64, f64),
    /// `psi` taken where `p = 0` on the first row (limit of the state below).
    pub psi0: f64,
    pub cfl: f64,
    pub limiter: Limiter,
    /// Final depth (d), > `z0`.
    pub depth: f64,
    /// Horizontal position of the row centre, for messages: `x = xc + b xi` (d).
    pub xc: f64,
    /// Planar or axisymmetric (`x = r`, `xc = 0`, `xi in [0, 1]`, ends [`Ends::AxisWall`]).
    pub frame: Frame,
    /// Hoop stress of the axisymmetric frame (unused in the plane).
    pub hoop: HoopClosure,
}

/// Result of the march: rows of `(p, psi, jump)` and the wall/force bookkeeping.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Rows {
    pub zeta: Vec<f64>,
    pub p: Vec<f64>,
    pub psi: Vec<f64>,
    pub jump: Vec<f64>,
    /// Per row: (sigma_n, tau) of the left and right walls.
    pub wall: Vec<[f64; 4]>,
    /// Force on the material from the left and right walls (per unit thickness).
    pub wall_force: [[f64; 2]; 2],
    /// `∫ U dx` on the first and last row.
    pub top_force: [f64; 2],
    pub bottom_force: [f64; 2],
    /// Body source `∫∫ w S` and hoop source `∫∫ H` (axisymmetric) integrated with the
    /// scheme's weights.
    pub body_force: [f64; 2],
    pub hoop_force: [f64; 2],
    /// Per stored row: the balance of that row, `∫ w U dx - top - body - hoop + walls`
    /// up to its depth (round-off for a conservative march).
    pub balance: Vec<[f64; 2]>,
    /// `U = (sigma_xy, sigma_yy)` per cell on the last row (`V / (b w)`): the data a
    /// march continuing below it starts from.
    pub last_u: Vec<[f64; 2]>,
}

/// Face fluxes of one row.
struct Fluxes {
    /// `G` on the `n + 1` faces (the ends included).
    gf: Vec<[f64; 2]>,
    /// Largest `|dxi/dzeta|` of the characteristics (for the CFL step).
    speed: f64,
}

impl Problem {
    fn s(&self) -> f64 {
        self.mat.s()
    }
    /// Half-width at depth `z`.
    pub fn b(&self, z: f64) -> f64 {
        self.b0 + self.db * (z - self.z0)
    }
    /// Mapped coordinate of the left end: `-1` (planar), `0` (the axis).
    fn xi_lo(&self) -> f64 {
        match self.frame {
            Frame::Planar => -1.0,
            Frame::Axisymmetric => 0.0,
        }
    }
    fn dxi(&self) -> f64 {
        match self.frame {
            Frame::Planar => 2.0 / self.n as f64,
            Frame::Axisymmetric => 1.0 / self.n as f64,
        }
    }
    /// Mapped centre of cell `i`.
    pub fn xi(&self, i: usize) -> f64 {
        self.xi_lo() + (i as f64 + 0.5) * self.dxi()
    }
    /// Mapped position of face `f` (between cells `f - 1` and `f`).
    fn xi_face(&self, f: usize) -> f64 {
        self.xi_lo() + f as f64 * self.dxi()
    }
    /// The weight `w` at mapped position `xi` and depth `z`: 1 in the plane, `r = b xi` in
    /// the axisymmetric frame.
    fn weight(&self, z: f64, xi: f64) -> f64 {
        match self.frame {
            Frame::Planar => 1.0,
            Frame::Axisymmetric => self.b(z) * xi,
        }
    }
    fn x_at(&self, z: f64, xi: f64) -> f64 {
        self.xc + self.b(z) * xi
    }

    /// `(p, psi)` from `U = (sigma_xy, sigma_yy)` on the problem's branch: the root
    /// `p = (syy -/+ sqrt(s² syy² - cos² phi sxy²)) / cos² phi` (minus: active,
    /// `psi in (eps, pi - eps)`; plus: passive, `psi in (-eps, eps)`).
    /// `U = 0` is accepted only on the first row (`first`), with `psi = psi0`.
    pub fn recover(&self, u: [f64; 2], z: f64, x: f64, first: bool) -> Result<(f64, f64)> {
        self.recover_s(u, z, x, first, self.s())
    }

    /// [`Problem::recover`] with `s = sin(phi)` given (computed once per row).
    fn recover_s(&self, u: [f64; 2], z: f64, x: f64, first: bool, s: f64) -> Result<(f64, f64)> {
        let (sxy, syy) = (u[0], u[1]);
        if first && sxy == 0.0 && syy == 0.0 {
            return Ok((0.0, self.psi0));
        }
        let c2 = 1.0 - s * s;
        let disc = s * s * syy * syy - c2 * sxy * sxy;
        if !(syy.is_finite() && sxy.is_finite()) || syy <= 0.0 || disc < 0.0 {
            return Err(SfrError::Solver(format!(
                "march: no Mohr-Coulomb state at depth zeta = {z:.6} d, x = {x:.6} d: \
                 (sigma_xy, sigma_yy) = ({sxy:.6e}, {syy:.6e}) needs sigma_yy > 0 and \
                 |sigma_xy| <= tan(phi) sigma_yy (the material is not at a real limit state)"
            )));
        }
        let root = disc.sqrt();
        let p = match self.branch {
            Branch::Active => (syy - root) / c2,
            Branch::Passive => (syy + root) / c2,
        };
        if !(p > 0.0) {
            return Err(SfrError::Solver(format!("march: p = {p:.6e} <= 0 at depth zeta = {z:.6} d, x = {x:.6} d")));
        }
        let mut two = (sxy / (p * s)).atan2((p - syy) / (p * s));
        if self.branch == Branch::Active && two < 0.0 {
            two += 2.0 * std::f64::consts::PI;
        }
        Ok((p, 0.5 * two))
    }

    /// Characteristic speeds `dx/dzeta = -cot(psi -/+ eps)` (alpha, beta), or an error
    /// naming the depth where a slip line turns horizontal.
    pub fn speeds(&self, psi: f64, z: f64, x: f64) -> Result<(f64, f64)> {
        let e = self.mat.eps();
        // the alpha and beta slip-line directions
        let (ua, ub) = (unit(psi - e), unit(psi + e));
        let (sa, ca, sb, cb) = (ua.y, ua.x, ub.y, ub.x);
        if sa.abs() < HORIZONTAL_TOL || sb.abs() < HORIZONTAL_TOL {
            return Err(SfrError::Solver(format!(
                "march: a slip line is horizontal at depth zeta = {z:.6} d, x = {x:.6} d \
                 (psi = {:.4} deg, slip lines at {:.4} and {:.4} deg): depth is not \
                 time-like there, the march cannot continue",
                psi.to_degrees(),
                (psi - e).to_degrees(),
                (psi + e).to_degrees()
            )));
        }
        Ok((-ca / sa, -cb / sb))
    }

    /// `U = (sigma_xy, sigma_yy)` and `F = (-sigma_xx, -sigma_xy)` of `(p, psi)`, with
    /// `s = sin(phi)` given (computed once per row: the stress is `mat.sigma(p, psi)`).
    fn u_f(&self, p: f64, psi: f64, s: f64) -> ([f64; 2], [f64; 2]) {
        let (sxx, syy, sxy) = components(&limit_stress(p, s, psi));
        ([sxy, syy], [-sxx, -sxy])
    }

    /// Wall state `(p_w, psi_w)` from the interior face state `(p, psi)`: `psi_w` fixed
    /// by the wall friction, `p_w` from the Riemann invariant of the family that reaches
    /// the wall from the interior (`ln p - 2 mu psi` along alpha, `ln p + 2 mu psi`
    /// along beta). `side = -1` left wall, `+1` right wall; `wall_speed` = `dx/dzeta`
    /// of the wall: the wall sits at `x = xc + side b(zeta)`, so it is `side b'` (a
    /// hopper's right wall, `b' = -tan theta_w`, moves to `-x` with depth). A family
    /// reaches the wall from the interior when its speed relative to the wall points out
    /// through it, `side (lambda - wall_speed) > 0`.
    pub(crate) fn wall_state(&self, wall: &WallBc, p: f64, psi: f64, side: f64, z: f64, x: f64) -> Result<(f64, f64)> {
        let wall_speed = side * self.db;
        let (la, lb) = self.speeds(psi, z, x)?;
        let (ra, rb) = (side * (la - wall_speed), side * (lb - wall_speed));
        let (family_alpha, rel) = if ra >= rb { (true, ra) } else { (false, rb) };
        if !(rel > 0.0) {
            return Err(SfrError::Solver(format!(
                "march: no slip line reaches the wall at depth zeta = {z:.6} d, x = {x:.6} d \
                 (psi = {:.4} deg): the wall data are not a well-posed boundary condition",
                psi.to_degrees()
            )));
        }
        let psi_w = unwrap_pi(wall.psi, psi);
        let mu = self.mat.mu();
        let k = if family_alpha { 2.0 * mu } else { -2.0 * mu };
        let p_w = p * (k * (psi_w - psi)).exp();
        self.speeds(psi_w, z, x)?;
        Ok((p_w, psi_w))
    }

    /// Mapped flux `G = F - xi b' U` of a state.
    fn g(&self, u: [f64; 2], f: [f64; 2], xi: f64) -> [f64; 2] {
        [f[0] - xi * self.db * u[0], f[1] - xi * self.db * u[1]]
    }

    /// Limited slope of a primitive variable from its two differences.
    fn slope(&self, dm: f64, dp: f64) -> f64 {
        if dm * dp <= 0.0 {
            return 0.0;
        }
        let sg = dm.signum();
        let (a, b) = (dm.abs(), dp.abs());
        sg * match self.limiter {
            Limiter::Minmod => a.min(b),
            Limiter::MonotonizedCentral => (2.0 * a).min(2.0 * b).min(0.5 * (a + b)),
        }
    }

    /// `(p, psi)` of cell `i` from its conserved `V = b w U` at depth `z`.
    /// `s = sin(phi)`.
    fn recover_cell(&self, v: [f64; 2], z: f64, i: usize, first: bool, s: f64) -> Result<(f64, f64)> {
        let bw = self.b(z) * self.weight(z, self.xi(i));
        self.recover_s([v[0] / bw, v[1] / bw], z, self.x_at(z, self.xi(i)), first, s)
    }

    /// Recovers every cell of a row (`V / b`), in cell order for errors.
    fn recover_row(&self, v: &[[f64; 2]], z: f64, first: bool) -> Result<Vec<(f64, f64)>> {
        let (mut w, s) = (vec![(0.0, 0.0); self.n], self.s());
        fill(&mut w, |i| self.recover_cell(v[i], z, i, first, s))?;
        Ok(w)
    }

    /// Limited slopes of `(p, psi)` of cell `i` (zero in wall/open end cells).
    fn slopes_at(&self, w: &[(f64, f64)], i: usize) -> (f64, f64) {
        let n = self.n;
        let (im, ip) = match self.ends {
            Ends::Periodic => ((i + n - 1) % n, (i + 1) % n),
            _ if i == 0 || i + 1 == n => return (0.0, 0.0),
            _ => (i - 1, i + 1),
        };
        (self.slope(w[i].0 - w[im].0, w[ip].0 - w[i].0), self.slope(w[i].1 - w[im].1, w[ip].1 - w[i].1))
    }

    /// Wall flux `G` and the wall stresses `(sigma_n, tau)` from a face state.
    fn wall_flux(&self, wall: &WallBc, p: f64, psi: f64, side: f64, z: f64) -> Result<([f64; 2], f64, f64, f64)> {
        let xi = side;
        let x = self.x_at(z, xi);
        let (p_w, psi_w) = self.wall_state(wall, p, psi, side, z, x)?;
        let (u, f) = self.u_f(p_w, psi_w, self.s());
        let (la, lb) = self.speeds(psi_w, z, x)?;
        let rel = (la - xi * self.db).abs().max((lb - xi * self.db).abs());
        let (sigma_n, tau) = plane_tractions(p_w, self.s(), psi_w, wall.alpha);
        let (g, wt) = (self.g(u, f, xi), self.weight(z, xi));
        Ok(([wt * g[0], wt * g[1]], sigma_n, tau, rel))
    }

    /// Wall stresses `[sigma_n_l, tau_l, sigma_n_r, tau_r]` of a recovered row.
    fn wall_row(&self, w: &[(f64, f64)], z: f64) -> Result<[f64; 4]> {
        match self.ends {
            Ends::Walls { left, right } => {
                let n = self.n;
                let (_, sl, tl, _) = self.wall_flux(&left, w[0].0, w[0].1, -1.0, z)?;
                let (_, sr, tr, _) = self.wall_flux(&right, w[n - 1].0, w[n - 1].1, 1.0, z)?;
                Ok([sl, tl, sr, tr])
            }
            Ends::AxisWall { right } => {
                let n = self.n;
                let (_, sr, tr, _) = self.wall_flux(&right, w[n - 1].0, w[n - 1].1, 1.0, z)?;
                Ok([0.0, 0.0, sr, tr])
            }
            _ => Ok([0.0; 4]),
        }
    }

    /// Face fluxes `G` of a recovered row at depth `z` and the largest mapped speed: every
    /// interior face (between cells `f - 1` and `f`) independent of the others (in
    /// parallel on long rows), then the two end faces.
    fn fluxes(&self, w: &[(f64, f64)], z: f64) -> Result<Fluxes> {
        let (n, b, s) = (self.n, self.b(z), self.s());
        // Interior face f, f = 1..n-1; periodic adds f = 0 (= n).
        let face = |f: usize| -> Result<([f64; 2], f64)> {
            let (il, ir) = if f == 0 { (n - 1, 0) } else { (f - 1, f) };
            let xi = self.xi_face(f);
            let x = self.x_at(z, xi);
            let (sll, slr) = (self.slopes_at(w, il), self.slopes_at(w, ir));
            let (pl, ql) = (w[il].0 + 0.5 * sll.0, w[il].1 + 0.5 * sll.1);
            let (pr, qr) = (w[ir].0 - 0.5 * slr.0, w[ir].1 - 0.5 * slr.1);
            let (ul, fl) = self.u_f(pl, ql, s);
            let (ur, fr) = self.u_f(pr, qr, s);
            let (a1, b1) = self.speeds(ql, z, x)?;
            let (a2, b2) = self.speeds(qr, z, x)?;
            let sh = xi * self.db;
            let a = (a1 - sh).abs().max((b1 - sh).abs()).max((a2 - sh).abs()).max((b2 - sh).abs());
            let (gl, gr) = (self.g(ul, fl, xi), self.g(ur, fr, xi));
            let wt = self.weight(z, xi);
            let flux = [
                wt * (0.5 * (gl[0] + gr[0]) - 0.5 * a * (ur[0] - ul[0])),
                wt * (0.5 * (gl[1] + gr[1]) - 0.5 * a * (ur[1] - ul[1])),
            ];
            Ok((flux, a / b))
        };
        let mut gf = vec![[0.0; 2]; n + 1];
        let mut sp = vec![0.0; n + 1];
        for_cells(&mut gf[1..n], &mut sp[1..n], |k, g, s| {
            (*g, *s) = face(k + 1)?;
            Ok(())
        })?;
        // max is exact: the same for any split of the row
        let mut speed = sp.iter().fold(0.0f64, |m, &a| m.max(a));
        match self.ends {
            Ends::Periodic => {
                let (g, a) = face(0)?;
                gf[0] = g;
                gf[n] = g;
                speed = speed.max(a);
            }
            Ends::Open => {
                for (f, i, xi) in [(0, 0, -1.0), (n, n - 1, 1.0)] {
                    let (u, fl) = self.u_f(w[i].0, w[i].1, s);
                    gf[f] = self.g(u, fl, xi);
                    let (la, lb) = self.speeds(w[i].1, z, self.x_at(z, xi))?;
                    let sh = xi * self.db;
                    speed = speed.max((la - sh).abs().max((lb - sh).abs()) / b);
                }
            }
            Ends::Walls { left, right } => {
                let (gl, _, _, al) = self.wall_flux(&left, w[0].0, w[0].1, -1.0, z)?;
                let (gr, _, _, ar) = self.wall_flux(&right, w[n - 1].0, w[n - 1].1, 1.0, z)?;
                gf[0] = gl;
                gf[n] = gr;
                speed = speed.max(al / b).max(ar / b);
            }
            Ends::AxisWall { right } => {
                // the axis face has zero area: gf[0] stays 0
                let (gr, _, _, ar) = self.wall_flux(&right, w[n - 1].0, w[n - 1].1, 1.0, z)?;
                gf[n] = gr;
                speed = speed.max(ar / b);
            }
        }
        Ok(Fluxes { gf, speed })
    }

    /// `dV/dzeta` of cell `i` of the semi-discrete scheme at depth `z` from the face
    /// fluxes and the recovered row.
    fn cell_rhs(&self, gf: &[[f64; 2]], w: &[(f64, f64)], z: f64, i: usize) -> [f64; 2] {
        let dxi = self.dxi();
        let b = self.b(z);
        match self.frame {
            Frame::Planar => {
                let src = [b * self.src.0, b * self.src.1];
                [-(gf[i + 1][0] - gf[i][0]) / dxi + src[0], -(gf[i + 1][1] - gf[i][1]) / dxi + src[1]]
            }
            Frame::Axisymmetric => {
                let bw = b * self.weight(z, self.xi(i));
                let src = [bw * self.src.0, bw * self.src.1];
                // hoop source b H = (-b sigma_theta, 0), regular on the axis
                let h = -b * self.hoop.hoop_stress(&self.mat, w[i].0);
                [-(gf[i + 1][0] - gf[i][0]) / dxi + src[0] + h, -(gf[i + 1][1] - gf[i][1]) / dxi + src[1]]
            }
        }
    }

    /// `∑ b w S dxi` and `∑ b H dxi` of the right-hand side at depth `z` (summed in cell
    /// order: the same on any number of threads).
    fn sources(&self, w: &[(f64, f64)], z: f64) -> ([f64; 2], [f64; 2]) {
        let (n, dxi, b) = (self.n, self.dxi(), self.b(z));
        let (mut body, mut hoop) = ([0.0; 2], [0.0; 2]);
        match self.frame {
            Frame::Planar => {
                let src = [b * self.src.0, b * self.src.1];
                body = [n as f64 * dxi * src[0], n as f64 * dxi * src[1]];
            }
            Frame::Axisymmetric => {
                for (i, c) in w.iter().enumerate() {
                    let bw = b * self.weight(z, self.xi(i));
                    body[0] += bw * self.src.0 * dxi;
                    body[1] += bw * self.src.1 * dxi;
                    hoop[0] += -b * self.hoop.hoop_stress(&self.mat, c.0) * dxi;
                }
            }
        }
        (body, hoop)
    }

    /// Per-cell jump indicator of a recovered row: the largest jump of any stress
    /// component across the cell's two faces, divided by the cell's `p`.
    fn jump_row(&self, w: &[(f64, f64)]) -> Result<Vec<f64>> {
        let (n, s) = (self.n, self.s());
        let mut sig = vec![(0.0, 0.0, 0.0); n];
        fill(&mut sig, |i| Ok(components(&limit_stress(w[i].0, s, w[i].1))))?;
        let d =
            |a: (f64, f64, f64), b: (f64, f64, f64)| (a.0 - b.0).abs().max((a.1 - b.1).abs()).max((a.2 - b.2).abs());
        let mut jump = vec![0.0; n];
        fill(&mut jump, |i| {
            let nb: [Option<usize>; 2] = match self.ends {
                Ends::Periodic => [Some((i + n - 1) % n), Some((i + 1) % n)],
                _ => [i.checked_sub(1), (i + 1 < n).then_some(i + 1)],
            };
            let m = nb.iter().flatten().map(|&k| d(sig[i], sig[k])).fold(0.0, f64::max);
            Ok(if w[i].0 > 0.0 { m / w[i].0 } else { 0.0 })
        })?;
        Ok(jump)
    }

    /// Initial conserved row `V = b w U` from `U` at `zeta = z0`.
    fn initial(&self, u0: &[[f64; 2]]) -> Vec<[f64; 2]> {
        let b = self.b(self.z0);
        u0.iter()
            .enumerate()
            .map(|(i, u)| {
                let bw = b * self.weight(self.z0, self.xi(i));
                [bw * u[0], bw * u[1]]
            })
            .collect()
    }

    /// Marches from `zeta = z0` (initial `U` per cell) to `zeta = depth`, keeping every
    /// row.
    #[allow(dead_code)]
    pub fn march(&self, u0: &[[f64; 2]]) -> Result<Rows> {
        self.march_keeping(u0, None)
    }

    /// As [`Problem::march`], keeping only the first and last rows and, for each depth
    /// of `keep` (sorted ascending), the two consecutive rows whose depths bracket it
    /// (`keep = None`: every row). Interpolation between the kept rows at those depths
    /// is then identical to interpolation in the full march. Every row is still
    /// recovered and its wall state checked: a march fails exactly where it would
    /// keeping every row.
    ///
    /// Within a row the explicit scheme is parallel: each interior face flux needs the
    /// recovered cells on either side (and their neighbours, for the slopes), each new
    /// cell only its two faces. Sequential, and cheap: the steps themselves (a row needs
    /// the one above it, and its step the largest speed of that row), the two end faces
    /// (one wall state each), and the sums in cell order (`∫ U dx`, the axisymmetric body
    /// and hoop sources), kept in order so that the bits do not depend on the threads.
    pub fn march_keeping(&self, u0: &[[f64; 2]], keep: Option<&[f64]>) -> Result<Rows> {
        let n = self.n;
        let dxi = self.dxi();
        let mut v = self.initial(u0);
        let mut z = self.z0;
        let mut rows = Rows {
            zeta: Vec::new(),
            p: Vec::new(),
            psi: Vec::new(),
            jump: Vec::new(),
            wall: Vec::new(),
            wall_force: [[0.0; 2]; 2],
            top_force: sum_row(&v, dxi),
            bottom_force: [0.0; 2],
            body_force: [0.0; 2],
            hoop_force: [0.0; 2],
            balance: Vec::new(),
            last_u: Vec::new(),
        };
        let w0 = self.recover_row(&v, z, true)?;
        let wr0 = self.wall_row(&w0, z)?;
        self.store(&mut rows, &w0, wr0, z, [0.0; 2])?;
        // the previous row (and whether it is stored), kept until the next row says
        // whether a requested depth lies between them
        // (recovered row, wall stresses, stored, balance)
        type Prev = (Vec<(f64, f64)>, [f64; 4], bool, [f64; 2]);
        let mut prev: Prev = (w0, wr0, true, [0.0; 2]);
        let wanted = |a: f64, b: f64| match keep {
            None => true,
            Some(d) => {
                let i = d.partition_point(|&x| x < a);
                i < d.len() && d[i] <= b
            }
        };
        // `w`: the recovered current row `v` at `z` (the recovery the next step starts from)
        let mut w = prev.0.clone();
        let (mut v1, mut w1) = (vec![[0.0; 2]; n], vec![(0.0, 0.0); n]);
        let s = self.s();
        for _ in 0..MAX_STEPS {
            crate::cancel::check()?; // between marched rows
            if z >= self.depth {
                rows.bottom_force = sum_row(&v, dxi);
                let b = self.b(z);
                rows.last_u = (0..n)
                    .map(|i| {
                        let bw = b * self.weight(z, self.xi(i));
                        [v[i][0] / bw, v[i][1] / bw]
                    })
                    .collect();
                return Ok(rows);
            }
            // Heun's predictor: every cell of the new row depends only on the faces of the
            // current one, so the cells (and their recovery) run in parallel.
            let f1 = self.fluxes(&w, z)?;
            let mut dz = self.cfl * dxi / f1.speed.max(f64::MIN_POSITIVE);
            if !(dz.is_finite() && dz > 1e-14 * (self.depth - self.z0)) {
                return Err(SfrError::Solver(format!("march: depth step {dz:e} d collapsed at zeta = {z:.6} d")));
            }
            let last = z + dz >= self.depth * (1.0 - 1e-12);
            if last {
                dz = self.depth - z;
            }
            let z1 = if last { self.depth } else { z + dz };
            for_cells(&mut v1, &mut w1, |i, v1i, w1i| {
                let d = self.cell_rhs(&f1.gf, &w, z, i);
                *v1i = [v[i][0] + dz * d[0], v[i][1] + dz * d[1]];
                *w1i = self.recover_cell(*v1i, z1, i, false, s)?;
                Ok(())
            })?;
            // the corrector, the same way
            let f2 = self.fluxes(&w1, z1)?;
            let (s1, s2) = (self.sources(&w, z), self.sources(&w1, z1));
            for_cells(&mut v, &mut w, |i, vi, wi| {
                let d = self.cell_rhs(&f2.gf, &w1, z1, i);
                for c in 0..2 {
                    vi[c] = 0.5 * (vi[c] + v1[i][c] + dz * d[c]);
                }
                *wi = self.recover_cell(*vi, z1, i, false, s)?;
                Ok(())
            })?;
            for c in 0..2 {
                rows.wall_force[0][c] -= 0.5 * dz * (f1.gf[0][c] + f2.gf[0][c]);
                rows.wall_force[1][c] += 0.5 * dz * (f1.gf[n][c] + f2.gf[n][c]);
                rows.body_force[c] += 0.5 * dz * (s1.0[c] + s2.0[c]);
                rows.hoop_force[c] += 0.5 * dz * (s1.1[c] + s2.1[c]);
            }
            let now = sum_row(&v, dxi);
            let bal: [f64; 2] = std::array::from_fn(|c| {
                now[c] - rows.top_force[c] - rows.body_force[c] - rows.hoop_force[c]
                    + rows.wall_force[0][c]
                    + rows.wall_force[1][c]
            });
            let z0 = z;
            z = z1;
            let wr = self.wall_row(&w, z)?;
            let need = wanted(z0, z);
            if need && !prev.2 {
                self.store(&mut rows, &prev.0, prev.1, z0, prev.3)?;
            }
            let stored = need || last;
            if stored {
                self.store(&mut rows, &w, wr, z, bal)?;
            }
            // the row itself only if it may still be stored (by the next row's depth)
            prev.0.clear();
            if !stored {
                prev.0.extend_from_slice(&w);
            }
            (prev.1, prev.2, prev.3) = (wr, stored, bal);
        }
        Err(SfrError::Solver(format!("march: more than {MAX_STEPS} depth steps before zeta = {} d", self.depth)))
    }

    fn store(&self, rows: &mut Rows, w: &[(f64, f64)], wr: [f64; 4], z: f64, balance: [f64; 2]) -> Result<()> {
        rows.zeta.push(z);
        rows.balance.push(balance);
        rows.p.extend(w.iter().map(|c| c.0));
        rows.psi.extend(w.iter().map(|c| c.1));
        rows.jump.extend(self.jump_row(w)?);
        rows.wall.push(wr);
        Ok(())
    }

    /// Rows a march keeping every row would produce, planned from the first depth step
    /// (the characteristic speeds of the initial row; the estimate used by the memory
    /// guard, [`crate::memory::march_bytes`]).
    pub fn planned_rows(&self, u0: &[[f64; 2]]) -> Result<usize> {
        let v = self.initial(u0);
        let w = self.recover_row(&v, self.z0, true)?;
        let dz = self.cfl * self.dxi() / self.fluxes(&w, self.z0)?.speed.max(f64::MIN_POSITIVE);
        // the mapped speeds scale like 1 / b(zeta): a narrowing row (hopper) takes
        // steps shrinking with its half-width, int_0^depth b0 / b(z) dz in all
        let (b0, b1) = (self.b(self.z0), self.b(self.depth));
        let span = self.depth - self.z0;
        let depth = if self.db != 0.0 && b1 > 0.0 { b0 * (b0 / b1).ln() / -self.db } else { span };
        let rows = (depth / dz).ceil() + 2.0;
        Ok(if rows.is_finite() && rows < MAX_STEPS as f64 { rows as usize } else { MAX_STEPS })
    }
}

/// Cells per parallel task.
const CHUNK: usize = 256;

/// Calls `f(i, &mut a[i], &mut b[i])` for every cell `i` (`a`, `b` of one length): in
/// parallel tasks of [`CHUNK`] cells on rows of at least [`PAR_MIN`] cells, else in
/// order. Every cell is written by one call, so the result does not depend on the
/// threads; the error returned is the first in cell order.
fn for_cells<A: Send, B: Send>(
    a: &mut [A],
    b: &mut [B],
    f: impl Fn(usize, &mut A, &mut B) -> Result<()> + Sync,
) -> Result<()> {
    let task = |(c, (ca, cb)): (usize, (&mut [A], &mut [B]))| -> Result<()> {
        for (k, (x, y)) in ca.iter_mut().zip(cb.iter_mut()).enumerate() {
            f(c * CHUNK + k, x, y)?;
        }
        Ok(())
    };
    if a.len() >= PAR_MIN {
        let res: Vec<Result<()>> = a.par_chunks_mut(CHUNK).zip(b.par_chunks_mut(CHUNK)).enumerate().map(task).collect();
        res.into_iter().collect()
    } else {
        a.chunks_mut(CHUNK).zip(b.chunks_mut(CHUNK)).enumerate().try_for_each(task)
    }
}

/// `out[i] = f(i)` for every cell (see [`for_cells`]).
fn fill<T: Send>(out: &mut [T], f: impl Fn(usize) -> Result<T> + Sync) -> Result<()> {
    let mut none = vec![(); out.len()];
    for_cells(out, &mut none, |i, o, _| {
        *o = f(i)?;
        Ok(())
    })
}

/// `∑ V dxi = ∫ U dx` of a row.
fn sum_row(v: &[[f64; 2]], dxi: f64) -> [f64; 2] {
    let mut s = [0.0; 2];
    for c in v {
        s[0] += c[0] * dxi;
        s[1] += c[1] * dxi;
    }
    s
}

#[cfg(test)]
mod par_tests {
    use super::*;

    #[test]
    fn the_first_error_in_cell_order_is_returned_on_any_pool() {
        // errors in three tasks (cells 700, 701 and 1500; tasks of CHUNK cells)
        let f = |i: usize| {
            if i == 700 || i == 701 || i == 1500 {
                Err(SfrError::Solver(format!("cell {i}")))
            } else {
                Ok(2 * i)
            }
        };
        for threads in [1, 2, 3] {
            let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
            let mut out = vec![0; 2000];
            let e = pool.install(|| fill(&mut out, f)).unwrap_err();
            assert!(matches!(&e, SfrError::Solver(m) if m == "cell 700"), "{threads} threads: {e}");
            // cells before the first failing one, and tasks without errors, are written
            assert!(out[..700].iter().enumerate().all(|(i, &o)| o == 2 * i) && out[1999] == 3998);
            let mut ok = vec![0; 2000];
            pool.install(|| fill(&mut ok, |i| Ok(i + 1))).unwrap();
            assert!(ok.iter().enumerate().all(|(i, &o)| o == i + 1));
        }
        // short rows run in order
        let mut short = vec![0; PAR_MIN - 1];
        assert!(fill(&mut short, |i| if i == 3 { Err(SfrError::Solver("three".into())) } else { Ok(1) }).is_err());
        assert_eq!(short[..4], [1, 1, 1, 0]);
    }
}
