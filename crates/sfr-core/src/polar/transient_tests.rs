//! Transients on tensor grids: conservation of the spot number on a closed annulus,
//! relaxation to the steady profile, first order in the time step, the balance with
//! sources and sinks on a periodic planar grid, and multigrid against LU steps.

use super::mg_tests::couette_drift;
use super::*;
use crate::spot::transient::StepReport;

fn rel_diff(a: &[f64], b: &[f64]) -> f64 {
    let m = b.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    a.iter().zip(b).fold(0.0f64, |d, (x, y)| d.max((x - y).abs())) / m
}

fn volume_sum(g: &TensorGrid, f: &[f64]) -> f64 {
    (0..g.ns).map(|i| g.volume(i) * f[i * g.nt..(i + 1) * g.nt].iter().sum::<f64>()).sum()
}

/// `steps` steps from `rho0`: LU steps, or multigrid steps (coarsest level 64 cells).
fn run(spot: Spot2d<'_>, rho0: Vec<f64>, dt: f64, steps: usize, solver: SolverChoice) -> (Vec<f64>, Vec<StepReport>) {
    let mut tr = match solver {
        SolverChoice::Multigrid => Transient2d::multigrid_to(spot, rho0, dt, 64).unwrap(),
        _ => Transient2d::new(spot, rho0, dt, solver).unwrap(),
    };
    let reports = (0..steps).map(|_| tr.step().unwrap()).collect();
    (tr.rho, reports)
}

#[test]
fn closed_annulus_conserves_spots_and_relaxes_to_the_steady_profile() {
    let g = TensorGrid::annulus(10.0, 30.0, 32, 128).unwrap();
    let d = couette_drift(&g);
    let b = Bcs2d::walls(&g);
    let spot = Spot2d { grid: &g, drift: &d, spot_size: 3.0, bcs: &b };
    let steady = spot.solve_with(0, SolverChoice::Direct).unwrap();
    let n0 = volume_sum(&g, &vec![1.0; g.len()]);
    let target: Vec<f64> = steady.rho.iter().map(|r| r * n0 / volume_sum(&g, &steady.rho)).collect();
    // relaxation time ~ (r_out - r_in)^2 / (L_s/2) ~ 270 dt_s: 4000 dt_s is ~15 of them
    let mut finals = Vec::new();
    for solver in [SolverChoice::Direct, SolverChoice::Multigrid] {
        let (rho, reports) = run(spot, vec![1.0; g.len()], 20.0, 200, solver);
        let worst = reports.iter().fold(0.0f64, |a, r| a.max((r.total - n0).abs() / n0));
        let leak = reports.iter().fold(0.0f64, |a, r| a.max(r.injected.abs()).max(r.exited.abs()));
        let err = rel_diff(&rho, &target);
        eprintln!("closed annulus ({solver:?}): spot number drift {worst:.1e}, boundary flux {leak:.1e}, steady error {err:.1e}");
        // LU steps conserve to round-off (the operator's columns sum to zero as
        // computed; the drift was 7.5e-12 with libm's exponential in the Bernoulli
        // function and 1.4e-11 with the project's own); multigrid steps to their solve
        // tolerance
        let tol = if solver == SolverChoice::Direct { 5e-11 } else { 1e-9 };
        assert!(worst < tol, "{worst:e}");
        assert!(leak < 1e-9 * n0, "{leak:e}");
        assert!(err < 1e-8, "{err:e}");
        finals.push(rho);
    }
    let d = rel_diff(&finals[1], &finals[0]);
    eprintln!("closed annulus: multigrid steps vs LU steps {d:.1e}");
    assert!(d < 1e-9, "{d:e}");
}

#[test]
fn implicit_euler_is_first_order_in_the_time_step() {
    let g = TensorGrid::annulus(10.0, 16.0, 12, 128).unwrap();
    let d = couette_drift(&g);
    let b = Bcs2d::walls(&g);
    let spot = Spot2d { grid: &g, drift: &d, spot_size: 3.0, bcs: &b };
    // a localised initial density: a ring near the inner wall
    let rho0: Vec<f64> = (0..g.len()).map(|k| if k / g.nt < 3 { 1.0 } else { 0.0 }).collect();
    // well before the relaxation time (~ 6^2 / (L_s/2) / pi^2 ~ 2.4 dt_s)
    let t_end = 2.0;
    let at = |dt: f64| run(spot, rho0.clone(), dt, (t_end / dt).round() as usize, SolverChoice::Direct).0;
    let reference = at(t_end / 1280.0);
    let errs: Vec<f64> = [0.2, 0.1, 0.05].iter().map(|dt| rel_diff(&at(*dt), &reference)).collect();
    let orders: Vec<f64> = errs.windows(2).map(|w| (w[0] / w[1]).log2()).collect();
    eprintln!("implicit Euler on the annulus: errors {errs:?} at dt 0.2, 0.1, 0.05; orders {orders:.3?}");
    for p in &orders {
        assert!((0.85..1.15).contains(p), "{orders:?}");
    }
}

#[test]
fn periodic_planar_balance_and_steady_limit() {
    // a periodic bed with a uniform injected flux at the bottom and an absorbing top:
    // every step's spot number changes by injected - exited, and the density tends to
    // the steady solution
    let g = TensorGrid::planar(0.0, 12.0, 0.0, 24.0, 16, 32, true).unwrap();
    let mut ds = vec![0.0; g.len()];
    let mut dt = vec![0.0; g.len()];
    for i in 0..g.ns {
        for j in 0..g.nt {
            let a = 0.6 + 0.3 * (std::f64::consts::TAU * g.tc(j) / 24.0).sin();
            let b = 0.5 * (0.3 * g.sc(i)).cos();
            let n = a.hypot(b);
            ds[g.idx(i, j)] = a / n;
            dt[g.idx(i, j)] = b / n;
        }
    }
    let d = Drift2d::cells(ds, dt);
    let mut b = Bcs2d::walls(&g);
    b.s_lo = vec![FaceBc::Flux(1.0); g.nt];
    b.s_hi = vec![FaceBc::Dirichlet(0.0); g.nt];
    let spot = Spot2d { grid: &g, drift: &d, spot_size: 3.0, bcs: &b };
    let steady = spot.solve_with(0, SolverChoice::Direct).unwrap();
    for solver in [SolverChoice::Direct, SolverChoice::Multigrid] {
        let mut tr = match solver {
            SolverChoice::Multigrid => Transient2d::multigrid_to(spot, vec![0.0; g.len()], 5.0, 32).unwrap(),
            _ => Transient2d::new(spot, vec![0.0; g.len()], 5.0, solver).unwrap(),
        };
        let mut before = tr.total();
        let mut worst = 0.0f64;
        for _ in 0..400 {
            let r = tr.step().unwrap();
            worst = worst.max((r.total - before - (r.injected - r.exited)).abs() / r.injected);
            before = r.total;
        }
        let err = rel_diff(&tr.rho, &steady.rho);
        eprintln!("periodic planar ({}): balance {worst:.1e} of the injected, steady error {err:.1e}", tr.method());
        let tol = if tr.method() == "direct" { 1e-10 } else { 1e-7 };
        assert!(worst < tol, "{worst:e}");
        assert!(err < 1e-8, "{err:e}");
    }
}

#[test]
fn invalid_transients_are_named_errors() {
    let g = TensorGrid::annulus(10.0, 16.0, 12, 128).unwrap();
    let d = couette_drift(&g);
    let b = Bcs2d::walls(&g);
    let spot = Spot2d { grid: &g, drift: &d, spot_size: 3.0, bcs: &b };
    let name = |r: Result<Transient2d<'_>>| match r {
        Err(SfrError::InvalidParameter { name, .. }) => name.to_string(),
        Err(SfrError::Shape(_)) => "shape".into(),
        Err(e) => format!("{e}"),
        Ok(_) => "ok".into(),
    };
    let ones = vec![1.0; g.len()];
    assert_eq!(name(Transient2d::new(spot, ones.clone(), 0.0, SolverChoice::Auto)), "dt");
    assert_eq!(name(Transient2d::new(spot, ones.clone(), f64::NAN, SolverChoice::Auto)), "dt");
    assert_eq!(name(Transient2d::new(spot, vec![1.0; 3], 1.0, SolverChoice::Auto)), "shape");
    let mut bad = ones;
    bad[5] = f64::INFINITY;
    assert_eq!(name(Transient2d::new(spot, bad, 1.0, SolverChoice::Auto)), "rho0");
}
