//! Bindings of the exact stress states and the 1D shear presets (`sfr-core` modules
//! `exact` and `oned`): each preset's parameters are a pyclass validated once by its
//! keyword constructor, one function ([`solve_1d`]) solves any of them, and the results
//! are pyclasses with typed getters.

use crate::args::{core, finite, friction, positive, Real};
use crate::enums::{BoostLaw, Bottom, HeapFrame, Normalisation, ProfileKernel, Scheme};
use crate::to_py;
use numpy::{PyArray1, PyReadonlyArray1};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use sfr_core::error::fmt_f64;
use sfr_core::oned::{self, CouetteParams, PlateParams, Profile1d};
use sfr_core::spot::FluxScheme;
use sfr_core::stress::exact::{CouetteState, HeapState, PlateDragState};
use sfr_core::stress::MohrCoulomb;
use sfr_core::SfrError;

type Pair<'py> = (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>);

fn v1(a: &PyReadonlyArray1<'_, f64>) -> Vec<f64> {
    a.as_array().iter().copied().collect()
}

fn points<'py>(
    py: Python<'py>,
    x: &PyReadonlyArray1<'_, f64>,
    y: &PyReadonlyArray1<'_, f64>,
    f: &(dyn Fn(f64, f64) -> sfr_core::Result<(f64, f64)> + Sync),
) -> PyResult<Pair<'py>> {
    let (xs, ys) = (v1(x), v1(y));
    if xs.len() != ys.len() {
        return Err(to_py(SfrError::Shape(format!("x has {} points, y {}", xs.len(), ys.len()))));
    }
    let out: sfr_core::Result<Vec<(f64, f64)>> = py.detach(|| xs.iter().zip(&ys).map(|(&a, &b)| f(a, b)).collect());
    let out = out.map_err(to_py)?;
    let (p, psi): (Vec<f64>, Vec<f64>) = out.into_iter().unzip();
    Ok((PyArray1::from_vec(py, p), PyArray1::from_vec(py, psi)))
}

/// Exact annular Couette state `(p, psi)` at Cartesian points (`p` in units of `p_w`,
/// `psi` rad from `+x`).
#[pyfunction]
#[pyo3(signature = (phi, r_w, x, y, sense=1.0))]
fn exact_couette<'py>(
    py: Python<'py>,
    phi: f64,
    r_w: f64,
    x: PyReadonlyArray1<'py, f64>,
    y: PyReadonlyArray1<'py, f64>,
    sense: f64,
) -> PyResult<Pair<'py>> {
    let st = CouetteState::new(phi, r_w, sense).map_err(to_py)?;
    points(py, &x, &y, &|a, b| st.at(a, b))
}

/// Exact plate-drag state `(p, psi)` at lab points `y <= 0` (plate at `y = 0`).
#[pyfunction]
#[pyo3(signature = (phi, q0, x, y, direction=1.0))]
fn exact_plate_drag<'py>(
    py: Python<'py>,
    phi: f64,
    q0: f64,
    x: PyReadonlyArray1<'py, f64>,
    y: PyReadonlyArray1<'py, f64>,
    direction: f64,
) -> PyResult<Pair<'py>> {
    let st = PlateDragState::new(phi, q0, direction).map_err(to_py)?;
    points(py, &x, &y, &|a, b| st.at(a, b))
}

/// Exact heap state `(p, psi)`; `frame` is `"heap"` (surface along `+x`) or `"lab"`.
#[pyfunction]
#[pyo3(signature = (phi, x, y, frame=HeapFrame::Heap))]
fn exact_heap<'py>(
    py: Python<'py>,
    phi: f64,
    x: PyReadonlyArray1<'py, f64>,
    y: PyReadonlyArray1<'py, f64>,
    frame: HeapFrame,
) -> PyResult<Pair<'py>> {
    let st = HeapState::new(phi).map_err(to_py)?;
    match frame {
        HeapFrame::Heap => points(py, &x, &y, &|a, b| st.at(a, b)),
        HeapFrame::Lab => points(py, &x, &y, &|a, b| st.at_lab(a, b)),
    }
}

/// Exact wide-silo active state `(p, psi)` at heights `y` below the surface `top`.
#[pyfunction]
fn exact_silo<'py>(
    py: Python<'py>,
    phi: f64,
    top: f64,
    x: PyReadonlyArray1<'py, f64>,
    y: PyReadonlyArray1<'py, f64>,
) -> PyResult<Pair<'py>> {
    let mat = MohrCoulomb::from_degrees(phi).map_err(to_py)?;
    points(py, &x, &y, &|_a, b| sfr_core::stress::exact::silo_at(&mat, top, b))
}

/// A solved 1D profile (nodes: the moving boundary, the cell centres, the far end).
#[pyclass(frozen, module = "sfr._core", name = "Profile1d")]
pub struct PyProfile1d {
    p: Profile1d,
}

#[pymethods]
impl PyProfile1d {
    /// Node positions: distance from the moving boundary (d).
    #[getter]
    fn s<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.p.s)
    }
    /// Spot density (1 in the first cell).
    #[getter]
    fn rho<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.p.rho)
    }
    /// Drift component along `s`.
    #[getter]
    fn drift_s<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.p.drift_s)
    }
    /// Tangential drift component.
    #[getter]
    fn drift_t<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.p.drift_t)
    }
    /// Raw unconvolved velocity `-L_s d_t rho`.
    #[getter]
    fn u_star_raw<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.p.u_star_raw)
    }
    /// Unconvolved velocity in the frame found.
    #[getter]
    fn u_star<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.p.u_star)
    }
    /// Convolved velocity (`u_star` without convolution).
    #[getter]
    fn u<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.p.u)
    }
    /// Amplitude on the raw `u*`.
    #[getter]
    fn amplitude(&self) -> f64 {
        self.p.amplitude
    }
    /// Rigid motion added: `Omega` (polar) or `U` (planar).
    #[getter]
    fn rigid(&self) -> f64 {
        self.p.rigid
    }
    /// `u(0)` over the moving boundary's speed.
    #[getter]
    fn slip_ratio(&self) -> f64 {
        self.p.slip_ratio
    }
    /// Largest spot flux left (relative; round-off).
    #[getter]
    fn flux_residual(&self) -> f64 {
        self.p.flux_residual
    }
    /// Whether the drift vanishes everywhere (then `u = 0`).
    #[getter]
    fn zero_drift(&self) -> bool {
        self.p.zero_drift
    }
    /// Distance where `u/u[0]` falls to 1/2 (d), `None` if it never does.
    #[getter]
    fn half_width(&self) -> Option<f64> {
        oned::half_width(&self.p.s, &self.p.u)
    }
    /// Distance where `u_star/u_star[0]` falls to 1/2 (d), `None` if it never does.
    #[getter]
    fn half_width_star(&self) -> Option<f64> {
        oned::half_width(&self.p.s, &self.p.u_star)
    }
}

/// The Couette preset's solution: the profile (`s = r - r_w`) and the stress on its nodes.
#[pyclass(frozen, module = "sfr._core")]
pub struct CouetteSolution {
    #[pyo3(get)]
    profile: Py<PyProfile1d>,
    p: Vec<f64>,
    psi_star: Vec<f64>,
}

#[pymethods]
impl CouetteSolution {
    /// Mean stress on the nodes (units of `p_w`).
    #[getter]
    fn p<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.p)
    }
    /// Angle of the major stress from `r^` on the nodes (rad).
    #[getter]
    fn psi_star<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.psi_star)
    }
}

/// The plate-drag preset's solution: the profile (`s` = depth below the plate) and the
/// stress on its nodes.
#[pyclass(frozen, module = "sfr._core")]
pub struct PlateDragSolution {
    #[pyo3(get)]
    profile: Py<PyProfile1d>,
    q: Vec<f64>,
    psi: Vec<f64>,
}

#[pymethods]
impl PlateDragSolution {
    /// `p/f_g` on the nodes (d).
    #[getter]
    fn q<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.q)
    }
    /// Major stress angle on the nodes (rad, lab frame, y up).
    #[getter]
    fn psi<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.psi)
    }
}

/// The heap preset's solution: the profile (`s` = depth) and its decay lengths (d).
#[pyclass(frozen, module = "sfr._core")]
pub struct HeapSolution {
    #[pyo3(get)]
    profile: Py<PyProfile1d>,
    /// Least-squares decay length of `u` (d).
    #[pyo3(get)]
    decay_length_fit: f64,
    /// Decay length of theory §8 (d).
    #[pyo3(get)]
    decay_length: f64,
}

/// Parameters of the annular Couette preset (paper §IV.B), validated once.
#[pyclass(frozen, module = "sfr._core", name = "CouetteParams")]
pub struct PyCouetteParams {
    c: CouetteParams,
}

#[pymethods]
impl PyCouetteParams {
    /// `r_outer=None`: `r_w + 30`.
    #[new]
    #[pyo3(signature = (*, phi, spot_size, r_w, r_outer, cell, kernel, normalisation, scheme))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        phi: Real,
        spot_size: Real,
        r_w: Real,
        r_outer: Option<Real>,
        cell: Real,
        kernel: ProfileKernel,
        normalisation: Normalisation,
        scheme: Scheme,
    ) -> PyResult<Self> {
        let phi = friction("phi", phi)?;
        let spot_size = positive("spot_size", spot_size)?;
        let r_w = positive("r_w", r_w)?;
        let cell = positive("cell", cell)?;
        let r_outer = positive("r_outer", r_outer.unwrap_or(Real(Ok(r_w + 30.0))))?;
        let (kernel, scheme) = (kernel.core(), scheme.core());
        let c = CouetteParams {
            phi_deg: phi,
            spot_size,
            r_w,
            r_outer,
            cell,
            kernel,
            normalisation: normalisation.core(),
            scheme,
        };
        Ok(PyCouetteParams { c })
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
    fn kernel(&self) -> &'static str {
        ProfileKernel::from_core(self.c.kernel).name()
    }
    #[getter]
    fn normalisation(&self) -> &'static str {
        match self.c.normalisation {
            oned::Normalisation::UStar => Normalisation::UStar.name(),
            oned::Normalisation::Convolved => Normalisation::Convolved.name(),
        }
    }
    #[getter]
    fn scheme(&self) -> &'static str {
        Scheme::from_core(self.c.scheme).name()
    }
}

/// Parameters of the plate-drag preset (paper §IV.C), validated once.
#[pyclass(frozen, module = "sfr._core", name = "PlateDragParams")]
pub struct PyPlateDragParams {
    c: PlateParams,
}

#[pymethods]
impl PyPlateDragParams {
    #[new]
    #[pyo3(signature = (*, phi, spot_size, q0, depth, cell, kernel, normalisation, scheme, bottom))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        phi: Real,
        spot_size: Real,
        q0: Real,
        depth: Real,
        cell: Real,
        kernel: ProfileKernel,
        normalisation: Normalisation,
        scheme: Scheme,
        bottom: Bottom,
    ) -> PyResult<Self> {
        let c = PlateParams {
            phi_deg: friction("phi", phi)?,
            spot_size: positive("spot_size", spot_size)?,
            q0: positive("q0", q0)?,
            depth: positive("depth", depth)?,
            cell: positive("cell", cell)?,
            kernel: kernel.core(),
            normalisation: normalisation.core(),
            scheme: scheme.core(),
            semi_infinite: bottom.core(),
        };
        Ok(PyPlateDragParams { c })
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
    fn cell(&self) -> f64 {
        self.c.cell
    }
    #[getter]
    fn kernel(&self) -> &'static str {
        ProfileKernel::from_core(self.c.kernel).name()
    }
    #[getter]
    fn normalisation(&self) -> &'static str {
        match self.c.normalisation {
            oned::Normalisation::UStar => Normalisation::UStar.name(),
            oned::Normalisation::Convolved => Normalisation::Convolved.name(),
        }
    }
    #[getter]
    fn scheme(&self) -> &'static str {
        Scheme::from_core(self.c.scheme).name()
    }
    #[getter]
    fn bottom(&self) -> &'static str {
        if self.c.semi_infinite { Bottom::SemiInfinite } else { Bottom::Rest }.name()
    }
}

/// Parameters of the heap preset (paper §IV.D), validated once.
#[pyclass(frozen, module = "sfr._core")]
pub struct HeapParams {
    #[pyo3(get)]
    phi: f64,
    #[pyo3(get)]
    spot_size: f64,
    #[pyo3(get)]
    depth: f64,
    #[pyo3(get)]
    cell: f64,
    sc: FluxScheme,
}

#[pymethods]
impl HeapParams {
    #[new]
    #[pyo3(signature = (*, phi, spot_size, depth, cell, scheme))]
    fn new(phi: Real, spot_size: Real, depth: Real, cell: Real, scheme: Scheme) -> PyResult<Self> {
        Ok(HeapParams {
            phi: friction("phi", phi)?,
            spot_size: positive("spot_size", spot_size)?,
            depth: positive("depth", depth)?,
            cell: positive("cell", cell)?,
            sc: scheme.core(),
        })
    }
    #[getter]
    fn scheme(&self) -> &'static str {
        Scheme::from_core(self.sc).name()
    }
}

/// Parameters of the inclined plane (paper §V), validated once: the SFR part's and the
/// composite's (`tilt`, `bagnold_fraction`, `beta`, `surface_speed`).
#[pyclass(frozen, module = "sfr._core")]
pub struct InclinedParams {
    #[pyo3(get)]
    phi: f64,
    #[pyo3(get)]
    spot_size: f64,
    #[pyo3(get)]
    height: f64,
    #[pyo3(get)]
    tilt: f64,
    #[pyo3(get)]
    bagnold_fraction: f64,
    #[pyo3(get)]
    cell: f64,
    #[pyo3(get)]
    beta: f64,
    #[pyo3(get)]
    surface_speed: Option<f64>,
    sc: FluxScheme,
}

#[pymethods]
impl InclinedParams {
    #[new]
    #[pyo3(signature = (*, phi, spot_size, height, tilt, bagnold_fraction, cell, scheme, beta, surface_speed))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        phi: Real,
        spot_size: Real,
        height: Real,
        tilt: Real,
        bagnold_fraction: Real,
        cell: Real,
        scheme: Scheme,
        beta: Real,
        surface_speed: Option<Real>,
    ) -> PyResult<Self> {
        let phi = friction("phi", phi)?;
        let spot_size = positive("spot_size", spot_size)?;
        let height = positive("height", height)?;
        let tilt = positive("tilt", tilt)?;
        let cell = positive("cell", cell)?;
        if !(tilt < 90.0 - phi) {
            return Err(PyValueError::new_err(format!(
                "invalid tilt = {}: allowed degrees in (0, 90 - phi) = (0, {})",
                fmt_f64(tilt),
                fmt_f64(90.0 - phi)
            )));
        }
        let f = finite("bagnold_fraction", bagnold_fraction)?;
        if !(0.0..=1.0).contains(&f) {
            return Err(PyValueError::new_err(format!("invalid bagnold_fraction = {}: allowed [0, 1]", fmt_f64(f))));
        }
        let beta = positive("beta", beta)?;
        let surface_speed = surface_speed.map(|v| positive("surface_speed", v)).transpose()?;
        let sc = scheme.core();
        Ok(InclinedParams { phi, spot_size, height, tilt, bagnold_fraction: f, cell, beta, surface_speed, sc })
    }
    #[getter]
    fn scheme(&self) -> &'static str {
        Scheme::from_core(self.sc).name()
    }
}

/// Parameters of planar shear without gravity (paper §V.F.1), validated once.
#[pyclass(frozen, module = "sfr._core")]
pub struct PlanarShearParams {
    #[pyo3(get)]
    phi: f64,
    #[pyo3(get)]
    spot_size: f64,
    #[pyo3(get)]
    gap: f64,
    #[pyo3(get)]
    delta_tau: f64,
    #[pyo3(get)]
    cell: f64,
}

#[pymethods]
impl PlanarShearParams {
    #[new]
    #[pyo3(signature = (*, phi, spot_size, gap, delta_tau, cell))]
    fn new(phi: Real, spot_size: Real, gap: Real, delta_tau: Real, cell: Real) -> PyResult<Self> {
        Ok(PlanarShearParams {
            phi: friction("phi", phi)?,
            spot_size: positive("spot_size", spot_size)?,
            gap: positive("gap", gap)?,
            delta_tau: positive("delta_tau", delta_tau)?,
            cell: positive("cell", cell)?,
        })
    }
}

/// A 1D preset's parameters: which solve [`solve_1d`] runs.
#[derive(FromPyObject)]
enum Preset1d<'py> {
    Couette(Bound<'py, PyCouetteParams>),
    PlateDrag(Bound<'py, PyPlateDragParams>),
    Heap(Bound<'py, HeapParams>),
    Inclined(Bound<'py, InclinedParams>),
    PlanarShear(Bound<'py, PlanarShearParams>),
}

/// "the drift vanishes" when `phi` is so small that `F_net` vanishes to round-off.
fn flowing(phi: f64, p: &Profile1d) -> PyResult<()> {
    if p.zero_drift || p.u.first().is_none_or(|&u| u == 0.0) {
        return Err(PyValueError::new_err(format!(
            "invalid phi = {}: the drift vanishes (no SFR flow); allowed a larger angle",
            fmt_f64(phi)
        )));
    }
    Ok(())
}

fn profile(py: Python<'_>, p: Profile1d) -> PyResult<Py<PyProfile1d>> {
    Py::new(py, PyProfile1d { p })
}

/// Solves a 1D preset: `CouetteParams` → `CouetteSolution`, `PlateDragParams` →
/// `PlateDragSolution`, `HeapParams` → `HeapSolution`, `InclinedParams` (its SFR part,
/// base at rest, `u(0) = 1`) and `PlanarShearParams` (zero, `zero_drift = True`) →
/// `Profile1d`. The GIL is released during the solve.
#[pyfunction]
fn solve_1d(py: Python<'_>, params: Preset1d<'_>) -> PyResult<Py<PyAny>> {
    Ok(match params {
        Preset1d::Couette(c) => {
            let c = c.get().c;
            let sol = core(py.detach(|| oned::couette(&c)))?;
            flowing(c.phi_deg, &sol.profile)?;
            let profile = profile(py, sol.profile)?;
            Py::new(py, CouetteSolution { profile, p: sol.p, psi_star: sol.psi_star })?.into_any()
        }
        Preset1d::PlateDrag(c) => {
            let c = c.get().c;
            let sol = core(py.detach(|| oned::plate_drag(&c)))?;
            flowing(c.phi_deg, &sol.profile)?;
            let profile = profile(py, sol.profile)?;
            Py::new(py, PlateDragSolution { profile, q: sol.q, psi: sol.psi })?.into_any()
        }
        Preset1d::Heap(h) => {
            let h = h.get();
            let (phi, ls, depth, cell, sc) = (h.phi, h.spot_size, h.depth, h.cell, h.sc);
            let (p, lam) = core(py.detach(|| oned::heap(phi, ls, depth, cell, sc)))?;
            let decay_length = core(oned::heap_decay_length(phi, ls))?;
            let profile = profile(py, p)?;
            Py::new(py, HeapSolution { profile, decay_length_fit: lam, decay_length })?.into_any()
        }
        Preset1d::Inclined(c) => {
            let c = c.get();
            let (phi, ls, h, cell, sc) = (c.phi, c.spot_size, c.height, c.cell, c.sc);
            profile(py, core(py.detach(|| oned::inclined_sfr(phi, ls, h, cell, sc)))?)?.into_any()
        }
        Preset1d::PlanarShear(c) => {
            let c = c.get();
            profile(py, core(oned::planar_shear_sfr(c.phi, c.spot_size, c.gap, c.cell))?)?.into_any()
        }
    })
}

/// The heap decay length of theory §8 (d).
#[pyfunction]
fn heap_decay_length(phi: Real, spot_size: Real) -> PyResult<f64> {
    let (phi, spot_size) = (phi.get("phi")?, spot_size.get("spot_size")?);
    let lam = core(oned::heap_decay_length(phi, spot_size))?;
    if !lam.is_finite() {
        return Err(PyValueError::new_err(format!(
            "invalid phi = {}, spot_size = {}: the decay length overflows",
            fmt_f64(phi),
            fmt_f64(spot_size)
        )));
    }
    Ok(lam)
}

/// Bagnold velocity from the excess on the nodes `s` (zero at the last node);
/// `r_w` given: polar shear planes.
#[pyfunction]
#[pyo3(signature = (s, excess, beta=Real(Ok(1.0)), r_w=None))]
fn bagnold_profile<'py>(
    py: Python<'py>,
    s: PyReadonlyArray1<'py, f64>,
    excess: PyReadonlyArray1<'py, f64>,
    beta: Real,
    r_w: Option<f64>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let beta = beta.get("beta")?;
    let g = match r_w {
        None => oned::Geometry::Planar,
        Some(r) => oned::Geometry::Polar { r_w: sfr_core::error::positive("r_w", r).map_err(to_py)? },
    };
    let u = oned::bagnold(g, &v1(&s), &v1(&excess), beta).map_err(to_py)?;
    Ok(PyArray1::from_vec(py, u))
}

/// Couette excess on circles `r_w + s` (units of `p_w`) and the width where positive.
#[pyfunction]
#[pyo3(signature = (phi, r_w, fraction, s, law=BoostLaw::Torque))]
fn couette_excess<'py>(
    py: Python<'py>,
    phi: f64,
    r_w: f64,
    fraction: Real,
    s: PyReadonlyArray1<'py, f64>,
    law: BoostLaw,
) -> PyResult<(Bound<'py, PyArray1<f64>>, f64)> {
    let (e, w) = oned::couette_excess(phi, r_w, fraction.get("fraction")?, law.core(), &v1(&s)).map_err(to_py)?;
    Ok((PyArray1::from_vec(py, e), w))
}

/// Plate-drag excess `Delta tau - mu y'` on the exact stress (units of `f_g d`).
#[pyfunction]
fn plate_excess<'py>(
    py: Python<'py>,
    phi: f64,
    q0: f64,
    delta_tau: Real,
    s: PyReadonlyArray1<'py, f64>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let delta_tau = positive("delta_tau", delta_tau)?;
    let e = oned::plate_excess(phi, q0, delta_tau, &v1(&s)).map_err(to_py)?;
    Ok(PyArray1::from_vec(py, e))
}

/// Composite `alpha u_sfr + u_bag` with `alpha` from `u(0) = v_wall`.
#[pyfunction]
#[pyo3(signature = (u_sfr, u_bag, v_wall=1.0))]
fn composite<'py>(
    py: Python<'py>,
    u_sfr: PyReadonlyArray1<'py, f64>,
    u_bag: PyReadonlyArray1<'py, f64>,
    v_wall: f64,
) -> PyResult<(f64, Bound<'py, PyArray1<f64>>)> {
    let (a, u) = oned::composite(&v1(&u_sfr), &v1(&u_bag), v_wall).map_err(to_py)?;
    Ok((a, PyArray1::from_vec(py, u)))
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(exact_couette, m)?)?;
    m.add_function(wrap_pyfunction!(exact_plate_drag, m)?)?;
    m.add_function(wrap_pyfunction!(exact_heap, m)?)?;
    m.add_function(wrap_pyfunction!(exact_silo, m)?)?;
    m.add_function(wrap_pyfunction!(solve_1d, m)?)?;
    m.add_function(wrap_pyfunction!(heap_decay_length, m)?)?;
    m.add_function(wrap_pyfunction!(bagnold_profile, m)?)?;
    m.add_function(wrap_pyfunction!(couette_excess, m)?)?;
    m.add_function(wrap_pyfunction!(plate_excess, m)?)?;
    m.add_function(wrap_pyfunction!(composite, m)?)?;
    m.add_class::<PyProfile1d>()?;
    m.add_class::<CouetteSolution>()?;
    m.add_class::<PlateDragSolution>()?;
    m.add_class::<HeapSolution>()?;
    m.add_class::<PyCouetteParams>()?;
    m.add_class::<PyPlateDragParams>()?;
    m.add_class::<HeapParams>()?;
    m.add_class::<InclinedParams>()?;
    m.add_class::<PlanarShearParams>()?;
    Ok(())
}
