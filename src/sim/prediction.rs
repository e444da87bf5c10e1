//! How far a run strays from the S2S model its gains were designed on.

use super::record::SimResult;
use serde::Serialize;

/// The S2S prediction error of one step (paper eq. 18), per plane.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct PredictionError {
    /// Time of the decision's apex (s).
    pub t: f64,
    /// `δ_k = xd_{k+1} − (A e_k + B (u_k − u*) + v_d)`, `e_k = xd_k − v_d`,
    /// per plane `(x, y)` (m/s); `null` where the look-up failed.
    pub delta: [Option<f64>; 2],
}

/// The S2S prediction errors of a run and their bound.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PredictionErrors {
    /// One per pair of consecutive apex decisions.
    pub steps: Vec<PredictionError>,
    /// `max_k |δ_k|` over both planes (m/s), 0 without steps.
    pub max_abs: f64,
}

/// The S2S prediction error of each step of `result`: the decisions carry
/// the measured apex velocity `xd_k`, the target `v_d`, the command `u_k`
/// and the table's `A`, `B`, `u*`; the next decision's measured velocity
/// is `xd_{k+1}`. Steps whose target changed in between are left out (the
/// prediction is about one orbit).
pub fn prediction_errors(result: &SimResult) -> PredictionErrors {
    let mut steps = Vec::new();
    let mut max_abs: f64 = 0.0;
    for w in result.decisions.windows(2) {
        let (k, next) = (&w[0], &w[1]);
        if k.target != next.target {
            continue;
        }
        let delta: [Option<f64>; 2] = core::array::from_fn(|i| {
            let (a, b, u_star) = (k.a[i]?, k.b[i]?, k.u_star[i]?);
            let v_d = k.target[i];
            let predicted = a * (k.velocity[i] - v_d) + b * (k.u[i] - u_star) + v_d;
            Some(next.velocity[i] - predicted)
        });
        for d in delta.iter().flatten() {
            max_abs = max_abs.max(d.abs());
        }
        steps.push(PredictionError { t: k.t, delta });
    }
    PredictionErrors { steps, max_abs }
}
