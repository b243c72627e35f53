//! General 2D Cartesian geometries: a material mask with named boundaries, and the
//! SFR pipeline (drift → spot equation → `u*` → convolution) on any stress field.
//!
//! A [`Domain`] is a [`Grid`] whose cells are labelled: `region[k] = 0` is material,
//! `region[k] = b + 1` is outside the material, beyond boundary `b` (a wall's solid, or
//! the void beyond a free surface). Every grid-edge face carries the index of the
//! boundary it belongs to (`left`, `right`, `bottom`, `top`). Each [`Boundary`] has a
//! name and a kind:
//!
//! | kind | spot equation | convolution (`u~` beyond it) |
//! |---|---|---|
//! | [`BoundaryKind::Wall`] | zero spot flux | the wall's rigid velocity (the "bath", theory §5) |
//! | [`BoundaryKind::SourceFlux`] | injected spot flux per unit length | void |
//! | [`BoundaryKind::SourceDensity`] | prescribed spot density | void |
//! | [`BoundaryKind::Absorbing`] | `rho = 0` (free surface, opening) | void |
//! | [`BoundaryKind::Outflow`] | spots leave by drift only | void |
//!
//! "Void" means the kernel is renormalised over the material and the wall baths (the
//! silo's rule for the orifice and the free surface). Walls may be anywhere: between
//! material and non-material cells (a staircase for inclined or curved walls) or on the
//! grid edge. Sources, free surfaces and outflows must lie on the grid edge (the grid is
//! chosen so); a non-wall region bordering the material inside the grid is refused.
//! Cells beyond the grid edge take the label of the edge face next to them (beyond a
//! corner: void if either side is void, else the wall of the side overshot more).
//!
//! Velocities are normalised so that the mean speed of `u*` out through the source
//! boundaries is 1 (for a silo or hopper: the mean exit speed at the orifice), which is
//! the free amplitude of the homogeneous spot equation (rate independence; the spot
//! equation is solved with the source values divided by the largest, so any finite
//! strength gives the same normalised fields). A flow needs a sink the spots reach, and
//! its spot balance is checked after the solve ([`crate::spot`]'s rules: otherwise
//! [`SfrError::Singular`]). Transients ([`run_transient`]) are solved normalised too and
//! reported raw; a raw value beyond the float range is refused naming the step. Wall-driven
//! flows without sources (Couette, plate dragging) use [`crate::annular`]-type grids
//! where the frame rule of theory §4 applies.
//!
//! Where `sigma F_net` vanishes the drift is undefined: `d = 0` there and the spot
//! equation is pure diffusion; the count is reported ([`DriftField::undefined`]).
//! Lengths are in grain diameters `d`, stresses in `f_g d`, body force in `f_g`.

use crate::cancel;
use crate::drift::{drift_field_masked, DriftField, GradientRule};
use crate::error::{finite, positive, Result, SfrError};
use crate::grid::Grid;
use crate::spot::{solve_spot_normalised, Boundaries, FluxScheme, SolverChoice, SpotProblem};
use crate::stress::{MohrCoulomb, StressField};
use crate::transient::{TimeScheme, Transient};
use crate::velocity::FaceVelocity;
use crate::velocity::{convolve_masked_window, DiscreteKernel, Kernel, Window};
use rayon::prelude::*;
use std::time::Instant;

pub use crate::boundary::{BoundaryKind, WallMotion};

/// A named boundary.
#[derive(Debug, Clone, PartialEq)]
pub struct Boundary {
    /// Name (unique within the domain), used in messages and results.
    pub name: String,
    /// Kind.
    pub kind: BoundaryKind,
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
}

/// Parameters of a flow prediction on a [`Domain`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FlowParams {
    /// Internal friction angle (degrees, in (0, 90)).
    pub phi_deg: f64,
    /// Spot size `L_s` (d, > 0; the cell must be at most `L_s / 2`).
    pub spot_size: f64,
    /// Body force (units of `f_g`; gravity is `(0, -1)`).
    pub body: (f64, f64),
    /// Face-flux scheme.
    pub scheme: FluxScheme,
    /// Linear solver.
    pub solver: SolverChoice,
    /// Convolution kernel (`None`: `u = u*`).
    pub kernel: Option<Kernel>,
    /// Differencing of `grad p` for the drift.
    pub gradient: GradientRule,
}

impl Default for FlowParams {
    fn default() -> Self {
        FlowParams {
            phi_deg: 30.0,
            spot_size: 3.0,
            body: (0.0, -1.0),
            scheme: FluxScheme::ScharfetterGummel,
            solver: SolverChoice::Auto,
            kernel: Some(Kernel::Disk),
            gradient: GradientRule::Limited,
        }
    }
}

impl FlowParams {
    fn validate(&self, g: &Grid) -> Result<MohrCoulomb> {
        let mat = MohrCoulomb::from_degrees(self.phi_deg)?;
        positive("spot_size", self.spot_size)?;
        finite("body force", self.body.0)?;
        finite("body force", self.body.1)?;
        if g.h > 0.5 * self.spot_size * (1.0 + 1e-12) {
            return Err(SfrError::invalid(
                "cell",
                crate::error::fmt_f64(g.h),
                format!("a cell size <= L_s/2 = {} d (the spot must span at least two cells)", 0.5 * self.spot_size),
            ));
        }
        Ok(mat)
    }
}

/// Wall-clock seconds of each stage.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct FlowTimings {
    /// Drift field.
    pub drift: f64,
    /// Assembly, factorisation/setup and solve of the spot equation.
    pub spot: f64,
    /// Face fluxes and `u*`.
    pub velocity: f64,
    /// Convolution of both components.
    pub convolution: f64,
}

/// A flow prediction on a domain.
#[derive(Debug, Clone)]
pub struct FlowSolution {
    /// Drift per cell (0 outside the material and where undefined).
    pub drift: DriftField,
    /// Spot density per cell (normalised with `u*`).
    pub rho: Vec<f64>,
    /// `u*` on the faces (normalised).
    pub faces: FaceVelocity,
    /// Cell-centred `u*`.
    pub u_star: (Vec<f64>, Vec<f64>),
    /// Convolved velocity per cell (`u*` without a kernel); 0 outside the material.
    pub u: (Vec<f64>, Vec<f64>),
    /// Relative residual of the linear solve.
    pub residual: f64,
    /// `"direct"` or `"multigrid"`.
    pub method: &'static str,
    /// Multigrid iterations (0 for direct).
    pub iterations: usize,
    /// Scale applied to the raw solution.
    pub scale: f64,
    /// Volume flux of `u*` out through each boundary (after scaling), per boundary.
    pub boundary_outflow: Vec<f64>,
    /// `true` when the fluidisation force vanishes on every material cell: the SFR
    /// velocity is then zero (theory §3), every field is 0 and `method` is `"none"`.
    pub zero_drift: bool,
    /// Stage timings.
    pub timings: FlowTimings,
}

/// A transient run from an empty domain.
#[derive(Debug, Clone, PartialEq)]
pub struct TransientRun {
    /// Times after each step (units of the spot step time `dt_s`).
    pub times: Vec<f64>,
    /// Spot number `sum rho h²` after each step.
    pub totals: Vec<f64>,
    /// Spots injected during each step.
    pub injected: Vec<f64>,
    /// Spots that left during each step.
    pub exited: Vec<f64>,
    /// Linear-solve residual of each step.
    pub residuals: Vec<f64>,
    /// Multigrid iterations of each step (0 for direct).
    pub iterations: Vec<usize>,
    /// `(step index, rho)` snapshots.
    pub snapshots: Vec<(usize, Vec<f64>)>,
    /// `"direct"`, `"multigrid"` or `"adi"`.
    pub method: &'static str,
    /// Seconds to prepare the stepper (assembly, factorisation or hierarchy).
    pub setup_seconds: f64,
    /// Seconds of each step.
    pub step_seconds: Vec<f64>,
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
        }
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
        if nb == 0 {
            return Err(SfrError::invalid("boundaries", "none", "at least one named boundary"));
        }
        for (a, b) in self.boundaries.iter().enumerate() {
            if b.name.is_empty() {
                return Err(SfrError::invalid("boundary name", "''", "a non-empty name"));
            }
            if self.boundaries[..a].iter().any(|c| c.name == b.name) {
                return Err(SfrError::invalid("boundary name", format!("'{}'", b.name), "unique names"));
            }
            b.kind.validate()?;
        }
        if self.region.len() != g.len() {
            return Err(SfrError::Shape(format!(
                "region has {} labels, the grid has {} cells",
                self.region.len(),
                g.len()
            )));
        }
        if let Some(r) = self.region.iter().find(|r| **r as usize > nb) {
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
        // non-wall regions must not border the material inside the grid
        let mut touching = vec![0usize; nb];
        for j in 0..g.ny {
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
        if !self.boundaries.iter().enumerate().any(|(b, bd)| bd.kind.is_source() && on_material[b] > 0) {
            return Err(SfrError::Singular("no spot source on the material's boundary (declare a source boundary on the grid edge): the only steady solution is rho = 0".into()));
        }
        Ok(())
    }

    /// The spot equation's boundary conditions (per grid-edge face) and mask.
    pub fn spot_conditions(&self) -> (Boundaries, Vec<bool>) {
        let conv = |v: &Vec<u32>| v.iter().map(|b| self.boundaries[*b as usize].kind.face_bc()).collect::<Vec<_>>();
        (
            Boundaries {
                left: conv(&self.left),
                right: conv(&self.right),
                bottom: conv(&self.bottom),
                top: conv(&self.top),
            },
            self.mask(),
        )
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

    /// Convolves the cell-centred `u*` (material cells) with the wall/void rule of the
    /// module docs; returns the convolved components per cell (0 outside the material).
    pub fn convolve(&self, u_star: (&[f64], &[f64]), kernel: Kernel, spot_size: f64) -> Result<(Vec<f64>, Vec<f64>)> {
        let g = &self.grid;
        g.check_field("u* x", u_star.0)?;
        g.check_field("u* y", u_star.1)?;
        let k = DiscreteKernel::new(kernel, spot_size, g.h)?;
        let m = k.m;
        let (nxe, nye) = (g.nx + 2 * m, g.ny + 2 * m);
        let mut chi = vec![0.0; nxe * nye];
        let mut ex = vec![0.0; nxe * nye];
        let mut ey = vec![0.0; nxe * nye];
        chi.par_chunks_mut(nxe).zip(ex.par_chunks_mut(nxe)).zip(ey.par_chunks_mut(nxe)).enumerate().for_each(
            |(je, ((crow, xrow), yrow))| {
                for ie in 0..nxe {
                    let (i, j) = (ie as isize - m as isize, je as isize - m as isize);
                    let label = self.extended_label(i, j);
                    if label == 0 {
                        let q = g.idx(i as usize, j as usize);
                        crow[ie] = 1.0;
                        xrow[ie] = u_star.0[q];
                        yrow[ie] = u_star.1[q];
                    } else if let Some((vx, vy)) = self.boundaries[(label - 1) as usize]
                        .kind
                        .bath_velocity(g.x0 + (i as f64 + 0.5) * g.h, g.y0 + (j as f64 + 0.5) * g.h)
                    {
                        crow[ie] = 1.0;
                        xrow[ie] = vx;
                        yrow[ie] = vy;
                    }
                }
            },
        );
        let mut r =
            convolve_masked_window(nxe, nye, &[&ex, &ey], &chi, &k, Window { i0: m, j0: m, nx: g.nx, ny: g.ny })?;
        let (mut uy, mut ux) = (r.pop().unwrap_or_default(), r.pop().unwrap_or_default());
        // 0 outside the material
        ux.par_iter_mut().zip(uy.par_iter_mut()).zip(self.region.par_iter()).for_each(|((x, y), reg)| {
            if *reg != 0 {
                (*x, *y) = (0.0, 0.0);
            }
        });
        Ok((ux, uy))
    }

    /// Volume flux of `u*` out of the material through each boundary (edge faces and
    /// mask faces), in the units of `faces`.
    pub fn boundary_outflow(&self, faces: &FaceVelocity) -> Vec<f64> {
        let g = &self.grid;
        let (nx, ny, h) = (g.nx, g.ny, g.h);
        let mut out = vec![0.0; self.boundaries.len()];
        for j in 0..ny {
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
        out
    }

    fn source_length(&self) -> f64 {
        let mut len = 0.0;
        for (s, (_, v, _)) in self.sides().iter().enumerate() {
            for (f, b) in v.iter().enumerate() {
                if self.boundaries[*b as usize].kind.is_source() && self.region[self.side_cell(s, f)] == 0 {
                    len += self.grid.h;
                }
            }
        }
        len
    }
}

/// The drift field of a stress field on a domain, with the stress field's shock cells
/// (if given) kept out of the `grad p` stencils
/// ([`crate::drift::gradient_excluding_shocks`]).
pub fn domain_drift(
    domain: &Domain,
    stress: &StressField,
    params: &FlowParams,
    shocks: Option<&[bool]>,
) -> Result<DriftField> {
    domain.validate()?;
    let mat = params.validate(&domain.grid)?;
    let mask = domain.mask();
    domain.grid.check_field("p", &stress.p)?;
    if let Some(k) = (0..mask.len()).find(|&k| mask[k] && !(stress.p[k] >= 0.0)) {
        return Err(SfrError::invalid(
            "p",
            format!("{} at material cell {k}", crate::error::fmt_f64(stress.p[k])),
            "a mean stress >= 0 on every material cell (compression positive; no tension)",
        ));
    }
    drift_field_masked(&domain.grid, &mat, stress, params.body, Some(&mask), params.gradient, shocks)
}

/// Runs the SFR on a domain with a given stress field (`p`, `psi` per cell; values
/// outside the material are ignored but must be finite). `shocks` flags the jump cells
/// of a stress field with discontinuities (e.g. [`crate::stress::marching::MarchSolution::to_grid`]'s
/// indicator above [`crate::stress::marching::SHOCK_THRESHOLD`]), which the drift's `grad p` does
/// not difference across; `None` for smooth fields.
pub fn solve_flow(
    domain: &Domain,
    stress: &StressField,
    params: &FlowParams,
    shocks: Option<&[bool]>,
) -> Result<FlowSolution> {
    let mut t = FlowTimings::default();
    let t0 = Instant::now();
    let drift = domain_drift(domain, stress, params, shocks)?;
    t.drift = t0.elapsed().as_secs_f64();
    let g = &domain.grid;
    let (bcs, mask) = domain.spot_conditions();
    if drift.undefined == mask.iter().filter(|m| **m).count() {
        // F_net = 0 on the whole material (e.g. no body force, uniform p): u = 0 (theory §3)
        let z = vec![0.0; g.len()];
        return Ok(FlowSolution {
            drift,
            rho: z.clone(),
            faces: FaceVelocity { ux: vec![0.0; g.ny * (g.nx + 1)], uy: vec![0.0; (g.ny + 1) * g.nx] },
            u_star: (z.clone(), z.clone()),
            u: (z.clone(), z),
            residual: 0.0,
            method: "none",
            iterations: 0,
            scale: 0.0,
            boundary_outflow: vec![0.0; domain.boundaries.len()],
            zero_drift: true,
            timings: t,
        });
    }
    let prob = SpotProblem {
        grid: g,
        dx: &drift.dx,
        dy: &drift.dy,
        spot_size: params.spot_size,
        bcs: &bcs,
        scheme: params.scheme,
        mask: Some(&mask),
    };
    let t1 = Instant::now();
    // solved with the source values divided by `strength` (rate independence, see
    // crate::spot): the normalised fields are the same for every strength
    let (solved, strength) = solve_spot_normalised(&prob, params.solver)?;
    t.spot = t1.elapsed().as_secs_f64();
    cancel::check()?;
    let t2 = Instant::now();
    // the fluxes of the problem as solved (source values divided by `strength`)
    let scaled = prob.scaled_boundaries(strength);
    let fl = SpotProblem { bcs: &scaled, ..prob }.fluxes(&solved.rho)?;
    let mut faces = FaceVelocity::from_fluxes(&fl, params.spot_size);
    let raw = domain.boundary_outflow(&faces);
    let raw_out: f64 = raw.iter().zip(&domain.boundaries).filter(|(_, b)| b.kind.is_source()).map(|(v, _)| *v).sum();
    if !(raw_out > 0.0) || !raw_out.is_finite() {
        return Err(SfrError::Solver(format!(
            "no outflow through the sources (raw outflow {raw_out:e}): the flow has no amplitude"
        )));
    }
    let scale_normalised = domain.source_length() / raw_out;
    let scale = crate::presets::reported_scale(scale_normalised, strength, "source strength")?;
    faces.scale(scale_normalised);
    let mut rho = solved.rho;
    rho.iter_mut().for_each(|r| *r *= scale_normalised);
    let mut u_star = faces.cell_centred(g);
    for (k, on) in mask.iter().enumerate() {
        if !on {
            u_star.0[k] = 0.0;
            u_star.1[k] = 0.0;
        }
    }
    let boundary_outflow = raw.iter().map(|v| v * scale_normalised).collect();
    t.velocity = t2.elapsed().as_secs_f64();
    let t3 = Instant::now();
    let u = match params.kernel {
        Some(kernel) => domain.convolve((&u_star.0, &u_star.1), kernel, params.spot_size)?,
        None => u_star.clone(),
    };
    t.convolution = t3.elapsed().as_secs_f64();
    Ok(FlowSolution {
        drift,
        rho,
        faces,
        u_star,
        u,
        residual: solved.residual,
        method: solved.method,
        iterations: solved.iterations,
        scale,
        boundary_outflow,
        zero_drift: false,
        timings: t,
    })
}

/// The transient spot equation on a domain from `rho = 0` (the orifice opens at
/// `t = 0`): `steps` steps of `dt` (units of the spot step time) of `time_scheme`, with a
/// snapshot of `rho` every `every` steps (and after the last). Spot densities are raw
/// (the source strengths of the boundaries, no normalisation). `shocks` as in
/// [`solve_flow`].
#[allow(clippy::too_many_arguments)]
pub fn run_transient(
    domain: &Domain,
    stress: &StressField,
    params: &FlowParams,
    dt: f64,
    steps: usize,
    every: usize,
    shocks: Option<&[bool]>,
    time_scheme: TimeScheme,
) -> Result<TransientRun> {
    positive("dt", dt)?;
    if steps == 0 || steps > 1_000_000 {
        return Err(SfrError::invalid("steps", steps, "an integer in [1, 1000000]"));
    }
    if every == 0 {
        return Err(SfrError::invalid("every", every, "an integer >= 1"));
    }
    let drift = domain_drift(domain, stress, params, shocks)?;
    let g = &domain.grid;
    let (bcs, mask) = domain.spot_conditions();
    let prob = SpotProblem {
        grid: g,
        dx: &drift.dx,
        dy: &drift.dy,
        spot_size: params.spot_size,
        bcs: &bcs,
        scheme: params.scheme,
        mask: Some(&mask),
    };
    // solved with the source values divided by the largest (the equation is linear):
    // the steps see O(1) densities for any finite strength, and the reported raw numbers
    // are the normalised ones times `strength` (an overflow of those is an error)
    prob.validate()?;
    let strength = prob.source_strength();
    let scaled;
    let prob = if strength > 0.0 && strength != 1.0 {
        scaled = prob.scaled_boundaries(strength);
        SpotProblem { bcs: &scaled, ..prob }
    } else {
        prob
    };
    let raw = |v: f64, what: &str, s: usize| -> Result<f64> {
        let r = if strength > 0.0 && strength != 1.0 { v * strength } else { v };
        if r.is_finite() {
            return Ok(r);
        }
        Err(if v.is_finite() {
            SfrError::invalid(
                "source strength",
                crate::error::fmt_f64(strength),
                format!(
                    "a strength below {:e}: at time step {s} the raw {what} (strength x {v:e}) overflows the float range",
                    f64::MAX / v.abs().max(1.0)
                ),
            )
        } else {
            SfrError::Solver(format!("non-finite {what} at time step {s}"))
        })
    };
    let t0 = std::time::Instant::now();
    let mut tr = Transient::new(prob, dt, params.solver, time_scheme)?;
    let setup_seconds = t0.elapsed().as_secs_f64();
    cancel::progress_start(steps as u64);
    let mut run = TransientRun {
        times: Vec::with_capacity(steps),
        totals: Vec::with_capacity(steps),
        injected: Vec::with_capacity(steps),
        exited: Vec::with_capacity(steps),
        residuals: Vec::with_capacity(steps),
        iterations: Vec::with_capacity(steps),
        snapshots: Vec::new(),
        method: tr.method(),
        setup_seconds,
        step_seconds: Vec::with_capacity(steps),
    };
    for s in 1..=steps {
        let t = std::time::Instant::now();
        let rep = tr.step()?;
        run.step_seconds.push(t.elapsed().as_secs_f64());
        cancel::progress_add(1);
        if !rep.residual.is_finite() {
            return Err(SfrError::Solver(format!("non-finite residual at time step {s}")));
        }
        run.times.push(tr.time);
        run.totals.push(raw(rep.total, "spot number", s)?);
        run.injected.push(raw(rep.injected, "injected spot number", s)?);
        run.exited.push(raw(rep.exited, "exited spot number", s)?);
        run.residuals.push(rep.residual);
        run.iterations.push(rep.iterations);
        if s % every == 0 || s == steps {
            let mut snap = tr.rho.clone();
            if strength > 0.0 && strength != 1.0 {
                snap.par_iter_mut().for_each(|r| *r *= strength);
                if let Some(k) = snap.iter().position(|r| !r.is_finite()) {
                    raw(tr.rho[k], "spot density", s)?;
                }
            }
            run.snapshots.push((s, snap));
        }
    }
    Ok(run)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::presets::{solve_silo, SiloParams};
    use crate::spot::solve_spot;
    use crate::stress::active_silo;

    fn b(name: &str, kind: BoundaryKind) -> Boundary {
        Boundary { name: name.into(), kind }
    }

    /// The wide silo of `SiloParams` as a labelled domain.
    fn silo_domain(p: &SiloParams) -> Domain {
        p.domain().unwrap()
    }

    #[test]
    fn wide_silo_through_the_general_pipeline_equals_the_silo() {
        let p = SiloParams { width: 40.0, height: 30.0, cell: 0.5, ..Default::default() };
        let s = solve_silo(&p).unwrap();
        let d = silo_domain(&p);
        let mat = MohrCoulomb::from_degrees(p.phi_deg).unwrap();
        let st = active_silo(&d.grid, &mat, p.height).unwrap();
        let fp = FlowParams {
            phi_deg: p.phi_deg,
            spot_size: p.spot_size,
            gradient: GradientRule::Central,
            solver: SolverChoice::Direct,
            ..Default::default()
        };
        let f = solve_flow(&d, &st, &fp, None).unwrap();
        let umax = s.u.1.iter().fold(0.0f64, |a, v| a.max(v.abs()));
        let mut worst = 0.0f64;
        for k in 0..d.grid.len() {
            worst = worst.max((f.u.0[k] - s.u.0[k]).abs()).max((f.u.1[k] - s.u.1[k]).abs());
            worst = worst.max((f.u_star.1[k] - s.u_star.1[k]).abs());
        }
        eprintln!("wide silo: general pipeline vs silo, max |du| / max|u| = {:e}", worst / umax);
        assert!(worst < 1e-12 * umax.max(1.0), "{worst:e}");
        // limited gradient: the active state's p is linear, so the drift is the same
        let fl = solve_flow(&d, &st, &FlowParams { gradient: GradientRule::Limited, ..fp }, None).unwrap();
        assert!(fl.drift.dy.iter().all(|v| (v - 1.0).abs() < 1e-13));
        // outflow through the orifice = its length (mean exit speed 1); walls carry none
        let o = &f.boundary_outflow;
        assert!((o[4] - p.orifice).abs() < 1e-10 * p.orifice, "{o:?}");
        assert!(o[0].abs() < 1e-12 && o[1].abs() < 1e-12 && o[2].abs() < 1e-12);
        assert!((o[3] + p.orifice).abs() < 1e-9, "{o:?}");
    }

    #[test]
    fn invalid_domains_are_named_errors() {
        let p = SiloParams { width: 20.0, height: 10.0, cell: 0.5, ..Default::default() };
        let good = silo_domain(&p);
        good.validate().unwrap();
        let name_of = |d: &Domain| match d.validate() {
            Err(SfrError::InvalidParameter { name, value, .. }) => format!("{name}: {value}"),
            Err(e) => format!("{e}"),
            Ok(()) => "ok".into(),
        };
        // no source
        let mut d = good.clone();
        d.bottom.iter_mut().for_each(|l| *l = 2);
        assert!(name_of(&d).contains("'orifice' has no face on the material"), "{}", name_of(&d));
        d.boundaries.pop();
        assert!(name_of(&d).contains("no spot source"), "{}", name_of(&d));
        // source painted on a wall's solid
        let mut d = good.clone();
        let g = d.grid;
        for i in 0..g.nx {
            if d.bottom[i] == 4 {
                d.region[g.idx(i, 0)] = 3; // floor solid
            }
        }
        assert!(name_of(&d).starts_with("source"), "{}", name_of(&d));
        // disconnected material (a wall across the silo): caught by the spot problem
        let mut d = good.clone();
        for i in 0..g.nx {
            d.region[g.idx(i, 8)] = 1;
        }
        d.validate().unwrap();
        let st = StressField { p: vec![1.0; g.len()], psi: vec![1.0; g.len()] };
        match solve_flow(&d, &st, &FlowParams::default(), None) {
            Err(SfrError::InvalidParameter { name: "mask", value, .. }) => {
                assert!(value.contains("disconnected"), "{value}")
            }
            other => panic!("{other:?}"),
        }
        // a free surface inside the grid
        let mut d = good.clone();
        for i in 0..g.nx {
            d.region[g.idx(i, g.ny - 1)] = 4;
        }
        assert!(name_of(&d).contains("borders the material"), "{}", name_of(&d));
        // bad labels and shapes
        let mut d = good.clone();
        d.region[0] = 9;
        assert!(name_of(&d).starts_with("region"));
        let mut d = good.clone();
        d.top.pop();
        assert!(name_of(&d).contains("top edge"));
        let mut d = good.clone();
        d.boundaries[1].name = "left wall".into();
        assert!(name_of(&d).starts_with("boundary name"));
        // coarse grid
        let coarse = FlowParams { spot_size: 0.8, ..Default::default() };
        match coarse.validate(&g) {
            Err(SfrError::InvalidParameter { name: "cell", .. }) => {}
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn no_fluidisation_force_means_no_flow_and_tension_is_refused() {
        let p = SiloParams { width: 10.0, height: 10.0, cell: 0.5, ..Default::default() };
        let d = silo_domain(&p);
        let n = d.grid.len();
        let st = StressField { p: vec![1.0; n], psi: vec![1.0; n] };
        let f = solve_flow(&d, &st, &FlowParams { body: (0.0, 0.0), ..Default::default() }, None).unwrap();
        assert!(f.zero_drift && f.method == "none" && f.drift.undefined == n);
        assert!(f.u.1.iter().chain(&f.u_star.1).chain(&f.rho).all(|v| *v == 0.0));
        let neg = StressField { p: vec![-1.0; n], psi: vec![1.0; n] };
        match solve_flow(&d, &neg, &FlowParams::default(), None) {
            Err(SfrError::InvalidParameter { name: "p", .. }) => {}
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn moving_wall_bath_enters_the_convolution() {
        // u* = 0 in the material next to a wall translating at (0, 1): the convolved u_y
        // in the first cells equals the kernel weight beyond the wall, and a rigid
        // rotation of material and every wall bath is returned unchanged.
        let g = Grid::new(40, 40, 0.25, -5.0, -5.0).unwrap();
        let d = Domain::rectangle(
            g,
            b("belt", BoundaryKind::Wall(WallMotion::Translating { vx: 0.0, vy: 1.0 })),
            b("right", BoundaryKind::Wall(WallMotion::Fixed)),
            b("bottom", BoundaryKind::SourceFlux(1.0)),
            b("top", BoundaryKind::Absorbing),
        );
        let z = vec![0.0; g.len()];
        let (_, uy) = d.convolve((&z, &z), Kernel::Disk, 3.0).unwrap();
        let mid = g.idx(0, 20);
        assert!(uy[mid] > 0.2 && uy[mid] < 0.6, "{}", uy[mid]);
        assert!(uy[g.idx(20, 20)].abs() < 1e-12);
        let rot = WallMotion::Rotating { omega: 0.7, cx: 0.3, cy: -0.2 };
        let mut all = d.clone();
        for bd in all.boundaries.iter_mut() {
            bd.kind = BoundaryKind::Wall(rot);
        }
        let fx: Vec<f64> = (0..g.len()).map(|k| rot.velocity(g.xc(k % 40), g.yc(k / 40)).0).collect();
        let fy: Vec<f64> = (0..g.len()).map(|k| rot.velocity(g.xc(k % 40), g.yc(k / 40)).1).collect();
        let (cx, cy) = all.convolve((&fx, &fy), Kernel::Gaussian, 3.0).unwrap();
        for k in 0..g.len() {
            assert!((cx[k] - fx[k]).abs() < 1e-10 && (cy[k] - fy[k]).abs() < 1e-10);
        }
    }

    /// Issue 15 items 5 and 6: with a density source the inflow is counted as injected
    /// (the balance is round-off relative to it), and the run is scaled internally: any
    /// finite strength gives raw numbers proportional to it, never NaN; a raw number
    /// beyond the float range is refused naming the step.
    #[test]
    fn transient_density_source_balance_and_extreme_strengths() {
        let p = SiloParams { width: 16.0, height: 16.0, cell: 0.5, ..Default::default() };
        let mat = MohrCoulomb::from_degrees(30.0).unwrap();
        let fp = FlowParams { solver: SolverChoice::Direct, ..Default::default() };
        for scheme in [TimeScheme::ImplicitEuler, TimeScheme::PeacemanRachford] {
            let mut reference: Option<Vec<f64>> = None;
            for (q, density) in [(1.0, true), (1e-310, true), (1e200, true), (1e300, true), (1e200, false)] {
                let mut d = silo_domain(&p);
                d.boundaries[4].kind =
                    if density { BoundaryKind::SourceDensity(q) } else { BoundaryKind::SourceFlux(q) };
                let st = active_silo(&d.grid, &mat, p.height).unwrap();
                let run = run_transient(&d, &st, &fp, 0.5, 20, 20, None, scheme).unwrap();
                let mut worst = 0.0f64;
                let mut prev = 0.0;
                for s in 0..run.times.len() {
                    assert!(run.injected[s] > 0.0 && run.residuals[s].is_finite(), "{scheme:?} {q:e}");
                    let bal = (run.totals[s] - prev) - (run.injected[s] - run.exited[s]);
                    worst = worst.max(bal.abs() / run.injected[s]);
                    prev = run.totals[s];
                }
                eprintln!("transient {scheme:?} density={density} q = {q:e}: balance {worst:e}");
                if q >= 1e-300 {
                    assert!(worst < 1e-11, "{scheme:?} {q:e}: {worst:e}");
                }
                if density {
                    let snap: Vec<f64> = run.snapshots[0].1.iter().map(|r| r / q).collect();
                    match &reference {
                        None => reference = Some(snap),
                        Some(r) if q >= 1e-300 => {
                            assert!(r.iter().zip(&snap).all(|(a, b)| (a - b).abs() <= 1e-13 * a.abs()), "{q:e}")
                        }
                        Some(_) => {}
                    }
                }
            }
            let mut d = silo_domain(&p);
            d.boundaries[4].kind = BoundaryKind::SourceFlux(f64::MAX);
            let st = active_silo(&d.grid, &mat, p.height).unwrap();
            match run_transient(&d, &st, &fp, 0.5, 20, 20, None, scheme) {
                Err(e @ SfrError::InvalidParameter { name: "source strength", .. }) => {
                    assert!(e.to_string().contains("time step"), "{e}")
                }
                other => panic!("{other:?}"),
            }
        }
    }

    /// Issue 15 item 1 through the general pipeline: a density source on the floor and
    /// walls elsewhere (the issue's reproducer: it returned with scale 3e9) is refused.
    #[test]
    fn density_source_without_sink_is_refused() {
        let g = Grid::new(40, 40, 0.5, 0.0, 0.0).unwrap();
        let w = || b("wall", BoundaryKind::Wall(WallMotion::Fixed));
        let mut d = Domain::rectangle(
            g,
            w(),
            b("r", BoundaryKind::Wall(WallMotion::Fixed)),
            b("src", BoundaryKind::SourceDensity(1.0)),
            b("t", BoundaryKind::Wall(WallMotion::Fixed)),
        );
        let st = StressField {
            p: (0..g.len()).map(|k| (20.0 - g.yc(k / 40)) / 1.5).collect(),
            psi: vec![std::f64::consts::FRAC_PI_2; g.len()],
        };
        match solve_flow(&d, &st, &FlowParams::default(), None) {
            Err(SfrError::Singular(m)) => assert!(m.contains("no net spot flux through the sources"), "{m}"),
            other => panic!("{other:?}"),
        }
        let dr = domain_drift(&d, &st, &FlowParams::default(), None).unwrap();
        assert!(dr.dy[0] == 1.0 && dr.dx[0] > 0.0 && dr.dx[0] < 1e-16, "{} {}", dr.dx[0], dr.dy[0]);
        // an outflow on the left, where the drift (4e-17, 1) never points
        // out: refused before the solve; on the right, where it points out at round-off
        // level: refused by the balance check after the solve
        for side in [0, 1] {
            let mut o = d.clone();
            o.boundaries[side].kind = BoundaryKind::Outflow;
            match solve_flow(&o, &st, &FlowParams::default(), None) {
                Err(SfrError::Singular(m)) | Err(SfrError::Solver(m)) => {
                    eprintln!("outflow on side {side}: {m}");
                    assert!(m.contains("no sink is reached") || m.contains("sink"), "{m}")
                }
                other => panic!("{other:?}"),
            }
        }
        // an absorbing top: a valid flow whose boundary outflows sum to zero
        d.boundaries[3].kind = BoundaryKind::Absorbing;
        let f = solve_flow(&d, &st, &FlowParams::default(), None).unwrap();
        let net: f64 = f.boundary_outflow.iter().sum();
        assert!(net.abs() < 1e-10 * f.boundary_outflow[2].abs(), "{:?}", f.boundary_outflow);
    }

    #[test]
    fn transient_from_empty_converges_and_balances() {
        let p = SiloParams { width: 20.0, height: 20.0, cell: 0.5, ..Default::default() };
        let d = silo_domain(&p);
        let mat = MohrCoulomb::from_degrees(30.0).unwrap();
        let st = active_silo(&d.grid, &mat, p.height).unwrap();
        let fp = FlowParams { solver: SolverChoice::Direct, ..Default::default() };
        let (bcs, mask) = d.spot_conditions();
        let dr = domain_drift(&d, &st, &fp, None).unwrap();
        let prob = SpotProblem {
            grid: &d.grid,
            dx: &dr.dx,
            dy: &dr.dy,
            spot_size: 3.0,
            bcs: &bcs,
            scheme: fp.scheme,
            mask: Some(&mask),
        };
        let steady = solve_spot(&prob, SolverChoice::Direct).unwrap().rho;
        for scheme in [TimeScheme::ImplicitEuler, TimeScheme::PeacemanRachford] {
            let run = run_transient(&d, &st, &fp, 1.0, 80, 20, None, scheme).unwrap();
            let mut worst = 0.0f64;
            let mut prev = 0.0;
            for s in 0..run.times.len() {
                let bal = (run.totals[s] - prev) - (run.injected[s] - run.exited[s]);
                worst = worst.max(bal.abs() / run.injected[s]);
                prev = run.totals[s];
            }
            let last = &run.snapshots.last().unwrap().1;
            let m = steady.iter().fold(0.0f64, |a, v| a.max(*v));
            let err = last.iter().zip(&steady).fold(0.0f64, |a, (x, y)| a.max((x - y).abs())) / m;
            eprintln!(
                "transient (domain, {scheme:?}): spot balance {worst:e}, distance to steady after t = 80: {err:e}"
            );
            assert!(worst < 1e-11 && err < 1e-6, "{worst:e} {err:e}");
            assert_eq!(run.snapshots.len(), 4);
        }
    }
}
