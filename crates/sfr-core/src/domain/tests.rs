use super::*;
use crate::drift::GradientRule;
use crate::error::SfrError;
use crate::mesh::Grid;
use crate::presets::{solve_silo, SiloParams};
use crate::spot::solve_spot;
use crate::spot::transient::TimeScheme;
use crate::spot::{SolverChoice, SpotProblem};
use crate::stress::active_silo;
use crate::stress::{MohrCoulomb, StressField};
use crate::velocity::Kernel;

fn b(name: &str, kind: BoundaryKind) -> Boundary {
    Boundary { name: name.into(), kind }
}

/// The wide silo of `SiloParams` as a labelled domain.
fn silo_domain(p: &SiloParams) -> Domain {
    p.domain().unwrap()
}

#[test]
fn wide_silo_through_the_general_pipeline_equals_the_silo() {
    let p = SiloParams { width: 40.0, height: 30.0, cell: 0.5, ..Default::default() };
    let s = solve_silo(&p).unwrap();
    let d = silo_domain(&p);
    let mat = MohrCoulomb::from_degrees(p.phi_deg).unwrap();
    let st = active_silo(&d.grid, &mat, p.height).unwrap();
    let fp = FlowParams {
        phi_deg: p.phi_deg,
        spot_size: p.spot_size,
        gradient: GradientRule::Central,
        solver: SolverChoice::Direct,
        ..Default::default()
    };
    let f = solve_flow(&d, &st, &fp, None).unwrap();
    let umax = s.flow.u.1.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    let mut worst = 0.0f64;
    for k in 0..d.grid.len() {
        worst = worst.max((f.u.0[k] - s.flow.u.0[k]).abs()).max((f.u.1[k] - s.flow.u.1[k]).abs());
        worst = worst.max((f.u_star.1[k] - s.flow.u_star.1[k]).abs());
    }
    eprintln!("wide silo: general pipeline vs silo, max |du| / max|u| = {:e}", worst / umax);
    assert!(worst < 1e-12 * umax.max(1.0), "{worst:e}");
    // limited gradient: the active state's p is linear, so the drift is the same
    let fl = solve_flow(&d, &st, &FlowParams { gradient: GradientRule::Limited, ..fp }, None).unwrap();
    assert!(fl.drift.dy.iter().all(|v| (v - 1.0).abs() < 1e-13));
    // outflow through the orifice = its length (mean exit speed 1); walls carry none
    let o = &f.boundary_outflow;
    assert!((o[4] - p.orifice).abs() < 1e-10 * p.orifice, "{o:?}");
    assert!(o[0].abs() < 1e-12 && o[1].abs() < 1e-12 && o[2].abs() < 1e-12);
    assert!((o[3] + p.orifice).abs() < 1e-9, "{o:?}");
}

#[test]
fn invalid_domains_are_named_errors() {
    let p = SiloParams { width: 20.0, height: 10.0, cell: 0.5, ..Default::default() };
    let good = silo_domain(&p);
    good.validate().unwrap();
    let name_of = |d: &Domain| match d.validate() {
        Err(SfrError::InvalidParameter { name, value, .. }) => format!("{name}: {value}"),
        Err(e) => format!("{e}"),
        Ok(()) => "ok".into(),
    };
    // no source
    let mut d = good.clone();
    d.bottom.iter_mut().for_each(|l| *l = 2);
    assert!(name_of(&d).contains("'orifice' has no face on the material"), "{}", name_of(&d));
    d.boundaries.pop();
    assert!(name_of(&d).contains("no spot source"), "{}", name_of(&d));
    // source painted on a wall's solid
    let mut d = good.clone();
    let g = d.grid;
    for i in 0..g.nx {
        if d.bottom[i] == 4 {
            d.region[g.idx(i, 0)] = 3; // floor solid
        }
    }
    assert!(name_of(&d).starts_with("source"), "{}", name_of(&d));
    // disconnected material (a wall across the silo): caught by the spot problem
    let mut d = good.clone();
    for i in 0..g.nx {
        d.region[g.idx(i, 8)] = 1;
    }
    d.validate().unwrap();
    let st = StressField { p: vec![1.0; g.len()], psi: vec![1.0; g.len()] };
    match solve_flow(&d, &st, &FlowParams::default(), None) {
        Err(SfrError::InvalidParameter { name: "mask", value, .. }) => {
            assert!(value.contains("disconnected"), "{value}")
        }
        other => panic!("{other:?}"),
    }
    // a free surface inside the grid
    let mut d = good.clone();
    for i in 0..g.nx {
        d.region[g.idx(i, g.ny - 1)] = 4;
    }
    assert!(name_of(&d).contains("borders the material"), "{}", name_of(&d));
    // bad labels and shapes
    let mut d = good.clone();
    d.region[0] = 9;
    assert!(name_of(&d).starts_with("region"));
    let mut d = good.clone();
    d.top.pop();
    assert!(name_of(&d).contains("top edge"));
    let mut d = good.clone();
    d.boundaries[1].name = "left wall".into();
    assert!(name_of(&d).starts_with("boundary name"));
    // coarse grid
    let coarse = FlowParams { spot_size: 0.8, ..Default::default() };
    match coarse.validate(&g) {
        Err(SfrError::InvalidParameter { name: "cell", .. }) => {}
        other => panic!("{other:?}"),
    }
}

#[test]
fn no_fluidisation_force_means_no_flow_and_tension_is_refused() {
    let p = SiloParams { width: 10.0, height: 10.0, cell: 0.5, ..Default::default() };
    let d = silo_domain(&p);
    let n = d.grid.len();
    let st = StressField { p: vec![1.0; n], psi: vec![1.0; n] };
    let f = solve_flow(&d, &st, &FlowParams { body: (0.0, 0.0), ..Default::default() }, None).unwrap();
    assert!(f.zero_drift && f.method == "none" && f.drift.undefined == n);
    assert!(f.u.1.iter().chain(&f.u_star.1).chain(&f.rho).all(|v| *v == 0.0));
    let neg = StressField { p: vec![-1.0; n], psi: vec![1.0; n] };
    match solve_flow(&d, &neg, &FlowParams::default(), None) {
        Err(SfrError::InvalidParameter { name: "p", .. }) => {}
        other => panic!("{other:?}"),
    }
}

#[test]
fn moving_wall_bath_enters_the_convolution() {
    // u* = 0 in the material next to a wall translating at (0, 1): the convolved u_y
    // in the first cells equals the kernel weight beyond the wall, and a rigid
    // rotation of material and every wall bath is returned unchanged.
    let g = Grid::new(40, 40, 0.25, -5.0, -5.0).unwrap();
    let d = Domain::rectangle(
        g,
        b("belt", BoundaryKind::Wall(WallMotion::Translating { vx: 0.0, vy: 1.0 })),
        b("right", BoundaryKind::Wall(WallMotion::Fixed)),
        b("bottom", BoundaryKind::SourceFlux(1.0)),
        b("top", BoundaryKind::Absorbing),
    );
    let z = vec![0.0; g.len()];
    let (_, uy) = d.convolve((&z, &z), Kernel::Disk, 3.0).unwrap();
    let mid = g.idx(0, 20);
    assert!(uy[mid] > 0.2 && uy[mid] < 0.6, "{}", uy[mid]);
    assert!(uy[g.idx(20, 20)].abs() < 1e-12);
    let rot = WallMotion::Rotating { omega: 0.7, cx: 0.3, cy: -0.2 };
    let mut all = d.clone();
    for bd in all.boundaries.iter_mut() {
        bd.kind = BoundaryKind::Wall(rot);
    }
    let fx: Vec<f64> = (0..g.len()).map(|k| rot.velocity(g.xc(k % 40), g.yc(k / 40)).0).collect();
    let fy: Vec<f64> = (0..g.len()).map(|k| rot.velocity(g.xc(k % 40), g.yc(k / 40)).1).collect();
    let (cx, cy) = all.convolve((&fx, &fy), Kernel::Gaussian, 3.0).unwrap();
    for k in 0..g.len() {
        assert!((cx[k] - fx[k]).abs() < 1e-10 && (cy[k] - fy[k]).abs() < 1e-10);
    }
}

/// Issue 15 items 5 and 6: with a density source the inflow is counted as injected
/// (the balance is round-off relative to it), and the run is scaled internally: any
/// finite strength gives raw numbers proportional to it, never NaN; a raw number
/// beyond the float range is refused naming the step.
#[test]
fn transient_density_source_balance_and_extreme_strengths() {
    let p = SiloParams { width: 16.0, height: 16.0, cell: 0.5, ..Default::default() };
    let mat = MohrCoulomb::from_degrees(30.0).unwrap();
    let fp = FlowParams { solver: SolverChoice::Direct, ..Default::default() };
    for scheme in [TimeScheme::ImplicitEuler, TimeScheme::PeacemanRachford] {
        let mut reference: Option<Vec<f64>> = None;
        for (q, density) in [(1.0, true), (1e-310, true), (1e200, true), (1e300, true), (1e200, false)] {
            let mut d = silo_domain(&p);
            d.boundaries[4].kind = if density { BoundaryKind::SourceDensity(q) } else { BoundaryKind::SourceFlux(q) };
            let st = active_silo(&d.grid, &mat, p.height).unwrap();
            let run = run_transient(&d, &st, &fp, 0.5, 20, 20, None, scheme).unwrap();
            let mut worst = 0.0f64;
            let mut prev = 0.0;
            for s in 0..run.times.len() {
                assert!(run.injected[s] > 0.0 && run.residuals[s].is_finite(), "{scheme:?} {q:e}");
                let bal = (run.totals[s] - prev) - (run.injected[s] - run.exited[s]);
                worst = worst.max(bal.abs() / run.injected[s]);
                prev = run.totals[s];
            }
            eprintln!("transient {scheme:?} density={density} q = {q:e}: balance {worst:e}");
            if q >= 1e-300 {
                assert!(worst < 1e-11, "{scheme:?} {q:e}: {worst:e}");
            }
            if density {
                let snap: Vec<f64> = run.snapshots[0].1.iter().map(|r| r / q).collect();
                match &reference {
                    None => reference = Some(snap),
                    Some(r) if q >= 1e-300 => {
                        assert!(r.iter().zip(&snap).all(|(a, b)| (a - b).abs() <= 1e-13 * a.abs()), "{q:e}")
                    }
                    Some(_) => {}
                }
            }
        }
        let mut d = silo_domain(&p);
        d.boundaries[4].kind = BoundaryKind::SourceFlux(f64::MAX);
        let st = active_silo(&d.grid, &mat, p.height).unwrap();
        match run_transient(&d, &st, &fp, 0.5, 20, 20, None, scheme) {
            Err(e @ SfrError::InvalidParameter { name: "source strength", .. }) => {
                assert!(e.to_string().contains("time step"), "{e}")
            }
            other => panic!("{other:?}"),
        }
    }
}

/// Issue 15 item 1 through the general pipeline: a density source on the floor and
/// walls elsewhere (the issue's reproducer: it returned with scale 3e9) is refused.
#[test]
fn density_source_without_sink_is_refused() {
    let g = Grid::new(40, 40, 0.5, 0.0, 0.0).unwrap();
    let w = || b("wall", BoundaryKind::Wall(WallMotion::Fixed));
    let mut d = Domain::rectangle(
        g,
        w(),
        b("r", BoundaryKind::Wall(WallMotion::Fixed)),
        b("src", BoundaryKind::SourceDensity(1.0)),
        b("t", BoundaryKind::Wall(WallMotion::Fixed)),
    );
    let st = StressField {
        p: (0..g.len()).map(|k| (20.0 - g.yc(k / 40)) / 1.5).collect(),
        psi: vec![std::f64::consts::FRAC_PI_2; g.len()],
    };
    match solve_flow(&d, &st, &FlowParams::default(), None) {
        Err(SfrError::Singular(m)) => assert!(m.contains("no net spot flux through the sources"), "{m}"),
        other => panic!("{other:?}"),
    }
    let dr = domain_drift(&d, &st, &FlowParams::default(), None).unwrap();
    assert!(dr.dy[0] == 1.0 && dr.dx[0] > 0.0 && dr.dx[0] < 1e-16, "{} {}", dr.dx[0], dr.dy[0]);
    // an outflow on the left, where the drift (4e-17, 1) never points
    // out: refused before the solve; on the right, where it points out at round-off
    // level: refused by the balance check after the solve
    for side in [0, 1] {
        let mut o = d.clone();
        o.boundaries[side].kind = BoundaryKind::Outflow;
        match solve_flow(&o, &st, &FlowParams::default(), None) {
            Err(SfrError::Singular(m)) | Err(SfrError::Solver(m)) => {
                eprintln!("outflow on side {side}: {m}");
                assert!(m.contains("no sink is reached") || m.contains("sink"), "{m}")
            }
            other => panic!("{other:?}"),
        }
    }
    // an absorbing top: a valid flow whose boundary outflows sum to zero
    d.boundaries[3].kind = BoundaryKind::Absorbing;
    let f = solve_flow(&d, &st, &FlowParams::default(), None).unwrap();
    let net: f64 = f.boundary_outflow.iter().sum();
    assert!(net.abs() < 1e-10 * f.boundary_outflow[2].abs(), "{:?}", f.boundary_outflow);
}

#[test]
fn transient_from_empty_converges_and_balances() {
    let p = SiloParams { width: 20.0, height: 20.0, cell: 0.5, ..Default::default() };
    let d = silo_domain(&p);
    let mat = MohrCoulomb::from_degrees(30.0).unwrap();
    let st = active_silo(&d.grid, &mat, p.height).unwrap();
    let fp = FlowParams { solver: SolverChoice::Direct, ..Default::default() };
    let (bcs, mask) = d.spot_conditions();
    let dr = domain_drift(&d, &st, &fp, None).unwrap();
    let prob = SpotProblem {
        grid: &d.grid,
        dx: &dr.dx,
        dy: &dr.dy,
        spot_size: 3.0,
        bcs: &bcs,
        scheme: fp.scheme,
        mask: Some(&mask),
    };
    let steady = solve_spot(&prob, SolverChoice::Direct).unwrap().rho;
    for scheme in [TimeScheme::ImplicitEuler, TimeScheme::PeacemanRachford] {
        let run = run_transient(&d, &st, &fp, 1.0, 80, 20, None, scheme).unwrap();
        let mut worst = 0.0f64;
        let mut prev = 0.0;
        for s in 0..run.times.len() {
            let bal = (run.totals[s] - prev) - (run.injected[s] - run.exited[s]);
            worst = worst.max(bal.abs() / run.injected[s]);
            prev = run.totals[s];
        }
        let last = &run.snapshots.last().unwrap().1;
        let m = steady.iter().fold(0.0f64, |a, v| a.max(*v));
        let err = last.iter().zip(&steady).fold(0.0f64, |a, (x, y)| a.max((x - y).abs())) / m;
        eprintln!("transient (domain, {scheme:?}): spot balance {worst:e}, distance to steady after t = 80: {err:e}");
        assert!(worst < 1e-11 && err < 1e-6, "{worst:e} {err:e}");
        assert_eq!(run.snapshots.len(), 4);
    }
}

/// An orifice whose edges fall inside bottom faces: the cut faces inject their share,
/// the orifice's outflow is its exact width, the walls carry none, the flow stays
/// symmetric, and a density source on the same silo takes the faces at least half inside.
#[test]
fn cut_orifice_faces_inject_their_share_and_the_outflow_is_the_exact_width() {
    let p = SiloParams { width: 20.0, height: 16.0, orifice: 4.3, ..Default::default() };
    let d = p.domain().unwrap();
    // edges at +-2.15 in faces [2.0, 2.5] and [-2.5, -2.0]: 0.3 of each is orifice
    assert_eq!(d.cut.len(), 2, "{:?}", d.cut);
    for c in &d.cut {
        assert_eq!((c.side, c.source), (Side::Bottom, 4));
        assert!((c.share - 0.3).abs() < 1e-12, "{c:?}");
        assert_eq!(d.bottom[c.face], 2, "a face less than half orifice is labelled floor");
    }
    let (bcs, _) = d.spot_conditions();
    for c in &d.cut {
        assert!(matches!(bcs.bottom[c.face], crate::spot::FaceBc::Flux(q) if (q - 0.3).abs() < 1e-12));
    }
    let s = solve_silo(&p).unwrap();
    let out = &s.flow.boundary_outflow;
    assert!((out[4] - 4.3).abs() < 1e-10, "{out:?}");
    assert!(out[0].abs() < 1e-12 && out[1].abs() < 1e-12 && out[2].abs() < 1e-12, "{out:?}");
    let g = d.grid;
    for j in 0..g.ny {
        for i in 0..g.nx {
            let (a, m) = (g.idx(i, j), g.idx(g.nx - 1 - i, j));
            assert!((s.flow.u.1[a] - s.flow.u.1[m]).abs() < 1e-10);
        }
    }
    // the same orifice as a density source: the cut faces are walls (labels decide)
    let pd = SiloParams { source: BoundaryKind::SourceDensity(1.0), ..p };
    let (bd, _) = pd.domain().unwrap().spot_conditions();
    assert_eq!(bd.bottom.iter().filter(|b| matches!(b, crate::spot::FaceBc::Dirichlet(_))).count(), 8);
    let sd = solve_silo(&pd).unwrap();
    assert!((sd.flow.boundary_outflow[4] - 4.3).abs() < 1e-10, "{:?}", sd.flow.boundary_outflow);
}

#[test]
fn invalid_cut_faces_are_named_errors() {
    let p = SiloParams { width: 20.0, height: 16.0, orifice: 4.3, ..Default::default() };
    let good = p.domain().unwrap();
    good.validate().unwrap();
    type Edit = fn(&mut CutFace);
    let cases: [(Edit, &str); 4] = [
        (|c| c.share = 0.0, "cut share"),
        (|c| c.share = f64::NAN, "cut share"),
        (|c| c.source = 2, "cut source"),
        (|c| c.face = 1000, "cut face"),
    ];
    for (edit, name) in cases {
        let mut d = good.clone();
        edit(&mut d.cut[0]);
        match d.validate() {
            Err(SfrError::InvalidParameter { name: n, .. }) => assert_eq!(n, name),
            other => panic!("{name}: {other:?}"),
        }
    }
    let mut d = good.clone();
    d.cut.push(d.cut[0]);
    assert!(matches!(d.validate(), Err(SfrError::InvalidParameter { name: "cut face", .. })));
}

/// The rectangle's fast convolution fill gives the general fill's values exactly, with
/// walls at rest, a moving wall and void sides.
#[test]
fn rectangle_convolution_equals_the_general_fill() {
    let g = Grid::new(24, 18, 0.5, -6.0, 0.0).unwrap();
    let d = Domain::rectangle(
        g,
        b("left", BoundaryKind::Wall(WallMotion::Fixed)),
        b("right", BoundaryKind::Wall(WallMotion::Translating { vx: 0.3, vy: -1.0 })),
        b("floor", BoundaryKind::SourceFlux(1.0)),
        b("top", BoundaryKind::Absorbing),
    );
    let ux: Vec<f64> = (0..g.len()).map(|k| (k as f64 * 0.37).sin()).collect();
    let uy: Vec<f64> = (0..g.len()).map(|k| (k as f64 * 0.11).cos()).collect();
    for kernel in [Kernel::Disk, Kernel::Gaussian] {
        let fast = d.convolve_by((&ux, &uy), kernel, 3.0, true).unwrap();
        let general = d.convolve_by((&ux, &uy), kernel, 3.0, false).unwrap();
        assert_eq!(fast, general, "{kernel:?}");
    }
}
