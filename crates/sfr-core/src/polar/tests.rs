#![allow(clippy::needless_range_loop)] // index loops over paired arrays read clearer in these tests

use super::conv::ConvPlan;
use super::sfr::*;
use super::*;
use crate::oned::{self, couette_drift, plate_drift, Normalisation};
use crate::spot::FluxScheme;
use crate::velocity::Kernel;

fn maxdiff(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).fold(0.0, |m, (x, y)| m.max((x - y).abs()))
}

fn couette_params(kernel: Option<Kernel>, faces: FaceDrift) -> Couette2dParams {
    Couette2dParams {
        phi_deg: 30.0,
        spot_size: 3.0,
        r_w: 20.0,
        r_outer: 30.0,
        cell: 0.1,
        cell_t: 1.5,
        frame: Frame2d::TwoWalls { v_lo: 1.0, v_hi: 0.0 },
        convolution: kernel.map(|k| (k, Normalisation::UStar)),
        faces,
        solver: SolverChoice::Auto,
    }
}

fn oned_couette(kernel: Option<Kernel>) -> oned::Profile1d {
    oned::couette(&oned::CouetteParams {
        phi_deg: 30.0,
        spot_size: 3.0,
        r_w: 20.0,
        r_outer: 30.0,
        cell: 0.1,
        kernel,
        normalisation: Normalisation::UStar,
        scheme: FluxScheme::ScharfetterGummel,
    })
    .unwrap()
    .profile
}

#[test]
fn couette_2d_matches_oned() {
    for kernel in [Kernel::Disk, Kernel::Gaussian] {
        let one = oned_couette(Some(kernel));
        let n1: Vec<f64> = one.u.iter().map(|v| v / one.u[0]).collect();
        let t0 = std::time::Instant::now();
        let two = couette_2d(&couette_params(Some(kernel), FaceDrift::Exact)).unwrap();
        let secs = t0.elapsed().as_secs_f64();
        let n2 = two.normalised_profile(Wall::Lo);
        assert_eq!(two.s.len(), one.s.len());
        assert!(two.s.iter().zip(&one.s).all(|(a, b)| (a - 20.0 - b).abs() < 1e-12));
        let d_norm = maxdiff(&n1, &n2);
        let d_ustar = maxdiff(&one.u_star, &two.profile_u_star);
        let d_rho = maxdiff(&one.rho, &two.profile_rho);
        let mean = two.clone();
        let cm = couette_2d(&couette_params(Some(kernel), FaceDrift::CellMean)).unwrap();
        let d_cm = maxdiff(&n1, &cm.normalised_profile(Wall::Lo));
        eprintln!(
            "couette_2d {kernel:?} ({} x {} cells, {secs:.2} s): max|u/u0 2D - 1D| = {d_norm:.2e}, max|u* 2D - 1D| = {d_ustar:.2e}, \
             max|rho 2D - 1D| = {d_rho:.2e}, slip 2D {:.6} 1D {:.6}, t-variation {:.1e}, divergence {:.1e}, dropped row {:.1e}; \
             cell-mean face drift: max|u/u0 2D - 1D| = {d_cm:.2e}",
            mean.grid.ns, mean.grid.nt, two.slip_ratio, one.slip_ratio, two.t_variation, two.divergence, two.dropped_row_residual
        );
        assert!(d_ustar < 1e-9, "{d_ustar}");
        assert!(d_norm < 1e-3, "{d_norm}");
        assert!((two.slip_ratio - one.slip_ratio).abs() < 1e-3);
        assert!(two.t_variation < 1e-12, "{}", two.t_variation);
        assert!(two.divergence < 1e-12, "{}", two.divergence);
        assert!(two.dropped_row_residual < 1e-12);
        assert!(d_cm < 1e-3, "{d_cm}");
    }
}

fn plate_params(kernel: Option<Kernel>, frame: Frame2d) -> Plate2dParams {
    Plate2dParams {
        phi_deg: 30.0,
        spot_size: 5.0,
        q0: 10.0,
        depth: 40.0,
        width: 40.0,
        cell: 0.1,
        cell_t: 2.5,
        frame,
        convolution: kernel.map(|k| (k, Normalisation::UStar)),
        faces: FaceDrift::Exact,
        solver: SolverChoice::Auto,
    }
}

#[test]
fn plate_drag_2d_matches_oned() {
    for kernel in [Kernel::Disk, Kernel::Gaussian] {
        let one = oned::plate_drag(&oned::PlateParams {
            phi_deg: 30.0,
            spot_size: 5.0,
            q0: 10.0,
            depth: 40.0,
            semi_infinite: true,
            cell: 0.1,
            kernel: Some(kernel),
            normalisation: Normalisation::UStar,
            scheme: FluxScheme::ScharfetterGummel,
        })
        .unwrap()
        .profile;
        let two = plate_drag_2d(&plate_params(Some(kernel), Frame2d::OneWall { wall: Wall::Hi, v: 1.0 })).unwrap();
        let rev = |v: &[f64]| v.iter().rev().copied().collect::<Vec<f64>>();
        let n1: Vec<f64> = one.u.iter().map(|v| v / one.u[0]).collect();
        let n2 = rev(&two.normalised_profile(Wall::Hi));
        let d_norm = maxdiff(&n1, &n2);
        let d_ustar = maxdiff(&one.u_star, &rev(&two.profile_u_star));
        eprintln!(
            "plate_drag_2d {kernel:?} ({} x {}): max|u/u0 2D - 1D| = {d_norm:.2e}, max|u* 2D - 1D| = {d_ustar:.2e}, slip 2D {:.6} 1D {:.6}, \
             t-variation {:.1e}, divergence {:.1e}",
            two.grid.ns, two.grid.nt, two.slip_ratio, one.slip_ratio, two.t_variation, two.divergence
        );
        assert!(d_ustar < 1e-9, "{d_ustar}");
        assert!(d_norm < 1e-3, "{d_norm}");
        assert!(two.t_variation < 1e-12 && two.divergence < 1e-12);
    }
}

#[test]
fn couette_frame_indifference() {
    // inner wall 1, outer wall 0.6 (tangential speeds); then the same posed in a frame
    // rotating at -omega: both wall speeds gain omega r.
    let omega = 0.37;
    let base = Couette2dParams {
        frame: Frame2d::TwoWalls { v_lo: 1.0, v_hi: 0.6 },
        ..couette_params(Some(Kernel::Disk), FaceDrift::Exact)
    };
    let a = couette_2d(&base).unwrap();
    let b = couette_2d(&Couette2dParams {
        frame: Frame2d::TwoWalls { v_lo: 1.0 + omega * 20.0, v_hi: 0.6 + omega * 30.0 },
        ..base
    })
    .unwrap();
    let g = a.grid;
    let mut dev: f64 = 0.0;
    let mut dev_star: f64 = 0.0;
    for i in 0..g.ns {
        for j in 0..g.nt {
            let k = g.idx(i, j);
            let (x, y) = g.centre(i, j);
            dev = dev.max((b.u.ux[k] - a.u.ux[k] + omega * y).abs()).max((b.u.uy[k] - a.u.uy[k] - omega * x).abs());
            dev_star = dev_star
                .max((b.u_star.ux[k] - a.u_star.ux[k] + omega * y).abs())
                .max((b.u_star.uy[k] - a.u_star.uy[k] - omega * x).abs());
        }
    }
    let d_rig = (b.rigid - a.rigid - omega).abs();
    // against oned's TwoWalls
    let st = crate::stress::exact::CouetteState::new(30.0, 20.0, 1.0).unwrap();
    let mat = st.mat;
    let drift = move |s: f64| couette_drift(&mat, st.at_radius(20.0 + s.max(0.0)).unwrap().1);
    let pr = oned::Problem1d {
        geometry: oned::Geometry::Polar { r_w: 20.0 },
        gap: 10.0,
        cells: 100,
        spot_size: 3.0,
        scheme: FluxScheme::ScharfetterGummel,
        frame: oned::Frame::TwoWalls { v_moving: 1.0, v_far: 0.6 },
        convolution: Some((Kernel::Disk, Normalisation::UStar)),
    };
    let one = pr.solve(&drift).unwrap();
    let d1 = maxdiff(&one.u, &a.profile_u);
    let last = a.s.len() - 1;
    eprintln!(
        "couette frame indifference: max|u_b - u_a - omega x e_z x r| = {dev:.1e} (u*: {dev_star:.1e}), |dOmega - omega| = {d_rig:.1e}; \
         vs oned TwoWalls max|u 2D - 1D| = {d1:.2e}, Omega {:.6} vs {:.6}, u*(walls) = ({:.12}, {:.12})",
        a.rigid, one.rigid, a.profile_u_star[0], a.profile_u_star[last]
    );
    assert!(dev < 1e-10 && dev_star < 1e-10 && d_rig < 1e-12, "{dev} {dev_star} {d_rig}");
    assert!((a.profile_u_star[0] - 1.0).abs() < 1e-12 && (a.profile_u_star[last] - 0.6).abs() < 1e-12);
    assert!(d1 < 1e-3, "{d1}");
    assert!((a.rigid - one.rigid).abs() < 1e-9);
}

#[test]
fn plate_frame_indifference() {
    // plate V = 1, base W = 0.2; then a translating frame adds U0 to both
    let u0 = -0.45;
    let a = plate_drag_2d(&plate_params(Some(Kernel::Disk), Frame2d::TwoWalls { v_lo: 0.2, v_hi: 1.0 })).unwrap();
    let b =
        plate_drag_2d(&plate_params(Some(Kernel::Disk), Frame2d::TwoWalls { v_lo: 0.2 + u0, v_hi: 1.0 + u0 })).unwrap();
    let dev = a.u.ux.iter().zip(&b.u.ux).fold(0.0f64, |m, (x, y)| m.max((y - x - u0).abs()));
    let devy = a.u.uy.iter().zip(&b.u.uy).fold(0.0f64, |m, (x, y)| m.max((y - x).abs()));
    let st = crate::stress::exact::PlateDragState::new(30.0, 10.0, 1.0).unwrap();
    let mat = st.mat;
    let drift = move |s: f64| plate_drift(&mat, st.at_depth(s.max(0.0)).unwrap().1);
    let pr = oned::Problem1d {
        geometry: oned::Geometry::Planar,
        gap: 40.0,
        cells: 400,
        spot_size: 5.0,
        scheme: FluxScheme::ScharfetterGummel,
        frame: oned::Frame::TwoWalls { v_moving: 1.0, v_far: 0.2 },
        convolution: Some((Kernel::Disk, Normalisation::UStar)),
    };
    let one = pr.solve(&drift).unwrap();
    let rev: Vec<f64> = a.profile_u.iter().rev().copied().collect();
    let d1 = maxdiff(&one.u, &rev);
    eprintln!(
        "plate frame indifference: max|u_b - u_a - U0| = {dev:.1e} (normal {devy:.1e}); vs oned TwoWalls max|u 2D - 1D| = {d1:.2e}, U {:.6} vs {:.6}",
        a.rigid, one.rigid
    );
    assert!(dev < 1e-10 && devy < 1e-10);
    assert!(d1 < 1e-3, "{d1}");
}

/// A non-trivial unit drift field depending on both coordinates.
fn wavy_drift(g: &TensorGrid) -> Drift2d {
    let mut ds = vec![0.0; g.len()];
    let mut dt = vec![0.0; g.len()];
    for i in 0..g.ns {
        for j in 0..g.nt {
            let (s, t) = (g.sc(i), g.tc(j));
            let a = 0.8 * (3.0 * t).sin() + 0.3 * (0.4 * s).cos() - 0.2;
            let b = 0.6 * (2.0 * t + 0.3 * s).cos() + 0.4;
            let n = a.hypot(b);
            ds[g.idx(i, j)] = a / n;
            dt[g.idx(i, j)] = b / n;
        }
    }
    Drift2d::cells(ds, dt)
}

fn divergence_case(name: &str, g: &TensorGrid, bcs: &Bcs2d) -> (f64, Spot2dSolution) {
    let drift = wavy_drift(g);
    let spot = Spot2d { grid: g, drift: &drift, spot_size: 3.0, bcs };
    let sol = spot.solve().unwrap();
    let fv = FaceVelocity2d::from_fluxes(&sol.fluxes, 3.0);
    let div = fv.divergence(g);
    let cv = fv.cell_centred(g);
    let h = g.hs().min(g.g(g.s_lo) * g.ht());
    let rel = div.iter().fold(0.0f64, |a, b| a.max(b.abs())) * h / cv.max_abs();
    let ax = cv.us.iter().zip(&cv.ut).fold(0.0f64, |a, (x, y)| a.max(x.abs().min(y.abs())));
    eprintln!(
        "divergence {name} ({} x {}): max|div u*| h/max|u*| = {rel:.1e}, residual {:.1e}, dropped row {:.1e}, pinned {:?}, min rho {:.3e}",
        g.ns, g.nt, sol.residual, sol.dropped_row_residual, sol.pinned,
        sol.rho.iter().cloned().fold(f64::INFINITY, f64::min)
    );
    assert!(ax > 0.0);
    assert!(rel < 1e-12, "{name}: {rel}");
    (rel, sol)
}

#[test]
fn divergence_at_round_off_on_every_grid() {
    // annulus: sources on part of the inner wall, absorbing sinks on part of the outer
    let g = TensorGrid::annulus(10.0, 20.0, 40, 90).unwrap();
    let mut b = Bcs2d::walls(&g);
    for j in 0..10 {
        b.s_lo[j] = FaceBc::Flux(1.0);
        b.s_hi[45 + j] = FaceBc::Dirichlet(0.0);
        b.s_hi[70 + j] = FaceBc::Outflow;
    }
    divergence_case("annulus, sources/sinks", &g, &b);
    // annulus, walls + balanced fluxes only: pinned, consistent
    let mut b = Bcs2d::walls(&g);
    b.s_lo[3] = FaceBc::Flux(1.0);
    b.s_hi[50] = FaceBc::Flux(-10.0 / 20.0);
    let (_, s) = divergence_case("annulus, balanced fluxes (pinned)", &g, &b);
    assert_eq!(s.pinned, Some(0));
    assert!(s.dropped_row_residual < 1e-12);
    // all walls: homogeneous (the free amplitude), pinned
    let (_, s) = divergence_case("annulus, all walls (pinned)", &g, &Bcs2d::walls(&g));
    assert!(s.rho.iter().all(|&r| r > 0.0));
    // sector with radial walls, source on one radial wall, sink on the outer arc
    let g = TensorGrid::sector(10.0, 20.0, 0.2, 1.7, 40, 60).unwrap();
    let mut b = Bcs2d::walls(&g);
    for i in 5..15 {
        b.t_lo[i] = FaceBc::Flux(0.5);
    }
    for j in 20..40 {
        b.s_hi[j] = FaceBc::Dirichlet(0.0);
    }
    divergence_case("sector", &g, &b);
    // planar periodic and planar with side walls
    for periodic in [true, false] {
        let g = TensorGrid::planar(-10.0, 0.0, 0.0, 30.0, 40, 60, periodic).unwrap();
        let mut b = Bcs2d::walls(&g);
        for j in 10..20 {
            b.s_hi[j] = FaceBc::Flux(1.0);
            b.s_lo[j + 25] = FaceBc::Dirichlet(0.0);
        }
        divergence_case(if periodic { "planar periodic" } else { "planar side walls" }, &g, &b);
    }
}

#[test]
fn kernel_weights_have_unit_mass_and_reproduce_rotation() {
    let g = TensorGrid::annulus(10.0, 20.0, 50, 100).unwrap();
    for k in [Kernel::Disk, Kernel::Gaussian] {
        let plan = ConvPlan::new(&g, k, 3.0).unwrap();
        let m = (0..g.ns + 2).fold(0.0f64, |a, t| a.max((plan.mass(t) - 1.0).abs()));
        // rigid rotation in the material and both baths: the convolution returns it
        let nn = g.ns + 2;
        let s = super::conv::nodes(&g);
        let (mut ux, mut uy) = (vec![0.0; nn * g.nt], vec![0.0; nn * g.nt]);
        for kk in 0..nn {
            for j in 0..g.nt {
                let (_, et) = g.basis(j);
                ux[kk * g.nt + j] = s[kk] * et.0;
                uy[kk * g.nt + j] = s[kk] * et.1;
            }
        }
        let (cx, cy) = plan.apply(&ux, &uy).unwrap();
        let mut dev: f64 = 0.0;
        for kk in 0..nn {
            let (bl, bh) = plan.bath(kk);
            for j in 0..g.nt {
                let (es, et) = g.basis(j);
                let p = kk * g.nt + j;
                let ut = cx[p] * et.0 + cy[p] * et.1 + bl + bh;
                let us = cx[p] * es.0 + cy[p] * es.1;
                dev = dev.max((ut - s[kk]).abs() / s[kk]).max(us.abs() / s[kk]);
            }
        }
        eprintln!("polar kernel {k:?}: max|mass - 1| = {m:.1e}, rigid rotation relative error {dev:.1e}");
        assert!(m < 1e-9, "{m}");
        assert!(dev < 1e-3, "{dev}");
    }
}

#[test]
fn invalid_inputs_are_errors() {
    assert!(TensorGrid::annulus(0.0, 10.0, 10, 10).is_err());
    assert!(TensorGrid::annulus(5.0, 4.0, 10, 10).is_err());
    assert!(TensorGrid::annulus(5.0, 10.0, 1, 10).is_err());
    assert!(TensorGrid::sector(5.0, 10.0, 0.0, 7.0, 10, 10).is_err());
    assert!(TensorGrid::planar(0.0, 1.0, 0.0, f64::NAN, 10, 10, true).is_err());
    let g = TensorGrid::annulus(10.0, 20.0, 40, 90).unwrap();
    let b = Bcs2d::walls(&g);
    let d = wavy_drift(&g);
    let ok = Spot2d { grid: &g, drift: &d, spot_size: 3.0, bcs: &b };
    assert!(ok.solve().is_ok());
    // too coarse for L_s = 1: named parameters
    assert!(matches!(Spot2d { spot_size: 1.0, ..ok }.solve(), Err(SfrError::InvalidParameter { name: "nt", .. })));
    assert!(matches!(Spot2d { spot_size: 0.4, ..ok }.solve(), Err(SfrError::InvalidParameter { name: "ns", .. })));
    assert!(Spot2d { spot_size: -1.0, ..ok }.solve().is_err());
    let mut bad = d.clone();
    bad.ds[5] = f64::NAN;
    assert!(Spot2d { drift: &bad, ..ok }.solve().is_err());
    let short = Drift2d::cells(vec![0.0; 3], vec![0.0; 3]);
    assert!(matches!(Spot2d { drift: &short, ..ok }.solve(), Err(SfrError::Shape(_))));
    let mut unbalanced = b.clone();
    unbalanced.s_lo[0] = FaceBc::Flux(1.0);
    assert!(matches!(Spot2d { bcs: &unbalanced, ..ok }.solve(), Err(SfrError::Singular(_))));
    let mut sink_only = b.clone();
    sink_only.s_lo[0] = FaceBc::Dirichlet(0.0);
    assert!(matches!(Spot2d { bcs: &sink_only, ..ok }.solve(), Err(SfrError::Singular(_))));
    // kernel wider than the inner radius
    let small = TensorGrid::annulus(1.0, 5.0, 20, 30).unwrap();
    assert!(matches!(ConvPlan::new(&small, Kernel::Disk, 3.0), Err(SfrError::InvalidParameter { name: "r_in", .. })));
    // rigid motion on a sector
    let sec = TensorGrid::sector(10.0, 20.0, 0.0, 1.0, 40, 30).unwrap();
    let sb = Bcs2d::walls(&sec);
    let sd = wavy_drift(&sec);
    let sp = Spot2d { grid: &sec, drift: &sd, spot_size: 3.0, bcs: &sb };
    let pr = Sfr2dProblem {
        spot: sp,
        frame: Frame2d::TwoWalls { v_lo: 1.0, v_hi: 0.0 },
        reference: Wall::Lo,
        convolution: None,
        solver: SolverChoice::Auto,
    };
    assert!(pr.solve().is_err());
    assert!(couette_2d(&Couette2dParams { r_outer: 10.0, ..couette_params(None, FaceDrift::Exact) }).is_err());
    assert!(couette_2d(&Couette2dParams { cell_t: 2.0, ..couette_params(None, FaceDrift::Exact) }).is_err());
}

#[test]
fn sector_couette_non_axisymmetric() {
    // Couette drift in a sector closed by radial walls at rest, inner arc moving
    // (OneWall), disk convolution: a genuinely 2D problem. The tangential drift carries
    // spots toward the theta0 wall, where they pile up; with walls all round, the net
    // spot flux through every radial section vanishes.
    let (r_in, r_out) = (20.0, 30.0);
    let g = TensorGrid::sector(r_in, r_out, 0.0, 0.5, 100, 24).unwrap();
    let st = crate::stress::exact::CouetteState::new(30.0, r_in, 1.0).unwrap();
    let mat = st.mat;
    let mut ds = vec![0.0; g.len()];
    let mut dt = vec![0.0; g.len()];
    for i in 0..g.ns {
        let (a, b) = couette_drift(&mat, st.at_radius(g.sc(i)).unwrap().1).unwrap();
        for j in 0..g.nt {
            ds[g.idx(i, j)] = a;
            dt[g.idx(i, j)] = b;
        }
    }
    let drift = Drift2d::cells(ds, dt);
    let bcs = Bcs2d::walls(&g);
    let spot = Spot2d { grid: &g, drift: &drift, spot_size: 3.0, bcs: &bcs };
    let pr = Sfr2dProblem {
        spot,
        frame: Frame2d::OneWall { wall: Wall::Lo, v: 1.0 },
        reference: Wall::Lo,
        convolution: Some((Kernel::Disk, Normalisation::UStar)),
        solver: SolverChoice::Auto,
    };
    let sol = pr.solve().unwrap();
    let raw = spot.solve().unwrap();
    let ntf = g.nt_faces();
    let jscale = raw.fluxes.jt.iter().fold(0.0f64, |a, b| a.max(b.abs())) * g.hs() * g.ns as f64;
    let mut section: f64 = 0.0;
    for f in 0..ntf {
        let net: f64 = (0..g.ns).map(|i| raw.fluxes.jt[i * ntf + f] * g.hs()).sum();
        section = section.max(net.abs() / jscale);
    }
    let edge = sol.u_star.ut[g.idx(0, 0)] / sol.u_star.ut[g.idx(0, g.nt - 1)];
    eprintln!(
        "sector Couette ({} x {}, 0.5 rad): t-variation {:.3}, divergence {:.1e}, dropped row {:.1e}, slip {:.4}, \
         max net spot flux through a radial section (relative) {section:.1e}, u*_t next to the inner wall at theta0 / theta1 = {edge:.3}",
        g.ns, g.nt, sol.t_variation, sol.divergence, sol.dropped_row_residual, sol.slip_ratio
    );
    assert!(sol.t_variation > 0.1, "{}", sol.t_variation);
    // round-off: the diffusive face terms ((L_s/2)/h_s rho ~ 15 rho) cancel to a u* ~ rho
    assert!(
        sol.divergence < 1e-10 && sol.dropped_row_residual < 1e-12,
        "{} {}",
        sol.divergence,
        sol.dropped_row_residual
    );
    assert!(section < 1e-12, "{section}");
    assert!((sol.profile_u_star[0] - 1.0).abs() < 1e-12);
    assert!(sol.slip_ratio > 0.0 && sol.slip_ratio < 1.0);
}
