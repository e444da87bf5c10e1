//! slipsearch: periodic hopping orbits and step-to-step gains for the
//! energy-controlled damped SLIP (PogoX).
pub mod canonical;
pub mod integrate;
pub mod map;
pub mod model;
pub mod orbit;
pub mod params;
pub mod report;
pub mod s2s;
pub mod swing;
pub mod thrust;
