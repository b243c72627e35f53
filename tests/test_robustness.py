"""Robustness: arbitrary arguments at every public function and constructor (issue 8).

The contract, for every public callable of ``sfr`` (``sfr.__all__``, ``sfr.io``,
``sfr.sweep``), whatever the arguments (NaN, +-inf, zero, negative and huge sizes,
wrong types, dtypes and shapes, non-contiguous arrays):

- it either **returns**, and then every number in what it returns (arrays, floats, the
  fields of result dataclasses, Dataset variables) is finite; or
- it **raises** ``ValueError`` (invalid value or shape; ``sfr.SingularSystemError`` is
  a subclass) or ``TypeError`` (wrong type), or ``sfr.SolverError`` (a solver did not
  reach its tolerance, a ``RuntimeError``: documented, and counted here);
- never ``pyo3_runtime.PanicException`` (a ``BaseException``: a Rust panic), never any
  other exception, never a hang. File functions of ``sfr.io`` may also raise ``OSError``
  when the operating system refuses a write (no such directory, permissions).

No hang: the constructors see every value, but ``solve()`` / ``run()`` is called only
when the estimated work is small (cell counts and kernel footprints bounded below), so
an accepted call always finishes quickly; the core's own size limits are checked by
the refusal of huge grids at construction or solve time without allocation (the memory
guard of ``sfr._memory``, tested at the end).
"""

from __future__ import annotations

import dataclasses
import math
import os
import sys
from concurrent.futures import ThreadPoolExecutor
from typing import Any, Callable

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import sfr
from sfr import _memory, io

ALLOWED = (ValueError, TypeError, sfr.SolverError)
# the fuzzed presets draw orifices below L_s on purpose: their OrificeWarning (tested in
# tests/test_orifice.py) is not what is checked here
pytestmark = pytest.mark.filterwarnings("ignore::sfr.OrificeWarning")
# SFR_ROBUSTNESS_EXAMPLES=N explores N random examples per test (a long local search);
# CI runs the same 60 derandomised examples every time
_N = int(os.environ.get("SFR_ROBUSTNESS_EXAMPLES", "0") or 0)
SETTINGS = settings(max_examples=_N or 60, deadline=None, derandomize=not _N,
                    suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])

NASTY_FLOATS = [math.nan, math.inf, -math.inf, 0.0, -0.0, -1.0, -1e300, 1e300, 5e-324, 1e-300, 2.0**63]
NASTY_OTHER: list[Any] = [None, True, "3", "", [1.0], (1.0, 2.0), {}, 1 + 2j, np.float32(3.0), np.int64(-7),
                          np.array([1.0, 2.0]), np.array(3.0), b"x", object()]

nasty = st.sampled_from(NASTY_FLOATS + NASTY_OTHER)
huge_int = st.sampled_from([0, -1, -(2**63), 2**63, 2**64, 10**30])


def _finite(obj: Any, path: str = "result", seen: set[int] | None = None) -> None:
    """Asserts every number reachable from ``obj`` is finite."""
    seen = set() if seen is None else seen
    if id(obj) in seen:
        return
    seen.add(id(obj))
    if isinstance(obj, (bool, str, bytes, type(None))):
        return
    if isinstance(obj, (int, np.integer)):
        return
    if isinstance(obj, (float, np.floating)):
        assert math.isfinite(float(obj)), f"non-finite {path} = {obj}"
        return
    if isinstance(obj, np.ndarray):
        if obj.dtype.kind in "fc":
            assert np.all(np.isfinite(obj)), f"non-finite values in {path}"
        elif obj.dtype == object:
            for i, v in enumerate(obj.ravel()):
                _finite(v, f"{path}[{i}]", seen)
        return
    if isinstance(obj, dict):
        for k, v in obj.items():
            _finite(v, f"{path}[{k!r}]", seen)
        return
    if isinstance(obj, (list, tuple)):
        for i, v in enumerate(obj):
            _finite(v, f"{path}[{i}]", seen)
        return
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        for f in dataclasses.fields(obj):
            _finite(getattr(obj, f.name), f"{path}.{f.name}", seen)
        return
    if type(obj).__module__ == "sfr._core":  # a core result object: its typed attributes
        for name in dir(obj):
            v = getattr(obj, name) if not name.startswith("_") else None
            if v is not None and not callable(v) and not isinstance(v, type(obj)):  # not an enum's variants
                _finite(v, f"{path}.{name}", seen)
        return
    if hasattr(obj, "data_vars"):  # xarray Dataset
        for k, v in obj.variables.items():
            _finite(np.asarray(v.values), f"{path}[{k}]", seen)
        return


def check(fn: Callable[..., Any], *args: Any, allowed: tuple[type, ...] = ALLOWED, **kwargs: Any) -> Any:
    """Calls ``fn``; returns its result (checked finite) or ``None`` if it raised an
    allowed exception. Any other exception (``PanicException`` included) fails."""
    try:
        out = fn(*args, **kwargs)
    except allowed as e:
        assert str(e), f"{fn.__name__} raised {type(e).__name__} without a message"
        return None
    except BaseException as e:  # noqa: BLE001 - the point of the test
        if isinstance(e, (KeyboardInterrupt, SystemExit)) or type(e).__module__.startswith("_pytest"):
            raise
        pytest.fail(f"{getattr(fn, '__qualname__', fn)}({args!r}, {kwargs!r}) raised {type(e).__module__}."
                    f"{type(e).__name__}: {e}")
    _finite(out, getattr(fn, "__qualname__", "result"))
    return out


def _num(lo: float, hi: float, good: tuple[float, ...] = ()) -> st.SearchStrategy[Any]:
    """Mostly plausible values (so solves happen: ``good`` ones often), sometimes nasty ones."""
    parts = [st.floats(lo, hi), st.integers(int(math.ceil(lo)), int(hi)), nasty]
    return st.one_of(st.sampled_from(good), *parts) if good else st.one_of(*parts)


def _choice(*names: str) -> st.SearchStrategy[Any]:
    return st.one_of(st.sampled_from(names), st.sampled_from(["", "DISK", "nope", None, 3, ["disk"]]))


def _small(n: float, limit: float) -> bool:
    return math.isfinite(n) and 0 < n <= limit


def _flt(v: Any) -> float:
    try:
        return float(v)
    except (TypeError, ValueError):
        return math.nan


# ---------------------------------------------------------------- presets + solve
PRESET_ARGS: dict[type, dict[str, st.SearchStrategy[Any]]] = {
    sfr.Silo: {
        "phi": _num(-10, 100), "spot_size": _num(0.5, 6), "width": _num(2, 24, (8.0, 12.0)),
        "height": _num(2, 24, (6.0, 10.0)), "orifice": _num(0, 8, (2.0, 4.0)), "cell": _num(0.1, 2, (0.5, 1.0)), "kernel": _choice("disk", "gaussian"),
        "scheme": _choice("sg", "central"), "top": _choice("absorbing", "outflow"),
        "source": _choice("flux", "density"), "source_strength": _num(0, 10),
        "solver": _choice("auto", "direct", "multigrid"),
        "tol": st.one_of(_num(0, 1, (1e-10, 1e-6)), _choice("discretisation")),
    },
    sfr.Couette: {
        "phi": _num(-10, 100), "spot_size": _num(0.5, 6), "r_w": _num(1, 40), "r_outer": st.one_of(st.none(), _num(1, 60)),
        "cell": _num(0.02, 1), "kernel": _choice("disk", "gaussian", "none"),
        "normalisation": _choice("ustar", "convolved"), "scheme": _choice("sg", "central"),
    },
    sfr.PlateDrag: {
        "phi": _num(-10, 100), "spot_size": _num(0.5, 6), "q0": _num(0, 400), "depth": _num(1, 60),
        "cell": _num(0.02, 1), "kernel": _choice("disk", "gaussian", "none"),
        "normalisation": _choice("ustar", "convolved"), "scheme": _choice("sg", "central"),
        "bottom": _choice("semi-infinite", "rest"),
    },
    sfr.Heap: {"phi": _num(-10, 100), "spot_size": _num(0.5, 6), "depth": _num(0.1, 40), "cell": _num(0.02, 1),
               "scheme": _choice("sg", "central")},
    sfr.InclinedPlane: {
        "phi": _num(-10, 100), "spot_size": _num(0.5, 6), "height": _num(0.5, 40), "tilt": _num(0, 30),
        "bagnold_fraction": _num(-0.5, 1.5), "cell": _num(0.02, 1), "scheme": _choice("sg", "central"),
        "beta": _num(0, 5), "surface_speed": st.one_of(st.none(), _num(0, 100)),
    },
    sfr.RapidHeap: {"phi": _num(-10, 100), "spot_size": _num(0.5, 6), "depth": _num(0.1, 40), "layer": _num(-1, 40),
                    "tilt": _num(0, 30), "bagnold_fraction": _num(-0.5, 1.5), "cell": _num(0.02, 1),
                    "scheme": _choice("sg", "central")},
    sfr.PlanarShear: {"phi": _num(-10, 100), "spot_size": _num(0.5, 6), "gap": _num(0.1, 40),
                      "delta_tau": _num(0, 2), "cell": _num(0.02, 1)},
    sfr.RoughSilo: {
        "phi": _num(-10, 100, (30.0,)), "phi_w": _num(-5, 60, (0.0, 15.0)), "spot_size": _num(0.5, 6, (3.0,)),
        "width": _num(2, 24, (10.0, 12.0)), "height": _num(2, 24, (8.0, 10.0)), "orifice": _num(0, 8, (4.0,)),
        "cell": _num(0.1, 2, (0.5, 1.0)), "kernel": _choice("disk", "gaussian"), "stress": _choice("moc"),
        "nodes": st.one_of(st.sampled_from([20, 40]), huge_int, nasty),
    },
    sfr.Hopper: {
        "phi": _num(-10, 100, (30.0,)), "phi_w": _num(-5, 60, (20.0,)), "theta_w": _num(-5, 95, (10.0,)),
        "spot_size": _num(0.5, 6, (3.0,)), "orifice": _num(0, 8, (4.0, 6.0)), "height": _num(1, 20, (8.0, 10.0)),
        "cell": _num(0.1, 2, (0.5, 1.0)), "kernel": _choice("disk", "gaussian"), "stress": _choice("moc"),
        "nodes": st.one_of(st.sampled_from([20, 40]), huge_int, nasty),
    },
    sfr.CylindricalSilo: {
        "phi": _num(-10, 100, (30.0,)), "phi_w": _num(-5, 60, (0.0, 15.0)), "spot_size": _num(0.5, 6, (3.0,)),
        "diameter": _num(2, 24, (10.0, 12.0)), "height": _num(2, 24, (8.0, 10.0)), "orifice": _num(0, 8, (4.0,)),
        "cell": _num(0.1, 2, (0.5, 1.0)), "kernel": _choice("disk", "gaussian"),
    },
    sfr.ConicalHopper: {
        "phi": _num(-10, 100, (30.0,)), "phi_w": _num(-5, 60, (5.0, 20.0)), "theta_w": _num(-5, 95, (10.0,)),
        "spot_size": _num(0.5, 6, (3.0,)), "orifice": _num(0, 8, (4.0, 6.0)), "height": _num(1, 20, (8.0, 10.0)),
        "cell": _num(0.1, 2, (0.5, 1.0)), "kernel": _choice("disk", "gaussian"), "closure": _choice("active", "converging"),
    },
    sfr.BinHopper: {
        "phi": _num(-10, 100, (40.0,)), "phi_w": _num(-5, 60, (0.0, 10.0)), "theta_w": _num(-5, 95, (10.0,)),
        "spot_size": _num(0.5, 6, (3.0,)), "width": _num(0, 16, (8.0, 10.0)), "bin_height": _num(0, 12, (4.0, 6.0)),
        "hopper_height": _num(0, 12, (6.0, 8.0)), "cell": _num(0.1, 2, (0.5, 1.0)),
        "kernel": _choice("disk", "gaussian"), "state": _choice("filling", "discharge"),
    },
    sfr.Couette2D: {
        "phi": _num(-10, 100, (30.0,)), "spot_size": _num(0.5, 6, (3.0,)), "r_w": _num(0, 30, (10.0,)),
        "r_outer": st.one_of(st.none(), _num(0, 40, (14.0,))), "cell": _num(0.02, 2, (0.5,)),
        "cell_t": _num(0.02, 3, (1.5,)), "v_inner": _num(-2, 2), "v_outer": st.one_of(st.none(), _num(-2, 2)),
        "kernel": _choice("disk", "none"), "normalisation": _choice("ustar", "convolved"),
        "faces": _choice("exact", "cell_mean"),
    },
    sfr.KinematicModel: {
        "b": _num(0, 6, (1.0,)), "width": _num(0, 24, (10.0, 12.0)), "height": _num(0, 24, (8.0, 10.0)),
        "orifice": _num(0, 8, (4.0,)), "cell": _num(0.1, 2, (0.5, 1.0)),
    },
    sfr.PlateDrag2D: {
        "phi": _num(-10, 100, (30.0,)), "spot_size": _num(0.5, 6, (5.0,)), "q0": _num(0, 100, (10.0,)),
        "depth": _num(0, 30, (10.0,)), "width": _num(0, 30, (10.0,)), "cell": _num(0.02, 2, (0.5,)),
        "cell_t": _num(0.02, 3, (2.5,)), "v_plate": _num(-2, 2), "v_base": st.one_of(st.none(), _num(-2, 2)),
        "kernel": _choice("disk", "gaussian", "none"), "normalisation": _choice("ustar", "convolved"),
        "faces": _choice("exact", "cell_mean"),
    },
}


# the silo's defaults (100 x 100 d at 0.5 d) are a 40000-cell grid: always draw its size
REQUIRED: dict[type, tuple[str, ...]] = {sfr.Silo: ("width", "height")}


def _cost_ok(obj: Any) -> bool:
    """Small enough to solve: bounded cells and kernel footprint."""
    c = _flt(getattr(obj, "cell", math.nan))
    ls = _flt(getattr(obj, "spot_size", 1.0 if isinstance(obj, sfr.KinematicModel) else math.nan))
    if not (_small(c, 10) and _small(ls, 10) and ls / c <= 120):
        return False
    if isinstance(obj, (sfr.Silo, sfr.KinematicModel)):
        return _small(obj.width / c * obj.height / c, 4000)
    if isinstance(obj, sfr.RoughSilo):
        return _small(obj.width / c * obj.height / c, 4000)
    if isinstance(obj, sfr.Hopper):
        top = obj.orifice + 2 * obj.height * math.tan(math.radians(min(obj.theta_w, 89.0)))
        return _small(top / c * obj.height / c, 4000)
    if isinstance(obj, sfr.BinHopper):
        return _small(obj.width / c * (obj.bin_height + obj.hopper_height) / c, 4000)
    if isinstance(obj, sfr.CylindricalSilo):
        return _small(obj.diameter / 2 / c * obj.height / c, 4000)
    if isinstance(obj, sfr.ConicalHopper):
        top = obj.orifice / 2 + obj.height * math.tan(math.radians(min(obj.theta_w, 89.0)))
        return _small(top / c * obj.height / c, 4000)
    if isinstance(obj, (sfr.Couette2D, sfr.PlateDrag2D)):
        ct = _flt(obj.cell_t)
        if not (_small(ct, 10) and ls / ct <= 60):
            return False
        if isinstance(obj, sfr.Couette2D):
            ns, nt = abs(obj.outer - obj.r_w) / c, 2 * math.pi * obj.outer / ct
        else:
            ns, nt = obj.depth / c, obj.width / ct
        return _small(ns * nt, 13000 if obj.kernel != "gaussian" else 300)
    if isinstance(obj, sfr.Couette):
        assert obj.r_outer is not None
        return _small(abs(obj.r_outer - obj.r_w) / c, 4000) and obj.r_w < 1e4
    length = {sfr.PlateDrag: "depth", sfr.Heap: "depth", sfr.RapidHeap: "depth", sfr.InclinedPlane: "height", sfr.PlanarShear: "gap"}
    return _small(_flt(getattr(obj, length[type(obj)])) / c, 4000)


def _preset_test(cls: type) -> Callable[..., None]:
    counts = {"built": 0, "solved": 0}

    args = PRESET_ARGS[cls]
    req = REQUIRED.get(cls, ())

    @SETTINGS
    @given(kwargs=st.fixed_dictionaries({k: args[k] for k in req}, optional={k: v for k, v in args.items() if k not in req}))
    def run(kwargs: dict[str, Any]) -> None:
        obj = check(cls, **kwargs)
        if obj is None or not _cost_ok(obj):
            return
        counts["built"] += 1
        res = check(obj.solve)
        if res is not None:
            counts["solved"] += 1
            check(io.to_dataset, res)

    def test() -> None:
        run()
        # the strategies reach the solver, not only the validation
        assert counts["solved"] >= 3, counts

    return test


test_silo = _preset_test(sfr.Silo)
test_couette = _preset_test(sfr.Couette)
test_plate_drag = _preset_test(sfr.PlateDrag)
test_heap = _preset_test(sfr.Heap)
test_inclined_plane = _preset_test(sfr.InclinedPlane)
test_rapid_heap = _preset_test(sfr.RapidHeap)
test_planar_shear = _preset_test(sfr.PlanarShear)
test_rough_silo = _preset_test(sfr.RoughSilo)
test_hopper = _preset_test(sfr.Hopper)
test_cylindrical_silo = _preset_test(sfr.CylindricalSilo)
test_conical_hopper = _preset_test(sfr.ConicalHopper)
test_bin_hopper = _preset_test(sfr.BinHopper)
test_couette_2d = _preset_test(sfr.Couette2D)
test_plate_drag_2d = _preset_test(sfr.PlateDrag2D)
test_kinematic_model = _preset_test(sfr.KinematicModel)





@SETTINGS
@given(silo=st.fixed_dictionaries({k: PRESET_ARGS[sfr.Silo][k] for k in ("width", "height")},
                                  optional={k: PRESET_ARGS[sfr.Silo][k] for k in ("cell", "orifice", "top")}),
       substeps=st.one_of(st.integers(1, 4), huge_int, nasty), max_steps=st.one_of(st.integers(1, 300), huge_int, nasty),
       n_spots=st.one_of(st.integers(1, 20), huge_int, nasty), seed=st.one_of(st.integers(0, 5), huge_int, nasty),
       threads=st.one_of(st.none(), st.integers(1, 2), huge_int, nasty))
def test_spot_simulation(silo: dict[str, Any], substeps: Any, max_steps: Any, n_spots: Any, seed: Any, threads: Any) -> None:
    s = check(sfr.Silo, **silo)
    if s is None:
        return
    sim = check(sfr.SpotSimulation, s, substeps=substeps, max_steps=max_steps)
    if sim is None or not _cost_ok(s):
        return
    if isinstance(n_spots, int) and not isinstance(n_spots, bool) and n_spots > 20:
        return  # bounded work
    if isinstance(max_steps, int) and max_steps > 300:
        return
    ens = check(sim.run, n_spots, seed=seed, threads=threads)
    if ens is not None:
        check(io.to_dataset, ens)


_DRAIN = sfr.SpotSimulation(sfr.Silo(width=8, height=8, orifice=4, cell=1.0), substeps=1)
_DRAIN_RUN = _DRAIN.drain(12, np.column_stack([np.linspace(-2.5, 2.5, 40), np.linspace(3.0, 7.0, 40)]), seed=1)


@SETTINGS
@given(influence=st.one_of(st.sampled_from(["stratonovich", "ito", "reverse-ito"]), nasty),
       start=st.one_of(st.none(), st.integers(0, 12), huge_int, nasty), window=st.one_of(st.integers(1, 3), nasty),
       r_max=st.one_of(st.none(), _num(0.5, 8.0), nasty), dr=st.one_of(st.none(), _num(0.05, 2.0), nasty),
       bin_size=st.one_of(st.none(), _num(0.5, 4.0), nasty), blocks=st.one_of(st.integers(2, 6), nasty),
       r_fit=st.one_of(st.none(), _num(0.5, 8.0), nasty))
def test_influence_and_velocity_correlation(influence: Any, start: Any, window: Any, r_max: Any, dr: Any,
                                            bin_size: Any, blocks: Any, r_fit: Any) -> None:
    """The influence rule of a run and drain, and every argument of the displacement
    correlation: a result or a ValueError/TypeError naming the parameter."""
    check(_DRAIN.run, 5, seed=1, influence=influence)
    check(_DRAIN.drain, 2, influence=influence)
    check(_DRAIN_RUN.velocity_correlation, start=start, window=window, r_max=r_max, dr=dr, bin_size=bin_size,
          blocks=blocks, r_fit=r_fit)


# ---------------------------------------------------------------- array functions
DTYPES = [np.float64, np.float32, np.int64, np.bool_, np.complex128, object]


@st.composite
def arrays(draw: Any, shape: tuple[int, ...] | None = None) -> Any:
    """Arrays of every kind: nasty values, wrong dtypes/shapes, non-contiguous views."""
    if shape is None or draw(st.integers(0, 5)) == 0:
        shape = draw(st.sampled_from([(), (0,), (3,), (0, 4), (4, 0), (1, 1), (3, 4), (8, 6), (2, 3, 4)]))
    n = int(np.prod(shape)) if shape else 1
    vals = draw(st.lists(st.one_of(st.floats(-5, 5), st.sampled_from(NASTY_FLOATS)), min_size=2 * n + 2, max_size=2 * n + 2))
    kind = draw(st.sampled_from(["plain", "strided", "transposed", "fortran", "list"]))
    base = np.array(vals[: 2 * n], dtype=float)
    if kind == "strided":
        a = base[::2].reshape(shape) if shape else base[0]
    elif kind == "transposed" and len(shape) == 2:
        a = base[:n].reshape(shape[::-1]).T
    elif kind == "fortran":
        a = np.asfortranarray(base[:n].reshape(shape))
    else:
        a = base[:n].reshape(shape)
    dt = draw(st.sampled_from(DTYPES))
    with np.errstate(all="ignore"):
        try:
            a = a.astype(dt) if dt is not object else a.astype(object)
        except (ValueError, OverflowError):
            pass
    return a.tolist() if kind == "list" and isinstance(a, np.ndarray) else a


any_value = st.one_of(arrays(), nasty, st.floats(-5, 5))


_FIT_DATA: list[Any] = []


def _fit_data() -> Any:
    """A small valid data set (the Kinematic Model's field on 1 d bins), made once."""
    if not _FIT_DATA:
        res = sfr.KinematicModel(b=1.0, width=12, height=12, orifice=4, cell=0.5).solve()
        xe, ye = np.arange(-4.0, 4.5, 1.0), np.arange(2.0, 10.5, 1.0)
        z = np.zeros((8, 8))
        grid = sfr.FieldData.from_arrays(0.5 * (xe[1:] + xe[:-1]), 0.5 * (ye[1:] + ye[:-1]), z, z, x_edges=xe,
                                         y_edges=ye, discharge=4.0)
        s = sfr.data.sample(res, grid)
        err = 0.02 * np.hypot(s.u[0], s.u[1]) + 1e-3
        _FIT_DATA.append(sfr.FieldData.from_arrays(grid.x, grid.y, s.u[0], s.u[1], stderr_u=err, stderr_v=err,
                                                   x_edges=xe, y_edges=ye, discharge=4.0))
    return _FIT_DATA[0]


@settings(SETTINGS, max_examples=_N or 30)
@given(name=st.sampled_from(["b", "z0", "x0", "width", "spot_size", 3, None]),
       bounds=st.one_of(st.tuples(_num(-5, 5, (0.5,)), _num(-5, 8, (3.0,))), nasty),
       start=st.one_of(st.none(), _num(-5, 5)), target=_choice("field", "variance", "profile"),
       amplitude=_choice("discharge", "free", "unit"), bands=st.one_of(st.none(), arrays((3,)), nasty),
       weights=st.one_of(st.none(), arrays((128,)), nasty))
def test_fit(name: Any, bounds: Any, start: Any, target: Any, amplitude: Any, bands: Any, weights: Any) -> None:
    """``sfr.fit`` on nasty bounds, starts, targets, bands and weights: a fit or a clear
    ``ValueError`` / ``TypeError`` (``NotIdentifiableError`` is one)."""
    model = sfr.KinematicModel(b=1.5, width=12, height=12, orifice=4, cell=0.5)
    kw: dict[str, Any] = {"target": target, "amplitude": amplitude, "bands": bands, "weights": weights,
                          "max_evaluations": 20, "profile": False}
    if start is not None:
        kw["start"] = {name: start} if isinstance(name, str) else start
    check(sfr.fit, model, _fit_data(), {name: bounds}, **kw)


@SETTINGS
@given(x=any_value, z=st.one_of(st.floats(0.1, 10), any_value), b=st.one_of(st.floats(0.01, 10), nasty))
def test_kinematic_velocity(x: Any, z: Any, b: Any) -> None:
    check(sfr.kinematic_velocity, x, z, b)


@SETTINGS
@given(x=arrays((8,)), v=arrays((8,)))
def test_profile_variance(x: Any, v: Any) -> None:
    check(sfr.profile_variance, x, v)


@settings(SETTINGS, max_examples=_N or 25)
@given(x=arrays((8,)), v=arrays((8,)), z=st.one_of(st.floats(0.1, 20), nasty))
def test_fit_kinematic_b(x: Any, v: Any, z: Any) -> None:
    check(sfr.fit_kinematic_b, x, v, z)


@SETTINGS
@given(p=arrays((6, 5)), psi=arrays((6, 5)), phi=_num(-10, 100), cell=_num(0.1, 2),
       body=st.one_of(st.tuples(st.floats(-2, 2), st.floats(-2, 2)), st.tuples(nasty, nasty), nasty))
def test_drift(p: Any, psi: Any, phi: Any, cell: Any, body: Any) -> None:
    check(sfr.drift, p, psi, phi, cell, body)


@SETTINGS
@given(field=arrays((12, 10)), chi=arrays((12, 10)), spot_size=_num(0.1, 6), cell=_num(0.1, 2),
       kernel=_choice("disk", "gaussian"))
def test_convolve(field: Any, chi: Any, spot_size: Any, cell: Any, kernel: Any) -> None:
    ls, c = _flt(spot_size), _flt(cell)
    if ls > 0 and c > 0 and math.isfinite(ls) and math.isfinite(c) and ls / c > 100:
        return  # a kernel wider than 200 cells: valid but not small
    check(sfr.convolve, field, chi, spot_size, cell, kernel)


@SETTINGS
@given(phi=_num(-10, 100), spot_size=_num(0, 10))
def test_heap_decay_length(phi: Any, spot_size: Any) -> None:
    check(sfr.heap_decay_length, phi, spot_size)


# ------------------------------------------------------------ result methods
@pytest.fixture(scope="module")
def small_results() -> dict[str, Any]:
    return {"silo": sfr.Silo(width=20, height=16).solve(), "couette": sfr.Couette(r_w=20, r_outer=35),
            "plate": sfr.PlateDrag(depth=30), "couette_result": sfr.Couette(r_w=20, r_outer=35).solve()}


_ARRAYS = st.one_of(nasty, st.sampled_from([np.zeros((2, 4, 5)), np.ones((2, 1, 5)), np.full((2, 3, 3), np.nan),
                                             np.zeros((4, 5)), np.ones((3, 3)), np.zeros(0), [[1.0, 2.0], [3.0, 4.0]]]))


@SETTINGS
@given(field=_choice("u", "u_star"), hoop=st.one_of(st.none(), _choice("minor", "major")),
       target=st.sampled_from(["silo", "couette_result", "none"]), u=_ARRAYS, h=_num(-1, 2, (0.5,)),
       valid=st.one_of(st.none(), nasty, st.sampled_from([np.ones((4, 5), dtype=bool), np.zeros((3, 3), dtype=bool)])),
       r=st.one_of(st.none(), nasty, st.sampled_from([np.arange(1.0, 6.0), np.zeros(5), np.arange(3.0)])),
       p=st.one_of(_num(-2, 5), _ARRAYS), psi=_num(-4, 4), phi=_num(-10, 100, (30.0,)),
       weights=st.one_of(_num(-1, 2), _ARRAYS))
def test_derived(small_results: dict[str, Any], field: Any, hoop: Any, target: str, u: Any, h: Any, valid: Any,
                 r: Any, p: Any, psi: Any, phi: Any, weights: Any) -> None:
    """sfr.derived: the result method and the module's functions on any arguments."""
    res = {"silo": small_results["silo"], "couette_result": small_results["couette_result"], "none": u}[target]
    check(sfr.derived.derived, res, field, hoop)
    check(sfr.derived.strain_rate, u, h, None, valid, r)
    check(sfr.derived.polar_strain_rate, u, u, r, h, h, valid)
    check(sfr.derived.plastic_power, p, psi, phi, u, 0.0, u, None if r is None else u, hoop)
    check(sfr.derived.noncoaxiality, psi, u, u, 0.0)
    check(sfr.derived.negative_fraction, p, weights, valid)


@SETTINGS
@given(target=st.sampled_from(["silo", "couette_result", "nasty"]), other=nasty, depth=_ARRAYS,
       half_width=_num(-1, 30, (10.0,)), phi_w=_num(-10, 100, (20.0,)), k=_num(-1, 2, (0.4,)),
       theta_w=_num(-10, 100, (0.0, 15.0)), axi=st.booleans(), phi=_num(-10, 100, (30.0,)), efolds=_ARRAYS)
def test_walls(small_results: dict[str, Any], target: str, other: Any, depth: Any, half_width: Any, phi_w: Any,
               k: Any, theta_w: Any, axi: bool, phi: Any, efolds: Any) -> None:
    """sfr.walls: wall_loads on any object, the Janssen curve and the tractions on any
    arguments, the result's methods."""
    res = {"silo": small_results["silo"], "couette_result": small_results["couette_result"], "nasty": other}[target]
    w = check(sfr.walls.wall_loads, res)
    if w is not None:
        check(w.saturated, efolds)
        check(w.table, 3)
    check(sfr.walls.janssen, depth, half_width, phi_w, k, theta_w, axi)
    check(sfr.walls.tractions, depth, 1.0, phi, theta_w)
    check(sfr.walls.slice_factor, phi, phi_w, theta_w, axi)
    check(sfr.walls.janssen, depth, half_width, phi_w, k, theta_w, axi, k)


@SETTINGS
@given(h=st.one_of(st.floats(-5, 30), nasty), hs=st.lists(st.one_of(st.floats(-5, 30), nasty), max_size=3),
       field=_choice("u", "u_star"))
def test_silo_result_methods(small_results: dict[str, Any], h: Any, hs: list[Any], field: Any) -> None:
    r = small_results["silo"]
    check(r.row, h)
    check(r.profile, h, field)
    check(r.section_flux, field)
    check(r.variance, hs, field)
    check(r.kinematic_b, hs, field)


@settings(SETTINGS, max_examples=_N or 30)
@given(fraction=st.one_of(st.floats(-1, 2), nasty), beta=st.one_of(st.floats(-1, 5), nasty),
       law=_choice("torque", "linear"), dt=st.one_of(st.floats(-1, 20), nasty))
def test_composite_methods(small_results: dict[str, Any], fraction: Any, beta: Any, law: Any, dt: Any) -> None:
    c, p = small_results["couette"], small_results["plate"]
    check(c.excess, fraction, law)
    check(c.composite, fraction, beta, law)
    check(p.excess, dt)
    check(p.composite, dt, beta)


# --------------------------------------------------------------------- sfr.io
@settings(SETTINGS, max_examples=_N or 30)
@given(obj=st.one_of(nasty, arrays(), st.sampled_from([sfr.Silo(), sfr.Heap(), "silo.nc"])))
def test_io_rejects_non_results(obj: Any, tmp_path_factory: pytest.TempPathFactory) -> None:
    d = tmp_path_factory.mktemp("io")
    check(io.to_dataset, obj)
    check(io.save_netcdf, obj, d / "x.nc")
    check(io.to_vtk, obj, d / "x.vtu")
    check(io.to_vtk, obj, d / "x.vti")
    check(io.to_vtk, obj, d / "x.pvd")


@settings(SETTINGS, max_examples=_N or 20)
@given(path=st.one_of(nasty, st.sampled_from(["", "/nonexistent/x.nc", "/", "/proc/self/status"])))
def test_io_paths(small_results: dict[str, Any], path: Any) -> None:
    check(io.load_netcdf, path)
    if not isinstance(path, str) or path in ("", "/nonexistent/x.nc", "/"):
        # writing to an impossible place: the operating system's OSError is the documented error
        check(io.save_netcdf, small_results["silo"], path, allowed=ALLOWED + (OSError,))


# ------------------------------------------------------------------ sfr.sweep
@settings(SETTINGS, max_examples=_N or 40)
@given(preset=st.one_of(st.sampled_from(["heap", "planar-shear", "Heap", "plate_drag", "nope", ""]), nasty),
       grid=st.one_of(
           st.dictionaries(st.sampled_from(["phi", "spot_size", "delta_tau", "cell", "depth", "bogus"]),
                           st.one_of(st.lists(st.one_of(st.floats(1, 40), nasty), max_size=3), nasty), max_size=2),
           nasty))
def test_sweep(preset: Any, grid: Any) -> None:
    # bounded: a 1-thread executor, at most 9 points of a small 1D preset (cell fixed)
    with ThreadPoolExecutor(max_workers=1) as ex:
        check(sfr.sweep, preset, grid, ex, fixed={"cell": 0.1}, max_points=9, progress=False)


# ----------------------------------------------------------------- memory guard
def test_memory_guard_refuses_before_allocating(monkeypatch: pytest.MonkeyPatch) -> None:
    free = _memory.available_bytes()
    assert free is not None and free > 0
    # 2000 x 2000 cells on multigrid: the core's estimate (sfr_core::memory::flow_bytes,
    # ~170 B per cell) is 0.676 GB; pretend 0.1 GB are free
    monkeypatch.setattr(_memory, "available_bytes", lambda: 100_000_000)
    silo = sfr.Silo(width=1000, height=1000, cell=0.5, solver="multigrid")
    real = sfr.silo._core.silo_solve
    monkeypatch.setattr(sfr.silo._core, "silo_solve", lambda *a, **k: pytest.fail("the guard let the grid through"))
    with pytest.raises(sfr.MemoryLimitError, match=r"invalid cell = 0.5: the silo grid of 2000 x 2000 = 4000000 cells "
                       r"\(multigrid solver\) would need about 0\.676 GB, more than the 0\.1 GB") as e:
        silo.solve()
    assert isinstance(e.value, ValueError) and isinstance(e.value, MemoryError)
    # the direct solver's estimate includes the LU fill: 7.75 n log2 n 16 B
    est, method = _memory.silo_estimate(2000, 2000, "direct")
    assert method == "direct"
    assert est > 7.75 * 4e6 * math.log2(4e6) * 16
    # auto picks the solver as the core does: multigrid where the grid halves down
    assert _memory.silo_estimate(2000, 2000, "auto")[1] == "multigrid"
    assert _memory.silo_estimate(2001, 2000, "auto")[1] == "direct"
    # small grids pass
    monkeypatch.undo()
    assert sfr.silo._core.silo_solve is real
    assert sfr.Silo(width=20, height=16).solve().residual < 1e-10


def test_memory_guard_real_free_memory(monkeypatch: pytest.MonkeyPatch) -> None:
    # a grid within the core's cell limit (2^27) whose estimate may exceed the memory of
    # this machine: 8192 x 16384 = 2^27 cells on multigrid, 21.7 GB
    monkeypatch.delenv(_memory.ENV, raising=False)
    free = _memory.available_bytes()
    assert free is not None
    silo = sfr.Silo(width=4096, height=8192, cell=0.5, solver="multigrid")
    est, method = _memory.silo_estimate(8192, 16384, "multigrid")
    assert method == "multigrid" and est == pytest.approx(sfr._core.memory_flow(8192, 16384, "multigrid")[0])
    if est <= free:
        pytest.skip(f"this machine has {free / 1e9:.0f} GB free")

    def never(*a: Any, **k: Any) -> Any:  # never allocate 22 GB, even if the guard failed
        raise AssertionError("the memory guard let the grid through")

    monkeypatch.setattr(sfr.silo._core, "silo_solve", never)
    with pytest.raises(ValueError, match="would need about .* GB, more than the .* GB of memory available"):
        silo.solve()


def test_memory_limit_variable(monkeypatch: pytest.MonkeyPatch) -> None:
    # SFR_MEMORY_LIMIT overrides psutil's figure; 0/off switches the guard off
    monkeypatch.setenv(_memory.ENV, "1e6")
    assert _memory.available_bytes() == 1_000_000
    monkeypatch.setenv(_memory.ENV, "off")
    assert _memory.available_bytes() is None
    monkeypatch.setenv(_memory.ENV, "lots")
    with pytest.raises(ValueError, match="SFR_MEMORY_LIMIT"):
        _memory.available_bytes()
    monkeypatch.delenv(_memory.ENV)
    free = _memory.available_bytes()
    assert free is not None and free > 0


# ------------------------------------------------------ sfr.stress (characteristics)
small_n = st.one_of(st.integers(1, 24), st.sampled_from([0, -1, -(2**63), 2**64, 10**30]), nasty)
STRESS_ARGS: dict[str, dict[str, st.SearchStrategy[Any]]] = {
    "half_space": {"phi": _num(-10, 100), "slope": _num(-40, 40), "surcharge": _num(-1, 5),
                   "branch": _choice("active", "passive"), "length": _num(0, 20), "n": small_n},
    "retaining_wall": {"phi": _num(-10, 100), "phi_w": _num(-10, 50), "surcharge": _num(-1, 5),
                       "branch": _choice("active", "passive"), "length": _num(0, 20), "n": small_n},
    "silo_stress": {"phi": _num(-10, 100, (30.0,)), "phi_w": _num(-10, 50, (10.0,)), "width": _num(0, 20, (10.0,)),
                    "height": _num(0, 20, (10.0,)),
                    "surcharge": _num(-1, 5), "n": small_n, "branch": _choice("active", "passive")},
    "hopper_stress": {"phi": _num(-10, 100), "phi_w": _num(-10, 50), "theta_w": _num(-10, 60), "height": _num(0, 20),
                      "bottom": _num(0, 20), "surcharge": _num(-1, 5), "n": small_n,
                      "branch": _choice("active", "passive")},
    "footing": {"phi": _num(-10, 100), "half_width": _num(0, 3), "surcharge": _num(-1, 5), "cohesion": _num(-1, 5),
                "gamma": _num(-1, 3), "base": _choice("smooth", "rough"), "n": small_n, "fan_density": _num(0, 30)},
    "prandtl_factors": {"phi": _num(-10, 100)},
}
REQUIRED_STRESS = {"silo_stress": ("phi", "phi_w", "width", "height"),
                   "hopper_stress": ("phi", "phi_w", "theta_w", "height", "bottom")}


def _bounded(kwargs: dict[str, Any]) -> bool:
    """Skips valid-but-large work: n beyond 24 surface nodes, fan densities beyond 30."""
    n = kwargs.get("n")
    if isinstance(n, (int, np.integer)) and not isinstance(n, bool) and 24 < n < 2**63:
        return False
    fd = _flt(kwargs.get("fan_density", 1.0))
    return not (math.isfinite(fd) and fd > 30)


@pytest.mark.parametrize("name", [n for n in STRESS_ARGS if hasattr(sfr.stress, n)])
def test_stress_functions(name: str) -> None:
    fn = getattr(sfr.stress, name)
    args = STRESS_ARGS[name]
    req = REQUIRED_STRESS.get(name, ("phi",))

    ok = [0]

    @SETTINGS
    @given(kwargs=st.fixed_dictionaries({k: args[k] for k in req}, optional={k: v for k, v in args.items() if k not in req}))
    def run(kwargs: dict[str, Any]) -> None:
        if _bounded(kwargs) and check(fn, **kwargs) is not None:
            ok[0] += 1

    run()
    print(f"{name}: {ok[0]} successful calls")
    if name != "hopper_stress":  # most hopper geometries are a documented SolverError
        assert ok[0] >= 1, "the strategies never reach a valid call"


CHOICE_ENUMS = ("Kernel", "Scheme", "Solver", "Top", "SourceRule", "Gradient", "TimeScheme", "Limiter", "Branch", "Base",
                "Normalisation", "Bottom", "HeapFrame", "BoostLaw", "Faces", "ProfileKernel", "StressSource", "Frame",
                "HoopForce", "HoopClosure", "Target", "Amplitude", "InfluenceRule", "Pool")


@SETTINGS
@given(value=st.one_of(nasty, st.text(max_size=12), st.sampled_from(["disk", "multigrid", "adi", "mc", "rough", "FLUX"])))
def test_choice_enums(value: Any) -> None:
    """The choice enums convert any value: a variant's lowercase name, or a ValueError /
    TypeError naming the parameter."""
    for name in CHOICE_ENUMS:
        check(getattr(sfr, name), value)


def test_every_public_name_is_covered() -> None:
    """Each name of ``sfr.__all__`` is fuzzed above, or is listed here with the reason."""
    covered = {"Silo", "Couette", "PlateDrag", "Heap", "RapidHeap", "InclinedPlane", "PlanarShear", "SpotSimulation",
               "RoughSilo", "Hopper", "CylindricalSilo", "ConicalHopper", "BinHopper", "Couette2D", "PlateDrag2D", "Domain", "Wall", "Source", "FreeSurface", "Outflow",
               "marching",
               "heap_decay_length", "kinematic_velocity", "fit_kinematic_b", "profile_variance", "drift", "convolve",
               "KinematicModel", "fit", "derived", "walls", "residence", "flow_rules", "FlowRule", "admissibility", "pattern", "FlowRegime",
               "mass_flow_limit", "mass_flow_chart",
               "io", "sweep", "stress", "data", "FieldData", "ProfileData", *CHOICE_ENUMS}
    not_callables = {"__version__", "SingularSystemError", "SolverError", "MemoryLimitError", "NotIdentifiableError",
                     "OrificeWarning"}  # data, exception and warning classes
    # results are outputs: built by solve()/run() (whose fields are checked finite above),
    # their methods with user arguments are fuzzed (silo, composite/excess)
    results = {"SiloResult", "SpotEnsemble", "SpotDrain", "Flow", "TransientFlow", "Result", "KinematicResult",
               "FitResult", "DerivedFields", "WallLoads", "ResidenceTimes", "DrainComparison", "FlowPattern",
               "VelocityCorrelation", "MassFlowChart"}
    missing = set(sfr.__all__) - covered - not_callables - results
    assert not missing, f"public names without a robustness test: {sorted(missing)}"


KINDS = st.one_of(
    st.builds(sfr.Wall, velocity=st.tuples(_num(-2, 2), _num(-2, 2))),
    st.builds(sfr.Wall, omega=_num(-2, 2), centre=st.one_of(st.none(), st.tuples(_num(-5, 5), _num(-5, 5)))),
    st.builds(sfr.Source, flux=st.one_of(st.none(), _num(-1, 3)), density=st.one_of(st.none(), _num(-1, 3))),
    st.just(sfr.FreeSurface()), st.just(sfr.Outflow()), nasty,
)


@SETTINGS
@given(nx=st.one_of(st.sampled_from([12, 16]), huge_int, nasty), ny=st.one_of(st.sampled_from([10, 16]), huge_int, nasty),
       cell=_num(0.05, 3, (0.5,)), kinds=st.lists(KINDS, max_size=3), sides=st.lists(st.sampled_from(["left", "right", "bottom", "top", "front", 3]), max_size=3),
       solid=st.booleans(), stress=st.one_of(st.just("good"), arrays((10, 12)), nasty),
       phi=_num(-10, 100, (30.0,)), spot_size=_num(0, 6, (3.0,)), kernel=_choice("disk", "gaussian"),
       gradient=_choice("limited", "central"), steps=st.one_of(st.sampled_from([1, 3]), huge_int, nasty))
def test_domain(nx: Any, ny: Any, cell: Any, kinds: list[Any], sides: list[Any], solid: bool, stress: Any, phi: Any,
                spot_size: Any, kernel: Any, gradient: Any, steps: Any) -> None:
    dom = check(sfr.Domain, nx, ny, cell)
    if dom is None:
        return
    names = ["wall"]
    for k, kind in enumerate(kinds):
        if check(dom.add, f"b{k}", kind) is not None:
            names.append(f"b{k}")
    for k, side in enumerate(sides):
        where = None if k % 2 else (np.arange(dom.ny if side in ("left", "right") else dom.nx) % 3 == 0)
        check(dom.set_edge, side, names[k % len(names)], where=where)
    if solid:
        check(dom.set_solid, names[-1], np.add.outer(np.arange(dom.ny), np.arange(dom.nx)) % 7 == 0)
    if dom.nx * dom.ny > 4000:
        return
    st_ = (np.ones((dom.ny, dom.nx)), np.full((dom.ny, dom.nx), 1.5)) if isinstance(stress, str) else (stress, stress)
    check(dom.flow, st_, phi=phi, spot_size=spot_size, kernel=kernel, gradient=gradient)
    if isinstance(steps, int) and not isinstance(steps, bool) and 0 < steps < 10:
        check(dom.transient, st_, phi=phi, spot_size=spot_size, dt=0.5, steps=steps)


@SETTINGS
@given(phi=_num(-10, 100, (30.0,)), phi_w=_num(-5, 60, (0.0, 20.0, 30.0)), a=_num(-5, 60, (10.0, 20.0)),
       b=_num(-5, 60, (5.0, 30.0)), nx=st.one_of(st.sampled_from([8, 16]), huge_int, nasty),
       limiter=_choice("minmod", "mc"), branch=_choice("passive", "active"),
       frame=_choice("planar", "axisymmetric"), closure=_choice("active", "converging"))
def test_marching(phi: Any, phi_w: Any, a: Any, b: Any, nx: Any, limiter: Any, branch: Any, frame: Any,
                  closure: Any) -> None:
    from sfr import marching

    small = isinstance(nx, int) and not isinstance(nx, bool) and 0 < nx <= 64 and _small(_flt(b), 60) and _small(_flt(a), 60)
    if small:
        check(marching.march_bin, phi, phi_w, a, b, nx=nx, limiter=limiter, frame=frame, closure=closure)
        check(marching.march_hopper, phi, phi_w, a, b, 1.0, nx=nx, limiter=limiter, frame=frame, closure=closure)
        check(marching.march_bin_hopper, phi, phi_w, a, b, b, 0.5 * b, nx=nx, limiter=limiter, frame=frame,
              closure=closure)
        n = nx
        check(marching.march_strip, phi, a, b, np.full(n, 2.0), np.full(n, 1.5), limiter=limiter)
    check(marching.jump_partner, phi, 1.0, _flt(a), _flt(b))
    check(marching.shock_states, phi, 1.0, _flt(a), _flt(b))
    check(marching.radial_hopper, phi, phi_w, a, np.array([0.0, 0.5]), np.array([5.0, 5.0]), branch=branch)
    check(marching.radial_cone, phi, phi_w, a, np.array([0.0, 0.5]), np.array([5.0, 5.0]), closure=closure)


# ----------------------------------------------------------- sfr.data (issue 17)
def _one_bad(draw: Any, good: dict[str, Any], fuzz: dict[str, st.SearchStrategy[Any]]) -> dict[str, Any]:
    """Plausible arguments with at most one of them (drawn) replaced by a fuzzed value,
    so that the calls after the constructor are reached too."""
    names = list(fuzz)
    bad = draw(st.integers(-2, len(names) - 1))
    out = dict(good)
    if bad >= 0:
        out[names[bad]] = draw(fuzz[names[bad]])
    return out


FIELD_GOOD: dict[str, Any] = {"x": np.array([-1.5, -0.5, 0.5, 1.5]), "y": np.array([1.5, 2.5, 3.5]), "u": np.zeros((3, 4)),
                              "v": -np.ones((3, 4)), "stderr": np.full((3, 4), 0.1), "mask": None, "d": 1.0, "scale": 1.0,
                              "origin": (0.0, 0.0), "frame": "planar", "discharge": None, "shift": (0.0, 0.5),
                              "band": (1.0, 3.0), "half_width": None}
FIELD_FUZZ: dict[str, st.SearchStrategy[Any]] = {
    "x": arrays((4,)), "y": arrays((3,)), "u": arrays((3, 4)), "v": arrays((3, 4)), "stderr": arrays((3, 4)),
    "mask": st.one_of(arrays((3, 4)), st.just(np.eye(3, 4, dtype=bool))), "d": _num(0.1, 5), "scale": _num(0.1, 5),
    "origin": st.one_of(st.tuples(st.floats(-3, 3), st.floats(-3, 3)), nasty), "frame": _choice("axisymmetric"),
    "discharge": st.one_of(st.floats(-5, 5), nasty), "shift": st.one_of(st.tuples(st.floats(-3, 3), st.floats(-3, 3)), nasty),
    "band": st.tuples(st.one_of(st.floats(-5, 10), nasty), st.one_of(st.floats(-5, 10), nasty)),
    "half_width": _num(0, 5)}
_DATA_CALLS = {"field_runs": 0, "field": 0, "sampled": 0, "profile_runs": 0, "profile": 0, "fitted": 0}


@SETTINGS
@given(data=st.data())
def test_field_data(small_results: dict[str, Any], data: Any) -> None:
    a = _one_bad(data.draw, FIELD_GOOD, FIELD_FUZZ)
    _DATA_CALLS["field_runs"] += 1
    f = check(sfr.FieldData.from_arrays, a["x"], a["y"], a["u"], a["v"], stderr_u=a["stderr"], stderr_v=a["stderr"],
              mask=a["mask"], d=a["d"], origin=a["origin"], velocity_scale=a["scale"], discharge=a["discharge"],
              frame=a["frame"])
    if f is None:
        return
    _DATA_CALLS["field"] += 1
    check(f.to_dataset)
    check(f.symmetrised)
    check(f.band, *a["band"])
    check(f.centreline, a["half_width"])
    out = check(sfr.data.sample, small_results["silo"], f, shift=a["shift"])
    if out is not None:
        _DATA_CALLS["sampled"] += 1
        check(sfr.data.rms, out, f)
        check(sfr.data.chi2, out, f)
    check(small_results["silo"].sample, np.column_stack([f.x[:2], f.y[:2]]), shift=a["shift"])


PROFILE_GOOD: dict[str, Any] = {"x": np.linspace(0.5, 5.5, 6), "value": np.exp(-np.linspace(-2.5, 2.5, 6) ** 2 / 3),
                                "stderr": None, "d": 1.0, "scale": 1.0, "band": None, "axis": "s", "frame": "planar",
                                "centre": 3.0, "k": 1.0, "sigma": None, "shift": 0.0, "y_min": 0.5}
PROFILE_FUZZ: dict[str, st.SearchStrategy[Any]] = {
    "x": arrays((6,)), "value": arrays((6,)), "stderr": arrays((6,)), "d": _num(0.1, 5), "scale": _num(0.1, 5),
    "band": st.one_of(st.tuples(st.floats(-5, 10), st.floats(-5, 10)), nasty), "axis": st.one_of(st.sampled_from(["x", "r"]), nasty),
    "frame": _choice("axisymmetric"), "centre": st.one_of(st.none(), nasty), "k": st.one_of(st.floats(0, 4), nasty),
    "sigma": _num(0, 5), "shift": st.one_of(st.floats(-3, 3), nasty), "y_min": st.one_of(st.floats(-1, 6), nasty)}


@SETTINGS
@given(data=st.data())
def test_profile_data(small_results: dict[str, Any], data: Any) -> None:
    a = _one_bad(data.draw, PROFILE_GOOD, PROFILE_FUZZ)
    _DATA_CALLS["profile_runs"] += 1
    p = check(sfr.ProfileData.from_arrays, a["x"], a["value"], stderr=a["stderr"], d=a["d"], velocity_scale=a["scale"],
              band=a["band"], axis=a["axis"], frame=a["frame"])
    check(sfr.data.decay_exponent, a["x"], a["value"], y_min=a["y_min"], y_max=5.5, stderr=a["stderr"])
    if p is None:
        return
    _DATA_CALLS["profile"] += 1
    check(p.to_dataset)
    check(p.moment_variance, a["centre"])
    if check(p.gaussian_fit) is not None:
        _DATA_CALLS["fitted"] += 1
    check(p.tail_weight, a["k"], a["sigma"])
    check(sfr.data.sample, small_results["couette_result"], p, shift=a["shift"])


def test_data_strategies_reach_the_calls() -> None:
    """The two tests above reach past the constructors (run after them in file order)."""
    if not (_DATA_CALLS["field_runs"] and _DATA_CALLS["profile_runs"]):
        pytest.skip("counts the calls of test_field_data and test_profile_data: run them first")
    print(_DATA_CALLS)
    assert _DATA_CALLS["field"] >= 10 and _DATA_CALLS["sampled"] >= 5, _DATA_CALLS
    assert _DATA_CALLS["profile"] >= 10 and _DATA_CALLS["fitted"] >= 5, _DATA_CALLS


# ------------------------------------------- Domain builder: argument shapes (issue 15)
# Each surface collects its cases and the ones outside the contract (a return with a
# non-finite number, or an exception other than ValueError/TypeError/SolverError), and
# fails with the count and the first few: the count is the table of the note.
SHAPE_SETTINGS = settings(SETTINGS, max_examples=_N or 60)


def _contract(fn: Callable[..., Any], *args: Any, **kwargs: Any) -> str | None:
    """``None`` when ``fn`` returns finite numbers or raises an allowed exception with a
    message; else what went wrong."""
    try:
        out = fn(*args, **kwargs)
    except ALLOWED as e:
        return None if str(e) else f"{type(e).__name__} without a message"
    except BaseException as e:  # noqa: BLE001 - the point of the test
        if isinstance(e, (KeyboardInterrupt, SystemExit)) or type(e).__module__.startswith(("_pytest", "hypothesis")):
            raise
        return f"{type(e).__module__}.{type(e).__name__}: {str(e)[:120]}"
    try:
        _finite(out)
    except AssertionError as e:
        return str(e)
    return None


class _Surface:
    """Counts the cases of one fuzzed surface and the contract violations."""

    def __init__(self, name: str) -> None:
        self.name, self.cases = name, 0
        self.bad: list[str] = []

    def __call__(self, fn: Callable[..., Any], *args: Any, **kwargs: Any) -> None:
        self.cases += 1
        err = _contract(fn, *args, **kwargs)
        if err is not None:
            self.bad.append(f"{getattr(fn, '__qualname__', fn)}(args={_short(args)}, kwargs={_short(kwargs)}): {err}")

    def report(self) -> None:
        assert not self.bad, f"{len(self.bad)} of {self.cases} cases outside the contract:\n" + "\n".join(self.bad[:8])


def _short(v: Any) -> str:
    if isinstance(v, np.ndarray):
        return f"array(shape={v.shape}, dtype={v.dtype})"
    if isinstance(v, dict):
        return "{" + ", ".join(f"{k}={_short(x)}" for k, x in v.items()) + "}"
    if isinstance(v, (list, tuple)):
        inner = ", ".join(_short(x) for x in v[:4]) + (", ..." if len(v) > 4 else "")
        return f"[{inner}]" if isinstance(v, list) else f"({inner})"
    return repr(v)[:40]


_any_number = st.one_of(st.floats(-3, 3), st.sampled_from(NASTY_FLOATS), st.integers(-3, 3))


@st.composite
def shapes(draw: Any, good: tuple[int, ...], fill: st.SearchStrategy[Any] = _any_number) -> Any:
    """A value of the right shape ``good`` or of a wrong one: lists, tuples, arrays of
    other lengths and ranks, ragged nesting, ``None``, scalars, strings, dicts."""
    kind = draw(st.sampled_from(["good", "good_list", "wrong_len", "wrong_rank", "ragged", "scalar", "other"]))
    if kind == "good":
        n = int(np.prod(good))
        return np.array(draw(st.lists(fill, min_size=n, max_size=n)), dtype=object).reshape(good).astype(
            draw(st.sampled_from([float, object])))
    if kind == "good_list":
        n = int(np.prod(good))
        vals = draw(st.lists(fill, min_size=n, max_size=n))
        a = np.array(vals, dtype=object).reshape(good).tolist()
        return tuple(a) if draw(st.booleans()) and len(good) == 1 else a
    if kind == "wrong_len":
        shape = tuple(max(0, s + draw(st.sampled_from([-2, -1, 1, 3]))) for s in good)
        n = int(np.prod(shape))
        vals = draw(st.lists(fill, min_size=n, max_size=n))
        a = np.array(vals, dtype=object).reshape(shape)
        return draw(st.sampled_from([a.astype(float) if n else np.zeros(shape), a.tolist(), tuple(a.tolist())]))
    if kind == "wrong_rank":
        shape = draw(st.sampled_from([(), good + (1,), (1,) + good, good[::-1] if len(good) > 1 else (1, good[0]),
                                      (2,) + good]))
        return np.full(shape, draw(st.floats(-2, 2)))
    if kind == "ragged":
        return draw(st.sampled_from([[[1.0], [1.0, 2.0]], [1.0, [2.0]], [[1.0, 2.0]], [(1.0, 2.0), (3.0,)],
                                     [None, None], [[], []], [np.zeros(2), 1.0]]))
    if kind == "scalar":
        return draw(st.one_of(_any_number, st.sampled_from([None, True, 1 + 2j])))
    return draw(st.sampled_from(["ab", "", b"xy", {0: 1.0, 1: 2.0}, {"x": 1.0, "y": 2.0}, {1.0, 2.0}, object(),
                                 range(2), iter([1.0, 2.0]), np.float64(1.0)]))


def _small_domain() -> "sfr.Domain":
    d = sfr.Domain(12, 10, 0.5)
    d.add("src", sfr.Source()).add("top", sfr.FreeSurface())
    d.set_edge("bottom", "src", where=np.abs(np.arange(12) - 5.5) < 3).set_edge("top", "top")
    return d


_P = np.broadcast_to(np.linspace(6.0, 1.0, 10)[:, None], (10, 12)).copy()
_PSI = np.full((10, 12), np.pi / 2)


@SHAPE_SETTINGS
@given(origin=shapes((2,)), cell=st.one_of(shapes((1,)), _any_number))
def _domain_origin_cell(origin: Any, cell: Any) -> None:
    s = _SURF["Domain(origin=, cell=)"]
    s(sfr.Domain, 12, 10, 0.5, origin=origin)
    s(sfr.Domain, 12, 10, cell)


@SHAPE_SETTINGS
@given(velocity=shapes((2,)), centre=st.one_of(st.none(), shapes((2,))), omega=_any_number)
def _wall_shapes(velocity: Any, centre: Any, omega: Any) -> None:
    s = _SURF["Wall(velocity=, centre=)"]
    for w in ({"velocity": velocity}, {"omega": omega, "centre": centre}):
        s(lambda **k: sfr.Domain(4, 4, 0.5).add("w", sfr.Wall(**k)), **w)


@st.composite
def stress_args(draw: Any) -> Any:
    """The stress argument of ``flow``: pairs as tuples, lists or arrays, of good or bad
    arrays, triples, singles, ``None``, objects with only some of the attributes."""
    p = draw(st.one_of(st.just(_P), shapes((10, 12), st.floats(0, 5))))
    psi = draw(st.one_of(st.just(_PSI), shapes((10, 12), st.floats(0, 3))))
    kind = draw(st.sampled_from(["tuple", "list", "array", "triple", "single", "none", "object", "partial", "nested",
                                 "dict", "string"]))
    if kind == "tuple":
        return (p, psi)
    if kind == "list":
        return [p, psi]
    if kind == "array":
        return np.stack([_P, _PSI]) if draw(st.booleans()) else np.stack([_P, _PSI, _PSI])
    if kind == "triple":
        return draw(st.sampled_from([(p, psi, psi), [p, psi, None]]))
    if kind == "single":
        return draw(st.sampled_from([(p,), [psi], (), []]))
    if kind == "none":
        return None
    if kind == "object":
        mask = draw(st.one_of(st.none(), shapes((10, 12), st.booleans())))
        return type("G", (), {"p": p, "psi": psi, "mask": mask})()
    if kind == "partial":
        return type("G", (), {"p": p})()
    if kind == "nested":
        return ((p, psi),)
    if kind == "dict":
        return {"p": p, "psi": psi}
    return "p, psi"


@SHAPE_SETTINGS
@given(stress=stress_args(), body=st.one_of(st.just((0.0, -1.0)), shapes((2,))))
def _flow_shapes(stress: Any, body: Any) -> None:
    d = _small_domain()
    _SURF["Domain.flow(stress)"](d.flow, stress, phi=30, spot_size=3)
    _SURF["Domain.flow(body=) / transient(body=)"](d.flow, (_P, _PSI), phi=30, spot_size=3, body=body)
    _SURF["Domain.flow(body=) / transient(body=)"](d.transient, (_P, _PSI), phi=30, spot_size=3, dt=0.5, steps=2,
                                                   body=body)


@SHAPE_SETTINGS
@given(side=st.sampled_from(["left", "right", "bottom", "top"]), edge=shapes((12,), st.booleans()),
       edge_v=shapes((10,), st.booleans()), cells=shapes((10, 12), st.booleans()),
       shocks=st.one_of(st.none(), shapes((10, 12), st.booleans())))
def _where_shapes(side: str, edge: Any, edge_v: Any, cells: Any, shocks: Any) -> None:
    d = _small_domain()
    s = _SURF["set_edge/set_solid/set_material(where=), flow(shocks=)"]
    s(d.set_edge, side, "top", where=edge if side in ("bottom", "top") else edge_v)
    s(d.set_solid, "wall", cells)
    s(d.set_material, cells)
    s(_small_domain().flow, (_P, _PSI), phi=30, spot_size=3, shocks=shocks)


_SURF: dict[str, _Surface] = {}
SHAPE_TESTS = {
    "Domain(origin=, cell=)": _domain_origin_cell,
    "Wall(velocity=, centre=)": _wall_shapes,
    "Domain.flow(stress)": _flow_shapes,
    "set_edge/set_solid/set_material(where=), flow(shocks=)": _where_shapes,
}


@pytest.mark.parametrize("surface", list(SHAPE_TESTS))
def test_domain_argument_shapes(surface: str) -> None:
    names = [surface] + (["Domain.flow(body=) / transient(body=)"] if surface == "Domain.flow(stress)" else [])
    for n in names:
        _SURF[n] = _Surface(n)
    SHAPE_TESTS[surface]()
    for n in names:
        print(f"{n}: {_SURF[n].cases} cases, {len(_SURF[n].bad)} outside the contract")
    for n in names:
        _SURF[n].report()


# ------------------------------------------------------- the CLI's user errors (issue 15)
# Each case: argv (``{tmp}`` is a fresh directory; ``{cfg}`` a config file holding the
# case's text). Contract: exit status 2, exactly one line on stderr naming the problem
# (``sfr: error: ...`` or argparse's ``sfr PRESET: error: ...``), no traceback, and no
# output file left half-written.
_FAST = ["planar-shear", "--gap", "4", "--cell", "0.5"]  # a solve of a few ms
CLI_CASES: dict[str, tuple[list[str], str | None]] = {
    # option values
    "phi out of range": (["couette", "--phi", "95"], None),
    "phi nan": (["heap", "--phi", "nan"], None),
    "phi inf": (["silo", "--phi", "inf", "--figure", "none"], None),
    "width 1e400 (inf)": (["silo", "--width", "1e400", "--figure", "none"], None),
    "cell 0": (["heap", "--cell", "0"], None),
    "cell negative": (["plate-drag", "--cell", "-1"], None),
    "spot size not a number": (["couette", "--spot-size", "three"], None),
    "kernel not a choice": (["couette", "--kernel", "box"], None),
    "nodes not an integer": (["rough-silo", "--nodes", "2.5"], None),
    "phi_w above phi": (["rough-silo", "--phi-w", "40"], None),
    "orifice wider than the silo": (["rough-silo", "--orifice", "50"], None),
    "theta_w 85": (["hopper", "--theta-w", "85"], None),
    "unknown option": (["heap", "--depht", "3"], None),
    "unknown command": (["silos"], None),
    "no command": ([], None),
    "missing option value": (["heap", "--depth"], None),
    # memory: numpy's MemoryError (or the memory guard's MemoryLimitError) -> exit 2
    "rough silo 1e5 x 1e5": (["rough-silo", "--width", "100000", "--height", "100000"], None),
    "hopper height 1e5": (["hopper", "--height", "100000"], None),
    # output paths (checked before the solve)
    "vtk unknown extension": ([*_FAST, "--vtk", "{tmp}/out.foo"], None),
    "vtk no extension": ([*_FAST, "--vtk", "{tmp}/out"], None),
    "vtk a directory": ([*_FAST, "--vtk", "{tmp}"], None),
    "vtk empty": ([*_FAST, "--vtk", ""], None),
    "save a directory": ([*_FAST, "--save", "{tmp}"], None),
    "save in no such directory": ([*_FAST, "--save", "/nonexistent/x.nc"], None),
    "save empty": ([*_FAST, "--save", ""], None),
    "save under a file": ([*_FAST, "--save", "{tmp}/f.txt/x.nc"], None),
    "figure in no such directory": ([*_FAST, "--figure", "/nonexistent/x.png"], None),
    "figure unknown format": ([*_FAST, "--figure", "{tmp}/x.foo"], None),
    "figure a directory": ([*_FAST, "--figure", "{tmp}"], None),
    "figures outdir is a file": (["figures", "{tmp}/f.txt", "--no-progress"], None),
    # config files
    "config missing": (["run", "{tmp}/nope.toml"], None),
    "config a directory": (["run", "{tmp}"], None),
    "config empty path": (["run", ""], None),
    "config not TOML": (["run", "{cfg}"], "preset = couette\n"),
    "config binary": (["run", "{cfg}"], "\udcff\udcfe"),
    "config without preset": (["run", "{cfg}"], "[parameters]\nphi = 30\n"),
    "config unknown preset": (["run", "{cfg}"], 'preset = "silos"\n'),
    "config preset not a string": (["run", "{cfg}"], "preset = 3\n"),
    "config unknown key": (["run", "{cfg}"], 'preset = "heap"\ncolour = 1\n'),
    "config unknown parameter": (["run", "{cfg}"], 'preset = "heap"\n[parameters]\nphy = 30\n'),
    "config parameter a string": (["run", "{cfg}"], 'preset = "heap"\n[parameters]\nphi = "30"\n'),
    "config parameter out of range": (["run", "{cfg}"], 'preset = "heap"\n[parameters]\nphi = 95\n'),
    "config parameters not a table": (["run", "{cfg}"], 'preset = "heap"\nparameters = 3\n'),
    "config json a string": (["run", "{cfg}"], 'preset = "planar-shear"\n[output]\njson = "no"\n'),
    "config json an integer": (["run", "{cfg}"], 'preset = "planar-shear"\n[output]\njson = 0\n'),
    "config save a number": (["run", "{cfg}"], 'preset = "planar-shear"\n[output]\nsave = 3\n'),
    "config save empty": (["run", "{cfg}"], 'preset = "planar-shear"\n[output]\nsave = ""\n'),
    "config save a directory": (["run", "{cfg}"], 'preset = "planar-shear"\n[output]\nsave = "{tmp}"\n'),
    "config vtk unknown extension": (["run", "{cfg}"], 'preset = "planar-shear"\n[output]\nvtk = "{tmp}/x.foo"\n'),
    "config unknown output key": (["run", "{cfg}"], 'preset = "planar-shear"\n[output]\npng = "x.png"\n'),
    "config sweep figure": (["run", "{cfg}"],
                            'preset = "planar-shear"\n[sweep]\nphi = [20, 30]\n[output]\nfigure = "{tmp}/x.png"\n'),
    "config sweep not a list": (["run", "{cfg}"], 'preset = "planar-shear"\n[sweep]\nphi = "x"\n'),
}


def _run_cli(argv: list[str], capsys: pytest.CaptureFixture[str]) -> tuple[int | None, str, str | None]:
    """``(exit status, stderr, exception)`` of ``sfr argv`` in-process."""
    from sfr.cli import main

    try:
        rc: int | None = main(argv)
        exc = None
    except SystemExit as e:
        rc, exc = (e.code if isinstance(e.code, int) else 1), None
    except Exception as e:  # noqa: BLE001 - a traceback is what the test looks for
        rc, exc = None, f"{type(e).__module__}.{type(e).__name__}: {str(e)[:160]}"
    return rc, capsys.readouterr().err, exc


@pytest.mark.parametrize("case", list(CLI_CASES))
def test_cli_user_errors(case: str, tmp_path: Any, capsys: pytest.CaptureFixture[str],
                         monkeypatch: pytest.MonkeyPatch) -> None:
    argv, text = CLI_CASES[case]
    monkeypatch.chdir(tmp_path)  # default figures (silo.png) land here
    (tmp_path / "f.txt").write_text("a file")
    cfg = tmp_path / "case.toml"
    if text is not None:
        text = text.replace("{tmp}", str(tmp_path))
        cfg.write_bytes(text.encode("utf-8", "surrogateescape"))
    argv = [a.replace("{tmp}", str(tmp_path)).replace("{cfg}", str(cfg)) for a in argv]
    before = set(os.listdir(tmp_path))
    rc, err, exc = _run_cli(argv + (["--no-progress"] if argv and argv[0] not in ("figures",) and argv[0] in
                                    _CLI_COMMANDS else []), capsys)
    assert exc is None, f"sfr {' '.join(argv)} raised {exc}"
    lines = err.strip().splitlines()
    assert rc == 2, f"sfr {' '.join(argv)}: exit {rc}, stderr {err!r}"
    assert "Traceback" not in err
    assert len(lines) == 1, f"sfr {' '.join(argv)}: stderr of {len(lines)} lines: {err!r}"
    assert lines[0].startswith("sfr") and ": error: " in lines[0], lines[0]
    assert set(os.listdir(tmp_path)) == before, "an output file was written despite the error"


_CLI_COMMANDS = ("silo", "couette", "plate-drag", "heap", "inclined-plane", "planar-shear", "rough-silo", "hopper", "run")


@pytest.mark.parametrize("package", ["netCDF4", "meshio"])
def test_cli_missing_optional_package(package: str, tmp_path: Any, capsys: pytest.CaptureFixture[str],
                                      monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setitem(sys.modules, package, None)  # import raises ModuleNotFoundError
    opt = {"netCDF4": ["--save", str(tmp_path / "x.nc")], "meshio": ["--vtk", str(tmp_path / "x.vtu")]}[package]
    if package == "netCDF4":
        # without netCDF4, --save writes through h5netcdf or scipy's NetCDF-3 (issue 21) ...
        rc, err, exc = _run_cli([*_FAST, *opt, "--no-progress"], capsys)
        assert exc is None and rc == 0 and (tmp_path / "x.nc").stat().st_size > 0, (rc, exc, err)
        # ... and with no engine at all it names the package to install
        import importlib.util

        import sfr.cli

        real = importlib.util.find_spec
        monkeypatch.setattr(sfr.cli.importlib.util, "find_spec",
                            lambda name, *a: None if name in ("netCDF4", "h5netcdf", "scipy") else real(name, *a))
        (tmp_path / "x.nc").unlink()
    rc, err, exc = _run_cli([*_FAST, *opt, "--no-progress"], capsys)
    assert exc is None and rc == 2, (rc, exc, err)
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("sfr: error:") and package in lines[0], err
    assert 'pip install "sfr[io]"' in lines[0]


@SETTINGS
@given(target=st.sampled_from(["silo", "none", "shear"]), streamlines=st.one_of(st.integers(-2, 40), huge_int, nasty),
       field=_choice("u_star", "u"), t_max=st.one_of(st.none(), _num(-1, 500)),
       bins=st.one_of(st.integers(-1, 50), nasty, st.sampled_from([[0.0, 1.0, 2.0], [2.0, 1.0], [np.nan, 1.0]])),
       step=_num(-1, 2, (0.25,)), x=_ARRAYS, y=st.one_of(_num(-5, 30), _ARRAYS), until=st.one_of(st.none(), _num(-5, 20)))
def test_residence(small_results: dict[str, Any], target: str, streamlines: Any, field: Any, t_max: Any, bins: Any,
                   step: Any, x: Any, y: Any, until: Any) -> None:
    """sfr.residence: the result method and the module's functions on any arguments."""
    res = {"silo": small_results["silo"], "none": x, "shear": small_results["couette_result"]}[target]
    check(sfr.residence.residence_times, res, streamlines, field, t_max, bins, step)
    if target == "silo":
        check(res.residence_times, streamlines, field, t_max=t_max, bins=bins)
    check(sfr.residence.travel_times, res, x, y, field, t_max, step, until)
    check(sfr.residence.pollock, x, x, step, (0.0, 0.0), y, y, None, False, t_max if t_max is not None else 1.0)
    check(sfr.residence.drain_crossings, x, y)
    check(sfr.residence.compare_drains, res, [x, x], y, until, streamlines)
    # the Monte Carlo RTD: a wrong silo, or a bad size or depth, is refused before any drain runs
    silo = sfr.Silo(width=10, height=10) if target == "silo" else res
    check(sfr.residence.monte_carlo_rtd, silo, 1 if target == "silo" else streamlines, streamlines, y)


@SETTINGS
@given(target=st.sampled_from(["silo", "none", "shear"]), threshold=st.one_of(_num(-1, 2, (0.05,)), nasty),
       field=_choice("u", "u_star"), regime=st.one_of(nasty, st.text(max_size=8),
                                                      st.sampled_from(["mass", "FUNNEL", "Expanded", "plug"])),
       side=st.one_of(nasty, st.sampled_from(["left", "right", "wall", ""])))
def test_pattern(small_results: dict[str, Any], target: str, threshold: Any, field: Any, regime: Any, side: Any) -> None:
    """sfr.pattern: flow_pattern and the result method on any arguments, FlowRegime from
    any value, the per-wall outputs on any side."""
    res = {"silo": small_results["silo"], "none": threshold, "shear": small_results["couette_result"]}[target]
    fp = check(sfr.pattern.flow_pattern, res, threshold, field)
    if target == "silo":
        check(res.flow_pattern, threshold, field)
    if fp is not None:
        check(fp.stagnant_height, side)
        check(fp.wall_ratio, side)
    check(sfr.FlowRegime, regime)


@SETTINGS
@given(phi=_num(-10, 100, (30.0, 40.0)), phi_w=_num(-10, 100, (20.0, 40.0)), frame=_choice("planar", "axisymmetric"),
       cell=_num(-1, 3, (1.5,)), fraction=_num(-1, 2, (0.0,)), lo=_num(-10, 100, (20.0,)), hi=_num(-10, 100, (40.0,)),
       theta_w=_num(-10, 100, (30.0,)), height=_num(-1, 40, (12.0,)), orifice=_num(-1, 20, (6.0,)))
def test_mass_flow(phi: Any, phi_w: Any, frame: Any, cell: Any, fraction: Any, lo: Any, hi: Any, theta_w: Any,
                   height: Any, orifice: Any) -> None:
    """sfr.mass_flow_limit / mass_flow_chart / the wall ratio and the closed form on any
    arguments (coarse grids and a short range, so that the valid draws stay fast)."""
    kw = dict(cell=cell, orifice=orifice, height=height)
    check(sfr.mass_flow_limit, phi, phi_w, frame, fraction=fraction, theta_range=(lo, hi), step=30.0, tol=10.0, **kw)
    check(sfr.massflow.wall_velocity_ratio, phi, phi_w, theta_w, frame, **kw)
    check(sfr.massflow.jenike_conical, phi, phi_w)
    check(sfr.mass_flow_chart, [phi], [phi_w], frame, [cell], radial=False, theta_range=(lo, hi), step=30.0, tol=10.0,
          orifice=orifice, height=height)
