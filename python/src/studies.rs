//! The ablation runner (social-nav's `ablation`) and the safety-filter benchmark
//! (`examples/safety-filter`) from Python: their rows, records and summaries as plain data,
//! a shard of a run, and the merge of shards.

use std::path::PathBuf;

use mppi_harness::lists::reject_duplicates;
use mppi_safety_filter::SafetyFilterConfig;
use mppi_safety_filter::benchmark::{self as filtered, Variant};
use mppi_safety_filter::shard::FilterShardOutput;
use mppi_social::ablation::{self, AblationShardOutput, PerceptionMode, StudyPart};
use mppi_social::backend::Backends;
use mppi_social::benchmark::RunPlan;
use mppi_social::shard::{Shard, ShardFile};
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::bench::{plain, run_args, shard, shard_files};
use crate::interrupt::interruptible;
use crate::spec::{from_json, to_json};

/// `{"rows": [...], "episodes": {mode: [...]}}` of a study's parts, as `ablation.json` and
/// the `episodes_<mode>.csv` files hold them.
fn study<'py>(py: Python<'py>, plan: &RunPlan, parts: &[StudyPart]) -> PyResult<Bound<'py, PyDict>> {
    let rows: Vec<_> = parts.iter().flat_map(|p| p.rows(plan)).collect();
    let episodes = PyDict::new(py);
    for mode in parts.chunk_by(|a, b| a.mode == b.mode) {
        let records: Vec<_> = mode.iter().flat_map(|p| &p.records).collect();
        episodes.set_item(mode[0].mode.label(), plain(py, &records)?)?;
    }
    let out = PyDict::new(py);
    out.set_item("rows", plain(py, &rows)?)?;
    out.set_item("episodes", episodes)?;
    Ok(out)
}

/// Runs the conservatism study as `ablation` does: every preset of the folder `presets` (or
/// those whose method `rows` names) under each perception mode (`"oracle"`, `"cv-SIGMA"`;
/// default the study's three), with the run options of [`crate::bench::run_benchmark`], the
/// GIL released. Returns `{"rows": [...], "episodes": {mode: [...]}}` as `ablation.json` and
/// `episodes_<mode>.csv` hold them; with `shard`, also `"shard_file"` for [`merge_ablation`].
#[pyfunction]
#[pyo3(signature = (presets, *, modes = None, rows = None, seeds = 100, first_seed = 0, levels = None, noise_seeds = 1, threads = 0, shard = None, pedestrians = None))]
#[allow(clippy::too_many_arguments, reason = "the CLI's options as keyword arguments")]
pub fn run_ablation<'py>(
    py: Python<'py>,
    presets: PathBuf,
    modes: Option<Vec<String>>,
    rows: Option<Vec<String>>,
    #[pyo3(from_py_with = crate::args::seeds)] seeds: u32,
    #[pyo3(from_py_with = crate::args::first_seed)] first_seed: u32,
    levels: Option<Vec<String>>,
    #[pyo3(from_py_with = crate::args::noise_seeds)] noise_seeds: u32,
    #[pyo3(from_py_with = crate::args::threads)] threads: usize,
    shard: Option<&str>,
    pedestrians: Option<&str>,
) -> PyResult<Bound<'py, PyDict>> {
    let args = run_args(None, seeds, first_seed, levels, noise_seeds, threads, pedestrians)?;
    let modes: Vec<PerceptionMode> = match modes {
        Some(m) => m
            .iter()
            .map(|m| m.parse())
            .collect::<Result<_, _>>()
            .map_err(PyValueError::new_err)?,
        None => PerceptionMode::STUDY.to_vec(),
    };
    if modes.is_empty() {
        return Err(PyValueError::new_err("modes: needs at least one mode"));
    }
    reject_duplicates("modes", &modes.iter().map(|m| m.label()).collect::<Vec<_>>()).map_err(PyValueError::new_err)?;
    let mut loaded = ablation::load_presets(&presets).map_err(crate::errors::config)?;
    ablation::select_rows(&mut loaded, &rows.unwrap_or_default(), &presets).map_err(PyValueError::new_err)?;
    let paths: Vec<PathBuf> = loaded.into_iter().map(|(p, _)| p).collect();
    let whole = args.plan().map_err(PyValueError::new_err)?;
    let shard = self::shard(shard)?;
    let plan = Shard::part(shard, &whole);
    let parts = interruptible(py, "run_ablation", |hooks| {
        ablation::run_study(&paths, &modes, args.pedestrians, &plan, &Backends::Cpu, threads, hooks)
    })?
    .map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
    let out = study(py, &plan, &parts)?;
    if let Some(shard) = shard {
        out.set_item("shard_file", AblationShardOutput::new(&whole, shard, parts).to_toml())?;
    }
    Ok(out)
}

/// Merges the shard files of one study (texts or paths, every shard once in any order) into
/// the `{"rows", "episodes"}` of one run over all the seeds: the same except the timings.
/// Shards of different studies, or a shard missing or given twice, raise `ValueError`.
#[pyfunction]
pub fn merge_ablation<'py>(py: Python<'py>, shards: Vec<Bound<'py, PyAny>>) -> PyResult<Bound<'py, PyDict>> {
    let outputs: Vec<mppi_social::shard::Sourced<AblationShardOutput>> = shard_files(&shards)?;
    let (plan, parts) = ablation::merge(&outputs).map_err(PyValueError::new_err)?;
    study(py, &plan, &parts)
}

/// The built-in filter parameters with the fields of `overrides` (a dict) in their place,
/// validated, as the CLI's `--set FIELD=VALUE`.
fn filter_config(overrides: Option<&Bound<'_, PyAny>>) -> PyResult<SafetyFilterConfig> {
    let mut config = serde_json::to_value(SafetyFilterConfig::paper()).expect("configs serialise");
    if let Some(o) = overrides {
        let serde_json::Value::Object(fields) = to_json(o, "filter")? else {
            return Err(PyValueError::new_err("filter: expected a dict of filter fields"));
        };
        config.as_object_mut().expect("a table").extend(fields);
    }
    let config: SafetyFilterConfig = from_json(config, "filter").map_err(crate::errors::config)?;
    config.validate().map_err(|e| PyValueError::new_err(e.to_string()))?;
    Ok(config)
}

/// `{"records": [...], "summaries": [...]}` as `episodes.csv` and `summary.json` hold them.
fn filtered_results<'py>(
    py: Python<'py>,
    plan: &RunPlan,
    variants: &[Variant],
    records: &[filtered::Record],
) -> PyResult<Bound<'py, PyDict>> {
    let out = PyDict::new(py);
    out.set_item("records", plain(py, records)?)?;
    out.set_item("summaries", plain(py, &filtered::summarize(plan, variants, records))?)?;
    Ok(out)
}

/// Runs the safety-filter benchmark as `safety-filter` does: each method of the benchmark
/// config (`methods`) without and with the CBF-QP filter (`modes`: `"unfiltered"`,
/// `"filtered"`), the filter's built-in parameters with the fields of `filter` (a dict, as
/// `--set`), and the run options of [`crate::bench::run_benchmark`], the GIL released.
/// Returns `{"records": [...], "summaries": [...]}`; with `shard`, also `"shard_file"` for
/// [`merge_safety_filter`].
#[pyfunction]
#[pyo3(signature = (*, config = None, filter = None, methods = None, modes = None, seeds = 100, first_seed = 0, levels = None, noise_seeds = 1, threads = 0, shard = None, pedestrians = None))]
#[allow(clippy::too_many_arguments, reason = "the CLI's options as keyword arguments")]
pub fn run_safety_filter<'py>(
    py: Python<'py>,
    config: Option<PathBuf>,
    filter: Option<Bound<'py, PyAny>>,
    methods: Option<Vec<String>>,
    modes: Option<Vec<String>>,
    #[pyo3(from_py_with = crate::args::seeds)] seeds: u32,
    #[pyo3(from_py_with = crate::args::first_seed)] first_seed: u32,
    levels: Option<Vec<String>>,
    #[pyo3(from_py_with = crate::args::noise_seeds)] noise_seeds: u32,
    #[pyo3(from_py_with = crate::args::threads)] threads: usize,
    shard: Option<&str>,
    pedestrians: Option<&str>,
) -> PyResult<Bound<'py, PyDict>> {
    let args = run_args(config, seeds, first_seed, levels, noise_seeds, threads, pedestrians)?;
    let config = args.benchmark_config().map_err(crate::errors::config)?;
    let filter = filter_config(filter.as_ref())?;
    let methods = methods.unwrap_or_else(|| vec!["vanilla".into(), "pgif".into()]);
    let modes = modes.unwrap_or_else(|| vec!["unfiltered".into(), "filtered".into()]);
    let with_filter = |m: &String| match m.as_str() {
        "unfiltered" => Ok(false),
        "filtered" => Ok(true),
        _ => Err(PyValueError::new_err(format!(
            "modes: unknown mode `{m}`: expected `unfiltered` or `filtered`"
        ))),
    };
    let variants = Variant::grid(&methods, &modes.iter().map(with_filter).collect::<PyResult<Vec<_>>>()?);
    let whole = args.plan().map_err(PyValueError::new_err)?;
    let shard = self::shard(shard)?;
    let plan = Shard::part(shard, &whole);
    let records = interruptible(py, "run_safety_filter", |hooks| {
        filtered::run_benchmark(&config, &filter, &plan, &variants, &Backends::Cpu, threads, hooks)
    })?
    .map_err(|e| match e {
        mppi_safety_filter::SafetyFilterError::Config(e) => crate::errors::config(e),
        e => PyRuntimeError::new_err(e.to_string()),
    })?;
    let out = filtered_results(py, &plan, &variants, &records)?;
    if let Some(shard) = shard {
        let file = FilterShardOutput::new(&config, &filter, &whole, &variants, shard, records);
        out.set_item("shard_file", file.to_toml())?;
    }
    Ok(out)
}

/// Merges the shard files of one safety-filter run (texts or paths, every shard once in any
/// order) into the `{"records", "summaries"}` of one run over all the seeds: the same except
/// the timings. Shards of different runs, or a shard missing or given twice, raise
/// `ValueError`.
#[pyfunction]
pub fn merge_safety_filter<'py>(py: Python<'py>, shards: Vec<Bound<'py, PyAny>>) -> PyResult<Bound<'py, PyDict>> {
    let outputs: Vec<mppi_social::shard::Sourced<FilterShardOutput>> = shard_files(&shards)?;
    let run = mppi_safety_filter::shard::merge(&outputs).map_err(PyValueError::new_err)?;
    filtered_results(py, &run.plan, &run.variants, &run.records)
}
