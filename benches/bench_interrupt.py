"""Ctrl-C latency and call overhead of the Python bindings (issue #15 items 4 and 9).

For each long entry point: SIGINT is sent to the process ``after`` seconds into the call
(from a timer thread, as Ctrl-C or Jupyter's interrupt would: the handler runs in the main
thread), and the time from the signal to the call raising ``KeyboardInterrupt`` is
measured; median (and max) of ``--runs`` runs. Target: at most 0.5 s.

Overhead: a tiny silo solve through ``sfr._core.silo_solve`` (wall time of the call)
against the core's own time (the sum of the stage timings it reports); median of many
calls. Target: at most 2 ms. (Before per-call tokens every interruptible call waited at
least one 20 ms poll.)

    .venv/bin/python benches/bench_interrupt.py [--runs 3] [--only march,lu,...]
"""

from __future__ import annotations

import argparse
import multiprocessing
import os
import signal
import statistics
import threading
import time
from concurrent.futures import ThreadPoolExecutor
from typing import Any, Callable


def latency(fn: Callable[[], Any], after: float) -> float:
    sent: list[float] = []

    def fire() -> None:
        sent.append(time.perf_counter())
        os.kill(os.getpid(), signal.SIGINT)

    t = threading.Timer(after, fire)
    t.start()
    try:
        fn()
        time.sleep(after + 2.0)  # finished before the signal: wait for it
        raise RuntimeError("the call ended before the signal; make it longer")
    except KeyboardInterrupt:
        pass
    finally:
        t.cancel()
        t.join()
    return time.perf_counter() - sent[0]


def cases() -> dict[str, tuple[str, Callable[[], Any], float]]:
    import sfr
    from sfr.domain import silo_domain
    from sfr.marching import march_bin

    def transient() -> Any:
        d = silo_domain(128, 128, 8, 0.5)
        import numpy as np

        p = (128 - d.y[:, None]) / 1.5 * np.ones((1, d.nx))
        return d.transient((p, np.full_like(p, np.pi / 2)), phi=30, spot_size=3, dt=1.0, steps=100_000, every=100_000,
                           progress=False)

    big = {"width": 1024.0, "height": 512.0, "cell": 0.5, "solver": "multigrid"}

    def thread_sweep() -> Any:
        with ThreadPoolExecutor(2) as ex:
            return sfr.sweep("silo", {"phi": [25, 30, 35, 40]}, executor=ex, progress=False, fixed=big)

    def process_sweep() -> Any:
        return sfr.sweep("silo", {"phi": [25, 30, 35, 40]}, max_workers=2, progress=False, fixed=big)

    return {
        "march": ("march_bin(30, 20, 20, 160, nx=2000)", lambda: march_bin(30, 20, 20, 160, nx=2000), 0.5),
        "lu": ("Silo 640x640 cells, direct LU",
               lambda: sfr.Silo(width=160.0, height=160.0, cell=0.25, solver="direct").solve(), 0.8),
        "mg": ("Silo multigrid 2048x1024 cells", lambda: sfr.Silo(**big).solve(), 0.5),  # type: ignore[arg-type]
        "couette2d": ("Couette2D r_outer 60, cell 0.02, cell_t 0.5",
                      lambda: sfr.Couette2D(r_w=20, r_outer=60, cell=0.02, cell_t=0.5).solve(), 0.8),
        "moc": ("RoughSilo(nodes=65536), characteristic mesh", lambda: sfr.RoughSilo(nodes=65536).solve(), 0.6),
        "transient": ("Domain.transient 256x256 cells, 1e5 steps", transient, 0.5),
        "montecarlo": ("SpotSimulation.run(5e7)", lambda: sfr.SpotSimulation(sfr.Silo(width=40.0, height=40.0))
                       .run(50_000_000, seed=1, kernel_velocity=False), 0.5),
        "thread_sweep": ("sweep silo x4, ThreadPoolExecutor(2)", thread_sweep, 0.8),
        "process_sweep": ("sweep silo x4, process pool of 2", process_sweep, 4.0),
    }


def overhead(n: int = 200) -> tuple[float, float, float]:
    from sfr import _core

    params = _core.SiloParams(phi=30.0, spot_size=3.0, width=10.0, height=10.0, orifice=4.0, cell=0.5,
                              source_strength=1.0)
    walls, cores = [], []
    for _ in range(n):
        t0 = time.perf_counter()
        r = _core.silo_solve(params)
        walls.append(time.perf_counter() - t0)
        cores.append(sum(v for _, v in r.timings.items()))
    w, c = statistics.median(walls), statistics.median(cores)
    return w, c, w - c


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--only", default="")
    a = ap.parse_args()
    only = {s for s in a.only.split(",") if s}
    print(f"{'entry point':48s} {'median s':>9s} {'max s':>7s}  (SIGINT to KeyboardInterrupt)")
    for key, (label, fn, after) in cases().items():
        if only and key not in only:
            continue
        lat = [latency(fn, after) for _ in range(a.runs)]
        print(f"{label:48s} {statistics.median(lat):9.3f} {max(lat):7.3f}", flush=True)
        time.sleep(1.0)  # let abandoned work (an LU's thread, terminated workers) finish
        assert not multiprocessing.active_children(), "orphaned worker processes"
    if not only or "overhead" in only:
        w, c, o = overhead()
        print(f"\ntiny silo solve (20x20 cells): call {w * 1e3:.3f} ms, core {c * 1e3:.3f} ms, "
              f"overhead {o * 1e3:.3f} ms (target <= 2 ms)")


if __name__ == "__main__":
    main()
