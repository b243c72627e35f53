//! Ensembles of independent walks: influence-function deposits, fixed-point totals
//! (bitwise reproducible for any thread count), the transient and stationary runs, and
//! the relative L2 comparison with the continuum.

use super::rng::Rng;
use super::spot_domain::SpotDomain;
use super::walker::{floor, CellMap, Move, Segment, Stepper, WalkParams};
use super::{InfluenceRule, BATCH, FIXED};
use crate::error::{Result, SfrError};
use crate::mesh::Grid;
use crate::velocity::FaceVelocity;
use crate::velocity::{Kernel, GAUSSIAN_CUTOFF};
use rayon::prelude::*;
use std::sync::Mutex;

/// The influence function of a domain: whether it is the Gaussian, its reach (the disk's
/// radius, the Gaussian's cut-off) and its amplitude `w(0)`.
pub(super) fn kernel_shape(dom: &SpotDomain) -> (bool, f64, f64) {
    let ls = dom.spot_size;
    match dom.kernel {
        Kernel::Gaussian => (true, GAUSSIAN_CUTOFF * ls, 2.0 / (std::f64::consts::PI * ls * ls)),
        Kernel::Disk => (false, 0.5 * ls, 4.0 / (std::f64::consts::PI * ls * ls)),
    }
}

/// The cell-centre index ranges `(i_lo, i_hi, j_lo, j_hi)` within `reach` of the box
/// `[x0, x1] x [y0, y1]`, or `None` if no centre is.
fn centres_within(
    g: &Grid,
    (x0, x1): (f64, f64),
    (y0, y1): (f64, f64),
    reach: f64,
) -> Option<(usize, usize, usize, usize)> {
    let col = |x: f64| (x - g.x0) / g.h - 0.5;
    let row = |y: f64| (y - g.y0) / g.h - 0.5;
    let j_lo = row(y0 - reach).ceil().max(0.0);
    let j_hi = row(y1 + reach).floor().min((g.ny - 1) as f64);
    let i_lo = col(x0 - reach).ceil().max(0.0);
    let i_hi = col(x1 + reach).floor().min((g.nx - 1) as f64);
    if j_hi < j_lo || i_hi < i_lo {
        return None;
    }
    Some((i_lo as usize, i_hi as usize, j_lo as usize, j_hi as usize))
}

/// Influence-function deposit of one straight segment into `(ux, uy)` at cell centres,
/// un-normalised: `ΔX ∫_0^1 w(r_c - a - t ΔX) dt`, the centred (Stratonovich) rule
/// applied exactly along the segment (disk: the chord length inside the disk around
/// `r_c`; Gaussian: 5-point Gauss–Legendre along the segment). Summed over a walk it
/// telescopes: its divergence in `r_c` is `w(r_c - start) - w(r_c - end)` exactly.
/// Returns the number of cells that received a deposit.
fn deposit_kernel(dom: &SpotDomain, s: &Segment, ux: &mut [f64], uy: &mut [f64]) -> u64 {
    let g = &dom.grid;
    let (ddx, ddy) = (s.b.0 - s.a.0, s.b.1 - s.a.1);
    let len2 = ddx * ddx + ddy * ddy;
    if len2 == 0.0 {
        return 0;
    }
    let ls = dom.spot_size;
    let (gauss, reach, amp) = kernel_shape(dom);
    let Some((i_lo, i_hi, j_lo, j_hi)) =
        centres_within(g, (s.a.0.min(s.b.0), s.a.0.max(s.b.0)), (s.a.1.min(s.b.1), s.a.1.max(s.b.1)), reach)
    else {
        return 0;
    };
    const GL_X: [f64; 5] =
        [0.046_910_077_030_668, 0.230_765_344_947_158, 0.5, 0.769_234_655_052_842, 0.953_089_922_969_332];
    const GL_W: [f64; 5] = [
        0.118_463_442_528_095,
        0.239_314_335_249_683,
        0.284_444_444_444_444,
        0.239_314_335_249_683,
        0.118_463_442_528_095,
    ];
    let r2 = reach * reach;
    let mut touched = 0;
    for j in j_lo..=j_hi {
        let py = s.a.1 - g.yc(j);
        let base = j * g.nx;
        for i in i_lo..=i_hi {
            let px = s.a.0 - g.xc(i);
            // |p + t Δ|² = len2 t² + 2 b t + c
            let b = px * ddx + py * ddy;
            let c = px * px + py * py;
            let frac = if gauss {
                let k = 2.0 / (ls * ls);
                let mut acc = 0.0;
                for q in 0..5 {
                    let t = GL_X[q];
                    let d2 = len2 * t * t + 2.0 * b * t + c;
                    if d2 <= r2 {
                        acc += GL_W[q] * (-k * d2).exp();
                    }
                }
                acc
            } else {
                let disc = b * b - len2 * (c - r2);
                if disc <= 0.0 {
                    continue;
                }
                let sq = disc.sqrt();
                let t1 = ((-b - sq) / len2).max(0.0);
                let t2 = ((-b + sq) / len2).min(1.0);
                if t2 <= t1 {
                    continue;
                }
                t2 - t1
            };
            ux[base + i] += amp * frac * ddx;
            uy[base + i] += amp * frac * ddy;
            touched += u64::from(frac != 0.0);
        }
    }
    touched
}

/// Influence-function deposit of one segment under a point rule (Itô: at its start,
/// reverse Itô: at its end, [`InfluenceRule::point`]): `w(r_c - P) ΔX` into `(ux, uy)`
/// at the cell centres within the kernel's reach of `P`, un-normalised. Returns the
/// number of cells that received a deposit.
fn deposit_point(dom: &SpotDomain, s: &Segment, rule: InfluenceRule, ux: &mut [f64], uy: &mut [f64]) -> u64 {
    let g = &dom.grid;
    let (ddx, ddy) = (s.b.0 - s.a.0, s.b.1 - s.a.1);
    if ddx == 0.0 && ddy == 0.0 {
        return 0;
    }
    let (px, py) = rule.point(s);
    let ls = dom.spot_size;
    let (gauss, reach, amp) = kernel_shape(dom);
    let Some((i_lo, i_hi, j_lo, j_hi)) = centres_within(g, (px, px), (py, py), reach) else {
        return 0;
    };
    let r2 = reach * reach;
    let k = 2.0 / (ls * ls);
    let mut touched = 0;
    for j in j_lo..=j_hi {
        let qy = py - g.yc(j);
        let base = j * g.nx;
        for i in i_lo..=i_hi {
            let qx = px - g.xc(i);
            let d2 = qx * qx + qy * qy;
            if d2 > r2 {
                continue;
            }
            let w = if gauss { amp * (-k * d2).exp() } else { amp };
            ux[base + i] += w * ddx;
            uy[base + i] += w * ddy;
            touched += 1;
        }
    }
    touched
}

/// Signed crossings of the grid's face lines by a straight segment (half-open rule: a
/// line at `L` is crossed when `a < L <= b` or `b < L <= a`), added to the face counts
/// of the grid's nodes ([`Scratch::faces`]). Returns the number of crossings.
fn deposit_crossings(g: &CellMap, s: &Segment, faces: &mut [[i32; 2]], periodic: bool) -> u64 {
    let stride = g.nx + 1;
    let mut n = 0;
    let width = g.nx as f64 * g.h;
    let wrap = |x: f64| if periodic { g.x0 + (x - g.x0).rem_euclid(width) } else { x };
    let (ax, ay, bx, by) = (s.a.0, s.a.1, s.b.0, s.b.1);
    // vertical lines x = x0 + i h
    let (lo, hi, sign) = if bx > ax { (ax, bx, 1) } else { (bx, ax, -1) };
    if bx != ax {
        // lines L with lo < L <= hi (a point on a line counts as beyond it)
        let ua = g.per_h(lo - g.x0);
        let ub = g.per_h(hi - g.x0);
        let (first, last) = (floor(ua) + 1.0, floor(ub));
        let (mut l, end) = if periodic { (first, last) } else { (first.max(0.0), last.min(g.nx as f64)) };
        while l <= end {
            let x = g.x0 + l * g.h;
            let t = (x - ax) / (bx - ax);
            let y = ay + t * (by - ay);
            let j = g.row(y);
            if periodic {
                // faces 0 and nx are the same face
                let li = (l as i64).rem_euclid(g.nx as i64) as usize;
                faces[j * stride + li][0] += sign;
                if li == 0 {
                    faces[j * stride + g.nx][0] += sign;
                }
            } else {
                faces[j * stride + l as usize][0] += sign;
            }
            n += 1;
            l += 1.0;
        }
    }
    let (lo, hi, sign) = if by > ay { (ay, by, 1) } else { (by, ay, -1) };
    if by != ay {
        let ua = g.per_h(lo - g.y0);
        let ub = g.per_h(hi - g.y0);
        let (first, last) = (floor(ua) + 1.0, floor(ub));
        let mut l = first.max(0.0);
        while l <= last.min(g.ny as f64) {
            let y = g.y0 + l * g.h;
            let t = (y - ay) / (by - ay);
            let x = wrap(ax + t * (bx - ax));
            let i = g.col(x);
            faces[l as usize * stride + i][1] += sign;
            n += 1;
            l += 1.0;
        }
    }
    n
}

/// Crossings a batch deposits before its integer face counts are moved into the totals
/// (a count changes by at most one per crossing, so it stays far inside `i32`).
const FLUSH_CROSSINGS: u64 = 1 << 30;

/// Per-batch sums (sequential, deterministic).
struct Scratch {
    visits: Vec<f64>,
    /// Net face crossings per grid node `(i, j)`, flat `j (nx + 1) + i`, `i <= nx`,
    /// `j <= ny`: `[0]` the vertical face on the line `x = x0 + i h` in row `j`
    /// (`j < ny`), `[1]` the horizontal face on `y = y0 + j h` in column `i` (`i < nx`).
    /// Counts are exact integers (as their sums in `f64` were), half the bytes of `f64`,
    /// and the two faces a crossing neighbourhood touches share cache lines.
    faces: Vec<[i32; 2]>,
    /// Crossings deposited since the face counts were last moved into the totals.
    crossings: u64,
    kx: Vec<f64>,
    ky: Vec<f64>,
}

impl Scratch {
    fn new(g: &Grid, kernel: bool) -> Self {
        let n = g.len();
        let nk = if kernel { n } else { 0 };
        Scratch {
            visits: vec![0.0; n],
            faces: vec![[0; 2]; (g.ny + 1) * (g.nx + 1)],
            crossings: 0,
            kx: vec![0.0; nk],
            ky: vec![0.0; nk],
        }
    }
    fn clear(&mut self) {
        self.visits.iter_mut().for_each(|v| *v = 0.0);
        self.faces.iter_mut().for_each(|f| *f = [0; 2]);
        self.crossings = 0;
        for v in [&mut self.kx, &mut self.ky] {
            v.iter_mut().for_each(|a| *a = 0.0);
        }
    }

    /// Adds the flat face index of the face-velocity layout (`vertical`: `ny (nx + 1)`,
    /// else `(ny + 1) nx`) `count` crossings.
    fn add_face(&mut self, g: &Grid, vertical: bool, f: usize, count: i32) {
        if vertical {
            self.faces[f][0] += count;
        } else {
            self.faces[(f / g.nx) * (g.nx + 1) + f % g.nx][1] += count;
        }
    }
}

/// Global sums (integers: order-independent).
struct Totals {
    grid: Grid,
    visits: Vec<i128>,
    sx: Vec<i128>,
    sy: Vec<i128>,
    kx: Vec<i128>,
    ky: Vec<i128>,
    substeps: u64,
    truncated: u64,
    absorbed: u64,
    kernel_cells: u64,
}

#[inline]
fn fixed(v: f64) -> i128 {
    let r = (v * FIXED).round();
    // through i64 when it fits (the same value; the direct conversion is a library call)
    if r.abs() < 9.0e18 {
        r as i64 as i128
    } else {
        r as i128
    }
}

impl Totals {
    fn new(g: &Grid, kernel: bool) -> Self {
        let nk = if kernel { g.len() } else { 0 };
        Totals {
            grid: *g,
            visits: vec![0; g.len()],
            sx: vec![0; g.ny * (g.nx + 1)],
            sy: vec![0; (g.ny + 1) * g.nx],
            kx: vec![0; nk],
            ky: vec![0; nk],
            substeps: 0,
            truncated: 0,
            absorbed: 0,
            kernel_cells: 0,
        }
    }

    /// Adds a batch's sums (most cells of a batch are untouched: zeros add nothing).
    fn add(&mut self, s: &mut Scratch) {
        for (t, v) in [(&mut self.visits, &s.visits), (&mut self.kx, &s.kx), (&mut self.ky, &s.ky)] {
            t.iter_mut().zip(v.iter()).filter(|(_, b)| **b != 0.0).for_each(|(a, b)| *a += fixed(*b));
        }
        self.add_faces(s);
    }

    /// Moves a batch's face counts into the totals (exact integers: any time, any order).
    fn add_faces(&mut self, s: &mut Scratch) {
        let (nx, ny) = (self.grid.nx, self.grid.ny);
        for (k, f) in s.faces.iter_mut().enumerate() {
            if *f == [0; 2] {
                continue;
            }
            let (j, i) = (k / (nx + 1), k % (nx + 1));
            if j < ny {
                self.sx[k] += i128::from(f[0]) * FIXED as i128;
            }
            if i < nx {
                self.sy[j * nx + i] += i128::from(f[1]) * FIXED as i128;
            }
            *f = [0; 2];
        }
        s.crossings = 0;
    }
}

/// Output of [`run_ensemble`]: fields per cell (flat `j nx + i`), in the domain's scaled
/// continuum units (see the module docs).
#[derive(Debug, Clone)]
pub struct EnsembleResult {
    /// The grid.
    pub grid: Grid,
    /// Number of walks.
    pub n_spots: usize,
    /// Spot density (the continuum `rho`, same normalisation).
    pub rho: Vec<f64>,
    /// `u* = -L_s J` on the faces (MAC layout of [`FaceVelocity`]): net crossings.
    pub faces: FaceVelocity,
    /// Cell-centred `u*` (mean of opposite faces).
    pub u_star: (Vec<f64>, Vec<f64>),
    /// Mean particle velocity from the influence function (empty if not computed).
    pub u: (Vec<f64>, Vec<f64>),
    /// Total substeps taken.
    pub substeps: u64,
    /// Walks that ended through an absorbing/outflow face.
    pub absorbed: u64,
    /// Walks stopped at `max_steps`.
    pub truncated: u64,
    /// Cells that received an influence-function deposit, summed over all substeps (0
    /// without the velocity estimator): the work of the kernel deposit.
    pub kernel_cells: u64,
}

/// `N` independent walks from creation to absorption (module docs: estimators).
/// `kernel_velocity` turns the influence-function estimator of `u` on (it costs a
/// deposit over the kernel's support per substep), with the influence rule `wp.rule`.
pub fn run_ensemble(
    dom: &SpotDomain,
    n_spots: usize,
    wp: &WalkParams,
    kernel_velocity: bool,
) -> Result<EnsembleResult> {
    run_ensemble_flushing(dom, n_spots, wp, kernel_velocity, FLUSH_CROSSINGS)
}

/// [`run_ensemble`] moving a batch's face counts into the totals after `flush` crossings
/// (the results do not depend on it).
pub(super) fn run_ensemble_flushing(
    dom: &SpotDomain,
    n_spots: usize,
    wp: &WalkParams,
    kernel_velocity: bool,
    flush: u64,
) -> Result<EnsembleResult> {
    wp.validate()?;
    if n_spots == 0 {
        return Err(SfrError::invalid("n_spots", n_spots, "an integer >= 1"));
    }
    let g = dom.grid;
    let max_sub = wp.max_steps.saturating_mul(wp.substeps);
    let stepper = Stepper::new(dom, wp.substeps);
    let totals = Mutex::new(Totals::new(&g, kernel_velocity));
    let n_batches = n_spots.div_ceil(BATCH);
    // rayon's threads do not see this thread's token: capture it for the batches
    let tok = crate::cancel::current();
    tok.progress_start(n_spots as u64);
    (0..n_batches).into_par_iter().for_each_init(
        || Scratch::new(&g, kernel_velocity),
        |sc, b| {
            if tok.is_cancelled() {
                return; // the caller reports the interruption after the loop
            }
            sc.clear();
            let (mut subs, mut trunc, mut absd, mut cells) = (0u64, 0u64, 0u64, 0u64);
            let lo = b * BATCH;
            let hi = (lo + BATCH).min(n_spots);
            for id in lo..hi {
                let mut rng = Rng::stream(wp.seed, id as u64);
                let ((mut x, mut y), (vertical, f, sign)) = dom.sample_source_face(&mut rng);
                sc.add_face(&g, vertical, f, sign as i32);
                let mut alive = true;
                let mut k = 0usize;
                while k < max_sub {
                    k += 1;
                    let Scratch { faces, crossings, kx, ky, .. } = sc;
                    let mut on_seg = |s: Segment| {
                        *crossings += deposit_crossings(stepper.cells(), &s, faces, dom.periodic_x);
                        if kernel_velocity {
                            cells += match wp.rule {
                                InfluenceRule::Stratonovich => deposit_kernel(dom, &s, kx, ky),
                                rule => deposit_point(dom, &s, rule, kx, ky),
                            };
                        }
                    };
                    let mut occ = None;
                    let mv = stepper.step(&mut rng, x, y, &mut on_seg, &mut occ);
                    if let Some((ox, oy, w)) = occ {
                        sc.visits[stepper.cells().cell(ox, oy)] += w;
                    }
                    if sc.crossings >= flush {
                        totals.lock().unwrap_or_else(|p| p.into_inner()).add_faces(sc);
                    }
                    match mv {
                        Move::Alive(ex, ey) => {
                            x = ex;
                            y = ey;
                        }
                        Move::Absorbed => {
                            alive = false;
                            break;
                        }
                    }
                }
                subs += k as u64;
                if alive {
                    trunc += 1;
                } else {
                    absd += 1;
                }
            }
            tok.progress_add((hi - lo) as u64);
            let mut t = totals.lock().unwrap_or_else(|p| p.into_inner());
            t.add(sc);
            t.substeps += subs;
            t.truncated += trunc;
            t.absorbed += absd;
            t.kernel_cells += cells;
        },
    );
    crate::cancel::check()?;
    let t = totals.into_inner().unwrap_or_else(|p| p.into_inner());
    let rate = dom.free_volume_rate();
    let per = rate / n_spots as f64;
    let area = g.h * g.h;
    let dt_sub = 1.0 / wp.substeps as f64;
    let rho: Vec<f64> = t.visits.iter().map(|&c| per * (c as f64 / FIXED) * dt_sub / area).collect();
    // the walks' deposits plus the wall baths' share (moving walls), over N = w*chi
    let conv = |v: &[i128], bath: Option<&[f64]>| -> Vec<f64> {
        v.iter()
            .enumerate()
            .map(|(k, &s)| {
                let base = -per * (s as f64 / FIXED);
                let nv = dom.norm[k];
                if nv > 1e-9 {
                    match bath {
                        None => base / nv,
                        Some(b) => (base + b[k]) / nv,
                    }
                } else {
                    0.0
                }
            })
            .collect()
    };
    let fc = |v: &[i128]| -> Vec<f64> { v.iter().map(|&s| -per * (s as f64 / FIXED) / g.h).collect() };
    let faces = FaceVelocity { ux: fc(&t.sx), uy: fc(&t.sy) };
    let u_star = faces.cell_centred(&g);
    let u = if kernel_velocity {
        let (bx, by) = dom.bath.as_ref().map_or((None, None), |(x, y)| (Some(&x[..]), Some(&y[..])));
        (conv(&t.kx, bx), conv(&t.ky, by))
    } else {
        (Vec::new(), Vec::new())
    };
    Ok(EnsembleResult {
        grid: g,
        n_spots,
        rho,
        faces,
        u_star,
        u,
        substeps: t.substeps,
        absorbed: t.absorbed,
        truncated: t.truncated,
        kernel_cells: t.kernel_cells,
    })
}

/// Stationary mode for closed layers (no sources or sinks, e.g. [`SpotDomain::heap`]):
/// `n_walkers` independent walkers start uniformly in the domain, run `burn_in` steps,
/// then accumulate for `steps` steps. Outputs are per walker and per `dt`: `rho` the
/// time-averaged number density (integrating to 1 over the domain), `u*` on the faces
/// `-(net crossings)/(N T h)` (the spot number flux with `V_s = 1`, so that
/// `u*_t = -L_s d_t rho` is the continuum relation). The influence-function velocity
/// is not computed (`u` empty).
pub fn run_stationary(
    dom: &SpotDomain,
    n_walkers: usize,
    burn_in: usize,
    steps: usize,
    wp: &WalkParams,
) -> Result<EnsembleResult> {
    wp.validate()?;
    if n_walkers == 0 {
        return Err(SfrError::invalid("n_walkers", n_walkers, "an integer >= 1"));
    }
    if steps == 0 || steps > (1usize << 32) || burn_in > (1usize << 32) {
        return Err(SfrError::invalid("steps", steps, "an integer in [1, 2^32] (burn_in in [0, 2^32])"));
    }
    let g = dom.grid;
    let stepper = Stepper::new(dom, wp.substeps);
    let totals = Mutex::new(Totals::new(&g, false));
    let n_batches = n_walkers.div_ceil(BATCH);
    let tok = crate::cancel::current(); // checked on rayon's threads
    tok.progress_start(n_walkers as u64);
    let (burn_sub, run_sub) = (burn_in * wp.substeps, steps * wp.substeps);
    (0..n_batches).into_par_iter().for_each_init(
        || Scratch::new(&g, false),
        |sc, b| {
            if tok.is_cancelled() {
                return; // the caller reports the interruption after the loop
            }
            sc.clear();
            let (mut subs, mut absd) = (0u64, 0u64);
            let lo = b * BATCH;
            let hi = (lo + BATCH).min(n_walkers);
            for id in lo..hi {
                let mut rng = Rng::stream(wp.seed, id as u64);
                let mut x = dom.xmin() + rng.uniform() * (dom.xmax() - dom.xmin());
                let mut y = dom.ymin() + rng.uniform() * (dom.ymax() - dom.ymin());
                for k in 0..(burn_sub + run_sub) {
                    let acc = k >= burn_sub;
                    let Scratch { faces, crossings, .. } = sc;
                    let mut on_seg = |s: Segment| {
                        if acc {
                            *crossings += deposit_crossings(stepper.cells(), &s, faces, dom.periodic_x);
                        }
                    };
                    let mut occ = None;
                    let mv = stepper.step(&mut rng, x, y, &mut on_seg, &mut occ);
                    subs += 1;
                    if acc {
                        if let Some((ox, oy, w)) = occ {
                            sc.visits[stepper.cells().cell(ox, oy)] += w;
                        }
                    }
                    if sc.crossings >= FLUSH_CROSSINGS {
                        totals.lock().unwrap_or_else(|p| p.into_inner()).add_faces(sc);
                    }
                    match mv {
                        Move::Alive(ex, ey) => {
                            x = ex;
                            y = ey;
                        }
                        Move::Absorbed => {
                            absd += 1;
                            break;
                        }
                    }
                }
            }
            tok.progress_add((hi - lo) as u64);
            let mut t = totals.lock().unwrap_or_else(|p| p.into_inner());
            t.add(sc);
            t.substeps += subs;
            t.absorbed += absd;
        },
    );
    crate::cancel::check()?;
    let t = totals.into_inner().unwrap_or_else(|p| p.into_inner());
    let per = 1.0 / (n_walkers as f64 * steps as f64);
    let dt_sub = 1.0 / wp.substeps as f64;
    let rho: Vec<f64> = t.visits.iter().map(|&c| per * (c as f64 / FIXED) * dt_sub / (g.h * g.h)).collect();
    let fc = |v: &[i128]| -> Vec<f64> { v.iter().map(|&s| -per * (s as f64 / FIXED) / g.h).collect() };
    let faces = FaceVelocity { ux: fc(&t.sx), uy: fc(&t.sy) };
    let u_star = faces.cell_centred(&g);
    Ok(EnsembleResult {
        grid: g,
        n_spots: n_walkers,
        rho,
        faces,
        u_star,
        u: (Vec::new(), Vec::new()),
        substeps: t.substeps,
        absorbed: t.absorbed,
        truncated: 0,
        kernel_cells: 0,
    })
}

/// Relative L2 difference `||a - b|| / ||b||` over the cells where `mask` is true
/// (all cells if `mask` is empty).
pub fn relative_l2(a: &[f64], b: &[f64], mask: &[bool]) -> Result<f64> {
    if a.len() != b.len() || (!mask.is_empty() && mask.len() != a.len()) {
        return Err(SfrError::Shape(format!("fields of {} and {} values (mask {})", a.len(), b.len(), mask.len())));
    }
    let (mut num, mut den) = (0.0, 0.0);
    for k in 0..a.len() {
        if mask.is_empty() || mask[k] {
            num += (a[k] - b[k]).powi(2);
            den += b[k] * b[k];
        }
    }
    if den.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
        return Err(SfrError::invalid("reference", "0", "a non-zero reference field"));
    }
    Ok((num / den).sqrt())
}
