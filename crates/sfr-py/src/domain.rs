//! Bindings of the general labelled domains (`sfr_core::domain`): converts the label
//! arrays and the boundary list, dispatches, returns dicts of numpy arrays.

use crate::{kernel, scheme, solver_choice, to_py, vec2};
use numpy::ndarray::Array3;
use numpy::{IntoPyArray, PyArray1, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use sfr_core::domain::{run_transient, solve_flow, Boundary, BoundaryKind, Domain, FlowParams, WallMotion};
use sfr_core::drift::GradientRule;
use sfr_core::grid::Grid;
use sfr_core::stress::StressField;
use sfr_core::transient::TimeScheme;

/// One boundary as passed from Python: `(name, kind, values)`.
type BoundarySpec = (String, String, Vec<f64>);

fn boundary(spec: &BoundarySpec) -> PyResult<Boundary> {
    let (name, kind, v) = spec;
    let want = |n: usize| -> PyResult<()> {
        if v.len() == n {
            Ok(())
        } else {
            Err(PyValueError::new_err(format!("boundary {name:?} of kind {kind:?} takes {n} values, got {}", v.len())))
        }
    };
    let kind = match kind.as_str() {
        "wall" => {
            want(0)?;
            BoundaryKind::Wall(WallMotion::Fixed)
        }
        "translating_wall" => {
            want(2)?;
            BoundaryKind::Wall(WallMotion::Translating { vx: v[0], vy: v[1] })
        }
        "rotating_wall" => {
            want(3)?;
            BoundaryKind::Wall(WallMotion::Rotating { omega: v[0], cx: v[1], cy: v[2] })
        }
        "source_flux" => {
            want(1)?;
            BoundaryKind::SourceFlux(v[0])
        }
        "source_density" => {
            want(1)?;
            BoundaryKind::SourceDensity(v[0])
        }
        "absorbing" => {
            want(0)?;
            BoundaryKind::Absorbing
        }
        "outflow" => {
            want(0)?;
            BoundaryKind::Outflow
        }
        other => {
            return Err(PyValueError::new_err(format!(
                "invalid boundary kind = {other:?} for {name:?}: allowed 'wall', 'translating_wall', 'rotating_wall', 'source_flux', 'source_density', 'absorbing', 'outflow'"
            )))
        }
    };
    Ok(Boundary { name: name.clone(), kind })
}

fn labels(name: &str, v: impl Iterator<Item = i64>) -> PyResult<Vec<u32>> {
    v.map(|x| {
        u32::try_from(x)
            .map_err(|_| PyValueError::new_err(format!("invalid {name} label = {x}: allowed integers >= 0")))
    })
    .collect()
}

#[allow(clippy::too_many_arguments)]
fn build(
    region: &PyReadonlyArray2<'_, i64>,
    edges: [&PyReadonlyArray1<'_, i64>; 4],
    boundaries: &[BoundarySpec],
    cell: f64,
    origin: (f64, f64),
    p: &PyReadonlyArray2<'_, f64>,
    psi: &PyReadonlyArray2<'_, f64>,
) -> PyResult<(Domain, StressField)> {
    let r = region.as_array();
    let (ny, nx) = r.dim();
    let grid = Grid::new(nx, ny, cell, origin.0, origin.1).map_err(to_py)?;
    let (pny, pnx, pv) = vec2(p);
    let (sny, snx, sv) = vec2(psi);
    if (pny, pnx) != (ny, nx) || (sny, snx) != (ny, nx) {
        return Err(PyValueError::new_err(format!(
            "p has shape ({pny}, {pnx}) and psi ({sny}, {snx}) but region has ({ny}, {nx})"
        )));
    }
    let e: Vec<Vec<u32>> = edges
        .iter()
        .zip(["left", "right", "bottom", "top"])
        .map(|(a, n)| labels(n, a.as_array().iter().copied()))
        .collect::<PyResult<_>>()?;
    let domain = Domain {
        grid,
        region: labels("region", r.iter().copied())?,
        left: e[0].clone(),
        right: e[1].clone(),
        bottom: e[2].clone(),
        top: e[3].clone(),
        boundaries: boundaries.iter().map(boundary).collect::<PyResult<_>>()?,
    };
    Ok((domain, StressField { p: pv, psi: sv }))
}

fn shock_flags(shocks: Option<PyReadonlyArray2<'_, bool>>, dom: &Domain) -> PyResult<Option<Vec<bool>>> {
    match shocks {
        None => Ok(None),
        Some(a) => {
            let v = a.as_array();
            if v.dim() != (dom.grid.ny, dom.grid.nx) {
                return Err(PyValueError::new_err(format!(
                    "shocks has shape {:?}, the domain has ({}, {})",
                    v.dim(),
                    dom.grid.ny,
                    dom.grid.nx
                )));
            }
            Ok(Some(v.iter().copied().collect()))
        }
    }
}

fn gradient(name: &str) -> PyResult<GradientRule> {
    match name {
        "limited" => Ok(GradientRule::Limited),
        "central" => Ok(GradientRule::Central),
        _ => Err(PyValueError::new_err(format!("invalid gradient = {name:?}: allowed 'limited' or 'central'"))),
    }
}

#[allow(clippy::too_many_arguments)]
fn params(
    phi: f64,
    spot_size: f64,
    body: (f64, f64),
    kernel_name: Option<&str>,
    scheme_name: &str,
    solver: &str,
    grad: &str,
) -> PyResult<FlowParams> {
    Ok(FlowParams {
        phi_deg: phi,
        spot_size,
        body,
        scheme: scheme(scheme_name)?,
        solver: solver_choice(solver)?,
        kernel: kernel_name.map(kernel).transpose()?,
        gradient: gradient(grad)?,
    })
}

/// The SFR on a labelled domain with a given stress field (see `sfr_core::domain`).
#[pyfunction]
#[pyo3(signature = (region, left, right, bottom, top, boundaries, cell, origin, p, psi, phi, spot_size, body=(0.0, -1.0), kernel=Some("disk"), scheme="sg", solver="auto", gradient="limited", shocks=None))]
#[allow(clippy::too_many_arguments)]
pub fn flow_solve<'py>(
    py: Python<'py>,
    region: PyReadonlyArray2<'py, i64>,
    left: PyReadonlyArray1<'py, i64>,
    right: PyReadonlyArray1<'py, i64>,
    bottom: PyReadonlyArray1<'py, i64>,
    top: PyReadonlyArray1<'py, i64>,
    boundaries: Vec<BoundarySpec>,
    cell: f64,
    origin: (f64, f64),
    p: PyReadonlyArray2<'py, f64>,
    psi: PyReadonlyArray2<'py, f64>,
    phi: f64,
    spot_size: f64,
    body: (f64, f64),
    kernel: Option<&str>,
    scheme: &str,
    solver: &str,
    gradient: &str,
    shocks: Option<PyReadonlyArray2<'py, bool>>,
) -> PyResult<Bound<'py, PyDict>> {
    let (dom, st) = build(&region, [&left, &right, &bottom, &top], &boundaries, cell, origin, &p, &psi)?;
    let fp = params(phi, spot_size, body, kernel, scheme, solver, gradient)?;
    let flags = shock_flags(shocks, &dom)?;
    let s = crate::run_interruptible(py, || solve_flow(&dom, &st, &fp, flags.as_deref()))?;
    let g = &dom.grid;
    let d = crate::grid_dict(py, g)?;
    crate::set_flow_fields(py, &d, g, s.drift, s.rho, s.faces, s.u_star, s.u)?;
    d.set_item("residual", s.residual)?;
    d.set_item("method", s.method)?;
    d.set_item("iterations", s.iterations)?;
    d.set_item("scale", s.scale)?;
    d.set_item("zero_drift", s.zero_drift)?;
    let out = PyDict::new(py);
    for (b, v) in dom.boundaries.iter().zip(&s.boundary_outflow) {
        out.set_item(&b.name, *v)?;
    }
    d.set_item("boundary_outflow", out)?;
    let t = PyDict::new(py);
    let tm = s.timings;
    for (k, v) in [("drift", tm.drift), ("spot", tm.spot), ("velocity", tm.velocity), ("convolution", tm.convolution)] {
        t.set_item(k, v)?;
    }
    d.set_item("timings", t)?;
    Ok(d)
}

/// The transient spot equation on a labelled domain from `rho = 0`.
#[pyfunction]
#[pyo3(signature = (region, left, right, bottom, top, boundaries, cell, origin, p, psi, phi, spot_size, dt, steps, every=1, body=(0.0, -1.0), scheme="sg", solver="auto", gradient="limited", progress=None, shocks=None, time_scheme="auto"))]
#[allow(clippy::too_many_arguments)]
pub fn flow_transient<'py>(
    py: Python<'py>,
    region: PyReadonlyArray2<'py, i64>,
    left: PyReadonlyArray1<'py, i64>,
    right: PyReadonlyArray1<'py, i64>,
    bottom: PyReadonlyArray1<'py, i64>,
    top: PyReadonlyArray1<'py, i64>,
    boundaries: Vec<BoundarySpec>,
    cell: f64,
    origin: (f64, f64),
    p: PyReadonlyArray2<'py, f64>,
    psi: PyReadonlyArray2<'py, f64>,
    phi: f64,
    spot_size: f64,
    dt: f64,
    steps: usize,
    every: usize,
    body: (f64, f64),
    scheme: &str,
    solver: &str,
    gradient: &str,
    progress: Option<Py<PyAny>>,
    shocks: Option<PyReadonlyArray2<'py, bool>>,
    time_scheme: &str,
) -> PyResult<Bound<'py, PyDict>> {
    let (dom, st) = build(&region, [&left, &right, &bottom, &top], &boundaries, cell, origin, &p, &psi)?;
    let fp = params(phi, spot_size, body, None, scheme, solver, gradient)?;
    let flags = shock_flags(shocks, &dom)?;
    let ts = time_scheme_choice(time_scheme)?;
    let run = crate::run_with_progress(py, progress, || {
        run_transient(&dom, &st, &fp, dt, steps, every, flags.as_deref(), ts)
    })?;
    let g = &dom.grid;
    let (nx, ny) = (g.nx, g.ny);
    let d = crate::grid_dict(py, g)?;
    d.set_item("times", PyArray1::from_vec(py, run.times))?;
    d.set_item("totals", PyArray1::from_vec(py, run.totals))?;
    d.set_item("injected", PyArray1::from_vec(py, run.injected))?;
    d.set_item("exited", PyArray1::from_vec(py, run.exited))?;
    d.set_item("residuals", PyArray1::from_vec(py, run.residuals))?;
    d.set_item("iterations", PyArray1::from_vec(py, run.iterations.iter().map(|v| *v as i64).collect::<Vec<_>>()))?;
    let steps_taken: Vec<i64> = run.snapshots.iter().map(|(s, _)| *s as i64).collect();
    let ns = run.snapshots.len();
    let flat: Vec<f64> = run.snapshots.into_iter().flat_map(|(_, r)| r).collect();
    let snaps = Array3::from_shape_vec((ns, ny, nx), flat).map_err(|e| PyValueError::new_err(format!("shape: {e}")))?;
    d.set_item("snapshot_steps", PyArray1::from_vec(py, steps_taken))?;
    d.set_item("snapshots", snaps.into_pyarray(py))?;
    d.set_item("method", run.method)?;
    d.set_item("setup_seconds", run.setup_seconds)?;
    d.set_item("step_seconds", PyArray1::from_vec(py, run.step_seconds))?;
    Ok(d)
}

/// `"auto"`, `"adi"` (Peaceman–Rachford) or `"euler"` (implicit Euler).
fn time_scheme_choice(name: &str) -> PyResult<TimeScheme> {
    match name {
        "adi" => Ok(TimeScheme::PeacemanRachford),
        "auto" => Ok(TimeScheme::Auto),
        "euler" => Ok(TimeScheme::ImplicitEuler),
        other => Err(PyValueError::new_err(format!("time_scheme must be 'auto', 'adi' or 'euler', got {other:?}"))),
    }
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(flow_solve, m)?)?;
    m.add_function(wrap_pyfunction!(flow_transient, m)?)?;
    Ok(())
}
