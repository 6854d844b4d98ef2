//! The rollout backend of a run, chosen on the command line: the CPU (one serial backend per
//! episode, episodes in parallel) or wgpu (one device shared by every episode; needs the
//! `wgpu` cargo feature, so CPU-only builds never compile wgpu).

use mppi::{Backend, ConfigError, SerialBackend};

/// Which backend evaluates the rollouts.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, clap::ValueEnum, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum BackendKind {
    /// Serial CPU backend per episode (episodes run in parallel on `--threads`).
    #[default]
    Cpu,
    /// The wgpu compute backend (build with `--features wgpu`).
    Wgpu,
}

/// Makes the backend of each episode of a run.
#[derive(Debug, Clone, Default)]
pub enum Backends {
    /// [`SerialBackend`] per episode.
    #[default]
    Cpu,
    /// A [`mppi_wgpu::WgpuBackend`] per episode on one shared device.
    #[cfg(feature = "wgpu")]
    Wgpu(mppi_wgpu::Gpu),
}

impl Backends {
    /// Opens what `kind` needs (for wgpu, the device); fails clearly without an adapter or
    /// when this build has no wgpu backend.
    pub fn open(kind: BackendKind) -> Result<Self, ConfigError> {
        match kind {
            BackendKind::Cpu => Ok(Self::Cpu),
            #[cfg(feature = "wgpu")]
            BackendKind::Wgpu => Ok(Self::Wgpu(mppi_wgpu::Gpu::new()?)),
            #[cfg(not(feature = "wgpu"))]
            BackendKind::Wgpu => Err(ConfigError::backend_not_built("wgpu")),
        }
    }

    /// A fresh backend for one episode.
    pub fn make(&self) -> Box<dyn Backend> {
        match self {
            Self::Cpu => Box::new(SerialBackend::default()),
            #[cfg(feature = "wgpu")]
            Self::Wgpu(gpu) => Box::new(mppi_wgpu::WgpuBackend::new(gpu)),
        }
    }

    /// What runs the rollouts, for reports: `cpu` or `wgpu on <adapter>`.
    pub fn description(&self) -> String {
        match self {
            Self::Cpu => "cpu".into(),
            #[cfg(feature = "wgpu")]
            Self::Wgpu(gpu) => format!("wgpu on {}", gpu.description()),
        }
    }
}
