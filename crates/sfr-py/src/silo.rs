//! Silo preset bindings: the parameters as one checked object ([`PySiloParams`],
//! `sfr._core.SiloParams`), the result as [`SiloSolution`].

use crate::domain::FlowSolution;
use crate::enums::{Kernel, Scheme, Solver, SourceRule, Top};
use crate::results::GridInfo;
use crate::{arr2, finite, pyf, real, to_py};
use numpy::{PyArray1, PyArray2};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use sfr_core::presets::{silo_system, solve_silo, SiloParams};
use sfr_core::spot::Tolerance;

/// The silo's parameters, checked once, when made (types, finiteness, `phi`,
/// `spot_size`, `cell`); the grid-dependent rules (multiples of `cell`, the orifice
/// range, the grid limits) are checked by the core when it builds the grid.
#[pyclass(frozen, module = "sfr._core", name = "SiloParams")]
pub struct PySiloParams {
    pub(crate) p: SiloParams,
    kernel: Kernel,
    scheme: Scheme,
    top: Top,
    source: SourceRule,
    source_strength: f64,
    solver: Solver,
}

/// The `tol` argument: a relative residual in `(0, 1)` or `"discretisation"` (checked
/// by the core's rule, [`Tolerance::validate`]).
pub(crate) fn tolerance(v: &Bound<'_, PyAny>) -> PyResult<Tolerance> {
    if let Ok(s) = v.extract::<String>() {
        return if s == "discretisation" {
            Ok(Tolerance::Discretisation)
        } else {
            Err(PyValueError::new_err(format!("invalid tol = {s:?}: allowed {}", Tolerance::ALLOWED)))
        };
    }
    let t = Tolerance::Residual(real(v, "tol")?);
    t.validate().map_err(to_py)?;
    Ok(t)
}

#[pymethods]
impl PySiloParams {
    #[new]
    #[pyo3(signature = (*, phi, spot_size, width, height, orifice, cell, source_strength, kernel=Kernel::Disk, scheme=Scheme::Sg, top=Top::Absorbing, source=SourceRule::Flux, solver=Solver::Auto, tol=None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        phi: &Bound<'_, PyAny>,
        spot_size: &Bound<'_, PyAny>,
        width: &Bound<'_, PyAny>,
        height: &Bound<'_, PyAny>,
        orifice: &Bound<'_, PyAny>,
        cell: &Bound<'_, PyAny>,
        source_strength: &Bound<'_, PyAny>,
        kernel: Kernel,
        scheme: Scheme,
        top: Top,
        source: SourceRule,
        solver: Solver,
        tol: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        // omitted (or None): the default residual tolerance, 1e-10
        let tol = tol.map(tolerance).transpose()?.unwrap_or_default();
        let phi = real(phi, "phi")?;
        let spot_size = real(spot_size, "spot_size")?;
        let width = finite(width, "width")?;
        let height = finite(height, "height")?;
        let orifice = finite(orifice, "orifice")?;
        let cell = real(cell, "cell")?;
        let source_strength = finite(source_strength, "source_strength")?;
        if !(phi.is_finite() && 0.0 < phi && phi < 90.0) {
            return Err(PyValueError::new_err(format!(
                "invalid phi = {}: allowed degrees in the open interval (0, 90)",
                pyf(phi)
            )));
        }
        if !(spot_size.is_finite() && spot_size > 0.0) {
            return Err(PyValueError::new_err(format!(
                "invalid spot_size = {}: allowed a finite number > 0 (d)",
                pyf(spot_size)
            )));
        }
        if !(cell.is_finite() && 0.0 < cell && cell <= 0.5 * spot_size) {
            return Err(PyValueError::new_err(format!(
                "invalid cell = {}: allowed (0, spot_size/2] = (0, {}] (d), so that the grid resolves the spot size",
                pyf(cell),
                pyf(0.5 * spot_size)
            )));
        }
        let p = SiloParams {
            phi_deg: phi,
            spot_size,
            width,
            height,
            orifice,
            cell,
            kernel: kernel.core(),
            scheme: scheme.core(),
            top: top.core(),
            source: source.core()(source_strength),
            solver: solver.core(),
            tol,
        };
        Ok(PySiloParams { p, kernel, scheme, top, source, source_strength, solver })
    }

    /// Internal friction angle (degrees).
    #[getter]
    fn phi(&self) -> f64 {
        self.p.phi_deg
    }
    /// Spot size `L_s` (d).
    #[getter]
    fn spot_size(&self) -> f64 {
        self.p.spot_size
    }
    /// Width (d).
    #[getter]
    fn width(&self) -> f64 {
        self.p.width
    }
    /// Fill height (d).
    #[getter]
    fn height(&self) -> f64 {
        self.p.height
    }
    /// Orifice width (d).
    #[getter]
    fn orifice(&self) -> f64 {
        self.p.orifice
    }
    /// Cell size (d).
    #[getter]
    fn cell(&self) -> f64 {
        self.p.cell
    }
    #[getter]
    fn kernel(&self) -> Kernel {
        self.kernel
    }
    #[getter]
    fn scheme(&self) -> Scheme {
        self.scheme
    }
    #[getter]
    fn top(&self) -> Top {
        self.top
    }
    #[getter]
    fn source(&self) -> SourceRule {
        self.source
    }
    #[getter]
    fn source_strength(&self) -> f64 {
        self.source_strength
    }
    #[getter]
    fn solver(&self) -> Solver {
        self.solver
    }
    /// When the multigrid solve stops: a relative residual (float) or
    /// `"discretisation"`.
    #[getter]
    fn tol<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        Ok(match self.p.tol {
            Tolerance::Residual(t) => t.into_pyobject(py)?.into_any(),
            Tolerance::Discretisation => "discretisation".into_pyobject(py)?.into_any(),
        })
    }
}

/// A silo prediction: the grid, the stress source's `p`, `psi` `(ny, nx)`, and the
/// pipeline's flow on the silo's domain (the same result as a flow on any domain).
#[pyclass(frozen, module = "sfr._core")]
pub struct SiloSolution {
    #[pyo3(get)]
    grid: Py<GridInfo>,
    #[pyo3(get)]
    p: Py<PyArray2<f64>>,
    #[pyo3(get)]
    psi: Py<PyArray2<f64>>,
    /// The flow (`sfr._core.FlowSolution`, boundaries `left wall`, `right wall`,
    /// `floor`, `free surface`, `orifice`).
    #[pyo3(get)]
    flow: Py<FlowSolution>,
}

/// Runs the silo prediction: its domain and stress source through the pipeline.
#[pyfunction]
pub fn silo_solve(py: Python<'_>, params: &Bound<'_, PySiloParams>) -> PyResult<SiloSolution> {
    let p = params.get().p;
    let s = crate::run_interruptible(py, || solve_silo(&p))?;
    let g = &s.domain.grid;
    Ok(SiloSolution {
        grid: GridInfo::new(py, g)?,
        p: arr2(py, g.ny, g.nx, s.stress.p)?.unbind(),
        psi: arr2(py, g.ny, g.nx, s.stress.psi)?.unbind(),
        flow: Py::new(py, FlowSolution::new(py, &s.domain, s.flow)?)?,
    })
}

/// The silo's spot-equation matrix in CSC form `(col_ptr, row_idx, values, rhs)`,
/// for solving the identical system with other libraries.
#[pyfunction]
#[allow(clippy::type_complexity)]
pub fn silo_matrix<'py>(
    py: Python<'py>,
    params: &Bound<'py, PySiloParams>,
) -> PyResult<(
    Bound<'py, PyArray1<i64>>,
    Bound<'py, PyArray1<i64>>,
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<f64>>,
)> {
    let p = params.get().p;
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
    m.add_class::<PySiloParams>()?;
    m.add_class::<SiloSolution>()?;
    m.add_function(wrap_pyfunction!(silo_solve, m)?)?;
    m.add_function(wrap_pyfunction!(silo_matrix, m)?)?;
    Ok(())
}
