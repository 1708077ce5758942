//! A column of f64 owned by Rust and seen by numpy without a copy.

use pyo3::prelude::*;
use pyo3::types::PyDict;

/// A read-only column of float64 values that numpy wraps without copying: `numpy.asarray`
/// reads `__array_interface__` and keeps this object alive as the array's `base`.
#[pyclass(frozen, module = "linkdyn._native")]
pub struct Float64Buffer {
    values: Vec<f64>,
}

impl Float64Buffer {
    /// The buffer that owns `values` (moved, not copied).
    pub fn new(values: Vec<f64>) -> Self {
        Float64Buffer { values }
    }

    /// The values.
    pub fn values(&self) -> &[f64] {
        &self.values
    }
}

#[pymethods]
impl Float64Buffer {
    /// numpy's array interface (version 3): the address of the values, read-only. The
    /// values never move: the buffer has no method that changes them.
    #[getter(__array_interface__)]
    fn array_interface<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        d.set_item("version", 3)?;
        d.set_item("shape", (self.values.len(),))?;
        d.set_item(
            "typestr",
            if cfg!(target_endian = "little") {
                "<f8"
            } else {
                ">f8"
            },
        )?;
        d.set_item("data", (self.values.as_ptr() as usize, true))?;
        Ok(d)
    }

    fn __len__(&self) -> usize {
        self.values.len()
    }

    /// Bytes held.
    #[getter]
    fn nbytes(&self) -> usize {
        std::mem::size_of_val(self.values.as_slice())
    }
}
