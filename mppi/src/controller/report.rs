//! What a solve reports: cost statistics, the command, trajectories for figures.

use serde::Serialize;

/// The outcome of one solve, owned by the controller and overwritten by the next solve (no
/// allocation per solve).
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct SolveReport {
    /// Index of this solve since the controller was built or reset.
    pub solve_index: u64,
    /// Lowest finite rollout cost.
    pub min_cost: f32,
    /// Mean of the finite rollout costs.
    pub mean_cost: f32,
    /// Effective sample size `1 / sum w^2` of the weights (1 to K).
    pub effective_sample_size: f32,
    /// True when [`SolveReport::effective_sample_size`] is below max(2, 1 % of K): the update
    /// followed one or two rollouts, so the command is as noisy as a single sample. Raise
    /// the temperature (or turn on `adaptive_temperature`), or scale the costs down; see
    /// `docs/library.md`.
    pub degenerate: bool,
    /// Number of rollouts excluded from the weights because a state, a control or the cost was
    /// NaN or infinite (whatever the cost terms made of a non-finite state).
    pub non_finite: usize,
    /// Index of the lowest-cost rollout.
    pub best_rollout: usize,
    /// Cost of each term for the lowest-cost rollout, in the problem's cost order.
    pub best_terms: Vec<f32>,
    /// Control-cost term of the lowest-cost rollout (0 when the term is off).
    pub control_cost: f32,
    /// Temperature used for the weights (the adaptive choice, if configured).
    pub temperature: f32,
    /// MPPI iterations run in this solve.
    pub iterations: usize,
    /// True when the time budget stopped the solve before its configured iterations.
    pub deadline_hit: bool,
    /// The updated control sequence (time-major, `horizon * channels`); its first control is
    /// the command.
    pub optimal: Vec<f32>,
    /// Cost of the updated sequence, evaluated from the current state.
    pub nominal_cost: f32,
    /// States at the costed points of the updated sequence (point-major, `horizon * states`).
    pub trajectory: Vec<f32>,
    /// Indices of the recorded rollouts (see `Controller::record_rollouts`).
    pub rollout_indices: Vec<usize>,
    /// States at the costed points of each recorded rollout (rollout-, then point-major).
    pub rollouts: Vec<f32>,
    state_dim: usize,
    control_dim: usize,
}

impl SolveReport {
    pub(crate) fn new(state_dim: usize, control_dim: usize, horizon: usize, terms: usize) -> Self {
        Self {
            best_terms: vec![0.0; terms],
            optimal: vec![0.0; horizon * control_dim],
            trajectory: Vec::with_capacity(horizon * state_dim),
            state_dim,
            control_dim,
            ..Self::default()
        }
    }

    /// The effective sample size below which a solve of `samples` rollouts is degenerate:
    /// max(2, 1 % of `samples`).
    ///
    /// ```
    /// use mppi::SolveReport;
    /// assert_eq!((SolveReport::degenerate_below(100), SolveReport::degenerate_below(512)), (2.0, 5.12));
    /// ```
    pub fn degenerate_below(samples: usize) -> f32 {
        (0.01 * samples as f32).max(2.0)
    }

    pub(crate) fn reserve_rollouts(&mut self, count: usize) {
        self.rollout_indices.reserve(count);
        self.rollouts.reserve(count * self.trajectory.capacity());
    }

    /// The control to apply now.
    pub fn command(&self) -> &[f32] {
        &self.optimal[..self.control_dim]
    }

    /// State of the updated sequence at costed point `t`.
    pub fn trajectory_point(&self, t: usize) -> &[f32] {
        &self.trajectory[t * self.state_dim..(t + 1) * self.state_dim]
    }

    /// Number of costed points per trajectory.
    pub fn points(&self) -> usize {
        self.trajectory.len() / self.state_dim.max(1)
    }

    /// The recorded rollouts as `(index, points)` with each point a state slice.
    pub fn recorded_rollouts(&self) -> impl Iterator<Item = (usize, impl Iterator<Item = &[f32]>)> {
        let per = self.points() * self.state_dim;
        self.rollout_indices
            .iter()
            .zip(self.rollouts.chunks_exact(per.max(1)))
            .map(move |(k, r)| (*k, r.chunks_exact(self.state_dim)))
    }
}

/// The solves of a closed-loop run: the nominal cost and the wall time of each, for the summary
/// every example prints.
///
/// ```
/// use std::time::Duration;
/// let mut log = mppi::controller::SolveLog::default();
/// log.record(3.0, Duration::from_millis(2));
/// log.record(5.0, Duration::from_millis(4));
/// assert_eq!((log.len(), log.mean_cost(), log.mean_ms()), (2, 4.0, 3.0));
/// ```
#[derive(Debug, Clone, Default, PartialEq)]
pub struct SolveLog {
    /// Cost of the updated nominal at each solve.
    pub costs: Vec<f32>,
    /// Wall time of each solve.
    pub times: Vec<std::time::Duration>,
}

impl SolveLog {
    /// A log with room for `solves` solves.
    pub fn with_capacity(solves: usize) -> Self {
        Self {
            costs: Vec::with_capacity(solves),
            times: Vec::with_capacity(solves),
        }
    }

    /// Adds one solve.
    pub fn record(&mut self, nominal_cost: f32, elapsed: std::time::Duration) {
        self.costs.push(nominal_cost);
        self.times.push(elapsed);
    }

    /// Number of solves.
    pub fn len(&self) -> usize {
        self.costs.len()
    }

    /// True before the first solve.
    pub fn is_empty(&self) -> bool {
        self.costs.is_empty()
    }

    /// Mean nominal cost per solve (0 with none).
    pub fn mean_cost(&self) -> f32 {
        self.costs.iter().sum::<f32>() / self.costs.len().max(1) as f32
    }

    /// Mean wall time per solve (ms; 0 with none).
    pub fn mean_ms(&self) -> f64 {
        let total: std::time::Duration = self.times.iter().sum();
        total.as_secs_f64() * 1e3 / self.times.len().max(1) as f64
    }
}
