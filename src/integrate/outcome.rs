//! What one call of the integrator is asked for and what it returns: the
//! span, why it stopped, the end state, the work counters and the failures.

use super::system::{State, MAX_EVENTS};
use crate::number::Sig;

/// Where one call of [`Integrator::solve`](super::Integrator::solve) must stop or step exactly.
#[derive(Clone, Copy, Debug)]
pub struct Span<'a> {
    /// Integrate no further than this time (s).
    pub t_end: f64,
    /// Times the integrator steps onto exactly (sorted; those outside
    /// `(t0, t_end)` are ignored) because the right-hand side is not smooth
    /// there. The slope is re-evaluated after each.
    pub breakpoints: &'a [f64],
    /// Largest step allowed (s).
    pub h_max: f64,
}

/// Why [`Integrator::solve`](super::Integrator::solve) returned.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Stop {
    /// Terminal event `index` fired.
    Event(usize),
    /// `t_end` was reached.
    End,
}

/// The end of one call of [`Integrator::solve`](super::Integrator::solve).
#[derive(Clone, Copy, Debug)]
pub struct Outcome<const N: usize> {
    /// Why it stopped.
    pub stop: Stop,
    /// Time reached (s).
    pub t: f64,
    /// State at `t`.
    pub y: State<N>,
    /// The step the control proposed next (s), for an integration that goes
    /// on from here ([`Integrator::solve_from`](super::Integrator::solve_from)); NaN
    /// when no step was taken.
    pub h_next: f64,
}

/// Work counters, accumulated over calls until [`Integrator::reset_stats`](super::Integrator::reset_stats).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Stats {
    /// Right-hand-side evaluations.
    pub rhs_evals: usize,
    /// Accepted steps.
    pub accepted: usize,
    /// Rejected steps.
    pub rejected: usize,
    /// Guard evaluations (sampling and root finding).
    pub guard_evals: usize,
}

/// Integration failures. Each carries the time at which it happened.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
pub enum IntegrateError {
    /// The step size control asked for a step below `h_min`.
    #[error(
        "integration step fell to {h:e} s (below the limit) at t = {} s",
        Sig(*t)
    )]
    StepSizeTooSmall { t: f64, h: f64 },
    /// The right-hand side produced a non-finite value.
    #[error("the right-hand side is not finite at t = {} s", Sig(*t))]
    NonFinite { t: f64 },
    /// More than `max_steps` accepted steps.
    #[error(
        "more than {steps} integration steps without reaching t = {} s",
        Sig(*t_end)
    )]
    TooManySteps { steps: usize, t_end: f64 },
    /// The system declares more guards than [`MAX_EVENTS`].
    #[error("a system may have at most {MAX_EVENTS} guards, this one has {count}")]
    TooManyEvents { count: usize },
}

/// An integration that failed: never input.
impl crate::ErrorClass for IntegrateError {
    fn is_input(&self) -> bool {
        false
    }
}
