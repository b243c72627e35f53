//! The transient spot equation on a tensor grid (theory §4): implicit-Euler steps of the
//! tensor-grid operator through the mesh-generic stepper
//! ([`crate::spot::transient::EulerSteps`]), solved by the sparse LU of `A + c V` or by
//! its shifted multigrid hierarchy ([`super::mg`]), chosen as for the steady problem. The
//! shift makes the walls-only problems (Couette, plate drag) regular: from any initial
//! density the spot number `sum rho V` is conserved and the density relaxes to the steady
//! profile that carries it.

use super::*;
use crate::spot::transient::{EulerSteps, StepReport};

/// Time stepper of one tensor-grid spot problem and one time step.
pub struct Transient2d<'a> {
    spot: Spot2d<'a>,
    euler: EulerSteps,
    dt: f64,
    /// Density at the current time (flat `i * nt + j`).
    pub rho: Vec<f64>,
    /// Time reached (units of the spot step time `dt_s`).
    pub time: f64,
    steps: usize,
}

impl<'a> Transient2d<'a> {
    /// Prepares the stepper from the density `rho0` (per cell, finite) with time step
    /// `dt > 0` (units of `dt_s`); `solver` as [`Spot2d::solve_with`].
    pub fn new(spot: Spot2d<'a>, rho0: Vec<f64>, dt: f64, solver: SolverChoice) -> Result<Self> {
        let multigrid = mg::use_multigrid(spot.grid, solver)?.then_some(crate::spot::multigrid::COARSEST_MAX);
        Self::build(spot, rho0, dt, multigrid)
    }

    /// As [`Transient2d::new`] by multigrid with the coarsest level at most
    /// `coarsest_max` cells (small grids in tests).
    #[cfg(test)]
    pub(crate) fn multigrid_to(spot: Spot2d<'a>, rho0: Vec<f64>, dt: f64, coarsest_max: usize) -> Result<Self> {
        Self::build(spot, rho0, dt, Some(coarsest_max))
    }

    fn build(spot: Spot2d<'a>, rho0: Vec<f64>, dt: f64, multigrid: Option<usize>) -> Result<Self> {
        positive("dt", dt)?;
        spot.validate()?;
        spot.grid.check_field("rho0", &rho0)?;
        all_finite("rho0", &rho0)?;
        let c = 1.0 / (spot.spot_size * dt);
        if !c.is_finite() {
            return Err(SfrError::invalid("dt", dt, "a step with a finite 1/(L_s dt)"));
        }
        let euler = EulerSteps::new(&spot, c, multigrid)?;
        Ok(Transient2d { spot, euler, dt, rho: rho0, time: 0.0, steps: 0 })
    }

    /// `"direct"` or `"multigrid"`.
    pub fn method(&self) -> &'static str {
        self.euler.method()
    }

    /// Spot number `sum rho V`.
    pub fn total(&self) -> f64 {
        let g = self.spot.grid;
        (0..g.ns).map(|i| g.volume(i) * self.rho[i * g.nt..(i + 1) * g.nt].iter().sum::<f64>()).sum()
    }

    /// Advances one step. `injected` is `L_s Δt sum b` (the boundary data's inflow: flux
    /// sources and prescribed densities), `exited` is `L_s Δt sum A rho` at the new
    /// density, so that `total` changes by `injected - exited` (to round-off).
    pub fn step(&mut self) -> Result<StepReport> {
        crate::cancel::check()?;
        let (iterations, residual) = self.euler.step(&mut self.rho, self.steps + 1, self.time + self.dt)?;
        self.steps += 1;
        self.time += self.dt;
        let (inflow, outflux) = self.euler.boundary_rates(&self.rho);
        let k = self.spot.spot_size * self.dt;
        Ok(StepReport { total: self.total(), injected: k * inflow, exited: k * outflux, iterations, residual })
    }
}
