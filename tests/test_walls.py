"""Wall loads of every vessel (issue 18, theory §12): Janssen's saturation in the plane
and in the cylinder, the vertical force balance of a closed bin, the smooth silo's exact
active state, the hopper's mirror symmetry, the Janssen closed form, the CLI and the
Dataset."""

from __future__ import annotations

import json
import math
from typing import Any

import numpy as np
import pytest

import sfr
from sfr.walls import WallLoads, janssen, tractions, wall_loads

xr = pytest.importorskip("xarray")

MU20 = math.tan(math.radians(20.0))


# ------------------------------------------------------------------ Janssen saturation
def test_plane_rough_silo_saturates_at_janssen() -> None:
    """phi = 30, phi_w = 20, W = 20 d, marched 900 d deep (40 cells across). K (the
    deepest row's wall sigma_n over its mean vertical stress) 0.3439: e-fold depth
    W/(2 K tan phi_w) = 79.9 d, so 900 d is 11.3 e-folds. Estimator: the depth-weighted
    mean of sigma_n over the rows between 10 and 11 e-fold depths (both walls), and the
    deepest row itself, each within 0.1 % of f_g W/(2 tan phi_w)."""
    w = sfr.RoughSilo(phi=30, phi_w=20, width=20, height=900, stress="march").wall_loads()
    assert w.saturation == pytest.approx(20 / (2 * MU20), rel=1e-15)
    assert 0.3 < w.k < 0.4 and w.efold_depth == pytest.approx(20 / (2 * w.k * MU20))
    assert w.depth[-1] >= 11 * w.efold_depth - 1e-9
    window = w.saturated((10.0, 11.0))
    deepest = w.sigma_n[:, -1] / w.saturation - 1
    print(f"K {w.k:.5f}, e-fold {w.efold_depth:.3f} d, window mean {window:.3e}, deepest {deepest}")
    assert abs(window) < 1e-3 and np.all(np.abs(deepest) < 1e-3)
    # fully mobilised friction on both walls at every depth below the surface
    assert np.allclose(w.tau[:, 1:], MU20 * w.sigma_n[:, 1:], rtol=1e-9)
    # the Janssen curve with the state's (deep) K follows the march within 2 % of the
    # saturation (measured 1.7 %: near the surface the state's K differs from the deep one)
    dev = np.abs(w.sigma_n - w.janssen).max() / w.saturation
    print(f"max |sigma_n - Janssen| / saturation {dev:.4f}")
    assert dev < 2e-2


def test_cylinder_saturates_at_janssen() -> None:
    """The rough cylinder (R = 10 d, phi_w = 20), marched 460 d deep: e-fold depth
    R/(2 K tan phi_w) = 40.0 d (K 0.3431), 11.5 e-folds. The same estimator, against
    f_g R/(2 tan phi_w)."""
    w = sfr.CylindricalSilo(phi=30, phi_w=20, diameter=20, height=460).wall_loads()
    assert w.frame == "axisymmetric" and w.walls == ("wall",)
    assert w.saturation == pytest.approx(10 / (2 * MU20), rel=1e-15)
    assert w.depth[-1] >= 11 * w.efold_depth
    window = w.saturated((10.0, 11.0))
    deepest = w.sigma_n[0, -1] / w.saturation - 1
    print(f"K {w.k:.5f}, e-fold {w.efold_depth:.3f} d, window mean {window:.3e}, deepest {deepest:.3e}")
    assert abs(window) < 1e-3 and abs(deepest) < 1e-3


def test_a_smooth_wall_never_saturates_and_a_too_shallow_window_is_refused() -> None:
    w = sfr.RoughSilo(width=20, height=40, stress="march").wall_loads()
    with pytest.raises(ValueError, match="efolds"):
        w.saturated((10.0, 11.0))  # 40 d is half an e-fold
    s = sfr.Silo(width=20, height=20).wall_loads()
    assert math.isinf(s.saturation) and math.isinf(s.efold_depth)


# ------------------------------------------------------------------ force balance
@pytest.mark.parametrize("make, weight", [
    (lambda: sfr.RoughSilo(width=20, height=120, stress="march"), 20 * 120),
    (lambda: sfr.RoughSilo(phi_w=30, width=16, height=60, stress="march"), 16 * 60),
    (lambda: sfr.CylindricalSilo(diameter=20, height=120), 0.5 * 10**2 * 120),  # per radian: ∫ r dr dz
])
def test_closed_bin_resultants_balance_the_weight(make: Any, weight: float) -> None:
    """The marched bin (no orifice in the stress state): the vertical wall resultants plus
    the floor load equal the weight to 1e-8 relative; the weight is the exact area (or
    r-weighted area), not the march's sum; the per-depth loads integrate (trapezoid rule
    over the rows) to the march's resultants within 1e-3."""
    w = make().wall_loads()
    assert w.weight == pytest.approx(weight, rel=1e-12)
    total = w.force_v.sum() + w.floor
    print(f"{w.preset}: walls {w.force_v}, floor {w.floor:.6f}, weight {weight}, balance {abs(total / weight - 1):.2e}")
    assert abs(total / weight - 1) < 1e-8 and w.balance() < 1e-8
    assert 0 < w.floor < weight and np.all(w.force_v > 0)
    quad = np.array([np.trapezoid(q, w.depth) for q in w.q_v])
    assert np.allclose(quad, w.force_v, rtol=1e-3)


def test_hopper_orifice_level_balance() -> None:
    """A marched wedge hopper: walls plus the load at the orifice level carry the weight
    of the trapezoid of material ((b_top + b_orifice) H) to 1e-8."""
    h = sfr.Hopper(theta_w=15, height=30, orifice=6, stress="march")
    w = h.wall_loads()
    b_top = 3 + 30 * math.tan(math.radians(15))
    assert w.weight == pytest.approx((b_top + 3) * 30, rel=1e-12)
    assert w.balance() < 1e-8


# ------------------------------------------------------------------ smooth walls
def test_smooth_silo_is_exactly_the_active_state() -> None:
    """Silo (exact state) and RoughSilo(phi_w=0) marched: tau = 0 and sigma_n = K_a z with
    K_a = (1 - sin phi)/(1 + sin phi); no wall friction, so the floor carries the weight."""
    for phi in (25.0, 30.0, 40.0):
        ka = (1 - math.sin(math.radians(phi))) / (1 + math.sin(math.radians(phi)))
        for w in (sfr.Silo(phi=phi, width=20, height=30).wall_loads(),
                  sfr.RoughSilo(phi=phi, phi_w=0, width=20, height=30, stress="march").wall_loads()):
            assert np.abs(w.tau).max() < 1e-12
            assert np.abs(w.sigma_n - ka * w.depth).max() < 1e-10 * 30
            assert w.k == pytest.approx(ka, rel=1e-12)
            assert np.allclose(w.janssen, ka * w.depth, rtol=1e-12, atol=1e-12)
            assert w.floor == pytest.approx(20 * 30, rel=1e-10) and np.abs(w.force_v).max() < 1e-9
            assert np.allclose(w.force_h, 0.5 * ka * 30**2, rtol=1e-10)
    assert sfr.Silo(width=20, height=20).wall_loads().source == "exact"


# ------------------------------------------------------------------ hoppers
@pytest.mark.parametrize("hopper", [sfr.Hopper(theta_w=15, stress="march"), sfr.Hopper(theta_w=10, stress="moc"),
                                    sfr.Hopper(theta_w=20, phi_w=25, stress="march")])
def test_hopper_walls_are_loaded_and_mirror_symmetric(hopper: sfr.Hopper) -> None:
    w = hopper.wall_loads()
    below = w.depth > 0
    for a in (w.sigma_n, w.tau, w.q_v, w.q_h):
        assert np.isfinite(a).all()
    assert (w.sigma_n[:, below] > 0).all() and (w.tau[:, below] > 0).all()
    scale = np.abs(w.sigma_n).max()
    assert np.abs(w.sigma_n[0] - w.sigma_n[1]).max() < 1e-12 * scale
    assert np.abs(w.tau[0] - w.tau[1]).max() < 1e-12 * scale
    assert np.allclose(w.x_wall[0], -w.x_wall[1], rtol=0, atol=1e-12)
    # the wall runs along theta_w from the top corner (the mesh's first wall node lies
    # below the corner fan)
    t = math.tan(math.radians(hopper.theta_w))
    assert np.allclose(w.x_wall[1], hopper.orifice / 2 + (hopper.height - w.depth) * t, rtol=1e-12)
    assert np.allclose(w.s[1], w.depth / math.cos(math.radians(hopper.theta_w)))


def test_moc_and_march_wall_loads_agree() -> None:
    """The two stress sources of the rough silo give the same wall stresses where both
    exist (within 2 % of the deepest value: the mesh is first order at the walls)."""
    a = sfr.RoughSilo(width=20, height=40, stress="moc").wall_loads()
    b = sfr.RoughSilo(width=20, height=40, stress="march").wall_loads()
    sn_b = np.interp(a.depth, b.depth, b.sigma_n[0])
    assert a.source == "moc" and b.source == "march"
    assert np.abs(a.sigma_n[0] - sn_b).max() < 0.02 * b.sigma_n[0, -1]


# ------------------------------------------------------------------ Janssen closed form
@pytest.mark.parametrize("theta_w, axi, k", [(0.0, False, 0.4), (0.0, True, 0.4), (12.0, False, 0.36),
                                             (12.0, True, 0.36), (20.0, False, 0.27)])
def test_janssen_closed_form_solves_the_slice_balance(theta_w: float, axi: bool, k: float) -> None:
    """The closed form against an RK4 integration of d(b^m s)/dz = b^m - m K (t + mu)
    b^(m-1) s (0.001 d steps); (theta_w 20, K 0.27) is near the logarithmic case."""
    b0, mu, t, m = 10.0, MU20, math.tan(math.radians(theta_w)), 2 if axi else 1
    zz = np.linspace(0, 25, 25001)

    def rhs(z: float, q: float) -> float:
        b = b0 - z * t
        return b**m - m * k * (t + mu) * q / b

    q, out = 0.0, [0.0]
    for z0, z1 in zip(zz[:-1], zz[1:]):
        hh = z1 - z0
        k1 = rhs(z0, q)
        k2 = rhs(z0 + hh / 2, q + hh / 2 * k1)
        k3 = rhs(z0 + hh / 2, q + hh / 2 * k2)
        k4 = rhs(z1, q + hh * k3)
        q += hh / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        out.append(q)
    ref = k * np.array(out) / (b0 - zz * t) ** m
    got = janssen(zz, b0, 20.0, k, theta_w, axi)
    assert np.abs(got - ref).max() < 1e-9 * ref.max()


def test_janssen_and_tractions_refuse_bad_input() -> None:
    with pytest.raises(ValueError, match="half_width"):
        janssen([1.0], -1.0, 20.0, 0.4)
    with pytest.raises(ValueError, match="invalid k"):
        janssen([1.0], 10.0, 20.0, 0.0)
    with pytest.raises(ValueError, match="phi_w"):
        janssen([1.0], 10.0, 95.0, 0.4)
    with pytest.raises(ValueError, match="depth"):
        janssen([100.0], 10.0, 20.0, 0.4, theta_w=20.0)  # below the apex
    with pytest.raises(ValueError, match="phi"):
        tractions(1.0, 0.0, 90.0, 0.0)
    with pytest.raises(TypeError, match="source"):
        wall_loads(sfr.Couette())


def test_tractions_match_the_stress_tensor() -> None:
    rng = np.random.default_rng(3)
    p, psi, alpha = rng.uniform(0.1, 5, 20), rng.uniform(-3, 3, 20), rng.uniform(-3, 3, 20)
    s = math.sin(math.radians(35.0))
    sn, tau = tractions(p, psi, 35.0, alpha)
    for i in range(20):
        c, d = math.cos(2 * psi[i]), math.sin(2 * psi[i])
        S = p[i] * np.array([[1 + s * c, s * d], [s * d, 1 - s * c]])
        n = np.array([math.cos(alpha[i]), math.sin(alpha[i])])
        t = np.array([-n[1], n[0]])
        assert sn[i] == pytest.approx(n @ S @ n, rel=1e-12) and tau[i] == pytest.approx(t @ S @ n, abs=1e-12)


# ------------------------------------------------------------------ result interface, CLI
def test_result_interface_and_round_trip(tmp_path: Any) -> None:
    pytest.importorskip("netCDF4")
    w = sfr.ConicalHopper(theta_w=15, height=20).wall_loads()
    assert isinstance(w, WallLoads) and isinstance(w, sfr.Result)
    ds = w.to_dataset()
    assert ds["depth"].attrs["positive"] == "down" and ds["depth"].attrs["axis"] == "Z"
    for k in ("wall_sigma_n_wall", "wall_tau_wall", "wall_janssen", "wall_floor_load", "wall_force_vertical_wall"):
        assert "units" in ds[k].attrs and "long_name" in ds[k].attrs
    w.to_netcdf(tmp_path / "w.nc")
    back = xr.open_dataset(tmp_path / "w.nc")
    try:
        assert np.array_equal(back["wall_sigma_n_wall"].values, w.sigma_n[0])
        assert back.attrs["stress_source"] == "march"
    finally:
        back.close()
    s = json.loads(json.dumps(w.summary()))
    assert s["walls"] == ["wall"] and s["balance"] < 1e-8 and len(s["table"]) == 8
    assert repr(w).startswith("WallLoads(depth:")
    fig = w.plot()
    assert fig.axes[0].get_ylabel().startswith("depth")
    # wall_stresses() delegates: the march's sign of tau (negative holding the material up)
    c = sfr.CylindricalSilo(height=30)
    depth, sn, tau = c.wall_stresses()
    wl = c.wall_loads()
    assert np.array_equal(depth, wl.depth) and np.array_equal(sn, wl.sigma_n[0]) and np.array_equal(-tau, wl.tau[0])


def test_flow_results_give_their_presets_wall_loads() -> None:
    flow = sfr.RoughSilo(width=12, height=16, orifice=4, cell=1.0, stress="march").solve()
    a, b = flow.wall_loads(), flow.params.wall_loads()
    assert np.array_equal(a.sigma_n, b.sigma_n)
    res = sfr.Silo(width=12, height=12, cell=1.0).solve()
    assert np.array_equal(res.wall_loads().sigma_n, sfr.Silo(width=12, height=12, cell=1.0).wall_loads().sigma_n)


@pytest.mark.parametrize("argv", [
    ["rough-silo", "--stress", "march", "--width", "12", "--height", "16", "--orifice", "4", "--cell", "1"],
    ["hopper", "--height", "12", "--cell", "1", "--nodes", "20"],
    ["silo", "--width", "12", "--height", "12", "--cell", "1", "--figure", "none"],
    ["cylindrical-silo", "--diameter", "10", "--height", "12", "--orifice", "4"],
    ["conical-hopper", "--height", "12", "--orifice", "4"],
])
def test_cli_wall_loads(argv: list[str], tmp_path: Any, capsys: pytest.CaptureFixture[str]) -> None:
    """--wall-loads prints the table (depth, sigma_n, tau, Janssen) and adds the fields to
    --save."""
    from sfr.cli import main

    pytest.importorskip("netCDF4")
    out = tmp_path / "w.nc"
    assert main(argv + ["--wall-loads", "--save", str(out), "--no-progress"]) == 0
    text = capsys.readouterr().out
    assert "wall loads (theory 12" in text and "Janssen" in text and "sigma_n" in text
    ds = xr.open_dataset(out)
    try:
        assert "wall_janssen" in ds and "wall_weight" in ds
        assert ("wall_floor_load" in ds) == (ds.attrs["wall_loads_source"] != "moc")  # the mesh gives no floor load
        assert any(k.startswith("wall_sigma_n_") for k in ds.data_vars)
    finally:
        ds.close()
    assert main(argv + ["--wall-loads", "--json", "--no-progress"]) == 0
    s = json.loads(capsys.readouterr().out)
    assert s["wall_loads"]["source"] in ("exact", "moc", "march")
    assert main(argv + ["--no-progress"]) == 0
    assert "wall loads" not in capsys.readouterr().out
