//! The 1D presets: annular Couette, plate drag, inclined plane, planar shear and heap,
//! and the decay-length fit.

use super::problem::{Frame, Geometry, Normalisation, Problem1d, Profile1d};
use super::MAX_CELLS_1D;
use crate::drift::drift_at;
use crate::error::{friction_angle, positive, Result, SfrError};
use crate::spot::flux::FluxScheme;
use crate::stress::exact::{CouetteState, HeapState, PlateDragState};
use crate::stress::MohrCoulomb;
use crate::velocity::Kernel;

fn cells_for(name: &'static str, gap: f64, cell: f64) -> Result<usize> {
    positive("cell", cell)?;
    positive(name, gap)?;
    let n = (gap / cell).round();
    if !(n >= 4.0 && n <= MAX_CELLS_1D as f64) {
        return Err(SfrError::invalid("cell", cell, format!("such that {name}/cell is in [4, {MAX_CELLS_1D}]")));
    }
    Ok(n as usize)
}

/// Couette drift `(d_r, d_theta)` from `psi*` (anticlockwise inner wall): `F_net` points
/// exactly along `+r` because `p` falls outward; only its direction enters.
pub fn couette_drift(mat: &MohrCoulomb, psi_star: f64) -> Result<(f64, f64)> {
    drift_at(mat, psi_star, -1.0, 0.0, (0.0, 0.0)).ok_or_else(|| SfrError::Solver("undefined Couette drift".into()))
}

/// Parameters of the annular Couette preset (paper §IV.B). Inner wall (fully rough,
/// radius `r_w`) turning anticlockwise at unit speed, outer wall at `r_outer` at rest.
#[derive(Debug, Clone, Copy)]
pub struct CouetteParams {
    /// Friction angle (degrees).
    pub phi_deg: f64,
    /// `L_s` (d).
    pub spot_size: f64,
    /// Inner radius (d).
    pub r_w: f64,
    /// Outer radius (d).
    pub r_outer: f64,
    /// Cell size (d).
    pub cell: f64,
    /// Kernel (`None`: no convolution).
    pub kernel: Option<Kernel>,
    /// Normalisation.
    pub normalisation: Normalisation,
    /// Face fluxes.
    pub scheme: FluxScheme,
}

/// Couette profile plus the stress on the nodes.
#[derive(Debug, Clone)]
pub struct CouetteSolution {
    /// The profile (`s = r - r_w`; velocities in units of the inner wall speed).
    pub profile: Profile1d,
    /// `p` (units of `p_w`) on the nodes.
    pub p: Vec<f64>,
    /// `psi*` (rad) on the nodes.
    pub psi_star: Vec<f64>,
}

/// Solves the Couette preset.
pub fn couette(c: &CouetteParams) -> Result<CouetteSolution> {
    let st = CouetteState::new(c.phi_deg, c.r_w, 1.0)?;
    positive("r_outer", c.r_outer)?;
    if c.r_outer <= c.r_w {
        return Err(SfrError::invalid("r_outer", c.r_outer, format!("> r_w = {}", c.r_w)));
    }
    let gap = c.r_outer - c.r_w;
    let cells = cells_for("r_outer - r_w", gap, c.cell)?;
    positive("spot_size", c.spot_size)?;
    let pr = Problem1d {
        geometry: Geometry::Polar { r_w: c.r_w },
        gap,
        cells,
        spot_size: c.spot_size,
        scheme: c.scheme,
        frame: Frame::TwoWalls { v_moving: 1.0, v_far: 0.0 },
        convolution: c.kernel.map(|k| (k, c.normalisation)),
    };
    let mat = st.mat;
    let drift = move |s: f64| -> Result<(f64, f64)> {
        let (_, ps) = st.at_radius(c.r_w + s.max(0.0))?;
        couette_drift(&mat, ps)
    };
    let profile = pr.solve(&drift)?;
    let mut p = Vec::with_capacity(profile.s.len());
    let mut psi = Vec::with_capacity(profile.s.len());
    for &s in &profile.s {
        let (a, b) = st.at_radius(c.r_w + s)?;
        p.push(a);
        psi.push(b);
    }
    Ok(CouetteSolution { profile, p, psi_star: psi })
}

/// Parameters of the plate-drag preset (paper §IV.C): rough plate at unit speed toward
/// `+x` on a bed of depth `depth` whose floor is at rest (a deep floor stands for the
/// semi-infinite bed).
#[derive(Debug, Clone, Copy)]
pub struct PlateParams {
    /// Friction angle (degrees).
    pub phi_deg: f64,
    /// `L_s` (d).
    pub spot_size: f64,
    /// `q0 = p0/f_g` at the plate (d).
    pub q0: f64,
    /// Bed depth (d): the floor at rest, or the truncation of a semi-infinite bed.
    pub depth: f64,
    /// `true`: semi-infinite bed (no rigid translation, [`Frame::OneWall`]); `false`: a
    /// floor at rest at `depth` (translation found from plate and floor).
    pub semi_infinite: bool,
    /// Cell (d).
    pub cell: f64,
    /// Kernel (`None`: no convolution).
    pub kernel: Option<Kernel>,
    /// Normalisation.
    pub normalisation: Normalisation,
    /// Face fluxes.
    pub scheme: FluxScheme,
}

/// Plate-drag profile with the stress on the nodes.
#[derive(Debug, Clone)]
pub struct PlateSolution {
    /// Profile (`s` = depth below the plate).
    pub profile: Profile1d,
    /// `q` on the nodes (d).
    pub q: Vec<f64>,
    /// `psi` on the nodes (rad, lab frame).
    pub psi: Vec<f64>,
}

/// Plate drift `(d_depth, d_x)`: `F_net` points straight down (its magnitude, singular
/// at the plate, does not enter).
pub fn plate_drift(mat: &MohrCoulomb, psi: f64) -> Result<(f64, f64)> {
    let (dx, dy) =
        drift_at(mat, psi, 0.0, 0.0, (0.0, -1.0)).ok_or_else(|| SfrError::Solver("undefined plate drift".into()))?;
    Ok((-dy, dx))
}

/// Solves the plate-drag preset.
pub fn plate_drag(c: &PlateParams) -> Result<PlateSolution> {
    let st = PlateDragState::new(c.phi_deg, c.q0, 1.0)?;
    let cells = cells_for("depth", c.depth, c.cell)?;
    let pr = Problem1d {
        geometry: Geometry::Planar,
        gap: c.depth,
        cells,
        spot_size: c.spot_size,
        scheme: c.scheme,
        frame: if c.semi_infinite {
            Frame::OneWall { v_moving: 1.0 }
        } else {
            Frame::TwoWalls { v_moving: 1.0, v_far: 0.0 }
        },
        convolution: c.kernel.map(|k| (k, c.normalisation)),
    };
    let mat = st.mat;
    let drift = move |s: f64| -> Result<(f64, f64)> {
        let (_, psi) = st.at_depth(s.max(0.0))?;
        plate_drift(&mat, psi)
    };
    let profile = pr.solve(&drift)?;
    let mut q = Vec::new();
    let mut psi = Vec::new();
    for &s in &profile.s {
        let (a, b) = st.at_depth(s)?;
        q.push(a);
        psi.push(b);
    }
    Ok(PlateSolution { profile, q, psi })
}

/// SFR part of the inclined plane (theory §7): the heap drift on a layer of thickness `h`
/// over a rough base at rest, `u = u*` (no convolution, as the heap), the translation that
/// puts the base at rest, `u(0) = 1` at the free surface.
pub fn inclined_sfr(phi_deg: f64, spot_size: f64, h: f64, cell: f64, scheme: FluxScheme) -> Result<Profile1d> {
    let st = HeapState::new(phi_deg)?;
    let cells = cells_for("height", h, cell)?;
    let d = heap_drift(&st)?;
    let pr = Problem1d {
        geometry: Geometry::Planar,
        gap: h,
        cells,
        spot_size,
        scheme,
        frame: Frame::BaseAtRest,
        convolution: None,
    };
    pr.solve(&move |_s| Ok(d))
}

/// SFR part of planar shear without gravity: `F_net = 0`, the drift is undefined
/// everywhere (`d = 0`, pure diffusion), and the SFR velocity is zero
/// (`zero_drift = true`).
pub fn planar_shear_sfr(phi_deg: f64, spot_size: f64, gap: f64, cell: f64) -> Result<Profile1d> {
    let mat = MohrCoulomb::from_degrees(phi_deg)?;
    let cells = cells_for("gap", gap, cell)?;
    let pr = Problem1d {
        geometry: Geometry::Planar,
        gap,
        cells,
        spot_size,
        scheme: FluxScheme::ScharfetterGummel,
        frame: Frame::TwoWalls { v_moving: 1.0, v_far: 0.0 },
        convolution: None,
    };
    let eps = mat.eps();
    pr.solve(&move |_s| Ok(drift_at(&mat, -eps, 0.0, 0.0, (0.0, 0.0)).map_or((0.0, 0.0), |(a, b)| (-b, a))))
}

/// The heap decay length of theory §8: `L_s / (sin 2phi sqrt(2/(5 - 3 cos 2phi)))` (d).
pub fn heap_decay_length(phi_deg: f64, spot_size: f64) -> Result<f64> {
    let phi = friction_angle("phi", phi_deg)?;
    positive("spot_size", spot_size)?;
    Ok(spot_size / ((2.0 * phi).sin() * (2.0 / (5.0 - 3.0 * (2.0 * phi).cos())).sqrt()))
}

/// Heap drift `(d_depth, d_x)` in the heap frame, from the exact state and the general
/// drift formula (`grad p = (0, -1/cos phi)`).
pub fn heap_drift(st: &HeapState) -> Result<(f64, f64)> {
    let (dx, dy) = drift_at(&st.mat, -st.mat.eps(), 0.0, -1.0 / st.mat.phi.cos(), st.body()).ok_or_else(|| {
        SfrError::invalid(
            "phi",
            crate::error::fmt_f64(st.mat.phi.to_degrees()),
            "degrees in (0, 90) large enough for the fluidisation force of the heap state not to vanish",
        )
    })?;
    Ok((-dy, dx))
}

/// Heap / slow surface flow (paper §IV.D): `u = u*` (no convolution at the free
/// surface), normalised `u(0) = 1`, on a layer of depth `depth` with zero spot flux at
/// the bottom. Returns the profile and the decay length fitted by least squares on
/// `ln u` over the cells.
pub fn heap(phi_deg: f64, spot_size: f64, depth: f64, cell: f64, scheme: FluxScheme) -> Result<(Profile1d, f64)> {
    let st = HeapState::new(phi_deg)?;
    let cells = cells_for("depth", depth, cell)?;
    let d = heap_drift(&st)?;
    let pr = Problem1d {
        geometry: Geometry::Planar,
        gap: depth,
        cells,
        spot_size,
        scheme,
        frame: Frame::FreeSurface,
        convolution: None,
    };
    let prof = pr.solve(&move |_s| Ok(d))?;
    let lam = fit_decay(&prof.s, &prof.u)?;
    Ok((prof, lam))
}

/// Least-squares decay length of `u` (`ln u` linear in `s`) over the positive values.
pub fn fit_decay(s: &[f64], u: &[f64]) -> Result<f64> {
    let pts: Vec<(f64, f64)> = s.iter().zip(u).filter(|(_, &v)| v > 0.0).map(|(&a, &v)| (a, v.ln())).collect();
    if pts.len() < 2 {
        return Err(SfrError::Solver("fewer than two positive values to fit a decay".into()));
    }
    let n = pts.len() as f64;
    let (sx, sy) = pts.iter().fold((0.0, 0.0), |(a, b), p| (a + p.0, b + p.1));
    let (mx, my) = (sx / n, sy / n);
    let (mut sxy, mut sxx) = (0.0, 0.0);
    for p in &pts {
        sxy += (p.0 - mx) * (p.1 - my);
        sxx += (p.0 - mx) * (p.0 - mx);
    }
    let slope = sxy / sxx;
    if slope.is_nan() || slope >= 0.0 {
        return Err(SfrError::Solver("profile does not decay".into()));
    }
    Ok(-1.0 / slope)
}
