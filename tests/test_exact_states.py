"""Exact / ODE limit-state stresses of the presets (issue 3, first bullet): equilibrium
(finite-difference residual converging under refinement), yield, Couette torque balance,
and the ODEs of theory §2 integrated independently (scipy) against the exact solutions."""

from __future__ import annotations

import math
from typing import Callable

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.integrate import solve_ivp

from sfr import _core

State = Callable[[np.ndarray, np.ndarray], tuple[np.ndarray, np.ndarray]]


def sigma(p: np.ndarray, psi: np.ndarray, phi: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    s = math.sin(math.radians(phi))
    return p * (1 + s * np.cos(2 * psi)), p * (1 - s * np.cos(2 * psi)), p * s * np.sin(2 * psi)


def residual(f: State, phi: float, x: float, y: float, h: float, body: tuple[float, float]) -> float:
    """|div sigma - F| by central differences along axes turned by 30° (so that a state
    depending on one coordinate still exercises both derivatives): O(h²)."""
    a = math.radians(30.0)
    e1 = np.array([math.cos(a), math.sin(a)])
    e2 = np.array([-math.sin(a), math.cos(a)])
    pts = np.array([[x, y] + h * e1, [x, y] - h * e1, [x, y] + h * e2, [x, y] - h * e2])
    p, psi = f(np.ascontiguousarray(pts[:, 0]), np.ascontiguousarray(pts[:, 1]))
    sxx, syy, sxy = sigma(p, psi, phi)

    def grad(c: np.ndarray) -> np.ndarray:
        d1 = (c[0] - c[1]) / (2 * h)
        d2 = (c[2] - c[3]) / (2 * h)
        return d1 * e1 + d2 * e2

    gxx, gyy, gxy = grad(sxx), grad(syy), grad(sxy)
    rx = gxx[0] + gxy[1] - body[0]
    ry = gxy[0] + gyy[1] - body[1]
    return float(math.hypot(rx, ry))


def order(f: State, phi: float, x: float, y: float, body: tuple[float, float]) -> tuple[float, float]:
    r1 = residual(f, phi, x, y, 0.2, body)
    r2 = residual(f, phi, x, y, 0.1, body)
    return r1, math.log2(r1 / r2)


# ------------------------------------------------------------------------- Couette
@pytest.mark.parametrize("phi", [20.0, 30.0, 50.0])
@pytest.mark.parametrize("sense", [1.0, -1.0])
def test_couette_torque_balance_and_yield(phi: float, sense: float) -> None:
    r_w = 15.0
    rng = np.random.default_rng(1)
    r = r_w + np.concatenate([[0.0, 1e-9, 1e-6], rng.uniform(0, 60, 300)])
    th = rng.uniform(-math.pi, math.pi, r.size)
    x, y = r * np.cos(th), r * np.sin(th)
    p, psi = _core.exact_couette(phi, r_w, x, y, sense=sense)
    ps = psi - th  # psi* = psi - theta
    s = math.sin(math.radians(phi))
    srt = p * s * np.sin(2 * ps)
    torque = r**2 * srt
    np.testing.assert_allclose(torque / torque[0], 1.0, rtol=1e-10, atol=0)
    assert np.all(np.sign(srt) == sense)
    # yield: Mohr radius = p sin(phi)
    sxx, syy, sxy = sigma(p, psi, phi)
    np.testing.assert_allclose(np.hypot(0.5 * (sxx - syy), sxy), p * s, rtol=1e-13)
    # wall: fully rough, psi* = ±(pi/4 + phi/2), p = 1; p falls outward
    np.testing.assert_allclose(ps[0] * sense, math.pi / 4 + math.radians(phi) / 2, atol=1e-12)
    assert p[0] == pytest.approx(1.0)
    k = np.argsort(r)
    assert np.all(np.diff(p[k]) <= 1e-15)


@pytest.mark.parametrize("phi", [20.0, 30.0, 45.0])
def test_couette_equilibrium_converges(phi: float) -> None:
    f: State = lambda x, y: _core.exact_couette(phi, 10.0, x, y)  # noqa: E731
    for x, y in [(11.0, 1.0), (8.0, 9.0), (-20.0, 3.0)]:
        r1, o = order(f, phi, x, y, (0.0, 0.0))
        assert r1 < 1e-2
        assert abs(o - 2.0) < 0.1, (x, y, o)


@pytest.mark.parametrize("phi", [20.0, 30.0, 45.0])
def test_couette_matches_ode_integrated_in_psi(phi: float) -> None:
    """The ODE of theory §2, integrated in psi* from the wall (r and ln p as functions of
    psi*: regular there), lands on the implicit exact solution."""
    r_w = 25.0
    s = math.sin(math.radians(phi))
    pw = math.pi / 4 + math.radians(phi) / 2

    def rhs(ps: float, z: np.ndarray) -> list[float]:
        r = z[0]
        c = math.cos(2 * ps) + s
        return [-r * c / math.sin(2 * ps), 2 * s / math.sin(2 * ps)]

    grid = np.linspace(pw, 0.25, 40)
    sol = solve_ivp(rhs, (pw, 0.25), [r_w, 0.0], t_eval=grid, rtol=1e-12, atol=1e-12, method="DOP853")
    r, lnp = sol.y
    p, psi = _core.exact_couette(phi, r_w, np.ascontiguousarray(r), np.zeros_like(r))
    np.testing.assert_allclose(psi, grid, atol=1e-8)
    np.testing.assert_allclose(np.log(p), lnp, atol=1e-9)


# ------------------------------------------------------------------- plate dragging
@pytest.mark.parametrize("q0", [0.5, 10.0, 380.0])
@pytest.mark.parametrize("phi", [25.0, 30.0, 40.0])
def test_plate_drag_exact_state(q0: float, phi: float) -> None:
    depth = np.concatenate([[0.0], np.geomspace(1e-6, 200.0, 200)])
    x = np.zeros_like(depth)
    p, psi = _core.exact_plate_drag(phi, q0, x, -depth)
    sxx, syy, sxy = sigma(p, psi, phi)
    ph = math.radians(phi)
    s, c = math.sin(ph), math.cos(ph)
    # plate moving +x: psi(0) = -eps, |psi| rising to pi/2 with depth
    assert psi[0] == pytest.approx(-(math.pi / 4 - ph / 2))
    assert np.all(np.diff(-psi) > 0) and -psi[-1] < math.pi / 2
    # constant shear stress q0 s cos(phi) (horizontal balance), sigma_yy = q0 cos² + depth
    np.testing.assert_allclose(sxy, -q0 * s * c, rtol=1e-11)
    np.testing.assert_allclose(syy, q0 * c * c + depth, rtol=1e-10)
    # yield, and the plate is a slip line: tau = mu sigma there
    np.testing.assert_allclose(np.hypot(0.5 * (sxx - syy), sxy), p * s, rtol=1e-13)
    assert abs(sxy[0]) == pytest.approx(math.tan(ph) * syy[0], rel=1e-12)
    f: State = lambda xx, yy: _core.exact_plate_drag(phi, q0, xx, yy)  # noqa: E731
    r1, o = order(f, phi, 0.0, -0.5 - 0.05 * q0, (0.0, -1.0))
    assert r1 < 1e-2 and abs(o - 2.0) < 0.15, (r1, o)


@pytest.mark.parametrize("q0", [1.0, 50.0])
def test_plate_drag_matches_ode(q0: float) -> None:
    """theory §2 ODE in |psi| (regular at the plate): dy'/da = 2q(s - cos 2a)/sin 2a,
    dq/da = -2q cos 2a / sin 2a, from a = eps, q = q0."""
    phi = 30.0
    ph = math.radians(phi)
    s = math.sin(ph)
    eps = math.pi / 4 - ph / 2

    def rhs(a: float, z: np.ndarray) -> list[float]:
        q = z[1]
        return [2 * q * (s - math.cos(2 * a)) / math.sin(2 * a), -2 * q * math.cos(2 * a) / math.sin(2 * a)]

    grid = np.linspace(eps, 1.5, 30)
    sol = solve_ivp(rhs, (eps, 1.5), [0.0, q0], t_eval=grid, rtol=1e-12, atol=1e-12, method="DOP853")
    depth, q = sol.y
    p, psi = _core.exact_plate_drag(phi, q0, np.zeros_like(depth), np.ascontiguousarray(-depth))
    np.testing.assert_allclose(-psi, grid, atol=1e-8)
    np.testing.assert_allclose(p, q, rtol=1e-9)


# ----------------------------------------------------------------------------- heap
@pytest.mark.parametrize("phi", [20.0, 30.0, 40.0])
def test_heap_state(phi: float) -> None:
    ph = math.radians(phi)
    eps = math.pi / 4 - ph / 2
    zeta = np.linspace(0, 30, 31)
    p, psi = _core.exact_heap(phi, np.zeros_like(zeta), -zeta)
    np.testing.assert_allclose(p, zeta / math.cos(ph), rtol=1e-14)
    np.testing.assert_allclose(psi, -eps)
    body = (math.sin(ph), -math.cos(ph))
    fh: State = lambda x, y: _core.exact_heap(phi, x, y)  # noqa: E731
    assert residual(fh, phi, 1.0, -4.0, 0.1, body) < 1e-12
    # the surface is a slip line: tau = mu sigma on it (tangent direction (1, 0))
    sxx, syy, sxy = sigma(p, psi, phi)
    np.testing.assert_allclose(np.abs(sxy[1:]), math.tan(ph) * syy[1:], rtol=1e-12)
    # lab frame: gravity (0, -1), psi = -eps - phi
    fl: State = lambda x, y: _core.exact_heap(phi, x, y, frame="lab")  # noqa: E731
    assert residual(fl, phi, 3.0, -6.0, 0.1, (0.0, -1.0)) < 1e-12
    _, psil = fl(np.array([3.0]), np.array([-6.0]))
    assert psil[0] == pytest.approx(-eps - ph)


def test_silo_state() -> None:
    y = np.linspace(0, 10, 11)
    p, psi = _core.exact_silo(30.0, 10.0, np.zeros_like(y), y)
    np.testing.assert_allclose(p, (10 - y) / 1.5)
    np.testing.assert_allclose(psi, math.pi / 2)


@settings(max_examples=30, deadline=None)
@given(phi=st.floats(5.0, 80.0), r_w=st.floats(2.0, 200.0), dr=st.floats(0.0, 500.0))
def test_couette_torque_property(phi: float, r_w: float, dr: float) -> None:
    r = np.array([r_w, r_w + dr])
    p, psi = _core.exact_couette(phi, r_w, r, np.zeros(2))
    t = r**2 * p * np.sin(2 * psi)
    assert np.all(np.isfinite(p)) and t[1] == pytest.approx(t[0], rel=1e-10)


def test_invalid_input_raises() -> None:
    z = np.zeros(1)
    with pytest.raises(ValueError, match="phi"):
        _core.exact_couette(95.0, 10.0, z + 11, z)
    with pytest.raises(ValueError, match="r_w"):
        _core.exact_couette(30.0, 10.0, z + 5, z)
    with pytest.raises(ValueError, match="depth"):
        _core.exact_plate_drag(30.0, 1.0, z, z + 1)
    with pytest.raises(ValueError, match="q0"):
        _core.exact_plate_drag(30.0, -1.0, z, z)
    with pytest.raises(ValueError, match="inconsistent shapes"):
        _core.exact_heap(30.0, np.zeros(2), z)
    with pytest.raises(ValueError, match="frame"):
        _core.exact_heap(30.0, z, z, frame="x")
