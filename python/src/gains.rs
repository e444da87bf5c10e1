//! `slipsearch.GainTable`: a gain table read from its CSV, with the
//! controller's bilinear look-up.

use crate::error;
use crate::values::finite;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use slipsearch::table::load::GainTable;
use std::path::PathBuf;

/// A gain table from `slipsearch table` (or `slipsearch.table` written
/// out), validated as the command line reads it.
#[pyclass(name = "_GainTable", module = "slipsearch._native", frozen)]
pub(crate) struct PyGainTable {
    table: GainTable,
    path: PathBuf,
}

#[pymethods]
impl PyGainTable {
    /// Reads and validates the CSV at `path`.
    #[staticmethod]
    fn load(py: Python<'_>, path: PathBuf) -> PyResult<PyGainTable> {
        let table = py
            .allow_threads(|| GainTable::from_csv_path(&path))
            .map_err(error)?;
        Ok(PyGainTable { table, path })
    }

    /// The file it was read from.
    #[getter]
    fn path(&self) -> PathBuf {
        self.path.clone()
    }

    /// The bilinear look-up of `(u*, K, A, B)` at `(h, v)`, clamped to the
    /// grid as the controller clamps it.
    fn lookup<'py>(&self, py: Python<'py>, h: f64, v: f64) -> PyResult<Bound<'py, PyDict>> {
        let l = self
            .table
            .lookup(finite("h", h)?, finite("v", v)?)
            .map_err(error)?;
        let out = PyDict::new(py);
        out.set_item("u_star", l.u_star)?;
        out.set_item("K", l.k)?;
        out.set_item("A", l.a)?;
        out.set_item("B", l.b)?;
        out.set_item("h", l.h)?;
        out.set_item("v", l.v)?;
        out.set_item("clamped", l.clamped)?;
        out.set_item("clamped_h", l.clamped_h)?;
        out.set_item("clamped_v", l.clamped_v)?;
        Ok(out)
    }

    /// `(heights, vels, arrays)`: the axes and, row-major over
    /// `heights × vels`, `converged`, `u_star`, `K`, `A`, `B`.
    fn arrays<'py>(&self, py: Python<'py>) -> PyResult<(Vec<f64>, Vec<f64>, Bound<'py, PyDict>)> {
        let t = &self.table;
        let out = PyDict::new(py);
        out.set_item("converged", PyList::new(py, t.converged())?)?;
        out.set_item("u_star", PyList::new(py, t.u_star())?)?;
        out.set_item("K", PyList::new(py, t.k())?)?;
        out.set_item("A", PyList::new(py, t.a())?)?;
        out.set_item("B", PyList::new(py, t.b())?)?;
        Ok((t.heights().to_vec(), t.vels().to_vec(), out))
    }
}
