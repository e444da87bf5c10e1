//! Sampled trajectories of one hop, for plots and for CSV output: the state,
//! the leg angle, the thrust and the ground force on a regular time grid
//! read off the integrator's dense output (the same trajectory the map
//! reports on).

use crate::integrate::{State, Step};
use crate::model::map::{Apex, MapError, PoincareMap, Recorder, StepReport};
use crate::model::phases::{ix, Flight, Phase, Stance};
use serde::Serialize;

/// One sample of a hop.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Sample {
    /// Time from the apex (s).
    pub t: f64,
    /// The phase.
    pub phase: Phase,
    /// Horizontal position (m).
    pub x: f64,
    /// Height (m).
    pub z: f64,
    /// Horizontal velocity (m/s).
    pub xd: f64,
    /// Vertical velocity (m/s).
    pub zd: f64,
    /// Leg angle from the vertical, foot ahead positive (rad).
    pub theta: f64,
    /// Total thrust along the leg (N).
    pub thrust: f64,
    /// Ground force on the foot, horizontal and vertical (N); zero in flight.
    pub ground_force: [f64; 2],
}

/// Samples at `k dt` as the map steps, each phase up to its own end.
struct Sampler {
    dt: f64,
    next: usize,
    samples: Vec<Sample>,
}

/// Most samples one hop may be cut into.
pub const MAX_SAMPLES: usize = 1_000_000;

impl Sampler {
    fn sample_step<const M: usize>(
        &mut self,
        step: &Step<'_, M>,
        mut at: impl FnMut(f64, &State<M>) -> Sample,
    ) {
        let dense = step.dense();
        loop {
            let t = self.next as f64 * self.dt;
            if t > step.t1() || self.samples.len() >= MAX_SAMPLES {
                break;
            }
            let y = if t == step.t1() {
                *step.y1()
            } else {
                dense.eval(t)
            };
            self.samples.push(at(t, &y));
            self.next += 1;
        }
    }
}

impl Recorder for Sampler {
    fn flight<const M: usize>(&mut self, sys: &Flight, step: &Step<'_, M>) {
        self.sample_step(step, |t, y| Sample {
            t,
            phase: sys.phase,
            x: y[ix::X],
            z: y[ix::Z],
            xd: y[ix::XD],
            zd: y[ix::ZD],
            theta: sys.leg.angle(t),
            thrust: sys.thrust(t, y),
            ground_force: [0.0, 0.0],
        });
    }

    fn stance<const M: usize>(&mut self, sys: &Stance, step: &Step<'_, M>) {
        let f_min = sys.f_min();
        self.sample_step(step, |t, y| {
            let leg = sys.leg(y);
            Sample {
                t,
                phase: Phase::Stance,
                x: y[ix::X],
                z: y[ix::Z],
                xd: y[ix::XD],
                zd: y[ix::ZD],
                theta: sys.angle(y),
                thrust: f_min,
                ground_force: [leg.force * leg.e[0], leg.force * leg.e[1]],
            }
        });
    }
}

/// One map step from `apex` with touchdown command `u` towards `h_d`, with
/// the trajectory sampled every `dt` seconds from the apex (at most
/// [`MAX_SAMPLES`]); a `dt` that is not a positive number is refused.
pub fn sample_step(
    map: &mut PoincareMap,
    apex: Apex,
    u: f64,
    h_d: f64,
    dt: f64,
) -> Result<(StepReport, Vec<Sample>), MapError> {
    if !(dt.is_finite() && dt > 0.0) {
        return Err(MapError::NonFiniteInput {
            name: "dt",
            value: dt,
        });
    }
    let mut s = Sampler {
        dt,
        next: 0,
        samples: Vec::new(),
    };
    let report = map.step_recorded(apex, u, h_d, &mut s)?;
    Ok((report, s.samples))
}
