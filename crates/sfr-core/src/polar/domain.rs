//! The labelled tensor-grid domain ([`TensorDomain`]): a [`TensorGrid`] whose boundary
//! faces carry named [`Boundary`]s of the one boundary vocabulary
//! ([`crate::mesh::BoundaryKind`]), the same convention as the Cartesian
//! [`crate::domain::Domain`]. The spot conditions are the kinds' own
//! ([`crate::mesh::BoundaryKind::face_bc`]); the wall speeds of the frame (theory §4) are the
//! walls' [`WallMotion`]s ([`TensorDomain::wall_speed`]).

use super::sfr::Wall;
use super::{Bcs2d, Metric, TensorGrid};
pub use crate::domain::Boundary;
use crate::error::{fmt_f64, Result, SfrError};
use crate::mesh::{BoundaryKind, WallMotion};

/// A tensor grid with named boundaries on its boundary faces.
///
/// `s_lo`, `s_hi` hold the boundary index (into `boundaries`) of each face at `s = s_lo`
/// / `s = s_hi`, one per column (`nt`, along `+t`); `t_lo`, `t_hi` one per row (`ns`,
/// along `+s`) at `t = t_lo` / `t = t_hi`, empty on a periodic grid. Build it with
/// [`TensorDomain::new`] (or [`TensorDomain::walled`]), which validates it.
#[derive(Debug, Clone, PartialEq)]
pub struct TensorDomain {
    /// The grid.
    pub grid: TensorGrid,
    /// The boundaries (names unique).
    pub boundaries: Vec<Boundary>,
    /// Boundary index of each face at `s = s_lo` (`nt`).
    pub s_lo: Vec<u32>,
    /// Boundary index of each face at `s = s_hi` (`nt`).
    pub s_hi: Vec<u32>,
    /// Boundary index of each face at `t = t_lo` (`ns`; empty when periodic).
    pub t_lo: Vec<u32>,
    /// Boundary index of each face at `t = t_hi` (`ns`; empty when periodic).
    pub t_hi: Vec<u32>,
}

impl TensorDomain {
    /// A validated domain from its parts (see the struct docs for the face order).
    pub fn new(
        grid: TensorGrid,
        boundaries: Vec<Boundary>,
        s_lo: Vec<u32>,
        s_hi: Vec<u32>,
        t_lo: Vec<u32>,
        t_hi: Vec<u32>,
    ) -> Result<Self> {
        let d = TensorDomain { grid, boundaries, s_lo, s_hi, t_lo, t_hi };
        d.validate()?;
        Ok(d)
    }

    /// One boundary per side: `lo` on every `s_lo` face, `hi` on every `s_hi` face and,
    /// on a grid closed in `t`, `t_walls = (at t_lo, at t_hi)` (`None` on a periodic grid).
    /// The boundaries are numbered `lo, hi[, t_lo, t_hi]`.
    pub fn walled(grid: TensorGrid, lo: Boundary, hi: Boundary, t_walls: Option<(Boundary, Boundary)>) -> Result<Self> {
        let (nt, ns) = (grid.nt, grid.ns);
        let mut boundaries = vec![lo, hi];
        let (t_lo, t_hi) = match t_walls {
            Some((a, b)) => {
                boundaries.extend([a, b]);
                (vec![2; ns], vec![3; ns])
            }
            None => (Vec::new(), Vec::new()),
        };
        Self::new(grid, boundaries, vec![0; nt], vec![1; nt], t_lo, t_hi)
    }

    fn sides(&self) -> [(&'static str, &Vec<u32>, usize); 4] {
        let g = &self.grid;
        let ends = if g.periodic { 0 } else { g.ns };
        [("s_lo", &self.s_lo, g.nt), ("s_hi", &self.s_hi, g.nt), ("t_lo", &self.t_lo, ends), ("t_hi", &self.t_hi, ends)]
    }

    /// Checks names (non-empty, unique), kinds ([`BoundaryKind::validate`]), and that every
    /// boundary face is labelled with an index in range (a periodic grid has no `t`-faces).
    pub fn validate(&self) -> Result<()> {
        let nb = self.boundaries.len();
        Boundary::validate_all(&self.boundaries)?;
        for (name, v, n) in self.sides() {
            if v.len() != n {
                let why = if n == 0 { " (the grid is periodic in t)" } else { "" };
                return Err(SfrError::Shape(format!("{name} side has {} labels, expected {n}{why}", v.len())));
            }
            if let Some(b) = v.iter().find(|b| **b as usize >= nb) {
                return Err(SfrError::invalid("face label", b, format!("boundary indices in [0, {nb})")));
            }
        }
        Ok(())
    }

    /// The spot equation's condition on every boundary face: each face's kind's
    /// [`BoundaryKind::face_bc`].
    pub fn bcs(&self) -> Bcs2d {
        let bc = |v: &[u32]| v.iter().map(|b| self.boundaries[*b as usize].kind.face_bc()).collect();
        Bcs2d { s_lo: bc(&self.s_lo), s_hi: bc(&self.s_hi), t_lo: bc(&self.t_lo), t_hi: bc(&self.t_hi) }
    }

    /// The boundaries on the faces of an `s`-side, each once, in face order.
    fn side_boundaries(&self, labels: &[u32]) -> Vec<&Boundary> {
        let mut seen: Vec<u32> = Vec::new();
        for b in labels {
            if !seen.contains(b) {
                seen.push(*b);
            }
        }
        seen.iter().map(|b| &self.boundaries[*b as usize]).collect()
    }

    /// Tangential speed along `+e_t` of the wall on the `s`-side `wall` (the frame's wall
    /// speed, theory §4): every face of that side must be a wall, all with the same
    /// speed ([`tangential_speed`]).
    pub fn wall_speed(&self, wall: Wall) -> Result<f64> {
        let g = &self.grid;
        let (labels, s) = match wall {
            Wall::Lo => (&self.s_lo, g.s_lo),
            Wall::Hi => (&self.s_hi, g.s_hi),
        };
        let mut speed: Option<(f64, &str)> = None;
        for b in self.side_boundaries(labels) {
            let v = match b.kind {
                BoundaryKind::Wall(m) => tangential_speed(g, &m, s, &b.name)?,
                k => {
                    return Err(SfrError::invalid(
                        "boundary",
                        format!("'{}' ({}) on the s = {} side", b.name, k.describe(), fmt_f64(s)),
                        "walls on both s-sides of a tensor-grid flow (a wall-driven flow, theory §4)",
                    ))
                }
            };
            match speed {
                Some((u, first)) if u.to_bits() != v.to_bits() => {
                    return Err(SfrError::invalid(
                        "boundary",
                        format!("'{}' (speed {}) beside '{first}' (speed {})", b.name, fmt_f64(v), fmt_f64(u)),
                        "one rigid motion per s-wall (the frame and the wall's bath take one speed)",
                    ))
                }
                Some(_) => {}
                None => speed = Some((v, &b.name)),
            }
        }
        Ok(speed.map_or(0.0, |(v, _)| v))
    }

    /// Checks that every `t`-face (a sector's radial walls, side walls) is a wall at rest:
    /// the convolution takes a bath at rest beyond them ([`super::conv`]).
    pub fn check_t_walls_at_rest(&self) -> Result<()> {
        for b in self.side_boundaries(&self.t_lo).into_iter().chain(self.side_boundaries(&self.t_hi)) {
            let at_rest = match b.kind {
                BoundaryKind::Wall(m) => is_at_rest(&m),
                _ => false,
            };
            if !at_rest {
                return Err(SfrError::invalid(
                    "boundary",
                    format!("'{}' ({}, {:?}) on a t-side", b.name, b.kind.describe(), b.kind),
                    "walls at rest on the t-sides (a sector's radial walls / side walls: their bath is at rest)",
                ));
            }
        }
        Ok(())
    }
}

/// A motion whose velocity vanishes everywhere.
fn is_at_rest(m: &WallMotion) -> bool {
    match *m {
        WallMotion::Fixed => true,
        WallMotion::Translating { vx, vy } => vx == 0.0 && vy == 0.0,
        WallMotion::Rotating { omega, .. } => omega == 0.0,
    }
}

/// Tangential speed along `+e_t` of a wall with motion `m` lying on the curve `s` of the
/// grid: polar, a rotation about the grid's centre `(0, 0)` gives `omega s`; planar, a
/// translation along `x` gives `vx`; a motion at rest gives 0. Any other motion (a
/// rotation about another centre, a translation of a circular wall, a velocity normal
/// to a planar wall) is not a rigid motion tangential to the wall and is refused, naming
/// the boundary `name`.
pub fn tangential_speed(g: &TensorGrid, m: &WallMotion, s: f64, name: &str) -> Result<f64> {
    if is_at_rest(m) {
        return Ok(0.0);
    }
    match (g.metric, *m) {
        (Metric::Polar, WallMotion::Rotating { omega, cx, cy }) if cx == 0.0 && cy == 0.0 => Ok(omega * s),
        (Metric::Planar, WallMotion::Translating { vx, vy: 0.0 }) => Ok(vx),
        (metric, m) => {
            let allowed = match metric {
                Metric::Polar => format!(
                    "a rotation about the grid's centre (cx = cy = 0) or a wall at rest: the rigid motions tangential to the circle r = {}",
                    fmt_f64(s)
                ),
                Metric::Planar => format!(
                    "a translation along x (vy = 0) or a wall at rest: the rigid motions tangential to the line y = {}",
                    fmt_f64(s)
                ),
            };
            Err(SfrError::invalid("wall motion", format!("'{name}': {m:?}"), allowed))
        }
    }
}
