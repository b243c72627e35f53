//! The one face flux of the spot equation, shared by every grid (Cartesian [`crate::spot`],
//! tensor [`crate::polar`], 1D [`crate::oned`]).
//!
//! Across a face between an "up" cell and a "down" cell at centre distance `delta`, with
//! drift component `d_n` along up → down and diffusivity `D`, the spot flux per unit face
//! area along up → down is `J = a_up rho_up - a_down rho_down` with `(a_up, a_down)` from
//! [`face_coefficients`]. The caller multiplies by the face area (length in 2D, the metric
//! factor `r` or `g(s)` on curved grids).

/// Face-flux discretisation.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum FluxScheme {
    /// Exponential fitting (Scharfetter–Gummel / Il'in–Allen–Southwell).
    #[default]
    ScharfetterGummel,
    /// Central differences.
    Central,
}

/// Bernoulli function `B(x) = x / (e^x - 1)`, `B(0) = 1`, accurate for every `x`.
#[inline]
pub fn bernoulli(x: f64) -> f64 {
    if x.abs() < 1e-3 {
        1.0 - 0.5 * x + x * x / 12.0
    } else if x > 700.0 {
        x * (-x).exp()
    } else {
        x / x.exp_m1()
    }
}

/// `(a_up, a_down)`: the flux along up → down per unit face area is
/// `a_up rho_up - a_down rho_down`, for drift `drift_normal` along up → down, diffusivity
/// `diffusivity` and centre distance `spacing`.
///
/// Scharfetter–Gummel: `a_up = D/δ B(-Pe)`, `a_down = D/δ B(Pe)`, `Pe = d_n δ / D` (both
/// `>= 0` for every `Pe`: an M-matrix), evaluated with one exponential through
/// `B(-x) = B(x) + x`. Central: `a_up = d_n/2 + D/δ`, `a_down = -d_n/2 + D/δ`
/// (an M-matrix while `|Pe| < 2`).
#[inline]
pub fn face_coefficients(drift_normal: f64, diffusivity: f64, spacing: f64, scheme: FluxScheme) -> (f64, f64) {
    let (dn, d, delta) = (drift_normal, diffusivity, spacing);
    match scheme {
        FluxScheme::ScharfetterGummel => {
            let pe = dn * delta / d;
            let bp = bernoulli(pe);
            // B(-x) = B(x) + x: one exponential per face
            (d / delta * (bp + pe), d / delta * bp)
        }
        FluxScheme::Central => (0.5 * dn + d / delta, -0.5 * dn + d / delta),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const SCHEMES: [FluxScheme; 2] = [FluxScheme::ScharfetterGummel, FluxScheme::Central];

    #[test]
    fn bernoulli_is_smooth() {
        for &x in &[-800.0, -30.0, -1.0, -1e-3, -1e-9, 0.0, 1e-9, 1e-3, 1.0, 30.0, 800.0] {
            let b: f64 = bernoulli(x);
            assert!(b.is_finite() && b >= 0.0);
            // B(-x) = B(x) + x
            assert!((bernoulli(-x) - bernoulli(x) - x).abs() < 1e-9 * (1.0 + x.abs()));
        }
        let x: f64 = 1.0001e-3;
        assert!((bernoulli(x) - x / x.exp_m1()).abs() < 1e-12);
    }

    #[test]
    fn zero_drift_is_central_diffusion() {
        for s in SCHEMES {
            let (a, b) = face_coefficients(0.0, 1.5, 0.5, s);
            assert_eq!((a, b), (3.0, 3.0), "{s:?}");
        }
        // small Pe: SG tends to central to O(Pe^2)
        let (d, h) = (1.5, 0.5);
        for dn in [1e-4, -3e-4, 1e-2] {
            let (a, b) = face_coefficients(dn, d, h, FluxScheme::ScharfetterGummel);
            let (ac, bc) = face_coefficients(dn, d, h, FluxScheme::Central);
            let pe: f64 = dn * h / d;
            assert!((a - ac).abs() <= d / h * pe * pe && (b - bc).abs() <= d / h * pe * pe, "{dn}");
        }
    }

    #[test]
    fn large_peclet_is_upwind() {
        let (d, h) = (1.5, 0.5);
        for dn in [300.0, 3000.0, 1e6] {
            let (a, b) = face_coefficients(dn, d, h, FluxScheme::ScharfetterGummel);
            assert!((a - dn).abs() < 1e-12 * dn && b.abs() < 1e-12 * dn, "{dn}: {a} {b}");
            let (a, b) = face_coefficients(-dn, d, h, FluxScheme::ScharfetterGummel);
            assert!(a.abs() < 1e-12 * dn && (b - dn).abs() < 1e-12 * dn, "{dn}: {a} {b}");
        }
    }

    #[test]
    fn m_matrix_signs_and_neighbour_antisymmetry() {
        let (d, h) = (1.5, 0.5);
        for k in -400..=400 {
            let dn = k as f64 * 0.37;
            let pe = dn * h / d;
            let (a, b) = face_coefficients(dn, d, h, FluxScheme::ScharfetterGummel);
            assert!(a >= 0.0 && b >= 0.0, "SG at Pe {pe}: {a} {b}");
            // the flux consistency: J(rho, rho) = d_n rho for a uniform density
            assert!((a - b - dn).abs() < 1e-12 * (1.0 + dn.abs()), "{pe}");
            let (ac, bc) = face_coefficients(dn, d, h, FluxScheme::Central);
            if pe.abs() < 2.0 {
                assert!(ac > 0.0 && bc > 0.0, "central at Pe {pe}");
            }
            assert!((ac - bc - dn).abs() < 1e-12 * (1.0 + dn.abs()));
            // seen from the other cell (drift reversed), the coefficients swap: J_down->up = -J_up->down
            for s in SCHEMES {
                let (a, b) = face_coefficients(dn, d, h, s);
                let (ra, rb) = face_coefficients(-dn, d, h, s);
                let tol = 1e-12 * (a.abs() + b.abs());
                assert!((ra - b).abs() <= tol && (rb - a).abs() <= tol, "{s:?} Pe {pe}: {a} {b} / {ra} {rb}");
            }
        }
    }
}
