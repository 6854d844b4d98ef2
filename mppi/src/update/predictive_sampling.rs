//! Predictive sampling: the best rollout, the unperturbed nominal among them, becomes the nominal.

use crate::config::MppiConfig;
use crate::error::{ConfigError, ensure};
use crate::update::{UpdateRule, WeightStats};

/// Rollout 0 is the nominal itself (no noise) and the lowest-cost rollout becomes the nominal
/// (weight 1), so at a fixed state and without shift or control cost the nominal's cost never
/// increases. It keeps the best rollout as it is: no `update_divisor` other than 1, no
/// `smoothing`.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct PredictiveSampling;

impl UpdateRule for PredictiveSampling {
    fn check(&self, config: &MppiConfig) -> Result<(), ConfigError> {
        let divisor = config.quirks.update_divisor;
        ensure(
            divisor == 1.0,
            "update_divisor",
            divisor,
            "must be 1 with update_rule = predictive_sampling",
        )?;
        ensure(
            config.update.smoothing.is_none(),
            "smoothing",
            "set",
            "must be off with update_rule = predictive_sampling",
        )
    }

    fn samples_nominal(&self) -> bool {
        true
    }

    fn weigh(&self, _costs: &[f32], softmin: &WeightStats, _order: &mut Vec<usize>, weights: &mut [f32]) -> f32 {
        weights.fill(0.0);
        weights[softmin.best] = 1.0;
        1.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn predictive_sampling_weighs_the_best_alone() {
        let mut w = [0.25; 4];
        let softmin = WeightStats {
            best: 1,
            min: 1.0,
            mean: 1.75,
            ess: 4.0,
            non_finite: 0,
            temperature: 1.0,
        };
        let ess = PredictiveSampling.weigh(&[3.0, 1.0, 2.0, 1.0], &softmin, &mut Vec::new(), &mut w);
        assert_eq!((w, ess), ([0.0, 1.0, 0.0, 0.0], 1.0));
    }
}
