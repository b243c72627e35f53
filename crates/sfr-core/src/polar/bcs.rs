//! Boundary conditions of a tensor grid ([`Bcs2d`]).

use super::*;

/// Boundary conditions of a tensor grid: one [`FaceBc`] per boundary face.
#[derive(Debug, Clone, PartialEq)]
pub struct Bcs2d {
    /// Faces at `s = s_lo` (inner wall / bottom), one per column (`nt`).
    pub s_lo: Vec<FaceBc>,
    /// Faces at `s = s_hi`, one per column.
    pub s_hi: Vec<FaceBc>,
    /// Faces at `t = t_lo`, one per row (`ns`); empty when periodic.
    pub t_lo: Vec<FaceBc>,
    /// Faces at `t = t_hi`, one per row; empty when periodic.
    pub t_hi: Vec<FaceBc>,
}

impl Bcs2d {
    /// Zero spot flux on every boundary face.
    pub fn walls(g: &TensorGrid) -> Self {
        let nt_ends = if g.periodic { 0 } else { g.ns };
        Bcs2d {
            s_lo: vec![FaceBc::Wall; g.nt],
            s_hi: vec![FaceBc::Wall; g.nt],
            t_lo: vec![FaceBc::Wall; nt_ends],
            t_hi: vec![FaceBc::Wall; nt_ends],
        }
    }

    pub(super) fn check(&self, g: &TensorGrid) -> Result<()> {
        let nt_ends = if g.periodic { 0 } else { g.ns };
        for (name, v, n) in [
            ("s_lo", &self.s_lo, g.nt),
            ("s_hi", &self.s_hi, g.nt),
            ("t_lo", &self.t_lo, nt_ends),
            ("t_hi", &self.t_hi, nt_ends),
        ] {
            if v.len() != n {
                return Err(SfrError::Shape(format!("{name} boundary has {} faces, expected {n}", v.len())));
            }
            for bc in v {
                match *bc {
                    FaceBc::Flux(q) | FaceBc::Dirichlet(q) if !q.is_finite() => {
                        return Err(SfrError::invalid("boundary value", q, "finite"))
                    }
                    FaceBc::Dirichlet(q) if q < 0.0 => {
                        return Err(SfrError::invalid("boundary spot density", q, ">= 0"))
                    }
                    _ => {}
                }
            }
        }
        Ok(())
    }
}
