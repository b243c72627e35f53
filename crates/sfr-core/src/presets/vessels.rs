//! The geometry checks of the walled-vessel presets that run the pipeline on a labelled
//! [`crate::domain::Domain`] with a stress source from the method of characteristics or
//! the marching solver: the rough-walled silo and the wedge hopper (paper §IV.A, theory
//! §6). Lengths in d, angles in degrees; every check names the parameter and its range.

use crate::error::{finite, fmt_f64, friction_angle, positive, Result, SfrError};

/// The wall friction angle `phi_w` (degrees) of a wall in a material of friction `phi`:
/// in `[0, phi]` (a wall cannot be rougher than the material it shears).
pub fn wall_friction(phi_w: f64, phi: f64) -> Result<f64> {
    let v = finite("phi_w", phi_w)?;
    if !(0.0..=phi).contains(&v) {
        return Err(SfrError::invalid("phi_w", fmt_f64(v), format!("degrees in [0, phi = {}]", fmt_f64(phi))));
    }
    Ok(v)
}

/// A length of at least two cells.
fn two_cells(name: &'static str, length: f64, cell: f64) -> Result<()> {
    if length < 2.0 * cell {
        return Err(SfrError::invalid(
            name,
            fmt_f64(length),
            format!("at least 2 cells = {} (d)", fmt_f64(2.0 * cell)),
        ));
    }
    Ok(())
}

/// A rough-walled silo: `x` in `[-width/2, width/2]`, filled to `height`, walls of
/// friction `phi_w`, a centred orifice of width `orifice` on the floor, grid cell `cell`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RoughSiloGeometry {
    /// Internal friction angle (degrees, in (0, 90)).
    pub phi_deg: f64,
    /// Wall friction angle (degrees, in [0, phi]).
    pub phi_w_deg: f64,
    /// Spot size `L_s` (d, > 0).
    pub spot_size: f64,
    /// Width (d, at least 2 cells).
    pub width: f64,
    /// Fill height (d, at least 2 cells).
    pub height: f64,
    /// Orifice width (d, in [2 cell, width]).
    pub orifice: f64,
    /// Cell (d, > 0).
    pub cell: f64,
}

impl RoughSiloGeometry {
    /// Checks every parameter (in the order above).
    pub fn validate(&self) -> Result<()> {
        flat_bottom(
            self.phi_deg,
            self.phi_w_deg,
            self.spot_size,
            ("width", self.width),
            self.height,
            self.orifice,
            self.cell,
        )?;
        two_cells("width", self.width, self.cell)?;
        two_cells("height", self.height, self.cell)
    }
}

/// The checks of a flat-bottomed vessel: the angles, positive lengths, and an orifice of at
/// least 2 cells no wider than the vessel (`span`: its width or diameter, by name).
fn flat_bottom(
    phi_deg: f64,
    phi_w_deg: f64,
    spot_size: f64,
    span: (&'static str, f64),
    height: f64,
    orifice: f64,
    cell: f64,
) -> Result<()> {
    friction_angle("phi", phi_deg)?;
    wall_friction(phi_w_deg, phi_deg)?;
    for (name, v) in [("spot_size", spot_size), span, ("height", height), ("orifice", orifice), ("cell", cell)] {
        positive(name, v)?;
    }
    if !(2.0 * cell <= orifice && orifice <= span.1) {
        return Err(SfrError::invalid(
            "orifice",
            fmt_f64(orifice),
            format!("[2 cell, {}] = [{}, {}] (d)", span.0, fmt_f64(2.0 * cell), fmt_f64(span.1)),
        ));
    }
    Ok(())
}

/// A wedge hopper: walls at `theta_w` degrees from the vertical through the orifice edges
/// `x = ±orifice/2` at `y = 0`, filled to `height`, walls of friction `phi_w`, cell `cell`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HopperGeometry {
    /// Internal friction angle (degrees, in (0, 90)).
    pub phi_deg: f64,
    /// Wall friction angle (degrees, in [0, phi]).
    pub phi_w_deg: f64,
    /// Wall angle from the vertical (degrees, in (0, 80)).
    pub theta_w_deg: f64,
    /// Spot size `L_s` (d, > 0).
    pub spot_size: f64,
    /// Orifice width (d, > 0).
    pub orifice: f64,
    /// Fill height above the orifice (d, > 0).
    pub height: f64,
    /// Cell (d, > 0).
    pub cell: f64,
}

impl HopperGeometry {
    /// Checks every parameter (the wall angle first).
    pub fn validate(&self) -> Result<()> {
        let t = finite("theta_w", self.theta_w_deg)?;
        if !(0.0 < t && t < 80.0) {
            return Err(SfrError::invalid("theta_w", fmt_f64(t), "degrees in (0, 80)"));
        }
        friction_angle("phi", self.phi_deg)?;
        wall_friction(self.phi_w_deg, self.phi_deg)?;
        for (name, v) in
            [("spot_size", self.spot_size), ("orifice", self.orifice), ("height", self.height), ("cell", self.cell)]
        {
            positive(name, v)?;
        }
        Ok(())
    }
}

/// A cylindrical silo (axisymmetric, theory §9): radius `diameter/2`, filled to `height`,
/// walls of friction `phi_w`, a central circular orifice of diameter `orifice` in the
/// flat floor, grid cell `cell` (the meridional half-plane `0 <= r <= diameter/2`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CylinderGeometry {
    /// Internal friction angle (degrees, in (0, 90)).
    pub phi_deg: f64,
    /// Wall friction angle (degrees, in [0, phi]).
    pub phi_w_deg: f64,
    /// Spot size `L_s` (d, > 0).
    pub spot_size: f64,
    /// Diameter (d, at least 4 cells: 2 across the radius).
    pub diameter: f64,
    /// Fill height (d, at least 2 cells).
    pub height: f64,
    /// Orifice diameter (d, in [2 cell, diameter]).
    pub orifice: f64,
    /// Cell (d, > 0).
    pub cell: f64,
}

impl CylinderGeometry {
    /// Checks every parameter (in the order above).
    pub fn validate(&self) -> Result<()> {
        let span = ("diameter", self.diameter);
        flat_bottom(self.phi_deg, self.phi_w_deg, self.spot_size, span, self.height, self.orifice, self.cell)?;
        if self.diameter < 4.0 * self.cell {
            return Err(SfrError::invalid(
                "diameter",
                fmt_f64(self.diameter),
                format!("at least 4 cells (2 across the radius) = {} (d)", fmt_f64(4.0 * self.cell)),
            ));
        }
        two_cells("height", self.height, self.cell)
    }
}

/// A conical hopper (axisymmetric, theory §9): a cone of half-angle `theta_w` from the
/// vertical through the orifice rim `r = orifice/2` at `z = 0`, filled to `height`
/// (level free surface), walls of friction `phi_w`, cell `cell`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ConeGeometry {
    /// Internal friction angle (degrees, in (0, 90)).
    pub phi_deg: f64,
    /// Wall friction angle (degrees, in [0, phi]).
    pub phi_w_deg: f64,
    /// Cone half-angle from the vertical (degrees, in (0, 80)).
    pub theta_w_deg: f64,
    /// Spot size `L_s` (d, > 0).
    pub spot_size: f64,
    /// Orifice diameter (d, at least 2 cells).
    pub orifice: f64,
    /// Fill height above the orifice (d, at least 2 cells).
    pub height: f64,
    /// Cell (d, > 0).
    pub cell: f64,
}

impl ConeGeometry {
    /// Checks every parameter (the wall angle first).
    pub fn validate(&self) -> Result<()> {
        HopperGeometry {
            phi_deg: self.phi_deg,
            phi_w_deg: self.phi_w_deg,
            theta_w_deg: self.theta_w_deg,
            spot_size: self.spot_size,
            orifice: self.orifice,
            height: self.height,
            cell: self.cell,
        }
        .validate()?;
        two_cells("orifice", self.orifice, self.cell)?;
        two_cells("height", self.height, self.cell)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn name_of(r: Result<()>) -> &'static str {
        match r {
            Err(SfrError::InvalidParameter { name, .. }) => name,
            Err(e) => panic!("{e}"),
            Ok(()) => "ok",
        }
    }

    #[test]
    fn bad_vessels_name_their_parameter() {
        let s = RoughSiloGeometry {
            phi_deg: 30.0,
            phi_w_deg: 20.0,
            spot_size: 3.0,
            width: 20.0,
            height: 40.0,
            orifice: 6.0,
            cell: 0.5,
        };
        assert_eq!(name_of(s.validate()), "ok");
        for (bad, name) in [
            (RoughSiloGeometry { phi_deg: 90.0, ..s }, "phi"),
            (RoughSiloGeometry { phi_w_deg: 35.0, ..s }, "phi_w"),
            (RoughSiloGeometry { phi_w_deg: -1.0, ..s }, "phi_w"),
            (RoughSiloGeometry { spot_size: f64::NAN, ..s }, "spot_size"),
            (RoughSiloGeometry { orifice: 30.0, ..s }, "orifice"),
            (RoughSiloGeometry { orifice: 0.75, ..s }, "orifice"),
            (RoughSiloGeometry { height: 0.75, ..s }, "height"),
            (RoughSiloGeometry { cell: 0.0, ..s }, "cell"),
        ] {
            assert_eq!(name_of(bad.validate()), name, "{bad:?}");
        }
        let h = HopperGeometry {
            phi_deg: 30.0,
            phi_w_deg: 20.0,
            theta_w_deg: 10.0,
            spot_size: 3.0,
            orifice: 6.0,
            height: 30.0,
            cell: 0.5,
        };
        assert_eq!(name_of(h.validate()), "ok");
        for (bad, name) in [
            (HopperGeometry { theta_w_deg: 80.0, ..h }, "theta_w"),
            (HopperGeometry { theta_w_deg: 0.0, ..h }, "theta_w"),
            (HopperGeometry { phi_w_deg: 31.0, ..h }, "phi_w"),
            (HopperGeometry { height: -2.0, ..h }, "height"),
        ] {
            assert_eq!(name_of(bad.validate()), name, "{bad:?}");
        }
        let c = CylinderGeometry {
            phi_deg: 30.0,
            phi_w_deg: 20.0,
            spot_size: 3.0,
            diameter: 20.0,
            height: 40.0,
            orifice: 6.0,
            cell: 0.5,
        };
        assert_eq!(name_of(c.validate()), "ok");
        for (bad, name) in [
            (CylinderGeometry { phi_w_deg: 31.0, ..c }, "phi_w"),
            (CylinderGeometry { diameter: -1.0, ..c }, "diameter"),
            (CylinderGeometry { diameter: 1.5, orifice: 1.0, ..c }, "diameter"),
            (CylinderGeometry { orifice: 21.0, ..c }, "orifice"),
            (CylinderGeometry { orifice: 0.9, ..c }, "orifice"),
            (CylinderGeometry { height: 0.9, ..c }, "height"),
        ] {
            assert_eq!(name_of(bad.validate()), name, "{bad:?}");
        }
        let k = ConeGeometry {
            phi_deg: 30.0,
            phi_w_deg: 20.0,
            theta_w_deg: 15.0,
            spot_size: 3.0,
            orifice: 6.0,
            height: 30.0,
            cell: 0.5,
        };
        assert_eq!(name_of(k.validate()), "ok");
        for (bad, name) in [
            (ConeGeometry { theta_w_deg: 85.0, ..k }, "theta_w"),
            (ConeGeometry { orifice: 0.5, ..k }, "orifice"),
            (ConeGeometry { height: 0.5, ..k }, "height"),
        ] {
            assert_eq!(name_of(bad.validate()), name, "{bad:?}");
        }
    }
}
