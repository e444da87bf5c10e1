//! What `slipsearch identify` prints: the S2S fit to a step log with its
//! deadbeat controller, optionally a given gain's closed loop and the input
//! that holds a given velocity, as a readable summary or as one JSON object.

use crate::analysis::identify::{ClosedLoop, Fit};
use crate::number::Num;
use serde::Serialize;

/// The fit and what follows from it, as `slipsearch identify --json`
/// prints it (the fit's fields flattened).
#[derive(Clone, Debug, Serialize)]
pub struct IdentifySummary<'a> {
    /// The step log, as named on the command line.
    pub log: String,
    /// The least-squares fit.
    #[serde(flatten)]
    pub fit: &'a Fit,
    /// The deadbeat controller of the fit and its invariant set.
    pub deadbeat: ClosedLoop,
    /// The closed loop of `--gain`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub gain: Option<ClosedLoop>,
    /// `--vel` (m/s) and the input that holds it.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub vel: Option<f64>,
    /// The input that holds `vel` on the fit (rad).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub u_star: Option<f64>,
    /// Warnings, as sentences.
    pub warnings: Vec<String>,
}

impl<'a> IdentifySummary<'a> {
    /// The summary of `fit` to the log `log`, with the closed loop of the
    /// gain `gain` (rad/(m/s)) and the input holding the velocity `vel`
    /// (m/s) when given. Warns when `B` is within two standard errors of 0.
    pub fn new(
        log: String,
        fit: &'a Fit,
        gain: Option<f64>,
        vel: Option<f64>,
    ) -> IdentifySummary<'a> {
        let mut warnings = Vec::new();
        if fit.b.abs() <= 2.0 * fit.se[1] {
            warnings.push(format!(
                "B = {:.4} is within two standard errors ({:.4}) of 0: the deadbeat gain −A/B is \
                 not trustworthy",
                fit.b, fit.se[1]
            ));
        }
        IdentifySummary {
            log,
            fit,
            deadbeat: fit.closed_loop(fit.deadbeat_gain()),
            gain: gain.map(|k| fit.closed_loop(k)),
            vel,
            u_star: vel.map(|v| fit.u_star(v)),
            warnings,
        }
    }

    /// The human-readable summary, warnings last.
    pub fn text(&self) -> String {
        let f = self.fit;
        let mut out = format!(
            "S2S fit xd_(k+1) = A xd_k + B u_k + c to {} steps of {}\n\
             \x20 A = {:.6} ± {:.6}\n\
             \x20 B = {:.6} ± {:.6} m/s/rad\n\
             \x20 c = {:.6} ± {:.6} m/s\n\
             \x20 residual σ̂ = {:.3e} m/s, δ_max = {:.3e} m/s, R² = {:.6}\n\
             deadbeat K = −A/B = {:.6} rad/(m/s): A + B K = {:.1e}, error invariant set {}\n",
            f.n,
            self.log,
            Num(f.a),
            Num(f.se[0]),
            Num(f.b),
            Num(f.se[1]),
            Num(f.c),
            Num(f.se[2]),
            f.sigma,
            f.delta_max,
            f.r_squared,
            Num(self.deadbeat.k),
            self.deadbeat.a_cl,
            bound(&self.deadbeat)
        );
        if let Some(g) = &self.gain {
            out += &format!(
                "gain K = {} rad/(m/s): A + B K = {:.6}, error invariant set {}\n",
                Num(g.k),
                Num(g.a_cl),
                bound(g)
            );
        }
        if let (Some(v), Some(u)) = (self.vel, self.u_star) {
            out += &format!("u* holding {} m/s on the fit: {:.6} rad\n", Num(v), Num(u));
        }
        for w in &self.warnings {
            out += &format!("warning: {w}\n");
        }
        out
    }
}

/// The error invariant set of a closed loop, or why there is none.
fn bound(c: &ClosedLoop) -> String {
    c.bound.map_or_else(
        || "unbounded (|A + B K| ≥ 1)".to_owned(),
        |b| format!("|e| ≤ {:.6} m/s", Num(b)),
    )
}
