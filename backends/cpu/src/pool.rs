//! A team of persistent worker threads that runs one indexed task at a time with a hand-off of
//! microseconds: the caller publishes a pointer to the task and bumps an epoch, each worker
//! spins briefly (yielding) on the epoch before it parks, and every thread, the caller
//! included, claims indices from one atomic counter until none are left. A worker that is slow
//! to wake (its core busy, or parked) claims nothing, and the caller takes its share: no index
//! waits for a particular thread. Between a control loop's solves a parked worker wakes just
//! before the next one is due ([`Pace`]).

use std::any::Any;
use std::panic::{AssertUnwindSafe, catch_unwind, resume_unwind};
use std::ptr;
use std::sync::atomic::{AtomicBool, AtomicPtr, AtomicU64, AtomicUsize, Ordering::SeqCst};
use std::sync::{Arc, Mutex, PoisonError};
use std::thread::{self, JoinHandle, Thread};
use std::time::{Duration, Instant};

use crate::pace::Pace;

/// How long a waiting thread spins before it parks: longer than the controller's work between
/// two evaluations (weights and update, tens of microseconds), so back-to-back solves never
/// pay a wake-up, and short enough that an idle controller leaves the cores alone.
const SPIN: Duration = Duration::from_micros(200);

/// The caller's nap while a worker finishes its last index, when spinning did not see it done.
const NAP: Duration = Duration::from_micros(50);

/// One call of [`Team::run`]: lives on the caller's stack while the workers may see it.
struct Task<'a> {
    job: &'a (dyn Fn(usize) + Sync),
    count: usize,
    next: AtomicUsize,
    caller: Thread,
    panic: Mutex<Option<Box<dyn Any + Send>>>,
}

impl Task<'_> {
    /// Claims and runs indices until none are left; a panic stops the claims and is kept for
    /// the caller.
    fn work(&self) {
        loop {
            let i = self.next.fetch_add(1, SeqCst);
            if i >= self.count {
                return;
            }
            if let Err(payload) = catch_unwind(AssertUnwindSafe(|| (self.job)(i))) {
                self.next.store(self.count, SeqCst);
                self.panic
                    .lock()
                    .unwrap_or_else(PoisonError::into_inner)
                    .get_or_insert(payload);
            }
        }
    }
}

/// What the caller and the workers share.
#[derive(Default)]
struct Shared {
    /// Bumped once per run; a worker wakes when it changes.
    epoch: AtomicU64,
    /// The current [`Task`], or null between runs.
    task: AtomicPtr<Task<'static>>,
    /// Workers that may hold a reference to the task (announced before they load it).
    active: AtomicUsize,
    shutdown: AtomicBool,
    /// Workers whose thread has started (its runtime set up).
    started: AtomicUsize,
    /// When the next run is due, for workers that wait between a control loop's solves.
    pace: Pace,
}

/// Spins until `ready`, for at most [`SPIN`], then calls `sleep` between checks. The spin
/// yields: a thread that shares its core with the one it waits for (the other core busy)
/// lets it run instead of burning the time it waits for.
fn wait_until(ready: impl Fn() -> bool, sleep: impl Fn()) {
    let start = Instant::now();
    while !ready() {
        if start.elapsed() < SPIN {
            thread::yield_now();
        } else {
            sleep();
        }
    }
}

fn worker(shared: &Shared) {
    shared.started.fetch_add(1, SeqCst);
    let mut seen = 0;
    loop {
        wait_until(
            || shared.epoch.load(SeqCst) != seen || shared.shutdown.load(SeqCst),
            || shared.pace.idle(),
        );
        if shared.shutdown.load(SeqCst) {
            return;
        }
        seen = shared.epoch.load(SeqCst);
        shared.active.fetch_add(1, SeqCst);
        let task = shared.task.load(SeqCst);
        // SAFETY: a non-null task is alive until `active` is back to zero: the caller's
        // `Published` guard nulls the pointer and then waits for `active == 0` before the task
        // leaves its stack. All four accesses are SeqCst, so either this load saw null or the
        // increment above comes before the guard's read of `active`, which then waits for us.
        let caller = (!task.is_null()).then(|| unsafe { &*task }).map(|task| {
            task.work();
            task.caller.clone()
        });
        // The task may be gone once `active` drops: only the cloned handle is used after.
        if shared.active.fetch_sub(1, SeqCst) == 1
            && let Some(caller) = caller
        {
            caller.unpark();
        }
    }
}

/// Unpublishes the task and waits until no worker can reach it, also when the caller unwinds.
struct Published<'a>(&'a Shared);

impl Drop for Published<'_> {
    fn drop(&mut self) {
        self.0.task.store(ptr::null_mut(), SeqCst);
        // A worker that saw null also counts for a moment and wakes no one: hence the naps.
        wait_until(|| self.0.active.load(SeqCst) == 0, || thread::park_timeout(NAP));
    }
}

/// Persistent worker threads; the caller of [`Team::run`] is one more member.
pub(crate) struct Team {
    shared: Arc<Shared>,
    workers: Vec<JoinHandle<()>>,
}

impl Team {
    /// A team of `workers` threads besides the caller, named `mppi-spin-<i>`.
    pub(crate) fn new(workers: usize) -> std::io::Result<Self> {
        let mut team = Self {
            shared: Arc::default(),
            workers: Vec::with_capacity(workers),
        };
        for i in 0..workers {
            let shared = Arc::clone(&team.shared);
            // On an error, dropping `team` stops and joins the threads already started.
            let handle = thread::Builder::new()
                .name(format!("mppi-spin-{i}"))
                .spawn(move || worker(&shared))?;
            team.workers.push(handle);
        }
        // Every worker running before the team is: a thread's start (its runtime allocates)
        // never falls into the first solves, however late the system schedules it.
        wait_until(|| team.shared.started.load(SeqCst) == workers, || thread::sleep(NAP));
        Ok(team)
    }

    /// Threads that run a task: the workers and the caller.
    pub(crate) fn threads(&self) -> usize {
        self.workers.len() + 1
    }

    /// Runs `job(i)` once for every `i` in `0..count`, on the caller and the workers, and
    /// returns when all have run. A panic in any of them is raised here once all are done.
    pub(crate) fn run(&mut self, count: usize, job: &(dyn Fn(usize) + Sync)) {
        let task = Task {
            job,
            count,
            next: AtomicUsize::new(0),
            caller: thread::current(),
            panic: Mutex::new(None),
        };
        if count > 1 && !self.workers.is_empty() {
            self.shared.pace.started(SPIN);
            let published = Published(&self.shared);
            // Only the lifetime changes; `Published` ends the workers' use before `task` dies.
            let erased = ptr::from_ref(&task).cast_mut().cast::<Task<'static>>();
            self.shared.task.store(erased, SeqCst);
            self.shared.epoch.fetch_add(1, SeqCst);
            for worker in &self.workers {
                worker.thread().unpark();
            }
            task.work();
            drop(published);
            self.shared.pace.ended();
        } else {
            task.work();
        }
        if let Some(payload) = task.panic.into_inner().unwrap_or_else(PoisonError::into_inner) {
            resume_unwind(payload);
        }
    }
}

impl Drop for Team {
    fn drop(&mut self) {
        self.shared.shutdown.store(true, SeqCst);
        for worker in self.workers.drain(..) {
            worker.thread().unpark();
            // A worker catches its tasks' panics, so it ends normally.
            let _ = worker.join();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn on_a_worker() -> bool {
        thread::current().name().is_some_and(|n| n.starts_with("mppi-spin-"))
    }

    #[test]
    fn every_index_runs_once_for_any_team() {
        for workers in 0..4 {
            let mut team = Team::new(workers).unwrap();
            for count in [0, 1, 2, 7, 64] {
                let hits: Vec<AtomicUsize> = (0..count).map(|_| AtomicUsize::new(0)).collect();
                team.run(count, &|i| {
                    hits[i].fetch_add(1, SeqCst);
                });
                assert!(hits.iter().all(|h| h.load(SeqCst) == 1), "{workers} workers, {count}");
            }
        }
    }

    #[test]
    fn a_panic_in_a_worker_reaches_the_caller_and_the_team_goes_on() {
        let mut team = Team::new(1).unwrap();
        let worker_ran = AtomicBool::new(false);
        // The caller holds its first index until a worker has taken the other one.
        let job = |_| {
            if on_a_worker() {
                worker_ran.store(true, SeqCst);
                panic!("cost blew up");
            }
            let start = Instant::now();
            while !worker_ran.load(SeqCst) && start.elapsed() < Duration::from_secs(10) {
                thread::yield_now();
            }
        };
        let caught = catch_unwind(AssertUnwindSafe(|| team.run(2, &job))).unwrap_err();
        assert!(worker_ran.load(SeqCst), "the worker took an index");
        assert_eq!(caught.downcast_ref::<&str>(), Some(&"cost blew up"));
        let ran = AtomicUsize::new(0);
        team.run(5, &|_| {
            ran.fetch_add(1, SeqCst);
        });
        assert_eq!(ran.load(SeqCst), 5);
    }

    #[test]
    fn a_panic_on_the_caller_waits_for_the_workers() {
        let mut team = Team::new(2).unwrap();
        let finished = AtomicUsize::new(0);
        let job = |_| {
            if !on_a_worker() {
                panic!("caller's index");
            }
            thread::sleep(Duration::from_millis(20));
            finished.fetch_add(1, SeqCst);
        };
        let started = AtomicUsize::new(0);
        let caught = catch_unwind(AssertUnwindSafe(|| {
            team.run(64, &|i| {
                started.fetch_add(1, SeqCst);
                job(i)
            })
        }));
        assert!(caught.is_err());
        // Every index a worker started had finished when the caller returned.
        assert_eq!(finished.load(SeqCst), started.load(SeqCst) - 1);
    }

    #[test]
    fn drop_joins_the_workers() {
        let team = Team::new(3).unwrap();
        let shared = Arc::downgrade(&team.shared);
        assert_eq!(shared.strong_count(), 4);
        drop(team);
        assert_eq!(shared.strong_count(), 0, "a worker still runs");
    }
}
