//! Butcher tableaux of the explicit Runge–Kutta pairs, as data: nodes,
//! matrix, weights, error weights and dense-output coefficients, each
//! module with its source and the formulas a stepper needs.
//!
//! * [`dp5`]: Dormand–Prince 5(4), the pair the integrator steps with.
//!
//! Every tableau is checked against the order conditions of all rooted
//! trees (the test-only `order` module).

pub mod dp5;
#[cfg(test)]
mod order;
