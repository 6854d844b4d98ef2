//! What a solve receives: the current time and state and the per-solve data of the costs.

use crate::agents::AgentPredictions;

/// Inputs of one solve.
#[derive(Debug, Clone, Copy)]
pub struct SolveContext<'a> {
    /// Current time (s); prediction times are relative to it.
    pub time: f32,
    /// Current state of the controlled system.
    pub state: &'a [f32],
    /// Other agents, predicted at [`crate::Controller::prediction_times`].
    pub agents: &'a AgentPredictions,
}

impl<'a> SolveContext<'a> {
    /// A context with no other agents.
    pub fn new(time: f32, state: &'a [f32]) -> Self {
        static NO_AGENTS: AgentPredictions = AgentPredictions::EMPTY;
        Self {
            time,
            state,
            agents: &NO_AGENTS,
        }
    }

    /// The same context with `agents`.
    pub fn with_agents(self, agents: &'a AgentPredictions) -> Self {
        Self { agents, ..self }
    }
}
