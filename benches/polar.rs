//! The whole planar-polar Couette prediction (drift, multigrid setup and solve, `u*` and
//! frame, convolution) against the whole Cartesian silo prediction at a similar cell count,
//! alternated in one run (medians of the repetitions), per stage.
//!
//! Run: `cargo bench -p sfr-core --bench polar` (Couette2D at 256², 512², 1024² cells of
//! 0.1 d from `r_w = 20`, the silo at the same cell counts, and one configuration whose
//! kernel covers thousands of cells: `cell = 40/n`, `r_outer = 60`, `n x 2n`);
//! `-- 512 1024 [--reps 5] [--wide 1024]` chooses the sizes.
//! The issue 20 targets: the whole Couette2D at 1024² < 1 s, its ns per cell within 1.5x
//! of the silo's.

/// Large arrays on huge pages, as in the Python extension (`sfr_core::alloc`).
#[global_allocator]
static ALLOC: sfr_core::alloc::LargePages = sfr_core::alloc::LargePages;

use sfr_core::oned::Normalisation;
use sfr_core::polar::sfr::{couette_2d, Couette2dParams, FaceDrift, Frame2d, SolverChoice, Timings};
use sfr_core::presets::{solve_silo, SiloParams};
use sfr_core::velocity::Kernel;
use std::f64::consts::TAU;
use std::time::Instant;

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(|a, b| a.total_cmp(b));
    v[v.len() / 2]
}

/// Couette2D with `ns` radial cells of `cell` from `r_w = 20` to `r_outer` and `nt` columns.
fn couette(ns: usize, nt: usize, cell: f64) -> Couette2dParams {
    let r_outer = 20.0 + ns as f64 * cell;
    Couette2dParams {
        phi_deg: 30.0,
        spot_size: 3.0,
        r_w: 20.0,
        r_outer,
        cell,
        // `nt` columns exactly (the plan rounds 2 pi r_outer / cell_t up)
        cell_t: TAU * r_outer / (nt as f64 - 0.5),
        frame: Frame2d::TwoWalls { v_lo: 1.0, v_hi: 0.0 },
        convolution: Some((Kernel::Disk, Normalisation::UStar)),
        faces: FaceDrift::Exact,
        solver: SolverChoice::Multigrid,
    }
}

/// Stage seconds (drift, setup, solve, u*, convolution) and the whole wall-clock.
fn stages(t: &Timings, whole: f64) -> [f64; 6] {
    [t.stress + t.drift, t.assembly + t.factor, t.solve, t.velocity, t.convolution, whole]
}

fn run(label: &str, c: &Couette2dParams, silo_n: Option<usize>, reps: usize) {
    let (mut pol, mut car): (Vec<[f64; 6]>, Vec<[f64; 6]>) = (Vec::new(), Vec::new());
    let mut shape = (0, 0, 0, 0.0);
    for _ in 0..reps {
        let t0 = Instant::now();
        let s = couette_2d(c).expect("Couette2D");
        let whole = t0.elapsed().as_secs_f64();
        shape = (s.grid.ns, s.grid.nt, s.iterations, s.residual);
        pol.push(stages(&s.timings, whole));
        drop(s);
        if let Some(n) = silo_n {
            let p = SiloParams { width: n as f64 * 0.5, height: n as f64 * 0.5, cell: 0.5, ..Default::default() };
            let t0 = Instant::now();
            let s = solve_silo(&p).expect("silo");
            let whole = t0.elapsed().as_secs_f64();
            car.push(stages(&s.flow.timings, whole));
        }
    }
    let med = |v: &[[f64; 6]], k: usize| median(&mut v.iter().map(|r| r[k]).collect::<Vec<_>>());
    let (ns, nt, it, res) = shape;
    let cells = (ns * nt) as f64;
    let p: Vec<f64> = (0..6).map(|k| med(&pol, k)).collect();
    println!(
        "{label:<8} {:>5} x {:<5} {:>9} {:>7.3} {:>7.3} {:>7.3} {:>7.3} {:>7.3} {:>8.3} {:>8.0} {:>4} {:>8.1e}",
        ns,
        nt,
        ns * nt,
        p[0],
        p[1],
        p[2],
        p[3],
        p[4],
        p[5],
        p[5] / cells * 1e9,
        it,
        res
    );
    if let Some(n) = silo_n {
        let q: Vec<f64> = (0..6).map(|k| med(&car, k)).collect();
        let cc = (n * n) as f64;
        let (np, nc) = (p[5] / cells * 1e9, q[5] / cc * 1e9);
        println!(
            "{:<8} {:>5} x {:<5} {:>9} {:>7.3} {:>7.3} {:>7.3} {:>7.3} {:>7.3} {:>8.3} {:>8.0}",
            "silo",
            n,
            n,
            n * n,
            q[0],
            q[1],
            q[2],
            q[3],
            q[4],
            q[5],
            nc
        );
        println!(
            "         polar / silo per cell {:.2} (target <= 1.5: {}); polar whole {:.3} s{}",
            np / nc,
            if np / nc <= 1.5 { "met" } else { "missed" },
            p[5],
            if label == "couette" && ns * nt >= 1 << 20 {
                format!(" (target < 1 s at 1024²: {})", if p[5] < 1.0 { "met" } else { "missed" })
            } else {
                String::new()
            }
        );
    }
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let value = |flag: &str| args.iter().skip_while(|a| *a != flag).nth(1).and_then(|v| v.parse::<usize>().ok());
    let reps = value("--reps").unwrap_or(3);
    let wide = value("--wide").unwrap_or(512);
    // the sizes: numbers not following a flag
    let mut sizes: Vec<usize> = (0..args.len())
        .filter(|&k| k == 0 || !args[k - 1].starts_with("--"))
        .filter_map(|k| args[k].parse().ok())
        .collect();
    if sizes.is_empty() {
        sizes = vec![256, 512, 1024];
    }
    let load = std::fs::read_to_string("/proc/loadavg").unwrap_or_default();
    println!(
        "threads {}, load {}, medians of {reps} alternated runs; seconds per stage, whole = wall-clock of the call",
        rayon::current_num_threads(),
        load.split_whitespace().take(3).collect::<Vec<_>>().join(" ")
    );
    println!(
        "{:<8} {:>13} {:>9} {:>7} {:>7} {:>7} {:>7} {:>7} {:>8} {:>8} {:>4} {:>8}",
        "case", "ns x nt", "cells", "drift", "setup", "solve", "u*", "conv", "whole", "ns/cell", "it", "residual"
    );
    for &n in &sizes {
        run("couette", &couette(n, n, 0.1), Some(n), reps);
    }
    // kernel over thousands of cells: cell 40/n from r_w = 20 to 60, 2n columns
    run("wide", &couette(wide, 2 * wide, 40.0 / wide as f64), Some((2.0f64.sqrt() * wide as f64) as usize & !15), reps);
}
