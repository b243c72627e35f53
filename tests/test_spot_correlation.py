"""The discrete Spot Model's tracer displacement correlations (the paper's Fig. corr:
how DEM measures L_s) and its influence rules (theory §5.5–5.6).

Correlations: one spot substep per recorded frame (``substeps=1``), a dense random patch
of tracers in the bulk of a tall silo; the fitted correlation length must recover the
input ``L_s`` within 10 % at two spot sizes. Influence rules: the same walks (same seed)
under the centred, start-point and end-point rules; the particle velocity's diffusive
term is scaled by the derived factor c = 1, 0, 2.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

import sfr

_SILO = dict(width=24, height=40, orifice=6, cell=0.5)
_cache: dict[Any, Any] = {}


def _correlation(spot_size: float, kernel: str = "disk", substeps: int = 1) -> sfr.VelocityCorrelation:
    key = (spot_size, kernel, substeps)
    if key not in _cache:
        sim = sfr.SpotSimulation(sfr.Silo(spot_size=spot_size, kernel=kernel, **_SILO), substeps=substeps)
        rng = np.random.default_rng(0)
        tracers = np.column_stack([rng.uniform(-8, 8, 800), rng.uniform(12, 38, 800)])
        _cache[key] = sim.drain(130, tracers, spot_volume=0.25, seed=1).velocity_correlation()
    return _cache[key]


@pytest.mark.parametrize("spot_size", [3.0, 5.0])
def test_correlation_length_recovers_spot_size(spot_size: float) -> None:
    """Both components' fitted correlation lengths within 10 % of the input L_s
    (measured: 2.907, 2.927 d at L_s = 3; 5.263, 4.880 d at L_s = 5). The drain runs 130
    steps: by step 150 nearly every tracer has left (at L_s = 5 the last block of frames
    then held at most a few tracers, none for most seeds)."""
    c = _correlation(spot_size)
    assert c.frames > 100
    assert np.all(np.abs(c.relative_error) < 0.10), (c.length, spot_size)
    assert np.all(c.length_stderr < 0.05 * spot_size)


def test_correlation_shape_and_symmetry() -> None:
    """C(0+) near 1, C falls to (near) 0 beyond L_s, the two components have the same
    form (the disk overlap) and the same length within their errors; the horizontal
    component has no offset, the vertical a small negative one."""
    c = _correlation(3.0)
    r = c.separation
    assert np.all(c.C[:, 0] > 0.88)
    far = r > 1.2 * c.spot_size
    assert np.all(np.abs(c.C[0, far]) < 0.04)
    assert np.all((c.C[1, far] > -0.08) & (c.C[1, far] < 0.02))
    # monotone decay inside L_s
    near = r < c.spot_size
    assert np.all(np.diff(c.C[:, near], axis=1) < 0.02)
    # both components follow the predicted form (up to the offset)
    for k in range(2):
        fitted = c.amplitude[k] * sfr.montecarlo.correlation_kernel(r, c.length[k]) + c.offset[k]
        assert np.max(np.abs(c.C[k] - fitted)) < 0.05
        assert abs(c.amplitude[k] - 1.0) < 0.1
    assert abs(c.length[0] - c.length[1]) < 3 * np.hypot(*c.length_stderr)
    assert abs(c.offset[0]) < 0.02


def test_gaussian_kernel_recovers_spot_size() -> None:
    """The Gaussian kernel's correlation is its self-convolution exp(-r²/L_s²); its
    fitted length is L_s within 10 %, and the disk form would not fit it (the disk's
    overlap vanishes at L_s, the Gaussian's does not)."""
    c = _correlation(3.0, "gaussian")
    assert c.kernel == "gaussian"
    assert np.all(np.abs(c.relative_error) < 0.10), c.length
    far = (c.separation > 3.2) & (c.separation < 4.0)
    assert np.all(c.C[0, far] > 0.05)  # exp(-r²/9) = 0.17..0.32 there; the disk's form is 0


def test_substeps_and_windows() -> None:
    """Four substeps per step still recover L_s within 10 % (measured 3.02 / 3.19 d); a
    window of three steps does not (2.80 / 2.63 d): the estimator measures the
    displacements of its window, it does not return its input."""
    c = _correlation(3.0, substeps=4)
    assert np.all(np.abs(c.relative_error) < 0.10), c.length
    rng = np.random.default_rng(0)
    tracers = np.column_stack([rng.uniform(-8, 8, 800), rng.uniform(12, 38, 800)])
    sim = sfr.SpotSimulation(sfr.Silo(spot_size=3.0, **_SILO), substeps=1)
    w3 = sim.drain(150, tracers, spot_volume=0.25, seed=1).velocity_correlation(window=3)
    assert w3.window == 3
    assert np.all(w3.length < 0.95 * 3.0), w3.length


def test_correlation_kernel_forms() -> None:
    """The disk overlap: 1 at 0, the lens area at L_s/2, 0 from L_s on; the Gaussian's
    self-convolution; bad arguments are refused by name."""
    k = sfr.montecarlo.correlation_kernel
    ls = 4.0
    r = ls / 2
    lens = 2 * (ls / 2) ** 2 * np.arccos(r / ls) - (r / 2) * np.sqrt(ls**2 - r**2)
    assert k(0.0, ls) == pytest.approx(1.0)
    assert k(r, ls) == pytest.approx(lens / (np.pi * ls**2 / 4), rel=1e-12)
    assert np.all(k([ls, 1.5 * ls], ls) == 0.0)
    assert k(ls, ls, "gaussian") == pytest.approx(np.exp(-1.0))
    with pytest.raises(ValueError, match="length"):
        k(1.0, -1.0)
    with pytest.raises(ValueError, match="kernel"):
        k(1.0, 1.0, "box")


def test_correlation_result_interface(tmp_path: Any) -> None:
    c = _correlation(3.0)
    ds = c.to_dataset()
    assert ds["C_x"].dims == ("separation",) and np.array_equal(ds["C_y"].values, c.C[1])
    assert ds["separation"].attrs["sfr_units"] == "d" and ds["length"].attrs["sfr_units"] == "d"
    assert ds.attrs["spot_size"] == 3.0 and ds.attrs["window"] == 1
    assert "VelocityCorrelation(separation: 24" in repr(c)
    assert c.summary()["preset"] == "montecarlo-correlation"
    c.plot(path=tmp_path / "corr.png")
    assert (tmp_path / "corr.png").stat().st_size > 1000


def test_correlation_refuses_bad_arguments() -> None:
    sim = sfr.SpotSimulation(sfr.Silo(width=8, height=8, orifice=4, cell=1.0), substeps=1)
    d = sim.drain(10, np.column_stack([np.linspace(-2, 2, 30), np.linspace(3, 6, 30)]), seed=0)
    with pytest.raises(ValueError, match="window"):
        d.velocity_correlation(window=0)
    with pytest.raises(ValueError, match="start"):
        d.velocity_correlation(start=9)
    with pytest.raises(ValueError, match="dr"):
        d.velocity_correlation(start=1, dr=100.0)
    with pytest.raises(ValueError, match="dr"):
        d.velocity_correlation(start=1, dr=1e-300)
    with pytest.raises(ValueError, match="bin_size"):
        d.velocity_correlation(start=1, bin_size=1e-200)
    sparse = sim.drain(10, np.array([[0.0, 3.0], [2.0, 6.0]]), seed=0)
    with pytest.raises(ValueError, match="no tracer pairs"):
        sparse.velocity_correlation(start=1, blocks=2)


# ------------------------------------------------------------------ influence rules
_RULES: dict[str, Any] = {}


def _rules() -> dict[str, Any]:
    if not _RULES:
        silo = sfr.Silo(width=16, height=16, orifice=4, cell=0.5)
        sim = sfr.SpotSimulation(silo, substeps=8)
        _RULES["continuum"] = silo.solve()
        for rule in ("stratonovich", "ito", "reverse-ito"):
            _RULES[rule] = sim.run(10_000, seed=5, influence=rule)
    return _RULES


@pytest.mark.parametrize("rule,c_rule", [("stratonovich", 1.0), ("ito", 0.0), ("reverse-ito", 2.0)])
def test_influence_rule_scales_the_diffusive_term(rule: str, c_rule: float) -> None:
    """The fitted diffusive factor of u is the derived c (1, 0, 2) within 0.1 in the
    bulk (cells >= L_s from every face), the rule's predicted field fits u better than
    the continuum's does for the point rules, and the walks are the same."""
    runs = _rules()
    ens, cont = runs[rule], runs["continuum"]
    assert ens.influence == rule
    f = ens.diffusive_factor(cont)
    assert f["c_rule"] == c_rule
    assert abs(f["c"] - c_rule) < 0.1, f
    assert f["relative_l2_shifted"] < 0.05, f
    if rule != "stratonovich":
        assert f["relative_l2"] > 2 * f["relative_l2_shifted"], f
        np.testing.assert_array_equal(ens.rho, runs["stratonovich"].rho)
        np.testing.assert_array_equal(ens.u_star, runs["stratonovich"].u_star)
        assert not np.array_equal(ens.u, runs["stratonovich"].u)


def test_influence_rule_default_and_choices() -> None:
    """The default is the centred rule (bit-identical to naming it); the enum and its
    lowercase names are accepted, anything else is refused naming the parameter; the
    drain takes the rule too and it changes the tracers' motion only."""
    sim = sfr.SpotSimulation(sfr.Silo(width=12, height=12, orifice=4, cell=0.5), substeps=4)
    a = sim.run(300, seed=2)
    b = sim.run(300, seed=2, influence=sfr.InfluenceRule.STRATONOVICH)
    np.testing.assert_array_equal(a.u, b.u)
    assert a.to_dataset().attrs["influence"] == "stratonovich"
    assert str(sfr.InfluenceRule("reverse-ito")) == "reverse-ito"
    with pytest.raises(ValueError, match="influence"):
        sim.run(10, influence="midpoint")
    tr = np.column_stack([np.linspace(-4, 4, 30), np.full(30, 6.0)])
    d0 = sim.drain(15, tr, seed=3)
    d1 = sim.drain(15, tr, seed=3, influence="ito")
    assert d1.influence == "ito" and d1.to_dataset().attrs["influence"] == "ito"
    assert d0.created == d1.created
    assert [len(s) for s in d0.spots] == [len(s) for s in d1.spots]
    assert not np.array_equal(d0.positions, d1.positions)
    with pytest.raises(TypeError, match="silo"):
        sim.run(10).diffusive_factor(sfr.Couette(r_w=20, r_outer=30, cell=0.2).solve())


def test_correlation_memory_is_checked(monkeypatch: pytest.MonkeyPatch) -> None:
    """The pair sums' memory is estimated before they run (a limit below it refuses)."""
    sim = sfr.SpotSimulation(sfr.Silo(width=8, height=8, orifice=4, cell=1.0), substeps=1)
    d = sim.drain(10, np.column_stack([np.linspace(-2, 2, 30), np.linspace(3, 6, 30)]), seed=0)
    monkeypatch.setenv("SFR_MEMORY_LIMIT", "1000")
    with pytest.raises(sfr.MemoryLimitError, match="pair sums"):
        d.velocity_correlation(start=1, blocks=2)
