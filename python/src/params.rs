//! `slipsearch.Params`: the model's parameters, with the keys and rules of
//! `--set`.

use crate::values::{set_args, toml_to_py};
use crate::{bad, error};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};
use slipsearch::params::{Params, KEYS};
use std::path::PathBuf;

/// The model's parameters (docs/model.md §2): the pogox preset, a TOML
/// file, keyword overrides with the keys and rules of `--set`.
#[pyclass(name = "Params", module = "slipsearch", frozen, eq)]
#[derive(Clone, PartialEq)]
pub(crate) struct PyParams {
    pub(crate) inner: Params,
}

/// `base` with each `--set` of `sets` applied in order, then validated.
fn with_sets(mut p: Params, sets: &[String]) -> PyResult<Params> {
    for arg in sets {
        p.apply_set(arg).map_err(error)?;
    }
    p.validate().map_err(error)?;
    Ok(p)
}

impl PyParams {
    /// `base` (the pogox preset when `None`) with `overrides`.
    pub(crate) fn resolve(
        base: Option<&PyParams>,
        overrides: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Params> {
        let sets = set_args(overrides)?;
        match base {
            None => Params::resolve(None, &sets).map_err(error),
            Some(base) => with_sets(base.inner, &sets),
        }
    }
}

#[pymethods]
impl PyParams {
    /// The pogox preset with the keyword overrides, as `--set key=value`.
    #[new]
    #[pyo3(signature = (**overrides))]
    fn new(overrides: Option<&Bound<'_, PyDict>>) -> PyResult<PyParams> {
        Ok(PyParams {
            inner: PyParams::resolve(None, overrides)?,
        })
    }

    /// A parameter file (TOML, keys left out keep the pogox values), then
    /// the overrides, as `--params FILE --set ...`.
    #[staticmethod]
    #[pyo3(signature = (path, **overrides))]
    fn from_toml(path: PathBuf, overrides: Option<&Bound<'_, PyDict>>) -> PyResult<PyParams> {
        let sets = set_args(overrides)?;
        if path.is_dir() {
            return Err(bad(format!(
                "parameter file `{}` is a directory: give a TOML file",
                path.display()
            )));
        }
        Ok(PyParams {
            inner: Params::resolve(Some(&path), &sets).map_err(error)?,
        })
    }

    /// These parameters with the overrides.
    #[pyo3(signature = (**overrides))]
    fn replace(&self, overrides: Option<&Bound<'_, PyDict>>) -> PyResult<PyParams> {
        Ok(PyParams {
            inner: PyParams::resolve(Some(self), overrides)?,
        })
    }

    /// Every key with its value, in the order of `slipsearch params`.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let table: toml::Table =
            self.inner.to_toml().parse().map_err(|e| {
                crate::ModelError::new_err(format!("cannot read the parameters: {e}"))
            })?;
        let dict = PyDict::new(py);
        // In the order of the key table.
        for info in KEYS {
            if let Some(value) = table.get(info.key) {
                dict.set_item(info.key, toml_to_py(py, value)?)?;
            }
        }
        Ok(dict)
    }

    /// The parameters as the TOML file `Params.from_toml` and `--params`
    /// read (every digit kept).
    fn to_toml(&self) -> String {
        self.inner.to_toml()
    }

    fn __getitem__<'py>(&self, py: Python<'py>, key: &str) -> PyResult<Bound<'py, PyAny>> {
        let dict = self.to_dict(py)?;
        dict.get_item(key)?.ok_or_else(|| {
            pyo3::exceptions::PyKeyError::new_err(format!(
                "unknown parameter `{key}`; see slipsearch.param_keys()"
            ))
        })
    }

    fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
        let preset = Params::pogox();
        if self.inner == preset {
            return Ok("Params()".into());
        }
        // The keys that differ from the preset.
        let mine = self.to_dict(py)?;
        let theirs = PyParams { inner: preset }.to_dict(py)?;
        let mut parts = Vec::new();
        for (k, v) in mine.iter() {
            let same = match theirs.get_item(&k)? {
                Some(t) => t.eq(&v)?,
                None => false,
            };
            if !same {
                parts.push(format!("{}={}", k.str()?, v.repr()?));
            }
        }
        Ok(format!("Params({})", parts.join(", ")))
    }

    fn __reduce__<'py>(
        &self,
        py: Python<'py>,
    ) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        // Pickled as its TOML text, read back exactly.
        let load = py.get_type::<PyParams>().getattr("_from_toml_text")?;
        Ok((load, PyTuple::new(py, [self.inner.to_toml()])?))
    }

    #[staticmethod]
    fn _from_toml_text(text: &str) -> PyResult<PyParams> {
        Ok(PyParams {
            inner: Params::from_toml_str(text, std::path::Path::new("<pickle>")).map_err(error)?,
        })
    }
}

/// Every parameter key: `{key: (unit, description)}`, in order.
#[pyfunction]
pub(crate) fn param_keys(py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
    let dict = PyDict::new(py);
    for info in KEYS {
        dict.set_item(info.key, (info.unit, info.description))?;
    }
    Ok(dict)
}
