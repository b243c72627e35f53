//! Peak-memory estimates (bytes) of the entry points whose memory grows with their
//! inputs, from the core's own plan of the work: the solver [`crate::spot::solve_spot`]
//! would pick (multigrid levels from [`crate::spot::multigrid::plan_levels`], the direct LU
//! fill [`crate::spot::direct_memory_estimate`]), the arrays each stage allocates, the
//! rows the marching solver keeps, the snapshots and frames a run records.
//!
//! The bindings' callers compare these with the memory available and refuse a request
//! up front (the guard is in Python, `sfr._memory`); the core itself only enforces its
//! hard limits ([`crate::mesh::MAX_CELLS`], [`crate::spot::DIRECT_MAX_CELLS`], ...).
//! The per-cell constants are calibrated against the peak resident set size of the
//! bindings (measured in `tests/test_memory.py`, which checks every estimate listed
//! there is within a factor 2 of the measured peak).

use crate::spot::multigrid::{plan_levels, COARSEST_MAX};
use crate::spot::{direct_memory_estimate, SolverChoice, AUTO_MULTIGRID_CELLS};

/// Bytes of one `f64`.
const F64: f64 = 8.0;

/// The flow pipeline around the spot solve, per cell: stress `(p, psi)`, drift (two
/// components and flags), mask, `rho`, `u*` on faces and cells, the convolved velocity,
/// the FFT buffers of the convolution and the copies of the inputs. Calibrated with
/// the solver terms below on measured peaks (a multigrid silo of 1024 x 2048 cells
/// peaks at 147 B/cell above the interpreter; the direct solve of 1024² at 2.9 GB).
pub const FLOW_BYTES_PER_CELL: f64 = 90.0;

/// The multigrid solver's fine level per cell: the `f64` five-point stencil with its
/// right-hand side, the BiCGStab vectors, the solution.
pub const MULTIGRID_FINE_BYTES_PER_CELL: f64 = 40.0;

/// Each multigrid level (the fine one included) per cell: the `f32` stencil copy, the
/// restricted drift, mask and boundary data, two work vectors.
pub const MULTIGRID_LEVEL_BYTES_PER_CELL: f64 = 24.0;

/// The direct solver per cell besides the LU fill: the CSC matrix (five entries of
/// value and index, column pointers), right-hand side and solution.
pub const DIRECT_BYTES_PER_CELL: f64 = 104.0;

/// The Peaceman–Rachford transient per cell: the two split operators' tridiagonal
/// factors and work arrays (16 arrays of `f64`).
pub const ADI_BYTES_PER_CELL: f64 = 16.0 * F64;

/// A labelled domain of the Python layer per cell: the `int64` region labels and the
/// temporaries of a preset's geometry (cell-centre coordinates, comparisons).
pub const LABEL_BYTES_PER_CELL: f64 = 48.0;

/// Which solver [`crate::spot::solve_spot`] uses for an `nx` x `ny` grid under `choice`
/// (`"multigrid"` or `"direct"`; a `Multigrid` choice the grid does not allow is
/// reported as `"multigrid"`: the solve refuses it with its own message).
pub fn spot_method(nx: usize, ny: usize, choice: SolverChoice) -> &'static str {
    let mg_ok = plan_levels(nx, ny, COARSEST_MAX).is_some();
    let mg = match choice {
        SolverChoice::Direct => false,
        SolverChoice::Multigrid => true,
        SolverChoice::Auto => mg_ok && nx.saturating_mul(ny) > AUTO_MULTIGRID_CELLS,
    };
    if mg {
        "multigrid"
    } else {
        "direct"
    }
}

/// Bytes of the multigrid hierarchy of an `nx` x `ny` grid: the fine level, every
/// level of [`plan_levels`] and the LU of the coarsest (`None` where multigrid does not
/// apply).
pub fn multigrid_bytes(nx: usize, ny: usize) -> Option<f64> {
    let levels = plan_levels(nx, ny, COARSEST_MAX)?;
    let (mut a, mut b, mut sum) = (nx, ny, 0.0);
    for _ in 0..levels {
        sum += (a * b) as f64 * MULTIGRID_LEVEL_BYTES_PER_CELL;
        a /= 2;
        b /= 2;
    }
    let coarsest = (a * 2) * (b * 2);
    Some((nx * ny) as f64 * MULTIGRID_FINE_BYTES_PER_CELL + sum + direct_bytes(coarsest))
}

/// Bytes of the direct solve of `n` unknowns: matrix, vectors and the LU fill.
pub fn direct_bytes(n: usize) -> f64 {
    n as f64 * DIRECT_BYTES_PER_CELL + direct_memory_estimate(n)
}

/// `(bytes, method)` of the spot solve of an `nx` x `ny` grid under `choice`.
pub fn spot_bytes(nx: usize, ny: usize, choice: SolverChoice) -> (f64, &'static str) {
    let method = spot_method(nx, ny, choice);
    let n = nx.saturating_mul(ny);
    let bytes = match method {
        "multigrid" => multigrid_bytes(nx, ny).unwrap_or(n as f64 * MULTIGRID_FINE_BYTES_PER_CELL),
        _ => direct_bytes(n),
    };
    (bytes, method)
}

/// `(bytes, method)` of a steady flow on an `nx` x `ny` grid (silo preset or labelled
/// domain): stress, drift, spot solve, `u*`, convolution and the result fields.
pub fn flow_bytes(nx: usize, ny: usize, choice: SolverChoice) -> (f64, &'static str) {
    let (solve, method) = spot_bytes(nx, ny, choice);
    (nx.saturating_mul(ny) as f64 * FLOW_BYTES_PER_CELL + solve, method)
}

/// Bytes of the labels of an `nx` x `ny` domain built in the Python layer.
pub fn label_bytes(nx: usize, ny: usize) -> f64 {
    nx as f64 * ny as f64 * LABEL_BYTES_PER_CELL
}

/// `(bytes, method)` of a transient run of `steps` steps keeping `rho` every `every`
/// steps: the time stepper (ADI factors or the implicit solver; `"auto"` may build
/// both), the per-step records and the snapshots (held twice at the end: the core's
/// list and the array handed to numpy). `time_scheme`: `"adi"`, `"euler"` or `"auto"`.
pub fn transient_bytes(
    nx: usize,
    ny: usize,
    steps: usize,
    every: usize,
    choice: SolverChoice,
    time_scheme: &str,
) -> (f64, &'static str) {
    let n = nx as f64 * ny as f64;
    let (implicit, method) = spot_bytes(nx, ny, choice);
    let adi = n * ADI_BYTES_PER_CELL;
    let stepper = match time_scheme {
        "adi" => adi,
        "euler" => implicit,
        _ => adi + implicit,
    };
    let snaps = (steps / every.max(1) + 1) as f64;
    let bytes = n * FLOW_BYTES_PER_CELL + stepper + 2.0 * snaps * n * F64 + steps as f64 * 6.0 * F64;
    (bytes, if time_scheme == "adi" { "adi" } else { method })
}

/// `(bytes, method)` of a flow on a tensor (polar or x-periodic) grid of `ns` x `nt`
/// cells under `choice`: the spot solve the tensor grid would use (the rule of
/// [`spot_method`] on the row form `nt` fast, [`crate::polar::Spot2d::solve_with`]: the
/// multigrid hierarchy or the direct LU) and the fields (three velocities in four
/// components each, density, drift, convolution).
pub fn tensor_flow_bytes(ns: usize, nt: usize, choice: SolverChoice) -> (f64, &'static str) {
    let (solve, method) = spot_bytes(nt, ns, choice);
    (ns.saturating_mul(nt) as f64 * (FLOW_BYTES_PER_CELL + 12.0 * F64) + solve, method)
}

/// Bytes of a characteristic mesh of at most `nodes` nodes (each node's position,
/// stress, parents, and the arrays handed to Python), capped by the solver's
/// [`crate::stress::characteristics::MAX_NODES`].
pub fn mesh_bytes(nodes: usize) -> f64 {
    nodes.min(crate::stress::characteristics::MAX_NODES) as f64 * 160.0
}

/// Bytes of a marched stress field keeping `rows` rows of `nx` cells (`p`, `psi`,
/// jump indicator, depth and wall stresses per row), the march's work rows, and its
/// interpolation onto a grid of `grid_cells` cells (`p`, `psi`, mask, jump).
pub fn march_bytes(nx: usize, rows: usize, grid_cells: usize) -> f64 {
    rows as f64 * (3.0 * F64 * nx as f64 + 5.0 * F64) + 40.0 * F64 * nx as f64 + 5.0 * F64 * grid_cells as f64
}

/// Bytes of a Monte Carlo ensemble on an `nx` x `ny` silo grid with `threads` workers:
/// the spot domain (drift, normalisation), one set of counters per worker (visits,
/// face crossings, kernel sums), the result fields.
pub fn ensemble_bytes(nx: usize, ny: usize, threads: usize) -> f64 {
    let n = nx as f64 * ny as f64;
    n * FLOW_BYTES_PER_CELL + threads.max(1) as f64 * 5.0 * F64 * n
}

/// Bytes of a Monte Carlo drain on an `nx` x `ny` silo grid: `frames` recorded frames
/// of `tracers` tracer positions and of the spots alive (about `alive` each), plus the
/// spot domain and the live spots' state.
pub fn drain_bytes(nx: usize, ny: usize, frames: usize, tracers: usize, alive: f64) -> f64 {
    let n = nx as f64 * ny as f64;
    let per_frame = 2.0 * F64 * (tracers as f64 + alive) + 4.0 * F64;
    n * FLOW_BYTES_PER_CELL + frames as f64 * per_frame + alive * 160.0 + tracers as f64 * 4.0 * F64
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn method_follows_the_solvers_choice() {
        assert_eq!(spot_method(2000, 2000, SolverChoice::Auto), "multigrid");
        assert_eq!(spot_method(2001, 2000, SolverChoice::Auto), "direct");
        assert_eq!(spot_method(64, 64, SolverChoice::Auto), "direct"); // below AUTO_MULTIGRID_CELLS
        assert_eq!(spot_method(64, 64, SolverChoice::Multigrid), "multigrid");
    }

    #[test]
    fn estimates_grow_with_the_grid() {
        let (mg, _) = flow_bytes(2048, 2048, SolverChoice::Multigrid);
        let (d, _) = flow_bytes(2048, 2048, SolverChoice::Direct);
        assert!(d > 2.0 * mg, "the LU fill dominates: {d} vs {mg}");
        let n = 2048.0 * 2048.0;
        assert!(mg > n * FLOW_BYTES_PER_CELL && mg < n * 300.0);
        assert!(march_bytes(100, 10, 0) < march_bytes(100, 20, 0));
        let (t1, _) = transient_bytes(100, 100, 100, 1, SolverChoice::Auto, "adi");
        let (t2, _) = transient_bytes(100, 100, 100, 10, SolverChoice::Auto, "adi");
        assert!(t1 > t2);
    }

    #[test]
    fn tensor_grids_follow_their_solver() {
        // an annulus of 512 x 2048 cells: multigrid under auto, far below the LU's fill
        let (mg, m) = tensor_flow_bytes(512, 2048, SolverChoice::Auto);
        let (d, dm) = tensor_flow_bytes(512, 2048, SolverChoice::Direct);
        assert_eq!((m, dm), ("multigrid", "direct"));
        assert!(d > 2.0 * mg, "{d} vs {mg}");
        // the preset's odd azimuthal count does not halve: direct
        assert_eq!(tensor_flow_bytes(100, 127, SolverChoice::Auto).1, "direct");
        assert_eq!(tensor_flow_bytes(100, 126, SolverChoice::Auto).1, "direct");
        // small: LU
    }
}
