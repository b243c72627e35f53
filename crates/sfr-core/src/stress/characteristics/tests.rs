//! Checks of the characteristic solver against exact solutions nobody here wrote.

use super::lattice::{march, End, March};
use super::*;
use crate::presets::stress_fields::{footing, half_space, hopper, infinite_slope_at, retaining_wall, silo, Base};
use crate::stress::exact::{HeapState, PlateDragState};
use std::f64::consts::FRAC_PI_2;

fn nq_exact(phi_deg: f64) -> f64 {
    let phi = phi_deg.to_radians();
    (PI * phi.tan()).exp() * (std::f64::consts::FRAC_PI_4 + 0.5 * phi).tan().powi(2)
}

fn psi_err(a: f64, b: f64) -> f64 {
    (a - unwrap_pi(b, a)).abs()
}

#[test]
fn level_surface_with_surcharge_is_the_active_state() {
    for &(phi, q) in &[(30.0, 2.0), (20.0, 0.5), (40.0, 0.0)] {
        let sol = half_space(phi, 0.0, q, Branch::Active, 10.0, 40).unwrap();
        let s = sol.moc.mat.s();
        let mut err: f64 = 0.0;
        for nd in &sol.mesh.nodes {
            let p = (q - nd.y) / (1.0 + s);
            err = err.max((nd.p - p).abs() / (1.0 + p)).max(psi_err(nd.psi, FRAC_PI_2));
        }
        println!("active state phi={phi} q={q}: max error {err:.3e} over {} nodes", sol.mesh.len());
        assert!(err < 1e-10, "{err}");
        // Depth reached: the triangle of dependence, apex at 5 / tan(eps).
        let ymin = sol.mesh.nodes.iter().map(|n| n.y).fold(0.0, f64::min);
        let apex = -5.0 / sol.moc.eps().tan();
        assert!((ymin - apex).abs() < 1e-9 * apex.abs(), "{ymin} {apex}");
    }
}

#[test]
fn level_surface_passive_is_rankine_passive() {
    let sol = half_space(30.0, 0.0, 1.0, Branch::Passive, 10.0, 30).unwrap();
    let s = sol.moc.mat.s();
    let mut err: f64 = 0.0;
    for nd in &sol.mesh.nodes {
        // sigma_yy = q - y = p (1 + s) with psi = 0 (major horizontal): p (1 - s cos 0)
        let p = (1.0 - nd.y) / (1.0 - s);
        err = err.max((nd.p - p).abs() / p).max(psi_err(nd.psi, 0.0));
    }
    println!("passive level state: max error {err:.3e}");
    assert!(err < 1e-10, "{err}");
}

#[test]
fn inclined_surface_is_the_infinite_slope_state() {
    for &(phi, beta, w) in &[(30.0, 20.0, 1.0), (35.0, -25.0, 0.3), (30.0, 29.0, 0.0), (25.0, 10.0, 2.0)] {
        for br in [Branch::Active, Branch::Passive] {
            let sol = half_space(phi, beta, w, br, 8.0, 32).unwrap();
            let mut err: f64 = 0.0;
            for nd in &sol.mesh.nodes {
                let (p, psi) = infinite_slope_at(&sol.moc.mat, f64::to_radians(beta), w, br, nd.x, nd.y).unwrap();
                err = err.max((nd.p - p).abs() / (1.0 + p)).max(psi_err(nd.psi, psi));
            }
            println!("slope phi={phi} beta={beta} w={w} {br:?}: max error {err:.3e}");
            assert!(err < 1e-10, "{err}");
        }
    }
}

#[test]
fn infinite_slope_state_approaches_the_heap_state() {
    // At the repose angle the surface is a slip line (no Cauchy problem); the exact
    // infinite-slope state must tend to the heap state of theory §2 as beta -> phi.
    let heap = HeapState::new(30.0).unwrap();
    let mat = heap.mat;
    let (x, y) = (1.0, -3.0);
    let (ph, sh) = heap.at_lab(x, y).unwrap();
    let (p, s) = infinite_slope_at(&mat, mat.phi * (1.0 - 1e-12), 0.0, Branch::Active, x, y).unwrap();
    assert!((p - ph).abs() < 1e-5 * ph && psi_err(s, sh) < 1e-5, "{p} {ph} {s} {sh}");
}

fn vertical_cauchy(moc: &Moc, f: &dyn Fn(f64, f64) -> (f64, f64), y0: f64, y1: f64, n: usize) -> CharMesh {
    let data: Vec<Node> = (0..=n)
        .map(|i| {
            let y = y0 + (y1 - y0) * i as f64 / n as f64;
            let (p, psi) = f(0.0, y);
            Node { x: 0.0, y, p, psi }
        })
        .collect();
    let spec = March {
        data,
        inward: (1.0, 0.0),
        first: End::default(),
        last: End::default(),
        fan_density: 10.0,
        y_min: f64::NEG_INFINITY,
        max_nodes: MAX_NODES,
    };
    crate::presets::stress_fields::march_either(moc, &spec).unwrap()
}

#[test]
fn general_solver_reproduces_the_heap_state() {
    // Cauchy data from the exact heap state on a vertical segment inside the layer.
    let heap = HeapState::new(32.0).unwrap();
    let moc = Moc::new(heap.mat, (0.0, -1.0)).unwrap();
    let f = |x: f64, y: f64| heap.at_lab(x, y).unwrap();
    // (A vertical segment is an alpha line of the heap state: data on y = -1 instead.)
    let data: Vec<Node> = (0..=40)
        .map(|i| {
            let x = -8.0 + 8.0 * i as f64 / 40.0;
            let (p, psi) = f(x, -1.0);
            Node { x, y: -1.0, p, psi }
        })
        .collect();
    let spec = March {
        data,
        inward: (0.0, -1.0),
        first: End::default(),
        last: End::default(),
        fan_density: 10.0,
        y_min: f64::NEG_INFINITY,
        max_nodes: MAX_NODES,
    };
    let mesh = crate::presets::stress_fields::march_either(&moc, &spec).unwrap();
    let mut err: f64 = 0.0;
    for nd in &mesh.nodes {
        let (p, psi) = heap.at_lab(nd.x, nd.y).unwrap();
        err = err.max((nd.p - p).abs() / p).max(psi_err(nd.psi, psi));
    }
    println!("heap from vertical Cauchy data: max error {err:.3e} over {} nodes", mesh.len());
    assert!(err < 1e-10, "{err}");
}

#[test]
fn general_solver_reproduces_the_plate_drag_state_at_second_order() {
    let st = PlateDragState::new(30.0, 2.0, 1.0).unwrap();
    let moc = Moc::new(st.mat, (0.0, -1.0)).unwrap();
    let f = |x: f64, y: f64| {
        let (q, psi) = st.at(x, y).unwrap();
        (q, psi)
    };
    let mut errs = Vec::new();
    for &n in &[20usize, 40, 80] {
        let mesh = vertical_cauchy(&moc, &f, -6.0, -1.0, n);
        let mut err: f64 = 0.0;
        for nd in &mesh.nodes {
            let (p, psi) = st.at(nd.x, nd.y).unwrap();
            err = err.max((nd.p - p).abs() / p).max(psi_err(nd.psi, psi));
        }
        errs.push(err);
    }
    let o1 = (errs[0] / errs[1]).log2();
    let o2 = (errs[1] / errs[2]).log2();
    println!("plate drag: errors {errs:?}, orders {o1:.2} {o2:.2}");
    assert!(errs[2] < 1e-4, "{errs:?}");
    assert!(o1 > 1.7 && o2 > 1.7, "{o1} {o2}");
}

#[test]
fn prandtl_nq_nc_within_0_1_percent_and_converging() {
    for &phi in &[20.0, 25.0, 30.0, 35.0, 40.0] {
        let exact = nq_exact(phi);
        let nc_exact = (exact - 1.0) / f64::to_radians(phi).tan();
        let mut errs = Vec::new();
        for &(n, dens) in &[(10usize, 10.0), (20, 20.0), (40, 40.0)] {
            let r = footing(phi, 1.0, 1.0, 0.0, 0.0, Base::Smooth, n, dens).unwrap();
            errs.push((r.qu - exact).abs() / exact);
        }
        let r = footing(phi, 1.0, 0.0, 1.0, 0.0, Base::Smooth, 40, 40.0).unwrap();
        let ec = (r.qu - nc_exact).abs() / nc_exact;
        let rr = footing(phi, 1.0, 1.0, 0.0, 0.0, Base::Rough, 40, 40.0).unwrap();
        let er = (rr.qu - exact).abs() / exact;
        let o1 = (errs[0] / errs[1]).log2();
        let o2 = (errs[1] / errs[2]).log2();
        println!(
            "phi={phi}: N_q exact {exact:.5}, rel errors {:.3e} {:.3e} {:.3e} (orders {o1:.2} {o2:.2}); \
             N_c exact {nc_exact:.5} rel err {ec:.3e}; rough-base N_q rel err {er:.3e}",
            errs[0], errs[1], errs[2]
        );
        assert!(errs[2] < 1e-3 && ec < 1e-3 && er < 1e-3, "{errs:?} {ec} {er}");
        assert!(errs[1] < errs[0] && errs[2] < errs[1]);
        assert!(o2 > 1.5, "order {o2}");
    }
}

#[test]
fn rankine_earth_pressure_on_a_smooth_wall() {
    for &phi in &[20.0, 30.0, 40.0] {
        let s = f64::to_radians(phi).sin();
        let ka = (1.0 - s) / (1.0 + s);
        for (br, k) in [(Branch::Active, ka), (Branch::Passive, 1.0 / ka)] {
            let sol = retaining_wall(phi, 0.0, 1.0, br, 10.0, 30).unwrap();
            let mut nw = 0;
            let mut err: f64 = 0.0;
            for (nd, kind) in sol.mesh.nodes.iter().zip(&sol.mesh.kind) {
                if *kind == NodeKind::Wall {
                    nw += 1;
                    let (sxx, syy, sxy) = sol.moc.mat.sigma(nd.p, nd.psi);
                    err = err.max((sxx / syy - k).abs() / k).max(sxy.abs() / syy);
                    assert!(nd.x.abs() < 1e-12);
                }
            }
            println!("Rankine phi={phi} {br:?}: K = {k:.6}, {nw} wall nodes, max rel error {err:.3e}");
            assert!(nw > 10 && err < 1e-10, "{nw} {err}");
        }
    }
}

#[test]
fn silo_smooth_walls_reproduce_the_active_state() {
    let sol = silo(30.0, 0.0, 10.0, 30.0, 1.0, 20, Branch::Active).unwrap();
    let s = sol.moc.mat.s();
    let mut err: f64 = 0.0;
    for nd in &sol.mesh.nodes {
        let p = (31.0 - nd.y) / (1.0 + s);
        err = err.max((nd.p - p).abs() / p).max(psi_err(nd.psi, FRAC_PI_2));
    }
    let ymin = sol.mesh.nodes.iter().map(|n| n.y).fold(f64::INFINITY, f64::min);
    println!("smooth silo: max error {err:.3e}, {} nodes, reached y = {ymin:.3}", sol.mesh.len());
    assert!(err < 1e-10 && ymin < 0.0, "{err} {ymin}");
}

#[test]
fn rough_silo_and_hopper_satisfy_wall_friction_and_yield() {
    for &(phi, phiw) in &[(30.0, 20.0), (35.0, 33.0), (30.0, 10.0)] {
        let sol = silo(phi, phiw, 10.0, 25.0, 0.5, 24, Branch::Active).unwrap();
        let mat = sol.moc.mat;
        let mut worst: f64 = 0.0;
        let mut nw = 0;
        for (nd, k) in sol.mesh.nodes.iter().zip(&sol.mesh.kind) {
            if *k == NodeKind::Wall && nd.y < 24.0 {
                nw += 1;
                let (sxx, _, sxy) = mat.sigma(nd.p, nd.psi);
                // Walls are vertical: sigma_n = sigma_xx, tau = ±sigma_xy; the material is
                // held up: sigma_xy > 0 at x = 0 (tau = t·sigma·n with n = +x, t = +y).
                let sgn = if nd.x < 5.0 { 1.0 } else { -1.0 };
                let ratio = sgn * sxy / sxx;
                worst = worst.max((ratio - f64::to_radians(phiw).tan()).abs());
                assert!(nd.p > 0.0);
            }
        }
        println!(
            "silo phi={phi} phi_w={phiw}: {nw} wall nodes, max |tau/sigma_n - tan phi_w| = {worst:.3e}, {} nodes",
            sol.mesh.len()
        );
        assert!(nw > 10 && worst < 1e-12, "{worst}");
    }
    let sol = hopper(30.0, 20.0, 10.0, 20.0, 2.0, 0.5, 24, Branch::Active).unwrap();
    let mat = sol.moc.mat;
    let th = f64::to_radians(10.0);
    let mut worst: f64 = 0.0;
    for (nd, k) in sol.mesh.nodes.iter().zip(&sol.mesh.kind) {
        if *k == NodeKind::Wall && nd.y < 19.0 {
            let alpha = if nd.x < 0.0 { th } else { PI - th };
            let (sxx, syy, sxy) = mat.sigma(nd.p, nd.psi);
            let (sn, cs) = alpha.sin_cos();
            let (nx, ny) = (cs, sn);
            let (tx, ty) = (-sn, cs);
            let t = (sxx * nx + sxy * ny, sxy * nx + syy * ny);
            let sig_n = t.0 * nx + t.1 * ny;
            let tau = t.0 * tx + t.1 * ty;
            let sgn = if nd.x < 0.0 { 1.0 } else { -1.0 };
            worst = worst.max((sgn * tau / sig_n - f64::to_radians(20.0).tan()).abs());
        }
    }
    let ymin = sol.mesh.nodes.iter().map(|n| n.y).fold(f64::INFINITY, f64::min);
    println!("hopper: max wall friction error {worst:.3e}, {} nodes, reached y = {ymin:.3}", sol.mesh.len());
    assert!(worst < 1e-12 && ymin < 2.0, "{worst} {ymin}");
}

#[test]
fn gridded_silo_field_is_in_equilibrium_and_converges() {
    // Rough silo: interpolate onto grids and check the FD force balance in the interior
    // of the solved region shrinks with refinement of mesh and grid together.
    let mut res = Vec::new();
    for &(n, h) in &[(16usize, 0.5), (32, 0.25), (64, 0.125)] {
        let sol = silo(30.0, 20.0, 10.0, 20.0, 1.0, n, Branch::Active).unwrap();
        let nx = (10.0 / h) as usize;
        let ny = (20.0 / h) as usize;
        let g = Grid::new(nx, ny, h, 0.0, 0.0).unwrap();
        let (field, mask) = sol.mesh.to_grid(&g).unwrap();
        let filled = mask.iter().filter(|m| **m).count();
        assert!(filled as f64 > 0.95 * g.len() as f64, "{filled} of {}", g.len());
        let (rx, ry) = crate::stress::equilibrium_residual(&g, &sol.moc.mat, &field, (0.0, -1.0)).unwrap();
        // RMS over cells whose 4 neighbours are solved, away from the walls and corners.
        let mut sum = 0.0;
        let mut cnt = 0.0;
        for j in 1..ny - 1 {
            for i in 1..nx - 1 {
                let k = g.idx(i, j);
                let ok = [k, k - 1, k + 1, k - nx, k + nx].iter().all(|&q| mask[q]);
                let (x, y) = (g.xc(i), g.yc(j));
                if ok && x > 2.0 && x < 8.0 && y < 14.0 {
                    sum += rx[k] * rx[k] + ry[k] * ry[k];
                    cnt += 1.0;
                }
            }
        }
        res.push((sum / cnt).sqrt());
    }
    println!("gridded rough silo: RMS force-balance residual {res:?}");
    assert!(res[2] < res[1] && res[1] < res[0], "{res:?}");
    assert!(res[2] < 0.05, "{res:?}");
}

#[test]
fn goursat_weightless_uniform_and_fan() {
    // Straight lines of a uniform state give the uniform state.
    let mat = MohrCoulomb { phi: 30f64.to_radians() };
    let moc = Moc::new(mat, (0.0, 0.0)).unwrap();
    let psi = 0.3;
    let (ea, eb) = (psi - moc.eps(), psi + moc.eps());
    let al: Vec<Node> = (0..10).map(|i| Node { x: i as f64 * ea.cos(), y: i as f64 * ea.sin(), p: 2.0, psi }).collect();
    let bl: Vec<Node> = (0..10).map(|i| Node { x: i as f64 * eb.cos(), y: i as f64 * eb.sin(), p: 2.0, psi }).collect();
    let mesh = goursat::goursat(&moc, &al, &bl).unwrap();
    let err = mesh.nodes.iter().map(|n| (n.p - 2.0).abs() + (n.psi - psi).abs()).fold(0.0, f64::max);
    assert!(err < 1e-12, "{err}");
    // Bad data are errors, not panics.
    assert!(goursat::goursat(&moc, &al[..1], &bl).is_err());
    let mut bad = bl.clone();
    bad[0].x = 5.0;
    assert!(goursat::goursat(&moc, &al, &bad).is_err());
}

#[test]
fn converging_characteristics_are_reported_as_a_shock() {
    // Surface data whose psi varies fast makes one family focus: the solver must stop
    // with the location instead of returning a folded mesh.
    let mat = MohrCoulomb { phi: 30f64.to_radians() };
    let moc = Moc::new(mat, (0.0, -1.0)).unwrap();
    let mut outcomes = Vec::new();
    for &k in &[0.25, -0.25, 0.01] {
        let data: Vec<Node> = (0..=40)
            .map(|i| {
                let x = i as f64 * 0.25;
                Node { x, y: 0.0, p: 1.0, psi: FRAC_PI_2 + k * x }
            })
            .collect();
        let spec = March {
            data,
            inward: (0.0, -1.0),
            first: End::default(),
            last: End::default(),
            fan_density: 10.0,
            y_min: f64::NEG_INFINITY,
            max_nodes: MAX_NODES,
        };
        outcomes.push(march(&moc, &spec));
    }
    let shocks: Vec<String> = outcomes
        .iter()
        .filter_map(|o| match o {
            Err(SfrError::Solver(m)) => Some(m.clone()),
            _ => None,
        })
        .collect();
    println!("shock messages: {shocks:?}");
    assert!(shocks.iter().any(|m| m.contains("cross") && m.contains("(x, y)")), "{shocks:?}");
    assert_eq!(shocks.len(), 2, "{shocks:?}");
    // A gentle variation gives a valid mesh.
    assert!(outcomes[2].is_ok());
}

#[test]
fn invalid_inputs_are_errors() {
    assert!(half_space(30.0, 35.0, 1.0, Branch::Active, 1.0, 10).is_err());
    assert!(half_space(95.0, 0.0, 1.0, Branch::Active, 1.0, 10).is_err());
    assert!(half_space(30.0, 0.0, -1.0, Branch::Active, 1.0, 10).is_err());
    assert!(half_space(30.0, 0.0, 1.0, Branch::Active, f64::NAN, 10).is_err());
    assert!(half_space(30.0, 0.0, 1.0, Branch::Active, 1.0, 1).is_err());
    assert!(silo(30.0, 31.0, 1.0, 1.0, 0.0, 10, Branch::Active).is_err());
    assert!(hopper(30.0, 10.0, 20.0, 10.0, 11.0, 0.0, 10, Branch::Active).is_err());
    assert!(footing(30.0, 1.0, 0.0, 0.0, 0.0, Base::Smooth, 10, 10.0).is_err());
    let mat = MohrCoulomb { phi: 0.5 };
    assert!(Wall::new(&mat, (0.0, 0.0), 0.0, 0.6, Branch::Active, 1.0).is_err());
    assert!(Wall::new(&mat, (0.0, 0.0), 0.0, 0.1, Branch::Active, 0.5).is_err());
}

#[test]
fn grid_interpolation_of_the_active_state_is_exact() {
    let sol = half_space(30.0, 0.0, 1.0, Branch::Active, 10.0, 40).unwrap();
    let g = Grid::new(40, 20, 0.25, 0.0, -5.0).unwrap();
    let (f, mask) = sol.mesh.to_grid(&g).unwrap();
    let s = sol.moc.mat.s();
    let mut n = 0;
    for j in 0..g.ny {
        for i in 0..g.nx {
            let k = g.idx(i, j);
            if mask[k] {
                n += 1;
                let p = (1.0 - g.yc(j)) / (1.0 + s);
                assert!((f.p[k] - p).abs() < 1e-10 && psi_err(f.psi[k], FRAC_PI_2) < 1e-10);
            }
        }
    }
    // Triangle of dependence: half-width 5 at the top, apex at depth 5/tan(eps).
    assert!(n > 300, "{n}");
}

#[test]
fn hopper_with_crossing_characteristics_reports_the_shock() {
    // A level top on a 20 deg hopper: the corner fan would turn the wrong way and the
    // matched-top fallback still focuses the beta lines; the preset must say so.
    match hopper(30.0, 15.0, 20.0, 20.0, 2.0, 0.5, 24, Branch::Active) {
        Err(SfrError::Solver(m)) => assert!(m.contains("cross"), "{m}"),
        other => panic!("expected a shock report, got {:?}", other.map(|s| s.mesh.len())),
    }
}

#[test]
fn rough_silo_satisfies_the_global_slab_balance() {
    // Vertical force balance of the slab above y0 (exact identity):
    // int_0^W sigma_yy(x, y0) dx = (q + H - y0) W - 2 int_{y0}^H tau_w dy,
    // tau_w = sigma_xy on the left wall (the walls hold the material up).
    let (w, h, q) = (10.0, 20.0, 1.0);
    let mut errs = Vec::new();
    for &n in &[20usize, 40, 80] {
        let sol = silo(30.0, 20.0, w, h, q, n, Branch::Active).unwrap();
        let mat = sol.moc.mat;
        let mut wall: Vec<(f64, f64)> = sol
            .mesh
            .nodes
            .iter()
            .zip(&sol.mesh.kind)
            .filter(|(nd, k)| **k == NodeKind::Wall && nd.x < 0.5 * w)
            .map(|(nd, _)| (nd.y, mat.sigma(nd.p, nd.psi).2))
            .collect();
        // The corner: the last node of the left corner fan carries the wall psi.
        let corner = sol
            .mesh
            .nodes
            .iter()
            .zip(&sol.mesh.kind)
            .rfind(|(nd, k)| **k == NodeKind::Fan && nd.x < 0.5 * w)
            .map(|(nd, _)| *nd)
            .unwrap();
        wall.push((h, mat.sigma(corner.p, corner.psi).2));
        wall.sort_by(|a, b| a.0.total_cmp(&b.0));
        let cell = w / (4 * n) as f64;
        let g = Grid::new(4 * n, 2, cell, 0.0, 0.0).unwrap();
        let mut worst: f64 = 0.0;
        for &y0 in &[5.0, 10.0, 15.0] {
            let g = Grid { y0: y0 - 0.5 * cell, ..g };
            let (f, mask) = sol.mesh.to_grid(&g).unwrap();
            assert!(mask[..g.nx].iter().all(|m| *m));
            let lhs: f64 = (0..g.nx).map(|i| mat.sigma(f.p[i], f.psi[i]).1 * cell).sum();
            // Trapezoid of the wall shear from y0 to H.
            let mut shear = 0.0;
            for s in wall.windows(2) {
                let ((ya, ta), (yb, tb)) = (s[0], s[1]);
                if yb <= y0 {
                    continue;
                }
                let (ya2, ta2) = if ya < y0 { (y0, ta + (tb - ta) * (y0 - ya) / (yb - ya)) } else { (ya, ta) };
                shear += 0.5 * (ta2 + tb) * (yb - ya2);
            }
            let rhs = (q + h - y0) * w - 2.0 * shear;
            worst = worst.max((lhs - rhs).abs() / rhs);
        }
        errs.push(worst);
    }
    println!("rough silo slab balance: relative errors {errs:?}");
    assert!(errs[1] < errs[0] && errs[2] < errs[1] && errs[2] < 1e-5, "{errs:?}");
}

#[test]
fn tiny_surcharge_is_well_conditioned() {
    // Found by hypothesis: a surcharge of 2e-8 made the predictor ill-conditioned.
    for &w in &[0.0, 2.2e-8, 1e-12, 1e-4] {
        let sol = half_space(15.0, 0.0, w, Branch::Active, 6.0, 12).unwrap();
        let s = sol.moc.mat.s();
        let err = sol.mesh.nodes.iter().map(|n| (n.p - (w - n.y) / (1.0 + s)).abs()).fold(0.0, f64::max);
        assert!(err < 1e-12, "{w} {err}");
    }
}
