//! Memory ceilings: a config whose buffers would not fit is a typed error before anything is
//! allocated, instead of an aborted process.

use std::path::Path;

use crate::config::MppiConfig;
use crate::error::ConfigError;
use crate::files::MAX_SYSTEM_FILE_BYTES;
use crate::problem::Problem;

/// The ceiling where the machine's memory is unknown, and the most the default allows: 8 GiB.
pub const DEFAULT_CEILING: u64 = 8 << 30;

/// The default ceiling: min(8 GiB, half the machine's memory), read from `/proc/meminfo` on
/// Linux; 8 GiB where that cannot be read.
pub fn default_ceiling() -> u64 {
    machine_memory().map_or(DEFAULT_CEILING, |total| DEFAULT_CEILING.min(total / 2))
}

/// `MemTotal` of `/proc/meminfo` in bytes.
fn machine_memory() -> Option<u64> {
    let info = crate::files::read_text(Path::new("/proc/meminfo"), MAX_SYSTEM_FILE_BYTES).ok()?;
    let line = info.lines().find(|l| l.starts_with("MemTotal:"))?;
    let kib: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    kib.checked_mul(1024)
}

/// Whether `bytes` can be allocated at once: reserved and released untouched, so nothing of
/// it is ever backed by memory.
pub(crate) fn can_reserve(bytes: u64) -> bool {
    let mut trial: Vec<u8> = Vec::new();
    usize::try_from(bytes).is_ok_and(|n| trial.try_reserve_exact(n).is_ok())
}

/// Bytes a controller of `samples` rollouts and `horizon` steps allocates for a model with
/// `state_dim` states, `control_dim` controls and `terms` cost terms, with a CPU backend
/// (which keeps every rollout's controls for the update); `None` when it overflows `u64`.
pub fn solve_bytes(samples: usize, horizon: usize, state_dim: usize, control_dim: usize, terms: usize) -> Option<u64> {
    let [k, t, nx, nu, terms] = [samples, horizon, state_dim, control_dim, terms].map(|v| v as u64);
    const F32: u64 = 4;
    // Per rollout: cost and weight, and a chunk's columns (state, control, noise state, terms,
    // control cost, finiteness flag), and the CEM's elite order (a usize).
    let per_rollout = F32
        .checked_mul(nx.checked_add(nu.checked_mul(2)?)?.checked_add(terms)?.checked_add(4)?)?
        .checked_add(8)?;
    // The controls of every rollout and step.
    let history = k.checked_mul(t)?.checked_mul(nu)?.checked_mul(F32)?;
    // Per step: the f64 update, nominal, previous nominal, sample, gradient, report's
    // sequence, and two trajectories.
    let per_step = nu.checked_mul(8 + 5 * F32)?.checked_add(nx.checked_mul(2 * F32)?)?;
    k.checked_mul(per_rollout)?
        .checked_add(history)?
        .checked_add(t.checked_mul(per_step)?)
}

/// Fails with [`ConfigError::TooLarge`] when a controller for `config` over `problem` would
/// allocate more than `config.memory_limit_bytes` (default [`default_ceiling`]), and with
/// [`ConfigError::AllocationFailed`] when the machine cannot give that much memory at all (a
/// limit raised above it): the whole amount is reserved once and released untouched, so a
/// failing allocation is this error instead of an abort while the buffers are made.
pub(crate) fn check(config: &MppiConfig, problem: &Problem) -> Result<(), ConfigError> {
    let d = problem.dynamics();
    let (k, t) = (config.samples, config.horizon);
    let bytes = solve_bytes(k, t, d.state_dim(), d.control_dim(), problem.costs().len()).unwrap_or(u64::MAX);
    let limit = config.memory_limit_bytes.unwrap_or_else(default_ceiling);
    let what = || format!("samples = {k}, horizon = {t}");
    if bytes > limit {
        return Err(ConfigError::TooLarge {
            what: what(),
            bytes,
            limit,
        });
    }
    if !can_reserve(bytes) {
        return Err(ConfigError::AllocationFailed { what: what(), bytes });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn what_no_address_space_holds_cannot_be_reserved() {
        assert!(can_reserve(1 << 20));
        // Past isize::MAX, and past the 2^47 bytes of a 64-bit process's address space.
        assert!(!can_reserve(u64::MAX));
        assert!(!can_reserve(1 << 50));
    }

    #[test]
    fn the_paper_solve_is_small_and_overflow_is_none() {
        let paper = solve_bytes(512, 40, 3, 2, 4).unwrap();
        assert!(paper < 1 << 20, "{paper}");
        assert_eq!(solve_bytes(usize::MAX, 2, 3, 2, 4), None);
        assert!(default_ceiling() <= DEFAULT_CEILING && default_ceiling() > 0);
    }
}
