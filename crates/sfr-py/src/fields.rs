//! Stage-level bindings on user-supplied grids (drift, convolution).

use crate::enums::Kernel;
use crate::{arr2, to_py, vec2};
use numpy::{PyArray2, PyReadonlyArray2};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use sfr_core::drift::drift_field;
use sfr_core::mesh::Grid;
use sfr_core::stress::{MohrCoulomb, StressField};
use sfr_core::velocity::{convolve_masked, DiscreteKernel};

/// Drift direction from gridded `(p, psi)` (shape `(ny, nx)`, cell size `cell` in d)
/// and a uniform body force; returns `(dx, dy, n_undefined)`.
#[pyfunction]
#[pyo3(signature = (p, psi, phi, cell, body=(0.0, -1.0)))]
#[allow(clippy::type_complexity)]
pub fn drift<'py>(
    py: Python<'py>,
    p: PyReadonlyArray2<'py, f64>,
    psi: PyReadonlyArray2<'py, f64>,
    phi: f64,
    cell: f64,
    body: (f64, f64),
) -> PyResult<(Bound<'py, PyArray2<f64>>, Bound<'py, PyArray2<f64>>, usize)> {
    let (ny, nx, pv) = vec2(&p);
    let (ny2, nx2, sv) = vec2(&psi);
    if (ny, nx) != (ny2, nx2) {
        return Err(PyValueError::new_err(format!("p has shape ({ny}, {nx}) but psi has ({ny2}, {nx2})")));
    }
    let mat = MohrCoulomb::from_degrees(phi).map_err(to_py)?;
    let g = Grid::new(nx, ny, cell, 0.0, 0.0).map_err(to_py)?;
    let st = StressField { p: pv, psi: sv };
    let d = py.detach(|| drift_field(&g, &mat, &st, body)).map_err(to_py)?;
    Ok((arr2(py, ny, nx, d.dx)?, arr2(py, ny, nx, d.dy)?, d.undefined))
}

/// Masked convolution `w*(chi f) / w*chi` of a field of shape `(ny, nx)` with the
/// spot influence function (zero outside the array).
#[pyfunction]
#[pyo3(signature = (field, chi, spot_size, cell, kernel=Kernel::Disk))]
pub fn convolve<'py>(
    py: Python<'py>,
    field: PyReadonlyArray2<'py, f64>,
    chi: PyReadonlyArray2<'py, f64>,
    spot_size: f64,
    cell: f64,
    kernel: Kernel,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let (ny, nx, f) = vec2(&field);
    let (ny2, nx2, c) = vec2(&chi);
    if (ny, nx) != (ny2, nx2) {
        return Err(PyValueError::new_err(format!("field has shape ({ny}, {nx}) but chi has ({ny2}, {nx2})")));
    }
    let kind = kernel.core();
    let out = py
        .detach(|| -> sfr_core::Result<Vec<f64>> {
            let k = DiscreteKernel::new(kind, spot_size, cell)?;
            Ok(convolve_masked(nx, ny, &[&f], &c, &k)?.remove(0))
        })
        .map_err(to_py)?;
    arr2(py, ny, nx, out)
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(drift, m)?)?;
    m.add_function(wrap_pyfunction!(convolve, m)?)?;
    Ok(())
}
