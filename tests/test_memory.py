"""The memory guard (sfr._memory, issue #15 item 3): every entry point whose memory grows
with its inputs estimates its peak from the core's plan (sfr_core::memory) and refuses
up front — quickly, before allocating — with sfr.MemoryLimitError (a ValueError and a
MemoryError) giving the estimate; SFR_MEMORY_LIMIT makes the refusal deterministic.
The estimates are checked against measured peak RSS (subprocesses) within 2x."""

from __future__ import annotations

import os
import subprocess
import sys
import time
from typing import Any, Callable

import numpy as np
import pytest

import sfr
from sfr import _memory
from sfr.domain import silo_domain

GB = 1e9


def _refused(f: Callable[[], Any], match: str = r"would need about [0-9.e+]+ GB") -> sfr.MemoryLimitError:
    t0 = time.perf_counter()
    with pytest.raises(sfr.MemoryLimitError, match=match) as e:
        f()
    assert time.perf_counter() - t0 < 1.0, "the refusal must come before any work"
    assert isinstance(e.value, ValueError) and isinstance(e.value, MemoryError)
    assert e.value.estimate > e.value.available
    return e.value


def _stress(dom: sfr.Domain) -> tuple[np.ndarray, np.ndarray]:
    Y = np.broadcast_to(dom.y[:, None], (dom.ny, dom.nx))
    return (float(dom.y[-1]) + 1 - Y) / 1.5, np.full((dom.ny, dom.nx), np.pi / 2)


@pytest.fixture
def limit(monkeypatch: pytest.MonkeyPatch) -> Callable[[float], None]:
    def set_limit(b: float) -> None:
        monkeypatch.setenv(_memory.ENV, str(int(b)))
    return set_limit


# ------------------------------------------------------------------ reproducers (#15)
def test_rough_silo_huge_is_a_value_error() -> None:
    t0 = time.perf_counter()
    with pytest.raises(ValueError, match="at most 134217728 cells"):
        sfr.RoughSilo(width=1e5, height=1e5).solve()
    with pytest.raises(ValueError, match="at most 134217728 cells"):
        sfr.RoughSilo(width=1e5, height=1e5).domain()
    assert time.perf_counter() - t0 < 1.0


def test_domain_huge_is_a_value_error() -> None:
    with pytest.raises(ValueError, match="at most 134217728 cells"):
        sfr.Domain(100000, 100000, 0.5)


def test_hopper_huge_refused_up_front() -> None:
    t0 = time.perf_counter()
    with pytest.raises(ValueError, match=r"would need about [0-9.]+ GB"):
        sfr.Hopper(height=4000, cell=0.25).solve()
    assert time.perf_counter() - t0 < 1.0


def test_domain_flow_8192x16384(limit: Callable[[float], None]) -> None:
    limit(4 * GB)  # the labels (6.4 GB) alone exceed it: refused at construction
    _refused(lambda: sfr.Domain(8192, 16384, 0.5), r"the domain of 8192 x 16384 = 134217728 cells .* would need about 6\.44 GB")


def test_march_bin_nx65536_and_drain_refused() -> None:
    # on any machine: 457 GB of rows, 300+ GB of frames
    _refused(lambda: sfr.marching.march_bin(30, 20, width=20, height=40, nx=65536), "march_bin keeping")
    sim = sfr.SpotSimulation()
    _refused(lambda: sim.drain(10_000_000, tracers=np.tile([[0.0, 5.0]], (1000, 1))), "the drain of 10000000 steps")


# ---------------------------------------------------------------- every entry point
def test_silo_refused_and_accepted_near_the_limit(limit: Callable[[float], None]) -> None:
    est, _ = _memory.silo_estimate(64, 64, "auto")
    limit(0.9 * est)
    _refused(lambda: sfr.Silo(width=32, height=32).solve(), "the silo grid of 64 x 64")
    limit(1.1 * est)
    assert sfr.Silo(width=32, height=32).solve().residual < 1e-8


def test_domain_flow_and_transient(limit: Callable[[float], None]) -> None:
    dom = silo_domain(32, 32, 6, 0.5)
    st = _stress(dom)
    est, _ = sfr._core.memory_flow(64, 64, "auto")
    limit(0.9 * est)
    _refused(lambda: dom.flow(st, phi=30), "the flow on the domain")
    limit(1.1 * est)
    dom.flow(st, phi=30)
    t_est, _ = sfr._core.memory_transient(64, 64, 50, 1, "auto", "auto")
    limit(0.9 * t_est)
    _refused(lambda: dom.transient(st, phi=30, spot_size=3, dt=0.5, steps=50, progress=False), "the transient of 50 steps")
    limit(1.1 * t_est)
    dom.transient(st, phi=30, spot_size=3, dt=0.5, steps=50, progress=False)


@pytest.mark.parametrize("stress", ["moc", "march"])
def test_presets(limit: Callable[[float], None], stress: str) -> None:
    presets: list[Any] = [sfr.RoughSilo(width=16, height=24, stress=stress, phi_w=10)]
    if stress == "march":  # the characteristic mesh stops at a hopper's level top (a shock)
        presets.append(sfr.Hopper(height=16, stress=stress, phi_w=10))
    for preset in presets:
        est, _ = preset.memory_estimate()
        limit(0.9 * est)
        _refused(preset.solve, type(preset).__name__)
        limit(1.1 * est)
        preset.solve()


def test_tensor_presets(limit: Callable[[float], None]) -> None:
    c = sfr.Couette2D(cell=0.5)
    p = sfr.PlateDrag2D(cell=0.5, depth=20)
    for preset, est in ((c, sfr._core.memory_couette2d(c.r_w, c.outer, c.cell, c.cell_t)[0]),
                        (p, sfr._core.memory_plate_drag2d(p.depth, p.width, p.cell, p.cell_t)[0])):
        limit(0.9 * est)
        _refused(preset.solve, type(preset).__name__)
        limit(1.1 * est)
        preset.solve()


def test_monte_carlo(limit: Callable[[float], None]) -> None:
    sim = sfr.SpotSimulation(sfr.Silo(width=16, height=16), substeps=2)
    est = sim.drain_memory(100, 10)
    limit(0.9 * est)
    _refused(lambda: sim.drain(100, tracers=np.tile([[0.0, 5.0]], (10, 1))), "the drain of 100 steps")
    limit(1.1 * est)
    sim.drain(100, tracers=np.tile([[0.0, 5.0]], (10, 1)))
    e_est = sfr._core.memory_ensemble(32, 32, 1)
    limit(0.9 * e_est)
    _refused(lambda: sim.run(10, threads=1, progress=False), "the spot ensemble")
    limit(1.1 * e_est)
    sim.run(10, threads=1, progress=False)


def test_marching_entry_points(limit: Callable[[float], None]) -> None:
    rows, nx = sfr._core.march_bin(30.0, 20.0, 20.0, 40.0, nx=400, plan=True)
    est = sfr._core.memory_march(nx, rows, 0)
    limit(0.9 * est)
    _refused(lambda: sfr.marching.march_bin(30, 20, 20, 40, nx=400), "march_bin keeping")
    limit(1.1 * est)
    full = sfr.marching.march_bin(30, 20, 20, 40, nx=400)
    assert 0.5 < full.zeta.size / rows < 2
    limit(1e4)
    _refused(lambda: sfr.marching.march_hopper(30, 20, 10, 40, 5, nx=400), "march_hopper keeping")
    _refused(lambda: sfr.marching.march_strip(30, 20, 40, np.full(400, 1.0), np.full(400, np.pi / 2)), "march_strip")
    _refused(lambda: sfr.stress.silo_stress(30, 10, 20, 40, n=2000), "characteristic mesh")


def test_marching_keeps_only_the_grid_rows(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.delenv(_memory.ENV, raising=False)
    dom = sfr.RoughSilo(width=20, height=40).domain()
    full = sfr.marching.march_bin(30, 20, 20, 40, nx=800, grid=dom, all_rows=True)
    kept = sfr.marching.march_bin(30, 20, 20, 40, nx=800, grid=dom)
    assert kept.zeta.size <= 2 * dom.ny + 2 < full.zeta.size
    for k in ("p", "psi", "jump", "mask"):
        np.testing.assert_array_equal(getattr(kept, k), getattr(full, k))
    d = sfr.marching.march_bin(30, 20, 20, 40, nx=800, depths=[10.0, 20.0])
    assert d.zeta.size <= 6 and d.zeta[0] == 0 and d.zeta[-1] == 40


# ------------------------------------------------------- estimates vs measured peaks
# the peak is VmHWM of the child's own address space (getrusage's ru_maxrss would be
# inherited from this pytest process across fork and exec)
PEAK = """
import os, numpy as np, sfr
from sfr.domain import silo_domain
os.environ['SFR_MEMORY_LIMIT'] = 'off'
def status(key):
    return int(open('/proc/self/status').read().split(key + ':')[1].split()[0]) * 1024
base = status('VmRSS')
{run}
print(status('VmHWM') - base, {est})
"""
CASES = {
    "silo direct 512x512": ("sfr.Silo(width=256, height=256, solver='direct').solve()",
                            "sfr._memory.silo_estimate(512, 512, 'direct')[0]"),
    "silo multigrid 512x1024": ("sfr.Silo(width=256, height=512, solver='multigrid').solve()",
                                "sfr._memory.silo_estimate(512, 1024, 'multigrid')[0]"),
    "rough silo multigrid 512x1024": ("sfr.RoughSilo(width=256, height=512).solve(solver='multigrid')",
                                      "sfr.RoughSilo(width=256, height=512).memory_estimate('multigrid')[0]"),
    "march_bin nx=2000 all rows": ("sfr.marching.march_bin(30, 20, 20, 40, nx=2000)",
                                   "sfr._core.memory_march(2000, sfr._core.march_bin(30., 20., 20., 40., nx=2000, plan=True)[0], 0)"),
}


@pytest.mark.skipif(not os.path.exists("/proc/self/status"), reason="reads VmRSS from /proc")
@pytest.mark.parametrize("case", list(CASES))
def test_estimate_within_2x_of_measured_peak(case: str) -> None:
    run, est = CASES[case]
    out = subprocess.run([sys.executable, "-c", PEAK.format(run=run, est=est)], capture_output=True, text=True,
                         timeout=600)
    assert out.returncode == 0, out.stderr[-2000:]
    peak, estimate = map(float, out.stdout.split()[-2:])
    print(f"{case}: measured {peak / 1e6:.1f} MB, estimate {estimate / 1e6:.1f} MB")
    assert 0.5 * peak <= estimate <= 2.0 * peak, (peak, estimate)
