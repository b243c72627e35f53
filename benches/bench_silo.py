"""Side-by-side benchmark of the silo spot equation: sfr against the best SciPy/PyAMG
equivalents on the identical matrix, in one run.

    .venv/bin/python benches/bench_silo.py [256 512 1024 2048 4096] [--transient 512 1024]

Grid: n x n cells of 0.5 d (W = H = n/2 d), L_s = 3 d, orifice 4 d; times are the best
of 3 below 1024² and single runs above. Columns:

- ``sfr MG``: multigrid-preconditioned BiCGStab to a relative residual of 1e-10
  (hierarchy setup + iterations), ``sfr LU``: faer sparse LU (factor + solve);
- ``splu``: ``scipy.sparse.linalg.splu`` (SuperLU, COLAMD) factor + solve;
- ``pyamg``: PyAMG Ruge–Stüben (``ruge_stuben_solver`` setup + ``solve`` to
  ``tol=1e-10``; plain V-cycles were its fastest variant here, ahead of its BiCGStab and
  GMRES acceleration);
- ``conv``: sfr's masked convolution of both components (the 7 × 7 disk applied
  directly, one pass accumulating the kernel weight and both components) vs the faster
  of ``scipy.ndimage.correlate`` and ``scipy.signal.fftconvolve``, three calls (weight
  and two components) with the same kernel;
- ``total``: the whole sfr silo prediction seen from Python.
``GB/s``: bytes streamed by the V-cycle iterations (the model of ``benches/solver.rs``,
411 B per cell per iteration) over the iteration time. Ratios are baseline / sfr (> 1: sfr
is faster). The last lines fit time ~ cells^k.

``--transient``: the silo filling from empty, ``dt = 0.5 dt_s``: sfr's time step after
the first (``Domain.transient``, Peaceman–Rachford ADI) against SciPy's best equivalent
for a fixed matrix, implicit Euler with the ``splu`` factorisation reused (one
``lu.solve`` per step), and against one residual evaluation ``b - A x`` by SciPy's
sparse matrix-vector product (medians).
Needs ``pip install pyamg`` for the PyAMG column (a benchmark-only dependency).
"""

from __future__ import annotations

import resource
import sys
import time

import numpy as np
import scipy
import scipy.ndimage
import scipy.signal
import scipy.sparse as sp
import scipy.sparse.linalg as spla

import sfr


def best(f, repeats: int = 3):  # type: ignore[no-untyped-def]
    t_best, out = float("inf"), None
    for _ in range(repeats):
        t0 = time.perf_counter()
        out = f()
        t_best = min(t_best, time.perf_counter() - t0)
    return t_best, out


def disk_kernel(ls: float, h: float) -> np.ndarray:
    m = int(np.ceil(0.5 * ls / h - 0.5))
    s = 16
    off = ((np.arange(s) + 0.5) / s - 0.5) * h
    c = (np.arange(-m, m + 1)) * h
    X = c[None, :, None, None] + off[None, None, None, :]
    Y = c[:, None, None, None] + off[None, None, :, None]
    w = ((X**2 + Y**2) <= (0.5 * ls) ** 2).sum(axis=(2, 3)).astype(float)
    return w / w.sum()


def fit_exponent(cells: list[int], times: list[float]) -> float:
    return float(np.polyfit(np.log(cells), np.log(times), 1)[0])


def main(sizes: list[int]) -> None:
    try:
        import pyamg  # type: ignore[import-not-found]
    except ImportError:
        pyamg = None
    print(f"sfr {sfr.__version__}, scipy {scipy.__version__}, numpy {np.__version__}, "
          f"pyamg {getattr(pyamg, '__version__', 'not installed')}, rust threads {sfr._core.num_threads()}")
    print(f"{'cells':>9} {'sfr MG':>8} {'it':>3} {'GB/s':>6} {'sfr LU':>8} {'splu':>8} {'splu/MG':>8} {'pyamg':>8} "
          f"{'amg/MG':>7} {'conv':>7} {'fftconv':>8} {'ratio':>6} {'total':>7}")
    rows = []
    for n in sizes:
        big = n >= 1024
        reps = 1 if big else 3
        mg = sfr.Silo(width=n * 0.5, height=n * 0.5, cell=0.5, solver="multigrid")
        t_tot, res = best(mg.solve, reps)
        t_mg = res.timings["factor"] + res.timings["solve"]
        t_conv = res.timings["convolution"]
        t_lu = t_splu = t_amg = float("nan")
        if n <= 1024:
            indptr, indices, data, rhs = mg.matrix()
            A = sp.csc_matrix((data, indices, indptr), shape=(n * n, n * n))
            lu = sfr.Silo(width=n * 0.5, height=n * 0.5, cell=0.5, solver="direct").solve()
            t_lu = lu.timings["factor"] + lu.timings["solve"]
            t_splu, x = best(lambda: spla.splu(A).solve(rhs), reps)
            assert np.linalg.norm(A @ x - rhs) / np.linalg.norm(rhs) < 1e-10
            np.testing.assert_allclose(x * res.scale, res.rho.ravel(), rtol=0, atol=1e-7 * np.abs(x * res.scale).max())
            if pyamg is not None:
                Ar = A.tocsr()

                def amg() -> np.ndarray:
                    return pyamg.ruge_stuben_solver(Ar).solve(rhs, tol=1e-10, maxiter=500)

                t_amg, xa = best(amg, reps)
                assert np.linalg.norm(Ar @ xa - rhs) / np.linalg.norm(rhs) < 1e-9
        k = disk_kernel(3.0, 0.5)
        f = res.u_star[1]
        t_fft, _ = best(lambda: scipy.signal.fftconvolve(f, k, mode="same"), reps)
        t_nd, _ = best(lambda: scipy.ndimage.correlate(f, k, mode="constant"), reps)
        t_fft3 = 3 * min(t_fft, t_nd)
        rows.append((n * n, t_mg, t_tot, t_conv))
        # bytes the V-cycle iterations stream (model of benches/solver.rs: 411 B per cell each)
        gbs = 411.0 * n * n * res.iterations / res.timings["solve"] / 1e9
        print(f"{n * n:>9} {t_mg:>8.3f} {res.iterations:>3} {gbs:>6.1f} {t_lu:>8.3f} {t_splu:>8.3f} {t_splu / t_mg:>8.1f} "
              f"{t_amg:>8.3f} {t_amg / t_mg:>7.1f} {t_conv:>7.3f} {t_fft3:>8.3f} {t_fft3 / t_conv:>6.2f} {t_tot:>7.3f}",
              flush=True)
    if len(rows) >= 2:
        cells = [r[0] for r in rows]
        print(f"fitted exponent (time ~ cells^k): solve {fit_exponent(cells, [r[1] for r in rows]):.3f}, "
              f"whole prediction {fit_exponent(cells, [r[2] for r in rows]):.3f}, "
              f"convolution {fit_exponent(cells, [r[3] for r in rows]):.3f}")
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024
    print(f"peak resident memory of this process: {peak / 1e9:.2f} GB "
          f"({peak / max(r[0] for r in rows):.0f} bytes per cell of the largest grid)")


def transient(sizes: list[int], dt: float = 0.5, steps: int = 12) -> None:
    print(f"transient, silo filling from empty, dt = {dt} dt_s, {steps} steps (medians of the steps after the first)")
    print(f"{'cells':>9} {'sfr step':>9} {'method':>7} {'GB/s':>6} {'splu step':>10} {'ratio':>6} {'A@x-b':>8} {'step/res':>9} {'setup':>7} {'splu fac':>9}")
    for n in sizes:
        # the wide silo as a domain, with the preset's stress (active state) and central
        # pressure gradients: the same spot operator as sfr.Silo's matrix
        d = sfr.domain.silo_domain(n * 0.5, n * 0.5, 4.0, 0.5)
        p = (n * 0.5 - d.y[:, None]) / 1.5 * np.ones((1, d.nx))
        st = (p, np.full_like(p, np.pi / 2))
        silo = sfr.Silo(width=n * 0.5, height=n * 0.5, orifice=4.0, cell=0.5)
        run = d.transient(st, phi=30, spot_size=3, dt=dt, steps=steps, every=steps, time_scheme="adi", gradient="central")
        t_step = float(np.median(run.step_seconds[1:]))
        # SciPy: the same spot operator (the silo's matrix), implicit Euler with the
        # factorisation reused: (A + c h² I) rho' = b + c h² rho, c = 1/(L_s dt)
        indptr, indices, data, rhs = silo.matrix()
        N = n * n
        A = sp.csc_matrix((data, indices, indptr), shape=(N, N))
        mass = 0.25 / (3.0 * dt)
        t0 = time.perf_counter()
        lu = spla.splu((A + mass * sp.identity(N, format="csc")).tocsc())
        t_fac = time.perf_counter() - t0
        rho = np.zeros(N)
        ts = []
        for _ in range(steps):
            t0 = time.perf_counter()
            rho = lu.solve(rhs + mass * rho)
            ts.append(time.perf_counter() - t0)
        t_splu = float(np.median(ts[1:]))
        Ar = A.tocsr()
        x = np.ones(N)
        tr = []
        for _ in range(7):
            t0 = time.perf_counter()
            _ = rhs - Ar @ x
            tr.append(time.perf_counter() - t0)
        t_res = float(np.median(tr))
        gbs = 16 * 8.0 * N / t_step / 1e9  # ADI step: 16 arrays of 8 B per cell (transient/adi.rs)
        print(f"{N:>9} {t_step:>9.4f} {run.method:>7} {gbs:>6.1f} {t_splu:>10.4f} {t_splu / t_step:>6.1f} {t_res:>8.4f} "
              f"{t_step / t_res:>9.2f} {run.setup_seconds:>7.3f} {t_fac:>9.3f}", flush=True)


if __name__ == "__main__":
    argv = sys.argv[1:]
    tsizes: list[int] = []
    if "--transient" in argv:
        i = argv.index("--transient")
        tsizes = [int(a) for a in argv[i + 1:]] or [512, 1024]
        argv = argv[:i]
    args = [int(a) for a in argv] or ([] if tsizes else [256, 512, 1024])
    if args:
        main(args)
    if tsizes:
        transient(tsizes)
