//! Typed arguments of the bindings (1D, Monte Carlo, tensor grids, marching): real numbers and
//! integers extracted once, with the messages the Python presets used to write
//! (`bool` is not a number; an integer out of range names the parameter and its range).

use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;
use pyo3::types::{PyBool, PyFloat, PyInt};

/// `numbers.Real` and `operator.index`, looked up once.
static REAL: PyOnceLock<Py<PyAny>> = PyOnceLock::new();
static INDEX: PyOnceLock<Py<PyAny>> = PyOnceLock::new();

/// A real number (`int`, `float`, a numpy scalar, any `numbers.Real`; not `bool`).
/// Extraction never fails: an argument of another type is kept as its type's name, and
/// [`Real::get`] raises the `TypeError` naming the parameter (pyo3 would only add the
/// name as a note). Non-finite values pass: the range checks name them; integers
/// beyond `f64` are infinite.
#[derive(Clone, Debug)]
pub(crate) struct Real(pub(crate) Result<f64, String>);

impl Real {
    /// The value of an optional argument, `default` when it was not given.
    pub(crate) fn or(x: Option<Real>, name: &str, default: f64) -> PyResult<f64> {
        x.map_or(Ok(default), |r| r.get(name))
    }

    /// The argument's type name when it is not a real number (for a caller's own
    /// `TypeError`).
    pub(crate) fn type_name(&self) -> &str {
        match &self.0 {
            Ok(_) => "float",
            Err(ty) => ty,
        }
    }

    /// The value, or a `TypeError` naming `name`.
    pub(crate) fn get(&self, name: &str) -> PyResult<f64> {
        match &self.0 {
            Ok(v) => Ok(*v),
            Err(ty) => Err(PyTypeError::new_err(format!("{name} must be a real number, got {ty}"))),
        }
    }
}

fn type_name(ob: &Borrowed<'_, '_, PyAny>) -> String {
    ob.get_type().name().map(|n| n.to_string()).unwrap_or_else(|_| "?".into())
}

impl<'a, 'py> FromPyObject<'a, 'py> for Real {
    type Error = PyErr;

    fn extract(ob: Borrowed<'a, 'py, PyAny>) -> PyResult<Self> {
        let py = ob.py();
        if ob.is_instance_of::<PyBool>() {
            return Ok(Real(Err("bool".into())));
        }
        let real = REAL.get_or_try_init(py, || py.import("numbers")?.getattr("Real").map(Bound::unbind))?;
        if !(ob.is_instance_of::<PyFloat>() || ob.is_instance_of::<PyInt>() || ob.is_instance(real.bind(py))?) {
            return Ok(Real(Err(type_name(&ob))));
        }
        Ok(Real(Ok(match ob.extract::<f64>() {
            Ok(v) => v,
            // an int too large for a float (`float(10**400)` overflows)
            Err(_) if ob.lt(0)? => f64::NEG_INFINITY,
            Err(_) => f64::INFINITY,
        })))
    }
}

/// An integer (`int`, a numpy integer, anything with `__index__`; not `bool`), kept
/// exactly: values beyond `i128` saturate and keep their text for the message. As
/// [`Real`], extraction never fails: [`Int::count`] and [`Int::within`] raise the
/// `TypeError` naming the parameter.
#[derive(Clone, Debug)]
pub(crate) struct Int(Result<(i128, String), String>);

impl<'a, 'py> FromPyObject<'a, 'py> for Int {
    type Error = PyErr;

    fn extract(ob: Borrowed<'a, 'py, PyAny>) -> PyResult<Self> {
        let py = ob.py();
        if ob.is_instance_of::<PyBool>() {
            return Ok(Int(Err("bool".into())));
        }
        let index = INDEX.get_or_try_init(py, || py.import("operator")?.getattr("index").map(Bound::unbind))?;
        let Ok(i) = index.bind(py).call1((ob,)) else {
            return Ok(Int(Err(type_name(&ob))));
        };
        let text = i.str()?.to_string();
        let value = match i.extract::<i128>() {
            Ok(v) => v,
            Err(_) if text.starts_with('-') => i128::MIN,
            Err(_) => i128::MAX,
        };
        Ok(Int(Ok((value, text))))
    }
}

impl Int {
    /// The value if it lies in `[lo, hi]` (`hi = None`: no upper bound), else a
    /// `ValueError` naming `name` and the range.
    pub(crate) fn within(&self, name: &str, lo: u64, hi: Option<u64>) -> PyResult<u64> {
        let (value, text) = match &self.0 {
            Ok(v) => v,
            Err(ty) => return Err(PyTypeError::new_err(format!("{name} must be an integer, got {ty}"))),
        };
        if *value >= i128::from(lo) && hi.is_none_or(|h| *value <= i128::from(h)) {
            return Ok(*value as u64);
        }
        let range = match hi {
            Some(h) => format!("[{lo}, {h}]"),
            None => format!(">= {lo}"),
        };
        Err(PyValueError::new_err(format!("invalid {name} = {text}: allowed an integer {range}")))
    }

    /// As [`Int::within`], as a `usize`.
    pub(crate) fn count(&self, name: &str, lo: u64, hi: Option<u64>) -> PyResult<usize> {
        let v = self.within(name, lo, hi)?;
        usize::try_from(v).map_err(|_| PyValueError::new_err(format!("invalid {name} = {v}: too large")))
    }
}

/// The seed of a random stream: an integer in `[0, 2^64 - 1]`.
pub(crate) fn seed(s: &Int) -> PyResult<u64> {
    s.within("seed", 0, Some(u64::MAX))
}

/// A thread count: `None` (the global pool) or an integer in `[1, 1024]`.
pub(crate) fn threads(t: Option<&Int>) -> PyResult<Option<usize>> {
    t.map(|t| t.count("threads", 1, Some(1024))).transpose()
}

/// A core error as a Python exception (shorthand of [`crate::to_py`] for `?`).
pub(crate) fn core<T>(r: sfr_core::Result<T>) -> PyResult<T> {
    r.map_err(crate::to_py)
}

/// A friction angle in degrees, in `(0, 90)`.
pub(crate) fn friction(name: &'static str, x: Real) -> PyResult<f64> {
    let v = x.get(name)?;
    core(sfr_core::error::friction_angle(name, v)).map(|_| v)
}

/// A finite number `> 0`.
pub(crate) fn positive(name: &'static str, x: Real) -> PyResult<f64> {
    core(sfr_core::error::positive(name, x.get(name)?))
}

/// A finite number.
pub(crate) fn finite(name: &'static str, x: Real) -> PyResult<f64> {
    core(sfr_core::error::finite(name, x.get(name)?))
}
