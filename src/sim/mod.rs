//! Closed-loop simulation: the embedded [`controller`](crate::controller)
//! ticking at its rate against a continuous plant, with the command held
//! between ticks (zero-order hold).
//!
//! ```text
//! every tick t_k = k/rate:  measurement = plant state + seeded noise, contact flag
//!                           command     = controller.tick(measurement)
//!                           plant       integrated to t_k+1 with the command held,
//!                                       split where a push starts or ends
//! ```
//!
//! A [`Scenario`] holds what a run varies: duration, target and its changes,
//! horizontal force pulses, a piecewise-constant [`Ground`], an attitude lag
//! and sensor noise. The plant is the 3-D SLIP ([`SlipPlant`]); planar runs
//! are its special case with no lateral motion. Any other model of the
//! robot implementing [`Plant`] runs in the same loop ([`run_plant`]), as
//! the rigid-body model does ([`crate::rigid::run`]);
//! [`prediction_errors`] measures how far either plant strays from the
//! S2S model the gains were designed on. A run that fails physically (the
//! mass reaches the ground, a foot strikes a step's riser, a phase lasts
//! over 10 s) ends there and is reported as a fall, with the reason
//! ([`SimError`]).

mod error;
mod estimate_error;
mod ground;
pub mod noise;
mod plant;
mod prediction;
mod record;
mod run;
mod scenario;
pub mod slip;

pub use error::{FallCause, SimError};
pub use estimate_error::{estimate_errors, ErrorStats, EstimateErrors, PAIR_WINDOW};
pub(crate) use ground::Stretch;
pub use ground::{Ground, GroundStep, Segment};
pub(crate) use plant::check_progress;
pub use plant::{Plant, PlantEvent, Snapshot};
pub use prediction::{prediction_errors, PredictionError, PredictionErrors};
pub use record::{ApexRecord, Decision, FlagCounts, SimResult, TickSample};
pub use run::{check_run, run, run_plant, MAX_RECORDED_TICKS, MAX_TICKS};
pub use scenario::{Noise, Push, Retarget, Scenario, ScenarioError, ScenarioField};
pub use slip::SlipPlant;
