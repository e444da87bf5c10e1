//! What goes into a tick and what comes out: the phase, the target, the
//! measurement, the command and the flags.

use super::Lookup;

/// The phases of one hop.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Phase {
    /// Flight from apex to touchdown.
    Descent,
    /// Foot on the ground.
    Stance,
    /// Flight from liftoff to apex.
    Ascent,
}

impl Phase {
    /// Lower-case name.
    pub fn name(self) -> &'static str {
        match self {
            Phase::Descent => "descent",
            Phase::Stance => "stance",
            Phase::Ascent => "ascent",
        }
    }
}

impl core::fmt::Display for Phase {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(self.name())
    }
}

/// The desired motion.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Target {
    /// Desired apex height `h_d` above the world's zero (m).
    pub h_d: f64,
    /// Desired forward velocity `v_x` (m/s).
    pub v_x: f64,
    /// Desired lateral velocity `v_y` (m/s); ignored when planar.
    pub v_y: f64,
}

/// One tick's input: the state estimate (world frame: x forward, y left,
/// z up), the contact flag and the target.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Measurement {
    /// Position of the mass `(x, y, z)` (m).
    pub position: [f64; 3],
    /// Velocity of the mass `(xd, yd, zd)` (m/s).
    pub velocity: [f64; 3],
    /// Whether the foot is on the ground.
    pub contact: bool,
    /// The desired motion.
    pub target: Target,
}

impl Measurement {
    pub(super) fn is_finite(&self) -> bool {
        self.position.iter().all(|x| x.is_finite())
            && self.velocity.iter().all(|x| x.is_finite())
            && self.target.h_d.is_finite()
            && self.target.v_x.is_finite()
            && self.target.v_y.is_finite()
    }
}

/// What went off-nominal; all false in nominal hopping.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Flags {
    /// This tick's measurement or target was not finite (the last command
    /// was held), or so extreme that the leg estimate overflowed (the
    /// neutral leg was commanded).
    pub invalid_measurement: bool,
    /// The last apex look-up was clamped to the table's range.
    pub table_clamped: bool,
    /// The last apex look-up failed and fell back (see the module docs).
    pub table_failed: bool,
    /// The last touchdown command was saturated at `±u_max`.
    pub saturated: bool,
}

impl Flags {
    /// Whether any flag is set.
    pub fn any(&self) -> bool {
        self.invalid_measurement || self.table_clamped || self.table_failed || self.saturated
    }
}

/// One tick's output: the paper's four commands `[F_t, roll, pitch, yaw]`
/// and what produced them.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Command {
    /// Total thrust `F_t` (N), in `[F_min, F_max]`.
    pub thrust: f64,
    /// Roll (rad), PX4 convention (FRD body, NED world, ZYX Euler).
    pub roll: f64,
    /// Pitch (rad), PX4 convention.
    pub pitch: f64,
    /// Yaw (rad), held.
    pub yaw: f64,
    /// The leg angles `(θx, θy)` (rad) the attitude realises (foot toward
    /// +x, +y positive).
    pub leg: [f64; 2],
    /// The phase this tick ran in.
    pub phase: Phase,
    /// This tick's flags and those of the hop's apex decision.
    pub flags: Flags,
}

/// What the controller decided at the last apex.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ApexDecision {
    /// Estimated apex time (s, controller clock).
    pub t: f64,
    /// Estimated apex height (m, world).
    pub z: f64,
    /// Apex velocity `(xd, yd)` (m/s).
    pub velocity: [f64; 2],
    /// Foothold height `z_g` the look-up referred to (m).
    pub z_g: f64,
    /// The target at the apex.
    pub target: Target,
    /// Touchdown command `(u_x, u_y)` (rad), after saturation.
    pub u: [f64; 2],
    /// The look-ups `(sagittal, lateral)`; `None` where it failed (the
    /// lateral one also when planar).
    pub lookup: [Option<Lookup>; 2],
    /// Flags of the decision.
    pub flags: Flags,
}
