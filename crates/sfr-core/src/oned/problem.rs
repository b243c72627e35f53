//! The 1D problem: geometry of the shear planes, frame, normalisation, parameters and
//! the solved profile, and the half-width measure.

use crate::error::Result;
use crate::spot::flux::FluxScheme;
use crate::velocity::Kernel;

/// Geometry of the shear planes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Geometry {
    /// Parallel planes (plate, heap, inclined plane, planar shear).
    Planar,
    /// Concentric circles, the moving wall at radius `r_w` (d), `s = r - r_w`.
    Polar {
        /// Inner wall radius (d).
        r_w: f64,
    },
}

impl Geometry {
    pub(super) fn metric(&self, s: f64) -> f64 {
        match self {
            Geometry::Planar => 1.0,
            Geometry::Polar { r_w } => r_w + s,
        }
    }
}

/// How the rigid motion and the amplitude are fixed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Frame {
    /// Two walls with tangential speeds `v_moving` at `s = 0` and `v_far` at `s = gap`.
    TwoWalls {
        /// Speed of the moving wall (its wall-speed unit; 1 by default).
        v_moving: f64,
        /// Speed of the far wall (0: at rest).
        v_far: f64,
    },
    /// Free surface at `s = 0`, nothing at `s = gap`: no rigid motion, `u(0) = 1`.
    FreeSurface,
    /// One wall with speed `v_moving` at `s = 0` over a semi-infinite medium truncated at
    /// `s = gap` (zero spot flux there): no rigid motion (`u -> 0` at infinity), the
    /// amplitude from the wall; in the convolution the medium beyond `gap` is at rest
    /// (the truncation must be deep enough that `u*(gap)` is negligible: it is reported).
    OneWall {
        /// Speed of the wall.
        v_moving: f64,
    },
    /// Free surface at `s = 0`, rough base at rest at `s = gap`: the translation that puts
    /// the base at rest, `u(0) = 1`.
    BaseAtRest,
}

/// Which field the amplitude and the rigid motion are matched on (theory §5).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Normalisation {
    /// On `u*` (the paper's figures): then convolve; profiles divided by `u_conv(0)`.
    #[default]
    UStar,
    /// On the convolved field: `u_conv(0) = v_moving`, `u_conv(gap) = v_far`.
    Convolved,
}

/// A 1D spot problem.
#[derive(Debug, Clone, Copy)]
pub struct Problem1d {
    /// Geometry.
    pub geometry: Geometry,
    /// Domain length (d).
    pub gap: f64,
    /// Number of cells.
    pub cells: usize,
    /// Spot size `L_s` (d).
    pub spot_size: f64,
    /// Face fluxes.
    pub scheme: FluxScheme,
    /// Frame rule.
    pub frame: Frame,
    /// Convolution (`None`: `u = u*`, as the heap).
    pub convolution: Option<(Kernel, Normalisation)>,
}

/// The solved 1D profile. Nodes: `s[0] = 0`, the cell centres, `s[n+1] = gap`.
#[derive(Debug, Clone, PartialEq)]
pub struct Profile1d {
    /// Node positions (distance from the moving boundary, d).
    pub s: Vec<f64>,
    /// Spot density, `rho = 1` in the first cell.
    pub rho: Vec<f64>,
    /// Drift component along `s` (away from the moving boundary).
    pub drift_s: Vec<f64>,
    /// Tangential drift component (sign: along the moving wall's motion).
    pub drift_t: Vec<f64>,
    /// Raw unconvolved velocity `-L_s d_t rho`.
    pub u_star_raw: Vec<f64>,
    /// `A u*_raw + rigid` (the unconvolved velocity in the frame found).
    pub u_star: Vec<f64>,
    /// Convolved velocity (equals `u_star` without convolution).
    pub u: Vec<f64>,
    /// Amplitude `A`.
    pub amplitude: f64,
    /// Rigid motion: angular velocity `Omega` (polar, per wall-speed unit per d) or
    /// translation `U` (planar).
    pub rigid: f64,
    /// `u(0) / v_moving` (1 without convolution).
    pub slip_ratio: f64,
    /// Largest `|J_s|` over the faces relative to `max|d_s| max rho` (round-off).
    pub flux_residual: f64,
    /// `true` when the drift vanishes everywhere (`F_net = 0`): then `u = 0`.
    pub zero_drift: bool,
}

/// Half-width: the first distance from the moving boundary where `u/u[0]` falls to 1/2
/// (linear interpolation between nodes); `None` if it never does.
pub fn half_width(s: &[f64], u: &[f64]) -> Option<f64> {
    let u0 = *u.first()?;
    if u0 == 0.0 {
        return None;
    }
    for k in 1..s.len().min(u.len()) {
        let (a, b) = (u[k - 1] / u0, u[k] / u0);
        if a >= 0.5 && b < 0.5 {
            return Some(s[k - 1] + (a - 0.5) / (a - b) * (s[k] - s[k - 1]));
        }
    }
    None
}

/// Drift `(d_s, d_t)` at distance `s`.
pub type DriftFn<'a> = &'a (dyn Fn(f64) -> Result<(f64, f64)> + Sync);
