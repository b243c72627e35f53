//! Multigrid on tensor grids: the [`MgLevel`] of a [`Spot2d`] (polar annulus or sector,
//! planar periodic or with side walls) and the solve of [`Spot2d::solve_with`].
//!
//! A coarse level has the same extents and metric with `ns/2 x nt/2` cells; its drift is
//! the mean of the four children (all cells of a tensor grid are material), its exact
//! `s`-face drift (if the fine level carries one, [`Drift2d::face_ds`]) the mean of the two
//! fine faces below it, and its boundary faces the pairwise
//! [`crate::mesh::BoundaryKind::coarse_merge`] of the fine ones. The operator is
//! rediscretised with the same Scharfetter–Gummel fluxes, so every level is an M-matrix.
//! A walls-only (singular) problem is solved with its pinned row the identity on the fine
//! level and the coarse cell containing the pin a zero-correction cell on every coarse
//! level ([`Hierarchy::for_mesh`]).

use super::{Bcs2d, Drift2d, Spot2d, TensorGrid};
use crate::error::{Result, SfrError};
use crate::spot::multigrid::{coarse_faces, plan_levels, Hierarchy, MgLevel, MgStats, COARSEST_LIMIT, COARSEST_MAX};
use crate::spot::{SolverChoice, Stencil5, AUTO_MULTIGRID_CELLS};

/// Relative residual the multigrid is run to on tensor grids. Tighter than the
/// Cartesian [`crate::spot::ITERATIVE_TOL`]: a pinned walls-only problem has the single
/// right-hand side `rho_pin = 1` while `rho` falls by orders of magnitude away from the
/// pin (pin a cell where it is large: the attainable residual is round-off times
/// `|A| |rho|`), and the result must equal the LU's to 1e-9 relative.
pub const TENSOR_ITERATIVE_TOL: f64 = 1e-12;

/// Outer iterations allowed to the multigrid.
const MAX_ITER: usize = 500;

/// An owned coarse level of a tensor-grid spot problem.
pub struct TensorLevel {
    grid: TensorGrid,
    drift: Drift2d,
    bcs: Bcs2d,
    spot_size: f64,
}

impl TensorLevel {
    fn spot(&self) -> Spot2d<'_> {
        Spot2d { grid: &self.grid, drift: &self.drift, spot_size: self.spot_size, bcs: &self.bcs }
    }
}

/// Volume of every cell on the diagonal times `shift`.
/// `shift` times each cell's volume (row-major, `t` fast).
fn mass(g: &TensorGrid, shift: f64) -> Vec<f64> {
    (0..g.ns).flat_map(|i| std::iter::repeat_n(shift * g.volume(i), g.nt)).collect()
}

fn add_shift(g: &TensorGrid, a: &mut Stencil5, shift: f64) {
    if shift != 0.0 {
        for i in 0..g.ns {
            let v = shift * g.volume(i);
            a.diag[i * g.nt..(i + 1) * g.nt].iter_mut().for_each(|d| *d += v);
        }
    }
}

/// The 2×2 coarsening of a tensor-grid level (see the module docs).
fn coarsen(p: &Spot2d<'_>) -> TensorLevel {
    let g = p.grid;
    let (cns, cnt) = (g.ns / 2, g.nt / 2);
    // same extents, metric and periodicity: the struct directly (the coarse cells may be
    // coarser than the resolution rule and the public constructors' minimum sizes)
    let cg = TensorGrid { ns: cns, nt: cnt, ..*g };
    let mean4 = |v: &[f64], ic: usize, jc: usize| -> f64 {
        let (i, j) = (2 * ic, 2 * jc);
        0.25 * (v[g.idx(i, j)] + v[g.idx(i, j + 1)] + v[g.idx(i + 1, j)] + v[g.idx(i + 1, j + 1)])
    };
    let mut ds = vec![0.0; cg.len()];
    let mut dt = vec![0.0; cg.len()];
    for ic in 0..cns {
        for jc in 0..cnt {
            ds[cg.idx(ic, jc)] = mean4(&p.drift.ds, ic, jc);
            dt[cg.idx(ic, jc)] = mean4(&p.drift.dt, ic, jc);
        }
    }
    // coarse s-face ic lies on fine s-face 2 ic
    let face_ds = p.drift.face_ds.as_ref().map(|f| {
        let mut c = vec![0.0; (cns + 1) * cnt];
        for ic in 0..=cns {
            for jc in 0..cnt {
                c[ic * cnt + jc] = 0.5 * (f[2 * ic * g.nt + 2 * jc] + f[2 * ic * g.nt + 2 * jc + 1]);
            }
        }
        c
    });
    let bcs = Bcs2d {
        s_lo: coarse_faces(&p.bcs.s_lo, cnt),
        s_hi: coarse_faces(&p.bcs.s_hi, cnt),
        t_lo: if g.periodic { Vec::new() } else { coarse_faces(&p.bcs.t_lo, cns) },
        t_hi: if g.periodic { Vec::new() } else { coarse_faces(&p.bcs.t_hi, cns) },
    };
    TensorLevel { grid: cg, drift: Drift2d { ds, dt, face_ds, wall_dt: None }, bcs, spot_size: p.spot_size }
}

impl MgLevel for Spot2d<'_> {
    type Coarse = TensorLevel;
    /// `(nt, ns)`: `t` is the fast index.
    fn mg_shape(&self) -> (usize, usize) {
        (self.grid.nt, self.grid.ns)
    }
    fn mg_stencil(&self, shift: f64) -> Result<Stencil5> {
        let mut a = self.stencil()?;
        add_shift(self.grid, &mut a, shift);
        Ok(a)
    }
    fn mg_mass(&self, shift: f64) -> Vec<f64> {
        mass(self.grid, shift)
    }
    fn mg_coarsen(&self) -> Result<TensorLevel> {
        Ok(coarsen(self))
    }
}

impl MgLevel for TensorLevel {
    type Coarse = TensorLevel;
    fn mg_shape(&self) -> (usize, usize) {
        (self.grid.nt, self.grid.ns)
    }
    fn mg_stencil(&self, shift: f64) -> Result<Stencil5> {
        let mut a = self.spot().build_stencil()?;
        add_shift(&self.grid, &mut a, shift);
        Ok(a)
    }
    fn mg_mass(&self, shift: f64) -> Vec<f64> {
        mass(&self.grid, shift)
    }
    fn mg_coarsen(&self) -> Result<TensorLevel> {
        Ok(coarsen(&self.spot()))
    }
}

/// Whether a tensor grid applies the multigrid under `choice` (the rule of the Cartesian
/// grids, [`crate::spot::solve_spot`]); a `Multigrid` choice the grid does not allow is an
/// error naming `solver`.
pub fn use_multigrid(g: &TensorGrid, choice: SolverChoice) -> Result<bool> {
    let ok = plan_levels(g.nt, g.ns, COARSEST_MAX).is_some();
    match choice {
        SolverChoice::Direct => Ok(false),
        SolverChoice::Auto => Ok(ok && g.len() > AUTO_MULTIGRID_CELLS),
        SolverChoice::Multigrid if ok => Ok(true),
        SolverChoice::Multigrid => Err(SfrError::invalid(
            "solver",
            "'multigrid'",
            format!(
                "'direct' or 'auto' for this grid: multigrid needs both sizes to halve (stay even) down to at most {} \
                 cells, and {} x {} does not",
                COARSEST_LIMIT, g.ns, g.nt
            ),
        )),
    }
}

/// Solves a validated tensor-grid problem by multigrid (`pin`: the pinned cell of a
/// singular problem): `(rho, stats, dropped-row residual)`.
pub fn solve(p: &Spot2d<'_>, pin: Option<usize>) -> Result<(Vec<f64>, MgStats, f64)> {
    solve_to(p, pin, COARSEST_MAX, TENSOR_ITERATIVE_TOL)
}

/// [`solve`] with a coarsest-level size and a tolerance (tests, benches).
pub fn solve_to(p: &Spot2d<'_>, pin: Option<usize>, coarsest_max: usize, tol: f64) -> Result<(Vec<f64>, MgStats, f64)> {
    let mut h = Hierarchy::for_mesh(p, coarsest_max, pin)?;
    let b = h.operator().rhs.clone();
    let mut x = vec![0.0; b.len()];
    let st = h.solve(&b, &mut x, tol, MAX_ITER)?;
    let dropped = h.dropped_row_residual(&x);
    Ok((x, st, dropped))
}
