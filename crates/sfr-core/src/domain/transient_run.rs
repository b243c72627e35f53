//! The transient spot equation on a domain from an empty start.

use super::flow::{domain_drift, FlowParams};
use super::labels::Domain;
use crate::cancel;
use crate::error::{positive, Result, SfrError};
use crate::spot::transient::{TimeScheme, Transient};
use crate::spot::SpotProblem;
use crate::stress::StressField;
use rayon::prelude::*;

/// A transient run from an empty domain.
#[derive(Debug, Clone, PartialEq)]
pub struct TransientRun {
    /// Times after each step (units of the spot step time `dt_s`).
    pub times: Vec<f64>,
    /// Spot number `sum rho V` (cell volumes `V`) after each step.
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

/// The transient spot equation on a domain from `rho = 0` (the orifice opens at
/// `t = 0`): `steps` steps of `dt` (units of the spot step time) of `time_scheme`, with a
/// snapshot of `rho` every `every` steps (and after the last). Spot densities are raw
/// (the source strengths of the boundaries, no normalisation). `shocks` as in
/// [`super::solve_flow`].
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
