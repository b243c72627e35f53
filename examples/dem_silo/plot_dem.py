"""Figure of the binned DEM silo (``silo_dem.nc``): the downward speed, horizontal profiles of it
at a few heights (with the block standard errors), and the steadiness of the run (discharge
and fill height per block).

Usage::

    python plot_dem.py silo_dem.nc dem_field.png
"""

from __future__ import annotations

import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import xarray as xr  # noqa: E402

HEIGHTS = (5.0, 10.0, 20.0, 30.0, 40.0)


def main(nc_path: str, png_path: str) -> None:
    ds = xr.open_dataset(nc_path)
    valid = ds["valid"].values.astype(bool)
    down = np.where(valid, -ds["v"].values, np.nan)
    x_e, y_e = ds["x_edges"].values, ds["y_edges"].values
    top = float(y_e[-1])

    fig, axes = plt.subplots(1, 3, figsize=(15, 5.2), gridspec_kw={"width_ratios": [1.0, 1.25, 1.0]})
    ax = axes[0]
    vmax = float(np.nanpercentile(down, 99.5))
    im = ax.pcolormesh(x_e, y_e, down, cmap="viridis", vmin=0.0, vmax=vmax, shading="flat")
    ax.set_ylim(0.0, top)
    ax.set_aspect("equal")
    ax.axhline(ds.attrs["floor_top"], color="w", lw=0.8)
    for h in HEIGHTS:
        ax.axhline(h, color="w", lw=0.5, ls=":")
    ax.set_xlabel("x / d")
    ax.set_ylabel("y / d (above the floor disks' centres)")
    ax.set_title("downward speed -v / sqrt(g d)")
    fig.colorbar(im, ax=ax, shrink=0.8)

    ax = axes[1]
    x = ds["x"].values
    for h in HEIGHTS:
        row = ds.sel(y=h, method="nearest")
        ok = row["valid"].values.astype(bool)
        ax.errorbar(
            x[ok], -row["v"].values[ok], yerr=2 * row["v_err"].values[ok], fmt="o-", ms=2.5, lw=0.8,
            capsize=1.5, label=f"y = {float(row['y']):g} d",
        )
    ax.set_xlabel("x / d")
    ax.set_ylabel("-v / sqrt(g d)")
    ax.set_yscale("log")
    ax.set_ylim(1e-3, None)
    ax.set_title("horizontal profiles (error bars: 2 standard errors)")
    ax.legend(fontsize=8)

    ax = axes[2]
    t_mid = 0.5 * (ds["block_start"].values + ds["block_end"].values)
    ts, area = ds["t_discharge"].values, ds["discharged_area"].values
    win = 5  # running rate over 5 units of time (rows are one unit apart)
    if ts.size > win:
        ax.plot(0.5 * (ts[win:] + ts[:-win]), (area[win:] - area[:-win]) / (ts[win:] - ts[:-win]), color="C0", lw=0.7,
                alpha=0.5, label="over 5 time units")
    ax.axvline(float(ds["block_start"].values[0]), color="k", lw=0.6, ls=":")
    ax.errorbar(t_mid, ds["discharge_block"].values, fmt="o-", color="C0", label="per block")
    ax.legend(fontsize=8, loc="lower left")
    q, dq = ds.attrs["discharge"], ds.attrs["discharge_err"]
    ax.axhspan(q - dq, q + dq, color="C0", alpha=0.2)
    ax.set_xlabel("time since opening / sqrt(d/g)")
    ax.set_ylabel("discharge / (d^2 sqrt(g d))", color="C0")
    ax2 = ax.twinx()
    ax2.plot(t_mid, ds["fill_height_block"].values, "s-", color="C3", label="fill height (median of columns)")
    ax2.plot(t_mid, ds["fill_height_centre_block"].values, "^--", color="C1", label="fill height (|x| < 5)")
    ax2.set_ylabel("fill height above the floor / d", color="C3")
    both = np.concatenate([ds["fill_height_block"].values, ds["fill_height_centre_block"].values])
    ax2.set_ylim(float(both.min()) - 3.0, float(both.max()) + 3.0)
    ax2.legend(fontsize=8, loc="lower right")
    ax.set_title(f"steadiness: Q = {q:.2f} +- {dq:.2f}")
    fig.suptitle(
        f"LAMMPS quasi-2D silo: {ds.attrs['grains']} disks, width {ds.attrs['width']:g} d, orifice {ds.attrs['orifice']:g} d, "
        f"mu = {ds.attrs['friction']:g}, {ds.attrs['blocks']} blocks over t = {ds.attrs['steady_window'][0]:g}-{ds.attrs['steady_window'][1]:g}"
    )
    fig.tight_layout()
    fig.savefig(png_path, dpi=110)


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit("usage: python plot_dem.py silo_dem.nc dem_field.png")
    main(sys.argv[1], sys.argv[2])
