//! Serialisable specs that build the runtime parts, so config files name parts by `kind`.

use std::fmt::Debug;

use serde::{Deserialize, Deserializer, Serialize};

use crate::error::ConfigError;
use crate::problem::Cost;
use crate::problem::Dynamics;
use crate::problem::Problem;

/// Config of a cost term, tagged by `kind`.
#[typetag::serde(tag = "kind")]
pub trait CostSpec: Debug + Send + Sync {
    /// Validates the config and builds the cost.
    fn build(&self) -> Result<Box<dyn Cost>, ConfigError>;
}

/// Config of a dynamics model, tagged by `kind`.
#[typetag::serde(tag = "kind")]
pub trait DynamicsSpec: Debug + Send + Sync {
    /// Validates the config and builds the model.
    fn build(&self) -> Result<Box<dyn Dynamics>, ConfigError>;
}

/// The cost kinds `mppi-costs` registers: a [`ProblemSpec`] naming one in a binary that does
/// not link that crate is an error that says so and gives the line to add. `mppi-tests` checks
/// the list against the crate's registry (`tests/tests/kinds_linked.rs`).
pub const BUILT_IN_COST_KINDS: &[&str] = &[
    "agent_clearance",
    "control_effort",
    "control_rate",
    "control_tracking",
    "costmap",
    "fixed_obstacles",
    "goal_distance",
    "navigation",
    "path_deviation",
    "pgif",
    "predicted_clearance",
    "state_limits",
    "state_tracking",
    "static_obstacles",
    "terminal_goal",
];

/// The dynamics kinds `mppi-dynamics` registers (see [`BUILT_IN_COST_KINDS`]).
pub const BUILT_IN_DYNAMICS_KINDS: &[&str] = &[
    "cart_pole",
    "double_integrator",
    "kinematic_bicycle",
    "pendulum",
    "unicycle",
    "with_control_change",
];

/// A whole problem as a config: a dynamics spec and a list of cost specs.
///
/// Each `kind` is looked up among the kinds registered in the binary (typetag registers them
/// at link time, from the crates the binary links). A built-in kind from a crate the binary
/// does not link is an error that names the crate and the line to add
/// (`mppi_costs::link();`, `mppi_dynamics::link();`); an unknown kind where none of its sort
/// is registered names both the built-in crate and one's own; a misspelt kind keeps the
/// parser's message, which lists the registered kinds.
///
/// ```
/// use mppi::ProblemSpec;
/// // This doctest links neither mppi-costs nor mppi-dynamics.
/// let err = toml::from_str::<ProblemSpec>("dynamics = { kind = \"unicycle\" }\ncosts = []").unwrap_err();
/// assert!(err.to_string().contains("add `mppi_dynamics::link();`"), "{err}");
/// ```
#[derive(Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ProblemSpec {
    /// The dynamics model.
    #[serde(deserialize_with = "read_dynamics")]
    pub dynamics: Box<dyn DynamicsSpec>,
    /// The cost terms, in order.
    #[serde(deserialize_with = "read_costs")]
    pub costs: Vec<Box<dyn CostSpec>>,
}

impl ProblemSpec {
    /// Builds every part; the error names the first bad one.
    pub fn build(&self) -> Result<Problem, ConfigError> {
        let dynamics = self.dynamics.build()?;
        let costs = self.costs.iter().map(|c| c.build()).collect::<Result<_, _>>()?;
        Ok(Problem::from_boxed(dynamics, costs))
    }
}

/// A sort of part read by `kind`, and where its built-in kinds live.
trait Kinds {
    /// The sort, as the error names it.
    const PART: &'static str;
    /// The crate that registers the built-in kinds.
    const CRATE: &'static str;
    /// The built-in kinds.
    const BUILT_IN: &'static [&'static str];
}

impl Kinds for Box<dyn CostSpec> {
    const PART: &'static str = "cost";
    const CRATE: &'static str = "mppi_costs";
    const BUILT_IN: &'static [&'static str] = BUILT_IN_COST_KINDS;
}

impl Kinds for Box<dyn DynamicsSpec> {
    const PART: &'static str = "dynamics";
    const CRATE: &'static str = "mppi_dynamics";
    const BUILT_IN: &'static [&'static str] = BUILT_IN_DYNAMICS_KINDS;
}

/// A part read with [`with_link_hint`] on its error.
struct Hinted<T>(T);

impl<'de, T: Deserialize<'de> + Kinds> Deserialize<'de> for Hinted<T> {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        T::deserialize(deserializer).map(Hinted).map_err(with_link_hint::<T, _>)
    }
}

fn read_dynamics<'de, D: Deserializer<'de>>(deserializer: D) -> Result<Box<dyn DynamicsSpec>, D::Error> {
    Hinted::deserialize(deserializer).map(|h| h.0)
}

fn read_costs<'de, D: Deserializer<'de>>(deserializer: D) -> Result<Vec<Box<dyn CostSpec>>, D::Error> {
    let costs: Vec<Hinted<_>> = Vec::deserialize(deserializer)?;
    Ok(costs.into_iter().map(|h| h.0).collect())
}

/// `error` with the cause and the fix added when it is typetag's unknown-variant error (serde's
/// wording) for a kind that a crate the binary does not link would register; unchanged
/// otherwise.
fn with_link_hint<K: Kinds, E: serde::de::Error>(error: E) -> E {
    let message = error.to_string();
    let Some(kind) = message
        .split_once("unknown variant `")
        .and_then(|(_, rest)| rest.split_once('`'))
        .map(|(kind, _)| kind)
    else {
        return error;
    };
    let (part, krate) = (K::PART, K::CRATE);
    let link = format!("add `{krate}::link();` to the program (or `use {krate} as _;`)");
    if K::BUILT_IN.contains(&kind) {
        E::custom(format!(
            "unknown {part} kind `{kind}`: it is built into {krate}, which this binary does not link; {link}"
        ))
    } else if message.contains("there are no variants") {
        E::custom(format!(
            "unknown {part} kind `{kind}`: this binary registers no {part} kinds; for the built-in ones {link}, \
             for your own reference the crate that defines them"
        ))
    } else {
        error
    }
}
