//! The multigrid on tensor grids against the direct LU (annulus, sector, periodic planar;
//! pinned walls-only problems), its convergence factor, and Couette2D by multigrid against
//! the 1D Couette.

use super::sfr::*;
use super::*;
use crate::oned::{self, Normalisation};
use crate::spot::FluxScheme;
use crate::velocity::Kernel;

/// `max |a - b| / max |b|`.
fn rel_diff(a: &[f64], b: &[f64]) -> f64 {
    let m = b.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    a.iter().zip(b).fold(0.0f64, |d, (x, y)| d.max((x - y).abs())) / m
}

/// A unit drift depending on both coordinates, with a mean outward component `out`.
fn drift(g: &TensorGrid, out: f64) -> Drift2d {
    let mut ds = vec![0.0; g.len()];
    let mut dt = vec![0.0; g.len()];
    for i in 0..g.ns {
        for j in 0..g.nt {
            let (s, t) = (g.sc(i), g.tc(j));
            let a = 0.5 * (3.0 * t).sin() + 0.3 * (0.4 * s).cos() + out;
            let b = 0.6 * (2.0 * t + 0.3 * s).cos() + 0.4;
            let n = a.hypot(b);
            ds[g.idx(i, j)] = a / n;
            dt[g.idx(i, j)] = b / n;
        }
    }
    Drift2d::cells(ds, dt)
}

/// The exact Couette drift (phi = 30°, inner wall at `s_lo`) at the cell centres.
pub(super) fn couette_drift(g: &TensorGrid) -> Drift2d {
    let st = crate::stress::exact::CouetteState::new(30.0, g.s_lo, 1.0).unwrap();
    let mut ds = vec![0.0; g.len()];
    let mut dt = vec![0.0; g.len()];
    for i in 0..g.ns {
        let (a, b) = oned::couette_drift(&st.mat, st.at_radius(g.sc(i)).unwrap().1).unwrap();
        for j in 0..g.nt {
            ds[g.idx(i, j)] = a;
            dt[g.idx(i, j)] = b;
        }
    }
    Drift2d::cells(ds, dt)
}

/// Solves by LU and by multigrid (coarsest level at most `coarsest` cells), checks the
/// multigrid against the LU to 1e-9 and its convergence factor below `max_factor`, and
/// returns (relative difference, factor, levels).
fn mg_vs_lu(name: &str, spot: &Spot2d<'_>, pin: usize, coarsest: usize, max_factor: f64) -> (f64, f64, usize) {
    let lu = spot.solve_with(pin, SolverChoice::Direct).unwrap();
    assert_eq!(lu.method, "direct");
    let (rho, st, dropped) = mg::solve_to(spot, lu.pinned, coarsest, mg::TENSOR_ITERATIVE_TOL).unwrap();
    let d = rel_diff(&rho, &lu.rho);
    // the iteration starts from relative residual 1: the mean reduction per outer
    // iteration (a V-cycle, or a BiCGStab step of two V-cycles)
    let factor = st.residual.powf(1.0 / st.iterations as f64);
    eprintln!(
        "{name} ({} x {} cells, {} levels, coarsest {}): multigrid vs LU {d:.2e}, {} iterations ({} V-cycles, krylov {}), \
         residual {:.1e}, convergence factor {factor:.3}, dropped row {dropped:.1e} (LU {:.1e})",
        spot.grid.ns,
        spot.grid.nt,
        st.levels,
        st.coarsest_cells,
        st.iterations,
        st.vcycles,
        st.krylov,
        st.residual,
        lu.dropped_row_residual
    );
    assert!(st.levels >= 3, "{name}: {st:?}");
    assert!(d <= 1e-9, "{name}: {d}");
    assert!(factor < max_factor, "{name}: {factor}");
    if lu.pinned.is_some() {
        assert!(dropped < 1e-9 && dropped > 0.0 || dropped == 0.0, "{name}: {dropped}");
    }
    // the public path picks the multigrid on request and gives the same answer
    let via = spot.solve_with(pin, SolverChoice::Multigrid).unwrap();
    assert_eq!(via.method, "multigrid");
    assert!(rel_diff(&via.rho, &lu.rho) <= 1e-9);
    assert_eq!(via.pinned, lu.pinned);
    (d, factor, st.levels)
}

#[test]
fn annulus_walls_only_pinned() {
    // Couette drift (exact, axisymmetric) on the full annulus, walls only: singular, pinned.
    // Cells of aspect ratio 0.8-2.4 (r h_theta / h_r): the point smoother and the 2x2
    // coarsening converge fast
    let g = TensorGrid::annulus(10.0, 30.0, 64, 256).unwrap();
    let d = couette_drift(&g);
    let b = Bcs2d::walls(&g);
    let spot = Spot2d { grid: &g, drift: &d, spot_size: 3.0, bcs: &b };
    mg_vs_lu("annulus Couette, walls only (pinned)", &spot, 0, 64, 0.3);
    // cells of aspect ratio 6-9 (the Couette2D preset's kind of grid: fine radially,
    // coarse azimuthally): the 2x2 coarsening with a point smoother converges slowly
    // there (semi-coarsening or line smoothing would be needed), BiCGStab still reaches
    // the tolerance
    let g = TensorGrid::annulus(20.0, 30.0, 64, 128).unwrap();
    let d = couette_drift(&g);
    let b = Bcs2d::walls(&g);
    let spot = Spot2d { grid: &g, drift: &d, spot_size: 3.0, bcs: &b };
    mg_vs_lu("annulus Couette, anisotropic cells, walls only (pinned)", &spot, 0, 64, 0.6);
    // a non-axisymmetric drift and balanced fluxes: still singular, pinned elsewhere
    let g = TensorGrid::annulus(10.0, 30.0, 64, 256).unwrap();
    let d = drift(&g, 0.0);
    let mut b = Bcs2d::walls(&g);
    b.s_lo[3] = FaceBc::Flux(1.0);
    b.s_hi[70] = FaceBc::Flux(-10.0 / 30.0);
    let spot = Spot2d { grid: &g, drift: &d, spot_size: 3.0, bcs: &b };
    mg_vs_lu("annulus wavy drift, balanced fluxes (pinned at the source)", &spot, g.idx(0, 3), 64, 0.3);
}

#[test]
fn sector_with_an_outflow_face() {
    // sector closed by radial walls, a source on the inner arc, outflow on the outer arc
    // (the drift points outwards), a source on one radial wall
    let g = TensorGrid::sector(10.0, 20.0, 0.2, 1.7, 64, 96).unwrap();
    let d = drift(&g, 0.6);
    let mut b = Bcs2d::walls(&g);
    for j in 10..40 {
        b.s_lo[j] = FaceBc::Flux(1.0);
    }
    b.s_hi = vec![FaceBc::Outflow; g.nt];
    for i in 5..15 {
        b.t_lo[i] = FaceBc::Flux(0.5);
    }
    let spot = Spot2d { grid: &g, drift: &d, spot_size: 3.0, bcs: &b };
    let (.., levels) = mg_vs_lu("sector, outflow arc", &spot, 0, 64, 0.3);
    assert!(levels >= 3);
}

#[test]
fn periodic_planar_grid() {
    let g = TensorGrid::planar(-10.0, 0.0, 0.0, 30.0, 64, 128, true).unwrap();
    let d = drift(&g, -0.2);
    let mut b = Bcs2d::walls(&g);
    for j in 10..30 {
        b.s_hi[j] = FaceBc::Flux(1.0);
        b.s_lo[j + 50] = FaceBc::Dirichlet(0.0);
    }
    b.s_lo[100] = FaceBc::Dirichlet(0.5);
    let spot = Spot2d { grid: &g, drift: &d, spot_size: 3.0, bcs: &b };
    mg_vs_lu("planar periodic, sources and sinks", &spot, 0, 64, 0.3);
    // walls only, pinned at the top
    let b = Bcs2d::walls(&g);
    let spot = Spot2d { grid: &g, drift: &d, spot_size: 3.0, bcs: &b };
    mg_vs_lu("planar periodic, walls only (pinned)", &spot, g.idx(g.ns - 1, 0), 64, 0.3);
    // side walls (not periodic)
    let g = TensorGrid::planar(-10.0, 0.0, 0.0, 30.0, 64, 128, false).unwrap();
    let d = drift(&g, -0.2);
    let mut b = Bcs2d::walls(&g);
    for j in 10..30 {
        b.s_hi[j] = FaceBc::Flux(1.0);
        b.s_lo[j + 50] = FaceBc::Dirichlet(0.0);
    }
    let spot = Spot2d { grid: &g, drift: &d, spot_size: 3.0, bcs: &b };
    mg_vs_lu("planar side walls", &spot, 0, 64, 0.3);
}

#[test]
fn periodic_stencil_is_its_csc() {
    // the row form (with the wrap) and the CSC are the same operator, also for nt = 2
    // (w and e then couple the same two cells)
    for nt in [2usize, 3, 8] {
        let g = TensorGrid { nt, ..TensorGrid::annulus(20.0, 30.0, 6, 8).unwrap() };
        let d = drift(&g, 0.1);
        let mut b = Bcs2d::walls(&g);
        b.s_lo[0] = FaceBc::Dirichlet(1.0);
        let spot = Spot2d { grid: &g, drift: &d, spot_size: 3.0, bcs: &b };
        let st = spot.build_stencil().unwrap();
        assert!(st.periodic_x);
        let x: Vec<f64> = (0..g.len()).map(|k| 1.0 + ((k * 7) % 5) as f64).collect();
        let mut y = vec![0.0; g.len()];
        st.apply(&x, &mut y);
        let y2 = st.to_csc().matvec(&x);
        assert!(rel_diff(&y, &y2) < 1e-14, "nt = {nt}");
        // every column of the singular walls-only operator sums to zero but the Dirichlet one
        let sys = st.to_csc();
        for c in 1..g.len() {
            let sum: f64 = (sys.col_ptr[c]..sys.col_ptr[c + 1]).map(|p| sys.values[p]).sum();
            assert!(sum.abs() < 1e-12, "nt = {nt}, column {c}: {sum}");
        }
    }
}

#[test]
fn refuses_multigrid_where_the_grid_does_not_halve() {
    let g = TensorGrid::annulus(20.0, 30.0, 50, 127).unwrap();
    let d = drift(&g, 0.0);
    let b = Bcs2d::walls(&g);
    let spot = Spot2d { grid: &g, drift: &d, spot_size: 3.0, bcs: &b };
    assert!(matches!(
        spot.solve_with(0, SolverChoice::Multigrid),
        Err(crate::error::SfrError::InvalidParameter { name: "solver", .. })
    ));
    // auto: the direct solver on a small grid
    assert_eq!(spot.solve_with(0, SolverChoice::Auto).unwrap().method, "direct");
}

#[test]
fn couette_2d_by_multigrid_equals_the_1d_couette() {
    // the grid of polar/tests.rs with 128 azimuthal cells (halves to 64 x 50)
    let params = |solver| Couette2dParams {
        phi_deg: 30.0,
        spot_size: 3.0,
        r_w: 20.0,
        r_outer: 30.0,
        cell: 0.1,
        cell_t: 1.473,
        frame: Frame2d::TwoWalls { v_lo: 1.0, v_hi: 0.0 },
        convolution: Some((Kernel::Disk, Normalisation::UStar)),
        faces: FaceDrift::Exact,
        solver,
    };
    let one = oned::couette(&oned::CouetteParams {
        phi_deg: 30.0,
        spot_size: 3.0,
        r_w: 20.0,
        r_outer: 30.0,
        cell: 0.1,
        kernel: Some(Kernel::Disk),
        normalisation: Normalisation::UStar,
        scheme: FluxScheme::ScharfetterGummel,
    })
    .unwrap()
    .profile;
    let mg = couette_2d(&params(SolverChoice::Multigrid)).unwrap();
    let lu = couette_2d(&params(SolverChoice::Direct)).unwrap();
    assert_eq!((mg.method, lu.method), ("multigrid", "direct"));
    assert_eq!(mg.grid.nt, 128);
    let maxdiff = |a: &[f64], b: &[f64]| a.iter().zip(b).fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
    let n1: Vec<f64> = one.u.iter().map(|v| v / one.u[0]).collect();
    let d_ustar = maxdiff(&mg.profile_u_star, &one.u_star);
    let d_rho = maxdiff(&mg.profile_rho, &one.rho);
    let d_norm = maxdiff(&mg.normalised_profile(Wall::Lo), &n1);
    let d_lu = maxdiff(&mg.profile_u_star, &lu.profile_u_star);
    let d_lu_u = maxdiff(&mg.profile_u, &lu.profile_u);
    eprintln!(
        "couette_2d by multigrid ({} x {} cells, {} iterations): max|u* 2D - 1D| = {d_ustar:.2e}, max|rho 2D - 1D| = \
         {d_rho:.2e}, max|u/u0 2D - 1D| = {d_norm:.2e}; vs the LU: u* {d_lu:.2e}, u {d_lu_u:.2e}; dropped row {:.1e}",
        mg.grid.ns, mg.grid.nt, mg.iterations, mg.dropped_row_residual
    );
    // issue 14: Couette2D on the polar multigrid equals the 1D Couette to <= 5e-5
    assert!(d_norm <= 5e-5, "{d_norm}");
    assert!(d_ustar <= 1e-9 && d_rho <= 1e-9, "{d_ustar} {d_rho}");
    assert!(d_lu <= 1e-9 && d_lu_u <= 1e-9, "{d_lu} {d_lu_u}");
    assert!(mg.t_variation < 1e-10 && mg.divergence < 1e-10, "{} {}", mg.t_variation, mg.divergence);
    assert!(mg.dropped_row_residual < 1e-9);
}
