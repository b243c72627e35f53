//! Whole silo prediction (stress, drift, assembly, solve, u*, convolution of both
//! components) at one size per process, with the peak resident memory.
//!
//! Run: `cargo bench -p sfr-core --bench pipeline -- 4096` (n x n cells of 0.5 d;
//! `--tol discretisation` for the full-multigrid solve, else the residual 1e-10);
//! `-- 2048 --threads [--reps 3]` compares 1 and 2 threads on the solve and the
//! convolution (alternating, best of the repetitions). Without `--threads`, `--reps R`
//! runs the prediction R times in the process: the first takes fresh memory from the
//! kernel, the others reuse the allocator's kept blocks (`sfr_core::alloc`); on a VM
//! whose host reclaims freed guest memory, fresh memory costs a host fault per page.

/// Large arrays on huge pages, as in the Python extension (`sfr_core::alloc`).
#[global_allocator]
static ALLOC: sfr_core::alloc::LargePages = sfr_core::alloc::LargePages;

#[path = "args.rs"]
mod args;
use args::{flag, grid_size};

use sfr_core::presets::{solve_silo, SiloParams};
use sfr_core::spot::Tolerance;
use std::time::Instant;

fn peak_rss_bytes() -> Option<f64> {
    let s = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = s.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024.0)
}

fn main() {
    let n = grid_size(1024);
    let tol = if flag::<String>("--tol").as_deref() == Some("discretisation") {
        Tolerance::Discretisation
    } else {
        Tolerance::Residual(sfr_core::spot::ITERATIVE_TOL)
    };
    if std::env::args().any(|a| a == "--threads") {
        // the same prediction in a 1-thread and a 2-thread pool, alternately (so both see
        // the same machine), best of `--reps` (default 3) each
        let reps: usize = flag("--reps").unwrap_or(3);
        let p = SiloParams { width: n as f64 * 0.5, height: n as f64 * 0.5, cell: 0.5, tol, ..Default::default() };
        let pools: Vec<rayon::ThreadPool> = [1usize, 2]
            .iter()
            .map(|t| rayon::ThreadPoolBuilder::new().num_threads(*t).build().expect("thread pool"))
            .collect();
        let mut best = [(f64::INFINITY, f64::INFINITY, f64::INFINITY); 2];
        for _ in 0..reps {
            for (slot, pool) in pools.iter().enumerate() {
                let s = pool.install(|| solve_silo(&p)).expect("silo");
                let t = s.flow.timings;
                best[slot].0 = best[slot].0.min(t.factor + t.solve);
                best[slot].1 = best[slot].1.min(t.convolution);
                best[slot].2 =
                    best[slot].2.min(t.stress + t.drift + t.assembly + t.factor + t.solve + t.velocity + t.convolution);
            }
        }
        println!(
            "{n} x {n} cells: solve (setup + iterations) 1 thread {:.3} s, 2 threads {:.3} s, speed-up {:.2}",
            best[0].0,
            best[1].0,
            best[0].0 / best[1].0
        );
        println!(
            "{n} x {n} cells: convolution 1 thread {:.3} s, 2 threads {:.3} s, speed-up {:.2}",
            best[0].1,
            best[1].1,
            best[0].1 / best[1].1
        );
        println!(
            "{n} x {n} cells: whole prediction 1 thread {:.3} s, 2 threads {:.3} s, speed-up {:.2}",
            best[0].2,
            best[1].2,
            best[0].2 / best[1].2
        );
        return;
    }
    // `--reps R`: the prediction R times in this process; the first run takes fresh memory
    // from the kernel, the later ones reuse the allocator's kept blocks (sfr_core::alloc)
    let reps: usize = flag("--reps").unwrap_or(1);
    let p = SiloParams { width: n as f64 * 0.5, height: n as f64 * 0.5, cell: 0.5, tol, ..Default::default() };
    let cells = (n * n) as f64;
    let mut best = f64::INFINITY;
    for rep in 0..reps.max(1) {
        let t0 = Instant::now();
        let s = match solve_silo(&p) {
            Ok(s) => s,
            Err(e) => {
                eprintln!("silo failed: {e}");
                std::process::exit(1);
            }
        };
        let total = t0.elapsed().as_secs_f64();
        best = best.min(total);
        let t = s.flow.timings;
        let rss = peak_rss_bytes().unwrap_or(f64::NAN);
        if rep == 0 {
            println!(
                "threads {}, {n} x {n} = {} cells, tol {tol:?}, solver {} ({} iterations, {:.1} work units, residual {:.1e}); load average {}",
                rayon::current_num_threads(),
                n * n,
                s.flow.method,
                s.flow.iterations,
                s.flow.work_units,
                s.flow.residual,
                std::fs::read_to_string("/proc/loadavg").unwrap_or_default().split_whitespace().next().unwrap_or("?")
            );
        }
        let what = if rep == 0 { "run 1 (fresh memory)" } else { "memory reused" };
        println!(
            "{what}: stress {:.3} s, drift {:.3} s, assembly {:.3} s, setup {:.3} s, solve {:.3} s, u* {:.3} s, convolution {:.3} s; total {:.3} s",
            t.stress, t.drift, t.assembly, t.factor, t.solve, t.velocity, t.convolution, total
        );
        println!("peak resident memory {:.2} GB = {:.0} bytes per cell", rss / 1e9, rss / cells);
    }
    if reps > 1 {
        println!("minimum of {reps} runs: {best:.3} s");
    }
}
