//! Roofline of the whole silo prediction (issue 20): for each stage, the bytes it must
//! move per cell over its achieved bandwidth, against a parallel copy measured in the
//! same run, and the stage furthest from that bound.
//!
//! Run: `cargo bench -p sfr-core --bench roofline -- [n] [--reps 3] [--tol 1e-10]`
//! (n x n cells of 0.5 d, default 2048; `tol="discretisation"` unless `--tol` gives a
//! residual tolerance). The copy and the prediction alternate `--reps` times; the
//! minima are reported, with the load average of the machine.
//!
//! **Bytes per cell** are the compulsory traffic of each stage: every array it reads
//! streamed once, every array it writes once (write-allocate reads not counted; the
//! copy is counted the same way, 8 B read + 8 B written per value):
//! - stress: writes `p`, `psi` (2 x 8 B);
//! - drift: reads `p`, `psi`, writes the two drift components (4 x 8 B);
//! - setup (hierarchy): reads the drift (16 B), writes the fine `f64` operator and its
//!   right-hand side (6 x 8 B), and the coarse levels a third of that again plus their
//!   `f32` copies (5 x 8 B read + 5 x 4 B written): 64 + (64 + 60) / 3 = 105.3 B; with a
//!   residual tolerance the fine level's `f32` copy too (made when the solve starts,
//!   counted in the setup; also if full multigrid hands over to that solve, which this
//!   model leaves out): (16 + 48 + 60) x 4/3 = 165 B;
//! - solve: 64 B per work unit (one fine residual: 5 `f64` coefficient arrays, `x` and
//!   `b` read, `r` written) — an upper bound, since the coarse levels stream `f32`;
//! - u*: reads the density and the drift, writes the two face components and the two
//!   cell components of u* (7 x 8 B);
//! - convolution: reads the two components of u*, writes the two of u (4 x 8 B).
//!
//! The fraction of the copy's bandwidth each stage reaches shows which is furthest from
//! its memory bound; a stage far below it is bound by arithmetic or latency instead.

/// Large arrays on huge pages, as in the Python extension (`sfr_core::alloc`).
#[global_allocator]
static ALLOC: sfr_core::alloc::LargePages = sfr_core::alloc::LargePages;

use sfr_core::presets::{solve_silo, SiloParams};
use sfr_core::spot::Tolerance;
use std::time::Instant;

#[path = "args.rs"]
mod args;
use args::{flag, grid_size};

/// Seconds of one parallel copy of `src` into `dst` (chunks of 1 MiB values over the pool).
fn copy_seconds(src: &[f64], dst: &mut [f64]) -> f64 {
    use rayon::prelude::*;
    let t = Instant::now();
    dst.par_chunks_mut(1 << 17).zip(src.par_chunks(1 << 17)).for_each(|(d, s)| d.copy_from_slice(s));
    t.elapsed().as_secs_f64()
}

fn main() {
    let n = grid_size(2048);
    let reps: usize = flag("--reps").unwrap_or(3);
    let tol = match flag::<f64>("--tol") {
        Some(t) => Tolerance::Residual(t),
        None => Tolerance::Discretisation,
    };
    let p = SiloParams { width: n as f64 * 0.5, height: n as f64 * 0.5, cell: 0.5, tol, ..Default::default() };
    let cells = (n * n) as f64;
    // the copy: 4 arrays of the grid's size and at least 256 MB, larger than any cache
    let len = (4 * n * n).max(1 << 25);
    let src = vec![1.0f64; len];
    let mut dst = vec![0.0f64; len];
    let mut t_copy = f64::INFINITY;
    let mut best = [f64::INFINITY; 6];
    let mut wu = f64::NAN;
    let mut total = f64::INFINITY;
    for _ in 0..reps {
        t_copy = t_copy.min(copy_seconds(&src, &mut dst));
        let t0 = Instant::now();
        let s = solve_silo(&p).expect("silo");
        total = total.min(t0.elapsed().as_secs_f64());
        let t = s.flow.timings;
        wu = s.flow.work_units;
        for (b, v) in best.iter_mut().zip([t.stress, t.drift, t.factor, t.solve, t.velocity, t.convolution]) {
            *b = b.min(v);
        }
    }
    std::hint::black_box(&dst);
    let copy_bw = 2.0 * 8.0 * src.len() as f64 / t_copy / 1e9;
    let load = std::fs::read_to_string("/proc/loadavg").unwrap_or_default();
    println!(
        "{n} x {n} cells of 0.5 d, tol {tol:?}, {} threads, minima of {reps}; load average {}",
        rayon::current_num_threads(),
        load.split_whitespace().take(3).collect::<Vec<_>>().join(" ")
    );
    println!("parallel copy of {:.2} GB: {copy_bw:.2} GB/s (read + written)", 8.0 * src.len() as f64 / 1e9);
    let setup = match tol {
        Tolerance::Discretisation => 64.0 + 124.0 / 3.0,
        Tolerance::Residual(_) => 124.0 * 4.0 / 3.0,
    };
    let bytes = [16.0, 32.0, setup, 64.0 * wu, 56.0, 32.0];
    let names = ["stress", "drift", "setup", "solve", "u*", "convolution"];
    println!("{:>12} {:>9} {:>10} {:>9} {:>9} {:>10}", "stage", "time s", "ns/cell", "B/cell", "GB/s", "of copy");
    let mut worst = (f64::INFINITY, "");
    for ((name, t), b) in names.iter().zip(best).zip(bytes) {
        let bw = b * cells / t / 1e9;
        let frac = bw / copy_bw;
        if frac < worst.0 {
            worst = (frac, name);
        }
        println!("{name:>12} {t:>9.3} {:>10.1} {b:>9.0} {bw:>9.2} {:>9.1}%", 1e9 * t / cells, 100.0 * frac);
    }
    println!(
        "whole prediction {total:.3} s ({:.1} ns per cell), {wu:.1} work units; furthest from its bound: {} ({:.1} % of the copy's bandwidth)",
        1e9 * total / cells,
        worst.1,
        100.0 * worst.0
    );
}
