//! The config as a table holds it: one flat list of keys, so that files and dicts read as
//! before the settings were grouped. [`MppiConfig`] reads and writes through this form.

use serde::{Deserialize, Serialize};

use crate::config::UpdateSettings;
use crate::config::base;
use crate::config::{AdaptiveTemperature, MppiConfig, NoiseSettings, ReferenceQuirks, RolloutPoints, SavitzkyGolay};
use crate::sampling::{NoiseGenerator, NoiseKnots};
use crate::update::UpdateRuleSpec;

/// Every key of a `[mppi]` table, in the order a written config lists them. The fields'
/// meanings are those of [`MppiConfig`] and its groups.
// `remote = "Self"`: the derived reader and writer become inherent functions, which
// `config/base.rs` wraps to read a table's `base` first; omitted fields come from the base or
// from `MppiConfig::field_defaults`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(remote = "Self", deny_unknown_fields, default = "base::omitted_fields")]
pub(crate) struct FlatConfig {
    samples: usize,
    horizon: usize,
    dt: f32,
    temperature: f32,
    noise_sigma: Vec<f32>,
    control_min: Vec<f32>,
    control_max: Vec<f32>,
    initial_control: Option<Vec<f32>>,
    seed: u64,
    shift_nominal: bool,
    rollout_points: RolloutPoints,
    prediction_lead_steps: u32,
    update_divisor: f32,
    noise_covariance: Option<Vec<Vec<f32>>>,
    noise_time_correlation: f32,
    noise_log_normal_sigma: f32,
    noise_colour_exponent: f32,
    noise_knots: Option<NoiseKnots>,
    #[serde(skip_serializing_if = "NoiseGenerator::is_standard")]
    noise_generator: NoiseGenerator,
    control_cost_weight: f32,
    smoothing: Option<SavitzkyGolay>,
    adaptive_temperature: Option<AdaptiveTemperature>,
    update_rule: UpdateRuleSpec,
    iterations: usize,
    time_budget_ms: Option<f32>,
    #[serde(skip_serializing_if = "Option::is_none")]
    memory_limit_bytes: Option<u64>,
}

impl From<FlatConfig> for MppiConfig {
    fn from(flat: FlatConfig) -> Self {
        // Destructured whole, so that a new key cannot be forgotten here.
        let FlatConfig {
            samples,
            horizon,
            dt,
            temperature,
            noise_sigma,
            control_min,
            control_max,
            initial_control,
            seed,
            shift_nominal,
            rollout_points,
            prediction_lead_steps,
            update_divisor,
            noise_covariance,
            noise_time_correlation,
            noise_log_normal_sigma,
            noise_colour_exponent,
            noise_knots,
            noise_generator,
            control_cost_weight,
            smoothing,
            adaptive_temperature,
            update_rule,
            iterations,
            time_budget_ms,
            memory_limit_bytes,
        } = flat;
        Self {
            samples,
            horizon,
            dt,
            temperature,
            control_min,
            control_max,
            initial_control,
            seed,
            shift_nominal,
            noise: NoiseSettings {
                sigma: noise_sigma,
                covariance: noise_covariance,
                time_correlation: noise_time_correlation,
                log_normal_sigma: noise_log_normal_sigma,
                colour_exponent: noise_colour_exponent,
                knots: noise_knots,
                generator: noise_generator,
            },
            update: UpdateSettings {
                rule: update_rule,
                control_cost_weight,
                smoothing,
                adaptive_temperature,
            },
            quirks: ReferenceQuirks {
                rollout_points,
                prediction_lead_steps,
                update_divisor,
            },
            iterations,
            time_budget_ms,
            memory_limit_bytes,
        }
    }
}

impl From<MppiConfig> for FlatConfig {
    fn from(config: MppiConfig) -> Self {
        let MppiConfig {
            samples,
            horizon,
            dt,
            temperature,
            control_min,
            control_max,
            initial_control,
            seed,
            shift_nominal,
            noise,
            update,
            quirks,
            iterations,
            time_budget_ms,
            memory_limit_bytes,
        } = config;
        Self {
            samples,
            horizon,
            dt,
            temperature,
            noise_sigma: noise.sigma,
            control_min,
            control_max,
            initial_control,
            seed,
            shift_nominal,
            rollout_points: quirks.rollout_points,
            prediction_lead_steps: quirks.prediction_lead_steps,
            update_divisor: quirks.update_divisor,
            noise_covariance: noise.covariance,
            noise_time_correlation: noise.time_correlation,
            noise_log_normal_sigma: noise.log_normal_sigma,
            noise_colour_exponent: noise.colour_exponent,
            noise_knots: noise.knots,
            noise_generator: noise.generator,
            control_cost_weight: update.control_cost_weight,
            smoothing: update.smoothing,
            adaptive_temperature: update.adaptive_temperature,
            update_rule: update.rule,
            iterations,
            time_budget_ms,
            memory_limit_bytes,
        }
    }
}
