//! The wide flat-bottom silo with smooth walls (paper §IV.A): the first preset that
//! runs the whole pipeline stress → drift → spot equation → `u*` → convolution.
//!
//! Geometry: `x ∈ [-W/2, W/2]`, `y ∈ [0, H]` (height above the floor, in d), orifice
//! `|x| < w_o/2` in the floor. Stress: the active state. Drift: computed from the
//! gridded stress by the general formula (it comes out `(0, 1)`).
//!
//! Boundary rules of the spot equation:
//! - side walls and the floor outside the orifice: zero spot flux (walls);
//! - orifice: a uniform injected spot flux (default; the rule under which the
//!   point-source solution is `v = L_s Q G`, theory §6) or a prescribed density `rho = 1`;
//!   bottom faces cut by the orifice edge receive the flux in proportion to overlap;
//! - top free surface: absorbing (`rho = 0` on the surface: spots leave; default) or
//!   outflow (spots leave by drift only).
//!
//! Convolution rule (see [`crate::velocity`]): beyond the side walls and the floor
//! `u~ = 0` (the walls are at rest), below the orifice and above the free surface is
//! void: the kernel is renormalised over material and walls.
//!
//! Normalisation (rate independence): the equation is homogeneous, so `rho` and `u*`
//! are scaled so that the mean downward speed of `u*` across the orifice is 1, i.e. the
//! outflow rate (per unit thickness) equals `w_o`. Velocities are then in units of the
//! mean orifice exit speed, and the spot density in units that make this so. The solve
//! divides the source strength out ([`crate::spot::solve_spot_normalised`]), so this holds
//! for any finite strength; only the reported `scale` (`~1/(L_s strength)`) can leave the
//! float range (strength below ~2e-309), and is then refused.

use crate::domain::{Boundary, BoundaryKind, Domain, WallMotion};
use crate::drift::{drift_field, DriftField};
use crate::error::{finite, positive, Result, SfrError};
use crate::mesh::Grid;
use crate::spot::{solve_spot_normalised, Boundaries, FaceBc, FluxScheme, SolverChoice, SparseSystem, SpotProblem};
use crate::stress::{active_silo, MohrCoulomb, StressField};
use crate::velocity::FaceVelocity;
use crate::velocity::{convolve_masked_window, DiscreteKernel, Kernel, Window};
use rayon::prelude::*;
use std::time::Instant;

/// Parameters of the silo preset (lengths in d, angles in degrees).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SiloParams {
    /// Internal friction angle (°), in (0, 90).
    pub phi_deg: f64,
    /// Spot size `L_s` (d), > 0.
    pub spot_size: f64,
    /// Silo width `W` (d), a multiple of `cell`.
    pub width: f64,
    /// Fill height `H` (d), a multiple of `cell`.
    pub height: f64,
    /// Orifice width `w_o` (d), in `[2 cell, W]`.
    pub orifice: f64,
    /// Cell size `h` (d), in `(0, L_s/2]`.
    pub cell: f64,
    /// Influence function.
    pub kernel: Kernel,
    /// Face-flux scheme.
    pub scheme: FluxScheme,
    /// The free surface on top: [`BoundaryKind::Absorbing`] (`rho = 0` on the surface)
    /// or [`BoundaryKind::Outflow`] (zero diffusive flux: spots leave by drift only).
    pub top: BoundaryKind,
    /// The orifice: [`BoundaryKind::SourceFlux`] (a uniform injected spot flux per unit
    /// length) or [`BoundaryKind::SourceDensity`] (a prescribed density), of positive
    /// strength. The equation is linear and homogeneous, so the raw solution scales with
    /// the strength and the normalised fields do not depend on it.
    pub source: BoundaryKind,
    /// Linear solver of the spot equation.
    pub solver: SolverChoice,
}

impl Default for SiloParams {
    fn default() -> Self {
        SiloParams {
            phi_deg: 30.0,
            spot_size: 3.0,
            width: 100.0,
            height: 100.0,
            orifice: 4.0,
            cell: 0.5,
            kernel: Kernel::Disk,
            scheme: FluxScheme::ScharfetterGummel,
            top: BoundaryKind::Absorbing,
            source: BoundaryKind::SourceFlux(1.0),
            solver: SolverChoice::Auto,
        }
    }
}

fn cells_along(name: &'static str, length: f64, h: f64) -> Result<usize> {
    positive(name, length)?;
    let n = length / h;
    let r = n.round();
    if (n - r).abs() > 1e-6 * n.max(1.0) || r < 2.0 {
        return Err(SfrError::invalid(name, length, format!("a multiple of cell = {h} of at least 2 cells")));
    }
    if r > crate::mesh::MAX_CELLS as f64 {
        return Err(SfrError::invalid(name, length, "fewer cells than the grid limit"));
    }
    Ok(r as usize)
}

impl SiloParams {
    /// Validates every parameter and builds the grid.
    pub fn grid(&self) -> Result<Grid> {
        MohrCoulomb::from_degrees(self.phi_deg)?;
        positive("spot_size", self.spot_size)?;
        positive("cell", self.cell)?;
        if self.cell > 0.5 * self.spot_size {
            return Err(SfrError::invalid(
                "cell",
                self.cell,
                format!("(0, spot_size/2] = (0, {}] to resolve the spot size", 0.5 * self.spot_size),
            ));
        }
        let nx = cells_along("width", self.width, self.cell)?;
        let ny = cells_along("height", self.height, self.cell)?;
        match self.source {
            BoundaryKind::SourceFlux(q) | BoundaryKind::SourceDensity(q) => positive("source_strength", q)?,
            other => return Err(SfrError::invalid("source", other.describe(), "'flux' or 'density'")),
        };
        if !matches!(self.top, BoundaryKind::Absorbing | BoundaryKind::Outflow) {
            return Err(SfrError::invalid("top", self.top.describe(), "'absorbing' or 'outflow'"));
        }
        finite("orifice", self.orifice)?;
        if self.orifice < 2.0 * self.cell || self.orifice > self.width {
            return Err(SfrError::invalid(
                "orifice",
                self.orifice,
                format!("[2 cell, width] = [{}, {}]", 2.0 * self.cell, self.width),
            ));
        }
        let direct = match self.solver {
            SolverChoice::Direct => true,
            SolverChoice::Multigrid => false,
            SolverChoice::Auto => {
                crate::spot::multigrid::plan_levels(nx, ny, crate::spot::multigrid::COARSEST_MAX).is_none()
            }
        };
        if direct && nx.saturating_mul(ny) > crate::spot::DIRECT_MAX_CELLS {
            let n = nx.saturating_mul(ny);
            return Err(SfrError::invalid(
                "cell",
                self.cell,
                format!(
                    "a grid of at most {} cells for the direct solver; width/cell x height/cell = {nx} x {ny} = {n} cells would need about {:.1} GB",
                    crate::spot::DIRECT_MAX_CELLS,
                    crate::spot::direct_memory_estimate(n) / 1e9
                ),
            ));
        }
        Grid::new(nx, ny, self.cell, -0.5 * self.width, 0.0)
    }

    /// Overlap of bottom face `i` with the orifice, as a fraction of the face.
    fn orifice_fraction(&self, g: &Grid, i: usize) -> f64 {
        let a = g.x0 + i as f64 * g.h;
        let b = a + g.h;
        let (lo, hi) = (-0.5 * self.orifice, 0.5 * self.orifice);
        ((b.min(hi) - a.max(lo)).max(0.0)) / g.h
    }

    /// Whether `x` (d) lies in the orifice, `|x| < w_o/2`: the one definition of the
    /// orifice for the convolution's void and the labelled [`SiloParams::domain`].
    #[inline]
    pub fn in_orifice(&self, x: f64) -> bool {
        x.abs() < 0.5 * self.orifice
    }

    /// The silo's convolution mask `chi` on the grid `g` padded by `m` cells on every
    /// side (row-major, `(ny + 2m) x (nx + 2m)`): 1 on the material and beyond the side
    /// walls and the floor (walls at rest), 0 (void) below the orifice and above the free
    /// surface. The one silo void mask: [`convolve_silo`] and the Monte Carlo
    /// [`crate::montecarlo::SpotDomain::silo`] both use it.
    pub fn void_mask(&self, g: &Grid, m: usize) -> Vec<f64> {
        let (nxe, nye) = (g.nx + 2 * m, g.ny + 2 * m);
        let mut chi = vec![0.0; nxe * nye];
        chi.par_chunks_mut(nxe).enumerate().for_each(|(je, row)| {
            if je >= m + g.ny {
                return; // above the free surface: void
            }
            for (ie, c) in row.iter_mut().enumerate() {
                let inside_x = ie >= m && ie < m + g.nx;
                let below_orifice = je < m && inside_x && self.in_orifice(g.x0 + (ie as f64 - m as f64 + 0.5) * g.h);
                if !below_orifice {
                    *c = 1.0;
                }
            }
        });
        chi
    }

    /// The silo as a labelled [`Domain`]: walls `left wall`, `right wall`, `floor` at
    /// rest, `free surface` ([`SiloParams::top`]) on top, and the `orifice`
    /// ([`SiloParams::source`]) on the bottom faces whose centre is in the orifice
    /// (the preset injects by overlap instead: identical when the orifice edges fall on
    /// faces).
    pub fn domain(&self) -> Result<Domain> {
        let g = self.grid()?;
        let named = |name: &str, kind| Boundary { name: name.into(), kind };
        let mut d = Domain::rectangle(
            g,
            named("left wall", BoundaryKind::Wall(WallMotion::Fixed)),
            named("right wall", BoundaryKind::Wall(WallMotion::Fixed)),
            named("floor", BoundaryKind::Wall(WallMotion::Fixed)),
            named("free surface", self.top),
        );
        d.boundaries.push(named("orifice", self.source));
        for i in 0..g.nx {
            if self.in_orifice(g.xc(i)) {
                d.bottom[i] = 4;
            }
        }
        Ok(d)
    }

    /// The boundary conditions of the spot equation.
    pub fn boundaries(&self, g: &Grid) -> Boundaries {
        let mut b = Boundaries::uniform(g, FaceBc::Wall);
        for i in 0..g.nx {
            let f = self.orifice_fraction(g, i);
            b.bottom[i] = match self.source {
                BoundaryKind::SourceFlux(q) if f > 0.0 => FaceBc::Flux(f * q),
                BoundaryKind::SourceDensity(r) if f >= 0.5 => FaceBc::Dirichlet(r),
                _ => FaceBc::Wall,
            };
            b.top[i] = self.top.face_bc();
        }
        b
    }
}

/// Wall-clock seconds of each stage.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Timings {
    /// Stress field.
    pub stress: f64,
    /// Drift field.
    pub drift: f64,
    /// Matrix assembly.
    pub assembly: f64,
    /// Sparse LU factorisation, or multigrid hierarchy setup.
    pub factor: f64,
    /// Triangular solves, or multigrid iterations.
    pub solve: f64,
    /// Face fluxes and `u*`.
    pub velocity: f64,
    /// Convolution of both components.
    pub convolution: f64,
}

/// Everything the silo prediction computes.
#[derive(Debug, Clone)]
pub struct SiloSolution {
    /// The grid.
    pub grid: Grid,
    /// `(p, psi)` per cell.
    pub stress: StressField,
    /// Drift direction per cell.
    pub drift: DriftField,
    /// Spot density per cell (normalised as described in the module docs).
    pub rho: Vec<f64>,
    /// `u*` on the faces (normalised).
    pub faces: FaceVelocity,
    /// Cell-centred `u*` components.
    pub u_star: (Vec<f64>, Vec<f64>),
    /// Convolved velocity components per cell.
    pub u: (Vec<f64>, Vec<f64>),
    /// Relative residual of the linear solve.
    pub residual: f64,
    /// Solver used: `"direct"` or `"multigrid"`.
    pub method: &'static str,
    /// Multigrid iterations (0 for the direct solver).
    pub iterations: usize,
    /// Scale applied to the raw solution (raw outflow = `orifice / scale`).
    pub scale: f64,
    /// Stage timings.
    pub timings: Timings,
}

/// Grid, stress, drift and boundary conditions of a silo (no matrix).
pub fn silo_problem(p: &SiloParams) -> Result<(Grid, StressField, DriftField, Boundaries)> {
    let g = p.grid()?;
    let mat = MohrCoulomb::from_degrees(p.phi_deg)?;
    let stress = active_silo(&g, &mat, p.height)?;
    let drift = drift_field(&g, &mat, &stress, (0.0, -1.0))?;
    let bcs = p.boundaries(&g);
    Ok((g, stress, drift, bcs))
}

/// Stress, drift and the spot-equation system of a silo, without solving it.
pub fn silo_system(p: &SiloParams) -> Result<(Grid, StressField, DriftField, Boundaries, SparseSystem)> {
    let g = p.grid()?;
    let mat = MohrCoulomb::from_degrees(p.phi_deg)?;
    let stress = active_silo(&g, &mat, p.height)?;
    let drift = drift_field(&g, &mat, &stress, (0.0, -1.0))?;
    let bcs = p.boundaries(&g);
    let prob = SpotProblem {
        grid: &g,
        dx: &drift.dx,
        dy: &drift.dy,
        spot_size: p.spot_size,
        bcs: &bcs,
        scheme: p.scheme,
        mask: None,
    };
    let sys = prob.assemble()?;
    Ok((g, stress, drift, bcs, sys))
}

/// Runs the whole silo prediction.
pub fn solve_silo(p: &SiloParams) -> Result<SiloSolution> {
    let mut t = Timings::default();
    let t0 = Instant::now();
    let g = p.grid()?;
    let mat = MohrCoulomb::from_degrees(p.phi_deg)?;
    let stress = active_silo(&g, &mat, p.height)?;
    let t1 = Instant::now();
    t.stress = (t1 - t0).as_secs_f64();
    let drift = drift_field(&g, &mat, &stress, (0.0, -1.0))?;
    let t2 = Instant::now();
    t.drift = (t2 - t1).as_secs_f64();
    let bcs = p.boundaries(&g);
    let prob = SpotProblem {
        grid: &g,
        dx: &drift.dx,
        dy: &drift.dy,
        spot_size: p.spot_size,
        bcs: &bcs,
        scheme: p.scheme,
        mask: None,
    };
    // solved with the source values divided by `strength` (rate independence: the
    // normalised fields do not depend on it, see crate::spot)
    let (solved, strength) = solve_spot_normalised(&prob, p.solver)?;
    t.assembly = solved.assembly_seconds;
    t.factor = solved.setup_seconds;
    t.solve = solved.solve_seconds;
    let t3 = Instant::now();
    // the fluxes of the problem as solved (source values divided by `strength`)
    let scaled = prob.scaled_boundaries(strength);
    let fl = SpotProblem { bcs: &scaled, ..prob }.fluxes(&solved.rho)?;
    let mut faces = FaceVelocity::from_fluxes(&fl, p.spot_size);
    let raw_outflow: f64 = -faces.uy[..g.nx].iter().sum::<f64>() * g.h;
    if !(raw_outflow > 0.0) || !raw_outflow.is_finite() {
        return Err(SfrError::Solver(format!("no outflow through the orifice (raw outflow {raw_outflow:e})")));
    }
    let scale_normalised = p.orifice / raw_outflow;
    let scale = reported_scale(scale_normalised, strength, "source_strength")?;
    faces.scale(scale_normalised);
    let mut rho = solved.rho;
    rho.iter_mut().for_each(|r| *r *= scale_normalised);
    let u_star = faces.cell_centred(&g);
    t.velocity = t3.elapsed().as_secs_f64();
    let t4 = Instant::now();
    let u = convolve_silo(p, &g, &u_star)?;
    t.convolution = t4.elapsed().as_secs_f64();
    Ok(SiloSolution {
        grid: g,
        stress,
        drift,
        rho,
        faces,
        u_star,
        u,
        residual: solved.residual,
        method: solved.method,
        iterations: solved.iterations,
        scale,
        timings: t,
    })
}

/// The factor from the raw solution (source strength `strength`) to the normalised
/// one, `scale_normalised / strength`, given the factor from the solution with the
/// source values divided by `strength`. Refused where it leaves the float range (a
/// strength below about `1e-308`, subnormal): the normalised fields are fine, but the
/// reported raw scale is not representable.
pub(crate) fn reported_scale(scale_normalised: f64, strength: f64, name: &'static str) -> Result<f64> {
    let scale = scale_normalised / strength;
    if scale.is_finite() && scale > 0.0 {
        return Ok(scale);
    }
    Err(SfrError::invalid(
        name,
        crate::error::fmt_f64(strength),
        format!(
            "a strength in [{:e}, {:e}] for this problem: the factor from the raw solution to the normalised one \
             ({scale_normalised:e} / strength) must be a finite positive float (the normalised fields themselves \
             do not depend on the strength)",
            scale_normalised / f64::MAX,
            f64::MAX
        ),
    ))
}

/// Convolution of the cell-centred `u*` with the silo's wall/void rule
/// ([`SiloParams::void_mask`]).
pub fn convolve_silo(p: &SiloParams, g: &Grid, u_star: &(Vec<f64>, Vec<f64>)) -> Result<(Vec<f64>, Vec<f64>)> {
    let k = DiscreteKernel::new(p.kernel, p.spot_size, g.h)?;
    let m = k.m;
    let (nxe, nye) = (g.nx + 2 * m, g.ny + 2 * m);
    let chi = p.void_mask(g, m);
    let mut ex = vec![0.0; nxe * nye];
    let mut ey = vec![0.0; nxe * nye];
    ex.par_chunks_mut(nxe).zip(ey.par_chunks_mut(nxe)).skip(m).take(g.ny).enumerate().for_each(|(j, (xrow, yrow))| {
        let k = g.idx(0, j);
        xrow[m..m + g.nx].copy_from_slice(&u_star.0[k..k + g.nx]);
        yrow[m..m + g.nx].copy_from_slice(&u_star.1[k..k + g.nx]);
    });
    let mut r = convolve_masked_window(nxe, nye, &[&ex, &ey], &chi, &k, Window { i0: m, j0: m, nx: g.nx, ny: g.ny })?;
    let uy = r.pop().unwrap_or_default();
    let ux = r.pop().unwrap_or_default();
    Ok((ux, uy))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn conservation_and_symmetry() {
        let p = SiloParams { width: 40.0, height: 30.0, ..Default::default() };
        let s = solve_silo(&p).unwrap();
        let g = s.grid;
        let div = s.faces.divergence(&g);
        let umax = s.faces.uy.iter().fold(0.0f64, |a, b| a.max(b.abs()));
        assert!(div.iter().all(|d| d.abs() < 1e-11 * umax), "divergence");
        let fl = s.faces.section_fluxes(&g);
        for f in &fl {
            assert!((f + p.orifice).abs() < 1e-10 * p.orifice, "{f}");
        }
        for j in 0..g.ny {
            for i in 0..g.nx {
                let (a, b) = (g.idx(i, j), g.idx(g.nx - 1 - i, j));
                assert!((s.rho[a] - s.rho[b]).abs() < 1e-10 * s.rho[a].abs().max(1e-30) + 1e-14);
                assert!((s.u.1[a] - s.u.1[b]).abs() < 1e-10);
                assert!((s.u.0[a] + s.u.0[b]).abs() < 1e-10);
            }
        }
    }

    /// Issue 15 item 6: the normalised fields do not depend on the source strength,
    /// from 1e-300 to 1e300 (they were NaN at 1e200); below ~1.9e-309 (subnormal) the
    /// reported scale 1/strength overflows and the strength is refused with its range.
    #[test]
    fn normalised_fields_are_independent_of_the_strength() {
        let kinds: [fn(f64) -> BoundaryKind; 2] = [BoundaryKind::SourceFlux, BoundaryKind::SourceDensity];
        for kind in kinds {
            let base = SiloParams { width: 20.0, height: 20.0, source: kind(1.0), ..Default::default() };
            let r = solve_silo(&base).unwrap();
            for q in [1e-300, 1e-200, 7.25, 1e200, 1e300, f64::MAX] {
                let s = solve_silo(&SiloParams { source: kind(q), ..base }).unwrap();
                let m = r.u.1.iter().fold(0.0f64, |a, v| a.max(v.abs()));
                let worst =
                    s.u.1
                        .iter()
                        .zip(&r.u.1)
                        .chain(s.rho.iter().zip(&r.rho))
                        .fold(0.0f64, |a, (x, y)| a.max((x - y).abs()));
                assert!(worst <= 1e-13 * m, "{:?} {q:e}: {worst:e}", kind(q));
                assert!(((s.scale * q) / r.scale - 1.0).abs() < 1e-12, "{q:e}");
            }
            match solve_silo(&SiloParams { source: kind(1e-310), ..base }) {
                Err(SfrError::InvalidParameter { name: "source_strength", allowed, .. }) => {
                    assert!(allowed.contains("e-309"), "{allowed}")
                }
                other => panic!("{other:?}"),
            }
        }
    }

    #[test]
    fn bad_parameters() {
        let d = SiloParams::default();
        for (p, name) in [
            (SiloParams { phi_deg: 90.0, ..d }, "phi"),
            (SiloParams { phi_deg: f64::NAN, ..d }, "phi"),
            (SiloParams { spot_size: 0.0, ..d }, "spot_size"),
            (SiloParams { cell: 2.0, ..d }, "cell"),
            (SiloParams { orifice: 0.5, ..d }, "orifice"),
            (SiloParams { orifice: 200.0, ..d }, "orifice"),
            (SiloParams { width: 100.3, ..d }, "width"),
            (SiloParams { height: f64::INFINITY, ..d }, "height"),
        ] {
            match p.grid() {
                Err(SfrError::InvalidParameter { name: n, .. }) => assert_eq!(n, name),
                other => panic!("{name}: {other:?}"),
            }
        }
    }
}
