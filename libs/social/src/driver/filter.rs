//! The driver's optional command-filter stage between planning and moving.

use mppi::AgentPredictions;

/// What a [`CommandFilter`] sees at one planning step, after the solve and before the robot
/// moves.
#[derive(Debug, Clone, Copy)]
pub struct FilterInput<'a> {
    /// Planning step (0-based).
    pub step: usize,
    /// Time of the step (s).
    pub time: f64,
    /// Simulator step (s): the command is held this long.
    pub dt: f64,
    /// Robot pose (x, y, heading).
    pub pose: [f64; 3],
    /// The command the robot would execute: the first speed of `optimal` and the yaw rate
    /// applied to the heading (the mean of the first `heading_yaw_rates` yaw rates).
    pub command: [f64; 2],
    /// The optimal control sequence of this step (time-major speed, yaw rate).
    pub optimal: &'a [f32],
    /// Current and predicted pedestrian states, as the planner saw them.
    pub agents: &'a AgentPredictions,
}

/// A hook between planning and moving (e.g. a safety filter). A command it returns is
/// executed exactly as given (one plain unicycle step with that speed and yaw rate) and
/// replaces the first control of the optimal sequence, which is written back into the
/// controller's nominal unless the nominal is shifted between solves.
pub trait CommandFilter {
    /// Returns the (speed, yaw rate) to execute instead of `input.command`, or `None` to
    /// keep the planner's move.
    fn filter(&mut self, input: &FilterInput<'_>) -> Option<[f64; 2]>;
}

/// The filter that keeps every command.
#[derive(Debug, Clone, Copy, Default)]
pub struct NoFilter;

impl CommandFilter for NoFilter {
    fn filter(&mut self, _input: &FilterInput<'_>) -> Option<[f64; 2]> {
        None
    }
}
