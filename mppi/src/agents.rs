//! Other agents (pedestrians, robots, cars): their current and predicted states for one solve.

use crate::error::SolveError;

/// Position and velocity of an agent at one time.
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct AgentState {
    /// Position (m).
    pub position: [f32; 2],
    /// Velocity (m/s).
    pub velocity: [f32; 2],
}

impl AgentState {
    /// True when position and velocity are finite.
    pub fn is_finite(&self) -> bool {
        self.position.iter().chain(&self.velocity).all(|v| v.is_finite())
    }

    /// A state from its components.
    pub const fn new(x: f32, y: f32, vx: f32, vy: f32) -> Self {
        Self {
            position: [x, y],
            velocity: [vx, vy],
        }
    }
}

/// Current and predicted states of every agent for one solve.
///
/// Prediction `t` of every agent is taken at `times()[t]`, which the controller asks for with
/// [`crate::Controller::prediction_times`]: one time per costed rollout point.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct AgentPredictions {
    times: Vec<f32>,
    current: Vec<AgentState>,
    /// Agent-major: `predicted[agent * steps + t]`.
    predicted: Vec<AgentState>,
    /// Position uncertainty per time (m), empty when the predictor states none.
    spread: Vec<f32>,
}

impl AgentPredictions {
    /// No agents (usable in statics).
    pub const EMPTY: Self = Self {
        times: Vec::new(),
        current: Vec::new(),
        predicted: Vec::new(),
        spread: Vec::new(),
    };

    /// No agents.
    pub fn new() -> Self {
        Self::default()
    }

    /// Sets the times and current states, resizing storage (allocation-free once large enough).
    /// Predictions start as copies of the current states; fill them with
    /// [`AgentPredictions::agent_mut`] (or a predictor of `mppi-predictors`).
    pub fn reset(&mut self, times: &[f32], current: &[AgentState]) {
        self.times.clear();
        self.times.extend_from_slice(times);
        self.current.clear();
        self.current.extend_from_slice(current);
        self.predicted.clear();
        self.spread.clear();
        for s in current {
            self.predicted.extend(std::iter::repeat_n(*s, times.len()));
        }
    }

    /// Builds predictions from a closure giving agent `i` at step `t`.
    pub fn from_fn(times: &[f32], current: &[AgentState], mut f: impl FnMut(usize, usize) -> AgentState) -> Self {
        let mut p = Self::new();
        p.reset(times, current);
        for i in 0..current.len() {
            for (t, s) in p.agent_mut(i).iter_mut().enumerate() {
                *s = f(i, t);
            }
        }
        p
    }

    /// The prediction times and agent `i`'s predictions, to fill in place (a predictor writes
    /// one agent's states at every time).
    pub fn times_and_agent_mut(&mut self, i: usize) -> (&[f32], &mut [AgentState]) {
        let s = self.steps();
        (&self.times, &mut self.predicted[i * s..(i + 1) * s])
    }

    /// Fails, naming the first one, when a time, current state or prediction is not finite
    /// (a cost would otherwise ignore the agent: NaN fails every distance comparison).
    pub fn check_finite(&self) -> Result<(), SolveError> {
        let bad = |input: String, value: &dyn std::fmt::Debug| {
            Err(SolveError::Input {
                input,
                message: format!("{value:?} is not finite"),
            })
        };
        if let Some(t) = self.times.iter().position(|t| !t.is_finite()) {
            return bad(format!("agents.times[{t}]"), &self.times[t]);
        }
        if let Some(i) = self.current.iter().position(|s| !s.is_finite()) {
            return bad(format!("agents.current[{i}]"), &self.current[i]);
        }
        if let Some(j) = self.predicted.iter().position(|s| !s.is_finite()) {
            let steps = self.steps();
            return bad(
                format!("agents.predicted[{}][{}]", j / steps, j % steps),
                &self.predicted[j],
            );
        }
        Ok(())
    }

    /// Number of agents.
    pub fn len(&self) -> usize {
        self.current.len()
    }

    /// True when there are no agents.
    pub fn is_empty(&self) -> bool {
        self.current.is_empty()
    }

    /// Number of prediction steps.
    pub fn steps(&self) -> usize {
        self.times.len()
    }

    /// Prediction times (s).
    pub fn times(&self) -> &[f32] {
        &self.times
    }

    /// Current states of every agent.
    pub fn current(&self) -> &[AgentState] {
        &self.current
    }

    /// Predictions of agent `i`, one per step.
    pub fn agent(&self, i: usize) -> &[AgentState] {
        let s = self.steps();
        &self.predicted[i * s..(i + 1) * s]
    }

    /// Mutable predictions of agent `i`.
    pub fn agent_mut(&mut self, i: usize) -> &mut [AgentState] {
        let s = self.steps();
        &mut self.predicted[i * s..(i + 1) * s]
    }

    /// Agent `i` at step `t`.
    pub fn at(&self, i: usize, t: usize) -> AgentState {
        self.predicted[i * self.steps() + t]
    }

    /// Sets the standard deviation of every agent's predicted position at each time (m; one
    /// per time, shared by the agents), e.g. a calibrated predictor's; cleared by
    /// [`AgentPredictions::reset`]. Costs that model prediction uncertainty read it.
    ///
    /// # Panics
    /// When `spread` does not have one value per time.
    pub fn set_spread(&mut self, spread: &[f32]) {
        assert_eq!(spread.len(), self.times.len(), "one spread per prediction time");
        self.set_spread_with(|i, _| spread[i]);
    }

    /// [`AgentPredictions::set_spread`] from `spread(i, time)` for each prediction time, in
    /// place (allocation-free once the storage is large enough).
    pub fn set_spread_with(&mut self, mut spread: impl FnMut(usize, f32) -> f32) {
        self.spread.clear();
        self.spread
            .extend(self.times.iter().enumerate().map(|(i, &t)| spread(i, t)));
    }

    /// The position uncertainty per time set by [`AgentPredictions::set_spread`], if any.
    pub fn spread(&self) -> Option<&[f32]> {
        (!self.spread.is_empty()).then_some(&self.spread[..])
    }
}
