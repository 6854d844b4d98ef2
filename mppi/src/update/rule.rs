//! The update-rule contract: how a solve's rollout costs become the update's weights.

use std::fmt;

use crate::config::MppiConfig;
use crate::error::ConfigError;
use crate::update::WeightStats;

/// How a solve's rollout costs become the weights `w_k` of the update
/// `U' = sum_k w_k clip(U + eps_k)`, and what the rule carries to the next iteration (a noise
/// spread). The controller computes the softmin weights first (they give the statistics of
/// every report); a rule may keep them ([`Mppi`](crate::update::Mppi)) or replace them.
///
/// The three built-in rules are chosen by config ([`UpdateRuleSpec`](crate::update::UpdateRuleSpec));
/// a rule of one's own plugs in with [`Controller::with_update_rule`](crate::Controller::with_update_rule):
///
/// ```
/// use mppi::update::{UpdateRule, WeightStats};
/// use mppi::{Controller, FnCost, FnDynamics, MppiConfig, Problem, SerialBackend};
/// /// Equal weights on the best half of the rollouts.
/// #[derive(Debug)]
/// struct BestHalf;
/// impl UpdateRule for BestHalf {
///     fn weigh(&self, costs: &[f32], _: &WeightStats, order: &mut Vec<usize>, weights: &mut [f32]) -> f32 {
///         order.clear();
///         order.extend(0..costs.len());
///         order.sort_by(|&a, &b| costs[a].total_cmp(&costs[b]));
///         let half = costs.len() / 2;
///         weights.fill(0.0);
///         order[..half].iter().for_each(|&k| weights[k] = 1.0 / half as f32);
///         half as f32
///     }
/// }
/// let model = FnDynamics::new("integrator", 1, 1, |x: &mut [f32], u: &[f32], dt| x[0] += u[0] * dt).unwrap();
/// let problem = Problem::new(model).with_cost(FnCost::new("to one", |x: &[f32], _, _| (x[0] - 1.0).powi(2)));
/// let config = MppiConfig::for_bounds(&[-1.0], &[1.0]);
/// let mut ctrl = Controller::new(config, problem, SerialBackend::default()).unwrap().with_update_rule(BestHalf).unwrap();
/// assert!(ctrl.command(&[0.0]).unwrap()[0] > 0.0);
/// ```
pub trait UpdateRule: Send + Sync + fmt::Debug {
    /// Checks the rule's parameters and the settings of `config` it cannot run with; errors
    /// name the config field.
    fn check(&self, _config: &MppiConfig) -> Result<(), ConfigError> {
        Ok(())
    }

    /// True where rollout 0 samples the nominal itself, without noise.
    fn samples_nominal(&self) -> bool {
        false
    }

    /// Leaves the rule's weights in `weights`, which hold the softmin weights of `costs` that
    /// `softmin` describes (its `best` is the lowest finite cost), and returns their effective
    /// sample size `1 / sum w^2`. Weights must be non-negative, sum to one and be zero where a
    /// cost is not finite; `order` is scratch of the rule's own use.
    fn weigh(&self, costs: &[f32], softmin: &WeightStats, order: &mut Vec<usize>, weights: &mut [f32]) -> f32;

    /// The per-channel scale of the next iteration's noise, from this iteration's weighted
    /// rollouts; `spread` holds the current one. The default keeps it (ones).
    fn refit_spread(&self, _fit: &mut SpreadFit<'_>, _spread: &mut [f32]) {}
}

/// What a rule sees of an iteration to refit its noise spread ([`UpdateRule::refit_spread`]).
pub struct SpreadFit<'a> {
    /// The iteration's weights.
    pub weights: &'a [f32],
    /// Their weighted mean of the clipped controls, time-major (`sum_k w_k u_k`).
    pub mean: &'a [f64],
    /// The configured noise sigma per channel.
    pub sigma: &'a [f32],
    /// Writes rollout `k`'s clipped controls, time-major, into the slice.
    pub controls: &'a mut dyn FnMut(usize, &mut [f32]),
    /// Scratch of one rollout's controls.
    pub sample: &'a mut [f32],
}

/// The effective sample size `1 / sum w^2` of normalised weights.
pub fn effective_sample_size(weights: &[f32]) -> f32 {
    (1.0 / weights.iter().map(|&w| f64::from(w) * f64::from(w)).sum::<f64>()) as f32
}
