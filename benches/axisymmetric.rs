//! The whole prediction (drift, assembly, solve, u*, convolution of both components) of a
//! cylindrical silo on an `nr x 2 nr` (r, z) grid next to the planar silo on `2 nr x nr`,
//! the same number of cells (issue 16: 1024 x 2048 (r, z) against 2048 x 1024 planar),
//! both run by the one pipeline
//! (`domain::solve_flow`) with the active state, a flux orifice and an absorbing top.
//! The runs alternate (planar, axisymmetric, planar, ...) so both see the same machine;
//! the best and the median of `--reps` (default 3) are printed with the ratio of the time
//! per cell.
//!
//! Run: `cargo bench -p sfr-core --bench axisymmetric -- 1024 [--reps 5]` (the radial
//! cell count `nr`; cells of 0.5 d, `L_s = 3 d`, orifice diameter 8 d).

/// Large arrays on huge pages, as in the Python extension (`sfr_core::alloc`).
#[global_allocator]
static ALLOC: sfr_core::alloc::LargePages = sfr_core::alloc::LargePages;

use sfr_core::domain::{solve_flow, Boundary, BoundaryKind, Domain, FlowParams, WallMotion};
use sfr_core::mesh::Grid;
use sfr_core::stress::{active_silo, MohrCoulomb};
use sfr_core::velocity::Kernel;

const CELL: f64 = 0.5;
const ORIFICE: f64 = 8.0;

fn named(name: &str, kind: BoundaryKind) -> Boundary {
    Boundary { name: name.into(), kind }
}

/// The silo: `nx x ny` cells, the orifice centred on `x = 0` (planar: `x` from `-W/2`;
/// axisymmetric: `r` from the axis, the orifice `r < ORIFICE/2`).
fn silo(nx: usize, ny: usize, axisymmetric: bool) -> Domain {
    let wall = || BoundaryKind::Wall(WallMotion::Fixed);
    let g = if axisymmetric {
        Grid::axisymmetric(nx, ny, CELL, 0.0, 0.0)
    } else {
        Grid::new(nx, ny, CELL, -0.5 * nx as f64 * CELL, 0.0)
    }
    .expect("grid");
    let left = if axisymmetric { "axis" } else { "left wall" };
    let mut d = Domain::rectangle(
        g,
        named(left, wall()),
        named("wall", wall()),
        named("floor", wall()),
        named("free surface", BoundaryKind::Absorbing),
    );
    d.boundaries.push(named("orifice", BoundaryKind::SourceFlux(1.0)));
    for i in 0..nx {
        if g.xc(i).abs() < 0.5 * ORIFICE {
            d.bottom[i] = 4;
        }
    }
    d
}

/// Seconds of the pipeline's stages (drift to convolution) and the solver used.
fn run(d: &Domain) -> (f64, String) {
    let mat = MohrCoulomb::from_degrees(30.0).expect("phi");
    let top = d.grid.ny as f64 * CELL;
    let st = active_silo(&d.grid, &mat, top).expect("stress");
    let fp = FlowParams { spot_size: 3.0, kernel: Some(Kernel::Disk), ..Default::default() };
    let f = solve_flow(d, &st, &fp, None).expect("flow");
    let t = f.timings;
    let total = t.drift + t.assembly + t.factor + t.solve + t.velocity + t.convolution;
    (
        total,
        format!(
            "{} ({} iterations, residual {:.1e}; solve {:.3} s, convolution {:.3} s)",
            f.method,
            f.iterations,
            f.residual,
            t.factor + t.solve,
            t.convolution
        ),
    )
}

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(|a, b| a.total_cmp(b));
    v[v.len() / 2]
}

fn main() {
    let nr: usize = std::env::args().skip(1).find_map(|a| a.parse().ok()).unwrap_or(256);
    let reps: usize = std::env::args().skip_while(|a| a != "--reps").nth(1).and_then(|v| v.parse().ok()).unwrap_or(3);
    let (nz, nx, ny) = (2 * nr, 2 * nr, nr);
    let planar = silo(nx, ny, false);
    let axi = silo(nr, nz, true);
    let (mut tp, mut ta) = (Vec::new(), Vec::new());
    for _ in 0..reps {
        let (a, da) = run(&planar);
        let (b, db) = run(&axi);
        println!("planar {nx} x {ny}: {a:.3} s, {da}; axisymmetric {nr} x {nz} (r, z): {b:.3} s, {db}");
        tp.push(a);
        ta.push(b);
    }
    let best = |v: &[f64]| v.iter().cloned().fold(f64::INFINITY, f64::min);
    let (bp, ba) = (best(&tp), best(&ta));
    let (mp, ma) = (median(&mut tp), median(&mut ta));
    println!(
        "{} cells each, {} threads: planar best {bp:.3} s median {mp:.3} s; axisymmetric best {ba:.3} s median {ma:.3} s; \
         time per cell axisymmetric/planar: best {:.2}, median {:.2}",
        nx * ny,
        rayon::current_num_threads(),
        ba / bp,
        ma / mp
    );
}
