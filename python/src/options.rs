//! A runner's keyword arguments read into its options struct, the one its command line reads
//! (`mppi_social::cli::RunArgs` and the others): an argument not given takes the command
//! line's default ([`defaults`] lists them), an unknown one is a `TypeError` as Python raises
//! for a function's, and a bad value names its argument: `OverflowError` for an integer out
//! of range, `TypeError` for a non-integer where an integer is expected, `ValueError` for
//! anything else.

use mppi_ethucy::options::{DataArgs, ReplayRun};
use mppi_safety_filter::options::FilterRunArgs;
use mppi_social::cli::RunArgs;
use mppi_social::study_args::StudyArgs;
use pyo3::exceptions::{PyOverflowError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use serde::Serialize;
use serde::de::DeserializeOwned;
use serde_json::{Map, Value};

use crate::spec::{to_json, to_py};

/// The options of a Python runner.
pub trait RunnerOptions: Serialize + DeserializeOwned + Default {
    /// The Python function.
    const FUNCTION: &'static str;
    /// Its positional arguments, which have no default.
    const POSITIONAL: &'static [&'static str] = &[];
}

impl RunnerOptions for RunArgs {
    const FUNCTION: &'static str = "run_benchmark";
}

impl RunnerOptions for StudyArgs {
    const FUNCTION: &'static str = "run_ablation";
    const POSITIONAL: &'static [&'static str] = &["presets"];
}

impl RunnerOptions for FilterRunArgs {
    const FUNCTION: &'static str = "run_safety_filter";
}

impl RunnerOptions for ReplayRun {
    const FUNCTION: &'static str = "run_replay";
    const POSITIONAL: &'static [&'static str] = &["data"];
}

impl RunnerOptions for DataArgs {
    const FUNCTION: &'static str = "evaluate_predictors";
    const POSITIONAL: &'static [&'static str] = &["data"];
}

/// `T`'s defaults as a JSON object.
fn default_fields<T: RunnerOptions>() -> Map<String, Value> {
    match serde_json::to_value(T::default()) {
        Ok(Value::Object(fields)) => fields,
        other => unreachable!("options serialise as an object, not {other:?}"),
    }
}

/// `T` from its positional arguments (`T::POSITIONAL`, in order) and keyword arguments.
pub fn read<T: RunnerOptions>(positional: &[Bound<'_, PyAny>], keywords: Option<&Bound<'_, PyDict>>) -> PyResult<T> {
    let defaults = default_fields::<T>();
    let mut given: Vec<(String, Bound<'_, PyAny>)> = T::POSITIONAL
        .iter()
        .zip(positional)
        .map(|(name, obj)| (name.to_string(), obj.clone()))
        .collect();
    for (key, obj) in keywords.into_iter().flatten() {
        let key: String = key.extract()?;
        let unexpected = if T::POSITIONAL.contains(&key.as_str()) {
            "got multiple values for argument"
        } else if !defaults.contains_key(&key) {
            "got an unexpected keyword argument"
        } else {
            given.push((key, obj));
            continue;
        };
        return Err(PyTypeError::new_err(format!("{}() {unexpected} '{key}'", T::FUNCTION)));
    }
    let values: Vec<Value> = given.iter().map(|(k, obj)| to_json(obj, k)).collect::<PyResult<_>>()?;
    // The defaults with the arguments `which` (indices into `given`) in their place, read.
    let with = |which: &mut dyn Iterator<Item = usize>| {
        let mut fields = defaults.clone();
        fields.extend(which.map(|i| (given[i].0.clone(), values[i].clone())));
        serde_json::from_value::<T>(Value::Object(fields))
    };
    with(&mut (0..given.len())).map_err(|e| {
        // The first argument that fails on its own, among the defaults, is the one to name.
        let failing = (0..given.len()).find_map(|i| with(&mut std::iter::once(i)).err().map(|e| (i, e)));
        match failing {
            Some((i, e)) => named(&given[i], &values[i], defaults.get(&given[i].0), &e),
            None => PyValueError::new_err(format!("{}: {e}", T::FUNCTION)),
        }
    })
}

/// The error of argument `name` = `obj` (`value` in JSON), whose default is `default`.
fn named(
    (name, obj): &(String, Bound<'_, PyAny>),
    value: &Value,
    default: Option<&Value>,
    e: &serde_json::Error,
) -> PyErr {
    let integer = |v: &Value| v.is_i64() || v.is_u64();
    if default.is_some_and(integer) {
        if !integer(value) {
            return PyTypeError::new_err(format!("{name}: expected an integer, got {obj:?}"));
        }
        if let Some(max) = largest(&e.to_string()) {
            return PyOverflowError::new_err(format!("{name} = {obj}: out of range, must be in 0..={max}"));
        }
    }
    PyValueError::new_err(format!("{name}: {e}"))
}

/// The largest value of the unsigned type a serde range error names (`invalid value: integer
/// `-1`, expected u32`).
fn largest(message: &str) -> Option<u64> {
    let expected = message
        .strip_prefix("invalid value: integer ")?
        .rsplit("expected ")
        .next()?;
    Some(match expected {
        "u8" => u8::MAX.into(),
        "u16" => u16::MAX.into(),
        "u32" => u32::MAX.into(),
        "u64" => u64::MAX,
        "usize" => usize::MAX as u64,
        _ => return None,
    })
}

/// The defaults of `function`'s keyword arguments, the command line's: `{name: value}` (the
/// runners `run_benchmark`, `run_ablation`, `run_safety_filter`, `run_replay` and
/// `evaluate_predictors`). Raises `ValueError` for another name.
#[pyfunction]
pub fn defaults<'py>(py: Python<'py>, function: &str) -> PyResult<Bound<'py, PyAny>> {
    fn keywords<T: RunnerOptions>() -> Value {
        let mut fields = default_fields::<T>();
        for p in T::POSITIONAL {
            fields.remove(*p);
        }
        Value::Object(fields)
    }
    let fields = match function {
        RunArgs::FUNCTION => keywords::<RunArgs>(),
        StudyArgs::FUNCTION => keywords::<StudyArgs>(),
        FilterRunArgs::FUNCTION => keywords::<FilterRunArgs>(),
        ReplayRun::FUNCTION => keywords::<ReplayRun>(),
        DataArgs::FUNCTION => keywords::<DataArgs>(),
        _ => {
            return Err(PyValueError::new_err(format!(
                "defaults: `{function}` is not a runner: expected run_benchmark, run_ablation, run_safety_filter, run_replay or evaluate_predictors"
            )));
        }
    };
    to_py(py, &fields)
}
