//! Bindings of the general labelled domains (`sfr_core::domain`): converts the label
//! arrays and the boundary list (typed kinds, [`Kind`]), dispatches, returns dicts of
//! numpy arrays.

use crate::{kernel, scheme, solver_choice, to_py, vec2};
use numpy::ndarray::Array3;
use numpy::{IntoPyArray, PyArray1, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt};
use sfr_core::domain::{run_transient, solve_flow, Boundary, BoundaryKind, Domain, FlowParams, WallMotion};
use sfr_core::drift::GradientRule;
use sfr_core::mesh::Grid;
use sfr_core::spot::transient::TimeScheme;
use sfr_core::stress::StressField;

/// A boundary kind read from its Python dataclass (`sfr.Wall`, `sfr.Source`,
/// `sfr.FreeSurface`, `sfr.Outflow` of `python/sfr/domain.py`) by its attributes, and
/// validated ([`BoundaryKind::validate`]): the one place a kind crosses into Rust.
pub(crate) struct Kind(pub BoundaryKind);

/// A real number (`bool` and non-numbers refused with a `TypeError`, as `sfr._validate`).
fn real(v: &Bound<'_, PyAny>, name: &str) -> PyResult<f64> {
    let np = v.py().import("numpy")?;
    let numeric = !v.is_instance_of::<PyBool>()
        && (v.is_instance_of::<PyFloat>()
            || v.is_instance_of::<PyInt>()
            || v.is_instance(&np.getattr("integer")?)?
            || v.is_instance(&np.getattr("floating")?)?);
    if !numeric {
        return Err(PyTypeError::new_err(format!("{name} must be a real number, got {}", v.get_type().name()?)));
    }
    v.extract::<f64>()
}

/// A pair of real numbers.
fn pair(v: &Bound<'_, PyAny>, name: &str) -> PyResult<(f64, f64)> {
    const WHAT: &str = "allowed a pair (x, y) of finite numbers";
    let Ok(iter) = v.try_iter() else {
        return Err(PyTypeError::new_err(format!(
            "{name} must be a pair (x, y) of numbers, got {}",
            v.get_type().name()?
        )));
    };
    let items: Vec<Bound<'_, PyAny>> = iter.collect::<PyResult<_>>()?;
    match items.as_slice() {
        [a, b] => Ok((real(a, name)?, real(b, name)?)),
        _ => Err(PyValueError::new_err(format!(
            "invalid {name}: a {} of length {}: {WHAT}",
            v.get_type().name()?,
            items.len()
        ))),
    }
}

impl<'a, 'py> FromPyObject<'a, 'py> for Kind {
    type Error = PyErr;

    fn extract(obj: Borrowed<'a, 'py, PyAny>) -> PyResult<Self> {
        let m = obj.py().import("sfr.domain")?;
        let is = |class: &str| -> PyResult<bool> { obj.is_instance(&m.getattr(class)?) };
        let kind = if is("Wall")? {
            let (vx, vy) = pair(&obj.getattr("velocity")?, "wall velocity")?;
            let omega = real(&obj.getattr("omega")?, "omega")?;
            let centre = obj.getattr("centre")?;
            if !centre.is_none() || omega != 0.0 {
                if centre.is_none() {
                    return Err(PyValueError::new_err(
                        "invalid centre = None for a rotating wall: allowed a point (x, y) in d",
                    ));
                }
                if (vx, vy) != (0.0, 0.0) {
                    return Err(PyValueError::new_err(
                        "a wall either translates (velocity) or rotates (omega, centre), not both",
                    ));
                }
                let (cx, cy) = pair(&centre, "centre")?;
                BoundaryKind::Wall(WallMotion::Rotating { omega, cx, cy })
            } else if (vx, vy) != (0.0, 0.0) {
                BoundaryKind::Wall(WallMotion::Translating { vx, vy })
            } else {
                BoundaryKind::Wall(WallMotion::Fixed)
            }
        } else if is("Source")? {
            let (flux, density) = (obj.getattr("flux")?, obj.getattr("density")?);
            if !density.is_none() {
                BoundaryKind::SourceDensity(real(&density, "density")?)
            } else if flux.is_none() {
                return Err(PyValueError::new_err("invalid Source(): give flux or density"));
            } else {
                BoundaryKind::SourceFlux(real(&flux, "flux")?)
            }
        } else if is("FreeSurface")? {
            BoundaryKind::Absorbing
        } else if is("Outflow")? {
            BoundaryKind::Outflow
        } else {
            return Err(PyTypeError::new_err(format!(
                "boundary kind must be Wall, Source, FreeSurface or Outflow, got {}",
                obj.get_type().name()?
            )));
        };
        kind.validate().map_err(to_py)?;
        Ok(Kind(kind))
    }
}

/// Validates a boundary kind (`Domain.add` calls it, so that a bad kind fails when it is
/// declared, not at solve time).
#[pyfunction]
pub fn check_boundary_kind(kind: &Bound<'_, PyAny>) -> PyResult<()> {
    // extracted here rather than as a typed argument: the error then reads as the kind's
    // own message, without pyo3's argument context appended
    Kind::extract(kind.as_borrowed()).map(|_| ())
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
    boundaries: Vec<(String, Kind)>,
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
        boundaries: boundaries.into_iter().map(|(name, k)| Boundary { name, kind: k.0 }).collect(),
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
    boundaries: Vec<(String, Kind)>,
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
    let (dom, st) = build(&region, [&left, &right, &bottom, &top], boundaries, cell, origin, &p, &psi)?;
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
    boundaries: Vec<(String, Kind)>,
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
    let (dom, st) = build(&region, [&left, &right, &bottom, &top], boundaries, cell, origin, &p, &psi)?;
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
    m.add_function(wrap_pyfunction!(check_boundary_kind, m)?)?;
    Ok(())
}
