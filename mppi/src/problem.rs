//! A problem: one dynamics model and the cost terms of its rollouts.

use crate::cost::Cost;
use crate::dynamics::Dynamics;
use crate::error::ConfigError;

/// The dynamics and the cost terms that a controller optimises.
///
/// ```
/// use mppi::{FnCost, FnDynamics, Problem};
/// let model = FnDynamics::new("integrator", 1, 1, |x: &mut [f32], u: &[f32], dt| x[0] += u[0] * dt).unwrap();
/// let problem = Problem::new(model).with_cost(FnCost::new("to one", |x: &[f32], _, _| (x[0] - 1.0).powi(2)));
/// assert_eq!(problem.cost_names().collect::<Vec<_>>(), ["to one"]);
/// ```
pub struct Problem {
    dynamics: Box<dyn Dynamics>,
    costs: Vec<Box<dyn Cost>>,
}

impl Problem {
    /// A problem with no cost terms yet.
    pub fn new(dynamics: impl Dynamics + 'static) -> Self {
        Self::from_boxed(Box::new(dynamics), Vec::new())
    }

    /// A problem from boxed parts (as built from specs).
    pub fn from_boxed(dynamics: Box<dyn Dynamics>, costs: Vec<Box<dyn Cost>>) -> Self {
        Self { dynamics, costs }
    }

    /// Adds a cost term.
    pub fn with_cost(mut self, cost: impl Cost + 'static) -> Self {
        self.costs.push(Box::new(cost));
        self
    }

    /// Adds a boxed cost term.
    pub fn push_cost(&mut self, cost: Box<dyn Cost>) {
        self.costs.push(cost);
    }

    /// The dynamics model.
    pub fn dynamics(&self) -> &dyn Dynamics {
        self.dynamics.as_ref()
    }

    /// The cost terms, in evaluation order.
    pub fn costs(&self) -> &[Box<dyn Cost>] {
        &self.costs
    }

    /// Mutable cost terms (for per-solve preparation).
    pub fn costs_mut(&mut self) -> &mut [Box<dyn Cost>] {
        &mut self.costs
    }

    /// Names of the cost terms, in order.
    pub fn cost_names(&self) -> impl Iterator<Item = &str> {
        self.costs.iter().map(|c| c.name())
    }

    /// Validates every part's parameters ([`Dynamics::validate`], [`Cost::validate`]) and
    /// checks every cost against the model's dimensions and `control_dim`.
    pub fn check(&self, control_dim: usize) -> Result<(), ConfigError> {
        self.dynamics.validate()?;
        self.costs.iter().try_for_each(|c| c.validate())?;
        let (nx, nu) = (self.dynamics.state_dim(), self.dynamics.control_dim());
        crate::error::ensure_dim(
            &format!("control channels of {} vs config", self.dynamics.name()),
            nu,
            control_dim,
        )?;
        crate::error::ensure(nx > 0, "dynamics.state_dim", nx, "must be at least 1")?;
        self.costs.iter().try_for_each(|c| c.check_dims(nx, nu))
    }
}
