"""``sfr fit`` (issue 17): a fit to a NetCDF or CSV field from the command line."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

import sfr
from sfr.cli import main


def _data(tmp_path: Path) -> tuple[Path, Path]:
    truth = sfr.Silo(width=30, height=30, spot_size=2.5).solve()
    xe, ye = np.arange(-8.0, 8.5, 1.0), np.arange(4.0, 24.5, 1.0)
    z = np.zeros((len(ye) - 1, len(xe) - 1))
    grid = sfr.FieldData.from_arrays(xe[:-1] + 0.5, ye[:-1] + 0.5, z, z, x_edges=xe, y_edges=ye)
    s = sfr.data.sample(truth, grid, shift=(0.0, 2.0))
    err = 0.02 * np.hypot(s.u[0], s.u[1]) + 1e-4
    rng = np.random.default_rng(0)
    u = s.u + err * rng.standard_normal(s.u.shape)
    data = sfr.FieldData.from_arrays(grid.x, grid.y, u[0], u[1], stderr_u=err, stderr_v=err, x_edges=xe, y_edges=ye,
                                     discharge=4.0)
    nc = tmp_path / "field.nc"
    data.to_netcdf(nc)
    csv = tmp_path / "field.csv"
    X, Y = np.meshgrid(grid.x, grid.y)
    rows = np.column_stack([X.ravel(), Y.ravel(), u[0].ravel(), u[1].ravel(), err.ravel(), err.ravel()])
    np.savetxt(csv, rows, delimiter=",", header="x,y,vx,vy,ex,ey", comments="")
    return nc, csv


def test_sfr_fit_on_netcdf_and_csv(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    nc, csv = _data(tmp_path)
    base = ["--model", "silo", "--set", "width=30", "--set", "height=30", "--free", "spot_size=1.5:4",
            "--free", "z0=0:4", "--start", "z0=1"]
    assert main(["fit", str(nc), *base, "--json", "--figure", str(tmp_path / "fit.png"),
                 "--save", str(tmp_path / "fit.nc"), "--no-progress"]) == 0
    s = json.loads(capsys.readouterr().out)
    assert abs(s["estimate"]["spot_size"] - 2.5) < 3 * s["stderr"]["spot_size"]
    assert abs(s["estimate"]["z0"] - 2.0) < 3 * s["stderr"]["z0"]
    assert (tmp_path / "fit.png").stat().st_size > 0 and (tmp_path / "fit.nc").stat().st_size > 0
    # the same from CSV (columns named), with the discharge given on the command line; text summary
    assert main(["fit", str(csv), *base, "--u", "vx", "--v", "vy", "--stderr-u", "ex", "--stderr-v", "ey",
                 "--discharge", "4", "--no-progress"]) == 0
    out = capsys.readouterr().out
    assert out.startswith("fit of Silo to the data (field; amplitude discharge = 1")
    assert "spot_size" in out and "chi2/dof" in out
    # the Kinematic Model through the same command
    assert main(["fit", str(nc), "--model", "kinematic", "--set", "width=30", "--set", "height=40",
                 "--free", "b=0.3:5", "--free", "z0=-6:3", "--start", "z0=0", "--json", "--no-progress"]) == 0
    assert "b" in json.loads(capsys.readouterr().out)["estimate"]


def test_sfr_fit_errors_are_one_line(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    nc, _ = _data(tmp_path)
    cases = [
        (["fit", str(tmp_path / "none.nc"), "--model", "silo", "--free", "spot_size=1:4"], "no such file"),
        (["fit", str(nc), "--model", "silo", "--free", "spot_size=1"], "allowed NAME=LO:HI"),
        (["fit", str(nc), "--model", "silo", "--set", "widht=30", "--free", "spot_size=1:4"], "unknown parameter"),
        (["fit", str(nc), "--model", "silo", "--set", "width=30", "--set", "height=30", "--free", "phi=20:40"],
         "not identifiable"),
        (["fit", str(nc), "--model", "silo", "--set", "width=30", "--set", "height=30", "--free", "spot_size=1:4",
          "--target", "variance", "--bands", "10:5:1"], "invalid --bands"),
    ]
    for argv, msg in cases:
        assert main([*argv, "--no-progress"]) == 2, argv
        err = capsys.readouterr().err
        assert err.startswith("sfr: error: ") and msg in err and err.count("\n") == 1, err
