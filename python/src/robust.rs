//! The robustness maps: the work of `slipsearch basin`, `push-limit` and
//! `viability`, done by the same library calls (`slipsearch::robust`).

use crate::calls::axis;
use crate::params::PyParams;
use crate::values::{angle, finite, gains_on, plant, threads};
use crate::{bad, error, json};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use slipsearch::controller::{Config, Gains, Target};
use slipsearch::number::Sig;
use slipsearch::params::Params;
use slipsearch::report::robust::{KernelSummary, PushReport};
use slipsearch::robust::basin::{self as basins, BasinGrid};
use slipsearch::robust::closed_loop::spot_gains;
use slipsearch::robust::push::push_limits;
use slipsearch::robust::viability::{default_angles, kernel, ViabilityRequest};
use slipsearch::robust::{BasinCell, BasinJob, ClosedLoop, Direction, Limits, PushRequest};
use slipsearch::solve::orbit::apex_above_touchdown;
use slipsearch::solve::plant::PlantKind;
use slipsearch::table::load::GainTable;
use slipsearch::table::sidecar::check_for_run;
use slipsearch::table::spot::SpotTable;
use std::path::PathBuf;

/// The closed loop a basin or a push-limit search runs, as the options
/// `slipsearch basin` and `push-limit` share.
#[derive(FromPyObject)]
#[pyo3(from_item_all)]
pub(crate) struct LoopRequest {
    height: f64,
    vel: f64,
    plant: String,
    table: Option<PathBuf>,
    gains: Option<String>,
    rate: f64,
    u_max: PyObject,
    threads: Option<usize>,
}

/// The loop of a request, checked as the command line checks it.
struct Loop {
    plant: PlantKind,
    config: Config,
    target: Target,
    threads: usize,
    /// The map the gains are solved on, when no table is given.
    gains_on: PlantKind,
}

/// Where the gains come from: a table read, or orbits solved on the spot.
enum Store {
    Table(GainTable),
    Spot(SpotTable),
}

impl Store {
    fn gains(&self) -> PyResult<Gains<'_>> {
        Ok(match self {
            Store::Table(t) => t.gains(),
            Store::Spot(s) => s.gains().map_err(error)?,
        })
    }
}

fn resolve(py: Python<'_>, p: &Params, r: &LoopRequest, lateral: bool) -> PyResult<Loop> {
    let plant = plant(&r.plant)?;
    let target = Target {
        h_d: finite("height", r.height)?,
        v_x: finite("vel", r.vel)?,
        v_y: 0.0,
    };
    if !apex_above_touchdown(p, target.h_d) {
        return Err(bad(format!(
            "height {:?} m is not above the touchdown height: the apex must be more than l0 = {} \
             m above the ground",
            target.h_d, p.l0
        )));
    }
    let gains_on = gains_on(r.gains.as_deref(), r.table.as_deref(), plant)?;
    let mut config = p.controller();
    config.lateral = lateral;
    config.rate_hz = finite("rate", r.rate)?;
    config.u_max = angle("u_max", r.u_max.bind(py))?;
    config.validate().map_err(error)?;
    Ok(Loop {
        plant,
        config,
        target,
        threads: threads(r.threads)?,
        gains_on,
    })
}

/// The gains of `lp` (the table's, checked against its sidecar, or
/// solved as `sim` solves them), with the warnings the command line
/// prints. Solving releases the GIL.
fn gains(py: Python<'_>, p: &Params, r: &LoopRequest, lp: &Loop) -> PyResult<(Store, Vec<String>)> {
    let mut warnings = Vec::new();
    let store = match &r.table {
        Some(path) => {
            let table = GainTable::from_csv_path(path).map_err(error)?;
            let check = check_for_run(path, p, lp.plant).map_err(error)?;
            warnings.extend(check.warnings);
            Store::Table(table)
        }
        None => {
            let on = lp.gains_on;
            let solved = py
                .allow_threads(|| spot_gains(p, on, lp.target, lp.config.lateral))
                .map_err(error)?;
            for (h, v, why) in &solved.failures {
                warnings.push(format!(
                    "no orbit of the {on} plant at h_d = {} m, v_d = {} m/s: {why}",
                    Sig(*h),
                    Sig(*v)
                ));
            }
            Store::Spot(solved)
        }
    };
    Ok((store, warnings))
}

/// The basin's grid of start apexes, refused where `slipsearch basin`
/// refuses it.
fn basin_grid(p: &Params, z: &Bound<'_, PyAny>, vx: &Bound<'_, PyAny>) -> PyResult<BasinGrid> {
    let grid = BasinGrid::new(axis("z", z)?, axis("vx", vx)?)
        .map_err(|e| bad(format!("z and vx: {e}; coarsen the grid")))?;
    if let Some(z) = grid
        .z0
        .values
        .iter()
        .find(|&&z| !apex_above_touchdown(p, z))
    {
        return Err(bad(format!(
            "z includes {z:?} m, not above the touchdown height l0 cos θn: the start apex must \
             clear the ground"
        )));
    }
    Ok(grid)
}

/// The basin of the closed loop over `z × vx`: its cells in grid order
/// (`z0` outer), one list per column of the CSV `slipsearch basin` writes
/// (`hops` −1 where the CSV leaves it empty), with `nz`, `nv` and the
/// warnings. Rows run in chunks on `threads` threads with the GIL
/// released; Ctrl-C stops the run after the chunk in flight.
#[pyfunction]
#[pyo3(signature = (params, request, z, vx, hops))]
#[allow(clippy::type_complexity)]
pub(crate) fn basin<'py>(
    py: Python<'py>,
    params: &PyParams,
    request: LoopRequest,
    z: &Bound<'py, PyAny>,
    vx: &Bound<'py, PyAny>,
    hops: usize,
) -> PyResult<(Bound<'py, PyDict>, usize, usize, Vec<String>)> {
    let p = params.inner;
    let lp = resolve(py, &p, &request, false)?;
    let grid = basin_grid(&p, z, vx)?;
    if hops > 1000 {
        return Err(bad(format!(
            "hops {hops} asks for more apexes than a run of 8 s has: give at most 1000"
        )));
    }
    let (store, warnings) = gains(py, &p, &request, &lp)?;
    let mut limits = Limits::of(&p);
    limits.max_hops = hops;
    let job = BasinJob {
        closed_loop: ClosedLoop {
            params: &p,
            plant: lp.plant,
            config: lp.config,
            gains: store.gains()?,
        },
        target: lp.target,
        grid: &grid,
        threads: lp.threads,
        limits,
    };
    let pool = basins::pool(job.threads).map_err(error)?;
    let nz = grid.z0.len();
    let chunk = job.threads.max(1);
    let mut cells: Vec<BasinCell> = Vec::with_capacity(grid.cells());
    let mut start = 0;
    while start < nz {
        let rows = start..(start + chunk).min(nz);
        let solved = py
            .allow_threads(|| basins::solve_rows(&job, rows.clone(), &pool))
            .map_err(error)?;
        cells.extend(solved.into_iter().flatten());
        start = rows.end;
        py.check_signals()?;
    }
    Ok((columns(py, &cells)?, nz, grid.vx0.len(), warnings))
}

/// The cells as the CSV's columns.
fn columns<'py>(py: Python<'py>, cells: &[BasinCell]) -> PyResult<Bound<'py, PyDict>> {
    let out = PyDict::new(py);
    let floats = |f: fn(&BasinCell) -> f64| PyList::new(py, cells.iter().map(f));
    out.set_item("z0", floats(|c| c.z0)?)?;
    out.set_item("vx0", floats(|c| c.vx0)?)?;
    out.set_item(
        "recovered",
        PyList::new(py, cells.iter().map(|c| c.recovery.recovered))?,
    )?;
    out.set_item(
        "hops",
        PyList::new(
            py,
            cells
                .iter()
                .map(|c| c.recovery.hops.map_or(-1, |h| h as i64)),
        )?,
    )?;
    out.set_item(
        "reason",
        PyList::new(
            py,
            cells
                .iter()
                .map(|c| c.recovery.reason.map_or_else(String::new, |r| r.name())),
        )?,
    )?;
    out.set_item(
        "apexes",
        PyList::new(py, cells.iter().map(|c| c.recovery.apexes as i64))?,
    )?;
    out.set_item("z_last", floats(|c| c.recovery.last.z)?)?;
    out.set_item("vx_last", floats(|c| c.recovery.last.vx)?)?;
    out.set_item("max_compression", floats(|c| c.max_compression)?)?;
    out.set_item("t_end", floats(|c| c.t_end)?)?;
    Ok(out)
}

/// The direction named `name`.
fn direction(name: &str) -> PyResult<Direction> {
    match name {
        "forward" => Ok(Direction::Forward),
        "backward" => Ok(Direction::Backward),
        "sideways" => Ok(Direction::Sideways),
        _ => Err(bad(format!(
            "direction `{name}` is not a direction: give \"forward\", \"backward\" or \
             \"sideways\""
        ))),
    }
}

/// The largest push the closed loop recovers from at each of `phases`, as
/// `slipsearch push-limit --json` prints it, and the warnings.
#[pyfunction]
#[pyo3(signature = (params, request, phases, push_duration, direction_name))]
pub(crate) fn push_limit<'py>(
    py: Python<'py>,
    params: &PyParams,
    request: LoopRequest,
    phases: &Bound<'py, PyAny>,
    push_duration: f64,
    direction_name: &str,
) -> PyResult<(String, Vec<String>)> {
    let p = params.inner;
    let direction = direction(direction_name)?;
    let lp = resolve(py, &p, &request, direction.lateral())?;
    let d = push_duration;
    if !(d.is_finite() && d > 0.0 && d <= 10.0) {
        return Err(bad(format!("push_duration {d:?} s must be in (0, 10]")));
    }
    let phases = axis("phases", phases)?;
    if let Some(x) = phases.values.iter().find(|x| !(0.0..1.0).contains(*x)) {
        return Err(bad(format!(
            "phases includes {x:?}: a phase is a fraction of the period in [0, 1)"
        )));
    }
    if phases.len() > 10_000 {
        return Err(bad(format!(
            "phases has {} values, more than 10000: coarsen the step",
            phases.len()
        )));
    }
    let (store, warnings) = gains(py, &p, &request, &lp)?;
    let closed_loop = ClosedLoop {
        params: &p,
        plant: lp.plant,
        config: lp.config,
        gains: store.gains()?,
    };
    let push = PushRequest {
        duration: d,
        phases: phases.values,
        direction,
    };
    let (steady, points) = py
        .allow_threads(|| push_limits(&closed_loop, lp.target, &push, lp.threads))
        .map_err(error)?;
    let report = PushReport {
        plant: lp.plant,
        h_d: lp.target.h_d,
        v_d: lp.target.v_x,
        direction,
        push_duration: d,
        steady,
        points,
    };
    Ok((json(&report)?, warnings))
}

/// The viability kernel of the open-loop SLIP map over `z × vx` and the
/// touchdown `angles` (default: 41 from −u_max to u_max), as `slipsearch
/// viability --json` prints it, with the kernel (grid order, `z` outer)
/// and its shape.
#[pyfunction]
#[pyo3(signature = (params, height, z, vx, angles, u_max, threads_given))]
#[allow(clippy::type_complexity, clippy::too_many_arguments)]
pub(crate) fn viability<'py>(
    py: Python<'py>,
    params: &PyParams,
    height: f64,
    z: &Bound<'py, PyAny>,
    vx: &Bound<'py, PyAny>,
    angles: Option<&Bound<'py, PyAny>>,
    u_max: &Bound<'py, PyAny>,
    threads_given: Option<usize>,
) -> PyResult<(String, Vec<bool>, usize, usize)> {
    let p = params.inner;
    let h_d = finite("height", height)?;
    let text = match u_max.extract::<String>() {
        Ok(text) => text,
        Err(_) => u_max
            .extract::<f64>()
            .map_or_else(|_| u_max.to_string(), |x| format!("{x:?}")),
    };
    let u_max = angle("u_max", u_max)
        .ok()
        .filter(|u| *u > 0.0 && *u < std::f64::consts::FRAC_PI_2)
        .ok_or_else(|| {
            bad(format!(
                "u_max `{text}` is not an angle in (0, π/2): give radians (0.35) or degrees \
                 (20deg)"
            ))
        })?;
    let angles = match angles {
        Some(values) => axis("angles", values)?.values,
        None => default_angles(u_max),
    };
    if let Some(u) = angles.iter().find(|u| u.abs() > u_max) {
        return Err(bad(format!(
            "angles includes {u:?} rad, beyond u_max {u_max:?} rad"
        )));
    }
    let grid = BasinGrid::new(axis("z", z)?, axis("vx", vx)?)
        .map_err(|e| bad(format!("z and vx: {e}; coarsen the grid")))?;
    let evaluations = grid.cells().saturating_mul(angles.len());
    if evaluations > 10_000_000 {
        return Err(bad(format!(
            "{evaluations} map evaluations (states × angles), more than 1e7: coarsen the grid or \
             the angles"
        )));
    }
    let threads = threads(threads_given)?;
    let (nz, nv) = (grid.z0.len(), grid.vx0.len());
    let request = ViabilityRequest { grid, angles, h_d };
    let (k, seconds) = py
        .allow_threads(|| {
            let started = std::time::Instant::now();
            let k = kernel(&p, &request, threads)?;
            Ok::<_, slipsearch::table::TableWriteError>((k, started.elapsed().as_secs_f64()))
        })
        .map_err(error)?;
    let summary = KernelSummary::new(&request, u_max, &k, seconds);
    Ok((json(&summary)?, k.viable, nz, nv))
}
