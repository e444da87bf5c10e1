//! Gain tables: the request grid ([`grid`]), the batch solve with resume,
//! sidecar and merge ([`batch`]), the validated CSV and its bilinear look-up
//! ([`load`]), tables solved on the spot for a simulation ([`spot`]) and the
//! firmware exports ([`export`]).

pub mod batch;
pub mod export;
pub mod grid;
pub mod load;
pub mod spot;
