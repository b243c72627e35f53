//! The levels of the hierarchy over any mesh that coarsens ([`MgLevel`]): coarse faces,
//! drift and mask of a Cartesian grid, the plan of levels, pinned rows.

use super::*;

pub(super) fn coarse_bcs(fine: &Boundaries, cnx: usize, cny: usize) -> Boundaries {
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
pub(super) fn coarse_drift(g: &Grid, d: &[f64], mask: Option<&[bool]>, cnx: usize, cny: usize) -> Vec<f64> {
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
pub(super) fn coarse_mask(g: &Grid, m: &[bool], cnx: usize, cny: usize) -> Vec<bool> {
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
    /// `shift` times each cell's volume: what [`MgLevel::mg_stencil`] adds to the
    /// diagonal (the mass term of an implicit time step).
    fn mg_mass(&self, shift: f64) -> Vec<f64>;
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
        let g = self.grid;
        if g.is_axisymmetric() {
            let vol = crate::spot::column_volumes(g);
            a.diag.par_chunks_mut(g.nx).for_each(|row| row.iter_mut().zip(&vol).for_each(|(d, v)| *d += shift * v));
        } else {
            a.add_to_diagonal(shift * g.h * g.h);
        }
        Ok(a)
    }
    fn mg_mass(&self, shift: f64) -> Vec<f64> {
        let g = self.grid;
        if !g.is_axisymmetric() {
            return vec![shift * g.h * g.h; g.len()];
        }
        let vol = crate::spot::column_volumes(g);
        (0..g.len()).map(|k| shift * vol[k % g.nx]).collect()
    }
    /// The Cartesian way: drift = mean of the material children, a coarse cell is
    /// material if any child is, boundary faces merged pairwise, cell `2h`.
    fn mg_coarsen(&self) -> Result<CartesianLevel> {
        let g = self.grid;
        let (cnx, cny) = (g.nx / 2, g.ny / 2);
        Ok(CartesianLevel {
            grid: Grid { frame: g.frame, ..Grid::new(cnx, cny, 2.0 * g.h, g.x0, g.y0)? },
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
    fn mg_mass(&self, shift: f64) -> Vec<f64> {
        self.problem().mg_mass(shift)
    }
    fn mg_coarsen(&self) -> Result<CartesianLevel> {
        self.problem().mg_coarsen()
    }
}

/// Makes row `k` the identity (`x_k = rhs_k`): the pinned cell of a singular problem
/// on the fine level, a zero-correction cell on the coarse ones.
pub(super) fn pin_stencil_row(a: &mut Stencil5, k: usize, rhs: f64) {
    a.diag[k] = 1.0;
    a.w[k] = 0.0;
    a.e[k] = 0.0;
    a.s[k] = 0.0;
    a.n[k] = 0.0;
    a.rhs[k] = rhs;
}
