"""Registry of the presets: name -> parameter class, and every parameter's unit, range
and description (used by the command line's ``--help``, by ``sfr run`` configs, by
``sfr.sweep`` and by the Dataset attributes of ``sfr.io``)."""

from __future__ import annotations

import dataclasses
import typing
from dataclasses import dataclass
from typing import Any

from .shear import Couette, Heap, InclinedPlane, PlanarShear, PlateDrag, RapidHeap
from .silo import Silo
from .geometries import Hopper, RoughSilo
from .axisymmetric import ConicalHopper, CylindricalSilo
from . import binhopper
from .shear2d import Couette2D, PlateDrag2D

__all__ = ["PRESETS", "Param", "preset_class", "preset_name", "parameters", "make"]


@dataclass(frozen=True)
class Param:
    """One preset parameter: ``unit`` (``"d"``, ``"degrees"``, ``"1"``...), ``range`` (text),
    ``description``; ``choices`` for string parameters, ``optional`` if ``None`` is allowed."""

    name: str
    unit: str
    range: str
    description: str
    default: Any
    kind: type
    choices: tuple[str, ...] | None = None
    optional: bool = False


PRESETS: dict[str, type] = {
    "silo": Silo,
    "couette": Couette,
    "plate-drag": PlateDrag,
    "heap": Heap,
    "rapid-heap": RapidHeap,
    "inclined-plane": InclinedPlane,
    "planar-shear": PlanarShear,
    "rough-silo": RoughSilo,
    "hopper": Hopper,
    "cylindrical-silo": CylindricalSilo,
    "conical-hopper": ConicalHopper,
    "bin-hopper": binhopper.BinHopper,
    "couette-2d": Couette2D,
    "plate-drag-2d": PlateDrag2D,
}

_HELP: dict[str, tuple[str, str, str]] = {
    # name: (unit, range, description) -- shared wording; preset overrides below
    "phi": ("degrees", "(0, 90)", "internal friction angle"),
    "spot_size": ("d", "> 0", "spot size L_s"),
    "cell": ("d", "> 0", "grid cell size"),
    "kernel": ("", "", "spot influence function of the convolution"),
    "scheme": ("", "", "face fluxes of the spot equation (Scharfetter-Gummel or central)"),
    "normalisation": ("", "", "matching: amplitude on u* (the paper's) or on the convolved field"),
}

_OVERRIDES: dict[str, dict[str, tuple[str, str, str]]] = {
    "silo": {
        "width": ("d", "a multiple of cell", "silo width W"),
        "height": ("d", "a multiple of cell", "fill height H"),
        "orifice": ("d", "[2 cell, width]", "orifice width w_o"),
        "cell": ("d", "(0, spot_size/2]", "grid cell size h"),
        "top": ("", "", "rule at the free surface"),
        "source": ("", "", "rule at the orifice"),
        "source_strength": ("1", "> 0", "injected spot flux or density (results are independent of it)"),
        "solver": ("", "", "linear solver of the spot equation"),
        "tol": ("1", "(0, 1)", "multigrid stop: relative residual, or the discretisation error (full multigrid)"),
    },
    "couette": {
        "r_w": ("d", "> 0, beyond the kernel reach", "inner cylinder radius"),
        "r_outer": ("d", "> r_w; default r_w + 30", "outer cylinder radius"),
    },
    "plate-drag": {
        "q0": ("d", "> 0", "p/f_g at the plate (plate pressure q0 cos^2 phi)"),
        "depth": ("d", "> 0", "depth of the bed solved"),
        "bottom": ("", "", "deep bed (no rigid translation) or a rough floor at rest"),
    },
    "heap": {"depth": ("d", "> 0", "depth of the layer solved")},
    "rapid-heap": {
        "depth": ("d", "> layer + 1 + 2 spot_size", "depth of the bed solved"),
        "layer": ("d", "(0, depth - cell]", "thickness of the flowing surface layer"),
        "tilt": ("degrees", "> 0", "heap angle above repose"),
        "bagnold_fraction": ("1", "[0, 1)", "share f of the surface speed carried by the Bagnold part"),
    },
    "inclined-plane": {
        "height": ("d", "> 0", "layer thickness h"),
        "tilt": ("degrees", "> 0", "inclination above repose"),
        "bagnold_fraction": ("1", "[0, 1]", "weight f of the Bagnold part"),
        "beta": ("1", "> 0", "Bagnold constant (used with surface_speed)"),
        "surface_speed": ("surface speed", "> 0, or unset", "free-surface speed for the alternative matching"),
    },
    "rough-silo": {
        "phi_w": ("degrees", "[0, phi]", "wall friction angle"),
        "width": ("d", "a multiple of cell", "silo width W"),
        "height": ("d", "a multiple of cell", "fill height H"),
        "orifice": ("d", "< width", "orifice width w_o"),
        "cell": ("d", "(0, spot_size/2]", "grid cell size h"),
        "stress": ("", "", "stress solver: characteristic mesh or conservative marching"),
        "nodes": ("1", "integer >= 1", "characteristic-mesh nodes on the free surface"),
    },
    "hopper": {
        "phi_w": ("degrees", "[0, phi]", "wall friction angle"),
        "theta_w": ("degrees", "(0, 80)", "wall angle from the vertical"),
        "orifice": ("d", "> 0", "orifice width w_o"),
        "height": ("d", "a multiple of cell", "fill height above the orifice"),
        "cell": ("d", "(0, spot_size/2]", "grid cell size h"),
        "stress": ("", "", "stress solver: characteristic mesh or conservative marching"),
        "nodes": ("1", "integer >= 1", "characteristic-mesh nodes on the free surface"),
    },
    "cylindrical-silo": {
        "phi_w": ("degrees", "[0, phi]", "wall friction angle"),
        "diameter": ("d", "diameter/2 a multiple of cell", "silo diameter D"),
        "height": ("d", "a multiple of cell", "fill height H"),
        "orifice": ("d", "[2 cell, diameter]", "orifice diameter"),
        "cell": ("d", "(0, spot_size/2]", "grid cell size h"),
    },
    "conical-hopper": {
        "phi_w": ("degrees", "[0, phi]", "wall friction angle"),
        "theta_w": ("degrees", "(0, 80)", "cone half-angle from the vertical"),
        "orifice": ("d", ">= 2 cell", "orifice diameter"),
        "height": ("d", "a multiple of cell", "fill height above the orifice"),
        "cell": ("d", "(0, spot_size/2]", "grid cell size h"),
        "closure": ("", "", "stress state: active (filling) or converging flow (Haar-von Karman hoop stress)"),
    },
    "planar-shear": {
        "gap": ("d", "> 0", "distance between the plates"),
        "delta_tau": ("f_g d", "> 0", "wall shear-stress boost"),
    },
}


_OVERRIDES["bin-hopper"] = binhopper.HELP
#: the 2D shear grids' shared choices (the matching names the moving boundary)
_SHEAR2D = {
    "faces": ("", "", "stress and drift exact on the faces, or averaged from the cells"),
    "solver": ("", "", "linear solver of the spot equation"),
}
_OVERRIDES["couette-2d"] = {
    **_SHEAR2D,
    "r_w": ("d", "> 0", "inner cylinder radius"),
    "r_outer": ("d", "> r_w; default r_w + 10", "outer cylinder radius"),
    "cell": ("d", "(0, spot_size/2]", "radial cell size"),
    "cell_t": ("d", "(0, spot_size/2]", "azimuthal cell size at the outer radius"),
    "v_inner": ("1", "any", "speed of the inner wall (anticlockwise)"),
    "v_outer": ("1", "any, or unset (one wall: the medium beyond at rest)", "speed of the outer wall"),
    "normalisation": ("", "", "matching: the wall speed on u* (the paper's) or on the convolved field"),
}
_OVERRIDES["plate-drag-2d"] = {
    **_SHEAR2D,
    "q0": ("d", "> 0", "p/f_g at the plate (plate pressure q0 cos^2 phi)"),
    "depth": ("d", "> 0", "depth of the bed solved"),
    "width": ("d", "> 0", "period along x"),
    "cell": ("d", "> 0", "cell along y"),
    "cell_t": ("d", "> 0", "cell along x"),
    "v_plate": ("1", "any", "speed of the plate"),
    "v_base": ("1", "any, or unset (deep bed)", "speed of a rough floor at the bottom"),
    "normalisation": ("", "", "matching: the plate speed on u* (the paper's) or on the convolved field"),
}


def preset_name(preset: Any) -> str:
    """Canonical name (``"plate-drag"``) of a preset given by name (``"plate_drag"``,
    ``"PlateDrag"`` accepted) or class."""
    if isinstance(preset, type):
        for k, v in PRESETS.items():
            if v is preset:
                return k
        raise ValueError(f"invalid preset = {preset.__name__}: allowed one of {', '.join(PRESETS)}")
    if not isinstance(preset, str):
        raise TypeError(f"preset must be a name or a preset class, got {type(preset).__name__}")
    key = preset.strip().lower().replace("_", "-")
    aliases = {"platedrag": "plate-drag", "inclinedplane": "inclined-plane", "planarshear": "planar-shear", "rapidheap": "rapid-heap",
               "cylindricalsilo": "cylindrical-silo", "conicalhopper": "conical-hopper", "binhopper": "bin-hopper",
               "couette2d": "couette-2d", "platedrag2d": "plate-drag-2d", "plate-drag2d": "plate-drag-2d"}
    key = aliases.get(key, key)
    if key not in PRESETS:
        raise ValueError(f"invalid preset = {preset!r}: allowed one of {', '.join(PRESETS)}")
    return key


def preset_class(preset: Any) -> type:
    return PRESETS[preset_name(preset)]


def parameters(preset: Any) -> list[Param]:
    """Every parameter of a preset, in the class's order."""
    name = preset_name(preset)
    cls = PRESETS[name]
    hints = typing.get_type_hints(cls)
    out = []
    for f in dataclasses.fields(cls):
        hint = hints[f.name]
        args = typing.get_args(hint)
        optional = type(None) in args
        choices: tuple[str, ...] | None = None
        lit = [a for a in (args if args else (hint,)) if typing.get_origin(a) is typing.Literal]
        if typing.get_origin(hint) is typing.Literal:
            choices = tuple(typing.get_args(hint))
        elif lit:
            choices = tuple(typing.get_args(lit[0]))
        unit, rng, desc = _OVERRIDES[name].get(f.name) or _HELP.get(f.name) or ("", "", f.name)
        # a number or one of some names (the silo's tol): kind float, with its choices
        number_or_choice = choices is not None and float in args
        if choices is not None:
            rng = ("a number or " if number_or_choice else "one of ") + ", ".join(choices)
        kind: type = str if choices is not None and not number_or_choice else float
        out.append(Param(f.name, unit, rng, desc, f.default, kind, choices, optional))
    return out


def make(preset: Any, params: dict[str, Any]) -> Any:
    """The preset instance with ``params`` (unknown names: ``ValueError`` naming them)."""
    if not isinstance(params, dict):
        raise TypeError(f"parameters must be a dict, got {type(params).__name__}")
    cls = preset_class(preset)
    known = {f.name for f in dataclasses.fields(cls)}
    unknown = sorted(set(map(str, params)) - known)
    if unknown:
        raise ValueError(
            f"unknown parameter(s) of {preset_name(preset)}: {', '.join(unknown)}; allowed {', '.join(sorted(known))}"
        )
    return cls(**params)
