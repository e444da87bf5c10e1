//! One module per command, each with its options and its `run`.

pub mod basin;
pub mod branch;
pub mod cot;
pub mod design;
pub mod export;
pub mod identify;
pub mod map;
pub mod merge;
pub mod orbit;
pub mod params;
pub mod plot;
pub mod push_limit;
pub mod sim;
pub mod table;
pub mod thrust_bounds;
pub mod viability;
