//! Solvers on the map: periodic orbits by Newton's method ([`orbit`]), the
//! step-to-step linearisation and the deadbeat gain ([`s2s`]) and Brent's
//! bracketed root finder ([`brent`]).

pub mod brent;
pub mod orbit;
pub mod s2s;
