//! Backends evaluate the K rollout costs of a solve; the controller does the rest.

use crate::error::{ConfigError, SolveError};
use crate::kernel::{RolloutJob, Workspace};
use crate::problem::Problem;

/// Evaluates every rollout's cost for one solve.
///
/// A backend must give each rollout the cost that [`RolloutJob::evaluate`] computes for it,
/// independently of how it splits the work, so that results never depend on thread count.
pub trait Backend: Send {
    /// A short name for reports.
    fn name(&self) -> &str;

    /// Allocates buffers for `samples` rollouts of `horizon` steps of `problem`; called when a
    /// controller is built. Fails when the backend cannot run the problem.
    fn prepare(&mut self, problem: &Problem, samples: usize, horizon: usize) -> Result<(), ConfigError>;

    /// Called after a part of `problem` changed through a [`crate::Handle`], before the next
    /// evaluation; a backend that derived something from the parts in `prepare` (a GPU kernel
    /// from their WGSL forms) refreshes it here. On error the controller undoes the change.
    fn parts_changed(&mut self, _problem: &Problem) -> Result<(), ConfigError> {
        Ok(())
    }

    /// Writes the cost of rollout `k` into `costs[k]`.
    fn evaluate(&mut self, job: &RolloutJob<'_>, costs: &mut [f32]) -> Result<(), SolveError>;

    /// Adds `sum_k weights[k] u_k`, with `u_k` the clipped controls of rollout `k` in the last
    /// evaluation (time-major), to `update`, summing over rollouts in index order. Returns
    /// false if the backend does not keep the controls; the controller then regenerates them
    /// from the noise (same numbers, more work when many weights are non-zero).
    fn accumulate_weighted(&self, _weights: &[f32], _update: &mut [f64]) -> bool {
        false
    }
}

/// One workspace per chunk of rollouts, each keeping its chunk's controls for the update.
#[derive(Debug, Clone, Default)]
pub struct Chunks {
    chunk: usize,
    workspaces: Vec<Workspace>,
}

impl Chunks {
    /// Workspaces for `samples` rollouts of `horizon` steps in chunks of `chunk` (at least 1).
    pub fn new(problem: &Problem, samples: usize, horizon: usize, chunk: usize) -> Self {
        let chunk = chunk.clamp(1, samples.max(1));
        let workspaces = (0..samples.div_ceil(chunk))
            .map(|_| Workspace::with_control_history(problem, chunk, horizon))
            .collect();
        Self { chunk, workspaces }
    }

    /// Rollouts per chunk.
    pub fn chunk(&self) -> usize {
        self.chunk
    }

    /// The workspaces, chunk `i` holding rollouts `i * chunk..`.
    pub fn workspaces_mut(&mut self) -> &mut [Workspace] {
        &mut self.workspaces
    }

    /// [`Backend::accumulate_weighted`] over the chunks, in order.
    pub fn accumulate_weighted(&self, weights: &[f32], update: &mut [f64]) {
        for (ws, w) in self.workspaces.iter().zip(weights.chunks(self.chunk)) {
            ws.accumulate_weighted(w, update);
        }
    }
}

/// The chunk every CPU backend defaults to: 64 rollouts keep a chunk's columns in L1.
pub const DEFAULT_CHUNK: usize = 64;

/// The single-threaded backend: chunks of rollouts evaluated in order.
#[derive(Debug, Clone)]
pub struct SerialBackend {
    chunk: usize,
    chunks: Chunks,
}

impl SerialBackend {
    /// A serial backend with chunks of `chunk` rollouts (at least 1).
    pub fn new(chunk: usize) -> Self {
        Self {
            chunk: chunk.max(1),
            chunks: Chunks::default(),
        }
    }
}

impl Default for SerialBackend {
    fn default() -> Self {
        Self::new(DEFAULT_CHUNK)
    }
}

impl Backend for SerialBackend {
    fn name(&self) -> &str {
        "serial"
    }

    fn prepare(&mut self, problem: &Problem, samples: usize, horizon: usize) -> Result<(), ConfigError> {
        self.chunks = Chunks::new(problem, samples, horizon, self.chunk);
        Ok(())
    }

    fn evaluate(&mut self, job: &RolloutJob<'_>, costs: &mut [f32]) -> Result<(), SolveError> {
        let chunk = self.chunks.chunk();
        for (i, (ws, out)) in self
            .chunks
            .workspaces_mut()
            .iter_mut()
            .zip(costs.chunks_mut(chunk))
            .enumerate()
        {
            job.evaluate(i * chunk, ws, out);
        }
        Ok(())
    }

    fn accumulate_weighted(&self, weights: &[f32], update: &mut [f64]) -> bool {
        self.chunks.accumulate_weighted(weights, update);
        true
    }
}

/// A boxed backend is a backend, so one can be chosen at run time (e.g. from a config file).
impl<B: Backend + ?Sized> Backend for Box<B> {
    fn name(&self) -> &str {
        (**self).name()
    }

    fn prepare(&mut self, problem: &Problem, samples: usize, horizon: usize) -> Result<(), ConfigError> {
        (**self).prepare(problem, samples, horizon)
    }

    fn parts_changed(&mut self, problem: &Problem) -> Result<(), ConfigError> {
        (**self).parts_changed(problem)
    }

    fn evaluate(&mut self, job: &RolloutJob<'_>, costs: &mut [f32]) -> Result<(), SolveError> {
        (**self).evaluate(job, costs)
    }

    fn accumulate_weighted(&self, weights: &[f32], update: &mut [f64]) -> bool {
        (**self).accumulate_weighted(weights, update)
    }
}
