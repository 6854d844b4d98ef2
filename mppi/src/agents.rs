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
///
/// # Modes
///
/// Each agent may have more than one hypothesis of its future, a *mode*: a predicted
/// trajectory and a weight, the mode's probability. Every agent has the same number of modes
/// ([`AgentPredictions::modes`]), and each agent's weights are non-negative and sum to one
/// ([`AgentPredictions::check_finite`] checks it). The default is one mode of weight 1, the
/// plain layout of a single prediction per agent: [`AgentPredictions::reset`] returns to it,
/// and [`AgentPredictions::set_modes`] makes more. The accessors without a mode
/// ([`AgentPredictions::agent`], [`AgentPredictions::at`], ...) read mode 0, the only mode
/// of a single-mode prediction (a multi-hypothesis predictor's first, e.g. constant velocity).
/// The current states are one per agent, shared by the modes.
#[derive(Debug, Clone, PartialEq)]
pub struct AgentPredictions {
    times: Vec<f32>,
    current: Vec<AgentState>,
    /// Modes per agent (at least 1).
    modes: usize,
    /// Agent-, then mode-major: `predicted[(agent * modes + mode) * steps + t]`.
    predicted: Vec<AgentState>,
    /// `weights[agent * modes + mode]`.
    weights: Vec<f32>,
    /// Position uncertainty per time (m), empty when the predictor states none.
    spread: Vec<f32>,
}

impl Default for AgentPredictions {
    fn default() -> Self {
        Self::EMPTY
    }
}

impl AgentPredictions {
    /// No agents (usable in statics).
    pub const EMPTY: Self = Self {
        times: Vec::new(),
        current: Vec::new(),
        modes: 1,
        predicted: Vec::new(),
        weights: Vec::new(),
        spread: Vec::new(),
    };

    /// No agents.
    pub fn new() -> Self {
        Self::default()
    }

    /// Sets the times and current states, resizing storage (allocation-free once large enough).
    /// Predictions start as copies of the current states, one mode per agent; fill them with
    /// [`AgentPredictions::agent_mut`] (or a predictor of `mppi-predictors`).
    pub fn reset(&mut self, times: &[f32], current: &[AgentState]) {
        self.times.clear();
        self.times.extend_from_slice(times);
        self.current.clear();
        self.current.extend_from_slice(current);
        self.spread.clear();
        self.set_modes(1);
    }

    /// Every prediction of every mode a copy of its agent's current state.
    fn fill_from_current(&mut self) {
        self.predicted.clear();
        let n = self.times.len() * self.modes;
        for s in &self.current {
            self.predicted.extend(std::iter::repeat_n(*s, n));
        }
    }

    /// Gives every agent `count` modes (at least 1), each of weight `1 / count`, whose
    /// predictions start as copies of the current states; fill them with
    /// [`AgentPredictions::mode_mut`]. `set_modes(1)` is the layout of
    /// [`AgentPredictions::reset`] (a single mode of weight 1).
    pub fn set_modes(&mut self, count: usize) {
        self.modes = count.max(1);
        self.weights.clear();
        let w = 1.0 / self.modes as f32;
        self.weights.resize(self.current.len() * self.modes, w);
        self.fill_from_current();
    }

    /// Number of modes per agent (1 unless [`AgentPredictions::set_modes`] said more).
    pub fn modes(&self) -> usize {
        self.modes
    }

    /// Mode `mode` of agent `i`: its predictions, one per step, and its weight.
    pub fn mode(&self, i: usize, mode: usize) -> (&[AgentState], f32) {
        let s = self.steps();
        let k = i * self.modes + mode;
        (&self.predicted[k * s..(k + 1) * s], self.weight(i, mode))
    }

    /// The weight of mode `mode` of agent `i` (1 with a single mode).
    pub fn weight(&self, i: usize, mode: usize) -> f32 {
        self.weights[i * self.modes + mode]
    }

    /// The prediction times and mode `mode` of agent `i` to fill in place: its predictions and
    /// its weight.
    pub fn times_and_mode_mut(&mut self, i: usize, mode: usize) -> (&[f32], &mut [AgentState], &mut f32) {
        let s = self.steps();
        let k = i * self.modes + mode;
        (
            &self.times,
            &mut self.predicted[k * s..(k + 1) * s],
            &mut self.weights[k],
        )
    }

    /// [`AgentPredictions::times_and_mode_mut`] without the times.
    pub fn mode_mut(&mut self, i: usize, mode: usize) -> (&mut [AgentState], &mut f32) {
        let (_, states, weight) = self.times_and_mode_mut(i, mode);
        (states, weight)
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

    /// The prediction times and agent `i`'s predictions (mode 0), to fill in place (a
    /// predictor writes one agent's states at every time).
    pub fn times_and_agent_mut(&mut self, i: usize) -> (&[f32], &mut [AgentState]) {
        let s = self.steps();
        let k = i * self.modes;
        (&self.times, &mut self.predicted[k * s..(k + 1) * s])
    }

    /// Fails, naming the first one, when a time, current state or prediction is not finite
    /// (a cost would otherwise ignore the agent: NaN fails every distance comparison), or
    /// when an agent's mode weights are not finite and non-negative or do not sum to one
    /// (within 1e-4).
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
            let (k, t) = (j / steps, j % steps);
            let at = if self.modes > 1 {
                format!("agents.predicted[{}].mode[{}][{t}]", k / self.modes, k % self.modes)
            } else {
                format!("agents.predicted[{k}][{t}]")
            };
            return bad(at, &self.predicted[j]);
        }
        for (i, w) in self.weights.chunks(self.modes).enumerate() {
            let sum: f32 = w.iter().sum();
            if !w.iter().all(|v| v.is_finite() && *v >= 0.0) || (sum - 1.0).abs() > 1e-4 {
                return Err(SolveError::Input {
                    input: format!("agents.weights[{i}]"),
                    message: format!("{w:?} must be non-negative and sum to one"),
                });
            }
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

    /// Predictions of agent `i`, one per step (mode 0).
    pub fn agent(&self, i: usize) -> &[AgentState] {
        self.mode(i, 0).0
    }

    /// Mutable predictions of agent `i` (mode 0).
    pub fn agent_mut(&mut self, i: usize) -> &mut [AgentState] {
        self.times_and_agent_mut(i).1
    }

    /// Agent `i` at step `t` (mode 0).
    pub fn at(&self, i: usize, t: usize) -> AgentState {
        self.at_mode(i, 0, t)
    }

    /// Mode `mode` of agent `i` at step `t`.
    pub fn at_mode(&self, i: usize, mode: usize, t: usize) -> AgentState {
        self.predicted[(i * self.modes + mode) * self.steps() + t]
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn modes_share_the_current_states_and_their_weights_sum_to_one() {
        let current = [
            AgentState::new(1.0, 2.0, 0.5, 0.0),
            AgentState::new(-1.0, 0.0, 0.0, 1.0),
        ];
        let mut p = AgentPredictions::new();
        p.reset(&[0.1, 0.2], &current);
        assert_eq!((p.modes(), p.weight(1, 0)), (1, 1.0));
        p.set_modes(3);
        assert_eq!(p.modes(), 3);
        for (i, c) in current.iter().enumerate() {
            let sum: f32 = (0..3).map(|m| p.weight(i, m)).sum();
            assert!((sum - 1.0).abs() < 1e-6, "{sum}");
            assert_eq!(p.mode(i, 2).0, &[*c; 2]);
        }
        let (states, weight) = p.mode_mut(1, 2);
        states[1] = AgentState::new(9.0, 9.0, 0.0, 0.0);
        *weight = 0.5;
        assert_eq!(p.at_mode(1, 2, 1).position, [9.0, 9.0]);
        assert_eq!(p.agent(1), &[current[1]; 2], "mode 0 untouched");
        assert_eq!(
            p.check_finite().unwrap_err().to_string(),
            SolveError::Input {
                input: "agents.weights[1]".into(),
                message: format!(
                    "{:?} must be non-negative and sum to one",
                    [1.0f32 / 3.0, 1.0 / 3.0, 0.5]
                ),
            }
            .to_string()
        );
        *p.mode_mut(1, 1).1 = 1.0 / 6.0;
        p.check_finite().unwrap();
        p.mode_mut(0, 1).0[0].position[0] = f32::NAN;
        let err = p.check_finite().unwrap_err().to_string();
        assert!(err.contains("agents.predicted[0].mode[1][0]"), "{err}");
        // Back to one mode of weight 1, the plain layout.
        p.reset(&[0.1, 0.2], &current);
        assert_eq!(p, AgentPredictions::from_fn(&[0.1, 0.2], &current, |i, _| current[i]));
        assert_eq!(p.modes(), 1);
    }
}
