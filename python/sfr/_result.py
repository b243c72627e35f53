"""One interface for every result of ``sfr``: :class:`Result`.

A result class implements :meth:`Result.to_dataset` (its fields as an
``xarray.Dataset`` laid out by the helpers of this module); NetCDF and VTK files, the
JSON summary, the one-line ``repr`` and the default figure are written once here, in
terms of that Dataset. The coordinate names and their attributes are fixed for the
whole package in :data:`COORDINATES`.
"""

from __future__ import annotations

import abc
import dataclasses
import html
import os
from typing import TYPE_CHECKING, Any, Mapping

import numpy as np

if TYPE_CHECKING:
    import xarray as xr

__all__ = ["Result", "COORDINATES", "UNITS", "MODEL_UNITS"]

#: coordinate name -> (units, long_name, CF axis or None), the units in sfr's model units
#: (:data:`MODEL_UNITS`: ``"d"`` grain diameters; written as described there). The same
#: name means the same quantity in every result: ``s`` is always the distance from the
#: moving wall (d), ``r`` always a radius, ``x``/``y`` always cell centres. Polar grids
#: are ``(r, theta)`` arrays, so ``r`` has axis ``Y`` and ``theta`` axis ``X`` (CF's
#: order of dimensions, ``Y`` before ``X``). Times are in model units (spot step times,
#: d per velocity unit), not CF times (which need a reference date), so have no axis;
#: ``s`` runs along the wall's normal, whichever way that points (and is a second profile
#: beside the grids of the 2D shear flows, whose x/y or r/theta are the axes), so has none.
COORDINATES: dict[str, tuple[str, str, str | None]] = {
    "x": ("d", "x position of the cell centres", "X"),
    "y": ("d", "y position of the cell centres (up)", "Y"),
    "x_face": ("d", "x position of the vertical cell faces", "X"),
    "y_face": ("d", "y position of the horizontal cell faces", "Y"),
    "s": ("d", "distance from the moving wall", None),
    "depth": ("d", "depth below the free surface or the plate", "Z"),
    "r": ("d", "radius", "Y"),
    "r_face": ("d", "radius of the cell faces", "Y"),
    "z": ("d", "height above the floor on the axis of symmetry (up)", "Z"),
    "z_face": ("d", "height of the horizontal cell faces (axisymmetric)", "Z"),
    "theta": ("rad", "polar angle of the cell centres", "X"),
    "theta_face": ("rad", "polar angle of the cell faces", "X"),
    "time": ("1", "time in spot step times", None),
    "time_snapshot": ("1", "time of the snapshots in spot step times", None),
    "component": ("1", "vector component", None),
    "tracer": ("1", "tracer index", None),
    "run": ("1", "index of an independent Monte Carlo run", None),
    "separation": ("d", "distance between two tracers", "X"),
    "spot": ("1", "spot index (ragged: spot_count per time)", None),
    "node": ("1", "node index of a characteristic mesh", None),
    "streamline": ("1", "streamline index", None),
    "time_bin": ("1", "centre of a residence-time bin, in d per velocity unit", None),
    "x_node": ("d", "x position of the mesh nodes", None),
    "family": ("1", "characteristic family", None),
    "edge": ("1", "edge of a channel", None),
    "y_node": ("d", "y position of the mesh nodes (up)", None),
    "phi": ("degree", "internal friction angle", None),
    "phi_w": ("degree", "wall friction angle", None),
    "cell": ("d", "grid cell size of the flow runs", None),
}

#: sfr's model units that UDUNITS has no name for -> what they measure. UDUNITS (and
#: pint) read ``"d"`` as the *day*, so a variable in these units is written with
#: ``units = "1"`` (a number: the model is scaled) and the model unit in the attribute
#: ``sfr_units`` (``"d"``, ``"1/d"``, ``"d2"``, ...); the global attributes ``length_unit``
#: and ``velocity_unit`` state the scales. The builders of the package pass these
#: shorthands to :func:`var` and :func:`coord`; :func:`dataset` writes them this way.
MODEL_UNITS: dict[str, str] = {
    "d": "a length in grain diameters d",
    "1/d": "a rate: velocity scale per grain diameter",
    "d2": "an area: squared grain diameters",
    "f_g d": "a stress: the weight density f_g times d (a load parameter of a sweep)",
    "surface speed": "a velocity in units of the surface speed (a parameter of a sweep)",
}

#: the ``units`` strings of every variable of a Dataset of sfr; all parse with UDUNITS
#: and pint: ``"1"`` dimensionless (normalised quantities say their scale in
#: ``long_name``; lengths, rates and areas in grain diameters say it in ``sfr_units``),
#: ``"rad"`` angles, ``"degree"`` parameters.
UNITS = ("1", "rad", "degree")

#: the global attributes that state the scales of the model units
SCALE_ATTRS: dict[str, str] = {
    "length_unit": "the grain diameter d: variables with sfr_units d, 1/d, d2 are lengths, rates, areas in grain "
                   "diameters (their units attribute is 1)",
    "velocity_unit": "the velocity scale of the result (the mean exit speed of u* through the orifice for the silos, "
                     "the boundary speed for the shear flows), stated in each velocity's long_name",
}


def cf_attrs(attrs: Mapping[str, Any], name: str = "") -> dict[str, Any]:
    """The CF attributes of a variable: ``units`` a UDUNITS string (a model unit of
    :data:`MODEL_UNITS` becomes ``"1"`` with ``sfr_units``), ``long_name`` always (the
    ``description``, or ``name``, where it is missing). Idempotent."""
    out = dict(attrs)
    units = out.get("units")
    if isinstance(units, str) and units in MODEL_UNITS:
        out["units"] = "1"
        out["sfr_units"] = units
    if not out.get("long_name"):
        out["long_name"] = str(out.get("description") or name)
    return out


def _xr() -> Any:
    import xarray as xr  # a dependency of sfr

    return xr


def var(dims: tuple[str, ...], value: Any, units: str, description: str) -> Any:
    """A data variable with CF attributes (``units``, ``long_name``) and ``description``."""
    arr = np.asarray(value)
    if arr.dtype == np.bool_:
        arr = arr.astype(np.int8)
    return _xr().Variable(dims, arr, attrs={"units": units, "long_name": description, "description": description})


def coord(name: str, value: Any, dims: tuple[str, ...] | None = None, description: str | None = None) -> Any:
    """A coordinate variable named by the convention of :data:`COORDINATES`; ``axis`` is
    set on dimension coordinates. ``description`` adds what it is in this result."""
    units, long_name, axis = COORDINATES[name]
    dims = (name,) if dims is None else dims
    attrs: dict[str, Any] = {"units": units, "long_name": long_name, "description": description or long_name}
    if axis is not None and dims == (name,):
        attrs["axis"] = axis
    if name == "depth" and dims == (name,):
        attrs["positive"] = "down"
    if name in ("z", "z_face") and dims == (name,):
        attrs["positive"] = "up"
    if name.endswith("_face") and dims == (name,):  # the MAC layout, as xgcm reads it (n + 1 faces: "outer")
        attrs["c_grid_axis_shift"] = -0.5
    arr = np.asarray(value)
    if arr.dtype.kind in "iuf" and name not in ("tracer", "spot", "node", "streamline", "run"):
        arr = arr.astype(np.float64)
    return _xr().Variable(dims, arr, attrs=attrs)


def grid_coords(x: Any, y: Any, dx: float, dy: float | None = None, where: str = "") -> dict[str, Any]:
    """Coordinates of a Cartesian cell grid: centres ``x``, ``y``, faces ``x_face``,
    ``y_face`` (``dx``, ``dy`` the cell sizes), and ``component`` (x, y)."""
    dy = dx if dy is None else dy
    x = np.asarray(x, dtype=np.float64)
    y = np.asarray(y, dtype=np.float64)
    xf = (x[0] - 0.5 * dx) + np.arange(len(x) + 1) * dx
    yf = (y[0] - 0.5 * dy) + np.arange(len(y) + 1) * dy
    return {
        "x": coord("x", x, description=f"cell-centre horizontal position{where}"),
        "y": coord("y", y, description="cell-centre height"),
        "x_face": coord("x_face", xf),
        "y_face": coord("y_face", yf),
        "component": coord("component", np.array(["x", "y"])),
    }


def param_attrs(params: Any) -> dict[str, Any]:
    """The fields of a parameter dataclass (nested ones flattened; ``None`` omitted)."""
    if params is None:
        return {}
    if dataclasses.is_dataclass(params) and not isinstance(params, type):
        items = dataclasses.asdict(params).items()
    else:
        items = dict(params).items()
    out: dict[str, Any] = {}
    for k, v in items:
        if v is None:
            continue
        if isinstance(v, dict):  # nested dataclass (SpotSimulation.silo)
            out.update({kk: vv for kk, vv in v.items() if vv is not None})
            continue
        if isinstance(v, bool):
            v = int(v)
        elif isinstance(v, tuple):
            v = np.asarray(v, dtype=np.float64)
        out[k] = v
    return out


def dataset(data: Mapping[str, Any], coords: Mapping[str, Any], preset: str, params: Any,
            extra: Mapping[str, Any] | None = None) -> Any:
    """The Dataset of a result: variables, coordinates, and the global attributes
    ``preset``, ``sfr_version``, ``parameter_names`` and every parameter, then ``extra``."""
    from . import __version__

    p = param_attrs(params)
    attrs: dict[str, Any] = {"Conventions": "CF-1.8", "preset": preset, "sfr_version": __version__,
                             "parameter_names": " ".join(p)}
    attrs.update(p)
    attrs.update(SCALE_ATTRS)
    attrs.update(extra or {})
    ds = _xr().Dataset(dict(data), coords=dict(coords), attrs=attrs)
    for k, v in ds.variables.items():
        v.attrs = cf_attrs(v.attrs, str(k))
    return ds


def no_options(options: Mapping[str, Any]) -> None:
    """Refuses plot options a result does not have (``TypeError`` naming them)."""
    if options:
        raise TypeError(f"unexpected plot option(s): {', '.join(sorted(options))}")


#: Parameter names and the symbols the figures write for them (set in mathtext).
_SYMBOL_NAMES = {"spot_size": "L_s", "phi": "phi", "phi_w": "phi_w", "theta_w": "theta_w", "r_w": "r_w", "q0": "q0"}


def _is_path(obj: Any) -> bool:
    return isinstance(obj, (str, os.PathLike))


class Result(abc.ABC):
    """The interface every result of ``sfr`` has (a solved preset, ``Domain.flow`` and
    ``Domain.transient``, the Monte Carlo ensembles and drains, the 2D shear flows, the
    gridded stress and the characteristic mesh).

    A subclass implements :meth:`to_dataset`; everything else is written once, in
    terms of it, and may be refined by a subclass (a richer figure, a richer summary).

    Methods
    -------
    to_dataset()
        The result as an ``xarray.Dataset``: coordinates named as in
        :data:`sfr._result.COORDINATES` (``x``, ``y`` cell centres and ``x_face``,
        ``y_face`` faces, in d; ``s`` the distance from the moving wall; ``r`` a radius;
        ``time``), CF attributes on every variable (``units``, ``long_name``; ``axis`` on
        dimension coordinates), the parameters as global attributes.
    to_netcdf(path)
        Writes that Dataset to a NetCDF file (:func:`sfr.io.save_netcdf`).
    to_vtk(path)
        Writes the fields for ParaView (:func:`sfr.io.to_vtk`): ``.vtr`` (rectilinear
        grid) or ``.vts`` (structured grid) where the result is on a grid, ``.vtu`` /
        ``.vtk`` (unstructured, through meshio) always.
    plot(ax=None, path=None, **options)
        Draws into the matplotlib ``Axes`` ``ax`` and returns it; without ``ax`` makes a
        new figure (the result's default figure, possibly several panels) and returns
        the ``Figure``. ``path`` (or a path given as the first argument, as
        ``plot("out.png")``) saves the figure there.
    summary()
        A JSON-ready ``dict``: preset, parameters, sizes, scalar values and their units.
    repr()
        One line: the type, the grid size and the key parameters.

    Examples
    --------
    >>> import json, sfr
    >>> res = sfr.Heap(depth=10).solve()
    >>> isinstance(res, sfr.Result)
    True
    >>> repr(res)
    'HeapResult(depth: 202; phi=30.0, spot_size=3.0, depth=10.0, cell=0.05)'
    >>> ds = res.to_dataset()
    >>> ds["u"].dims, ds["depth"].attrs["units"], ds["depth"].attrs["sfr_units"]
    (('depth',), '1', 'd')
    >>> json.loads(json.dumps(res.summary()))["preset"]
    'heap'
    """

    @abc.abstractmethod
    def to_dataset(self) -> xr.Dataset:
        """The result as an ``xarray.Dataset`` (see the class docstring).

        Returns
        -------
        xarray.Dataset
            The fields on their named coordinates, CF attributes on every variable, the
            parameters as global attributes.

        Examples
        --------
        >>> import sfr
        >>> ds = sfr.Heap(depth=10).solve().to_dataset()
        >>> ds["u"].dims, ds.attrs["preset"]
        (('depth',), 'heap')
        """

    # files ---------------------------------------------------------------------------
    def to_netcdf(self, path: str | os.PathLike[str]) -> xr.Dataset:
        """Write :meth:`to_dataset` to a NetCDF file.

        Parameters
        ----------
        path : str or os.PathLike
            The file written (overwritten).

        Returns
        -------
        xarray.Dataset
            The Dataset written.

        Raises
        ------
        sfr.MissingDependencyError
            If no NetCDF engine is installed (see :func:`sfr.io.save_netcdf`).
        ValueError
            If ``path`` cannot be written.

        See Also
        --------
        sfr.io.save_netcdf : The function this calls.
        sfr.io.load_netcdf : Reads the file back.

        Examples
        --------
        >>> import os, tempfile
        >>> import sfr
        >>> path = os.path.join(tempfile.mkdtemp(), "heap.nc")
        >>> ds = sfr.Heap(depth=10).solve().to_netcdf(path)
        >>> os.path.isfile(path), ds.attrs["preset"]
        (True, 'heap')
        """
        from .io import save_netcdf

        return save_netcdf(self, path)

    def to_vtk(self, path: str | os.PathLike[str], revolve: int | None = None) -> Any:
        """Write the fields to a VTK file for ParaView.

        The format follows the extension of ``path`` (see :func:`sfr.io.to_vtk`).

        Parameters
        ----------
        path : str or os.PathLike
            The file written (overwritten).
        revolve : int, optional
            Azimuthal sectors (>= 3) of an axisymmetric result's 3D ``.vts``; by default
            the meridional plane is written.

        Returns
        -------
        Any
            What :func:`sfr.io.to_vtk` returns: the path written, or the ``meshio.Mesh``
            for the formats written through meshio.

        Raises
        ------
        ValueError
            If the extension is not one of the allowed ones, or ``revolve`` is given for
            a result that is not axisymmetric or is out of range.

        See Also
        --------
        sfr.io.to_vtk : The function this calls.

        Examples
        --------
        >>> import os, tempfile
        >>> import sfr
        >>> path = os.path.join(tempfile.mkdtemp(), "couette.vts")
        >>> _ = sfr.Couette2D(r_w=10, cell=0.5, cell_t=1.5).solve().to_vtk(path)
        >>> os.path.getsize(path) > 0
        True
        """
        from .io import to_vtk

        return to_vtk(self, path, revolve=revolve)

    # summaries -----------------------------------------------------------------------
    def summary(self) -> dict[str, Any]:
        """A JSON-ready summary of the result.

        Returns
        -------
        dict of str to Any
            ``preset``, ``parameters``, ``sizes``, scalar ``values`` and their ``units``
            (plain Python values).

        Examples
        --------
        >>> import json
        >>> import sfr
        >>> summary = sfr.Heap(depth=10).solve().summary()
        >>> summary["preset"], json.loads(json.dumps(summary))["parameters"]["depth"]
        ('heap', 10.0)
        """
        from .io import summary

        return summary(self.to_dataset())

    _REPR_PARAMETERS = 4

    def __repr__(self) -> str:
        ds = self.to_dataset()
        sizes = [f"{k}: {n}" for k, n in ds.sizes.items() if k in ds.coords and k not in ("component",)
                 and not str(k).endswith("_face")]
        names = str(ds.attrs.get("parameter_names", "")).split()[: self._REPR_PARAMETERS]
        params = []
        for n in names:
            v = ds.attrs[n]
            if isinstance(v, np.ndarray):
                v = tuple(v.tolist())
            elif isinstance(v, np.generic):
                v = v.item()
            params.append(f"{n}={v!r}" if isinstance(v, str) else f"{n}={v}")
        text = f"{type(self).__name__}({', '.join(sizes)}; {', '.join(params)})"
        return text if len(text) < 200 else text[:195] + "...)"

    _HTML_ROWS = 12

    def _repr_html_(self) -> str:
        """The notebook view: a small HTML table of the Dataset's summary (the type and
        preset, the grid, the parameters, the first scalar values with their units)."""
        from .io import summary

        ds = self.to_dataset()
        s = summary(ds)
        grid = ", ".join(f"{k}: {n}" for k, n in s["sizes"].items() if k in ds.coords and k != "component"
                         and not str(k).endswith("_face")) or "-"

        def fmt(v: Any) -> str:
            if isinstance(v, float):
                return f"{v:.6g}"
            if isinstance(v, list):
                return "(" + ", ".join(fmt(x) for x in v) + ")"
            return str(v)

        params = ", ".join(f"{k} = {fmt(v)}" for k, v in s["parameters"].items()) or "-"
        rows = [("type", type(self).__name__), ("preset", s["preset"]), ("grid", grid), ("parameters", params)]
        values = list(s["values"].items())
        for k, v in values[: self._HTML_ROWS]:
            unit = s["units"].get(k, "")
            rows.append((k, f"{fmt(v)} {unit}" if unit not in ("", "1") else fmt(v)))
        if len(values) > self._HTML_ROWS:
            rows.append(("...", f"{len(values) - self._HTML_ROWS} more scalars in summary()"))
        body = "".join(f'<tr><th style="text-align:left">{html.escape(str(k))}</th>'
                       f'<td style="text-align:left">{html.escape(str(v))}</td></tr>' for k, v in rows)
        return f'<table class="sfr-result"><caption>{html.escape(type(self).__name__)}</caption>{body}</table>'

    # data ----------------------------------------------------------------------------
    def sample(self, data: Any, *, shift: Any = (0.0, 0.0)) -> Any:
        """The prediction where the data are.

        Averaged over the bins of measured data (:func:`sfr.data.sample`), or its
        values at points (:func:`sfr.data.sample_points`).

        Parameters
        ----------
        data : sfr.FieldData or sfr.ProfileData or array_like
            Binned data, or points: an ``(n, 2)`` array of ``(x, y)``, ``(n,)`` for a 1D
            result (d).
        shift : tuple of float, default (0, 0)
            Where the prediction's origin lies in the data's coordinates (d).

        Returns
        -------
        sfr.FieldData or sfr.ProfileData or numpy.ndarray
            The prediction as the same type as binned ``data``, or its values at the
            points.

        Raises
        ------
        TypeError
            If ``data`` is neither binned data nor an array of points.
        ValueError
            If a point lies outside the result.

        Examples
        --------
        >>> import numpy as np
        >>> import sfr
        >>> u = sfr.Heap(depth=10).solve().sample(np.array([0.0, 2.0]))
        >>> [round(float(v), 3) for v in u]  # exp(-2 / 4.58) at depth 2
        [1.0, 0.646]
        """
        from . import data as _data

        if isinstance(data, (_data.FieldData, _data.ProfileData)):
            return _data.sample(self, data, shift=shift)
        if isinstance(data, (np.ndarray, list, tuple)):
            return _data.sample_points(self, data, shift=shift)
        raise TypeError(f"data must be a FieldData, a ProfileData or an array of points, got {type(data).__name__}")

    # figures -------------------------------------------------------------------------
    def plot(self, ax: Any = None, path: str | os.PathLike[str] | None = None, **options: Any) -> Any:
        """Draw the result.

        Into a matplotlib ``Axes``, or as the result's default figure (possibly several
        panels).

        Parameters
        ----------
        ax : matplotlib.axes.Axes or str or os.PathLike, optional
            The axes drawn into; without them a new figure is made. A path here
            (``plot("out.png")``) is taken as ``path``.
        path : str or os.PathLike, optional
            Save the figure there.
        **options : Any
            The result's own options (``semilog`` for profiles, ``heights`` for the
            silo, ...).

        Returns
        -------
        matplotlib.axes.Axes or matplotlib.figure.Figure
            ``ax`` when given, else the new ``Figure``.

        Raises
        ------
        TypeError
            If an option is not one of the result's.

        Examples
        --------
        >>> import matplotlib.pyplot as plt
        >>> import sfr
        >>> result = sfr.Heap(depth=10).solve()
        >>> type(result.plot()).__name__
        'Figure'
        >>> fig, ax = plt.subplots()
        >>> result.plot(ax) is ax
        True
        >>> plt.close("all")
        """
        from .plot import _mathtext_artists, save_figure, style

        if _is_path(ax):
            ax, path = None, ax
        with style():
            if ax is None:
                fig = self._figure(**options)
                axes = fig.axes
                if len(axes) == 1 and not axes[0].get_title() and not (fig._suptitle and fig._suptitle.get_text()):
                    axes[0].set_title(self._title())
                    fig.tight_layout()
            else:
                self._draw(ax, **options)
                fig = ax.figure
                if not ax.get_title():
                    ax.set_title(self._title())
            _mathtext_artists(fig if ax is None else ax)
        if path is not None:
            save_figure(fig, path)
        return fig if ax is None else ax

    def _title(self) -> str:
        """A figure title: the preset and its first parameters with their units."""
        ds = self.to_dataset()
        name = str(ds.attrs.get("preset", type(self).__name__))
        units: dict[str, str] = {}
        try:
            from . import _presets

            units = {q.name: q.unit for q in _presets.parameters(name)}
        except (ValueError, TypeError):
            pass
        parts = []
        for n in str(ds.attrs.get("parameter_names", "")).split()[: self._REPR_PARAMETERS]:
            v = ds.attrs[n]
            if isinstance(v, (float, np.floating)):
                v = f"{float(v):.4g}"
            unit = {"degrees": "°", "d": " d"}.get(units.get(n, ""), "")
            parts.append(f"{_SYMBOL_NAMES.get(n, n)} = {v}{unit}")
        return f"{name}: {', '.join(parts)}" if parts else name

    def _figure(self, **options: Any) -> Any:
        """The default figure: one new ``Axes`` drawn by :meth:`_draw`."""
        from .plot import _pyplot

        fig, ax = _pyplot().subplots(figsize=(5.6, 4.2))
        self._draw(ax, **options)
        fig.tight_layout()
        return fig

    def _draw(self, ax: Any, **options: Any) -> None:
        """Draws into ``ax`` from :meth:`to_dataset`: the speed (or first 2D field) as an
        image for gridded results, the profiles against their coordinate for 1D ones."""
        from .plot import dataset_axes

        dataset_axes(self.to_dataset(), ax, **options)
