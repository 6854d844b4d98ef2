//! When a team's next run is due. A controller in a control loop evaluates in bursts (one
//! solve's evaluations) at a steady period; a worker that has parked between two bursts wakes
//! shortly before the next one is due and spins until it starts, so the first evaluation of a
//! paced solve finds it awake instead of paying its wake-up. A burst that does not come within
//! the window leaves the worker parked until the caller wakes it.

use std::sync::atomic::{AtomicU64, Ordering::SeqCst};
use std::thread;
use std::time::{Duration, Instant};

/// How long before the expected start of a burst a parked worker wakes to spin.
const LEAD: Duration = Duration::from_micros(100);

/// How long after the expected start it spins on before it parks until woken.
const SLACK: Duration = Duration::from_micros(100);

/// Bursts further apart than this are not anticipated.
const LONGEST: Duration = Duration::from_millis(100);

/// Nanoseconds since the team's origin, shared between the caller and the workers.
fn nanos(d: Duration) -> u64 {
    u64::try_from(d.as_nanos()).unwrap_or(u64::MAX)
}

/// The caller's record of its bursts, read by the workers.
pub(crate) struct Pace {
    origin: Instant,
    /// Start of the latest burst, in ns since `origin`.
    burst: AtomicU64,
    /// Between the latest two bursts' starts, in ns; 0: no steady period known.
    period: AtomicU64,
    /// End of the latest run, in ns since `origin`.
    last_end: AtomicU64,
}

impl Default for Pace {
    fn default() -> Self {
        Self {
            origin: Instant::now(),
            burst: AtomicU64::new(0),
            period: AtomicU64::new(0),
            last_end: AtomicU64::new(0),
        }
    }
}

impl Pace {
    fn now(&self) -> u64 {
        nanos(self.origin.elapsed())
    }

    /// The caller starts a run: one that starts more than `gap` after the previous run ended
    /// starts a burst, and the time since the previous burst's start becomes the period.
    pub(crate) fn started(&self, gap: Duration) {
        let now = self.now();
        if now.saturating_sub(self.last_end.load(SeqCst)) > nanos(gap) {
            let period = now.saturating_sub(self.burst.swap(now, SeqCst));
            self.period
                .store(if period <= nanos(LONGEST) { period } else { 0 }, SeqCst);
        }
    }

    /// The caller's run has ended.
    pub(crate) fn ended(&self) {
        self.last_end.store(self.now(), SeqCst);
    }

    /// The expected start of the next burst, in ns since the origin, when the bursts come at
    /// a steady period.
    fn next_due(&self) -> Option<u64> {
        let period = self.period.load(SeqCst);
        (period > 0).then(|| self.burst.load(SeqCst) + period)
    }

    /// What a waiting worker does between two checks once it has spun its while: park until
    /// [`LEAD`] before the next burst is due, spin (yielding) from then until [`SLACK`] after
    /// it, and park until woken otherwise.
    pub(crate) fn idle(&self) {
        let now = self.now();
        match self.next_due() {
            Some(due) if now + nanos(LEAD) < due => {
                thread::park_timeout(Duration::from_nanos(due - nanos(LEAD) - now));
            }
            Some(due) if now < due + nanos(SLACK) => thread::yield_now(),
            _ => thread::park(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn steady_bursts_give_the_next_due_time() {
        let pace = Pace::default();
        pace.started(Duration::from_micros(200));
        pace.ended();
        assert_eq!(pace.next_due(), None, "one burst has no period");
        thread::sleep(Duration::from_millis(2));
        pace.started(Duration::from_micros(200));
        let (burst, period) = (pace.burst.load(SeqCst), pace.period.load(SeqCst));
        assert!(period >= nanos(Duration::from_millis(2)), "{period}");
        assert_eq!(pace.next_due(), Some(burst + period));
        // A run right after the last one ended belongs to the same burst.
        pace.ended();
        pace.started(Duration::from_secs(1));
        assert_eq!(pace.burst.load(SeqCst), burst);
    }

    #[test]
    fn long_pauses_are_not_anticipated() {
        let pace = Pace::default();
        pace.started(Duration::ZERO);
        pace.ended();
        thread::sleep(LONGEST + Duration::from_millis(5));
        pace.started(Duration::ZERO);
        assert_eq!(pace.next_due(), None);
    }
}
