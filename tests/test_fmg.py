"""The accuracy-targeted multigrid solve ``tol="discretisation"`` (issue 20; theory §4.7):
full multigrid stopped at the discretisation error reaches, against the exact
finite-orifice solution, the error of the fully converged (1e-10) discrete solution, and
the ``tol`` argument is checked."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

import sfr
from test_silo import _exact_orifice_velocity

LS, W = 3.0, 4.0
HEIGHTS = (4.0, 8.0, 12.0, 20.0)


def _error(r: sfr.SiloResult) -> float:
    """Largest error of the downward face velocity of ``u*`` against the exact
    finite-orifice solution on the face lines at ``HEIGHTS`` within ``|x| <= 15 d``,
    relative to the exact maximum on each line (the norm of
    ``test_silo.test_converges_to_exact_point_source_solution``)."""
    return _face_error(r.x, r.cell, r.face_uy)


def _face_error(x: np.ndarray, cell: float, face_uy: np.ndarray) -> float:
    """The norm of :func:`_error` for cell centres ``x`` (origin at the orifice's
    centre) and the faces' ``u_y`` (``(ny + 1, nx)``, the floor first) of any solve."""
    err = 0.0
    for z in HEIGHTS:
        j = int(round(z / cell))
        sel = np.abs(x) <= 15.0
        ex = _exact_orifice_velocity(x[sel], z, W, LS)
        err = max(err, float(np.abs(-face_uy[j][sel] - ex).max() / ex.max()))
    return err


@pytest.mark.parametrize("h", [1.0, 0.5, 0.25, 0.125])
def test_discretisation_tolerance_reaches_the_converged_error(h: float) -> None:
    kw = dict(spot_size=LS, width=120.0, height=60.0, orifice=W, cell=h)
    converged = sfr.Silo(**kw, solver="multigrid").solve()  # type: ignore[arg-type]
    fmg = sfr.Silo(**kw, tol="discretisation").solve()  # type: ignore[arg-type]
    assert fmg.method == "multigrid" and converged.residual < 1e-9
    e_conv, e_fmg = _error(converged), _error(fmg)
    # measured: ratios 0.9998, 1.0172, 0.9976, 0.9962 at h = 1, 0.5, 0.25, 0.125 d, in
    # 1, 1, 2, 2 fine cycles and 17.8, 13.6, 18.6, 17.7 work units (converged: 102-107)
    assert abs(e_fmg / e_conv - 1.0) < 0.05, (h, e_fmg, e_conv)
    # the residual is the true one, larger than the converged solve's but reported
    assert 1e-9 < fmg.residual < 1e-2
    assert fmg.work_units is not None and converged.work_units is not None
    assert fmg.work_units < 0.5 * converged.work_units, (fmg.work_units, converged.work_units)
    # mass balance holds to the residual: every section carries the orifice's flux
    np.testing.assert_allclose(fmg.section_flux("u_star"), W, rtol=100 * fmg.residual)


def test_work_units_in_the_summary_and_the_dataset() -> None:
    r = sfr.Silo(width=32, height=16, cell=0.5, tol="discretisation").solve()
    s = r.summary([6.0])
    assert r.work_units is not None and r.work_units > 0
    assert s["solver"]["work_units"] == r.work_units
    assert s["parameters"]["tol"] == "discretisation"
    json.dumps(s)
    assert r.to_dataset().attrs["solver_work_units"] == pytest.approx(r.work_units)
    # the direct solver has no work units
    d = sfr.Silo(width=32, height=16, cell=0.5, solver="direct").solve()
    assert d.work_units is None and d.summary([6.0])["solver"]["work_units"] is None


def test_a_residual_tolerance_is_kept_and_reached() -> None:
    r = sfr.Silo(width=64, height=32, cell=0.5, solver="multigrid", tol=1e-6).solve()
    assert r.silo.tol == 1e-6
    assert 1e-9 < r.residual <= 1e-5
    assert sfr.Silo().tol == 1e-10


@pytest.mark.parametrize("tol", [0.0, 1.0, -1e-3, 2.0, math.nan, math.inf, "discretization", "residual", ""])
def test_bad_tol_raises_value_error_naming_it(tol: float | str) -> None:
    with pytest.raises(ValueError, match=r"tol.*\(0, 1\).*'discretisation'"):
        sfr.Silo(tol=tol)  # type: ignore[arg-type]


@pytest.mark.parametrize("tol", [None, [1e-6], b"discretisation"])
def test_tol_of_the_wrong_type_raises_type_error(tol: object) -> None:
    with pytest.raises(TypeError, match="tol"):
        sfr.Silo(tol=tol)  # type: ignore[arg-type]
