//! Bindings of the conservative marching stress solver (`sfr_core::stress::marching`) and the
//! radial (Jenike) hopper field.

use crate::{arr2, to_py};
use numpy::{PyArray1, PyReadonlyArray1};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use pyo3::IntoPyObjectExt;
use sfr_core::mesh::Grid;
use sfr_core::stress::marching::{
    jump_partner, march_bin_keeping, march_bin_plan, march_cauchy_keeping, march_cauchy_plan, march_hopper_keeping,
    march_hopper_plan, radial_hopper_field, shock_states, BinParams, CauchyParams, HopperParams, Keep, Limiter,
    MarchOptions, MarchSolution,
};

/// `(nx, ny, cell, x0, y0)` of a grid to interpolate onto.
type GridSpec = (usize, usize, f64, f64, f64);

fn options(nx: usize, cfl: f64, limiter: &str) -> PyResult<MarchOptions> {
    let limiter = match limiter {
        "minmod" => Limiter::Minmod,
        "mc" => Limiter::MonotonizedCentral,
        _ => return Err(PyValueError::new_err(format!("invalid limiter = {limiter:?}: allowed 'minmod' or 'mc'"))),
    };
    Ok(MarchOptions { nx, cfl, limiter })
}

fn result<'py>(py: Python<'py>, mut s: MarchSolution, grid: Option<&Grid>) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    if let Some(g) = grid {
        let (st, mask, jump) = s.to_grid(g).map_err(to_py)?;
        d.set_item("grid_p", arr2(py, g.ny, g.nx, st.p)?)?;
        d.set_item("grid_psi", arr2(py, g.ny, g.nx, st.psi)?)?;
        d.set_item("grid_mask", arr2(py, g.ny, g.nx, mask.iter().map(|m| if *m { 1.0 } else { 0.0 }).collect())?)?;
        d.set_item("grid_jump", arr2(py, g.ny, g.nx, jump)?)?;
    }
    let rows = s.zeta.len();
    d.set_item("zeta", PyArray1::from_vec(py, std::mem::take(&mut s.zeta)))?;
    d.set_item("xi", PyArray1::from_vec(py, std::mem::take(&mut s.xi)))?;
    d.set_item("p", arr2(py, rows, s.nx, std::mem::take(&mut s.p))?)?;
    d.set_item("psi", arr2(py, rows, s.nx, std::mem::take(&mut s.psi))?)?;
    d.set_item("jump", arr2(py, rows, s.nx, std::mem::take(&mut s.jump))?)?;
    for (k, v) in [("top", s.top), ("b0", s.b0), ("db", s.db), ("xc", s.xc)] {
        d.set_item(k, v)?;
    }
    let w =
        |f: fn(&sfr_core::stress::marching::WallStress) -> f64| PyArray1::from_vec(py, s.wall.iter().map(f).collect());
    d.set_item("sigma_n_left", w(|x| x.sigma_n_left))?;
    d.set_item("tau_left", w(|x| x.tau_left))?;
    d.set_item("sigma_n_right", w(|x| x.sigma_n_right))?;
    d.set_item("tau_right", w(|x| x.tau_right))?;
    let f = PyDict::new(py);
    let fb = &s.forces;
    for (k, v) in [
        ("top", fb.top),
        ("body", fb.body_s),
        ("wall_left", fb.wall_left),
        ("wall_right", fb.wall_right),
        ("bottom", fb.bottom),
        ("residual", fb.residual()),
    ] {
        f.set_item(k, (v[0], v[1]))?;
    }
    d.set_item("forces", f)?;
    Ok(d)
}

fn grid(spec: Option<GridSpec>) -> PyResult<Option<Grid>> {
    spec.map(|(nx, ny, h, x0, y0)| Grid::new(nx, ny, h, x0, y0).map_err(to_py)).transpose()
}

/// The rows to keep: every row (`all_rows`, or neither a grid nor depths), those
/// bracketing `depths`, else those the grid needs.
fn keep(grid: Option<&Grid>, depths: Option<Vec<f64>>, all_rows: bool) -> Keep {
    match (all_rows, depths, grid) {
        (true, _, _) => Keep::All,
        (false, Some(d), _) => Keep::Depths(d),
        (false, None, Some(g)) => Keep::Grid(*g),
        (false, None, None) => Keep::All,
    }
}

/// `(rows, nx)` a march would keep (rows planned from the first depth step).
fn plan_tuple(p: sfr_core::stress::marching::MarchPlan) -> (usize, usize) {
    (p.rows, p.nx)
}

/// Marches a vertical bin `-width/2 <= x <= width/2` filled to `height` (active,
/// walls of friction `phi_w` dragging the material up); optionally interpolated onto
/// `grid = (nx, ny, cell, x0, y0)`.
#[pyfunction(name = "march_bin")]
#[pyo3(signature = (phi, phi_w, width, height, surcharge=0.0, nx=80, cfl=0.4, limiter="minmod", grid=None, depths=None, all_rows=false, plan=false))]
#[allow(clippy::too_many_arguments)]
pub fn py_march_bin<'py>(
    py: Python<'py>,
    phi: f64,
    phi_w: f64,
    width: f64,
    height: f64,
    surcharge: f64,
    nx: usize,
    cfl: f64,
    limiter: &str,
    grid: Option<GridSpec>,
    depths: Option<Vec<f64>>,
    all_rows: bool,
    plan: bool,
) -> PyResult<Bound<'py, PyAny>> {
    let p = BinParams { phi_deg: phi, phi_w_deg: phi_w, width, height, surcharge, opts: options(nx, cfl, limiter)? };
    let g = self::grid(grid)?;
    let k = keep(g.as_ref(), depths, all_rows);
    if plan {
        return plan_tuple(march_bin_plan(&p, &k).map_err(to_py)?).into_bound_py_any(py);
    }
    let s = crate::run_interruptible(py, || march_bin_keeping(&p, &k))?;
    Ok(result(py, s, g.as_ref())?.into_any())
}

/// Marches a wedge hopper (apex at the origin, walls at `theta_w` from the vertical)
/// from the free surface at `y = height` down to `y = bottom`.
#[pyfunction(name = "march_hopper")]
#[pyo3(signature = (phi, phi_w, theta_w, height, bottom, surcharge=0.0, nx=80, cfl=0.4, limiter="minmod", grid=None, depths=None, all_rows=false, plan=false))]
#[allow(clippy::too_many_arguments)]
pub fn py_march_hopper<'py>(
    py: Python<'py>,
    phi: f64,
    phi_w: f64,
    theta_w: f64,
    height: f64,
    bottom: f64,
    surcharge: f64,
    nx: usize,
    cfl: f64,
    limiter: &str,
    grid: Option<GridSpec>,
    depths: Option<Vec<f64>>,
    all_rows: bool,
    plan: bool,
) -> PyResult<Bound<'py, PyAny>> {
    let p = HopperParams {
        phi_deg: phi,
        phi_w_deg: phi_w,
        theta_w_deg: theta_w,
        height,
        bottom,
        surcharge,
        opts: options(nx, cfl, limiter)?,
    };
    let g = self::grid(grid)?;
    let k = keep(g.as_ref(), depths, all_rows);
    if plan {
        return plan_tuple(march_hopper_plan(&p, &k).map_err(to_py)?).into_bound_py_any(py);
    }
    let s = crate::run_interruptible(py, || march_hopper_keeping(&p, &k))?;
    Ok(result(py, s, g.as_ref())?.into_any())
}

/// The states `((p, psi) left, (p, psi) right)` of a Lax stress shock along
/// `x = x0 + c zeta` through `(p_a, psi_a)`.
#[pyfunction(name = "shock_states")]
#[allow(clippy::type_complexity)]
pub fn py_shock_states(phi: f64, p_a: f64, psi_a: f64, c: f64) -> PyResult<((f64, f64), (f64, f64))> {
    let mat = sfr_core::stress::MohrCoulomb::from_degrees(phi).map_err(to_py)?;
    for (n, v) in [("p_a", p_a), ("psi_a", psi_a), ("c", c)] {
        sfr_core::error::finite(n, v).map_err(to_py)?;
    }
    sfr_core::error::positive("p_a", p_a).map_err(to_py)?;
    shock_states(&mat, p_a, psi_a, c).map_err(to_py)
}

/// Marches a strip `-width/2 <= x <= width/2`, top at `y = depth`, from Cauchy data
/// `(p, psi)` per cell on the top row (one value per cell: `nx = len(p_top)`), with
/// open or periodic ends and gravity `gravity` (units of `f_g`, >= 0).
#[pyfunction(name = "march_strip")]
#[pyo3(signature = (phi, width, depth, p_top, psi_top, gravity=1.0, periodic=false, branch="active", cfl=0.4, limiter="minmod", grid=None, depths=None, all_rows=false, plan=false))]
#[allow(clippy::too_many_arguments)]
pub fn py_march_strip<'py>(
    py: Python<'py>,
    phi: f64,
    width: f64,
    depth: f64,
    p_top: PyReadonlyArray1<'py, f64>,
    psi_top: PyReadonlyArray1<'py, f64>,
    gravity: f64,
    periodic: bool,
    branch: &str,
    cfl: f64,
    limiter: &str,
    grid: Option<GridSpec>,
    depths: Option<Vec<f64>>,
    all_rows: bool,
    plan: bool,
) -> PyResult<Bound<'py, PyAny>> {
    let branch = crate::stress::branch(branch)?;
    let (pt, st): (Vec<f64>, Vec<f64>) =
        (p_top.as_array().iter().copied().collect(), psi_top.as_array().iter().copied().collect());
    if pt.len() != st.len() {
        return Err(PyValueError::new_err(format!("p_top has {} values but psi_top has {}", pt.len(), st.len())));
    }
    let p = CauchyParams {
        phi_deg: phi,
        branch,
        width,
        depth,
        gravity,
        periodic,
        top: pt.iter().copied().zip(st.iter().copied()).collect(),
        opts: options(pt.len(), cfl, limiter)?,
    };
    let g = self::grid(grid)?;
    let k = keep(g.as_ref(), depths, all_rows);
    if plan {
        return plan_tuple(march_cauchy_plan(&p, &k).map_err(to_py)?).into_bound_py_any(py);
    }
    let s = crate::run_interruptible(py, || march_cauchy_keeping(&p, &k))?;
    Ok(result(py, s, g.as_ref())?.into_any())
}

/// The state `(p, psi)` across a straight stress discontinuity `x = x0 + c zeta` from
/// `(p_a, psi_a)` (active branch, traction continuity).
#[pyfunction(name = "jump_partner")]
pub fn py_jump_partner(phi: f64, p_a: f64, psi_a: f64, c: f64) -> PyResult<(f64, f64)> {
    let mat = sfr_core::stress::MohrCoulomb::from_degrees(phi).map_err(to_py)?;
    for (n, v) in [("p_a", p_a), ("psi_a", psi_a), ("c", c)] {
        sfr_core::error::finite(n, v).map_err(to_py)?;
    }
    if !(p_a > 0.0) {
        return Err(PyValueError::new_err(format!("invalid p_a = {p_a}: allowed a number > 0")));
    }
    let (p, psi) = jump_partner(&mat, p_a, psi_a, c);
    if !(p.is_finite() && psi.is_finite() && p > 0.0) {
        return Err(PyValueError::new_err(format!(
            "invalid (psi_a, c) = ({psi_a}, {c}): no admissible partner state across that line"
        )));
    }
    Ok((p, psi))
}

/// The radial stress field of a wedge hopper (Jenike; `branch` "passive" = converging
/// flow, "active"), evaluated at points `(x, y)` (apex at the origin): returns
/// `(p, psi, theta, q, psi_theta, q0)`.
#[pyfunction(name = "radial_hopper")]
#[pyo3(signature = (phi, phi_w, theta_w, x, y, branch="passive"))]
#[allow(clippy::type_complexity)]
pub fn py_radial_hopper<'py>(
    py: Python<'py>,
    phi: f64,
    phi_w: f64,
    theta_w: f64,
    x: PyReadonlyArray1<'py, f64>,
    y: PyReadonlyArray1<'py, f64>,
    branch: &str,
) -> PyResult<Bound<'py, PyDict>> {
    let b = crate::stress::branch(branch)?;
    let (xs, ys): (Vec<f64>, Vec<f64>) =
        (x.as_array().iter().copied().collect(), y.as_array().iter().copied().collect());
    if xs.len() != ys.len() {
        return Err(PyValueError::new_err(format!("x has {} points but y has {}", xs.len(), ys.len())));
    }
    let (field, pts) = py
        .detach(|| -> sfr_core::Result<_> {
            let f = radial_hopper_field(phi, phi_w, theta_w, b)?;
            let pts = xs.iter().zip(&ys).map(|(a, c)| f.at(*a, *c)).collect::<sfr_core::Result<Vec<_>>>()?;
            Ok((f, pts))
        })
        .map_err(to_py)?;
    let d = PyDict::new(py);
    d.set_item("p", PyArray1::from_vec(py, pts.iter().map(|v| v.0).collect()))?;
    d.set_item("psi", PyArray1::from_vec(py, pts.iter().map(|v| v.1).collect()))?;
    d.set_item("theta", PyArray1::from_vec(py, field.theta.clone()))?;
    d.set_item("q", PyArray1::from_vec(py, field.q.clone()))?;
    d.set_item("psi_theta", PyArray1::from_vec(py, field.psi.clone()))?;
    d.set_item("q0", field.q0())?;
    Ok(d)
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(py_march_bin, m)?)?;
    m.add_function(wrap_pyfunction!(py_march_hopper, m)?)?;
    m.add_function(wrap_pyfunction!(py_radial_hopper, m)?)?;
    m.add_function(wrap_pyfunction!(py_march_strip, m)?)?;
    m.add_function(wrap_pyfunction!(py_jump_partner, m)?)?;
    m.add_function(wrap_pyfunction!(py_shock_states, m)?)?;
    Ok(())
}
