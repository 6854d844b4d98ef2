//! The ETH/UCY recordings (`examples/ethucy`) from Python: a file's tracks as NumPy arrays,
//! and the `ethucy` CLI's predictor evaluation as plain dicts.

use std::path::PathBuf;

use ethucy::eval::{self, EvalError, Protocol};
use ethucy::{Dataset, LoadError, Pedestrian};
use numpy::PyArray1;
use pyo3::exceptions::{PyOSError, PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use crate::arrays::from_f32;
use crate::bench::plain;

/// A loading error as `OSError` (the file could not be read) or `ValueError` (malformed
/// contents, a bad frame step), with the loader's message naming file and line.
fn load_error(e: LoadError) -> PyErr {
    match e {
        LoadError::Io { .. } => PyOSError::new_err(e.to_string()),
        _ => PyValueError::new_err(e.to_string()),
    }
}

/// One track: `{"id", "frames" (int64, indices into the recording's frames), "times"
/// (float32, s), "positions" (float32, (n, 2), m)}`.
fn track<'py>(py: Python<'py>, p: &Pedestrian) -> PyResult<Bound<'py, PyDict>> {
    let out = PyDict::new(py);
    out.set_item("id", p.id)?;
    let frames: Vec<i64> = p.frames.iter().map(|&f| f as i64).collect();
    out.set_item("frames", PyArray1::from_vec(py, frames))?;
    out.set_item("times", PyArray1::from_slice(py, &p.times))?;
    out.set_item(
        "positions",
        from_f32(py, p.positions.as_flattened(), &[p.positions.len(), 2])?,
    )?;
    Ok(out)
}

/// The dict of [`load_ethucy`].
fn dataset<'py>(py: Python<'py>, data: &Dataset) -> PyResult<Bound<'py, PyDict>> {
    let out = PyDict::new(py);
    out.set_item("source", &data.source)?;
    out.set_item("frame_step", data.frame_step)?;
    out.set_item("frame_interval", data.frame_interval)?;
    out.set_item("rows", data.rows)?;
    out.set_item("frames", PyArray1::from_slice(py, &data.frames))?;
    out.set_item("frame_times", PyArray1::from_slice(py, &data.frame_times))?;
    let tracks = data.pedestrians.iter().map(|p| track(py, p));
    out.set_item("pedestrians", PyList::new(py, tracks.collect::<PyResult<Vec<_>>>()?)?)?;
    Ok(out)
}

/// Loads an ETH/UCY file (`frame id x y` rows) with `frame_step` seconds per annotated
/// frame, as `examples/ethucy` does: `{"source", "frame_step", "frame_interval", "rows",
/// "frames" (float64 unique frame ids), "frame_times" (float64, s), "pedestrians"}`, each
/// pedestrian `{"id", "frames", "times", "positions"}` in order of first appearance. An
/// unreadable file raises `OSError`, malformed contents `ValueError` naming file and line.
#[pyfunction]
#[pyo3(signature = (path, *, frame_step = 0.4))]
pub fn load_ethucy<'py>(py: Python<'py>, path: PathBuf, frame_step: f64) -> PyResult<Bound<'py, PyDict>> {
    let data = py.detach(|| ethucy::load(&path, frame_step)).map_err(load_error)?;
    dataset(py, &data)
}

/// Scores the `ethucy` CLI's predictors (constant velocity, last step and observation mean;
/// constant turn rate; circular orbit) on each file of `data` with the standard protocol (8
/// observed, 12 predicted frames), the GIL released, and returns `results.json`'s
/// contents: `{"frame_step", "protocol": {"observed", "predicted"}, "rows": [...]}`, one row
/// `{"file", "predictor", "windows", "pairs", "ade", "fde"}` per (file, predictor); `ade`
/// and `fde` are None for a file with no complete window.
#[pyfunction]
#[pyo3(signature = (data, *, frame_step = 0.4))]
pub fn evaluate_predictors<'py>(py: Python<'py>, data: Vec<PathBuf>, frame_step: f64) -> PyResult<Bound<'py, PyDict>> {
    let protocol = Protocol::default();
    let rows = py
        .detach(|| eval::evaluate_files(&data, frame_step, &protocol))
        .map_err(|e| match e {
            EvalError::Load(e) => load_error(e),
            EvalError::Predict(e) => PyRuntimeError::new_err(e.to_string()),
        })?;
    let out = PyDict::new(py);
    out.set_item("frame_step", frame_step)?;
    out.set_item("protocol", plain(py, &protocol)?)?;
    out.set_item("rows", plain(py, &rows)?)?;
    Ok(out)
}
