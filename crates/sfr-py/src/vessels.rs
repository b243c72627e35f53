//! The parameters of the walled-vessel presets (`sfr.RoughSilo`, `sfr.Hopper`,
//! `sfr.CylindricalSilo`, `sfr.ConicalHopper`), checked once, in Rust, when made
//! (`sfr_core::presets::{RoughSiloGeometry, HopperGeometry, CylinderGeometry, ConeGeometry}`):
//! the Python dataclasses build one in their `__post_init__` and read the normalised
//! values (kernel, stress source, node count) back from it.

use crate::args::Real;
use crate::enums::{HoopClosure, Kernel, StressSource};
use crate::to_py;
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use sfr_core::presets::{ConeGeometry, CylinderGeometry, HopperGeometry, RoughSiloGeometry};

/// Characteristic-mesh nodes on the free surface: an integer in `[2, 65536]` (the
/// characteristic solver's range); an integral float (the command line's numbers) is
/// accepted.
fn nodes(n: &Real) -> PyResult<usize> {
    let v =
        n.get("nodes").map_err(|_| PyTypeError::new_err(format!("nodes must be an integer, got {}", n.type_name())))?;
    if !(v.is_finite() && v.fract() == 0.0 && (2.0..=65536.0).contains(&v)) {
        return Err(PyValueError::new_err(format!(
            "invalid nodes = {}: allowed an integer in [2, 65536]",
            crate::pyf(v)
        )));
    }
    Ok(v as usize)
}

/// A rough-walled silo's parameters (lengths in d, angles in degrees).
#[pyclass(frozen, module = "sfr._core")]
pub struct RoughSiloParams {
    g: RoughSiloGeometry,
    #[pyo3(get)]
    kernel: Kernel,
    #[pyo3(get)]
    stress: StressSource,
    #[pyo3(get)]
    nodes: usize,
}

#[pymethods]
impl RoughSiloParams {
    #[new]
    #[pyo3(signature = (*, phi, phi_w, spot_size, width, height, orifice, cell, kernel, stress, nodes))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        phi: Real,
        phi_w: Real,
        spot_size: Real,
        width: Real,
        height: Real,
        orifice: Real,
        cell: Real,
        kernel: Kernel,
        stress: StressSource,
        nodes: Real,
    ) -> PyResult<Self> {
        let g = RoughSiloGeometry {
            phi_deg: phi.get("phi")?,
            phi_w_deg: phi_w.get("phi_w")?,
            spot_size: spot_size.get("spot_size")?,
            width: width.get("width")?,
            height: height.get("height")?,
            orifice: orifice.get("orifice")?,
            cell: cell.get("cell")?,
        };
        g.validate().map_err(to_py)?;
        Ok(RoughSiloParams { g, kernel, stress, nodes: self::nodes(&nodes)? })
    }

    #[getter]
    fn phi(&self) -> f64 {
        self.g.phi_deg
    }
    #[getter]
    fn phi_w(&self) -> f64 {
        self.g.phi_w_deg
    }
}

/// A wedge hopper's parameters (lengths in d, angles in degrees).
#[pyclass(frozen, module = "sfr._core")]
pub struct HopperParams {
    g: HopperGeometry,
    #[pyo3(get)]
    kernel: Kernel,
    #[pyo3(get)]
    stress: StressSource,
    #[pyo3(get)]
    nodes: usize,
}

#[pymethods]
impl HopperParams {
    #[new]
    #[pyo3(signature = (*, phi, phi_w, theta_w, spot_size, orifice, height, cell, kernel, stress, nodes))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        phi: Real,
        phi_w: Real,
        theta_w: Real,
        spot_size: Real,
        orifice: Real,
        height: Real,
        cell: Real,
        kernel: Kernel,
        stress: StressSource,
        nodes: Real,
    ) -> PyResult<Self> {
        let g = HopperGeometry {
            phi_deg: phi.get("phi")?,
            phi_w_deg: phi_w.get("phi_w")?,
            theta_w_deg: theta_w.get("theta_w")?,
            spot_size: spot_size.get("spot_size")?,
            orifice: orifice.get("orifice")?,
            height: height.get("height")?,
            cell: cell.get("cell")?,
        };
        g.validate().map_err(to_py)?;
        Ok(HopperParams { g, kernel, stress, nodes: self::nodes(&nodes)? })
    }

    #[getter]
    fn theta_w(&self) -> f64 {
        self.g.theta_w_deg
    }
}

/// A cylindrical silo's parameters (lengths in d, angles in degrees; axisymmetric).
#[pyclass(frozen, module = "sfr._core")]
pub struct CylinderParams {
    #[pyo3(get)]
    kernel: Kernel,
}

#[pymethods]
impl CylinderParams {
    #[new]
    #[pyo3(signature = (*, phi, phi_w, spot_size, diameter, height, orifice, cell, kernel))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        phi: Real,
        phi_w: Real,
        spot_size: Real,
        diameter: Real,
        height: Real,
        orifice: Real,
        cell: Real,
        kernel: Kernel,
    ) -> PyResult<Self> {
        CylinderGeometry {
            phi_deg: phi.get("phi")?,
            phi_w_deg: phi_w.get("phi_w")?,
            spot_size: spot_size.get("spot_size")?,
            diameter: diameter.get("diameter")?,
            height: height.get("height")?,
            orifice: orifice.get("orifice")?,
            cell: cell.get("cell")?,
        }
        .validate()
        .map_err(to_py)?;
        Ok(CylinderParams { kernel })
    }
}

/// A conical hopper's parameters (lengths in d, angles in degrees; axisymmetric).
#[pyclass(frozen, module = "sfr._core")]
pub struct ConeParams {
    #[pyo3(get)]
    kernel: Kernel,
    #[pyo3(get)]
    closure: HoopClosure,
}

#[pymethods]
impl ConeParams {
    #[new]
    #[pyo3(signature = (*, phi, phi_w, theta_w, spot_size, orifice, height, cell, kernel, closure))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        phi: Real,
        phi_w: Real,
        theta_w: Real,
        spot_size: Real,
        orifice: Real,
        height: Real,
        cell: Real,
        kernel: Kernel,
        closure: HoopClosure,
    ) -> PyResult<Self> {
        ConeGeometry {
            phi_deg: phi.get("phi")?,
            phi_w_deg: phi_w.get("phi_w")?,
            theta_w_deg: theta_w.get("theta_w")?,
            spot_size: spot_size.get("spot_size")?,
            orifice: orifice.get("orifice")?,
            height: height.get("height")?,
            cell: cell.get("cell")?,
        }
        .validate()
        .map_err(to_py)?;
        Ok(ConeParams { kernel, closure })
    }
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<RoughSiloParams>()?;
    m.add_class::<HopperParams>()?;
    m.add_class::<CylinderParams>()?;
    m.add_class::<ConeParams>()?;
    Ok(())
}
