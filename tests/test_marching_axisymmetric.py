"""Axisymmetric stresses (theory §9.2): the march on cylinders and cones with the
Haar–von Kármán hoop stress, the converging-flow (passive) march, and the conical radial
(Jenike) field with its existence limit."""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import sfr
from sfr.marching import cone_mass_flow_limit, march_bin, march_hopper, radial_cone, radial_hopper


def test_smooth_cylinder_is_the_active_state_to_round_off():
    m = march_bin(30, 0, 20, 60, nx=40, frame="axisymmetric")
    s = math.sin(math.radians(30))
    assert m.frame == sfr.Frame.AXISYMMETRIC and m.closure == sfr.HoopClosure.ACTIVE
    assert np.abs(m.rows_p - m.zeta[:, None] / (1 + s)).max() < 1e-12
    assert np.abs(m.rows_psi - math.pi / 2).max() < 1e-14
    # the hoop source balances the radial thrust: -int sigma_theta dr dzeta = -(1 - s) int p
    assert m.forces["hoop"][0] < 0 and m.forces["hoop"][1] == 0.0
    assert m.balance_residual() < 1e-13 and m.force_residual() < 1e-13
    assert np.all(m.sigma_n_left == 0.0)  # the axis is no wall


def test_rough_cylinder_janssen_saturation():
    # estimator: the wall normal stress of the last row, at depth 600 d >= 10 e-fold depths
    # (not a window average); resolution 80 cells across the radius R = 10
    phi_w, diameter, h = 20.0, 20.0, 600.0
    m = march_bin(30, phi_w, diameter, h, nx=80, frame="axisymmetric")
    sat = (diameter / 2) / (2 * math.tan(math.radians(phi_w)))
    efold = m.zeta[np.argmax(m.sigma_n_right >= (1 - math.exp(-1)) * m.sigma_n_right[-1])]
    print(f"Janssen cylinder: sigma_w(600) = {m.sigma_n_right[-1]:.6f}, R/(2 tan phi_w) = {sat:.6f}, "
          f"e-fold depth {efold:.2f} d ({h / efold:.1f} e-folds)")
    assert h / efold >= 10
    assert m.sigma_n_right[-1] == pytest.approx(sat, rel=1e-3)
    assert np.allclose(-m.tau_right, math.tan(math.radians(phi_w)) * m.sigma_n_right, rtol=1e-9, atol=1e-12)
    assert m.balance_residual() < 1e-12


def test_converging_cone_approaches_jenike_near_the_apex():
    phi, phi_w, th, h = 40.0, 5.0, 10.0, 200.0
    gaps = []
    for nx in (20, 40):
        m = march_hopper(phi, phi_w, th, h, 1.0, nx=nx, frame="axisymmetric", closure="converging")
        k = int(np.searchsorted(m.zeta, h - 2.0))
        y = h - m.zeta[k]
        r = (m.b0 + m.db * m.zeta[k]) * m.xi
        p, psi, info = radial_cone(phi, phi_w, th, r, np.full_like(r, y))
        gaps.append(np.abs(m.rows_p[k] / p - 1).max())
        assert m.balance_residual() < 1e-12
    print(f"converging cone vs Jenike's conical field at y = 2: {gaps}")
    assert gaps[1] < 0.55 * gaps[0] and gaps[1] < 0.01


def test_radial_cone_has_the_radial_result_interface_and_a_limit():
    r, z = np.array([0.0, 1.0, 2.0]), np.array([10.0, 10.0, 10.0])
    p, psi, info = radial_cone(40, 20, 20, r, z)
    pw, psiw, infow = radial_hopper(40, 20, 20, -r, z)
    assert set(info) == set(infow) == {"theta", "q", "psi_theta", "q0"}
    assert p.shape == psi.shape == r.shape and np.all(p > 0)
    assert info["psi_theta"][0] == 0.0 and psi[0] == pytest.approx(0.0, abs=1e-12)
    assert info["q0"] != pytest.approx(infow["q0"], rel=1e-3)  # the hoop terms matter
    with pytest.raises(sfr.SolverError, match="conical limit"):
        radial_cone(40, 20, 30, r, z)
    t_max, t_second = cone_mass_flow_limit(40, 20)
    print(f"conical limit phi = 40, phi_w = 20: {t_max:.4f} deg (second root above {t_second:.4f} deg)")
    assert 27.0 < t_max < 27.3 and t_second is not None and t_second < t_max


def test_frame_and_closure_are_validated_by_name():
    with pytest.raises(ValueError, match="frame"):
        march_bin(30, 0, 20, 60, frame="spherical")
    with pytest.raises(ValueError, match="closure"):
        march_hopper(30, 5, 5, 50, 1, closure="diverging")
    with pytest.raises(TypeError, match="closure"):
        march_hopper(30, 5, 5, 50, 1, closure=3)
    # converging flow needs a passive wall state with no horizontal slip line
    with pytest.raises(ValueError, match="phi_w"):
        march_hopper(30, 20, 5, 50, 1, closure="converging")
    with pytest.raises(ValueError, match="theta_w"):
        march_hopper(30, 5, 25, 50, 1, closure="converging", frame="axisymmetric")
    # a grid to interpolate onto must be axisymmetric-admissible (r >= 0)
    grid = SimpleNamespace(nx=8, ny=8, cell=1.0, origin=(-1.0, 0.0))
    with pytest.raises(ValueError):
        march_bin(30, 0, 20, 8, nx=8, grid=grid, frame="axisymmetric")


def test_axisymmetric_march_interpolates_onto_an_axisymmetric_grid():
    grid = SimpleNamespace(nx=12, ny=10, cell=1.0, origin=(0.0, 0.0))
    m = march_bin(30, 0, 20, 10, nx=20, grid=grid, frame="axisymmetric")
    s = math.sin(math.radians(30))
    yc = 0.5 + np.arange(10)
    assert m.mask[:, :10].all() and not m.mask[:, 10:].any()
    assert np.abs(m.p[:, :10] - ((10 - yc) / (1 + s))[:, None]).max() < 1e-12


@settings(max_examples=12, deadline=None)
@given(
    phi=st.floats(30, 40),
    phi_w=st.floats(0, 5),
    theta_w=st.floats(2, 8),
    height=st.floats(20, 80),
    converging=st.booleans(),
)
def test_random_cones_conserve_and_keep_p_positive(phi, phi_w, theta_w, height, converging):
    closure = "converging" if converging else "active"
    m = march_hopper(phi, phi_w, theta_w, height, 0.1 * height, nx=16, frame="axisymmetric", closure=closure)
    assert m.balance_residual() < 1e-12  # every kept row's r-weighted traction balance closes
    assert m.force_residual() < 1e-12
    assert np.all(m.rows_p[1:] > 0)
    tau_ok = np.allclose(-m.tau_right[1:], math.tan(math.radians(phi_w)) * m.sigma_n_right[1:], rtol=1e-9, atol=1e-12)
    assert tau_ok
