//! The dynamics trait: advance a chunk of rollouts one step.

use std::any::Any;

use crate::error::{ConfigError, ensure};
use crate::gpu::GpuForm;
use crate::problem::{Batch, BatchMut};

/// A discrete-time model advancing a whole chunk of rollouts in place.
///
/// One call per chunk and step: loop over the rollouts of each column inside, so the
/// compiler vectorises. Use [`crate::math`] for transcendental functions so that the loop
/// vectorises and a GPU backend can compute the same values.
pub trait Dynamics: Any + Send + Sync {
    /// A short name for reports and errors.
    fn name(&self) -> &str;
    /// Number of state components.
    fn state_dim(&self) -> usize;
    /// Number of control components.
    fn control_dim(&self) -> usize;
    /// Checks the model's own parameters (lengths, masses); called when the controller is
    /// built, so a struct literal with a bad value is rejected by name as a config file is.
    fn validate(&self) -> Result<(), ConfigError> {
        Ok(())
    }

    /// Advances every rollout of `state` by `dt` under `control` (both structure of arrays).
    fn step(&self, state: &mut BatchMut<'_>, control: &Batch<'_>, dt: f32);

    /// The model's GPU form (see [`GpuForm`]): `Some(self)` for a part that implements
    /// it; `None` (the default) for a CPU-only part, which a GPU backend reports as an error
    /// when it is built.
    fn gpu(&self) -> Option<&dyn GpuForm> {
        None
    }
}

/// Advances a single state vector (a batch of one rollout) in place.
pub fn step_single(dynamics: &dyn Dynamics, state: &mut [f32], control: &[f32], dt: f32) {
    dynamics.step(&mut BatchMut::new(state, 1), &Batch::new(control, 1), dt);
}

/// Largest state or control dimension of the per-sample adaptors (stack buffers).
pub const MAX_SAMPLE_DIM: usize = 32;

/// Per-sample dynamics from a closure: the quickest way to try a model.
///
/// ```
/// use mppi::{FnDynamics, step_single};
/// // A 1-D double integrator: state (position, velocity), control acceleration.
/// let model = FnDynamics::new("double integrator", 2, 1, |x: &mut [f32], u: &[f32], dt: f32| {
///     x[0] += x[1] * dt;
///     x[1] += u[0] * dt;
/// })
/// .unwrap();
/// let mut x = [0.0, 1.0];
/// step_single(&model, &mut x, &[2.0], 0.5);
/// assert_eq!(x, [0.5, 2.0]);
/// ```
pub struct FnDynamics<F> {
    name: String,
    state_dim: usize,
    control_dim: usize,
    f: F,
}

impl<F> FnDynamics<F>
where
    F: Fn(&mut [f32], &[f32], f32) + Send + Sync,
{
    /// Wraps `f(state, control, dt)`; dimensions up to [`MAX_SAMPLE_DIM`].
    pub fn new(name: impl Into<String>, state_dim: usize, control_dim: usize, f: F) -> Result<Self, ConfigError> {
        let ok = |d: usize| d > 0 && d <= MAX_SAMPLE_DIM;
        ensure(ok(state_dim), "dynamics.state_dim", state_dim, "must be in 1..=32")?;
        ensure(
            ok(control_dim),
            "dynamics.control_dim",
            control_dim,
            "must be in 1..=32",
        )?;
        Ok(Self {
            name: name.into(),
            state_dim,
            control_dim,
            f,
        })
    }
}

impl<F> Dynamics for FnDynamics<F>
where
    F: Fn(&mut [f32], &[f32], f32) + Send + Sync + 'static,
{
    fn name(&self) -> &str {
        &self.name
    }

    fn state_dim(&self) -> usize {
        self.state_dim
    }

    fn control_dim(&self) -> usize {
        self.control_dim
    }

    fn step(&self, state: &mut BatchMut<'_>, control: &Batch<'_>, dt: f32) {
        let (nx, nu, n) = (self.state_dim, self.control_dim, state.len());
        let mut x = [0.0f32; MAX_SAMPLE_DIM];
        let mut u = [0.0f32; MAX_SAMPLE_DIM];
        for k in 0..n {
            for (j, u) in u[..nu].iter_mut().enumerate() {
                *u = control.get(j, k);
            }
            let data = state.as_mut_slice();
            for (i, x) in x[..nx].iter_mut().enumerate() {
                *x = data[i * n + k];
            }
            (self.f)(&mut x[..nx], &u[..nu], dt);
            for (i, x) in x[..nx].iter().enumerate() {
                data[i * n + k] = *x;
            }
        }
    }
}
