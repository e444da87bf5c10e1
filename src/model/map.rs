//! The apex-to-apex Poincaré map (docs/model.md §5).
//!
//! ```text
//! (z_{k+1}, xd_{k+1}) = P(z_k, xd_k, u_k; h_d)
//! ```
//!
//! One step runs descent (leg swinging to the touchdown command `u_k`),
//! stance and ascent through the one integrator, the phases handing the
//! state on at their events. Time starts at 0 at apex `k`, `x` at 0.

use crate::integrate::{IntegrateError, Integrator, Observer, Options, Span, State, Step, Stop};
use crate::model::phases::{
    ix, Flight, LegSwing, Phase, Stance, GROUND, N, N_MECHANICS, PEAK_COMPRESSION,
};
use crate::model::switching::{flight_h_max, integrate_flight, OnChatter};
use crate::number::Sig;
use crate::params::Params;
use crate::ErrorClass;
use serde::Serialize;

/// A phase that runs longer than this has failed (docs/model.md §3) (s).
pub const PHASE_TIMEOUT: f64 = 10.0;

/// Largest integration step in ascent (s) when `F_max ≥ m g`, where the
/// thrust can lift the body again and the apex guard `zd` need not be
/// monotone. Descent takes no cap (its touchdown guard's curvature bound
/// searches every step where a crossing could hide), nor does ascent with
/// `F_max < m g` (see `model::switching`).
pub const FLIGHT_H_MAX: f64 = 0.02;

/// An apex state: height and horizontal velocity (`zd = 0`; `x` is cyclic).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Apex {
    /// Apex height `z` (m).
    pub z: f64,
    /// Horizontal velocity `xd` (m/s).
    pub xd: f64,
}

/// Why one step of the map failed.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
pub enum MapError {
    /// A map input is NaN or infinite.
    #[error("map input `{name}` is not finite ({value:?})")]
    NonFiniteInput { name: &'static str, value: f64 },
    /// The touchdown command puts the foot at or beyond horizontal.
    #[error("touchdown angle {u:?} rad is not within (−π/2, π/2)")]
    AngleOutOfRange { u: f64 },
    /// The apex is at or below the touchdown height: the foot would start in
    /// the ground (at the apex angle or the touchdown command, the higher).
    /// Both print in full: they may differ in the last digits only.
    #[error(
        "apex height {z:?} m is at or below the touchdown height {z_td:?} m (l0 cos θ at the apex \
         or at touchdown): the foot would start in the ground"
    )]
    ApexBelowTouchdown { z: f64, z_td: f64 },
    /// The mass itself reached the ground.
    #[error("the mass reached the ground in {phase} at t = {} s", Sig(*t))]
    MassHitGround { phase: Phase, t: f64 },
    /// The robot leaves the ground moving down or not at all.
    #[error("liftoff with vertical velocity {} m/s ≤ 0: no ascent", Sig(*zd_lo))]
    NoAscent { zd_lo: f64 },
    /// A touchdown that does not stick after many rebounds (a plant with a
    /// foot mass only).
    #[error(
        "the foot rebounded more than 64 times at the touchdown at t = {} s without sticking",
        Sig(*t)
    )]
    Chatter { t: f64 },
    /// A phase lasted longer than [`PHASE_TIMEOUT`].
    #[error("{phase} lasted longer than {PHASE_TIMEOUT} s")]
    PhaseTimeout { phase: Phase },
    /// The QP thrust crossed its bounds more than
    /// [`MAX_SWITCHES`](crate::model::MAX_SWITCHES) times in
    /// one phase of the exact derivative's integration.
    #[error(
        "the thrust switched between its bounds more than {} times in {phase} (last at t = {t:?} \
         s): the exact Jacobian cannot stop at every switch; use --jacobian fd",
        crate::model::MAX_SWITCHES
    )]
    SwitchChatter { phase: Phase, t: f64 },
    /// The integrator failed.
    #[error("integration failed in {phase}: {source}")]
    Integrate {
        phase: Phase,
        #[source]
        source: IntegrateError,
    },
}

/// Inputs that are not finite, an angle at or beyond horizontal and an
/// apex whose foot starts in the ground are input; a step that fails on
/// valid inputs (the mass on the ground, no ascent, a phase that does not
/// end, the integrator) is not.
impl ErrorClass for MapError {
    fn is_input(&self) -> bool {
        match self {
            MapError::NonFiniteInput { .. }
            | MapError::AngleOutOfRange { .. }
            | MapError::ApexBelowTouchdown { .. } => true,
            MapError::MassHitGround { .. }
            | MapError::NoAscent { .. }
            | MapError::PhaseTimeout { .. }
            | MapError::Chatter { .. }
            | MapError::SwitchChatter { .. }
            | MapError::Integrate { .. } => false,
        }
    }
}

/// Everything one evaluation of the map reports (docs/model.md §5). Times are
/// from apex `k`; positions are relative to the apex `x`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct StepReport {
    /// Next apex height (m).
    pub z_next: f64,
    /// Next apex horizontal velocity (m/s).
    pub v_next: f64,
    /// Duration of descent (s).
    pub t_descent: f64,
    /// Duration of stance (s).
    pub t_stance: f64,
    /// Duration of ascent (s).
    pub t_ascent: f64,
    /// Leg angle at touchdown (rad).
    pub theta_td: f64,
    /// Leg angle at liftoff (rad).
    pub theta_lo: f64,
    /// Foot position `x_f` (m).
    pub foot_x: f64,
    /// Velocity at touchdown `(xd, zd)` (m/s).
    pub v_td: [f64; 2],
    /// Velocity at liftoff `(xd, zd)` (m/s).
    pub v_lo: [f64; 2],
    /// Peak leg compression `l0 − min l` (m).
    pub max_compression: f64,
    /// Whether the peak compression stays within the stroke `s_max`.
    pub stroke_ok: bool,
    /// Compression left in the leg at liftoff `s_lo` (m).
    pub s_lo: f64,
    /// Peak thrust, over the ends of every accepted step (N).
    pub peak_thrust: f64,
    /// Thrust impulse `∫ F_t dt` over the step (N·s).
    pub thrust_impulse: f64,
    /// Work done by the thrust (J).
    pub thrust_work: f64,
    /// Energy dissipated by the damper (J).
    pub damper_work: f64,
    /// Spring energy lost with the massless leg at liftoff `½ k s_lo²` (J).
    pub spring_loss: f64,
    /// Horizontal distance from apex to apex (m).
    pub step_length: f64,
    /// Right-hand-side evaluations.
    pub rhs_evals: usize,
    /// The integrator's pair that made them.
    pub method: crate::integrate::Method,
}

impl StepReport {
    /// The next apex.
    pub fn apex(&self) -> Apex {
        Apex {
            z: self.z_next,
            xd: self.v_next,
        }
    }
}

/// An apex-to-apex map `P(z, xd, u; h_d)` that the orbit solver and the
/// S2S linearisation work on ([`crate::solve`]): the SLIP's
/// [`PoincareMap`] (docs/model.md §5), or the closed-loop map of another
/// plant with the controller in the loop (docs/model.md §12, e.g.
/// [`RigidMap`](crate::rigid::RigidMap)).
pub trait ApexMap {
    /// The model's parameters (the orbit solver reads `l0`, `f_max`,
    /// `s_max` and the conservative check from them).
    fn params(&self) -> &Params;
    /// One step from `apex` with touchdown command `u` (rad) towards the
    /// desired apex height `h_d` (m), on flat ground at height 0, with the
    /// full report.
    fn step(&mut self, apex: Apex, u: f64, h_d: f64) -> Result<StepReport, MapError>;
    /// The next apex (the report's integrals and peaks may be NaN); the
    /// same trajectory as [`ApexMap::step`].
    fn next_apex(&mut self, apex: Apex, u: f64, h_d: f64) -> Result<StepReport, MapError> {
        self.step(apex, u, h_d)
    }
    /// The energy a periodic step fails to balance (J): work in less work
    /// out and losses, zero for an exact orbit; `None` when the report does
    /// not hold every term (the default).
    fn energy_imbalance(&self, _step: &StepReport) -> Option<f64> {
        None
    }
}

impl ApexMap for PoincareMap {
    fn params(&self) -> &Params {
        PoincareMap::params(self)
    }
    fn step(&mut self, apex: Apex, u: f64, h_d: f64) -> Result<StepReport, MapError> {
        PoincareMap::step(self, apex, u, h_d)
    }
    fn next_apex(&mut self, apex: Apex, u: f64, h_d: f64) -> Result<StepReport, MapError> {
        PoincareMap::next_apex(self, apex, u, h_d)
    }
    /// `thrust_work − damper_work − spring_loss`: on a periodic orbit the
    /// thrust's work goes to the damper and the massless leg's lost spring
    /// energy (docs/model.md §5).
    fn energy_imbalance(&self, step: &StepReport) -> Option<f64> {
        Some(step.thrust_work - step.damper_work - step.spring_loss)
    }
}

/// The checks of one step's inputs every plant's map makes, on flat ground
/// at height 0: finite inputs, a touchdown angle within (−π/2, π/2), and an
/// apex above the touchdown height (the foot clears the ground at the apex,
/// leg at θn or at `u` when held, and at the touchdown command).
pub(crate) fn check_step(p: &Params, apex: Apex, u: f64, h_d: f64) -> Result<(), MapError> {
    for (name, value) in [("z", apex.z), ("xd", apex.xd), ("u", u), ("h_d", h_d)] {
        if !value.is_finite() {
            return Err(MapError::NonFiniteInput { name, value });
        }
    }
    if u.abs() >= core::f64::consts::FRAC_PI_2 {
        return Err(MapError::AngleOutOfRange { u });
    }
    let leg = LegSwing::descent(p, apex.z, 0.0, u, 0.0);
    let z_td = p.l0 * u.cos().max(leg.angle(0.0).cos());
    if apex.z <= z_td {
        return Err(MapError::ApexBelowTouchdown { z: apex.z, z_td });
    }
    Ok(())
}

/// The Poincaré map of one model. Holds the integrator; reuse it for many
/// evaluations.
#[derive(Clone, Debug)]
pub struct PoincareMap {
    params: Params,
    integrator: Integrator,
    /// Right-hand-side evaluations over every step since the last reset.
    work: usize,
}

/// Receives the accepted steps of every phase, e.g. to sample the
/// trajectory; `()` receives nothing.
pub trait Recorder {
    /// One accepted step of a flight phase.
    fn flight<const M: usize>(&mut self, _sys: &Flight, _step: &Step<'_, M>) {}
    /// One accepted step of stance.
    fn stance<const M: usize>(&mut self, _sys: &Stance, _step: &Step<'_, M>) {}
}

impl Recorder for () {}

/// Tracks the peak thrust over accepted steps and the peak compression,
/// and passes each step on to a [`Recorder`]. Only for the full report
/// (`M = N`): the fast path keeps no peaks.
struct Peaks<'a, S, R> {
    sys: &'a S,
    peak_thrust: f64,
    min_length: f64,
    rec: &'a mut R,
}

impl<const M: usize, R: Recorder> Observer<M> for Peaks<'_, Flight, R> {
    fn step(&mut self, step: &Step<'_, M>) {
        self.rec.flight(self.sys, step);
        if M > N_MECHANICS {
            // The thrust at the step's end is the impulse's slope there
            // (the FSAL evaluation), no extra work; at an event inside the
            // step it is evaluated there.
            // (The slope is the branch's thrust, which past a switch may
            // overshoot its bound by the event tolerance: clamped.)
            let f = match step.slope_end() {
                Some(slope) => slope[ix::IMPULSE].min(self.sys.energy.f_max),
                None => self.sys.thrust(step.t1(), step.y1()),
            };
            self.peak_thrust = self.peak_thrust.max(f);
        }
    }
}

impl<const M: usize, R: Recorder> Observer<M> for Peaks<'_, Stance, R> {
    fn step(&mut self, step: &Step<'_, M>) {
        self.rec.stance(self.sys, step);
        if M > N_MECHANICS {
            let l = self.sys.leg(step.y1()).length;
            self.min_length = self.min_length.min(l);
        }
    }
    fn event(&mut self, index: usize, _t: f64, y: &State<M>) {
        if index == PEAK_COMPRESSION {
            self.min_length = self.min_length.min(self.sys.leg(y).length);
        }
    }
}

impl PoincareMap {
    /// The map of a validated parameter set, integrated at its tolerances.
    pub fn new(params: Params) -> PoincareMap {
        PoincareMap {
            params,
            integrator: Integrator::new(Options {
                error_components: crate::model::phases::N_MECHANICS,
                ..params.integrator_options()
            }),
            work: 0,
        }
    }

    /// The parameters.
    pub fn params(&self) -> &Params {
        &self.params
    }

    /// Right-hand-side evaluations of every step (failed ones included)
    /// since construction or [`PoincareMap::reset_work`].
    pub fn work(&self) -> usize {
        self.work
    }

    /// Clears the work counter.
    pub fn reset_work(&mut self) {
        self.work = 0;
    }

    /// Counts `rhs_evals` more evaluations (the exact derivative's
    /// integration runs beside the map's own).
    pub(crate) fn add_work(&mut self, rhs_evals: usize) {
        self.work += rhs_evals;
    }

    /// One step from `apex` with touchdown command `u` (rad) towards the
    /// desired apex height `h_d` (m), on flat ground at height 0, with the
    /// full report.
    pub fn step(&mut self, apex: Apex, u: f64, h_d: f64) -> Result<StepReport, MapError> {
        self.run::<N, ()>(apex, u, h_d, &mut ())
    }

    /// [`PoincareMap::step`], with every accepted step handed to `rec` as
    /// well (the same trajectory).
    pub fn step_recorded<R: Recorder>(
        &mut self,
        apex: Apex,
        u: f64,
        h_d: f64,
        rec: &mut R,
    ) -> Result<StepReport, MapError> {
        self.run::<N, R>(apex, u, h_d, rec)
    }

    /// The next apex alone: the same trajectory as [`PoincareMap::step`]
    /// (the quadratures it leaves out take no part in step-size control),
    /// cheaper; the report's integrals and peaks are NaN.
    pub fn next_apex(&mut self, apex: Apex, u: f64, h_d: f64) -> Result<StepReport, MapError> {
        self.run::<N_MECHANICS, ()>(apex, u, h_d, &mut ())
    }

    fn run<const M: usize, R: Recorder>(
        &mut self,
        apex: Apex,
        u: f64,
        h_d: f64,
        rec: &mut R,
    ) -> Result<StepReport, MapError> {
        self.integrator.reset_stats();
        let out = self.run_phases::<M, R>(apex, u, h_d, rec);
        self.work += self.integrator.stats().rhs_evals;
        out
    }

    fn run_phases<const M: usize, R: Recorder>(
        &mut self,
        apex: Apex,
        u: f64,
        h_d: f64,
        rec: &mut R,
    ) -> Result<StepReport, MapError> {
        let p = self.params;
        let z_g = 0.0;
        check_step(&p, apex, u, h_d)?;
        let leg = LegSwing::descent(&p, apex.z, 0.0, u, z_g);
        let mut y = State::<M>::zeros();
        y[ix::Z] = apex.z;
        y[ix::XD] = apex.xd;

        // Descent.
        let descent = Flight::new(&p, Phase::Descent, leg, h_d, z_g);
        let mut peaks = Peaks {
            sys: &descent,
            peak_thrust: descent.thrust(0.0, &y),
            min_length: f64::INFINITY,
            rec: &mut *rec,
        };
        let (t_td, y_td) = integrate_flight(
            &mut self.integrator,
            &descent,
            0.0,
            y,
            leg.end(),
            flight_h_max(&descent),
            OnChatter::Clamp,
            &mut peaks,
        )?;
        let mut peak_thrust = peaks.peak_thrust;
        let theta_td = leg.angle(t_td);

        // Stance.
        let foot = [y_td[ix::X] + p.l0 * theta_td.sin(), z_g];
        let stance = Stance::new(&p, foot);
        let mut peaks = Peaks {
            sys: &stance,
            peak_thrust: 0.0,
            min_length: stance.leg(&y_td).length,
            rec: &mut *rec,
        };
        let (t_lo, y_lo) = self.stance(&stance, t_td, y_td, &mut peaks)?;
        let min_length = peaks.min_length;
        let leg_lo = stance.leg(&y_lo);
        let theta_lo = stance.angle(&y_lo);
        let zd_lo = y_lo[ix::ZD];
        if zd_lo <= 0.0 {
            return Err(MapError::NoAscent { zd_lo });
        }

        // Ascent.
        let leg = LegSwing::ascent(&p, theta_lo, t_lo, zd_lo);
        let ascent = Flight::new(&p, Phase::Ascent, leg, h_d, z_g);
        let mut peaks = Peaks {
            sys: &ascent,
            peak_thrust: ascent.thrust(t_lo, &y_lo),
            min_length: f64::INFINITY,
            rec: &mut *rec,
        };
        let (t_ap, y_ap) = integrate_flight(
            &mut self.integrator,
            &ascent,
            t_lo,
            y_lo,
            leg.end(),
            flight_h_max(&ascent),
            OnChatter::Clamp,
            &mut peaks,
        )?;
        peak_thrust = peak_thrust.max(peaks.peak_thrust).max(p.f_min);

        let max_compression = p.l0 - min_length;
        let full = M > N_MECHANICS;
        let quadrature = |i: usize| if full { y_ap[i] } else { f64::NAN };
        let (peak_thrust, max_compression) = if full {
            (peak_thrust, max_compression)
        } else {
            (f64::NAN, f64::NAN)
        };
        let s_lo = p.l0 - leg_lo.length;
        Ok(StepReport {
            z_next: y_ap[ix::Z],
            v_next: y_ap[ix::XD],
            t_descent: t_td,
            t_stance: t_lo - t_td,
            t_ascent: t_ap - t_lo,
            theta_td,
            theta_lo,
            foot_x: foot[0],
            v_td: [y_td[ix::XD], y_td[ix::ZD]],
            v_lo: [y_lo[ix::XD], y_lo[ix::ZD]],
            max_compression,
            stroke_ok: !full || max_compression <= p.s_max,
            s_lo,
            peak_thrust,
            thrust_impulse: quadrature(ix::IMPULSE),
            thrust_work: quadrature(ix::THRUST_WORK),
            damper_work: quadrature(ix::DAMPER_WORK),
            spring_loss: 0.5 * p.k * s_lo * s_lo,
            step_length: y_ap[ix::X],
            rhs_evals: self.integrator.stats().rhs_evals,
            method: self.integrator.options().method,
        })
    }

    /// Integrates stance from `(t0, y0)` to liftoff.
    fn stance<const M: usize, O>(
        &mut self,
        sys: &Stance,
        t0: f64,
        y0: State<M>,
        observer: &mut O,
    ) -> Result<(f64, State<M>), MapError>
    where
        O: Observer<M>,
    {
        let phase = Phase::Stance;
        let span = Span {
            t_end: t0 + PHASE_TIMEOUT,
            breakpoints: &[],
            h_max: f64::INFINITY,
        };
        let out = self
            .integrator
            .solve(sys, t0, y0, span, observer)
            .map_err(|source| MapError::Integrate { phase, source })?;
        match out.stop {
            Stop::Event(GROUND) => Err(MapError::MassHitGround { phase, t: out.t }),
            Stop::Event(_) => Ok((out.t, out.y)),
            Stop::End => Err(MapError::PhaseTimeout { phase }),
        }
    }
}
