//! The closed-loop apex-to-apex map of the rigid-body plant
//! (docs/model.md §12): the robot model with the embedded controller's laws
//! in the loop, as a function of the touchdown command `u` given at the
//! apex, so that the orbit solver and the S2S linearisation of
//! [`crate::solve`] find the robot's own `u*`, `A`, `B`, `K`.
//!
//! # A map smooth enough to difference
//!
//! The sampled closed loop ([`RigidPlant`](super::RigidPlant) with the
//! controller at 200 Hz and the attitude loop at 1 kHz) is piecewise
//! constant in its commands: a change of `u` moves touchdown within a tick,
//! and the map has a kink at every tick boundary it crosses. Here every
//! decision is resolved in continuous time instead, the limit of both rates
//! going to infinity:
//!
//! ```text
//! descent  leg command θ(t) = the swing of docs/model.md §3 from θn to u, t from the apex
//!          thrust F_t = CLF-QP of §4 with F_ref = F_min on the CoM's (z, ż) and cos θ(t)
//!          attitude target q_d(t) (roll 0, pitch θ(t)), rate ω_d = (0, −θ̇(t), 0)
//!          torque τ = J (k_p e + k_d (ω_d − ω) + k_i ∫e dt), the PID of the attitude loop with
//!                     its integral as three more states (clamped to ±integral_limit)
//!          rotors = allocation of (F_t, τ) with saturation, as in the attitude loop
//! touchdown  the foot reaches the ground (event), plastic impact (eq. 5)
//! stance   free: F_t = F_min, zero torque, the integral frozen (the default);
//!          track: the PID tracks the leg's angle to the foot and its rate
//! liftoff  λ_z falls through 0 (the contact sensor); the ascent swing from the
//!          CoM-to-foot angle there to θn over c_up ż_lo/g_e
//! apex     the CoM's ż falls through 0
//! ```
//!
//! Every switch is an event or a breakpoint of the integrator, and between
//! them the right-hand side is smooth (the thrust and rotor clamps are
//! continuous kinks, which keep the map differentiable); so the map is as
//! smooth as the SLIP's and differences as well (tested: halving the
//! difference steps changes `A`, `B`, `K` by less than 1e-4 relative).
//!
//! # The apex state
//!
//! The map's state is the CoM's `(z, ẋ)` at the apex, as the controller
//! sees it; the rest of the robot's state is set there to what a settled
//! hop has: the leg at `θn` and at rest length, no body rate, the attitude
//! integral at zero. The sampled closed loop reaches the apex with small
//! leftovers of these (the attitude loop settles in ~0.1 s, the foot's
//! oscillation on the spring faster), which the S2S sees as part of `δ`.

use super::attitude::{allocate, attitude_error, loop_inertia};
use super::model::{self, ix, Inputs, Kinematics, RigidModel, RigidState, N_ERROR};
use super::plant::RigidStart;
use super::{Contact, RigidParamError, RigidParams, StanceAttitude};
use crate::controller::energy::EnergyShaping;
use crate::controller::swing::LegSwing;
use crate::controller::Phase;
use crate::integrate::{
    Direction, EventSpec, IntegrateError, Integrator, Observer, Options, Span, Step, Stop, System,
    MAX_EVENTS,
};
use crate::model::map::{check_step, Apex, ApexMap, MapError, StepReport, PHASE_TIMEOUT};
use crate::model::phases::energy_shaping;
use crate::params::Params;
use nalgebra::{SVector, UnitQuaternion, Vector3};

/// Size of the map's state: the plant's, the attitude integral (3), the
/// rotors' work and the damper's (J).
const NM: usize = model::N + 5;
/// The attitude integral `∫e dt` (rad·s), three components.
const INTEGRAL: usize = model::N;
/// Work of the rotors `∫(F_t u·v_b + τ·ω) dt` (J).
const ROTOR_WORK: usize = model::N + 3;
/// Work of the damper `∫ d ṡ² dt` (J).
const DAMPER_WORK: usize = model::N + 4;

type MapState = SVector<f64, NM>;

/// The rigid plant's closed-loop Poincaré map. Holds the integrator; reuse
/// it for many evaluations.
#[derive(Clone, Debug)]
pub struct RigidMap {
    params: Params,
    model: RigidModel,
    inertia: [f64; 3],
    integrator: Integrator,
    /// Right-hand-side evaluations over every step since the last reset.
    work: usize,
}

/// The controller's laws in continuous time, shared by the phases.
#[derive(Clone, Copy, Debug)]
struct Law<'a> {
    model: &'a RigidModel,
    /// The inertia the attitude loop assumes (kg·m²).
    inertia: [f64; 3],
    energy: EnergyShaping,
}

impl Law<'_> {
    fn rigid(&self) -> &RigidParams {
        &self.model.params
    }

    fn plant(y: &MapState) -> RigidState {
        y.fixed_rows::<{ model::N }>(0).into_owned()
    }

    fn integral(y: &MapState) -> Vector3<f64> {
        Vector3::new(y[INTEGRAL], y[INTEGRAL + 1], y[INTEGRAL + 2])
    }

    /// The CoM's height and vertical velocity (m, m/s).
    fn com_z(&self, k: &Kinematics) -> (f64, f64) {
        let p = self.rigid();
        let m = p.mass();
        let vf = k.foot_velocity();
        (
            (k.body.z * p.body_mass + k.foot.z * p.foot_mass) / m,
            (k.v.z * p.body_mass + vf.z * p.foot_mass) / m,
        )
    }

    /// The PID torque (N·m, body axes) towards `target` turning at `rate`,
    /// and the error `e` (the integral's slope).
    fn pid(
        &self,
        y: &RigidState,
        k: &Kinematics,
        integral: &Vector3<f64>,
        target: &UnitQuaternion<f64>,
        rate: Vector3<f64>,
    ) -> ([f64; 3], Vector3<f64>) {
        let g = self.rigid().attitude;
        let e = attitude_error(&model::attitude(y), target);
        let acc = e * g.kp + (rate - k.w) * g.kd + integral * g.ki;
        let j = self.inertia;
        ([j[0] * acc.x, j[1] * acc.y, j[2] * acc.z], e)
    }

    /// The rotors' wrench for total thrust `thrust` and torque `torque`
    /// after allocation.
    fn inputs(&self, thrust: f64, torque: [f64; 3]) -> Inputs {
        let frame = &self.rigid().airframe;
        let (thrust, torque) = allocate(frame, thrust, torque).wrench(frame);
        Inputs {
            thrust,
            torque,
            force: [0.0; 3],
        }
    }

    /// The integral's slope: `e`, but not outwards at the clamp.
    fn integral_slope(&self, integral: &Vector3<f64>, e: &Vector3<f64>) -> Vector3<f64> {
        let lim = self.rigid().attitude.integral_limit;
        e.zip_map(integral, |e, i| {
            if (i >= lim && e > 0.0) || (i <= -lim && e < 0.0) {
                0.0
            } else {
                e
            }
        })
    }

    /// Writes the full derivative for the accelerations `a` under `input`.
    fn derivative(
        &self,
        y: &RigidState,
        k: &Kinematics,
        a: &model::Nu,
        input: &Inputs,
        di: Vector3<f64>,
        dy: &mut MapState,
    ) {
        let d = self.model.derivative(y, k, a, input.thrust);
        dy.fixed_rows_mut::<{ model::N }>(0).copy_from(&d);
        for i in 0..3 {
            dy[INTEGRAL + i] = di[i];
        }
        let torque = Vector3::from(input.torque);
        dy[ROTOR_WORK] = input.thrust * k.u.dot(&k.v) + torque.dot(&k.w);
        dy[DAMPER_WORK] = self.rigid().d * k.sd * k.sd;
    }
}

/// Flight: the swing, the CLF-QP thrust and the attitude PID.
struct FlightSys<'a> {
    law: Law<'a>,
    swing: LegSwing,
    ascent: bool,
    /// Touchdown is the foot reaching this height (m): the ground, less an
    /// allowance in ascent and after a rebound.
    floor: f64,
}

/// Apex (ascent), touchdown, the body at the ground.
const FLIGHT_EVENTS: [EventSpec; 3] = [
    EventSpec::terminal(Direction::Falling),
    EventSpec::terminal(Direction::Falling),
    EventSpec::terminal(Direction::Falling),
];

/// How far below the ground the foot may go in ascent before it counts as
/// touching down again (m), as in the plant.
const ASCENT_ALLOWANCE: f64 = 1e-9;
/// How far below its height at a rebound the foot may go before it counts
/// as landing again (m), as in the plant.
const REBOUND_ALLOWANCE: f64 = 1e-10;
/// Most rebounds of one touchdown before the map gives up.
const MAX_REBOUNDS: usize = 64;

impl FlightSys<'_> {
    /// The inputs and the integral's slope at `(t, y)`, with the thrust.
    fn control(&self, t: f64, y: &MapState, k: &Kinematics) -> (Inputs, Vector3<f64>) {
        let ry = Law::plant(y);
        let (z, zd) = self.law.com_z(k);
        let (_, cos_theta) = self.swing.sin_cos(t);
        let f = self
            .law
            .energy
            .thrust(z, zd, cos_theta, self.law.energy.f_min);
        let theta = self.swing.angle(t);
        let target = model::attitude_from_px4(0.0, theta, 0.0);
        let rate = Vector3::new(0.0, -self.swing.rate(t), 0.0);
        let integral = Law::integral(y);
        let (torque, e) = self.law.pid(&ry, k, &integral, &target, rate);
        (
            self.law.inputs(f, torque),
            self.law.integral_slope(&integral, &e),
        )
    }
}

impl System<NM> for FlightSys<'_> {
    fn rhs(&self, t: f64, y: &MapState, dy: &mut MapState) {
        let ry = Law::plant(y);
        let k = self.law.model.kinematics(&ry);
        let (input, di) = self.control(t, y, &k);
        match self.law.model.flight_accel(&k, &input) {
            Some(a) => self.law.derivative(&ry, &k, &a, &input, di, dy),
            None => dy.fill(f64::NAN),
        }
    }

    fn events(&self) -> &[EventSpec] {
        &FLIGHT_EVENTS
    }

    fn guards(&self, _t: f64, y: &MapState, g: &mut [f64; MAX_EVENTS]) {
        let ry = Law::plant(y);
        let k = self.law.model.kinematics(&ry);
        g[0] = if self.ascent {
            self.law.com_z(&k).1
        } else {
            1.0
        };
        g[1] = k.foot.z - self.floor;
        g[2] = k.body.z;
    }
}

/// Stance: the foot pinned (eq. 4), thrust `F_min`, the attitude free or
/// tracking the leg.
struct StanceSys<'a> {
    law: Law<'a>,
    pin: Vector3<f64>,
}

/// One evaluation of stance: the state, its kinematics, the accelerations,
/// the ground force (N), the inputs and the integral's slope.
struct StanceAccel {
    y: RigidState,
    k: Kinematics,
    a: model::Nu,
    lambda: Vector3<f64>,
    input: Inputs,
    di: Vector3<f64>,
}

/// Liftoff, the body at the foot's height, peak compression (recorded).
const STANCE_EVENTS: [EventSpec; 3] = [
    EventSpec::terminal(Direction::Falling),
    EventSpec::terminal(Direction::Falling),
    EventSpec::recorded(Direction::Rising),
];

impl StanceSys<'_> {
    fn control(&self, y: &MapState, k: &Kinematics) -> (Inputs, Vector3<f64>) {
        let f_min = self.law.energy.f_min;
        match self.law.model.params.stance_attitude {
            StanceAttitude::Free => (self.law.inputs(f_min, [0.0; 3]), Vector3::zeros()),
            StanceAttitude::Track => {
                let ry = Law::plant(y);
                let (target, rate) = self.leg_target(k);
                let integral = Law::integral(y);
                let (torque, e) = self.law.pid(&ry, k, &integral, &target, rate);
                (
                    self.law.inputs(f_min, torque),
                    self.law.integral_slope(&integral, &e),
                )
            }
        }
    }

    /// The attitude along the CoM-to-foot line and its body rate: the
    /// controller's stance leg command in continuous time.
    fn leg_target(&self, k: &Kinematics) -> (UnitQuaternion<f64>, Vector3<f64>) {
        let p = self.law.rigid();
        let m = p.mass();
        let c = (k.body * p.body_mass + k.foot * p.foot_mass) / m;
        let cv = (k.v * p.body_mass + k.foot_velocity() * p.foot_mass) / m;
        let r = self.pin - c;
        let l = r.norm();
        let rd = -cv;
        let ld = r.dot(&rd) / l;
        let sx = r.x / l;
        let theta = sx.clamp(-1.0, 1.0).asin();
        let theta_dot = (rd.x * l - r.x * ld) / (l * l * theta.cos());
        (
            model::attitude_from_px4(0.0, theta, 0.0),
            Vector3::new(0.0, -theta_dot, 0.0),
        )
    }

    fn accel(&self, y: &MapState) -> Option<StanceAccel> {
        let ry = Law::plant(y);
        let k = self.law.model.kinematics(&ry);
        let (input, di) = self.control(y, &k);
        let (a, lambda) = self.law.model.stance_accel(&k, &input, &self.pin)?;
        Some(StanceAccel {
            y: ry,
            k,
            a,
            lambda,
            input,
            di,
        })
    }
}

impl System<NM> for StanceSys<'_> {
    fn rhs(&self, _t: f64, y: &MapState, dy: &mut MapState) {
        match self.accel(y) {
            Some(s) => self.law.derivative(&s.y, &s.k, &s.a, &s.input, s.di, dy),
            None => dy.fill(f64::NAN),
        }
    }

    fn events(&self) -> &[EventSpec] {
        &STANCE_EVENTS
    }

    fn guards(&self, _t: f64, y: &MapState, g: &mut [f64; MAX_EVENTS]) {
        g[0] = self.accel(y).map_or(f64::NAN, |s| s.lambda.z);
        g[1] = y[ix::P + 2] - self.pin.z;
        g[2] = y[ix::SD];
    }
}

/// The peak thrust over accepted step ends and the shortest leg.
struct Peaks<'a, S> {
    sys: &'a S,
    peak_thrust: f64,
    min_s: f64,
}

impl Observer<NM> for Peaks<'_, FlightSys<'_>> {
    fn step(&mut self, step: &Step<'_, NM>) {
        // The thrust at the step's end is the impulse's slope there (the
        // FSAL evaluation, no extra work); at an event inside the step it
        // is evaluated there.
        let thrust = match step.slope_end() {
            Some(slope) => slope[ix::IMPULSE],
            None => {
                let y = step.y1();
                let k = self.sys.law.model.kinematics(&Law::plant(y));
                self.sys.control(step.t1(), y, &k).0.thrust
            }
        };
        self.peak_thrust = self.peak_thrust.max(thrust);
    }
}

impl Observer<NM> for Peaks<'_, StanceSys<'_>> {
    fn step(&mut self, step: &Step<'_, NM>) {
        self.min_s = self.min_s.min(step.y1()[ix::S]);
    }
    fn event(&mut self, _index: usize, _t: f64, y: &MapState) {
        self.min_s = self.min_s.min(y[ix::S]);
    }
}

impl RigidMap {
    /// The map of the rigid model built on the validated parameters
    /// `params` ([`RigidParams::from_slip`]: its rigid keys, the stance
    /// attitude among them).
    pub fn new(params: &Params) -> Result<RigidMap, RigidParamError> {
        RigidMap::with_model(params, RigidParams::from_slip(params))
    }

    /// The map of the rigid model `rigid` (validated here) under the
    /// controller of `params` (its thrust bounds, CLF, swing).
    pub fn with_model(params: &Params, rigid: RigidParams) -> Result<RigidMap, RigidParamError> {
        rigid.validate()?;
        let mut opts = Options {
            method: rigid.method,
            ..Options::new(rigid.rtol, rigid.atol)
        };
        opts.error_components = N_ERROR;
        Ok(RigidMap {
            params: *params,
            model: RigidModel::new(rigid),
            inertia: loop_inertia(&rigid),
            integrator: Integrator::new(opts),
            work: 0,
        })
    }

    /// Right-hand-side evaluations of every step (failed ones included)
    /// since construction or [`RigidMap::reset_work`].
    pub fn work(&self) -> usize {
        self.work
    }

    /// Clears the work counter.
    pub fn reset_work(&mut self) {
        self.work = 0;
    }

    /// The rigid model.
    pub fn model(&self) -> &RigidModel {
        &self.model
    }

    fn integrate<S: System<NM>, O: Observer<NM>>(
        integrator: &mut Integrator,
        sys: &S,
        t: f64,
        y: MapState,
        breakpoints: &[f64],
        phase: Phase,
        obs: &mut O,
    ) -> Result<crate::integrate::Outcome<NM>, MapError> {
        let span = Span {
            t_end: t + PHASE_TIMEOUT,
            breakpoints,
            h_max: f64::INFINITY,
        };
        let out = integrator
            .solve(sys, t, y, span, obs)
            .map_err(|source: IntegrateError| MapError::Integrate { phase, source })?;
        if out.stop == Stop::End {
            return Err(MapError::PhaseTimeout { phase });
        }
        Ok(out)
    }

    fn run(&mut self, apex: Apex, u: f64, h_d: f64) -> Result<StepReport, MapError> {
        let p = self.params;
        check_step(&p, apex, u, h_d)?;
        let start = RigidStart::new([0.0, 0.0, apex.z], [apex.xd, 0.0, 0.0], [p.theta_n, 0.0]);
        let mut y = MapState::zeros();
        y.fixed_rows_mut::<{ model::N }>(0)
            .copy_from(&start.state(&self.model));
        let law = Law {
            model: &self.model,
            inertia: self.inertia,
            energy: energy_shaping(&p, h_d),
        };
        let integrator = &mut self.integrator;
        let model = &self.model;
        let com = |y: &MapState| model.com(&Law::plant(y));

        // Descent, with the rebounds of a touchdown that cannot stick.
        let swing = LegSwing::descent(&p, apex.z, 0.0, u, 0.0);
        let ends: Vec<f64> = swing.end().into_iter().collect();
        let mut sys = FlightSys {
            law,
            swing,
            ascent: false,
            floor: 0.0,
        };
        let mut t = 0.0;
        let mut peak_thrust = f64::NEG_INFINITY;
        let mut touchdown = None;
        for _ in 0..=MAX_REBOUNDS {
            let mut peaks = Peaks {
                sys: &sys,
                peak_thrust,
                min_s: f64::INFINITY,
            };
            let out = Self::integrate(integrator, &sys, t, y, &ends, Phase::Descent, &mut peaks)?;
            peak_thrust = peaks.peak_thrust;
            (t, y) = (out.t, out.y);
            if out.stop != Stop::Event(1) {
                return Err(MapError::MassHitGround {
                    phase: Phase::Descent,
                    t,
                });
            }
            // The first touchdown's velocity and leg angle are reported.
            touchdown.get_or_insert((com(&y).1, model::attitude(&Law::plant(&y))));
            // The plastic impact (eq. 5), unilateral.
            let mut ry = Law::plant(&y);
            let k = model.kinematics(&ry);
            let impact = model.impact(&k).ok_or(MapError::MassHitGround {
                phase: Phase::Stance,
                t,
            })?;
            RigidModel::set_velocities(&mut ry, &impact.nu);
            y.fixed_rows_mut::<{ model::N }>(0).copy_from(&ry);
            if impact.contact == Contact::Stick {
                break;
            }
            // The foot leaves again: it lands anew from above.
            sys.floor = k.foot.z.min(0.0) - REBOUND_ALLOWANCE;
        }
        let ry = Law::plant(&y);
        if sys.floor != 0.0 && model.kinematics(&ry).foot_velocity().z > 0.0 {
            return Err(MapError::Chatter { t });
        }
        let t_td = t;
        let (v_td, q_td) = touchdown.unwrap_or_default();
        let foot = model.kinematics(&ry).foot;
        let pin = Vector3::new(foot.x, foot.y, 0.0);

        // Stance.
        let sys = StanceSys { law, pin };
        let mut peaks = Peaks {
            sys: &sys,
            peak_thrust: f64::NEG_INFINITY,
            min_s: ry[ix::S],
        };
        let out = Self::integrate(integrator, &sys, t_td, y, &[], Phase::Stance, &mut peaks)?;
        let min_s = peaks.min_s.min(out.y[ix::S]);
        let t_lo = out.t;
        y = out.y;
        if out.stop != Stop::Event(0) {
            return Err(MapError::MassHitGround {
                phase: Phase::Stance,
                t: t_lo,
            });
        }
        peak_thrust = peak_thrust.max(p.f_min);
        let (c_lo, v_lo) = com(&y);
        if v_lo.z <= 0.0 {
            return Err(MapError::NoAscent { zd_lo: v_lo.z });
        }
        let r = pin - c_lo;
        let theta_lo = (r.x / r.norm()).clamp(-1.0, 1.0).asin();
        let s_lo = model.rest_length() - y[ix::S];

        // Ascent.
        let swing = LegSwing::ascent(&p, theta_lo, t_lo, v_lo.z);
        let sys = FlightSys {
            law,
            swing,
            ascent: true,
            floor: -ASCENT_ALLOWANCE,
        };
        let ends: Vec<f64> = swing.end().into_iter().collect();
        let mut peaks = Peaks {
            sys: &sys,
            peak_thrust,
            min_s: f64::INFINITY,
        };
        let out = Self::integrate(integrator, &sys, t_lo, y, &ends, Phase::Ascent, &mut peaks)?;
        let peak_thrust = peaks.peak_thrust;
        let t_apex = out.t;
        y = out.y;
        if out.stop != Stop::Event(0) {
            return Err(MapError::MassHitGround {
                phase: Phase::Ascent,
                t: t_apex,
            });
        }
        let (c, v) = com(&y);
        let max_compression = model.rest_length() - min_s;
        Ok(StepReport {
            z_next: c.z,
            v_next: v.x,
            t_descent: t_td,
            t_stance: t_lo - t_td,
            t_ascent: t_apex - t_lo,
            theta_td: model::leg_angles(&q_td)[0],
            theta_lo,
            foot_x: pin.x,
            v_td: [v_td.x, v_td.z],
            v_lo: [v_lo.x, v_lo.z],
            max_compression,
            stroke_ok: max_compression <= p.s_max,
            s_lo,
            peak_thrust,
            thrust_impulse: y[ix::IMPULSE],
            thrust_work: y[ROTOR_WORK],
            damper_work: y[DAMPER_WORK],
            spring_loss: 0.0,
            step_length: c.x,
            rhs_evals: integrator.stats().rhs_evals,
            method: integrator.options().method,
        })
    }
}

impl ApexMap for RigidMap {
    fn params(&self) -> &Params {
        &self.params
    }

    fn step(&mut self, apex: Apex, u: f64, h_d: f64) -> Result<StepReport, MapError> {
        self.integrator.reset_stats();
        let out = self.run(apex, u, h_d);
        self.work += self.integrator.stats().rhs_evals;
        out
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;
    use crate::model::map::PoincareMap;

    /// As the foot mass and the body's inertia vanish together and the
    /// attitude loop gets faster (poles at −25/sqrt(ε) 1/s, so that the leg
    /// follows its command ever more closely), the closed-loop rigid map
    /// approaches the SLIP's map (docs/model.md §5) at first order in ε.
    #[test]
    fn the_closed_loop_map_approaches_the_slips_as_foot_and_inertia_vanish() {
        let p = Params::pogox();
        let (apex, u, h_d) = (Apex { z: 1.1, xd: 0.5 }, 0.036, 1.1);
        let slip = PoincareMap::new(p).step(apex, u, h_d).unwrap();
        let base = RigidParams::from_slip(&p);
        let mut errors = Vec::new();
        for eps in [1.0, 0.1, 0.01] {
            let r = base.towards_slip(eps);
            let mut map = RigidMap::with_model(&p, r).unwrap();
            let n = map.step(apex, u, h_d).unwrap();
            let err = (n.z_next - slip.z_next)
                .abs()
                .max((n.v_next - slip.v_next).abs());
            eprintln!(
                "eps {eps:e}: z' {:.9} xd' {:.9} (SLIP {:.9} {:.9}) error {err:.3e} evals {}",
                n.z_next, n.v_next, slip.z_next, slip.v_next, n.rhs_evals
            );
            errors.push(err);
        }
        // The full-size robot loses about a tenth of its speed to the
        // impact and the body's inertia...
        assert!(errors[0] > 0.05, "{errors:?}");
        // ...and the error falls about tenfold per tenfold smaller ε.
        for w in errors.windows(2) {
            assert!(w[1] < 0.2 * w[0] && w[1] > 0.02 * w[0], "{errors:?}");
        }
    }
}
