//! The cross-entropy method: the elites' mean and spread.

use serde::{Deserialize, Serialize};

use crate::config::MppiConfig;
use crate::error::{ConfigError, ensure};
use crate::update::{SpreadFit, UpdateRule, WeightStats, effective_sample_size};

/// The cross-entropy method. Weight `1 / E` on the `E = ceil(f K)` lowest finite costs (ties to
/// the lower index), 0 elsewhere: the new mean is the elites' mean. The spread is refit too:
/// per channel `s_ch = max(floor, std_ch / sigma_ch)`, with `std_ch` the elites' standard
/// deviation about their mean pooled over the horizon and `sigma_ch` the configured noise.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Cem {
    /// Fraction f of the samples kept as elites, in (0, 1].
    pub elite_fraction: f32,
    /// Smallest spread, as a fraction of `noise_sigma`, in (0, 1].
    pub spread_floor: f32,
}

impl UpdateRule for Cem {
    fn check(&self, _config: &MppiConfig) -> Result<(), ConfigError> {
        let unit = |v: f32| v > 0.0 && v <= 1.0;
        let (fraction, floor) = (self.elite_fraction, self.spread_floor);
        ensure(
            unit(fraction),
            "update_rule.cem.elite_fraction",
            fraction,
            "must be in (0, 1]",
        )?;
        ensure(unit(floor), "update_rule.cem.spread_floor", floor, "must be in (0, 1]")
    }

    fn weigh(&self, costs: &[f32], _softmin: &WeightStats, order: &mut Vec<usize>, weights: &mut [f32]) -> f32 {
        let finite = costs.iter().filter(|c| c.is_finite()).count();
        // In f32, where 0.3 * 10 is 3 (in f64 the f32 0.3 makes it 3.0000001).
        let elites = ((self.elite_fraction * costs.len() as f32).ceil() as usize).clamp(1, finite);
        elite_weights(costs, elites, order, weights);
        effective_sample_size(weights)
    }

    /// `max(floor, std_ch / sigma[ch])` (1 where `sigma[ch]` is 0), with
    /// `std_ch^2 = sum_k w_k sum_t (u_k,t,ch - mean_t,ch)^2 / T` over the weighted rollouts.
    fn refit_spread(&self, fit: &mut SpreadFit<'_>, spread: &mut [f32]) {
        let nu = fit.sigma.len();
        let mut variance = [0.0f64; crate::sampling::MAX_CHANNELS];
        for (k, &w) in fit.weights.iter().enumerate().filter(|(_, w)| **w > 0.0) {
            (fit.controls)(k, fit.sample);
            for (i, (&u, &m)) in fit.sample.iter().zip(fit.mean).enumerate() {
                variance[i % nu] += f64::from(w) * (f64::from(u) - m).powi(2);
            }
        }
        let steps = (fit.mean.len() / nu) as f64;
        for ((s, &sigma), v) in spread.iter_mut().zip(fit.sigma).zip(variance) {
            *s = if sigma > 0.0 {
                (((v / steps).sqrt() / f64::from(sigma)) as f32).max(self.spread_floor)
            } else {
                1.0
            };
        }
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

#[cfg(test)]
mod tests {
    use super::*;

    const CEM: Cem = Cem {
        elite_fraction: 0.3,
        spread_floor: 0.1,
    };

    fn softmin() -> WeightStats {
        WeightStats {
            best: 2,
            min: 1.0,
            mean: 1.0,
            ess: 1.0,
            non_finite: 0,
            temperature: 1.0,
        }
    }

    #[test]
    fn cem_weighs_the_lowest_finite_costs_alike() {
        let costs = [5.0, f32::NAN, 1.0, 3.0, 1.0, f32::NEG_INFINITY, 9.0, 2.0, 4.0, 8.0];
        let mut w = [0.0; 10];
        // ceil(0.3 * 10) = 3 elites: the two 1.0s and the 2.0.
        let ess = CEM.weigh(&costs, &softmin(), &mut Vec::new(), &mut w);
        let third = 1.0 / 3.0;
        assert_eq!(w, [0.0, 0.0, third, 0.0, third, 0.0, 0.0, third, 0.0, 0.0]);
        assert!((ess - 3.0).abs() < 1e-5, "{ess}");
        // More elites than finite costs: every finite one.
        let all = Cem {
            elite_fraction: 1.0,
            spread_floor: 0.1,
        };
        all.weigh(&[2.0, f32::NAN, 1.0], &softmin(), &mut Vec::new(), &mut w[..3]);
        assert_eq!(w[..3], [0.5, 0.0, 0.5]);
    }

    #[test]
    fn refit_spread_is_the_pooled_elite_deviation_over_sigma() {
        // Two elites of two steps and two channels, time-major; channel 1 has no noise.
        let rollouts = [[1.0f32, 5.0, 2.0, 5.0], [3.0, 5.0, 4.0, 5.0], [100.0, 0.0, 100.0, 0.0]];
        let weights = [0.5, 0.5, 0.0];
        let mean = [2.0, 5.0, 3.0, 5.0];
        let mut spread = [0.0; 2];
        let refit = |rule: Cem, sigma: [f32; 2], spread: &mut [f32]| {
            let mut controls = |k: usize, out: &mut [f32]| out.copy_from_slice(&rollouts[k]);
            let mut fit = SpreadFit {
                weights: &weights,
                mean: &mean,
                sigma: &sigma,
                controls: &mut controls,
                sample: &mut [0.0; 4],
            };
            rule.refit_spread(&mut fit, spread);
        };
        refit(CEM, [0.5, 0.0], &mut spread);
        // Deviations +-1 at both steps: std 1, over sigma 0.5.
        assert_eq!(spread, [2.0, 1.0]);
        refit(CEM, [50.0, 0.0], &mut spread);
        assert_eq!(spread, [0.1, 1.0], "the floor");
    }
}
