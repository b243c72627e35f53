//! The lattice march: Cauchy data on a non-characteristic curve, with optional centred
//! fans and straight walls at its two ends (Cauchy and mixed problems).
//!
//! Indexing. The data nodes `S_0 .. S_n` are ordered so that the interior node computed
//! from the α neighbour `S_{i+1}` and the β neighbour `S_i` lies inside the material
//! (checked against [`March::inward`]). Data node `S_i` is the crossing of α line `i`
//! and β line `i`; node `(a, b)` is the crossing of α line `a` and β line `b`, computed
//! from `(a, b+1)` (its α neighbour) and `(a-1, b)` (its β neighbour). α lines are
//! swept in increasing `a`, each from its top (largest `b`) down.
//!
//! - **First end** (at `S_0`): α lines arrive there. With a wall, α line `a` ends on the
//!   wall at a wall node, which starts β line `b_lo - 1` (a reflection). A centred fan
//!   at the corner `S_0` is a fan of β lines (degenerate α line 0).
//! - **Last end** (at `S_n`): β lines arrive there. With a wall, each β line ends on the
//!   wall at a wall node which starts a new α line. A centred fan at `S_n` is a fan of α
//!   lines `n+1 .. n+m` (degenerate β line `n`).
//! - An **open** end (no wall) bounds the domain of dependence by the outermost
//!   characteristic from that end.
//!
//! When a wall's `psi` differs from the data at its corner, a centred fan to the wall
//! value is inserted automatically (a stress singularity at the corner; the
//! alternative, a stress discontinuity, is not constructed). An explicit fan angle can be
//! given instead (a footing edge: fan, then the base as a wall).

use super::{check_step, CharMesh, Family, Moc, Node, NodeKind, Wall};
use crate::error::{Result, SfrError};

/// A wall at one end of the Cauchy data, starting at that end's corner.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WallEnd {
    /// The wall line and its `psi`.
    pub wall: Wall,
    /// Extent along the wall from the corner (d) after which the wall ends (the first
    /// wall node beyond it is kept, then that end becomes open). `f64::INFINITY` for
    /// an unbounded wall.
    pub max_len: f64,
}

/// Boundary treatment at one end of the data.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct End {
    /// Explicit centred fan at the corner, to this `psi` (rad, unwrapped as given).
    pub fan_to: Option<f64>,
    /// Wall starting at the corner.
    pub wall: Option<WallEnd>,
    /// With a wall and no explicit fan: `false` (default) inserts a centred fan from the
    /// corner value of `psi` to the wall value; `true` lets `psi` jump at the corner
    /// (the first wall node takes the wall value directly): a numerically smeared
    /// stress discontinuity, first order near the corner, used where the fan would turn
    /// the wrong way (characteristics would cross).
    pub corner_jump: bool,
}

/// A lattice march problem.
#[derive(Debug, Clone, PartialEq)]
pub struct March {
    /// Cauchy data, ordered (see the module docs).
    pub data: Vec<Node>,
    /// Any vector pointing from the data curve into the material.
    pub inward: (f64, f64),
    /// Treatment at `S_0`.
    pub first: End,
    /// Treatment at `S_n`.
    pub last: End,
    /// Fan resolution: steps per radian of `psi` jump (at least one step per fan).
    pub fan_density: f64,
    /// Stop creating new α lines at the last wall once a wall node lies below this `y`.
    pub y_min: f64,
    /// Maximum number of nodes (error when exceeded).
    pub max_nodes: usize,
}

struct Line {
    b_hi: i64,
    nodes: Vec<u32>,
}

impl Line {
    fn get(&self, b: i64) -> Option<u32> {
        let k = self.b_hi - b;
        if k < 0 {
            return None;
        }
        self.nodes.get(k as usize).copied()
    }
    fn b_lo(&self) -> i64 {
        self.b_hi - self.nodes.len() as i64 + 1
    }
}

fn fan_steps(density: f64, dpsi: f64) -> usize {
    // Saturating float-to-int cast; Moc::fan rejects absurd counts.
    ((dpsi.abs() * density).ceil() as usize).clamp(1, super::MAX_FAN_STEPS + 1)
}

/// Runs the march and returns the mesh. Errors: invalid data, wrong orientation of the
/// data, crossing characteristics (forming shock) with their location, node budget (as an
/// invalid `n`, the user's count of surface intervals, not the budget itself).
pub fn march(moc: &Moc, spec: &March) -> Result<CharMesh> {
    march_mesh(moc, spec).map_err(|e| match e {
        SfrError::InvalidParameter { name: "nodes", .. } => {
            let n = spec.data.len().saturating_sub(1);
            let budget = spec.max_nodes.min(super::MAX_NODES);
            SfrError::invalid(
                "n",
                n,
                format!("fewer surface nodes: with n = {n} the characteristic mesh exceeds {budget} nodes"),
            )
        }
        e => e,
    })
}

fn march_mesh(moc: &Moc, spec: &March) -> Result<CharMesh> {
    let n = spec.data.len();
    if n < 2 {
        return Err(SfrError::invalid("data", n, "at least 2 Cauchy data nodes"));
    }
    for (k, d) in spec.data.iter().enumerate() {
        if !(d.x.is_finite() && d.y.is_finite() && d.p.is_finite() && d.psi.is_finite() && d.p >= 0.0) {
            return Err(SfrError::invalid(
                "data",
                format!("node {k} = ({}, {}, p = {}, psi = {})", d.x, d.y, d.p, d.psi),
                "finite values with p >= 0",
            ));
        }
    }
    if !(spec.fan_density.is_finite() && spec.fan_density > 0.0) {
        return Err(SfrError::invalid("fan_density", spec.fan_density, "a finite number > 0 (steps per radian)"));
    }
    if spec.y_min.is_nan() {
        return Err(SfrError::invalid("y_min", spec.y_min, "a number (or -inf)"));
    }
    let max_nodes = spec.max_nodes.min(super::MAX_NODES);
    // Unwrap the data psi continuously.
    let mut data = spec.data.clone();
    for k in 1..n {
        data[k].psi = super::unwrap_pi(data[k].psi, data[k - 1].psi);
    }
    let scale =
        data.windows(2).map(|w| (w[1].x - w[0].x).abs() + (w[1].y - w[0].y).abs()).fold(f64::INFINITY, f64::min);
    if scale.is_nan() || scale <= 0.0 {
        return Err(SfrError::invalid("data", "coincident nodes", "distinct Cauchy data points"));
    }
    // Orientation check on the first pair.
    let probe = moc.interior(&data[1], &data[0])?.node;
    let (mx, my) = (0.5 * (data[0].x + data[1].x), 0.5 * (data[0].y + data[1].y));
    if (probe.x - mx) * spec.inward.0 + (probe.y - my) * spec.inward.1 <= 0.0 {
        return Err(SfrError::invalid(
            "data",
            "order of the Cauchy data",
            "the reverse order: the first interior node falls outside the material",
        ));
    }

    let mut mesh = CharMesh::default();
    let mut lines: Vec<Line> = Vec::new();
    let (mut ref_a, mut ref_b, mut ref_w1, mut ref_w2) = (0.0, 0.0, 0.0, 0.0);
    let mut first_wall = spec.first.wall;
    let mut last_wall = spec.last.wall;

    // First-end fan (beta lines radial at S_0), explicit or to the wall psi.
    let first_target = match (spec.first.fan_to, first_wall) {
        (Some(t), Some(w)) => {
            if (super::unwrap_pi(w.wall.psi, t) - t).abs() > 1e-9 {
                return Err(SfrError::invalid("fan_to", t, "the wall psi (mod pi) when a wall follows the fan"));
            }
            Some(t)
        }
        (Some(t), None) => Some(t),
        (None, Some(w)) => {
            let t = super::unwrap_pi(w.wall.psi, data[0].psi);
            ((t - data[0].psi).abs() > 1e-12 && !spec.first.corner_jump).then_some(t)
        }
        (None, None) => None,
    };
    let last_target = match (spec.last.fan_to, last_wall) {
        (Some(t), Some(w)) => {
            if (super::unwrap_pi(w.wall.psi, t) - t).abs() > 1e-9 {
                return Err(SfrError::invalid("fan_to", t, "the wall psi (mod pi) when a wall follows the fan"));
            }
            Some(t)
        }
        (Some(t), None) => Some(t),
        (None, Some(w)) => {
            let t = super::unwrap_pi(w.wall.psi, data[n - 1].psi);
            ((t - data[n - 1].psi).abs() > 1e-12 && !spec.last.corner_jump).then_some(t)
        }
        (None, None) => None,
    };

    // Line 0: S_0 and the first-end fan.
    {
        let i0 = mesh.push(data[0], 0, 0, -1, -1, NodeKind::Data)?;
        let mut nodes = vec![i0];
        if let Some(t) = first_target {
            let fan = moc.fan(&data[0], t, fan_steps(spec.fan_density, t - data[0].psi), Family::Beta)?;
            for (j, f) in fan.iter().enumerate().skip(1) {
                let prev = *nodes.last().unwrap_or(&i0) as i64;
                let k = mesh.push(*f, 0, -(j as i64), prev, -1, NodeKind::Fan)?;
                nodes.push(k);
            }
        }
        lines.push(Line { b_hi: 0, nodes });
    }
    let n_last_fan = match last_target {
        Some(t) => fan_steps(spec.fan_density, t - data[n - 1].psi),
        None => 0,
    };
    let last_fan = match last_target {
        Some(t) => moc.fan(&data[n - 1], t, n_last_fan, Family::Alpha)?,
        None => Vec::new(),
    };
    let mut a: i64 = 0;
    let mut stop_after = false;
    loop {
        a += 1;
        if stop_after {
            break;
        }
        crate::cancel::check()?; // once per characteristic line: Ctrl-C within one line's work
        let Some(prev) = lines.last() else { break };
        let (pb_hi, pb_lo) = (prev.b_hi, prev.b_lo());
        // Start node of line a.
        let (start, b_hi) = if (a as usize) < n {
            let k = mesh.push(data[a as usize], a, a, -1, -1, NodeKind::Data)?;
            (k, a)
        } else if (a as usize) < n + n_last_fan {
            let j = a as usize - (n - 1);
            let f = last_fan[j];
            let pb = prev.get(n as i64 - 1).map(|v| v as i64).unwrap_or(-1);
            let k = mesh.push(f, a, n as i64 - 1, -1, pb, NodeKind::Fan)?;
            (k, n as i64 - 1)
        } else if let Some(w) = last_wall {
            let b = pb_hi - 1;
            if b < pb_lo {
                break;
            }
            let Some(from) = prev.get(b) else { break };
            let fnode = mesh.nodes[from as usize];
            let (node, t) = moc.wall_node(&fnode, Family::Beta, &w.wall)?;
            check_step(t, &mut ref_w2, scale, Family::Beta, &node)?;
            let k = mesh.push(node, a, b, -1, from as i64, NodeKind::Wall)?;
            mesh.add_cell([Some(k), Some(from), prev.get(b + 1), None]);
            if w.wall.coordinate(node.x, node.y).abs() > w.max_len {
                last_wall = None;
                stop_after = true;
            }
            if node.y < spec.y_min {
                stop_after = true;
            }
            (k, b)
        } else {
            break;
        };
        let mut nodes = vec![start];
        let mut b = b_hi - 1;
        // Interior nodes down to the previous line's lowest beta index.
        while b >= pb_lo {
            let Some(prev) = lines.last() else { break };
            let Some(bn) = prev.get(b) else { break };
            let an = *nodes.last().unwrap_or(&start);
            let (na, nb) = (mesh.nodes[an as usize], mesh.nodes[bn as usize]);
            let st = moc.interior(&na, &nb)?;
            check_step(st.s_alpha, &mut ref_a, scale, Family::Alpha, &st.node)?;
            check_step(st.s_beta, &mut ref_b, scale, Family::Beta, &st.node)?;
            let diag = prev.get(b + 1);
            let k = mesh.push(st.node, a, b, an as i64, bn as i64, NodeKind::Interior)?;
            mesh.add_cell([Some(k), Some(an), diag, Some(bn)]);
            nodes.push(k);
            if mesh.len() > max_nodes {
                return Err(SfrError::invalid("nodes", mesh.len(), format!("at most max_nodes = {max_nodes}")));
            }
            b -= 1;
        }
        // First wall node.
        if let Some(w) = first_wall {
            let an = *nodes.last().unwrap_or(&start);
            let na = mesh.nodes[an as usize];
            let (node, t) = moc.wall_node(&na, Family::Alpha, &w.wall)?;
            check_step(t, &mut ref_w1, scale, Family::Alpha, &node)?;
            let diag = lines.last().and_then(|l| l.get(b + 1));
            let k = mesh.push(node, a, b, an as i64, -1, NodeKind::Wall)?;
            mesh.add_cell([Some(k), Some(an), diag, None]);
            nodes.push(k);
            if w.wall.coordinate(node.x, node.y).abs() > w.max_len {
                first_wall = None;
            }
        }
        lines.push(Line { b_hi, nodes });
        if mesh.len() > max_nodes {
            return Err(SfrError::invalid("nodes", mesh.len(), format!("at most max_nodes = {max_nodes}")));
        }
    }
    Ok(mesh)
}
