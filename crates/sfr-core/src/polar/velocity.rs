//! `u*` on a tensor grid: face and cell velocities, the wall velocity.

use super::*;
use rayon::prelude::*;

/// The local basis `(e_s, e_t)` of a column, Cartesian components.
pub(crate) type Basis = ((f64, f64), (f64, f64));

/// The local basis of every column ([`TensorGrid::basis`], once per column).
pub(crate) fn column_bases(g: &TensorGrid) -> Vec<Basis> {
    (0..g.nt).map(|j| g.basis(j)).collect()
}

/// `u* = -L_s J` on the faces of a tensor grid (same layout as [`Fluxes2d`]); velocities
/// in the units of the flux times `L_s` (normalised by the caller).
#[derive(Debug, Clone, PartialEq)]
pub struct FaceVelocity2d {
    /// `u*_s` on `s`-faces.
    pub us: Vec<f64>,
    /// `u*_t` on `t`-faces.
    pub ut: Vec<f64>,
}

/// Cell-centred velocity components.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct CellVelocity {
    /// Normal component `u_s` (polar `u_r`, planar `u_y`).
    pub us: Vec<f64>,
    /// Tangential component `u_t` (polar `u_theta`, planar `u_x`).
    pub ut: Vec<f64>,
    /// Cartesian `u_x`.
    pub ux: Vec<f64>,
    /// Cartesian `u_y`.
    pub uy: Vec<f64>,
}

impl FaceVelocity2d {
    /// `u* = -L_s J`.
    pub fn from_fluxes(f: &Fluxes2d, spot_size: f64) -> Self {
        FaceVelocity2d {
            us: f.js.par_iter().map(|j| -spot_size * j).collect(),
            ut: f.jt.par_iter().map(|j| -spot_size * j).collect(),
        }
    }

    /// Cell-centred components: means of opposite faces, and their Cartesian form.
    pub fn cell_centred(&self, g: &TensorGrid) -> CellVelocity {
        let (nt, ntf) = (g.nt, g.nt_faces());
        let mut v = CellVelocity {
            us: vec![0.0; g.len()],
            ut: vec![0.0; g.len()],
            ux: vec![0.0; g.len()],
            uy: vec![0.0; g.len()],
        };
        v.us.par_chunks_mut(nt).zip(v.ut.par_chunks_mut(nt)).enumerate().for_each(|(i, (rs, rt))| {
            for j in 0..nt {
                rs[j] = 0.5 * (self.us[i * nt + j] + self.us[(i + 1) * nt + j]);
                let jp = if g.periodic { (j + 1) % nt } else { j + 1 };
                rt[j] = 0.5 * (self.ut[i * ntf + j] + self.ut[i * ntf + jp]);
            }
        });
        v.fill_cartesian(g);
        v
    }

    /// Discrete divergence per cell with the metric: the net outward flux of `u*`
    /// through the cell's faces (times their lengths) over the cell volume (1/time).
    pub fn divergence(&self, g: &TensorGrid) -> Vec<f64> {
        let (nt, ntf, hs, ht) = (g.nt, g.nt_faces(), g.hs(), g.ht());
        let mut d = vec![0.0; g.len()];
        d.par_chunks_mut(nt).enumerate().for_each(|(i, row)| {
            let (llo, lhi, vol) = (g.g(g.sf(i)) * ht, g.g(g.sf(i + 1)) * ht, g.volume(i));
            for (j, dv) in row.iter_mut().enumerate() {
                let jp = if g.periodic { (j + 1) % nt } else { j + 1 };
                let net = self.us[(i + 1) * nt + j] * lhi - self.us[i * nt + j] * llo
                    + (self.ut[i * ntf + jp] - self.ut[i * ntf + j]) * hs;
                *dv = net / vol;
            }
        });
        d
    }
}

impl CellVelocity {
    /// Fills `ux, uy` from `us, ut`.
    pub fn fill_cartesian(&mut self, g: &TensorGrid) {
        self.ux.resize(g.len(), 0.0);
        self.uy.resize(g.len(), 0.0);
        let bases = column_bases(g);
        let nt = g.nt;
        let (us, ut) = (&self.us, &self.ut);
        self.ux.par_chunks_mut(nt).zip(self.uy.par_chunks_mut(nt)).enumerate().for_each(|(i, (rx, ry))| {
            for (j, &(es, et)) in bases.iter().enumerate() {
                let k = i * nt + j;
                rx[j] = us[k] * es.0 + ut[k] * et.0;
                ry[j] = us[k] * es.1 + ut[k] * et.1;
            }
        });
    }

    /// Largest `|u|` over the cells.
    pub fn max_abs(&self) -> f64 {
        self.ux.par_iter().zip(&self.uy).map(|(x, y)| x * x + y * y).reduce(|| 0.0, f64::max).sqrt()
    }
}

/// Unconvolved velocity at the two `s`-walls, per column: `(u_s, u_t)` at `s_lo` and at
/// `s_hi`. `u_s = -L_s J_s` of the boundary face; `u_t = -L_s (d_t rho_w - (L_s/2)
/// d rho_w/(g dt))` with `rho_w` the log-linear extrapolation of the first two cells (as
/// [`crate::oned`]) and `d_t` the exact wall drift if given, else extrapolated linearly.
#[derive(Debug, Clone, PartialEq)]
pub struct WallVelocity {
    /// `(u_s, u_t)` per column at `s_lo`.
    pub lo: Vec<(f64, f64)>,
    /// `(u_s, u_t)` per column at `s_hi`.
    pub hi: Vec<(f64, f64)>,
}

/// Log-linear extrapolation to the face from the first (`r0`) and second (`r1`) cells.
pub(crate) fn extrapolate(r0: f64, r1: f64) -> f64 {
    if r0 > 0.0 && r1 > 0.0 {
        r0 * (r0 / r1).sqrt()
    } else {
        1.5 * r0 - 0.5 * r1
    }
}

impl WallVelocity {
    /// From a solution of `spot`.
    pub fn new(spot: &Spot2d<'_>, sol: &Spot2dSolution) -> Self {
        let g = spot.grid;
        let (ns, nt) = (g.ns, g.nt);
        let (ls, diff) = (spot.spot_size, 0.5 * spot.spot_size);
        let side = |hi: bool| -> Vec<(f64, f64)> {
            let (c0, c1) = if hi { (ns - 1, ns - 2) } else { (0, 1) };
            let sw = if hi { g.s_hi } else { g.s_lo };
            let rho_w: Vec<f64> = (0..nt).map(|j| extrapolate(sol.rho[g.idx(c0, j)], sol.rho[g.idx(c1, j)])).collect();
            (0..nt)
                .map(|j| {
                    let dt = match &spot.drift.wall_dt {
                        Some((a, b)) => {
                            if hi {
                                b[j]
                            } else {
                                a[j]
                            }
                        }
                        None => 1.5 * spot.drift.dt[g.idx(c0, j)] - 0.5 * spot.drift.dt[g.idx(c1, j)],
                    };
                    let drho = if g.periodic {
                        (rho_w[(j + 1) % nt] - rho_w[(j + nt - 1) % nt]) / (2.0 * g.ht())
                    } else if j == 0 {
                        (rho_w[1] - rho_w[0]) / g.ht()
                    } else if j == nt - 1 {
                        (rho_w[nt - 1] - rho_w[nt - 2]) / g.ht()
                    } else {
                        (rho_w[j + 1] - rho_w[j - 1]) / (2.0 * g.ht())
                    };
                    let us = -ls * sol.fluxes.js[if hi { ns * nt + j } else { j }];
                    (us, -ls * (dt * rho_w[j] - diff * drho / g.g(sw)))
                })
                .collect()
        };
        WallVelocity { lo: side(false), hi: side(true) }
    }

    /// Mean tangential velocity over the columns at `s_lo` and at `s_hi`.
    pub fn mean_t(&self) -> (f64, f64) {
        let m = |v: &[(f64, f64)]| v.iter().map(|p| p.1).sum::<f64>() / v.len().max(1) as f64;
        (m(&self.lo), m(&self.hi))
    }
}
