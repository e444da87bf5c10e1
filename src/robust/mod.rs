//! Robustness maps of the closed loop (docs/model.md §14): which start
//! apexes it recovers from, and how hard a push it takes.
//!
//! * [`criterion`]: when a run recovers ([`assess`]), and why it does not
//!   ([`Reason`]);
//! * [`closed_loop`]: the controller against a plant, as `slipsearch sim`
//!   runs it ([`ClosedLoop`]);
//! * [`basin`]: the basin over a grid of start apexes, in parallel and in
//!   grid order;
//! * [`file`](mod@file): the basin's CSV, atomic and resumable like a gain table's;
//! * [`push`]: the largest recoverable push at each phase of the hop, by
//!   bracketing and bisection;
//! * [`viability`]: the viability kernel of the open-loop SLIP map on a
//!   grid of apex states and touchdown angles.

pub mod basin;
pub mod closed_loop;
pub mod criterion;
pub mod file;
pub mod push;
pub mod viability;

pub use basin::{BasinCell, BasinError, BasinGrid, BasinJob};
pub use closed_loop::ClosedLoop;
pub use criterion::{assess, Limits, Reason, Recovery};
pub use file::BasinProgress;
pub use push::{Direction, PushError, PushPoint, PushRequest, SteadyHop};
pub use viability::{Kernel, ViabilityRequest};
