//! What the commands print: the text and JSON of the map and orbit
//! ([`orbit`]) and of a closed-loop run ([`sim`]).

pub mod cell;
pub mod cot;
pub mod design;
pub mod identify;
pub mod orbit;
pub mod sim;
pub mod table;
pub mod thrust_bounds;
