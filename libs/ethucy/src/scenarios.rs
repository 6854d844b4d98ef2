//! Replay scenarios for any recording: start and goal across the scene's main flow and along
//! it, at many start times.
//!
//! How they are placed (all from the data, nothing per scene by hand):
//! - Main flow: the principal axis of the pedestrians' frame-to-frame displacements (the top
//!   eigenvector of the sum of `d d^T`, so walking either way counts the same), signed so its
//!   larger component is positive; "across" is that axis turned by +90 degrees.
//! - Walkable extent: the 5th and 95th percentiles of every annotated position projected on
//!   each axis, and the medians.
//! - Crossing: from the 5th to the 95th across-percentile at the along-median; along: from the
//!   5th to the 95th along-percentile at the across-median. Odd windows go the other way.
//! - Step limit: the paper's 200 steps for its 14 m (0.7 m/s on average), scaled by the
//!   start-goal distance and rounded up.
//! - Start times: window `k` of `n` starts at `first + (k + 0.5) / n * (last - duration -
//!   first)` on the recording's clock, so every episode ends within the recording. A window
//!   whose start has a pedestrian within `free_radius` is moved later one frame step at a
//!   time, at most until the next window's time and never past `last - duration`; a window
//!   that finds no free start is skipped (and counted).

use mppi_social::stats::quantile;
use serde::{Deserialize, Serialize};

use crate::Dataset;
use crate::ground_truth::GroundTruth;

/// The scene's main flow and walkable extent, estimated from the data.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SceneGeometry {
    /// Unit vector of the main flow.
    pub flow: [f64; 2],
    /// Unit vector across it (`flow` turned by +90 degrees).
    pub across: [f64; 2],
    /// Share of the displacements' squared length along `flow` (0.5: no main direction, 1:
    /// all along it).
    pub flow_share: f64,
    /// 5th, 50th and 95th percentiles of the positions along `flow` (m).
    pub along: [f64; 3],
    /// 5th, 50th and 95th percentiles of the positions along `across` (m).
    pub across_extent: [f64; 3],
}

impl SceneGeometry {
    /// Estimates flow and extent; `None` when no pedestrian ever moves.
    pub fn estimate(data: &Dataset) -> Option<Self> {
        let (mut sxx, mut sxy, mut syy) = (0.0f64, 0.0f64, 0.0f64);
        for p in &data.pedestrians {
            for w in p.positions.windows(2) {
                let d = [f64::from(w[1][0] - w[0][0]), f64::from(w[1][1] - w[0][1])];
                sxx += d[0] * d[0];
                sxy += d[0] * d[1];
                syy += d[1] * d[1];
            }
        }
        let trace = sxx + syy;
        if trace <= 0.0 || !trace.is_finite() {
            return None;
        }
        // Largest eigenvalue of [[sxx, sxy], [sxy, syy]] and its eigenvector.
        let half_gap = ((sxx - syy) * (sxx - syy) / 4.0 + sxy * sxy).sqrt();
        let top = (sxx + syy) / 2.0 + half_gap;
        let v = if sxy.abs() > 1e-12 * trace {
            [top - syy, sxy]
        } else if sxx >= syy {
            [1.0, 0.0]
        } else {
            [0.0, 1.0]
        };
        let norm = v[0].hypot(v[1]);
        let sign = if v[0].abs() >= v[1].abs() {
            v[0].signum()
        } else {
            v[1].signum()
        };
        let flow = [sign * v[0] / norm, sign * v[1] / norm];
        let across = [-flow[1], flow[0]];
        let project = |axis: [f64; 2]| -> [f64; 3] {
            let xs: Vec<f64> = data
                .pedestrians
                .iter()
                .flat_map(|p| &p.positions)
                .map(|q| f64::from(q[0]) * axis[0] + f64::from(q[1]) * axis[1])
                .collect();
            [quantile(&xs, 0.05), quantile(&xs, 0.5), quantile(&xs, 0.95)]
        };
        Some(Self {
            flow,
            across,
            flow_share: top / trace,
            along: project(flow),
            across_extent: project(across),
        })
    }

    /// The world point at `along` (m along the flow) and `across` (m across it).
    pub fn point(&self, along: f64, across: f64) -> [f64; 2] {
        [
            along * self.flow[0] + across * self.across[0],
            along * self.flow[1] + across * self.across[1],
        ]
    }
}

/// Which way the robot crosses the scene.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ScenarioKind {
    /// Across the main flow.
    Crossing,
    /// Along the main flow (with it on even windows, against it on odd ones, or the reverse).
    Along,
}

impl ScenarioKind {
    /// Both kinds, in report order.
    pub const ALL: [ScenarioKind; 2] = [ScenarioKind::Crossing, ScenarioKind::Along];

    /// Lowercase name.
    pub fn as_str(self) -> &'static str {
        match self {
            ScenarioKind::Crossing => "crossing",
            ScenarioKind::Along => "along",
        }
    }
}

impl std::str::FromStr for ScenarioKind {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, String> {
        Self::ALL
            .into_iter()
            .find(|k| k.as_str() == s)
            .ok_or_else(|| format!("unknown scenario kind {s:?}; expected crossing or along"))
    }
}

/// One replay task: drive from `start` to `goal` starting at `start_time` on the recording's
/// clock, within `max_steps` robot steps.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Scenario {
    /// Crossing or along the flow.
    pub kind: ScenarioKind,
    /// Window index (0-based) among the kind's windows.
    pub window: usize,
    /// Start time (s, recording clock).
    pub start_time: f64,
    /// Robot start (m).
    pub start: [f64; 2],
    /// Goal (m).
    pub goal: [f64; 2],
    /// Step limit.
    pub max_steps: usize,
}

impl Scenario {
    /// Straight-line start-goal distance (m).
    pub fn distance(&self) -> f64 {
        (self.goal[0] - self.start[0]).hypot(self.goal[1] - self.start[1])
    }
}

/// How many scenarios and their rules.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ScenarioPlan {
    /// Windows (start times) per kind.
    pub windows: usize,
    /// Step limit per metre of start-goal distance (the paper: 200 / 14).
    pub steps_per_metre: f64,
    /// Robot step (s).
    pub dt: f64,
    /// A start with a pedestrian centre closer than this (m) is not used.
    pub free_radius: f64,
}

impl Default for ScenarioPlan {
    fn default() -> Self {
        Self {
            windows: 100,
            steps_per_metre: 200.0 / 14.0,
            dt: 0.1,
            free_radius: 1.0,
        }
    }
}

/// Scenarios of one kind and how many windows were skipped for want of a free start.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ScenarioSet {
    /// The kind.
    pub kind: ScenarioKind,
    /// The scenarios, in window order.
    pub scenarios: Vec<Scenario>,
    /// Windows without a free start (or all of them when the recording is shorter than one
    /// episode).
    pub skipped: usize,
}

/// Most start times tried per window, one frame apart: a recording whose frame ids span
/// far more than its frames (found by fuzzing) would otherwise try billions.
pub const MAX_START_TRIES: u32 = 1000;

/// Shortest start-goal distance of a scenario (m): a shorter one measures nothing (a robot
/// near its goal succeeds at once), so it is an error, not a success.
pub const MIN_DISTANCE: f64 = 1.0;

/// Scenarios that would be too short to measure anything (e.g. a file with one pedestrian,
/// whose positions span no width across the flow).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error(
    "{kind} scenarios would be {distance:.2} m long (under {MIN_DISTANCE} m): the recorded pedestrians span too little of the scene"
)]
pub struct TooShort {
    /// The kind's name.
    pub kind: &'static str,
    /// Their start-goal distance (m).
    pub distance: f64,
}

/// The scenarios of `kind` in `data` (see the module docs); fails when they would be shorter
/// than [`MIN_DISTANCE`].
pub fn scenarios(
    data: &Dataset,
    geometry: &SceneGeometry,
    kind: ScenarioKind,
    plan: &ScenarioPlan,
) -> Result<ScenarioSet, TooShort> {
    let g = geometry;
    let (a, b) = match kind {
        ScenarioKind::Crossing => (
            g.point(g.along[1], g.across_extent[0]),
            g.point(g.along[1], g.across_extent[2]),
        ),
        ScenarioKind::Along => (
            g.point(g.along[0], g.across_extent[1]),
            g.point(g.along[2], g.across_extent[1]),
        ),
    };
    let distance = (b[0] - a[0]).hypot(b[1] - a[1]);
    if distance.is_nan() || distance < MIN_DISTANCE {
        return Err(TooShort {
            kind: kind.as_str(),
            distance,
        });
    }
    let max_steps = (plan.steps_per_metre * distance).ceil().max(1.0) as usize;
    let duration = max_steps as f64 * plan.dt;
    let (first, last) = (data.frame_times[0], data.frame_times[data.frame_times.len() - 1]);
    let span = last - duration - first;
    let mut set = ScenarioSet {
        kind,
        scenarios: Vec::new(),
        skipped: 0,
    };
    if span < 0.0 {
        set.skipped = plan.windows;
        return Ok(set);
    }
    let truth = GroundTruth::new(data);
    let spacing = span / plan.windows as f64;
    for window in 0..plan.windows {
        let (start, goal) = if window % 2 == 0 { (a, b) } else { (b, a) };
        let base = first + (window as f64 + 0.5) * spacing;
        let free = (0..MAX_START_TRIES)
            .map(|k| base + f64::from(k) * data.frame_step)
            .take_while(|&t| t == base || (t < base + spacing && t <= first + span))
            .find(|&t| truth.nearest(t, start) >= plan.free_radius);
        match free {
            Some(start_time) => set.scenarios.push(Scenario {
                kind,
                window,
                start_time,
                start,
                goal,
                max_steps,
            }),
            None => set.skipped += 1,
        }
    }
    Ok(set)
}
