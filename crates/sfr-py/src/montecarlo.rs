//! Monte Carlo Spot Model bindings (silo geometry).

use crate::{arr2, to_py};
use numpy::ndarray::Array3;
use numpy::IntoPyArray;
use numpy::{PyArray1, PyArray3, PyReadonlyArray2};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use sfr_core::montecarlo::{run_drain, run_ensemble, run_stationary, DrainParams, SpotDomain, WalkParams};
use sfr_core::SfrError;

/// The silo's spot domain, from the same parameter parsing as `silo_solve` (injected
/// flux at the orifice, Scharfetter–Gummel fluxes).
#[allow(clippy::too_many_arguments)]
fn silo_domain(
    phi: f64,
    spot_size: f64,
    width: f64,
    height: f64,
    orifice: f64,
    cell: f64,
    kernel: &str,
    top: &str,
) -> PyResult<SpotDomain> {
    let p =
        crate::silo::silo_params(phi, spot_size, width, height, orifice, cell, kernel, "sg", top, "flux", 1.0, "auto")?;
    SpotDomain::silo(&p).map_err(to_py)
}

fn with_threads<T: Send>(
    py: Python<'_>,
    threads: Option<usize>,
    progress: Option<Py<PyAny>>,
    f: impl FnOnce() -> Result<T, SfrError> + Send,
) -> PyResult<T> {
    match threads {
        None => crate::run_with_progress(py, progress, f),
        Some(0) => Err(PyValueError::new_err("invalid threads = 0: allowed an integer >= 1 or None")),
        Some(n) => {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(n)
                .build()
                .map_err(|e| PyValueError::new_err(format!("thread pool of {n} threads: {e}")))?;
            crate::run_with_progress(py, progress, || pool.install(f))
        }
    }
}

/// Ensemble of independent spot walks in the silo; returns a dict of numpy arrays.
#[pyfunction]
#[pyo3(signature = (phi, spot_size, width, height, orifice, cell, n_spots, kernel="disk", top="absorbing", substeps=4, max_steps=100000, seed=0, kernel_velocity=true, threads=None, progress=None))]
#[allow(clippy::too_many_arguments)]
pub fn mc_silo_ensemble<'py>(
    py: Python<'py>,
    phi: f64,
    spot_size: f64,
    width: f64,
    height: f64,
    orifice: f64,
    cell: f64,
    n_spots: usize,
    kernel: &str,
    top: &str,
    substeps: usize,
    max_steps: usize,
    seed: u64,
    kernel_velocity: bool,
    threads: Option<usize>,
    progress: Option<Py<PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    let dom = silo_domain(phi, spot_size, width, height, orifice, cell, kernel, top)?;
    let wp = WalkParams { substeps, max_steps, seed };
    let r = with_threads(py, threads, progress, || run_ensemble(&dom, n_spots, &wp, kernel_velocity))?;
    let g = r.grid;
    let (nx, ny) = (g.nx, g.ny);
    let d = crate::grid_dict(py, &g)?;
    d.set_item("rho", arr2(py, ny, nx, r.rho)?)?;
    d.set_item("u_star_x", arr2(py, ny, nx, r.u_star.0)?)?;
    d.set_item("u_star_y", arr2(py, ny, nx, r.u_star.1)?)?;
    d.set_item("face_ux", arr2(py, ny, nx + 1, r.faces.ux)?)?;
    d.set_item("face_uy", arr2(py, ny + 1, nx, r.faces.uy)?)?;
    if kernel_velocity {
        d.set_item("u_x", arr2(py, ny, nx, r.u.0)?)?;
        d.set_item("u_y", arr2(py, ny, nx, r.u.1)?)?;
    }
    d.set_item("norm", arr2(py, ny, nx, dom.norm.clone())?)?;
    d.set_item("n_spots", r.n_spots)?;
    d.set_item("substeps_total", r.substeps)?;
    d.set_item("absorbed", r.absorbed)?;
    d.set_item("truncated", r.truncated)?;
    d.set_item("free_volume_rate", dom.free_volume_rate())?;
    Ok(d)
}

/// Time-stepped silo drain with tracer particles; returns a dict.
#[pyfunction]
#[pyo3(signature = (phi, spot_size, width, height, orifice, cell, steps, tracers, kernel="disk", top="absorbing", substeps=4, spot_volume=0.25, record_every=1, seed=0, threads=None, progress=None))]
#[allow(clippy::too_many_arguments)]
pub fn mc_silo_drain<'py>(
    py: Python<'py>,
    phi: f64,
    spot_size: f64,
    width: f64,
    height: f64,
    orifice: f64,
    cell: f64,
    steps: usize,
    tracers: PyReadonlyArray2<'py, f64>,
    kernel: &str,
    top: &str,
    substeps: usize,
    spot_volume: f64,
    record_every: usize,
    seed: u64,
    threads: Option<usize>,
    progress: Option<Py<PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    let dom = silo_domain(phi, spot_size, width, height, orifice, cell, kernel, top)?;
    let t = tracers.as_array();
    if t.ndim() != 2 || t.shape()[1] != 2 {
        return Err(PyValueError::new_err(format!("tracers must have shape (n, 2), got {:?}", t.shape())));
    }
    let pts: Vec<(f64, f64)> = t.rows().into_iter().map(|r| (r[0], r[1])).collect();
    let nt = pts.len();
    let dp = DrainParams { steps, substeps, spot_volume, tracers: pts, record_every, seed };
    let r = with_threads(py, threads, progress, || run_drain(&dom, &dp))?;
    let nf = r.times.len();
    let d = PyDict::new(py);
    d.set_item("times", PyArray1::from_vec(py, r.times))?;
    let pos =
        Array3::from_shape_vec((nf, nt, 2), r.positions).map_err(|e| PyValueError::new_err(format!("shape: {e}")))?;
    let pos: Bound<'py, PyArray3<f64>> = pos.into_pyarray(py);
    d.set_item("positions", pos)?;
    let ex: Vec<i64> = r.exit_step.iter().map(|e| e.map_or(-1, |v| v as i64)).collect();
    d.set_item("exit_step", PyArray1::from_vec(py, ex))?;
    let spots: Vec<Bound<'py, PyArray1<f64>>> = r.spots.into_iter().map(|v| PyArray1::from_vec(py, v)).collect();
    d.set_item("spots", spots)?;
    d.set_item("creation_rate", r.creation_rate)?;
    d.set_item("created", r.created)?;
    Ok(d)
}

/// Stationary walkers in the heap layer (periodic in x, zero flux at surface and base).
#[pyfunction]
#[pyo3(signature = (phi, spot_size, depth, width, cell, n_walkers, burn_in=60, steps=200, substeps=2, seed=0, threads=None))]
#[allow(clippy::too_many_arguments)]
pub fn mc_heap_stationary<'py>(
    py: Python<'py>,
    phi: f64,
    spot_size: f64,
    depth: f64,
    width: f64,
    cell: f64,
    n_walkers: usize,
    burn_in: usize,
    steps: usize,
    substeps: usize,
    seed: u64,
    threads: Option<usize>,
) -> PyResult<Bound<'py, PyDict>> {
    let dom = SpotDomain::heap(phi, spot_size, depth, width, cell).map_err(to_py)?;
    let wp = WalkParams { substeps, max_steps: 1, seed };
    let r = with_threads(py, threads, None, || run_stationary(&dom, n_walkers, burn_in, steps, &wp))?;
    let g = r.grid;
    let (nx, ny) = (g.nx, g.ny);
    let d = crate::grid_dict(py, &g)?;
    d.set_item("drift_x", dom.dx.first().copied().unwrap_or(0.0))?;
    d.set_item("drift_y", dom.dy.first().copied().unwrap_or(0.0))?;
    d.set_item("rho", arr2(py, ny, nx, r.rho)?)?;
    d.set_item("u_star_x", arr2(py, ny, nx, r.u_star.0)?)?;
    d.set_item("u_star_y", arr2(py, ny, nx, r.u_star.1)?)?;
    d.set_item("face_ux", arr2(py, ny, nx + 1, r.faces.ux)?)?;
    d.set_item("face_uy", arr2(py, ny + 1, nx, r.faces.uy)?)?;
    d.set_item("substeps_total", r.substeps)?;
    Ok(d)
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(mc_silo_ensemble, m)?)?;
    m.add_function(wrap_pyfunction!(mc_silo_drain, m)?)?;
    m.add_function(wrap_pyfunction!(mc_heap_stationary, m)?)?;
    Ok(())
}
