//! The cost trait: per-rollout accumulators updated a chunk and a step at a time.

use std::any::Any;

use crate::error::{ConfigError, SolveError};
use crate::gpu::GpuForm;
use crate::problem::Batch;
use crate::problem::MAX_SAMPLE_DIM;
use crate::problem::SolveContext;

/// One term of a rollout's cost.
///
/// Each term owns one accumulator per rollout: it starts at [`Cost::initial`], every costed
/// rollout point updates it in [`Cost::running`], the final point in [`Cost::terminal`], and
/// [`Cost::finish`] turns it into the term's cost. This covers sums (most terms), minima over
/// the horizon (a goal-proximity term) and norms (the square root of a sum), with one virtual
/// call per chunk and step.
///
/// Weights belong to the term: the rollout cost is the plain sum of the finished terms. A term
/// added with [`Problem::add_cost`](crate::Problem::add_cost) can be read and changed between
/// solves through its [`Handle`](crate::Handle).
pub trait Cost: Any + Send + Sync {
    /// A short name for reports.
    fn name(&self) -> &str;

    /// Checks the term's own parameters (weights, geometry); called when the controller is
    /// built, so a struct literal with a bad value is rejected by name as a config file is.
    fn validate(&self) -> Result<(), ConfigError> {
        Ok(())
    }

    /// Checks the term against the model's dimensions when the controller is built.
    fn check_dims(&self, _state_dim: usize, _control_dim: usize) -> Result<(), ConfigError> {
        Ok(())
    }

    /// Called once per solve before any rollout, with the solve's context; `points` is the
    /// number of costed rollout points. Precompute per-solve data here.
    fn prepare(&mut self, _ctx: &SolveContext<'_>, _points: usize) -> Result<(), SolveError> {
        Ok(())
    }

    /// Initial accumulator value.
    fn initial(&self) -> f32 {
        0.0
    }

    /// Updates `acc` (one value per rollout) at costed point `point`, whose state is `state`
    /// and whose control (the one applied from that point on) is `control`.
    fn running(&self, _point: usize, _state: &Batch<'_>, _control: &Batch<'_>, _acc: &mut [f32]) {}

    /// Updates `acc` with the final rollout state.
    fn terminal(&self, _state: &Batch<'_>, _acc: &mut [f32]) {}

    /// Turns the accumulators into the term's cost (e.g. multiply by the weight).
    fn finish(&self, _acc: &mut [f32]) {}

    /// The term's GPU form (see [`GpuForm`]): `Some(self)` for a part that implements
    /// it; `None` (the default) for a CPU-only part, which a GPU backend reports as an error
    /// when it is built.
    fn gpu(&self) -> Option<&dyn GpuForm> {
        None
    }
}

type RunningFn = dyn Fn(&[f32], &[f32], usize) -> f32 + Send + Sync;
type TerminalFn = dyn Fn(&[f32]) -> f32 + Send + Sync;

/// Per-sample cost from closures: the sum over points of `running(state, control, point)`
/// plus `terminal(final_state)`.
///
/// Unlike [`FnDynamics::new`](crate::FnDynamics::new), which checks its dimensions, the
/// constructor is infallible: a closure cost has no parameter that could be out of range (its
/// dimensions are checked against the model's when the controller is built).
///
/// ```
/// use mppi::FnCost;
/// // Squared distance of the first state component to 3, plus a terminal penalty.
/// let cost = FnCost::new("to three", |x: &[f32], _u: &[f32], _t| (x[0] - 3.0).powi(2))
///     .with_terminal(|x: &[f32]| 10.0 * (x[0] - 3.0).powi(2));
/// # let _ = cost;
/// ```
pub struct FnCost {
    name: String,
    running: Box<RunningFn>,
    terminal: Option<Box<TerminalFn>>,
}

impl FnCost {
    /// A running cost from `running(state, control, point)`.
    pub fn new(
        name: impl Into<String>,
        running: impl Fn(&[f32], &[f32], usize) -> f32 + Send + Sync + 'static,
    ) -> Self {
        Self {
            name: name.into(),
            running: Box::new(running),
            terminal: None,
        }
    }

    /// Adds a terminal cost `terminal(final_state)`.
    pub fn with_terminal(mut self, terminal: impl Fn(&[f32]) -> f32 + Send + Sync + 'static) -> Self {
        self.terminal = Some(Box::new(terminal));
        self
    }
}

/// Copies rollout `k` of `batch` into `out`, returning the filled prefix.
fn gather<'a>(batch: &Batch<'_>, k: usize, out: &'a mut [f32; MAX_SAMPLE_DIM]) -> &'a [f32] {
    let dim = batch.dim();
    for (i, v) in out[..dim].iter_mut().enumerate() {
        *v = batch.get(i, k);
    }
    &out[..dim]
}

impl Cost for FnCost {
    fn name(&self) -> &str {
        &self.name
    }

    fn check_dims(&self, state_dim: usize, control_dim: usize) -> Result<(), ConfigError> {
        crate::error::ensure(
            state_dim <= MAX_SAMPLE_DIM && control_dim <= MAX_SAMPLE_DIM,
            "cost.dims",
            (state_dim, control_dim),
            "per-sample costs support at most 32 components",
        )
    }

    fn running(&self, point: usize, state: &Batch<'_>, control: &Batch<'_>, acc: &mut [f32]) {
        let (mut x, mut u) = ([0.0; MAX_SAMPLE_DIM], [0.0; MAX_SAMPLE_DIM]);
        for (k, a) in acc.iter_mut().enumerate() {
            *a += (self.running)(gather(state, k, &mut x), gather(control, k, &mut u), point);
        }
    }

    fn terminal(&self, state: &Batch<'_>, acc: &mut [f32]) {
        if let Some(terminal) = &self.terminal {
            let mut x = [0.0; MAX_SAMPLE_DIM];
            for (k, a) in acc.iter_mut().enumerate() {
                *a += terminal(gather(state, k, &mut x));
            }
        }
    }
}
