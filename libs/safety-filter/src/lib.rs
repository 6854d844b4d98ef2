//! A CBF-QP safety filter on top of MPPI, solved with clarabel, and the paper's
//! social-navigation benchmark with the filter applied at every planning step.
//!
//! - [`filter`]: [`SafetyFilter`] and its [`SafetyFilterConfig`]: for a unicycle at
//!   `(x, y, psi)` with command `(v, omega)` among pedestrians with predicted velocities, the
//!   command closest to it that keeps a look-ahead point outside a safety radius of every
//!   pedestrian (discrete-time control barrier functions, slack when infeasible, a fallback
//!   when the solver fails). It knows nothing about MPPI's costs, so it works with any cost set.
//! - [`benchmark`]: the filter as social-nav's episode hook ([`benchmark::EpisodeFilter`]), the runner
//!   over (method, filtered or not, level, seed), summaries and output files.
//! - [`shard`]: a run's seeds split across machines, and the merge of the parts.
//! - [`options`]: the benchmark's options (the command line's and Python's), and the filter
//!   config they name.
//!
//! ```
//! use mppi_safety_filter::{Pedestrian, SafetyFilterConfig};
//! let mut filter = SafetyFilterConfig::paper().build().unwrap();
//! let crossing = Pedestrian { position: [3.0, 1.0], velocity: [0.0, -1.0] };
//! let out = filter.filter([0.0, 0.0, 0.0], [2.0, 0.0], &[crossing]);
//! assert!(out.changed && !out.slack_active);
//! println!("{:?} instead of [2, 0], QP {:?}", out.command, out.solve_time);
//! ```

pub mod benchmark;
pub mod filter;
pub mod options;
pub mod shard;

pub use filter::{
    Fallback, FilterCounters, FilterOutput, Pedestrian, SLACK_TOLERANCE, SafetyFilter, SafetyFilterConfig,
    SafetyFilterError,
};
