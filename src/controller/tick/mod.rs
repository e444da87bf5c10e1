//! The controller's state and its tick: phase machine, apex decision,
//! swing, thrust and attitude.

use super::config::ConfigError;
use super::energy::EnergyShaping;
use super::estimate::{ArcFit, Estimator};
use super::flight::HeldThrust;
use super::interface::{ApexDecision, Command, Flags, Measurement, Phase};
use super::swing::{self, LegSwing, Swing};
use super::{Config, Gains, Lookup};

mod arc;
use arc::Redo;

/// The leg to the estimated foothold.
#[derive(Clone, Copy, Debug)]
struct LegGeometry {
    /// `(θx, θy)` (rad).
    angles: [f64; 2],
    /// Spring-damper force `k (l0 − l) − d ld` (N).
    force: f64,
}

/// The controller's state between ticks.
#[derive(Clone, Copy, Debug)]
pub struct Controller<'a> {
    config: Config,
    gains: Gains<'a>,
    dt: f64,
    g_e: f64,
    /// Ticks run so far.
    ticks: u64,
    /// `None` before the first valid measurement.
    phase: Option<Phase>,
    /// The flight swings `(θx, θy)`.
    swing: [LegSwing; 2],
    /// Estimated foothold `(x, y, z)` (m) while in stance.
    foot: [f64; 3],
    /// Height of the last foothold (m).
    z_g: f64,
    /// Leg force at the last stance tick (N), NaN if unknown.
    stance_force: f64,
    /// Last command.
    last: Command,
    /// Last apex decision.
    apex: Option<ApexDecision>,
    /// Last successful look-up per plane.
    fallback: [Option<Lookup>; 2],
    /// Per plane, what the last apex decision predicted from:
    /// `(v_d, e, u − u*, A, B)`.
    predicted: [Option<[f64; 5]>; 2],
    /// Per plane, the last [`BIAS_WINDOW`] prediction errors (m/s), newest
    /// last, NaN where not yet seen.
    errors: [[f64; BIAS_WINDOW]; 2],
    /// Which state the apex decision and the flight thrust use.
    estimator: Estimator,
    /// The flight arc's fit (used with [`Estimator::Arc`]).
    fit: ArcFit,
    /// How far before the first flight tick liftoff was placed (s), while
    /// the ascent swing is refined from the fit ([`Estimator::Arc`]).
    liftoff_back: Option<f64>,
    /// The thrust and leg held over the last flight tick.
    held: HeldThrust,
    /// The attitude lag the controller models (s); 0: the commanded leg
    /// is the leg (the paper's controller).
    lag: f64,
    /// The leg angles the swing asked for at the last tick (rad): the
    /// command itself without a lag model.
    desired: [f64; 2],
    /// The leg angles realised at this tick, by the lag model (rad): the
    /// last command without one.
    realized: [f64; 2],
    /// Time of the last flight tick's command (s).
    t_held: f64,
    /// The last apex decision's inputs while the descent refines it.
    redo: Option<Redo>,
    /// At the first contact tick ([`Estimator::Arc`]): the state the
    /// flight fit and the SLIP's stance put the mass in at this tick.
    contact_state: Option<([f64; 3], [f64; 3])>,
}

/// How many prediction errors the bias correction takes the median of.
pub const BIAS_WINDOW: usize = 5;

/// The median of the finite values of `xs` (NaN if none), without
/// allocating: insertion sort of a copy.
fn median(xs: &[f64; BIAS_WINDOW]) -> f64 {
    let mut v = [0.0; BIAS_WINDOW];
    let mut n = 0;
    for &x in xs {
        if x.is_finite() {
            if let Some(slot) = v.get_mut(n) {
                *slot = x;
                n += 1;
            }
        }
    }
    let v = v.get_mut(..n).unwrap_or(&mut []);
    v.sort_unstable_by(|a, b| a.total_cmp(b));
    match (v.get(n / 2), n % 2) {
        (None, _) => f64::NAN,
        (Some(&m), 1) => m,
        (Some(&m), _) => 0.5 * (m + v.get(n / 2 - 1).copied().unwrap_or(m)),
    }
}

impl<'a> Controller<'a> {
    /// A controller with constants `config` reading `gains`, standing on
    /// ground at height `z_g` (m), holding `F_min` and the neutral leg
    /// until its first valid measurement; its estimator is
    /// [`Estimator::DEFAULT`] (see [`Controller::with_estimator`]).
    pub fn new(config: Config, gains: Gains<'a>, z_g: f64) -> Result<Controller<'a>, ConfigError> {
        config.validate()?;
        if !z_g.is_finite() {
            return Err(ConfigError {
                field: "z_g",
                value: z_g,
                rule: "finite",
            });
        }
        let leg = [config.theta_n, 0.0];
        let mut last = Command {
            thrust: config.f_min,
            roll: 0.0,
            pitch: 0.0,
            yaw: config.yaw,
            leg,
            phase: Phase::Descent,
            flags: Flags::default(),
        };
        (last.roll, last.pitch) = attitude(leg);
        Ok(Controller {
            config,
            gains,
            dt: config.dt(),
            g_e: config.g_e(),
            ticks: 0,
            phase: None,
            swing: [LegSwing::hold(leg[0]), LegSwing::hold(leg[1])],
            foot: [0.0, 0.0, z_g],
            z_g,
            stance_force: f64::NAN,
            last,
            apex: None,
            fallback: [None, None],
            predicted: [None, None],
            errors: [[f64::NAN; BIAS_WINDOW]; 2],
            estimator: Estimator::DEFAULT,
            fit: ArcFit::new(Estimator::DEFAULT_WEIGHT),
            liftoff_back: None,
            held: HeldThrust {
                specific: config.f_min / config.m,
                g: config.g,
                from: leg,
                to: leg,
                lag: 0.0,
            },
            lag: 0.0,
            desired: leg,
            realized: leg,
            t_held: 0.0,
            redo: None,
            contact_state: None,
        })
    }

    /// The controller with the estimator `estimator`: [`Estimator::None`]
    /// decides on each tick's measurement (the paper's controller),
    /// [`Estimator::Arc`] on the fit of the flight arc since liftoff.
    pub fn with_estimator(mut self, estimator: Estimator) -> Controller<'a> {
        self.estimator = estimator;
        let weight = match estimator {
            Estimator::Arc { velocity_weight } => velocity_weight,
            Estimator::None => Estimator::DEFAULT_WEIGHT,
        };
        self.fit = ArcFit::new(weight);
        self
    }

    /// The controller told the attitude loop's time constant `lag` (s; a
    /// negative or non-finite value counts as 0, the paper's controller):
    /// it models the realised leg as the first-order response to its own
    /// held commands, in the flight fit's known motion and the touchdown,
    /// and feeds the swing forward so that the realised leg follows it
    /// (docs/model.md §8).
    pub fn with_attitude_lag(mut self, lag: f64) -> Controller<'a> {
        self.lag = if lag > 0.0 && lag.is_finite() {
            lag
        } else {
            0.0
        };
        self
    }

    /// The attitude lag modelled (s).
    pub fn attitude_lag(&self) -> f64 {
        self.lag
    }

    /// The estimator.
    pub fn estimator(&self) -> Estimator {
        self.estimator
    }

    /// The constants.
    pub fn config(&self) -> &Config {
        &self.config
    }

    /// The phase, `None` before the first valid measurement.
    pub fn phase(&self) -> Option<Phase> {
        self.phase
    }

    /// The controller clock (s): ticks run so far times the period.
    pub fn time(&self) -> f64 {
        self.ticks as f64 * self.dt
    }

    /// Height of the last foothold `z_g` (m).
    pub fn foothold(&self) -> f64 {
        self.z_g
    }

    /// The last apex decision.
    pub fn apex(&self) -> Option<&ApexDecision> {
        self.apex.as_ref()
    }

    /// The last command.
    pub fn last_command(&self) -> &Command {
        &self.last
    }

    /// One tick: the command for the coming period.
    pub fn tick(&mut self, m: &Measurement) -> Command {
        let t = self.time();
        self.ticks = self.ticks.saturating_add(1);
        if !m.is_finite() {
            let mut held = self.last;
            held.flags.invalid_measurement = true;
            return held;
        }
        self.realized = if self.lag > 0.0 {
            self.held.leg_at(t - self.t_held)
        } else {
            self.last.leg
        };
        let est = self.estimate(t, m);
        let vz = est.velocity[2];
        match (self.phase, m.contact) {
            (Some(Phase::Stance), true) => {}
            (_, true) => self.touchdown(m),
            (Some(Phase::Stance), false) => self.liftoff(t, m),
            (Some(Phase::Ascent), false) | (None, false) if vz <= 0.0 => {
                self.liftoff_back = None;
                self.decide_at_apex(t, &est)
            }
            (None, false) => self.start_ascent(t, vz),
            (Some(Phase::Ascent), false) => self.refine_ascent(t),
            (Some(Phase::Descent), false) => self.refine_descent(),
        }
        let phase = self.phase.unwrap_or(Phase::Descent);
        let (desired, leg, thrust) = match phase {
            Phase::Stance => {
                let leg = self.stance_leg(m);
                (leg, leg, self.config.f_min)
            }
            Phase::Ascent | Phase::Descent => {
                let desired = [self.swing[0].angle(t), self.swing[1].angle(t)];
                let leg = self.feed_forward(t, desired);
                (desired, leg, self.flight_thrust(&est, desired))
            }
        };
        let mut hop = self.apex.map(|a| a.flags).unwrap_or_default();
        let finite = leg.iter().chain(&desired).all(|x| x.is_finite());
        let (desired, leg) = if finite {
            (desired, leg)
        } else {
            // Extreme (finite) measurements can overflow the estimates: fall
            // back to the neutral leg, held, and say so.
            hop.invalid_measurement = true;
            let neutral = [self.config.theta_n, 0.0];
            self.swing = [LegSwing::hold(neutral[0]), LegSwing::hold(neutral[1])];
            (neutral, neutral)
        };
        self.desired = desired;
        if phase != Phase::Stance {
            let c = self.config;
            self.held = HeldThrust {
                specific: thrust / c.m,
                g: c.g,
                from: self.realized,
                to: leg,
                lag: self.lag,
            };
            self.t_held = t;
            self.fit.hold_thrust(self.held);
        }
        let (roll, pitch) = attitude(leg);
        self.last = Command {
            thrust,
            roll,
            pitch,
            yaw: self.config.yaw,
            leg,
            phase,
            flags: hop,
        };
        self.last
    }

    /// The state this tick decides on: the measurement `m` itself, or with
    /// [`Estimator::Arc`] in flight the fit of the arc so far (restarted at
    /// liftoff, `m` itself until the fit has an estimate).
    fn estimate(&mut self, t: f64, m: &Measurement) -> Measurement {
        if matches!(self.estimator, Estimator::None) {
            return *m;
        }
        if m.contact && self.phase != Some(Phase::Stance) {
            self.contact_state = self.predict_contact(t, m);
        }
        if m.contact || self.phase == Some(Phase::Stance) {
            // Stance is not a known motion: the next arc starts afresh.
            self.fit.clear();
        }
        if m.contact {
            return *m;
        }
        if self.redo.is_some() && !self.fits_the_arc(t, m) {
            self.redo = None;
        }
        match self.fit.add(t, m.position, m.velocity) {
            Some(s) => Measurement {
                position: s.position,
                velocity: s.velocity,
                ..*m
            },
            None => *m,
        }
    }

    /// First contact tick: estimate the foothold, enter stance.
    ///
    /// The foot touched down `τ` before this tick, where the rest-length
    /// leg at the realised angle (the commanded one without a lag model)
    /// met the ground. On the last foothold's level that is `τ = (z + l0
    /// n_z − z_g)/zd`; when that lies within the tick the ground is taken
    /// to be unchanged, otherwise (a step) `τ = dt/2`. The foot is then `p
    /// − v τ + l0 n`, `(p, v)` the state predicted from the flight arc
    /// ([`Controller::predict_contact`], [`Estimator::Arc`]) when it passed
    /// the gate, else the measurement.
    fn touchdown(&mut self, m: &Measurement) {
        let n = foot_direction(self.realized);
        let (position, velocity) = self
            .contact_state
            .take()
            .unwrap_or((m.position, m.velocity));
        let [_, _, z] = position;
        let vz = velocity[2];
        let flat = (z + self.config.l0 * n[2] - self.z_g) / vz;
        let tau = if vz < 0.0 && flat >= 0.0 && flat <= self.dt {
            flat
        } else {
            0.5 * self.dt
        };
        for ((foot, (&p, &v)), &n) in self
            .foot
            .iter_mut()
            .zip(position.iter().zip(&velocity))
            .zip(&n)
        {
            *foot = p - v * tau + self.config.l0 * n;
        }
        self.z_g = self.foot[2];
        self.stance_force = f64::NAN;
        self.redo = None;
        self.phase = Some(Phase::Stance);
    }

    /// First flight tick after stance: the ascent swing of docs/model.md §3 from
    /// the liftoff angle at the liftoff time, with `T_up = c_up zd_lo/g_e`.
    ///
    /// Liftoff is where the spring-damper force `F_s = k (l0 − l) − d ld`
    /// of the leg to the estimated foot fell through 0: between the last
    /// stance tick (`F_s > 0`) and this one, by linear interpolation (half a
    /// tick back if the two values do not bracket 0). The state there is
    /// extrapolated back ballistically (`zd_lo = zd + g_e τ`).
    fn liftoff(&mut self, t: f64, m: &Measurement) {
        let now = self.leg_geometry(m.position, m.velocity).map(|g| g.force);
        let frac = match now {
            Some(f) if self.stance_force > 0.0 && f <= 0.0 => {
                self.stance_force / (self.stance_force - f)
            }
            _ => f64::NAN,
        };
        // An overflowing force (inf/inf) falls back to half a tick too.
        let back = if frac.is_finite() {
            (1.0 - frac).clamp(0.0, 1.0) * self.dt
        } else {
            0.5 * self.dt
        };
        let mut p_lo = m.position;
        for (p, &v) in p_lo.iter_mut().zip(&m.velocity) {
            *p -= v * back;
        }
        let theta_lo = self.ascent_swing(t, back, p_lo, m.velocity);
        if self.lag > 0.0 {
            // The leg left the ground at θ_lo and has since followed the
            // last stance command.
            let since = HeldThrust {
                from: theta_lo,
                to: self.last.leg,
                lag: self.lag,
                ..self.held
            };
            self.realized = since.leg_at(back);
        }
        self.liftoff_back = match self.estimator {
            Estimator::Arc { .. } => Some(back),
            Estimator::None => None,
        };
        self.phase = Some(Phase::Ascent);
    }

    /// The ascent swing from the leg angle at the estimated liftoff, `back`
    /// (s) before the first flight tick `t1` (s), where the mass was at
    /// `p_lo` (m) moving at `v` (m/s, at `t1`).
    fn ascent_swing(&mut self, t1: f64, back: f64, p_lo: [f64; 3], v: [f64; 3]) -> [f64; 2] {
        let theta_lo = self
            .leg_geometry(p_lo, v)
            .map_or(self.desired, |g| g.angles);
        let zd_lo = v[2] + self.g_e * back;
        let duration = self.config.c_up * zd_lo / self.g_e;
        self.start_swing(
            theta_lo,
            [self.config.theta_n, 0.0],
            t1 - back,
            duration,
            theta_lo,
        );
        theta_lo
    }

    /// An ascent tick with [`Estimator::Arc`]: the ascent swing again, from
    /// the state at the first flight tick as the fit now has it (the same
    /// swing as [`Controller::liftoff`]'s without noise; with noise, its
    /// start angle from all the arc's samples instead of one).
    fn refine_ascent(&mut self, t: f64) {
        let (Some(back), Some(first)) = (self.liftoff_back, self.fit.first()) else {
            return;
        };
        let t1 = t - self.fit.span();
        let mut p_lo = first.position;
        for (p, &v) in p_lo.iter_mut().zip(&first.velocity) {
            *p -= v * back;
        }
        self.ascent_swing(t1, back, p_lo, first.velocity);
    }

    /// A start in rising flight.
    fn start_ascent(&mut self, t: f64, vz: f64) {
        self.start_swing(
            self.desired,
            [self.config.theta_n, 0.0],
            t,
            self.config.c_up * vz / self.g_e,
            self.desired,
        );
        self.phase = Some(Phase::Ascent);
    }

    /// Swings in both planes from `from` to `to` (rad) starting at `t0`
    /// (s), lasting `duration` (s, at least one tick; a NaN counts as
    /// short); in `hold` mode the legs hold `held` instead.
    fn start_swing(
        &mut self,
        from: [f64; 2],
        to: [f64; 2],
        t0: f64,
        duration: f64,
        held: [f64; 2],
    ) {
        let duration = if duration >= self.dt {
            duration
        } else {
            self.dt
        };
        let planes = self.swing.iter_mut().zip(from).zip(to).zip(held);
        for (((swing, from), to), held) in planes {
            *swing = match self.config.swing {
                Swing::Bezier => LegSwing::new(from, to, t0, duration, self.config.bezier),
                Swing::Hold => LegSwing::hold(held),
            };
        }
    }

    /// The apex tick: look up the gains, decide the touchdown command,
    /// start the descent swing.
    fn decide_at_apex(&mut self, t: f64, m: &Measurement) {
        self.record_decision(t, m.target);
        self.decide(t, m, self.desired);
    }

    /// The apex decision at tick `t` (s) on the state `m`, the descent
    /// swing from `from` (rad).
    fn decide(&mut self, t: f64, m: &Measurement, from: [f64; 2]) {
        let [x_dot, y_dot, vz] = m.velocity;
        let target = m.target;
        let tau = (-vz / self.g_e).clamp(0.0, self.dt);
        let z_apex = m.position[2] + vz * vz / (2.0 * self.g_e);
        let h = target.h_d - self.z_g;
        let mut flags = Flags::default();
        let mut u = [self.config.theta_n, 0.0];
        let mut lookup = [None, None];
        let planes = if self.config.lateral { 2 } else { 1 };
        let query = [(target.v_x, x_dot), (target.v_y, y_dot)];
        for plane in 0..planes {
            let (Some(&(v_d, v)), Some(slot), Some(fallback), Some(u_plane)) = (
                query.get(plane),
                lookup.get_mut(plane),
                self.fallback.get_mut(plane),
                u.get_mut(plane),
            ) else {
                continue;
            };
            let gains = match self.gains.lookup(h, v_d) {
                Ok(l) => {
                    flags.table_clamped |= l.clamped;
                    *slot = Some(l);
                    *fallback = Some(l);
                    Some(l)
                }
                Err(_) => {
                    flags.table_failed = true;
                    *fallback
                }
            };
            // The S2S prediction error of the step that ends here,
            // δ = xd − (A e + B (u − u*) + v_d) (paper eq. 18).
            let (Some(predicted), Some(errors)) =
                (self.predicted.get_mut(plane), self.errors.get_mut(plane))
            else {
                continue;
            };
            if let Some([v_prev, e, du, a, b]) = predicted.take() {
                let delta = v - (a * e + b * du + v_prev);
                errors.rotate_left(1);
                if let Some(last) = errors.last_mut() {
                    *last = delta;
                }
            }
            let bias = match gains {
                Some(l) if self.config.bias_correction && l.b != 0.0 => {
                    let d = median(errors);
                    if d.is_finite() {
                        -d / l.b
                    } else {
                        0.0
                    }
                }
                _ => 0.0,
            };
            let raw = match gains {
                Some(l) => l.u_star + l.k * (v - v_d) + bias,
                None => *u_plane,
            };
            let max = self.config.u_max;
            // Written so that a NaN (overflow) saturates to the neutral side.
            *u_plane = if raw > max {
                flags.saturated = true;
                max
            } else if raw < -max {
                flags.saturated = true;
                -max
            } else if raw.is_nan() {
                flags.table_failed = true;
                *u_plane
            } else {
                raw
            };
            *predicted = gains.map(|l| [v_d, v - v_d, *u_plane - l.u_star, l.a, l.b]);
        }
        let (sx, _) = swing::sin_cos(u[0]);
        let (sy, _) = swing::sin_cos(u[1]);
        let z_td = self.z_g + self.config.l0 * libm::sqrt((1.0 - sx * sx - sy * sy).max(0.0));
        let drop = 2.0 * (z_apex - z_td) / self.g_e;
        let t_down = self.config.c_down * libm::sqrt(drop.max(0.0));
        // The canonical SLIP (`hold`) holds the touchdown angle all descent.
        self.start_swing(from, u, t - tau, t_down, u);
        self.apex = Some(ApexDecision {
            t: t - tau,
            z: z_apex,
            velocity: [x_dot, y_dot],
            z_g: self.z_g,
            target,
            u,
            lookup,
            flags,
        });
        self.phase = Some(Phase::Descent);
    }

    /// The leg from the mass at `p` (m) moving at `v` (m/s) to the
    /// estimated foothold; `None` if the mass is at the foot.
    fn leg_geometry(&self, p: [f64; 3], v: [f64; 3]) -> Option<LegGeometry> {
        let r = [
            self.foot[0] - p[0],
            self.foot[1] - p[1],
            self.foot[2] - p[2],
        ];
        let l = libm::sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2]);
        if !(l > 1e-6 && l.is_finite()) {
            return None;
        }
        let lateral = if self.config.lateral {
            libm::asin((r[1] / l).clamp(-1.0, 1.0))
        } else {
            0.0
        };
        let rate = -(r[0] * v[0] + r[1] * v[1] + r[2] * v[2]) / l;
        Some(LegGeometry {
            angles: [libm::asin((r[0] / l).clamp(-1.0, 1.0)), lateral],
            force: self.config.k * (self.config.l0 - l) - self.config.d * rate,
        })
    }

    /// The leg angles in stance, from the estimated foothold (the last
    /// command if the mass is at the foot); keeps the leg force for the
    /// liftoff estimate.
    fn stance_leg(&mut self, m: &Measurement) -> [f64; 2] {
        match self.leg_geometry(m.position, m.velocity) {
            Some(g) => {
                self.stance_force = g.force;
                g.angles
            }
            None => {
                self.stance_force = f64::NAN;
                self.last.leg
            }
        }
    }

    /// The CLF-QP thrust (N) with `F_ref = F_pre`, the thrust along the
    /// leg at angles `leg`.
    fn flight_thrust(&self, m: &Measurement, leg: [f64; 2]) -> f64 {
        let c = self.config;
        let g_e = self.g_e;
        let shaping = EnergyShaping {
            m: c.m,
            g_e,
            e_d: c.m * g_e * m.target.h_d,
            f_min: c.f_min,
            f_max: c.f_max,
            gamma: c.gamma,
            p: c.p,
        };
        let cos_tilt = if c.lateral {
            -foot_direction(leg)[2]
        } else {
            swing::sin_cos(leg[0]).1
        };
        let f = shaping.thrust(m.position[2], m.velocity[2], cos_tilt, self.last.thrust);
        // Extreme finite states overflow to NaN; keep the previous thrust.
        if f.is_finite() {
            f
        } else {
            self.last.thrust
        }
    }
}

/// The unit vector from the mass to the foot for leg angles `(θx, θy)`:
/// `n = (sin θx, sin θy, −sqrt(1 − sin²θx − sin²θy))` (docs/model.md §1).
pub fn foot_direction(leg: [f64; 2]) -> [f64; 3] {
    let (sx, _) = swing::sin_cos(leg[0]);
    let (sy, _) = swing::sin_cos(leg[1]);
    let nz = libm::sqrt((1.0 - sx * sx - sy * sy).max(0.0));
    [sx, sy, -nz]
}

/// The attitude `(roll, pitch)` (rad) that points the body's down axis
/// along the leg `(θx, θy)` with yaw held (docs/model.md §8):
/// `roll = θy`, `pitch = asin(sin θx / cos θy)`.
pub fn attitude(leg: [f64; 2]) -> (f64, f64) {
    let (sx, _) = swing::sin_cos(leg[0]);
    let (_, cy) = swing::sin_cos(leg[1]);
    let ratio = sx / cy;
    let pitch = if ratio.is_finite() {
        libm::asin(ratio.clamp(-1.0, 1.0))
    } else {
        0.0
    };
    (leg[1], pitch)
}
