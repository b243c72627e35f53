//! Timing of the method-of-characteristics solver at 1e4–1e6 nodes: time per node
//! should stay flat (linear cost). Run: `cargo bench -p sfr-core --bench characteristics`.

/// Large arrays on huge pages, as in the Python extension (`sfr_core::alloc`).
#[global_allocator]
static ALLOC: sfr_core::alloc::LargePages = sfr_core::alloc::LargePages;

use sfr_core::presets::stress_fields::{half_space, silo};
use sfr_core::stress::characteristics::Branch;
use std::time::Instant;

fn main() {
    println!("{:>28} {:>10} {:>12} {:>14}", "case", "nodes", "time (s)", "ns per node");
    for &n in &[141usize, 447, 1414] {
        let t = Instant::now();
        let sol = half_space(30.0, 10.0, 1.0, Branch::Active, 100.0, n).expect("half space");
        let dt = t.elapsed().as_secs_f64();
        let nodes = sol.mesh.len();
        println!("{:>28} {:>10} {:>12.4} {:>14.1}", format!("half-space, n = {n}"), nodes, dt, 1e9 * dt / nodes as f64);
    }
    for &(n, h) in &[(40usize, 25.0), (100, 100.0), (200, 250.0)] {
        let t = Instant::now();
        let sol = silo(30.0, 20.0, 10.0, h, 0.5, n, Branch::Active).expect("silo");
        let dt = t.elapsed().as_secs_f64();
        let nodes = sol.mesh.len();
        println!(
            "{:>28} {:>10} {:>12.4} {:>14.1}",
            format!("rough silo, n = {n}, H = {h}"),
            nodes,
            dt,
            1e9 * dt / nodes as f64
        );
    }
}
