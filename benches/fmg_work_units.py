"""The accuracy-targeted multigrid solve against the residual-tolerance one (issue 20,
first target; theory §4.7), in one run.

    .venv/bin/python benches/fmg_work_units.py [--repeats 5] [1 0.5 0.25 0.125 ...]

The silo of ``tests/test_fmg.py`` (120 d x 60 d, ``L_s = 3 d``, orifice 4 d) at each cell
size ``h`` (d), solved by multigrid to the relative residual 1e-10 (V-cycles, then
BiCGStab: ``tol=1e-10``) and by full multigrid stopped at the discretisation error
(``tol="discretisation"``). Per ``h``: the error of each against the exact
finite-orifice solution (the largest error of the downward face velocity on the lines
z = 4, 8, 12, 20 d within |x| <= 15 d, relative to the exact maximum of each line),
their ratio, the work units of each solve (one: a fine-grid residual evaluation), the
spot-solve time (hierarchy setup + cycles) and the whole prediction's time of each,
medians of ``--repeats`` runs alternating the two paths. The load average of the machine
is printed with the table. Asserts, after the table, that the ratio is within 5 % and
that the discretisation solve takes at most ten work units (the issue's target).
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
from pathlib import Path

import sfr
from sfr.silo import Tol

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
from test_fmg import _error  # noqa: E402  (the test's norm, one definition)

TARGET_WU = 10.0


def run(h: float, tol: Tol) -> tuple[float, float, float, float, float]:
    """(error, work units, spot-solve seconds, whole seconds, residual) of one solve."""
    r = sfr.Silo(spot_size=3.0, width=120.0, height=60.0, orifice=4.0, cell=h, solver="multigrid", tol=tol).solve()
    t = r.timings
    assert r.work_units is not None
    return _error(r), r.work_units, t["factor"] + t["solve"], t["total"], r.residual


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("cells", nargs="*", type=float, default=[1.0, 0.5, 0.25, 0.125])
    ap.add_argument("--repeats", type=int, default=5)
    a = ap.parse_args()
    print(f"load average {os.getloadavg()[0]:.2f} {os.getloadavg()[1]:.2f}; {os.cpu_count()} cores; "
          f"medians of {a.repeats} alternated runs")
    head = (f"{'h':>6} {'cells':>8} | {'err 1e-10':>10} {'err disc':>10} {'ratio':>7} | {'WU 1e-10':>8} {'WU disc':>8} | "
            f"{'solve 1e-10':>11} {'solve disc':>10} {'speed-up':>8} | {'total 1e-10':>11} {'total disc':>10} | "
            f"{'res disc':>8}")
    print(head)
    print("-" * len(head))
    failures = []
    for h in a.cells:
        conv: list[tuple[float, ...]] = []
        disc: list[tuple[float, ...]] = []
        for k in range(a.repeats):
            order: list[tuple[Tol, list[tuple[float, ...]]]] = [(1e-10, conv), ("discretisation", disc)]
            for tol, out in order if k % 2 == 0 else order[::-1]:
                out.append(run(h, tol))
        med = lambda rows, i: statistics.median(r[i] for r in rows)  # noqa: E731
        ec, ed = med(conv, 0), med(disc, 0)
        wc, wd = med(conv, 1), med(disc, 1)
        sc, sd = med(conv, 2), med(disc, 2)
        tc, td = med(conv, 3), med(disc, 3)
        ratio = ed / ec
        cells = int(round(120 / h)) * int(round(60 / h))
        print(f"{h:>6g} {cells:>8d} | {ec:>10.4e} {ed:>10.4e} {ratio:>7.4f} | {wc:>8.1f} {wd:>8.1f} | "
              f"{sc:>10.4f}s {sd:>9.4f}s {sc / sd:>7.2f}x | {tc:>10.4f}s {td:>9.4f}s | {med(disc, 4):>8.1e}")
        if not abs(ratio - 1.0) < 0.05:
            failures.append(f"h = {h:g}: error ratio {ratio:.4f} beyond 5 %")
        if not wd <= TARGET_WU:
            failures.append(f"h = {h:g}: {wd:.1f} work units > {TARGET_WU:g}")
    for f in failures:
        print("FAIL", f)
    assert not failures, failures
    return 0


if __name__ == "__main__":
    sys.exit(main())
