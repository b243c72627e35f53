//! Tests of the axisymmetric convolution against references computed without the
//! azimuthal reduction: nested adaptive Gauss–Kronrod in Cartesian 3D coordinates, the
//! closed-form lens area, the planar limit.

use super::*;
use crate::domain::{Boundary, BoundaryKind, Domain, WallMotion};
use crate::mesh::Grid;

/// Kronrod 15-point nodes (non-negative half) and weights, with the embedded Gauss 7.
const XK: [f64; 8] = [
    0.991_455_371_120_812_6,
    0.949_107_912_342_758_5,
    0.864_864_423_359_769_1,
    0.741_531_185_599_394_4,
    0.586_087_235_467_691_1,
    0.405_845_151_377_397_2,
    0.207_784_955_007_898_5,
    0.0,
];
const WK: [f64; 8] = [
    0.022_935_322_010_529_22,
    0.063_092_092_629_978_55,
    0.104_790_010_322_250_2,
    0.140_653_259_715_525_9,
    0.169_004_726_639_267_9,
    0.190_350_578_064_785_4,
    0.204_432_940_075_298_9,
    0.209_482_141_084_728,
];
const WG: [f64; 4] =
    [0.129_484_966_168_869_7, 0.279_705_391_489_276_7, 0.381_830_050_505_118_9, 0.417_959_183_673_469_4];

fn gk15(f: &dyn Fn(f64) -> f64, a: f64, b: f64) -> (f64, f64) {
    let (c, hw) = (0.5 * (a + b), 0.5 * (b - a));
    let fc = f(c);
    let (mut k, mut g) = (WK[7] * fc, WG[3] * fc);
    for i in 0..7 {
        let (f1, f2) = (f(c - hw * XK[i]), f(c + hw * XK[i]));
        k += WK[i] * (f1 + f2);
        if i % 2 == 1 {
            g += WG[i / 2] * (f1 + f2);
        }
    }
    (k * hw, ((k - g) * hw).abs())
}

/// Adaptive Gauss–Kronrod (bisection) to absolute tolerance `tol`.
fn adaptive(f: &dyn Fn(f64) -> f64, a: f64, b: f64, tol: f64) -> f64 {
    fn rec(f: &dyn Fn(f64) -> f64, a: f64, b: f64, tol: f64, whole: (f64, f64), depth: u32) -> f64 {
        let (i, e) = whole;
        // converged, or at the round-off floor of this panel
        if e <= tol.max(4e-15 * i.abs()) || depth > 40 {
            return i;
        }
        let m = 0.5 * (a + b);
        let (l, r) = (gk15(f, a, m), gk15(f, m, b));
        rec(f, a, m, 0.5 * tol, l, depth + 1) + rec(f, m, b, 0.5 * tol, r, depth + 1)
    }
    rec(f, a, b, tol, gk15(f, a, b), 0)
}

/// `∫ w(|x' − X|) F(x') dV` over the ball `|x' − X| < big` about `X = (r, 0, z)`, in
/// Cartesian coordinates `x' = X + (ξ, η, ζ)`, nested adaptive Gauss–Kronrod with the
/// ball's edge as the limits (each outer limit's square root removed by `ζ = big sin s`,
/// `η = b sin t`). `F(x, y, z)`, `w(distance²)`.
fn cartesian_ball(big: f64, (r, z): (f64, f64), w: &dyn Fn(f64) -> f64, f: &dyn Fn(f64, f64, f64) -> f64) -> f64 {
    let h = std::f64::consts::FRAC_PI_2;
    adaptive(
        &|s: f64| {
            let (zeta, b) = (big * s.sin(), big * s.cos());
            big * s.cos()
                * adaptive(
                    &|t: f64| {
                        let (eta, c) = (b * t.sin(), b * t.cos());
                        b * t.cos()
                            * adaptive(
                                &|xi: f64| w(xi * xi + eta * eta + zeta * zeta) * f(r + xi, eta, z + zeta),
                                -c,
                                c,
                                1e-14,
                            )
                    },
                    -h,
                    h,
                    1e-13,
                )
        },
        -h,
        h,
        1e-12,
    )
}

/// An axisymmetric field `(u_r, u_z)(ρ, z)`.
type Field = dyn Fn(f64, f64) -> (f64, f64);

/// A smooth axisymmetric test field `(u_r, u_z)(ρ, z)`, smooth in 3D (functions of ρ²,
/// `u_r` odd), varying on the kernel's scale.
fn field(rho: f64, z: f64) -> (f64, f64) {
    let e = (-(rho * rho + (z - 0.4) * (z - 0.4)) / 2.5).exp();
    (rho * e * (1.0 - 0.3 * z), e * (1.0 + 0.5 * rho * rho) + 0.2 * z)
}

/// An off-axis ring of `u_z` (not smooth on the axis in 3D; sampled where the kernel does
/// not reach the axis).
fn ring_field(rho: f64, z: f64) -> (f64, f64) {
    let e = (-((rho - 3.2) * (rho - 3.2) + (z + 0.3) * (z + 0.3)) / 1.7).exp();
    (0.4 * e * (rho - 2.0), e)
}

/// The reduced convolution of a field at `(r, z)`: the cells of a tiling of the support
/// (side `hq`, from the axis) through [`RingKernel::integrate`]; `(u_r, u_z, mass)`,
/// not normalised.
fn reduced(k: &RingKernel, (r, z): (f64, f64), hq: f64, f: &dyn Fn(f64, f64) -> (f64, f64)) -> (f64, f64, f64) {
    let big = k.reach();
    let (nr, nz) = (((r + big) / hq).ceil() as usize, (2.0 * big / hq).ceil() as usize);
    let (mut a, mut b, mut c) = (0.0, 0.0, 0.0);
    for i in 0..nr {
        for j in 0..nz {
            let (ra, za) = (i as f64 * hq, -big + j as f64 * hq);
            let (ir, iz) = k.integrate(r, (ra, ra + hq), (za, za + hq), |rp, dz| f(rp, z + dz));
            a += ir;
            b += iz;
            c += k.integrate(r, (ra, ra + hq), (za, za + hq), |_, _| (1.0, 1.0)).1;
        }
    }
    (a, b, c)
}

fn cartesian(
    kind: Kernel,
    ls: f64,
    big: f64,
    at: (f64, f64),
    f: &dyn Fn(f64, f64) -> (f64, f64),
) -> (f64, f64, f64, f64) {
    let w = |d2: f64| match kind {
        Kernel::Disk => 6.0 / (PI * ls.powi(3)),
        Kernel::Gaussian => (2.0 / (PI * ls * ls)).powf(1.5) * (-2.0 * d2 / (ls * ls)).exp(),
    };
    let fx = |x: f64, y: f64, z: f64| {
        let rho = x.hypot(y);
        if rho == 0.0 {
            0.0
        } else {
            f(rho, z).0 * x / rho
        }
    };
    let fy = |x: f64, y: f64, z: f64| {
        let rho = x.hypot(y);
        if rho == 0.0 {
            0.0
        } else {
            f(rho, z).0 * y / rho
        }
    };
    let fz = |x: f64, y: f64, z: f64| f(x.hypot(y), z).1;
    (
        cartesian_ball(big, at, &w, &fx),
        cartesian_ball(big, at, &w, &fy),
        cartesian_ball(big, at, &w, &fz),
        cartesian_ball(big, at, &w, &|_, _, _| 1.0),
    )
}

#[test]
fn scaled_bessel_functions_match_reference_values() {
    // scipy.special.i0e / i1e (Cephes) at the two sides of the series/asymptotic switch
    // (25) and far beyond
    let table = [
        (1e-3, 0.9990007495835156, 0.0004995003123542213),
        (0.3, 0.7575806251825481, 0.11237756063983881),
        (1.0, 0.46575960759364043, 0.2079104153497085),
        (4.0, 0.20700192122398672, 0.1787508395024353),
        (12.0, 0.11642622121344044, 0.111464299290181),
        (24.9, 0.0803593326115322, 0.07872879488210313),
        (25.0, 0.08019677354743669, 0.07857611331929278),
        (25.1, 0.08003519725429624, 0.07842431517836843),
        (40.0, 0.06327827987523532, 0.06248222907444206),
        (150.0, 0.03260074788391805, 0.032491896388848945),
        (900.0, 0.013299924124068151, 0.013292533222590655),
    ];
    let mut worst: f64 = 0.0;
    for (x, i0, i1) in table {
        worst = worst.max((bessel_i0e(x) - i0).abs() / i0).max((bessel_i1e(x) - i1).abs() / i1);
    }
    assert!(worst < 5e-15, "worst relative error {worst:e}");
    assert_eq!((bessel_i0e(0.0), bessel_i1e(0.0)), (1.0, 0.0));
}

#[test]
fn gaussian_ring_kernel_is_the_azimuthal_integral() {
    // K0, K1 against Gauss–Legendre over θ' of the 3D Gaussian (smooth in θ')
    let ls = 3.0;
    let k = RingKernel::with_cutoff(Kernel::Gaussian, ls, 10.0).unwrap();
    let norm = (2.0 / (PI * ls * ls)).powf(1.5);
    let (gx, gw) = gauss_legendre(40);
    for (r, rp, dz) in [(0.0, 0.7, 0.2), (0.3, 0.1, -1.0), (2.0, 3.1, 0.4), (50.0, 51.0, 1.0), (400.0, 399.2, -0.5)] {
        let (mut a, mut b) = (0.0, 0.0);
        let panels = 200;
        for p in 0..panels {
            let (t0, t1) = (-PI + 2.0 * PI * p as f64 / panels as f64, -PI + 2.0 * PI * (p + 1) as f64 / panels as f64);
            for (xi, wi) in gx.iter().zip(&gw) {
                let t = 0.5 * (t0 + t1) + 0.5 * (t1 - t0) * xi;
                let d2 = (r - rp) * (r - rp) + 4.0 * r * rp * (0.5 * t).sin().powi(2) + dz * dz;
                let v = 0.5 * (t1 - t0) * wi * norm * (-2.0 * d2 / (ls * ls)).exp();
                a += v;
                b += v * t.cos();
            }
        }
        let (k0, k1) = k.at(r, rp, dz);
        assert!((k0 - a).abs() <= 1e-13 * a, "K0 at {r} {rp} {dz}: {k0} {a}");
        assert!((k1 - b).abs() <= 1e-13 * a, "K1 at {r} {rp} {dz}: {k1} {b}");
    }
}

/// The issue's judged item: the reduced convolution of smooth analytic fields at sample
/// points (on the axis, inside the kernel's reach of it, away from it) against nested
/// adaptive quadrature in Cartesian 3D coordinates, to 1e-8, with the ball (its edge the
/// quadrature's limits) and the Gaussian (cut at 6 L_s on both sides: e^{-72}).
#[test]
fn reduction_matches_cartesian_3d_quadrature() {
    let ls = 3.0;
    let mut worst: f64 = 0.0;
    for (kind, cut) in [(Kernel::Disk, 0.5), (Kernel::Gaussian, 6.0)] {
        let k = RingKernel::with_cutoff(kind, ls, cut).unwrap();
        let cases: [(f64, f64, &Field); 7] = [
            (0.0, 0.2, &field),
            (0.4, -0.3, &field),
            (1.0, 0.5, &field),
            (1.45, 0.0, &field),
            (2.7, 0.1, &field),
            (3.0, -0.5, &ring_field),
            (4.1, 0.2, &ring_field),
        ];
        for (r, z, f) in cases {
            if kind == Kernel::Gaussian && f(0.0, 0.0) != field(0.0, 0.0) {
                continue; // the ring field is not smooth on the axis, which the Gaussian reaches
            }
            let (ar, az, mass) = reduced(&k, (r, z), 0.5, f);
            let (cx, cy, cz, cm) = cartesian(kind, ls, k.reach(), (r, z), f);
            let err = (ar - cx).abs().max((az - cz).abs()).max((mass - cm).abs());
            worst = worst.max(err);
            assert!(cy.abs() < 1e-11, "{kind:?} at ({r}, {z}): y component {cy:e}");
            assert!(err <= 1e-8, "{kind:?} at ({r}, {z}): u_r {ar} vs {cx}, u_z {az} vs {cz}, mass {mass} vs {cm}");
            if r == 0.0 {
                assert_eq!(ar, 0.0, "u_r on the axis");
            }
        }
    }
    eprintln!("reduced vs Cartesian 3D quadrature: worst absolute difference {worst:.2e}");
}

/// Area of the intersection of the disk `ρ < r1` (about the axis) with the disk of radius
/// `r2` about a point at distance `d`.
fn lens(r1: f64, r2: f64, d: f64) -> f64 {
    if r1 <= 0.0 || r2 <= 0.0 || d >= r1 + r2 {
        return 0.0;
    }
    if d <= (r1 - r2).abs() {
        return PI * r1.min(r2).powi(2);
    }
    let a1 = ((d * d + r1 * r1 - r2 * r2) / (2.0 * d * r1)).clamp(-1.0, 1.0).acos();
    let a2 = ((d * d + r2 * r2 - r1 * r1) / (2.0 * d * r2)).clamp(-1.0, 1.0).acos();
    let k = ((-d + r1 + r2) * (d + r1 - r2) * (d - r1 + r2) * (d + r1 + r2)).max(0.0).sqrt();
    r1 * r1 * a1 + r2 * r2 * a2 - 0.5 * k
}

#[test]
fn ball_weights_are_the_volumes_of_the_ball_in_each_ring_cell() {
    // W0 / w0 = volume of the ball inside the (whole) ring cell = ∫ dz (lens(r_b) −
    // lens(r_a)), the horizontal slices' areas: an independent 1D integral of a closed form
    for h in [0.5, 1.0] {
        let ls = 3.0;
        let cols: &[usize] = if h == 0.5 { &[0, 1] } else { &[0] };
        let k = AxiKernel::new(Kernel::Disk, ls, h, 0.0, 12).unwrap();
        let w0 = 6.0 / (PI * ls.powi(3));
        let big = 0.5 * ls;
        let mut worst: f64 = 0.0;
        for &i in cols {
            let r = (i as f64 + 0.5) * h;
            for dj in 0..=k.m {
                for b in 0..2 * k.m + 1 {
                    let ra = (i as f64 + b as f64 - k.m as f64) * h;
                    let (za, zb) = ((dj as f64 - 0.5) * h, (dj as f64 + 0.5) * h);
                    let (za, zb) = (za.max(-big), zb.min(big));
                    let want = if zb > za && ra + h > 0.0 {
                        let f = |dz: f64| {
                            let a = (big * big - dz * dz).max(0.0).sqrt();
                            lens(ra + h, a, r) - lens(ra.max(0.0), a, r)
                        };
                        w0 * adaptive(&f, za, zb, 1e-15)
                    } else {
                        0.0
                    };
                    let got = k.weight(i, b, dj).0;
                    worst = worst.max((got - want).abs());
                }
            }
            eprintln!("h {h} column {i}: mass - 1 = {:e}", k.mass(i) - 1.0);
            assert!((k.mass(i) - 1.0).abs() < if h == 0.5 { 1e-12 } else { 1e-9 });
        }
        eprintln!("h {h}: worst weight difference from the lens areas {worst:e}");
        assert!(worst < if h == 0.5 { 1e-12 } else { 1e-9 }, "h {h}: {worst:e}");
    }
}

#[test]
fn weights_sum_to_the_kernel_mass_at_every_radius() {
    for (kind, ls, h) in [(Kernel::Disk, 3.0, 1.0), (Kernel::Disk, 3.0, 0.25), (Kernel::Gaussian, 3.0, 1.0)] {
        let k = AxiKernel::new(kind, ls, h, 0.0, 64).unwrap();
        for i in 0..64 {
            let m = k.mass(i);
            match kind {
                // the cut Gaussian loses at most the 3D tail beyond 2.5 L_s (1.5e-5)
                Kernel::Gaussian => assert!(m < 1.0 && m > 1.0 - 1.6e-5, "{i}: {m}"),
                // worst (3.2e-10) at h = 1, column 0, where the ball's edge and its whole-ring
                // edge are tangent to cell sides at the same height; 3e-13 at h = 0.5
                Kernel::Disk => assert!((m - 1.0).abs() < 1e-9, "{kind:?} h {h} column {i}: {m}"),
            }
            // K1 at the first column is smaller than K0's by the factor of cos
            let s1: f64 = (0..=k.m)
                .map(|dj| (0..2 * k.m + 1).map(|b| k.weight(i, b, dj).1).sum::<f64>() * if dj == 0 { 1.0 } else { 2.0 })
                .sum();
            assert!(s1 < m && s1 > 0.0);
        }
    }
}

/// An axisymmetric rectangle from the axis: left label (the axis, no role in the
/// convolution), right wall, floor, top.
fn axi_domain(nr: usize, nz: usize, h: f64, r0: f64, right: WallMotion, floor: WallMotion) -> Domain {
    let g = Grid::axisymmetric(nr, nz, h, r0, -3.0).unwrap();
    let b = |n: &str, k| Boundary { name: n.into(), kind: k };
    Domain::rectangle(
        g,
        b("axis", BoundaryKind::Wall(WallMotion::Fixed)),
        b("wall", BoundaryKind::Wall(right)),
        b("floor", BoundaryKind::Wall(floor)),
        b("top", BoundaryKind::Absorbing),
    )
}

#[test]
fn a_rigid_vertical_translation_is_unchanged() {
    for kernel in [Kernel::Disk, Kernel::Gaussian] {
        for u in [0.7, -1.3] {
            let moving = WallMotion::Translating { vx: 0.0, vy: u };
            let mut d = axi_domain(24, 30, 0.5, 0.0, moving, moving);
            // a staircase wall inside the grid (a cone), by the general fill
            for j in 0..d.grid.ny {
                for i in 0..d.grid.nx {
                    if i > 10 + j / 2 {
                        d.region[d.grid.idx(i, j)] = 2; // beyond the 'wall' boundary
                    }
                }
            }
            for rect in [true, false] {
                let dd = if rect { axi_domain(24, 30, 0.5, 0.0, moving, moving) } else { d.clone() };
                let n = dd.grid.len();
                let (ur, uz) = dd.convolve((&vec![0.0; n], &vec![u; n]), kernel, 3.0).unwrap();
                for k in 0..n {
                    if dd.region[k] == 0 {
                        assert!(
                            (uz[k] - u).abs() < 1e-14 * u.abs() && ur[k] == 0.0,
                            "{kernel:?} rect {rect} cell {k}: {}",
                            uz[k]
                        );
                    }
                }
            }
        }
    }
}

#[test]
fn radial_velocity_is_odd_across_the_axis() {
    // the continuous reduction: u = alpha (x, y, 0) is linear, so the convolution keeps it:
    // u_r(r) = alpha r exactly, 0 on the axis
    let alpha = 0.8;
    // (the Gaussian uncut, at 6 L_s: the production cut at 2.5 L_s shifts u_r / r by 1.2e-4)
    for (kind, cut) in [(Kernel::Disk, 0.5), (Kernel::Gaussian, 6.0)] {
        let k = RingKernel::with_cutoff(kind, 3.0, cut).unwrap();
        for r in [0.0, 1e-3, 0.05, 0.6, 1.4] {
            let (ar, _, mass) = reduced(&k, (r, 0.0), 0.5, &|rp, _| (alpha * rp, 0.0));
            if r == 0.0 {
                assert_eq!(ar, 0.0);
            } else {
                // quadrature error: the K1 support near the axis is a shell of width 2r
                assert!((ar / mass / r - alpha).abs() < 1e-9, "{kind:?} at {r}: {}", ar / mass / r);
            }
        }
    }
    // the grid: u*_r = alpha r_c in every material cell, no axis spike (first cells)
    let d = axi_domain(30, 30, 0.5, 0.0, WallMotion::Fixed, WallMotion::Fixed);
    let g = d.grid;
    let ur: Vec<f64> = (0..g.len()).map(|q| alpha * g.xc(q % g.nx)).collect();
    for kind in [Kernel::Disk, Kernel::Gaussian] {
        let (cr, _) = d.convolve((&ur, &vec![0.0; g.len()]), kind, 3.0).unwrap();
        let j = 15;
        let ratio: Vec<f64> = (0..4).map(|i| cr[g.idx(i, j)] / (alpha * g.xc(i))).collect();
        eprintln!("{kind:?}: u_r / (alpha r) in the first columns: {ratio:?}");
        for q in &ratio {
            assert!((q - 1.0).abs() < 0.02, "{kind:?}: {ratio:?}");
        }
        assert!((ratio[0] - ratio[1]).abs() < 0.02, "{kind:?}: {ratio:?}");
    }
}

/// Cell weights of the planar limit: `∫∫ w2` over cell `(b, dj)` (offsets from the
/// target's cell) of the projected kernel `w2(ρ²)` cut at `big`, by nested adaptive
/// quadrature.
fn planar_weight(w2: &dyn Fn(f64) -> f64, big: f64, h: f64, bx: f64, by: f64) -> f64 {
    let (ya, yb) = (((by - 0.5) * h).max(-big), ((by + 0.5) * h).min(big));
    if yb <= ya {
        return 0.0;
    }
    // y = big sin(p), x = c sin(q): the disk's edge as smooth limits
    let f = |p: f64| {
        let (y, c) = (big * p.sin(), big * p.cos());
        let (xa, xb) = (((bx - 0.5) * h).max(-c), ((bx + 0.5) * h).min(c));
        if xb <= xa {
            0.0
        } else {
            let g = |q: f64| w2((c * q.sin()).powi(2) + y * y) * c * q.cos();
            big * p.cos() * adaptive(&g, (xa / c).clamp(-1.0, 1.0).asin(), (xb / c).clamp(-1.0, 1.0).asin(), 1e-15)
        }
    };
    adaptive(&f, (ya / big).clamp(-1.0, 1.0).asin(), (yb / big).clamp(-1.0, 1.0).asin(), 1e-14)
}

#[test]
fn thin_annulus_tends_to_the_planar_kernel() {
    // far from the axis the ring kernel tends to the planar kernel of a field independent
    // of the depth: the 3D kernel integrated over depth (the 2D Gaussian for the Gaussian,
    // 2 w0 sqrt(R² − ρ²) for the ball), first order in L_s / r0
    let (ls, h) = (3.0, 0.5);
    for kind in [Kernel::Disk, Kernel::Gaussian] {
        let ring = RingKernel::new(kind, ls).unwrap();
        let big = ring.reach();
        let w2 = |d2: f64| match kind {
            Kernel::Disk => 12.0 / (PI * ls.powi(3)) * (big * big - d2).max(0.0).sqrt(),
            Kernel::Gaussian => 2.0 / (PI * ls * ls) * (-2.0 * d2 / (ls * ls)).exp(),
        };
        let m = kernel_half_width(kind, ls, h).unwrap();
        let planar: Vec<Vec<f64>> = (0..=m)
            .map(|dj| (0..2 * m + 1).map(|b| planar_weight(&w2, big, h, b as f64 - m as f64, dj as f64)).collect())
            .collect();
        let mut diffs = Vec::new();
        for r0 in [100.0, 1000.0] {
            let k = AxiKernel::new(kind, ls, h, r0, 1).unwrap();
            let mut worst: f64 = 0.0;
            for (dj, row) in planar.iter().enumerate() {
                for (b, p) in row.iter().enumerate() {
                    let (w0, w1) = k.weight(0, b, dj);
                    worst = worst.max((w0 - p).abs()).max((w1 - p).abs());
                }
            }
            diffs.push(worst);
        }
        eprintln!(
            "{kind:?}: max weight difference from the planar limit at r0 = 100, 1000: {:.3e} {:.3e}",
            diffs[0], diffs[1]
        );
        assert!(diffs[1] < 0.13 * diffs[0] && diffs[1] < 1e-4, "{kind:?}: {diffs:?}");
    }
}

#[test]
fn a_radial_wall_motion_is_refused() {
    for bad in [WallMotion::Translating { vx: 0.5, vy: 0.0 }, WallMotion::Rotating { omega: 1.0, cx: 0.0, cy: 0.0 }] {
        let d = axi_domain(10, 10, 0.5, 0.0, bad, WallMotion::Fixed);
        let n = d.grid.len();
        match d.convolve((&vec![0.0; n], &vec![0.0; n]), Kernel::Disk, 3.0) {
            Err(SfrError::InvalidParameter { name: "wall velocity", .. }) => {}
            other => panic!("{other:?}"),
        }
    }
}

#[test]
fn cancellation_stops_the_convolution_and_threads_do_not_change_it() {
    let d = axi_domain(40, 20, 0.5, 2.0, WallMotion::Fixed, WallMotion::Translating { vx: 0.0, vy: 1.0 });
    let n = d.grid.len();
    let ur: Vec<f64> = (0..n).map(|q| (q as f64 * 0.37).sin()).collect();
    let uz: Vec<f64> = (0..n).map(|q| (q as f64 * 0.11).cos()).collect();
    let tok = crate::cancel::Token::new();
    tok.cancel();
    let r = crate::cancel::with_token(&tok, || d.convolve((&ur, &uz), Kernel::Gaussian, 3.0));
    assert!(matches!(r, Err(SfrError::Interrupted)), "{r:?}");
    let run = |t: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(t)
            .build()
            .unwrap()
            .install(|| d.convolve((&ur, &uz), Kernel::Gaussian, 3.0).unwrap())
    };
    assert_eq!(run(1), run(2));
}

/// Timing (run with `--ignored`): the axisymmetric convolution of a 1024 × 2048 (r, z)
/// rectangle against the planar 2048 × 1024 one (same cells), L_s = 3, h = 1, both
/// kernels; the minimum of 3 runs each.
#[test]
#[ignore]
fn timing_against_the_planar_convolution() {
    use std::time::Instant;
    let b = |n: &str, k| Boundary { name: n.into(), kind: k };
    let wall = BoundaryKind::Wall(WallMotion::Fixed);
    for kernel in [Kernel::Disk, Kernel::Gaussian] {
        let mut t = [f64::INFINITY; 2];
        for (q, g) in [Grid::axisymmetric(1024, 2048, 1.0, 0.0, 0.0), Grid::new(2048, 1024, 1.0, 0.0, 0.0)]
            .into_iter()
            .enumerate()
        {
            let g = g.unwrap();
            let d = Domain::rectangle(
                g,
                b("l", wall),
                b("r", wall),
                b("b", BoundaryKind::SourceFlux(1.0)),
                b("t", BoundaryKind::Absorbing),
            );
            let ux: Vec<f64> = (0..g.len()).map(|k| (k as f64 * 0.37).sin()).collect();
            let uy: Vec<f64> = (0..g.len()).map(|k| (k as f64 * 0.11).cos()).collect();
            for _ in 0..3 {
                let t0 = Instant::now();
                let r = d.convolve((&ux, &uy), kernel, 3.0).unwrap();
                t[q] = t[q].min(t0.elapsed().as_secs_f64());
                assert!(r.0.iter().all(|v| v.is_finite()));
            }
        }
        eprintln!(
            "{kernel:?}: axisymmetric 1024 x 2048 {:.3} s, planar 2048 x 1024 {:.3} s, ratio {:.2}",
            t[0],
            t[1],
            t[0] / t[1]
        );
    }
}
