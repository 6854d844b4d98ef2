//! Core of the MPPI framework: the traits a user implements, the controller, its config and
//! presets, counter-based noise, vectorisable math, and the rollout kernel every CPU backend
//! shares.
//!
//! - [`Dynamics`] and [`Cost`] work on chunks of rollouts in structure-of-arrays form
//!   ([`Batch`]); [`FnDynamics`] and [`FnCost`] adapt per-sample closures, and
//!   [`LaneDynamics`] and [`LaneCost`] run a model written once over [`Real`] many rollouts
//!   per instruction ([`problem`]).
//! - Other agents reach a solve as [`AgentPredictions`] (current and predicted states at the
//!   times the controller asks for) in its [`SolveContext`]; `mppi-predictors` makes them from
//!   observed tracks.
//! - [`Controller`] samples K control sequences around its nominal with noise keyed by
//!   (seed, solve, rollout, step, channel) ([`sampling`]), evaluates them with a [`Backend`],
//!   weighs them with a softmin of temperature lambda, and updates the nominal. Results are
//!   bit-identical for any backend chunking or thread count.
//! - [`MppiConfig::paper`] reproduces the paper's reference implementation, quirks as named
//!   options; [`MppiConfig::for_bounds`] is the library default.
//! - The short start is `mppi_cpu::controller(problem, control_min, control_max)` and
//!   [`Controller::command`], which keeps the time itself; `docs/library.md` shows it with
//!   the built-in models and costs of `mppi-dynamics` and `mppi-costs`.
//!
//! ```
//! use mppi::{Controller, FnCost, FnDynamics, MppiConfig, Problem, SerialBackend, SolveContext};
//! // A point mass on a line: state (position, velocity), control acceleration in [-1, 1].
//! let model = FnDynamics::new("double integrator", 2, 1, |x: &mut [f32], u: &[f32], dt| {
//!     x[1] += u[0] * dt;
//!     x[0] += x[1] * dt;
//! })
//! .unwrap();
//! let cost = FnCost::new("reach 1 m", |x: &[f32], _u: &[f32], _t| (x[0] - 1.0).powi(2) + 0.1 * x[1].powi(2));
//! let mut config = MppiConfig::for_bounds(&[-1.0], &[1.0]);
//! config.temperature = 0.05;
//! let mut ctrl = Controller::new(config, Problem::new(model).with_cost(cost), SerialBackend::default()).unwrap();
//! let mut x = [0.0f32, 0.0];
//! for _ in 0..60 {
//!     let u = ctrl.solve(&SolveContext::new(0.0, &x)).unwrap().command()[0];
//!     x[1] += u * 0.1;
//!     x[0] += x[1] * 0.1;
//! }
//! assert!((x[0] - 1.0).abs() < 0.15, "position {}", x[0]);
//! ```

mod agents;
pub mod config;
#[cfg(feature = "conformance")]
pub mod conformance;
pub mod controller;
pub mod error;
pub mod files;
pub mod gpu;
pub mod kernel;
pub mod math;
#[cfg(feature = "nalgebra")]
pub mod nalgebra_io;
pub mod problem;
pub mod sampling;
pub mod update;

pub use agents::{AgentPredictions, AgentState};
pub use config::{
    AdaptiveTemperature, MppiBuilder, MppiConfig, NoiseSettings, ReferenceQuirks, RolloutPoints, SavitzkyGolay,
    UpdateSettings,
};
pub use controller::{Controller, SolveLog, SolveReport};
pub use error::{ConfigError, SolveError};
pub use gpu::{DeviceData, WgslCode, WgslData};
pub use kernel::{Backend, DEFAULT_CHUNK, RolloutJob, SerialBackend, Workspace};
pub use math::Real;
pub use problem::{
    Batch, BatchMut, Cost, CostSpec, Dynamics, DynamicsSpec, FnCost, FnDynamics, Handle, LaneCost, LaneDynamics,
    Problem, ProblemSpec, RealCost, RealDynamics, SolveContext, step_single,
};
pub use sampling::NoiseGenerator;
pub use update::{UpdateRule, UpdateRuleSpec};

#[doc(hidden)]
pub use bytemuck as __bytemuck;
