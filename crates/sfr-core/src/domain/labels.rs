//! The labelled domain: material mask, named boundaries on the grid-edge faces, their
//! validation, spot conditions, convolution baths and outflows.

use crate::error::{Result, SfrError};
use crate::mesh::{BoundaryKind, Frame, Grid, WallMotion};
use crate::spot::{Boundaries, FaceBc};
use crate::velocity::FaceVelocity;
use crate::velocity::{
    convolve_axisymmetric_window, convolve_masked_window, kernel_half_width, DiscreteKernel, Kernel, Window,
};
use rayon::prelude::*;

/// A named boundary.
#[derive(Debug, Clone, PartialEq)]
pub struct Boundary {
    /// Name (unique within the domain), used in messages and results.
    pub name: String,
    /// Kind.
    pub kind: BoundaryKind,
}

/// The convolution's mask and baths on a domain's grid padded by `m` cells on every
/// side (row-major `ny x nx`, `nx = grid.nx + 2m`, `ny = grid.ny + 2m`), from
/// [`Domain::convolution_field`].
#[derive(Debug, Clone, PartialEq)]
pub struct ConvolutionField {
    /// Padding (cells on every side).
    pub m: usize,
    /// Padded width (cells).
    pub nx: usize,
    /// Padded height (cells).
    pub ny: usize,
    /// 1 on the material and the wall baths, 0 in voids.
    pub chi: Vec<f64>,
    /// Material cells (`u~ = u*` there).
    pub material: Vec<bool>,
    /// The walls' rigid velocity `(x, y)` in the baths, 0 elsewhere.
    pub bath: (Vec<f64>, Vec<f64>),
}

impl Boundary {
    /// Checks a domain's boundary list, on any mesh: at least one, names non-empty and
    /// unique, kinds valid ([`BoundaryKind::validate`]).
    pub fn validate_all(boundaries: &[Boundary]) -> Result<()> {
        if boundaries.is_empty() {
            return Err(SfrError::invalid("boundaries", "none", "at least one named boundary"));
        }
        for (a, b) in boundaries.iter().enumerate() {
            if b.name.is_empty() {
                return Err(SfrError::invalid("boundary name", "''", "a non-empty name"));
            }
            if boundaries[..a].iter().any(|c| c.name == b.name) {
                return Err(SfrError::invalid("boundary name", format!("'{}'", b.name), "unique names"));
            }
            b.kind.validate()?;
        }
        Ok(())
    }
}

/// A side of the grid's edge.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Side {
    /// `x = x0`, faces bottom to top.
    Left,
    /// The right edge, faces bottom to top.
    Right,
    /// `y = y0`, faces left to right.
    Bottom,
    /// The top edge, faces left to right.
    Top,
}

impl Side {
    fn index(self) -> usize {
        self as usize
    }
}

/// A grid-edge face cut by the end of a source (e.g. an orifice edge that falls inside a
/// face): the fraction `share` of the face belongs to source `source`, the rest to the
/// wall next to it. The face keeps its label (the boundary covering at least half of it)
/// for the convolution's void rule and for a density source; a flux source injects
/// `share q` on it, it counts `share` of the face's length (area, axisymmetric: a share of
/// the ring's area) in the normalisation, and its outflow is
/// the source's (the wall part carries none).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CutFace {
    /// The side of the edge.
    pub side: Side,
    /// Face index along the side.
    pub face: usize,
    /// The source boundary's index.
    pub source: u32,
    /// The source's share of the face, in `(0, 1]`.
    pub share: f64,
}

/// A labelled Cartesian domain (see the module docs for the label convention).
#[derive(Debug, Clone, PartialEq)]
pub struct Domain {
    /// The grid (cell size `h` in d).
    pub grid: Grid,
    /// Per cell: 0 = material, `b + 1` = outside the material beyond boundary `b`.
    pub region: Vec<u32>,
    /// Boundary index of each face at `x = x0`, bottom to top (`ny`).
    pub left: Vec<u32>,
    /// Boundary index of each face at the right edge (`ny`).
    pub right: Vec<u32>,
    /// Boundary index of each face at `y = y0`, left to right (`nx`).
    pub bottom: Vec<u32>,
    /// Boundary index of each face at the top edge (`nx`).
    pub top: Vec<u32>,
    /// The boundaries.
    pub boundaries: Vec<Boundary>,
    /// Edge faces only partly on a source ([`CutFace`]; usually none).
    pub cut: Vec<CutFace>,
}

impl Domain {
    /// A rectangle of material with one boundary per side (in the order left, right,
    /// bottom, top) and no mask.
    pub fn rectangle(grid: Grid, left: Boundary, right: Boundary, bottom: Boundary, top: Boundary) -> Self {
        Domain {
            region: vec![0; grid.len()],
            left: vec![0; grid.ny],
            right: vec![1; grid.ny],
            bottom: vec![2; grid.nx],
            top: vec![3; grid.nx],
            grid,
            boundaries: vec![left, right, bottom, top],
            cut: Vec::new(),
        }
    }

    /// Whether every cell is material (a full rectangle, no mask).
    pub fn is_rectangle(&self) -> bool {
        crate::par::first_index(&self.region, |r| *r != 0).is_none()
    }

    /// Material mask (`true` = material).
    pub fn mask(&self) -> Vec<bool> {
        self.region.iter().map(|r| *r == 0).collect()
    }

    fn sides(&self) -> [(&'static str, &Vec<u32>, usize); 4] {
        let g = &self.grid;
        [
            ("left", &self.left, g.ny),
            ("right", &self.right, g.ny),
            ("bottom", &self.bottom, g.nx),
            ("top", &self.top, g.nx),
        ]
    }

    /// Cell next to face `f` of a side.
    fn side_cell(&self, side: usize, f: usize) -> usize {
        let g = &self.grid;
        match side {
            0 => g.idx(0, f),
            1 => g.idx(g.nx - 1, f),
            2 => g.idx(f, 0),
            _ => g.idx(f, g.ny - 1),
        }
    }

    /// Checks shapes, labels and the consistency of the boundaries with the mask.
    pub fn validate(&self) -> Result<()> {
        let g = &self.grid;
        let nb = self.boundaries.len();
        Boundary::validate_all(&self.boundaries)?;
        if self.region.len() != g.len() {
            return Err(SfrError::Shape(format!(
                "region has {} labels, the grid has {} cells",
                self.region.len(),
                g.len()
            )));
        }
        if let Some(r) = crate::par::first_index(&self.region, |r| *r as usize > nb).map(|k| self.region[k]) {
            return Err(SfrError::invalid(
                "region",
                r,
                format!("labels in [0, {nb}] (0 = material, b + 1 = beyond boundary b)"),
            ));
        }
        for (name, v, n) in self.sides() {
            if v.len() != n {
                return Err(SfrError::Shape(format!("{name} edge has {} labels, expected {n}", v.len())));
            }
            if let Some(b) = v.iter().find(|b| **b as usize >= nb) {
                return Err(SfrError::invalid("edge label", b, format!("boundary indices in [0, {nb})")));
            }
        }
        if !self.region.contains(&0) {
            return Err(SfrError::invalid("region", "no material cell", "at least one material cell (label 0)"));
        }
        // non-wall regions must not border the material inside the grid (nothing to look
        // at on a full rectangle)
        let mut touching = vec![0usize; nb];
        let solid_rows = if self.is_rectangle() { 0 } else { g.ny };
        for j in 0..solid_rows {
            for i in 0..g.nx {
                let k = g.idx(i, j);
                if self.region[k] != 0 {
                    continue;
                }
                let mut see = |q: usize| {
                    let r = self.region[q];
                    if r != 0 {
                        touching[(r - 1) as usize] += 1;
                    }
                };
                if i > 0 {
                    see(k - 1);
                }
                if i + 1 < g.nx {
                    see(k + 1);
                }
                if j > 0 {
                    see(k - g.nx);
                }
                if j + 1 < g.ny {
                    see(k + g.nx);
                }
            }
        }
        for (b, n) in touching.iter().enumerate() {
            let bd = &self.boundaries[b];
            if *n > 0 && !bd.kind.is_wall() {
                return Err(SfrError::invalid(
                    "region",
                    format!("'{}' ({}) borders the material at {n} faces inside the grid", bd.name, bd.kind.describe()),
                    "only walls inside the grid: sources, free surfaces and outflows on the grid's edge faces",
                ));
            }
        }
        // sources: on material faces only (a source painted over a wall's solid is a
        // conflict), and each declared source must reach the material
        let mut on_material = vec![0usize; nb];
        let mut on_solid = vec![0usize; nb];
        for (s, (_, v, _)) in self.sides().iter().enumerate() {
            for (f, b) in v.iter().enumerate() {
                let k = self.side_cell(s, f);
                let r = self.region[k];
                if r == 0 {
                    on_material[*b as usize] += 1;
                } else if self.boundaries[(r - 1) as usize].kind.is_wall() {
                    on_solid[*b as usize] += 1;
                }
            }
        }
        for (b, bd) in self.boundaries.iter().enumerate() {
            if bd.kind.is_source() && on_solid[b] > 0 {
                return Err(SfrError::invalid(
                    "source",
                    format!(
                        "'{}' lies on {} edge faces of a wall's solid (cells outside the material)",
                        bd.name, on_solid[b]
                    ),
                    "a source on faces of material cells only, not touching a wall's solid",
                ));
            }
            if bd.kind.is_source() && on_material[b] == 0 {
                return Err(SfrError::invalid(
                    "source",
                    format!("'{}' has no face on the material", bd.name),
                    "a source with at least one face on a material cell",
                ));
            }
        }
        // the axis r = 0 is no face (zero area): only a wall label, which nothing reads
        if g.is_axisymmetric() && g.x_face_area(0) == 0.0 {
            if let Some(b) = self.left.iter().find(|b| !self.boundaries[**b as usize].kind.is_wall()) {
                let bd = &self.boundaries[*b as usize];
                let name = if bd.kind.is_source() { "source" } else { "boundary" };
                return Err(SfrError::invalid(
                    name,
                    format!("'{}' ({}) lies on the left edge, the axis r = 0", bd.name, bd.kind.describe()),
                    "a wall label on the axis (its faces have zero area: no flux passes them, nothing leaves or \
                     enters there); sources, free surfaces and outflows on faces with r > 0",
                ));
            }
        }
        self.validate_cuts()?;
        if !self.boundaries.iter().enumerate().any(|(b, bd)| bd.kind.is_source() && on_material[b] > 0) {
            return Err(SfrError::Singular("no spot source on the material's boundary (declare a source boundary on the grid edge): the only steady solution is rho = 0".into()));
        }
        Ok(())
    }

    /// Cut faces: on a side's face in range, next to a material cell, of a source, with a
    /// share in `(0, 1]`, at most one per face.
    fn validate_cuts(&self) -> Result<()> {
        let sides = self.sides();
        for (a, c) in self.cut.iter().enumerate() {
            let (name, labels, n) = sides[c.side.index()];
            if c.face >= n {
                return Err(SfrError::invalid(
                    "cut face",
                    c.face,
                    format!("a face index in [0, {n}) on the {name} edge"),
                ));
            }
            if !(c.share > 0.0 && c.share <= 1.0) {
                return Err(SfrError::invalid("cut share", crate::error::fmt_f64(c.share), "a share in (0, 1]"));
            }
            let src = self.boundaries.get(c.source as usize);
            if !src.is_some_and(|b| b.kind.is_source()) {
                return Err(SfrError::invalid("cut source", c.source, "the index of a source boundary"));
            }
            let label = &self.boundaries[labels[c.face] as usize];
            if label.kind.is_source() && labels[c.face] != c.source {
                return Err(SfrError::invalid(
                    "cut face",
                    format!("{name} face {} (labelled '{}')", c.face, label.name),
                    "a face labelled with its own source or with the wall next to it",
                ));
            }
            if self.region[self.side_cell(c.side.index(), c.face)] != 0 {
                return Err(SfrError::invalid(
                    "cut face",
                    format!("{name} face {}", c.face),
                    "a face of a material cell",
                ));
            }
            if self.cut[..a].iter().any(|d| d.side == c.side && d.face == c.face) {
                return Err(SfrError::invalid(
                    "cut face",
                    format!("{name} face {}", c.face),
                    "at most one cut per face",
                ));
            }
        }
        Ok(())
    }

    /// The labels of a side.
    fn side_labels(&self, side: Side) -> &[u32] {
        match side {
            Side::Left => &self.left,
            Side::Right => &self.right,
            Side::Bottom => &self.bottom,
            Side::Top => &self.top,
        }
    }

    /// The spot equation's boundary conditions (per grid-edge face) and mask: each face's
    /// kind ([`BoundaryKind::face_bc`]); a cut face of a flux source injects its share.
    pub fn spot_conditions(&self) -> (Boundaries, Vec<bool>) {
        (self.spot_boundaries(), self.mask())
    }

    /// The spot equation's boundary conditions of [`Domain::spot_conditions`] alone.
    pub fn spot_boundaries(&self) -> Boundaries {
        let conv = |v: &Vec<u32>| v.iter().map(|b| self.boundaries[*b as usize].kind.face_bc()).collect::<Vec<_>>();
        let mut sides = [conv(&self.left), conv(&self.right), conv(&self.bottom), conv(&self.top)];
        for c in &self.cut {
            if let BoundaryKind::SourceFlux(q) = self.boundaries[c.source as usize].kind {
                sides[c.side.index()][c.face] = FaceBc::Flux(c.share * q);
            }
        }
        let [left, right, bottom, top] = sides;
        Boundaries { left, right, bottom, top }
    }

    /// Label of a cell of the grid extended by `m` cells on every side (see the module
    /// docs): `0` material, `b + 1` beyond boundary `b`.
    fn extended_label(&self, ie: isize, je: isize) -> u32 {
        let g = &self.grid;
        let (nx, ny) = (g.nx as isize, g.ny as isize);
        let ic = ie.clamp(0, nx - 1) as usize;
        let jc = je.clamp(0, ny - 1) as usize;
        let k = g.idx(ic, jc);
        let (ox, oy) = (if ie < 0 { -ie } else { ie - (nx - 1) }, if je < 0 { -je } else { je - (ny - 1) });
        let (out_x, out_y) = (ox > 0, oy > 0);
        if !out_x && !out_y {
            return self.region[k];
        }
        if self.region[k] != 0 {
            return self.region[k];
        }
        let lx = if ie < 0 { self.left[jc] } else { self.right[jc] } + 1;
        let ly = if je < 0 { self.bottom[ic] } else { self.top[ic] } + 1;
        match (out_x, out_y) {
            (true, false) => lx,
            (false, true) => ly,
            _ => {
                let void = |l: u32| !self.boundaries[(l - 1) as usize].kind.is_wall();
                // void wins over a wall; between two walls, the side overshot more
                if void(lx) || (!void(ly) && ox >= oy) {
                    lx
                } else {
                    ly
                }
            }
        }
    }

    /// The convolution's mask and wall baths on the grid padded by `m` cells on every
    /// side (the module docs' wall/void rule, cells beyond the edge labelled by their
    /// edge face): `chi = 1` on the material and beyond walls, 0 in voids; the bath
    /// velocity beyond walls, 0 elsewhere. The one rule that
    /// [`Domain::convolve`] and the Monte Carlo walker
    /// ([`crate::montecarlo::SpotDomain::from_domain`]) share.
    pub fn convolution_field(&self, m: usize) -> ConvolutionField {
        let g = &self.grid;
        let (nxe, nye) = (g.nx + 2 * m, g.ny + 2 * m);
        let mut chi = vec![0.0; nxe * nye];
        let mut material = vec![false; nxe * nye];
        let mut bx = vec![0.0; nxe * nye];
        let mut by = vec![0.0; nxe * nye];
        chi.par_chunks_mut(nxe)
            .zip(material.par_chunks_mut(nxe))
            .zip(bx.par_chunks_mut(nxe))
            .zip(by.par_chunks_mut(nxe))
            .enumerate()
            .for_each(|(je, (((crow, mrow), xrow), yrow))| {
                for ie in 0..nxe {
                    let (i, j) = (ie as isize - m as isize, je as isize - m as isize);
                    let label = self.extended_label(i, j);
                    if label == 0 {
                        crow[ie] = 1.0;
                        mrow[ie] = true;
                    } else if let Some((vx, vy)) = self.bath_at(label, i, j) {
                        crow[ie] = 1.0;
                        xrow[ie] = vx;
                        yrow[ie] = vy;
                    }
                }
            });
        ConvolutionField { m, nx: nxe, ny: nye, chi, material, bath: (bx, by) }
    }

    /// The bath velocity of the padded cell `(i, j)` beyond boundary `label - 1` (the
    /// wall's rigid velocity at the cell centre), `None` beyond a void (non-wall) boundary.
    fn bath_at(&self, label: u32, i: isize, j: isize) -> Option<(f64, f64)> {
        let g = &self.grid;
        self.boundaries[(label - 1) as usize]
            .kind
            .bath_velocity(g.x0 + (i as f64 + 0.5) * g.h, g.y0 + (j as f64 + 0.5) * g.h)
    }

    /// [`Domain::convolution_field`] of a full rectangle with `u*` already in place:
    /// `(nx, ny, chi, u~ x, u~ y)` on the padded grid. The grid's own rows are copied
    /// whole; only the padding asks the labels (the same values as the general path).
    fn rectangle_convolution_field(
        &self,
        m: usize,
        u_star: (&[f64], &[f64]),
    ) -> (usize, usize, Vec<f64>, Vec<f64>, Vec<f64>) {
        let g = &self.grid;
        let (nxe, nye) = (g.nx + 2 * m, g.ny + 2 * m);
        let mut chi = vec![0.0; nxe * nye];
        let mut ex = vec![0.0; nxe * nye];
        let mut ey = vec![0.0; nxe * nye];
        chi.par_chunks_mut(nxe).zip(ex.par_chunks_mut(nxe)).zip(ey.par_chunks_mut(nxe)).enumerate().for_each(
            |(je, ((crow, xrow), yrow))| {
                let inside = je >= m && je < m + g.ny;
                let mut pad = |ie: usize| {
                    let (i, j) = (ie as isize - m as isize, je as isize - m as isize);
                    if let Some((vx, vy)) = self.bath_at(self.extended_label(i, j), i, j) {
                        crow[ie] = 1.0;
                        xrow[ie] = vx;
                        yrow[ie] = vy;
                    }
                };
                if !inside {
                    (0..nxe).for_each(&mut pad);
                    return;
                }
                (0..m).chain(m + g.nx..nxe).for_each(&mut pad);
                let k = g.idx(0, je - m);
                crow[m..m + g.nx].fill(1.0);
                xrow[m..m + g.nx].copy_from_slice(&u_star.0[k..k + g.nx]);
                yrow[m..m + g.nx].copy_from_slice(&u_star.1[k..k + g.nx]);
            },
        );
        (nxe, nye, chi, ex, ey)
    }

    /// Convolves the cell-centred `u*` (material cells) with the wall/void rule of the
    /// module docs ([`Domain::convolution_field`]); returns the convolved components per
    /// cell (0 outside the material). On an axisymmetric grid the components are
    /// `(u_r, u_z)` and the kernel is the 3D ball or Gaussian reduced over the azimuth
    /// ([`crate::velocity::convolve_axisymmetric_window`], theory §9.4).
    pub fn convolve(&self, u_star: (&[f64], &[f64]), kernel: Kernel, spot_size: f64) -> Result<(Vec<f64>, Vec<f64>)> {
        self.convolve_by(u_star, kernel, spot_size, self.is_rectangle())
    }

    /// [`Domain::convolve`], through the rectangle's fast fill (`rect`, a full rectangle
    /// only) or the general one.
    pub(super) fn convolve_by(
        &self,
        u_star: (&[f64], &[f64]),
        kernel: Kernel,
        spot_size: f64,
        rect: bool,
    ) -> Result<(Vec<f64>, Vec<f64>)> {
        let g = &self.grid;
        g.check_field("u* x", u_star.0)?;
        g.check_field("u* y", u_star.1)?;
        if g.is_axisymmetric() {
            self.check_axisymmetric_baths()?;
        }
        let m = kernel_half_width(kernel, spot_size, g.h)?;
        let (nxe, nye, chi, ex, ey) = if rect {
            self.rectangle_convolution_field(m, u_star)
        } else {
            let ConvolutionField { nx: nxe, ny: nye, chi, material, bath: (mut ex, mut ey), .. } =
                self.convolution_field(m);
            ex.par_chunks_mut(nxe).zip(ey.par_chunks_mut(nxe)).zip(material.par_chunks(nxe)).enumerate().for_each(
                |(je, ((xrow, yrow), mrow))| {
                    for ie in 0..nxe {
                        if mrow[ie] {
                            let q = g.idx(ie - m, je - m);
                            xrow[ie] = u_star.0[q];
                            yrow[ie] = u_star.1[q];
                        }
                    }
                },
            );
            (nxe, nye, chi, ex, ey)
        };
        let win = Window { i0: m, j0: m, nx: g.nx, ny: g.ny };
        // the one dispatch on the frame: the planar kernel, or the 3D kernel reduced over
        // the azimuth (x = r, y = z; padded columns at r < 0 carry no weight: the axis is
        // not a boundary)
        let (mut ux, mut uy) = match g.frame {
            Frame::Planar => {
                let k = DiscreteKernel::new(kernel, spot_size, g.h)?;
                let mut r = convolve_masked_window(nxe, nye, &[&ex, &ey], &chi, &k, win)?;
                let uy = r.pop().unwrap_or_default();
                (r.pop().unwrap_or_default(), uy)
            }
            Frame::Axisymmetric => {
                let x_left = g.x0 - m as f64 * g.h;
                convolve_axisymmetric_window((nxe, nye), g.h, x_left, (&ex, &ey), &chi, kernel, spot_size, win)?
            }
        };
        if rect {
            return Ok((ux, uy));
        }
        // 0 outside the material
        ux.par_iter_mut().zip(uy.par_iter_mut()).zip(self.region.par_iter()).for_each(|((x, y), reg)| {
            if *reg != 0 {
                (*x, *y) = (0.0, 0.0);
            }
        });
        Ok((ux, uy))
    }

    /// On an axisymmetric grid a wall's bath must be a rigid motion of the revolved wall:
    /// a translation along the axis (`vx = 0`) or rest. A radial translation or a rotation
    /// of the meridional plane is refused, naming the boundary.
    fn check_axisymmetric_baths(&self) -> Result<()> {
        for bd in &self.boundaries {
            let ok = match bd.kind {
                BoundaryKind::Wall(WallMotion::Translating { vx, .. }) => vx == 0.0,
                BoundaryKind::Wall(WallMotion::Rotating { omega, .. }) => omega == 0.0,
                _ => true,
            };
            if !ok {
                return Err(SfrError::invalid(
                    "wall velocity",
                    format!("'{}' ({})", bd.name, bd.kind.describe()),
                    "on an axisymmetric grid a wall at rest or translating along the axis (vx = 0): a radial or \
                     rotating motion of the meridional plane is not a rigid motion of the revolved wall",
                ));
            }
        }
        Ok(())
    }

    /// Volume flux of `u*` out of the material through each boundary (edge faces and
    /// mask faces), in the units of `faces` times an area: the face length in the plane,
    /// the face area per radian on an axisymmetric grid (the axis faces have none).
    pub fn boundary_outflow(&self, faces: &FaceVelocity) -> Vec<f64> {
        let g = &self.grid;
        if g.is_axisymmetric() {
            return self.boundary_outflow_axisymmetric(faces);
        }
        let (nx, ny, h) = (g.nx, g.ny, g.h);
        let mut out = vec![0.0; self.boundaries.len()];
        let rows = if self.is_rectangle() {
            // a full rectangle has boundary faces on the grid's edge only
            for j in 0..ny {
                out[self.left[j] as usize] -= faces.ux[j * (nx + 1)] * h;
                out[self.right[j] as usize] += faces.ux[j * (nx + 1) + nx] * h;
            }
            for i in 0..nx {
                out[self.bottom[i] as usize] -= faces.uy[i] * h;
                out[self.top[i] as usize] += faces.uy[ny * nx + i] * h;
            }
            0
        } else {
            ny
        };
        for j in 0..rows {
            for i in 0..nx {
                let k = g.idx(i, j);
                if self.region[k] != 0 {
                    continue;
                }
                // (outward face velocity, label beyond)
                let w = (-faces.ux[j * (nx + 1) + i], if i == 0 { self.left[j] + 1 } else { self.region[k - 1] });
                let e =
                    (faces.ux[j * (nx + 1) + i + 1], if i + 1 == nx { self.right[j] + 1 } else { self.region[k + 1] });
                let s = (-faces.uy[j * nx + i], if j == 0 { self.bottom[i] + 1 } else { self.region[k - nx] });
                let n = (faces.uy[(j + 1) * nx + i], if j + 1 == ny { self.top[i] + 1 } else { self.region[k + nx] });
                for (v, l) in [w, e, s, n] {
                    if l != 0 {
                        out[(l - 1) as usize] += v * h;
                    }
                }
            }
        }
        // a cut face's flux is its source's (the wall part of it carries none)
        for c in &self.cut {
            let f = c.face;
            let v = match c.side {
                Side::Left => -faces.ux[f * (nx + 1)],
                Side::Right => faces.ux[f * (nx + 1) + nx],
                Side::Bottom => -faces.uy[f],
                Side::Top => faces.uy[ny * nx + f],
            };
            out[self.side_labels(c.side)[f] as usize] -= v * h;
            out[c.source as usize] += v * h;
        }
        out
    }

    /// [`Domain::boundary_outflow`] with the axisymmetric face areas (one loop over every
    /// material cell's faces; the axis faces have zero area and carry nothing).
    fn boundary_outflow_axisymmetric(&self, faces: &FaceVelocity) -> Vec<f64> {
        let g = &self.grid;
        let (nx, ny) = (g.nx, g.ny);
        let (ax, ay) = crate::spot::face_areas(g);
        let mut out = vec![0.0; self.boundaries.len()];
        for j in 0..ny {
            for i in 0..nx {
                let k = g.idx(i, j);
                if self.region[k] != 0 {
                    continue;
                }
                // (outward volume flux, label beyond)
                let w =
                    (-faces.ux[j * (nx + 1) + i] * ax[i], if i == 0 { self.left[j] + 1 } else { self.region[k - 1] });
                let e = (
                    faces.ux[j * (nx + 1) + i + 1] * ax[i + 1],
                    if i + 1 == nx { self.right[j] + 1 } else { self.region[k + 1] },
                );
                let s = (-faces.uy[j * nx + i] * ay[i], if j == 0 { self.bottom[i] + 1 } else { self.region[k - nx] });
                let n = (
                    faces.uy[(j + 1) * nx + i] * ay[i],
                    if j + 1 == ny { self.top[i] + 1 } else { self.region[k + nx] },
                );
                for (v, l) in [w, e, s, n] {
                    if l != 0 {
                        out[(l - 1) as usize] += v;
                    }
                }
            }
        }
        for c in &self.cut {
            let f = c.face;
            let v = match c.side {
                Side::Left => -faces.ux[f * (nx + 1)] * ax[0],
                Side::Right => faces.ux[f * (nx + 1) + nx] * ax[nx],
                Side::Bottom => -faces.uy[f] * ay[f],
                Side::Top => faces.uy[ny * nx + f] * ay[f],
            };
            out[self.side_labels(c.side)[f] as usize] -= v;
            out[c.source as usize] += v;
        }
        out
    }

    /// Area of the edge face `f` of side `s` (0 left, 1 right, 2 bottom, 3 top): `h` in
    /// the plane, per radian on an axisymmetric grid (0 on the axis).
    fn edge_face_area(&self, s: usize, f: usize) -> f64 {
        let g = &self.grid;
        match s {
            0 => g.x_face_area(0),
            1 => g.x_face_area(g.nx),
            _ => g.y_face_area(f),
        }
    }

    /// The sources' measure on the material's edge: their length in the plane, their
    /// area per radian (`∫ r dr` on the floor, `r h` on a side) on an axisymmetric grid;
    /// a cut face counts its share of the face.
    pub(crate) fn source_length(&self) -> f64 {
        let mut len = 0.0;
        for (s, (_, v, _)) in self.sides().iter().enumerate() {
            for (f, b) in v.iter().enumerate() {
                if self.boundaries[*b as usize].kind.is_source() && self.region[self.side_cell(s, f)] == 0 {
                    len += self.edge_face_area(s, f);
                }
            }
        }
        for c in &self.cut {
            let own = self.boundaries[self.side_labels(c.side)[c.face] as usize].kind.is_source();
            len += (c.share - if own { 1.0 } else { 0.0 }) * self.edge_face_area(c.side.index(), c.face);
        }
        len
    }
}
