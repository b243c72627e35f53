//! `sfr._core`: Python bindings of `sfr-core`. This crate only converts arguments and
//! results and dispatches; every number is computed in `sfr-core`. Long work runs with
//! the GIL released (`Python::detach`), each call under its own cancellation token
//! ([`run_interruptible`]: a child of the token of the calling context, `sfr._cancel`;
//! Ctrl-C or a raising progress callback cancels that call and its children only, and
//! the call returns as soon as its work ends). Core errors become Python exceptions:
//! invalid parameters and shapes `ValueError`, an ill-posed spot equation
//! `SingularSystemError` (a `ValueError`), a failed solve `SolverError` (`RuntimeError`).

// `!(x > 0.0)` is how this crate rejects NaN together with the out-of-range values: the
// negated comparisons are deliberate.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray2, PyReadonlyArray2};
use pyo3::create_exception;
use pyo3::exceptions::PyTypeError;
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyList, PyTuple};
use sfr_core::SfrError;

/// Large arrays (4 MiB and up) on transparent huge pages, freed ones reused within a
/// call: a 4096² prediction takes a few thousand page faults instead of a million
/// (`sfr_core::alloc`).
#[global_allocator]
static ALLOC: sfr_core::alloc::LargePages = sfr_core::alloc::LargePages;

pub(crate) mod args;
mod domain;
pub(crate) mod enums;
mod fields;
mod marching;
mod memory;
mod montecarlo;
mod oned;
mod polar;
mod results;
mod silo;
mod stress;
mod vessels;

create_exception!(
    _core,
    SingularSystemError,
    PyValueError,
    "The spot equation has no unique solution.

A ``ValueError``: the problem as posed is ill-posed, e.g. a domain whose spots can
never leave (no absorbing or outflow boundary) or a spot walk with no source of spots.
The message says which.

See Also
--------
SolverError : A well-posed solve that did not converge.

Examples
--------
A domain with a sink (a free surface on top) but no source:

>>> import numpy as np
>>> import sfr
>>> dom = sfr.Domain(6, 6, 1.0).add(\"top\", sfr.FreeSurface()).set_edge(\"top\", \"top\")
>>> y = dom.y[:, None] + 0 * dom.x
>>> try:
...     dom.flow((6.0 - y, np.full(y.shape, np.pi / 2)), phi=30, spot_size=2)
... except ValueError as err:
...     print(type(err).__name__, isinstance(err, sfr.SingularSystemError))
SingularSystemError True
"
);
create_exception!(
    _core,
    SolverError,
    PyRuntimeError,
    "A solver failed to reach its tolerance.

A ``RuntimeError``: the parameters were valid, but an iterative solve (a linear solver,
a characteristic mesh, a march) stopped before it converged. The message names the
solver and why it stopped.

See Also
--------
SingularSystemError : The problem itself has no unique solution.

Examples
--------
>>> import sfr
>>> issubclass(sfr.SolverError, RuntimeError)
True
>>> issubclass(sfr.SolverError, ValueError)
False
"
);

pub(crate) fn to_py(e: SfrError) -> PyErr {
    match e {
        SfrError::InvalidParameter { .. } | SfrError::Shape(_) => PyValueError::new_err(e.to_string()),
        SfrError::Singular(_) => SingularSystemError::new_err(e.to_string()),
        SfrError::Solver(_) => SolverError::new_err(e.to_string()),
        SfrError::Interrupted => pyo3::exceptions::PyKeyboardInterrupt::new_err("interrupted"),
    }
}

/// How often a waiting call polls Python's signal handlers and the progress callback.
const POLL: std::time::Duration = std::time::Duration::from_millis(20);

/// A cancellation token (`sfr_core::cancel::Token`) seen from Python: `cancel()` stops
/// every call running under it or under one of its children (see `sfr._cancel`).
#[pyclass(name = "CancelToken", module = "sfr._core", frozen)]
pub(crate) struct CancelToken {
    pub(crate) tok: sfr_core::cancel::Token,
}

#[pymethods]
impl CancelToken {
    /// A new token, cancelled with `parent` if one is given.
    #[new]
    #[pyo3(signature = (parent=None))]
    fn new(parent: Option<&CancelToken>) -> Self {
        CancelToken { tok: parent.map_or_else(sfr_core::cancel::Token::new, |p| p.tok.child()) }
    }

    /// Cancels the calls running under this token (and its children) at their next check.
    fn cancel(&self) {
        self.tok.cancel();
    }

    /// Whether this token or an ancestor was cancelled.
    #[getter]
    fn cancelled(&self) -> bool {
        self.tok.is_cancelled()
    }

    /// A child token: cancelled with this one, cancellable alone.
    fn child(&self) -> CancelToken {
        CancelToken { tok: self.tok.child() }
    }

    fn __repr__(&self) -> String {
        format!("CancelToken(cancelled={})", if self.tok.is_cancelled() { "True" } else { "False" })
    }
}

/// The `sfr._cancel._current` context variable (`None` when `sfr._cancel` is missing).
static CURRENT_VAR: pyo3::sync::PyOnceLock<Option<Py<PyAny>>> = pyo3::sync::PyOnceLock::new();

/// The token the calling Python context inherits (`sfr._cancel.scope`), if any.
fn inherited(py: Python<'_>) -> Option<sfr_core::cancel::Token> {
    let var = CURRENT_VAR
        .get_or_init(py, || py.import("sfr._cancel").and_then(|m| m.getattr("_current")).ok().map(Bound::unbind));
    let v = var.as_ref()?.bind(py).call_method1("get", (py.None(),)).ok()?;
    let t = v.cast::<CancelToken>().ok()?;
    Some(t.get().tok.clone())
}

/// Runs long core work with the GIL released, on a worker thread, under a token of its
/// own (a child of the caller's inherited token, `sfr._cancel`), while this thread waits
/// for it, waking at its end and every 20 ms to run Python's signal handlers: on Ctrl-C
/// (or any handler raising) it cancels this call's token, waits for the worker and
/// returns that exception. Other calls, in other threads, are unaffected; work this
/// call started under the same token stops with it.
pub(crate) fn run_interruptible<T, F>(py: Python<'_>, f: F) -> PyResult<T>
where
    T: Send,
    F: FnOnce() -> sfr_core::Result<T> + Send,
{
    run_with_progress(py, None, f)
}

/// As [`run_interruptible`], also calling `progress(done, total)` (under the GIL) when
/// this call's progress counters change; an exception from it cancels this call only.
pub(crate) fn run_with_progress<T, F>(py: Python<'_>, progress: Option<Py<PyAny>>, f: F) -> PyResult<T>
where
    T: Send,
    F: FnOnce() -> sfr_core::Result<T> + Send,
{
    use std::sync::mpsc::RecvTimeoutError;
    // freed large blocks are reused within the call, trimmed to 256 MiB when it ends
    let _cache = sfr_core::alloc::CacheScope::enter();
    let tok = inherited(py).map_or_else(sfr_core::cancel::Token::new, |p| p.child());
    let out: Result<sfr_core::Result<T>, PyErr> = py.detach(|| {
        std::thread::scope(|s| {
            let (tx, rx) = std::sync::mpsc::sync_channel::<()>(1);
            let wtok = tok.clone();
            let worker = s.spawn(move || {
                let r = sfr_core::cancel::with_token(&wtok, f);
                let _ = tx.send(());
                r
            });
            let mut pending: Option<PyErr> = None;
            let mut shown = (u64::MAX, u64::MAX);
            let poll = |pending: &mut Option<PyErr>, shown: &mut (u64, u64)| {
                if pending.is_some() {
                    return;
                }
                let now = tok.progress();
                let r = Python::attach(|py| -> PyResult<()> {
                    py.check_signals()?;
                    if let Some(cb) = &progress {
                        if now != *shown && now.1 > 0 {
                            cb.call1(py, now)?;
                        }
                    }
                    Ok(())
                });
                *shown = now;
                if let Err(e) = r {
                    tok.cancel();
                    *pending = Some(e);
                }
            };
            // woken by the worker's end (or its panic: the sender dropped), else every POLL
            while let Err(RecvTimeoutError::Timeout) = rx.recv_timeout(POLL) {
                poll(&mut pending, &mut shown);
            }
            let r = worker.join();
            if progress.is_some() && r.as_ref().is_ok_and(|v| v.is_ok()) {
                poll(&mut pending, &mut shown); // the final count
            }
            match (pending, r) {
                (Some(e), _) => Err(e),
                (None, Ok(v)) => Ok(v),
                (None, Err(_)) => Ok(Err(SfrError::Solver("internal error: the worker thread panicked".into()))),
            }
        })
    });
    out?.map_err(to_py)
}

pub(crate) fn arr2<'py>(py: Python<'py>, ny: usize, nx: usize, v: Vec<f64>) -> PyResult<Bound<'py, PyArray2<f64>>> {
    Array2::from_shape_vec((ny, nx), v)
        .map(|a| a.into_pyarray(py))
        .map_err(|e| PyValueError::new_err(format!("shape: {e}")))
}

pub(crate) fn vec2(a: &PyReadonlyArray2<'_, f64>) -> (usize, usize, Vec<f64>) {
    let v = a.as_array();
    let (ny, nx) = v.dim();
    (ny, nx, v.iter().copied().collect())
}

/// Python's `repr` of a float (`nan`, `inf`, `1e+300`), for messages that quote a value
/// as the Python layer did.
pub(crate) fn pyf(v: f64) -> String {
    if v.is_nan() {
        return "nan".into();
    }
    if v.is_infinite() {
        return if v > 0.0 { "inf".into() } else { "-inf".into() };
    }
    let a = v.abs();
    if a != 0.0 && !(1e-4..1e16).contains(&a) {
        let s = format!("{v:e}");
        let (m, e) = s.split_once('e').unwrap_or((&s, "0"));
        let (sign, digits) = e.strip_prefix('-').map_or(("+", e), |d| ("-", d));
        return format!("{m}e{sign}{digits:0>2}");
    }
    format!("{v:?}")
}

/// A real number: `int`, `float`, a numpy number or any `numbers.Real`; `bool` and
/// non-numbers refused with a `TypeError` naming `name` (the one check, [`args::Real`]).
pub(crate) fn real(v: &Bound<'_, PyAny>, name: &str) -> PyResult<f64> {
    v.extract::<args::Real>()?.get(name)
}

/// A finite real number.
pub(crate) fn finite(v: &Bound<'_, PyAny>, name: &str) -> PyResult<f64> {
    let x = real(v, name)?;
    if !x.is_finite() {
        return Err(PyValueError::new_err(format!("invalid {name} = {}: allowed a finite number", pyf(x))));
    }
    Ok(x)
}

/// A finite real number > 0 (`unit` in the message).
pub(crate) fn positive(v: &Bound<'_, PyAny>, name: &str, unit: &str) -> PyResult<f64> {
    let x = finite(v, name)?;
    if x <= 0.0 {
        return Err(PyValueError::new_err(format!(
            "invalid {name} = {}: allowed a finite number > 0 ({unit})",
            pyf(x)
        )));
    }
    Ok(x)
}

/// A friction angle in degrees, in the open interval (0, 90).
pub(crate) fn friction(v: &Bound<'_, PyAny>, name: &str) -> PyResult<f64> {
    let x = real(v, name)?;
    if !(x.is_finite() && 0.0 < x && x < 90.0) {
        return Err(PyValueError::new_err(format!(
            "invalid {name} = {}: allowed degrees in the open interval (0, 90)",
            pyf(x)
        )));
    }
    Ok(x)
}

/// Two finite numbers from a tuple, list or 1D array of length 2: `TypeError` for
/// another type, `ValueError` naming `name` for another length or a non-finite entry;
/// `what` says what is allowed.
pub(crate) fn pair(v: &Bound<'_, PyAny>, name: &str, what: &str) -> PyResult<(f64, f64)> {
    let np = v.py().import("numpy")?;
    let items: Vec<Bound<'_, PyAny>> = if v.is_instance(&np.getattr("ndarray")?)? {
        let shape = v.getattr("shape")?;
        if shape.extract::<(usize,)>().ok() != Some((2,)) {
            return Err(PyValueError::new_err(format!(
                "invalid {name}: an array of shape {}: allowed {what}",
                shape.repr()?
            )));
        }
        v.try_iter()?.collect::<PyResult<_>>()?
    } else if v.is_instance_of::<PyTuple>() || v.is_instance_of::<PyList>() {
        v.try_iter()?.collect::<PyResult<_>>()?
    } else {
        return Err(PyTypeError::new_err(format!("{name} must be {what}, got {}", v.get_type().name()?)));
    };
    match items.as_slice() {
        [a, b] => Ok((finite(a, name)?, finite(b, name)?)),
        _ => Err(PyValueError::new_err(format!(
            "invalid {name}: a {} of length {}: allowed {what}",
            v.get_type().name()?,
            items.len()
        ))),
    }
}

/// Number of threads of the Rust thread pool.
#[pyfunction]
fn num_threads() -> usize {
    rayon::current_num_threads()
}

#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    // numpy frees our arrays whenever the user drops them: keep the full cache of freed
    // blocks only during a call (`run_with_progress`), 256 MiB between calls
    sfr_core::alloc::keep_within_scopes();
    m.add("SingularSystemError", m.py().get_type::<SingularSystemError>())?;
    m.add("SolverError", m.py().get_type::<SolverError>())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    enums::register(m)?;
    results::register(m)?;
    silo::register(m)?;
    vessels::register(m)?;
    stress::register(m)?;
    fields::register(m)?;
    domain::register(m)?;
    montecarlo::register(m)?;
    oned::register(m)?;
    polar::register(m)?;
    marching::register(m)?;
    memory::register(m)?;
    m.add_function(wrap_pyfunction!(num_threads, m)?)?;
    m.add_class::<CancelToken>()?;
    Ok(())
}
