//! Why a canonical SLIP, a step or a search was refused.

use crate::model::map::MapError;
use crate::params::ParamError;
use crate::ErrorClass;

/// Why a canonical-SLIP computation failed.
#[derive(Debug, thiserror::Error)]
pub enum CanonicalError {
    /// The constants do not form a valid parameter set.
    #[error(transparent)]
    Params(#[from] ParamError),
    /// The system energy is not finite or not positive.
    #[error("system energy {energy} J must be finite and > 0")]
    InvalidEnergy {
        /// The energy given (J).
        energy: f64,
    },
    /// A height or an angle is NaN or infinite.
    #[error("`{name}` is not finite ({value})")]
    NonFinite {
        /// Which input.
        name: &'static str,
        /// Its value.
        value: f64,
    },
    /// The apex lies above the height the energy can reach.
    #[error("apex height {y} m is above E/(m g) = {y_max} m: no forward speed is left")]
    AboveEnergy {
        /// The apex height (m).
        y: f64,
        /// `E/(m g)` (m).
        y_max: f64,
    },
    /// The step ended moving backwards or standing: not running.
    #[error("the step reverses: forward speed at the next apex {v_next} m/s ≤ 0")]
    Reversed {
        /// Forward speed at the next apex (m/s).
        v_next: f64,
    },
    /// The one-step map failed (apex below touchdown height, the mass hit
    /// the ground, no ascent, …).
    #[error(transparent)]
    Map(#[from] MapError),
    /// A scan or band option breaks its rule.
    #[error("invalid option `{name}` = {value}: {rule}")]
    InvalidOption {
        /// The option.
        name: &'static str,
        /// Its value.
        value: f64,
        /// The rule broken.
        rule: &'static str,
    },
    /// The band search needs a stable fixed point at its seed angle.
    #[error("no stable fixed point at the seed angle of attack {alpha_deg}°")]
    NoStableSeed {
        /// The seed angle of attack (deg from the ground).
        alpha_deg: f64,
    },
    /// The coarse scan found stable fixed points all the way to its reach
    /// (or to the end of the valid angles): the band has no edge there.
    #[error("stable fixed points persist up to {alpha_deg}°, the end of the search")]
    BandOpen {
        /// The last angle scanned (deg from the ground).
        alpha_deg: f64,
    },
}

/// Constants, energies, heights and options that break their rules are
/// input; a map step that fails says itself; a step that reverses, a
/// missing stable seed and an open band are results.
impl ErrorClass for CanonicalError {
    fn is_input(&self) -> bool {
        match self {
            CanonicalError::Params(_)
            | CanonicalError::InvalidEnergy { .. }
            | CanonicalError::NonFinite { .. }
            | CanonicalError::AboveEnergy { .. }
            | CanonicalError::InvalidOption { .. } => true,
            CanonicalError::Map(e) => e.is_input(),
            CanonicalError::Reversed { .. }
            | CanonicalError::NoStableSeed { .. }
            | CanonicalError::BandOpen { .. } => false,
        }
    }
}
