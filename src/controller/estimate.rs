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
//! commanded leg realised exactly (no attitude lag) every estimate is the
//! measurement up to rounding. The variance of the velocity estimate is
//! `σ_p² / (S2 − S1²/n + w n)`: for `N` position samples over `T` alone,
//! `12 σ_p² / (N T²)` for large `N`.
//!
//! A measurement that is not finite is skipped (the known motion still
//! advances over its tick); a fit whose sums overflow starts again from the
//! next sample. The fit restarts at every liftoff.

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
    /// The acceleration held since `t_last` (m/s²).
    accel: [f64; 3],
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
            accel: [0.0; 3],
            known_v: [0.0; 3],
            known_p: [0.0; 3],
            origin: [0.0; 3],
            n: 0.0,
            s1: 0.0,
            s2: 0.0,
            sy: [0.0; 3],
            ssy: [0.0; 3],
            su: [0.0; 3],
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

    /// Whether an arc is under way.
    pub fn started(&self) -> bool {
        self.started
    }

    /// Sets the acceleration (m/s²) held from the last sample on (the
    /// command just sent).
    pub fn hold(&mut self, accel: [f64; 3]) {
        self.accel = accel;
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
        for ((v, p), &a) in self
            .known_v
            .iter_mut()
            .zip(self.known_p.iter_mut())
            .zip(&self.accel)
        {
            *p += *v * h + 0.5 * a * h * h;
            *v += a * h;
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
        }
        let sums = [self.s1, self.s2]
            .iter()
            .chain(&self.sy)
            .chain(&self.ssy)
            .chain(&self.su)
            .chain(&self.known_p)
            .chain(&self.known_v)
            .all(|x| x.is_finite());
        if !sums {
            // Overflowed sums (an extreme sample): start again from the next.
            self.clear();
            return None;
        }
        self.estimate()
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

    /// The fitted state at `t_0` (`first`) or at the latest time.
    fn state(&self, first: bool) -> Option<ArcState> {
        if !self.started || self.n < 1.0 {
            return None;
        }
        let (s, known_p, known_v) = if first {
            (0.0, [0.0; 3], [0.0; 3])
        } else {
            (self.t_last - self.t0, self.known_p, self.known_v)
        };
        let w = self.weight;
        let m11 = self.s2 + w * self.n;
        let det = self.n * m11 - self.s1 * self.s1;
        if !(det > 0.0 && det.is_finite()) {
            return None;
        }
        let mut out = ArcState {
            position: [0.0; 3],
            velocity: [0.0; 3],
            samples: self.n as u32,
        };
        for i in 0..3 {
            let (Some(&sy), Some(&ssy), Some(&su)) =
                (self.sy.get(i), self.ssy.get(i), self.su.get(i))
            else {
                continue;
            };
            let (p0, v0) = if self.n == 1.0 {
                // One sample (w > 0): the sample itself, without rounding.
                (sy, su)
            } else {
                let r1 = ssy + w * su;
                (
                    (m11 * sy - self.s1 * r1) / det,
                    (self.n * r1 - self.s1 * sy) / det,
                )
            };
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
