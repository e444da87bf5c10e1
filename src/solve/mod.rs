//! Solvers on the map: periodic orbits ([`orbit`]) by Newton's method
//! ([`newton`]) on central differences ([`fd`]), the step-to-step
//! linearisation and the deadbeat gain ([`s2s`]) and Brent's bracketed root
//! finder ([`brent`]), on the map of the plant chosen ([`plant`]); branches
//! of orbits in one parameter, with their events ([`continuation`]).

pub mod brent;
pub mod continuation;
pub mod fd;
pub mod newton;
pub mod orbit;
pub mod plant;
pub mod s2s;
