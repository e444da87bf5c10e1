//! Butcher tableaux of the explicit Runge–Kutta pairs, as data: nodes,
//! matrix, weights, error weights and dense-output coefficients, each
//! module with its source and the formulas a stepper needs.
//!
//! * [`dp5`]: Dormand–Prince 5(4), the default pair.
//! * [`dop853`]: Dormand–Prince 8(5,3) of Hairer's `DOP853`, 7th-order dense
//!   output.
//! * [`vern65`]: Verner's "most efficient" 6(5) pair, 6th-order interpolant.
//!
//! Every tableau is checked against the order conditions of all rooted
//! trees (the test-only `order` module).

pub mod dop853;
pub mod dp5;
#[cfg(test)]
mod order;
pub mod vern65;
