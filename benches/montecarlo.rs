//! Monte Carlo Spot Model benchmark on the 100 x 100 d silo (cell 0.5 d, L_s = 3 d,
//! orifice 4 d, phi = 30°):
//!
//! 1. throughput: spot steps (and substeps) per second on 1 and 2 threads, with and
//!    without the influence-function velocity estimator;
//! 2. wall time to reach 1 % relative L2 agreement of the spot density with the
//!    continuum solver (N doubled until it is reached), and the velocity error there.
//!
//! 3. (`-- velocity`) the influence-function velocity against the convolved continuum
//!    u at 8 substeps, N = 40k and 160k.
//!
//! Run: `cargo bench -p sfr-core --bench montecarlo` (`-- quick` skips part 2).

use sfr_core::montecarlo::{relative_l2, run_ensemble, SpotDomain, WalkParams};
use sfr_core::presets::{solve_silo, SiloParams};
use std::time::Instant;

fn main() {
    let quick = std::env::args().any(|a| a == "quick");
    let p = SiloParams { width: 100.0, height: 100.0, cell: 0.5, ..Default::default() };
    let dom = SpotDomain::silo(&p).expect("valid silo");
    if std::env::args().any(|a| a == "velocity") {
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
    for kernel in [false, true] {
        for threads in [1usize, 2] {
            let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().expect("pool");
            let n = if kernel { 4000 } else { 20000 };
            let t = Instant::now();
            let r = pool.install(|| run_ensemble(&dom, n, &wp, kernel)).expect("run");
            let s = t.elapsed().as_secs_f64();
            println!(
                "threads {threads} kernel_velocity {kernel:5}: {n} walks, {:.3e} substeps in {s:.2} s = {:.3e} spot-steps/s ({:.3e} substeps/s)",
                r.substeps as f64,
                r.substeps as f64 / substeps as f64 / s,
                r.substeps as f64 / s
            );
        }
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
