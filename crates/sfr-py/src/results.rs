//! Result pyclasses shared by the Cartesian flow bindings: the grid of a result and the
//! per-cell fields every 2D flow result holds. Arrays are numpy arrays made once, when
//! the result is built, and handed out by the getters (no copy per access).

use crate::arr2;
use numpy::PyArray2;
use pyo3::prelude::*;

/// The grid of a result: `nx` by `ny` cells of side `h` (d), lower-left corner `(x0, y0)`.
#[pyclass(frozen, module = "sfr._core")]
pub struct GridInfo {
    /// Cells along `x`.
    #[pyo3(get)]
    pub nx: usize,
    /// Cells along `y`.
    #[pyo3(get)]
    pub ny: usize,
    /// Cell size (d).
    #[pyo3(get)]
    pub h: f64,
    /// `x` of the lower-left corner (d).
    #[pyo3(get)]
    pub x0: f64,
    /// `y` of the lower-left corner (d).
    #[pyo3(get)]
    pub y0: f64,
    /// Planar, or axisymmetric (`x = r`, `y = z`).
    #[pyo3(get)]
    pub frame: crate::enums::Frame,
}

impl GridInfo {
    pub fn new(py: Python<'_>, g: &sfr_core::mesh::Grid) -> PyResult<Py<GridInfo>> {
        let frame = crate::enums::Frame::from_core(g.frame);
        Py::new(py, GridInfo { nx: g.nx, ny: g.ny, h: g.h, x0: g.x0, y0: g.y0, frame })
    }
}

#[pymethods]
impl GridInfo {
    fn __repr__(&self) -> String {
        format!(
            "GridInfo(nx={}, ny={}, h={}, x0={}, y0={}, frame={})",
            self.nx,
            self.ny,
            self.h,
            self.x0,
            self.y0,
            self.frame.name()
        )
    }
}

/// The per-cell fields of a 2D flow, each `(ny, nx)` unless stated: drift, spot density,
/// `u*` (cell-centred and on the faces: `face_ux` `(ny, nx + 1)`, `face_uy` `(ny + 1, nx)`)
/// and the convolved velocity.
#[pyclass(frozen, module = "sfr._core")]
pub struct FlowFields {
    #[pyo3(get)]
    pub drift_x: Py<PyArray2<f64>>,
    #[pyo3(get)]
    pub drift_y: Py<PyArray2<f64>>,
    /// Cells where the fluidisation force vanished (drift 0 there).
    #[pyo3(get)]
    pub drift_undefined: usize,
    #[pyo3(get)]
    pub rho: Py<PyArray2<f64>>,
    #[pyo3(get)]
    pub u_star_x: Py<PyArray2<f64>>,
    #[pyo3(get)]
    pub u_star_y: Py<PyArray2<f64>>,
    #[pyo3(get)]
    pub face_ux: Py<PyArray2<f64>>,
    #[pyo3(get)]
    pub face_uy: Py<PyArray2<f64>>,
    #[pyo3(get)]
    pub u_x: Py<PyArray2<f64>>,
    #[pyo3(get)]
    pub u_y: Py<PyArray2<f64>>,
}

impl FlowFields {
    /// The fields of a flow on `g` as numpy arrays.
    pub fn new(
        py: Python<'_>,
        g: &sfr_core::mesh::Grid,
        drift: sfr_core::drift::DriftField,
        rho: Vec<f64>,
        faces: sfr_core::velocity::FaceVelocity,
        u_star: (Vec<f64>, Vec<f64>),
        u: (Vec<f64>, Vec<f64>),
    ) -> PyResult<Py<FlowFields>> {
        let (nx, ny) = (g.nx, g.ny);
        let a = |r: usize, c: usize, v: Vec<f64>| arr2(py, r, c, v).map(Bound::unbind);
        let f = FlowFields {
            drift_x: a(ny, nx, drift.dx)?,
            drift_y: a(ny, nx, drift.dy)?,
            drift_undefined: drift.undefined,
            rho: a(ny, nx, rho)?,
            u_star_x: a(ny, nx, u_star.0)?,
            u_star_y: a(ny, nx, u_star.1)?,
            face_ux: a(ny, nx + 1, faces.ux)?,
            face_uy: a(ny + 1, nx, faces.uy)?,
            u_x: a(ny, nx, u.0)?,
            u_y: a(ny, nx, u.1)?,
        };
        Py::new(py, f)
    }
}

/// Seconds per stage of the pipeline (core), as `sfr_core::domain::Timings`.
#[pyclass(frozen, module = "sfr._core")]
pub struct Timings {
    #[pyo3(get)]
    stress: f64,
    #[pyo3(get)]
    drift: f64,
    #[pyo3(get)]
    assembly: f64,
    #[pyo3(get)]
    factor: f64,
    #[pyo3(get)]
    solve: f64,
    #[pyo3(get)]
    velocity: f64,
    #[pyo3(get)]
    convolution: f64,
}

impl Timings {
    pub fn new(py: Python<'_>, t: &sfr_core::domain::Timings) -> PyResult<Py<Timings>> {
        Py::new(
            py,
            Timings {
                stress: t.stress,
                drift: t.drift,
                assembly: t.assembly,
                factor: t.factor,
                solve: t.solve,
                velocity: t.velocity,
                convolution: t.convolution,
            },
        )
    }
}

#[pymethods]
impl Timings {
    /// `(stage, seconds)` in pipeline order.
    fn items(&self) -> Vec<(&'static str, f64)> {
        vec![
            ("stress", self.stress),
            ("drift", self.drift),
            ("assembly", self.assembly),
            ("factor", self.factor),
            ("solve", self.solve),
            ("velocity", self.velocity),
            ("convolution", self.convolution),
        ]
    }
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<GridInfo>()?;
    m.add_class::<Timings>()?;
    m.add_class::<FlowFields>()?;
    Ok(())
}
