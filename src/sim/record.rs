//! What a run records: the plant's true apexes, the controller's touchdown
//! decisions, the per-tick trajectory, the flags raised and the outcome.

use super::error::SimError;
use super::plant::Snapshot;
use crate::controller::{self, Command, Target};
use serde::Serialize;

/// A true apex of the plant.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct ApexRecord {
    /// Time (s).
    pub t: f64,
    /// Position (m).
    pub x: f64,
    /// Lateral position (m).
    pub y: f64,
    /// Height (m, world).
    pub z: f64,
    /// Forward velocity (m/s).
    pub vx: f64,
    /// Lateral velocity (m/s).
    pub vy: f64,
}

/// A touchdown command the controller decided, with what it was based on.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Decision {
    /// Estimated apex time (s).
    pub t: f64,
    /// Estimated apex height (m).
    pub z: f64,
    /// Measured apex velocity `(xd, yd)` (m/s).
    pub velocity: [f64; 2],
    /// Foothold height the look-up used (m).
    pub z_g: f64,
    /// Target velocity `(v_x, v_y)` (m/s).
    pub target: [f64; 2],
    /// Touchdown command `(u_x, u_y)` (rad).
    pub u: [f64; 2],
    /// `u*` per plane (rad), `null` where the look-up failed.
    pub u_star: [Option<f64>; 2],
    /// `K` per plane (rad/(m/s)).
    pub k: [Option<f64>; 2],
    /// `A` per plane (-).
    pub a: [Option<f64>; 2],
    /// `B` per plane (m/s/rad).
    pub b: [Option<f64>; 2],
    /// The look-up was clamped to the table.
    pub clamped: bool,
    /// The look-up failed and fell back.
    pub failed: bool,
    /// The command saturated at `±u_max`.
    pub saturated: bool,
}

impl Decision {
    /// The record of the controller's decision `a`.
    pub(super) fn from_apex(a: &controller::ApexDecision) -> Decision {
        let pick = |f: fn(&controller::Lookup) -> f64| a.lookup.map(|l| l.as_ref().map(f));
        Decision {
            t: a.t,
            z: a.z,
            velocity: a.velocity,
            z_g: a.z_g,
            target: [a.target.v_x, a.target.v_y],
            u: a.u,
            u_star: pick(|l| l.u_star),
            k: pick(|l| l.k),
            a: pick(|l| l.a),
            b: pick(|l| l.b),
            clamped: a.flags.table_clamped,
            failed: a.flags.table_failed,
            saturated: a.flags.saturated,
        }
    }
}

/// One tick of the trajectory.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TickSample {
    /// The plant at the tick.
    pub plant: Snapshot,
    /// The command sent at the tick.
    pub command: Command,
    /// The push force over the coming period (N).
    pub push: [f64; 2],
    /// The target at the tick.
    pub target: Target,
}

/// How often each flag was raised, counted in ticks.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
pub struct FlagCounts {
    /// Ticks with an invalid measurement.
    pub invalid_measurement: usize,
    /// Apex decisions whose look-up was clamped.
    pub table_clamped: usize,
    /// Apex decisions whose look-up failed.
    pub table_failed: usize,
    /// Apex decisions that saturated.
    pub saturated: usize,
}

/// The outcome of a run.
#[derive(Clone, Debug, PartialEq)]
pub struct SimResult {
    /// Whether the run ended early ([`SimResult::failure`] says why).
    pub fell: bool,
    /// Why it ended early.
    pub failure: Option<SimError>,
    /// Time reached (s).
    pub t_end: f64,
    /// The plant's true apexes.
    pub apexes: Vec<ApexRecord>,
    /// The controller's touchdown decisions.
    pub decisions: Vec<Decision>,
    /// Largest leg compression (m).
    pub max_compression: f64,
    /// Smallest and largest commanded thrust (N).
    pub thrust_range: [f64; 2],
    /// Thrust impulse `∫F_t dt` (N·s).
    pub impulse: f64,
    /// Horizontal distance travelled `(Δx, Δy)` (m).
    pub distance: [f64; 2],
    /// Flags raised.
    pub flags: FlagCounts,
    /// Touchdowns.
    pub touchdowns: usize,
    /// Where the foot touched down, in order (m).
    pub footholds: Vec<[f64; 3]>,
    /// The trajectory, one sample per tick, when asked for.
    pub samples: Vec<TickSample>,
}
