//! The ground under the robot: piecewise constant in `x`, flat between
//! steps ([`Ground`], [`GroundStep`]), and the stretch of it a flying foot
//! is over, whose edges the plants watch as integrator guards.

use super::error::SimError;
use super::scenario::{quantity, ScenarioError, ScenarioField};
use serde::Serialize;

/// The ground: height 0 for `x` below the first step, rising by each step's
/// `rise` from its `x` on (a piecewise-constant `z_g(x)`).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Ground {
    /// Steps sorted by position.
    steps: Vec<GroundStep>,
}

/// One step of the ground.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct GroundStep {
    /// Where the step is (m).
    pub x: f64,
    /// How much the ground rises there (m); negative for a step down.
    pub rise: f64,
}

impl GroundStep {
    /// The spelling `RISE[m]@X[m]`, e.g.
    /// `0.12m@2m`; a negative rise steps down.
    pub fn parse(text: &str) -> Result<GroundStep, String> {
        let err =
            || format!("`{text}` is not RISE@POSITION, e.g. 0.12m@2m (negative rise: a step down)");
        let (rise, x) = text.split_once('@').ok_or_else(err)?;
        Ok(GroundStep {
            x: quantity(x, "m").ok_or_else(err)?,
            rise: quantity(rise, "m").ok_or_else(err)?,
        })
    }
}

/// The stretch of ground around a point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Segment {
    /// Its height (m).
    pub level: f64,
    /// The edge behind (m), `None` if it extends to −∞.
    pub x_lo: Option<f64>,
    /// The edge ahead (m), `None` if it extends to +∞.
    pub x_hi: Option<f64>,
}

impl Ground {
    /// Flat ground at height 0.
    pub fn flat() -> Ground {
        Ground::default()
    }

    /// Ground with `steps` (in any order); each position finite and
    /// different, each rise finite.
    pub fn new(mut steps: Vec<GroundStep>) -> Result<Ground, ScenarioError> {
        for s in &steps {
            if !s.x.is_finite() || !s.rise.is_finite() {
                return Err(ScenarioError::Invalid {
                    field: ScenarioField::Step,
                    why: format!(
                        "position {:?} m and rise {:?} m must be finite",
                        s.x, s.rise
                    ),
                });
            }
        }
        steps.sort_by(|a, b| a.x.total_cmp(&b.x));
        if let Some(w) = steps.windows(2).find(|w| w[0].x == w[1].x) {
            return Err(ScenarioError::Invalid {
                field: ScenarioField::Step,
                why: format!(
                    "two steps at x = {:?} m; give one with the total rise",
                    w[0].x
                ),
            });
        }
        Ok(Ground { steps })
    }

    /// The steps, sorted by position.
    pub fn steps(&self) -> &[GroundStep] {
        &self.steps
    }

    /// The height at `x` (m); an edge belongs to the segment ahead of it.
    pub fn level(&self, x: f64) -> f64 {
        self.segment(x).level
    }

    /// The segment holding `x`.
    pub fn segment(&self, x: f64) -> Segment {
        let i = self.steps.partition_point(|s| s.x <= x);
        let level = self.steps[..i].iter().map(|s| s.rise).sum();
        Segment {
            level,
            x_lo: i.checked_sub(1).map(|j| self.steps[j].x),
            x_hi: self.steps.get(i).map(|s| s.x),
        }
    }
}

/// The stretch of ground a flying foot is over: height `level` on
/// `[x_lo, x_hi)` (m), with ±1e300 for an end that does not come, so that
/// the edges can be guards of the integrator.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Stretch {
    pub level: f64,
    pub x_lo: f64,
    pub x_hi: f64,
}

impl Stretch {
    /// Checks the foot at `foot_x`, height `foot_z` (m) moving at time `t`
    /// (s) from this stretch onto `new`: onto higher ground with the foot
    /// below its top, the foot strikes the step's riser.
    pub(crate) fn cross(
        self,
        new: Stretch,
        foot_x: f64,
        foot_z: f64,
        t: f64,
    ) -> Result<(), SimError> {
        if new.level > self.level && foot_z < new.level {
            let edge = if foot_x >= self.x_hi {
                self.x_hi
            } else {
                self.x_lo
            };
            return Err(SimError::RiserStrike {
                t,
                x: edge,
                depth: new.level - foot_z,
            });
        }
        Ok(())
    }
}

impl Ground {
    /// The stretch holding `x`, with finite sentinel edges.
    pub(crate) fn stretch(&self, x: f64) -> Stretch {
        /// A sentinel edge position for a segment that does not end (m).
        const FAR: f64 = 1e300;
        let seg = self.segment(x);
        Stretch {
            level: seg.level,
            x_lo: seg.x_lo.unwrap_or(-FAR),
            x_hi: seg.x_hi.unwrap_or(FAR),
        }
    }
}
