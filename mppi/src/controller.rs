//! The MPPI controller: sample, evaluate, weight, update.

use crate::backend::{Backend, SerialBackend};
use crate::batch::Batch;
use crate::config::MppiConfig;
use crate::context::SolveContext;
use crate::error::{ConfigError, SolveError};
use crate::noise::{NoiseKey, NoiseLayout};
use crate::problem::Problem;
use crate::report::SolveReport;
use crate::rollout::{RolloutJob, Sampling, Workspace};

/// Weights below `exp(-WEIGHT_CUTOFF)` of the best are set to exactly zero: they change the
/// update by less than K * 1e-13 relative (below f32 resolution) and would otherwise put the
/// weighted sums on denormals and regenerate noise for nothing.
pub const WEIGHT_CUTOFF: f32 = 30.0;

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
    config: MppiConfig,
    problem: Problem,
    backend: B,
    layout: NoiseLayout,
    nominal: Vec<f32>,
    costs: Vec<f32>,
    weights: Vec<f32>,
    update: Vec<f64>,
    sample: Vec<f32>,
    solve_index: u64,
    report: SolveReport,
    replay: Workspace,
    replay_cost: [f32; 1],
    rollout_stride: usize,
}

impl<B: Backend> Controller<B> {
    /// Validates `config` against `problem` and allocates every buffer a solve needs.
    pub fn new(config: MppiConfig, problem: Problem, mut backend: B) -> Result<Self, ConfigError> {
        config.validate()?;
        problem.check(config.control_dim())?;
        let (k, t, nu) = (config.samples, config.horizon, config.control_dim());
        let nx = problem.dynamics().state_dim();
        let layout = NoiseLayout::new(k, t, nu).expect("validated");
        backend.prepare(&problem, k);
        let nominal = config.initial_control().repeat(t);
        let report = SolveReport::new(nx, nu, t, problem.costs().len());
        let replay = Workspace::new(&problem, 1);
        Ok(Self {
            layout,
            nominal,
            costs: vec![0.0; k],
            weights: vec![0.0; k],
            update: vec![0.0; t * nu],
            sample: vec![0.0; t * nu],
            solve_index: 0,
            report,
            replay,
            replay_cost: [0.0],
            rollout_stride: 0,
            config,
            problem,
            backend,
        })
    }

    /// The configuration.
    pub fn config(&self) -> &MppiConfig {
        &self.config
    }

    /// The problem (dynamics and costs).
    pub fn problem(&self) -> &Problem {
        &self.problem
    }

    /// The backend.
    pub fn backend(&self) -> &B {
        &self.backend
    }

    /// Names of the cost terms, in the order of [`SolveReport::best_terms`].
    pub fn cost_names(&self) -> impl Iterator<Item = &str> {
        self.problem.cost_names()
    }

    /// The nominal control sequence the next solve samples around (time-major).
    pub fn nominal(&self) -> &[f32] {
        &self.nominal
    }

    /// The cost of every rollout of the last solve (NaN or infinite ones included).
    pub fn rollout_costs(&self) -> &[f32] {
        &self.costs
    }

    /// The normalised weight of every rollout of the last solve.
    pub fn weights(&self) -> &[f32] {
        &self.weights
    }

    /// Replaces the nominal (e.g. with a safety-filtered command); length `horizon * channels`.
    pub fn set_nominal(&mut self, nominal: &[f32]) -> Result<(), ConfigError> {
        crate::error::ensure_dim("nominal length", self.nominal.len(), nominal.len())?;
        crate::error::ensure(
            nominal.iter().all(|u| u.is_finite()),
            "nominal",
            nominal,
            "must be finite",
        )?;
        self.nominal.copy_from_slice(nominal);
        Ok(())
    }

    /// Back to the initial nominal and solve index 0 (a new episode with the same seed).
    pub fn reset(&mut self) {
        self.nominal = self.config.initial_control().repeat(self.config.horizon);
        self.solve_index = 0;
    }

    /// Reseeds the noise and resets (see [`Controller::reset`]).
    pub fn reseed(&mut self, seed: u64) {
        self.config.seed = seed;
        self.reset();
    }

    /// Also record every `stride`-th sampled rollout in the report (0: none). Allocates once.
    pub fn record_rollouts(&mut self, stride: usize) {
        self.rollout_stride = stride;
        let count = if stride == 0 {
            0
        } else {
            self.config.samples.div_ceil(stride)
        };
        self.report.reserve_rollouts(count);
    }

    /// Offsets from the solve's time (s) at which the costs expect agent predictions: one per
    /// costed point, including [`MppiConfig::prediction_lead_steps`].
    pub fn prediction_offsets(&self) -> impl Iterator<Item = f32> + '_ {
        let c = &self.config;
        (0..c.horizon).map(move |t| c.rollout_points.offset(t, c.dt) + c.prediction_lead_steps as f32 * c.dt)
    }

    /// Absolute prediction times for a solve at time `now` (see [`Controller::prediction_offsets`]).
    pub fn prediction_times(&self, now: f32) -> impl Iterator<Item = f32> + '_ {
        self.prediction_offsets().map(move |o| now + o)
    }

    /// Runs one MPPI iteration from `ctx` and returns its report; the command to apply is
    /// [`SolveReport::command`]. On error the nominal is unchanged.
    pub fn solve(&mut self, ctx: &SolveContext<'_>) -> Result<&SolveReport, SolveError> {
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
        let points = self.config.horizon;
        for cost in self.problem.costs_mut() {
            cost.prepare(ctx, points)?;
        }
        let key = NoiseKey::new(self.config.seed, self.solve_index);
        self.solve_index += 1;
        let job = make_job(
            &self.config,
            &self.problem,
            &self.nominal,
            self.layout,
            ctx.state,
            Some(key),
        );
        self.backend.evaluate(&job, &mut self.costs);
        let stats = weigh(&self.costs, self.config.temperature, &mut self.weights)?;
        self.accumulate_update(ctx.state, key);
        self.report_samples(ctx.state, key, stats.best);
        self.apply_update();
        self.report_nominal(ctx.state, stats);
        if self.config.shift_nominal {
            let nu = self.config.control_dim();
            self.nominal.copy_within(nu.., 0);
        }
        Ok(&self.report)
    }

    /// `update = sum_k w_k clip(u_k)`, regenerating each weighted rollout's noise; the sum
    /// runs over rollouts in index order, so the result is independent of chunking.
    fn accumulate_update(&mut self, state: &[f32], key: NoiseKey) {
        let job = make_job(
            &self.config,
            &self.problem,
            &self.nominal,
            self.layout,
            state,
            Some(key),
        );
        self.update.fill(0.0);
        for (k, &w) in self.weights.iter().enumerate().filter(|(_, w)| **w > 0.0) {
            job.rollout_controls(k, &mut self.sample);
            for (u, &s) in self.update.iter_mut().zip(&self.sample) {
                *u += f64::from(w) * f64::from(s);
            }
        }
    }

    /// `nominal = clip(update / divisor)`.
    fn apply_update(&mut self) {
        let c = &self.config;
        let (nu, divisor) = (c.control_dim(), f64::from(c.update_divisor));
        for (i, (n, u)) in self.nominal.iter_mut().zip(&self.update).enumerate() {
            let ch = i % nu;
            *n = crate::math::clip((u / divisor) as f32, c.control_min[ch], c.control_max[ch]);
        }
    }

    /// Replays the best rollout (its cost terms) and the requested strided rollouts, around the
    /// nominal they were sampled from.
    fn report_samples(&mut self, state: &[f32], key: NoiseKey, best: usize) {
        let nx = state.len();
        let sampled = make_job(
            &self.config,
            &self.problem,
            &self.nominal,
            self.layout,
            state,
            Some(key),
        );
        let report = &mut self.report;
        sampled.evaluate(best, &mut self.replay, &mut self.replay_cost);
        for (i, v) in report.best_terms.iter_mut().enumerate() {
            *v = self.replay.term(i, 0, 1);
        }
        report.rollout_indices.clear();
        report.rollouts.clear();
        if self.rollout_stride > 0 {
            for k in (0..self.config.samples).step_by(self.rollout_stride) {
                report.rollout_indices.push(k);
                sampled.evaluate_observed(k, &mut self.replay, &mut self.replay_cost, |_, xs: &Batch<'_>| {
                    report.rollouts.extend((0..nx).map(|i| xs.get(i, 0)));
                });
            }
        }
    }

    /// Replays the new nominal (its trajectory and cost) and stores the solve's statistics.
    fn report_nominal(&mut self, state: &[f32], stats: WeightStats) {
        let nx = state.len();
        let report = &mut self.report;
        report.optimal.copy_from_slice(&self.nominal);
        let trajectory = &mut report.trajectory;
        trajectory.clear();
        make_job(&self.config, &self.problem, &self.nominal, self.layout, state, None).evaluate_observed(
            0,
            &mut self.replay,
            &mut self.replay_cost,
            |_, xs: &Batch<'_>| trajectory.extend((0..nx).map(|i| xs.get(i, 0))),
        );
        report.nominal_cost = self.replay_cost[0];
        report.solve_index = self.solve_index - 1;
        report.min_cost = stats.min;
        report.mean_cost = stats.mean;
        report.effective_sample_size = stats.ess;
        report.non_finite = stats.non_finite;
        report.best_rollout = stats.best;
        report.temperature = self.config.temperature;
    }
}

/// The rollout job of a solve: around `nominal` with `key`'s noise, or the nominal itself.
fn make_job<'a>(
    c: &'a MppiConfig,
    problem: &'a Problem,
    nominal: &'a [f32],
    layout: NoiseLayout,
    state: &'a [f32],
    key: Option<NoiseKey>,
) -> RolloutJob<'a> {
    RolloutJob {
        problem,
        state,
        nominal,
        sampling: key.map(|key| Sampling {
            key,
            layout,
            sigma: &c.noise_sigma,
        }),
        control_min: &c.control_min,
        control_max: &c.control_max,
        horizon: c.horizon,
        points: c.rollout_points,
        dt: c.dt,
    }
}

/// Summary of one solve's weights.
#[derive(Debug, Clone, Copy)]
struct WeightStats {
    best: usize,
    min: f32,
    mean: f32,
    ess: f32,
    non_finite: usize,
}

/// Normalised softmin weights `exp(-(S - min S) / lambda)`; non-finite costs get weight 0.
/// All reductions run in index order (deterministic).
fn weigh(costs: &[f32], temperature: f32, weights: &mut [f32]) -> Result<WeightStats, SolveError> {
    let mut best = usize::MAX;
    let mut min = f32::INFINITY;
    let mut sum = 0.0f64;
    let mut non_finite = 0;
    for (k, &c) in costs.iter().enumerate() {
        if !c.is_finite() {
            non_finite += 1;
        } else {
            sum += f64::from(c);
            if c < min || best == usize::MAX {
                min = c;
                best = k;
            }
        }
    }
    if best == usize::MAX {
        weights.fill(0.0);
        return Err(SolveError::AllNonFinite { samples: costs.len() });
    }
    let inv = 1.0 / temperature;
    for (w, &c) in weights.iter_mut().zip(costs) {
        // The best cost gets exp(0) even where 1 / temperature overflows (0 * inf is NaN).
        let arg = if c == min { 0.0 } else { (c - min) * inv };
        *w = if c.is_finite() && arg <= WEIGHT_CUTOFF {
            crate::math::exp(-arg)
        } else {
            0.0
        };
    }
    let total: f64 = weights.iter().map(|&w| f64::from(w)).sum();
    let mut sum_sq = 0.0f64;
    for w in weights.iter_mut() {
        let normalised = f64::from(*w) / total;
        sum_sq += normalised * normalised;
        *w = normalised as f32;
    }
    Ok(WeightStats {
        best,
        min,
        mean: (sum / (costs.len() - non_finite) as f64) as f32,
        ess: (1.0 / sum_sq) as f32,
        non_finite,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn weights_are_a_distribution_even_with_bad_costs() {
        let costs = [3.0, f32::NAN, 1.0, f32::INFINITY, 2.0, f32::NEG_INFINITY, 1.0e9];
        let mut w = [0.0; 7];
        let s = weigh(&costs, 1.0, &mut w).unwrap();
        assert_eq!(s.non_finite, 3);
        assert_eq!(s.best, 2);
        assert_eq!(s.min, 1.0);
        assert!(w.iter().all(|w| w.is_finite() && *w >= 0.0));
        assert!((w.iter().map(|&w| w as f64).sum::<f64>() - 1.0).abs() < 1e-6);
        assert_eq!([w[1], w[3], w[5], w[6]], [0.0; 4]);
        // Hand-computed: exp(-2), exp(0), exp(-1) normalised.
        let z = (-2f64).exp() + 1.0 + (-1f64).exp();
        assert!((w[0] as f64 - (-2f64).exp() / z).abs() < 1e-6);
        assert!((w[2] as f64 - 1.0 / z).abs() < 1e-6);
        let ess = 1.0 / (((-2f64).exp() / z).powi(2) + (1.0 / z).powi(2) + ((-1f64).exp() / z).powi(2));
        assert!((s.ess as f64 - ess).abs() < 1e-4);
    }

    #[test]
    fn all_non_finite_is_an_error() {
        let mut w = [0.0; 2];
        assert_eq!(
            weigh(&[f32::NAN, f32::INFINITY], 1.0, &mut w).unwrap_err(),
            SolveError::AllNonFinite { samples: 2 }
        );
    }

    #[test]
    fn equal_costs_give_uniform_weights() {
        let mut w = [0.0; 4];
        let s = weigh(&[5.0; 4], 10.0, &mut w).unwrap();
        assert_eq!(w, [0.25; 4]);
        assert!((s.ess - 4.0).abs() < 1e-5);
    }
}
