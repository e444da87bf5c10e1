//! The hybrid model and its apex-to-apex map: the three phases as systems
//! with their right-hand sides and guards ([`phases`]), the Poincaré map and
//! its per-step report ([`map`]), the map's exact derivative by the
//! variational equations ([`sensitivity`]), every flight integrated branch
//! by branch of the clamped thrust (`switching`), and one hop sampled on a time grid
//! ([`trajectory`]).

mod held;
pub mod map;
pub mod phases;
pub mod sensitivity;
mod switching;
pub mod trajectory;

pub use switching::MAX_SWITCHES;
