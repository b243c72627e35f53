//! The geometry of the walk: a gridded rectangle with the continuum boundary rules,
//! the cell-centred drift and the kernel renormalisation.

use super::rng::Rng;
use super::walker::{blend, inside, CellMap};
use crate::domain::Domain;
use crate::drift::DriftField;
use crate::error::{all_finite, positive, Result, SfrError};
use crate::mesh::Grid;
use crate::mesh::{BoundaryKind, WalkerRule};
use crate::presets::SiloParams;
use crate::spot::{Boundaries, FaceBc};
use crate::velocity::{Convolver, DiscreteKernel, Kernel};

/// Sides of the rectangle.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Side {
    Left,
    Right,
    Bottom,
    Top,
}

/// A geometry for the spot walk: a rectangle gridded like the continuum solver, the
/// cell-centred drift, the boundary conditions of the continuum spot equation (mapped by
/// the rules in the module docs), and the kernel renormalisation `N = w*chi`.
///
/// Any geometry plugs in as the labelled [`Domain`] of the continuum pipeline
/// ([`SpotDomain::from_domain`]) with its drift; closed periodic layers (the shear
/// presets) through [`SpotDomain::periodic_layer`].
#[derive(Debug, Clone)]
pub struct SpotDomain {
    /// The grid (cell `h`, in d).
    pub grid: Grid,
    /// Drift `x` per cell.
    pub dx: Vec<f64>,
    /// Drift `y` per cell.
    pub dy: Vec<f64>,
    /// Continuum boundary conditions.
    pub bcs: Boundaries,
    /// Spot size `L_s` (d).
    pub spot_size: f64,
    /// Influence function.
    pub kernel: Kernel,
    /// `N(r_c) = (w*chi)(r_c)` per cell.
    pub norm: Vec<f64>,
    /// The wall baths' share of the convolution, `(w * (chi_bath v_bath))(r_c)` per cell
    /// `(x, y)`, added to the walks' deposits before dividing by `N` (the continuum's
    /// [`Domain::convolve`]); `None` when every wall is at rest. In the units of the
    /// outputs (for [`SpotDomain::from_domain`]: the mean exit speed through the sources,
    /// as [`crate::domain::solve_flow`]).
    pub bath: Option<(Vec<f64>, Vec<f64>)>,
    /// Factor applied to every output (a preset's normalisation; 1 = raw continuum units).
    pub scale: f64,
    rules: [Vec<WalkerRule>; 4],
    /// Left and right faces identified (periodic in `x`).
    pub periodic_x: bool,
    /// `(side, face index, cumulative source strength q h)`.
    sources: Vec<(Side, usize, f64)>,
    total_source: f64,
}

impl SpotDomain {
    /// The walk on a labelled [`Domain`] with the drift `drift` (e.g.
    /// [`crate::domain::domain_drift`]): the spot conditions of
    /// [`Domain::spot_conditions`] on the grid-edge faces, each face's walker rule from
    /// its kind ([`BoundaryKind`]'s walker rule: walls and flux sources reflect, free
    /// surfaces and outflows absorb, prescribed densities are refused), and the kernel
    /// normalisation `N = w*chi` and wall baths of [`Domain::convolution_field`], the
    /// continuum's convolution rule. Outputs are normalised as
    /// [`crate::domain::solve_flow`]'s: the mean exit speed of `u*` through the sources is
    /// 1 (the free volume created per `dt` equals the sources' length).
    ///
    /// Domains with cells outside the material (a mask: staircase walls inside the grid)
    /// are refused: the walker reflects at the grid's edge faces only.
    pub fn from_domain(domain: &Domain, drift: &DriftField, spot_size: f64, kernel: Kernel) -> Result<Self> {
        domain.validate()?;
        let g = domain.grid;
        if g.is_axisymmetric() {
            return Err(SfrError::invalid(
                "frame",
                "axisymmetric",
                "a planar domain in the Monte Carlo walk (the walker steps in the plane; an axisymmetric walk \
                 is not implemented)",
            ));
        }
        let masked = domain.region.iter().filter(|r| **r != 0).count();
        if masked > 0 {
            return Err(SfrError::invalid(
                "domain",
                format!("{masked} cells outside the material (a mask: walls inside the grid)"),
                "a domain whose every cell is material in the Monte Carlo (walker reflection at wall faces \
                 inside the grid is not implemented; walls on the grid's edge faces only)",
            ));
        }
        let (bcs, _) = domain.spot_conditions();
        let k = DiscreteKernel::new(kernel, spot_size, g.h)?;
        let field = domain.convolution_field(k.m);
        let mut d = Self::build(g, drift.dx.clone(), drift.dy.clone(), bcs, spot_size, kernel, &field.chi, false)?;
        let (bx, by) = &field.bath;
        if bx.iter().chain(by).any(|v| *v != 0.0) {
            let conv = Convolver::new(field.nx, field.ny, &k)?;
            let window = |full: Vec<f64>| -> Vec<f64> {
                let mut w = vec![0.0; g.len()];
                for j in 0..g.ny {
                    let q = (j + k.m) * field.nx + k.m;
                    w[j * g.nx..(j + 1) * g.nx].copy_from_slice(&full[q..q + g.nx]);
                }
                w
            };
            d.bath = Some((window(conv.apply(bx)?), window(conv.apply(by)?)));
        }
        // solve_flow's normalisation: the outflow through the sources is their length (cut
        // faces by their share)
        let length = domain.source_length();
        d.scale = length / (spot_size * d.total_source);
        if !(d.total_source.is_finite() && d.scale.is_finite() && d.scale > 0.0) {
            return Err(SfrError::invalid(
                "source strength",
                crate::error::fmt_f64(d.total_source),
                "sources whose total injected spot flux sum(q h) and its inverse are finite (the walk samples \
                 the sources by their share of it)",
            ));
        }
        Ok(d)
    }

    /// A closed layer for the stationary mode ([`super::run_stationary`]), periodic in `x`
    /// (the shear direction), with the given rules on the bottom and top faces
    /// (`Wall` = zero spot flux, as the 1D shear presets of [`crate::oned`]). `dx, dy`
    /// per cell. The kernel normalisation is not used in this mode.
    pub fn periodic_layer(
        grid: Grid,
        dx: Vec<f64>,
        dy: Vec<f64>,
        bottom: FaceBc,
        top: FaceBc,
        spot_size: f64,
    ) -> Result<Self> {
        let mut bcs = Boundaries::uniform(&grid, FaceBc::Wall);
        bcs.bottom = vec![bottom; grid.nx];
        bcs.top = vec![top; grid.nx];
        let k = DiscreteKernel::new(Kernel::Disk, spot_size, grid.h)?;
        let chi = vec![1.0; (grid.nx + 2 * k.m) * (grid.ny + 2 * k.m)];
        let mut d = Self::build(grid, dx, dy, bcs, spot_size, Kernel::Disk, &chi, true)?;
        d.rules[0] = vec![WalkerRule::Periodic; grid.ny];
        d.rules[1] = vec![WalkerRule::Periodic; grid.ny];
        d.periodic_x = true;
        Ok(d)
    }

    /// The heap / slow surface flow (paper §IV.D, [`crate::oned::heap`]) as a periodic
    /// layer: `x` downhill in the heap frame, `y` the outward normal, free surface at
    /// `y = 0`, base at `y = -depth`, zero spot flux at both (as the 1D preset); the drift
    /// is the exact heap drift (uniform). `width` and `depth` multiples of `cell` (d).
    pub fn heap(phi_deg: f64, spot_size: f64, depth: f64, width: f64, cell: f64) -> Result<Self> {
        let st = crate::stress::exact::HeapState::new(phi_deg)?;
        let (d_depth, d_x) = crate::oned::heap_drift(&st)?;
        positive("cell", cell)?;
        let nx = (width / cell).round();
        let ny = (depth / cell).round();
        if !(nx >= 2.0 && ny >= 2.0)
            || (nx * cell - width).abs() > 1e-9 * width
            || (ny * cell - depth).abs() > 1e-9 * depth
        {
            return Err(SfrError::invalid(
                "width/depth",
                format!("{width} x {depth}"),
                format!("multiples of cell = {cell} of at least 2 cells"),
            ));
        }
        let g = Grid::new(nx as usize, ny as usize, cell, 0.0, -depth)?;
        Self::periodic_layer(g, vec![d_x; g.len()], vec![-d_depth; g.len()], FaceBc::Wall, FaceBc::Wall, spot_size)
    }

    #[allow(clippy::too_many_arguments)]
    fn build(
        grid: Grid,
        dx: Vec<f64>,
        dy: Vec<f64>,
        bcs: Boundaries,
        spot_size: f64,
        kernel: Kernel,
        chi: &[f64],
        closed: bool,
    ) -> Result<Self> {
        positive("spot_size", spot_size)?;
        grid.check_field("drift x", &dx)?;
        grid.check_field("drift y", &dy)?;
        all_finite("drift", &dx)?;
        all_finite("drift", &dy)?;
        if dx.iter().zip(&dy).any(|(a, b)| a * a + b * b > 1.0 + 1e-9) {
            return Err(SfrError::invalid("drift", "|d| > 1", "a direction field with |d| <= 1 per cell"));
        }
        let k = DiscreteKernel::new(kernel, spot_size, grid.h)?;
        let m = k.m;
        let (nxe, nye) = (grid.nx + 2 * m, grid.ny + 2 * m);
        if chi.len() != nxe * nye {
            return Err(SfrError::Shape(format!("chi has {} values, expected ({nye}, {nxe})", chi.len())));
        }
        all_finite("chi", chi)?;
        let side_rules = |v: &[FaceBc]| v.iter().map(|b| b.kind().walker_rule()).collect::<Result<Vec<_>>>();
        if bcs.left.len() != grid.ny
            || bcs.right.len() != grid.ny
            || bcs.bottom.len() != grid.nx
            || bcs.top.len() != grid.nx
        {
            return Err(SfrError::Shape("boundary face counts do not match the grid".into()));
        }
        let rules = [side_rules(&bcs.left)?, side_rules(&bcs.right)?, side_rules(&bcs.bottom)?, side_rules(&bcs.top)?];
        let mut sources = Vec::new();
        let mut total = 0.0;
        for (side, v) in
            [(Side::Left, &bcs.left), (Side::Right, &bcs.right), (Side::Bottom, &bcs.bottom), (Side::Top, &bcs.top)]
        {
            for (i, bc) in v.iter().enumerate() {
                if let FaceBc::Flux(q) = *bc {
                    if q > 0.0 {
                        total += q * grid.h;
                        sources.push((side, i, total));
                    }
                }
            }
        }
        if sources.is_empty() && !closed {
            return Err(SfrError::Singular("no spot source (no Flux face with q > 0): no spots are created".into()));
        }
        if !closed && !rules.iter().flatten().any(|r| matches!(r, WalkerRule::Absorb { .. })) {
            return Err(SfrError::Singular(
                "no absorbing or outflow face: spots never leave and the steady state does not exist".into(),
            ));
        }
        let full = Convolver::new(nxe, nye, &k)?.apply(chi)?;
        let mut norm = vec![0.0; grid.len()];
        for j in 0..grid.ny {
            for i in 0..grid.nx {
                norm[grid.idx(i, j)] = full[(j + m) * nxe + i + m];
            }
        }
        Ok(SpotDomain {
            grid,
            dx,
            dy,
            bcs,
            spot_size,
            kernel,
            norm,
            bath: None,
            scale: 1.0,
            rules,
            periodic_x: false,
            sources,
            total_source: total,
        })
    }

    /// The silo preset ([`crate::presets`]): [`SpotDomain::from_domain`] of the silo's
    /// labelled domain ([`SiloParams::domain`]) with its drift, normalised as
    /// [`crate::presets::solve_silo`] (outflow of `u*` = `w_o`). Requires the flux source
    /// rule.
    pub fn silo(p: &SiloParams) -> Result<Self> {
        if !matches!(p.source, BoundaryKind::SourceFlux(_)) {
            return Err(SfrError::invalid(
                "source",
                "density",
                "'flux' in the Monte Carlo (spots are injected at the orifice)",
            ));
        }
        let (_, _, drift, _) = crate::presets::silo_problem(p)?;
        let mut d = Self::from_domain(&p.domain()?, &drift, p.spot_size, p.kernel)?;
        d.scale = p.orifice / (p.spot_size * d.total_source);
        Ok(d)
    }

    /// Total source strength `Q = Σ q h` (continuum flux units).
    pub fn total_source(&self) -> f64 {
        self.total_source
    }

    /// Free volume created per `dt` that reproduces the (scaled) continuum fields:
    /// `V_s r = scale · L_s · Q` (d² per dt).
    pub fn free_volume_rate(&self) -> f64 {
        self.scale * self.spot_size * self.total_source
    }

    #[inline]
    pub(super) fn xmin(&self) -> f64 {
        self.grid.x0
    }
    #[inline]
    pub(super) fn xmax(&self) -> f64 {
        self.grid.x0 + self.grid.nx as f64 * self.grid.h
    }
    #[inline]
    pub(super) fn ymin(&self) -> f64 {
        self.grid.y0
    }
    #[inline]
    pub(super) fn ymax(&self) -> f64 {
        self.grid.y0 + self.grid.ny as f64 * self.grid.h
    }

    /// Cell containing `(x, y)` (clamped into the grid).
    #[inline]
    pub fn cell_of(&self, x: f64, y: f64) -> usize {
        CellMap::new(&self.grid).cell(x, y)
    }

    /// Bilinear interpolation of a cell-centred field (constant beyond the outer centres).
    #[inline]
    pub fn interp(&self, f: &[f64], x: f64, y: f64) -> f64 {
        let (k, tx, ty) = CellMap::new(&self.grid).bilinear(x, y);
        let nx = self.grid.nx;
        blend(tx, ty, f[k], f[k + 1], f[k + nx], f[k + nx + 1])
    }

    /// Whether the (left or right, bottom or top) faces carry a periodic rule.
    pub(super) fn periodic_rules(&self) -> (bool, bool) {
        let any = |v: &[WalkerRule]| v.iter().any(|r| matches!(r, WalkerRule::Periodic));
        (any(&self.rules[0]) || any(&self.rules[1]), any(&self.rules[2]) || any(&self.rules[3]))
    }

    /// Rule of the face of `side` at coordinate `s` along it.
    #[inline]
    pub(super) fn rule(&self, side: Side, s: f64) -> WalkerRule {
        let g = &self.grid;
        let (v, o, n) = match side {
            Side::Left => (&self.rules[0], g.y0, g.ny),
            Side::Right => (&self.rules[1], g.y0, g.ny),
            Side::Bottom => (&self.rules[2], g.x0, g.nx),
            Side::Top => (&self.rules[3], g.x0, g.nx),
        };
        let i = (((s - o) / g.h).floor().max(0.0) as usize).min(n - 1);
        v[i]
    }

    /// A creation point on a source face.
    pub(super) fn sample_source(&self, rng: &mut Rng) -> (f64, f64) {
        self.sample_source_face(rng).0
    }

    /// A creation point and the flat index of its face in the face-velocity layout
    /// (`(vertical, index)`), with the sign of an inward crossing.
    pub(super) fn sample_source_face(&self, rng: &mut Rng) -> ((f64, f64), (bool, usize, f64)) {
        let u = rng.uniform() * self.total_source;
        let k = self.sources.partition_point(|s| s.2 < u).min(self.sources.len() - 1);
        let (side, i, _) = self.sources[k];
        let g = &self.grid;
        let t = rng.uniform();
        match side {
            Side::Left => ((self.xmin(), g.y0 + (i as f64 + t) * g.h), (true, i * (g.nx + 1), 1.0)),
            Side::Right => (
                (inside(self.xmax(), self.xmin(), self.xmax()), g.y0 + (i as f64 + t) * g.h),
                (true, i * (g.nx + 1) + g.nx, -1.0),
            ),
            Side::Bottom => ((g.x0 + (i as f64 + t) * g.h, self.ymin()), (false, i, 1.0)),
            Side::Top => (
                (g.x0 + (i as f64 + t) * g.h, inside(self.ymax(), self.ymin(), self.ymax())),
                (false, g.ny * g.nx + i, -1.0),
            ),
        }
    }

    /// Whether a point is inside the closed rectangle.
    #[inline]
    pub fn contains(&self, x: f64, y: f64) -> bool {
        x >= self.xmin() && x <= self.xmax() && y >= self.ymin() && y <= self.ymax()
    }
}
