"""Fit the SFR and the Kinematic Model to the LAMMPS silo (``silo_dem.nc``), in one command.

Usage::

    python examples/dem_silo/fit_dem.py [--data silo_dem.nc] [--figure fit_dem.png] [--json fit_dem.json]

What it does, all with the package's own tools (``sfr.FieldData``, ``sfr.fit``):

1. loads the binned DEM field (1 d bins, block standard errors, the measured discharge) with the
   floor grains' tops as the model's floor (the raw bins, not mirror-averaged: a symmetrised
   field counts every bin twice, see ``FieldData.symmetrised``);
2. (a) fits ``L_s`` of the SFR silo to the second moment ``σ²(z)`` of the downward-speed profile
   of 2 d bands over z = 10–40 d;
3. (b) fits ``L_s`` to the whole field (both velocity components of every valid bin between
   z = 5 d and 10 d below the free surface), the amplitude fixed by the measured discharge;
4. (c) fits the Kinematic Model (``b`` and its virtual origin ``z0``) to the same field;
5. reports the χ² of each, the heights where the SFR's σ²(z) misses the data by more than
   three standard errors, the two profile widths (Gaussian fit and second moment) at a few
   heights, and the centreline decay exponent, and draws the comparison.

It reports what it measures; nothing is tuned. The smooth-walled SFR silo is the model: the DEM
walls are frictional (the rough silo needs φ_w < φ, and the DEM's internal friction angle is not
known a priori), so wall effects near the walls are part of what the fit cannot explain.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import sys
from pathlib import Path
from typing import Any

import numpy as np

import sfr

HERE = Path(__file__).resolve().parent
CELL = 0.5
#: the field fits use the bins from this height up (d above the floor): below it the grains
#: leave the orifice in free fall, which neither model describes; stated, not tuned
Z_MIN = 5.0


def load(path: Path) -> tuple[sfr.FieldData, dict[str, Any]]:
    """The DEM field in model units (floor at the floor grains' tops)."""
    ds = sfr.io.load_netcdf(path)
    a = ds.attrs
    floor = float(a["floor_top"])
    # the velocity flux through a section (sum of -v dx: the bulk flux, the grain-area discharge over
    # the solid fraction) is what a continuum velocity integrates to, so it scales the model
    data = sfr.FieldData.from_dataset(ds, u="u", v="v", stderr_u="u_err", stderr_v="v_err", mask="valid",
                                      origin=(0.0, floor), discharge=float(a["discharge_bulk"]),
                                      label=f"LAMMPS, {int(a['grains'])} disks")
    meta = {k: (v.item() if isinstance(v, np.generic) else v) for k, v in a.items()
            if isinstance(v, (int, float, str, np.generic))}
    meta["fill_height_above_floor"] = float(a["fill_height"])  # measured above floor_top
    return data, meta


def tail(p: sfr.ProfileData, k: float) -> float | None:
    """``v(k σ)/A``, or ``None`` where ``k σ`` lies beyond the walls (the profile has no tail there)."""
    try:
        return p.tail_weight(k)
    except ValueError:
        return None


def within(data: sfr.FieldData, z_lo: float, z_hi: float) -> sfr.FieldData:
    """The field with only the valid bins whose centres lie in ``[z_lo, z_hi]``."""
    rows = (data.y >= z_lo) & (data.y <= z_hi)
    return dataclasses.replace(data, mask=data.mask & rows[:, None])


def run(path: Path, figure: Path | None, progress: bool = False) -> dict[str, Any]:
    data, meta = load(path)
    width, orifice = float(meta["width"]), float(meta["orifice"])
    fill = meta["fill_height_above_floor"]
    height = float(math.floor(fill))  # whole d: grid sizes that halve (multigrid)
    silo = sfr.Silo(width=width, height=height, orifice=orifice, cell=CELL, spot_size=2.0)
    out: dict[str, Any] = {"data": {"file": path.name, "discharge": meta["discharge_bulk"],
                                    "discharge_err": meta.get("discharge_bulk_err"), "width": width, "orifice": orifice,
                                    "fill_height": fill, "valid_bins": int(data.mask.sum())},
                           "model": {"preset": "silo", "width": width, "height": height, "orifice": orifice,
                                     "cell": CELL}}

    # (a) sigma^2(z) of 2 d bands, z = 10-40 d
    ye = data.y_edges
    bands = [float(e) for e in ye[(ye >= 10.0 - 1e-9) & (ye <= 40.0 + 1e-9)][::2]]  # 2 d bands on the data's edges
    fa = sfr.fit(silo, data, free={"spot_size": (0.3, 30.0)}, target=sfr.Target.VARIANCE, bands=bands,
                 progress=progress)
    r = fa.residuals
    heights = [b.height for b in fa.bands]
    out["a_variance"] = {**fa.summary(), "bands": bands,
                         "sigma2_data": fa.observed.tolist(), "sigma2_fit": fa.fitted_values.tolist(),
                         "sigma2_stderr": None if fa.observed_stderr is None else fa.observed_stderr.tolist(),
                         "fails_at": [h for h, x in zip(heights, r) if abs(x) > 3.0]}
    # the local growth rate of the data's sigma^2 against the fitted SFR's, over 6 d windows
    # (weighted straight-line fits; np.polyfit's w multiplies the residuals, so w = 1/stderr)
    h_all = np.array(heights)
    e_all = fa.observed_stderr if fa.observed_stderr is not None else np.ones(len(heights))
    slope = []
    for lo in np.arange(10.0, 35.0, 2.0):
        sel = (h_all >= lo) & (h_all <= lo + 6.0)
        if sel.sum() >= 3:
            coef, cov = np.polyfit(h_all[sel], fa.observed[sel], 1, w=1.0 / e_all[sel], cov="unscaled")
            fit_slope = np.polyfit(h_all[sel], fa.fitted_values[sel], 1)[0]
            slope.append({"z": float(lo + 3.0), "data": float(coef[0]), "stderr": float(math.sqrt(cov[0, 0])),
                          "sfr": float(fit_slope)})
    out["a_variance"]["local_slope"] = slope

    # (b) the whole field, amplitude from the discharge
    field = within(data, Z_MIN, fill - 10.0)
    fb = sfr.fit(silo, field, free={"spot_size": (0.3, 30.0)}, progress=progress)
    out["b_field"] = fb.summary()
    fb2 = sfr.fit(silo, field, free={"spot_size": (0.3, 30.0)}, amplitude=sfr.Amplitude.FREE, progress=progress)
    out["b_field_free_amplitude"] = fb2.summary()
    # the SFR with a placement z0 of its floor too, as the Kinematic Model has its virtual origin
    fb3 = sfr.fit(silo, field, free={"spot_size": (0.3, 30.0), "z0": (-20.0, Z_MIN - 1.0)}, progress=progress)
    out["b_field_with_z0"] = fb3.summary()

    # (c) the Kinematic Model with a virtual origin, the same bins and amplitude rule
    km = sfr.KinematicModel(width=width, height=height + 20.0, orifice=orifice, cell=CELL, b=1.0)
    fc = sfr.fit(km, field, free={"b": (0.05, 20.0), "z0": (-40.0, Z_MIN - 1.0)}, start={"z0": 0.0}, progress=progress)
    out["c_kinematic"] = fc.summary()

    # metrics of the data and the fitted SFR at a few heights
    rows = []
    pred = fb.sampled
    for z in (10.0, 20.0, 30.0, 40.0):
        k = int(np.argmin(np.abs(ye - (z - 1.0))))
        if ye[k] + 2.0 > fill - 10.0 or k + 2 >= len(ye):
            continue
        pd, pp = data.band(ye[k], ye[k + 2]), pred.band(ye[k], ye[k + 2])
        s2, s2e = pd.moment_variance()
        g = pd.gaussian_fit()
        rows.append({"z": z, "moment_variance": s2, "moment_variance_stderr": s2e, "gaussian_sigma2": g[2] ** 2,
                     "sfr_moment_variance": pp.moment_variance()[0], "sfr_gaussian_sigma2": pp.gaussian_fit()[2] ** 2,
                     "tail_2sigma": tail(pd, 2.0), "tail_3sigma": tail(pd, 3.0)})
    out["widths"] = rows
    y, A, eA = data.centreline()
    ok = (y >= 10.0) & (y <= min(40.0, fill - 10.0)) & (A > 0)
    alpha, alpha_e = sfr.data.decay_exponent(y[ok], A[ok], y_min=10.0, y_max=min(40.0, fill - 10.0),
                                             stderr=None if eA is None else eA[ok])
    yf, Af, _ = pred.centreline()
    okf = (yf >= 10.0) & (yf <= min(40.0, fill - 10.0)) & (Af > 0)
    alpha_f, _ = sfr.data.decay_exponent(yf[okf], fb.amplitude * Af[okf], y_min=10.0, y_max=min(40.0, fill - 10.0))
    out["centreline_exponent"] = {"data": alpha, "data_stderr": alpha_e, "sfr_fit": alpha_f,
                                  "z_range": [10.0, min(40.0, fill - 10.0)]}
    if figure is not None:
        import matplotlib

        matplotlib.use("Agg")
        fig = fb.plot(others=[fc], heights=[10.0, 20.0, 35.0])
        fig.savefig(figure, dpi=160)
        out["figure"] = str(figure)
    return out


def report(out: dict[str, Any]) -> str:
    a, b, b2, c = out["a_variance"], out["b_field"], out["b_field_free_amplitude"], out["c_kinematic"]
    b3 = out["b_field_with_z0"]

    def est(s: dict[str, Any], n: str) -> str:  # the error inflated by sqrt(chi2/dof) when the fit is poor
        return f"{s['estimate'][n]:.4g} ± {s['stderr_scaled'][n]:.2g}"

    d = out["data"]
    lines = [
        f"DEM silo: W = {d['width']:g} d, orifice {d['orifice']:g} d, fill {d['fill_height']:.1f} d, "
        f"discharge {d['discharge']:.4g} ± {d['discharge_err'] or float('nan'):.2g} d^2 sqrt(g d), "
        f"{d['valid_bins']} valid bins",
        "| fit | parameters (± stderr x sqrt(max(1, chi2/dof))) | chi2 / dof |",
        "|---|---|---|",
        f"| (a) SFR, sigma^2(z), z = 10-40 d | L_s = {est(a, 'spot_size')} d | {a['chi2']:.4g} / {a['dof']} "
        f"= {a['reduced_chi2']:.3g} |",
        f"| (b) SFR, whole field, amplitude from Q | L_s = {est(b, 'spot_size')} d (amplitude {b['amplitude']:.4g}) | "
        f"{b['chi2']:.4g} / {b['dof']} = {b['reduced_chi2']:.3g} |",
        f"| (b') SFR, whole field, amplitude fitted | L_s = {est(b2, 'spot_size')} d (amplitude {b2['amplitude']:.4g}) | "
        f"{b2['chi2']:.4g} / {b2['dof']} = {b2['reduced_chi2']:.3g} |",
        f"| (b'') SFR, whole field, amplitude from Q, floor placement z0 | L_s = {est(b3, 'spot_size')} d, "
        f"z0 = {est(b3, 'z0')} d | {b3['chi2']:.4g} / {b3['dof']} = {b3['reduced_chi2']:.3g} |",
        f"| (c) Kinematic Model, whole field | b = {est(c, 'b')} d, z0 = {est(c, 'z0')} d | "
        f"{c['chi2']:.4g} / {c['dof']} = {c['reduced_chi2']:.3g} |",
        f"sigma^2(z) of the SFR (a) misses the data by > 3 stderr at z = {a['fails_at'] or 'none'} d",
        "local growth d sigma^2/dz (6 d windows): " + "; ".join(
            f"z={s['z']:.0f}: data {s['data']:.3g}±{s['stderr']:.2g}, SFR {s['sfr']:.3g}" for s in a["local_slope"]),
        "widths (d^2) at z: " + "; ".join(
            f"{w['z']:.0f}: moment {w['moment_variance']:.3g}, Gaussian {w['gaussian_sigma2']:.3g} "
            f"(SFR {w['sfr_moment_variance']:.3g}, {w['sfr_gaussian_sigma2']:.3g}); tails v(2s)/A {_g(w['tail_2sigma'])}, "
            f"v(3s)/A {_g(w['tail_3sigma'])}" for w in out["widths"]),
        f"centreline A(z) ~ z^alpha over z = {out['centreline_exponent']['z_range']}: data alpha = "
        f"{out['centreline_exponent']['data']:.3f} ± {out['centreline_exponent']['data_stderr']:.2g}, "
        f"SFR fit {out['centreline_exponent']['sfr_fit']:.3f}",
    ]
    return "\n".join(lines)


def _g(v: float | None) -> str:
    return "beyond the walls" if v is None else f"{v:.3g}"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--data", type=Path, default=HERE / "silo_dem.nc")
    ap.add_argument("--figure", type=Path, default=None, help="figure path (e.g. fit_dem.png)")
    ap.add_argument("--json", type=Path, default=None, help="write every number as JSON here")
    args = ap.parse_args(argv)
    out = run(args.data, args.figure, progress=sys.stderr.isatty())
    print(report(out))
    if args.json is not None:
        args.json.write_text(json.dumps(out, indent=2, default=float))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
