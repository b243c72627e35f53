//! The Goursat problem: data on one α line and one β line from a common point.
//!
//! `alpha_line[i]` (`i = 0..m`) are nodes along an α line and `beta_line[j]`
//! (`j = 0..n`) along a β line, both starting at the common point (`alpha_line[0]` and
//! `beta_line[0]` must coincide in position and `p`; a centred fan is the special case
//! of a β "line" whose nodes all sit at the centre). Node `(i, j)` (β line `i`, α line
//! `j`) is computed from `(i-1, j)` (α neighbour) and `(i, j-1)` (β neighbour).

use super::{check_step, CharMesh, Family, Moc, Node, NodeKind};
use crate::error::{Result, SfrError};

/// Solves the Goursat problem on the full `(m+1) x (n+1)` quadrilateral of lines.
/// Mesh family indices: `ia = j` (α line), `ib = i` (β line).
pub fn goursat(moc: &Moc, alpha_line: &[Node], beta_line: &[Node]) -> Result<CharMesh> {
    let (m, n) = (alpha_line.len(), beta_line.len());
    if m < 2 || n < 2 {
        return Err(SfrError::invalid("goursat data", format!("{m} and {n} nodes"), "at least 2 nodes on each line"));
    }
    let (o1, o2) = (alpha_line[0], beta_line[0]);
    let sc = 1.0 + o1.x.abs() + o1.y.abs();
    if (o1.x - o2.x).abs() + (o1.y - o2.y).abs() > 1e-9 * sc || (o1.p - o2.p).abs() > 1e-9 * (1.0 + o1.p.abs()) {
        return Err(SfrError::invalid(
            "goursat data",
            format!("({}, {}) vs ({}, {})", o1.x, o1.y, o2.x, o2.y),
            "both lines starting at the same point with the same p",
        ));
    }
    for d in alpha_line.iter().chain(beta_line.iter()) {
        if !(d.x.is_finite() && d.y.is_finite() && d.p.is_finite() && d.psi.is_finite() && d.p >= 0.0) {
            return Err(SfrError::invalid("goursat data", format!("{d:?}"), "finite values with p >= 0"));
        }
    }
    if m.saturating_mul(n) > super::MAX_NODES {
        return Err(SfrError::invalid("nodes", m.saturating_mul(n), format!("at most {}", super::MAX_NODES)));
    }
    let scale = alpha_line
        .windows(2)
        .chain(beta_line.windows(2))
        .map(|w| (w[1].x - w[0].x).abs() + (w[1].y - w[0].y).abs())
        .filter(|d| *d > 0.0)
        .fold(f64::INFINITY, f64::min);
    let scale = if scale.is_finite() { scale } else { 1.0 };
    let mut mesh = CharMesh::default();
    let idx = |i: usize, j: usize| i * n + j;
    let mut ids = vec![0u32; m * n];
    let (mut ra, mut rb) = (0.0, 0.0);
    for i in 0..m {
        for j in 0..n {
            let (node, pa, pb, kind) = if i == 0 {
                let pb = if j > 0 { ids[idx(0, j - 1)] as i64 } else { -1 };
                let kind = if j > 0 && beta_line[j].x == o2.x && beta_line[j].y == o2.y {
                    NodeKind::Fan
                } else {
                    NodeKind::Data
                };
                (beta_line[j], -1, pb, kind)
            } else if j == 0 {
                (alpha_line[i], ids[idx(i - 1, 0)] as i64, -1, NodeKind::Data)
            } else {
                let an = ids[idx(i - 1, j)];
                let bn = ids[idx(i, j - 1)];
                let st = moc.interior(&mesh.nodes[an as usize], &mesh.nodes[bn as usize])?;
                check_step(st.s_alpha, &mut ra, scale, Family::Alpha, &st.node)?;
                check_step(st.s_beta, &mut rb, scale, Family::Beta, &st.node)?;
                (st.node, an as i64, bn as i64, NodeKind::Interior)
            };
            let k = mesh.push(node, j as i64, i as i64, pa, pb, kind)?;
            ids[idx(i, j)] = k;
            if i > 0 && j > 0 {
                mesh.add_cell([
                    Some(k),
                    Some(ids[idx(i - 1, j)]),
                    Some(ids[idx(i - 1, j - 1)]),
                    Some(ids[idx(i, j - 1)]),
                ]);
            }
        }
    }
    Ok(mesh)
}
