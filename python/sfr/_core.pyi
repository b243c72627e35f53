"""Type stubs of the compiled module ``sfr._core`` (checked by ``mypy.stubtest``)."""

from typing import Any, final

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
    solver: str = "auto",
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
    solver: str = "auto",
) -> dict[str, Any]: ...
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
