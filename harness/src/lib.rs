//! What the project's binaries share (no binary, no plotting, no application crate).
//!
//! - [`exit`]: the error-to-exit convention every binary of the examples follows
//!   (docs/contributing.md, "Exit codes");
//! - [`sweep`]: the runners' parallel sweep (a job grid on a rayon pool, the results in the
//!   grid's order); [`progress`]: its progress bar;
//! - [`output`]: the one file writer of the runners and their percentage formats;
//! - [`lists`]: the check that a list option holds no item twice; [`text`]: options that
//!   serde reads and writes as their command-line text;
//! - [`testing`]: what the runners' tests share (a run whole, sharded and merged; a merge
//!   refusing non-finite values).

pub mod exit;
pub mod lists;
pub mod output;
pub mod progress;
pub mod sweep;
pub mod testing;
pub mod text;
