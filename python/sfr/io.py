"""Results as labelled data and files: ``xarray.Dataset``, NetCDF (CF-1.8), VTK.

Every result of ``sfr`` is an :class:`sfr.Result` and lays itself out as a Dataset
(``result.to_dataset()``); the functions here are the thin, type-independent part.

**The Dataset** (see :class:`sfr.Result` and ``sfr._result.COORDINATES``):

- Coordinates with the same name and meaning everywhere: ``x``, ``y`` cell centres and
  ``x_face``, ``y_face`` cell faces; ``s`` the distance from the moving wall in every
  wall-driven shear result; ``depth`` below a free surface; ``r``, ``theta`` (polar
  grids), ``r``, ``z`` (axisymmetric); ``time``; ``component`` labels vector components
  (``"x"``, ``"y"``: ``ds["u"].sel(component="y")``).
- CF attributes on every variable: ``units``, ``long_name`` (and ``description``);
  ``axis`` on the spatial dimension coordinates (``X``/``Y``/``Z``; a polar grid's
  ``(r, theta)`` arrays are CF's ``(Y, X)``); ``positive`` on vertical ones; the face
  coordinates carry ``c_grid_axis_shift = -0.5`` (with ``axis``, how ``xgcm`` reads the
  MAC layout: ``n + 1`` faces around ``n`` centres, its "outer" position). No variable
  has a ``standard_name``: the CF table has none for quantities in grain diameters.
  Scalar diagnostics (residual, half-widths, slip ratio, ...) are 0-d variables, so that
  they become arrays over the parameters in :func:`sfr.sweep`.
- Global attributes: ``Conventions = "CF-1.8"``, ``preset``, every parameter under its
  own name (a parameter left unset, ``None``, is omitted), ``parameter_names`` (the
  names stored), ``sfr_version``, ``length_unit`` and ``velocity_unit`` (the scales, see
  below); string diagnostics (the solver used) and wall times (``timing_<stage>_s``).

**Units.** sfr computes in model units: lengths in grain diameters ``d``, stresses in ``f_g d``,
velocities divided by a velocity scale (each velocity's ``long_name`` says which: the
silo's is the mean exit speed of ``u*`` through the orifice, a shear flow's the wall
speed). UDUNITS, and pint, read the symbol ``"d"`` as the *day*, so a length is written
``units = "1"`` (it is a number of grain diameters) with the model unit in the
attribute ``sfr_units = "d"``; rates (``1/d``) and areas (``d2``) likewise. Every
``units`` string is one of ``"1"``, ``"rad"``, ``"degree"`` (``sfr._result.UNITS``):
all parse with UDUNITS, and ``pint-xarray``'s ``ds.pint.quantify()`` works on every
Dataset. Times are in model units (spot step times; d per velocity unit for residence
times), not CF times (those need a reference date), so they have no ``axis = "T"``.
:func:`load_netcdf` reads files of earlier versions of sfr (lengths ``units = "d"``)
into these attributes, and :mod:`sfr.data` reads both; it refuses a Dataset in metres
(``m``, ``m/s``) unless given the grain diameter and the velocity scale.

**Files:**

- :func:`save_netcdf` / :func:`load_netcdf`: NetCDF-4 (HDF5) files with the ``netCDF4``
  engine (``h5netcdf``, or ``scipy``'s NetCDF-3, when netCDF4 is not installed; the CF
  attributes are the same); the loaded Dataset is identical to the saved one (values,
  attributes, coordinates). On disk a string coordinate (``component``, a channel's
  ``edge``) is an auxiliary coordinate variable ``<dim>_label`` of characters on the same
  dimension (CF's labels; a string coordinate variable is not CF), marked
  ``sfr_labels_of = <dim>``; :func:`load_netcdf` turns it back into the coordinate.
  ``cfchecker`` reports no error and no warning on the file of any result. No pickle
  is used anywhere.
- :func:`to_vtk` writes the fields for ParaView: ``.vti`` (ImageData: uniform Cartesian
  grids), ``.vtr`` / ``.vts`` (rectilinear / structured grids: polar grids, revolved
  axisymmetric vessels) and ``.pvd`` (a time series of them), written here without a
  dependency; ``.vtu`` / ``.vtk`` unstructured grids with ``meshio``.
- A missing optional package (netCDF4 and the other engines, meshio) raises
  :class:`MissingDependencyError` (a ``ModuleNotFoundError``) whose one line says
  ``pip install "sfr[io]"``.
"""

from __future__ import annotations

import importlib
import math
import os
import struct
import zlib
from typing import TYPE_CHECKING, Any, Mapping
from xml.sax.saxutils import escape as xml_escape

import numpy as np

from ._result import Result

if TYPE_CHECKING:
    import xarray as xr

__all__ = ["to_dataset", "save_netcdf", "load_netcdf", "to_vtk", "parameters_from_dataset", "summary",
           "MissingDependencyError"]

ENGINE = "netcdf4"
#: NetCDF engines tried in order when writing: netCDF4 (NetCDF-4), h5netcdf (NetCDF-4
#: without the netCDF C library), scipy (NetCDF-3 64-bit offset: int64 stored as int32)
ENGINES: tuple[tuple[str, str, str], ...] = (("netcdf4", "netCDF4", "NETCDF4"), ("h5netcdf", "h5netcdf", "NETCDF4"),
                                             ("scipy", "scipy", "NETCDF3_64BIT"))
INSTALL_HINT = 'pip install "sfr[io]"'


class MissingDependencyError(ModuleNotFoundError):
    """An optional package of ``sfr.io`` (netCDF4, meshio) is not installed; the message
    says what to install (one line, naming ``pip install "sfr[io]"``).

    Examples
    --------
    >>> import sfr
    >>> issubclass(sfr.io.MissingDependencyError, ModuleNotFoundError)
    True
    """


def _require(module: str, what: str) -> Any:
    try:
        return importlib.import_module(module)
    except ImportError:
        raise MissingDependencyError(f"{what} needs the optional package {module}: {INSTALL_HINT}", name=module) from None


def _have(module: str) -> bool:
    try:
        importlib.import_module(module)
    except ImportError:
        return False
    return True


def _xr() -> Any:
    import xarray as xr  # a dependency of sfr

    return xr


def to_dataset(result: Any) -> xr.Dataset:
    """The result as an ``xarray.Dataset``: ``result.to_dataset()``.

    Parameters
    ----------
    result : sfr.Result
        Any result of ``sfr`` (what ``solve()``, ``run()``, ``drain()``,
        ``Domain.flow`` and ``Domain.transient`` return).

    Returns
    -------
    xarray.Dataset
        The fields, coordinates and parameters, with the CF attributes of the module
        docs.

    Raises
    ------
    TypeError
        If ``result`` is not a result of ``sfr``.

    Examples
    --------
    >>> import sfr
    >>> ds = sfr.io.to_dataset(sfr.Heap(depth=10).solve())
    >>> ds.attrs["Conventions"], ds["depth"].attrs["units"], ds["depth"].attrs["sfr_units"]
    ('CF-1.8', '1', 'd')
    """
    if isinstance(result, type) or not isinstance(result, Result):
        raise TypeError(f"cannot convert {type(result).__name__} to a Dataset: allowed a result of sfr (sfr.Result: "
                        "what solve(), run(), drain(), Domain.flow and Domain.transient return)")
    return result.to_dataset()


def _as_dataset(obj: Any) -> Any:
    xr = _xr()
    return obj if isinstance(obj, xr.Dataset) else to_dataset(obj)


def _path(path: Any) -> str:
    if not isinstance(path, (str, os.PathLike)):
        raise TypeError(f"path must be a str or os.PathLike, got {type(path).__name__}")
    p = os.fspath(path)
    if not isinstance(p, str) or not p:
        raise ValueError(f"invalid path = {p!r}: allowed a non-empty file name")
    return p


def save_netcdf(result_or_dataset: Any, path: str | os.PathLike[str]) -> xr.Dataset:
    """Writes a result or a Dataset to a CF-1.8 NetCDF file.

    The file is NetCDF-4 (HDF5) written by ``netCDF4``; without it by ``h5netcdf``
    (NetCDF-4 too), or else by ``scipy`` (NetCDF-3, 64-bit offsets: integers stored as
    32-bit). The string coordinates are written as label variables (module docs).

    Parameters
    ----------
    result_or_dataset : sfr.Result or xarray.Dataset
        A result (converted with :func:`to_dataset`) or a Dataset of one.
    path : str or os.PathLike
        The file (overwritten).

    Returns
    -------
    xarray.Dataset
        The Dataset written (:func:`load_netcdf` gives it back identical).

    Raises
    ------
    MissingDependencyError
        If none of netCDF4, h5netcdf and scipy is installed (the message names
        ``pip install "sfr[io]"``).

    Examples
    --------
    >>> import os, tempfile, sfr
    >>> path = os.path.join(tempfile.mkdtemp(), "heap.nc")
    >>> ds = sfr.io.save_netcdf(sfr.Heap(depth=10).solve(), path)
    >>> sfr.io.load_netcdf(path).identical(ds)
    True
    """
    ds = _as_dataset(result_or_dataset)
    p = _path(path)
    for engine, module, fmt in ENGINES:
        if _have(module):
            _file_layout(ds).to_netcdf(p, engine=engine, format=fmt)
            return ds
    raise MissingDependencyError(f"writing NetCDF needs the optional package netCDF4 (or h5netcdf, or scipy): {INSTALL_HINT}",
                                 name="netCDF4")


def load_netcdf(path: str | os.PathLike[str]) -> xr.Dataset:
    """Reads a file written by :func:`save_netcdf` fully into memory (the file is closed
    on return).

    Parameters
    ----------
    path : str or os.PathLike
        A NetCDF file of sfr (of this version, or of an earlier one: lengths with
        ``units = "d"`` are read as ``units = "1"``, ``sfr_units = "d"``).

    Returns
    -------
    xarray.Dataset
        The Dataset saved, identical (the label variables back as the string
        coordinates, e.g. ``component``).

    Raises
    ------
    ValueError
        If there is no such file or no installed engine can read it.
    MissingDependencyError
        If no NetCDF engine is installed.

    Examples
    --------
    >>> import os, tempfile, sfr
    >>> path = os.path.join(tempfile.mkdtemp(), "silo.nc")
    >>> ds = sfr.io.save_netcdf(sfr.Silo(width=8, height=8, cell=1.0).solve(), path)
    >>> back = sfr.io.load_netcdf(path)
    >>> back.identical(ds), back["u"].sel(component="y").dims
    (True, ('y', 'x'))
    """
    xr = _xr()
    p = _path(path)
    if not os.path.isfile(p):
        raise ValueError(f"invalid path = {p!r}: no such file")
    engines = [e for e, m, _ in ENGINES if _have(m)]
    if not engines:
        raise MissingDependencyError(f"reading NetCDF needs the optional package netCDF4 (or h5netcdf, or scipy): {INSTALL_HINT}",
                                     name="netCDF4")
    errors = []
    for engine in engines:
        try:
            return _memory_layout(xr.load_dataset(p, engine=engine))
        except (OSError, ValueError, TypeError) as e:  # an engine reports a file it cannot read this way
            errors.append(f"{engine}: {e}")
    raise ValueError(f"invalid path = {p!r}: not a readable NetCDF file ({'; '.join(errors)})") from None


#: the attribute that marks a file's label variable ``<dim>_label``: it holds the labels
#: of the dimension ``<dim>`` (the in-memory string coordinate, e.g. ``component``)
_LABELS_OF = "sfr_labels_of"


def _file_layout(ds: Any) -> Any:
    """The Dataset as written: a string-valued dimension coordinate (``component``:
    ``"x"``, ``"y"``; ``edge``) becomes the auxiliary coordinate ``<dim>_label`` on the
    same dimension (CF's labels, section 6.1; a string coordinate variable is not CF),
    marked ``sfr_labels_of = <dim>``; :func:`_memory_layout` undoes it."""
    out = ds
    for name, c in ds.coords.items():
        if c.dims == (name,) and c.dtype.kind in "OUS":
            attrs = dict(c.attrs, **{_LABELS_OF: str(name)})
            out = out.drop_vars(name).assign_coords({f"{name}_label": (c.dims, c.values, attrs)})
            out[f"{name}_label"].encoding["dtype"] = "S1"  # a char array: CF-1.8 checkers refuse NetCDF-4 strings
    return out


def _memory_layout(ds: Any) -> Any:
    """The Dataset read from a file as sfr builds it: the label variables of
    :func:`_file_layout` back as the string coordinates they were; a file of an earlier
    sfr (lengths with ``units = "d"``, rates ``"1/d"``, areas ``"d2"``) read in the model
    units of today (``units = "1"``, ``sfr_units``)."""
    from ._result import MODEL_UNITS, cf_attrs

    for name in list(ds.variables):
        v = ds.variables[name]
        if v.attrs.get("units") in MODEL_UNITS:
            v.attrs = cf_attrs(v.attrs, str(name))
    for name in [k for k, c in ds.coords.items() if _LABELS_OF in c.attrs]:
        c = ds[name]
        dim = str(c.attrs[_LABELS_OF])
        if c.dims != (dim,) or dim in ds.coords:
            continue
        attrs = {k: v for k, v in c.attrs.items() if k != _LABELS_OF}
        values = np.asarray(c.values).astype(str)
        ds = ds.drop_vars(name).assign_coords({dim: (c.dims, values, attrs)})
    return ds


def parameters_from_dataset(ds: Any) -> tuple[str, dict[str, Any]]:
    """The preset and parameters stored in a Dataset's global attributes, e.g. to re-run
    it: ``sfr._presets.make(*parameters_from_dataset(ds))``.

    Parameters
    ----------
    ds : xarray.Dataset
        A Dataset written by :func:`to_dataset` (or read by :func:`load_netcdf`).

    Returns
    -------
    tuple of (str, dict)
        The preset's name and its parameters (name -> value).

    Raises
    ------
    ValueError
        Naming what is missing when it is not such a Dataset.

    Examples
    --------
    >>> import sfr
    >>> sfr.io.parameters_from_dataset(sfr.Heap(depth=10).solve().to_dataset())[0]
    'heap'
    """
    attrs = getattr(ds, "attrs", None)
    if not isinstance(attrs, Mapping):
        raise ValueError(f"invalid Dataset: got {type(ds).__name__}, allowed an xarray.Dataset written by sfr.io.to_dataset")
    missing = [k for k in ("preset", "parameter_names") if k not in attrs]
    if missing:
        raise ValueError(f"the Dataset has no sfr preset attributes: missing {', '.join(missing)} "
                         "(allowed a Dataset written by sfr.io.to_dataset)")
    names = str(attrs["parameter_names"]).split()
    absent = [n for n in names if n not in attrs]
    if absent:
        raise ValueError(f"the Dataset lacks the parameter attribute(s) {', '.join(absent)} listed in parameter_names")
    out = {}
    for n in names:
        v = attrs[n]
        if isinstance(v, np.generic):
            v = v.item()
        elif isinstance(v, np.ndarray):
            v = tuple(v.tolist())
        out[n] = v
    return str(attrs["preset"]), out


# ------------------------------------------------------------------------------ VTK
_MESHIO = (".vtu", ".vtk")


def _grid_kind(ds: Any) -> str:
    """What the Dataset lies on: ``"cartesian"`` (y, x), ``"polar"`` (r, theta),
    ``"tracks"`` (tracer trajectories), ``"points"`` (tracers' starting points, a
    comparison of the drains), or ``"profile"`` (1D: s, depth or theta)."""
    if "y" in ds.dims and "x" in ds.dims:
        return "cartesian"
    if "r" in ds.dims and "theta" in ds.dims:
        return "polar"
    if "tracer" in ds.dims and "positions" in ds.data_vars:
        return "tracks"
    if "tracer" in ds.dims and "start_xy" in ds.data_vars:
        return "points"
    if "node" in ds.dims and "triangles" in ds.data_vars:
        return "mesh"
    if "path_xy" in ds.data_vars:
        return "streamlines"
    if any(d in ds.dims for d in _PROFILE_DIMS):
        return "profile"
    raise TypeError("the Dataset has neither (y, x) nor (r, theta) fields, tracers, nor a 1D profile coordinate "
                    "(s, depth, theta or separation)")


#: the coordinates of a 1D profile (``theta`` without ``r``: an angular profile)
_PROFILE_DIMS = ("s", "depth", "theta", "separation")


_EXTENSIONS = {"cartesian": (".vti", ".vtr", ".vts", ".pvd") + _MESHIO, "polar": (".vts", ".pvd") + _MESHIO,
               "profile": (".vtr",) + _MESHIO, "tracks": _MESHIO, "points": _MESHIO, "mesh": _MESHIO,
               "streamlines": _MESHIO}


def _vtk_path(path: Any, kind: str) -> tuple[str, str]:
    p = _path(path)
    allowed = _EXTENSIONS[kind]
    if os.path.isdir(p) or p.endswith(("/", os.sep)):
        raise ValueError(f"invalid path = {p!r}: a directory; allowed a file name ending in {', '.join(allowed)}")
    ext = os.path.splitext(p)[1].lower()
    if ext not in allowed:
        raise ValueError(f"invalid path = {p!r}: unknown VTK extension {ext or '(none)'!r} for this {kind} result; "
                         f"allowed {', '.join(allowed)}")
    return p, ext


def _cell_fields(ds: Any, dims: tuple[str, str]) -> dict[str, np.ndarray]:
    """Cell data of a 2D Dataset in VTK order (first of ``dims`` slowest): scalars on
    ``dims`` and vectors on ``("component", *dims)`` padded to 3 components; fields over
    snapshots ``("time_snapshot", *dims)`` as one array per snapshot."""
    out: dict[str, np.ndarray] = {}
    for name, v in ds.data_vars.items():
        a = np.asarray(v.values)
        if a.dtype.kind not in "fiub":
            continue
        a = a.astype(np.float64)
        if v.dims == dims:
            out[str(name)] = a.ravel()
        elif v.dims == ("component", *dims):
            out[str(name)] = np.column_stack([a[0].ravel(), a[1].ravel(), np.zeros(a[0].size)])
        elif v.dims == ("time_snapshot", *dims):
            for k in range(a.shape[0]):
                out[f"{name}_{k:04d}"] = a[k].ravel()
    return out


def _corner_points(ds: Any, kind: str) -> tuple[np.ndarray, int, int]:
    """Cell-corner points ``(n1 + 1) (n0 + 1) x 3`` (first grid index slowest) and the
    cell counts ``(n0, n1)`` along the slow and fast grid directions."""
    if kind == "cartesian":
        a, b = np.asarray(ds["y_face"].values, dtype=np.float64), np.asarray(ds["x_face"].values, dtype=np.float64)
        B, A = np.meshgrid(b, a)
        X, Y = B, A
    else:
        a, b = np.asarray(ds["r_face"].values, dtype=np.float64), np.asarray(ds["theta_face"].values, dtype=np.float64)
        T, R = np.meshgrid(b, a)
        X, Y = R * np.cos(T), R * np.sin(T)
    pts = np.column_stack([X.ravel(), Y.ravel(), np.zeros(X.size)])
    return pts, len(a) - 1, len(b) - 1


def _meshio_mesh(meshio: Any, ds: Any, kind: str) -> Any:
    if kind in ("cartesian", "polar"):
        pts, n0, n1 = _corner_points(ds, kind)
        j, i = np.meshgrid(np.arange(n0), np.arange(n1), indexing="ij")
        c0 = (j * (n1 + 1) + i).ravel()
        quads = np.column_stack([c0, c0 + 1, c0 + n1 + 2, c0 + n1 + 1]).astype(np.int64)
        dims = ("y", "x") if kind == "cartesian" else ("r", "theta")
        cdata = {k: [v] for k, v in _cell_fields(ds, dims).items()}
        return meshio.Mesh(pts, [("quad", quads)], cell_data=cdata)
    if kind == "tracks":
        pos = np.asarray(ds["positions"].values, dtype=np.float64)  # time, tracer, component
        nf, nt = pos.shape[:2]
        pts = np.column_stack([pos.reshape(-1, 2), np.zeros(nf * nt)])
        k = np.arange((nf - 1) * nt)
        lines = np.column_stack([k, k + nt]).astype(np.int64)
        pdata = {"time": np.repeat(np.asarray(ds["time"].values, dtype=np.float64), nt),
                 "tracer": np.tile(np.arange(nt, dtype=np.float64), nf)}
        cells = [("line", lines)] if len(lines) else [("vertex", np.arange(nt, dtype=np.int64)[:, None])]
        return meshio.Mesh(pts, cells, point_data=pdata)
    if kind == "points":  # one vertex per tracer at its start, its per-tracer variables as point data
        xy = np.asarray(ds["start_xy"].values, dtype=np.float64)
        pts = np.column_stack([xy, np.zeros(len(xy))])
        pdata = {str(k): np.asarray(v.values, dtype=np.float64) for k, v in ds.data_vars.items() if v.dims == ("tracer",)}
        return meshio.Mesh(pts, [("vertex", np.arange(len(xy), dtype=np.int64)[:, None])], point_data=pdata)
    if kind == "streamlines":  # residence times: one polyline per streamline (ragged path_xy)
        xy = np.asarray(ds["path_xy"].values, dtype=np.float64).reshape(-1, 2)
        counts = np.asarray(ds["path_count"].values, dtype=np.int64)
        start = np.concatenate([[0], np.cumsum(counts)[:-1]])
        pts = np.column_stack([xy, np.zeros(len(xy))])
        segs = [np.column_stack([np.arange(a, a + c - 1), np.arange(a + 1, a + c)]) for a, c in zip(start, counts) if c > 1]
        lines = np.concatenate(segs).astype(np.int64) if segs else np.zeros((0, 2), dtype=np.int64)
        line = np.repeat(np.arange(len(counts), dtype=np.float64), counts)
        pdata = {"streamline": line, "travel_time": np.repeat(np.asarray(ds["travel_time"].values, dtype=np.float64), counts)}
        cells = [("line", lines)] if len(lines) else [("vertex", np.arange(len(xy), dtype=np.int64)[:, None])]
        return meshio.Mesh(pts, cells, point_data=pdata)
    if kind == "mesh":
        pts = np.column_stack([ds["x_node"].values, ds["y_node"].values, np.zeros(ds.sizes["node"])]).astype(np.float64)
        pdata = {str(k): np.asarray(v.values, dtype=np.float64) for k, v in ds.data_vars.items() if v.dims == ("node",)}
        return meshio.Mesh(pts, [("triangle", np.asarray(ds["triangles"].values, dtype=np.int64))], point_data=pdata)
    dim = next(d for d in _PROFILE_DIMS if d in ds.dims)
    s = np.asarray(ds[dim].values, dtype=np.float64)
    pts = np.column_stack([s, np.zeros_like(s), np.zeros_like(s)])
    lines = np.column_stack([np.arange(len(s) - 1), np.arange(1, len(s))]).astype(np.int64)
    pdata = {str(k): np.asarray(v.values, dtype=np.float64) for k, v in ds.data_vars.items() if v.dims == (dim,)}
    return meshio.Mesh(pts, [("line", lines)], point_data=pdata)


def _write_xml_grid(path: str, ext: str, ds: Any, kind: str, fields: dict[str, np.ndarray] | None = None) -> None:
    """VTK XML ``RectilinearGrid`` (``.vtr``) or ``StructuredGrid`` (``.vts``): Float64
    arrays appended zlib-compressed (:func:`_write_appended`)."""
    if kind == "profile":
        dim = next(d for d in _PROFILE_DIMS if d in ds.dims)
        s = np.asarray(ds[dim].values, dtype=np.float64)
        ext_str = f"0 {len(s) - 1} 0 0 0 0"
        data = {str(k): np.asarray(v.values, dtype=np.float64) for k, v in ds.data_vars.items() if v.dims == (dim,)}
        coords = (s, np.zeros(1), np.zeros(1))
        section = "PointData"
    else:
        dims = ("y", "x") if kind == "cartesian" else ("r", "theta")
        pts, n0, n1 = _corner_points(ds, kind)
        ext_str = f"0 {n1} 0 {n0} 0 0"
        data = _cell_fields(ds, dims) if fields is None else fields
        # a polar grid is structured: points, no coordinates
        coords = (np.asarray(ds["x_face"].values, dtype=np.float64), np.asarray(ds["y_face"].values, dtype=np.float64),
                  np.zeros(1)) if kind == "cartesian" else (np.zeros(1), np.zeros(1), np.zeros(1))
        section = "CellData"
    grid = "RectilinearGrid" if ext == ".vtr" else "StructuredGrid"
    sections: dict[str, dict[str, np.ndarray]] = {section: dict(data)}
    if grid == "RectilinearGrid":
        sections["Coordinates"] = dict(zip(("x", "y", "z"), coords))
    else:
        if kind == "profile":
            pts = np.column_stack([coords[0], np.zeros_like(coords[0]), np.zeros_like(coords[0])])
        sections["Points"] = {"Points": pts}
    _write_appended(path, grid, [f'<{grid} WholeExtent="{ext_str}">', f'<Piece Extent="{ext_str}">'], sections,
                    ["</Piece>", f"</{grid}>"])


def _uniform_spacing(faces: np.ndarray) -> float | None:
    """The cell size of equally spaced faces, or ``None``."""
    h = np.diff(faces)
    return float(h.mean()) if len(h) and np.allclose(h, h[0], rtol=1e-9, atol=1e-12 * max(1.0, abs(h[0]))) else None


def _write_image(path: str, ds: Any, fields: dict[str, np.ndarray] | None = None) -> None:
    """VTK XML ``ImageData`` (``.vti``) of a uniform Cartesian grid: origin and spacing
    of the cell faces, cell data (``fields``, default every cell field of ``ds``) as
    Float64 arrays appended by :func:`_write_appended`. ``ValueError`` if the grid is not
    uniform (a ``.vtr`` holds it)."""
    xf = np.asarray(ds["x_face"].values, dtype=np.float64)
    yf = np.asarray(ds["y_face"].values, dtype=np.float64)
    dx, dy = _uniform_spacing(xf), _uniform_spacing(yf)
    if dx is None or dy is None:
        raise ValueError(f"invalid path = {path!r}: the grid is not uniform, an ImageData (.vti) cannot hold it; "
                         "allowed .vtr (rectilinear) or .vts")
    nx, ny = len(xf) - 1, len(yf) - 1
    data = _cell_fields(ds, ("y", "x")) if fields is None else fields
    ext = f"0 {nx} 0 {ny} 0 0"
    head = [f'<ImageData WholeExtent="{ext}" Origin="{float(xf[0])!r} {float(yf[0])!r} 0" Spacing="{dx!r} {dy!r} 1">',
            f'<Piece Extent="{ext}">']
    _write_appended(path, "ImageData", head, {"CellData": data}, ["</Piece>", "</ImageData>"])


def _write_appended(path: str, grid: str, head: list[str], sections: Mapping[str, Mapping[str, np.ndarray]],
                    tail: list[str]) -> None:
    """A VTK XML file whose arrays are appended raw after the XML (``<AppendedData
    encoding="raw">``), zlib-compressed in VTK's blocks (``vtkZLibDataCompressor``: a
    UInt64 header of the block count, block size, last block's size and the compressed
    sizes, then the blocks): ``head`` opens the grid and its piece, ``sections`` (e.g.
    ``CellData``) list the arrays, ``tail`` closes the piece and the grid."""
    blocks: list[bytes] = []
    offset = 0
    xml = ['<?xml version="1.0"?>',
           f'<VTKFile type="{grid}" version="1.0" byte_order="LittleEndian" header_type="UInt64" '
           'compressor="vtkZLibDataCompressor">', *head]
    for tag, arrays in sections.items():
        xml.append(f"<{tag}>")
        for name, a in arrays.items():
            ncomp = 1 if a.ndim == 1 else a.shape[1]
            xml.append(f'<DataArray type="Float64" Name="{xml_escape(name, {chr(34): "&quot;"})}" '
                       f'NumberOfComponents="{ncomp}" format="appended" offset="{offset}"/>')
            blocks.append(_zlib_blocks(np.ascontiguousarray(a, dtype="<f8").tobytes()))
            offset += len(blocks[-1])
        xml.append(f"</{tag}>")
    xml += tail + ['<AppendedData encoding="raw">']
    with open(path, "wb") as f:
        f.write(("\n".join(xml) + "\n_").encode("ascii"))
        for b in blocks:
            f.write(b)
        f.write(b"\n</AppendedData>\n</VTKFile>\n")


_BLOCK = 1 << 15  # VTK's default block size (bytes, uncompressed)


def _zlib_blocks(raw: bytes) -> bytes:
    """``raw`` as a VTK compressed data block: the UInt64 header ``[n, block size, size
    of the last block, compressed size of each block]`` and the zlib-compressed blocks."""
    parts = [zlib.compress(raw[i:i + _BLOCK], 6) for i in range(0, len(raw), _BLOCK)] or [zlib.compress(b"", 6)]
    last = len(raw) - _BLOCK * (len(parts) - 1) if raw else 0
    return struct.pack(f"<{3 + len(parts)}Q", len(parts), _BLOCK, last, *map(len, parts)) + b"".join(parts)


def _snapshots(ds: Any, dims: tuple[str, str]) -> tuple[np.ndarray, list[dict[str, np.ndarray]]]:
    """The time steps of a Dataset for a ``.pvd`` series: the times of ``time_snapshot``
    and, per snapshot, its cell fields (the snapshot's slice of every field over
    ``time_snapshot``, under the field's own name, and every steady field); a Dataset
    without snapshots is one step at time 0."""
    steady = _cell_fields(ds.drop_dims("time_snapshot") if "time_snapshot" in ds.dims else ds, dims)
    if "time_snapshot" not in ds.dims:
        return np.zeros(1), [steady]
    times = np.asarray(ds["time_snapshot"].values, dtype=np.float64)
    steps = []
    for k in range(len(times)):
        fields = dict(steady)
        fields.update(_cell_fields(ds.isel(time_snapshot=k), dims))
        steps.append(fields)
    return times, steps


def _write_pvd(path: str, ds: Any, kind: str) -> list[str]:
    """A ``.pvd`` time series: one ``.vti`` (uniform Cartesian grid; ``.vtr`` if not
    uniform) or ``.vts`` (polar grid) per time step beside it, named ``<stem>_<k>``, and
    the ``.pvd`` index of their times. Returns the files written, the index last."""
    dims = ("y", "x") if kind == "cartesian" else ("r", "theta")
    times, steps = _snapshots(ds, dims)
    stem = os.path.splitext(path)[0]
    uniform = kind == "cartesian" and _uniform_spacing(np.asarray(ds["x_face"].values)) is not None \
        and _uniform_spacing(np.asarray(ds["y_face"].values)) is not None
    ext = ".vti" if uniform else (".vtr" if kind == "cartesian" else ".vts")
    files = []
    for k, fields in enumerate(steps):
        f = f"{stem}_{k:04d}{ext}"
        if ext == ".vti":
            _write_image(f, ds, fields)
        else:
            _write_xml_grid(f, ext, ds, kind, fields)
        files.append(f)
    entries = [f'<DataSet timestep="{t!r}" group="" part="0" file="{xml_escape(os.path.basename(f), {chr(34): "&quot;"})}"/>'
               for t, f in zip(times.tolist(), files)]
    out = ['<?xml version="1.0"?>',
           '<VTKFile type="Collection" version="1.0" byte_order="LittleEndian" header_type="UInt64">',
           "<Collection>", *entries, "</Collection>", "</VTKFile>", ""]
    with open(path, "w", encoding="utf-8") as fh:
        fh.write("\n".join(out))
    return files + [path]


def _axisymmetric_dims(ds: Any) -> tuple[str, str] | None:
    """``(z, r)`` dimension names of an axisymmetric meridional Dataset, or ``None``."""
    if ds.attrs.get("frame") != "axisymmetric":
        return None
    for dims in (("z", "r"), ("y", "x")):
        if all(d in ds.dims for d in dims):
            return dims
    return None


def _write_revolved(path: str, ds: Any, dims: tuple[str, str], n_theta: int) -> None:
    """The meridional fields of an axisymmetric Dataset revolved about the axis: a VTK XML
    ``StructuredGrid`` of ``n_theta x nr x nz`` hexahedra (degenerate into wedges at
    ``r = 0``), points ``(r cos theta, r sin theta, z)``, cell data of the meridional cell
    (scalars repeated around; a vector ``(v_r, v_z)`` becomes ``(v_r cos theta, v_r sin
    theta, v_z)`` at the cell's mid-angle)."""
    zd, rd = dims
    z_face = np.asarray(ds[f"{zd}_face"].values, dtype=np.float64)
    r_face = np.asarray(ds[f"{rd}_face"].values, dtype=np.float64)
    nz, nr = len(z_face) - 1, len(r_face) - 1
    theta = np.linspace(0.0, 2.0 * np.pi, n_theta + 1)
    # point order: theta fastest, then r, then z (VTK's i, j, k)
    Z, R, T = np.meshgrid(z_face, r_face, theta, indexing="ij")
    pts = np.column_stack([(R * np.cos(T)).ravel(), (R * np.sin(T)).ravel(), Z.ravel()])
    tc = 0.5 * (theta[:-1] + theta[1:])
    cos, sin = np.cos(tc), np.sin(tc)
    data: dict[str, np.ndarray] = {}
    for name, a in _cell_fields(ds, dims).items():  # the meridional cells' data, z slowest
        if a.ndim == 1:
            data[name] = np.repeat(a.reshape(nz, nr, 1), n_theta, axis=2).ravel()
        else:
            vr, vz = a[:, 0].reshape(nz, nr, 1), a[:, 1].reshape(nz, nr, 1)
            data[name] = np.column_stack([(vr * cos).ravel(), (vr * sin).ravel(), np.repeat(vz, n_theta, axis=2).ravel()])
    ext_str = f"0 {n_theta} 0 {nr} 0 {nz}"
    _write_appended(path, "StructuredGrid", [f'<StructuredGrid WholeExtent="{ext_str}">', f'<Piece Extent="{ext_str}">'],
                    {"CellData": data, "Points": {"Points": pts}}, ["</Piece>", "</StructuredGrid>"])


def to_vtk(result: Any, path: str | os.PathLike[str], revolve: int | None = None) -> Any:
    """Writes the fields of a result to a VTK file for ParaView, the format from the
    extension of ``path``.

    - ``.vti`` (XML ImageData, zlib-compressed appended data): uniform Cartesian grids
      (cell data; origin and spacing of the cell faces);
    - ``.vtr`` (XML rectilinear grid): Cartesian grids (the grid is the cell faces) and
      1D profiles (point data along ``x``);
    - ``.vts`` (XML structured grid): Cartesian and polar grids (the polar grid's cell
      corners at ``(r cos theta, r sin theta)``);
    - ``.pvd`` (a ParaView time series): one ``.vti`` (``.vtr`` if the grid is not
      uniform) or ``.vts`` (polar) per snapshot of a transient (``<stem>_0000.vti``, ...
      beside the ``.pvd``; a field over snapshots under its own name in each), one step
      at time 0 for a steady result;
    - ``.vtu`` / ``.vtk`` (unstructured, XML / legacy, through ``meshio``): every result;
      grids as quad cells with cell data, 1D profiles as a polyline along ``x`` with
      point data, Monte Carlo tracers as trajectories (point data ``time``, ``tracer``),
      residence-time streamlines as polylines (point data ``streamline``,
      ``travel_time``).

    Vector fields ``(component, ...)`` become 3-component arrays (``z = 0``); in one
    file, fields over snapshots become one array per snapshot (``rho_0000``, ...).
    Face-centred fields live on other grids and are left out (they are in the NetCDF
    file). An axisymmetric result (a cylindrical silo, a conical hopper) is written as
    its meridional ``(r, z)`` plane, or, with ``revolve``, revolved about the axis: a 3D
    structured grid ParaView shows as the vessel, vectors in Cartesian components.

    Parameters
    ----------
    result : sfr.Result or xarray.Dataset
        A result, or a Dataset from :func:`to_dataset`.
    path : str or os.PathLike
        The file (overwritten); its extension picks the format.
    revolve : int, optional
        Azimuthal sectors (an integer in [3, 4096]) of an axisymmetric result's
        revolved ``.vts``; ``None`` (default) writes the plane.

    Returns
    -------
    str or meshio.Mesh
        The path for the formats written by sfr (``.vti``, ``.vtr``, ``.vts``,
        ``.pvd``), the ``meshio.Mesh`` written for ``.vtu`` / ``.vtk``.

    Raises
    ------
    ValueError
        For an extension this result's grid has no format for, a directory, a ``.vti``
        of a grid that is not uniform, or an invalid ``revolve``.
    MissingDependencyError
        For ``.vtu`` / ``.vtk`` without meshio.

    Examples
    --------
    >>> import os, tempfile, sfr
    >>> res = sfr.Silo(width=8, height=8, cell=1.0).solve()
    >>> out = tempfile.mkdtemp()
    >>> os.path.basename(sfr.io.to_vtk(res, os.path.join(out, "silo.vti")))
    'silo.vti'
    >>> _ = sfr.io.to_vtk(res, os.path.join(out, "silo.pvd"))
    >>> sorted(os.listdir(out))
    ['silo.pvd', 'silo.vti', 'silo_0000.vti']
    """
    ds = _as_dataset(result)
    kind = "meridional" if _axisymmetric_dims(ds) == ("z", "r") else _grid_kind(ds)
    if revolve is not None:
        dims = _axisymmetric_dims(ds)
        if dims is None:
            raise ValueError("invalid revolve: this result is not axisymmetric; allowed None (write the plane)")
        if isinstance(revolve, bool) or not isinstance(revolve, (int, np.integer)) or not 3 <= int(revolve) <= 4096:
            raise ValueError(f"invalid revolve = {revolve!r}: allowed an integer in [3, 4096] (azimuthal sectors)")
        p = _path(path)
        if os.path.splitext(p)[1].lower() != ".vts":
            raise ValueError(f"invalid path = {p!r}: a revolved grid is written as .vts; allowed a name ending in .vts")
        _write_revolved(p, ds, dims, int(revolve))
        return p
    if _axisymmetric_dims(ds) == ("z", "r"):  # the meridional plane: x = r, y = z
        ds = ds.rename({"r": "x", "z": "y", "r_face": "x_face", "z_face": "y_face"})
        kind = "cartesian"
    p, ext = _vtk_path(path, kind)
    if ext == ".vti":
        _write_image(p, ds)
        return p
    if ext == ".pvd":
        _write_pvd(p, ds, kind)
        return p
    if ext in (".vtr", ".vts"):
        _write_xml_grid(p, ext, ds, kind)
        return p
    meshio = _require("meshio", "writing VTK .vtu/.vtk files")
    mesh = _meshio_mesh(meshio, ds, kind)
    meshio.write(p, mesh, file_format="vtu" if ext == ".vtu" else "vtk")
    return mesh


def summary(ds: Any) -> dict[str, Any]:
    """A JSON-ready summary of a Dataset (or a result).

    Parameters
    ----------
    ds : xarray.Dataset or sfr.Result
        A Dataset of sfr, or a result (converted with :func:`to_dataset`).

    Returns
    -------
    dict
        ``preset``, ``parameters``, ``sizes``, ``values`` (the scalar variables),
        their ``units`` (a length's model unit, ``d``, where it has one) and
        ``sfr_version``.

    Examples
    --------
    >>> import sfr
    >>> s = sfr.io.summary(sfr.Heap(depth=10).solve())
    >>> s["preset"], s["units"]["decay_length"]
    ('heap', 'd')
    """
    ds = _as_dataset(ds)
    preset, params = parameters_from_dataset(ds)
    scalars = {}
    for k, v in ds.data_vars.items():
        if v.ndim == 0:
            x = v.values.item()
            scalars[str(k)] = x if not isinstance(x, float) or math.isfinite(x) else str(x)
    return {"preset": preset, "parameters": _jsonable(params), "sizes": {str(k): int(n) for k, n in ds.sizes.items()},
            "values": scalars, "units": {str(k): ds[k].attrs.get("sfr_units", ds[k].attrs.get("units", "")) for k in scalars},
            "sfr_version": str(ds.attrs.get("sfr_version", ""))}


def _jsonable(v: Any) -> Any:
    if isinstance(v, dict):
        return {str(k): _jsonable(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [_jsonable(x) for x in v]
    if isinstance(v, np.generic):
        return v.item()
    if isinstance(v, float) and not math.isfinite(v):
        return str(v)
    return v
