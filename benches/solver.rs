//! Spot-equation solver at scale (issue: performance): multigrid-preconditioned
//! BiCGStab vs faer's sparse LU, 256² … 4096² cells, with bytes moved and GB/s next to
//! a memory-copy benchmark measured in the same run.
//!
//! Run: `cargo bench -p sfr-core --bench solver [-- 256 512 1024 2048 4096] [--lu]`;
//! `-- --transient [sizes] [--adi-only]` times transient steps (Peaceman–Rachford ADI and implicit
//! Euler by multigrid and LU) against one residual evaluation of the same operator, in a
//! 1-thread and a 2-thread pool; `-- --polar [ns ...]` times the multigrid on annuli of
//! `ns x 4 ns` cells (Couette drift, walls only: pinned) against the LU (up to 2^18 cells,
//! all with `--lu`).

/// Large arrays on huge pages, as in the Python extension (`sfr_core::alloc`).
#[global_allocator]
static ALLOC: sfr_core::alloc::LargePages = sfr_core::alloc::LargePages;

use sfr_core::presets::{silo_problem, SiloParams};
use sfr_core::spot::multigrid::Hierarchy;
use sfr_core::spot::transient::{TimeScheme, Transient};
use sfr_core::spot::{solve_lu, SolverChoice, SpotProblem};
use std::time::Instant;

fn copy_bandwidth() -> f64 {
    let n = 1 << 27; // 1 GB per array: larger than the last-level cache
    let a = vec![1.0f64; n];
    let mut b = vec![0.0f64; n];
    let mut best = f64::INFINITY;
    for _ in 0..5 {
        let t = Instant::now();
        b.copy_from_slice(&a);
        best = best.min(t.elapsed().as_secs_f64());
    }
    std::hint::black_box(&b);
    2.0 * 8.0 * n as f64 / best / 1e9
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let with_lu = args.iter().any(|a| a == "--lu");
    let mut sizes: Vec<usize> = args.iter().filter_map(|a| a.parse().ok()).collect();
    if sizes.is_empty() {
        sizes = vec![256, 512, 1024, 2048, 4096];
    }
    let bw = copy_bandwidth();
    println!("threads {}, memory copy {bw:.1} GB/s (read + write)", rayon::current_num_threads());
    if args.iter().any(|a| a == "--polar") {
        if args.iter().all(|a| a.parse::<usize>().is_err()) {
            sizes = vec![256, 512];
        }
        polar_table(&sizes, with_lu);
        return;
    }
    if args.iter().any(|a| a == "--transient") {
        // the transient table only (sizes as given, default 1024 and 2048)
        if args.iter().all(|a| a.parse::<usize>().is_err()) {
            sizes = vec![1024, 2048];
        }
        transient_table(&sizes, bw, args.iter().any(|a| a == "--adi-only"));
        return;
    }
    println!(
        "{:>6} {:>10} {:>7} {:>6} {:>9} {:>9} {:>9} {:>10} {:>8} {:>8}",
        "n", "cells", "levels", "cycles", "setup s", "solve s", "total s", "residual", "GB/s", "LU s"
    );
    let mut pts = Vec::new();
    for n in sizes {
        let p = SiloParams { width: n as f64 * 0.5, height: n as f64 * 0.5, cell: 0.5, ..Default::default() };
        let (g, _, d, bcs) = silo_problem(&p).expect("valid silo");
        let prob = SpotProblem {
            grid: &g,
            dx: &d.dx,
            dy: &d.dy,
            spot_size: p.spot_size,
            bcs: &bcs,
            scheme: p.scheme,
            mask: None,
        };
        let t0 = Instant::now();
        let mut h = Hierarchy::new(&prob).expect("multigrid applies");
        if let Ok(v) = std::env::var("SFR_MG_SWEEPS") {
            h.sweeps = v.parse().expect("SFR_MG_SWEEPS is a whole number");
        }
        let b = h.operator().rhs.clone();
        let mut x = vec![0.0; g.len()];
        let st = h.solve(&b, &mut x, 1e-10, 200).expect("converges");
        let total = t0.elapsed().as_secs_f64();
        // Bytes streamed per fine cell by one outer V-cycle iteration (model): each fused
        // red-black sweep reads 5 f32 coefficients (20 B) + b (8 B) and reads and writes
        // x (16 B): 44 B; 2 + 2 sweeps; the fused residual-restriction reads 20 + 16 B;
        // zeroing and prolongation 8 + 16 B; the coarse levels add 1/3. The outer update
        // x += z (24 B), the f64 residual (40 + 24 B) and its norm (8 B) follow.
        let vcycle = (2.0 * h.sweeps as f64 * 44.0 + 36.0 + 24.0) * 4.0 / 3.0;
        let per_iter = (vcycle + 24.0 + 64.0 + 8.0) * g.len() as f64;
        let gbs = per_iter * st.vcycles as f64 / st.solve_seconds / 1e9;
        let lu = if with_lu && g.len() <= 1 << 20 {
            let sys = prob.assemble().expect("assemble");
            let s = solve_lu(&sys).expect("lu");
            format!("{:.3}", s.factor_seconds + s.solve_seconds)
        } else {
            "-".into()
        };
        println!(
            "{:>6} {:>10} {:>7} {:>6} {:>9.3} {:>9.3} {:>9.3} {:>10.1e} {:>8.2} {:>8}",
            n,
            g.len(),
            st.levels,
            st.vcycles,
            st.setup_seconds,
            st.solve_seconds,
            total,
            st.residual,
            gbs,
            lu
        );
        println!(
            "        bytes moved per cell per V-cycle iteration (model): {:.0}; {:.0} ns per cell per iteration; copy bandwidth / achieved = {:.2}{}",
            per_iter / g.len() as f64,
            st.solve_seconds / st.vcycles.max(1) as f64 / g.len() as f64 * 1e9,
            bw / gbs,
            if st.krylov { " (BiCGStab took over)" } else { "" }
        );
        pts.push((g.len() as f64, total));
    }
    if pts.len() >= 2 {
        let n = pts.len() as f64;
        let (sx, sy) = pts.iter().fold((0.0, 0.0), |a, p| (a.0 + p.0.ln(), a.1 + p.1.ln()));
        let (mx, my) = (sx / n, sy / n);
        let num: f64 = pts.iter().map(|p| (p.0.ln() - mx) * (p.1.ln() - my)).sum();
        let den: f64 = pts.iter().map(|p| (p.0.ln() - mx).powi(2)).sum();
        println!("fitted exponent of total time vs cells: {:.3}", num / den);
    }
}

/// The multigrid on a full annulus `10 <= r <= 60` of `ns x 4 ns` cells (cell aspect
/// ratio 0.3-1.9), Couette drift, walls only (singular: pinned at the inner wall), against
/// the direct LU of the same operator.
fn polar_table(sizes: &[usize], with_lu: bool) {
    use sfr_core::polar::{mg, Bcs2d, Drift2d, Spot2d, TensorGrid};
    println!(
        "{:>5} {:>6} {:>9} {:>7} {:>5} {:>6} {:>7} {:>8} {:>8} {:>8} {:>8} {:>9}",
        "ns", "nt", "cells", "levels", "iter", "cycles", "factor", "setup s", "solve s", "MG s", "LU s", "MG vs LU"
    );
    for &ns in sizes {
        let nt = 4 * ns;
        let g = TensorGrid::annulus(10.0, 60.0, ns, nt).expect("valid annulus");
        let st = sfr_core::stress::exact::CouetteState::new(30.0, g.s_lo, 1.0).expect("Couette state");
        let mut ds = vec![0.0; g.len()];
        let mut dt = vec![0.0; g.len()];
        for i in 0..ns {
            let (a, b) =
                sfr_core::oned::couette_drift(&st.mat, st.at_radius(g.sc(i)).expect("radius").1).expect("drift");
            ds[i * nt..(i + 1) * nt].fill(a);
            dt[i * nt..(i + 1) * nt].fill(b);
        }
        let drift = Drift2d::cells(ds, dt);
        let bcs = Bcs2d::walls(&g);
        let spot = Spot2d { grid: &g, drift: &drift, spot_size: 3.0, bcs: &bcs };
        let t0 = Instant::now();
        let (rho, s, _) = mg::solve(&spot, Some(0)).expect("multigrid converges");
        let total = t0.elapsed().as_secs_f64();
        let factor = s.residual.powf(1.0 / s.iterations.max(1) as f64);
        let (lu_s, diff) = if with_lu || g.len() <= 1 << 18 {
            let t1 = Instant::now();
            let lu = spot.solve_with(0, SolverChoice::Direct).expect("direct solve");
            let secs = t1.elapsed().as_secs_f64();
            let m = lu.rho.iter().fold(0.0f64, |a, v| a.max(v.abs()));
            let d = rho.iter().zip(&lu.rho).fold(0.0f64, |a, (x, y)| a.max((x - y).abs())) / m;
            (format!("{secs:.3}"), format!("{d:.1e}"))
        } else {
            ("-".into(), "-".into())
        };
        println!(
            "{:>5} {:>6} {:>9} {:>7} {:>5} {:>6} {:>7.3} {:>8.3} {:>8.3} {:>8.3} {:>8} {:>9}{}",
            ns,
            nt,
            g.len(),
            s.levels,
            s.iterations,
            s.vcycles,
            factor,
            s.setup_seconds,
            s.solve_seconds,
            total,
            lu_s,
            diff,
            if s.krylov { " (BiCGStab)" } else { "" }
        );
    }
}

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(|a, b| a.total_cmp(b));
    v[v.len() / 2]
}

/// Transient steps of the silo filling from empty (`dt = 0.5 dt_s`) against one residual
/// evaluation `r = b - A x` of the same five-point operator (f64, the multigrid's), timed
/// alternately (medians), in 1- and 2-thread pools.
fn transient_table(sizes: &[usize], bw: f64, adi_only: bool) {
    println!(
        "transient steps of the filling silo, dt = 0.5 dt_s (medians; 'res' = one residual evaluation r = b - A x)"
    );
    println!(
        "{:>6} {:>8} {:>10} {:>8} {:>9} {:>11} {:>11} {:>9} {:>7} {:>8}",
        "n", "threads", "scheme", "setup s", "first s", "later s", "residual s", "step/res", "it", "GB/s"
    );
    for &n in sizes {
        let p = SiloParams { width: n as f64 * 0.5, height: n as f64 * 0.5, cell: 0.5, ..Default::default() };
        let (g, _, d, bcs) = silo_problem(&p).expect("valid silo");
        let prob = SpotProblem {
            grid: &g,
            dx: &d.dx,
            dy: &d.dy,
            spot_size: p.spot_size,
            bcs: &bcs,
            scheme: p.scheme,
            mask: None,
        };
        for threads in [1usize, 2] {
            let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().expect("thread pool");
            pool.install(|| {
                let a = prob.stencil().expect("stencil");
                let x = vec![1.0; g.len()];
                let mut r = vec![0.0; g.len()];
                let mut residual = || {
                    let t = Instant::now();
                    a.residual(&a.rhs, &x, &mut r);
                    t.elapsed().as_secs_f64()
                };
                let mut t_res_all = Vec::new();
                let cases: &[(TimeScheme, SolverChoice, &str)] = &[
                    (TimeScheme::PeacemanRachford, SolverChoice::Auto, "adi"),
                    (TimeScheme::ImplicitEuler, SolverChoice::Multigrid, "euler-mg"),
                    (TimeScheme::ImplicitEuler, SolverChoice::Direct, "euler-lu"),
                ];
                for &(scheme, solver, name) in cases {
                    if (name == "euler-lu" && n > 1024)
                        || (name == "euler-mg" && n > 2048)
                        || (name != "adi" && adi_only)
                    {
                        continue;
                    }
                    let t0 = Instant::now();
                    let mut tr = Transient::new(prob.clone(), 0.5, solver, scheme).expect("stepper");
                    let setup = t0.elapsed().as_secs_f64();
                    let t1 = Instant::now();
                    tr.step().expect("step");
                    let t_first = t1.elapsed().as_secs_f64();
                    // steps and residual evaluations alternate, so both see the same machine
                    let reps = if name == "adi" { 21 } else { 5 };
                    let (mut t_step, mut t_res) = (Vec::new(), Vec::new());
                    let mut iters = 0;
                    for _ in 0..reps {
                        t_res.push(residual());
                        let t = Instant::now();
                        iters += tr.step().expect("step").iterations;
                        t_step.push(t.elapsed().as_secs_f64());
                    }
                    t_res_all.extend_from_slice(&t_res);
                    let (per, res) = (median(&mut t_step), median(&mut t_res));
                    // bytes per cell per ADI step (model): the row sweep reads rho, s, n and
                    // 3 factor arrays and streams rho* out; the column sweep's forward pass
                    // reads rho*, w, e and 2 factor arrays and streams rho out, its backward
                    // pass reads rho and a factor array and writes rho: 7 + 6 + 3 = 16
                    // arrays of 8 B (the residual: 8 + 1 for the read for ownership)
                    let gbs = if name == "adi" { 16.0 * 8.0 * g.len() as f64 / per / 1e9 } else { f64::NAN };
                    println!(
                        "{:>6} {:>8} {:>10} {:>8.3} {:>9.4} {:>11.5} {:>11.5} {:>9.2} {:>7.1} {:>8.1}",
                        n,
                        threads,
                        name,
                        setup,
                        t_first,
                        per,
                        res,
                        per / res,
                        iters as f64 / reps as f64,
                        gbs
                    );
                }
                let t_res = median(&mut t_res_all);
                let res_gbs = (7.0 + 2.0) * 8.0 * g.len() as f64 / t_res / 1e9;
                println!("        residual evaluation: {res_gbs:.1} GB/s at 72 B/cell (copy {bw:.1} GB/s)");
            });
        }
    }
}
