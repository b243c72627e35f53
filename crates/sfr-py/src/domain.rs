//! Bindings of the general labelled domains (`sfr_core::domain`): the labels and their
//! boundaries (typed kinds, [`Kind`]) as one object ([`DomainLabels`]), the parameters as
//! one checked object ([`PyFlowParams`], [`TransientParams`]), the results as
//! [`FlowSolution`] and [`TransientSolution`].

use crate::enums::{Frame, Gradient, HoopForce, Kernel, Scheme, Solver, TimeScheme};
use crate::results::{FlowFields, GridInfo, Timings};
use crate::{positive, to_py, vec2};
use numpy::ndarray::Array3;
use numpy::{IntoPyArray, PyArray1, PyArray3, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyInt};
use sfr_core::domain::{run_transient, solve_flow, Boundary, BoundaryKind, Domain, FlowParams, WallMotion};
use sfr_core::mesh::Grid;
use sfr_core::stress::StressField;

/// A boundary kind read from its Python dataclass (`sfr.Wall`, `sfr.Source`,
/// `sfr.FreeSurface`, `sfr.Outflow` of `python/sfr/domain.py`) by its attributes, and
/// validated ([`BoundaryKind::validate`]): the one place a kind crosses into Rust.
pub(crate) struct Kind(pub BoundaryKind);

use crate::real;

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

/// A labelled domain (`sfr_core::domain::Domain`): the region labels `(ny, nx)` (0
/// material, `b + 1` beyond boundary `b`), the boundary of each edge face (`left`,
/// `right`: `ny` faces bottom to top; `bottom`, `top`: `nx`, left to right), the named
/// boundaries with their kinds, the cell size and the lower-left corner (d).
#[pyclass(frozen, module = "sfr._core")]
pub struct DomainLabels {
    pub(crate) dom: Domain,
}

#[pymethods]
impl DomainLabels {
    #[new]
    #[pyo3(signature = (*, region, left, right, bottom, top, boundaries, cell, origin, frame=Frame::Planar))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        region: PyReadonlyArray2<'_, i64>,
        left: PyReadonlyArray1<'_, i64>,
        right: PyReadonlyArray1<'_, i64>,
        bottom: PyReadonlyArray1<'_, i64>,
        top: PyReadonlyArray1<'_, i64>,
        boundaries: Vec<(String, Kind)>,
        cell: f64,
        origin: (f64, f64),
        frame: Frame,
    ) -> PyResult<Self> {
        let r = region.as_array();
        let (ny, nx) = r.dim();
        let grid = grid(nx, ny, cell, origin, frame)?;
        let side = |name: &str, a: &PyReadonlyArray1<'_, i64>| labels(name, a.as_array().iter().copied());
        let (left, right, bottom, top) =
            (side("left", &left)?, side("right", &right)?, side("bottom", &bottom)?, side("top", &top)?);
        let dom = Domain {
            grid,
            region: labels("region", r.iter().copied())?,
            left,
            right,
            bottom,
            top,
            boundaries: boundaries.into_iter().map(|(name, k)| Boundary { name, kind: k.0 }).collect(),
            cut: Vec::new(),
        };
        Ok(DomainLabels { dom })
    }

    /// Cells along `x`.
    #[getter]
    fn nx(&self) -> usize {
        self.dom.grid.nx
    }

    /// Planar or axisymmetric.
    #[getter]
    fn frame(&self) -> Frame {
        Frame::from_core(self.dom.grid.frame)
    }

    /// Cells along `y`.
    #[getter]
    fn ny(&self) -> usize {
        self.dom.grid.ny
    }
}

/// The grid of a domain, validated by the core (an axisymmetric one refuses `r0 < 0`).
fn grid(nx: usize, ny: usize, cell: f64, origin: (f64, f64), frame: Frame) -> PyResult<Grid> {
    match frame {
        Frame::Planar => Grid::new(nx, ny, cell, origin.0, origin.1),
        Frame::Axisymmetric => Grid::axisymmetric(nx, ny, cell, origin.0, origin.1),
    }
    .map_err(to_py)
}

/// Checks a domain's grid when the Python `Domain` is made (cells, cell size, origin and
/// frame: the same rules as [`DomainLabels`]) and returns its frame.
#[pyfunction]
#[pyo3(signature = (nx, ny, cell, origin, frame=Frame::Planar))]
pub fn check_grid(nx: usize, ny: usize, cell: f64, origin: (f64, f64), frame: Frame) -> PyResult<Frame> {
    grid(nx, ny, cell, origin, frame).map(|g| Frame::from_core(g.frame))
}

/// `(p, psi)` of shape `(ny, nx)` on the domain's grid.
pub(crate) fn stress(
    dom: &Domain,
    p: &PyReadonlyArray2<'_, f64>,
    psi: &PyReadonlyArray2<'_, f64>,
) -> PyResult<StressField> {
    let (ny, nx) = (dom.grid.ny, dom.grid.nx);
    let (pny, pnx, pv) = vec2(p);
    let (sny, snx, sv) = vec2(psi);
    if (pny, pnx) != (ny, nx) || (sny, snx) != (ny, nx) {
        return Err(PyValueError::new_err(format!(
            "p has shape ({pny}, {pnx}) and psi ({sny}, {snx}) but region has ({ny}, {nx})"
        )));
    }
    Ok(StressField { p: pv, psi: sv })
}

pub(crate) fn shock_flags(shocks: Option<PyReadonlyArray2<'_, bool>>, dom: &Domain) -> PyResult<Option<Vec<bool>>> {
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

const BODY: &str = "a force (fx, fy) of finite numbers";

/// The parameters of a steady flow on a labelled domain, checked once, when made:
/// `phi` (degrees, in (0, 90)), `spot_size` (d, > 0), `body` (units of `f_g`; gravity
/// `(0, -1)`), the
/// kernel (`None`: `u = u*`), scheme, solver and gradient rule.
#[pyclass(frozen, module = "sfr._core", name = "FlowParams")]
pub struct PyFlowParams {
    pub(crate) fp: FlowParams,
    kernel: Option<Kernel>,
    scheme: Scheme,
    solver: Solver,
    gradient: Gradient,
    hoop_force: HoopForce,
}

#[allow(clippy::too_many_arguments)]
fn flow_params(
    phi: &Bound<'_, PyAny>,
    spot_size: &Bound<'_, PyAny>,
    body: &Bound<'_, PyAny>,
    kernel: Option<Kernel>,
    scheme: Scheme,
    solver: Solver,
    gradient: Gradient,
    hoop_force: HoopForce,
) -> PyResult<FlowParams> {
    let phi = crate::friction(phi, "phi")?;
    let spot_size = positive(spot_size, "spot_size", "d")?;
    let body = crate::pair(body, "body", BODY)?;
    Ok(FlowParams {
        phi_deg: phi,
        spot_size,
        body,
        scheme: scheme.core(),
        solver: solver.core(),
        tol: Default::default(),
        kernel: kernel.map(Kernel::core),
        gradient: gradient.core(),
        hoop: hoop_force.core(),
    })
}

#[pymethods]
impl PyFlowParams {
    #[new]
    #[pyo3(signature = (*, phi, spot_size, body, kernel=Some(Kernel::Disk), scheme=Scheme::Sg, solver=Solver::Auto, gradient=Gradient::Limited, hoop_force=HoopForce::Meridional))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        phi: &Bound<'_, PyAny>,
        spot_size: &Bound<'_, PyAny>,
        body: &Bound<'_, PyAny>,
        kernel: Option<Kernel>,
        scheme: Scheme,
        solver: Solver,
        gradient: Gradient,
        hoop_force: HoopForce,
    ) -> PyResult<Self> {
        let fp = flow_params(phi, spot_size, body, kernel, scheme, solver, gradient, hoop_force)?;
        Ok(PyFlowParams { fp, kernel, scheme, solver, gradient, hoop_force })
    }

    /// Internal friction angle (degrees).
    #[getter]
    fn phi(&self) -> f64 {
        self.fp.phi_deg
    }
    /// Spot size `L_s` (d).
    #[getter]
    fn spot_size(&self) -> f64 {
        self.fp.spot_size
    }
    /// Body force (units of `f_g`).
    #[getter]
    fn body(&self) -> (f64, f64) {
        self.fp.body
    }
    #[getter]
    fn kernel(&self) -> Option<Kernel> {
        self.kernel
    }
    #[getter]
    fn scheme(&self) -> Scheme {
        self.scheme
    }
    #[getter]
    fn solver(&self) -> Solver {
        self.solver
    }
    #[getter]
    fn gradient(&self) -> Gradient {
        self.gradient
    }
    /// The hoop term of the drift's net force (axisymmetric grids).
    #[getter]
    fn hoop_force(&self) -> HoopForce {
        self.hoop_force
    }
}

/// A steady flow on a labelled domain.
#[pyclass(frozen, module = "sfr._core")]
pub struct FlowSolution {
    #[pyo3(get)]
    grid: Py<GridInfo>,
    #[pyo3(get)]
    fields: Py<FlowFields>,
    #[pyo3(get)]
    residual: f64,
    #[pyo3(get)]
    method: &'static str,
    #[pyo3(get)]
    iterations: usize,
    /// Work units of the multigrid solve (one: a fine residual evaluation); NaN for
    /// the direct solver.
    #[pyo3(get)]
    work_units: f64,
    #[pyo3(get)]
    scale: f64,
    /// No fluidisation force on any material cell: every field is zero.
    #[pyo3(get)]
    zero_drift: bool,
    /// `(boundary name, outflow of u*)` in declaration order.
    #[pyo3(get)]
    boundary_outflow: Vec<(String, f64)>,
    #[pyo3(get)]
    timings: Py<Timings>,
}

/// The SFR on a labelled domain with a given stress field (see `sfr_core::domain`).
#[pyfunction]
#[pyo3(signature = (labels, p, psi, params, shocks=None))]
pub fn flow_solve<'py>(
    py: Python<'py>,
    labels: &Bound<'py, DomainLabels>,
    p: PyReadonlyArray2<'py, f64>,
    psi: PyReadonlyArray2<'py, f64>,
    params: &Bound<'py, PyFlowParams>,
    shocks: Option<PyReadonlyArray2<'py, bool>>,
) -> PyResult<FlowSolution> {
    let dom = &labels.get().dom;
    let st = stress(dom, &p, &psi)?;
    let fp = &params.get().fp;
    let flags = shock_flags(shocks, dom)?;
    let s = crate::run_interruptible(py, || solve_flow(dom, &st, fp, flags.as_deref()))?;
    FlowSolution::new(py, dom, s)
}

impl FlowSolution {
    /// The binding's view of a core flow on `dom`.
    pub(crate) fn new(py: Python<'_>, dom: &Domain, s: sfr_core::domain::FlowSolution) -> PyResult<Self> {
        let g = &dom.grid;
        Ok(FlowSolution {
            grid: GridInfo::new(py, g)?,
            fields: FlowFields::new(py, g, s.drift, s.rho, s.faces, s.u_star, s.u)?,
            residual: s.residual,
            method: s.method,
            iterations: s.iterations,
            work_units: s.work_units,
            scale: s.scale,
            zero_drift: s.zero_drift,
            boundary_outflow: dom.boundaries.iter().map(|b| b.name.clone()).zip(s.boundary_outflow).collect(),
            timings: Timings::new(py, &s.timings)?,
        })
    }
}

/// A step count: an integer in `[1, 1000000]`.
fn count(v: &Bound<'_, PyAny>, name: &str) -> PyResult<usize> {
    let np = v.py().import("numpy")?;
    let int =
        !v.is_instance_of::<PyBool>() && (v.is_instance_of::<PyInt>() || v.is_instance(&np.getattr("integer")?)?);
    match int.then(|| v.extract::<i64>().ok()).flatten() {
        Some(n) if (1..=1_000_000).contains(&n) => Ok(n as usize),
        _ => Err(PyValueError::new_err(format!("invalid {name} = {}: allowed an integer in [1, 1000000]", v.repr()?))),
    }
}

/// The parameters of a transient run on a labelled domain, checked once, when made: the
/// flow's (no kernel: the run reports densities), the step `dt` (spot step times, > 0),
/// `steps` and `every` (integers in [1, 1000000]) and the time scheme.
#[pyclass(frozen, module = "sfr._core")]
pub struct TransientParams {
    fp: FlowParams,
    #[pyo3(get)]
    dt: f64,
    #[pyo3(get)]
    steps: usize,
    #[pyo3(get)]
    every: usize,
    #[pyo3(get)]
    time_scheme: TimeScheme,
    #[pyo3(get)]
    scheme: Scheme,
    #[pyo3(get)]
    solver: Solver,
    #[pyo3(get)]
    gradient: Gradient,
    #[pyo3(get)]
    hoop_force: HoopForce,
}

#[pymethods]
impl TransientParams {
    #[new]
    #[pyo3(signature = (*, phi, spot_size, dt, steps, body, every=None, scheme=Scheme::Sg, solver=Solver::Auto, gradient=Gradient::Limited, time_scheme=TimeScheme::Auto, hoop_force=HoopForce::Meridional))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        phi: &Bound<'_, PyAny>,
        spot_size: &Bound<'_, PyAny>,
        dt: &Bound<'_, PyAny>,
        steps: &Bound<'_, PyAny>,
        body: &Bound<'_, PyAny>,
        every: Option<&Bound<'_, PyAny>>,
        scheme: Scheme,
        solver: Solver,
        gradient: Gradient,
        time_scheme: TimeScheme,
        hoop_force: HoopForce,
    ) -> PyResult<Self> {
        let fp = flow_params(phi, spot_size, body, None, scheme, solver, gradient, hoop_force)?;
        let dt = positive(dt, "dt", "spot step times")?;
        let steps = count(steps, "steps")?;
        let every = every.map_or(Ok(1), |v| count(v, "every"))?;
        Ok(TransientParams { fp, dt, steps, every, time_scheme, scheme, solver, gradient, hoop_force })
    }

    /// Internal friction angle (degrees).
    #[getter]
    fn phi(&self) -> f64 {
        self.fp.phi_deg
    }
    /// Spot size `L_s` (d).
    #[getter]
    fn spot_size(&self) -> f64 {
        self.fp.spot_size
    }
    /// Body force (units of `f_g`).
    #[getter]
    fn body(&self) -> (f64, f64) {
        self.fp.body
    }
}

/// A transient run: per step `times`, `totals`, `injected`, `exited`, `residuals`,
/// `iterations`, `step_seconds`; the density `snapshots` `(k, ny, nx)` at `snapshot_steps`.
#[pyclass(frozen, module = "sfr._core")]
pub struct TransientSolution {
    #[pyo3(get)]
    grid: Py<GridInfo>,
    #[pyo3(get)]
    times: Py<PyArray1<f64>>,
    #[pyo3(get)]
    totals: Py<PyArray1<f64>>,
    #[pyo3(get)]
    injected: Py<PyArray1<f64>>,
    #[pyo3(get)]
    exited: Py<PyArray1<f64>>,
    #[pyo3(get)]
    residuals: Py<PyArray1<f64>>,
    #[pyo3(get)]
    iterations: Py<PyArray1<i64>>,
    #[pyo3(get)]
    snapshot_steps: Py<PyArray1<i64>>,
    #[pyo3(get)]
    snapshots: Py<PyArray3<f64>>,
    #[pyo3(get)]
    method: &'static str,
    #[pyo3(get)]
    setup_seconds: f64,
    #[pyo3(get)]
    step_seconds: Py<PyArray1<f64>>,
}

/// The transient spot equation on a labelled domain from `rho = 0`.
#[pyfunction]
#[pyo3(signature = (labels, p, psi, params, progress=None, shocks=None))]
pub fn flow_transient<'py>(
    py: Python<'py>,
    labels: &Bound<'py, DomainLabels>,
    p: PyReadonlyArray2<'py, f64>,
    psi: PyReadonlyArray2<'py, f64>,
    params: &Bound<'py, TransientParams>,
    progress: Option<Py<PyAny>>,
    shocks: Option<PyReadonlyArray2<'py, bool>>,
) -> PyResult<TransientSolution> {
    let dom = &labels.get().dom;
    let st = stress(dom, &p, &psi)?;
    let tp = params.get();
    let flags = shock_flags(shocks, dom)?;
    let ts = tp.time_scheme.core();
    let run = crate::run_with_progress(py, progress, || {
        run_transient(dom, &st, &tp.fp, tp.dt, tp.steps, tp.every, flags.as_deref(), ts)
    })?;
    let g = &dom.grid;
    let (nx, ny) = (g.nx, g.ny);
    let v1 = |v: Vec<f64>| PyArray1::from_vec(py, v).unbind();
    let steps_taken: Vec<i64> = run.snapshots.iter().map(|(s, _)| *s as i64).collect();
    let ns = run.snapshots.len();
    let flat: Vec<f64> = run.snapshots.into_iter().flat_map(|(_, r)| r).collect();
    let snaps = Array3::from_shape_vec((ns, ny, nx), flat).map_err(|e| PyValueError::new_err(format!("shape: {e}")))?;
    Ok(TransientSolution {
        grid: GridInfo::new(py, g)?,
        times: v1(run.times),
        totals: v1(run.totals),
        injected: v1(run.injected),
        exited: v1(run.exited),
        residuals: v1(run.residuals),
        iterations: PyArray1::from_vec(py, run.iterations.iter().map(|v| *v as i64).collect()).unbind(),
        snapshot_steps: PyArray1::from_vec(py, steps_taken).unbind(),
        snapshots: snaps.into_pyarray(py).unbind(),
        method: run.method,
        setup_seconds: run.setup_seconds,
        step_seconds: v1(run.step_seconds),
    })
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<DomainLabels>()?;
    m.add_class::<PyFlowParams>()?;
    m.add_class::<FlowSolution>()?;
    m.add_class::<TransientParams>()?;
    m.add_class::<TransientSolution>()?;
    m.add_function(wrap_pyfunction!(flow_solve, m)?)?;
    m.add_function(wrap_pyfunction!(flow_transient, m)?)?;
    m.add_function(wrap_pyfunction!(check_boundary_kind, m)?)?;
    m.add_function(wrap_pyfunction!(check_grid, m)?)?;
    Ok(())
}
