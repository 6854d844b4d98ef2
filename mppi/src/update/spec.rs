//! The update rule as a config names it.

use serde::{Deserialize, Serialize};

use crate::update::{Cem, Mppi, PredictiveSampling, UpdateRule};

/// Which built-in [`UpdateRule`] a config runs: `update_rule = "mppi"` (the default),
/// `{ cem = { elite_fraction = 0.1, spread_floor = 0.05 } }` or `"predictive_sampling"`. A rule
/// of one's own is given to the controller instead
/// ([`Controller::with_update_rule`](crate::Controller::with_update_rule)).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum UpdateRuleSpec {
    /// [`Mppi`]: the softmin weights at the temperature.
    #[default]
    Mppi,
    /// [`Cem`]: the elites' mean and spread.
    Cem(Cem),
    /// [`PredictiveSampling`]: the best rollout, the unperturbed nominal included.
    PredictiveSampling,
}

impl UpdateRuleSpec {
    /// The rule itself.
    pub fn build(&self) -> Box<dyn UpdateRule> {
        match *self {
            Self::Mppi => Box::new(Mppi),
            Self::Cem(cem) => Box::new(cem),
            Self::PredictiveSampling => Box::new(PredictiveSampling),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::MppiConfig;

    #[test]
    fn bad_parameters_name_their_field() {
        let field = |rule: UpdateRuleSpec, divisor: f32, smoothing: bool| {
            let mut config = MppiConfig::for_bounds(&[-1.0], &[1.0]);
            config.quirks.update_divisor = divisor;
            config.update.smoothing = config.update.smoothing.filter(|_| smoothing);
            config.update.rule = rule;
            config.validate().err().and_then(|e| e.field().map(str::to_string))
        };
        let cem = |elite_fraction, spread_floor| {
            UpdateRuleSpec::Cem(Cem {
                elite_fraction,
                spread_floor,
            })
        };
        let named = |f: &str| Some(f.to_string());
        assert_eq!(
            field(cem(0.0, 0.1), 1.0, false),
            named("update_rule.cem.elite_fraction")
        );
        assert_eq!(
            field(cem(f32::NAN, 0.1), 1.0, false),
            named("update_rule.cem.elite_fraction")
        );
        assert_eq!(field(cem(0.1, 1.5), 1.0, false), named("update_rule.cem.spread_floor"));
        let ps = UpdateRuleSpec::PredictiveSampling;
        assert_eq!(field(ps, 1.0001, false), named("update_divisor"));
        assert_eq!(field(ps, 1.0, true), named("smoothing"));
        assert_eq!(field(cem(1.0, 1.0), 1.0001, true), None);
        assert_eq!(field(ps, 1.0, false), None);
    }
}
