//! Tests of the axisymmetric stresses (theory §9.2): the conical radial field and its
//! limit, the axisymmetric march (cylinder, cone) and the converging-flow (passive) march.

#![allow(clippy::needless_range_loop)] // index loops over paired arrays read clearer in these tests

use super::radial::wedge_right_half;
use super::*;
use crate::stress::HoopClosure;

/// Finite-difference residual of the axisymmetric equilibrium (theory §9.2) of a field
/// given pointwise, at `(r, z)` with step `d` (units of `f_g`).
fn axi_residual(
    mat: &MohrCoulomb,
    closure: HoopClosure,
    f: &dyn Fn(f64, f64) -> (f64, f64),
    r: f64,
    z: f64,
    d: f64,
) -> (f64, f64) {
    let sig = |r: f64, z: f64| {
        let (p, psi) = f(r, z);
        mat.sigma(p, psi)
    };
    let (e, w, n, s) = (sig(r + d, z), sig(r - d, z), sig(r, z + d), sig(r, z - d));
    let (p, psi) = f(r, z);
    let (srr, _, srz) = mat.sigma(p, psi);
    let stt = closure.hoop_stress(mat, p);
    let rr = (e.0 - w.0) / (2.0 * d) + (n.2 - s.2) / (2.0 * d) + (srr - stt) / r;
    let rz = (e.2 - w.2) / (2.0 * d) + (n.1 - s.1) / (2.0 * d) + srz / r + 1.0;
    (rr, rz)
}

#[test]
fn cone_radial_field_is_in_axisymmetric_equilibrium_and_meets_the_wall() {
    for (closure, phi, phi_w, th) in [
        (HoopClosure::Converging, 40.0, 20.0, 20.0),
        (HoopClosure::Converging, 30.0, 10.0, 10.0),
        (HoopClosure::Converging, 30.0, 0.0, 25.0),
    ] {
        let rf = radial_cone_field(phi, phi_w, th, closure)
            .unwrap_or_else(|e| panic!("{closure:?} {phi} {phi_w} {th}: {e}"));
        assert_eq!(rf.frame, crate::mesh::Frame::Axisymmetric);
        let mat = rf.mat;
        let f = |r: f64, z: f64| rf.at(r, z).unwrap();
        // interior points of the meridional half-plane, away from the wall and the axis
        let tw = rf.theta_w;
        let mut res = 0.0f64;
        for a in 1..=8 {
            for b in 1..=4 {
                let theta = tw * a as f64 / 10.0;
                let rho = 5.0 * b as f64;
                let (r, z) = (rho * theta.sin(), rho * theta.cos());
                let d = 1e-3 * rho * tw;
                let (x, y) = axi_residual(&mat, closure, &f, r, z, d);
                res = res.max(x.abs()).max(y.abs());
            }
        }
        let (_, pw, _) = super::radial::cone_ends_for_test(&mat, rf.phi_w, tw, closure);
        let wall_err = (pw - rf.psi.last().unwrap()).abs();
        eprintln!(
            "cone {closure:?} phi={phi} phi_w={phi_w} theta_w={th}: q0 = {:.6}, q(wall) = {:.6}, psi(wall) = {:.4} deg, \
             wall psi error {wall_err:.2e}, FD axisymmetric equilibrium residual {res:.2e} (units f_g)",
            rf.q0(),
            rf.q.last().unwrap(),
            rf.psi.last().unwrap().to_degrees()
        );
        assert!(wall_err < 1e-9);
        assert!(res < 1e-4, "residual {res}");
        // the field without the hoop terms is not in axisymmetric equilibrium: the check can fail
        let wedge = wedge_right_half(phi, th, rf.q0(), rf.branch);
        if let Some((qw, pw)) = wedge {
            assert!(
                (qw[qw.len() - 1] - rf.q.last().unwrap()).abs() + (pw[pw.len() - 1] - rf.psi.last().unwrap()).abs()
                    > 1e-3
            );
        }
    }
}

#[test]
fn meridional_shooter_without_hoop_is_the_wedge_mirrored() {
    // the right half of the wedge from the cone's shooter (no hoop terms) is the left half
    // of radial_hopper_field mirrored: q equal, psi -> pi - psi
    for (branch, phi_w, th) in
        [(Branch::Passive, 20.0, 15.0), (Branch::Passive, 10.0, 30.0), (Branch::Active, 20.0, 2.0)]
    {
        let rf = radial_hopper_field(30.0, phi_w, th, branch).unwrap();
        let (q, psi) = wedge_right_half(30.0, th, rf.q0(), branch).unwrap();
        let mut e = 0.0f64;
        for k in 0..q.len() {
            let d = crate::stress::characteristics::unwrap_pi(std::f64::consts::PI - rf.psi[k], psi[k]) - psi[k];
            e = e.max((q[k] - rf.q[k]).abs() / rf.q[k]).max(d.abs());
        }
        eprintln!("wedge {branch:?} phi_w={phi_w} theta_w={th}: right-half shooter vs mirrored left half {e:.2e}");
        assert!(e < 1e-10, "{e}");
    }
}

/// The closed form `90° - arccos((1 - s)/(2 s))/2 - (phi_w + D)/2` (degrees), `sin D = sin
/// phi_w / sin phi`.
fn closed_form_limit(phi: f64, phi_w: f64) -> f64 {
    let (p, pw) = (phi.to_radians(), phi_w.to_radians());
    let s = p.sin();
    let d = (pw.sin() / s).asin();
    90.0 - 0.5 * ((1.0 - s) / (2.0 * s)).acos().to_degrees() - 0.5 * (pw + d).to_degrees()
}

#[test]
fn conical_limit_table_and_the_wedge_exists_at_every_angle() {
    eprintln!("conical radial field (converging flow): existence limit by bisection");
    eprintln!("  phi  phi_w  theta_max (fold)  theta_second (2nd root appears)  closed form");
    let mut rows = Vec::new();
    for phi in [30.0, 40.0, 50.0] {
        for phi_w in [10.0, 20.0, 30.0] {
            if phi_w >= phi {
                continue;
            }
            let lim = cone_mass_flow_limit(phi, phi_w, HoopClosure::Converging).unwrap();
            let cf = closed_form_limit(phi, phi_w);
            eprintln!(
                "  {phi:4.0} {phi_w:6.0}  {:16.4}  {:>31}  {cf:11.4}",
                lim.theta_max.to_degrees(),
                lim.theta_second.map_or("-".to_string(), |t| format!("{:.4}", t.to_degrees()))
            );
            rows.push((phi, phi_w, lim, cf));
        }
    }
    for &(phi, phi_w, lim, _) in &rows {
        let tmax = lim.theta_max.to_degrees();
        // inside: the field exists; 0.5 deg beyond: it does not
        assert!(radial_cone_field(phi, phi_w, tmax - 0.05, HoopClosure::Converging).is_ok());
        assert!(radial_cone_field(phi, phi_w, tmax + 0.5, HoopClosure::Converging).is_err());
        // where the second root is seen it appears below the fold, at the closed form
        if let Some(t2) = lim.theta_second {
            assert!(t2.to_degrees() < tmax);
        }
    }
    for &(phi, phi_w, lim, cf) in &rows {
        if let Some(t2) = lim.theta_second {
            assert!((t2.to_degrees() - cf).abs() < 2e-3, "{phi} {phi_w}: {} vs {cf}", t2.to_degrees());
        }
    }
    // the active closure has no conical field even for slender cones (measured)
    assert!(radial_cone_field(30.0, 20.0, 1.0, HoopClosure::Active).is_err());
    // Jenike's case phi = 40, phi_w = 20
    let j = rows.iter().find(|r| r.0 == 40.0 && r.1 == 20.0).unwrap();
    eprintln!("phi = 40, phi_w = 20: conical limit {:.3} deg", j.2.theta_max.to_degrees());
    // the wedge's converging-flow field exists at every wall angle tested, beyond each
    // conical limit of the table (radial_hopper_field unwraps the wall psi near the
    // centreline's, which limits it to theta_w + (phi_w + D)/2 < 90 deg)
    for phi_w in [10.0, 20.0, 30.0] {
        for th in [5.0, 20.0, 30.0, 40.0, 45.0] {
            let r = radial_hopper_field(40.0, phi_w, th, Branch::Passive);
            eprintln!(
                "wedge phi=40 phi_w={phi_w} theta_w={th}: {}",
                match &r {
                    Ok(f) => format!("q0 = {:.5}", f.q0()),
                    Err(e) => e.to_string(),
                }
            );
            assert!(r.is_ok());
        }
    }
}

fn opts(nx: usize) -> MarchOptions {
    MarchOptions { nx, ..MarchOptions::default() }
}

fn cylinder(phi_w: f64, width: f64, height: f64, q: f64, nx: usize) -> MarchSolution {
    march_bin(&BinParams {
        phi_deg: 30.0,
        phi_w_deg: phi_w,
        width,
        height,
        surcharge: q,
        opts: opts(nx),
        frame: Frame::Axisymmetric,
        closure: HoopClosure::Active,
    })
    .unwrap()
}

/// Largest `|row balance|` over the kept rows, relative to the weight marched.
fn worst_balance(sol: &MarchSolution) -> f64 {
    let w = sol.forces.body_s[1].abs().max(1e-300);
    sol.row_balance.iter().fold(0.0f64, |m, b| m.max(b[0].abs()).max(b[1].abs())) / w
}

#[test]
fn smooth_cylinder_is_the_active_state_to_round_off() {
    for q in [0.0, 3.0] {
        let sol = cylinder(0.0, 20.0, 60.0, q, 40);
        assert_eq!(sol.frame, Frame::Axisymmetric);
        let s = sol.mat.s();
        let (mut ep, mut eq) = (0.0f64, 0.0f64);
        for (r, &z) in sol.zeta.iter().enumerate() {
            for i in 0..sol.nx {
                let (p, psi) = sol.at(r, i).unwrap();
                ep = ep.max((p - (q + z) / (1.0 + s)).abs() / (q + z).max(1.0));
                eq = eq.max((psi - FRAC_PI_2).abs());
            }
        }
        let res = sol.forces.residual();
        // the weight per radian: R^2/2 per unit depth
        let weight = 0.5 * 10.0f64.powi(2) * 60.0;
        eprintln!(
            "smooth cylinder q_s={q}: rows {}, max |p - exact|/p = {ep:.3e}, max |psi - pi/2| = {eq:.3e}, force residual {res:?}, \
             worst row balance {:.2e}, body {:.12} (exact {weight}), hoop {:?}",
            sol.zeta.len(),
            worst_balance(&sol),
            sol.forces.body_s[1],
            sol.forces.hoop
        );
        assert!(ep < 1e-13 && eq < 1e-14);
        assert!((sol.forces.body_s[1] / weight - 1.0).abs() < 1e-13);
        assert!(worst_balance(&sol) < 1e-13);
        assert!(sol
            .wall
            .iter()
            .all(|w| w.tau_right.abs() <= 1e-14 * w.sigma_n_right.max(1.0) && w.sigma_n_left == 0.0));
    }
}

#[test]
fn rough_cylinder_janssen_saturation() {
    // Janssen (force balance on a slice, any K): sigma_w -> R / (2 tan phi_w).
    for (phi_w, nx, h) in [(20.0, 80, 600.0), (20.0, 160, 600.0), (30.0, 80, 600.0)] {
        let (w, rad) = (20.0, 10.0);
        let sol = cylinder(phi_w, w, h, 0.0, nx);
        let mu_w = f64::to_radians(phi_w).tan();
        let sat_j = rad / (2.0 * mu_w);
        let last = sol.wall.len() - 1;
        let sat = sol.wall[last].sigma_n_right;
        let target = (1.0 - (-1.0f64).exp()) * sat;
        let efold = sol.zeta[sol.wall.iter().position(|ws| ws.sigma_n_right >= target).unwrap()];
        eprintln!(
            "cylinder R={rad} phi_w={phi_w} nx={nx} H={h}: sigma_w(H) = {sat:.6} (Janssen R/(2 tan phi_w) = {sat_j:.6}, rel {:.2e}), \
             tau_w(H) = {:.6} (R/2 = {}), e-fold depth {efold:.3} (H = {:.1} e-folds), worst row balance {:.2e}, rows {}",
            sat / sat_j - 1.0,
            -sol.wall[last].tau_right,
            0.5 * rad,
            h / efold,
            worst_balance(&sol),
            sol.zeta.len()
        );
        for r in (0..sol.zeta.len()).step_by(sol.zeta.len() / 8) {
            eprintln!(
                "  zeta {:8.3}  sigma_w {:8.5}  p_axis {:8.4}",
                sol.zeta[r],
                sol.wall[r].sigma_n_right,
                sol.p[r * sol.nx]
            );
        }
        assert!(h / efold >= 10.0);
        assert!((sat / sat_j - 1.0).abs() < 1e-3);
        assert!(worst_balance(&sol) < 1e-12);
    }
}

#[allow(clippy::too_many_arguments)]
fn hopper(
    frame: Frame,
    closure: HoopClosure,
    phi: f64,
    phi_w: f64,
    th: f64,
    h: f64,
    bottom: f64,
    nx: usize,
) -> MarchSolution {
    march_hopper(&HopperParams {
        phi_deg: phi,
        phi_w_deg: phi_w,
        theta_w_deg: th,
        height: h,
        bottom,
        surcharge: 0.0,
        opts: opts(nx),
        frame,
        closure,
    })
    .unwrap_or_else(|e| panic!("{frame:?} {closure:?} {phi} {phi_w} {th}: {e}"))
}

/// `(max |p / p_radial - 1|, max |psi - psi_radial|)` over the row nearest height `y`.
fn radial_gap(sol: &MarchSolution, rf: &RadialField, h: f64, y: f64) -> (f64, f64, f64) {
    let r = sol.zeta.partition_point(|&z| z < h - y).min(sol.zeta.len() - 1);
    let yr = h - sol.zeta[r];
    let (mut dp, mut dq) = (0.0f64, 0.0f64);
    for i in 0..sol.nx {
        let (pe, qe) = rf.at(sol.x(r, i), yr).unwrap();
        let (p, psi) = sol.at(r, i).unwrap();
        dp = dp.max((p / pe - 1.0).abs());
        dq = dq.max((psi - crate::stress::characteristics::unwrap_pi(qe, psi)).abs());
    }
    (dp, dq, yr)
}

#[test]
fn converging_marches_approach_the_radial_fields_near_the_apex() {
    let (phi, phi_w, th, h) = (40.0, 5.0, 10.0, 200.0);
    let cone = radial_cone_field(phi, phi_w, th, HoopClosure::Converging).unwrap();
    let wedge = radial_hopper_field(phi, phi_w, th, Branch::Passive).unwrap();
    for (frame, rf) in [(Frame::Axisymmetric, &cone), (Frame::Planar, &wedge)] {
        let mut gaps = Vec::new();
        for nx in [20usize, 40, 80] {
            let sol = hopper(frame, HoopClosure::Converging, phi, phi_w, th, h, 1.0, nx);
            let res = sol.forces.residual();
            for y in [100.0, 50.0, 20.0, 10.0, 5.0, 2.0] {
                let (dp, dq, yr) = radial_gap(&sol, rf, h, y);
                if nx == 40 {
                    eprintln!("  {frame:?} nx=40 y={yr:8.3}: max |p/p_radial - 1| = {dp:.4}, max |psi - psi_radial| = {:.3} deg", dq.to_degrees());
                }
            }
            let (dp, dq, _) = radial_gap(&sol, rf, h, 2.0);
            eprintln!(
                "{frame:?} converging nx={nx}: rows {}, at y = 2: p {dp:.4e}, psi {:.4e} deg; force residual {res:?}, worst row balance {:.2e}",
                sol.zeta.len(),
                dq.to_degrees(),
                worst_balance(&sol)
            );
            assert!(worst_balance(&sol) < 1e-12);
            gaps.push((nx, dp, dq));
        }
        let order = |a: f64, b: f64| (a / b).log2();
        eprintln!(
            "{frame:?}: (nx, p gap, psi gap rad) at y = 2: {gaps:?}, orders p {:.2} {:.2}, psi {:.2} {:.2}",
            order(gaps[0].1, gaps[1].1),
            order(gaps[1].1, gaps[2].1),
            order(gaps[0].2, gaps[1].2),
            order(gaps[1].2, gaps[2].2)
        );
        // first order or better over the three resolutions (measured: cone 1.01/1.01 in p,
        // 1.06/1.03 in psi; wedge 1.06/0.69 in p)
        assert!(0.5 * order(gaps[0].1, gaps[2].1) > 0.85 && 0.5 * order(gaps[0].2, gaps[2].2) > 0.85);
        if frame == Frame::Axisymmetric {
            assert!(order(gaps[0].1, gaps[1].1) > 0.9 && order(gaps[1].1, gaps[2].1) > 0.9);
            assert!(gaps[2].1 < 5e-3);
        }
    }
}
