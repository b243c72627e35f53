"""Command line.

::

    sfr silo [--option value ...]          # the silo (writes silo.png unless --figure none)
    sfr couette|plate-drag|heap|rapid-heap|inclined-plane|planar-shear|rough-silo|hopper|cylindrical-silo|conical-hopper [...]
    sfr bin-hopper|couette-2d|plate-drag-2d [...]   # the switch; the polar and periodic 2D grids
    sfr montecarlo [--spots N | --drain STEPS]   # the discrete Spot Model (sfr._cli_montecarlo)
    sfr run config.toml                    # a preset (and optionally a sweep) from a TOML file
    sfr figures [OUTDIR]                   # the paper's figures (default OUTDIR: figures)
    sfr fit DATA.nc --model silo --free spot_size=0.5:8 [...]   # fit to measured data (sfr._cli_fit)
    sfr mass-flow --phi 30 --phi-w 20 [--frame axisymmetric]    # the mass-flow limit (sfr._cli_massflow)

Every preset command prints a summary (text, or JSON with ``--json``), and can write a
figure (``--figure PATH``; the silo's default is ``silo.png``, the other presets' is
``none``), the results as NetCDF (``--save out.nc``, see :mod:`sfr.io`) and as VTK for
ParaView (``--vtk out.vtu``; an axisymmetric vessel given ``--vtk out.vts`` is written
revolved about its axis, 64 sectors, a 3D structured grid). ``sfr PRESET --help`` lists every parameter with its unit,
range and default.

A config file for ``sfr run``::

    preset = "couette"            # any preset name
    [parameters]                  # the preset's parameters (others: an error naming them)
    phi = 30
    r_w = 40
    [sweep]                       # optional: parameter = [values], run by sfr.sweep
    spot_size = [3, 5]
    [output]                      # optional: save, vtk, figure, json
    save = "couette.nc"

Unknown keys anywhere are an error that names them. Command-line ``--json``/``--save``
override the file's ``[output]``. Progress is shown on stderr for long solves and sweeps
when stderr is a terminal and ``CI`` is unset (``--no-progress`` to hide it).
Exit status: 0 success; 2 invalid input, one line on stderr starting ``sfr: error:`` (or
``sfr PRESET: error:`` for a bad option) naming the parameter or path and what is allowed:
bad values, output paths that cannot be written (checked before the solve), non-boolean
``json``, a missing optional package (``pip install "sfr[io]"``), a problem too large for
the memory; 3 a solver failure (``sfr.SolverError``: e.g. crossing characteristics; the
message says where); 130 interrupted (Ctrl-C: one line ``sfr: interrupted``); 141 the
reader of stdout went away (``sfr ... | head``: nothing more is printed). Anything else
(a traceback) is a bug.
"""

from __future__ import annotations

import argparse
import contextlib
import importlib
import importlib.util
import json
import os
import sys
import threading
from pathlib import Path
from typing import Any, Iterator, Sequence

from . import _cli_fit, _cli_massflow, _cli_montecarlo, _presets
from ._core import SolverError
from .silo import Silo

__all__ = ["main"]

_FIGURE_DEFAULT = {"silo": "silo.png"}
#: the presets with a 2D flow and a stress field, which take --derived, --residence and --flow-pattern
_DERIVED = ("silo", "rough-silo", "hopper", "cylindrical-silo", "conical-hopper", "bin-hopper")
_VTK_SUFFIXES = (".vtu", ".vtk", ".vts", ".vti", ".vtr", ".pvd")
_REVOLVE_SECTORS = 64  # azimuthal sectors of an axisymmetric result written as .vts
# optional packages (the ``io`` extra) and what needs them
_OPTIONAL = {"netCDF4": "save", "meshio": "vtk"}
_IO_HINT = 'pip install "sfr[io]"'


class _Parser(argparse.ArgumentParser):
    """argparse with its error on one line (``sfr silo: error: ...``), exit status 2."""

    def error(self, message: str) -> Any:
        self.exit(2, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


def _help(p: _presets.Param) -> str:
    unit = " [dimensionless]" if p.unit == "1" else f" [{p.unit}]" if p.unit else " [dimensionless]" if p.choices is None else ""
    rng = f"; range {p.range}" if p.range and p.choices is None else ""
    default = "unset" if p.default is None else f"{p.default:g}" if isinstance(p.default, float) else str(p.default)
    text = f"{p.description}{unit}{rng}; default {default}"
    return text.replace("%", "%%")


def _number_or(choices: tuple[str, ...]) -> Any:
    """An argparse type: a float, or one of ``choices`` kept as the string."""

    def parse(v: str) -> float | str:
        if v in choices:
            return v
        try:
            return float(v)
        except ValueError:
            raise argparse.ArgumentTypeError(f"invalid value {v!r}: a number or one of {', '.join(choices)}") from None

    return parse


def _add_preset_options(sp: argparse.ArgumentParser, name: str) -> None:
    g = sp.add_argument_group("parameters (units: lengths in grain diameters d, angles in degrees)")
    for p in _presets.parameters(name):
        flag = "--" + p.name.replace("_", "-")
        if p.choices is not None and p.kind is float:
            g.add_argument(flag, dest=p.name, type=_number_or(p.choices), default=p.default, metavar="X", help=_help(p))
        elif p.choices is not None:
            g.add_argument(flag, dest=p.name, choices=list(p.choices), default=p.default, help=_help(p))
        else:
            g.add_argument(flag, dest=p.name, type=float, default=p.default, metavar="X", help=_help(p))
    _add_output_options(sp, figure=_FIGURE_DEFAULT.get(name, "none"))
    if name in _DERIVED:
        sp.add_argument("--derived", action="store_true",
                        help="add the derived fields (strain rate, shear rate, vorticity, non-coaxiality, plastic "
                             "power P = -S:D, where P < 0; theory 11) to the summary and to --save")
        sp.add_argument("--wall-loads", action="store_true",
                        help="add the wall loads (normal and shear traction on every wall against depth, their "
                             "resultants, the floor load, Janssen's curve; theory 12) to the summary and to --save")
        sp.add_argument("--residence", action="store_true",
                        help="add the residence times (200 flux-weighted streamlines from the free surface to the "
                             "orifice through u*, their travel times, the RTD, FIFO or core flow; theory 13) to the "
                             "summary and to --save")
        sp.add_argument("--flow-pattern", action="store_true",
                        help="add the flow pattern (stagnant cells: speed below 0.05 x the section's mean downward "
                             "speed; the flowing zone's edges; mass, expanded or funnel flow; theory 14) to the "
                             "summary and to --save")


def _add_output_options(sp: argparse.ArgumentParser, figure: str | None) -> None:
    o = sp.add_argument_group("output")
    if figure is not None:
        o.add_argument("--figure", default=figure, help=f"figure path (PNG/PDF/SVG), or 'none'; default {figure}")
    o.add_argument("--json", action="store_true", default=None, help="print the summary as JSON")
    o.add_argument("--save", default=None, metavar="PATH", help="write the results as NetCDF (e.g. out.nc)")
    o.add_argument("--vtk", default=None, metavar="PATH", help="write the fields as VTK for ParaView (e.g. out.vtu)")
    o.add_argument("--no-progress", action="store_true", help="never show progress on stderr")


def _parser() -> argparse.ArgumentParser:
    ap = _Parser(prog="sfr", description="Stochastic Flow Rule predictions of slow dense granular flows.")
    from . import __version__

    ap.add_argument("--version", action="version", version=f"sfr {__version__}")
    sub = ap.add_subparsers(dest="preset", required=True, metavar="COMMAND")
    docs = {
        "silo": "wide flat-bottom silo with smooth walls (paper IV.A)",
        "couette": "annular Couette cell, no gravity (paper IV.B)",
        "plate-drag": "rough plate dragged over a deep bed (paper IV.C)",
        "heap": "slow heap / surface flow at the repose angle (paper IV.D)",
        "inclined-plane": "rough inclined plane, composite SFR/Bagnold (paper V)",
        "rapid-heap": "rapid heap: Bagnold surface layer over the SFR creep (paper VI.F.3)",
        "planar-shear": "planar shear without gravity (paper V.F.1)",
        "rough-silo": "finite-width silo with rough walls (general 2D pipeline)",
        "hopper": "wedge hopper with rough walls (general 2D pipeline, staircase walls)",
        "cylindrical-silo": "flat-bottomed cylindrical silo, central circular orifice (axisymmetric)",
        "conical-hopper": "conical hopper (axisymmetric, staircase walls)",
        "bin-hopper": "bin on a wedge hopper, filling or discharge (the switch at the transition; theory 17)",
        "couette-2d": "annular Couette cell on a polar grid (the 2D pipeline; theory 2)",
        "plate-drag-2d": "plate dragged over a bed, periodic in x (the 2D pipeline; theory 3)",
    }
    aliases = {"couette-2d": ["couette2d"], "plate-drag-2d": ["plate-drag2d"]}
    for name, text in docs.items():
        sp = sub.add_parser(name, help=text, description=text, aliases=aliases.get(name, []))
        _add_preset_options(sp, name)
    rp = sub.add_parser("run", help="run a preset (or a sweep) described in a TOML file",
                        description=__doc__.split("A config file for ``sfr run``::")[1].split("Unknown keys")[0]
                        if __doc__ else None, formatter_class=argparse.RawDescriptionHelpFormatter)
    rp.add_argument("config", help="TOML file: preset = NAME, [parameters], optional [sweep] and [output]")
    _add_output_options(rp, figure=None)
    fp = sub.add_parser("figures", help="write the paper's figures (PNG at 300 dpi, optionally PDF/SVG) and paper_numbers.json")
    fp.add_argument("outdir", nargs="?", default="figures", help="output directory")
    fp.add_argument("--format", dest="formats", default="png",
                    help="comma-separated formats besides the 300-dpi PNG: pdf, svg (e.g. png,pdf)")
    fp.add_argument("--no-progress", action="store_true", help="never show progress on stderr")
    _cli_fit.add_parser(sub, _add_output_options)
    _cli_massflow.add_parser(sub)
    _cli_montecarlo.add_parser(sub, _add_output_options)
    return ap


@contextlib.contextmanager
def _busy(desc: str, enabled: bool) -> Iterator[None]:
    """An elapsed-time indicator on stderr while a long call runs (the Rust work
    releases the GIL, so a thread can refresh it)."""
    if not enabled:
        yield
        return
    from tqdm.auto import tqdm  # type: ignore[import-untyped]

    bar = tqdm(total=None, desc=desc, bar_format="{desc}: {elapsed}", file=sys.stderr, leave=False)
    stop = threading.Event()

    def tick() -> None:
        while not stop.wait(0.25):
            bar.refresh()

    t = threading.Thread(target=tick, daemon=True)
    t.start()
    try:
        yield
    finally:
        stop.set()
        t.join()
        bar.close()


def _text(summary: dict[str, Any]) -> str:
    g, t, o, kb = summary["grid"], summary["timings_s"], summary["outflow"], summary["kinematic_b"]
    lines = [
        f"SFR silo: phi = {summary['parameters']['phi']:g} deg, L_s = {summary['parameters']['spot_size']:g} d, "
        f"W x H = {summary['parameters']['width']:g} x {summary['parameters']['height']:g} d, "
        f"orifice = {summary['parameters']['orifice']:g} d",
        f"grid: {g['nx']} x {g['ny']} = {g['cells']} cells of {g['cell']:g} d",
        f"time: total {t['total']:.3f} s (assembly {t['assembly']:.3f}, factor {t['factor']:.3f}, "
        f"solve {t['solve']:.3f}, convolution {t['convolution']:.3f}); {summary['solver']['method']} solver, "
        f"residual {summary['residual']:.1e}",
        f"outflow: {o['orifice_u_star']:.6g} through the orifice (u*), {o['mid_height_u']:.6g} at mid-height (u) "
        f"[{o['units']}]",
        f"Kinematic-Model b (d), SFR predicts L_s/2 = {kb['sfr_prediction_L_s_over_2']:g}:",
        "  height  " + "  ".join(f"{z:7.1f}" for z in kb["heights"]),
        "  slope   " + "  ".join(f"{b:7.3f}" for b in kb["slope"]),
        "  fit     " + "  ".join(f"{b:7.3f}" for b in kb["fit"]),
    ]
    return "\n".join(lines)


def _generic_text(s: dict[str, Any]) -> str:
    params = ", ".join(f"{k} = {v:g}" if isinstance(v, float) else f"{k} = {v}" for k, v in s["parameters"].items())
    lines = [f"SFR {s['preset']}: {params}",
             "sizes: " + ", ".join(f"{k} = {n}" for k, n in s["sizes"].items())]
    for k, v in s["values"].items():
        u = s["units"].get(k, "")
        unit = f" ({u})" if u and u != "1" else ""
        lines.append(f"  {k:<22} {v:.6g}{unit}" if isinstance(v, float) else f"  {k:<22} {v}{unit}")
    return "\n".join(lines)


def _sweep_summary(ds: Any) -> dict[str, Any]:
    swept = str(ds.attrs.get("swept_parameters", "")).split()
    out: dict[str, Any] = {"preset": ds.attrs.get("preset"), "swept": {n: ds[n].values.tolist() for n in swept},
                           "fixed": {n: ds.attrs[n] for n in str(ds.attrs.get("parameter_names", "")).split()},
                           "values": {}}
    for k, v in ds.data_vars.items():
        if v.dims == tuple(swept):
            out["values"][str(k)] = v.values.tolist()
    return out


def _wants_figure(out: dict[str, Any]) -> bool:
    fig = out.get("figure")
    return fig is not None and str(fig).lower() != "none"


def _figure_suffixes() -> tuple[str, ...]:
    from matplotlib.backend_bases import FigureCanvasBase

    return tuple("." + k for k in sorted(FigureCanvasBase.get_supported_filetypes()))


def _check_path(label: str, path: Any, suffixes: tuple[str, ...] | None = None) -> None:
    """An output path that can be written: a non-empty string, not a directory, in an
    existing writable directory, with one of ``suffixes`` (if given)."""
    if not isinstance(path, str):
        raise ValueError(f"invalid {label} = {path!r}: allowed a file path (a string)")
    if not path:
        raise ValueError(f"invalid {label} = '': allowed a non-empty file path")
    p = Path(path)
    if p.is_dir():
        raise ValueError(f"invalid {label} = {path!r}: is a directory; allowed a file path")
    parent = p.parent
    if not parent.exists():
        raise ValueError(f"invalid {label} = {path!r}: no such directory {str(parent)!r}")
    if not parent.is_dir():
        raise ValueError(f"invalid {label} = {path!r}: {str(parent)!r} is not a directory")
    if not os.access(parent, os.W_OK | os.X_OK):
        raise ValueError(f"invalid {label} = {path!r}: the directory {str(parent)!r} is not writable")
    if suffixes is not None and p.suffix and p.suffix.lower() not in suffixes:
        raise ValueError(f"invalid {label} = {path!r}: unknown file type {p.suffix!r}; allowed {', '.join(suffixes)}")
    if suffixes is not None and not p.suffix and suffixes == _VTK_SUFFIXES:
        raise ValueError(f"invalid {label} = {path!r}: no file type; allowed a name ending in {', '.join(suffixes)}")


def _require(package: str, label: str) -> None:
    try:
        importlib.import_module(package)
    except ImportError:
        raise ValueError(f"{label} needs the optional package {package}: {_IO_HINT}") from None


def _check_outputs(out: dict[str, Any], labels: dict[str, str]) -> None:
    """Every requested output can be written (before any solve: an unwritable path
    must not cost the result)."""
    if _wants_figure(out):
        _check_path(labels["figure"], out["figure"], _figure_suffixes())
    if "save" in out:
        _check_path(labels["save"], out["save"])
        from .io import ENGINES

        if not any(importlib.util.find_spec(module) for _, module, _ in ENGINES):  # netCDF4, h5netcdf or scipy
            _require("netCDF4", labels["save"])
    if "vtk" in out:
        _check_path(labels["vtk"], out["vtk"], _VTK_SUFFIXES)
        if str(out["vtk"]).lower().endswith((".vtu", ".vtk")):  # the XML grids are written by sfr itself
            _require("meshio", labels["vtk"])


def _write_outputs(res: Any, ds: Any, out: dict[str, Any], summary: dict[str, Any]) -> None:
    from . import io

    if _wants_figure(out) and res is not None:
        fig = str(out["figure"])
        res.plot(fig)  # Silo results, 1D results and a preset's Flow all plot
        summary["figure"] = fig
    if out.get("save") is not None:
        io.save_netcdf(ds, out["save"])
        summary["saved"] = str(out["save"])
    if out.get("vtk") is not None:
        revolve = None
        if str(out["vtk"]).lower().endswith(".vts") and ds.attrs.get("frame") == "axisymmetric":
            revolve = _REVOLVE_SECTORS  # the vessel in 3D, as ParaView shows it
        io.to_vtk(ds, out["vtk"], revolve=revolve)
        summary["vtk"] = str(out["vtk"])


def _run_preset(name: str, params: dict[str, Any], out: dict[str, Any], progress: bool,
                derived: bool = False, wall_loads: bool = False, residence: bool = False,
                flow_pattern: bool = False) -> dict[str, Any]:
    from . import io

    obj = _presets.make(name, params)
    with _busy(f"sfr {name}", progress):
        res = obj.solve()
    ds = io.to_dataset(res)
    summary = res.summary() if isinstance(obj, Silo) else io.summary(ds)
    if derived:
        der = res.derived()
        ds = ds.assign(der.to_dataset().data_vars)
        summary["derived"] = der.summary()
    if wall_loads:
        with _busy(f"sfr {name} wall loads", progress):
            wl = obj.wall_loads()
        wds = wl.to_dataset()
        ds = ds.assign_coords(depth=wds["depth"]).assign(wds.data_vars)
        ds = ds.assign_attrs(wall_loads_source=wl.source, wall_loads_janssen_k=wl.k,
                             wall_loads_sign_convention=wds.attrs["sign_convention"])
        summary["wall_loads"] = wl.summary()
    if residence:
        rt = res.residence_times()
        rds = rt.to_dataset()
        ds = ds.assign({f"residence_{k}": v for k, v in rds.data_vars.items()})
        summary["residence"] = rt.summary()
    if flow_pattern:
        fp = res.flow_pattern()
        pds = fp.to_dataset()
        ds = ds.assign({f"pattern_{k}": v for k, v in pds.data_vars.items()})
        ds = ds.assign_attrs(pattern_regime=fp.regime.value, pattern_threshold=fp.threshold,
                             pattern_criterion=pds.attrs["criterion"])
        summary["flow_pattern"] = fp.summary()
    _write_outputs(res, ds, out, summary)
    return summary


def _print(summary: dict[str, Any], as_json: bool) -> None:
    if as_json:
        print(json.dumps(summary, indent=2, default=str))
        return
    if "swept" in summary:
        print(f"SFR sweep of {summary['preset']} over " + ", ".join(f"{k} = {v}" for k, v in summary["swept"].items()))
        for k, v in summary["values"].items():
            print(f"  {k}: {v}")
    elif summary.get("preset") == "silo" and "kinematic_b" in summary:
        print(_text(summary))
    elif "estimate" in summary and "reduced_chi2" in summary:
        print(_cli_fit.text(summary))
    else:
        print(_generic_text(summary))
    if "agrees" in summary:  # sfr montecarlo --rtd (theory 13.4)
        verdict = "agree within their statistical error" if summary["agrees"] else "differ"
        print(f"{summary['runs']} runs, {summary['tracers']} tracers ({summary['censored']} still inside at the end): "
              f"the arrival-time shares in the bins split at {summary['bin_edges']} {verdict} "
              f"(Hotelling p = {summary['values']['p_value']:.3g}; z = "
              + ", ".join(f"{z:.2f}" for z in summary["z"]) + ")")
    if "derived" in summary:
        print(_section("derived fields (theory 11; P = -S:D, the dissipated power):", summary["derived"]))
    if "wall_loads" in summary:
        print(_walls_text(summary["wall_loads"]))
    if "residence" in summary:
        print(_section("residence times (theory 13; streamlines from the free surface through u*):",
                       summary["residence"]))
    if "flow_pattern" in summary:
        print(_pattern_text(summary["flow_pattern"]))
    for k in ("figure", "saved", "vtk"):
        if k in summary:
            print(f"{'netcdf' if k == 'saved' else k}: {summary[k]}")


def _section(title: str, part: dict[str, Any]) -> str:
    """An optional output's summary (``--derived``, ``--residence``): its title, one line
    per value, its units."""
    lines = [title]
    for k, v in part.items():
        if k not in ("preset", "units"):
            lines.append(f"  {k:<28} {v:.6g}" if isinstance(v, float) else f"  {k:<28} {v}")
    lines.append(f"  [{part['units']}]")
    return "\n".join(lines)


def _walls_text(w: dict[str, Any]) -> str:
    """The wall-load table of ``sfr PRESET --wall-loads``: depth, sigma_n and tau of each
    wall, Janssen's sigma_n; then K, the resultants, the floor load and the balance."""
    walls = w["walls"]
    head = f"{'depth':>9}" + "".join(f"{'sigma_n ' + n:>16}{'tau ' + n:>14}" for n in walls) + f"{'Janssen':>11}"
    lines = [f"wall loads (theory 12; stress source {w['source']}; sigma_n compression positive, tau > 0 holding "
             f"the material up; f_g d):", head]
    for r in w["table"]:
        lines.append(f"{r['depth']:9.3f}" + "".join(f"{r['sigma_n_' + n]:16.6g}{r['tau_' + n]:14.6g}" for n in walls)
                     + f"{r['janssen']:11.6g}")
    lines.append(f"  Janssen K {w['k']}, saturation {w['janssen_saturation']}, e-fold depth {w['efold_depth']} d")
    for n in walls:
        lines.append(f"  {n}: vertical force {w['force_vertical_' + n]}, horizontal {w['force_horizontal_' + n]}")
    lines.append(f"  floor load {w['floor_load']}, weight {w['weight']}, balance {w['balance']}  [{w['units']}]")
    if "switch" in w:  # a bin on a hopper
        lines.append("  switch (theory 17): " + ", ".join(f"{k} {v}" for k, v in w["switch"].items()))
    return "\n".join(lines)


def _pattern_text(f: dict[str, Any]) -> str:
    """The flow-pattern lines of ``sfr PRESET --flow-pattern``: the regime and criterion,
    the stagnant sizes, then per height the flowing zone's edges and the wall speed ratios."""
    walls = [k[len("stagnant_height_"):] for k in f if k.startswith("stagnant_height_")]
    lines = [f"flow pattern (theory 14): {f['regime'].upper()} flow; stagnant where |{f['field']}| < "
             f"{f['threshold']:g} x the section's mean downward speed",
             f"  stagnant area {f['stagnant_area']:.6g} d^2, fraction {f['stagnant_fraction']:.6g}, transition "
             f"height {f['transition_height']:.6g} d; "
             + ", ".join(f"{w}: stagnant to {f['stagnant_height_' + w]:.6g} d, min speed ratio "
                         f"{'none' if f['min_wall_speed_ratio_' + w] is None else format(f['min_wall_speed_ratio_' + w], '.4g')}"
                         for w in walls)]
    cols = [k for k in f["table"][0] if k != "height"] if f["table"] else []
    lines.append(f"{'height':>9}" + "".join(f"{c:>24}" for c in cols))
    for r in f["table"]:
        lines.append(f"{r['height']:9.3f}" + "".join(f"{'wall' if r[c] is None else format(r[c], '.6g'):>24}"
                                                    for c in cols))
    lines.append(f"  [{f['units'].replace('an edge null', 'an edge wall')}]")
    return "\n".join(lines)


_CONFIG_KEYS = {"preset", "parameters", "sweep", "output"}
_OUTPUT_KEYS = {"save", "vtk", "figure", "json"}


def load_config(path: str | Path) -> dict[str, Any]:
    """Reads and checks a ``sfr run`` TOML file; returns ``{"preset", "parameters",
    "sweep", "output"}``. Unknown keys (top level, ``[output]``, preset parameters) raise
    ``ValueError`` naming them."""
    try:
        import tomllib
    except ImportError:  # Python 3.10
        import tomli as tomllib  # type: ignore[no-redef,import-not-found,unused-ignore]

    p = Path(path)
    try:
        cfg = tomllib.loads(p.read_text())
    except FileNotFoundError:
        raise ValueError(f"invalid config = {str(p)!r}: no such file") from None
    except IsADirectoryError:
        raise ValueError(f"invalid config = {str(p)!r}: is a directory; allowed a TOML file") from None
    except OSError as e:
        raise ValueError(f"invalid config = {str(p)!r}: {e.strerror or e}") from None
    except UnicodeDecodeError:
        raise ValueError(f"invalid config = {str(p)!r}: not a text (UTF-8) file; allowed a TOML file") from None
    except tomllib.TOMLDecodeError as e:
        raise ValueError(f"invalid config {str(p)!r}: {e}") from None
    unknown = sorted(set(cfg) - _CONFIG_KEYS)
    if unknown:
        raise ValueError(f"unknown key(s) in {p.name}: {', '.join(unknown)}; allowed {', '.join(sorted(_CONFIG_KEYS))}")
    if "preset" not in cfg:
        raise ValueError(f"missing key in {p.name}: preset (one of {', '.join(_presets.PRESETS)})")
    name = _presets.preset_name(cfg["preset"])
    params = cfg.get("parameters", {})
    sweep = cfg.get("sweep", {})
    out = cfg.get("output", {})
    for key, tab in (("parameters", params), ("sweep", sweep), ("output", out)):
        if not isinstance(tab, dict):
            raise ValueError(f"invalid {key} in {p.name}: allowed a table [{key}]")
    known = {q.name for q in _presets.parameters(name)}
    for key, tab in (("parameters", params), ("sweep", sweep)):
        bad = sorted(set(tab) - known)
        if bad:
            raise ValueError(f"unknown parameter(s) of {name} in [{key}] of {p.name}: {', '.join(bad)}; "
                             f"allowed {', '.join(sorted(known))}")
    bad = sorted(set(out) - _OUTPUT_KEYS)
    if bad:
        raise ValueError(f"unknown key(s) in [output] of {p.name}: {', '.join(bad)}; allowed {', '.join(sorted(_OUTPUT_KEYS))}")
    for key in ("save", "vtk", "figure"):
        if key in out and not isinstance(out[key], str):
            raise ValueError(f"invalid [output] {key} = {out[key]!r} in {p.name}: allowed a file path (a string)")
    if "json" in out and not isinstance(out["json"], bool):
        raise ValueError(f"invalid [output] json = {out['json']!r} in {p.name}: allowed true or false")
    _presets.make(name, params)  # validates the values too
    return {"preset": name, "parameters": params, "sweep": sweep, "output": out}


def _one_line(e: BaseException, default: str) -> str:
    text = " ".join(str(e).split()) or default
    return text


def main(argv: Sequence[str] | None = None) -> int:
    """Runs the command line (``argv`` without the program name); returns the exit status."""
    try:
        return _main(argv)
    except KeyboardInterrupt:
        print("sfr: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:
        # the reader of stdout went away (sfr ... | head): stop quietly, and point stdout
        # at /dev/null so that the interpreter's final flush does not complain either
        with contextlib.suppress(Exception):
            devnull = os.open(os.devnull, os.O_WRONLY)
            os.dup2(devnull, sys.stdout.fileno())
        return 141


def _main(argv: Sequence[str] | None) -> int:
    args = _parser().parse_args(argv)
    from .sweep import progress_enabled

    progress = progress_enabled(None) and not args.no_progress
    try:
        if args.preset == "figures":
            from .paper import write_figures

            with _busy("sfr figures", progress):
                files = write_figures(args.outdir, formats=tuple(args.formats.split(",")))
            for k, v in files.items():
                print(f"{k}: {v}")
            sys.stdout.flush()
            return 0
        if args.preset == "mass-flow":  # prints its own result (sfr._cli_massflow)
            return _cli_massflow.main(args)
        out = {k: getattr(args, k) for k in ("figure", "save", "vtk", "json") if getattr(args, k, None) is not None}
        labels = {k: f"--{k}" for k in out}
        if args.preset == "fit":
            _check_outputs(out, labels)
            res, summary = _cli_fit.run(args, progress)
            _write_outputs(res, res.to_dataset(), out, summary)
        elif args.preset == "montecarlo":
            _check_outputs(out, labels)
            res, summary = _cli_montecarlo.run(args, progress)
            _write_outputs(res, res.to_dataset(), out, summary)
        elif args.preset == "run":
            cfg = load_config(args.config)
            labels = dict({k: f"[output] {k} of {Path(args.config).name}" for k in cfg["output"]}, **labels)
            out = dict(cfg["output"], **out)
            name, params = cfg["preset"], cfg["parameters"]
            if cfg["sweep"]:
                from .sweep import sweep

                if _wants_figure(out):
                    raise ValueError("[output] figure is not available for a sweep")
                _check_outputs(out, labels)
                ds = sweep(name, cfg["sweep"], fixed=params, progress=progress)
                summary = _sweep_summary(ds)
                _write_outputs(None, ds, out, summary)
            else:
                _check_outputs(out, labels)
                summary = _run_preset(name, params, out, progress)
        else:
            name = _presets.preset_name(args.preset)  # an alias (couette2d) names its preset
            params = {p.name: getattr(args, p.name) for p in _presets.parameters(name)}
            _check_outputs(out, labels)
            summary = _run_preset(name, params, out, progress, bool(getattr(args, "derived", False)),
                                  bool(getattr(args, "wall_loads", False)), bool(getattr(args, "residence", False)),
                                  bool(getattr(args, "flow_pattern", False)))
    except (ValueError, TypeError) as e:  # MemoryLimitError (a ValueError) too
        print(f"sfr: error: {_one_line(e, type(e).__name__)}", file=sys.stderr)
        return 2
    except MemoryError as e:  # an allocation the memory estimate did not foresee
        print(f"sfr: error: out of memory: {_one_line(e, 'the problem is too large for this machine')}",
              file=sys.stderr)
        return 2
    except ModuleNotFoundError as e:
        if e.name not in _OPTIONAL:
            raise
        print(f"sfr: error: {_OPTIONAL[e.name]} needs the optional package {e.name}: {_IO_HINT}", file=sys.stderr)
        return 2
    except BrokenPipeError:
        raise
    except OSError as e:  # the system refused a write the checks could not foresee (disk full, ...)
        where = f"cannot write {e.filename!r}: " if e.filename else ""
        print(f"sfr: error: {where}{_one_line(e, type(e).__name__) if not e.strerror else e.strerror}", file=sys.stderr)
        return 2
    except SolverError as e:
        hint = " (for rough walls and hoppers try --stress march)" if "interior node" in str(e) or "cross" in str(e) else ""
        print(f"sfr: solver failed: {_one_line(e, 'SolverError')}{hint}", file=sys.stderr)
        return 3
    _print(summary, bool(out.get("json")))
    sys.stdout.flush()  # a closed pipe shows here, inside main, not at the interpreter's exit
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
