"""Parameter sweeps: independent solves over a grid of parameters, gathered into one
``xarray.Dataset`` with the swept parameters as dimensions.

The solves are independent, so any ``concurrent.futures.Executor`` can run them: the
default is a local thread pool (the Rust work releases the GIL, so threads run the
solves in parallel, start at once and need nothing of the calling script; their solves
inherit the sweep's cancellation token, so Ctrl-C stops them); ``pool=Pool.PROCESSES``
makes a local process pool instead (``spawn`` start method: the Rust thread pool is not
fork-safe; a script using it must guard its entry point, ``if __name__ == "__main__":``,
as for any ``spawn`` pool); a ``dask.distributed`` ``Client(...).get_executor()`` or a
Ray executor spreads them over a cluster (the workers need ``sfr`` installed). Results
are gathered in grid order, so the Dataset does not depend on the executor or on the
order in which solves finish. Each point's Dataset travels back from a worker process
through the executor's own serialisation (pickle for process pools and dask); nothing
is pickled to files.

Memory: each solve holds its own grid; with ``k`` workers at once the peak is about
``k`` times one solve's (each solve checks its own estimate against the memory
available, see ``sfr._memory``).
"""

from __future__ import annotations

import enum
import inspect
import itertools
import math
import multiprocessing
import os
import sys
from concurrent.futures import Executor, Future, ProcessPoolExecutor, ThreadPoolExecutor, wait
from typing import TYPE_CHECKING, Any, Mapping, Sequence

import numpy as np

from . import _cancel, _presets
from ._result import cf_attrs

if TYPE_CHECKING:
    import xarray as xr

__all__ = ["sweep", "Pool"]


class Pool(enum.Enum):
    """The local pool :func:`sfr.sweep` makes when it is given no executor.

    Parameters
    ----------
    value : str
        ``"threads"`` or ``"processes"``.

    Attributes
    ----------
    THREADS
        A thread pool (the default): the Rust work releases the GIL, so the solves run in
        parallel; no ``__main__`` guard is needed and Ctrl-C cancels the running solves.
    PROCESSES
        A ``spawn`` process pool: each solve in its own interpreter (pure-Python work in
        parallel too); a script using it needs an ``if __name__ == "__main__":`` guard.
        Ctrl-C terminates the workers.

    Examples
    --------
    >>> import sfr
    >>> sfr.Pool("processes")
    <Pool.PROCESSES: 'processes'>
    """

    #: the lookup by value, ``Pool(value)`` (not the functional API of ``enum.Enum``)
    __signature__ = inspect.Signature([inspect.Parameter("value", inspect.Parameter.POSITIONAL_OR_KEYWORD)])

    THREADS = "threads"
    PROCESSES = "processes"

# coordinate names of the Datasets of sfr.io: a parameter of the same name (the heap's
# and the plate's depth) sets the grid and cannot be a dimension of the sweep too
_COORDS = {"x", "y", "x_face", "y_face", "component", "s", "r", "depth"}

def _solve_point(preset: str, params: dict[str, Any]) -> Any:
    """Runs one solve and returns its Dataset (top-level: picklable for executors)."""
    from .io import to_dataset

    return to_dataset(_presets.make(preset, params).solve())


def progress_enabled(progress: bool | None) -> bool:
    """``progress=None``: on only on a terminal (stderr is a TTY) and outside CI (the
    ``CI`` environment variable unset or empty)."""
    if progress is not None:
        return bool(progress)
    return sys.stderr.isatty() and not os.environ.get("CI")


def _values(name: str, vals: Any) -> list[Any]:
    if isinstance(vals, (str, bytes)) or not isinstance(vals, (Sequence, np.ndarray)):
        vals = [vals]
    out = [v.item() if isinstance(v, np.generic) else v for v in list(vals)]
    if not out:
        raise ValueError(f"invalid {name}: an empty list of values")
    for v in out:
        if isinstance(v, bool) or not isinstance(v, (int, float, str)):
            raise TypeError(f"values of {name} must be numbers or strings, got {type(v).__name__}")
        if isinstance(v, float) and not math.isfinite(v):
            raise ValueError(f"invalid {name} = {v}: sweep values must be finite")
    if len(set(out)) != len(out):
        raise ValueError(f"invalid {name}: repeated values {out}")
    if len({type(v) is str for v in out}) > 1:
        raise TypeError(f"values of {name} must be all numbers or all strings")
    return out


def sweep(
    preset: Any,
    grid: Mapping[str, Any],
    executor: Executor | None = None,
    *,
    fixed: Mapping[str, Any] | None = None,
    max_workers: int | None = None,
    progress: bool | None = None,
    max_points: int = 10_000,
    pool: Pool | str = Pool.THREADS,
) -> xr.Dataset:
    """Solve a preset at every point of a parameter grid, gathered into one Dataset.

    ``preset`` is solved at every point of the outer product of ``grid``; the result has
    one dimension per swept parameter (in ``grid``'s order, with the values as
    coordinates in the order given). Every point's parameters are validated (by
    constructing the preset) before any solve starts. The global attributes hold the
    fixed parameters; each point's own attributes that differ (wall times) are dropped.
    Values are identical to serial solves: each point runs the same deterministic code,
    whatever the executor.

    Parameters
    ----------
    preset : str or type
        A preset name (any of ``sfr._presets.PRESETS``: ``"silo"``, ``"couette"``,
        ``"plate-drag"``, ``"heap"``, ``"rapid-heap"``, ``"inclined-plane"``,
        ``"planar-shear"``, ``"rough-silo"``, ``"hopper"``, ``"cylindrical-silo"``,
        ``"conical-hopper"``, ``"bin-hopper"``, ``"couette-2d"``, ``"plate-drag-2d"``)
        or its class (``sfr.Couette``).
    grid : mapping of str to sequence
        ``{parameter: values}``, e.g. ``{"phi": [20, 30, 40], "spot_size": [3, 5]}``;
        values are finite numbers or strings, without repeats (a scalar is a one-point
        axis). Parameters that change the grid coordinates (``cell``, the silo's
        ``width``...) cannot be stacked on shared coordinates.
    executor : concurrent.futures.Executor, optional
        Runs the solves; ``None`` (default) makes a local pool (``pool``) of
        ``max_workers`` and shuts it down at the end. A given executor is used and left
        open (e.g. ``dask.distributed.Client(...).get_executor()``).
    fixed : mapping of str to Any, optional
        Parameters held fixed (not dimensions), e.g. ``{"r_w": 40}``.
    max_workers : int, optional
        Workers of the local pool, >= 1; default ``min(points, cpu count)``.
    progress : bool, optional
        A tqdm progress bar on stderr; ``None``: only on a TTY outside CI.
    max_points : int, default 10000
        Largest number of grid points accepted (guards against typos), >= 1.
    pool : sfr.Pool or str, default sfr.Pool.THREADS
        The local pool made when ``executor`` is ``None``: ``"threads"`` or
        ``"processes"``.

    Returns
    -------
    xarray.Dataset
        Every point's Dataset stacked along the swept parameters (CF attributes kept),
        with ``swept_parameters`` and the fixed parameters as global attributes.

    Raises
    ------
    ValueError
        If the preset or a parameter name is unknown, a value is out of its range or
        repeated, a parameter is both swept and fixed or sets the grid, the grid has more
        than ``max_points`` points, or ``max_workers`` / ``pool`` is invalid.
    TypeError
        If ``executor`` is not a ``concurrent.futures.Executor`` or ``grid`` values mix
        numbers and strings.
    KeyboardInterrupt
        On Ctrl-C: the running solves are cancelled (threads) or their processes ended.

    See Also
    --------
    sfr.Pool : The local pools.

    Examples
    --------
    >>> import sfr
    >>> ds = sfr.sweep("heap", {"phi": [25, 30]}, fixed={"depth": 10.0}, progress=False)
    >>> ds["u"].dims, ds["phi"].values.tolist()
    (('phi', 'depth'), [25, 30])
    """
    import xarray as xr

    name = _presets.preset_name(preset)
    if not isinstance(grid, Mapping) or not grid:
        raise ValueError("invalid grid: allowed a non-empty mapping {parameter: values}")
    fixed = dict(fixed or {})
    names = [str(k) for k in grid]
    axes = [_values(n, grid[n]) for n in names]
    both = sorted(set(names) & set(fixed))
    if both:
        raise ValueError(f"parameter(s) both swept and fixed: {', '.join(both)}")
    clash = sorted(set(names) & _COORDS)
    if clash:
        raise ValueError(
            f"cannot sweep {', '.join(clash)}: it is also a coordinate of the results (it sets the grid, which "
            "must be shared by every point of a sweep); run separate solves instead"
        )
    if isinstance(max_points, bool) or not isinstance(max_points, int) or max_points < 1:
        raise ValueError(f"invalid max_points = {max_points!r}: allowed an integer >= 1")
    npts = math.prod(len(a) for a in axes)
    if npts > max_points:
        raise ValueError(f"the grid has {npts} points, more than max_points = {max_points}")
    points = [dict(fixed, **dict(zip(names, combo))) for combo in itertools.product(*axes)]
    for p in points:  # validate everything up front, before any solve
        _presets.make(name, p)
    if max_workers is not None and (isinstance(max_workers, bool) or not isinstance(max_workers, int) or max_workers < 1):
        raise ValueError(f"invalid max_workers = {max_workers!r}: allowed an integer >= 1")

    try:
        kind = Pool(pool)
    except ValueError:
        raise ValueError(f"invalid pool = {pool!r}: allowed {', '.join(repr(k.value) for k in Pool)}") from None
    own = executor is None
    if own:
        workers = max_workers or min(npts, os.cpu_count() or 1)
        if kind is Pool.THREADS:
            executor = ThreadPoolExecutor(max_workers=workers, thread_name_prefix="sfr-sweep")
        else:
            executor = ProcessPoolExecutor(max_workers=workers, mp_context=multiprocessing.get_context("spawn"))
    elif not isinstance(executor, Executor):
        raise TypeError(f"executor must be a concurrent.futures.Executor, got {type(executor).__name__}")
    assert executor is not None
    # thread-pool workers inherit this sweep's token (a child of the caller's): Ctrl-C here
    # cancels their running solves too; process-pool workers are terminated instead
    token = _cancel.CancelToken(_cancel.current())
    threads = isinstance(executor, ThreadPoolExecutor)
    futures: list[Future[Any]] = []
    interrupted = False
    try:
        for p in points:
            if threads:
                futures.append(executor.submit(_cancel.run, token, _solve_point, name, p))
            else:
                futures.append(executor.submit(_solve_point, name, p))
        bar = None
        if progress_enabled(progress):
            from tqdm.auto import tqdm  # type: ignore[import-untyped]

            bar = tqdm(total=npts, desc=f"sfr sweep {name}", unit="solve", file=sys.stderr)
            for f in _as_completed(futures):
                bar.update(1)
            bar.close()
        results = [f.result() for f in futures]
    except BaseException as e:
        interrupted = isinstance(e, KeyboardInterrupt)
        token.cancel()
        if interrupted and own and not threads:
            _terminate(executor)  # its manager fails the pending futures (BrokenProcessPool)
        else:
            for f in futures:
                f.cancel()
        if threads:
            wait(futures, timeout=2.0)  # the running solves stop at their next check
        raise
    finally:
        if own:
            executor.shutdown(wait=not interrupted, cancel_futures=True)

    labelled = []
    for p, ds in zip(points, results):
        ds = ds.copy(deep=False)
        ds.attrs = {}
        labelled.append(ds.expand_dims({n: [p[n]] for n in names}))

    def nest(level: int, offset: int) -> Any:
        if level == len(names):
            return labelled[offset]
        stride = math.prod(len(a) for a in axes[level + 1:])
        return [nest(level + 1, offset + k * stride) for k in range(len(axes[level]))]

    try:
        out = xr.combine_nested(nest(0, 0), concat_dim=names, data_vars="all", coords="different",
                                compat="equals", join="exact", combine_attrs="drop")
    except ValueError as e:
        raise ValueError(
            f"cannot stack the sweep on shared coordinates ({e}); sweep only parameters that keep the grid "
            "(e.g. not cell, or the silo's width/height), or run separate sweeps"
        ) from None
    first = results[0].attrs
    attrs = {k: v for k, v in first.items() if all(_same(r.attrs.get(k), v) for r in results)}
    attrs["parameter_names"] = " ".join(n for n in str(first.get("parameter_names", "")).split() if n not in names)
    attrs["swept_parameters"] = " ".join(names)
    attrs["preset"] = name
    out.attrs = attrs
    for k, v in results[0].variables.items():  # combine_attrs="drop" drops the variables' CF attributes too
        if k in out.variables and k not in names:
            out[k].attrs = dict(v.attrs)
    for n in names:
        par = next(q for q in _presets.parameters(name) if q.name == n)
        out[n].attrs = cf_attrs({"units": par.unit, "description": f"swept parameter: {par.description}"}, n)
    return out


def _same(a: Any, b: Any) -> bool:
    try:
        return bool(a == b)
    except Exception:
        return False


def _terminate(executor: Executor) -> None:
    """Ends the worker processes of our own pool at once (their solves are abandoned)."""
    procs = list((getattr(executor, "_processes", None) or {}).values())
    for p in procs:
        try:
            p.terminate()
        except Exception:  # pragma: no cover - already gone
            pass
    for p in procs:
        p.join(timeout=1.0)
        if p.is_alive():  # pragma: no cover - ignored SIGTERM
            p.kill()


def _as_completed(futures: list[Future[Any]]) -> Any:
    from concurrent.futures import as_completed

    try:
        return as_completed(futures)
    except TypeError:  # pragma: no cover - foreign futures
        return iter(futures)
