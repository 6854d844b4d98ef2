//! Parts and settings from Python dicts or a TOML file, through the core's serde specs (the
//! schema of the TOML configs: `kind` names a registered part).

use mppi::{ConfigError, CostSpec, DynamicsSpec, MppiConfig, ProblemSpec};
use pyo3::exceptions::{PyOverflowError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};
use serde::Deserialize;
use serde::de::DeserializeOwned;
use serde_json::Value;

// The typetag registrations of the built-in parts live in these crates: without a reference
// the linker drops them, and every `kind` they define would be unknown.
use mppi_costs as _;
use mppi_dynamics as _;

/// A Python value (dicts, lists, tuples, numbers, strings, None, paths, NumPy arrays and scalars) as
/// JSON, so serde reads it with the same schema as a TOML file. A float that is not finite is a
/// `ValueError` and an integer beyond i64 and u64 an `OverflowError`, each naming its field
/// (`at`, a dotted path: `mppi.seed`, `costs[1].weight`); JSON cannot carry either to the
/// field's own check (a NaN would arrive as `null`, an absent optional value).
pub fn to_json(obj: &Bound<'_, PyAny>, at: &str) -> PyResult<Value> {
    if obj.is_none() {
        Ok(Value::Null)
    } else if obj.is_instance_of::<PyBool>() {
        Ok(Value::Bool(obj.extract()?))
    } else if obj.is_instance_of::<PyInt>() {
        // Any integer of a field: i64, or u64 (a seed takes all 64 bits).
        let range = || {
            PyOverflowError::new_err(format!(
                "{at} = {obj}: out of range, an integer field takes {}..={} (a seed 0..={})",
                i64::MIN,
                u64::MAX,
                u64::MAX
            ))
        };
        let i: i128 = obj.extract().map_err(|_| range())?;
        match (i64::try_from(i), u64::try_from(i)) {
            (Ok(i), _) => Ok(Value::from(i)),
            (_, Ok(u)) => Ok(Value::from(u)),
            _ => Err(range()),
        }
    } else if obj.is_instance_of::<PyFloat>() {
        match obj.extract::<f64>()? {
            x if x.is_finite() => Ok(Value::from(x)),
            _ => Err(PyValueError::new_err(format!("{at} = {obj}: must be finite"))),
        }
    } else if obj.is_instance_of::<PyString>() {
        Ok(Value::String(obj.extract()?))
    } else if let Ok(dict) = obj.cast::<PyDict>() {
        let mut map = serde_json::Map::new();
        for (k, v) in dict.iter() {
            let key: String = k
                .extract()
                .map_err(|_| PyValueError::new_err(format!("{at}: keys must be strings, got {k}")))?;
            let value = to_json(&v, &format!("{at}.{key}"))?;
            map.insert(key, value);
        }
        Ok(Value::Object(map))
    } else if obj.is_instance_of::<PyList>() || obj.is_instance_of::<PyTuple>() {
        let items = obj
            .try_iter()?
            .enumerate()
            .map(|(i, v)| to_json(&v?, &format!("{at}[{i}]")));
        Ok(Value::Array(items.collect::<PyResult<_>>()?))
    } else if obj.hasattr("__fspath__")? {
        // A path (`os.PathLike`) as its text.
        to_json(&obj.call_method0("__fspath__")?, at)
    } else if obj.hasattr("tolist")? {
        // NumPy arrays and scalars.
        to_json(&obj.call_method0("tolist")?, at)
    } else {
        Err(PyValueError::new_err(format!(
            "{at}: cannot read a {} as a config value",
            obj.get_type().name()?
        )))
    }
}

/// JSON as plain Python data: dicts, lists, numbers, strings, bools and None (the runners'
/// results).
#[cfg(feature = "benchmarks")]
pub fn to_py<'py>(py: Python<'py>, value: &Value) -> PyResult<Bound<'py, PyAny>> {
    Ok(match value {
        Value::Null => py.None().into_bound(py),
        Value::Bool(b) => PyBool::new(py, *b).to_owned().into_any(),
        Value::Number(n) => match (n.as_i64(), n.as_u64()) {
            (Some(i), _) => i.into_pyobject(py)?.into_any(),
            (None, Some(u)) => u.into_pyobject(py)?.into_any(),
            _ => n.as_f64().unwrap_or(f64::NAN).into_pyobject(py)?.into_any(),
        },
        Value::String(s) => PyString::new(py, s).into_any(),
        Value::Array(items) => {
            PyList::new(py, items.iter().map(|v| to_py(py, v)).collect::<PyResult<Vec<_>>>()?)?.into_any()
        }
        Value::Object(map) => {
            let dict = PyDict::new(py);
            for (k, v) in map {
                dict.set_item(k, to_py(py, v)?)?;
            }
            dict.into_any()
        }
    })
}

/// `value` as `T`; a schema error (unknown kind or field, wrong type) names `at`.
pub fn from_json<T: DeserializeOwned>(value: Value, at: &str) -> Result<T, ConfigError> {
    serde_json::from_value(value).map_err(|e| ConfigError::Parse {
        source_name: at.into(),
        message: e.to_string(),
    })
}

/// A Python dict as `T`, errors as `ValueError` naming `at`.
pub fn from_py<T: DeserializeOwned>(obj: &Bound<'_, PyAny>, at: &str) -> PyResult<T> {
    from_json(to_json(obj, at)?, at).map_err(crate::errors::config)
}

/// Builds a built-in dynamics model from its spec dict.
pub fn dynamics(obj: &Bound<'_, PyAny>) -> PyResult<Box<dyn mppi::Dynamics>> {
    let spec: Box<dyn DynamicsSpec> = from_py(obj, "dynamics")?;
    spec.build().map_err(crate::errors::config)
}

/// Builds a built-in cost term from its spec dict; `at` names it in errors (`costs[2]`).
pub fn cost(obj: &Bound<'_, PyAny>, at: &str) -> PyResult<Box<dyn mppi::Cost>> {
    let spec: Box<dyn CostSpec> = from_py(obj, at)?;
    spec.build().map_err(crate::errors::config)
}

/// Which backend evaluates the rollouts of a problem of built-in parts.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum BackendSpec {
    /// [`mppi::SerialBackend`]: the calling thread.
    Serial {
        /// Rollouts per chunk.
        #[serde(default = "default_chunk")]
        chunk: usize,
    },
    /// [`mppi_cpu::RayonBackend`]: chunks of rollouts on worker threads.
    Rayon {
        /// Worker threads (0: one per core).
        #[serde(default)]
        threads: usize,
        /// Rollouts per chunk.
        #[serde(default = "default_chunk")]
        chunk: usize,
    },
    /// [`mppi_cpu::SpinBackend`]: chunks of rollouts on the caller and persistent workers.
    Spin {
        /// Threads, the caller included (0: one per core).
        #[serde(default)]
        threads: usize,
        /// Rollouts per chunk.
        #[serde(default = "default_chunk")]
        chunk: usize,
    },
}

fn default_chunk() -> usize {
    mppi::kernel::DEFAULT_CHUNK
}

impl Default for BackendSpec {
    fn default() -> Self {
        Self::Rayon {
            threads: 0,
            chunk: default_chunk(),
        }
    }
}

impl BackendSpec {
    /// Builds the backend.
    pub fn build(self) -> Result<Box<dyn mppi::Backend + Sync>, ConfigError> {
        match self {
            Self::Serial { chunk } => {
                mppi::error::ensure(chunk > 0, "backend.chunk", chunk, "must be at least 1")?;
                Ok(Box::new(mppi::SerialBackend::new(chunk)))
            }
            Self::Rayon { threads, chunk } => Ok(Box::new(mppi_cpu::RayonBackend::new(threads, chunk)?)),
            Self::Spin { threads, chunk } => Ok(Box::new(mppi_cpu::SpinBackend::new(threads, chunk)?)),
        }
    }

    /// How many threads may call a part at once (at least; the caller included) and the
    /// largest chunk, for `samples` rollouts: what a compiled step's buffers are sized for.
    pub fn sizing(self, samples: usize) -> crate::compiled::Sizing {
        let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
        let (threads, chunk) = match self {
            Self::Serial { chunk } => (1, chunk),
            Self::Rayon { threads, chunk } | Self::Spin { threads, chunk } => (threads.max(cores), chunk),
        };
        crate::compiled::Sizing {
            threads: threads + 1,
            chunk: chunk.clamp(1, samples.max(1)),
        }
    }
}

/// What a TOML file gives a controller: its `[mppi]`, `[problem]` and optional `backend`
/// tables. Other tables (a config-run file's `steps`, `state`, `check`) are ignored, so the
/// files of `examples/config-run` load as they are.
#[derive(Debug, Deserialize)]
pub struct FileSpec {
    /// The controller's settings.
    pub mppi: MppiConfig,
    /// Dynamics and costs by kind.
    pub problem: ProblemSpec,
    /// The backend (the default when absent).
    #[serde(default)]
    pub backend: Option<BackendSpec>,
}

/// Reads a controller's file.
pub fn load(path: &std::path::Path) -> Result<FileSpec, ConfigError> {
    let text = mppi::files::read_config(path)?;
    toml::from_str(&text).map_err(|e| ConfigError::Parse {
        source_name: path.display().to_string(),
        message: e.to_string().trim_end().to_string(),
    })
}
