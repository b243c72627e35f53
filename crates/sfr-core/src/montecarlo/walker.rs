//! One walker: the substep rule, the wall and outflow rules, and the Brownian-bridge
//! corrections near boundaries.

use super::rng::Rng;
use super::spot_domain::{Side, SpotDomain};
use super::{InfluenceRule, MAX_SUBSTEPS};
use crate::error::{Result, SfrError};
use crate::mesh::{Grid, WalkerRule};

/// Parameters of the walk.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WalkParams {
    /// Substeps per spot step, in `[1, 1024]`.
    pub substeps: usize,
    /// Largest number of spot steps per walk, >= 1.
    pub max_steps: usize,
    /// Seed of the random streams.
    pub seed: u64,
    /// Where the influence function is evaluated along each substep (the particle
    /// velocity `u` only).
    pub rule: InfluenceRule,
}

impl Default for WalkParams {
    fn default() -> Self {
        WalkParams { substeps: 4, max_steps: 100_000, seed: 0, rule: InfluenceRule::Stratonovich }
    }
}

impl WalkParams {
    pub(super) fn validate(&self) -> Result<()> {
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
pub(super) enum Move {
    Alive(f64, f64),
    Absorbed,
}

/// The substep rule of a run, with what every substep reads precomputed (bit-identical
/// to evaluating it from the domain each time).
pub(super) struct Stepper<'a> {
    dom: &'a SpotDomain,
    drift_len: f64,
    sigma: f64,
    /// `sigma²`, the variance per axis of a substep.
    s2: f64,
    /// `6 sigma`: no boundary rule acts on a free path whose both ends are farther than
    /// this from a face (the largest reach of [`Stepper::axis`]).
    reach: f64,
    /// The drift interleaved per cell (`[dx, dy]`), one read per bilinear corner.
    drift: Vec<[f64; 2]>,
    /// Cell lookups of the grid (divisions by `h` exact as multiplications when exact).
    cells: CellMap,
    /// `(x0, x1, y0, y1)`: the rectangle.
    bounds: (f64, f64, f64, f64),
    /// `x1` and `y1` pulled just inside, as [`inside`] does.
    upper_in: (f64, f64),
    /// No periodic rule on the x (left/right) and y (bottom/top) faces: a substep far
    /// from both faces of an axis skips the rule lookup and [`Stepper::axis`].
    far_ok: (bool, bool),
}

/// `v.floor()`, bit-identical (`-0.0` stays `-0.0`), without the libm call the baseline
/// x86-64 target makes of it.
#[inline]
pub(super) fn floor(v: f64) -> f64 {
    if v.abs() < 4.0e15 {
        // truncation towards zero, one less for negative non-integers
        let t = v as i64 as f64;
        if t == v {
            v
        } else if t > v {
            t - 1.0
        } else {
            t
        }
    } else {
        v.floor()
    }
}

/// Positions to cell coordinates on a grid: `(v - origin) / h`, as a multiplication by
/// `1/h` when `h` is a power of two (then exact, so bit-identical to the division).
#[derive(Debug, Clone, Copy)]
pub(super) struct CellMap {
    pub(super) x0: f64,
    pub(super) y0: f64,
    pub(super) h: f64,
    inv_h: f64,
    exact: bool,
    pub(super) nx: usize,
    pub(super) ny: usize,
}

impl CellMap {
    pub(super) fn new(g: &Grid) -> Self {
        let inv_h = 1.0 / g.h;
        // 1/h exact and a power of two: x * (1/h) == x / h for every x (barring subnormals,
        // which cell coordinates of a valid grid never are)
        let exact = g.h.is_finite() && inv_h.is_finite() && (g.h.to_bits() & ((1u64 << 52) - 1)) == 0;
        CellMap { x0: g.x0, y0: g.y0, h: g.h, inv_h, exact, nx: g.nx, ny: g.ny }
    }

    /// `v / h`.
    #[inline]
    pub(super) fn per_h(&self, v: f64) -> f64 {
        if self.exact {
            v * self.inv_h
        } else {
            v / self.h
        }
    }

    /// Column of `x` (clamped into the grid).
    #[inline]
    pub(super) fn col(&self, x: f64) -> usize {
        // `as usize` truncates (= floor for v >= 0) and saturates: floor().max(0.0) as usize
        (self.per_h(x - self.x0).max(0.0) as usize).min(self.nx - 1)
    }

    /// Row of `y` (clamped into the grid).
    #[inline]
    pub(super) fn row(&self, y: f64) -> usize {
        (self.per_h(y - self.y0).max(0.0) as usize).min(self.ny - 1)
    }

    /// Flat index of the cell containing `(x, y)` (clamped into the grid).
    #[inline]
    pub(super) fn cell(&self, x: f64, y: f64) -> usize {
        self.row(y) * self.nx + self.col(x)
    }

    /// Bilinear interpolation weights of the cell-centred fields at `(x, y)` (constant
    /// beyond the outer centres): the lower-left corner's flat index and `(tx, ty)`.
    #[inline]
    pub(super) fn bilinear(&self, x: f64, y: f64) -> (usize, f64, f64) {
        let fx = (self.per_h(x - self.x0) - 0.5).clamp(0.0, (self.nx - 1) as f64);
        let fy = (self.per_h(y - self.y0) - 0.5).clamp(0.0, (self.ny - 1) as f64);
        // fx, fy >= 0: truncation is the floor
        let i0 = (fx as i64 as usize).min(self.nx - 2);
        let j0 = (fy as i64 as usize).min(self.ny - 2);
        (j0 * self.nx + i0, fx - i0 as f64, fy - j0 as f64)
    }
}

/// Bilinear combination of the four corner values `(a, b; c, d)` (lower row first).
#[inline]
pub(super) fn blend(tx: f64, ty: f64, a: f64, b: f64, c: f64, d: f64) -> f64 {
    (1.0 - ty) * ((1.0 - tx) * a + tx * b) + ty * ((1.0 - tx) * c + tx * d)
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
pub(super) fn inside(v: f64, lo: f64, hi: f64) -> f64 {
    v.clamp(lo, hi - 1e-9 * (1.0 + hi.abs()))
}

/// Which boundary treatment a substep needs on one axis.
#[derive(Clone, Copy)]
pub(super) enum Mode {
    /// Sample the path's fate: `None` if absorbed.
    Kill,
    /// Return the survival probability instead of killing (occupation weights).
    Weight,
}

impl<'a> Stepper<'a> {
    pub(super) fn new(dom: &'a SpotDomain, substeps: usize) -> Self {
        let n = substeps as f64;
        let sigma = dom.spot_size / n.sqrt();
        let s2 = sigma * sigma;
        let (x1, y1) = (dom.xmax(), dom.ymax());
        let pulled = |hi: f64| hi - 1e-9 * (1.0 + hi.abs());
        let (px, py) = dom.periodic_rules();
        Stepper {
            dom,
            drift_len: dom.spot_size / n,
            sigma,
            s2,
            reach: 6.0 * s2.sqrt(),
            drift: dom.dx.iter().zip(&dom.dy).map(|(&a, &b)| [a, b]).collect(),
            cells: CellMap::new(&dom.grid),
            bounds: (dom.xmin(), x1, dom.ymin(), y1),
            upper_in: (pulled(x1), pulled(y1)),
            far_ok: (!px, !py),
        }
    }

    /// The cell lookups of the grid.
    pub(super) fn cells(&self) -> &CellMap {
        &self.cells
    }

    /// The bilinearly interpolated drift at `(x, y)` ([`SpotDomain::interp`] of both
    /// components).
    #[inline(always)]
    fn drift_at(&self, x: f64, y: f64) -> (f64, f64) {
        let (k, tx, ty) = self.cells.bilinear(x, y);
        let nx = self.cells.nx;
        let (a, b, c, d) = (self.drift[k], self.drift[k + 1], self.drift[k + nx], self.drift[k + nx + 1]);
        (blend(tx, ty, a[0], b[0], c[0], d[0]), blend(tx, ty, a[1], b[1], c[1], d[1]))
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
    pub(super) fn step(
        &self,
        rng: &mut Rng,
        x: f64,
        y: f64,
        seg: &mut impl FnMut(Segment),
        occ: &mut Option<(f64, f64, f64)>,
    ) -> Move {
        let d = self.dom;
        let (d0x, d0y) = self.drift_at(x, y);
        let (mx, my) = (x + 0.5 * self.drift_len * d0x, y + 0.5 * self.drift_len * d0y);
        let (dmx, dmy) = self.drift_at(mx, my);
        let g1 = rng.normal();
        let g2 = rng.normal();
        let (bx, by) = (x + self.drift_len * dmx + self.sigma * g1, y + self.drift_len * dmy + self.sigma * g2);
        let s2 = self.s2;
        let (x0, x1, y0, y1) = self.bounds;
        // occupation: the free bridge at a uniform time, mapped like the path on [0, tau]
        let tau = rng.uniform();
        let sb = self.sigma * (tau * (1.0 - tau)).sqrt();
        let (z1, z2) = (rng.normal(), rng.normal());
        let (qx, qy) = (x + tau * (bx - x) + sb * z1, y + tau * (by - y) + sb * z2);
        // an axis whose start, occupation point and end are all beyond the reach of both
        // faces: `axis` would skip both faces (no random numbers, weight 1), so skip it
        let r = self.reach;
        let far = |lo: f64, hi: f64, a: f64, q: f64, b: f64| {
            a - lo > r && q - lo > r && b - lo > r && hi - a > r && hi - q > r && hi - b > r
        };
        let far_x = self.far_ok.0 && far(x0, x1, x, qx, bx);
        let far_y = self.far_ok.1 && far(y0, y1, y, qy, by);
        // the rules of the faces, looked up at the substep's midpoint along them
        let (rl, rr) = if far_x {
            (WalkerRule::Reflect, WalkerRule::Reflect) // not read
        } else {
            let cy = (0.5 * (y + by)).clamp(y0, y1);
            (d.rule(Side::Left, cy), d.rule(Side::Right, cy))
        };
        let (rb, rt) = if far_y {
            (WalkerRule::Reflect, WalkerRule::Reflect) // not read
        } else {
            let cx = (0.5 * (x + bx)).clamp(x0, x1);
            (d.rule(Side::Bottom, cx), d.rule(Side::Top, cx))
        };
        let (xin, yin) = self.upper_in;
        // the four calls in a fixed order (the random numbers they draw)
        let (ox, wx, _) = if far_x {
            (Some(qx.clamp(x0, xin)), 1.0, f64::NAN)
        } else {
            self.axis(rng, x0, x1, rl, rr, x, qx, s2 * tau, Mode::Weight)
        };
        let (oy, wy, _) = if far_y {
            (Some(qy.clamp(y0, yin)), 1.0, f64::NAN)
        } else {
            self.axis(rng, y0, y1, rb, rt, y, qy, s2 * tau, Mode::Weight)
        };
        *occ = match (ox, oy) {
            (Some(a), Some(b)) if wx * wy > 0.0 => Some((a, b, wx * wy)),
            _ => None,
        };
        let (ex, _, fxk) = if far_x {
            (Some(bx.clamp(x0, xin)), 1.0, f64::NAN)
        } else {
            self.axis(rng, x0, x1, rl, rr, x, bx, s2, Mode::Kill)
        };
        let (ey, _, fyk) = if far_y {
            (Some(by.clamp(y0, yin)), 1.0, f64::NAN)
        } else {
            self.axis(rng, y0, y1, rb, rt, y, by, s2, Mode::Kill)
        };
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
