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
