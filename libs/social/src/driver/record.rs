//! Per-step recording of a driven episode as JSON (format [`FORMAT`], documented in
//! docs/episode-metrics.md): robot state, true, observed and predicted pedestrians, the
//! chosen plan, a strided subset of the rollouts with their costs, the solve's statistics and
//! the human cost field around the robot, for the episode viewer and figures.

use serde::{Deserialize, Serialize};

use super::field::{CostField, FieldGrid};
use super::{Moved, PedestrianState, Planned, StepSink};
use crate::driver::EpisodeResult;

/// The format tag of an [`EpisodeRecording`].
/// Version 1 lacked the fields marked "since version 2"; they read as empty.
pub const FORMAT: &str = "mppi-episode-recording/2";

/// A pedestrian as the planner saw it at a step.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ObservedAgent {
    /// Centre (m).
    pub position: [f32; 2],
    /// Velocity (m/s).
    pub velocity: [f32; 2],
}

/// One planning step.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StepRecord {
    /// Planning step (0-based).
    pub step: usize,
    /// Time (s).
    pub time: f64,
    /// Robot pose at `time` (x, y, heading).
    pub robot: [f64; 3],
    /// The pedestrians present at `time`, true states.
    pub pedestrians: Vec<PedestrianState>,
    /// The planner's current view of each agent.
    pub observed: Vec<ObservedAgent>,
    /// Times of the predictions (s).
    pub prediction_times: Vec<f32>,
    /// Predicted centres per agent (agent-major, one per prediction time).
    pub predicted: Vec<Vec<[f32; 2]>>,
    /// The chosen plan's positions (the optimal sequence's trajectory); empty when the solve
    /// had no finite rollout cost.
    pub plan: Vec<[f32; 2]>,
    /// Every `rollout_stride`-th rollout's positions.
    pub rollouts: Vec<Vec<[f32; 2]>>,
    /// The cost of each of `rollouts`; `None` where non-finite (since version 2).
    #[serde(default)]
    pub rollout_costs: Vec<Option<f32>>,
    /// The solve's statistics; `None` when it had no finite rollout cost (since version 2).
    #[serde(default)]
    pub solve: Option<SolveStats>,
    /// The adaptive weight's scale the solve used; `None` with fixed weights (since version 2).
    #[serde(default)]
    pub weight_scale: Option<f32>,
    /// The human cost around the robot (since version 2).
    #[serde(default)]
    pub cost_field: Option<CostField>,
    /// The executed command: speed (m/s) and the yaw rate applied to the heading (rad/s).
    pub command: [f64; 2],
    /// The command came from the command filter.
    pub filtered: bool,
}

/// What a solve reported about its rollouts.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SolveStats {
    /// Lowest finite rollout cost.
    pub min_cost: f32,
    /// Mean of the finite rollout costs.
    pub mean_cost: f32,
    /// Effective sample size of the weights (1 to K).
    pub effective_sample_size: f32,
    /// Temperature of the weights.
    pub temperature: f32,
}

/// Where the episode ended.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EndRecord {
    /// Time (s).
    pub time: f64,
    /// Robot pose.
    pub robot: [f64; 3],
    /// The pedestrians present, true states.
    pub pedestrians: Vec<PedestrianState>,
}

/// A recorded episode.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EpisodeRecording {
    /// [`FORMAT`].
    pub format: String,
    /// What was run (method, world, seeds).
    pub title: String,
    /// Robot step (s).
    pub dt: f64,
    /// The goal (m).
    pub goal: [f64; 2],
    /// Centre distance counted as a collision (m).
    pub collision_distance: f64,
    /// Stride of the recorded rollouts.
    pub rollout_stride: usize,
    /// The steps, in order.
    pub steps: Vec<StepRecord>,
    /// After the last step.
    pub end: Option<EndRecord>,
    /// The measurements.
    pub result: Option<EpisodeResult>,
}

impl EpisodeRecording {
    /// Pretty JSON.
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).expect("recordings serialise")
    }

    /// Parses [`EpisodeRecording::to_json`]'s output.
    pub fn from_json(text: &str) -> serde_json::Result<Self> {
        serde_json::from_str(text)
    }

    /// Reads the recording file `path` (at most [`MAX_RECORDING_BYTES`]); an error names the
    /// file (and the line and column of a parse error).
    pub fn load(path: &std::path::Path) -> Result<Self, String> {
        let text = mppi::files::read_text(path, MAX_RECORDING_BYTES).map_err(|e| e.to_string())?;
        Self::from_json(&text).map_err(|e| format!("{}: not a step recording: {e}", path.display()))
    }
}

/// Largest step recording read: 512 MiB (one of a 200-step episode keeping every rollout is
/// about 200 MB).
pub const MAX_RECORDING_BYTES: u64 = 512 << 20;

/// A [`StepSink`] writing an [`EpisodeRecording`].
#[derive(Debug, Clone)]
pub struct Recorder {
    recording: EpisodeRecording,
    /// The pedestrians at the coming step's time.
    pedestrians: Vec<PedestrianState>,
    pending: Option<StepRecord>,
}

impl Recorder {
    /// A recorder of an episode titled `title` with step `dt`, goal `goal`, collision
    /// distance `collision_distance`, keeping every `rollout_stride`-th rollout (at least 1).
    pub fn new(title: String, dt: f64, goal: [f64; 2], collision_distance: f64, rollout_stride: usize) -> Self {
        Self {
            recording: EpisodeRecording {
                format: FORMAT.into(),
                title,
                dt,
                goal,
                collision_distance,
                rollout_stride: rollout_stride.max(1),
                steps: Vec::new(),
                end: None,
                result: None,
            },
            pedestrians: Vec::new(),
            pending: None,
        }
    }

    /// The recording, with the episode's measurements.
    pub fn finish(mut self, result: &EpisodeResult) -> EpisodeRecording {
        self.recording.result = Some(result.clone());
        self.recording
    }
}

/// Positions of state vectors whose first two entries are x, y.
fn xy<'a>(states: impl Iterator<Item = &'a [f32]>) -> Vec<[f32; 2]> {
    states.map(|s| [s[0], s[1]]).collect()
}

impl StepSink for Recorder {
    fn rollout_stride(&self) -> Option<usize> {
        Some(self.recording.rollout_stride)
    }

    fn cost_field(&self) -> Option<FieldGrid> {
        Some(FieldGrid::default())
    }

    fn start(&mut self, _time: f64, _pose: [f64; 3], pedestrians: &[PedestrianState]) {
        self.pedestrians = pedestrians.to_vec();
    }

    fn planned(&mut self, view: &Planned<'_>) {
        let agents = view.agents;
        let (mut plan, mut rollouts, mut rollout_costs) = (Vec::new(), Vec::new(), Vec::new());
        if let Some(r) = view.report {
            plan = xy((0..r.points()).map(|t| r.trajectory_point(t)));
            for (k, points) in r.recorded_rollouts() {
                rollouts.push(xy(points));
                rollout_costs.push(Some(view.rollout_costs[k]).filter(|c| c.is_finite()));
            }
        }
        self.pending = Some(StepRecord {
            step: view.step,
            time: view.time,
            robot: view.pose,
            pedestrians: std::mem::take(&mut self.pedestrians),
            observed: agents
                .current()
                .iter()
                .map(|a| ObservedAgent {
                    position: a.position,
                    velocity: a.velocity,
                })
                .collect(),
            prediction_times: agents.times().to_vec(),
            predicted: (0..agents.len())
                .map(|i| agents.agent(i).iter().map(|a| a.position).collect())
                .collect(),
            plan,
            rollouts,
            rollout_costs,
            solve: view.report.map(|r| SolveStats {
                min_cost: r.min_cost,
                mean_cost: r.mean_cost,
                effective_sample_size: r.effective_sample_size,
                temperature: r.temperature,
            }),
            weight_scale: view.weight_scale,
            cost_field: view.cost_field.cloned(),
            command: [0.0; 2],
            filtered: false,
        });
    }

    fn moved(&mut self, view: &Moved<'_>) {
        if let Some(mut step) = self.pending.take() {
            step.command = view.command;
            step.filtered = view.filtered;
            self.recording.steps.push(step);
        }
        self.pedestrians = view.pedestrians.to_vec();
        self.recording.end = Some(EndRecord {
            time: view.time,
            robot: view.pose,
            pedestrians: self.pedestrians.clone(),
        });
    }
}
