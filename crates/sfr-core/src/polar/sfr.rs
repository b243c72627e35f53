//! The SFR pipeline on a tensor grid, [`solve_flow`]: drift from the stress source
//! ([`super::TensorStress`]), spot equation with the boundaries' conditions, frame
//! (amplitude and rigid motion, theory §4) from the walls' motions
//! ([`super::TensorDomain::wall_speed`]), convolution with the wall baths (theory §5); and
//! the presets [`couette_2d`] and [`plate_drag_2d`], which declare a domain and an exact
//! stress state and run it.
//!
//! ## Frame
//! `u* = A u*_raw + c g_rig(s) e_t` with `g_rig = r` (rigid rotation `Omega = c`, polar)
//! or `1` (translation `U = c` along `+x`, planar). [`Frame2d::TwoWalls`] fixes `A` and
//! `c` from the `t`-averaged tangential `u*` at both `s`-walls (as
//! [`crate::oned::Frame::TwoWalls`]); [`Frame2d::OneWall`] has no rigid motion and the
//! medium beyond the other wall at rest (as [`crate::oned::Frame::OneWall`]). Rigid
//! motions need a periodic `t` (a sector's radial walls / side walls are at rest).
//! [`solve_flow`] takes the rule as [`AmplitudeRule`] and the speeds from the walls;
//! [`Frame2d`] (speeds included) remains the presets' parameter.
//!
//! ## Convolution
//! `u = A w*(u*_raw, zero beyond the walls) + w*(ũ_rigid)` where `ũ_rigid` is `c g_rig`
//! in the material and each `s`-wall's rigid motion beyond it. The second term is exact:
//! the convolution of one rigid motion over the whole plane is that motion (symmetric
//! kernel of unit integral, linear field), so `w*(ũ_rigid) = c g_rig e_t + sum_walls
//! (c_wall - c) B_wall` with `B_wall` the response to a unit rigid motion beyond the wall
//! ([`super::conv::ConvPlan::bath`]). Hence changing the frame (adding the same rigid
//! motion to both walls) changes `u` by exactly that motion, to round-off. The wall
//! speeds are the walls' tangential speeds (`c_wall = v_wall / g_rig(s_wall)`: polar
//! angular velocity `v/r`).

use super::conv::{nodes, ConvPlan};
use super::velocity::{column_bases, Basis};
use super::{
    Boundary, CellVelocity, ExactState, FaceVelocity2d, Spot2d, TensorDomain, TensorGrid, TensorStress, WallVelocity,
};
pub use crate::domain::Timings;
use crate::error::{finite, fmt_f64, positive, Result, SfrError};
use crate::mesh::{BoundaryKind, WallMotion};
use crate::oned::{solve2, Normalisation};
pub use crate::spot::SolverChoice;
use crate::stress::exact::{CouetteState, PlateDragState};
use crate::velocity::Kernel;
use rayon::prelude::*;

/// One of the two `s`-walls.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Wall {
    /// `s = s_lo` (inner wall, bottom).
    Lo,
    /// `s = s_hi` (outer wall, top).
    Hi,
}

/// How the amplitude and the rigid motion are fixed (wall speeds: tangential, along
/// `+e_t`, wall-speed units).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Frame2d {
    /// Both `s`-walls with tangential speeds `v_lo`, `v_hi`: amplitude and rigid motion.
    TwoWalls {
        /// Speed of the wall at `s_lo`.
        v_lo: f64,
        /// Speed of the wall at `s_hi`.
        v_hi: f64,
    },
    /// One wall with speed `v`, no rigid motion, the medium beyond the other wall at rest
    /// (a semi-infinite medium truncated there).
    OneWall {
        /// The moving wall.
        wall: Wall,
        /// Its speed.
        v: f64,
    },
}

impl Frame2d {
    fn speeds(&self) -> (f64, f64) {
        match *self {
            Frame2d::TwoWalls { v_lo, v_hi } => (v_lo, v_hi),
            Frame2d::OneWall { wall: Wall::Lo, v } => (v, 0.0),
            Frame2d::OneWall { wall: Wall::Hi, v } => (0.0, v),
        }
    }
}

/// The engine of [`solve_flow`]: a spot equation with its drift and conditions, and the
/// frame with the wall speeds already read from the boundaries.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Sfr2dProblem<'a> {
    /// Spot equation.
    pub spot: Spot2d<'a>,
    /// Frame rule.
    pub frame: Frame2d,
    /// The wall whose convolved speed normalises the profile (slip ratio).
    pub reference: Wall,
    /// Convolution (`None`: `u = u*`).
    pub convolution: Option<(Kernel, Normalisation)>,
    /// Linear solver of the spot equation ([`super::Spot2d::solve_with`]).
    pub solver: SolverChoice,
}

/// Solution of an SFR problem on a tensor grid. Velocities in wall-speed units.
#[derive(Debug, Clone)]
pub struct Sfr2dSolution {
    /// Grid.
    pub grid: TensorGrid,
    /// Spot density per cell (`rho = 1` in the pinned cell, if any).
    pub rho: Vec<f64>,
    /// Raw `u* = -L_s J` (amplitude 1, no rigid motion) per cell.
    pub u_star_raw: CellVelocity,
    /// `A u*_raw + rigid` per cell.
    pub u_star: CellVelocity,
    /// Convolved velocity per cell (`u_star` without convolution).
    pub u: CellVelocity,
    /// Node positions `s_lo`, the cell centres, `s_hi` (d).
    pub s: Vec<f64>,
    /// `t`-averaged spot density on the nodes (walls: log-linear extrapolation).
    pub profile_rho: Vec<f64>,
    /// `t`-averaged tangential `u*` on the nodes.
    pub profile_u_star: Vec<f64>,
    /// `t`-averaged tangential convolved `u` on the nodes.
    pub profile_u: Vec<f64>,
    /// Amplitude `A`.
    pub amplitude: f64,
    /// Rigid motion: angular velocity `Omega` (polar) or translation `U` (planar).
    pub rigid: f64,
    /// Convolved speed at the reference wall over its speed (1 without convolution).
    pub slip_ratio: f64,
    /// `max |div u*|` over the cells times the smallest cell size, over `max |u*|`.
    pub divergence: f64,
    /// Largest variation along `t` (max - min over the columns) of the normal and
    /// tangential `u*` and `u` on any row, over `max |u|` (round-off for axisymmetric /
    /// `x`-invariant problems).
    pub t_variation: f64,
    /// Relative residual of the spot solve.
    pub residual: f64,
    /// Residual of the row dropped when pinning (see [`super::Spot2dSolution`]).
    pub dropped_row_residual: f64,
    /// Linear solver used: `"direct"` or `"multigrid"`.
    pub method: &'static str,
    /// Multigrid iterations (0 for the direct solver).
    pub iterations: usize,
    /// Cells where the drift of a gridded stress is undefined (`sigma F_net = 0`:
    /// `d = 0` there); 0 for an exact state.
    pub drift_undefined: usize,
    /// Wall-clock seconds per stage: `stress` 0 (the state is given), `drift` (cells and
    /// faces), `assembly` 0 (inside `factor`), `factor` (LU assembly, or the multigrid
    /// hierarchy's setup), `solve`, `velocity` (fluxes, `u*`, frame, output fields),
    /// `convolution` (weights and application).
    pub timings: Timings,
}

impl Sfr2dSolution {
    /// `profile_u` divided by its value at the reference wall (the paper's figures).
    pub fn normalised_profile(&self, reference: Wall) -> Vec<f64> {
        let u0 = match reference {
            Wall::Lo => self.profile_u[0],
            Wall::Hi => self.profile_u[self.profile_u.len() - 1],
        };
        self.profile_u.iter().map(|v| v / u0).collect()
    }
}

fn mean(v: &[f64]) -> f64 {
    v.iter().sum::<f64>() / v.len().max(1) as f64
}

/// Tangential components of Cartesian node fields per node row (`k * nt + j`).
fn tangential(bases: &[Basis], ux: &[f64], uy: &[f64]) -> Vec<f64> {
    let nt = bases.len();
    (0..ux.len())
        .into_par_iter()
        .map(|p| {
            let (_, et) = bases[p % nt];
            ux[p] * et.0 + uy[p] * et.1
        })
        .collect()
}

/// `(normal, tangential)` components of the Cartesian node fields `(ux, uy)` times `amp`,
/// plus `add(k)` (row `k`) on the tangential one.
fn components(
    bases: &[Basis],
    ux: &[f64],
    uy: &[f64],
    amp: f64,
    add: impl Fn(usize) -> f64 + Sync,
) -> (Vec<f64>, Vec<f64>) {
    let nt = bases.len();
    let (mut a, mut b) = (vec![0.0; ux.len()], vec![0.0; ux.len()]);
    a.par_chunks_mut(nt).zip(b.par_chunks_mut(nt)).enumerate().for_each(|(k, (ra, rb))| {
        let extra = add(k);
        for (j, &(es, et)) in bases.iter().enumerate() {
            let p = k * nt + j;
            ra[j] = amp * (ux[p] * es.0 + uy[p] * es.1);
            rb[j] = amp * (ux[p] * et.0 + uy[p] * et.1) + extra;
        }
    });
    (a, b)
}

impl<'a> Sfr2dProblem<'a> {
    fn validate(&self) -> Result<()> {
        let (vl, vh) = self.frame.speeds();
        finite("v_lo", vl)?;
        finite("v_hi", vh)?;
        // speeds are in wall-speed units: the reference wall's speed sets the scale, so
        // it must be nonzero and the two speeds comparable (no overflow of the frame fix)
        let v_ref = match self.reference {
            Wall::Lo => vl,
            Wall::Hi => vh,
        };
        let big = vl.abs().max(vh.abs());
        if !(v_ref.abs() >= 1e-9 * big && v_ref != 0.0 && big <= 1e12) {
            let name = if self.reference == Wall::Lo { "v_lo" } else { "v_hi" };
            return Err(SfrError::invalid(
                name,
                v_ref,
                "a nonzero moving-wall speed, at least 1e-9 times the other wall's, both at most 1e12 in magnitude",
            ));
        }
        if let Frame2d::OneWall { v, .. } = self.frame {
            if v == 0.0 {
                return Err(SfrError::invalid("v", v, "a finite nonzero wall speed"));
            }
        }
        if matches!(self.frame, Frame2d::TwoWalls { .. }) && !self.spot.grid.periodic {
            return Err(SfrError::invalid(
                "frame",
                "TwoWalls",
                "OneWall on grids with t-walls (they are at rest: no rigid motion)",
            ));
        }
        Ok(())
    }

    /// Solves the spot equation, fixes the frame, convolves.
    pub fn solve(&self) -> Result<Sfr2dSolution> {
        self.validate()?;
        let g = *self.spot.grid;
        let (ns, nt) = (g.ns, g.nt);
        let pin = match self.reference {
            Wall::Lo => 0,
            Wall::Hi => g.idx(ns - 1, 0),
        };
        let t_start = std::time::Instant::now();
        let sol = self.spot.solve_with(pin, self.solver)?;
        let t_spot = t_start.elapsed().as_secs_f64();
        crate::cancel::check()?;
        let fv = FaceVelocity2d::from_fluxes(&sol.fluxes, self.spot.spot_size);
        let raw = fv.cell_centred(&g);
        let wall = WallVelocity::new(&self.spot, &sol);
        let div = fv.divergence(&g);
        let hmin = g.hs().min(g.g(g.s_lo) * g.ht());
        let umax = raw.max_abs().max(f64::MIN_POSITIVE);
        let divergence = div.iter().fold(0.0f64, |a, b| a.max(b.abs())) * hmin / umax;
        // node fields of the raw velocity (Cartesian), k * nt + j
        let nn = ns + 2;
        let bases = column_bases(&g);
        let (mut nx, mut ny) = (vec![0.0; nn * nt], vec![0.0; nn * nt]);
        for (j, &(es, et)) in bases.iter().enumerate() {
            let put = |v: (f64, f64)| (v.0 * es.0 + v.1 * et.0, v.0 * es.1 + v.1 * et.1);
            (nx[j], ny[j]) = put(wall.lo[j]);
            (nx[(nn - 1) * nt + j], ny[(nn - 1) * nt + j]) = put(wall.hi[j]);
        }
        nx[nt..(nn - 1) * nt].copy_from_slice(&raw.ux);
        ny[nt..(nn - 1) * nt].copy_from_slice(&raw.uy);
        let s = nodes(&g);
        let grig = |x: f64| g.g(x);
        let (v_lo, v_hi) = self.frame.speeds();
        let (c_lo, c_hi) = (v_lo / grig(g.s_lo), v_hi / grig(g.s_hi));
        let (w_lo, w_hi) = wall.mean_t();
        let (mut amp, mut rig) = match self.frame {
            Frame2d::TwoWalls { .. } => solve2(w_lo, grig(g.s_lo), w_hi, grig(g.s_hi), v_lo, v_hi)?,
            Frame2d::OneWall { wall: w, v } => {
                let u0 = if w == Wall::Lo { w_lo } else { w_hi };
                if u0 == 0.0 {
                    return Err(SfrError::Singular("u* vanishes at the moving wall".into()));
                }
                (v / u0, 0.0)
            }
        };
        let two = matches!(self.frame, Frame2d::TwoWalls { .. });
        let mut t_conv = 0.0;
        // convolution of the raw field, in tangential/normal node components
        let conv = match self.convolution {
            None => None,
            Some((kernel, norm)) => {
                let t0 = std::time::Instant::now();
                let plan = ConvPlan::new(&g, kernel, self.spot.spot_size)?;
                let (cx, cy) = plan.apply(&nx, &ny)?;
                t_conv = t0.elapsed().as_secs_f64();
                let ct = tangential(&bases, &cx, &cy);
                if norm == Normalisation::Convolved {
                    let (b0, bl) = (plan.bath(0), plan.bath(nn - 1));
                    let c1_lo = mean(&ct[..nt]);
                    let c1_hi = mean(&ct[(nn - 1) * nt..]);
                    let r_lo = v_lo - c_lo * b0.0 - c_hi * b0.1;
                    let r_hi = v_hi - c_lo * bl.0 - c_hi * bl.1;
                    (amp, rig) = if two {
                        solve2(c1_lo, grig(g.s_lo) - b0.0 - b0.1, c1_hi, grig(g.s_hi) - bl.0 - bl.1, r_lo, r_hi)?
                    } else {
                        let lo = matches!(self.frame, Frame2d::OneWall { wall: Wall::Lo, .. });
                        let (c1, r) = if lo { (c1_lo, r_lo) } else { (c1_hi, r_hi) };
                        if c1 == 0.0 {
                            return Err(SfrError::Singular("the convolved u* vanishes at the moving wall".into()));
                        }
                        (r / c1, 0.0)
                    };
                }
                Some((plan, cx, cy))
            }
        };
        // rigid parameter beyond each wall: the wall's own; in the material: `rig`
        let rigid_t = |x: f64| rig * grig(x);
        let mut u_star = CellVelocity { us: vec![0.0; g.len()], ut: vec![0.0; g.len()], ..Default::default() };
        u_star.us.par_chunks_mut(nt).zip(u_star.ut.par_chunks_mut(nt)).enumerate().for_each(|(i, (rs, rt))| {
            let rigid = rigid_t(g.sc(i));
            for j in 0..nt {
                let k = i * nt + j;
                rs[j] = amp * raw.us[k];
                rt[j] = amp * raw.ut[k] + rigid;
            }
        });
        u_star.fill_cartesian(&g);
        // node-wise final fields (normal, tangential)
        let (node_us, node_ut) = components(&bases, &nx, &ny, amp, |k| rigid_t(s[k]));
        let profile_u_star: Vec<f64> = (0..nn).map(|k| mean(&node_ut[k * nt..(k + 1) * nt])).collect();
        let (conv_us, conv_ut) = match &conv {
            None => (node_us.clone(), node_ut.clone()),
            Some((plan, cx, cy)) => components(&bases, cx, cy, amp, |k| {
                let (bl, bh) = plan.bath(k);
                rigid_t(s[k]) + (c_lo - rig) * bl + (c_hi - rig) * bh
            }),
        };
        let profile_u: Vec<f64> = (0..nn).map(|k| mean(&conv_ut[k * nt..(k + 1) * nt])).collect();
        let mut u = CellVelocity {
            us: conv_us[nt..(nn - 1) * nt].to_vec(),
            ut: conv_ut[nt..(nn - 1) * nt].to_vec(),
            ..Default::default()
        };
        u.fill_cartesian(&g);
        let scale = u.max_abs().max(u_star.max_abs()).max(f64::MIN_POSITIVE);
        let t_variation = [&node_us, &node_ut, &conv_us, &conv_ut]
            .par_iter()
            .flat_map(|f| f.par_chunks(nt))
            .map(|row| {
                let (lo, hi) = row.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| (a.min(v), b.max(v)));
                (hi - lo) / scale
            })
            .reduce(|| 0.0, f64::max);
        let (v_ref, u_ref) = match self.reference {
            Wall::Lo => (v_lo, profile_u[0]),
            Wall::Hi => (v_hi, profile_u[nn - 1]),
        };
        let slip_ratio = if self.convolution.is_some() && v_ref != 0.0 { u_ref / v_ref } else { 1.0 };
        let mut profile_rho = Vec::with_capacity(nn);
        let col_mean = |i: usize| mean(&sol.rho[i * nt..(i + 1) * nt]);
        profile_rho.push(super::extrapolate(col_mean(0), col_mean(1)));
        profile_rho.extend((0..ns).map(col_mean));
        profile_rho.push(super::extrapolate(col_mean(ns - 1), col_mean(ns - 2)));
        if u.ux.iter().chain(&u_star.ux).chain(&profile_u).any(|v| !v.is_finite()) {
            return Err(SfrError::Solver("non-finite velocity on the tensor grid".into()));
        }
        Ok(Sfr2dSolution {
            grid: g,
            rho: sol.rho,
            u_star_raw: raw,
            u_star,
            u,
            s,
            profile_rho,
            profile_u_star,
            profile_u,
            amplitude: amp,
            rigid: rig,
            slip_ratio,
            divergence,
            t_variation,
            residual: sol.residual,
            dropped_row_residual: sol.dropped_row_residual,
            method: sol.method,
            iterations: sol.iterations,
            drift_undefined: 0,
            timings: Timings {
                factor: sol.setup_seconds,
                solve: sol.solve_seconds,
                velocity: t_start.elapsed().as_secs_f64() - t_spot - t_conv
                    + (t_spot - sol.setup_seconds - sol.solve_seconds),
                convolution: t_conv,
                ..Default::default()
            },
        })
    }
}

/// How the drift reaches the `s`-faces.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum FaceDrift {
    /// Exact on the `s`-faces and walls (as [`crate::oned`]; default): exact stress
    /// states only ([`super::TensorStress::Exact`]).
    #[default]
    Exact,
    /// Mean of the two cells (the generic rule of [`super::Spot2d`]).
    CellMean,
}

/// How the amplitude and the rigid motion are fixed from the walls' speeds (the wall
/// speeds themselves come from the domain's boundaries, [`TensorDomain::wall_speed`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum AmplitudeRule {
    /// Both `s`-walls: amplitude and rigid motion ([`Frame2d::TwoWalls`]).
    TwoWalls,
    /// One moving wall, no rigid motion, the medium beyond the other wall at rest (that
    /// wall must be at rest; [`Frame2d::OneWall`]).
    OneWall(Wall),
}

/// Parameters of [`solve_flow`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TensorFlowParams {
    /// `L_s` (d).
    pub spot_size: f64,
    /// Kernel and normalisation (`None`: `u = u*`).
    pub convolution: Option<(Kernel, Normalisation)>,
    /// Amplitude rule.
    pub amplitude: AmplitudeRule,
    /// The wall whose convolved speed normalises the profile (slip ratio); its speed
    /// must be nonzero.
    pub reference: Wall,
    /// Linear solver of the spot equation.
    pub solver: SolverChoice,
    /// Face drift rule ([`FaceDrift::CellMean`] for a gridded stress).
    pub faces: FaceDrift,
}

/// The SFR on a labelled tensor grid: drift from the stress source, spot equation with
/// the boundaries' spot conditions, frame from the walls' motions (theory §4),
/// convolution with the wall baths (theory §5).
///
/// A wall-driven flow: both `s`-sides must be walls, each with one rigid motion
/// tangential to it ([`TensorDomain::wall_speed`]), and the `t`-sides of a closed grid
/// walls at rest. Errors name the offending boundary or parameter.
pub fn solve_flow(domain: &TensorDomain, stress: &TensorStress, p: &TensorFlowParams) -> Result<Sfr2dSolution> {
    domain.validate()?;
    let g = &domain.grid;
    let (v_lo, v_hi) = (domain.wall_speed(Wall::Lo)?, domain.wall_speed(Wall::Hi)?);
    domain.check_t_walls_at_rest()?;
    let frame = match p.amplitude {
        AmplitudeRule::TwoWalls => Frame2d::TwoWalls { v_lo, v_hi },
        AmplitudeRule::OneWall(wall) => {
            let (v, far, far_labels) = match wall {
                Wall::Lo => (v_lo, v_hi, &domain.s_hi),
                Wall::Hi => (v_hi, v_lo, &domain.s_lo),
            };
            if far != 0.0 {
                let name = &domain.boundaries[far_labels[0] as usize].name;
                return Err(SfrError::invalid(
                    "amplitude",
                    format!("one moving wall, but '{name}' moves at {}", fmt_f64(far)),
                    "the two-wall rule, or the other wall at rest (one-wall rule: the medium beyond it at rest)",
                ));
            }
            Frame2d::OneWall { wall, v }
        }
    };
    let t0 = std::time::Instant::now();
    let (drift, undefined) = stress.drift(g, p.faces)?;
    let t_drift = t0.elapsed().as_secs_f64();
    let bcs = domain.bcs();
    let spot = Spot2d { grid: g, drift: &drift, spot_size: p.spot_size, bcs: &bcs };
    let problem = Sfr2dProblem { spot, frame, reference: p.reference, convolution: p.convolution, solver: p.solver };
    let mut sol = problem.solve()?;
    sol.drift_undefined = undefined;
    sol.timings.drift = t_drift;
    Ok(sol)
}

/// The float angular velocity `omega` of a circular wall of radius `r` about the origin
/// with tangential speed `v` (`Fixed` for `v = 0`): among `v/r` and its neighbours within
/// two ulps, the first whose product with `r` rounds to `v` (else `v/r`), so that the
/// speed the frame reads back ([`super::tangential_speed`], `omega r`) is `v` itself
/// wherever a float `omega` allows it.
pub(super) fn rotation_with_speed(v: f64, r: f64) -> WallMotion {
    if v == 0.0 {
        return WallMotion::Fixed;
    }
    let w0 = v / r;
    let b = w0.to_bits();
    let omega = [b, b.wrapping_add(1), b.wrapping_sub(1), b.wrapping_add(2), b.wrapping_sub(2)]
        .into_iter()
        .map(f64::from_bits)
        .find(|w| w * r == v)
        .unwrap_or(w0);
    WallMotion::Rotating { omega, cx: 0.0, cy: 0.0 }
}

/// A wall of a planar grid translating along `+x` at `v` (`Fixed` for `v = 0`).
fn translation(v: f64) -> WallMotion {
    if v == 0.0 {
        WallMotion::Fixed
    } else {
        WallMotion::Translating { vx: v, vy: 0.0 }
    }
}

/// The wall speeds `(s_lo, s_hi)` and the amplitude rule of a preset's frame (finite
/// speeds, named as the frame's).
fn frame_walls(frame: &Frame2d) -> Result<(f64, f64, AmplitudeRule)> {
    let (v_lo, v_hi) = frame.speeds();
    finite("v_lo", v_lo)?;
    finite("v_hi", v_hi)?;
    let rule = match *frame {
        Frame2d::TwoWalls { .. } => AmplitudeRule::TwoWalls,
        Frame2d::OneWall { wall, .. } => AmplitudeRule::OneWall(wall),
    };
    Ok((v_lo, v_hi, rule))
}

fn wall(name: &str, motion: WallMotion) -> Boundary {
    Boundary { name: name.into(), kind: BoundaryKind::Wall(motion) }
}

/// Number of cells of `len` at about `cell` (at least 4).
fn cells(name: &'static str, len: f64, cell: f64) -> Result<usize> {
    positive(name, cell)?;
    let n = (len / cell).round();
    if !(n >= 4.0 && n <= crate::mesh::MAX_CELLS as f64) {
        return Err(SfrError::invalid(
            name,
            cell,
            format!("a cell giving between 4 and {} cells over {len}", crate::mesh::MAX_CELLS),
        ));
    }
    Ok(n as usize)
}

/// Annular Couette on a full annulus (paper §IV.B, theory §2): fully rough inner wall of
/// radius `r_w` (d), outer wall at `r_outer`, no gravity; stress state
/// [`CouetteState`] (inner wall turning anticlockwise relative to the material: the
/// drift of [`crate::oned::couette_drift`]).
#[derive(Debug, Clone, Copy)]
pub struct Couette2dParams {
    /// Friction angle (degrees).
    pub phi_deg: f64,
    /// `L_s` (d).
    pub spot_size: f64,
    /// Inner radius (d).
    pub r_w: f64,
    /// Outer radius (d).
    pub r_outer: f64,
    /// Radial cell (d).
    pub cell: f64,
    /// Tangential cell at `r_outer` (d), at most `L_s/2`.
    pub cell_t: f64,
    /// Frame: default `TwoWalls { v_lo: 1, v_hi: 0 }` (as [`crate::oned::couette`]).
    pub frame: Frame2d,
    /// Kernel and normalisation (`None`: no convolution).
    pub convolution: Option<(Kernel, Normalisation)>,
    /// Face drift rule.
    pub faces: FaceDrift,
    /// Linear solver of the spot equation (`Auto`: as on Cartesian grids).
    pub solver: SolverChoice,
}

/// `(radial, azimuthal)` cells of the annular Couette grid (the plan of [`couette_2d`],
/// also used by the memory estimate).
pub fn couette_2d_shape(r_w: f64, r_outer: f64, cell: f64, cell_t: f64) -> Result<(usize, usize)> {
    let nr = cells("cell", r_outer - r_w, cell)?;
    positive("cell_t", cell_t)?;
    let nth = ((std::f64::consts::TAU * r_outer / cell_t).ceil() as usize).max(3);
    Ok((nr, nth))
}

/// `(cells along y, cells along x)` of the plate-drag grid (the plan of
/// [`plate_drag_2d`]).
pub fn plate_drag_2d_shape(depth: f64, width: f64, cell: f64, cell_t: f64) -> Result<(usize, usize)> {
    Ok((cells("cell", depth, cell)?, cells("cell_t", width, cell_t)?))
}

/// Solves [`Couette2dParams`]; the reference wall is the inner one.
pub fn couette_2d(c: &Couette2dParams) -> Result<Sfr2dSolution> {
    let st = CouetteState::new(c.phi_deg, c.r_w, 1.0)?;
    positive("r_outer", c.r_outer)?;
    if c.r_outer <= c.r_w {
        return Err(SfrError::invalid("r_outer", c.r_outer, format!("> r_w = {}", c.r_w)));
    }
    let (nr, nth) = couette_2d_shape(c.r_w, c.r_outer, c.cell, c.cell_t)?;
    let grid = TensorGrid::annulus(c.r_w, c.r_outer, nr, nth)?;
    let (v_in, v_out, amplitude) = frame_walls(&c.frame)?;
    let domain = TensorDomain::walled(
        grid,
        wall("inner wall", rotation_with_speed(v_in, c.r_w)),
        wall("outer wall", rotation_with_speed(v_out, c.r_outer)),
        None,
    )?;
    let stress = TensorStress::Exact(ExactState::Couette(st));
    let params = TensorFlowParams {
        spot_size: c.spot_size,
        convolution: c.convolution,
        amplitude,
        reference: Wall::Lo,
        solver: c.solver,
        faces: c.faces,
    };
    solve_flow(&domain, &stress, &params)
}

/// Plate dragging (paper §IV.C, theory §2) on a planar grid periodic in `x`: rough plate at
/// `y = 0` moving along `+x` ([`PlateDragState`] with direction `+1`), bed below down to
/// `y = -depth`.
#[derive(Debug, Clone, Copy)]
pub struct Plate2dParams {
    /// Friction angle (degrees).
    pub phi_deg: f64,
    /// `L_s` (d).
    pub spot_size: f64,
    /// `q0 = p0/f_g` at the plate (d).
    pub q0: f64,
    /// Bed depth (d).
    pub depth: f64,
    /// Period in `x` (d).
    pub width: f64,
    /// Cell along `y` (d).
    pub cell: f64,
    /// Cell along `x` (d), at most `L_s/2`.
    pub cell_t: f64,
    /// Frame: `OneWall { wall: Hi, v: 1 }` (semi-infinite bed, as
    /// [`crate::oned::PlateParams::semi_infinite`]) or `TwoWalls { v_lo: W, v_hi: V }`.
    pub frame: Frame2d,
    /// Kernel and normalisation.
    pub convolution: Option<(Kernel, Normalisation)>,
    /// Face drift rule.
    pub faces: FaceDrift,
    /// Linear solver of the spot equation (`Auto`: as on Cartesian grids).
    pub solver: SolverChoice,
}

/// Solves [`Plate2dParams`]; the reference wall is the plate (upper). Nodes run from the
/// bed (`s[0] = -depth`) to the plate (`s[last] = 0`).
pub fn plate_drag_2d(c: &Plate2dParams) -> Result<Sfr2dSolution> {
    let st = PlateDragState::new(c.phi_deg, c.q0, 1.0)?;
    positive("depth", c.depth)?;
    positive("width", c.width)?;
    let (ny, nx) = plate_drag_2d_shape(c.depth, c.width, c.cell, c.cell_t)?;
    let grid = TensorGrid::planar(-c.depth, 0.0, 0.0, c.width, ny, nx, true)?;
    let (v_bed, v_plate, amplitude) = frame_walls(&c.frame)?;
    let domain =
        TensorDomain::walled(grid, wall("bed", translation(v_bed)), wall("plate", translation(v_plate)), None)?;
    let stress = TensorStress::Exact(ExactState::PlateDrag(st));
    let params = TensorFlowParams {
        spot_size: c.spot_size,
        convolution: c.convolution,
        amplitude,
        reference: Wall::Hi,
        solver: c.solver,
        faces: c.faces,
    };
    solve_flow(&domain, &stress, &params)
}
