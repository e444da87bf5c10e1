//! The rigid model as a [`Plant`](crate::sim::Plant): the structure of the
//! SLIP plant ([`SlipPlant`](crate::sim::SlipPlant)) — one Integrator system per
//! phase, events on the dense output, the ground under the foot — with the
//! attitude loop updating the rotor thrusts at its own rate.
//!
//! Events: the apex (the robot's CoM `ż` falls through 0, ascent),
//! touchdown (the foot reaches the ground level under it, both flight
//! phases: a foot that swings back into the ground after liftoff lands
//! again; in ascent 1 nm below the level, so that the liftoff state itself
//! does not re-touch), the foot passing over a step's edge, liftoff (`λ_z`
//! falls through 0), peak compression and the body's CoM reaching the
//! foot's height. A foot that reaches the level moving up or along it (a
//! graze) gets no impulse; one moving into the ground always gets the
//! unilateral plastic impulse of [`RigidModel::impact`]: it sticks (stance
//! begins), or, where stopping it would take a pull from the ground, its
//! sliding is stopped and it rebounds, still in flight; it lands again
//! moments later (the touchdown guard then fires [`REBOUND_ALLOWANCE`]
//! below the rebound's depth, so that it starts positive and the landing
//! is a crossing from above). A foot that passes over an edge below the
//! higher level strikes the step's riser: the run ends there as a fall.
//!
//! **Stance attitude** ([`StanceAttitude`]): with `Free` (the default) the
//! contact sensor switches the rotors at the touchdown itself to the
//! commanded total thrust with no torque, and the attitude loop's integral
//! stops; the loop takes over again at its first period after liftoff.
//! With `Track` the loop runs through stance as in flight.

use super::attitude::{AttitudeLoop, RotorCommand};
use super::model::{self, ix, Contact, Inputs, Kinematics, RigidModel, RigidState, N, N_ERROR};
use super::{RigidParams, StanceAttitude};
use crate::controller::{Command, Phase};
use crate::integrate::{
    Direction, EventSpec, Integrator, Observer, Options, Span, Stop, System, MAX_EVENTS,
};
use crate::sim::{Ground, PlantEvent, SimError, Snapshot, Stretch};
use nalgebra::{UnitQuaternion, Vector3};

/// How far below the level the foot may go in ascent before it counts as
/// touching down (m): above the stance drift, so that the liftoff state does
/// not re-touch.
const ASCENT_ALLOWANCE: f64 = 1e-9;

/// How far below the foot's height at a rebound (itself at most a few
/// 1e-12 m below the guard's zero: the event tolerance 1e-12 s times the
/// foot's speed) the foot may go before it counts as touching down again
/// (m). The guard then starts positive, so the landing that follows the
/// rebound is a crossing from above, however soon it comes.
const REBOUND_ALLOWANCE: f64 = 1e-10;

/// What moves the rotors.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Drive {
    /// The attitude loop realises the controller's command.
    Attitude,
    /// Rotors off: no thrust, no torque (for the physics checks and the
    /// comparison with the SLIP's map).
    Passive,
}

/// A start state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RigidStart {
    /// The robot's CoM (m, world).
    pub com: [f64; 3],
    /// The CoM's velocity (m/s).
    pub velocity: [f64; 3],
    /// Attitude `R_WB`.
    pub attitude: UnitQuaternion<f64>,
    /// Body rate (rad/s, body axes).
    pub rate: [f64; 3],
    /// Leg joint `s` (m); `None`: the rest length.
    pub joint: Option<f64>,
    /// Leg joint rate `ṡ` (m/s).
    pub joint_rate: f64,
}

impl RigidStart {
    /// At rest on the leg at `(θx, θy)` (rad), yaw 0, the CoM at `com`
    /// moving with `velocity`.
    pub fn new(com: [f64; 3], velocity: [f64; 3], leg: [f64; 2]) -> RigidStart {
        let (roll, pitch) = crate::controller::attitude(leg);
        RigidStart {
            com,
            velocity,
            attitude: model::attitude_from_px4(roll, pitch, 0.0),
            rate: [0.0; 3],
            joint: None,
            joint_rate: 0.0,
        }
    }
}

impl RigidStart {
    /// The plant state of this start (the body's CoM placed so that the
    /// robot's CoM is at `com`, its velocity so that the CoM's is
    /// `velocity`), with no thrust impulse yet.
    pub(crate) fn state(&self, model: &RigidModel) -> RigidState {
        let params = &model.params;
        let m = params.mass();
        let s = self.joint.unwrap_or(model.rest_length());
        let q = self.attitude;
        let u = q * Vector3::z();
        let w = Vector3::from(self.rate);
        let com = Vector3::from(self.com);
        let body = com + u * (params.foot_mass / m * s);
        // v_f − v_b = −ṡ u + s R (e3 × ω).
        let rel = -u * self.joint_rate + (q * Vector3::new(-w.y, w.x, 0.0)) * s;
        let v = Vector3::from(self.velocity) - rel * (params.foot_mass / m);
        let mut y = RigidState::zeros();
        for i in 0..3 {
            y[ix::P + i] = body[i];
            y[ix::V + i] = v[i];
            y[ix::W + i] = w[i];
        }
        model::set_attitude(&mut y, &q);
        y[ix::S] = s;
        y[ix::SD] = self.joint_rate;
        y
    }
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum Mode {
    Ascent(Stretch),
    Descent(Stretch),
    Stance { pin: Vector3<f64> },
}

/// The rigid-body PogoX plant.
#[derive(Clone, Debug)]
pub struct RigidPlant {
    model: RigidModel,
    drive: Drive,
    ground: Ground,
    y: RigidState,
    t: f64,
    mode: Mode,
    phase_start: f64,
    solver: Integrator,
    attitude: AttitudeLoop,
    rotors: RotorCommand,
    /// Attitude-loop periods done.
    loop_ticks: u64,
    /// The impacts so far (one per touchdown of a foot moving into the
    /// ground: sticks and rebounds).
    impacts: Vec<Impact>,
    /// Rebounds so far.
    rebounds: usize,
    /// The foot's height at its last rebound (m), until it sticks.
    rebound_at: Option<f64>,
}

/// One touchdown's plastic impact.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Impact {
    /// When (s).
    pub t: f64,
    /// Energy before and after (J).
    pub energy: [f64; 2],
    /// Foot speed after (m/s): 0 to rounding for a stick.
    pub foot_speed: f64,
    /// Foot velocity before (m/s, world).
    pub foot_velocity_before: [f64; 3],
    /// Foot velocity after (m/s, world): 0 for a stick, `(0, 0, v⁺_z > 0)`
    /// for a rebound.
    pub foot_velocity: [f64; 3],
    /// The impulse on the foot (N·s, world); `Λ_z = 0` for a rebound.
    pub impulse: [f64; 3],
    /// Whether the foot stuck or rebounded.
    pub contact: Contact,
}

impl RigidPlant {
    /// The plant of `params` (validated with [`RigidParams::validate`] by
    /// the caller) at `start`, at `t = 0`, in descent over `ground`.
    pub fn new(
        params: &RigidParams,
        start: &RigidStart,
        drive: Drive,
        ground: Ground,
    ) -> RigidPlant {
        let model = RigidModel::new(*params);
        let y = start.state(&model);
        let q = start.attitude;
        let mut opts = Options {
            method: params.method,
            ..Options::new(params.rtol, params.atol)
        };
        opts.error_components = N_ERROR;
        let mut plant = RigidPlant {
            model,
            drive,
            ground,
            y,
            t: 0.0,
            mode: Mode::Stance {
                pin: Vector3::zeros(),
            },
            phase_start: 0.0,
            solver: Integrator::new(opts),
            attitude: AttitudeLoop::new(params, q),
            rotors: RotorCommand::default(),
            loop_ticks: 0,
            impacts: Vec::new(),
            rebounds: 0,
            rebound_at: None,
        };
        plant.mode = Mode::Descent(plant.stretch_under_foot());
        plant
    }

    /// The model.
    pub fn model(&self) -> &RigidModel {
        &self.model
    }

    /// The state `[p_b, q, s, v_b, ω, ṡ, ∫F_t dt]` (see [`model::ix`]).
    pub fn state(&self) -> &RigidState {
        &self.y
    }

    /// Time (s).
    pub fn time(&self) -> f64 {
        self.t
    }

    /// The kinematics now.
    pub fn kinematics(&self) -> Kinematics {
        self.model.kinematics(&self.y)
    }

    /// The foot's pin in stance (m), `None` in flight.
    pub fn pin(&self) -> Option<Vector3<f64>> {
        match self.mode {
            Mode::Stance { pin } => Some(pin),
            _ => None,
        }
    }

    /// The impacts so far.
    pub fn impacts(&self) -> &[Impact] {
        &self.impacts
    }

    /// The rotor thrusts in use (N).
    pub fn rotors(&self) -> &RotorCommand {
        &self.rotors
    }

    /// Delays the attitude setpoint by a first-order lag `lag` (s, 0 for
    /// none): see [`AttitudeLoop::set_lag`].
    pub fn set_lag(&mut self, lag: f64) {
        self.attitude.set_lag(lag);
    }

    /// The attitude loop.
    pub fn attitude_loop(&self) -> &AttitudeLoop {
        &self.attitude
    }

    /// Whether the rotors hold zero torque now: in stance with
    /// [`StanceAttitude::Free`].
    fn free_stance(&self) -> bool {
        matches!(self.mode, Mode::Stance { .. })
            && self.model.params.stance_attitude == StanceAttitude::Free
    }

    fn stretch_under_foot(&self) -> Stretch {
        self.ground.stretch(self.kinematics().foot.x)
    }

    fn inputs(&self, force: [f64; 2]) -> Inputs {
        let (thrust, torque) = match self.drive {
            Drive::Attitude => self.rotors.wrench(&self.model.params.airframe),
            Drive::Passive => (0.0, [0.0; 3]),
        };
        Inputs {
            thrust,
            torque,
            force: [force[0], force[1], 0.0],
        }
    }

    /// The ground force on the foot now (N), zero in flight.
    fn ground_force(&self) -> Vector3<f64> {
        match self.mode {
            Mode::Stance { pin } => {
                let k = self.kinematics();
                self.model
                    .stance_accel(&k, &self.inputs([0.0; 2]), &pin)
                    .map_or(Vector3::zeros(), |(_, l)| l)
            }
            _ => Vector3::zeros(),
        }
    }

    fn touch_down(&mut self, level: f64, events: &mut Vec<PlantEvent>) -> Result<(), SimError> {
        let k = self.kinematics();
        let v_before = k.foot_velocity();
        if v_before.z >= 0.0 {
            // A graze: the foot reaches the level moving up or along it.
            // No impulse; it skims on, at most nanometres below the level.
            return Ok(());
        }
        let before = self.model.energy(&self.y);
        let out = self
            .model
            .impact(&k)
            .ok_or(SimError::Collapsed { t: self.t })?;
        RigidModel::set_velocities(&mut self.y, &out.nu);
        let after = self.model.energy(&self.y);
        let v_after = self.kinematics().foot_velocity();
        let impulse = out.impulse;
        self.impacts.push(Impact {
            t: self.t,
            energy: [before, after],
            foot_speed: v_after.norm(),
            foot_velocity_before: v_before.into(),
            foot_velocity: v_after.into(),
            impulse: [impulse.x, impulse.y, impulse.z],
            contact: out.contact,
        });
        if out.contact == Contact::Rebound {
            // Still in flight: the foot leaves the level upwards and lands
            // again moments later.
            self.rebounds += 1;
            self.rebound_at = Some(k.foot.z);
            return Ok(());
        }
        self.rebound_at = None;
        let pin = Vector3::new(k.foot.x, k.foot.y, level);
        self.mode = Mode::Stance { pin };
        if self.drive == Drive::Attitude && self.free_stance() {
            // The contact sensor: no torque from the touchdown on.
            self.rotors = self.attitude.thrust_only();
        }
        self.phase_start = self.t;
        events.push(PlantEvent::Touchdown {
            t: self.t,
            foot: [pin.x, pin.y, pin.z],
            leg: model::leg_angles(&model::attitude(&self.y)),
        });
        Ok(())
    }

    fn lift_off(&mut self, events: &mut Vec<PlantEvent>) {
        events.push(PlantEvent::Liftoff {
            t: self.t,
            compression: self.model.rest_length() - self.y[ix::S],
        });
        self.phase_start = self.t;
        self.mode = Mode::Ascent(self.stretch_under_foot());
        let (_, v) = self.model.com(&self.y);
        if v.z <= 0.0 {
            self.apex(events);
        }
    }

    fn apex(&mut self, events: &mut Vec<PlantEvent>) {
        let (c, v) = self.model.com(&self.y);
        events.push(PlantEvent::Apex {
            t: self.t,
            position: [c.x, c.y, c.z],
            velocity: [v.x, v.y],
        });
        let stretch = match self.mode {
            Mode::Ascent(s) | Mode::Descent(s) => s,
            Mode::Stance { .. } => self.stretch_under_foot(),
        };
        self.mode = Mode::Descent(stretch);
        self.phase_start = self.t;
    }

    /// After the foot moved over an edge: the stretch now under it.
    fn restretch(&mut self) -> Result<(), SimError> {
        let (old, ascent) = match self.mode {
            Mode::Ascent(s) => (s, true),
            Mode::Descent(s) => (s, false),
            Mode::Stance { .. } => return Ok(()),
        };
        let new = self.stretch_under_foot();
        if new == old {
            return Ok(());
        }
        let foot = self.kinematics().foot;
        old.cross(new, foot.x, foot.z, self.t)?;
        // A rebound's allowance is relative to the level it happened on.
        self.rebound_at = None;
        self.mode = if ascent {
            Mode::Ascent(new)
        } else {
            Mode::Descent(new)
        };
        Ok(())
    }

    /// Takes the state an integration reached and renormalises the
    /// quaternion.
    fn take(&mut self, out: &crate::integrate::Outcome<N>, t_end: f64) {
        self.y = out.y;
        let q = model::attitude(&self.y);
        model::set_attitude(&mut self.y, &q);
        self.t = match out.stop {
            Stop::End => t_end,
            Stop::Event(_) => out.t,
        };
    }
}

/// Flight: free floating base and leg, the inputs held.
struct FlightSys<'a> {
    model: &'a RigidModel,
    input: Inputs,
    stretch: Stretch,
    ascent: bool,
    /// How far below the level the touchdown guard fires (m).
    allowance: f64,
    events: [EventSpec; 5],
}

impl<'a> FlightSys<'a> {
    fn new(
        model: &'a RigidModel,
        y: &RigidState,
        input: Inputs,
        stretch: Stretch,
        ascent: bool,
        allowance: f64,
    ) -> FlightSys<'a> {
        // A bound on the foot's vertical acceleration (the touchdown
        // guard's curvature) from the state at the start: gravity, thrust
        // and push on the body, the spring-damper on the foot mass, the
        // centripetal and Coriolis terms — doubled for the change over one
        // attitude period.
        let p = &model.params;
        let k = model.kinematics(y);
        let f_ext = input.force[0].hypot(input.force[1]);
        let spring = (p.k * (k.s - model.rest_length()).abs() + p.d * k.sd.abs()) / p.foot_mass;
        let w2 = k.w.norm_squared();
        let kappa = 2.0
            * (p.g
                + (input.thrust.abs() + f_ext) / p.body_mass
                + spring
                + k.s * w2
                + 2.0 * k.sd.abs() * w2.sqrt());
        let falling = EventSpec::terminal(Direction::Falling);
        FlightSys {
            model,
            input,
            stretch,
            ascent,
            allowance,
            events: [falling, falling.sampled(kappa), falling, falling, falling],
        }
    }
}

impl System<N> for FlightSys<'_> {
    fn rhs(&self, _t: f64, y: &RigidState, dy: &mut RigidState) {
        let k = self.model.kinematics(y);
        match self.model.flight_accel(&k, &self.input) {
            Some(a) => *dy = self.model.derivative(y, &k, &a, self.input.thrust),
            None => dy.fill(f64::NAN),
        }
    }

    fn events(&self) -> &[EventSpec] {
        &self.events
    }

    fn guards(&self, _t: f64, y: &RigidState, g: &mut [f64; MAX_EVENTS]) {
        let k = self.model.kinematics(y);
        let p = &self.model.params;
        let s = &self.stretch;
        g[0] = if self.ascent {
            (p.body_mass * k.v.z + p.foot_mass * k.foot_velocity().z) / p.mass()
        } else {
            1.0
        };
        g[1] = k.foot.z - s.level + self.allowance;
        g[2] = k.foot.x - s.x_lo;
        g[3] = s.x_hi - k.foot.x;
        // The body itself reaching the ground (a leg folded past its
        // length, e.g. too soft a spring): a fall.
        g[4] = y[ix::P + 2] - s.level;
    }
}

/// Stance: the foot pinned, eq. 4.
struct StanceSys<'a> {
    model: &'a RigidModel,
    input: Inputs,
    pin: Vector3<f64>,
}

/// Liftoff (`λ_z` falls through 0), the body's CoM at the foot's height,
/// peak compression (`ṡ` rises through 0, recorded).
const STANCE_EVENTS: [EventSpec; 3] = [
    EventSpec::terminal(Direction::Falling),
    EventSpec::terminal(Direction::Falling),
    EventSpec::recorded(Direction::Rising),
];

impl StanceSys<'_> {
    fn normal_force(&self, y: &RigidState) -> f64 {
        let k = self.model.kinematics(y);
        self.model
            .stance_accel(&k, &self.input, &self.pin)
            .map_or(f64::NAN, |(_, l)| l.z)
    }
}

impl System<N> for StanceSys<'_> {
    fn rhs(&self, _t: f64, y: &RigidState, dy: &mut RigidState) {
        let k = self.model.kinematics(y);
        match self.model.stance_accel(&k, &self.input, &self.pin) {
            Some((a, _)) => *dy = self.model.derivative(y, &k, &a, self.input.thrust),
            None => dy.fill(f64::NAN),
        }
    }

    fn events(&self) -> &[EventSpec] {
        &STANCE_EVENTS
    }

    fn guards(&self, _t: f64, y: &RigidState, g: &mut [f64; MAX_EVENTS]) {
        g[0] = self.normal_force(y);
        g[1] = y[ix::P + 2] - self.pin.z;
        g[2] = y[ix::SD];
    }
}

/// Records the shortest leg of stance.
struct Peaks {
    min_s: f64,
}

impl Observer<N> for Peaks {
    fn event(&mut self, _index: usize, _t: f64, y: &RigidState) {
        self.min_s = self.min_s.min(y[ix::S]);
    }
}

impl crate::sim::Plant for RigidPlant {
    /// What the sensors would see (without noise): the robot's CoM.
    fn snapshot(&self) -> Snapshot {
        let (c, v) = self.model.com(&self.y);
        let k = self.kinematics();
        let q = model::attitude(&self.y);
        let (phase, compression) = match self.mode {
            Mode::Ascent(_) => (Phase::Ascent, 0.0),
            Mode::Descent(_) => (Phase::Descent, 0.0),
            Mode::Stance { .. } => (Phase::Stance, self.model.rest_length() - k.s),
        };
        let f = self.ground_force();
        Snapshot {
            t: self.t,
            position: [c.x, c.y, c.z],
            velocity: [v.x, v.y, v.z],
            phase,
            leg: model::leg_angles(&q),
            compression,
            ground_force: [f.x, f.y, f.z],
            impulse: self.y[ix::IMPULSE],
            ground: self.ground.level(c.x),
        }
    }

    /// A new command at the start of a tick.
    fn start_tick(&mut self, cmd: &Command, _events: &mut Vec<PlantEvent>) -> Result<(), SimError> {
        self.attitude.set_command(cmd, self.t);
        Ok(())
    }

    /// Advances to `t_end` (s) with the command held and the horizontal
    /// external force `force` (N) on the body, the attitude loop updating
    /// the rotors at its rate.
    fn advance(
        &mut self,
        t_end: f64,
        _cmd: &Command,
        force: [f64; 2],
        events: &mut Vec<PlantEvent>,
    ) -> Result<(), SimError> {
        let start_events = events.len();
        let start_rebounds = self.rebounds;
        let period = self.attitude.period();
        loop {
            // A rebound counts as an event: a foot that rebounds over and
            // over without landing ends the run like a hop that alternates
            // touchdown and liftoff.
            let new = events.len() - start_events + (self.rebounds - start_rebounds);
            crate::sim::check_progress(self.t, self.phase_start, new)?;
            if self.t >= t_end {
                return Ok(());
            }
            // The attitude loop's period boundaries (a boundary within 1e-9 s
            // counts as reached: tick and loop clocks differ by rounding).
            let mut next = (self.loop_ticks as f64) * period;
            if self.t >= next - 1e-9 {
                self.attitude.advance_setpoint();
                if self.drive == Drive::Attitude {
                    self.rotors = if self.free_stance() {
                        // Thrust only; the integral does not run.
                        self.attitude.thrust_only()
                    } else {
                        let w = Vector3::new(self.y[ix::W], self.y[ix::W + 1], self.y[ix::W + 2]);
                        self.attitude.update(&self.y, &w)
                    };
                }
                self.loop_ticks += 1;
                next = (self.loop_ticks as f64) * period;
            }
            let seg_end = if next < t_end - 1e-9 { next } else { t_end };
            let input = self.inputs(force);
            let span = Span {
                t_end: seg_end,
                breakpoints: &[],
                h_max: f64::INFINITY,
            };
            match self.mode {
                Mode::Ascent(s) | Mode::Descent(s) => {
                    let ascent = matches!(self.mode, Mode::Ascent(_));
                    let base = if ascent { ASCENT_ALLOWANCE } else { 0.0 };
                    // After a rebound, the guard's zero lies below the foot's
                    // height there, so the guard starts positive.
                    let allowance = match self.rebound_at {
                        Some(z) => (s.level - z).max(base) + REBOUND_ALLOWANCE,
                        None => base,
                    };
                    let sys = FlightSys::new(&self.model, &self.y, input, s, ascent, allowance);
                    let out = self
                        .solver
                        .solve(&sys, self.t, self.y, span, &mut ())
                        .map_err(|source| SimError::Integrate { t: self.t, source })?;
                    self.take(&out, seg_end);
                    match out.stop {
                        Stop::End => {}
                        Stop::Event(0) => self.apex(events),
                        Stop::Event(1) => self.touch_down(s.level, events)?,
                        Stop::Event(4) => {
                            return Err(SimError::MassOnGround {
                                t: self.t,
                                x: self.y[ix::P],
                            })
                        }
                        Stop::Event(_) => self.restretch()?,
                    }
                }
                Mode::Stance { pin } => {
                    let sys = StanceSys {
                        model: &self.model,
                        input,
                        pin,
                    };
                    if self.t == self.phase_start && sys.normal_force(&self.y) <= 0.0 {
                        // The ground only pushes: a foot pulled up as it
                        // lands leaves again at once.
                        self.lift_off(events);
                        continue;
                    }
                    let mut peaks = Peaks {
                        min_s: self.y[ix::S],
                    };
                    let out = self
                        .solver
                        .solve(&sys, self.t, self.y, span, &mut peaks)
                        .map_err(|source| SimError::Integrate { t: self.t, source })?;
                    let min_s = peaks.min_s.min(out.y[ix::S]);
                    self.take(&out, seg_end);
                    events.push(PlantEvent::Compression {
                        compression: self.model.rest_length() - min_s,
                    });
                    match out.stop {
                        Stop::End => {}
                        Stop::Event(0) => self.lift_off(events),
                        Stop::Event(_) => {
                            let (c, _) = self.model.com(&self.y);
                            return Err(SimError::MassOnGround { t: self.t, x: c.x });
                        }
                    }
                }
            }
        }
    }
}
