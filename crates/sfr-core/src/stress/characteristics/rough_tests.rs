//! Rough-base `N_gamma` (strip footing on weighty cohesionless soil, no surcharge, fully
//! rough base) against Martin (2005): 14.75 at phi = 30 deg (issue #3). Construction in
//! `presets::rough_base_weight` (fan to tangency at the edge, fully rough base on
//! `[x_w, edge]`, rigid wedge above the alpha line leaving the base at `x_w` that meets the
//! centreline with `psi = -pi/2`).

use crate::presets::stress_fields::{footing, Base};
use std::f64::consts::PI;

const MARTIN_ROUGH_30: f64 = 14.75;

fn richardson(v: &[f64]) -> (f64, f64) {
    let k = v.len();
    let (a, b, c) = (v[k - 3], v[k - 2], v[k - 1]);
    let order = ((a - b) / (b - c)).abs().log2();
    (order, c - (b - c) / (2f64.powf(order) - 1.0))
}

fn rough(phi: f64, n: usize) -> f64 {
    footing(phi, 1.0, 0.0, 0.0, 1.0, Base::Rough, n, n as f64 / 2.0).unwrap().qu
}

#[test]
fn n_gamma_rough_30_matches_martin_with_refinement() {
    let v: Vec<f64> = [80usize, 160, 320, 640].iter().map(|&n| rough(30.0, n)).collect();
    let (order, extrap) = richardson(&v);
    let e_fine = (v[3] - MARTIN_ROUGH_30) / MARTIN_ROUGH_30;
    let e_ext = (extrap - MARTIN_ROUGH_30) / MARTIN_ROUGH_30;
    eprintln!(
        "N_gamma rough phi=30 (n = 80..640): {:?}; order {order:.2}; extrapolated {extrap:.4}; vs Martin 14.75: finest {:+.3}%, extrapolated {:+.3}%",
        v.iter().map(|x| format!("{x:.5}")).collect::<Vec<_>>(),
        100.0 * e_fine,
        100.0 * e_ext
    );
    assert!(e_fine.abs() < 5e-3, "{e_fine}");
    assert!(e_ext.abs() < 5e-3, "{e_ext}");
    let d: Vec<f64> = v.windows(2).map(|w| (w[1] - w[0]).abs()).collect();
    assert!(d[1] < d[0] && d[2] < d[1], "{v:?}");
}

#[test]
fn n_gamma_rough_table_exceeds_smooth() {
    // Martin (2005) rough values as recalled (not from a source here): printed, not asserted.
    let recalled = [2.839, 6.491, 14.75, 34.48, 85.57];
    for (&phi, &m) in [20.0, 25.0, 30.0, 35.0, 40.0].iter().zip(&recalled) {
        let r: Vec<f64> = [160usize, 320].iter().map(|&n| rough(phi, n)).collect();
        let sm = footing(phi, 1.0, 0.0, 0.0, 1.0, Base::Smooth, 320, 80.0).unwrap();
        let fr = footing(phi, 1.0, 0.0, 0.0, 1.0, Base::Rough, 320, 160.0).unwrap();
        let xw = fr.base.last().map(|b| b.0).unwrap_or(f64::NAN);
        eprintln!(
            "phi={phi}: N_gamma rough n=160 {:.4}, n=320 {:.4} (wedge leaves the base at x_w = {xw:.4} B/2); smooth {:.4}; ratio {:.3}; Martin (recalled) {m}",
            r[0], r[1], sm.qu, r[1] / sm.qu
        );
        assert!(r[1] > sm.qu, "{phi}: rough {} smooth {}", r[1], sm.qu);
    }
}

#[test]
fn weightless_rough_is_prandtl() {
    for &phi in &[20.0f64, 30.0, 40.0] {
        let t = phi.to_radians().tan();
        let nq = (PI * t).exp() * (PI / 4.0 + phi.to_radians() / 2.0).tan().powi(2);
        let nc = (nq - 1.0) / t;
        let rq = footing(phi, 1.0, 1.0, 0.0, 0.0, Base::Rough, 40, 40.0).unwrap().qu;
        let rc = footing(phi, 1.0, 0.0, 1.0, 0.0, Base::Rough, 40, 40.0).unwrap().qu;
        eprintln!("phi={phi}: rough weightless N_q {rq:.5} (Prandtl {nq:.5}), N_c {rc:.5} ({nc:.5})");
        assert!(((rq - nq) / nq).abs() < 1e-3 && ((rc - nc) / nc).abs() < 1e-3);
    }
}
