//! The spot equation and the flow pipeline on an axisymmetric grid (theory §9.1, §9.3):
//! the point-source solution `v = L_s Q G3` of a uniform upward drift, conservation in
//! the cylindrical metric, the axis, the thin-annulus limit, the centreline decay, the
//! multigrid against LU and the transient's steady limit.

use super::*;
use crate::mesh::Grid;
use crate::spot::transient::{TimeScheme, Transient};
use crate::spot::{solve_spot, SolverChoice, SpotProblem};
use crate::stress::{active_silo, MohrCoulomb};
use std::f64::consts::PI;

const LS: f64 = 3.0;

fn b(name: &str, kind: BoundaryKind) -> Boundary {
    Boundary { name: name.into(), kind }
}

fn wall() -> BoundaryKind {
    BoundaryKind::Wall(WallMotion::Fixed)
}

/// A cylinder of `nr x nz` cells of side `h` from the axis (or from `r0 > 0`, then the
/// left side is an inner wall): walls, an absorbing top and a flux source on the floor
/// faces `orifice` (column indices).
fn cylinder(nr: usize, nz: usize, h: f64, r0: f64, orifice: std::ops::Range<usize>) -> Domain {
    let g = Grid::axisymmetric(nr, nz, h, r0, 0.0).unwrap();
    let left = if r0 == 0.0 { "axis" } else { "inner wall" };
    let mut d =
        Domain::rectangle(g, b(left, wall()), b("wall", wall()), b("floor", wall()), b("top", BoundaryKind::Absorbing));
    d.boundaries.push(b("orifice", BoundaryKind::SourceFlux(1.0)));
    for i in orifice {
        d.bottom[i] = 4;
    }
    d
}

/// The planar counterpart of [`cylinder`] (`x` from `x0`).
fn planar(nx: usize, ny: usize, h: f64, x0: f64, orifice: std::ops::Range<usize>) -> Domain {
    let g = Grid::new(nx, ny, h, x0, 0.0).unwrap();
    let mut d = Domain::rectangle(
        g,
        b("left", wall()),
        b("right", wall()),
        b("floor", wall()),
        b("top", BoundaryKind::Absorbing),
    );
    d.boundaries.push(b("orifice", BoundaryKind::SourceFlux(1.0)));
    for i in orifice {
        d.bottom[i] = 4;
    }
    d
}

/// `u*` of a domain under the active state (uniform drift `(0, 1)`), no convolution.
fn flow(d: &Domain, solver: SolverChoice) -> FlowSolution {
    let mat = MohrCoulomb::from_degrees(30.0).unwrap();
    let top = d.grid.y0 + d.grid.ny as f64 * d.grid.h;
    let st = active_silo(&d.grid, &mat, top).unwrap();
    let fp = FlowParams { spot_size: LS, kernel: None, solver, ..Default::default() };
    let f = solve_flow(d, &st, &fp, None).unwrap();
    assert!(f.drift.dx.iter().all(|v| v.abs() < 1e-13) && f.drift.dy.iter().all(|v| (v - 1.0).abs() < 1e-13));
    f
}

/// `G3(r, z) = (z / 2 pi) e^{(z - R)/L_s} (1 + R/L_s) / R³` (theory §9.3).
fn g3(r: f64, z: f64) -> f64 {
    let rr = r.hypot(z);
    z / (2.0 * PI) * ((z - rr) / LS).exp() * (1.0 + rr / LS) / rr.powi(3)
}

/// `v = L_s Q ∫_disk G3 dA` with `L_s Q = 1` (the normalised flow's source), disk of
/// radius `a` about the axis: Simpson in the source radius, the trapezoidal rule
/// (spectral for a periodic integrand) in the angle.
fn disk_velocity(a: f64, r: f64, z: f64) -> f64 {
    let (nrho, nth) = (400usize, 256usize);
    let mut sum = 0.0;
    for k in 0..=nrho {
        let rho = a * k as f64 / nrho as f64;
        let w = if k == 0 || k == nrho {
            1.0
        } else if k % 2 == 1 {
            4.0
        } else {
            2.0
        };
        let mut ring = 0.0;
        for m in 0..nth {
            let th = 2.0 * PI * m as f64 / nth as f64;
            ring += g3((r * r + rho * rho - 2.0 * r * rho * th.cos()).max(0.0).sqrt(), z);
        }
        sum += w * rho * ring * 2.0 * PI / nth as f64;
    }
    sum * a / (3.0 * nrho as f64)
}

/// Downward `u*` on the horizontal face line `j` (per column).
fn down(f: &FlowSolution, g: &Grid, j: usize) -> Vec<f64> {
    f.faces.uy[j * g.nx..(j + 1) * g.nx].iter().map(|v| -v).collect()
}

#[test]
fn point_source_second_radial_moment_is_2_ls_z() {
    // the source is the first floor face: a disk of radius a = h, which adds a²/2
    let h = 0.25;
    let d = cylinder(240, 160, h, 0.0, 0..1);
    let f = flow(&d, SolverChoice::Direct);
    let g = d.grid;
    for z in [5.0, 10.0, 15.0, 20.0] {
        let j = (z / h).round() as usize;
        let v = down(&f, &g, j);
        let (mut m0, mut m2) = (0.0, 0.0);
        for (i, vi) in v.iter().enumerate() {
            let a = g.y_face_area(i);
            let (rw, re) = (g.xf(i), g.xf(i + 1));
            m0 += vi * a;
            m2 += vi * a * 0.5 * (rw * rw + re * re); // the ring's mean r²
        }
        let moment = m2 / m0;
        let exact = 2.0 * LS * z + 0.5 * h * h;
        eprintln!(
            "point source: z = {z}: <r²> = {moment:.5}, 2 L_s z + a²/2 = {exact:.5}, rel {:.2e}",
            moment / exact - 1.0
        );
        assert!((moment / exact - 1.0).abs() < 0.01, "z = {z}: {moment} vs {exact}");
        // the flux through the section is the orifice's outflow (its area per radian)
        assert!((m0 / (0.5 * h * h) - 1.0).abs() < 1e-10, "{m0}");
    }
}

#[test]
fn disk_orifice_converges_to_its_exact_superposition_at_second_order() {
    // disk of radius a = 2 d, u_z at the section z = 6 d against v = L_s Q G3 * disk
    let (a, z, rmax, height) = (2.0, 6.0, 32.0, 24.0);
    let mut errors = Vec::new();
    for h in [0.5, 0.25, 0.125] {
        let n = |l: f64| (l / h).round() as usize;
        let d = cylinder(n(rmax), n(height), h, 0.0, 0..n(a));
        let f = flow(&d, SolverChoice::Direct);
        let g = d.grid;
        let v = down(&f, &g, n(z));
        let (mut err, mut vmax) = (0.0f64, 0.0f64);
        for (i, vi) in v.iter().enumerate().take(n(12.0)) {
            let exact = disk_velocity(a, g.xc(i), z);
            err = err.max((vi - exact).abs());
            vmax = vmax.max(exact);
        }
        errors.push(err / vmax);
    }
    let orders: Vec<f64> = errors.windows(2).map(|w| (w[0] / w[1]).log2()).collect();
    eprintln!("disk orifice a = 2 at z = 6: max rel errors {errors:?} (h = 0.5, 0.25, 0.125), orders {orders:.3?}");
    assert!(orders.iter().all(|o| *o > 1.8), "{errors:?} {orders:?}");
    assert!(errors[2] < 1e-3, "{errors:?}");
}

#[test]
fn sections_carry_the_outflow_and_the_metric_divergence_vanishes() {
    for solver in [SolverChoice::Direct, SolverChoice::Multigrid] {
        let d = cylinder(64, 128, 0.25, 0.0, 0..8);
        let f = flow(&d, solver);
        let g = d.grid;
        let out = f.boundary_outflow[4];
        let area = 0.5 * (8.0 * 0.25f64).powi(2);
        assert!((out / area - 1.0).abs() < 1e-10, "{out} vs {area}");
        let sections = f.faces.section_fluxes(&g);
        let worst = sections.iter().fold(0.0f64, |m, s| m.max((-s / out - 1.0).abs()));
        // residual of the solve: round-off with LU, the multigrid's 1e-10 tolerance
        let div = f.faces.divergence(&g);
        let scale = f.u_star.1.iter().fold(0.0f64, |m, v| m.max(v.abs())) / g.h;
        let dmax = div.iter().fold(0.0f64, |m, v| m.max(v.abs())) / scale;
        eprintln!(
            "{solver:?}: sections vs outflow {worst:.2e}, max |div u*| h / max|u*| {dmax:.2e}, residual {:.1e}",
            f.residual
        );
        assert!(worst < 1e-10, "{worst:e}");
        let tol = if solver == SolverChoice::Direct { 1e-12 } else { 1e-8 };
        assert!(dmax < tol, "{dmax:e}");
        // the axis face carries no flux, exactly
        assert!((0..g.ny).all(|j| f.faces.ux[j * (g.nx + 1)] == 0.0));
        // the axis 'wall' has no area: it carries nothing
        assert!(f.boundary_outflow[0] == 0.0);
    }
}

#[test]
fn no_spike_on_the_axis() {
    // u_z of the first two columns differ by -2 u_2 h² (u_z ≈ u_0 + u_2 r²): O(h²)
    // relative, falling 4x per halving of h
    let mut diffs = Vec::new();
    for h in [0.5, 0.25] {
        let n = |l: f64| (l / h).round() as usize;
        let d = cylinder(n(24.0), n(20.0), h, 0.0, 0..n(2.0));
        let f = flow(&d, SolverChoice::Direct);
        let g = d.grid;
        let j = n(6.0);
        let (u0, u1) = (f.u_star.1[g.idx(0, j)], f.u_star.1[g.idx(1, j)]);
        // the exact curvature term, -2 u_2 h², from the superposition
        let c = disk_velocity(2.0, 0.0, 6.0 - 0.5 * h);
        let c2 = (disk_velocity(2.0, 0.1, 6.0 - 0.5 * h) - c) / 0.01;
        diffs.push(((u0 - u1) / u0, -2.0 * c2 * h * h / c));
    }
    eprintln!("axis: (u_z(cell 0) - u_z(cell 1)) / u_z(cell 0) and its O(h²) prediction at h = 0.5, 0.25: {diffs:?}");
    let ratio = diffs[0].0 / diffs[1].0;
    assert!((3.5..4.5).contains(&ratio), "{diffs:?}");
    assert!(diffs.iter().all(|(m, e)| (m / e - 1.0).abs() < 0.1), "{diffs:?}");
}

#[test]
fn a_thin_annulus_far_from_the_axis_is_planar() {
    // width 8 d, orifice of 2 d in the middle of the floor; r0/width = 10 and 100
    let h = 0.25;
    let (nx, ny) = (32, 48);
    let p = flow(&planar(nx, ny, h, 0.0, 12..20), SolverChoice::Direct);
    let pmax = p.u_star.1.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let mut diffs = Vec::new();
    for ratio in [10.0, 100.0] {
        let r0 = ratio * nx as f64 * h;
        let a = flow(&cylinder(nx, ny, h, r0, 12..20), SolverChoice::Direct);
        let diff = a
            .u_star
            .0
            .iter()
            .zip(&p.u_star.0)
            .chain(a.u_star.1.iter().zip(&p.u_star.1))
            .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
        diffs.push(diff / pmax);
    }
    eprintln!("thin annulus: max |u*_axi - u*_planar| / max |u*| = {diffs:?} at r0/width = 10, 100");
    // the metric's departure from 1 is O(width / r0): the difference falls ~10x
    assert!(diffs[1] < 0.15 * diffs[0] && diffs[1] < 5e-3, "{diffs:?}");
}

/// Least-squares slope of `ln v` against `ln z`.
fn loglog_slope(z: &[f64], v: &[f64]) -> f64 {
    let n = z.len() as f64;
    let (lx, ly): (Vec<f64>, Vec<f64>) = z.iter().zip(v).map(|(a, b)| (a.ln(), b.ln())).unzip();
    let (mx, my) = (lx.iter().sum::<f64>() / n, ly.iter().sum::<f64>() / n);
    let sxy: f64 = lx.iter().zip(&ly).map(|(a, b)| (a - mx) * (b - my)).sum();
    let sxx: f64 = lx.iter().map(|a| (a - mx) * (a - mx)).sum();
    sxy / sxx
}

/// `e^x K1(x)` by its large-argument series (four terms; x >= 5 here: error < 1e-4).
fn exk1(x: f64) -> f64 {
    (PI / (2.0 * x)).sqrt() * (1.0 + 3.0 / (8.0 * x) - 15.0 / (128.0 * x * x) + 315.0 / (3072.0 * x.powi(3)))
}

#[test]
fn centreline_decays_as_one_over_z_in_3d_and_one_over_root_z_in_2d() {
    let h = 0.5;
    let zs: Vec<f64> = (0..=10).map(|k| 15.0 + 2.0 * k as f64).collect();
    // 3D: the first floor face (a disk of radius h) on the axis
    let d = cylinder(160, 120, h, 0.0, 0..1);
    let f = flow(&d, SolverChoice::Direct);
    let g = d.grid;
    let v3: Vec<f64> = zs.iter().map(|z| -f.faces.uy[(z / h).round() as usize * g.nx]).collect();
    let e3: Vec<f64> = zs.iter().map(|z| g3(g.xc(0), *z)).collect();
    // 2D: the middle floor face of a planar silo 160 d wide
    let dp = planar(321, 120, h, -80.25, 160..161);
    let fp = flow(&dp, SolverChoice::Direct);
    let gp = dp.grid;
    let v2: Vec<f64> = zs.iter().map(|z| -fp.faces.uy[(z / h).round() as usize * gp.nx + 160]).collect();
    let e2: Vec<f64> = zs.iter().map(|z| exk1(z / LS)).collect();
    let (s3, x3, s2, x2) =
        (loglog_slope(&zs, &v3), loglog_slope(&zs, &e3), loglog_slope(&zs, &v2), loglog_slope(&zs, &e2));
    eprintln!(
        "centreline decay over z in [15, 35]: 3D exponent {s3:.4} (exact G3 {x3:.4}, far field -1), 2D exponent {s2:.4} \
         (exact e^x K1(x) {x2:.4}, far field -1/2)"
    );
    assert!((s3 - x3).abs() < 0.02 && (s2 - x2).abs() < 0.02, "{s3} {x3} {s2} {x2}");
    assert!((-1.2..-0.95).contains(&s3) && (-0.6..-0.45).contains(&s2), "{s3} {s2}");
}

#[test]
fn multigrid_and_lu_agree_on_a_cylinder() {
    let d = cylinder(128, 128, 0.25, 0.0, 0..8);
    let a = flow(&d, SolverChoice::Direct);
    let m = flow(&d, SolverChoice::Multigrid);
    assert_eq!((a.method, m.method), ("direct", "multigrid"));
    let rmax = a.rho.iter().fold(0.0f64, |x, v| x.max(*v));
    let diff = a.rho.iter().zip(&m.rho).fold(0.0f64, |x, (p, q)| x.max((p - q).abs())) / rmax;
    eprintln!("cylinder 128 x 128: multigrid ({} iterations) vs LU, max |d rho| / max rho = {diff:.2e}", m.iterations);
    assert!(diff < 1e-8, "{diff:e}");
    assert!(a.rho.iter().all(|r| *r >= 0.0));
}

#[test]
fn the_transient_relaxes_to_the_steady_cylinder_and_conserves_spots() {
    let d = cylinder(128, 128, 0.25, 0.0, 0..8);
    let mat = MohrCoulomb::from_degrees(30.0).unwrap();
    let st = active_silo(&d.grid, &mat, 32.0).unwrap();
    let fp = FlowParams { spot_size: LS, kernel: None, solver: SolverChoice::Direct, ..Default::default() };
    let drift = domain_drift(&d, &st, &fp, None).unwrap();
    let bcs = d.spot_boundaries();
    let prob = SpotProblem {
        grid: &d.grid,
        dx: &drift.dx,
        dy: &drift.dy,
        spot_size: LS,
        bcs: &bcs,
        scheme: fp.scheme,
        mask: None,
    };
    let steady = solve_spot(&prob, SolverChoice::Direct).unwrap().rho;
    // ADI splits the planar operator: refused by name; auto takes implicit Euler
    let e = Transient::new(prob.clone(), 0.5, SolverChoice::Direct, TimeScheme::PeacemanRachford).err().unwrap();
    assert!(matches!(e, crate::error::SfrError::InvalidParameter { name: "time_scheme", .. }), "{e}");
    for solver in [SolverChoice::Direct, SolverChoice::Multigrid] {
        let mut tr = Transient::new(prob.clone(), 1.0, solver, TimeScheme::Auto).unwrap();
        let mut worst = 0.0f64;
        for _ in 0..100 {
            let before = tr.total();
            let rep = tr.step().unwrap();
            worst = worst.max(((rep.total - before) - (rep.injected - rep.exited)).abs() / rep.injected);
        }
        let m = steady.iter().fold(0.0f64, |a, v| a.max(*v));
        let err = tr.rho.iter().zip(&steady).fold(0.0f64, |a, (x, y)| a.max((x - y).abs())) / m;
        eprintln!(
            "cylinder transient ({}): spot balance per step {worst:.2e}, distance to steady at t = 100 {err:.2e}",
            tr.method()
        );
        assert!(worst < if solver == SolverChoice::Direct { 1e-11 } else { 1e-7 }, "{worst:e}");
        assert!(err < 1e-6, "{err:e}");
    }
}

#[test]
fn the_axis_takes_a_wall_label_only_and_it_is_harmless() {
    let mut d = cylinder(16, 16, 0.5, 0.0, 0..2);
    d.left[3] = 4;
    let e = d.validate().err().unwrap();
    assert!(matches!(e, crate::error::SfrError::InvalidParameter { name: "source", .. }), "{e}");
    // a sink on the axis would be no sink (zero area): refused by name
    let mut d = cylinder(16, 16, 0.5, 0.0, 0..2);
    d.boundaries[0].kind = BoundaryKind::Absorbing;
    let e = d.validate().err().unwrap();
    assert!(matches!(e, crate::error::SfrError::InvalidParameter { name: "boundary", .. }), "{e}");
    // any wall label (even a moving one) leaves the spot equation as it is
    let reference = flow(&cylinder(16, 16, 0.5, 0.0, 0..2), SolverChoice::Direct);
    let mut d = cylinder(16, 16, 0.5, 0.0, 0..2);
    d.boundaries[0].kind = BoundaryKind::Wall(WallMotion::Translating { vx: 0.0, vy: -1.0 });
    let f = flow(&d, SolverChoice::Direct);
    assert_eq!(f.rho, reference.rho);
    assert_eq!(f.faces, reference.faces);
    // at the spot problem's level an absorbing axis face is no sink and changes nothing
    let g = d.grid;
    let drift = vec![0.0; g.len()];
    let up = vec![1.0; g.len()];
    let bcs = d.spot_boundaries();
    let p =
        SpotProblem { grid: &g, dx: &drift, dy: &up, spot_size: LS, bcs: &bcs, scheme: Default::default(), mask: None };
    let a = solve_spot(&p, SolverChoice::Direct).unwrap().rho;
    let absorbing = crate::spot::Boundaries { left: vec![crate::spot::FaceBc::Dirichlet(0.0); g.ny], ..bcs.clone() };
    let p = SpotProblem { bcs: &absorbing, ..p };
    assert_eq!(solve_spot(&p, SolverChoice::Direct).unwrap().rho, a);
}
