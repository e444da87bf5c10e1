//! The damped spring-mass of stance in closed form: position and velocity
//! of `y'' + 2σ y' + ω0² y = 0` ([`Oscillator`]) and the first falling zero
//! of any combination of them plus a constant ([`Transient`]).
//!
//! With `σ = d/(2m)`, `ω0² = k/m`, `κ = ω0² − σ²`:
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
//! The three cases are one formula, continuous in `κ`. A [`Transient`]
//! `c + e^{−σt}(a C + b S)` has its extrema in closed form, which brackets
//! its first zero (or proves there is none), and [`brent`] refines it to a
//! few ulp.

use super::vertical_hop::DesignError;
use crate::solve::brent::brent;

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
