//! How rollout costs become the next nominal: the update rule, the control cost, the
//! smoothing and the adaptive temperature, each checking itself.

use serde::{Deserialize, Serialize};

use crate::error::{ConfigError, ensure, ensure_positive};
use crate::update::UpdateRuleSpec;

/// The update's settings ([`MppiConfig::update`]). The default is textbook MPPI: softmin
/// weights, no control cost, no smoothing, a fixed temperature.
///
/// In a config table these are the top-level keys `update_rule`, `control_cost_weight`,
/// `smoothing` and `adaptive_temperature`.
///
/// [`MppiConfig::update`]: crate::MppiConfig::update
///
/// ```
/// use mppi::{SavitzkyGolay, UpdateSettings};
/// let smooth = UpdateSettings { smoothing: Some(SavitzkyGolay { window: 9, order: 3 }), ..Default::default() };
/// assert!(smooth.check(true).is_ok());
/// let even = UpdateSettings { smoothing: Some(SavitzkyGolay { window: 8, order: 3 }), ..smooth };
/// assert_eq!(even.check(true).unwrap_err().field(), Some("smoothing.window"));
/// ```
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct UpdateSettings {
    /// How rollout costs become the update's weights: MPPI's softmin (the default), CEM's
    /// elites or predictive sampling's best rollout (see [`crate::update`]).
    pub rule: UpdateRuleSpec,
    /// Weight gamma of the information-theoretic control cost `gamma sum_t u_t' Sigma^-1 eps_t`
    /// (Williams et al., "Information-theoretic MPC", 2018), with `u_t` the nominal and `eps_t`
    /// the clipped perturbation. 0 disables it.
    pub control_cost_weight: f32,
    /// Savitzky-Golay smoothing of the updated nominal (see [`crate::update`]).
    pub smoothing: Option<SavitzkyGolay>,
    /// Choose the temperature each solve for a target effective sample size.
    pub adaptive_temperature: Option<AdaptiveTemperature>,
}

impl UpdateSettings {
    /// Checks the settings, naming the first bad key; `noise_on_every_channel` says whether
    /// the noise has sigma > 0 on every channel, which the control cost's Sigma^-1 needs. The
    /// rule's own parameters are checked by the rule ([`crate::UpdateRule::check`]), which
    /// sees the whole config.
    pub fn check(&self, noise_on_every_channel: bool) -> Result<(), ConfigError> {
        crate::error::ensure_non_negative("control_cost_weight", self.control_cost_weight)?;
        ensure(
            self.control_cost_weight == 0.0 || noise_on_every_channel,
            "control_cost_weight",
            self.control_cost_weight,
            "needs noise on every channel (sigma > 0) for Sigma^-1",
        )?;
        self.smoothing.as_ref().map_or(Ok(()), SavitzkyGolay::check)?;
        self.adaptive_temperature
            .as_ref()
            .map_or(Ok(()), AdaptiveTemperature::check)
    }
}

/// Savitzky-Golay smoothing: a least-squares polynomial of degree `order` over `window`
/// consecutive controls, evaluated at the centre.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SavitzkyGolay {
    /// Odd number of controls in the window (at least 3).
    pub window: usize,
    /// Polynomial degree (below `window`).
    pub order: usize,
}

impl SavitzkyGolay {
    /// Checks the window and the order, naming the bad one (`smoothing.window` or
    /// `smoothing.order`).
    pub fn check(&self) -> Result<(), ConfigError> {
        ensure(
            self.window >= 3 && self.window % 2 == 1,
            "smoothing.window",
            self.window,
            "must be odd and at least 3",
        )?;
        ensure(
            self.order < self.window,
            "smoothing.order",
            self.order,
            "must be below the window",
        )
    }
}

/// Temperature chosen per solve so that the effective sample size `1 / sum w^2` of the
/// weights is `target_ess * samples`, by bisection on `ln lambda` within `[min, max]`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AdaptiveTemperature {
    /// Target effective sample size as a fraction of the samples, in (0, 1].
    pub target_ess: f32,
    /// Smallest temperature allowed.
    pub min: f32,
    /// Largest temperature allowed.
    pub max: f32,
}

impl AdaptiveTemperature {
    /// Checks the target and the range, naming the bad one (`adaptive_temperature.*`).
    pub fn check(&self) -> Result<(), ConfigError> {
        ensure(
            self.target_ess > 0.0 && self.target_ess <= 1.0,
            "adaptive_temperature.target_ess",
            self.target_ess,
            "must be in (0, 1]",
        )?;
        ensure_positive("adaptive_temperature.min", self.min)?;
        ensure(
            self.max.is_finite() && self.max > self.min,
            "adaptive_temperature.max",
            self.max,
            "must be finite and above min",
        )
    }
}
