//! Backends evaluate the K rollout costs of a solve; the controller does the rest.

use crate::problem::Problem;
use crate::rollout::{RolloutJob, Workspace};

/// Evaluates every rollout's cost for one solve.
///
/// A backend must give each rollout the cost that [`RolloutJob::evaluate`] computes for it,
/// independently of how it splits the work, so that results never depend on thread count.
pub trait Backend: Send {
    /// A short name for reports.
    fn name(&self) -> &str;

    /// Allocates buffers for `samples` rollouts of `problem`; called when a controller is built.
    fn prepare(&mut self, problem: &Problem, samples: usize);

    /// Writes the cost of rollout `k` into `costs[k]`.
    fn evaluate(&mut self, job: &RolloutJob<'_>, costs: &mut [f32]);
}

/// The single-threaded backend: chunks of rollouts evaluated in order.
#[derive(Debug, Clone)]
pub struct SerialBackend {
    chunk: usize,
    workspace: Option<Workspace>,
}

impl SerialBackend {
    /// Default chunk: 64 rollouts keep a chunk's columns in L1.
    pub const DEFAULT_CHUNK: usize = 64;

    /// A serial backend with chunks of `chunk` rollouts (at least 1).
    pub fn new(chunk: usize) -> Self {
        Self {
            chunk: chunk.max(1),
            workspace: None,
        }
    }
}

impl Default for SerialBackend {
    fn default() -> Self {
        Self::new(Self::DEFAULT_CHUNK)
    }
}

impl Backend for SerialBackend {
    fn name(&self) -> &str {
        "serial"
    }

    fn prepare(&mut self, problem: &Problem, samples: usize) {
        self.workspace = Some(Workspace::new(problem, self.chunk.min(samples)));
    }

    fn evaluate(&mut self, job: &RolloutJob<'_>, costs: &mut [f32]) {
        let ws = self
            .workspace
            .as_mut()
            .expect("SerialBackend::prepare is called by Controller::new");
        let chunk = ws.capacity();
        for (i, out) in costs.chunks_mut(chunk).enumerate() {
            job.evaluate(i * chunk, ws, out);
        }
    }
}

/// A boxed backend is a backend, so one can be chosen at run time (e.g. from a config file).
impl<B: Backend + ?Sized> Backend for Box<B> {
    fn name(&self) -> &str {
        (**self).name()
    }

    fn prepare(&mut self, problem: &Problem, samples: usize) {
        (**self).prepare(problem, samples);
    }

    fn evaluate(&mut self, job: &RolloutJob<'_>, costs: &mut [f32]) {
        (**self).evaluate(job, costs);
    }
}
