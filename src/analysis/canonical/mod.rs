//! The canonical conservative SLIP of Seyfarth, Geyer & Herr (J Exp Biol
//! 206:2547, 2003, Fig. 6) and Seyfarth et al. (J Biomech 35:649, 2002):
//! the apex-height return map at fixed system energy, its fixed points and
//! the band of angles of attack in which a stable fixed point exists.
//!
//! The model is the map of [`crate::model::map`] with the leg held at the
//! touchdown angle all through flight ([`Swing::Hold`](crate::controller::swing::Swing::Hold)), no damping and no
//! thrust (`d = 0`, `F_min = F_max = 0`, so the CLF-QP thrust is clamped to
//! 0). It conserves the mechanical energy, so an apex is fixed by its height
//! alone:
//!
//! ```text
//! E   = ½ m vx² + m g y                  system energy            (J)
//! vx  = sqrt(2 (E − m g y) / m)          forward speed at apex y  (m/s)
//! y'  = P(y; α0)                         next apex height         (m)
//! α0  = π/2 − u                          angle of attack from the ground;
//!                                        u = leg angle from the vertical,
//!                                        foot ahead (docs/model.md §1)
//! ```
//!
//! An apex height is feasible for `α0` when the leg can be held there and
//! the mass still moves:
//!
//! ```text
//! l0 sin α0  <  y  ≤  E / (m g)
//! ```
//!
//! A fixed point `y* = P(y*)` is stable when `|P'(y*)| < 1`. As `α0`
//! varies, fixed points are born in pairs at a saddle-node (`P' = +1`) and
//! the stable one of the pair loses stability where `P' = −1`; the band of
//! [`CanonicalSlip::stable_band`] is bounded by those two events.
//!
//! The return map counts a step that ends moving backwards (`xd' ≤ 0`) as a
//! failure, as Seyfarth et al. do: such a step is not running, although its
//! apex height may coincide with the previous one.
//!
//! Files: the model and its return map ([`slip`]), the fixed points at one
//! angle of attack ([`fixed_points`]), the stable band of angles
//! ([`band`]), the fixed point continued in the angle ([`branch`]) and the
//! errors ([`error`]).

pub mod band;
pub mod branch;
pub mod error;
pub mod fixed_points;
pub mod slip;

pub use band::{BandEdge, BandOptions, EdgeKind, StableBand};
pub use branch::CanonicalBranch;
pub use error::CanonicalError;
pub use fixed_points::{FixedPoint, FixedPointScan, ScanOptions};
pub use slip::{CanonicalSlip, SlipConstants};
