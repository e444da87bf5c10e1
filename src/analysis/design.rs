//! Vertical hopping design analysis (MODEL.md §10, paper Fig. 5 a, b): how
//! much bang-bang thrust a periodic vertical hop needs, in closed form.
//!
//! The mass hops straight up and down (θ = 0) on a massless spring-damper
//! leg of rest length `l0`, its foot at `z = 0`. The thrust is `F_lo` while
//! the mass descends (`zd < 0`) and `F_hi` while it ascends (`zd > 0`), so
//! one hop from an apex at height `h` is four phases, each linear with
//! constant forcing:
//!
//! ```text
//! descent      m zdd = F_lo − m g                        apex h → touchdown z = l0
//! compression  m zdd = k (l0 − z) − d zd + F_lo − m g    touchdown → bottom, zd = 0
//! extension    m zdd = k (l0 − z) − d zd + F_hi − m g    bottom → liftoff, F_s = 0
//! ascent       m zdd = F_hi − m g                        liftoff → apex h'
//! F_s = k (l0 − z) − d zd        (leg force; the ground can only push)
//! ```
//!
//! Flight is a parabola. In stance, with `y = z − z_eq`,
//! `z_eq = l0 + (F − m g)/k`, `σ = d/(2m)`, `ω0² = k/m`, `κ = ω0² − σ²`:
//!
//! ```text
//! y'' + 2σ y' + ω0² y = 0,   y(0) = y0, y'(0) = v0
//! y(t)  = e^{−σt} [ y0 C(t) + (v0 + σ y0) S(t) ]
//! y'(t) = e^{−σt} [ v0 C(t) − (ω0² y0 + σ v0) S(t) ]
//! underdamped  κ > 0:  C = cos ωd t,   S = sin(ωd t)/ωd,   ωd = √κ
//! critical     κ = 0:  C = 1,          S = t
//! overdamped   κ < 0:  C = cosh μ t,   S = sinh(μ t)/μ,    μ = √−κ
//! ```
//!
//! The three cases are one formula, continuous in `κ` ([`Oscillator`]).
//! Touchdown and apex are roots of quadratics, solved exactly. The bottom
//! (`zd` rises to 0) and liftoff (`F_s` falls to 0) are the first falling
//! zero of a function of the form `c + e^{−σt}(a C + b S)`
//! ([`Transient`]); its extrema are known in closed form, which brackets
//! the first zero (or proves there is none), and [`brent`] refines it to a
//! few ulp. The periodic condition `h' = h` is solved for `F_hi` by
//! [`brent`] too: `h'` rises monotonically with `F_hi` and grows without
//! bound as `F_hi → m g`.
//!
//! Over one hop, with `z_b` the bottom and `s_lo = l0 − z_lo` the
//! compression the massless leg keeps at liftoff,
//!
//! ```text
//! m g (h' − h) = W_thrust − D − ½ k s_lo²,    W_thrust = F_hi (h' − z_b) − F_lo (h − z_b)
//! ```
//!
//! where `D = ∫ d zd² dt` is the damper's dissipation; on a periodic hop
//! the thrust's work pays exactly for the damper and the spring energy lost.

use crate::params::Params;
use crate::solve::brent::{brent, RootError};
use serde::Serialize;

/// The vertical hopper of the design analysis, in SI units.
///
/// Fields are public; every method validates them first (see
/// [`VerticalHop::validate`]) and refuses bad ones with
/// [`DesignError::Invalid`].
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct VerticalHop {
    /// Total mass `m` (kg). Must be > 0.
    pub m: f64,
    /// Gravity `g` (m/s²). Must be > 0.
    pub g: f64,
    /// Leg stiffness `k` (N/m). Must be > 0.
    pub k: f64,
    /// Leg damping `d` (N·s/m). Must be ≥ 0.
    pub d: f64,
    /// Leg rest length `l0`, mass to foot (m): touchdown happens at
    /// `z = l0`. Must be > 0.
    pub l0: f64,
    /// Thrust while descending `F_lo` (N), in flight and in compression.
    /// Must be ≥ 0 and < `m g` (or the mass would not come down).
    pub f_lo: f64,
}

/// Why a design computation failed. Each variant carries the numbers
/// involved and says what to change.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum DesignError {
    /// A parameter or input that breaks its rule.
    #[error("invalid `{field}` = {value:?}: {rule}")]
    Invalid {
        /// The field or input, as the docs and command line name it.
        field: &'static str,
        /// The value given.
        value: f64,
        /// The rule broken, with the numbers it involves.
        rule: String,
    },
    /// The apex is not above the touchdown height.
    #[error(
        "apex height {h:?} m is not above the touchdown height l0 = {l0:?} m: give a higher apex"
    )]
    ApexBelowTouchdown {
        /// Apex height (m).
        h: f64,
        /// Leg rest length (m).
        l0: f64,
    },
    /// An overdamped leg lets the mass creep towards its rest compression
    /// without ever stopping: the stroke has no bottom.
    #[error(
        "the leg never stops compressing: with d = {d:?} N·s/m it is overdamped and the mass \
         creeps to rest at z = {z_rest:?} m; lower the damping d"
    )]
    NoBottom {
        /// Damping (N·s/m).
        d: f64,
        /// The height the mass creeps towards (m).
        z_rest: f64,
    },
    /// The bottom of the stroke is at or below the foot.
    #[error(
        "the mass reaches the ground: the stroke bottoms at z = {z_bottom:?} m (compression \
         {compression:?} m ≥ l0); stiffen the leg k or lower the apex"
    )]
    MassReachesGround {
        /// Height of the bottom (m).
        z_bottom: f64,
        /// Compression at the bottom (m).
        compression: f64,
    },
    /// The leg force never falls to zero: the mass does not leave the
    /// ground.
    #[error(
        "no liftoff with F_hi = {f_hi:?} N: the leg force never falls below {min_force:?} N, so \
         the mass settles on the spring; raise F_hi"
    )]
    NoLiftoff {
        /// Ascending thrust (N).
        f_hi: f64,
        /// The smallest leg force after the bottom (N): the limit it
        /// settles to, or its lowest dip.
        min_force: f64,
    },
    /// With `F_hi ≥ m g` the ascent never stops: no apex.
    #[error(
        "F_hi = {f_hi:?} N is not below the weight m g = {weight:?} N: the ascent never reaches \
         an apex (the robot flies); give F_hi < m g"
    )]
    FliesAway {
        /// Ascending thrust (N).
        f_hi: f64,
        /// `m g` (N).
        weight: f64,
    },
    /// No ascending thrust below the weight sustains the apex.
    #[error("no thrust F_hi below the weight m g = {weight:?} N sustains a {h:?} m apex: {why}")]
    Unsustainable {
        /// Apex height (m).
        h: f64,
        /// `m g` (N).
        weight: f64,
        /// What happens near `F_hi = m g`.
        why: String,
    },
    /// The apex jumps past `h` where liftoff first becomes possible, so no
    /// `F_hi` gives `h' = h` exactly.
    #[error(
        "no F_hi gives a periodic {h:?} m apex: the hop first lifts off at F_hi ≈ {f_hi:?} N, \
         already with an apex of {apex:?} m (a heavily damped leg); lower d or the apex"
    )]
    NoPeriodicThrust {
        /// Apex height asked for (m).
        h: f64,
        /// The liftoff threshold (N).
        f_hi: f64,
        /// The apex just above the threshold (m).
        apex: f64,
    },
    /// A root bracket failed (a defect, reported rather than hidden).
    #[error("root finding failed: {0}")]
    Root(#[from] RootError),
}

impl DesignError {
    /// Whether the error is bad input (a parameter or request that breaks a
    /// rule), as opposed to a hop that is infeasible for valid input.
    pub fn is_input(&self) -> bool {
        matches!(
            self,
            DesignError::Invalid { .. } | DesignError::ApexBelowTouchdown { .. }
        )
    }
}

fn invalid(field: &'static str, value: f64, rule: impl Into<String>) -> DesignError {
    DesignError::Invalid {
        field,
        value,
        rule: rule.into(),
    }
}

/// A derived number for a message, rounded to 12 significant digits so
/// that `2.5 · 9.81` reads `24.525`.
fn short(x: f64) -> f64 {
    format!("{x:.11e}").parse::<f64>().unwrap_or(x)
}

fn check(field: &'static str, value: f64, ok: bool, rule: &str) -> Result<(), DesignError> {
    if !value.is_finite() {
        Err(invalid(field, value, "must be finite"))
    } else if !ok {
        Err(invalid(field, value, rule))
    } else {
        Ok(())
    }
}

// ---------------------------------------------------------------------
// The stance oscillator in closed form
// ---------------------------------------------------------------------

/// How the stance oscillator is damped.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Damping {
    /// `σ < ω0`: decaying oscillation at `ωd = √(ω0² − σ²)` (rad/s).
    Under {
        /// Damped natural frequency (rad/s).
        omega_d: f64,
    },
    /// `σ = ω0` exactly.
    Critical,
    /// `σ > ω0`: two real decay rates `σ ± μ`, `μ = √(σ² − ω0²)` (1/s).
    Over {
        /// Half the spread of the decay rates (1/s).
        mu: f64,
    },
}

/// `y'' + 2σ y' + ω0² y = 0` with its solution in closed form (see the
/// module docs). All three damping cases share one formula in the basis
/// `e^{−σt} C(t)`, `e^{−σt} S(t)`, which is continuous across critical
/// damping and evaluated without overflow or cancellation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Oscillator {
    /// Decay rate `σ = d/(2m)` (1/s).
    pub sigma: f64,
    /// Undamped natural frequency squared `ω0² = k/m` (1/s²).
    pub omega0_sq: f64,
    /// `κ = ω0² − σ²` (1/s²): positive underdamped, negative overdamped.
    pub kappa: f64,
    /// The damping case.
    pub damping: Damping,
}

impl Oscillator {
    /// The oscillator of decay rate `sigma ≥ 0` (1/s) and natural frequency
    /// squared `omega0_sq > 0` (1/s²).
    pub fn new(sigma: f64, omega0_sq: f64) -> Oscillator {
        let kappa = omega0_sq - sigma * sigma;
        let damping = if kappa > 0.0 {
            Damping::Under {
                omega_d: kappa.sqrt(),
            }
        } else if kappa == 0.0 {
            Damping::Critical
        } else {
            Damping::Over {
                mu: (-kappa).sqrt(),
            }
        };
        Oscillator {
            sigma,
            omega0_sq,
            kappa,
            damping,
        }
    }

    /// `(e^{−σt} C(t), e^{−σt} S(t))` for `t ≥ 0`.
    pub fn basis(&self, t: f64) -> (f64, f64) {
        let s = self.sigma;
        match self.damping {
            Damping::Under { omega_d } => {
                let e = (-s * t).exp();
                let (sin, cos) = (omega_d * t).sin_cos();
                (e * cos, e * sin / omega_d)
            }
            Damping::Critical => {
                let e = (-s * t).exp();
                (e, e * t)
            }
            Damping::Over { mu } => {
                let x = mu * t;
                if x < 1.0 {
                    let e = (-s * t).exp();
                    (e * x.cosh(), e * x.sinh() / mu)
                } else {
                    // e^{(μ−σ)t} with μ − σ = −ω0²/(σ + μ), free of
                    // cancellation; e^{−(σ+μ)t} is at most e^{−2} of it.
                    let slow = (-self.omega0_sq / (s + mu) * t).exp();
                    let fast = (-(s + mu) * t).exp();
                    (0.5 * (slow + fast), 0.5 * (slow - fast) / mu)
                }
            }
        }
    }

    /// Position and velocity `(y(t), y'(t))` from `(y0, v0)` at `t = 0`.
    pub fn state(&self, y0: f64, v0: f64, t: f64) -> (f64, f64) {
        let (ec, es) = self.basis(t);
        let y = y0 * ec + (v0 + self.sigma * y0) * es;
        let v = v0 * ec - (self.omega0_sq * y0 + self.sigma * v0) * es;
        (y, v)
    }

    /// The transient `c + α y(t) + β y'(t)` for the motion from `(y0, v0)`.
    pub fn transient(&self, y0: f64, v0: f64, c: f64, alpha: f64, beta: f64) -> Transient {
        Transient {
            osc: *self,
            c,
            a: alpha * y0 + beta * v0,
            b: alpha * (v0 + self.sigma * y0) - beta * (self.omega0_sq * y0 + self.sigma * v0),
        }
    }
}

/// A function `f(t) = c + e^{−σt} (a C(t) + b S(t))` of the
/// [`Oscillator`]'s basis: any linear combination of its position and
/// velocity plus a constant (the leg force, the velocity).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Transient {
    /// The oscillator.
    pub osc: Oscillator,
    /// The constant `c` (the limit as `t → ∞`).
    pub c: f64,
    /// Coefficient of `e^{−σt} C(t)`.
    pub a: f64,
    /// Coefficient of `e^{−σt} S(t)`.
    pub b: f64,
}

impl Transient {
    /// `f(t)`.
    pub fn eval(&self, t: f64) -> f64 {
        let (ec, es) = self.osc.basis(t);
        self.c + self.a * ec + self.b * es
    }

    /// `f'(t)` as a transient (with `c = 0`): `(e^{−σt}C)' = e^{−σt}(−σC − κS)`,
    /// `(e^{−σt}S)' = e^{−σt}(C − σS)`.
    pub fn derivative(&self) -> Transient {
        let (s, kappa) = (self.osc.sigma, self.osc.kappa);
        Transient {
            osc: self.osc,
            c: 0.0,
            a: self.b - s * self.a,
            b: -s * self.b - kappa * self.a,
        }
    }

    /// The first one or two times `t > 0` where `f' = 0` (the extrema of
    /// `f`): two consecutive ones when underdamped (one is then the first
    /// minimum, the lowest of all), at most one otherwise.
    fn extrema(&self) -> [Option<f64>; 2] {
        let dv = self.derivative();
        let (a, b) = (dv.a, dv.b);
        if a == 0.0 && b == 0.0 {
            return [None, None];
        }
        match self.osc.damping {
            Damping::Under { omega_d } => {
                // a cos ωt + (b/ω) sin ωt = R cos(ωt − φ): zero at ωt = φ + π/2 + nπ.
                // The zeros are π/ω apart: the first lies in (0, π/ω].
                let phi = (b / omega_d).atan2(a);
                let pi = core::f64::consts::PI;
                let half = pi / omega_d;
                let phase = (phi + core::f64::consts::FRAC_PI_2).rem_euclid(pi);
                let t = if phase > 0.0 { phase / omega_d } else { half };
                [Some(t), Some(t + half)]
            }
            Damping::Critical => {
                let t = -a / b;
                [(b != 0.0 && t > 0.0).then_some(t), None]
            }
            Damping::Over { mu } => {
                // a cosh μt + (b/μ) sinh μt = 0 ⇔ tanh μt = −a μ / b.
                let x = -a * mu / b;
                let ok = b != 0.0 && x > 0.0 && x < 1.0;
                [ok.then(|| x.atanh() / mu), None]
            }
        }
    }

    /// The first `t > 0` where `f` falls through zero, for `f(0) > 0`, to a
    /// few ulp; `None` when it never does. The bracket comes from the
    /// extrema in closed form: underdamped, the first minimum is the lowest
    /// value `f` ever takes; otherwise `f` has at most one extremum and
    /// tends to `c`.
    pub fn first_fall(&self) -> Result<Option<f64>, DesignError> {
        let f0 = self.eval(0.0);
        if f0 <= 0.0 {
            return Ok(Some(0.0));
        }
        let refine = |lo: f64, hi: f64| -> Result<f64, DesignError> {
            let (flo, fhi) = (self.eval(lo), self.eval(hi));
            brent(|t| Ok(self.eval(t)), lo, hi, flo, fhi, 0.0)
        };
        let ext = self.extrema();
        if let Damping::Under { .. } = self.osc.damping {
            let [Some(t1), Some(t2)] = ext else {
                // f' ≡ 0: f is constant and positive.
                return Ok(None);
            };
            let t_min = if self.eval(t1) <= self.eval(t2) {
                t1
            } else {
                t2
            };
            return if self.eval(t_min) > 0.0 {
                Ok(None)
            } else {
                refine(0.0, t_min).map(Some)
            };
        }
        if let Some(t) = ext[0] {
            if self.eval(t) <= 0.0 {
                return refine(0.0, t).map(Some);
            }
        }
        if self.c >= 0.0 {
            return Ok(None);
        }
        // f falls monotonically towards c < 0 after its extremum (if any):
        // step out by doubling until it is negative. The slow decay rate
        // is σ − μ (σ when critical), so 2000 doublings are far more than
        // enough for any finite parameters.
        let slow = match self.osc.damping {
            Damping::Over { mu } => self.osc.omega0_sq / (self.osc.sigma + mu),
            _ => self.osc.sigma,
        };
        let mut lo = ext[0].unwrap_or(0.0);
        let mut hi = lo.max(1.0 / slow);
        for _ in 0..2000 {
            if self.eval(hi) <= 0.0 {
                return refine(lo, hi).map(Some);
            }
            lo = hi;
            hi *= 2.0;
        }
        Ok(None)
    }

    /// The smallest value of `f` over `t ≥ 0` (the infimum: the limit `c`
    /// when it is not attained).
    pub fn infimum(&self) -> f64 {
        let mut m = self.eval(0.0);
        for t in self.extrema().into_iter().flatten() {
            m = m.min(self.eval(t));
        }
        if !matches!(self.osc.damping, Damping::Under { .. }) {
            m = m.min(self.c);
        }
        m
    }
}

// ---------------------------------------------------------------------
// One hop
// ---------------------------------------------------------------------

/// The half of a hop before the bottom of the stroke.
struct Down {
    /// Apex to touchdown (s).
    t_descent: f64,
    /// Velocity at touchdown (m/s, negative).
    zd_td: f64,
    /// Touchdown to bottom (s).
    t_compression: f64,
    /// Height at the bottom (m).
    z_bottom: f64,
    /// Damper dissipation in compression (J).
    loss: f64,
}

/// One vertical hop from an apex at rest, phase by phase, in closed form.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Hop {
    /// Starting apex height `h` (m).
    pub h: f64,
    /// Ascending thrust `F_hi` (N).
    pub f_hi: f64,
    /// Descent: apex to touchdown (s).
    pub t_descent: f64,
    /// Compression: touchdown to the bottom of the stroke (s).
    pub t_compression: f64,
    /// Extension: bottom to liftoff (s).
    pub t_extension: f64,
    /// Ascent: liftoff to the next apex (s).
    pub t_ascent: f64,
    /// Vertical velocity at touchdown (m/s, negative: downward).
    pub zd_td: f64,
    /// Height of the mass at the bottom of the stroke (m).
    pub z_bottom: f64,
    /// Largest compression `l0 − z_bottom` (m).
    pub max_compression: f64,
    /// Height of the mass at liftoff (m).
    pub z_lo: f64,
    /// Vertical velocity at liftoff (m/s, positive: upward).
    pub zd_lo: f64,
    /// Compression left in the massless leg at liftoff `l0 − z_lo` (m).
    pub s_lo: f64,
    /// The next apex height `h'` (m).
    pub apex: f64,
    /// Work of the thrust over the hop, `F_hi (h' − z_b) − F_lo (h − z_b)` (J).
    pub thrust_work: f64,
    /// Energy dissipated by the damper `∫ d zd² dt` (J), from the
    /// oscillator's energy `½ m y'² + ½ k y²` at the ends of each stance
    /// part (it decays at exactly the rate `d y'²`).
    pub damper_loss: f64,
    /// Spring energy that leaves with the massless leg, `½ k s_lo²` (J).
    pub spring_loss: f64,
}

impl Hop {
    /// Total stance time (s).
    pub fn t_stance(&self) -> f64 {
        self.t_compression + self.t_extension
    }

    /// Apex to apex (s).
    pub fn period(&self) -> f64 {
        self.t_descent + self.t_stance() + self.t_ascent
    }
}

/// The thrust a periodic hop needs.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct ThrustNeed {
    /// The smallest ascending thrust `F_hi` that sustains the apex (N).
    pub f_hi: f64,
    /// Its thrust-to-weight ratio `F_hi/(m g)` (-).
    pub twr: f64,
}

/// How close to `h` the apex of a periodic hop must come (m): the root in
/// `F_hi` is refined to machine precision, which leaves the apex within
/// about 1e-13 m; anything looser means the apex jumps (see
/// [`DesignError::NoPeriodicThrust`]).
pub const APEX_TOL: f64 = 1e-9;

impl VerticalHop {
    /// The vertical hopper of `params` (`m`, `g`, `k`, `d`, `l0`) with the
    /// descending thrust of MODEL.md §10, `F_lo = 0`.
    pub fn from_params(params: &Params) -> VerticalHop {
        VerticalHop {
            m: params.m,
            g: params.g,
            k: params.k,
            d: params.d,
            l0: params.l0,
            f_lo: 0.0,
        }
    }

    /// Weight `m g` (N).
    pub fn weight(&self) -> f64 {
        self.m * self.g
    }

    /// Checks every field against the rule in its documentation.
    pub fn validate(&self) -> Result<(), DesignError> {
        check("m", self.m, self.m > 0.0, "the mass must be > 0 kg")?;
        check("g", self.g, self.g > 0.0, "gravity must be > 0 m/s²")?;
        check("k", self.k, self.k > 0.0, "the stiffness must be > 0 N/m")?;
        check("d", self.d, self.d >= 0.0, "the damping must be ≥ 0 N·s/m")?;
        check("l0", self.l0, self.l0 > 0.0, "the leg length must be > 0 m")?;
        let weight = self.weight();
        check(
            "f_lo",
            self.f_lo,
            self.f_lo >= 0.0 && self.f_lo < weight,
            &format!(
                "the descending thrust must be in [0, m g) = [0, {:?}) N, or the mass \
                 does not come down",
                short(weight)
            ),
        )
    }

    fn check_apex(&self, h: f64) -> Result<(), DesignError> {
        check("height", h, true, "")?;
        if h <= self.l0 {
            return Err(DesignError::ApexBelowTouchdown { h, l0: self.l0 });
        }
        Ok(())
    }

    fn oscillator(&self) -> Oscillator {
        Oscillator::new(self.d / (2.0 * self.m), self.k / self.m)
    }

    /// Stance under constant thrust `f`: equilibrium height `z_eq` (m).
    fn z_eq(&self, f: f64) -> f64 {
        self.l0 + (f - self.weight()) / self.k
    }

    /// Descent and compression, which do not depend on `F_hi`.
    fn down(&self, h: f64) -> Result<Down, DesignError> {
        let a_lo = self.g - self.f_lo / self.m;
        let drop = h - self.l0;
        let zd_td = -(2.0 * a_lo * drop).sqrt();
        let t_descent = (2.0 * drop / a_lo).sqrt();
        let osc = self.oscillator();
        let z_eq = self.z_eq(self.f_lo);
        let y0 = self.l0 - z_eq;
        // The bottom: zd rises through 0, i.e. −zd falls through 0.
        let t_c = osc
            .transient(y0, zd_td, 0.0, 0.0, -1.0)
            .first_fall()?
            .ok_or(DesignError::NoBottom {
                d: self.d,
                z_rest: z_eq,
            })?;
        let (y_b, v_b) = osc.state(y0, zd_td, t_c);
        let z_bottom = z_eq + y_b;
        if z_bottom <= 0.0 {
            return Err(DesignError::MassReachesGround {
                z_bottom,
                compression: self.l0 - z_bottom,
            });
        }
        let energy = |y: f64, v: f64| 0.5 * self.m * v * v + 0.5 * self.k * y * y;
        Ok(Down {
            t_descent,
            zd_td,
            t_compression: t_c,
            z_bottom,
            loss: energy(y0, zd_td) - energy(y_b, v_b),
        })
    }

    /// One hop from an apex at rest at height `h` (m) with ascending thrust
    /// `f_hi` (N), phase by phase.
    pub fn hop(&self, h: f64, f_hi: f64) -> Result<Hop, DesignError> {
        self.validate()?;
        self.check_apex(h)?;
        check(
            "f_hi",
            f_hi,
            f_hi >= 0.0,
            "the ascending thrust must be ≥ 0 N",
        )?;
        let weight = self.weight();
        if f_hi >= weight {
            return Err(DesignError::FliesAway {
                f_hi,
                weight: short(weight),
            });
        }
        self.up(h, f_hi, &self.down(h)?)
    }

    /// Extension and ascent with `F_hi` after `down`.
    fn up(&self, h: f64, f_hi: f64, down: &Down) -> Result<Hop, DesignError> {
        let z_bottom = down.z_bottom;
        let osc = self.oscillator();
        let z_eq = self.z_eq(f_hi);
        let y0 = z_bottom - z_eq;
        // Leg force F_s = k (l0 − z) − d zd = (m g − F_hi) − k y − d y'.
        let force = osc.transient(y0, 0.0, self.weight() - f_hi, -self.k, -self.d);
        let no_liftoff = || DesignError::NoLiftoff {
            f_hi,
            min_force: force.infimum(),
        };
        let t_extension = force.first_fall()?.ok_or_else(no_liftoff)?;
        let (y_lo, zd_lo) = osc.state(y0, 0.0, t_extension);
        if zd_lo <= 0.0 {
            return Err(no_liftoff());
        }
        let z_lo = z_eq + y_lo;
        let a_hi = self.g - f_hi / self.m;
        let t_ascent = zd_lo / a_hi;
        let apex = z_lo + zd_lo * zd_lo / (2.0 * a_hi);
        let energy = |y: f64, v: f64| 0.5 * self.m * v * v + 0.5 * self.k * y * y;
        let loss_up = energy(y0, 0.0) - energy(y_lo, zd_lo);
        let s_lo = self.l0 - z_lo;
        Ok(Hop {
            h,
            f_hi,
            t_descent: down.t_descent,
            t_compression: down.t_compression,
            t_extension,
            t_ascent,
            zd_td: down.zd_td,
            z_bottom,
            max_compression: self.l0 - z_bottom,
            z_lo,
            zd_lo,
            s_lo,
            apex,
            thrust_work: f_hi * (apex - z_bottom) - self.f_lo * (h - z_bottom),
            damper_loss: down.loss + loss_up,
            spring_loss: 0.5 * self.k * s_lo * s_lo,
        })
    }

    /// The apex after one hop from `h` (m) with ascending thrust `f_hi` (N).
    pub fn apex_after(&self, h: f64, f_hi: f64) -> Result<f64, DesignError> {
        self.hop(h, f_hi).map(|hop| hop.apex)
    }

    /// The smallest ascending thrust `F_hi` whose hop from an apex at `h`
    /// (m) returns to `h`: the root of `h'(F_hi) − h` on `[F_lo, m g)`.
    ///
    /// `h'` rises with `F_hi`; at `F_hi = F_lo` the hop loses energy to the
    /// damper and the leg (`h' ≤ h`, with equality when `d = 0`, when
    /// `F_lo` itself is the answer), and `h' → ∞` as `F_hi → m g`. The
    /// bracket is found by halving the gap to `m g`, then refined by
    /// [`brent`] to machine precision. A thrust at which the mass does not
    /// lift off counts as too little.
    pub fn thrust_for_apex(&self, h: f64) -> Result<ThrustNeed, DesignError> {
        self.validate()?;
        self.check_apex(h)?;
        let weight = self.weight();
        let down = self.down(h)?;
        // The residual h' − h; no liftoff is "too little", marked by a
        // negative value of the size of the drop.
        let below = -(h - self.l0);
        let residual = |f_hi: f64| -> Result<f64, DesignError> {
            match self.up(h, f_hi, &down) {
                Ok(hop) => Ok(hop.apex - h),
                Err(DesignError::NoLiftoff { .. }) => Ok(below),
                Err(e) => Err(e),
            }
        };
        let need = |f_hi: f64| ThrustNeed {
            f_hi,
            twr: f_hi / weight,
        };
        let r_lo = residual(self.f_lo)?;
        if r_lo >= -APEX_TOL * 1e-3 {
            // Nothing is lost (d = 0): the descending thrust suffices.
            return Ok(need(self.f_lo));
        }
        let (mut lo, mut f_lo_val) = (self.f_lo, r_lo);
        let gap = weight - self.f_lo;
        let mut bracket = None;
        for j in 1..=60 {
            let f = weight - gap * 0.5f64.powi(j);
            if f >= weight {
                break;
            }
            let r = residual(f)?;
            if r >= 0.0 {
                bracket = Some((lo, f, f_lo_val, r));
                break;
            }
            (lo, f_lo_val) = (f, r);
        }
        let Some((a, b, fa, fb)) = bracket else {
            let why = match self.hop(h, lo) {
                Err(e) => e.to_string(),
                Ok(hop) => format!("at F_hi = {lo:?} N the apex is still only {:?} m", hop.apex),
            };
            return Err(DesignError::Unsustainable {
                h,
                weight: short(weight),
                why,
            });
        };
        let f_hi = brent(residual, a, b, fa, fb, 0.0)?;
        let f_hi = if f_hi < self.f_lo { self.f_lo } else { f_hi };
        let r = residual(f_hi)?;
        if r.abs() > APEX_TOL {
            // The root is a jump at the liftoff threshold: report the
            // apex just above it.
            let above = [f_hi, f_hi * (1.0 + 4.0 * f64::EPSILON)]
                .iter()
                .find_map(|&f| self.hop(h, f).ok())
                .map_or(f64::NAN, |hop| hop.apex);
            return Err(DesignError::NoPeriodicThrust {
                h,
                f_hi,
                apex: above,
            });
        }
        Ok(need(f_hi))
    }
}

// ---------------------------------------------------------------------
// The sweep of Fig. 5 (a, b)
// ---------------------------------------------------------------------

/// The panel of the paper's Fig. 5 a sweep point belongs to.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Panel {
    /// (a): `F_hi` for a fixed apex, over stiffness and mass.
    A,
    /// (b): TWR over stiffness and apex height, for a fixed mass.
    B,
}

impl Panel {
    /// `a` or `b`, as in the CSV.
    pub fn name(self) -> &'static str {
        match self {
            Panel::A => "a",
            Panel::B => "b",
        }
    }
}

/// What to sweep: the defaults ([`SweepSpec::paper`]) are those of the
/// paper's Fig. 5 (a, b).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SweepSpec {
    /// Leg stiffnesses `k` of both panels (N/m), each > 0.
    pub stiffness: Vec<f64>,
    /// Masses of panel (a) (kg), each > 0.
    pub masses: Vec<f64>,
    /// Apex height of panel (a) (m), above `l0`.
    pub height_a: f64,
    /// Apex heights of panel (b) (m), each above `l0`.
    pub heights: Vec<f64>,
    /// Mass of panel (b) (kg), > 0.
    pub mass_b: f64,
}

impl SweepSpec {
    /// Fig. 5: `k` = 2e3, 4e3, … 1e4 N/m; (a) masses 1–5 kg at a 1.3 m
    /// apex; (b) apex heights 0.5–2.0 m in steps of 0.1 m at 2.5 kg.
    pub fn paper() -> SweepSpec {
        SweepSpec {
            stiffness: vec![2e3, 4e3, 6e3, 8e3, 1e4],
            masses: vec![1.0, 2.0, 3.0, 4.0, 5.0],
            height_a: 1.3,
            heights: (0..=15).map(|i| (5 + i) as f64 / 10.0).collect(),
            mass_b: 2.5,
        }
    }

    /// Checks every value (finite, positive, apexes above `l0`), naming the
    /// first bad one.
    pub fn validate(&self, l0: f64) -> Result<(), DesignError> {
        for &k in &self.stiffness {
            check("stiffness", k, k > 0.0, "every stiffness must be > 0 N/m")?;
        }
        for &m in &self.masses {
            check("masses", m, m > 0.0, "every mass must be > 0 kg")?;
        }
        check(
            "mass",
            self.mass_b,
            self.mass_b > 0.0,
            "the mass must be > 0 kg",
        )?;
        for (name, h) in std::iter::once(("height", self.height_a))
            .chain(self.heights.iter().map(|&h| ("heights", h)))
        {
            check(
                name,
                h,
                h > l0,
                &format!("every apex must be above the touchdown height l0 = {l0:?} m"),
            )?;
        }
        Ok(())
    }
}

/// One point of the sweep: the request and what it needs.
#[derive(Clone, Debug, PartialEq)]
pub struct SweepPoint {
    /// Which panel.
    pub panel: Panel,
    /// Stiffness (N/m).
    pub k: f64,
    /// Mass (kg).
    pub m: f64,
    /// Apex height (m).
    pub h: f64,
    /// The thrust and the periodic hop at it, or why there is none.
    pub outcome: Result<(ThrustNeed, Hop), DesignError>,
}

/// Solves every point of `spec` for the hopper `base` (its `g`, `d`, `l0`
/// and `F_lo`; `k` and `m` come from the sweep): panel (a) first, stiffness
/// by stiffness and mass by mass, then panel (b) stiffness by stiffness and
/// height by height. Infeasible points are kept, with their reason.
pub fn sweep(base: &VerticalHop, spec: &SweepSpec) -> Result<Vec<SweepPoint>, DesignError> {
    base.validate()?;
    spec.validate(base.l0)?;
    let solve = |panel, k, m, h| {
        let hopper = VerticalHop { k, m, ..*base };
        let outcome = hopper
            .thrust_for_apex(h)
            .and_then(|need| hopper.hop(h, need.f_hi).map(|hop| (need, hop)));
        SweepPoint {
            panel,
            k,
            m,
            h,
            outcome,
        }
    };
    let mut points = Vec::new();
    for &k in &spec.stiffness {
        for &m in &spec.masses {
            points.push(solve(Panel::A, k, m, spec.height_a));
        }
    }
    for &k in &spec.stiffness {
        for &h in &spec.heights {
            points.push(solve(Panel::B, k, spec.mass_b, h));
        }
    }
    Ok(points)
}

/// The CSV header of a sweep.
pub const CSV_HEADER: &str = "panel,k,m,h,f_hi,twr,max_compression,stroke_ok,s_lo,t_stance,error";

/// One CSV row (floats in their shortest round-trip form; empty numbers and
/// the reason for an infeasible point). `stroke_ok` says whether the
/// largest compression stays within the stroke limit `s_max` (m); the
/// design analysis itself does not limit the stroke (as in the paper).
pub fn csv_row(p: &SweepPoint, s_max: f64) -> String {
    let head = format!("{},{:?},{:?},{:?}", p.panel.name(), p.k, p.m, p.h);
    match &p.outcome {
        Ok((need, hop)) => format!(
            "{head},{:?},{:?},{:?},{},{:?},{:?},",
            need.f_hi,
            need.twr,
            hop.max_compression,
            hop.max_compression <= s_max,
            hop.s_lo,
            hop.t_stance()
        ),
        Err(e) => format!("{head},,,,,,,\"{}\"", e.to_string().replace('"', "'")),
    }
}

/// A sweep point as JSON.
#[derive(Clone, Debug, Serialize)]
pub struct PointSummary {
    /// `a` or `b`.
    pub panel: Panel,
    /// Stiffness (N/m).
    pub k: f64,
    /// Mass (kg).
    pub m: f64,
    /// Apex height (m).
    pub h: f64,
    /// Ascending thrust (N), `null` when infeasible.
    pub f_hi: Option<f64>,
    /// `F_hi/(m g)` (-).
    pub twr: Option<f64>,
    /// Largest compression (m).
    pub max_compression: Option<f64>,
    /// Whether the largest compression is within the stroke limit.
    pub stroke_ok: Option<bool>,
    /// Compression at liftoff (m).
    pub s_lo: Option<f64>,
    /// Stance time (s).
    pub t_stance: Option<f64>,
    /// Why the point is infeasible.
    pub error: Option<String>,
}

impl PointSummary {
    /// The summary of `p`, its stroke checked against `s_max` (m).
    pub fn new(p: &SweepPoint, s_max: f64) -> PointSummary {
        let ok = p.outcome.as_ref().ok();
        PointSummary {
            panel: p.panel,
            k: p.k,
            m: p.m,
            h: p.h,
            f_hi: ok.map(|(n, _)| n.f_hi),
            twr: ok.map(|(n, _)| n.twr),
            max_compression: ok.map(|(_, h)| h.max_compression),
            stroke_ok: ok.map(|(_, h)| h.max_compression <= s_max),
            s_lo: ok.map(|(_, h)| h.s_lo),
            t_stance: ok.map(|(_, h)| h.t_stance()),
            error: p.outcome.as_ref().err().map(|e| e.to_string()),
        }
    }
}
