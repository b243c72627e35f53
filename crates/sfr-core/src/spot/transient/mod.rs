//! The transient spot equation (the paper's eq. `spotfp`, theory §4):
//! `d(rho)/dt + div(|D1| d rho) = lap(D2 rho)`, `|D1| = L_s/dt_s`, `D2 = L_s²/(2 dt_s)`.
//!
//! Time is measured in units of the spot step time `dt_s`, so the equation reads
//! `d(rho)/dt = -L_s div J` with the steady problem's flux `J = d rho - (L_s/2) grad rho`.
//! With the finite-volume operator `A` of [`crate::spot`] (row = net outward flux of a
//! cell times the face length, right-hand side `b` = injected flux), the semi-discrete
//! equation is `d(rho)/dt = -(L_s/h²)(A rho - b)`. Two time schemes ([`TimeScheme`]):
//!
//! - Peaceman–Rachford ADI (the default, [`adi`]): second order; each step is a set of
//!   tridiagonal row solves and column solves whose factors are computed once. A step
//!   after the first moves about as many bytes as two residual evaluations of `A`
//!   (benchmark: `cargo bench -p sfr-core --bench solver -- --transient`). The first step
//!   is split implicit Euler with the same factors (Rannacher's start, damping what a
//!   suddenly opened orifice excites).
//! - Implicit Euler: `(A + c h² I) rho^{n+1} = b + c h² rho^n` with `c = 1/(L_s Δt)`;
//!   first order, L-stable. The matrix is fixed, so it is factorised (direct) or its
//!   multigrid hierarchy is built (multigrid) once and reused by every step; multigrid
//!   steps start from the linear extrapolation of the two previous densities.
//!
//! On an axisymmetric grid the mass term is the ring volume `r_c h²` per cell
//! ([`crate::spot::multigrid::MgLevel::mg_mass`]) and [`TimeScheme::Auto`] takes implicit
//! Euler; Peaceman–Rachford is refused there (its split is written for the planar metric).
//!
//! Spot balance: with `N = sum rho V` (`V = h²`, or `r_c h²`), each step satisfies
//! `N^{n+1} - N^n = injected - exited` exactly in exact arithmetic, where the exited
//! number is the outward flux through the sink faces over the step (implicit Euler: at
//! `rho^{n+1}`; ADI: the trapezoidal sum over the step's stages); [`Transient::step`]
//! returns both terms so callers can check it to round-off.

use crate::error::{positive, Result, SfrError};
use crate::spot::{SolverChoice, SpotProblem};

pub mod adi;
mod euler;
pub use adi::Adi;
pub use euler::EulerSteps;

/// Time discretisation of the transient spot equation.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum TimeScheme {
    /// Peaceman–Rachford where its stiffest modes decay by at least
    /// [`ADI_MAX_STIFF_AMPLIFICATION`] per step, else implicit Euler.
    #[default]
    Auto,
    /// Implicit Euler: first order, L-stable; one sparse solve per step (LU or multigrid
    /// per [`SolverChoice`]).
    ImplicitEuler,
    /// Peaceman–Rachford ADI ([`adi`]): second order; tridiagonal row and column solves
    /// with factors reused by every step. The first [`ADI_STARTUP_STEPS`] steps are split
    /// implicit Euler (Rannacher's start: damps what a sudden source excites).
    PeacemanRachford,
}

/// [`TimeScheme::Auto`] uses Peaceman–Rachford while the stiffest modes are damped by at
/// least this factor per step (Gershgorin bound, [`Adi::stiff_amplification`]). Like
/// Crank–Nicolson, ADI lets sharp one-directional features ring at large steps: on a
/// marched (shocked) silo stress, 20 × 20 d, `h = 0.5 d`, `L_s = 3 d`, the distance to the
/// steady density at `t = 120 dt_s` is 2.0e-15 with `dt = 0.5` (bound 0.929), 5.9e-9 with
/// `dt = 1` (0.964) and 8.9e-5 with `dt = 2` (0.982), against 9.3e-15 for implicit Euler
/// at `dt = 2`. For the default silo the bound admits `dt <= 0.72 dt_s`.
pub const ADI_MAX_STIFF_AMPLIFICATION: f64 = 0.95;

/// Steps of a Peaceman–Rachford run taken as split implicit Euler (Rannacher's start).
/// One is the most accurate of 0, 1, 2, 4 on the filling silo (errors against a
/// `dt = 1/128` reference at t = 1, 4, 16: 3.5e-2, 2.5e-3, 5.9e-5 at dt = 0.5 with one
/// start step, 5.5e-2, 6.0e-3, 1.8e-4 with none, 1.5e-1, 4.4e-3, 2.1e-4 with two).
pub const ADI_STARTUP_STEPS: usize = 1;

#[allow(clippy::large_enum_variant)]
enum Backend {
    /// Implicit Euler.
    Euler(EulerSteps),
    Adi(Box<Adi>),
}

/// One step's bookkeeping.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepReport {
    /// Spot number `sum rho V` after the step (cell volumes `V`).
    pub total: f64,
    /// Spots injected during the step, `Δt L_s (sum of source fluxes × face length)`.
    pub injected: f64,
    /// Spots that left during the step (sink faces, at the new density).
    pub exited: f64,
    /// Multigrid iterations (0 for direct).
    pub iterations: usize,
    /// Relative residual of the step's linear solve.
    pub residual: f64,
}

/// Time stepper for one spot problem and one time step.
pub struct Transient<'a> {
    problem: SpotProblem<'a>,
    dt: f64,
    backend: Backend,
    /// Density at the current time.
    pub rho: Vec<f64>,
    /// Time reached (units of `dt_s`).
    pub time: f64,
    /// Steps taken.
    steps: usize,
}

impl<'a> Transient<'a> {
    /// Prepares the stepper from `rho = 0` (an empty silo, orifice just opened) with
    /// time step `dt` (units of the spot step time `dt_s`, > 0). `solver` chooses the
    /// linear solver of implicit-Euler steps; Peaceman–Rachford steps need none.
    pub fn new(problem: SpotProblem<'a>, dt: f64, solver: SolverChoice, scheme: TimeScheme) -> Result<Self> {
        positive("dt", dt)?;
        problem.validate()?;
        let g = problem.grid;
        let a = problem.stencil()?;
        let c = 1.0 / (problem.spot_size * dt);
        let (adi, a) = match scheme {
            TimeScheme::ImplicitEuler => (None, Some(a)),
            TimeScheme::PeacemanRachford => (Some(Adi::new(&problem, a, dt)?), None),
            // ADI splits the planar operator: an axisymmetric grid steps by implicit Euler
            TimeScheme::Auto if g.is_axisymmetric() => (None, Some(a)),
            TimeScheme::Auto => {
                let adi = Adi::new(&problem, a, dt)?;
                if adi.stiff_amplification() <= ADI_MAX_STIFF_AMPLIFICATION {
                    (Some(adi), None)
                } else {
                    (None, None)
                }
            }
        };
        let backend = match adi {
            Some(adi) => Backend::Adi(Box::new(adi)),
            None => {
                // implicit Euler (re-assembled when ADI took the stencil and was too stiff)
                let a = match a {
                    Some(a) => a,
                    None => problem.stencil()?,
                };
                let mg_ok =
                    crate::spot::multigrid::plan_levels(g.nx, g.ny, crate::spot::multigrid::COARSEST_MAX).is_some();
                let use_mg = match solver {
                    SolverChoice::Direct => false,
                    SolverChoice::Multigrid if !mg_ok => {
                        return Err(SfrError::invalid(
                            "solver",
                            "'multigrid'",
                            "'direct' or 'auto' for a grid that does not halve",
                        ))
                    }
                    SolverChoice::Multigrid => true,
                    SolverChoice::Auto => mg_ok && g.len() > crate::spot::AUTO_MULTIGRID_CELLS,
                };
                Backend::Euler(EulerSteps::with_operator(
                    &problem,
                    a,
                    c,
                    use_mg.then_some(crate::spot::multigrid::COARSEST_MAX),
                )?)
            }
        };
        Ok(Transient { rho: vec![0.0; g.len()], time: 0.0, problem, dt, backend, steps: 0 })
    }

    /// `"direct"`, `"multigrid"` (implicit Euler) or `"adi"` (Peaceman–Rachford): the
    /// backend the steps reuse.
    pub fn method(&self) -> &'static str {
        match &self.backend {
            Backend::Euler(e) => e.method(),
            Backend::Adi(_) => "adi",
        }
    }

    /// Time step (units of `dt_s`).
    pub fn dt(&self) -> f64 {
        self.dt
    }

    /// Spot number `sum rho V` (`V = h²` in the plane, `r_c h²` per radian on an
    /// axisymmetric grid).
    pub fn total(&self) -> f64 {
        let g = self.problem.grid;
        if !g.is_axisymmetric() {
            return self.rho.iter().sum::<f64>() * g.h * g.h;
        }
        let vol = crate::spot::column_volumes(g);
        self.rho.chunks(g.nx).map(|row| row.iter().zip(&vol).map(|(r, v)| r * v).sum::<f64>()).sum()
    }

    /// Advances one step.
    pub fn step(&mut self) -> Result<StepReport> {
        crate::cancel::check()?;
        let h2 = self.problem.grid.h * self.problem.grid.h;
        let ls = self.problem.spot_size;
        // spots entering through the flux sources; the density sources' net inflow is
        // added below (it depends on the new density)
        let injected = ls * self.dt * self.problem.injected_rate();
        let step = self.steps + 1;
        let non_finite =
            || SfrError::Solver(format!("non-finite density at time step {step} (t = {})", self.time + self.dt));
        let euler = match &mut self.backend {
            Backend::Adi(adi) => {
                let bal =
                    if self.steps < ADI_STARTUP_STEPS { adi.lie_step(&mut self.rho) } else { adi.step(&mut self.rho) };
                // the sum of rho is finite iff every value is (and no overflow)
                if !bal.sum.is_finite() {
                    return Err(non_finite());
                }
                self.steps += 1;
                self.time += self.dt;
                // injected: flux sources plus the density sources' net inflow; exited:
                // the injected spots minus what the edge-face fluxes of the step's
                // stages added (the inflow also holds the Dirichlet data)
                let injected = injected + h2 * bal.density_inflow;
                let exited = injected - h2 * (bal.inflow - bal.outflow);
                return Ok(StepReport { total: bal.sum * h2, injected, exited, iterations: 0, residual: 0.0 });
            }
            Backend::Euler(e) => e,
        };
        let (iterations, residual) = euler.step(&mut self.rho, step, self.time + self.dt)?;
        self.steps += 1;
        self.time += self.dt;
        // exited: the rest of the balance of the unshifted operator,
        // sum(A rho) - sum(b) = net outflux
        let (inflow, outflux) = euler.boundary_rates(&self.rho);
        let net_out = outflux - inflow;
        // the density sources' net inflow at the new density counts as injected (not as
        // negative exited)
        let density_in: f64 = self
            .problem
            .edge_faces_drift_sides()
            .into_iter()
            .filter(|(_, b, _, _, _)| matches!(b, crate::spot::FaceBc::Dirichlet(r) if *r > 0.0))
            .map(|(k, b, dn, _, area)| {
                let (d, r) = self.problem.boundary_coeffs(b, dn, area);
                r - d * self.rho[k]
            })
            .sum();
        let injected = injected + ls * self.dt * density_in;
        let exited = injected + ls * self.dt * net_out;
        Ok(StepReport { total: self.total(), injected, exited, iterations, residual })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::presets::{silo_problem, SiloParams};
    use crate::spot::solve_spot;

    fn run(solver: SolverChoice, n: usize, dt: f64, steps: usize) -> (Vec<f64>, Vec<f64>, f64) {
        run_scheme(solver, TimeScheme::ImplicitEuler, n, dt, steps)
    }

    fn run_scheme(
        solver: SolverChoice,
        scheme: TimeScheme,
        n: usize,
        dt: f64,
        steps: usize,
    ) -> (Vec<f64>, Vec<f64>, f64) {
        let p = SiloParams { width: n as f64 * 0.5, height: n as f64 * 0.5, ..Default::default() };
        let (g, _, d, bcs) = silo_problem(&p).unwrap();
        let prob = SpotProblem {
            grid: &g,
            dx: &d.dx,
            dy: &d.dy,
            spot_size: p.spot_size,
            bcs: &bcs,
            scheme: p.scheme,
            mask: None,
        };
        let steady = solve_spot(&prob, SolverChoice::Direct).unwrap().rho;
        let mut tr = Transient::new(prob.clone(), dt, solver, scheme).unwrap();
        let mut worst = 0.0f64;
        for _ in 0..steps {
            let before = tr.total();
            let rep = tr.step().unwrap();
            let bal = (rep.total - before) - (rep.injected - rep.exited);
            worst = worst.max(bal.abs() / rep.injected);
        }
        (tr.rho, steady, worst)
    }

    #[test]
    fn converges_to_steady_and_balances_spots_direct() {
        // drift speed 1 (L_s per dt_s): the front crosses H = 20 d (~7 L_s) in ~7 dt_s;
        // 60 steps of 1 dt_s reach the steady state to 1e-6.
        let (rho, steady, worst) = run(SolverChoice::Direct, 40, 1.0, 60);
        assert!(worst < 1e-11, "spot balance {worst:e}");
        let m = steady.iter().fold(0.0f64, |a, b| a.max(*b));
        let err = rho.iter().zip(&steady).fold(0.0f64, |a, (x, y)| a.max((x - y).abs())) / m;
        assert!(err < 1e-6, "{err:e}");
    }

    #[test]
    fn multigrid_stepper_matches_direct_stepper() {
        let (a, _, wa) = run(SolverChoice::Direct, 128, 0.5, 10);
        let (b, _, wb) = run(SolverChoice::Multigrid, 128, 0.5, 10);
        assert!(wa < 1e-11 && wb < 1e-7, "{wa:e} {wb:e}");
        let m = a.iter().fold(0.0f64, |x, y| x.max(*y));
        for (x, y) in a.iter().zip(&b) {
            assert!((x - y).abs() < 1e-8 * m);
        }
    }

    #[test]
    fn early_density_is_a_front_near_the_orifice() {
        let (rho, _, _) = run(SolverChoice::Direct, 40, 0.25, 4);
        // after t = 1 dt_s the spots have drifted L_s = 3 d and diffused sigma ~ 3 d:
        // the density beyond 16 d (about 4 sigma past the front) is small
        let nx = 40;
        let low: f64 = rho[..nx * 8].iter().sum();
        let high: f64 = rho[nx * 32..].iter().sum();
        assert!(low > 0.0 && high < 1e-2 * low, "{low} {high}");
    }

    /// The silo filling from empty, density at `t = 4 dt_s` against a Peaceman–Rachford
    /// reference at `dt = 1/64`: ADI errors fall 4× per halving of `dt` (implicit Euler's 2×),
    /// and at a given `dt` ADI is much closer. Measured (40×40 cells): ADI 2.47e-3, 5.98e-4,
    /// 1.47e-4; implicit Euler 2.86e-2, 1.53e-2, 7.91e-3 at dt = 0.5, 0.25, 0.125.
    #[test]
    fn adi_is_second_order_in_time_on_the_filling_silo() {
        let p = SiloParams { width: 20.0, height: 20.0, ..Default::default() };
        let (g, _, d, bcs) = silo_problem(&p).unwrap();
        let prob = SpotProblem {
            grid: &g,
            dx: &d.dx,
            dy: &d.dy,
            spot_size: p.spot_size,
            bcs: &bcs,
            scheme: p.scheme,
            mask: None,
        };
        let at = |scheme: TimeScheme, dt: f64| -> Vec<f64> {
            let mut tr = Transient::new(prob.clone(), dt, SolverChoice::Direct, scheme).unwrap();
            while tr.time < 4.0 - 1e-9 {
                tr.step().unwrap();
            }
            tr.rho
        };
        let reference = at(TimeScheme::PeacemanRachford, 1.0 / 64.0);
        let m = reference.iter().fold(0.0f64, |a, v| a.max(*v));
        let err = |x: &[f64]| x.iter().zip(&reference).fold(0.0f64, |a, (p, q)| a.max((p - q).abs())) / m;
        let dts = [0.5, 0.25, 0.125];
        let adi: Vec<f64> = dts.iter().map(|dt| err(&at(TimeScheme::PeacemanRachford, *dt))).collect();
        let euler: Vec<f64> = dts.iter().map(|dt| err(&at(TimeScheme::ImplicitEuler, *dt))).collect();
        let order = |e: &[f64]| -> Vec<f64> { e.windows(2).map(|w| (w[0] / w[1]).log2()).collect() };
        eprintln!(
            "filling silo at t = 4: ADI {adi:?} orders {:?}; implicit Euler {euler:?} orders {:?}",
            order(&adi),
            order(&euler)
        );
        assert!(order(&adi).iter().all(|o| (1.7..2.4).contains(o)), "{adi:?}");
        assert!(order(&euler).iter().all(|o| (0.8..1.2).contains(o)), "{euler:?}");
        assert!(adi.iter().zip(&euler).all(|(a, e)| *a < 0.2 * e), "{adi:?} {euler:?}");
    }

    #[test]
    fn auto_takes_adi_while_it_damps_the_stiff_modes() {
        let p = SiloParams { width: 20.0, height: 20.0, ..Default::default() };
        let (g, _, d, bcs) = silo_problem(&p).unwrap();
        let prob = SpotProblem {
            grid: &g,
            dx: &d.dx,
            dy: &d.dy,
            spot_size: p.spot_size,
            bcs: &bcs,
            scheme: p.scheme,
            mask: None,
        };
        let method =
            |dt: f64| Transient::new(prob.clone(), dt, SolverChoice::Direct, TimeScheme::Auto).unwrap().method();
        assert_eq!(method(0.5), "adi");
        assert_eq!(method(0.7), "adi");
        assert_eq!(method(0.75), "direct");
        assert_eq!(method(2.0), "direct");
        let r = |dt: f64| Adi::new(&prob, prob.stencil().unwrap(), dt).unwrap().stiff_amplification();
        assert!(
            (r(0.5) - 0.929).abs() < 1e-3 && (r(1.0) - 0.964).abs() < 1e-3 && (r(2.0) - 0.982).abs() < 1e-3,
            "{} {} {}",
            r(0.5),
            r(1.0),
            r(2.0)
        );
    }
}
