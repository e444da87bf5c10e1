//! How much of each flight phase the thrust spends at `F_max`.
//!
//! *The thrust saturating over a whole phase* is defined as: the CLF-QP
//! thrust equals `F_max` over at least [`SATURATED`] of the phase's
//! duration. Not all of it, because at the apex `A_clf = 2 η zd cos θ`
//! vanishes and the QP's smoothing weight `p > 0` returns the thrust to
//! `F_ref = F_min` in the last microseconds before the apex (docs/model.md
//! §4), so a phase is never at `F_max` to its very end. With less than
//! 99 % at `F_max` the controller reaches the desired energy inside the
//! phase; past it the energy error is carried to the apex.
//!
//! ```text
//! σ_phase = (time with F_t(t) = F_max) / (phase duration)
//! ```
//!
//! Measured on the dense output of the full step ([`PoincareMap::step_recorded`]):
//! each accepted step is sampled at 16 points and every change of
//! `F_t = F_max` between samples is bisected to 1e-14 s.

use crate::controller::Phase;
use crate::integrate::Step;
use crate::model::map::{Apex, MapError, PoincareMap, Recorder, StepReport};
use crate::model::phases::Flight;

/// The fraction of a flight phase at `F_max` from which the phase counts
/// as saturated.
pub const SATURATED: f64 = 0.99;

/// Sub-intervals each accepted step is sampled at.
const SAMPLES: usize = 16;

/// Sums the time at `F_max` in descent and ascent.
struct SaturatedTime {
    f_max: f64,
    /// Seconds at `F_max` in descent, ascent.
    time: [f64; 2],
}

impl Recorder for SaturatedTime {
    fn flight<const M: usize>(&mut self, sys: &Flight, step: &Step<'_, M>) {
        let slot = match sys.phase {
            Phase::Descent => 0,
            Phase::Ascent => 1,
            _ => return,
        };
        let dense = step.dense();
        let f_max = self.f_max;
        let at_max = |t: f64| sys.thrust(t, &dense.eval(t)) >= f_max;
        let (t0, t1) = (step.t0(), step.t1());
        let mut a = t0;
        let mut sa = at_max(a);
        for i in 1..=SAMPLES {
            let b = t0 + (t1 - t0) * i as f64 / SAMPLES as f64;
            let sb = at_max(b);
            if sa == sb {
                if sa {
                    self.time[slot] += b - a;
                }
            } else {
                // Bisect the switch.
                let (mut lo, mut hi) = (a, b);
                while hi - lo > 1e-14 {
                    let mid = 0.5 * (lo + hi);
                    if at_max(mid) == sa {
                        lo = mid;
                    } else {
                        hi = mid;
                    }
                }
                let switch = 0.5 * (lo + hi);
                self.time[slot] += if sa { switch - a } else { b - switch };
            }
            (a, sa) = (b, sb);
        }
    }
}

/// One full step from `apex` with the fractions `[σ_descent, σ_ascent]`
/// of each flight phase at `F_max`.
pub fn saturated_step(
    map: &mut PoincareMap,
    apex: Apex,
    u: f64,
    h_d: f64,
) -> Result<(StepReport, [f64; 2]), MapError> {
    let mut rec = SaturatedTime {
        f_max: map.params().f_max,
        time: [0.0; 2],
    };
    let report = map.step_recorded(apex, u, h_d, &mut rec)?;
    let frac = |t: f64, d: f64| {
        if d > 0.0 {
            (t / d).clamp(0.0, 1.0)
        } else {
            0.0
        }
    };
    Ok((
        report,
        [
            frac(rec.time[0], report.t_descent),
            frac(rec.time[1], report.t_ascent),
        ],
    ))
}
