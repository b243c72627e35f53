"""sfr — the Stochastic Flow Rule (Kamrin & Bazant, Phys. Rev. E 75, 041301, 2007)
for slow, dense granular flows, with a Rust core.

Units: lengths in grain diameters ``d``, angles in degrees, stresses in units of
``f_g d`` (weight density times ``d``), velocities normalised by a boundary speed
(the SFR is rate independent).

Quick start::

    import sfr
    res = sfr.Silo(phi=30, spot_size=3).solve()
    res.summary(); res.plot("silo.png")
"""

from __future__ import annotations

from . import _core
from ._core import SingularSystemError, SolverError
from ._core import Base, Branch, Gradient, HoopClosure, Kernel, Limiter, Scheme, Solver, SourceRule, TimeScheme, Top
from ._core import BoostLaw, Bottom, Faces, HeapFrame, Normalisation, ProfileKernel, StressSource
from ._core import Frame, HoopForce
from ._core import InfluenceRule
from ._result import Result
from ._memory import MemoryLimitError
from ._orifice import OrificeWarning
from .fields import convolve, drift
from .kinematic import KinematicModel, KinematicResult, fit_kinematic_b, kinematic_velocity, profile_variance
from .silo import Silo, SiloResult
from . import marching, stress
from .montecarlo import SpotDrain, SpotEnsemble, SpotSimulation
from .montecarlo import VelocityCorrelation
from .shear import Couette, Heap, InclinedPlane, PlanarShear, PlateDrag, RapidHeap, heap_decay_length
from . import io
from .sweep import Pool, sweep
from .domain import Domain, Flow, FreeSurface, Outflow, Source, TransientFlow, Wall
from .geometries import Hopper, RoughSilo
from .axisymmetric import ConicalHopper, CylindricalSilo
from .binhopper import BinHopper
from .shear2d import Couette2D, PlateDrag2D
from . import data
from .data import FieldData, ProfileData
from .fitting import Amplitude, FitResult, NotIdentifiableError, Target, fit
from . import derived
from .derived import DerivedFields
from . import walls
from .walls import WallLoads
from . import residence
from .residence import DrainComparison, ResidenceTimes
from . import flow_rules
from . import admissibility
from .flow_rules import FlowRule
from . import pattern
from .pattern import FlowPattern, FlowRegime
from .massflow import MassFlowChart, mass_flow_chart, mass_flow_limit

__version__: str = _core.__version__

__all__ = [
    "Result",
    "Kernel",
    "InfluenceRule",
    "Scheme",
    "Solver",
    "Top",
    "SourceRule",
    "Gradient",
    "Frame",
    "HoopForce",
    "TimeScheme",
    "Limiter",
    "Branch",
    "HoopClosure",
    "Base",
    "Normalisation",
    "Bottom",
    "HeapFrame",
    "BoostLaw",
    "Faces",
    "ProfileKernel",
    "StressSource",
    "stress",
    "marching",
    "SpotSimulation",
    "SpotEnsemble",
    "SpotDrain",
    "VelocityCorrelation",
    "Silo",
    "SiloResult",
    "Couette",
    "PlateDrag",
    "Heap",
    "RapidHeap",
    "InclinedPlane",
    "PlanarShear",
    "heap_decay_length",
    "SingularSystemError",
    "SolverError",
    "MemoryLimitError",
    "OrificeWarning",
    "kinematic_velocity",
    "fit_kinematic_b",
    "profile_variance",
    "drift",
    "convolve",
    "__version__",
    "io",
    "sweep",
    "Pool",
    "Domain",
    "Flow",
    "TransientFlow",
    "Wall",
    "Source",
    "FreeSurface",
    "Outflow",
    "Hopper",
    "RoughSilo",
    "CylindricalSilo",
    "ConicalHopper",
    "BinHopper",
    "Couette2D",
    "PlateDrag2D",
    "data",
    "FieldData",
    "ProfileData",
    "KinematicModel",
    "KinematicResult",
    "fit",
    "FitResult",
    "Target",
    "Amplitude",
    "NotIdentifiableError",
    "derived",
    "DerivedFields",
    "walls",
    "WallLoads",
    "residence",
    "flow_rules",
    "admissibility",
    "FlowRule",
    "ResidenceTimes",
    "DrainComparison",
    "pattern",
    "FlowPattern",
    "FlowRegime",
    "mass_flow_limit",
    "mass_flow_chart",
    "MassFlowChart",
]

