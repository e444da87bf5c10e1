//! The plant's side of the tick loop: the trait a continuous model of the
//! robot implements ([`Plant`]), what its sensors see ([`Snapshot`]), what
//! happens inside it between two ticks ([`PlantEvent`]) and the progress
//! checks every plant makes.

use super::error::SimError;
use crate::controller::{Command, Phase};

/// What the plant's sensors see, without noise.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Snapshot {
    /// Time (s).
    pub t: f64,
    /// Position of the mass (m).
    pub position: [f64; 3],
    /// Velocity of the mass (m/s).
    pub velocity: [f64; 3],
    /// The plant's phase.
    pub phase: Phase,
    /// The leg angles `(θx, θy)` (rad): the actual leg in stance, the
    /// realised command in flight.
    pub leg: [f64; 2],
    /// Leg compression `l0 − l` (m), 0 in flight.
    pub compression: f64,
    /// Force of the ground on the foot, `F_s e` (N), 0 in flight.
    pub ground_force: [f64; 3],
    /// Thrust impulse so far `∫F_t dt` (N·s).
    pub impulse: f64,
    /// Ground height under the mass (m).
    pub ground: f64,
}

/// Something that happened inside the plant between two ticks.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum PlantEvent {
    /// `zd` fell through 0 after liftoff.
    Apex {
        /// When (s).
        t: f64,
        /// Where (m).
        position: [f64; 3],
        /// Horizontal velocity (m/s).
        velocity: [f64; 2],
    },
    /// The foot touched the ground.
    Touchdown {
        /// When (s).
        t: f64,
        /// Foot position (m).
        foot: [f64; 3],
        /// Leg angles at touchdown (rad).
        leg: [f64; 2],
    },
    /// The foot left the ground.
    Liftoff {
        /// When (s).
        t: f64,
        /// Compression left in the leg (m).
        compression: f64,
    },
    /// The largest compression over a stretch of stance (m).
    Compression {
        /// `l0 − l_min` (m).
        compression: f64,
    },
}

/// A continuous plant the controller can be run against: the SLIP
/// ([`SlipPlant`](super::SlipPlant)), or another model of the robot.
pub trait Plant {
    /// What the sensors would see now (without noise).
    fn snapshot(&self) -> Snapshot;
    /// The start of a tick with command `cmd` (what changes at once when a
    /// command arrives), appending what happened to `events`.
    fn start_tick(&mut self, cmd: &Command, events: &mut Vec<PlantEvent>) -> Result<(), SimError>;
    /// Advances to `t_end` (s) with the command and the horizontal external
    /// force `force` (N) held, appending what happened to `events`.
    fn advance(
        &mut self,
        t_end: f64,
        cmd: &Command,
        force: [f64; 2],
        events: &mut Vec<PlantEvent>,
    ) -> Result<(), SimError>;
}

/// Most plant events in one call of [`Plant::advance`] (one tick or less)
/// before the hop counts as collapsed.
const MAX_EVENTS_PER_ADVANCE: usize = 64;

/// The checks a plant makes before each integration in
/// [`Plant::advance`]: a phase over 10 s (docs/model.md §3, as in the map) and
/// a hop that alternates touchdown and liftoff without moving on (more
/// than 64 events in one tick) end the run.
pub(crate) fn check_progress(t: f64, phase_start: f64, new_events: usize) -> Result<(), SimError> {
    if t - phase_start > crate::model::map::PHASE_TIMEOUT {
        return Err(SimError::PhaseTimeout { t });
    }
    if new_events > MAX_EVENTS_PER_ADVANCE {
        return Err(SimError::Collapsed { t });
    }
    Ok(())
}
