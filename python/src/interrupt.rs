//! The long runners (`run_benchmark`, `run_ablation`, `run_safety_filter`, `run_replay`) as
//! Ctrl-C stops them: the run goes on its own thread with the GIL released while the calling
//! thread runs Python's signal handlers every [`POLL`]; a handler's exception (Ctrl-C's
//! `KeyboardInterrupt`) asks the run to stop before its next episode ([`Hooks::stop`]), and
//! once the episodes under way have finished it is raised. The finished episodes are
//! discarded: nothing partial is returned or written.

use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::time::Duration;

use mppi_social::benchmark::Hooks;
use pyo3::exceptions::PyKeyboardInterrupt;
use pyo3::prelude::*;

/// How often the calling thread runs Python's signal handlers during a run.
const POLL: Duration = Duration::from_millis(20);

/// Runs `run` with hooks that stop it once a signal handler raises (see the module), the GIL
/// released. `what` names the runner in the `KeyboardInterrupt`'s message, which says how many
/// episodes had finished (`run_benchmark: stopped by a signal after 3 finished episodes, whose
/// results are discarded`); another exception from a handler is raised as it is.
pub fn interruptible<T: Send>(py: Python<'_>, what: &str, run: impl FnOnce(Hooks<'_>) -> T + Send) -> PyResult<T> {
    let (stop, finished) = (AtomicBool::new(false), AtomicUsize::new(0));
    let done = || {
        finished.fetch_add(1, Ordering::Relaxed);
    };
    let stopped = || stop.load(Ordering::Relaxed);
    let hooks = Hooks {
        done: &done,
        stop: &stopped,
    };
    let caller = std::thread::current();
    std::thread::scope(|s| {
        let runner = s.spawn(|| {
            let out = run(hooks);
            caller.unpark();
            out
        });
        let mut raised = None;
        while !runner.is_finished() {
            py.detach(|| std::thread::park_timeout(POLL));
            if raised.is_none()
                && let Err(e) = py.check_signals()
            {
                stop.store(true, Ordering::Relaxed);
                raised = Some(e);
            }
        }
        let out = runner.join().unwrap_or_else(|panic| std::panic::resume_unwind(panic));
        match raised {
            None => Ok(out),
            Some(e) if e.is_instance_of::<PyKeyboardInterrupt>(py) => Err(PyKeyboardInterrupt::new_err(format!(
                "{what}: stopped by a signal after {} finished episodes, whose results are discarded",
                finished.load(Ordering::Relaxed)
            ))),
            Some(e) => Err(e),
        }
    })
}
