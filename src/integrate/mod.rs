//! Event-triggered integration with embedded Runge–Kutta pairs: the
//! design's Dormand–Prince 5(4) by default, DOP853 and Verner 6(5) beside
//! it ([`Method`]).
//!
//! One integrator core for every phase of every model: a [`System`] gives its
//! right-hand side and its guards, [`Integrator::solve`] integrates it from `t0`
//! until a terminal event fires or `t_end` is reached, stepping exactly onto
//! breakpoints (where the right-hand side is not smooth) on the way.
//!
//! * Adaptive steps with PI control (Hairer, Nørsett & Wanner, *Solving ODEs
//!   I*, §II.4; Gustafsson 1991), FSAL, each pair's own dense output.
//! * Events: guards are checked at the ends of every accepted step. A guard
//!   that can dip through zero and back inside one step declares a bound `κ`
//!   on `|g''|`; it then lies above the chord between two samples less
//!   `κ w²/8`, and the step is bisected on the dense output until that bound
//!   rules out a hidden crossing in every piece, or a sign change shows. A
//!   sign change in the requested direction is bracketed and refined with
//!   the Illinois method to a bracket no wider than `event_tol` (1e-12 s by
//!   default); the reported event time is the side of the bracket past the
//!   crossing, so the next phase starts with its guard already crossed.
//! * The state is a fixed-size `SVector<f64, N>`: no heap allocation.

mod control;
mod dense;
mod events;
mod integrator;
mod method;
mod options;
mod outcome;
mod pairs;
mod system;
pub(crate) mod tableau;

pub use dense::{Dense, Step};
pub use events::{Direction, EventSpec};
pub use integrator::Integrator;
pub use method::{Method, UnknownMethod};
pub use options::Options;
pub use outcome::{IntegrateError, Outcome, Span, Stats, Stop};
#[cfg(test)]
pub(crate) use system::assert_rhs_and_guards_are_the_two_calls;
pub use system::{Observer, State, System, MAX_EVENTS};
