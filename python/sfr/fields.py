"""Stage-level operations on user-supplied grids: the spot drift from a gridded stress
state, and the convolution with the spot influence function."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import _core
from ._validate import real_array

__all__ = ["drift", "convolve"]

Array = NDArray[np.float64]


def _grid2(name: str, a: ArrayLike) -> Array:
    arr = real_array(name, a)
    if arr.ndim != 2:
        raise ValueError(f"{name} must be 2-D (ny, nx), got shape {arr.shape}")
    return arr


def drift(
    p: ArrayLike, psi: ArrayLike, phi: float, cell: float, body: tuple[float, float] = (0.0, -1.0)
) -> tuple[Array, Array, int]:
    """Spot drift direction from gridded stresses (theory §3).

    Parameters
    ----------
    p, psi : arrays of shape ``(ny, nx)``: mean stress (units of ``f_g d``) and major
        principal stress angle (rad from ``+x``) at cell centres.
    phi : friction angle (degrees), in (0, 90).
    cell : cell size (d), > 0.
    body : uniform body force (units of ``f_g``); gravity is ``(0, -1)``.

    Returns ``(dx, dy, n_undefined)``: unit drift components and the number of cells
    where the fluidisation force vanished (drift 0 there: pure diffusion).
    """
    pa, sa = _grid2("p", p), _grid2("psi", psi)
    if isinstance(body, (str, bytes, dict)) or not hasattr(body, "__len__") or len(body) != 2:
        raise TypeError(f"body must be a pair (fx, fy) of numbers, got {body!r}")
    return _core.drift(pa, sa, float(phi), float(cell), (float(body[0]), float(body[1])))


def convolve(field: ArrayLike, chi: ArrayLike, spot_size: float, cell: float, kernel: str = "disk") -> Array:
    """Convolution with the spot influence function, renormalised over ``chi``.

    ``field`` and ``chi`` have shape ``(ny, nx)``; ``chi`` is 1 where the kernel may
    sample (material, wall baths) and 0 in voids; outside the array counts as void.
    Returns ``w*(chi field) / w*chi``. ``spot_size`` (``L_s``) and ``cell`` in d;
    ``kernel`` is ``"disk"`` (uniform, diameter ``L_s``) or ``"gaussian"``
    (``exp(-2 r²/L_s²)``).
    """
    return _core.convolve(_grid2("field", field), _grid2("chi", chi), float(spot_size), float(cell), kernel)
