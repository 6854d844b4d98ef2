//! What can go wrong on the GPU side, each case saying what was tried.

use mppi::error::BackendError;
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

/// Keeps the [`GpuError`] as the source.
impl From<GpuError> for ConfigError {
    fn from(e: GpuError) -> Self {
        ConfigError::BackendFailed {
            backend: "wgpu".into(),
            source: BackendError::new(e),
        }
    }
}

/// Keeps the [`GpuError`] as the source.
impl From<GpuError> for SolveError {
    fn from(e: GpuError) -> Self {
        SolveError::BackendFailed {
            backend: "wgpu".into(),
            source: BackendError::new(e),
        }
    }
}

#[cfg(test)]
mod tests {
    use std::error::Error;

    use super::*;

    fn gpu_error<'a>(e: &'a (dyn Error + 'static)) -> Option<&'a GpuError> {
        e.source()?
            .downcast_ref::<BackendError>()?
            .get()
            .downcast_ref::<GpuError>()
    }

    #[test]
    fn conversions_keep_the_gpu_error() {
        let shader = GpuError::Shader("line 3: unknown name".into());
        let config = ConfigError::from(shader.clone());
        assert_eq!(
            config.to_string(),
            "backend wgpu: kernel does not compile: line 3: unknown name"
        );
        assert_eq!(gpu_error(&config), Some(&shader));
        let lost = GpuError::Readback("device lost".into());
        let solve = SolveError::from(lost.clone());
        assert_eq!(gpu_error(&solve), Some(&lost));
        assert_eq!(solve.clone(), solve);
    }
}
