"""The general 2D pipeline: labelled domains, named boundaries, presets on it."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import sfr
from sfr.domain import Domain, FreeSurface, Outflow, Source, Wall, silo_domain, wedge_domain
from sfr.geometries import Hopper, RoughSilo


def active(dom: Domain, top: float, phi: float = 30.0) -> tuple[np.ndarray, np.ndarray]:
    p = (top - dom.y[:, None]) / (1 + math.sin(math.radians(phi))) * np.ones((1, dom.nx))
    return p, np.full_like(p, math.pi / 2)


def test_wide_silo_through_the_domain_equals_the_silo_preset():
    s = sfr.Silo(phi=30, spot_size=3, width=40, height=30, orifice=6, cell=0.5).solve()
    d = silo_domain(40, 30, 6, 0.5)
    f = d.flow(active(d, 30), phi=30, spot_size=3, gradient="central")
    assert np.abs(f.u_y - s.u[1]).max() < 1e-12
    assert np.abs(f.u_x - s.u[0]).max() < 1e-12
    assert np.abs(f.u_star_y - s.u_star[1]).max() < 1e-12
    assert f.boundary_outflow["orifice"] == pytest.approx(6.0, rel=1e-12)
    assert f.boundary_outflow["free surface"] == pytest.approx(-6.0, rel=1e-10)
    # RoughSilo with smooth walls: the characteristic solver's active state, same flow
    r = RoughSilo(phi=30, phi_w=0, width=40, height=30, orifice=6, cell=0.5).solve()
    assert np.abs(r.u_y - s.u[1]).max() < 1e-9


def test_hopper_converges_toward_the_orifice():
    hp = Hopper(phi=30, phi_w=20, theta_w=10, orifice=6, height=30, cell=0.5)
    f = hp.solve()
    d = f.domain
    assert np.abs(f.divergence()[d.material]).max() < 1e-12
    flux = f.face_section_flux()
    assert np.allclose(flux[1:-1], -6.0, rtol=1e-10, atol=0)
    y, v = hp.centreline(f)
    body = (y > 1.0) & (y < 30 - 2 * 3.0)
    # the cross-section shrinks toward the orifice: the centreline speed rises
    assert np.all(np.diff(v[body]) < 0), v[body]
    assert v[np.searchsorted(y, 2.0)] > 1.5 * v[np.searchsorted(y, 20.0)]
    # zero-flux staircase walls: no flow through them
    assert abs(f.boundary_outflow["left"]) < 1e-12 and abs(f.boundary_outflow["right"]) < 1e-12


def test_hopper_staircase_self_convergence():
    # the staircase (and the interpolated stress) converge at first order: measured
    # differences of the centreline speed at y = 2, 5, 10, 20 d between cell sizes
    ys = np.array([2.0, 5.0, 10.0, 20.0])
    prof = {}
    for h in (0.5, 0.25, 0.125):
        hp = Hopper(phi=30, phi_w=20, theta_w=10, orifice=6, height=30, cell=h, nodes=120)
        y, v = hp.centreline(hp.solve())
        prof[h] = np.interp(ys, y, v)
    e1 = np.abs(prof[0.5] - prof[0.25]).max()
    e2 = np.abs(prof[0.25] - prof[0.125]).max()
    order = math.log2(e1 / e2)
    print(f"hopper centreline self-convergence: {e1:.3e} {e2:.3e}, order {order:.2f}")
    assert e2 < 0.02 and order > 0.6


def test_rough_walls_slow_the_wall_layer():
    smooth = RoughSilo(phi=30, phi_w=0, width=20, height=40, orifice=6, cell=0.5).solve()
    rough = RoughSilo(phi=30, phi_w=20, width=20, height=40, orifice=6, cell=0.5).solve()
    j = 40  # y = 20.25 d
    assert -rough.u_y[j, 0] < -smooth.u_y[j, 0]
    assert -rough.u_y[j, 20] > -smooth.u_y[j, 20]
    assert np.abs(rough.divergence()[rough.domain.material]).max() < 1e-12
    assert np.allclose(rough.face_section_flux()[1:-1], -6.0, rtol=1e-10, atol=0)
    # the rough-wall drift leans away from the walls, mirror-symmetrically
    assert rough.drift_x[j, 0] > 0.1 and rough.drift_x[j, -1] < -0.1
    assert np.abs(rough.drift_x + rough.drift_x[:, ::-1]).max() < 1e-9


@settings(max_examples=12, deadline=None)
@given(
    theta=st.floats(5.0, 40.0),
    orifice=st.sampled_from([4.0, 5.0, 6.0, 8.0]),
    height=st.sampled_from([12.0, 16.0, 20.0]),
    phi=st.floats(20.0, 45.0),
    kernel=st.sampled_from(["disk", "gaussian"]),
)
def test_property_mass_balance_and_mirror_symmetry_on_wedges(theta, orifice, height, phi, kernel):
    d = wedge_domain(theta, orifice, height, 0.5)
    f = d.flow(active(d, height, phi), phi=phi, spot_size=3, kernel=kernel)
    m = d.material
    assert np.abs(f.divergence()[m]).max() < 1e-11
    assert np.allclose(f.face_section_flux()[1:-1], -orifice, rtol=1e-9, atol=0)
    assert f.boundary_outflow["orifice"] == pytest.approx(orifice, rel=1e-12)
    assert np.abs(f.u_y - f.u_y[:, ::-1]).max() < 1e-10
    assert np.abs(f.u_x + f.u_x[:, ::-1]).max() < 1e-10
    assert np.abs(f.rho - f.rho[:, ::-1]).max() < 1e-10 * np.abs(f.rho).max()


@settings(max_examples=15, deadline=None)
@given(
    theta=st.floats(5.0, 40.0),
    orifice=st.sampled_from([4.0, 6.0]),
    dt=st.sampled_from([0.25, 0.5, 2.0]),
    time_scheme=st.sampled_from(["adi", "euler"]),
)
def test_property_transient_spot_balance_and_mirror_symmetry_on_wedges(theta, orifice, dt, time_scheme):
    """Every time scheme conserves spots step by step (the density summed against the
    step's own boundary fluxes) and keeps a symmetric wedge symmetric."""
    d = wedge_domain(theta, orifice, 12.0, 0.5)
    tr = d.transient(active(d, 12.0), phi=30, spot_size=3, dt=dt, steps=8, every=4, time_scheme=time_scheme)
    assert tr.balance_error() < 1e-11
    for snap in tr.snapshots:
        assert np.abs(snap - snap[:, ::-1]).max() <= 1e-11 * np.abs(snap).max()
        assert np.all(snap[~d.material] == 0.0)
    assert tr.totals[-1] > tr.totals[0] > 0


def test_rate_independence_on_a_domain():
    a = silo_domain(20, 20, 4, 0.5)
    b = silo_domain(20, 20, 4, 0.5, source=Source(flux=7.25))
    fa = a.flow(active(a, 20), phi=30, spot_size=3)
    fb = b.flow(active(b, 20), phi=30, spot_size=3)
    assert fb.scale == pytest.approx(fa.scale / 7.25, rel=1e-12)
    assert np.abs(fa.u_y - fb.u_y).max() < 1e-12


def test_translating_wall_velocity_enters_the_convolution_only():
    def run(v: float) -> sfr.domain.Flow:
        d = Domain(40, 40, 0.5, origin=(-10, 0), default="belt", default_kind=Wall(velocity=(0.0, v)))
        d.add("right", Wall()).add("floor", Wall()).add("orifice", Source()).add("top", FreeSurface())
        d.set_edge("right", "right").set_edge("bottom", "floor").set_edge("top", "top")
        d.set_edge("bottom", "orifice", where=np.abs(d.x) < 3)
        return d.flow(active(d, 20), phi=30, spot_size=3)

    a, b = run(0.0), run(-1.0)
    assert np.abs(a.u_star_y - b.u_star_y).max() == 0.0
    du = b.u_y - a.u_y
    assert du[20, 0] < -0.2 and abs(du[20, 20]) < 1e-12  # only within L_s/2 of the belt


def test_transient_from_an_empty_domain():
    d = silo_domain(20, 20, 6, 0.5)
    st_ = active(d, 20)
    tr = d.transient(st_, phi=30, spot_size=3, dt=1.0, steps=80, every=40)
    assert tr.balance_error() < 1e-11
    assert list(tr.snapshot_steps) == [40, 80]
    steady = d.flow(st_, phi=30, spot_size=3)
    rho = tr.snapshots[-1] * steady.scale  # the transient is raw (source strength 1)
    assert np.abs(rho - steady.rho).max() < 1e-6 * steady.rho.max()
    assert tr.totals[0] < tr.totals[10] < tr.totals[-1]


def test_transient_time_schemes_agree_and_adi_is_second_order():
    """ADI (default) and implicit Euler solve the same semi-discrete equation: at t = 4
    both approach a fine-dt ADI reference, ADI at second order and far closer."""
    d = silo_domain(16, 16, 4, 0.5)
    st_ = active(d, 16)

    def at4(dt: float, ts: str) -> np.ndarray:
        tr = d.transient(st_, phi=30, spot_size=3, dt=dt, steps=round(4 / dt), every=round(4 / dt), time_scheme=ts)
        assert tr.method == ("adi" if ts == "adi" else "direct")
        assert tr.balance_error() < 1e-11
        return tr.snapshots[-1]

    ref = at4(1 / 64, "adi")
    m = ref.max()
    adi = [np.abs(at4(dt, "adi") - ref).max() / m for dt in (0.5, 0.25)]
    euler = [np.abs(at4(dt, "euler") - ref).max() / m for dt in (0.5, 0.25)]
    assert 3.0 < adi[0] / adi[1] < 5.0  # second order
    assert 1.6 < euler[0] / euler[1] < 2.4  # first order
    assert adi[1] < 0.2 * euler[1]
    # auto: ADI while it damps the stiffest modes by 0.95 per step (dt <= 0.72 here)
    for dt, method in ((0.5, "adi"), (1.0, "direct")):
        assert d.transient(st_, phi=30, spot_size=3, dt=dt, steps=2).method == method
    with pytest.raises(ValueError, match="time_scheme"):
        d.transient(st_, phi=30, spot_size=3, dt=1.0, steps=2, time_scheme="crank")


def test_domain_errors_name_the_problem():
    d = silo_domain(20, 10, 4, 0.5)
    stz = active(d, 10)
    # no source at all
    e = Domain(40, 20, 0.5).add("top", FreeSurface())
    e.set_edge("top", "top")
    with pytest.raises(sfr.SingularSystemError, match="no spot source"):
        e.flow(active(e, 10), phi=30, spot_size=3)
    # a source touching (painted over) a wall's solid
    bad = silo_domain(20, 10, 4, 0.5)
    bad.set_solid("floor", np.outer(np.arange(bad.ny) == 0, np.abs(bad.x) < 2))
    with pytest.raises(ValueError, match="source.*wall's solid"):
        bad.flow(stz, phi=30, spot_size=3)
    # a disconnected domain
    cut = silo_domain(20, 10, 4, 0.5)
    cut.set_solid("left", np.outer(np.arange(cut.ny) == 10, np.ones(cut.nx, bool)))
    with pytest.raises(ValueError, match="disconnected"):
        cut.flow(stz, phi=30, spot_size=3)
    # a free surface inside the grid
    fs = silo_domain(20, 10, 4, 0.5)
    fs.set_solid("free surface", np.outer(np.arange(fs.ny) == fs.ny - 1, np.ones(fs.nx, bool)))
    with pytest.raises(ValueError, match="borders the material"):
        fs.flow(stz, phi=30, spot_size=3)
    # the stress must cover the material, shapes must agree, the cell must resolve L_s
    with pytest.raises(ValueError, match="shape"):
        d.flow((stz[0][:, :-1], stz[1]), phi=30, spot_size=3)
    p = stz[0].copy()
    p[3, 3] = np.nan
    with pytest.raises(ValueError, match="non-finite"):
        d.flow((p, stz[1]), phi=30, spot_size=3)
    with pytest.raises(ValueError, match="cell"):
        d.flow(stz, phi=30, spot_size=0.8)
    with pytest.raises(ValueError, match="phi"):
        d.flow(stz, phi=90, spot_size=3)
    with pytest.raises(ValueError, match="boundary name"):
        d.add("orifice", Wall())
    with pytest.raises(ValueError, match="invalid boundary"):
        d.set_edge("left", "nope")
    with pytest.raises(ValueError, match="flux"):
        Domain(4, 4, 0.5).add("s", Source(flux=-1.0))
    with pytest.raises(ValueError, match="centre"):
        Domain(4, 4, 0.5).add("w", Wall(omega=1.0))
    with pytest.raises(TypeError):
        Domain(4, 4, 0.5).add("w", "wall")  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="phi_w"):
        Hopper(phi=30, phi_w=35)


def test_outflow_top_is_accepted():
    d = Domain(40, 40, 0.5, origin=(-10, 0))
    d.add("orifice", Source()).add("top", Outflow())
    d.set_edge("top", "top").set_edge("bottom", "orifice", where=np.abs(d.x) < 3)
    f = d.flow(active(d, 20), phi=30, spot_size=3)
    assert f.boundary_outflow["top"] == pytest.approx(-6.0, rel=1e-9)


def test_presets_on_the_command_line_and_as_datasets(tmp_path):
    from sfr import io
    from sfr.cli import main

    f = Hopper(height=20, cell=0.5).solve()
    ds = io.to_dataset(f)
    assert ds.attrs["preset"] == "hopper" and ds.attrs["theta_w"] == 10.0
    assert int(ds["material"].sum()) == int(f.material.sum())
    io.to_vtk(ds, tmp_path / "h.vtu")
    assert main(["rough-silo", "--phi-w", "25", "--height", "20", "--figure", str(tmp_path / "r.png"), "--json"]) == 0
    assert (tmp_path / "r.png").stat().st_size > 10_000
    # a Domain.flow without a preset is a result too (issue 14): preset "flow", its arguments
    bare = io.to_dataset(silo_domain(20, 10, 4, 0.5).flow(active(silo_domain(20, 10, 4, 0.5), 10), phi=30))
    assert bare.attrs["preset"] == "flow" and bare.attrs["phi"] == 30.0 and bare.attrs["nx"] == 40


def test_curved_insert_as_documented():
    # the README's example: a circular insert (staircase) above the orifice of a silo
    dom = Domain(80, 60, 0.5, origin=(-20, 0))
    dom.add("orifice", Source()).add("top", FreeSurface())
    dom.set_edge("bottom", "orifice", where=abs(dom.x) < 4).set_edge("top", "top")
    dom.set_solid("wall", (dom.x[None, :] ** 2 + (dom.y[:, None] - 15) ** 2) < 9)
    flow = dom.flow(active(dom, 30), phi=30, spot_size=3)
    m = dom.material
    assert np.abs(flow.divergence()[m]).max() < 1e-12
    assert np.allclose(flow.face_section_flux()[1:-1], -8.0, rtol=1e-10, atol=0)
    assert np.abs(flow.u_y - flow.u_y[:, ::-1]).max() < 1e-12
    # the flow parts around the insert: beside it faster than above it on the axis
    j = np.searchsorted(dom.y, 15.0)
    i_side = np.searchsorted(dom.x, 4.0)
    i_axis = np.searchsorted(dom.x, 0.1)
    assert -flow.u_y[j, i_side] > 0 and abs(flow.u_y[j + 8, i_axis]) < -flow.u_y[j, i_side]
    assert flow.u_y[j, i_axis] == 0.0  # inside the insert


def test_review_findings_stay_fixed(tmp_path):
    from sfr.cli import main

    # no fluidisation force anywhere: the SFR velocity is zero (theory §3), not diffusion
    d = silo_domain(10, 10, 4, 0.5)
    f = d.flow((np.ones((d.ny, d.nx)), np.full((d.ny, d.nx), 1.0)), phi=30, spot_size=3, body=(0.0, 0.0))
    assert f.zero_drift and f.method == "none" and not f.u_y.any() and not f.rho.any()
    # tension is refused
    with pytest.raises(ValueError, match="p"):
        d.flow((-np.ones((d.ny, d.nx)), np.ones((d.ny, d.nx))), phi=30, spot_size=3)
    # steps / shocks validated in Python
    with pytest.raises(ValueError, match="steps"):
        d.transient(active(d, 10), phi=30, spot_size=3, dt=1.0, steps=-1)
    with pytest.raises(ValueError, match="shocks"):
        d.flow(active(d, 10), phi=30, spot_size=3, shocks=np.zeros(d.nx * d.ny, bool))
    # a solver failure on the command line is a message and exit status 3, not a traceback
    assert main(["rough-silo", "--phi-w", "30", "--figure", "none"]) == 3
    # preset ranges
    with pytest.raises(ValueError, match="orifice"):
        RoughSilo(width=20, orifice=30)
    with pytest.raises(ValueError, match="nodes"):
        RoughSilo(nodes=1)
    # solve() options are recorded with the preset
    from sfr import io

    h = Hopper(height=12).solve(gradient="central")
    assert io.to_dataset(h).attrs["solve_gradient"] == "central"


def test_transient_on_a_marched_stress_uses_its_shock_cells():
    from sfr.marching import march_bin

    d = silo_domain(20, 20, 6, 0.5)
    m = march_bin(30, 30, 20, 20, nx=d.nx, grid=d)
    steady = d.flow(m, phi=30, spot_size=3)
    tr = d.transient(m, phi=30, spot_size=3, dt=2.0, steps=60, every=60)
    assert np.abs(tr.snapshots[-1] * steady.scale - steady.rho).max() < 1e-5 * steady.rho.max()


def test_argument_shapes_are_value_or_type_errors():
    """Issue 15 item 7: wrong shapes of the stress pair, body and origin are the documented
    errors naming the argument, not AttributeError/IndexError; a list pair works like a tuple."""
    d = silo_domain(20, 16, 4, 0.5)
    p, psi = active(d, 16)
    ref = d.flow((p, psi), phi=30, spot_size=3)
    np.testing.assert_array_equal(d.flow([p, psi], phi=30, spot_size=3).u_y, ref.u_y)
    with pytest.raises(ValueError, match=r"invalid stress: a tuple of length 3: allowed .*pair \(p, psi\)"):
        d.flow((p, psi, psi), phi=30, spot_size=3)
    with pytest.raises(ValueError, match="invalid stress: a list of length 1"):
        d.flow([p], phi=30, spot_size=3)
    with pytest.raises(TypeError, match="stress must be a GriddedStress .* got NoneType"):
        d.flow(None, phi=30, spot_size=3)
    with pytest.raises(ValueError, match=r"invalid body: a tuple of length 1: allowed a force \(fx, fy\)"):
        d.flow((p, psi), phi=30, spot_size=3, body=(1.0,))
    with pytest.raises(ValueError, match=r"invalid body: an array of shape \(3,\)"):
        d.transient((p, psi), phi=30, spot_size=3, dt=0.5, steps=1, body=np.zeros(3))
    with pytest.raises(TypeError, match="body must be"):
        d.flow((p, psi), phi=30, spot_size=3, body=None)
    np.testing.assert_array_equal(d.flow((p, psi), phi=30, spot_size=3, body=np.array([0.0, -1.0])).u_y, ref.u_y)
    with pytest.raises(ValueError, match=r"invalid origin: a tuple of length 1: allowed a pair \(x, y\)"):
        Domain(10, 10, 0.5, origin=(1.0,))
    with pytest.raises(ValueError, match="invalid origin = nan"):
        Domain(10, 10, 0.5, origin=[float("nan"), 0.0])
    with pytest.raises(ValueError, match="invalid wall velocity: a tuple of length 3"):
        Domain(10, 10, 0.5).add("w", Wall(velocity=(1.0, 0.0, 0.0)))


def test_node_budget_names_the_users_nodes():
    """Issue 15 item 9: the characteristic mesh's node budget reports the value passed."""
    with pytest.raises(ValueError, match=r"invalid nodes = 65536: allowed fewer surface nodes: "
                                         r"with nodes = 65536 the characteristic mesh exceeds 10000000 nodes"):
        RoughSilo(nodes=65536).solve()  # sfr.stress.silo_stress(..., n=65536) says "invalid n = 65536"


def test_huge_values_in_messages_are_short():
    """Issue 15 item 9: numbers the core writes in messages are in shortest round-trip form
    (these printed 1e300 as 301 digits)."""
    import re

    calls = {
        "spot_size": lambda: sfr.convolve(np.ones((6, 6)), np.ones((6, 6)), 1e300, 0.5),
        "bottom": lambda: sfr.stress.hopper_stress(30, 20, 10, 1e300, 1e301, n=8),
        "interior node": lambda: sfr.stress.hopper_stress(30, 20, 10, 1e300, 1.0, n=8),
        "r_outer": lambda: sfr.Couette(r_w=1e300).solve(),
        "width": lambda: sfr.Silo(width=1e300, height=10).solve(),
    }
    for what, call in calls.items():
        with pytest.raises((ValueError, sfr.SolverError), match=what) as e:
            call()
        assert not re.search(r"\d{22}|0\.0{20}", str(e.value)), str(e.value)
        assert re.search(r"e30[01]", str(e.value)), str(e.value)
