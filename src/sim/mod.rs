//! Closed-loop simulation: the embedded [`controller`]
//! ticking at its rate against a continuous plant, with the command held
//! between ticks (zero-order hold).
//!
//! ```text
//! every tick t_k = k/rate:  measurement = plant state + seeded noise, contact flag
//!                           command     = controller.tick(measurement)
//!                           plant       integrated to t_k+1 with the command held,
//!                                       split where a push starts or ends
//! ```
//!
//! A [`Scenario`] holds what a run varies: duration, target and its changes,
//! horizontal force pulses, a piecewise-constant ground, an attitude lag and
//! sensor noise. The plant is the 3-D SLIP ([`SlipPlant`]); planar runs are
//! its special case with no lateral motion. [`run_rigid`] runs the same
//! loop against the rigid-body model ([`crate::rigid`]);
//! [`prediction_errors`] measures how far either plant strays from the
//! S2S model the gains were designed on. A run that fails physically (the
//! mass reaches the ground, a foot strikes a step's riser, a phase lasts
//! over 10 s) ends there and is reported as a fall, with the reason.

pub mod noise;
pub mod slip;
pub mod spec;

pub use slip::SlipPlant;

use crate::controller::{self, Command, Controller, Gains, Measurement, Phase, Target};
use crate::params::Params;
use noise::Gaussian;
use serde::Serialize;

/// The ground: height 0 for `x` below the first step, rising by each step's
/// `rise` from its `x` on (a piecewise-constant `z_g(x)`).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Ground {
    /// Steps sorted by position.
    steps: Vec<GroundStep>,
}

/// One step of the ground.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct GroundStep {
    /// Where the step is (m).
    pub x: f64,
    /// How much the ground rises there (m); negative for a step down.
    pub rise: f64,
}

/// The stretch of ground around a point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Segment {
    /// Its height (m).
    pub level: f64,
    /// The edge behind (m), `None` if it extends to −∞.
    pub x_lo: Option<f64>,
    /// The edge ahead (m), `None` if it extends to +∞.
    pub x_hi: Option<f64>,
}

impl Ground {
    /// Flat ground at height 0.
    pub fn flat() -> Ground {
        Ground::default()
    }

    /// Ground with `steps` (in any order); each position finite and
    /// different, each rise finite.
    pub fn new(mut steps: Vec<GroundStep>) -> Result<Ground, ScenarioError> {
        for s in &steps {
            if !s.x.is_finite() || !s.rise.is_finite() {
                return Err(ScenarioError::Invalid {
                    what: "--step",
                    why: format!(
                        "position {:?} m and rise {:?} m must be finite",
                        s.x, s.rise
                    ),
                });
            }
        }
        steps.sort_by(|a, b| a.x.total_cmp(&b.x));
        if let Some(w) = steps.windows(2).find(|w| w[0].x == w[1].x) {
            return Err(ScenarioError::Invalid {
                what: "--step",
                why: format!(
                    "two steps at x = {:?} m; give one with the total rise",
                    w[0].x
                ),
            });
        }
        Ok(Ground { steps })
    }

    /// The steps, sorted by position.
    pub fn steps(&self) -> &[GroundStep] {
        &self.steps
    }

    /// The height at `x` (m); an edge belongs to the segment ahead of it.
    pub fn level(&self, x: f64) -> f64 {
        self.segment(x).level
    }

    /// The segment holding `x`.
    pub fn segment(&self, x: f64) -> Segment {
        let i = self.steps.partition_point(|s| s.x <= x);
        let level = self.steps[..i].iter().map(|s| s.rise).sum();
        Segment {
            level,
            x_lo: i.checked_sub(1).map(|j| self.steps[j].x),
            x_hi: self.steps.get(i).map(|s| s.x),
        }
    }
}

/// The stretch of ground a flying foot is over: height `level` on
/// `[x_lo, x_hi)` (m), with ±1e300 for an end that does not come, so that
/// the edges can be guards of the integrator.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Stretch {
    pub level: f64,
    pub x_lo: f64,
    pub x_hi: f64,
}

impl Stretch {
    /// Checks the foot at `foot_x`, height `foot_z` (m) moving at time `t`
    /// (s) from this stretch onto `new`: onto higher ground with the foot
    /// below its top, the foot strikes the step's riser.
    pub(crate) fn cross(
        self,
        new: Stretch,
        foot_x: f64,
        foot_z: f64,
        t: f64,
    ) -> Result<(), SimError> {
        if new.level > self.level && foot_z < new.level {
            let edge = if foot_x >= self.x_hi {
                self.x_hi
            } else {
                self.x_lo
            };
            return Err(SimError::RiserStrike {
                t,
                x: edge,
                depth: new.level - foot_z,
            });
        }
        Ok(())
    }
}

impl Ground {
    /// The stretch holding `x`, with finite sentinel edges.
    pub(crate) fn stretch(&self, x: f64) -> Stretch {
        /// A sentinel edge position for a segment that does not end (m).
        const FAR: f64 = 1e300;
        let seg = self.segment(x);
        Stretch {
            level: seg.level,
            x_lo: seg.x_lo.unwrap_or(-FAR),
            x_hi: seg.x_hi.unwrap_or(FAR),
        }
    }
}

/// Most plant events in one call of [`Plant::advance`] (one tick or less)
/// before the hop counts as collapsed.
const MAX_EVENTS_PER_ADVANCE: usize = 64;

/// The checks a plant makes before each integration in
/// [`Plant::advance`]: a phase over 10 s (MODEL.md §3, as in the map) and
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

/// A horizontal force pulse on the mass.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Push {
    /// The force `(F_x, F_y)` (N).
    pub force: [f64; 2],
    /// When it starts (s).
    pub start: f64,
    /// How long it lasts (s).
    pub duration: f64,
}

/// A change of the target velocity.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Retarget {
    /// From when (s).
    pub t: f64,
    /// New forward velocity (m/s).
    pub v_x: f64,
    /// New lateral velocity (m/s).
    pub v_y: f64,
}

/// Seeded Gaussian noise on the measured position and velocity.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct Noise {
    /// Standard deviation of each position component (m).
    pub position: f64,
    /// Standard deviation of each velocity component (m/s).
    pub velocity: f64,
    /// Seed of the generator.
    pub seed: u64,
}

/// Everything one run varies.
#[derive(Clone, Debug, PartialEq)]
pub struct Scenario {
    /// Length of the run (s).
    pub duration: f64,
    /// The target at the start.
    pub target: Target,
    /// Apex height the run starts at (m, world).
    pub start_height: f64,
    /// Horizontal velocity the run starts with (m/s).
    pub start_velocity: [f64; 2],
    /// Target changes, in any order (of two at the same time, the one
    /// listed last holds).
    pub retargets: Vec<Retarget>,
    /// Force pulses.
    pub pushes: Vec<Push>,
    /// The ground.
    pub ground: Ground,
    /// Attitude (leg-angle) lag time constant (s); 0 for none.
    pub lag: f64,
    /// Sensor noise.
    pub noise: Noise,
    /// Whether the per-tick trajectory is kept.
    pub record: bool,
}

impl Scenario {
    /// A run of `duration` (s) towards `target`, started at the target's
    /// apex and velocity, on flat ground, without disturbances.
    pub fn new(duration: f64, target: Target) -> Scenario {
        Scenario {
            duration,
            target,
            start_height: target.h_d,
            start_velocity: [target.v_x, target.v_y],
            retargets: Vec::new(),
            pushes: Vec::new(),
            ground: Ground::flat(),
            lag: 0.0,
            noise: Noise::default(),
            record: false,
        }
    }

    /// Checks the values (the ground is checked when built).
    pub fn validate(&self) -> Result<(), ScenarioError> {
        let bad = |what: &'static str, why: String| Err(ScenarioError::Invalid { what, why });
        if !(self.duration.is_finite() && self.duration > 0.0 && self.duration <= 1e5) {
            return bad(
                "--duration",
                format!("{:?} s must be in (0, 1e5]", self.duration),
            );
        }
        let t = self.target;
        if !(t.h_d.is_finite() && t.v_x.is_finite() && t.v_y.is_finite()) {
            return bad("target", format!("{t:?} must be finite"));
        }
        if !(self.start_height.is_finite() && self.start_velocity.iter().all(|v| v.is_finite())) {
            return bad("start", "the start state must be finite".into());
        }
        for p in &self.pushes {
            if !(p.force.iter().all(|f| f.is_finite())
                && p.start.is_finite()
                && p.start >= 0.0
                && p.duration.is_finite()
                && p.duration > 0.0)
            {
                return bad(
                    "--push",
                    format!(
                        "force {:?} N, start {:?} s, duration {:?} s: force finite, start ≥ 0, \
                         duration > 0",
                        p.force, p.start, p.duration
                    ),
                );
            }
        }
        for r in &self.retargets {
            if !(r.t.is_finite() && r.t >= 0.0 && r.v_x.is_finite() && r.v_y.is_finite()) {
                return bad(
                    "--retarget",
                    format!("{r:?}: time ≥ 0 and velocities finite"),
                );
            }
        }
        if !(self.lag.is_finite() && self.lag >= 0.0) {
            return bad("--lag", format!("{:?} s must be ≥ 0", self.lag));
        }
        let n = self.noise;
        if !(n.position.is_finite()
            && n.position >= 0.0
            && n.velocity.is_finite()
            && n.velocity >= 0.0)
        {
            return bad(
                "--noise",
                format!("{:?} m, {:?} m/s must be ≥ 0", n.position, n.velocity),
            );
        }
        Ok(())
    }

    /// The target at time `t` (s): the last change at or before `t`.
    pub fn target_at(&self, t: f64) -> Target {
        let mut target = self.target;
        let mut latest = f64::NEG_INFINITY;
        for r in &self.retargets {
            if r.t <= t && r.t >= latest {
                latest = r.t;
                target.v_x = r.v_x;
                target.v_y = r.v_y;
            }
        }
        target
    }

    /// The total push force over `(ta, tb)` (constant there when no push
    /// starts or ends inside).
    fn force(&self, ta: f64, tb: f64) -> [f64; 2] {
        let mid = 0.5 * (ta + tb);
        let mut f = [0.0; 2];
        for p in &self.pushes {
            if p.start <= mid && mid < p.start + p.duration {
                f[0] += p.force[0];
                f[1] += p.force[1];
            }
        }
        f
    }
}

/// A scenario value that cannot be run.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ScenarioError {
    /// An option's value breaks its rule.
    #[error("{what}: {why}")]
    Invalid {
        /// The option.
        what: &'static str,
        /// What is wrong.
        why: String,
    },
    /// The controller's constants are invalid.
    #[error(transparent)]
    Controller(#[from] controller::ConfigError),
}

/// Why a run ended early: the robot fell.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
pub enum SimError {
    /// One phase lasted longer than 10 s.
    #[error("a phase lasted over 10 s (at t = {t:.3} s)")]
    PhaseTimeout {
        /// When (s).
        t: f64,
    },
    /// The mass came down to the foot's height in stance.
    #[error("the mass reached the ground at t = {t:.3} s, x = {x:.3} m")]
    MassOnGround {
        /// When (s).
        t: f64,
        /// Where (m).
        x: f64,
    },
    /// The apex came below the touchdown height: the rest-length foot is in
    /// the ground.
    #[error("the apex at t = {t:.3} s (z = {z:.3} m) is below the touchdown height: the foot is {depth:.3} m in the ground")]
    ApexBelowTouchdown {
        /// When (s).
        t: f64,
        /// Apex height (m).
        z: f64,
        /// How deep the rest-length foot is (m).
        depth: f64,
    },
    /// The foot passed over a step's edge below its top.
    #[error("the foot struck the riser of the step at x = {x:.3} m, {depth:.3} m below its top, at t = {t:.3} s")]
    RiserStrike {
        /// When (s).
        t: f64,
        /// Where (m).
        x: f64,
        /// How far below the top (m).
        depth: f64,
    },
    /// Touchdown and liftoff alternate without the hop moving on (the leg
    /// folded under the mass).
    #[error("the hop collapsed at t = {t:.3} s: the leg touches down and lifts off again at once")]
    Collapsed {
        /// When (s).
        t: f64,
    },
    /// The integrator failed.
    #[error("integration failed at t = {t:.3} s: {source}")]
    Integrate {
        /// When (s).
        t: f64,
        /// Why.
        source: crate::integrate::IntegrateError,
    },
}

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

/// One tick of the trajectory.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sample {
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
    pub samples: Vec<Sample>,
}

/// Most ticks one run may take.
pub const MAX_TICKS: f64 = 1e8;
/// Most ticks one run may take when it keeps its trajectory (about 250 B a
/// tick).
pub const MAX_RECORDED_TICKS: f64 = 2e6;

/// Runs `scenario` with the controller `config` reading `gains` against
/// the SLIP of `params`.
pub fn run(
    params: &Params,
    config: controller::Config,
    gains: Gains<'_>,
    scenario: &Scenario,
) -> Result<SimResult, ScenarioError> {
    check_run(params, &config, scenario)?;
    let plant = SlipPlant::new(
        params,
        scenario.start_height,
        scenario.start_velocity,
        scenario.lag,
        scenario.ground.clone(),
    );
    let z_g = scenario.ground.level(0.0);
    let ctl = Controller::new(config, gains, z_g)?;
    Ok(run_with(plant, ctl, scenario))
}

/// Runs `scenario` with the controller `config` reading `gains` (designed
/// on the SLIP of `params`) against the rigid-body model `rigid`
/// ([`RigidPlant`](crate::rigid::RigidPlant)), started at the apex with
/// the leg at `θn`. The attitude loop is the rigid plant's lag: a scenario
/// with `lag` > 0 is refused.
pub fn run_rigid(
    params: &Params,
    rigid: &crate::rigid::RigidParams,
    config: controller::Config,
    gains: Gains<'_>,
    scenario: &Scenario,
) -> Result<SimResult, ScenarioError> {
    use crate::rigid::{Drive, RigidPlant, RigidStart};
    check_run(params, &config, scenario)?;
    rigid.validate().map_err(|e| ScenarioError::Invalid {
        what: "--plant rigid",
        why: e.to_string(),
    })?;
    if scenario.lag != 0.0 {
        return Err(ScenarioError::Invalid {
            what: "--lag",
            why: "the rigid plant's attitude loop is its lag; --lag is for the SLIP plant".into(),
        });
    }
    let v = scenario.start_velocity;
    let start = RigidStart::new(
        [0.0, 0.0, scenario.start_height],
        [v[0], v[1], 0.0],
        [params.theta_n, 0.0],
    );
    let plant = RigidPlant::new(rigid, &start, Drive::Attitude, scenario.ground.clone());
    let z_g = scenario.ground.level(0.0);
    let ctl = Controller::new(config, gains, z_g)?;
    Ok(run_with(plant, ctl, scenario))
}

/// The checks of a run common to every plant.
fn check_run(
    params: &Params,
    config: &controller::Config,
    scenario: &Scenario,
) -> Result<(), ScenarioError> {
    scenario.validate()?;
    if !config.lateral
        && (scenario.target.v_y != 0.0
            || scenario.start_velocity[1] != 0.0
            || scenario.pushes.iter().any(|p| p.force[1] != 0.0)
            || scenario.retargets.iter().any(|r| r.v_y != 0.0))
    {
        return Err(ScenarioError::Invalid {
            what: "--dim",
            why: "a planar run has no lateral target, velocity or push; use --dim 3".into(),
        });
    }
    let ticks = scenario.duration * config.rate_hz;
    let limit = if scenario.record {
        MAX_RECORDED_TICKS
    } else {
        MAX_TICKS
    };
    if ticks.is_nan() || ticks > limit {
        return Err(ScenarioError::Invalid {
            what: "--duration",
            why: format!(
                "{:?} s at {:?} Hz is {ticks:.3e} ticks, more than {limit:.0e}{}; shorten the run or \
                 lower the rate",
                scenario.duration,
                config.rate_hz,
                if scenario.record {
                    " when the trajectory is kept (--out, --plot)"
                } else {
                    ""
                }
            ),
        });
    }
    // The foot must clear the ground at the start (MODEL.md §3).
    let n = controller::foot_direction([params.theta_n, 0.0]);
    let under = scenario.ground.level(params.l0 * n[0]);
    let z_td = under + params.l0 * -n[2];
    if scenario.start_height.is_nan() || scenario.start_height <= z_td {
        return Err(ScenarioError::Invalid {
            what: "--height",
            why: format!(
                "the start apex {:?} m is not above the touchdown height {z_td:?} m (ground {under:?} m \
                 + l0 cos θn)",
                scenario.start_height
            ),
        });
    }
    Ok(())
}

/// A continuous plant the controller can be run against: the SLIP
/// ([`SlipPlant`]), or another model of the robot.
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

/// Runs `scenario` with the controller `ctl` against `plant` (which must
/// start at the scenario's start state at `t = 0`): the tick loop behind
/// [`run`], for other plants.
pub fn run_plant<P: Plant>(
    plant: P,
    ctl: Controller<'_>,
    scenario: &Scenario,
) -> Result<SimResult, ScenarioError> {
    scenario.validate()?;
    Ok(run_with(plant, ctl, scenario))
}

/// The tick loop.
fn run_with<P: Plant>(mut plant: P, mut ctl: Controller<'_>, scenario: &Scenario) -> SimResult {
    let dt = ctl.config().dt();
    let n_ticks = (scenario.duration / dt - 1e-9).ceil().max(1.0) as usize;
    let mut rng = Gaussian::new(scenario.noise.seed);
    let noise = scenario.noise;
    let start = plant.snapshot();
    let mut out = SimResult {
        fell: false,
        failure: None,
        t_end: 0.0,
        apexes: Vec::new(),
        decisions: Vec::new(),
        max_compression: 0.0,
        thrust_range: [f64::INFINITY, f64::NEG_INFINITY],
        impulse: 0.0,
        distance: [0.0; 2],
        flags: FlagCounts::default(),
        touchdowns: 0,
        footholds: Vec::new(),
        samples: Vec::new(),
    };
    // Push edges, where the plant's force changes.
    let mut edges: Vec<f64> = scenario
        .pushes
        .iter()
        .flat_map(|p| [p.start, p.start + p.duration])
        .collect();
    edges.sort_by(f64::total_cmp);
    let mut events = Vec::new();
    let mut last_decision = f64::NAN;
    for k in 0..n_ticks {
        let t = k as f64 * dt;
        let t_next = ((k + 1) as f64 * dt).min(scenario.duration);
        let snap = plant.snapshot();
        let target = scenario.target_at(t);
        let mut measurement = Measurement {
            position: snap.position,
            velocity: snap.velocity,
            contact: snap.phase == Phase::Stance,
            target,
        };
        if noise.position > 0.0 || noise.velocity > 0.0 {
            for x in &mut measurement.position {
                *x += noise.position * rng.normal();
            }
            for v in &mut measurement.velocity {
                *v += noise.velocity * rng.normal();
            }
        }
        let cmd = ctl.tick(&measurement);
        out.thrust_range[0] = out.thrust_range[0].min(cmd.thrust);
        out.thrust_range[1] = out.thrust_range[1].max(cmd.thrust);
        out.flags.invalid_measurement += cmd.flags.invalid_measurement as usize;
        if let Some(a) = ctl.apex() {
            if a.t != last_decision {
                last_decision = a.t;
                out.decisions.push(decision(a));
                out.flags.table_clamped += a.flags.table_clamped as usize;
                out.flags.table_failed += a.flags.table_failed as usize;
                out.flags.saturated += a.flags.saturated as usize;
            }
        }
        if scenario.record {
            out.samples.push(Sample {
                plant: snap,
                command: cmd,
                push: scenario.force(t, t_next),
                target,
            });
        }
        // The period, split where a push starts or ends.
        let mut ta = t;
        let inner = edges.iter().copied().filter(|&e| e > t && e < t_next);
        let mut result = plant.start_tick(&cmd, &mut events);
        for tb in inner.chain([t_next]) {
            if result.is_err() {
                break;
            }
            result = plant.advance(tb, &cmd, scenario.force(ta, tb), &mut events);
            ta = tb;
        }
        for e in events.drain(..) {
            match e {
                PlantEvent::Apex {
                    t,
                    position,
                    velocity,
                } => out.apexes.push(ApexRecord {
                    t,
                    x: position[0],
                    y: position[1],
                    z: position[2],
                    vx: velocity[0],
                    vy: velocity[1],
                }),
                PlantEvent::Compression { compression } => {
                    out.max_compression = out.max_compression.max(compression)
                }
                PlantEvent::Touchdown { foot, .. } => {
                    out.touchdowns += 1;
                    out.footholds.push(foot);
                }
                PlantEvent::Liftoff { .. } => {}
            }
        }
        if let Err(e) = result {
            out.fell = true;
            out.failure = Some(e);
            break;
        }
    }
    let end = plant.snapshot();
    out.t_end = end.t;
    out.impulse = end.impulse - start.impulse;
    out.distance = [
        end.position[0] - start.position[0],
        end.position[1] - start.position[1],
    ];
    if scenario.record && !out.fell {
        // The final state, with the last command held.
        let command = *ctl.last_command();
        out.samples.push(Sample {
            plant: end,
            command,
            push: [0.0; 2],
            target: scenario.target_at(end.t),
        });
    }
    out
}

/// The S2S prediction error of one step (paper eq. 18), per plane.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct PredictionError {
    /// Time of the decision's apex (s).
    pub t: f64,
    /// `δ_k = xd_{k+1} − (A e_k + B (u_k − u*) + v_d)`, `e_k = xd_k − v_d`,
    /// per plane `(x, y)` (m/s); `null` where the look-up failed.
    pub delta: [Option<f64>; 2],
}

/// The S2S prediction errors of a run and their bound.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PredictionErrors {
    /// One per pair of consecutive apex decisions.
    pub steps: Vec<PredictionError>,
    /// `max_k |δ_k|` over both planes (m/s), 0 without steps.
    pub max_abs: f64,
}

/// The S2S prediction error of each step of `result`: the decisions carry
/// the measured apex velocity `xd_k`, the target `v_d`, the command `u_k`
/// and the table's `A`, `B`, `u*`; the next decision's measured velocity
/// is `xd_{k+1}`. Steps whose target changed in between are left out (the
/// prediction is about one orbit).
pub fn prediction_errors(result: &SimResult) -> PredictionErrors {
    let mut steps = Vec::new();
    let mut max_abs: f64 = 0.0;
    for w in result.decisions.windows(2) {
        let (k, next) = (&w[0], &w[1]);
        if k.target != next.target {
            continue;
        }
        let delta: [Option<f64>; 2] = core::array::from_fn(|i| {
            let (a, b, u_star) = (k.a[i]?, k.b[i]?, k.u_star[i]?);
            let v_d = k.target[i];
            let predicted = a * (k.velocity[i] - v_d) + b * (k.u[i] - u_star) + v_d;
            Some(next.velocity[i] - predicted)
        });
        for d in delta.iter().flatten() {
            max_abs = max_abs.max(d.abs());
        }
        steps.push(PredictionError { t: k.t, delta });
    }
    PredictionErrors { steps, max_abs }
}

fn decision(a: &controller::ApexDecision) -> Decision {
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
