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

/// Bernoulli function `B(x) = x / (e^x - 1)`, `B(0) = 1`, to about 2 ulp for every `x`
/// (set to 0 above `x = 708`, where it is below `2.3e-305`).
///
/// Branch-free, with its own exponential ([`exp_neg`]), so that a loop over many faces
/// vectorises ([`face_coefficients_row`]): with `a = |x|` and `E = e^-a`,
/// `B(x) = a E / (1 - E)` for `x > 0` and `a / (1 - E)` for `x < 0`, `1 - E = -expm1(-a)`
/// computed without cancellation (down to the smallest `a`; only `x = 0` is set apart).
#[inline(always)]
pub fn bernoulli(x: f64) -> f64 {
    let a = x.abs();
    let (e, m) = exp_neg(a.min(708.0));
    let num = if x > 0.0 { a * e } else { a };
    let b = num / -m;
    let b = if a > 708.0 && x > 0.0 { 0.0 } else { b };
    if a == 0.0 {
        1.0
    } else {
        b
    }
}

/// `(e^-a, e^-a - 1)` for `0 <= a <= 708`, both to about 1 ulp: `-a = k ln 2 + r`
/// (`k` rounded to nearest by the `1.5 * 2^52` shift, `ln 2` in two parts),
/// `expm1(r)` by its Taylor series to `r^13` (`|r| <= ln 2 / 2`: the remainder is at
/// most `1.4e-17` relative), `e^-a = 2^k (1 + expm1 r)` and
/// `e^-a - 1 = 2^k expm1 r + (2^k - 1)`. Plain multiplications and additions only (no
/// fused multiply-add), so that scalar and vector code give the same bits.
#[inline(always)]
fn exp_neg(a: f64) -> (f64, f64) {
    // 1.5 * 2^52: adding it rounds to an integer, held in the low bits
    const SHIFT: f64 = 6755399441055744.0;
    // ln 2 = LN2_HI + LN2_LO, LN2_HI with 32 significant bits (k LN2_HI is exact)
    const LN2_HI: f64 = f64::from_bits(0x3fe6_2e42_fee0_0000);
    const LN2_LO: f64 = f64::from_bits(0x3dea_39ef_3579_3c76);
    // Taylor coefficients 1/n!, n = 2..=13
    const C: [f64; 12] = [
        1.0 / 2.0,
        1.0 / 6.0,
        1.0 / 24.0,
        1.0 / 120.0,
        1.0 / 720.0,
        1.0 / 5040.0,
        1.0 / 40320.0,
        1.0 / 362880.0,
        1.0 / 3628800.0,
        1.0 / 39916800.0,
        1.0 / 479001600.0,
        1.0 / 6227020800.0,
    ];
    let y = -a;
    let t = y * std::f64::consts::LOG2_E + SHIFT;
    let kf = t - SHIFT;
    // k in the low bits of t; 2^k = bits (k + 1023) << 52 (k >= -1022 for a <= 708)
    let k = t.to_bits().wrapping_sub(SHIFT.to_bits());
    let scale = f64::from_bits(k.wrapping_add(1023) << 52);
    let r = (y - kf * LN2_HI) - kf * LN2_LO;
    let mut q = C[11];
    for c in C[..11].iter().rev() {
        q = q * r + c;
    }
    let p = r * (1.0 + r * q); // expm1(r)
    (scale * (1.0 + p), scale * p + (scale - 1.0))
}

/// [`face_coefficients`] for a row of faces at once: `(up[i], down[i])` for drift
/// `drift_normal[i]`, the same bits as the one-face function. Scharfetter–Gummel rows
/// vectorise (AVX2 where the CPU has it).
pub fn face_coefficients_row(
    drift_normal: &[f64],
    diffusivity: f64,
    spacing: f64,
    scheme: FluxScheme,
    up: &mut [f64],
    down: &mut [f64],
) {
    match scheme {
        FluxScheme::ScharfetterGummel => sg_coefficients(drift_normal, diffusivity, spacing, up, down),
        FluxScheme::Central => {
            for ((&d, u), w) in drift_normal.iter().zip(up.iter_mut()).zip(down.iter_mut()) {
                (*u, *w) = face_coefficients(d, diffusivity, spacing, scheme);
            }
        }
    }
}

/// Scharfetter–Gummel `(a_up, a_down)` of [`face_coefficients`] for every face of a
/// row at once (see [`face_coefficients_row`]).
pub fn sg_coefficients(drift_normal: &[f64], diffusivity: f64, spacing: f64, out_up: &mut [f64], out_down: &mut [f64]) {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: the CPU has AVX2 (checked above)
        unsafe { sg_avx2(drift_normal, diffusivity, spacing, out_up, out_down) };
        return;
    }
    sg_rows(drift_normal, diffusivity, spacing, out_up, out_down);
}

/// [`sg_rows`] compiled for AVX2 (the same operations: the same bits).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn sg_avx2(dn: &[f64], d: f64, delta: f64, up: &mut [f64], down: &mut [f64]) {
    sg_rows(dn, d, delta, up, down);
}

#[inline(always)]
fn sg_rows(dn: &[f64], d: f64, delta: f64, up: &mut [f64], down: &mut [f64]) {
    for ((&v, u), w) in dn.iter().zip(up.iter_mut()).zip(down.iter_mut()) {
        (*u, *w) = sg_pair(v, d, delta);
    }
}

/// The Scharfetter–Gummel pair of [`face_coefficients`].
#[inline(always)]
fn sg_pair(dn: f64, d: f64, delta: f64) -> (f64, f64) {
    let pe = dn * delta / d;
    let bp = bernoulli(pe);
    // B(-x) = B(x) + x: one exponential per face
    (d / delta * (bp + pe), d / delta * bp)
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
        FluxScheme::ScharfetterGummel => sg_pair(dn, d, delta),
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
    fn bernoulli_matches_the_library_exponential() {
        // against x / expm1(x) of the platform's libm (and its series near 0) over
        // the whole range, and the row kernel gives the same bits as the one-face
        // function
        let mut worst: f64 = 0.0;
        let xs: Vec<f64> = (0..200_001)
            .map(|k| (k as f64 - 100_000.0) * 7.07e-3)
            .chain((0..2001).map(|k| (k as f64 - 1000.0) * 1.3e-6))
            .collect();
        for &x in &xs {
            let b = bernoulli(x);
            // reference: libm, and the series to x^4 near 0 (error below 1e-22 there)
            let r = if x.abs() < 1e-3 {
                1.0 - 0.5 * x + x * x / 12.0 - x.powi(4) / 720.0
            } else if x > 700.0 {
                x * (-x).exp()
            } else {
                x / x.exp_m1()
            };
            if r > 1e-300 {
                worst = worst.max((b - r).abs() / r);
            }
        }
        assert!(worst < 8e-16, "worst relative difference {worst:e}");
        let (mut up, mut down) = (vec![0.0; xs.len()], vec![0.0; xs.len()]);
        sg_coefficients(&xs, 1.5, 0.5, &mut up, &mut down);
        for ((&x, u), w) in xs.iter().zip(&up).zip(&down) {
            let (a, b) = face_coefficients(x, 1.5, 0.5, FluxScheme::ScharfetterGummel);
            assert!(a.to_bits() == u.to_bits() && b.to_bits() == w.to_bits(), "{x}");
        }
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
