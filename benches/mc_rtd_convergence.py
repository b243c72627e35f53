"""The Monte Carlo tracers' arrival-time distribution against the continuum RTD as the
Spot Model approaches its continuum limit (issue 18, theory §13.4).

    .venv/bin/python benches/mc_rtd_convergence.py [--runs 16] [--quick]

The 16 x 16 d silo of :func:`sfr.paper.mc_arrival_comparison` (orifice 4 d, L_s = 3 d):
per run 256 tracers at random shares of the surface inflow, 0.5 d below it, released at
step 12; arrival at the orifice against the continuum travel time through ``u`` from the
same points (:func:`sfr.residence.monte_carlo_rtd`). For each spot volume ``V_s`` (the
tracers' diffusion and the spot population's noise shrink with it), substep count (the
walk's time discretisation) and seed: Hotelling's p of the quartile shares over runs,
the largest |z|, the mean difference restricted to the 88 dt observed, the share of the
tracers that arrive before the fastest continuum path (the front's spread), and the
seconds. The bold row of theory §13.4 (``V_s = 0.0125``, 32 substeps, seed 0) is the
test's. About 15 min on 2 cores (``--quick``: the test's row and 8 substeps only).
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from sfr.paper import mc_arrival_comparison

#: (V_s, substeps, seeds)
CASES = [(0.05, 8, (0, 1)), (0.0125, 8, (0, 1)), (0.05, 32, (0, 1)), (0.0125, 32, (0, 1, 2, 3)),
         (0.0125, 64, (0, 1)), (0.003, 32, (0,))]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--runs", type=int, default=16)
    ap.add_argument("--quick", action="store_true")
    a = ap.parse_args()
    cases = [(0.0125, 32, (0,)), (0.0125, 8, (0,))] if a.quick else CASES
    print(f"{'V_s':>7} {'substeps':>8} {'seed':>5} {'p (quartiles)':>13} {'max|z|':>7} {'MC - continuum (dt)':>20} "
          f"{'front':>6} {'lost':>5} {'s':>6}")
    for vs, n, seeds in cases:
        for seed in seeds:
            t = time.perf_counter()
            out = mc_arrival_comparison(runs=a.runs, spot_volume=vs, substeps=n, seed=seed)
            dt = time.perf_counter() - t
            front = float(np.mean(out.mc_time < out.continuum_time.min()))
            print(f"{vs:7.4f} {n:8d} {seed:5d} {out.p_value:13.3g} {np.max(np.abs(out.z)):7.2f} "
                  f"{out.mean_difference:+10.3f} ± {out.stderr:.3f} {front:6.3f} {out.lost:5d} {dt:6.1f}", flush=True)


if __name__ == "__main__":
    main()
