use super::*;

/// 1D drift-diffusion with constant upward drift between an injected flux at the
/// bottom and an absorbing top: rho(y) is exact, `q/d (1 - exp((y - H)/D))`, and
/// Scharfetter–Gummel reproduces it at the nodes up to the half-cell Dirichlet face.
#[test]
fn one_d_exact_and_conservative() {
    let (nx, ny, h) = (3, 40, 0.25);
    let g = Grid::new(nx, ny, h, 0.0, 0.0).unwrap();
    let dx = vec![0.0; g.len()];
    let dy = vec![1.0; g.len()];
    let mut bcs = Boundaries::uniform(&g, FaceBc::Wall);
    bcs.bottom = vec![FaceBc::Flux(2.0); nx];
    bcs.top = vec![FaceBc::Dirichlet(0.0); nx];
    let prob = SpotProblem {
        grid: &g,
        dx: &dx,
        dy: &dy,
        spot_size: 3.0,
        bcs: &bcs,
        scheme: FluxScheme::ScharfetterGummel,
        mask: None,
    };
    let sys = prob.assemble().unwrap();
    let sol = solve_lu(&sys).unwrap();
    assert!(sol.residual < 1e-12);
    let d = 1.5;
    let top = ny as f64 * h;
    for j in 0..ny {
        let y = g.yc(j);
        let exact = 2.0 * (1.0 - ((y - top) / d).exp());
        assert!((sol.x[g.idx(1, j)] - exact).abs() < 1e-10, "{j}");
    }
    let f = prob.fluxes(&sol.x).unwrap();
    for j in 0..=ny {
        for i in 0..nx {
            assert!((f.jy[j * nx + i] - 2.0).abs() < 1e-10);
        }
    }
}

/// A silo embedded in a wider grid by a material mask gives the plain silo's fields
/// (direct and multigrid), with u* divergence-free on every face.
#[test]
fn masked_embedded_silo_equals_plain_silo() {
    use crate::presets::{silo_problem, SiloParams};
    let p = SiloParams { width: 32.0, height: 32.0, ..Default::default() };
    let (g, _, d, bcs) = silo_problem(&p).unwrap();
    let plain = SpotProblem {
        grid: &g,
        dx: &d.dx,
        dy: &d.dy,
        spot_size: 3.0,
        bcs: &bcs,
        scheme: FluxScheme::ScharfetterGummel,
        mask: None,
    };
    let r0 = solve_spot(&plain, SolverChoice::Direct).unwrap().rho;
    // the same silo inside a 96 x 64 grid: 16 cells of non-material on each side
    let wide = SiloParams { width: 48.0, ..p };
    let (gw, _, dw, mut bw) = silo_problem(&wide).unwrap();
    let off = 16;
    let mask: Vec<bool> = (0..gw.len()).map(|k| (k % gw.nx) >= off && (k % gw.nx) < off + g.nx).collect();
    for i in 0..gw.nx {
        bw.bottom[i] = if i >= off && i < off + g.nx { bcs.bottom[i - off] } else { FaceBc::Wall };
    }
    let masked = SpotProblem {
        grid: &gw,
        dx: &dw.dx,
        dy: &dw.dy,
        spot_size: 3.0,
        bcs: &bw,
        scheme: FluxScheme::ScharfetterGummel,
        mask: Some(&mask),
    };
    for solver in [SolverChoice::Direct, SolverChoice::Multigrid] {
        let s = solve_spot(&masked, solver).unwrap();
        let tol = if solver == SolverChoice::Direct { 1e-12 } else { 1e-8 };
        let m = r0.iter().fold(0.0f64, |a, b| a.max(*b));
        for j in 0..g.ny {
            for i in 0..gw.nx {
                let v = s.rho[gw.idx(i, j)];
                if mask[gw.idx(i, j)] {
                    assert!((v - r0[g.idx(i - off, j)]).abs() < tol * m, "{solver:?} {i} {j}");
                } else {
                    assert_eq!(v, 0.0);
                }
            }
        }
        let f = masked.fluxes(&s.rho).unwrap();
        let (nx, ny) = (gw.nx, gw.ny);
        for j in 0..ny {
            for i in 0..nx {
                let div =
                    f.jx[j * (nx + 1) + i + 1] - f.jx[j * (nx + 1) + i] + f.jy[(j + 1) * nx + i] - f.jy[j * nx + i];
                assert!(div.abs() < 10.0 * tol, "{div:e}");
            }
        }
    }
}

#[test]
fn masks_without_source_or_connection_are_errors() {
    let g = Grid::new(8, 8, 0.5, 0.0, 0.0).unwrap();
    let z = vec![0.0; g.len()];
    let up = vec![1.0; g.len()];
    let mut bcs = Boundaries::uniform(&g, FaceBc::Wall);
    bcs.bottom[1] = FaceBc::Flux(1.0);
    bcs.top = vec![FaceBc::Dirichlet(0.0); 8];
    // a vertical wall of non-material cells splits the domain in two
    let split: Vec<bool> = (0..g.len()).map(|k| k % 8 != 4).collect();
    let prob = SpotProblem {
        grid: &g,
        dx: &z,
        dy: &up,
        spot_size: 3.0,
        bcs: &bcs,
        scheme: FluxScheme::ScharfetterGummel,
        mask: Some(&split),
    };
    match prob.assemble() {
        Err(SfrError::InvalidParameter { name: "mask", .. }) => {}
        other => panic!("{other:?}"),
    }
    // the source sits under non-material cells: no source on the material boundary
    let cut: Vec<bool> = (0..g.len()).map(|k| k % 8 != 1).collect();
    let prob2 = SpotProblem { mask: Some(&cut), ..prob.clone() };
    assert!(matches!(prob2.assemble(), Err(SfrError::Singular(_))));
    let short = vec![true; 3];
    let prob3 = SpotProblem { mask: Some(&short), ..prob.clone() };
    assert!(matches!(prob3.assemble(), Err(SfrError::Shape(_))));
    let none = vec![false; g.len()];
    let prob4 = SpotProblem { mask: Some(&none), ..prob };
    assert!(matches!(prob4.assemble(), Err(SfrError::InvalidParameter { name: "mask", .. })));
}

/// A square with walls except `bottom` (and optionally an outflow on the right),
/// drift `(dx, 1)`.
fn box_problem(nx: usize, bottom: FaceBc, right: FaceBc, dx: f64) -> (Grid, Vec<f64>, Vec<f64>, Boundaries) {
    let g = Grid::new(nx, nx, 0.5, 0.0, 0.0).unwrap();
    let mut bcs = Boundaries::uniform(&g, FaceBc::Wall);
    bcs.bottom = vec![bottom; nx];
    bcs.right = vec![right; nx];
    (g, vec![dx; g.len()], vec![1.0; g.len()], bcs)
}

/// Issue 15 item 1: density sources alone, or an outflow the drift never reaches,
/// are refused with the cause instead of normalising round-off.
#[test]
fn flows_without_a_reached_sink_are_refused() {
    let cases = [
        (FaceBc::Dirichlet(1.0), FaceBc::Wall, 0.0, "no net spot flux through the sources"),
        (FaceBc::Flux(1.0), FaceBc::Outflow, 0.0, "no sink is reached"),
        (FaceBc::Flux(1.0), FaceBc::Outflow, -0.5, "no sink is reached"),
        (FaceBc::Dirichlet(1.0), FaceBc::Outflow, -0.5, "no sink is reached"),
    ];
    for (bottom, right, dx, cause) in cases {
        let (g, dxv, dyv, bcs) = box_problem(64, bottom, right, dx);
        let prob = SpotProblem {
            grid: &g,
            dx: &dxv,
            dy: &dyv,
            spot_size: 3.0,
            bcs: &bcs,
            scheme: FluxScheme::ScharfetterGummel,
            mask: None,
        };
        for solver in [SolverChoice::Direct, SolverChoice::Multigrid] {
            match solve_spot(&prob, solver) {
                Err(SfrError::Singular(m)) => {
                    assert!(m.contains(cause) && m.contains("free surface"), "{m}")
                }
                other => panic!("{bottom:?} {right:?} {dx}: {other:?}"),
            }
        }
    }
}

/// The post-solve balance check: the drift reaches the outflow only at round-off
/// level (`d·n = 1e-300`), which the structural check lets through, and the solve
/// is refused; a weak but real outflow (`d·n = 1e-3`) is accepted with a closing
/// balance, and so is the plain silo. Prints `bound / outflow` (the criterion).
#[test]
fn balance_is_checked_after_every_solve() {
    let mut ratios = Vec::new();
    for (dx, ok) in [(1e-300, false), (1e-12, false), (1e-3, true), (0.5, true)] {
        let (g, dxv, dyv, bcs) = box_problem(64, FaceBc::Flux(1.0), FaceBc::Outflow, dx);
        let prob = SpotProblem {
            grid: &g,
            dx: &dxv,
            dy: &dyv,
            spot_size: 3.0,
            bcs: &bcs,
            scheme: FluxScheme::ScharfetterGummel,
            mask: None,
        };
        for solver in [SolverChoice::Direct, SolverChoice::Multigrid] {
            let r = solve_spot(&prob, solver);
            if let Err(SfrError::InvalidParameter { name: "solver", .. }) = r {
                continue;
            }
            eprintln!("outflow d.n = {dx:e}, {solver:?}: {:?}", r.as_ref().map(|s| s.balance));
            match r {
                Ok(s) => {
                    assert!(ok, "{dx:e}: accepted {:?}", s.balance);
                    let b = s.balance;
                    assert!(b.relative_imbalance() < 1e-9 && b.bound < BALANCE_TOL * b.exited, "{b:?}");
                    ratios.push(b.bound / b.exited);
                }
                Err(SfrError::Singular(_)) | Err(SfrError::Solver(_)) => assert!(!ok, "{dx:e}: {r:?}"),
                Err(e) => panic!("{e:?}"),
            }
        }
    }
    use crate::presets::{silo_problem, SiloParams};
    for top in [crate::mesh::BoundaryKind::Absorbing, crate::mesh::BoundaryKind::Outflow] {
        let p = SiloParams { width: 64.0, height: 64.0, top, ..Default::default() };
        let (g, _, d, bcs) = silo_problem(&p).unwrap();
        let prob = SpotProblem {
            grid: &g,
            dx: &d.dx,
            dy: &d.dy,
            spot_size: 3.0,
            bcs: &bcs,
            scheme: FluxScheme::ScharfetterGummel,
            mask: None,
        };
        for solver in [SolverChoice::Direct, SolverChoice::Multigrid] {
            let b = solve_spot(&prob, solver).unwrap().balance;
            eprintln!("silo 128^2 {top:?} {solver:?}: {b:?}, bound/outflow {:e}", b.bound / b.exited);
            ratios.push(b.bound / b.exited);
        }
    }
    assert!(ratios.iter().all(|r| *r < 1e-2 * BALANCE_TOL), "{ratios:?}");
    // the check itself, at its boundaries
    let at = |bound: f64| SpotBalance { injected: 1.0, exited: 1.0, gross: 1e3, bound };
    assert!(at(0.99 * BALANCE_TOL).check().is_ok());
    assert!(matches!(at(1.01 * BALANCE_TOL).check(), Err(SfrError::Singular(_))));
    let off = SpotBalance { injected: 1.0, exited: 1.0 - 2e-7, gross: 1e3, bound: 1e-7 };
    assert!(matches!(off.check(), Err(SfrError::Solver(_))));
    let nan = SpotBalance { exited: f64::NAN, ..at(0.0) };
    assert!(matches!(nan.check(), Err(SfrError::Solver(_))));
}

/// Issue 15 item 6: the solve is scaled internally, so every finite positive
/// strength gives the same normalised density (bit for bit: `q / q = 1`), and the
/// raw density is refused where it would overflow.
#[test]
fn any_strength_gives_the_same_normalised_solve() {
    let mut first: Option<Vec<f64>> = None;
    for q in [1e-300, 1e-310, 5e-324, 1.0, 1e200, 1e300, f64::MAX] {
        for bottom in [FaceBc::Flux(q), FaceBc::Dirichlet(q)] {
            let (g, dxv, dyv, mut bcs) = box_problem(16, bottom, FaceBc::Wall, 0.0);
            bcs.top = vec![FaceBc::Dirichlet(0.0); 16];
            let prob = SpotProblem {
                grid: &g,
                dx: &dxv,
                dy: &dyv,
                spot_size: 3.0,
                bcs: &bcs,
                scheme: FluxScheme::ScharfetterGummel,
                mask: None,
            };
            let (s, strength) = solve_spot_normalised(&prob, SolverChoice::Direct).unwrap();
            assert_eq!(strength, q);
            if matches!(bottom, FaceBc::Flux(_)) {
                match &first {
                    None => first = Some(s.rho.clone()),
                    Some(r) => assert_eq!(r, &s.rho, "{q:e}"),
                }
            }
            let raw = solve_spot(&prob, SolverChoice::Direct);
            let raw = raw.unwrap().rho;
            if q >= 1e-300 {
                assert!(raw.iter().zip(&s.rho).all(|(a, b)| (a - q * b).abs() <= 1e-15 * (q * b).abs()));
            }
        }
    }
    // a weak outflow: rho ~ 1e4 per unit flux, so a raw density beyond 1e304 overflows
    let (g, dxv, dyv, bcs) = box_problem(16, FaceBc::Flux(1e306), FaceBc::Outflow, 1e-3);
    let prob = SpotProblem {
        grid: &g,
        dx: &dxv,
        dy: &dyv,
        spot_size: 3.0,
        bcs: &bcs,
        scheme: FluxScheme::ScharfetterGummel,
        mask: None,
    };
    assert!(solve_spot_normalised(&prob, SolverChoice::Direct).is_ok());
    match solve_spot(&prob, SolverChoice::Direct) {
        Err(e @ SfrError::InvalidParameter { name: "source strength", .. }) => {
            assert!(e.to_string().contains("overflows"), "{e}")
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn singular_setups_are_errors() {
    let g = Grid::new(4, 4, 0.5, 0.0, 0.0).unwrap();
    let z = vec![0.0; g.len()];
    let mut bcs = Boundaries::uniform(&g, FaceBc::Wall);
    bcs.bottom[1] = FaceBc::Flux(1.0);
    let prob =
        SpotProblem { grid: &g, dx: &z, dy: &z, spot_size: 3.0, bcs: &bcs, scheme: FluxScheme::Central, mask: None };
    assert!(matches!(prob.assemble(), Err(SfrError::Singular(_))));
    let bcs2 = Boundaries::uniform(&g, FaceBc::Dirichlet(0.0));
    let prob2 = SpotProblem { bcs: &bcs2, ..prob.clone() };
    assert!(matches!(prob2.assemble(), Err(SfrError::Singular(_))));
    let prob3 = SpotProblem { spot_size: -1.0, ..prob.clone() };
    assert!(matches!(prob3.assemble(), Err(SfrError::InvalidParameter { name: "spot_size", .. })));
}
