//! The ablation runner (social-nav's `ablation`) and the safety-filter benchmark
//! (`examples/safety-filter`) from Python: their rows, records and summaries as plain data,
//! a shard of a run, and the merge of shards.

use std::path::PathBuf;

use mppi_safety_filter::benchmark::{self as filtered, Variant};
use mppi_safety_filter::options::FilterRunArgs;
use mppi_safety_filter::shard::FilterShardOutput;
use mppi_social::ablation::{self, AblationShardOutput, StudyPart};
use mppi_social::backend::Backends;
use mppi_social::benchmark::RunPlan;
use mppi_social::shard::{Shard, ShardFile};
use mppi_social::study_args::StudyArgs;
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::bench::{plain, shard_files};
use crate::interrupt::interruptible;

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
/// those whose method `rows` names) under each perception mode (`"oracle"`, `"cv-SIGMA"`),
/// with the CLI's options (`ablation --help`; [`StudyArgs`]) as keyword arguments, the GIL
/// released. Returns `{"rows": [...], "episodes": {mode: [...]}}` as `ablation.json` and
/// `episodes_<mode>.csv` hold them; with `shard`, also `"shard_file"` for [`merge_ablation`].
#[pyfunction]
#[pyo3(
    signature = (presets, **options),
    text_signature = "(presets, *, config=None, seeds=100, first_seed=0, levels=['easy', 'medium', 'hard'], noise_seeds=1, threads=0, pedestrians=None, shard=None, backend='cpu', modes=['oracle', 'cv-0.05', 'cv-0.1'], rows=[])"
)]
pub fn run_ablation<'py>(
    py: Python<'py>,
    presets: Bound<'py, PyAny>,
    options: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyDict>> {
    let args: StudyArgs = crate::options::read(&[presets], options)?;
    let whole = args.plan().map_err(PyValueError::new_err)?;
    let mut loaded = ablation::load_presets(&args.presets).map_err(crate::errors::config)?;
    ablation::select_rows(&mut loaded, &args.rows, &args.presets).map_err(PyValueError::new_err)?;
    let paths: Vec<PathBuf> = loaded.into_iter().map(|(p, _)| p).collect();
    let run = &args.run;
    let plan = Shard::part(run.sweep.shard, &whole);
    let backends = Backends::open(run.backend).map_err(crate::errors::config)?;
    let parts = interruptible(py, "run_ablation", |hooks| {
        ablation::run_study(
            &paths,
            &args.modes,
            run.sweep.pedestrians,
            &plan,
            &backends,
            run.sweep.threads,
            hooks,
        )
    })?
    .map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
    let out = study(py, &plan, &parts)?;
    if let Some(shard) = run.sweep.shard {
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
/// `"filtered"`), the filter of `filter_config` (or the built-in parameters) with the fields
/// of `filter` (a dict, the CLI's `--set`), with the CLI's options (`safety-filter --help`;
/// [`FilterRunArgs`]) as keyword arguments, the GIL released. Returns `{"records": [...],
/// "summaries": [...]}`; with `shard`, also `"shard_file"` for [`merge_safety_filter`].
#[pyfunction]
#[pyo3(
    signature = (**options),
    text_signature = "(*, config=None, seeds=100, first_seed=0, levels=['easy', 'medium', 'hard'], noise_seeds=1, threads=0, pedestrians=None, shard=None, backend='cpu', filter_config=None, filter={}, methods=['vanilla', 'pgif'], modes=['unfiltered', 'filtered'])"
)]
pub fn run_safety_filter<'py>(py: Python<'py>, options: Option<&Bound<'py, PyDict>>) -> PyResult<Bound<'py, PyDict>> {
    let args: FilterRunArgs = crate::options::read(&[], options)?;
    let run = &args.run;
    let config = run.benchmark_config().map_err(crate::errors::config)?;
    let filter = args.filter().map_err(crate::errors::config)?;
    let whole = run.plan().map_err(PyValueError::new_err)?;
    let variants = args.variants().map_err(PyValueError::new_err)?;
    let plan = Shard::part(run.sweep.shard, &whole);
    let backends = Backends::open(run.backend).map_err(crate::errors::config)?;
    let records = interruptible(py, "run_safety_filter", |hooks| {
        filtered::run_benchmark(&config, &filter, &plan, &variants, &backends, run.sweep.threads, hooks)
    })?
    .map_err(|e| match e {
        mppi_safety_filter::SafetyFilterError::Config(e) => crate::errors::config(e),
        e => PyRuntimeError::new_err(e.to_string()),
    })?;
    let out = filtered_results(py, &plan, &variants, &records)?;
    if let Some(shard) = run.sweep.shard {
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
