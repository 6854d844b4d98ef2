//! The ETH/UCY recordings (`examples/ethucy`) from Python: a file's tracks as NumPy arrays,
//! and the `ethucy` CLI's predictor evaluation and replay benchmark (with its shards and
//! their merge) as plain dicts.

use std::path::PathBuf;

use mppi_ethucy::benchmark::{ReplayRecord, summarize};
use mppi_ethucy::eval::{self, EvalError, Protocol};
use mppi_ethucy::options::{DataArgs, ReplayRun};
use mppi_ethucy::setup::{ReplaySetup, SetupError};
use mppi_ethucy::shard::ReplayShardOutput;
use mppi_ethucy::{Dataset, LoadError, Pedestrian};
use mppi_social::shard::ShardFile;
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
    let data = py.detach(|| mppi_ethucy::load(&path, frame_step)).map_err(load_error)?;
    dataset(py, &data)
}

/// Scores the `ethucy` CLI's predictors (constant velocity, last step and observation mean;
/// constant turn rate; circular orbit) on each file of `data` with the standard protocol (8
/// observed, 12 predicted frames), with the CLI's `frame_step` ([`DataArgs`]), the GIL
/// released, and returns `results.json`'s contents: `{"frame_step", "protocol": {"observed",
/// "predicted"}, "rows": [...]}`, one row `{"file", "predictor", "windows", "pairs", "ade",
/// "fde"}` per (file, predictor); `ade` and `fde` are None for a file with no complete window.
#[pyfunction]
#[pyo3(signature = (data, **options), text_signature = "(data, *, frame_step=0.4)")]
pub fn evaluate_predictors<'py>(
    py: Python<'py>,
    data: Bound<'py, PyAny>,
    options: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyDict>> {
    let args: DataArgs = crate::options::read(&[data], options)?;
    let protocol = Protocol::default();
    let rows = py
        .detach(|| eval::evaluate_files(&args.data, args.frame_step, &protocol))
        .map_err(|e| match e {
            EvalError::Load(e) => load_error(e),
            EvalError::Predict(e) => PyRuntimeError::new_err(e.to_string()),
        })?;
    let out = PyDict::new(py);
    out.set_item("frame_step", args.frame_step)?;
    out.set_item("protocol", plain(py, &protocol)?)?;
    out.set_item("rows", plain(py, &rows)?)?;
    Ok(out)
}

/// A replay setup's error as `OSError` (a file could not be read) or `ValueError`.
fn setup_error(e: SetupError) -> PyErr {
    match e {
        SetupError::Load(e) => load_error(e),
        e => PyValueError::new_err(e.to_string()),
    }
}

/// `{"run": {...}, "records": [...], "summaries": [...]}`: `replay_summary.json`'s run
/// options and summaries and `replay_episodes.json`'s records.
fn replay_results<'py>(
    py: Python<'py>,
    run: &serde_json::Value,
    records: &[ReplayRecord],
) -> PyResult<Bound<'py, PyDict>> {
    let out = PyDict::new(py);
    out.set_item("run", crate::spec::to_py(py, run)?)?;
    out.set_item("records", plain(py, records)?)?;
    out.set_item("summaries", plain(py, &summarize(records))?)?;
    Ok(out)
}

/// Runs the `ethucy --replay` benchmark on the files of `data` with the CLI's options
/// (`ethucy --help`; [`ReplayRun`]) as keyword arguments (`configs` is the CLI's `--config`;
/// `filter`: also every method through the CBF-QP safety filter, with `filter_config` a TOML
/// file or the built-in parameters), the GIL released. Returns `{"run", "records",
/// "summaries"}` as `replay_summary.json` and `replay_episodes.json` hold them; with `shard`
/// (`"INDEX/COUNT"` of the windows) also `"shard_file"` for [`merge_replay`].
#[pyfunction]
#[pyo3(
    signature = (data, **options),
    text_signature = "(data, *, frame_step=0.4, windows=100, kinds=['crossing', 'along'], methods=['vanilla@paper', 'pgif@paper', 'pgif@library-default'], configs=[], steps_per_metre=14.285714285714286, cv_window=1, hypotheses=False, history=8, filter=False, filter_config=None, split=None, threads=0, pedestrians=None, shard=None)"
)]
pub fn run_replay<'py>(
    py: Python<'py>,
    data: Bound<'py, PyAny>,
    options: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyDict>> {
    let args: ReplayRun = crate::options::read(&[data], options)?;
    let options = args.options().map_err(crate::errors::config)?;
    let (shard, threads) = (args.sweep.shard, args.sweep.threads);
    let setup = py.detach(|| ReplaySetup::new(options, &mut |_| {}).map_err(setup_error))?;
    let records = crate::interrupt::interruptible(py, "run_replay", |hooks| setup.run(shard, threads, hooks))?
        .map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
    let out = replay_results(py, &setup.run_info(), &records)?;
    if let Some(shard) = shard {
        out.set_item("shard_file", setup.shard_output(shard, records).to_toml())?;
    }
    Ok(out)
}

/// Merges the shard files of one replay run (texts or paths, every shard once in any order)
/// into the `{"run", "records", "summaries"}` of one run over all the windows: the same
/// except the timings. Shards of different runs, or a shard missing or given twice, raise
/// `ValueError`.
#[pyfunction]
pub fn merge_replay<'py>(py: Python<'py>, shards: Vec<Bound<'py, PyAny>>) -> PyResult<Bound<'py, PyDict>> {
    let outputs: Vec<mppi_social::shard::Sourced<ReplayShardOutput>> = crate::bench::shard_files(&shards)?;
    let records = mppi_ethucy::shard::merge(&outputs).map_err(PyValueError::new_err)?;
    let run = serde_json::from_str(&outputs[0].output.run)
        .map_err(|e| PyValueError::new_err(format!("merge: the shards' run: {e}")))?;
    replay_results(py, &run, &records)
}
