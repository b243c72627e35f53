//! Silo pipeline benchmark: assembly, sparse-LU factorisation, solve and convolution
//! at 256², 512² and 1024² cells (cell 0.5 d, L_s = 3 d, orifice 4 d).
//!
//! Run: `cargo bench -p sfr-core --bench silo` (add `-- 256 512` to pick sizes).
//! Prints the best of `REPEATS` runs of each stage, in seconds.

/// Large arrays on huge pages, as in the Python extension (`sfr_core::alloc`).
#[global_allocator]
static ALLOC: sfr_core::alloc::LargePages = sfr_core::alloc::LargePages;

use sfr_core::presets::{silo_system, SiloParams};
use sfr_core::spot::solve_lu;
use sfr_core::velocity::{convolve_masked, DiscreteKernel, Kernel};
use std::time::Instant;

const REPEATS: usize = 3;

fn best<T>(mut f: impl FnMut() -> T) -> (f64, T) {
    let mut best = f64::INFINITY;
    let mut out = None;
    for _ in 0..REPEATS {
        let t = Instant::now();
        let r = f();
        best = best.min(t.elapsed().as_secs_f64());
        out = Some(r);
    }
    (best, out.expect("REPEATS > 0"))
}

fn main() {
    let sizes: Vec<usize> = std::env::args().skip(1).filter_map(|a| a.parse().ok()).collect::<Vec<_>>();
    let sizes = if sizes.is_empty() { vec![256, 512, 1024] } else { sizes };
    println!("threads: {}", rayon::current_num_threads());
    println!(
        "{:>6} {:>10} {:>10} {:>10} {:>10} {:>12} {:>10}",
        "n", "cells", "assembly", "factor", "solve", "convolution", "residual"
    );
    for n in sizes {
        let h = 0.5;
        let p = SiloParams { width: n as f64 * h, height: n as f64 * h, cell: h, ..Default::default() };
        let (t_asm, sys) = best(|| silo_system(&p).expect("valid silo").4);
        let (_, solved) = best(|| solve_lu(&sys).expect("solvable"));
        let t_fac = solved.factor_seconds;
        let t_sol = solved.solve_seconds;
        let dom = p.domain().expect("valid silo");
        let (t_conv, _) = best(|| dom.convolve((&solved.x, &solved.x), p.kernel, p.spot_size).expect("convolution"));
        println!(
            "{:>6} {:>10} {:>10.4} {:>10.4} {:>10.4} {:>12.4} {:>10.1e}",
            n,
            n * n,
            t_asm,
            t_fac,
            t_sol,
            t_conv,
            solved.residual
        );
    }
    // one field through the FFT convolution, to compare with scipy.signal.fftconvolve
    let k = DiscreteKernel::new(Kernel::Disk, 3.0, 0.5).expect("kernel");
    let n = 512;
    let f: Vec<f64> = (0..n * n).map(|q| (q % 97) as f64).collect();
    let chi = vec![1.0; n * n];
    let (t, _) = best(|| convolve_masked(n, n, &[&f], &chi, &k).expect("conv"));
    println!("masked convolution of one 512² field (two FFT convolutions): {t:.4} s");
}
