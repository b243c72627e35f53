"""Type stubs of the compiled module ``sfr._core`` (checked by ``mypy.stubtest``)."""

from typing import Any, ClassVar, TypeAlias, final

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

# the choices (sfr.Kernel, ...): each parameter takes an instance or its lowercase name
@final
class Kernel:
    DISK: ClassVar[Kernel]
    GAUSSIAN: ClassVar[Kernel]
    def __new__(cls, value: Kernel | str) -> Kernel: ...
    @property
    def value(self) -> str: ...

_Kernel: TypeAlias = Kernel | str

@final
class Scheme:
    SG: ClassVar[Scheme]
    CENTRAL: ClassVar[Scheme]
    def __new__(cls, value: Scheme | str) -> Scheme: ...
    @property
    def value(self) -> str: ...

_Scheme: TypeAlias = Scheme | str

@final
class Solver:
    AUTO: ClassVar[Solver]
    DIRECT: ClassVar[Solver]
    MULTIGRID: ClassVar[Solver]
    def __new__(cls, value: Solver | str) -> Solver: ...
    @property
    def value(self) -> str: ...

_Solver: TypeAlias = Solver | str

@final
class Top:
    ABSORBING: ClassVar[Top]
    OUTFLOW: ClassVar[Top]
    def __new__(cls, value: Top | str) -> Top: ...
    @property
    def value(self) -> str: ...

_Top: TypeAlias = Top | str

@final
class SourceRule:
    FLUX: ClassVar[SourceRule]
    DENSITY: ClassVar[SourceRule]
    def __new__(cls, value: SourceRule | str) -> SourceRule: ...
    @property
    def value(self) -> str: ...

_SourceRule: TypeAlias = SourceRule | str

@final
class Gradient:
    LIMITED: ClassVar[Gradient]
    CENTRAL: ClassVar[Gradient]
    def __new__(cls, value: Gradient | str) -> Gradient: ...
    @property
    def value(self) -> str: ...

_Gradient: TypeAlias = Gradient | str

@final
class TimeScheme:
    AUTO: ClassVar[TimeScheme]
    ADI: ClassVar[TimeScheme]
    EULER: ClassVar[TimeScheme]
    def __new__(cls, value: TimeScheme | str) -> TimeScheme: ...
    @property
    def value(self) -> str: ...

_TimeScheme: TypeAlias = TimeScheme | str

@final
class Limiter:
    MINMOD: ClassVar[Limiter]
    MC: ClassVar[Limiter]
    def __new__(cls, value: Limiter | str) -> Limiter: ...
    @property
    def value(self) -> str: ...

_Limiter: TypeAlias = Limiter | str

@final
class Branch:
    ACTIVE: ClassVar[Branch]
    PASSIVE: ClassVar[Branch]
    def __new__(cls, value: Branch | str) -> Branch: ...
    @property
    def value(self) -> str: ...

_Branch: TypeAlias = Branch | str

@final
class Base:
    SMOOTH: ClassVar[Base]
    ROUGH: ClassVar[Base]
    def __new__(cls, value: Base | str) -> Base: ...
    @property
    def value(self) -> str: ...

_Base: TypeAlias = Base | str


# results
@final
class GridInfo:
    @property
    def nx(self) -> int: ...
    @property
    def ny(self) -> int: ...
    @property
    def h(self) -> float: ...
    @property
    def x0(self) -> float: ...
    @property
    def y0(self) -> float: ...

@final
class FlowFields:
    @property
    def drift_x(self) -> NDArray[np.float64]: ...
    @property
    def drift_y(self) -> NDArray[np.float64]: ...
    @property
    def rho(self) -> NDArray[np.float64]: ...
    @property
    def u_star_x(self) -> NDArray[np.float64]: ...
    @property
    def u_star_y(self) -> NDArray[np.float64]: ...
    @property
    def face_ux(self) -> NDArray[np.float64]: ...
    @property
    def face_uy(self) -> NDArray[np.float64]: ...
    @property
    def u_x(self) -> NDArray[np.float64]: ...
    @property
    def u_y(self) -> NDArray[np.float64]: ...
    @property
    def drift_undefined(self) -> int: ...

@final
class SiloParams:
    def __new__(
        cls,
        *,
        phi: float,
        spot_size: float,
        width: float,
        height: float,
        orifice: float,
        cell: float,
        source_strength: float,
        kernel: _Kernel = ...,
        scheme: _Scheme = ...,
        top: _Top = ...,
        source: _SourceRule = ...,
        solver: _Solver = ...,
    ) -> SiloParams: ...
    @property
    def phi(self) -> float: ...
    @property
    def spot_size(self) -> float: ...
    @property
    def width(self) -> float: ...
    @property
    def height(self) -> float: ...
    @property
    def orifice(self) -> float: ...
    @property
    def cell(self) -> float: ...
    @property
    def source_strength(self) -> float: ...
    @property
    def kernel(self) -> Kernel: ...
    @property
    def scheme(self) -> Scheme: ...
    @property
    def top(self) -> Top: ...
    @property
    def source(self) -> SourceRule: ...
    @property
    def solver(self) -> Solver: ...

@final
class SiloTimings:
    @property
    def stress(self) -> float: ...
    @property
    def drift(self) -> float: ...
    @property
    def assembly(self) -> float: ...
    @property
    def factor(self) -> float: ...
    @property
    def solve(self) -> float: ...
    @property
    def velocity(self) -> float: ...
    @property
    def convolution(self) -> float: ...
    def items(self) -> list[tuple[str, float]]: ...

@final
class SiloSolution:
    @property
    def grid(self) -> GridInfo: ...
    @property
    def p(self) -> NDArray[np.float64]: ...
    @property
    def psi(self) -> NDArray[np.float64]: ...
    @property
    def fields(self) -> FlowFields: ...
    @property
    def residual(self) -> float: ...
    @property
    def method(self) -> str: ...
    @property
    def iterations(self) -> int: ...
    @property
    def scale(self) -> float: ...
    @property
    def timings(self) -> SiloTimings: ...

@final
class DomainLabels:
    def __new__(
        cls,
        *,
        region: NDArray[np.int64],
        left: NDArray[np.int64],
        right: NDArray[np.int64],
        bottom: NDArray[np.int64],
        top: NDArray[np.int64],
        boundaries: list[tuple[str, BoundaryKind]],
        cell: float,
        origin: tuple[float, float],
    ) -> DomainLabels: ...
    @property
    def nx(self) -> int: ...
    @property
    def ny(self) -> int: ...

@final
class FlowParams:
    def __new__(
        cls,
        *,
        phi: float,
        spot_size: float,
        body: Any,
        kernel: _Kernel | None = ...,
        scheme: _Scheme = ...,
        solver: _Solver = ...,
        gradient: _Gradient = ...,
    ) -> FlowParams: ...
    @property
    def phi(self) -> float: ...
    @property
    def spot_size(self) -> float: ...
    @property
    def body(self) -> tuple[float, float]: ...
    @property
    def kernel(self) -> Kernel | None: ...
    @property
    def scheme(self) -> Scheme: ...
    @property
    def solver(self) -> Solver: ...
    @property
    def gradient(self) -> Gradient: ...

@final
class FlowTimings:
    @property
    def drift(self) -> float: ...
    @property
    def spot(self) -> float: ...
    @property
    def velocity(self) -> float: ...
    @property
    def convolution(self) -> float: ...
    def items(self) -> list[tuple[str, float]]: ...

@final
class FlowSolution:
    @property
    def grid(self) -> GridInfo: ...
    @property
    def fields(self) -> FlowFields: ...
    @property
    def residual(self) -> float: ...
    @property
    def method(self) -> str: ...
    @property
    def iterations(self) -> int: ...
    @property
    def scale(self) -> float: ...
    @property
    def zero_drift(self) -> bool: ...
    @property
    def boundary_outflow(self) -> list[tuple[str, float]]: ...
    @property
    def timings(self) -> FlowTimings: ...

@final
class TransientParams:
    def __new__(
        cls,
        *,
        phi: float,
        spot_size: float,
        dt: float,
        steps: int,
        body: Any,
        every: int | None = None,
        scheme: _Scheme = ...,
        solver: _Solver = ...,
        gradient: _Gradient = ...,
        time_scheme: _TimeScheme = ...,
    ) -> TransientParams: ...
    @property
    def phi(self) -> float: ...
    @property
    def spot_size(self) -> float: ...
    @property
    def body(self) -> tuple[float, float]: ...
    @property
    def dt(self) -> float: ...
    @property
    def steps(self) -> int: ...
    @property
    def every(self) -> int: ...
    @property
    def time_scheme(self) -> TimeScheme: ...
    @property
    def scheme(self) -> Scheme: ...
    @property
    def solver(self) -> Solver: ...
    @property
    def gradient(self) -> Gradient: ...

@final
class TransientSolution:
    @property
    def grid(self) -> GridInfo: ...
    @property
    def times(self) -> NDArray[np.float64]: ...
    @property
    def totals(self) -> NDArray[np.float64]: ...
    @property
    def injected(self) -> NDArray[np.float64]: ...
    @property
    def exited(self) -> NDArray[np.float64]: ...
    @property
    def residuals(self) -> NDArray[np.float64]: ...
    @property
    def step_seconds(self) -> NDArray[np.float64]: ...
    @property
    def iterations(self) -> NDArray[np.int64]: ...
    @property
    def snapshot_steps(self) -> NDArray[np.int64]: ...
    @property
    def snapshots(self) -> NDArray[np.float64]: ...
    @property
    def method(self) -> str: ...
    @property
    def setup_seconds(self) -> float: ...

@final
class MarchSettings:
    def __new__(
        cls,
        *,
        cfl: float = 0.4,
        limiter: _Limiter = ...,
        grid: tuple[int, int, float, float, float] | None = None,
        depths: list[float] | None = None,
        all_rows: bool = False,
    ) -> MarchSettings: ...
    @property
    def cfl(self) -> float: ...
    @property
    def limiter(self) -> Limiter: ...
    @property
    def depths(self) -> list[float] | None: ...
    @property
    def all_rows(self) -> bool: ...
    @property
    def grid_cells(self) -> int: ...

@final
class MarchForces:
    @property
    def top(self) -> tuple[float, float]: ...
    @property
    def body(self) -> tuple[float, float]: ...
    @property
    def wall_left(self) -> tuple[float, float]: ...
    @property
    def wall_right(self) -> tuple[float, float]: ...
    @property
    def bottom(self) -> tuple[float, float]: ...
    @property
    def residual(self) -> tuple[float, float]: ...

@final
class MarchResult:
    @property
    def zeta(self) -> NDArray[np.float64]: ...
    @property
    def xi(self) -> NDArray[np.float64]: ...
    @property
    def rows_p(self) -> NDArray[np.float64]: ...
    @property
    def rows_psi(self) -> NDArray[np.float64]: ...
    @property
    def rows_jump(self) -> NDArray[np.float64]: ...
    @property
    def sigma_n_left(self) -> NDArray[np.float64]: ...
    @property
    def tau_left(self) -> NDArray[np.float64]: ...
    @property
    def sigma_n_right(self) -> NDArray[np.float64]: ...
    @property
    def tau_right(self) -> NDArray[np.float64]: ...
    @property
    def top(self) -> float: ...
    @property
    def b0(self) -> float: ...
    @property
    def db(self) -> float: ...
    @property
    def xc(self) -> float: ...
    @property
    def forces(self) -> MarchForces: ...
    @property
    def grid_p(self) -> NDArray[np.float64] | None: ...
    @property
    def grid_psi(self) -> NDArray[np.float64] | None: ...
    @property
    def grid_mask(self) -> NDArray[np.float64] | None: ...
    @property
    def grid_jump(self) -> NDArray[np.float64] | None: ...

@final
class RadialHopperField:
    @property
    def p(self) -> NDArray[np.float64]: ...
    @property
    def psi(self) -> NDArray[np.float64]: ...
    @property
    def theta(self) -> NDArray[np.float64]: ...
    @property
    def q(self) -> NDArray[np.float64]: ...
    @property
    def psi_theta(self) -> NDArray[np.float64]: ...
    @property
    def q0(self) -> float: ...

@final
class MeshNodes:
    @property
    def x(self) -> NDArray[np.float64]: ...
    @property
    def y(self) -> NDArray[np.float64]: ...
    @property
    def p(self) -> NDArray[np.float64]: ...
    @property
    def psi(self) -> NDArray[np.float64]: ...
    @property
    def ia(self) -> NDArray[np.int64]: ...
    @property
    def ib(self) -> NDArray[np.int64]: ...
    @property
    def prev_alpha(self) -> NDArray[np.int64]: ...
    @property
    def prev_beta(self) -> NDArray[np.int64]: ...
    @property
    def kind(self) -> NDArray[np.int64]: ...
    @property
    def triangles(self) -> NDArray[np.int64]: ...

@final
class FootingSolution:
    @property
    def qu(self) -> float: ...
    @property
    def fan_angle(self) -> float: ...
    @property
    def mesh(self) -> MeshNodes: ...
    @property
    def base_x(self) -> NDArray[np.float64]: ...
    @property
    def base_sigma(self) -> NDArray[np.float64]: ...

def silo_solve(params: SiloParams) -> SiloSolution: ...
def silo_matrix(
    params: SiloParams,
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
    kernel: _Kernel = ...,
) -> NDArray[np.float64]: ...
def num_threads() -> int: ...
def exact_couette(
    phi: float, r_w: float, x: NDArray[np.float64], y: NDArray[np.float64], sense: float = 1.0
) -> tuple[NDArray[np.float64], NDArray[np.float64]]: ...
def exact_plate_drag(
    phi: float, q0: float, x: NDArray[np.float64], y: NDArray[np.float64], direction: float = 1.0
) -> tuple[NDArray[np.float64], NDArray[np.float64]]: ...
def exact_heap(
    phi: float, x: NDArray[np.float64], y: NDArray[np.float64], frame: str = "heap"
) -> tuple[NDArray[np.float64], NDArray[np.float64]]: ...
def exact_silo(
    phi: float, top: float, x: NDArray[np.float64], y: NDArray[np.float64]
) -> tuple[NDArray[np.float64], NDArray[np.float64]]: ...
def couette_solve(
    phi: float,
    spot_size: float,
    r_w: float,
    r_outer: float,
    cell: float,
    kernel: str = "disk",
    normalisation: str = "ustar",
    scheme: str = "sg",
) -> dict[str, Any]: ...
def plate_drag_solve(
    phi: float,
    spot_size: float,
    q0: float,
    depth: float,
    cell: float,
    kernel: str = "disk",
    normalisation: str = "ustar",
    scheme: str = "sg",
    semi_infinite: bool = True,
) -> dict[str, Any]: ...
def heap_solve(phi: float, spot_size: float, depth: float, cell: float, scheme: str = "sg") -> dict[str, Any]: ...
def heap_decay_length(phi: float, spot_size: float) -> float: ...
def inclined_sfr(phi: float, spot_size: float, height: float, cell: float, scheme: str = "sg") -> dict[str, Any]: ...
def planar_shear_sfr(phi: float, spot_size: float, gap: float, cell: float) -> dict[str, Any]: ...
def bagnold_profile(
    s: NDArray[np.float64], excess: NDArray[np.float64], beta: float = 1.0, r_w: float | None = None
) -> NDArray[np.float64]: ...
def couette_excess(
    phi: float, r_w: float, fraction: float, s: NDArray[np.float64], law: str = "torque"
) -> tuple[NDArray[np.float64], float]: ...
def plate_excess(
    phi: float, q0: float, delta_tau: float, s: NDArray[np.float64]
) -> NDArray[np.float64]: ...
def composite(
    u_sfr: NDArray[np.float64], u_bag: NDArray[np.float64], v_wall: float = 1.0
) -> tuple[float, NDArray[np.float64]]: ...
def mc_silo_ensemble(
    phi: float,
    spot_size: float,
    width: float,
    height: float,
    orifice: float,
    cell: float,
    n_spots: int,
    kernel: str = "disk",
    top: str = "absorbing",
    substeps: int = 4,
    max_steps: int = 100000,
    seed: int = 0,
    kernel_velocity: bool = True,
    threads: int | None = None,
    progress: Any = None,
) -> dict[str, Any]: ...
def mc_silo_drain(
    phi: float,
    spot_size: float,
    width: float,
    height: float,
    orifice: float,
    cell: float,
    steps: int,
    tracers: NDArray[np.float64],
    kernel: str = "disk",
    top: str = "absorbing",
    substeps: int = 4,
    spot_volume: float = 0.25,
    record_every: int = 1,
    seed: int = 0,
    threads: int | None = None,
    progress: Any = None,
) -> dict[str, Any]: ...
def moc_half_space(
    phi: float,
    slope: float = 0.0,
    surcharge: float = 0.0,
    branch: _Branch = ...,
    length: float = 10.0,
    n: int = 40,
) -> MeshNodes: ...
def moc_retaining_wall(
    phi: float,
    phi_w: float = 0.0,
    surcharge: float = 1.0,
    branch: _Branch = ...,
    length: float = 10.0,
    n: int = 40,
) -> MeshNodes: ...
def moc_silo(
    phi: float,
    phi_w: float,
    width: float,
    height: float,
    surcharge: float = 0.0,
    n: int = 40,
    branch: _Branch = ...,
) -> MeshNodes: ...
def moc_hopper(
    phi: float,
    phi_w: float,
    theta_w: float,
    height: float,
    bottom: float,
    surcharge: float = 0.0,
    n: int = 40,
    branch: _Branch = ...,
) -> MeshNodes: ...
def moc_footing(
    phi: float,
    half_width: float = 1.0,
    surcharge: float = 0.0,
    cohesion: float = 0.0,
    gamma: float = 1.0,
    base: _Base = ...,
    n: int = 80,
    fan_density: float = 20.0,
) -> FootingSolution: ...
def moc_to_grid(
    x: NDArray[np.float64],
    y: NDArray[np.float64],
    p: NDArray[np.float64],
    psi: NDArray[np.float64],
    triangles: NDArray[np.int64],
    grid: tuple[int, int, float, float, float],
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]: ...
def mc_heap_stationary(
    phi: float,
    spot_size: float,
    depth: float,
    width: float,
    cell: float,
    n_walkers: int,
    burn_in: int = 60,
    steps: int = 200,
    substeps: int = 2,
    seed: int = 0,
    threads: int | None = None,
) -> dict[str, Any]: ...
def moc_cauchy(
    x: NDArray[np.float64],
    y: NDArray[np.float64],
    p: NDArray[np.float64],
    psi: NDArray[np.float64],
    phi: float,
    inward: tuple[float, float] = ...,
    body: tuple[float, float] = ...,
) -> MeshNodes: ...
def moc_goursat(
    alpha_line: NDArray[np.float64],
    beta_line: NDArray[np.float64],
    phi: float,
    body: tuple[float, float] = ...,
) -> MeshNodes: ...
def check_boundary_kind(kind: BoundaryKind) -> None: ...
def flow_solve(
    labels: DomainLabels,
    p: NDArray[np.float64],
    psi: NDArray[np.float64],
    params: FlowParams,
    shocks: NDArray[np.bool_] | None = None,
) -> FlowSolution: ...
def flow_transient(
    labels: DomainLabels,
    p: NDArray[np.float64],
    psi: NDArray[np.float64],
    params: TransientParams,
    progress: Any = None,
    shocks: NDArray[np.bool_] | None = None,
) -> TransientSolution: ...
def couette2d_solve(
    phi: float,
    spot_size: float,
    r_w: float,
    r_outer: float,
    cell: float,
    cell_t: float,
    v_inner: float = 1.0,
    v_outer: float | None = ...,
    kernel: str = "disk",
    normalisation: str = "ustar",
    faces: str = "exact",
) -> dict[str, Any]: ...
def plate_drag2d_solve(
    phi: float,
    spot_size: float,
    q0: float,
    depth: float,
    width: float,
    cell: float,
    cell_t: float,
    v_plate: float = 1.0,
    v_base: float | None = None,
    kernel: str = "disk",
    normalisation: str = "ustar",
    faces: str = "exact",
) -> dict[str, Any]: ...
def march_bin(
    phi: float,
    phi_w: float,
    width: float,
    height: float,
    surcharge: float = 0.0,
    nx: int = 80,
    settings: MarchSettings | None = None,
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
    settings: MarchSettings | None = None,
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
    branch: _Branch = ...,
    settings: MarchSettings | None = None,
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
    branch: _Branch = ...,
) -> RadialHopperField: ...

# memory estimates (sfr_core::memory), for the guard of sfr._memory
def memory_flow(nx: int, ny: int, solver: _Solver = ...) -> tuple[float, str]: ...
def memory_labels(nx: int, ny: int) -> float: ...
def memory_transient(
    nx: int, ny: int, steps: int, every: int, solver: _Solver = ..., time_scheme: _TimeScheme = ...
) -> tuple[float, str]: ...
def memory_couette2d(r_w: float, r_outer: float, cell: float, cell_t: float) -> tuple[float, int, int]: ...
def memory_plate_drag2d(depth: float, width: float, cell: float, cell_t: float) -> tuple[float, int, int]: ...
def memory_mesh(nodes: int) -> float: ...
def memory_march(nx: int, rows: int, grid_cells: int) -> float: ...
def memory_ensemble(nx: int, ny: int, threads: int) -> float: ...
def memory_drain(nx: int, ny: int, frames: int, tracers: int, alive: float) -> float: ...
def multigrid_levels(nx: int, ny: int) -> int | None: ...
def memory_limits() -> tuple[int, int, int, int]: ...
