//! The runners' parallel sweep: every job of a grid on a pool of threads, the results in the
//! grid's order whatever the scheduling.

use mppi::ConfigError;
use rayon::prelude::*;

/// Runs `run` on every job of `jobs` on `threads` threads (0: one per core) and returns the
/// results in the order of `jobs`, or an error of a job (any one, when several fail). A pool that cannot
/// be built is a [`ConfigError`] on `threads`.
pub fn run_parallel<J, R, E>(jobs: &[J], threads: usize, run: impl Fn(&J) -> Result<R, E> + Sync) -> Result<Vec<R>, E>
where
    J: Sync,
    R: Send,
    E: From<ConfigError> + Send,
{
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| ConfigError::invalid("threads", threads, e.to_string()))?;
    pool.install(|| jobs.par_iter().map(&run).collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn results_keep_the_jobs_order() {
        let jobs: Vec<u32> = (0..100).collect();
        let out: Result<Vec<u32>, ConfigError> = run_parallel(&jobs, 3, |&j| Ok(2 * j));
        assert_eq!(out.unwrap(), jobs.iter().map(|j| 2 * j).collect::<Vec<_>>());
    }

    #[test]
    fn an_error_stops_the_sweep() {
        let jobs = [1, 2, 3];
        let out: Result<Vec<i32>, ConfigError> = run_parallel(&jobs, 2, |&j| {
            if j == 2 {
                Err(ConfigError::invalid("job", j, "bad"))
            } else {
                Ok(j)
            }
        });
        assert!(out.unwrap_err().to_string().contains("job"));
    }
}
