//! Update rules: how a solve's rollout costs become weights, and so the next nominal.
//!
//! Every rule shares the sampler and the backends; they differ only in the weights `w_k` of the
//! update `U' = sum_k w_k clip(U + eps_k)` (see [`crate::MppiConfig`]) and in what they carry to
//! the next iteration:
//!
//! - [`UpdateRule::Mppi`]: softmin weights `exp(-(S_k - min S) / lambda)`, normalised.
//! - [`UpdateRule::Cem`]: the cross-entropy method. Weight `1 / E` on the `E = ceil(f K)` lowest
//!   finite costs (ties to the lower index), 0 elsewhere: the new mean is the elites' mean. The
//!   spread is refit too: per channel `s_ch = max(floor, std_ch / sigma_ch)`, with `std_ch` the
//!   elites' standard deviation about their mean pooled over the horizon and `sigma_ch` the
//!   configured noise; the next iteration samples `eps = s * e` (each channel of the shaped noise
//!   `e` scaled, so a covariance `Sigma` becomes `diag(s) Sigma diag(s)`). The spread persists
//!   across solves and [`crate::Controller::reset`] sets it back to 1.
//! - [`UpdateRule::PredictiveSampling`]: rollout 0 is the nominal itself (no noise) and the
//!   lowest-cost rollout becomes the nominal (weight 1), so at a fixed state and without shift
//!   or control cost the nominal's cost never increases.
//!
//! # Savitzky-Golay smoothing
//!
//! Savitzky-Golay smoothing of the nominal control sequence.
//!
//! The smoothed value at step t is `sum_i c_i u_{t + i - m}` over a window of `2m + 1` controls,
//! with `c` the centre row of the least-squares projection onto polynomials of degree `order`
//! (A. Savitzky and M. Golay, Analytical Chemistry 36, 1964), computed by QR in f64. As in
//! Nav2's MPPI controller, the window reaches back into the controls already applied (the
//! sequence is padded in front with the last `m` commands) and the end is padded with the last
//! control.

mod smoothing;
mod weights;

pub use smoothing::{Smoother, coefficients};
pub use weights::{WEIGHT_CUTOFF, WeightStats, weigh};

use serde::{Deserialize, Serialize};

use crate::error::{ConfigError, ensure};

/// How rollout costs become the update's weights (see the [module](self)).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum UpdateRule {
    /// Softmin (information-theoretic) weights at the temperature.
    #[default]
    Mppi,
    /// Cross-entropy method: the elites' mean and spread.
    Cem {
        /// Fraction f of the samples kept as elites, in (0, 1].
        elite_fraction: f32,
        /// Smallest spread, as a fraction of `noise_sigma`, in (0, 1].
        spread_floor: f32,
    },
    /// The best rollout, the unperturbed nominal included as rollout 0, becomes the nominal.
    PredictiveSampling,
}

impl UpdateRule {
    /// Checks the rule's parameters and the settings it cannot combine with (predictive
    /// sampling keeps the best rollout as it is, so no `update_divisor` other than 1 and no
    /// `smoothing`); errors name the config field.
    pub fn check(&self, update_divisor: f32, smoothing: bool) -> Result<(), ConfigError> {
        match *self {
            Self::Mppi => Ok(()),
            Self::Cem {
                elite_fraction,
                spread_floor,
            } => {
                let unit = |v: f32| v > 0.0 && v <= 1.0;
                ensure(
                    unit(elite_fraction),
                    "update_rule.cem.elite_fraction",
                    elite_fraction,
                    "must be in (0, 1]",
                )?;
                ensure(
                    unit(spread_floor),
                    "update_rule.cem.spread_floor",
                    spread_floor,
                    "must be in (0, 1]",
                )
            }
            Self::PredictiveSampling => {
                ensure(
                    update_divisor == 1.0,
                    "update_divisor",
                    update_divisor,
                    "must be 1 with update_rule = predictive_sampling",
                )?;
                ensure(
                    !smoothing,
                    "smoothing",
                    "set",
                    "must be off with update_rule = predictive_sampling",
                )
            }
        }
    }

    /// True where rollout 0 samples the nominal itself, without noise.
    pub fn samples_nominal(&self) -> bool {
        matches!(self, Self::PredictiveSampling)
    }

    /// Replaces softmin `weights` with the rule's, for `costs` whose lowest finite value is at
    /// `best`; `order` is scratch. Returns the new weights' effective sample size
    /// `1 / sum w^2`, or `None` for MPPI, whose weights stay as they are.
    pub fn reweigh(&self, costs: &[f32], best: usize, order: &mut Vec<usize>, weights: &mut [f32]) -> Option<f32> {
        match *self {
            Self::Mppi => return None,
            Self::Cem { elite_fraction, .. } => {
                let finite = costs.iter().filter(|c| c.is_finite()).count();
                // In f32, where 0.3 * 10 is 3 (in f64 the f32 0.3 makes it 3.0000001).
                let elites = ((elite_fraction * costs.len() as f32).ceil() as usize).clamp(1, finite);
                elite_weights(costs, elites, order, weights);
            }
            Self::PredictiveSampling => {
                weights.fill(0.0);
                weights[best] = 1.0;
            }
        }
        Some((1.0 / weights.iter().map(|&w| f64::from(w) * f64::from(w)).sum::<f64>()) as f32)
    }
}

/// Weight `1 / elites` on the `elites` lowest finite costs (ties to the lower index), 0
/// elsewhere. `elites` must not exceed the finite costs.
fn elite_weights(costs: &[f32], elites: usize, order: &mut Vec<usize>, weights: &mut [f32]) {
    let key = |k: usize| if costs[k].is_finite() { costs[k] } else { f32::INFINITY };
    order.clear();
    order.extend(0..costs.len());
    order.select_nth_unstable_by(elites - 1, |&a, &b| key(a).total_cmp(&key(b)).then(a.cmp(&b)));
    weights.fill(0.0);
    let w = 1.0 / elites as f32;
    for &k in &order[..elites] {
        weights[k] = w;
    }
}

/// The CEM spread per channel: `max(floor, std_ch / sigma[ch])` (1 where `sigma[ch]` is 0), with
/// `std_ch^2 = sum_k w_k sum_t (u_k,t,ch - mean_t,ch)^2 / T` over the rollouts of non-zero
/// `weights`, whose time-major controls `controls(k, sample)` writes; `mean = sum_k w_k u_k`.
pub fn refit_spread(
    weights: &[f32],
    mean: &[f64],
    sigma: &[f32],
    floor: f32,
    sample: &mut [f32],
    mut controls: impl FnMut(usize, &mut [f32]),
    spread: &mut [f32],
) {
    let nu = sigma.len();
    let mut variance = [0.0f64; crate::sampling::MAX_CHANNELS];
    for (k, &w) in weights.iter().enumerate().filter(|(_, w)| **w > 0.0) {
        controls(k, sample);
        for (i, (&u, &m)) in sample.iter().zip(mean).enumerate() {
            variance[i % nu] += f64::from(w) * (f64::from(u) - m).powi(2);
        }
    }
    let steps = (mean.len() / nu) as f64;
    for ((s, &sigma), v) in spread.iter_mut().zip(sigma).zip(variance) {
        *s = if sigma > 0.0 {
            (((v / steps).sqrt() / f64::from(sigma)) as f32).max(floor)
        } else {
            1.0
        };
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const CEM: UpdateRule = UpdateRule::Cem {
        elite_fraction: 0.3,
        spread_floor: 0.1,
    };

    #[test]
    fn cem_weighs_the_lowest_finite_costs_alike() {
        let costs = [5.0, f32::NAN, 1.0, 3.0, 1.0, f32::NEG_INFINITY, 9.0, 2.0, 4.0, 8.0];
        let mut w = [0.0; 10];
        // ceil(0.3 * 10) = 3 elites: the two 1.0s and the 2.0.
        let ess = CEM.reweigh(&costs, 2, &mut Vec::new(), &mut w);
        let third = 1.0 / 3.0;
        assert_eq!(w, [0.0, 0.0, third, 0.0, third, 0.0, 0.0, third, 0.0, 0.0]);
        assert!((ess.unwrap() - 3.0).abs() < 1e-5, "{ess:?}");
        // More elites than finite costs: every finite one.
        let all = UpdateRule::Cem {
            elite_fraction: 1.0,
            spread_floor: 0.1,
        };
        all.reweigh(&[2.0, f32::NAN, 1.0], 2, &mut Vec::new(), &mut w[..3]);
        assert_eq!(w[..3], [0.5, 0.0, 0.5]);
    }

    #[test]
    fn predictive_sampling_weighs_the_best_alone() {
        let mut w = [0.25; 4];
        let ess = UpdateRule::PredictiveSampling.reweigh(&[3.0, 1.0, 2.0, 1.0], 1, &mut Vec::new(), &mut w);
        assert_eq!((w, ess), ([0.0, 1.0, 0.0, 0.0], Some(1.0)));
        let mut softmin = [0.25; 4];
        assert_eq!(
            UpdateRule::Mppi.reweigh(&[3.0; 4], 0, &mut Vec::new(), &mut softmin),
            None
        );
        assert_eq!(softmin, [0.25; 4]);
    }

    #[test]
    fn refit_spread_is_the_pooled_elite_deviation_over_sigma() {
        // Two elites of two steps and two channels, time-major; channel 1 has no noise.
        let rollouts = [[1.0f32, 5.0, 2.0, 5.0], [3.0, 5.0, 4.0, 5.0], [100.0, 0.0, 100.0, 0.0]];
        let weights = [0.5, 0.5, 0.0];
        let mean = [2.0, 5.0, 3.0, 5.0];
        let mut spread = [0.0; 2];
        let controls = |k: usize, out: &mut [f32]| out.copy_from_slice(&rollouts[k]);
        refit_spread(&weights, &mean, &[0.5, 0.0], 0.1, &mut [0.0; 4], controls, &mut spread);
        // Deviations +-1 at both steps: std 1, over sigma 0.5.
        assert_eq!(spread, [2.0, 1.0]);
        refit_spread(&weights, &mean, &[50.0, 0.0], 0.1, &mut [0.0; 4], controls, &mut spread);
        assert_eq!(spread, [0.1, 1.0], "the floor");
    }

    #[test]
    fn bad_parameters_name_their_field() {
        let field = |rule: UpdateRule, divisor: f32, smoothing: bool| {
            rule.check(divisor, smoothing).unwrap_err().field().unwrap().to_string()
        };
        let cem = |elite_fraction, spread_floor| UpdateRule::Cem {
            elite_fraction,
            spread_floor,
        };
        assert_eq!(field(cem(0.0, 0.1), 1.0, false), "update_rule.cem.elite_fraction");
        assert_eq!(field(cem(f32::NAN, 0.1), 1.0, false), "update_rule.cem.elite_fraction");
        assert_eq!(field(cem(0.1, 1.5), 1.0, false), "update_rule.cem.spread_floor");
        assert_eq!(field(UpdateRule::PredictiveSampling, 1.0001, false), "update_divisor");
        assert_eq!(field(UpdateRule::PredictiveSampling, 1.0, true), "smoothing");
        assert!(cem(1.0, 1.0).check(1.0001, true).is_ok());
        assert!(UpdateRule::PredictiveSampling.check(1.0, false).is_ok());
    }
}
