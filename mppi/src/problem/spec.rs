//! Serialisable specs that build the runtime parts, so config files name parts by `kind`.

use std::fmt::Debug;

use serde::{Deserialize, Serialize};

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

/// A whole problem as a config: a dynamics spec and a list of cost specs.
#[derive(Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ProblemSpec {
    /// The dynamics model.
    pub dynamics: Box<dyn DynamicsSpec>,
    /// The cost terms, in order.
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
