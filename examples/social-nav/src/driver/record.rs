//! Per-step recording of a driven episode as JSON (format [`FORMAT`], documented in
//! docs/episode-metrics.md): robot state, true, observed and predicted pedestrians, the
//! chosen plan and a strided subset of the rollouts, for viewers and figures.

use serde::{Deserialize, Serialize};

use super::{Moved, PedestrianState, Planned, StepSink};
use crate::episode::EpisodeResult;

/// The format tag of an [`EpisodeRecording`].
pub const FORMAT: &str = "mppi-episode-recording/1";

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
    /// The executed command: speed (m/s) and the yaw rate applied to the heading (rad/s).
    pub command: [f64; 2],
    /// The command came from the command filter.
    pub filtered: bool,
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
}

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

    fn start(&mut self, _time: f64, _pose: [f64; 3], pedestrians: &[PedestrianState]) {
        self.pedestrians = pedestrians.to_vec();
    }

    fn planned(&mut self, view: &Planned<'_>) {
        let agents = view.agents;
        let (plan, rollouts) = view.report.map_or((Vec::new(), Vec::new()), |r| {
            let plan = xy((0..r.points()).map(|t| r.trajectory_point(t)));
            (plan, r.recorded_rollouts().map(|(_, points)| xy(points)).collect())
        });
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
