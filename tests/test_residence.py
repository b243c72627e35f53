"""Residence times (issue 18, theory §13): streamlines, travel times, the RTD."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
import pytest

import sfr
from sfr.residence import pollock, residence_times, travel_times


@dataclass
class _Field:
    """A face field on a grid (the minimal flow residence_times accepts)."""

    face_ux: Any
    face_uy: Any
    x: Any
    y: Any
    cell: float
    axisymmetric: bool = False


@pytest.fixture(scope="module")
def silo() -> sfr.SiloResult:
    return sfr.Silo(width=30, height=30, orifice=4, cell=0.5).solve()


def test_uniform_plug_time_is_height_over_speed() -> None:
    """A full-width orifice makes the silo a plug: u* = (0, -1) to 1e-14, T = H/1."""
    res = sfr.Silo(width=10, height=20, orifice=10, cell=0.5).solve()
    rt = res.residence_times(37)
    assert not rt.stalled.any()
    np.testing.assert_allclose(rt.time, 20.0, rtol=1e-12, atol=0)
    np.testing.assert_allclose(rt.exit_y, 0.0, atol=1e-12)
    assert rt.ordering() == "first-in-first-out"
    # a plug of speed 0.37 on a non-square grid: T = H / 0.37 to round-off, any start
    ny, nx, h = 23, 7, 0.3
    f = _Field(np.zeros((ny, nx + 1)), np.full((ny + 1, nx), -0.37), (np.arange(nx) + 0.5) * h - 1.0,
               (np.arange(ny) + 0.5) * h, h)
    rt = residence_times(f, 11)
    np.testing.assert_allclose(rt.time, ny * h / 0.37, rtol=1e-13)
    t = pollock(f.face_ux, f.face_uy, h, (-1.0, 0.0), [0.0, 0.7], [5.0, 1.234])["time"]
    np.testing.assert_allclose(t, [5.0 / 0.37, 1.234 / 0.37], rtol=1e-13)


def test_pollock_is_exact_for_a_linear_field() -> None:
    """A stagnation-point flow u = (a x, -a y) is linear, so Pollock is exact:
    from (x0, y0) to y1 the time is ln(y0/y1)/a and x grows as y0/y."""
    a, h, n = 0.2, 0.25, 40
    xf = 0.5 + np.arange(n + 1) * h
    yf = 0.5 + np.arange(n + 1) * h
    fx = np.repeat((a * xf)[None, :], n, axis=0)
    fy = np.repeat((-a * yf)[:, None], n, axis=1)
    out = pollock(fx, fy, h, (0.5, 0.5), [1.0], [8.0])
    y_exit, x_exit = out["exit_y"][0], out["exit_x"][0]
    if math.isclose(y_exit, 0.5):  # left through the bottom
        assert out["time"][0] == pytest.approx(math.log(8.0 / 0.5) / a, rel=1e-12)
        assert x_exit == pytest.approx(1.0 * 8.0 / 0.5, rel=1e-12)
    else:  # through the right side x = 10.5
        assert x_exit == pytest.approx(10.5, rel=1e-12)
        assert out["time"][0] == pytest.approx(math.log(10.5 / 1.0) / a, rel=1e-12)
        assert y_exit == pytest.approx(8.0 / 10.5, rel=1e-12)


def test_rtd_integrates_to_one_and_the_mean_is_volume_over_discharge(silo: sfr.SiloResult) -> None:
    rt = silo.residence_times(800)
    assert not rt.stalled.any()
    assert float(np.sum(rt.E * np.diff(rt.bin_edges))) == pytest.approx(1.0, abs=1e-12)
    assert rt.F[-1] == pytest.approx(1.0, abs=1e-12)
    assert float(rt.cdf(np.inf)) == pytest.approx(1.0, abs=1e-12)
    assert np.all(np.diff(rt.F) >= 0)
    assert rt.discharge == pytest.approx(4.0, rel=1e-9)  # the orifice's normalisation
    # the equal-flux quadrature of the stream tubes: measured 0.979 at 800 lines; the
    # missing part is the slow tail from the corners (0.927 / 0.964 / 0.984 at 100 / 400 /
    # 1600 lines on a 40 d silo)
    ratio = rt.mean_time / rt.volume_over_discharge
    assert 0.96 < ratio <= 1.0, ratio
    assert rt.ordering() == "core flow" and rt.rank_correlation > 0.99


def test_mean_converges_to_volume_over_discharge_in_a_hopper() -> None:
    """A hopper has no dead corners: the mean is V/Q to 0.3 % (measured 0.9985)."""
    rt = sfr.Hopper(theta_w=20, stress="march").solve().residence_times(400)
    assert not rt.stalled.any()
    assert rt.mean_time / rt.volume_over_discharge == pytest.approx(1.0, abs=3e-3)


def test_mirror_symmetry(silo: sfr.SiloResult) -> None:
    rt = silo.residence_times(60)
    np.testing.assert_allclose(rt.seed_x, -rt.seed_x[::-1], atol=1e-12)
    np.testing.assert_allclose(rt.time, rt.time[::-1], rtol=1e-9)
    ru = silo.residence_times(60, field="u")
    np.testing.assert_allclose(ru.time, ru.time[::-1], rtol=1e-9)
    assert abs(ru.mean_time / rt.mean_time - 1) < 0.05  # u and u* streamlines agree to a few %


def test_stalled_streamlines_are_reported(silo: sfr.SiloResult) -> None:
    rt = silo.residence_times(200, t_max=400.0)
    assert rt.stalled.any() and not rt.stalled.all()
    assert rt.stalled_fraction == pytest.approx(rt.stalled.sum() / 200)
    assert rt.F[-1] == pytest.approx(1 - rt.stalled_fraction)
    ds = rt.to_dataset()
    assert int(ds["stalled"].sum()) == int(rt.stalled.sum())
    assert np.all(ds["travel_time"].values[rt.stalled] <= 400.0)  # the time travelled when stalled
    assert np.all(rt.time[~rt.stalled] <= 400.0)
    # the corners stall: the outermost seeds
    assert rt.stalled[0] and rt.stalled[-1] and not rt.stalled[100]


def test_axisymmetric_plug_is_height_over_speed() -> None:
    res = sfr.CylindricalSilo(diameter=10, height=20, orifice=10, cell=0.5, phi_w=0).solve()
    rt = res.residence_times(25)
    np.testing.assert_allclose(rt.time, 20.0, rtol=1e-12)
    # equal flux per seed in (r, z): seeds at r = R sqrt((k + 1/2)/n)
    np.testing.assert_allclose(rt.seed_x, 5.0 * np.sqrt((np.arange(25) + 0.5) / 25), rtol=1e-12)
    assert rt.mean_time == pytest.approx(rt.volume_over_discharge, rel=1e-12)


def test_axisymmetric_rtd_is_r_weighted() -> None:
    """Columns of speed u_i (a divergence-free field in (r, z)): T_i = H/u_i, and the
    share of streamlines with T_i is the column's flux per radian u_i r_i h / Q, not its
    planar share; the mean is exactly V/Q = H R²/2 / Q."""
    nr, nz, h, H = 8, 10, 0.5, 5.0
    r = (np.arange(nr) + 0.5) * h
    speed = 1.0 + 0.5 * np.arange(nr)  # faster outwards
    f = _Field(np.zeros((nz, nr + 1)), np.repeat(-speed[None, :], nz + 1, axis=0), r, (np.arange(nz) + 0.5) * h, h,
               axisymmetric=True)
    n = 4000
    rt = residence_times(f, n)
    np.testing.assert_allclose(np.sort(np.unique(rt.time.round(9))), np.sort(H / speed), rtol=1e-9)
    share = speed * r * h / np.sum(speed * r * h)
    got = np.array([np.sum(rt.weight[np.isclose(rt.time, H / s, rtol=1e-9)]) for s in speed])
    np.testing.assert_allclose(got, share, atol=1.0 / n)
    planar = speed / speed.sum()
    assert np.abs(got - planar).max() > 20.0 / n  # the r-weighting matters here
    assert rt.mean_time == pytest.approx(H * (nr * h) ** 2 / 2 / rt.discharge, rel=1.0 / n)
    assert rt.rank_correlation < -0.95  # the outside first (measured -0.974: tied ranks within a column)


def test_dataset_cf_and_summary(silo: sfr.SiloResult) -> None:
    rt = silo.residence_times(50)
    ds = rt.to_dataset()
    for name in ("travel_time", "E", "F", "weight", "mean_residence_time", "volume_over_discharge"):
        assert ds[name].attrs["units"] in sfr._result.UNITS and ds[name].attrs["long_name"]
    assert "velocity unit" in ds["travel_time"].attrs["long_name"]
    assert "time_scale" in ds.attrs and ds.attrs["ordering"] == "core flow"
    s = rt.summary()
    assert s["streamlines"] == 50 and s["mean_residence_time"] == pytest.approx(rt.mean_time)
    assert repr(rt).startswith("ResidenceTimes(")


def test_bad_arguments(silo: sfr.SiloResult) -> None:
    with pytest.raises(ValueError, match="streamlines"):
        silo.residence_times(0)
    with pytest.raises(ValueError, match="field"):
        silo.residence_times(10, field="v")
    with pytest.raises(ValueError, match="t_max"):
        silo.residence_times(10, t_max=-1.0)
    with pytest.raises(ValueError, match="bins"):
        silo.residence_times(10, bins=[3.0, 1.0])
    with pytest.raises(TypeError, match="flow"):
        residence_times(object())
    with pytest.raises(ValueError, match="face_uy"):
        residence_times(_Field(np.zeros((3, 4)), np.full((4, 3), np.nan), np.arange(3.0), np.arange(3.0), 1.0))
    with pytest.raises(ValueError, match="inflow"):
        residence_times(_Field(np.zeros((3, 4)), np.zeros((4, 3)), np.arange(3.0), np.arange(3.0), 1.0))
    with pytest.raises(ValueError, match="x, y"):
        travel_times(silo, [0.0, 1.0], [1.0])


def test_monte_carlo_tracers_arrival_distribution_agrees_with_the_continuum_rtd() -> None:
    """The Spot Model's tracers against the continuum RTD from the free surface to the
    orifice (theory §13.4): 16 drains of the 16 x 16 d silo (V_s = 0.0125 d², 32
    substeps), 256 tracers each at random shares of the surface inflow, 0.5 d below it,
    released at step 12 once the spots fill the silo. The arrival times' quartile shares
    agree with those of the continuum times through u from the same points within the
    error of 16 runs (Hotelling's T² over runs, exact F test; measured p = 0.24, z within
    1.9; p = 0.02, 0.93, 0.13 for seeds 1-3), and the mean within 1 % (restricted to the 88
    dt observed: -0.15 +- 0.08 dt of 56; -0.21 +- 0.05 over four seeds: the walk's
    O(1/substeps) time-step bias, -0.78 at 8 substeps). The test has power: continuum
    times off by 2 % are rejected, and so are 8 substeps (benches/mc_rtd_convergence.py).
    Finer comparisons resolve the front's spread (4 % of the tracers ahead of the fastest
    continuum path), which shrinks with the substeps and the spot volume."""
    from sfr.paper import mc_arrival_comparison
    from sfr.residence import _share_test

    out = mc_arrival_comparison()
    assert isinstance(out, sfr.residence.DrainComparison)
    assert out.runs == 16 and out.tracers == 16 * 256 and out.lost == 0, (out.tracers, out.lost)
    assert 0 < out.censored < 0.25 * out.tracers  # the slowest tracers are in the last bin, still inside
    assert out.p_value > 0.01 and out.summary()["agrees"], (out.p_value, out.z)
    # the mean (of min(T, 88 dt)) within 1 %: the walk's time step leaves -0.2 dt (theory §13.4)
    mean_c = float(np.mean(np.minimum(out.continuum_time, out.horizon)))
    assert abs(out.mean_difference) < 0.01 * mean_c, (out.mean_difference, mean_c)
    assert np.all(out.edges[1:-1] == np.round(out.edges[1:-1]))  # whole steps: exits timed k + 1/2
    # power: a time scale off by 2 % is detected
    runs = out.per_run()
    scaled = _share_test([m for m, _ in runs], [c * 1.02 for _, c in runs], 4, out.horizon, True)
    assert scaled["p_value"] < 1e-3, scaled["p_value"]


def test_share_test_is_calibrated_under_the_null() -> None:
    """Hotelling's T² of the share differences over runs is calibrated when the MC times
    have the continuum's law: 400 synthetic comparisons of 16 runs x 256 tracers whose two
    times are paired (a Gaussian copula, correlation 0.98, as a tracer's MC and continuum
    times are), share a per-run shift (the tracers of one run are alike), start at a
    sharp front (40.25) and have a long tail; the MC times are rounded to whole steps + 1/2
    and censored at 88 as a drain's are. The rejection rates at 5 % and 1 % are within
    three binomial errors of their nominal values."""
    from scipy.stats import gamma, norm

    from sfr.residence import _share_test

    rng = np.random.default_rng(7)
    rho = 0.98
    ps = []
    for _ in range(400):
        mc, cont = [], []
        for _ in range(16):
            z = rng.standard_normal(256)
            zm = rho * z + math.sqrt(1.0 - rho**2) * rng.standard_normal(256)
            shift = rng.normal(0.0, 0.3)
            c = 40.25 + shift + gamma.ppf(norm.cdf(z), 1.2, scale=20.0)
            t = 40.25 + shift + gamma.ppf(norm.cdf(zm), 1.2, scale=20.0)
            mc.append(np.where(t < 88.0, np.floor(t) + 0.5, np.inf))
            cont.append(c)
        ps.append(_share_test(mc, cont, 4, 88.0, True)["p_value"])
    ps = np.array(ps)
    assert abs(np.mean(ps < 0.05) - 0.05) < 3 * math.sqrt(0.05 * 0.95 / 400), np.mean(ps < 0.05)
    assert np.mean(ps < 0.01) < 0.01 + 3 * math.sqrt(0.01 * 0.99 / 400)


def test_compare_drains_refuses_identical_runs_and_merged_bins() -> None:
    """The same drain five times has no error estimate (before: p = 1 for any offset) and
    is refused, and so are runs whose shares do not vary (no error estimate); a y_from
    above every tracer, and bin edges on one whole step, are named."""
    from sfr.montecarlo import SpotSimulation

    silo = sfr.Silo(width=10, height=10, cell=0.5)
    flow = silo.solve()
    tr = np.stack([np.linspace(-3, 3, 8), np.full(8, 8.0)], axis=1)
    d = SpotSimulation(silo, substeps=2).drain(60, tracers=tr, spot_volume=0.2, record_every=2, seed=1, release=4)
    with pytest.raises(ValueError, match="runs 0 and 1 are the same drain"):
        sfr.residence.compare_drains(flow, [d] * 5, None, None, bins=2)
    e = SpotSimulation(silo, substeps=2).drain(60, tracers=tr, spot_volume=0.2, record_every=2, seed=2, release=4)
    with pytest.raises(ValueError, match="no tracer crossed y_from"):
        sfr.residence.compare_drains(flow, [d, e], 9.5, None, bins=2)
    from sfr.residence import _share_test

    # runs without spread (before: p = 1 for an offset of 30): no error estimate, refused
    c = [np.linspace(40.0, 80.0, 64)] * 5
    for mc in ([x + 30.0 for x in c], c):
        with pytest.raises(ValueError, match="do not vary"):
            _share_test(mc, c, 2, 200.0, False)

    with pytest.raises(ValueError, match="same whole step"):
        _share_test([np.full(8, 3.5)] * 4, [np.linspace(3.0, 3.4, 8)] * 4, 4, 88.0, True)


def test_drain_release_holds_the_tracers_and_not_the_spots() -> None:
    """release = k: the tracers stand still for k steps; the spots' history is that of
    release = 0 with the same seed (the tracers are passive)."""
    from sfr.montecarlo import SpotSimulation

    sim = SpotSimulation(sfr.Silo(width=8, height=8, orifice=2, spot_size=2, cell=0.5), substeps=2)
    tr = np.array([[0.0, 7.5], [1.0, 4.0]])
    a = sim.drain(20, tracers=tr, spot_volume=0.2, seed=3)
    b = sim.drain(20, tracers=tr, spot_volume=0.2, seed=3, release=10)
    assert b.release == 10 and a.release == 0
    for fa, fb in zip(a.spots, b.spots):
        np.testing.assert_array_equal(fa, fb)
    np.testing.assert_array_equal(b.positions[:6], np.broadcast_to(tr, (6, 2, 2)))  # frames at steps 0..5 (every 1)
    np.testing.assert_array_equal(b.positions[10], tr)
    assert np.any(b.positions[-1] != tr) and np.any(a.positions[10] != tr)
    with pytest.raises(ValueError, match="release"):
        sim.drain(20, tracers=tr, spot_volume=0.2, release=21)


def test_cli_residence(tmp_path: Any, capsys: pytest.CaptureFixture[str]) -> None:
    """--residence adds the residence summary to the printed one and the RTD to --save."""
    import json

    import xarray as xr

    from sfr.cli import main

    pytest.importorskip("netCDF4")
    out = tmp_path / "h.nc"
    assert main(["hopper", "--height", "12", "--cell", "1", "--nodes", "20", "--residence", "--json", "--save",
                 str(out), "--no-progress"]) == 0
    s = json.loads(capsys.readouterr().out)
    ds = xr.open_dataset(out)
    try:
        assert {"residence_travel_time", "residence_E", "residence_F", "residence_path_xy"} <= set(ds.data_vars)
        assert s["residence"]["mean_residence_time"] == pytest.approx(float(ds["residence_mean_residence_time"]))
        assert s["residence"]["streamlines"] == ds.sizes["streamline"] == 200
    finally:
        ds.close()
    assert main(["cylindrical-silo", "--diameter", "10", "--height", "12", "--orifice", "4", "--residence",
                 "--no-progress"]) == 0
    text = capsys.readouterr().out
    assert "residence times" in text and "mean_residence_time" in text
    assert main(["silo", "--width", "12", "--height", "12", "--cell", "1", "--figure", "none", "--residence",
                 "--no-progress"]) == 0
    assert "ordering" in capsys.readouterr().out
    with pytest.raises(SystemExit):
        main(["couette", "--residence"])  # no 2D flow
    # sfr montecarlo --rtd: the Python API's comparison, printed and saved
    args = ["montecarlo", "--width", "10", "--height", "10", "--rtd", "4", "--tracers", "16", "--steps", "60",
            "--spot-volume", "0.2", "--substeps", "2", "--no-progress"]
    assert main([*args, "--json", "--save", str(tmp_path / "c.nc")]) == 0
    s = json.loads(capsys.readouterr().out)
    ref = sfr.residence.monte_carlo_rtd(sfr.Silo(width=10, height=10), runs=4, tracers=16, steps=60, spot_volume=0.2,
                                        substeps=2)
    assert s["values"]["p_value"] == pytest.approx(ref.p_value, rel=1e-12) and s["tracers"] == ref.tracers == 64
    ds = xr.open_dataset(tmp_path / "c.nc")
    try:
        assert float(ds["p_value"]) == pytest.approx(ref.p_value, rel=1e-12)
        np.testing.assert_allclose(ds["continuum_time"].values, ref.continuum_time)
    finally:
        ds.close()
    assert main(args) == 0 and "Hotelling p" in capsys.readouterr().out
