//! What a user writes: the dynamics model and the cost terms ([`Dynamics`], [`Cost`], per
//! sample or in the lane form), the [`Problem`] that holds them, typed [`Handle`]s to change
//! them between solves, and the specs that build them from config files.
//!
//! # Batches
//!
//! Structure-of-arrays views of a chunk of rollouts.
//!
//! A batch of `len` rollouts with `dim` components stores component `i` of every rollout in
//! one contiguous slice, `data[i * len..(i + 1) * len]`, so that a loop over rollouts reads
//! contiguous memory and vectorises.
//!
//! ```
//! use mppi::{Batch, BatchMut};
//! let mut data = vec![1.0, 2.0, /* x of 2 rollouts */ 10.0, 20.0 /* y */];
//! let mut batch = BatchMut::new(&mut data, 2);
//! let [x, y] = batch.columns_mut();
//! for (x, y) in x.iter_mut().zip(y.iter()) {
//!     *x += y;
//! }
//! assert_eq!(Batch::new(&data, 2).column(0), &[11.0, 22.0]);
//! ```
//!
//! # Handles
//!
//! Typed handles to the parts of a [`Problem`], to read and change them between solves (a new goal, a new weight, a new map).
//!
//! [`Problem::add_cost`] returns a [`Handle`] to the added term;
//! [`Problem::cost_handle`] and
//! [`Problem::dynamics_handle`] find one for parts built from
//! specs. With it, [`Controller::part`](crate::Controller::part) reads the part and
//! [`Controller::set_part`](crate::Controller::set_part) or
//! [`Controller::update_part`](crate::Controller::update_part) change it: the new value is
//! validated (its own checks and its dimensions against the model) and rejected, leaving the
//! old one in place, when it fails. The next solve uses it, on every backend.
//!
//! ```
//! use mppi::{Controller, FnDynamics, MppiConfig, Problem, SerialBackend, SolveContext};
//! # use mppi::{Batch, Cost, ConfigError};
//! # #[derive(Clone)]
//! # struct Goal { x: f32, weight: f32 }
//! # impl Cost for Goal {
//! #     fn name(&self) -> &str { "goal" }
//! #     fn validate(&self) -> Result<(), ConfigError> { mppi::error::ensure_non_negative("goal.weight", self.weight) }
//! #     fn running(&self, _: usize, x: &Batch<'_>, _: &Batch<'_>, acc: &mut [f32]) {
//! #         for (a, &p) in acc.iter_mut().zip(x.column(0)) { *a += self.weight * (p - self.x).powi(2); }
//! #     }
//! # }
//! let model = FnDynamics::new("integrator", 1, 1, |x: &mut [f32], u: &[f32], dt| x[0] += u[0] * dt).unwrap();
//! let mut problem = Problem::new(model);
//! let goal = problem.add_cost(Goal { x: 1.0, weight: 1.0 });
//! let config = MppiConfig { temperature: 0.1, ..MppiConfig::for_bounds(&[-1.0], &[1.0]) };
//! let mut ctrl = Controller::new(config, problem, SerialBackend::default()).unwrap();
//! assert!(ctrl.command(&[0.0]).unwrap()[0] > 0.0);
//! // Move the goal behind the robot: within a few solves the command reverses.
//! ctrl.update_part(goal, |g| g.x = -1.0).unwrap();
//! let reversed = (0..10).map(|_| ctrl.command(&[0.0]).unwrap()[0]).last().unwrap();
//! assert!(reversed < 0.0, "{reversed}");
//! // A bad value is an error naming the field, and the part keeps its old value.
//! assert!(ctrl.update_part(goal, |g| g.weight = -1.0).is_err());
//! assert_eq!(ctrl.part(goal).unwrap().weight, 1.0);
//! ```
//!
//! # The lane form
//!
//! Models and costs written once over [`Real`](crate::Real) and run [`LANES`](crate::math::LANES) rollouts at a time.
//!
//! A user type implements [`RealDynamics`] or [`RealCost`] with one method generic over the
//! number type; [`LaneDynamics`] and [`LaneCost`] make it a batched [`Dynamics`] or [`Cost`].
//! They run the method on [`Lanes`](crate::math::Lanes) inside [`crate::vectorize!`] (the widest instruction set
//! the CPU has, chosen at run time); the last group of a chunk is padded with copies of its
//! last rollout, whose results are dropped. Each lane's arithmetic depends on that lane alone,
//! so results are bit-identical for any chunk size and thread count, and equal to the method
//! run on `f32` for one rollout (see [`crate::math`]).
//!
//! Mark the generic method `#[inline(always)]`: it must be compiled inside the library's
//! vector wrapper to use the wide instructions.
//!
//! ```
//! use mppi::step_single;
//! use mppi::math::Real;
//! use mppi::problem::{LaneDynamics, RealDynamics};
//! /// A damped pendulum: state (angle, rate), control torque.
//! struct Pendulum;
//! impl RealDynamics for Pendulum {
//!     fn name(&self) -> &str {
//!         "pendulum"
//!     }
//!     fn state_dim(&self) -> usize {
//!         2
//!     }
//!     fn control_dim(&self) -> usize {
//!         1
//!     }
//!     #[inline(always)]
//!     fn step<R: Real>(&self, x: &mut [R], u: &[R], dt: R) {
//!         x[1] += (u[0] - x[0].sin() * 9.81 - x[1] * 0.1) * dt;
//!         x[0] += x[1] * dt;
//!     }
//! }
//! let model = LaneDynamics::new(Pendulum).unwrap();
//! let mut x = [0.0, 0.0];
//! step_single(&model, &mut x, &[1.0], 0.1);
//! assert!((x[0] - 0.01).abs() < 1e-6 && (x[1] - 0.1).abs() < 1e-6, "{x:?}");
//! ```
//!
//! # Specs
//!
//! Serialisable specs that build the runtime parts, so config files name parts by `kind`.
//!
//! The runtime traits ([`Dynamics`], [`Cost`], and `mppi_predictors::Predictor`) stay free of
//! serde. A spec is a plain config struct; registering it with `#[typetag::serde(name =
//! "...")]` makes its `kind` usable in any config file, also from a user's own crate (which
//! the deserialising binary must reference, e.g. `use my_costs as _;`, or the linker drops it).

mod batch;
mod context;
mod cost;
mod dynamics;
mod handle;
mod lanewise;
mod spec;

pub use batch::{Batch, BatchMut};
pub use context::SolveContext;
pub use cost::{Cost, FnCost};
pub use dynamics::{Dynamics, FnDynamics, MAX_SAMPLE_DIM, step_single};
pub use handle::Handle;
pub(crate) use handle::Slot;
pub use lanewise::{LaneCost, LaneDynamics, RealCost, RealDynamics, step_lanes};
pub use spec::{BUILT_IN_COST_KINDS, BUILT_IN_DYNAMICS_KINDS, CostSpec, DynamicsSpec, ProblemSpec};

use std::any::Any;
use std::sync::atomic::{AtomicU64, Ordering};

use crate::error::ConfigError;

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
    /// [`crate::problem`]).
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
