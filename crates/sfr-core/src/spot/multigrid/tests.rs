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
fn one_colour_residuals_are_the_full_ones_after_a_sweep() {
    // after a red–black sweep the last colour's residual is zero: the one-colour
    // restriction, with the blocks around locally relaxed boxes recomputed, and the
    // one-colour norm equal the full ones (closed and periodic rows; a box on the seam)
    let (g, dx, dy, bcs, ls) = silo_problem(64);
    let prob =
        SpotProblem { grid: &g, dx: &dx, dy: &dy, spot_size: ls, bcs: &bcs, scheme: Default::default(), mask: None };
    let b: Vec<f64> = (0..g.len()).map(|k| ((k * 31) % 17) as f64 - 8.0).collect();
    for periodic in [false, true] {
        let mut a = prob.stencil().unwrap();
        if periodic {
            // couple the seam (the silo's side walls leave those coefficients 0)
            a.periodic_x = true;
            for j in 0..g.ny {
                let (k0, k1) = (j * g.nx, j * g.nx + g.nx - 1);
                (a.w[k0], a.e[k1]) = (a.w[k0 + 1], a.e[k1 - 1]);
                a.diag[k0] -= a.w[k0];
                a.diag[k1] -= a.e[k1];
            }
            assert!(a.w[0] < 0.0 && a.e[g.nx - 1] < 0.0);
        }
        let op = a.op();
        let mut x: Vec<f64> = (0..g.len()).map(|k| (k % 7) as f64).collect();
        op.rbgs(&b, &mut x, false);
        let boxes = [(0, 5, 0, 4), (20, 29, 7, 12), (25, 33, 9, 20), (59, 64, 60, 64)];
        for &bx in &boxes {
            op.gs_box(&b, &mut x, bx, false);
        }
        let mut full = vec![0.0; g.len() / 4];
        op.restrict_residual(&b, &x, &mut full, None);
        let mut half = vec![f64::NAN; g.len() / 4];
        op.restrict_residual(&b, &x, &mut half, Some(0));
        let scale = full.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        assert!(scale > 1.0);
        let far = full.iter().zip(&half).filter(|(f, h)| (*f - *h).abs() > 1e-12 * scale).count();
        assert!(far > 0, "the boxes leave residuals the one-colour pass misses");
        for &bx in &boxes {
            op.restrict_residual_box(&b, &x, &mut half, bx);
        }
        for (k, (f, h)) in full.iter().zip(&half).enumerate() {
            assert!((f - h).abs() <= 1e-12 * scale, "periodic {periodic} block {k}: {f} vs {h}");
        }
        // the norm after a reversed sweep (colour 1, then 0): colour 1 only
        op.rbgs(&b, &mut x, true);
        let (n1, n) = (op.residual_norm(&b, &x, Some(1)), op.residual_norm(&b, &x, None));
        let mut r = vec![0.0; g.len()];
        op.residual(&b, &x, &mut r);
        assert!((n - norm(&r)).abs() <= 1e-12 * n);
        assert!((n1 - n).abs() <= 1e-9 * n && n > 0.0, "{n1} vs {n}");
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

/// A manufactured drift-diffusion solution in `[0, 32] x [0, 16]` (drift `(0, 1)`,
/// `D = L_s/2 = 1.5`): `rho = g(y) + b cos(k x) f(y)`, `g = 1 - e^{(y - H)/D}` (the 1D
/// part), `f = e^{l1 (y - H)} - e^{l2 (y - H)}` with `l D = ... ` the roots of
/// `D l^2 - l - D k^2 = 0`; walls on the sides (`cos(k x)` has no slope there), absorbing
/// top, and the bottom flux `J_y(x, 0) = d g - D g' + b cos(kx) (f - D f')(0)` injected.
struct Manufactured {
    d: f64,
    k: f64,
    b: f64,
    h_top: f64,
    l1: f64,
    l2: f64,
}

impl Manufactured {
    fn new() -> Self {
        let (d, w, h_top) = (1.5, 32.0, 16.0);
        let k = 2.0 * std::f64::consts::PI / w;
        let disc = (1.0 + 4.0 * d * d * k * k).sqrt();
        Manufactured { d, k, b: 0.3, h_top, l1: (1.0 + disc) / (2.0 * d), l2: (1.0 - disc) / (2.0 * d) }
    }
    fn rho(&self, x: f64, y: f64) -> f64 {
        let g = 1.0 - ((y - self.h_top) / self.d).exp();
        let f = (self.l1 * (y - self.h_top)).exp() - (self.l2 * (y - self.h_top)).exp();
        g + self.b * (self.k * x).cos() * f
    }
    /// Upward spot flux `rho - D d(rho)/dy` at the floor.
    fn floor_flux(&self, x: f64) -> f64 {
        let y = -self.h_top;
        let f = (self.l1 * y).exp() - (self.l2 * y).exp();
        let fp = self.l1 * (self.l1 * y).exp() - self.l2 * (self.l2 * y).exp();
        1.0 + self.b * (self.k * x).cos() * (f - self.d * fp)
    }
}

#[test]
fn full_multigrid_reaches_the_discretisation_error_of_a_manufactured_solution() {
    // the error of the full-multigrid answer against the exact solution is that of the
    // converged discrete solution within 5 %, at three resolutions, and both converge at
    // second order; the work stays near twenty fine residuals whatever the grid
    let m = Manufactured::new();
    let mut errors = Vec::new();
    for n in [128usize, 256, 512] {
        let cell = 32.0 / n as f64;
        let g = Grid::new(n, n / 2, cell, 0.0, 0.0).unwrap();
        let dx = vec![0.0; g.len()];
        let dy = vec![1.0; g.len()];
        let mut bcs = Boundaries::uniform(&g, FaceBc::Wall);
        bcs.top = vec![FaceBc::Dirichlet(0.0); g.nx];
        bcs.bottom = (0..g.nx).map(|i| FaceBc::Flux(m.floor_flux(g.xc(i)))).collect();
        let prob = SpotProblem {
            grid: &g,
            dx: &dx,
            dy: &dy,
            spot_size: 2.0 * m.d,
            bcs: &bcs,
            scheme: Default::default(),
            mask: None,
        };
        let exact: Vec<f64> = (0..g.len()).map(|k| m.rho(g.xc(k % g.nx), g.yc(k / g.nx))).collect();
        let scale = exact.iter().fold(0.0f64, |a, v| a.max(v.abs()));
        let err = |x: &[f64]| x.iter().zip(&exact).fold(0.0f64, |a, (p, q)| a.max((p - q).abs())) / scale;
        let direct = solve_lu(&prob.assemble().unwrap()).unwrap().x;
        let mut h = Hierarchy::with_coarsest(&prob, FMG_COARSEST_MAX).unwrap();
        let b = h.operator().rhs.clone();
        let mut x = vec![0.0; g.len()];
        let st = h.fmg(&b, &mut x, FMG_MAX_CYCLES, 1e-10).unwrap();
        let (e_fmg, e_lu) = (err(&x), err(&direct));
        eprintln!(
            "n {n}: error fmg {e_fmg:.4e} lu {e_lu:.4e} ratio {:.4} wu {:.2} cycles {}",
            e_fmg / e_lu,
            st.work_units,
            st.iterations
        );
        assert!((e_fmg / e_lu - 1.0).abs() < 0.05, "n {n}: fmg {e_fmg:e} lu {e_lu:e} {st:?}");
        // stopped by its rule, not by the fallback to the residual tolerance
        assert!(st.algebraic_estimate <= FMG_ETA * st.discretisation_estimate, "{st:?}");
        assert!(st.residual > 1e-9 && st.residual < 1e-2, "{st:?}");
        assert!(st.work_units > 5.0 && st.work_units < 30.0, "{st:?}");
        errors.push(e_fmg);
    }
    for w in errors.windows(2) {
        let order = (w[0] / w[1]).log2();
        assert!((1.8..2.3).contains(&order), "{errors:?}");
    }
}

#[test]
fn full_multigrid_work_units_count_the_cycles() {
    // the count is the sum of its parts: the residual solve's is one residual per
    // V-cycle iteration plus the cycles, and a V-cycle from level 0 costs (2 sweeps + a
    // prolongation + half a residual) per level share plus the coarsest solve
    let (g, dx, dy, bcs, ls) = silo_problem(128);
    let prob =
        SpotProblem { grid: &g, dx: &dx, dy: &dy, spot_size: ls, bcs: &bcs, scheme: Default::default(), mask: None };
    let mut h = Hierarchy::with_coarsest(&prob, 64).unwrap();
    let per_cell = 2.0 * h.sweeps as f64 + 1.5;
    let v0 = per_cell * (1.0 + 0.25 + 0.0625 + 0.015625) + h.coarsest_work();
    assert!((h.vcycle_work(0) - v0).abs() < 1e-12);
    let b = h.operator().rhs.clone();
    let mut x = vec![0.0; g.len()];
    let st = h.solve(&b, &mut x, 1e-10, 100).unwrap();
    assert!(!st.krylov);
    let expect = st.vcycles as f64 * v0 + (st.iterations + 2) as f64;
    assert!((st.work_units - expect).abs() < 1e-9, "{st:?} {expect}");
    // full multigrid never makes the fine level's f32 copy; the residual solve does
    let mut fresh = Hierarchy::with_coarsest(&prob, 64).unwrap();
    let mut y = vec![0.0; g.len()];
    fresh.fmg(&b, &mut y, FMG_MAX_CYCLES, 1e-10).unwrap();
    assert!(!fresh.levels[0].has_coefficients() && fresh.levels[1].has_coefficients());
    fresh.solve(&b, &mut y, 1e-10, 100).unwrap();
    assert!(fresh.levels[0].has_coefficients());
    // a pinned hierarchy is refused by full multigrid
    let mut pinned = Hierarchy::for_mesh(&prob, 64, Some(0)).unwrap();
    assert!(matches!(pinned.fmg(&b, &mut x, 5, 1e-10), Err(SfrError::Solver(_))));
}

#[test]
fn local_relaxation_boxes_sit_on_the_orifice_edges() {
    // the 64 x 64 d silo at 0.5 d: the 4 d orifice is floor cells 60..68 of 128; its
    // two edge cells are the singular points, and each level keeps a box of the same
    // half-width in cells around the coarsened point
    let (g, dx, dy, bcs, ls) = silo_problem(128);
    let prob =
        SpotProblem { grid: &g, dx: &dx, dy: &dy, spot_size: ls, bcs: &bcs, scheme: Default::default(), mask: None };
    let h = Hierarchy::with_coarsest(&prob, 64).unwrap();
    let src: Vec<usize> = (0..g.nx).filter(|&i| h.operator().rhs[i] != 0.0).collect();
    assert_eq!((src[0], *src.last().unwrap(), src.len()), (60, 67, 8));
    let boxes = h.local_boxes(4);
    let boxes_fine = boxes[0].clone();
    assert_eq!(boxes.len(), h.n_levels());
    assert_eq!(boxes[0], vec![(56, 65, 0, 5), (63, 72, 0, 5)]);
    assert_eq!(boxes[1], vec![(26, 35, 0, 5), (29, 38, 0, 5)]);
    assert_eq!(boxes[4], vec![(0, 8, 0, 5)]); // the two points merge on the 8 x 8 level
                                              // the work of one cycle counts both sides of every relaxed level's boxes
    let mut h = h;
    h.local = boxes;
    h.local_sweeps = 3;
    let cells: usize = h.local[..h.n_levels() - 1].iter().flatten().map(|b| (b.1 - b.0) * (b.3 - b.2)).sum();
    // and the full residual on the 2x2 blocks meeting each box grown by a cell: the
    // fine level's (56..65, 0..5) box is cells 55..66 x 0..6, blocks 27..33 x 0..3
    assert_eq!(box_blocks(boxes_fine[0], g.nx, g.ny, false), (27..33, 0..3));
    let blocks: usize = (0..h.n_levels() - 1)
        .flat_map(|l| h.local[l].iter().map(move |&b| (l, b)))
        .map(|(l, b)| {
            let (i, j) = box_blocks(b, g.nx >> l, g.ny >> l, false);
            i.len() * j.len()
        })
        .sum();
    let expect = (6.0 * cells as f64 + 4.0 * blocks as f64) / g.len() as f64;
    assert!((h.local_work(0) - expect).abs() < 1e-15, "{} {expect}", h.local_work(0));
}
