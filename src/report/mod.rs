//! What the commands print, one file per command: the text and JSON of the
//! map and orbit ([`orbit`]), a gain-table run ([`table`]), a closed-loop
//! run and its CSV ([`sim`]), the design analysis ([`design`]), the cost of
//! transport ([`cot`]), the S2S identification ([`identify`]) and the
//! thrust bounds ([`thrust_bounds`]); [`cell`] formats an optional number
//! for the text tables, with [`crate::number`]'s rule for every printed
//! number.

pub mod branch;
pub mod cell;
pub mod cot;
pub mod design;
pub mod identify;

pub mod orbit;
pub mod robust;
pub mod sim;
pub mod table;
pub mod thrust_bounds;
