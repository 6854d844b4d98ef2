//! The rollout kernel and the backend contract: what every CPU backend shares, and what a
//! backend implements.
//!
//! - [`Backend`] evaluates a solve's K rollout costs; [`SerialBackend`] on the calling thread.
//! - [`RolloutJob`] samples, integrates and costs one chunk of rollouts in a [`Workspace`];
//!   [`Chunks`] splits K into chunks of [`DEFAULT_CHUNK`].

mod backend;
mod rollout;

pub use backend::{Backend, Chunks, DEFAULT_CHUNK, SerialBackend};
pub use rollout::{RolloutJob, Sampling, Workspace};
