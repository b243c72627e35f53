//! Bindings of the exact stress states and the 1D shear presets (`sfr-core` modules
//! `exact` and `oned`).

use crate::{kernel, to_py};
use numpy::{PyArray1, PyReadonlyArray1};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use sfr_core::oned::{self, BoostLaw, CouetteParams, Normalisation, PlateParams, Profile1d};
use sfr_core::stress::exact::{CouetteState, HeapState, PlateDragState};
use sfr_core::stress::MohrCoulomb;
use sfr_core::velocity::Kernel;
use sfr_core::SfrError;

type Pair<'py> = (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>);

fn v1(a: &PyReadonlyArray1<'_, f64>) -> Vec<f64> {
    a.as_array().iter().copied().collect()
}

pub(crate) fn opt_kernel(name: &str) -> PyResult<Option<Kernel>> {
    if name == "none" {
        Ok(None)
    } else {
        kernel(name).map(Some).map_err(|_| {
            PyValueError::new_err(format!("invalid kernel = {name:?}: allowed 'disk', 'gaussian' or 'none'"))
        })
    }
}

pub(crate) fn normalisation(name: &str) -> PyResult<Normalisation> {
    match name {
        "ustar" => Ok(Normalisation::UStar),
        "convolved" => Ok(Normalisation::Convolved),
        _ => Err(PyValueError::new_err(format!("invalid normalisation = {name:?}: allowed 'ustar' or 'convolved'"))),
    }
}

fn points<'py>(
    py: Python<'py>,
    x: &PyReadonlyArray1<'_, f64>,
    y: &PyReadonlyArray1<'_, f64>,
    f: &(dyn Fn(f64, f64) -> sfr_core::Result<(f64, f64)> + Sync),
) -> PyResult<Pair<'py>> {
    let (xs, ys) = (v1(x), v1(y));
    if xs.len() != ys.len() {
        return Err(to_py(SfrError::Shape(format!("x has {} points, y {}", xs.len(), ys.len()))));
    }
    let out: sfr_core::Result<Vec<(f64, f64)>> = py.detach(|| xs.iter().zip(&ys).map(|(&a, &b)| f(a, b)).collect());
    let out = out.map_err(to_py)?;
    let (p, psi): (Vec<f64>, Vec<f64>) = out.into_iter().unzip();
    Ok((PyArray1::from_vec(py, p), PyArray1::from_vec(py, psi)))
}

/// Exact annular Couette state `(p, psi)` at Cartesian points (`p` in units of `p_w`,
/// `psi` rad from `+x`).
#[pyfunction]
#[pyo3(signature = (phi, r_w, x, y, sense=1.0))]
fn exact_couette<'py>(
    py: Python<'py>,
    phi: f64,
    r_w: f64,
    x: PyReadonlyArray1<'py, f64>,
    y: PyReadonlyArray1<'py, f64>,
    sense: f64,
) -> PyResult<Pair<'py>> {
    let st = CouetteState::new(phi, r_w, sense).map_err(to_py)?;
    points(py, &x, &y, &|a, b| st.at(a, b))
}

/// Exact plate-drag state `(p, psi)` at lab points `y <= 0` (plate at `y = 0`).
#[pyfunction]
#[pyo3(signature = (phi, q0, x, y, direction=1.0))]
fn exact_plate_drag<'py>(
    py: Python<'py>,
    phi: f64,
    q0: f64,
    x: PyReadonlyArray1<'py, f64>,
    y: PyReadonlyArray1<'py, f64>,
    direction: f64,
) -> PyResult<Pair<'py>> {
    let st = PlateDragState::new(phi, q0, direction).map_err(to_py)?;
    points(py, &x, &y, &|a, b| st.at(a, b))
}

/// Exact heap state `(p, psi)`; `frame` is `"heap"` (surface along `+x`) or `"lab"`.
#[pyfunction]
#[pyo3(signature = (phi, x, y, frame="heap"))]
fn exact_heap<'py>(
    py: Python<'py>,
    phi: f64,
    x: PyReadonlyArray1<'py, f64>,
    y: PyReadonlyArray1<'py, f64>,
    frame: &str,
) -> PyResult<Pair<'py>> {
    let st = HeapState::new(phi).map_err(to_py)?;
    match frame {
        "heap" => points(py, &x, &y, &|a, b| st.at(a, b)),
        "lab" => points(py, &x, &y, &|a, b| st.at_lab(a, b)),
        _ => Err(PyValueError::new_err(format!("invalid frame = {frame:?}: allowed 'heap' or 'lab'"))),
    }
}

/// Exact wide-silo active state `(p, psi)` at heights `y` below the surface `top`.
#[pyfunction]
fn exact_silo<'py>(
    py: Python<'py>,
    phi: f64,
    top: f64,
    x: PyReadonlyArray1<'py, f64>,
    y: PyReadonlyArray1<'py, f64>,
) -> PyResult<Pair<'py>> {
    let mat = MohrCoulomb::from_degrees(phi).map_err(to_py)?;
    points(py, &x, &y, &|_a, b| sfr_core::stress::exact::silo_at(&mat, top, b))
}

fn profile_dict<'py>(py: Python<'py>, p: Profile1d) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let hw = oned::half_width(&p.s, &p.u);
    let hws = oned::half_width(&p.s, &p.u_star);
    d.set_item("s", PyArray1::from_vec(py, p.s))?;
    d.set_item("rho", PyArray1::from_vec(py, p.rho))?;
    d.set_item("drift_s", PyArray1::from_vec(py, p.drift_s))?;
    d.set_item("drift_t", PyArray1::from_vec(py, p.drift_t))?;
    d.set_item("u_star_raw", PyArray1::from_vec(py, p.u_star_raw))?;
    d.set_item("u_star", PyArray1::from_vec(py, p.u_star))?;
    d.set_item("u", PyArray1::from_vec(py, p.u))?;
    d.set_item("amplitude", p.amplitude)?;
    d.set_item("rigid", p.rigid)?;
    d.set_item("slip_ratio", p.slip_ratio)?;
    d.set_item("flux_residual", p.flux_residual)?;
    d.set_item("zero_drift", p.zero_drift)?;
    d.set_item("half_width", hw)?;
    d.set_item("half_width_star", hws)?;
    Ok(d)
}

/// Annular Couette preset; returns a dict of arrays (nodes `s = r - r_w`) and scalars.
#[pyfunction]
#[pyo3(signature = (phi, spot_size, r_w, r_outer, cell, kernel="disk", normalisation="ustar", scheme="sg"))]
#[allow(clippy::too_many_arguments)]
fn couette_solve<'py>(
    py: Python<'py>,
    phi: f64,
    spot_size: f64,
    r_w: f64,
    r_outer: f64,
    cell: f64,
    kernel: &str,
    normalisation: &str,
    scheme: &str,
) -> PyResult<Bound<'py, PyDict>> {
    let c = CouetteParams {
        phi_deg: phi,
        spot_size,
        r_w,
        r_outer,
        cell,
        kernel: opt_kernel(kernel)?,
        normalisation: self::normalisation(normalisation)?,
        scheme: crate::scheme(scheme)?,
    };
    let sol = py.detach(|| oned::couette(&c)).map_err(to_py)?;
    let d = profile_dict(py, sol.profile)?;
    d.set_item("p", PyArray1::from_vec(py, sol.p))?;
    d.set_item("psi_star", PyArray1::from_vec(py, sol.psi_star))?;
    Ok(d)
}

/// Plate-drag preset; nodes `s` = depth below the plate.
#[pyfunction]
#[pyo3(signature = (phi, spot_size, q0, depth, cell, kernel="disk", normalisation="ustar", scheme="sg", semi_infinite=true))]
#[allow(clippy::too_many_arguments)]
fn plate_drag_solve<'py>(
    py: Python<'py>,
    phi: f64,
    spot_size: f64,
    q0: f64,
    depth: f64,
    cell: f64,
    kernel: &str,
    normalisation: &str,
    scheme: &str,
    semi_infinite: bool,
) -> PyResult<Bound<'py, PyDict>> {
    let c = PlateParams {
        semi_infinite,
        phi_deg: phi,
        spot_size,
        q0,
        depth,
        cell,
        kernel: opt_kernel(kernel)?,
        normalisation: self::normalisation(normalisation)?,
        scheme: crate::scheme(scheme)?,
    };
    let sol = py.detach(|| oned::plate_drag(&c)).map_err(to_py)?;
    let d = profile_dict(py, sol.profile)?;
    d.set_item("q", PyArray1::from_vec(py, sol.q))?;
    d.set_item("psi", PyArray1::from_vec(py, sol.psi))?;
    Ok(d)
}

/// Heap preset (`u = u*`, `u(0) = 1`); adds the fitted and formula decay lengths.
#[pyfunction]
#[pyo3(signature = (phi, spot_size, depth, cell, scheme="sg"))]
fn heap_solve<'py>(
    py: Python<'py>,
    phi: f64,
    spot_size: f64,
    depth: f64,
    cell: f64,
    scheme: &str,
) -> PyResult<Bound<'py, PyDict>> {
    let sc = crate::scheme(scheme)?;
    let (p, lam) = py.detach(|| oned::heap(phi, spot_size, depth, cell, sc)).map_err(to_py)?;
    let d = profile_dict(py, p)?;
    d.set_item("decay_length_fit", lam)?;
    d.set_item("decay_length", oned::heap_decay_length(phi, spot_size).map_err(to_py)?)?;
    Ok(d)
}

/// The heap decay length of theory §8 (d).
#[pyfunction]
fn heap_decay_length(phi: f64, spot_size: f64) -> PyResult<f64> {
    oned::heap_decay_length(phi, spot_size).map_err(to_py)
}

/// SFR part of the inclined plane (base at rest, `u(0) = 1`).
#[pyfunction]
#[pyo3(signature = (phi, spot_size, height, cell, scheme="sg"))]
fn inclined_sfr<'py>(
    py: Python<'py>,
    phi: f64,
    spot_size: f64,
    height: f64,
    cell: f64,
    scheme: &str,
) -> PyResult<Bound<'py, PyDict>> {
    let sc = crate::scheme(scheme)?;
    let p = py.detach(|| oned::inclined_sfr(phi, spot_size, height, cell, sc)).map_err(to_py)?;
    profile_dict(py, p)
}

/// SFR part of planar shear without gravity (zero, `zero_drift = True`).
#[pyfunction]
fn planar_shear_sfr<'py>(
    py: Python<'py>,
    phi: f64,
    spot_size: f64,
    gap: f64,
    cell: f64,
) -> PyResult<Bound<'py, PyDict>> {
    let p = oned::planar_shear_sfr(phi, spot_size, gap, cell).map_err(to_py)?;
    profile_dict(py, p)
}

/// Bagnold velocity from the excess on the nodes `s` (zero at the last node);
/// `r_w` given: polar shear planes.
#[pyfunction]
#[pyo3(signature = (s, excess, beta=1.0, r_w=None))]
fn bagnold_profile<'py>(
    py: Python<'py>,
    s: PyReadonlyArray1<'py, f64>,
    excess: PyReadonlyArray1<'py, f64>,
    beta: f64,
    r_w: Option<f64>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let g = match r_w {
        None => oned::Geometry::Planar,
        Some(r) => oned::Geometry::Polar { r_w: sfr_core::error::positive("r_w", r).map_err(to_py)? },
    };
    let u = oned::bagnold(g, &v1(&s), &v1(&excess), beta).map_err(to_py)?;
    Ok(PyArray1::from_vec(py, u))
}

/// Couette excess on circles `r_w + s` (units of `p_w`) and the width where positive.
#[pyfunction]
#[pyo3(signature = (phi, r_w, fraction, s, law="torque"))]
fn couette_excess<'py>(
    py: Python<'py>,
    phi: f64,
    r_w: f64,
    fraction: f64,
    s: PyReadonlyArray1<'py, f64>,
    law: &str,
) -> PyResult<(Bound<'py, PyArray1<f64>>, f64)> {
    let law = match law {
        "torque" => BoostLaw::TorqueBalance,
        "linear" => BoostLaw::Linear,
        _ => return Err(PyValueError::new_err(format!("invalid law = {law:?}: allowed 'torque' or 'linear'"))),
    };
    let (e, w) = oned::couette_excess(phi, r_w, fraction, law, &v1(&s)).map_err(to_py)?;
    Ok((PyArray1::from_vec(py, e), w))
}

/// Plate-drag excess `Delta tau - mu y'` on the exact stress (units of `f_g d`).
#[pyfunction]
fn plate_excess<'py>(
    py: Python<'py>,
    phi: f64,
    q0: f64,
    delta_tau: f64,
    s: PyReadonlyArray1<'py, f64>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let e = oned::plate_excess(phi, q0, delta_tau, &v1(&s)).map_err(to_py)?;
    Ok(PyArray1::from_vec(py, e))
}

/// Composite `alpha u_sfr + u_bag` with `alpha` from `u(0) = v_wall`.
#[pyfunction]
#[pyo3(signature = (u_sfr, u_bag, v_wall=1.0))]
fn composite<'py>(
    py: Python<'py>,
    u_sfr: PyReadonlyArray1<'py, f64>,
    u_bag: PyReadonlyArray1<'py, f64>,
    v_wall: f64,
) -> PyResult<(f64, Bound<'py, PyArray1<f64>>)> {
    let (a, u) = oned::composite(&v1(&u_sfr), &v1(&u_bag), v_wall).map_err(to_py)?;
    Ok((a, PyArray1::from_vec(py, u)))
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(exact_couette, m)?)?;
    m.add_function(wrap_pyfunction!(exact_plate_drag, m)?)?;
    m.add_function(wrap_pyfunction!(exact_heap, m)?)?;
    m.add_function(wrap_pyfunction!(exact_silo, m)?)?;
    m.add_function(wrap_pyfunction!(couette_solve, m)?)?;
    m.add_function(wrap_pyfunction!(plate_drag_solve, m)?)?;
    m.add_function(wrap_pyfunction!(heap_solve, m)?)?;
    m.add_function(wrap_pyfunction!(heap_decay_length, m)?)?;
    m.add_function(wrap_pyfunction!(inclined_sfr, m)?)?;
    m.add_function(wrap_pyfunction!(planar_shear_sfr, m)?)?;
    m.add_function(wrap_pyfunction!(bagnold_profile, m)?)?;
    m.add_function(wrap_pyfunction!(couette_excess, m)?)?;
    m.add_function(wrap_pyfunction!(plate_excess, m)?)?;
    m.add_function(wrap_pyfunction!(composite, m)?)?;
    Ok(())
}
