//! One orbit, one map step, one gain table: the work of `slipsearch
//! orbit`, `map` and `table`, done the same way.

use crate::params::PyParams;
use crate::values::{angle, finite, jacobian, plant, threads};
use crate::{bad, error, json};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use slipsearch::model::map::{Apex, ApexMap};
use slipsearch::params::Params;
use slipsearch::report::orbit::{MapSummary, OrbitSummary};
use slipsearch::solve::orbit::{self as orbits, Guess, OrbitRequest, SolverSettings};
use slipsearch::solve::plant::PlantMap;
use slipsearch::solve::s2s;
use slipsearch::table::batch::{self, Job};
use slipsearch::table::cell::{warning_kind, Cell};
use slipsearch::table::columns;
use slipsearch::table::grid::{Axis, Grid, Shard};

/// Refuses an apex height at or below the touchdown height.
fn above_touchdown(p: &Params, name: &str, h: f64) -> PyResult<()> {
    if orbits::apex_above_touchdown(p, h) {
        Ok(())
    } else {
        Err(bad(format!(
            "{name} {h:?} m is not above the touchdown height: the apex must be higher than the \
             leg length l0 = {} m",
            p.l0
        )))
    }
}

/// The periodic orbit for `(height, vel)` with its S2S linearisation, as
/// `slipsearch orbit --json` prints it; and the linearisation's failure,
/// if it failed (the JSON then has `A = null`).
#[pyfunction]
#[pyo3(signature = (params, height, vel, plant_name, jacobian_name))]
pub(crate) fn orbit(
    py: Python<'_>,
    params: &PyParams,
    height: f64,
    vel: f64,
    plant_name: &str,
    jacobian_name: &str,
) -> PyResult<(String, Option<String>)> {
    let p = params.inner;
    let plant = plant(plant_name)?;
    let method = jacobian(jacobian_name, plant)?;
    let request = OrbitRequest {
        h_d: finite("height", height)?,
        v_d: finite("vel", vel)?,
    };
    above_touchdown(&p, "height", request.h_d)?;
    let mut map = PlantMap::new(plant, &p).map_err(error)?;
    let (summary, lin_error) = py
        .allow_threads(|| {
            let settings = SolverSettings::default();
            let orbit = orbits::solve(&mut map, request, Guess::NeutralPoint, &settings)?;
            let lin = s2s::linearize_by(&mut map, &orbit, method, settings.fd);
            let summary = OrbitSummary::new(plant, &orbit, lin.as_ref().ok(), method, map.work());
            Ok::<_, orbits::OrbitError>((summary, lin.err().map(|e| e.to_string())))
        })
        .map_err(error)?;
    Ok((json(&summary)?, lin_error))
}

/// One evaluation of the apex-to-apex map from `(z, vel)` with the
/// touchdown angle `u` towards `height` (default `z`), as `slipsearch map
/// --json` prints it.
#[pyfunction]
#[pyo3(signature = (params, z, vel, u, height, plant_name))]
pub(crate) fn step(
    py: Python<'_>,
    params: &PyParams,
    z: f64,
    vel: f64,
    u: &Bound<'_, PyAny>,
    height: Option<f64>,
    plant_name: &str,
) -> PyResult<String> {
    let p = params.inner;
    let plant = plant(plant_name)?;
    let apex = Apex {
        z: finite("z", z)?,
        xd: finite("vel", vel)?,
    };
    let u = angle("u", u)?;
    let h_d = finite("height", height.unwrap_or(apex.z))?;
    let mut map = PlantMap::new(plant, &p).map_err(error)?;
    let step = py.allow_threads(|| map.step(apex, u, h_d)).map_err(error)?;
    json(&MapSummary::new(plant, apex, u, h_d, step))
}

/// An axis from a list of numbers (written as the list `a,b,c` the command
/// line reads, every digit kept) or from its text (`START:STOP:STEP`).
pub(crate) fn axis(name: &'static str, values: &Bound<'_, PyAny>) -> PyResult<Axis> {
    let text = match values.extract::<String>() {
        Ok(text) => text,
        Err(_) => {
            let xs: Vec<f64> = values.extract().map_err(|_| {
                bad(format!(
                    "{name} must be a list of numbers or a range \"START:STOP:STEP\""
                ))
            })?;
            let items: Vec<String> = xs.iter().map(|x| format!("{x:?}")).collect();
            items.join(",")
        }
    };
    Axis::parse(name, &text).map_err(error)
}

/// The value of column `name` of a cell: a float (NaN where the cell
/// failed), a flag, a count (−1 where it failed) or a word.
enum Value {
    Float(f64),
    Flag(bool),
    Count(i64),
    Word(String),
}

fn column(name: &str, cell: &Cell) -> PyResult<Value> {
    let nan = f64::NAN;
    let c = cell.result.as_ref().ok();
    let float = |f: fn(&slipsearch::table::cell::CellData) -> f64| Value::Float(c.map_or(nan, f));
    Ok(match name {
        "h_d" => Value::Float(cell.h_d),
        "v_d" => Value::Float(cell.v_d),
        "converged" => Value::Flag(c.is_some()),
        "z_star" => float(|c| c.z_star),
        "u_star" => float(|c| c.u_star),
        "A" => float(|c| c.s2s.a),
        "B" => float(|c| c.s2s.b),
        "K" => float(|c| c.s2s.k),
        "Bz" => float(|c| c.s2s.bz),
        "height_error" => float(|c| c.height_error),
        "residual" => float(|c| c.residual),
        "max_compression" => float(|c| c.max_compression),
        "stroke_ok" => Value::Flag(c.is_some_and(|c| c.stroke_ok)),
        "iterations" => Value::Count(c.map_or(-1, |c| c.iterations as i64)),
        "t_stance" => float(|c| c.t_stance),
        "warning" => Value::Word(
            c.and_then(|c| c.warning)
                .map_or(String::new(), |w| warning_kind(&w).to_owned()),
        ),
        other => {
            return Err(crate::ModelError::new_err(format!(
                "the table column `{other}` has no Python counterpart"
            )))
        }
    })
}

/// A gain table over `heights × vels`: `(columns, nh, nv)`, each column
/// the list of its cells in row-major order (`h_d` rows), with the CSV's
/// names, and `reason` (why a cell failed, empty for a solved one). Rows
/// are solved in parallel on `threads` threads with the GIL released;
/// Ctrl-C stops the run after the chunk of rows in flight.
#[pyfunction]
#[pyo3(signature = (params, heights, vels, plant_name, jacobian_name, threads_given, force))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn table<'py>(
    py: Python<'py>,
    params: &PyParams,
    heights: &Bound<'py, PyAny>,
    vels: &Bound<'py, PyAny>,
    plant_name: &str,
    jacobian_name: &str,
    threads_given: Option<usize>,
    force: bool,
) -> PyResult<(Bound<'py, PyDict>, usize, usize)> {
    let p = params.inner;
    let plant = plant(plant_name)?;
    let method = jacobian(jacobian_name, plant)?;
    let grid =
        Grid::new(axis("heights", heights)?, axis("vels", vels)?, force).map_err(|e| match e {
            slipsearch::table::grid::GridError::TooLarge { .. } => bad(format!(
                "{e}: pass force=True if you mean it, or coarsen the grid"
            )),
            e => error(e),
        })?;
    if let Some(&h) = grid
        .heights
        .values
        .iter()
        .find(|&&h| !orbits::apex_above_touchdown(&p, h))
    {
        return Err(bad(format!(
            "heights includes {h:?} m, not above the touchdown height l0 = {} m",
            p.l0
        )));
    }
    let job = Job {
        params: &p,
        plant,
        grid: &grid,
        shard: Shard::WHOLE,
        threads: threads(threads_given)?,
        jacobian: method,
    };
    let mut interrupt = None;
    let rows = py
        .allow_threads(|| {
            batch::solve_cells(&job, |_| match Python::with_gil(|py| py.check_signals()) {
                Ok(()) => true,
                Err(e) => {
                    interrupt = Some(e);
                    false
                }
            })
        })
        .map_err(error)?;
    let Some(rows) = rows else {
        return Err(
            interrupt.unwrap_or_else(|| crate::ModelError::new_err("the table run was stopped"))
        );
    };
    let cells: Vec<&Cell> = rows.iter().flatten().collect();
    let out = PyDict::new(py);
    for name in columns::names() {
        let values = cells
            .iter()
            .map(|c| column(name, c))
            .collect::<PyResult<Vec<Value>>>()?;
        let list = match values.first() {
            Some(Value::Flag(_)) => {
                PyList::new(py, values.iter().map(|v| matches!(v, Value::Flag(true))))?
            }
            Some(Value::Count(_)) => PyList::new(
                py,
                values.iter().map(|v| match v {
                    Value::Count(n) => *n,
                    _ => -1,
                }),
            )?,
            Some(Value::Word(_)) => PyList::new(
                py,
                values.iter().map(|v| match v {
                    Value::Word(w) => w.as_str(),
                    _ => "",
                }),
            )?,
            _ => PyList::new(
                py,
                values.iter().map(|v| match v {
                    Value::Float(x) => *x,
                    _ => f64::NAN,
                }),
            )?,
        };
        out.set_item(name, list)?;
    }
    let reasons = cells
        .iter()
        .map(|c| c.result.as_ref().err().map_or("", String::as_str));
    out.set_item("reason", PyList::new(py, reasons)?)?;
    Ok((out, grid.heights.len(), grid.vels.len()))
}
