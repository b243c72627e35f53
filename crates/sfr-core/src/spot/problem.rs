//! The spot equation on a Cartesian grid ([`SpotProblem`]): validation, the boundary
//! faces, the assembly of the five-point operator and the face fluxes of a solution.

use super::*;

pub use crate::mesh::FaceBc;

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
        if grid.is_axisymmetric() && grid.x_face_area(0) == 0.0 {
            if let Some(j) = self.left.iter().position(|b| {
                matches!(*b, FaceBc::Flux(q) if q != 0.0) || matches!(*b, FaceBc::Dirichlet(r) if r > 0.0)
            }) {
                return Err(SfrError::invalid(
                    "boundary condition",
                    format!("a spot source on left face {j}, which lies on the axis r = 0"),
                    "no source on the axis: its faces have zero area (no flux passes them); put the source on a face \
                     with r > 0",
                ));
            }
        }
        Ok(())
    }

    /// Every face condition of the grid's edge that has an area (on an axisymmetric grid
    /// starting at `r = 0` the left faces lie on the axis: zero area, no flux, ignored).
    fn all<'s>(&'s self, grid: &Grid) -> impl Iterator<Item = &'s FaceBc> {
        let axis = grid.x_face_area(0) == 0.0;
        self.left[..if axis { 0 } else { self.left.len() }]
            .iter()
            .chain(&self.right)
            .chain(&self.bottom)
            .chain(&self.top)
    }
}

pub use crate::spot::flux::{bernoulli, FluxScheme};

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

/// Face fluxes of a solution: spot flux per unit length (planar) or per unit area
/// (axisymmetric) through every face.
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
        let sink = self.bcs.all(self.grid).any(|b| matches!(b, FaceBc::Dirichlet(_) | FaceBc::Outflow));
        if !sink {
            return Err(SfrError::Singular(
                "no boundary lets spots leave (no Dirichlet/absorbing or outflow face): the steady spot density is undetermined".into(),
            ));
        }
        let source = self.bcs.all(self.grid).any(|b| matches!(*b, FaceBc::Flux(q) | FaceBc::Dirichlet(q) if q != 0.0));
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

    /// Grid-edge faces of material cells: `(cell, condition)`; faces of zero area (on the
    /// axis of an axisymmetric grid) are left out.
    pub fn edge_faces(&self) -> Vec<(usize, FaceBc)> {
        let g = self.grid;
        let mut v = Vec::with_capacity(2 * (g.nx + g.ny));
        for i in 0..g.nx {
            v.push((g.idx(i, 0), self.bcs.bottom[i]));
            v.push((g.idx(i, g.ny - 1), self.bcs.top[i]));
        }
        let axis = g.x_face_area(0) == 0.0;
        for j in 0..g.ny {
            if !axis {
                v.push((g.idx(0, j), self.bcs.left[j]));
            }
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

    /// Total injected spot flux (per unit time, times the face area: the face length in
    /// the plane, `r h` per radian on an axisymmetric grid) of the `Flux` faces of
    /// material cells.
    pub fn injected_rate(&self) -> f64 {
        self.edge_faces_drift_sides()
            .iter()
            .map(|(_, b, _, _, area)| if let FaceBc::Flux(q) = b { q * area } else { 0.0 })
            .sum()
    }

    fn diffusivity(&self) -> f64 {
        0.5 * self.spot_size
    }

    /// `(coefficient of rho_own, coefficient of rho_other)` in the flux from `own`
    /// to `other` across a face at distance `delta`, drift component `dn` along the
    /// direction own -> other ([`crate::spot::flux::face_coefficients`]).
    #[inline]
    fn face_coeffs(&self, dn: f64, delta: f64) -> (f64, f64) {
        crate::spot::flux::face_coefficients(dn, self.diffusivity(), delta, self.scheme)
    }

    /// [`Self::face_coeffs`] of a row of faces (drift `dn[i]` along each face's
    /// direction, spacing `h`): `(own[i], other[i])`.
    fn face_row(&self, dn: &[f64], own: &mut [f64], other: &mut [f64]) {
        crate::spot::flux::face_coefficients_row(dn, self.diffusivity(), self.grid.h, self.scheme, own, other);
    }

    /// `(diagonal, right-hand side)` contributions of one grid-edge face of a material
    /// cell with condition `bc`, outward drift component `dn`, times the face's `area`
    /// (its length `h` in the plane; [`Grid::x_face_area`] / [`Grid::y_face_area`]).
    #[inline]
    pub(crate) fn boundary_coeffs(&self, bc: FaceBc, dn: f64, area: f64) -> (f64, f64) {
        match bc {
            FaceBc::Wall => (0.0, 0.0),
            FaceBc::Flux(q) => (0.0, q * area),
            FaceBc::Dirichlet(rb) => {
                let (own, other) = self.face_coeffs(dn, 0.5 * self.grid.h);
                (own * area, other * area * rb)
            }
            FaceBc::Outflow => (dn.max(0.0) * area, 0.0),
        }
    }

    /// Assembles the operator row by row as a five-point stencil (no source check:
    /// coarse multigrid levels use it for homogeneous corrections). Row `k` is the net
    /// outward spot flux of cell `k`, each face's flux per unit area times the face's
    /// area (the length `h` in the plane; `r_f h` and `r_c h` per radian on an
    /// axisymmetric grid, theory §9.1); the right-hand side holds the injected fluxes and
    /// the Dirichlet data.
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
        let (nx, ny) = (g.nx, g.ny);
        let n = g.len();
        // face areas per column: vertical face i (0..=nx), horizontal faces of column i
        let (ax, ay) = face_areas(g);
        let (ax, ay) = (&ax[..], &ay[..]);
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
                // this row's east and north face coefficients, all faces at once, and
                // the row below's north faces (this row's south faces, roles swapped;
                // below the block's first row filled once more: the same bits as in
                // that row, so every column sums exactly)
                let mut rowc = RowFaces::new(nx);
                let mut prev = RowFaces::new(nx);
                if blk > 0 {
                    prev.fill_north(self, blk * ROWS - 1);
                }
                for r in 0..diag.len() / nx {
                    let j = blk * ROWS + r;
                    let o = r * nx;
                    rowc.fill(self, j);
                    for i in 0..nx {
                        let k = g.idx(i, j);
                        if !self.active(k) {
                            diag[o + i] = 1.0; // rho = 0 outside the material
                            continue;
                        }
                        let mut dg = 0.0;
                        // interior faces: (own, other) for the direction k -> neighbour
                        // (the south and west faces are the neighbours' north and east
                        // faces with the roles swapped: the two cells see exactly
                        // opposite fluxes); a face to a non-material cell is a wall
                        let (aw, ae, ayi) = (ax[i], ax[i + 1], ay[i]);
                        if j > 0 && self.active(k - nx) {
                            let (other, own) = (prev.n_up[i], prev.n_down[i]);
                            dg += own * ayi;
                            so[o + i] = -other * ayi;
                        }
                        if i > 0 && self.active(k - 1) {
                            let (other, own) = (rowc.e_up[i - 1], rowc.e_down[i - 1]);
                            dg += own * aw;
                            w[o + i] = -other * aw;
                        }
                        if i + 1 < nx && self.active(k + 1) {
                            let (own, other) = (rowc.e_up[i], rowc.e_down[i]);
                            dg += own * ae;
                            e[o + i] = -other * ae;
                        }
                        if j + 1 < ny && self.active(k + nx) {
                            let (own, other) = (rowc.n_up[i], rowc.n_down[i]);
                            dg += own * ayi;
                            no[o + i] = -other * ayi;
                        }
                        let mut b = 0.0;
                        let mut boundary = |bc: FaceBc, dn: f64, area: f64| {
                            let (d, r) = self.boundary_coeffs(bc, dn, area);
                            dg += d;
                            b += r;
                        };
                        if j == 0 {
                            boundary(self.bcs.bottom[i], -self.dy[k], ayi);
                        }
                        if i == 0 {
                            boundary(self.bcs.left[j], -self.dx[k], aw);
                        }
                        if i + 1 == nx {
                            boundary(self.bcs.right[j], self.dx[k], ae);
                        }
                        if j + 1 == ny {
                            boundary(self.bcs.top[i], self.dy[k], ayi);
                        }
                        diag[o + i] = dg;
                        rhs[o + i] = b;
                    }
                    std::mem::swap(&mut prev, &mut rowc);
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

    /// Spot flux per unit length (per unit area on an axisymmetric grid) through every
    /// face for a density `rho`; 0 on faces of zero area (the axis `r = 0`).
    pub fn fluxes(&self, rho: &[f64]) -> Result<FaceFluxes> {
        let g = self.grid;
        g.check_field("rho", rho)?;
        let (nx, ny, h) = (g.nx, g.ny, g.h);
        let axis = g.x_face_area(0) == 0.0;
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
        // rows in parallel: each face's flux depends only on its two cells
        jx.par_chunks_mut(nx + 1).enumerate().for_each_init(
            || RowFaces::new(nx),
            |rf, (j, row)| {
                rf.fill_east(self, j);
                for (i, out) in row.iter_mut().enumerate() {
                    *out = if i == 0 {
                        let k = g.idx(0, j);
                        if !self.active(k) || axis {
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
                            rf.e_up[i - 1] * rho[l] - rf.e_down[i - 1] * rho[r]
                        }
                    };
                }
            },
        );
        jy.par_chunks_mut(nx).enumerate().for_each_init(
            || RowFaces::new(nx),
            |rf, (j, row)| {
                if j > 0 && j < ny {
                    rf.fill_north(self, j - 1);
                }
                for (i, out) in row.iter_mut().enumerate() {
                    *out = if j == 0 {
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
                            rf.n_up[i] * rho[l] - rf.n_down[i] * rho[r]
                        }
                    };
                }
            },
        );
        Ok(FaceFluxes { jx, jy })
    }
}

/// The east and north face coefficients `(own, other)` of one row of a
/// [`SpotProblem`], evaluated for every face of the row in one vectorised pass
/// ([`crate::spot::flux::sg_coefficients`]); faces to cells outside the material are
/// evaluated too and left unused.
struct RowFaces {
    drift: Vec<f64>,
    e_up: Vec<f64>,
    e_down: Vec<f64>,
    n_up: Vec<f64>,
    n_down: Vec<f64>,
}

impl RowFaces {
    fn new(nx: usize) -> Self {
        let v = || vec![0.0; nx];
        RowFaces { drift: v(), e_up: v(), e_down: v(), n_up: v(), n_down: v() }
    }

    /// The faces of row `j`: east faces `i = 0..nx-1` (to `i + 1`), north faces (to row
    /// `j + 1`, if any).
    fn fill(&mut self, p: &SpotProblem<'_>, j: usize) {
        self.fill_east(p, j);
        if j + 1 < p.grid.ny {
            self.fill_north(p, j);
        }
    }

    /// The east faces of row `j`: `e_*[i]` between cells `i` and `i + 1`.
    fn fill_east(&mut self, p: &SpotProblem<'_>, j: usize) {
        let nx = p.grid.nx;
        let dx = &p.dx[j * nx..(j + 1) * nx];
        for (d, w) in self.drift[..nx - 1].iter_mut().zip(dx.windows(2)) {
            *d = 0.5 * (w[0] + w[1]);
        }
        p.face_row(&self.drift[..nx - 1], &mut self.e_up[..nx - 1], &mut self.e_down[..nx - 1]);
    }

    /// The north faces of row `j < ny - 1`: `n_*[i]` between rows `j` and `j + 1`.
    fn fill_north(&mut self, p: &SpotProblem<'_>, j: usize) {
        let nx = p.grid.nx;
        let row = j * nx;
        let (a, b) = (&p.dy[row..row + nx], &p.dy[row + nx..row + 2 * nx]);
        for ((d, x), y) in self.drift.iter_mut().zip(a).zip(b) {
            *d = 0.5 * (x + y);
        }
        p.face_row(&self.drift, &mut self.n_up, &mut self.n_down);
    }
}

/// Face areas of a grid per column (theory §9.1): `ax[i]` of the vertical face `i`
/// (`0..=nx`), `ay[i]` of the horizontal faces of column `i`; all `h` in the plane.
pub fn face_areas(g: &Grid) -> (Vec<f64>, Vec<f64>) {
    ((0..=g.nx).map(|i| g.x_face_area(i)).collect(), (0..g.nx).map(|i| g.y_face_area(i)).collect())
}

/// Cell volumes per column (`h²` in the plane, `r_c h²` per radian on an axisymmetric grid).
pub fn column_volumes(g: &Grid) -> Vec<f64> {
    (0..g.nx).map(|i| g.cell_volume(i)).collect()
}
