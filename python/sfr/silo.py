"""The wide flat-bottom silo with smooth walls (paper §IV.A).

All lengths are in grain diameters ``d``; angles in degrees; stresses in units of
``f_g d`` (``f_g = rho g``); velocities in units of the mean exit speed of ``u*``
through the orifice (the SFR is rate independent: the spot density is fixed only up
to a factor, which this normalisation sets, so the outflow rate per unit thickness
equals the orifice width ``w_o``).
"""

from __future__ import annotations

import math
import time
from dataclasses import asdict, dataclass, field
from typing import TYPE_CHECKING, Any, Literal, Sequence, Union

import numpy as np
from numpy.typing import NDArray

from . import _core
from ._orifice import check_orifice
from ._result import Result, no_options, dataset, grid_coords, var
from ._validate import number as _real
from .kinematic import fit_kinematic_b, profile_variance

if TYPE_CHECKING:
    import xarray as xr

__all__ = ["Silo", "SiloResult"]

_SPEED = "in units of the mean exit speed of u* through the orifice"

#: field name -> (dims, units, description) of the Cartesian flow fields (the silo,
#: and every Domain flow); "component" dims are vectors (x, y)
FLOW_FIELDS: dict[str, tuple[tuple[str, ...], str, str]] = {
    "p": (("y", "x"), "1", "mean stress in units of f_g d (f_g = rho g, the weight density)"),
    "psi": (("y", "x"), "rad", "angle of the major principal stress from +x"),
    "drift": (("component", "y", "x"), "1", "spot drift direction (unit vector; 0 where undefined)"),
    "rho": (("y", "x"), "1", "spot density, normalised with the velocity"),
    "u_star": (("component", "y", "x"), "1", f"unconvolved velocity -L_s J, cell-centred, {_SPEED}"),
    "face_ux": (("y", "x_face"), "1", f"x component of u* on the vertical faces (exactly divergence-free), {_SPEED}"),
    "face_uy": (("y_face", "x"), "1", f"y component of u* on the horizontal faces (exactly divergence-free), {_SPEED}"),
    "u": (("component", "y", "x"), "1", f"velocity: u* convolved with the spot influence function, {_SPEED}"),
    "residual": ((), "1", "relative residual of the linear solve of the spot equation"),
    "scale": ((), "1", "factor applied to the raw solution to normalise it"),
    "iterations": ((), "1", "iterations of the linear solver"),
    "drift_undefined": ((), "1", "number of cells where the fluidisation force vanished (drift 0)"),
}


def flow_variables(obj: Any, table: dict[str, tuple[tuple[str, ...], str, str]]) -> dict[str, Any]:
    """The Dataset variables of ``table`` read from ``obj``'s attributes (``None`` skipped)."""
    out = {}
    for k, (d, u, t) in table.items():
        v = getattr(obj, k)
        if v is not None:
            out[k] = var(d, v, u, t)
    return out

# each choice is an enum of the core (sfr.Kernel, sfr.Scheme, sfr.Top, sfr.SourceRule,
# sfr.Solver) or the lowercase name of one of its variants
Kernel = Union[Literal["disk", "gaussian"], _core.Kernel]
Scheme = Union[Literal["sg", "central"], _core.Scheme]
Top = Union[Literal["absorbing", "outflow"], _core.Top]
Source = Union[Literal["flux", "density"], _core.SourceRule]
Solver = Union[Literal["auto", "direct", "multigrid"], _core.Solver]
#: a relative residual in (0, 1), or "discretisation" (full multigrid, theory §4.7)
Tol = Union[float, Literal["discretisation"]]

Array = NDArray[np.float64]


@dataclass(frozen=True)
class Silo:
    """A quasi-2D flat-bottom silo draining through a centred orifice.

    The walls are smooth, so the stress is the active state and the drift, computed
    from it by the general formula, is ``(0, 1)``. In the convolution the walls and
    the floor are at rest (their velocity, zero, fills the kernel beyond them); below
    the orifice and above the surface is void, where the kernel is renormalised over
    the material and the walls.

    Parameters
    ----------
    phi : float, default 30
        Internal friction angle (degrees), in (0, 90).
    spot_size : float, default 3
        Spot size ``L_s`` (d), > 0.
    width : float, default 100
        Silo width ``W`` (d), a multiple of ``cell``.
    height : float, default 100
        Fill height ``H`` (d), a multiple of ``cell``.
    orifice : float, default 4
        Orifice width ``w_o`` (d), in ``[2 cell, W]``.
    cell : float, default 0.5
        Grid cell size ``h`` (d), in ``(0, L_s/2]``.
    kernel : {"disk", "gaussian"} or sfr.Kernel, default "disk"
        Spot influence function: ``"disk"`` (uniform disk of diameter ``L_s``, the
        paper's) or ``"gaussian"`` (``exp(-2 r²/L_s²)``).
    scheme : {"sg", "central"} or sfr.Scheme, default "sg"
        Face fluxes of the spot equation: ``"sg"`` (Scharfetter–Gummel,
        positivity-preserving) or ``"central"``.
    top : {"absorbing", "outflow"} or sfr.Top, default "absorbing"
        Rule at the free surface: ``"absorbing"`` (``rho = 0``: spots leave) or
        ``"outflow"`` (spots leave by drift only).
    source : {"flux", "density"} or sfr.SourceRule, default "flux"
        Rule at the orifice: ``"flux"`` (uniform injected spot flux; walls are
        zero-flux elsewhere on the floor) or ``"density"`` (prescribed ``rho``).
    source_strength : float, default 1
        Injected spot flux per unit length (``"flux"``) or prescribed density
        (``"density"``), > 0. The spot equation is linear and homogeneous, so the raw
        solution scales with it while every normalised field (``rho``, ``u_star``,
        ``u``) is independent of it: rate independence. The core solves with the
        strength divided out, so this holds for any finite strength; one below about
        2e-309 (subnormal) is refused because the reported ``scale`` (about
        ``1 / (L_s strength)``) would exceed the float range.
    solver : {"auto", "direct", "multigrid"} or sfr.Solver, default "auto"
        Linear solver of the spot equation: ``"direct"`` (faer sparse LU),
        ``"multigrid"`` (geometric multigrid-preconditioned BiCGStab to a relative
        residual of 1e-10; needs grid sizes that halve down to at most 131072 cells) or
        ``"auto"`` (multigrid where it applies and the grid has more than 16384 cells,
        or on any grid that halves with ``tol="discretisation"``).
    tol : float or "discretisation", default 1e-10
        When the multigrid solve stops: a relative residual in ``(0, 1)`` (V-cycles,
        then BiCGStab), or ``"discretisation"``: full multigrid stopped once the
        estimated algebraic error is 5 % of the estimated discretisation error, with
        local relaxation at the orifice's edges (theory §4.7), in 13-21 work units
        (``SiloResult.work_units``; about 110 for 1e-10). Its ``residual`` is then
        larger (1e-5 to 1e-3) and its error against the exact finite-orifice solution
        is the converged solve's within 2 %. The direct
        solver reaches round-off, which meets either.

    Raises
    ------
    ValueError
        If a parameter is out of its range (``phi``, ``spot_size``, ``cell``, a choice
        that is not one of its names), checked when the silo is made.
    TypeError
        If a number is not a real number or a choice is neither a name nor its enum.

    Warns
    -----
    sfr.OrificeWarning
        If the orifice is narrower than the spot size (theory §16).

    See Also
    --------
    SiloResult : The fields :meth:`solve` returns.
    sfr.RoughSilo : The silo with rough walls.

    Notes
    -----
    Each choice also takes its enum (``sfr.Kernel``, ``sfr.Scheme``, ``sfr.Top``,
    ``sfr.SourceRule``, ``sfr.Solver``) and is stored as its lowercase name. The
    parameters are checked once, in the core, when the silo is made
    (``sfr._core.SiloParams``: types, finiteness, ``phi``, ``spot_size``, ``cell``);
    the grid rules (multiples of ``cell``, the orifice range, the grid limits) when it
    is solved.

    Examples
    --------
    >>> import sfr
    >>> silo = sfr.Silo(width=20, height=20, cell=1)
    >>> silo.cells
    (20, 20)
    >>> result = silo.solve()
    >>> result.u.shape
    (2, 20, 20)
    >>> sfr.Silo(phi=100)
    Traceback (most recent call last):
    ...
    ValueError: invalid phi = 100.0: allowed degrees in the open interval (0, 90)
    """

    phi: float = 30.0
    spot_size: float = 3.0
    width: float = 100.0
    height: float = 100.0
    orifice: float = 4.0
    cell: float = 0.5
    kernel: Kernel = "disk"
    scheme: Scheme = "sg"
    top: Top = "absorbing"
    source: Source = "flux"
    source_strength: float = 1.0
    solver: Solver = "auto"
    tol: Tol = 1e-10

    def __post_init__(self) -> None:
        # checked once, in the core (sfr._core.SiloParams: types, finiteness, phi,
        # spot_size, cell; the grid rules when the grid is built); the fields are kept
        # as the core read them (floats, lowercase choice names)
        if self.tol is None:  # the core reads None as "omitted"
            raise TypeError("tol must be a real number in (0, 1) or 'discretisation', got None")
        p = self._params()
        for name in ("phi", "spot_size", "width", "height", "orifice", "cell", "source_strength"):
            object.__setattr__(self, name, getattr(p, name))
        for name in ("kernel", "scheme", "top", "source", "solver"):
            object.__setattr__(self, name, getattr(p, name).value)
        object.__setattr__(self, "tol", p.tol)
        check_orifice(self)  # sfr.OrificeWarning below L_s (theory §16)

    def _params(self) -> "_core.SiloParams":
        """The parameters as the core's checked object."""
        return _core.SiloParams(
            phi=self.phi, spot_size=self.spot_size, width=self.width, height=self.height, orifice=self.orifice,
            cell=self.cell, kernel=self.kernel, scheme=self.scheme, top=self.top, source=self.source,
            source_strength=self.source_strength, solver=self.solver, tol=self.tol,
        )

    @property
    def cells(self) -> tuple[int, int]:
        """Grid shape ``(ny, nx)``.

        The number of cell rows and columns, ``(height / cell, width / cell)``.

        Examples
        --------
        >>> import sfr
        >>> sfr.Silo(width=20, height=30, cell=1).cells
        (30, 20)
        """
        return (round(self.height / self.cell), round(self.width / self.cell))

    def wall_loads(self) -> Any:
        """The wall loads of this vessel.

        Normal and shear traction on every wall against depth, their resultants, the
        floor load and Janssen's curve (:func:`sfr.walls.wall_loads`; theory §12).

        Returns
        -------
        sfr.walls.WallLoads
            The loads on the walls and the floor.

        See Also
        --------
        sfr.walls.wall_loads : The function this calls.

        Examples
        --------
        >>> import sfr
        >>> loads = sfr.Silo(width=20, height=20, cell=1).wall_loads()
        >>> type(loads).__name__
        'WallLoads'
        """
        from .walls import wall_loads

        return wall_loads(self)

    def solve(self) -> "SiloResult":
        """Solve the silo flow.

        Runs stress → drift → spot equation → ``u*`` → convolution.

        Returns
        -------
        SiloResult
            The stress, drift, spot density and velocity fields with the solver's
            diagnostics.

        Raises
        ------
        sfr.MemoryLimitError
            A ``ValueError``: if the grid's memory estimate (``sfr_core::memory``)
            exceeds the memory available (checked first; see ``sfr._memory``).
        ValueError
            If the grid rules fail: ``width``, ``height`` not multiples of ``cell``,
            the orifice outside ``[2 cell, W]``, or the grid beyond its limits.

        Examples
        --------
        >>> import sfr
        >>> result = sfr.Silo(width=20, height=20, cell=1).solve()
        >>> result.p.shape, result.method
        ((20, 20), 'direct')
        """
        from ._memory import check_silo

        check_silo(self)
        t0 = time.perf_counter()
        sol = _core.silo_solve(self._params())
        wall = time.perf_counter() - t0
        return SiloResult._from_core(self, sol, wall)

    def matrix(self) -> tuple[NDArray[np.int64], NDArray[np.int64], Array, Array]:
        """The spot-equation system in CSC form.

        The matrix and right-hand side are unnormalised, e.g. to solve the system with
        SciPy for comparison.

        Returns
        -------
        indptr : numpy.ndarray of int64
            Column pointers, shape ``(n + 1,)`` for ``n = ny nx`` unknowns.
        indices : numpy.ndarray of int64
            Row index of every stored entry.
        data : numpy.ndarray of float64
            Value of every stored entry.
        rhs : numpy.ndarray of float64
            Right-hand side, shape ``(n,)``.

        Raises
        ------
        ValueError
            If the grid rules fail (as for :meth:`solve`).

        Examples
        --------
        >>> import sfr
        >>> indptr, indices, data, rhs = sfr.Silo(width=20, height=20, cell=1).matrix()
        >>> indptr.shape, rhs.shape
        ((401,), (400,))
        """
        return _core.silo_matrix(self._params())


@dataclass(repr=False)
class SiloResult(Result):
    """Fields of a silo prediction.

    Each field is a numpy array of shape ``(ny, nx)`` (rows along ``y``, height above
    the floor) unless stated. :meth:`Silo.solve` makes it; every parameter is kept as
    the attribute of the same name.

    Parameters
    ----------
    silo : Silo
        The parameters.
    x, y : numpy.ndarray
        Cell-centre coordinates (d), shapes ``(nx,)`` and ``(ny,)``.
    p : numpy.ndarray
        Mean stress (units of ``f_g d``).
    psi : numpy.ndarray
        Major principal stress angle (rad).
    drift : numpy.ndarray
        Spot drift direction, shape ``(2, ny, nx)`` (x, y components).
    rho : numpy.ndarray
        Spot density (normalised with the velocity).
    u_star : numpy.ndarray
        Unconvolved velocity, cell-centred, ``(2, ny, nx)``.
    face_ux, face_uy : numpy.ndarray
        ``u*`` on the vertical ``(ny, nx+1)`` and horizontal ``(ny+1, nx)`` faces,
        where it is exactly divergence-free.
    u : numpy.ndarray
        Convolved velocity ``(2, ny, nx)``.
    residual : float
        Relative residual of the linear solve.
    method : str
        The solver used, ``"direct"`` or ``"multigrid"``.
    iterations : int
        Iterations of the linear solver.
    work_units : float or None
        Work of the multigrid solve in work units (one: a residual evaluation on the
        grid; coarse levels by their share of the cells, theory §4.7); ``None`` for
        the direct solver.
    scale : float
        Factor applied to the raw solution to normalise it (the raw outflow of ``u*``
        is ``orifice / scale``; it is inversely proportional to ``source_strength``).
    drift_undefined : int
        Number of cells where the fluidisation force vanished (drift 0 there).
    timings : dict of str to float, optional
        Seconds per stage (core), plus ``"total"`` (wall time seen from Python).

    See Also
    --------
    Silo.solve : Makes this result.

    Examples
    --------
    >>> import sfr
    >>> result = sfr.Silo(width=20, height=20, cell=1).solve()
    >>> result.x.shape, result.face_uy.shape
    ((20,), (21, 20))
    >>> round(float(-result.face_uy[0].sum() * result.cell), 6)  # u* carries w_o
    4.0
    """

    silo: Silo
    x: Array
    y: Array
    p: Array
    psi: Array
    drift: Array
    rho: Array
    u_star: Array
    face_ux: Array
    face_uy: Array
    u: Array
    residual: float
    method: str
    iterations: int
    work_units: float | None
    scale: float
    drift_undefined: int
    timings: dict[str, float] = field(default_factory=dict)

    @classmethod
    def _from_core(cls, silo: Silo, sol: "_core.SiloSolution", wall: float) -> "SiloResult":
        g, flow = sol.grid, sol.flow
        f = flow.fields
        timings = dict(flow.timings.items())
        timings["total"] = wall
        return cls(
            silo=silo,
            x=g.x0 + (np.arange(g.nx) + 0.5) * g.h,
            y=g.y0 + (np.arange(g.ny) + 0.5) * g.h,
            p=sol.p,
            psi=sol.psi,
            drift=np.stack([f.drift_x, f.drift_y]),
            rho=f.rho,
            u_star=np.stack([f.u_star_x, f.u_star_y]),
            face_ux=f.face_ux,
            face_uy=f.face_uy,
            u=np.stack([f.u_x, f.u_y]),
            residual=flow.residual,
            method=flow.method,
            iterations=flow.iterations,
            work_units=None if math.isnan(flow.work_units) else flow.work_units,
            scale=flow.scale,
            drift_undefined=f.drift_undefined,
            timings=timings,
        )

    @property
    def cell(self) -> float:
        """Cell size (d).

        The grid cell size ``h`` of the silo solved.

        Examples
        --------
        >>> import sfr
        >>> sfr.Silo(width=20, height=20, cell=1).solve().cell
        1.0
        """
        return self.silo.cell

    def _field(self, which: str) -> Array:
        if which == "u":
            return self.u
        if which == "u_star":
            return self.u_star
        raise ValueError(f"invalid field = {which!r}: allowed 'u' or 'u_star'")

    def row(self, height: float) -> int:
        """Index of the cell row whose centre is nearest a height.

        Parameters
        ----------
        height : float
            Height above the floor (d), in ``[0, H]``.

        Returns
        -------
        int
            The row index into the fields' first (``y``) axis.

        Raises
        ------
        ValueError
            If ``height`` is outside ``[0, H]``.
        TypeError
            If ``height`` is not a real number.

        Examples
        --------
        >>> import sfr
        >>> result = sfr.Silo(width=20, height=20, cell=1).solve()
        >>> result.row(5.2)
        5
        """
        height = _real("height", height)
        if not (0 <= height <= self.silo.height):
            raise ValueError(f"invalid height = {height}: allowed [0, {self.silo.height}] (d)")
        return int(np.clip(np.round(height / self.cell - 0.5), 0, len(self.y) - 1))

    def profile(self, height: float, field: str = "u") -> Array:
        """Downward velocity ``v = -u_y`` across the silo at a height.

        Parameters
        ----------
        height : float
            Height above the floor (d), in ``[0, H]``; the nearest cell row is taken.
        field : {"u", "u_star"}, default "u"
            The convolved velocity ``u`` or the unconvolved ``u_star``.

        Returns
        -------
        numpy.ndarray
            The downward velocity on the cell centres ``x``, shape ``(nx,)``.

        Raises
        ------
        ValueError
            If ``height`` is outside ``[0, H]`` or ``field`` is not one of its names.

        Examples
        --------
        >>> import sfr
        >>> result = sfr.Silo(width=20, height=20, cell=1).solve()
        >>> v = result.profile(5.0)
        >>> v.shape, bool(v.argmax() in (9, 10))
        ((20,), True)
        """
        return -self._field(field)[1, self.row(height)]

    def section_flux(self, field: str = "u") -> Array:
        """Downward volume flux ``∫ v dx`` through every cell row.

        Parameters
        ----------
        field : {"u", "u_star"}, default "u"
            The convolved velocity ``u`` or the unconvolved ``u_star``.

        Returns
        -------
        numpy.ndarray
            The flux through each row (units of exit speed × d), shape ``(ny,)``.

        Raises
        ------
        ValueError
            If ``field`` is not one of its names.

        Examples
        --------
        >>> import sfr
        >>> result = sfr.Silo(width=20, height=20, cell=1).solve()
        >>> flux = result.section_flux("u_star")
        >>> flux.shape, round(float(flux[10]), 6)  # the orifice width: mass is conserved
        ((20,), 4.0)
        """
        return -self._field(field)[1].sum(axis=1) * self.cell

    def variance(self, heights: Sequence[float], field: str = "u_star") -> Array:
        """Horizontal variance of the downward velocity at each height.

        Parameters
        ----------
        heights : sequence of float
            Heights above the floor (d), each in ``[0, H]``.
        field : {"u", "u_star"}, default "u_star"
            The unconvolved velocity ``u_star`` or the convolved ``u``.

        Returns
        -------
        numpy.ndarray
            The variance of each height's profile (d²), shape ``(len(heights),)``.

        Raises
        ------
        ValueError
            If a height is outside ``[0, H]`` or ``field`` is not one of its names.

        Examples
        --------
        >>> import sfr
        >>> result = sfr.Silo(width=20, height=20, cell=1).solve()
        >>> var = result.variance([4.0, 8.0])
        >>> var.shape, bool(var[1] > var[0])  # the profile widens upward
        ((2,), True)
        """
        return np.array([profile_variance(self.x, self.profile(z, field)) for z in heights])

    def kinematic_b(self, heights: Sequence[float], field: str = "u") -> dict[str, Array]:
        """Kinematic-Model ``b`` (d) at each height, two ways.

        - ``"slope"``: half the local growth rate of the profile variance,
          ``b = (1/2) d sigma²/dz`` (centred difference over ±2 d), free of the offsets
          that the orifice width and the convolution add to the variance;
        - ``"fit"``: least-squares fit of the Kinematic-Model Gaussian with a point
          orifice at the floor (``z`` = height), amplitude free.

        The SFR predicts ``b = L_s/2`` (theory §6).

        Parameters
        ----------
        heights : sequence of float
            Heights above the floor (d), each in ``[0, H]``.
        field : {"u", "u_star"}, default "u"
            The convolved velocity ``u`` or the unconvolved ``u_star``.

        Returns
        -------
        dict of str to numpy.ndarray
            ``"heights"``, ``"slope"`` and ``"fit"``, each of shape ``(len(heights),)``.

        Raises
        ------
        ValueError
            If a height is outside ``[0, H]``, the silo is too low for the variance
            slope over ±2 d there, or ``field`` is not one of its names.

        Examples
        --------
        >>> import sfr
        >>> result = sfr.Silo(width=20, height=20, cell=1).solve()
        >>> b = result.kinematic_b([8.0])
        >>> sorted(b), b["slope"].shape
        (['fit', 'heights', 'slope'], (1,))
        """
        slope, fit = [], []
        dz = 2.0
        for z in heights:
            zl, zh = max(z - dz, self.cell), min(z + dz, self.silo.height - self.cell)
            rl, rh = self.row(zl), self.row(zh)
            if rh <= rl:
                raise ValueError(f"invalid height = {z}: the silo ({self.silo.height} d) is too low for a "
                                 f"variance slope over ±{dz} d there")
            var = [profile_variance(self.x, self.profile(self.y[r], field)) for r in (rl, rh)]
            slope.append(0.5 * (var[1] - var[0]) / (self.y[rh] - self.y[rl]))
            fit.append(fit_kinematic_b(self.x, self.profile(z, field), float(self.y[self.row(z)])))
        return {"heights": np.asarray(heights, dtype=float), "slope": np.array(slope), "fit": np.array(fit)}

    def summary(self, heights: Sequence[float] | None = None) -> dict[str, Any]:
        """A JSON-ready summary of the prediction.

        The grid, timings, outflow, the fitted ``b`` next to ``L_s/2``.

        Parameters
        ----------
        heights : sequence of float, optional
            Heights (d) of the Kinematic-Model ``b``; by default those of 10, 20, 40,
            60 and 80 d that lie below ``H - 2 L_s``.

        Returns
        -------
        dict of str to Any
            Plain Python values (numbers, strings, lists, dicts), ready for ``json``.

        Raises
        ------
        ValueError
            If a height is outside ``[0, H]`` or too close to the floor or surface for
            the variance slope (see :meth:`kinematic_b`).

        Examples
        --------
        >>> import json
        >>> import sfr
        >>> summary = sfr.Silo(width=20, height=20, cell=1).solve().summary([8.0])
        >>> summary["grid"]["cells"], summary["kinematic_b"]["sfr_prediction_L_s_over_2"]
        (400, 1.5)
        >>> isinstance(json.dumps(summary), str)
        True
        """
        s = self.silo
        if heights is None:
            heights = [z for z in (10.0, 20.0, 40.0, 60.0, 80.0) if z < s.height - 2 * s.spot_size]
        kb = self.kinematic_b(heights)
        mid = self.row(0.5 * s.height)
        return {
            "preset": "silo",
            "parameters": asdict(s),
            "grid": {"nx": len(self.x), "ny": len(self.y), "cell": s.cell, "cells": len(self.x) * len(self.y)},
            "timings_s": {k: round(v, 6) for k, v in self.timings.items()},
            "residual": self.residual,
            "solver": {"method": self.method, "iterations": self.iterations, "work_units": self.work_units},
            "outflow": {
                "orifice_u_star": float(-self.face_uy[0].sum() * s.cell),
                "mid_height_u": float(self.section_flux("u")[mid]),
                "units": "exit speed x d (per unit thickness); normalised so u* carries w_o",
            },
            "max_speed_at_orifice_row": float(self.profile(0.5 * s.cell).max()),
            "kinematic_b": {
                "heights": [float(z) for z in kb["heights"]],
                "slope": [round(float(b), 4) for b in kb["slope"]],
                "fit": [round(float(b), 4) for b in kb["fit"]],
                "sfr_prediction_L_s_over_2": 0.5 * s.spot_size,
            },
        }

    def derived(self, field: str = "u") -> Any:
        """The derived fields of this flow.

        Strain rate, shear rate, vorticity, the non-coaxiality angle and the plastic
        power ``P = -S:D`` from a velocity field (:func:`sfr.derived.derived`;
        theory §11).

        Parameters
        ----------
        field : {"u", "u_star"}, default "u"
            The velocity differentiated: ``"u"`` convolved, or ``"u_star"``.

        Returns
        -------
        sfr.derived.DerivedFields
            The derived fields on the silo's grid.

        Raises
        ------
        ValueError
            If ``field`` is not one of its names.

        See Also
        --------
        sfr.derived.derived : The function this calls.

        Examples
        --------
        >>> import sfr
        >>> fields = sfr.Silo(width=20, height=20, cell=1).solve().derived()
        >>> type(fields).__name__
        'DerivedFields'
        """
        from .derived import derived

        return derived(self, field)

    def wall_loads(self) -> Any:
        """The wall loads of the vessel solved.

        Normal and shear traction on every wall against depth, their resultants, the
        floor load and Janssen's curve (:func:`sfr.walls.wall_loads`; theory §12).

        Returns
        -------
        sfr.walls.WallLoads
            The loads on the walls and the floor.

        See Also
        --------
        Silo.wall_loads : The same loads from the parameters alone.

        Examples
        --------
        >>> import sfr
        >>> loads = sfr.Silo(width=20, height=20, cell=1).solve().wall_loads()
        >>> type(loads).__name__
        'WallLoads'
        """
        from .walls import wall_loads

        return wall_loads(self)

    def residence_times(self, streamlines: int = 200, field: str = "u_star", **kw: Any) -> Any:
        """Streamlines from the free surface to the orifice and their travel times.

        With the residence-time distribution (:func:`sfr.residence.residence_times`;
        theory §13).

        Parameters
        ----------
        streamlines : int, default 200
            Number of streamlines seeded across the free surface.
        field : {"u_star", "u"}, default "u_star"
            The velocity traced.
        **kw : Any
            Further options of :func:`sfr.residence.residence_times`.

        Returns
        -------
        sfr.residence.ResidenceTimes
            The streamlines, their travel times and the distribution.

        Raises
        ------
        ValueError
            If an argument is out of its range (see
            :func:`sfr.residence.residence_times`).

        Examples
        --------
        >>> import sfr
        >>> rt = sfr.Silo(width=20, height=20, cell=1).solve().residence_times(streamlines=10)
        >>> type(rt).__name__
        'ResidenceTimes'
        """
        from .residence import residence_times

        return residence_times(self, streamlines, field, **kw)

    def flow_pattern(self, threshold: float = 0.05, field: str = "u") -> Any:
        """The flow pattern: stagnant zones, the flowing zone and its class.

        Stagnant zones (speed below ``threshold`` times the section's mean downward
        speed), the flowing zone's boundary and the mass / expanded / funnel
        classification (:func:`sfr.pattern.flow_pattern`; theory §14).

        Parameters
        ----------
        threshold : float, default 0.05
            Stagnation threshold, a fraction of the section's mean downward speed.
        field : {"u", "u_star"}, default "u"
            The velocity classified.

        Returns
        -------
        sfr.pattern.FlowPattern
            The zones, the boundary and the classification.

        Raises
        ------
        ValueError
            If ``threshold`` or ``field`` is out of its range (see
            :func:`sfr.pattern.flow_pattern`).

        Examples
        --------
        >>> import sfr
        >>> pattern = sfr.Silo(width=20, height=20, cell=1).solve().flow_pattern()
        >>> type(pattern).__name__
        'FlowPattern'
        """
        from .pattern import flow_pattern

        return flow_pattern(self, threshold, field)

    def to_dataset(self) -> xr.Dataset:
        """This result as an ``xarray.Dataset``.

        The fields on ``(y, x)`` (vectors on ``(component, y, x)``, face fields on
        ``x_face``/``y_face``), the diagnostics as 0-d variables, the parameters, solver
        and wall times as attributes.

        Returns
        -------
        xarray.Dataset
            The fields, coordinates and attributes (CF conventions).

        Examples
        --------
        >>> import sfr
        >>> ds = sfr.Silo(width=20, height=20, cell=1).solve().to_dataset()
        >>> ds["p"].shape, ds.attrs["preset"]
        ((20, 20), 'silo')
        """
        extra: dict[str, Any] = {"solver_method": self.method}
        if self.work_units is not None:
            extra["solver_work_units"] = float(self.work_units)
        extra.update({f"timing_{k}_s": float(v) for k, v in self.timings.items()})
        return dataset(flow_variables(self, FLOW_FIELDS),
                       grid_coords(self.x, self.y, self.cell, where=" (0 on the silo axis)"), "silo", self.silo, extra)

    def _figure(self, heights: Sequence[float] | None = None, **options: Any) -> Any:
        """Speed field with streamlines and horizontal profiles of the downward velocity
        against the Kinematic Model (two panels)."""
        no_options(options)
        from .plot import silo_figure

        return silo_figure(self, heights=heights)

    def _draw(self, ax: Any, heights: Sequence[float] | None = None, **options: Any) -> None:
        """The speed field with streamlines (the left panel of the default figure)."""
        no_options(options)
        from .plot import silo_speed_axes

        silo_speed_axes(self, ax, heights)
