//! The one boundary vocabulary of the core: [`BoundaryKind`], with every rule a kind has.
//!
//! | kind | spot equation ([`FaceBc`]) | convolution beyond it | multigrid coarse face | Monte Carlo walker |
//! |---|---|---|---|---|
//! | [`BoundaryKind::Wall`] | zero spot flux | the wall's rigid velocity (the bath, theory §5) | wall | reflect |
//! | [`BoundaryKind::SourceFlux`] | injected spot flux per unit length | void | wall (homogeneous) | reflect (spots are created on it) |
//! | [`BoundaryKind::SourceDensity`] | prescribed spot density | void | `rho = 0` | refused |
//! | [`BoundaryKind::Absorbing`] | `rho = 0` (free surface, opening) | void | `rho = 0` | absorb, Brownian bridge |
//! | [`BoundaryKind::Outflow`] | spots leave by drift only | void | outflow | absorb |
//!
//! A new kind is one variant here plus its arm in each method below (and, if its spot
//! condition is new, a [`FaceBc`] variant with its assembly in [`crate::spot`] and
//! [`crate::polar`]). [`FaceBc`] is the per-face view the assemblies read: what a kind
//! becomes on one face, with a per-face strength (e.g. a silo face's share of the
//! orifice); [`FaceBc::kind`] maps it back so that per-face code (multigrid, Monte Carlo)
//! asks the kind for its rule.

use crate::error::{fmt_f64, Result, SfrError};

/// Rigid motion of a wall (velocities in the caller's speed unit, lengths in d).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum WallMotion {
    /// At rest.
    Fixed,
    /// Translating with velocity `(vx, vy)`.
    Translating {
        /// `x` velocity.
        vx: f64,
        /// `y` velocity.
        vy: f64,
    },
    /// Rotating with angular velocity `omega` (anticlockwise positive, per unit time)
    /// about `(cx, cy)`.
    Rotating {
        /// Angular velocity.
        omega: f64,
        /// Centre `x` (d).
        cx: f64,
        /// Centre `y` (d).
        cy: f64,
    },
}

impl WallMotion {
    /// The wall's rigid velocity at `(x, y)`.
    pub fn velocity(&self, x: f64, y: f64) -> (f64, f64) {
        match *self {
            WallMotion::Fixed => (0.0, 0.0),
            WallMotion::Translating { vx, vy } => (vx, vy),
            WallMotion::Rotating { omega, cx, cy } => (-omega * (y - cy), omega * (x - cx)),
        }
    }

    /// Finite velocities, angular velocity and centre.
    pub fn validate(&self) -> Result<()> {
        let fin = |name: &'static str, v: f64| {
            if v.is_finite() {
                Ok(())
            } else {
                Err(SfrError::invalid(name, fmt_f64(v), "a finite number"))
            }
        };
        match *self {
            WallMotion::Fixed => Ok(()),
            WallMotion::Translating { vx, vy } => {
                fin("wall velocity", vx)?;
                fin("wall velocity", vy)
            }
            WallMotion::Rotating { omega, cx, cy } => {
                fin("omega", omega)?;
                fin("centre", cx)?;
                fin("centre", cy)
            }
        }
    }
}

/// What a named boundary is.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum BoundaryKind {
    /// A wall (zero spot flux) with its rigid motion.
    Wall(WallMotion),
    /// A spot source injecting spot flux `q > 0` per unit length (an orifice).
    SourceFlux(f64),
    /// A spot source with prescribed density `rho > 0` on its faces.
    SourceDensity(f64),
    /// Free surface or opening where spots leave: `rho = 0`.
    Absorbing,
    /// Spots leave by drift only (zero diffusive flux).
    Outflow,
}

/// How a Monte Carlo walker treats a boundary face.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum WalkerRule {
    /// Mirror reflection (walls, and sources once the spot is inside).
    Reflect,
    /// Periodic (left/right pairs only): positions wrap, faces are identified.
    Periodic,
    /// Leave on crossing; `bridge` adds the Brownian-bridge absorption between substeps.
    Absorb {
        /// Brownian-bridge correction (free surfaces, `rho = 0`).
        bridge: bool,
    },
}

impl BoundaryKind {
    /// Checks the kind's values: finite wall motion, positive source strengths.
    pub fn validate(&self) -> Result<()> {
        match *self {
            BoundaryKind::Wall(m) => m.validate(),
            BoundaryKind::SourceFlux(q) if !(q.is_finite() && q > 0.0) => {
                Err(SfrError::invalid("flux", fmt_f64(q), "a finite number > 0 (spots per length)"))
            }
            BoundaryKind::SourceDensity(r) if !(r.is_finite() && r > 0.0) => {
                Err(SfrError::invalid("density", fmt_f64(r), "a finite number > 0 (spots per area)"))
            }
            _ => Ok(()),
        }
    }

    /// A wall (of any motion).
    pub fn is_wall(&self) -> bool {
        matches!(self, BoundaryKind::Wall(_))
    }

    /// A spot source (flux or density).
    pub fn is_source(&self) -> bool {
        matches!(self, BoundaryKind::SourceFlux(_) | BoundaryKind::SourceDensity(_))
    }

    /// Short description for messages.
    pub fn describe(&self) -> &'static str {
        match self {
            BoundaryKind::Wall(_) => "wall",
            BoundaryKind::SourceFlux(_) | BoundaryKind::SourceDensity(_) => "source",
            BoundaryKind::Absorbing => "free surface (absorbing)",
            BoundaryKind::Outflow => "outflow",
        }
    }

    /// The spot equation's condition on a face of this kind.
    pub fn face_bc(&self) -> FaceBc {
        match *self {
            BoundaryKind::Wall(_) => FaceBc::Wall,
            BoundaryKind::SourceFlux(q) => FaceBc::Flux(q),
            BoundaryKind::SourceDensity(r) => FaceBc::Dirichlet(r),
            BoundaryKind::Absorbing => FaceBc::Dirichlet(0.0),
            BoundaryKind::Outflow => FaceBc::Outflow,
        }
    }

    /// The convolution beyond the boundary at `(x, y)`: the bath velocity of a wall, or
    /// `None` for a void (the kernel is renormalised over material and baths).
    pub fn bath_velocity(&self, x: f64, y: f64) -> Option<(f64, f64)> {
        match self {
            BoundaryKind::Wall(w) => Some(w.velocity(x, y)),
            _ => None,
        }
    }

    /// The kind of a multigrid coarse face made of two fine faces of kinds `a` and `b`,
    /// for the homogeneous correction equation: any prescribed density gives `rho = 0`,
    /// else any outflow an outflow, else a wall (a source's flux is data, not operator).
    pub fn coarse_merge(a: BoundaryKind, b: BoundaryKind) -> BoundaryKind {
        let dirichlet = |k: BoundaryKind| matches!(k, BoundaryKind::SourceDensity(_) | BoundaryKind::Absorbing);
        if dirichlet(a) || dirichlet(b) {
            BoundaryKind::Absorbing
        } else if a == BoundaryKind::Outflow || b == BoundaryKind::Outflow {
            BoundaryKind::Outflow
        } else {
            BoundaryKind::Wall(WallMotion::Fixed)
        }
    }

    /// The Monte Carlo walker's rule on a face of this kind.
    pub(crate) fn walker_rule(&self) -> Result<WalkerRule> {
        match *self {
            BoundaryKind::Wall(_) => Ok(WalkerRule::Reflect),
            BoundaryKind::SourceFlux(q) if q >= 0.0 && q.is_finite() => Ok(WalkerRule::Reflect),
            BoundaryKind::SourceFlux(q) => Err(SfrError::invalid(
                "boundary flux",
                q,
                "a finite injected spot flux >= 0 (the Monte Carlo creates spots, it cannot remove a prescribed flux)",
            )),
            BoundaryKind::Absorbing => Ok(WalkerRule::Absorb { bridge: true }),
            BoundaryKind::SourceDensity(c) => Err(SfrError::invalid(
                "boundary spot density",
                c,
                "0 (absorbing) in the Monte Carlo; a positive prescribed density has no injection rule, use Flux sources",
            )),
            BoundaryKind::Outflow => Ok(WalkerRule::Absorb { bridge: false }),
        }
    }
}

/// Condition of the spot equation on one boundary face: the per-face view of a
/// [`BoundaryKind`] that the assemblies read (values per face; `Flux` may be any finite
/// number here, e.g. a face's share of a source or a prescribed sink in a test).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum FaceBc {
    /// Zero spot flux `J·n = 0` (a wall: no particle flow through it).
    Wall,
    /// A spot source: spot flux `q` per unit length injected into the domain.
    Flux(f64),
    /// Prescribed spot density on the face (`0` = absorbing: spots leave there).
    Dirichlet(f64),
    /// Spots leave by drift only (zero diffusive flux): `J·n = max(d·n, 0) rho`.
    Outflow,
}

impl FaceBc {
    /// The boundary kind of this face (walls at rest: the spot equation does not see
    /// the motion), whose methods hold the face's other rules.
    pub fn kind(self) -> BoundaryKind {
        match self {
            FaceBc::Wall => BoundaryKind::Wall(WallMotion::Fixed),
            FaceBc::Flux(q) => BoundaryKind::SourceFlux(q),
            FaceBc::Dirichlet(0.0) => BoundaryKind::Absorbing,
            FaceBc::Dirichlet(r) => BoundaryKind::SourceDensity(r),
            FaceBc::Outflow => BoundaryKind::Outflow,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const KINDS: [BoundaryKind; 7] = [
        BoundaryKind::Wall(WallMotion::Fixed),
        BoundaryKind::Wall(WallMotion::Translating { vx: 1.0, vy: -2.0 }),
        BoundaryKind::Wall(WallMotion::Rotating { omega: 0.5, cx: 1.0, cy: 2.0 }),
        BoundaryKind::SourceFlux(1.5),
        BoundaryKind::SourceDensity(2.0),
        BoundaryKind::Absorbing,
        BoundaryKind::Outflow,
    ];

    #[test]
    fn face_view_round_trips() {
        for k in KINDS {
            k.validate().unwrap();
            let back = k.face_bc().kind();
            assert_eq!(back.face_bc(), k.face_bc(), "{k:?}");
            assert_eq!(back.is_wall(), k.is_wall());
            assert_eq!(back.is_source(), k.is_source());
            assert_eq!(k.bath_velocity(0.0, 0.0).is_some(), k.is_wall());
        }
        assert_eq!(FaceBc::Dirichlet(-0.0).kind(), BoundaryKind::Absorbing);
    }

    #[test]
    fn coarse_merge_and_walker_rules() {
        use BoundaryKind as K;
        let wall = K::Wall(WallMotion::Fixed);
        assert_eq!(K::coarse_merge(K::SourceFlux(1.0), wall), wall);
        assert_eq!(K::coarse_merge(K::Outflow, K::SourceDensity(1.0)), K::Absorbing);
        assert_eq!(K::coarse_merge(wall, K::Outflow), K::Outflow);
        assert_eq!(K::Absorbing.walker_rule().unwrap(), WalkerRule::Absorb { bridge: true });
        assert!(K::SourceDensity(1.0).walker_rule().is_err() && K::SourceFlux(-1.0).walker_rule().is_err());
    }

    #[test]
    fn invalid_values_are_named() {
        let name = |k: BoundaryKind| match k.validate() {
            Err(SfrError::InvalidParameter { name, .. }) => name,
            other => panic!("{other:?}"),
        };
        assert_eq!(name(BoundaryKind::SourceFlux(-1.0)), "flux");
        assert_eq!(name(BoundaryKind::SourceDensity(f64::NAN)), "density");
        assert_eq!(name(BoundaryKind::Wall(WallMotion::Translating { vx: f64::INFINITY, vy: 0.0 })), "wall velocity");
        assert_eq!(name(BoundaryKind::Wall(WallMotion::Rotating { omega: f64::NAN, cx: 0.0, cy: 0.0 })), "omega");
        assert_eq!(name(BoundaryKind::Wall(WallMotion::Rotating { omega: 1.0, cx: 0.0, cy: f64::NAN })), "centre");
    }
}
