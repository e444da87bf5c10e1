//! Vertical hopping design analysis (docs/model.md §10, paper Fig. 5 a, b): how
//! much bang-bang thrust a periodic vertical hop needs, in closed form.
//!
//! * [`vertical_hop`]: one hop phase by phase and the thrust that makes it
//!   periodic ([`VerticalHop`], [`Hop`], [`ThrustNeed`], [`DesignError`]);
//! * [`oscillator`]: the damped spring-mass of stance in closed form
//!   ([`Oscillator`], [`Transient`]);
//! * [`thrust_sweep`]: the sweep of Fig. 5 (a, b) over stiffness, mass and
//!   apex height, and its CSV ([`sweep`], [`SweepSpec`], [`SweepPoint`]).

pub mod oscillator;
pub mod thrust_sweep;
pub mod vertical_hop;

pub use oscillator::{Damping, Oscillator, Transient};
pub use thrust_sweep::{
    create_csv, csv_row, sweep, write_csv, Panel, PointSummary, SweepPoint, SweepSpec, CSV_HEADER,
};
pub use vertical_hop::{DesignError, Hop, ThrustNeed, VerticalHop, APEX_TOL};
