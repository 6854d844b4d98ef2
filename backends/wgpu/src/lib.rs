//! A GPU backend for the MPPI framework through wgpu compute shaders (Vulkan, Metal, DX12 or
//! OpenGL ES; Mesa's software Vulkan where there is no GPU).
//!
//! [`WgpuBackend`] runs every rollout of a solve, integration and costs, in one dispatch of a
//! kernel assembled from the parts' WGSL forms ([`mppi::gpu`]); it returns the K costs and
//! the controller does the rest on the CPU. Its numbers match the CPU backends': the
//! counter-based noise words are bit-identical, and the normal transform and transcendental
//! functions are WGSL twins of `mppi::math` (the tests bound the differences layer by layer).
//!
//! ```no_run
//! use mppi::{Controller, MppiConfig, Problem, SolveContext};
//! let gpu = mppi_wgpu::Gpu::new()?;
//! let problem = Problem::new(mppi_dynamics::Unicycle)
//!     .with_cost(mppi_costs::TerminalGoal { goal: [5.0, 0.0], weight: 1.0 });
//! let mut controller = Controller::new(MppiConfig::paper(), problem, mppi_wgpu::WgpuBackend::new(&gpu))?;
//! let report = controller.solve(&SolveContext::new(0.0, &[0.0, 0.0, 0.0]))?;
//! println!("{} on {}: command {:?}", "wgpu", gpu.description(), report.command());
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

pub mod backend;
mod device_data;
pub mod error;
pub mod gpu;
mod job;
pub mod kernel;
pub mod probe;
mod solve;

pub use backend::WgpuBackend;
pub use error::GpuError;
pub use gpu::Gpu;
pub use kernel::Kernel;
