//! The discrete Spot Model (paper §III.B, Bazant 2006, Rycroft et al. 2006): Monte Carlo
//! random walks of spots that drive tracer particles. Its mean is the continuum SFR
//! (the transient spot equation `spotfp` and the flow rule `u`, theory §4–§5), so it is an
//! independent check of the continuum solver and lets users watch individual grains.
//!
//! # The spot walk
//! Time is counted in spot steps `dt` (the paper's `Δt`), lengths in d. One step is split
//! into `n` substeps (`n = substeps`, default 4) of duration `dt/n`; each substep is
//!
//! `X' = X + (L_s/n) d(X_mid) + (L_s/sqrt n) (g1, g2)`, `X_mid = X + (L_s/2n) d(X)`,
//!
//! with `g1, g2` independent standard normals: drift speed `|D1| = L_s/dt` and isotropic
//! diffusivity `D2 = L_s²/(2 dt)` (variance `L_s²/n` per axis per substep), exactly the
//! coefficients of the transient spot equation. The drift is evaluated at the predicted
//! midpoint (explicit midpoint rule); `d(X)` is the bilinear interpolation of the
//! cell-centred drift (not renormalised, like the continuum's face averages). `n → ∞` is
//! the continuum limit; in a uniform drift (the silo) the bulk walk is exact for any `n`
//! and only the boundary treatment depends on `n`.
//!
//! # Boundary rules (they mirror the continuum's [`FaceBc`])
//! The grid is a rectangle with axis-aligned faces, so within a substep the two
//! coordinates are independent Brownian motions with drift, and each face is handled
//! exactly for a flat face and a drift constant over the substep, from the *bridge
//! extremum* of the free path `a -> b` (sampled from one uniform:
//! `m = (a + b ∓ sqrt((b - a)² - 2 σ² ln U))/2`, `σ² = L_s²/n`):
//! - `Wall` — **reflecting** (Skorokhod reflection, the reflected Brownian motion with
//!   drift): the endpoint is pushed back by the overshoot of the bridge extremum beyond
//!   the face. (Mirroring the endpoint is exact only without a normal drift; at the silo
//!   floor, where the drift points away from the wall, mirroring left the first row's
//!   density 12 % high even at 16 substeps.) Net spot flux through a wall is exactly
//!   zero, as the continuum's `J·n = 0`.
//! - `Flux(q)` (`q >= 0`) — **source**: spots are created on the face at a uniformly
//!   random point, choosing the face with probability `q h / Q`; once inside, a spot
//!   hitting the face is reflected (a prescribed injected flux does not absorb). The net
//!   flux through the face is then the injection rate, as `J·n = -q`. This is the silo's
//!   orifice rule.
//! - `Dirichlet(0)` — **absorbing** (free surface): the spot leaves when the bridge
//!   extremum reaches the face (this includes endpoints beyond it; the probability for
//!   endpoints inside is the Brownian-bridge `exp(-2 da db / σ²)`), which removes the
//!   `O(σ)` shift of a discretely monitored absorbing boundary.
//! - `Outflow` — absorbing when the endpoint is beyond the face (no bridge): spots leave
//!   with the flow; the continuum's `J·n = max(d·n, 0) rho` is the same rule only
//!   approximately.
//! - `Dirichlet(c > 0)` is not supported (an error): a prescribed positive density has no
//!   simple injection rule; use `Flux` sources.
//!
//! - `Periodic` (left/right of [`SpotDomain::periodic_layer`], the shear direction of
//!   the 1D shear presets): positions wrap, faces `0` and `nx` are one face.
//!
//! The rule of a face is looked up at the substep's midpoint along that side. A walk
//! still alive after `max_steps` steps is stopped and counted in `truncated`. Closed
//! layers (no source, no sink: the shear presets, where spots are created once by the
//! initial dilation) use the stationary mode [`run_stationary`] (time averages after a
//! burn-in) instead of the creation-to-absorption ensemble.
//!
//! # Particles: the influence rule and its normalisation
//! Every substep displacement, the straight segment `X(t) = a + t ΔX`, `t ∈ [0, 1]`, from
//! the start to the (reflected) end, displaces every particle at `r` by
//!
//! `Δr = -V_s ΔX ∫_0^1 w(r - X(t)) dt / N(r)` (ensemble mode, exact line integral), or
//! `Δr = -V_s w(r - M) ΔX / N(r)`, `M` the segment's midpoint (drain mode),
//!
//! the **centred (Stratonovich) rule** of the paper (the influence is centred on the
//! displacement; the line integral is its exact form along the piecewise-linear path, and
//! it makes the displacement field of every walk exactly divergence-free away from its
//! creation and absorption points, since the sum telescopes). `w` is the influence function of theory §5 (disk of diameter `L_s`,
//! `4/(π L_s²)` inside, or the Gaussian `(2/(π L_s²)) exp(-2 r²/L_s²)` cut at
//! `2.5 L_s`), `V_s` the spot's free volume (area, d²), and `N(r) = (w*chi)(r)` the
//! continuum's kernel renormalisation over material and wall baths (`chi = 1`; voids —
//! orifice, free surface — `chi = 0`; `N = 1` in the bulk). Beyond a wall no spots exist,
//! which is exactly the continuum's bath at rest. With the midpoint rule
//! `E[Σ f(M) ΔX]` per unit time is `∫ f J_phys`, where `J_phys = (L_s/dt)(d ρ_n -
//! (L_s/2) ∇ρ_n)` is the spot number flux (`ρ_n` spots per area), so the mean particle
//! velocity is
//!
//! `u = -V_s w * J_phys / N = w * u* / N`, `u* = -L_s (d ρ - (L_s/2) ∇ρ)`, `ρ = V_s ρ_n`:
//!
//! the paper's eq. `u` (theory §4–5) with the continuum density read as the spot
//! free-volume fraction `ρ = V_s ρ_n`. (The end-point, reverse-Itô rule would double the
//! diffusive term; the start-point, Itô rule would drop it.)
//!
//! **Normalisation.** With sources of total strength `Q = Σ q h` (continuum units), the
//! raw continuum solution corresponds to a spot creation rate `r` with `V_s r = L_s Q`
//! (free volume injected per `dt`), and a preset's `scale` (silo: outflow = `w_o`, so
//! `V_s r = w_o` in units of d² per `dt`) multiplies both. Only the product `V_s r` enters
//! the mean fields; `V_s` alone sets the tracer fluctuations (the drain simulation).
//!
//! # Estimators (ensemble mode)
//! Spots do not interact, so the steady state is the superposition of independent walks
//! from creation to absorption: with `N` walks,
//! - `rho` per cell = `scale · L_s Q / N · (time spent in the cell, in dt) / h²`, the time
//!   sampled once per substep at a uniformly random instant `τ` of the free Brownian
//!   bridge between the substep's endpoints, mapped through the boundary rules on
//!   `[0, τ]` (reflection pushes, absorption as a survival weight): an unbiased estimate
//!   of the occupation time of the continuous process (for a drift constant over the
//!   substep), so in the silo's uniform drift `rho` has no step bias at any `n` (sampling
//!   only the endpoints overestimated the orifice row 4-fold at `n = 1`);
//! - `u*` on the faces = `-scale · L_s Q / N · (net crossings of the face) / h` by the
//!   straight segments (creation counts as a crossing of the source face, absorption of
//!   the absorbing face): the MAC layout of [`FaceVelocity`], whose discrete divergence
//!   is then exactly zero in every cell, path by path;
//! - `u` per cell = `-scale · L_s Q / N · Σ ΔX ∫ w(r_c - X(t)) dt / N(r_c)` at the cell
//!   centre `r_c`: the mean displacement rate of a tracer held at `r_c` (Eulerian).
//!   It converges to the continuum's convolved `u` with an `O(1/n)` bias (the
//!   straight segment stands for a Brownian path): L2 error of `u_y` on a 16 x 16 d silo
//!   5.1 %, 2.6 %, 1.5 %, 0.8 % at `n` = 1, 2, 4, 8 (N = 2·10^5).
//!
//! # Determinism
//! Each walker `k` has its own xoshiro256++ stream seeded by splitmix64 from
//! `(seed, k)`; walkers are processed in fixed batches of [`BATCH`] whose per-batch sums
//! are formed sequentially, then added into the global sums as integers (fixed point
//! `2^-40` for velocities and occupation weights), which is associative.
//! So results are bit-identical for a fixed seed at any thread count.

use crate::boundary::{BoundaryKind, WalkerRule};
use crate::error::{all_finite, finite, positive, Result, SfrError};
use crate::grid::Grid;
use crate::presets::SiloParams;
use crate::spot::{Boundaries, FaceBc};
use crate::velocity::FaceVelocity;
use crate::velocity::{Convolver, DiscreteKernel, Kernel, GAUSSIAN_CUTOFF};
use rayon::prelude::*;
use std::sync::Mutex;

/// Walkers per batch (fixed, independent of the thread count).
pub const BATCH: usize = 512;
/// Fixed-point scale of the velocity sums.
const FIXED: f64 = (1u64 << 40) as f64;
/// Largest accepted number of substeps per step.
pub const MAX_SUBSTEPS: usize = 1024;

// ---------------------------------------------------------------------------------------
// Random numbers

/// splitmix64 step (Steele, Lea & Flood 2014), used to seed the streams.
#[inline]
fn splitmix64(x: &mut u64) -> u64 {
    *x = x.wrapping_add(0x9E37_79B9_7F4A_7C15);
    let mut z = *x;
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// xoshiro256++ (Blackman & Vigna), one independent stream per walker.
#[derive(Debug, Clone)]
pub struct Rng {
    s: [u64; 4],
    spare: Option<f64>,
}

impl Rng {
    /// The stream of walker `id` under `seed`.
    pub fn stream(seed: u64, id: u64) -> Self {
        let mut x = seed;
        let a = splitmix64(&mut x);
        let mut y = a ^ id.wrapping_mul(0xD1B5_4A32_D192_ED03);
        let mut s = [0u64; 4];
        for v in s.iter_mut() {
            *v = splitmix64(&mut y);
        }
        if s.iter().all(|&v| v == 0) {
            s[0] = 1;
        }
        Rng { s, spare: None }
    }

    /// Next 64 random bits.
    #[inline]
    pub fn next_u64(&mut self) -> u64 {
        let s = &mut self.s;
        let r = s[0].wrapping_add(s[3]).rotate_left(23).wrapping_add(s[0]);
        let t = s[1] << 17;
        s[2] ^= s[0];
        s[3] ^= s[1];
        s[1] ^= s[2];
        s[0] ^= s[3];
        s[2] ^= t;
        s[3] = s[3].rotate_left(45);
        r
    }

    /// Uniform in the open interval (0, 1).
    #[inline]
    pub fn uniform(&mut self) -> f64 {
        ((self.next_u64() >> 11) as f64 + 0.5) * (1.0 / (1u64 << 53) as f64)
    }

    /// A standard normal (Box–Muller, pairs cached).
    #[inline]
    pub fn normal(&mut self) -> f64 {
        if let Some(z) = self.spare.take() {
            return z;
        }
        let r = (-2.0 * self.uniform().ln()).sqrt();
        let e = crate::stress::tensor::unit(std::f64::consts::TAU * self.uniform());
        self.spare = Some(r * e.y);
        r * e.x
    }
}

// ---------------------------------------------------------------------------------------
// Geometry

/// Sides of the rectangle.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Side {
    Left,
    Right,
    Bottom,
    Top,
}

/// A geometry for the spot walk: a rectangle gridded like the continuum solver, the
/// cell-centred drift, the boundary conditions of the continuum spot equation (mapped by
/// the rules in the module docs), and the kernel renormalisation `N = w*chi`.
///
/// Any preset plugs in by supplying the same `(grid, drift, Boundaries)` it gives the
/// continuum [`crate::spot::SpotProblem`], plus the void mask of its convolution rule.
#[derive(Debug, Clone)]
pub struct SpotDomain {
    /// The grid (cell `h`, in d).
    pub grid: Grid,
    /// Drift `x` per cell.
    pub dx: Vec<f64>,
    /// Drift `y` per cell.
    pub dy: Vec<f64>,
    /// Continuum boundary conditions.
    pub bcs: Boundaries,
    /// Spot size `L_s` (d).
    pub spot_size: f64,
    /// Influence function.
    pub kernel: Kernel,
    /// `N(r_c) = (w*chi)(r_c)` per cell.
    pub norm: Vec<f64>,
    /// Factor applied to every output (a preset's normalisation; 1 = raw continuum units).
    pub scale: f64,
    rules: [Vec<WalkerRule>; 4],
    /// Left and right faces identified (periodic in `x`).
    pub periodic_x: bool,
    /// `(side, face index, cumulative source strength q h)`.
    sources: Vec<(Side, usize, f64)>,
    total_source: f64,
}

impl SpotDomain {
    /// A domain whose void mask follows the faces: beyond `Wall` faces is a wall bath
    /// (`chi = 1`), beyond every other face (sources, sinks) is void (`chi = 0`); corner
    /// regions take the bottom/top face at the nearest column. For the silo this is its
    /// convolution rule exactly (orifice-aligned grids).
    pub fn new(
        grid: Grid,
        dx: Vec<f64>,
        dy: Vec<f64>,
        bcs: Boundaries,
        spot_size: f64,
        kernel: Kernel,
    ) -> Result<Self> {
        let k = DiscreteKernel::new(kernel, spot_size, grid.h)?;
        let m = k.m;
        let (nxe, nye) = (grid.nx + 2 * m, grid.ny + 2 * m);
        if bcs.left.len() != grid.ny
            || bcs.right.len() != grid.ny
            || bcs.bottom.len() != grid.nx
            || bcs.top.len() != grid.nx
        {
            return Err(SfrError::Shape("boundary face counts do not match the grid".into()));
        }
        let bath = |bc: FaceBc| if bc.kind().is_wall() { 1.0 } else { 0.0 };
        let mut chi = vec![0.0; nxe * nye];
        for je in 0..nye {
            for ie in 0..nxe {
                let ic = ie.saturating_sub(m).min(grid.nx - 1);
                let jc = je.saturating_sub(m).min(grid.ny - 1);
                chi[je * nxe + ie] = if je < m {
                    bath(bcs.bottom[ic])
                } else if je >= m + grid.ny {
                    bath(bcs.top[ic])
                } else if ie < m {
                    bath(bcs.left[jc])
                } else if ie >= m + grid.nx {
                    bath(bcs.right[jc])
                } else {
                    1.0
                };
            }
        }
        Self::with_chi(grid, dx, dy, bcs, spot_size, kernel, &chi)
    }

    /// A domain with an explicit mask `chi` on the grid padded by the kernel half-width
    /// `m` cells each side (shape `(ny + 2m, nx + 2m)`; `m` from [`DiscreteKernel`]).
    pub fn with_chi(
        grid: Grid,
        dx: Vec<f64>,
        dy: Vec<f64>,
        bcs: Boundaries,
        spot_size: f64,
        kernel: Kernel,
        chi: &[f64],
    ) -> Result<Self> {
        Self::build(grid, dx, dy, bcs, spot_size, kernel, chi, false)
    }

    /// A closed layer for the stationary mode ([`run_stationary`]), periodic in `x`
    /// (the shear direction), with the given rules on the bottom and top faces
    /// (`Wall` = zero spot flux, as the 1D shear presets of [`crate::oned`]). `dx, dy`
    /// per cell. The kernel normalisation is not used in this mode.
    pub fn periodic_layer(
        grid: Grid,
        dx: Vec<f64>,
        dy: Vec<f64>,
        bottom: FaceBc,
        top: FaceBc,
        spot_size: f64,
    ) -> Result<Self> {
        let mut bcs = Boundaries::uniform(&grid, FaceBc::Wall);
        bcs.bottom = vec![bottom; grid.nx];
        bcs.top = vec![top; grid.nx];
        let k = DiscreteKernel::new(Kernel::Disk, spot_size, grid.h)?;
        let chi = vec![1.0; (grid.nx + 2 * k.m) * (grid.ny + 2 * k.m)];
        let mut d = Self::build(grid, dx, dy, bcs, spot_size, Kernel::Disk, &chi, true)?;
        d.rules[0] = vec![WalkerRule::Periodic; grid.ny];
        d.rules[1] = vec![WalkerRule::Periodic; grid.ny];
        d.periodic_x = true;
        Ok(d)
    }

    /// The heap / slow surface flow (paper §IV.D, [`crate::oned::heap`]) as a periodic
    /// layer: `x` downhill in the heap frame, `y` the outward normal, free surface at
    /// `y = 0`, base at `y = -depth`, zero spot flux at both (as the 1D preset); the drift
    /// is the exact heap drift (uniform). `width` and `depth` multiples of `cell` (d).
    pub fn heap(phi_deg: f64, spot_size: f64, depth: f64, width: f64, cell: f64) -> Result<Self> {
        let st = crate::stress::exact::HeapState::new(phi_deg)?;
        let (d_depth, d_x) = crate::oned::heap_drift(&st)?;
        positive("cell", cell)?;
        let nx = (width / cell).round();
        let ny = (depth / cell).round();
        if !(nx >= 2.0 && ny >= 2.0)
            || (nx * cell - width).abs() > 1e-9 * width
            || (ny * cell - depth).abs() > 1e-9 * depth
        {
            return Err(SfrError::invalid(
                "width/depth",
                format!("{width} x {depth}"),
                format!("multiples of cell = {cell} of at least 2 cells"),
            ));
        }
        let g = Grid::new(nx as usize, ny as usize, cell, 0.0, -depth)?;
        Self::periodic_layer(g, vec![d_x; g.len()], vec![-d_depth; g.len()], FaceBc::Wall, FaceBc::Wall, spot_size)
    }

    #[allow(clippy::too_many_arguments)]
    fn build(
        grid: Grid,
        dx: Vec<f64>,
        dy: Vec<f64>,
        bcs: Boundaries,
        spot_size: f64,
        kernel: Kernel,
        chi: &[f64],
        closed: bool,
    ) -> Result<Self> {
        positive("spot_size", spot_size)?;
        grid.check_field("drift x", &dx)?;
        grid.check_field("drift y", &dy)?;
        all_finite("drift", &dx)?;
        all_finite("drift", &dy)?;
        if dx.iter().zip(&dy).any(|(a, b)| a * a + b * b > 1.0 + 1e-9) {
            return Err(SfrError::invalid("drift", "|d| > 1", "a direction field with |d| <= 1 per cell"));
        }
        let k = DiscreteKernel::new(kernel, spot_size, grid.h)?;
        let m = k.m;
        let (nxe, nye) = (grid.nx + 2 * m, grid.ny + 2 * m);
        if chi.len() != nxe * nye {
            return Err(SfrError::Shape(format!("chi has {} values, expected ({nye}, {nxe})", chi.len())));
        }
        all_finite("chi", chi)?;
        let side_rules = |v: &[FaceBc]| v.iter().map(|b| b.kind().walker_rule()).collect::<Result<Vec<_>>>();
        if bcs.left.len() != grid.ny
            || bcs.right.len() != grid.ny
            || bcs.bottom.len() != grid.nx
            || bcs.top.len() != grid.nx
        {
            return Err(SfrError::Shape("boundary face counts do not match the grid".into()));
        }
        let rules = [side_rules(&bcs.left)?, side_rules(&bcs.right)?, side_rules(&bcs.bottom)?, side_rules(&bcs.top)?];
        let mut sources = Vec::new();
        let mut total = 0.0;
        for (side, v) in
            [(Side::Left, &bcs.left), (Side::Right, &bcs.right), (Side::Bottom, &bcs.bottom), (Side::Top, &bcs.top)]
        {
            for (i, bc) in v.iter().enumerate() {
                if let FaceBc::Flux(q) = *bc {
                    if q > 0.0 {
                        total += q * grid.h;
                        sources.push((side, i, total));
                    }
                }
            }
        }
        if sources.is_empty() && !closed {
            return Err(SfrError::Singular("no spot source (no Flux face with q > 0): no spots are created".into()));
        }
        if !closed && !rules.iter().flatten().any(|r| matches!(r, WalkerRule::Absorb { .. })) {
            return Err(SfrError::Singular(
                "no absorbing or outflow face: spots never leave and the steady state does not exist".into(),
            ));
        }
        let full = Convolver::new(nxe, nye, &k)?.apply(chi)?;
        let mut norm = vec![0.0; grid.len()];
        for j in 0..grid.ny {
            for i in 0..grid.nx {
                norm[grid.idx(i, j)] = full[(j + m) * nxe + i + m];
            }
        }
        Ok(SpotDomain {
            grid,
            dx,
            dy,
            bcs,
            spot_size,
            kernel,
            norm,
            scale: 1.0,
            rules,
            periodic_x: false,
            sources,
            total_source: total,
        })
    }

    /// The silo preset ([`crate::presets`]): the same grid, drift, boundary conditions,
    /// void mask and normalisation (outflow of `u*` = `w_o`) as [`crate::presets::solve_silo`].
    /// Requires the flux source rule.
    pub fn silo(p: &SiloParams) -> Result<Self> {
        if !matches!(p.source, BoundaryKind::SourceFlux(_)) {
            return Err(SfrError::invalid(
                "source",
                "density",
                "'flux' in the Monte Carlo (spots are injected at the orifice)",
            ));
        }
        let (g, _, drift, bcs, _) = crate::presets::silo_system(p)?;
        let k = DiscreteKernel::new(p.kernel, p.spot_size, g.h)?;
        let m = k.m;
        let chi = p.void_mask(&g, m);
        let mut d = Self::with_chi(g, drift.dx, drift.dy, bcs, p.spot_size, p.kernel, &chi)?;
        d.scale = p.orifice / (p.spot_size * d.total_source);
        Ok(d)
    }

    /// Total source strength `Q = Σ q h` (continuum flux units).
    pub fn total_source(&self) -> f64 {
        self.total_source
    }

    /// Free volume created per `dt` that reproduces the (scaled) continuum fields:
    /// `V_s r = scale · L_s · Q` (d² per dt).
    pub fn free_volume_rate(&self) -> f64 {
        self.scale * self.spot_size * self.total_source
    }

    #[inline]
    fn xmin(&self) -> f64 {
        self.grid.x0
    }
    #[inline]
    fn xmax(&self) -> f64 {
        self.grid.x0 + self.grid.nx as f64 * self.grid.h
    }
    #[inline]
    fn ymin(&self) -> f64 {
        self.grid.y0
    }
    #[inline]
    fn ymax(&self) -> f64 {
        self.grid.y0 + self.grid.ny as f64 * self.grid.h
    }

    /// Cell containing `(x, y)` (clamped into the grid).
    #[inline]
    pub fn cell_of(&self, x: f64, y: f64) -> usize {
        let g = &self.grid;
        let i = (((x - g.x0) / g.h).floor().max(0.0) as usize).min(g.nx - 1);
        let j = (((y - g.y0) / g.h).floor().max(0.0) as usize).min(g.ny - 1);
        g.idx(i, j)
    }

    /// Bilinear interpolation of a cell-centred field (constant beyond the outer centres).
    #[inline]
    pub fn interp(&self, f: &[f64], x: f64, y: f64) -> f64 {
        let g = &self.grid;
        let fx = ((x - g.x0) / g.h - 0.5).clamp(0.0, (g.nx - 1) as f64);
        let fy = ((y - g.y0) / g.h - 0.5).clamp(0.0, (g.ny - 1) as f64);
        let i0 = (fx.floor() as usize).min(g.nx - 2);
        let j0 = (fy.floor() as usize).min(g.ny - 2);
        let (tx, ty) = (fx - i0 as f64, fy - j0 as f64);
        let k = g.idx(i0, j0);
        let (a, b, c, d) = (f[k], f[k + 1], f[k + g.nx], f[k + g.nx + 1]);
        (1.0 - ty) * ((1.0 - tx) * a + tx * b) + ty * ((1.0 - tx) * c + tx * d)
    }

    #[inline]
    fn drift(&self, x: f64, y: f64) -> (f64, f64) {
        (self.interp(&self.dx, x, y), self.interp(&self.dy, x, y))
    }

    /// Rule of the face of `side` at coordinate `s` along it.
    #[inline]
    fn rule(&self, side: Side, s: f64) -> WalkerRule {
        let g = &self.grid;
        let (v, o, n) = match side {
            Side::Left => (&self.rules[0], g.y0, g.ny),
            Side::Right => (&self.rules[1], g.y0, g.ny),
            Side::Bottom => (&self.rules[2], g.x0, g.nx),
            Side::Top => (&self.rules[3], g.x0, g.nx),
        };
        let i = (((s - o) / g.h).floor().max(0.0) as usize).min(n - 1);
        v[i]
    }

    /// A creation point on a source face.
    fn sample_source(&self, rng: &mut Rng) -> (f64, f64) {
        self.sample_source_face(rng).0
    }

    /// A creation point and the flat index of its face in the face-velocity layout
    /// (`(vertical, index)`), with the sign of an inward crossing.
    fn sample_source_face(&self, rng: &mut Rng) -> ((f64, f64), (bool, usize, f64)) {
        let u = rng.uniform() * self.total_source;
        let k = self.sources.partition_point(|s| s.2 < u).min(self.sources.len() - 1);
        let (side, i, _) = self.sources[k];
        let g = &self.grid;
        let t = rng.uniform();
        match side {
            Side::Left => ((self.xmin(), g.y0 + (i as f64 + t) * g.h), (true, i * (g.nx + 1), 1.0)),
            Side::Right => (
                (inside(self.xmax(), self.xmin(), self.xmax()), g.y0 + (i as f64 + t) * g.h),
                (true, i * (g.nx + 1) + g.nx, -1.0),
            ),
            Side::Bottom => ((g.x0 + (i as f64 + t) * g.h, self.ymin()), (false, i, 1.0)),
            Side::Top => (
                (g.x0 + (i as f64 + t) * g.h, inside(self.ymax(), self.ymin(), self.ymax())),
                (false, g.ny * g.nx + i, -1.0),
            ),
        }
    }

    /// Whether a point is inside the closed rectangle.
    #[inline]
    pub fn contains(&self, x: f64, y: f64) -> bool {
        x >= self.xmin() && x <= self.xmax() && y >= self.ymin() && y <= self.ymax()
    }
}

// ---------------------------------------------------------------------------------------
// One walker

/// Parameters of the walk.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WalkParams {
    /// Substeps per spot step, in `[1, 1024]`.
    pub substeps: usize,
    /// Largest number of spot steps per walk, >= 1.
    pub max_steps: usize,
    /// Seed of the random streams.
    pub seed: u64,
}

impl Default for WalkParams {
    fn default() -> Self {
        WalkParams { substeps: 4, max_steps: 100_000, seed: 0 }
    }
}

impl WalkParams {
    fn validate(&self) -> Result<()> {
        if self.substeps == 0 || self.substeps > MAX_SUBSTEPS {
            return Err(SfrError::invalid("substeps", self.substeps, format!("an integer in [1, {MAX_SUBSTEPS}]")));
        }
        if self.max_steps == 0 || self.max_steps > (1usize << 40) {
            return Err(SfrError::invalid("max_steps", self.max_steps, "an integer in [1, 2^40]"));
        }
        Ok(())
    }
}

/// A straight piece of a spot displacement: start and end.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Segment {
    /// Start `(x, y)`.
    pub a: (f64, f64),
    /// End `(x, y)`.
    pub b: (f64, f64),
}

/// Outcome of one substep.
enum Move {
    Alive(f64, f64),
    Absorbed,
}

struct Stepper<'a> {
    dom: &'a SpotDomain,
    drift_len: f64,
    sigma: f64,
}

/// Bridge extremum: the minimum (`lower`) or maximum of a Brownian bridge from `a` to
/// `b` with variance `s2`, sampled exactly from one uniform `u`.
#[inline]
fn bridge_extremum(a: f64, b: f64, s2: f64, u: f64, lower: bool) -> f64 {
    let r = ((b - a) * (b - a) - 2.0 * s2 * u.ln()).sqrt();
    if lower {
        0.5 * (a + b - r)
    } else {
        0.5 * (a + b + r)
    }
}

/// `v` clamped into `[lo, hi)`: a point on a grid line counts as beyond it, so points
/// on the upper faces are pulled just inside.
#[inline]
fn inside(v: f64, lo: f64, hi: f64) -> f64 {
    v.clamp(lo, hi - 1e-9 * (1.0 + hi.abs()))
}

/// Which boundary treatment a substep needs on one axis.
#[derive(Clone, Copy)]
enum Mode {
    /// Sample the path's fate: `None` if absorbed.
    Kill,
    /// Return the survival probability instead of killing (occupation weights).
    Weight,
}

impl<'a> Stepper<'a> {
    fn new(dom: &'a SpotDomain, substeps: usize) -> Self {
        let n = substeps as f64;
        Stepper { dom, drift_len: dom.spot_size / n, sigma: dom.spot_size / n.sqrt() }
    }

    /// The free path `a -> b` on one axis (variance `s2`) between faces `lo < hi` with
    /// rules `rlo`, `rhi`: Skorokhod reflection at reflecting faces (`b` pushed by the
    /// overshoot of the exactly sampled bridge extremum), absorption at absorbing ones
    /// (bridge extremum beyond the face; without bridge, the endpoint beyond it).
    /// Returns the end position (or `None`) and the survival weight (`Mode::Weight`).
    #[allow(clippy::too_many_arguments)]
    fn axis(
        &self,
        rng: &mut Rng,
        lo: f64,
        hi: f64,
        rlo: WalkerRule,
        rhi: WalkerRule,
        a: f64,
        b: f64,
        s2: f64,
        mode: Mode,
    ) -> (Option<f64>, f64, f64) {
        if matches!(rlo, WalkerRule::Periodic) {
            return (Some(lo + (b - lo).rem_euclid(hi - lo)), 1.0, f64::NAN);
        }
        let reach = 6.0 * s2.sqrt();
        let mut e = b;
        let mut w = 1.0;
        for (face, rule, lower) in [(lo, rlo, true), (hi, rhi, false)] {
            let (da, db) = if lower { (a - face, b - face) } else { (face - a, face - b) };
            if da > reach && db > reach {
                continue;
            }
            match rule {
                WalkerRule::Periodic => {}
                WalkerRule::Reflect => {
                    let m = bridge_extremum(a, b, s2, rng.uniform(), lower);
                    if lower && m < face {
                        e += face - m;
                    } else if !lower && m > face {
                        e -= m - face;
                    }
                }
                WalkerRule::Absorb { bridge } => {
                    if db <= 0.0 {
                        return (None, 0.0, face);
                    }
                    if bridge {
                        match mode {
                            Mode::Kill => {
                                let m = bridge_extremum(a, b, s2, rng.uniform(), lower);
                                if (lower && m <= face) || (!lower && m >= face) {
                                    return (None, 0.0, face);
                                }
                            }
                            Mode::Weight => w *= -(-2.0 * da.max(0.0) * db / s2).exp_m1(),
                        }
                    }
                }
            }
        }
        (Some(inside(e, lo, hi)), w, f64::NAN)
    }

    /// One substep from `(x, y)`: the straight displacement goes to `seg` (clipped at the
    /// absorbing face if the spot leaves); `occ` receives the occupation sample, the
    /// position at a uniformly random time of the substep with its survival weight.
    fn step(
        &self,
        rng: &mut Rng,
        x: f64,
        y: f64,
        seg: &mut impl FnMut(Segment),
        occ: &mut Option<(f64, f64, f64)>,
    ) -> Move {
        let d = self.dom;
        let (d0x, d0y) = d.drift(x, y);
        let (mx, my) = (x + 0.5 * self.drift_len * d0x, y + 0.5 * self.drift_len * d0y);
        let (dmx, dmy) = d.drift(mx, my);
        let g1 = rng.normal();
        let g2 = rng.normal();
        let (bx, by) = (x + self.drift_len * dmx + self.sigma * g1, y + self.drift_len * dmy + self.sigma * g2);
        let s2 = self.sigma * self.sigma;
        let (x0, x1, y0, y1) = (d.xmin(), d.xmax(), d.ymin(), d.ymax());
        let (cy, cx) = ((0.5 * (y + by)).clamp(y0, y1), (0.5 * (x + bx)).clamp(x0, x1));
        let (rl, rr) = (d.rule(Side::Left, cy), d.rule(Side::Right, cy));
        let (rb, rt) = (d.rule(Side::Bottom, cx), d.rule(Side::Top, cx));
        // occupation: the free bridge at a uniform time, mapped like the path on [0, tau]
        let tau = rng.uniform();
        let sb = self.sigma * (tau * (1.0 - tau)).sqrt();
        let (z1, z2) = (rng.normal(), rng.normal());
        let (qx, qy) = (x + tau * (bx - x) + sb * z1, y + tau * (by - y) + sb * z2);
        let (ox, wx, _) = self.axis(rng, x0, x1, rl, rr, x, qx, s2 * tau, Mode::Weight);
        let (oy, wy, _) = self.axis(rng, y0, y1, rb, rt, y, qy, s2 * tau, Mode::Weight);
        *occ = match (ox, oy) {
            (Some(a), Some(b)) if wx * wy > 0.0 => Some((a, b, wx * wy)),
            _ => None,
        };
        let (ex, _, fxk) = self.axis(rng, x0, x1, rl, rr, x, bx, s2, Mode::Kill);
        let (ey, _, fyk) = self.axis(rng, y0, y1, rb, rt, y, by, s2, Mode::Kill);
        match (ex, ey) {
            (Some(ex), Some(ey)) => {
                // periodic: the segment is the unwrapped displacement
                let sx_end = if d.periodic_x { bx } else { ex };
                seg(Segment { a: (x, y), b: (sx_end, ey) });
                Move::Alive(ex, ey)
            }
            _ => {
                // the spot leaves through the face that absorbed it: the displacement ends
                // on that face, at the free endpoint's position along it
                // (a point on a grid line counts as beyond it: lower exits go just below)
                let out = |f: f64, lo: f64| if f == lo { lo - 1e-9 * (1.0 + lo.abs()) } else { f };
                let e =
                    if ex.is_none() { (out(fxk, x0), inside(by, y0, y1)) } else { (inside(bx, x0, x1), out(fyk, y0)) };
                seg(Segment { a: (x, y), b: e });
                Move::Absorbed
            }
        }
    }
}

// ---------------------------------------------------------------------------------------
// Ensemble of independent walks

/// Influence-function deposit of one straight segment into `(ux, uy)` at cell centres,
/// un-normalised: `ΔX ∫_0^1 w(r_c - a - t ΔX) dt`, the centred (Stratonovich) rule
/// applied exactly along the segment (disk: the chord length inside the disk around
/// `r_c`; Gaussian: 5-point Gauss–Legendre along the segment). Summed over a walk it
/// telescopes: its divergence in `r_c` is `w(r_c - start) - w(r_c - end)` exactly.
fn deposit_kernel(dom: &SpotDomain, s: &Segment, ux: &mut [f64], uy: &mut [f64]) {
    let g = &dom.grid;
    let (ddx, ddy) = (s.b.0 - s.a.0, s.b.1 - s.a.1);
    let len2 = ddx * ddx + ddy * ddy;
    if len2 == 0.0 {
        return;
    }
    let ls = dom.spot_size;
    let gauss = matches!(dom.kernel, Kernel::Gaussian);
    let (reach, amp) = if gauss {
        (GAUSSIAN_CUTOFF * ls, 2.0 / (std::f64::consts::PI * ls * ls))
    } else {
        (0.5 * ls, 4.0 / (std::f64::consts::PI * ls * ls))
    };
    let col = |x: f64| (x - g.x0) / g.h - 0.5;
    let row = |y: f64| (y - g.y0) / g.h - 0.5;
    let j_lo = row(s.a.1.min(s.b.1) - reach).ceil().max(0.0);
    let j_hi = row(s.a.1.max(s.b.1) + reach).floor().min((g.ny - 1) as f64);
    let i_lo = col(s.a.0.min(s.b.0) - reach).ceil().max(0.0);
    let i_hi = col(s.a.0.max(s.b.0) + reach).floor().min((g.nx - 1) as f64);
    if j_hi < j_lo || i_hi < i_lo {
        return;
    }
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
    for j in (j_lo as usize)..=(j_hi as usize) {
        let py = s.a.1 - g.yc(j);
        let base = j * g.nx;
        for i in (i_lo as usize)..=(i_hi as usize) {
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
        }
    }
}

/// Signed crossings of the grid's face lines by a straight segment (half-open rule: a
/// line at `L` is crossed when `a < L <= b` or `b < L <= a`), added to the face counts
/// `fx` (vertical faces, `ny (nx + 1)`) and `fy` (horizontal faces, `(ny + 1) nx`).
fn deposit_crossings(g: &Grid, s: &Segment, fx: &mut [f64], fy: &mut [f64], periodic: bool) {
    let width = g.nx as f64 * g.h;
    let wrap = |x: f64| if periodic { g.x0 + (x - g.x0).rem_euclid(width) } else { x };
    let (ax, ay, bx, by) = (s.a.0, s.a.1, s.b.0, s.b.1);
    // vertical lines x = x0 + i h
    let (lo, hi, sign) = if bx > ax { (ax, bx, 1.0) } else { (bx, ax, -1.0) };
    if bx != ax {
        // lines L with lo < L <= hi (a point on a line counts as beyond it)
        let ua = (lo - g.x0) / g.h;
        let ub = (hi - g.x0) / g.h;
        let (first, last) = (ua.floor() + 1.0, ub.floor());
        let (mut l, end) = if periodic { (first, last) } else { (first.max(0.0), last.min(g.nx as f64)) };
        while l <= end {
            let x = g.x0 + l * g.h;
            let t = (x - ax) / (bx - ax);
            let y = ay + t * (by - ay);
            let j = (((y - g.y0) / g.h).floor().max(0.0) as usize).min(g.ny - 1);
            if periodic {
                // faces 0 and nx are the same face
                let li = (l as i64).rem_euclid(g.nx as i64) as usize;
                fx[j * (g.nx + 1) + li] += sign;
                if li == 0 {
                    fx[j * (g.nx + 1) + g.nx] += sign;
                }
            } else {
                fx[j * (g.nx + 1) + l as usize] += sign;
            }
            l += 1.0;
        }
    }
    let (lo, hi, sign) = if by > ay { (ay, by, 1.0) } else { (by, ay, -1.0) };
    if by != ay {
        let ua = (lo - g.y0) / g.h;
        let ub = (hi - g.y0) / g.h;
        let (first, last) = (ua.floor() + 1.0, ub.floor());
        let mut l = first.max(0.0);
        while l <= last.min(g.ny as f64) {
            let y = g.y0 + l * g.h;
            let t = (y - ay) / (by - ay);
            let x = wrap(ax + t * (bx - ax));
            let i = (((x - g.x0) / g.h).floor().max(0.0) as usize).min(g.nx - 1);
            fy[l as usize * g.nx + i] += sign;
            l += 1.0;
        }
    }
}

/// Per-batch sums (sequential, deterministic).
struct Scratch {
    visits: Vec<f64>,
    sx: Vec<f64>,
    sy: Vec<f64>,
    kx: Vec<f64>,
    ky: Vec<f64>,
}

impl Scratch {
    fn new(g: &Grid, kernel: bool) -> Self {
        let n = g.len();
        let nk = if kernel { n } else { 0 };
        Scratch {
            visits: vec![0.0; n],
            sx: vec![0.0; g.ny * (g.nx + 1)],
            sy: vec![0.0; (g.ny + 1) * g.nx],
            kx: vec![0.0; nk],
            ky: vec![0.0; nk],
        }
    }
    fn clear(&mut self) {
        self.visits.iter_mut().for_each(|v| *v = 0.0);
        for v in [&mut self.sx, &mut self.sy, &mut self.kx, &mut self.ky] {
            v.iter_mut().for_each(|a| *a = 0.0);
        }
    }
}

/// Global sums (integers: order-independent).
struct Totals {
    visits: Vec<i128>,
    sx: Vec<i128>,
    sy: Vec<i128>,
    kx: Vec<i128>,
    ky: Vec<i128>,
    substeps: u64,
    truncated: u64,
    absorbed: u64,
}

#[inline]
fn fixed(v: f64) -> i128 {
    (v * FIXED).round() as i128
}

impl Totals {
    fn add(&mut self, s: &Scratch) {
        self.visits.iter_mut().zip(&s.visits).for_each(|(a, b)| *a += fixed(*b));
        for (t, v) in [(&mut self.sx, &s.sx), (&mut self.sy, &s.sy), (&mut self.kx, &s.kx), (&mut self.ky, &s.ky)] {
            t.iter_mut().zip(v.iter()).for_each(|(a, b)| *a += fixed(*b));
        }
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
}

/// `N` independent walks from creation to absorption (module docs: estimators).
/// `kernel_velocity` turns the influence-function estimator of `u` on (it costs a
/// deposit over the kernel's support per substep).
pub fn run_ensemble(
    dom: &SpotDomain,
    n_spots: usize,
    wp: &WalkParams,
    kernel_velocity: bool,
) -> Result<EnsembleResult> {
    wp.validate()?;
    if n_spots == 0 {
        return Err(SfrError::invalid("n_spots", n_spots, "an integer >= 1"));
    }
    let g = dom.grid;
    let n = g.len();
    let max_sub = wp.max_steps.saturating_mul(wp.substeps);
    let stepper = Stepper::new(dom, wp.substeps);
    let totals = Mutex::new(Totals {
        visits: vec![0; n],
        sx: vec![0; g.ny * (g.nx + 1)],
        sy: vec![0; (g.ny + 1) * g.nx],
        kx: vec![0; if kernel_velocity { n } else { 0 }],
        ky: vec![0; if kernel_velocity { n } else { 0 }],
        substeps: 0,
        truncated: 0,
        absorbed: 0,
    });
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
            let (mut subs, mut trunc, mut absd) = (0u64, 0u64, 0u64);
            let lo = b * BATCH;
            let hi = (lo + BATCH).min(n_spots);
            for id in lo..hi {
                let mut rng = Rng::stream(wp.seed, id as u64);
                let ((mut x, mut y), (vertical, f, sign)) = dom.sample_source_face(&mut rng);
                if vertical {
                    sc.sx[f] += sign;
                } else {
                    sc.sy[f] += sign;
                }
                let mut alive = true;
                let mut k = 0usize;
                while k < max_sub {
                    k += 1;
                    let Scratch { sx, sy, kx, ky, .. } = sc;
                    let mut on_seg = |s: Segment| {
                        deposit_crossings(&g, &s, sx, sy, dom.periodic_x);
                        if kernel_velocity {
                            deposit_kernel(dom, &s, kx, ky);
                        }
                    };
                    let mut occ = None;
                    let mv = stepper.step(&mut rng, x, y, &mut on_seg, &mut occ);
                    if let Some((ox, oy, w)) = occ {
                        sc.visits[dom.cell_of(ox, oy)] += w;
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
        },
    );
    crate::cancel::check()?;
    let t = totals.into_inner().unwrap_or_else(|p| p.into_inner());
    let rate = dom.free_volume_rate();
    let per = rate / n_spots as f64;
    let area = g.h * g.h;
    let dt_sub = 1.0 / wp.substeps as f64;
    let rho: Vec<f64> = t.visits.iter().map(|&c| per * (c as f64 / FIXED) * dt_sub / area).collect();
    let conv = |v: &[i128], norm: Option<&[f64]>| -> Vec<f64> {
        v.iter()
            .enumerate()
            .map(|(k, &s)| {
                let base = -per * (s as f64 / FIXED);
                match norm {
                    None => base / area,
                    Some(nv) => {
                        if nv[k] > 1e-9 {
                            base / nv[k]
                        } else {
                            0.0
                        }
                    }
                }
            })
            .collect()
    };
    let fc = |v: &[i128]| -> Vec<f64> { v.iter().map(|&s| -per * (s as f64 / FIXED) / g.h).collect() };
    let faces = FaceVelocity { ux: fc(&t.sx), uy: fc(&t.sy) };
    let u_star = faces.cell_centred(&g);
    let u = if kernel_velocity {
        (conv(&t.kx, Some(&dom.norm)), conv(&t.ky, Some(&dom.norm)))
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
    let n = g.len();
    let stepper = Stepper::new(dom, wp.substeps);
    let totals = Mutex::new(Totals {
        visits: vec![0; n],
        sx: vec![0; g.ny * (g.nx + 1)],
        sy: vec![0; (g.ny + 1) * g.nx],
        kx: Vec::new(),
        ky: Vec::new(),
        substeps: 0,
        truncated: 0,
        absorbed: 0,
    });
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
                    let Scratch { sx, sy, .. } = sc;
                    let mut on_seg = |s: Segment| {
                        if acc {
                            deposit_crossings(&g, &s, sx, sy, dom.periodic_x);
                        }
                    };
                    let mut occ = None;
                    let mv = stepper.step(&mut rng, x, y, &mut on_seg, &mut occ);
                    subs += 1;
                    if acc {
                        if let Some((ox, oy, w)) = occ {
                            sc.visits[dom.cell_of(ox, oy)] += w;
                        }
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
    })
}

// ---------------------------------------------------------------------------------------
// Time-stepped drain with tracer particles

/// Parameters of the time-stepped simulation with tracers.
#[derive(Debug, Clone, PartialEq)]
pub struct DrainParams {
    /// Spot steps to simulate.
    pub steps: usize,
    /// Substeps per step, in `[1, 1024]`.
    pub substeps: usize,
    /// Spot free volume `V_s` (d², > 0): a spot moving by `ΔX` displaces a tracer at
    /// its centre by `V_s w(0) ΔX` (disk: `4 V_s/(π L_s²)` of `ΔX`).
    pub spot_volume: f64,
    /// Initial tracer positions `(x, y)` (d), inside the domain.
    pub tracers: Vec<(f64, f64)>,
    /// Record positions every this many steps (>= 1), and at step 0.
    pub record_every: usize,
    /// Seed.
    pub seed: u64,
}

/// Output of [`run_drain`].
#[derive(Debug, Clone)]
pub struct DrainResult {
    /// Times of the recorded frames (in dt).
    pub times: Vec<f64>,
    /// Tracer positions per frame: `frames × tracers × 2`, flat.
    pub positions: Vec<f64>,
    /// Step at which each tracer left through a void face (orifice), or `None`.
    pub exit_step: Vec<Option<usize>>,
    /// Spot positions at each frame (`(x, y)` pairs, flat) and their counts.
    pub spots: Vec<Vec<f64>>,
    /// Spots created per dt, `r = V_s r / V_s`.
    pub creation_rate: f64,
    /// Spots created in total.
    pub created: u64,
}

struct Spot {
    x: f64,
    y: f64,
    rng: Rng,
    segs: Vec<Segment>,
    alive: bool,
}

/// Spots are created at the sources at the steady rate `r = V_s r / V_s` (deterministic
/// cumulative count: `floor(r t)` spots by time `t`, each with its own stream keyed by its
/// creation index), all alive spots take each substep together, and every tracer is then
/// displaced by the influence rule of the module docs, evaluated at its position at the
/// start of the substep. Tracers that cross a void face (orifice) stop and are flagged;
/// at walls they are clamped. The spot population starts empty: the density wave that
/// fills the silo after the orifice opens (the paper's §III.C) is part of the result.
pub fn run_drain(dom: &SpotDomain, p: &DrainParams) -> Result<DrainResult> {
    if p.substeps == 0 || p.substeps > MAX_SUBSTEPS {
        return Err(SfrError::invalid("substeps", p.substeps, format!("an integer in [1, {MAX_SUBSTEPS}]")));
    }
    positive("spot_volume", p.spot_volume)?;
    if p.record_every == 0 {
        return Err(SfrError::invalid("record_every", p.record_every, "an integer >= 1"));
    }
    if p.steps > 10_000_000 {
        return Err(SfrError::invalid("steps", p.steps, "at most 10^7"));
    }
    for &(x, y) in &p.tracers {
        finite("tracer x", x)?;
        finite("tracer y", y)?;
        if !dom.contains(x, y) {
            return Err(SfrError::invalid("tracer", format!("({x}, {y})"), "positions inside the domain"));
        }
    }
    let rate = dom.free_volume_rate() / p.spot_volume;
    if !(rate.is_finite() && rate < 1e7) {
        return Err(SfrError::invalid(
            "spot_volume",
            p.spot_volume,
            "large enough that fewer than 10^7 spots are created per step",
        ));
    }
    let stepper = Stepper::new(dom, p.substeps);
    let ls = dom.spot_size;
    let (reach, amp) = match dom.kernel {
        Kernel::Disk => (0.5 * ls, 4.0 / (std::f64::consts::PI * ls * ls)),
        Kernel::Gaussian => (GAUSSIAN_CUTOFF * ls, 2.0 / (std::f64::consts::PI * ls * ls)),
    };
    let gauss = matches!(dom.kernel, Kernel::Gaussian);
    // bucket grid of segment midpoints, bucket side = reach
    let bx0 = dom.xmin() - reach;
    let by0 = dom.ymin() - reach;
    let nbx = (((dom.xmax() - dom.xmin()) / reach).ceil() as usize + 3).max(1);
    let nby = (((dom.ymax() - dom.ymin()) / reach).ceil() as usize + 3).max(1);
    let bucket = |x: f64, y: f64| -> (usize, usize) {
        let i = (((x - bx0) / reach).floor().max(0.0) as usize).min(nbx - 1);
        let j = (((y - by0) / reach).floor().max(0.0) as usize).min(nby - 1);
        (i, j)
    };
    let mut spots: Vec<Spot> = Vec::new();
    let mut tracers = p.tracers.clone();
    let mut exit_step: Vec<Option<usize>> = vec![None; tracers.len()];
    let mut times = vec![0.0];
    let mut positions: Vec<f64> = tracers.iter().flat_map(|&(x, y)| [x, y]).collect();
    let mut frames_spots = vec![Vec::new()];
    let mut created: u64 = 0;
    let n = p.substeps as f64;
    let mut heads: Vec<usize> = vec![usize::MAX; nbx * nby];
    let mut next: Vec<usize> = Vec::new();
    let mut flat: Vec<Segment> = Vec::new();
    crate::cancel::progress_start(p.steps as u64);
    for step in 0..p.steps {
        crate::cancel::check()?;
        crate::cancel::progress_add(1);
        for sub in 0..p.substeps {
            let t1 = step as f64 + (sub + 1) as f64 / n;
            let target = (rate * t1).floor() as u64;
            while created < target {
                let mut rng = Rng::stream(p.seed, created);
                let (x, y) = dom.sample_source(&mut rng);
                spots.push(Spot { x, y, rng, segs: Vec::new(), alive: true });
                created += 1;
            }
            spots.par_iter_mut().for_each(|s| {
                s.segs.clear();
                let segs = &mut s.segs;
                let mut on_seg = |g: Segment| segs.push(g);
                match stepper.step(&mut s.rng, s.x, s.y, &mut on_seg, &mut None) {
                    Move::Alive(x, y) => {
                        s.x = x;
                        s.y = y;
                    }
                    Move::Absorbed => s.alive = false,
                }
            });
            flat.clear();
            for s in &spots {
                flat.extend_from_slice(&s.segs);
            }
            spots.retain(|s| s.alive);
            heads.iter_mut().for_each(|h| *h = usize::MAX);
            next.clear();
            next.resize(flat.len(), usize::MAX);
            // insert in reverse so that each bucket lists segments in creation order
            for k in (0..flat.len()).rev() {
                let s = &flat[k];
                let (i, j) = bucket(0.5 * (s.a.0 + s.b.0), 0.5 * (s.a.1 + s.b.1));
                let b = j * nbx + i;
                next[k] = heads[b];
                heads[b] = k;
            }
            let moves: Vec<(f64, f64)> = tracers
                .par_iter()
                .zip(exit_step.par_iter())
                .map(|(&(x, y), ex)| {
                    if ex.is_some() {
                        return (0.0, 0.0);
                    }
                    let (bi, bj) = bucket(x, y);
                    let (mut sx, mut sy) = (0.0, 0.0);
                    for jj in bj.saturating_sub(1)..=(bj + 1).min(nby - 1) {
                        for ii in bi.saturating_sub(1)..=(bi + 1).min(nbx - 1) {
                            let mut k = heads[jj * nbx + ii];
                            while k != usize::MAX {
                                let s = &flat[k];
                                let (mx, my) = (0.5 * (s.a.0 + s.b.0), 0.5 * (s.a.1 + s.b.1));
                                let r2 = (x - mx).powi(2) + (y - my).powi(2);
                                if r2 <= reach * reach {
                                    let w = if gauss { amp * (-2.0 * r2 / (ls * ls)).exp() } else { amp };
                                    sx += w * (s.b.0 - s.a.0);
                                    sy += w * (s.b.1 - s.a.1);
                                }
                                k = next[k];
                            }
                        }
                    }
                    let nrm = dom.interp(&dom.norm, x, y).max(1e-9);
                    (-p.spot_volume * sx / nrm, -p.spot_volume * sy / nrm)
                })
                .collect();
            for (k, ((tr, ex), mv)) in tracers.iter_mut().zip(exit_step.iter_mut()).zip(&moves).enumerate() {
                let _ = k;
                if ex.is_some() {
                    continue;
                }
                let (x, y) = (tr.0 + mv.0, tr.1 + mv.1);
                if !dom.contains(x, y) {
                    // leaving through a void (non-wall) face ends the track; walls clamp
                    let (cx, cy) = (x.clamp(dom.xmin(), dom.xmax()), y.clamp(dom.ymin(), dom.ymax()));
                    let through_void = (y < dom.ymin()
                        && !matches!(dom.bcs.bottom[dom.cell_of(cx, cy) % dom.grid.nx], FaceBc::Wall))
                        || (y > dom.ymax() && !matches!(dom.bcs.top[dom.cell_of(cx, cy) % dom.grid.nx], FaceBc::Wall));
                    *tr = (cx, cy);
                    if through_void {
                        *ex = Some(step);
                    }
                } else {
                    *tr = (x, y);
                }
            }
        }
        if (step + 1) % p.record_every == 0 {
            times.push((step + 1) as f64);
            positions.extend(tracers.iter().flat_map(|&(x, y)| [x, y]));
            frames_spots.push(spots.iter().flat_map(|s| [s.x, s.y]).collect());
        }
    }
    Ok(DrainResult { times, positions, exit_step, spots: frames_spots, creation_rate: rate, created })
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::presets::solve_silo;

    fn small() -> SiloParams {
        SiloParams { width: 16.0, height: 16.0, orifice: 4.0, cell: 0.5, ..Default::default() }
    }

    #[test]
    fn rng_streams_are_uniform_and_normal() {
        let mut r = Rng::stream(7, 3);
        let n = 200_000;
        let (mut m, mut v, mut m4) = (0.0, 0.0, 0.0);
        for _ in 0..n {
            let z = r.normal();
            m += z;
            v += z * z;
            m4 += z * z * z * z;
        }
        let (m, v, m4) = (m / n as f64, v / n as f64, m4 / n as f64);
        assert!(m.abs() < 5.0 / (n as f64).sqrt(), "{m}");
        assert!((v - 1.0).abs() < 5.0 * (2.0 / n as f64).sqrt(), "{v}");
        assert!((m4 - 3.0).abs() < 5.0 * (96.0 / n as f64).sqrt(), "{m4}");
        let a: Vec<u64> = (0..4).map(|_| Rng::stream(7, 3).next_u64()).collect();
        assert!(a.iter().all(|&x| x == a[0]));
        assert_ne!(Rng::stream(7, 3).next_u64(), Rng::stream(7, 4).next_u64());
        assert_ne!(Rng::stream(7, 3).next_u64(), Rng::stream(8, 3).next_u64());
    }

    /// Free walk (no boundary reached) has mean L_s d and variance L_s² per axis per step.
    #[test]
    fn step_moments_match_the_spot_equation() {
        let g = Grid::new(400, 400, 1.0, -200.0, -200.0).unwrap();
        let mut bcs = Boundaries::uniform(&g, FaceBc::Dirichlet(0.0));
        bcs.bottom[0] = FaceBc::Flux(1.0);
        let dx = vec![0.6; g.len()];
        let dy = vec![0.8; g.len()];
        let dom = SpotDomain::new(g, dx, dy, bcs, 3.0, Kernel::Disk).unwrap();
        let st = Stepper::new(&dom, 4);
        let mut rng = Rng::stream(1, 1);
        let n = 100_000;
        let (mut sx, mut sy, mut sxx, mut syy, mut sxy) = (0.0, 0.0, 0.0, 0.0, 0.0);
        for _ in 0..n {
            let (mut x, mut y) = (0.0, 0.0);
            for _ in 0..4 {
                match st.step(&mut rng, x, y, &mut |_s| {}, &mut None) {
                    Move::Alive(a, b) => {
                        x = a;
                        y = b;
                    }
                    Move::Absorbed => panic!("absorbed far from the faces"),
                }
            }
            sx += x;
            sy += y;
            sxx += x * x;
            syy += y * y;
            sxy += x * y;
        }
        let nf = n as f64;
        let (mx, my) = (sx / nf, sy / nf);
        let (vx, vy, cxy) = (sxx / nf - mx * mx, syy / nf - my * my, sxy / nf - mx * my);
        let se = 3.0 / nf.sqrt();
        assert!((mx - 1.8).abs() < 5.0 * se && (my - 2.4).abs() < 5.0 * se, "{mx} {my}");
        let sev = 9.0 * (2.0 / nf).sqrt();
        assert!(
            (vx - 9.0).abs() < 5.0 * sev && (vy - 9.0).abs() < 5.0 * sev && cxy.abs() < 5.0 * sev,
            "{vx} {vy} {cxy}"
        );
    }

    /// Wall rule: reflection keeps walkers inside; source rule: the walk starts on the
    /// source face; with walls all round except an absorbing top every walk is absorbed
    /// through the top.
    #[test]
    fn wall_and_source_rules() {
        let p = small();
        let dom = SpotDomain::silo(&p).unwrap();
        let st = Stepper::new(&dom, 2);
        for id in 0..2000u64 {
            let mut rng = Rng::stream(5, id);
            let (mut x, mut y) = dom.sample_source(&mut rng);
            assert!(y == 0.0 && x.abs() <= 0.5 * p.orifice, "source point ({x}, {y})");
            let mut left_top = false;
            for _ in 0..100_000 {
                let mut segs = Vec::new();
                match st.step(&mut rng, x, y, &mut |s| segs.push(s), &mut None) {
                    Move::Alive(a, b) => {
                        assert!(dom.contains(a, b), "escaped to ({a}, {b})");
                        x = a;
                        y = b;
                    }
                    Move::Absorbed => {
                        // the last segment ends on the top face (or the bridge fired near it)
                        let e = segs.last().map(|s| s.b).unwrap_or((x, y));
                        assert!(e.1 > p.height - 6.0 * 3.0 / 2f64.sqrt(), "absorbed at y = {}", e.1);
                        left_top = true;
                        break;
                    }
                }
                for s in &segs {
                    assert!(dom.contains(s.a.0, s.a.1) && dom.contains(s.b.0, s.b.1));
                }
            }
            assert!(left_top);
        }
    }

    /// Bit-identical results at 1 and 2 threads.
    #[test]
    fn deterministic_across_thread_counts() {
        let dom = SpotDomain::silo(&small()).unwrap();
        let wp = WalkParams { seed: 11, ..Default::default() };
        let run = |t: usize| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(t)
                .build()
                .unwrap()
                .install(|| run_ensemble(&dom, 3 * BATCH + 17, &wp, true).unwrap())
        };
        let (a, b) = (run(1), run(2));
        assert_eq!(a.rho, b.rho);
        assert_eq!(a.u_star, b.u_star);
        assert_eq!(a.u, b.u);
        assert_eq!(a.substeps, b.substeps);
        let c = run_ensemble(&dom, 3 * BATCH + 17, &WalkParams { seed: 12, ..wp }, false).unwrap();
        assert_ne!(a.rho, c.rho);
    }

    /// Mass balance of the walks: the binned mean displacement through every horizontal
    /// section is the orifice outflow w_o (up to the statistical error), and the spot
    /// density converges to the continuum's.
    #[test]
    fn silo_matches_continuum() {
        let p = small();
        let dom = SpotDomain::silo(&p).unwrap();
        let cont = solve_silo(&p).unwrap();
        let r = run_ensemble(&dom, 20_000, &WalkParams { seed: 3, substeps: 8, ..Default::default() }, true).unwrap();
        assert_eq!(r.truncated, 0);
        // measured: rho 0.036, u_y 0.016 (noise ~ N^-1/2 plus an O(1/substeps) bias in u)
        let e_rho = relative_l2(&r.rho, &cont.rho, &[]).unwrap();
        let e_u = relative_l2(&r.u.1, &cont.u.1, &[]).unwrap();
        assert!(e_rho < 0.06, "rho error {e_rho}");
        assert!(e_u < 0.04, "u error {e_u}");
        let g = r.grid;
        // every walk enters through the orifice and leaves through the top: the net
        // face crossings telescope, so u* is divergence-free in every cell to round-off
        let umax = r.faces.uy.iter().fold(0.0f64, |a, b| a.max(b.abs()));
        assert!(r.faces.divergence(&g).iter().all(|d| d.abs() < 1e-9 * umax));
        // and carries the outflow w_o through every section (up to the statistics)
        for f in r.faces.section_fluxes(&g) {
            assert!((f + p.orifice).abs() < 0.02 * p.orifice, "section flux {f}");
        }
    }

    /// Shear geometry: the heap as a periodic layer. The stationary spot density decays
    /// into the depth with the paper's length `lambda` (4.58 d at L_s = 3 d, phi = 30°),
    /// matches the 1D continuum profile, and the tangential flux obeys
    /// `u*_t = -L_s d_t rho` row by row; the normal flux vanishes (zero-flux ends).
    #[test]
    fn heap_layer_matches_continuum() {
        let (depth, width, cell) = (12.0, 6.0, 0.5);
        let dom = SpotDomain::heap(30.0, 3.0, depth, width, cell).unwrap();
        let r =
            run_stationary(&dom, 4000, 60, 200, &WalkParams { substeps: 2, seed: 1, ..Default::default() }).unwrap();
        assert_eq!(r.absorbed, 0);
        let g = r.grid;
        let rows: Vec<f64> =
            (0..g.ny).map(|j| (0..g.nx).map(|i| r.rho[g.idx(i, j)]).sum::<f64>() / g.nx as f64).collect();
        let ux: Vec<f64> =
            (0..g.ny).map(|j| (0..g.nx).map(|i| r.u_star.0[g.idx(i, j)]).sum::<f64>() / g.nx as f64).collect();
        // depth of row j (from the surface): depth - (j + 1/2) h
        let (prof, lam_c) =
            crate::oned::heap(30.0, 3.0, depth, cell, crate::spot::FluxScheme::ScharfetterGummel).unwrap();
        let mc: Vec<f64> = (0..g.ny).rev().map(|j| rows[j]).collect();
        let s_mc: Vec<f64> = (0..g.ny).rev().map(|j| -g.yc(j)).collect();
        let lam = crate::oned::fit_decay(&s_mc, &mc).unwrap();
        let lam_exact = crate::oned::heap_decay_length(30.0, 3.0).unwrap();
        assert!((lam - lam_exact).abs() < 0.05 * lam_exact, "lambda MC {lam} exact {lam_exact} 1D {lam_c}");
        let cont = &prof.rho[1..=g.ny];
        let (a, b): (f64, f64) = (mc.iter().sum(), cont.iter().sum());
        let shape_mc: Vec<f64> = mc.iter().map(|v| v / a).collect();
        let shape_c: Vec<f64> = cont.iter().map(|v| v / b).collect();
        let e = relative_l2(&shape_mc, &shape_c, &[]).unwrap();
        assert!(e < 0.03, "heap rho shape error {e}");
        // tangential flux: the depth integral is exact in expectation (the x motion is
        // free); row by row, crossings are binned by the straight chord of the substep,
        // which shifts them away from the reflecting faces within ~sigma = L_s/sqrt(n)
        // (measured: rows 1 h from a face 0.5-0.6, bulk 0.97-1.07 at n = 2)
        let dxh = dom.dx[0];
        let total: f64 = ux.iter().sum::<f64>() / (-3.0 * dxh * rows.iter().sum::<f64>());
        assert!((total - 1.0).abs() < 0.03, "integrated u*_x / (-L_s d_x rho) = {total}");
        let sigma = 3.0 / 2f64.sqrt();
        for j in 0..g.ny {
            let dist = (g.yc(j) + depth).min(-g.yc(j));
            if dist > 1.5 * sigma && rows[j] > 0.1 * rows[g.ny - 1] {
                let ratio = ux[j] / (-3.0 * dxh * rows[j]);
                assert!((ratio - 1.0).abs() < 0.12, "row {j}: u*_x / (-L_s d_x rho) = {ratio}");
            }
        }
        let jy_max = r.faces.uy.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let jx_max = r.faces.ux.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        assert!(jy_max < 0.1 * jx_max, "normal flux {jy_max} vs tangential {jx_max}");
        println!("heap: lambda MC {lam:.3} exact {lam_exact:.3} 1D fit {lam_c:.3}; rho shape L2 {e:.4}; integrated flux ratio {total:.4}");
    }

    #[test]
    fn bad_parameters() {
        let dom = SpotDomain::silo(&small()).unwrap();
        assert!(matches!(
            run_ensemble(&dom, 0, &WalkParams::default(), false),
            Err(SfrError::InvalidParameter { name: "n_spots", .. })
        ));
        assert!(matches!(
            run_ensemble(&dom, 10, &WalkParams { substeps: 0, ..Default::default() }, false),
            Err(SfrError::InvalidParameter { name: "substeps", .. })
        ));
        let dp = DrainParams { steps: 1, substeps: 1, spot_volume: -1.0, tracers: vec![], record_every: 1, seed: 0 };
        assert!(matches!(run_drain(&dom, &dp), Err(SfrError::InvalidParameter { name: "spot_volume", .. })));
        let dp = DrainParams { spot_volume: 0.2, tracers: vec![(0.0, -1.0)], ..dp };
        assert!(matches!(run_drain(&dom, &dp), Err(SfrError::InvalidParameter { name: "tracer", .. })));
        let sp = SiloParams { source: BoundaryKind::SourceDensity(1.0), ..small() };
        assert!(matches!(SpotDomain::silo(&sp), Err(SfrError::InvalidParameter { name: "source", .. })));
        let g = Grid::new(4, 4, 1.0, 0.0, 0.0).unwrap();
        let z = vec![0.0; 16];
        let walls = Boundaries::uniform(&g, FaceBc::Wall);
        assert!(matches!(
            SpotDomain::new(g, z.clone(), z.clone(), walls, 3.0, Kernel::Disk),
            Err(SfrError::Singular(_))
        ));
    }

    #[test]
    fn drain_is_deterministic_and_tracers_fall() {
        let p = small();
        let dom = SpotDomain::silo(&p).unwrap();
        let tracers: Vec<(f64, f64)> = (0..40).map(|k| (-4.0 + 0.2 * k as f64, 6.0)).collect();
        let dp = DrainParams { steps: 30, substeps: 2, spot_volume: 0.3, tracers, record_every: 10, seed: 9 };
        let run = |t: usize| {
            rayon::ThreadPoolBuilder::new().num_threads(t).build().unwrap().install(|| run_drain(&dom, &dp).unwrap())
        };
        let (a, b) = (run(1), run(2));
        assert_eq!(a.positions, b.positions);
        assert_eq!(a.times, vec![0.0, 10.0, 20.0, 30.0]);
        let nt = dp.tracers.len();
        let last = &a.positions[3 * 2 * nt..];
        let mean_dy: f64 = (0..nt).map(|k| last[2 * k + 1] - 6.0).sum::<f64>() / nt as f64;
        assert!(mean_dy < -0.5, "tracers above the orifice must fall: {mean_dy}");
    }
}
