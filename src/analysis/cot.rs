//! Cost of transport: hopping against flying (MODEL.md §11, paper Fig. 5 c).
//!
//! ```text
//! COT = ∫ |F| dt / (L m g)        over a run of T_f (default 10 s),
//!                                 L the forward distance travelled (m)
//! ```
//!
//! Both modes start **from rest** at the target height and are controlled to
//! the same target speed `v_d` for the same time `T_f`, so both are judged
//! over the same time, with the distance each one really covered
//! ([`Start::Cruise`] starts both at `v_d` instead).
//!
//! * **Hopping** ([`hop`]): the closed-loop simulation ([`crate::sim`]) of
//!   the embedded controller against the SLIP, with `F_min = 0` (the paper's
//!   simplification) and `F_max = TWR · m g`, the gains solved on the spot
//!   for that model ([`SpotTable`]). The run starts at the apex `h_d` with
//!   `xd = 0` (or `v_d`) and the target `(h_d, v_d)`. `∫F_t dt` is the
//!   plant's thrust impulse (the command held between ticks).
//! * **Flying** ([`fly`]): a point-mass quadrotor whose thrust vector is
//!   bounded by `|F| ≤ F_max`, with no drag (the paper neglects aerodynamics
//!   at low speed), under [`FlightController`]: a PD altitude loop and a
//!   proportional velocity loop, the thrust vector saturated to the ball
//!   with priority to the vertical component. It runs at the hopping
//!   controller's rate with the command held between ticks, and the point
//!   mass is integrated exactly over each tick (constant acceleration).
//!
//! # Feasibility
//!
//! A mode that does not realise the motion has no COT (`None`; the paper's
//! `∞`), with the reason in [`Infeasible`]:
//!
//! * hopping: it falls; or an apex from the third true apex on
//!   ([`SETTLE_HOPS`] hops of start-up are left out) lies more than
//!   [`HEIGHT_TOL`] = 5 % below `h_d`; or the forward velocity at the last
//!   apex is more than [`SPEED_TOL`] = 5 % off `v_d`;
//! * flying: the altitude leaves `h_d ± 5 %` at any time (at TWR < 1 the
//!   thrust cannot carry the weight); or the forward velocity at the end is
//!   more than 5 % off `v_d` (at TWR = 1 the whole thrust holds the weight
//!   and none is left to accelerate, so the robot hovers in place: `L = 0`).
//!
//! In steady level flight at speed `v` without drag `|F| = m g`, so
//! `COT_fly = m g T / (v T m g) = 1/v`; a start from rest adds the
//! acceleration's transient on top.

use crate::controller::Target;
use crate::params::{ParamError, Params};
use crate::sim::{self, Scenario, ScenarioError, SimError};
use crate::table::spot::SpotTable;
use serde::Serialize;

/// Length of a run `T_f` (s), paper §V-A.
pub const DURATION: f64 = 10.0;
/// Largest shortfall of a hopping apex below `h_d`, and largest altitude
/// error of flight, as a fraction of `h_d` (-).
pub const HEIGHT_TOL: f64 = 0.05;
/// Largest error of the final forward velocity, as a fraction of `v_d` (-).
pub const SPEED_TOL: f64 = 0.05;
/// Hops of start-up whose apexes the height check leaves out: with a start
/// from rest the first touchdown brakes or launches the robot and the
/// energy controller needs a hop to settle.
pub const SETTLE_HOPS: usize = 2;

/// How both modes start.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Start {
    /// At rest at the target height (hovering; at the apex with `xd = 0`).
    #[default]
    Rest,
    /// Already at the target speed (flying level; at the apex with `xd = v_d`).
    Cruise,
}

/// What a COT run asks for.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct CotRequest {
    /// Target height (m): the hopping apex `h_d`, the flight altitude.
    pub h_d: f64,
    /// Target forward speed `v_d` (m/s), > 0.
    pub v_d: f64,
    /// Length of the run `T_f` (s).
    pub duration: f64,
    /// How both modes start.
    pub start: Start,
}

impl CotRequest {
    /// The paper's request: 1 m, 1 m/s, 10 s, from rest.
    pub const PAPER: CotRequest = CotRequest {
        h_d: 1.0,
        v_d: 1.0,
        duration: DURATION,
        start: Start::Rest,
    };
}

/// The flight controller (planar point mass, world frame, `z` up):
///
/// ```text
/// F_z* = m (g + ω² (h_d − z) − 2 ζ ω zd)      PD on altitude, weight fed forward
/// F_x* = m k_v (v_d − xd)                     P on forward velocity
/// F_z  = clamp(F_z*, 0, F_max)                vertical first
/// F_x  = clamp(F_x*, ±sqrt(F_max² − F_z²))    what the ball |F| ≤ F_max leaves
/// ```
///
/// Without drag neither loop needs an integrator: the weight is fed forward
/// exactly, and holding a speed takes no force. The thrust points up
/// (`F_z ≥ 0`): a quadrotor does not fly inverted.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct FlightController {
    /// Natural frequency of the altitude loop `ω` (rad/s), typical 2–8.
    pub omega: f64,
    /// Damping ratio of the altitude loop `ζ` (-), typical 0.7–1.
    pub zeta: f64,
    /// Velocity gain `k_v` (1/s): the inverse time constant of the speed
    /// loop, typical 1–4.
    pub k_v: f64,
    /// Control rate (Hz), the hopping controller's by default.
    pub rate_hz: f64,
}

impl Default for FlightController {
    fn default() -> Self {
        FlightController {
            omega: 4.0,
            zeta: 1.0,
            k_v: 2.0,
            rate_hz: crate::controller::Config::RATE_HZ,
        }
    }
}

/// Why a mode has no COT.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum Infeasible {
    /// The hopper fell.
    #[error("the hopper fell: {0}")]
    Fell(SimError),
    /// No periodic orbit at the target for this thrust bound.
    #[error("no orbit at the target: {0}")]
    NoOrbit(String),
    /// Too short a run to judge the apexes after start-up.
    #[error(
        "only {apexes} apexes in the run: lengthen it to judge the height after {SETTLE_HOPS} hops"
    )]
    TooShort {
        /// True apexes the run had.
        apexes: usize,
    },
    /// A hopping apex after start-up lies more than 5 % below the target.
    #[error("the apex at t = {t:.2} s is {z:.3} m, more than 5% below the target {h_d} m")]
    ApexLow {
        /// When (s).
        t: f64,
        /// Its height (m).
        z: f64,
        /// The target (m).
        h_d: f64,
    },
    /// The flight left the altitude band.
    #[error("cannot hold altitude: {error:.3} m off at t = {t:.2} s (more than 5% of {h_d} m)")]
    AltitudeLost {
        /// When (s).
        t: f64,
        /// The altitude error `z − h_d` (m).
        error: f64,
        /// The target (m).
        h_d: f64,
    },
    /// The forward velocity at the end of the run is off the target.
    #[error(
        "the forward velocity at the end is {speed:.3} m/s, more than 5% off the target {v_d} m/s"
    )]
    SpeedNotReached {
        /// Velocity at the last apex (hopping) or at the end (flying) (m/s).
        speed: f64,
        /// The target (m/s).
        v_d: f64,
    },
}

/// One mode's run.
#[derive(Clone, Debug, PartialEq)]
pub struct ModeRun {
    /// Thrust impulse `∫|F| dt` (N·s).
    pub impulse: f64,
    /// Forward distance `L` (m).
    pub distance: f64,
    /// `COT = impulse / (L m g)` (-), or why the mode is infeasible.
    pub cot: Result<f64, Infeasible>,
}

impl ModeRun {
    /// The COT, `None` where infeasible.
    pub fn cot(&self) -> Option<f64> {
        self.cot.as_ref().ok().copied()
    }
}

/// Both modes at one thrust-to-weight ratio.
#[derive(Clone, Debug, PartialEq)]
pub struct CotPoint {
    /// `TWR = F_max/(m g)` (-).
    pub twr: f64,
    /// `F_max` (N).
    pub f_max: f64,
    /// Hopping.
    pub hop: ModeRun,
    /// Flying.
    pub fly: ModeRun,
}

/// A request that cannot be run.
#[derive(Debug, thiserror::Error)]
pub enum CotError {
    /// A value breaks its rule.
    #[error("{what}: {why}")]
    Invalid {
        /// The option.
        what: &'static str,
        /// What is wrong.
        why: String,
    },
    /// The hopping model (F_min = 0, F_max = TWR m g) is invalid.
    #[error("the hopping model at TWR {twr}: {source}")]
    Params {
        /// The TWR.
        twr: f64,
        /// Why.
        source: ParamError,
    },
    /// The closed-loop scenario was refused.
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
}

fn invalid<T>(what: &'static str, why: String) -> Result<T, CotError> {
    Err(CotError::Invalid { what, why })
}

impl CotRequest {
    /// Checks the request against the model.
    pub fn validate(&self, params: &Params) -> Result<(), CotError> {
        if !(self.h_d.is_finite() && self.h_d > params.l0) {
            return invalid(
                "--height",
                format!(
                    "{:?} m must be above the touchdown height l0 = {} m",
                    self.h_d, params.l0
                ),
            );
        }
        if !(self.v_d.is_finite() && self.v_d > 0.0) {
            return invalid(
                "--vel",
                format!(
                    "{:?} m/s must be > 0: the COT divides by the distance travelled",
                    self.v_d
                ),
            );
        }
        if !(self.duration.is_finite() && self.duration > 0.0 && self.duration <= 1e4) {
            return invalid(
                "--duration",
                format!("{:?} s must be in (0, 1e4]", self.duration),
            );
        }
        Ok(())
    }

    fn start_speed(&self) -> f64 {
        match self.start {
            Start::Rest => 0.0,
            Start::Cruise => self.v_d,
        }
    }
}

fn check_twr(twr: f64) -> Result<(), CotError> {
    if twr.is_finite() && twr > 0.0 && twr <= 1e3 {
        Ok(())
    } else {
        invalid("--twr", format!("{twr:?} must be in (0, 1000]"))
    }
}

/// The COT of a run, or the speed failure.
fn transport(impulse: f64, distance: f64, m: f64, g: f64) -> f64 {
    impulse / (distance * m * g)
}

fn speed_ok(speed: f64, v_d: f64) -> Result<(), Infeasible> {
    if (speed - v_d).abs() <= SPEED_TOL * v_d.abs() {
        Ok(())
    } else {
        Err(Infeasible::SpeedNotReached { speed, v_d })
    }
}

/// The hopping model of the COT: `params` with `F_min = 0` and
/// `F_max = twr · m g`.
pub fn hopping_params(params: &Params, twr: f64) -> Result<Params, CotError> {
    check_twr(twr)?;
    let p = Params {
        f_min: 0.0,
        f_max: twr * params.m * params.g,
        ..*params
    };
    p.validate()
        .map_err(|source| CotError::Params { twr, source })?;
    Ok(p)
}

/// Hopping at `twr`: the closed loop of [`crate::sim`] on the model of
/// [`hopping_params`], gains solved on the spot.
pub fn hop(params: &Params, request: &CotRequest, twr: f64) -> Result<ModeRun, CotError> {
    request.validate(params)?;
    let p = hopping_params(params, twr)?;
    let spot = SpotTable::solve(&p, &[request.h_d], &[request.v_d]);
    let scenario = hop_scenario(request);
    let no_orbit = |why: String| ModeRun {
        impulse: 0.0,
        distance: 0.0,
        cot: Err(Infeasible::NoOrbit(why)),
    };
    if let Some((_, _, why)) = spot
        .failures
        .iter()
        .find(|(h, v, _)| (h - request.h_d).abs() < 1e-9 && (v - request.v_d).abs() < 1e-9)
    {
        return Ok(no_orbit(why.clone()));
    }
    let gains = match spot.gains() {
        Ok(g) => g,
        Err(e) => return Ok(no_orbit(e.to_string())),
    };
    let r = sim::run(&p, p.controller(), gains, &scenario)?;
    Ok(judge_hop(&r, request, &p))
}

/// The closed-loop scenario of a hopping run.
pub fn hop_scenario(request: &CotRequest) -> Scenario {
    let target = Target {
        h_d: request.h_d,
        v_x: request.v_d,
        v_y: 0.0,
    };
    let mut s = Scenario::new(request.duration, target);
    s.start_velocity = [request.start_speed(), 0.0];
    s
}

/// The COT of a finished hopping run, or why it is infeasible.
pub fn judge_hop(r: &sim::SimResult, request: &CotRequest, p: &Params) -> ModeRun {
    let impulse = r.impulse;
    let distance = r.distance[0];
    let cot = (|| {
        if let Some(e) = r.failure {
            return Err(Infeasible::Fell(e));
        }
        let settled = r.apexes.get(SETTLE_HOPS..).unwrap_or(&[]);
        let Some(last) = settled.last() else {
            return Err(Infeasible::TooShort {
                apexes: r.apexes.len(),
            });
        };
        if let Some(a) = settled
            .iter()
            .find(|a| a.z < (1.0 - HEIGHT_TOL) * request.h_d)
        {
            return Err(Infeasible::ApexLow {
                t: a.t,
                z: a.z,
                h_d: request.h_d,
            });
        }
        speed_ok(last.vx, request.v_d)?;
        Ok(transport(impulse, distance, p.m, p.g))
    })();
    ModeRun {
        impulse,
        distance,
        cot,
    }
}

/// The state of the flying point mass.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct FlightState {
    /// Time (s).
    pub t: f64,
    /// Forward position (m).
    pub x: f64,
    /// Altitude (m).
    pub z: f64,
    /// Forward velocity (m/s).
    pub xd: f64,
    /// Vertical velocity (m/s).
    pub zd: f64,
    /// Thrust impulse so far `∫|F| dt` (N·s).
    pub impulse: f64,
}

/// The flying point mass.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct PointMass {
    /// Mass `m` (kg).
    pub m: f64,
    /// Gravity `g` (m/s²).
    pub g: f64,
    /// Bound on the thrust vector `|F| ≤ F_max` (N).
    pub f_max: f64,
}

/// A finished flight.
#[derive(Clone, Debug, PartialEq)]
pub struct Flight {
    /// The state at the end.
    pub end: FlightState,
    /// The largest altitude error `z − h_d` in magnitude (m), with its sign,
    /// and when (s).
    pub worst_altitude: (f64, f64),
    /// When and how far (`z − h_d`, m) the altitude first left
    /// `h_d ± band`; the flight ends there.
    pub left_band: Option<(f64, f64)>,
    /// Ticks whose vertical demand exceeded `F_max`.
    pub vertical_saturated: usize,
    /// Ticks.
    pub ticks: usize,
    /// The thrust vector `(F_x, F_z)` (N) of each tick.
    pub thrust: Vec<[f64; 2]>,
}

impl FlightController {
    /// Checks the gains.
    pub fn validate(&self) -> Result<(), CotError> {
        for (what, v) in [
            ("omega", self.omega),
            ("zeta", self.zeta),
            ("k_v", self.k_v),
            ("rate_hz", self.rate_hz),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return invalid("flight controller", format!("{what} = {v:?} must be > 0"));
            }
        }
        Ok(())
    }

    /// The thrust vector `(F_x, F_z)` (N) for state `s`, saturated to
    /// `|F| ≤ f_max` vertical first; and whether the vertical demand
    /// exceeded `f_max`.
    pub fn thrust(
        &self,
        s: &FlightState,
        target: (f64, f64),
        body: &PointMass,
    ) -> ([f64; 2], bool) {
        let (h_d, v_d) = target;
        let PointMass { m, g, f_max } = *body;
        let w = self.omega;
        let fz_star = m * (g + w * w * (h_d - s.z) - 2.0 * self.zeta * w * s.zd);
        let fx_star = m * self.k_v * (v_d - s.xd);
        let fz = fz_star.clamp(0.0, f_max);
        let room = (f_max * f_max - fz * fz).max(0.0).sqrt();
        ([fx_star.clamp(-room, room), fz], fz_star > f_max)
    }

    /// Flies the point mass `body` for `duration` (s) from `start` towards altitude
    /// `h_d` (m) and forward speed `v_d` (m/s). Exact for piecewise-constant
    /// thrust; the altitude error is checked at its extremum inside each
    /// tick too. The flight ends early when the altitude leaves
    /// `h_d ± band` (m) (it would crash), at the tick where it did.
    pub fn fly(
        &self,
        body: &PointMass,
        start: FlightState,
        target: (f64, f64),
        duration: f64,
        band: f64,
    ) -> Flight {
        let dt = 1.0 / self.rate_hz;
        let n = (duration / dt - 1e-9).ceil().max(1.0) as usize;
        let mut s = start;
        let mut out = Flight {
            end: s,
            worst_altitude: (s.z - target.0, s.t),
            left_band: None,
            vertical_saturated: 0,
            ticks: n,
            thrust: Vec::with_capacity(n),
        };
        let t0 = s.t;
        for k in 0..n {
            let h = ((k + 1) as f64 * dt).min(duration) - k as f64 * dt;
            let (f, saturated) = self.thrust(&s, target, body);
            out.vertical_saturated += saturated as usize;
            out.thrust.push(f);
            let (ax, az) = (f[0] / body.m, f[1] / body.m - body.g);
            // Extremum of z inside the tick, where zd + az τ = 0.
            if az != 0.0 {
                let tau = -s.zd / az;
                if tau > 0.0 && tau < h {
                    let z = s.z + s.zd * tau + 0.5 * az * tau * tau;
                    if (z - target.0).abs() > out.worst_altitude.0.abs() {
                        out.worst_altitude = (z - target.0, s.t + tau);
                    }
                }
            }
            s.impulse += f[0].hypot(f[1]) * h;
            s.x += s.xd * h + 0.5 * ax * h * h;
            s.z += s.zd * h + 0.5 * az * h * h;
            s.xd += ax * h;
            s.zd += az * h;
            s.t = t0 + ((k + 1) as f64 * dt).min(duration);
            if (s.z - target.0).abs() > out.worst_altitude.0.abs() {
                out.worst_altitude = (s.z - target.0, s.t);
            }
            if out.worst_altitude.0.abs() > band {
                out.left_band = Some(out.worst_altitude);
                out.ticks = k + 1;
                break;
            }
        }
        out.end = s;
        out
    }
}

/// Flying at `twr` under `ctl`: the point mass of `params.m`, `|F| ≤ twr m g`.
pub fn fly(
    params: &Params,
    request: &CotRequest,
    twr: f64,
    ctl: &FlightController,
) -> Result<(ModeRun, Flight), CotError> {
    request.validate(params)?;
    check_twr(twr)?;
    ctl.validate()?;
    let (m, g) = (params.m, params.g);
    let start = FlightState {
        z: request.h_d,
        xd: request.start_speed(),
        ..FlightState::default()
    };
    let body = PointMass {
        m,
        g,
        f_max: twr * m * g,
    };
    let flight = ctl.fly(
        &body,
        start,
        (request.h_d, request.v_d),
        request.duration,
        HEIGHT_TOL * request.h_d,
    );
    let end = flight.end;
    let distance = end.x - start.x;
    let cot = if let Some((error, t)) = flight.left_band {
        Err(Infeasible::AltitudeLost {
            t,
            error,
            h_d: request.h_d,
        })
    } else {
        speed_ok(end.xd, request.v_d).map(|()| transport(end.impulse, distance, m, g))
    };
    Ok((
        ModeRun {
            impulse: end.impulse,
            distance,
            cot,
        },
        flight,
    ))
}

/// Both modes at every TWR of `twrs`, in parallel (rayon); the result does
/// not depend on the number of threads. `progress` is called with the
/// number of TWR values done so far, from any thread.
pub fn sweep(
    params: &Params,
    request: &CotRequest,
    twrs: &[f64],
    ctl: &FlightController,
    progress: &(dyn Fn(usize) + Sync),
) -> Result<Vec<CotPoint>, CotError> {
    use rayon::prelude::*;
    use std::sync::atomic::{AtomicUsize, Ordering};
    request.validate(params)?;
    ctl.validate()?;
    for &t in twrs {
        check_twr(t)?;
        hopping_params(params, t)?;
    }
    let done = AtomicUsize::new(0);
    twrs.par_iter()
        .map(|&twr| {
            let hop = hop(params, request, twr)?;
            let (fly, _) = fly(params, request, twr, ctl)?;
            progress(done.fetch_add(1, Ordering::Relaxed) + 1);
            Ok(CotPoint {
                twr,
                f_max: twr * params.m * params.g,
                hop,
                fly,
            })
        })
        .collect()
}

/// The header of [`csv_row`].
pub const CSV_HEADER: &str =
    "twr,f_max,cot_hop,impulse_hop,distance_hop,cot_fly,impulse_fly,distance_fly,why_hop,why_fly";

/// One CSV row: infeasible COTs empty, with the reason quoted.
pub fn csv_row(p: &CotPoint) -> String {
    let num = |x: Option<f64>| x.map_or_else(String::new, |v| format!("{v:?}"));
    let why = |m: &ModeRun| match &m.cot {
        Ok(_) => String::new(),
        Err(e) => format!("\"{}\"", e.to_string().replace('"', "'")),
    };
    format!(
        "{:?},{:?},{},{:?},{:?},{},{:?},{:?},{},{}",
        p.twr,
        p.f_max,
        num(p.hop.cot()),
        p.hop.impulse,
        p.hop.distance,
        num(p.fly.cot()),
        p.fly.impulse,
        p.fly.distance,
        why(&p.hop),
        why(&p.fly)
    )
}

/// What `--json` prints for one TWR: `null` where infeasible.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct CotJson {
    /// `F_max/(m g)` (-).
    pub twr: f64,
    /// Hopping COT (-).
    pub cot_hop: Option<f64>,
    /// Flying COT (-).
    pub cot_fly: Option<f64>,
}

impl From<&CotPoint> for CotJson {
    fn from(p: &CotPoint) -> Self {
        CotJson {
            twr: p.twr,
            cot_hop: p.hop.cot(),
            cot_fly: p.fly.cot(),
        }
    }
}
