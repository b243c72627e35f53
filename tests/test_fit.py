"""The fit (issue 17): parameters recovered from synthetic data made by sfr itself, with
2 % multiplicative noise, within 1 % and σ-consistently over 50 seeded replicas; the
parameter the data cannot see refused; the Kinematic-Model comparator; the errors.

Noise model: each valid bin's velocity components get independent Gaussian noise of
standard deviation 2 % of the bin's true speed |u| (so the horizontal component, which
vanishes on the axis, has a meaningful error), and the data carry that standard error.
Valid bins are those where the true speed exceeds 1 % of its maximum.
"""

from __future__ import annotations

import json
import math
from concurrent.futures import ThreadPoolExecutor
from typing import Any

import numpy as np
import pytest

import sfr
from sfr import data as sd

REPLICAS = 50
NOISE = 0.02


def centres(edges: np.ndarray) -> np.ndarray:
    return 0.5 * (edges[1:] + edges[:-1])


def field_grid(xe: np.ndarray, ye: np.ndarray, discharge: float | None = None) -> sfr.FieldData:
    z = np.zeros((len(ye) - 1, len(xe) - 1))
    return sfr.FieldData.from_arrays(centres(xe), centres(ye), z, z, x_edges=xe, y_edges=ye, discharge=discharge)


def noisy_field(truth: Any, grid: sfr.FieldData, seed: int, shift: tuple[float, float] = (0.0, 0.0),
                discharge: float | None = None) -> sfr.FieldData:
    s = sd.sample(truth, grid, shift=shift)
    u = s.u
    speed = np.hypot(u[0], u[1])
    mask = speed > 0.01 * speed.max()
    rng = np.random.default_rng(seed)
    err = NOISE * np.where(mask, speed, 1.0)
    noisy = u + err * rng.standard_normal(u.shape)
    return sfr.FieldData.from_arrays(grid.x, grid.y, noisy[0], noisy[1], stderr_u=err, stderr_v=err, mask=mask,
                                     x_edges=grid.x_edges, y_edges=grid.y_edges, discharge=discharge)


def coverage(fits: list[sfr.FitResult], truth: dict[str, float]) -> dict[str, float]:
    return {n: float(np.mean([abs(f.estimate[n] - t) <= 2 * f.stderr[n] for f in fits])) for n, t in truth.items()}


def check_replicas(fits: list[sfr.FitResult], truth: dict[str, float], within: tuple[str, ...] | None = None) -> None:
    """Every replica within 1 % of the truth (the parameters ``within``, default all), the
    truth inside ±2 standard errors in ≥ 90 % of them, the replicas' scatter within 30 % of
    the mean standard error, and the median χ²/dof near 1."""
    for n, t in truth.items():
        if within is not None and n not in within:
            continue
        est = np.array([f.estimate[n] for f in fits])
        scale = abs(t)
        assert np.max(np.abs(est - t)) <= 0.01 * scale, (n, est.min(), est.max())
    cov = coverage(fits, truth)
    assert all(c >= 0.9 for c in cov.values()), cov
    for n, t in truth.items():  # two-sided: errors neither too small nor too large
        est = np.array([f.estimate[n] for f in fits])
        ratio = est.std() / np.mean([f.stderr[n] for f in fits])
        assert 0.7 < ratio < 1.3, (n, ratio)
    chi = np.array([f.reduced_chi2 for f in fits])
    assert 0.8 < np.median(chi) < 1.2, np.median(chi)  # the stated errors are the data's


# the smooth silo: L_s and the floor offset z0 ------------------------------------------------
SMOOTH = sfr.Silo(width=40, height=40, spot_size=2.5)
XE = np.arange(-12.0, 12.5, 1.0)
YE = np.arange(5.0, 37.5, 1.0)  # the data's coordinates: the model's floor sits at z0 = 4 d in them


def test_smooth_silo_recovers_spot_size_and_floor_offset_over_50_replicas() -> None:
    truth = SMOOTH.solve()
    grid = field_grid(XE, YE)
    model = sfr.Silo(width=40, height=40, spot_size=3.0)
    fits = []
    for seed in range(REPLICAS):
        data = noisy_field(truth, grid, seed, shift=(0.0, 4.0), discharge=4.0)
        f = sfr.fit(model, data, free={"spot_size": (1.5, 4.5), "z0": (2.0, 5.0)}, start={"z0": 3.0},
                    profile=False)
        fits.append(f)
    check_replicas(fits, {"spot_size": 2.5, "z0": 4.0})
    assert all(abs(f.amplitude - 1.0) < 1e-9 for f in fits)  # discharge 4 = the model's 4 x unit exit speed


def test_phi_of_the_smooth_silo_is_refused_as_not_identifiable() -> None:
    data = noisy_field(SMOOTH.solve(), field_grid(XE, YE), 0, shift=(0.0, 4.0), discharge=4.0)
    with pytest.raises(sfr.NotIdentifiableError, match="phi"):
        sfr.fit(sfr.Silo(width=40, height=40), data, free={"spot_size": (1.5, 4.5), "phi": (20.0, 40.0)})
    with pytest.raises(sfr.NotIdentifiableError, match="phi"):
        sfr.fit(sfr.Silo(width=40, height=40), data, free={"phi": (20.0, 40.0)})


# the rough silo: L_s and phi ------------------------------------------------------------------
def test_rough_silo_recovers_spot_size_and_phi_over_50_replicas() -> None:
    truth = sfr.RoughSilo(phi=32.0, phi_w=20.0, spot_size=2.5).solve()
    grid = field_grid(np.arange(-10.0, 10.5, 1.0), np.arange(2.0, 38.5, 1.0))
    model = sfr.RoughSilo(phi=30.0, phi_w=20.0, spot_size=3.0)
    fits = [sfr.fit(model, noisy_field(truth, grid, seed), free={"spot_size": (1.5, 4.5), "phi": (25.0, 40.0)},
                    amplitude=sfr.Amplitude.FREE, profile=False)
            for seed in range(REPLICAS)]
    check_replicas(fits, {"spot_size": 2.5, "phi": 32.0})
    assert abs(fits[0].correlation[0, 1]) < 0.999


# Couette: L_s from u(s) -------------------------------------------------------------------------
def test_couette_recovers_spot_size_over_50_replicas_with_its_chi2_interval() -> None:
    truth = sfr.Couette(spot_size=2.0).solve()
    edges = np.arange(0.0, 20.5, 1.0)
    grid = sfr.ProfileData.from_arrays(centres(edges), np.zeros(len(edges) - 1), x_edges=edges, axis="s")
    clean = sd.sample(truth, grid).value
    mask = clean > 0.01 * clean.max()
    fits = []
    for seed in range(REPLICAS):
        rng = np.random.default_rng(seed)
        err = NOISE * np.where(mask, clean, 1.0)
        data = sfr.ProfileData.from_arrays(grid.x, clean + err * rng.standard_normal(clean.shape), stderr=err,
                                           mask=mask, x_edges=edges, axis="s")
        fits.append(sfr.fit(sfr.Couette(spot_size=3.0), data, free={"spot_size": (1.0, 4.0)},
                            target=sfr.Target.PROFILE, amplitude=sfr.Amplitude.UNIT, profile=seed < 5))
    check_replicas(fits, {"spot_size": 2.0})
    for f in fits[:5]:  # the profile of chi2 gives the same interval as the Jacobian, to 10 %
        lo, hi = f.interval["spot_size"]
        assert lo < f.estimate["spot_size"] < hi
        assert abs(0.5 * (hi - lo) / f.stderr["spot_size"] - 1.0) < 0.1


# the Kinematic Model: the comparator through the same fit ----------------------------------------
def test_kinematic_model_is_exact_and_conserves_its_discharge() -> None:
    km = sfr.KinematicModel(b=1.5, width=30, height=30, orifice=4, cell=0.25)
    res = km.solve()
    np.testing.assert_allclose(res.section_flux(), 4.0, rtol=2e-4)  # midpoint rule, images at the walls
    x, z = np.linspace(-14.0, 14.0, 57), np.linspace(2.0, 28.0, 27)
    X, Z = np.meshgrid(x, z)
    u, v = km.velocity(X, Z)
    h = 1e-4
    dvdz = (km.velocity(X, Z + h)[1] - km.velocity(X, Z - h)[1]) / (2 * h)
    d2v = (km.velocity(X + h, Z)[1] - 2 * v + km.velocity(X - h, Z)[1]) / h**2
    np.testing.assert_allclose(dvdz, 1.5 * d2v, atol=2e-5)  # ∂v/∂z = b ∂²v/∂x²
    dudx = (km.velocity(X + h, Z)[0] - km.velocity(X - h, Z)[0]) / (2 * h)
    np.testing.assert_allclose(dudx, dvdz, atol=1e-7)  # continuity ∂u/∂x = ∂v/∂z
    wall = km.velocity(np.full(5, 15.0), np.linspace(1, 29, 5))[0]
    np.testing.assert_allclose(wall, 0.0, atol=1e-12)  # no flux through the walls


def test_kinematic_model_recovers_b_and_its_virtual_origin() -> None:
    truth = sfr.KinematicModel(b=1.2, width=40, height=60, orifice=4).solve()
    grid = field_grid(XE, YE)
    fits = [sfr.fit(sfr.KinematicModel(b=2.0, width=40, height=60, orifice=4),
                    noisy_field(truth, grid, seed, shift=(0.0, -5.0), discharge=4.0),
                    free={"b": (0.3, 5.0), "z0": (-10.0, 0.0)}, start={"z0": -1.0}, profile=False)
            for seed in range(20)]
    # b and z0 enter as b (z - z0) near the orifice, so z0 is known to ±0.06 d only here: it is
    # checked for sigma-consistency, b within 1 % too
    check_replicas(fits, {"b": 1.2, "z0": -5.0}, within=("b",))


def test_sfr_and_kinematic_fits_side_by_side_and_the_result_interface(tmp_path: Any) -> None:
    data = noisy_field(SMOOTH.solve(), field_grid(XE, YE), 3, shift=(0.0, 4.0), discharge=4.0)
    f_sfr = sfr.fit(sfr.Silo(width=40, height=40), data, free={"spot_size": (1.5, 4.5), "z0": (2.0, 5.0)},
                    start={"z0": 3.0})
    f_km = sfr.fit(sfr.KinematicModel(width=40, height=60, orifice=4), data, free={"b": (0.3, 5.0), "z0": (-8.0, 5.0)},
                   start={"z0": 3.0})
    # the SFR's data are explained by the SFR (chi2/dof ~ 1), not by the Kinematic Model
    assert f_sfr.reduced_chi2 < 1.3 < f_km.reduced_chi2
    ds = f_sfr.to_dataset()
    assert ds.attrs["spot_size"] == pytest.approx(f_sfr.estimate["spot_size"])
    assert ds["residual"].dims == ("y", "x") and ds["y"].attrs["axis"] == "Y"
    assert np.nanmax(np.abs(ds["residual"].values)) < 6
    f_sfr.to_netcdf(tmp_path / "fit.nc")
    json.dumps(f_sfr.summary())
    assert repr(f_sfr).startswith("FitResult(Silo, field: spot_size=")
    import matplotlib

    matplotlib.use("Agg")
    fig = f_sfr.plot(path=tmp_path / "fit.png", others=[f_km])
    assert len(fig.axes) >= 4
    import matplotlib.pyplot as plt

    _, ax = plt.subplots()
    assert f_sfr.plot(ax=ax) is ax
    plt.close("all")


def test_variance_target_fits_sigma2_of_the_bands() -> None:
    data = noisy_field(SMOOTH.solve(), field_grid(XE, YE), 7, shift=(0.0, 4.0), discharge=4.0)
    f = sfr.fit(sfr.Silo(width=40, height=40), data, free={"spot_size": (1.5, 4.5), "z0": (2.0, 5.0)},
                start={"z0": 3.0}, target=sfr.Target.VARIANCE, bands=np.arange(10.0, 32.1, 2.0))
    assert abs(f.estimate["spot_size"] - 2.5) < 3 * f.stderr["spot_size"]
    assert abs(f.estimate["z0"] - 4.0) < 3 * f.stderr["z0"]
    assert f.to_dataset()["variance_fit"].dims == ("y",)


def test_an_executor_gives_the_same_fit() -> None:
    """Threads, a spawn process pool and a dask cluster give the fit of the serial run."""
    data = noisy_field(SMOOTH.solve(), field_grid(XE, YE), 11, shift=(0.0, 4.0), discharge=4.0)
    free = {"spot_size": (1.5, 4.5), "z0": (2.0, 5.0)}
    a = sfr.fit(sfr.Silo(width=40, height=40), data, free=free, profile=False)
    with ThreadPoolExecutor(2) as ex:
        b = sfr.fit(sfr.Silo(width=40, height=40), data, free=free, profile=False, executor=ex)
    assert a.estimate == b.estimate
    import multiprocessing

    from concurrent.futures import ProcessPoolExecutor

    with ProcessPoolExecutor(2, mp_context=multiprocessing.get_context("spawn")) as ex:  # the model is pickled
        c = sfr.fit(sfr.Silo(width=40, height=40), data, free=free, profile=False, executor=ex)
    assert a.estimate == c.estimate and a.evaluations == c.evaluations
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster, distributed.Client(cluster) as client:
        d = sfr.fit(sfr.Silo(width=40, height=40), data, free=free, profile=False, executor=client.get_executor())
    assert a.estimate == d.estimate and a.evaluations == d.evaluations


def test_a_domain_builder_is_fitted_like_a_preset() -> None:
    def build(spot_size: float) -> sfr.Result:
        return sfr.RoughSilo(phi_w=20.0, spot_size=spot_size).solve()

    truth = build(2.0)
    data = noisy_field(truth, field_grid(np.arange(-10.0, 10.5, 1.0), np.arange(2.0, 38.5, 1.0)), 5)
    f = sfr.fit(build, data, free={"spot_size": (1.0, 4.0)}, amplitude="free")
    assert abs(f.estimate["spot_size"] - 2.0) < 0.02
    assert f.model is build


# errors ----------------------------------------------------------------------------------------------
def test_fit_errors_name_what_is_wrong() -> None:
    data = noisy_field(SMOOTH.solve(), field_grid(XE, YE), 0, shift=(0.0, 4.0), discharge=4.0)
    model = sfr.Silo(width=40, height=40)
    with pytest.raises(ValueError, match=r"start spot_size = 3.0 is outside its bounds \[3.5, 4.5\]"):
        sfr.fit(model, data, free={"spot_size": (3.5, 4.5)})
    with pytest.raises(ValueError, match="invalid free parameter 'spotsize'"):
        sfr.fit(model, data, free={"spotsize": (1.0, 4.0)})
    with pytest.raises(ValueError, match="invalid bounds for 'spot_size'"):
        sfr.fit(model, data, free={"spot_size": (4.0, 1.0)})
    with pytest.raises(ValueError, match="invalid bounds for 'spot_size'"):
        sfr.fit(model, data, free={"spot_size": (1.0, math.nan)})
    with pytest.raises(ValueError, match="invalid target"):
        sfr.fit(model, data, free={"spot_size": (1.0, 4.0)}, target="everything")
    with pytest.raises(ValueError, match="needs bands"):
        sfr.fit(model, data, free={"spot_size": (1.0, 4.0)}, target=sfr.Target.VARIANCE)
    nodis = noisy_field(SMOOTH.solve(), field_grid(XE, YE), 0, shift=(0.0, 4.0))
    with pytest.raises(ValueError, match="needs the data's discharge"):
        sfr.fit(model, nodis, free={"spot_size": (1.0, 4.0)})
    with pytest.raises(ValueError, match="outside"):  # z0 = -4 puts the top bins above the 40 d silo
        sfr.fit(model, data, free={"z0": (-5.0, -3.0)}, start={"z0": -4.0})
    with pytest.raises(TypeError, match="model must be a preset"):
        sfr.fit(42, data, free={"spot_size": (1.0, 4.0)})
    with pytest.raises(ValueError, match="both free and fixed"):
        sfr.fit(model, data, free={"spot_size": (1.0, 4.0)}, fixed={"spot_size": 2.0})
    with pytest.raises(ValueError, match="invalid weights"):
        sfr.fit(model, data, free={"spot_size": (1.0, 4.0)}, weights=np.ones(3))
    with pytest.raises(ValueError, match="invalid orifice"):
        sfr.KinematicModel(width=4, orifice=6)
    with pytest.raises(ValueError, match="invalid b"):
        sfr.KinematicModel(b=-1)


# properties --------------------------------------------------------------------------------------------
from hypothesis import given, settings, strategies as st  # noqa: E402


@settings(max_examples=6, deadline=None, derandomize=True)
@given(scale=st.floats(1e-3, 1e3), mirror=st.booleans(), seed=st.integers(0, 10_000))
def test_the_fit_is_rate_independent_and_mirror_symmetric(scale: float, mirror: bool, seed: int) -> None:
    """Data in other velocity units (scaled by ``scale``) fit the same parameters with the
    amplitude scaled by it; data mirrored about the axis fit the same parameters."""
    grid = field_grid(XE, YE)
    base = noisy_field(SMOOTH.solve(), grid, seed, shift=(0.0, 4.0))
    u = base.u * scale
    err = base.stderr * scale
    if mirror:
        u = np.stack([-u[0][:, ::-1], u[1][:, ::-1]])
        err = err[:, :, ::-1]
    data = sfr.FieldData.from_arrays(grid.x, grid.y, u[0], u[1], stderr_u=err[0], stderr_v=err[1],
                                     mask=base.mask[:, ::-1] if mirror else base.mask, x_edges=XE, y_edges=YE)
    free = {"spot_size": (1.5, 4.5), "z0": (2.0, 5.0)}
    ref = sfr.fit(sfr.Silo(width=40, height=40), base, free=free, start={"z0": 3.0}, amplitude="free", profile=False)
    f = sfr.fit(sfr.Silo(width=40, height=40), data, free=free, start={"z0": 3.0}, amplitude="free", profile=False)
    for n in free:
        assert f.estimate[n] == pytest.approx(ref.estimate[n], rel=1e-6, abs=1e-6)
        assert f.stderr[n] == pytest.approx(ref.stderr[n], rel=1e-4)
    assert f.amplitude == pytest.approx(scale * ref.amplitude, rel=1e-6)
    assert f.chi2 == pytest.approx(ref.chi2, rel=1e-6)


def test_an_axisymmetric_vessel_is_fitted_on_ring_bins() -> None:
    """A cylindrical silo's own field on (r, z) ring bins (r-weighted averages): L_s back
    within its errors, the amplitude from the discharge per radian (d_o²/8)."""
    truth = sfr.CylindricalSilo(diameter=20, height=30, orifice=6, spot_size=2.5).solve()
    re_, ze = np.arange(0.0, 9.5, 1.0), np.arange(3.0, 25.5, 1.0)
    z = np.zeros((len(ze) - 1, len(re_) - 1))
    grid = sfr.FieldData.from_arrays(centres(re_), centres(ze), z, z, x_edges=re_, y_edges=ze, frame="axisymmetric")
    s = sd.sample(truth, grid)
    speed = np.hypot(s.u[0], s.u[1])
    mask = speed > 0.01 * speed.max()
    err = NOISE * np.where(mask, speed, 1.0)
    u = s.u + err * np.random.default_rng(0).standard_normal(s.u.shape)
    data = sfr.FieldData.from_arrays(grid.x, grid.y, u[0], u[1], stderr_u=err, stderr_v=err, mask=mask, x_edges=re_,
                                     y_edges=ze, frame="axisymmetric", discharge=6.0**2 / 8)
    f = sfr.fit(sfr.CylindricalSilo(diameter=20, height=30, orifice=6), data, free={"spot_size": (1.5, 4.5)})
    assert abs(f.estimate["spot_size"] - 2.5) < 3 * f.stderr["spot_size"] and f.stderr["spot_size"] < 0.02
    assert f.amplitude == pytest.approx(1.0, rel=1e-9)
    assert 0.7 < f.reduced_chi2 < 1.3
    planar = sfr.FieldData.from_arrays(grid.x, grid.y, u[0], u[1], stderr_u=err, stderr_v=err, mask=mask, x_edges=re_,
                                       y_edges=ze, discharge=4.5)
    with pytest.raises(ValueError, match="frame"):
        sfr.fit(sfr.CylindricalSilo(diameter=20, height=30, orifice=6), planar, free={"spot_size": (1.5, 4.5)})


def test_errors_at_a_bound_and_with_relative_weights() -> None:
    """A parameter within a finite-difference step of its bound keeps its standard error
    (the central pair is cut at the bound and divided by the step taken); user weights are
    relative: scaling them does not change the errors; zero weights leave values out of
    the degrees of freedom."""
    data = noisy_field(SMOOTH.solve(), field_grid(XE, YE), 3, shift=(0.0, 4.0), discharge=4.0)
    model = sfr.Silo(width=40, height=40)
    far = sfr.fit(model, data, free={"spot_size": (1.5, 4.5), "z0": (2.0, 5.0)}, start={"z0": 3.0}, profile=False)
    t = far.estimate["spot_size"]
    near = sfr.fit(model, data, free={"spot_size": (1.5, t + 4e-4), "z0": (2.0, 5.0)}, start={"z0": 3.0,
                   "spot_size": 2.0}, profile=False)
    assert near.stderr["spot_size"] == pytest.approx(far.stderr["spot_size"], rel=0.05)
    n = far.observed.size
    w1 = sfr.fit(model, data, free={"spot_size": (1.5, 4.5)}, weights=np.ones(n), profile=False)
    w100 = sfr.fit(model, data, free={"spot_size": (1.5, 4.5)}, weights=100 * np.ones(n), profile=False)
    assert w1.estimate["spot_size"] == pytest.approx(w100.estimate["spot_size"], rel=1e-9)
    assert w1.stderr["spot_size"] == pytest.approx(w100.stderr["spot_size"], rel=1e-6)
    assert w1.dof == n - 1 and not w1.weighted
    half = np.ones(n)
    half[: n // 2] = 0.0
    wh = sfr.fit(model, data, free={"spot_size": (1.5, 4.5)}, weights=half, profile=False)
    assert wh.dof == n - n // 2 - 1
    assert float(wh.residuals @ wh.residuals) == pytest.approx(wh.rss, rel=1e-12)


def test_an_open_chi2_interval_is_noted() -> None:
    """The chi2 + 1 interval of one parameter reaching its bound is reported open, with the
    parameter on the bound noted."""
    data = noisy_field(SMOOTH.solve(), field_grid(XE, YE), 3, shift=(0.0, 4.0), discharge=4.0)
    f = sfr.fit(sfr.Silo(width=40, height=40), data, free={"z0": (2.0, 3.0)}, start={"z0": 2.5})
    assert f.at_bound == ["z0"] and f.interval["z0"][1] == pytest.approx(3.0)
    assert any("open" in s for s in f.notes) and any("bound" in s for s in f.notes)
