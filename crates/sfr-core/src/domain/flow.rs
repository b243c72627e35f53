//! The steady flow on a domain: parameters, drift, spot solve, `u*` and convolution.

use super::labels::Domain;
use crate::cancel;
use crate::drift::{drift_field_masked, DriftField, GradientRule, HoopForce};
use crate::error::{finite, positive, Result, SfrError};
use crate::mesh::Grid;
use crate::spot::{solve_spot_normalised_tol, FluxScheme, SolverChoice, SpotProblem, Tolerance};
use crate::stress::{MohrCoulomb, StressField};
use crate::velocity::FaceVelocity;
use crate::velocity::Kernel;
use rayon::prelude::*;
use std::time::Instant;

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
    /// When the multigrid solve stops (a residual tolerance, or the discretisation
    /// error: theory §4.7).
    pub tol: Tolerance,
    /// Convolution kernel (`None`: `u = u*`).
    pub kernel: Option<Kernel>,
    /// Differencing of `grad p` for the drift.
    pub gradient: GradientRule,
    /// The hoop term of the net force (axisymmetric grids; theory §9.3).
    pub hoop: HoopForce,
}

impl Default for FlowParams {
    fn default() -> Self {
        FlowParams {
            phi_deg: 30.0,
            spot_size: 3.0,
            body: (0.0, -1.0),
            scheme: FluxScheme::ScharfetterGummel,
            solver: SolverChoice::Auto,
            tol: Tolerance::Residual(crate::spot::ITERATIVE_TOL),
            kernel: Some(Kernel::Disk),
            gradient: GradientRule::Limited,
            hoop: HoopForce::Meridional,
        }
    }
}

impl FlowParams {
    pub(super) fn validate(&self, g: &Grid) -> Result<MohrCoulomb> {
        let mat = MohrCoulomb::from_degrees(self.phi_deg)?;
        positive("spot_size", self.spot_size)?;
        self.tol.validate()?;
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

/// Wall-clock seconds of each stage of the pipeline.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Timings {
    /// Stress field (0 when the stress was given, as in [`solve_flow`]).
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
    /// Work units of the multigrid solve (one: a fine residual evaluation); NaN for
    /// the direct solver and without a solve.
    pub work_units: f64,
    /// Scale applied to the raw solution.
    pub scale: f64,
    /// Volume flux of `u*` out through each boundary (after scaling), per boundary.
    pub boundary_outflow: Vec<f64>,
    /// `true` when the fluidisation force vanishes on every material cell: the SFR
    /// velocity is then zero (theory §3), every field is 0 and `method` is `"none"`.
    pub zero_drift: bool,
    /// Stage timings.
    pub timings: Timings,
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
    domain.grid.check_field("p", &stress.p)?;
    // a full rectangle needs no mask (the unmasked gradient is the faster one)
    let mask = (!domain.is_rectangle()).then(|| domain.mask());
    let tension = match &mask {
        None => crate::par::first_index(&stress.p, |p| !(*p >= 0.0)),
        Some(m) => crate::par::first_index_zip(&stress.p, m, |p, on| *on && !(*p >= 0.0)),
    };
    if let Some(k) = tension {
        return Err(SfrError::invalid(
            "p",
            format!("{} at material cell {k}", crate::error::fmt_f64(stress.p[k])),
            "a mean stress >= 0 on every material cell (compression positive; no tension)",
        ));
    }
    drift_field_masked(&domain.grid, &mat, stress, params.body, mask.as_deref(), params.gradient, shocks, params.hoop)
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
    let mut t = Timings::default();
    let t0 = Instant::now();
    let drift = domain_drift(domain, stress, params, shocks)?;
    t.drift = t0.elapsed().as_secs_f64();
    let g = &domain.grid;
    let all_material = domain.is_rectangle();
    let bcs = domain.spot_boundaries();
    let mask = if all_material { Vec::new() } else { domain.mask() };
    let material_cells = if all_material { g.len() } else { mask.iter().filter(|m| **m).count() };
    if drift.undefined == material_cells {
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
            work_units: f64::NAN,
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
        // a full rectangle needs no mask (the unmasked kernels are the faster ones)
        mask: if all_material { None } else { Some(&mask) },
    };
    // solved with the source values divided by `strength` (rate independence, see
    // crate::spot): the normalised fields are the same for every strength
    let (solved, strength) = solve_spot_normalised_tol(&prob, params.solver, params.tol)?;
    t.assembly = solved.assembly_seconds;
    t.factor = solved.setup_seconds;
    t.solve = solved.solve_seconds;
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
    let scale = reported_scale(scale_normalised, strength, "source strength")?;
    faces.scale(scale_normalised);
    let mut rho = solved.rho;
    rho.par_iter_mut().for_each(|r| *r *= scale_normalised);
    let mut u_star = faces.cell_centred(g);
    if !all_material {
        u_star.0.par_iter_mut().zip(u_star.1.par_iter_mut()).zip(mask.par_iter()).for_each(|((ux, uy), on)| {
            if !on {
                *ux = 0.0;
                *uy = 0.0;
            }
        });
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
        work_units: solved.work_units,
        scale,
        boundary_outflow,
        zero_drift: false,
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
