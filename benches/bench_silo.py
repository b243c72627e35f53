"""Side-by-side benchmark of the silo spot equation: sfr against the best SciPy/PyAMG
equivalents on the identical matrix, in one run.

    .venv/bin/python benches/bench_silo.py [256 512 1024 2048 4096] [--transient 512 1024] [--equal-accuracy 1024]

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
``--equal-accuracy``: the same silo solved to the same error against the exact
finite-orifice solution (issue 20): sfr's full multigrid ``tol="discretisation"``
against PyAMG Ruge–Stüben stopped at the loosest relative residual of a ladder
(1e-2, 1e-2.5, ..., 1e-10) whose error is as close to the fully converged (1e-10)
solution's as sfr's is: ``|e - e_conv| <= max(|e_sfr - e_conv|, 0.001 e_conv)`` (an
under-converged solve can land *below* ``e_conv`` by a chance cancellation, PyAMG's at
1e-2 does; being nearer the exact solution by luck is not the accuracy asked for). The error is the norm of ``tests/test_fmg.py``
(the largest error of the downward face velocity on the lines z = 4, 8, 12, 20 d within
|x| <= 15 d, relative to the exact maximum of each line); PyAMG's face velocities are its
solution's face fluxes, read off the matrix (``F = A[k, k+n] x[k+n] - A[k+n, k] x[k]``
across the face between cell ``k`` and the one above it) and scaled by the factor
that maps the converged solution's fluxes onto sfr's own ``face_uy`` (checked to 1e-9).
Times are spot-solve times (sfr: hierarchy setup, which includes assembling the fine
operator, + cycles, on the Rust thread pool; PyAMG: ``ruge_stuben_solver`` setup +
``solve`` with plain V-cycles on one thread, its fastest variant here), the minimum of
``--repeats`` runs alternating the two.
Needs ``pip install pyamg`` for the PyAMG column (a benchmark-only dependency).
"""

from __future__ import annotations

import os
import resource
import sys
import time
from pathlib import Path

import numpy as np
import scipy
import scipy.ndimage
import scipy.signal
import scipy.sparse as sp
import scipy.sparse.linalg as spla

import sfr

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
from test_fmg import _face_error  # noqa: E402  (the test's norm, one definition)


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


def _face_fluxes(A: sp.csr_matrix, x: np.ndarray, nx: int) -> np.ndarray:
    """Upward flux across every interior horizontal face, ``(ny - 1, nx)``. The face
    between cell ``k`` and the cell ``k + nx`` above it carries ``a x[k] - b x[k+nx]``:
    row ``k`` of the five-point operator holds ``-b`` at column ``k + nx`` and row
    ``k + nx`` holds ``-a`` at column ``k`` (the flux leaves one cell and enters the
    other); a common sign or scale is absorbed by the factor fitted to ``face_uy``."""
    k = np.arange(x.size - nx)
    up = np.asarray(A[k + nx, k]).ravel()
    down = np.asarray(A[k, k + nx]).ravel()
    return (down * x[k + nx] - up * x[k]).reshape(-1, nx)


def equal_accuracy(sizes: list[int], repeats: int = 3) -> None:
    import pyamg  # type: ignore[import-not-found]

    print(f"equal accuracy against the exact finite-orifice solution; cells of 0.5 d, L_s = 3 d, orifice 4 d; "
          f"minimum of {repeats} alternated runs; load average {os.getloadavg()[0]:.2f}")
    head = (f"{'cells':>9} {'err 1e-10':>10} {'err sfr':>10} {'WU':>5} {'sfr s':>7} | {'amg tol':>8} {'err amg':>10} "
            f"{'amg it':>6} {'setup s':>8} {'solve s':>8} {'amg s':>7} | {'amg/sfr':>7}")
    print(head)
    print("-" * len(head))
    for n in sizes:
        kw = dict(width=n * 0.5, height=n * 0.5, cell=0.5)
        conv = sfr.Silo(**kw, solver="multigrid").solve()  # type: ignore[arg-type]
        e_conv = _face_error(conv.x, conv.cell, conv.face_uy)
        silo = sfr.Silo(**kw, tol="discretisation")  # type: ignore[arg-type]
        indptr, indices, data, rhs = silo.matrix()
        A = sp.csc_matrix((data, indices, indptr), shape=(n * n, n * n)).tocsr()
        # the factor from face fluxes of the raw solution to sfr's normalised face_uy
        x_conv = conv.rho.ravel() / conv.scale
        f_conv = _face_fluxes(A, x_conv, n)
        c = float((f_conv * conv.face_uy[1:-1]).sum() / (f_conv * f_conv).sum())
        misfit = float(np.abs(c * f_conv - conv.face_uy[1:-1]).max() / np.abs(conv.face_uy).max())
        assert misfit < 1e-9, misfit

        def amg_error(x: np.ndarray) -> float:
            fy = np.zeros_like(conv.face_uy)
            fy[1:-1] = c * _face_fluxes(A, x, n)
            fy[0] = conv.face_uy[0]  # the floor (not on the error's lines)
            return _face_error(conv.x, conv.cell, fy)

        fmg = silo.solve()
        e_sfr = _face_error(fmg.x, fmg.cell, fmg.face_uy)
        band = max(abs(e_sfr - e_conv), 1e-3 * e_conv)
        # the loosest tolerance of the ladder that reaches the target
        ml = pyamg.ruge_stuben_solver(A)
        chosen = None
        for tol in 10.0 ** -np.arange(2.0, 10.01, 0.5):
            it: list[float] = []
            xa = ml.solve(rhs, tol=tol, maxiter=500, residuals=it)
            e = amg_error(xa)
            if abs(e - e_conv) <= band:
                chosen = (tol, e, len(it) - 1)
                break
        assert chosen is not None, "PyAMG did not reach sfr's error by 1e-10"
        tol, e_amg, iters = chosen
        t_sfr, t_setup, t_solve = [], [], []
        for _ in range(repeats):
            r = silo.solve()
            t_sfr.append(r.timings["factor"] + r.timings["solve"])
            t0 = time.perf_counter()
            ml = pyamg.ruge_stuben_solver(A)
            t1 = time.perf_counter()
            ml.solve(rhs, tol=tol, maxiter=500)
            t2 = time.perf_counter()
            t_setup.append(t1 - t0)
            t_solve.append(t2 - t1)
        ts, ta = min(t_sfr), min(a + b for a, b in zip(t_setup, t_solve))
        print(f"{n * n:>9} {e_conv:>10.4e} {e_sfr:>10.4e} {fmg.work_units:>5.1f} {ts:>7.3f} | {tol:>8.1e} {e_amg:>10.4e} "
              f"{iters:>6d} {min(t_setup):>8.3f} {min(t_solve):>8.3f} {ta:>7.3f} | {ta / ts:>6.1f}x", flush=True)


if __name__ == "__main__":
    argv = sys.argv[1:]
    tsizes: list[int] = []
    if "--transient" in argv:
        i = argv.index("--transient")
        tsizes = [int(a) for a in argv[i + 1:]] or [512, 1024]
        argv = argv[:i]
    esizes: list[int] = []
    if "--equal-accuracy" in argv:
        i = argv.index("--equal-accuracy")
        esizes = [int(a) for a in argv[i + 1:]] or [1024]
        argv = argv[:i]
    args = [int(a) for a in argv] or ([] if tsizes or esizes else [256, 512, 1024])
    if args:
        main(args)
    if tsizes:
        transient(tsizes)
    if esizes:
        equal_accuracy(esizes)
