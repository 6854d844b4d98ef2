//! A builder whose `build` returns only a checked config.

use crate::config::{MppiConfig, NoiseSettings, ReferenceQuirks, UpdateSettings};
use crate::error::ConfigError;

/// Builds an [`MppiConfig`] from a preset, setting what differs; [`MppiBuilder::build`]
/// checks the result, so a config it returns is valid.
///
/// ```
/// use mppi::{MppiBuilder, NoiseSettings};
/// let config = MppiBuilder::for_bounds(&[-2.0], &[2.0])
///     .samples(256)
///     .temperature(0.5)
///     .noise(NoiseSettings { time_correlation: 0.8, ..NoiseSettings::white(vec![1.0]) })
///     .build()
///     .unwrap();
/// assert_eq!((config.samples, config.noise.time_correlation), (256, 0.8));
/// let err = MppiBuilder::paper().horizon(0).build().unwrap_err();
/// assert_eq!(err.field(), Some("horizon"));
/// ```
#[derive(Debug, Clone)]
#[must_use = "a builder does nothing until `build` is called"]
pub struct MppiBuilder {
    config: MppiConfig,
}

impl From<MppiConfig> for MppiBuilder {
    fn from(config: MppiConfig) -> Self {
        Self { config }
    }
}

/// One setter per field, each documented with the field it sets.
macro_rules! setters {
    ($($(#[$doc:meta])* $field:ident: $ty:ty;)*) => {
        $(
            $(#[$doc])*
            pub fn $field(mut self, value: $ty) -> Self {
                self.config.$field = value;
                self
            }
        )*
    };
}

impl MppiBuilder {
    /// Starts from [`MppiConfig::paper`].
    pub fn paper() -> Self {
        MppiConfig::paper().into()
    }

    /// Starts from [`MppiConfig::for_bounds`].
    pub fn for_bounds(control_min: &[f32], control_max: &[f32]) -> Self {
        MppiConfig::for_bounds(control_min, control_max).into()
    }

    setters! {
        /// Sets [`MppiConfig::samples`].
        samples: usize;
        /// Sets [`MppiConfig::horizon`].
        horizon: usize;
        /// Sets [`MppiConfig::dt`].
        dt: f32;
        /// Sets [`MppiConfig::temperature`].
        temperature: f32;
        /// Sets [`MppiConfig::seed`].
        seed: u64;
        /// Sets [`MppiConfig::shift_nominal`].
        shift_nominal: bool;
        /// Sets [`MppiConfig::noise`].
        noise: NoiseSettings;
        /// Sets [`MppiConfig::update`].
        update: UpdateSettings;
        /// Sets [`MppiConfig::quirks`].
        quirks: ReferenceQuirks;
        /// Sets [`MppiConfig::iterations`].
        iterations: usize;
    }

    /// Sets the control bounds ([`MppiConfig::control_min`], [`MppiConfig::control_max`]);
    /// the noise keeps its sigma.
    pub fn control_bounds(mut self, control_min: Vec<f32>, control_max: Vec<f32>) -> Self {
        (self.config.control_min, self.config.control_max) = (control_min, control_max);
        self
    }

    /// Sets [`MppiConfig::initial_control`].
    pub fn initial_control(mut self, control: Vec<f32>) -> Self {
        self.config.initial_control = Some(control);
        self
    }

    /// Sets [`MppiConfig::time_budget_ms`].
    pub fn time_budget_ms(mut self, budget: f32) -> Self {
        self.config.time_budget_ms = Some(budget);
        self
    }

    /// Sets [`MppiConfig::memory_limit_bytes`].
    pub fn memory_limit_bytes(mut self, limit: u64) -> Self {
        self.config.memory_limit_bytes = Some(limit);
        self
    }

    /// The config, checked ([`MppiConfig::validate`]); the error names the first bad key.
    pub fn build(self) -> Result<MppiConfig, ConfigError> {
        self.config.validate()?;
        Ok(self.config)
    }
}
