//! The steady spot drift-diffusion equation `div(d rho) = (L_s/2) lap(rho)`
//! (the paper's eq. `rhofield`, theory §4) by conservative finite volumes.
//!
//! Unknowns: `rho` at cell centres. Equation of cell `k`: the sum over its four faces
//! of the outward spot flux `J·n` (flux per unit length, times the face length `h`)
//! equals the spot flux injected through its boundary faces. The face flux is
//! Scharfetter–Gummel (exponentially fitted; the matrix is an M-matrix for every cell
//! Péclet number, so `rho >= 0`) or central (second order, an M-matrix only while
//! the cell Péclet number `|d| h / D` is below 2). `D = L_s/2`.
//!
//! Because `u* = -L_s J` is evaluated from the very same face fluxes, the discrete
//! divergence of `u*` is the equation's residual: zero to round-off.
//!
//! Every steady solve goes through [`solve_spot`], which enforces three rules:
//!
//! - **A sink must be reached.** Before solving, some grid-edge face of the material
//!   must let spots leave: an absorbing face (`Dirichlet(0)`) or an `Outflow` face the
//!   drift points out of (`d·n > 0`). Without one the steady problem is singular (flux
//!   sources only: no solution) or carries no net flux (density sources only: they are
//!   then source and sink at once), and normalising by its round-off outflow would
//!   return noise scaled by 1e9–1e12: [`SfrError::Singular`].
//! - **Internal scaling (rate independence).** The equation is linear in the source
//!   values, so it is solved with every source value divided by the largest one
//!   ([`solve_spot_normalised`]); the fields a preset normalises by its outflow are then
//!   the same for every finite positive strength, subnormal or near overflow.
//! - **The spot balance is checked after every solve** ([`SpotBalance`]): the spot flux
//!   injected through the sources must equal the flux out through the sinks within
//!   `delta = ||A rho - b||_1 + 16 eps G`, where `G = || |A| |rho| + |b| ||_1` is the sum
//!   of the magnitudes of every term of the cell balances (the scale of their
//!   round-off; `sum_k (A rho - b)_k` is exactly the imbalance, interior faces
//!   cancelling), and the outflow must be resolved: `delta <= BALANCE_TOL * outflow`
//!   ([`BALANCE_TOL`] = 1e-6), i.e. the flux the fields are normalised by is known to
//!   six digits. Legitimate flows have `delta / outflow` of 1e-13 (direct) to 1e-9
//!   (multigrid); a flow whose only sink is not reached has `delta / outflow >= 1`.

use crate::error::{positive, Result, SfrError};
use crate::grid::Grid;
use rayon::prelude::*;

/// A five-point operator in row form on an `nx x ny` grid: row `k` reads
/// `diag[k] x[k] + w[k] x[k-1] + e[k] x[k+1] + s[k] x[k-nx] + n[k] x[k+nx]`
/// (coefficients towards missing neighbours are zero), with its right-hand side.
/// With `periodic_x` the fast direction wraps: `w` of the first cell of a row couples
/// it to the last cell of that row, `e` of the last cell to the first (a tensor grid
/// periodic in `t`, [`crate::polar`], stores its cells `t` fast in exactly this form).
#[derive(Debug, Clone, PartialEq)]
pub struct Stencil5 {
    /// Cells along `x` (the fast index).
    pub nx: usize,
    /// Cells along `y`.
    pub ny: usize,
    /// Whether `x` is periodic (row ends coupled through `w` and `e`).
    pub periodic_x: bool,
    /// Diagonal.
    pub diag: Vec<f64>,
    /// West neighbour coefficient.
    pub w: Vec<f64>,
    /// East neighbour coefficient.
    pub e: Vec<f64>,
    /// South neighbour coefficient.
    pub s: Vec<f64>,
    /// North neighbour coefficient.
    pub n: Vec<f64>,
    /// Right-hand side.
    pub rhs: Vec<f64>,
}

impl Stencil5 {
    /// All-zero stencil (not periodic).
    pub fn zeros(nx: usize, ny: usize) -> Self {
        // six fresh zeroed allocations (not clones of one): the pages are then first
        // touched by the parallel assembly, not copied serially here
        let z = || vec![0.0; nx * ny];
        Stencil5 { nx, ny, periodic_x: false, diag: z(), w: z(), e: z(), s: z(), n: z(), rhs: z() }
    }

    /// All-zero stencil periodic in `x` (at least 2 cells along `x`).
    pub fn zeros_periodic(nx: usize, ny: usize) -> Self {
        Stencil5 { periodic_x: true, ..Self::zeros(nx, ny) }
    }

    /// Number of unknowns.
    pub fn len(&self) -> usize {
        self.nx * self.ny
    }

    /// True for an empty grid.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The same operator in compressed-column form (rows ascending in each column).
    pub fn to_csc(&self) -> SparseSystem {
        if self.periodic_x {
            return self.to_csc_periodic();
        }
        let (nx, ny) = (self.nx, self.ny);
        let n = self.len();
        let mut col_ptr = Vec::with_capacity(n + 1);
        let mut row_idx = Vec::with_capacity(5 * n);
        let mut values = Vec::with_capacity(5 * n);
        col_ptr.push(0);
        for j in 0..ny {
            for i in 0..nx {
                let k = j * nx + i;
                // column k: rows S (its north coefficient), W (east), k, E (west), N (south)
                if j > 0 {
                    row_idx.push(k - nx);
                    values.push(self.n[k - nx]);
                }
                if i > 0 {
                    row_idx.push(k - 1);
                    values.push(self.e[k - 1]);
                }
                row_idx.push(k);
                values.push(self.diag[k]);
                if i + 1 < nx {
                    row_idx.push(k + 1);
                    values.push(self.w[k + 1]);
                }
                if j + 1 < ny {
                    row_idx.push(k + nx);
                    values.push(self.s[k + nx]);
                }
                col_ptr.push(row_idx.len());
            }
        }
        SparseSystem { n, col_ptr, row_idx, values, rhs: self.rhs.clone() }
    }

    /// [`Self::to_csc`] of a stencil periodic in `x`: the wrap entries are sorted in,
    /// and entries of one row summed (with `nx = 2`, `w` and `e` couple the same cells).
    fn to_csc_periodic(&self) -> SparseSystem {
        let (nx, ny) = (self.nx, self.ny);
        let n = self.len();
        let mut col_ptr = Vec::with_capacity(n + 1);
        let mut row_idx = Vec::with_capacity(5 * n);
        let mut values = Vec::with_capacity(5 * n);
        col_ptr.push(0);
        let mut col: Vec<(usize, f64)> = Vec::with_capacity(5);
        for j in 0..ny {
            for i in 0..nx {
                let k = j * nx + i;
                let o = j * nx;
                col.clear();
                // column k: the rows whose stencil reaches cell k
                if j > 0 {
                    col.push((k - nx, self.n[k - nx]));
                }
                col.push((k, self.diag[k]));
                // the west neighbour (wrapping) reaches k through its e coefficient
                let west = o + (i + nx - 1) % nx;
                col.push((west, self.e[west]));
                let east = o + (i + 1) % nx;
                col.push((east, self.w[east]));
                if j + 1 < ny {
                    col.push((k + nx, self.s[k + nx]));
                }
                col.sort_by_key(|e| e.0);
                let start = row_idx.len();
                for &(r, v) in &col {
                    if row_idx.len() > start && row_idx.last() == Some(&r) {
                        if let Some(x) = values.last_mut() {
                            *x += v;
                        }
                    } else {
                        row_idx.push(r);
                        values.push(v);
                    }
                }
                col_ptr.push(row_idx.len());
            }
        }
        SparseSystem { n, col_ptr, row_idx, values, rhs: self.rhs.clone() }
    }
}

pub use crate::boundary::FaceBc;

/// Conditions on the four sides of a rectangular grid: `left`/`right` have one entry
/// per row (`ny`), `bottom`/`top` one per column (`nx`).
#[derive(Debug, Clone, PartialEq)]
pub struct Boundaries {
    /// Faces at `x = x0`, bottom to top.
    pub left: Vec<FaceBc>,
    /// Faces at `x = x0 + nx h`.
    pub right: Vec<FaceBc>,
    /// Faces at `y = y0`, left to right.
    pub bottom: Vec<FaceBc>,
    /// Faces at `y = y0 + ny h`.
    pub top: Vec<FaceBc>,
}

impl Boundaries {
    /// The same condition on every face of every side.
    pub fn uniform(grid: &Grid, bc: FaceBc) -> Self {
        Boundaries {
            left: vec![bc; grid.ny],
            right: vec![bc; grid.ny],
            bottom: vec![bc; grid.nx],
            top: vec![bc; grid.nx],
        }
    }

    pub(crate) fn check(&self, grid: &Grid) -> Result<()> {
        for (name, v, n) in [
            ("left", &self.left, grid.ny),
            ("right", &self.right, grid.ny),
            ("bottom", &self.bottom, grid.nx),
            ("top", &self.top, grid.nx),
        ] {
            if v.len() != n {
                return Err(SfrError::Shape(format!("{name} boundary has {} faces, expected {n}", v.len())));
            }
            for bc in v.iter() {
                match *bc {
                    FaceBc::Flux(q) | FaceBc::Dirichlet(q) if !q.is_finite() => {
                        return Err(SfrError::invalid("boundary value", q, "finite"))
                    }
                    FaceBc::Dirichlet(q) if q < 0.0 => {
                        return Err(SfrError::invalid("boundary spot density", q, ">= 0"))
                    }
                    _ => {}
                }
            }
        }
        Ok(())
    }

    fn all(&self) -> impl Iterator<Item = &FaceBc> {
        self.left.iter().chain(&self.right).chain(&self.bottom).chain(&self.top)
    }
}

pub use crate::flux::{bernoulli, FluxScheme};

/// The spot equation on a grid, ready to assemble.
#[derive(Debug, Clone)]
pub struct SpotProblem<'a> {
    /// Grid (cell size `h`, in d).
    pub grid: &'a Grid,
    /// Drift `x` component per cell.
    pub dx: &'a [f64],
    /// Drift `y` component per cell.
    pub dy: &'a [f64],
    /// Spot size `L_s` (d); the diffusivity is `L_s/2`.
    pub spot_size: f64,
    /// Boundary conditions.
    pub bcs: &'a Boundaries,
    /// Face-flux scheme.
    pub scheme: FluxScheme,
    /// Material mask (`true` = material), one entry per cell; `None` = all material.
    /// Faces between material and non-material cells are walls (zero spot flux);
    /// non-material cells carry `rho = 0` (identity rows). The conditions of
    /// [`Boundaries`] apply to the grid-edge faces of material cells only.
    pub mask: Option<&'a [bool]>,
}

/// A square sparse system in compressed-column form, `A rho = b`.
#[derive(Debug, Clone, PartialEq)]
pub struct SparseSystem {
    /// Order of the system.
    pub n: usize,
    /// Column pointers (`n + 1`).
    pub col_ptr: Vec<usize>,
    /// Row indices, ascending within each column.
    pub row_idx: Vec<usize>,
    /// Values.
    pub values: Vec<f64>,
    /// Right-hand side.
    pub rhs: Vec<f64>,
}

impl SparseSystem {
    /// `A x`.
    pub fn matvec(&self, x: &[f64]) -> Vec<f64> {
        let mut y = vec![0.0; self.n];
        for (c, xc) in x.iter().enumerate().take(self.n) {
            for p in self.col_ptr[c]..self.col_ptr[c + 1] {
                y[self.row_idx[p]] += self.values[p] * xc;
            }
        }
        y
    }

    /// `||A x - b||_2 / ||b||_2` (or the absolute norm if `b = 0`).
    pub fn relative_residual(&self, x: &[f64]) -> f64 {
        let ax = self.matvec(x);
        let r: f64 = ax.iter().zip(&self.rhs).map(|(a, b)| (a - b).powi(2)).sum::<f64>().sqrt();
        let b: f64 = self.rhs.iter().map(|b| b * b).sum::<f64>().sqrt();
        if b > 0.0 {
            r / b
        } else {
            r
        }
    }
}

/// Face fluxes of a solution: spot flux per unit length through every face.
#[derive(Debug, Clone, PartialEq)]
pub struct FaceFluxes {
    /// `J_x` on vertical faces, `ny * (nx + 1)`, flat `j * (nx + 1) + i` (face left of cell `i`).
    pub jx: Vec<f64>,
    /// `J_y` on horizontal faces, `(ny + 1) * nx`, flat `j * nx + i` (face below cell row `j`).
    pub jy: Vec<f64>,
}

impl<'a> SpotProblem<'a> {
    /// Validates the problem (shapes, finiteness, `L_s > 0`, solvability).
    pub fn validate(&self) -> Result<()> {
        positive("spot_size", self.spot_size)?;
        self.grid.check_field("drift x", self.dx)?;
        self.grid.check_field("drift y", self.dy)?;
        crate::error::all_finite("drift", self.dx)?;
        crate::error::all_finite("drift", self.dy)?;
        self.bcs.check(self.grid)?;
        if let Some(m) = self.mask {
            if m.len() != self.grid.len() {
                return Err(SfrError::Shape(format!(
                    "mask has {} values, the grid has {} cells",
                    m.len(),
                    self.grid.len()
                )));
            }
            return self.validate_masked(m);
        }
        let sink = self.bcs.all().any(|b| matches!(b, FaceBc::Dirichlet(_) | FaceBc::Outflow));
        if !sink {
            return Err(SfrError::Singular(
                "no boundary lets spots leave (no Dirichlet/absorbing or outflow face): the steady spot density is undetermined".into(),
            ));
        }
        let source = self.bcs.all().any(|b| matches!(*b, FaceBc::Flux(q) | FaceBc::Dirichlet(q) if q != 0.0));
        if !source {
            return Err(SfrError::Singular("no spot source: the only steady solution is rho = 0".into()));
        }
        Ok(())
    }

    /// Whether cell `k` is material.
    #[inline]
    pub fn active(&self, k: usize) -> bool {
        self.mask.is_none_or(|m| m[k])
    }

    /// Grid-edge faces of material cells: `(cell, condition)`.
    pub fn edge_faces(&self) -> Vec<(usize, FaceBc)> {
        let g = self.grid;
        let mut v = Vec::with_capacity(2 * (g.nx + g.ny));
        for i in 0..g.nx {
            v.push((g.idx(i, 0), self.bcs.bottom[i]));
            v.push((g.idx(i, g.ny - 1), self.bcs.top[i]));
        }
        for j in 0..g.ny {
            v.push((g.idx(0, j), self.bcs.left[j]));
            v.push((g.idx(g.nx - 1, j), self.bcs.right[j]));
        }
        v.retain(|(k, _)| self.active(*k));
        v
    }

    /// Masked domains: every connected material region needs a sink, and there must be
    /// exactly one region, holding a source.
    fn validate_masked(&self, m: &[bool]) -> Result<()> {
        let g = self.grid;
        let n_active = m.iter().filter(|a| **a).count();
        if n_active == 0 {
            return Err(SfrError::invalid("mask", "no material cell", "at least one material cell"));
        }
        let faces = self.edge_faces();
        if !faces.iter().any(|(_, b)| matches!(*b, FaceBc::Flux(q) | FaceBc::Dirichlet(q) if q != 0.0)) {
            return Err(SfrError::Singular(
                "no spot source on the material's boundary: the only steady solution is rho = 0".into(),
            ));
        }
        if !faces.iter().any(|(_, b)| matches!(b, FaceBc::Dirichlet(_) | FaceBc::Outflow)) {
            return Err(SfrError::Singular(
                "no face of the material lets spots leave (no Dirichlet/absorbing or outflow face): the steady spot density is undetermined".into(),
            ));
        }
        // connected components of the material (4-neighbour)
        let mut label = vec![usize::MAX; g.len()];
        let mut sizes = Vec::new();
        let mut stack = Vec::new();
        for start in 0..g.len() {
            if !m[start] || label[start] != usize::MAX {
                continue;
            }
            let c = sizes.len();
            let mut size = 0usize;
            label[start] = c;
            stack.push(start);
            while let Some(k) = stack.pop() {
                size += 1;
                let (i, j) = (k % g.nx, k / g.nx);
                let mut visit = |q: usize| {
                    if m[q] && label[q] == usize::MAX {
                        label[q] = c;
                        stack.push(q);
                    }
                };
                if i > 0 {
                    visit(k - 1);
                }
                if i + 1 < g.nx {
                    visit(k + 1);
                }
                if j > 0 {
                    visit(k - g.nx);
                }
                if j + 1 < g.ny {
                    visit(k + g.nx);
                }
            }
            sizes.push(size);
        }
        if sizes.len() > 1 {
            return Err(SfrError::invalid(
                "mask",
                format!("{} disconnected material regions of {:?} cells", sizes.len(), sizes),
                "one connected region (4-neighbour)",
            ));
        }
        Ok(())
    }

    /// Total injected spot flux (per unit time, times the face length) of the `Flux`
    /// faces of material cells.
    pub fn injected_rate(&self) -> f64 {
        let h = self.grid.h;
        if self.mask.is_some() {
            return self.edge_faces().iter().map(|(_, b)| if let FaceBc::Flux(q) = b { q * h } else { 0.0 }).sum();
        }
        self.bcs.all().map(|b| if let FaceBc::Flux(q) = b { q * h } else { 0.0 }).sum()
    }

    fn diffusivity(&self) -> f64 {
        0.5 * self.spot_size
    }

    /// `(coefficient of rho_own, coefficient of rho_other)` in the flux from `own`
    /// to `other` across a face at distance `delta`, drift component `dn` along the
    /// direction own -> other ([`crate::flux::face_coefficients`]).
    #[inline]
    fn face_coeffs(&self, dn: f64, delta: f64) -> (f64, f64) {
        crate::flux::face_coefficients(dn, self.diffusivity(), delta, self.scheme)
    }

    /// `(diagonal, right-hand side)` contributions of one grid-edge face of a material
    /// cell with condition `bc`, outward drift component `dn` (times the face length).
    #[inline]
    pub(crate) fn boundary_coeffs(&self, bc: FaceBc, dn: f64) -> (f64, f64) {
        let h = self.grid.h;
        match bc {
            FaceBc::Wall => (0.0, 0.0),
            FaceBc::Flux(q) => (0.0, q * h),
            FaceBc::Dirichlet(rb) => {
                let (own, other) = self.face_coeffs(dn, 0.5 * h);
                (own * h, other * h * rb)
            }
            FaceBc::Outflow => (dn.max(0.0) * h, 0.0),
        }
    }

    /// Drift at the face between cells `k` and `m` (component `comp` 0 = x, 1 = y).
    #[inline]
    fn face_drift(&self, k: usize, m: usize, comp: usize) -> f64 {
        let d = if comp == 0 { self.dx } else { self.dy };
        0.5 * (d[k] + d[m])
    }

    /// Assembles the operator row by row as a five-point stencil (no source check:
    /// coarse multigrid levels use it for homogeneous corrections). Row `k` is the net
    /// outward spot flux of cell `k` (times the face length `h`); the right-hand side
    /// holds the injected fluxes and the Dirichlet data.
    pub fn stencil(&self) -> Result<Stencil5> {
        positive("spot_size", self.spot_size)?;
        self.grid.check_field("drift x", self.dx)?;
        self.grid.check_field("drift y", self.dy)?;
        self.bcs.check(self.grid)?;
        if let Some(m) = self.mask {
            if m.len() != self.grid.len() {
                return Err(SfrError::Shape(format!(
                    "mask has {} values, the grid has {} cells",
                    m.len(),
                    self.grid.len()
                )));
            }
        }
        let g = self.grid;
        let (nx, ny, h) = (g.nx, g.ny, g.h);
        let n = g.len();
        let mut st = Stencil5::zeros(nx, ny);
        let tok = crate::cancel::current(); // checked per block, on rayon's threads
        {
            // blocks of rows: inside a block, a row's north faces are the next row's south
            // faces (roles swapped), so every face but one row per block is evaluated once
            const ROWS: usize = 16;
            let c = ROWS * nx;
            let blocks = st
                .diag
                .par_chunks_mut(c)
                .zip(st.w.par_chunks_mut(c))
                .zip(st.e.par_chunks_mut(c))
                .zip(st.s.par_chunks_mut(c))
                .zip(st.n.par_chunks_mut(c))
                .zip(st.rhs.par_chunks_mut(c))
                .enumerate();
            blocks.for_each(|(blk, (((((diag, w), e), so), no), rhs))| {
                if tok.is_cancelled() {
                    return; // reported after the loop
                }
                // north faces of the row below, (own, other) for the direction up
                let mut below: Vec<Option<(f64, f64)>> = vec![None; nx];
                for r in 0..diag.len() / nx {
                    let j = blk * ROWS + r;
                    let o = r * nx;
                    // the east face of cell i - 1, (own, other) for the direction i - 1 -> i:
                    // the west face of cell i with the roles swapped (the two cells see
                    // exactly opposite fluxes)
                    let mut east: Option<(f64, f64)> = None;
                    for i in 0..nx {
                        let k = g.idx(i, j);
                        let west = east.take();
                        let south = if r > 0 { below[i].take() } else { None };
                        if !self.active(k) {
                            diag[o + i] = 1.0; // rho = 0 outside the material
                            continue;
                        }
                        let mut dg = 0.0;
                        // interior faces: (own, other) for the direction k -> neighbour;
                        // a face to a non-material cell is a wall
                        if let Some((other, own)) = south {
                            dg += own * h;
                            so[o + i] = -other * h;
                        } else if r == 0 && j > 0 && self.active(k - nx) {
                            let (own, other) = self.face_coeffs(-self.face_drift(k, k - nx, 1), h);
                            dg += own * h;
                            so[o + i] = -other * h;
                        }
                        if let Some((other, own)) = west {
                            dg += own * h;
                            w[o + i] = -other * h;
                        }
                        if i + 1 < nx && self.active(k + 1) {
                            let (own, other) = self.face_coeffs(self.face_drift(k, k + 1, 0), h);
                            dg += own * h;
                            e[o + i] = -other * h;
                            east = Some((own, other));
                        }
                        if j + 1 < ny && self.active(k + nx) {
                            let (own, other) = self.face_coeffs(self.face_drift(k, k + nx, 1), h);
                            dg += own * h;
                            no[o + i] = -other * h;
                            below[i] = Some((own, other));
                        }
                        let mut b = 0.0;
                        let mut boundary = |bc: FaceBc, dn: f64| {
                            let (d, r) = self.boundary_coeffs(bc, dn);
                            dg += d;
                            b += r;
                        };
                        if j == 0 {
                            boundary(self.bcs.bottom[i], -self.dy[k]);
                        }
                        if i == 0 {
                            boundary(self.bcs.left[j], -self.dx[k]);
                        }
                        if i + 1 == nx {
                            boundary(self.bcs.right[j], self.dx[k]);
                        }
                        if j + 1 == ny {
                            boundary(self.bcs.top[i], self.dy[k]);
                        }
                        diag[o + i] = dg;
                        rhs[o + i] = b;
                    }
                }
            });
        }
        tok.check()?;
        debug_assert_eq!(st.diag.len(), n);
        Ok(st)
    }

    /// Assembles `A rho = b` in compressed-column form (validated: the problem must
    /// have a sink and a source), from the row stencil.
    pub fn assemble(&self) -> Result<SparseSystem> {
        self.validate()?;
        Ok(self.stencil()?.to_csc())
    }

    /// Spot flux per unit length through every face for a density `rho`.
    pub fn fluxes(&self, rho: &[f64]) -> Result<FaceFluxes> {
        let g = self.grid;
        g.check_field("rho", rho)?;
        let (nx, ny, h) = (g.nx, g.ny, g.h);
        let mut jx = vec![0.0; ny * (nx + 1)];
        let mut jy = vec![0.0; (ny + 1) * nx];
        let boundary = |bc: FaceBc, dn_out: f64, r: f64| -> f64 {
            // outward flux per unit length
            match bc {
                FaceBc::Wall => 0.0,
                FaceBc::Flux(q) => -q,
                FaceBc::Dirichlet(rb) => {
                    let (own, other) = self.face_coeffs(dn_out, 0.5 * h);
                    own * r - other * rb
                }
                FaceBc::Outflow => dn_out.max(0.0) * r,
            }
        };
        for j in 0..ny {
            for i in 0..=nx {
                let f = j * (nx + 1) + i;
                jx[f] = if i == 0 {
                    let k = g.idx(0, j);
                    if !self.active(k) {
                        0.0
                    } else {
                        -boundary(self.bcs.left[j], -self.dx[k], rho[k])
                    }
                } else if i == nx {
                    let k = g.idx(nx - 1, j);
                    if !self.active(k) {
                        0.0
                    } else {
                        boundary(self.bcs.right[j], self.dx[k], rho[k])
                    }
                } else {
                    let (l, r) = (g.idx(i - 1, j), g.idx(i, j));
                    if !(self.active(l) && self.active(r)) {
                        0.0
                    } else {
                        let (a, b) = self.face_coeffs(self.face_drift(l, r, 0), h);
                        a * rho[l] - b * rho[r]
                    }
                };
            }
        }
        for j in 0..=ny {
            for i in 0..nx {
                let f = j * nx + i;
                jy[f] = if j == 0 {
                    let k = g.idx(i, 0);
                    if !self.active(k) {
                        0.0
                    } else {
                        -boundary(self.bcs.bottom[i], -self.dy[k], rho[k])
                    }
                } else if j == ny {
                    let k = g.idx(i, ny - 1);
                    if !self.active(k) {
                        0.0
                    } else {
                        boundary(self.bcs.top[i], self.dy[k], rho[k])
                    }
                } else {
                    let (l, r) = (g.idx(i, j - 1), g.idx(i, j));
                    if !(self.active(l) && self.active(r)) {
                        0.0
                    } else {
                        let (a, b) = self.face_coeffs(self.face_drift(l, r, 1), h);
                        a * rho[l] - b * rho[r]
                    }
                };
            }
        }
        Ok(FaceFluxes { jx, jy })
    }
}

/// Solution of a sparse system with its relative residual.
#[derive(Debug, Clone)]
pub struct Solved {
    /// The solution vector.
    pub x: Vec<f64>,
    /// `||A x - b|| / ||b||`.
    pub residual: f64,
    /// Seconds spent in the symbolic + numeric factorisation.
    pub factor_seconds: f64,
    /// Seconds spent in the triangular solves.
    pub solve_seconds: f64,
}

/// Systems up to this many unknowns are factorised on the calling thread (a few tens of
/// ms at most); larger ones run through [`crate::cancel::abandonable`], on a copy, so that
/// a cancellation returns at once instead of after the uninterruptible factorisation.
pub const ABANDONABLE_LU_CELLS: usize = 16_384;

/// Whether an LU of `n` unknowns runs abandonably (large, and a token to abandon it).
fn lu_abandonable(n: usize) -> bool {
    n > ABANDONABLE_LU_CELLS && crate::cancel::current_token().is_some()
}

/// Sparse LU factorisation (faer, partial pivoting) of a compressed-column system
/// (abandoned on cancellation when large, see [`ABANDONABLE_LU_CELLS`]).
pub fn factor_lu(sys: &SparseSystem) -> Result<faer::sparse::linalg::solvers::Lu<usize, f64>> {
    if lu_abandonable(sys.n) {
        let owned = sys.clone();
        return crate::cancel::abandonable(move || factor_lu_here(&owned));
    }
    factor_lu_here(sys)
}

fn factor_lu_here(sys: &SparseSystem) -> Result<faer::sparse::linalg::solvers::Lu<usize, f64>> {
    use faer::sparse::{SparseColMatRef, SymbolicSparseColMatRef};
    let n = sys.n;
    if sys.col_ptr.len() != n + 1 || sys.row_idx.len() != sys.values.len() {
        return Err(SfrError::Shape("sparse system arrays".into()));
    }
    crate::error::all_finite("matrix", &sys.values)?;
    let symbolic = SymbolicSparseColMatRef::new_checked(n, n, &sys.col_ptr, None, &sys.row_idx);
    let a = SparseColMatRef::new(symbolic, &sys.values);
    a.sp_lu().map_err(|e| SfrError::Singular(format!("sparse LU failed: {e:?}")))
}

/// Solves in place with a factorisation from [`factor_lu`].
pub fn lu_solve_in_place(lu: &faer::sparse::linalg::solvers::Lu<usize, f64>, x: &mut [f64]) {
    use faer::linalg::solvers::Solve;
    let n = x.len();
    let mut m = faer::MatMut::from_column_major_slice_mut(x, n, 1);
    lu.solve_in_place(m.as_mut());
}

/// Which linear solver the spot equation uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum SolverChoice {
    /// Multigrid where it applies and the grid is larger than [`AUTO_MULTIGRID_CELLS`],
    /// else the direct sparse LU.
    #[default]
    Auto,
    /// faer's sparse LU.
    Direct,
    /// Geometric multigrid-preconditioned BiCGStab (errors where it does not apply).
    Multigrid,
}

/// Grids with more cells than this use multigrid under [`SolverChoice::Auto`].
pub const AUTO_MULTIGRID_CELLS: usize = 16_384;

/// Relative residual the iterative solver is run to.
pub const ITERATIVE_TOL: f64 = 1e-10;

/// A solved spot equation.
#[derive(Debug, Clone)]
pub struct SpotSolve {
    /// Spot density per cell.
    pub rho: Vec<f64>,
    /// True relative residual `||b - A rho|| / ||b||`.
    pub residual: f64,
    /// `"direct"` or `"multigrid"`.
    pub method: &'static str,
    /// Multigrid iterations (0 for the direct solver).
    pub iterations: usize,
    /// Seconds: assembly of the fine operator.
    pub assembly_seconds: f64,
    /// Seconds: factorisation (direct) or hierarchy setup (multigrid).
    pub setup_seconds: f64,
    /// Seconds: triangular solves or iterations.
    pub solve_seconds: f64,
    /// Spot balance of the solve (of the normalised problem for
    /// [`solve_spot_normalised`]), checked.
    pub balance: SpotBalance,
}

/// Largest `delta / outflow` accepted by the balance check of [`solve_spot`] (see the
/// module docs): the outflow that normalises the fields must be known to 1e-6 relative.
pub const BALANCE_TOL: f64 = 1e-6;

/// Spot balance of a steady solution, of the problem as solved (for
/// [`solve_spot_normalised`]: with the normalised source values). Fluxes are spot
/// fluxes times the face length.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SpotBalance {
    /// Net spot flux into the material through the source faces (`Flux`, and
    /// `Dirichlet` with a positive density).
    pub injected: f64,
    /// Net spot flux out of the material through the sink faces (absorbing
    /// `Dirichlet(0)` and `Outflow`).
    pub exited: f64,
    /// Gross flux `G = sum_k (|A| |rho| + |b|)_k`: the scale of the round-off of the
    /// cell balances.
    pub gross: f64,
    /// Bound on `|injected - exited|` from the solve and round-off:
    /// `||A rho - b||_1 + 16 eps G`.
    pub bound: f64,
}

impl SpotBalance {
    /// `|injected - exited| / exited`.
    pub fn relative_imbalance(&self) -> f64 {
        (self.injected - self.exited).abs() / self.exited.abs()
    }

    /// Enforces the rule of the module docs: finite, `|injected - exited| <= bound` and
    /// `bound <= BALANCE_TOL * exited`.
    pub fn check(&self) -> Result<()> {
        let SpotBalance { injected, exited, gross, bound } = *self;
        if ![injected, exited, gross, bound].iter().all(|v| v.is_finite()) {
            return Err(SfrError::Solver(format!(
                "the spot balance is not finite (injected {injected:e}, out through the sinks {exited:e})"
            )));
        }
        if !(bound <= BALANCE_TOL * exited) {
            let cause = if injected.abs() <= bound / BALANCE_TOL {
                "no net spot flux through the sources"
            } else {
                "no sink is reached"
            };
            return Err(SfrError::Singular(format!(
                "{cause}: the spot flux out through the sinks is {exited:e} (through the sources {injected:e}) \
                 against a round-off/residual bound of {bound:e} (gross flux {gross:e}), so the steady flow has no \
                 determined amplitude; add a sink the spots reach: a free surface, an absorbing opening or an \
                 outflow the drift points out of"
            )));
        }
        if !((injected - exited).abs() <= bound) {
            return Err(SfrError::Solver(format!(
                "the spot balance does not close: {injected:e} injected through the sources, {exited:e} out \
                 through the sinks, difference {:e} above the bound {bound:e} of the solve",
                (injected - exited).abs()
            )));
        }
        Ok(())
    }
}

impl<'a> SpotProblem<'a> {
    /// Grid-edge faces of material cells with their outward drift: `(cell, condition,
    /// d·n, on the left/right edge)`, as the stencil sees them.
    pub(crate) fn edge_faces_drift_sides(&self) -> Vec<(usize, FaceBc, f64, bool)> {
        let g = self.grid;
        let mut v = Vec::with_capacity(2 * (g.nx + g.ny));
        for i in 0..g.nx {
            let (b, t) = (g.idx(i, 0), g.idx(i, g.ny - 1));
            v.push((b, self.bcs.bottom[i], -self.dy[b], false));
            v.push((t, self.bcs.top[i], self.dy[t], false));
        }
        for j in 0..g.ny {
            let (l, r) = (g.idx(0, j), g.idx(g.nx - 1, j));
            v.push((l, self.bcs.left[j], -self.dx[l], true));
            v.push((r, self.bcs.right[j], self.dx[r], true));
        }
        v.retain(|(k, _, _, _)| self.active(*k));
        v
    }

    fn edge_faces_drift(&self) -> Vec<(usize, FaceBc, f64)> {
        self.edge_faces_drift_sides().into_iter().map(|(k, b, d, _)| (k, b, d)).collect()
    }

    /// Steady rule 1 of the module docs: some face of the material is absorbing, or an
    /// outflow the drift points out of. Transients do not need one (spots accumulate).
    pub fn check_sink_reached(&self) -> Result<()> {
        let faces = self.edge_faces_drift();
        let sink = faces.iter().any(|(_, b, dn)| match b {
            FaceBc::Dirichlet(r) => *r == 0.0,
            FaceBc::Outflow => *dn > 0.0,
            _ => false,
        });
        if sink {
            return Ok(());
        }
        let outflows = faces.iter().filter(|(_, b, _)| matches!(b, FaceBc::Outflow)).count();
        let density = faces.iter().any(|(_, b, _)| matches!(b, FaceBc::Dirichlet(r) if *r > 0.0));
        let what = if outflows > 0 {
            format!("no sink is reached: the drift points out of none of the {outflows} outflow faces")
        } else if density {
            "no net spot flux through the sources: the only faces that let spots leave are the density sources \
             themselves, so no spot leaves"
                .to_string()
        } else {
            "no sink: no face lets spots leave".to_string()
        };
        Err(SfrError::Singular(format!(
            "{what}, and the steady spot density is undetermined; add a sink the spots reach: a free surface, an \
             absorbing opening or an outflow the drift points out of"
        )))
    }

    /// Largest source value (`|q|` of `Flux` faces, `rho` of `Dirichlet` faces) on the
    /// material's edge faces: the strength [`solve_spot_normalised`] divides by.
    pub fn source_strength(&self) -> f64 {
        self.edge_faces_drift().iter().fold(0.0f64, |a, (_, b, _)| match *b {
            FaceBc::Flux(q) | FaceBc::Dirichlet(q) => a.max(q.abs()),
            _ => a,
        })
    }

    /// The spot balance of `rho` against the operator `st` of this problem (its
    /// [`Self::stencil`]), see [`SpotBalance`].
    pub fn balance(&self, st: &Stencil5, rho: &[f64]) -> Result<SpotBalance> {
        self.grid.check_field("rho", rho)?;
        let (nx, ny) = (st.nx, st.ny);
        // ||A rho - b||_1 and G, row by row
        let (res1, gross) = (0..ny)
            .into_par_iter()
            .map(|j| {
                let (mut r1, mut g1) = (0.0, 0.0);
                for i in 0..nx {
                    let k = j * nx + i;
                    let mut terms = [st.diag[k] * rho[k], 0.0, 0.0, 0.0, 0.0];
                    if i > 0 {
                        terms[1] = st.w[k] * rho[k - 1];
                    }
                    if i + 1 < nx {
                        terms[2] = st.e[k] * rho[k + 1];
                    }
                    if j > 0 {
                        terms[3] = st.s[k] * rho[k - nx];
                    }
                    if j + 1 < ny {
                        terms[4] = st.n[k] * rho[k + nx];
                    }
                    let ax: f64 = terms.iter().sum();
                    r1 += (ax - st.rhs[k]).abs();
                    g1 += terms.iter().map(|t| t.abs()).sum::<f64>() + st.rhs[k].abs();
                }
                (r1, g1)
            })
            .reduce(|| (0.0, 0.0), |a, b| (a.0 + b.0, a.1 + b.1));
        let (mut injected, mut exited) = (0.0, 0.0);
        for (k, bc, dn) in self.edge_faces_drift() {
            let (d, r) = self.boundary_coeffs(bc, dn);
            let out = d * rho[k] - r;
            match bc {
                FaceBc::Flux(_) => injected -= out,
                FaceBc::Dirichlet(rb) if rb > 0.0 => injected -= out,
                FaceBc::Dirichlet(_) | FaceBc::Outflow => exited += out,
                FaceBc::Wall => {}
            }
        }
        Ok(SpotBalance { injected, exited, gross, bound: res1 + 16.0 * f64::EPSILON * gross })
    }

    /// This problem with every source value divided by `s` (conditions of inactive
    /// faces are scaled too: they are ignored).
    pub fn scaled_boundaries(&self, s: f64) -> Boundaries {
        let f = |v: &Vec<FaceBc>| {
            v.iter()
                .map(|b| match *b {
                    FaceBc::Flux(q) => FaceBc::Flux(q / s),
                    FaceBc::Dirichlet(r) => FaceBc::Dirichlet(r / s),
                    other => other,
                })
                .collect()
        };
        Boundaries {
            left: f(&self.bcs.left),
            right: f(&self.bcs.right),
            bottom: f(&self.bcs.bottom),
            top: f(&self.bcs.top),
        }
    }
}

/// Solves a validated spot problem with the chosen solver; `rho` is the raw density
/// (for the problem's own source values). Goes through [`solve_spot_normalised`] (sink
/// check, internal scaling, balance check) and scales back: a raw density beyond the
/// float range is an [`SfrError::InvalidParameter`] naming the source strength.
pub fn solve_spot(problem: &SpotProblem<'_>, choice: SolverChoice) -> Result<SpotSolve> {
    let (mut s, strength) = solve_spot_normalised(problem, choice)?;
    if strength != 1.0 {
        s.rho.par_iter_mut().for_each(|r| *r *= strength);
        if let Err(e) = crate::error::all_finite("rho", &s.rho) {
            let m = s.rho.iter().fold(0.0f64, |a, v| if v.is_finite() { a.max(*v / strength) } else { a });
            return Err(SfrError::invalid(
                "source strength",
                crate::error::fmt_f64(strength),
                format!(
                    "a strength below {:e}: the raw spot density (strength x {m:e}) overflows the float range ({e})",
                    f64::MAX / m.max(1.0)
                ),
            ));
        }
    }
    Ok(s)
}

/// Solves the spot problem with every source value divided by its largest
/// ([`SpotProblem::source_strength`], returned with the solve): the density is that of
/// the normalised problem (the raw one is `strength * rho`), the same for every finite
/// positive strength. Refuses a problem whose sink is not reached
/// ([`SpotProblem::check_sink_reached`]) and checks the spot balance of the solution
/// ([`SpotBalance::check`], returned in [`SpotSolve::balance`]).
pub fn solve_spot_normalised(problem: &SpotProblem<'_>, choice: SolverChoice) -> Result<(SpotSolve, f64)> {
    problem.validate()?;
    problem.check_sink_reached()?;
    let strength = problem.source_strength();
    if !(strength > 0.0) {
        return Err(SfrError::Singular("no spot source: the only steady solution is rho = 0".into()));
    }
    let scaled;
    let normalised = if strength == 1.0 {
        problem.clone()
    } else {
        scaled = problem.scaled_boundaries(strength);
        SpotProblem { bcs: &scaled, ..problem.clone() }
    };
    let s = solve_spot_raw(&normalised, choice).map_err(|e| match e {
        SfrError::Solver(m) => SfrError::Solver(format!(
            "{m} (if no sink is effectively reached, e.g. an outflow the drift barely points out of, add a sink the \
             spots reach: a free surface, an absorbing opening or an outflow the drift points out of)"
        )),
        e => e,
    })?;
    Ok((s, strength))
}

/// The solve of [`solve_spot_normalised`] on the problem as given, with its balance check.
fn solve_spot_raw(problem: &SpotProblem<'_>, choice: SolverChoice) -> Result<SpotSolve> {
    let g = problem.grid;
    let mg_ok = crate::multigrid::plan_levels(g.nx, g.ny, crate::multigrid::COARSEST_MAX).is_some();
    let use_mg = match choice {
        SolverChoice::Direct => false,
        SolverChoice::Multigrid => {
            if !mg_ok {
                return Err(SfrError::invalid(
                    "solver",
                    "'multigrid'",
                    format!(
                        "'direct' or 'auto' for this grid: multigrid needs both sizes to halve (stay even) down to at most {} cells, and {} x {} does not",
                        crate::multigrid::COARSEST_LIMIT, g.nx, g.ny
                    ),
                ));
            }
            true
        }
        SolverChoice::Auto => mg_ok && g.len() > AUTO_MULTIGRID_CELLS,
    };
    if use_mg {
        let t0 = std::time::Instant::now();
        let mut h = crate::multigrid::Hierarchy::new(problem)?;
        let assembly = t0.elapsed().as_secs_f64();
        let b = h.operator().rhs.clone();
        let mut x = vec![0.0; g.len()];
        let st = h.solve(&b, &mut x, ITERATIVE_TOL, 500)?;
        let balance = problem.balance(h.operator(), &x)?;
        balance.check()?;
        Ok(SpotSolve {
            balance,
            rho: x,
            residual: st.residual,
            method: "multigrid",
            iterations: st.iterations,
            assembly_seconds: assembly - st.setup_seconds.min(assembly),
            setup_seconds: st.setup_seconds,
            solve_seconds: st.solve_seconds,
        })
    } else {
        let t0 = std::time::Instant::now();
        let st = problem.stencil()?;
        let sys = st.to_csc();
        let assembly = t0.elapsed().as_secs_f64();
        let s = solve_lu(&sys)?;
        let balance = problem.balance(&st, &s.x)?;
        balance.check()?;
        Ok(SpotSolve {
            balance,
            rho: s.x,
            residual: s.residual,
            method: "direct",
            iterations: 0,
            assembly_seconds: assembly,
            setup_seconds: s.factor_seconds,
            solve_seconds: s.solve_seconds,
        })
    }
}

/// Largest number of unknowns sent to the direct solver: the fill of a sparse LU of a
/// 2D five-point operator grows like `N log N` (about 2 GB at 1024² in SciPy's SuperLU),
/// so larger grids are refused up front rather than exhausting memory.
pub const DIRECT_MAX_CELLS: usize = 1 << 22;

/// Rough memory estimate (bytes) of a sparse LU of a 2D grid operator with `n` unknowns,
/// from the nested-dissection fill bound `~ 31/4 n log2 n` (values + indices).
pub fn direct_memory_estimate(n: usize) -> f64 {
    let nf = n.max(2) as f64;
    7.75 * nf * nf.log2() * 16.0
}

/// Largest relative residual accepted from a direct solve.
pub const DIRECT_RESIDUAL_TOL: f64 = 1e-8;

/// Solves `A x = b` by faer's sparse LU with partial pivoting, then checks that the
/// result is finite and its residual is below [`DIRECT_RESIDUAL_TOL`]. A large system
/// runs abandonably ([`ABANDONABLE_LU_CELLS`]): cancelled, it returns at once.
pub fn solve_lu(sys: &SparseSystem) -> Result<Solved> {
    if lu_abandonable(sys.n) && sys.n <= DIRECT_MAX_CELLS {
        let owned = sys.clone();
        return crate::cancel::abandonable(move || solve_lu_here(&owned));
    }
    solve_lu_here(sys)
}

fn solve_lu_here(sys: &SparseSystem) -> Result<Solved> {
    use faer::linalg::solvers::Solve;
    use faer::sparse::{SparseColMatRef, SymbolicSparseColMatRef};
    let n = sys.n;
    if sys.col_ptr.len() != n + 1 || sys.row_idx.len() != sys.values.len() || sys.rhs.len() != n {
        return Err(SfrError::Shape("sparse system arrays".into()));
    }
    if n > DIRECT_MAX_CELLS {
        return Err(SfrError::invalid(
            "cells",
            n,
            format!(
                "at most {DIRECT_MAX_CELLS} unknowns for the direct solver (this grid would need about {:.1} GB); use a coarser cell",
                direct_memory_estimate(n) / 1e9
            ),
        ));
    }
    crate::error::all_finite("matrix", &sys.values)?;
    crate::error::all_finite("rhs", &sys.rhs)?;
    let t0 = std::time::Instant::now();
    let symbolic = SymbolicSparseColMatRef::new_checked(n, n, &sys.col_ptr, None, &sys.row_idx);
    let a = SparseColMatRef::new(symbolic, &sys.values);
    let lu = a.sp_lu().map_err(|e| SfrError::Singular(format!("sparse LU failed: {e:?}")))?;
    let t1 = std::time::Instant::now();
    let mut x = faer::Mat::<f64>::from_fn(n, 1, |i, _| sys.rhs[i]);
    lu.solve_in_place(x.as_mut());
    let t2 = std::time::Instant::now();
    let x: Vec<f64> = (0..n).map(|i| x[(i, 0)]).collect();
    if x.iter().any(|v| !v.is_finite()) {
        return Err(SfrError::Singular("the LU solve produced non-finite values (numerically singular matrix)".into()));
    }
    let residual = sys.relative_residual(&x);
    if !(residual < DIRECT_RESIDUAL_TOL) {
        return Err(SfrError::Solver(format!(
            "relative residual {residual:e} after the LU solve exceeds {DIRECT_RESIDUAL_TOL:e}"
        )));
    }
    Ok(Solved { x, residual, factor_seconds: (t1 - t0).as_secs_f64(), solve_seconds: (t2 - t1).as_secs_f64() })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// 1D drift-diffusion with constant upward drift between an injected flux at the
    /// bottom and an absorbing top: rho(y) is exact, `q/d (1 - exp((y - H)/D))`, and
    /// Scharfetter–Gummel reproduces it at the nodes up to the half-cell Dirichlet face.
    #[test]
    fn one_d_exact_and_conservative() {
        let (nx, ny, h) = (3, 40, 0.25);
        let g = Grid::new(nx, ny, h, 0.0, 0.0).unwrap();
        let dx = vec![0.0; g.len()];
        let dy = vec![1.0; g.len()];
        let mut bcs = Boundaries::uniform(&g, FaceBc::Wall);
        bcs.bottom = vec![FaceBc::Flux(2.0); nx];
        bcs.top = vec![FaceBc::Dirichlet(0.0); nx];
        let prob = SpotProblem {
            grid: &g,
            dx: &dx,
            dy: &dy,
            spot_size: 3.0,
            bcs: &bcs,
            scheme: FluxScheme::ScharfetterGummel,
            mask: None,
        };
        let sys = prob.assemble().unwrap();
        let sol = solve_lu(&sys).unwrap();
        assert!(sol.residual < 1e-12);
        let d = 1.5;
        let top = ny as f64 * h;
        for j in 0..ny {
            let y = g.yc(j);
            let exact = 2.0 * (1.0 - ((y - top) / d).exp());
            assert!((sol.x[g.idx(1, j)] - exact).abs() < 1e-10, "{j}");
        }
        let f = prob.fluxes(&sol.x).unwrap();
        for j in 0..=ny {
            for i in 0..nx {
                assert!((f.jy[j * nx + i] - 2.0).abs() < 1e-10);
            }
        }
    }

    /// A silo embedded in a wider grid by a material mask gives the plain silo's fields
    /// (direct and multigrid), with u* divergence-free on every face.
    #[test]
    fn masked_embedded_silo_equals_plain_silo() {
        use crate::presets::{silo_problem, SiloParams};
        let p = SiloParams { width: 32.0, height: 32.0, ..Default::default() };
        let (g, _, d, bcs) = silo_problem(&p).unwrap();
        let plain = SpotProblem {
            grid: &g,
            dx: &d.dx,
            dy: &d.dy,
            spot_size: 3.0,
            bcs: &bcs,
            scheme: FluxScheme::ScharfetterGummel,
            mask: None,
        };
        let r0 = solve_spot(&plain, SolverChoice::Direct).unwrap().rho;
        // the same silo inside a 96 x 64 grid: 16 cells of non-material on each side
        let wide = SiloParams { width: 48.0, ..p };
        let (gw, _, dw, mut bw) = silo_problem(&wide).unwrap();
        let off = 16;
        let mask: Vec<bool> = (0..gw.len()).map(|k| (k % gw.nx) >= off && (k % gw.nx) < off + g.nx).collect();
        for i in 0..gw.nx {
            bw.bottom[i] = if i >= off && i < off + g.nx { bcs.bottom[i - off] } else { FaceBc::Wall };
        }
        let masked = SpotProblem {
            grid: &gw,
            dx: &dw.dx,
            dy: &dw.dy,
            spot_size: 3.0,
            bcs: &bw,
            scheme: FluxScheme::ScharfetterGummel,
            mask: Some(&mask),
        };
        for solver in [SolverChoice::Direct, SolverChoice::Multigrid] {
            let s = solve_spot(&masked, solver).unwrap();
            let tol = if solver == SolverChoice::Direct { 1e-12 } else { 1e-8 };
            let m = r0.iter().fold(0.0f64, |a, b| a.max(*b));
            for j in 0..g.ny {
                for i in 0..gw.nx {
                    let v = s.rho[gw.idx(i, j)];
                    if mask[gw.idx(i, j)] {
                        assert!((v - r0[g.idx(i - off, j)]).abs() < tol * m, "{solver:?} {i} {j}");
                    } else {
                        assert_eq!(v, 0.0);
                    }
                }
            }
            let f = masked.fluxes(&s.rho).unwrap();
            let (nx, ny) = (gw.nx, gw.ny);
            for j in 0..ny {
                for i in 0..nx {
                    let div =
                        f.jx[j * (nx + 1) + i + 1] - f.jx[j * (nx + 1) + i] + f.jy[(j + 1) * nx + i] - f.jy[j * nx + i];
                    assert!(div.abs() < 10.0 * tol, "{div:e}");
                }
            }
        }
    }

    #[test]
    fn masks_without_source_or_connection_are_errors() {
        let g = Grid::new(8, 8, 0.5, 0.0, 0.0).unwrap();
        let z = vec![0.0; g.len()];
        let up = vec![1.0; g.len()];
        let mut bcs = Boundaries::uniform(&g, FaceBc::Wall);
        bcs.bottom[1] = FaceBc::Flux(1.0);
        bcs.top = vec![FaceBc::Dirichlet(0.0); 8];
        // a vertical wall of non-material cells splits the domain in two
        let split: Vec<bool> = (0..g.len()).map(|k| k % 8 != 4).collect();
        let prob = SpotProblem {
            grid: &g,
            dx: &z,
            dy: &up,
            spot_size: 3.0,
            bcs: &bcs,
            scheme: FluxScheme::ScharfetterGummel,
            mask: Some(&split),
        };
        match prob.assemble() {
            Err(SfrError::InvalidParameter { name: "mask", .. }) => {}
            other => panic!("{other:?}"),
        }
        // the source sits under non-material cells: no source on the material boundary
        let cut: Vec<bool> = (0..g.len()).map(|k| k % 8 != 1).collect();
        let prob2 = SpotProblem { mask: Some(&cut), ..prob.clone() };
        assert!(matches!(prob2.assemble(), Err(SfrError::Singular(_))));
        let short = vec![true; 3];
        let prob3 = SpotProblem { mask: Some(&short), ..prob.clone() };
        assert!(matches!(prob3.assemble(), Err(SfrError::Shape(_))));
        let none = vec![false; g.len()];
        let prob4 = SpotProblem { mask: Some(&none), ..prob };
        assert!(matches!(prob4.assemble(), Err(SfrError::InvalidParameter { name: "mask", .. })));
    }

    /// A square with walls except `bottom` (and optionally an outflow on the right),
    /// drift `(dx, 1)`.
    fn box_problem(nx: usize, bottom: FaceBc, right: FaceBc, dx: f64) -> (Grid, Vec<f64>, Vec<f64>, Boundaries) {
        let g = Grid::new(nx, nx, 0.5, 0.0, 0.0).unwrap();
        let mut bcs = Boundaries::uniform(&g, FaceBc::Wall);
        bcs.bottom = vec![bottom; nx];
        bcs.right = vec![right; nx];
        (g, vec![dx; g.len()], vec![1.0; g.len()], bcs)
    }

    /// Issue 15 item 1: density sources alone, or an outflow the drift never reaches,
    /// are refused with the cause instead of normalising round-off.
    #[test]
    fn flows_without_a_reached_sink_are_refused() {
        let cases = [
            (FaceBc::Dirichlet(1.0), FaceBc::Wall, 0.0, "no net spot flux through the sources"),
            (FaceBc::Flux(1.0), FaceBc::Outflow, 0.0, "no sink is reached"),
            (FaceBc::Flux(1.0), FaceBc::Outflow, -0.5, "no sink is reached"),
            (FaceBc::Dirichlet(1.0), FaceBc::Outflow, -0.5, "no sink is reached"),
        ];
        for (bottom, right, dx, cause) in cases {
            let (g, dxv, dyv, bcs) = box_problem(64, bottom, right, dx);
            let prob = SpotProblem {
                grid: &g,
                dx: &dxv,
                dy: &dyv,
                spot_size: 3.0,
                bcs: &bcs,
                scheme: FluxScheme::ScharfetterGummel,
                mask: None,
            };
            for solver in [SolverChoice::Direct, SolverChoice::Multigrid] {
                match solve_spot(&prob, solver) {
                    Err(SfrError::Singular(m)) => {
                        assert!(m.contains(cause) && m.contains("free surface"), "{m}")
                    }
                    other => panic!("{bottom:?} {right:?} {dx}: {other:?}"),
                }
            }
        }
    }

    /// The post-solve balance check: the drift reaches the outflow only at round-off
    /// level (`d·n = 1e-300`), which the structural check lets through, and the solve
    /// is refused; a weak but real outflow (`d·n = 1e-3`) is accepted with a closing
    /// balance, and so is the plain silo. Prints `bound / outflow` (the criterion).
    #[test]
    fn balance_is_checked_after_every_solve() {
        let mut ratios = Vec::new();
        for (dx, ok) in [(1e-300, false), (1e-12, false), (1e-3, true), (0.5, true)] {
            let (g, dxv, dyv, bcs) = box_problem(64, FaceBc::Flux(1.0), FaceBc::Outflow, dx);
            let prob = SpotProblem {
                grid: &g,
                dx: &dxv,
                dy: &dyv,
                spot_size: 3.0,
                bcs: &bcs,
                scheme: FluxScheme::ScharfetterGummel,
                mask: None,
            };
            for solver in [SolverChoice::Direct, SolverChoice::Multigrid] {
                let r = solve_spot(&prob, solver);
                if let Err(SfrError::InvalidParameter { name: "solver", .. }) = r {
                    continue;
                }
                eprintln!("outflow d.n = {dx:e}, {solver:?}: {:?}", r.as_ref().map(|s| s.balance));
                match r {
                    Ok(s) => {
                        assert!(ok, "{dx:e}: accepted {:?}", s.balance);
                        let b = s.balance;
                        assert!(b.relative_imbalance() < 1e-9 && b.bound < BALANCE_TOL * b.exited, "{b:?}");
                        ratios.push(b.bound / b.exited);
                    }
                    Err(SfrError::Singular(_)) | Err(SfrError::Solver(_)) => assert!(!ok, "{dx:e}: {r:?}"),
                    Err(e) => panic!("{e:?}"),
                }
            }
        }
        use crate::presets::{silo_problem, SiloParams};
        for top in [crate::boundary::BoundaryKind::Absorbing, crate::boundary::BoundaryKind::Outflow] {
            let p = SiloParams { width: 64.0, height: 64.0, top, ..Default::default() };
            let (g, _, d, bcs) = silo_problem(&p).unwrap();
            let prob = SpotProblem {
                grid: &g,
                dx: &d.dx,
                dy: &d.dy,
                spot_size: 3.0,
                bcs: &bcs,
                scheme: FluxScheme::ScharfetterGummel,
                mask: None,
            };
            for solver in [SolverChoice::Direct, SolverChoice::Multigrid] {
                let b = solve_spot(&prob, solver).unwrap().balance;
                eprintln!("silo 128^2 {top:?} {solver:?}: {b:?}, bound/outflow {:e}", b.bound / b.exited);
                ratios.push(b.bound / b.exited);
            }
        }
        assert!(ratios.iter().all(|r| *r < 1e-2 * BALANCE_TOL), "{ratios:?}");
        // the check itself, at its boundaries
        let at = |bound: f64| SpotBalance { injected: 1.0, exited: 1.0, gross: 1e3, bound };
        assert!(at(0.99 * BALANCE_TOL).check().is_ok());
        assert!(matches!(at(1.01 * BALANCE_TOL).check(), Err(SfrError::Singular(_))));
        let off = SpotBalance { injected: 1.0, exited: 1.0 - 2e-7, gross: 1e3, bound: 1e-7 };
        assert!(matches!(off.check(), Err(SfrError::Solver(_))));
        let nan = SpotBalance { exited: f64::NAN, ..at(0.0) };
        assert!(matches!(nan.check(), Err(SfrError::Solver(_))));
    }

    /// Issue 15 item 6: the solve is scaled internally, so every finite positive
    /// strength gives the same normalised density (bit for bit: `q / q = 1`), and the
    /// raw density is refused where it would overflow.
    #[test]
    fn any_strength_gives_the_same_normalised_solve() {
        let mut first: Option<Vec<f64>> = None;
        for q in [1e-300, 1e-310, 5e-324, 1.0, 1e200, 1e300, f64::MAX] {
            for bottom in [FaceBc::Flux(q), FaceBc::Dirichlet(q)] {
                let (g, dxv, dyv, mut bcs) = box_problem(16, bottom, FaceBc::Wall, 0.0);
                bcs.top = vec![FaceBc::Dirichlet(0.0); 16];
                let prob = SpotProblem {
                    grid: &g,
                    dx: &dxv,
                    dy: &dyv,
                    spot_size: 3.0,
                    bcs: &bcs,
                    scheme: FluxScheme::ScharfetterGummel,
                    mask: None,
                };
                let (s, strength) = solve_spot_normalised(&prob, SolverChoice::Direct).unwrap();
                assert_eq!(strength, q);
                if matches!(bottom, FaceBc::Flux(_)) {
                    match &first {
                        None => first = Some(s.rho.clone()),
                        Some(r) => assert_eq!(r, &s.rho, "{q:e}"),
                    }
                }
                let raw = solve_spot(&prob, SolverChoice::Direct);
                let raw = raw.unwrap().rho;
                if q >= 1e-300 {
                    assert!(raw.iter().zip(&s.rho).all(|(a, b)| (a - q * b).abs() <= 1e-15 * (q * b).abs()));
                }
            }
        }
        // a weak outflow: rho ~ 1e4 per unit flux, so a raw density beyond 1e304 overflows
        let (g, dxv, dyv, bcs) = box_problem(16, FaceBc::Flux(1e306), FaceBc::Outflow, 1e-3);
        let prob = SpotProblem {
            grid: &g,
            dx: &dxv,
            dy: &dyv,
            spot_size: 3.0,
            bcs: &bcs,
            scheme: FluxScheme::ScharfetterGummel,
            mask: None,
        };
        assert!(solve_spot_normalised(&prob, SolverChoice::Direct).is_ok());
        match solve_spot(&prob, SolverChoice::Direct) {
            Err(e @ SfrError::InvalidParameter { name: "source strength", .. }) => {
                assert!(e.to_string().contains("overflows"), "{e}")
            }
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn singular_setups_are_errors() {
        let g = Grid::new(4, 4, 0.5, 0.0, 0.0).unwrap();
        let z = vec![0.0; g.len()];
        let mut bcs = Boundaries::uniform(&g, FaceBc::Wall);
        bcs.bottom[1] = FaceBc::Flux(1.0);
        let prob = SpotProblem {
            grid: &g,
            dx: &z,
            dy: &z,
            spot_size: 3.0,
            bcs: &bcs,
            scheme: FluxScheme::Central,
            mask: None,
        };
        assert!(matches!(prob.assemble(), Err(SfrError::Singular(_))));
        let bcs2 = Boundaries::uniform(&g, FaceBc::Dirichlet(0.0));
        let prob2 = SpotProblem { bcs: &bcs2, ..prob.clone() };
        assert!(matches!(prob2.assemble(), Err(SfrError::Singular(_))));
        let prob3 = SpotProblem { spot_size: -1.0, ..prob.clone() };
        assert!(matches!(prob3.assemble(), Err(SfrError::InvalidParameter { name: "spot_size", .. })));
    }
}
