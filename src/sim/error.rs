//! Why a run ended early.

use crate::ErrorClass;

/// Why a run ended early: the robot fell.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
pub enum SimError {
    /// One phase lasted longer than 10 s.
    #[error("a phase lasted over 10 s (at t = {t:.3} s)")]
    PhaseTimeout {
        /// When (s).
        t: f64,
    },
    /// The mass came down to the foot's height in stance.
    #[error("the mass reached the ground at t = {t:.3} s, x = {x:.3} m")]
    MassOnGround {
        /// When (s).
        t: f64,
        /// Where (m).
        x: f64,
    },
    /// The apex came below the touchdown height: the rest-length foot is in
    /// the ground.
    #[error("the apex at t = {t:.3} s (z = {z:.3} m) is below the touchdown height: the foot is {depth:.3} m in the ground")]
    ApexBelowTouchdown {
        /// When (s).
        t: f64,
        /// Apex height (m).
        z: f64,
        /// How deep the rest-length foot is (m).
        depth: f64,
    },
    /// The foot passed over a step's edge below its top.
    #[error("the foot struck the riser of the step at x = {x:.3} m, {depth:.3} m below its top, at t = {t:.3} s")]
    RiserStrike {
        /// When (s).
        t: f64,
        /// Where (m).
        x: f64,
        /// How far below the top (m).
        depth: f64,
    },
    /// Touchdown and liftoff alternate without the hop moving on (the leg
    /// folded under the mass).
    #[error("the hop collapsed at t = {t:.3} s: the leg touches down and lifts off again at once")]
    Collapsed {
        /// When (s).
        t: f64,
    },
    /// The integrator failed.
    #[error("integration failed at t = {t:.3} s: {source}")]
    Integrate {
        /// When (s).
        t: f64,
        /// Why.
        source: crate::integrate::IntegrateError,
    },
}

/// A fall is the run's result, never input.
impl ErrorClass for SimError {
    fn is_input(&self) -> bool {
        false
    }
}

/// What kind of fall a [`SimError`] is, without its numbers: the cause a
/// robustness map records per cell ([`crate::robust`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum FallCause {
    /// [`SimError::PhaseTimeout`].
    PhaseTimeout,
    /// [`SimError::MassOnGround`].
    MassOnGround,
    /// [`SimError::ApexBelowTouchdown`].
    ApexBelowTouchdown,
    /// [`SimError::RiserStrike`].
    RiserStrike,
    /// [`SimError::Collapsed`].
    Collapsed,
    /// [`SimError::Integrate`].
    Integrate,
}

impl FallCause {
    /// Every cause, in the order of [`SimError`]'s variants.
    pub const ALL: [FallCause; 6] = [
        FallCause::PhaseTimeout,
        FallCause::MassOnGround,
        FallCause::ApexBelowTouchdown,
        FallCause::RiserStrike,
        FallCause::Collapsed,
        FallCause::Integrate,
    ];

    /// The cause as files spell it (`mass_on_ground`).
    pub fn name(self) -> &'static str {
        match self {
            FallCause::PhaseTimeout => "phase_timeout",
            FallCause::MassOnGround => "mass_on_ground",
            FallCause::ApexBelowTouchdown => "apex_below_touchdown",
            FallCause::RiserStrike => "riser_strike",
            FallCause::Collapsed => "collapsed",
            FallCause::Integrate => "integrate",
        }
    }

    /// The cause of the spelling `name` ([`FallCause::name`]).
    pub fn from_name(name: &str) -> Option<FallCause> {
        FallCause::ALL.into_iter().find(|c| c.name() == name)
    }
}

impl SimError {
    /// The kind of fall.
    pub fn cause(&self) -> FallCause {
        match self {
            SimError::PhaseTimeout { .. } => FallCause::PhaseTimeout,
            SimError::MassOnGround { .. } => FallCause::MassOnGround,
            SimError::ApexBelowTouchdown { .. } => FallCause::ApexBelowTouchdown,
            SimError::RiserStrike { .. } => FallCause::RiserStrike,
            SimError::Collapsed { .. } => FallCause::Collapsed,
            SimError::Integrate { .. } => FallCause::Integrate,
        }
    }
}
