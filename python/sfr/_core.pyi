"""Type stubs of the compiled module ``sfr._core`` (checked by ``mypy.stubtest``)."""

from typing import Any, final, overload

import numpy as np
from numpy.typing import NDArray

from .domain import BoundaryKind

__version__: str

class SingularSystemError(ValueError): ...
class SolverError(RuntimeError): ...

@final
class CancelToken:
    def __new__(cls, parent: CancelToken | None = None) -> CancelToken: ...
    def cancel(self) -> None: ...
    @property
    def cancelled(self) -> bool: ...
    def child(self) -> CancelToken: ...

def silo_solve(
    phi: float,
    spot_size: float,
    width: float,
    height: float,
    orifice: float,
    cell: float,
    kernel: str = "disk",
    scheme: str = "sg",
    top: str = "absorbing",
    source: str = "flux",
    source_strength: float = 1.0,
    solver: str = "auto",
) -> dict[str, Any]: ...
def silo_matrix(
    phi: float,
    spot_size: float,
    width: float,
    height: float,
    orifice: float,
    cell: float,
    scheme: str = "sg",
    top: str = "absorbing",
    source: str = "flux",
    source_strength: float = 1.0,
    solver: str = "auto",
) -> tuple[NDArray[np.int64], NDArray[np.int64], NDArray[np.float64], NDArray[np.float64]]: ...
def drift(
    p: NDArray[np.float64],
    psi: NDArray[np.float64],
    phi: float,
    cell: float,
    body: tuple[float, float] = ...,
) -> tuple[NDArray[np.float64], NDArray[np.float64], int]: ...
def convolve(
    field: NDArray[np.float64],
    chi: NDArray[np.float64],
    spot_size: float,
    cell: float,
    kernel: str = "disk",
) -> NDArray[np.float64]: ...
def num_threads() -> int: ...
def exact_couette(
    phi: float, r_w: float, x: NDArray[np.float64], y: NDArray[np.float64], sense: float = 1.0
) -> tuple[NDArray[np.float64], NDArray[np.float64]]: ...
def exact_plate_drag(
    phi: float, q0: float, x: NDArray[np.float64], y: NDArray[np.float64], direction: float = 1.0
) -> tuple[NDArray[np.float64], NDArray[np.float64]]: ...
def exact_heap(
    phi: float, x: NDArray[np.float64], y: NDArray[np.float64], frame: HeapFrame | str = ...
) -> tuple[NDArray[np.float64], NDArray[np.float64]]: ...
def exact_silo(
    phi: float, top: float, x: NDArray[np.float64], y: NDArray[np.float64]
) -> tuple[NDArray[np.float64], NDArray[np.float64]]: ...

@final
class Normalisation:
    UStar: Normalisation
    Convolved: Normalisation
    @property
    def value(self) -> str: ...
    def __int__(self) -> int: ...

@final
class Bottom:
    SemiInfinite: Bottom
    Rest: Bottom
    @property
    def value(self) -> str: ...
    def __int__(self) -> int: ...

@final
class HeapFrame:
    Heap: HeapFrame
    Lab: HeapFrame
    @property
    def value(self) -> str: ...
    def __int__(self) -> int: ...

@final
class BoostLaw:
    Torque: BoostLaw
    Linear: BoostLaw
    @property
    def value(self) -> str: ...
    def __int__(self) -> int: ...

@final
class Faces:
    Exact: Faces
    CellMean: Faces
    @property
    def value(self) -> str: ...
    def __int__(self) -> int: ...

@final
class Profile1d:
    @property
    def s(self) -> NDArray[np.float64]: ...
    @property
    def rho(self) -> NDArray[np.float64]: ...
    @property
    def drift_s(self) -> NDArray[np.float64]: ...
    @property
    def drift_t(self) -> NDArray[np.float64]: ...
    @property
    def u_star_raw(self) -> NDArray[np.float64]: ...
    @property
    def u_star(self) -> NDArray[np.float64]: ...
    @property
    def u(self) -> NDArray[np.float64]: ...
    @property
    def amplitude(self) -> float: ...
    @property
    def rigid(self) -> float: ...
    @property
    def slip_ratio(self) -> float: ...
    @property
    def flux_residual(self) -> float: ...
    @property
    def zero_drift(self) -> bool: ...
    @property
    def half_width(self) -> float | None: ...
    @property
    def half_width_star(self) -> float | None: ...

@final
class CouetteSolution:
    @property
    def profile(self) -> Profile1d: ...
    @property
    def p(self) -> NDArray[np.float64]: ...
    @property
    def psi_star(self) -> NDArray[np.float64]: ...

@final
class PlateDragSolution:
    @property
    def profile(self) -> Profile1d: ...
    @property
    def q(self) -> NDArray[np.float64]: ...
    @property
    def psi(self) -> NDArray[np.float64]: ...

@final
class HeapSolution:
    @property
    def profile(self) -> Profile1d: ...
    @property
    def decay_length_fit(self) -> float: ...
    @property
    def decay_length(self) -> float: ...

@final
class CouetteParams:
    def __new__(
        cls,
        *,
        phi: float,
        spot_size: float,
        r_w: float,
        r_outer: float | None,
        cell: float,
        kernel: str,
        normalisation: Normalisation | str,
        scheme: str,
    ) -> CouetteParams: ...
    @property
    def phi(self) -> float: ...
    @property
    def spot_size(self) -> float: ...
    @property
    def r_w(self) -> float: ...
    @property
    def r_outer(self) -> float: ...
    @property
    def cell(self) -> float: ...
    @property
    def kernel(self) -> str: ...
    @property
    def normalisation(self) -> str: ...
    @property
    def scheme(self) -> str: ...

@final
class PlateDragParams:
    def __new__(
        cls,
        *,
        phi: float,
        spot_size: float,
        q0: float,
        depth: float,
        cell: float,
        kernel: str,
        normalisation: Normalisation | str,
        scheme: str,
        bottom: Bottom | str,
    ) -> PlateDragParams: ...
    @property
    def phi(self) -> float: ...
    @property
    def spot_size(self) -> float: ...
    @property
    def q0(self) -> float: ...
    @property
    def depth(self) -> float: ...
    @property
    def cell(self) -> float: ...
    @property
    def kernel(self) -> str: ...
    @property
    def normalisation(self) -> str: ...
    @property
    def scheme(self) -> str: ...
    @property
    def bottom(self) -> str: ...

@final
class HeapParams:
    def __new__(cls, *, phi: float, spot_size: float, depth: float, cell: float, scheme: str) -> HeapParams: ...
    @property
    def phi(self) -> float: ...
    @property
    def spot_size(self) -> float: ...
    @property
    def depth(self) -> float: ...
    @property
    def cell(self) -> float: ...
    @property
    def scheme(self) -> str: ...

@final
class InclinedParams:
    def __new__(
        cls,
        *,
        phi: float,
        spot_size: float,
        height: float,
        tilt: float,
        bagnold_fraction: float,
        cell: float,
        scheme: str,
        beta: float,
        surface_speed: float | None,
    ) -> InclinedParams: ...
    @property
    def phi(self) -> float: ...
    @property
    def spot_size(self) -> float: ...
    @property
    def height(self) -> float: ...
    @property
    def tilt(self) -> float: ...
    @property
    def bagnold_fraction(self) -> float: ...
    @property
    def cell(self) -> float: ...
    @property
    def beta(self) -> float: ...
    @property
    def surface_speed(self) -> float | None: ...
    @property
    def scheme(self) -> str: ...

@final
class PlanarShearParams:
    def __new__(
        cls, *, phi: float, spot_size: float, gap: float, delta_tau: float, cell: float
    ) -> PlanarShearParams: ...
    @property
    def phi(self) -> float: ...
    @property
    def spot_size(self) -> float: ...
    @property
    def gap(self) -> float: ...
    @property
    def delta_tau(self) -> float: ...
    @property
    def cell(self) -> float: ...

@overload
def solve_1d(params: CouetteParams) -> CouetteSolution: ...
@overload
def solve_1d(params: PlateDragParams) -> PlateDragSolution: ...
@overload
def solve_1d(params: HeapParams) -> HeapSolution: ...
@overload
def solve_1d(params: InclinedParams | PlanarShearParams) -> Profile1d: ...
def heap_decay_length(phi: float, spot_size: float) -> float: ...
def bagnold_profile(
    s: NDArray[np.float64], excess: NDArray[np.float64], beta: float = ..., r_w: float | None = None
) -> NDArray[np.float64]: ...
def couette_excess(
    phi: float, r_w: float, fraction: float, s: NDArray[np.float64], law: BoostLaw | str = ...
) -> tuple[NDArray[np.float64], float]: ...
def plate_excess(
    phi: float, q0: float, delta_tau: float, s: NDArray[np.float64]
) -> NDArray[np.float64]: ...
def composite(
    u_sfr: NDArray[np.float64], u_bag: NDArray[np.float64], v_wall: float = 1.0
) -> tuple[float, NDArray[np.float64]]: ...
@final
class EnsembleRun:
    def __new__(cls, *, n_spots: int, seed: int, kernel_velocity: bool, threads: int | None) -> EnsembleRun: ...
    @property
    def n_spots(self) -> int: ...
    @property
    def seed(self) -> int: ...
    @property
    def kernel_velocity(self) -> bool: ...
    @property
    def threads(self) -> int | None: ...

@final
class DrainRun:
    def __new__(
        cls, *, steps: int, spot_volume: float, record_every: int, seed: int, threads: int | None
    ) -> DrainRun: ...
    @property
    def steps(self) -> int: ...
    @property
    def record_every(self) -> int: ...
    @property
    def seed(self) -> int: ...
    @property
    def spot_volume(self) -> float: ...
    @property
    def threads(self) -> int | None: ...

@final
class SpotEnsembleFields:
    @property
    def x(self) -> NDArray[np.float64]: ...
    @property
    def y(self) -> NDArray[np.float64]: ...
    @property
    def rho(self) -> NDArray[np.float64]: ...
    @property
    def u_star(self) -> NDArray[np.float64]: ...
    @property
    def face_ux(self) -> NDArray[np.float64]: ...
    @property
    def face_uy(self) -> NDArray[np.float64]: ...
    @property
    def norm(self) -> NDArray[np.float64]: ...
    @property
    def u(self) -> NDArray[np.float64] | None: ...
    @property
    def n_spots(self) -> int: ...
    @property
    def substeps_total(self) -> int: ...
    @property
    def absorbed(self) -> int: ...
    @property
    def truncated(self) -> int: ...
    @property
    def free_volume_rate(self) -> float: ...

@final
class SpotDrainFields:
    @property
    def times(self) -> NDArray[np.float64]: ...
    @property
    def positions(self) -> NDArray[np.float64]: ...
    @property
    def exit_step(self) -> NDArray[np.int64]: ...
    @property
    def spots(self) -> list[NDArray[np.float64]]: ...
    @property
    def creation_rate(self) -> float: ...
    @property
    def created(self) -> int: ...

@final
class SiloWalk:
    def __new__(
        cls,
        *,
        phi: float,
        spot_size: float,
        width: float,
        height: float,
        orifice: float,
        cell: float,
        kernel: str,
        top: str,
        substeps: int,
        max_steps: int,
    ) -> SiloWalk: ...
    @property
    def substeps(self) -> int: ...
    @property
    def max_steps(self) -> int: ...
    def ensemble(self, run: EnsembleRun, progress: Any = None) -> SpotEnsembleFields: ...
    def drain(self, run: DrainRun, tracers: NDArray[np.float64], progress: Any = None) -> SpotDrainFields: ...

def moc_half_space(
    phi: float,
    slope: float = 0.0,
    surcharge: float = 0.0,
    branch: str = "active",
    length: float = 10.0,
    n: int = 40,
) -> dict[str, Any]: ...
def moc_retaining_wall(
    phi: float,
    phi_w: float = 0.0,
    surcharge: float = 1.0,
    branch: str = "active",
    length: float = 10.0,
    n: int = 40,
) -> dict[str, Any]: ...
def moc_silo(
    phi: float,
    phi_w: float,
    width: float,
    height: float,
    surcharge: float = 0.0,
    n: int = 40,
    branch: str = "active",
) -> dict[str, Any]: ...
def moc_hopper(
    phi: float,
    phi_w: float,
    theta_w: float,
    height: float,
    bottom: float,
    surcharge: float = 0.0,
    n: int = 40,
    branch: str = "active",
) -> dict[str, Any]: ...
def moc_footing(
    phi: float,
    half_width: float = 1.0,
    surcharge: float = 0.0,
    cohesion: float = 0.0,
    gamma: float = 1.0,
    base: str = "smooth",
    n: int = 80,
    fan_density: float = 20.0,
) -> dict[str, Any]: ...
def moc_to_grid(
    x: NDArray[np.float64],
    y: NDArray[np.float64],
    p: NDArray[np.float64],
    psi: NDArray[np.float64],
    triangles: NDArray[np.int64],
    nx: int,
    ny: int,
    cell: float,
    x0: float,
    y0: float,
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]: ...
@final
class HeapWalkFields:
    @property
    def y(self) -> NDArray[np.float64]: ...
    @property
    def rho(self) -> NDArray[np.float64]: ...
    @property
    def u_star_x(self) -> NDArray[np.float64]: ...
    @property
    def u_star_y(self) -> NDArray[np.float64]: ...
    @property
    def drift(self) -> tuple[float, float]: ...
    @property
    def substeps_total(self) -> int: ...

@final
class HeapWalk:
    def __new__(
        cls,
        *,
        phi: float,
        spot_size: float,
        depth: float,
        width: float,
        cell: float,
        n_walkers: int,
        burn_in: int,
        steps: int,
        substeps: int,
        seed: int,
    ) -> HeapWalk: ...
    def run(self, threads: int | None = None) -> HeapWalkFields: ...

def moc_cauchy(
    x: NDArray[np.float64],
    y: NDArray[np.float64],
    p: NDArray[np.float64],
    psi: NDArray[np.float64],
    phi: float,
    inward: tuple[float, float] = ...,
    body: tuple[float, float] = ...,
) -> dict[str, Any]: ...
def moc_goursat(
    ax: NDArray[np.float64],
    ay: NDArray[np.float64],
    ap: NDArray[np.float64],
    apsi: NDArray[np.float64],
    bx: NDArray[np.float64],
    by: NDArray[np.float64],
    bp: NDArray[np.float64],
    bpsi: NDArray[np.float64],
    phi: float,
    body: tuple[float, float] = ...,
) -> dict[str, Any]: ...
def check_boundary_kind(kind: BoundaryKind) -> None: ...
def flow_solve(
    region: NDArray[np.int64],
    left: NDArray[np.int64],
    right: NDArray[np.int64],
    bottom: NDArray[np.int64],
    top: NDArray[np.int64],
    boundaries: list[tuple[str, BoundaryKind]],
    cell: float,
    origin: tuple[float, float],
    p: NDArray[np.float64],
    psi: NDArray[np.float64],
    phi: float,
    spot_size: float,
    body: tuple[float, float] = ...,
    kernel: str | None = ...,
    scheme: str = "sg",
    solver: str = "auto",
    gradient: str = "limited",
    shocks: NDArray[np.bool_] | None = None,
) -> dict[str, Any]: ...
def flow_transient(
    region: NDArray[np.int64],
    left: NDArray[np.int64],
    right: NDArray[np.int64],
    bottom: NDArray[np.int64],
    top: NDArray[np.int64],
    boundaries: list[tuple[str, BoundaryKind]],
    cell: float,
    origin: tuple[float, float],
    p: NDArray[np.float64],
    psi: NDArray[np.float64],
    phi: float,
    spot_size: float,
    dt: float,
    steps: int,
    every: int = 1,
    body: tuple[float, float] = ...,
    scheme: str = "sg",
    solver: str = "auto",
    gradient: str = "limited",
    progress: Any = None,
    shocks: NDArray[np.bool_] | None = None,
    time_scheme: str = "auto",
) -> dict[str, Any]: ...
@final
class Shear2dSolution:
    @property
    def ns(self) -> int: ...
    @property
    def nt(self) -> int: ...
    @property
    def s_lo(self) -> float: ...
    @property
    def s_hi(self) -> float: ...
    @property
    def t_lo(self) -> float: ...
    @property
    def t_hi(self) -> float: ...
    @property
    def rho(self) -> NDArray[np.float64]: ...
    @property
    def u_s(self) -> NDArray[np.float64]: ...
    @property
    def u_t(self) -> NDArray[np.float64]: ...
    @property
    def u_x(self) -> NDArray[np.float64]: ...
    @property
    def u_y(self) -> NDArray[np.float64]: ...
    @property
    def u_star_s(self) -> NDArray[np.float64]: ...
    @property
    def u_star_t(self) -> NDArray[np.float64]: ...
    @property
    def u_star_x(self) -> NDArray[np.float64]: ...
    @property
    def u_star_y(self) -> NDArray[np.float64]: ...
    @property
    def u_star_raw_s(self) -> NDArray[np.float64]: ...
    @property
    def u_star_raw_t(self) -> NDArray[np.float64]: ...
    @property
    def u_star_raw_x(self) -> NDArray[np.float64]: ...
    @property
    def u_star_raw_y(self) -> NDArray[np.float64]: ...
    @property
    def nodes(self) -> NDArray[np.float64]: ...
    @property
    def profile_rho(self) -> NDArray[np.float64]: ...
    @property
    def profile_u_star(self) -> NDArray[np.float64]: ...
    @property
    def profile_u(self) -> NDArray[np.float64]: ...
    @property
    def amplitude(self) -> float: ...
    @property
    def rigid(self) -> float: ...
    @property
    def slip_ratio(self) -> float: ...
    @property
    def divergence(self) -> float: ...
    @property
    def t_variation(self) -> float: ...
    @property
    def residual(self) -> float: ...
    @property
    def dropped_row_residual(self) -> float: ...
    @property
    def method(self) -> str: ...

@final
class Couette2dParams:
    def __new__(
        cls,
        *,
        phi: float,
        spot_size: float,
        r_w: float,
        r_outer: float | None,
        cell: float,
        cell_t: float,
        v_inner: float,
        v_outer: float | None,
        kernel: str,
        normalisation: Normalisation | str,
        faces: Faces | str,
        solver: str = "auto",
    ) -> Couette2dParams: ...
    @property
    def phi(self) -> float: ...
    @property
    def spot_size(self) -> float: ...
    @property
    def r_w(self) -> float: ...
    @property
    def r_outer(self) -> float: ...
    @property
    def cell(self) -> float: ...
    @property
    def cell_t(self) -> float: ...
    @property
    def v_inner(self) -> float: ...
    @property
    def v_outer(self) -> float | None: ...
    @property
    def kernel(self) -> str: ...
    @property
    def normalisation(self) -> str: ...
    @property
    def faces(self) -> str: ...
    @property
    def solver(self) -> str: ...

@final
class PlateDrag2dParams:
    def __new__(
        cls,
        *,
        phi: float,
        spot_size: float,
        q0: float,
        depth: float,
        width: float,
        cell: float,
        cell_t: float,
        v_plate: float,
        v_base: float | None,
        kernel: str,
        normalisation: Normalisation | str,
        faces: Faces | str,
        solver: str = "auto",
    ) -> PlateDrag2dParams: ...
    @property
    def phi(self) -> float: ...
    @property
    def spot_size(self) -> float: ...
    @property
    def q0(self) -> float: ...
    @property
    def depth(self) -> float: ...
    @property
    def width(self) -> float: ...
    @property
    def cell(self) -> float: ...
    @property
    def cell_t(self) -> float: ...
    @property
    def v_plate(self) -> float: ...
    @property
    def v_base(self) -> float | None: ...
    @property
    def kernel(self) -> str: ...
    @property
    def normalisation(self) -> str: ...
    @property
    def faces(self) -> str: ...
    @property
    def solver(self) -> str: ...

def couette2d_solve(params: Couette2dParams) -> Shear2dSolution: ...
def plate_drag2d_solve(params: PlateDrag2dParams) -> Shear2dSolution: ...
def march_bin(
    phi: float,
    phi_w: float,
    width: float,
    height: float,
    surcharge: float = 0.0,
    nx: int = 80,
    cfl: float = 0.4,
    limiter: str = "minmod",
    grid: tuple[int, int, float, float, float] | None = None,
    depths: list[float] | None = None,
    all_rows: bool = False,
    plan: bool = False,
) -> Any: ...
def march_hopper(
    phi: float,
    phi_w: float,
    theta_w: float,
    height: float,
    bottom: float,
    surcharge: float = 0.0,
    nx: int = 80,
    cfl: float = 0.4,
    limiter: str = "minmod",
    grid: tuple[int, int, float, float, float] | None = None,
    depths: list[float] | None = None,
    all_rows: bool = False,
    plan: bool = False,
) -> Any: ...
def march_strip(
    phi: float,
    width: float,
    depth: float,
    p_top: NDArray[np.float64],
    psi_top: NDArray[np.float64],
    gravity: float = 1.0,
    periodic: bool = False,
    branch: str = "active",
    cfl: float = 0.4,
    limiter: str = "minmod",
    grid: tuple[int, int, float, float, float] | None = None,
    depths: list[float] | None = None,
    all_rows: bool = False,
    plan: bool = False,
) -> Any: ...
def jump_partner(phi: float, p_a: float, psi_a: float, c: float) -> tuple[float, float]: ...
def shock_states(
    phi: float, p_a: float, psi_a: float, c: float
) -> tuple[tuple[float, float], tuple[float, float]]: ...
def radial_hopper(
    phi: float,
    phi_w: float,
    theta_w: float,
    x: NDArray[np.float64],
    y: NDArray[np.float64],
    branch: str = "passive",
) -> dict[str, Any]: ...

# memory estimates (sfr_core::memory), for the guard of sfr._memory
def memory_flow(nx: int, ny: int, solver: str = "auto") -> tuple[float, str]: ...
def memory_labels(nx: int, ny: int) -> float: ...
def memory_transient(
    nx: int, ny: int, steps: int, every: int, solver: str = "auto", time_scheme: str = "auto"
) -> tuple[float, str]: ...
def memory_couette2d(
    r_w: float, r_outer: float, cell: float, cell_t: float, solver: str = "auto"
) -> tuple[float, int, int, str]: ...
def memory_plate_drag2d(
    depth: float, width: float, cell: float, cell_t: float, solver: str = "auto"
) -> tuple[float, int, int, str]: ...
def memory_mesh(nodes: int) -> float: ...
def memory_march(nx: int, rows: int, grid_cells: int) -> float: ...
def memory_ensemble(nx: int, ny: int, threads: int) -> float: ...
def memory_drain(nx: int, ny: int, frames: int, tracers: int, alive: float) -> float: ...
def multigrid_levels(nx: int, ny: int) -> int | None: ...
def memory_limits() -> tuple[int, int, int, int]: ...
