//! What the commands print: the text and JSON of the map and orbit
//! ([`orbit`]) and of a closed-loop run ([`sim`]).

pub mod orbit;
pub mod sim;
