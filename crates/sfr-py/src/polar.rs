//! Bindings of the SFR on tensor grids (`sfr_core::polar`): 2D annular Couette and
//! x-periodic plate dragging, with their frames. Parameters are pyclasses validated
//! once by their keyword constructors; the solution is a pyclass with typed getters.

use crate::args::{finite, friction, positive, Real};
use crate::arr2;
use crate::enums::{Faces, Normalisation};
use crate::enums::{ProfileKernel, Solver};
use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;
use sfr_core::polar::sfr::{couette_2d, plate_drag_2d, Couette2dParams, Frame2d, Plate2dParams, Sfr2dSolution, Wall};
use sfr_core::velocity::Kernel;

/// A 2D shear solution on a tensor grid: fields `(ns, nt)` (rows along the normal
/// coordinate `s`, radius or height; columns along `t`, angle or `x`), profiles on the
/// nodes `s_lo`, the cell centres, `s_hi`.
#[pyclass(frozen, module = "sfr._core")]
pub struct Shear2dSolution {
    s: Sfr2dSolution,
}

fn field<'py>(py: Python<'py>, s: &Sfr2dSolution, v: &[f64]) -> PyResult<Bound<'py, PyArray2<f64>>> {
    arr2(py, s.grid.ns, s.grid.nt, v.to_vec())
}

#[pymethods]
impl Shear2dSolution {
    /// Normal component of the convolved velocity per cell.
    #[getter]
    fn u_s<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        field(py, &self.s, &self.s.u.us)
    }
    /// Tangential component of the convolved velocity per cell.
    #[getter]
    fn u_t<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        field(py, &self.s, &self.s.u.ut)
    }
    /// Cartesian x component of the convolved velocity per cell.
    #[getter]
    fn u_x<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        field(py, &self.s, &self.s.u.ux)
    }
    /// Cartesian y component of the convolved velocity per cell.
    #[getter]
    fn u_y<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        field(py, &self.s, &self.s.u.uy)
    }
    /// Normal component of the `A u*_raw + rigid` per cell.
    #[getter]
    fn u_star_s<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        field(py, &self.s, &self.s.u_star.us)
    }
    /// Tangential component of the `A u*_raw + rigid` per cell.
    #[getter]
    fn u_star_t<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        field(py, &self.s, &self.s.u_star.ut)
    }
    /// Cartesian x component of the `A u*_raw + rigid` per cell.
    #[getter]
    fn u_star_x<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        field(py, &self.s, &self.s.u_star.ux)
    }
    /// Cartesian y component of the `A u*_raw + rigid` per cell.
    #[getter]
    fn u_star_y<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        field(py, &self.s, &self.s.u_star.uy)
    }
    /// Normal component of the raw `u* = -L_s J` per cell.
    #[getter]
    fn u_star_raw_s<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        field(py, &self.s, &self.s.u_star_raw.us)
    }
    /// Tangential component of the raw `u* = -L_s J` per cell.
    #[getter]
    fn u_star_raw_t<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        field(py, &self.s, &self.s.u_star_raw.ut)
    }
    /// Cartesian x component of the raw `u* = -L_s J` per cell.
    #[getter]
    fn u_star_raw_x<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        field(py, &self.s, &self.s.u_star_raw.ux)
    }
    /// Cartesian y component of the raw `u* = -L_s J` per cell.
    #[getter]
    fn u_star_raw_y<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        field(py, &self.s, &self.s.u_star_raw.uy)
    }
    /// Amplitude on the raw `u*`.
    #[getter]
    fn amplitude(&self) -> f64 {
        self.s.amplitude
    }
    /// Rigid motion of the frame found: `Omega` (polar) or `U` (planar).
    #[getter]
    fn rigid(&self) -> f64 {
        self.s.rigid
    }
    /// Convolved speed at the moving wall over its speed.
    #[getter]
    fn slip_ratio(&self) -> f64 {
        self.s.slip_ratio
    }
    /// `max |div u*|` times the cell over `max |u*|` (round-off).
    #[getter]
    fn divergence(&self) -> f64 {
        self.s.divergence
    }
    /// Largest variation along `t` over `max |u|` (round-off when `t`-invariant).
    #[getter]
    fn t_variation(&self) -> f64 {
        self.s.t_variation
    }
    /// Relative residual of the LU solve.
    #[getter]
    fn residual(&self) -> f64 {
        self.s.residual
    }
    /// Residual of the row dropped from the singular system.
    #[getter]
    fn dropped_row_residual(&self) -> f64 {
        self.s.dropped_row_residual
    }
    /// Cells along `s`.
    #[getter]
    fn ns(&self) -> usize {
        self.s.grid.ns
    }
    /// Cells along `t`.
    #[getter]
    fn nt(&self) -> usize {
        self.s.grid.nt
    }
    /// The grid's extent along `s` (radius or height, d) and `t` (angle, rad, or `x`, d).
    #[getter]
    fn s_lo(&self) -> f64 {
        self.s.grid.s_lo
    }
    #[getter]
    fn s_hi(&self) -> f64 {
        self.s.grid.s_hi
    }
    #[getter]
    fn t_lo(&self) -> f64 {
        self.s.grid.t_lo
    }
    #[getter]
    fn t_hi(&self) -> f64 {
        self.s.grid.t_hi
    }
    /// Spot density per cell.
    #[getter]
    fn rho<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        field(py, &self.s, &self.s.rho)
    }
    /// The profile nodes' normal coordinate (radius or height, d).
    #[getter]
    fn nodes<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.s.s)
    }
    /// `t`-averaged spot density on the nodes.
    #[getter]
    fn profile_rho<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.s.profile_rho)
    }
    /// `t`-averaged tangential `u*` on the nodes.
    #[getter]
    fn profile_u_star<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.s.profile_u_star)
    }
    /// `t`-averaged tangential convolved `u` on the nodes.
    #[getter]
    fn profile_u<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.s.profile_u)
    }
    /// The linear solver used.
    #[getter]
    fn method(&self) -> &'static str {
        self.s.method
    }
}

fn frame(v_moving: f64, v_far: Option<f64>, moving: Wall) -> Frame2d {
    match (v_far, moving) {
        (None, w) => Frame2d::OneWall { wall: w, v: v_moving },
        (Some(f), Wall::Lo) => Frame2d::TwoWalls { v_lo: v_moving, v_hi: f },
        (Some(f), Wall::Hi) => Frame2d::TwoWalls { v_lo: f, v_hi: v_moving },
    }
}

fn convolution(kernel: ProfileKernel, n: Normalisation) -> PyResult<Option<(Kernel, sfr_core::oned::Normalisation)>> {
    Ok(kernel.core().map(|k| (k, n.core())))
}

/// Parameters of the annular Couette cell on a polar grid (inner wall moving at
/// `v_inner`, outer at `v_outer`; `v_outer=None`: one wall, the medium beyond the outer
/// wall at rest, no rigid motion; `r_outer=None`: `r_w + 10`), validated once.
#[pyclass(frozen, module = "sfr._core", name = "Couette2dParams")]
pub struct PyCouette2dParams {
    c: Couette2dParams,
    #[pyo3(get)]
    v_inner: f64,
    #[pyo3(get)]
    v_outer: Option<f64>,
    #[pyo3(get)]
    kernel: &'static str,
    #[pyo3(get)]
    normalisation: &'static str,
    #[pyo3(get)]
    faces: &'static str,
    #[pyo3(get)]
    solver: &'static str,
}

#[pymethods]
impl PyCouette2dParams {
    #[new]
    #[pyo3(signature = (*, phi, spot_size, r_w, r_outer, cell, cell_t, v_inner, v_outer, kernel, normalisation, faces, solver=Solver::Auto))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        phi: Real,
        spot_size: Real,
        r_w: Real,
        r_outer: Option<Real>,
        cell: Real,
        cell_t: Real,
        v_inner: Real,
        v_outer: Option<Real>,
        kernel: ProfileKernel,
        normalisation: Normalisation,
        faces: Faces,
        solver: Solver,
    ) -> PyResult<Self> {
        let phi = friction("phi", phi)?;
        let (spot_size, r_w) = (positive("spot_size", spot_size)?, positive("r_w", r_w)?);
        let (cell, cell_t) = (positive("cell", cell)?, positive("cell_t", cell_t)?);
        let r_outer = positive("r_outer", r_outer.unwrap_or(Real(Ok(r_w + 10.0))))?;
        let v_inner = finite("v_inner", v_inner)?;
        let v_outer = v_outer.map(|v| finite("v_outer", v)).transpose()?;
        let c = Couette2dParams {
            phi_deg: phi,
            spot_size,
            r_w,
            r_outer,
            cell,
            cell_t,
            frame: frame(v_inner, v_outer, Wall::Lo),
            convolution: convolution(kernel, normalisation)?,
            faces: faces.core(),
            solver: solver.core(),
        };
        Ok(PyCouette2dParams {
            c,
            v_inner,
            v_outer,
            kernel: kernel.name(),
            normalisation: normalisation.name(),
            faces: faces.name(),
            solver: solver.name(),
        })
    }
    #[getter]
    fn phi(&self) -> f64 {
        self.c.phi_deg
    }
    #[getter]
    fn spot_size(&self) -> f64 {
        self.c.spot_size
    }
    #[getter]
    fn r_w(&self) -> f64 {
        self.c.r_w
    }
    #[getter]
    fn r_outer(&self) -> f64 {
        self.c.r_outer
    }
    #[getter]
    fn cell(&self) -> f64 {
        self.c.cell
    }
    #[getter]
    fn cell_t(&self) -> f64 {
        self.c.cell_t
    }
}

/// Parameters of plate dragging on an x-periodic planar grid (plate at `y = 0` moving
/// at `v_plate` along `+x`, bed down to `y = -depth`; `v_base=None`: semi-infinite bed,
/// no rigid translation, else a rough floor moving at `v_base`), validated once.
#[pyclass(frozen, module = "sfr._core", name = "PlateDrag2dParams")]
pub struct PyPlateDrag2dParams {
    c: Plate2dParams,
    #[pyo3(get)]
    v_plate: f64,
    #[pyo3(get)]
    v_base: Option<f64>,
    #[pyo3(get)]
    kernel: &'static str,
    #[pyo3(get)]
    normalisation: &'static str,
    #[pyo3(get)]
    faces: &'static str,
    #[pyo3(get)]
    solver: &'static str,
}

#[pymethods]
impl PyPlateDrag2dParams {
    #[new]
    #[pyo3(signature = (*, phi, spot_size, q0, depth, width, cell, cell_t, v_plate, v_base, kernel, normalisation, faces, solver=Solver::Auto))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        phi: Real,
        spot_size: Real,
        q0: Real,
        depth: Real,
        width: Real,
        cell: Real,
        cell_t: Real,
        v_plate: Real,
        v_base: Option<Real>,
        kernel: ProfileKernel,
        normalisation: Normalisation,
        faces: Faces,
        solver: Solver,
    ) -> PyResult<Self> {
        let phi = friction("phi", phi)?;
        let (spot_size, q0) = (positive("spot_size", spot_size)?, positive("q0", q0)?);
        let (depth, width) = (positive("depth", depth)?, positive("width", width)?);
        let (cell, cell_t) = (positive("cell", cell)?, positive("cell_t", cell_t)?);
        let v_plate = finite("v_plate", v_plate)?;
        let v_base = v_base.map(|v| finite("v_base", v)).transpose()?;
        let c = Plate2dParams {
            phi_deg: phi,
            spot_size,
            q0,
            depth,
            width,
            cell,
            cell_t,
            frame: frame(v_plate, v_base, Wall::Hi),
            convolution: convolution(kernel, normalisation)?,
            faces: faces.core(),
            solver: solver.core(),
        };
        Ok(PyPlateDrag2dParams {
            c,
            v_plate,
            v_base,
            kernel: kernel.name(),
            normalisation: normalisation.name(),
            faces: faces.name(),
            solver: solver.name(),
        })
    }
    #[getter]
    fn phi(&self) -> f64 {
        self.c.phi_deg
    }
    #[getter]
    fn spot_size(&self) -> f64 {
        self.c.spot_size
    }
    #[getter]
    fn q0(&self) -> f64 {
        self.c.q0
    }
    #[getter]
    fn depth(&self) -> f64 {
        self.c.depth
    }
    #[getter]
    fn width(&self) -> f64 {
        self.c.width
    }
    #[getter]
    fn cell(&self) -> f64 {
        self.c.cell
    }
    #[getter]
    fn cell_t(&self) -> f64 {
        self.c.cell_t
    }
}

/// Solves the annular Couette cell on its polar grid (direct LU, interruptible).
#[pyfunction]
pub fn couette2d_solve(py: Python<'_>, params: &PyCouette2dParams) -> PyResult<Shear2dSolution> {
    let p = params.c;
    let s = crate::run_interruptible(py, || couette_2d(&p))?;
    Ok(Shear2dSolution { s })
}

/// Solves plate dragging on its x-periodic grid (direct LU, interruptible).
#[pyfunction]
pub fn plate_drag2d_solve(py: Python<'_>, params: &PyPlateDrag2dParams) -> PyResult<Shear2dSolution> {
    let p = params.c;
    let s = crate::run_interruptible(py, || plate_drag_2d(&p))?;
    Ok(Shear2dSolution { s })
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(couette2d_solve, m)?)?;
    m.add_function(wrap_pyfunction!(plate_drag2d_solve, m)?)?;
    m.add_class::<PyCouette2dParams>()?;
    m.add_class::<PyPlateDrag2dParams>()?;
    m.add_class::<Shear2dSolution>()?;
    Ok(())
}
