//! One module per command.

pub mod cot;
pub mod identify;
pub mod sim;
