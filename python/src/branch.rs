//! A branch of periodic orbits in one parameter: the work of `slipsearch
//! continue`, done the same way.

use crate::params::PyParams;
use crate::values::finite;
use crate::{bad, error, json};
use pyo3::prelude::*;
use slipsearch::analysis::canonical::{CanonicalBranch, CanonicalSlip};
use slipsearch::params::Params;
use slipsearch::report::branch::BranchSummary;
use slipsearch::solve::continuation::orbit_branch::{BranchEnd, OrbitBranch, StartError};
use slipsearch::solve::continuation::{
    continue_branch, Branch, Continuation, ContinuationParam, Settings,
};
use slipsearch::solve::orbit::OrbitRequest;
use slipsearch::solve::s2s::JacobianMethod;

/// What a branch is asked for, as the options of `slipsearch continue`.
#[derive(FromPyObject)]
#[pyo3(from_item_all)]
pub(crate) struct BranchRequest {
    param: String,
    from: f64,
    to: f64,
    height: Option<f64>,
    vel: Option<f64>,
    model: String,
    jacobian: String,
    ds: Option<f64>,
    ds_max: Option<f64>,
    max_points: Option<usize>,
    stop_at_fold: bool,
    /// Whether parameters or overrides beyond the tolerances were given
    /// (refused for the canonical model).
    other_params: bool,
}

/// The continuation settings of `r`, checked as `slipsearch continue`
/// checks them.
fn settings(r: &BranchRequest) -> PyResult<Settings> {
    let preset = Settings::default();
    let ds_max = r.ds_max.unwrap_or(preset.ds_max);
    let ds = r.ds.unwrap_or(preset.ds.min(ds_max));
    if !(ds > 0.0 && ds_max.is_finite() && ds <= ds_max) {
        return Err(bad(format!(
            "ds {ds} must be > 0 and at most ds_max {ds_max}"
        )));
    }
    let max_points = r.max_points.unwrap_or(preset.max_points);
    if max_points < 2 {
        return Err(bad(format!("max_points {max_points} must be at least 2")));
    }
    Ok(Settings {
        ds,
        ds_max,
        ds_min: preset.ds_min.min(ds),
        max_points,
        stop_at_fold: r.stop_at_fold,
        ..preset
    })
}

/// The SLIP's orbit branch.
fn slip(
    p: Params,
    r: &BranchRequest,
    param: ContinuationParam,
    method: JacobianMethod,
    settings: &Settings,
) -> PyResult<Continuation> {
    let need = |v: Option<f64>, name: &str, own: ContinuationParam| -> PyResult<f64> {
        match v {
            Some(v) => finite(name, v),
            None if param == own => Ok(r.from),
            None => Err(bad(format!(
                "{name} is needed: the orbit's {} (or continue in it with param=\"{}\")",
                if name == "height" {
                    "desired apex height h_d (m)"
                } else {
                    "desired forward velocity v_d (m/s)"
                },
                own.name()
            ))),
        }
    };
    let request = OrbitRequest {
        h_d: need(r.height, "height", ContinuationParam::HeightD)?,
        v_d: need(r.vel, "vel", ContinuationParam::VelD)?,
    };
    let mut branch = OrbitBranch::new(p, param, request).with_jacobian(method);
    let start = branch
        .start_between(r.from, r.to)
        .map_err(|e| match e.end() {
            Some(BranchEnd::From) => bad(format!("start: {e}")),
            Some(BranchEnd::To) => bad(format!("end: {e}")),
            None => match e {
                StartError::Orbit(e) => error(e),
                e => crate::ModelError::new_err(e.to_string()),
            },
        })?;
    follow(&mut branch, &start, r, settings)
}

/// The canonical SLIP's fixed-point branch, at the tolerances of `tol`.
fn canonical(
    tol: Params,
    r: &BranchRequest,
    method: JacobianMethod,
    settings: &Settings,
) -> PyResult<Continuation> {
    if r.other_params || r.height.is_some() || r.vel.is_some() {
        return Err(bad(
            "model=\"seyfarth2003\" is the published parameter set at the energy of 5 m/s at 1 \
             m: leave out params, height, vel and every override but the integration \
             tolerances rtol and atol",
        ));
    }
    for (name, value) in [("start", r.from), ("end", r.to)] {
        if !(value > 0.0 && value < 90.0) {
            return Err(bad(format!(
                "{name} {value}: the angle of attack attack_deg must be between 0 and 90 \
                 degrees from the ground"
            )));
        }
    }
    let slip = CanonicalSlip::seyfarth_2003()
        .and_then(|s| s.with_tolerances(tol.rtol, tol.atol))
        .map_err(error)?;
    let mut branch = CanonicalBranch::new(slip).with_jacobian(method);
    let Some(y0) = branch.start(r.from).map_err(error)? else {
        return Err(crate::ModelError::new_err(format!(
            "the canonical SLIP has no fixed point at attack_deg = {}°: start inside the band \
             of fixed points (e.g. start=68)",
            r.from
        )));
    };
    follow(&mut branch, &[y0], r, settings)
}

fn follow<B: Branch>(
    branch: &mut B,
    x0: &[f64],
    r: &BranchRequest,
    settings: &Settings,
) -> PyResult<Continuation> {
    continue_branch(branch, x0, r.from, r.to, settings, |_| {}).map_err(error)
}

/// The branch `request` asks for, as `slipsearch continue --json` prints
/// it, and whether it ended for a reason of its own (else Newton failed
/// with the smallest step; the points found are still there).
#[pyfunction]
pub(crate) fn branch(
    py: Python<'_>,
    params: &PyParams,
    request: BranchRequest,
) -> PyResult<(String, bool, String)> {
    let r = &request;
    let (from, to) = (finite("start", r.from)?, finite("end", r.to)?);
    if from == to {
        return Err(bad(format!(
            "start and end are both {from}: give two different values of the parameter"
        )));
    }
    let settings = settings(r)?;
    let model = match r.model.as_str() {
        "slip" => "slip",
        "seyfarth2003" => "seyfarth2003",
        other => {
            return Err(bad(format!(
                "model `{other}` is not a model: give \"slip\" or \"seyfarth2003\""
            )))
        }
    };
    let is_canonical = model == "seyfarth2003";
    let param = ContinuationParam::parse(&r.param, is_canonical).map_err(error)?;
    let method = match r.jacobian.as_str() {
        "exact" => JacobianMethod::Exact,
        "fd" => JacobianMethod::Fd,
        other => {
            return Err(bad(format!(
                "jacobian `{other}` is not a method: give \"exact\" (variational equations) or \
                 \"fd\" (central differences)"
            )))
        }
    };
    let p = params.inner;
    let branch = py.allow_threads(|| {
        if is_canonical {
            canonical(p, r, method, &settings)
        } else {
            slip(p, r, param, method, &settings)
        }
    })?;
    let summary = BranchSummary::new(model, param.name(), method, p.method, &branch);
    Ok((
        json(&summary)?,
        branch.stop.completed(),
        branch.stop.to_string(),
    ))
}
