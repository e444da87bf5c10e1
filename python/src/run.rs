//! A closed-loop run: the work of `slipsearch sim`, done the same way.

use crate::params::PyParams;
use crate::values::{angle, finite, gains_on, plant};
use crate::{bad, error, json};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use slipsearch::controller::{Estimator, Gains, Target};
use slipsearch::number::Sig;
use slipsearch::params::Params;
use slipsearch::report::sim::{GainsSource, RunSummary, COLUMNS};
use slipsearch::sim::{
    self as closed_loop, Ground, GroundStep, Noise, Push, Retarget, Scenario, TickSample,
};
use slipsearch::solve::plant::PlantKind;
use slipsearch::table::load::GainTable;
use slipsearch::table::sidecar::check_for_run;
use slipsearch::table::spot::{self, SpotNodes, SpotTable};
use std::path::{Path, PathBuf};

/// What a run is asked for, as the options of `slipsearch sim`.
#[derive(FromPyObject)]
#[pyo3(from_item_all)]
pub(crate) struct SimRequest {
    height: f64,
    vel: f64,
    vel_y: f64,
    dim: u8,
    plant: String,
    duration: f64,
    push: Vec<String>,
    push_y: Vec<String>,
    step: Vec<String>,
    retarget: Vec<String>,
    lag: f64,
    lag_model: Option<f64>,
    noise: Option<String>,
    seed: u64,
    rate: f64,
    u_max: PyObject,
    bias_correction: bool,
    estimator: String,
    table: Option<PathBuf>,
    gains: Option<String>,
}

/// The scenario of `r`, checked as `slipsearch sim` checks it.
fn scenario(r: &SimRequest, spatial: bool) -> PyResult<Scenario> {
    let target = Target {
        h_d: finite("height", r.height)?,
        v_x: finite("vel", r.vel)?,
        v_y: finite("vel_y", r.vel_y)?,
    };
    if !spatial && (target.v_y != 0.0 || !r.push_y.is_empty()) {
        return Err(bad("vel_y and push_y need the 3-D model: add dim=3"));
    }
    let mut scenario = Scenario::new(finite("duration", r.duration)?, target);
    scenario.lag = finite("lag", r.lag)?;
    scenario.lag_model = r.lag_model.map(|s| finite("lag_model", s)).transpose()?;
    for (texts, axis, name) in [(&r.push, 0, "push"), (&r.push_y, 1, "push_y")] {
        for text in texts {
            scenario
                .pushes
                .push(Push::parse(text, axis).map_err(|e| bad(format!("{name} {e}")))?);
        }
    }
    let steps = r
        .step
        .iter()
        .map(|t| GroundStep::parse(t).map_err(|e| bad(format!("step {e}"))))
        .collect::<PyResult<Vec<_>>>()?;
    scenario.ground = Ground::new(steps).map_err(error)?;
    for text in &r.retarget {
        let rt = Retarget::parse(text).map_err(|e| bad(format!("retarget {e}")))?;
        if !spatial && rt.v_y != 0.0 {
            return Err(bad(format!(
                "retarget {text}: a lateral velocity needs the 3-D model: add dim=3"
            )));
        }
        scenario.retargets.push(rt);
    }
    if let Some(text) = &r.noise {
        scenario.noise = Noise::parse(text, r.seed).map_err(|e| bad(format!("noise {e}")))?;
    }
    scenario.estimator = match r.estimator.as_str() {
        "arc" => Estimator::arc_for_noise(scenario.noise.position, scenario.noise.velocity),
        "none" => Estimator::None,
        other => {
            return Err(bad(format!(
                "estimator `{other}` is not an estimator: give \"arc\" (the flight-arc fit) or \"none\" \
                 (each tick's measurement)"
            )))
        }
    };
    scenario.record = true;
    Ok(scenario)
}

/// The plant the sidecar of the table at `path` names, with the warnings
/// `slipsearch sim` gives ([`check_for_run`]); a sidecar of another CSV is
/// refused.
fn sidecar_plant(
    path: &Path,
    p: &Params,
    plant: PlantKind,
    warnings: &mut Vec<String>,
) -> PyResult<Option<PlantKind>> {
    let check = check_for_run(path, p, plant).map_err(error)?;
    warnings.extend(check.warnings);
    Ok(check.plant)
}

/// The trajectory: one list per column of the `--out` CSV, strings for
/// the phases and numbers for the rest.
fn trajectory<'py>(py: Python<'py>, samples: &[TickSample]) -> PyResult<Bound<'py, PyDict>> {
    let out = PyDict::new(py);
    for name in COLUMNS {
        let number = |f: fn(&TickSample) -> f64| PyList::new(py, samples.iter().map(f));
        let list = match name {
            "phase" => PyList::new(py, samples.iter().map(|s| s.plant.phase.name()))?,
            "controller_phase" => PyList::new(py, samples.iter().map(|s| s.command.phase.name()))?,
            "t" => number(|s| s.plant.t)?,
            "x" => number(|s| s.plant.position[0])?,
            "y" => number(|s| s.plant.position[1])?,
            "z" => number(|s| s.plant.position[2])?,
            "xd" => number(|s| s.plant.velocity[0])?,
            "yd" => number(|s| s.plant.velocity[1])?,
            "zd" => number(|s| s.plant.velocity[2])?,
            "thrust" => number(|s| s.command.thrust)?,
            "roll" => number(|s| s.command.roll)?,
            "pitch" => number(|s| s.command.pitch)?,
            "yaw" => number(|s| s.command.yaw)?,
            "theta_x_cmd" => number(|s| s.command.leg[0])?,
            "theta_y_cmd" => number(|s| s.command.leg[1])?,
            "theta_x" => number(|s| s.plant.leg[0])?,
            "theta_y" => number(|s| s.plant.leg[1])?,
            "compression" => number(|s| s.plant.compression)?,
            "ground_fx" => number(|s| s.plant.ground_force[0])?,
            "ground_fy" => number(|s| s.plant.ground_force[1])?,
            "ground_fz" => number(|s| s.plant.ground_force[2])?,
            "push_x" => number(|s| s.push[0])?,
            "push_y" => number(|s| s.push[1])?,
            "ground" => number(|s| s.plant.ground)?,
            "target_vx" => number(|s| s.target.v_x)?,
            "target_vy" => number(|s| s.target.v_y)?,
            "impulse" => number(|s| s.plant.impulse)?,
            other => {
                return Err(crate::ModelError::new_err(format!(
                    "the trajectory column `{other}` has no Python counterpart"
                )))
            }
        };
        out.set_item(name, list)?;
    }
    Ok(out)
}

/// The closed-loop run `request` asks for: the summary `slipsearch sim
/// --json` prints, the trajectory (one list per column of `--out`) and the
/// warnings the command line would print.
#[pyfunction]
pub(crate) fn sim<'py>(
    py: Python<'py>,
    params: &PyParams,
    request: SimRequest,
) -> PyResult<(String, Bound<'py, PyDict>, Vec<String>)> {
    let r = &request;
    let p = params.inner;
    let plant = plant(&r.plant)?;
    if !(2..=3).contains(&r.dim) {
        return Err(bad(format!(
            "dim must be 2 (planar) or 3 (3-D), got {}",
            r.dim
        )));
    }
    let spatial = r.dim == 3;
    let gains_on = gains_on(r.gains.as_deref(), r.table.as_deref(), plant)?;
    let scenario = scenario(r, spatial)?;
    let mut config = p.controller();
    config.lateral = spatial;
    config.bias_correction = r.bias_correction;
    config.rate_hz = finite("rate", r.rate)?;
    config.u_max = angle("u_max", r.u_max.bind(py))?;
    config.validate().map_err(error)?;
    scenario.validate().map_err(error)?;
    let levels = spot::ground_levels(&scenario.ground);
    if let Some(&top) = levels.iter().max_by(|a, b| a.total_cmp(b)) {
        if !slipsearch::solve::orbit::apex_above_touchdown(&p, scenario.target.h_d - top) {
            return Err(bad(format!(
                "height {:?} m is not above the touchdown height on the highest ground ({top:?} \
                 m): the apex must be more than l0 = {} m above it",
                scenario.target.h_d, p.l0
            )));
        }
    }
    let mut warnings = Vec::new();
    let table_plant = match &r.table {
        Some(path) => Some(sidecar_plant(path, &p, plant, &mut warnings)?),
        None => None,
    };
    let table = r.table.clone();
    let outcome = py.allow_threads(move || -> Result<_, PyErr> {
        let loaded;
        let solved;
        let mut warnings = Vec::new();
        let (gains, source): (Gains<'_>, GainsSource) = match (&table, table_plant) {
            (Some(path), Some(table_plant)) => {
                loaded = GainTable::from_csv_path(path).map_err(error)?;
                let source = GainsSource::Table {
                    path: path.display().to_string(),
                    plant: table_plant,
                };
                (loaded.gains(), source)
            }
            _ => {
                let nodes = SpotNodes::for_scenario(&scenario, spatial);
                solved =
                    SpotTable::solve(&p, gains_on, &nodes.heights, &nodes.vels).map_err(error)?;
                for (h, v, why) in &solved.failures {
                    warnings.push(format!(
                        "no orbit of the {gains_on} plant at h_d = {} m, v_d = {} m/s: {why}",
                        Sig(*h),
                        Sig(*v)
                    ));
                }
                (
                    solved.gains().map_err(error)?,
                    GainsSource::Solved(gains_on),
                )
            }
        };
        let result = match plant {
            PlantKind::Slip => closed_loop::run(&p, config, gains, &scenario),
            PlantKind::Rigid => {
                let rigid = slipsearch::rigid::RigidParams::from_slip(&p);
                slipsearch::rigid::run(&p, &rigid, config, gains, &scenario)
            }
        }
        .map_err(error)?;
        let summary = RunSummary::new(&result, &scenario, p.s_max, plant, source);
        let text = json(&summary)?;
        Ok((text, result.samples, warnings))
    })?;
    let (text, samples, more) = outcome;
    warnings.extend(more);
    Ok((text, trajectory(py, &samples)?, warnings))
}
