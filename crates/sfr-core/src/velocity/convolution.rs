//! Convolution with the spot influence function (theory §5), by FFT.
//!
//! `u = w * u~` with `w` of unit integral: the uniform disk of diameter `L_s`
//! (default) or the Gaussian `(2/(pi L_s²)) exp(-2 r²/L_s²)`. Near boundaries the
//! caller builds an *extended* field (the grid padded by the kernel radius) holding
//! `u~`, and a weight `chi` that is 1 where material or a wall bath is and 0 in voids
//! (openings, above a free surface); the result is `w*(chi u~) / w*chi`, i.e. the
//! kernel is renormalised over the non-void part of its support.

use crate::error::{positive, Result, SfrError};
use rayon::prelude::*;
use realfft::num_complex::Complex;
use realfft::RealFftPlanner;
use rustfft::FftPlanner;

/// Shape of the spot influence function.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Kernel {
    /// Uniform disk of diameter `L_s`.
    #[default]
    Disk,
    /// `exp(-2 r²/L_s²)` (standard deviation `L_s/2` per axis), cut at `r = 2.5 L_s`.
    Gaussian,
}

/// Cut-off radius of the Gaussian kernel in units of `L_s`.
pub const GAUSSIAN_CUTOFF: f64 = 2.5;

/// Sub-samples per cell side used to integrate the disk's area over each cell.
const DISK_SUBSAMPLES: usize = 16;

/// A discrete kernel: `(2m+1)²` weights summing to 1, row-major, centre at `(m, m)`.
#[derive(Debug, Clone, PartialEq)]
pub struct DiscreteKernel {
    /// Half-width in cells.
    pub m: usize,
    /// Weights.
    pub w: Vec<f64>,
}

impl DiscreteKernel {
    /// Cell-averaged kernel for cells of size `h` (d).
    pub fn new(kind: Kernel, spot_size: f64, h: f64) -> Result<Self> {
        let m = kernel_half_width(kind, spot_size, h)?;
        let reach = kernel_reach(kind, spot_size);
        let n = 2 * m + 1;
        let mut w = vec![0.0; n * n];
        let s = DISK_SUBSAMPLES;
        for a in 0..n {
            for b in 0..n {
                let (cy, cx) = ((a as f64 - m as f64) * h, (b as f64 - m as f64) * h);
                let mut acc = 0.0;
                for p in 0..s {
                    for q in 0..s {
                        let y = cy + ((p as f64 + 0.5) / s as f64 - 0.5) * h;
                        let x = cx + ((q as f64 + 0.5) / s as f64 - 0.5) * h;
                        let r2 = x * x + y * y;
                        acc += match kind {
                            Kernel::Disk => f64::from(u8::from(r2 <= reach * reach)),
                            Kernel::Gaussian => {
                                if r2 <= reach * reach {
                                    (-2.0 * r2 / (spot_size * spot_size)).exp()
                                } else {
                                    0.0
                                }
                            }
                        };
                    }
                }
                w[a * n + b] = acc;
            }
        }
        let total: f64 = w.iter().sum();
        if !(total > 0.0) {
            return Err(SfrError::invalid("spot_size", spot_size, "large enough to cover a cell"));
        }
        w.iter_mut().for_each(|v| *v /= total);
        Ok(DiscreteKernel { m, w })
    }
}

/// Support radius of a kernel (d): `L_s/2` for the disk (ball), the cut
/// [`GAUSSIAN_CUTOFF`]` L_s` for the Gaussian.
fn kernel_reach(kind: Kernel, spot_size: f64) -> f64 {
    match kind {
        Kernel::Disk => 0.5 * spot_size,
        Kernel::Gaussian => GAUSSIAN_CUTOFF * spot_size,
    }
}

/// Half-width `m` in cells of a kernel on cells of size `h`: the smallest `m` whose
/// `(2m + 1)²` cells cover its support (the padding of an extended grid). The planar and
/// the axisymmetric ([`crate::velocity::AxiKernel`]) convolutions share it. Errors: a
/// spot size or cell that is not positive, more than 8192 cells across.
pub fn kernel_half_width(kind: Kernel, spot_size: f64, h: f64) -> Result<usize> {
    positive("spot_size", spot_size)?;
    positive("cell", h)?;
    let m = (kernel_reach(kind, spot_size) / h - 0.5).ceil().max(0.0);
    if !(m <= 4096.0) {
        return Err(SfrError::invalid("spot_size", spot_size, format!("at most 8192 cells across (cell = {h})")));
    }
    Ok(m as usize)
}

/// Smallest `n' >= n` whose prime factors are 2, 3, 5 and 7 (fast FFT lengths).
pub fn fast_len(n: usize) -> usize {
    let mut k = n.max(1);
    loop {
        let mut r = k;
        for p in [2, 3, 5, 7] {
            while r % p == 0 {
                r /= p;
            }
        }
        if r == 1 {
            return k;
        }
        k += 1;
    }
}

/// Kernels of at most this many taps are applied directly (one multiply-add per tap
/// and cell, vectorised along the rows): for the default disk (`L_s = 3 d`, `h = 0.5 d`:
/// 7 × 7 taps) that is several times faster than the FFT and, needing no transposes,
/// scales with the threads. Larger kernels (the Gaussian, fine grids) use the FFT.
pub const DIRECT_MAX_TAPS: usize = 225;

/// How a [`Convolver`] applies its kernel.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ConvMethod {
    /// [`DIRECT_MAX_TAPS`] decides.
    Auto,
    /// Tap by tap.
    Direct,
    /// By FFT.
    Fft,
}

/// Convolution of fields of shape `(ny, nx)` with one kernel, directly for small
/// kernels, else by FFT reusing the plans and the kernel spectrum across fields. Output
/// value at `(j, i)` is `sum_{a,b} w[a,b] f[j + a - m, i + b - m]`, with `f = 0` outside
/// the array.
pub struct Convolver {
    nx: usize,
    ny: usize,
    plan: Plan,
}

enum Plan {
    Direct(DiscreteKernel),
    Fft(Box<FftPlan>),
}

/// FFT plans and the kernel spectrum for one field shape.
struct FftPlan {
    nx: usize,
    fx: usize,
    fy: usize,
    nc: usize,
    /// Kernel spectrum, transposed: `nc * fy`.
    spectrum: Vec<Complex<f64>>,
    r2c: std::sync::Arc<dyn realfft::RealToComplex<f64>>,
    c2r: std::sync::Arc<dyn realfft::ComplexToReal<f64>>,
    fwd: std::sync::Arc<dyn rustfft::Fft<f64>>,
    inv: std::sync::Arc<dyn rustfft::Fft<f64>>,
}

impl Convolver {
    /// Plans the convolution of fields `(ny, nx)` with kernel `k` ([`ConvMethod::Auto`]).
    pub fn new(nx: usize, ny: usize, k: &DiscreteKernel) -> Result<Self> {
        Self::with_method(nx, ny, k, ConvMethod::Auto)
    }

    /// As [`Convolver::new`], with the method forced.
    pub fn with_method(nx: usize, ny: usize, k: &DiscreteKernel, method: ConvMethod) -> Result<Self> {
        if nx == 0 || ny == 0 {
            return Err(SfrError::Shape("empty field".into()));
        }
        let n = 2 * k.m + 1;
        if k.w.len() != n * n {
            return Err(SfrError::Shape(format!("kernel has {} weights, expected {}", k.w.len(), n * n)));
        }
        let taps = k.w.iter().filter(|w| **w != 0.0).count();
        if method == ConvMethod::Direct || (method == ConvMethod::Auto && taps <= DIRECT_MAX_TAPS) {
            return Ok(Convolver { nx, ny, plan: Plan::Direct(k.clone()) });
        }
        Ok(Convolver { nx, ny, plan: Plan::Fft(Box::new(FftPlan::new(nx, ny, k)?)) })
    }

    /// Convolves one `(ny, nx)` field.
    pub fn apply(&self, f: &[f64]) -> Result<Vec<f64>> {
        let (nx, ny) = (self.nx, self.ny);
        if f.len() != nx * ny {
            return Err(SfrError::Shape(format!("field has {} values, expected {}", f.len(), nx * ny)));
        }
        match &self.plan {
            Plan::Direct(k) => Ok(convolve_rows(nx, ny, f, k)),
            Plan::Fft(p) => p.apply(f, ny),
        }
    }

    /// `"direct"` or `"fft"`.
    pub fn method(&self) -> &'static str {
        match self.plan {
            Plan::Direct(_) => "direct",
            Plan::Fft(_) => "fft",
        }
    }
}

impl FftPlan {
    fn new(nx: usize, ny: usize, k: &DiscreteKernel) -> Result<Self> {
        let m = k.m;
        let fx = fast_len(nx + m);
        let fy = fast_len(ny + m);
        let nc = fx / 2 + 1;
        let mut rp = RealFftPlanner::<f64>::new();
        let r2c = rp.plan_fft_forward(fx);
        let c2r = rp.plan_fft_inverse(fx);
        let mut cp = FftPlanner::<f64>::new();
        let fwd = cp.plan_fft_forward(fy);
        let inv = cp.plan_fft_inverse(fy);
        let mut me = FftPlan { nx, fx, fy, nc, spectrum: Vec::new(), r2c, c2r, fwd, inv };
        // circularly centred kernel; the output at (j, i) is a correlation with w, which
        // equals the convolution for the symmetric kernels used here.
        let n = 2 * m + 1;
        let mut kk = vec![0.0; fx * fy];
        for a in 0..n {
            for b in 0..n {
                let jy = (a + fy - m) % fy;
                let ix = (b + fx - m) % fx;
                kk[jy * fx + ix] += k.w[(n - 1 - a) * n + (n - 1 - b)];
            }
        }
        me.spectrum = me.forward(&kk, fx)?;
        Ok(me)
    }

    /// 2D forward transform of a `fy x width` real array (rows shorter than `fx` are
    /// zero-padded); returns the transposed spectrum `nc * fy`.
    fn forward(&self, f: &[f64], width: usize) -> Result<Vec<Complex<f64>>> {
        let (fx, fy, nc) = (self.fx, self.fy, self.nc);
        let rows = f.len() / width;
        let mut spec = vec![Complex::new(0.0, 0.0); fy * nc];
        let err = std::sync::Mutex::new(None);
        spec.par_chunks_mut(nc).enumerate().for_each(|(j, out)| {
            if j < rows {
                let mut buf = vec![0.0; fx];
                buf[..width.min(fx)].copy_from_slice(&f[j * width..j * width + width.min(fx)]);
                if let Err(e) = self.r2c.process(&mut buf, out) {
                    *err.lock().unwrap_or_else(|p| p.into_inner()) = Some(e.to_string());
                }
            }
        });
        if let Some(e) = err.into_inner().unwrap_or_else(|p| p.into_inner()) {
            return Err(SfrError::Solver(format!("FFT: {e}")));
        }
        let mut t = transpose(&spec, fy, nc);
        t.par_chunks_mut(fy).for_each(|col| self.fwd.process(col));
        Ok(t)
    }

    fn apply(&self, f: &[f64], ny: usize) -> Result<Vec<f64>> {
        let (nx, fx, fy, nc) = (self.nx, self.fx, self.fy, self.nc);
        let mut t = self.forward(f, nx)?;
        t.par_chunks_mut(fy).zip(self.spectrum.par_chunks(fy)).for_each(|(col, k)| {
            col.iter_mut().zip(k).for_each(|(a, b)| *a *= b);
            self.inv.process(col);
        });
        let mut spec = transpose(&t, nc, fy);
        let scale = 1.0 / (fx as f64 * fy as f64);
        let mut out = vec![0.0; nx * ny];
        let err = std::sync::Mutex::new(None);
        out.par_chunks_mut(nx).zip(spec.par_chunks_mut(nc)).for_each(|(o, row)| {
            row[0].im = 0.0;
            if fx % 2 == 0 {
                row[nc - 1].im = 0.0;
            }
            let mut buf = vec![0.0; fx];
            if let Err(e) = self.c2r.process(row, &mut buf) {
                *err.lock().unwrap_or_else(|p| p.into_inner()) = Some(e.to_string());
            }
            o.iter_mut().zip(&buf[..nx]).for_each(|(a, b)| *a = b * scale);
        });
        if let Some(e) = err.into_inner().unwrap_or_else(|p| p.into_inner()) {
            return Err(SfrError::Solver(format!("FFT: {e}")));
        }
        Ok(out)
    }
}

/// The non-zero taps of `k` that reach output row `j`, columns `t0..t1` of an `(ny, nx)`
/// field: `(input row, weight, lo, hi, s0)` with `out[i] += w f[input row][s0 + i - lo]`
/// for `i` in `lo..hi` (the columns whose input `i + b - m` lies inside the field).
fn row_taps(
    k: &DiscreteKernel,
    j: usize,
    (nx, ny): (usize, usize),
    (t0, t1): (usize, usize),
) -> impl Iterator<Item = (usize, f64, usize, usize, usize)> + '_ {
    let (m, n) = (k.m, 2 * k.m + 1);
    (0..n).filter_map(move |a| (j + a).checked_sub(m).filter(|jj| *jj < ny).map(|jj| (a, jj))).flat_map(
        move |(a, jj)| {
            (0..n).filter_map(move |b| {
                let w = k.w[a * n + b];
                let lo = t0.max(m.saturating_sub(b));
                let hi = t1.min((nx + m).saturating_sub(b));
                (w != 0.0 && lo < hi).then(|| (jj, w, lo, hi, lo + b - m))
            })
        },
    )
}

/// Direct convolution, parallel over output rows: for each kernel tap, one multiply-add
/// over a run of a row (vectorised), in column tiles that stay in the first-level cache.
/// Each output value sums its taps in one fixed order, whatever the thread count.
fn convolve_rows(nx: usize, ny: usize, f: &[f64], k: &DiscreteKernel) -> Vec<f64> {
    const TILE: usize = 512;
    let mut out = vec![0.0; nx * ny];
    out.par_chunks_mut(nx).enumerate().for_each(|(j, orow)| {
        for t0 in (0..nx).step_by(TILE) {
            for (jj, w, lo, hi, s0) in row_taps(k, j, (nx, ny), (t0, (t0 + TILE).min(nx))) {
                let src = &f[jj * nx + s0..jj * nx + s0 + (hi - lo)];
                orow[lo..hi].iter_mut().zip(src).for_each(|(o, v)| *o += w * v);
            }
        }
    });
    out
}

fn transpose<T: Copy + Send + Sync + Default>(a: &[T], rows: usize, cols: usize) -> Vec<T> {
    let mut t = vec![T::default(); rows * cols];
    const B: usize = 32;
    t.par_chunks_mut(rows * B.min(cols.max(1))).enumerate().for_each(|(cb, chunk)| {
        let c0 = cb * B;
        let c1 = (c0 + B).min(cols);
        for r0 in (0..rows).step_by(B) {
            let r1 = (r0 + B).min(rows);
            for c in c0..c1 {
                for r in r0..r1 {
                    chunk[(c - c0) * rows + r] = a[r * cols + c];
                }
            }
        }
    });
    t
}

/// Masked convolution on an extended grid: returns `w*(chi f) / w*chi` for each field
/// (zero where `w*chi` vanishes). `chi` is 1 for material and wall baths, 0 for voids.
pub fn convolve_masked(
    nx: usize,
    ny: usize,
    fields: &[&[f64]],
    chi: &[f64],
    k: &DiscreteKernel,
) -> Result<Vec<Vec<f64>>> {
    convolve_masked_window(nx, ny, fields, chi, k, Window { i0: 0, j0: 0, nx, ny })
}

/// A rectangle of cells `i0..i0 + nx` × `j0..j0 + ny` of a larger array.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Window {
    /// First column.
    pub i0: usize,
    /// First row.
    pub j0: usize,
    /// Columns.
    pub nx: usize,
    /// Rows.
    pub ny: usize,
}

/// [`convolve_masked`] returning only the values in `win` (each output `win.nx * win.ny`,
/// row-major): callers convolving an extended grid get the original grid back directly.
pub fn convolve_masked_window(
    nx: usize,
    ny: usize,
    fields: &[&[f64]],
    chi: &[f64],
    k: &DiscreteKernel,
    win: Window,
) -> Result<Vec<Vec<f64>>> {
    if chi.len() != nx * ny {
        return Err(SfrError::Shape(format!("chi has {} values, expected {}", chi.len(), nx * ny)));
    }
    if win.nx == 0 || win.ny == 0 || win.i0 + win.nx > nx || win.j0 + win.ny > ny {
        return Err(SfrError::Shape(format!("window {win:?} is not inside the {nx} x {ny} array")));
    }
    crate::error::all_finite("chi", chi)?;
    for f in fields {
        if f.len() != nx * ny {
            return Err(SfrError::Shape(format!("field has {} values, expected {}", f.len(), nx * ny)));
        }
        crate::error::all_finite("field", f)?;
    }
    let conv = Convolver::new(nx, ny, k)?;
    if let Plan::Direct(k) = &conv.plan {
        return Ok(masked_rows(nx, ny, fields, chi, k, win));
    }
    let norm = conv.apply(chi)?;
    let mut out = Vec::with_capacity(fields.len());
    for f in fields {
        let g: Vec<f64> = f.par_iter().zip(chi.par_iter()).map(|(a, c)| a * c).collect();
        let r = conv.apply(&g)?;
        let mut o = vec![0.0; win.nx * win.ny];
        o.par_chunks_mut(win.nx).enumerate().for_each(|(jw, row)| {
            let q = (win.j0 + jw) * nx + win.i0;
            for (i, v) in row.iter_mut().enumerate() {
                let n = norm[q + i];
                *v = if n > 1e-9 { r[q + i] / n } else { 0.0 };
            }
        });
        out.push(o);
    }
    Ok(out)
}

/// The direct form of [`convolve_masked`] in one pass: per output row, the taps
/// accumulate `w * chi` and `w * chi * f` for every field together, then the ratio is
/// taken; no intermediate arrays. Fixed summation order (thread-count independent).
fn masked_rows(nx: usize, ny: usize, fields: &[&[f64]], chi: &[f64], k: &DiscreteKernel, win: Window) -> Vec<Vec<f64>> {
    let nf = fields.len();
    let mut outs: Vec<Vec<f64>> = (0..nf).map(|_| vec![0.0; win.nx * win.ny]).collect();
    let mut rows: Vec<Vec<&mut [f64]>> = (0..win.ny).map(|_| Vec::with_capacity(nf)).collect();
    for o in outs.iter_mut() {
        for (j, r) in o.chunks_mut(win.nx).enumerate() {
            rows[j].push(r);
        }
    }
    #[cfg(target_arch = "x86_64")]
    let avx2 = std::arch::is_x86_feature_detected!("avx2");
    rows.into_par_iter().enumerate().for_each(|(jw, mut out)| {
        let row = MaskedRow { nx, ny, fields, chi, k, win };
        #[cfg(target_arch = "x86_64")]
        if avx2 {
            // SAFETY: the CPU has AVX2 (checked above)
            unsafe { row.run_avx2(jw, &mut out) };
            return;
        }
        row.run(jw, &mut out);
    });
    outs
}

/// One output row of [`masked_rows`].
struct MaskedRow<'a> {
    nx: usize,
    ny: usize,
    fields: &'a [&'a [f64]],
    chi: &'a [f64],
    k: &'a DiscreteKernel,
    win: Window,
}

impl MaskedRow<'_> {
    /// [`Self::run`] compiled for AVX2 (the same operations in the same order: the same
    /// result bit for bit; no fused multiply-add), twice the vector width of the
    /// baseline target.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn run_avx2(&self, jw: usize, out: &mut [&mut [f64]]) {
        self.run(jw, out);
    }

    /// Row `jw` of the window: per column tile, the taps accumulate `w * chi` and
    /// `w * chi * f` for every field, then the ratio is taken.
    #[inline(always)]
    fn run(&self, jw: usize, out: &mut [&mut [f64]]) {
        const TILE: usize = 512;
        let (nx, ny, win) = (self.nx, self.ny, self.win);
        let j = win.j0 + jw;
        let (c0, c1) = (win.i0, win.i0 + win.nx);
        let mut den = [0.0; TILE];
        let mut acc = vec![[0.0; TILE]; self.fields.len()];
        for t0 in (c0..c1).step_by(TILE) {
            let t1 = (t0 + TILE).min(c1);
            let w_t = t1 - t0;
            den[..w_t].fill(0.0);
            acc.iter_mut().for_each(|a| a[..w_t].fill(0.0));
            for (jj, w, lo, hi, s0) in row_taps(self.k, j, (nx, ny), (t0, t1)) {
                let src = jj * nx + s0..jj * nx + s0 + (hi - lo);
                let c = &self.chi[src.clone()];
                den[lo - t0..hi - t0].iter_mut().zip(c).for_each(|(d, cv)| *d += w * cv);
                for (acc_f, f) in acc.iter_mut().zip(self.fields) {
                    let fv = &f[src.clone()];
                    acc_f[lo - t0..hi - t0]
                        .iter_mut()
                        .zip(c.iter().zip(fv))
                        .for_each(|(s, (cv, v))| *s += w * (cv * v));
                }
            }
            for (o, acc_f) in out.iter_mut().zip(&acc) {
                for i in 0..w_t {
                    o[t0 - c0 + i] = if den[i] > 1e-9 { acc_f[i] / den[i] } else { 0.0 };
                }
            }
        }
    }
}

/// Direct (O(N m²)) convolution, for tests and tiny kernels.
pub fn convolve_direct(nx: usize, ny: usize, f: &[f64], k: &DiscreteKernel) -> Vec<f64> {
    let m = k.m as isize;
    let n = 2 * k.m + 1;
    let mut out = vec![0.0; nx * ny];
    for j in 0..ny as isize {
        for i in 0..nx as isize {
            let mut acc = 0.0;
            for a in -m..=m {
                for b in -m..=m {
                    let (jj, ii) = (j + a, i + b);
                    if jj >= 0 && ii >= 0 && jj < ny as isize && ii < nx as isize {
                        acc += k.w[((a + m) as usize) * n + (b + m) as usize] * f[jj as usize * nx + ii as usize];
                    }
                }
            }
            out[j as usize * nx + i as usize] = acc;
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fft_matches_direct() {
        for kind in [Kernel::Disk, Kernel::Gaussian] {
            let k = DiscreteKernel::new(kind, 3.0, 0.5).unwrap();
            assert!((k.w.iter().sum::<f64>() - 1.0).abs() < 1e-14);
            let (nx, ny) = (37, 23);
            let f: Vec<f64> = (0..nx * ny).map(|q| ((q * 7919) % 101) as f64 / 101.0 - 0.3).collect();
            let a = Convolver::new(nx, ny, &k).unwrap().apply(&f).unwrap();
            let b = convolve_direct(nx, ny, &f, &k);
            for (x, y) in a.iter().zip(&b) {
                assert!((x - y).abs() < 1e-12, "{x} {y}");
            }
        }
    }

    #[test]
    fn direct_and_fft_agree_and_direct_is_chosen_for_small_kernels() {
        for (kind, ls, h) in [
            (Kernel::Disk, 3.0, 0.5),
            (Kernel::Disk, 3.0, 0.25),
            (Kernel::Gaussian, 3.0, 0.5),
            (Kernel::Disk, 1.0, 0.5),
        ] {
            let k = DiscreteKernel::new(kind, ls, h).unwrap();
            for (nx, ny) in [(37, 23), (5, 9), (1, 4)] {
                let f: Vec<f64> = (0..nx * ny).map(|q| ((q * 7919) % 101) as f64 / 101.0 - 0.3).collect();
                let d = Convolver::with_method(nx, ny, &k, ConvMethod::Direct).unwrap();
                let ff = Convolver::with_method(nx, ny, &k, ConvMethod::Fft).unwrap();
                assert_eq!((d.method(), ff.method()), ("direct", "fft"));
                let (a, b) = (d.apply(&f).unwrap(), ff.apply(&f).unwrap());
                let r = convolve_direct(nx, ny, &f, &k);
                for q in 0..nx * ny {
                    assert!(
                        (a[q] - r[q]).abs() < 1e-14 && (b[q] - r[q]).abs() < 1e-12,
                        "{kind:?} {nx}x{ny}: {} {} {}",
                        a[q],
                        b[q],
                        r[q]
                    );
                }
            }
        }
        let disk = DiscreteKernel::new(Kernel::Disk, 3.0, 0.5).unwrap();
        assert_eq!(Convolver::new(64, 64, &disk).unwrap().method(), "direct");
        let gauss = DiscreteKernel::new(Kernel::Gaussian, 3.0, 0.5).unwrap();
        assert_eq!(Convolver::new(64, 64, &gauss).unwrap().method(), "fft");
    }

    #[test]
    fn direct_is_bitwise_equal_for_any_thread_count() {
        let k = DiscreteKernel::new(Kernel::Disk, 3.0, 0.5).unwrap();
        let (nx, ny) = (1200, 40);
        let f: Vec<f64> = (0..nx * ny).map(|q| ((q * 7919) % 101) as f64 / 101.0 - 0.3).collect();
        let run = |t: usize| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(t)
                .build()
                .unwrap()
                .install(|| Convolver::new(nx, ny, &k).unwrap().apply(&f).unwrap())
        };
        assert_eq!(run(1), run(2));
    }

    #[test]
    fn disk_variance() {
        // The marginal variance of a uniform disk of radius a is a²/4.
        let ls = 4.0;
        let h = 0.05;
        let k = DiscreteKernel::new(Kernel::Disk, ls, h).unwrap();
        let n = 2 * k.m + 1;
        let mut var = 0.0;
        for a in 0..n {
            for b in 0..n {
                let x = (b as f64 - k.m as f64) * h;
                var += k.w[a * n + b] * x * x;
            }
        }
        let exact = (ls / 2.0f64).powi(2) / 4.0 + h * h / 12.0;
        assert!((var - exact).abs() / exact < 2e-3, "{var} {exact}");
    }

    #[test]
    fn masked_direct_pass_equals_the_fft_route() {
        let k = DiscreteKernel::new(Kernel::Disk, 3.0, 0.5).unwrap();
        let (nx, ny) = (41, 27);
        let fx: Vec<f64> = (0..nx * ny).map(|q| ((q * 7919) % 101) as f64 / 101.0 - 0.3).collect();
        let fy: Vec<f64> = (0..nx * ny).map(|q| ((q * 104729) % 97) as f64 / 97.0).collect();
        let chi: Vec<f64> = (0..nx * ny).map(|q| if (q % nx) < 30 && q / nx > 3 { 1.0 } else { 0.0 }).collect();
        let direct = convolve_masked(nx, ny, &[&fx, &fy], &chi, &k).unwrap();
        // the FFT route, by hand
        let c = Convolver::with_method(nx, ny, &k, ConvMethod::Fft).unwrap();
        let norm = c.apply(&chi).unwrap();
        for (f, d) in [&fx, &fy].iter().zip(&direct) {
            let g: Vec<f64> = f.iter().zip(&chi).map(|(a, b)| a * b).collect();
            let r = c.apply(&g).unwrap();
            for q in 0..nx * ny {
                let want = if norm[q] > 1e-9 { r[q] / norm[q] } else { 0.0 };
                assert!((d[q] - want).abs() < 1e-12, "{q}: {} vs {want}", d[q]);
            }
        }
    }

    #[test]
    fn a_window_is_the_same_part_of_the_whole() {
        let (nx, ny) = (41, 27);
        let fx: Vec<f64> = (0..nx * ny).map(|q| ((q * 7919) % 101) as f64 / 101.0 - 0.3).collect();
        let chi: Vec<f64> = (0..nx * ny).map(|q| if (q % nx) < 30 && q / nx > 3 { 1.0 } else { 0.0 }).collect();
        let win = Window { i0: 3, j0: 5, nx: 30, ny: 17 };
        for kind in [Kernel::Disk, Kernel::Gaussian] {
            let k = DiscreteKernel::new(kind, 3.0, 0.5).unwrap();
            let whole = convolve_masked(nx, ny, &[&fx], &chi, &k).unwrap();
            let part = convolve_masked_window(nx, ny, &[&fx], &chi, &k, win).unwrap();
            for jw in 0..win.ny {
                for iw in 0..win.nx {
                    assert_eq!(part[0][jw * win.nx + iw], whole[0][(jw + win.j0) * nx + iw + win.i0]);
                }
            }
        }
        assert!(convolve_masked_window(
            nx,
            ny,
            &[&fx],
            &chi,
            &DiscreteKernel::new(Kernel::Disk, 3.0, 0.5).unwrap(),
            Window { i0: 20, j0: 0, nx: 30, ny: 5 }
        )
        .is_err());
    }

    #[test]
    fn masked_keeps_constants() {
        let k = DiscreteKernel::new(Kernel::Disk, 3.0, 0.5).unwrap();
        let (nx, ny) = (20, 15);
        let f = vec![2.5; nx * ny];
        let mut chi = vec![1.0; nx * ny];
        for c in chi.iter_mut().take(3 * nx) {
            *c = 0.0;
        }
        let r = convolve_masked(nx, ny, &[&f], &chi, &k).unwrap();
        for j in 3..ny {
            for i in 0..nx {
                // zero padding outside the array lowers the interior-free edge only
                if i >= k.m && i + k.m < nx && j + k.m < ny {
                    assert!((r[0][j * nx + i] - 2.5).abs() < 1e-12);
                }
            }
        }
    }
}
