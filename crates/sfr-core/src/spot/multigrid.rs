//! Geometric multigrid for the spot equation on every structured mesh: uniform
//! Cartesian grids ([`SpotProblem`]) and the tensor grids of [`crate::polar`] (annulus,
//! sector, planar periodic or with side walls), through [`MgLevel`].
//!
//! The fine operator is the five-point finite-volume stencil [`Stencil5`] (row form, `x`
//! fast, optionally periodic in `x`: the seam is coupled in every sweep, residual and
//! prolongation). Coarse levels are *rediscretised* by the mesh ([`MgLevel::mg_coarsen`]):
//! 2×2 cells are merged, the drift is the mean of the fine drifts, boundary faces are
//! Dirichlet (homogeneous) where any fine face below them is, outflow where any is, else
//! walls, and the same Scharfetter–Gummel fluxes are used on the coarse cells — so every
//! level is an M-matrix whatever its cell Péclet number. A pinned cell (singular
//! walls-only problem, [`Hierarchy::for_mesh`]) is an identity row on the fine level and a
//! zero-correction cell on the coarse ones.
//! Restriction sums the four fine residuals (the coarse finite-volume balance; it is
//! fused with the residual computation); prolongation is bilinear. Smoothing is
//! red–black Gauss–Seidel in one pass over memory, parallel over blocks of rows and
//! bit-identical for any thread count. The coarsest level (at most [`COARSEST_MAX`]
//! cells, reached by halving while both sizes are even) is solved by faer's sparse LU.
//!
//! The V-cycle (the preconditioner) stores its coefficients in `f32`: it only has to
//! approximate `A⁻¹`, and halving the bytes it streams is the largest single saving on
//! grids that do not fit in cache. The outer iteration uses the `f64` operator for
//! every residual, so the answer is accurate to the requested tolerance: V-cycles are
//! applied as a stationary iteration while each reduces the residual by at least
//! [`STALL_FACTOR`], and BiCGStab (preconditioned by the same V-cycle) takes over from
//! the current iterate otherwise. Every reduction is summed in fixed-size chunks in a
//! fixed order, so the result does not depend on the number of threads.

use crate::error::{Result, SfrError};
use crate::mesh::Grid;
use crate::par::SyncPtr;
use crate::spot::{Boundaries, FaceBc, SpotProblem, Stencil5};
use rayon::prelude::*;

/// Largest coarsest level (cells) factorised directly.
pub const COARSEST_MAX: usize = 4096;
/// Largest coarsest level for which multigrid is still used at all.
pub const COARSEST_LIMIT: usize = 1 << 17;
/// Reduction chunk (deterministic summation).
const CHUNK: usize = 1 << 14;
/// Row block of the fused red–black sweep.
const BLOCK: usize = 32;
/// A V-cycle iteration that reduces the residual by less than this hands over to BiCGStab.
pub const STALL_FACTOR: f64 = 0.5;

/// Deterministic parallel dot product.
pub fn dot(a: &[f64], b: &[f64]) -> f64 {
    let partial: Vec<f64> = a
        .par_chunks(CHUNK)
        .zip(b.par_chunks(CHUNK))
        .map(|(x, y)| x.iter().zip(y).map(|(p, q)| p * q).sum::<f64>())
        .collect();
    partial.iter().sum()
}

/// Deterministic parallel 2-norm.
pub fn norm(a: &[f64]) -> f64 {
    dot(a, a).sqrt()
}

/// Coefficient storage of a five-point operator (`f64`, or `f32` in the preconditioner).
pub trait Coef: Copy + Send + Sync + Into<f64> + 'static {
    /// Rounds an `f64` coefficient to the storage type.
    fn from_f64(v: f64) -> Self;
}
impl Coef for f64 {
    #[inline]
    fn from_f64(v: f64) -> Self {
        v
    }
}
impl Coef for f32 {
    #[inline]
    fn from_f64(v: f64) -> Self {
        v as f32
    }
}

/// A borrowed five-point operator (row form, see [`Stencil5`]; `periodic`: `x` wraps).
#[derive(Clone, Copy)]
pub struct Op<'a, T: Coef> {
    nx: usize,
    ny: usize,
    periodic: bool,
    diag: &'a [T],
    w: &'a [T],
    e: &'a [T],
    s: &'a [T],
    n: &'a [T],
}

impl<'a, T: Coef> Op<'a, T> {
    /// `A x` at cell `(i, j)`.
    #[inline(always)]
    fn row_dot(&self, x: &[f64], i: usize, j: usize) -> f64 {
        let (nx, ny) = (self.nx, self.ny);
        let k = j * nx + i;
        let mut v = self.diag[k].into() * x[k];
        if i > 0 {
            v += self.w[k].into() * x[k - 1];
        } else if self.periodic {
            v += self.w[k].into() * x[k + nx - 1];
        }
        if i + 1 < nx {
            v += self.e[k].into() * x[k + 1];
        } else if self.periodic {
            v += self.e[k].into() * x[k + 1 - nx];
        }
        if j > 0 {
            v += self.s[k].into() * x[k - nx];
        }
        if j + 1 < ny {
            v += self.n[k].into() * x[k + nx];
        }
        v
    }

    /// `y = A x`.
    pub fn apply(&self, x: &[f64], y: &mut [f64]) {
        let nx = self.nx;
        y.par_chunks_mut(nx).enumerate().for_each(|(j, yr)| {
            for (i, v) in yr.iter_mut().enumerate() {
                *v = self.row_dot(x, i, j);
            }
        });
    }

    /// `r = b - A x`.
    pub fn residual(&self, b: &[f64], x: &[f64], r: &mut [f64]) {
        let nx = self.nx;
        r.par_chunks_mut(nx).enumerate().for_each(|(j, rr)| {
            for (i, v) in rr.iter_mut().enumerate() {
                *v = b[j * nx + i] - self.row_dot(x, i, j);
            }
        });
    }

    /// Sum of the residual `b - A x` over each 2×2 block: the coarse right-hand side.
    fn restrict_residual(&self, b: &[f64], x: &[f64], rc: &mut [f64]) {
        let nx = self.nx;
        let cnx = nx / 2;
        rc.par_chunks_mut(cnx).enumerate().for_each(|(jc, row)| {
            for (ic, v) in row.iter_mut().enumerate() {
                let (i, j) = (2 * ic, 2 * jc);
                let k = j * nx + i;
                *v = b[k] + b[k + 1] + b[k + nx] + b[k + nx + 1]
                    - self.row_dot(x, i, j)
                    - self.row_dot(x, i + 1, j)
                    - self.row_dot(x, i, j + 1)
                    - self.row_dot(x, i + 1, j + 1);
            }
        });
    }

    /// Gauss–Seidel update of the cells of one colour (`(i + j) % 2 == color`) in row `j`
    /// (periodic rows of even length keep the colouring across the seam; an odd one only
    /// reads a cell of its own row updated in the same call, on the same thread).
    ///
    /// # Safety
    /// `x` must point to `nx * ny` values, and no other thread may write row `j` or
    /// the other-colour cells of rows `j - 1 ..= j + 1` meanwhile.
    #[inline]
    unsafe fn gs_row(&self, b: &[f64], x: *mut f64, j: usize, color: usize) {
        let (nx, ny) = (self.nx, self.ny);
        let o = j * nx;
        let mut i = (j + color) % 2;
        while i < nx {
            let k = o + i;
            let mut v = b[k];
            if i > 0 {
                v -= self.w[k].into() * *x.add(k - 1);
            } else if self.periodic {
                v -= self.w[k].into() * *x.add(k + nx - 1);
            }
            if i + 1 < nx {
                v -= self.e[k].into() * *x.add(k + 1);
            } else if self.periodic {
                v -= self.e[k].into() * *x.add(k + 1 - nx);
            }
            if j > 0 {
                v -= self.s[k].into() * *x.add(k - nx);
            }
            if j + 1 < ny {
                v -= self.n[k].into() * *x.add(k + nx);
            }
            *x.add(k) = v / self.diag[k].into();
            i += 2;
        }
    }

    /// One red–black Gauss–Seidel sweep (first colour 0 then 1; `reverse` swaps them),
    /// fused into a single pass over memory: inside each block of rows, the second
    /// colour of row `j - 1` is updated right after the first colour of row `j`, and the
    /// two block-edge rows of the second colour are finished after all blocks. The
    /// result is exactly that of the two-pass sweep (each colour only reads the other),
    /// whatever the blocking or the number of threads.
    fn rbgs(&self, b: &[f64], x: &mut [f64], reverse: bool) {
        let ny = self.ny;
        let (c0, c1) = if reverse { (1, 0) } else { (0, 1) };
        let nblocks = ny.div_ceil(BLOCK);
        let ptr = SyncPtr(x.as_mut_ptr());
        (0..nblocks).into_par_iter().for_each(|blk| {
            let p = ptr;
            let (j0, j1) = (blk * BLOCK, ((blk + 1) * BLOCK).min(ny));
            for j in j0..j1 {
                // SAFETY: this task owns rows j0..j1 for colour c0 and rows j0+1..j1-1
                // for colour c1; the c1 cells of its edge rows (read by neighbours' c0
                // updates) are written only in the second phase below.
                unsafe {
                    self.gs_row(b, p.0, j, c0);
                    if j >= j0 + 2 {
                        self.gs_row(b, p.0, j - 1, c1);
                    }
                }
            }
        });
        (0..nblocks).into_par_iter().for_each(|blk| {
            let p = ptr;
            let (j0, j1) = (blk * BLOCK, ((blk + 1) * BLOCK).min(ny));
            // SAFETY: every c0 cell is final; the rows written here are distinct.
            unsafe {
                self.gs_row(b, p.0, j0, c1);
                if j1 - 1 > j0 {
                    self.gs_row(b, p.0, j1 - 1, c1);
                }
            }
        });
    }

    /// Reference two-pass red–black sweep (tests only).
    #[cfg(test)]
    fn rbgs_two_pass(&self, b: &[f64], x: &mut [f64], reverse: bool) {
        let (c0, c1) = if reverse { (1, 0) } else { (0, 1) };
        for c in [c0, c1] {
            for j in 0..self.ny {
                // SAFETY: single-threaded.
                unsafe { self.gs_row(b, x.as_mut_ptr(), j, c) };
            }
        }
    }
}

impl Stencil5 {
    /// Adds `c` to every diagonal entry.
    pub fn add_to_diagonal(&mut self, c: f64) {
        if c != 0.0 {
            self.diag.par_iter_mut().for_each(|d| *d += c);
        }
    }

    /// The operator as a borrowed [`Op`].
    pub fn op(&self) -> Op<'_, f64> {
        Op {
            nx: self.nx,
            ny: self.ny,
            periodic: self.periodic_x,
            diag: &self.diag,
            w: &self.w,
            e: &self.e,
            s: &self.s,
            n: &self.n,
        }
    }

    /// `y = A x`.
    pub fn apply(&self, x: &[f64], y: &mut [f64]) {
        self.op().apply(x, y)
    }

    /// `r = b - A x`.
    pub fn residual(&self, b: &[f64], x: &[f64], r: &mut [f64]) {
        self.op().residual(b, x, r)
    }
}

/// A five-point operator with coefficients rounded to `f32` (the preconditioner's).
struct Stencil32 {
    nx: usize,
    ny: usize,
    periodic: bool,
    c: [Vec<f32>; 5],
}

impl Stencil32 {
    fn new(a: &Stencil5) -> Self {
        let conv = |v: &Vec<f64>| v.par_iter().map(|&x| f32::from_f64(x)).collect::<Vec<f32>>();
        Stencil32 {
            nx: a.nx,
            ny: a.ny,
            periodic: a.periodic_x,
            c: [conv(&a.diag), conv(&a.w), conv(&a.e), conv(&a.s), conv(&a.n)],
        }
    }
    fn op(&self) -> Op<'_, f32> {
        Op {
            nx: self.nx,
            ny: self.ny,
            periodic: self.periodic,
            diag: &self.c[0],
            w: &self.c[1],
            e: &self.c[2],
            s: &self.c[3],
            n: &self.c[4],
        }
    }
    fn len(&self) -> usize {
        self.nx * self.ny
    }
}

/// How the solve went.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MgStats {
    /// Number of levels including the fine one.
    pub levels: usize,
    /// Cells of the coarsest (directly factorised) level.
    pub coarsest_cells: usize,
    /// Outer iterations (V-cycle iterations, then BiCGStab iterations if it took over).
    pub iterations: usize,
    /// V-cycles applied in all.
    pub vcycles: usize,
    /// Whether BiCGStab took over from the stationary V-cycle iteration.
    pub krylov: bool,
    /// Final true relative residual `||b - A x|| / ||b||`.
    pub residual: f64,
    /// Seconds to build the hierarchy (coarse operators + coarsest LU).
    pub setup_seconds: f64,
    /// Seconds in the iterations.
    pub solve_seconds: f64,
}

/// A multigrid hierarchy for one spot problem.
pub struct Hierarchy {
    /// The fine operator in `f64` (outer residuals).
    fine: Stencil5,
    /// Preconditioner levels, fine first.
    levels: Vec<Stencil32>,
    /// Per level: the pinned (fine) or zero-correction (coarse) cell, if any.
    pins: Vec<Option<usize>>,
    /// The pinned cell and its row before pinning (`diag, w, e, s, n, rhs`).
    pinned_row: Option<(usize, [f64; 6])>,
    coarse_lu: faer::sparse::linalg::solvers::Lu<usize, f64>,
    /// Pre- and post-smoothing sweeps.
    pub sweeps: usize,
    /// A V-cycle iteration reducing the residual by less than this hands over to
    /// BiCGStab (default [`STALL_FACTOR`]; 0 forces BiCGStab after the first cycle).
    pub stall_factor: f64,
    setup_seconds: f64,
    vcycles: usize,
    /// Per coarse level: right-hand side and correction buffers of the V-cycle.
    work: Vec<(Vec<f64>, Vec<f64>)>,
}

fn coarse_bcs(fine: &Boundaries, cnx: usize, cny: usize) -> Boundaries {
    Boundaries {
        left: coarse_faces(&fine.left, cny),
        right: coarse_faces(&fine.right, cny),
        bottom: coarse_faces(&fine.bottom, cnx),
        top: coarse_faces(&fine.top, cnx),
    }
}

/// The `n` coarse boundary faces over pairs of fine ones
/// ([`crate::mesh::BoundaryKind::coarse_merge`]: the conditions of a homogeneous
/// correction, whatever the fine values).
pub fn coarse_faces(v: &[FaceBc], n: usize) -> Vec<FaceBc> {
    (0..n).map(|c| crate::mesh::BoundaryKind::coarse_merge(v[2 * c].kind(), v[2 * c + 1].kind()).face_bc()).collect()
}

/// Mean of the drift over the material children of each coarse cell.
fn coarse_drift(g: &Grid, d: &[f64], mask: Option<&[bool]>, cnx: usize, cny: usize) -> Vec<f64> {
    let mut c = vec![0.0; cnx * cny];
    c.par_chunks_mut(cnx).enumerate().for_each(|(jc, row)| {
        for (ic, v) in row.iter_mut().enumerate() {
            let (i, j) = (2 * ic, 2 * jc);
            let kids = [g.idx(i, j), g.idx(i + 1, j), g.idx(i, j + 1), g.idx(i + 1, j + 1)];
            let (mut sum, mut cnt) = (0.0, 0usize);
            for k in kids {
                if mask.is_none_or(|m| m[k]) {
                    sum += d[k];
                    cnt += 1;
                }
            }
            *v = if cnt > 0 { sum / cnt as f64 } else { 0.0 };
        }
    });
    c
}

/// A coarse cell is material if any of its children is.
fn coarse_mask(g: &Grid, m: &[bool], cnx: usize, cny: usize) -> Vec<bool> {
    (0..cnx * cny)
        .into_par_iter()
        .map(|q| {
            let (ic, jc) = (q % cnx, q / cnx);
            let (i, j) = (2 * ic, 2 * jc);
            m[g.idx(i, j)] || m[g.idx(i + 1, j)] || m[g.idx(i, j + 1)] || m[g.idx(i + 1, j + 1)]
        })
        .collect()
}

/// Whether multigrid applies to a grid (it can be halved down to at most
/// `coarsest_max` cells, and that coarsest grid has at most [`COARSEST_LIMIT`]),
/// and the number of levels it would use. The same rule for every mesh of
/// [`MgLevel`] (`nx`, `ny`: the fast and slow cell counts; a periodic `x` halves like
/// a closed one).
pub fn plan_levels(nx: usize, ny: usize, coarsest_max: usize) -> Option<usize> {
    let (mut a, mut b, mut levels) = (nx, ny, 1);
    while a * b > coarsest_max && a % 2 == 0 && b % 2 == 0 && a >= 4 && b >= 4 {
        a /= 2;
        b /= 2;
        levels += 1;
    }
    if levels > 1 && a * b <= COARSEST_LIMIT {
        Some(levels)
    } else {
        None
    }
}

/// A mesh level the multigrid hierarchy is built from: a structured mesh of `nx x ny`
/// cells (row form, `x` fast) that supplies its five-point operator and its 2×2
/// coarsening (same extents, half the cells each way, rediscretised with the same
/// fluxes). Implemented by the Cartesian [`SpotProblem`] and the tensor-grid
/// [`crate::polar::Spot2d`] (polar, sector, periodic planar).
pub trait MgLevel {
    /// The owned coarse level.
    type Coarse: MgLevel<Coarse = Self::Coarse>;
    /// `(nx, ny)`: cells along the fast and the slow index.
    fn mg_shape(&self) -> (usize, usize);
    /// The level's operator with its right-hand side, plus `shift` times each cell's
    /// volume on the diagonal (the matrix of an implicit time step; 0 for steady).
    fn mg_stencil(&self, shift: f64) -> Result<Stencil5>;
    /// The 2×2-merged level (both sizes are even).
    fn mg_coarsen(&self) -> Result<Self::Coarse>;
}

/// An owned coarse level of a Cartesian [`SpotProblem`].
pub struct CartesianLevel {
    grid: Grid,
    dx: Vec<f64>,
    dy: Vec<f64>,
    bcs: Boundaries,
    mask: Option<Vec<bool>>,
    spot_size: f64,
    scheme: crate::spot::flux::FluxScheme,
}

impl CartesianLevel {
    fn problem(&self) -> SpotProblem<'_> {
        SpotProblem {
            grid: &self.grid,
            dx: &self.dx,
            dy: &self.dy,
            spot_size: self.spot_size,
            bcs: &self.bcs,
            scheme: self.scheme,
            mask: self.mask.as_deref(),
        }
    }
}

impl MgLevel for SpotProblem<'_> {
    type Coarse = CartesianLevel;
    fn mg_shape(&self) -> (usize, usize) {
        (self.grid.nx, self.grid.ny)
    }
    fn mg_stencil(&self, shift: f64) -> Result<Stencil5> {
        let mut a = self.stencil()?;
        a.add_to_diagonal(shift * self.grid.h * self.grid.h);
        Ok(a)
    }
    /// The Cartesian way: drift = mean of the material children, a coarse cell is
    /// material if any child is, boundary faces merged pairwise, cell `2h`.
    fn mg_coarsen(&self) -> Result<CartesianLevel> {
        let g = self.grid;
        let (cnx, cny) = (g.nx / 2, g.ny / 2);
        Ok(CartesianLevel {
            grid: Grid::new(cnx, cny, 2.0 * g.h, g.x0, g.y0)?,
            dx: coarse_drift(g, self.dx, self.mask, cnx, cny),
            dy: coarse_drift(g, self.dy, self.mask, cnx, cny),
            bcs: coarse_bcs(self.bcs, cnx, cny),
            mask: self.mask.map(|m| coarse_mask(g, m, cnx, cny)),
            spot_size: self.spot_size,
            scheme: self.scheme,
        })
    }
}

impl MgLevel for CartesianLevel {
    type Coarse = CartesianLevel;
    fn mg_shape(&self) -> (usize, usize) {
        (self.grid.nx, self.grid.ny)
    }
    fn mg_stencil(&self, shift: f64) -> Result<Stencil5> {
        self.problem().mg_stencil(shift)
    }
    fn mg_coarsen(&self) -> Result<CartesianLevel> {
        self.problem().mg_coarsen()
    }
}

/// Makes row `k` the identity (`x_k = rhs_k`): the pinned cell of a singular problem
/// on the fine level, a zero-correction cell on the coarse ones.
fn pin_stencil_row(a: &mut Stencil5, k: usize, rhs: f64) {
    a.diag[k] = 1.0;
    a.w[k] = 0.0;
    a.e[k] = 0.0;
    a.s[k] = 0.0;
    a.n[k] = 0.0;
    a.rhs[k] = rhs;
}

impl Hierarchy {
    /// Builds the hierarchy (errors if the grid cannot be coarsened, see [`plan_levels`]).
    pub fn new(problem: &SpotProblem<'_>) -> Result<Self> {
        Self::with_coarsest(problem, COARSEST_MAX)
    }

    /// As [`Hierarchy::new`], halving until the coarsest level has at most
    /// `coarsest_max` cells.
    pub fn with_coarsest(problem: &SpotProblem<'_>, coarsest_max: usize) -> Result<Self> {
        Self::build(problem, coarsest_max, 0.0, None)
    }

    /// A hierarchy for the shifted operator `A + c |cell| I` (`|cell|` = cell area on each
    /// level), the matrix of an implicit time step of the spot equation.
    pub fn with_shift(problem: &SpotProblem<'_>, shift_per_area: f64) -> Result<Self> {
        if !(shift_per_area.is_finite() && shift_per_area >= 0.0) {
            return Err(SfrError::invalid("shift", shift_per_area, "finite and >= 0"));
        }
        Self::build(problem, COARSEST_MAX, shift_per_area, None)
    }

    /// The hierarchy of any mesh level ([`MgLevel`]), coarsest level at most
    /// `coarsest_max` cells. `pin`: the flat index of a cell whose row is replaced by
    /// `rho_pin = 1` (the pinned cell of a singular walls-only problem); on every coarse
    /// level the cell containing it is a zero-correction (Dirichlet) cell, so that no
    /// level keeps the null space of the unpinned operator.
    pub fn for_mesh<L: MgLevel>(fine: &L, coarsest_max: usize, pin: Option<usize>) -> Result<Self> {
        Self::build(fine, coarsest_max, 0.0, pin)
    }

    fn build<L: MgLevel>(problem: &L, coarsest_max: usize, shift: f64, pin: Option<usize>) -> Result<Self> {
        let t0 = std::time::Instant::now();
        let (nx0, ny0) = problem.mg_shape();
        let nlev = plan_levels(nx0, ny0, coarsest_max.max(4)).ok_or_else(|| {
            SfrError::Solver(format!(
                "multigrid needs a grid that halves (both sizes even) down to at most {COARSEST_LIMIT} cells; {nx0} x {ny0} does not"
            ))
        })?;
        if let Some(k) = pin {
            if k >= nx0 * ny0 {
                return Err(SfrError::invalid("pin", k, format!("a cell index < {}", nx0 * ny0)));
            }
        }
        let mut fine = problem.mg_stencil(shift)?;
        // the pinned cell (i, j) of each level, fast index i
        let mut pin_ij = pin.map(|k| (k % nx0, k / nx0));
        let pinned_row = pin.map(|k| {
            let row = [fine.diag[k], fine.w[k], fine.e[k], fine.s[k], fine.n[k], fine.rhs[k]];
            pin_stencil_row(&mut fine, k, 1.0);
            (k, row)
        });
        let mut pins = vec![pin];
        let mut levels = vec![Stencil32::new(&fine)];
        let mut coarse = None;
        let mut level: Option<L::Coarse> = None;
        for l in 1..nlev {
            crate::cancel::check()?;
            let next = match &level {
                None => problem.mg_coarsen()?,
                Some(c) => c.mg_coarsen()?,
            };
            let mut a = next.mg_stencil(shift)?;
            let (cnx, _) = next.mg_shape();
            pin_ij = pin_ij.map(|(i, j)| (i / 2, j / 2));
            let cpin = pin_ij.map(|(i, j)| j * cnx + i);
            if let Some(k) = cpin {
                pin_stencil_row(&mut a, k, 0.0);
            }
            pins.push(cpin);
            if l + 1 == nlev {
                coarse = Some(a.to_csc());
            }
            levels.push(Stencil32::new(&a));
            level = Some(next);
        }
        let coarse = coarse.ok_or_else(|| SfrError::Solver("multigrid with a single level".into()))?;
        let coarse_lu = crate::spot::factor_lu(&coarse)?;
        let work = levels[1..].iter().map(|lv| (vec![0.0; lv.len()], vec![0.0; lv.len()])).collect();
        Ok(Hierarchy {
            fine,
            levels,
            pins,
            pinned_row,
            coarse_lu,
            sweeps: 2,
            stall_factor: STALL_FACTOR,
            setup_seconds: t0.elapsed().as_secs_f64(),
            vcycles: 0,
            work,
        })
    }

    /// Number of levels.
    pub fn n_levels(&self) -> usize {
        self.levels.len()
    }

    /// The fine-level operator (`f64`, with its right-hand side; the pinned row, if
    /// any, is the identity).
    pub fn operator(&self) -> &Stencil5 {
        &self.fine
    }

    /// Residual of the row dropped by the pin (the pinned cell's own balance) for `x`,
    /// relative to the sum of the magnitudes of its terms: `|(A x - b)_k| / (sum_j
    /// |a_kj x_j| + |b_k|)`; 0 without a pin.
    pub fn dropped_row_residual(&self, x: &[f64]) -> f64 {
        let Some((k, [d, w, e, s, n, b])) = self.pinned_row else { return 0.0 };
        let (nx, ny, per) = (self.fine.nx, self.fine.ny, self.fine.periodic_x);
        let (i, j) = (k % nx, k / nx);
        let mut terms = vec![d * x[k]];
        if i > 0 {
            terms.push(w * x[k - 1]);
        } else if per {
            terms.push(w * x[k + nx - 1]);
        }
        if i + 1 < nx {
            terms.push(e * x[k + 1]);
        } else if per {
            terms.push(e * x[k + 1 - nx]);
        }
        if j > 0 {
            terms.push(s * x[k - nx]);
        }
        if j + 1 < ny {
            terms.push(n * x[k + nx]);
        }
        let (r, m) = terms.iter().fold((-b, b.abs()), |(r, m), t| (r + t, m + t.abs()));
        if m > 0.0 {
            r.abs() / m
        } else {
            r.abs()
        }
    }

    /// One V-cycle for `A z = b` from `z = 0`, at level `l`; `work[0]` holds the
    /// coarse right-hand side and correction of level `l + 1` (reused by every cycle:
    /// no allocation, no page faults in the cycle).
    fn vcycle(&self, l: usize, b: &[f64], z: &mut [f64], work: &mut [(Vec<f64>, Vec<f64>)]) {
        if l + 1 == self.levels.len() {
            z.copy_from_slice(b);
            crate::spot::lu_solve_in_place(&self.coarse_lu, z);
            return;
        }
        z.par_chunks_mut(CHUNK).for_each(|c| c.fill(0.0));
        let a = self.levels[l].op();
        for _ in 0..self.sweeps {
            a.rbgs(b, z, false);
        }
        let (nx, ny) = (self.levels[l].nx, self.levels[l].ny);
        let (cnx, cny) = (nx / 2, ny / 2);
        let Some(((rc, zc), rest)) = work.split_first_mut() else { return };
        a.restrict_residual(b, z, rc);
        if let Some(k) = self.pins[l + 1] {
            rc[k] = 0.0; // the coarse cell of the pin carries no correction
        }
        self.vcycle(l + 1, rc, zc, rest);
        // bilinear prolongation, replicated at the boundary (wrapping along a periodic x)
        {
            let zc = &*zc;
            let periodic = self.levels[l].periodic;
            z.par_chunks_mut(nx).enumerate().for_each(|(j, row)| {
                let jc = j / 2;
                let jn = if j % 2 == 0 { jc.saturating_sub(1) } else { (jc + 1).min(cny - 1) };
                for (i, v) in row.iter_mut().enumerate() {
                    let ic = i / 2;
                    let inb = match (i % 2 == 0, periodic) {
                        (true, false) => ic.saturating_sub(1),
                        (false, false) => (ic + 1).min(cnx - 1),
                        (true, true) => (ic + cnx - 1) % cnx,
                        (false, true) => (ic + 1) % cnx,
                    };
                    let c = zc[jc * cnx + ic];
                    let cx = zc[jc * cnx + inb];
                    let cy = zc[jn * cnx + ic];
                    let cxy = zc[jn * cnx + inb];
                    *v += (9.0 * c + 3.0 * cx + 3.0 * cy + cxy) / 16.0;
                }
            });
        }
        for _ in 0..self.sweeps {
            a.rbgs(b, z, true);
        }
    }

    /// Applies one V-cycle as a preconditioner: `z ≈ A⁻¹ r`.
    pub fn precondition(&mut self, r: &[f64], z: &mut [f64]) {
        self.vcycles += 1;
        let mut work = std::mem::take(&mut self.work);
        self.vcycle(0, r, z, &mut work);
        self.work = work;
    }

    /// Solves `A x = b` to a relative residual `tol`, starting from `x` (pass zeros for
    /// a cold start): stationary V-cycle iteration while it converges fast, BiCGStab
    /// preconditioned by the V-cycle otherwise (see the module docs). `max_iter` bounds
    /// the outer iterations of both phases together.
    pub fn solve(&mut self, b: &[f64], x: &mut [f64], tol: f64, max_iter: usize) -> Result<MgStats> {
        let n = self.fine.len();
        if b.len() != n || x.len() != n {
            return Err(SfrError::Shape(format!("rhs/solution of length {}/{} for {n} unknowns", b.len(), x.len())));
        }
        crate::error::all_finite("rhs", b)?;
        crate::error::all_finite("initial guess", x)?;
        let t0 = std::time::Instant::now();
        self.vcycles = 0;
        let bn = norm(b);
        let mut stats = MgStats {
            levels: self.levels.len(),
            coarsest_cells: self.levels.last().map_or(0, |l| l.len()),
            iterations: 0,
            vcycles: 0,
            krylov: false,
            residual: 0.0,
            setup_seconds: self.setup_seconds,
            solve_seconds: 0.0,
        };
        if bn == 0.0 {
            x.iter_mut().for_each(|v| *v = 0.0);
            return Ok(stats);
        }
        let mut r = vec![0.0; n];
        let mut z = vec![0.0; n];
        self.fine.residual(b, x, &mut r);
        let mut res = norm(&r) / bn;
        // phase 1: x += V(r)
        while res > tol && stats.iterations < max_iter {
            crate::cancel::check()?;
            self.precondition(&r, &mut z);
            x.par_iter_mut().zip(z.par_iter()).for_each(|(xi, zi)| *xi += zi);
            self.fine.residual(b, x, &mut r);
            let new = norm(&r) / bn;
            stats.iterations += 1;
            if !new.is_finite() {
                return Err(SfrError::Solver("multigrid produced non-finite values".into()));
            }
            let factor = new / res;
            res = new;
            if factor > self.stall_factor {
                stats.krylov = true;
                break;
            }
        }
        if stats.krylov && res > tol {
            res = self.bicgstab(b, x, &mut r, bn, tol, max_iter, &mut stats)?;
        }
        let _ = res;
        self.fine.residual(b, x, &mut r);
        stats.residual = norm(&r) / bn;
        stats.vcycles = self.vcycles;
        stats.solve_seconds = t0.elapsed().as_secs_f64();
        if !(stats.residual <= 10.0 * tol) {
            return Err(SfrError::Solver(format!(
                "multigrid reached relative residual {:e} after {} iterations (tolerance {tol:e})",
                stats.residual, stats.iterations
            )));
        }
        Ok(stats)
    }

    /// V-cycle-preconditioned BiCGStab from the current `x` with residual `r`.
    #[allow(clippy::too_many_arguments)]
    fn bicgstab(
        &mut self,
        b: &[f64],
        x: &mut [f64],
        r: &mut [f64],
        bn: f64,
        tol: f64,
        max_iter: usize,
        stats: &mut MgStats,
    ) -> Result<f64> {
        let _ = b;
        let n = x.len();
        let r0 = r.to_vec();
        let mut p = vec![0.0; n];
        let mut v = vec![0.0; n];
        let mut ph = vec![0.0; n];
        let mut sh = vec![0.0; n];
        let mut t = vec![0.0; n];
        let (mut rho, mut alpha, mut omega) = (1.0f64, 1.0f64, 1.0f64);
        let mut res = norm(r) / bn;
        while res > tol && stats.iterations < max_iter {
            crate::cancel::check()?;
            stats.iterations += 1;
            let rho_new = dot(&r0, r);
            if rho_new == 0.0 || !rho_new.is_finite() {
                return Err(SfrError::Solver("BiCGStab breakdown (rho = 0)".into()));
            }
            let beta = (rho_new / rho) * (alpha / omega);
            rho = rho_new;
            p.par_iter_mut()
                .zip(r.par_iter())
                .zip(v.par_iter())
                .for_each(|((pi, ri), vi)| *pi = ri + beta * (*pi - omega * vi));
            self.precondition(&p, &mut ph);
            self.fine.apply(&ph, &mut v);
            let r0v = dot(&r0, &v);
            if r0v == 0.0 || !r0v.is_finite() {
                return Err(SfrError::Solver("BiCGStab breakdown (r0·v = 0)".into()));
            }
            alpha = rho / r0v;
            r.par_iter_mut().zip(v.par_iter()).for_each(|(ri, vi)| *ri -= alpha * vi);
            x.par_iter_mut().zip(ph.par_iter()).for_each(|(xi, pi)| *xi += alpha * pi);
            res = norm(r) / bn;
            if res <= tol {
                break;
            }
            self.precondition(r, &mut sh);
            self.fine.apply(&sh, &mut t);
            let tt = dot(&t, &t);
            omega = if tt > 0.0 { dot(&t, r) / tt } else { 0.0 };
            x.par_iter_mut().zip(sh.par_iter()).for_each(|(xi, si)| *xi += omega * si);
            r.par_iter_mut().zip(t.par_iter()).for_each(|(ri, ti)| *ri -= omega * ti);
            res = norm(r) / bn;
            if omega == 0.0 || !res.is_finite() {
                return Err(SfrError::Solver(format!("BiCGStab stagnated at relative residual {res:e}")));
            }
        }
        Ok(res)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::presets::SiloParams;
    use crate::spot::solve_lu;

    fn silo_problem(n: usize) -> (Grid, Vec<f64>, Vec<f64>, Boundaries, f64) {
        let p = SiloParams { width: n as f64 * 0.5, height: n as f64 * 0.5, ..Default::default() };
        let (g, _, d, b, _) = crate::presets::silo_system(&p).unwrap();
        (g, d.dx, d.dy, b, p.spot_size)
    }

    #[test]
    fn matches_direct_solve() {
        let (g, dx, dy, bcs, ls) = silo_problem(128);
        let prob = SpotProblem {
            grid: &g,
            dx: &dx,
            dy: &dy,
            spot_size: ls,
            bcs: &bcs,
            scheme: Default::default(),
            mask: None,
        };
        let sys = prob.assemble().unwrap();
        let direct = solve_lu(&sys).unwrap();
        let mut h = Hierarchy::with_coarsest(&prob, 64).unwrap();
        assert_eq!(h.n_levels(), 5);
        let mut x = vec![0.0; g.len()];
        let st = h.solve(&sys.rhs, &mut x, 1e-10, 100).unwrap();
        assert!(st.residual <= 1e-9, "{st:?}");
        assert!(st.vcycles <= 20, "{st:?}");
        let scale = direct.x.iter().fold(0.0f64, |a, b| a.max(b.abs()));
        for (a, b) in x.iter().zip(&direct.x) {
            assert!((a - b).abs() < 1e-8 * scale);
        }
        // the stencil and the CSC are the same operator
        let mut y = vec![0.0; g.len()];
        h.operator().apply(&direct.x, &mut y);
        let y2 = sys.matvec(&direct.x);
        for (a, b) in y.iter().zip(&y2) {
            assert!((a - b).abs() < 1e-12 * (1.0 + b.abs()));
        }
    }

    #[test]
    fn deterministic_across_thread_counts() {
        let (g, dx, dy, bcs, ls) = silo_problem(64);
        let prob = SpotProblem {
            grid: &g,
            dx: &dx,
            dy: &dy,
            spot_size: ls,
            bcs: &bcs,
            scheme: Default::default(),
            mask: None,
        };
        let run = |threads: usize| {
            let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
            pool.install(|| {
                let mut h = Hierarchy::with_coarsest(&prob, 64).unwrap();
                let b = prob.stencil().unwrap().rhs;
                let mut x = vec![0.0; g.len()];
                h.solve(&b, &mut x, 1e-10, 100).unwrap();
                x
            })
        };
        let a = run(1);
        let b = run(2);
        let c = run(3);
        assert!(a == b && b == c);
    }

    #[test]
    fn fused_sweep_equals_two_pass_sweep() {
        let (g, dx, dy, bcs, ls) = silo_problem(100);
        let prob = SpotProblem {
            grid: &g,
            dx: &dx,
            dy: &dy,
            spot_size: ls,
            bcs: &bcs,
            scheme: Default::default(),
            mask: None,
        };
        let a = prob.stencil().unwrap();
        let b: Vec<f64> = (0..g.len()).map(|k| ((k * 31) % 17) as f64 - 8.0).collect();
        for rev in [false, true] {
            let mut x1: Vec<f64> = (0..g.len()).map(|k| (k % 7) as f64).collect();
            let mut x2 = x1.clone();
            a.op().rbgs(&b, &mut x1, rev);
            a.op().rbgs_two_pass(&b, &mut x2, rev);
            assert!(x1 == x2);
        }
    }

    #[test]
    fn krylov_takes_over_when_cycles_stall() {
        // a zero stall factor hands over to BiCGStab after the first V-cycle; with one
        // sweep of smoothing and strong drift (L_s small against the coarse cells) the
        // answer must still reach the tolerance and match the direct solve
        let p = SiloParams { width: 64.0, height: 64.0, spot_size: 1.0, cell: 0.5, ..Default::default() };
        let (g, _, d, bcs) = crate::presets::silo_problem(&p).unwrap();
        let prob = SpotProblem {
            grid: &g,
            dx: &d.dx,
            dy: &d.dy,
            spot_size: p.spot_size,
            bcs: &bcs,
            scheme: Default::default(),
            mask: None,
        };
        let mut h = Hierarchy::with_coarsest(&prob, 16).unwrap();
        h.sweeps = 1;
        h.stall_factor = 0.0;
        let b = h.operator().rhs.clone();
        let mut x = vec![0.0; g.len()];
        let st = h.solve(&b, &mut x, 1e-10, 300).unwrap();
        assert!(st.krylov && st.vcycles > st.iterations, "{st:?}");
        assert!(st.residual <= 1e-9, "{st:?}");
        let direct = crate::spot::solve_lu(&prob.assemble().unwrap()).unwrap().x;
        let m = direct.iter().fold(0.0f64, |a, v| a.max(v.abs()));
        for (a, b) in x.iter().zip(&direct) {
            assert!((a - b).abs() < 1e-7 * m);
        }
    }

    #[test]
    fn refuses_grids_it_cannot_coarsen() {
        assert!(plan_levels(101, 100, COARSEST_MAX).is_none());
        assert!(plan_levels(30, 30, COARSEST_MAX).is_none()); // small enough for LU alone
        assert_eq!(plan_levels(1024, 1024, COARSEST_MAX), Some(5));
        assert_eq!(plan_levels(200, 200, COARSEST_MAX), Some(3));
    }
}
