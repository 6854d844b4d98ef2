//! Models and costs written once over [`Real`] and run [`LANES`] rollouts at a time.

use crate::error::{ConfigError, ensure};
use crate::math::{LANES, Lanes, Real};
use crate::problem::Cost;
use crate::problem::{Batch, BatchMut};
use crate::problem::{Dynamics, MAX_SAMPLE_DIM};

/// A discrete-time model written once for any [`Real`]; run it with [`LaneDynamics`].
pub trait RealDynamics: Send + Sync + 'static {
    /// A short name for reports and errors.
    fn name(&self) -> &str;
    /// Number of state components (1 to [`MAX_SAMPLE_DIM`]).
    fn state_dim(&self) -> usize;
    /// Number of control components (1 to [`MAX_SAMPLE_DIM`]).
    fn control_dim(&self) -> usize;
    /// Checks the model's own parameters, as [`Dynamics::validate`] does: when the controller
    /// is built and when the model is changed through its [`Handle`](crate::Handle).
    fn validate(&self) -> Result<(), ConfigError> {
        Ok(())
    }
    /// Advances `x` by `dt` under `u`, for one rollout (`f32`) or several ([`Lanes`]).
    fn step<R: Real>(&self, x: &mut [R], u: &[R], dt: R);
}

/// A cost term written once for any [`Real`]: the sum over costed points of
/// [`RealCost::running`] plus [`RealCost::terminal`]; run it with [`LaneCost`].
pub trait RealCost: Send + Sync + 'static {
    /// A short name for reports.
    fn name(&self) -> &str;
    /// Checks the term's own parameters, as [`Cost::validate`] does: when the controller is
    /// built and when the term is changed through its [`Handle`](crate::Handle).
    fn validate(&self) -> Result<(), ConfigError> {
        Ok(())
    }
    /// Checks the term against the model's dimensions when the controller is built.
    fn check_dims(&self, _state_dim: usize, _control_dim: usize) -> Result<(), ConfigError> {
        Ok(())
    }
    /// The cost of state `x` under control `u` at costed point `point`.
    fn running<R: Real>(&self, x: &[R], u: &[R], point: usize) -> R;
    /// The cost of the final state; none by default.
    fn terminal<R: Real>(&self, _x: &[R]) -> R {
        R::from(0.0)
    }
}

/// Calls `group(rw, a, b, stride, k)` for rollouts `k..k + LANES` of a chunk of `n` rollouts
/// whose columns (component-major, `stride` rollouts each) are `rw` (read and written), `a` and
/// `b` (read): first for every whole group in place, then once for the rest on copies padded
/// with their last rollout, of which only the real rollouts are written back. `CAP` bounds the
/// components of each (the padded copies are cleared per call).
#[inline(always)]
fn for_each_group<const CAP: usize>(
    n: usize,
    rw: &mut [f32],
    a: &[f32],
    b: &[f32],
    mut group: impl FnMut(&mut [f32], &[f32], &[f32], usize, usize),
) {
    let whole = n - n % LANES;
    for k in (0..whole).step_by(LANES) {
        group(rw, a, b, n, k);
    }
    if whole < n {
        let mut padded = [[[0.0f32; LANES]; CAP]; 3];
        let [prw, pa, pb] = padded.each_mut().map(|p| p.as_flattened_mut());
        let (lrw, la, lb) = (pad(rw, n, whole, prw), pad(a, n, whole, pa), pad(b, n, whole, pb));
        group(&mut prw[..lrw], &pa[..la], &pb[..lb], LANES, 0);
        for (column, lanes) in rw.chunks_exact_mut(n).zip(prw.chunks_exact(LANES)) {
            column[whole..].copy_from_slice(&lanes[..n - whole]);
        }
    }
}

/// Copies rollouts `from..n` of every column of `columns` (`n` rollouts each) into `out`,
/// [`LANES`] per column, padded with copies of the last; returns the number of values written.
fn pad(columns: &[f32], n: usize, from: usize, out: &mut [f32]) -> usize {
    for (column, lanes) in columns.chunks_exact(n).zip(out.chunks_exact_mut(LANES)) {
        lanes.copy_from_slice(&Lanes::load_padded(&column[from..]).0);
    }
    columns.len() / n * LANES
}

/// The lanes of rollouts `k..k + LANES` of every column of `columns` (`stride` rollouts each)
/// into `out`.
#[inline(always)]
fn load(out: &mut [Lanes], columns: &[f32], stride: usize, k: usize) {
    for (i, v) in out.iter_mut().enumerate() {
        *v = Lanes::load(&columns[i * stride + k..]);
    }
}

/// Steps a chunk of `n` rollouts. The dimensions come from the model, where they are usually
/// constants, so that the buffers below live in registers. The buffers hold `CAP` components.
#[inline(always)]
fn step_chunk<M: RealDynamics, const CAP: usize>(model: &M, state: &mut [f32], control: &[f32], n: usize, dt: f32) {
    let (nx, nu) = (model.state_dim(), model.control_dim());
    let (mut x, mut u) = ([Lanes::splat(0.0); CAP], [Lanes::splat(0.0); CAP]);
    for_each_group::<CAP>(
        n,
        state,
        control,
        &[],
        #[inline(always)]
        |state, control, _, stride, k| {
            load(&mut x[..nx], state, stride, k);
            load(&mut u[..nu], control, stride, k);
            model.step(&mut x[..nx], &u[..nu], Lanes::splat(dt));
            for (i, v) in x[..nx].iter().enumerate() {
                v.store(&mut state[i * stride + k..]);
            }
        },
    );
}

/// Which part of a [`RealCost`] a pass evaluates.
#[derive(Clone, Copy)]
enum Part {
    /// [`RealCost::running`] at this costed point.
    Running(usize),
    /// [`RealCost::terminal`].
    Terminal,
}

/// Adds the cost `part` of `model` to `acc` for a chunk of `acc.len()` rollouts. The buffers
/// hold `CAP` components.
#[inline(always)]
fn accumulate_chunk<M: RealCost, const CAP: usize>(
    model: &M,
    part: Part,
    state: &[f32],
    control: &[f32],
    acc: &mut [f32],
) {
    let n = acc.len();
    let (nx, nu) = (state.len() / n, control.len() / n);
    let (mut x, mut u) = ([Lanes::splat(0.0); CAP], [Lanes::splat(0.0); CAP]);
    for_each_group::<CAP>(
        n,
        acc,
        state,
        control,
        #[inline(always)]
        |acc, state, control, stride, k| {
            load(&mut x[..nx], state, stride, k);
            load(&mut u[..nu], control, stride, k);
            let cost = match part {
                Part::Running(point) => model.running(&x[..nx], &u[..nu], point),
                Part::Terminal => model.terminal(&x[..nx]),
            };
            (Lanes::load(&acc[k..]) + cost).store(&mut acc[k..]);
        },
    );
}

/// Components a model's or cost's buffers hold when the model is small: clearing 32 components
/// of lanes per call (and of padded copies on a ragged chunk, such as the one-rollout replays of
/// every solve) would cost more than a small model's arithmetic.
const SMALL: usize = 4;

/// [`accumulate_chunk`] with buffers sized to the chunk's dimensions.
#[inline(always)]
fn accumulate<M: RealCost>(model: &M, part: Part, state: &[f32], control: &[f32], acc: &mut [f32]) {
    if state.len().max(control.len()) <= SMALL * acc.len() {
        accumulate_chunk::<M, SMALL>(model, part, state, control, acc);
    } else {
        accumulate_chunk::<M, MAX_SAMPLE_DIM>(model, part, state, control, acc);
    }
}

/// A [`RealDynamics`] model as a batched [`Dynamics`].
///
/// It is `Clone` when the model is, so a [`Handle`](crate::Handle) to it changes the model
/// between solves with [`Controller::update_part`](crate::Controller::update_part) and
/// [`LaneDynamics::model_mut`], validated ([`RealDynamics::validate`], the dimensions kept) and
/// refused, the model unchanged, as a built-in model is (see [`crate::problem`]).
#[derive(Clone)]
pub struct LaneDynamics<M> {
    model: M,
}

impl<M: RealDynamics> LaneDynamics<M> {
    /// Wraps `model`; its dimensions must be in `1..=MAX_SAMPLE_DIM`.
    pub fn new(model: M) -> Result<Self, ConfigError> {
        check_lane_dims(&model)?;
        Ok(Self { model })
    }

    /// The wrapped model.
    pub fn model(&self) -> &M {
        &self.model
    }

    /// The wrapped model, to change (on a copy, through a handle: see [`LaneDynamics`]).
    pub fn model_mut(&mut self) -> &mut M {
        &mut self.model
    }
}

/// A lane-form model's dimensions must fit the buffers of [`MAX_SAMPLE_DIM`] components.
fn check_lane_dims(model: &impl RealDynamics) -> Result<(), ConfigError> {
    for (field, dim) in [
        ("dynamics.state_dim", model.state_dim()),
        ("dynamics.control_dim", model.control_dim()),
    ] {
        ensure(dim > 0 && dim <= MAX_SAMPLE_DIM, field, dim, "must be in 1..=32")?;
    }
    Ok(())
}

impl<M: RealDynamics> Dynamics for LaneDynamics<M> {
    fn name(&self) -> &str {
        self.model.name()
    }

    fn state_dim(&self) -> usize {
        self.model.state_dim()
    }

    fn control_dim(&self) -> usize {
        self.model.control_dim()
    }

    fn validate(&self) -> Result<(), ConfigError> {
        check_lane_dims(&self.model)?;
        self.model.validate()
    }

    fn step(&self, state: &mut BatchMut<'_>, control: &Batch<'_>, dt: f32) {
        step_lanes(&self.model, state, control, dt);
    }
}

/// Steps every rollout of a chunk with `model`, [`LANES`] rollouts at a time: what
/// [`LaneDynamics`] does, for a type that implements [`Dynamics`] itself and keeps its
/// equations in a [`RealDynamics`] (the built-in models of `mppi-dynamics` do).
///
/// ```
/// use mppi::math::Real;
/// use mppi::problem::{RealDynamics, step_lanes};
/// use mppi::{Batch, BatchMut, Dynamics, step_single};
/// /// x' = x + u dt, written once.
/// struct Equations;
/// impl RealDynamics for Equations {
///     fn name(&self) -> &str { "integrator" }
///     fn state_dim(&self) -> usize { 1 }
///     fn control_dim(&self) -> usize { 1 }
///     #[inline(always)]
///     fn step<R: Real>(&self, x: &mut [R], u: &[R], dt: R) { x[0] += u[0] * dt; }
/// }
/// /// The model users see, with its own `Dynamics` impl (a GPU form, say).
/// struct Integrator;
/// impl Dynamics for Integrator {
///     fn name(&self) -> &str { "integrator" }
///     fn state_dim(&self) -> usize { 1 }
///     fn control_dim(&self) -> usize { 1 }
///     fn step(&self, state: &mut BatchMut<'_>, control: &Batch<'_>, dt: f32) {
///         step_lanes(&Equations, state, control, dt);
///     }
/// }
/// let mut x = [1.0];
/// step_single(&Integrator, &mut x, &[2.0], 0.5);
/// assert_eq!(x, [2.0]);
/// ```
pub fn step_lanes<M: RealDynamics>(model: &M, state: &mut BatchMut<'_>, control: &Batch<'_>, dt: f32) {
    let n = state.len();
    let (state, control) = (state.as_mut_slice(), control.as_slice());
    if model.state_dim().max(model.control_dim()) <= SMALL {
        crate::vectorize!(step_chunk::<M, SMALL>(model, state, control, n, dt));
    } else {
        crate::vectorize!(step_chunk::<M, MAX_SAMPLE_DIM>(model, state, control, n, dt));
    }
}

/// A [`RealCost`] term as a batched [`Cost`].
///
/// It is `Clone` when the term is, so the [`Handle`](crate::Handle) that
/// [`Problem::add_cost`](crate::Problem::add_cost) returns changes the term between solves with
/// [`Controller::update_part`](crate::Controller::update_part) and [`LaneCost::model_mut`],
/// validated ([`RealCost::validate`], [`RealCost::check_dims`]) and refused, the term
/// unchanged, as a built-in term is.
///
/// ```
/// use mppi::math::Real;
/// use mppi::problem::{LaneCost, RealCost};
/// use mppi::{ConfigError, Controller, FnDynamics, MppiConfig, Problem, SerialBackend};
/// /// Squared distance of the first state component to `goal`.
/// #[derive(Clone)]
/// struct ToGoal {
///     goal: f32,
/// }
/// impl RealCost for ToGoal {
///     fn name(&self) -> &str {
///         "to goal"
///     }
///     fn validate(&self) -> Result<(), ConfigError> {
///         mppi::error::ensure_finite("to_goal.goal", self.goal)
///     }
///     #[inline(always)]
///     fn running<R: Real>(&self, x: &[R], _u: &[R], _point: usize) -> R {
///         (x[0] - self.goal) * (x[0] - self.goal)
///     }
/// }
/// let model = FnDynamics::new("integrator", 1, 1, |x: &mut [f32], u: &[f32], dt| x[0] += u[0] * dt).unwrap();
/// let mut problem = Problem::new(model);
/// let goal = problem.add_cost(LaneCost::new(ToGoal { goal: 1.0 }));
/// let config = MppiConfig { temperature: 0.1, ..MppiConfig::for_bounds(&[-1.0], &[1.0]) };
/// let mut ctrl = Controller::new(config, problem, SerialBackend::default()).unwrap();
/// ctrl.update_part(goal, |c| c.model_mut().goal = -1.0).unwrap();
/// assert!(ctrl.update_part(goal, |c| c.model_mut().goal = f32::NAN).is_err());
/// assert_eq!(ctrl.part(goal).unwrap().model().goal, -1.0);
/// ```
#[derive(Clone)]
pub struct LaneCost<M> {
    model: M,
}

impl<M: RealCost> LaneCost<M> {
    /// Wraps `model`.
    pub fn new(model: M) -> Self {
        Self { model }
    }

    /// The wrapped term.
    pub fn model(&self) -> &M {
        &self.model
    }

    /// The wrapped term, to change (on a copy, through a handle: see [`LaneCost`]).
    pub fn model_mut(&mut self) -> &mut M {
        &mut self.model
    }
}

impl<M: RealCost> Cost for LaneCost<M> {
    fn name(&self) -> &str {
        self.model.name()
    }

    fn validate(&self) -> Result<(), ConfigError> {
        self.model.validate()
    }

    fn check_dims(&self, state_dim: usize, control_dim: usize) -> Result<(), ConfigError> {
        ensure(
            state_dim <= MAX_SAMPLE_DIM && control_dim <= MAX_SAMPLE_DIM,
            "cost.dims",
            (state_dim, control_dim),
            "lane-wise costs support at most 32 components",
        )?;
        self.model.check_dims(state_dim, control_dim)
    }

    fn running(&self, point: usize, state: &Batch<'_>, control: &Batch<'_>, acc: &mut [f32]) {
        let (state, control) = (state.as_slice(), control.as_slice());
        crate::vectorize!(accumulate(&self.model, Part::Running(point), state, control, acc));
    }

    fn terminal(&self, state: &Batch<'_>, acc: &mut [f32]) {
        crate::vectorize!(accumulate(&self.model, Part::Terminal, state.as_slice(), &[], acc));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    struct Spread(usize, usize);

    impl RealDynamics for Spread {
        fn name(&self) -> &str {
            "sized"
        }
        fn state_dim(&self) -> usize {
            self.0
        }
        fn control_dim(&self) -> usize {
            self.1
        }
        fn step<R: Real>(&self, x: &mut [R], u: &[R], dt: R) {
            for v in x.iter_mut() {
                *v += u[0] * dt;
            }
        }
    }

    impl RealCost for Spread {
        fn name(&self) -> &str {
            "sized"
        }
        fn running<R: Real>(&self, x: &[R], _u: &[R], point: usize) -> R {
            x[self.0 - 1] * point as f32
        }
        fn terminal<R: Real>(&self, x: &[R]) -> R {
            x[0] * 100.0
        }
    }

    #[test]
    fn dimensions_outside_the_buffers_are_rejected_by_name() {
        let field = |d: Spread| LaneDynamics::new(d).err().and_then(|e| e.field().map(str::to_owned));
        assert_eq!(field(Spread(0, 1)).as_deref(), Some("dynamics.state_dim"));
        assert_eq!(field(Spread(2, 33)).as_deref(), Some("dynamics.control_dim"));
        assert!(LaneDynamics::new(Spread(32, 32)).is_ok());
        let cost = LaneCost::new(Spread(1, 1));
        assert_eq!(cost.check_dims(33, 1).unwrap_err().field(), Some("cost.dims"));
        assert!(cost.check_dims(32, 32).is_ok());
    }

    /// A wide model (buffers of 32 components) over a ragged chunk: running and terminal costs
    /// are added to what the accumulators held, rollout by rollout.
    #[test]
    fn cost_adds_running_and_terminal_to_each_accumulator() {
        let (nx, n) = (9, 21);
        let state: Vec<f32> = (0..nx * n).map(|i| i as f32).collect();
        let control = vec![0.5; n];
        let mut acc = vec![1.0; n];
        let cost = LaneCost::new(Spread(nx, 1));
        let xs = Batch::new(&state, n);
        cost.running(3, &xs, &Batch::new(&control, n), &mut acc);
        cost.terminal(&xs, &mut acc);
        for (k, a) in acc.iter().enumerate() {
            assert_eq!(*a, 1.0 + 3.0 * xs.get(nx - 1, k) + 100.0 * xs.get(0, k), "rollout {k}");
        }
    }

    #[test]
    fn step_moves_every_rollout_of_a_ragged_chunk() {
        let (nx, n) = (3, 35);
        let mut state: Vec<f32> = (0..nx * n).map(|i| i as f32).collect();
        let control: Vec<f32> = (0..n).map(|k| k as f32).collect();
        let before = state.clone();
        let model = LaneDynamics::new(Spread(nx, 1)).unwrap();
        model.step(&mut BatchMut::new(&mut state, n), &Batch::new(&control, n), 0.5);
        for (i, (a, b)) in state.iter().zip(&before).enumerate() {
            assert_eq!(*a, b + 0.5 * control[i % n], "value {i}");
        }
    }
}
