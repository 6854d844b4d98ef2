//! ETH/UCY real pedestrian recordings: a loader for the `frame id x y` text format, the
//! standard predictor evaluation (8 observed, 12 predicted frames; ADE, FDE) and a replay
//! navigation benchmark among the recorded pedestrians, as recorded or reactive.
//!
//! - [`data`]: [`load`] / [`parse`] a file into a [`Dataset`] of timestamped tracks, with a
//!   typed [`LoadError`] naming file and line for malformed input.
//! - [`bounds`]: the recorded pedestrians' largest speed, acceleration and velocity-estimate
//!   error (what social-nav's passive-safety stage must cover).
//! - [`eval`]: the standard windows ([`eval::windows`]) and [`eval::evaluate`] of any
//!   [`mppi_predictors::Predictor`] on them.
//! - Replay: [`observation`] (what the planner may see at time `t`: annotations at or before
//!   `t` only), [`ground_truth`] (interpolated positions for collision checks),
//!   [`scenarios`] (start, goal and start times from the data), [`methods`] (social-nav's
//!   configs retargeted), [`reactive`] (the recorded pedestrians made reactive), [`replay`]
//!   (one episode), [`metrics`], [`benchmark`] (many episodes and summaries), [`report`]
//!   (the markdown table) and [`split`] (the fixed protocol's tuning and report halves of
//!   each timeline); [`setup`] checks a replay run's options and runs it, whole or a part of
//!   its windows, and [`shard`] splits the windows across machines and merges the parts.
//! - [`options`]: the runners' options, the command line's and Python's.
//!
//! ```
//! use mppi_ethucy::{eval, parse};
//! let text = "0\t1\t0.0\t0.0\n0\t2\t0.0\t1.0\n10\t1\t0.4\t0.0\n10\t2\t0.4\t1.0\n";
//! let data = parse(text, "inline", 0.4).unwrap();
//! assert_eq!((data.rows, data.pedestrians.len(), data.frames.len()), (4, 2, 2));
//! assert_eq!(data.pedestrians[0].times, [0.0, 0.4]);
//! let protocol = eval::Protocol { observed: 1, predicted: 1 };
//! let windows = eval::windows(&data, &protocol);
//! let score = eval::evaluate(&data, &windows, &protocol, &mppi_predictors::ConstantVelocity::default()).unwrap();
//! assert_eq!((score.windows, score.pairs), (1, 2));
//! ```

pub mod benchmark;
pub mod bounds;
pub mod calibration;
pub mod data;
pub mod eval;
pub mod ground_truth;
pub mod methods;
pub mod metrics;
pub mod observation;
pub mod options;
pub mod reactive;
pub mod replay;
pub mod report;
pub mod scenarios;
pub mod setup;
pub mod shard;
pub mod split;

pub use data::{Dataset, LoadError, Pedestrian, load, parse};
