"""Couette and plate dragging on 2D grids (polar, x-periodic planar) against the 1D
solutions, frame indifference, conservation."""

from __future__ import annotations

import numpy as np
import pytest

import sfr
from sfr.shear2d import Couette2D, PlateDrag2D


def centres(res: sfr.shear2d.Shear2DResult) -> tuple[np.ndarray, np.ndarray]:
    s = res.s_lo + (np.arange(res.ns) + 0.5) * (res.s_hi - res.s_lo) / res.ns
    t = res.t_lo + (np.arange(res.nt) + 0.5) * (res.t_hi - res.t_lo) / res.nt
    return np.meshgrid(s, t, indexing="ij")


def test_couette_2d_matches_the_radial_solution():
    r = Couette2D(r_w=20, r_outer=30, cell=0.1, cell_t=1.5).solve()
    d = r.compare_1d()
    print(f"Couette 2D vs 1D after convolution: {d:.2e}; slip {r.slip_ratio:.6f}")
    assert d < 1e-3
    assert r.divergence < 1e-12 and r.t_variation < 1e-12
    assert r.method == "direct"
    # the field is a rotation about the axis: u_r = 0, u_theta independent of theta
    assert np.abs(r.u_s).max() < 1e-10


def test_plate_drag_2d_matches_the_1d_solution():
    p = PlateDrag2D(q0=10, depth=40, width=40, cell=0.1, cell_t=2.5).solve()
    d = p.compare_1d()
    print(f"plate drag 2D vs 1D after convolution: {d:.2e}")
    assert d < 1e-3
    assert p.divergence < 1e-12 and p.t_variation < 1e-12


def test_frame_indifference_in_2d():
    # Couette with both cylinders turning; the same problem posed in a frame rotating at
    # -omega (both wall speeds + omega r) differs by exactly the rigid rotation omega r
    om = 0.37
    a = Couette2D(v_inner=1.0, v_outer=0.6).solve()
    b = Couette2D(v_inner=1.0 + om * 20, v_outer=0.6 + om * 30).solve()
    R, T = centres(a)
    x, y = R * np.cos(T), R * np.sin(T)
    assert np.abs((b.u_x - a.u_x) - (-om * y)).max() < 1e-10
    assert np.abs((b.u_y - a.u_y) - (om * x)).max() < 1e-10
    assert b.rigid - a.rigid == pytest.approx(om, abs=1e-12)
    # plate and floor both moving: a translating frame adds a uniform velocity
    c = PlateDrag2D(v_plate=1.0, v_base=0.2).solve()
    e = PlateDrag2D(v_plate=0.55, v_base=-0.25).solve()
    assert np.abs((c.u_x - e.u_x) - 0.45).max() < 1e-12
    assert np.abs(c.u_y - e.u_y).max() < 1e-12


def test_shear2d_errors_name_the_parameter():
    with pytest.raises(ValueError, match="r_outer"):
        Couette2D(r_w=20, r_outer=15).solve()
    with pytest.raises(ValueError, match="nt|cell_t"):
        PlateDrag2D(cell_t=3.0).solve()
    with pytest.raises(ValueError, match="phi"):
        Couette2D(phi=0)
    with pytest.raises(ValueError, match="kernel"):
        Couette2D(kernel="box")  # type: ignore[arg-type]


def test_compare_1d_refuses_frames_the_1d_reference_does_not_have():
    with pytest.raises(ValueError, match="v_outer"):
        Couette2D(v_outer=0.5).solve().compare_1d()
    with pytest.raises(ValueError, match="v_base"):
        PlateDrag2D(v_base=0.3).solve().compare_1d()


def _rel(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.abs(np.asarray(a) - np.asarray(b)).max() / np.abs(np.asarray(b)).max())


def test_couette_2d_multigrid_equals_direct():
    # 100 x 128 cells: halves to 50 x 64 (the preset's cell_t = 1.5 gives 126 columns)
    kw = dict(r_w=20, r_outer=30, cell=0.1, cell_t=1.473)
    a = Couette2D(**kw, solver="direct").solve()
    b = Couette2D(**kw, solver="multigrid").solve()
    assert (a.method, b.method, b.nt) == ("direct", "multigrid", 128)
    for name in ("rho", "u_star_t", "u_t", "profile_u"):
        d = _rel(getattr(b, name), getattr(a, name))
        print(f"Couette2D multigrid vs direct, {name}: {d:.1e}")
        assert d <= 1e-9, name
    assert b.dropped_row_residual < 1e-9
    assert abs(b.compare_1d() - a.compare_1d()) < 1e-9


def test_plate_drag_2d_multigrid_equals_direct():
    kw = dict(q0=10, depth=40, width=40, cell=0.1, cell_t=2.5)
    a = PlateDrag2D(**kw, solver="direct").solve()
    b = PlateDrag2D(**kw, solver="multigrid").solve()
    assert (a.method, b.method) == ("direct", "multigrid")
    for name in ("rho", "u_t", "profile_u"):
        assert _rel(getattr(b, name), getattr(a, name)) <= 1e-9, name


def test_shear2d_solver_choice_is_checked():
    # 127 columns do not halve: multigrid is refused naming the solver, auto falls back to LU
    with pytest.raises(ValueError, match="solver"):
        Couette2D(cell_t=1.49, solver="multigrid").solve()
    assert Couette2D(cell_t=1.49, solver="auto").solve().method == "direct"
    with pytest.raises(ValueError, match="solver"):
        PlateDrag2D(solver="amg")  # type: ignore[arg-type]
