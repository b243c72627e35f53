"""Bin the LAMMPS silo run (``in.silo``) into ``silo_dem.nc``: a CF-1.8 NetCDF of the
steady velocity field on 1 d x 1 d bins, with block standard errors.

Usage::

    python bin_to_netcdf.py OUTDIR silo_dem.nc

``OUTDIR`` holds what ``in.silo`` wrote: ``log.lammps`` (the parameters are read back from its
echoed, substituted commands, so the file records what actually ran), ``field.txt`` (fix
ave/chunk: one average per block), ``discharge.txt`` and ``discharge_transient.txt`` (fix
ave/time: cumulative grains and grain area through the orifice since it opened, every unit of
time). Needs numpy and xarray (netCDF4 or h5netcdf for the compressed write) only.

Conventions of the output: ``x`` is measured from the silo's centre line, ``y`` is the height
above the floor disks' centres (their tops are at ``floor_top`` = 0.5 d), y up; velocities are
in units of sqrt(g d), lengths in d (the attribute ``units`` "d" means grain diameters here).
"""

from __future__ import annotations

import math
import re
import sys
import warnings
from pathlib import Path
from typing import Any

import numpy as np
import xarray as xr

#: a bin belongs to the material when the mean number of grain centres in it per snapshot is
#: at least this (the bulk has ~1.0 per 1 d x 1 d bin at solid fraction ~0.8)
MIN_GRAINS_PER_SNAPSHOT = 0.3
#: solid fraction marking the free surface of a column (half the bulk value ~0.8)
SURFACE_SOLID_FRACTION = 0.4
#: rows (y, d) over which the section flux sum(-v dx) is averaged for discharge_bulk
SECTION_ROWS = (10.0, 40.0)
#: bins closer than this below the free surface are not valid (the re-inserted grains land there)
SURFACE_LAYER = 3.0


def _commands(log: str) -> list[list[str]]:
    """Echoed commands of a LAMMPS log with every variable substituted (lines without '$')."""
    out = []
    for line in log.splitlines():
        line = line.split("#", 1)[0].strip()
        if not line or "$" in line:
            continue
        out.append(line.split())
    return out


def read_parameters(log_path: Path) -> dict[str, Any]:
    """The run's parameters, from the substituted commands echoed in ``log.lammps``."""
    log = log_path.read_text()
    cmds = _commands(log)
    p: dict[str, Any] = {}
    version = re.search(r"^LAMMPS \((.*)\)", log, re.M)
    p["version"] = version.group(1) if version else "unknown"
    runs: list[int] = []
    for c in cmds:
        if c[:3] == ["region", "box", "block"]:
            p["xlo"], p["xhi"] = float(c[3]), float(c[4])
        elif c[:3] == ["variable", "XEDGE", "equal"]:
            num, den = c[3].split("/")
            p["orifice"] = 2.0 * float(num) / float(den)
        elif c[:3] == ["region", "floorL", "block"]:
            p["yf"] = 0.5 * (float(c[5]) + float(c[6]))
        elif c[:3] == ["variable", "drand", "atom"]:
            lo, hi, seed = re.match(r"random\(([^,]+),([^,]+),([^)]+)\)", c[3]).groups()  # type: ignore[union-attr]
            p["dmin"], p["dmax"], p["seed"] = float(lo), float(hi), int(seed)
        elif c[:2] == ["pair_style", "gran/hooke/history"]:
            p["kn"], p["kt"], p["gamma_n"], p["gamma_t"], p["friction"] = map(float, c[2:7])
        elif c[:4] == ["fix", "walls", "mobile", "wall/gran"]:
            p["wall_friction"] = float(c[9])
        elif c[0] == "timestep":
            p["dt"] = float(c[1])
        elif c[0] == "run":
            runs.append(int(c[1]))
        elif c[:4] == ["fix", "field", "mobile", "ave/chunk"]:
            p["nevery"], p["nrepeat"], p["nfreq"] = int(c[4]), int(c[5]), int(c[6])
        elif c[:2] == ["SILO:", "grains"]:
            p["grains"] = int(c[2])
        elif c[:3] == ["SILO:", "settled", "top"]:
            p["box_top"] = float(c[3])
        elif c[:2] == ["SILO:", "kn"]:
            p["rho"] = float(c[c.index("rho") + 1])
    if len(runs) != 3:
        raise ValueError(f"{log_path}: expected 3 runs (settle, transient, steady), found {runs}")
    p["n_settle"], p["n_trans"], p["n_prod"] = runs
    missing = {"xlo", "orifice", "yf", "dmin", "kn", "wall_friction", "dt", "nfreq", "grains", "box_top"} - set(p)
    if missing:
        raise ValueError(f"{log_path}: parameters not found in the log: {sorted(missing)}")
    return p


def restitution(kn: float, gamma_n: float, m_eff: float) -> float:
    """Restitution of a Hookean contact with damping force m_eff*gamma_n*v_n."""
    omega0 = math.sqrt(kn / m_eff)
    zeta = gamma_n / (2.0 * omega0)
    return math.exp(-math.pi * zeta / math.sqrt(1.0 - zeta * zeta))


def read_blocks(path: Path) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """fix ave/chunk output: (steps, x centres, y centres, values[block, chunk, column])."""
    steps, blocks = [], []
    lines = path.read_text().splitlines()
    i = 0
    coords = None
    while i < len(lines):
        line = lines[i]
        if line.startswith("#") or not line.strip():
            i += 1
            continue
        step, nchunk, _total = (int(t) for t in line.split())
        rows = np.loadtxt(lines[i + 1 : i + 1 + nchunk], ndmin=2)
        if rows.shape[0] != nchunk:
            break  # a block cut short (the run was stopped while writing): ignore it
        if coords is None:
            coords = rows[:, 1:3]
        steps.append(step)
        blocks.append(rows[:, 3:])
        i += 1 + nchunk
    if coords is None:
        raise ValueError(f"{path}: no complete block")
    return np.array(steps), coords[:, 0], coords[:, 1], np.array(blocks)


def read_discharge(path: Path) -> np.ndarray:
    """fix ave/time output: rows of (step, grains through the orifice, their area)."""
    return np.loadtxt(path, comments="#", ndmin=2)


def main(outdir: str, nc_path: str) -> None:
    out = Path(outdir)
    p = read_parameters(out / "log.lammps")
    steps, xc, yc, vals = read_blocks(out / "field.txt")
    nblk = len(steps)
    if nblk < 2:
        raise ValueError(f"{out}/field.txt: {nblk} complete block(s); need at least 2 for errors")
    dt = p["dt"]
    # chunk order of bin/2d: y runs fastest
    xs, ys = np.unique(xc), np.unique(yc)
    nx, ny = len(xs), len(ys)
    if nx * ny != len(xc):
        raise ValueError("bins do not form a grid")
    cube = vals.reshape(nblk, nx, ny, -1).transpose(0, 2, 1, 3)  # (block, y, x, column)
    ncount, vx, vy, area, vx2, vy2, _vxy = (cube[..., k] for k in range(7))
    # keep the silo above the floor: bins whose lower edge is at or above the floor disks' tops
    y_rel = ys - p["yf"]  # height above the floor disks' centres
    keep = (y_rel - 0.5 >= 0.5 - 1e-9) & (ys + 0.5 <= p["box_top"] + 0.5)
    y_rel = y_rel[keep]
    ncount, vx, vy, area, vx2, vy2 = (a[:, keep, :] for a in (ncount, vx, vy, area, vx2, vy2))
    nrep = p["nrepeat"]
    w = ncount * nrep  # grain samples per bin per block
    wsum = w.sum(axis=0)
    with np.errstate(invalid="ignore", divide="ignore"), warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)  # bins with < 2 blocks of data: NaN
        u = (w * vx).sum(0) / wsum
        v = (w * vy).sum(0) / wsum
        u_fl = np.sqrt(np.maximum((w * vx2).sum(0) / wsum - u**2, 0.0))
        v_fl = np.sqrt(np.maximum((w * vy2).sum(0) / wsum - v**2, 0.0))
        have = ncount > 0
        nb = have.sum(0)
        vx_b = np.where(have, vx, np.nan)
        vy_b = np.where(have, vy, np.nan)
        u_err = np.nanstd(vx_b, axis=0, ddof=1) / np.sqrt(nb)
        v_err = np.nanstd(vy_b, axis=0, ddof=1) / np.sqrt(nb)
    u_err[nb < 2] = np.nan
    v_err[nb < 2] = np.nan
    bin_area = 1.0 * 1.0
    phi_blocks = ncount * area / bin_area  # (block, y, x)
    phi = phi_blocks.mean(0)
    count = np.rint(wsum).astype(np.int64)

    # free surface per column and block: where the solid fraction falls through
    # SURFACE_SOLID_FRACTION above the highest bin at or over it, interpolated linearly between
    # the bin centres (the grains raining onto the surface are far more dilute)
    def surface(ph: np.ndarray) -> np.ndarray:
        c = SURFACE_SOLID_FRACTION
        dense = ph >= c
        top = ny_kept - 1 - np.argmax(dense[::-1], axis=0)
        cols = np.arange(ph.shape[1])
        above = np.minimum(top + 1, ny_kept - 1)
        f_top, f_above = ph[top, cols], ph[above, cols]
        frac = np.where(above > top, (f_top - c) / np.maximum(f_top - f_above, 1e-12), 0.5)
        return np.where(dense.any(axis=0), y_rel[top] + np.clip(frac, 0.0, 1.0), y_rel[0] - 0.5)

    ny_kept = len(y_rel)
    surf_blocks = np.array([surface(phi_blocks[b]) for b in range(nblk)])  # (block, x)
    # median over the columns: the dense stream of re-inserted grains raining onto the middle
    # of the surface would lift a mean
    fill_blocks = np.median(surf_blocks, axis=1)
    centre = np.abs(xs - 0.5 * (p["xlo"] + p["xhi"])) < 5.0
    fill_centre_blocks = np.median(surf_blocks[:, centre], axis=1)
    # a column's surface, never above the median surface (that cuts off the raining stream)
    surf = np.minimum(surface(phi), np.median(surface(phi)))
    floor_top = 0.5
    fill_height = float(fill_blocks.mean()) - floor_top

    per_snapshot = wsum / (nblk * nrep)
    valid = (
        (per_snapshot >= MIN_GRAINS_PER_SNAPSHOT)
        & (nb == nblk)
        & (y_rel[:, None] + 0.5 <= surf[None, :] - SURFACE_LAYER)
        & np.isfinite(u_err) & np.isfinite(v_err) & (u_err > 0) & (v_err > 0)
    )

    # discharge per block from the cumulative counters (rows every unit of time)
    dis = read_discharge(out / "discharge.txt")
    # fix ave/chunk writes on multiples of Nfreq once a whole block of samples is in, so the
    # first block ends at the first multiple of Nfreq at least Nfreq after the window opened:
    # block b covers (steps[b] - Nfreq, steps[b]]
    if np.any(np.diff(steps) != p["nfreq"]) or steps[0] - p["nfreq"] < p["n_trans"]:
        raise ValueError(f"{out}/field.txt: blocks ending at steps {steps.tolist()} are not contiguous blocks of {p['nfreq']}")
    edges = np.concatenate([[steps[0] - p["nfreq"]], steps])
    step_to_row = {int(s): k for k, s in enumerate(dis[:, 0])}
    cum = np.array([dis[step_to_row[int(s)], 1:3] for s in edges])  # (nblk+1, 2)
    tblock = p["nfreq"] * dt
    rate_blocks = np.diff(cum, axis=0) / tblock  # grains/time, area/time
    q = rate_blocks.mean(0)
    q_err = rate_blocks.std(0, ddof=1) / np.sqrt(nblk)

    # bulk (velocity) flux through horizontal sections, sum over x of -v dx, mean over the rows
    # SECTION_ROWS; per block for its standard error. A continuum velocity field normalised by a
    # flux wants this one (= discharge / solid fraction), not the grain-area discharge.
    rows = (y_rel >= SECTION_ROWS[0]) & (y_rel <= SECTION_ROWS[1])
    sec_blocks = np.array([np.nansum(np.where(ncount[b] > 0, -vy[b], 0.0)[rows], axis=1).mean() for b in range(nblk)])
    q_bulk = float(np.nansum(np.nan_to_num(-v)[rows], axis=1).mean())
    q_bulk_err = float(sec_blocks.std(ddof=1) / np.sqrt(nblk))

    # the whole record since opening (transient + steady), one row per unit of time
    series = np.concatenate([read_discharge(out / "discharge_transient.txt"), dis])
    _, first = np.unique(series[:, 0], return_index=True)
    series = series[first]

    x = xs - 0.5 * (p["xlo"] + p["xhi"])
    x_edges = np.concatenate([x - 0.5, [x[-1] + 0.5]])
    y_edges = np.concatenate([y_rel - 0.5, [y_rel[-1] + 0.5]])
    t_start = float(edges[0] * dt)
    t_end = float(edges[-1] * dt)
    m_mean = 0.5
    e_mean = restitution(p["kn"], p["gamma_n"], m_mean)
    rho = p.get("rho", 4.0 / (math.pi * (p["dmax"] ** 3 - p["dmin"] ** 3) / (3 * (p["dmax"] - p["dmin"]))))
    mass = lambda dd: rho * math.pi * dd * dd / 4.0  # noqa: E731
    m_small = mass(p["dmin"]) / 2.0
    m_big = mass(p["dmax"]) / 2.0
    e_lo, e_hi = sorted((restitution(p["kn"], p["gamma_n"], m_small), restitution(p["kn"], p["gamma_n"], m_big)))
    tc = math.pi / math.sqrt(p["kn"] / m_mean - (p["gamma_n"] / 2.0) ** 2)
    tc_small = math.pi / math.sqrt(p["kn"] / m_small - (p["gamma_n"] / 2.0) ** 2)

    def var(data: np.ndarray, units: str, long_name: str, **extra: Any) -> tuple[tuple[str, str], np.ndarray, dict[str, Any]]:
        return (("y", "x"), data, {"units": units, "long_name": long_name, **extra})

    ds = xr.Dataset(
        {
            "u": var(u, "1", "mean x velocity of the grains, in units of sqrt(g d)"),
            "v": var(v, "1", "mean y velocity of the grains (y up), in units of sqrt(g d)"),
            "u_err": var(u_err, "1", "standard error of u from the spread of the block means, in units of sqrt(g d)"),
            "v_err": var(v_err, "1", "standard error of v from the spread of the block means, in units of sqrt(g d)"),
            "u_fluct": var(u_fl, "1", "rms fluctuation of the grains' x velocity about u in the bin, in units of sqrt(g d)"),
            "v_fluct": var(v_fl, "1", "rms fluctuation of the grains' y velocity about v in the bin, in units of sqrt(g d)"),
            "count": var(count, "1", "number of grain samples in the bin over the steady window (grain centres in the bin, summed over snapshots)"),
            "solid_fraction": var(phi, "1", "solid (area) fraction: grain area with its centre in the bin per bin area, mean over snapshots"),
            "valid": var(
                valid.astype(np.int8),
                "1",
                "1 where the bin is inside the material with enough samples",
                flag_values=np.array([0, 1], dtype=np.int8),
                flag_meanings="outside_or_too_few_samples valid",
                rule=(
                    f"mean grain centres per snapshot >= {MIN_GRAINS_PER_SNAPSHOT}, samples in every block, "
                    f"top edge at least {SURFACE_LAYER} d below the column's free surface "
                    f"(where solid_fraction falls through {SURFACE_SOLID_FRACTION} above the highest bin at or over it, capped at the median over the columns, which cuts off the stream of re-inserted grains)"
                ),
            ),
            "fill_height_block": (
                ("block",),
                fill_blocks - floor_top,
                {"units": "d", "long_name": "fill height above the floor disks' tops per block, median over the columns (grain diameters)"},
            ),
            "fill_height_centre_block": (
                ("block",),
                fill_centre_blocks - floor_top,
                {"units": "d", "long_name": "fill height above the floor disks' tops per block, median over the columns |x| < 5 d (grain diameters)"},
            ),
            "discharge_block": (
                ("block",),
                rate_blocks[:, 1],
                {"units": "1", "long_name": "grain area through the orifice per unit time per block, in units of d^2 sqrt(g d)"},
            ),
            "discharge_grains_block": (
                ("block",),
                rate_blocks[:, 0],
                {"units": "1", "long_name": "grains through the orifice per unit time per block, in units of sqrt(g/d)"},
            ),
            "discharged_grains": (
                ("t_discharge",),
                series[:, 1],
                {"units": "1", "long_name": "grains through the orifice since it opened (cumulative count)"},
            ),
            "discharged_area": (
                ("t_discharge",),
                series[:, 2],
                {"units": "1", "long_name": "grain area through the orifice since it opened (cumulative), in units of d^2"},
            ),
        },
        coords={
            "t_discharge": ("t_discharge", series[:, 0] * dt, {"units": "1", "long_name": "time since the orifice opened, in units of sqrt(d/g)"}),
            "x": ("x", x, {"units": "d", "long_name": "x position of the bin centres from the silo's centre line (grain diameters)", "axis": "X"}),
            "y": (
                "y",
                y_rel,
                {
                    "units": "d",
                    "long_name": "y position of the bin centres (up), height above the floor disks' centres (grain diameters)",
                    "axis": "Y",
                    "origin": "y = 0 at the centres of the floor disks; their tops (the floor) at y = floor_top = 0.5",
                },
            ),
            "x_edges": ("x_edges", x_edges, {"units": "d", "long_name": "x position of the bin edges (grain diameters)"}),
            "y_edges": ("y_edges", y_edges, {"units": "d", "long_name": "y position of the bin edges (grain diameters)"}),
            # the same edges under the package's names (sfr.data reads <x>_face / <y>_face)
            "x_face": ("x_face", x_edges, {"units": "d", "long_name": "x position of the vertical bin faces (= x_edges, grain diameters)"}),
            "y_face": ("y_face", y_edges, {"units": "d", "long_name": "y position of the horizontal bin faces (= y_edges, grain diameters)"}),
            "block": ("block", np.arange(nblk), {"units": "1", "long_name": "index of the averaging block"}),
            "block_start": ("block", edges[:-1] * dt, {"units": "1", "long_name": "start of the block, time since the orifice opened in units of sqrt(d/g)"}),
            "block_end": ("block", edges[1:] * dt, {"units": "1", "long_name": "end of the block, time since the orifice opened in units of sqrt(d/g)"}),
        },
        attrs={
            "Conventions": "CF-1.8",
            "title": "DEM reference run: quasi-2D flat-bottomed silo draining steadily, binned steady velocity field",
            "source": f"LAMMPS {p['version']} (Debian package lammps), examples/dem_silo/in.silo",
            "history": "bin_to_netcdf.py from LAMMPS fix ave/chunk blocks",
            "grains": int(p["grains"]),
            "width": float(p["xhi"] - p["xlo"]),
            "orifice": float(p["orifice"]),
            "floor_top": floor_top,
            "floor": "a row of touching frozen disks of diameter 1 d, centres at y = 0; the orifice is the gap between the edges of the two disks bounding it",
            "fill_height": fill_height,
            "fill_height_note": f"mean over blocks of the median over columns of the height where solid_fraction falls through {SURFACE_SOLID_FRACTION} above the highest bin at or over it (linear between bin centres), above floor_top",
            "friction": float(p["friction"]),
            "wall_friction": float(p["wall_friction"]),
            "walls": "flat frictional walls (fix wall/gran hooke/history, same kn, kt, damping as the grains) at x = +-width/2",
            "diameters": f"uniform in [{p['dmin']}, {p['dmax']}] d (mean d = 1); areal density {rho:.6g} so the mean grain mass is 1",
            "discharge": float(q[1]),
            "discharge_err": float(q_err[1]),
            "discharge_units": "grain area per unit time, d^2 sqrt(g d) (downward through the orifice)",
            "discharge_bulk": q_bulk,
            "discharge_bulk_err": q_bulk_err,
            "discharge_bulk_note": (
                f"bulk (velocity) flux through horizontal sections, sum over x of -v dx, mean over the rows "
                f"{SECTION_ROWS[0]:g} <= y <= {SECTION_ROWS[1]:g} d, d sqrt(g d); ~ discharge / solid fraction; "
                "the flux a continuum velocity field integrates to"
            ),
            "discharge_grains": float(q[0]),
            "discharge_grains_err": float(q_err[0]),
            "steady_window": np.array([t_start, t_end]),
            "steady_window_note": "time since the orifice opened, in units of sqrt(d/g)",
            "blocks": int(nblk),
            "block_length": float(tblock),
            "snapshots_per_block": int(nrep),
            "snapshot_interval": float(p["nevery"] * dt),
            "timestep": float(dt),
            "contact_time": float(tc),
            "contact_time_smallest_pair": float(tc_small),
            "kn": float(p["kn"]),
            "kt": float(p["kt"]),
            "gamma_n": float(p["gamma_n"]),
            "gamma_t": float(p["gamma_t"]),
            "restitution": float(e_mean),
            "restitution_range": np.array([e_lo, e_hi]),
            "restitution_note": "normal restitution of two mean grains (m_eff = 1/2); range over pairs of the smallest and of the largest grains",
            "contact_model": "Hookean with tangential history (pair_style gran/hooke/history), Coulomb friction, tangential damping gamma_t",
            "velocity_weighting": "grain-number weighted: mean over the grains whose centres are in the bin, over all snapshots",
            "reinsertion": "box periodic in y: grains leaving through the orifice fall below the floor and re-enter at the top, raining onto the free surface",
            "units_note": "lengths in mean grain diameters d (unit string 'd'), velocities in sqrt(g d), times in sqrt(d/g)",
        },
    )
    enc: dict[Any, dict[str, Any]] = {k: {"zlib": True, "complevel": 5} for k in ds.data_vars}
    for k in ("u", "v", "u_err", "v_err", "u_fluct", "v_fluct", "solid_fraction"):
        enc[k]["dtype"] = "float32"
        enc[k]["_FillValue"] = np.float32(np.nan)
    enc["count"]["dtype"] = "int32"
    ds.to_netcdf(nc_path, encoding=enc)
    print(
        f"{nc_path}: {ny} x {nx} bins kept {len(y_rel)} rows; {nblk} blocks of {tblock:g} over t = {t_start:g}-{t_end:g}; "
        f"discharge {q[1]:.4f} +- {q_err[1]:.4f} d^2 sqrt(gd) ({q[0]:.3f} +- {q_err[0]:.3f} grains/time); "
        f"bulk section flux {q_bulk:.4f} +- {q_bulk_err:.4f}; fill height {fill_height:.2f} (blocks {fill_blocks.min() - floor_top:.2f}-{fill_blocks.max() - floor_top:.2f}); "
        f"valid bins {int(valid.sum())}"
    )
    print("| block | t (since opening) | discharge (d^2 sqrt(gd)) | grains / time | fill height (median) | fill height (abs(x) < 5) |")
    print("| --- | --- | --- | --- | --- | --- |")
    for b in range(nblk):
        print(
            f"| {b} | {edges[b] * dt:g}-{edges[b + 1] * dt:g} | {rate_blocks[b, 1]:.3f} | {rate_blocks[b, 0]:.3f} | "
            f"{fill_blocks[b] - floor_top:.2f} | {fill_centre_blocks[b] - floor_top:.2f} |"
        )


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit("usage: python bin_to_netcdf.py OUTDIR silo_dem.nc")
    main(sys.argv[1], sys.argv[2])
