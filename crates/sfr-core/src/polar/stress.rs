//! Stress sources of a tensor-grid flow ([`TensorStress`]) and the drift they give
//! ([`Drift2d`]).
//!
//! - [`TensorStress::Exact`]: a closed-form state depending on `s` only ([`ExactState`]),
//!   whose drift is evaluated exactly at the cell centres and (with [`FaceDrift::Exact`])
//!   on the `s`-faces and walls, as in the 1D reductions of [`crate::oned`].
//! - [`TensorStress::Field`]: a gridded `(p, psi)` per cell ([`StressField`], `psi` from
//!   the lab `+x` as on Cartesian grids) and a uniform body force: the drift of theory §3
//!   by the Cartesian formula ([`drift_at`]) with `grad p` in the grid's metric,
//!   `grad p = (dp/ds) e_s + (1/g(s)) (dp/dt) e_t` ([`tensor_gradient`]), turned into lab
//!   components with the cell's basis, and the drift turned back into `(e_s, e_t)`.

use super::sfr::FaceDrift;
use super::{Drift2d, Metric, TensorGrid};
use crate::drift::drift_at;
use crate::error::{all_finite, Result, SfrError};
use crate::oned::{couette_drift, plate_drift};
use crate::stress::exact::{CouetteState, PlateDragState};
use crate::stress::{MohrCoulomb, StressField};

/// A closed-form stress state depending on `s` only (the presets' states, theory §2).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ExactState {
    /// Annular Couette about the origin ([`CouetteState`]): polar grids with `s_lo >= r_w`.
    Couette(CouetteState),
    /// Plate drag with the plate at `y = 0` ([`PlateDragState`]): planar grids with
    /// `s_hi <= 0`.
    PlateDrag(PlateDragState),
}

impl ExactState {
    /// The material.
    pub fn material(&self) -> MohrCoulomb {
        match self {
            ExactState::Couette(st) => st.mat,
            ExactState::PlateDrag(st) => st.mat,
        }
    }

    /// The body force of the state (units of `f_g`, lab frame): none (Couette) or
    /// gravity `(0, -1)` (plate drag).
    pub fn body(&self) -> (f64, f64) {
        match self {
            ExactState::Couette(_) => (0.0, 0.0),
            ExactState::PlateDrag(_) => (0.0, -1.0),
        }
    }

    /// Checks that the grid lies where the state is defined.
    pub fn check(&self, g: &TensorGrid) -> Result<()> {
        match self {
            ExactState::Couette(st) => {
                if g.metric != Metric::Polar {
                    return Err(SfrError::invalid("grid", "planar", "a polar grid for the Couette state"));
                }
                if g.s_lo < st.r_w {
                    return Err(SfrError::invalid(
                        "r_in",
                        g.s_lo,
                        format!(">= r_w = {} (the Couette state's wall)", st.r_w),
                    ));
                }
            }
            ExactState::PlateDrag(_) => {
                if g.metric != Metric::Planar {
                    return Err(SfrError::invalid("grid", "polar", "a planar grid for the plate-drag state"));
                }
                if g.s_hi > 0.0 {
                    return Err(SfrError::invalid("y_hi", g.s_hi, "<= 0 (the plate is at y = 0, the bed below)"));
                }
            }
        }
        Ok(())
    }

    /// The exact drift `(d_s, d_t)` at `s` ([`couette_drift`]; [`plate_drift`] in `(e_y, e_x)`).
    pub fn drift(&self, s: f64) -> Result<(f64, f64)> {
        match self {
            ExactState::Couette(st) => couette_drift(&st.mat, st.at_radius(s.max(st.r_w))?.1),
            ExactState::PlateDrag(st) => {
                let (dd, dx) = plate_drift(&st.mat, st.at_depth((-s).max(0.0))?.1)?;
                Ok((-dd, dx))
            }
        }
    }

    /// `(p, psi)` at the cell centres (lab frame, `psi` from `+x`; flat `i * nt + j`).
    pub fn sample(&self, g: &TensorGrid) -> Result<StressField> {
        self.check(g)?;
        let (mut p, mut psi) = (Vec::with_capacity(g.len()), Vec::with_capacity(g.len()));
        for i in 0..g.ns {
            crate::cancel::check()?;
            for j in 0..g.nt {
                let (x, y) = g.centre(i, j);
                let (a, b) = match self {
                    ExactState::Couette(st) => st.at(x, y)?,
                    ExactState::PlateDrag(st) => st.at(x, y)?,
                };
                p.push(a);
                psi.push(b);
            }
        }
        Ok(StressField { p, psi })
    }
}

/// The stress source of a tensor-grid flow.
#[derive(Debug, Clone, PartialEq)]
pub enum TensorStress {
    /// A closed-form state depending on `s` only: exact drift.
    Exact(ExactState),
    /// A gridded stress field per cell and a uniform body force (units of `f_g`, lab
    /// frame): the drift of theory §3 with `grad p` in the grid's metric.
    Field {
        /// Material.
        mat: MohrCoulomb,
        /// `(p, psi)` per cell, flat `i * nt + j`, `psi` from the lab `+x`.
        field: StressField,
        /// Body force (gravity `(0, -1)`).
        body: (f64, f64),
    },
}

impl TensorStress {
    /// The drift on grid `g` with face rule `faces`, and the number of cells where it is
    /// undefined (`sigma F_net = 0`: `d = 0` there). A gridded field has no exact face
    /// values: it needs [`FaceDrift::CellMean`].
    pub fn drift(&self, g: &TensorGrid, faces: FaceDrift) -> Result<(Drift2d, usize)> {
        match self {
            TensorStress::Exact(st) => {
                st.check(g)?;
                Ok((drift_1d(g, faces, &|s| st.drift(s))?, 0))
            }
            TensorStress::Field { mat, field, body } => {
                if faces == FaceDrift::Exact {
                    return Err(SfrError::invalid(
                        "faces",
                        "exact",
                        "cell_mean with a gridded stress (it has no exact face drift)",
                    ));
                }
                gridded_drift(g, mat, field, *body)
            }
        }
    }
}

/// Builds the drift of a state depending on `s` only: `f(s) -> (d_s, d_t)`.
fn drift_1d(g: &TensorGrid, faces: FaceDrift, f: &dyn Fn(f64) -> Result<(f64, f64)>) -> Result<Drift2d> {
    let (ns, nt) = (g.ns, g.nt);
    let mut ds = Vec::with_capacity(g.len());
    let mut dt = Vec::with_capacity(g.len());
    for i in 0..ns {
        crate::cancel::check()?;
        let (a, b) = f(g.sc(i))?;
        ds.extend(std::iter::repeat_n(a, nt));
        dt.extend(std::iter::repeat_n(b, nt));
    }
    let mut d = Drift2d::cells(ds, dt);
    if faces == FaceDrift::Exact {
        let mut fs = Vec::with_capacity((ns + 1) * nt);
        for i in 0..=ns {
            crate::cancel::check()?;
            let a = f(g.sf(i))?.0;
            fs.extend(std::iter::repeat_n(a, nt));
        }
        d.face_ds = Some(fs);
        let (lo, hi) = (f(g.s_lo)?.1, f(g.s_hi)?.1);
        d.wall_dt = Some((vec![lo; nt], vec![hi; nt]));
    }
    Ok(d)
}

/// Derivative at sample `k` of `n >= 2` samples `a(q)` spaced `h`: central inside,
/// second-order one-sided at both ends (first order when `n = 2`), as
/// [`crate::drift::gradient`] on Cartesian grids.
fn d1(a: impl Fn(usize) -> f64, n: usize, k: usize, h: f64) -> f64 {
    if n == 2 {
        (a(1) - a(0)) / h
    } else if k == 0 {
        (-3.0 * a(0) + 4.0 * a(1) - a(2)) / (2.0 * h)
    } else if k == n - 1 {
        (a(n - 3) - 4.0 * a(n - 2) + 3.0 * a(n - 1)) / (2.0 * h)
    } else {
        (a(k + 1) - a(k - 1)) / (2.0 * h)
    }
}

/// Physical components `(dp/ds, (1/g) dp/dt)` of the gradient of a cell field on a
/// tensor grid, per cell: along `s` as [`crate::drift::gradient`] (central, second-order
/// one-sided on the outermost rows), along `t` central with the periodic neighbours on
/// a periodic grid (else one-sided on the outermost columns), divided by the metric
/// `g(s_i)` of the row.
pub fn tensor_gradient(g: &TensorGrid, f: &[f64]) -> Result<(Vec<f64>, Vec<f64>)> {
    g.check_field("field", f)?;
    let (ns, nt, hs, ht) = (g.ns, g.nt, g.hs(), g.ht());
    let mut gs = vec![0.0; g.len()];
    let mut gt = vec![0.0; g.len()];
    for i in 0..ns {
        let row = &f[i * nt..(i + 1) * nt];
        let metric = g.g(g.sc(i));
        for j in 0..nt {
            gs[g.idx(i, j)] = d1(|q| f[g.idx(q, j)], ns, i, hs);
            let dt = if g.periodic {
                (row[(j + 1) % nt] - row[(j + nt - 1) % nt]) / (2.0 * ht)
            } else {
                d1(|q| row[q], nt, j, ht)
            };
            gt[g.idx(i, j)] = dt / metric;
        }
    }
    Ok((gs, gt))
}

/// The drift of a gridded stress field: per cell, `grad p` from [`tensor_gradient`] in
/// lab components `(dp/ds) e_s + (1/g)(dp/dt) e_t`, [`drift_at`] with the lab `psi` and
/// body force, and the result in `(e_s, e_t)`.
fn gridded_drift(g: &TensorGrid, mat: &MohrCoulomb, field: &StressField, body: (f64, f64)) -> Result<(Drift2d, usize)> {
    g.check_field("p", &field.p)?;
    g.check_field("psi", &field.psi)?;
    all_finite("p", &field.p)?;
    all_finite("psi", &field.psi)?;
    all_finite("body", &[body.0, body.1])?;
    let (gs, gt) = tensor_gradient(g, &field.p)?;
    let mut ds = vec![0.0; g.len()];
    let mut dt = vec![0.0; g.len()];
    let mut undefined = 0;
    for i in 0..g.ns {
        crate::cancel::check()?;
        for j in 0..g.nt {
            let k = g.idx(i, j);
            let (es, et) = g.basis(j);
            let gx = gs[k] * es.0 + gt[k] * et.0;
            let gy = gs[k] * es.1 + gt[k] * et.1;
            match drift_at(mat, field.psi[k], gx, gy, body) {
                Some((dx, dy)) => {
                    ds[k] = dx * es.0 + dy * es.1;
                    dt[k] = dx * et.0 + dy * et.1;
                }
                None => undefined += 1,
            }
        }
    }
    Ok((Drift2d::cells(ds, dt), undefined))
}
