"""The typed Python boundary of the Cartesian bindings (issue 14): choices as enums that
also accept their lowercase names, parameters as objects checked once in Rust, results
as pyclasses read by attribute."""

from __future__ import annotations

import numpy as np
import pytest

import sfr
from sfr import _core
from sfr.domain import silo_domain

ENUMS = {
    sfr.Kernel: ("kernel", ["disk", "gaussian"]),
    sfr.Scheme: ("scheme", ["sg", "central"]),
    sfr.Solver: ("solver", ["auto", "direct", "multigrid"]),
    sfr.Top: ("top", ["absorbing", "outflow"]),
    sfr.SourceRule: ("source", ["flux", "density"]),
    sfr.Gradient: ("gradient", ["limited", "central"]),
    sfr.TimeScheme: ("time_scheme", ["auto", "adi", "euler"]),
    sfr.Limiter: ("limiter", ["minmod", "mc"]),
    sfr.Branch: ("branch", ["active", "passive"]),
    sfr.Base: ("base", ["smooth", "rough"]),
}


@pytest.mark.parametrize("enum", list(ENUMS), ids=lambda e: e.__name__)
def test_enum_names_round_trip(enum: type) -> None:
    param, names = ENUMS[enum]
    for name in names:
        v = enum(name)
        assert v.value == name and str(v) == name
        assert v == getattr(enum, name.upper()) and enum(v) == v
    with pytest.raises(ValueError, match=rf"invalid {param} = 'nope': allowed one of " + ", ".join(f"'{n}'" for n in names)):
        enum("nope")
    with pytest.raises(TypeError, match=rf"{param} must be an sfr.{enum.__name__}"):
        enum(3)


def test_silo_takes_enums_or_names_alike() -> None:
    by_name = sfr.Silo(width=20, height=16, kernel="gaussian", solver="direct").solve()
    by_enum = sfr.Silo(width=20, height=16, kernel=sfr.Kernel.GAUSSIAN, solver=sfr.Solver.DIRECT).solve()
    assert by_enum.silo == by_name.silo and by_enum.silo.kernel == "gaussian"  # stored as the name
    np.testing.assert_array_equal(by_enum.u, by_name.u)
    with pytest.raises(ValueError, match="invalid solver = 'lu': allowed one of 'auto', 'direct', 'multigrid'"):
        sfr.Silo(solver="lu")
    with pytest.raises(TypeError, match="phi must be a real number, got bool"):
        sfr.Silo(phi=True)
    with pytest.raises(TypeError, match="source_strength must be a real number, got NoneType"):
        sfr.Silo(source_strength=None)  # type: ignore[arg-type]


def test_core_results_are_typed_objects() -> None:
    sol = _core.silo_solve(sfr.Silo(width=20, height=16)._params())
    # the silo's result is the pipeline's flow on its domain, plus its stress source
    assert isinstance(sol, _core.SiloSolution) and isinstance(sol.flow, _core.FlowSolution)
    f = sol.flow.fields
    assert isinstance(f, _core.FlowFields)
    assert (sol.grid.nx, sol.grid.ny, sol.grid.h) == (40, 32, 0.5) and sol.p.shape == (32, 40)
    assert f.face_ux.shape == (32, 41) and f.face_uy.shape == (33, 40)
    assert [k for k, _ in sol.flow.timings.items()] == ["stress", "drift", "assembly", "factor", "solve",
                                                         "velocity", "convolution"]
    assert [n for n, _ in sol.flow.boundary_outflow] == ["left wall", "right wall", "floor", "free surface",
                                                         "orifice"]
    assert dict(sol.flow.boundary_outflow)["orifice"] == pytest.approx(4.0, rel=1e-12)
    assert f.rho is f.rho  # made once, handed out without a copy


def test_flow_params_check_once_in_rust() -> None:
    d = silo_domain(20, 16, 4, 0.5)
    with pytest.raises(ValueError, match=r"invalid phi = 95.0: allowed degrees in the open interval \(0, 90\)"):
        _core.FlowParams(phi=95.0, spot_size=3.0, body=(0.0, -1.0))
    with pytest.raises(ValueError, match="invalid gradient = 'upwind': allowed one of 'limited', 'central'"):
        d.flow((np.ones((32, 40)), np.full((32, 40), np.pi / 2)), phi=30, gradient="upwind")
    with pytest.raises(ValueError, match=r"invalid steps = 0: allowed an integer in \[1, 1000000\]"):
        _core.TransientParams(phi=30.0, spot_size=3.0, dt=0.5, steps=0, body=(0.0, -1.0))
    tp = _core.TransientParams(phi=30, spot_size=3, dt=0.5, steps=4, body=[0, -1], time_scheme="euler")
    assert (tp.steps, tp.every, tp.time_scheme, tp.body) == (4, 1, sfr.TimeScheme.EULER, (0.0, -1.0))
