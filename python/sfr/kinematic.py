"""The Kinematic Model of Nedderman & Tüzün (theory §6), as a comparator.

Lengths in grain diameters ``d``; ``z`` is the height above a point orifice and
``b`` the kinematic (diffusion) length. The downward velocity of a point orifice is
``v = exp(-x²/(4 b z)) / sqrt(4 pi b z)`` (unit outflow).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ._validate import real_array

__all__ = ["kinematic_velocity", "fit_kinematic_b", "profile_variance"]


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
