//! Typed handles to the parts of a [`Problem`](crate::Problem), to read and change them
//! between solves (a new goal, a new weight, a new map).

use std::fmt;
use std::marker::PhantomData;

/// Where in a problem a part sits.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Slot {
    /// The dynamics model.
    Dynamics,
    /// The cost term at this index.
    Cost(usize),
}

/// A typed handle to one part (the dynamics or a cost term) of one [`Problem`](crate::Problem).
///
/// It is `Copy` and holds no borrow: keep it beside the controller that owns the problem. A
/// handle used with another problem's controller is an error, not a silent change of the
/// wrong part.
pub struct Handle<T> {
    pub(crate) problem: u64,
    pub(crate) slot: Slot,
    part: PhantomData<fn() -> T>,
}

impl<T> Handle<T> {
    pub(crate) fn new(problem: u64, slot: Slot) -> Self {
        Self {
            problem,
            slot,
            part: PhantomData,
        }
    }

    /// The cost term's index (its place in [`SolveReport::best_terms`](crate::SolveReport));
    /// `None` for the dynamics.
    pub fn cost_index(&self) -> Option<usize> {
        match self.slot {
            Slot::Cost(i) => Some(i),
            Slot::Dynamics => None,
        }
    }
}

impl<T> Clone for Handle<T> {
    fn clone(&self) -> Self {
        *self
    }
}

impl<T> Copy for Handle<T> {}

impl<T> PartialEq for Handle<T> {
    fn eq(&self, other: &Self) -> bool {
        (self.problem, self.slot) == (other.problem, other.slot)
    }
}

impl<T> Eq for Handle<T> {}

impl<T> fmt::Debug for Handle<T> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Handle")
            .field("type", &std::any::type_name::<T>())
            .field("problem", &self.problem)
            .field("slot", &self.slot)
            .finish()
    }
}
