//! CPU time of the spin backend's workers, for the paced benchmarks: Linux's per-thread
//! scheduler statistics (`/proc/self/task/*/schedstat`, nanoseconds on the CPU) of the threads
//! named `mppi-spin-*`.

use std::path::{Path, PathBuf};
use std::time::Duration;

/// Nanoseconds that this process's `mppi-spin-*` threads have run so far, or `None` where the
/// statistics cannot be read (not Linux, or no such thread).
pub fn spin_workers_ns() -> Option<u64> {
    let mut total = None;
    for entry in std::fs::read_dir("/proc/self/task").ok()? {
        let dir = entry.ok()?.path();
        let name = std::fs::read_to_string(dir.join("comm")).unwrap_or_default();
        if name.starts_with("mppi-spin-") {
            let stat = std::fs::read_to_string(dir.join("schedstat")).ok()?;
            let ran: u64 = stat.split_whitespace().next()?.parse().ok()?;
            *total.get_or_insert(0) += ran;
        }
    }
    total
}

/// Solves timed over a paced run and what the workers ran meanwhile.
#[derive(Debug, Default, Clone, Copy)]
pub struct PacedTally {
    /// Periods (solves) counted.
    pub periods: u64,
    /// Wall time of the solves, summed.
    pub solves: Duration,
    /// The workers' CPU time over the same periods (sleeps included), in ns.
    pub worker_ns: u64,
}

impl PacedTally {
    /// Writes the means per period as `worker_cpu.json` into `dir` (created): `periods`,
    /// `solve_ns` and `worker_cpu_ns`.
    pub fn write(&self, dir: &Path) -> std::io::Result<()> {
        let periods = self.periods.max(1) as f64;
        let json = serde_json::json!({
            "periods": self.periods,
            "solve_ns": self.solves.as_nanos() as f64 / periods,
            "worker_cpu_ns": self.worker_ns as f64 / periods,
        });
        std::fs::create_dir_all(dir)?;
        std::fs::write(dir.join("worker_cpu.json"), json.to_string())
    }
}

/// Where criterion keeps the estimates of benchmark `group/id`: `$CRITERION_HOME`, else
/// `$CARGO_TARGET_DIR/criterion`, else the workspace's `target/criterion`.
pub fn criterion_dir(group: &str, id: &str) -> PathBuf {
    let home = std::env::var_os("CRITERION_HOME")
        .map(PathBuf::from)
        .unwrap_or_else(|| {
            let target = std::env::var_os("CARGO_TARGET_DIR")
                .map(PathBuf::from)
                .unwrap_or_else(|| Path::new(env!("CARGO_MANIFEST_DIR")).join("../target"));
            target.join("criterion")
        });
    home.join(group).join(id)
}
