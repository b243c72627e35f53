//! Monte Carlo Spot Model benchmark on the 100 x 100 d silo (cell 0.5 d, L_s = 3 d,
//! orifice 4 d, phi = 30°):
//!
//! 1. throughput on 1 and 2 threads, density only and with the influence-function
//!    velocity estimator (the kernel deposit):
//!    - *density-only substeps/s per thread*: substeps of the density-only run (`rho`
//!      and the face crossings of `u*`) per second of wall time, divided by the number of
//!      threads; and the same per second of CPU time of the process's threads (summed
//!      from `/proc/self/task/*/schedstat`), which does not depend on how much of the
//!      machine other processes take;
//!    - *kernel-deposit throughput in cells/s*: the cells touched by the kernel deposit
//!      (a cell is touched by a substep's segment when its centre lies within the
//!      kernel's reach of the segment and it receives a non-zero share,
//!      [`EnsembleResult::kernel_cells`]) per second of the kernel run, both per second
//!      of the whole run and per second of the run's extra time over the density-only
//!      walk of the same substeps (the deposit alone);
//!    - the load average (`/proc/loadavg`) before and after, and whether the 5e6
//!      substeps/s per thread target of issue 20 is met;
//! 2. wall time to reach 1 % relative L2 agreement of the spot density with the
//!    continuum solver (N doubled until it is reached), and the velocity error there.
//!
//! 3. (`-- velocity`) the influence-function velocity against the convolved continuum
//!    u at 8 substeps, N = 40k and 160k.
//!
//! 4. (`-- compare BIN [ROUNDS]`) before/after: `BIN quick` (a bench binary built from
//!    main) and this binary's `quick` run alternately `ROUNDS` times (default 5) in child
//!    processes; the medians of each line's substeps/s and their ratios are printed.
//!    `BIN` is this bench built at main's commit (`cargo bench -p sfr-core --bench
//!    montecarlo --no-run` there prints its path; copy it before building this one): only
//!    the lines `threads T kernel_velocity K: ... (X substeps/s)` are read, which every
//!    version prints.
//!
//! Run: `cargo bench -p sfr-core --bench montecarlo` (`-- quick` skips part 2).

/// Large arrays on huge pages, as in the Python extension (`sfr_core::alloc`).
#[global_allocator]
static ALLOC: sfr_core::alloc::LargePages = sfr_core::alloc::LargePages;

use sfr_core::montecarlo::{relative_l2, run_ensemble, EnsembleResult, SpotDomain, WalkParams};
use sfr_core::presets::{solve_silo, SiloParams};
use std::time::Instant;

/// The target: density-only substeps per second per thread.
const TARGET: f64 = 5e6;

/// CPU time (ns) of each live thread of this process, by thread id.
fn thread_cpu() -> std::collections::HashMap<String, u64> {
    let mut m = std::collections::HashMap::new();
    if let Ok(dir) = std::fs::read_dir("/proc/self/task") {
        for e in dir.flatten() {
            if let Ok(s) = std::fs::read_to_string(e.path().join("schedstat")) {
                if let Some(ns) = s.split_whitespace().next().and_then(|v| v.parse::<u64>().ok()) {
                    m.insert(e.file_name().to_string_lossy().into_owned(), ns);
                }
            }
        }
    }
    m
}

/// CPU seconds the threads alive at the end used since `start` (threads of an earlier,
/// dropped pool that exit meanwhile do not count).
fn cpu_since(start: &std::collections::HashMap<String, u64>) -> f64 {
    let end = thread_cpu();
    if end.is_empty() {
        return f64::NAN;
    }
    end.iter().map(|(k, v)| v - start.get(k).copied().unwrap_or(0)).sum::<u64>() as f64 * 1e-9
}

fn loadavg() -> String {
    std::fs::read_to_string("/proc/loadavg").map_or_else(|_| "unavailable".into(), |s| s.trim().to_string())
}

/// One timed run: result, wall seconds, CPU seconds.
fn timed(
    pool: &rayon::ThreadPool,
    dom: &SpotDomain,
    n: usize,
    wp: &WalkParams,
    kernel: bool,
) -> (EnsembleResult, f64, f64) {
    let (t, c) = (Instant::now(), thread_cpu());
    let r = pool.install(|| run_ensemble(dom, n, wp, kernel)).expect("run");
    (r, t.elapsed().as_secs_f64(), cpu_since(&c))
}

/// FNV-1a hash of a run's fields and counts: equal hashes = the same walks (a change
/// that keeps the random streams keeps it).
fn checksum(r: &EnsembleResult) -> u64 {
    let mut h = 0xcbf2_9ce4_8422_2325u64;
    let mut eat = |v: u64| {
        for b in v.to_le_bytes() {
            h = (h ^ b as u64).wrapping_mul(0x0100_0000_01b3);
        }
    };
    for f in [&r.rho, &r.faces.ux, &r.faces.uy, &r.u.0, &r.u.1] {
        f.iter().for_each(|v| eat(v.to_bits()));
    }
    eat(r.substeps);
    eat(r.absorbed);
    h
}

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(|a, b| a.total_cmp(b));
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

/// The `(label, substeps/s)` pairs of one `quick` run's throughput lines.
type Runs = Vec<(String, f64)>;

/// The throughput lines of a `quick` run's output.
fn parse_quick(out: &str) -> Runs {
    out.lines()
        .filter(|l| l.starts_with("threads "))
        .filter_map(|l| {
            let label = l.split(':').next()?.trim().to_string();
            let open = l.rfind('(')?;
            let v = l[open + 1..].split_whitespace().next()?.parse().ok()?;
            Some((label, v))
        })
        .collect()
}

fn compare(other: &str, rounds: usize) {
    let me = std::env::current_exe().expect("own path");
    let run = |bin: &std::path::Path| {
        let o = std::process::Command::new(bin).arg("quick").output().expect("run a bench binary");
        assert!(o.status.success(), "{} quick failed", bin.display());
        parse_quick(&String::from_utf8_lossy(&o.stdout))
    };
    println!("alternated runs: {rounds} x ({other} quick, this binary quick); load before: {}", loadavg());
    let (mut base, mut new): (Vec<Runs>, Vec<Runs>) = (Vec::new(), Vec::new());
    for _ in 0..rounds {
        base.push(run(std::path::Path::new(other)));
        new.push(run(&me));
    }
    println!("load after: {}", loadavg());
    let labels: Vec<String> = new[0].iter().map(|(l, _)| l.clone()).collect();
    let med = |runs: &[Runs], label: &str| {
        let mut v: Vec<f64> = runs.iter().filter_map(|r| r.iter().find(|(l, _)| l == label).map(|(_, v)| *v)).collect();
        if v.is_empty() {
            f64::NAN
        } else {
            median(&mut v)
        }
    };
    println!("{:<36} {:>14} {:>14} {:>7}", "run (substeps/s, wall, medians)", "main", "this", "ratio");
    for l in &labels {
        let (b, n) = (med(&base, l), med(&new, l));
        println!("{l:<36} {b:>14.3e} {n:>14.3e} {:>6.2}x", n / b);
    }
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    if let Some(i) = args.iter().position(|a| a == "compare") {
        let other = args.get(i + 1).expect("compare BIN [ROUNDS]: the main-built bench binary");
        let rounds = args.get(i + 2).and_then(|r| r.parse().ok()).unwrap_or(5);
        compare(other, rounds);
        return;
    }
    let quick = args.iter().any(|a| a == "quick");
    let p = SiloParams { width: 100.0, height: 100.0, cell: 0.5, ..Default::default() };
    let dom = SpotDomain::silo(&p).expect("valid silo");
    if args.iter().any(|a| a == "velocity") {
        let cont = solve_silo(&p).expect("continuum silo");
        for n in [40_000usize, 160_000] {
            let t = Instant::now();
            let r =
                run_ensemble(&dom, n, &WalkParams { seed: 3, substeps: 8, ..Default::default() }, true).expect("run");
            println!(
                "N {n}: relative L2 error u_y {:.5} u_x {:.5} rho {:.5} in {:.1} s",
                relative_l2(&r.u.1, &cont.flow.u.1, &[]).expect("same grid"),
                relative_l2(&r.u.0, &cont.flow.u.0, &[]).expect("same grid"),
                relative_l2(&r.rho, &cont.flow.rho, &[]).expect("same grid"),
                t.elapsed().as_secs_f64()
            );
        }
        return;
    }
    let substeps = 4;
    let wp = WalkParams { substeps, seed: 1, ..Default::default() };
    println!("silo 100 x 100 d, cell 0.5 d, L_s = 3 d, substeps = {substeps}");
    println!("load before: {}", loadavg());
    // density-only seconds per substep, per thread count (for the deposit-alone rate)
    let mut density_cpu_per_sub = [f64::NAN; 3];
    let mut per_thread = [(f64::NAN, f64::NAN); 3];
    for kernel in [false, true] {
        for threads in [1usize, 2] {
            let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().expect("pool");
            let n = if kernel { 4000 } else { 20000 };
            let (r, s, cpu) = timed(&pool, &dom, n, &wp, kernel);
            let subs = r.substeps as f64;
            println!(
                "threads {threads} kernel_velocity {kernel:5}: {n} walks, {subs:.3e} substeps in {s:.2} s = {:.3e} spot-steps/s ({:.3e} substeps/s)",
                subs / substeps as f64 / s,
                subs / s
            );
            println!("    checksum {:016x}", checksum(&r));
            let (wall_pt, cpu_pt) = (subs / s / threads as f64, subs / cpu);
            if kernel {
                let cells = r.kernel_cells as f64;
                let extra = cpu - subs * density_cpu_per_sub[threads];
                println!(
                    "    kernel deposit: {cells:.3e} cells touched ({:.1} per substep): {:.3e} cells/s wall \
                     ({:.3e} per thread), {:.3e} cells per CPU-s of the whole run, {:.3e} cells per CPU-s of \
                     the deposit alone (run minus the density-only walk)",
                    cells / subs,
                    cells / s,
                    cells / s / threads as f64,
                    cells / cpu,
                    cells / extra
                );
            } else {
                density_cpu_per_sub[threads] = cpu / subs;
                per_thread[threads] = (wall_pt, cpu_pt);
                println!(
                    "    density only: {wall_pt:.3e} substeps/s per thread (wall), {cpu_pt:.3e} substeps per CPU-s \
                     ({cpu:.2} CPU-s)"
                );
            }
        }
    }
    println!("load after: {}", loadavg());
    for threads in [1usize, 2] {
        let (w, c) = per_thread[threads];
        let verdict = |v: f64| if v >= TARGET { "met" } else { "NOT met" };
        println!(
            "target {TARGET:.0e} density-only substeps/s per thread, {threads} thread(s): wall {w:.3e} ({}), per \
             CPU-s {c:.3e} ({})",
            verdict(w),
            verdict(c)
        );
    }
    if quick {
        return;
    }
    let t = Instant::now();
    let cont = solve_silo(&p).expect("continuum");
    println!("continuum solve: {:.2} s", t.elapsed().as_secs_f64());
    let mut n = 25_000usize;
    let mut total = 0.0;
    loop {
        let t = Instant::now();
        let r = run_ensemble(&dom, n, &WalkParams { seed: n as u64, ..wp }, false).expect("run");
        let s = t.elapsed().as_secs_f64();
        total += s;
        let e = relative_l2(&r.rho, &cont.flow.rho, &[]).expect("l2");
        println!("N = {n:>8}: rho L2 error {e:.4}, run {s:.2} s, cumulative {total:.2} s");
        if e < 0.01 || n >= 3_200_000 {
            break;
        }
        n *= 2;
    }
    // particle velocity at the same N would be costly: measure u_y at substeps 8 on a
    // modest N and extrapolate with the measured N^-1/2 noise
    let n_u = 40_000;
    let t = Instant::now();
    let r = run_ensemble(&dom, n_u, &WalkParams { substeps: 8, seed: 7, ..wp }, true).expect("run");
    let s = t.elapsed().as_secs_f64();
    let eu = relative_l2(&r.u.1, &cont.flow.u.1, &[]).expect("l2");
    let er = relative_l2(&r.rho, &cont.flow.rho, &[]).expect("l2");
    println!("substeps 8, N = {n_u}, kernel velocity: u_y L2 error {eu:.4}, rho {er:.4}, {s:.2} s");
}
