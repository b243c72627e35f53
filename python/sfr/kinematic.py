"""The Kinematic Model of Nedderman & Tüzün (theory §6), as a comparator.

Lengths in grain diameters ``d``; ``z`` is the height above a point orifice and
``b`` the kinematic (diffusion) length. The downward velocity of a point orifice is
``v = exp(-x²/(4 b z)) / sqrt(4 pi b z)`` (unit outflow).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ._result import Result, dataset, grid_coords, var
from ._validate import real_array

__all__ = ["kinematic_velocity", "fit_kinematic_b", "profile_variance", "KinematicModel", "KinematicResult"]


def _finite1(name: str, a: "NDArray[np.float64]") -> None:
    if not np.all(np.isfinite(a)):
        raise ValueError(f"invalid {name}: allowed finite values (d)")


def kinematic_velocity(x: ArrayLike, z: ArrayLike, b: float) -> NDArray[np.float64]:
    """Kinematic-Model downward velocity of a point orifice with unit outflow.

    Parameters
    ----------
    x : horizontal distance from the orifice (d).
    z : height above the orifice (d), > 0.
    b : kinematic length (d), > 0.
    """
    b = float(b)
    if not np.isfinite(b) or b <= 0:
        raise ValueError(f"invalid b = {b}: allowed a finite number > 0 (d)")
    xa = real_array("x", x)
    za = real_array("z", z)
    if np.any(~np.isfinite(za)) or np.any(za <= 0):
        raise ValueError("invalid z: allowed finite heights > 0 (d)")
    _finite1("x", xa)
    with np.errstate(over="ignore", divide="ignore", invalid="ignore"):
        v = np.exp(-(xa**2) / (4.0 * b * za)) / np.sqrt(4.0 * np.pi * b * za)
    if not np.all(np.isfinite(v)):
        raise ValueError(f"invalid b = {b}: b z too small, the velocity overflows")
    return v


def profile_variance(x: ArrayLike, v: ArrayLike) -> float:
    """Variance ``∫ (x - x̄)² v dx / ∫ v dx`` of a horizontal velocity profile (d²)."""
    xa = real_array("x", x)
    va = real_array("v", v)
    if xa.shape != va.shape or xa.ndim != 1:
        raise ValueError(f"x and v must be 1-D of one length, got {xa.shape} and {va.shape}")
    _finite1("x", xa)
    _finite1("v", va)
    total = va.sum()
    if not np.isfinite(total) or total <= 0:
        raise ValueError("the profile carries no downward flux")
    with np.errstate(over="ignore", invalid="ignore"):
        mean = (xa * va).sum() / total
        var = float(((xa - mean) ** 2 * va).sum() / total)
    if not np.isfinite(var):
        raise ValueError("invalid x, v: the variance overflows")
    return var


def fit_kinematic_b(x: ArrayLike, v: ArrayLike, z: float) -> float:
    """Least-squares Kinematic-Model ``b`` (d) for one horizontal profile ``v(x)`` at
    height ``z`` above the orifice, with the amplitude free (the model's outflow).

    The fit minimises ``sum (v - A v_KM(x, z; b))²`` over ``A`` (in closed form) and
    ``b`` (golden-section search on ``log b`` in [1e-3, 1e3] d).
    """
    xa = real_array("x", x)
    va = real_array("v", v)
    z = float(z)
    if not np.isfinite(z) or z <= 0:
        raise ValueError(f"invalid z = {z}: allowed a finite height > 0 (d)")
    if xa.shape != va.shape or xa.ndim != 1 or xa.size < 2:
        raise ValueError(f"x and v must be 1-D of one length >= 2, got {xa.shape} and {va.shape}")
    _finite1("x", xa)
    _finite1("v", va)
    if not np.any(va != 0):
        raise ValueError("v is zero everywhere: there is no profile to fit")
    va = va / np.abs(va).max()  # b does not depend on the amplitude; avoids overflow

    def cost(logb: float) -> float:
        g = kinematic_velocity(xa, z, float(np.exp(logb)))
        gg = float(g @ g)
        if not gg > 0:
            return float("inf")  # the model vanishes on these x: the worst possible fit
        a = (g @ va) / gg
        return float(((va - a * g) ** 2).sum())

    grid = np.linspace(np.log(1e-3), np.log(1e3), 121)
    k = int(np.argmin([cost(t) for t in grid]))
    lo, hi = grid[max(k - 1, 0)], grid[min(k + 1, len(grid) - 1)]
    r = (np.sqrt(5.0) - 1.0) / 2.0
    c, d = hi - r * (hi - lo), lo + r * (hi - lo)
    fc, fd = cost(c), cost(d)
    for _ in range(80):
        if fc < fd:
            hi, d, fd = d, c, fc
            c = hi - r * (hi - lo)
            fc = cost(c)
        else:
            lo, c, fc = c, d, fd
            d = lo + r * (hi - lo)
            fd = cost(d)
    return float(np.exp(0.5 * (lo + hi)))


def _positive(name: str, value: Any, unit: str = "d") -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise TypeError(f"{name} must be a real number, got {type(value).__name__}")
    v = float(value)
    if not (math.isfinite(v) and v > 0):
        raise ValueError(f"invalid {name} = {v}: allowed a finite number > 0 ({unit})")
    return v


@dataclass(frozen=True)
class KinematicModel:
    """The Kinematic Model of a flat-bottomed silo (theory §6), the empirical baseline the
    SFR is compared with: the downward speed obeys ``∂v/∂z = b ∂²v/∂x²`` above a
    uniform orifice of width ``orifice`` (unit mean exit speed, as the SFR's presets are
    normalised), between walls at ``x = ±width/2`` that carry no horizontal flux
    (images at ``x = k·width``). In closed form, with ``s = sqrt(4 b z)``::

        v(x, z) = Σ_k ½ [erf((x - k W + w/2)/s) - erf((x - k W - w/2)/s)],
        u(x, z) = b ∂v/∂x   (continuity: ∂u/∂x = ∂v/∂z).

    A virtual origin ``z0`` — the height where the model's orifice sits in the data's
    coordinates — is the fit's placement parameter (``sfr.fit(..., free={"b": ...,
    "z0": ...})``), not a field of the model.

    Parameters
    ----------
    b : kinematic length (d), > 0. Default 1.
    width : silo width ``W`` (d), ≥ ``orifice``. Default 100.
    height : height of the grid (d), > 0. Default 100.
    orifice : orifice width ``w_o`` (d), in ``(0, W]``. Default 4.
    cell : grid cell size (d), > 0, dividing ``width`` and ``height``. Default 0.5.

    Examples
    --------
    >>> import sfr
    >>> res = sfr.KinematicModel(b=1.5, width=40, height=40, orifice=4).solve()
    >>> round(float(res.section_flux()[40]), 6)   # the discharge, at every height
    4.0
    """

    b: float = 1.0
    width: float = 100.0
    height: float = 100.0
    orifice: float = 4.0
    cell: float = 0.5

    def __post_init__(self) -> None:
        for n in ("b", "width", "height", "orifice", "cell"):
            object.__setattr__(self, n, _positive(n, getattr(self, n)))
        if self.orifice > self.width:
            raise ValueError(f"invalid orifice = {self.orifice}: allowed (0, width = {self.width}] (d)")
        for n in ("width", "height"):
            k = getattr(self, n) / self.cell
            if not k <= 2**26:
                raise ValueError(f"invalid cell = {self.cell}: {n} / cell = {k:.3g} cells, allowed at most {2**26}")
            if abs(k - round(k)) > 1e-9 * k or round(k) < 2:
                raise ValueError(f"invalid cell = {self.cell}: {n} = {getattr(self, n)} must be a multiple of it "
                                 "(at least 2 cells)")
        cells = round(self.width / self.cell) * round(self.height / self.cell)
        if cells > 2**26:
            raise ValueError(f"invalid cell = {self.cell}: {cells} cells, allowed at most {2**26}")

    def velocity(self, x: ArrayLike, z: ArrayLike) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """``(u, v)``: horizontal velocity and downward speed at points ``(x, z)``
        (broadcast; ``z > 0`` above the orifice, d)."""
        from scipy.special import erf

        xa = real_array("x", x)
        za = real_array("z", z)
        if not (np.all(np.isfinite(xa)) and np.all(np.isfinite(za))):
            raise ValueError("invalid x, z: allowed finite positions (d)")
        if np.any(za <= 0):
            raise ValueError("invalid z: allowed heights > 0 above the orifice (d)")
        xa, za = np.broadcast_arrays(xa, za)
        s = np.sqrt(4.0 * self.b * za)
        images = int(math.ceil(6.0 * float(s.max()) / self.width)) + 1
        w2 = 0.5 * self.orifice
        v = np.zeros(xa.shape)
        g = np.zeros(xa.shape)
        for k in range(-images, images + 1):
            xk = xa - k * self.width
            v += 0.5 * (erf((xk + w2) / s) - erf((xk - w2) / s))
            g += (np.exp(-(((xk + w2) / s) ** 2)) - np.exp(-(((xk - w2) / s) ** 2))) / (math.sqrt(math.pi) * s)
        return self.b * g, v

    def solve(self) -> "KinematicResult":
        """The velocity on the cell centres of the grid ``[-W/2, W/2] × [0, height]``."""
        h = self.cell
        x = -0.5 * self.width + (np.arange(round(self.width / h)) + 0.5) * h
        y = (np.arange(round(self.height / h)) + 0.5) * h
        u, v = self.velocity(x[None, :], y[:, None])
        return KinematicResult(model=self, x=x, y=y, u=np.stack([u, -v]))


@dataclass(repr=False)
class KinematicResult(Result):
    """The Kinematic Model's velocity on a grid: ``u`` ``(2, ny, nx)`` (x and y
    components, y up) at the cell centres ``x``, ``y`` (d), in units of the mean exit
    speed; ``discharge`` = the orifice width (the flux through every section)."""

    model: KinematicModel
    x: NDArray[np.float64]
    y: NDArray[np.float64]
    u: NDArray[np.float64]

    @property
    def discharge(self) -> float:
        """Downward volume flux through every horizontal section (d × exit speed)."""
        return self.model.orifice

    def section_flux(self) -> NDArray[np.float64]:
        """``∫ v dx`` through every cell row (midpoint rule)."""
        return np.asarray(-self.u[1].sum(axis=1) * self.model.cell, dtype=np.float64)

    def to_dataset(self) -> Any:
        coords = grid_coords(self.x, self.y, self.model.cell, where=" (orifice at x = 0)")
        data = {"u": var(("component", "y", "x"), self.u, "1",
                         "Kinematic-Model velocity, in units of the mean exit speed")}
        return dataset(data, coords, "kinematic", self.model)
