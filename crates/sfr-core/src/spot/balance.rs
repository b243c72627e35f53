//! The spot balance of a steady solution and the sink check (module docs of [`super`]).

use super::*;

/// Largest `delta / outflow` accepted by the balance check of [`solve_spot`] (see the
/// module docs): the outflow that normalises the fields must be known to 1e-6 relative.
pub const BALANCE_TOL: f64 = 1e-6;

/// Factor on the achieved relative residual in the balance check's tolerance of a solve
/// stopped at the discretisation error ([`SpotBalance::check_with`]).
pub const BALANCE_RESIDUAL_FACTOR: f64 = 100.0;

/// Spot balance of a steady solution, of the problem as solved (for
/// [`solve_spot_normalised`]: with the normalised source values). Fluxes are spot
/// fluxes times the face area (the length `h` in the plane, per radian on an
/// axisymmetric grid).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SpotBalance {
    /// Net spot flux into the material through the source faces (`Flux`, and
    /// `Dirichlet` with a positive density).
    pub injected: f64,
    /// Net spot flux out of the material through the sink faces (absorbing
    /// `Dirichlet(0)` and `Outflow`).
    pub exited: f64,
    /// Gross flux `G = sum_k (|A| |rho| + |b|)_k`: the scale of the round-off of the
    /// cell balances.
    pub gross: f64,
    /// Bound on `|injected - exited|` from the solve and round-off:
    /// `||A rho - b||_1 + 16 eps G`.
    pub bound: f64,
}

impl SpotBalance {
    /// `|injected - exited| / exited`.
    pub fn relative_imbalance(&self) -> f64 {
        (self.injected - self.exited).abs() / self.exited.abs()
    }

    /// Enforces the rule of the module docs: finite, `|injected - exited| <= bound` and
    /// `bound <= BALANCE_TOL * exited`.
    pub fn check(&self) -> Result<()> {
        self.check_with(BALANCE_TOL)
    }

    /// [`SpotBalance::check`] with `bound <= tol * exited` (`tol` in `[BALANCE_TOL,
    /// 0.1]`): a solve stopped at a looser residual than round-off (the discretisation
    /// tolerance, theory §4.7) has a `bound` of its residual's size, and the flux that
    /// normalises the fields is then known to about that residual; a flow whose sink is
    /// not reached still has `bound / exited >= 1` and is refused.
    pub fn check_with(&self, tol: f64) -> Result<()> {
        let tol = tol.clamp(BALANCE_TOL, 0.1);
        let SpotBalance { injected, exited, gross, bound } = *self;
        if ![injected, exited, gross, bound].iter().all(|v| v.is_finite()) {
            return Err(SfrError::Solver(format!(
                "the spot balance is not finite (injected {injected:e}, out through the sinks {exited:e})"
            )));
        }
        if !(bound <= tol * exited) {
            let cause = if injected.abs() <= bound / tol {
                "no net spot flux through the sources"
            } else {
                "no sink is reached"
            };
            return Err(SfrError::Singular(format!(
                "{cause}: the spot flux out through the sinks is {exited:e} (through the sources {injected:e}) \
                 against a round-off/residual bound of {bound:e} (gross flux {gross:e}), so the steady flow has no \
                 determined amplitude; add a sink the spots reach: a free surface, an absorbing opening or an \
                 outflow the drift points out of"
            )));
        }
        if !((injected - exited).abs() <= bound) {
            return Err(SfrError::Solver(format!(
                "the spot balance does not close: {injected:e} injected through the sources, {exited:e} out \
                 through the sinks, difference {:e} above the bound {bound:e} of the solve",
                (injected - exited).abs()
            )));
        }
        Ok(())
    }
}

impl<'a> SpotProblem<'a> {
    /// Grid-edge faces of material cells with their outward drift and area: `(cell,
    /// condition, d·n, on the left/right edge, face area)`, as the stencil sees them.
    /// Faces of zero area (the axis of an axisymmetric grid) are left out.
    pub(crate) fn edge_faces_drift_sides(&self) -> Vec<(usize, FaceBc, f64, bool, f64)> {
        let g = self.grid;
        let mut v = Vec::with_capacity(2 * (g.nx + g.ny));
        for i in 0..g.nx {
            let (b, t) = (g.idx(i, 0), g.idx(i, g.ny - 1));
            let a = g.y_face_area(i);
            v.push((b, self.bcs.bottom[i], -self.dy[b], false, a));
            v.push((t, self.bcs.top[i], self.dy[t], false, a));
        }
        let (al, ar) = (g.x_face_area(0), g.x_face_area(g.nx));
        for j in 0..g.ny {
            let (l, r) = (g.idx(0, j), g.idx(g.nx - 1, j));
            v.push((l, self.bcs.left[j], -self.dx[l], true, al));
            v.push((r, self.bcs.right[j], self.dx[r], true, ar));
        }
        v.retain(|(k, _, _, _, a)| self.active(*k) && *a > 0.0);
        v
    }

    fn edge_faces_drift(&self) -> Vec<(usize, FaceBc, f64, f64)> {
        self.edge_faces_drift_sides().into_iter().map(|(k, b, d, _, a)| (k, b, d, a)).collect()
    }

    /// Steady rule 1 of the module docs: some face of the material is absorbing, or an
    /// outflow the drift points out of. Transients do not need one (spots accumulate).
    pub fn check_sink_reached(&self) -> Result<()> {
        let faces = self.edge_faces_drift();
        let sink = faces.iter().any(|(_, b, dn, _)| match b {
            FaceBc::Dirichlet(r) => *r == 0.0,
            FaceBc::Outflow => *dn > 0.0,
            _ => false,
        });
        if sink {
            return Ok(());
        }
        let outflows = faces.iter().filter(|(_, b, _, _)| matches!(b, FaceBc::Outflow)).count();
        let density = faces.iter().any(|(_, b, _, _)| matches!(b, FaceBc::Dirichlet(r) if *r > 0.0));
        let what = if outflows > 0 {
            format!("no sink is reached: the drift points out of none of the {outflows} outflow faces")
        } else if density {
            "no net spot flux through the sources: the only faces that let spots leave are the density sources \
             themselves, so no spot leaves"
                .to_string()
        } else {
            "no sink: no face lets spots leave".to_string()
        };
        Err(SfrError::Singular(format!(
            "{what}, and the steady spot density is undetermined; add a sink the spots reach: a free surface, an \
             absorbing opening or an outflow the drift points out of"
        )))
    }

    /// Largest source value (`|q|` of `Flux` faces, `rho` of `Dirichlet` faces) on the
    /// material's edge faces: the strength [`solve_spot_normalised`] divides by.
    pub fn source_strength(&self) -> f64 {
        self.edge_faces_drift().iter().fold(0.0f64, |a, (_, b, _, _)| match *b {
            FaceBc::Flux(q) | FaceBc::Dirichlet(q) => a.max(q.abs()),
            _ => a,
        })
    }

    /// The spot balance of `rho` against the operator `st` of this problem (its
    /// [`Self::stencil`]), see [`SpotBalance`].
    pub fn balance(&self, st: &Stencil5, rho: &[f64]) -> Result<SpotBalance> {
        self.grid.check_field("rho", rho)?;
        let (nx, ny) = (st.nx, st.ny);
        // ||A rho - b||_1 and G, row by row
        let (res1, gross) = (0..ny)
            .into_par_iter()
            .map(|j| {
                let (mut r1, mut g1) = (0.0, 0.0);
                for i in 0..nx {
                    let k = j * nx + i;
                    let mut terms = [st.diag[k] * rho[k], 0.0, 0.0, 0.0, 0.0];
                    if i > 0 {
                        terms[1] = st.w[k] * rho[k - 1];
                    }
                    if i + 1 < nx {
                        terms[2] = st.e[k] * rho[k + 1];
                    }
                    if j > 0 {
                        terms[3] = st.s[k] * rho[k - nx];
                    }
                    if j + 1 < ny {
                        terms[4] = st.n[k] * rho[k + nx];
                    }
                    let ax: f64 = terms.iter().sum();
                    r1 += (ax - st.rhs[k]).abs();
                    g1 += terms.iter().map(|t| t.abs()).sum::<f64>() + st.rhs[k].abs();
                }
                (r1, g1)
            })
            .reduce(|| (0.0, 0.0), |a, b| (a.0 + b.0, a.1 + b.1));
        let (mut injected, mut exited) = (0.0, 0.0);
        for (k, bc, dn, area) in self.edge_faces_drift() {
            let (d, r) = self.boundary_coeffs(bc, dn, area);
            let out = d * rho[k] - r;
            match bc {
                FaceBc::Flux(_) => injected -= out,
                FaceBc::Dirichlet(rb) if rb > 0.0 => injected -= out,
                FaceBc::Dirichlet(_) | FaceBc::Outflow => exited += out,
                FaceBc::Wall => {}
            }
        }
        Ok(SpotBalance { injected, exited, gross, bound: res1 + 16.0 * f64::EPSILON * gross })
    }

    /// This problem with every source value divided by `s` (conditions of inactive
    /// faces are scaled too: they are ignored).
    pub fn scaled_boundaries(&self, s: f64) -> Boundaries {
        let f = |v: &Vec<FaceBc>| {
            v.iter()
                .map(|b| match *b {
                    FaceBc::Flux(q) => FaceBc::Flux(q / s),
                    FaceBc::Dirichlet(r) => FaceBc::Dirichlet(r / s),
                    other => other,
                })
                .collect()
        };
        Boundaries {
            left: f(&self.bcs.left),
            right: f(&self.bcs.right),
            bottom: f(&self.bcs.bottom),
            top: f(&self.bcs.top),
        }
    }
}
