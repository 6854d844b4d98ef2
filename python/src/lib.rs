//! The MPPI framework as a Python module (`import mppi`): a controller from built-in parts
//! given as dicts or a TOML file, or from Python-written dynamics and costs; NumPy arrays in
//! and out; the paper benchmark's runs, shards and merges as plain data; the ETH/UCY recordings and
//! predictor evaluation. See `docs/python.md`.

use pyo3::prelude::*;

mod arrays;
mod bench;
mod controller;
mod errors;
mod parts;
mod recordings;
mod spec;

/// The `mppi` module.
#[pymodule]
fn mppi(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<controller::PyController>()?;
    m.add_class::<controller::PySolveReport>()?;
    m.add_class::<parts::PyDynamics>()?;
    m.add_class::<parts::PyCost>()?;
    m.add("SolveError", m.py().get_type::<errors::SolveError>())?;
    m.add_function(wrap_pyfunction!(bench::run_benchmark, m)?)?;
    m.add_function(wrap_pyfunction!(bench::merge_benchmark, m)?)?;
    m.add_function(wrap_pyfunction!(recordings::load_ethucy, m)?)?;
    m.add_function(wrap_pyfunction!(recordings::evaluate_predictors, m)?)?;
    Ok(())
}
