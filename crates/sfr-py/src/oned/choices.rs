//! The choices of the 1D, Monte Carlo and tensor-grid bindings as Python enums: each is
//! a `#[pyclass]` enum converted once, in Rust, from the enum itself or from a `str`
//! naming a variant (the lowercase names the public API documents); anything else is a
//! `ValueError` naming the parameter and listing the allowed values. A new choice is one
//! `choice!` invocation plus its registration line in [`register`].

use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

macro_rules! choice {
    ($(#[$doc:meta])* $name:ident, $param:literal, $core:ty, { $($(#[$vdoc:meta])* $var:ident = $text:literal => $to:expr),+ $(,)? }) => {
        $(#[$doc])*
        #[pyclass(eq, eq_int, frozen, module = "sfr._core")]
        #[derive(Clone, Copy, Debug, PartialEq, Eq)]
        pub enum $name {
            $($(#[$vdoc])* $var),+
        }

        impl $name {
            /// The lowercase name the public API spells.
            pub(crate) fn text(self) -> &'static str {
                match self {
                    $(Self::$var => $text),+
                }
            }

            /// The core's value of this choice.
            #[allow(dead_code)]
            pub(crate) fn core(self) -> $core {
                match self {
                    $(Self::$var => $to),+
                }
            }

            fn parse(s: &str) -> Option<Self> {
                match s {
                    $($text => Some(Self::$var),)+
                    _ => None,
                }
            }
        }

        #[pymethods]
        impl $name {
            /// The lowercase name of this choice (as the public API accepts it).
            #[getter]
            fn value(&self) -> &'static str {
                self.text()
            }
        }

        impl<'a, 'py> FromPyObject<'a, 'py> for $name {
            type Error = PyErr;

            fn extract(ob: Borrowed<'a, 'py, PyAny>) -> PyResult<Self> {
                if let Ok(v) = ob.cast::<$name>() {
                    return Ok(*v.get());
                }
                if let Ok(s) = ob.extract::<&str>() {
                    if let Some(v) = Self::parse(s) {
                        return Ok(v);
                    }
                }
                let allowed = [$(concat!("'", $text, "'")),+].join(", ");
                Err(PyValueError::new_err(format!("invalid {} = {}: allowed one of {allowed}", $param, ob.repr()?)))
            }
        }
    };
}

choice!(
    /// How the free amplitude and the rigid motion are matched (theory §5).
    Normalisation, "normalisation", sfr_core::oned::Normalisation, {
        /// On `u*` (the paper's figures), then convolved.
        UStar = "ustar" => sfr_core::oned::Normalisation::UStar,
        /// On the convolved field (slip ratio 1).
        Convolved = "convolved" => sfr_core::oned::Normalisation::Convolved,
    }
);

choice!(
    /// The bottom of the plate-drag bed.
    Bottom, "bottom", bool, {
        /// A deep bed: no rigid translation (`u -> 0` at depth).
        SemiInfinite = "semi-infinite" => true,
        /// A rough floor at rest at `depth`.
        Rest = "rest" => false,
    }
);

choice!(
    /// The frame of the exact heap state's points.
    HeapFrame, "frame", bool, {
        /// Surface along `+x`.
        Heap = "heap" => true,
        /// The lab frame.
        Lab = "lab" => false,
    }
);

choice!(
    /// How a wall boost of the Couette shear stress spreads over the circles.
    BoostLaw, "law", sfr_core::oned::BoostLaw, {
        /// `(r_w/r)^2`: torque balance (theory §7).
        Torque = "torque" => sfr_core::oned::BoostLaw::TorqueBalance,
        /// `(r_w/r)`, as the paper writes.
        Linear = "linear" => sfr_core::oned::BoostLaw::Linear,
    }
);

choice!(
    /// Where the tensor-grid drift is evaluated.
    Faces, "faces", sfr_core::polar::sfr::FaceDrift, {
        /// Exact on the faces.
        Exact = "exact" => sfr_core::polar::sfr::FaceDrift::Exact,
        /// Averaged from the cells.
        CellMean = "cell_mean" => sfr_core::polar::sfr::FaceDrift::CellMean,
    }
);

/// Registers the choice enums.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<Normalisation>()?;
    m.add_class::<Bottom>()?;
    m.add_class::<HeapFrame>()?;
    m.add_class::<BoostLaw>()?;
    m.add_class::<Faces>()?;
    Ok(())
}
