"""``sfr fit``: fits a model to measured data from the command line.

::

    sfr fit DATA.nc --model silo --set width=60 --set height=120 --set orifice=8 \\
        --free spot_size=0.5:8 --free z0=-3:3 [--target field|variance|profile] \\
        [--amplitude discharge|free|unit] [--bands 10:40:2] [--symmetrise] \\
        [--u u --v v --stderr-u u_err --stderr-v v_err --mask valid] [--d 1 --origin 0,0] \\
        [--json] [--figure fit.png] [--save fit.nc]

``DATA`` is a NetCDF file (read by :meth:`sfr.FieldData.from_netcdf`; the variable names
are the options ``--u`` ...) or a CSV file with one row per bin (:meth:`sfr.FieldData.from_csv`,
columns named by the same options). ``--model`` is a preset name (``sfr --help`` lists
them) or ``kinematic`` (:class:`sfr.KinematicModel`); ``--set`` gives its parameters,
``--free NAME=LO:HI`` the fitted ones (fields of the model, or ``z0``/``x0``, the placement),
``--start NAME=VALUE`` a start. The summary (text, or JSON) gives the estimates, their
standard errors, ``χ²``/dof and the amplitude.
"""

from __future__ import annotations

import argparse
import dataclasses
from pathlib import Path
from typing import Any

from . import _presets

MODELS = (*_presets.PRESETS, "kinematic")


def add_parser(sub: Any, add_outputs: Any) -> None:
    """Registers ``sfr fit`` on the subparsers ``sub``."""
    text = "fit a model (a preset or the Kinematic Model) to measured velocity data"
    fp = sub.add_parser("fit", help=text, description=__doc__.split("::")[1].split("``DATA``")[0] if __doc__ else text,
                        formatter_class=argparse.RawDescriptionHelpFormatter)
    fp.add_argument("data", help="measured field: NetCDF (.nc) or CSV (.csv, one row per bin)")
    fp.add_argument("--model", required=True, choices=MODELS, help="the model: a preset, or kinematic")
    fp.add_argument("--free", action="append", default=[], metavar="NAME=LO:HI", required=True,
                    help="a fitted parameter and its bounds (repeat for more)")
    fp.add_argument("--set", action="append", default=[], metavar="NAME=VALUE", help="a fixed model parameter")
    fp.add_argument("--start", action="append", default=[], metavar="NAME=VALUE", help="a fitted parameter's start")
    fp.add_argument("--target", default="field", choices=("field", "variance", "profile"),
                    help="what is compared: the field, sigma^2(z) of bands, a profile; default field")
    fp.add_argument("--amplitude", default="discharge", choices=("discharge", "free", "unit"),
                    help="velocity scale: the data's discharge over the model's, fitted, or none; default discharge")
    fp.add_argument("--bands", default=None, metavar="LO:HI:STEP", help="band edges in height (d) for --target variance")
    fp.add_argument("--symmetrise", action="store_true", help="mirror-average the data about x = 0 first")
    for name, default, what in (("u", "u", "horizontal velocity"), ("v", "v", "vertical velocity (up)"),
                                ("stderr-u", None, "standard error of u"), ("stderr-v", None, "standard error of v"),
                                ("mask", None, "valid-bin mask (nonzero = valid)")):
        fp.add_argument(f"--{name}", default=default, metavar="NAME", help=f"variable/column of the {what}")
    fp.add_argument("--d", type=float, default=1.0, help="the grain diameter in the data's length unit; default 1")
    fp.add_argument("--origin", default="0,0", metavar="X,Y", help="the data's point at the model's origin; default 0,0")
    fp.add_argument("--velocity-scale", type=float, default=1.0, help="divides the data's velocities; default 1")
    fp.add_argument("--discharge", type=float, default=None, help="measured discharge (d x velocity), if not in DATA")
    add_outputs(fp, figure="none")


def _pairs(label: str, items: list[str]) -> dict[str, str]:
    out: dict[str, str] = {}
    for it in items:
        name, sep, value = it.partition("=")
        if not sep or not name or not value:
            raise ValueError(f"invalid {label} {it!r}: allowed NAME=VALUE")
        if name in out:
            raise ValueError(f"invalid {label} {it!r}: {name} given twice")
        out[name] = value
    return out


def _number(label: str, text: str) -> float:
    try:
        return float(text)
    except ValueError:
        raise ValueError(f"invalid {label} = {text!r}: allowed a number") from None


def _model(name: str, sets: dict[str, str]) -> Any:
    """The model ``name`` with the parameters ``--set`` (numbers, or a choice's name)."""
    from .kinematic import KinematicModel

    if name == "kinematic":
        choices = {f.name: None for f in dataclasses.fields(KinematicModel)}
    else:
        choices = {p.name: p.choices for p in _presets.parameters(name)}
    bad = sorted(set(sets) - set(choices))
    if bad:
        raise ValueError(f"unknown parameter(s) of {name} in --set: {', '.join(bad)}; "
                         f"allowed {', '.join(sorted(choices))}")
    params = {k: v if choices[k] is not None else _number(f"--set {k}", v) for k, v in sets.items()}
    return KinematicModel(**params) if name == "kinematic" else _presets.make(name, params)


def run(args: Any, progress: bool) -> tuple[Any, dict[str, Any]]:
    """Runs ``sfr fit``; returns the FitResult and its summary."""
    from .data import FieldData
    from .fitting import fit

    path = Path(args.data)
    if not path.is_file():
        raise ValueError(f"invalid data = {args.data!r}: no such file")
    origin = tuple(_number("--origin", t) for t in args.origin.split(","))
    if len(origin) != 2:
        raise ValueError(f"invalid --origin = {args.origin!r}: allowed X,Y")
    kw: dict[str, Any] = {"u": args.u, "v": args.v, "stderr_u": args.stderr_u, "stderr_v": args.stderr_v,
                          "mask": args.mask, "d": args.d, "origin": origin, "velocity_scale": args.velocity_scale}
    if args.discharge is not None:
        kw["discharge"] = args.discharge
    if path.suffix.lower() == ".csv":
        data = FieldData.from_csv(path, **kw)
    else:
        data = FieldData.from_netcdf(path, **kw)
    if args.symmetrise:
        data = data.symmetrised()
    free = {}
    for k, v in _pairs("--free", args.free).items():
        lo, sep, hi = v.partition(":")
        if not sep:
            raise ValueError(f"invalid --free {k}={v!r}: allowed NAME=LO:HI")
        free[k] = (_number(f"--free {k} lower bound", lo), _number(f"--free {k} upper bound", hi))
    start = {k: _number(f"--start {k}", v) for k, v in _pairs("--start", args.start).items()}
    bands = None
    if args.bands is not None:
        parts = [_number("--bands", t) for t in args.bands.split(":")]
        if len(parts) != 3 or not parts[2] > 0 or not parts[1] > parts[0]:
            raise ValueError(f"invalid --bands = {args.bands!r}: allowed LO:HI:STEP with LO < HI, STEP > 0")
        n = int(round((parts[1] - parts[0]) / parts[2]))
        bands = [parts[0] + k * parts[2] for k in range(n + 1)]
    model = _model(args.model, _pairs("--set", args.set))
    res = fit(model, data, free, start=start or None, target=args.target, amplitude=args.amplitude, bands=bands,
              progress=progress)
    return res, res.summary()


def text(s: dict[str, Any]) -> str:
    """The summary of a fit as lines of text."""
    lines = [f"fit of {s['model']} to the data ({s['target']}; amplitude {s['amplitude_rule']} = {s['amplitude']:.6g})"]
    for n, v in s["estimate"].items():
        extra = ""
        if n in s.get("interval", {}):
            lo, hi = s["interval"][n]
            extra = f"  (chi2 + 1 interval [{lo:.6g}, {hi:.6g}])"
        lines.append(f"  {n:<12} {v:.6g} +- {s['stderr'][n]:.2g}{extra}")
    lines.append(f"chi2 = {s['chi2']:.6g} for {s['dof']} degrees of freedom (chi2/dof = {s['reduced_chi2']:.4g}); "
                 f"{s['evaluations']} solves")
    if s["at_bound"]:
        lines.append(f"at a bound: {', '.join(s['at_bound'])}")
    return "\n".join(lines)
