//! The conservative depth march (`stress::marching`) of a rough silo, the field the
//! `RoughSilo(stress="march")` preset uses: `nx` columns marched to about `2 nx` rows (depth
//! steps), every row kept, with 1 and 2 threads. Prints the wall-clock and the CPU seconds
//! of the process (all threads; under load they differ), ns per cell (cell = one column of
//! one marched row), the growth exponents of both vs cells (the log-log slope from the
//! previous size; linear cost is 1), the bytes per cell the march stores against the memory
//! guard's estimate ([`sfr_core::memory::march_bytes`] of the march's plan) and the peak
//! resident set, a hash of every stored number (bit-identical pools and builds), and the
//! machine's load average.
//!
//! Run: `cargo bench -p sfr-core --bench marching` (512, 1024, 2048, 4096 columns);
//! `-- 512 1024 [--reps 3] [--threads 1,2]` chooses the sizes, the repetitions (medians,
//! the thread counts alternated within each repetition) and the pools.
//! The issue 20 target: a 4096-column rough silo marched to 8192 rows, linear growth.

/// Large arrays on huge pages, as in the Python extension (`sfr_core::alloc`).
#[global_allocator]
static ALLOC: sfr_core::alloc::LargePages = sfr_core::alloc::LargePages;

use sfr_core::memory::march_bytes;
use sfr_core::stress::marching::{march_bin_keeping, march_bin_plan, BinParams, Keep, MarchOptions, MarchSolution};
use std::time::Instant;

/// The rough silo of the preset's defaults (`phi = 30`, `phi_w = 20`, width 20 d).
fn silo(nx: usize, height: f64) -> BinParams {
    BinParams {
        phi_deg: 30.0,
        phi_w_deg: 20.0,
        width: 20.0,
        height,
        surcharge: 0.0,
        opts: MarchOptions { nx, ..Default::default() },
        frame: Default::default(),
        closure: Default::default(),
    }
}

/// The height at which the march of `nx` columns plans `rows` rows (the plan is linear
/// in the height: `rows = height / dzeta + 2`).
fn height_for(nx: usize, rows: usize) -> f64 {
    let h0 = 10.0;
    let plan = march_bin_plan(&silo(nx, h0), &Keep::All).expect("plan");
    h0 * (rows as f64 - 2.0) / (plan.rows as f64 - 2.0)
}

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(|a, b| a.total_cmp(b));
    v[v.len() / 2]
}

/// Peak resident set of the process so far (bytes), from `/proc/self/status`.
fn peak_rss() -> f64 {
    let s = std::fs::read_to_string("/proc/self/status").unwrap_or_default();
    s.lines()
        .find(|l| l.starts_with("VmHWM:"))
        .and_then(|l| l.split_whitespace().nth(1))
        .and_then(|k| k.parse::<f64>().ok())
        .map_or(f64::NAN, |k| k * 1024.0)
}

/// CPU seconds of the process so far (every thread, user + system), from `/proc/self/stat`
/// (clock ticks of 10 ms): under load it separates the work from the waiting.
fn cpu_seconds() -> f64 {
    let s = std::fs::read_to_string("/proc/self/stat").unwrap_or_default();
    // the fields after the command name (which ends with the last ')'): utime is the 12th
    let rest = s.rsplit_once(')').map_or("", |r| r.1);
    let f: Vec<&str> = rest.split_whitespace().collect();
    let tick = |k: usize| f.get(k).and_then(|x| x.parse::<f64>().ok()).unwrap_or(f64::NAN);
    (tick(11) + tick(12)) / 100.0
}

/// Bytes the solution holds per marched cell (`p`, `psi`, jump per cell; depth, balance
/// and wall stresses per row).
fn stored_bytes(s: &MarchSolution) -> f64 {
    let f = std::mem::size_of::<f64>() as f64;
    (s.p.len() + s.psi.len() + s.jump.len() + s.zeta.len() + 2 * s.row_balance.len() + 4 * s.wall.len()) as f64 * f
}

/// A hash of the bits of every stored number (rows, walls, balances, forces): equal
/// hashes across the pools (and across builds) mean bit-identical marches.
fn bits_hash(s: &MarchSolution) -> u64 {
    let f = &s.forces;
    let forces = [f.top, f.body_s, f.hoop, f.wall_left, f.wall_right, f.bottom];
    let all = s.p.iter().chain(&s.psi).chain(&s.jump).chain(&s.zeta);
    let all = all.chain(s.row_balance.iter().flatten()).chain(forces.iter().flatten());
    let walls = s.wall.iter().flat_map(|w| [w.sigma_n_left, w.tau_left, w.sigma_n_right, w.tau_right]);
    // FNV-1a over the 64-bit words
    all.copied().chain(walls).fold(0xcbf2_9ce4_8422_2325, |h: u64, x| (h ^ x.to_bits()).wrapping_mul(0x100_0000_01b3))
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).filter(|a| a != "--bench").collect();
    let value = |flag: &str| args.iter().position(|a| a == flag).and_then(|k| args.get(k + 1)).cloned();
    let reps: usize = value("--reps").and_then(|v| v.parse().ok()).unwrap_or(1).max(1);
    let threads: Vec<usize> =
        value("--threads").map(|v| v.split(',').filter_map(|t| t.parse().ok()).collect()).unwrap_or_else(|| vec![1, 2]);
    let mut sizes: Vec<usize> = (0..args.len())
        .filter(|&k| k == 0 || !args[k - 1].starts_with("--"))
        .filter_map(|k| args[k].parse().ok())
        .collect();
    if sizes.is_empty() {
        sizes = vec![512, 1024, 2048, 4096];
    }
    let pools: Vec<rayon::ThreadPool> =
        threads.iter().map(|&t| rayon::ThreadPoolBuilder::new().num_threads(t).build().expect("thread pool")).collect();
    let load = || {
        let l = std::fs::read_to_string("/proc/loadavg").unwrap_or_default();
        l.split_whitespace().take(3).collect::<Vec<_>>().join(" ")
    };
    println!("rough silo march (phi = 30, phi_w = 20, width 20 d, cfl 0.4, minmod), every row kept");
    println!("load before: {}; medians of {reps} run(s), thread counts alternated", load());
    println!(
        "{:>4} {:>6} {:>6} {:>10} {:>9} {:>8} {:>8} {:>7} {:>7} {:>7} {:>8} {:>8}",
        "thr",
        "cols",
        "rows",
        "cells",
        "time (s)",
        "cpu (s)",
        "ns/cell",
        "growth",
        "cpu gr",
        "B/cell",
        "est B/c",
        "peak B/c"
    );
    // (cells, wall-clock, CPU seconds) of the previous size, per pool
    let mut prev: Vec<Option<(f64, f64, f64)>> = vec![None; threads.len()];
    for &nx in &sizes {
        let prm = silo(nx, height_for(nx, 2 * nx));
        let plan = march_bin_plan(&prm, &Keep::All).expect("plan");
        let mut times = vec![Vec::new(); threads.len()];
        let mut cpus = vec![Vec::new(); threads.len()];
        let mut shape = (0, 0.0, 0.0);
        let mut hashes = Vec::new();
        for _ in 0..reps {
            for (k, pool) in pools.iter().enumerate() {
                let (t0, c0) = (Instant::now(), cpu_seconds());
                let sol = pool.install(|| march_bin_keeping(&prm, &Keep::All)).expect("march");
                times[k].push(t0.elapsed().as_secs_f64());
                cpus[k].push(cpu_seconds() - c0);
                shape = (sol.zeta.len() - 1, stored_bytes(&sol), peak_rss());
                hashes.push(bits_hash(&sol));
            }
        }
        let (rows, stored, peak) = shape;
        let cells = (nx * rows) as f64;
        let est = march_bytes(nx, plan.rows, 0);
        for (k, t) in times.iter_mut().enumerate() {
            let (dt, cpu) = (median(t), median(&mut cpus[k]));
            let slope = |a: f64, b: f64, c0: f64| format!("{:.3}", (b / a).ln() / (cells / c0).ln());
            let (growth, cpu_growth) =
                prev[k].map_or(("-".into(), "-".into()), |(c0, t0, u0)| (slope(t0, dt, c0), slope(u0, cpu, c0)));
            prev[k] = Some((cells, dt, cpu));
            println!(
                "{:>4} {:>6} {:>6} {:>10} {:>9.3} {:>8.2} {:>8.1} {:>7} {:>7} {:>7.1} {:>8.1} {:>8.1}",
                threads[k],
                nx,
                rows,
                nx * rows,
                dt,
                cpu,
                1e9 * dt / cells,
                growth,
                cpu_growth,
                stored / cells,
                est / cells,
                peak / cells
            );
        }
        hashes.dedup();
        let same = if hashes.len() == 1 { "identical for every pool" } else { "DIFFERENT across pools" };
        println!("  bits hash {:016x} ({same})", hashes[0]);
        if stored > est {
            println!("  warning: {nx} columns store {stored:.3e} B, above the guard's estimate {est:.3e} B");
        }
    }
    println!("load after: {}", load());
}
