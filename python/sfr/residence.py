"""Residence times of a steady flow (issue 18, theory §13): streamlines from the free
surface to the orifice, their travel times, the residence-time distribution (RTD) of the
discharge and the flow's ordering (first-in-first-out or core flow).

One implementation for every 2D flow with a velocity on a Cartesian cell grid: the silo
(:class:`sfr.SiloResult`), every :class:`sfr.Flow` (rough silo, hopper, any
:class:`sfr.Domain`) and its axisymmetric reading ``(r, z)`` (cylinders and cones).

The field (theory §13.1). The default is the unconvolved face velocity ``u*``
(``face_ux``, ``face_uy``): it is exactly divergence-free cell by cell (its discrete
divergence is the solver residual), so it has a streamfunction and the streamlines traced
through it are exact stream tubes: each carries the flux it was seeded with from the
surface to the orifice, and the mean travel time is the volume over the discharge. It is
traced with Pollock's cell-by-cell method, exact for the velocity interpolated linearly
between opposite faces (``u_x`` linear in ``x``, ``u_y`` in ``y``; in ``(r, z)``: ``r u_r``
with ``∂u_z/∂z`` constant, which is linear in ``s = r²`` and exactly divergence-free in
the cylindrical metric). The convolved ``u`` (``field="u"``) is what grains follow on
average (the Monte Carlo tracers' mean velocity, paper §III.B) and is smoother, but it is
not divergence-free near the voids (orifice, free surface), so its stream tubes do not
conserve flux; it is traced with classical RK4 on the bilinear interpolation of the
cell-centred field.

Units: lengths in d; velocities in the flow's unit (the silo: the mean exit speed of
``u*`` through the orifice); times in d per velocity unit. For the Monte Carlo drain
(:class:`sfr.SpotDrain`) the velocity unit is d per spot step time, so these times are
in spot step times ``dt``.

Seeding: on the faces where the flow enters the material (the free surface), at the
quantiles ``(k + 1/2)/n`` of the cumulative inflow, so every streamline carries the same
share ``Q/n`` of the discharge (in ``(r, z)`` the inflow is ``u_z r dr``, per radian).
A streamline that has not left the material by ``t_max`` (a stagnant zone), or meets a
stagnation point in a cell, is *stalled*: kept, flagged, and left out of the RTD, whose
missing flux share is reported (``stalled_fraction``).
"""

from __future__ import annotations

import math
import dataclasses
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from ._result import Result, coord, dataset, no_options, var

if TYPE_CHECKING:
    import xarray as xr

__all__ = ["ResidenceTimes", "DrainComparison", "residence_times", "travel_times", "pollock", "drain_crossings",
           "compare_drains", "monte_carlo_rtd"]

Array = NDArray[np.float64]

_TIME = "in d per velocity unit of the flow (spot step times for the Monte Carlo drain)"


@dataclass(frozen=True)
class _Grid:
    """The flow on its grid: faces, material, frame."""

    face_ux: Array
    face_uy: Array
    u: Array
    cell: float
    x0: float
    y0: float
    material: NDArray[np.bool_]
    axisymmetric: bool
    preset: str
    params: Any

    @property
    def nx(self) -> int:
        return int(self.material.shape[1])

    @property
    def ny(self) -> int:
        return int(self.material.shape[0])

    def xf(self) -> Array:
        return np.asarray(self.x0 + np.arange(self.nx + 1) * self.cell, dtype=np.float64)

    def yf(self) -> Array:
        return np.asarray(self.y0 + np.arange(self.ny + 1) * self.cell, dtype=np.float64)

    def volume(self) -> float:
        """Material volume (area in the plane; per radian in ``(r, z)``)."""
        h = self.cell
        w = (self.x0 + (np.arange(self.nx) + 0.5) * h) * h * h if self.axisymmetric else np.full(self.nx, h * h)
        return float((self.material * w[None, :]).sum())


def _finite_array(name: str, a: Any, shape: tuple[int, ...]) -> Array:
    try:
        out = np.asarray(a, dtype=np.float64)
    except (TypeError, ValueError):
        raise TypeError(f"{name} must be an array of real numbers, got {type(a).__name__}") from None
    if out.shape != shape:
        raise ValueError(f"invalid {name}: shape {out.shape}, allowed {shape}")
    if not np.all(np.isfinite(out)):
        raise ValueError(f"invalid {name}: non-finite values; allowed finite numbers")
    return out


def _grid(flow: Any) -> _Grid:
    """The grid of a flow result: a :class:`sfr.SiloResult`, a :class:`sfr.Flow`, or any
    object with ``face_ux`` ``(ny, nx+1)``, ``face_uy`` ``(ny+1, nx)``, ``x``, ``y`` (cell
    centres), ``cell`` and optionally ``material``, ``axisymmetric``, ``u``."""
    from .domain import Flow
    from .silo import SiloResult

    params: Any
    material: Any
    if isinstance(flow, SiloResult):
        preset, params, axi = "silo", flow.silo, False
        material = np.ones(flow.rho.shape, dtype=bool)
    elif isinstance(flow, Flow):
        preset, params = flow._parameters()
        axi, material = flow.domain.axisymmetric, flow.domain.material
    elif all(hasattr(flow, a) for a in ("face_ux", "face_uy", "x", "y", "cell")):
        preset, params = type(flow).__name__, {}
        axi = bool(getattr(flow, "axisymmetric", False))
        material = getattr(flow, "material", None)
    else:
        raise TypeError(f"flow must be a flow result with a face velocity (SiloResult, Flow), got {type(flow).__name__}")
    x, y = np.asarray(flow.x, dtype=np.float64), np.asarray(flow.y, dtype=np.float64)
    cell = float(flow.cell)
    if x.ndim != 1 or y.ndim != 1 or len(x) < 1 or len(y) < 1 or not (math.isfinite(cell) and cell > 0):
        raise ValueError("invalid flow grid: allowed 1-d cell centres x, y and a cell > 0")
    ny, nx = len(y), len(x)
    mat = np.ones((ny, nx), dtype=bool) if material is None else np.asarray(material, dtype=bool)
    if mat.shape != (ny, nx):
        raise ValueError(f"invalid material: shape {mat.shape}, allowed {(ny, nx)}")
    fx = _finite_array("face_ux", flow.face_ux, (ny, nx + 1))
    fy = _finite_array("face_uy", flow.face_uy, (ny + 1, nx))
    u = getattr(flow, "u", None)
    uu = np.zeros((2, ny, nx)) if u is None else _finite_array("u", u, (2, ny, nx))
    x0, y0 = float(x[0] - 0.5 * cell), float(y[0] - 0.5 * cell)
    if axi and x0 < -1e-12 * cell:
        raise ValueError(f"invalid axisymmetric grid: r starts at {x0}, allowed r >= 0")
    return _Grid(fx, fy, uu, cell, x0, y0, mat, axi, preset, params)


def _entries(g: _Grid) -> tuple[Array, Array, Array, Array, Array]:
    """The inflow faces of the material's boundary: per face its two ends ``(a, b)`` in
    the coordinate along it (``x``, or ``s = r²`` on horizontal faces in ``(r, z)``), the
    fixed coordinate, the orientation (0 horizontal, 1 vertical) and its inflow (> 0)."""
    m = g.material
    ny, nx = m.shape
    pad = np.zeros((ny + 2, nx + 2), dtype=bool)
    pad[1:-1, 1:-1] = m
    xf, yf = g.xf(), g.yf()
    rows: list[tuple[float, float, float, int, float]] = []
    # horizontal faces j (between rows j-1 and j): inflow from below (uy > 0 into row j) or above
    below, above = pad[:-1, 1:-1], pad[1:, 1:-1]  # (ny+1, nx)
    area_h = (0.5 * (xf[1:] ** 2 - xf[:-1] ** 2)) if g.axisymmetric else np.full(nx, g.cell)
    inflow_h = np.where(above & ~below, g.face_uy, 0.0) + np.where(below & ~above, -g.face_uy, 0.0)
    for j, i in zip(*np.nonzero(inflow_h > 0)):
        a, b = (xf[i] ** 2, xf[i + 1] ** 2) if g.axisymmetric else (xf[i], xf[i + 1])
        rows.append((a, b, yf[j], 0, float(inflow_h[j, i] * area_h[i])))
    left, right = pad[1:-1, :-1], pad[1:-1, 1:]  # (ny, nx+1)
    area_v = (xf * g.cell) if g.axisymmetric else np.full(nx + 1, g.cell)
    inflow_v = np.where(right & ~left, g.face_ux, 0.0) + np.where(left & ~right, -g.face_ux, 0.0)
    for j, i in zip(*np.nonzero(inflow_v > 0)):
        rows.append((yf[j], yf[j + 1], xf[i], 1, float(inflow_v[j, i] * area_v[i])))
    rows.sort(key=lambda r: (r[3], -r[2] if r[3] == 0 else r[2], r[0]))
    arr = np.array(rows, dtype=np.float64).reshape(-1, 5)
    return arr[:, 0], arr[:, 1], arr[:, 2], arr[:, 3].astype(np.int64), arr[:, 4]


def _seeds(g: _Grid, n: int) -> tuple[Array, Array, float]:
    """``n`` seeds ``(x, y)`` at the flux quantiles ``(k + 1/2)/n`` of the inflow, and the
    total inflow ``Q``. Within a face the inflow is uniform in its coordinate (``x``, ``y``
    or ``s = r²``), so the quantiles are exact."""
    a, b, fixed, orient, q = _entries(g)
    total = float(q.sum())
    if not (total > 0):
        raise ValueError("the flow has no inflow through the material's boundary: no streamlines to seed "
                         "(a flow at rest, or no free surface)")
    cum = np.concatenate([[0.0], np.cumsum(q)])
    target = (np.arange(n) + 0.5) / n * total
    k = np.clip(np.searchsorted(cum, target, side="right") - 1, 0, len(q) - 1)
    frac = np.clip((target - cum[k]) / q[k], 0.0, 1.0)
    along = a[k] + frac * (b[k] - a[k])
    horiz = orient[k] == 0
    xs = np.where(horiz, np.sqrt(along) if g.axisymmetric else along, fixed[k])
    ys = np.where(horiz, fixed[k], along)
    return xs, ys, total


def pollock(face_ux: Any, face_uy: Any, cell: float, origin: tuple[float, float], x: Any, y: Any,
            material: Any = None, axisymmetric: bool = False, t_max: float = math.inf,
            max_crossings: int | None = None) -> dict[str, Any]:
    """Pollock's exact cell-by-cell tracing of points through a face velocity.

    The points move downstream until they leave the ``material``. In each cell ``u_x`` is linear in ``x`` between its faces and ``u_y`` in
    ``y`` (``axisymmetric``: ``2 r u_r`` linear in ``s = r²``, the exactly
    divergence-free interpolation of the cylindrical metric), so the exit time and point
    are closed-form: ``t = ln(v_exit / v_p) / b`` (theory §13).

    Parameters
    ----------
    face_ux : array_like
        ``u_x`` on the vertical faces ``(ny, nx+1)``, finite.
    face_uy : array_like
        ``u_y`` on the horizontal faces ``(ny+1, nx)``, finite.
    cell : float
        Cell size (d), > 0.
    origin : tuple of float
        The grid's lower-left corner ``(x, y)`` (d; ``x >= 0`` when axisymmetric).
    x, y : array_like
        The points (d), equal-length 1D, on the grid.
    material : array_like of bool, optional
        The material cells ``(ny, nx)``; default all.
    axisymmetric : bool, default False
        ``(r, z)``: ``x`` is the radius.
    t_max : float, default math.inf
        Points still in the material at this time are stalled (> 0).
    max_crossings : int, optional
        Points still in the material after this many cell crossings are stalled
        (>= 1; default ``20 (nx + ny)``).

    Returns
    -------
    dict
        ``time`` (travel time; for a stalled point the time it had travelled),
        ``exit_x``, ``exit_y`` (where it left, or stalled), ``stalled`` (not out by
        ``t_max`` or ``max_crossings`` cell crossings, or at a stagnation point),
        ``crossings`` per point, and ``paths``: per point the ``(k, 2)`` array of its
        cell-crossing points.

    Raises
    ------
    ValueError
        If the face arrays' shapes do not match or are not finite, ``cell``, ``origin``,
        ``t_max`` or ``max_crossings`` is out of range, ``material`` does not fit, or a
        point is off the grid.

    Examples
    --------
    >>> import numpy as np
    >>> fx, fy = np.zeros((4, 3)), np.full((5, 2), -0.5)       # uniform u = (0, -0.5)
    >>> out = pollock(fx, fy, 1.0, (0.0, 0.0), [0.5, 1.2], [4.0, 4.0])
    >>> out["time"].tolist(), out["exit_y"].tolist()            # height / speed
    ([8.0, 8.0], [0.0, 0.0])
    """
    fx = np.asarray(face_ux, dtype=np.float64)
    fy = np.asarray(face_uy, dtype=np.float64)
    if fx.ndim != 2 or fy.ndim != 2 or fy.shape != (fx.shape[0] + 1, fx.shape[1] - 1) or min(fy.shape) < 1:
        raise ValueError(f"invalid face_ux, face_uy: shapes {fx.shape}, {fy.shape}, allowed (ny, nx+1), (ny+1, nx)")
    if not (np.all(np.isfinite(fx)) and np.all(np.isfinite(fy))):
        raise ValueError("invalid face_ux, face_uy: non-finite values; allowed finite numbers")
    ny, nx = fy.shape[0] - 1, fy.shape[1]
    h = float(cell)
    if not (math.isfinite(h) and h > 0):
        raise ValueError(f"invalid cell = {cell}: allowed a finite cell size > 0")
    ox, oy = (float(v) for v in origin)
    if not (math.isfinite(ox) and math.isfinite(oy)) or (axisymmetric and ox < 0):
        raise ValueError(f"invalid origin = {origin}: allowed finite (x, y){', x >= 0 (r)' if axisymmetric else ''}")
    mat = np.ones((ny, nx), dtype=bool) if material is None else np.asarray(material, dtype=bool)
    if mat.shape != (ny, nx):
        raise ValueError(f"invalid material: shape {mat.shape}, allowed {(ny, nx)}")
    px, py = np.atleast_1d(np.asarray(x, dtype=np.float64)).copy(), np.atleast_1d(np.asarray(y, dtype=np.float64)).copy()
    if px.shape != py.shape or px.ndim != 1 or not (np.all(np.isfinite(px)) and np.all(np.isfinite(py))):
        raise ValueError("invalid x, y: allowed equal-length 1-d arrays of finite positions")
    t_max = float(t_max)
    if not t_max > 0:
        raise ValueError(f"invalid t_max = {t_max}: allowed a time > 0")
    cap = 20 * (nx + ny) if max_crossings is None else int(max_crossings)
    if cap < 1:
        raise ValueError(f"invalid max_crossings = {max_crossings}: allowed an integer >= 1")
    xf = ox + np.arange(nx + 1) * h
    yf = oy + np.arange(ny + 1) * h
    if np.any((px < xf[0]) | (px > xf[-1]) | (py < yf[0]) | (py > yf[-1])):
        raise ValueError(f"invalid x, y: allowed points on the grid, x in [{xf[0]}, {xf[-1]}], y in [{yf[0]}, {yf[-1]}] (d)")
    if axisymmetric:  # Pollock in s = r² with the 'velocity' ds/dt = 2 r u_r
        Xf, VX = xf**2, 2.0 * xf[None, :] * fx
        PX = px**2
    else:
        Xf, VX, PX = xf, fx, px
    n = len(px)
    tol = 1e-9 * h

    # the cell of each point: the one containing it downstream (a point on a face goes
    # to the material side the flow enters)
    def locate(X: Array, Y: Array) -> tuple[NDArray[np.int64], NDArray[np.int64]]:
        xx = np.sqrt(np.maximum(X, 0.0)) if axisymmetric else X
        i = np.floor((xx - ox) / h).astype(np.int64)
        j = np.floor((Y - oy) / h).astype(np.int64)
        return np.clip(i, 0, nx - 1), np.clip(j, 0, ny - 1)

    i, j = locate(PX, py)
    # a seed on a face of the material's boundary: the material cell beside it (below a
    # top face, left of a right face)
    on_y = np.abs(py - (oy + j * h)) <= tol
    down = on_y & ~mat[j, i] & (j > 0) & mat[np.maximum(j - 1, 0), i]
    j = np.where(down, j - 1, j)
    xx = np.sqrt(np.maximum(PX, 0.0)) if axisymmetric else PX
    on_x = np.abs(xx - (ox + i * h)) <= tol
    back = on_x & ~mat[j, i] & (i > 0) & mat[j, np.maximum(i - 1, 0)]
    i = np.where(back, i - 1, i)
    time = np.zeros(n)
    stalled = np.zeros(n, dtype=bool)
    active = mat[j, i].copy()
    stalled |= ~active  # seeded outside the material
    crossings = np.zeros(n, dtype=np.int64)
    paths: list[list[tuple[float, float]]] = [[(float(px[k]), float(py[k]))] for k in range(n)]
    X, Y = PX.copy(), py.copy()

    def exit_time(p: Array, lo: Array, hi: Array, v0: Array, v1: Array) -> tuple[Array, Array, Array, Array]:
        """Time to the face the point moves to, the side (+1 hi, -1 lo), the slope and
        the point's velocity."""
        b = (v1 - v0) / (hi - lo)
        vp = v0 + b * (p - lo)
        side = np.where(vp > 0, 1, np.where(vp < 0, -1, 0))
        target = np.where(side > 0, hi, lo)
        vt = np.where(side > 0, v1, v0)
        with np.errstate(divide="ignore", invalid="ignore"):
            ok = (side != 0) & (vt * vp > 0)
            q = b * (target - p) / np.where(vp == 0, 1.0, vp)
            lq = np.where(np.abs(q) > 1e-8, np.log1p(np.maximum(q, -1 + 1e-300)) / np.where(q == 0, 1.0, q), 1.0 - 0.5 * q)
            t = np.where(ok, (target - p) / np.where(vp == 0, 1.0, vp) * lq, np.inf)
        return np.maximum(t, 0.0), side, b, vp

    def advance(p: Array, b: Array, vp: Array, dt: Array) -> Array:
        bt = b * dt
        with np.errstate(over="ignore", invalid="ignore"):
            g = np.where(np.abs(bt) > 1e-12, np.expm1(bt) / np.where(b == 0, 1.0, b), dt * (1 + 0.5 * bt))
        return p + vp * g

    while active.any():
        k = np.nonzero(active)[0]
        ik, jk = i[k], j[k]
        tx, sx, bx, vx = exit_time(X[k], Xf[ik], Xf[ik + 1], VX[jk, ik], VX[jk, ik + 1])
        ty, sy, by, vy = exit_time(Y[k], yf[jk], yf[jk + 1], fy[jk, ik], fy[jk + 1, ik])
        dt = np.minimum(tx, ty)
        dead = ~np.isfinite(dt) | (time[k] + dt > t_max)
        stalled[k[dead]] = True
        active[k[dead]] = False
        live = ~dead
        k, dt = k[live], dt[live]
        if not len(k):
            break
        tx, sx, bx, vx, ty, sy, by, vy = (a[live] for a in (tx, sx, bx, vx, ty, sy, by, vy))
        ik, jk = i[k], j[k]
        hitx = tx <= dt * (1 + 1e-12)
        hity = ty <= dt * (1 + 1e-12)
        nX = np.where(hitx, np.where(sx > 0, Xf[ik + 1], Xf[ik]), advance(X[k], bx, vx, dt))
        nY = np.where(hity, np.where(sy > 0, yf[jk + 1], yf[jk]), advance(Y[k], by, vy, dt))
        lo_x, hi_x = Xf[ik], Xf[ik + 1]
        nX = np.clip(nX, np.minimum(lo_x, hi_x), np.maximum(lo_x, hi_x))
        nY = np.clip(nY, yf[jk], yf[jk + 1])
        X[k], Y[k] = nX, nY
        time[k] += dt
        crossings[k] += 1
        ni = ik + np.where(hitx, sx, 0)
        nj = jk + np.where(hity, sy, 0)
        inside = (ni >= 0) & (ni < nx) & (nj >= 0) & (nj < ny)
        inside[inside] = mat[nj[inside], ni[inside]]
        i[k] = np.clip(ni, 0, nx - 1)
        j[k] = np.clip(nj, 0, ny - 1)
        xs = np.sqrt(np.maximum(nX, 0.0)) if axisymmetric else nX
        for kk, a, c in zip(k.tolist(), xs.tolist(), nY.tolist()):
            paths[kk].append((a, c))
        active[k[~inside]] = False
        over = crossings[k] >= cap
        stalled[k[inside & over]] = True
        active[k[inside & over]] = False
    ex = np.sqrt(np.maximum(X, 0.0)) if axisymmetric else X
    return {"time": time, "exit_x": ex, "exit_y": Y, "stalled": stalled, "crossings": crossings,
            "paths": [np.array(p) for p in paths]}


def _rk4(g: _Grid, x: Array, y: Array, t_max: float, step: float, until_y: float = -math.inf) -> dict[str, Any]:
    """RK4 through the bilinear interpolation of the cell-centred ``u`` (material cells;
    beyond the material the nearest material value), downstream until the point leaves
    the material or falls below ``until_y``; the exit time is interpolated linearly
    within the last step."""
    h = g.cell
    ny, nx = g.ny, g.nx
    xc = g.x0 + (np.arange(nx) + 0.5) * h
    yc = g.y0 + (np.arange(ny) + 0.5) * h
    ux, uy = (np.where(g.material, g.u[c], 0.0) for c in (0, 1))

    def vel(px: Array, py: Array) -> tuple[Array, Array]:
        fi = np.clip((px - xc[0]) / h, 0.0, nx - 1.0)
        fj = np.clip((py - yc[0]) / h, 0.0, ny - 1.0)
        i0 = np.minimum(np.floor(fi).astype(np.int64), max(nx - 2, 0))
        j0 = np.minimum(np.floor(fj).astype(np.int64), max(ny - 2, 0))
        i1, j1 = np.minimum(i0 + 1, nx - 1), np.minimum(j0 + 1, ny - 1)
        a, b = fi - i0, fj - j0
        out = []
        for f in (ux, uy):
            out.append((1 - a) * (1 - b) * f[j0, i0] + a * (1 - b) * f[j0, i1] + (1 - a) * b * f[j1, i0] + a * b * f[j1, i1])
        return out[0], out[1]

    def inside(px: Array, py: Array) -> NDArray[np.bool_]:
        i = np.floor((px - g.x0) / h).astype(np.int64)
        j = np.floor((py - g.y0) / h).astype(np.int64)
        ok = (i >= 0) & (i < nx) & (j >= 0) & (j < ny)
        ok[ok] = g.material[j[ok], i[ok]]
        return ok

    n = len(x)
    px, py = x.copy(), y - 1e-9 * h  # seeds on the surface face: just inside
    time = np.zeros(n)
    stalled = ~inside(px, py)
    active = ~stalled
    paths: list[list[tuple[float, float]]] = [[(float(x[k]), float(y[k]))] for k in range(n)]
    max_steps = int(20 * (nx + ny) / step)  # a path of 20 (nx + ny) cells: stalled beyond
    steps = 0
    while active.any():
        steps += 1
        if steps > max_steps:
            stalled |= active
            break
        k = np.nonzero(active)[0]
        x0_, y0_ = px[k], py[k]
        vx, vy = vel(x0_, y0_)
        sp = np.hypot(vx, vy)
        dt = step * h / np.maximum(sp, 1e-300)
        dead = (sp < 1e-14) | (time[k] + dt > t_max)
        stalled[k[dead]] = True
        active[k[dead]] = False
        live = ~dead
        k = k[live]
        dt, x0_, y0_, vx, vy = dt[live], x0_[live], y0_[live], vx[live], vy[live]
        if not len(k):
            break
        k2 = vel(x0_ + 0.5 * dt * vx, y0_ + 0.5 * dt * vy)
        k3 = vel(x0_ + 0.5 * dt * k2[0], y0_ + 0.5 * dt * k2[1])
        k4 = vel(x0_ + dt * k3[0], y0_ + dt * k3[1])
        nx_ = x0_ + dt / 6 * (vx + 2 * k2[0] + 2 * k3[0] + k4[0])
        ny_ = y0_ + dt / 6 * (vy + 2 * k2[1] + 2 * k3[1] + k4[1])
        ins = inside(nx_, ny_)
        out = ~ins | (ny_ < until_y)
        # the exit through a horizontal line (the orifice, y = y0 of a cell row, or
        # until_y) by linear interpolation of the last step; other exits at the step's end
        frac = np.ones(len(k))
        jb = np.floor((y0_ - g.y0) / h)
        ybot = np.maximum(g.y0 + jb * h, until_y)
        with np.errstate(divide="ignore", invalid="ignore"):
            f = (y0_ - ybot) / (y0_ - ny_)
        cross = out & (ny_ < ybot) & np.isfinite(f)
        frac[cross] = np.clip(f[cross], 0.0, 1.0)
        ex, ey = x0_ + frac * (nx_ - x0_), y0_ + frac * (ny_ - y0_)
        px[k], py[k] = np.where(out, ex, nx_), np.where(out, ey, ny_)
        time[k] += np.where(out, frac * dt, dt)
        for kk, a, c in zip(k.tolist(), px[k].tolist(), py[k].tolist()):
            paths[kk].append((a, c))
        active[k[out]] = False
    return {"time": time, "exit_x": px, "exit_y": py, "stalled": stalled, "paths": [np.array(p) for p in paths]}


def _spearman(a: Array, b: Array) -> float:
    """Spearman's rank correlation (average ranks for ties); nan for fewer than 3 points
    or a constant variable."""
    if len(a) < 3:
        return float("nan")

    def rank(v: Array) -> Array:
        order = np.argsort(v, kind="mergesort")
        r = np.empty(len(v))
        r[order] = np.arange(len(v), dtype=np.float64)
        for val in np.unique(v):  # average ties
            m = v == val
            if m.sum() > 1:
                r[m] = r[m].mean()
        return r

    ra, rb = rank(a), rank(b)
    sa, sb = ra.std(), rb.std()
    if sa == 0 or sb == 0:
        return float("nan")
    return float(np.mean((ra - ra.mean()) * (rb - rb.mean())) / (sa * sb))


@dataclass(repr=False)
class ResidenceTimes(Result):
    """Streamlines from the free surface to the orifice, their travel times and the RTD.

    The residence-time distribution (RTD) of the discharge (theory §13), made by
    :func:`residence_times`; each parameter is kept as the attribute of the same name.

    Parameters
    ----------
    seed_x, seed_y : numpy.ndarray
        Seed positions on the surface (d; ``x = r`` in ``(r, z)``).
    time : numpy.ndarray
        Travel time per streamline, in d per velocity unit (stalled: the time it had
        travelled when it stalled).
    weight : numpy.ndarray
        Each streamline's share of the discharge (all ``1/n``: flux-weighted seeds).
    stalled : numpy.ndarray of bool
        Streamlines that did not reach the orifice by ``t_max``.
    exit_x, exit_y : numpy.ndarray
        Where each left the material (d; stalled: where it stalled).
    paths : list of numpy.ndarray
        Per streamline its ``(k, 2)`` polyline (cell crossings; RK4 steps for ``u``).
    bin_edges : numpy.ndarray
        The RTD's time bins.
    E : numpy.ndarray
        The RTD density on them (``∫ E dt = 1`` over the streamlines that arrived).
    F : numpy.ndarray
        The cumulative distribution at the right edges (``F(∞) = 1 -
        stalled_fraction`` of the whole discharge).
    discharge : float
        The inflow ``Q`` (d² per time unit; per radian in ``(r, z)``).
    volume : float
        The material volume ``V`` (per radian in ``(r, z)``).
    field : str
        The velocity traced, ``"u_star"`` or ``"u"``.
    axisymmetric : bool
        Whether the flow is axisymmetric ``(r, z)``.
    t_max : float
        The time after which a streamline is stalled.
    preset : str
        The flow's preset.
    params : object
        The flow's parameters.

    Examples
    --------
    >>> import sfr
    >>> rt = sfr.Silo(width=20, height=20, cell=1).solve().residence_times(streamlines=20)
    >>> rt.time.shape, rt.E.shape, bool(rt.stalled.any())
    ((20,), (40,), False)
    """

    seed_x: Array
    seed_y: Array
    time: Array
    weight: Array
    stalled: NDArray[np.bool_]
    exit_x: Array
    exit_y: Array
    paths: list[Array]
    bin_edges: Array
    E: Array
    F: Array
    discharge: float
    volume: float
    field: str
    axisymmetric: bool
    t_max: float
    preset: str
    params: Any

    # scalar diagnostics ----------------------------------------------------------------
    @property
    def stalled_fraction(self) -> float:
        """Share of the discharge on stalled streamlines.

        Examples
        --------
        >>> import sfr
        >>> rt = sfr.Silo(width=20, height=20, cell=1).solve().residence_times(streamlines=20)
        >>> rt.stalled_fraction
        0.0
        """
        return float(self.weight[self.stalled].sum())

    @property
    def mean_time(self) -> float:
        """Flux-weighted mean travel time of the streamlines that arrived (``nan`` if none).

        Examples
        --------
        >>> import sfr
        >>> rt = sfr.Silo(width=20, height=20, cell=1).solve().residence_times(streamlines=20)
        >>> round(rt.mean_time / rt.volume_over_discharge, 2)    # -> 1 (V/Q) with more streamlines
        0.94
        """
        ok = ~self.stalled
        if not ok.any():
            return float("nan")
        return float(np.sum(self.weight[ok] * self.time[ok]) / np.sum(self.weight[ok]))

    @property
    def volume_over_discharge(self) -> float:
        """``V/Q``: the mean residence time of a divergence-free steady flow.

        Of one all of whose streamlines reach the outlet.

        Examples
        --------
        >>> import sfr
        >>> rt = sfr.Silo(width=20, height=20, cell=1).solve().residence_times(streamlines=20)
        >>> round(rt.volume_over_discharge, 3)    # 400 d² over the orifice's 4 d
        100.0
        """
        return self.volume / self.discharge

    @property
    def rank_correlation(self) -> float:
        """Spearman's rank correlation between the seed's distance from the axis and the arrival time.

        The distance is ``|x|`` in the plane, ``r`` in ``(r, z)``, over the streamlines
        that arrived: near 1 for core flow (the centre first), near 0 or ``nan`` (all
        equal) for first-in-first-out.

        Examples
        --------
        >>> import sfr
        >>> rt = sfr.Silo(width=20, height=20, cell=1).solve().residence_times(streamlines=20)
        >>> rt.rank_correlation > 0.5     # the centre first
        True
        """
        ok = ~self.stalled
        d = self.seed_x if self.axisymmetric else np.abs(self.seed_x)
        return _spearman(d[ok], self.time[ok])

    @property
    def spread(self) -> float:
        """Relative spread of arrival times.

        The flux-weighted standard deviation over the mean (0 for a plug:
        first-in-first-out; ``nan`` if none arrived).

        Examples
        --------
        >>> import sfr
        >>> rt = sfr.Silo(width=20, height=20, cell=1).solve().residence_times(streamlines=20)
        >>> rt.spread > 0.1
        True
        """
        ok = ~self.stalled
        if not ok.any():
            return float("nan")
        w = self.weight[ok] / self.weight[ok].sum()
        m = float(np.sum(w * self.time[ok]))
        return float(math.sqrt(max(float(np.sum(w * (self.time[ok] - m) ** 2)), 0.0)) / m)

    def ordering(self) -> str:
        """The flow's ordering from the arrival times.

        Returns
        -------
        str
            ``"first-in-first-out"`` when the arrival times spread by less than 10 % of
            their mean, else ``"core flow"`` when the centre arrives first (rank
            correlation > 0.5), else ``"mixed"``.

        Examples
        --------
        >>> import sfr
        >>> rt = sfr.Silo(width=20, height=20, cell=1).solve().residence_times(streamlines=20)
        >>> rt.ordering()
        'core flow'
        """
        if self.spread < 0.1:
            return "first-in-first-out"
        rc = self.rank_correlation
        return "core flow" if rc > 0.5 else "mixed"

    def cdf(self, t: Any) -> Array:
        """The exact cumulative distribution of the streamlines' travel times.

        Parameters
        ----------
        t : float or array_like
            Times (d per velocity unit).

        Returns
        -------
        numpy.ndarray
            The share of the discharge that has left by ``t`` (stalled streamlines
            never), of the shape of ``t``.

        Examples
        --------
        >>> import sfr
        >>> rt = sfr.Silo(width=20, height=20, cell=1).solve().residence_times(streamlines=20)
        >>> rt.cdf([0.0, 1e9]).round(12).tolist()
        [0.0, 1.0]
        """
        tt = np.asarray(t, dtype=np.float64)
        t_ok, w_ok = self.time[~self.stalled], self.weight[~self.stalled]
        order = np.argsort(t_ok)
        ts, cw = t_ok[order], np.cumsum(w_ok[order])
        k = np.searchsorted(ts, tt, side="right")
        return np.where(k > 0, cw[np.maximum(k - 1, 0)], 0.0)

    # the Result interface --------------------------------------------------------------
    def to_dataset(self) -> xr.Dataset:
        """The streamlines and the RTD as a Dataset.

        Returns
        -------
        xarray.Dataset
            The streamlines (``streamline``: seeds, travel times, weights, stalled,
            exits), the RTD on ``time_bin`` (``E``, ``F``; the bin edges
            ``rtd_bin_edges`` on ``time_bin_edge``), the scalars as 0-d variables; times
            in units ``"1"`` (d per velocity unit, stated in ``long_name`` and the
            ``time_scale`` attribute).

        Examples
        --------
        >>> import sfr
        >>> rt = sfr.Silo(width=20, height=20, cell=1).solve().residence_times(streamlines=20)
        >>> ds = rt.to_dataset()
        >>> ds.sizes["streamline"], ds.sizes["time_bin"]
        (20, 40)
        """
        n = len(self.time)
        centres = 0.5 * (self.bin_edges[1:] + self.bin_edges[:-1])
        x_name = "r" if self.axisymmetric else "x"
        coords = {
            "streamline": coord("streamline", np.arange(n, dtype=np.int64),
                                description="streamline index (seeds in order along the surface)"),
            "time_bin": coord("time_bin", centres, description=f"centre of the RTD time bin, {_TIME}"),
            "component": coord("component", np.array(["r", "z"] if self.axisymmetric else ["x", "y"])),
        }
        counts = np.array([len(p) for p in self.paths], dtype=np.int64)
        flat = np.concatenate([np.asarray(p, dtype=np.float64).reshape(-1, 2) for p in self.paths]) if self.paths \
            else np.zeros((0, 2))
        count = var(("streamline",), counts, "1", "points on each streamline's polyline (ragged: path_xy)")
        count.attrs["sfr_sample_dimension"] = "path_point"  # ragged, as CF 9.3 lays it out (not a CF feature type)
        data = {
            f"seed_{x_name}": var(("streamline",), self.seed_x, "d", f"seed position {x_name} on the free surface"),
            "seed_z" if self.axisymmetric else "seed_y": var(("streamline",), self.seed_y, "d", "seed height"),
            "travel_time": var(("streamline",), self.time, "1",
                               f"travel time from the surface to the orifice, {_TIME} (stalled: the time travelled)"),
            "weight": var(("streamline",), self.weight, "1", "share of the discharge carried by the streamline"),
            "stalled": var(("streamline",), self.stalled, "1", "1 if the streamline did not reach the orifice by t_max"),
            f"exit_{x_name}": var(("streamline",), self.exit_x, "d", "where the streamline left the material (or stalled)"),
            "path_count": count,
            "path_xy": var(("path_point", "component"), flat, "d",
                           "streamline polylines, one after the other (ragged: path_count)"),
            "rtd_bin_edges": var(("time_bin_edge",), self.bin_edges, "1", f"RTD bin edges, {_TIME}"),
            "E": var(("time_bin",), self.E, "1", f"residence-time density of the discharge, per time unit ({_TIME}); "
                     "integrates to 1 over the arrived streamlines"),
            "F": var(("time_bin",), self.F, "1", "cumulative share of the discharge arrived by the right bin edge"),
            "mean_residence_time": var((), self.mean_time, "1", f"flux-weighted mean travel time, {_TIME}"),
            "volume_over_discharge": var((), self.volume_over_discharge, "1", f"V/Q, {_TIME}"),
            "stalled_fraction": var((), self.stalled_fraction, "1", "share of the discharge on stalled streamlines"),
            "rank_correlation": var((), self.rank_correlation, "1",
                                    "Spearman correlation of seed distance from the axis and arrival time"),
            "time_spread": var((), self.spread, "1", "flux-weighted std of the travel times over their mean"),
        }
        params = {"field": self.field, "streamlines": n, "t_max": self.t_max,
                  "frame": "axisymmetric" if self.axisymmetric else "planar"}
        extra = {"flow_preset": self.preset, "ordering": self.ordering(),
                 "time_scale": "d / (velocity unit of the flow): for the silo, the time a grain at the mean exit "
                               "speed of u* takes to move one d", "discharge": self.discharge, "volume": self.volume}
        return dataset(data, coords, "residence-times", params, extra)

    def summary(self) -> dict[str, Any]:
        """A JSON-ready summary of the residence times.

        Returns
        -------
        dict
            The mean residence time against ``V/Q``, the spread, the ordering, the
            stalled share, the extremes of the travel times.

        Examples
        --------
        >>> import sfr
        >>> rt = sfr.Silo(width=20, height=20, cell=1).solve().residence_times(streamlines=20)
        >>> s = rt.summary()
        >>> s["streamlines"], s["ordering"], round(s["mean_over_V_Q"], 2)
        (20, 'core flow', 0.94)
        """
        ok = ~self.stalled
        return {
            "preset": "residence-times", "flow": self.preset, "field": self.field, "streamlines": int(len(self.time)),
            "mean_residence_time": self.mean_time, "volume_over_discharge": self.volume_over_discharge,
            "mean_over_V_Q": self.mean_time / self.volume_over_discharge,
            "min_time": float(self.time[ok].min()) if ok.any() else float("nan"),
            "median_time": float(np.median(self.time[ok])) if ok.any() else float("nan"),
            "max_time": float(self.time[ok].max()) if ok.any() else float("nan"),
            "time_spread": self.spread, "rank_correlation": self.rank_correlation, "ordering": self.ordering(),
            "stalled": int(self.stalled.sum()), "stalled_fraction": self.stalled_fraction,
            "units": "times in d per velocity unit of the flow",
        }

    def _figure(self, **options: Any) -> Any:
        no_options(options)
        from .plot import _pyplot

        fig, axes = _pyplot().subplots(1, 2, figsize=(9.5, 4.2))
        self._draw(axes[0])
        self.rtd_axes(axes[1])
        fig.tight_layout()
        return fig

    def _draw(self, ax: Any, cmap: str = "viridis", **options: Any) -> None:
        """The streamlines coloured by their travel time (stalled ones grey, dashed)."""
        no_options(options)
        import matplotlib.pyplot as plt
        from matplotlib.collections import LineCollection

        ok = ~self.stalled
        t = self.time[ok]
        lo, hi = (float(t.min()), float(t.max())) if ok.any() else (0.0, 1.0)
        norm = plt.Normalize(lo, hi if hi > lo else lo + 1.0)
        segs = [p for p, s in zip(self.paths, self.stalled) if not s]
        lc = LineCollection(segs, cmap=cmap, norm=norm, linewidths=0.8)
        lc.set_array(t)
        ax.add_collection(lc)
        for p, s in zip(self.paths, self.stalled):
            if s:
                ax.plot(p[:, 0], p[:, 1], color="0.6", lw=0.6, ls="--")
        allp = np.concatenate(self.paths) if self.paths else np.zeros((1, 2))
        ax.set_xlim(float(allp[:, 0].min()) - 0.5, float(allp[:, 0].max()) + 0.5)
        ax.set_ylim(float(allp[:, 1].min()) - 0.5, float(allp[:, 1].max()) + 0.5)
        ax.set_aspect("equal")
        ax.set_xlabel("r (d)" if self.axisymmetric else "x (d)")
        ax.set_ylabel("z (d)" if self.axisymmetric else "y (d)")
        ax.figure.colorbar(lc, ax=ax, label="travel time (d / velocity unit)", shrink=0.8)
        ax.set_title(f"{self.preset}: streamlines ({self.ordering()})", fontsize=9)

    def rtd_axes(self, ax: Any, label: str | None = None, **kw: Any) -> Any:
        """Draw the RTD ``E(t)`` as a step histogram, with ``V/Q`` and the mean marked.

        Parameters
        ----------
        ax : matplotlib.axes.Axes
            The axes drawn into.
        label : str, optional
            The histogram's legend label; default ``"continuum (<field>)"``.
        **kw
            Passed to ``ax.stairs``.

        Returns
        -------
        matplotlib.axes.Axes
            ``ax``.

        Examples
        --------
        >>> import matplotlib.figure, sfr
        >>> rt = sfr.Silo(width=20, height=20, cell=1).solve().residence_times(streamlines=20)
        >>> ax = matplotlib.figure.Figure().subplots()
        >>> rt.rtd_axes(ax) is ax, ax.get_xlabel()
        (True, 'residence time (d / velocity unit)')
        """
        ax.stairs(self.E, self.bin_edges, label=label or f"continuum ({self.field})", **kw)
        ax.axvline(self.volume_over_discharge, color="k", ls=":", lw=0.8, label="V/Q")
        ax.axvline(self.mean_time, color="C3", ls="--", lw=0.8, label="mean")
        ax.set_xlabel("residence time (d / velocity unit)")
        ax.set_ylabel("E(t)")
        ax.legend(fontsize=7)
        return ax


def _rtd(time: Array, weight: Array, stalled: NDArray[np.bool_], bins: Any) -> tuple[Array, Array, Array]:
    """The RTD density and cumulative on ``bins`` (an int: that many equal bins over the
    arrived times; or the edges)."""
    ok = ~stalled
    t = time[ok]
    w = weight[ok]
    if isinstance(bins, (int, np.integer)) and not isinstance(bins, bool):
        if bins < 1:
            raise ValueError(f"invalid bins = {bins}: allowed an integer >= 1 or increasing edges")
        lo, hi = (float(t.min()), float(t.max())) if len(t) else (0.0, 1.0)
        if hi - lo <= 1e-9 * max(abs(hi), 1e-300):  # one time (a plug): a bin around it
            lo, hi = lo * (1 - 1e-6) - 1e-300, hi * (1 + 1e-6) + 1e-300
        edges = np.linspace(lo, hi, int(bins) + 1)
    else:
        edges = np.asarray(bins, dtype=np.float64)
        if edges.ndim != 1 or len(edges) < 2 or not np.all(np.isfinite(edges)) or np.any(np.diff(edges) <= 0):
            raise ValueError("invalid bins: allowed an integer >= 1 or at least 2 finite increasing edges")
    hist, _ = np.histogram(t, bins=edges, weights=w)
    total = float(w.sum())
    E = hist / (total * np.diff(edges)) if total > 0 else np.zeros(len(edges) - 1)
    below = float(w[t < edges[0]].sum())
    F = (below + np.cumsum(hist)) / 1.0  # share of the whole discharge (weights sum to 1)
    return edges, E, F


def _checked(flow: Any, field: str, step: Any) -> tuple[Any, float]:
    """The flow's grid, with ``field`` and the RK4 ``step`` checked (one place for both
    tracers' entry points)."""
    g = _grid(flow)
    if field not in ("u_star", "u"):
        raise ValueError(f"invalid field = {field!r}: allowed 'u_star' or 'u'")
    if field == "u" and g.axisymmetric:
        raise ValueError("invalid field = 'u' on an axisymmetric flow: allowed 'u_star' (the RK4 tracer is planar)")
    step = float(step)
    if not (0.01 <= step <= 1):
        raise ValueError(f"invalid step = {step}: allowed [0.01, 1] (cells per RK4 step)")
    return g, step


def residence_times(flow: Any, streamlines: int = 200, field: str = "u_star", t_max: float | None = None,
                    bins: Any = 40, step: float = 0.25) -> ResidenceTimes:
    """Streamlines of a steady flow, their travel times and the residence-time distribution.

    From the free surface to the orifice; the RTD of the discharge (theory §13).

    Parameters
    ----------
    flow : SiloResult, Flow or object
        A :class:`sfr.SiloResult` or :class:`sfr.Flow` (planar or axisymmetric), or
        any object with ``face_ux``, ``face_uy``, ``x``, ``y``, ``cell`` (and optionally
        ``material``, ``axisymmetric``, ``u``).
    streamlines : int, default 200
        Number of streamlines (1..100000), seeded at equal shares of the inflow
        (flux-weighted; in ``(r, z)`` the inflow per radian ``u_z r dr``).
    field : {"u_star", "u"}, default "u_star"
        The face velocity ``"u_star"`` (exactly divergence-free, traced exactly by
        Pollock's method) or the convolved ``"u"`` (RK4 on its bilinear interpolation;
        not divergence-free near the voids; planar flows only).
    t_max : float, optional
        Streamlines still in the material at this time are stalled (d per velocity
        unit, finite, > 0); default ``50 V/Q``.
    bins : int or array_like, default 40
        The RTD's bins: a number (>= 1) of equal bins over the arrival times, or at
        least 2 increasing edges.
    step : float, default 0.25
        The RK4 step as a fraction of a cell at the local speed (``field="u"``; in
        ``[0.01, 1]``).

    Returns
    -------
    ResidenceTimes
        The streamlines, their travel times and the RTD.

    Raises
    ------
    TypeError
        If ``flow`` has no face velocity.
    ValueError
        If a parameter is outside its range above, ``field="u"`` on an axisymmetric
        flow, or the flow has no inflow to seed.

    Examples
    --------
    >>> import sfr
    >>> res = sfr.Silo(width=10, height=20, orifice=10, cell=0.5).solve()   # a uniform plug
    >>> rt = residence_times(res, streamlines=8)
    >>> round(float(rt.time.min()), 9), round(float(rt.time.max()), 9)      # height / speed
    (20.0, 20.0)
    >>> rt.ordering(), round(rt.mean_time / rt.volume_over_discharge, 9)
    ('first-in-first-out', 1.0)
    """
    if isinstance(streamlines, bool) or not isinstance(streamlines, (int, np.integer)) or not 1 <= streamlines <= 100_000:
        raise ValueError(f"invalid streamlines = {streamlines!r}: allowed an integer in [1, 100000]")
    g, step = _checked(flow, field, step)
    n = int(streamlines)
    xs, ys, q = _seeds(g, n)
    volume = g.volume()
    if t_max is None:
        t_max = 50.0 * volume / q
    t_max = float(t_max)
    if not (math.isfinite(t_max) and t_max > 0):
        raise ValueError(f"invalid t_max = {t_max}: allowed a finite time > 0")
    if field == "u_star":
        out = pollock(g.face_ux, g.face_uy, g.cell, (g.x0, g.y0), xs, ys, g.material, g.axisymmetric, t_max)
    else:
        out = _rk4(g, xs, ys, t_max, step)
    w = np.full(n, 1.0 / n)
    edges, E, F = _rtd(out["time"], w, out["stalled"], bins)
    return ResidenceTimes(seed_x=xs, seed_y=ys, time=out["time"], weight=w, stalled=out["stalled"],
                          exit_x=out["exit_x"], exit_y=out["exit_y"], paths=out["paths"], bin_edges=edges, E=E, F=F,
                          discharge=q, volume=volume, field=field, axisymmetric=g.axisymmetric, t_max=t_max,
                          preset=g.preset, params=g.params)


def travel_times(flow: Any, x: Any, y: Any, field: str = "u_star", t_max: float | None = None,
                 step: float = 0.25, until_y: float | None = None) -> dict[str, Any]:
    """Travel times from points downstream to where the flow leaves the material.

    The comparison of the Monte Carlo tracers with the continuum runs between two
    heights (theory §13.4).

    Parameters
    ----------
    flow : SiloResult, Flow or object
        A flow with a face velocity, as for :func:`residence_times`.
    x, y : array_like
        The starting points (d), equal-length 1D, finite, on the grid.
    field : {"u_star", "u"}, default "u_star"
        ``"u_star"``: Pollock on the faces; ``"u"``: RK4 on the convolved velocity.
    t_max : float, optional
        Points still in the material at this time are stalled (> 0); default ``50 V/Q``.
    step : float, default 0.25
        The RK4 step as a fraction of a cell (``field="u"``; in ``[0.01, 1]``).
    until_y : float, optional
        ``field="u"`` only: stop where the path falls below this height instead (d).

    Returns
    -------
    dict
        The keys of :func:`pollock` (``stalled`` where not out by ``t_max``).

    Raises
    ------
    TypeError
        If ``flow`` has no face velocity.
    ValueError
        If a point is not finite or off the grid, a parameter is out of range, or
        ``until_y`` is given with ``field="u_star"``.

    Examples
    --------
    >>> import sfr
    >>> res = sfr.Silo(width=10, height=20, orifice=10, cell=0.5).solve()   # plug, speed 1
    >>> travel_times(res, [0.0, 2.0], [5.0, 7.5])["time"].round(9).tolist()
    [5.0, 7.5]
    """
    g, step = _checked(flow, field, step)
    px = np.atleast_1d(np.asarray(x, dtype=np.float64))
    py = np.atleast_1d(np.asarray(y, dtype=np.float64))
    if px.shape != py.shape or px.ndim != 1 or not (np.all(np.isfinite(px)) and np.all(np.isfinite(py))):
        raise ValueError("invalid x, y: allowed equal-length 1-d arrays of finite positions")
    if t_max is None:
        a, b, _, _, q = _entries(g)
        t_max = 50.0 * g.volume() / float(q.sum()) if q.sum() > 0 else math.inf
    t_max = float(t_max)
    if not t_max > 0:
        raise ValueError(f"invalid t_max = {t_max}: allowed a time > 0")
    stop = -math.inf
    if until_y is not None:
        if field != "u":
            raise ValueError("invalid until_y with field = 'u_star': allowed only with field = 'u'")
        stop = float(until_y)
        if not math.isfinite(stop):
            raise ValueError(f"invalid until_y = {until_y}: allowed a finite height (d)")
    if field == "u_star":
        return pollock(g.face_ux, g.face_uy, g.cell, (g.x0, g.y0), px, py, g.material, g.axisymmetric, t_max)
    x1, y1 = g.x0 + g.nx * g.cell, g.y0 + g.ny * g.cell
    if np.any((px < g.x0) | (px > x1) | (py < g.y0) | (py > y1)):
        raise ValueError(f"invalid x, y: allowed points on the grid, x in [{g.x0}, {x1}], y in [{g.y0}, {y1}] (d)")
    return _rk4(g, px, py + 1e-9 * g.cell, t_max, step, stop)


def drain_crossings(drain: Any, level: float) -> tuple[NDArray[np.bool_], Array, Array]:
    """When and where each tracer of a Monte Carlo drain first falls below a level.

    Linear between the recorded frames (record every step or two for accuracy).

    Parameters
    ----------
    drain : sfr.SpotDrain
        A drain with at least 2 recorded frames.
    level : float
        The height (d), finite.

    Returns
    -------
    crossed : numpy.ndarray of bool
        Per tracer, whether it fell below ``level`` after the first frame.
    time : numpy.ndarray
        When (spot steps ``dt``).
    x : numpy.ndarray
        Where (d).

    Raises
    ------
    TypeError
        If ``drain`` is not an :class:`sfr.SpotDrain`.
    ValueError
        If ``level`` is not finite or the drain has fewer than 2 frames.

    Examples
    --------
    >>> import numpy as np, sfr
    >>> sim = sfr.SpotSimulation(sfr.Silo(width=10, height=10, cell=0.5), substeps=2)
    >>> tracers = np.stack([np.linspace(-3, 3, 8), np.full(8, 8.0)], axis=1)
    >>> d = sim.drain(300, tracers=tracers, spot_volume=0.2, record_every=2)
    >>> crossed, t, x = sfr.residence.drain_crossings(d, 4.0)
    >>> t.shape, bool(crossed.all()), bool((t > 0).all())
    ((8,), True, True)
    """
    level = float(level)
    if not math.isfinite(level):
        raise ValueError(f"invalid level = {level}: allowed a finite height (d)")
    from .montecarlo import SpotDrain

    if not isinstance(drain, SpotDrain):
        raise TypeError(f"drain must be an sfr.SpotDrain, got {type(drain).__name__}")
    P, t = np.asarray(drain.positions, dtype=np.float64), np.asarray(drain.times, dtype=np.float64)
    if len(t) < 2:
        raise ValueError(f"invalid drain: {len(t)} recorded frame(s), allowed at least 2")
    below = P[:, :, 1] < level
    a = np.argmax(below, axis=0)
    ok = below.any(axis=0) & (a > 0)
    k = np.arange(P.shape[1])
    a = np.maximum(a, 1)
    y0, y1 = P[a - 1, k, 1], P[a, k, 1]
    with np.errstate(divide="ignore", invalid="ignore"):
        f = np.where(ok, (y0 - level) / np.where(ok, y0 - y1, 1.0), 0.0)
    return ok, t[a - 1] + f * (t[a] - t[a - 1]), P[a - 1, k, 0] + f * (P[a, k, 0] - P[a - 1, k, 0])


@dataclass(repr=False)
class DrainComparison(Result):
    """Monte Carlo tracers' travel times against the continuum's (theory §13.4).

    Made by :func:`compare_drains`; each parameter is kept as the attribute of the same
    name. Times in spot steps (the continuum's d per velocity unit).

    Parameters
    ----------
    mc_time : numpy.ndarray
        Per tracer (all runs, in run order) its Monte Carlo travel time; ``inf`` where it
        was still in the silo at the end (censored).
    continuum_time : numpy.ndarray
        Per tracer the continuum's travel time from the same starting point.
    run : numpy.ndarray of int64
        Per tracer the index of its run.
    start_x, start_y : numpy.ndarray
        Per tracer where its compared path starts (d): its release point, or where it
        crossed ``y_from``.
    edges : numpy.ndarray
        The bin edges (``-inf`` and ``inf`` at the ends).
    share : numpy.ndarray, shape (runs, bins)
        Per run and bin the share of its tracers minus the share of their continuum times.
    z : numpy.ndarray
        Per bin the mean of ``share`` over runs over its standard error.
    t2, f, p_value : float
        Hotelling's ``T²`` of the first ``bins - 1`` share differences, its ``F``
        statistic and the exact ``F(bins - 1, runs - bins + 1)`` p-value.
    mean_difference, stderr : float
        Mean over runs of the mean MC minus continuum time (of ``min(T, horizon)``) and
        its standard error.
    horizon : float
        The shortest observation window of any tracer (from its start to the last
        recorded frame): a tracer whose time is not known below it (still inside, or
        observed beyond it) is censored into the last bin.
    lost : int
        Tracers pushed out through the free surface (left out).
    field : str
        The continuum velocity the travel times are integrated through.
    y_from, y_to : float or None
        The heights compared (``None``: the release, the orifice).

    See Also
    --------
    compare_drains : Makes it.
    monte_carlo_rtd : Runs the drains of a silo and compares them.

    Examples
    --------
    >>> import sfr
    >>> c = sfr.residence.monte_carlo_rtd(sfr.Silo(width=10, height=10), runs=3, tracers=16, spot_volume=0.2,
    ...                                   substeps=2, steps=60, release=4, bins=2)
    >>> c.share.shape, float(c.edges[0]), float(c.edges[-1])
    ((3, 2), -inf, inf)
    """

    mc_time: Array
    continuum_time: Array
    run: NDArray[np.int64]
    start_x: Array
    start_y: Array
    edges: Array
    share: Array
    z: Array
    t2: float
    f: float
    p_value: float
    mean_difference: float
    stderr: float
    horizon: float
    lost: int
    field: str = "u"
    y_from: float | None = None
    y_to: float | None = None

    #: number of independent runs (the rows of ``share``)
    runs: int = dataclasses.field(init=False)
    #: number of tracers compared, all runs (the length of ``mc_time``)
    tracers: int = dataclasses.field(init=False)
    #: number of censored tracers: their time is not known below the horizon (still in
    #: the silo at the end, or observed only beyond it); they are in the last bin
    censored: int = dataclasses.field(init=False)

    def __post_init__(self) -> None:
        self.runs = int(self.share.shape[0])
        self.tracers = int(len(self.mc_time))
        self.censored = int(np.sum(self.mc_time >= self.horizon))

    def per_run(self) -> list[tuple[Array, Array]]:
        """The MC and the continuum travel times of each run.

        Returns
        -------
        list of tuple of numpy.ndarray
            ``(mc_time, continuum_time)`` of run 0, 1, ...

        Examples
        --------
        >>> import numpy as np, sfr
        >>> c = sfr.residence.monte_carlo_rtd(sfr.Silo(width=10, height=10), runs=3, tracers=16, spot_volume=0.2,
        ...                                   substeps=2, steps=60, release=4, bins=2)
        >>> [len(m) for m, _ in c.per_run()] == [int(np.sum(c.run == k)) for k in range(3)]
        True
        """
        return [(self.mc_time[self.run == k], self.continuum_time[self.run == k]) for k in range(self.runs)]

    def to_dataset(self) -> xr.Dataset:
        """The comparison as a Dataset.

        Returns
        -------
        xarray.Dataset
            Per tracer (``tracer``) the two travel times, its run and whether it was
            censored (its time then the horizon); per run and bin (``run``, ``bin``) the
            share differences; per bin ``z``; the edges between the bins
            (``inner_edge``); the statistics as 0-d variables; times in units ``"1"``
            (spot steps).

        Examples
        --------
        >>> import numpy as np, sfr
        >>> c = sfr.residence.monte_carlo_rtd(sfr.Silo(width=10, height=10), runs=3, tracers=16, spot_volume=0.2,
        ...                                   substeps=2, steps=60, release=4, bins=2)
        >>> ds = c.to_dataset()
        >>> ds.sizes["run"], ds.sizes["bin"], float(ds["p_value"]) <= 1.0
        (3, 2, True)
        """
        t = "in spot step times"
        n = self.tracers
        coords = {
            "tracer": coord("tracer", np.arange(n, dtype=np.int64), description="tracer index (all runs, in run order)"),
            "run": coord("run", np.arange(self.runs, dtype=np.int64)),
            "component": coord("component", np.array(["x", "y"])),
        }
        data = {
            "mc_time": var(("tracer",), np.minimum(self.mc_time, self.horizon), "1",
                           f"Monte Carlo travel time, {t} (censored: the horizon, the time is longer)"),
            "continuum_time": var(("tracer",), self.continuum_time, "1",
                                  f"continuum travel time through {self.field} from the same point, {t}"),
            "tracer_run": var(("tracer",), self.run, "1", "run index of the tracer"),
            "start_xy": var(("tracer", "component"), np.stack([self.start_x, self.start_y], axis=1), "d",
                            "where the compared path starts (the release point, or the crossing of y_from)"),
            "censored": var(("tracer",), self.mc_time >= self.horizon, "1",
                            "1 if the tracer was still in the silo at the end"),
            "bin_edge": var(("inner_edge",), self.edges[1:-1], "1",
                            f"edges between the share bins, {t} (the first bin is below the first, the last above "
                            f"the last)"),
            "share_difference": var(("run", "bin"), self.share, "1",
                                    "share of the run's tracers in the bin minus that of their continuum times"),
            "z": var(("bin",), self.z, "1", "mean share difference over runs / its standard error"),
            "hotelling_t2": var((), self.t2, "1", "Hotelling T2 of the first bins - 1 share differences over runs"),
            "f_statistic": var((), self.f, "1", "the F statistic of T2, on (bins - 1, runs - bins + 1) dof"),
            "p_value": var((), self.p_value, "1", "p-value of the exact F test"),
            "mean_difference": var((), self.mean_difference, "1",
                                   f"mean over runs of the mean MC minus continuum time (restricted to the horizon), {t}"),
            "mean_difference_stderr": var((), self.stderr, "1", "standard error of mean_difference over runs"),
            "horizon": var((), self.horizon, "1", f"shortest time observed, {t}"),
            "lost": var((), self.lost, "1", "tracers pushed out through the free surface (left out)"),
        }
        params = {"field": self.field, "y_from": "release" if self.y_from is None else self.y_from,
                  "y_to": "orifice" if self.y_to is None else self.y_to, "bins": len(self.edges) - 1}
        return dataset(data, coords, "drain-comparison", params)

    def summary(self) -> dict[str, Any]:
        """A JSON-ready summary of the comparison.

        Returns
        -------
        dict
            That of every result (``preset``, ``parameters``, ``sizes``, the
            statistics in ``values`` with their ``units``) plus ``runs``, ``tracers``,
            ``censored``, ``bin_edges``, ``z`` and ``agrees``: whether ``p_value >= 0.01``.

        Examples
        --------
        >>> import numpy as np, sfr
        >>> c = sfr.residence.monte_carlo_rtd(sfr.Silo(width=10, height=10), runs=3, tracers=16, spot_volume=0.2,
        ...                                   substeps=2, steps=60, release=4, bins=2)
        >>> s = c.summary()
        >>> s["preset"], s["runs"], s["tracers"], sorted(s["values"])[:3]
        ('drain-comparison', 3, 48, ['f_statistic', 'horizon', 'hotelling_t2'])
        """
        out = super().summary()
        out.update({"runs": self.runs, "tracers": self.tracers, "censored": self.censored,
                    "bin_edges": [float(e) for e in self.edges[1:-1]], "z": [float(v) for v in self.z],
                    "agrees": bool(self.p_value >= 0.01)})
        return out

    def _draw(self, ax: Any, **options: Any) -> None:
        """The two cumulative distributions (MC to the horizon), the bin edges dotted."""
        no_options(options)
        m, c = np.sort(self.mc_time), np.sort(self.continuum_time)
        keep = m < self.horizon
        n = len(m)
        ax.step(m[keep], (np.arange(n) + 1)[keep] / n, where="post", color="C3",
                label=f"Monte Carlo tracers ({n}; {self.censored} still inside at the end)")
        ax.step(c, np.arange(1, n + 1) / n, where="post", color="k", ls="--",
                label=f"continuum ({self.field}, from the same points)")
        for e in self.edges[1:-1]:
            ax.axvline(e, color="0.6", lw=0.6, ls=":")
        if n:
            ax.set_xlim(float(c[0]) - 5, float(min(self.horizon, c[-1])))
        ax.set_xlabel("travel time (spot steps)")
        ax.set_ylabel("cumulative share of the tracers")
        ax.legend(fontsize=7, loc="lower right")
        ax.set_title(f"{self.runs} runs: Hotelling p = {self.p_value:.2f}; MC - continuum = "
                     f"{self.mean_difference:.2f} ± {self.stderr:.2f}", fontsize=8)


def compare_drains(flow: Any, drains: Any, y_from: float | None, y_to: float | None, bins: int = 4,
                   field: str = "u") -> DrainComparison:
    """The Monte Carlo tracers' travel times against the continuum.

    Theory §13.4: per tracer of each independent drain (same silo as ``flow``), the
    time from its crossing of ``y_from`` (d) to its crossing of ``y_to``, and the
    continuum's travel time through ``field`` from the same crossing point to ``y_to``.
    Times in spot steps: the continuum's velocity unit (the mean exit speed) is d per
    ``dt`` in the drain. The statistics are over runs (tracers of one run are
    correlated: the same spots move neighbours alike):

    - the mean difference and its standard error (restricted to the ``horizon`` when
      tracers are still in the silo at the end: the mean of ``min(T, horizon)``);
    - the distribution: ``bins`` bins at the quantiles of the continuum times (whole
      steps when ``y_to=None``: an exit recorded in step ``k`` is timed ``k + 1/2``, so a
      bin ``[a, b)`` of whole steps holds exactly the tracers that left within it, with
      no rounding error), per run the share of its tracers in each bin minus the share of
      their continuum times, and Hotelling's ``T²`` of the mean of the first ``bins - 1``
      of these differences over runs (they sum to 0) with its exact ``F`` test on
      ``(bins - 1, runs - bins + 1)`` degrees of freedom (``p_value``); ``z`` per bin for
      reading which one differs.

    Tracers pushed out through the free surface (a spot moving down displaces them up) are
    left out and counted (``lost``); tracers still in the silo at the end are in the last
    bin (``censored``), which must start before the end.

    Parameters
    ----------
    flow : sfr.SiloResult
        The continuum flow of the drains' silo.
    drains : iterable of sfr.SpotDrain
        At least ``bins`` independent drains.
    y_from : float or None
        The starting height (d); ``None``: from the drain's release
        (``SpotDrain.release``, the tracers' initial positions: released into the steady
        drain after the warm-up).
    y_to : float or None
        The final height (d), below ``y_from``; ``None``: to the orifice (the tracer's
        exit step, its midpoint ``exit_step + 0.5``).
    bins : int, default 4
        Number of bins (>= 2) of the shares.
    field : {"u", "u_star"}, default "u"
        The continuum velocity the travel times are integrated through.

    Returns
    -------
    DrainComparison
        The travel times per tracer, the share differences per run and bin, the
        statistics.

    Raises
    ------
    ValueError
        If there are fewer than ``bins`` drains (at least 2), ``bins``, ``field`` or the
        heights are out of range, a run has no tracer to compare, the continuum paths did
        not all reach ``y_to``, the drains ended before the last bin's start, two bin
        edges fall on the same whole step, two runs are the same drain, or the runs'
        share differences do not vary in every bin (no estimate of the error).

    Examples
    --------
    >>> import numpy as np, sfr
    >>> silo = sfr.Silo(width=10, height=10, cell=0.5)
    >>> sim = sfr.SpotSimulation(silo, substeps=2)
    >>> tracers = np.stack([np.linspace(-3, 3, 8), np.full(8, 8.0)], axis=1)
    >>> drains = [sim.drain(300, tracers=tracers, spot_volume=0.2, record_every=2, seed=k) for k in range(3)]
    >>> out = sfr.residence.compare_drains(silo.solve(), drains, 6.0, 2.0, bins=2)
    >>> out.runs, out.z.shape, 0.0 <= out.p_value <= 1.0
    (3, (2,), True)
    """
    runs = list(drains)
    if isinstance(bins, bool) or not isinstance(bins, (int, np.integer)) or bins < 2:
        raise ValueError(f"invalid bins = {bins!r}: allowed an integer >= 2")
    if len(runs) < max(2, int(bins)):
        raise ValueError(f"invalid drains: {len(runs)} runs, allowed at least {max(2, int(bins))} (the errors are "
                         f"over runs; Hotelling's T² of {bins} bins needs at least {bins} runs)")
    if field not in ("u", "u_star"):
        raise ValueError(f"invalid field = {field!r}: allowed 'u' or 'u_star'")
    lo = None if y_from is None else float(y_from)
    hi = None if y_to is None else float(y_to)
    if (lo is not None and not math.isfinite(lo)) or (hi is not None and not math.isfinite(hi)) or (
            lo is not None and hi is not None and not lo > hi):
        raise ValueError(f"invalid y_from = {y_from}, y_to = {y_to}: allowed finite heights with y_from > y_to "
                         f"(or None: the release, the orifice)")
    from .montecarlo import SpotDrain

    for k, d in enumerate(runs):
        if not isinstance(d, SpotDrain):
            raise TypeError(f"drains must be sfr.SpotDrain runs, got {type(d).__name__}")
        for j in range(k):  # the same drain twice would fake the error estimate
            e = runs[j]
            if e is d or (np.array_equal(e.exit_step, d.exit_step) and np.array_equal(e.positions, d.positions)):
                raise ValueError(f"invalid drains: runs {j} and {k} are the same drain; allowed independent drains "
                                 f"(different seeds)")
    mc, cont, t_end, start = [], [], [], []
    stalled = False
    lost = 0
    for k, d in enumerate(runs):
        if lo is None:
            P0 = np.asarray(d.positions, dtype=np.float64)[0]
            o1, t1, x1, y1 = np.ones(len(P0), dtype=bool), np.full(len(P0), float(d.release)), P0[:, 0], P0[:, 1]
        else:
            o1, t1, x1 = drain_crossings(d, lo)
            y1 = np.full(len(x1), lo)
        ex = np.asarray(d.exit_step)
        # a tracer pushed out through the free surface (a spot moving down displaces it up)
        # is lost: it never reaches the orifice; counted, left out
        top = (ex >= 0) & (np.asarray(d.positions)[-1, :, 1] >= d.simulation.silo.height)
        lost += int(top.sum())
        last = float(np.asarray(d.times)[-1])  # exits are known up to the last frame
        if hi is None:
            o2, t2 = ~top, np.where((ex >= d.release) & (ex + 0.5 < last), ex + 0.5, np.inf)
        else:
            o2, t2, _ = drain_crossings(d, hi)
            t2 = np.where(o2, t2, np.inf)
            o2 = ~top
        ok = o1 & o2
        if not ok.any():
            why = f"no tracer crossed y_from = {lo:g}" if lo is not None and not o1.any() else "every tracer was lost"
            raise ValueError(f"invalid drains: run {k} has no tracer to compare ({why}); allowed runs whose tracers "
                             f"start above y_from and stay in the material")
        mc.append(t2[ok] - t1[ok])
        t_end.append(float(np.min(last - t1[ok])))
        start.append(np.stack([x1[ok], y1[ok]], axis=1))
        tt = travel_times(flow, x1[ok], y1[ok], field, until_y=hi)
        stalled |= bool(np.any(tt["stalled"]))
        cont.append(tt["time"])
    allc = np.concatenate(cont)
    if stalled or len(allc) < bins:
        raise ValueError("the continuum paths from the tracers' crossings did not all reach y_to, or too few tracers")
    # exits are timed k + 1/2 and releases are whole steps; a crossing of y_from is not
    st = _share_test(mc, cont, bins, min(t_end), whole_steps=lo is None and hi is None)
    return DrainComparison(
        mc_time=np.concatenate(mc), continuum_time=allc,
        run=np.concatenate([np.full(len(m), k, dtype=np.int64) for k, m in enumerate(mc)]),
        start_x=np.concatenate(start)[:, 0], start_y=np.concatenate(start)[:, 1], edges=st["edges"],
        share=st["share"], z=st["z"], t2=st["t2"], f=st["f"], p_value=st["p_value"],
        mean_difference=st["mean_difference"], stderr=st["stderr"], horizon=st["horizon"], lost=lost, field=field,
        y_from=lo, y_to=hi)


def monte_carlo_rtd(silo: Any, runs: int = 16, tracers: int = 256, depth: float = 0.5, spot_volume: float = 0.0125,
                    substeps: int = 32, steps: int = 100, release: int = 12, bins: int = 4, field: str = "u",
                    seed: int = 0, progress: Any = None) -> DrainComparison:
    """The Spot Model's residence times against the continuum RTD of a silo.

    Theory §13.4: ``runs`` independent drains of ``silo`` (``spot_volume``,
    ``substeps``, ``steps``), each with ``tracers`` tracers at random shares of the
    inflow across the free surface (uniform in the cumulative flux of 4000 equal-flux
    streamlines of :func:`residence_times` through ``field``: the RTD's own weighting),
    ``depth`` d below it, released at step ``release`` once the spots fill the silo;
    their arrivals at the orifice against the continuum travel times from the same
    points, by :func:`compare_drains` on ``bins`` bins.

    Parameters
    ----------
    silo : sfr.Silo
        The silo (its continuum flow is solved here).
    runs : int, default 16
        Independent drains, at least ``bins``.
    tracers : int, default 256
        Tracers per drain, >= 1.
    depth : float, default 0.5
        Depth of the tracers below the free surface (d), in ``(0, height)``: a tracer on
        the surface is pushed out of the material by a spot moving down beneath it.
    spot_volume : float, default 0.0125
        Spot volume ``V_s`` (d²); the continuum limit is ``V_s -> 0``.
    substeps : int, default 32
        Substeps per spot step; the walk's time-step bias is ``O(1/substeps)``.
    steps : int, default 100
        Steps of each drain (the slowest tracers still inside are censored into the last
        bin, which must start before the end).
    release : int, default 12
        Step at which the tracers are released (the warm-up).
    bins : int, default 4
        Bins at the continuum times' quantiles.
    field : {"u", "u_star"}, default "u"
        The continuum velocity (the tracers' mean velocity is ``u``).
    seed : int, default 0
        Seed: run ``k`` uses ``seed * runs + k`` for the spots (so seeds give disjoint
        runs) and ``[seed, k]`` for the tracers' positions.
    progress : bool or callable, optional
        Progress of the drains, as :meth:`sfr.SpotSimulation.drain`.

    Returns
    -------
    DrainComparison
        The comparison.

    Raises
    ------
    TypeError
        If ``silo`` is not an :class:`sfr.Silo`.
    ValueError
        If a parameter is out of range (named), as :func:`compare_drains` and
        :meth:`sfr.SpotSimulation.drain` raise.

    Examples
    --------
    >>> import sfr
    >>> silo = sfr.Silo(width=10, height=10, cell=0.5)
    >>> c = sfr.residence.monte_carlo_rtd(silo, runs=3, tracers=16, spot_volume=0.2, substeps=2, steps=60,
    ...                                   release=4, bins=2)
    >>> c.runs, c.tracers, c.lost
    (3, 48, 0)
    """
    from .montecarlo import SpotSimulation
    from .silo import Silo

    if not isinstance(silo, Silo):
        raise TypeError(f"silo must be an sfr.Silo, got {type(silo).__name__}")
    for name, v, lo in (("runs", runs, 2), ("tracers", tracers, 1)):
        if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or v < lo:
            raise ValueError(f"invalid {name} = {v!r}: allowed an integer >= {lo}")
    h = float(silo.height)
    dep = float(depth)
    if not (0.0 < dep < h):
        raise ValueError(f"invalid depth = {depth!r}: allowed a depth below the free surface in (0, {h:g}) d")
    res = silo.solve()
    rt = res.residence_times(4000, field=field)
    order = np.argsort(rt.seed_x)
    xs, cum = rt.seed_x[order], np.cumsum(rt.weight[order]) - 0.5 * rt.weight[order]
    sim = SpotSimulation(silo, substeps=substeps)
    drains = []
    for k in range(int(runs)):
        share = np.random.default_rng([int(seed), k]).uniform(cum[0], cum[-1], int(tracers))
        points = np.stack([np.interp(share, cum, xs), np.full(int(tracers), h - dep)], axis=1)
        drains.append(sim.drain(steps, tracers=points, spot_volume=spot_volume, record_every=2,
                                seed=int(seed) * int(runs) + k,
                                release=release, progress=progress))
    return compare_drains(res, drains, None, None, bins=bins, field=field)


def _share_test(mc: list[Array], cont: list[Array], bins: int, horizon: float, whole_steps: bool) -> dict[str, Any]:
    """The statistics of :func:`compare_drains` (the fields of :class:`DrainComparison`)
    from the per-run MC and continuum times (``inf`` where an MC tracer was still in the
    silo at the end; ``horizon`` the shortest time observed). Raises ``ValueError`` if
    the drains end before the last bin's start."""
    allc = np.concatenate(cont)
    inner = np.quantile(allc, np.linspace(0.0, 1.0, bins + 1)[1:-1])
    if whole_steps:
        inner = np.round(inner)  # exits timed k + 1/2: no rounding error (compare_drains)
    if len(np.unique(inner)) < len(inner):
        raise ValueError(f"invalid bins = {bins}: the quantiles of the continuum times fall on the same whole step "
                         f"({inner.tolist()}); allowed fewer bins (or longer paths)")
    if len(inner) == 0 or not inner[-1] < horizon:
        raise ValueError(f"invalid drains: they end {horizon:.6g} dt after the start, before the last bin's start "
                         f"({inner[-1] if len(inner) else float('nan'):.6g} dt); allowed more steps")
    edges = np.concatenate([[-np.inf], inner, [np.inf]])
    diff = np.array([np.mean(np.minimum(m, horizon) - np.minimum(c, horizon)) for m, c in zip(mc, cont)])
    share = np.array([(np.histogram(m, edges)[0] - np.histogram(c, edges)[0]) / max(len(m), 1) for m, c in zip(mc, cont)])
    n_runs, k = share.shape[0], share.shape[1] - 1
    se = share.std(axis=0, ddof=1) / math.sqrt(n_runs)
    z = share.mean(axis=0) / np.where(se > 0, se, np.inf)
    m = share[:, :k].mean(axis=0)
    cov = np.atleast_2d(np.cov(share[:, :k].T))
    from scipy.stats import f as f_dist

    rank = int(np.linalg.matrix_rank(cov))
    if rank < k:  # no spread over runs in some direction: the error cannot be estimated
        raise ValueError(f"invalid drains: the share differences of the {n_runs} runs do not vary in every bin "
                         f"(their covariance has rank {rank} < {k}), so their error cannot be estimated; allowed more "
                         f"tracers per run, more runs, or fewer bins")
    t2 = float(n_runs * m @ np.linalg.solve(cov, m))
    f = (n_runs - k) / (k * (n_runs - 1)) * t2  # n_runs >= bins > k (compare_drains checks)
    p = float(f_dist.sf(f, k, n_runs - k))
    return {"mean_difference": float(diff.mean()), "stderr": float(diff.std(ddof=1) / math.sqrt(n_runs)),
            "horizon": horizon, "edges": edges, "share": share, "z": z, "t2": t2, "f": float(f), "p_value": p}