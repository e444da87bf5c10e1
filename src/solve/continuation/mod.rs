//! Continuation of periodic orbits in one parameter (docs/model.md §13):
//! a generic pseudo-arclength continuation of `F(x, λ) = 0`
//! ([`tracker`]) on a [`Branch`] ([`problem`]), with events located
//! between its points ([`events`]); the branch of the SLIP's periodic
//! orbit `(z*, u*)` in a parameter ([`orbit_branch`], [`param`]) and the
//! fraction of each flight phase the thrust spends at `F_max`
//! ([`saturation`]). The canonical SLIP's return-map branch is
//! [`crate::analysis::canonical::branch`].

pub mod events;
pub mod linalg;
pub mod orbit_branch;
pub mod param;
pub mod problem;
pub mod saturation;
pub mod tracker;

pub use events::{Event, EventKind, FlightPhase};
pub use param::{ContinuationParam, ParamKeyError};
pub use problem::{central_jacobian, central_lambda, Branch, Jacobian, PointInfo, Test};
pub use tracker::{continue_branch, Continuation, ContinuationError, Point, Settings, Stop};
