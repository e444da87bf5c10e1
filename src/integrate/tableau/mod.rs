//! Butcher tableaux of the explicit Runge–Kutta pairs, as data: nodes,
//! matrix, weights, error weights and dense-output coefficients, each
//! module with its source and the formulas a stepper needs.
//!
//! * [`dp5`]: Dormand–Prince 5(4), the pair the integrator steps with.
//! * [`dop853`]: Dormand–Prince 8(5,3) of Hairer's `DOP853`, 7th-order dense
//!   output.
//! * [`vern65`]: Verner's "most efficient" 6(5) pair, 6th-order interpolant.
//!
//! Every tableau is checked against the order conditions of all rooted
//! trees (the test-only `order` module).

// Not yet stepped with: the generalised stepper (issue #14) will use them;
// their tests use every constant.
#[cfg_attr(not(test), allow(dead_code))]
pub mod dop853;
pub mod dp5;
#[cfg(test)]
mod order;
#[cfg_attr(not(test), allow(dead_code))]
pub mod vern65;
