//! Cost terms for the MPPI framework. The planar terms read the position (x, y) from state
//! components 0 and 1; the tracking and limit terms work on any components.
//!
//! | term | per rollout | spec `kind` |
//! |---|---|---|
//! | [`Pgif`] | `w sum_t sum_i exp(-((d_par / s_par)^2 + (d_perp / s_perp)^2) / 2)` around predicted pedestrians | `pgif` |
//! | [`AgentClearance`] | `w sum_t sum_i max(0, r^2 - |p_t - h_i|^2)`, `h_i` other agents' current positions | `agent_clearance` |
//! | [`PredictedClearance`] | `w sum_{t < n} sum_i sum_m w_im max(0, r^2 - |p_t - h_im(t)|^2)`, `h_im(t)` each pedestrian's mode-`m` prediction at point `t` | `predicted_clearance` |
//! | [`FixedObstacles`] | `w sum_t sum_i max(0, m - d_i(p_t))^2`, `d_i` signed distance to a disc, segment or convex polygon | `fixed_obstacles` |
//! | [`GoalDistance`] | `w min_t |p_t - g|` | `goal_distance` |
//! | [`TerminalGoal`] | `w |p_T - g|^2` | `terminal_goal` |
//! | [`PathDeviation`] | `w sqrt(sum_t e_t^2)` or `w sum_t e_t^2`, `e_t` the distance to a polyline | `path_deviation` |
//! | [`ControlEffort`] | `sum_t sum_j w_j u_j^2` | `control_effort` |
//! | [`StateTracking`] | `sum_t sum_i w_i (x_i - r_{t,i})^2` plus a terminal term (any state components; angles wrapped) | `state_tracking` |
//! | [`ControlTracking`] | `sum_t sum_j w_j (u_j - r_j)^2` | `control_tracking` |
//! | [`ControlRate`] | `sum_t sum_j w_j (u_{t,j} - u_{t-1,j})^2`, the first change against the command applied last (any model) | `control_rate` |
//! | [`Costmap`] | `w sum_t c(p_t)`, `c` the bilinear value of an occupancy grid (optionally inflated) loaded from a ROS `map_server` map | `costmap` |
//! | [`NavigationFunction`] | `w sum_t n(p_t)`, `n` the bilinear value of the cost-to-go to a goal over an occupancy grid (shortest paths through the cells a robot of a given clearance fits in) | `navigation` |
//! | [`StateLimits`] | `w sum_t sum_i (max(0, x_i - hi_i)^2 + max(0, lo_i - x_i)^2)` | `state_limits` |
//!
//! ```
//! use mppi_costs::{GoalDistance, PgifConfig};
//! let goal = GoalDistance { goal: [14.0, 0.0], weight: 1000.0 };
//! let pgif = PgifConfig::paper().build().unwrap();
//! # let _ = (goal, pgif);
//! ```

pub mod map;
pub mod terms;

pub use map::{Costmap, CostmapSpec, Inflation, NavigationFunction, NavigationSpec, OccupancyGrid, load_map};
pub use terms::{
    AgentClearance, AgentClearanceConfig, ControlEffort, ControlRate, ControlTracking, Exponential, FixedObstacles,
    GoalDistance, PathDeviation, PathForm, Pgif, PgifConfig, PredictedClearance, PredictedClearanceConfig,
    PredictionUncertainty, StandingAgents, StateLimits, StateTracking, TerminalGoal,
};

/// Makes sure this crate is linked into the program, so that a config file can name its
/// kinds (the spec `kind`s above, listed in [`mppi::problem::BUILT_IN_COST_KINDS`]).
///
/// Config kinds are registered by typetag at link time, from the crates the program links, and
/// the linker leaves out a crate that nothing names: a loader that reads a
/// [`mppi::ProblemSpec`] but never mentions `mppi_costs` gets "unknown cost kind
/// `state_tracking`". Calling `link()` names the crate. It does nothing when it runs: what
/// counts is that the call is compiled in, so where it is placed (before or after the read, in
/// `main` or in a library the program uses) does not matter. Any other reference to the crate
/// (`use mppi_costs as _;`) links it as well; the call is one line that says what it is for,
/// and it is the line the unknown-kind error asks for. A loading function in this crate would
/// cover only the specs read through it, not a `ProblemSpec` inside one's own config struct.
///
/// ```
/// mppi_costs::link();
/// let text = "kind = \"state_tracking\"\nreference = [[1.0, 0.0]]\nweights = [1.0, 1.0]";
/// let spec: Box<dyn mppi::CostSpec> = toml::from_str(text).unwrap();
/// assert_eq!(spec.build().unwrap().name(), "state_tracking");
/// ```
pub fn link() {}

use mppi::error::{ConfigError, ensure, ensure_non_negative};
use mppi::{AgentPredictions, Cost, SolveError};

/// Planar terms need the position in state components 0 and 1.
fn check_planar(name: &str, state_dim: usize) -> Result<(), ConfigError> {
    ensure(
        state_dim >= 2,
        &format!("{name}.state_dim"),
        state_dim,
        "planar costs need (x, y) as state components 0 and 1",
    )
}

/// Boxes a copy of `cost` once its [`Cost::validate`] passes: every spec that is its own
/// part builds through here, so a config file and a struct literal meet the same checks.
fn validated<C: Cost + Clone + 'static>(cost: &C) -> Result<Box<dyn Cost>, ConfigError> {
    cost.validate()?;
    Ok(Box::new(cost.clone()))
}

/// Per-component weights must be finite and non-negative; `field` is e.g. `x.weights`.
fn check_weights(field: &str, weights: &[f32]) -> Result<(), ConfigError> {
    for (j, &w) in weights.iter().enumerate() {
        ensure_non_negative(&format!("{field}[{j}]"), w)?;
    }
    Ok(())
}

/// Each per-component field, as `(name, length)`, against the model's `dim` `unit`s (e.g.
/// "state components"): the error names the field that is off. Checked in `check_dims`, not in
/// `validate`, where two fields that disagree could not say which of them is wrong.
fn check_lengths<F: AsRef<str>>(
    unit: &str,
    dim: usize,
    fields: impl IntoIterator<Item = (F, usize)>,
) -> Result<(), ConfigError> {
    fields
        .into_iter()
        .try_for_each(|(field, len)| mppi::error::ensure_dim(&format!("{} ({unit})", field.as_ref()), dim, len))
}

/// Weights must be finite and non-negative.
fn check_weight(name: &str, weight: f32) -> Result<(), ConfigError> {
    ensure_non_negative(&format!("{name}.weight"), weight)
}

/// A point must be finite.
fn check_point(field: &str, p: [f32; 2]) -> Result<(), ConfigError> {
    ensure(p.iter().all(|v| v.is_finite()), field, p, "must be finite")
}

/// Agent predictions must cover every costed point.
fn check_predictions(name: &str, agents: &AgentPredictions, points: usize) -> Result<(), SolveError> {
    if agents.is_empty() || agents.steps() >= points {
        Ok(())
    } else {
        Err(SolveError::Context {
            cost: name.into(),
            message: format!(
                "predictions cover {} steps, the horizon has {points} points",
                agents.steps()
            ),
        })
    }
}

#[cfg(test)]
pub(crate) mod test_util {
    use mppi::{Batch, ConfigError, Cost};

    /// The field (or the dimension) the error of `cost`'s `validate` or, against a model of
    /// `state_dim` and `control_dim`, of its `check_dims` names.
    pub fn named(cost: &dyn Cost, state_dim: usize, control_dim: usize) -> String {
        match cost
            .validate()
            .and_then(|()| cost.check_dims(state_dim, control_dim))
            .unwrap_err()
        {
            ConfigError::Invalid { field, .. } => field,
            ConfigError::Dimension { what, .. } => what,
            e => panic!("{e}"),
        }
    }

    /// Running cost of `cost` at `point` for single positions, finished.
    pub fn running_at(cost: &dyn Cost, point: usize, positions: &[[f32; 2]]) -> Vec<f32> {
        let n = positions.len();
        let mut state: Vec<f32> = positions.iter().map(|p| p[0]).collect();
        state.extend(positions.iter().map(|p| p[1]));
        state.extend(std::iter::repeat_n(0.0, n));
        let control = vec![0.0; 2 * n];
        let mut acc = vec![cost.initial(); n];
        cost.running(point, &Batch::new(&state, n), &Batch::new(&control, n), &mut acc);
        cost.finish(&mut acc);
        acc
    }
}
