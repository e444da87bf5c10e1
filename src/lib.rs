//! slipsearch: periodic hopping orbits and step-to-step gains for the
//! energy-controlled damped SLIP (PogoX).
pub mod params;
pub mod swing;
