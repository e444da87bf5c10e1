//! `slipsearch identify`: the S2S dynamics fitted to a log of steps.

use crate::{emit, finite, print_json, Failure};
use clap::Args;
use slipsearch::analysis::identify::{self, ClosedLoop, Fit, IdentifyError};
use std::path::PathBuf;
use std::process::ExitCode;

/// The options of `slipsearch identify`.
#[derive(Args)]
pub(crate) struct IdentifyArgs {
    /// The step log: CSV with columns xd_k,u_k,xd_next (as `slipsearch sim
    /// --steps FILE` writes it).
    #[arg(long, value_name = "FILE")]
    log: PathBuf,
    /// Also give the closed loop and invariant set of this gain K
    /// (rad/(m/s)), e.g. the gain table's.
    #[arg(long, allow_hyphen_values = true)]
    gain: Option<f64>,
    /// Also give the input u* (rad) that holds this velocity (m/s) on the fit.
    #[arg(long, allow_hyphen_values = true)]
    vel: Option<f64>,
    /// Print one JSON object instead of the summary.
    #[arg(long)]
    json: bool,
}

#[derive(serde::Serialize)]
struct Report<'a> {
    log: String,
    #[serde(flatten)]
    fit: &'a Fit,
    /// The deadbeat controller of the fit and its invariant set.
    deadbeat: ClosedLoop,
    /// The closed loop of `--gain`.
    #[serde(skip_serializing_if = "Option::is_none")]
    gain: Option<ClosedLoop>,
    /// `--vel` and the input that holds it.
    #[serde(skip_serializing_if = "Option::is_none")]
    vel: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    u_star: Option<f64>,
    warnings: Vec<String>,
}

/// Runs the command: 0 on a fit, 2 on a log that cannot be fitted.
pub(crate) fn run(args: IdentifyArgs) -> Result<ExitCode, Failure> {
    let input = |e: IdentifyError| Failure::Input(e.to_string());
    let gain = args.gain.map(|k| finite("gain", k)).transpose()?;
    let vel = args.vel.map(|v| finite("vel", v)).transpose()?;
    let steps = identify::read_csv(&args.log).map_err(input)?;
    let fit = identify::fit(&steps).map_err(input)?;
    let mut warnings = Vec::new();
    if fit.b.abs() <= 2.0 * fit.se[1] {
        warnings.push(format!(
            "B = {:.4} is within two standard errors ({:.4}) of 0: the deadbeat gain −A/B is \
             not trustworthy",
            fit.b, fit.se[1]
        ));
    }
    let report = Report {
        log: args.log.display().to_string(),
        fit: &fit,
        deadbeat: fit.closed_loop(fit.deadbeat_gain()),
        gain: gain.map(|k| fit.closed_loop(k)),
        vel,
        u_star: vel.map(|v| fit.u_star(v)),
        warnings,
    };
    if args.json {
        print_json(&report)?;
        for w in &report.warnings {
            eprintln!("warning: {w}");
        }
    } else {
        emit(&text(&report))?;
    }
    Ok(ExitCode::SUCCESS)
}

fn bound(c: &ClosedLoop) -> String {
    c.bound.map_or_else(
        || "unbounded (|A + B K| ≥ 1)".to_owned(),
        |b| format!("|e| ≤ {b:.6} m/s"),
    )
}

fn text(r: &Report<'_>) -> String {
    let f = r.fit;
    let mut out = format!(
        "S2S fit xd_(k+1) = A xd_k + B u_k + c to {} steps of {}\n\
         \x20 A = {:.6} ± {:.6}\n\
         \x20 B = {:.6} ± {:.6} m/s/rad\n\
         \x20 c = {:.6} ± {:.6} m/s\n\
         \x20 residual σ̂ = {:.3e} m/s, δ_max = {:.3e} m/s, R² = {:.6}\n\
         deadbeat K = −A/B = {:.6} rad/(m/s): A + B K = {:.1e}, error invariant set {}\n",
        f.n,
        r.log,
        f.a,
        f.se[0],
        f.b,
        f.se[1],
        f.c,
        f.se[2],
        f.sigma,
        f.delta_max,
        f.r_squared,
        r.deadbeat.k,
        r.deadbeat.a_cl,
        bound(&r.deadbeat)
    );
    if let Some(g) = &r.gain {
        out += &format!(
            "gain K = {} rad/(m/s): A + B K = {:.6}, error invariant set {}\n",
            g.k,
            g.a_cl,
            bound(g)
        );
    }
    if let (Some(v), Some(u)) = (r.vel, r.u_star) {
        out += &format!("u* holding {v} m/s on the fit: {u:.6} rad\n");
    }
    for w in &r.warnings {
        out += &format!("warning: {w}\n");
    }
    out
}
