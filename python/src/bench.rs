//! The paper benchmark (`examples/social-nav`, Table 1) from Python: its episode records and
//! per-(method, level) summaries as plain dicts and lists, with the CLI's options, a shard of
//! a run, and the merge of shards.

use std::path::PathBuf;

use mppi_social::backend::Backends;
use mppi_social::benchmark::{self, EpisodeRecord, RunPlan};
use mppi_social::cli::RunArgs;
use mppi_social::config::BenchmarkConfig;
use mppi_social::shard::{self, Shard, ShardFile, ShardOutput, Sourced};
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString};
use serde::Serialize;

use crate::interrupt::interruptible;
use crate::spec::to_py;

/// `{"records": [...], "summaries": [...]}` of `records`, as `summary.json` and
/// `episodes.csv` hold them (infinite distances become None, as in JSON).
fn results<'py>(
    py: Python<'py>,
    config: &BenchmarkConfig,
    plan: &RunPlan,
    records: &[EpisodeRecord],
) -> PyResult<Bound<'py, PyDict>> {
    let out = PyDict::new(py);
    out.set_item("records", plain(py, records)?)?;
    out.set_item("summaries", plain(py, &benchmark::summarize(config, plan, records))?)?;
    Ok(out)
}

/// `value` as plain Python data, through its JSON form.
pub fn plain<'py, T: Serialize + ?Sized>(py: Python<'py>, value: &T) -> PyResult<Bound<'py, PyAny>> {
    let json = serde_json::to_value(value).map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
    to_py(py, &json)
}

/// Shard files, each given as its text or its path, parsed, each with its source (its path,
/// or `shards[i]` for a text). The rule, the same for every merge: a `str` holding a line
/// break is a shard file's text (every shard file has several lines); any other `str`, or an
/// `os.PathLike`, is a path (as everywhere else in the package).
pub fn shard_files<T: ShardFile>(shards: &[Bound<'_, PyAny>]) -> PyResult<Vec<Sourced<T>>> {
    let one = |(i, s): (usize, &Bound<'_, PyAny>)| {
        let text: Option<String> = s.is_instance_of::<PyString>().then(|| s.extract()).transpose()?;
        match text.filter(|t| t.contains('\n')) {
            Some(text) => {
                let source = format!("shards[{i}]");
                T::from_toml(&text, &source).map(|output| Sourced::new(source, output))
            }
            None => T::load(&s.extract::<PathBuf>()?),
        }
        .map_err(PyValueError::new_err)
    };
    shards.iter().enumerate().map(one).collect()
}

/// Runs the paper benchmark, every (level, scene seed, noise seed, method) on `threads`
/// threads (0: one per core) with the GIL released, and returns `{"records": [...],
/// "summaries": [...]}` as the CLI's `episodes.csv` and `summary.json` hold them. The options
/// are the CLI's (`social-nav --help`; [`RunArgs`]), read and checked the same way
/// ([`crate::options`]). With `shard` (`"INDEX/COUNT"`) only that part of the seeds runs, and
/// `"shard_file"` holds the text of its shard file for [`merge_benchmark`].
#[pyfunction]
#[pyo3(
    signature = (**options),
    text_signature = "(*, config=None, seeds=100, first_seed=0, levels=['easy', 'medium', 'hard'], noise_seeds=1, threads=0, pedestrians=None, shard=None, backend='cpu')"
)]
pub fn run_benchmark<'py>(py: Python<'py>, options: Option<&Bound<'py, PyDict>>) -> PyResult<Bound<'py, PyDict>> {
    let args: RunArgs = crate::options::read(&[], options)?;
    let config = args.benchmark_config().map_err(crate::errors::config)?;
    let whole = args.plan().map_err(PyValueError::new_err)?;
    let plan = Shard::part(args.sweep.shard, &whole);
    let backends = Backends::open(args.backend).map_err(crate::errors::config)?;
    let records = interruptible(py, "run_benchmark", |hooks| {
        benchmark::run_benchmark(&config, &plan, &backends, args.sweep.threads, hooks)
    })?
    .map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
    let out = results(py, &config, &plan, &records)?;
    if let Some(shard) = args.sweep.shard {
        out.set_item(
            "shard_file",
            ShardOutput::new(&config, &whole, shard, records).to_toml(),
        )?;
    }
    Ok(out)
}

/// Merges the shard files of one run, every shard once in any order, each given as its text
/// (a `str`, e.g. `run_benchmark(shard=...)["shard_file"]`) or its path (`os.PathLike`, e.g.
/// written by `social-nav --shard`), into the `{"records": [...], "summaries": [...]}` of one
/// run over all the seeds: the same except the timings. Shards of different runs, or a shard
/// missing or given twice, raise `ValueError`.
#[pyfunction]
pub fn merge_benchmark<'py>(py: Python<'py>, shards: Vec<Bound<'py, PyAny>>) -> PyResult<Bound<'py, PyDict>> {
    let outputs: Vec<Sourced<ShardOutput>> = shard_files(&shards)?;
    let (config, plan, records) = shard::merge(&outputs).map_err(PyValueError::new_err)?;
    results(py, &config, &plan, &records)
}
