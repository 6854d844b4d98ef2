//! Runs an MPPI problem described entirely by a TOML file: the dynamics and the cost terms by
//! their registered `kind` ([`mppi::ProblemSpec`]), the controller's [`mppi::MppiConfig`], the
//! backend, the initial state, static obstacles and the number of steps. Changing any of
//! them needs no recompiling.
//!
//! - [`RunSpec`]: the file's schema; [`load`] and [`parse`] read it, every error a
//!   [`mppi::ConfigError`] naming the file and the unknown kind or field.
//! - [`run`]: the closed loop: solve, apply the first control through the same dynamics,
//!   repeat; [`RunResult`] holds the trajectory, costs and solve times.
//!
//! Any kind registered with `#[typetag::serde]` in a crate this one links works: the
//! dynamics of `mppi-dynamics` (`unicycle`, `kinematic_bicycle`) and the costs of `mppi-costs`
//! (`goal_distance`, `terminal_goal`, `path_deviation`, `control_effort`, `agent_clearance`,
//! `pgif`, ...). Obstacles are passed to every solve as standing agents, so `agent_clearance`
//! and `pgif` see them.
//!
//! ```
//! let text = r#"
//! steps = 40
//! state = [0.0, 0.0, 0.0]
//! check = { goal = [2.0, 0.0], goal_tolerance = 0.2 }
//! backend = { kind = "serial" }
//!
//! [mppi]
//! samples = 128
//! horizon = 15
//! dt = 0.1
//! temperature = 1.0
//! noise_sigma = [0.4, 0.5]
//! control_min = [0.0, -1.0]
//! control_max = [1.0, 1.0]
//!
//! [problem]
//! dynamics = { kind = "unicycle" }
//! costs = [{ kind = "terminal_goal", goal = [2.0, 0.0], weight = 10.0 }]
//! "#;
//! let spec = mppi_problems::config_run::parse(text, "inline").unwrap();
//! let result = mppi_problems::config_run::run(&spec, |_| {}).unwrap();
//! assert!(result.reached_at.is_some());
//!
//! let typo = text.replace("kind = \"unicycle\"", "kind = \"unicyle\"");
//! let err = mppi_problems::config_run::parse(&typo, "inline").unwrap_err().to_string();
//! assert!(err.contains("unknown variant `unicyle`"), "{err}");
//! ```

use std::path::Path;
use std::time::Instant;

use mppi::step_single;
use mppi::{
    AgentPredictions, AgentState, Backend, ConfigError, Controller, MppiConfig, ProblemSpec, SerialBackend,
    SolveContext, SolveError, SolveLog,
};
use mppi_cpu::{RayonBackend, SpinBackend};
use serde::Deserialize;

/// A whole run, as written in its TOML file.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunSpec {
    /// What the run shows (printed).
    #[serde(default)]
    pub description: String,
    /// Number of control steps (solves).
    pub steps: usize,
    /// Initial state; its length must match the dynamics.
    pub state: Vec<f32>,
    /// Static obstacle positions (m), given to every solve as standing agents.
    #[serde(default)]
    pub obstacles: Vec<[f32; 2]>,
    /// What counts as success; without it the run just takes `steps` steps.
    #[serde(default)]
    pub check: Option<Check>,
    /// The backend that evaluates the rollouts.
    pub backend: BackendSpec,
    /// The controller's settings.
    pub mppi: MppiConfig,
    /// Dynamics and cost terms by kind.
    pub problem: ProblemSpec,
}

/// Success criteria of a run; the state's first two components are taken as the position.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Check {
    /// The run stops with success when the position is within `goal_tolerance` of this (m).
    pub goal: [f32; 2],
    /// Distance to the goal that counts as arrived (m).
    pub goal_tolerance: f32,
    /// Contact when the position comes within this distance of an obstacle (m); the run stops
    /// there without success.
    #[serde(default)]
    pub contact_distance: Option<f32>,
}

/// Which backend evaluates the rollouts.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum BackendSpec {
    /// [`mppi::SerialBackend`]: one thread.
    Serial {
        /// Rollouts per chunk.
        #[serde(default = "default_chunk")]
        chunk: usize,
    },
    /// [`mppi_cpu::RayonBackend`]: chunks of rollouts in parallel.
    Rayon {
        /// Worker threads (0: one per core).
        #[serde(default)]
        threads: usize,
        /// Rollouts per chunk.
        #[serde(default = "default_chunk")]
        chunk: usize,
    },
    /// [`mppi_cpu::SpinBackend`]: chunks of rollouts on the caller and persistent workers, for
    /// solves too short for rayon's hand-off.
    Spin {
        /// Threads, the caller included (0: one per core).
        #[serde(default)]
        threads: usize,
        /// Rollouts per chunk.
        #[serde(default = "default_chunk")]
        chunk: usize,
    },
    /// `mppi_wgpu::WgpuBackend` on the first adapter found (a build with `--features wgpu`).
    Wgpu,
}

fn default_chunk() -> usize {
    64
}

impl BackendSpec {
    /// Builds the backend.
    pub fn build(&self) -> Result<Box<dyn Backend>, ConfigError> {
        match *self {
            Self::Serial { chunk } => {
                mppi::error::ensure(chunk > 0, "backend.chunk", chunk, "must be at least 1")?;
                Ok(Box::new(SerialBackend::new(chunk)))
            }
            Self::Rayon { threads, chunk } => Ok(Box::new(RayonBackend::new(threads, chunk)?)),
            Self::Spin { threads, chunk } => Ok(Box::new(SpinBackend::new(threads, chunk)?)),
            #[cfg(feature = "wgpu")]
            Self::Wgpu => Ok(Box::new(mppi_wgpu::WgpuBackend::open()?)),
            #[cfg(not(feature = "wgpu"))]
            Self::Wgpu => Err(ConfigError::backend_not_built("wgpu")),
        }
    }
}

/// Parses a run from TOML text; `source_name` (a file name) goes into errors.
pub fn parse(text: &str, source_name: &str) -> Result<RunSpec, ConfigError> {
    // The built-in kinds are registered by these crates, which must be linked to be found.
    mppi_costs::link();
    mppi_dynamics::link();
    toml::from_str(text).map_err(|e| ConfigError::Parse {
        source_name: source_name.into(),
        message: e.to_string().trim_end().to_string(),
    })
}

/// Reads and parses a run file.
pub fn load(path: &Path) -> Result<RunSpec, ConfigError> {
    parse(&mppi::files::read_config(path)?, &path.display().to_string())
}

/// One step of a run, as given to the observer of [`run`].
#[derive(Debug, Clone, Copy)]
pub struct StepInfo<'a> {
    /// Step index.
    pub step: usize,
    /// Time after the step (s).
    pub time: f32,
    /// State after the step.
    pub state: &'a [f32],
    /// The control applied.
    pub command: &'a [f32],
    /// Cost of the updated nominal.
    pub cost: f32,
    /// Effective sample size of the solve's weights.
    pub effective_samples: f32,
}

/// What a run did.
#[derive(Debug, Clone, PartialEq)]
pub struct RunResult {
    /// Names of the cost terms, in order.
    pub cost_names: Vec<String>,
    /// The backend's name.
    pub backend: String,
    /// States, one per step from the initial one.
    pub states: Vec<Vec<f32>>,
    /// Nominal cost and wall time of each solve.
    pub solves: SolveLog,
    /// Time (s) at which the goal of the check was reached.
    pub reached_at: Option<f32>,
    /// Time (s) of the first contact with an obstacle.
    pub contact_at: Option<f32>,
    /// Smallest distance between the position and an obstacle (m); infinite without obstacles.
    pub min_obstacle_distance: f32,
}

impl RunResult {
    /// Success: a check's goal reached without contact (no check: `None`).
    pub fn succeeded(&self, spec: &RunSpec) -> Option<bool> {
        spec.check
            .map(|_| self.reached_at.is_some() && self.contact_at.is_none())
    }
}

/// Why a run failed.
#[derive(Debug, Clone, PartialEq)]
pub enum RunError {
    /// The spec cannot be built.
    Config(ConfigError),
    /// A solve failed.
    Solve(SolveError),
}

impl std::fmt::Display for RunError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Config(e) => write!(f, "{e}"),
            Self::Solve(e) => write!(f, "{e}"),
        }
    }
}

impl std::error::Error for RunError {}

impl From<ConfigError> for RunError {
    fn from(e: ConfigError) -> Self {
        Self::Config(e)
    }
}

impl From<SolveError> for RunError {
    fn from(e: SolveError) -> Self {
        Self::Solve(e)
    }
}

/// Builds the controller of `spec` and checks the parts that only make sense together.
pub fn build(spec: &RunSpec) -> Result<Controller<Box<dyn Backend>>, ConfigError> {
    let problem = spec.problem.build()?;
    mppi::error::ensure_dim(
        &format!("state (components of {})", problem.dynamics().name()),
        problem.dynamics().state_dim(),
        spec.state.len(),
    )?;
    mppi::error::ensure(
        spec.state.iter().all(|v| v.is_finite()),
        "state",
        &spec.state,
        "must be finite",
    )?;
    mppi::error::ensure(
        spec.state.len() >= 2 || (spec.check.is_none() && spec.obstacles.is_empty()),
        "check",
        spec.state.len(),
        "a goal or obstacles need the position as state components 0 and 1",
    )?;
    if let Some(c) = &spec.check {
        mppi::error::ensure(
            c.goal.iter().all(|v| v.is_finite()),
            "check.goal",
            c.goal,
            "must be finite",
        )?;
        mppi::error::ensure_positive("check.goal_tolerance", c.goal_tolerance)?;
        if let Some(d) = c.contact_distance {
            mppi::error::ensure_positive("check.contact_distance", d)?;
        }
    }
    Controller::new(spec.mppi.clone(), problem, spec.backend.build()?)
}

/// Runs `spec`, calling `observe` after every step.
pub fn run(spec: &RunSpec, mut observe: impl FnMut(&StepInfo<'_>)) -> Result<RunResult, RunError> {
    let mut controller = build(spec)?;
    let dt = spec.mppi.dt;
    let mut x = spec.state.clone();
    let current: Vec<AgentState> = spec
        .obstacles
        .iter()
        .map(|p| AgentState::new(p[0], p[1], 0.0, 0.0))
        .collect();
    let mut agents = AgentPredictions::new();
    let mut times = Vec::with_capacity(spec.mppi.horizon);
    let mut result = RunResult {
        cost_names: controller.cost_names().map(String::from).collect(),
        backend: controller.backend().name().to_string(),
        states: vec![x.clone()],
        solves: SolveLog::with_capacity(spec.steps),
        reached_at: None,
        contact_at: None,
        min_obstacle_distance: f32::INFINITY,
    };
    let mut command = vec![0.0; spec.mppi.control_dim()];
    for step in 0..spec.steps {
        let now = step as f32 * dt;
        times.clear();
        times.extend(controller.prediction_times(now));
        agents.reset(&times, &current);
        let started = Instant::now();
        let report = controller.solve(&SolveContext::new(now, &x).with_agents(&agents))?;
        let elapsed = started.elapsed();
        let (cost, effective_samples) = (report.nominal_cost, report.effective_sample_size);
        command.copy_from_slice(report.command());
        result.solves.record(cost, elapsed);
        step_single(controller.problem().dynamics(), &mut x, &command, dt);
        result.states.push(x.clone());
        let time = now + dt;
        observe(&StepInfo {
            step,
            time,
            state: &x,
            command: &command,
            cost,
            effective_samples,
        });
        if x.len() >= 2 {
            let distance = spec
                .obstacles
                .iter()
                .map(|o| (x[0] - o[0]).hypot(x[1] - o[1]))
                .fold(f32::INFINITY, f32::min);
            result.min_obstacle_distance = result.min_obstacle_distance.min(distance);
            if let Some(check) = &spec.check {
                if check.contact_distance.is_some_and(|d| distance < d) {
                    result.contact_at = Some(time);
                    break;
                }
                if (x[0] - check.goal[0]).hypot(x[1] - check.goal[1]) <= check.goal_tolerance {
                    result.reached_at = Some(time);
                    break;
                }
            }
        }
    }
    Ok(result)
}
