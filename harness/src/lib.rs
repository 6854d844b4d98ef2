//! What the project's binaries share (no binary, no plotting, no application crate).
//!
//! Today one piece: [`exit`], the error-to-exit convention every binary of the examples
//! follows (docs/contributing.md, "Exit codes").

pub mod exit;
pub mod lists;
pub mod output;
pub mod progress;
pub mod sweep;
pub mod testing;
