//! The design tools of the paper: vertical hopping in closed form and the
//! design sweep ([`design`]), the cost of transport of hopping against
//! flying ([`cot`]) and the S2S dynamics identified from logged steps
//! ([`identify`]).

pub mod cot;
pub mod design;
pub mod identify;
