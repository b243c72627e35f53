//! The wide flat-bottom silo with smooth walls (paper §IV.A): a labelled domain
//! ([`SiloParams::domain`]) and a stress source (the active state, [`SiloParams::stress`])
//! run by the one pipeline stress → drift → spot equation → `u*` → convolution
//! ([`crate::domain::solve_flow`]).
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

use crate::domain::WallMotion;
use crate::domain::{
    domain_drift, solve_flow, Boundary, BoundaryKind, CutFace, Domain, FlowParams, FlowSolution, Side,
};
use crate::drift::{DriftField, GradientRule};
use crate::error::{finite, positive, Result, SfrError};
use crate::mesh::Grid;
use crate::spot::{Boundaries, FluxScheme, SolverChoice, SparseSystem, SpotProblem, Tolerance};
use crate::stress::{active_silo, MohrCoulomb, StressField};
use crate::velocity::Kernel;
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
    /// When its multigrid solve stops (theory §4.7).
    pub tol: Tolerance,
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
            tol: Tolerance::Residual(crate::spot::ITERATIVE_TOL),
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
        self.tol.validate()?;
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

    /// Whether a bottom face (or the cell column) centred at `x` (d) belongs to the
    /// orifice: at least half of it is orifice, `|x| <= w_o/2`. The one definition of the
    /// orifice: the labels of [`SiloParams::domain`] (and through them the convolution's
    /// void and the density rule).
    #[inline]
    pub fn in_orifice(&self, x: f64) -> bool {
        x.abs() <= 0.5 * self.orifice
    }

    /// The silo as a labelled [`Domain`], the geometry the pipeline runs: walls
    /// `left wall`, `right wall`, `floor` at rest, `free surface` ([`SiloParams::top`]) on
    /// top, and the `orifice` ([`SiloParams::source`]) on the bottom faces at least half
    /// inside it ([`SiloParams::in_orifice`]). A bottom face cut by an orifice edge is a
    /// [`CutFace`] with the orifice's share of it (a flux source injects in proportion to
    /// the overlap and the orifice length is exactly `w_o`); none when the edges fall on
    /// faces. Validates every parameter ([`SiloParams::grid`]).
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
                d.bottom[i] = ORIFICE;
            }
            let share = self.orifice_fraction(&g, i);
            if share > 0.0 && share < 1.0 {
                d.cut.push(CutFace { side: Side::Bottom, face: i, source: ORIFICE, share });
            }
        }
        Ok(d)
    }

    /// The pipeline's parameters of the silo: gravity, the silo's kernel, scheme and
    /// solver, central differences for `grad p` (the active state's `p` is linear in
    /// `y`: the drift is exactly `(0, 1)` with either rule).
    pub fn flow_params(&self) -> FlowParams {
        FlowParams {
            phi_deg: self.phi_deg,
            spot_size: self.spot_size,
            body: (0.0, -1.0),
            scheme: self.scheme,
            solver: self.solver,
            tol: self.tol,
            kernel: Some(self.kernel),
            gradient: GradientRule::Central,
            hoop: crate::drift::HoopForce::Meridional,
        }
    }

    /// The silo's stress source: the active state below the free surface `y = H`.
    pub fn stress(&self, g: &Grid) -> Result<StressField> {
        active_silo(g, &MohrCoulomb::from_degrees(self.phi_deg)?, self.height)
    }
}

/// Boundary index of the orifice in [`SiloParams::domain`].
const ORIFICE: u32 = 4;

/// Everything the silo prediction computes: the domain's grid, the stress source's
/// field, and the pipeline's [`FlowSolution`] (normalised: mean exit speed 1).
#[derive(Debug, Clone)]
pub struct SiloSolution {
    /// The silo's domain ([`SiloParams::domain`]; its grid is `domain.grid`).
    pub domain: Domain,
    /// `(p, psi)` per cell.
    pub stress: StressField,
    /// The flow.
    pub flow: FlowSolution,
}

/// Grid, stress, drift and boundary conditions of a silo (no matrix): the inputs the
/// pipeline gives the spot equation.
pub fn silo_problem(p: &SiloParams) -> Result<(Grid, StressField, DriftField, Boundaries)> {
    let d = p.domain()?;
    let stress = p.stress(&d.grid)?;
    let drift = domain_drift(&d, &stress, &p.flow_params(), None)?;
    let (bcs, _) = d.spot_conditions();
    Ok((d.grid, stress, drift, bcs))
}

/// Stress, drift and the spot-equation system of a silo, without solving it.
pub fn silo_system(p: &SiloParams) -> Result<(Grid, StressField, DriftField, Boundaries, SparseSystem)> {
    let (g, stress, drift, bcs) = silo_problem(p)?;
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

/// Runs the silo prediction: the silo's domain and stress source through the one
/// pipeline ([`solve_flow`]).
pub fn solve_silo(p: &SiloParams) -> Result<SiloSolution> {
    let t0 = Instant::now();
    let domain = p.domain()?;
    let stress = p.stress(&domain.grid)?;
    let t_stress = t0.elapsed().as_secs_f64();
    let mut flow = solve_flow(&domain, &stress, &p.flow_params(), None).map_err(|e| match e {
        // the silo's parameter is `source_strength`
        SfrError::InvalidParameter { name: "source strength", value, allowed } => {
            SfrError::InvalidParameter { name: "source_strength", value, allowed }
        }
        e => e,
    })?;
    flow.timings.stress = t_stress;
    Ok(SiloSolution { domain, stress, flow })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn conservation_and_symmetry() {
        let p = SiloParams { width: 40.0, height: 30.0, ..Default::default() };
        let s = solve_silo(&p).unwrap();
        let g = s.domain.grid;
        let div = s.flow.faces.divergence(&g);
        let umax = s.flow.faces.uy.iter().fold(0.0f64, |a, b| a.max(b.abs()));
        assert!(div.iter().all(|d| d.abs() < 1e-11 * umax), "divergence");
        let fl = s.flow.faces.section_fluxes(&g);
        for f in &fl {
            assert!((f + p.orifice).abs() < 1e-10 * p.orifice, "{f}");
        }
        for j in 0..g.ny {
            for i in 0..g.nx {
                let (a, b) = (g.idx(i, j), g.idx(g.nx - 1 - i, j));
                assert!((s.flow.rho[a] - s.flow.rho[b]).abs() < 1e-10 * s.flow.rho[a].abs().max(1e-30) + 1e-14);
                assert!((s.flow.u.1[a] - s.flow.u.1[b]).abs() < 1e-10);
                assert!((s.flow.u.0[a] + s.flow.u.0[b]).abs() < 1e-10);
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
                let m = r.flow.u.1.iter().fold(0.0f64, |a, v| a.max(v.abs()));
                let worst = s
                    .flow
                    .u
                    .1
                    .iter()
                    .zip(&r.flow.u.1)
                    .chain(s.flow.rho.iter().zip(&r.flow.rho))
                    .fold(0.0f64, |a, (x, y)| a.max((x - y).abs()));
                assert!(worst <= 1e-13 * m, "{:?} {q:e}: {worst:e}", kind(q));
                assert!(((s.flow.scale * q) / r.flow.scale - 1.0).abs() < 1e-12, "{q:e}");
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
