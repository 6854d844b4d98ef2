//! Stepping a built-in model from Python (`mppi.step_model`), so that a simulation uses the
//! controller's own equations instead of a re-derived integrator.

use mppi::{Batch, BatchMut};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

use crate::{arrays, spec};

/// The state after `dt` seconds under `control`, by the built-in model of the `dynamics` spec
/// dict: one state `(nx,)` under one control `(nu,)`, or `K` states `(K, nx)` under `K`
/// controls `(K, nu)`, each row stepped on its own.
#[pyfunction]
pub fn step_model<'py>(
    py: Python<'py>,
    dynamics: &Bound<'py, PyAny>,
    state: &Bound<'py, PyAny>,
    control: &Bound<'py, PyAny>,
    dt: f32,
) -> PyResult<Bound<'py, PyAny>> {
    let model = spec::dynamics(dynamics)?;
    if !(dt.is_finite() && dt > 0.0) {
        return Err(PyValueError::new_err(format!("dt: {dt}, must be finite and > 0")));
    }
    let (nx, nu) = (model.state_dim(), model.control_dim());
    let (x, x_shape) = arrays::to_f32(state, "state")?;
    let rows = match x_shape[..] {
        [n] if n == nx => 1,
        [k, n] if n == nx && k > 0 => k,
        _ => {
            return Err(PyValueError::new_err(format!(
                "state: shape {x_shape:?}, expected ({nx},) or (K, {nx}) for {}",
                model.name()
            )));
        }
    };
    let u_shape = if x_shape.len() == 1 { vec![nu] } else { vec![rows, nu] };
    let u = arrays::to_f32_shaped(control, "control", &u_shape)?;
    let mut columns = transpose(&x, rows);
    model.step(
        &mut BatchMut::new(&mut columns, rows),
        &Batch::new(&transpose(&u, rows), rows),
        dt,
    );
    arrays::from_f32(py, &transpose(&columns, nx), &x_shape)
}

/// The `rows x (len / rows)` row-major matrix `values` transposed.
fn transpose(values: &[f32], rows: usize) -> Vec<f32> {
    let cols = values.len() / rows;
    (0..values.len())
        .map(|i| values[(i % rows) * cols + i / rows])
        .collect()
}
