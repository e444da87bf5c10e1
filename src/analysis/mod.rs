//! The analyses beside the pipeline:
//!
//! * [`design`]: vertical hopping with bang-bang thrust in closed form and
//!   the design sweep of Fig. 5 (a, b) (`design/vertical_hop.rs`,
//!   `design/oscillator.rs`, `design/thrust_sweep.rs`);
//! * [`cot`]: the cost of transport of hopping against flying (Fig. 5 c),
//!   the flying mode a thrust-bounded point mass ([`point_mass`]);
//! * [`identify`]: the S2S dynamics identified from logged steps;
//! * [`canonical`]: the conservative SLIP's apex-height return map, its
//!   fixed points and stable band, for the validation against Seyfarth et
//!   al. (2003).

pub mod canonical;
pub mod cot;
pub mod design;
pub mod identify;
pub mod point_mass;
