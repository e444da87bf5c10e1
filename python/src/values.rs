//! Python values to and from the crate's: `--set` texts, plants, Jacobian
//! methods, angles, TOML values.

use crate::bad;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyInt, PyList, PyString};
use pyo3::IntoPyObjectExt;
use slipsearch::params::parse_angle;
use slipsearch::solve::plant::PlantKind;
use slipsearch::solve::s2s::{self, JacobianMethod};

/// A float as TOML writes it, so that `--set` reads back the same bits:
/// Rust's shortest round-trip form, and TOML's `nan`, `inf`, `-inf`.
fn float_text(x: f64) -> String {
    if x.is_nan() {
        "nan".into()
    } else if x.is_infinite() {
        if x > 0.0 { "inf" } else { "-inf" }.into()
    } else {
        format!("{x:?}")
    }
}

/// The value text of `--set key=value` for a Python value: numbers as
/// TOML numbers, strings as given (read as `--set` reads them), lists as
/// TOML arrays, booleans as TOML booleans (which every key refuses, with
/// its message).
fn set_text(key: &str, value: &Bound<'_, PyAny>) -> PyResult<String> {
    if let Ok(b) = value.downcast::<PyBool>() {
        return Ok(b.is_true().to_string());
    }
    if let Ok(s) = value.downcast::<PyString>() {
        return s.extract::<String>();
    }
    if let Ok(i) = value.downcast::<PyInt>() {
        return i.str()?.extract::<String>();
    }
    if let Ok(x) = value.extract::<f64>() {
        return Ok(float_text(x));
    }
    if let Ok(xs) = value.extract::<Vec<f64>>() {
        let items: Vec<String> = xs.into_iter().map(float_text).collect();
        return Ok(format!("[{}]", items.join(", ")));
    }
    Err(bad(format!(
        "parameter `{key}`: a {} is not a value of a parameter; give a number, a string or a \
         list of numbers",
        value.get_type().name()?
    )))
}

/// The keyword overrides as `--set key=value` arguments, in order.
pub(crate) fn set_args(overrides: Option<&Bound<'_, PyDict>>) -> PyResult<Vec<String>> {
    let Some(overrides) = overrides else {
        return Ok(Vec::new());
    };
    overrides
        .iter()
        .map(|(key, value)| {
            let key: String = key.extract()?;
            if key.contains('=') {
                return Err(crate::error(slipsearch::params::ParamError::UnknownKey {
                    key,
                }));
            }
            Ok(format!("{key}={}", set_text(&key, &value)?))
        })
        .collect()
}

/// The plant named `name` (`"slip"` or `"rigid"`).
pub(crate) fn plant(name: &str) -> PyResult<PlantKind> {
    match name {
        "slip" => Ok(PlantKind::Slip),
        "rigid" => Ok(PlantKind::Rigid),
        _ => Err(bad(format!(
            "plant `{name}` is not a plant: give \"slip\" or \"rigid\""
        ))),
    }
}

/// The map the gains are solved on when no table is given: `gains`
/// `"plant"` (the run's, the default) or `"slip"`; refused beside a table,
/// which gives the gains itself.
pub(crate) fn gains_on(
    gains: Option<&str>,
    table: Option<&std::path::Path>,
    plant: PlantKind,
) -> PyResult<PlantKind> {
    let on = match gains {
        None | Some("plant") => plant,
        Some("slip") => PlantKind::Slip,
        Some(other) => {
            return Err(bad(format!(
                "gains `{other}` is not a map: give \"plant\" (the run's plant's) or \"slip\""
            )))
        }
    };
    if let (Some(path), Some(_)) = (table, gains) {
        return Err(bad(format!(
            "gains chooses the map the gains are solved on when no table is given, but table \
             {} gives the gains: leave out gains or table",
            path.display()
        )));
    }
    Ok(on)
}

/// The Jacobian method named `name` (`"fd"` or `"exact"`), refused for a
/// plant without an exact Jacobian.
pub(crate) fn jacobian(name: &str, plant: PlantKind) -> PyResult<JacobianMethod> {
    let method = match name {
        "fd" => JacobianMethod::Fd,
        "exact" => JacobianMethod::Exact,
        _ => {
            return Err(bad(format!(
                "jacobian `{name}` is not a method: give \"fd\" (central differences) or \
                 \"exact\" (variational equations, the SLIP only)"
            )))
        }
    };
    if method == JacobianMethod::Exact && !s2s::has_exact(plant) {
        return Err(bad(format!(
            "jacobian=\"exact\" integrates the SLIP's variational equations; the {plant} plant \
             has no exact Jacobian: use jacobian=\"fd\", or plant=\"slip\""
        )));
    }
    Ok(method)
}

/// `value` of the argument `name` if it is finite.
pub(crate) fn finite(name: &str, value: f64) -> PyResult<f64> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(bad(format!(
            "{name} must be a finite number, got {value:?}"
        )))
    }
}

/// An angle: a number in radians, or a string as the command line reads
/// it (`"2deg"`, `"0.036"`).
pub(crate) fn angle(name: &str, value: &Bound<'_, PyAny>) -> PyResult<f64> {
    if let Ok(s) = value.downcast::<PyString>() {
        let text: String = s.extract()?;
        let text = text.as_str();
        return parse_angle(text).ok_or_else(|| {
            bad(format!(
                "{name} `{text}` is not an angle: give radians (0.036) or degrees (\"2deg\")"
            ))
        });
    }
    match value.extract::<f64>() {
        Ok(x) => finite(name, x),
        Err(_) => Err(bad(format!(
            "{name} must be an angle: a number in radians or a string like \"2deg\""
        ))),
    }
}

/// A TOML value as Python's: floats, integers, strings, booleans, lists
/// and dicts.
pub(crate) fn toml_to_py<'py>(py: Python<'py>, value: &toml::Value) -> PyResult<Bound<'py, PyAny>> {
    Ok(match value {
        toml::Value::Float(x) => x.into_bound_py_any(py)?,
        toml::Value::Integer(i) => i.into_bound_py_any(py)?,
        toml::Value::String(s) => s.into_bound_py_any(py)?,
        toml::Value::Boolean(b) => b.into_bound_py_any(py)?,
        toml::Value::Datetime(d) => d.to_string().into_bound_py_any(py)?,
        toml::Value::Array(items) => {
            let items = items
                .iter()
                .map(|v| toml_to_py(py, v))
                .collect::<PyResult<Vec<_>>>()?;
            PyList::new(py, items)?.into_any()
        }
        toml::Value::Table(table) => {
            let dict = PyDict::new(py);
            for (k, v) in table {
                dict.set_item(k, toml_to_py(py, v)?)?;
            }
            dict.into_any()
        }
    })
}

/// The worker threads asked for: 1 to 1024, or every core (at most 1024),
/// as `--threads`.
pub(crate) fn threads(given: Option<usize>) -> PyResult<usize> {
    const MAX_THREADS: usize = 1024;
    match given {
        Some(n) if (1..=MAX_THREADS).contains(&n) => Ok(n),
        Some(n) => Err(bad(format!(
            "threads must be from 1 to {MAX_THREADS}, got {n}"
        ))),
        None => Ok(std::thread::available_parallelism()
            .map_or(1, |n| n.get())
            .min(MAX_THREADS)),
    }
}
