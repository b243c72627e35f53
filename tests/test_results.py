"""One result interface (issue 14): every result type has to_dataset, to_netcdf, to_vtk,
plot(ax=None), summary and a one-line repr, with the same coordinate names and CF
attributes everywhere. One parametrised test over every result type, built small."""

from __future__ import annotations

import json
import sys
import xml.etree.ElementTree as ET
from pathlib import Path
from typing import Any, Callable

import numpy as np
import pytest

import sfr
from sfr import io
from sfr._result import COORDINATES, UNITS, Result
from sfr.domain import silo_domain

xr = pytest.importorskip("xarray")
meshio = pytest.importorskip("meshio")
pytest.importorskip("netCDF4")
matplotlib = pytest.importorskip("matplotlib")
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def _flow_stress() -> tuple[Any, tuple[np.ndarray, np.ndarray]]:
    d = silo_domain(12.0, 12.0, 4.0, 1.0)
    Y = np.broadcast_to(d.y[:, None], (d.ny, d.nx))
    return d, (12.0 - Y, np.full((d.ny, d.nx), np.pi / 2))


def _flow() -> Any:
    d, st = _flow_stress()
    return d.flow(st, phi=30, spot_size=3)


def _domain_walk() -> Any:
    d, st = _flow_stress()
    return d.walk(st, phi=30, spot_size=3, substeps=2).run(20, seed=1)


def _transient() -> Any:
    d, st = _flow_stress()
    return d.transient(st, phi=30, spot_size=3, dt=0.5, steps=4, every=2, progress=False)


def _field_data() -> Any:
    rng = np.random.default_rng(0)
    x, y = np.arange(-3.5, 4.0), np.arange(1.0, 8.0, 2.0)
    mask = rng.random((4, 8)) > 0.2
    return sfr.FieldData.from_arrays(x, y, rng.normal(size=(4, 8)), -rng.random((4, 8)), stderr_u=np.full((4, 8), 0.1),
                                     stderr_v=np.full((4, 8), 0.1), mask=mask, y_edges=np.arange(0.0, 8.1, 2.0),
                                     discharge=3.0, label="synthetic")


def _field_data_axisymmetric() -> Any:
    """Data on ring bins (x the radius, from the axis)."""
    rng = np.random.default_rng(1)
    r, z = np.arange(0.5, 5.0), np.arange(1.0, 8.0, 2.0)
    return sfr.FieldData.from_arrays(r, z, rng.normal(size=(4, 5)), -rng.random((4, 5)), frame="axisymmetric",
                                     stderr_u=np.full((4, 5), 0.1), stderr_v=np.full((4, 5), 0.1), discharge=3.0)


_MC = sfr.SpotSimulation(sfr.Silo(width=8, height=8), substeps=2)

def _fit() -> Any:
    """The Kinematic Model fitted to its own field on 1 d bins (b and the virtual origin)."""
    truth = sfr.KinematicModel(b=1.0, width=10, height=10, orifice=4).solve()
    xe, ye = np.arange(-4.0, 4.5, 1.0), np.arange(2.0, 8.5, 1.0)
    z = np.zeros((6, 8))
    grid = sfr.FieldData.from_arrays(xe[:-1] + 0.5, ye[:-1] + 0.5, z, z, x_edges=xe, y_edges=ye, discharge=4.0)
    s = sfr.data.sample(truth, grid)
    err = 0.02 * np.hypot(s.u[0], s.u[1]) + 1e-4
    data = sfr.FieldData.from_arrays(grid.x, grid.y, s.u[0], s.u[1], stderr_u=err, stderr_v=err, x_edges=xe,
                                     y_edges=ye, discharge=4.0)
    return sfr.fit(sfr.KinematicModel(b=1.5, width=10, height=10, orifice=4), data, {"b": (0.5, 3.0)})


def _drain_comparison() -> Any:
    """Monte Carlo tracers against the continuum: 4 small drains, 2 bins."""
    silo = sfr.Silo(width=10, height=10, cell=0.5)
    return sfr.residence.monte_carlo_rtd(silo, runs=4, tracers=32, spot_volume=0.2, substeps=2, steps=60, release=4,
                                         bins=2)


RESULTS: dict[str, Callable[[], Any]] = {
    "silo": lambda: sfr.Silo(width=12, height=12, cell=1.0).solve(),
    "couette": lambda: sfr.Couette(r_w=20, r_outer=30, cell=0.2).solve(),
    "plate-drag": lambda: sfr.PlateDrag(depth=20, cell=0.2).solve(),
    "heap": lambda: sfr.Heap(depth=10, cell=0.2).solve(),
    "inclined-plane": lambda: sfr.InclinedPlane(cell=0.2).solve(),
    "rapid-heap": lambda: sfr.RapidHeap(depth=20, layer=4, cell=0.2).solve(),
    "planar-shear": lambda: sfr.PlanarShear(gap=10, cell=0.2).solve(),
    "rough-silo": lambda: sfr.RoughSilo(width=12, height=16, orifice=4, cell=1.0, nodes=20).solve(),
    "hopper": lambda: sfr.Hopper(height=12, cell=1.0, nodes=20).solve(),
    "flow": _flow,
    "transient": _transient,
    "montecarlo": lambda: _MC.run(20, seed=1),
    "domain-walk": _domain_walk,
    "drain": lambda: _MC.drain(6, record_every=2, seed=1),
    "velocity-correlation": lambda: sfr.SpotSimulation(sfr.Silo(width=12, height=12, orifice=4, cell=1.0), substeps=1)
    .drain(12, np.random.default_rng(0).uniform((-4, 3), (4, 11), (150, 2)), seed=1)
    .velocity_correlation(start=4, blocks=2),
    "couette-2d": lambda: sfr.Couette2D(r_w=10, r_outer=16, cell=0.5, cell_t=1.5).solve(),
    "stress-grid": lambda: sfr.stress.silo_stress(30, 20, 12, 16, n=20).to_grid(12, 16, 1.0, 0.0, 0.0),
    "characteristics": lambda: sfr.stress.silo_stress(30, 20, 12, 16, n=20),
    "plate-drag-2d": lambda: sfr.PlateDrag2D(depth=15, width=15, cell=0.5, cell_t=2.5).solve(),
    "field-data": lambda: _field_data(),
    "profile-data": lambda: _field_data().band(2.0, 6.0),
    "kinematic": lambda: sfr.KinematicModel(b=1.0, width=10, height=10, orifice=4).solve(),
    "fit": lambda: _fit(),
    "derived": lambda: sfr.RoughSilo(width=12, height=16, orifice=4, cell=1.0, nodes=20).solve().derived(),
    "derived-polar": lambda: sfr.Couette2D(r_w=10, r_outer=16, cell=0.5, cell_t=1.5).solve().derived(),
    "silo-channels": lambda: sfr.flow_rules.silo_channels(width=10, height=6, orifice=2, cell=0.5),
    "radial-velocity": lambda: sfr.flow_rules.radial_velocity("double-shearing"),
    "admissibility": lambda: sfr.admissibility.admissibility(sfr.PlateDrag(q0=100, depth=20, cell=0.2).solve()),
    "wall-loads": lambda: sfr.Hopper(height=12, cell=1.0, nodes=20).wall_loads(),
    "bin-hopper": lambda: sfr.BinHopper(width=8, bin_height=6, hopper_height=10, cell=1.0).solve(),
    "switch": lambda: sfr.BinHopper(width=8, bin_height=6, hopper_height=10, cell=1.0).wall_loads(),
    "residence": lambda: sfr.Hopper(height=12, cell=1.0, nodes=20).solve().residence_times(30),
    "residence-axisymmetric": lambda: sfr.CylindricalSilo(diameter=10, height=12, orifice=4, cell=1.0).solve()
    .residence_times(20),
    "drain-comparison": lambda: _drain_comparison(),
    "flow-pattern": lambda: sfr.Silo(width=12, height=12, cell=1.0).solve().flow_pattern(),
    "flow-pattern-axisymmetric": lambda: sfr.CylindricalSilo(diameter=10, height=12, orifice=4, cell=1.0).solve()
    .flow_pattern(),
    # the axisymmetric layouts of a flow, its derived fields and data on ring bins
    "flow-axisymmetric": lambda: sfr.CylindricalSilo(diameter=10, height=12, orifice=4, cell=1.0).solve(),
    "cone": lambda: sfr.ConicalHopper(height=12, cell=1.0).solve(),
    "derived-axisymmetric": lambda: sfr.CylindricalSilo(diameter=10, height=12, orifice=4, cell=1.0).solve().derived(),
    "field-data-axisymmetric": lambda: _field_data_axisymmetric(),
    "mass-flow-chart": lambda: sfr.mass_flow_chart(phi=(30.0,), phi_w=(15.0, 20.0), frame="axisymmetric", cells=(1.0,),
                                                   step=15.0, tol=2.0, height=20.0),
}

#: the grid type each result's native VTK file has (None: only unstructured .vtu)
NATIVE = {"silo": ".vtr", "rough-silo": ".vtr", "hopper": ".vtr", "flow": ".vtr", "transient": ".vtr",
          "montecarlo": ".vtr", "domain-walk": ".vtr", "plate-drag-2d": ".vtr", "couette-2d": ".vts", "couette": ".vtr", "plate-drag": ".vtr",
          "heap": ".vtr", "rapid-heap": ".vtr", "inclined-plane": ".vtr", "planar-shear": ".vtr", "drain": None,
          "stress-grid": ".vtr", "characteristics": None, "field-data": ".vtr", "profile-data": ".vtr",
          "kinematic": ".vtr", "fit": ".vtr", "derived": ".vtr",
          "derived-polar": ".vts", "wall-loads": ".vtr", "residence": None, "residence-axisymmetric": None,
          "drain-comparison": None,
          "silo-channels": ".vtr", "radial-velocity": ".vtr", "admissibility": ".vtr",
          "flow-pattern": ".vtr", "flow-pattern-axisymmetric": ".vtr",
          "velocity-correlation": ".vtr",
          "bin-hopper": ".vtr", "switch": ".vtr",
          "mass-flow-chart": None, "flow-axisymmetric": ".vtr", "cone": ".vtr", "derived-axisymmetric": ".vtr",
          "field-data-axisymmetric": ".vtr"}

_cache: dict[str, Any] = {}


@pytest.fixture(params=list(RESULTS))
def case(request: pytest.FixtureRequest) -> tuple[str, Any]:
    name = request.param
    if name not in _cache:
        _cache[name] = RESULTS[name]()
    return name, _cache[name]


def _subclasses(cls: type) -> set[type]:
    out = set()
    for c in cls.__subclasses__():
        out |= {c} | _subclasses(c)
    return out


def test_every_result_type_is_covered() -> None:
    public = {c.__name__ for c in _subclasses(Result) if not c.__name__.startswith("_")}
    built = {type(_cache.get(n) or RESULTS[n]()).__name__ for n in RESULTS}
    assert public == built


def test_dataset_and_netcdf_round_trip(case: tuple[str, Any], tmp_path: Path) -> None:
    name, res = case
    assert isinstance(res, Result)
    ds = res.to_dataset()
    assert isinstance(ds, xr.Dataset)
    assert io.to_dataset(res).identical(ds)  # the function is the method
    written = res.to_netcdf(tmp_path / "r.nc")
    assert written.identical(ds)
    back = io.load_netcdf(tmp_path / "r.nc")
    assert back.identical(ds), name
    for k in ds.variables:
        np.testing.assert_array_equal(back[k].values, ds[k].values, err_msg=k)
    preset, params = io.parameters_from_dataset(back)
    assert preset == ds.attrs["preset"] and set(params) == set(ds.attrs["parameter_names"].split())


def test_coordinates_and_attributes_follow_the_convention(case: tuple[str, Any]) -> None:
    name, res = case
    ds = res.to_dataset()
    assert ds.attrs["Conventions"] == "CF-1.8" and ds.attrs["sfr_version"] == sfr.__version__
    for c, v in ds.coords.items():
        assert c in COORDINATES, f"{name}: coordinate {c!r} is not in the convention"
        units, long_name, axis = COORDINATES[str(c)]
        assert v.attrs.get("sfr_units", v.attrs["units"]) == units and v.attrs["long_name"] == long_name, (name, c)
        assert v.attrs["units"] in UNITS, (name, c, v.attrs["units"])
        if v.dims == (c,):
            if axis is not None:
                assert v.attrs["axis"] == axis, (name, c)
            if v.dtype.kind == "f" and v.size > 1:
                assert np.all(np.diff(v.values) > 0), (name, c)
    for k, v in ds.data_vars.items():
        assert v.attrs["units"] in UNITS, (name, k, v.attrs["units"])
        assert v.attrs["long_name"], (name, k)
        if v.dtype.kind == "f":
            assert np.all(np.isfinite(v.values)), (name, k)
    # the distance from the moving wall starts at the wall, in every shear result
    if "s" in ds.coords:
        assert ds["s"].values[0] == pytest.approx(0.0, abs=1e-12), name


def test_vtk(case: tuple[str, Any], tmp_path: Path) -> None:
    name, res = case
    ds = res.to_dataset()
    res.to_vtk(tmp_path / "r.vtu")
    m = meshio.read(tmp_path / "r.vtu")
    assert len(m.points) > 0 and sum(len(c.data) for c in m.cells) > 0
    if "u" in ds.data_vars and ds["u"].dims[0] == "component":
        assert m.cell_data["u"][0].shape[1] == 3
    native = NATIVE[name]
    if native is None:
        with pytest.raises(ValueError, match=r"\.vtu"):
            res.to_vtk(tmp_path / "r.vtr")
        return
    res.to_vtk(tmp_path / f"r{native}")
    from vtk_xml import read_vtk_xml

    grid, attrs, arrays = read_vtk_xml(tmp_path / f"r{native}")
    assert grid == {".vtr": "RectilinearGrid", ".vts": "StructuredGrid"}[native]
    e = [int(v) for v in attrs["WholeExtent"].split()]
    npts = (e[1] - e[0] + 1) * (e[3] - e[2] + 1) * (e[5] - e[4] + 1)
    ncells = max(e[1] - e[0], 1) * max(e[3] - e[2], 1)
    fields = {k: v for k, v in arrays.items() if k not in ("x", "y", "z", "Points")}
    assert fields, name
    for k, v in fields.items():  # every array is a cell field (2D) or a point field (a 1D profile)
        assert len(v) in (ncells, npts), (name, k, len(v), ncells, npts)


def test_plot_into_given_axes(case: tuple[str, Any]) -> None:
    name, res = case
    fig, ax = plt.subplots()
    try:
        out = res.plot(ax=ax)
        assert out is ax
        assert ax.lines or ax.images or ax.collections, f"{name}: nothing drawn"
    finally:
        plt.close("all")


def test_summary_and_repr(case: tuple[str, Any]) -> None:
    name, res = case
    s = res.summary()
    assert json.loads(json.dumps(s)) == s
    text = repr(res)
    assert "\n" not in text and len(text) < 200 and text.startswith(type(res).__name__ + "("), text


def test_repr_html(case: tuple[str, Any]) -> None:
    """The notebook view: a well-formed table of the summary (type, grid, scalars)."""
    name, res = case
    root = ET.fromstring(res._repr_html_())
    assert root.tag == "table" and root.find("caption").text == type(res).__name__  # type: ignore[union-attr]
    rows = {tr[0].text: tr[1].text for tr in root.iter("tr")}
    s = io.summary(res)
    assert rows["type"] == type(res).__name__ and rows["preset"] == s["preset"], name
    assert all(f"{k} = " in rows["parameters"] for k in s["parameters"]), name
    for k in list(s["values"])[: res._HTML_ROWS]:
        assert k in rows, (name, k)
    assert len(rows) <= 5 + res._HTML_ROWS


# ------------------------------------------------------------- behaviour kept and fixed
def test_plot_to_a_file_and_new_figures(tmp_path: Path) -> None:
    for name in ("couette", "flow", "couette-2d", "drain"):
        res = _cache.get(name) or RESULTS[name]()
        fig = res.plot(str(tmp_path / f"{name}.png"))  # the CLI's call
        assert (tmp_path / f"{name}.png").stat().st_size > 0
        assert isinstance(fig, matplotlib.figure.Figure)
        assert isinstance(res.plot(), matplotlib.figure.Figure)
        plt.close("all")


def test_couette_2d_s_is_the_distance_from_the_wall() -> None:
    c2 = _cache.get("couette-2d") or RESULTS["couette-2d"]()
    assert c2.s[0] == 0.0 and c2.r[0] == 10.0  # radii stay under r
    np.testing.assert_allclose(c2.r - c2.s, 10.0, rtol=0, atol=1e-12)
    p2 = _cache.get("plate-drag-2d") or RESULTS["plate-drag-2d"]()
    np.testing.assert_allclose(p2.s, -p2.y, rtol=0, atol=0)  # plate at y = 0
    one = sfr.Couette(r_w=10, r_outer=16, cell=0.5).solve()
    ds = c2.to_dataset()
    np.testing.assert_allclose(ds["s"].values, one.s, rtol=0, atol=1e-12)  # same nodes, same name, same meaning


def test_vtk_paths_are_checked(tmp_path: Path) -> None:
    res = _cache.get("heap") or RESULTS["heap"]()
    for bad in (tmp_path / "out.foo", tmp_path, str(tmp_path) + "/", tmp_path / "noext"):
        with pytest.raises(ValueError, match=r"allowed .*\.vtu"):
            io.to_vtk(res, bad)


def test_parameters_from_dataset_says_what_is_missing() -> None:
    ds = (_cache.get("heap") or RESULTS["heap"]()).to_dataset()
    with pytest.raises(ValueError, match="NoneType"):
        io.parameters_from_dataset(None)
    for k in ("preset", "parameter_names"):
        with pytest.raises(ValueError, match=k):
            io.parameters_from_dataset(_without(ds, k))
    with pytest.raises(ValueError, match="spot_size"):
        io.parameters_from_dataset(_without(ds, "spot_size"))


def _without(ds: Any, key: str) -> Any:
    out = ds.copy()
    out.attrs = {k: v for k, v in ds.attrs.items() if k != key}
    return out


def test_missing_optional_packages(monkeypatch: pytest.MonkeyPatch, tmp_path: Path) -> None:
    res = _cache.get("heap") or RESULTS["heap"]()
    monkeypatch.setitem(sys.modules, "meshio", None)  # import meshio -> ImportError
    with pytest.raises(ModuleNotFoundError, match=r'pip install "sfr\[io\]"') as e:
        res.to_vtk(tmp_path / "h.vtu")
    assert isinstance(e.value, io.MissingDependencyError) and "\n" not in str(e.value)
    res.to_vtk(tmp_path / "h.vtr")  # the native XML writer needs no meshio
    # NetCDF: without netCDF4 the next installed engine writes the file
    monkeypatch.setitem(sys.modules, "netCDF4", None)
    fallback = [m for m in ("h5netcdf", "scipy") if io._have(m)]
    if fallback:
        res.to_netcdf(tmp_path / "h.nc")
        back = io.load_netcdf(tmp_path / "h.nc")
        np.testing.assert_array_equal(back["u"].values, res.u)
    for m in ("h5netcdf", "scipy"):
        monkeypatch.setitem(sys.modules, m, None)
    with pytest.raises(ModuleNotFoundError, match=r'pip install "sfr\[io\]"'):
        res.to_netcdf(tmp_path / "none.nc")
