//! Stress geometries solved by the method of characteristics, for the spot solver and
//! for the classical checks. Angles are in **degrees** at this level (validated),
//! lengths in d, stresses in units of `f_g d`, gravity `(0, -1)` unless a preset says
//! otherwise.
//!
//! - [`half_space`]: half-space under a level or inclined free surface with a vertical
//!   surcharge (Cauchy problem); reproduces the active/passive (Rankine) state, and the
//!   infinite-slope state for an inclination below `phi`.
//! - [`retaining_wall`]: material behind a vertical wall of friction angle `phi_w`
//!   (mixed problem at the wall); smooth wall → Rankine `K_a`, `K_p`.
//! - [`silo`]: finite-width silo, walls of friction angle `phi_w`, active (filling)
//!   state, material sliding down the walls; smooth walls → the active state of theory §2.
//! - [`hopper`]: wedge hopper of half-angle `theta_w` from the vertical, walls of
//!   friction angle `phi_w`, active or passive. Limitation (measured): with a level top
//!   most hopper geometries (e.g. `theta_w = 20°`), and passive silos with rough walls,
//!   focus one family of characteristics near the top corners — a stress
//!   discontinuity, which is not constructed — and return [`SfrError::Solver`] with the
//!   location (after also trying a matched top); e.g. `theta_w = 10°, phi_w = 20°`
//!   (active) solves.
//! - [`footing`]: strip footing on the half-space (Prandtl, with or without weight,
//!   smooth or fully rough base), bearing capacity.

use crate::error::{friction_angle, positive, Result, SfrError};
use crate::stress::characteristics::lattice::{march, End, March, WallEnd};
use crate::stress::characteristics::{unwrap_pi, Branch, CharMesh, Moc, Node, SurfaceLoad, Wall};
use crate::stress::tensor::{normal_ratio, traction, unit, Vec2};
use crate::stress::MohrCoulomb;
use std::f64::consts::{FRAC_PI_2, PI};

/// A solved stress geometry: the solver and its characteristic mesh.
#[derive(Debug, Clone, PartialEq)]
pub struct Solution {
    /// The solver (material and body force).
    pub moc: Moc,
    /// The characteristic mesh.
    pub mesh: CharMesh,
}

fn count(name: &'static str, n: usize, lo: usize, hi: usize) -> Result<usize> {
    if n < lo || n > hi {
        return Err(SfrError::invalid(name, n, format!("an integer in [{lo}, {hi}]")));
    }
    Ok(n)
}

fn nonneg(name: &'static str, x: f64) -> Result<f64> {
    if x.is_finite() && x >= 0.0 {
        Ok(x)
    } else {
        Err(SfrError::invalid(name, x, "a finite number >= 0"))
    }
}

fn wall_angle(name: &'static str, deg: f64, phi: f64) -> Result<f64> {
    if deg.is_finite() && deg >= 0.0 && deg.to_radians() <= phi * (1.0 + 1e-12) {
        Ok(deg.to_radians().min(phi))
    } else {
        Err(SfrError::invalid(name, deg, format!("degrees in [0, phi = {}]", phi.to_degrees())))
    }
}

/// Runs the march, reversing the data (and swapping the ends) if the given order puts
/// the first interior node outside the material.
pub fn march_either(moc: &Moc, spec: &March) -> Result<CharMesh> {
    match march(moc, spec) {
        Err(SfrError::InvalidParameter { name: "data", value, .. }) if value == "order of the Cauchy data" => {
            let mut r = spec.clone();
            r.data.reverse();
            std::mem::swap(&mut r.first, &mut r.last);
            march(moc, &r)
        }
        other => other,
    }
}

/// The exact infinite-slope (Rankine) state under a free surface `y = -x tan(beta)`
/// (descending toward `+x`) carrying a vertical surcharge `w` per unit horizontal
/// length: traction on planes parallel to the surface vertical, of obliquity `beta`,
/// `sigma_n = (z + w) cos² beta` with `z = -x tan(beta) - y` the vertical depth;
/// `psi` from [`crate::stress::characteristics::boundary_psi`] with inward normal `-pi/2 - beta` (surface
/// meaning of the branch: active = major stress nearer the surface normal). Returns
/// `(p, psi)`.
pub fn infinite_slope_at(mat: &MohrCoulomb, beta: f64, w: f64, branch: Branch, x: f64, y: f64) -> Result<(f64, f64)> {
    let alpha = -FRAC_PI_2 - beta;
    let (psi, ratio) = crate::stress::characteristics::boundary_psi(mat, alpha, beta, branch.flip())?;
    let z = -x * beta.tan() - y;
    let c = beta.cos();
    Ok(((z + w) * c * c / ratio, psi))
}

/// Half-space under a free surface through the origin inclined at `slope_deg`
/// (`|slope| < phi`, descending toward `+x`), surface from `x = 0` to `x = length`
/// (horizontal extent) with `n + 1` data nodes, vertical surcharge `surcharge` per unit
/// horizontal length (obliquity `slope` on the surface: the weight of a layer; on a
/// level surface this is the principal surcharge `q_s` of theory §2), branch explicit.
/// The solution fills the triangle of dependence below the surface.
pub fn half_space(
    phi_deg: f64,
    slope_deg: f64,
    surcharge: f64,
    branch: Branch,
    length: f64,
    n: usize,
) -> Result<Solution> {
    let mat = MohrCoulomb { phi: friction_angle("phi", phi_deg)? };
    if !(slope_deg.is_finite() && slope_deg.abs() < phi_deg) {
        return Err(SfrError::invalid("slope", slope_deg, format!("degrees with |slope| < phi = {phi_deg}")));
    }
    nonneg("surcharge", surcharge)?;
    positive("length", length)?;
    count("n", n, 2, 1 << 20)?;
    let beta = slope_deg.to_radians();
    let moc = Moc::new(mat, (0.0, -1.0))?;
    let alpha = -FRAC_PI_2 - beta;
    let c = beta.cos();
    let load = SurfaceLoad { sigma_n: surcharge * c * c, obliquity: beta };
    let mut data = Vec::with_capacity(n + 1);
    for i in 0..=n {
        let x = length * i as f64 / n as f64;
        data.push(moc.traction_node(x, -x * beta.tan(), alpha, load, branch)?);
    }
    let spec = March {
        data,
        inward: {
            let n = unit(alpha);
            (n.x, n.y)
        },
        first: End::default(),
        last: End::default(),
        fan_density: 50.0,
        y_min: f64::NEG_INFINITY,
        max_nodes: crate::stress::characteristics::MAX_NODES,
    };
    Ok(Solution { moc, mesh: march_either(&moc, &spec)? })
}

/// Material at `x > 0` behind a vertical wall `x = 0` of friction angle `phi_w_deg`, under
/// a level free surface `y = 0` (surface from `x = 0` to `x = length`, `n + 1` nodes) with
/// surcharge `surcharge` (principal). Active: the wall yields (material pushes it,
/// `sigma_xx < sigma_yy`), the wall drags the material up (`shear_sign` +1 for the
/// material sliding down). Passive: the wall pushes the material, which rises along it
/// (wall drags it down: `shear_sign` -1 there by the same rule). A corner fan is inserted
/// when the wall `psi` differs from the surface value. Returns the solution; the wall
/// nodes carry `sigma_xx/sigma_yy = K` (smooth wall: Rankine `K_a`, `K_p`).
pub fn retaining_wall(
    phi_deg: f64,
    phi_w_deg: f64,
    surcharge: f64,
    branch: Branch,
    length: f64,
    n: usize,
) -> Result<Solution> {
    let mat = MohrCoulomb { phi: friction_angle("phi", phi_deg)? };
    let phi_w = wall_angle("phi_w", phi_w_deg, mat.phi)?;
    nonneg("surcharge", surcharge)?;
    positive("length", length)?;
    count("n", n, 2, 1 << 20)?;
    let moc = Moc::new(mat, (0.0, -1.0))?;
    let load = SurfaceLoad { sigma_n: surcharge, obliquity: 0.0 };
    let alpha = -FRAC_PI_2;
    let mut data = Vec::with_capacity(n + 1);
    for i in 0..=n {
        let x = length * i as f64 / n as f64;
        data.push(moc.traction_node(x, 0.0, alpha, load, branch)?);
    }
    let sign = match branch {
        Branch::Active => 1.0,
        Branch::Passive => -1.0,
    };
    let wall = Wall::new(&mat, (0.0, 0.0), 0.0, phi_w, branch, sign)?;
    let we = End { fan_to: None, wall: Some(WallEnd { wall, max_len: f64::INFINITY }), corner_jump: false };
    // The wall is at x = 0 = data[0]; the march needs it at the end where the data
    // order puts it.
    let mut spec = March {
        data,
        inward: (0.0, -1.0),
        first: we,
        last: End::default(),
        fan_density: 50.0,
        y_min: f64::NEG_INFINITY,
        max_nodes: crate::stress::characteristics::MAX_NODES,
    };
    match march(&moc, &spec) {
        Ok(mesh) => Ok(Solution { moc, mesh }),
        Err(SfrError::InvalidParameter { name: "data", .. }) => {
            spec.data.reverse();
            std::mem::swap(&mut spec.first, &mut spec.last);
            Ok(Solution { moc, mesh: march(&moc, &spec)? })
        }
        Err(e) => Err(e),
    }
}

/// Shared body of [`silo`] and [`hopper`]: level surface `y = top` from `x_left` to
/// `x_right`, two walls, active state, material sliding down the walls.
#[allow(clippy::too_many_arguments)]
fn two_walls(
    mat: MohrCoulomb,
    top: f64,
    x_left: f64,
    x_right: f64,
    left_alpha: f64,
    right_alpha: f64,
    phi_w: f64,
    surcharge: f64,
    n: usize,
    y_min: f64,
    branch: Branch,
) -> Result<Solution> {
    let moc = Moc::new(mat, (0.0, -1.0))?;
    let load = SurfaceLoad { sigma_n: surcharge, obliquity: 0.0 };
    let mut data = Vec::with_capacity(n + 1);
    for i in 0..=n {
        let x = x_left + (x_right - x_left) * i as f64 / n as f64;
        data.push(moc.traction_node(x, top, -FRAC_PI_2, load, branch)?);
    }
    let lw = Wall::new(&mat, (x_left, top), left_alpha, phi_w, branch, 1.0)?;
    let rw = Wall::new(&mat, (x_right, top), right_alpha, phi_w, branch, -1.0)?;
    let spec = March {
        data,
        inward: (0.0, -1.0),
        first: End { fan_to: None, wall: Some(WallEnd { wall: lw, max_len: f64::INFINITY }), corner_jump: false },
        last: End { fan_to: None, wall: Some(WallEnd { wall: rw, max_len: f64::INFINITY }), corner_jump: false },
        fan_density: 40.0,
        y_min,
        max_nodes: crate::stress::characteristics::MAX_NODES,
    };
    match march_either(&moc, &spec) {
        Err(SfrError::Solver(m)) if m.contains("cross") => {
            // The corner fans turn the wrong way (a stress discontinuity would emanate
            // from the corners, not constructed here). Fallback: a *matched* top, on
            // which the normal load is still `surcharge` but `psi` varies linearly from
            // the left-wall to the right-wall value (a top load with a linearly varying
            // shear), so that no corner singularity arises.
            let (pl, pr0) = (lw.psi, rw.psi);
            let mid = spec.data[n / 2].psi;
            let pl = unwrap_pi(pl, mid);
            let pr = unwrap_pi(pr0, mid);
            let mut s2 = spec.clone();
            for (i, d) in s2.data.iter_mut().enumerate() {
                let t = i as f64 / n as f64;
                let psi = pl + (pr - pl) * t;
                // sigma_n / p on the level surface (normal -y)
                let ratio = normal_ratio(mat.s(), psi, -FRAC_PI_2);
                *d = Node { x: d.x, y: d.y, p: surcharge / ratio, psi };
            }
            march_either(&moc, &s2).map(|mesh| Solution { moc, mesh }).map_err(|e| match e {
                SfrError::Solver(m2) => SfrError::Solver(format!("{m2} (with a level top and corner fans: {m})")),
                e => e,
            })
        }
        r => r.map(|mesh| Solution { moc, mesh }),
    }
}

/// Finite-width silo `0 <= x <= width`, level free surface at `y = height` with
/// principal surcharge `surcharge`, walls of friction angle `phi_w_deg` holding the
/// material up (active state, fully mobilised wall friction), solved down to `y = 0`
/// with `n + 1` surface nodes. Corner fans join the surface and wall values of `psi`.
/// Smooth walls reproduce `psi = pi/2`, `p = (height + surcharge - y)/(1 + s)`.
pub fn silo(
    phi_deg: f64,
    phi_w_deg: f64,
    width: f64,
    height: f64,
    surcharge: f64,
    n: usize,
    branch: Branch,
) -> Result<Solution> {
    let mat = MohrCoulomb { phi: friction_angle("phi", phi_deg)? };
    let phi_w = wall_angle("phi_w", phi_w_deg, mat.phi)?;
    positive("width", width)?;
    positive("height", height)?;
    nonneg("surcharge", surcharge)?;
    count("n", n, 2, 1 << 16)?;
    two_walls(mat, height, 0.0, width, 0.0, PI, phi_w, surcharge, n, 0.0, branch)
}

/// Wedge hopper with apex at the origin, walls at `theta_w_deg` from the vertical
/// (`0 < theta_w < 90`), level free surface at `y = height` with principal surcharge,
/// walls of friction angle `phi_w_deg` (active, material sliding toward the apex),
/// solved down to `y = bottom` (`0 < bottom < height`) with `n + 1` surface nodes.
#[allow(clippy::too_many_arguments)]
pub fn hopper(
    phi_deg: f64,
    phi_w_deg: f64,
    theta_w_deg: f64,
    height: f64,
    bottom: f64,
    surcharge: f64,
    n: usize,
    branch: Branch,
) -> Result<Solution> {
    let mat = MohrCoulomb { phi: friction_angle("phi", phi_deg)? };
    let phi_w = wall_angle("phi_w", phi_w_deg, mat.phi)?;
    let th = friction_angle("theta_w", theta_w_deg)?;
    positive("height", height)?;
    if !(bottom.is_finite() && bottom > 0.0 && bottom < height) {
        return Err(SfrError::invalid("bottom", bottom, format!("a height in (0, height = {height})")));
    }
    nonneg("surcharge", surcharge)?;
    count("n", n, 2, 1 << 16)?;
    let half = height * th.tan();
    two_walls(mat, height, -half, half, th, PI - th, phi_w, surcharge, n, bottom, branch)
}

/// Base roughness of a strip footing.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Base {
    /// Smooth base: a principal plane (`psi = -pi/2`), the region under it plastic.
    Smooth,
    /// Fully rough base: a rigid wedge under the base. Without weight, or with a surcharge
    /// large enough (measured: `q >~ 0.2 gamma B/2` at 30 deg), the wedge lies above the
    /// last fan alpha line from the edge, which meets the centreline with `psi = -pi/2`
    /// (fan angle by bisection). With weight and a smaller surcharge the fan opens to
    /// tangency with the base (`psi = eps - pi`), the base is fully rough (the wall is an
    /// envelope of alpha lines) on `[x_w, B/2]` and the wedge lies above the alpha line
    /// leaving the base at `x_w`, which meets the centreline with `psi = -pi/2` (`x_w`
    /// interpolated between mesh lines). The load: base stress on `[x_w, B/2]` plus the
    /// wedge's vertical equilibrium. A surcharge below `gamma h_edge` (first surface cell)
    /// is raised to it and `N_q` times the excess subtracted (O(h_edge), vanishing with
    /// refinement). Measured `N_gamma(30 deg) = 14.759` (n = 640; Martin 2005: 14.75).
    Rough,
}

/// Result of a strip-footing computation.
#[derive(Debug, Clone, PartialEq)]
pub struct FootingResult {
    /// Mean base pressure at collapse (units of `f_g d`, or of the surcharge scale when
    /// weightless).
    pub qu: f64,
    /// Fan angle at the footing edge (rad, magnitude).
    pub fan_angle: f64,
    /// The solution (right half, `x >= 0`, footing edge at `(half_width, 0)`).
    pub solution: Solution,
    /// Base nodes `(x, sigma_n)` from the edge inward (smooth base; rough base with weight:
    /// the plastic part `[x_w, B/2]`), empty for the rough base without weight.
    pub base: Vec<(f64, f64)>,
}

/// Strip footing of half-width `half_width` on the level surface `y = 0` of a half-space
/// of friction angle `phi_deg` and cohesion `cohesion`, with surcharge `surcharge`
/// beside it and body force `(0, -gamma)` (`gamma = 0`: Prandtl's weightless problem).
/// The right half is solved: passive Rankine zone under the free surface (`n + 1` data
/// nodes), centred fan at the edge (`fan_density` steps per radian), then the base.
/// Cohesion enters by the shift `p* = p + c cot(phi)` (all relations are unchanged in
/// `p*`). `qu` is the mean normal base pressure, so `N_q = qu/q` (`c = gamma = 0`),
/// `N_c = qu/c` (`q = gamma = 0`), `N_gamma = qu/(gamma half_width)` (`q = c = 0`).
#[allow(clippy::too_many_arguments)]
pub fn footing(
    phi_deg: f64,
    half_width: f64,
    surcharge: f64,
    cohesion: f64,
    gamma: f64,
    base: Base,
    n: usize,
    fan_density: f64,
) -> Result<FootingResult> {
    let mat = MohrCoulomb { phi: friction_angle("phi", phi_deg)? };
    positive("half_width", half_width)?;
    nonneg("surcharge", surcharge)?;
    nonneg("cohesion", cohesion)?;
    nonneg("gamma", gamma)?;
    count("n", n, 2, 1 << 16)?;
    positive("fan_density", fan_density)?;
    let shift = cohesion / mat.phi.tan();
    let qs = surcharge + shift;
    if qs == 0.0 && gamma == 0.0 {
        return Err(SfrError::invalid("surcharge", 0, "> 0 (or cohesion > 0, or gamma > 0): the problem is void"));
    }
    let moc = Moc::new(mat, (0.0, -gamma))?;
    let s = mat.s();
    let (eps, tphi) = (mat.eps(), mat.phi.tan());
    // Surface extent from the weightless Prandtl geometry (zone 1 edge of length
    // L/(2 cos eps), log-spiral fan growing by exp(pi/2 tan phi), zone 3 covering
    // 2 l3 cos(pi/4 + phi/2) of the base), enlarged; doubled until the centreline is
    // reached.
    let zone3 =
        2.0 * (std::f64::consts::FRAC_PI_4 + 0.5 * mat.phi).cos() * (FRAC_PI_2 * tphi).exp() / (2.0 * eps.cos());
    let mut length = half_width / zone3 * if gamma > 0.0 { 2.0 } else { 1.15 };
    let edge = half_width;
    // With self-weight the field near the edge is singular (self-similar when q = 0):
    // the surface nodes are graded toward the edge, spacing ~ (distance)^(1 - 1/g).
    let grading = if gamma > 0.0 { GRADING } else { 1.0 };
    for _attempt in 0..8 {
        // Passive surface data ordered right to left (alpha neighbour to the left).
        // Rough base with weight: a surcharge below the weight of the first surface cell
        // (`gamma h_edge`) is raised to it, and `N_q (q_reg - qs)` is subtracted from the
        // result (the regularisation vanishes as O(h_edge) with refinement; with `qs = 0`
        // exactly the centred fan to tangency makes the beta lines cross at the edge).
        let h_edge = length * (1.0 / n as f64).powf(grading);
        let q_reg = if base == Base::Rough && gamma > 0.0 { qs.max(gamma * h_edge) } else { qs };
        let load = SurfaceLoad { sigma_n: q_reg, obliquity: 0.0 };
        let mut data = Vec::with_capacity(n + 1);
        for i in 0..=n {
            let x = edge + length * ((n - i) as f64 / n as f64).powf(grading);
            data.push(moc.traction_node(x, 0.0, -FRAC_PI_2, load, Branch::Passive)?);
        }
        let res = match base {
            Base::Smooth => smooth_base(&moc, data, edge, fan_density, s, shift)?,
            Base::Rough if gamma > 0.0 => {
                let nq = (PI * tphi).exp() * (std::f64::consts::FRAC_PI_4 + 0.5 * mat.phi).tan().powi(2);
                let extra = q_reg - qs;
                let r = match rough_base_weight(&moc, &data, edge, fan_density, shift)? {
                    Type3::Solved(r) => Some(*r),
                    Type3::Short => None,
                    // The wedge boundary leaves the edge (large surcharge): fan narrower
                    // than tangency, wedge under the last fan alpha line.
                    Type3::Type2 => rough_base(&moc, data, edge, fan_density, shift)?,
                };
                r.map(|mut r| {
                    r.qu -= nq * extra;
                    r
                })
            }
            Base::Rough => rough_base(&moc, data, edge, fan_density, shift)?,
        };
        if let Some(r) = res {
            return Ok(r);
        }
        length *= 2.0;
    }
    Err(SfrError::Solver("footing: the characteristic mesh never reached the centreline".into()))
}

/// Grading exponent of the footing surface nodes with self-weight (measured: 2 gives
/// order ~1.7 convergence of `N_gamma`, 1 (uniform) only ~0.6).
const GRADING: f64 = 2.0;

fn smooth_base(
    moc: &Moc,
    data: Vec<Node>,
    edge: f64,
    fan_density: f64,
    s: f64,
    shift: f64,
) -> Result<Option<FootingResult>> {
    let mat = moc.mat;
    let wall = Wall::new(&mat, (edge, 0.0), -FRAC_PI_2, 0.0, Branch::Passive, 1.0)?;
    let spec = March {
        data,
        inward: (0.0, -1.0),
        first: End::default(),
        last: End { fan_to: Some(-FRAC_PI_2), wall: Some(WallEnd { wall, max_len: edge }), corner_jump: false },
        fan_density,
        y_min: f64::NEG_INFINITY,
        max_nodes: crate::stress::characteristics::MAX_NODES,
    };
    let mesh = march(moc, &spec)?;
    // Base nodes, from the edge inward: the fan centre, then the wall nodes.
    let mut base: Vec<(f64, f64)> = Vec::new();
    let last_fan = mesh
        .nodes
        .iter()
        .zip(mesh.kind.iter())
        .rfind(|(_, k)| **k == crate::stress::characteristics::NodeKind::Fan)
        .map(|(n, _)| *n);
    if let Some(f) = last_fan {
        base.push((f.x, f.p * (1.0 + s)));
    }
    for (nd, k) in mesh.nodes.iter().zip(mesh.kind.iter()) {
        if *k == crate::stress::characteristics::NodeKind::Wall {
            base.push((nd.x, nd.p * (1.0 + s)));
        }
    }
    let Some(&(xl, _)) = base.last() else { return Ok(None) };
    if xl > 0.0 {
        return Ok(None);
    }
    // Trapezoid over [0, edge], clipping the last segment at x = 0.
    let mut integral = 0.0;
    for w in base.windows(2) {
        let ((x0, s0), (x1, s1)) = (w[0], w[1]);
        if x1 >= 0.0 {
            integral += 0.5 * (s0 + s1) * (x0 - x1);
        } else {
            let t = x0 / (x0 - x1);
            let sm = s0 + t * (s1 - s0);
            integral += 0.5 * (s0 + sm) * x0;
            break;
        }
    }
    let qu = integral / edge - shift;
    if !qu.is_finite() {
        return Err(SfrError::Solver(format!(
            "the bearing pressure overflowed (qu = {qu}): footing width or loads too large"
        )));
    }
    let base = base.into_iter().map(|(x, sn)| (x, sn - shift)).collect();
    Ok(Some(FootingResult { qu, fan_angle: FRAC_PI_2, solution: Solution { moc: *moc, mesh }, base }))
}

/// For a fan to `psi_end` at the edge (open end), the last fan α line: its `psi` where it
/// crosses `x = 0`, and the vertical force on the wedge above it (per unit length).
pub(crate) fn wedge_line(
    moc: &Moc,
    data: &[Node],
    edge: f64,
    psi_end: f64,
    fan_density: f64,
) -> Result<Option<(f64, f64, CharMesh)>> {
    let spec = March {
        data: data.to_vec(),
        inward: (0.0, -1.0),
        first: End::default(),
        last: End { fan_to: Some(psi_end), wall: None, corner_jump: false },
        fan_density,
        y_min: f64::NEG_INFINITY,
        max_nodes: crate::stress::characteristics::MAX_NODES,
    };
    let mesh = march(moc, &spec)?;
    let amax = mesh.ia.iter().copied().max().unwrap_or(0);
    let mut line: Vec<Node> =
        mesh.nodes.iter().zip(mesh.ia.iter()).filter(|(_, a)| **a == amax).map(|(n, _)| *n).collect();
    // Ordered from the edge downward (decreasing beta index = push order).
    if line.len() < 2 {
        return Ok(None);
    }
    line[0].x = edge;
    let Some((cross, fy, area)) = wedge_boundary(moc, line) else {
        return Ok(None);
    };
    let weight = -moc.body.1 * area;
    Ok(Some((cross.psi, fy - weight, mesh)))
}

/// A characteristic from the footing edge toward the centreline, as the boundary of the
/// rigid wedge above it: cut at `x = 0` (linear interpolation), then the vertical force of
/// the soil below on the wedge (traction `sigma·n` with `n` the normal pointing up into the
/// wedge, trapezoid rule) and the area between the line and `y = 0`. Returns the
/// centreline node, the force and the area, or `None` if the line never reaches the
/// centreline (it turns back, see `ngamma_tests.rs`).
fn wedge_boundary(moc: &Moc, mut line: Vec<Node>) -> Option<(Node, f64, f64)> {
    let kc = line.iter().position(|n| n.x <= 0.0)?;
    if kc == 0 {
        return None;
    }
    let (n0, n1) = (line[kc - 1], line[kc]);
    let t = n0.x / (n0.x - n1.x);
    let cross = Node {
        x: 0.0,
        y: n0.y + t * (n1.y - n0.y),
        p: n0.p + t * (n1.p - n0.p),
        psi: n0.psi + t * (unwrap_pi(n1.psi, n0.psi) - n0.psi),
    };
    line.truncate(kc);
    line.push(cross);
    let (mut fy, mut area) = (0.0, 0.0);
    for w in line.windows(2) {
        let (a, b) = (w[0], w[1]);
        let (dx, dy) = (b.x - a.x, b.y - a.y);
        // segment from the edge toward the centreline; its normal times length, turned
        // to point up into the wedge
        let (nx, ny) = if dx > 0.0 { (-dy, dx) } else { (dy, -dx) };
        let ty = |nd: &Node| traction(&moc.mat.tensor(nd.p, nd.psi), &Vec2::new(nx, ny)).y;
        fy += 0.5 * (ty(&a) + ty(&b));
        area += 0.5 * (a.y + b.y) * dx; // (negative y) * (negative dx) > 0
    }
    Some((cross, fy, area))
}

fn rough_base(moc: &Moc, data: Vec<Node>, edge: f64, fan_density: f64, shift: f64) -> Result<Option<FootingResult>> {
    // Bisection on the fan end: the crossing psi decreases as the fan opens.
    let target = -FRAC_PI_2;
    let f = |pe: f64| -> Result<Option<(f64, f64, CharMesh)>> { wedge_line(moc, &data, edge, pe, fan_density) };
    // lo: wider fan; hi: narrower, keeping the weightless ray pointing left of vertical.
    let (mut lo, mut hi) = (-FRAC_PI_2 - 0.5, -FRAC_PI_2 + 0.6 * moc.eps());
    let Some((plo, _, _)) = f(lo)? else { return Ok(None) };
    let Some((phi_, _, _)) = f(hi)? else { return Ok(None) };
    if (plo - target) * (phi_ - target) > 0.0 || (plo - target).is_nan() || (phi_ - target).is_nan() {
        return Err(SfrError::Solver(format!(
            "rough footing: no fan angle in [{:.3}, {:.3}] rad puts psi = -pi/2 on the centreline \
             (got {plo:.4}, {phi_:.4})",
            -lo, -hi
        )));
    }
    let rising = phi_ > plo;
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        let Some((pm, _, _)) = f(mid)? else { return Ok(None) };
        if (pm > target) == rising {
            hi = mid;
        } else {
            lo = mid;
        }
        if hi - lo < 1e-13 {
            break;
        }
    }
    let pe = 0.5 * (lo + hi);
    let Some((_, v, mesh)) = f(pe)? else { return Ok(None) };
    let qu = v / edge - shift;
    if !qu.is_finite() {
        return Err(SfrError::Solver(format!(
            "the bearing pressure overflowed (qu = {qu}): footing width or loads too large"
        )));
    }
    Ok(Some(FootingResult { qu, fan_angle: -pe, solution: Solution { moc: *moc, mesh }, base: Vec::new() }))
}

/// Outcome of [`rough_base_weight`].
enum Type3 {
    /// Solved: the wedge boundary leaves the base at `x_w < edge`.
    Solved(Box<FootingResult>),
    /// The alpha line from the edge already reaches the centreline with `psi <= -pi/2`:
    /// the wedge boundary leaves the edge itself (fan narrower than tangency).
    Type2,
    /// The lines do not reach the centreline (enlarge the surface).
    Short,
}

/// Rough base with self-weight (Martin's construction for small surcharge): centred fan at
/// the edge to tangency with the base (`psi = eps - pi`), then the base as a fully rough
/// wall (`phi_w = phi`, the base shear dragging the soil toward the centre), an envelope of
/// alpha lines, on `[x_w, edge]`; the rigid wedge is above the alpha line leaving the base
/// at `x_w`, found (by linear interpolation between the mesh's base lines) where that line
/// meets the centreline with `psi = -pi/2`. The load: base normal stress integrated over
/// `[x_w, edge]` plus the vertical force from the soil on the wedge boundary minus the
/// wedge weight.
fn rough_base_weight(moc: &Moc, data: &[Node], edge: f64, fan_density: f64, shift: f64) -> Result<Type3> {
    let mat = moc.mat;
    let eps = mat.eps();
    let wall = Wall::new(&mat, (edge, 0.0), -FRAC_PI_2, mat.phi, Branch::Passive, -1.0)?;
    let spec = March {
        data: data.to_vec(),
        inward: (0.0, -1.0),
        first: End::default(),
        last: End { fan_to: Some(eps - PI), wall: Some(WallEnd { wall, max_len: edge }), corner_jump: false },
        fan_density,
        y_min: f64::NEG_INFINITY,
        max_nodes: crate::stress::characteristics::MAX_NODES,
    };
    let mesh = march(moc, &spec)?;
    let Some(fan_last) = (0..mesh.len()).rev().find(|&k| mesh.kind[k] == crate::stress::characteristics::NodeKind::Fan)
    else {
        return Ok(Type3::Short);
    };
    // Base stations from the edge inward: (x, sigma_n*, alpha line index).
    let mut stations = vec![(edge, mesh.nodes[fan_last].p * wall.normal_ratio, mesh.ia[fan_last])];
    for k in 0..mesh.len() {
        if mesh.kind[k] == crate::stress::characteristics::NodeKind::Wall {
            stations.push((mesh.nodes[k].x, mesh.nodes[k].p * wall.normal_ratio, mesh.ia[k]));
        }
    }
    let weight_density = -moc.body.1;
    // For station j: (x_w, psi + pi/2 at the centreline, total vertical load on [0, edge]).
    let mut base_int = 0.0;
    let mut prev: Option<(f64, f64, f64)> = None;
    for j in 0..stations.len() {
        let (xw, _, a) = stations[j];
        if j > 0 {
            let ((x0, s0, _), (x1, s1, _)) = (stations[j - 1], stations[j]);
            base_int += 0.5 * (s0 + s1) * (x0 - x1);
        }
        if xw <= 0.0 {
            break;
        }
        let mut line: Vec<Node> = (0..mesh.len()).filter(|&k| mesh.ia[k] == a).map(|k| mesh.nodes[k]).collect();
        if let Some(first) = line.first_mut() {
            if j == 0 {
                first.x = edge;
            }
        }
        // Lines near the edge turn back toward the surface before the centreline (see
        // `ngamma_tests.rs`): skipped.
        let Some((cross, fy, area)) = wedge_boundary(moc, line) else {
            continue;
        };
        let load = fy - weight_density * area + base_int;
        let dpsi = unwrap_pi(cross.psi, -FRAC_PI_2) + FRAC_PI_2;
        if j == 0 && dpsi <= 0.0 {
            return Ok(Type3::Type2);
        }
        if let Some((x0, d0, v0)) = prev {
            if d0 > 0.0 && dpsi <= 0.0 {
                let t = d0 / (d0 - dpsi);
                let qu = (v0 + t * (load - v0)) / edge - shift;
                if !qu.is_finite() {
                    return Err(SfrError::Solver(format!(
                        "the bearing pressure overflowed (qu = {qu}): footing width or loads too large"
                    )));
                }
                let x_root = x0 + t * (xw - x0);
                let base = stations.iter().take_while(|st| st.0 >= x_root).map(|st| (st.0, st.1 - shift)).collect();
                return Ok(Type3::Solved(Box::new(FootingResult {
                    qu,
                    fan_angle: PI - eps,
                    solution: Solution { moc: *moc, mesh },
                    base,
                })));
            }
        }
        prev = Some((xw, dpsi, load));
    }
    Ok(Type3::Short)
}
