"""Shear presets (issue 5): wall conditions, frame indifference, conservation, the stated
normalisation options, convergence under refinement of each preset's grid (orders
measured and asserted), the Bagnold part and the composite model."""

from __future__ import annotations

import math

import numpy as np
import pytest

import sfr
from sfr.shear import curvature


def richardson_order(a: float, b: float, c: float) -> float:
    """Observed order from values at h, h/2, h/4."""
    return math.log2(abs(a - b) / abs(b - c))


# ------------------------------------------------------------------------- Couette
@pytest.fixture(scope="module")
def couette() -> sfr.shear.CouetteResult:
    return sfr.Couette().solve()


def test_couette_walls_frame_and_flux(couette: sfr.shear.CouetteResult) -> None:
    r = couette
    # amplitude and rigid rotation fixed on u*: 1 at the inner wall, 0 at the outer one
    assert r.u_star[0] == pytest.approx(1.0, abs=1e-12)
    assert abs(r.u_star[-1]) < 1e-12
    # the rigid rotation is the one that cancels the (tiny) raw u* at the outer wall
    assert abs(r.rigid_rotation) < 1e-8
    assert r.flux_residual < 1e-12
    # drift inward (theory §3) and spots drifting against the wall's motion
    assert np.all(r.drift_r < 0) and np.all(r.drift_theta < 0)
    np.testing.assert_allclose(np.hypot(r.drift_r, r.drift_theta), 1.0, rtol=1e-13)
    # at the wall d = (-cos phi, -sin phi)
    ph = math.radians(30.0)
    assert r.drift_r[0] == pytest.approx(-math.cos(ph), abs=1e-9)
    # the convolution flattens the wall spike: slip ratio below 1; profile decreasing
    assert 0.8 < r.slip_ratio < 0.9
    assert np.all(np.diff(r.u_norm) <= 1e-12)
    assert r.half_width > r.half_width_star
    assert np.all(np.isfinite(r.u)) and r.u[-1] == pytest.approx(0.0, abs=1e-8)


def test_couette_decay_of_u_star_is_about_half_L_s(couette: sfr.shear.CouetteResult) -> None:
    # theory §8: the fitted decay length of u* is closer to L_s/2 than to L_s
    lam = couette.decay_length()
    assert abs(lam - 1.5) < abs(lam - 3.0)
    assert 1.4 < lam < 1.9


def test_couette_normalisation_options() -> None:
    base = sfr.Couette(cell=0.1).solve()
    conv = sfr.Couette(cell=0.1, normalisation="convolved").solve()
    assert conv.slip_ratio == pytest.approx(1.0, abs=1e-12)
    assert conv.u[0] == pytest.approx(1.0, abs=1e-12) and abs(conv.u[-1]) < 1e-12
    assert conv.half_width > base.half_width + 0.1  # matching choice changes the width
    gauss = sfr.Couette(cell=0.1, kernel="gaussian").solve()
    assert gauss.half_width > base.half_width  # wider kernel, wider band
    none = sfr.Couette(cell=0.1, kernel="none").solve()
    np.testing.assert_allclose(none.u, none.u_star)
    assert none.slip_ratio == 1.0


def band_integral(s: np.ndarray, u: np.ndarray) -> float:
    """∫ u ds over the gap (trapezoid on the nodes: exact for the piecewise-linear
    profile). A smooth functional of the solution, unlike the half-width, whose
    interpolation error oscillates with the position of the half point among nodes."""
    return float(np.sum(0.5 * (u[1:] + u[:-1]) * np.diff(s)))


@pytest.mark.parametrize("kernel", ["disk", "gaussian"])
def test_couette_converges_second_order(kernel: str) -> None:
    cells = (0.2, 0.1, 0.05, 0.025) if kernel == "disk" else (0.4, 0.2, 0.1, 0.05)  # the Gaussian reaches 7.5 d
    res = [sfr.Couette(cell=h, kernel=kernel).solve() for h in cells]  # type: ignore[arg-type]
    o_star = richardson_order(*[band_integral(r.s, r.u_star) for r in res[1:]])
    o_conv = richardson_order(*[band_integral(r.s, r.u) for r in res[1:]])
    # measured: 1.98 and 2.00 (disk), 1.96 and 1.99 (gaussian)
    assert 1.8 < o_star < 2.2 and 1.8 < o_conv < 2.2, (o_star, o_conv)
    # the half-width has converged to 1e-3 d
    assert abs(res[-1].half_width - res[-2].half_width) < 1e-3
    assert abs(res[-1].half_width_star - res[-2].half_width_star) < 1e-3


def test_couette_central_scheme_agrees() -> None:
    a = sfr.Couette(cell=0.05).solve().half_width
    b = sfr.Couette(cell=0.05, scheme="central").solve().half_width
    assert abs(a - b) < 2e-3


def test_couette_validation() -> None:
    with pytest.raises(ValueError, match="phi"):
        sfr.Couette(phi=0.0)
    with pytest.raises(ValueError, match="r_outer"):
        sfr.Couette(r_w=20, r_outer=10).solve()
    with pytest.raises(ValueError, match="r_w"):
        sfr.Couette(r_w=1.0).solve()
    with pytest.raises(ValueError, match="normalisation"):
        sfr.Couette(normalisation="wall")  # type: ignore[arg-type]
    with pytest.raises(TypeError):
        sfr.Couette(cell="0.1")  # type: ignore[arg-type]


# --------------------------------------------------------------------- plate dragging
def test_plate_drag_walls_and_drift() -> None:
    r = sfr.PlateDrag(q0=10.0, bottom="rest").solve()
    assert r.u_star[0] == pytest.approx(1.0, abs=1e-12) and abs(r.u_star[-1]) < 1e-12
    assert abs(r.translation) < 1e-6
    assert r.flux_residual < 1e-12
    # spots drift up toward the plate and against its motion (theory §3 / paper)
    assert np.all(r.drift_depth < 0) and np.all(r.drift_x < 0)
    # q from the exact state
    ph = math.radians(30.0)
    np.testing.assert_allclose(r.q * np.sin(2 * np.abs(r.psi)), 10.0 * math.cos(ph), rtol=1e-11)
    assert 0.5 < r.slip_ratio < 1.0 and np.all(np.diff(r.u_norm) <= 1e-12)


def test_plate_drag_finite_bed_needs_translation() -> None:
    # a shallow bed: the raw u* at the floor is not negligible, a translation is found
    r = sfr.PlateDrag(q0=10.0, depth=4.0, cell=0.05, bottom="rest").solve()
    assert abs(r.translation) > 1e-3
    assert r.u_star[0] == pytest.approx(1.0) and abs(r.u_star[-1]) < 1e-12


def test_plate_drag_semi_infinite() -> None:
    r = sfr.PlateDrag(q0=10.0).solve()  # default: semi-infinite bed truncated at 60 d
    assert r.translation == 0.0 and r.u_star[0] == pytest.approx(1.0, abs=1e-12)
    assert 0 < r.tail < 1e-6
    f = sfr.PlateDrag(q0=10.0, bottom="rest").solve()
    assert r.half_width == pytest.approx(f.half_width, abs=1e-6)
    with pytest.raises(ValueError, match="bottom"):
        sfr.PlateDrag(bottom="wall")  # type: ignore[arg-type]


@pytest.mark.parametrize("q0", [1.0, 100.0])
def test_plate_drag_converges_second_order(q0: float) -> None:
    res = [sfr.PlateDrag(q0=q0, cell=h).solve() for h in (0.2, 0.1, 0.05, 0.025)]
    o_star = richardson_order(*[band_integral(r.depth, r.u_star) for r in res[1:]])
    o_conv = richardson_order(*[band_integral(r.depth, r.u) for r in res[1:]])
    assert 1.8 < o_star < 2.2 and 1.8 < o_conv < 2.2, (o_star, o_conv)  # measured 2.01, 2.04 / 1.99, 2.00
    assert abs(res[-1].half_width - res[-2].half_width) < 1e-3


# ----------------------------------------------------------------------------- heap
def test_heap_sg_exact_and_central_second_order() -> None:
    lam = sfr.heap_decay_length(30.0, 3.0)
    for h in (0.5, 0.1):
        r = sfr.Heap(cell=h).solve()
        assert r.decay_length_fit == pytest.approx(lam, rel=1e-10)  # SG exact for uniform drift
        np.testing.assert_allclose(r.u, np.exp(-r.depth / lam), rtol=1e-9, atol=1e-14)
    err = [abs(sfr.Heap(cell=h, scheme="central").solve().decay_length_fit - lam) for h in (0.2, 0.1, 0.05)]
    o1, o2 = math.log2(err[0] / err[1]), math.log2(err[1] / err[2])
    assert abs(o1 - 2) < 0.1 and abs(o2 - 2) < 0.1, err
    # drift of theory §3 in the heap frame: (-(1 + s²), s cos phi) normalised, i.e.
    # d_depth = -s cos(phi)/|.|, d_x = -(1 + s²)/|.|
    s, c = math.sin(math.radians(30)), math.cos(math.radians(30))
    n = math.hypot(1 + s * s, s * c)
    r = sfr.Heap().solve()
    assert r.drift == pytest.approx((-s * c / n, -(1 + s * s) / n), abs=1e-13)


# -------------------------------------------------------------------- inclined plane
def test_inclined_plane_parts() -> None:
    r = sfr.InclinedPlane(bagnold_fraction=0.5, height=20.0).solve()
    lam = sfr.heap_decay_length(30.0, 4.0)
    ex = (np.exp(-r.depth / lam) - math.exp(-20 / lam)) / (1 - math.exp(-20 / lam))
    np.testing.assert_allclose(r.u_sfr, ex, rtol=1e-9, atol=1e-13)  # frame shift: base at rest
    xi = r.depth / 20.0
    np.testing.assert_allclose(r.u_bag, 1 - xi**1.5, atol=1e-12)  # exact 3/2 power law
    assert r.u[0] == pytest.approx(1.0) and abs(r.u[-1]) < 1e-12
    assert r.translation < 0


def test_inclined_plane_central_converges() -> None:
    def mid(h: float) -> float:
        r = sfr.InclinedPlane(cell=h, scheme="central").solve()
        return float(np.interp(5.0, r.depth, r.u_sfr))

    v = [mid(h) for h in (0.2, 0.1, 0.05)]
    o = richardson_order(*v)
    assert 1.8 < o < 2.2, (v, o)


def test_curvature_measure() -> None:
    xi = np.linspace(0, 1, 501)
    assert curvature(xi, 1 - xi) == pytest.approx(0.0, abs=1e-12)
    assert curvature(xi, 1 - xi**2) == pytest.approx(-2.0, rel=1e-9)


# ---------------------------------------------------------------------- planar shear
def test_planar_shear_sfr_zero_bagnold_linear() -> None:
    r = sfr.PlanarShear(gap=20.0, delta_tau=0.25).solve()
    assert r.sfr_zero and np.all(r.u_sfr == 0.0)
    assert np.all(np.isfinite(r.u_sfr)) and np.all(np.isfinite(r.u))
    np.testing.assert_allclose(r.u, 1 - r.s / 20.0, atol=1e-12)
    np.testing.assert_allclose(r.u_bag[0] * r.beta_required, 1.0)


# ------------------------------------------------------------------------- composite
def test_plate_composite() -> None:
    pd = sfr.PlateDrag(q0=10.0, cell=0.1)
    dt = 0.5
    c = pd.composite(dt, beta=0.2)
    mu = math.tan(math.radians(30))
    # excess from the exact stress equals Delta tau - mu y'
    np.testing.assert_allclose(c.excess.excess, dt - mu * c.s, atol=1e-9)
    assert c.excess.width == pytest.approx(dt / mu)
    # Bagnold part: (2/3) beta sqrt(mu) (w^{3/2} - y'^{3/2}) above the cut, 0 below
    w = dt / mu
    ex = np.where(c.s < w, (2 / 3) * 0.2 * math.sqrt(mu) * (w - np.minimum(c.s, w)) ** 1.5, 0.0)
    np.testing.assert_allclose(c.u_bag, ex, atol=1e-12)
    assert c.u[0] == pytest.approx(1.0) and c.alpha == pytest.approx(1 - c.u_bag[0])
    with pytest.raises(ValueError, match="beta"):
        pd.composite(dt, beta=50.0)


def test_couette_composite_and_excess() -> None:
    cc = sfr.Couette(r_w=40.0, cell=0.05)
    c = cc.composite(0.1, beta=1.0)
    w = c.excess.width
    assert np.all(c.excess.excess[c.s < w - 1e-9] > 0) and np.all(c.excess.excess[c.s > w + 1e-9] < 0)
    assert np.all(c.u_bag[c.s >= w] == 0.0) and c.u_bag[0] > 0
    assert c.u[0] == pytest.approx(1.0) and 0 < c.alpha < 1
    # excess at the wall is exactly the boost (the wall is a slip line)
    assert c.excess.excess[0] == pytest.approx(0.1 * math.sin(math.radians(30)) * math.cos(math.radians(30)), rel=1e-9)


def test_refuses_runaway_convolution() -> None:
    with pytest.raises(ValueError, match="convolution stays below"):
        sfr.Couette(cell=1e-4, kernel="gaussian").solve()
    with pytest.raises(ValueError, match="cell"):
        sfr.PlateDrag(depth=1.0, cell=0.5).solve()


def test_couette_bagnold_part_converges_second_order() -> None:
    from sfr import _core

    c = sfr.Couette(r_w=40.0)
    wall = []
    for h in (0.1, 0.05, 0.025):
        s = np.concatenate([[0.0], np.arange(h / 2, 30.0, h), [30.0]])
        wall.append(_core.bagnold_profile(s, c.excess(0.1, s=s).excess, beta=1.0, r_w=40.0)[0])
    o = richardson_order(*wall)
    assert 1.8 < o < 2.2, (wall, o)  # measured 1.97


def test_inclined_plane_surface_speed_matching() -> None:
    r = sfr.InclinedPlane(tilt=2.0, beta=1.0, surface_speed=20.0).solve()  # u_Bag(0) = 11.97
    assert r.u[0] == pytest.approx(20.0) and abs(r.u[-1]) < 1e-12
    assert r.alpha == pytest.approx(20.0 - r.bagnold_surface_speed)
    with pytest.raises(ValueError, match="beta"):
        sfr.InclinedPlane(tilt=5.0, beta=1.0, surface_speed=0.1).solve()
