//! Silo preset bindings.

use crate::{arr2, kernel, scheme, to_py};
use numpy::PyArray1;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use sfr_core::mesh::BoundaryKind;
use sfr_core::presets::{silo_system, solve_silo, SiloParams};

#[allow(clippy::too_many_arguments)]
pub(crate) fn silo_params(
    phi: f64,
    spot_size: f64,
    width: f64,
    height: f64,
    orifice: f64,
    cell: f64,
    kernel_name: &str,
    scheme_name: &str,
    top: &str,
    source: &str,
    source_strength: f64,
    solver: &str,
) -> PyResult<SiloParams> {
    let solver = crate::solver_choice(solver)?;
    let top = match top {
        "absorbing" => BoundaryKind::Absorbing,
        "outflow" => BoundaryKind::Outflow,
        _ => return Err(PyValueError::new_err(format!("invalid top = {top:?}: allowed 'absorbing' or 'outflow'"))),
    };
    let source = match source {
        "flux" => BoundaryKind::SourceFlux(source_strength),
        "density" => BoundaryKind::SourceDensity(source_strength),
        _ => return Err(PyValueError::new_err(format!("invalid source = {source:?}: allowed 'flux' or 'density'"))),
    };
    Ok(SiloParams {
        phi_deg: phi,
        spot_size,
        width,
        height,
        orifice,
        cell,
        kernel: kernel(kernel_name)?,
        scheme: scheme(scheme_name)?,
        top,
        source,
        solver,
    })
}

/// Runs the silo prediction; returns a dict of numpy arrays and scalars.
#[pyfunction]
#[pyo3(signature = (phi, spot_size, width, height, orifice, cell, kernel="disk", scheme="sg", top="absorbing", source="flux", source_strength=1.0, solver="auto"))]
#[allow(clippy::too_many_arguments)]
pub fn silo_solve<'py>(
    py: Python<'py>,
    phi: f64,
    spot_size: f64,
    width: f64,
    height: f64,
    orifice: f64,
    cell: f64,
    kernel: &str,
    scheme: &str,
    top: &str,
    source: &str,
    source_strength: f64,
    solver: &str,
) -> PyResult<Bound<'py, PyDict>> {
    let p = silo_params(
        phi,
        spot_size,
        width,
        height,
        orifice,
        cell,
        kernel,
        scheme,
        top,
        source,
        source_strength,
        solver,
    )?;
    let s = crate::run_interruptible(py, || solve_silo(&p))?;
    let g = s.grid;
    let (nx, ny) = (g.nx, g.ny);
    let d = crate::grid_dict(py, &g)?;
    d.set_item("p", arr2(py, ny, nx, s.stress.p)?)?;
    d.set_item("psi", arr2(py, ny, nx, s.stress.psi)?)?;
    crate::set_flow_fields(py, &d, &g, s.drift, s.rho, s.faces, s.u_star, s.u)?;
    d.set_item("residual", s.residual)?;
    d.set_item("method", s.method)?;
    d.set_item("iterations", s.iterations)?;
    d.set_item("scale", s.scale)?;
    let t = PyDict::new(py);
    let tm = s.timings;
    for (k, v) in [
        ("stress", tm.stress),
        ("drift", tm.drift),
        ("assembly", tm.assembly),
        ("factor", tm.factor),
        ("solve", tm.solve),
        ("velocity", tm.velocity),
        ("convolution", tm.convolution),
    ] {
        t.set_item(k, v)?;
    }
    d.set_item("timings", t)?;
    Ok(d)
}

/// The silo's spot-equation matrix in CSC form `(col_ptr, row_idx, values, rhs)`,
/// for solving the identical system with other libraries.
#[pyfunction]
#[pyo3(signature = (phi, spot_size, width, height, orifice, cell, scheme="sg", top="absorbing", source="flux", source_strength=1.0, solver="auto"))]
#[allow(clippy::too_many_arguments, clippy::type_complexity)]
pub fn silo_matrix<'py>(
    py: Python<'py>,
    phi: f64,
    spot_size: f64,
    width: f64,
    height: f64,
    orifice: f64,
    cell: f64,
    scheme: &str,
    top: &str,
    source: &str,
    source_strength: f64,
    solver: &str,
) -> PyResult<(
    Bound<'py, PyArray1<i64>>,
    Bound<'py, PyArray1<i64>>,
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<f64>>,
)> {
    let p = silo_params(
        phi,
        spot_size,
        width,
        height,
        orifice,
        cell,
        "disk",
        scheme,
        top,
        source,
        source_strength,
        solver,
    )?;
    let (_, _, _, _, sys) = py.detach(|| silo_system(&p)).map_err(to_py)?;
    let cp: Vec<i64> = sys.col_ptr.iter().map(|&v| v as i64).collect();
    let ri: Vec<i64> = sys.row_idx.iter().map(|&v| v as i64).collect();
    Ok((
        PyArray1::from_vec(py, cp),
        PyArray1::from_vec(py, ri),
        PyArray1::from_vec(py, sys.values),
        PyArray1::from_vec(py, sys.rhs),
    ))
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(silo_solve, m)?)?;
    m.add_function(wrap_pyfunction!(silo_matrix, m)?)?;
    Ok(())
}
