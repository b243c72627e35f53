//! Bindings of the SFR on tensor grids (`sfr_core::polar`): 2D annular Couette and
//! x-periodic plate dragging, with their frames.

use crate::arr2;
use crate::oned::{normalisation, opt_kernel};
use numpy::PyArray1;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use sfr_core::polar::sfr::{
    couette_2d, plate_drag_2d, Couette2dParams, FaceDrift, Frame2d, Plate2dParams, Sfr2dSolution, Wall,
};

fn faces(name: &str) -> PyResult<FaceDrift> {
    match name {
        "exact" => Ok(FaceDrift::Exact),
        "cell_mean" => Ok(FaceDrift::CellMean),
        _ => Err(PyValueError::new_err(format!("invalid faces = {name:?}: allowed 'exact' or 'cell_mean'"))),
    }
}

fn result<'py>(py: Python<'py>, s: Sfr2dSolution) -> PyResult<Bound<'py, PyDict>> {
    let g = s.grid;
    let (ns, nt) = (g.ns, g.nt);
    let d = PyDict::new(py);
    for (k, v) in [("s_lo", g.s_lo), ("s_hi", g.s_hi), ("t_lo", g.t_lo), ("t_hi", g.t_hi)] {
        d.set_item(k, v)?;
    }
    d.set_item("ns", ns)?;
    d.set_item("nt", nt)?;
    d.set_item("rho", arr2(py, ns, nt, s.rho)?)?;
    for (name, v) in [("u_star", s.u_star), ("u", s.u), ("u_star_raw", s.u_star_raw)] {
        d.set_item(format!("{name}_s"), arr2(py, ns, nt, v.us)?)?;
        d.set_item(format!("{name}_t"), arr2(py, ns, nt, v.ut)?)?;
        d.set_item(format!("{name}_x"), arr2(py, ns, nt, v.ux)?)?;
        d.set_item(format!("{name}_y"), arr2(py, ns, nt, v.uy)?)?;
    }
    d.set_item("s", PyArray1::from_vec(py, s.s))?;
    d.set_item("profile_rho", PyArray1::from_vec(py, s.profile_rho))?;
    d.set_item("profile_u_star", PyArray1::from_vec(py, s.profile_u_star))?;
    d.set_item("profile_u", PyArray1::from_vec(py, s.profile_u))?;
    for (k, v) in [
        ("amplitude", s.amplitude),
        ("rigid", s.rigid),
        ("slip_ratio", s.slip_ratio),
        ("divergence", s.divergence),
        ("t_variation", s.t_variation),
        ("residual", s.residual),
        ("dropped_row_residual", s.dropped_row_residual),
    ] {
        d.set_item(k, v)?;
    }
    d.set_item("method", s.method)?;
    Ok(d)
}

fn frame(v_moving: f64, v_far: Option<f64>, moving: Wall) -> Frame2d {
    match (v_far, moving) {
        (None, w) => Frame2d::OneWall { wall: w, v: v_moving },
        (Some(f), Wall::Lo) => Frame2d::TwoWalls { v_lo: v_moving, v_hi: f },
        (Some(f), Wall::Hi) => Frame2d::TwoWalls { v_lo: f, v_hi: v_moving },
    }
}

/// Annular Couette on a polar grid (inner wall moving at `v_inner`, outer at `v_outer`;
/// `v_outer=None`: one wall, the medium beyond the outer wall at rest, no rigid motion).
#[pyfunction]
#[pyo3(signature = (phi, spot_size, r_w, r_outer, cell, cell_t, v_inner=1.0, v_outer=Some(0.0), kernel="disk", normalisation="ustar", faces="exact", solver="auto"))]
#[allow(clippy::too_many_arguments)]
pub fn couette2d_solve<'py>(
    py: Python<'py>,
    phi: f64,
    spot_size: f64,
    r_w: f64,
    r_outer: f64,
    cell: f64,
    cell_t: f64,
    v_inner: f64,
    v_outer: Option<f64>,
    kernel: &str,
    normalisation: &str,
    faces: &str,
    solver: &str,
) -> PyResult<Bound<'py, PyDict>> {
    let conv = opt_kernel(kernel)?.map(|k| normalisation_pair(k, normalisation)).transpose()?;
    let p = Couette2dParams {
        phi_deg: phi,
        spot_size,
        r_w,
        r_outer,
        cell,
        cell_t,
        frame: frame(v_inner, v_outer, Wall::Lo),
        convolution: conv,
        faces: self::faces(faces)?,
        solver: crate::solver_choice(solver)?,
    };
    let s = crate::run_interruptible(py, || couette_2d(&p))?;
    result(py, s)
}

fn normalisation_pair(
    k: sfr_core::convolution::Kernel,
    name: &str,
) -> PyResult<(sfr_core::convolution::Kernel, sfr_core::oned::Normalisation)> {
    Ok((k, normalisation(name)?))
}

/// Plate dragging on an x-periodic planar grid: plate at `y = 0` moving at `v_plate`
/// along `+x`, bed down to `y = -depth`; `v_base=None`: semi-infinite bed (no rigid
/// translation), else a rough floor moving at `v_base`.
#[pyfunction]
#[pyo3(signature = (phi, spot_size, q0, depth, width, cell, cell_t, v_plate=1.0, v_base=None, kernel="disk", normalisation="ustar", faces="exact", solver="auto"))]
#[allow(clippy::too_many_arguments)]
pub fn plate_drag2d_solve<'py>(
    py: Python<'py>,
    phi: f64,
    spot_size: f64,
    q0: f64,
    depth: f64,
    width: f64,
    cell: f64,
    cell_t: f64,
    v_plate: f64,
    v_base: Option<f64>,
    kernel: &str,
    normalisation: &str,
    faces: &str,
    solver: &str,
) -> PyResult<Bound<'py, PyDict>> {
    let conv = opt_kernel(kernel)?.map(|k| normalisation_pair(k, normalisation)).transpose()?;
    let p = Plate2dParams {
        phi_deg: phi,
        spot_size,
        q0,
        depth,
        width,
        cell,
        cell_t,
        frame: frame(v_plate, v_base, Wall::Hi),
        convolution: conv,
        faces: self::faces(faces)?,
        solver: crate::solver_choice(solver)?,
    };
    let s = crate::run_interruptible(py, || plate_drag_2d(&p))?;
    result(py, s)
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(couette2d_solve, m)?)?;
    m.add_function(wrap_pyfunction!(plate_drag2d_solve, m)?)?;
    Ok(())
}
