use super::*;
use crate::error::SfrError;
use crate::spot::flux::FluxScheme;
use crate::stress::exact::CouetteState;
use crate::velocity::Kernel;

fn cp(cell: f64, kernel: Option<Kernel>) -> CouetteParams {
    CouetteParams {
        phi_deg: 30.0,
        spot_size: 3.0,
        r_w: 80.0,
        r_outer: 110.0,
        cell,
        kernel,
        normalisation: Normalisation::UStar,
        scheme: FluxScheme::ScharfetterGummel,
    }
}

#[test]
fn gl_integrates_polynomials() {
    let (x, w) = gauss_legendre(12);
    let i: f64 = x.iter().zip(&w).map(|(a, b)| b * a.powi(10)).sum();
    assert!((i - 2.0 / 11.0).abs() < 1e-14);
}

#[test]
fn heap_matches_formula_exactly_with_sg() {
    let lam = heap_decay_length(30.0, 3.0).unwrap();
    assert!((lam - 4.58).abs() < 0.005, "{lam}");
    for cell in [0.5, 0.1] {
        let (p, fit) = heap(30.0, 3.0, 30.0, cell, FluxScheme::ScharfetterGummel).unwrap();
        assert!((fit - lam).abs() < 1e-9 * lam, "{fit}");
        assert!(p.flux_residual < 1e-12);
    }
    // central scheme converges at second order
    let e = |c: f64| (heap(30.0, 3.0, 30.0, c, FluxScheme::Central).unwrap().1 - lam).abs();
    let o = (e(0.2) / e(0.1)).log2();
    assert!((o - 2.0).abs() < 0.1, "{o}");
}

#[test]
fn couette_walls_and_convergence() {
    let sol = couette(&cp(0.1, Some(Kernel::Disk))).unwrap();
    let p = &sol.profile;
    assert!((p.u_star[0] - 1.0).abs() < 1e-12 && p.u_star.last().unwrap().abs() < 1e-12);
    assert!(p.slip_ratio > 0.3 && p.slip_ratio < 1.0);
    assert!(p.flux_residual < 1e-10);
    let hw = |c: f64| {
        let s = couette(&cp(c, Some(Kernel::Disk))).unwrap();
        half_width(&s.profile.s, &s.profile.u).unwrap()
    };
    let (a, b, c) = (hw(0.2), hw(0.1), hw(0.05));
    let o = ((a - b) / (b - c)).abs().log2();
    assert!(o > 1.7 && o < 2.5, "order {o} ({a} {b} {c})");
}

#[test]
fn convolution_of_rigid_rotation_is_rigid() {
    // Whole field a rigid rotation (material and both baths): convolution returns it.
    let pr = Problem1d {
        geometry: Geometry::Polar { r_w: 20.0 },
        gap: 10.0,
        cells: 100,
        spot_size: 3.0,
        scheme: FluxScheme::ScharfetterGummel,
        frame: Frame::TwoWalls { v_moving: 1.0, v_far: 1.5 },
        convolution: None,
    };
    let s: Vec<f64> = std::iter::once(0.0).chain((0..100).map(|i| (i as f64 + 0.5) * 0.1)).chain([10.0]).collect();
    let f: Vec<f64> = s.iter().map(|x| (20.0 + x) / 20.0).collect();
    for k in [Kernel::Disk, Kernel::Gaussian] {
        let c = pr.convolve(k, &s, &f, 1.0, 1.5).unwrap();
        for (a, b) in c.iter().zip(&f) {
            assert!((a - b).abs() < 1e-6, "{k:?} {a} {b}");
        }
    }
}

#[test]
fn two_moving_walls_fix_rigid_rotation() {
    // outer wall turning too: the frame step finds A and Omega matching both walls
    let st = CouetteState::new(30.0, 20.0, 1.0).unwrap();
    let mat = st.mat;
    let drift = move |s: f64| couette_drift(&mat, st.at_radius(20.0 + s).unwrap().1);
    for conv in [None, Some((Kernel::Disk, Normalisation::Convolved))] {
        let pr = Problem1d {
            geometry: Geometry::Polar { r_w: 20.0 },
            gap: 10.0,
            cells: 200,
            spot_size: 3.0,
            scheme: FluxScheme::ScharfetterGummel,
            frame: Frame::TwoWalls { v_moving: 1.0, v_far: 0.6 },
            convolution: conv,
        };
        let p = pr.solve(&drift).unwrap();
        let last = p.s.len() - 1;
        let u = if conv.is_some() { &p.u } else { &p.u_star };
        assert!((u[0] - 1.0).abs() < 1e-12 && (u[last] - 0.6).abs() < 1e-12, "{} {}", u[0], u[last]);
        assert!(p.rigid > 0.01, "{}", p.rigid);
    }
}

#[test]
fn invalid_problems_are_errors() {
    let d = |_s: f64| Ok((-0.5, -0.5));
    let base = Problem1d {
        geometry: Geometry::Polar { r_w: 1.0 },
        gap: 10.0,
        cells: 100,
        spot_size: 3.0,
        scheme: FluxScheme::ScharfetterGummel,
        frame: Frame::TwoWalls { v_moving: 1.0, v_far: 0.0 },
        convolution: Some((Kernel::Disk, Normalisation::UStar)),
    };
    assert!(base.solve(&d).is_err()); // r_w inside the kernel reach
    assert!(Problem1d { cells: 2, ..base }.solve(&d).is_err());
    assert!(Problem1d { geometry: Geometry::Planar, gap: f64::NAN, ..base }.solve(&d).is_err());
    let huge = Problem1d {
        geometry: Geometry::Planar,
        cells: MAX_CELLS_1D,
        convolution: Some((Kernel::Gaussian, Normalisation::UStar)),
        ..base
    };
    assert!(matches!(huge.solve(&d), Err(SfrError::InvalidParameter { name: "cell", .. })));
    let zero = Problem1d { geometry: Geometry::Planar, frame: Frame::TwoWalls { v_moving: 0.0, v_far: 0.0 }, ..base };
    assert!(zero.solve(&d).is_err());
    assert!(composite(&[1.0, 0.5], &[2.0, 0.0], 1.0).is_err());
    assert!(bagnold(Geometry::Planar, &[0.0, 1.0], &[1.0], 1.0).is_err());
    assert!(heap(30.0, -3.0, 10.0, 0.1, FluxScheme::ScharfetterGummel).is_err());
}

#[test]
fn plate_walls_and_planar_shear_zero() {
    let c = PlateParams {
        phi_deg: 30.0,
        spot_size: 5.0,
        q0: 10.0,
        depth: 40.0,
        cell: 0.1,
        kernel: Some(Kernel::Disk),
        normalisation: Normalisation::UStar,
        scheme: FluxScheme::ScharfetterGummel,
        semi_infinite: false,
    };
    let p = plate_drag(&c).unwrap().profile;
    assert!((p.u_star[0] - 1.0).abs() < 1e-12 && p.u_star.last().unwrap().abs() < 1e-12);
    let q = plate_drag(&PlateParams { semi_infinite: true, ..c }).unwrap().profile;
    assert!(q.rigid == 0.0 && (q.u_star[0] - 1.0).abs() < 1e-12);
    assert!(q.u_star.last().unwrap().abs() < 1e-6); // the truncation is deep enough
                                                    // floor at rest vs semi-infinite: the same profile where the floor is far
    for k in 0..q.s.len() / 2 {
        assert!((q.u[k] - p.u[k]).abs() < 1e-6);
    }
    assert!(p.u.iter().all(|v| v.is_finite()));
    let z = planar_shear_sfr(30.0, 3.0, 20.0, 0.1).unwrap();
    assert!(z.zero_drift && z.u.iter().all(|&v| v == 0.0));
    assert!(z.rho.iter().all(|&r| (r - 1.0).abs() < 1e-12)); // pure diffusion, zero flux: uniform
}

#[test]
fn bagnold_exact_for_linear_excess() {
    let s: Vec<f64> = (0..=20).map(|i| i as f64 * 0.5).collect();
    let e: Vec<f64> = s.iter().map(|&x| 0.3 * x).collect();
    let u = bagnold(Geometry::Planar, &s, &e, 1.0).unwrap();
    for (x, v) in s.iter().zip(&u) {
        let ex = (2.0 / 3.0) * 0.3f64.sqrt() * (10f64.powf(1.5) - x.powf(1.5));
        assert!((v - ex).abs() < 1e-12);
    }
}

#[test]
fn couette_excess_width() {
    let s = [0.0, 1.0];
    let (_, w) = couette_excess(30.0, 40.0, 0.1, BoostLaw::TorqueBalance, &s).unwrap();
    assert!((w - 1.71).abs() < 0.01, "{w}");
    let (_, w1) = couette_excess(30.0, 40.0, 0.1, BoostLaw::Linear, &s).unwrap();
    assert!((w1 - 1.79).abs() < 0.01, "{w1}");
}
