"""Monte Carlo Spot Model: convergence to the continuum silo, volume conservation,
boundary rules, determinism, tracer dispersion. Small grids and modest N (fast)."""

from __future__ import annotations

import math

import numpy as np
import pytest

import sfr
from sfr.montecarlo import SpotSimulation, convergence_exponent, heap_stationary, relative_l2, tracer_dispersion

SILO = sfr.Silo(width=16.0, height=16.0, orifice=4.0, cell=0.5)


@pytest.fixture(scope="module")
def continuum() -> sfr.SiloResult:
    return SILO.solve()


def test_rho_error_falls_as_inverse_sqrt_n(continuum: sfr.SiloResult) -> None:
    # measured: exponent -0.494 (N = 1e3..6.4e4, 4 seeds, substeps 4); error 0.21 at N = 1000
    sim = SpotSimulation(SILO, substeps=2)
    ns = [1000, 4000, 16000]
    errs = []
    for n in ns:
        e2 = [relative_l2(sim.run(n, seed=s, kernel_velocity=False).rho, continuum.rho) ** 2 for s in range(3)]
        errs.append(math.sqrt(np.mean(e2)))
    p = convergence_exponent(ns, errs)
    assert -0.6 < p < -0.4, (p, errs)
    assert errs[-1] < 0.1


def test_particle_velocity_converges_to_convolved_u(continuum: sfr.SiloResult) -> None:
    # measured (N = 2e5): L2 error of u_y 5.1 % (1 substep), 2.6 (2), 1.5 (4), 0.8 (8):
    # an O(1/substeps) bias of the discrete walk plus the N^-1/2 noise
    coarse = SpotSimulation(SILO, substeps=1).run(20000, seed=1).compare(continuum)
    fine = SpotSimulation(SILO, substeps=8).run(20000, seed=1).compare(continuum)
    assert fine["u_y"] < 0.03, fine
    assert fine["u_y"] < 0.6 * coarse["u_y"], (coarse, fine)
    assert fine["u_x"] < 0.6 * coarse["u_x"], (coarse, fine)
    # the density has no step bias in the silo's uniform drift
    assert fine["rho"] < 0.06


def test_bit_identical_across_thread_counts() -> None:
    sim = SpotSimulation(SILO, substeps=2)
    a = sim.run(1500, seed=42, threads=1)
    b = sim.run(1500, seed=42, threads=2)
    for k in ("rho", "u_star", "face_ux", "face_uy", "u"):
        assert np.array_equal(getattr(a, k), getattr(b, k)), k
    c = sim.run(1500, seed=43, threads=2)
    assert not np.array_equal(a.rho, c.rho)
    tr = np.array([[x, 5.0] for x in np.linspace(-3, 3, 13)])
    d1 = sim.drain(20, tracers=tr, seed=3, threads=1)
    d2 = sim.drain(20, tracers=tr, seed=3, threads=2)
    assert np.array_equal(d1.positions, d2.positions)


def test_face_flux_is_exactly_divergence_free_and_rules_hold() -> None:
    """Source rule: every walk enters through the orifice (uniform injected flux);
    wall rule: zero flux through walls; absorbing top: every walk leaves there. Net face
    crossings telescope, so these hold exactly (to round-off), not only on average."""
    e = SpotSimulation(SILO, substeps=2).run(3000, seed=5, kernel_velocity=False)
    assert e.truncated == 0 and e.absorbed == 3000
    umax = np.abs(e.face_uy).max()
    assert np.abs(e.face_divergence()).max() < 1e-12 * umax
    h = SILO.cell
    sections = e.face_uy.sum(axis=1) * h
    np.testing.assert_allclose(sections, -SILO.orifice, rtol=1e-12)
    assert np.all(e.face_ux[:, 0] == 0) and np.all(e.face_ux[:, -1] == 0)
    xf = e.x
    floor_wall = np.abs(xf) > 0.5 * SILO.orifice
    assert np.all(e.face_uy[0, floor_wall] == 0)
    # uniform injection across the orifice: mean exit speed 1 in every orifice face
    orifice = e.face_uy[0, ~floor_wall]
    n_faces = orifice.size
    se = math.sqrt(n_faces / 3000) * 1.0  # multinomial counts per face
    assert np.all(np.abs(orifice + 1.0) < 5 * se), orifice


def test_mean_displacement_divergence_free_within_statistics() -> None:
    sim = SpotSimulation(SILO, substeps=4)
    h = SILO.cell
    divs = []
    for seed in range(8):
        ux, uy = sim.run(4000, seed=seed).u  # type: ignore[misc]
        divs.append((ux[1:-1, 2:] - ux[1:-1, :-2]) / (2 * h) + (uy[2:, 1:-1] - uy[:-2, 1:-1]) / (2 * h))
    d = np.array(divs)
    y = (np.arange(SILO.cells[0]) + 0.5)[1:-1] * h
    Y = np.broadcast_to(y[:, None], d.shape[1:])
    mean, se = d.mean(0), d.std(0, ddof=1) / math.sqrt(d.shape[0])
    interior = (Y > 3.0) & (Y < SILO.height - 3.0)
    z_int = math.sqrt(np.mean((mean[interior] / se[interior]) ** 2))
    # measured: 1.2-1.4 in the interior (t with 7 dof: 1.18); ~26 within 2 d of the
    # orifice, where the void renormalisation makes div u != 0 (the test has power)
    assert z_int < 2.0, z_int
    near = Y < 2.0
    assert math.sqrt(np.mean((mean[near] / se[near]) ** 2)) > 5.0


def test_drain_population_and_falling_tracers() -> None:
    sim = SpotSimulation(SILO, substeps=2)
    ens = sim.run(4000, seed=2, kernel_velocity=False)
    # mean number of substep ends a spot survives (a walk of k substeps is alive at k - 1)
    lifetime = (ens.substeps_total / ens.n_spots - 1) / sim.substeps
    tr = np.array([[x, y] for y in (3.0, 6.0) for x in np.linspace(-1.5, 1.5, 7)])
    d = sim.drain(100, tracers=tr, spot_volume=0.5, record_every=1, seed=4)
    assert d.creation_rate == pytest.approx(SILO.orifice / 0.5)
    late = np.mean([len(s) for s in d.spots[-70:]])
    # Little's law: steady population = creation rate x mean lifetime
    assert late == pytest.approx(d.creation_rate * lifetime, rel=0.15)
    assert len(d.spots[0]) == 0
    drop = d.positions[0, :, 1] - d.positions[-1, :, 1]
    assert np.all((drop > 0) | (d.exit_step >= 0))
    assert (d.exit_step >= 0).any()


def test_tracer_diffusion_length_scales_with_spot_volume() -> None:
    """b_p ∝ V_s (measured b_p/(kappa L_s) = 0.30-0.35 for V_s = 0.1-0.4 d²), far below the
    flow's b = L_s/2: the same spot sets both, scaled by its free-volume fraction."""
    silo = sfr.Silo(width=30.0, height=30.0, orifice=4.0, cell=0.5)
    sim = SpotSimulation(silo, substeps=2)
    tr = np.array([(x, y) for y in np.arange(8.0, 18.0, 1.0) for x in np.arange(-5.0, 5.5, 1.0)])
    res = {}
    for vs in (0.1, 0.4):
        res[vs] = tracer_dispersion([sim.drain(40, tracers=tr, spot_volume=vs, record_every=40, seed=k) for k in range(10)])
    ratio = res[0.4]["b_p"] / res[0.1]["b_p"]
    assert 2.5 < ratio < 6.5, ratio
    assert res[0.4]["b_p"] < 0.1 * 0.5 * silo.spot_size


def test_bad_parameters() -> None:
    with pytest.raises(ValueError, match="source"):
        SpotSimulation(sfr.Silo(width=16, height=16, source="density"))
    with pytest.raises(ValueError, match="substeps"):
        SpotSimulation(SILO, substeps=0)
    sim = SpotSimulation(SILO)
    with pytest.raises(ValueError, match="n_spots"):
        sim.run(0)
    with pytest.raises(ValueError, match="threads"):
        sim.run(10, threads=0)
    with pytest.raises(ValueError, match="tracer"):
        sim.drain(1, tracers=np.array([[0.0, -1.0]]))
    with pytest.raises(ValueError, match="spot_volume"):
        sim.drain(1, spot_volume=-1.0)
    with pytest.raises(TypeError):
        sim.run(1.5)  # type: ignore[arg-type]


def test_figure(tmp_path: object) -> None:
    pytest.importorskip("matplotlib")
    sim = SpotSimulation(SILO, substeps=2)
    d = sim.drain(10, record_every=5, seed=1)
    import pathlib

    out = pathlib.Path(str(tmp_path)) / "drain.png"
    fig = d.figure(str(out), frames=3)
    assert out.stat().st_size > 0
    assert len(fig.axes) == 3


def test_heap_layer_decay_length_and_tangential_flux() -> None:
    """Shear geometry: the stationary spot density of the heap layer decays with the
    paper's lambda = 4.58 d (L_s = 3 d, phi = 30°; measured 4.59 d) and matches the 1D
    continuum profile; the depth-integrated tangential flux is -L_s d_x ∫ rho (measured
    ratio 1.000)."""
    r = heap_stationary(phi=30.0, spot_size=3.0, depth=12.0, width=6.0, cell=0.5, n_walkers=4000, seed=1)
    assert r["lambda_mc"] == pytest.approx(r["lambda"], rel=0.04)
    assert r["lambda"] == pytest.approx(4.58, abs=0.01)
    dx = r["drift"][0]
    ratio = r["u_star_x"].sum() / (-3.0 * dx * r["rho"].sum())
    assert ratio == pytest.approx(1.0, abs=0.03)
    # continuum 1D heap: nodes are the surface, the cell centres and the base
    prof = sfr.Heap(phi=30.0, spot_size=3.0, depth=12.0, cell=0.5).solve()
    rho_c = np.asarray(prof.rho, dtype=float)[1:-1]
    assert rho_c.shape == r["rho"].shape
    assert relative_l2(r["rho"] / r["rho"].sum(), rho_c / rho_c.sum()) < 0.03


def test_domain_walk_of_the_silo_domain_is_the_silo_walk(continuum: sfr.SiloResult) -> None:
    """The walk of the labelled silo domain with the silo's stress is the silo's walk:
    same spot conditions, N = w*chi, normalisation and streams. The domain's drift
    (``Domain.flow``'s masked gradient) differs from the preset's in the last bits of
    its ~4e-17 x component, which moves no crossing or occupation sample (rho, u* and
    the counts are bit-identical) and the influence-function u by round-off (measured
    1.2e-14 at one cell). Its mean is the domain's continuum flow."""
    from sfr.domain import silo_domain

    d = silo_domain(SILO.width, SILO.height, SILO.orifice, SILO.cell)
    stress = (continuum.p, continuum.psi)
    walk = d.walk(stress, phi=SILO.phi, spot_size=SILO.spot_size, substeps=2)
    a = walk.run(3000, seed=4)
    b = SpotSimulation(SILO, substeps=2).run(3000, seed=4)
    for k in ("rho", "u_star", "face_ux", "face_uy", "norm"):
        np.testing.assert_array_equal(getattr(a, k), getattr(b, k), err_msg=k)
    assert a.u is not None and b.u is not None
    np.testing.assert_allclose(a.u, b.u, rtol=0, atol=1e-12 * np.abs(b.u).max())
    assert (a.n_spots, a.substeps_total, a.absorbed, a.truncated) == (b.n_spots, b.substeps_total, b.absorbed,
                                                                      b.truncated)
    ds = a.to_dataset()
    assert ds.attrs["preset"] == "montecarlo-domain" and ds.attrs["substeps"] == 2 and ds.attrs["nx"] == d.nx
    flow = d.flow(stress, phi=SILO.phi, spot_size=SILO.spot_size)
    e = a.compare(flow)
    # statistical error at N = 3000 and 2 substeps (measured: rho 0.165, u_y 0.032; the
    # silo walk against the silo's continuum gives the same numbers)
    assert e["rho"] < 0.25 and e["u_y"] < 0.06, e


def test_domain_walk_refusals(continuum: sfr.SiloResult) -> None:
    from sfr.domain import Source, silo_domain, wedge_domain

    d = silo_domain(SILO.width, SILO.height, SILO.orifice, SILO.cell)
    stress = (continuum.p, continuum.psi)
    with pytest.raises(ValueError, match="kernel"):
        d.walk(stress, phi=30, kernel=None)  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="substeps"):
        d.walk(stress, phi=30, substeps=0)
    with pytest.raises(ValueError, match="max_steps"):
        d.walk(stress, phi=30, max_steps=0)
    with pytest.raises(ValueError, match="phi"):
        d.walk(stress, phi=95)
    dens = silo_domain(SILO.width, SILO.height, SILO.orifice, SILO.cell, source=Source(flux=None, density=1.0))
    with pytest.raises(ValueError, match="spot density"):
        dens.walk(stress, phi=30)
    w = wedge_domain(20.0, 4.0, 8.0, 0.5)
    Y = np.broadcast_to(w.y[:, None], (w.ny, w.nx))
    with pytest.raises(ValueError, match="outside the material.*not implemented"):
        w.walk((8.0 - Y, np.full((w.ny, w.nx), np.pi / 2)), phi=30)
