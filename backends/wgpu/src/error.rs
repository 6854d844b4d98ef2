//! What can go wrong on the GPU side, each case saying what was tried.

use mppi::{ConfigError, SolveError};

/// A GPU failure: no adapter, no device, a kernel that does not compile, a failed read-back.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum GpuError {
    /// No adapter on any backend tried.
    #[error(
        "no wgpu adapter found (tried {tried}); without a GPU, Mesa's software Vulkan works: \
         apt-get install mesa-vulkan-drivers"
    )]
    NoAdapter {
        /// Each backend tried and why it gave no adapter.
        tried: String,
    },
    /// The adapter refused to open a device.
    #[error("adapter {adapter} refused a device: {message}")]
    Device {
        /// The adapter's name.
        adapter: String,
        /// wgpu's reason.
        message: String,
    },
    /// An assembled kernel failed validation or compilation.
    #[error("kernel does not compile: {0}")]
    Shader(String),
    /// Running the kernel or reading its results back failed.
    #[error("reading results back failed: {0}")]
    Readback(String),
}

impl From<GpuError> for ConfigError {
    fn from(e: GpuError) -> Self {
        ConfigError::Backend {
            backend: "wgpu".into(),
            message: e.to_string(),
        }
    }
}

impl From<GpuError> for SolveError {
    fn from(e: GpuError) -> Self {
        SolveError::Backend {
            backend: "wgpu".into(),
            message: e.to_string(),
        }
    }
}
