//! The labelled tensor-grid domain, the stress sources and [`solve_flow`].

use super::sfr::*;
use super::*;
use crate::drift::drift_at;
use crate::error::SfrError;
use crate::mesh::{BoundaryKind, WallMotion};
use crate::oned::Normalisation;
use crate::stress::exact::{CouetteState, PlateDragState};
use crate::stress::{MohrCoulomb, StressField};
use crate::velocity::Kernel;

fn wall(name: &str, m: WallMotion) -> Boundary {
    Boundary { name: name.into(), kind: BoundaryKind::Wall(m) }
}

fn fixed(name: &str) -> Boundary {
    wall(name, WallMotion::Fixed)
}

fn maxdiff(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len());
    a.iter().zip(b).fold(0.0, |m, (x, y)| m.max((x - y).abs()))
}

fn invalid_name(r: crate::error::Result<impl std::fmt::Debug>) -> (&'static str, String) {
    match r {
        Err(SfrError::InvalidParameter { name, value, .. }) => (name, value),
        other => panic!("expected an invalid parameter, got {other:?}"),
    }
}

/// `[a, b, ...]` with `.2e` (errors) or `.2` (orders).
fn list(v: &[f64], sci: bool) -> String {
    let items: Vec<String> = v.iter().map(|x| if sci { format!("{x:.2e}") } else { format!("{x:.2}") }).collect();
    format!("[{}]", items.join(", "))
}

fn flow(amplitude: AmplitudeRule, reference: Wall, faces: FaceDrift) -> TensorFlowParams {
    TensorFlowParams {
        spot_size: 3.0,
        convolution: Some((Kernel::Disk, Normalisation::UStar)),
        amplitude,
        reference,
        solver: SolverChoice::Auto,
        faces,
    }
}

#[test]
fn domain_validation_names_what_is_wrong() {
    let g = TensorGrid::annulus(20.0, 30.0, 8, 12).unwrap();
    let ok = TensorDomain::walled(g, fixed("inner"), fixed("outer"), None).unwrap();
    assert_eq!(ok.bcs(), Bcs2d::walls(&g));
    // duplicate and empty names, kinds, labels out of range, wrong lengths
    let dup = TensorDomain::walled(g, fixed("w"), fixed("w"), None);
    assert_eq!(invalid_name(dup), ("boundary name", "'w'".to_string()));
    assert_eq!(invalid_name(TensorDomain::walled(g, fixed(""), fixed("w"), None)).0, "boundary name");
    let bad_kind =
        TensorDomain::walled(g, fixed("a"), Boundary { name: "b".into(), kind: BoundaryKind::SourceFlux(-1.0) }, None);
    assert_eq!(invalid_name(bad_kind).0, "flux");
    let mut d = ok.clone();
    d.s_hi[3] = 2;
    assert_eq!(invalid_name(d.validate()).0, "face label");
    let mut d = ok.clone();
    d.t_lo = vec![0; g.ns];
    assert!(matches!(d.validate(), Err(SfrError::Shape(m)) if m.contains("t_lo") && m.contains("periodic")));
    let mut d = ok.clone();
    d.s_lo.pop();
    assert!(matches!(d.validate(), Err(SfrError::Shape(m)) if m.contains("s_lo")));
    let sec = TensorGrid::sector(20.0, 30.0, 0.0, 1.0, 8, 6).unwrap();
    assert!(matches!(TensorDomain::walled(sec, fixed("a"), fixed("b"), None), Err(SfrError::Shape(_))));
    // the spot conditions are the kinds' own
    let mut d = TensorDomain::walled(sec, fixed("a"), fixed("b"), Some((fixed("c"), fixed("d")))).unwrap();
    d.boundaries.push(Boundary { name: "gate".into(), kind: BoundaryKind::SourceFlux(2.0) });
    d.boundaries.push(Boundary { name: "hole".into(), kind: BoundaryKind::Absorbing });
    d.s_hi[2] = 4;
    d.t_lo[5] = 5;
    let b = d.bcs();
    assert_eq!(b.s_hi[2], FaceBc::Flux(2.0));
    assert_eq!(b.t_lo[5], FaceBc::Dirichlet(0.0));
    assert_eq!(b.s_lo, vec![FaceBc::Wall; 6]);
    assert_eq!((b.t_lo.len(), b.t_hi.len()), (8, 8));
}

#[test]
fn wall_speeds_come_from_the_wall_motions() {
    let polar = TensorGrid::annulus(20.0, 30.0, 8, 12).unwrap();
    let planar = TensorGrid::planar(-10.0, 0.0, 0.0, 10.0, 8, 12, true).unwrap();
    let rot = |omega: f64, cx: f64, cy: f64| WallMotion::Rotating { omega, cx, cy };
    let tr = |vx: f64, vy: f64| WallMotion::Translating { vx, vy };
    let d = TensorDomain::walled(polar, wall("inner", rot(0.05, 0.0, 0.0)), wall("outer", rot(-0.1, 0.0, 0.0)), None)
        .unwrap();
    assert_eq!(d.wall_speed(Wall::Lo).unwrap(), 0.05 * 20.0);
    assert_eq!(d.wall_speed(Wall::Hi).unwrap(), -0.1 * 30.0);
    let d = TensorDomain::walled(planar, wall("bed", tr(-0.3, 0.0)), wall("plate", tr(0.7, 0.0)), None).unwrap();
    assert_eq!((d.wall_speed(Wall::Lo).unwrap(), d.wall_speed(Wall::Hi).unwrap()), (-0.3, 0.7));
    // motions at rest in any form have speed 0
    for m in [WallMotion::Fixed, tr(0.0, 0.0), rot(0.0, 3.0, 1.0)] {
        for g in [polar, planar] {
            assert_eq!(tangential_speed(&g, &m, g.s_lo, "w").unwrap(), 0.0);
        }
    }
    // not a rigid motion tangential to the wall: refused, naming the boundary
    for (g, m) in
        [(polar, rot(1.0, 1.0, 0.0)), (polar, tr(1.0, 0.0)), (planar, tr(1.0, 0.5)), (planar, rot(1.0, 0.0, 0.0))]
    {
        let d = TensorDomain::walled(g, wall("inner wall", m), fixed("outer"), None).unwrap();
        let (name, value) = invalid_name(d.wall_speed(Wall::Lo));
        assert_eq!(name, "wall motion");
        assert!(value.contains("'inner wall'"), "{value}");
    }
    // a non-wall on an s-side, two motions on one s-side, a moving t-wall
    let d =
        TensorDomain::walled(polar, Boundary { name: "top".into(), kind: BoundaryKind::Absorbing }, fixed("o"), None)
            .unwrap();
    assert!(invalid_name(d.wall_speed(Wall::Lo)).1.contains("'top'"));
    let mut d = TensorDomain::walled(polar, wall("a", rot(0.05, 0.0, 0.0)), fixed("o"), None).unwrap();
    d.boundaries.push(wall("b", rot(0.06, 0.0, 0.0)));
    d.s_lo[4] = 2;
    assert!(invalid_name(d.wall_speed(Wall::Lo)).1.contains("'b'"));
    d.boundaries[2] = wall("b", rot(0.05, 0.0, 0.0));
    assert_eq!(d.wall_speed(Wall::Lo).unwrap(), 0.05 * 20.0);
    let sec = TensorGrid::sector(20.0, 30.0, 0.0, 1.0, 8, 6).unwrap();
    let d =
        TensorDomain::walled(sec, fixed("a"), fixed("b"), Some((fixed("c"), wall("d", rot(0.1, 0.0, 0.0))))).unwrap();
    assert!(invalid_name(d.check_t_walls_at_rest()).1.contains("'d'"));
    // the presets' rotations give back the wall speed: exactly where a float omega
    // does, else within one ulp
    let mut exact = 0;
    for k in 0..2000 {
        let (v, r) = (0.01 + 0.0137 * k as f64, 3.0 + 0.071 * k as f64);
        let WallMotion::Rotating { omega, .. } = rotation_with_speed(v, r) else { panic!("v = {v} is not 0") };
        let back = omega * r;
        exact += usize::from(back == v);
        assert!((back - v).abs() <= v.next_up() - v, "{v} {r} {back}");
    }
    eprintln!("rotation_with_speed: omega r == v exactly for {exact} of 2000 (v, r)");
    assert!(exact >= 1500, "{exact}");
    assert_eq!(rotation_with_speed(0.0, 20.0), WallMotion::Fixed);
    assert_eq!(rotation_with_speed(1.0, 20.0), WallMotion::Rotating { omega: 0.05, cx: 0.0, cy: 0.0 });
}

#[test]
fn solve_flow_refuses_inconsistent_flows() {
    let st = CouetteState::new(30.0, 20.0, 1.0).unwrap();
    let stress = TensorStress::Exact(ExactState::Couette(st));
    let g = TensorGrid::annulus(20.0, 30.0, 20, 130).unwrap();
    let inner = wall("inner wall", WallMotion::Rotating { omega: 0.05, cx: 0.0, cy: 0.0 });
    let both = TensorDomain::walled(
        g,
        inner.clone(),
        wall("outer wall", WallMotion::Rotating { omega: 0.01, cx: 0.0, cy: 0.0 }),
        None,
    )
    .unwrap();
    let p = flow(AmplitudeRule::OneWall(Wall::Lo), Wall::Lo, FaceDrift::Exact);
    let (name, value) = invalid_name(solve_flow(&both, &stress, &p));
    assert!(name == "amplitude" && value.contains("'outer wall'"), "{name} {value}");
    assert!(solve_flow(&both, &stress, &TensorFlowParams { amplitude: AmplitudeRule::TwoWalls, ..p }).is_ok());
    // the stress source must fit the grid; a gridded field has no exact face drift
    let planar = TensorGrid::planar(-10.0, 0.0, 0.0, 10.0, 20, 12, true).unwrap();
    let pd =
        TensorDomain::walled(planar, fixed("bed"), wall("plate", WallMotion::Translating { vx: 1.0, vy: 0.0 }), None)
            .unwrap();
    let plate_p = TensorFlowParams { amplitude: AmplitudeRule::OneWall(Wall::Hi), reference: Wall::Hi, ..p };
    assert_eq!(invalid_name(solve_flow(&pd, &stress, &plate_p)).0, "grid");
    let field = ExactState::Couette(st).sample(&g).unwrap();
    let gridded = TensorStress::Field { mat: st.mat, field, body: (0.0, 0.0) };
    assert_eq!(
        invalid_name(solve_flow(&both, &gridded, &TensorFlowParams { amplitude: AmplitudeRule::TwoWalls, ..p })).0,
        "faces"
    );
}

/// `p = 2 + 0.3 x - 0.2 y + 0.01 x y + 0.002 x² + 0.0004 x³ + 0.0003 x y²` (cubic: the
/// planar differences are not exact) and its gradient, lab components.
fn smooth_p(x: f64, y: f64) -> (f64, (f64, f64)) {
    let p = 2.0 + 0.3 * x - 0.2 * y + 0.01 * x * y + 0.002 * x * x + 0.0004 * x.powi(3) + 0.0003 * x * y * y;
    let gx = 0.3 + 0.01 * y + 0.004 * x + 0.0012 * x * x + 0.0003 * y * y;
    let gy = -0.2 + 0.01 * x + 0.0006 * x * y;
    (p, (gx, gy))
}

#[test]
fn gridded_drift_uses_the_metric_to_second_order() {
    // a smooth non-1D field on an annulus, a sector and a walled planar grid: the
    // drift of the gridded field against drift_at with the exact gradient, refined 4x
    let mat = MohrCoulomb::from_degrees(30.0).unwrap();
    let body = (0.1, -1.0);
    type Make = fn(usize) -> TensorGrid;
    let grids: [(&str, Make); 3] = [
        ("annulus", |n| TensorGrid::annulus(10.0, 20.0, n, 6 * n).unwrap()),
        ("sector", |n| TensorGrid::sector(10.0, 20.0, 0.2, 1.2, n, n).unwrap()),
        ("planar", |n| TensorGrid::planar(-5.0, 5.0, 0.0, 10.0, n, n, false).unwrap()),
    ];
    for (label, make) in grids {
        let mut errs = Vec::new();
        for n in [16usize, 32, 64] {
            let g = make(n);
            let (mut p, mut psi) = (Vec::new(), Vec::new());
            for i in 0..g.ns {
                for j in 0..g.nt {
                    let (x, y) = g.centre(i, j);
                    p.push(smooth_p(x, y).0);
                    psi.push(0.4 + 0.05 * x - 0.03 * y);
                }
            }
            let stress = TensorStress::Field { mat, field: StressField { p, psi: psi.clone() }, body };
            let (d, undefined) = stress.drift(&g, FaceDrift::CellMean).unwrap();
            assert_eq!(undefined, 0);
            let mut e: f64 = 0.0;
            for i in 0..g.ns {
                for j in 0..g.nt {
                    let k = g.idx(i, j);
                    let (x, y) = g.centre(i, j);
                    let (gx, gy) = smooth_p(x, y).1;
                    let (dx, dy) = drift_at(&mat, psi[k], gx, gy, body).unwrap();
                    let (es, et) = g.basis(j);
                    let (ds, dt) = (dx * es.0 + dy * es.1, dx * et.0 + dy * et.1);
                    e = e.max((d.ds[k] - ds).abs()).max((d.dt[k] - dt).abs());
                }
            }
            errs.push(e);
        }
        let orders: Vec<f64> = errs.windows(2).map(|w| (w[0] / w[1]).log2()).collect();
        eprintln!(
            "gridded drift on the {label}: max error {}, measured orders {}",
            list(&errs, true),
            list(&orders, false)
        );
        assert!(orders.iter().all(|o| *o > 1.8), "{label}: {orders:?}");
        assert!(errs[2] < 1e-3, "{label}: {errs:?}");
    }
}

/// Errors of the cell-mean face drift of the gridded state against the exact face
/// drift: max over the interior faces at distance >= `away` from the moving wall, over
/// all interior faces, and over the two boundary faces (where the rule takes the cell
/// value); and the largest difference of the cell drifts.
fn face_errors(state: ExactState, g: &TensorGrid, from_wall: impl Fn(f64) -> f64, away: f64) -> [f64; 4] {
    let field = state.sample(g).unwrap();
    let stress = TensorStress::Field { mat: state.material(), field, body: state.body() };
    let (d, undefined) = stress.drift(g, FaceDrift::CellMean).unwrap();
    assert_eq!(undefined, 0);
    let (exact, _) = TensorStress::Exact(state).drift(g, FaceDrift::Exact).unwrap();
    let cells = maxdiff(&d.ds, &exact.ds).max(maxdiff(&d.dt, &exact.dt));
    let (mut far, mut inner, mut ends): (f64, f64, f64) = (0.0, 0.0, 0.0);
    for i in 0..=g.ns {
        let e = (d.on_s_face(g, i, 0) - exact.on_s_face(g, i, 0)).abs();
        if i == 0 || i == g.ns {
            ends = ends.max(e);
            continue;
        }
        inner = inner.max(e);
        if from_wall(g.sf(i)) >= away {
            far = far.max(e);
        }
    }
    [far, inner, ends, cells]
}

#[test]
fn gridded_couette_and_plate_states_give_the_exact_drift() {
    // p depends on s only and the body force (none, or gravity) is along e_s, so
    // F_net is along e_s and only its sign enters the unit drift: the cell drifts equal
    // the exact ones to round-off. The face drift (mean of two cells) then differs from
    // the exact face drift by the interpolation error: O(h²) on interior faces away from
    // the moving wall, lower next to it (dpsi/ds is infinite at the wall), and O(h) on
    // the two boundary faces, which take the cell value.
    let couette = ExactState::Couette(CouetteState::new(30.0, 20.0, 1.0).unwrap());
    let plate = ExactState::PlateDrag(PlateDragState::new(30.0, 10.0, 1.0).unwrap());
    type Case = (&'static str, ExactState, fn(usize) -> TensorGrid, fn(f64) -> f64);
    let cases: [Case; 2] = [
        ("Couette", couette, |n| TensorGrid::annulus(20.0, 30.0, n, 16).unwrap(), |r| r - 20.0),
        ("plate drag", plate, |n| TensorGrid::planar(-40.0, 0.0, 0.0, 40.0, 4 * n, 16, true).unwrap(), |y| -y),
    ];
    for (label, state, make, from_wall) in cases {
        let mut errs: [Vec<f64>; 3] = Default::default();
        for n in [50usize, 100, 200, 400] {
            let e = face_errors(state, &make(n), from_wall, 2.0);
            assert!(e[3] < 1e-12, "{label}, {n} cells: {:.2e}", e[3]);
            for (v, x) in errs.iter_mut().zip(e) {
                v.push(x);
            }
        }
        let order = |e: &[f64]| e.windows(2).map(|w| (w[0] / w[1]).log2()).collect::<Vec<f64>>();
        let o: Vec<Vec<f64>> = errs.iter().map(|e| order(e)).collect();
        eprintln!(
            "gridded {label} face drift vs exact (h = 0.2 .. 0.025 d): interior faces >= 2 d from the moving wall {} \
             (orders {}), all interior faces {} (orders {}), boundary faces {} (orders {})",
            list(&errs[0], true),
            list(&o[0], false),
            list(&errs[1], true),
            list(&o[1], false),
            list(&errs[2], true),
            list(&o[2], false)
        );
        assert!(o[0].iter().all(|x| *x > 1.9), "{label}: {:?}", o[0]);
        // measured: all interior faces 1.59 (Couette) / 1.97 (plate), boundary faces 0.97-1.00
        assert!(o[1].iter().all(|x| *x > 1.4) && o[2].iter().all(|x| *x > 0.9), "{label}: {o:?}");
    }
}

fn couette_from(stress: &TensorStress, cell: f64, faces: FaceDrift) -> Sfr2dSolution {
    let (nr, nth) = couette_2d_shape(20.0, 30.0, cell, 1.5).unwrap();
    let g = TensorGrid::annulus(20.0, 30.0, nr, nth).unwrap();
    let d =
        TensorDomain::walled(g, wall("inner wall", rotation_with_speed(1.0, 20.0)), fixed("outer wall"), None).unwrap();
    solve_flow(&d, stress, &flow(AmplitudeRule::TwoWalls, Wall::Lo, faces)).unwrap()
}

#[test]
fn couette_2d_from_the_gridded_stress() {
    // Couette2D run from the Couette stress sampled at the cell centres (cell-mean face
    // drift) against the preset (exact face drift) at three radial cells: the difference
    // is the face rule's discretisation error, and it must fall under refinement; with
    // the cell-mean rule on both sides the runs agree to round-off (equal cell drifts).
    let st = CouetteState::new(30.0, 20.0, 1.0).unwrap();
    let base = Couette2dParams {
        phi_deg: 30.0,
        spot_size: 3.0,
        r_w: 20.0,
        r_outer: 30.0,
        cell: 0.1,
        cell_t: 1.5,
        frame: Frame2d::TwoWalls { v_lo: 1.0, v_hi: 0.0 },
        convolution: Some((Kernel::Disk, Normalisation::UStar)),
        faces: FaceDrift::Exact,
        solver: SolverChoice::Auto,
    };
    let mut diffs = Vec::new();
    for cell in [0.2, 0.1, 0.05] {
        let exact = couette_2d(&Couette2dParams { cell, ..base }).unwrap();
        let g = exact.grid;
        let field = ExactState::Couette(st).sample(&g).unwrap();
        let gridded =
            couette_from(&TensorStress::Field { mat: st.mat, field, body: (0.0, 0.0) }, cell, FaceDrift::CellMean);
        let mean = couette_2d(&Couette2dParams { cell, faces: FaceDrift::CellMean, ..base }).unwrap();
        let same = maxdiff(&gridded.profile_u, &mean.profile_u).max(maxdiff(&gridded.u.ux, &mean.u.ux));
        let d_u = maxdiff(&gridded.normalised_profile(Wall::Lo), &exact.normalised_profile(Wall::Lo));
        let d_star = maxdiff(&gridded.profile_u_star, &exact.profile_u_star);
        eprintln!(
            "Couette2D, cell {cell}: gridded stress vs exact drift max|u/u0| {d_u:.2e}, max|u*| {d_star:.2e}; \
             vs the cell-mean exact run {same:.1e}; undefined drift cells {}",
            gridded.drift_undefined
        );
        assert!(same < 1e-12, "{same}");
        assert_eq!(gridded.drift_undefined, 0);
        diffs.push(d_u.max(d_star));
    }
    let orders: Vec<f64> = diffs.windows(2).map(|w| (w[0] / w[1]).log2()).collect();
    eprintln!("Couette2D gridded vs exact: {}, measured orders {}", list(&diffs, true), list(&orders, false));
    // the difference converges at the order of the face drift next to the moving wall
    // (measured 1.48, 1.50; 6.2e-4, 2.2e-4, 7.8e-5), well inside the 1e-3 by which the
    // preset may differ from the 1D Couette
    assert!(orders.iter().all(|o| *o > 1.3), "{orders:?}");
    assert!(diffs[1] < 5e-4, "{diffs:?}");
}

#[test]
fn plate_drag_2d_from_the_gridded_stress() {
    let st = PlateDragState::new(30.0, 10.0, 1.0).unwrap();
    let base = Plate2dParams {
        phi_deg: 30.0,
        spot_size: 5.0,
        q0: 10.0,
        depth: 40.0,
        width: 40.0,
        cell: 0.1,
        cell_t: 2.5,
        frame: Frame2d::OneWall { wall: Wall::Hi, v: 1.0 },
        convolution: Some((Kernel::Disk, Normalisation::UStar)),
        faces: FaceDrift::Exact,
        solver: SolverChoice::Auto,
    };
    let mut diffs = Vec::new();
    for cell in [0.2, 0.1, 0.05] {
        let exact = plate_drag_2d(&Plate2dParams { cell, ..base }).unwrap();
        let g = exact.grid;
        let field = ExactState::PlateDrag(st).sample(&g).unwrap();
        let d =
            TensorDomain::walled(g, fixed("bed"), wall("plate", WallMotion::Translating { vx: 1.0, vy: 0.0 }), None)
                .unwrap();
        let stress = TensorStress::Field { mat: st.mat, field, body: (0.0, -1.0) };
        let p = TensorFlowParams {
            spot_size: 5.0,
            ..flow(AmplitudeRule::OneWall(Wall::Hi), Wall::Hi, FaceDrift::CellMean)
        };
        let gridded = solve_flow(&d, &stress, &p).unwrap();
        let mean = plate_drag_2d(&Plate2dParams { cell, faces: FaceDrift::CellMean, ..base }).unwrap();
        let same = maxdiff(&gridded.profile_u, &mean.profile_u).max(maxdiff(&gridded.u.ux, &mean.u.ux));
        let d_u = maxdiff(&gridded.normalised_profile(Wall::Hi), &exact.normalised_profile(Wall::Hi));
        let d_star = maxdiff(&gridded.profile_u_star, &exact.profile_u_star);
        eprintln!(
            "PlateDrag2D, cell {cell}: gridded stress vs exact drift max|u/u0| {d_u:.2e}, max|u*| {d_star:.2e}; \
             vs the cell-mean exact run {same:.1e}"
        );
        assert!(same < 1e-12, "{same}");
        diffs.push(d_u.max(d_star));
    }
    let orders: Vec<f64> = diffs.windows(2).map(|w| (w[0] / w[1]).log2()).collect();
    eprintln!("PlateDrag2D gridded vs exact: {}, measured orders {}", list(&diffs, true), list(&orders, false));
    // measured second order here (1.95, 1.98; 2.4e-4, 6.1e-5, 1.5e-5): all interior
    // faces converge at 1.95-1.99 for this state
    assert!(orders.iter().all(|o| *o > 1.8), "{orders:?}");
    assert!(diffs[1] < 2e-4, "{diffs:?}");
}

#[test]
fn solve_flow_runs_a_sector() {
    // the sector Couette of polar/tests.rs (radial walls at rest, inner arc moving,
    // cell-mean faces) posed as a labelled domain: the same numbers as the engine
    // given the same drift, conditions and frame
    let (r_in, r_out) = (20.0, 30.0);
    let g = TensorGrid::sector(r_in, r_out, 0.0, 0.5, 100, 24).unwrap();
    let st = CouetteState::new(30.0, r_in, 1.0).unwrap();
    let stress = TensorStress::Exact(ExactState::Couette(st));
    let d = TensorDomain::walled(
        g,
        wall("inner wall", rotation_with_speed(1.0, r_in)),
        fixed("outer wall"),
        Some((fixed("wall at theta0"), fixed("wall at theta1"))),
    )
    .unwrap();
    let p = flow(AmplitudeRule::OneWall(Wall::Lo), Wall::Lo, FaceDrift::CellMean);
    let sol = solve_flow(&d, &stress, &p).unwrap();
    let (drift, _) = stress.drift(&g, FaceDrift::CellMean).unwrap();
    let bcs = Bcs2d::walls(&g);
    let spot = Spot2d { grid: &g, drift: &drift, spot_size: 3.0, bcs: &bcs };
    let engine = Sfr2dProblem {
        spot,
        frame: Frame2d::OneWall { wall: Wall::Lo, v: 1.0 },
        reference: Wall::Lo,
        convolution: p.convolution,
        solver: SolverChoice::Auto,
    }
    .solve()
    .unwrap();
    assert_eq!(sol.profile_u, engine.profile_u);
    assert_eq!(sol.u.ux, engine.u.ux);
    assert!(sol.t_variation > 0.1);
    // two rigid motions on a sector are refused by the engine's frame rule
    let two = TensorFlowParams { amplitude: AmplitudeRule::TwoWalls, ..p };
    assert_eq!(invalid_name(solve_flow(&d, &stress, &two)).0, "frame");
}
