//! The embedded hopping controller the robot runs (docs/model.md §8–9).
//!
//! Written like firmware: `core` and `libm` only, no heap, no I/O and no
//! panics in [`Controller::tick`]. Every type is fixed-size and `Copy`; the
//! gain table is borrowed ([`Gains`]), either from a
//! [`GainTable`](crate::table::load::GainTable) loaded at start-up or from the
//! constants `slipsearch export --rust` writes. The lints below and a test
//! that compiles this module (with [`swing`] and
//! [`thrust`](crate::controller::energy)) as a `#![no_std]` crate enforce it.
//!
//! Each tick, at [`Config::rate_hz`] (200 Hz by default):
//!
//! ```text
//! phase machine   stance on contact; ascent after liftoff; descent after the apex
//!                 (zd falls through 0 between ticks)
//! at the apex     (u*, K) = bilinear look-up at (h_d − z_g, v_d)   z_g: last foothold
//!                 u = clamp(u* + K (xd_apex − v_d), ±u_max)        per plane (x, and y in 3-D)
//! flight          swing of docs/model.md §3 towards u (descent) or θn (ascent)
//!                 F_t = CLF-QP of docs/model.md §4 with F_ref = F_pre (the previous command)
//! stance          F_t = F_min, leg angle from the estimated foothold
//! attitude        roll = θy, pitch = asin(sin θx / cos θy), yaw held (PX4: FRD/NED, ZYX)
//! ```
//!
//! Choices the paper leaves open, made here (docs/model.md §8 gathers them):
//!
//! * Events fall between ticks; the controller places them in the tick
//!   before it saw them. Touchdown: where the rest-length leg at the
//!   commanded angle meets the last foothold's level, if that is within the
//!   tick (the ground has not changed), else half a tick back. Liftoff:
//!   where the leg force to the estimated foot, `k (l0 − l) − d ld`,
//!   interpolated between the last stance tick and the first flight tick,
//!   falls through 0 (so the controller knows `k` and `d`). Apex: `τ =
//!   −zd/g_e` before the tick (at most one tick), at the ballistic height
//!   `z + zd²/(2 g_e)`.
//! * The foothold is the rest-length leg's foot at the touchdown so placed:
//!   `p_f = p − v τ + l0 n(θ)`. Its height is `z_g`, the ground the next
//!   hop's look-up and swing refer to. After a step it is off by at most
//!   `|zd| dt/2`; a step smaller than `|zd| dt` (about 1.5 cm at 200 Hz) can
//!   pass for unchanged ground, and the foothold then stays on the old
//!   level, off by that step.
//! * A measurement so extreme (yet finite) that an estimate overflows gives
//!   the neutral leg and the `invalid_measurement` flag.
//! * The descent swing starts from the angle last commanded (`θn` at a
//!   nominal apex); the ascent swing from the leg angle at the estimated
//!   liftoff, as in the continuous model.
//! * The lateral plane uses the same table as the sagittal one (the paper's
//!   decoupled S2S control), with neutral angle 0. This is exact when
//!   `θn = 0` (the `pogox` preset); in 3-D the descent swing's touchdown
//!   height is `z_g + l0 sqrt(1 − sin²u_x − sin²u_y)`.
//! * A look-up that fails (a failed cell, a non-finite query) falls back to
//!   the last look-up that succeeded in that plane, or to `(θn, K = 0)`
//!   (lateral: `(0, 0)`), and is flagged.
//! * A measurement or target that is not finite is not used: the tick holds
//!   the last command (thrust within bounds, finite angles) and flags it.
//!
//! **Apex-state estimator** (on by default: [`Estimator`]). In flight the
//! tick decides on the least-squares fit of the flight arc since liftoff
//! ([`ArcFit`]: the measurements less the motion the commanded thrust
//! gives), not on one measurement: the apex test, the apex decision, the
//! flight thrust and the ascent swing's start use it; each descent tick
//! takes the apex decision again on the fit's later samples, and the
//! touchdown's state is predicted from the arc (the held thrust to the
//! touchdown, then the SLIP's stance, [`flight`]) when the measurement lies
//! within [`Controller::GATE`] of the fit's own noise deviations
//! ([`ArcFit::noise_variance`]). Without noise, with the leg the fit
//! assumes being the applied one, it is the measurement up to rounding;
//! [`Estimator::None`] is the paper's controller.
//!
//! **Attitude lag** (none by default: [`Controller::with_attitude_lag`]).
//! Told the attitude loop's time constant `τ`, the controller models the
//! realised leg as the first-order response to its held commands
//! ([`HeldThrust`]) in the fit, the touchdown and the foothold, and feeds
//! the swing forward, `θ_c = (θ_des(t + dt) − ρ θ(t))/(1 − ρ)`, `ρ =
//! e^{−dt/τ}`, so that the realised leg follows the swing.
//!
//! **Bias correction** (off by default: [`Config::bias_correction`]). On a
//! robot that is not the SLIP each step misses the S2S prediction by a
//! nearly constant `δ` (paper eq. 18), and the deadbeat law turns a constant
//! `δ` into a constant velocity offset. With the correction on, each apex
//! computes the prediction error of the step that ended there, `δ_k =
//! xd_{k+1} − (A e_k + B (u_k − u*) + v_d)`, and adds `−δ̂/B` to the
//! command, `δ̂` the median of the last five: the constant part goes in three
//! steps, while a single disturbed step (a push) does not move the median.

#![deny(
    clippy::std_instead_of_core,
    clippy::std_instead_of_alloc,
    clippy::alloc_instead_of_core,
    clippy::indexing_slicing,
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    clippy::unreachable,
    clippy::todo
)]

pub mod config;
pub mod energy;
pub mod estimate;
pub mod flight;
pub mod gains;
pub mod interface;
pub mod swing;
pub mod tick;

pub use config::{Config, ConfigError};
pub use estimate::{ArcFit, ArcState, Estimator};
pub use flight::{HeldThrust, Stance};
pub use gains::{Gains, GainsError, Lookup, LookupError};
pub use interface::{ApexDecision, Command, Flags, Measurement, Phase, Target};
pub use tick::{attitude, foot_direction, Controller, BIAS_WINDOW};
