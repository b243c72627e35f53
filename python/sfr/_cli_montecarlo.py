"""``sfr montecarlo``: the discrete Spot Model in a silo (:class:`sfr.SpotSimulation`,
theory §5): spot random walks from the orifice, in the ensemble (steady density and
particle velocity, against the continuum SFR of the same silo) or as a drain (tracers
displaced by the spots over time).

::

    sfr montecarlo [--width 16 --height 16 --orifice 4 --spot-size 3 --cell 0.5 --phi 30]
        [--spots 20000 | --drain STEPS [--record-every 1] | --rtd RUNS [--tracers 256] [--steps 100]]
        [--spot-volume V] [--substeps N] [--seed 0] [--threads N]
        [--influence stratonovich|ito|reverse-ito] [--json] [--save out.nc] [--vtk out.vtr] [--figure mc.png]

prints the summary of the result (an sfr.SpotEnsemble; an sfr.SpotDrain with --drain; with
--rtd an sfr.DrainComparison: RUNS drains whose tracers, released 0.5 d below the surface
after a 12-step warm-up, reach the orifice against the continuum RTD, theory 13.4); --save,
--vtk and --figure write it as every result does (tracer paths and points: --vtk out.vtu,
with meshio). --spot-volume defaults to 0.25 d^2 for --drain and 0.0125 for --rtd,
--substeps to 8 and 32 (the Spot Model near its continuum limit).
"""

from __future__ import annotations

import argparse
from typing import Any

#: the silo of the Monte Carlo run: (flag, dest, default, help)
_SILO = (("--width", "width", 16.0, "silo width W (d), a multiple of cell"),
         ("--height", "height", 16.0, "fill height H (d), a multiple of cell"),
         ("--orifice", "orifice", 4.0, "orifice width (d), in [2 cell, width]"),
         ("--spot-size", "spot_size", 3.0, "spot size L_s (d), > 0"),
         ("--cell", "cell", 0.5, "grid cell of the density and velocity (d), in (0, spot_size/2]"),
         ("--phi", "phi", 30.0, "internal friction angle (degrees, (0, 90))"))


def add_parser(sub: Any, add_output_options: Any) -> None:
    """Registers ``sfr montecarlo`` on the subparsers ``sub``."""
    text = "the discrete Spot Model in a silo: spot random walks, ensemble or drain (theory 5)"
    mp = sub.add_parser("montecarlo", help=text, description=__doc__.split("::")[1] if __doc__ else text,
                        formatter_class=argparse.RawDescriptionHelpFormatter)
    g = mp.add_argument_group("silo (units: lengths in grain diameters d, angles in degrees)")
    for flag, dest, default, helptext in _SILO:
        g.add_argument(flag, dest=dest, type=float, default=default, metavar="X", help=f"{helptext}; default {default:g}")
    m = mp.add_argument_group("Monte Carlo")
    mode = m.add_mutually_exclusive_group()
    mode.add_argument("--spots", type=int, default=20000, metavar="N",
                      help="spots of the ensemble (steady density and velocity); default 20000")
    mode.add_argument("--drain", type=int, default=None, metavar="STEPS",
                      help="run the drain instead: STEPS time steps from an empty silo, tracers on a 2 d lattice")
    mode.add_argument("--rtd", type=int, default=None, metavar="RUNS",
                      help="compare RUNS drains' tracer arrival times with the continuum RTD (>= 4 runs)")
    m.add_argument("--tracers", type=int, default=256, help="tracers per drain of --rtd, >= 1; default 256")
    m.add_argument("--steps", type=int, default=100, help="steps of each drain of --rtd; default 100")
    m.add_argument("--spot-volume", type=float, default=None,
                   help="spot volume V_s (d^2), > 0; default 0.25 (--drain), 0.0125 (--rtd)")
    m.add_argument("--record-every", type=int, default=1, help="drain frames recorded every N steps, >= 1; default 1")
    m.add_argument("--substeps", type=int, default=None, help="substeps per spot step, 1..1024; default 8 (32 for --rtd)")
    m.add_argument("--seed", type=int, default=0, help="seed of the random streams; default 0")
    m.add_argument("--threads", type=int, default=None, help="threads of the walk; default the Rust pool's")
    m.add_argument("--influence", default="stratonovich", choices=("stratonovich", "ito", "reverse-ito"),
                   help="where in a substep the spot displaces the particles; default stratonovich")
    add_output_options(mp, figure="none")


def run(args: Any, progress: bool) -> tuple[Any, dict[str, Any]]:
    """Runs ``sfr montecarlo``; returns the result and its summary."""
    from .montecarlo import SpotDrain, SpotEnsemble, SpotSimulation
    from .silo import Silo

    silo = Silo(**{dest: getattr(args, dest) for _, dest, _, _ in _SILO})
    rtd = args.rtd is not None
    substeps = args.substeps if args.substeps is not None else (32 if rtd else 8)
    spot_volume = args.spot_volume if args.spot_volume is not None else (0.0125 if rtd else 0.25)
    if rtd:
        from .residence import monte_carlo_rtd

        cmp = monte_carlo_rtd(silo, runs=args.rtd, tracers=args.tracers, spot_volume=spot_volume, substeps=substeps,
                              steps=args.steps, seed=args.seed, progress=progress)
        return cmp, cmp.summary()
    sim = SpotSimulation(silo, substeps=substeps)
    common = {"seed": args.seed, "threads": args.threads, "progress": progress, "influence": args.influence}
    res: SpotDrain | SpotEnsemble
    if args.drain is not None:
        res = sim.drain(args.drain, spot_volume=spot_volume, record_every=args.record_every, **common)
    else:
        res = sim.run(args.spots, **common)
    return res, res.summary()
