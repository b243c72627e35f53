use super::walker::{floor, CellMap, Move, Stepper};
use super::*;
use crate::domain::{Boundary, Domain, WallMotion};
use crate::drift::DriftField;
use crate::error::SfrError;
use crate::mesh::BoundaryKind;
use crate::mesh::Grid;
use crate::presets::solve_silo;
use crate::presets::SiloParams;
use crate::spot::FaceBc;
use crate::velocity::Kernel;

fn small() -> SiloParams {
    SiloParams { width: 16.0, height: 16.0, orifice: 4.0, cell: 0.5, ..Default::default() }
}

#[test]
fn rng_streams_are_uniform_and_normal() {
    let mut r = Rng::stream(7, 3);
    let n = 200_000;
    let (mut m, mut v, mut m4) = (0.0, 0.0, 0.0);
    for _ in 0..n {
        let z = r.normal();
        m += z;
        v += z * z;
        m4 += z * z * z * z;
    }
    let (m, v, m4) = (m / n as f64, v / n as f64, m4 / n as f64);
    assert!(m.abs() < 5.0 / (n as f64).sqrt(), "{m}");
    assert!((v - 1.0).abs() < 5.0 * (2.0 / n as f64).sqrt(), "{v}");
    assert!((m4 - 3.0).abs() < 5.0 * (96.0 / n as f64).sqrt(), "{m4}");
    let a: Vec<u64> = (0..4).map(|_| Rng::stream(7, 3).next_u64()).collect();
    assert!(a.iter().all(|&x| x == a[0]));
    assert_ne!(Rng::stream(7, 3).next_u64(), Rng::stream(7, 4).next_u64());
    assert_ne!(Rng::stream(7, 3).next_u64(), Rng::stream(8, 3).next_u64());
}

/// The ziggurat's normals against the exact normal law: the shares beyond |z| = a for
/// a = 0.25, 0.5, ..., 4.5 (through the layers' rectangles, their wedges and the tail
/// beyond R = 3.654) within 5 binomial standard deviations of erfc(a/sqrt 2), and the
/// two signs equally likely.
#[test]
fn ziggurat_normals_follow_the_normal_law() {
    // erfc(a / sqrt 2), a = k/4, k = 1..18
    const TAIL: [f64; 18] = [
        0.802_587_348_634_152_6,
        0.617_075_077_451_973_8,
        0.453_254_704_753_736_4,
        0.317_310_507_862_914_15,
        0.211_299_547_333_710_56,
        0.133_614_402_537_716_17,
        0.080_118_313_727_634_19,
        0.045_500_263_896_358_44,
        0.024_448_945_310_089_41,
        0.012_419_330_651_552_278,
        0.005_959_526_470_109_114_5,
        0.002_699_796_063_260_191_3,
        0.001_154_050_084_781_534_7,
        0.000_465_258_158_071_050_1,
        0.000_176_834_570_401_608_1,
        6.334_248_366_623_993e-5,
        2.137_705_154_986_886e-5,
        6.795_346_249_460_123e-6,
    ];
    let n = 4_000_000usize;
    let mut r = Rng::stream(13, 2);
    let (mut beyond, mut neg) = ([0usize; 18], 0usize);
    for _ in 0..n {
        let z = r.normal();
        neg += usize::from(z < 0.0);
        let k = ((z.abs() * 4.0) as usize).min(18);
        beyond.iter_mut().take(k).for_each(|b| *b += 1);
    }
    for (k, (&c, &p)) in beyond.iter().zip(&TAIL).enumerate() {
        let sd = (n as f64 * p * (1.0 - p)).sqrt();
        assert!(
            (c as f64 - n as f64 * p).abs() < 5.0 * sd,
            "|z| > {}: {c} against {:.1}",
            (k + 1) as f64 / 4.0,
            n as f64 * p
        );
    }
    assert!((neg as f64 - 0.5 * n as f64).abs() < 5.0 * (0.25 * n as f64).sqrt(), "{neg} negative of {n}");
}

/// The walk's own floor and cell lookups are bit-identical to `f64::floor` and the
/// division by `h` they replace (power-of-two cells multiply, others divide).
#[test]
fn fast_floor_and_cell_lookups_are_exact() {
    let mut r = Rng::stream(5, 1);
    let mut vals = vec![0.0, -0.0, 0.5, -0.5, 1.0, -1.0, 2.5, -2.5, 1e-300, -1e-300, 4.1e15, -4.1e15, 1e300, -1e300];
    vals.extend((0..10_000).map(|_| (r.uniform() - 0.5) * 10f64.powi((r.uniform() * 40.0) as i32 - 20)));
    for v in vals {
        assert_eq!(floor(v).to_bits(), v.floor().to_bits(), "floor({v:e})");
    }
    for h in [0.5, 0.25, 1.0, 0.3, 1.0 / 3.0, 0.7] {
        let g = Grid::new(40, 30, h, -1.3, 0.7).unwrap();
        let c = CellMap::new(&g);
        for _ in 0..2000 {
            let (x, y) = (-2.0 + 50.0 * h * r.uniform(), -1.0 + 40.0 * h * r.uniform());
            assert_eq!(c.per_h(x - g.x0).to_bits(), ((x - g.x0) / g.h).to_bits(), "h = {h}, x = {x}");
            let i = (((x - g.x0) / g.h).floor().max(0.0) as usize).min(g.nx - 1);
            let j = (((y - g.y0) / g.h).floor().max(0.0) as usize).min(g.ny - 1);
            assert_eq!(c.cell(x, y), g.idx(i, j));
        }
    }
}

/// Free walk (no boundary reached) has mean L_s d and variance L_s² per axis per step.
#[test]
fn step_moments_match_the_spot_equation() {
    let g = Grid::new(400, 400, 1.0, -200.0, -200.0).unwrap();
    let mut domain = open_box(g, BoundaryKind::Absorbing);
    domain.bottom[0] = 4;
    let drift = DriftField { dx: vec![0.6; g.len()], dy: vec![0.8; g.len()], undefined: 0 };
    let dom = SpotDomain::from_domain(&domain, &drift, 3.0, Kernel::Disk).unwrap();
    let st = Stepper::new(&dom, 4);
    let mut rng = Rng::stream(1, 1);
    let n = 100_000;
    let (mut sx, mut sy, mut sxx, mut syy, mut sxy) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for _ in 0..n {
        let (mut x, mut y) = (0.0, 0.0);
        for _ in 0..4 {
            match st.step(&mut rng, x, y, &mut |_s| {}, &mut None) {
                Move::Alive(a, b) => {
                    x = a;
                    y = b;
                }
                Move::Absorbed => panic!("absorbed far from the faces"),
            }
        }
        sx += x;
        sy += y;
        sxx += x * x;
        syy += y * y;
        sxy += x * y;
    }
    let nf = n as f64;
    let (mx, my) = (sx / nf, sy / nf);
    let (vx, vy, cxy) = (sxx / nf - mx * mx, syy / nf - my * my, sxy / nf - mx * my);
    let se = 3.0 / nf.sqrt();
    assert!((mx - 1.8).abs() < 5.0 * se && (my - 2.4).abs() < 5.0 * se, "{mx} {my}");
    let sev = 9.0 * (2.0 / nf).sqrt();
    assert!((vx - 9.0).abs() < 5.0 * sev && (vy - 9.0).abs() < 5.0 * sev && cxy.abs() < 5.0 * sev, "{vx} {vy} {cxy}");
}

/// Wall rule: reflection keeps walkers inside; source rule: the walk starts on the
/// source face; with walls all round except an absorbing top every walk is absorbed
/// through the top.
#[test]
fn wall_and_source_rules() {
    let p = small();
    let dom = SpotDomain::silo(&p).unwrap();
    let st = Stepper::new(&dom, 2);
    for id in 0..2000u64 {
        let mut rng = Rng::stream(5, id);
        let (mut x, mut y) = dom.sample_source(&mut rng);
        assert!(y == 0.0 && x.abs() <= 0.5 * p.orifice, "source point ({x}, {y})");
        let mut left_top = false;
        for _ in 0..100_000 {
            let mut segs = Vec::new();
            match st.step(&mut rng, x, y, &mut |s| segs.push(s), &mut None) {
                Move::Alive(a, b) => {
                    assert!(dom.contains(a, b), "escaped to ({a}, {b})");
                    x = a;
                    y = b;
                }
                Move::Absorbed => {
                    // the last segment ends on the top face (or the bridge fired near it)
                    let e = segs.last().map(|s| s.b).unwrap_or((x, y));
                    assert!(e.1 > p.height - 6.0 * 3.0 / 2f64.sqrt(), "absorbed at y = {}", e.1);
                    left_top = true;
                    break;
                }
            }
            for s in &segs {
                assert!(dom.contains(s.a.0, s.a.1) && dom.contains(s.b.0, s.b.1));
            }
        }
        assert!(left_top);
    }
}

/// Bit-identical results at 1 and 2 threads.
#[test]
fn deterministic_across_thread_counts() {
    let dom = SpotDomain::silo(&small()).unwrap();
    let wp = WalkParams { seed: 11, ..Default::default() };
    let run = |t: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(t)
            .build()
            .unwrap()
            .install(|| run_ensemble(&dom, 3 * BATCH + 17, &wp, true).unwrap())
    };
    let (a, b) = (run(1), run(2));
    assert_eq!(a.rho, b.rho);
    assert_eq!(a.u_star, b.u_star);
    assert_eq!(a.u, b.u);
    assert_eq!(a.substeps, b.substeps);
    let c = run_ensemble(&dom, 3 * BATCH + 17, &WalkParams { seed: 12, ..wp }, false).unwrap();
    assert_ne!(a.rho, c.rho);
    // the batches' integer face counts moved into the totals every 50 crossings
    let f = ensemble::run_ensemble_flushing(&dom, 3 * BATCH + 17, &wp, true, 50).unwrap();
    assert_eq!(a.u_star, f.u_star);
    assert_eq!(a.faces.ux, f.faces.ux);
    assert_eq!(a.rho, f.rho);
}

/// Mass balance of the walks: the binned mean displacement through every horizontal
/// section is the orifice outflow w_o (up to the statistical error), and the spot
/// density converges to the continuum's.
#[test]
fn silo_matches_continuum() {
    let p = small();
    let dom = SpotDomain::silo(&p).unwrap();
    let cont = solve_silo(&p).unwrap();
    let r = run_ensemble(&dom, 20_000, &WalkParams { seed: 3, substeps: 8, ..Default::default() }, true).unwrap();
    assert_eq!(r.truncated, 0);
    // measured: rho 0.036, u_y 0.016 (noise ~ N^-1/2 plus an O(1/substeps) bias in u)
    let e_rho = relative_l2(&r.rho, &cont.flow.rho, &[]).unwrap();
    let e_u = relative_l2(&r.u.1, &cont.flow.u.1, &[]).unwrap();
    assert!(e_rho < 0.06, "rho error {e_rho}");
    assert!(e_u < 0.04, "u error {e_u}");
    let g = r.grid;
    // every walk enters through the orifice and leaves through the top: the net
    // face crossings telescope, so u* is divergence-free in every cell to round-off
    let umax = r.faces.uy.iter().fold(0.0f64, |a, b| a.max(b.abs()));
    assert!(r.faces.divergence(&g).iter().all(|d| d.abs() < 1e-9 * umax));
    // and carries the outflow w_o through every section (up to the statistics)
    for f in r.faces.section_fluxes(&g) {
        assert!((f + p.orifice).abs() < 0.02 * p.orifice, "section flux {f}");
    }
}

/// Shear geometry: the heap as a periodic layer. The stationary spot density decays
/// into the depth with the paper's length `lambda` (4.58 d at L_s = 3 d, phi = 30°),
/// matches the 1D continuum profile, and the tangential flux obeys
/// `u*_t = -L_s d_t rho` row by row; the normal flux vanishes (zero-flux ends).
#[test]
fn heap_layer_matches_continuum() {
    let (depth, width, cell) = (12.0, 6.0, 0.5);
    let dom = SpotDomain::heap(30.0, 3.0, depth, width, cell).unwrap();
    let r = run_stationary(&dom, 4000, 60, 200, &WalkParams { substeps: 2, seed: 1, ..Default::default() }).unwrap();
    assert_eq!(r.absorbed, 0);
    let g = r.grid;
    let rows: Vec<f64> = (0..g.ny).map(|j| (0..g.nx).map(|i| r.rho[g.idx(i, j)]).sum::<f64>() / g.nx as f64).collect();
    let ux: Vec<f64> =
        (0..g.ny).map(|j| (0..g.nx).map(|i| r.u_star.0[g.idx(i, j)]).sum::<f64>() / g.nx as f64).collect();
    // depth of row j (from the surface): depth - (j + 1/2) h
    let (prof, lam_c) = crate::oned::heap(30.0, 3.0, depth, cell, crate::spot::FluxScheme::ScharfetterGummel).unwrap();
    let mc: Vec<f64> = (0..g.ny).rev().map(|j| rows[j]).collect();
    let s_mc: Vec<f64> = (0..g.ny).rev().map(|j| -g.yc(j)).collect();
    let lam = crate::oned::fit_decay(&s_mc, &mc).unwrap();
    let lam_exact = crate::oned::heap_decay_length(30.0, 3.0).unwrap();
    assert!((lam - lam_exact).abs() < 0.05 * lam_exact, "lambda MC {lam} exact {lam_exact} 1D {lam_c}");
    let cont = &prof.rho[1..=g.ny];
    let (a, b): (f64, f64) = (mc.iter().sum(), cont.iter().sum());
    let shape_mc: Vec<f64> = mc.iter().map(|v| v / a).collect();
    let shape_c: Vec<f64> = cont.iter().map(|v| v / b).collect();
    let e = relative_l2(&shape_mc, &shape_c, &[]).unwrap();
    assert!(e < 0.03, "heap rho shape error {e}");
    // tangential flux: the depth integral is exact in expectation (the x motion is
    // free); row by row, crossings are binned by the straight chord of the substep,
    // which shifts them away from the reflecting faces within ~sigma = L_s/sqrt(n)
    // (measured: rows 1 h from a face 0.5-0.6, bulk 0.97-1.07 at n = 2)
    let dxh = dom.dx[0];
    let total: f64 = ux.iter().sum::<f64>() / (-3.0 * dxh * rows.iter().sum::<f64>());
    assert!((total - 1.0).abs() < 0.03, "integrated u*_x / (-L_s d_x rho) = {total}");
    let sigma = 3.0 / 2f64.sqrt();
    for j in 0..g.ny {
        let dist = (g.yc(j) + depth).min(-g.yc(j));
        if dist > 1.5 * sigma && rows[j] > 0.1 * rows[g.ny - 1] {
            let ratio = ux[j] / (-3.0 * dxh * rows[j]);
            assert!((ratio - 1.0).abs() < 0.12, "row {j}: u*_x / (-L_s d_x rho) = {ratio}");
        }
    }
    let jy_max = r.faces.uy.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let jx_max = r.faces.ux.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    assert!(jy_max < 0.1 * jx_max, "normal flux {jy_max} vs tangential {jx_max}");
    println!("heap: lambda MC {lam:.3} exact {lam_exact:.3} 1D fit {lam_c:.3}; rho shape L2 {e:.4}; integrated flux ratio {total:.4}");
}

#[test]
fn bad_parameters() {
    let dom = SpotDomain::silo(&small()).unwrap();
    assert!(matches!(
        run_ensemble(&dom, 0, &WalkParams::default(), false),
        Err(SfrError::InvalidParameter { name: "n_spots", .. })
    ));
    assert!(matches!(
        run_ensemble(&dom, 10, &WalkParams { substeps: 0, ..Default::default() }, false),
        Err(SfrError::InvalidParameter { name: "substeps", .. })
    ));
    let dp = DrainParams {
        steps: 1,
        substeps: 1,
        spot_volume: -1.0,
        tracers: vec![],
        record_every: 1,
        release: 0,
        seed: 0,
        rule: Default::default(),
    };
    assert!(matches!(run_drain(&dom, &dp), Err(SfrError::InvalidParameter { name: "spot_volume", .. })));
    let dp = DrainParams { spot_volume: 0.2, tracers: vec![(0.0, -1.0)], ..dp };
    assert!(matches!(run_drain(&dom, &dp), Err(SfrError::InvalidParameter { name: "tracer", .. })));
    let sp = SiloParams { source: BoundaryKind::SourceDensity(1.0), ..small() };
    assert!(matches!(SpotDomain::silo(&sp), Err(SfrError::InvalidParameter { name: "source", .. })));
    // a closed box with a source: spots never leave
    let g = Grid::new(4, 4, 1.0, 0.0, 0.0).unwrap();
    let z = DriftField { dx: vec![0.0; 16], dy: vec![0.0; 16], undefined: 16 };
    let mut closed = open_box(g, BoundaryKind::Wall(WallMotion::Fixed));
    closed.bottom[1] = 4;
    assert!(matches!(SpotDomain::from_domain(&closed, &z, 3.0, Kernel::Disk), Err(SfrError::Singular(_))));
    // no source at all: the domain itself is refused
    let wall = || Boundary { name: "wall".into(), kind: BoundaryKind::Wall(WallMotion::Fixed) };
    let mut walls = Domain::rectangle(g, wall(), wall(), wall(), wall());
    walls.boundaries.truncate(1);
    (walls.right, walls.bottom, walls.top) = (vec![0; 4], vec![0; 4], vec![0; 4]);
    assert!(matches!(SpotDomain::from_domain(&walls, &z, 3.0, Kernel::Disk), Err(SfrError::Singular(_))));
    // a prescribed density has no injection rule
    let mut dens = open_box(g, BoundaryKind::Absorbing);
    dens.boundaries[4].kind = BoundaryKind::SourceDensity(1.0);
    dens.bottom[1] = 4;
    assert!(matches!(
        SpotDomain::from_domain(&dens, &z, 3.0, Kernel::Disk),
        Err(SfrError::InvalidParameter { name: "boundary spot density", .. })
    ));
    // the drift must be on the domain's grid
    let short = DriftField { dx: vec![0.0; 15], dy: vec![0.0; 15], undefined: 0 };
    let mut ok = open_box(g, BoundaryKind::Absorbing);
    ok.bottom[1] = 4;
    assert!(SpotDomain::from_domain(&ok, &z, 3.0, Kernel::Disk).is_ok());
    assert!(matches!(SpotDomain::from_domain(&ok, &short, 3.0, Kernel::Disk), Err(SfrError::Shape(_))));
    // strengths whose total or its inverse leave the float range
    for q in [f64::MAX, 1e-320] {
        let mut strong = ok.clone();
        strong.boundaries[4].kind = BoundaryKind::SourceFlux(q);
        strong.bottom[2] = 4;
        assert!(matches!(
            SpotDomain::from_domain(&strong, &z, 3.0, Kernel::Disk),
            Err(SfrError::InvalidParameter { name: "source strength", .. })
        ));
    }
    let mut tiny = ok.clone();
    tiny.boundaries[4].kind = BoundaryKind::SourceFlux(1e-300);
    let t = SpotDomain::from_domain(&tiny, &z, 3.0, Kernel::Disk).unwrap();
    assert!((t.free_volume_rate() - 1.0).abs() < 1e-12, "{}", t.free_volume_rate());
}

/// A rectangle of material with the same kind on all four sides and a flux source
/// (index 4, on no face yet).
fn open_box(g: Grid, side: BoundaryKind) -> Domain {
    let named = |name: &str, kind| Boundary { name: name.into(), kind };
    let mut d =
        Domain::rectangle(g, named("left", side), named("right", side), named("bottom", side), named("top", side));
    d.boundaries.push(named("source", BoundaryKind::SourceFlux(1.0)));
    d
}

/// Cells outside the material (a staircase wall inside the grid) are refused, naming
/// the missing feature, rather than walked through.
#[test]
fn masked_domains_are_refused() {
    let p = small();
    let mut d = p.domain().unwrap();
    let (_, _, drift, _) = crate::presets::silo_problem(&p).unwrap();
    let g = d.grid;
    d.region[g.idx(0, g.ny - 1)] = 1; // beyond the left wall
    d.validate().unwrap();
    match SpotDomain::from_domain(&d, &drift, p.spot_size, p.kernel) {
        Err(SfrError::InvalidParameter { name: "domain", value, allowed }) => {
            assert!(value.contains("1 cells outside the material"), "{value}");
            assert!(allowed.contains("not implemented"), "{allowed}");
        }
        other => panic!("{other:?}"),
    }
}

/// Moving walls: the ensemble's `u` adds the wall baths exactly as `Domain::convolve`
/// does (the same walks with the walls at rest differ by the convolution of `u* = 0`),
/// and the drain, whose tracers only spots move, refuses them.
#[test]
fn moving_wall_baths_are_the_continuum_s() {
    let p = small();
    let rest = p.domain().unwrap();
    let (_, _, drift, _) = crate::presets::silo_problem(&p).unwrap();
    let mut moving = rest.clone();
    moving.boundaries[0].kind = BoundaryKind::Wall(WallMotion::Translating { vx: 0.3, vy: -0.7 });
    moving.boundaries[2].kind = BoundaryKind::Wall(WallMotion::Rotating { omega: 0.05, cx: 1.0, cy: 4.0 });
    let (a, b) = (
        SpotDomain::from_domain(&rest, &drift, p.spot_size, p.kernel).unwrap(),
        SpotDomain::from_domain(&moving, &drift, p.spot_size, p.kernel).unwrap(),
    );
    assert!(a.bath.is_none() && b.bath.is_some());
    assert_eq!(a.norm, b.norm);
    let wp = WalkParams { seed: 2, substeps: 2, ..Default::default() };
    let (ra, rb) = (run_ensemble(&a, 700, &wp, true).unwrap(), run_ensemble(&b, 700, &wp, true).unwrap());
    assert_eq!(ra.rho, rb.rho);
    let g = rest.grid;
    let zero = vec![0.0; g.len()];
    let (cx, cy) = moving.convolve((&zero, &zero), p.kernel, p.spot_size).unwrap();
    let scale = cx.iter().chain(&cy).fold(0.0f64, |m, v| m.max(v.abs()));
    assert!(scale > 0.1);
    for k in 0..g.len() {
        assert!((rb.u.0[k] - ra.u.0[k] - cx[k]).abs() < 1e-12 * scale, "u_x at {k}");
        assert!((rb.u.1[k] - ra.u.1[k] - cy[k]).abs() < 1e-12 * scale, "u_y at {k}");
    }
    let dp = DrainParams {
        steps: 1,
        substeps: 1,
        spot_volume: 0.2,
        tracers: vec![],
        record_every: 1,
        release: 0,
        seed: 0,
        rule: Default::default(),
    };
    assert!(matches!(run_drain(&b, &dp), Err(SfrError::InvalidParameter { name: "domain", .. })));
    assert!(run_drain(&a, &dp).is_ok());
}

#[test]
fn drain_is_deterministic_and_tracers_fall() {
    let p = small();
    let dom = SpotDomain::silo(&p).unwrap();
    let tracers: Vec<(f64, f64)> = (0..40).map(|k| (-4.0 + 0.2 * k as f64, 6.0)).collect();
    let dp = DrainParams {
        steps: 30,
        substeps: 2,
        spot_volume: 0.3,
        tracers,
        record_every: 10,
        release: 0,
        seed: 9,
        rule: Default::default(),
    };
    let run = |t: usize| {
        rayon::ThreadPoolBuilder::new().num_threads(t).build().unwrap().install(|| run_drain(&dom, &dp).unwrap())
    };
    let (a, b) = (run(1), run(2));
    assert_eq!(a.positions, b.positions);
    assert_eq!(a.times, vec![0.0, 10.0, 20.0, 30.0]);
    let nt = dp.tracers.len();
    let last = &a.positions[3 * 2 * nt..];
    let mean_dy: f64 = (0..nt).map(|k| last[2 * k + 1] - 6.0).sum::<f64>() / nt as f64;
    assert!(mean_dy < -0.5, "tracers above the orifice must fall: {mean_dy}");
}

/// The silo's walk through its labelled domain has the inputs of the former
/// construction from the preset's own pieces, field by field, on aligned orifices
/// (grid, drift, spot conditions, `N = w*chi` from the silo's void mask, sources,
/// scale), so its walks are bit-identical to it (checked against the former path before
/// it was removed); the domain's convolution mask is the silo's void mask.
/// The silo's convolution rule written out independently of the domain labels (the
/// former preset's mask, kept as the test's oracle): 1 on the material and beyond the
/// side walls and the floor, 0 below the orifice (cells whose centre is in it) and above
/// the free surface.
fn silo_void_mask(p: &SiloParams, g: &crate::mesh::Grid, m: usize) -> Vec<f64> {
    let (nxe, nye) = (g.nx + 2 * m, g.ny + 2 * m);
    let mut chi = vec![0.0; nxe * nye];
    for je in 0..m + g.ny {
        for ie in 0..nxe {
            let inside_x = ie >= m && ie < m + g.nx;
            let below_orifice = je < m && inside_x && p.in_orifice(g.x0 + (ie as f64 - m as f64 + 0.5) * g.h);
            if !below_orifice {
                chi[je * nxe + ie] = 1.0;
            }
        }
    }
    chi
}

#[test]
fn silo_from_domain_has_the_preset_s_inputs() {
    for p in [
        small(),
        SiloParams { width: 20.0, height: 12.0, orifice: 6.0, cell: 0.25, ..Default::default() },
        SiloParams { kernel: Kernel::Gaussian, top: BoundaryKind::Outflow, ..small() },
        SiloParams { width: 12.0, height: 10.0, orifice: 3.0, cell: 0.5, spot_size: 2.0, ..Default::default() },
    ] {
        let dom = SpotDomain::silo(&p).unwrap();
        let (g, _, drift, bcs, _) = crate::presets::silo_system(&p).unwrap();
        let k = crate::velocity::DiscreteKernel::new(p.kernel, p.spot_size, g.h).unwrap();
        let chi = silo_void_mask(&p, &g, k.m);
        assert_eq!(p.domain().unwrap().convolution_field(k.m).chi, chi);
        let nxe = g.nx + 2 * k.m;
        let full = crate::velocity::Convolver::new(nxe, g.ny + 2 * k.m, &k).unwrap().apply(&chi).unwrap();
        let norm: Vec<f64> =
            (0..g.ny).flat_map(|j| (0..g.nx).map(move |i| (j + k.m) * nxe + i + k.m)).map(|q| full[q]).collect();
        assert_eq!(dom.grid, g);
        assert_eq!((&dom.dx, &dom.dy), (&drift.dx, &drift.dy));
        assert_eq!(dom.bcs, bcs);
        assert_eq!(dom.norm, norm);
        assert_eq!(dom.bath, None);
        let q: f64 = bcs.bottom.iter().map(|b| if let FaceBc::Flux(q) = b { q * g.h } else { 0.0 }).sum();
        assert_eq!(dom.total_source().to_bits(), q.to_bits());
        assert_eq!(dom.scale.to_bits(), (p.orifice / (p.spot_size * q)).to_bits());
        // the domain's own normalisation (solve_flow's) is the silo's on aligned orifices
        let plain = SpotDomain::from_domain(&p.domain().unwrap(), &drift, p.spot_size, p.kernel).unwrap();
        assert!((plain.free_volume_rate() - p.orifice).abs() < 1e-12 * p.orifice);
    }
}

/// The influence rule (theory §5.5) sets the diffusive factor `c` of the mean particle
/// velocity `u = w * (-L_s (d rho - c (L_s/2) grad rho)) / N`: the walks (and so `rho`)
/// are the same for every rule; in the bulk (cells at least `L_s` from every face, where
/// the derivation's integration by parts has no boundary terms) `u` moves from the
/// continuum's (`c = 1`) by `(c - 1) D`, `D` the convolved diffusive part of the
/// continuum's `u*`, with `c = 0` (Itô, start point) and `c = 2` (reverse Itô, end point).
/// Measured: c = 0.005 and 1.958 (0.144 and 1.657 over all cells, the orifice included).
#[test]
fn influence_rules_scale_the_diffusive_term() {
    let p = small();
    let dom = SpotDomain::silo(&p).unwrap();
    let cont = solve_silo(&p).unwrap();
    let f = &cont.flow;
    let g = dom.grid;
    let ls = p.spot_size;
    // the diffusive part of u*: u* minus its drift part -L_s d rho
    let (mut ex, mut ey) = (vec![0.0; g.len()], vec![0.0; g.len()]);
    for k in 0..g.len() {
        ex[k] = f.u_star.0[k] + ls * f.drift.dx[k] * f.rho[k];
        ey[k] = f.u_star.1[k] + ls * f.drift.dy[k] * f.rho[k];
    }
    let (cux, cuy) = cont.domain.convolve((&f.u_star.0, &f.u_star.1), p.kernel, ls).unwrap();
    let umax = f.u.1.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    assert!(cux.iter().chain(&cuy).zip(f.u.0.iter().chain(&f.u.1)).all(|(a, b)| (a - b).abs() < 1e-9 * umax));
    let (dx, dy) = cont.domain.convolve((&ex, &ey), p.kernel, ls).unwrap();
    let (xmax, ymax) = (g.x0 + g.nx as f64 * g.h, g.y0 + g.ny as f64 * g.h);
    let bulk: Vec<usize> = (0..g.len())
        .filter(|&k| {
            let (x, y) = (g.xc(k % g.nx), g.yc(k / g.nx));
            (x - g.x0).min(xmax - x).min(y - g.y0).min(ymax - y) >= ls
        })
        .collect();
    let run = |rule| {
        run_ensemble(&dom, 10_000, &WalkParams { seed: 5, substeps: 8, rule, ..Default::default() }, true).unwrap()
    };
    let s = run(InfluenceRule::Stratonovich);
    let l2 = |u: &(Vec<f64>, Vec<f64>), shift: f64| {
        let (mut e, mut n) = (0.0, 0.0);
        for &k in &bulk {
            let (rx, ry) = (f.u.0[k] + shift * dx[k], f.u.1[k] + shift * dy[k]);
            e += (u.0[k] - rx).powi(2) + (u.1[k] - ry).powi(2);
            n += rx * rx + ry * ry;
        }
        (e / n).sqrt()
    };
    assert!(l2(&s.u, 0.0) < 0.05, "centred rule vs the continuum: {}", l2(&s.u, 0.0));
    for rule in [InfluenceRule::Ito, InfluenceRule::ReverseIto] {
        let r = run(rule);
        assert_eq!(r.rho, s.rho, "the walk does not depend on the rule");
        assert_eq!(r.faces.uy, s.faces.uy);
        // c from the difference with the centred rule on the same walks (shared noise)
        let (mut num, mut den) = (0.0, 0.0);
        for &k in &bulk {
            num += (r.u.0[k] - s.u.0[k]) * dx[k] + (r.u.1[k] - s.u.1[k]) * dy[k];
            den += dx[k] * dx[k] + dy[k] * dy[k];
        }
        let c = 1.0 + num / den;
        let want = rule.diffusive_factor();
        assert!((c - want).abs() < 0.1, "{rule:?}: c = {c}, predicted {want}");
        // against the continuum, and against it shifted by (c - 1) D
        let (e_cont, e_pred) = (l2(&r.u, 0.0), l2(&r.u, want - 1.0));
        assert!(e_pred < 0.05 && e_cont > 3.0 * e_pred, "{rule:?}: {e_pred} {e_cont}");
    }
}
