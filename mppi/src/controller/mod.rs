//! The MPPI controller (sample, evaluate, weight, update), what a solve reports, and the
//! memory ceilings checked before anything is allocated.

pub(crate) mod limits;
mod report;

pub use limits::{DEFAULT_CEILING, default_ceiling, solve_bytes};
pub use report::{SolveLog, SolveReport};

use std::any::Any;
use std::time::{Duration, Instant};

use crate::config::{MppiConfig, SamplingPlan};
use crate::error::{ConfigError, SolveError};
use crate::kernel::{Backend, SerialBackend};
use crate::kernel::{RolloutJob, Sampling, Workspace};
use crate::problem::Batch;
use crate::problem::Cost;
use crate::problem::Dynamics;
use crate::problem::Handle;
use crate::problem::Problem;
use crate::problem::SolveContext;
use crate::sampling::NoiseShape;
use crate::sampling::SplineNominal;
use crate::sampling::{NoiseKey, NoiseLayout};
use crate::update::Smoother;
use crate::update::{SpreadFit, UpdateRule};
use crate::update::{WeightStats, weigh};

/// An MPPI controller over a [`Problem`], evaluating rollouts with backend `B`.
///
/// ```
/// use mppi::{Controller, FnCost, FnDynamics, MppiConfig, Problem, SerialBackend, SolveContext};
/// // Drive a 1-D integrator from 0 to 1.
/// let model = FnDynamics::new("integrator", 1, 1, |x: &mut [f32], u: &[f32], dt| x[0] += u[0] * dt).unwrap();
/// let problem = Problem::new(model).with_cost(FnCost::new("to one", |x: &[f32], _, _| (x[0] - 1.0).powi(2)));
/// let mut config = MppiConfig::for_bounds(&[-1.0], &[1.0]);
/// config.temperature = 0.1;
/// let mut ctrl = Controller::new(config, problem, SerialBackend::default()).unwrap();
/// let mut x = [0.0f32];
/// for _ in 0..30 {
///     let u = ctrl.solve(&SolveContext::new(0.0, &x)).unwrap().command()[0];
///     x[0] += u * 0.1;
/// }
/// assert!((x[0] - 1.0).abs() < 0.1, "x = {}", x[0]);
/// ```
pub struct Controller<B: Backend = SerialBackend> {
    plan: Plan,
    problem: Problem,
    backend: B,
    /// Every rollout's total cost (all terms), of the last iteration.
    rollout_totals: Vec<f32>,
    weights: Vec<f32>,
    /// Scratch of the CEM's elite selection.
    order: Vec<usize>,
    update: Vec<f64>,
    sample: Vec<f32>,
    /// The nominal before the current solve, restored if it fails.
    nominal_before_solve: Vec<f32>,
    smoother: Option<Smoother>,
    solve_index: u64,
    /// Time (s) of the next [`Controller::command`]: dt per command since built or reset.
    clock: f32,
    /// Noise draws so far (one per iteration); keys the noise.
    draw_index: u64,
    report: SolveReport,
    replay: Workspace,
    replay_cost: [f32; 1],
    /// The nominal's replayed trajectory, swapped into the report once it is finite.
    trajectory: Vec<f32>,
    rollout_stride: usize,
}

/// The config and what the controller derives from it, plus the nominal: everything a
/// rollout job borrows, and the nominal's knots.
struct Plan {
    config: MppiConfig,
    layout: NoiseLayout,
    shape: NoiseShape,
    /// The update rule (the config's, or one given with `Controller::with_update_rule`).
    rule: Box<dyn UpdateRule>,
    /// Per-channel scale of the noise: the rule's refit spread (CEM's), ones for the others.
    spread: Vec<f32>,
    nominal: Vec<f32>,
    /// The command applied last (the initial control before the first solve).
    applied: Vec<f32>,
    /// `gamma Sigma^-1 u_t` per step, refreshed before each evaluation.
    control_cost_gradient: Vec<f32>,
    /// `None`: the nominal is per step.
    knots: Option<NominalKnots>,
}

/// The nominal's knots when it is a spline (`noise_knots.nominal`, see
/// [`crate::sampling`]).
struct NominalKnots {
    spline: SplineNominal,
    /// The knots (time-major, `N x channels`) whose clipped spline is the nominal.
    values: Vec<f32>,
    /// The knots before the current solve, restored if it fails.
    before_solve: Vec<f32>,
    /// Scratch of the shift.
    scratch: Vec<f32>,
}

impl Plan {
    /// The rollout job around the nominal with `key`'s noise, or of the nominal itself.
    fn job<'a>(&'a self, problem: &'a Problem, state: &'a [f32], key: Option<NoiseKey>) -> RolloutJob<'a> {
        let c = &self.config;
        RolloutJob {
            problem,
            state,
            nominal: &self.nominal,
            previous_command: &self.applied,
            sampling: key.map(|key| Sampling {
                key,
                layout: self.layout,
                shape: &self.shape,
                spread: &self.spread,
                nominal_first: self.rule.samples_nominal(),
            }),
            control_cost: (c.update.control_cost_weight > 0.0 && key.is_some())
                .then_some(&self.control_cost_gradient[..]),
            control_min: &c.control_min,
            control_max: &c.control_max,
            horizon: c.horizon,
            points: c.quirks.rollout_points,
            dt: c.dt,
        }
    }

    /// Clips the nominal to the control bounds.
    fn clip_nominal(&mut self) {
        let c = &self.config;
        let nu = c.control_dim();
        for (i, n) in self.nominal.iter_mut().enumerate() {
            *n = crate::math::clip(*n, c.control_min[i % nu], c.control_max[i % nu]);
        }
    }

    /// On knots, the nominal's least-squares knots and the nominal re-expanded from them;
    /// nothing per step.
    fn project_nominal(&mut self) {
        if let Some(k) = self.knots.as_mut() {
            k.spline.project(&self.nominal, &mut k.values);
            self.expand_knots();
        }
    }

    /// On knots, `nominal = clip(W knots)`; nothing per step.
    fn expand_knots(&mut self) {
        if let Some(k) = &self.knots {
            k.spline.expand(&k.values, &mut self.nominal);
            self.clip_nominal();
        }
    }

    /// The warm-start shift: one step, the last control repeated; on knots, the spline
    /// re-sampled one step later.
    fn shift_nominal(&mut self) {
        match self.knots.as_mut() {
            None => {
                let nu = self.config.control_dim();
                self.nominal.copy_within(nu.., 0);
            }
            Some(k) => {
                k.spline.shift(&mut k.values, &mut k.scratch);
                self.expand_knots();
            }
        }
    }

    fn refresh_control_cost_gradient(&mut self) {
        let (nu, gamma) = (self.config.control_dim(), self.config.update.control_cost_weight);
        if gamma == 0.0 {
            return;
        }
        for (g, u) in self
            .control_cost_gradient
            .chunks_exact_mut(nu)
            .zip(self.nominal.chunks_exact(nu))
        {
            for (i, gi) in g.iter_mut().enumerate() {
                *gi = gamma * (0..nu).map(|j| self.shape.precision(i, j) * u[j]).sum::<f32>();
            }
        }
    }
}

impl<B: Backend> Controller<B> {
    /// Validates `config` against `problem` and allocates every buffer a solve needs.
    pub fn new(config: MppiConfig, problem: Problem, mut backend: B) -> Result<Self, ConfigError> {
        // Against the model first, so a wrong count names its own field.
        let model = problem.dynamics();
        config.check_channels(model.control_dim(), model.name())?;
        let SamplingPlan { layout, shape, spline } = config.sampling_plan()?;
        problem.check(config.control_dim())?;
        crate::controller::limits::check(&config, &problem)?;
        let (k, t, nu) = (config.samples, config.horizon, config.control_dim());
        let nx = problem.dynamics().state_dim();
        backend.prepare(&problem, k, t)?;
        let initial = config.initial_control();
        let smoother = config.update.smoothing.map(|sg| Smoother::new(sg, &initial, t));
        let nominal = initial.repeat(t);
        let knots = spline.map(|spline| {
            let values = initial.repeat(spline.count());
            NominalKnots {
                spline,
                before_solve: values.clone(),
                scratch: values.clone(),
                values,
            }
        });
        Ok(Self {
            rollout_totals: vec![0.0; k],
            weights: vec![0.0; k],
            order: Vec::with_capacity(k),
            update: vec![0.0; t * nu],
            sample: vec![0.0; t * nu],
            nominal_before_solve: nominal.clone(),
            smoother,
            solve_index: 0,
            clock: 0.0,
            draw_index: 0,
            report: SolveReport::new(nx, nu, t, problem.costs().len()),
            replay: Workspace::new(&problem, 1),
            replay_cost: [0.0],
            trajectory: Vec::with_capacity(t * nx),
            rollout_stride: 0,
            plan: Plan {
                rule: config.update.rule.build(),
                layout,
                shape,
                spread: vec![1.0; nu],
                nominal,
                applied: initial,
                control_cost_gradient: vec![0.0; t * nu],
                knots,
                config,
            },
            problem,
            backend,
        })
    }

    /// The controller with an update rule of one's own in place of the config's
    /// `update_rule` (which [`Controller::config`] still shows), checked against the config.
    /// See [`UpdateRule`] for an example.
    pub fn with_update_rule(mut self, rule: impl UpdateRule + 'static) -> Result<Self, ConfigError> {
        rule.check(&self.plan.config)?;
        self.plan.rule = Box::new(rule);
        self.plan.spread.fill(1.0);
        Ok(self)
    }

    /// Sets the softmin temperature lambda of the next solves (with an adaptive temperature,
    /// the value it starts from); a bad value is an error naming `temperature`, and the old one
    /// stays. K, T and the other sizes have no setter: they size the buffers, so a change is a
    /// new controller.
    pub fn set_temperature(&mut self, temperature: f32) -> Result<(), ConfigError> {
        self.reconfigure(|c| c.temperature = temperature)
    }

    /// Sets the noise's standard deviation per channel for the next solves. With a full
    /// covariance configured it is refused (sigma is the covariance's diagonal then).
    pub fn set_noise_sigma(&mut self, sigma: &[f32]) -> Result<(), ConfigError> {
        crate::error::ensure_dim("noise_sigma length", self.plan.config.control_dim(), sigma.len())?;
        let covariance = self.plan.config.noise.covariance.is_some();
        crate::error::ensure(
            !covariance,
            "noise_sigma",
            sigma,
            "follows noise_covariance, which is set",
        )?;
        self.reconfigure(|c| c.noise.sigma = sigma.to_vec())
    }

    /// Sets the control bounds of the next solves; the nominal (on knots, its spline) is
    /// clipped to them at once.
    pub fn set_control_bounds(&mut self, min: &[f32], max: &[f32]) -> Result<(), ConfigError> {
        let nu = self.plan.config.control_dim();
        crate::error::ensure_dim("control_min length", nu, min.len())?;
        crate::error::ensure_dim("control_max length", nu, max.len())?;
        self.reconfigure(|c| {
            c.control_min = min.to_vec();
            c.control_max = max.to_vec();
        })?;
        self.plan.clip_nominal();
        self.plan.project_nominal();
        Ok(())
    }

    /// Applies `change` to a copy of the config and takes it, with its noise shape, once it
    /// validates; otherwise nothing changes.
    fn reconfigure(&mut self, change: impl FnOnce(&mut MppiConfig)) -> Result<(), ConfigError> {
        let mut config = self.plan.config.clone();
        change(&mut config);
        self.plan.shape = config.sampling_plan()?.shape;
        self.plan.config = config;
        Ok(())
    }

    /// The configuration.
    pub fn config(&self) -> &MppiConfig {
        &self.plan.config
    }

    /// The problem (dynamics and costs).
    pub fn problem(&self) -> &Problem {
        &self.problem
    }

    /// The part `handle` names (see [`crate::problem`]).
    pub fn part<T: Any>(&self, handle: Handle<T>) -> Result<&T, ConfigError> {
        self.problem.part(handle)
    }

    /// Replaces the part `handle` names with `value` for the next solves and returns the old
    /// one; `value` is validated first, and on any error (a check, or the backend refusing
    /// it) the part is unchanged.
    pub fn set_part<T: Any>(&mut self, handle: Handle<T>, value: T) -> Result<T, ConfigError> {
        let old = self.problem.set_part(handle, value)?;
        self.tell_backend(old, |problem, old| problem.set_part(handle, old))
    }

    /// Changes the part `handle` names with `change` (applied to a copy, which replaces the
    /// part once validated, as in [`Controller::set_part`]).
    pub fn update_part<T: Any + Clone>(
        &mut self,
        handle: Handle<T>,
        change: impl FnOnce(&mut T),
    ) -> Result<(), ConfigError> {
        let mut value = self.part(handle)?.clone();
        change(&mut value);
        self.set_part(handle, value).map(drop)
    }

    /// Replaces cost term `index` with `cost` for the next solves (the untyped path, for terms
    /// built from specs) and returns the old one; validated and undone on error as in
    /// [`Controller::set_part`].
    pub fn replace_cost(&mut self, index: usize, cost: Box<dyn Cost>) -> Result<Box<dyn Cost>, ConfigError> {
        let old = self.problem.replace_cost(index, cost)?;
        self.tell_backend(old, |problem, old| problem.replace_cost(index, old))
    }

    /// Replaces the dynamics with `dynamics` for the next solves (the untyped path, for models
    /// built from specs or of another type) and returns the old one; the new model must keep
    /// the state and control dimensions, and is validated and undone on error as in
    /// [`Controller::set_part`].
    pub fn replace_dynamics(&mut self, dynamics: Box<dyn Dynamics>) -> Result<Box<dyn Dynamics>, ConfigError> {
        let old = self.problem.replace_dynamics(dynamics)?;
        self.tell_backend(old, |problem, old| problem.replace_dynamics(old))
    }

    /// Tells the backend a part changed, returning the part it replaced (`old`); when the
    /// backend refuses the change, `undo` puts `old` back.
    fn tell_backend<T>(
        &mut self,
        old: T,
        undo: impl FnOnce(&mut Problem, T) -> Result<T, ConfigError>,
    ) -> Result<T, ConfigError> {
        match self.backend.parts_changed(&self.problem) {
            Ok(()) => Ok(old),
            Err(e) => {
                undo(&mut self.problem, old)?;
                Err(e)
            }
        }
    }

    /// The backend.
    pub fn backend(&self) -> &B {
        &self.backend
    }

    /// Names of the cost terms, in the order of [`SolveReport::best_terms`].
    pub fn cost_names(&self) -> impl Iterator<Item = &str> {
        self.problem.cost_names()
    }

    /// The last solve's report (e.g. its [`SolveReport::degenerate`] flag after a
    /// [`Controller::command`]).
    pub fn report(&self) -> &SolveReport {
        &self.report
    }

    /// The nominal control sequence the next solve samples around (time-major); on knots
    /// (`noise_knots.nominal`), the spline through [`Controller::knots`] at every step,
    /// clipped to the control bounds.
    pub fn nominal(&self) -> &[f32] {
        &self.plan.nominal
    }

    /// The nominal's knots (time-major, `N x channels`) when it is a spline
    /// (`noise_knots.nominal`, see [`crate::sampling`]); `None` when it is per step.
    pub fn knots(&self) -> Option<&[f32]> {
        self.plan.knots.as_ref().map(|k| &k.values[..])
    }

    /// The cost of every rollout of the last solve's last iteration (non-finite ones included).
    pub fn rollout_costs(&self) -> &[f32] {
        &self.rollout_totals
    }

    /// The per-channel scale of the noise the next iteration samples with: the CEM's refit
    /// spread (see [`crate::update`]), ones for the other rules.
    pub fn spread(&self) -> &[f32] {
        &self.plan.spread
    }

    /// The normalised weight of every rollout of the last solve's last iteration.
    pub fn weights(&self) -> &[f32] {
        &self.weights
    }

    /// Replaces the nominal (e.g. with a safety-filtered command); length `horizon * channels`.
    /// On knots the nominal becomes the clipped spline through `nominal`'s least-squares knots.
    pub fn set_nominal(&mut self, nominal: &[f32]) -> Result<(), ConfigError> {
        copy_finite("nominal", nominal, &mut self.plan.nominal)?;
        self.plan.project_nominal();
        Ok(())
    }

    /// Tells the next solve which command was applied last, when it is not the one the last
    /// solve returned (a safety filter changed it, or the robot stopped): the change of the
    /// control that costs such as `ControlRate` price at the first step is taken from it (see
    /// [`Batch::previous`]). Each solve sets it to its own command; before the first, and after
    /// [`Controller::reset`], it is the initial control. Length `channels`, finite.
    ///
    /// ```
    /// use mppi::{Controller, FnCost, FnDynamics, MppiConfig, Problem, SerialBackend};
    /// let model = FnDynamics::new("integrator", 1, 1, |x: &mut [f32], u: &[f32], dt| x[0] += u[0] * dt).unwrap();
    /// let problem = Problem::new(model).with_cost(FnCost::new("to one", |x: &[f32], _, _| (x[0] - 1.0).powi(2)));
    /// let mut ctrl = Controller::new(MppiConfig::for_bounds(&[-1.0], &[1.0]), problem, SerialBackend::default()).unwrap();
    /// ctrl.set_applied_command(&[0.25]).unwrap();
    /// assert!(ctrl.set_applied_command(&[0.25, 0.0]).is_err(), "one channel");
    /// ```
    pub fn set_applied_command(&mut self, command: &[f32]) -> Result<(), ConfigError> {
        copy_finite("applied command", command, &mut self.plan.applied)
    }

    /// Back to the initial nominal (on knots, every knot the initial control) and solve index 0
    /// (a new episode with the same seed).
    pub fn reset(&mut self) {
        let initial = self.plan.config.initial_control();
        self.plan.nominal = initial.repeat(self.plan.config.horizon);
        if let Some(k) = self.plan.knots.as_mut() {
            k.values = initial.repeat(k.spline.count());
        }
        self.plan.spread.fill(1.0);
        if let Some(s) = self.smoother.as_mut() {
            s.reset(&initial);
        }
        self.plan.applied = initial;
        self.solve_index = 0;
        self.clock = 0.0;
        self.draw_index = 0;
    }

    /// Reseeds the noise and resets (see [`Controller::reset`]).
    pub fn reseed(&mut self, seed: u64) {
        self.plan.config.seed = seed;
        self.reset();
    }

    /// Also record every `stride`-th sampled rollout in the report (0: none). Allocates once.
    pub fn record_rollouts(&mut self, stride: usize) {
        self.rollout_stride = stride;
        let count = if stride == 0 {
            0
        } else {
            self.plan.config.samples.div_ceil(stride)
        };
        self.report.reserve_rollouts(count);
    }

    /// Offsets from the solve's time (s) at which the costs expect agent predictions: one per
    /// costed point, including [`ReferenceQuirks::prediction_lead_steps`](crate::ReferenceQuirks::prediction_lead_steps).
    pub fn prediction_offsets(&self) -> impl Iterator<Item = f32> + '_ {
        let c = &self.plan.config;
        (0..c.horizon)
            .map(move |t| c.quirks.rollout_points.offset(t, c.dt) + c.quirks.prediction_lead_steps as f32 * c.dt)
    }

    /// Absolute prediction times for a solve at time `now` (see [`Controller::prediction_offsets`]).
    pub fn prediction_times(&self, now: f32) -> impl Iterator<Item = f32> + '_ {
        self.prediction_offsets().map(move |o| now + o)
    }

    /// The short path: solves from `state` with no other agents at the controller's own clock
    /// (0 after [`Controller::new`] or [`Controller::reset`], then `dt` later per call) and
    /// returns the control to apply for `dt`. [`Controller::solve`] gives the whole report.
    ///
    /// ```
    /// use mppi::{Controller, FnCost, FnDynamics, MppiConfig, Problem, SerialBackend};
    /// let model = FnDynamics::new("integrator", 1, 1, |x: &mut [f32], u: &[f32], dt| x[0] += u[0] * dt).unwrap();
    /// let problem = Problem::new(model).with_cost(FnCost::new("to one", |x: &[f32], _, _| (x[0] - 1.0).powi(2)));
    /// let config = MppiConfig { temperature: 0.1, ..MppiConfig::for_bounds(&[-1.0], &[1.0]) };
    /// let mut ctrl = Controller::new(config, problem, SerialBackend::default()).unwrap();
    /// let mut x = [0.0f32];
    /// for _ in 0..30 {
    ///     x[0] += ctrl.command(&x).unwrap()[0] * 0.1;
    /// }
    /// assert!((x[0] - 1.0).abs() < 0.1, "x = {}", x[0]);
    /// ```
    pub fn command(&mut self, state: &[f32]) -> Result<&[f32], SolveError> {
        let time = self.clock;
        self.clock += self.plan.config.dt;
        Ok(self.solve(&SolveContext::new(time, state))?.command())
    }

    /// Runs one solve (`iterations` MPPI iterations, fewer if the time budget runs out) from
    /// `ctx` and returns its report; the command to apply is [`SolveReport::command`]. On
    /// error the nominal is unchanged.
    pub fn solve(&mut self, ctx: &SolveContext<'_>) -> Result<&SolveReport, SolveError> {
        let started = Instant::now();
        let nx = self.problem.dynamics().state_dim();
        if ctx.state.len() != nx {
            return Err(SolveError::State(format!(
                "{} components, the model has {nx}",
                ctx.state.len()
            )));
        }
        if !ctx.state.iter().all(|x| x.is_finite()) {
            return Err(SolveError::State(format!("not finite: {:?}", ctx.state)));
        }
        if !ctx.time.is_finite() {
            return Err(SolveError::Input {
                input: "time".into(),
                message: format!("{} is not finite", ctx.time),
            });
        }
        ctx.agents.check_finite()?;
        let c = &self.plan.config;
        let (iterations, adaptive, temperature) = (c.iterations, c.update.adaptive_temperature, c.temperature);
        let deadline = c
            .time_budget_ms
            .map(|ms| started + Duration::from_secs_f64(f64::from(ms) / 1e3));
        for cost in self.problem.costs_mut() {
            cost.prepare(ctx, c.horizon)?;
        }
        self.nominal_before_solve.copy_from_slice(&self.plan.nominal);
        if let Some(k) = self.plan.knots.as_mut() {
            k.before_solve.copy_from_slice(&k.values);
        }
        let mut done = 0;
        let stats = loop {
            let key =
                NoiseKey::new(self.plan.config.seed, self.draw_index).with_generator(self.plan.config.noise.generator);
            self.draw_index += 1;
            self.plan.refresh_control_cost_gradient();
            let evaluated = self.backend.evaluate(
                &self.plan.job(&self.problem, ctx.state, Some(key)),
                &mut self.rollout_totals,
            );
            if let Err(e) = evaluated {
                self.restore_nominal();
                return Err(e);
            }
            let stats = match weigh(&self.rollout_totals, temperature, adaptive, &mut self.weights) {
                Ok(stats) => WeightStats {
                    ess: self
                        .plan
                        .rule
                        .weigh(&self.rollout_totals, &stats, &mut self.order, &mut self.weights),
                    ..stats
                },
                Err(e) => {
                    self.restore_nominal();
                    return Err(e);
                }
            };
            self.accumulate_update(ctx.state, key);
            done += 1;
            let last = done == iterations || deadline.is_some_and(|d| Instant::now() >= d);
            if last {
                self.report_samples(ctx.state, key, stats.best);
            }
            self.refit_spread(ctx.state, key);
            self.apply_update();
            if last {
                break stats;
            }
        };
        if let Err(e) = self.report_nominal(ctx.state, stats) {
            self.restore_nominal();
            return Err(e);
        }
        self.report.iterations = done;
        self.report.deadline_hit = done < iterations;
        self.solve_index += 1;
        if let Some(s) = self.smoother.as_mut() {
            s.push_command(self.report.command());
        }
        self.plan.applied.copy_from_slice(self.report.command());
        if self.plan.config.shift_nominal {
            self.plan.shift_nominal();
        }
        Ok(&self.report)
    }

    /// Puts back the nominal and its knots of before the solve.
    fn restore_nominal(&mut self) {
        self.plan.nominal.copy_from_slice(&self.nominal_before_solve);
        if let Some(k) = self.plan.knots.as_mut() {
            k.values.copy_from_slice(&k.before_solve);
        }
    }

    /// `update = sum_k w_k clip(u_k)`, from the backend's stored controls or else by
    /// regenerating each weighted rollout's noise; the sum runs over rollouts in index order,
    /// so the result is independent of chunking and of the path taken.
    fn accumulate_update(&mut self, state: &[f32], key: NoiseKey) {
        self.update.fill(0.0);
        if self.backend.accumulate_weighted(&self.weights, &mut self.update) {
            return;
        }
        let job = self.plan.job(&self.problem, state, Some(key));
        for (k, &w) in self.weights.iter().enumerate().filter(|(_, w)| **w > 0.0) {
            job.rollout_controls(k, &mut self.sample);
            for (u, &s) in self.update.iter_mut().zip(&self.sample) {
                *u += f64::from(w) * f64::from(s);
            }
        }
    }

    /// The rule's noise spread for the next iteration, from this one's weighted rollouts
    /// (which sampled around the current nominal and spread).
    fn refit_spread(&mut self, state: &[f32], key: NoiseKey) {
        let nu = self.plan.spread.len();
        let mut spread = [0.0f32; crate::sampling::MAX_CHANNELS];
        spread[..nu].copy_from_slice(&self.plan.spread);
        let job = self.plan.job(&self.problem, state, Some(key));
        let mut controls = |k: usize, out: &mut [f32]| job.rollout_controls(k, out);
        let mut fit = SpreadFit {
            weights: &self.weights,
            mean: &self.update,
            sigma: &self.plan.config.noise.sigma,
            controls: &mut controls,
            sample: &mut self.sample,
        };
        self.plan.rule.refit_spread(&mut fit, &mut spread[..nu]);
        self.plan.spread.copy_from_slice(&spread[..nu]);
    }

    /// `nominal = clip(update / divisor)`, then smoothed and clipped if configured, then on
    /// knots projected onto them and re-expanded.
    fn apply_update(&mut self) {
        let divisor = f64::from(self.plan.config.quirks.update_divisor);
        for (n, u) in self.plan.nominal.iter_mut().zip(&self.update) {
            *n = (u / divisor) as f32;
        }
        self.plan.clip_nominal();
        if let Some(s) = self.smoother.as_mut() {
            s.apply(&mut self.plan.nominal);
            self.plan.clip_nominal();
        }
        self.plan.project_nominal();
    }

    /// Replays the best rollout (its cost terms) and the requested strided rollouts, around the
    /// nominal they were sampled from.
    fn report_samples(&mut self, state: &[f32], key: NoiseKey, best: usize) {
        let nx = state.len();
        let sampled = self.plan.job(&self.problem, state, Some(key));
        let report = &mut self.report;
        sampled.evaluate(best, &mut self.replay, &mut self.replay_cost);
        for (i, v) in report.best_terms.iter_mut().enumerate() {
            *v = self.replay.term(i, 0, 1);
        }
        report.control_cost = self.replay.control_cost(0);
        report.rollout_indices.clear();
        report.rollouts.clear();
        if self.rollout_stride > 0 {
            for k in (0..self.plan.config.samples).step_by(self.rollout_stride) {
                report.rollout_indices.push(k);
                sampled.evaluate_observed(k, &mut self.replay, &mut self.replay_cost, |_, xs: &Batch<'_>| {
                    report.rollouts.extend((0..nx).map(|i| xs.get(i, 0)));
                });
            }
        }
    }

    /// Replays the new nominal (its trajectory and cost) and stores the solve's statistics;
    /// fails, leaving the report's trajectory as it was, when the replay is not finite.
    fn report_nominal(&mut self, state: &[f32], stats: WeightStats) -> Result<(), SolveError> {
        let nx = state.len();
        let trajectory = &mut self.trajectory;
        trajectory.clear();
        self.plan.job(&self.problem, state, None).evaluate_observed(
            0,
            &mut self.replay,
            &mut self.replay_cost,
            |_, xs: &Batch<'_>| trajectory.extend((0..nx).map(|i| xs.get(i, 0))),
        );
        // The kernel makes the cost NaN when a state or control is not.
        let cost = self.replay_cost[0];
        if !cost.is_finite() {
            return Err(SolveError::NonFiniteNominal { cost });
        }
        let report = &mut self.report;
        std::mem::swap(&mut report.trajectory, &mut self.trajectory);
        report.optimal.copy_from_slice(&self.plan.nominal);
        report.nominal_cost = cost;
        report.solve_index = self.solve_index;
        report.min_cost = stats.min;
        report.mean_cost = stats.mean;
        report.effective_sample_size = stats.ess;
        report.degenerate = stats.ess < SolveReport::degenerate_below(self.plan.config.samples);
        report.non_finite = stats.non_finite;
        report.best_rollout = stats.best;
        report.temperature = stats.temperature;
        Ok(())
    }
}

/// Copies `values` into `to` when they are as many and all finite; otherwise an error naming
/// `what` (its length as `"<what> length"`), `to` unchanged.
fn copy_finite(what: &str, values: &[f32], to: &mut [f32]) -> Result<(), ConfigError> {
    if to.len() != values.len() {
        return crate::error::ensure_dim(&format!("{what} length"), to.len(), values.len());
    }
    crate::error::ensure(values.iter().all(|u| u.is_finite()), what, values, "must be finite")?;
    to.copy_from_slice(values);
    Ok(())
}
