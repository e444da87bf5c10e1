//! What one run varies: its length, the target and its changes, force
//! pulses, the ground, an attitude lag and sensor noise ([`Scenario`]),
//! and the command line's spellings of the disturbances:
//!
//! ```text
//! --push 10N@3s+0.1s     force (N) @ start (s) + duration (s)
//! --step 0.12m@2m        rise (m) @ position (m); negative rise: a step down
//! --retarget 1@5s        new forward velocity (m/s) @ time (s); 0.4,0.3@5s in 3-D
//! --noise 0.005          position σ (m); velocity σ = 10 × that (per s) …
//! --noise 0.005,0.05     … or given: position σ (m), velocity σ (m/s)
//! ```
//!
//! read by [`Push::parse`], [`GroundStep::parse`](super::GroundStep::parse),
//! [`Retarget::parse`] and [`Noise::parse`]. Units are optional; when given
//! they must be the ones shown.

use super::ground::Ground;
use crate::controller::{self, Target};
use crate::ErrorClass;
use serde::Serialize;

/// A horizontal force pulse on the mass.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Push {
    /// The force `(F_x, F_y)` (N).
    pub force: [f64; 2],
    /// When it starts (s).
    pub start: f64,
    /// How long it lasts (s).
    pub duration: f64,
}

impl Push {
    /// The spelling `F[N]@T[s]+D[s]`, the force along `axis` (0: x, 1: y).
    pub fn parse(text: &str, axis: usize) -> Result<Push, String> {
        let err = || {
            format!("`{text}` is not FORCE@START+DURATION, e.g. 10N@3s+0.1s (N, s; duration > 0)")
        };
        let (f, rest) = text.split_once('@').ok_or_else(err)?;
        let (start, duration) = rest.split_once('+').ok_or_else(err)?;
        let (f, start, duration) = (
            quantity(f, "N").ok_or_else(err)?,
            quantity(start, "s").ok_or_else(err)?,
            quantity(duration, "s").ok_or_else(err)?,
        );
        if start < 0.0 || duration <= 0.0 {
            return Err(err());
        }
        let mut force = [0.0; 2];
        force[axis.min(1)] = f;
        Ok(Push {
            force,
            start,
            duration,
        })
    }
}

/// A change of the target velocity.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Retarget {
    /// From when (s).
    pub t: f64,
    /// New forward velocity (m/s).
    pub v_x: f64,
    /// New lateral velocity (m/s).
    pub v_y: f64,
}

impl Retarget {
    /// The spelling `VX[,VY]@T[s]`.
    pub fn parse(text: &str) -> Result<Retarget, String> {
        let err =
            || format!("`{text}` is not VX@TIME or VX,VY@TIME, e.g. 1@5s or 0.4,0.3@5s (m/s, s)");
        let (v, t) = text.split_once('@').ok_or_else(err)?;
        let (vx, vy) = match v.split_once(',') {
            Some((a, b)) => (a, Some(b)),
            None => (v, None),
        };
        let t = quantity(t, "s").ok_or_else(err)?;
        if t < 0.0 {
            return Err(err());
        }
        Ok(Retarget {
            t,
            v_x: quantity(vx, "m/s").ok_or_else(err)?,
            v_y: match vy {
                Some(b) => quantity(b, "m/s").ok_or_else(err)?,
                None => 0.0,
            },
        })
    }
}

/// Seeded Gaussian noise on the measured position and velocity.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct Noise {
    /// Standard deviation of each position component (m).
    pub position: f64,
    /// Standard deviation of each velocity component (m/s).
    pub velocity: f64,
    /// Seed of the generator.
    pub seed: u64,
}

impl Noise {
    /// The spelling `POS[,VEL]`, with the seed.
    pub fn parse(text: &str, seed: u64) -> Result<Noise, String> {
        let err = || {
            format!(
                "`{text}` is not POSITION_SIGMA or POSITION_SIGMA,VELOCITY_SIGMA, e.g. 0.005 or \
                 0.005,0.05 (m, m/s; ≥ 0)"
            )
        };
        let (pos, vel) = match text.split_once(',') {
            Some((a, b)) => (
                quantity(a, "m").ok_or_else(err)?,
                Some(quantity(b, "m/s").ok_or_else(err)?),
            ),
            None => (quantity(text, "m").ok_or_else(err)?, None),
        };
        let vel = vel.unwrap_or(10.0 * pos);
        if pos < 0.0 || vel < 0.0 {
            return Err(err());
        }
        Ok(Noise {
            position: pos,
            velocity: vel,
            seed,
        })
    }
}

/// A number with an optional unit suffix.
pub(super) fn quantity(text: &str, unit: &str) -> Option<f64> {
    let t = text.trim();
    let t = t.strip_suffix(unit).unwrap_or(t).trim();
    let v: f64 = t.parse().ok()?;
    v.is_finite().then_some(v)
}

/// Everything one run varies.
#[derive(Clone, Debug, PartialEq)]
pub struct Scenario {
    /// Length of the run (s).
    pub duration: f64,
    /// The target at the start.
    pub target: Target,
    /// Apex height the run starts at (m, world).
    pub start_height: f64,
    /// Horizontal velocity the run starts with (m/s).
    pub start_velocity: [f64; 2],
    /// Target changes, in any order (of two at the same time, the one
    /// listed last holds).
    pub retargets: Vec<Retarget>,
    /// Force pulses.
    pub pushes: Vec<Push>,
    /// The ground.
    pub ground: Ground,
    /// Attitude (leg-angle) lag time constant (s); 0 for none.
    pub lag: f64,
    /// The attitude lag the controller is told and models (s;
    /// [`Controller::with_attitude_lag`](crate::controller::Controller::with_attitude_lag)):
    /// `None` is the plant's [`Scenario::lag`] on the SLIP plant with the
    /// flight-arc estimator, and 0 (no model) with
    /// [`Estimator::None`](controller::Estimator::None) (the paper's
    /// controller) and on the rigid plant, whose leg follows its attitude
    /// loop ([`Scenario::modelled_lag`]).
    pub lag_model: Option<f64>,
    /// Sensor noise.
    pub noise: Noise,
    /// The controller's estimator of the apex state
    /// ([`controller::Estimator::DEFAULT`], the flight-arc fit; `None` for
    /// the paper's direct measurement).
    pub estimator: controller::Estimator,
    /// Whether the per-tick trajectory is kept.
    pub record: bool,
}

impl Scenario {
    /// A run of `duration` (s) towards `target`, started at the target's
    /// apex and velocity, on flat ground, without disturbances.
    pub fn new(duration: f64, target: Target) -> Scenario {
        Scenario {
            duration,
            target,
            start_height: target.h_d,
            start_velocity: [target.v_x, target.v_y],
            retargets: Vec::new(),
            pushes: Vec::new(),
            ground: Ground::flat(),
            lag: 0.0,
            lag_model: None,
            noise: Noise::default(),
            estimator: controller::Estimator::DEFAULT,
            record: false,
        }
    }

    /// The attitude lag the controller models (s) on the SLIP plant:
    /// [`Scenario::lag_model`], by default the plant's lag with the
    /// flight-arc estimator and 0 with `none`.
    pub fn modelled_lag(&self) -> f64 {
        self.lag_model.unwrap_or(match self.estimator {
            controller::Estimator::None => 0.0,
            controller::Estimator::Arc { .. } => self.lag,
        })
    }

    /// Checks the values (the ground is checked when built).
    pub fn validate(&self) -> Result<(), ScenarioError> {
        let bad = |field, why: String| Err(ScenarioError::Invalid { field, why });
        if !(self.duration.is_finite() && self.duration > 0.0 && self.duration <= 1e5) {
            return bad(
                ScenarioField::Duration,
                format!("{:?} s must be in (0, 1e5]", self.duration),
            );
        }
        let t = self.target;
        if !(t.h_d.is_finite() && t.v_x.is_finite() && t.v_y.is_finite()) {
            return bad(ScenarioField::Target, format!("{t:?} must be finite"));
        }
        if !(self.start_height.is_finite() && self.start_velocity.iter().all(|v| v.is_finite())) {
            return bad(
                ScenarioField::Start,
                "the start state must be finite".into(),
            );
        }
        for p in &self.pushes {
            if !(p.force.iter().all(|f| f.is_finite())
                && p.start.is_finite()
                && p.start >= 0.0
                && p.duration.is_finite()
                && p.duration > 0.0)
            {
                return bad(
                    ScenarioField::Push,
                    format!(
                        "force {:?} N, start {:?} s, duration {:?} s: force finite, start ≥ 0, \
                         duration > 0",
                        p.force, p.start, p.duration
                    ),
                );
            }
        }
        for r in &self.retargets {
            if !(r.t.is_finite() && r.t >= 0.0 && r.v_x.is_finite() && r.v_y.is_finite()) {
                return bad(
                    ScenarioField::Retarget,
                    format!(
                        "{:?} m/s, {:?} m/s at {:?} s: time ≥ 0 and velocities finite",
                        r.v_x, r.v_y, r.t
                    ),
                );
            }
        }
        if !(self.lag.is_finite() && self.lag >= 0.0) {
            return bad(ScenarioField::Lag, format!("{:?} s must be ≥ 0", self.lag));
        }
        if let Some(model) = self.lag_model {
            if !(model.is_finite() && model >= 0.0) {
                return bad(ScenarioField::LagModel, format!("{model:?} s must be ≥ 0"));
            }
        }
        let n = self.noise;
        if !(n.position.is_finite()
            && n.position >= 0.0
            && n.velocity.is_finite()
            && n.velocity >= 0.0)
        {
            return bad(
                ScenarioField::Noise,
                format!("{:?} m, {:?} m/s must be ≥ 0", n.position, n.velocity),
            );
        }
        Ok(())
    }

    /// The target at time `t` (s): the last change at or before `t`.
    pub fn target_at(&self, t: f64) -> Target {
        let mut target = self.target;
        let mut latest = f64::NEG_INFINITY;
        for r in &self.retargets {
            if r.t <= t && r.t >= latest {
                latest = r.t;
                target.v_x = r.v_x;
                target.v_y = r.v_y;
            }
        }
        target
    }

    /// The total push force over `(ta, tb)` (constant there when no push
    /// starts or ends inside).
    pub(super) fn force(&self, ta: f64, tb: f64) -> [f64; 2] {
        let mid = 0.5 * (ta + tb);
        let mut f = [0.0; 2];
        for p in &self.pushes {
            if p.start <= mid && mid < p.start + p.duration {
                f[0] += p.force[0];
                f[1] += p.force[1];
            }
        }
        f
    }
}

/// The quantity of a run a [`ScenarioError`] is about.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ScenarioField {
    /// The length of the run.
    Duration,
    /// The target at the start.
    Target,
    /// The start state.
    Start,
    /// A force pulse.
    Push,
    /// A change of the target velocity.
    Retarget,
    /// The attitude lag.
    Lag,
    /// The attitude lag the controller models.
    LagModel,
    /// The sensor noise.
    Noise,
    /// A step in the ground.
    Step,
    /// Planar or 3-D.
    Dimension,
    /// The apex the run starts at.
    Height,
    /// The plant's own parameters.
    Plant,
}

impl ScenarioField {
    /// The quantity in words, as messages name it.
    pub fn name(self) -> &'static str {
        match self {
            ScenarioField::Duration => "duration",
            ScenarioField::Target => "target",
            ScenarioField::Start => "start",
            ScenarioField::Push => "push",
            ScenarioField::Retarget => "retarget",
            ScenarioField::Lag => "lag",
            ScenarioField::LagModel => "lag model",
            ScenarioField::Noise => "noise",
            ScenarioField::Step => "ground step",
            ScenarioField::Dimension => "dimension",
            ScenarioField::Height => "height",
            ScenarioField::Plant => "plant",
        }
    }
}

impl std::fmt::Display for ScenarioField {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// A scenario value that cannot be run. Its message is the quantity
/// ([`ScenarioError::field`]), then what is wrong with it
/// ([`ScenarioError::detail`]).
#[derive(Clone, Debug, PartialEq)]
pub enum ScenarioError {
    /// A value breaks its rule.
    Invalid {
        /// The quantity.
        field: ScenarioField,
        /// What is wrong.
        why: String,
    },
    /// A planar run with a lateral target, velocity or push.
    Lateral,
    /// More ticks than one run may take ([`MAX_TICKS`](super::MAX_TICKS),
    /// or [`MAX_RECORDED_TICKS`](super::MAX_RECORDED_TICKS) when the
    /// trajectory is kept).
    TooManyTicks {
        /// Length of the run (s).
        duration: f64,
        /// Controller rate (Hz).
        rate_hz: f64,
        /// `duration · rate_hz`.
        ticks: f64,
        /// The most ticks allowed.
        limit: f64,
        /// Whether the trajectory is kept.
        recorded: bool,
    },
    /// The controller's constants are invalid.
    Controller(controller::ConfigError),
}

impl ScenarioError {
    /// The quantity the error is about; `None` for the controller's
    /// constants, whose message names its own.
    pub fn field(&self) -> Option<ScenarioField> {
        match self {
            ScenarioError::Invalid { field, .. } => Some(*field),
            ScenarioError::Lateral => Some(ScenarioField::Dimension),
            ScenarioError::TooManyTicks { .. } => Some(ScenarioField::Duration),
            ScenarioError::Controller(_) => None,
        }
    }

    /// What is wrong, without the quantity.
    pub fn detail(&self) -> String {
        match self {
            ScenarioError::Invalid { why, .. } => why.clone(),
            ScenarioError::Lateral => "a planar run has no lateral target, velocity or push".into(),
            ScenarioError::TooManyTicks {
                duration,
                rate_hz,
                ticks,
                limit,
                recorded,
            } => format!(
                "{duration:?} s at {rate_hz:?} Hz is {ticks:.3e} ticks, more than {limit:.0e}{}",
                if *recorded {
                    " when the trajectory is kept"
                } else {
                    ""
                }
            ),
            ScenarioError::Controller(e) => e.to_string(),
        }
    }
}

impl std::fmt::Display for ScenarioError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self.field() {
            Some(field) => write!(f, "{field}: {}", self.detail()),
            None => f.write_str(&self.detail()),
        }
    }
}

impl std::error::Error for ScenarioError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            ScenarioError::Controller(e) => Some(e),
            _ => None,
        }
    }
}

impl From<controller::ConfigError> for ScenarioError {
    fn from(e: controller::ConfigError) -> Self {
        ScenarioError::Controller(e)
    }
}

/// Every scenario error is bad input: a run that cannot be started as
/// asked.
impl ErrorClass for ScenarioError {
    fn is_input(&self) -> bool {
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::GroundStep;

    #[test]
    fn spellings() {
        let p = Push::parse("10N@3s+0.1s", 0).unwrap();
        assert_eq!((p.force, p.start, p.duration), ([10.0, 0.0], 3.0, 0.1));
        let p = Push::parse("-5@1+0.2", 1).unwrap();
        assert_eq!(p.force, [0.0, -5.0]);
        for bad in [
            "10N@3s",
            "10N@-1s+0.1s",
            "10N@3s+0s",
            "xN@3s+1s",
            "10kN@3s+0.1s",
            "inf@1+1",
        ] {
            assert!(Push::parse(bad, 0).is_err(), "{bad}");
        }
        let s = GroundStep::parse("0.12m@2m").unwrap();
        assert_eq!((s.rise, s.x), (0.12, 2.0));
        assert_eq!(GroundStep::parse("-0.05@4").unwrap().rise, -0.05);
        assert!(GroundStep::parse("0.12m").is_err());
        let r = Retarget::parse("0.4,0.3@2s").unwrap();
        assert_eq!((r.v_x, r.v_y, r.t), (0.4, 0.3, 2.0));
        assert_eq!(Retarget::parse("1@5").unwrap().v_y, 0.0);
        assert!(Retarget::parse("1@-5").is_err());
        let n = Noise::parse("0.005", 3).unwrap();
        assert_eq!((n.position, n.velocity, n.seed), (0.005, 0.05, 3));
        assert_eq!(Noise::parse("0.005,0.02", 0).unwrap().velocity, 0.02);
        assert!(Noise::parse("-1", 0).is_err());
    }
}
