"""The worked DEM example (issue 17): ``examples/dem_silo/fit_dem.py`` runs on the shipped
LAMMPS data from one command and reports every fit with finite numbers."""

from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
EXAMPLE = ROOT / "examples" / "dem_silo"


@pytest.mark.skipif(not (EXAMPLE / "silo_dem.nc").exists(), reason="the example's data are not in this checkout")
def test_the_dem_example_fits_from_one_command(tmp_path: Path) -> None:
    out = tmp_path / "fit.json"
    run = subprocess.run([sys.executable, str(EXAMPLE / "fit_dem.py"), "--json", str(out), "--figure",
                          str(tmp_path / "fit.png")], capture_output=True, text=True, timeout=600)
    assert run.returncode == 0, run.stderr
    assert "(a) SFR, sigma^2(z)" in run.stdout and "(c) Kinematic Model" in run.stdout
    res = json.loads(out.read_text())
    for key in ("a_variance", "b_field", "b_field_free_amplitude", "b_field_with_z0", "c_kinematic"):
        s = res[key]
        assert all(math.isfinite(v) for v in s["estimate"].values()), key
        assert all(math.isfinite(v) and v > 0 for v in s["stderr"].values()), key
        assert s["dof"] > 0 and math.isfinite(s["chi2"]) and not s["at_bound"], key
    # the amplitude is the measured discharge over the model's (orifice x unit exit speed), not fitted
    assert res["b_field"]["amplitude"] == pytest.approx(res["data"]["discharge"] / res["data"]["orifice"], rel=1e-12)
    assert (tmp_path / "fit.png").stat().st_size > 0
