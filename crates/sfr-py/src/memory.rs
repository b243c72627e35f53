//! Peak-memory estimates of the entry points (`sfr_core::memory`), for the guard of
//! the Python layer (`sfr._memory.check`): every estimate is computed by the core from
//! its own plan of the work; nothing is mirrored in Python.

use crate::enums::{Solver, TimeScheme};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use sfr_core::memory;

/// `(bytes, method)` of a steady flow (silo preset or labelled domain) on `nx` x `ny`.
#[pyfunction]
#[pyo3(signature = (nx, ny, solver=Solver::Auto))]
fn memory_flow(nx: usize, ny: usize, solver: Solver) -> (f64, &'static str) {
    memory::flow_bytes(nx, ny, solver.core())
}

/// Bytes of the labels of an `nx` x `ny` domain (region, geometry temporaries).
#[pyfunction]
fn memory_labels(nx: usize, ny: usize) -> f64 {
    memory::label_bytes(nx, ny)
}

/// `(bytes, method)` of a transient run.
#[pyfunction]
#[pyo3(signature = (nx, ny, steps, every, solver=Solver::Auto, time_scheme=TimeScheme::Auto))]
fn memory_transient(
    nx: usize,
    ny: usize,
    steps: usize,
    every: usize,
    solver: Solver,
    time_scheme: TimeScheme,
) -> (f64, &'static str) {
    memory::transient_bytes(nx, ny, steps, every, solver.core(), time_scheme.name())
}

/// `(bytes, ns, nt, method)` of the 2D annular Couette preset under `solver`.
#[pyfunction]
#[pyo3(signature = (r_w, r_outer, cell, cell_t, solver=Solver::Auto))]
fn memory_couette2d(
    r_w: f64,
    r_outer: f64,
    cell: f64,
    cell_t: f64,
    solver: Solver,
) -> PyResult<(f64, usize, usize, &'static str)> {
    let (ns, nt) = sfr_core::polar::sfr::couette_2d_shape(r_w, r_outer, cell, cell_t).map_err(crate::to_py)?;
    let (bytes, method) = memory::tensor_flow_bytes(ns, nt, solver.core());
    Ok((bytes, ns, nt, method))
}

/// `(bytes, ns, nt, method)` of the 2D plate-drag preset under `solver`.
#[pyfunction]
#[pyo3(signature = (depth, width, cell, cell_t, solver=Solver::Auto))]
fn memory_plate_drag2d(
    depth: f64,
    width: f64,
    cell: f64,
    cell_t: f64,
    solver: Solver,
) -> PyResult<(f64, usize, usize, &'static str)> {
    let (ns, nt) = sfr_core::polar::sfr::plate_drag_2d_shape(depth, width, cell, cell_t).map_err(crate::to_py)?;
    let (bytes, method) = memory::tensor_flow_bytes(ns, nt, solver.core());
    Ok((bytes, ns, nt, method))
}

/// Bytes of a characteristic mesh of about `nodes` nodes.
#[pyfunction]
fn memory_mesh(nodes: usize) -> f64 {
    memory::mesh_bytes(nodes)
}

/// Bytes of a marched field keeping `rows` rows of `nx` cells, interpolated onto
/// `grid_cells` cells.
#[pyfunction]
fn memory_march(nx: usize, rows: usize, grid_cells: usize) -> f64 {
    memory::march_bytes(nx, rows, grid_cells)
}

/// Bytes of a Monte Carlo ensemble on an `nx` x `ny` grid with `threads` workers.
#[pyfunction]
fn memory_ensemble(nx: usize, ny: usize, threads: usize) -> f64 {
    memory::ensemble_bytes(nx, ny, threads)
}

/// Bytes of a Monte Carlo drain recording `frames` frames of `tracers` tracers and about
/// `alive` spots.
#[pyfunction]
fn memory_drain(nx: usize, ny: usize, frames: usize, tracers: usize, alive: f64) -> PyResult<f64> {
    if !(alive.is_finite() && alive >= 0.0) {
        return Err(PyValueError::new_err(format!("invalid alive = {alive}: allowed a finite number >= 0")));
    }
    Ok(memory::drain_bytes(nx, ny, frames, tracers, alive))
}

/// Levels of the multigrid hierarchy of an `nx` x `ny` grid
/// (`sfr_core::spot::multigrid::plan_levels`), `None` where multigrid does not apply.
#[pyfunction]
fn multigrid_levels(nx: usize, ny: usize) -> Option<usize> {
    sfr_core::spot::multigrid::plan_levels(nx, ny, sfr_core::spot::multigrid::COARSEST_MAX)
}

/// The core's hard limits: `max_cells` (any grid), `direct_max_cells` (the direct
/// solver), `march_max_cells` (cells across a marched row), `max_nodes` (a
/// characteristic mesh).
#[pyfunction]
fn memory_limits() -> (usize, usize, usize, usize) {
    (
        sfr_core::mesh::MAX_CELLS,
        sfr_core::spot::DIRECT_MAX_CELLS,
        sfr_core::stress::marching::MAX_CELLS,
        sfr_core::stress::characteristics::MAX_NODES,
    )
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(memory_flow, m)?)?;
    m.add_function(wrap_pyfunction!(memory_labels, m)?)?;
    m.add_function(wrap_pyfunction!(memory_transient, m)?)?;
    m.add_function(wrap_pyfunction!(memory_couette2d, m)?)?;
    m.add_function(wrap_pyfunction!(memory_plate_drag2d, m)?)?;
    m.add_function(wrap_pyfunction!(memory_mesh, m)?)?;
    m.add_function(wrap_pyfunction!(memory_march, m)?)?;
    m.add_function(wrap_pyfunction!(memory_ensemble, m)?)?;
    m.add_function(wrap_pyfunction!(memory_drain, m)?)?;
    m.add_function(wrap_pyfunction!(multigrid_levels, m)?)?;
    m.add_function(wrap_pyfunction!(memory_limits, m)?)?;
    Ok(())
}
