//! The SLIP as a plant for the sampled controller: the 3-D point mass of
//! docs/model.md §1, §3 and §9 on a piecewise-constant ground, with the leg and
//! the thrust set by the controller's command (zero-order hold between
//! ticks) instead of by the continuous model's own swing and CLF.
//!
//! ```text
//! y = [x, y, z, xd, yd, zd, θx, θy, J]          J = ∫ F_t dt (N·s)
//! n(θ) = (sin θx, sin θy, −sqrt(1 − sin²θx − sin²θy)),  e = −n
//! flight:  m pdd = F_t e(θ) + F_ext − m g ẑ
//!          θ = θ_cmd (no lag)  or  θ̇ = (θ_cmd − θ)/τ (attitude lag τ)
//! stance:  r = p − p_f, l = |r|, e = r/l, F_s = k (l0 − l) − d (e·v)
//!          m pdd = (F_s + F_t) e + F_ext − m g ẑ
//! ```
//!
//! The leg is the body's axis (PogoX's leg is fixed to the body), so the
//! thrust acts along the leg in stance too; the controller commands `F_min`
//! there. Events: the apex (`zd` falls through 0, ascent), touchdown (the
//! rest-length foot reaches the ground level under it, descent only), the
//! foot passing over a step's edge (descent), liftoff (`F_s` falls through
//! 0), peak compression and the mass reaching the foot's height.
//!
//! Without a lag the commanded angle jumps at each tick; if a jump puts the
//! rest-length foot below the ground, touchdown is at that tick with the
//! foot where the leg's line meets the ground (the leg slightly compressed).
//! A foot that passes over an edge below the higher level strikes the
//! step's riser: the run ends there as a fall.

use super::{Ground, PlantEvent, SimError, Snapshot, Stretch};
use crate::controller::{self, Command, Phase};
use crate::integrate::{Direction, EventSpec, Integrator, Span, State, Stop, System, MAX_EVENTS};
use crate::params::Params;

/// Size of the plant state.
pub const N: usize = 9;
/// Components in the error norm (the impulse quadrature is left out).
const N_ERROR: usize = 8;

/// Indices into the plant state.
mod ix {
    pub const P: usize = 0;
    pub const V: usize = 3;
    pub const THETA: usize = 6;
    pub const IMPULSE: usize = 8;
}

/// The flight part of the plant, with the ground under the foot (whose
/// edges are watched in both phases: a foot that passes over an edge below
/// the higher level strikes the step's riser).
#[derive(Clone, Copy, Debug)]
enum Flight {
    /// After liftoff, until the apex (touchdown is not armed).
    Ascent(Stretch),
    /// After the apex, until touchdown.
    Descent(Stretch),
}

impl Flight {
    fn stretch(self) -> Stretch {
        match self {
            Flight::Ascent(s) | Flight::Descent(s) => s,
        }
    }
}

#[derive(Clone, Copy, Debug)]
enum Mode {
    Flight(Flight),
    /// Foot pinned at `foot`.
    Stance {
        foot: [f64; 3],
    },
}

/// The SLIP plant.
#[derive(Clone, Debug)]
pub struct SlipPlant {
    params: Params,
    /// Attitude lag time constant (s); 0 for none.
    lag: f64,
    ground: Ground,
    y: State<N>,
    t: f64,
    mode: Mode,
    phase_start: f64,
    solver: Integrator,
}

/// Flight right-hand side with the tick's command and force held.
struct FlightSys {
    body: Body,
    l0: f64,
    thrust: f64,
    leg_cmd: [f64; 2],
    /// `1/τ`, 0 without lag.
    inv_lag: f64,
    flight: Flight,
    events: [EventSpec; 3],
}

impl FlightSys {
    /// Guards: the apex (ascent) or touchdown (descent), and the foot
    /// reaching either edge of its stretch of ground.
    const ASCENT: [EventSpec; 3] = [
        EventSpec::terminal(Direction::Falling),
        EventSpec::terminal(Direction::Falling),
        EventSpec::terminal(Direction::Falling),
    ];
}

/// The foot direction and its vertical component for leg angles in `y`.
fn leg_direction(y: &State<N>) -> [f64; 3] {
    controller::foot_direction([y[ix::THETA], y[ix::THETA + 1]])
}

/// The mass and the forces on it besides the leg's, held over an
/// integration call (both phases).
#[derive(Clone, Copy, Debug)]
struct Body {
    /// `1/m` (1/kg).
    inv_m: f64,
    /// Gravity (m/s²).
    g: f64,
    /// The horizontal external force `(F_x, F_y)` (N).
    force: [f64; 2],
}

impl Body {
    /// The mass's motion: `ṗ = v`, `v̇ = a e + F_ext/m − g ẑ` with the leg's
    /// acceleration `a` (m/s²) along the unit vector `e`.
    fn translate(&self, y: &State<N>, dy: &mut State<N>, a: f64, e: [f64; 3]) {
        for i in 0..3 {
            dy[ix::P + i] = y[ix::V + i];
            let ext = if i < 2 {
                self.force[i] * self.inv_m
            } else {
                -self.g
            };
            dy[ix::V + i] = a * e[i] + ext;
        }
    }
}

impl System<N> for FlightSys {
    fn rhs(&self, _t: f64, y: &State<N>, dy: &mut State<N>) {
        let n = leg_direction(y);
        let a = self.thrust * self.body.inv_m;
        self.body.translate(y, dy, -a, n);
        for i in 0..2 {
            dy[ix::THETA + i] = (self.leg_cmd[i] - y[ix::THETA + i]) * self.inv_lag;
        }
        dy[ix::IMPULSE] = self.thrust;
    }

    fn events(&self) -> &[EventSpec] {
        &self.events
    }

    fn guards(&self, _t: f64, y: &State<N>, g: &mut [f64; MAX_EVENTS]) {
        let n = leg_direction(y);
        let foot_x = y[ix::P] + self.l0 * n[0];
        let s = self.flight.stretch();
        g[0] = match self.flight {
            Flight::Ascent(_) => y[ix::V + 2],
            Flight::Descent(_) => y[ix::P + 2] + self.l0 * n[2] - s.level,
        };
        g[1] = foot_x - s.x_lo;
        g[2] = s.x_hi - foot_x;
    }
}

/// Stance right-hand side.
struct StanceSys {
    body: Body,
    k: f64,
    d: f64,
    l0: f64,
    thrust: f64,
    foot: [f64; 3],
}

/// Guards of stance: liftoff, the mass at the foot's height, peak
/// compression (recorded).
const STANCE_EVENTS: [EventSpec; 3] = [
    EventSpec::terminal(Direction::Falling),
    EventSpec::terminal(Direction::Falling),
    EventSpec::recorded(Direction::Rising),
];

/// The leg in stance: `(l, e, ld, F_s)`.
struct Leg {
    length: f64,
    e: [f64; 3],
    rate: f64,
    force: f64,
}

impl StanceSys {
    fn leg(&self, y: &State<N>) -> Leg {
        let r = [
            y[ix::P] - self.foot[0],
            y[ix::P + 1] - self.foot[1],
            y[ix::P + 2] - self.foot[2],
        ];
        let length = (r[0] * r[0] + r[1] * r[1] + r[2] * r[2]).sqrt();
        let e = r.map(|c| c / length);
        let rate = e[0] * y[ix::V] + e[1] * y[ix::V + 1] + e[2] * y[ix::V + 2];
        Leg {
            length,
            e,
            rate,
            force: self.k * (self.l0 - length) - self.d * rate,
        }
    }
}

impl System<N> for StanceSys {
    fn rhs(&self, _t: f64, y: &State<N>, dy: &mut State<N>) {
        let leg = self.leg(y);
        let a = (leg.force + self.thrust) * self.body.inv_m;
        self.body.translate(y, dy, a, leg.e);
        dy[ix::THETA] = 0.0;
        dy[ix::THETA + 1] = 0.0;
        dy[ix::IMPULSE] = self.thrust;
    }

    fn events(&self) -> &[EventSpec] {
        &STANCE_EVENTS
    }

    fn guards(&self, _t: f64, y: &State<N>, g: &mut [f64; MAX_EVENTS]) {
        let leg = self.leg(y);
        g[0] = leg.force;
        g[1] = y[ix::P + 2] - self.foot[2];
        g[2] = leg.rate;
    }
}

/// Records peak compression events of stance.
struct Peaks<'a> {
    sys: &'a StanceSys,
    min_length: f64,
}

impl crate::integrate::Observer<N> for Peaks<'_> {
    fn event(&mut self, _index: usize, _t: f64, y: &State<N>) {
        self.min_length = self.min_length.min(self.sys.leg(y).length);
    }
}

impl SlipPlant {
    /// The plant of the model `params` at the apex `z` (m) with horizontal
    /// velocity `velocity` (m/s), at `x = y = 0`, the leg at `θn`, with an
    /// attitude lag `lag` (s, 0 for none) over `ground`.
    pub fn new(params: &Params, z: f64, velocity: [f64; 2], lag: f64, ground: Ground) -> SlipPlant {
        let mut y = State::<N>::zeros();
        y[ix::P + 2] = z;
        y[ix::V] = velocity[0];
        y[ix::V + 1] = velocity[1];
        y[ix::THETA] = params.theta_n;
        let mut opts = params.integrator_options();
        opts.error_components = N_ERROR;
        let mut plant = SlipPlant {
            params: *params,
            lag,
            ground,
            y,
            t: 0.0,
            mode: Mode::Stance { foot: [0.0; 3] },
            phase_start: 0.0,
            solver: Integrator::new(opts),
        };
        // Start at the apex: descent over the ground under the foot.
        plant.mode = Mode::Flight(Flight::Descent(plant.stretch_under_foot()));
        plant
    }

    /// The rest-length foot `(x, y, z)` (m).
    fn foot(&self) -> [f64; 3] {
        let n = leg_direction(&self.y);
        let l0 = self.params.l0;
        [
            self.y[ix::P] + l0 * n[0],
            self.y[ix::P + 1] + l0 * n[1],
            self.y[ix::P + 2] + l0 * n[2],
        ]
    }

    /// The stretch of ground under the rest-length foot.
    fn stretch_under_foot(&self) -> Stretch {
        self.ground.stretch(self.foot()[0])
    }

    /// The rest-length foot's height above its stretch of ground in flight
    /// (m); infinite in stance.
    fn clearance(&self) -> f64 {
        match self.mode {
            Mode::Flight(f) => self.foot()[2] - f.stretch().level,
            Mode::Stance { .. } => f64::INFINITY,
        }
    }

    /// After the foot moved over an edge (or jumped with the command): the
    /// stretch now under it. Onto higher ground with the foot below its
    /// top, the foot has struck the step's riser.
    fn restretch(&mut self) -> Result<(), SimError> {
        let Mode::Flight(flight) = self.mode else {
            return Ok(());
        };
        let old = flight.stretch();
        let new = self.stretch_under_foot();
        if new == old {
            return Ok(());
        }
        let foot = self.foot();
        old.cross(new, foot[0], foot[2], self.t)?;
        self.mode = Mode::Flight(match flight {
            Flight::Ascent(_) => Flight::Ascent(new),
            Flight::Descent(_) => Flight::Descent(new),
        });
        Ok(())
    }

    /// The apex: into descent over the same stretch; an apex with the
    /// rest-length foot below its ground is below the touchdown height
    /// (docs/model.md §3: a failure).
    fn apex(&mut self, events: &mut Vec<PlantEvent>) -> Result<(), SimError> {
        events.push(PlantEvent::Apex {
            t: self.t,
            position: [self.y[ix::P], self.y[ix::P + 1], self.y[ix::P + 2]],
            velocity: [self.y[ix::V], self.y[ix::V + 1]],
        });
        let stretch = match self.mode {
            Mode::Flight(f) => f.stretch(),
            Mode::Stance { .. } => self.stretch_under_foot(),
        };
        self.mode = Mode::Flight(Flight::Descent(stretch));
        self.phase_start = self.t;
        let clearance = self.clearance();
        if clearance < 0.0 {
            return Err(SimError::ApexBelowTouchdown {
                t: self.t,
                z: self.y[ix::P + 2],
                depth: -clearance,
            });
        }
        Ok(())
    }

    /// Liftoff now, the leg leaving the ground at its angle.
    fn lift_off(&mut self, leg: &Leg, events: &mut Vec<PlantEvent>) -> Result<(), SimError> {
        self.y[ix::THETA] = (-leg.e[0]).asin();
        self.y[ix::THETA + 1] = (-leg.e[1]).asin();
        events.push(PlantEvent::Liftoff {
            t: self.t,
            compression: self.params.l0 - leg.length,
        });
        self.phase_start = self.t;
        self.mode = Mode::Flight(Flight::Ascent(self.stretch_under_foot()));
        if self.y[ix::V + 2] <= 0.0 {
            // Leaving the ground downwards: the apex is now.
            self.apex(events)?;
        }
        Ok(())
    }

    fn flight_sys(&self, cmd: &Command, force: [f64; 2], flight: Flight) -> FlightSys {
        // The edges are checked at step ends (a foot crossing an edge and
        // back within one step changes nothing).
        let p = &self.params;
        // |g''| of the touchdown guard: the body's acceleration plus the
        // leg's swing, l0 (θ̇² + |θ̈|)/n_z³ summed over both planes (the
        // Hessian and gradient of −sqrt(1 − sin²θx − sin²θy) are bounded by
        // 1/n_z³ and 1/n_z). With a lag, θ moves monotonically towards the
        // command: |θ̇| ≤ |Δθ|/τ, |θ̈| ≤ |Δθ|/τ².
        let f_ext = (force[0] * force[0] + force[1] * force[1]).sqrt();
        let body = p.g + (cmd.thrust.abs() + f_ext) / p.m;
        let mut swing = 0.0;
        let mut worst = [0.0f64; 2];
        if self.lag > 0.0 {
            for (i, w) in worst.iter_mut().enumerate() {
                let span = (cmd.leg[i] - self.y[ix::THETA + i]).abs();
                let rate = span / self.lag;
                swing += rate * rate + rate / self.lag;
                *w = cmd.leg[i].abs().max(self.y[ix::THETA + i].abs());
            }
        }
        let (sx, sy) = (worst[0].sin(), worst[1].sin());
        let nz = (1.0 - sx * sx - sy * sy).max(1e-3).sqrt();
        let curvature = body + p.l0 * swing / (nz * nz * nz);
        let mut events = FlightSys::ASCENT;
        events[0] = events[0].sampled(curvature);
        FlightSys {
            body: self.body(force),
            l0: p.l0,
            thrust: cmd.thrust,
            leg_cmd: cmd.leg,
            inv_lag: if self.lag > 0.0 { 1.0 / self.lag } else { 0.0 },
            flight,
            events,
        }
    }

    fn stance_sys(&self, thrust: f64, force: [f64; 2], foot: [f64; 3]) -> StanceSys {
        let p = &self.params;
        StanceSys {
            body: self.body(force),
            k: p.k,
            d: p.d,
            l0: p.l0,
            thrust,
            foot,
        }
    }

    /// The mass under gravity and the horizontal force `force` (N).
    fn body(&self, force: [f64; 2]) -> Body {
        Body {
            inv_m: 1.0 / self.params.m,
            g: self.params.g,
            force,
        }
    }

    /// Touchdown now: the foot where the leg's line meets the level.
    fn touch_down(&mut self, level: f64, events: &mut Vec<PlantEvent>) {
        let n = leg_direction(&self.y);
        let depth = self.y[ix::P + 2] - level;
        // The leg's length to the ground along n: at most l0.
        let l = if n[2] < 0.0 {
            (depth / -n[2]).min(self.params.l0)
        } else {
            self.params.l0
        };
        let foot = [
            self.y[ix::P] + l * n[0],
            self.y[ix::P + 1] + l * n[1],
            level,
        ];
        self.mode = Mode::Stance { foot };
        self.phase_start = self.t;
        events.push(PlantEvent::Touchdown {
            t: self.t,
            foot,
            leg: [self.y[ix::THETA], self.y[ix::THETA + 1]],
        });
    }

    /// Takes the state an integration reached. Reaching `t_end` within the
    /// integrator's smallest step counts as reaching it (a push edge a
    /// rounding error before a tick leaves such a sliver).
    fn take(&mut self, out: &crate::integrate::Outcome<N>, t_end: f64) {
        self.y = out.y;
        self.t = match out.stop {
            Stop::End => t_end,
            Stop::Event(_) => out.t,
        };
    }
}

impl super::Plant for SlipPlant {
    /// What the sensors would see (without noise).
    fn snapshot(&self) -> Snapshot {
        let (phase, ground_force, leg) = match self.mode {
            Mode::Stance { foot } => {
                let sys = self.stance_sys(0.0, [0.0; 2], foot);
                let leg = sys.leg(&self.y);
                let f = leg.force;
                let angles = [(-leg.e[0]).asin(), (-leg.e[1]).asin()];
                (
                    Phase::Stance,
                    [f * leg.e[0], f * leg.e[1], f * leg.e[2]],
                    (angles, self.params.l0 - leg.length),
                )
            }
            Mode::Flight(f) => (
                match f {
                    Flight::Ascent(_) => Phase::Ascent,
                    Flight::Descent(_) => Phase::Descent,
                },
                [0.0; 3],
                ([self.y[ix::THETA], self.y[ix::THETA + 1]], 0.0),
            ),
        };
        Snapshot {
            t: self.t,
            position: [self.y[ix::P], self.y[ix::P + 1], self.y[ix::P + 2]],
            velocity: [self.y[ix::V], self.y[ix::V + 1], self.y[ix::V + 2]],
            phase,
            leg: leg.0,
            compression: leg.1,
            ground_force,
            impulse: self.y[ix::IMPULSE],
            ground: self.ground.level(self.y[ix::P]),
        }
    }

    /// The start of a tick with command `cmd`: without a lag the leg takes
    /// the commanded angle at once (zero-order hold), which may carry the
    /// foot over an edge or into the ground (touchdown now).
    fn start_tick(&mut self, cmd: &Command, events: &mut Vec<PlantEvent>) -> Result<(), SimError> {
        if matches!(self.mode, Mode::Flight(_)) && self.lag <= 0.0 {
            self.y[ix::THETA] = cmd.leg[0];
            self.y[ix::THETA + 1] = cmd.leg[1];
            self.restretch()?;
        }
        if let Mode::Flight(Flight::Descent(s)) = self.mode {
            if self.clearance() <= 0.0 {
                self.touch_down(s.level, events);
            }
        }
        Ok(())
    }

    /// Advances the plant from its time to `t_end` (s) with the command and
    /// the horizontal external force `force` (N) held, appending what
    /// happened to `events`. Call [`Plant::start_tick`](super::Plant::start_tick) first at each
    /// tick.
    fn advance(
        &mut self,
        t_end: f64,
        cmd: &Command,
        force: [f64; 2],
        events: &mut Vec<PlantEvent>,
    ) -> Result<(), SimError> {
        let p = self.params;
        let start_events = events.len();
        loop {
            crate::sim::check_progress(self.t, self.phase_start, events.len() - start_events)?;
            if self.t >= t_end {
                return Ok(());
            }
            let span = Span {
                t_end,
                breakpoints: &[],
                h_max: f64::INFINITY,
            };
            match self.mode {
                Mode::Flight(flight) => {
                    let sys = self.flight_sys(cmd, force, flight);
                    let out = self
                        .solver
                        .solve(&sys, self.t, self.y, span, &mut ())
                        .map_err(|source| SimError::Integrate { t: self.t, source })?;
                    self.take(&out, t_end);
                    match (flight, out.stop) {
                        (_, Stop::End) => {}
                        (Flight::Ascent(_), Stop::Event(0)) => self.apex(events)?,
                        (Flight::Descent(s), Stop::Event(0)) => self.touch_down(s.level, events),
                        (_, Stop::Event(_)) => self.restretch()?,
                    }
                }
                Mode::Stance { foot } => {
                    let sys = self.stance_sys(cmd.thrust, force, foot);
                    let leg = sys.leg(&self.y);
                    if self.t == self.phase_start && leg.force <= 0.0 {
                        // The ground can only push: a leg that lengthens as
                        // it lands leaves again at once.
                        self.lift_off(&leg, events)?;
                        continue;
                    }
                    let mut peaks = Peaks {
                        sys: &sys,
                        min_length: leg.length,
                    };
                    let out = self
                        .solver
                        .solve(&sys, self.t, self.y, span, &mut peaks)
                        .map_err(|source| SimError::Integrate { t: self.t, source })?;
                    let min_length = peaks.min_length.min(sys.leg(&out.y).length);
                    self.take(&out, t_end);
                    events.push(PlantEvent::Compression {
                        compression: p.l0 - min_length,
                    });
                    match out.stop {
                        Stop::End => {}
                        Stop::Event(0) => self.lift_off(&sys.leg(&self.y), events)?,
                        Stop::Event(_) => {
                            return Err(SimError::MassOnGround {
                                t: self.t,
                                x: self.y[ix::P],
                            })
                        }
                    }
                }
            }
        }
    }
}
