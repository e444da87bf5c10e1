//! The flight-arc estimator: the state the controller decides on, fitted
//! to every measurement since liftoff instead of taken from one.
//!
//! In flight the mass moves under gravity and the thrust the controller
//! itself commands, held over each tick (docs/model.md §8):
//!
//! ```text
//! a_k = (F_t,k / m) e(θ_k) − g ẑ       e = −n(θ): along the leg, away from the foot
//! V(t_j) = Σ_{k<j} a_k dt_k            known velocity since the arc's first sample t_0
//! P(t_j) = Σ_{k<j} (V_k dt_k + a_k dt_k²/2)
//! p_j − P_j = p_0 + v_0 s_j + noise,   v_j − V_j = v_0 + noise,   s_j = t_j − t_0
//! ```
//!
//! so that, per axis, the measurements less the known motion are a straight
//! line in position and a constant in velocity. [`ArcFit`] fits both by
//! weighted least squares, the velocity samples weighted by `w = (σ_p/σ_v)²`
//! (s²) against the position samples, from running sums (no buffer):
//!
//! ```text
//! [ n    S1        ] [p_0]   [ Σ y    ]     y = p − P,  u = v − V
//! [ S1   S2 + w n  ] [v_0] = [ Σ s y + w Σ u ]
//! ```
//!
//! and the estimate at the latest sample is `(p_0 + v_0 s + P, v_0 + V)`.
//! One sample gives back that sample exactly; without noise and with the
//! leg realised as held ([`ArcFit::hold`]: the commanded leg;
//! [`ArcFit::hold_thrust`]: a leg that follows its command with a
//! first-order lag) every estimate is the measurement up to rounding. The variance of the velocity estimate is
//! `σ_p² / (S2 − S1²/n + w n)`: for `N` position samples over `T` alone,
//! `12 σ_p² / (N T²)` for large `N`.
//!
//! A measurement that is not finite is skipped (the known motion still
//! advances over its tick); a fit whose sums overflow starts again from the
//! next sample. The fit restarts at every liftoff.

use super::flight::HeldThrust;

/// Which state the apex decision (and the flight thrust) uses.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Estimator {
    /// The measurement of the tick, as in the paper.
    None,
    /// The least-squares fit of the flight arc since liftoff ([`ArcFit`]),
    /// the velocity samples weighted by `velocity_weight` `= (σ_p/σ_v)²`
    /// (s², ≥ 0; 0 fits the positions alone).
    Arc {
        /// `(σ_p/σ_v)²` (s²).
        velocity_weight: f64,
    },
}

impl Estimator {
    /// The weight `(σ_p/σ_v)²` for the sensor noise of the README's
    /// example (5 mm, 5 cm/s): `0.01` s².
    pub const DEFAULT_WEIGHT: f64 = 0.01;

    /// The arc fit with the default weight: the controller's default.
    pub const DEFAULT: Estimator = Estimator::Arc {
        velocity_weight: Estimator::DEFAULT_WEIGHT,
    };

    /// The arc fit weighted for sensor noise of standard deviations
    /// `position` (m) and `velocity` (m/s); the default weight unless
    /// both are positive and finite.
    pub fn arc_for_noise(position: f64, velocity: f64) -> Estimator {
        let w = (position / velocity) * (position / velocity);
        let velocity_weight = if position > 0.0 && velocity > 0.0 && w.is_finite() {
            w
        } else {
            Estimator::DEFAULT_WEIGHT
        };
        Estimator::Arc { velocity_weight }
    }

    /// Lower-case name: `none` or `arc`.
    pub fn name(self) -> &'static str {
        match self {
            Estimator::None => "none",
            Estimator::Arc { .. } => "arc",
        }
    }
}

/// The motion held over a tick.
#[derive(Clone, Copy, Debug)]
enum Held {
    /// A constant acceleration (m/s²).
    Accel([f64; 3]),
    /// A thrust along a leg that lags its command.
    Thrust(HeldThrust),
}

/// The running sums of one flight arc's least-squares fit (see the module
/// docs): fixed size, `Copy`, no buffer.
#[derive(Clone, Copy, Debug)]
pub struct ArcFit {
    /// `w = (σ_p/σ_v)²` (s²).
    weight: f64,
    /// Whether an arc is under way (a first sample was taken).
    started: bool,
    /// Time of the first sample `t_0` (s).
    t0: f64,
    /// Time the known motion was last advanced to (s).
    t_last: f64,
    /// The motion held since `t_last`.
    held: Held,
    /// Known velocity `V` (m/s) and position `P` (m) since `t_0`.
    known_v: [f64; 3],
    known_p: [f64; 3],
    /// The first sample's `p − P` (m), the origin of `y` (for conditioning).
    origin: [f64; 3],
    /// Position samples `n`, `Σ s`, `Σ s²`.
    n: f64,
    s1: f64,
    s2: f64,
    /// Per axis `Σ y`, `Σ s y`, `Σ u`.
    sy: [f64; 3],
    ssy: [f64; 3],
    su: [f64; 3],
    /// `Σ (y² + w u²)` over the axes, for the residual.
    squares: f64,
    /// The time marked ([`ArcFit::mark`]) since `t_0` (s) and the known
    /// motion then; NaN before a mark.
    mark_s: f64,
    mark_p: [f64; 3],
    mark_v: [f64; 3],
}

/// A fitted state: position (m) and velocity (m/s).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ArcState {
    /// Position `(x, y, z)` (m).
    pub position: [f64; 3],
    /// Velocity `(xd, yd, zd)` (m/s).
    pub velocity: [f64; 3],
    /// Samples in the fit.
    pub samples: u32,
}

impl ArcFit {
    /// An empty fit with velocity weight `weight` `= (σ_p/σ_v)²` (s²; a
    /// negative or non-finite weight counts as 0).
    pub fn new(weight: f64) -> ArcFit {
        ArcFit {
            weight: if weight >= 0.0 && weight.is_finite() {
                weight
            } else {
                0.0
            },
            started: false,
            t0: 0.0,
            t_last: 0.0,
            held: Held::Accel([0.0; 3]),
            known_v: [0.0; 3],
            known_p: [0.0; 3],
            origin: [0.0; 3],
            n: 0.0,
            s1: 0.0,
            s2: 0.0,
            sy: [0.0; 3],
            ssy: [0.0; 3],
            su: [0.0; 3],
            squares: 0.0,
            mark_s: f64::NAN,
            mark_p: [0.0; 3],
            mark_v: [0.0; 3],
        }
    }

    /// Forgets the arc: the next sample starts a new one.
    pub fn clear(&mut self) {
        *self = ArcFit::new(self.weight);
    }

    /// Time from the arc's first sample to the latest (s).
    pub fn span(&self) -> f64 {
        self.t_last - self.t0
    }

    /// The velocity weight `w` (s²).
    pub fn weight(&self) -> f64 {
        self.weight
    }

    /// Whether an arc is under way.
    pub fn started(&self) -> bool {
        self.started
    }

    /// Sets the acceleration (m/s²) held from the last sample on (the
    /// command just sent).
    pub fn hold(&mut self, accel: [f64; 3]) {
        self.held = Held::Accel(accel);
    }

    /// Sets the thrust held from the last sample on, the leg following its
    /// command through the attitude lag `held.lag` (constant acceleration,
    /// as [`ArcFit::hold`], without one).
    pub fn hold_thrust(&mut self, held: HeldThrust) {
        self.held = if held.lag > 0.0 {
            Held::Thrust(held)
        } else {
            Held::Accel(held.accel_at(0.0))
        };
    }

    /// The time of the latest sample (s) and the fitted state there; `None`
    /// as for [`ArcFit::add`].
    pub fn latest(&self) -> Option<(f64, ArcState)> {
        self.estimate().map(|s| (self.t_last, s))
    }

    /// The acceleration `(F_t/m) e(θ) − g ẑ` (m/s²) of thrust `thrust` (N)
    /// along the leg direction `n` (unit, mass to foot) on mass `m` (kg)
    /// under gravity `g` (m/s²).
    pub fn thrust_accel(thrust: f64, n: [f64; 3], m: f64, g: f64) -> [f64; 3] {
        let a = thrust / m;
        [-a * n[0], -a * n[1], -a * n[2] - g]
    }

    /// Advances the known motion to `t` (s) with the held acceleration.
    fn advance(&mut self, t: f64) {
        let h = t - self.t_last;
        match &mut self.held {
            Held::Accel(accel) => {
                for ((v, p), &a) in self
                    .known_v
                    .iter_mut()
                    .zip(self.known_p.iter_mut())
                    .zip(accel.iter())
                {
                    *p += *v * h + 0.5 * a * h * h;
                    *v += a * h;
                }
            }
            Held::Thrust(held) => {
                let (dv, dp) = held.increments(h);
                for (((v, p), dv), dp) in self
                    .known_v
                    .iter_mut()
                    .zip(self.known_p.iter_mut())
                    .zip(dv)
                    .zip(dp)
                {
                    *p += *v * h + dp;
                    *v += dv;
                }
                // A tick skipped: the leg goes on towards the command.
                held.from = held.leg_at(h);
            }
        }
        self.t_last = t;
    }

    /// Adds the sample `(position, velocity)` taken at `t` (s), a non-finite
    /// one skipped, and returns the estimate at `t` (`None` before the first
    /// finite sample or when the fit is degenerate).
    pub fn add(&mut self, t: f64, position: [f64; 3], velocity: [f64; 3]) -> Option<ArcState> {
        if self.started {
            self.advance(t);
        }
        let finite = position.iter().chain(&velocity).all(|x| x.is_finite());
        if !finite {
            return self.estimate();
        }
        if !self.started {
            let weight = self.weight;
            *self = ArcFit::new(weight);
            self.started = true;
            self.t0 = t;
            self.t_last = t;
            self.origin = position;
        }
        let s = t - self.t0;
        self.n += 1.0;
        self.s1 += s;
        self.s2 += s * s;
        for i in 0..3 {
            let (Some(&p), Some(&v), Some(&kp), Some(&kv), Some(&o)) = (
                position.get(i),
                velocity.get(i),
                self.known_p.get(i),
                self.known_v.get(i),
                self.origin.get(i),
            ) else {
                continue;
            };
            let y = p - kp - o;
            let u = v - kv;
            if let (Some(sy), Some(ssy), Some(su)) =
                (self.sy.get_mut(i), self.ssy.get_mut(i), self.su.get_mut(i))
            {
                *sy += y;
                *ssy += s * y;
                *su += u;
            }
            self.squares += y * y + self.weight * u * u;
        }
        let sums = [self.s1, self.s2]
            .iter()
            .chain(&self.sy)
            .chain(&self.ssy)
            .chain(&self.su)
            .chain(&self.known_p)
            .chain(&self.known_v)
            .chain([&self.squares])
            .all(|x| x.is_finite());
        if !sums {
            // Overflowed sums (an extreme sample): start again from the next.
            self.clear();
            return None;
        }
        self.estimate()
    }

    /// The fit's own estimate of the position noise's variance `σ_p²`
    /// (m²): the weighted residual `Σ |y − p_0 − v_0 s|² + w Σ |u − v_0|²`
    /// over its degrees of freedom `3 (2n − 2)` (each velocity term has
    /// the expectation `w σ_v² = σ_p²`); `None` below two samples or
    /// without velocity samples (`w = 0`: `3 (n − 2)`, below three).
    pub fn noise_variance(&self) -> Option<f64> {
        let dof = if self.weight > 0.0 {
            3.0 * (2.0 * self.n - 2.0)
        } else {
            3.0 * (self.n - 2.0)
        };
        if !(self.started && dof > 0.0) {
            return None;
        }
        let lines = self.lines()?;
        let mut fitted = 0.0;
        for (((p0, v0), &sy), (&ssy, &su)) in lines
            .iter()
            .zip(&self.sy)
            .zip(self.ssy.iter().zip(&self.su))
        {
            fitted += p0 * sy + v0 * (ssy + self.weight * su);
        }
        // The normal equations' identity RSS = Σ (y² + w u²) − θᵀ Xᵀ y.
        let rss = (self.squares - fitted).max(0.0);
        let var = rss / dof;
        var.is_finite().then_some(var)
    }

    /// The estimate at the latest time the known motion reached.
    fn estimate(&self) -> Option<ArcState> {
        self.state(false)
    }

    /// The fitted state at the arc's first sample `t_0` (what the fit now
    /// says it was), `None` before the first finite sample or when the fit
    /// is degenerate.
    pub fn first(&self) -> Option<ArcState> {
        self.state(true)
    }

    /// Marks the latest sample's time, for [`ArcFit::at_mark`].
    pub fn mark(&mut self) {
        if self.started {
            self.mark_s = self.t_last - self.t0;
            self.mark_p = self.known_p;
            self.mark_v = self.known_v;
        }
    }

    /// The fitted state at the time marked (what the fit, with every
    /// sample since, now says it was); `None` without a mark in this arc or
    /// as for [`ArcFit::first`].
    pub fn at_mark(&self) -> Option<ArcState> {
        if !self.mark_s.is_finite() {
            return None;
        }
        self.state_at(self.mark_s, self.mark_p, self.mark_v)
    }

    /// The fitted state at `t_0` (`first`) or at the latest time.
    fn state(&self, first: bool) -> Option<ArcState> {
        if first {
            self.state_at(0.0, [0.0; 3], [0.0; 3])
        } else {
            self.state_at(self.t_last - self.t0, self.known_p, self.known_v)
        }
    }

    /// Each axis's least-squares line `(p_0, v_0)` from the normal
    /// equations `[[n, Σs], [Σs, Σs² + w n]] (p_0, v_0) = (Σy, Σ(s y) + w Σu)`;
    /// `None` while their determinant is not positive and finite.
    fn lines(&self) -> Option<[(f64, f64); 3]> {
        let w = self.weight;
        let m11 = self.s2 + w * self.n;
        let det = self.n * m11 - self.s1 * self.s1;
        if !(det > 0.0 && det.is_finite()) {
            return None;
        }
        let mut out = [(0.0, 0.0); 3];
        for (line, ((&sy, &ssy), &su)) in out
            .iter_mut()
            .zip(self.sy.iter().zip(&self.ssy).zip(&self.su))
        {
            let r1 = ssy + w * su;
            *line = (
                (m11 * sy - self.s1 * r1) / det,
                (self.n * r1 - self.s1 * sy) / det,
            );
        }
        Some(out)
    }

    /// The fitted state at `s` (s) after `t_0`, where the known motion was
    /// `known_p` (m), `known_v` (m/s).
    fn state_at(&self, s: f64, known_p: [f64; 3], known_v: [f64; 3]) -> Option<ArcState> {
        if !self.started || self.n < 1.0 {
            return None;
        }
        let lines = self.lines()?;
        let mut out = ArcState {
            position: [0.0; 3],
            velocity: [0.0; 3],
            samples: self.n as u32,
        };
        for i in 0..3 {
            let (Some(&sy), Some(&su), Some(&line)) =
                (self.sy.get(i), self.su.get(i), lines.get(i))
            else {
                continue;
            };
            // One sample (w > 0): the sample itself, without rounding.
            let (p0, v0) = if self.n == 1.0 { (sy, su) } else { line };
            let (Some(p), Some(v), Some(&kp), Some(&kv), Some(&o)) = (
                out.position.get_mut(i),
                out.velocity.get_mut(i),
                known_p.get(i),
                known_v.get(i),
                self.origin.get(i),
            ) else {
                continue;
            };
            *p = o + p0 + v0 * s + kp;
            *v = v0 + kv;
        }
        let finite = out
            .position
            .iter()
            .chain(&out.velocity)
            .all(|x| x.is_finite());
        finite.then_some(out)
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::indexing_slicing)]
mod tests {
    use super::*;
    use crate::sim::noise::Gaussian;

    /// One ballistic arc of `n` samples 5 ms apart with noise `sp` (m), `sv`
    /// (m/s) from `rng`, fitted with weight `w`.
    fn noisy_arc(n: usize, sp: f64, sv: f64, w: f64, rng: &mut Gaussian) -> ArcFit {
        let (dt, g) = (0.005, 9.81);
        let mut fit = ArcFit::new(w);
        let (mut p, mut v) = ([0.2, 0.0, 0.7], [0.5, -0.1, 2.0]);
        for k in 0..n {
            let mut pm = p;
            let mut vm = v;
            for x in &mut pm {
                *x += sp * rng.normal();
            }
            for x in &mut vm {
                *x += sv * rng.normal();
            }
            fit.add(k as f64 * dt, pm, vm);
            fit.hold([0.0, 0.0, -g]);
            for i in 0..3 {
                p[i] += v[i] * dt;
            }
            p[2] -= 0.5 * g * dt * dt;
            v[2] -= g * dt;
        }
        fit
    }

    /// The fit's residual recovers a known position noise variance `σ_p²`:
    /// averaged over 400 arcs of 80 samples within 2 % (the mean of 400
    /// estimates of relative spread `sqrt(2/dof)` ≈ 6.5 % has 0.33 %), with
    /// the velocity samples weighted `w = (σ_p/σ_v)²` and with positions
    /// alone (`w = 0`, the velocity noise then irrelevant); without noise
    /// it is zero up to rounding (7.5e-18 m²: σ 3e-9 m), and `None` below
    /// its degrees of freedom.
    #[test]
    fn noise_variance_recovers_a_known_sigma() {
        let mut rng = Gaussian::new(7);
        for (sp, sv, w) in [
            (0.005, 0.05, 0.01),
            (0.002, 0.1, 0.0004),
            (0.005, 0.05, 0.0),
            (0.01, 1.0, 0.0),
        ] {
            let trials = 400;
            let mean = (0..trials)
                .map(|_| noisy_arc(80, sp, sv, w, &mut rng).noise_variance().unwrap())
                .sum::<f64>()
                / trials as f64;
            assert!(
                (mean / (sp * sp) - 1.0).abs() < 0.02,
                "σ_p {sp}, σ_v {sv}, w {w}: sqrt(mean) {}",
                mean.sqrt()
            );
        }
        let clean = noisy_arc(80, 0.0, 0.0, 0.01, &mut rng);
        assert!(clean.noise_variance().unwrap() < 1e-16);
        assert_eq!(
            noisy_arc(1, 0.005, 0.05, 0.01, &mut rng).noise_variance(),
            None
        );
        assert!(noisy_arc(2, 0.005, 0.05, 0.01, &mut rng)
            .noise_variance()
            .is_some());
        assert_eq!(
            noisy_arc(2, 0.005, 0.05, 0.0, &mut rng).noise_variance(),
            None
        );
        assert_eq!(ArcFit::new(0.01).noise_variance(), None);
    }

    /// The marked state is what the whole fit says of the mark's time: on
    /// a noise-free arc the exact state there, before and after more
    /// samples; with noise it moves as later samples arrive, and it is
    /// `None` without a mark and after a restart.
    #[test]
    fn at_mark_is_the_fitted_state_at_the_mark() {
        let mut rng = Gaussian::new(1);
        let (dt, g) = (0.005, 9.81);
        let state = |k: usize| {
            let s = k as f64 * dt;
            (
                [0.2 + 0.5 * s, -0.1 * s, 0.7 + 2.0 * s - 0.5 * g * s * s],
                [0.5, -0.1, 2.0 - g * s],
            )
        };
        for noisy in [false, true] {
            let mut fit = ArcFit::new(0.01);
            assert!(fit.at_mark().is_none());
            let mut at_40 = None;
            for k in 0..80 {
                let (mut p, v) = state(k);
                if noisy {
                    p[0] += 0.005 * rng.normal();
                }
                fit.add(k as f64 * dt, p, v);
                fit.hold([0.0, 0.0, -g]);
                if k == 40 {
                    fit.mark();
                    at_40 = fit.at_mark();
                    assert_eq!(
                        at_40.map(|s| s.position),
                        fit.latest().map(|l| l.1.position)
                    );
                }
            }
            let (p, v) = state(40);
            let later = fit.at_mark().unwrap();
            if noisy {
                assert_ne!(later.position[0], at_40.unwrap().position[0]);
            } else {
                for i in 0..3 {
                    assert!((later.position[i] - p[i]).abs() < 1e-12, "{later:?}");
                    assert!((later.velocity[i] - v[i]).abs() < 1e-12, "{later:?}");
                }
            }
            fit.clear();
            assert!(fit.at_mark().is_none());
        }
    }
}
