use super::*;
use crate::presets::SiloParams;
use crate::spot::solve_lu;

fn silo_problem(n: usize) -> (Grid, Vec<f64>, Vec<f64>, Boundaries, f64) {
    let p = SiloParams { width: n as f64 * 0.5, height: n as f64 * 0.5, ..Default::default() };
    let (g, _, d, b, _) = crate::presets::silo_system(&p).unwrap();
    (g, d.dx, d.dy, b, p.spot_size)
}

#[test]
fn matches_direct_solve() {
    let (g, dx, dy, bcs, ls) = silo_problem(128);
    let prob =
        SpotProblem { grid: &g, dx: &dx, dy: &dy, spot_size: ls, bcs: &bcs, scheme: Default::default(), mask: None };
    let sys = prob.assemble().unwrap();
    let direct = solve_lu(&sys).unwrap();
    let mut h = Hierarchy::with_coarsest(&prob, 64).unwrap();
    assert_eq!(h.n_levels(), 5);
    let mut x = vec![0.0; g.len()];
    let st = h.solve(&sys.rhs, &mut x, 1e-10, 100).unwrap();
    assert!(st.residual <= 1e-9, "{st:?}");
    assert!(st.vcycles <= 20, "{st:?}");
    let scale = direct.x.iter().fold(0.0f64, |a, b| a.max(b.abs()));
    for (a, b) in x.iter().zip(&direct.x) {
        assert!((a - b).abs() < 1e-8 * scale);
    }
    // the stencil and the CSC are the same operator
    let mut y = vec![0.0; g.len()];
    h.operator().apply(&direct.x, &mut y);
    let y2 = sys.matvec(&direct.x);
    for (a, b) in y.iter().zip(&y2) {
        assert!((a - b).abs() < 1e-12 * (1.0 + b.abs()));
    }
}

#[test]
fn deterministic_across_thread_counts() {
    let (g, dx, dy, bcs, ls) = silo_problem(64);
    let prob =
        SpotProblem { grid: &g, dx: &dx, dy: &dy, spot_size: ls, bcs: &bcs, scheme: Default::default(), mask: None };
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| {
            let mut h = Hierarchy::with_coarsest(&prob, 64).unwrap();
            let b = prob.stencil().unwrap().rhs;
            let mut x = vec![0.0; g.len()];
            h.solve(&b, &mut x, 1e-10, 100).unwrap();
            x
        })
    };
    let a = run(1);
    let b = run(2);
    let c = run(3);
    assert!(a == b && b == c);
}

#[test]
fn fused_sweep_equals_two_pass_sweep() {
    let (g, dx, dy, bcs, ls) = silo_problem(100);
    let prob =
        SpotProblem { grid: &g, dx: &dx, dy: &dy, spot_size: ls, bcs: &bcs, scheme: Default::default(), mask: None };
    let a = prob.stencil().unwrap();
    let b: Vec<f64> = (0..g.len()).map(|k| ((k * 31) % 17) as f64 - 8.0).collect();
    for rev in [false, true] {
        let mut x1: Vec<f64> = (0..g.len()).map(|k| (k % 7) as f64).collect();
        let mut x2 = x1.clone();
        a.op().rbgs(&b, &mut x1, rev);
        a.op().rbgs_two_pass(&b, &mut x2, rev);
        assert!(x1 == x2);
    }
}

#[test]
fn krylov_takes_over_when_cycles_stall() {
    // a zero stall factor hands over to BiCGStab after the first V-cycle; with one
    // sweep of smoothing and strong drift (L_s small against the coarse cells) the
    // answer must still reach the tolerance and match the direct solve
    let p = SiloParams { width: 64.0, height: 64.0, spot_size: 1.0, cell: 0.5, ..Default::default() };
    let (g, _, d, bcs) = crate::presets::silo_problem(&p).unwrap();
    let prob = SpotProblem {
        grid: &g,
        dx: &d.dx,
        dy: &d.dy,
        spot_size: p.spot_size,
        bcs: &bcs,
        scheme: Default::default(),
        mask: None,
    };
    let mut h = Hierarchy::with_coarsest(&prob, 16).unwrap();
    h.sweeps = 1;
    h.stall_factor = 0.0;
    let b = h.operator().rhs.clone();
    let mut x = vec![0.0; g.len()];
    let st = h.solve(&b, &mut x, 1e-10, 300).unwrap();
    assert!(st.krylov && st.vcycles > st.iterations, "{st:?}");
    assert!(st.residual <= 1e-9, "{st:?}");
    let direct = crate::spot::solve_lu(&prob.assemble().unwrap()).unwrap().x;
    let m = direct.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    for (a, b) in x.iter().zip(&direct) {
        assert!((a - b).abs() < 1e-7 * m);
    }
}

#[test]
fn refuses_grids_it_cannot_coarsen() {
    assert!(plan_levels(101, 100, COARSEST_MAX).is_none());
    assert!(plan_levels(30, 30, COARSEST_MAX).is_none()); // small enough for LU alone
    assert_eq!(plan_levels(1024, 1024, COARSEST_MAX), Some(5));
    assert_eq!(plan_levels(200, 200, COARSEST_MAX), Some(3));
}
