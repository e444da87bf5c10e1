//! How far the apex state the controller decided on is from the plant's
//! true apex (docs/model.md §8, *estimate errors*).

use super::record::SimResult;
use super::scenario::Scenario;
use serde::Serialize;

/// Largest distance in time (s) between a decision's estimated apex time
/// and the true apex it is paired with; a decision with no true apex that
/// near (the run's start, whose apex is not an event) is left out.
pub const PAIR_WINDOW: f64 = 0.1;

/// The RMS and the largest absolute value of one error (its unit).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct ErrorStats {
    /// `sqrt(mean e²)`; 0 without pairs.
    pub rms: f64,
    /// `max |e|`; 0 without pairs.
    pub max: f64,
}

impl ErrorStats {
    fn of(errors: impl Iterator<Item = f64>) -> ErrorStats {
        let (mut n, mut sum, mut max) = (0usize, 0.0, 0.0_f64);
        for e in errors {
            n += 1;
            sum += e * e;
            max = max.max(e.abs());
        }
        if n == 0 {
            return ErrorStats::default();
        }
        ErrorStats {
            rms: (sum / n as f64).sqrt(),
            max,
        }
    }
}

/// The errors of the apex state the controller used against the plant's
/// true apexes, over a run.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct EstimateErrors {
    /// Decisions paired with a true apex.
    pub count: usize,
    /// Forward velocity: decided `xd` − true apex `vx` (m/s).
    pub vx: ErrorStats,
    /// Lateral velocity: decided `yd` − true apex `vy` (m/s).
    pub vy: ErrorStats,
    /// Apex height: decided `z` − true apex `z` (m).
    pub z: ErrorStats,
    /// What the errors do to the motion: true apex `vx` − the target's
    /// `v_x` at that apex (m/s), over every true apex.
    pub tracking_vx: ErrorStats,
}

/// The estimate errors of `result`: each apex decision paired with the
/// plant's true apex nearest its estimated apex time (within
/// [`PAIR_WINDOW`]); and the true apexes' `vx` against the target of
/// `scenario`.
pub fn estimate_errors(result: &SimResult, scenario: &Scenario) -> EstimateErrors {
    let mut pairs = Vec::new();
    for d in &result.decisions {
        let nearest = result
            .apexes
            .iter()
            .min_by(|a, b| (a.t - d.t).abs().total_cmp(&(b.t - d.t).abs()));
        if let Some(a) = nearest.filter(|a| (a.t - d.t).abs() <= PAIR_WINDOW) {
            pairs.push((d.velocity[0] - a.vx, d.velocity[1] - a.vy, d.z - a.z));
        }
    }
    EstimateErrors {
        count: pairs.len(),
        vx: ErrorStats::of(pairs.iter().map(|p| p.0)),
        vy: ErrorStats::of(pairs.iter().map(|p| p.1)),
        z: ErrorStats::of(pairs.iter().map(|p| p.2)),
        tracking_vx: ErrorStats::of(
            result
                .apexes
                .iter()
                .map(|a| a.vx - scenario.target_at(a.t).v_x),
        ),
    }
}
