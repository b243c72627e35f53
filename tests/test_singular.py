"""Issue 15 items 1, 5 and 6: flows without a reached sink are refused, the spot balance
closes on every returned flow (and its mirror image is the mirrored flow), the transient
counts density-source inflow as injected, and the source strength does not matter.

Rules under test (``sfr_core::spot``): a steady flow needs a sink the spots reach (an
absorbing face, or an outflow the drift points out of), checked before the solve; after
every solve ``|injected - exited| <= delta <= 1e-6 exited`` with
``delta = ||A rho - b||_1 + 16 eps || |A||rho| + |b| ||_1``; sources are divided by the
largest before solving.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import sfr
from sfr.domain import silo_domain

SETTINGS = settings(max_examples=60, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow])


def _issue_domain(side: str = "bottom") -> tuple[sfr.Domain, tuple[np.ndarray, np.ndarray]]:
    d = sfr.Domain(40, 40, 0.5)
    d.add("src", sfr.Source(density=1.0))
    d.set_edge(side, "src")
    Y = np.broadcast_to(d.y[:, None], (40, 40))
    return d, ((20 - Y) / 1.5, np.full((40, 40), np.pi / 2))


def test_issue_reproducer_density_source_alone_is_refused() -> None:
    # issue 15 item 1: returned with scale 3.3e9; the source on top was already refused
    for side in ("bottom", "top"):
        d, stress = _issue_domain(side)
        with pytest.raises(sfr.SingularSystemError, match="no net spot flux through the sources.*free surface"):
            d.flow(stress, phi=30, spot_size=3)


def test_outflow_the_drift_never_reaches_is_refused() -> None:
    d, stress = _issue_domain("bottom")
    d.add("out", sfr.Outflow())
    d.set_edge("left", "out")  # drift (4e-17, 1): never out of the left side
    with pytest.raises(sfr.SingularSystemError, match="no sink is reached"):
        d.flow(stress, phi=30, spot_size=3)
    d.set_edge("left", "wall").set_edge("right", "out")  # out of the right side at round-off level
    with pytest.raises((sfr.SingularSystemError, sfr.SolverError), match="sink"):
        d.flow(stress, phi=30, spot_size=3)
    # with a flux source and an outflow on top the drift does reach: a valid flow
    d2 = sfr.Domain(40, 40, 0.5).add("src", sfr.Source(flux=1.0)).add("out", sfr.Outflow())
    d2.set_edge("bottom", "src").set_edge("top", "out")
    f = d2.flow(stress, phi=30, spot_size=3, kernel=None)
    out = f.boundary_outflow
    # u* = -L_s J: material flows out where spots enter
    assert out["src"] == pytest.approx(20.0, rel=1e-10) and out["out"] == pytest.approx(-20.0, rel=1e-10)


def _mirror(d: sfr.Domain) -> sfr.Domain:
    m = sfr.Domain(d.nx, d.ny, d.cell, origin=(-(d.origin[0] + d.nx * d.cell), d.origin[1]))
    for name, kind in list(d.boundaries.items())[1:]:
        m.add(name, kind)
    m.region[:] = d.region[:, ::-1]
    m.edges["left"][:], m.edges["right"][:] = d.edges["right"], d.edges["left"]
    m.edges["bottom"][:], m.edges["top"][:] = d.edges["bottom"][::-1], d.edges["top"][::-1]
    return m


KINDS = st.sampled_from(["wall", "flux", "density", "free", "outflow"])


@st.composite
def random_flows(draw: st.DrawFn) -> tuple[sfr.Domain, tuple[np.ndarray, np.ndarray]]:
    nx, ny = draw(st.integers(6, 14)), draw(st.integers(6, 14))
    d = sfr.Domain(nx, ny, 0.5)
    n = 0
    for side, faces in (("left", ny), ("right", ny), ("bottom", nx), ("top", nx)):
        cuts = sorted(draw(st.lists(st.integers(1, faces - 1), max_size=2, unique=True)))
        for a, b in zip([0, *cuts], [*cuts, faces]):
            kind = draw(KINDS)
            if kind == "wall":
                continue
            q = 10.0 ** draw(st.floats(-3, 3))
            k = {"flux": sfr.Source(flux=q), "density": sfr.Source(density=q),
                 "free": sfr.FreeSurface(), "outflow": sfr.Outflow()}[kind]
            name = f"b{n}"
            n += 1
            d.add(name, k)
            where = np.zeros(faces, dtype=bool)
            where[a:b] = True
            d.set_edge(side, name, where=where)
    # a smooth compressive stress: p >= 0, psi within 45 degrees of vertical
    X, Y = np.meshgrid(d.x, d.y)
    a, b, c = draw(st.floats(0.5, 3)), draw(st.floats(-1, 1)), draw(st.floats(-0.3, 0.3))
    p = a * (ny * 0.5 - Y + 0.5) + b * np.abs(X - nx * 0.25) * 0.1 + 2.0
    psi = np.pi / 2 + c * np.tanh(X - nx * 0.25)
    return d, (np.maximum(p, 0.1), psi)


def _check_valid(f: sfr.Flow) -> None:
    out = np.array(list(f.boundary_outflow.values()))
    assert abs(out.sum()) <= 1e-8 * np.abs(out).sum(), f.boundary_outflow
    umax = np.abs(f.face_ux).max() + np.abs(f.face_uy).max()
    assert np.abs(f.divergence()[f.material]).max() <= 1e-8 * umax / f.cell
    assert np.all(np.isfinite(f.u)) and np.all(np.isfinite(f.rho))


@SETTINGS
@given(random_flows())
def test_random_domains_are_valid_and_mirror_equivariant_or_refused(case: tuple) -> None:
    d, (p, psi) = case
    m = _mirror(d)
    mp, mpsi = p[:, ::-1], np.pi - psi[:, ::-1]
    outcome = []
    for dom, stress in ((d, (p, psi)), (m, (mp, mpsi))):
        try:
            f = dom.flow(stress, phi=30, spot_size=3, kernel=None, solver="direct")
        except (sfr.SingularSystemError, sfr.SolverError) as e:
            outcome.append(type(e))
            continue
        _check_valid(f)
        outcome.append(f)
    assert isinstance(outcome[0], type) == isinstance(outcome[1], type), outcome
    if not isinstance(outcome[0], type):
        fa, fb = outcome
        scale = np.abs(fa.u).max()
        assert np.abs(fa.u_y - fb.u_y[:, ::-1]).max() <= 1e-8 * scale
        assert np.abs(fa.u_x + fb.u_x[:, ::-1]).max() <= 1e-8 * scale


def _silo_stress(d: sfr.Domain) -> tuple[np.ndarray, np.ndarray]:
    Y = np.broadcast_to(d.y[:, None], (d.ny, d.nx))
    return (d.y.max() + 0.25 - Y) * 1.5 + 0.0, np.full((d.ny, d.nx), np.pi / 2)


STRENGTHS = [1e-300, 1.0, 1e200, 1e300]


@pytest.mark.parametrize("kind", ["flux", "density"])
def test_domain_flow_is_independent_of_the_source_strength(kind: str) -> None:
    ref = None
    for q in STRENGTHS:
        d = silo_domain(16, 16, 4, 0.5, sfr.Source(flux=q) if kind == "flux" else sfr.Source(density=q))
        f = d.flow(_silo_stress(d), phi=30, spot_size=3)
        assert np.all(np.isfinite(f.u)) and math.isfinite(f.scale)
        if ref is None:
            ref = f
            continue
        assert np.abs(f.u - ref.u).max() <= 1e-12 * np.abs(ref.u).max(), q
        assert f.scale * q == pytest.approx(ref.scale * STRENGTHS[0], rel=1e-12)
    # subnormal: the normalised fields would be the same, but the raw scale 1/strength
    # is beyond the float range: refused with the allowed range
    d = silo_domain(16, 16, 4, 0.5, sfr.Source(flux=1e-310) if kind == "flux" else sfr.Source(density=1e-310))
    with pytest.raises(ValueError, match=r"source strength = 1e-310: allowed a strength in \[.*e-30\d"):
        d.flow(_silo_stress(d), phi=30, spot_size=3)


@settings(max_examples=25, deadline=None, derandomize=True)
@given(st.floats(-300, 300), st.sampled_from(["flux", "density"]))
def test_log_uniform_strengths_give_the_same_normalised_flow(e: float, kind: str) -> None:
    q = 10.0 ** e
    mk = (lambda v: sfr.Source(flux=v)) if kind == "flux" else (lambda v: sfr.Source(density=v))
    d1, d2 = silo_domain(12, 12, 4, 0.5, mk(1.0)), silo_domain(12, 12, 4, 0.5, mk(q))
    f1 = d1.flow(_silo_stress(d1), phi=30, spot_size=3)
    f2 = d2.flow(_silo_stress(d2), phi=30, spot_size=3)
    assert np.abs(f1.u - f2.u).max() <= 1e-12 * np.abs(f1.u).max()


def test_silo_is_independent_of_the_source_strength() -> None:
    # issue 15 item 6: 1e200 gave "relative residual NaN", 1e-310 "invalid field = NaN"
    for source in ("flux", "density"):
        ref = sfr.Silo(width=20, height=20, source=source).solve()
        for q in STRENGTHS:
            r = sfr.Silo(width=20, height=20, source=source, source_strength=q).solve()
            assert np.abs(r.u - ref.u).max() <= 1e-12 * np.abs(ref.u).max(), (source, q)
        with pytest.raises(ValueError, match=r"source_strength = 1e-310: allowed a strength in \[.*e-309"):
            sfr.Silo(width=20, height=20, source=source, source_strength=1e-310).solve()


@pytest.mark.parametrize("time_scheme", ["euler", "adi", "auto"])
def test_transient_density_source_balance_and_extreme_strengths(time_scheme: str) -> None:
    # issue 15 item 5: balance_error was 3.6e286 with a density source (the inflow
    # counted as negative exited); item 6: Source(density=1e200) gave NaN residuals
    ref = None
    for q in [1.0, 1e-300, 1e200, 1e300]:
        d = silo_domain(16, 16, 4, 0.5, sfr.Source(density=q))
        tr = d.transient(_silo_stress(d), phi=30, spot_size=3, dt=0.5, steps=12, every=12, time_scheme=time_scheme)
        assert tr.balance_error() < 1e-11, (q, tr.balance_error())
        # (ADI's stages may give a step a small net outflow through the density source)
        assert np.all(np.isfinite(tr.residuals)) and tr.injected.sum() > 0
        snap = tr.snapshots[-1] / q
        if ref is None:
            ref = snap
        assert np.abs(snap - ref).max() <= 1e-12 * ref.max(), q
    d = silo_domain(16, 16, 4, 0.5, sfr.Source(flux=1e300))
    tr = d.transient(_silo_stress(d), phi=30, spot_size=3, dt=0.5, steps=4, time_scheme=time_scheme)
    assert np.all(np.isfinite(tr.totals)) and tr.balance_error() < 1e-11
    d = silo_domain(16, 16, 4, 0.5, sfr.Source(flux=1.7e308))
    with pytest.raises(ValueError, match="time step 1"):
        d.transient(_silo_stress(d), phi=30, spot_size=3, dt=0.5, steps=4, time_scheme=time_scheme)
