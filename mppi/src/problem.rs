//! A problem: one dynamics model and the cost terms of its rollouts.

use std::any::Any;
use std::sync::atomic::{AtomicU64, Ordering};

use crate::cost::Cost;
use crate::dynamics::Dynamics;
use crate::error::ConfigError;
use crate::handle::{Handle, Slot};

/// Identities of problems, so that a handle is only honoured by the problem that issued it.
static NEXT_PROBLEM: AtomicU64 = AtomicU64::new(0);

/// The dynamics and the cost terms that a controller optimises.
///
/// ```
/// use mppi::{FnCost, FnDynamics, Problem};
/// let model = FnDynamics::new("integrator", 1, 1, |x: &mut [f32], u: &[f32], dt| x[0] += u[0] * dt).unwrap();
/// let problem = Problem::new(model).with_cost(FnCost::new("to one", |x: &[f32], _, _| (x[0] - 1.0).powi(2)));
/// assert_eq!(problem.cost_names().collect::<Vec<_>>(), ["to one"]);
/// ```
pub struct Problem {
    id: u64,
    dynamics: Box<dyn Dynamics>,
    costs: Vec<Box<dyn Cost>>,
}

impl Problem {
    /// A problem with no cost terms yet.
    pub fn new(dynamics: impl Dynamics) -> Self {
        Self::from_boxed(Box::new(dynamics), Vec::new())
    }

    /// A problem from boxed parts (as built from specs).
    pub fn from_boxed(dynamics: Box<dyn Dynamics>, costs: Vec<Box<dyn Cost>>) -> Self {
        Self {
            id: NEXT_PROBLEM.fetch_add(1, Ordering::Relaxed),
            dynamics,
            costs,
        }
    }

    /// Adds a cost term.
    pub fn with_cost(mut self, cost: impl Cost) -> Self {
        self.costs.push(Box::new(cost));
        self
    }

    /// Adds a cost term and returns a handle to read and change it between solves (see
    /// [`crate::handle`]).
    pub fn add_cost<C: Cost>(&mut self, cost: C) -> Handle<C> {
        self.costs.push(Box::new(cost));
        Handle::new(self.id, Slot::Cost(self.costs.len() - 1))
    }

    /// Adds a boxed cost term.
    pub fn push_cost(&mut self, cost: Box<dyn Cost>) {
        self.costs.push(cost);
    }

    /// A handle to the first cost term named `name` whose type is `C` (e.g. a term built
    /// from a spec); `None` when there is none.
    pub fn cost_handle<C: Cost>(&self, name: &str) -> Option<Handle<C>> {
        let index = self
            .costs
            .iter()
            .position(|c| c.name() == name && (c.as_ref() as &dyn Any).is::<C>())?;
        Some(Handle::new(self.id, Slot::Cost(index)))
    }

    /// A handle to the dynamics when its type is `D`.
    pub fn dynamics_handle<D: Dynamics>(&self) -> Option<Handle<D>> {
        (self.dynamics.as_ref() as &dyn Any)
            .is::<D>()
            .then(|| Handle::new(self.id, Slot::Dynamics))
    }

    /// The part `handle` names; an error when the handle is another problem's, or when its
    /// part was replaced by one of another type ([`Problem::replace_dynamics`],
    /// [`Problem::replace_cost`]).
    pub fn part<T: Any>(&self, handle: Handle<T>) -> Result<&T, ConfigError> {
        self.check_owner(handle)?;
        let part: &dyn Any = match handle.slot {
            Slot::Dynamics => self.dynamics.as_ref(),
            Slot::Cost(i) => self.costs[i].as_ref(),
        };
        part.downcast_ref()
            .ok_or_else(|| ConfigError::invalid("handle", handle.slot, "its part was replaced by one of another type"))
    }

    /// Replaces the part `handle` names with `value` and returns the old one, once `value`
    /// passes its own checks and fits the model's dimensions (a changed model keeps them); on
    /// error the part is unchanged.
    pub fn set_part<T: Any>(&mut self, handle: Handle<T>, value: T) -> Result<T, ConfigError> {
        self.part(handle)?;
        self.swap_checked(handle.slot, value, |p| p.part_mut(handle))
    }

    /// Replaces the dynamics with `dynamics` (a model built from a spec, or of another type
    /// than the one a typed handle names) and returns the old one, once the new model passes
    /// its checks and keeps the state and control dimensions, which the costs and the
    /// controller's buffers were built for; on error the model is unchanged.
    pub fn replace_dynamics(&mut self, dynamics: Box<dyn Dynamics>) -> Result<Box<dyn Dynamics>, ConfigError> {
        self.swap_checked(Slot::Dynamics, dynamics, |p| &mut p.dynamics)
    }

    /// Replaces cost term `index` with `cost` (a term built from a spec, whose type a typed
    /// handle cannot name) and returns the old one, once `cost` passes its checks; on error
    /// the term is unchanged.
    pub fn replace_cost(&mut self, index: usize, cost: Box<dyn Cost>) -> Result<Box<dyn Cost>, ConfigError> {
        let count = self.costs.len();
        crate::error::ensure(
            index < count,
            "cost index",
            index,
            &format!("the problem has {count} cost terms"),
        )?;
        self.swap_checked(Slot::Cost(index), cost, |p| &mut p.costs[index])
    }

    /// Puts `value` at `place` (the part in `slot`) and returns what was there, once the
    /// changed part passes its checks; otherwise puts the old value back.
    fn swap_checked<T>(&mut self, slot: Slot, value: T, place: impl Fn(&mut Self) -> &mut T) -> Result<T, ConfigError> {
        let dims = self.dims();
        let old = std::mem::replace(place(self), value);
        match self.check_slot(slot, dims) {
            Ok(()) => Ok(old),
            Err(e) => {
                *place(self) = old;
                Err(e)
            }
        }
    }

    fn part_mut<T: Any>(&mut self, handle: Handle<T>) -> &mut T {
        let part: &mut dyn Any = match handle.slot {
            Slot::Dynamics => self.dynamics.as_mut(),
            Slot::Cost(i) => self.costs[i].as_mut(),
        };
        part.downcast_mut().expect("set_part checks the handle's type first")
    }

    fn check_owner<T>(&self, handle: Handle<T>) -> Result<(), ConfigError> {
        crate::error::ensure(
            handle.problem == self.id,
            "handle",
            handle.slot,
            "was issued by another problem",
        )
    }

    fn dims(&self) -> (usize, usize) {
        (self.dynamics.state_dim(), self.dynamics.control_dim())
    }

    /// Checks the part in `slot` after a change; `dims` are the model's dimensions before it.
    fn check_slot(&self, slot: Slot, dims: (usize, usize)) -> Result<(), ConfigError> {
        match slot {
            Slot::Cost(i) => {
                self.costs[i].validate()?;
                self.costs[i].check_dims(dims.0, dims.1)
            }
            Slot::Dynamics => {
                self.dynamics.validate()?;
                crate::error::ensure(
                    self.dims() == dims,
                    "dynamics",
                    self.dims(),
                    "a changed model must keep its state and control dimensions",
                )
            }
        }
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
        let (nx, nu) = self.dims();
        crate::error::ensure_dim(
            &format!("control channels of {} vs config", self.dynamics.name()),
            nu,
            control_dim,
        )?;
        crate::error::ensure(nx > 0, "dynamics.state_dim", nx, "must be at least 1")?;
        self.costs.iter().try_for_each(|c| c.check_dims(nx, nu))
    }
}
