//! Solvers on the map: periodic orbits ([`orbit`]) by Newton's method
//! ([`newton`]) on central differences ([`fd`]), the step-to-step
//! linearisation and the deadbeat gain ([`s2s`]) and Brent's bracketed root
//! finder ([`brent`]).

pub mod brent;
pub mod fd;
pub mod newton;
pub mod orbit;
pub mod s2s;
