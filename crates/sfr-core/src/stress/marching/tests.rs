#![allow(clippy::needless_range_loop)] // index loops over paired arrays read clearer in these tests

use super::*;
use crate::mesh::Frame;
use crate::stress::HoopClosure;

fn opts(nx: usize) -> MarchOptions {
    MarchOptions { nx, ..MarchOptions::default() }
}

#[test]
fn smooth_bin_is_active_state() {
    for q in [0.0, 3.0] {
        let sol = march_bin(&BinParams {
            phi_deg: 30.0,
            phi_w_deg: 0.0,
            width: 20.0,
            height: 60.0,
            surcharge: q,
            opts: opts(40),
            frame: Frame::Planar,
            closure: HoopClosure::Active,
        })
        .unwrap();
        let s = sol.mat.s();
        let mut ep = 0.0f64;
        let mut eq = 0.0f64;
        for (r, &z) in sol.zeta.iter().enumerate() {
            for i in 0..sol.nx {
                let (p, psi) = sol.at(r, i).unwrap();
                ep = ep.max((p - (q + z) / (1.0 + s)).abs());
                eq = eq.max((psi - FRAC_PI_2).abs());
            }
        }
        let res = sol.forces.residual();
        eprintln!("smooth bin q_s={q}: rows {}, max |p - exact| = {ep:.3e}, max |psi - pi/2| = {eq:.3e}, force residual {res:?}", sol.zeta.len());
        assert!(ep < 1e-10 && eq < 1e-12);
        assert!(res[0].abs() < 1e-9 && res[1].abs() < 1e-9);
    }
}

/// Janssen comparison for a rough bin: returns (saturation, e-fold depth, K at the wall).
fn janssen(phi_w: f64, nx: usize) -> (f64, f64, f64, f64, MarchSolution) {
    let (w, h) = (20.0, 600.0);
    let sol = march_bin(&BinParams {
        phi_deg: 30.0,
        phi_w_deg: phi_w,
        width: w,
        height: h,
        surcharge: 0.0,
        opts: opts(nx),
        frame: Frame::Planar,
        closure: HoopClosure::Active,
    })
    .unwrap();
    let mu_w = phi_w.to_radians().tan();
    // saturation: mean wall normal stress over the deepest half (weighted by dzeta)
    let (mut acc, mut len) = (0.0, 0.0);
    for r in 1..sol.zeta.len() {
        if sol.zeta[r] > 0.75 * h {
            let dz = sol.zeta[r] - sol.zeta[r - 1];
            acc += 0.5 * (sol.wall[r].sigma_n_left + sol.wall[r - 1].sigma_n_left) * dz;
            len += dz;
        }
    }
    let sat = acc / len;
    let target = (1.0 - (-1.0f64).exp()) * sat;
    let r = sol.wall.iter().position(|ws| ws.sigma_n_left >= target).unwrap();
    let efold = sol.zeta[r];
    // K = sxx/syy at the wall from the wall state
    let mat = sol.mat;
    let (psi_w, _) =
        crate::stress::characteristics::boundary_psi(&mat, 0.0, phi_w.to_radians(), Branch::Active).unwrap();
    let (sxx, syy, _) = mat.sigma(1.0, psi_w);
    let k = sxx / syy;
    (sat, efold, k, w / (2.0 * mu_w), sol)
}

#[test]
fn rough_bin_janssen_saturation() {
    for phi_w in [20.0, 30.0] {
        let (sat, efold, k, sat_j, sol) = janssen(phi_w, 80);
        let mu_w = phi_w.to_radians().tan();
        let efold_j = 20.0 / (2.0 * k * mu_w);
        // Janssen's K as his slice balance uses it: wall normal stress / mean vertical stress (deep rows)
        let k_mean = sol.wall.last().unwrap().sigma_n_left / (sol.forces.bottom[1] / 20.0);
        let efold_m = 20.0 / (2.0 * k_mean * mu_w);
        let res = sol.forces.residual();
        let shocks = sol.jump.iter().filter(|&&j| j > SHOCK_THRESHOLD).count();
        eprintln!(
            "bin phi_w={phi_w}: sigma_w saturation {sat:.4} (Janssen W/(2 mu_w) = {sat_j:.4}, rel {:.2e}), \
             e-fold depth {efold:.3} (Janssen W/(2 K mu_w) = {efold_j:.3}, K_wall = sxx/syy at the wall = {k:.4}; with K_mean = sigma_w/<syy> = {k_mean:.4}: {efold_m:.3}), rows {}, \
             shock cells {shocks}/{}, force residual {res:?} (weight {})",
            sat / sat_j - 1.0, sol.zeta.len(), sol.jump.len(), sol.forces.body_s[1]
        );
        for r in (0..sol.zeta.len()).step_by(sol.zeta.len() / 12) {
            eprintln!(
                "  zeta {:8.3}  sigma_w {:8.4} tau_w {:8.4}  p_centre {:8.4} psi_c {:7.3}",
                sol.zeta[r],
                sol.wall[r].sigma_n_left,
                sol.wall[r].tau_left,
                sol.p[r * sol.nx + sol.nx / 2],
                sol.psi[r * sol.nx + sol.nx / 2].to_degrees()
            );
        }
        assert!((sat / sat_j - 1.0).abs() < 0.03);
        assert!(res[0].abs() < 1e-8 * sol.forces.body_s[1] && res[1].abs() < 1e-8 * sol.forces.body_s[1]);
        assert!((efold / efold_m - 1.0).abs() < 0.15);
    }
}

#[test]
fn inclined_layer_is_infinite_slope() {
    for beta_deg in [0.0, 10.0, 20.0, 28.0] {
        let sol = march_layer(&LayerParams {
            phi_deg: 30.0,
            beta_deg,
            length: 10.0,
            depth: 30.0,
            surcharge: vec![],
            opts: opts(16),
        })
        .unwrap();
        let beta = f64::to_radians(beta_deg);
        let (sb, cb) = beta.sin_cos();
        let (mut ep, mut eq) = (0.0f64, 0.0f64);
        for (r, &z) in sol.zeta.iter().enumerate().skip(1) {
            for i in 0..sol.nx {
                let (xf, yf) = (sol.x(r, i), -z);
                let (xl, yl) = (xf * cb + yf * sb, -xf * sb + yf * cb);
                let (pe, qe) =
                    crate::presets::stress_fields::infinite_slope_at(&sol.mat, beta, 0.0, Branch::Active, xl, yl)
                        .unwrap();
                let (p, psi) = sol.at(r, i).unwrap();
                ep = ep.max((p / pe - 1.0).abs());
                eq = eq.max((crate::stress::characteristics::unwrap_pi(psi - beta, qe) - qe).abs());
            }
        }
        let res = sol.forces.residual();
        eprintln!("layer beta={beta_deg}: rows {}, max rel |p - exact| = {ep:.3e}, max |psi - exact| = {eq:.3e} rad, force residual {res:?}", sol.zeta.len());
        assert!(ep < 1e-12 && eq < 1e-12);
        assert!(res[0].abs() < 1e-10 && res[1].abs() < 1e-10);
    }
}

/// Cell averages of U = (sxy, syy) on the last row.
fn last_u(sol: &MarchSolution) -> Vec<[f64; 2]> {
    let r = sol.zeta.len() - 1;
    (0..sol.nx)
        .map(|i| {
            let (p, psi) = sol.at(r, i).unwrap();
            let (_, syy, sxy) = sol.mat.sigma(p, psi);
            [sxy, syy]
        })
        .collect()
}

#[test]
fn smooth_surcharge_converges_at_second_order() {
    // Level periodic layer, surcharge q(x) = 1 + 0.3 sin(2 pi x / L) (exact cell averages),
    // marched to a depth where the field is still smooth; self-convergence against nx = 2048.
    let (len, depth) = (20.0, 4.0);
    let run = |nx: usize, lim: Limiter| {
        let h = len / nx as f64;
        let k = 2.0 * PI / len;
        let q: Vec<f64> = (0..nx)
            .map(|i| {
                let (a, b) = (i as f64 * h, (i + 1) as f64 * h);
                1.0 + 0.3 * ((k * a).cos() - (k * b).cos()) / (k * h)
            })
            .collect();
        march_layer(&LayerParams {
            phi_deg: 30.0,
            beta_deg: 0.0,
            length: len,
            depth,
            surcharge: q,
            opts: MarchOptions { nx, cfl: 0.4, limiter: lim },
        })
        .unwrap()
    };
    for lim in [Limiter::MonotonizedCentral, Limiter::Minmod] {
        let fine = run(2048, lim);
        let shocks = fine.jump.iter().filter(|&&j| j > SHOCK_THRESHOLD).count();
        let uf = last_u(&fine);
        let mut errs = Vec::new();
        for nx in [32usize, 64, 128, 256] {
            let uc = last_u(&run(nx, lim));
            let m = 2048 / nx;
            let mut e = 0.0;
            for i in 0..nx {
                for c in 0..2 {
                    let avg: f64 = (0..m).map(|k| uf[i * m + k][c]).sum::<f64>() / m as f64;
                    e += (uc[i][c] - avg).abs() / nx as f64;
                }
            }
            errs.push(e);
        }
        let orders: Vec<f64> = errs.windows(2).map(|w| (w[0] / w[1]).log2()).collect();
        let res = fine.forces.residual();
        eprintln!("smooth surcharge {lim:?}: L1 errors of U at depth {depth} (nx 32..256) {errs:?}, orders {orders:?}, shock cells in fine run {shocks}, force residual {res:?}");
        assert!(shocks == 0);
        assert!(*orders.last().unwrap() > 1.7, "order {orders:?}");
        assert!(res[1].abs() < 1e-10);
    }
}

#[test]
fn to_grid_masks_and_interpolates() {
    let sol = march_bin(&BinParams {
        phi_deg: 30.0,
        phi_w_deg: 0.0,
        width: 20.0,
        height: 30.0,
        surcharge: 0.0,
        opts: opts(20),
        frame: Frame::Planar,
        closure: HoopClosure::Active,
    })
    .unwrap();
    let grid = Grid::new(30, 40, 1.0, -15.0, -5.0).unwrap();
    let (f, mask, jump) = sol.to_grid(&grid).unwrap();
    let mut inside = 0;
    let mut err = 0.0f64;
    for j in 0..grid.ny {
        for i in 0..grid.nx {
            let k = grid.idx(i, j);
            let (x, y) = (grid.xc(i), grid.yc(j));
            let expect_in = x.abs() <= 10.0 && (0.0..=30.0).contains(&y);
            assert_eq!(mask[k], expect_in, "cell ({x}, {y})");
            if mask[k] {
                inside += 1;
                err = err.max((f.p[k] - (30.0 - y) / (1.0 + sol.mat.s())).abs()).max((f.psi[k] - FRAC_PI_2).abs());
                assert!(jump[k] < SHOCK_THRESHOLD);
            }
        }
    }
    eprintln!("to_grid: {inside} cells inside, max error vs the active state {err:.3e}");
    assert_eq!(inside, 20 * 30);
    assert!(err < 1e-10);
}

#[test]
fn oblique_discontinuity_stays_sharp_and_stationary() {
    let mat = MohrCoulomb::from_degrees(30.0).unwrap();
    let eps = mat.eps();
    let (c, pa, psia) = (0.3, 1.0, FRAC_PI_2);
    let (pb, psib) = jump_partner(&mat, pa, psia, c);
    let an = c.atan();
    let (ta, tb) = (traction(&mat, pa, psia, an), traction(&mat, pb, psib, an));
    let sp = |psi: f64| (-1.0 / (psi - eps).tan(), -1.0 / (psi + eps).tan());
    let (la, lb) = (sp(psia), sp(psib));
    eprintln!(
        "jump: A = (p {pa}, psi {:.4} deg), B = (p {pb:.6}, psi {:.4} deg), line dx/dzeta = {c}; \
         tractions A {ta:?} B {tb:?}; speeds (alpha, beta) A {la:?} B {lb:?}",
        psia.to_degrees(),
        psib.to_degrees()
    );
    assert!((ta.0 - tb.0).abs() < 1e-12 && (ta.1 - tb.1).abs() < 1e-12);
    assert!((pb - pa).abs() > 0.05, "nontrivial jump");
    // Lax: put on the left the state whose characteristic of one family runs into the line.
    let a_left = (la.0 > c && c > lb.0) || (la.1 > c && c > lb.1);
    let b_left = (lb.0 > c && c > la.0) || (lb.1 > c && c > la.1);
    assert!(a_left != b_left, "exactly one ordering is a Lax shock");
    let (left, right) = if a_left { ((pa, psia), (pb, psib)) } else { ((pb, psib), (pa, psia)) };
    let (w, depth, nx, x0) = (40.0, 50.0, 200usize, -10.0);
    let h = w / nx as f64;
    let top: Vec<(f64, f64)> =
        (0..nx).map(|i| if -0.5 * w + (i as f64 + 0.5) * h < x0 { left } else { right }).collect();
    for lim in [Limiter::MonotonizedCentral, Limiter::Minmod] {
        let sol = march_cauchy(&CauchyParams {
            phi_deg: 30.0,
            branch: Branch::Active,
            width: w,
            depth,
            gravity: 0.0,
            periodic: false,
            top: top.clone(),
            opts: MarchOptions { nx, cfl: 0.4, limiter: lim },
        })
        .unwrap();
        let dp = right.0 - left.0;
        let mut widths = Vec::new();
        for target in [5.0, 10.0, 25.0, 50.0] {
            let r = sol.zeta.partition_point(|&z| z < target).min(sol.zeta.len() - 1);
            let z = sol.zeta[r];
            let row: Vec<(f64, f64)> = (0..nx).map(|i| sol.at(r, i).unwrap()).collect();
            let mid = left.0 + 0.5 * dp;
            let k = (0..nx - 1).find(|&i| (row[i].0 - mid) * (row[i + 1].0 - mid) <= 0.0).unwrap();
            let t = (mid - row[k].0) / (row[k + 1].0 - row[k].0);
            let xs = sol.x(r, k) + t * h;
            let width = row.iter().filter(|q| (q.0 - left.0) / dp > 0.1 && (q.0 - left.0) / dp < 0.9).count();
            let shock_cells = (0..nx).filter(|&i| sol.jump[r * nx + i] > SHOCK_THRESHOLD).count();
            // plateaus more than 6 cells from the line
            let mut dev = 0.0f64;
            let mut jump_t = (0.0f64, 0.0f64);
            for i in 0..nx {
                let xe = x0 + c * z;
                let xi = sol.x(r, i);
                if (xi - xe).abs() > 6.0 * h {
                    let st = if xi < xe { left } else { right };
                    dev = dev.max((row[i].0 - st.0).abs()).max((row[i].1 - st.1).abs());
                }
            }
            let il = ((x0 + c * z + 0.5 * w) / h - 6.0) as usize;
            let ir = il + 12;
            let (tl, tr) = (traction(&mat, row[il].0, row[il].1, an), traction(&mat, row[ir].0, row[ir].1, an));
            jump_t.0 = (tl.0 - tr.0).abs();
            jump_t.1 = (tl.1 - tr.1).abs();
            eprintln!(
                "  {lim:?} zeta {z:6.2}: line at x = {xs:.4} (exact {:.4}, offset {:.3} cells), width {width} cells (10-90 %), \
                 shock cells {shock_cells}, plateau deviation {dev:.2e}, traction jump across (sigma_n, tau) ({:.2e}, {:.2e}), p jump {:.4}",
                x0 + c * z, (xs - x0 - c * z) / h, jump_t.0, jump_t.1, row[ir].0 - row[il].0
            );
            assert!((xs - x0 - c * z).abs() < 1.0 * h);
            assert!(width <= 3);
            // traction continuity across the line (cells 6 either side), relative to sigma_n
            let tol = if lim == Limiter::Minmod { 2e-3 } else { 3e-2 };
            assert!(jump_t.0.max(jump_t.1) < tol * ta.0, "traction jump {jump_t:?}");
            assert!(dev < 0.05 * dp.abs());
            if lim == Limiter::Minmod && target == 50.0 {
                assert!(dev < 0.005 * dp.abs(), "start-up waves have left the plateaus");
            }
            widths.push(width);
        }
        assert!(widths.last() <= widths.first().map(|w| w + 1).as_ref());
    }
}

#[test]
fn radial_field_is_in_equilibrium_and_meets_the_wall() {
    // Active radial fields exist only for slender wedges (psi'(0) = -(1 + q0(1+s))/(2 q0 s) < 0
    // while the active wall psi exceeds pi/2 once theta_w > (D - phi_w)/2); measured scan below.
    for (branch, phi_w, th) in [
        (Branch::Active, 20.0, 2.0),
        (Branch::Active, 10.0, 1.0),
        (Branch::Passive, 20.0, 15.0),
        (Branch::Passive, 0.0, 15.0),
        (Branch::Passive, 10.0, 30.0),
    ] {
        let rf = match radial_hopper_field(30.0, phi_w, th, branch) {
            Ok(r) => r,
            Err(e) => {
                eprintln!("radial {branch:?} phi_w={phi_w} theta_w={th}: {e}");
                panic!("{e}");
            }
        };
        // independent: finite-difference equilibrium residual on a grid inside the wedge
        let half = 10.0 * rf.theta_w.tan();
        let hh = 2.0 * half * 0.95 / 41.0;
        let grid = Grid::new(41, 41, hh, -20.5 * hh, 10.0).unwrap();
        let (mut p, mut psi) = (vec![0.0; grid.len()], vec![0.0; grid.len()]);
        for j in 0..grid.ny {
            for i in 0..grid.nx {
                let (x, y) = (grid.xc(i), grid.yc(j));
                let (a, b) = rf.at(x, y).unwrap();
                p[grid.idx(i, j)] = a;
                psi[grid.idx(i, j)] = b;
            }
        }
        let (rx, ry) =
            crate::stress::equilibrium_residual(&grid, &rf.mat, &StressField { p, psi }, (0.0, -1.0)).unwrap();
        let res = rx.iter().chain(ry.iter()).fold(0.0f64, |m, v| m.max(v.abs()));
        let (pw, _) = crate::stress::characteristics::boundary_psi(&rf.mat, rf.theta_w, rf.phi_w, branch).unwrap();
        let wall_err =
            (crate::stress::characteristics::unwrap_pi(pw, *rf.psi.last().unwrap()) - rf.psi.last().unwrap()).abs();
        eprintln!(
            "radial {branch:?} phi_w={phi_w} theta_w={th}: q0 = {:.6}, q(wall) = {:.6}, psi(wall) = {:.4} deg, wall psi error {wall_err:.2e}, FD equilibrium residual {res:.2e} (units f_g)",
            rf.q0(), rf.q.last().unwrap(), rf.psi.last().unwrap().to_degrees()
        );
        assert!(wall_err < 1e-9);
        assert!(res < 1e-3);
    }
    for th in [5.0, 10.0, 15.0] {
        let e = radial_hopper_field(30.0, 20.0, th, Branch::Active);
        eprintln!(
            "radial Active phi_w=20 theta_w={th}: {}",
            match &e {
                Ok(_) => "exists".to_string(),
                Err(e) => e.to_string(),
            }
        );
        assert!(e.is_err());
    }
}

#[test]
fn hopper_approaches_radial_field_near_apex() {
    // Slender wedge (theta_w = 2 deg): the active radial field exists (see the radial test).
    let (phi_w, th, h) = (20.0, 2.0, 300.0);
    let rf = radial_hopper_field(30.0, phi_w, th, Branch::Active).unwrap();
    let mut at_apex = Vec::new();
    for nx in [20usize, 40, 80] {
        let sol = march_hopper(&HopperParams {
            phi_deg: 30.0,
            phi_w_deg: phi_w,
            theta_w_deg: th,
            height: h,
            bottom: 1.0,
            surcharge: 0.0,
            opts: opts(nx),
            frame: Frame::Planar,
            closure: HoopClosure::Active,
        })
        .unwrap();
        let res = sol.forces.residual();
        eprintln!(
            "hopper theta_w=2 nx={nx}: rows {}, force residual {res:?}, weight {:.3}",
            sol.zeta.len(),
            sol.forces.body_s[1]
        );
        let mut last = (0.0, 0.0);
        for y in [250.0, 150.0, 100.0, 50.0, 20.0, 10.0, 5.0, 2.0, 1.0] {
            let r = sol.zeta.partition_point(|&z| z < h - y).min(sol.zeta.len() - 1);
            let yr = h - sol.zeta[r];
            let (mut dp, mut dq, mut dq_in) = (0.0f64, 0.0f64, 0.0f64);
            for i in 0..sol.nx {
                let x = sol.x(r, i);
                let (pe, qe) = rf.at(x, yr).unwrap();
                let (p, psi) = sol.at(r, i).unwrap();
                dp = dp.max((p / pe - 1.0).abs());
                dq = dq.max((psi - qe).abs());
                if i > 0 && i + 1 < sol.nx {
                    dq_in = dq_in.max((psi - qe).abs());
                }
            }
            let (pc, _) = sol.at(r, sol.nx / 2).unwrap();
            if nx == 40 {
                eprintln!(
                    "  y = {yr:7.3}: max |p/p_radial - 1| = {dp:.4}, max |psi - psi_radial| = {:.3} deg ({:.3} deg without the wall cells), p/(r q0) centre = {:.4}",
                    dq.to_degrees(), dq_in.to_degrees(), pc / (yr * rf.q0())
                );
            }
            last = (dp, dq);
        }
        assert!(res[0].abs() < 1e-9 * sol.forces.body_s[1] && res[1].abs() < 1e-9 * sol.forces.body_s[1]);
        at_apex.push((nx, last.0, last.1.to_degrees()));
    }
    eprintln!("  at y = 1: (nx, max |p/p_radial - 1|, max |psi - psi_radial| deg) {at_apex:?}");
    assert!(at_apex.iter().all(|a| a.1 < 0.05));
    assert!(at_apex[2].1 < at_apex[0].1 && at_apex[2].2 < at_apex[0].2);
}

#[test]
fn wide_hopper_marches_with_shocks() {
    // theta_w = 15 deg has no active radial field (see radial test): report what the march gives.
    for phi_w in [0.0, 20.0, 30.0] {
        let r = march_hopper(&HopperParams {
            phi_deg: 30.0,
            phi_w_deg: phi_w,
            theta_w_deg: 15.0,
            height: 100.0,
            bottom: 2.0,
            surcharge: 0.0,
            opts: opts(80),
            frame: Frame::Planar,
            closure: HoopClosure::Active,
        });
        match r {
            Ok(sol) => {
                let res = sol.forces.residual();
                let shocks = sol.jump.iter().filter(|&&j| j > SHOCK_THRESHOLD).count();
                let last = sol.zeta.len() - 1;
                let (pc, psic) = sol.at(last, sol.nx / 2).unwrap();
                let yb = 100.0 - sol.zeta[last];
                eprintln!(
                    "hopper theta_w=15 phi_w={phi_w}: rows {}, shock cells {shocks}/{}, bottom y {yb:.3}: p/y centre {:.4}, psi centre {:.3} deg, wall sigma_n {:.4}, tau {:.4}, force residual {res:?} (weight {:.2})",
                    sol.zeta.len(), sol.jump.len(), pc / yb, psic.to_degrees(), sol.wall[last].sigma_n_left, sol.wall[last].tau_left, sol.forces.body_s[1]
                );
                assert!(res[1].abs() < 1e-9 * sol.forces.body_s[1]);
                if phi_w > 0.0 {
                    let w = sol.wall[last];
                    assert!((w.tau_left / w.sigma_n_left - f64::to_radians(phi_w).tan()).abs() < 1e-9);
                }
            }
            Err(e) => {
                eprintln!("hopper theta_w=15 phi_w={phi_w}: {e}");
                panic!("{e}");
            }
        }
    }
}

#[test]
fn parameters_are_validated_and_failures_name_the_depth() {
    let base = BinParams {
        phi_deg: 30.0,
        phi_w_deg: 20.0,
        width: 20.0,
        height: 40.0,
        surcharge: 0.0,
        opts: opts(20),
        frame: Frame::Planar,
        closure: HoopClosure::Active,
    };
    let bad = [
        BinParams { phi_deg: 0.0, ..base },
        BinParams { phi_deg: 90.0, ..base },
        BinParams { phi_w_deg: 31.0, ..base },
        BinParams { phi_w_deg: -1.0, ..base },
        BinParams { width: 0.0, ..base },
        BinParams { height: f64::NAN, ..base },
        BinParams { surcharge: -1.0, ..base },
        BinParams { opts: opts(3), ..base },
        BinParams { opts: MarchOptions { cfl: 1.5, ..opts(20) }, ..base },
    ];
    for b in bad {
        let e = march_bin(&b).unwrap_err();
        eprintln!("{e}");
        assert!(matches!(e, SfrError::InvalidParameter { .. }));
    }
    let mat = MohrCoulomb::from_degrees(30.0).unwrap();
    let th_max = max_hopper_angle(&mat, 20f64.to_radians()).unwrap().to_degrees();
    let hp = HopperParams {
        phi_deg: 30.0,
        phi_w_deg: 20.0,
        theta_w_deg: th_max + 0.1,
        height: 50.0,
        bottom: 1.0,
        surcharge: 0.0,
        opts: opts(20),
        frame: Frame::Planar,
        closure: HoopClosure::Active,
    };
    let e = march_hopper(&hp).unwrap_err();
    eprintln!("theta_w max {th_max:.4} deg: {e}");
    assert!(matches!(e, SfrError::InvalidParameter { name: "theta_w", .. }));
    assert!(march_hopper(&HopperParams { bottom: 50.0, ..hp }).is_err());
    // Recovery outside the cone and a horizontal slip line: Solver errors naming zeta and x.
    let pb = open_problem(mat, 1.0, 0.0);
    let e = pb.recover([1.0, 1.0], 3.5, 0.25, false).unwrap_err();
    eprintln!("{e}");
    assert!(matches!(&e, SfrError::Solver(m) if m.contains("zeta = 3.5") && m.contains("x = 0.25")));
    let e = pb.speeds(mat.eps(), 2.0, 1.0).unwrap_err();
    eprintln!("{e}");
    assert!(matches!(&e, SfrError::Solver(m) if m.contains("zeta = 2.0") && m.contains("horizontal")));
    // a state just inside the cone is recovered on the active branch, psi in (eps, pi - eps)
    let (p, psi) = pb.recover([0.999 * mat.mu(), 1.0], 0.0, 0.0, false).unwrap();
    assert!(p > 0.0 && psi > mat.eps() && psi < PI - mat.eps());
    // Cauchy data off the branch are refused
    let e = march_cauchy(&CauchyParams {
        phi_deg: 30.0,
        branch: Branch::Active,
        width: 2.0,
        depth: 1.0,
        gravity: 0.0,
        periodic: false,
        top: vec![(1.0, 0.0); 4],
        opts: opts(4),
    })
    .unwrap_err();
    eprintln!("{e}");
    assert!(matches!(e, SfrError::InvalidParameter { .. }));
}

#[test]
fn flux_jacobian_eigenvalues_are_the_slip_line_speeds() {
    // Independent check of the wave speeds: eigenvalues of dF/dU by finite differences.
    let mat = MohrCoulomb::from_degrees(30.0).unwrap();
    let pb = open_problem(mat, 1.0, 0.0);
    let mut worst = 0.0f64;
    for psi_deg in [40.0, 60.0, 90.0, 110.0, 130.0] {
        let (p, psi) = (2.0, f64::to_radians(psi_deg));
        let (_, syy, sxy) = mat.sigma(p, psi);
        let f = |u: [f64; 2]| {
            let (pp, qq) = pb.recover(u, 0.0, 0.0, false).unwrap();
            let (sxx, _, sxy) = mat.sigma(pp, qq);
            [-sxx, -sxy]
        };
        let hh = 1e-6;
        let mut j = [[0.0; 2]; 2];
        for c in 0..2 {
            let mut up = [sxy, syy];
            let mut dn = [sxy, syy];
            up[c] += hh;
            dn[c] -= hh;
            let (a, b) = (f(up), f(dn));
            for r in 0..2 {
                j[r][c] = (a[r] - b[r]) / (2.0 * hh);
            }
        }
        let tr = j[0][0] + j[1][1];
        let det = j[0][0] * j[1][1] - j[0][1] * j[1][0];
        let d = (tr * tr / 4.0 - det).sqrt();
        let mut ev = [tr / 2.0 - d, tr / 2.0 + d];
        let (la, lb) = pb.speeds(psi, 0.0, 0.0).unwrap();
        let mut sp = [la.min(lb), la.max(lb)];
        ev.sort_by(f64::total_cmp);
        sp.sort_by(f64::total_cmp);
        let e = (ev[0] - sp[0]).abs().max((ev[1] - sp[1]).abs());
        eprintln!("psi {psi_deg} deg: Jacobian eigenvalues {ev:?}, -cot(psi -/+ eps) {sp:?}");
        worst = worst.max(e);
    }
    assert!(worst < 1e-6, "{worst}");
}

#[test]
fn hopper_to_grid_masks_the_wedge() {
    let sol = march_hopper(&HopperParams {
        phi_deg: 30.0,
        phi_w_deg: 20.0,
        theta_w_deg: 15.0,
        height: 40.0,
        bottom: 4.0,
        surcharge: 1.0,
        opts: opts(40),
        frame: Frame::Planar,
        closure: HoopClosure::Active,
    })
    .unwrap();
    let grid = Grid::new(40, 50, 1.0, -20.0, 0.0).unwrap();
    let (f, mask, _) = sol.to_grid(&grid).unwrap();
    let t = 15f64.to_radians().tan();
    let mut bad = 0;
    let mut inside = 0;
    for j in 0..grid.ny {
        for i in 0..grid.nx {
            let (x, y) = (grid.xc(i), grid.yc(j));
            let expect = (4.0..=40.0).contains(&y) && x.abs() <= y * t;
            let k = grid.idx(i, j);
            if mask[k] != expect {
                bad += 1;
            }
            if mask[k] {
                inside += 1;
                assert!(f.p[k] > 0.0 && f.psi[k] > sol.mat.eps() && f.psi[k] < PI - sol.mat.eps());
            }
        }
    }
    eprintln!("hopper to_grid: {inside} cells inside, {bad} mask mismatches");
    assert_eq!(bad, 0);
}

#[test]
fn rough_bin_saturation_is_mesh_independent() {
    let mut out = Vec::new();
    for nx in [20usize, 40, 80, 160] {
        let sol = march_bin(&BinParams {
            phi_deg: 30.0,
            phi_w_deg: 20.0,
            width: 20.0,
            height: 100.0,
            surcharge: 0.0,
            opts: opts(nx),
            frame: Frame::Planar,
            closure: HoopClosure::Active,
        })
        .unwrap();
        let w = sol.wall.last().unwrap();
        let pc = sol.p[(sol.zeta.len() - 1) * nx + nx / 2 - 1];
        out.push((nx, w.sigma_n_left, pc));
    }
    eprintln!("rough bin at depth 100 (W = 20, phi_w = 20): (nx, sigma_w, p next to the centre) {out:?}");
    let d1 = (out[1].1 - out[2].1).abs();
    let d2 = (out[2].1 - out[3].1).abs();
    eprintln!("  successive sigma_w differences {d1:.3e}, {d2:.3e}, ratio {:.2}", d1 / d2);
    assert!(d2 < d1 && d2 < 0.01 * out[3].1);
}

/// The SFR flow on a stress field with a shock: a heavy Cauchy strip whose top data
/// carry a traction-continuous jump (A | B, a Lax shock) that the march keeps sharp;
/// drift (limited grad p) → spot equation → convolution on that field. Across the
/// shock band the stress jump stays O(1) under refinement while the velocity jump
/// shrinks (the velocity is continuous across stress shocks).
#[test]
fn sfr_velocity_is_continuous_across_a_stress_shock() {
    use crate::domain::{solve_flow, Boundary, BoundaryKind, Domain, FlowParams, WallMotion};
    let mat = MohrCoulomb::from_degrees(30.0).unwrap();
    let c = 0.3;
    let (left, right) = shock_states(&mat, 20.0, FRAC_PI_2, c).unwrap();
    let (w, depth, x0) = (40.0, 30.0, -8.0);
    let mut stress_jump = Vec::new();
    let mut vel_jump = Vec::new();
    let mut vel_jump_excl = Vec::new();
    for h in [0.5, 0.25] {
        let nx = (w / h) as usize;
        let top: Vec<(f64, f64)> =
            (0..nx).map(|i| if -0.5 * w + (i as f64 + 0.5) * h < x0 { left } else { right }).collect();
        let sol = march_cauchy(&CauchyParams {
            phi_deg: 30.0,
            branch: Branch::Active,
            width: w,
            depth,
            gravity: 1.0,
            periodic: false,
            top,
            opts: MarchOptions { nx, cfl: 0.4, limiter: Limiter::Minmod },
        })
        .unwrap();
        let g = Grid::new(nx, (depth / h) as usize, h, -0.5 * w, 0.0).unwrap();
        let (st, mask, jump) = sol.to_grid(&g).unwrap();
        assert!(mask.iter().all(|m| *m));
        let b = |name: &str, kind| Boundary { name: name.into(), kind };
        let mut d = Domain::rectangle(
            g,
            b("left", BoundaryKind::Wall(WallMotion::Fixed)),
            b("right", BoundaryKind::Wall(WallMotion::Fixed)),
            b("floor", BoundaryKind::Wall(WallMotion::Fixed)),
            b("top", BoundaryKind::Absorbing),
        );
        d.boundaries.push(b("orifice", BoundaryKind::SourceFlux(1.0)));
        for i in 0..g.nx {
            if g.xc(i).abs() < 4.0 {
                d.bottom[i] = 4;
            }
        }
        let f = solve_flow(&d, &st, &FlowParams::default(), None).unwrap();
        let flags: Vec<bool> = jump.iter().map(|j| *j > SHOCK_THRESHOLD).collect();
        let fs = solve_flow(&d, &st, &FlowParams::default(), Some(&flags)).unwrap();
        // per row (y in [8, 24] d, clear of the top and the orifice): the shock band
        let (mut sj, mut vj, mut vs, mut dmax, mut rows) = (0.0f64, 0.0f64, 0.0f64, 0.0f64, 0usize);
        let mut dside = 0.0f64;
        for j in 0..g.ny {
            let y = g.yc(j);
            if !(8.0..=24.0).contains(&y) {
                continue;
            }
            let band: Vec<usize> = (0..g.nx).filter(|&i| jump[g.idx(i, j)] > SHOCK_THRESHOLD).collect();
            let (Some(&i0), Some(&i1)) = (band.first(), band.last()) else { continue };
            // the indicator's tails make the band 5-6 cells; the jump itself spans 2-3
            assert!(i1 - i0 <= 5, "shock band of {} cells at y = {y}", i1 - i0 + 1);
            let (l, r) = (g.idx(i0 - 1, j), g.idx(i1 + 1, j));
            sj = sj.max((st.p[r] - st.p[l]).abs() / st.p[l].max(st.p[r]));
            vj = vj.max((f.u.0[r] - f.u.0[l]).hypot(f.u.1[r] - f.u.1[l]));
            vs = vs.max((fs.u.0[r] - fs.u.0[l]).hypot(fs.u.1[r] - fs.u.1[l]));
            // excluding the band from grad p: the drift in it stays close to a side's, no band of its own
            for i in i0..=i1 {
                let k = g.idx(i, j);
                let (a, b) = (fs.drift.dx[k], fs.drift.dy[k]);
                let (la, lb) = (fs.drift.dx[l], fs.drift.dy[l]);
                let (ra, rb) = (fs.drift.dx[r], fs.drift.dy[r]);
                dmax = dmax.max(((a - la).hypot(b - lb)).min((a - ra).hypot(b - rb)));
                dside = dside.max((la - ra).hypot(lb - rb));
            }
            rows += 1;
        }
        assert!(rows > 0, "no shock found at h = {h}");
        eprintln!(
            "shock at h = {h}: {rows} rows, stress jump across the band |dp|/p = {sj:.4}, velocity jump {vj:.3e} \
             (grad p across the band), {vs:.3e} (shock cells excluded from grad p); band drift within {dmax:.3} of a side (sides differ by up to {dside:.3})"
        );
        assert!(dmax < 0.25, "{dmax}");
        stress_jump.push(sj);
        vel_jump.push(vj);
        vel_jump_excl.push(vs);
    }
    assert!(stress_jump[1] > 0.8 * stress_jump[0] && stress_jump[1] > 0.1, "{stress_jump:?}");
    assert!(vel_jump[1] < 0.7 * vel_jump[0], "{vel_jump:?}");
    assert!(vel_jump_excl[1] < 0.7 * vel_jump_excl[0] && vel_jump_excl[1] < vel_jump[1], "{vel_jump_excl:?}");
}

/// Keeping only the rows a grid needs gives the same grid fields, the same forces, and
/// far fewer rows; the plan bounds the rows kept and estimates the full march.
#[test]
fn keeping_grid_rows_gives_the_same_grid() {
    let prm = BinParams {
        phi_deg: 30.0,
        phi_w_deg: 20.0,
        width: 20.0,
        height: 40.0,
        surcharge: 0.0,
        opts: opts(400),
        frame: Frame::Planar,
        closure: HoopClosure::Active,
    };
    let g = Grid::new(40, 80, 0.5, -10.0, 0.0).unwrap();
    let full = march_bin(&prm).unwrap();
    let kept = march_bin_keeping(&prm, &Keep::Grid(g)).unwrap();
    assert_eq!(full.to_grid(&g).unwrap(), kept.to_grid(&g).unwrap());
    assert_eq!(full.forces, kept.forces);
    assert_eq!(kept.wall.len(), kept.zeta.len());
    assert!(
        kept.zeta.len() <= 2 * g.ny + 2 && kept.zeta.len() * 4 < full.zeta.len(),
        "{} of {}",
        kept.zeta.len(),
        full.zeta.len()
    );
    let plan = march_bin_plan(&prm, &Keep::All).unwrap();
    let r = plan.rows as f64 / full.zeta.len() as f64;
    eprintln!("planned rows {} for {} marched (ratio {r:.3}); kept {}", plan.rows, full.zeta.len(), kept.zeta.len());
    assert!((0.5..=2.0).contains(&r));
    assert!(march_bin_plan(&prm, &Keep::Grid(g)).unwrap().rows >= kept.zeta.len());
    // a hopper and a Cauchy strip with explicit depths
    let hp = HopperParams {
        phi_deg: 30.0,
        phi_w_deg: 20.0,
        theta_w_deg: 10.0,
        height: 40.0,
        bottom: 5.0,
        surcharge: 0.0,
        opts: opts(200),
        frame: Frame::Planar,
        closure: HoopClosure::Active,
    };
    let hg = Grid::new(30, 60, 0.5, -7.5, 5.0).unwrap();
    let hf = march_hopper(&hp).unwrap();
    let hk = march_hopper_keeping(&hp, &Keep::Grid(hg)).unwrap();
    assert_eq!(hf.to_grid(&hg).unwrap(), hk.to_grid(&hg).unwrap());
    let hr = march_hopper_plan(&hp, &Keep::All).unwrap().rows as f64 / hf.zeta.len() as f64;
    eprintln!("hopper: planned/marched rows {hr:.3}");
    assert!((0.5..=2.0).contains(&hr));
    let kd = march_bin_keeping(&prm, &Keep::Depths(vec![3.3, 17.0])).unwrap();
    assert!(kd.zeta.len() <= 6);
}

#[test]
fn wall_state_check_uses_the_walls_own_speed() {
    // A hopper's right wall sits at x = b(zeta) with b' = -tan(theta_w): it moves to -x with
    // depth at dx/dzeta = b'. At psi = 50 deg (phi = 30 deg) both slip lines run to -x,
    // speeds -cot(20 deg) and -cot(80 deg) = -0.176, so the faster family still reaches a
    // wall receding at -tan(20 deg) = -0.364 (relative speed +0.188) but not a vertical wall
    // (relative speed -0.176). The mirrored state (psi = 130 deg) on the left wall likewise.
    let mat = MohrCoulomb::from_degrees(30.0).unwrap();
    let pb = |db: f64| open_problem(mat, 5.0, db);
    let (right, left) = (50f64.to_radians(), 130f64.to_radians());
    let wall_r = scheme::WallBc { alpha: PI, psi: right };
    let wall_l = scheme::WallBc { alpha: 0.0, psi: left };
    let hopper = pb(-20f64.to_radians().tan());
    let (p_w, psi_w) = hopper.wall_state(&wall_r, 2.0, right, 1.0, 1.0, 4.0).unwrap();
    assert!((p_w - 2.0).abs() < 1e-15 && (psi_w - right).abs() < 1e-15);
    hopper.wall_state(&wall_l, 2.0, left, -1.0, 1.0, -4.0).unwrap();
    let bin = pb(0.0);
    for (w, psi, side) in [(wall_r, right, 1.0), (wall_l, left, -1.0)] {
        let e = bin.wall_state(&w, 2.0, psi, side, 1.0, 4.0 * side).unwrap_err();
        assert!(matches!(&e, SfrError::Solver(m) if m.contains("no slip line reaches the wall")), "{e}");
    }
    // A wall opening with depth (b' = +tan 20 deg) runs away from both families.
    let e = pb(20f64.to_radians().tan()).wall_state(&wall_r, 2.0, right, 1.0, 1.0, 6.0).unwrap_err();
    assert!(matches!(&e, SfrError::Solver(_)));
}

/// A four-cell active planar problem with open ends, unit depth and a level source: the
/// setting of the recovery, wave-speed and wall-state unit tests (half-width `b0`, slope `db`).
fn open_problem(mat: MohrCoulomb, b0: f64, db: f64) -> scheme::Problem {
    scheme::Problem {
        mat,
        branch: Branch::Active,
        n: 4,
        b0,
        db,
        z0: 0.0,
        ends: scheme::Ends::Open,
        src: (0.0, 1.0),
        psi0: FRAC_PI_2,
        cfl: 0.4,
        limiter: Limiter::Minmod,
        depth: 1.0,
        xc: 0.0,
        frame: Frame::Planar,
        hoop: HoopClosure::Active,
    }
}

/// Runs `f` on a rayon pool of `threads` threads.
fn on_threads<T: Send>(threads: usize, f: impl FnOnce() -> T + Send) -> T {
    rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap().install(f)
}

/// Every stored number of a march as bits (so that `-0.0` vs `0.0` and NaN payloads count).
fn march_bits(s: &MarchSolution) -> Vec<u64> {
    let f = &s.forces;
    let forces = [f.top, f.body_s, f.hoop, f.wall_left, f.wall_right, f.bottom];
    let walls = s.wall.iter().flat_map(|w| [w.sigma_n_left, w.tau_left, w.sigma_n_right, w.tau_right]);
    s.p.iter()
        .chain(&s.psi)
        .chain(&s.jump)
        .chain(&s.zeta)
        .chain(s.row_balance.iter().flatten())
        .chain(forces.iter().flatten())
        .copied()
        .chain(walls)
        .map(f64::to_bits)
        .collect()
}

#[test]
fn marching_rows_in_parallel_is_bit_identical_to_one_thread() {
    // rows long enough for parallel tasks (a partial last task: 1100 = 4 x 256 + 76 cells)
    let nx = 1100;
    let rough = BinParams {
        phi_deg: 30.0,
        phi_w_deg: 20.0,
        width: 20.0,
        height: 1.5,
        surcharge: 0.0,
        opts: opts(nx),
        frame: Frame::Planar,
        closure: HoopClosure::Active,
    };
    let cylinder = BinParams { frame: Frame::Axisymmetric, phi_w_deg: 30.0, ..rough };
    let hopper = HopperParams {
        phi_deg: 30.0,
        phi_w_deg: 20.0,
        theta_w_deg: 20.0,
        height: 10.0,
        bottom: 9.5,
        surcharge: 0.0,
        opts: opts(nx),
        frame: Frame::Planar,
        closure: HoopClosure::Active,
    };
    let layer = LayerParams {
        phi_deg: 30.0,
        beta_deg: 0.0,
        length: 10.0,
        depth: 0.5,
        surcharge: (0..nx).map(|i| 1.0 + 0.5 * (i as f64 / 50.0).sin()).collect(),
        opts: opts(nx),
    };
    type Run = Box<dyn Fn() -> Result<MarchSolution> + Sync>;
    let runs: [(&str, Run); 4] = [
        ("rough bin", Box::new(move || march_bin(&rough))),
        ("rough cylinder", Box::new(move || march_bin(&cylinder))),
        ("hopper", Box::new(move || march_hopper(&hopper))),
        ("periodic layer", Box::new(move || march_layer(&layer))),
    ];
    for (name, run) in &runs {
        let one = on_threads(1, run).unwrap();
        let two = on_threads(2, run).unwrap();
        assert!(one.zeta.len() > 10, "{name}: {} rows", one.zeta.len());
        assert!(march_bits(&one) == march_bits(&two), "{name}: 1 and 2 threads differ");
    }
    // rows kept for a grid: the same rows and numbers on either pool
    let keep = Keep::Depths(vec![0.25, 0.75, 1.25]);
    let one = on_threads(1, || march_bin_keeping(&rough, &keep)).unwrap();
    let two = on_threads(2, || march_bin_keeping(&rough, &keep)).unwrap();
    assert!(one.zeta.len() < 12 && march_bits(&one) == march_bits(&two));
}
