//! Random numbers: seeded splitmix64 streams, uniforms and ziggurat normals.

use std::sync::OnceLock;

/// splitmix64 step (Steele, Lea & Flood 2014), used to seed the streams.
#[inline]
fn splitmix64(x: &mut u64) -> u64 {
    *x = x.wrapping_add(0x9E37_79B9_7F4A_7C15);
    let mut z = *x;
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// xoshiro256++ (Blackman & Vigna), one independent stream per walker.
#[derive(Debug, Clone)]
pub struct Rng {
    s: [u64; 4],
}

/// Layers of the ziggurat.
const ZIG_LAYERS: usize = 256;
/// Start of the tail (`x_1`) and common area `V` of the layers under
/// `f(x) = exp(-x²/2)`, for 256 layers (Marsaglia & Tsang 2000).
const ZIG_R: f64 = 3.654_152_885_361_009;
const ZIG_V: f64 = 0.004_928_673_233_99;

/// The ziggurat of the half normal (Doornik's ZIGNOR layout, 2005): layer `i` is the
/// rectangle `[0, x_i] x [f(x_i), f(x_{i+1})]`, the base layer (`i = 0`, `x_0 = V/f(R)`)
/// the rectangle under `f(R)` plus the tail beyond `R`; `ratio_i = x_{i+1}/x_i`.
struct Ziggurat {
    x: [f64; ZIG_LAYERS + 1],
    ratio: [f64; ZIG_LAYERS],
}

fn ziggurat() -> &'static Ziggurat {
    static Z: OnceLock<Ziggurat> = OnceLock::new();
    Z.get_or_init(|| {
        let mut x = [0.0; ZIG_LAYERS + 1];
        let mut f = (-0.5 * ZIG_R * ZIG_R).exp();
        x[0] = ZIG_V / f;
        x[1] = ZIG_R;
        for i in 2..ZIG_LAYERS {
            x[i] = (-2.0 * (ZIG_V / x[i - 1] + f).ln()).sqrt();
            f = (-0.5 * x[i] * x[i]).exp();
        }
        x[ZIG_LAYERS] = 0.0;
        let mut ratio = [0.0; ZIG_LAYERS];
        for i in 0..ZIG_LAYERS {
            ratio[i] = x[i + 1] / x[i];
        }
        Ziggurat { x, ratio }
    })
}

impl Rng {
    /// The stream of walker `id` under `seed`.
    pub fn stream(seed: u64, id: u64) -> Self {
        let mut x = seed;
        let a = splitmix64(&mut x);
        let mut y = a ^ id.wrapping_mul(0xD1B5_4A32_D192_ED03);
        let mut s = [0u64; 4];
        for v in s.iter_mut() {
            *v = splitmix64(&mut y);
        }
        if s.iter().all(|&v| v == 0) {
            s[0] = 1;
        }
        Rng { s }
    }

    /// Next 64 random bits.
    #[inline]
    pub fn next_u64(&mut self) -> u64 {
        let s = &mut self.s;
        let r = s[0].wrapping_add(s[3]).rotate_left(23).wrapping_add(s[0]);
        let t = s[1] << 17;
        s[2] ^= s[0];
        s[3] ^= s[1];
        s[1] ^= s[2];
        s[0] ^= s[3];
        s[2] ^= t;
        s[3] = s[3].rotate_left(45);
        r
    }

    /// Uniform in the open interval (0, 1).
    #[inline]
    pub fn uniform(&mut self) -> f64 {
        ((self.next_u64() >> 11) as f64 + 0.5) * (1.0 / (1u64 << 53) as f64)
    }

    /// A standard normal: the ziggurat method (Marsaglia & Tsang 2000, 256 layers, in
    /// Doornik's 2005 form). One 64-bit draw gives the layer (its low 8 bits) and a
    /// signed uniform (its high 53 bits); about 99 % of the draws end in a layer's
    /// rectangle (a compare and a multiplication), the rest test the wedge under
    /// `exp(-x²/2)` or sample the tail beyond `R` exactly (Marsaglia 1964).
    #[inline]
    pub fn normal(&mut self) -> f64 {
        let z = ziggurat();
        loop {
            let r = self.next_u64();
            let i = (r & 0xff) as usize;
            // signed uniform in (-1, 1), never 0, symmetric
            let u = ((r >> 11) as f64 + 0.5) * (1.0 / (1u64 << 52) as f64) - 1.0;
            if u.abs() < z.ratio[i] {
                return u * z.x[i];
            }
            if let Some(v) = self.normal_rare(z, i, u) {
                return v;
            }
        }
    }

    /// The ziggurat's rare cases: the tail (base layer) or the wedge test (`None`:
    /// rejected, draw again).
    #[cold]
    fn normal_rare(&mut self, z: &Ziggurat, i: usize, u: f64) -> Option<f64> {
        if i == 0 {
            // the tail beyond R: x = R + a with density ∝ exp(-R a - a²/2)
            loop {
                let a = -self.uniform().ln() / ZIG_R;
                let b = -self.uniform().ln();
                if 2.0 * b >= a * a {
                    return Some(if u < 0.0 { -(ZIG_R + a) } else { ZIG_R + a });
                }
            }
        }
        let x = u * z.x[i];
        // a uniform height between f(x_i) and f(x_{i+1}), relative to f(x)
        let f0 = (-0.5 * (z.x[i] * z.x[i] - x * x)).exp();
        let f1 = (-0.5 * (z.x[i + 1] * z.x[i + 1] - x * x)).exp();
        (f1 + self.uniform() * (f0 - f1) < 1.0).then_some(x)
    }
}
