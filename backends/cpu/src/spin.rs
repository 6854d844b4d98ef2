//! [`SpinBackend`]: chunks of rollouts on persistent threads with a hand-off of microseconds.

use std::sync::{Mutex, MutexGuard, PoisonError};

use mppi::{Backend, ConfigError, Problem, RolloutJob, SolveError, Workspace};

use crate::pool::Team;

/// One chunk's workspace and costs; the lock is never contended (a chunk is claimed once per
/// evaluation), it only lets whichever thread claims the chunk write to it.
#[derive(Debug)]
struct Slot {
    workspace: Workspace,
    costs: Vec<f32>,
}

fn lock(slot: &Mutex<Slot>) -> MutexGuard<'_, Slot> {
    // A panicking cost leaves a slot half written; the next evaluation overwrites it.
    slot.lock().unwrap_or_else(PoisonError::into_inner)
}

/// Evaluates chunks of rollouts on the calling thread and `threads - 1` persistent workers,
/// for solves of a few hundred microseconds where a thread pool's hand-off costs more than the
/// second core gives back.
///
/// Each evaluation publishes the job once; every thread, the caller included, takes chunks
/// from one atomic counter until none are left, so a worker whose core is busy simply takes
/// fewer (none, if it does not wake in time) and the caller does the rest. Idle workers spin
/// for 200 us, longer than a controller's work between two evaluations, then park: an idle
/// controller costs nothing, and the first solve after a pause pays one wake-up. In a control
/// loop (solves at a steady period up to 100 ms) a parked worker wakes 100 us before the next
/// solve's evaluation is due and spins until it starts (at most 100 us past), so a paced solve
/// finds it awake at the cost of that spin per period. Costs are
/// computed per rollout and the weighted update is summed over the chunks in rollout order, so
/// the result is bit-identical to [`mppi::SerialBackend`] for any thread count and chunk size.
/// Dropping the backend stops and joins its threads. A panic in a cost or model, on whichever
/// thread, is raised on the caller once every chunk has finished.
///
/// ```
/// use mppi::{Controller, FnCost, FnDynamics, MppiConfig, Problem, SolveContext};
/// use mppi_cpu::SpinBackend;
/// let model = FnDynamics::new("integrator", 1, 1, |x: &mut [f32], u: &[f32], dt| x[0] += u[0] * dt).unwrap();
/// let problem = Problem::new(model).with_cost(FnCost::new("to one", |x: &[f32], _, _| (x[0] - 1.0).powi(2)));
/// let backend = SpinBackend::new(2, 64).unwrap();
/// assert_eq!(backend.threads(), 2);
/// let mut ctrl = Controller::new(MppiConfig::for_bounds(&[-1.0], &[1.0]), problem, backend).unwrap();
/// let report = ctrl.solve(&SolveContext::new(0.0, &[0.0])).unwrap();
/// assert!(report.command()[0] > 0.0);
/// ```
pub struct SpinBackend {
    team: Team,
    chunk: usize,
    /// Rollouts per slot: `chunk`, or K when that is smaller.
    per_slot: usize,
    slots: Vec<Mutex<Slot>>,
}

impl SpinBackend {
    /// Most threads, as for [`crate::RayonBackend`]: more is a config error, not an attempt
    /// to spawn them all.
    pub const MAX_THREADS: usize = crate::RayonBackend::MAX_THREADS;

    /// A backend on `threads` threads, the caller included (0: one per core, at most
    /// [`Self::MAX_THREADS`]; 1: the caller alone), with chunks of `chunk` rollouts.
    ///
    /// ```
    /// let err = mppi_cpu::SpinBackend::new(2000, 64).err().unwrap();
    /// assert!(err.to_string().contains("backend.threads"));
    /// ```
    pub fn new(threads: usize, chunk: usize) -> Result<Self, ConfigError> {
        crate::check_threads_and_chunk(threads, chunk)?;
        let threads = match threads {
            0 => std::thread::available_parallelism().map_or(1, |n| n.get().min(Self::MAX_THREADS)),
            n => n,
        };
        let team =
            Team::new(threads - 1).map_err(|e| ConfigError::invalid("backend.threads", threads, e.to_string()))?;
        Ok(Self {
            team,
            chunk,
            per_slot: chunk,
            slots: Vec::new(),
        })
    }

    /// Threads that evaluate rollouts, the caller included.
    pub fn threads(&self) -> usize {
        self.team.threads()
    }

    /// Rollouts per chunk.
    pub fn chunk(&self) -> usize {
        self.chunk
    }
}

impl Backend for SpinBackend {
    fn name(&self) -> &str {
        "spin"
    }

    fn prepare(&mut self, problem: &Problem, samples: usize, horizon: usize) -> Result<(), ConfigError> {
        let chunk = self.chunk.clamp(1, samples.max(1));
        self.per_slot = chunk;
        self.slots = (0..samples.div_ceil(chunk))
            .map(|i| {
                Mutex::new(Slot {
                    workspace: Workspace::with_control_history(problem, chunk, horizon),
                    costs: vec![0.0; chunk.min(samples - i * chunk)],
                })
            })
            .collect();
        Ok(())
    }

    fn evaluate(&mut self, job: &RolloutJob<'_>, costs: &mut [f32]) -> Result<(), SolveError> {
        let (slots, chunk) = (&self.slots, self.per_slot);
        self.team.run(slots.len(), &|i| {
            let slot = &mut *lock(&slots[i]);
            job.evaluate(i * chunk, &mut slot.workspace, &mut slot.costs);
        });
        for (slot, out) in self.slots.iter_mut().zip(costs.chunks_mut(chunk)) {
            let slot = slot.get_mut().unwrap_or_else(PoisonError::into_inner);
            out.copy_from_slice(&slot.costs);
        }
        Ok(())
    }

    fn accumulate_weighted(&self, weights: &[f32], update: &mut [f64]) -> bool {
        // Sequential and in rollout order: the sum must not depend on the thread count.
        for (slot, w) in self.slots.iter().zip(weights.chunks(self.per_slot)) {
            lock(slot).workspace.accumulate_weighted(w, update);
        }
        true
    }
}

#[cfg(test)]
mod tests {
    use std::panic::{AssertUnwindSafe, catch_unwind};
    use std::sync::atomic::{AtomicBool, Ordering::SeqCst};
    use std::time::{Duration, Instant};

    use mppi::{Controller, FnCost, FnDynamics, MppiConfig, SolveContext};

    use super::*;

    static WORKER_COSTED: AtomicBool = AtomicBool::new(false);

    /// An integrator whose cost panics on a worker; on the caller it waits for that first, so
    /// the worker surely takes a chunk.
    fn panicking_on_a_worker() -> Problem {
        let model = FnDynamics::new("integrator", 1, 1, |x: &mut [f32], u: &[f32], dt| x[0] += u[0] * dt).unwrap();
        Problem::new(model).with_cost(FnCost::new("bomb", |x: &[f32], _, _| {
            if std::thread::current()
                .name()
                .is_some_and(|n| n.starts_with("mppi-spin-"))
            {
                WORKER_COSTED.store(true, SeqCst);
                panic!("cost blew up on a worker");
            }
            let start = Instant::now();
            while !WORKER_COSTED.load(SeqCst) && start.elapsed() < Duration::from_secs(10) {
                std::thread::yield_now();
            }
            x[0] * x[0]
        }))
    }

    #[test]
    fn a_panic_in_a_workers_cost_reaches_the_caller() {
        let config = MppiConfig {
            samples: 64,
            horizon: 4,
            ..MppiConfig::for_bounds(&[-1.0], &[1.0])
        };
        let backend = SpinBackend::new(2, 8).unwrap();
        let mut ctrl = Controller::new(config, panicking_on_a_worker(), backend).unwrap();
        let caught = catch_unwind(AssertUnwindSafe(|| ctrl.solve(&SolveContext::new(0.0, &[0.0])).is_ok()));
        assert!(WORKER_COSTED.load(SeqCst), "a worker took a chunk");
        let message = caught.unwrap_err().downcast::<&str>().map(|m| *m);
        assert_eq!(message.ok(), Some("cost blew up on a worker"));
    }

    #[test]
    fn thread_counts_and_chunks_are_checked() {
        assert_eq!(SpinBackend::new(1, 64).unwrap().threads(), 1);
        assert!(SpinBackend::new(0, 64).unwrap().threads() >= 1);
        let too_many = SpinBackend::new(SpinBackend::MAX_THREADS + 1, 64).err().unwrap();
        assert_eq!(too_many.field(), Some("backend.threads"));
        assert_eq!(SpinBackend::new(2, 0).err().unwrap().field(), Some("backend.chunk"));
    }
}
