//! The MPPI framework as a Python module (`import mppi`): a controller from built-in parts
//! given as dicts or a TOML file, or from Python-written dynamics and costs; NumPy arrays in
//! and out; built-in models stepped on their own. With the `benchmarks` feature also the paper
//! benchmark's, the ablation study's and the safety-filter benchmark's runs, shards and merges
//! as plain data, and the ETH/UCY recordings, predictor evaluation and replay benchmark
//! (shards and merges too). See `docs/python.md`.

use pyo3::prelude::*;

mod args;
mod arrays;
#[cfg(feature = "benchmarks")]
mod bench;
mod compiled;
mod controller;
mod errors;
#[cfg(feature = "benchmarks")]
mod interrupt;
mod models;
#[cfg(feature = "benchmarks")]
mod options;
mod parts;
#[cfg(feature = "benchmarks")]
mod recordings;
mod spec;
#[cfg(feature = "benchmarks")]
mod studies;

/// The `mppi` module.
#[pymodule]
fn mppi(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<controller::PyController>()?;
    m.add_class::<controller::PySolveReport>()?;
    m.add_class::<parts::PyDynamics>()?;
    m.add_class::<parts::PyCost>()?;
    m.add("SolveError", m.py().get_type::<errors::SolveError>())?;
    m.add_function(wrap_pyfunction!(models::step_model, m)?)?;
    #[cfg(feature = "benchmarks")]
    add_runners(m)?;
    Ok(())
}

/// The benchmark runners, with the `benchmarks` feature (see `docs/python.md`).
#[cfg(feature = "benchmarks")]
fn add_runners(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(bench::run_benchmark, m)?)?;
    m.add_function(wrap_pyfunction!(bench::merge_benchmark, m)?)?;
    m.add_function(wrap_pyfunction!(studies::run_ablation, m)?)?;
    m.add_function(wrap_pyfunction!(studies::merge_ablation, m)?)?;
    m.add_function(wrap_pyfunction!(studies::run_safety_filter, m)?)?;
    m.add_function(wrap_pyfunction!(studies::merge_safety_filter, m)?)?;
    m.add_function(wrap_pyfunction!(recordings::load_ethucy, m)?)?;
    m.add_function(wrap_pyfunction!(recordings::evaluate_predictors, m)?)?;
    m.add_function(wrap_pyfunction!(recordings::run_replay, m)?)?;
    m.add_function(wrap_pyfunction!(recordings::merge_replay, m)?)?;
    m.add_function(wrap_pyfunction!(options::defaults, m)?)?;
    Ok(())
}
