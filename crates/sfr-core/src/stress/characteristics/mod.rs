//! The method of characteristics (Sokolovskii) for Mohr–Coulomb limit-state stresses
//! with a uniform body force.
//!
//! Conventions (theory §1–2): `y` up, compression positive, lengths in grain diameters
//! `d`, stresses in units of `f_g d`, body force in units of `f_g` (gravity is
//! `(0, -1)`), angles in **radians** inside this module. The unknowns are the
//! Sokolovskii variables `(p, psi)`, `sigma = p (I + sin(phi) R(2 psi))`.
//!
//! Two families of characteristics (= slip lines):
//! - **α lines**, direction `psi - eps`, along which
//!   `dp - 2 p mu dpsi = F_y (dy - mu dx) + F_x (dx + mu dy)`;
//! - **β lines**, direction `psi + eps`, along which
//!   `dp + 2 p mu dpsi = F_y (dy + mu dx) + F_x (dx - mu dy)`.
//!
//! Node computations (all second order, trapezoidal rule with a predictor–corrector on
//! both the geometry and the coefficient `p` of `dpsi`):
//! - [`Moc::interior`]: intersection of the α line through a known node and the β line
//!   through another;
//! - [`Moc::wall_node`]: a characteristic from a known node meets a straight wall on which
//!   `psi` is fixed by the wall friction angle (mixed problem, [`Wall`]);
//! - [`Moc::traction_node`]: Cauchy data on a loaded free surface ([`SurfaceLoad`]);
//! - [`Moc::fan`]: a centred fan at a singular point, where `psi` jumps and `p` follows
//!   the degenerate characteristic of the wrapping family exactly
//!   (`p exp(∓2 mu psi)` constant).
//!
//! **Axisymmetric frame** ([`Moc::axisymmetric`], theory §9.2 "Method of characteristics"):
//! `x = r >= 0`, `y = z`, and the hoop terms of the equilibrium act as a state-dependent
//! body force, `F_eff = F - ((S_rr - S_thth)/r, S_rz/r)` with `S = p (I + s R(2 psi))` and
//! `S_thth` from the [`HoopClosure`]; both relations above hold with `F_eff`, integrated by
//! the same trapezoidal rule (its values at the step's two ends, the new end's from the
//! predictor–corrector iterate; at a wall node `p` is solved exactly, `F_eff` being linear
//! in `p`). A fan has zero length: unchanged. On the axis (`r = 0`, in practice a smooth
//! [`Wall`] at `x = 0` with inward normal `+x`, `psi = pi/2`) the term is 0/0; a step with
//! one end there takes the value at its other end. The planar frame is the default and
//! computes exactly what it did before.
//!
//! Assemblies: [`lattice::march`] (Cauchy data on a non-characteristic curve, optional
//! centred fans at its two ends and straight walls there: Cauchy and mixed problems),
//! [`goursat::goursat`] (data on one α and one β line). Both return a [`CharMesh`]
//! (node coordinates, `p`, `psi`, family indices, line connectivity, triangles) that
//! [`CharMesh::to_grid`] interpolates onto a Cartesian [`Grid`] with a mask.
//!
//! Crossing characteristics of one family (a forming stress discontinuity, which this
//! solver does not construct) are detected from the sign of the step lengths along each
//! line, and reported as [`SfrError::Solver`] with the location, instead of continuing.
//!
//! The presets ([`crate::presets::stress_fields`]) build the stress geometries used by the spot solver.

#[cfg(test)]
mod axi_tests;
pub mod goursat;
pub mod lattice;
#[cfg(test)]
mod ngamma_tests;
#[cfg(test)]
mod rough_tests;
#[cfg(test)]
mod tests;

use crate::error::{finite, positive, Result, SfrError};
use crate::mesh::{Frame, Grid};
use crate::stress::tensor::{det, normal_ratio, perp, ray_intersection, solve2, unit, Tensor2, Vec2};
use crate::stress::{HoopClosure, MohrCoulomb, StressField};
use std::f64::consts::PI;

/// Maximum number of predictor–corrector iterations per node.
const MAX_ITER: usize = 60;
/// Relative convergence tolerance of the predictor–corrector.
const TOL: f64 = 1e-14;
/// Largest number of mesh nodes an assembly may create.
pub const MAX_NODES: usize = 10_000_000;
/// Largest number of steps of one centred fan.
pub const MAX_FAN_STEPS: usize = 1_000_000;
/// Nodes with `|x|` at most this (d) lie on the axis in the axisymmetric frame.
pub const AXIS_TOL: f64 = 1e-9;

/// One node of the characteristic mesh: position (d) and the Sokolovskii variables
/// (`p` in units of `f_g d`, `psi` in radians, unwrapped continuously over the mesh).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Node {
    /// `x` (d).
    pub x: f64,
    /// `y` (d), up.
    pub y: f64,
    /// Mean stress `p` (units of `f_g d`), `>= 0`.
    pub p: f64,
    /// Major principal stress angle (rad from `+x`).
    pub psi: f64,
}

/// Which family of characteristics.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Family {
    /// Direction `psi - eps`.
    Alpha,
    /// Direction `psi + eps`.
    Beta,
}

/// Branch of a stress boundary condition (theory §2), named after the state of the
/// material (Rankine): **active** = the material is held by the boundary and tends to
/// expand along it (silo fill, Rankine active), **passive** = it is compressed along
/// the boundary (footing neighbourhood, Rankine passive).
///
/// - On a **wall** ([`Wall::new`]): active puts the major stress nearer the wall
///   tangent, passive nearer the wall normal.
/// - On a **free surface** ([`Moc::traction_node`]) the roles swap: active puts the
///   major stress nearer the surface normal (`p = q_s/(1 + s)` on a principal surface,
///   the silo), passive nearer the surface (`p = q_s/(1 - s)`), as in theory §2.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Branch {
    /// Rankine active (see the enum docs).
    Active,
    /// Rankine passive (see the enum docs).
    Passive,
}

impl Branch {
    /// The other branch.
    pub fn flip(self) -> Self {
        match self {
            Branch::Active => Branch::Passive,
            Branch::Passive => Branch::Active,
        }
    }
}

/// `x + k pi` nearest to `reference`.
#[inline]
pub fn unwrap_pi(x: f64, reference: f64) -> f64 {
    x + PI * ((reference - x) / PI).round()
}

/// The `psi` fixed on a boundary with inward normal at angle `alpha` (rad) on which the
/// traction has obliquity `delta` (rad, `|delta| <= phi`; the shear `tau = t·sigma·n`,
/// `t` = `n` turned by +90°, has the sign of `delta`), theory §2, with the **wall**
/// meaning of `branch` (passive = major stress nearer the normal):
/// passive `psi = alpha + sgn (|delta| + D)/2`, active `psi = alpha + sgn (pi + |delta| - D)/2`,
/// `sin D = sin|delta| / sin phi`. Returns `(psi, sigma_n/p)`.
pub fn boundary_psi(mat: &MohrCoulomb, alpha: f64, delta: f64, branch: Branch) -> Result<(f64, f64)> {
    finite("alpha", alpha)?;
    finite("obliquity", delta)?;
    let phi = mat.phi;
    if delta.abs() > phi * (1.0 + 1e-12) {
        return Err(SfrError::invalid(
            "obliquity",
            format!("{} deg", delta.to_degrees()),
            format!("|obliquity| <= phi = {} deg (wall friction angle at most the internal one)", phi.to_degrees()),
        ));
    }
    let d = delta.abs().min(phi);
    let sgn = if delta < 0.0 { -1.0 } else { 1.0 };
    let big_d = (d.sin() / phi.sin()).clamp(-1.0, 1.0).asin();
    let half = match branch {
        Branch::Passive => 0.5 * (d + big_d),
        Branch::Active => 0.5 * (PI + d - big_d),
    };
    let psi = alpha + sgn * half;
    Ok((psi, normal_ratio(mat.s(), psi, alpha)))
}

/// A straight wall through `(x0, y0)` with inward normal (into the material) at angle
/// `alpha` (rad) and a fixed `psi` from its friction (see [`Wall::new`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Wall {
    /// A point of the wall (d).
    pub x0: f64,
    /// A point of the wall (d).
    pub y0: f64,
    /// Inward normal angle (rad).
    pub alpha: f64,
    /// `psi` on the wall (rad, defined modulo pi).
    pub psi: f64,
    /// `sigma_n / p` on the wall, `1 + s cos 2(psi - alpha)`.
    pub normal_ratio: f64,
}

impl Wall {
    /// A wall with friction angle `phi_w` (rad, `0 <= phi_w <= phi`), the branch chosen
    /// explicitly, and `shear_sign` (+1 or -1) the sign of the wall shear
    /// `tau = t·sigma·n` (the direction along `t` in which the wall drags the material).
    /// A smooth wall (`phi_w = 0`) ignores the sign.
    pub fn new(
        mat: &MohrCoulomb,
        point: (f64, f64),
        alpha: f64,
        phi_w: f64,
        branch: Branch,
        shear_sign: f64,
    ) -> Result<Self> {
        finite("wall x", point.0)?;
        finite("wall y", point.1)?;
        if !(phi_w.is_finite() && phi_w >= 0.0) {
            return Err(SfrError::invalid("phi_w", phi_w.to_degrees(), "degrees in [0, phi]"));
        }
        if !(shear_sign == 1.0 || shear_sign == -1.0) {
            return Err(SfrError::invalid("shear_sign", shear_sign, "+1 or -1"));
        }
        if phi_w > mat.phi * (1.0 + 1e-12) {
            return Err(SfrError::invalid(
                "phi_w",
                phi_w.to_degrees(),
                format!("degrees in [0, phi = {}]", mat.phi.to_degrees()),
            ));
        }
        let (psi, normal_ratio) = boundary_psi(mat, alpha, shear_sign * phi_w, branch)?;
        Ok(Wall { x0: point.0, y0: point.1, alpha, psi, normal_ratio })
    }

    /// Unit tangent `t` (the inward normal turned by +90°).
    pub fn tangent(&self) -> (f64, f64) {
        let t = perp(&unit(self.alpha));
        (t.x, t.y)
    }

    /// Signed coordinate of `(x, y)` along the tangent from the wall point.
    pub fn coordinate(&self, x: f64, y: f64) -> f64 {
        let t = self.tangent();
        (x - self.x0) * t.0 + (y - self.y0) * t.1
    }
}

/// Load on a free surface: normal traction `sigma_n >= 0` (units of `f_g d`) and its
/// obliquity `delta` (rad, `|delta| <= phi`), i.e. shear `tau = sigma_n tan(delta)`.
/// A surcharge on a principal surface is `delta = 0`. With `sigma_n = 0` the obliquity
/// still fixes `psi` (the limit of a vanishing load).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SurfaceLoad {
    /// Normal traction (units of `f_g d`).
    pub sigma_n: f64,
    /// Obliquity of the traction (rad), sign of the shear `t·sigma·n`.
    pub obliquity: f64,
}

/// The solver: material, uniform body force (units of `f_g`), frame and derived constants.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Moc {
    /// Material.
    pub mat: MohrCoulomb,
    /// Body force `(F_x, F_y)` in units of `f_g`; gravity is `(0, -1)`.
    pub body: (f64, f64),
    /// [`Frame::Planar`] (default) or [`Frame::Axisymmetric`] (`x = r >= 0`, `y = z`): the
    /// latter adds the hoop terms to the body force (see [`Moc::axisymmetric`]).
    pub frame: Frame,
    /// The hoop stress of the axisymmetric frame (unused in the planar one).
    pub closure: HoopClosure,
    mu: f64,
    eps: f64,
}

/// Result of an interior node computation: the node and the signed step lengths from
/// the α neighbour along the α direction and from the β neighbour along the β
/// direction (used to detect crossing characteristics).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Step {
    /// The new node.
    pub node: Node,
    /// Signed length from the α neighbour along `(cos(psi - eps), sin(psi - eps))`.
    pub s_alpha: f64,
    /// Signed length from the β neighbour along `(cos(psi + eps), sin(psi + eps))`.
    pub s_beta: f64,
}

impl Moc {
    /// A solver for material `mat` under the uniform body force `body` (units of `f_g`).
    pub fn new(mat: MohrCoulomb, body: (f64, f64)) -> Result<Self> {
        if !(mat.phi.is_finite() && mat.phi > 0.0 && mat.phi < 0.5 * PI) {
            return Err(SfrError::invalid("phi", mat.phi.to_degrees(), "degrees in the open interval (0, 90)"));
        }
        finite("body x", body.0)?;
        finite("body y", body.1)?;
        Ok(Moc { mat, body, frame: Frame::Planar, closure: HoopClosure::Active, mu: mat.mu(), eps: mat.eps() })
    }

    /// The same solver in the axisymmetric frame (`x = r >= 0`, `y = z`, theory §9.2) with
    /// the hoop stress `sigma_theta` of `closure`: both characteristic relations see the
    /// effective body force `F - ((S_rr - S_thth)/r, S_rz/r)`, evaluated at the two ends of
    /// each step (trapezoidal rule, inside the predictor–corrector). On the axis
    /// (`r <= AXIS_TOL`) the term is 0/0; there it takes the value at the other end of the
    /// step (the neighbour along the characteristic). Nodes at `x < -AXIS_TOL` are refused.
    pub fn axisymmetric(self, closure: HoopClosure) -> Self {
        Moc { frame: Frame::Axisymmetric, closure, ..self }
    }

    /// Hoop force per unit `p` at `(x, psi)`: `-((1 + s cos 2psi - sigma_theta/p)/r, s sin 2psi / r)`;
    /// `None` on the axis (the 0/0 limit is taken from the step's other end).
    fn hoop_per_p(&self, x: f64, psi: f64) -> Result<Option<Vec2>> {
        if x < -AXIS_TOL || !x.is_finite() {
            return Err(SfrError::invalid("x", x, "r = x >= 0 in the axisymmetric frame"));
        }
        if x <= AXIS_TOL {
            return Ok(None);
        }
        let s = self.mat.s();
        let (s2, c2) = (2.0 * psi).sin_cos();
        let d = 1.0 + s * c2 - self.closure.hoop_stress(&self.mat, 1.0);
        Ok(Some(Vec2::new(-d / x, -s * s2 / x)))
    }

    /// Hoop force at a node (`None` on the axis), axisymmetric frame only.
    fn hoop(&self, n: &Node) -> Result<Option<Vec2>> {
        Ok(self.hoop_per_p(n.x, n.psi)?.map(|g| g * n.p))
    }

    /// Body force plus the trapezoidal mean of the hoop forces at the two ends of a step
    /// (one end on the axis: the other end's value).
    fn step_force(&self, h1: Option<Vec2>, h2: Option<Vec2>) -> (f64, f64) {
        let h = match (h1, h2) {
            (Some(a), Some(b)) => (a + b) * 0.5,
            (Some(a), None) | (None, Some(a)) => a,
            (None, None) => Vec2::new(0.0, 0.0),
        };
        (self.body.0 + h.x, self.body.1 + h.y)
    }

    /// Right-hand side of the relation of `fam` over `(dx, dy)` under the force `f`.
    #[inline]
    fn rhs_with(&self, fam: Family, f: (f64, f64), dx: f64, dy: f64) -> f64 {
        match fam {
            Family::Alpha => f.1 * (dy - self.mu * dx) + f.0 * (dx + self.mu * dy),
            Family::Beta => f.1 * (dy + self.mu * dx) + f.0 * (dx - self.mu * dy),
        }
    }

    /// `eps = pi/4 - phi/2`.
    pub fn eps(&self) -> f64 {
        self.eps
    }

    /// Right-hand side of the α relation over `(dx, dy)`.
    #[inline]
    fn rhs_alpha(&self, dx: f64, dy: f64) -> f64 {
        self.body.1 * (dy - self.mu * dx) + self.body.0 * (dx + self.mu * dy)
    }

    /// Right-hand side of the β relation over `(dx, dy)`.
    #[inline]
    fn rhs_beta(&self, dx: f64, dy: f64) -> f64 {
        self.body.1 * (dy + self.mu * dx) + self.body.0 * (dx - self.mu * dy)
    }

    /// Cauchy data on a loaded free surface at `(x, y)` with inward normal angle
    /// `alpha` (rad): `psi` from [`boundary_psi`] (with the surface meaning of
    /// [`Branch`]: active = major stress nearer the normal) and `p = sigma_n / (1 + s cos 2(psi - alpha))`.
    pub fn traction_node(&self, x: f64, y: f64, alpha: f64, load: SurfaceLoad, branch: Branch) -> Result<Node> {
        finite("x", x)?;
        finite("y", y)?;
        if !(load.sigma_n.is_finite() && load.sigma_n >= 0.0) {
            return Err(SfrError::invalid("surcharge", load.sigma_n, "a finite number >= 0"));
        }
        // On a surface the Rankine branch is the wall formula's other branch.
        let (psi, ratio) = boundary_psi(&self.mat, alpha, load.obliquity, branch.flip())?;
        Ok(Node { x, y, p: load.sigma_n / ratio, psi })
    }

    /// Interior node: intersection of the α line through `a` and the β line through
    /// `b`, with `(p, psi)` from the two characteristic relations (trapezoidal rule,
    /// predictor–corrector iterated to `1e-14` relative). `b.psi` is taken modulo pi
    /// nearest `a.psi`.
    pub fn interior(&self, a: &Node, b: &Node) -> Result<Step> {
        let (mu, eps) = (self.mu, self.eps);
        let bpsi = unwrap_pi(b.psi, a.psi);
        let scale = (b.x - a.x).abs() + (b.y - a.y).abs();
        let pscale = a.p.abs() + b.p.abs() + scale * (self.body.0.abs() + self.body.1.abs()) + f64::MIN_POSITIVE;
        let (mut ta, mut tb) = (a.psi - eps, bpsi + eps);
        let (mut pa, mut pb) = (a.p, b.p);
        let mut prev: Option<Node> = None;
        let mut last_change = f64::INFINITY;
        let axi = self.frame == Frame::Axisymmetric;
        let (ha, hb) = if axi { (self.hoop(a)?, self.hoop(b)?) } else { (None, None) };
        // hoop force at the new node: predicted from the parents, then the current iterate's
        let mut hc = match (ha, hb) {
            (Some(u), Some(v)) => Some((u + v) * 0.5),
            (u, v) => u.or(v),
        };
        for _ in 0..MAX_ITER {
            // the alpha line from a meets the beta line from b (parallel: sin(ta - tb) ~ 0)
            let (ua, ub) = (unit(ta), unit(tb));
            let pos_a = Vec2::new(a.x, a.y);
            let Some(st) = ray_intersection(&pos_a, &ua, &Vec2::new(b.x, b.y), &ub, 1e-12) else {
                return Err(SfrError::Solver(format!(
                    "characteristics parallel at the node between ({:.6}, {:.6}) and ({:.6}, {:.6})",
                    a.x, a.y, b.x, b.y
                )));
            };
            let (s1, s2) = (st.x, st.y);
            let c = pos_a + ua * s1;
            let (xc, yc) = (c.x, c.y);
            let (ra, rb) = if axi {
                let (fa, fb) = (self.step_force(ha, hc), self.step_force(hb, hc));
                (
                    self.rhs_with(Family::Alpha, fa, xc - a.x, yc - a.y),
                    self.rhs_with(Family::Beta, fb, xc - b.x, yc - b.y),
                )
            } else {
                (self.rhs_alpha(xc - a.x, yc - a.y), self.rhs_beta(xc - b.x, yc - b.y))
            };
            let (ka, kb) = (2.0 * mu * pa, 2.0 * mu * pb);
            // The predictor with (nearly) vanishing end values of p is ill-conditioned
            // in psi: use the degenerate form then; the corrector's mean p includes pC.
            let degenerate = prev.is_none() && (a.p + b.p) <= 1e-3 * (ra.abs() + rb.abs());
            let (psic, pc) = if !degenerate && ka + kb > 1e-300 && ka + kb > 1e-13 * pscale {
                let psic = ((b.p + kb * bpsi + rb) - (a.p - ka * a.psi + ra)) / (ka + kb);
                (psic, a.p + ka * (psic - a.psi) + ra)
            } else {
                // Degenerate data (p = 0 at both ends): the psi relation is void at the
                // predictor stage; take the mean angle and the mean of the p relations.
                let psic = 0.5 * (a.psi + bpsi);
                (psic, 0.5 * (a.p + ka * (psic - a.psi) + ra + b.p - kb * (psic - bpsi) + rb))
            };
            let node = Node { x: xc, y: yc, p: pc, psi: psic };
            if !(xc.is_finite() && yc.is_finite() && pc.is_finite() && psic.is_finite()) {
                return Err(SfrError::Solver(format!(
                    "non-finite interior node from ({:.6}, {:.6}) and ({:.6}, {:.6})",
                    a.x, a.y, b.x, b.y
                )));
            }
            if let Some(q) = prev {
                let ulp = 16.0 * f64::EPSILON;
                let dg = (q.x - xc).abs() + (q.y - yc).abs();
                let (dp, dpsi) = ((q.p - pc).abs(), (q.psi - psic).abs());
                if dg <= TOL * scale + ulp * (xc.abs() + yc.abs())
                    && dp <= TOL * pscale + ulp * pc.abs()
                    && dpsi <= TOL + ulp * psic.abs()
                {
                    return Ok(Step { node, s_alpha: s1, s_beta: s2 });
                }
                last_change = (dg / (scale + f64::MIN_POSITIVE)).max(dp / pscale).max(dpsi);
            }
            prev = Some(node);
            if axi {
                hc = self.hoop(&node)?;
            }
            ta = 0.5 * (a.psi + psic) - eps;
            tb = 0.5 * (bpsi + psic) + eps;
            pa = 0.5 * (a.p + pc);
            pb = 0.5 * (b.p + pc);
        }
        // Roundoff-level limit cycles are accepted; anything larger is a failure. In cells
        // much smaller than their distance from the origin (graded footing meshes near the
        // edge) roundoff in the coordinates is amplified by (|x| + |y|) / cell.
        if let Some(node) = prev {
            let amplification = (node.x.abs() + node.y.abs()) / (scale + f64::MIN_POSITIVE);
            if last_change < 1e-10 + 1e-12 * amplification {
                let (ta, tb) = (0.5 * (a.psi + node.psi) - eps, 0.5 * (bpsi + node.psi) + eps);
                let nd = Vec2::new(node.x, node.y);
                let s1 = (nd - Vec2::new(a.x, a.y)).dot(&unit(ta));
                let s2 = (nd - Vec2::new(b.x, b.y)).dot(&unit(tb));
                return Ok(Step { node, s_alpha: s1, s_beta: s2 });
            }
        }
        Err(SfrError::Solver(format!(
            "interior node near ({:.6}, {:.6}) did not converge (relative change {last_change:.2e}; step too large?)",
            0.5 * (a.x + b.x),
            0.5 * (a.y + b.y)
        )))
    }

    /// Wall node: the characteristic of family `fam` through `from` meets the straight
    /// `wall`, where `psi` is fixed (unwrapped nearest `from.psi`); `p` follows from the
    /// relation of that family (trapezoidal, exact in `p` for given geometry), the
    /// geometry from the mean direction, iterated. Returns the node and the signed step
    /// along the family direction.
    pub fn wall_node(&self, from: &Node, fam: Family, wall: &Wall) -> Result<(Node, f64)> {
        let mu = self.mu;
        let psiw = unwrap_pi(wall.psi, from.psi);
        let sgn = match fam {
            Family::Alpha => -1.0,
            Family::Beta => 1.0,
        };
        let tw = {
            let (tx, ty) = wall.tangent();
            Vec2::new(tx, ty)
        };
        let (pf, w0) = (Vec2::new(from.x, from.y), Vec2::new(wall.x0, wall.y0));
        let mut ang = 0.5 * (from.psi + psiw) + sgn * self.eps;
        let dpsi = psiw - from.psi;
        let mut prev: Option<(f64, f64)> = None;
        for _ in 0..MAX_ITER {
            // from + t u = w0 + v tw
            let u = unit(ang);
            let Some(tv) = ray_intersection(&pf, &u, &w0, &tw, 1e-12) else {
                return Err(SfrError::Solver(format!(
                    "characteristic from ({:.6}, {:.6}) is parallel to the wall",
                    from.x, from.y
                )));
            };
            let t = tv.x;
            let hit = pf + u * t;
            let (xw, yw) = (hit.x, hit.y);
            if let Some((px, py)) = prev {
                let sc = t.abs() + f64::MIN_POSITIVE;
                if (px - xw).abs() + (py - yw).abs() <= TOL * sc {
                    let r = match fam {
                        Family::Alpha => self.rhs_alpha(xw - from.x, yw - from.y),
                        Family::Beta => self.rhs_beta(xw - from.x, yw - from.y),
                    };
                    // alpha: pW - mu (p + pW) dpsi = p + R;  beta: pW + mu (p + pW) dpsi = p + R
                    let k = -sgn * mu * dpsi;
                    let den = 1.0 - k;
                    if den <= 1e-3 {
                        return Err(SfrError::Solver(format!(
                            "wall node near ({xw:.6}, {yw:.6}): psi jump {:.4} rad too large for one step",
                            dpsi
                        )));
                    }
                    if self.frame == Frame::Planar {
                        let pw = (from.p * (1.0 + k) + r) / den;
                        return Ok((Node { x: xw, y: yw, p: pw, psi: psiw }, t));
                    }
                    // Axisymmetric: the hoop force at the wall node is linear in pW,
                    // pW gW; the trapezoidal relation is solved for pW exactly.
                    let (dx, dy) = (xw - from.x, yw - from.y);
                    let rh = |v: Vec2| self.rhs_with(fam, (v.x, v.y), dx, dy);
                    let (hf, gw) = (self.hoop(from)?, self.hoop_per_p(xw, psiw)?);
                    let (num, den) = match (hf, gw) {
                        (Some(hf), Some(gw)) => (from.p * (1.0 + k) + r + 0.5 * rh(hf), den - 0.5 * rh(gw)),
                        (Some(hf), None) => (from.p * (1.0 + k) + r + rh(hf), den),
                        (None, Some(gw)) => (from.p * (1.0 + k) + r, den - rh(gw)),
                        (None, None) => (from.p * (1.0 + k) + r, den),
                    };
                    if den <= 1e-3 {
                        return Err(SfrError::Solver(format!(
                            "wall node near ({xw:.6}, {yw:.6}): step too large for the hoop term (1/r)"
                        )));
                    }
                    return Ok((Node { x: xw, y: yw, p: num / den, psi: psiw }, t));
                }
            }
            prev = Some((xw, yw));
            ang = 0.5 * (from.psi + psiw) + sgn * self.eps;
        }
        Err(SfrError::Solver(format!("wall node from ({:.6}, {:.6}) did not converge", from.x, from.y)))
    }

    /// A centred fan at `centre`: `n + 1` nodes at the same point with `psi` going
    /// linearly from `centre.psi` to `psi_end` (rad, exact end value), and `p` from the
    /// degenerate characteristic of the *wrapping* family (the family other than
    /// `radial`): radial α lines → `p exp(2 mu psi)` constant; radial β lines →
    /// `p exp(-2 mu psi)` constant. Exact (no discretisation error at the centre).
    pub fn fan(&self, centre: &Node, psi_end: f64, n: usize, radial: Family) -> Result<Vec<Node>> {
        finite("psi_end", psi_end)?;
        if n == 0 || n > MAX_FAN_STEPS {
            return Err(SfrError::invalid("fan steps", n, format!("an integer in [1, {MAX_FAN_STEPS}]")));
        }
        let sgn = match radial {
            Family::Alpha => -2.0,
            Family::Beta => 2.0,
        };
        let mut out = Vec::with_capacity(n + 1);
        for k in 0..=n {
            let psi = centre.psi + (psi_end - centre.psi) * (k as f64) / (n as f64);
            let p = centre.p * (sgn * self.mu * (psi - centre.psi)).exp();
            out.push(Node { x: centre.x, y: centre.y, p, psi });
        }
        Ok(out)
    }
}

/// Kind of a mesh node.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u8)]
pub enum NodeKind {
    /// Cauchy or Goursat data.
    Data = 0,
    /// Interior α/β intersection.
    Interior = 1,
    /// On a wall.
    Wall = 2,
    /// A centred fan node (at a singular point).
    Fan = 3,
}

/// The characteristic mesh: nodes with family indices, line connectivity and triangles.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct CharMesh {
    /// Nodes.
    pub nodes: Vec<Node>,
    /// Index of the α line through each node.
    pub ia: Vec<i64>,
    /// Index of the β line through each node.
    pub ib: Vec<i64>,
    /// Previous node on the same α line (`-1` if none).
    pub prev_alpha: Vec<i64>,
    /// Previous node on the same β line (`-1` if none).
    pub prev_beta: Vec<i64>,
    /// Node kinds.
    pub kind: Vec<NodeKind>,
    /// Triangles (node indices) covering the solved region.
    pub triangles: Vec<[u32; 3]>,
}

impl CharMesh {
    /// Number of nodes.
    pub fn len(&self) -> usize {
        self.nodes.len()
    }

    /// True when the mesh has no nodes.
    pub fn is_empty(&self) -> bool {
        self.nodes.is_empty()
    }

    pub(crate) fn push(&mut self, n: Node, a: i64, b: i64, pa: i64, pb: i64, k: NodeKind) -> Result<u32> {
        if self.nodes.len() >= MAX_NODES {
            return Err(SfrError::invalid("nodes", self.nodes.len(), format!("at most {MAX_NODES} mesh nodes")));
        }
        self.nodes.push(n);
        self.ia.push(a);
        self.ib.push(b);
        self.prev_alpha.push(pa);
        self.prev_beta.push(pb);
        self.kind.push(k);
        Ok((self.nodes.len() - 1) as u32)
    }

    /// Adds the triangle(s) of a quadrilateral cell given in cyclic order; missing
    /// corners (`None`) make a triangle; degenerate triangles (zero area) are dropped.
    pub(crate) fn add_cell(&mut self, c: [Option<u32>; 4]) {
        let v: Vec<u32> = c.iter().flatten().copied().collect();
        let tri = |i: u32, j: u32, k: u32, m: &mut CharMesh| {
            let (a, b, cc) = (m.nodes[i as usize], m.nodes[j as usize], m.nodes[k as usize]);
            let area = (b.x - a.x) * (cc.y - a.y) - (cc.x - a.x) * (b.y - a.y);
            let sc = (b.x - a.x).abs() + (b.y - a.y).abs() + (cc.x - a.x).abs() + (cc.y - a.y).abs();
            if area.abs() > 1e-14 * sc * sc {
                m.triangles.push([i, j, k]);
            }
        };
        match v.len() {
            3 => tri(v[0], v[1], v[2], self),
            4 => {
                tri(v[0], v[1], v[2], self);
                tri(v[0], v[2], v[3], self);
            }
            _ => {}
        }
    }

    /// Interpolates `(p, psi)` linearly on the mesh triangles at the cell centres of
    /// `grid`. Returns the field (zero where unsolved) and the mask (`true` where a
    /// cell centre lies in a triangle; where triangles overlap the last one wins).
    /// `psi` is unwrapped within each triangle; the output `psi` is reduced to
    /// `(-pi/2, pi/2]`.
    pub fn to_grid(&self, grid: &Grid) -> Result<(StressField, Vec<bool>)> {
        positive("cell", grid.h)?;
        let n = grid.len();
        let mut p = vec![0.0; n];
        let mut psi = vec![0.0; n];
        let mut mask = vec![false; n];
        let h = grid.h;
        for t in &self.triangles {
            let (Some(a), Some(b), Some(c)) =
                (self.nodes.get(t[0] as usize), self.nodes.get(t[1] as usize), self.nodes.get(t[2] as usize))
            else {
                return Err(SfrError::Shape("triangle refers to a missing node".into()));
            };
            // barycentric coordinates (l1, l2) solve [b - a, c - a] l = x - a
            let pos_a = Vec2::new(a.x, a.y);
            let edges = Tensor2::from_columns(&[Vec2::new(b.x, b.y) - pos_a, Vec2::new(c.x, c.y) - pos_a]);
            if det(&edges) == 0.0 {
                continue;
            }
            let (xmin, xmax) = (a.x.min(b.x).min(c.x), a.x.max(b.x).max(c.x));
            let (ymin, ymax) = (a.y.min(b.y).min(c.y), a.y.max(b.y).max(c.y));
            let i0 = ((xmin - grid.x0) / h - 0.5).ceil().max(0.0);
            let i1 = ((xmax - grid.x0) / h - 0.5).floor().min(grid.nx as f64 - 1.0);
            let j0 = ((ymin - grid.y0) / h - 0.5).ceil().max(0.0);
            let j1 = ((ymax - grid.y0) / h - 0.5).floor().min(grid.ny as f64 - 1.0);
            if !(i0 <= i1 && j0 <= j1) {
                continue;
            }
            let bpsi = unwrap_pi(b.psi, a.psi);
            let cpsi = unwrap_pi(c.psi, a.psi);
            let tol = -1e-12;
            for j in (j0 as usize)..=(j1 as usize) {
                let y = grid.yc(j);
                for i in (i0 as usize)..=(i1 as usize) {
                    let x = grid.xc(i);
                    let Some(l) = solve2(&edges, &(Vec2::new(x, y) - pos_a), 0.0) else {
                        continue;
                    };
                    let (l1, l2) = (l.x, l.y);
                    let l0 = 1.0 - l1 - l2;
                    if l0 >= tol && l1 >= tol && l2 >= tol {
                        let k = grid.idx(i, j);
                        p[k] = l0 * a.p + l1 * b.p + l2 * c.p;
                        psi[k] = unwrap_pi(l0 * a.psi + l1 * bpsi + l2 * cpsi, 0.0);
                        mask[k] = true;
                    }
                }
            }
        }
        Ok((StressField { p, psi }, mask))
    }
}

/// Checks a step length against the reference orientation of its line family in an
/// assembly; a sign change or a vanishing step means two characteristics of the other
/// family have met (a forming stress discontinuity).
pub(crate) fn check_step(s: f64, reference: &mut f64, scale: f64, fam: Family, at: &Node) -> Result<()> {
    if *reference == 0.0 {
        if s.abs() > 1e-12 * scale {
            *reference = s.signum();
            return Ok(());
        }
    } else if s * *reference > 1e-12 * scale {
        return Ok(());
    }
    let other = match fam {
        Family::Alpha => "beta",
        Family::Beta => "alpha",
    };
    Err(SfrError::Solver(format!(
        "characteristics of the {other} family cross near (x, y) = ({:.6}, {:.6}): a stress \
         discontinuity (shock) forms there, which this solver does not construct",
        at.x, at.y
    )))
}
