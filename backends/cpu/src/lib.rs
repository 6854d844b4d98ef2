//! The multi-threaded CPU backends of the MPPI framework.
//!
//! Rollouts are split into chunks small enough to stay in cache; each chunk is one task that
//! integrates its rollouts and applies every cost while the chunk is hot. Each chunk owns its
//! scratch buffers, allocated when the controller is built, so a solve allocates nothing. Costs
//! are computed per rollout independently of the chunking, so the result is bit-identical to
//! [`mppi::SerialBackend`] for any chunk size and thread count.
//!
//! Two ways to spread the chunks:
//!
//! - [`SpinBackend`]: the calling thread and persistent workers that spin briefly, then park.
//!   One hand-off per evaluation, of a few microseconds, for solves of a fraction of a
//!   millisecond (the paper's K = 512, T = 40) where rayon's hand-off costs about as much as
//!   the second core gives back. The choice for one controller.
//! - [`RayonBackend`]: a rayon pool, whose hand-off costs tens of microseconds; the choice
//!   when the controllers themselves run on rayon (episodes in parallel), or for large K.
//!
//! ```
//! use mppi::{Controller, FnCost, FnDynamics, MppiConfig, Problem, SolveContext};
//! use mppi_cpu::RayonBackend;
//! let model = FnDynamics::new("integrator", 1, 1, |x: &mut [f32], u: &[f32], dt| x[0] += u[0] * dt).unwrap();
//! let problem = Problem::new(model).with_cost(FnCost::new("to one", |x: &[f32], _, _| (x[0] - 1.0).powi(2)));
//! let backend = RayonBackend::new(2, 64).unwrap();
//! let mut ctrl = Controller::new(MppiConfig::for_bounds(&[-1.0], &[1.0]), problem, backend).unwrap();
//! let report = ctrl.solve(&SolveContext::new(0.0, &[0.0])).unwrap();
//! assert!(report.command()[0] > 0.0);
//! ```

use mppi::kernel::Chunks;
use mppi::{Backend, ConfigError, Controller, MppiConfig, Problem, RolloutJob, SolveError};
use rayon::prelude::*;

mod pace;
mod pool;
mod spin;

pub use spin::SpinBackend;

/// The short start: a controller for `problem` with the library default config for controls
/// in `[control_min, control_max]` ([`MppiConfig::for_bounds`]) on a [`RayonBackend`] with one
/// thread per core. Drive it with [`Controller::command`]; build a [`Controller`] yourself
/// for another config or backend.
///
/// ```
/// use mppi::{FnCost, FnDynamics, Problem};
/// let model = FnDynamics::new("integrator", 1, 1, |x: &mut [f32], u: &[f32], dt| x[0] += u[0] * dt).unwrap();
/// let problem = Problem::new(model).with_cost(FnCost::new("to one", |x: &[f32], _, _| (x[0] - 1.0).powi(2)));
/// let mut ctrl = mppi_cpu::controller(problem, &[-1.0], &[1.0]).unwrap();
/// assert!(ctrl.command(&[0.0]).unwrap()[0] > 0.0);
/// ```
pub fn controller(
    problem: Problem,
    control_min: &[f32],
    control_max: &[f32],
) -> Result<Controller<RayonBackend>, ConfigError> {
    let backend = RayonBackend::new(0, mppi::kernel::DEFAULT_CHUNK)?;
    Controller::new(MppiConfig::for_bounds(control_min, control_max), problem, backend)
}

/// Both CPU backends' arguments: at least one rollout per chunk, at most
/// [`RayonBackend::MAX_THREADS`] threads.
fn check_threads_and_chunk(threads: usize, chunk: usize) -> Result<(), ConfigError> {
    mppi::error::ensure(chunk > 0, "backend.chunk", chunk, "must be at least 1")?;
    mppi::error::ensure(
        threads <= RayonBackend::MAX_THREADS,
        "backend.threads",
        threads,
        "must be at most 1024",
    )
}

/// Evaluates chunks of rollouts in parallel on its own rayon thread pool.
pub struct RayonBackend {
    pool: rayon::ThreadPool,
    chunk: usize,
    chunks: Chunks,
}

impl RayonBackend {
    /// Most worker threads: more is a config error, not an attempt to spawn them all.
    pub const MAX_THREADS: usize = 1024;

    /// A backend with `threads` workers (0: one per core, at most [`Self::MAX_THREADS`]) and
    /// chunks of `chunk` rollouts.
    pub fn new(threads: usize, chunk: usize) -> Result<Self, ConfigError> {
        check_threads_and_chunk(threads, chunk)?;
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .thread_name(|i| format!("mppi-cpu-{i}"))
            .build()
            .map_err(|e| ConfigError::invalid("backend.threads", threads, e.to_string()))?;
        // Every thread running before the backend is: a thread's start (its runtime
        // allocates) never falls into the first solves, however late the system schedules it.
        pool.broadcast(|_| ());
        Ok(Self {
            pool,
            chunk,
            chunks: Chunks::default(),
        })
    }

    /// Number of worker threads.
    pub fn threads(&self) -> usize {
        self.pool.current_num_threads()
    }

    /// Rollouts per chunk.
    pub fn chunk(&self) -> usize {
        self.chunk
    }
}

impl Backend for RayonBackend {
    fn name(&self) -> &str {
        "rayon"
    }

    fn prepare(&mut self, problem: &Problem, samples: usize, horizon: usize) -> Result<(), ConfigError> {
        self.chunks = Chunks::new(problem, samples, horizon, self.chunk);
        Ok(())
    }

    fn evaluate(&mut self, job: &RolloutJob<'_>, costs: &mut [f32]) -> Result<(), SolveError> {
        let chunk = self.chunks.chunk();
        let workspaces = self.chunks.workspaces_mut();
        self.pool.install(|| {
            workspaces
                .par_iter_mut()
                .zip(costs.par_chunks_mut(chunk))
                .enumerate()
                .for_each(|(i, (ws, out))| {
                    job.evaluate(i * chunk, ws, out);
                });
        });
        Ok(())
    }

    fn accumulate_weighted(&self, weights: &[f32], update: &mut [f64]) -> bool {
        // Sequential and in rollout order: the sum must not depend on the thread count.
        self.chunks.accumulate_weighted(weights, update);
        true
    }
}
