//! `N_gamma` (strip footing on weighty, cohesionless soil without surcharge) compared with
//! the exact method-of-characteristics values of Martin (2005), and the measured reason
//! why the first rough-base construction (wedge under the edge alpha line) fails with weight.
//!
//! Reference values. Martin, C.M. (2005), "Exact bearing capacity calculations using the
//! method of characteristics", Proc. 11th IACMAG, Turin, vol. 4, pp. 441-450 (also his
//! program ABC, 2004). Only the phi = 30 deg values are quoted here: smooth 7.653, rough
//! 14.75, as given in issue #3 (and widely reproduced). The table for 20, 25, 35, 40 deg
//! could not be retrieved from a source (the stored copies of the paper, of the ABC
//! manual and of Han et al. 2016 hold only their opening pages), so those angles are
//! measured and printed (converged values with the observed order), not asserted against
//! numbers from memory.

use super::lattice::{march, End, March};
use super::*;
use crate::presets::stress_fields::{footing, Base};
use std::f64::consts::FRAC_PI_2;

/// Martin (2005) smooth-base `N_gamma` at phi = 30 deg (issue #3).
const MARTIN_SMOOTH_30: f64 = 7.653;

/// Richardson extrapolation of the last three values of a sequence refined by 2:
/// returns (observed order, extrapolated value).
fn richardson(v: &[f64]) -> (f64, f64) {
    let k = v.len();
    let (a, b, c) = (v[k - 3], v[k - 2], v[k - 1]);
    let order = ((a - b) / (b - c)).abs().log2();
    (order, c - (b - c) / (2f64.powf(order) - 1.0))
}

#[test]
fn n_gamma_smooth_table_and_convergence() {
    // n surface nodes, fan density proportional (both refined by 2 each level).
    let levels = [(80usize, 20.0), (160, 40.0), (320, 80.0), (640, 160.0)];
    let mut rows = Vec::new();
    for &phi in &[20.0, 25.0, 30.0, 35.0, 40.0] {
        let v: Vec<f64> =
            levels.iter().map(|&(n, d)| footing(phi, 1.0, 0.0, 0.0, 1.0, Base::Smooth, n, d).unwrap().qu).collect();
        let (order, extrap) = richardson(&v);
        let diffs: Vec<f64> = v.windows(2).map(|w| (w[1] - w[0]).abs()).collect();
        eprintln!(
            "N_gamma smooth phi={phi}: {:?}; successive differences {:.2e} {:.2e} {:.2e}; order {order:.2}; extrapolated {extrap:.5}; finest vs extrapolated {:+.3e}",
            v.iter().map(|x| format!("{x:.5}")).collect::<Vec<_>>(),
            diffs[0],
            diffs[1],
            diffs[2],
            (v[3] - extrap) / extrap
        );
        // Monotone convergence at an order of at least 1.3 (measured 1.6-1.9).
        assert!(diffs[1] < diffs[0] && diffs[2] < diffs[1], "{phi}: {v:?}");
        assert!(order > 1.3, "{phi}: order {order}");
        rows.push((phi, v[3], extrap));
    }
    let (_, fine, extrap) = rows[2];
    let e_fine = (fine - MARTIN_SMOOTH_30) / MARTIN_SMOOTH_30;
    let e_ext = (extrap - MARTIN_SMOOTH_30) / MARTIN_SMOOTH_30;
    eprintln!("phi=30 vs Martin (2005) 7.653: finest {:+.4}%, extrapolated {:+.4}%", 100.0 * e_fine, 100.0 * e_ext);
    // Martin quotes 4 significant figures: half a unit in the last place is 6.5e-5.
    assert!(e_ext.abs() < 2e-4, "{e_ext}");
    assert!(e_fine.abs() < 5e-4, "{e_fine}");
    // N_gamma grows with phi (sanity of the table).
    assert!(rows.windows(2).all(|w| w[1].2 > 1.8 * w[0].2), "{rows:?}");
}

/// The last α line of a centred fan to `psi_end` at the edge `(1, 0)` of a footing on a
/// weighty half-space (phi = 30 deg, gamma = 1) with a small surcharge `lam`: returns its
/// least `x`, the `psi` there, and (`y`, `psi`) where it crosses the centreline `x = 0`.
fn edge_alpha_line(lam: f64, psi_end: f64, n: usize) -> (f64, f64, Option<(f64, f64)>) {
    let moc = Moc::new(MohrCoulomb { phi: 30f64.to_radians() }, (0.0, -1.0)).unwrap();
    let load = SurfaceLoad { sigma_n: lam, obliquity: 0.0 };
    let data: Vec<Node> = (0..=n)
        .map(|i| {
            let x = 1.0 + 8.0 * ((n - i) as f64 / n as f64).powi(2);
            moc.traction_node(x, 0.0, -FRAC_PI_2, load, Branch::Passive).unwrap()
        })
        .collect();
    let spec = March {
        data,
        inward: (0.0, -1.0),
        first: End::default(),
        last: End { fan_to: Some(psi_end), wall: None, corner_jump: false },
        fan_density: 40.0,
        y_min: f64::NEG_INFINITY,
        max_nodes: MAX_NODES,
    };
    let mesh = march(&moc, &spec).unwrap();
    let amax = *mesh.ia.iter().max().unwrap();
    let line: Vec<Node> = mesh.nodes.iter().zip(&mesh.ia).filter(|(_, a)| **a == amax).map(|(nd, _)| *nd).collect();
    let k = (0..line.len()).min_by(|&i, &j| line[i].x.total_cmp(&line[j].x)).unwrap();
    let cross = line.iter().find(|nd| nd.x <= 0.0).map(|nd| (nd.y, nd.psi));
    (line[k].x, line[k].psi, cross)
}

#[test]
fn rough_base_with_weight_edge_alpha_line_turns_back() {
    // Why `Base::Rough` with gamma > 0 is refused: the construction that is exact without
    // weight (rigid wedge above the last fan alpha line from the edge, which must meet the
    // centreline with psi = -pi/2) has no solution with weight and vanishing surcharge.
    // For every fan end between -pi/2 and tangency with the base (-(pi - eps)), the alpha
    // line from the edge turns back toward +x at a distance proportional to the surcharge
    // q (it becomes vertical where psi ~ -60 deg), so as q -> 0 it never reaches the
    // centreline, let alone with psi = -pi/2. Measured with q = 0.1, 0.01, 0.001 gamma B/2.
    let eps = std::f64::consts::FRAC_PI_4 - 15f64.to_radians();
    let ends: Vec<f64> = (0..=9).map(|k| -PI + eps + k as f64 * (FRAC_PI_2 - eps) / 9.0).collect();
    let mut reach = Vec::new();
    for &lam in &[0.1, 0.01, 0.001] {
        let mut worst: f64 = 0.0;
        for &pe in &ends {
            let (xmin, psi_turn, cross) = edge_alpha_line(lam, pe, 80);
            worst = worst.max(1.0 - xmin);
            if let Some((y, psi)) = cross {
                // Only the widest fan with the largest surcharge gets there, and far from
                // the symmetry value.
                eprintln!("    lam {lam} fan end {pe:.3}: crosses x = 0 at y = {y:.3} with psi = {psi:.3}");
                assert!(lam == 0.1 && psi > -FRAC_PI_2 + 0.3, "{lam} {pe} {psi}");
            } else {
                // Turning point: the alpha direction psi - eps is vertical there.
                assert!((psi_turn - eps + FRAC_PI_2).abs() < 0.1, "{lam} {pe} {psi_turn}");
            }
        }
        eprintln!(
            "rough base, gamma = 1, q = {lam}: largest inward reach of the edge alpha line {worst:.4} (half-width 1)"
        );
        reach.push(worst);
    }
    // Reach proportional to q: ratios ~10 per decade.
    let (r1, r2) = (reach[1] / reach[2], reach[0] / reach[1]);
    eprintln!("reach ratios per decade of q: {r2:.2}, {r1:.2}");
    assert!(reach[1] < 0.2 && reach[2] < 0.02, "{reach:?}");
    assert!((r1 - 10.0).abs() < 2.0, "{r1}");
    // Hence with weight the rough-base preset uses a different construction
    // (`presets::rough_base_weight`: fan to tangency, fully rough base up to x_w, wedge from
    // there), tested in `rough_tests.rs`.
}
