"""The typed PyO3 boundary of the 1D, Monte Carlo and tensor-grid bindings (issue 14):
parameters are core objects validated once (in Rust), choices are enums that also
accept their lowercase names, results are pyclasses read through typed getters."""

from __future__ import annotations

import numpy as np
import pytest

import sfr
from sfr import _core
from sfr.montecarlo import SpotSimulation

SILO = sfr.Silo(width=12, height=10, orifice=4, cell=1.0)


def test_solve_1d_returns_typed_results() -> None:
    c = _core.CouetteParams(phi=30.0, spot_size=3.0, r_w=20.0, r_outer=None, cell=0.1, kernel="disk",
                            normalisation="ustar", scheme="sg")
    assert c.r_outer == 50.0  # the default r_w + 30, resolved in the core
    sol = _core.solve_1d(c)
    assert isinstance(sol, _core.CouetteSolution) and isinstance(sol.profile, _core.Profile1d)
    pr = sol.profile
    assert pr.s.dtype == np.float64 and pr.s.shape == pr.u.shape == sol.p.shape == sol.psi_star.shape
    assert pr.s[0] == 0.0 and pr.u_star[0] == pytest.approx(1.0, abs=1e-12)
    assert pr.half_width is not None and pr.half_width > 0
    plate = _core.solve_1d(_core.PlateDragParams(phi=30.0, spot_size=5.0, q0=10.0, depth=30.0, cell=0.1,
                                                 kernel="none", normalisation="ustar", scheme="sg",
                                                 bottom=_core.Bottom.REST))
    assert isinstance(plate, _core.PlateDragSolution) and plate.q.shape == plate.profile.s.shape
    heap = _core.solve_1d(_core.HeapParams(phi=30.0, spot_size=3.0, depth=30.0, cell=0.05, scheme="sg"))
    assert isinstance(heap, _core.HeapSolution)
    assert heap.decay_length == pytest.approx(sfr.heap_decay_length(30.0, 3.0), rel=1e-15)
    flat = _core.solve_1d(_core.PlanarShearParams(phi=30.0, spot_size=3.0, gap=10.0, delta_tau=0.1, cell=0.1))
    assert isinstance(flat, _core.Profile1d) and flat.zero_drift and not np.any(flat.u)
    with pytest.raises(TypeError):
        _core.solve_1d({"phi": 30.0})  # type: ignore[call-overload]


def test_results_are_frozen() -> None:
    sol = _core.solve_1d(_core.HeapParams(phi=30.0, spot_size=3.0, depth=10.0, cell=0.1, scheme="sg"))
    with pytest.raises(AttributeError):
        sol.decay_length = 1.0  # type: ignore[misc]
    p = _core.HeapParams(phi=30.0, spot_size=3.0, depth=10.0, cell=0.1, scheme="sg")
    with pytest.raises(AttributeError):
        p.phi = 20.0  # type: ignore[misc]


@pytest.mark.parametrize(("enum", "names"), [
    (_core.Normalisation, ("ustar", "convolved")),
    (_core.Bottom, ("semi-infinite", "rest")),
    (_core.HeapFrame, ("heap", "lab")),
    (_core.BoostLaw, ("torque", "linear")),
    (_core.Faces, ("exact", "cell_mean")),
])
def test_enums_name_their_lowercase_values(enum: type, names: tuple[str, ...]) -> None:
    members = [v for k, v in vars(enum).items() if not k.startswith("_") and isinstance(v, enum)]
    assert sorted(m.value for m in members) == sorted(names)


def test_choices_accept_the_enum_or_its_name() -> None:
    by_name = sfr.Couette(r_w=20, normalisation="convolved").solve()
    by_enum = sfr.Couette(r_w=20, normalisation=_core.Normalisation.CONVOLVED).solve()  # type: ignore[arg-type]
    assert np.array_equal(by_name.u, by_enum.u)
    assert by_enum.params.normalisation == "convolved"  # the public field keeps the lowercase name
    pd = sfr.PlateDrag(depth=30, bottom=_core.Bottom.REST)  # type: ignore[arg-type]
    assert pd.bottom == "rest"
    lab = _core.exact_heap(30.0, np.zeros(2), np.array([-1.0, -2.0]), frame=_core.HeapFrame.LAB)
    assert np.array_equal(lab[0], _core.exact_heap(30.0, np.zeros(2), np.array([-1.0, -2.0]), frame="lab")[0])
    c = sfr.Couette(r_w=20)
    assert c.excess(law=_core.BoostLaw.LINEAR).law == "linear"  # type: ignore[arg-type]


def test_bad_choices_name_the_parameter_and_the_allowed_values() -> None:
    with pytest.raises(ValueError, match=r"invalid normalisation = 'wall': allowed one of 'ustar', 'convolved'"):
        sfr.Couette(normalisation="wall")  # type: ignore[arg-type]
    with pytest.raises(TypeError, match=r"bottom must be an sfr.Bottom or one of 'semi-infinite', 'rest', got NoneType"):
        sfr.PlateDrag(bottom=None)  # type: ignore[arg-type]
    with pytest.raises(ValueError, match=r"invalid faces = 'EXACT': allowed one of 'exact', 'cell_mean'"):
        sfr.Couette2D(faces="EXACT")  # type: ignore[arg-type]
    with pytest.raises(ValueError, match=r"invalid law = 'quadratic': allowed one of 'torque', 'linear'"):
        sfr.Couette(r_w=20).excess(law="quadratic")  # type: ignore[arg-type]
    with pytest.raises(ValueError, match=r"invalid frame = 'x'"):
        _core.exact_heap(30.0, np.zeros(1), np.zeros(1), frame="x")


def test_numbers_are_checked_once_in_the_core() -> None:
    # validated values (floats, defaults resolved) are what the presets keep
    c = sfr.Couette(phi=30, r_w=20)
    assert isinstance(c.phi, float) and c.r_outer == 50.0
    assert sfr.Couette2D(r_w=20).v_outer == 0.0
    with pytest.raises(TypeError, match="cell"):
        sfr.Couette(cell=True)  # type: ignore[arg-type]
    with pytest.raises(TypeError, match="phi.*real number"):
        sfr.Heap(phi="30")  # type: ignore[arg-type]
    with pytest.raises(ValueError, match=r"invalid spot_size = -1\.0: allowed a finite number > 0"):
        sfr.PlanarShear(spot_size=-1.0)
    with pytest.raises(ValueError, match=r"invalid tilt = 70\.0: allowed degrees in \(0, 90 - phi\) = \(0, 60\.0\)"):
        sfr.InclinedPlane(tilt=70.0)
    with pytest.raises(ValueError, match=r"invalid bagnold_fraction = 1\.5: allowed \[0, 1\]"):
        sfr.InclinedPlane(bagnold_fraction=1.5)
    with pytest.raises(ValueError, match="v_base"):
        sfr.PlateDrag2D(v_base=float("nan"))
    with pytest.raises(ValueError, match="delta_tau"):
        sfr.PlateDrag().excess(delta_tau=0.0)
    with pytest.raises(TypeError, match="beta"):
        sfr.PlateDrag(depth=30).composite(0.1, beta=True)  # type: ignore[arg-type]


def test_integers_are_checked_once_in_the_core() -> None:
    with pytest.raises(TypeError, match="substeps.*integer, got bool"):
        SpotSimulation(SILO, substeps=True)  # type: ignore[arg-type]
    with pytest.raises(ValueError, match=r"invalid substeps = 1025: allowed an integer \[1, 1024\]"):
        SpotSimulation(SILO, substeps=1025)
    sim = SpotSimulation(SILO, substeps=np.int64(2))  # type: ignore[arg-type]
    assert sim.substeps == 2 and type(sim.substeps) is int
    # out of range, however large or negative: ValueError naming the parameter (never OverflowError)
    with pytest.raises(ValueError, match=r"invalid n_spots = -1: allowed an integer >= 1"):
        sim.run(-1)
    with pytest.raises(ValueError, match=r"invalid seed = 18446744073709551616"):
        sim.run(1, seed=2**64)
    with pytest.raises(ValueError, match=r"invalid threads = 1180591620717411303424"):
        sim.run(1, threads=2**70)
    with pytest.raises(ValueError, match=r"invalid record_every = 0"):
        sim.drain(1, record_every=0)
    with pytest.raises(ValueError, match=r"invalid steps = 10000001"):
        sim.drain(10_000_001)
    with pytest.raises(ValueError, match=r"invalid burn_in = -1"):
        sfr.montecarlo.heap_stationary(burn_in=-1)


def test_monte_carlo_results_are_typed() -> None:
    sim = SpotSimulation(SILO, substeps=2)
    ens = sim.run(20, seed=3, threads=1)
    ny, nx = SILO.cells
    assert ens.u is not None and ens.u.shape == ens.u_star.shape == (2, ny, nx)
    assert ens.x.shape == (nx,) and ens.y.shape == (ny,)
    assert ens.n_spots == 20 and isinstance(ens.substeps_total, int)
    assert sim.run(20, seed=3, threads=1, kernel_velocity=False).u is None
    dr = sim.drain(4, tracers=np.array([[0.0, 5.0], [1.0, 6.0]]), seed=1)
    assert dr.positions.shape == (5, 2, 2) and dr.exit_step.dtype == np.int64
    assert all(a.ndim == 2 and a.shape[1] == 2 for a in dr.spots)
    hs = sfr.montecarlo.heap_stationary(n_walkers=200, steps=20, burn_in=5, seed=1)
    assert isinstance(hs["raw"], _core.HeapWalkFields) and hs["raw"].rho.shape[0] == hs["depth"].shape[0]


def test_shear2d_result_is_filled_from_the_core() -> None:
    res = sfr.Couette2D(r_w=10, r_outer=14, cell=0.5, cell_t=1.5, spot_size=3).solve()
    assert res.r is not None and res.y is None
    assert np.array_equal(res.s, res.r - res.s_lo)
    assert res.u_star_raw_x.shape == (res.ns, res.nt) and res.method == "direct"
    p = sfr.PlateDrag2D(spot_size=4, depth=10, width=20, cell=0.5, cell_t=2.0).solve()
    assert p.y is not None and p.r is None and np.array_equal(p.s, p.s_hi - p.y)
